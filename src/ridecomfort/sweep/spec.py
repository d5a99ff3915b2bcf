"""Sweep specs: the TOML layout, its validation, and the designs (grid, lhs, sobol).

A sweep spec (TOML) names the vehicle parameters to vary, the speeds [km/h], the ISO 8608 road
classes and a design; the layout is described in :mod:`ridecomfort.sweep`. Parameters are the
thesis symbols (``ridecomfort parameters`` lists them, SI units) plus four derived ones:
``cab_natural_frequency`` [Hz] and ``cab_damping_ratio`` [-] set k_cfz = k_crz and
c_cfz = c_crz by eq. 64-65 (:func:`ridecomfort.suspension.cab_suspension`), and
``seat_natural_frequency`` / ``seat_damping_ratio`` set k_sx = k_sz and c_sx = c_sz
(:func:`ridecomfort.suspension.seat_suspension`), as the thesis's cases do.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from functools import lru_cache, partial
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np

from .. import iso8608
from ..errors import ParameterError, RideComfortError
from ..frequency import DEFAULT_TOL, check_speed_range
from ..inputs import parse_toml, read_text_capped
from ..iso8608 import Road
from ..parameters import ParameterSpec, suggest, validate_value
from ..suspension import cab_suspension, seat_suspension
from ..vehicles import DEFAULT_VEHICLE, Vehicle, VehicleFileError, load
from ..vehicles.reader import parse_description
from ..vehicles.tractor_semitrailer import (SPECS, default_parameters, tractor_semitrailer,
                                              with_added)

__all__ = ["DESIGNS", "DERIVED", "DEFAULT_CHUNK", "MAX_CHUNK", "MAX_DIMENSION_VALUES",
           "SweptVehicle", "VehicleRef", "vehicle_for", "Dimension", "SweepSpec", "load_spec",
           "parse_spec", "spec_from_table", "design_points", "parameter_values", "metric_names"]

DESIGNS = ("grid", "lhs", "sobol")

#: Derived parameters: name -> (suspension, quantity, unit, thesis parameters it sets).
DERIVED = {
    "cab_natural_frequency": ("cab", "w_n", "Hz", ("k_cfz", "k_crz")),
    "cab_damping_ratio": ("cab", "zeta", "1", ("c_cfz", "c_crz")),
    "seat_natural_frequency": ("seat", "w_n", "Hz", ("k_sx", "k_sz")),
    "seat_damping_ratio": ("seat", "zeta", "1", ("c_sx", "c_sz")),
}
_PAIRS = {"cab": ("cab_natural_frequency", "cab_damping_ratio"),
          "seat": ("seat_natural_frequency", "seat_damping_ratio")}
#: The mass each site's eq. 64-65 uses (with the parameters it sets, what a vehicle needs for the
#: derived parameters: the truck has them, another vehicle may not).
_SITE_MASS = {"cab": "m_c", "seat": "m_s"}
_TOP_KEYS = ("design", "speeds_kmh", "road_classes", "road_waviness", "road_breaks", "samples",
             "seed", "axle_positions", "tol", "chunk_size", "parameters", "fixed", "title",
             "gravity", "vehicle", "networks", "added_parameters", "metrics")
_GRID_KEYS = ("start", "stop", "step", "num", "log")
_BOUND_KEYS = ("min", "max", "log")

#: Configurations per chunk: ~50 MB of work arrays per process, ~0.3 s of work.
DEFAULT_CHUNK = 1000
#: Largest chunk_size a spec may ask for (~500 MB of work arrays per process).
MAX_CHUNK = 10_000
#: Values one grid dimension may list or generate (held in memory while the spec is parsed).
MAX_DIMENSION_VALUES = 1_000_000

#: Values held per configuration, speed and road in the result: the metrics (~10) [-].
_VALUES_PER_EVALUATION = 10

# ---------------------------------------------------------------------------------- vehicle
class SweptVehicle(NamedTuple):
    """What a sweep needs of its vehicle, from one place (:func:`vehicle_for`).

    Attributes
    ----------
    specs : dict of str to ParameterSpec
        Every parameter's spec (SI unit, kind).
    default_parameters : callable
        ``default_parameters(**overrides)``: the validated parameter set [SI].
    builder : callable
        ``builder(parameters, axle_positions=..., gravity=...)``: the linear model (gravity g
        [m/s^2], 0: none).
    """

    #: name -> :class:`ridecomfort.parameters.ParameterSpec` (SI unit, kind) of every parameter
    specs: dict
    #: ``default_parameters(**overrides)`` -> the validated parameter set (values in SI units)
    default_parameters: Callable
    #: ``builder(parameters, axle_positions=..., gravity=...)`` -> the linear model; ``gravity``
    #: is g [m/s^2] (0: none)
    builder: Callable


@dataclass(frozen=True)
class VehicleRef:
    """Which vehicle a sweep varies (the spec's ``vehicle`` key): a built-in's ``name``, or a
    description file's path (``name``) and ``text``. The text travels with the chunks, so
    workers (a Dask cluster's too) need not see the file.

    Attributes
    ----------
    name : str
        A built-in vehicle's name, or the path of the description file the text was read from.
    text : str or None
        The description file's TOML text; None for a built-in.
    networks : tuple of (str, str)
        Elements or tyres made networks (the spec's ``[networks]`` table: element name and
        network text, values [N/m, N s/m, kg] or parameter names, which a sweep may vary).
    added : tuple of ParameterSpec
        Parameters the vehicle does not have, for its networks to name (the spec's
        ``[added_parameters]`` table, e.g. Smith's S5-S8 centring springs).
    """

    name: str = DEFAULT_VEHICLE
    text: str | None = None
    networks: tuple = ()
    added: tuple = ()

    @property
    def is_builtin_truck(self) -> bool:
        """Is it the built-in tractor-semitrailer (its builder, axle-position choice)?"""
        return self.name == DEFAULT_VEHICLE and self.text is None


def vehicle_for(spec) -> SweptVehicle:
    """The vehicle a sweep varies: its parameters, their defaults and its model builder.

    Parameters
    ----------
    spec : SweepSpec, VehicleRef or None
        The spec (its ``vehicle``), the vehicle itself, or None: the thesis's tractor-semitrailer
        (:mod:`ridecomfort.vehicles.tractor_semitrailer`, with its axle-position choice). Any
        other vehicle is built from its description (:meth:`ridecomfort.vehicles.Vehicle.model`).
        The derived parameters (:data:`DERIVED`, eq. 64-65) need the truck's cab and seat
        parameters.

    Returns
    -------
    SweptVehicle
    """
    ref = spec.vehicle if isinstance(spec, SweepSpec) else spec
    if ref is None or ref.is_builtin_truck:
        networks = dict(ref.networks) if ref is not None else {}
        added = {a.name: a for a in ref.added} if ref is not None else {}
        return SweptVehicle({**SPECS, **added},
                            partial(_truck_parameters, ref.added) if added
                            else default_parameters,
                            partial(tractor_semitrailer, networks=networks) if networks
                            else tractor_semitrailer)
    key = (ref.name, ref.text, ref.networks, ref.added)
    return SweptVehicle(_described(*key).specs, partial(_described_parameters, *key),
                        partial(_described_model, *key))


def _truck_parameters(added: tuple, **overrides):
    """The truck's parameters with ``added`` (ParameterSpec) ones, validated overrides [SI]."""
    return with_added(default_parameters(), {a.name: a for a in added}).with_values(**overrides)


@lru_cache(maxsize=8)
def _described(name: str, text: str | None, networks: tuple = (), added: tuple = ()) -> Vehicle:
    """The built-in vehicle ``name``, or the one described by ``text`` (read from ``name``),
    with the ``added`` parameters (ParameterSpec) and ``networks`` ((element, text) pairs)."""
    vehicle = load(name) if text is None else Vehicle(parse_description(text, name))
    if added:
        vehicle = vehicle.with_parameters({a.name: a for a in added})
    return vehicle.with_networks(dict(networks)) if networks else vehicle


def _described_parameters(name: str, text: str | None, networks: tuple, added: tuple,
                          **overrides):
    return _described(name, text, networks, added).parameters(**overrides)


def _described_model(name: str, text: str | None, networks: tuple, added: tuple, params,
                     axle_positions="thesis", gravity: float = 0.0):
    # axle_positions: the truck's only, refused for another vehicle when the spec is read
    return _described(name, text, networks, added).model(params, gravity=gravity)


#: SI unit of each kind an added parameter may have (the values of a network's elements).
_ADDED_KINDS = {"stiffness": "N/m", "damping": "N s/m", "inertance": "kg"}


def _added(value) -> tuple:
    """The spec's ``[added_parameters]`` table as ParameterSpecs: NAME = { value = ..., kind =
    "stiffness" | "damping" | "inertance", description = "..." (optional) }."""
    if value is None:
        return ()
    example = 'k1_sz = { value = 15000, kind = "stiffness", description = "centring spring" }'
    if not isinstance(value, dict):
        raise RideComfortError(f"[added_parameters] must be a table of NAME = {{ value, kind }}, "
                               f"e.g. {example}")
    out = []
    for name, entry in value.items():
        if not (isinstance(entry, dict) and {"value", "kind"} <= set(entry)
                and set(entry) <= {"value", "kind", "description"}):
            raise RideComfortError(f"[added_parameters] {name}: give {{ value = ..., kind = ... }}"
                                   f" (and description = \"...\"), e.g. {example}")
        if not name.isidentifier():
            raise RideComfortError(f"[added_parameters] {name!r} is not a name (letters, digits "
                                   "and _, not starting with a digit)")
        kind = entry["kind"]
        if kind not in _ADDED_KINDS:
            raise RideComfortError(f"[added_parameters] {name}: kind must be one of "
                                   f"{', '.join(_ADDED_KINDS)}, got {kind!r}"
                                   f"{suggest(str(kind), _ADDED_KINDS)}")
        if isinstance(entry["value"], bool) or not isinstance(entry["value"], (int, float)):
            raise RideComfortError(f"[added_parameters] {name}: value must be a number "
                                   f"[{_ADDED_KINDS[kind]}], got {entry['value']!r}")
        spec = ParameterSpec(name, float(entry["value"]), _ADDED_KINDS[kind], kind,
                             str(entry.get("description", f"added {kind}")))
        validate_value(spec, spec.default)
        out.append(spec)
    return tuple(out)


def _networks(value) -> tuple:
    """The spec's ``[networks]`` table as (element, text) pairs; checked with the vehicle."""
    if value is None:
        return ()
    if not isinstance(value, dict) or not all(isinstance(v, str) for v in value.values()):
        raise RideComfortError('[networks] must be a table of ELEMENT = "network text", e.g. '
                               '"seat vertical" = "parallel(spring(k_sz), series(damper(c_sz), '
                               'inerter(b_sz)))"')
    return tuple((str(k), v) for k, v in value.items())


def _vehicle_ref(value, source: str) -> VehicleRef:
    """The spec's ``vehicle``: a built-in's name, or a description file's path relative to the
    spec file's folder; the file is read and checked now (a bad one is one line)."""
    if value is None:
        return VehicleRef()
    if not isinstance(value, str) or not value.strip():
        raise RideComfortError(f"vehicle must be a built-in vehicle's name or the path of a "
                               f"description file (a string), got {value!r}")
    if value.endswith(".toml") or "/" in value or "\\" in value:
        path = Path(value)
        if not path.is_absolute():
            path = Path(source).parent / path
        ref = VehicleRef(str(path), read_text_capped(path, "vehicle file",
                                                     error=VehicleFileError))
    else:
        ref = VehicleRef(value)
    _described(ref.name, ref.text)
    return ref


# ------------------------------------------------------------------------------------- spec
@dataclass(frozen=True)
class Dimension:
    """One swept parameter: grid ``values``, or ``bounds`` (lo, hi) for random designs.

    Attributes
    ----------
    name : str
        The parameter's thesis symbol, or a derived parameter (:data:`DERIVED`).
    unit : str
        Its unit.
    values : ndarray or None
        Grid values [``unit``] (grid design).
    bounds : (float, float) or None
        (lo, hi) [``unit``] for the random designs.
    log : bool
        Sample log-uniformly between the bounds.
    """

    name: str
    unit: str
    values: np.ndarray | None = None
    bounds: tuple | None = None
    log: bool = False


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep: what varies, what is fixed, the operating points and the design.

    Attributes
    ----------
    design : {"grid", "lhs", "sobol"}
        How configurations are chosen (:data:`DESIGNS`).
    dimensions : tuple of Dimension
        The swept parameters.
    fixed : dict of str to float
        Parameters held at a value [the parameter's SI unit].
    speeds_kmh : tuple of float
        Speeds [km/h].
    road_classes : tuple of str
        ISO 8608 class letters.
    road_waviness : float or tuple of float
        Waviness [-], one per band if ``road_breaks``.
    samples : int or None
        Configurations of a random design.
    seed : int
        Seed of the random design.
    axle_positions : {"thesis", "geometric"}
        Road-input positions of the truck.
    tol : float
        Quadrature tolerance on each RMS value [-].
    chunk_size : int
        Configurations per task.
    title : str
        Free text carried into the results.
    source : str
        Where the spec came from (for messages).
    road_breaks : tuple of float
        Spatial frequencies between the bands of ``road_waviness`` [cycles/m].
    gravity : bool
        Include gravity's geometric stiffness (:mod:`ridecomfort.gravity`).
    vehicle : VehicleRef
        The vehicle swept (the spec's ``vehicle`` key; default the thesis's truck).
    metrics : tuple of str
        The metrics and vector sums computed (the spec's ``metrics`` key); empty: all the
        vehicle's. The engine's work grows with the outputs the metrics need.
    """

    design: str
    dimensions: tuple
    fixed: dict
    speeds_kmh: tuple
    road_classes: tuple
    road_waviness: float | tuple = iso8608.WAVINESS      # [-], one per band if road_breaks
    samples: int | None = None
    seed: int = 0
    axle_positions: str = "thesis"
    tol: float = DEFAULT_TOL
    chunk_size: int = DEFAULT_CHUNK
    title: str = ""
    source: str = field(default="", compare=False)
    road_breaks: tuple = ()          # [cycles/m] between the bands of road_waviness (iso8608.Road)
    gravity: bool = False            # gravity's geometric stiffness (ridecomfort.gravity)
    vehicle: VehicleRef = VehicleRef()   # the thesis's truck unless the spec names another
    metrics: tuple = ()              # computed metrics; () for all the vehicle's

    @property
    def n_configurations(self) -> int:
        if self.design == "grid":         # exact (Python ints): 100 dimensions do not overflow
            return math.prod(d.values.size for d in self.dimensions)
        return int(self.samples)

    @property
    def n_evaluations(self) -> int:
        """Configurations x speeds: what costs time (road classes are exact rescalings)."""
        return self.n_configurations * len(self.speeds_kmh)

    @property
    def result_bytes(self) -> int:
        """Estimated size of the result Dataset in memory [bytes] (float64 values)."""
        n, ns, nr, d = (self.n_configurations, len(self.speeds_kmh), len(self.road_classes),
                        len(self.dimensions))
        per_config = ns * nr * _VALUES_PER_EVALUATION + ns + 4 + (0 if self.design == "grid"
                                                                   else 3 * d + 1)
        return 8 * n * per_config

    @property
    def grid_shape(self) -> tuple:
        return tuple(d.values.size for d in self.dimensions)


def load_spec(path) -> SweepSpec:
    """Read and validate a sweep spec file; :class:`RideComfortError` with one line if it is bad.

    Parameters
    ----------
    path : str or Path
        The TOML spec file.
    """
    path = Path(path)
    return parse_spec(read_text_capped(path, "sweep spec"), str(path))      # <= 1 MiB


def parse_spec(text: str, source: str = "<spec>") -> SweepSpec:
    """Validate a sweep spec given as TOML text (see the module docstring for the layout).

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Names it in messages.
    """
    return spec_from_table(parse_toml(text, f"sweep spec {source}"), text, source)


def spec_from_table(table: dict, text: str, source: str = "<spec>") -> SweepSpec:
    """The :class:`SweepSpec` of a parsed TOML table (:func:`parse_spec` without the parsing;
    ``ridecomfort optimize`` builds its variables' spec through it).

    Parameters
    ----------
    table : dict
        The spec's TOML table.
    text : str
        Its text (kept in the result's ``source``).
    source : str
        Names it in messages.
    """
    _check_keys(table, _TOP_KEYS, f"sweep spec {source}")
    design = table.get("design", "grid")
    if design not in DESIGNS:
        raise RideComfortError(f"design must be one of {', '.join(DESIGNS)}, got {design!r}"
                               f"{suggest(str(design), DESIGNS)}")
    params = table.get("parameters")
    if not isinstance(params, dict) or not params:
        raise RideComfortError("the spec needs a [parameters] table with at least one parameter")
    fixed = table.get("fixed", {})
    if not isinstance(fixed, dict):
        raise RideComfortError("[fixed] must be a table of NAME = value")
    vehicle = _vehicle_ref(table.get("vehicle"), source)
    networks, added = _networks(table.get("networks")), _added(table.get("added_parameters"))
    if networks or added:
        vehicle = replace(vehicle, networks=networks, added=added)
        _described(vehicle.name, vehicle.text, networks, added)    # checked now: one line
    specs = vehicle_for(vehicle).specs
    dims = tuple(_dimension(name, entry, design, specs) for name, entry in params.items())
    fixed = {name: _fixed_value(name, value, specs) for name, value in fixed.items()}
    _check_combination([d.name for d in dims], fixed)
    samples, seed = None, _integer(table.get("seed", 0), "seed", minimum=0)
    if design != "grid":
        if "samples" not in table:
            raise RideComfortError(f"design {design!r} needs samples = N")
        samples = _integer(table["samples"], "samples", minimum=1)
    elif "samples" in table:
        raise RideComfortError("samples applies to lhs and sobol designs, not to a grid")
    speeds = tuple(_speed(v) for v in _as_list(table.get("speeds_kmh", [90.0]), "speeds_kmh"))
    roads = tuple(iso8608.road_class(c).name
                  for c in _as_list(table.get("road_classes", ["A"]), "road_classes"))
    for label, values in (("speeds_kmh", speeds), ("road_classes", roads)):
        if len(set(values)) != len(values):
            raise RideComfortError(f"{label} lists a value twice")
    waviness, breaks = _road_bands(table)
    axles = table.get("axle_positions", "thesis")
    if axles not in ("thesis", "geometric"):
        raise RideComfortError(f"axle_positions must be 'thesis' or 'geometric', got {axles!r}")
    if "axle_positions" in table and not vehicle.is_builtin_truck:
        raise RideComfortError(f"axle_positions is for the built-in {DEFAULT_VEHICLE} only; the "
                               f"tyres of {vehicle.name} are where its file puts them")
    tol = _number(table.get("tol", DEFAULT_TOL), "tol")
    if not 0 < tol < 1:
        raise RideComfortError(f"tol must be in (0, 1), got {tol!r}")
    chunk = _integer(table.get("chunk_size", DEFAULT_CHUNK), "chunk_size", minimum=1)
    if chunk > MAX_CHUNK:
        raise RideComfortError(f"chunk_size must be <= {MAX_CHUNK} (each process holds ~50 MB "
                               f"of work arrays per 1000 configurations), got {chunk}")
    spec = SweepSpec(design, dims, fixed, speeds, roads, waviness, samples, seed, axles, tol, chunk,
                     str(table.get("title", "")), text, road_breaks=breaks,
                     gravity=_flag(table.get("gravity", False), "gravity"), vehicle=vehicle)
    spec = replace(spec, metrics=_chosen_metrics(table.get("metrics"), spec))
    # the base vehicle with the fixed values must itself be valid
    parameter_values(spec, {d.name: np.array([_representative(d)]) for d in dims})
    return spec


def metric_names(sweep: SweepSpec) -> dict:
    """{metric name: unit} of the spec's vehicle (its metrics and vector sums).

    Parameters
    ----------
    sweep : SweepSpec
        The spec (its vehicle, fixed values and networks).
    """
    vehicle = vehicle_for(sweep)
    model = vehicle.builder(vehicle.default_parameters(**sweep.fixed))
    names = {m.name: m.unit for m in model.metrics}
    names.update({v.name: "m/s^2" for v in model.vector_sums})
    return names


def _chosen_metrics(value, spec: SweepSpec) -> tuple:
    """The spec's ``metrics = ["NAME", ...]``, each a metric or vector sum of its vehicle."""
    if value is None:
        return ()
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise RideComfortError('metrics must be a list of metric names, e.g. metrics = '
                               '["seat_vertical_wrms"]')
    if len(set(value)) != len(value):
        raise RideComfortError("metrics lists a name twice")
    known = list(metric_names(spec))
    for name in value:
        if name not in known:
            raise RideComfortError(f"metrics: {spec.vehicle.name} has no metric {name!r}"
                                   f"{suggest(name, known)}; it has {', '.join(known)}")
    return tuple(value)


def _road_bands(table: dict) -> tuple:
    """(road_waviness, road_breaks) of a spec: w [-] (float, or a tuple per band) and breaks
    [cycles/m], validated as :class:`ridecomfort.iso8608.Road` does."""
    w = table.get("road_waviness", iso8608.WAVINESS)
    values = [_number(v, "road_waviness") for v in (w if isinstance(w, list) else [w])]
    b = table.get("road_breaks", [])
    breaks = [_number(v, "road_breaks") for v in (b if isinstance(b, list) else [b])]
    road = Road(1.0, values, breaks=breaks)
    return road.w, road.breaks


def _one_line(exc) -> str:
    return " ".join(str(exc).split())


def _check_keys(table: dict, allowed, where: str) -> None:
    for key in table:
        if key not in allowed:
            raise RideComfortError(f"{where}: unknown key {key!r}{suggest(key, allowed)}")


def _as_list(value, label: str) -> list:
    items = value if isinstance(value, list) else [value]
    if not items:
        raise RideComfortError(f"{label} is empty")
    return items


def _number(value, label: str) -> float:
    try:
        finite = (not isinstance(value, bool) and isinstance(value, (int, float))
                  and math.isfinite(value))
    except OverflowError:              # an integer beyond float range
        finite = False
    if not finite:
        raise RideComfortError(f"{label} must be a finite number, got {_short(value)}")
    return float(value)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _integer(value, label: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise RideComfortError(f"{label} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _speed(value) -> float:
    v = _number(value, "speeds_kmh")
    if v <= 0:
        raise RideComfortError(f"speeds_kmh must be > 0, got {value!r}")
    check_speed_range(iso8608.kmh(v))        # 0.18-500 km/h, refused before any chunk runs
    return v


def _known(name: str, specs: dict) -> str:
    """The unit of a sweepable parameter (``specs``: the vehicle's, or :data:`DERIVED`), or a
    ParameterError naming the closest one."""
    if name in DERIVED:
        site, _, unit, targets = DERIVED[name]
        missing = [t for t in (*targets, _SITE_MASS[site]) if t not in specs]
        if missing:
            raise ParameterError(f"{name} sets {', '.join(targets)} by eq. 64-65 with "
                                 f"{_SITE_MASS[site]}, which the thesis's truck has; this "
                                 f"vehicle has no {', '.join(missing)}: sweep its own "
                                 "parameters instead")
        return unit
    if name in specs:
        return specs[name].unit
    if name in _TOP_KEYS:
        raise RideComfortError(f"{name} is a top-level key: put it above the first [table]")
    raise ParameterError(f"unknown parameter {name!r}{suggest(name, [*specs, *DERIVED])}; "
                         "'ridecomfort parameters' lists them")


def _check_values(name: str, values: np.ndarray, specs: dict) -> None:
    """Physical validity of swept values (the kinds of :mod:`ridecomfort.parameters`; derived ones:
    w_n > 0, zeta >= 0)."""
    if name in DERIVED:
        quantity, unit = DERIVED[name][1], DERIVED[name][2]
        if not np.all(np.isfinite(values)):
            raise ParameterError(f"{name} must be finite [{unit}]")
        if quantity == "w_n" and np.any(values <= 0):
            raise ParameterError(f"{name} must be > 0 [{unit}], got {values.min():g}")
        if quantity == "zeta" and np.any(values < 0):
            raise ParameterError(f"{name} must be >= 0 [{unit}], got {values.min():g}")
    else:
        validate_value(specs[name], values)


def _dimension(name: str, entry, design: str, specs: dict) -> Dimension:
    unit = _known(name, specs)
    if design == "grid":
        values = _grid_values(name, entry)
        if len(np.unique(values)) != values.size:
            raise RideComfortError(f"{name}: values repeat")
        _check_values(name, values, specs)
        return Dimension(name, unit, values=values)
    if not isinstance(entry, dict) or not {"min", "max"} <= set(entry):
        raise RideComfortError(f"{name}: a {design} design needs bounds {{ min = ..., max = ... }}")
    _check_keys(entry, _BOUND_KEYS, name)
    lo, hi = _number(entry["min"], f"{name}.min"), _number(entry["max"], f"{name}.max")
    log = _flag(entry.get("log", False), f"{name}.log")
    if not lo < hi:
        raise RideComfortError(f"{name}: empty range, min = {lo:g} must be < max = {hi:g}")
    if log and lo <= 0:
        raise RideComfortError(f"{name}: a log range needs min > 0, got {lo:g}")
    _check_values(name, np.array([lo, hi]), specs)
    return Dimension(name, unit, bounds=(lo, hi), log=log)


def _flag(value, label: str) -> bool:
    if not isinstance(value, bool):
        raise RideComfortError(f"{label} must be true or false, got {value!r}")
    return value


def _grid_values(name: str, entry) -> np.ndarray:
    """Values of a grid dimension: a list, {start, stop, step}, {start, stop, num[, log]}."""
    if isinstance(entry, list):
        if not entry:
            raise RideComfortError(f"{name}: empty list of values")
        return np.array([_number(v, name) for v in entry])
    if isinstance(entry, (int, float)) and not isinstance(entry, bool):
        raise RideComfortError(f"{name}: a single value belongs in [fixed]; sweep a list or range")
    if not isinstance(entry, dict):
        raise RideComfortError(f"{name}: give a list of values or a range "
                               "{ start, stop, step|num }")
    _check_keys(entry, _GRID_KEYS, name)
    if "start" not in entry or "stop" not in entry:
        raise RideComfortError(f"{name}: a range needs start and stop")
    start, stop = _number(entry["start"], f"{name}.start"), _number(entry["stop"], f"{name}.stop")
    log = _flag(entry.get("log", False), f"{name}.log")
    if ("step" in entry) == ("num" in entry):
        raise RideComfortError(f"{name}: a range needs exactly one of step or num")
    if "num" in entry:
        num = entry["num"]
        if isinstance(num, bool) or not isinstance(num, int) or num < 1:
            raise RideComfortError(f"{name}: empty range, num must be an integer >= 1, got {num!r}")
        _check_dimension_size(name, num)
        if log:
            if start <= 0 or stop <= 0:
                raise RideComfortError(f"{name}: a log range needs start and stop > 0")
            return np.geomspace(start, stop, num)
        return np.linspace(start, stop, num)
    if log:
        raise RideComfortError(f"{name}: a log range takes num, not step")
    step = _number(entry["step"], f"{name}.step")
    if step <= 0:
        raise RideComfortError(f"{name}: step must be > 0, got {step:g}")
    if stop < start:
        raise RideComfortError(f"{name}: empty range, stop = {stop:g} < start = {start:g}")
    # stop is included when it falls on the grid (like the thesis's 0:20:300)
    steps = (stop - start) / step * (1 + 1e-12) + 1e-9
    _check_dimension_size(name, steps + 1)         # before any array exists (inf included)
    n = int(math.floor(steps)) + 1
    return start + step * np.arange(n)


def _check_dimension_size(name: str, count: float) -> None:
    if not count <= MAX_DIMENSION_VALUES:
        raise RideComfortError(f"{name}: the range has {count:.3g} values; at most "
                               f"{MAX_DIMENSION_VALUES} per parameter")


def _fixed_value(name: str, value, specs: dict) -> float:
    _known(name, specs)
    v = _number(value, f"[fixed] {name}")
    _check_values(name, np.array([v]), specs)
    return v


def _check_combination(swept: list, fixed: dict) -> None:
    given = swept + list(fixed)
    for name in set(swept) & set(fixed):
        raise RideComfortError(f"{name} is both swept and fixed")
    for site, pair in _PAIRS.items():
        present = [p for p in pair if p in given]
        if present and len(present) != 2:
            other = pair[1] if present[0] == pair[0] else pair[0]
            raise RideComfortError(f"{present[0]} needs {other} too (in [parameters] or [fixed])")
        if present:
            sets = [s for p in pair for s in DERIVED[p][3]]
            clash = [s for s in sets if s in given]
            if clash:
                raise RideComfortError(f"{pair[0]} and {pair[1]} set {', '.join(sets)}; "
                                       f"do not also give {clash[0]}")


def _representative(d: Dimension) -> float:
    return float(d.values[0]) if d.values is not None else float(d.bounds[0])


# ---------------------------------------------------------------------------------- designs
def design_points(spec: SweepSpec, start: int = 0, stop: int | None = None, unit=None) -> dict:
    """Values of every swept parameter for configurations ``start:stop`` (flat, C order).

    Grid: the full factorial, last parameter varying fastest. LHS and Sobol: ``samples`` points
    from :mod:`scipy.stats.qmc` with ``seed`` (scrambled), mapped to the bounds (log-uniformly for
    ``log = true``); ``unit`` passes the unit-cube points if already drawn.

    Parameters
    ----------
    spec : SweepSpec
        The validated sweep.
    start : int
        First configuration.
    stop : int or None
        One past the last (None: all).
    unit : ndarray, optional
        Unit-cube points [-] already drawn (random designs).
    """
    n = spec.n_configurations
    stop = n if stop is None else min(stop, n)
    if spec.design == "grid":
        idx = np.unravel_index(np.arange(start, stop), spec.grid_shape)
        return {d.name: d.values[i] for d, i in zip(spec.dimensions, idx)}
    unit = (_unit_samples(spec) if unit is None else unit)[start:stop]
    out = {}
    for j, d in enumerate(spec.dimensions):
        lo, hi = d.bounds
        if d.log:
            out[d.name] = np.exp(np.log(lo) + unit[:, j] * (np.log(hi) - np.log(lo)))
        else:
            out[d.name] = lo + unit[:, j] * (hi - lo)
    return out


def _unit_samples(spec: SweepSpec) -> np.ndarray | None:
    """(samples, d) points in the unit cube of a random design (None for a grid)."""
    if spec.design == "grid":
        return None
    from scipy.stats import qmc

    d = len(spec.dimensions)
    if spec.design == "lhs":
        return qmc.LatinHypercube(d, seed=spec.seed).random(spec.samples)
    with warnings.catch_warnings():
        # Sobol' balance wants n = 2^m; other n are allowed (documented as less balanced)
        warnings.simplefilter("ignore", UserWarning)
        return qmc.Sobol(d, scramble=True, seed=spec.seed).random(spec.samples)


def parameter_values(spec: SweepSpec, points: dict) -> dict:
    """Thesis parameters for design points: fixed and swept values, eq. 64-65 for derived ones.

    Raises :class:`ParameterError` if a value is physically invalid.

    Parameters
    ----------
    spec : SweepSpec
        The validated sweep.
    points : dict of str to ndarray
        Swept parameter to its values [its unit], from :func:`design_points`.
    """
    given = {**spec.fixed, **points}
    values = {k: v for k, v in given.items() if k not in DERIVED}
    defaults = vehicle_for(spec).default_parameters
    base = defaults()
    for site, (wn_name, zeta_name) in _PAIRS.items():
        if wn_name in given:
            if site == "cab":
                k, c = cab_suspension(given[wn_name], given[zeta_name],
                                      values.get("m_c", base["m_c"]))
                values.update(k_cfz=k, k_crz=k, c_cfz=c, c_crz=c)
            else:
                k, c = seat_suspension(given[wn_name], given[zeta_name],
                                       values.get("m_s", base["m_s"]))
                values.update(k_sx=k, k_sz=k, c_sx=c, c_sz=c)
    n = max((np.size(v) for v in points.values()), default=1)
    out = {k: np.broadcast_to(np.asarray(v, dtype=float), (n,)).copy() for k, v in values.items()}
    defaults(**out)                    # validate (ParameterError, one line)
    return out


def _derived_targets(spec: SweepSpec) -> set:
    given = {d.name for d in spec.dimensions} | set(spec.fixed)
    return {t for name in given if name in DERIVED for t in DERIVED[name][3]}

