"""Structural dynamic modification: a batch that differs in a few struts and masses only.

A sweep or an optimisation usually varies a handful of elements of one vehicle: the cab mounts'
and the seat's spring, damper and inerter (the thesis's cases), or a mass. If the batch differs
only in r such elements, every configuration's dynamic stiffness is the base vehicle's plus a
rank-r modification (the Woodbury identity, as in receptance coupling):

    Z(w) = Z0(w) + A D(w) A^T,    D = diag(k_j + j w c_j - w^2 b_j)  (strut j on d = a_j . q)
                                      or diag(-w^2 m_j)                (inertia term j, v_j . q')

with Z0 = K0 + j w C0 - w^2 M0 the vehicle without those elements and A (n, r) their
geometry (a_j or v_j). A modified tyre (a strut on d = a.q + g.u) also changes the road forcing,
F = F0 - A D gamma with gamma_j = g_j . e(w) the road motion it sees (eq. 57: e_n = exp(-j w
tau_n)). With the base receptance H0 = Z0^-1 (one solve per frequency for the whole batch), the
Woodbury identity gives the outputs

    Y = Y0 - W D z,   (I + P D) z = q + gamma,

    P = A^T H0 A (r x r),  q = A^T H0 F0,  W = Cq H0 A,  Y0 = Cq H0 F0 + Cu e,

so a configuration costs one r x r solve per frequency and no eigendecomposition. The r x r
systems are solved for a block of configurations and frequencies at once by Gaussian elimination
without pivoting; a configuration whose multipliers exceed ``MAX_MULTIPLIER`` (a near-singular
leading minor: a lightly damped partial system resonating on a node) is reported, and the
caller solves it another way.
"""
from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass, replace

import numpy as np

from .batching import block_size
from .model import LinearModel, nodal_impedance, nodal_pattern

__all__ = [
    "MAX_RANK", "MAX_MULTIPLIER", "MAX_BASE_CONDITION", "Modification", "modification_of",
    "clear_cache", "take", "base_receptances", "combined_power", "modified_response",
]

#: Most elements a batch may vary for the modification path [-].
MAX_RANK = 6
#: Largest elimination multiplier accepted; the error of the r x r solve grows with it
#: (round-off ~ eps x multiplier^(r-1) at worst, ~ eps x multiplier in practice) [-].
MAX_MULTIPLIER = 1e5
#: Largest (estimated) condition number of the base dynamic stiffness Z0 on the grid [-].
MAX_BASE_CONDITION = 1e10
# Base receptances of recent (base, geometry, nodes) combinations, e.g. per speed the whole
# level-0 grid and the refined panels in a sweep's worker: at most _CACHE_SIZE entries and
# _CACHE_BYTES, the newest always kept.
_CACHE: OrderedDict = OrderedDict()
_CACHE_LOCK = threading.Lock()
_CACHE_SIZE = 512
_CACHE_BYTES = 256 * 2**20
# Configurations per block of the r x r solves (~r^2 + 2r complex (block, nodes) arrays, in cache
# for 500-1000 nodes): 16 measured fastest here; more for fewer nodes (batching.block_size).
_BLOCK = 16
_BLOCK_NODES = 512


@dataclass(frozen=True, eq=False)
class Modification:
    """A flattened batch as base vehicle + r modified elements.

    ``base`` holds the unbatched matrices of the vehicle without the modified elements; ``A``
    (n, r) their geometry and ``G`` (m, r) their road coefficients g (zero but for tyres);
    ``k``, ``c``, ``b`` (batch, r) their stiffness [N/m], damping [N s/m] and inertance or mass
    [kg] (an inertia term is b = m, k = c = 0); ``names`` the elements.

    Attributes
    ----------
    base : Matrices
        Unbatched matrices of the vehicle without the modified elements.
    A : ndarray
        The elements' geometry a [-, m/rad], (n, r).
    G : ndarray
        Their road coefficients g [-], (m, r) (zero but for tyres).
    k : ndarray
        Their stiffness [N/m], (batch, r).
    c : ndarray
        Their damping [N s/m], (batch, r).
    b : ndarray
        Their inertance or mass [kg], (batch, r).
    names : tuple of str
        The elements.
    keep : ndarray of int or None
        The model's DOFs the base has (None: all); a network element whose values vary is
        condensed to its terminals: its internal nodes are not in the base.
    impedances : tuple of (int, tuple of ndarray, ndarray)
        Per condensed network element: its column in ``A``, its nodal stiffness, damping and
        inertance (K, C, B) per row (:meth:`~ridecomfort.model.NetworkTerm.nodal_matrices`) with
        their :func:`~ridecomfort.model.nodal_pattern`, and
        the configurations of the model's flattened batch these rows are; its D is its Z(j w)
        [N/m] (:func:`~ridecomfort.model.nodal_impedance`), rank 1 however many links vary.
    """

    base: object
    A: np.ndarray
    G: np.ndarray
    k: np.ndarray
    c: np.ndarray
    b: np.ndarray
    names: tuple
    keep: np.ndarray | None = None
    impedances: tuple = ()


