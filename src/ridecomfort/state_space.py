"""First-order (state-space) form of a linear model whose network elements have internal nodes
without inertance or without stiffness, for the modal and the time engines.

A network element (:class:`~ridecomfort.model.NetworkTerm`) adds its internal nodes as DOFs.
Per configuration each node is one of four kinds, from the diagonals of M, C, K (all three are
sums of non-negative multiples of a a^T, so a zero diagonal entry means a zero row):

* ``SECOND`` -- inertance and stiffness: an ordinary second-order DOF (position and velocity);
* ``VELOCITY`` -- inertance, no spring (the series inerter's damper-inerter midpoint, Ning's
  device): its position never acts, so only its velocity is a state (keeping the position would
  add a free integrator, lambda = 0, that no force restores);
* ``FIRST`` -- no inertance, a damper (a Maxwell element's node): a first-order state, its rate
  given by the node's force balance C_ff z' = ... (C_ff positive definite is required);
* ``STATIC`` -- springs only: condensed exactly (the Schur complement of K_ss in K and Kf).

The body coordinates are ``SECOND``. With M partitioned into the massive set ``m`` (SECOND and
VELOCITY) and the first-order set ``f`` (after static condensation; M_mf = 0, Mf_f = 0):

    M_mm v' + C_mm v + C_mf z' + K_m2 q_2 + K_mf z = Kf_m u + Cf_m u' + Mf_m u''
              C_fm v + C_ff z' + K_f2 q_2 + K_ff z = Kf_f u + Cf_f u'

so that with x = (q_2, v, z): x' = A x + B_0 u + B_1 u' + B_2 u'', exactly (no approximation;
z' is eliminated from the first block with C_ff^-1). Undamped, unforced free motions of the
bodies (the vehicle's fore-aft roll) are removed first, as in the second-order modal engine
(:mod:`ridecomfort.frf_engines`), by a basis of their M-orthogonal complement.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import UnstableModelError

__all__ = ["SECOND", "VELOCITY", "FIRST", "STATIC", "node_kinds", "FirstOrderSystem",
           "first_order_system", "SmoothInputSystem", "smooth_input_system"]

SECOND, VELOCITY, FIRST, STATIC = 0, 1, 2, 3
_KIND_NAMES = {SECOND: "second-order", VELOCITY: "velocity-only", FIRST: "first-order",
               STATIC: "static"}


def _internal_index(model) -> np.ndarray:
    index = {d: i for i, d in enumerate(model.dofs)}
    return np.array([index[n] for n in model.internal_dofs], dtype=int)


def node_kinds(model, M: np.ndarray, C: np.ndarray, K: np.ndarray) -> np.ndarray:
    """Per configuration, the kind of each network node (SECOND, VELOCITY, FIRST, STATIC).

    Refuses, naming the node, one that nothing holds in some configuration (no spring, damper
    or inerter with a non-zero value) or that only inerters hold.

    Parameters
    ----------
    model : LinearModel
        The model (its :attr:`~ridecomfort.model.LinearModel.networks`).
    M, C, K : ndarray
        Mass [kg], damping [N s/m] and stiffness [N/m] matrices, (b, n, n).

    Returns
    -------
    ndarray of int, (b, n_internal)
    """
    idx = _internal_index(model)
    if not idx.size:
        return np.zeros((M.shape[0], 0), dtype=int)
    m = np.diagonal(M, axis1=-2, axis2=-1)[:, idx] > 0
    c = np.diagonal(C, axis1=-2, axis2=-1)[:, idx] > 0
    k = np.diagonal(K, axis1=-2, axis2=-1)[:, idx] > 0
    bad = ~(k | c)
    if bad.any():
        j, i = np.argwhere(bad)[0]
        held = "only by inerters" if m[j, i] else "by nothing"
        raise UnstableModelError(f"{model.name}: network node {model.internal_dofs[i]!r} is "
                                 f"held {held} (its springs and dampers are 0 in configuration "
                                 f"{j}): its motion is free; give it a spring or a damper > 0")
    return np.where(m, np.where(k, SECOND, VELOCITY), np.where(c, FIRST, STATIC))


@dataclass(frozen=True)
class FirstOrderSystem:
    """x' = A x + sum_d B[d] u^(d), outputs y = Cx x + Cu u [m] (displacement outputs).

    Attributes
    ----------
    A : ndarray
        State matrix [1/s], (b, ns, ns).
    B : tuple of ndarray
        Input matrices of u [m], u' [m/s], u'' [m/s^2] (orders 0, 1, 2), each (b, ns, m), in
        [state unit / s per input unit].
    Cx : ndarray
        Output rows on the state [-] (displacement outputs read positions), (b, n_out, ns).
    Cu : ndarray
        Output feedthrough of u [-], (b, n_out, m) (a static node's share).
    positions : int
        Number of position states q_2 at the start of x (velocities follow).
    Q, Qu : ndarray
        Every DOF's position q = Q x + Qu u [m or rad per state unit, per m of road], (b, n,
        ns) and (b, n, m); zero rows for a velocity-only node (no position state).
    Qv : ndarray
        Every massive DOF's velocity q' = Qv x [-], (b, n, ns); zero rows for first-order and
        static nodes (their velocity is the derivative of their position).
    kinds : ndarray of int
        Every DOF's kind (SECOND, VELOCITY, FIRST, STATIC), (n,).
    """

    A: np.ndarray
    B: tuple
    Cx: np.ndarray
    Cu: np.ndarray
    positions: int
    Q: np.ndarray | None = None
    Qu: np.ndarray | None = None
    Qv: np.ndarray | None = None
    kinds: np.ndarray | None = None


def _solve_or_refuse(X, Y, model, what: str):
    try:
        return np.linalg.solve(X, Y)
    except np.linalg.LinAlgError:
        raise UnstableModelError(f"{model.name}: {what}") from None


def first_order_system(model, mats, kinds: np.ndarray, Cq: np.ndarray, Cu: np.ndarray,
                       phi: np.ndarray | None = None) -> FirstOrderSystem:
    """The exact first-order form of configurations that share the node ``kinds``.

    Parameters
    ----------
    model : LinearModel
        The model (names for messages, :attr:`internal_dofs`).
    mats : Matrices
        Flattened matrices of those configurations, (b, n, n) and (b, n, m).
    kinds : ndarray of int
        The node kinds shared by those configurations, (n_internal,) (:func:`node_kinds`).
    Cq : ndarray
        Output rows on q [-] (an output [m] per DOF [m]), (n_out, n).
    Cu : ndarray
        Output rows on u [-] (an output [m] per road input [m]), (n_out, m).
    phi : ndarray, optional
        Free motions to remove [m per unit amplitude], (b, n, r), zero on the network nodes;
        undamped and unforced (the caller checks).

    Returns
    -------
    FirstOrderSystem
    """
    n = mats.M.shape[-1]
    b = mats.M.shape[0]
    kind = np.full(n, SECOND)
    kind[_internal_index(model)] = kinds
    sets = {k: np.flatnonzero(kind == k) for k in (SECOND, VELOCITY, FIRST, STATIC)}
    keep = np.flatnonzero(kind != STATIC)
    full_kind = kind.copy()
    Xr = Xu = None
    M, C, K = mats.M, mats.C, mats.K
    Kf, Cf, Mf = mats.Kf, mats.Cf, mats.Mf
    Cq_b = np.broadcast_to(Cq, (b,) + Cq.shape)
    Cu_b = np.broadcast_to(Cu, (b,) + Cu.shape).copy()
    s = sets[STATIC]
    if s.size:                  # q_s = K_ss^-1 (Kf_s u - K_sr q_r): exact static condensation
        K_rs = K[:, keep][:, :, s]
        X = _solve_or_refuse(K[:, s][:, :, s], np.concatenate(
            [np.swapaxes(K_rs, -1, -2), Kf[:, s]], axis=-1), model,
            "a network node held by springs only has no static position")
        Xr, Xu = X[..., :keep.size], X[..., keep.size:]
        K = K[:, keep][:, :, keep] - K_rs @ Xr
        Kf = Kf[:, keep] - K_rs @ Xu
        Cq_s = Cq_b[:, :, s]
        Cu_b = Cu_b + Cq_s @ Xu
        Cq_b = Cq_b[:, :, keep] - Cq_s @ Xr
        M, C = M[:, keep][:, :, keep], C[:, keep][:, :, keep]
        Cf, Mf = Cf[:, keep], Mf[:, keep]
        kind = kind[keep]
    two = np.flatnonzero(kind == SECOND)
    vel = np.flatnonzero(kind == VELOCITY)
    fo = np.flatnonzero(kind == FIRST)
    if np.any(Cq_b[:, :, vel]):
        raise UnstableModelError(f"{model.name}: an output reads the position of a network "
                                 "node without a spring, which is not a state")
    # basis of the second-order positions, with the free motions removed
    T = np.broadcast_to(np.eye(two.size), (b, two.size, two.size))
    if phi is not None and phi.shape[-1]:
        ph = phi[:, two]
        Q, _ = np.linalg.qr(M[:, two][:, :, two] @ ph, mode="complete")
        T = Q[..., ph.shape[-1]:]
    n2 = T.shape[-1]
    nm = n2 + vel.size
    # P maps (r_2, v-nodes, z) to the kept DOFs (block diagonal: partition preserved)
    P = np.zeros((b, kind.size, nm + fo.size))
    P[:, two[:, None], np.arange(n2)[None, :]] = T
    P[:, vel, n2 + np.arange(vel.size)] = 1.0
    P[:, fo, nm + np.arange(fo.size)] = 1.0
    Pt = np.swapaxes(P, -1, -2)
    M, C, K = Pt @ M @ P, Pt @ C @ P, Pt @ K @ P
    Kf, Cf, Mf = Pt @ Kf, Pt @ Cf, Pt @ Mf
    Cq_b = Cq_b @ P
    mm, ff = slice(0, nm), slice(nm, nm + fo.size)
    if fo.size:
        try:
            np.linalg.cholesky(C[:, ff, ff])
        except np.linalg.LinAlgError:
            raise UnstableModelError(
                f"{model.name}: massless network nodes are joined to the rest by springs only "
                "through a damper between them; combine the springs in series") from None
        Y = np.linalg.solve(C[:, ff, ff], np.concatenate(
            [C[:, ff, mm], K[:, ff, :n2], K[:, ff, ff], Kf[:, ff], Cf[:, ff]], axis=-1))
        cut = np.cumsum([nm, n2, fo.size, Kf.shape[-1]])
        XC, XK2, XKf, XU0, XU1 = np.split(Y, cut, axis=-1)
        Cmf = C[:, mm, ff]
        Ct = C[:, mm, mm] - Cmf @ XC
        Kt2 = K[:, mm, :n2] - Cmf @ XK2
        Ktf = K[:, mm, ff] - Cmf @ XKf
        U0 = Kf[:, mm] - Cmf @ XU0
        U1 = Cf[:, mm] - Cmf @ XU1
    else:
        Ct, Kt2, Ktf = C[:, mm, mm], K[:, mm, :n2], K[:, mm, nm:nm]
        U0, U1 = Kf[:, mm], Cf[:, mm]
    U2 = Mf[:, mm]
    m_in = Kf.shape[-1]
    Z = _solve_or_refuse(M[:, mm, mm], np.concatenate([Kt2, Ct, Ktf, U0, U1, U2], axis=-1),
                         model, "the mass matrix of the massive coordinates is singular")
    cut = np.cumsum([n2, nm, fo.size, m_in, m_in])
    ZK2, ZC, ZKf, Z0, Z1, Z2 = np.split(Z, cut, axis=-1)
    ns = n2 + nm + fo.size
    A = np.zeros((b, ns, ns))
    A[:, :n2, n2:n2 + n2] = np.eye(n2)                  # q_2' = v_2 (the first n2 velocities)
    A[:, n2:n2 + nm, :n2] = -ZK2
    A[:, n2:n2 + nm, n2:n2 + nm] = -ZC
    A[:, n2:n2 + nm, n2 + nm:] = -ZKf
    B = [np.zeros((b, ns, m_in)) for _ in range(3)]
    B[0][:, n2:n2 + nm], B[1][:, n2:n2 + nm], B[2][:, n2:n2 + nm] = Z0, Z1, Z2
    if fo.size:
        A[:, n2 + nm:, :n2] = -XK2
        A[:, n2 + nm:, n2:n2 + nm] = -XC
        A[:, n2 + nm:, n2 + nm:] = -XKf
        B[0][:, n2 + nm:], B[1][:, n2 + nm:] = XU0, XU1
    Cx = np.zeros((b, Cq.shape[0], ns))
    Cx[:, :, :n2] = Cq_b[:, :, :n2]
    Cx[:, :, n2 + nm:] = Cq_b[:, :, nm:]
    # every DOF's position and (massive ones') velocity on the state
    Q = np.zeros((b, n, ns))
    Qu = np.zeros((b, n, m_in))
    Qv = np.zeros((b, n, ns))
    Q[:, keep[two], :n2] = T
    Q[:, keep[fo], n2 + nm + np.arange(fo.size)] = 1.0
    Qv[:, keep[two], n2:n2 + n2] = T
    Qv[:, keep[vel], n2 + n2 + np.arange(vel.size)] = 1.0
    if s.size:                                     # q_s = Xu u - Xr q_kept
        Q[:, s] = -Xr @ Q[:, keep]
        Qu[:, s] = Xu
    return FirstOrderSystem(A, tuple(B), Cx, Cu_b, n2, Q, Qu, Qv, full_kind)


@dataclass(frozen=True)
class SmoothInputSystem:
    """x~' = A x~ + B u with x = x~ + P u: a :class:`FirstOrderSystem` without road rates.

    With x' = A x + B_0 u + B_1 u' (no B_2: no inerter to the road), the state x~ = x - B_1 u
    obeys x~' = A x~ + (B_0 + A B_1) u, exactly: the road's rate no longer enters, so a
    first-order-hold discretisation of u is exact for a piecewise-linear road.

    Attributes
    ----------
    A : ndarray
        State matrix [1/s], (ns, ns).
    B : ndarray
        Input matrix [state unit / s per m], (ns, m).
    P : ndarray
        x = x~ + P u [state unit per m], (ns, m).
    system : FirstOrderSystem
        The system it came from (one configuration, batch of 1).
    """

    A: np.ndarray
    B: np.ndarray
    P: np.ndarray
    system: FirstOrderSystem


def smooth_input_system(model, mats) -> SmoothInputSystem:
    """The first-order form of one configuration with the road's rate moved into the state.

    Parameters
    ----------
    model : LinearModel
        One configuration (no batch).
    mats : Matrices
        Its matrices [kg, N s/m, N/m; N/m, N s/m, kg per m of road], (n, n) and (n, m).

    Returns
    -------
    SmoothInputSystem

    Raises
    ------
    UnstableModelError
        If an inerter acts on a road input (Mf != 0): its force follows the road's
        acceleration, impulses for a sampled road.
    """
    from .model import Matrices

    flat = Matrices(*(np.reshape(x, (1,) + np.shape(x)[-2:]) for x in
                      (mats.M, mats.C, mats.K, mats.Kf, mats.Cf, mats.Mf)))
    kinds = node_kinds(model, flat.M, flat.C, flat.K)[0]
    Cq, Cu = model.output_matrices()
    fos = first_order_system(model, flat, kinds, Cq, Cu)
    A, (B0, B1, B2) = fos.A[0], (b[0] for b in fos.B)
    if np.any(B2):
        raise UnstableModelError(
            f"{model.name}: an inerter on a road input forces the vehicle through the road's "
            "acceleration, a train of impulses for a sampled road; the time-domain run cannot "
            "take it (use 'ridecomfort evaluate')")
    return SmoothInputSystem(A, B0 + A @ B1, B1, fos)
