"""Time-domain engine: a linear vehicle model driven over a road profile.

Every axle meets the same profile, the axle l_n behind the first one tau_n = l_n / V later
(thesis eq. 58): input n at time t is the profile height under axle n,

    u_n(t) = z(x_f(0) + V t - l_n),

with the first axle starting at x_f(0) = x0 + max l_n, so that the last axle is on the profile
from t = 0 and the run ends when the first axle reaches the profile's end.

The state space is :func:`ridecomfort.state_space.smooth_input_system`'s: x = (q, q') for an
ordinary model (thesis eq. 50-55); a network element's internal nodes add second-order,
velocity-only or first-order states (:mod:`ridecomfort.state_space`), and a tyre with damping
(road-rate forcing Cf u') is carried exactly by the state x~ = x - B_1 u, which obeys
x~' = A x~ + B u with B = B_0 + A B_1. It is discretised exactly for an input linear between
samples and propagated in blocks, from static equilibrium on the first road heights
(:mod:`ridecomfort.discretisation`).

Outputs are exact readouts of the state, the road heights and the road's slope on each step
(:mod:`ridecomfort.time_readout`): accelerations of position outputs from the state equation
(y'' = C A^2 x + ..., not finite differences), a strut's force F = k d + c d' + b d'' and a
network element's force summed over the links at its terminal. An inerter on a road input is
refused (its force follows the road's acceleration, impulses for a sampled road).

The metrics of a run (what a metric means is :mod:`ridecomfort.metrics`'s, as for the
frequency engine) are :mod:`ridecomfort.time_metrics`'s.

The run is produced block by block (:func:`simulate_blocks`, the state x_k and the last road
heights carried over), so it can also be reduced on the fly: :func:`simulate_road` takes a road
synthesized block by block (:class:`~ridecomfort.iso8608_stream.StreamedProfile`) and computes
the ISO 2631-1 metrics as the blocks come (:class:`StreamingEvaluation`), keeping only a window
of the time histories: memory does not depend on the length of the road. :func:`simulate` keeps
the whole run (the same blocks, concatenated).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import iso8608, state_space, time_readout
from .discretisation import (discretize_foh, equilibrium, initial_state, propagate,  # noqa: F401
                             static_equilibrium)
from .errors import RideComfortError, positive_number
from .iso8608 import RoadProfile
from .model import LinearModel
from .time_metrics import (StreamingEvaluation, TimeEvaluation, evaluate_simulation,  # noqa: F401
                           frequency_reference)

__all__ = [
    "DEFAULT_FS", "STEP_COST_S", "Simulation", "run_plan", "axle_inputs", "discretize_foh",
    "propagate", "static_equilibrium", "initial_state", "equilibrium", "SimulationBlock",
    "simulate_blocks",
    "simulate", "TimeEvaluation", "evaluate_simulation", "StreamingEvaluation", "RoadRun",
    "simulate_road", "recorded_samples", "estimated_run_time", "frequency_reference",
]

#: Default sample rate [Hz]: 10 x the 80 Hz top of the ISO 2631-1 comfort band, plus margin.
DEFAULT_FS = 1000.0
#: Time steps propagated at once (bounds the memory of the state history) [-].
_CHUNK_STEPS = 65536
#: Wall time per time step of a streamed run of the 14-DOF vehicle with its metrics [s]:
#: measured on the project's 2-core machine (shared; see README), for run-time estimates only.
STEP_COST_S = 6e-6


@dataclass(frozen=True)
class Simulation:
    """Time histories of a model driven over a road profile.

    Attributes
    ----------
    t : ndarray, shape (nt,)
        Time [s], t = k / fs.
    outputs : dict[str, ndarray]
        Each requested model output (Table 3.5) at every t [m]: positions from the model's
        reference, deflections relative to the unloaded spring lengths (static deflection under
        gravity excluded, as in the linear model); a force output's strut force [N]
        (``kind="force"``: k d + c d' + b d'', its dynamic part).
    accelerations : dict[str, ndarray]
        Second time derivative of each requested position output [m/s^2], from the state space.
    inputs : ndarray, shape (nt, m)
        Road height under each axle [m] (the model's road inputs, in order).
    speed : float
        Vehicle speed [m/s].
    input_names : tuple[str, ...]
        Names of the road inputs (columns of ``inputs``).
    distance : ndarray, shape (nt,)
        Position of the first axle on the profile [m].
    """

    t: np.ndarray
    outputs: dict
    accelerations: dict
    inputs: np.ndarray
    speed: float
    input_names: tuple = ()
    distance: np.ndarray = field(default=None, repr=False)

    @property
    def fs(self) -> float:
        """Sample rate [Hz]."""
        return float((self.t.size - 1) / (self.t[-1] - self.t[0]))

    @property
    def duration(self) -> float:
        """Duration T = N / fs of the N samples [s]: each sample stands for 1 / fs, the
        rectangle rule of the RMS and VDV (as ``assess`` and :func:`iso2631.assess_axis`)."""
        return float(self.t.size / self.fs)


def _extent(profile) -> tuple:
    """(x0, x_end) [m] of a :class:`RoadProfile` or a :class:`~ridecomfort.iso8608_stream.
    StreamedProfile`."""
    if isinstance(profile, RoadProfile):
        return float(profile.x[0]), float(profile.x[-1])
    return float(profile.x0), float(profile.x_end)


def _pieces(profile):
    """The profile as consecutive (x [m], z [m]) pieces."""
    if isinstance(profile, RoadProfile):
        return iter([(profile.x, profile.z)])
    return profile.pieces()


def run_plan(model: LinearModel, profile, speed: float, fs: float):
    """(lags [m], x_start [m], nt): the axles' positions behind the first one, where the first
    axle starts (the last one on the profile's first point) and the number of samples of a run
    over ``profile`` (a :class:`RoadProfile` or a ``StreamedProfile``) at ``speed`` [m/s] and
    ``fs`` [Hz]; the run ends when the first axle reaches the profile's end (eq. 58).

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    profile : RoadProfile or StreamedProfile
        The road [m].
    speed : float
        Vehicle speed V [m/s].
    fs : float
        Sample rate [Hz].
    """
    speed = iso8608.check_speed(speed)
    fs = _check_fs(fs)
    lags = model.input_positions                         # [m] behind the first axle
    if np.any(lags < 0):
        raise RideComfortError("road input positions must be >= 0 m behind the first axle")
    x0, x_end = _extent(profile)
    x_start = x0 + float(lags.max())
    travel = x_end - x_start                             # [m] the first axle can still go
    nt = int(np.floor(travel / speed * fs * (1 + 1e-12))) + 1
    if travel <= 0 or nt < 2:
        raise RideComfortError(f"a {x_end - x0:g} m road is too short for a vehicle whose "
                               f"axles span {lags.max():g} m at {speed:g} m/s and {fs:g} Hz")
    return lags, x_start, nt


def axle_inputs(model: LinearModel, profile: RoadProfile, speed: float, fs: float):
    """Time axis and road height under each axle for a run over ``profile`` (eq. 58).

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    profile : RoadProfile
        The road [m].
    speed : float
        Vehicle speed V [m/s].
    fs : float
        Sample rate [Hz].

    Returns
    -------
    t : ndarray, shape (nt,)
        Time [s].
    u : ndarray, shape (nt, m)
        Road height at each road input [m].
    x_front : ndarray, shape (nt,)
        Distance of the first axle along the profile [m].
    """
    lags, x_start, nt = run_plan(model, profile, speed, fs)
    t = np.arange(nt) / float(fs)
    x_front = x_start + float(speed) * t
    u = profile.at(x_front[:, None] - lags[None, :])
    return t, u, x_front


class _ProfileWindow:
    """The stretch of a profile that the axles are on, pulled piece by piece as they advance.

    Heights come from :meth:`RoadProfile.at` on the samples held (linear interpolation between
    the same two samples as on the whole profile, so the same numbers); samples behind the last
    axle are dropped.
    """

    def __init__(self, pieces):
        self._pieces = pieces
        self.x = np.empty(0)
        self.z = np.empty(0)

    def at(self, s: np.ndarray) -> np.ndarray:
        lo, hi = float(np.min(s)), float(np.max(s))
        xs, zs = [self.x], [self.z]
        end = self.x[-1] if self.x.size else -np.inf
        while end < hi:
            piece = next(self._pieces, None)
            if piece is None:
                break
            xs.append(piece[0])
            zs.append(piece[1])
            end = piece[0][-1]
        x, z = np.concatenate(xs), np.concatenate(zs)
        keep = min(max(0, int(np.searchsorted(x, lo, side="right")) - 1), x.size - 2)
        self.x, self.z = x[keep:], z[keep:]
        return RoadProfile(self.x, self.z).at(s)


@dataclass(frozen=True)
class SimulationBlock:
    """Consecutive samples of a run (see :func:`simulate_blocks`).

    ``start`` is the index of the block's first sample in the run; ``t`` [s], ``inputs``
    (k, m) [m], ``distance`` [m], ``outputs`` and ``accelerations`` (name -> (k,) [m], [m/s^2])
    as in :class:`Simulation`.

    Attributes
    ----------
    start : int
        Index of the block's first sample in the run.
    t : ndarray
        Time [s], (k,).
    inputs : ndarray
        Road height under each road input [m], (k, m).
    distance : ndarray
        Position of the first axle on the profile [m], (k,).
    outputs : dict of str to ndarray
        Output name to its samples [m or rad], (k,).
    accelerations : dict of str to ndarray
        Position output name to its second derivative [m/s^2 or rad/s^2], (k,).
    """

    start: int
    t: np.ndarray
    inputs: np.ndarray
    distance: np.ndarray
    outputs: dict
    accelerations: dict


def _check_single(model: LinearModel, outputs):
    if model.batch_shape != ():
        raise RideComfortError(f"simulate takes one configuration; {model.name} is a batch of "
                               f"shape {model.batch_shape}")
    names = model.output_names if outputs is None else tuple(outputs)
    unknown = [n for n in names if n not in model.output_names]
    if unknown:
        raise RideComfortError(f"{model.name} has no output(s) {', '.join(unknown)}; it has "
                               f"{', '.join(model.output_names)}")
    return names


def simulate_blocks(model: LinearModel, profile, speed: float, fs: float = DEFAULT_FS,
                    outputs=None):
    """Drive ``model`` over ``profile`` and yield the run in :class:`SimulationBlock` pieces.

    Same arguments and arithmetic as :func:`simulate` (which concatenates these blocks), but
    only one block of :data:`_CHUNK_STEPS` steps and the stretch of road under the axles are
    held at a time, so memory does not grow with the run. ``profile`` is a
    :class:`RoadProfile` or a :class:`~ridecomfort.iso8608_stream.StreamedProfile` (a road
    synthesized block by block). The state (x_k and the last road heights) is carried from
    block to block. Arguments are checked at the call; the blocks come as they are iterated.

    Parameters
    ----------
    model : LinearModel
        One configuration (no batch).
    profile : RoadProfile or StreamedProfile
        The road [m].
    speed : float
        Vehicle speed V [m/s].
    fs : float
        Sample rate [Hz].
    outputs : sequence of str, optional
        Model outputs to record (default: all).
    """
    speed = iso8608.check_speed(speed)
    fs = _check_fs(fs)
    names = _check_single(model, outputs)
    mats = model.validate()
    sis = state_space.smooth_input_system(model, mats)
    lags, x_start, nt = run_plan(model, profile, speed, fs)
    Phi, G0, G1 = discretize_foh(sis.A, sis.B, 1.0 / fs)
    readouts = time_readout.output_rows(model, names, sis)
    # Accelerations of positions (and of the angles a metric takes the acceleration of, e.g. a
    # weighted pitch) that do not contain the road height itself (its u'' would be a train of
    # impulses for a piecewise-linear road).
    angles = {o for m in model.metrics for o, d in ((m.output, m.derivative),
                                                     *((t[0], t[1]) for t in m.terms)) if d == 2}
    Cu = model.output_matrices()[1]
    acc_names, acc = [], []
    for nm, r in zip(names, readouts):
        o = model.output(nm)
        if not (o.kind == "position" or (o.kind == "angle" and nm in angles)) \
                or np.any(Cu[model.output_names.index(nm)]):
            continue
        what = f"the acceleration of {nm}"
        acc_names.append(nm)
        acc.append(time_readout.derivative(time_readout.derivative(r, sis, what), sis, what))
    # one output map for positions/deflections/forces and accelerations (u' the slope of the
    # step ending at the sample)
    maps = time_readout.stacked([*readouts, *acc])
    road = _ProfileWindow(_pieces(profile))

    def heights(k0, k1):
        t = np.arange(k0, k1) / fs
        x_front = x_start + speed * t
        return t, x_front, road.at(x_front[:, None] - lags[None, :])

    def block(start, t, u, x_front, Y):
        out = {nm: Y[:, i].copy() for i, nm in enumerate(names)}
        acc = {nm: Y[:, len(names) + i].copy() for i, nm in enumerate(acc_names)}
        return SimulationBlock(start, t, u, x_front, out, acc)

    def run():
        t, x_front, u = heights(0, 1)
        x_last = initial_state(sis, mats, u[0], model.name)
        Y0 = time_readout.evaluate(maps, x_last[None], u[:1], u[:1], fs)     # at rest
        u_last = u[0]
        for s in range(0, nt - 1, _CHUNK_STEPS):
            e = min(s + _CHUNK_STEPS, nt - 1)
            tb, xb, ub = heights(s + 1, e + 1)
            u_prev = np.vstack([u_last[None, :], ub[:-1]])
            forcing = u_prev @ G0.T + ub @ G1.T
            X = propagate(Phi, forcing, x_last)
            Yb = time_readout.evaluate(maps, X[1:], ub, u_prev, fs)
            x_last, u_last = X[-1], ub[-1]
            if s == 0:           # the first block starts at the equilibrium sample
                tb, xb = np.concatenate([t, tb]), np.concatenate([x_front, xb])
                ub, Yb = np.vstack([u, ub]), np.vstack([Y0, Yb])
            yield block(0 if s == 0 else s + 1, tb, ub, xb, Yb)

    return run()


def simulate(model: LinearModel, profile: RoadProfile, speed: float, fs: float = DEFAULT_FS,
             outputs=None) -> Simulation:
    """Drive ``model`` over ``profile`` at constant ``speed`` and record its outputs.

    Parameters
    ----------
    model : LinearModel
        One configuration (no batch); tyre damping is taken, an inerter on a road input is
        refused.
    profile : RoadProfile
        The road [m]; every axle is on it for the whole run.
    speed : float
        Vehicle speed V [m/s].
    fs : float
        Sample rate [Hz] (default 1000 Hz, >= 10 x 80 Hz). The discretisation is exact for an
        input linear between samples; the road itself is sampled every V / fs metres.
    outputs : sequence of str, optional
        Model outputs to record (default: all of them, Table 3.5).

    Returns
    -------
    Simulation
        The whole run in memory; :func:`simulate_blocks` gives it block by block and
        :func:`simulate_road` reduces it to the ISO 2631-1 metrics on the fly.
    """
    blocks = list(simulate_blocks(model, profile, speed, fs, outputs))
    return _concatenate(blocks, float(speed), tuple(r.name for r in model.road_inputs))


def _concatenate(blocks, speed: float, input_names: tuple) -> Simulation:
    def cat(get):
        return np.concatenate([get(b) for b in blocks])
    first = blocks[0]
    out = {nm: cat(lambda b, nm=nm: b.outputs[nm]) for nm in first.outputs}
    acc = {nm: cat(lambda b, nm=nm: b.accelerations[nm]) for nm in first.accelerations}
    return Simulation(cat(lambda b: b.t), out, acc, cat(lambda b: b.inputs), speed, input_names,
                      cat(lambda b: b.distance))


def _check_fs(fs) -> float:
    return positive_number("sample rate [Hz]", fs)


@dataclass(frozen=True)
class RoadRun:
    """Result of :func:`simulate_road`.

    ``evaluation``: the metrics of the whole run (``weighted``: the weighted accelerations of
    the recorded window); ``record``: the :class:`Simulation` of the first ``record_s`` seconds
    (None if nothing was recorded); ``banded``: band-limited values (or None); ``n_samples`` and
    ``fs`` [Hz] of the whole run, ``duration`` = n_samples / fs [s].

    Attributes
    ----------
    evaluation : TimeEvaluation
        The metrics of the whole run.
    record : Simulation or None
        The first ``record_s`` seconds, or None if nothing was recorded.
    banded : TimeEvaluation or None
        Band-limited values, or None.
    n_samples : int
        Samples of the whole run.
    fs : float
        Sample rate [Hz].
    """

    evaluation: TimeEvaluation
    record: Simulation | None
    banded: TimeEvaluation | None
    n_samples: int
    fs: float

    @property
    def duration(self) -> float:
        return self.n_samples / self.fs


def simulate_road(model: LinearModel, profile, speed: float, fs: float = DEFAULT_FS, *,
                  record_s: float = np.inf, band=None, progress=None) -> RoadRun:
    """Drive ``model`` over ``profile`` and compute the ISO 2631-1 metrics on the fly.

    Block by block (:func:`simulate_blocks`, :class:`StreamingEvaluation`): peak memory is one
    block plus the recorded window, whatever the length. The numbers equal
    :func:`evaluate_simulation` of :func:`simulate` to rounding (sums taken per block).

    Parameters
    ----------
    model, profile, speed, fs
        As :func:`simulate_blocks` (``profile`` may be a ``StreamedProfile``) [m, m/s, Hz].
    record_s : float
        Keep the time histories of the first ``record_s`` seconds [s] (default: all; 0 or less
        than two samples: none).
    band : (float, float), optional
        Also compute the weighted RMS values inside this band [Hz] (``banded``).
    progress : callable, optional
        Called with the number of samples done after each block (e.g. a progress bar's update).
    """
    blocks = simulate_blocks(model, profile, speed, fs)
    stream = StreamingEvaluation(model, fs, band)
    keep = recorded_samples(run_plan(model, profile, speed, fs)[2], fs, record_s)
    kept, weighted, n_weighted = [], {}, {}

    def collect(w):                 # weighted samples lag a few with oversampling: count them
        for k, v in w.items():
            if n_weighted.get(k, 0) < keep:
                weighted.setdefault(k, []).append(v)
                n_weighted[k] = n_weighted.get(k, 0) + v.size

    n = 0
    for blk in blocks:
        collect(stream.add(blk))
        if blk.start < keep:
            kept.append(blk)
        n = blk.start + blk.t.size
        if progress is not None:
            progress(blk.t.size)
    collect(stream.finish())
    record = None
    if kept:
        sim = _concatenate(kept, float(speed), tuple(r.name for r in model.road_inputs))
        record = _head(sim, keep)
        weighted = {k: np.concatenate(v)[:keep] for k, v in weighted.items()}
    return RoadRun(stream.evaluation(weighted if record is not None else {}), record,
                   stream.banded() if band is not None else None, n, float(fs))


def recorded_samples(n_samples: int, fs: float, record_s: float) -> int:
    """Samples of a run of ``n_samples`` at ``fs`` [Hz] that :func:`simulate_road` keeps for
    ``record_s`` [s]: the first floor(record_s fs), at most all, and none if fewer than two.

    Parameters
    ----------
    n_samples : int
        Samples of the run.
    fs : float
        Sample rate [Hz].
    record_s : float
        Time to record [s].
    """
    keep = n_samples if not np.isfinite(record_s) else \
        min(n_samples, int(np.floor(max(0.0, float(record_s)) * fs + 1e-9)))
    return keep if keep >= 2 else 0


def _head(sim: Simulation, size: int) -> Simulation:
    """The first ``size`` samples of ``sim``."""
    return Simulation(sim.t[:size], {k: v[:size] for k, v in sim.outputs.items()},
                      {k: v[:size] for k, v in sim.accelerations.items()}, sim.inputs[:size],
                      sim.speed, sim.input_names, sim.distance[:size])


def estimated_run_time(n_samples: int) -> float:
    """Estimated wall time [s] of a streamed run of ``n_samples`` samples of the 14-DOF vehicle
    (:data:`STEP_COST_S` per sample; a smaller model runs faster).

    Parameters
    ----------
    n_samples : int
        Samples of the run.
    """
    return float(n_samples) * STEP_COST_S
