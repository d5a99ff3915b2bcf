"""The twin's time run on a prescribed road: static equilibrium on the first road heights, then
trapezoidal-rule integration with the road as a first-order hold (like
:func:`ridecomfort.timedomain.simulate`), the outputs read exactly (:mod:`.readout`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..errors import RideComfortError
from ..gravity import STANDARD_GRAVITY
from .readout import _coordinates_from, _element_coordinates, _record, _tyre_loads
from .solve import _quiet, _release_holds, _settings, static_equilibrium
from .twin import Twin, _exudyn, build

__all__ = ["TwinSimulation", "first_order_hold", "PROGRESS_EVERY", "simulate"]


@dataclass(frozen=True)
class TwinSimulation:
    """Time histories of the twin.

    Attributes
    ----------
    t : ndarray
        Time [s].
    outputs : dict[str, ndarray]
        Exact nonlinear counterparts of the vehicle's outputs, static offset (flat road, gravity)
        removed: positions [m] along their direction, pitch angles [rad], element deflections
        and relative displacements [m] along their (turning) direction, element forces [N]
        (:func:`~ridecomfort.multibody.element_force`: k d + c d' + b d'', rates by central
        differences).
    coordinates : dict[str, ndarray]
        The description's coordinates [m, rad]: displacements from the design position,
        theta = -phi (nose-down positive).
    static_offset : dict[str, float]
        Outputs at the flat-road static equilibrium [m, rad; forces: 0] (subtracted).
    static_coordinates : dict[str, float]
        Coordinates at the flat-road static equilibrium [m, rad].
    cpu_seconds : float
        Wall time of the time integration [s].
    tyre_loads : dict[str, ndarray]
        Vertical load of each tyre spring, static plus dynamic [N] (compression > 0).
    static_tyre_loads : dict[str, float]
        The same at the flat-road static equilibrium [N].
    """

    t: np.ndarray
    outputs: dict
    coordinates: dict
    static_offset: dict
    static_coordinates: dict
    cpu_seconds: float
    tyre_loads: dict = field(default_factory=dict)
    static_tyre_loads: dict = field(default_factory=dict)


def first_order_hold(t, u):
    """The inputs ``u`` (nt, m) sampled at uniform times ``t`` (nt,) [s] as a function of time.

    Linear between samples, held at the end values outside ``t``. Each call costs O(1): the
    sample interval is found by division, not by searching the record (a search, or
    ``np.interp`` on a column of ``u``, costs O(nt) per call and made a run's cost grow with the
    square of its length).

    Parameters
    ----------
    t : ndarray
        Uniform sample times [s], (nt,).
    u : ndarray
        Samples [any unit, e.g. m], (nt, m).
    """
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    t0, h = float(t[0]), float(t[-1] - t[0]) / (t.size - 1)
    du = np.diff(u, axis=0)
    last = t.size - 2

    def at(time: float) -> np.ndarray:
        x = (float(time) - t0) / h
        k = min(max(int(np.floor(x)), 0), last)
        return u[k] + min(max(x - k, 0.0), 1.0) * du[k]

    return at



#: Integration steps between two calls of a run's ``progress`` callback [-].
PROGRESS_EVERY = 250


def _check_time_run(twin: Twin) -> None:
    """A time run needs the road's rate for tyre damping or a tyre inerter: refused."""
    for el in twin.elements:
        if el.tyre_input is not None and (el.c or el.b):
            raise RideComfortError(
                f"tyre {el.name!r}: the twin's time run cannot give a tyre's damping or "
                "inertance to the road (they need the road's rate, which a road sampled with "
                "first-order hold has only piecewise; the linear time engine refuses it too): "
                "set its c and b to 0 for a time run")


