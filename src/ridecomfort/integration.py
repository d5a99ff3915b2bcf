"""The frequency integration of comfort metrics: band RMS values on checked panels (eq. 60-63).

Response PSDs are S_r = |W H|^2 Gd(f) (eq. 60, 62, 63) and RMS values their band integrals
(eq. 61), on :mod:`ridecomfort.quadrature` panels (:class:`IntegrationPlan`). Every configuration
starts on the first grid; its panels are split in two, each on its own, until the embedded
Gauss-Kronrod error estimate of every RMS value meets the tolerance, so a resonance gets fine
panels and the rest of the band does not; what is refined depends on the configuration alone,
so its result does not depend on the other configurations of its batch. :class:`NotConverged`
says when a panel would have to go deeper than allowed. Speeds outside
[:data:`MIN_SPEED`, :data:`MAX_SPEED`] and grids over :data:`MAX_NODES` are refused before any
work is done (:func:`check_speed_range`, :func:`integration_plan`). Any engine that supplies
the output FRFs on a level's nodes gets the same integration (:mod:`ridecomfort.frequency`
chooses among them).
"""
from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

from . import iso8608, metrics as metric_defs, modification
from .batching import block_size
from .errors import RideComfortError
from .frf_engines import _BLOCK
from .iso8608 import Road
from .model import LinearModel
from .quadrature import NODES, PanelGrid, refined_grid, refined_node_count

__all__ = [
    "COMFORT_BAND", "DEFAULT_TOL", "PANELS_PER_DECADE", "MIN_SPEED", "MAX_SPEED", "MAX_NODES",
    "bands_for", "IntegrationPlan", "NotConverged", "integration_plan", "check_speed_range",
]

#: ISO 2631-1 comfort band used by the thesis for weighted accelerations [Hz] (section 4); its
#: home is :mod:`ridecomfort.metrics`.
COMFORT_BAND = metric_defs.COMFORT_BAND
#: Default tolerance on the relative quadrature error of every RMS value [-].
DEFAULT_TOL = 1e-4
#: Level-0 log panels per decade. 8 lets ~99 % of plausible cab/seat configurations of the thesis
#: vehicle meet 1e-4 on the first grid (4 left half of them to a second, twice as dense grid), so
#: the grid is in effect chosen once, and neighbouring configurations of a sweep share it.
PANELS_PER_DECADE = 8.0
#: Speeds :func:`~ridecomfort.frequency.evaluate` accepts [m/s]. Below MIN_SPEED (0.18 km/h) the
#: road band 0.01 V - 10 V Hz (ISO 8608's 0.01-10 cycles/m, thesis section 2.3) ends below the
#: comfort band's 0.5 Hz, so the road's own band no longer reaches the weighted accelerations'
#: band; and the axle-delay ripple (period V / 12.21 m in frequency, eq. 57) would need ever more
#: nodes (0.001 km/h: ~6.5e6). Above MAX_SPEED (500 km/h) no road vehicle runs on an ISO 8608
#: road surface.
MIN_SPEED = COMFORT_BAND[0] / iso8608.SPATIAL_BAND[1]
MAX_SPEED = 500 / 3.6
#: Largest number of frequency nodes of one grid of the refinement sequence [-]. ~0.5 GB of
#: tables and work arrays per configuration block, a few seconds per configuration; the thesis
#: vehicle needs ~500 at 90 km/h and ~1.5e5 at MIN_SPEED.
MAX_NODES = 500_000

# Frequencies of a full block of configurations in :meth:`IntegrationPlan.panel_sums`.
_SUM_NODES = 512
# Check frequencies per configuration, log-spaced over the whole grid (both band edges included).
_N_CHECK = 6

#: (name, lo, hi) [Hz] of the bands at a speed [m/s]: :func:`ridecomfort.metrics.bands_for`.
bands_for = metric_defs.bands_for


