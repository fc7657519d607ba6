"""Robust stability and performance by structured singular value (thesis section 4.7).

The force plant has three uncertain real parameters (section 4.7.3): kt, B and k, each
``p = p0 (1 + w_p delta_p)`` with ``|delta_p| <= 1``. Written out (eq. 3.13),

    J F'' = k [ (l / 2 pi) kt I - (l / 2 pi)^2 F ] - B F'

so each parameter multiplies exactly one signal: kt the current, B the force rate, and k one
combination of current and force. Each therefore appears *once* in the linear fractional
transformation, and the uncertainty block is ``diag(delta_kt, delta_B, delta_k)``, three real
scalars (Figures 4.27-4.29).

Closing the controller gives ``N`` (eq. 4.41): from the uncertainty outputs and the reference to
the uncertainty inputs and the weighted performance outputs. ``M = N11`` decides robust stability;
``N`` with a fictitious full complex block on the performance channel (Figure 4.31, eq. 4.39)
decides robust performance (eq. 4.42).

Bounds on mu:

* upper: SLICOT's AB13MD (D-G scaling of Fan, Tits and Doyle, exploiting realness) and a
  D-scaling bound that treats every block as complex, vectorized over frequency;
* lower, robust stability: an exact real perturbation. ``det(I - M diag(delta))`` is multilinear
  in delta, so for each delta_1 the real delta_2 that makes ``delta_3`` real solves a quadratic;
  the smallest such perturbation over a grid of delta_1, refined, is returned;
* lower, robust performance: real perturbations at the box's vertices and face centres, scaled,
  with the worst-case gain of the performance channel (the complex performance block then closes
  the loop along the top singular vectors).

Every sweep is vectorized over frequency with numpy; only AB13MD is called once per frequency.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass
from typing import Callable, NamedTuple

import control
import numpy as np
import slycot
from numpy.typing import ArrayLike

from fes.lti import freq
from fes.folder.params import ForcePlantParameters
from fes.lti.weights import Weights

PARAMETERS = ("kt", "B", "k")


@dataclass(frozen=True)
class Uncertainty:
    """Relative uncertainty of kt, B and k (fractions, section 4.7.3)."""

    torque_constant: float
    damping: float
    spring_constant: float

    @property
    def weights(self) -> np.ndarray:
        return np.array([self.torque_constant, self.damping, self.spring_constant])


def perturbed_parameters(p: ForcePlantParameters, uncertainty: Uncertainty,
                         delta: ArrayLike) -> dict[str, np.ndarray]:
    """kt, B and k for normalized perturbations ``delta`` of shape (..., 3).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The relative uncertainty of kt, B and k (the weights w_p).
    delta : array_like
        Normalized perturbations ``(delta_kt, delta_B, delta_k)`` along the last axis, shape
        (..., 3); ``|delta_p| <= 1`` is the modelled uncertainty.

    Returns
    -------
    dict of str to numpy.ndarray
        ``"kt"``, ``"B"`` and ``"k"``, each ``p0 (1 + w_p delta_p)`` in the units of the nominal
        value (N m/A, N m s and N/m, as ``p``'s fields), shape (...).
    """
    d = np.asarray(delta, dtype=float)
    w = uncertainty.weights
    return {
        "kt": p.torque_constant_Nm_per_A * (1.0 + w[0] * d[..., 0]),
        "B": p.damping_N_m_s * (1.0 + w[1] * d[..., 1]),
        "k": p.spring_constant_N_per_m * (1.0 + w[2] * d[..., 2]),
    }


def perturbed_plant(p: ForcePlantParameters, uncertainty: Uncertainty,
                    delta: ArrayLike) -> ForcePlantParameters:
    """The plant's parameters for one normalized perturbation ``delta`` (3,).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The relative uncertainty of kt, B and k.
    delta : array_like
        One normalized perturbation ``(delta_kt, delta_B, delta_k)``, shape (3,).

    Returns
    -------
    ForcePlantParameters
        ``p`` with the perturbed torque constant, damping and spring constant (from
        :func:`perturbed_parameters`); its other fields unchanged.
    """
    values = perturbed_parameters(p, uncertainty, np.asarray(delta, dtype=float))
    return dataclasses.replace(p, torque_constant_Nm_per_A=float(values["kt"]),
                               damping_N_m_s=float(values["B"]),
                               spring_constant_N_per_m=float(values["k"]))


def uncertain_plant(p: ForcePlantParameters, uncertainty: Uncertainty) -> control.StateSpace:
    """The force plant as an LFT in the normalized perturbations (Figure 4.27).

    Inputs ``[w_kt, w_B, w_k, I]``, outputs ``[z_kt, z_B, z_k, F]``; closing
    ``w = diag(delta) z`` over the first three channels gives the plant with
    ``kt0 (1 + w_kt delta_kt)``, ``B0 (1 + w_B delta_B)`` and ``k0 (1 + w_k delta_k)``.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The relative uncertainty of kt, B and k (the weights w_kt, w_B and w_k).

    Returns
    -------
    control.StateSpace
        The LFT plant: two states (the force F and its rate F'), the four inputs and the four
        outputs above.
    """
    c = p.lead_m / (2.0 * math.pi)
    kt, b, k, inertia = (p.torque_constant_Nm_per_A, p.damping_N_m_s,
                         p.spring_constant_N_per_m, p.inertia_kg_m2)
    w_kt, w_b, w_k = uncertainty.weights
    # Signals: a = kt I, v = c a - c^2 F (what k multiplies), F'' = (k v - B F') / J.
    a = np.array([[0.0, 1.0], [-k * c**2 / inertia, -b / inertia]])
    bm = np.array([[0.0, 0.0, 0.0, 0.0],
                   [k * c * kt * w_kt / inertia, -b * w_b / inertia, k * w_k / inertia,
                    k * c * kt / inertia]])
    cm = np.array([[0.0, 0.0], [0.0, 1.0], [-c**2, 0.0], [1.0, 0.0]])
    dm = np.array([[0.0, 0.0, 0.0, 1.0],
                   [0.0, 0.0, 0.0, 0.0],
                   [c * kt * w_kt, 0.0, 0.0, c * kt],
                   [0.0, 0.0, 0.0, 0.0]])
    return control.ss(a, bm, cm, dm)


class ParametricLoop(NamedTuple):
    """The uncertain plant closed by K at each frequency (:func:`parametric_loop`)."""

    k: np.ndarray
    s: np.ndarray
    g_zu: np.ndarray
    g_yw: np.ndarray
    g_yu: np.ndarray
    u_w: np.ndarray
    m: np.ndarray


def parametric_loop(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                    omega: np.ndarray) -> ParametricLoop:
    """The loop of :func:`uncertain_plant` closed by K in unity feedback, at each frequency: the
    maps that :func:`interconnection` and :func:`interconnection_with_input_uncertainty` are
    built from.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    omega : numpy.ndarray
        The frequencies, rad/s, a float array of shape (F,).

    Returns
    -------
    ParametricLoop
        ``k``, K(j omega), shape (F,); ``s``, S = 1 / (1 + G_yu K), shape (F,); the plant's
        blocks ``g_zu`` (F, 3) from the current to ``[z_kt, z_B, z_k]``, ``g_yw`` (F, 3) from
        ``[w_kt, w_B, w_k]`` to the force and ``g_yu`` (F,) from the current to the force;
        ``u_w``, the map -S K G_yw from the perturbation inputs to the current, shape (F, 3);
        and ``m``, M = N11 = G_zw + G_zu u_w, shape (F, 3, 3).
    """
    g = freq.frequency_response(uncertain_plant(p, uncertainty), omega)
    k = freq.siso_response(controller, omega)
    g_zw, g_zu, g_yw, g_yu = g[:, :3, :3], g[:, :3, 3], g[:, 3, :3], g[:, 3, 3]
    s = 1.0 / (1.0 + g_yu * k)
    u_w = -(s * k)[:, None] * g_yw
    return ParametricLoop(k, s, g_zu, g_yw, g_yu, u_w, g_zw + g_zu[:, :, None] * u_w[:, None, :])


def interconnection(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                    weights: Weights, omega_rad_s: ArrayLike) -> np.ndarray:
    """N(j omega) of eq. (4.41), shape (frequencies, 6, 4).

    Rows: ``[z_kt, z_B, z_k, W1 e, W2 u, W3 y]``; columns: ``[w_kt, w_B, w_k, r]``. ``N[:, :3, :3]``
    is M = N11 and ``N[:, 3:, 3:]`` the nominal performance map ``[W1 S; W2 K S; W3 T]``.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    weights : Weights
        The performance weights W1, W2 and W3.
    omega_rad_s : array_like
        The frequencies, rad/s.

    Returns
    -------
    numpy.ndarray
        N(j omega), complex, shape (frequencies, 6, 4).
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    k, s, g_zu, g_yw, g_yu, u_w, m = parametric_loop(p, uncertainty, controller, omega)
    w1, w2, w3 = (freq.siso_response(w, omega) for w in (weights.W1, weights.W2, weights.W3))
    u_r = s * k
    y_w = s[:, None] * g_yw
    y_r = g_yu * s * k
    e_w, e_r = -y_w, 1.0 - y_r
    n = np.empty((omega.size, 6, 4), dtype=complex)
    n[:, :3, :3] = m
    n[:, :3, 3] = g_zu * u_r[:, None]
    n[:, 3, :3], n[:, 3, 3] = w1[:, None] * e_w, w1 * e_r
    n[:, 4, :3], n[:, 4, 3] = w2[:, None] * u_w, w2 * u_r
    n[:, 5, :3], n[:, 5, 3] = w3[:, None] * y_w, w3 * y_r
    return n


def upper_lft(n: np.ndarray, delta: np.ndarray) -> np.ndarray:
    """F_u(N, diag(delta)) for real perturbations: the performance map, (..., 3, 1).

    ``n`` has shape (F, 6, 4) and ``delta`` shape (..., 3) broadcast against F as (F, S, 3).

    Parameters
    ----------
    n : numpy.ndarray
        N(j omega) of :func:`interconnection`, shape (F, 6, 4).
    delta : numpy.ndarray
        Real normalized perturbations ``(delta_kt, delta_B, delta_k)``, shape (S, 3) (the same
        at every frequency) or (F, S, 3).

    Returns
    -------
    numpy.ndarray
        F_u(N, diag(delta)), the map from the reference to the three weighted outputs, complex,
        shape (F, S, 3, 1).
    """
    n11, n12, n21, n22 = n[:, None, :3, :3], n[:, None, :3, 3:], n[:, None, 3:, :3], n[:, None,
                                                                                        3:, 3:]
    d = np.asarray(delta, dtype=float)
    dmat = d[..., :, None] * np.eye(3)
    loop = np.linalg.solve(np.eye(3) - dmat @ n11, dmat @ n12)
    return n22 + n21 @ loop


# --- upper bounds --------------------------------------------------------------------------------

@dataclass(frozen=True)
class UpperBound:
    """mu upper bound on a grid, with the scalings that certify it."""

    omega_rad_s: np.ndarray
    mu: np.ndarray
    d: np.ndarray
    g: np.ndarray


def mu_upper_bound(matrices: np.ndarray, block_sizes: tuple[int, ...],
                   block_types: tuple[int, ...], omega_rad_s: ArrayLike) -> UpperBound:
    """Mixed real/complex mu upper bound (SLICOT AB13MD, Fan-Tits-Doyle D-G scaling).

    ``block_types``: 1 for a real scalar, 2 for a full complex block (square). Each frequency
    starts afresh: warm-starting AB13MD from the previous frequency's scalings was seen to hang
    (slycot 0.7.1) on the robust-performance sweep.

    Parameters
    ----------
    matrices : numpy.ndarray
        The matrix at each frequency, complex, shape (frequencies, n, n).
    block_sizes : tuple of int
        The size of each block of the structure, in order; they sum to n.
    block_types : tuple of int
        The type of each block: 1 for a real scalar, 2 for a full complex block.
    omega_rad_s : array_like
        The frequencies of ``matrices``, rad/s (stored in the result, not used).

    Returns
    -------
    UpperBound
        The bound at each frequency, with the D and G scalings AB13MD returns for it.
    """
    sizes = np.asarray(block_sizes, dtype=np.int64)
    types = np.asarray(block_types, dtype=np.int64)
    bounds, ds, gs = [], [], []
    for z in np.asarray(matrices, dtype=complex):
        mu, d, g, _ = slycot.ab13md(z, sizes, types)
        bounds.append(mu)
        ds.append(d)
        gs.append(g)
    return UpperBound(np.asarray(omega_rad_s, dtype=float), np.array(bounds), np.array(ds),
                      np.array(gs))


def complex_d_scaling_bound(matrices: np.ndarray, block_sizes: tuple[int, ...],
                            iterations: int = 60) -> np.ndarray:
    """inf over D of sigma_bar(D M D^-1), approximately: an upper bound on mu for complex blocks.

    Every block is treated as complex (so the bound ignores realness). D is constant over each
    block and is found by Osborne-type balancing of the block norms, vectorized over frequency;
    any D gives a valid bound, the balancing only makes it tight.

    Parameters
    ----------
    matrices : numpy.ndarray
        The matrix M at each frequency, shape (frequencies, n, n).
    block_sizes : tuple of int
        The size of each block, in order; they sum to n.
    iterations : int, optional
        Balancing sweeps over the blocks.

    Returns
    -------
    numpy.ndarray
        The bound at each frequency, shape (frequencies,): the smaller of sigma_bar(D M D^-1)
        for the balanced D and sigma_bar(M).
    """
    m = np.asarray(matrices, dtype=complex)
    edges = np.cumsum((0,) + tuple(block_sizes))
    blocks = len(block_sizes)
    log_d = np.zeros((m.shape[0], blocks))
    for _ in range(iterations):
        scale = np.repeat(np.exp(log_d), block_sizes, axis=1)
        scaled = scale[:, :, None] * m / scale[:, None, :]
        for b in range(blocks):
            rows = np.linalg.norm(scaled[:, edges[b]:edges[b + 1], :], axis=(1, 2))
            cols = np.linalg.norm(scaled[:, :, edges[b]:edges[b + 1]], axis=(1, 2))
            ok = (rows > 0) & (cols > 0)
            log_d[ok, b] += 0.5 * np.log(cols[ok] / rows[ok])
        log_d -= log_d[:, :1]
    scale = np.repeat(np.exp(log_d), block_sizes, axis=1)
    scaled = scale[:, :, None] * m / scale[:, None, :]
    balanced = np.linalg.svd(scaled, compute_uv=False)[:, 0]
    return np.minimum(balanced, np.linalg.svd(m, compute_uv=False)[:, 0])


# --- rank-one mixed mu, exactly, and the D-G scalings that reach it ---------------------------

def rank_one_mu(m: ArrayLike, real: ArrayLike) -> float:
    """Exact mixed mu of a rank-one matrix for a structure of scalar blocks.

    For ``M = a b^T`` and ``Delta = diag(delta)``, ``det(I - M Delta) = 1 - sum_i M_ii delta_i``,
    so only the diagonal ``c = diag(M)`` matters. With real ``delta_i`` for ``real[i]`` and
    complex ones elsewhere (Young, 1994; Chen, Fan and Nett, 1994),

        mu = min over x in R of  sum_real |Re c_i + x Im c_i| + sqrt(1 + x^2) sum_complex |c_i|.

    The function of ``x`` is convex; it is piecewise of the form ``s x + r + a sqrt(1 + x^2)``
    between the kinks ``x = -Re c_i / Im c_i``, so the minimum is at a kink or at the one
    stationary point of a piece, and both are found in closed form.

    Parameters
    ----------
    m
        A square rank-one matrix (the rank is checked to 1e-9 of the largest singular value).
    real
        One flag per scalar block: ``True`` for a real perturbation, ``False`` for a complex one.

    Returns
    -------
    float
        mu, the reciprocal of the smallest structured ``max |delta_i|`` that makes ``I - M Delta``
        singular (0 if none does).

    Raises
    ------
    ValueError
        If ``m`` is not of rank one.

    References
    ----------
    P. M. Young, "The rank one mixed mu problem and 'Kharitonov-type' analysis", Automatica 30
    (1994) 1899-1911; thesis eq. 4.37-4.38 for the definition.
    """
    matrix = np.asarray(m, dtype=complex)
    singular_values = np.linalg.svd(matrix, compute_uv=False)
    if singular_values.size > 1 and singular_values[1] > 1e-9 * singular_values[0]:
        raise ValueError("rank_one_mu needs a rank-one matrix")
    c = np.diag(matrix)
    is_real = np.asarray(real, dtype=bool)
    complex_sum = float(np.sum(np.abs(c[~is_real])))
    re, im = c[is_real].real, c[is_real].imag

    def cost(x: float) -> float:
        return float(np.sum(np.abs(re + x * im)) + math.sqrt(1.0 + x * x) * complex_sum)

    kinks = np.sort(-re[im != 0] / im[im != 0])
    candidates = [0.0, *kinks.tolist()]
    edges = np.concatenate(([-np.inf], kinks, [np.inf]))
    for low, high in zip(edges[:-1], edges[1:]):
        inside = (0.0 if not (np.isfinite(low) or np.isfinite(high)) else
                  high - 1.0 if not np.isfinite(low) else
                  low + 1.0 if not np.isfinite(high) else 0.5 * (low + high))
        slope = float(np.sum(np.sign(re + inside * im) * im))
        if complex_sum > 0 and abs(slope) < complex_sum:
            ratio = slope / complex_sum
            stationary = -ratio / math.sqrt(1.0 - ratio * ratio)
            if low <= stationary <= high:
                candidates.append(stationary)
    return min(cost(x) for x in candidates)


@dataclass(frozen=True)
class DGScaling:
    """A D-G scaling of the mixed-mu upper bound of Fan, Tits and Doyle (1991) and what it
    certifies: ``beta`` is the smallest value with
    ``M^H D M + j (G M - M^H G) - beta^2 D <= 0``, so mu <= beta; ``d`` (positive) and ``g``
    (real, zero on complex blocks) are the diagonals of D and G."""

    d: np.ndarray
    g: np.ndarray
    beta: float


def dg_lmi_largest_eigenvalue(m: ArrayLike, d: ArrayLike, g: ArrayLike, beta: float) -> float:
    """The largest eigenvalue of ``M^H D M + j (G M - M^H G) - beta^2 D`` for diagonal D, G:
    negative means that D and G certify mu(M) < beta (Fan, Tits and Doyle, 1991).

    Parameters
    ----------
    m
        The square matrix M.
    d, g
        The diagonals of the scalings D (positive) and G (real, zero on complex blocks).
    beta
        The bound to certify.

    Returns
    -------
    float
        The largest eigenvalue of the (Hermitian part of the) LMI's matrix.
    """
    matrix = np.asarray(m, dtype=complex)
    d_matrix, g_matrix = np.diag(np.asarray(d, dtype=float)), np.diag(np.asarray(g, dtype=float))
    lmi = (matrix.conj().T @ d_matrix @ matrix + 1j * (g_matrix @ matrix - matrix.conj().T @ g_matrix)
           - beta**2 * d_matrix)
    return float(np.linalg.eigvalsh(0.5 * (lmi + lmi.conj().T))[-1])


def dg_beta(m: ArrayLike, d: ArrayLike, g: ArrayLike) -> float:
    """The bound that one pair D, G certifies: the smallest beta of
    :func:`dg_lmi_largest_eigenvalue` <= 0, from the generalized eigenvalue of the pencil.

    Parameters
    ----------
    m
        The square matrix M.
    d, g
        The diagonals of the scalings D (positive) and G (real).

    Returns
    -------
    float
        The certified upper bound on mu(M).
    """
    matrix = np.asarray(m, dtype=complex)
    d_vector = np.asarray(d, dtype=float)
    g_matrix = np.diag(np.asarray(g, dtype=float))
    d_half = np.diag(1.0 / np.sqrt(d_vector))
    pencil = d_half @ (matrix.conj().T @ np.diag(d_vector) @ matrix
                       + 1j * (g_matrix @ matrix - matrix.conj().T @ g_matrix)) @ d_half
    return math.sqrt(max(float(np.linalg.eigvalsh(0.5 * (pencil + pencil.conj().T))[-1]), 0.0))


def best_g_scaling(m: ArrayLike, real: ArrayLike, d: ArrayLike) -> DGScaling:
    """For a fixed D, the G (on the real blocks) that makes :func:`dg_beta` smallest.

    The bound is a quasi-convex function of G for fixed D, searched by Nelder-Mead from G = 0.

    Parameters
    ----------
    m
        The matrix, square.
    real
        One flag per scalar block, ``True`` for a real one (only those carry a G).
    d
        The diagonal of D, positive.

    Returns
    -------
    DGScaling
        D, the G found and the bound they certify.
    """
    import scipy.optimize

    is_real = np.asarray(real, dtype=bool)
    d_vector = np.asarray(d, dtype=float)

    def full(g_real: np.ndarray) -> np.ndarray:
        g = np.zeros(is_real.size)
        g[is_real] = g_real
        return g

    if not is_real.any():
        return DGScaling(d_vector, np.zeros(is_real.size), dg_beta(m, d_vector, full(np.zeros(0))))
    found = scipy.optimize.minimize(lambda g_real: dg_beta(m, d_vector, full(g_real)),
                                    np.zeros(int(is_real.sum())), method="Nelder-Mead",
                                    options={"xatol": 1e-12, "fatol": 1e-14, "maxiter": 20000})
    return DGScaling(d_vector, full(found.x), dg_beta(m, d_vector, full(found.x)))


# --- lower bounds ----------------------------------------------------------------------------

def _principal_minors(m: np.ndarray) -> tuple[np.ndarray, ...]:
    p1, p2, p3 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    p12 = m[..., 0, 0] * m[..., 1, 1] - m[..., 0, 1] * m[..., 1, 0]
    p13 = m[..., 0, 0] * m[..., 2, 2] - m[..., 0, 2] * m[..., 2, 0]
    p23 = m[..., 1, 1] * m[..., 2, 2] - m[..., 1, 2] * m[..., 2, 1]
    return p1, p2, p3, p12, p13, p23, np.linalg.det(m)


def _real_solutions(m: np.ndarray, delta1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All real (delta2, delta3) with det(I - M diag(delta)) = 0 for each delta1.

    ``m`` (F, 3, 3), ``delta1`` (F, G). Returns perturbations (F, G, 2, 3) and their infinity
    norms (F, G, 2), ``inf`` where the quadratic has no real root.
    """
    p1, p2, p3, p12, p13, p23, p123 = (x[:, None] for x in _principal_minors(m))
    a0 = 1.0 - p1 * delta1
    a1 = -p2 + p12 * delta1
    b0 = -p3 + p13 * delta1
    b1 = p23 - p123 * delta1
    # Im[(a0 + a1 d2) conj(b0 + b1 d2)] = 0, a real quadratic in d2.
    qa = np.imag(a1 * np.conj(b1))
    qb = np.imag(a0 * np.conj(b1)) + np.imag(a1 * np.conj(b0))
    qc = np.imag(a0 * np.conj(b0))
    disc = qb**2 - 4.0 * qa * qc
    root = np.sqrt(np.where(disc >= 0, disc, np.nan))
    with np.errstate(divide="ignore", invalid="ignore"):
        linear = -qc / qb
        d2 = np.stack([np.where(np.abs(qa) > 1e-14 * np.abs(qb), (-qb + root) / (2 * qa), linear),
                       np.where(np.abs(qa) > 1e-14 * np.abs(qb), (-qb - root) / (2 * qa), linear)],
                      axis=-1)
        a = a0[..., None] + a1[..., None] * d2
        b = b0[..., None] + b1[..., None] * d2
        d3 = np.real(-a / b)
    delta = np.stack([np.broadcast_to(delta1[..., None], d2.shape), d2, d3], axis=-1)
    # Where M is real (or the structure decouples) the imaginary condition vanishes identically:
    # then every delta_2 is admissible, and the best is searched on a grid |delta_2| <= |delta_1|.
    scale = np.abs(a0 * b0) + np.abs(a1 * b1) + np.abs(a0 * b1) + np.abs(a1 * b0)
    degenerate = (np.abs(qa) + np.abs(qb) + np.abs(qc)) <= 1e-12 * np.maximum(scale, 1e-300)
    if np.any(degenerate):
        fractions = np.linspace(-1.0, 1.0, 81)
        rows = np.nonzero(degenerate)
        d1 = delta1[rows]
        candidates = np.abs(d1)[:, None] * fractions[None, :]
        with np.errstate(divide="ignore", invalid="ignore"):
            d3c = np.real(-(a0[rows][:, None] + a1[rows][:, None] * candidates)
                          / (b0[rows][:, None] + b1[rows][:, None] * candidates))
        sizes = np.maximum(np.maximum(np.abs(d1)[:, None], np.abs(candidates)), np.abs(d3c))
        sizes = np.where(np.isfinite(sizes), sizes, np.inf)
        best = np.argmin(sizes, axis=1)
        pick = np.arange(best.size)
        chosen = np.stack([d1, candidates[pick, best], d3c[pick, best]], axis=-1)
        delta[rows] = chosen[:, None, :]
    size = np.max(np.abs(delta), axis=-1)
    size = np.where(np.isfinite(size), size, np.inf)
    return delta, size


@dataclass(frozen=True)
class RealLowerBound:
    """mu lower bound for three real scalars, with the perturbation that achieves it."""

    omega_rad_s: np.ndarray
    mu: np.ndarray
    delta: np.ndarray


def real_mu_lower_bound(m: np.ndarray, omega_rad_s: ArrayLike,
                        radius: float | np.ndarray = 50.0, points: int = 2001,
                        refinements: int = 4) -> RealLowerBound:
    """Exact destabilizing real perturbations of M = N11 (three real scalar blocks).

    For each frequency: over a grid of delta_1 in [-radius, radius], the real delta_2, delta_3 that
    make I - M diag(delta) singular (see module docs); the smallest in the infinity norm is kept
    and the grid is refined around it. ``mu = 1 / ||delta||_inf`` (0 where none is found).
    ``radius`` may be one value per frequency (three times 1 / mu_upper is a good choice: no
    solution is smaller than 1 / mu_upper).

    Parameters
    ----------
    m : numpy.ndarray
        M = N11 at each frequency, shape (frequencies, 3, 3).
    omega_rad_s : array_like
        The frequencies of ``m``, rad/s (stored in the result, not used).
    radius : float or numpy.ndarray, optional
        Half-width of the first grid of delta_1: one value, or one per frequency.
    points : int, optional
        Points of each grid of delta_1.
    refinements : int, optional
        How many times the grid is narrowed around the best perturbation found so far.

    Returns
    -------
    RealLowerBound
        mu at each frequency and the perturbation ``(delta_kt, delta_B, delta_k)`` that reaches
        it, shape (frequencies, 3) (NaN where none is found).
    """
    m = np.asarray(m, dtype=complex)
    frequencies = m.shape[0]
    centre = np.zeros(frequencies)
    half = np.broadcast_to(np.asarray(radius, dtype=float), (frequencies,)).copy()
    best_size = np.full(frequencies, np.inf)
    best_delta = np.full((frequencies, 3), np.nan)
    for _ in range(refinements + 1):
        grid = centre[:, None] + half[:, None] * np.linspace(-1.0, 1.0, points)[None, :]
        delta, size = _real_solutions(m, grid)
        flat = size.reshape(frequencies, -1)
        index = np.argmin(flat, axis=1)
        candidate = flat[np.arange(frequencies), index]
        better = candidate < best_size
        chosen = delta.reshape(frequencies, -1, 3)[np.arange(frequencies), index]
        best_size = np.where(better, candidate, best_size)
        best_delta = np.where(better[:, None], chosen, best_delta)
        found = np.isfinite(best_size)
        centre = np.where(found, best_delta[:, 0], centre)
        half = np.where(found, 4.0 * half / (points - 1), half)
    mu = np.where(np.isfinite(best_size), 1.0 / best_size, 0.0)
    return RealLowerBound(np.asarray(omega_rad_s, dtype=float), mu, best_delta)


def box_samples(levels: int = 3) -> np.ndarray:
    """Points of the unit box [-1, 1]^3: ``levels`` per axis (3: vertices, face and edge centres).

    Parameters
    ----------
    levels : int, optional
        Points per axis, evenly spaced from -1 to 1 (2: the vertices only).

    Returns
    -------
    numpy.ndarray
        The ``levels**3`` points, shape (levels**3, 3).
    """
    axis = np.linspace(-1.0, 1.0, levels)
    return np.array(list(itertools.product(axis, repeat=3)))


def worst_case_gain(n: np.ndarray, scale: float | np.ndarray,
                    samples: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Largest sigma_bar(F_u(N, scale diag(delta))) over box samples, per frequency.

    Returns the gains (F,) (or (F, len(scale)) for an array of scales) and the worst samples.

    Parameters
    ----------
    n : numpy.ndarray
        N(j omega) of :func:`interconnection`, shape (F, 6, 4).
    scale : float or numpy.ndarray
        The factor applied to every sample: one value, or a 1-D array of them.
    samples : numpy.ndarray or None, optional
        Normalized perturbations, shape (P, 3); ``None`` for ``box_samples(3)``.

    Returns
    -------
    gains : numpy.ndarray
        The largest gain of the performance channel over the samples, shape (F,) for one scale,
        (F, len(scale)) for an array.
    worst : numpy.ndarray
        The sample (unscaled) that reaches it, shape (F, 3) or (F, len(scale), 3).
    """
    samples = box_samples(3) if samples is None else samples
    scales = np.atleast_1d(np.asarray(scale, dtype=float))
    deltas = scales[:, None, None] * samples[None, :, :]
    flat = deltas.reshape(-1, 3)
    gains = np.linalg.norm(upper_lft(n, flat)[..., 0], axis=-1).reshape(n.shape[0], scales.size,
                                                                        samples.shape[0])
    worst = np.argmax(gains, axis=-1)
    value = np.take_along_axis(gains, worst[..., None], axis=-1)[..., 0]
    if np.ndim(scale) == 0:
        return value[:, 0], samples[worst[:, 0]]
    return value, samples[worst]


def rp_lower_bound(n: np.ndarray, scales: ArrayLike | None = None) -> np.ndarray:
    """A robust-performance mu lower bound from real box perturbations (main loop theorem).

    For a perturbation of size s whose performance gain is g(s), mu(N) >= min(1/s, g(s)); the
    largest such value over a grid of s, at the box's vertices, is returned per frequency.

    Parameters
    ----------
    n : numpy.ndarray
        N(j omega) of :func:`interconnection`, shape (F, 6, 4).
    scales : array_like or None, optional
        The grid of perturbation sizes s; ``None`` for 81 log-spaced from 0.05 to 20.

    Returns
    -------
    numpy.ndarray
        The lower bound at each frequency, shape (F,).
    """
    scales = np.geomspace(0.05, 20.0, 81) if scales is None else np.asarray(scales, float)
    gains, _ = worst_case_gain(n, scales, box_samples(2))
    return np.max(np.minimum(1.0 / scales[None, :], gains), axis=1)


# --- closed-loop poles for perturbed plants (vectorized) ------------------------------------

def closed_loop_matrices(p: ForcePlantParameters, uncertainty: Uncertainty,
                         controller: control.LTI, delta: ArrayLike) -> np.ndarray:
    """Closed-loop A matrices of the perturbed plants under unity feedback, shape (S, n, n).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    delta : array_like
        Normalized perturbations ``(delta_kt, delta_B, delta_k)``, shape (3,) or (S, 3).

    Returns
    -------
    numpy.ndarray
        The A matrices, shape (S, n, n) with n = 2 + the controller's order; the states are the
        force, its rate and the controller's states.
    """
    values = perturbed_parameters(p, uncertainty, np.atleast_2d(delta))
    c = p.lead_m / (2.0 * math.pi)
    k = control.ss(controller)
    ak, bk, ck, dk = (np.asarray(x, dtype=float) for x in (k.A, k.B, k.C, k.D))
    count = values["kt"].size
    nk = ak.shape[0]
    a = np.zeros((count, 2 + nk, 2 + nk))
    gain = values["k"] * c * values["kt"] / p.inertia_kg_m2
    a[:, 0, 1] = 1.0
    a[:, 1, 0] = -values["k"] * c**2 / p.inertia_kg_m2 - gain * dk[0, 0]
    a[:, 1, 1] = -values["B"] / p.inertia_kg_m2
    a[:, 1, 2:] = gain[:, None] * ck[0][None, :]
    a[:, 2:, 0] = -bk[:, 0][None, :]
    a[:, 2:, 2:] = ak[None, :, :]
    return a


def largest_real_part(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                      delta: ArrayLike) -> np.ndarray:
    """Largest real part of the closed-loop poles for each perturbation.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    delta : array_like
        Normalized perturbations ``(delta_kt, delta_B, delta_k)``, shape (3,) or (S, 3).

    Returns
    -------
    numpy.ndarray
        The largest real part of the poles of :func:`closed_loop_matrices`, 1/s, shape (S,);
        negative where the perturbed loop is stable.
    """
    return np.max(np.linalg.eigvals(closed_loop_matrices(p, uncertainty, controller,
                                                         delta)).real, axis=-1)


# --- the reports ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class StabilityReport:
    """robuststab in numbers: margins in percent of the modelled uncertainty."""

    omega_rad_s: np.ndarray
    mu_upper: np.ndarray
    mu_upper_complex: np.ndarray
    mu_lower: np.ndarray
    margin_lower_pct: float
    margin_upper_pct: float
    critical_frequency_rad_s: float
    destabilizing_delta: np.ndarray
    destabilizing_parameters: dict[str, float]
    destabilized_poles: np.ndarray


@dataclass(frozen=True)
class PerformanceReport:
    """robustperf in numbers."""

    omega_rad_s: np.ndarray
    mu_upper: np.ndarray
    mu_lower: np.ndarray
    nominal_performance: np.ndarray
    margin_lower_pct: float
    margin_upper_pct: float
    critical_frequency_rad_s: float
    worst_gain: float
    worst_gain_frequency_rad_s: float
    worst_gain_delta: np.ndarray


def robustness_grid(points: int = 500) -> np.ndarray:
    """Frequencies of the mu sweeps: 0.1 to 1e4 rad/s.

    Parameters
    ----------
    points : int, optional
        How many frequencies, log-spaced.

    Returns
    -------
    numpy.ndarray
        The frequencies, rad/s.
    """
    return freq.frequency_grid(1e-1, 1e4, points)


def _local_grid(omega: np.ndarray, index: int, points: int = 201) -> np.ndarray:
    """A dense grid spanning two coarse steps either side of ``omega[index]``."""
    low = omega[max(index - 2, 0)]
    high = omega[min(index + 2, omega.size - 1)]
    return np.geomspace(low, high, points)


def _merge(omega: np.ndarray, fine: np.ndarray, *pairs: tuple[np.ndarray, np.ndarray]):
    """Coarse and fine sweeps as one sorted sweep."""
    merged = np.concatenate([omega, fine])
    order = np.argsort(merged, kind="stable")
    return (merged[order],) + tuple(np.concatenate([a, b], axis=0)[order] for a, b in pairs)


def robust_stability(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                     weights: Weights, omega_rad_s: ArrayLike | None = None) -> StabilityReport:
    """mu of M = N11 for diag(delta_kt, delta_B, delta_k), and the robuststab report.

    A coarse sweep, then a dense one around its peak, then a denser one around the new peak:
    real mu peaks sharply at the frequency where a real perturbation puts closed-loop poles on
    the imaginary axis, and a peak missed between grid points would overstate the margin.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    weights : Weights
        The performance weights (M = N11 does not depend on them).
    omega_rad_s : array_like or None, optional
        The coarse grid, rad/s; ``None`` for :func:`robustness_grid`.

    Returns
    -------
    StabilityReport
        The bounds on the refined grid, the margins (100 over the peak of the upper bound and of
        the lower bound), the critical frequency and the destabilizing perturbation with its
        parameters and closed-loop poles.
    """
    omega = robustness_grid() if omega_rad_s is None else np.asarray(omega_rad_s, dtype=float)

    def sweep(grid: np.ndarray, points: int):
        m = interconnection(p, uncertainty, controller, weights, grid)[:, :3, :3]
        upper = mu_upper_bound(m, (1, 1, 1), (1, 1, 1), grid)
        lower = real_mu_lower_bound(m, grid, radius=3.0 / np.maximum(upper.mu, 1e-6),
                                    points=points)
        return m, upper.mu, lower.mu, lower.delta

    m, upper, lower, delta = sweep(omega, 301)
    for points in (151, 41):
        fine = _local_grid(omega, int(np.argmax(upper)), points)
        m_fine, upper_fine, lower_fine, delta_fine = sweep(fine, 1001)
        omega, m, upper, lower, delta = _merge(omega, fine, (m, m_fine), (upper, upper_fine),
                                               (lower, lower_fine), (delta, delta_fine))
    peak = int(np.argmax(lower))
    worst = delta[peak]
    values = perturbed_parameters(p, uncertainty, worst)
    poles = np.linalg.eigvals(closed_loop_matrices(p, uncertainty, controller, worst)[0])
    return StabilityReport(
        omega_rad_s=omega, mu_upper=upper, mu_upper_complex=complex_d_scaling_bound(m, (1, 1, 1)),
        mu_lower=lower, margin_lower_pct=100.0 / float(np.max(upper)),
        margin_upper_pct=100.0 / float(lower[peak]),
        critical_frequency_rad_s=float(omega[peak]), destabilizing_delta=worst,
        destabilizing_parameters={name: float(values[name]) for name in PARAMETERS},
        destabilized_poles=poles)


def performance_mu_upper_bound(n: np.ndarray, omega_rad_s: ArrayLike) -> UpperBound:
    """mu upper bound of N (eq. 4.39-4.40) for diag(delta_kt, delta_B, delta_k, Delta_p).

    The performance block maps the three weighted outputs back to the one reference: a 1 x 3
    full complex block. AB13MD needs square complex blocks, so N is padded with two zero columns;
    that leaves mu unchanged.

    Parameters
    ----------
    n : numpy.ndarray
        N(j omega) of :func:`interconnection`, shape (F, 6, 4).
    omega_rad_s : array_like
        The frequencies of ``n``, rad/s.

    Returns
    -------
    UpperBound
        The bound at each frequency, with the AB13MD scalings of the padded N.
    """
    n = np.asarray(n, dtype=complex)
    padded = np.concatenate([n, np.zeros((n.shape[0], 6, 2), dtype=complex)], axis=2)
    return mu_upper_bound(padded, (1, 1, 1, 3), (1, 1, 1, 2), omega_rad_s)


def robust_performance(p: ForcePlantParameters, uncertainty: Uncertainty,
                       controller: control.LTI, weights: Weights,
                       omega_rad_s: ArrayLike | None = None) -> PerformanceReport:
    """mu of N for diag(delta_kt, delta_B, delta_k, Delta_p), and the robustperf report.

    The upper bound is :func:`performance_mu_upper_bound`; a coarse sweep is refined around the
    peak of the worst-case gain.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    weights : Weights
        The performance weights W1, W2 and W3.
    omega_rad_s : array_like or None, optional
        The coarse grid, rad/s; ``None`` for :func:`robustness_grid`.

    Returns
    -------
    PerformanceReport
        On the refined grid: the upper bound, the lower bound of :func:`rp_lower_bound` and the
        nominal performance; the margins, the critical frequency, and the worst sampled gain
        (:func:`worst_case_gain`) with its frequency and perturbation.
    """
    omega = robustness_grid() if omega_rad_s is None else np.asarray(omega_rad_s, dtype=float)

    def sweep(grid: np.ndarray):
        n = interconnection(p, uncertainty, controller, weights, grid)
        upper = performance_mu_upper_bound(n, grid).mu
        gains, worst = worst_case_gain(n, 1.0, box_samples(5))
        return upper, rp_lower_bound(n), np.linalg.norm(n[:, 3:, 3], axis=1), gains, worst

    coarse = sweep(omega)
    fine_grid = _local_grid(omega, int(np.argmax(coarse[3])), 81)
    fine = sweep(fine_grid)
    omega, upper, lower, nominal, gains, worst = _merge(omega, fine_grid,
                                                        *zip(coarse, fine))
    worst_index = int(np.argmax(gains))
    peak = int(np.argmax(upper))
    return PerformanceReport(
        omega_rad_s=omega, mu_upper=upper, mu_lower=lower, nominal_performance=nominal,
        margin_lower_pct=100.0 / float(np.max(upper)),
        margin_upper_pct=100.0 / float(np.max(lower)),
        critical_frequency_rad_s=float(omega[peak]), worst_gain=float(gains[worst_index]),
        worst_gain_frequency_rad_s=freq.interpolated_peak_frequency(omega, gains),
        worst_gain_delta=worst[worst_index])


# --- brute force, for the cross-check -------------------------------------------------------

def brute_force_samples(levels: int) -> np.ndarray:
    """The perturbations the brute-force levels try: the box's vertices and a grid of ``levels``
    points per axis (:func:`box_samples`), each once.

    Parameters
    ----------
    levels : int
        Points per axis of the grid, besides the vertices.

    Returns
    -------
    numpy.ndarray
        The distinct normalized perturbations, sorted, shape (S, 3).
    """
    return np.unique(np.vstack([box_samples(2), box_samples(levels)]), axis=0)


def geometric_bisection(fails: Callable[[float], bool], bracket: tuple[float, float],
                        iterations: int) -> float:
    """Bisection on a scale at the geometric mean of its bracket: each step keeps the half in
    which ``fails`` changes from false (low end) to true (high end).

    Parameters
    ----------
    fails : callable
        ``fails(scale)``: whether the test fails at ``scale``.
    bracket : tuple of float
        The scales (low, high) the bisection starts from.
    iterations : int
        Bisection steps.

    Returns
    -------
    float
        The upper end of the final bracket.
    """
    low, high = bracket
    for _ in range(iterations):
        middle = math.sqrt(low * high)
        if fails(middle):
            high = middle
        else:
            low = middle
    return high


def brute_force_stability_level(p: ForcePlantParameters, uncertainty: Uncertainty,
                                controller: control.LTI, levels: int = 9,
                                bracket: tuple[float, float] = (0.1, 100.0),
                                iterations: int = 40) -> tuple[float, np.ndarray]:
    """The smallest scale of the uncertainty box at which a sampled plant is unstable.

    The box's vertices and a grid of ``levels`` points per axis are scaled; bisection on the
    scale finds where the first sample goes unstable. Returns the scale and that sample.

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    levels : int, optional
        Points per axis of the sampled grid, besides the box's vertices.
    bracket : tuple of float, optional
        The scales (low, high) the bisection starts from.
    iterations : int, optional
        Bisection steps (each at the geometric mean of the bracket).

    Returns
    -------
    scale : float
        The upper end of the final bracket; ``inf`` if every sample is stable at
        ``bracket[1]``.
    delta : numpy.ndarray
        The destabilizing sample, scaled by ``scale``, shape (3,); NaN when ``scale`` is
        ``inf``.
    """
    samples = brute_force_samples(levels)
    if np.all(largest_real_part(p, uncertainty, controller, bracket[1] * samples) < 0):
        return math.inf, np.full(3, np.nan)

    def unstable(scale: float) -> bool:
        return bool(np.any(largest_real_part(p, uncertainty, controller, scale * samples) >= 0))

    high = geometric_bisection(unstable, bracket, iterations)
    worst = samples[int(np.argmax(largest_real_part(p, uncertainty, controller, high * samples)))]
    return high, high * worst


def brute_force_performance_level(n: np.ndarray, levels: int = 7,
                                  bracket: tuple[float, float] = (0.05, 20.0),
                                  iterations: int = 40) -> float:
    """The scale s at which the worst sampled weighted norm reaches 1/s (robust performance).

    Parameters
    ----------
    n : numpy.ndarray
        N(j omega) of :func:`interconnection`, shape (F, 6, 4).
    levels : int, optional
        Points per axis of the sampled grid, besides the box's vertices.
    bracket : tuple of float, optional
        The scales (low, high) the bisection starts from.
    iterations : int, optional
        Bisection steps (each at the geometric mean of the bracket).

    Returns
    -------
    float
        s, the upper end of the final bracket (``bracket[1]`` if the norm stays below 1/s).
    """
    samples = brute_force_samples(levels)

    def fails(scale: float) -> bool:
        gain, _ = worst_case_gain(n, scale, samples)
        return bool(np.max(gain) * scale >= 1.0)

    return geometric_bisection(fails, bracket, iterations)


@dataclass(frozen=True)
class BruteForceLevels:
    """The brute-force cross-check of the mu margins: the scale of the uncertainty box at which a
    sampled plant first goes unstable (``stability``, with that perturbation), and at which the
    worst sampled weighted norm reaches one over the scale (``performance``)."""

    stability: float
    stability_delta: np.ndarray
    performance: float


def brute_force_levels(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                       weights: Weights, performance_omega_rad_s: ArrayLike) -> BruteForceLevels:
    """:func:`brute_force_stability_level` and :func:`brute_force_performance_level` as chapter 4.7
    runs them (25 bisections; the performance one on five levels per axis over the robust
    performance sweep's frequencies).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty.
    controller : control.LTI
        K.
    weights : Weights
        The performance weights.
    performance_omega_rad_s : array_like
        The frequencies of the robust-performance sweep.

    Returns
    -------
    BruteForceLevels
        Both levels.
    """
    level, delta = brute_force_stability_level(p, uncertainty, controller, iterations=25)
    n = interconnection(p, uncertainty, controller, weights, performance_omega_rad_s)
    return BruteForceLevels(float(level), np.asarray(delta, dtype=float),
                            float(brute_force_performance_level(n, levels=5, iterations=25)))


# --- delay as a dynamic uncertainty (section 4.7) ----------------------------------------------

def delay_weight(delay_s: float, omega_rad_s: ArrayLike) -> control.TransferFunction:
    """A first-order weight W_I(s) = c theta s / (1 + theta s / 2) whose magnitude covers the
    relative error of a delay theta, |exp(-j omega theta) - 1| <= |W_I(j omega)|, on the grid
    (Skogestad and Postlethwaite, section 7.4, on neglected delay): c is the smallest factor,
    from 1 up, that makes the cover hold at every grid frequency.

    Parameters
    ----------
    delay_s : float
        The delay theta, s.
    omega_rad_s : array_like
        The frequencies on which the cover must hold, rad/s.

    Returns
    -------
    control.TransferFunction
        W_I(s).
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    theta = float(delay_s)
    base = control.tf([theta, 0.0], [theta / 2.0, 1.0])
    error = np.abs(np.exp(-1j * omega * theta) - 1.0)
    ratio = error / np.abs(freq.siso_response(base, omega))
    return float(max(1.0, np.max(ratio))) * base


def delay_relative_error(delay_s: float, omega_rad_s: ArrayLike) -> np.ndarray:
    """The exact relative error of a delay theta, l_I(omega) = |exp(-j omega theta) - 1|
    (Skogestad and Postlethwaite, section 7.4.3): the smallest magnitude a complex
    multiplicative cover of the delay may have at each frequency, 2 |sin(omega theta / 2)|.

    Parameters
    ----------
    delay_s
        The delay theta, s.
    omega_rad_s
        Frequencies, rad/s.

    Returns
    -------
    numpy.ndarray
        l_I on the grid.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    return np.abs(np.exp(-1j * omega * float(delay_s)) - 1.0)


def interconnection_with_input_uncertainty(p: ForcePlantParameters, uncertainty: Uncertainty,
                                           controller: control.LTI,
                                           input_weight: control.LTI | ArrayLike,
                                           omega_rad_s: ArrayLike) -> np.ndarray:
    """M(j omega) for diag(delta_kt, delta_B, delta_k, delta_I), shape (frequencies, 4, 4): the
    parametric M = N11 of :func:`interconnection` with a complex multiplicative uncertainty at
    the plant's input, current = u (1 + W_I delta_I). Its own channel is z_I = u, w_I entering
    through W_I, so M[3, 3] = -W_I T. ``input_weight`` is a system or its values on the grid
    (mu is computed frequency by frequency, so a magnitude such as
    :func:`delay_relative_error` serves as well as a rational weight: the complex delta_I
    absorbs any phase).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty (relative uncertainty of kt, B and k).
    controller : control.LTI
        K, single-input single-output, in unity feedback.
    input_weight : control.LTI or array_like
        W_I as a system, or its values on ``omega_rad_s`` (one value or one per frequency).
    omega_rad_s : array_like
        The frequencies, rad/s.

    Returns
    -------
    numpy.ndarray
        M(j omega), complex, shape (frequencies, 4, 4).
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    loop = parametric_loop(p, uncertainty, controller, omega)
    w_i = (freq.siso_response(input_weight, omega) if isinstance(input_weight, control.LTI)
           else np.broadcast_to(np.asarray(input_weight, dtype=complex), omega.shape))
    m = np.empty((omega.size, 4, 4), dtype=complex)
    m[:, :3, :3] = loop.m
    m[:, :3, 3] = loop.g_zu * (w_i * loop.s)[:, None]
    m[:, 3, :3] = loop.u_w
    m[:, 3, 3] = -(loop.g_yu * loop.k * loop.s) * w_i
    return m


@dataclass(frozen=True)
class DelayRobustness:
    """Robust stability with the parameters and a delay: the mu upper bound for the parametric
    block alone, for the delay alone (|W_I T|, exact for one complex scalar) and for both
    (AB13MD, three real scalars and one complex), on ``omega_rad_s``."""

    omega_rad_s: np.ndarray
    mu_parametric: np.ndarray
    mu_delay: np.ndarray
    mu_both: np.ndarray

    def margin_pct(self, which: str) -> float:
        """100 / peak of ``parametric``, ``delay`` or ``both``.

        Parameters
        ----------
        which : str
            ``"parametric"``, ``"delay"`` or ``"both"``: the mu upper bound ``mu_<which>``.

        Returns
        -------
        float
            The robust-stability margin, in percent.
        """
        return 100.0 / float(np.max(getattr(self, f"mu_{which}")))


def delay_robustness(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                     input_weight: control.LTI | ArrayLike, omega_rad_s: ArrayLike,
                     mu_parametric: ArrayLike | None = None) -> DelayRobustness:
    """:class:`DelayRobustness` of a controller on a grid, for an input weight given as a system
    (:func:`delay_weight`) or as its magnitude on the grid (:func:`delay_relative_error`).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty.
    controller : control.LTI
        K.
    input_weight : control.LTI or array_like
        W_I as a system, or its magnitude on ``omega_rad_s``.
    omega_rad_s : array_like
        The frequency grid.
    mu_parametric : array_like or None, optional
        The parametric block's mu upper bound on the same grid, when already computed (it does
        not depend on the input weight).

    Returns
    -------
    DelayRobustness
        The three mu upper bounds on the grid.
    """
    omega = np.asarray(omega_rad_s, dtype=float)
    m = interconnection_with_input_uncertainty(p, uncertainty, controller, input_weight, omega)
    parametric = (mu_upper_bound(m[:, :3, :3], (1, 1, 1), (1, 1, 1), omega).mu
                  if mu_parametric is None else np.asarray(mu_parametric, dtype=float))
    both = mu_upper_bound(m, (1, 1, 1, 1), (1, 1, 1, 2), omega).mu
    return DelayRobustness(omega, parametric, np.abs(m[:, 3, 3]), both)


#: The delay section 4.7 analyses, in samples: half a sample for the hold, one for the computation.
DELAY_SAMPLES = 1.5


@dataclass(frozen=True)
class DelayStudy:
    """Section 4.7's delay: ``delay_s`` covered by the first-order weight :func:`delay_weight` and
    by the exact relative error :func:`delay_relative_error`, each analysed with
    :func:`delay_robustness` on ``omega_rad_s`` (1 rad/s to the Nyquist frequency);
    ``cover_ratio`` is the first-order cover's magnitude over the exact error."""

    delay_s: float
    omega_rad_s: np.ndarray
    cover_ratio: np.ndarray
    first_order: DelayRobustness
    exact: DelayRobustness


def delay_study(p: ForcePlantParameters, uncertainty: Uncertainty, controller: control.LTI,
                sample_time_s: float, points: int = 400) -> DelayStudy:
    """The delay of :data:`DELAY_SAMPLES` samples, under both covers (:class:`DelayStudy`).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The parametric uncertainty.
    controller : control.LTI
        K.
    sample_time_s : float
        The sample time.
    points : int, optional
        Frequencies of the log-spaced grid from 1 rad/s to the Nyquist frequency.

    Returns
    -------
    DelayStudy
        Both covers and their mu upper bounds.
    """
    delay_s = DELAY_SAMPLES * sample_time_s
    omega = np.logspace(0.0, np.log10(np.pi / sample_time_s), points)
    cover = delay_weight(delay_s, omega)
    exact_error = delay_relative_error(delay_s, omega)
    first_order = delay_robustness(p, uncertainty, controller, cover, omega)
    exact = delay_robustness(p, uncertainty, controller, exact_error, omega,
                             mu_parametric=first_order.mu_parametric)
    ratio = np.abs(freq.siso_response(cover, omega)) / exact_error
    return DelayStudy(float(delay_s), omega, ratio, first_order, exact)


def perturbed_plant_responses(p: ForcePlantParameters, uncertainty: Uncertainty,
                              deltas: ArrayLike, omega_rad_s: ArrayLike) -> np.ndarray:
    """P_p(j omega) for a batch of normalized perturbations, by closing the LFT of the uncertain
    plant (thesis Figures 4.27-4.29) with each diag(delta).

    Parameters
    ----------
    p : ForcePlantParameters
        The nominal plant.
    uncertainty : Uncertainty
        The relative uncertainties.
    deltas : array_like
        Normalized perturbations (kt, B, k), shape (samples, 3).
    omega_rad_s : array_like
        The frequencies, rad/s, shape (n,).

    Returns
    -------
    numpy.ndarray
        The perturbed plants' responses, shape (samples, n).
    """
    from fes.lti import lft

    deltas = np.atleast_2d(np.asarray(deltas, dtype=float))
    omega = np.atleast_1d(np.asarray(omega_rad_s, dtype=float))
    response = freq.frequency_response(uncertain_plant(p, uncertainty), omega)
    blocks = np.zeros((deltas.shape[0], 1, 3, 3))
    blocks[:, 0, [0, 1, 2], [0, 1, 2]] = deltas
    return lft.upper_lft_response(response[None], blocks)[..., 0, 0]
