"""Frequency-domain engine: FRFs with axle delays, response PSDs and band RMS values.

For a road profile that every axle meets in turn, input n sees the profile delayed by
tau_n = l_n / V (thesis eq. 58), so the FRF of an output to the road is the delayed sum of its
FRFs to each input (eq. 57):

    H(j w) = sum_n H_n(j w) exp(-j w tau_n).

The sum is formed on the forcing side, F(w) = (Kf + j w Cf - w^2 Mf) e(w) with
e_n = exp(-j w tau_n), never as a high-order transfer-function polynomial (``ss2tf`` on 28 states,
the thesis's Appendix 1 method, is numerically fragile). Two engines give the same response:

``"direct"``
    one complex solve of (-w^2 M + j w C + K) X = F(w) per frequency and configuration.
``"modal"`` (default of :func:`evaluate`)
    one eigendecomposition per configuration, after which a frequency costs O(modes) per
    output: X(w) = C V diag(1/(j w - lambda)) V^-1 [0; M^-1 F(w)] (state space, eq. 50-55).

    The free fore-aft translation of the vehicle (K phi = 0, neither damped nor forced by the
    road) makes the state matrix defective at lambda = 0, so it is removed exactly first: with
    q = T r and phi^T M T = 0, the momentum equation phi^T M q'' = phi^T F = 0 keeps the free
    coordinate at rest, and T^T (M, C, K, F) T is the same dynamics without it. V^-1 is never
    formed: M, C, K are symmetric, so the left eigenvectors follow from the right ones
    (see :func:`_modal_forcing`). When every mode is one of a complex-conjugate pair (the
    usual case: no overdamped mode) each pair is summed in real form, one reciprocal and real
    matrix products per pair (:class:`_PairForm`), about half the arithmetic of summing the
    complex modes one by one. Configurations with a near-defective mode (large eigenvalue
    condition number), or with a free mode that is damped or road-forced (a seat on a damper
    alone, a mass tied to the road by an inerter), are solved directly.

Accuracy is checked, not assumed. A configuration whose dynamic stiffness K + j w C - w^2 M is
badly scaled (a 1e12 N/m seat, a 1e12 N s/m damper: :data:`SCREEN_SPREAD`) is solved directly at
six check frequencies and each output's error estimated by an extended-precision residual; it
is refused, naming the parameter, if double precision cannot reach the tolerance (k_sz = 1e308
printed a seat acceleration of 0, in both engines), and the modal or update engine's FRFs must
match the direct ones per output there or the configuration is solved directly (the modal
engine was 2.3x off on the seat deflection at c_sz = 1e12). Speeds outside
[:data:`MIN_SPEED`, :data:`MAX_SPEED`] and grids over :data:`MAX_NODES` are refused before any
work is done.

The solvers (forms and responses, model checks, free-mode removal) live in
:mod:`ridecomfort.frf_engines`, the accuracy checks of the direct solve in
:mod:`ridecomfort.solve_accuracy`; this module chooses among them, integrates and reports
(:func:`evaluate`).

Response PSDs are S_r = |W H|^2 Gd(f) (eq. 60, 62, 63) and RMS values their band integrals
(eq. 61), on :mod:`ridecomfort.quadrature` panels (:class:`IntegrationPlan`). Every configuration
is integrated on the coarsest grid of a fixed refinement sequence whose embedded Gauss-Kronrod
error estimate meets the tolerance, so its result does not depend on the other configurations of
its batch.

The FRFs and response PSDs on any frequency axis (:func:`frf`, :func:`road_phasors`,
:func:`response_spectra`) live in :mod:`ridecomfort.spectra`, the integration plan, its
refinement sequence and the speed and grid limits (:class:`IntegrationPlan`,
:func:`integration_plan`, :class:`NotConverged`, :func:`check_speed_range`) in
:mod:`ridecomfort.integration`; both are re-exported here.
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from . import metrics as metric_defs, modification
from .causes import _because
from .errors import RideComfortError  # noqa: F401 -- callers catch frequency.RideComfortError
from .frf_engines import (_DirectForm, _Forcing, _PairForm, _eigen_system, _flatten, _forms,
                          _response, _take, _validate)
from .integration import (COMFORT_BAND, DEFAULT_TOL, MAX_NODES, MAX_SPEED, MIN_SPEED,
                          PANELS_PER_DECADE, IntegrationPlan, NotConverged, bands_for,
                          check_speed_range, integration_plan)
from .iso8608 import Road
from .model import LinearModel, Matrices
from .quadrature import NODES, PanelGrid
from .solve_accuracy import ACCURACY_SHARE, _check_accuracy, _check_connected
from .spectra import ENGINES, Spectra, _check_engine, frf, response_spectra, road_phasors

__all__ = [
    "COMFORT_BAND", "DEFAULT_TOL", "PANELS_PER_DECADE", "ENGINES", "EVALUATE_ENGINES", "MIN_SPEED",
    "MAX_SPEED", "MAX_NODES", "road_phasors", "frf", "bands_for", "IntegrationPlan",
    "NotConverged", "integration_plan", "check_speed_range", "Evaluation", "evaluate", "Spectra",
    "response_spectra",
]

#: Engines of :func:`evaluate`: those and ``"update"`` (:mod:`ridecomfort.modification`).
EVALUATE_ENGINES = ("modal", "update", "direct")

# Outputs below this fraction of a configuration's largest output FRF are compared against it,
# not themselves, in the modal/direct comparison (:func:`_verified`) [-].
_UNREACHED = 1e-10

# Smallest share of a batch worth its own thread (a thread costs ~0.1 ms, a configuration ~0.3).
_MIN_PER_THREAD = 32


@dataclass(frozen=True)
class Evaluation:
    """Metrics of a model at one speed on one road.

    ``metrics`` maps metric name to its value [SI unit of the metric] (float, or an array for a
    batch); ``quadrature_error`` maps each to the estimated relative error of the RMS value (the
    largest over a batch); ``grid`` is the whole grid of the deepest level any panel of any
    configuration needed (:meth:`IntegrationPlan.integrate` refines panels one by one).
    ``details`` holds per-configuration diagnostics as arrays of the batch shape: ``"error"`` the
    estimated relative quadrature error of the worst metric, ``"grid_level"`` the deepest
    refinement level of its panels (0 = coarsest), ``"nodes"`` the frequencies it was solved at
    (each panel on every level up to its own), ``"direct"`` whether the modal engine handed the configuration to the
    direct solve, ``"modified"`` whether the ``"update"`` engine computed it; and ``"engine"``.

    Attributes
    ----------
    metrics : dict of str to float or ndarray
        Metric name to its value [SI unit of the metric]; arrays for a batch.
    units : dict of str to str
        Metric name to its unit.
    descriptions : dict of str to str
        Metric name to one line describing it.
    quadrature_error : dict of str to float
        Metric name to the estimated relative error of its RMS value [-] (largest over a batch).
    grid : PanelGrid
        The finest frequency grid any configuration needed.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road (displacement PSD).
    details : dict
        Per-configuration diagnostics (see above).
    """

    metrics: dict
    units: dict
    descriptions: dict
    quadrature_error: dict
    grid: PanelGrid
    speed: float
    road: Road
    details: dict = field(default_factory=dict, compare=False)

    def __getitem__(self, name):
        return self.metrics[name]


def _evaluate_part(model, mats: Matrices, plan: IntegrationPlan, engine: str, mod=None,
                   index=None):
    """Validate, decompose and integrate a contiguous part of a flattened batch.

    With the ``"update"`` engine, ``mod`` is the part's :class:`~ridecomfort.modification.
    Modification` (or None if the batch has none); configurations it cannot take reliably go
    through the modal engine. For badly scaled configurations (:func:`_check_accuracy`) the
    direct solve's accuracy is checked first, and the faster engines' results are verified
    against it (:func:`_update_disagrees`, :func:`_verified`); those that differ are solved
    directly. ``index`` (the part's indices in the
    model's batch) is for error messages. Returns mean squares, errors, levels and per
    configuration the path taken (0 modal, 1 direct, 2 modification).
    """
    _validate(model, mats, index)
    _check_connected(model, mats, index)
    suspect, reference = _check_accuracy(model, mats, plan, index)
    b = mats.M.shape[0]
    ms = np.empty((b, len(plan.metrics)))
    err = np.empty((b, len(plan.metrics)))
    level = np.empty((b, plan.panel_count), dtype=int)             # per level-0 panel
    path = np.zeros(b, dtype=int)
    todo = np.arange(b)
    configs = todo if index is None else np.asarray(index)      # in the model's batch
    if mod is not None:
        done = _integrate_modified(mod, plan, ms, err, level, configs)
        if suspect.any():
            done &= ~_update_disagrees(mod, plan, reference, suspect)
        path[done] = 2
        todo = np.flatnonzero(~done)
    if not todo.size:
        return ms, err, level, path
    sub = mats if todo.size == b else _take(mats, todo)
    forms = _forms(model, sub, plan.Cq, "direct" if engine == "direct" else "modal")
    if suspect.any() and engine != "direct":
        # the references of the suspects among ``todo``, by position in ``sub``
        ref = np.full(b, -1)
        ref[np.flatnonzero(suspect)] = np.arange(int(suspect.sum()))
        forms = _verified(forms, sub, plan, reference, ref[todo])
    for form in forms:
        def response(sel, lev, part, form=form):
            w, E, _ = plan.tables(lev, part)
            return _response(form, sel, w, E, plan.Cq, plan.Cu, power=True,
                             combos=plan.combos(lev, part))
        rows = todo[form.idx]
        try:
            ms[rows], err[rows], level[rows] = plan.integrate(response, form.idx.size,
                                                              configs[rows])
        except NotConverged as exc:
            first = exc.configs[:1]
            where = rows[first] if index is None else np.asarray(index)[rows[first]]
            raise exc.with_cause(_diagnose(model, _take(sub, form.idx[first]), plan,
                                           where)) from None
        path[rows] = engine != "direct" and isinstance(form, _DirectForm)
    return ms, err, level, path


def _subset(form, keep):
    """The modal or pair form of the configurations ``keep`` (a boolean mask) of ``form``."""
    if isinstance(form, _PairForm):
        return replace(form, idx=form.idx[keep], a=form.a[keep], mag2=form.mag2[keep],
                       R=form.R[keep], Lr=form.Lr[keep])
    return replace(form, idx=form.idx[keep], lam=form.lam[keep], L=form.L[keep],
                   P=tuple(p[keep] for p in form.P))


def _per_input_grid(plan: IntegrationPlan, m: int):
    """(w (nw m,) [rad/s], E (m, nw m)): every check frequency once per road input, with unit
    phasors on that input alone, so that an engine's response is its FRF to each input."""
    nw = plan.check_frequencies.size
    w = np.repeat(2 * np.pi * plan.check_frequencies, m)
    return w, np.tile(np.eye(m), (1, nw)).astype(complex)


def _deviation(Y, Yd) -> np.ndarray:
    """Largest relative deviation per configuration [-] of an engine's output FRFs Y
    (k, n_out, nw m), complex or magnitudes, from the direct ones Yd (k, nw, n_out, m), per
    output against its largest FRF at each frequency."""
    k, n_out = Y.shape[:2]
    nw, m = Yd.shape[1], Yd.shape[-1]
    Y = np.swapaxes(Y.reshape(k, n_out, nw, m), 1, 2)
    ref = Yd if np.iscomplexobj(Y) else np.abs(Yd)
    with np.errstate(all="ignore"):
        scale = np.abs(Yd).max(axis=-1)                                 # (k, nw, n_out)
        # an output the road does not reach (a free seat's fore-aft position) is 0 exactly
        # directly and round-off (~1e-16) modally: judged against 1e-10 of the largest
        scale = np.maximum(scale, _UNREACHED * scale.max(axis=-1, keepdims=True))
        dev = np.abs(Y - ref).max(axis=-1) / scale
    return np.nan_to_num(dev, nan=np.inf).max(axis=(1, 2))


def _update_disagrees(mod, plan: IntegrationPlan, reference, suspect) -> np.ndarray:
    """Per configuration (b,): a badly scaled one (``suspect``) whose ``"update"`` engine output
    magnitudes at the check frequencies differ from the direct ones (``reference``, rows in
    order of the suspects) by more than ``ACCURACY_SHARE * plan.tol``, or that it cannot take."""
    bad = np.zeros(suspect.size, dtype=bool)
    sel = np.flatnonzero(suspect)
    w, E = _per_input_grid(plan, reference.shape[-1])
    shared = modification.base_receptances(mod, w, E, plan.Cq, plan.Cu)
    if shared is None:
        bad[sel] = True
        return bad
    Y2, ok = modification.modified_response(mod, shared, sel, w)
    bad[sel] = ~ok | (_deviation(np.sqrt(Y2), reference) > ACCURACY_SHARE * plan.tol)
    return bad


def _verified(forms: list, mats: Matrices, plan: IntegrationPlan, reference, ref) -> list:
    """``forms`` with every badly scaled configuration (``ref[i]`` >= 0: its row in
    ``reference``, the direct output FRFs per road input at the check frequencies) whose modal
    output FRFs differ from the direct ones by more than ``ACCURACY_SHARE * plan.tol`` relative
    (per output, against its largest FRF at that frequency) moved to a direct form.

    This is the modal engine's check on every output: its own residual check is norm-wise over
    the states, which a deflection 1e-12 of the motions (a strut with c = 1e12 N s/m) passes
    while that deflection is off by a factor 2.
    """
    w_rep, E = _per_input_grid(plan, reference.shape[-1])
    out, moved = [], []
    for form in forms:
        checked = ref[form.idx] >= 0 if not isinstance(form, _DirectForm) else None
        if checked is None or not checked.any():
            out.append(form)
            continue
        sel = np.flatnonzero(checked)
        Y = _response(form, sel, w_rep, E, plan.Cq, plan.Cu)          # (k, n_out, nw m)
        Yd = reference[ref[form.idx[sel]]]                              # (k, nw, n_out, m)
        bad = np.zeros(form.idx.size, dtype=bool)
        bad[sel] = _deviation(Y, Yd) > ACCURACY_SHARE * plan.tol
        if (~bad).any():
            out.append(_subset(form, ~bad))
        moved.append(form.idx[bad])
    moved = np.concatenate(moved) if moved else np.zeros(0, dtype=int)
    if moved.size:
        out.append(_DirectForm(moved, mats.M[moved], mats.C[moved], mats.K[moved],
                               _Forcing.of(mats).take(moved)))
    return out


def _diagnose(model, mats: Matrices, plan: IntegrationPlan, index) -> str:
    """Why a configuration (``mats`` holding just it) did not converge: a lightly damped mode in
    the band, or the parameter far off its kind's size, or nothing known ('')."""
    n = mats.M.shape[-1]
    with np.errstate(all="ignore"):
        try:
            A, _ = _eigen_system(mats.M, mats.C, mats.K, [mats.Kf])
            lam = np.linalg.eigvals(A[0])
        except np.linalg.LinAlgError:
            lam = np.zeros(0)
    lam = lam[np.abs(lam) > 1e-9 * max(np.abs(lam).max(initial=0.0), 1e-300)]
    lo = min(b[1] for b in plan.bands)
    hi = max(b[2] for b in plan.bands)
    f = np.abs(lam) / (2 * np.pi)
    zeta = -lam.real / np.abs(lam)
    inband = (f >= lo) & (f <= hi) & np.isfinite(zeta)
    if inband.any() and zeta[inband].min() < 1e-3:
        k = np.flatnonzero(inband)[np.argmin(zeta[inband])]
        return (f"mode at {f[k]:.4g} Hz with damping ratio {max(zeta[k], 0.0):.2g}: add damping "
                "or raise max_refinements")
    cause = _because(model, 0, index)
    return cause[2:] if cause else (f"no lightly damped mode in the band ({n} DOFs); check the "
                                    "parameters")


class _NoBase(Exception):
    """The base vehicle of a modification is singular or ill-conditioned on the grid."""


def _integrate_modified(mod, plan: IntegrationPlan, ms, err, level, configs=None) -> np.ndarray:
    """Integrate every configuration of ``mod`` by the modification path, in place; returns
    which are reliable (the others' entries are to be recomputed). ``configs``: their indices in
    the model's flattened batch (default 0 ... b-1)."""
    b = mod.k.shape[0]
    reliable = np.ones(b, dtype=bool)

    def response(sel, lev, part):
        w, E, _ = plan.tables(lev, part)    # a refined panel's base receptances alone
        shared = modification.base_receptances(mod, w, E, plan.Cq, plan.Cu)
        if shared is None:
            raise _NoBase
        Y2, ok = modification.modified_response(mod, shared, sel, w,
                                                combos=plan.combos(lev, part))
        reliable[sel[~ok]] = False
        return Y2

    try:
        ms[:], err[:], level[:] = plan.integrate(response, b, configs)
    except _NoBase:
        return np.zeros(b, dtype=bool)
    return reliable


def _thread_count(threads, b: int) -> int:
    if threads is None:
        threads = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
                   else os.cpu_count())
    return int(max(1, min(threads or 1, b // _MIN_PER_THREAD)))


def evaluate(model: LinearModel, speed: float, road: Road, *, tol: float = DEFAULT_TOL,
             engine: str = "modal", panels_per_decade: float = PANELS_PER_DECADE,
             max_refinements: int = 8, threads: int | None = None) -> Evaluation:
    """The model's comfort metrics at ``speed`` [m/s] on ``road`` (thesis section 3.3).

    Each metric is the RMS of an output's (weighted, differentiated) response over its band:
    accelerations over 0.5-80 Hz with their ISO 2631-1 weighting, deflections unweighted over
    0.01 V - 10 V Hz (eq. 60-63). Every configuration is integrated on the first grid of the
    :class:`IntegrationPlan` sequence whose embedded Gauss-Kronrod estimate of the relative error
    of every RMS value is <= ``tol``; a :class:`RideComfortError` says so if none is.

    Parameters
    ----------
    model : LinearModel
        The vehicle; array-valued parameters make a batch, evaluated at once.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road (displacement PSD).
    tol : float
        Tolerance on the estimated relative quadrature error of each RMS value [-].
    engine : "modal", "update" or "direct"
        ``"modal"`` (default): one eigendecomposition per configuration, ~10x faster than
        ``"direct"``, one solve per frequency. ``"update"``: for a batch that varies only a few
        struts' k, c, b (tyres too) or masses (a sweep of suspension parameters), the base
        vehicle's receptances once per frequency and a rank-r update per configuration
        (:mod:`ridecomfort.modification`), ~2-3x faster than ``"modal"`` on one core; other
        batches, and configurations it cannot take reliably, go through ``"modal"``. All agree
        to ~1e-10 relative.
    panels_per_decade : float
        Level-0 panel density [panels per decade of frequency].
    max_refinements : int
        The number of doublings of the panel density allowed.
    threads : int, optional
        Threads over configurations (default: the cores available; one for ``"update"``, whose
        many small array operations ran no faster on two threads here). Results do not depend
        on it.

    Returns
    -------
    Evaluation
    """
    _check_engine(engine, EVALUATE_ENGINES)
    if model.outputs_vary():
        return _evaluate_by_outputs(model, speed, road, tol, engine, panels_per_decade,
                                    max_refinements)
    plan = integration_plan(model, speed, road, tol=tol, panels_per_decade=panels_per_decade,
                            max_refinements=max_refinements)
    batch = model.batch_shape
    b = int(np.prod(batch, dtype=np.int64))
    # one modification for the whole batch: its parts share the base receptances
    mod = modification.modification_of(model) if engine == "update" else None
    if threads is None and mod is not None:
        threads = 1
    parts = np.array_split(np.arange(b), _thread_count(threads, b))
    subs = _split_model(model, batch, parts) if len(parts) > 1 else None
    mods = [None if mod is None else modification.take(mod, idx) for idx in parts]
    if subs is not None:
        # each thread assembles its own share: model.matrices() is ~10 % of the work
        jobs = [lambda sub=sub, mp=mp, idx=idx: _evaluate_part(
                    sub, _flatten(sub.matrices()), plan, engine, mp, idx)
                for sub, mp, idx in zip(subs, mods, parts)]
    else:
        flat = _flatten(model.matrices())
        jobs = [lambda idx=idx, mp=mp: _evaluate_part(
                    model, _take(flat, idx) if len(parts) > 1 else flat, plan, engine, mp, idx)
                for idx, mp in zip(parts, mods)]
    if len(jobs) == 1:
        results = [jobs[0]()]
    else:
        with ThreadPoolExecutor(len(jobs)) as pool:
            results = list(pool.map(lambda job: job(), jobs))
    ms, err, level, path = (np.concatenate(r) for r in zip(*results))
    return _evaluation(model, plan, batch, ms, err, level, path, engine)


def _evaluate_by_outputs(model: LinearModel, speed, road, tol, engine, panels_per_decade,
                         max_refinements) -> Evaluation:
    """:func:`evaluate` for a batch whose output matrices differ between configurations (a sweep
    of the geometry an output's point depends on): the configurations are taken in groups that
    share their output matrices, each through the same engines with its own plan; the results
    are those of each configuration evaluated alone."""
    batch = model.batch_shape
    b = int(np.prod(batch, dtype=np.int64))
    Cq, Cu = model.output_matrices(batched=True)
    rows = np.concatenate([Cq.reshape(b, -1), Cu.reshape(b, -1)], axis=1)
    _, first, inverse = np.unique(rows, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    flat = _flatten(model.matrices())
    mod = modification.modification_of(model) if engine == "update" else None
    n_metrics = len(model.metrics)
    ms, err = np.empty((b, n_metrics)), np.empty((b, n_metrics))
    level, path = None, np.empty(b, dtype=int)
    for g, config in enumerate(first):
        idx = np.flatnonzero(inverse == g)
        fixed = model.with_fixed_outputs(int(config))
        plan = integration_plan(fixed, speed, road, tol=tol, panels_per_decade=panels_per_decade,
                                max_refinements=max_refinements)
        part = _evaluate_part(fixed, _take(flat, idx), plan, engine,
                              None if mod is None else modification.take(mod, idx), idx)
        if level is None:
            level = np.empty((b, part[2].shape[1]), dtype=int)
        ms[idx], err[idx], level[idx], path[idx] = part
    return _evaluation(model, plan, batch, ms, err, level, path, engine)


def _split_model(model: LinearModel, batch: tuple, parts) -> list | None:
    """The model's configurations ``parts`` (flat index arrays) as separate models, or None.

    Every batched coefficient of every inertia term and strut is cut to the part; the sub-models
    assemble exactly the rows of the whole (assembly is elementwise). None if a sub-model does not
    come out with the expected batch (an element this function does not know).
    """
    def cut(value, idx):
        a = np.asarray(value)
        return value if a.ndim == 0 else np.broadcast_to(a, batch).reshape(-1)[idx]

    def cut_map(coeffs, idx):
        return {k: cut(v, idx) for k, v in coeffs.items()}

    subs = []
    for idx in parts:
        inertias = tuple(replace(t, mass=cut(t.mass, idx), velocity=cut_map(t.velocity, idx))
                         for t in model.inertias)
        struts = tuple(replace(s, dofs=cut_map(s.dofs, idx), k=cut(s.k, idx), c=cut(s.c, idx),
                               b=cut(s.b, idx), road=cut_map(s.road, idx)) for s in model.struts)
        preloads = tuple(replace(t, force=cut(t.force, idx)) for t in model.preloads)
        sub = replace(model, inertias=inertias, struts=struts, preloads=preloads)
        try:
            if sub.batch_shape != (len(idx),):
                return None
        except ValueError:
            return None
        subs.append(sub)
    return subs


def _evaluation(model, plan, batch, ms, err, level, path, engine) -> Evaluation:
    shape = (lambda a: a.reshape(batch)) if batch else (lambda a: a.reshape(()).item())
    metrics, units, desc, qerr = {}, {}, {}, {}
    for i, m in enumerate(plan.metrics):
        metrics[m.name] = metric_defs.from_mean_square(m, ms[:, i])
        units[m.name] = m.unit
        desc[m.name] = m.description
        qerr[m.name] = float(err[:, i].max())
    metrics.update(metric_defs.vector_sums(model, metrics))
    for vs in model.vector_sums:
        qerr[vs.name] = max(qerr[n] for n in vs.factors)
        units[vs.name] = vs.unit
        desc[vs.name] = vs.description
    metrics = {k: shape(v) for k, v in metrics.items()}
    details = {"error": shape(err.max(axis=-1)), "grid_level": shape(level.max(axis=-1)),
               "nodes": shape((NODES.size * (2**(level + 1) - 1)).sum(axis=-1)),
               "direct": shape(path == 1), "modified": shape(path == 2), "engine": engine}
    return Evaluation(metrics, units, desc, qerr, plan.grid(int(level.max(initial=0))), plan.speed,
                      plan.road, details)