@dataclass(frozen=True, eq=False)
class IntegrationPlan:
    """How a model's metrics are integrated at one speed on one road (eq. 60-63).

    Level 0 has ``panels_per_decade`` log panels per decade, no wider than ``max_width`` [Hz]
    (8 delay-ripple periods, eq. 57); level ``l`` splits each of them into ``2**l`` equal panels
    (:func:`~ridecomfort.quadrature.refined_grid`), and :meth:`integrate` takes each level-0
    panel of a configuration as deep as it needs. :meth:`mean_squares` turns output FRFs on a level's nodes into each metric's mean
    square and its estimated relative RMS error; any engine that supplies the FRFs gets the same
    integration (the benchmark uses this for python-control and ``ss2tf``).

    The metrics' meaning (band, gain, terms) is :mod:`ridecomfort.metrics`'s. The rows ``Cq``,
    ``Cu`` of a force output are its strut's coordinate d [m]; ``forces`` holds per such row
    ``(row, law)`` (:class:`~ridecomfort.metrics.StrutLaw` or ``NetworkLaw`` over the flattened
    batch of the model) and :meth:`mean_squares` multiplies its |D|^2 by |Z(jw)|^2 of each
    configuration (F = Z D; Z = k + j w c - w^2 b for a strut, a network's dynamic stiffness).

    Attributes
    ----------
    metrics : tuple of MetricSpec
        The metrics integrated, in order.
    outputs : tuple of str
        Names of the outputs the metrics need, in FRF row order.
    out_rows : ndarray of int
        Row of each metric's output in ``outputs``.
    Cq : ndarray
        Output coefficients on the DOFs [-, or m/rad for a rotation], (n_outputs, n).
    Cu : ndarray
        Output coefficients on the road inputs [-], (n_outputs, m).
    delays : ndarray
        Axle delays tau_n = l_n / V [s], (m,).
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road (displacement PSD).
    bands : tuple of (str, float, float)
        (name, lo, hi) of each band [Hz], from :func:`bands_for`.
    panels_per_decade : float
        Level-0 panel density [panels per decade of frequency].
    max_width : float
        Widest level-0 panel [Hz].
    tol : float
        Tolerance on the estimated relative quadrature error of each RMS value [-].
    max_refinements : int
        The number of doublings of the panel density allowed.
    terms : tuple
        Per metric, its further outputs ``(row in outputs, derivative relative to the metric's,
        factor)`` [factor in the metric's unit per unit of the term's signal].
    forces : tuple
        Per force output ``(row, law)``: its row and its element's law (impedance Z(jw) [N/m]
        per configuration of the flattened batch).
    """

    metrics: tuple               # MetricSpec of each metric
    outputs: tuple               # output names the metrics need, in row order
    out_rows: np.ndarray         # row (in ``outputs``) of each metric's output
    Cq: np.ndarray               # (n_outputs_needed, n) rows of the output matrix
    Cu: np.ndarray
    delays: np.ndarray           # tau_n [s]
    speed: float
    road: Road
    bands: tuple
    panels_per_decade: float
    max_width: float
    tol: float
    max_refinements: int
    terms: tuple = ()            # per metric: (row, derivative - the metric's, factor) of its terms
    forces: tuple = ()           # per force output row: (row, law: StrutLaw or NetworkLaw)
    _tables: dict = field(default_factory=dict, compare=False, repr=False)
    _lock: object = field(default_factory=threading.Lock, compare=False, repr=False)

    def grid(self, level: int) -> PanelGrid:
        """The panel grid of refinement ``level`` [Hz].

        Parameters
        ----------
        level : int
            Refinement level, 0 = coarsest.
        """
        return refined_grid(self.bands, self.panels_per_decade, self.max_width, level)

    def node_count(self, level: int) -> int:
        """Nodes of :meth:`grid` ``(level)``, counted without building it [-].

        Parameters
        ----------
        level : int
            Refinement level, 0 = coarsest.
        """
        return refined_node_count(self.bands, self.panels_per_decade, self.max_width, level)

    @property
    def check_frequencies(self) -> np.ndarray:
        """Frequencies [Hz] at which a configuration's solve accuracy is checked: log-spaced
        over the whole grid, both ends included (the rigid-strut error is largest at the low end,
        where w^2 M is smallest)."""
        lo = min(b[1] for b in self.bands)
        hi = max(b[2] for b in self.bands)
        return np.geomspace(lo, hi, _N_CHECK)

    def tables(self, level: int, part: slice = slice(None)):
        """(w [rad/s], E (m, nf) road phasors, W (n_metrics, nf, 2)) on the nodes ``part`` of
        a level's grid.

        W holds Kronrod and Gauss weights times |(jw)^d W(f)|^2 Gd(f), so a metric's mean square
        is |H(f)|^2 @ W; cached per level and part (thread-safe): a refined panel's alone.

        Parameters
        ----------
        level : int
            Refinement level, 0 = coarsest.
        part : slice
            The nodes of the level's grid (default all; :meth:`panels`).
        """
        key = _key(level, part)
        with self._lock:
            if key not in self._tables:
                self._tables[key] = self._make_tables(level, part)
        return self._tables[key]

    def _make_tables(self, level: int, part: slice):
        grid = self.grid(level)
        f = grid.f[part]
        W = np.empty((len(self.metrics), f.size, 2))
        with np.errstate(over="ignore", invalid="ignore"):     # checked just below
            gd = self.road.temporal_psd(f, self.speed)
            for i, metric in enumerate(self.metrics):
                base = metric_defs.frequency_gain(metric, f) * gd
                band = metric_defs.band_name(metric.band)
                W[i, :, 0] = base * grid.weights[band][part]
                W[i, :, 1] = base * grid.gauss[band][part]
        if not np.all(np.isfinite(W)):
            raise RideComfortError(
                f"the road PSD (Gd(n0) = {self.road.gd0:g} m^3, w = {self.road.waviness_text}) at "
                f"{self.speed:g} m/s overflows double precision on the {f[0]:.3g}-{f[-1]:.3g} Hz "
                "grid; use a physical road (ISO 8608 classes A-H: Gd(n0) = 16e-6 ... 0.26 m^3)")
        E = np.exp(-2j * np.pi * f[None, :] * self.delays[:, None])
        return 2 * np.pi * f, E, W

    def combos(self, level: int, part: slice = slice(None)) -> tuple:
        """The metrics that combine outputs (``MetricSpec.terms``) as the engines' combined
        signals on the nodes ``part`` of a level's grid: ``(row, ((row_k, alpha_k(w)), ...))``
        with alpha_k = factor (j w)^(d_k - d) (:func:`~ridecomfort.modification.combined_power`);
        the engines deliver their |.|^2 after the outputs' |Y|^2.

        Parameters
        ----------
        level : int
            Refinement level, 0 = coarsest.
        part : slice
            The nodes of the level's grid (default all).
        """
        if not any(self.terms):
            return ()
        jw = 1j * self.tables(level, part)[0]
        key = ("combos",) + _key(level, part)
        with self._lock:                 # once per level and part, like the tables
            if key not in self._tables:
                self._tables[key] = tuple(
                    (int(self.out_rows[i]), tuple((r, factor * jw**d) for r, d, factor in t))
                    for i, t in enumerate(self.terms) if t)
            return self._tables[key]

    @property
    def panel_count(self) -> int:
        """Panels of level 0 [-]; :meth:`integrate` refines each on its own."""
        return self.node_count(0) // NODES.size

    @property
    def _refinement(self) -> tuple:
        """(per metric the share of its tolerance a panel has: 1 / the panels in its band,
        :attr:`finest_level`), made once per plan."""
        if "refinement" not in self._tables:      # the same values if two threads make them
            W = self.tables(0)[2]
            in_band = (W[..., 0].reshape(W.shape[0], -1, NODES.size) != 0).any(axis=-1)
            self._tables["refinement"] = (1.0 / np.maximum(in_band.sum(axis=-1), 1),
                                          self.finest_level)
        return self._tables["refinement"]

    @property
    def finest_level(self) -> int:
        """The deepest level any panel may reach: ``max_refinements``, or less where that
        level's whole grid would exceed :data:`MAX_NODES` (the update engine's base receptances
        are computed on a level's whole grid) [-]."""
        level, nodes = 0, self.node_count(0)      # each level doubles the nodes
        while level < self.max_refinements and nodes * 2 ** (level + 1) <= MAX_NODES:
            level += 1
        return level

    def panels(self, level: int, first: int, count: int = 1) -> slice:
        """The nodes of the level's grid that refine level-0 panels ``first ... first + count
        - 1`` (15 2^level each).

        Parameters
        ----------
        level : int
            Refinement level, 0 = coarsest.
        first : int
            The first level-0 panel.
        count : int
            How many consecutive level-0 panels.
        """
        size = NODES.size * 2 ** int(level)
        return slice(first * size, (first + count) * size)

    def mean_squares(self, Y: np.ndarray, level: int, configs=None):
        """Mean squares and estimated relative RMS errors of each metric, shapes (b, n_metrics).

        ``Y`` (b, n_outputs_needed, nf) are the output FRFs on the level's nodes [m/m] (complex),
        or their squared magnitudes (real), then, for metrics that combine outputs, one row per
        combined signal's |.|^2 (:meth:`combos`). The error estimate is |K15 - G7| / (2 K15):
        half the relative error of the mean square. ``configs`` (b,) are the configurations of
        Y's rows in the model's flattened batch (default 0 ... b-1): a force output's row is
        its strut coordinate's, multiplied here by that configuration's |Z(jw)|^2 [(N/m)^2].

        Parameters
        ----------
        Y : ndarray
            Output FRFs [output unit per m of road] (complex) or their squared magnitudes (real),
            (b, n_outputs_needed, nf), then the combined signals' rows.
        level : int
            Refinement level, 0 = coarsest.
        configs : ndarray of int, optional
            Indices of the rows' configurations in the model's flattened batch (default 0 ... b-1).
        """
        kg = self.panel_sums(Y, level, slice(None), configs).sum(axis=2)
        return kg[..., 0], _relative_error(kg)

    def panel_sums(self, Y: np.ndarray, level: int, part: slice, configs=None) -> np.ndarray:
        """Kronrod and Gauss sums of each metric over each level-0 panel that the nodes
        ``part`` of the level refine, (b, n_metrics, n_panels, 2) [metric unit^2].

        Parameters
        ----------
        Y : ndarray
            The FRFs [output unit per m of road] or their squared magnitudes on the nodes
            ``part``, (b, n_outputs_needed, nodes), as for :meth:`mean_squares`.
        level : int
            Refinement level, 0 = coarsest.
        part : slice
            The nodes of the level's grid Y is on (:meth:`panels`).
        configs : ndarray of int, optional
            As for :meth:`mean_squares`.
        """
        W = self.tables(level, part)[2]
        which = [i for i, t in enumerate(self.terms) if t]
        if np.iscomplexobj(Y):
            S = Y.real**2 + Y.imag**2
            if which:
                combos = self.combos(level, part)
                S = np.concatenate([S, modification.combined_power(Y, combos)], 1)
        else:
            S = Y
        if self.forces:
            S = self._force_power(S, level, part, configs)
        if S.shape[1] != len(self.outputs) + len(which):
            raise ValueError(f"{S.shape[1]} response rows for {len(self.outputs)} outputs and "
                             f"{len(which)} combined signals")
        size = NODES.size * 2 ** int(level)
        n = S.shape[-1] // size
        W = W.reshape(len(self.metrics), n, size, 2)
        rows = [int(r) for r in self.out_rows]
        for j, i in enumerate(which):
            rows[i] = len(self.outputs) + j
        # one (1, size) @ (size, 2) product per configuration and panel, in slices of the batch:
        # a configuration's sums must not depend on how many others share a product (BLAS
        # kernels differ at the edges), and no product may be big enough for BLAS to thread it
        kg = np.empty((S.shape[0], len(self.metrics), n, 2))
        block = block_size(_BLOCK, _SUM_NODES, S.shape[-1])
        for s in range(0, S.shape[0], block):
            blk = S[s:s + block]
            for i, r in enumerate(rows):
                kg[s:s + block, i] = (blk[:, r].reshape(-1, n, 1, size) @ W[i])[:, :, 0]
        return kg

    def _force_power(self, S: np.ndarray, level: int, part: slice, configs) -> np.ndarray:
        """S with each force output's row times |Z(jw)|^2 of its configuration (a copy)."""
        w = self.tables(level, part)[0]
        configs = np.arange(S.shape[0]) if configs is None else np.asarray(configs)
        S = S.copy()
        for row, law in self.forces:
            S[:, row] *= law.impedance_power(w, configs)
        return S

    def integrate(self, response, b: int, configs=None):
        """Integrate ``b`` configurations, refining each level-0 panel on its own.

        ``response(sel, level, part)`` returns the FRFs (len(sel), n_outputs_needed, nodes) of
        the configurations ``sel`` on the nodes ``part`` (a slice) of the level's grid (a force
        output: its strut coordinate's). Every configuration starts on the whole level-0 grid.
        While the estimated error of one of its metrics (:meth:`mean_squares`, summed over its
        panels at their levels) exceeds ``tol``, each panel whose own estimate exceeds its share
        ``tol / n`` of that metric's (n: the panels in the metric's band) goes one level deeper,
        and its worst panel in any case (a bisection cuts a smooth panel's estimate ~2^14-fold).
        The panels of a call, their nodes and the order of every sum depend on the configuration
        alone, so its result does not depend on its batch. ``configs`` (b,): their indices in
        the model's flattened batch (default 0 ... b-1), for the force outputs' impedances.
        Returns mean squares and errors (b, n_metrics) and the level of each level-0 panel
        (b, :attr:`panel_count`); raises :class:`NotConverged` if a panel would have to go
        deeper than :attr:`finest_level`.

        Parameters
        ----------
        response : callable
            ``response(sel, level, part)``: the FRFs of configurations ``sel`` on the nodes
            ``part`` of the level's grid.
        b : int
            Number of configurations.
        configs : ndarray of int, optional
            Indices of the rows' configurations in the model's flattened batch (default 0 ... b-1).
        """
        configs = np.arange(b) if configs is None else np.asarray(configs)
        every = np.arange(b)
        sums = self.panel_sums(response(every, 0, slice(None)), 0, slice(None), configs)
        # Kronrod and Gauss sums per configuration, metric and level-0 panel, the panels last
        kron, gauss = (np.ascontiguousarray(sums[..., i]) for i in (0, 1))
        levels = np.zeros((b, kron.shape[2]), dtype=int)
        ms, err = np.empty((b, len(self.metrics))), np.empty((b, len(self.metrics)))
        active = every
        while True:
            k, g = (kron, gauss) if active.size == b else (kron[active], gauss[active])
            m = k.sum(axis=-1)
            e = np.abs(m - g.sum(axis=-1)) / np.maximum(2 * m, 1e-300)
            done = e.max(axis=-1) <= self.tol
            ms[active[done]], err[active[done]] = m[done], e[done]
            todo = ~done
            active, m, e = active[todo], m[todo], e[todo]
            if not active.size:
                return ms, err, levels
            # each panel's error relative to its metric's mean square, where the metric fails:
            # those over their share of the tolerance go deeper, and the worst in any case
            share, finest = self._refinement
            local = np.abs(k[todo] - g[todo]) / np.maximum(2 * m[..., None], 1e-300)
            local[e <= self.tol] = 0.0
            deeper = (local > self.tol * share[:, None]).any(axis=1)
            deeper[np.arange(active.size), local.max(axis=1).argmax(axis=-1)] = True
            new = levels[active] + deeper
            stuck = (new > finest).any(axis=1)
            if stuck.any():
                raise NotConverged.of(self, finest, active[stuck], e[stuck], m[stuck])
            for lev in np.unique(new[deeper]):
                for p in np.unique(np.nonzero(deeper & (new == lev))[1]):
                    sel = active[deeper[:, p] & (new[:, p] == lev)]
                    part = self.panels(lev, p)
                    sums = self.panel_sums(response(sel, lev, part), lev, part, configs[sel])
                    kron[sel, :, p], gauss[sel, :, p] = sums[:, :, 0, 0], sums[:, :, 0, 1]
            levels[active] = new


