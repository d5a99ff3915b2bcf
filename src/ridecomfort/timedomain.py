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
x~' = A x~ + B u with B = B_0 + A B_1. It is discretised exactly for an input that is linear
between samples (first-order hold, as ``scipy.signal.lsim`` does): one matrix exponential of the
augmented matrix

    expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]])

gives Phi = e^{A h} and the two input matrices, and the recurrence

    x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}

is then evaluated in blocks (all blocks' zero-state responses at once, then the block-start states
in sequence), so a 200 000-step run costs a few hundred small matrix products instead of 200 000
Python iterations. The matrix exponential is exact for the rigid-body fore-aft mode of the 14-DOF
model (a double zero eigenvalue, a Jordan block no modal decomposition could represent).

The run starts from static equilibrium on the first road heights, K q0 = Kf u(0), q0' = 0, so
there is no start-up transient from the vehicle settling. K is singular (x_tr is a free
rigid-body coordinate); ``LinearModel.validate`` guarantees the road does not force that free
mode, so the least-squares (minimum-norm) solution is an exact equilibrium, which is checked.

Outputs are exact readouts of the state, the road heights and the road's slope on each step
(:mod:`ridecomfort.time_readout`): accelerations of position outputs from the state equation
(y'' = C A^2 x + ..., not finite differences), a strut's force F = k d + c d' + b d'' and a
network element's force summed over the links at its terminal. An inerter on a road input is
refused (its force follows the road's acceleration, impulses for a sampled road).

What a metric means (band, weighting, terms, reduction, vector sums) is
:mod:`ridecomfort.metrics`'s, as for the frequency engine.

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

from . import iso8608, metrics as metric_defs, state_space, time_readout
from .errors import RideComfortError, positive_number
from .iso8608 import RoadProfile
from .model import LinearModel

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


def discretize_foh(A: np.ndarray, B: np.ndarray, h: float):
    """Exact discretisation of x' = A x + B u for u linear between samples (first-order hold).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix [1/s].
    B : ndarray, shape (n, m)
        Input matrix [state unit / (input unit s)].
    h : float
        Sample interval [s].

    Returns
    -------
    Phi, G0, G1 : ndarray
        x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}; Phi = e^{A h}, G0 + G1 = int_0^h e^{A s} ds B.
    """
    n, m = B.shape
    # One expm of the augmented generator in step-normalised time s = t / h of (x, v, w):
    # x' = A h x + B h v, v' = w, w' = 0, so v(s) = u_k + s (u_{k+1} - u_k) with w = u_{k+1} - u_k.
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * h
    M[:n, n:n + m] = B * h
    M[n:n + m, n + m:] = np.eye(m)
    from scipy.linalg import expm      # on first use: scipy.linalg costs ~0.1 s to import

    E = expm(M)
    Phi = E[:n, :n]
    Gamma1 = E[:n, n:n + m]            # response to a constant input u_k over the step (ZOH)
    Gamma2 = E[:n, n + m:]             # response to the ramp 0 ... (u_{k+1} - u_k)
    return Phi, Gamma1 - Gamma2, Gamma2


def propagate(Phi: np.ndarray, forcing: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """States of x_{k+1} = Phi x_k + g_k for k = 0 ... K-1, from x0; shape (K + 1, n).

    Evaluated in about sqrt(K) blocks of L steps: the zero-state response inside every block is
    advanced for all blocks at once (L matrix products of shape (blocks, n) x (n, n)), the
    block-start states follow from s_{b+1} = Phi^L s_b + z_b (one small product per block), and
    Phi^i s_b is added back with one matrix product. Same arithmetic as the plain loop, reordered.

    Parameters
    ----------
    Phi : ndarray
        State transition matrix [-, mixed units of the state], (n, n).
    forcing : ndarray
        Forcing terms g_k [state units], (K, n).
    x0 : ndarray
        Initial state [state units: m, rad, m/s, rad/s], (n,).
    """
    forcing = np.asarray(forcing, dtype=float)
    K, n = forcing.shape
    out = np.empty((K + 1, n))
    out[0] = x0
    if K == 0:
        return out
    L = max(1, int(np.ceil(np.sqrt(K))))
    nb = -(-K // L)
    g = np.zeros((nb * L, n))
    g[:K] = forcing
    g = g.reshape(nb, L, n)
    PhiT = Phi.T
    zero_state = np.empty((nb, L, n))
    z = np.zeros((nb, n))
    for i in range(L):
        z = z @ PhiT + g[:, i]
        zero_state[:, i] = z
    powers = np.empty((L, n, n))                         # Phi^(i+1), i = 0 ... L-1
    P = Phi.copy()
    for i in range(L):
        powers[i] = P
        P = P @ Phi
    start = np.empty((nb, n))
    s = np.asarray(x0, dtype=float)
    PhiL = powers[-1]
    for b in range(nb):
        start[b] = s
        s = PhiL @ s + zero_state[b, -1]
    # free response of each block's start state: (nb, n) @ (n, L*n) -> (nb, L, n)
    free = (start @ powers.reshape(L * n, n).T).reshape(nb, L, n)
    out[1:] = (zero_state + free).reshape(nb * L, n)[:K]
    return out


def static_equilibrium(model: LinearModel, u0) -> np.ndarray:
    """Positions q0 [m, rad] with K q0 = Kf u0: the vehicle at rest on road heights u0 [m].

    K is singular when the model has free rigid-body motions (x_tr here); the minimum-norm
    least-squares solution is used, which fixes the free coordinates' mean at zero. Because
    ``LinearModel.validate`` guarantees the road does not force a free mode, this solution has
    zero residual; a :class:`RideComfortError` says so if it does not.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    u0 : array_like
        Road height under each road input [m].
    """
    mats = model.validate()
    return equilibrium(mats.K, mats.Kf, u0, model.name)


def initial_state(sis, mats, u0, name: str = "model") -> np.ndarray:
    """The state x~ of the time engine at rest on road heights ``u0`` [m] (u' = 0 before t = 0):
    positions from :func:`equilibrium`, velocities zero, x~ = x - P u0.

    Parameters
    ----------
    sis : SmoothInputSystem
        The time engine's system (:func:`ridecomfort.state_space.smooth_input_system`).
    mats : Matrices
        The model's matrices [kg, N s/m, N/m; N/m per m of road].
    u0 : array_like
        Road height under each road input [m].
    name : str
        The model's name, for messages.
    """
    u0 = np.asarray(u0, dtype=float)
    fos = sis.system
    n = fos.Q.shape[-2]
    q0 = equilibrium(np.reshape(mats.K, (n, n)), np.reshape(mats.Kf, (n, -1)), u0, name)
    x = np.linalg.lstsq(fos.Q[0], q0 - fos.Qu[0] @ u0, rcond=None)[0]
    return x - sis.P @ u0


def equilibrium(K: np.ndarray, Kf: np.ndarray, u0, name: str = "model") -> np.ndarray:
    """Minimum-norm q0 [m, rad] with K q0 = Kf u0, checked to have zero residual.

    Parameters
    ----------
    K : ndarray
        Stiffness matrix [N/m and rotational equivalents], (n, n).
    Kf : ndarray
        Road-displacement forcing [N/m], (n, m).
    u0 : array_like
        Road height under each road input [m].
    name : str
        Names the model in the error message.
    """
    rhs = Kf @ np.asarray(u0, dtype=float)
    q0, *_ = np.linalg.lstsq(K, rhs, rcond=None)
    residual = np.linalg.norm(K @ q0 - rhs)
    scale = np.linalg.norm(K, 2) * np.linalg.norm(q0) + np.linalg.norm(rhs) + 1e-300
    if residual > 1e-9 * scale:
        raise RideComfortError(f"{name}: no static equilibrium on the road "
                               f"(relative residual {residual / scale:.2g})")
    return q0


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
    # one output map for positions/deflections/forces and accelerations:
    # y = Cy x~ + Dy u + Dy1 u' (u' the slope of the step ending at the sample)
    Cy, Dy, Dy1 = (np.array([r[i] for r in (*readouts, *acc)]).reshape(
        len(readouts) + len(acc), -1) for i in range(3))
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
        Y0 = (Cy @ x_last + Dy @ u[0])[None, :]
        u_last = u[0]
        for s in range(0, nt - 1, _CHUNK_STEPS):
            e = min(s + _CHUNK_STEPS, nt - 1)
            tb, xb, ub = heights(s + 1, e + 1)
            u_prev = np.vstack([u_last[None, :], ub[:-1]])
            forcing = u_prev @ G0.T + ub @ G1.T
            X = propagate(Phi, forcing, x_last)
            Yb = X[1:] @ Cy.T + ub @ Dy.T + ((ub - u_prev) * fs) @ Dy1.T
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
class TimeEvaluation:
    """The model's comfort metrics computed from a simulation (the time-domain ``evaluate``).

    ``metrics`` maps a name to its value [SI unit in ``units``]: for each acceleration metric of
    the model (e.g. ``seat_vertical_wrms``) the weighted RMS and, with the same stem,
    ``_vdv`` [m/s^1.75], ``_mtvv`` [m/s^2], ``_crest_factor``, ``_mtvv_ratio`` and
    ``_vdv_ratio`` [-]; each deflection metric's RMS [m]; the model's vector sums [m/s^2].
    ``weighted`` holds the weighted acceleration time histories [m/s^2] by output name (for a
    streamed run, :func:`simulate_road`, those of the recorded window only).

    Attributes
    ----------
    metrics : dict of str to float
        Metric name to its value [SI unit in ``units``].
    units : dict of str to str
        Metric name to its unit.
    descriptions : dict of str to str
        Metric name to one line describing it.
    weighted : dict of str to ndarray
        Output name to its weighted acceleration time history [m/s^2].
    weightings : dict of str to str
        Output name to the ISO 2631-1 weighting applied.
    """

    metrics: dict
    units: dict
    descriptions: dict
    weighted: dict
    weightings: dict


def _acceleration_entries(model: LinearModel, m, wr, vd, mt, cf, duration) -> dict:
    """{name: (value, unit, description)} of one weighted acceleration metric ``m``: a_w [m/s^2,
    or rad/s^2 for an angle] (ISO 2631-1 clause 6.1), VDV (6.3.2), MTVV (6.3.1), crest factor (6.2.1) and the clause
    6.3.3 ratios, T = ``duration`` = N / fs [s]."""
    from . import iso2631

    stem = _stem(m)
    label = (stem.replace("_", " ").replace("fore aft", "fore-aft").capitalize() if m.terms
             else model.output(m.output).description.removesuffix(" position"))
    w = m.weighting or "unweighted"
    return {m.name: (wr, m.unit, f"{label} weighted RMS acceleration ({w}, digital filter, "
                                 "time domain)"),
            f"{stem}_vdv": (vd, f"{m.unit.removesuffix('/s^2')}/s^1.75", f"{label} VDV ({w})"),
            f"{stem}_mtvv": (mt, m.unit, f"{label} MTVV (1 s running RMS, {w})"),
            f"{stem}_crest_factor": (cf, "-", f"{label} crest factor ({w})"),
            f"{stem}_mtvv_ratio": (iso2631.mtvv_ratio(mt, wr), "-",
                                   f"{label} MTVV / a_w (report MTVV above 1.5)"),
            f"{stem}_vdv_ratio": (iso2631.vdv_ratio(vd, wr, duration), "-",
                                  f"{label} VDV / (a_w T^1/4) (report VDV above 1.75)")}


def _assemble(model: LinearModel, entries: dict, weighted: dict, used: dict) -> TimeEvaluation:
    """A :class:`TimeEvaluation` from {name: (value, unit, description)}, with the model's
    vector sums of the metrics present."""
    metrics, units, desc = {}, {}, {}
    for k, (v, u, d) in entries.items():
        metrics[k], units[k], desc[k] = float(v), u, d
    sums = metric_defs.vector_sums(model, metrics)
    for vs in model.vector_sums:
        if vs.name in sums:
            metrics[vs.name] = float(sums[vs.name])
            units[vs.name], desc[vs.name] = vs.unit, vs.description
    return TimeEvaluation(metrics, units, desc, weighted, used)


def _stem(m) -> str:
    return m.name[:-5] if m.name.endswith("_wrms") else m.name


def _key(m) -> str:
    """Where a metric's weighted signal is kept: its output, or its own stem if it combines
    outputs (a seat-pad sensor reading shares the seat's output with the inertial value)."""
    return _stem(m) if m.terms else m.output


def _check_metrics(model: LinearModel) -> None:
    """Refuse metrics this engine cannot compute: other derivatives than 0 and 2, also in the
    terms of a signal that combines outputs (``MetricSpec.terms``), and a weighting on a
    derivative-0 signal (ISO 2631-1 weights accelerations; the digital filters are theirs)."""
    for m in model.metrics:
        if m.derivative not in (0, 2):
            raise RideComfortError(f"metric {m.name}: derivative {m.derivative} not supported")
        if m.derivative == 0 and m.weighting:
            raise RideComfortError(f"metric {m.name}: a weighting ({m.weighting}) on an "
                                   "undifferentiated output is not supported in the time "
                                   "domain; weight its acceleration (derivative 2)")
        for output, d, _ in m.terms:
            if d not in (0, 2) or m.derivative != 2:
                raise RideComfortError(f"metric {m.name}: a term on {output!r} of derivative "
                                       f"{d} is not supported (accelerations plus positions "
                                       "or accelerations only)")


def _metric_signal(m, accelerations: dict, outputs: dict) -> np.ndarray:
    """The (unweighted) signal of a metric (:func:`ridecomfort.metrics.signal`): its output or
    its acceleration plus its terms, e.g. a seat-pad sensor's x_s'' - g theta_c [m/s^2]."""
    def part(name, d):
        source = accelerations if d == 2 else outputs
        if name not in source:
            what = "acceleration" if d == 2 else "output"
            raise RideComfortError(f"simulation has no {what} of {name!r}")
        return source[name]

    return metric_defs.signal(m, part)


def evaluate_simulation(model: LinearModel, sim: Simulation, band=None) -> TimeEvaluation:
    """ISO 2631-1 metrics of a simulation, metric by metric as :func:`frequency.evaluate` does.

    Accelerations are weighted with a verified digital filter (:mod:`iso2631`), which includes the
    weighting's band limiting (0.4 and 100 Hz for Wk, Wd) but no further band edge: that is the
    ISO 2631-1 time-domain procedure. The frequency-domain engine integrates over 0.5-80 Hz
    instead; pass ``band=(0.5, 80.0)`` [Hz] to band-pass the weighted signals ideally (FFT)
    before taking their RMS and so compare like with like. Deflections are plain RMS values of
    the simulated output: the synthesized road already carries only the 0.01-10 cycles/m band,
    i.e. 0.01 V - 10 V Hz, the frequency engine's deflection band. A metric with explicit band
    limits (lo, hi) [Hz] (:class:`~ridecomfort.metrics.MetricSpec`) is the RMS of its (weighted)
    signal ideally band-passed to them (``band`` does not apply to it; its VDV, MTVV and crest
    factor are those of the weighted signal, ISO 2631-1 clause 6.3). The whole record is in
    memory; :class:`StreamingEvaluation` computes the same numbers block by block.

    Parameters
    ----------
    model : LinearModel
        The vehicle simulated.
    sim : Simulation
        Its simulation.
    band : (float, float), optional
        Band [Hz] to band-pass the weighted accelerations to (ideal, FFT); None: the weighting's own
        band limiting only.
    """
    from . import iso2631

    _check_metrics(model)
    entries, weighted, used = {}, {}, {}
    fs = sim.fs
    for m in model.metrics:
        x = _metric_signal(m, sim.accelerations, sim.outputs)
        own = _explicit_band(m)
        if m.derivative == 2:
            filt = metric_defs.weighting_filter(m, fs)
            a_w = filt.apply(x) if filt is not None else x
            if band is not None and own is None:
                a_w = _ideal_band_pass(a_w, fs, band)
            weighted[_key(m)] = a_w
            used[_key(m)] = m.weighting
            wr = iso2631.rms(a_w if own is None else _ideal_band_pass(a_w, fs, own))
            entries.update(_acceleration_entries(
                model, m, wr, iso2631.vdv(a_w, fs), iso2631.mtvv(a_w, fs),
                iso2631.crest_factor(a_w), sim.duration))
        else:                                       # derivative 0 (_check_metrics)
            y = x if own is None else _ideal_band_pass(x, fs, own)
            entries[m.name] = (float(metric_defs.from_mean_square(m, np.mean(y**2))), m.unit,
                               m.description)
    return _assemble(model, entries, weighted, used)


def _explicit_band(m):
    """(lo, hi) [Hz] of a metric with explicit band limits, None for "comfort" and "road" (the
    time engine's: the weighting's own band limiting, and the synthesized road's band)."""
    return None if isinstance(m.band, str) else m.band


class StreamingEvaluation:
    """The metrics of :func:`evaluate_simulation`, taken block by block (:class:`SimulationBlock`).

    Each weighted acceleration passes a :class:`~ridecomfort.iso2631_stream.StreamingWeighting`
    into :class:`~ridecomfort.iso2631_stream.SignalStatistics` (RMS, VDV, peak, 1 s running RMS);
    each deflection into its own RMS sums. With ``band`` = (lo, hi) [Hz] the weighted RMS inside
    the band is also computed (ideal band-pass per segment,
    :class:`~ridecomfort.iso2631_stream.BandMeanSquare`) for comparison with the frequency
    engine. Memory does not grow with the run.

    A metric with explicit band limits is always band-limited so, to its own band.

    Parameters
    ----------
    model : LinearModel
        The vehicle simulated.
    fs : float
        Sample rate [Hz].
    band : (float, float), optional
        Band [Hz] to band-pass the weighted accelerations to (ideal, FFT); None: the weighting's own
        band limiting only.
    segment : int
        Segment of the band-limited values [samples]: a run up to it is band-passed as one record,
        as ``evaluate_simulation(..., band=...)`` does; longer runs have resolution fs / segment.
    """

    def __init__(self, model: LinearModel, fs: float, band=None, segment: int = 131072):
        from . import iso2631_stream as st

        _check_metrics(model)
        self.model, self.fs = model, float(fs)
        self.filters, self.stats, self.bands = {}, {}, {}
        for m in model.metrics:
            own = _explicit_band(m)
            if m.derivative == 2:
                w = metric_defs.weighting_filter(m, fs)
                self.filters[m.name] = None if w is None else st.StreamingWeighting(w)
                self.stats[m.name] = st.SignalStatistics(fs)
                if band is not None or own is not None:
                    self.bands[m.name] = st.BandMeanSquare(fs, band if own is None else own,
                                                           segment)
            else:
                self.stats[m.name] = st.SignalStatistics(fs, tau=None)
                if own is not None:
                    self.bands[m.name] = st.BandMeanSquare(fs, own, segment)

    def add(self, block: SimulationBlock) -> dict:
        """Take the next block; returns the weighted accelerations it completed {output: a_w}
        [m/s^2] (an oversampled weighting gives its last few samples at :meth:`finish`).

        Parameters
        ----------
        block : SimulationBlock
            The next block of the run.
        """
        out = {}
        for m in self.model.metrics:
            x = _metric_signal(m, block.accelerations, block.outputs)
            if m.derivative == 2:
                f = self.filters[m.name]
                out[_key(m)] = self._take(m, x if f is None else f.process(x))
            else:
                self._take(m, x)
        return out

    def _take(self, m, a_w):
        self.stats[m.name].add(a_w)
        if m.name in self.bands:
            self.bands[m.name].add(a_w)
        return a_w

    def finish(self) -> dict:
        """The weighted samples still held by the filters {output: a_w} [m/s^2]."""
        return {_key(m): self._take(m, f.finish()) for m in self.model.metrics
                if (f := self.filters.get(m.name)) is not None}

    def evaluation(self, weighted=None) -> TimeEvaluation:
        """The metrics (call after :meth:`finish`); ``weighted`` goes into the result.

        Parameters
        ----------
        weighted : dict of str to ndarray, optional
            Weighted accelerations [m/s^2] to put into the result.
        """
        entries, used = {}, {}
        for m in self.model.metrics:
            s = self.stats[m.name]
            rms = s.rms if _explicit_band(m) is None else \
                float(metric_defs.from_mean_square(m, self.bands[m.name].mean_square))
            if m.derivative == 2:
                used[_key(m)] = m.weighting
                entries.update(_acceleration_entries(self.model, m, rms, s.vdv, s.mtvv,
                                                     s.crest_factor, s.duration))
            else:
                entries[m.name] = (rms, m.unit, m.description)
        return _assemble(self.model, entries, weighted or {}, used)

    def banded(self) -> TimeEvaluation:
        """Weighted RMS values inside the band, deflection RMS values and vector sums."""
        entries = {}
        for m in self.model.metrics:
            if m.name in self.bands:
                entries[m.name] = (float(metric_defs.from_mean_square(
                                       m, self.bands[m.name].mean_square)), m.unit,
                                   f"{m.description} (band-limited)")
            elif m.derivative == 0:
                entries[m.name] = (self.stats[m.name].rms, m.unit, m.description)
        return _assemble(self.model, entries, {}, {})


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


def _ideal_band_pass(x: np.ndarray, fs: float, band) -> np.ndarray:
    """x with every FFT bin outside band = (lo, hi) [Hz] set to zero (for comparisons only)."""
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[(f < band[0]) | (f > band[1])] = 0.0
    return np.fft.irfft(X, x.size)


def estimated_run_time(n_samples: int) -> float:
    """Estimated wall time [s] of a streamed run of ``n_samples`` samples of the 14-DOF vehicle
    (:data:`STEP_COST_S` per sample; a smaller model runs faster).

    Parameters
    ----------
    n_samples : int
        Samples of the run.
    """
    return float(n_samples) * STEP_COST_S


def frequency_reference(model: LinearModel, speed: float, road):
    """The frequency-domain :func:`ridecomfort.frequency.evaluate` of ``model`` at ``speed``
    [m/s] on ``road``, run before a time-domain run: a vehicle that ``evaluate`` refuses (not a
    passive system, or without a stationary response, e.g. undamped) is refused by the same check
    and message, and the result is the reference for the time-domain metrics.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    speed : float
        Vehicle speed V [m/s].
    road : Road
        ISO 8608 road.
    """
    from .frequency import evaluate

    try:
        return evaluate(model, speed, road)
    except RideComfortError as exc:
        raise type(exc)(f"{exc} (as 'ridecomfort evaluate' finds: no stationary response to "
                        "simulate)") from None