def _batched(*values) -> bool:
    return any(np.ndim(v) for v in values)


def modification_of(model: LinearModel) -> Modification | None:
    """The :class:`Modification` form of ``model``'s batch, or None if it has none.

    It has one if the batch varies only struts' k, c, b (tyres included) and inertia terms'
    masses, not the geometry or a preload (:class:`~ridecomfort.model.PreloadTerm`), at most
    ``MAX_RANK`` of them, at least one.

    Parameters
    ----------
    model : LinearModel
        A batch of configurations.
    """
    batch = model.batch_shape
    n = int(np.prod(batch, dtype=np.int64))
    if any(_batched(t.force, *t.hessian.values()) for t in model.preloads):
        return None         # preloads that vary over the batch: not a rank-r modification
    columns, values, names = [], [], []
    struts, inertias = [], []
    condensed, links, dropped = _condensed_networks(model)
    zero = np.zeros(n)
    for t in condensed:                  # rank 1 each: D = Z(j w), the internal nodes condensed
        columns.append((t.dofs, t.road))
        values.append((zero, zero, zero))
        names.append(t.name)
    for s in model.struts:
        if s.name in links:
            continue
        if _batched(*s.dofs.values(), *s.road.values()):
            return None
        if not _batched(s.k, s.c, s.b):
            struts.append(s)
            continue
        columns.append((s.dofs, s.road))
        values.append((s.k, s.c, s.b))
        names.append(s.name)
        struts.append(replace(s, k=0.0, c=0.0, b=0.0))
    for t in model.inertias:
        if _batched(*t.velocity.values()):
            return None
        if not _batched(t.mass):
            inertias.append(t)
            continue
        columns.append((t.velocity, {}))
        values.append((0.0, 0.0, t.mass))
        names.append(t.name)
        inertias.append(replace(t, mass=0.0))
    if not columns or len(columns) > MAX_RANK:
        return None
    keep = np.array([i for i, d in enumerate(model.dofs) if d not in dropped], dtype=int)
    dofs = tuple(model.dofs[i] for i in keep)
    A = _coefficients([c[0] for c in columns], dofs)
    G = _coefficients([c[1] for c in columns], tuple(r.name for r in model.road_inputs))
    k, c, b = (np.stack([np.broadcast_to(np.asarray(v[i], dtype=float), batch).reshape(n)
                         for v in values], axis=-1) for i in range(3))
    base = replace(model, dofs=dofs, struts=tuple(struts), inertias=tuple(inertias),
                   networks=tuple(t for t in model.networks if t not in condensed)).matrices()
    configs = np.arange(n)
    return Modification(base, A, G, k, c, b, tuple(names),
                        keep if dropped else None,
                        tuple((j, _nodal(_flat_term(t, batch), n), configs)
                              for j, t in enumerate(condensed)))


def _condensed_networks(model):
    """The network elements whose values vary over the batch and that can be condensed to their
    terminals (no output reads an internal node), the names of their links and their nodes."""
    Cq = model.output_matrices()[0] if model.networks else None
    condensed, links, dropped = [], set(), set()
    for t in model.networks:
        if not any(_batched(*v) for _, *v in t.links):
            continue
        cols = [model.dofs.index(nm) for nm in t.nodes]
        if cols and np.any(Cq[:, cols]):
            continue
        condensed.append(t)
        links.update(t.link_name(pair) for pair, *_ in t.links)
        dropped.update(t.nodes)
    return condensed, links, dropped