def _key(level: int, part: slice) -> tuple:
    """The cache key of a level's nodes ``part``."""
    return (int(level),) + ((part.start, part.stop) if part != slice(None) else ())


def _relative_error(kg: np.ndarray, scale=None) -> np.ndarray:
    """|K15 - G7| / (2 K15) of Kronrod and Gauss sums ``kg`` (..., 2), against ``scale`` (the
    Kronrod sum's own by default): half the relative error of a mean square, the RMS's [-]."""
    scale = kg[..., 0] if scale is None else scale
    return np.abs(kg[..., 0] - kg[..., 1]) / np.maximum(2 * scale, 1e-300)


class NotConverged(RideComfortError):
    """The refinement sequence ended (``max_refinements`` or :data:`MAX_NODES`) before every
    configuration's error estimate met the tolerance.

    ``configs`` are the unconverged configurations (indices of the batch integrated), ``errors``
    their estimates (len(configs), n_metrics) and ``mean_squares`` their last values; made by
    :meth:`of`. Constructible from the message alone, like any :class:`RideComfortError` (it
    pickles so, and callers re-raise ``type(exc)(message)``).

    Parameters
    ----------
    message : str
        The one-line error message.
    plan : IntegrationPlan or None
        The plan whose integration failed.
    level : int
        Refinement level, 0 = coarsest.
    configs : ndarray of int or None
        Indices of the unconverged configurations.
    errors : ndarray or None
        Their relative error estimates [-], (len(configs), n_metrics).
    mean_squares : ndarray or None
        Their last mean squares [metric unit^2], (len(configs), n_metrics).
    """

    def __init__(self, message: str, plan=None, level: int = 0, configs=None, errors=None,
                 mean_squares=None):
        super().__init__(message)
        self.plan, self.level, self.configs = plan, level, configs
        self.errors, self.mean_squares = errors, mean_squares

    @classmethod
    def of(cls, plan, level: int, configs, errors, mean_squares, cause: str = ""):
        """The failure of ``plan``'s integration after ``level`` refinements, its message ending
        with ``cause`` if given.

        Parameters
        ----------
        plan : IntegrationPlan
            The plan whose integration failed.
        level : int
            The last refinement level tried.
        configs : ndarray of int
            Indices of the unconverged configurations.
        errors : ndarray
            Their relative error estimates [-], (len(configs), n_metrics).
        mean_squares : ndarray
            Their last mean squares [metric unit^2], (len(configs), n_metrics).
        cause : str
            Why, if known (appended to the message).
        """
        finite = np.nan_to_num(errors, nan=np.inf)
        k = int(np.unravel_index(int(np.argmax(finite)), errors.shape)[1])
        where = f"in {level} refinements ({plan.node_count(level):.3g} nodes"
        where += (f", next over {MAX_NODES:.2g})" if level < plan.max_refinements else ")")
        if not np.all(np.isfinite(mean_squares)):
            why = "the response is not finite in double precision"
        else:
            why = f"worst {finite.max():.2g}, {plan.metrics[k].name}"
        message = (f"frequency integration did not converge to {plan.tol:g} {where}: {why}"
                   + (f"; {cause}" if cause else ""))
        return cls(message, plan, level, configs, errors, mean_squares)

    def __reduce__(self):
        # crosses process boundaries (dask workers of a sweep) as its message alone: the plan
        # holds a lock
        return type(self), (str(self),)

    def with_cause(self, cause: str) -> "NotConverged":
        """The same failure, its message ending with ``cause``.

        Parameters
        ----------
        cause : str
            Why (appended to the message).
        """
        return NotConverged.of(self.plan, self.level, self.configs, self.errors,
                               self.mean_squares, cause)


