"""A Kalman force observer for the force loop: the second item of the thesis's future work (6.2).

The load cell's noise (variance 10 N², section 5.1) reaches the force controller unfiltered and,
through its high-frequency gain, the motor current. An observer that knows the rig's model and
both motor currents (the position part's current is known too: the feedforward of eq. 4.45
already uses it) can predict the spring force from one sample to the next and correct the
prediction with the load cell only as much as the noise warrants.

The model is the coupled rig of :mod:`fes.plant` without its common motion, which the load cell
cannot see (both nuts moving by the same distance, c_f theta_f = c_p theta_p, leave the spring
unchanged). Its states are the
spring's stretch and the two motor speeds,

    delta' = c_f omega_f - c_p omega_p,           F = k delta,
    J   omega_f' = kt (i_f + w_f) - B omega_f - c_f k delta,
    J_p omega_p' = kt (i_p + w_p) - B_p omega_p + c_p k delta,

with c = l / 2 pi. The process noise w, a current on each motor, stands for everything the linear
model leaves out (friction, parameter error); the measurement noise is the load cell's. The
steady-state Kalman filter in its filtered (measurement-update) form gives the estimate of the
current sample from the current reading, so the observer adds no pure sample of delay; it is
still a dynamic system inside the loop, which changes the loop's margins at the plant input
(chapter 6 of the book).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from fes.folder.params import TWO_PI
from fes.modelling.plant import CoupledPlant, zero_order_hold

DEFAULT_PROCESS_NOISE_A = 0.01
"""The process noise when a data folder has no logs to identify the friction current from."""


@dataclass(frozen=True)
class ForceObserver:
    """x_post = x_prior + gain (y - C x_prior); F_hat = C x_post; x_prior' = A x_post + B u.

    States ``[stretch_m, omega_f, omega_p]``, inputs ``[i_f, i_p]`` in A, the measurement y in N.
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    gain: np.ndarray
    posterior_covariance: np.ndarray
    """Steady-state covariance of the estimate's error after the measurement update."""
    process_noise_std_A: float
    measurement_noise_std_N: float

    @property
    def order(self) -> int:
        return self.A.shape[0]

    def correct(self, state: np.ndarray,
                measured_N: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Measurement update of a batch of states (S, order) with readings (S,).

        Parameters
        ----------
        state : numpy.ndarray
            The states before the reading, (S, order).
        measured_N : numpy.ndarray
            The load cell's readings, (S,).

        Returns
        -------
        state, estimate_N : numpy.ndarray
            The corrected states and the force estimate C x of each.
        """
        state = state + (measured_N - state @ self.C)[:, None] * self.gain[None, :]
        return state, state @ self.C

    def predict(self, state: np.ndarray, currents_A: np.ndarray) -> np.ndarray:
        """Time update with the currents (S, 2) held over the sample.

        Parameters
        ----------
        state : numpy.ndarray
            The corrected states, (S, order).
        currents_A : numpy.ndarray
            The force and position currents, (S, 2).

        Returns
        -------
        numpy.ndarray
            The states at the next sample.
        """
        return state @ self.A.T + currents_A @ self.B.T

    @property
    def estimate_noise_ratio(self) -> float:
        """Standard deviation of the steady-state estimate's error over that of the load cell,
        from the filter's a-posteriori covariance (the design-time prediction)."""
        return float(np.sqrt(self.C @ self.posterior_covariance @ self.C)
                     / self.measurement_noise_std_N)


def stretch_model(rig: CoupledPlant) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Continuous A (3, 3), B (3, 2) and the force row C (3,) of the observable part of the
    nominal coupled rig (its first parameter sample).

    Parameters
    ----------
    rig : CoupledPlant
        The coupled plant (its first sample is used).

    Returns
    -------
    a, b, c : numpy.ndarray
        The matrices of states [spring stretch, force speed, position speed].
    """
    kt = float(np.atleast_1d(rig.torque_constant_Nm_per_A)[0])
    j = float(np.atleast_1d(rig.inertia_kg_m2)[0])
    b = float(np.atleast_1d(rig.damping_N_m_s)[0])
    k = float(np.atleast_1d(rig.spring_constant_N_per_m)[0])
    c_f, c_p = rig.lead_m / TWO_PI, rig.position_lead_m / TWO_PI
    j_p, b_p = rig.position_inertia_kg_m2, rig.position_damping_N_m_s
    a = np.array([[0.0, c_f, -c_p],
                  [-c_f * k / j, -b / j, 0.0],
                  [c_p * k / j_p, 0.0, -b_p / j_p]])
    kt_p = rig.position_torque_constant_Nm_per_A
    bm = np.array([[0.0, 0.0], [kt / j, 0.0], [0.0, kt_p / j_p]])
    return a, bm, np.array([k, 0.0, 0.0])


def kalman_force_observer(rig: CoupledPlant, sample_time_s: float, measurement_noise_std_N: float,
                          process_noise_std_A: float) -> ForceObserver:
    """The steady-state Kalman filter for the force, on the ZOH-sampled :func:`stretch_model`.

    The process noise is a white current of standard deviation ``process_noise_std_A`` on each
    motor, held over the sample like the commands; the gain solves the discrete Riccati equation.

    Parameters
    ----------
    rig : CoupledPlant
        The nominal coupled plant.
    sample_time_s : float
        The sample time.
    measurement_noise_std_N : float
        The load cell's noise.
    process_noise_std_A : float
        The white current noise on each motor.

    Returns
    -------
    ForceObserver
        The sampled model, the Kalman gain and the error covariance.

    >>> from fes.plant import coupled_rig
    >>> rig = coupled_rig(0.1, 8e-5, 1.5e-3, 3.2e5, 0.005, 700.0, 0.05, 0.005)
    >>> observer = kalman_force_observer(rig, 1e-3, 3.0, 0.05)
    >>> 0.0 < observer.estimate_noise_ratio < 1.0
    True
    """
    a, b, c = stretch_model(rig)
    ad, bd = zero_order_hold(a, b, sample_time_s)
    q = process_noise_std_A ** 2 * bd @ bd.T
    r = measurement_noise_std_N ** 2
    prior = scipy.linalg.solve_discrete_are(ad.T, c[:, None], q, np.array([[r]]))
    gain = prior @ c / (c @ prior @ c + r)
    return ForceObserver(ad, bd, c, gain, prior - np.outer(gain, c @ prior),
                         float(process_noise_std_A), float(measurement_noise_std_N))
