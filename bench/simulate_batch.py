"""Benchmark: 1000 uncertain runs of 3 s at 1 kHz with fes.simulate, against a loop of
python-control's forced_response on the same linear case (issue 6, item 7; issue 11).

The batch is timed twice: recording every signal, and recording the force only, as the book's
Monte Carlo batches do (the ratio line is the latter's).

    python bench/simulate_batch.py [--runs 1000] [--reference-runs 20]

The reference loop is timed on a subset of runs and scaled; both must agree on the runs they share.
"""

from __future__ import annotations

import argparse
import time

import control
import numpy as np

from fes import data, pipeline, plant, simulate

SAMPLE_TIME = 1e-3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=1000)
    parser.add_argument("--reference-runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1)
    arguments = parser.parse_args()

    rig = data.load()
    c = rig.constants
    setup = pipeline.setup(rig)
    force_controller, position_controller = setup.force_controller, setup.position_controller
    delta = np.random.default_rng(arguments.seed).uniform(-1.0, 1.0, (arguments.runs, 3))
    coupled = setup.rig(delta)
    steps = 3001
    time_s = np.arange(steps) * SAMPLE_TIME
    force_ref = simulate.rate_limit(np.where(time_s >= 1.0, 1000.0, 0.0), 20000.0, SAMPLE_TIME)
    position_ref = np.where(time_s >= 2.0, 0.005, 0.0)

    # A short warm-up call first, so that one-time costs (imports, first allocations) are not
    # counted; the reference loop below is timed after its own first, untimed run.
    simulate.simulate(setup.rig(delta[:2]), force_controller, position_controller,
                      force_ref[:10], position_ref[:10], SAMPLE_TIME)
    start = time.perf_counter()
    run = simulate.simulate(coupled, force_controller, position_controller, force_ref,
                            position_ref, SAMPLE_TIME)
    all_signals_seconds = time.perf_counter() - start
    start = time.perf_counter()
    simulate.simulate(coupled, force_controller, position_controller, force_ref, position_ref,
                      SAMPLE_TIME, record=("force",))
    batch_seconds = time.perf_counter() - start

    a, b = plant.rig_matrices(coupled)
    angle_ref = position_ref / (c.position_lead_m / (2 * np.pi))
    kf = control.ss(force_controller.A, force_controller.B[:, None], force_controller.C[None, :],
                    force_controller.D, SAMPLE_TIME, inputs="e_f", outputs="i_f")
    kp = control.ss(position_controller.A, position_controller.B[:, None],
                    position_controller.C[None, :], position_controller.D, SAMPLE_TIME,
                    inputs="e_p", outputs="i_p")
    sum_f = control.summing_junction(["r_f", "-F"], "e_f", dt=SAMPLE_TIME)
    sum_p = control.summing_junction(["r_p", "-theta_p"], "e_p", dt=SAMPLE_TIME)
    worst_gap = 0.0
    start = time.perf_counter()
    for i in range(arguments.reference_runs + 1):
        if i == 1:  # the first run, untimed, warms python-control up
            start = time.perf_counter()
        k, c_f, c_p = (coupled.spring_constant_N_per_m[i], coupled.lead_m / (2 * np.pi),
                       coupled.position_lead_m / (2 * np.pi))
        sampled = control.c2d(control.ss(a[i], b[i], [[k * c_f, 0, -k * c_p, 0], [0, 0, 1, 0]],
                                       np.zeros((2, 2)), inputs=["i_f", "i_p"],
                                       outputs=["F", "theta_p"]), SAMPLE_TIME, method="zoh")
        closed = control.interconnect([sampled, kf, kp, sum_f, sum_p], inputs=["r_f", "r_p"],
                                      outputs=["F"])
        reference = control.forced_response(closed, T=time_s, U=np.vstack([force_ref, angle_ref]))
        worst_gap = max(worst_gap, float(np.max(np.abs(np.ravel(reference.outputs)
                                                       - run.force_N[i]))))
    loop_seconds = (time.perf_counter() - start) / arguments.reference_runs * arguments.runs

    print(f"fes.simulate, every signal recorded: {arguments.runs} runs of {steps} samples in "
          f"{all_signals_seconds:.2f} s ({loop_seconds / all_signals_seconds:.0f} x)")
    print(f"fes.simulate: {arguments.runs} runs of {steps} samples in {batch_seconds:.2f} s "
          "(the force only, as the book's Monte Carlo batches record it)")
    print(f"python-control loop: {loop_seconds:.1f} s for {arguments.runs} runs "
          f"(timed on {arguments.reference_runs}, scaled)")
    print(f"ratio: {loop_seconds / batch_seconds:.0f} x; largest difference of the force on the "
          f"shared runs: {worst_gap:.2e} N")


if __name__ == "__main__":
    main()