def integration_plan(model: LinearModel, speed: float, road: Road, *, tol: float = DEFAULT_TOL,
                     panels_per_decade: float = PANELS_PER_DECADE,
                     max_refinements: int = 8) -> IntegrationPlan:
    """The :class:`IntegrationPlan` of ``model``'s metrics at ``speed`` [m/s] on ``road``.

    Parameters
    ----------
    model : LinearModel
        The vehicle; array-valued parameters make a batch.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road (displacement PSD).
    tol : float
        Tolerance on the estimated relative quadrature error of each RMS value [-].
    panels_per_decade : float
        Level-0 panel density [panels per decade of frequency].
    max_refinements : int
        The number of doublings of the panel density allowed.
    """
    speed = check_speed_range(speed)
    if not model.metrics:
        raise RideComfortError(f"model {model.name!r} declares no comfort metrics")
    if not (np.isfinite(tol) and tol > 0):
        raise RideComfortError(f"tol must be > 0, got {tol!r}")
    names = list(model.output_names)
    wanted = tuple(dict.fromkeys(o for m in model.metrics for o in m.outputs))
    Cq, Cu = model.output_matrices()
    rows = [names.index(o) for o in wanted]
    terms = tuple(tuple((wanted.index(o), d, c) for o, d, c in metric_defs.relative_terms(m))
                  for m in model.metrics)
    elements = metric_defs.force_elements(model)
    metric_defs.check_terms(model.metrics, elements)
    forces = tuple((wanted.index(o), law) for o, law in elements.items() if o in wanted)
    tau = model.delays(speed)
    tau_max = float(np.max(tau)) if tau.size else 0.0
    # panels at most 8 delay-ripple periods wide (15 Kronrod nodes each) at level 0
    max_width = 8.0 / tau_max if tau_max > 0 else np.inf
    plan = IntegrationPlan(tuple(model.metrics), wanted,
                           np.array([wanted.index(m.output) for m in model.metrics]),
                           Cq[rows], Cu[rows], tau, speed, road,
                           bands_for(speed, model.metrics),
                           float(panels_per_decade), float(max_width), float(tol),
                           int(max_refinements), terms, forces)
    nodes = plan.node_count(0)
    if nodes > MAX_NODES:
        raise RideComfortError(
            f"the frequency grid at {speed:g} m/s ({speed * 3.6:g} km/h) would need {nodes:.3g} "
            f"nodes (limit {MAX_NODES:.2g}): {panels_per_decade:g} panels per decade, no wider "
            f"than {max_width:.3g} Hz (the axle-delay ripple, longest delay {tau_max:.3g} s); "
            "raise the speed or lower panels_per_decade")
    return plan


