"""The FRF solvers of the frequency engine: model checks, free-mode removal, and the direct,
modal and pair-form solutions of (K - w^2 M + j w C) X = F(w) with their output responses.

A *form* holds what one engine precomputes per configuration (the matrices for the direct solve;
eigenvalues, modal output rows and modal forcing for the modal and pair forms); its *response*
gives the outputs (or their |Y|^2) on any frequency grid. :mod:`ridecomfort.frequency` chooses the
forms, integrates the responses and checks them (:mod:`ridecomfort.solve_accuracy`); see its
docstring for the method.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from . import modification, state_space
from .batching import block_size
from .causes import _because
from .errors import UnstableModelError
from .model import LinearModel, Matrices

__all__ = ["MAX_MODAL_CONDITION"]

#: Largest eigenvalue condition number |y_k| |v_k| / |y_k^T v_k| the modal engine accepts; above
#: it (a near-defective mode, e.g. a critically damped one) the configuration is solved
#: directly. Round-off in the modal sum grows like cond * eps, so 1e6 keeps it near 1e-10
#: relative; the thesis vehicle's modes have cond < 100.
MAX_MODAL_CONDITION = 1e6

# Largest relative residual |V P - [0; M^-1 G]| accepted for the modal forcing P.
_RESIDUAL_TOL = 1e-8
# A mode of K is free if its eigenvalue is below this fraction of the largest [-].
_FREE_TOL = 1e-10
# A free mode is damped or road-forced if C phi or phi^T (Kf, Cf, Mf) exceeds this fraction of
# the matrix's largest entry [-]; then removing it would not be exact.
_COUPLING_TOL = 1e-9
# Configurations x frequencies per block of the modal frequency sweep. The (block, modes, chunk)
# complex work arrays stay in cache (~0.4 MB), and every matrix product stays below the size at
# which OpenBLAS spreads a product over threads (m n k ~ 2.6e5 counting complex as 4): such
# small products ran ~2.6x slower threaded than on one core here. The engine parallelises over
# configurations instead.
_BLOCK = 8
_FREQ_CHUNK = 256
# The pair form's work arrays are real and half as many per mode: 512 frequencies a chunk (one
# chunk for the usual level-0 grid) measured ~6 % faster than 256 here.
_PAIR_FREQ_CHUNK = 512
# Elements of one batched complex direct solve (keeps memory ~ 100 MB).
_CHUNK_ELEMENTS = 6_000_000


# ---------------------------------------------------------------------- validation, free modes
def _flatten(mats: Matrices) -> Matrices:
    """The matrices with the batch flattened to one leading axis: (b, n, n) and (b, n, m)."""
    n, m = mats.M.shape[-1], mats.Kf.shape[-1]
    sq = [X.reshape((-1, n, n)) for X in (mats.M, mats.C, mats.K)]
    rect = [X.reshape((-1, n, m)) for X in (mats.Kf, mats.Cf, mats.Mf)]
    return Matrices(*sq, *rect)


def _take(mats: Matrices, idx) -> Matrices:
    return Matrices(*(X[idx] for X in (mats.M, mats.C, mats.K, mats.Kf, mats.Cf, mats.Mf)))


def _shared_stiffness_pattern(model: LinearModel, b: int):
    """sum over struts with k > 0 of a a^T (n, n), if every configuration has that null space.

    K = sum_i k_i a_i a_i^T with k_i >= 0, so null(K) = {x : a_i . x = 0 for every strut with
    k_i > 0}. If no strut geometry a_i is batched and every stiffness is > 0 in all
    configurations or in none, that set is the batch's common null space; it is computed from
    this unit-stiffness pattern, so it does not depend on which configurations share the batch.
    Returns None otherwise. (Used for single configurations too, so that a configuration's result
    is the same alone or in a batch.)
    """
    index = {d: i for i, d in enumerate(model.dofs)}
    pattern = np.zeros((model.n_dofs, model.n_dofs))
    for s in model.struts:
        if any(np.ndim(v) for v in s.dofs.values()):
            return None
        positive = np.asarray(s.k, dtype=float) > 0
        if positive.ndim and positive.any() != positive.all():
            return None
        if positive.all():
            a = np.zeros(model.n_dofs)
            for name, value in s.dofs.items():
                a[index[name]] += float(value)
            pattern += np.outer(a, a)
    return pattern


def _free_modes(model: LinearModel, K: np.ndarray) -> list:
    """Free modes of K (b, n, n) as groups [(idx, phi (len(idx), n, r))], K phi = 0.

    A mode is free if its eigenvalue is < 1e-10 of the largest. When the batch shares its null
    space (:func:`_shared_stiffness_pattern`) one eigendecomposition serves all; otherwise every
    configuration gets its own and they are grouped by r.
    """
    b = K.shape[0]
    pattern = _shared_stiffness_pattern(model, b)
    if pattern is not None:
        w, U = np.linalg.eigh(pattern)
        phi = U[:, w <= _FREE_TOL * np.max(np.abs(w))]
        return [(np.arange(b), np.broadcast_to(phi, (b,) + phi.shape))]
    w, U = np.linalg.eigh(K)
    r = np.sum(w <= _FREE_TOL * np.max(np.abs(w), axis=-1, keepdims=True), axis=-1)
    # eigh sorts ascending and K >= 0, so the free modes are the first r columns
    return [(idx, U[idx][..., :rr]) for rr in np.unique(r) for idx in [np.flatnonzero(r == rr)]]


def _free_mode_coupling(mats: Matrices, idx, phi: np.ndarray) -> np.ndarray:
    """Per configuration of ``idx``: is a free mode phi damped (C phi != 0) or forced by the road
    (phi^T Kf, phi^T Cf or phi^T Mf != 0)? Then the modal reduction would not be exact."""
    bad = np.zeros(len(idx), dtype=bool)
    if phi.shape[-1] == 0:
        return bad
    phit = np.swapaxes(phi, -1, -2)
    for G in (mats.Kf, mats.Cf, mats.Mf):
        G = G[idx]
        forced = np.abs(phit @ G).max(axis=(-1, -2))
        bad |= forced > _COUPLING_TOL * (np.abs(G).max(axis=(-1, -2)) + 1e-300)
    C = mats.C[idx]
    damped = np.linalg.norm(C @ phi, axis=-2).max(axis=-1)
    bad |= damped > _COUPLING_TOL * (np.abs(C).max(axis=(-1, -2)) + 1e-300)
    return bad


def _passive_by_construction(model: LinearModel) -> bool:
    """All masses, stiffnesses, dampings and inertances >= 0: then M, C, K are symmetric and C, K
    positive semidefinite by construction (sums of non-negative multiples of a a^T)."""
    if model.preloads:          # geometric stiffness may be negative: check K itself
        return False
    values = [t.mass for t in model.inertias]
    for s in model.struts:
        values += [s.k, s.c, s.b]
    return all(np.all(np.asarray(v, dtype=float) >= 0) for v in values)


def _validate(model: LinearModel, mats: Matrices, index=None) -> None:
    """:meth:`LinearModel.validate` on flattened matrices, cheaply on the usual path.

    ``validate`` checks that M, C, K are symmetric, M positive definite and C, K positive
    semidefinite. For a model that is passive by construction the first and last hold by
    construction, so only the Cholesky factorisation of M is left (~1 us per configuration
    instead of ~25); any other model goes through ``model.validate`` itself, so the error raised
    is exactly its message. Matrices that overflowed, and a mass matrix that is positive definite
    in exact arithmetic (every mass > 0) but not in double precision (an inertance of 1e300 kg),
    are refused naming the parameter that causes it (``index``: the configurations' indices in
    the model's batch, for that name).
    """
    finite = np.logical_and.reduce([np.isfinite(X).all(axis=(-1, -2)) for X in
                                    (mats.M, mats.C, mats.K, mats.Kf, mats.Cf, mats.Mf)])
    if not finite.all():
        j = int(np.flatnonzero(~finite)[0])
        raise UnstableModelError(f"{model.name}: assembling M, C, K overflows double precision"
                                 f"{_because(model, j, index)}")
    if model.networks:
        state_space.node_kinds(model, mats.M, mats.C, mats.K)     # refuses a node held by nothing
    if not _passive_by_construction(model):
        model.validate(mats)
        return
    try:
        np.linalg.cholesky(model.mass_for_factorisation(mats.M))
        return
    except np.linalg.LinAlgError:
        pass
    d = np.diagonal(mats.M, axis1=-2, axis2=-1)
    if not _mass_spans_every_dof(model) or np.any(d <= 0):
        model.validate(mats)
        raise UnstableModelError(f"{model.name}: mass matrix is not positive definite")
    # every mass > 0, every DOF carries mass, every inertance >= 0: M is positive definite in
    # exact arithmetic, so a failed factorisation is round-off: some entries swamp the others
    spread = d.max(axis=-1) / np.maximum(d.min(axis=-1), 1e-300)
    j = int(np.argmax(spread))
    raise UnstableModelError(f"{model.name}: mass matrix is positive definite but numerically "
                             f"singular (its diagonal spans {spread[j]:.0e})"
                             f"{_because(model, j, index)}")


def _mass_spans_every_dof(model: LinearModel) -> bool:
    """Do the inertia terms' velocity forms (with masses > 0) span every DOF? Then M (those
    terms plus inertances >= 0) is positive definite in exact arithmetic. False if unknown
    (batched geometry or masses)."""
    if any(np.ndim(v) for t in model.inertias for v in t.velocity.values()):
        return False
    if any(np.any(np.asarray(t.mass, dtype=float) <= 0) for t in model.inertias):
        return False
    index = {d: i for i, d in enumerate(model.dofs)}
    rows = np.zeros((len(model.inertias), model.n_dofs))
    for r, t in enumerate(model.inertias):
        for name, value in t.velocity.items():
            rows[r, index[name]] += float(value)
    return bool(np.linalg.matrix_rank(rows) == model.n_dofs)


# ----------------------------------------------------------------------------------- forms
@dataclass(frozen=True)
class _Forcing:
    """Road forcing F = sum_d (j w)^d G_d e of orders d in ``orders`` (0: Kf, 1: Cf, 2: Mf)."""

    orders: tuple
    G: tuple           # (b, n, m) each

    @classmethod
    def of(cls, mats: Matrices) -> "_Forcing":
        parts = ((0, mats.Kf), (1, mats.Cf), (2, mats.Mf))
        kept = [(d, G) for d, G in parts if d == 0 or np.any(G)]
        return cls(tuple(d for d, _ in kept), tuple(G for _, G in kept))

    def take(self, idx) -> "_Forcing":
        return _Forcing(self.orders, tuple(G[idx] for G in self.G))


@dataclass(frozen=True)
class _DirectForm:
    """Configurations ``idx`` solved directly: their M, C, K [kg, N s/m, N/m] and forcing."""

    idx: np.ndarray
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    forcing: _Forcing


@dataclass(frozen=True)
class _ModalForm:
    """Configurations ``idx`` in modal form, X_out(w) = L diag(1/(jw - lam)) sum_d (jw)^d P_d e(w).

    ``lam`` (b, k) eigenvalues [rad/s]; ``L`` (b, n_out, k) outputs of each mode [m per modal
    unit]; ``P`` (b, k, m) per forcing order in ``orders``.
    """

    idx: np.ndarray
    lam: np.ndarray
    L: np.ndarray
    orders: tuple
    P: tuple


@dataclass(frozen=True)
class _PairForm:
    """Configurations ``idx`` whose modes all come in complex-conjugate pairs, in real pair form.

    A pair lam = a + j b (b > 0), lam* with output column l and forcing rows p_d (their
    conjugates for lam*) contributes l g / (jw - lam) + l* g' / (jw - lam*), with
    g = sum_d (jw)^d p_d e and g' = sum_d (jw)^d p_d* e. Writing U, W for the sums with Re p_d,
    Im p_d (so g = U + j W, g' = U - j W) and s = jw - a, the two terms add up to

        2 (Re l (s U - b W) - Im l (b U + s W)) / D,    D = (jw - lam)(jw - lam*)
                                                          = |lam|^2 - w^2 - 2 a j w,

    one reciprocal per pair instead of one per mode. s U - b W and -(b U + s W) are real
    combinations of (jw)^i e, i = 0 .. max(d) + 1, so both sides of the modal sum are real
    matrices acting on complex vectors: half the arithmetic of the complex modal form.

    ``a``, ``mag2`` (b, h): Re lam [1/s] and |lam|^2 [1/s^2] of the upper half of each pair;
    ``R`` (b, 2h, powers * m) real: rows s U - b W then -(b U + s W), columns (jw)^i e_n in
    blocks of i; ``Lr`` (b, n_out, 2h) real: 2 [Re l, Im l].
    """

    idx: np.ndarray
    a: np.ndarray
    mag2: np.ndarray
    R: np.ndarray
    Lr: np.ndarray
    powers: int


def _conjugate_pairs(lam: np.ndarray) -> np.ndarray:
    """Per configuration: do the eigenvalues (b, k) come as LAPACK's pairs lam_2i = a + j b,
    lam_2i+1 = a - j b with b > 0 (no real eigenvalue, i.e. no overdamped mode)?"""
    if lam.shape[-1] % 2:
        return np.zeros(lam.shape[0], dtype=bool)
    upper, lower = lam[:, 0::2], lam[:, 1::2]
    return np.all(upper.imag > 0, axis=-1) & np.all(lower == np.conj(upper), axis=-1)


def _pair_form(idx, lam, L, orders, P) -> _PairForm:
    """The :class:`_PairForm` from the first mode of every conjugate pair: eigenvalues ``lam``
    (b, h), output columns ``L`` (b, n_out, h) and forcing rows ``P`` (b, h, m) per order.

    The second mode of a pair is the exact conjugate of the first (LAPACK builds its
    eigenvector so), hence so are its output column and forcing rows.
    """
    a, b = lam.real, lam.imag
    h, m = a.shape[-1], P[0].shape[-1]
    powers = max(orders) + 2
    R = np.zeros((lam.shape[0], 2, h, powers, m))
    ac, bc = a[..., None], b[..., None]
    for d, Pd in zip(orders, P):
        pr, pi = Pd.real, Pd.imag                              # (b, h, m)
        R[:, 0, :, d + 1] += pr                                # s U - b W
        R[:, 0, :, d] += -ac * pr - bc * pi
        R[:, 1, :, d + 1] -= pi                                # -(b U + s W)
        R[:, 1, :, d] += ac * pi - bc * pr
    Lr = 2 * np.concatenate([L.real, L.imag], axis=-1)
    return _PairForm(idx, a, a**2 + b**2, R.reshape(lam.shape[0], 2 * h, powers * m), Lr, powers)


def _reduction_basis(M: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """T (b, n, n-r) with orthonormal columns and phi^T M T = 0 (the M-orthogonal complement).

    The last n - r columns of the complete QR factorisation of M phi are orthogonal to M phi.
    """
    Q, _ = np.linalg.qr(M @ phi, mode="complete")
    return Q[..., phi.shape[-1]:]


def _eigen_system(M, C, K, G):
    """State matrix A = [[0, I], [-M^-1 K, -M^-1 C]] and the input blocks M^-1 G_d (eq. 50-52)."""
    nr, m = M.shape[-1], G[0].shape[-1]
    # a solve, not inv(M) @ ...: inv is 4 us faster but costs ~5x accuracy in the quasi-static
    # fore-aft response (measured against the direct solve at 1e-3 Hz)
    X = np.linalg.solve(M, np.concatenate([K, C, *G], axis=-1))
    A = np.zeros(M.shape[:-2] + (2 * nr, 2 * nr))
    A[..., :nr, nr:] = np.eye(nr)
    A[..., nr:, :nr] = -X[..., :nr]
    A[..., nr:, nr:] = -X[..., nr:2 * nr]
    MinvG = [X[..., 2 * nr + i * m: 2 * nr + (i + 1) * m] for i in range(len(G))]
    return A, MinvG


def _abs2(z):
    return z.real**2 + z.imag**2


def _modal_forcing(lam, V, M, C, G, MinvG, halves: bool = False):
    """Modal road forcing P_d = V^-1 [0; M^-1 G_d] without inverting V, and its reliability.

    For symmetric M, C, K the left eigenvector of A belonging to v_k = [x_k; lam_k x_k] is
    y_k = [(C + lam_k M) x_k; M x_k] (the quadratic eigenproblem is its own transpose), so row k
    of V^-1 is y_k^T / d_k with d_k = y_k^T v_k = x_k^T (C + 2 lam_k M) x_k, and
    y_k^T [0; M^-1 G] = x_k^T G.

    With ``halves`` the modes given are the first of conjugate pairs whose partners are their
    conjugates (as are the partners' P rows, the G being real), so V P over all modes is
    2 Re(V P) over the halves.

    Returns
    -------
    P : tuple of (b, k, m) complex
    cond : (b,) largest eigenvalue condition number |y_k| |v_k| / |d_k| [-] (d_k -> 0 at a
        defective eigenvalue).
    residual : (b,) |V P - [0; M^-1 G]| / |M^-1 G| [-]; small only if the y_k are really
        biorthogonal to the v_k (it catches repeated eigenvalues).
    """
    nr = M.shape[-1]
    X = V[..., :nr, :]
    # real (M; C) times the complex X as one real product on X's (re, im) pairs: no complex copy
    MCX = (np.concatenate([M, C], axis=-2) @ X.view(np.float64)).view(np.complex128)
    MX, CX = MCX[..., :nr, :], MCX[..., nr:, :]
    d = np.sum(X * CX, axis=-2) + 2 * lam * np.sum(X * MX, axis=-2)
    ynorm = np.sqrt(_abs2(CX + lam[..., None, :] * MX).sum(axis=-2) + _abs2(MX).sum(axis=-2))
    Xt = np.swapaxes(X, -1, -2)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        cond = np.max(ynorm / np.abs(d), axis=-1)          # |v_k| = 1 (LAPACK normalises)
        P = tuple((Xt @ g) / d[..., :, None] for g in G)
        residual = np.zeros(lam.shape[:-1])
        for p, mg in zip(P, MinvG):
            VP = 2 * (V @ p).real if halves else V @ p
            miss = (_abs2(VP[..., :nr, :]).sum(axis=(-1, -2))
                    + _abs2(VP[..., nr:, :] - mg).sum(axis=(-1, -2)))
            residual = np.maximum(residual, np.sqrt(miss / (_abs2(mg).sum(axis=(-1, -2)) + 1e-300)))
    return P, np.nan_to_num(cond, nan=np.inf), np.nan_to_num(residual, nan=np.inf)


def _rows(X, keep):
    """X[keep] along the batch axis, without a copy when every row is kept."""
    return X if keep.all() else X[keep]


def _modal_group(idx, mats: Matrices, forcing: _Forcing, Cq: np.ndarray, phi: np.ndarray):
    """Modal forms of configurations ``idx``, whose free modes are ``phi`` (len(idx), n, r).

    Returns (the forms of the reliable ones: a :class:`_PairForm` for those whose modes are all
    conjugate pairs, worked out on the first mode of each pair; a :class:`_ModalForm` for the
    others, e.g. with an overdamped mode; indices of those to solve directly).
    """
    whole = len(idx) == mats.M.shape[0]       # the usual case: no copies
    pick = (lambda X: X) if whole else (lambda X: X[idx])    # noqa: E731
    M, C, K = pick(mats.M), pick(mats.C), pick(mats.K)
    G = [pick(g) for g in forcing.G]
    CqT = np.broadcast_to(Cq, (len(idx),) + Cq.shape)
    if phi.shape[-1]:
        T = _reduction_basis(M, phi)
        Tt = np.swapaxes(T, -1, -2)
        M, C, K = Tt @ M @ T, Tt @ C @ T, Tt @ K @ T
        G = [Tt @ g for g in G]
        CqT = Cq @ T
    A, MinvG = _eigen_system(M, C, K, G)
    finite = np.logical_and.reduce([np.isfinite(X).all(axis=(-1, -2)) for X in (A, *MinvG)])
    if not finite.all():            # M^-1 K overflowed (a mass of 1e-308 kg): solve directly
        forms, direct = (_modal_group(idx[finite], mats, forcing, Cq, phi[finite])
                         if finite.any() else ([], idx[:0]))
        return forms, np.concatenate([direct, idx[~finite]])
    lam, V = np.linalg.eig(A)
    # numpy returns real arrays when every eigenvalue is real (all modes overdamped)
    lam, V = lam.astype(complex, copy=False), V.astype(complex, copy=False)
    pairs = _conjugate_pairs(lam)
    forms, direct = [], []
    for keep, halves in ((pairs, True), (~pairs, False)):
        if not keep.any():
            continue
        lk, Vk = _rows(lam, keep), _rows(V, keep)
        if halves:
            lk, Vk = lk[:, 0::2], np.ascontiguousarray(Vk[..., 0::2])
        Mk, Ck = _rows(M, keep), _rows(C, keep)
        P, cond, residual = _modal_forcing(lk, Vk, Mk, Ck, [_rows(g, keep) for g in G],
                                           [_rows(g, keep) for g in MinvG], halves)
        ok = ((cond <= MAX_MODAL_CONDITION) & (residual <= _RESIDUAL_TOL)
              & np.all(np.isfinite(lk), axis=-1))
        L = _rows(CqT, keep) @ Vk[..., :M.shape[-1], :]
        kind = _pair_form if halves else _ModalForm
        forms.append(kind(idx[keep][ok], _rows(lk, ok), _rows(L, ok), forcing.orders,
                          tuple(_rows(p, ok) for p in P)))
        direct.append(idx[keep][~ok])
    return [f for f in forms if f.idx.size], np.concatenate(direct)


def _forms(model: LinearModel, mats: Matrices, Cq: np.ndarray, engine: str) -> list:
    """Split flattened configurations into modal and direct forms (no loop over configurations).

    Configurations whose network nodes are all second-order take the second-order modal form;
    the others (a massless or a spring-less node) are grouped by their node kinds and take the
    first-order form of :mod:`ridecomfort.state_space` (:func:`_first_order_group`)."""
    forcing = _Forcing.of(mats)
    everything = np.arange(mats.M.shape[0])
    if engine == "direct":
        return [_DirectForm(everything, mats.M, mats.C, mats.K, forcing)]
    plain = np.ones(everything.size, dtype=bool)
    if model.networks:
        kinds = state_space.node_kinds(model, mats.M, mats.C, mats.K)
        plain = np.all(kinds == state_space.SECOND, axis=-1)
    forms, direct = [], []
    for idx, phi in _free_modes(model, mats.K):
        inside = plain[idx]
        if not inside.all():
            forms_, direct_ = _first_order_groups(model, idx[~inside], phi[~inside], mats,
                                                  forcing, Cq, kinds[idx[~inside]])
            forms += forms_
            direct.append(direct_)
            idx, phi = idx[inside], phi[inside]
            if not idx.size:
                continue
        # removing the free modes is exact only if none is damped or forced by the road
        coupled = _free_mode_coupling(mats, idx, phi)
        direct.append(idx[coupled])
        if not coupled.all():
            modal, rest = _modal_group(idx[~coupled], mats, forcing, Cq,
                                       phi[~coupled] if coupled.any() else phi)
            forms += modal
            direct.append(rest)
    direct = np.concatenate(direct)
    if direct.size:
        forms.append(_DirectForm(direct, mats.M[direct], mats.C[direct], mats.K[direct],
                                 forcing.take(direct)))
    return [f for f in forms if f.idx.size]


def _undamped_free_modes(model: LinearModel, idx, phi, mats: Matrices):
    """Groups [(idx, phi_u)] of the free motions to remove in the first-order form: the part of
    K's null space ``phi`` (len(idx), n, r) that no damper moves and that leaves every network
    node at rest (a spring-less node's own null direction is kept: its position is dropped
    there instead)."""
    if phi.shape[-1] == 0:
        return [(idx, phi)]
    index = {d: i for i, d in enumerate(model.dofs)}
    inner = np.array([index[n] for n in model.internal_dofs], dtype=int)
    C = mats.C[idx]
    scale = np.abs(C).max(axis=(-1, -2), keepdims=True) + 1e-300
    stack = np.concatenate([phi[:, inner], (C @ phi) / scale], axis=-2)
    _, sv, Vh = np.linalg.svd(stack, full_matrices=True)
    sv = np.concatenate([sv, np.zeros(sv.shape[:-1] + (phi.shape[-1] - sv.shape[-1],))], -1)
    null = sv <= 1e-9 * np.maximum(sv.max(axis=-1, keepdims=True), 1.0)
    count = null.sum(axis=-1)
    groups = []
    for r in np.unique(count):
        sel = np.flatnonzero(count == r)
        basis = np.swapaxes(Vh[sel], -1, -2)[..., phi.shape[-1] - r:]
        groups.append((idx[sel], phi[sel] @ basis))
    return groups


def _first_order_groups(model: LinearModel, idx, phi, mats: Matrices, forcing: _Forcing,
                        Cq: np.ndarray, kinds: np.ndarray):
    """Modal forms of configurations ``idx`` with massless or spring-less network nodes, by
    node kinds: (forms, indices to solve directly)."""
    forms, direct = [], [idx[:0]]
    for row in np.unique(kinds, axis=0):
        same = np.all(kinds == row, axis=-1)
        for sub, phi_u in _undamped_free_modes(model, idx[same], phi[same], mats):
            coupled = _free_mode_coupling(mats, sub, phi_u)
            direct.append(sub[coupled])
            if not coupled.all():
                f, d = _first_order_group(model, sub[~coupled], phi_u[~coupled], mats, forcing,
                                          Cq, row)
                forms += f
                direct.append(d)
    return forms, np.concatenate(direct)


def _first_order_group(model: LinearModel, idx, phi, mats: Matrices, forcing: _Forcing,
                       Cq: np.ndarray, kinds: np.ndarray):
    """Modal forms of configurations ``idx`` sharing node ``kinds``, from the exact first-order
    form x' = A x + sum_d B_d u^(d) (:func:`ridecomfort.state_space.first_order_system`):
    eigenvalues lam and right eigenvectors V of A, modal forcing P_d = V^-1 B_d, outputs
    L = Cx V. Configurations whose modes are all conjugate pairs take the pair form.
    Returns (forms, indices to solve directly: ill-conditioned or defective modes)."""
    sub = _take(mats, idx)
    m = mats.Kf.shape[-1]
    system = state_space.first_order_system(model, sub, kinds, Cq, np.zeros((Cq.shape[0], m)),
                                            phi if phi.shape[-1] else None)
    if np.any(system.Cu):
        raise UnstableModelError(f"{model.name}: an output reads a network node held by springs "
                                 "only; read the element's deflection instead")
    finite = np.isfinite(system.A).all(axis=(-1, -2))
    lam, V = np.linalg.eig(np.where(finite[:, None, None], system.A, 0.0))
    lam, V = lam.astype(complex, copy=False), V.astype(complex, copy=False)
    with np.errstate(all="ignore"):
        try:
            W = np.linalg.inv(V)
        except np.linalg.LinAlgError:
            return [], idx
        cond = np.linalg.norm(W, axis=-1).max(axis=-1)      # |w_k| |v_k| with |v_k| = 1
        P = tuple(W @ system.B[d] for d in forcing.orders)
        residual = np.zeros(idx.size)
        for p, d in zip(P, forcing.orders):
            Bd = system.B[d]
            miss = _abs2(V @ p - Bd).sum(axis=(-1, -2))
            residual = np.maximum(residual, np.sqrt(miss / (_abs2(Bd).sum(axis=(-1, -2)) + 1e-300)))
    L = system.Cx @ V
    ok = (finite & np.nan_to_num(cond <= MAX_MODAL_CONDITION) & (residual <= _RESIDUAL_TOL)
          & np.all(np.isfinite(lam), axis=-1))
    pairs = _conjugate_pairs(lam) & ok
    forms = []
    if pairs.any():
        forms.append(_pair_form(idx[pairs], lam[pairs][:, 0::2], L[pairs][..., 0::2],
                                forcing.orders, tuple(p[pairs][:, 0::2] for p in P)))
    rest = ok & ~pairs
    if rest.any():
        forms.append(_ModalForm(idx[rest], lam[rest], L[rest], forcing.orders,
                                tuple(p[rest] for p in P)))
    return forms, idx[~ok]


# ------------------------------------------------------------------------------- responses
def _modal_response(form: _ModalForm, sel, w, E, Cq_out, Cu_out, power: bool = False,
                    combos=()) -> np.ndarray:
    """Outputs (len(sel), n_out, nf) of the modal form's configurations ``sel`` at w [rad/s].

    E (m, nf) are the road phasors. With ``power`` the squared magnitudes |Y|^2 are returned
    (what the integration needs, computed while the block is in cache). Work goes in blocks of
    ``_BLOCK`` configurations x equal chunks of at most ``_FREQ_CHUNK`` frequencies, vectorised
    over modes and frequencies inside, in contiguous work buffers allocated once per shape (fresh
    ~1 MB temporaries cost page faults that threads contend for; strided views divide ~1.6x
    slower); both products are small matrix products per configuration.
    """
    jw = 1j * w
    n_out, k_modes = form.L.shape[1], form.lam.shape[1]
    combos = combos if power else ()
    out = np.empty((len(sel), n_out + len(combos), w.size), dtype=float if power else complex)
    feed = Cu_out @ E if np.any(Cu_out) else None
    edges = _chunk_edges(w.size, _FREQ_CHUNK)
    work = functools.cache(lambda k, n: (                # one set of work arrays per shape
        np.empty((k, k_modes, n), complex), np.empty((k, k_modes, n), complex),
        np.empty((k, k_modes, n), complex), np.empty((k, n_out, n), complex),
        np.empty((k, n_out, n))))

    block = block_size(_BLOCK, _FREQ_CHUNK, w.size)
    for s in range(0, len(sel), block):
        blk = sel[s:s + block]
        k = len(blk)
        lam, L = form.lam[blk][:, :, None], form.L[blk]
        decay, freq = -lam.real, lam.imag
        P = [p[blk] for p in form.P]
        for c0, c1 in zip(edges[:-1], edges[1:]):
            jwc, Ec = jw[c0:c1], E[:, c0:c1]
            g, gd, pole, y, y2 = work(k, c1 - c0)
            for i, (d, Pd) in enumerate(zip(form.orders, P)):   # sum_d (jw)^d P_d e(w)
                term = g if i == 0 else gd
                np.matmul(Pd, Ec, out=term)
                if d:
                    term *= jwc**d
                if i:
                    g += term
            pole.real[...] = decay                     # jw - lam, written part by part (faster)
            np.subtract(w[c0:c1], freq, out=pole.imag)
            g /= pole
            np.matmul(L, g, out=y)
            _deliver(out[s:s + k, :, c0:c1], y, None if feed is None else feed[:, c0:c1], y2,
                     combos, slice(c0, c1))
    return out


def _chunk_edges(nf: int, size: int) -> np.ndarray:
    """Boundaries of equal chunks of at most ``size`` of ``nf`` frequencies."""
    return np.linspace(0, nf, -(-nf // size) + 1).round().astype(int)


def _deliver(dest, Y, feed, y2, combos=(), sl=slice(None)) -> None:
    """Outputs Y (complex work array) plus the direct road feed into ``dest``: |Y|^2 if ``dest``
    is real (``y2`` a real work array of Y's shape), else Y itself. A real ``dest`` has one more
    row per combined signal of ``combos`` (:func:`~ridecomfort.modification.combined_power`,
    frequencies ``sl`` of the grid) after the outputs."""
    if feed is not None:
        Y += feed
    if np.iscomplexobj(dest):
        dest[...] = Y
        return
    n_out = Y.shape[1]
    np.multiply(Y.real, Y.real, out=dest[:, :n_out])
    np.multiply(Y.imag, Y.imag, out=y2)
    dest[:, :n_out] += y2
    if combos:
        dest[:, n_out:] = modification.combined_power(Y, combos, sl)


def _direct_response(form: _DirectForm, sel, w, E, Cq_out, Cu_out) -> np.ndarray:
    """Outputs (len(sel), n_out, nf) by one complex solve per frequency and configuration."""
    M, C, K = form.M[sel], form.C[sel], form.K[sel]
    G = [g[sel] for g in form.forcing.G]
    nb, n = M.shape[0], M.shape[-1]
    out = np.empty((nb, Cq_out.shape[0], w.size), dtype=complex)
    step = max(1, _CHUNK_ELEMENTS // (max(nb, 1) * n * n))
    for s in range(0, w.size, step):
        ws, es = w[s:s + step], E[:, s:s + step]
        jw = 1j * ws[None, :, None, None]
        Z = K[:, None] + jw * C[:, None] + jw**2 * M[:, None]       # (nb, nfs, n, n)
        F = 0
        for d, g in zip(form.forcing.orders, G):
            F = F + (1j * ws[None, :, None]) ** d * np.einsum("bnm,mf->bfn", g, es)
        X = np.linalg.solve(Z, F[..., None])[..., 0]                # (nb, nfs, n)
        out[:, :, s:s + step] = np.swapaxes(X @ Cq_out.T + (es.T @ Cu_out.T)[None], -1, -2)
    return out


def _pair_response(form: _PairForm, sel, w, E, Cq_out, Cu_out, power: bool = False,
                   combos=()) -> np.ndarray:
    """Outputs (len(sel), n_out, nf) of the pair form's configurations ``sel`` at w [rad/s].

    As :func:`_modal_response` (same blocks, ``power``), with both products real matrices times
    complex arrays (done as real products on the (re, im) pairs) and one complex reciprocal of
    D = |lam|^2 - w^2 - 2 a j w per pair and frequency.
    """
    n_out, h = form.Lr.shape[1], form.a.shape[1]
    combos = combos if power else ()
    out = np.empty((len(sel), n_out + len(combos), w.size), dtype=float if power else complex)
    feed = Cu_out @ E if np.any(Cu_out) else None
    jw = 1j * w
    Ecat = np.concatenate([E * jw**i for i in range(form.powers)], axis=0)   # (powers m, nf)
    edges = _chunk_edges(w.size, _PAIR_FREQ_CHUNK)
    chunks = [(c0, c1, np.ascontiguousarray(Ecat[:, c0:c1]).view(np.float64),
               w[c0:c1] ** 2, -2 * w[c0:c1]) for c0, c1 in zip(edges[:-1], edges[1:])]
    work = functools.cache(lambda k, n: (                # one set of work arrays per shape
        np.empty((k, 2 * h, 2 * n)), np.empty((k, h, n), complex),
        np.empty((k, n_out, 2 * n)), np.empty((k, n_out, n))))

    block = block_size(_BLOCK, _PAIR_FREQ_CHUNK, w.size)
    for s in range(0, len(sel), block):
        blk = sel[s:s + block]
        k = len(blk)
        R, Lr = form.R[blk], form.Lr[blk]
        a, mag2 = form.a[blk][..., None], form.mag2[blk][..., None]
        for c0, c1, Ev, w2, m2w in chunks:
            n = c1 - c0
            G, D, Yr, y2 = work(k, n)
            np.matmul(R, Ev, out=G)                    # [s U - b W; -(b U + s W)] per pair
            np.subtract(mag2, w2, out=D.real)          # D = |lam|^2 - w^2 - 2 a j w
            np.multiply(a, m2w, out=D.imag)
            np.reciprocal(D, out=D)
            Gc = G.view(complex).reshape(k, 2, h, n)
            Gc *= D[:, None]
            np.matmul(Lr, G, out=Yr)
            _deliver(out[s:s + k, :, c0:c1], Yr.view(complex),
                     None if feed is None else feed[:, c0:c1], y2, combos, slice(c0, c1))
    return out


def _response(form, sel, w, E, Cq_out, Cu_out, power: bool = False, combos=()):
    """Outputs of ``form``'s configurations ``sel``; with ``power`` |Y|^2 and the combined
    signals' |.|^2 (``combos``) as extra rows."""
    if isinstance(form, _PairForm):
        return _pair_response(form, sel, w, E, Cq_out, Cu_out, power, combos)
    if isinstance(form, _ModalForm):
        return _modal_response(form, sel, w, E, Cq_out, Cu_out, power, combos)
    Y = _direct_response(form, sel, w, E, Cq_out, Cu_out)
    if not power:
        return Y
    S = Y.real**2 + Y.imag**2
    return np.concatenate([S, modification.combined_power(Y, combos)], axis=1) if combos else S