def simulate(vehicle, params, t, u, *, hold: Mapping[str, float] | None = None,
             gravity: float = STANDARD_GRAVITY, preload: str = "design", substeps: int = 1,
             progress=None) -> TwinSimulation:
    """Run the twin with prescribed road heights ``u`` (shape (nt, n_inputs)) at times ``t``.

    The twin starts at rest in its static equilibrium on u[0], its free rigid-body coordinates
    held at ``hold`` (e.g. the linear model's static state, so both share the free fore-aft
    position), like :func:`ridecomfort.timedomain.simulate`. Between samples the road is linear
    (first-order hold), and each integration step (``substeps`` per sample, trapezoidal rule)
    sees the road at its end time, where the step's equations are solved.

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle description.
    params : ParameterSet or mapping or None
        Its parameters [SI] (see :func:`build`).
    t : ndarray, shape (nt,)
        Uniform times [s], t[0] = 0.
    u : ndarray, shape (nt, n_inputs)
        Road heights under the tyres [m] (``Simulation.inputs`` of the linear run).
    hold : mapping, optional
        Values of the held free coordinates [m, rad] at the start (default 0).
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    preload : {"design", "none"}
        As in :func:`build`.
    substeps : int
        Integration steps per sample interval.
    progress : callable, optional
        Called as ``progress(seconds)`` with the simulated time [s] advanced since its last call,
        every :data:`PROGRESS_EVERY` steps and at the end (e.g. a tqdm bar's ``update``).

    Returns
    -------
    TwinSimulation
    """
    import time

    exu = _exudyn()
    twin = build(vehicle, params, gravity=gravity, preload=preload)
    _check_time_run(twin)
    t = np.asarray(t, dtype=float)
    u = np.asarray(u, dtype=float)
    m = len(twin.tyres)
    if t.ndim != 1 or t.size < 2 or u.shape != (t.size, m):
        raise RideComfortError(f"the twin needs times (nt,) [s] and road heights (nt, {m}) [m]")
    dt = np.diff(t)
    if abs(t[0]) > 1e-12 or np.ptp(dt) > 1e-9 * dt.mean():
        raise RideComfortError("the twin needs uniform times starting at 0 s")
    substeps = int(substeps)
    if substeps < 1:
        raise RideComfortError("substeps must be >= 1")
    mbs = twin.mbs
    q_flat = static_equilibrium(twin)      # the design position's: free coordinates at 0
    static_coords = {k: float(v[0]) for k, v in _coordinates_from(twin, q_flat).items()}
    static_equilibrium(twin, u[0], hold)
    _release_holds(twin)

    h = float(dt.mean()) / substeps
    steps = (t.size - 1) * substeps

    road_at = first_order_hold(t, u)
    reported = [0.0, 0]          # simulated time reported so far [s], steps since
    interrupted = []

    def road(mbs_, time_):
        try:
            twin.set_road(road_at(time_))
            reported[1] += 1
            if progress is not None and reported[1] >= PROGRESS_EVERY:
                progress(time_ - reported[0])
                reported[:] = [time_, 0]
        except BaseException as exc:   # Ctrl-C or SIGTERM lands here: Exudyn would wrap it in
            interrupted.append(exc)    # an error with a traceback; stop and re-raise it below
            return False
        return True

    mbs.SetPreStepUserFunction(road)
    ss = _settings(exu, h, steps, h * steps)
    if twin.stats.get("massless"):
        # A massless network node makes M singular, so Exudyn cannot solve M q'' = f for the
        # initial accelerations (it warns and takes 0). The run starts at rest in static
        # equilibrium, where every acceleration is 0 exactly: take that without the solve.
        ss.timeIntegration.generalizedAlpha.computeInitialAccelerations = False
    if twin.network_nodes:
        # At rest (a flat stretch of road) a step's residual is the round-off of the preloaded
        # springs' cancelling forces, ~1e-11 N for a quarter car's, above the 1e-12 N absolute
        # tolerance, and Newton cannot reduce it: accept residuals at 1e-13 of the largest
        # static force (1e-13 N per N: 2.8e-10 N there, i.e. 1e-14 m of a 20 kN/m spring).
        ss.timeIntegration.newton.absoluteTolerance = max(
            ss.timeIntegration.newton.absoluteTolerance, 1e-13 * twin.stats["static_force"])
    ss.solution.sensors.writePeriod = h * substeps * (1 - 1e-9)
    start = time.perf_counter()
    ok = _quiet(exu, lambda: mbs.SolveDynamic(ss))
    elapsed = time.perf_counter() - start
    if interrupted:
        raise interrupted[0]
    if not ok:
        raise RideComfortError("the multibody twin's time integration failed (road too rough "
                               "for the step size? try more substeps)")
    if progress is not None:
        progress(max(float(t[-1]) - reported[0], 0.0))
    Q = np.zeros((t.size, mbs.systemData.ODE2Size()))
    for name, sensor in twin.sensors.items():
        data = np.asarray(mbs.GetSensorStoredData(sensor))
        times, values = data[:, 0], data[:, 1:]
        take = np.rint(times / (h * substeps)).astype(int)
        keep = (take >= 0) & (take < t.size) & (np.abs(times - take * h * substeps) < 0.1 * h)
        if np.unique(take[keep]).size != t.size:  # pragma: no cover - Exudyn sampling changed
            raise RuntimeError("the twin's sensors missed output samples")
        i0 = int(mbs.GetNodeODE2Index(twin.node_index(name)))
        Q[take[keep], i0:i0 + values.shape[1]] = values[keep]
    fs = 1.0 / float(dt.mean())
    outputs, offset = _record(twin, Q, u, q_flat, fs)
    coords = _element_coordinates(twin, Q, u)
    flat = _element_coordinates(twin, q_flat, np.zeros((1, m)))
    return TwinSimulation(t, outputs, _coordinates_from(twin, Q), offset, static_coords, elapsed,
                          _tyre_loads(twin, coords),
                          {k: float(v[0]) for k, v in _tyre_loads(twin, flat).items()})