def check_speed_range(speed) -> float:
    """``speed`` [m/s] if finite and within [:data:`MIN_SPEED`, :data:`MAX_SPEED`], else a
    :class:`RideComfortError` saying why (with the grid the speed would need when too low).

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s].
    """
    speed = iso8608.check_speed(speed)
    if speed < MIN_SPEED * (1 - 1e-12):     # 0.18 km/h / 3.6 rounds just below 0.05 m/s
        lo, hi = iso8608.temporal_band(speed)
        raise RideComfortError(
            f"speed {speed:.3g} m/s ({speed * 3.6:.3g} km/h) is below {MIN_SPEED:g} m/s "
            f"({MIN_SPEED * 3.6:g} km/h): the road band 0.01V-10V = {lo:.2g}-{hi:.2g} Hz then "
            f"ends below the {COMFORT_BAND[0]:g} Hz comfort band, and the axle-delay ripple "
            f"would need ~{_nodes_at(speed):.2g} frequency nodes on the first grid; use >= "
            f"{MIN_SPEED * 3.6:g} km/h")
    if speed > MAX_SPEED:
        raise RideComfortError(
            f"speed {speed:.3g} m/s ({speed * 3.6:.3g} km/h) is above {MAX_SPEED:.4g} m/s "
            f"({MAX_SPEED * 3.6:g} km/h), faster than any road vehicle runs on an ISO 8608 road")
    return speed


def _nodes_at(speed: float, delay_length: float = 12.21) -> float:
    """Level-0 nodes of the grid at ``speed`` [m/s] for a vehicle whose last axle is
    ``delay_length`` [m] behind the first (the thesis vehicle's 12.21 m) [-]."""
    max_width = 8.0 * speed / delay_length
    return refined_node_count(bands_for(speed), PANELS_PER_DECADE, max_width, 0)