def _flat_term(term, batch):
    """``term`` with its link values flattened over the batch, shape (b,)."""
    n = int(np.prod(batch, dtype=np.int64))
    return replace(term, links=tuple(
        (pair, *(np.broadcast_to(np.asarray(v, dtype=float), batch).reshape(n) for v in vals))
        for pair, *vals in term.links))


def _nodal(term, n: int) -> tuple:
    """(K, C, B, pattern) of a network term flattened over ``n`` configurations."""
    K, C, B = term.nodal_matrices((n,))
    return K, C, B, nodal_pattern(K, C, B)


def _impedances(mod: Modification, sel, w: np.ndarray) -> list:
    """(column, Z(j w) of configurations ``sel``, (len(sel), nf)) per condensed network."""
    out = []
    for j, nodal, configs in mod.impedances:
        rows = configs[sel]
        K, C, B, pattern = nodal
        out.append((j, nodal_impedance(K[rows], C[rows], B[rows], w, pattern)))
    return out


def _coefficients(maps, names: tuple) -> np.ndarray:
    """The linear forms ``maps`` (name -> coefficient) as columns over ``names``."""
    index = {name: i for i, name in enumerate(names)}
    out = np.zeros((len(names), len(maps)))
    for j, coeffs in enumerate(maps):
        for name, coefficient in coeffs.items():
            out[index[name], j] += float(coefficient)
    return out


def clear_cache() -> None:
    """Forget the base receptances kept across batches (for timing, or to free memory)."""
    with _CACHE_LOCK:
        _CACHE.clear()


def take(mod: Modification, idx) -> Modification:
    """The configurations ``idx`` of a modification (same base and geometry).

    Parameters
    ----------
    mod : Modification
        The batch as base vehicle + modified elements.
    idx : ndarray of int
        Configurations to keep.
    """
    return Modification(mod.base, mod.A, mod.G, mod.k[idx], mod.c[idx], mod.b[idx], mod.names,
                        mod.keep, tuple((j, nodal, configs[idx])
                                        for j, nodal, configs in mod.impedances))


