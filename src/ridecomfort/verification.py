"""The thesis's verification (section 3.2.6), repeated for any vehicle: the linear model against
the nonlinear multibody twin (:mod:`ridecomfort.multibody`) on the same roads.

Differences per output of the vehicle (NRMS, correlation) on each record and their spread over
several roads, the vehicle's own metrics computed on both records, what gravity's geometric
stiffness changes in the stationary metrics, the tyre loads, and the same comparison on rougher
roads. A force output (k d + c d' + b d'' of an element) is compared as both runs' element
coordinate d turned into a force the same way (:func:`ridecomfort.multibody.element_force`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .errors import RideComfortError
from .multibody import (STANDARD_GRAVITY, TwinSimulation, element_force, output_angle,
                        sampled_derivative, simulate, tangent_stiffness)

__all__ = ["VERIFICATION_INERTANCES", "LIMITS", "difference_metrics", "linear_response",
           "RecordSpread", "Verification", "verification_model", "output_limits",
           "record_metrics", "stationary_metrics", "stationary_gravity_effect", "verify",
           "stiffness_changes", "tyre_load_ratios", "roughness_table",
           "gravity_stiffness", "judgement", "linearization_check", "checked_vehicle"]

#: Inertances of the thesis's verification run (section 3.2.6) [kg] (the truck).
VERIFICATION_INERTANCES = {"b_sx": 30.0, "b_sz": 30.0, "b_cfx": 0.0, "b_cfz": 300.0,
                           "b_crz": 300.0}
#: Acceptance bounds on nrms_difference [-]: outputs along the fore-aft direction, which
#: gravity's geometric stiffness moves most (the thesis's linear model has none), and all others.
LIMITS = {"vertical": 0.02, "fore_aft": 0.10}


def difference_metrics(reference, other) -> dict[str, float]:
    """How far ``other`` is from ``reference`` (same samples, static offsets removed).

    Parameters
    ----------
    reference : ndarray
        Reference signal [any unit, e.g. m].
    other : ndarray
        The signal compared, same samples [same unit].

    Returns
    -------
    dict
        ``nrms_difference`` = RMS(other - reference) / RMS(reference) [-] and ``correlation``,
        Pearson's coefficient of the two signals [-].
    """
    a = np.asarray(reference, dtype=float)
    b = np.asarray(other, dtype=float)
    rms = float(np.sqrt(np.mean(a**2)))
    if rms == 0.0:
        raise RideComfortError("the reference response is identically zero; nothing to compare")
    return {"nrms_difference": float(np.sqrt(np.mean((b - a)**2)) / rms),
            "correlation": float(np.corrcoef(a, b)[0, 1])}


def linear_response(model, t, u, K=None) -> np.ndarray:
    """Outputs of M q'' + C q' + K q = Kf u + Cf u' from static equilibrium on u[0].

    The time engine's state and discretisation (:func:`ridecomfort.timedomain.simulate`: the
    exact first-order form of :mod:`ridecomfort.state_space`, first-order hold), with the option
    of another stiffness matrix ``K`` (e.g. the library's stiffness with gravity).

    Parameters
    ----------
    model : LinearModel
        One configuration (its outputs are read; force outputs as their law).
    t : ndarray
        Uniform times [s], (nt,).
    u : ndarray
        Road height under each road input [m], (nt, m).
    K : ndarray, optional
        Stiffness matrix to use instead of the model's [N/m and rotational equivalents], (n, n).

    Returns
    -------
    ndarray, shape (nt, n_outputs) [SI: the outputs' units]
    """
    from . import state_space, time_readout
    from .discretisation import discretize_foh, initial_state, propagate

    mats = model.matrices()
    if K is not None:
        mats = replace(mats, K=np.asarray(K, dtype=float))
    sis = state_space.smooth_input_system(model, mats)
    Phi, G0, G1 = discretize_foh(sis.A, sis.B, float(t[1] - t[0]))
    x0 = initial_state(sis, mats, u[0], model.name)
    X = propagate(Phi, u[:-1] @ G0.T + u[1:] @ G1.T, x0)
    maps = time_readout.stacked(time_readout.output_rows(model, model.output_names, sis))
    u_prev = np.vstack([u[:1], u[:-1]])                   # at rest before the first sample
    return time_readout.evaluate(maps, X, u, u_prev, 1.0 / float(t[1] - t[0]))


# ---------------------------------------------------------------------- the vehicle's own
def _coordinate_model(model):
    """``model`` with each force output replaced by its element's coordinate d [m], so that both
    runs' forces are made from d the same way (:func:`_forces_from_coordinates`)."""
    return replace(model, outputs=tuple(
        replace(o, kind="deflection", unit="m", element=None) if o.kind == "force" else o
        for o in model.outputs))


def _forces_from_coordinates(model, outputs: dict, fs: float) -> dict:
    """Outputs with each force output's coordinate d turned into k d + c d' + b d'' [N] (its
    strut's law, :func:`ridecomfort.metrics.force_elements`)."""
    from .metrics import force_elements

    out = dict(outputs)
    for name, law in force_elements(model).items():
        if name in out:
            if not hasattr(law, "k"):
                raise RideComfortError(f"output {name}: verify compares the force of a network "
                                       "element not yet; compare its deflection instead")
            out[name] = element_force(float(law.k[0]), float(law.c[0]), float(law.b[0]),
                                      out[name], fs)
    return out


def output_limits(vehicle, model) -> dict[str, float]:
    """The acceptance bound of each output's nrms difference [-] (:data:`LIMITS`): fore-aft for
    positions, relative displacements and element deflections or forces along a direction
    nearer fore-aft than vertical; vertical for all others (pitch angles included).

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle description (its outputs' directions).
    model : LinearModel
        One configuration of the vehicle's linear model.
    """
    from .vehicles.builder import direction_vector

    d = vehicle.description
    values = vehicle.values(model.params)
    geo = vehicle.geometry(values=values)
    out = {}
    for o in model.outputs:
        entry = d.outputs[o.name]
        if entry.kind in ("position", "between"):
            angle = output_angle(entry, values)
        elif entry.kind in ("deflection", "force"):
            angle = float(geo.angles[entry.target])
        else:
            angle = 90.0
        ex, ez = direction_vector(angle)
        out[o.name] = LIMITS["fore_aft"] if abs(ex) > abs(ez) else LIMITS["vertical"]
    return out


def record_metrics(model, outputs: dict, fs: float) -> dict[str, float]:
    """The vehicle's metrics and vector sums on one record of its outputs [SI], as the time
    engine defines them (:func:`ridecomfort.timedomain.evaluate_simulation`; the meaning of a
    metric from :mod:`ridecomfort.metrics`): the signal with its terms, weighted by the digital
    ISO 2631-1 filter, band-passed only to explicit band limits (the synthesized road carries
    the road band, the filters their own band limiting), RMS over the record. Every derivative
    is a central difference of the sampled output
    (:func:`ridecomfort.multibody.sampled_derivative`), the same for the linear and the twin's
    record, so that records shorter than the time engine's 1 s running RMS can be compared.

    Parameters
    ----------
    model : LinearModel
        The vehicle's model (its metrics and vector sums).
    outputs : dict
        Output name -> samples [SI] at ``fs`` [Hz], every output the metrics use.
    fs : float
        Sample rate [Hz].
    """
    from . import metrics as metric_defs
    from .time_metrics import ideal_band_pass

    values = {}
    for m in model.metrics:
        x = metric_defs.signal(m, lambda output, d: sampled_derivative(outputs[output], fs, d))
        weighting = metric_defs.weighting_filter(m, fs)
        if weighting is not None:
            x = weighting.apply(x)
        if not isinstance(m.band, str):
            x = ideal_band_pass(x, fs, m.band)
        values[m.name] = float(metric_defs.from_mean_square(m, np.mean(x**2)))
    values.update({k: float(v) for k, v in metric_defs.vector_sums(model, values).items()})
    return values


@dataclass(frozen=True)
class RecordSpread:
    """How the twin-against-linear differences vary from one road record to the next.

    The same comparison on ``len(seeds)`` synthesized roads of one length (seeds ``seeds``):
    a difference measured on one record is a sample of this spread, not a property of the model.

    Attributes
    ----------
    seeds : tuple of int
    duration : float
        Length of each record [s] (all records have the same length).
    weighted : dict
        Metric name -> ndarray (n_seeds,): relative difference of the metric on the record,
        (twin - linear) / linear [-], one per seed.
    nrms : dict
        Output -> ndarray (n_seeds,): :func:`difference_metrics`' ``nrms_difference`` [-].
    """

    seeds: tuple
    duration: float
    weighted: dict
    nrms: dict

    def summary(self) -> dict:
        """Per quantity: ``n``, ``min``, ``max``, ``mean`` and ``std`` (sample standard
        deviation, None for one seed) over the seeds [-]."""
        return {name: _statistics(v) for name, v in {**self.weighted, **self.nrms}.items()}


def _statistics(values) -> dict:
    v = np.asarray(values, dtype=float)
    return {"n": int(v.size), "min": float(v.min()), "max": float(v.max()),
            "mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else None}


@dataclass(frozen=True)
class Verification:
    """The linear model and the twin on the same road (thesis section 3.2.6, Figs. 3.7-3.12).

    Attributes
    ----------
    linear : ridecomfort.timedomain.Simulation
        The linear run on the first seed's road (the one plotted and written); its ``outputs``
        are the vehicle's (forces from the element coordinates, see the module docstring).
    twin : TwinSimulation
        The twin on the same road.
    metrics : dict
        Output name -> :func:`difference_metrics` of the twin against the linear response.
    diagnosis : dict
        ``twin_without_gravity``: the same metrics for the twin with gravity off (kinematic
        nonlinearity alone); with gravity and ``preload="design"`` (the twin at rest in the
        design geometry, so its linearised M and C are the model's) also
        ``linear_with_gravity_stiffness``: the twin against the linear model with gravity's
        geometric stiffness (:func:`gravity_stiffness`: the library's gravity model;
        ``gravity_stiffness_source`` is ``"model"``), and ``gravity_stiffness``: the entries of that
        K_g, largest first.
    tyre_load_ratio : dict
        Smallest dynamic-to-static tyre load ratio of each tyre during the run [-] (below 0 a real
        tyre would lift off; the model's tyres, like the thesis's, can pull).
    responses : dict
        The diagnostic runs' outputs (name -> output -> ndarray), keys as in ``diagnosis``.
    record_metrics : dict
        The vehicle's metrics and vector sums on this record (:func:`record_metrics`), per
        metric ``linear``, ``twin`` [SI] and ``relative_difference`` [-].
    spread : RecordSpread
        The record-dependent differences over all seeds compared (the first is this record).
    stationary : dict
        Gravity's effect on the stationary metrics, in the frequency domain
        (:func:`stationary_gravity_effect`); empty without gravity or diagnosis.
    tangent_stiffness : ndarray or None
        The twin's static tangent stiffness [SI] (finite differences), which the gravity
        model's K must equal.
    limits : dict
        Output -> acceptance bound of its nrms difference (:func:`output_limits`) [-].
    """

    linear: object
    twin: TwinSimulation
    metrics: dict
    diagnosis: dict
    tyre_load_ratio: dict
    responses: dict = field(default_factory=dict)
    record_metrics: dict = field(default_factory=dict)
    spread: RecordSpread | None = None
    stationary: dict = field(default_factory=dict)
    tangent_stiffness: np.ndarray | None = None
    limits: dict = field(default_factory=dict)


def verification_model(model=None, **overrides):
    """The thesis vehicle with the verification run's inertances (section 3.2.6).

    Parameters
    ----------
    model : LinearModel, optional
        The thesis vehicle (default: the built-in truck).
    **overrides : float
        Parameter name to its value [the parameter's SI unit], after the verification inertances.
    """
    from .vehicles.tractor_semitrailer import tractor_semitrailer

    if model is None:
        return tractor_semitrailer(**{**VERIFICATION_INERTANCES, **overrides})
    return model.with_params(**overrides) if overrides else model


def gravity_stiffness(model, vehicle, g: float) -> np.ndarray:
    """K + K_g of the library's gravity model of ``vehicle`` (:mod:`ridecomfort.gravity`) at
    ``model``'s parameters and ``g`` [m/s^2] [SI].

    Parameters
    ----------
    model : LinearModel
        One configuration of the vehicle's linear model.
    vehicle : Vehicle, str or Path
        The vehicle.
    g : float
        Acceleration of gravity [m/s^2].
    """
    from . import gravity

    return gravity.with_gravity(model, g, vehicle).matrices().K


def stationary_metrics(model, speed: float, road, K=None) -> dict:
    """The vehicle's stationary metrics [SI] in the frequency domain (eq. 60-63).

    Its metrics (e.g. fore-aft seat acceleration with Wd, vertical with Wk, 0.5-80 Hz) of
    ``model``'s M and C with the stiffness matrix ``K`` (default: the model's own), integrated to
    the engine's tolerance (:class:`ridecomfort.frequency.IntegrationPlan`). These are the values
    an infinitely long record converges to, free of the record-to-record scatter of a
    time-domain run.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road.
    K : ndarray, optional
        Stiffness matrix [N/m and rotational equivalents] to use instead of the model's.

    Returns
    -------
    dict
        Metric name -> RMS [SI unit of the metric].
    """
    from . import frequency, iso8608

    road = iso8608.Road.iso(road) if isinstance(road, str) else road
    mats = model.matrices() if K is None else replace(model.matrices(), K=np.asarray(K))
    plan = frequency.integration_plan(model, speed, road)
    rows = [model.output_names.index(o) for o in plan.outputs]
    # the plan applies a force output's impedance itself: give it the strut coordinate's FRF
    coordinates = replace(model, outputs=tuple(
        replace(o, kind="deflection", unit="m", element=None) if o.kind == "force" else o
        for o in model.outputs))

    def response(sel, level, part):
        Y = frequency.frf(coordinates, plan.grid(level).f[part], speed, mats)  # (nf, n_outputs)
        return np.repeat(Y[:, rows].T[None], len(sel), axis=0)

    ms, _, _ = plan.integrate(response, 1)
    return {m.name: float(np.sqrt(ms[0, i])) for i, m in enumerate(plan.metrics)}


def stationary_gravity_effect(model, speed: float, road, K_gravity) -> dict:
    """What gravity changes in the stationary metrics (frequency domain).

    The linear model (no gravity, as the thesis's eq. 46) against the same model with the
    stiffness ``K_gravity`` (K plus gravity's geometric stiffness, :func:`gravity_stiffness`),
    which the twin follows to a few per cent (``Verification.diagnosis``).

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    speed : float
        Vehicle speed [m/s].
    road : Road
        ISO 8608 road.
    K_gravity : ndarray
        The twin's tangent stiffness with gravity [N/m and rotational equivalents].

    Returns
    -------
    dict
        Metric name -> ``linear`` (model's K) and ``with_gravity_stiffness`` [SI],
        ``relative_difference`` = (with - linear) / linear [-].
    """
    base = stationary_metrics(model, speed, road)
    grav = stationary_metrics(model, speed, road, K_gravity)
    return {k: {"linear": base[k], "with_gravity_stiffness": grav[k],
                "relative_difference": (grav[k] - base[k]) / base[k]} for k in base}


def _metric_comparison(model, lin_outputs, twin_outputs, fs: float) -> dict:
    """The vehicle's metrics on both runs of one record [SI] and their relative difference."""
    lin = record_metrics(model, lin_outputs, fs)
    twin = record_metrics(model, twin_outputs, fs)
    return {k: {"linear": lin[k], "twin": twin[k],
                "relative_difference": (twin[k] - lin[k]) / lin[k] if lin[k] else float("nan")}
            for k in lin}


def checked_vehicle(model, vehicle):
    """The :class:`~ridecomfort.vehicles.Vehicle` (or built-in name, or file) ``vehicle`` if
    ``model`` is one configuration of it that both time runs can take, else a one-line error:
    another vehicle's model, a batch, or tyres with damping or inertance (road-rate forcing).

    Parameters
    ----------
    model : LinearModel
        The linear model to verify.
    vehicle : Vehicle, str or Path
        The vehicle it should be a configuration of.
    """
    from .vehicles import load

    vehicle = load(vehicle)
    if (tuple(model.dofs) != tuple(vehicle.dofs) + tuple(model.internal_dofs)
            or model.params is None):
        raise RideComfortError(f"the model {model.name!r} is not one of vehicle "
                               f"{vehicle.name!r} (its coordinates differ); build it with "
                               "vehicle.model(...)")
    if model.batch_shape != ():
        raise RideComfortError("verification takes one configuration, not a batch")
    mats = model.matrices()
    if np.any(mats.Cf) or np.any(mats.Mf):
        raise RideComfortError(f"{vehicle.name}: a tyre with damping or inertance forces the "
                               "vehicle through the road's rate, which the twin cannot take "
                               "yet (its tyres act on the road's prescribed height only); set "
                               "the tyres' c and b to 0 to verify ('ridecomfort simulate' "
                               "takes tyre damping)")
    return vehicle


def verify(model, road="A", length: float = 100.0, speed: float = 60 / 3.6, seed: int = 1,
           fs: float = 1000.0, *, vehicle="tractor_semitrailer", gravity: float = STANDARD_GRAVITY,
           preload: str = "design", substeps: int = 1, diagnose: bool = True, seeds: int = 1,
           progress=None) -> Verification:
    """Simulate the linear model and the twin on synthesized roads and compare their outputs.

    Parameters
    ----------
    model : LinearModel
        One configuration of ``vehicle`` (e.g. :func:`verification_model` for the thesis's run,
        or ``load("quarter_car").model()``); its parameters define the twin.
    road : Road or str
        ISO 8608 road (Gd(n0) [m^3], w) or class name.
    length : float
        Synthesized profile length [m] (the run ends when the front axle reaches its end).
    speed : float
        Vehicle speed [m/s].
    seed : int
        Seed of the road's random phases (the record plotted and diagnosed).
    fs : float
        Sample rate [Hz] of both simulations.
    vehicle : Vehicle, str or Path
        The vehicle description the twin is built from (default the thesis's truck).
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    preload : {"design", "none"}
        As in :func:`ridecomfort.multibody.build`.
    substeps : int
        Integration steps per sample interval of the twin.
    diagnose : bool
        Also run the twin without gravity and the linear model with gravity's stiffness (on the
        ``seed`` record), and compute gravity's stationary effect in the frequency domain.
    seeds : int
        Number of road records compared, seeds ``seed`` ... ``seed + seeds - 1``, all of
        ``length``: the spread of the differences (:class:`RecordSpread`).
    progress : callable, optional
        ``progress(seconds, total)``: simulated twin time advanced [s] and the total of all the
        twin runs planned [s] (for a progress bar).

    Returns
    -------
    Verification
    """
    from . import iso8608, timedomain

    vehicle = checked_vehicle(model, vehicle)
    seeds = int(seeds)
    if seeds < 1:
        raise RideComfortError(f"seeds must be >= 1, got {seeds}")
    mats = model.matrices()
    coords = _coordinate_model(model)
    first = iso8608.synthesize_profile(road, length, spacing=0.05, seed=seed)
    duration = float(timedomain.axle_inputs(model, first, speed, fs)[0][-1])   # every record's
    total = duration * (seeds + int(diagnose))
    tick = None if progress is None else (lambda dt: progress(dt, total))
    sim = dict(gravity=gravity, preload=preload, substeps=substeps, progress=tick)
    names = model.output_names

    def record(s):
        profile = first if s == seed else iso8608.synthesize_profile(road, length, spacing=0.05,
                                                                     seed=s)
        lin = timedomain.simulate(coords, profile, speed, fs=fs)
        lin = replace(lin, outputs=_forces_from_coordinates(model, lin.outputs, fs))
        hold = dict(zip(model.dofs, timedomain.static_equilibrium(coords, lin.inputs[0])))
        return lin, simulate(vehicle, model.params, lin.t, lin.inputs, hold=hold, **sim), hold

    lin, twin, hold = record(seed)
    metrics = {k: difference_metrics(lin.outputs[k], twin.outputs[k]) for k in names}
    weighted = _metric_comparison(model, lin.outputs, twin.outputs, fs)
    spread_w = {k: [v["relative_difference"]] for k, v in weighted.items()}
    spread_n = {k: [metrics[k]["nrms_difference"]] for k in names}
    for s in range(seed + 1, seed + seeds):
        lin_s, twin_s, _ = record(s)
        for k, v in _metric_comparison(model, lin_s.outputs, twin_s.outputs, fs).items():
            spread_w[k].append(v["relative_difference"])
        for k in names:
            spread_n[k].append(difference_metrics(lin_s.outputs[k],
                                                  twin_s.outputs[k])["nrms_difference"])
    spread = RecordSpread(tuple(range(seed, seed + seeds)), float(lin.t[-1]),
                          {k: np.array(v) for k, v in spread_w.items()},
                          {k: np.array(v) for k, v in spread_n.items()})
    diagnosis, responses, stationary, Kt = {}, {}, {}, None
    if diagnose:
        bare = simulate(vehicle, model.params, lin.t, lin.inputs, hold=hold,
                        **{**sim, "gravity": 0.0})
        responses["twin_without_gravity"] = bare.outputs
        diagnosis["twin_without_gravity"] = {
            k: difference_metrics(lin.outputs[k], bare.outputs[k]) for k in names}
        if gravity > 0 and preload == "design":   # same geometry, so the same M and C
            Kt = tangent_stiffness(vehicle, model.params, gravity=gravity, preload=preload)
            # the library's gravity model (--gravity): K + K_g derived in sympy, not the twin's
            Kg = gravity_stiffness(model, vehicle, gravity)
            diagnosis["gravity_stiffness_source"] = "model"
            Y = linear_response(coords, lin.t, lin.inputs, K=Kg)
            heavy = _forces_from_coordinates(
                model, {k: Y[:, i] for i, k in enumerate(names)}, fs)
            responses["linear_with_gravity_stiffness"] = heavy
            diagnosis["linear_with_gravity_stiffness"] = {
                k: difference_metrics(heavy[k], twin.outputs[k]) for k in names}
            diagnosis["gravity_stiffness"] = stiffness_changes(mats.K, Kg, model.dofs)
            if model.metrics:
                stationary = stationary_gravity_effect(model, speed, road, Kg)
    ratios = tyre_load_ratios(twin) if gravity > 0 else {}
    return Verification(lin, twin, metrics, diagnosis, ratios, responses, weighted, spread,
                        stationary, Kt, output_limits(vehicle, model))


def stiffness_changes(K, K_new, coordinates, top: int = 8) -> list[dict]:
    """Largest entries (upper triangle) of K_new - K [SI], with K's entry and the row/column
    names (``coordinates``, in order).

    Entries below 1e-6 ||K||_F (the finite-difference noise of
    :func:`ridecomfort.multibody.tangent_stiffness` is ~3e-8 ||K||_F) are left out.

    Parameters
    ----------
    K : ndarray
        Reference stiffness matrix [N/m and rotational equivalents], (n, n).
    K_new : ndarray
        The changed one [same units].
    coordinates : sequence of str
        Names of the rows and columns, in order.
    top : int
        Number of entries listed.
    """
    D = np.asarray(K_new) - np.asarray(K)
    floor = 1e-6 * np.linalg.norm(K)
    n = D.shape[0]
    rows = [{"row": coordinates[i], "col": coordinates[j], "change": float(D[i, j]),
             "linear": float(K[i, j])}
            for i in range(n) for j in range(i, n) if abs(D[i, j]) > floor]
    rows.sort(key=lambda r: -abs(r["change"]))
    return rows[:top]


def tyre_load_ratios(twin: TwinSimulation) -> dict:
    """Smallest (static + dynamic) / static vertical tyre load of each tyre during a twin run
    [-] (NaN for a tyre without static load).

    Parameters
    ----------
    twin : TwinSimulation
        A twin run.
    """
    out = {}
    for name, load in twin.tyre_loads.items():
        static = twin.static_tyre_loads[name]
        out[name] = float(np.min(load) / static) if static > 0 else float("nan")
    return out


def roughness_table(model=None, classes=("A", "C", "E"), length: float = 100.0,
                    speed: float = 60 / 3.6, seed: int = 1, **kwargs):
    """The verification comparison on rougher roads: where linearity stops being good enough.

    Parameters: ``model`` (default :func:`verification_model`), ISO 8608 ``classes``, road
    ``length`` [m], ``speed`` [m/s], ``seed``; further keywords go to :func:`verify`.

    Parameters
    ----------
    model : LinearModel, optional
        The vehicle (default: :func:`verification_model`).
    classes : sequence of str
        ISO 8608 class letters.
    length : float
        Synthesized profile length [m].
    speed : float
        Vehicle speed [m/s].
    seed : int
        Seed of the plotted record.
    **kwargs : keyword arguments
        Further arguments of :func:`verify` (e.g. ``seeds``).

    Returns
    -------
    pandas.DataFrame
        One row per (class, output): ``nrms_difference`` and ``correlation`` of the twin against
        the linear model, ``nrms_without_gravity`` (twin with g = 0 against the linear model:
        kinematic nonlinearity alone), ``nrms_vs_gravity_linearization`` (twin against the linear
        model with gravity's stiffness: what is left is amplitude-dependent),
        ``rms_linear`` [the output's unit] and ``min_tyre_load_ratio`` [-] of the run (seed
        ``seed``), and ``nrms_min_over_seeds`` / ``nrms_max_over_seeds`` over the ``seeds``
        records compared (keyword ``seeds`` of :func:`verify`, default 1).
    """
    import pandas as pd

    model = verification_model() if model is None else model
    rows = []
    for cls in classes:
        v = verify(model, cls, length, speed, seed, **kwargs)
        tyre = min(v.tyre_load_ratio.values()) if v.tyre_load_ratio else float("nan")
        spread = v.spread.summary()
        for k in model.output_names:
            rows.append({
                "road_class": str(cls).upper(), "output": k,
                "nrms_difference": v.metrics[k]["nrms_difference"],
                "correlation": v.metrics[k]["correlation"],
                "nrms_without_gravity": v.diagnosis["twin_without_gravity"][k]["nrms_difference"],
                "nrms_vs_gravity_linearization":
                    v.diagnosis.get("linear_with_gravity_stiffness", {}).get(
                        k, {"nrms_difference": float("nan")})["nrms_difference"],
                "rms_linear": float(np.sqrt(np.mean(v.linear.outputs[k]**2))),
                "min_tyre_load_ratio": tyre, "seeds": len(v.spread.seeds),
                "nrms_min_over_seeds": spread[k]["min"], "nrms_max_over_seeds": spread[k]["max"]})
    return pd.DataFrame(rows)


def judgement(v: Verification) -> dict:
    """Each output's verdict [-]: its nrms difference against the model it is judged on -- the
    linear model with gravity's stiffness when the run has it (the twin has gravity: like with
    like), else the model itself -- and whether that is within its limit (``v.limits``), and
    whether the nrms difference against the model itself is within it on every seed.

    Parameters
    ----------
    v : Verification
        A verification run.
    """
    heavy = v.diagnosis.get("linear_with_gravity_stiffness", {})
    spread = v.spread.summary()
    out = {}
    for k, m in v.metrics.items():
        judged = heavy[k]["nrms_difference"] if heavy else m["nrms_difference"]
        out[k] = {"limit": v.limits[k],
                  "judged_against": "gravity model" if heavy else "model",
                  "within_limit": bool(judged <= v.limits[k]),
                  "within_limit_on_every_seed": bool(spread[k]["max"] <= v.limits[k])}
    return out


def linearization_check(vehicle, model, gravity: float = 0.0, tangent=None) -> dict:
    """How the twin's linearisation (:func:`ridecomfort.multibody.linearize`, gravity off) differs
    from the linear model's M, C, K, Kf (relative Frobenius norms [-]), the twin's size, and with
    a ``tangent`` stiffness (the twin's with ``gravity`` [m/s^2]) how it differs from the model's
    K and from the gravity model's K + K_g (:func:`gravity_stiffness`, when the library has one).

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle.
    model : LinearModel
        One configuration of the vehicle's linear model.
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    tangent : ndarray, optional
        The twin's tangent stiffness with ``gravity`` [N/m and rotational equivalents].
    """
    from .multibody import linearize

    def rel(a, b):          # relative, or absolute where the model's matrix is zero
        diff, scale = np.linalg.norm(np.asarray(a) - np.asarray(b)), np.linalg.norm(b)
        return float(diff / scale if scale else diff)

    lin = linearize(vehicle, model.params, gravity=0.0)
    mats = model.matrices()
    out = {name: rel(getattr(lin, name), getattr(mats, name)) for name in ("M", "C", "K", "Kf")}
    out.update({"n_ode2": lin.n_ode2, "n_constraints": lin.n_constraints,
                "n_inerter_coordinates": lin.n_inerter, "free_dofs": lin.free_dofs})
    if tangent is not None:
        out["K_with_gravity"] = rel(tangent, mats.K)
        out["K_with_gravity_vs_gravity_model"] = rel(tangent,
                                                     gravity_stiffness(model, vehicle, gravity))
    return out
