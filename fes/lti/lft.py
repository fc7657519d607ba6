"""Linear fractional transformations (thesis section 2.9, eq. 2.31-2.34).

Two forms: on frequency-response arrays (batched over frequency with numpy), and on state-space
systems (the closed loop as one ``control.StateSpace``). Partitions are given by the sizes of the
lower channels: the last ``n_u`` inputs and the last ``n_y`` outputs of P connect to K.
"""

from __future__ import annotations

import control
import numpy as np
from numpy.typing import ArrayLike


def _partition(matrix: np.ndarray, rows: int, cols: int):
    """Split the last two axes into [[11, 12], [21, 22]] with the 22 block of size rows x cols."""
    p, q = matrix.shape[-2], matrix.shape[-1]
    top, left = p - rows, q - cols
    return (matrix[..., :top, :left], matrix[..., :top, left:],
            matrix[..., top:, :left], matrix[..., top:, left:])


def lower_lft_response(plant: ArrayLike, controller: ArrayLike) -> np.ndarray:
    """F_l(P, K) = P11 + P12 K (I - P22 K)^-1 P21 on stacked responses (eq. 2.32).

    Parameters
    ----------
    plant
        P(j omega), shape ``(..., p, q)``.
    controller
        K(j omega), shape ``(..., n_u, n_y)``; the last ``n_y`` outputs and ``n_u`` inputs of P
        are its channels.

    Returns
    -------
    numpy.ndarray
        F_l(P, K)(j omega), shape ``(..., p - n_y, q - n_u)``.
    """
    plant = np.asarray(plant, dtype=complex)
    controller = np.asarray(controller, dtype=complex)
    n_u, n_y = controller.shape[-2:]
    p11, p12, p21, p22 = _partition(plant, n_y, n_u)
    identity = np.eye(n_y)
    loop = np.linalg.solve(identity - p22 @ controller, p21)
    return p11 + p12 @ controller @ loop


def upper_lft_response(system: ArrayLike, delta: ArrayLike) -> np.ndarray:
    """F_u(N, Delta) = N22 + N21 Delta (I - N11 Delta)^-1 N12 on stacked responses (eq. 2.34).

    ``delta`` has shape ``(..., q1, p1)``: it closes the first ``p1`` outputs of N back onto its
    first ``q1`` inputs.

    Parameters
    ----------
    system : array_like
        N(j omega), shape ``(..., p, q)``.
    delta : array_like
        Delta(j omega), shape ``(..., q1, p1)``.

    Returns
    -------
    numpy.ndarray
        F_u(N, Delta)(j omega), shape ``(..., p - p1, q - q1)``.
    """
    system = np.asarray(system, dtype=complex)
    delta = np.asarray(delta, dtype=complex)
    q1, p1 = delta.shape[-2:]
    n11, n12 = system[..., :p1, :q1], system[..., :p1, q1:]
    n21, n22 = system[..., p1:, :q1], system[..., p1:, q1:]
    loop = np.linalg.solve(np.eye(q1) - delta @ n11, delta)
    return n22 + n21 @ loop @ n12


def lower_lft(plant: control.StateSpace, controller: control.StateSpace) -> control.StateSpace:
    """The state-space closed loop F_l(P, K) (eq. 2.31-2.32), states ordered [plant; controller].

    The controller's outputs feed the last inputs of the plant and its inputs are the last outputs
    of the plant. Requires I - D22 Dk to be invertible (a well-posed loop).

    Parameters
    ----------
    plant : control.StateSpace
        The generalized plant P.
    controller : control.StateSpace
        The controller K, its inputs the last outputs of P and its outputs the last inputs of P.

    Returns
    -------
    control.StateSpace
        The closed loop from P's remaining inputs to its remaining outputs.
    """
    plant = control.ss(plant)
    controller = control.ss(controller)
    n_u, n_y = controller.noutputs, controller.ninputs
    a, b, c, d = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    ak, bk, ck, dk = (np.asarray(m, dtype=float) for m in (controller.A, controller.B,
                                                            controller.C, controller.D))
    n_w, n_z = plant.ninputs - n_u, plant.noutputs - n_y
    b1, b2 = b[:, :n_w], b[:, n_w:]
    c1, c2 = c[:n_z, :], c[n_z:, :]
    d11, d12, d21, d22 = d[:n_z, :n_w], d[:n_z, n_w:], d[n_z:, :n_w], d[n_z:, n_w:]
    r = np.linalg.inv(np.eye(n_y) - d22 @ dk)
    r_tilde = np.linalg.inv(np.eye(n_u) - dk @ d22)
    a_cl = np.block([[a + b2 @ r_tilde @ dk @ c2, b2 @ r_tilde @ ck],
                     [bk @ r @ c2, ak + bk @ r @ d22 @ ck]])
    b_cl = np.vstack([b1 + b2 @ r_tilde @ dk @ d21, bk @ r @ d21])
    c_cl = np.hstack([c1 + d12 @ r_tilde @ dk @ c2, d12 @ r_tilde @ ck])
    d_cl = d11 + d12 @ r_tilde @ dk @ d21
    return control.ss(a_cl, b_cl, c_cl, d_cl)