def base_receptances(mod: Modification, w: np.ndarray, E: np.ndarray, Cq: np.ndarray,
                     Cu: np.ndarray):
    """(P (r, r, nf), q + gamma (r, nf), Y0 (n_out, nf), W (n_out, r, nf)) of the base vehicle
    at w [rad/s] with road phasors E (m, nf), or None if Z0 is singular or ill-conditioned
    (estimate > ``MAX_BASE_CONDITION``) at some frequency.

    Kept in a small process-wide cache keyed by the base, geometry and grid, so that the
    threads working on parts of one batch and the chunks of a sweep compute them once (the lock
    is held while computing: a second thread waits for the first's result).

    Parameters
    ----------
    mod : Modification
        The batch as base vehicle + modified elements.
    w : ndarray
        Angular frequencies [rad/s], (nf,).
    E : ndarray
        Road phasors exp(-j w tau_n) [-], (m, nf).
    Cq : ndarray
        Output coefficients on the DOFs [-, m/rad], (n_out, n).
    Cu : ndarray
        Output coefficients on the road inputs [-], (n_out, m).
    """
    if mod.keep is not None:               # condensed networks' nodes: not in the base
        Cq = Cq[:, mod.keep]
    arrays = (*(getattr(mod.base, f) for f in ("M", "C", "K", "Kf", "Cf", "Mf")),
              mod.A, mod.G, w, E, Cq, Cu)
    digest = hashlib.sha1(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest()
    with _CACHE_LOCK:
        if digest in _CACHE:
            _CACHE.move_to_end(digest)
        else:
            _CACHE[digest] = _base_receptances(mod, w, E, Cq, Cu)
            while len(_CACHE) > 1 and (len(_CACHE) > _CACHE_SIZE
                                       or sum(map(_nbytes, _CACHE.values())) > _CACHE_BYTES):
                _CACHE.popitem(last=False)
        return _CACHE[digest]


def _nbytes(shared) -> int:
    return 0 if shared is None else sum(a.nbytes for a in shared)


def _base_receptances(mod: Modification, w, E, Cq, Cu):
    base, A = mod.base, mod.A
    n, r = A.shape
    nf = w.size
    w1, w2 = w[:, None, None], (w**2)[:, None, None]
    Z = np.empty((nf, n, n), complex)                                # K - w^2 M + j w C
    np.subtract(base.K, w2 * base.M, out=Z.real)
    np.multiply(w1, base.C, out=Z.imag)
    forcing = base.Kf + 1j * w1 * base.Cf - w2 * base.Mf             # (nf, n, m)
    F = np.einsum("fnm,mf->fn", forcing, E)
    rhs = np.concatenate([F[:, :, None], np.broadcast_to(A, (nf, n, r))], axis=2)
    try:
        X = np.linalg.solve(Z, rhs)
    except np.linalg.LinAlgError:
        return None
    # |Z| |X col| / |rhs col| <= cond(Z), with |Z| <= |K| + w |C| + w^2 |M|: a near-singular Z0
    # (an undamped mode of the base on a node) shows as a huge solution, without an SVD per node
    size = (np.linalg.norm(base.K) + w * np.linalg.norm(base.C) + w**2 * np.linalg.norm(base.M))
    gain = np.linalg.norm(X, axis=-2) / np.maximum(np.linalg.norm(rhs, axis=-2), 1e-300)
    if not (np.all(np.isfinite(X)) and np.all(size[:, None] * gain <= MAX_BASE_CONDITION)):
        return None
    u0, HA = X[:, :, 0], X[:, :, 1:]
    P = np.moveaxis(A.T @ HA, 0, -1)                                   # (r, r, nf)
    q = (u0 @ A).T + mod.G.T @ E                                       # q + gamma (r, nf)
    Y0 = (u0 @ Cq.T).T + Cu @ E                                        # (n_out, nf)
    W = np.moveaxis(Cq @ HA, 0, -1)                                    # (n_out, r, nf)
    return np.ascontiguousarray(P), q, Y0, np.ascontiguousarray(W)


def combined_power(Y: np.ndarray, combos, sl=slice(None)) -> np.ndarray:
    """|Y_r0 + sum alpha_k(w) Y_rk|^2 (k, len(combos), n) of complex outputs Y (k, n_out, n).

    ``combos`` holds ``(r0, ((r_k, alpha_k), ...))`` per combined signal, ``alpha_k`` (nf,) the
    frequency-dependent factor on the whole grid, of which ``sl`` is Y's part (a metric that
    combines outputs, e.g. a seat-pad sensor's x_s'' - g theta_c: alpha = -g / (j w)^2).

    Parameters
    ----------
    Y : ndarray
        Complex outputs [output unit per m of road], (k, n_out, n).
    combos : sequence
        Per combined signal ``(r0, ((r_k, alpha_k), ...))``, alpha_k (nf,) its factor [unit of the
        metric per unit of output r_k] on the whole grid.
    sl : slice
        Y's part of the whole grid.
    """
    out = np.empty((Y.shape[0], len(combos), Y.shape[-1]))
    for j, (r0, parts) in enumerate(combos):
        Z = Y[:, r0].copy()
        for r, alpha in parts:
            Z += alpha[sl] * Y[:, r]
        np.multiply(Z.real, Z.real, out=out[:, j])
        out[:, j] += Z.imag**2
    return out


def modified_response(mod: Modification, shared, sel, w: np.ndarray, power: bool = True,
                      combos=()):
    """|Y|^2 (len(sel), n_out, nf) of configurations ``sel`` and whether each is reliable (its
    elimination multipliers are finite and <= ``MAX_MULTIPLIER``); unreliable ones get zeros.
    With ``power`` False, the complex Y itself. With ``combos`` (see :func:`combined_power`),
    |Y|^2 has one more row per combined signal after the outputs.

    Work goes in blocks of ``_BLOCK`` configurations x all frequencies, one array operation per
    matrix entry and step, in work arrays allocated once (many small operations: on this kind
    of machine they run no faster on two threads than on one, so the block is sized for one).

    Parameters
    ----------
    mod : Modification
        The batch as base vehicle + modified elements.
    shared : tuple
        The base receptances of :func:`base_receptances` on the same grid.
    sel : ndarray of int
        Configurations to compute.
    w : ndarray
        Angular frequencies [rad/s], (nf,).
    power : bool
        Return |Y|^2 (True) or the complex Y.
    combos : sequence
        Per combined signal ``(r0, ((r_k, alpha_k), ...))``, alpha_k (nf,) its factor [unit of the
        metric per unit of output r_k] on the whole grid.
    """
    P, q, Y0, W = shared
    r, n_out, nf = P.shape[0], Y0.shape[0], w.size
    extra = len(combos) if power else 0
    keep = {r for r0, parts in combos for r in (r0, *(p[0] for p in parts))} if extra else set()
    out = np.empty((len(sel), n_out + extra, nf), dtype=float if power else complex)
    ok = np.ones(len(sel), dtype=bool)
    w2 = w**2
    sel = np.asarray(sel)
    block = block_size(_BLOCK, _BLOCK_NODES, nf)
    for s in range(0, len(sel), block):
        blk = sel[s:s + block]
        kb = len(blk)
        D = np.empty((r, kb, nf), complex)                 # k + j w c - w^2 b per element
        np.subtract(mod.k[blk].T[:, :, None], mod.b[blk].T[:, :, None] * w2, out=D.real)
        np.multiply(mod.c[blk].T[:, :, None], w, out=D.imag)
        for j, Z in _impedances(mod, blk, w):              # a condensed network: Z(j w)
            D[j] += Z
        z, worst = _solve_modified(P, D, q)
        z *= D
        tmp = np.empty((kb, nf), complex)
        held = np.empty((kb, n_out, nf), complex) if keep else None
        for o in range(n_out):                             # Y = Y0 - W (D z)
            Y = np.repeat(Y0[o][None], kb, axis=0)
            for j in range(r):
                np.multiply(W[o, j], z[j], out=tmp)
                Y -= tmp
            dest = out[s:s + kb, o]
            if not power:
                dest[...] = Y
                continue
            if o in keep:
                held[:, o] = Y
            np.multiply(Y.real, Y.real, out=dest)
            dest += Y.imag**2
        if keep:
            out[s:s + kb, n_out:] = combined_power(held, combos)
        good = (worst <= MAX_MULTIPLIER) & np.all(np.isfinite(out[s:s + kb]), axis=(-1, -2))
        out[s:s + kb][~good] = 0.0
        ok[s:s + kb] = good
    return out, ok


def _solve_modified(P, D, q):
    """z (r, kb, nf) with (I + P D) z = q per configuration and frequency (q: the shared
    right-hand side, q + gamma above), by elimination without pivoting, and each
    configuration's largest multiplier |l_ik| (kb,) (inf if one is not finite)."""
    r, kb, nf = D.shape
    S = P[:, :, None, :] * D[None, :, :, :]                # (r, r, kb, nf)
    for i in range(r):
        S[i, i] += 1.0
    z = np.empty((r, kb, nf), complex)
    z[...] = q[:, None, :]
    tmp = np.empty((kb, nf), complex)
    worst = np.zeros(kb)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for k in range(r):
            inv = np.reciprocal(S[k, k], out=S[k, k])      # S[k, k] holds 1 / pivot from here
            for i in range(k + 1, r):
                f = np.multiply(S[i, k], inv, out=S[i, k])  # multiplier l_ik
                worst = np.maximum(worst, np.abs(f).max(axis=-1))
                for j in range(k + 1, r):
                    np.multiply(f, S[k, j], out=tmp)
                    S[i, j] -= tmp
                np.multiply(f, z[k], out=tmp)
                z[i] -= tmp
        for k in range(r - 1, -1, -1):
            for j in range(k + 1, r):
                np.multiply(S[k, j], z[j], out=tmp)
                z[k] -= tmp
            z[k] *= S[k, k]
    return z, np.where(np.isfinite(worst), worst, np.inf)
