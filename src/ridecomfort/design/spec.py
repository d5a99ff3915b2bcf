"""The optimisation spec (TOML), in the style of a sweep spec::

    vehicle = "tractor_semitrailer"          # or a description file (default: the thesis's truck)
    seed = 11
    speeds_kmh = [60, 90]                    # operating conditions: every speed x road class
    road_classes = ["A", "B"]
    combine = "worst"                        # or { weights = [...] }, one per condition
    population = 40                          # designs per generation (default 10 per variable)
    generations = 60                         # (default 100)
    polish = true                            # single objective: a local polish (default true)

    [variables]                              # any parameters (network and derived ones too)
    k_sz = { min = 2000, max = 20000, log = true }
    c_sz = { min = 100, max = 3000 }
    b_sz = { min = 0, max = 100 }

    [objectives]                             # one: single-objective; several: a Pareto front
    seat_vertical_wrms = "min"               # a metric, or a named expression of metrics:
    # J = { min = "sqrt((seat_combined_wrms / 0.2113)**2 + (cab_deflection_rms / 0.00192)**2)" }

    [constraints]                            # bounds on metrics, met in every condition
    seat_vertical_deflection_rms = { max = 0.005 }

plus ``[fixed]``, ``[networks]``, ``gravity``, ``tol``, ``road_waviness``, ``road_breaks``,
``axle_positions``, ``chunk_size`` and ``title`` as in a sweep spec
(:mod:`ridecomfort.sweep`), whose machinery validates and evaluates the variables: the
variables are a sweep's bounded parameters. Metrics are the vehicle's (``ridecomfort evaluate
--vehicle ...`` prints them), in SI units.

An expression objective is evaluated in each condition from that condition's metrics (the
arithmetic of vehicle files, :mod:`ridecomfort.vehicles.expressions`: never ``eval``), then
combined like a metric; its unit is "1" unless the expression says otherwise.

How conditions combine: ``"worst"`` (default) takes, per design, the worst value of each
objective over the conditions (the largest for ``"min"``, the smallest for ``"max"``);
``{ weights = [w_1, ...] }`` their weighted mean (one weight >= 0 per condition, speeds outer,
road classes inner). A constraint holds in every condition, whatever ``combine`` says.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ParameterError, RideComfortError
from ..inputs import parse_toml, read_text_capped
from ..parameters import suggest
from ..sweep.spec import _TOP_KEYS as _SPEC_KEYS, SweepSpec, metric_names, spec_from_table
from ..sweep.spec import _integer as _count, _number as _finite     # one home for the checks
from ..vehicles.expressions import ExpressionError, parse as parse_expression

__all__ = ["OptimizeSpec", "Constraint", "load_optimize_spec", "parse_optimize_spec",
           "metric_names", "spec_units"]

#: Keys of an optimisation spec of its own (the rest are a sweep spec's).
_OWN_KEYS = ("variables", "objectives", "constraints", "combine", "population", "generations",
             "polish")
# not "metrics": a search computes the metrics its objectives and constraints need
_SWEEP_KEYS = tuple(k for k in _SPEC_KEYS if k not in ("design", "samples", "parameters",
                                                       "metrics"))
SENSES = ("min", "max")
DEFAULT_GENERATIONS = 100
MAX_DESIGNS = 10_000          # population x generations x conditions refused above 1e7


@dataclass(frozen=True)
class Constraint:
    """A bound on a metric, met in every condition: ``lo <= metric <= hi`` [the metric's unit].

    Attributes
    ----------
    metric : str
        The metric's name.
    lo, hi : float
        Lower and upper bound [the metric's SI unit]; -inf / inf when not given.
    """

    metric: str
    lo: float = -math.inf
    hi: float = math.inf


@dataclass(frozen=True)
class OptimizeSpec:
    """A validated optimisation: the variables and conditions (a :class:`SweepSpec` whose
    dimensions are the variables' bounds), objectives, constraints and the search's settings.

    Attributes
    ----------
    sweep : SweepSpec
        The variables (its ``dimensions``: bounds, log), fixed values, vehicle, speeds, roads.
    objectives : tuple of (str, str, Expression or None)
        (name, "min" or "max", None for a metric or the expression of metrics it names).
    constraints : tuple of Constraint
        Bounds on metrics [SI].
    weights : ndarray or None
        Per condition (speeds outer, roads inner) [-], or None for the worst condition.
    population : int
        Designs per generation [-].
    generations : int
        Generations [-].
    polish : bool
        Single objective: polish the best design locally.
    seed : int
        Random seed [-].
    source : str
        The spec's text.
    """

    sweep: SweepSpec
    objectives: tuple
    constraints: tuple
    weights: np.ndarray | None
    population: int
    generations: int
    polish: bool
    seed: int
    source: str = ""

    @property
    def variables(self) -> tuple:
        """The variables' names, in spec order."""
        return tuple(d.name for d in self.sweep.dimensions)

    @property
    def conditions(self) -> tuple:
        """(speed [km/h], road class) of each condition, speeds outer."""
        return tuple((v, r) for v in self.sweep.speeds_kmh for r in self.sweep.road_classes)


def load_optimize_spec(path) -> OptimizeSpec:
    """Read and validate an optimisation spec file (one-line :class:`RideComfortError` if bad).

    Parameters
    ----------
    path : str or Path
        The TOML spec file.
    """
    path = Path(path)
    return parse_optimize_spec(read_text_capped(path, "optimisation spec"), str(path))


def spec_units(spec: OptimizeSpec) -> dict:
    """{name: unit} of every metric of the spec's vehicle and of its expression objectives ("1").

    Parameters
    ----------
    spec : OptimizeSpec
        The problem.
    """
    units = metric_names(spec.sweep)
    units.update({m: "1" for m, _, e in spec.objectives if e is not None})
    return units


def parse_optimize_spec(text: str, source: str = "<spec>") -> OptimizeSpec:
    """Validate an optimisation spec given as TOML text (the module docstring has the layout).

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Names it in messages.
    """
    where = f"optimisation spec {source}"
    table = parse_toml(text, where)
    for key in table:
        if key not in _OWN_KEYS + _SWEEP_KEYS:
            raise RideComfortError(f"{where}: unknown key {key!r}"
                                   f"{suggest(key, _OWN_KEYS + _SWEEP_KEYS)}")
    variables = table.get("variables")
    if not isinstance(variables, dict) or not variables:
        raise RideComfortError("the spec needs a [variables] table: NAME = { min = ..., max = "
                               "... } for each parameter to optimise")
    for name, entry in variables.items():
        if not isinstance(entry, dict) or not {"min", "max"} <= set(entry):
            raise RideComfortError(f"[variables] {name}: give bounds {{ min = ..., max = ... }}"
                                   " (and log = true for a log-uniform search)")
    sweep_table = {k: v for k, v in table.items() if k in _SWEEP_KEYS}
    sweep_table.update(parameters=variables, design="lhs", samples=1)
    sweep = spec_from_table(sweep_table, text, source)
    known = metric_names(sweep)
    objectives = _objectives(table.get("objectives"), known)
    constraints = _constraints(table.get("constraints", {}), known)
    n_conditions = len(sweep.speeds_kmh) * len(sweep.road_classes)
    weights = _combine(table.get("combine", "worst"), n_conditions)
    population = _count(table.get("population", max(20, 10 * len(variables))), "population", 4)
    generations = _count(table.get("generations", DEFAULT_GENERATIONS), "generations", 1)
    if population * generations > MAX_DESIGNS * 100:
        raise RideComfortError(f"population x generations = {population * generations} designs; "
                               f"at most {MAX_DESIGNS * 100}")
    polish = table.get("polish", True)
    if not isinstance(polish, bool):
        raise RideComfortError(f"polish must be true or false, got {polish!r}")
    return OptimizeSpec(sweep, objectives, constraints, weights, population, generations,
                        polish, sweep.seed, text)


def _objectives(entry, known: dict) -> tuple:
    """(name, sense, expression or None) per objective: a metric, or a name for an arithmetic
    expression of metrics (``J = { min = "sqrt((a / 0.2)**2 + (d / 0.002)**2)" }``)."""
    if not isinstance(entry, dict) or not entry:
        raise RideComfortError('the spec needs an [objectives] table, e.g. seat_vertical_wrms = '
                               '"min" (one: a single optimum; several: a Pareto front)')
    out = []
    for name, sense in entry.items():
        if isinstance(sense, dict):
            out.append((name, *_expression_objective(name, sense, known)))
            continue
        _known_metric(name, known, "[objectives]")
        if sense not in SENSES:
            raise RideComfortError(f'[objectives] {name}: "min" or "max", got {sense!r}')
        out.append((name, sense, None))
    return tuple(out)


def _expression_objective(name: str, entry: dict, known: dict) -> tuple:
    if len(entry) != 1 or next(iter(entry)) not in SENSES:
        raise RideComfortError(f'[objectives] {name}: an expression objective is {{ min = '
                               f'"EXPRESSION" }} or {{ max = "EXPRESSION" }} of metrics, got '
                               f"{entry!r}")
    if name in known:
        raise RideComfortError(f"[objectives] {name}: is a metric of the vehicle; give the "
                               "expression another name")
    sense, text = next(iter(entry.items()))
    try:
        expr = parse_expression(text)
    except ExpressionError as exc:
        raise RideComfortError(f"[objectives] {name}: {exc}") from None
    if not isinstance(text, str) or not expr.names:
        raise RideComfortError(f"[objectives] {name}: the expression uses no metric")
    for metric in sorted(expr.names):
        _known_metric(metric, known, f"[objectives] {name}")
    return sense, expr


def _constraints(entry, known: dict) -> tuple:
    if not isinstance(entry, dict):
        raise RideComfortError("[constraints] must be a table of METRIC = { max = ... } "
                               "(or min, or both)")
    out = []
    for name, bounds in entry.items():
        _known_metric(name, known, "[constraints]")
        if not isinstance(bounds, dict) or not bounds or set(bounds) - {"min", "max"}:
            raise RideComfortError(f"[constraints] {name}: give {{ max = ... }}, {{ min = ... }} "
                                   f"or both [{known[name]}], got {bounds!r}")
        lo, hi = (_finite(bounds[k], f"[constraints] {name}.{k}") if k in bounds else d
                  for k, d in (("min", -math.inf), ("max", math.inf)))
        if not lo < hi:
            raise RideComfortError(f"[constraints] {name}: min = {lo:g} must be < max = {hi:g}")
        out.append(Constraint(name, lo, hi))
    return tuple(out)


def _combine(entry, n: int):
    if entry == "worst":
        return None
    if not isinstance(entry, dict) or set(entry) != {"weights"}:
        raise RideComfortError(f'combine must be "worst" or {{ weights = [...] }} with one '
                               f"weight per condition ({n}: speeds x road classes), got {entry!r}")
    w = entry["weights"]
    if not isinstance(w, list) or len(w) != n:
        raise RideComfortError(f"combine.weights needs {n} numbers (speeds x road classes, "
                               f"speeds outer), got {w!r}")
    w = np.array([_finite(v, "combine.weights") for v in w])
    if np.any(w < 0) or not w.sum() > 0:
        raise RideComfortError("combine.weights must be >= 0 and not all 0")
    return w / w.sum()


def _known_metric(name: str, known: dict, table: str) -> None:
    if name not in known:
        raise ParameterError(f"{table}: unknown metric {name!r}{suggest(name, known)}; the "
                             f"vehicle's metrics are {', '.join(known)}")
