"""Vehicle description files (TOML): bodies, points, joints, elements, tyres, outputs, metrics.

A ride model is written the way an engineer describes it (the format is documented here; the
built-in vehicles in ``ridecomfort/data/vehicles`` are examples, ``ridecomfort vehicles show
NAME`` prints one):

``[vehicle]``
    ``name``, ``description``, ``format = 1``, ``plane = "pitch"`` (the only plane so far; 3-D
    bodies with roll and two tracks will be ``plane = "3d"``), ``rigid_body_modes`` (motions the
    vehicle may make freely, e.g. ``["fore-aft"]``: declared so that a forgotten element is an
    error, not a silent free mode; a vehicle with more free motions than declared is refused,
    and so is one whose single free motion is purely another than the one declared).
``[parameters.NAME]``
    ``value`` (or ``expression``, a derived parameter: arithmetic of other parameters,
    :mod:`ridecomfort.vehicles.expressions`), ``unit``, ``kind``, ``description``. Kinds and their
    SI units: :data:`UNITS` (``frequency`` is in Hz; an angular frequency [rad/s] has no kind:
    derive it as ``2 * pi * f``, or give it ``kind = "ratio"``). Only the values are checked
    (a mass > 0, a stiffness >= 0, ...), not the units of an expression.
``[bodies.NAME]``
    ``mass`` [kg], ``pitch_inertia`` [kg m^2] about the centre of gravity (0: a point mass),
    ``origin`` (where the body frame's origin is in the design position: ``[x, z]`` in the vehicle
    frame, or ``"body.point"`` of another body, declared before or after), ``cg`` (the centre of gravity in the
    body frame, default ``[0, 0]``), ``coordinates`` (which of ``x``, ``z``, ``pitch`` are free
    and their names, e.g. ``{ x = "x_c", z = "z_c", pitch = "theta_c" }``; declaration order is
    the DOF order), ``[bodies.NAME.points]`` (named points in the body frame, ``[l, h]``: l
    forward, h up [m]). The body's reference point is its centre of gravity: its coordinates
    are the cg's motion and the pitch inertia is about it, wherever the origin is.
``[joints.NAME]``
    ``type = "pin"``, ``parent = "body.point"``, ``child = "body"``: the child's origin is pinned
    to the parent's point; the child's only coordinate is its pitch (the fifth wheel, eq. 17).
``[elements.NAME]``
    ``between = ["body.point", "body.point"]``: the element acts on the first point's motion
    relative to the second, ``d = e . (u_1 - u_0)``, along ``direction`` (``"vertical"``,
    ``"fore-aft"`` or an angle [deg] from fore-aft towards up), in the vehicle frame or, with
    ``frame = "body"``, in that body's frame (it pitches with it); law ``k`` [N/m], ``c``
    [N s/m], ``b`` [kg] in parallel, or instead ``network``: any series-parallel network of
    springs, dampers and inerters as text, e.g. the series inerter
    ``network = "parallel(spring(k_s), series(damper(c_s), inerter(b_s)))"``
    (:mod:`ridecomfort.networks`; values are numbers [SI] or parameter expressions; Smith's
    layouts S1-S8 and Ning's device are written out there). A direction is in degrees also when it is an expression: a
    parameter used there is ``kind = "ratio"``, ``unit = "1"`` in deg; one of ``kind = "angle"``
    is in rad, so write ``degrees(NAME)``.
``[tyres.NAME]``
    ``point`` (the wheel centre), ``input`` (the road input's name, default ``u_1``, ``u_2``, ...
    in file order), ``position`` [m] behind the first tyre declared (the delay tau = position /
    V, eq. 58; >= 0, so declare the front tyre first; omitted: the design distance of its point
    behind the first tyre's point), ``k``, ``c``, ``b`` (or a ``network``): a vertical element
    from the point to the road. A tyre with ``c`` or ``b`` forces through the road's rate: ``evaluate``, ``derive`` and
    ``sweep`` take it, ``simulate`` and ``verify`` ask for ``c = b = 0`` (their time runs cannot
    take it yet).
``[outputs.NAME]``
    one of ``position = "body[.point]"`` with ``direction``; ``pitch = "body"`` [rad];
    ``deflection = "element"``; ``between = [p1, p0]`` with ``direction`` (a relative
    displacement); ``force = "element"`` [N] (k d + c d' + b d'', e.g. the dynamic tyre load;
    Z(s) d for a network).
``[metrics.NAME]``
    ``output``, ``derivative`` (0, 1, 2), ``weighting`` (``"Wk"``, ``"Wd"``, ...; ISO 2631-1),
    ``band`` (``"comfort"`` 0.5-80 Hz, ``"road"`` 0.01 V-10 V Hz, or ``[lo, hi]`` [Hz]),
    ``description``, ``terms`` (further outputs in the signal: ``{ output, derivative, factor }``).
``[vector_sums.NAME]``
    ``factors = { metric = k, ... }`` (ISO 2631-1 eq. 9), ``description``.

Every table of ``bodies``, ``joints``, ``elements``, ``tyres`` may also have a ``description``.
Tables may come in any order in the file; the order of ``[bodies]`` is the order of the
coordinates, that of ``[metrics]`` and ``[vector_sums]`` the order they are printed in.
Values of masses, inertias, positions and element laws may be numbers or expressions of the
parameters. Every mistake is a :class:`VehicleFileError` naming the file, the table and the key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

from ..errors import RideComfortError
from ..inputs import parse_toml, read_text_capped
from ..metrics import explicit_band
from ..parameters import KINDS, ParameterSpec
from .expressions import CONSTANTS, Expression, ExpressionError, parse

__all__ = ["VehicleFileError", "ParameterEntry", "Body", "Joint", "Element", "Tyre",
           "OutputEntry", "MetricEntry", "TermEntry", "VectorSumEntry", "Description",
           "parse_description", "read_description", "DIRECTIONS", "UNITS", "FORMAT"]

#: The description format's version (``[vehicle] format``).
FORMAT = 1
#: Named directions [deg from fore-aft towards up].
DIRECTIONS = {"fore-aft": 0.0, "vertical": 90.0}
#: Units accepted for each parameter kind (SI only: the engines compute in SI).
UNITS = {"mass": ("kg",), "inertia": ("kg m^2", "kg*m^2", "kg m2"),
         "stiffness": ("N/m",), "damping": ("N s/m", "N*s/m", "Ns/m"), "inertance": ("kg",),
         "length": ("m",), "ratio": ("1", "-", ""), "frequency": ("Hz",),
         "angle": ("rad",), "acceleration": ("m/s^2",), "force": ("N",)}
_COORDINATES = ("x", "z", "pitch")
_OUTPUT_KINDS = ("position", "pitch", "deflection", "between", "force")
_BANDS = ("comfort", "road")
_RIGID_MODES = ("fore-aft", "vertical", "pitch")


class VehicleFileError(RideComfortError):
    """A vehicle description that cannot be built (exit status 2, one line)."""


@dataclass(frozen=True)
class ParameterEntry:
    """A parameter: a value [SI] or an expression of others (derived), its unit and kind.

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    value : float or None
        Its value [``unit``] (None: derived).
    expression : Expression or None
        For a derived parameter, its expression of others.
    unit : str
        SI unit.
    kind : str
        One of :data:`ridecomfort.parameters.KINDS`.
    description : str
        One line for tables and the CLI.
    """

    name: str
    value: float | None
    expression: Expression | None
    unit: str
    kind: str
    description: str

    @property
    def derived(self) -> bool:
        return self.expression is not None


@dataclass(frozen=True)
class Body:
    """A rigid body in the pitch plane.

    ``origin`` is ``(x, z)`` expressions in the vehicle frame or ``(body, point)`` of a body
    declared before; ``cg`` and ``points`` are expressions in the body frame [m];
    ``coordinates`` maps ``"x"``, ``"z"``, ``"pitch"`` to DOF names (only the free ones).

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    mass : Expression
        Mass [kg].
    pitch_inertia : Expression
        Pitch inertia about the centre of gravity [kg m^2].
    origin : tuple
        (x, z) expressions [m] in the vehicle frame, or (body, point) of a body declared before.
    cg : tuple of Expression
        Centre of gravity in the body frame [m].
    coordinates : Mapping of str to str
        ``"x"``, ``"z"``, ``"pitch"`` to DOF names (the free ones).
    points : Mapping of str to tuple of Expression
        Point name to its position in the body frame [m].
    pinned_to : (str, str) or None
        (body, point) its origin is pinned to, if any.
    """

    name: str
    mass: Expression
    pitch_inertia: Expression
    origin: tuple
    cg: tuple
    coordinates: Mapping[str, str]
    points: Mapping[str, tuple]
    pinned_to: tuple | None = None     # (parent body, parent point) when a pin joint holds it


@dataclass(frozen=True)
class Joint:
    """A pin between a parent body's point and a child body's origin.

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    type : str
        ``"pin"``.
    parent : (str, str)
        (body, point) of the parent.
    child : str
        The child body, whose origin is pinned.
    """

    name: str
    type: str
    parent: tuple        # (body, point)
    child: str


@dataclass(frozen=True)
class Element:
    """A parallel spring-damper-inerter between two points, ``d = e . (u_1 - u_0)``.

    ``points`` is ``((body, point), (body, point))``; ``angle`` the direction [deg from
    fore-aft towards up]; ``frame`` None (vehicle frame) or the body whose frame it turns with.

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    points : ((str, str), (str, str))
        (body, point) of each end.
    angle : Expression
        Direction [deg from fore-aft towards up].
    frame : str or None
        None (vehicle frame) or the body whose frame it turns with.
    k : Expression
        Stiffness [N/m].
    c : Expression
        Damping [N s/m].
    b : Expression
        Inertance [kg].
    network : Parallel or Series or Spring or Damper or Inerter or None
        The element's network (:mod:`ridecomfort.networks`) when the file gives ``network``
        instead of k, c, b (which are then 0).
    """

    name: str
    points: tuple
    angle: Expression
    frame: str | None
    k: Expression
    c: Expression
    b: Expression
    network: object = None


@dataclass(frozen=True)
class Tyre:
    """A vertical element from a point to the road input ``input`` at ``position`` [m].

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    point : (str, str)
        (body, point) of the wheel centre.
    input : str
        The road input's name.
    position : Expression or None
        Distance behind the first tyre [m] (the delay is position / V); None when the file
        omits it: the builder takes the design distance of the point behind the first tyre's.
    k : Expression
        Stiffness [N/m].
    c : Expression
        Damping [N s/m].
    b : Expression
        Inertance [kg].
    network : Parallel or Series or Spring or Damper or Inerter or None
        The tyre's network when the file gives ``network`` instead of k, c, b.
    """

    name: str
    point: tuple
    input: str
    position: Expression
    k: Expression
    c: Expression
    b: Expression
    network: object = None


@dataclass(frozen=True)
class OutputEntry:
    """A response: ``kind`` in position, pitch, deflection, between, force (see module doc).

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    kind : {"position", "pitch", "deflection", "between", "force"}
        What it is (see the module docstring).
    target : object
        A point (position), a body (pitch), an element name (deflection, force) or (p1, p0)
        (between).
    angle : Expression or None
        Direction [deg from fore-aft towards up] of a position or between output.
    frame : str or None
        None (vehicle frame) or the body whose frame the direction turns with.
    description : str
        One line for tables and the CLI.
    """

    name: str
    kind: str
    target: object       # point (position), body (pitch), element name, or (p1, p0)
    angle: Expression | None
    frame: str | None
    description: str


@dataclass(frozen=True)
class TermEntry:
    """A further output in a metric's signal: ``factor * d^derivative output / dt^derivative``.

    Attributes
    ----------
    output : str
        The output.
    derivative : int
        Its time derivative.
    factor : Expression
        Factor [unit of the metric per unit of the term's signal].
    """

    output: str
    derivative: int
    factor: Expression


@dataclass(frozen=True)
class MetricEntry:
    """A scalar metric: RMS of an output's (weighted, differentiated) response over a band.

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    output : str
        The output measured.
    derivative : int
        Time derivative: 0, 1 or 2.
    weighting : str or None
        ISO 2631-1 weighting name, or None.
    band : str or (float, float)
        ``"comfort"``, ``"road"`` or (lo, hi) [Hz].
    description : str
        One line for tables and the CLI.
    terms : tuple of TermEntry
        Further outputs in the signal.
    """

    name: str
    output: str
    derivative: int
    weighting: str | None
    band: object         # "comfort", "road" or (lo, hi) [Hz]
    description: str
    terms: tuple = ()


@dataclass(frozen=True)
class VectorSumEntry:
    """``sqrt(sum (k_i m_i)^2)`` of metrics (ISO 2631-1 eq. 9).

    Attributes
    ----------
    name : str
        Identifier (the table's key in the file).
    factors : Mapping of str to float
        Metric name to its k-factor [-].
    description : str
        One line for tables and the CLI.
    """

    name: str
    factors: Mapping[str, float]
    description: str


@dataclass(frozen=True)
class Description:
    """A parsed, checked vehicle description (no numbers evaluated yet except literals).

    Attributes
    ----------
    name : str
        Vehicle name.
    title : str
        One-line description.
    source : str
        Where it came from (file name), for errors.
    parameters : Mapping of str to ParameterEntry
        Its parameters.
    bodies : Mapping of str to Body
        Its bodies, in DOF order.
    joints : Mapping of str to Joint
        Its joints.
    elements : Mapping of str to Element
        Its elements.
    tyres : Mapping of str to Tyre
        Its tyres.
    outputs : Mapping of str to OutputEntry
        Its outputs.
    metrics : Mapping of str to MetricEntry
        Its metrics.
    vector_sums : Mapping of str to VectorSumEntry
        Its vector sums.
    rigid_body_modes : tuple of str
        Free rigid-body motions the file declares.
    text : str
        The file's text (``vehicles show``).
    """

    name: str
    title: str
    source: str
    parameters: Mapping[str, ParameterEntry]
    bodies: Mapping[str, Body]
    joints: Mapping[str, Joint]
    elements: Mapping[str, Element]
    tyres: Mapping[str, Tyre]
    outputs: Mapping[str, OutputEntry]
    metrics: Mapping[str, MetricEntry]
    vector_sums: Mapping[str, VectorSumEntry]
    rigid_body_modes: tuple = ()
    text: str = field(default="", repr=False, compare=False)

    @property
    def dofs(self) -> tuple:
        """Generalised coordinates in declaration order (bodies, then x, z, pitch)."""
        return tuple(n for b in self.bodies.values() for c in _COORDINATES
                     if (n := b.coordinates.get(c)))

    def specs(self) -> dict[str, ParameterSpec]:
        """The independent (not derived) parameters as :class:`ParameterSpec` [SI]."""
        return {n: ParameterSpec(n, p.value, p.unit, p.kind, p.description)
                for n, p in self.parameters.items() if not p.derived}


# --------------------------------------------------------------------------------- reading
def read_description(path) -> Description:
    """Read and check a vehicle file (<= 1 MiB of UTF-8 TOML).

    Parameters
    ----------
    path : str or Path
        The vehicle file.
    """
    path = Path(path)
    text = read_text_capped(path, "vehicle file", error=VehicleFileError)
    return parse_description(text, str(path))


def parse_description(text: str, source: str = "<vehicle>") -> Description:
    """Parse and check a vehicle description given as TOML text; ``source`` names it in errors.

    Parameters
    ----------
    text : str
        The TOML text.
    source : str
        Names it in errors.
    """
    table = parse_toml(text, f"vehicle file {source}", error=VehicleFileError)
    r = _Reader(source)
    r.keys(table, ("vehicle", "parameters", "bodies", "joints", "elements", "tyres", "outputs",
                   "metrics", "vector_sums"), "")
    head = r.table(table, "vehicle", required=True)
    r.keys(head, ("name", "description", "format", "plane", "rigid_body_modes"), "vehicle")
    name = r.string(head, "name", "vehicle", required=True)
    fmt = head.get("format", FORMAT)
    if fmt != FORMAT:
        r.fail("vehicle", "format", f"format {fmt!r} is not supported (this version reads {FORMAT})")
    if head.get("plane", "pitch") != "pitch":
        r.fail("vehicle", "plane", f"plane {head.get('plane')!r} is not supported yet; use \"pitch\"")
    modes = tuple(r.list(head, "rigid_body_modes", "vehicle", default=[]))
    for m in modes:
        if m not in _RIGID_MODES:
            r.fail("vehicle", "rigid_body_modes", f"{m!r} is not one of {', '.join(_RIGID_MODES)}")
    params = _parameters(r, r.table(table, "parameters", required=True))
    known = set(params)
    bodies = _bodies(r, r.table(table, "bodies", required=True), known)
    joints = _joints(r, r.table(table, "joints"), bodies)
    elements = _elements(r, r.table(table, "elements"), bodies, known)
    tyres = _tyres(r, r.table(table, "tyres"), bodies, known, set(elements))
    outputs = _outputs(r, r.table(table, "outputs"), bodies, {**elements, **tyres}, known)
    metrics = _metrics(r, r.table(table, "metrics"), outputs, known)
    sums = _vector_sums(r, r.table(table, "vector_sums"), metrics)
    desc = Description(name, r.string(head, "description", "vehicle", default=""), source,
                       params, bodies, joints, elements, tyres, outputs, metrics, sums, modes,
                       text)
    if not desc.dofs:
        r.fail("bodies", "coordinates", "no body has a free coordinate")
    if len(set(desc.dofs)) != len(desc.dofs):
        dup = next(d for d in desc.dofs if desc.dofs.count(d) > 1)
        r.fail("bodies", "coordinates", f"coordinate name {dup!r} is used twice")
    if not tyres:
        r.fail("tyres", "", "the vehicle has no tyre (no road input reaches it)")
    return desc


class _Reader:
    """Typed access to TOML tables with errors naming the file, the table and the key."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, where: str, key: str, message: str):
        place = f"[{where}]" + (f" {key}" if key else "")
        raise VehicleFileError(f"vehicle file {self.source}: {place}: {message}")

    def keys(self, table: dict, allowed, where: str) -> None:
        for key in table:
            if key not in allowed:
                from ..parameters import suggest
                self.fail(where or "top level", key,
                          f"unknown key{suggest(key, allowed)}; allowed: {', '.join(allowed)}")

    def table(self, table: dict, key: str, required: bool = False, where: str = "") -> dict:
        if key not in table:
            if required:
                self.fail(where or key, "", f"the table [{key}] is missing")
            return {}
        value = table[key]
        if not isinstance(value, dict):
            self.fail(where or key, "" if not where else key, "must be a table")
        return value

    def string(self, table: dict, key: str, where: str, required: bool = False,
               default: str | None = None) -> str | None:
        if key not in table:
            if required:
                self.fail(where, key, "is missing")
            return default
        value = table[key]
        if not isinstance(value, str) or (required and not value.strip()):
            self.fail(where, key, f"must be a non-empty string, got {value!r}")
        return value

    def list(self, table: dict, key: str, where: str, default=None, length: int | None = None):
        if key not in table:
            if default is None:
                self.fail(where, key, "is missing")
            return default
        value = table[key]
        if not isinstance(value, list) or (length is not None and len(value) != length):
            self.fail(where, key, f"must be a list{f' of {length} values' if length else ''}, "
                                  f"got {value!r}")
        return value

    def expression(self, table: dict, key: str, where: str, known, default=None) -> Expression:
        if key not in table:
            if default is None:
                self.fail(where, key, "is missing")
            return parse(default)
        return self.parse_expression(table[key], where, key, known)

    def parse_expression(self, value, where: str, key: str, known) -> Expression:
        try:
            expr = parse(value)
        except ExpressionError as exc:
            self.fail(where, key, str(exc))
        unknown = sorted(expr.names - set(known))
        if unknown:
            from ..parameters import suggest
            self.fail(where, key, f"unknown parameter {unknown[0]!r}{suggest(unknown[0], known)} "
                                  f"in {expr.text!r}")
        return expr

    def integer(self, table: dict, key: str, where: str, choices) -> int:
        value = table.get(key, 0)
        if isinstance(value, bool) or value not in choices:
            self.fail(where, key, f"must be one of {', '.join(map(str, choices))}, got {value!r}")
        return int(value)

    def point(self, text, where: str, key: str, bodies) -> tuple:
        """``"body"`` (its centre of gravity) or ``"body.point"`` -> (body, point or None)."""
        if not isinstance(text, str):
            self.fail(where, key, f"must name a point as \"body.point\" or \"body\", got {text!r}")
        body, _, point = text.partition(".")
        if body not in bodies:
            from ..parameters import suggest
            self.fail(where, key, f"unknown body {body!r}{suggest(body, bodies)}"
                                  + (f" in {text!r}" if text != body else ""))
        if point and point not in bodies[body].points:
            from ..parameters import suggest
            self.fail(where, key, f"body {body!r} has no point {point!r}"
                                  f"{suggest(point, bodies[body].points)}")
        return (body, point or None)

    def direction(self, table: dict, where: str, known, default=None) -> Expression:
        value = table.get("direction", default)
        if value is None:
            self.fail(where, "direction", "is missing (\"vertical\", \"fore-aft\" or an angle "
                                          "[deg from fore-aft towards up])")
        if isinstance(value, str) and value in DIRECTIONS:
            return parse(DIRECTIONS[value])
        if isinstance(value, str) and (not any(ch.isdigit() or ch.isalpha() for ch in value)
                                       or (value.isidentifier() and value not in known)):
            self.fail(where, "direction", f"{value!r} is not a direction: \"vertical\", "
                                          "\"fore-aft\" or an angle [deg from fore-aft towards "
                                          "up], a number or an expression of the parameters")
        return self.parse_expression(value, where, "direction", known)


def _parameters(r: _Reader, table: dict) -> dict:
    out = {}
    for name, entry in table.items():
        where = f"parameters.{name}"
        if not name.isidentifier() or name in CONSTANTS:
            r.fail(where, "", f"{name!r} cannot be a parameter name (letters, digits, _; not "
                              f"{' or '.join(CONSTANTS)})")
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table with value (or expression), unit, kind, description")
        r.keys(entry, ("value", "expression", "unit", "kind", "description"), where)
        kind = r.string(entry, "kind", where, required=True)
        if kind not in KINDS and kind not in UNITS:
            r.fail(where, "kind", f"unknown kind {kind!r}; one of {', '.join(UNITS)}")
        unit = entry.get("unit", "")
        if unit not in UNITS.get(kind, (unit,)):
            r.fail(where, "unit", f"unit {unit!r} does not fit kind {kind!r} "
                                  f"(SI: {UNITS[kind][0] or '1'})")
        if ("value" in entry) == ("expression" in entry):
            r.fail(where, "", "give exactly one of value (a number) or expression (derived)")
        value = expression = None
        if "value" in entry:
            v = entry["value"]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                r.fail(where, "value", f"must be a finite number [{unit}], got {v!r}")
            value = float(v)
        else:
            expression = r.parse_expression(entry["expression"], where, "expression",
                                            set(table))
        out[name] = ParameterEntry(name, value, expression, unit, kind,
                                   r.string(entry, "description", where, default=""))
    _check_cycles(r, out)
    return out


def _check_cycles(r: _Reader, params: dict) -> None:
    state: dict = {}

    def visit(name, chain):
        if state.get(name) == "done":
            return
        if state.get(name) == "open":
            r.fail(f"parameters.{name}", "expression",
                   f"derived parameters refer to each other in a circle: {' -> '.join(chain)}")
        state[name] = "open"
        p = params[name]
        for dep in sorted(p.expression.names) if p.derived else ():
            visit(dep, chain + [dep])
        state[name] = "done"

    for n in params:
        visit(n, [n])


def _pair(r: _Reader, value, where: str, key: str, known) -> tuple:
    if not isinstance(value, list) or len(value) != 2:
        r.fail(where, key, f"must be [l, h] (forward, up) [m], got {value!r}")
    return tuple(r.parse_expression(v, where, key, known) for v in value)


def _bodies(r: _Reader, table: dict, known) -> dict:
    bodies: dict = {}
    for name, entry in table.items():
        where = f"bodies.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        if "." in name or name in ("road", "ground"):
            r.fail(where, "", f"{name!r} cannot be a body name")
        r.keys(entry, ("mass", "pitch_inertia", "origin", "cg", "coordinates", "points",
                       "description"), where)
        if "mass" not in entry:
            r.fail(where, "mass", "is missing: every body needs a mass [kg]")
        mass = r.expression(entry, "mass", where, known)
        inertia = r.expression(entry, "pitch_inertia", where, known, default=0.0)
        origin = entry.get("origin", [0.0, 0.0])
        if not isinstance(origin, str):           # a point of another body: checked below
            origin = _pair(r, origin, where, "origin", known)
        cg = _pair(r, entry.get("cg", [0.0, 0.0]), where, "cg", known)
        coords = entry.get("coordinates", {})
        if not isinstance(coords, dict):
            r.fail(where, "coordinates", "must be a table such as { x = \"x_c\", z = \"z_c\" }")
        for c, n in coords.items():
            if c not in _COORDINATES:
                r.fail(where, "coordinates", f"{c!r} is not one of x, z, pitch (pitch plane)")
            if not isinstance(n, str) or not n.isidentifier():
                r.fail(where, "coordinates", f"the name of {c} must be an identifier, got {n!r}")
        points = entry.get("points", {})
        if not isinstance(points, dict):
            r.fail(where, "points", "must be a table of name = [l, h]")
        pts = {p: _pair(r, v, f"{where}.points", p, known) for p, v in points.items()}
        bodies[name] = Body(name, mass, inertia, origin, cg, dict(coords), pts)
    if not bodies:
        r.fail("bodies", "", "the vehicle has no body")
    for name, body in list(bodies.items()):
        if isinstance(body.origin, str):
            origin = r.point(body.origin, f"bodies.{name}", "origin", bodies)
            if origin[1] is None or origin[0] == name:
                r.fail(f"bodies.{name}", "origin", "must be a point of another body "
                                                   "\"body.point\" or [x, z] [m]")
            bodies[name] = Body(name, body.mass, body.pitch_inertia, origin, body.cg,
                                body.coordinates, body.points)
    for name in bodies:                 # origins placed on each other must not go round
        seen, at = [name], bodies[name].origin
        while isinstance(at[0], str):
            if at[0] in seen:
                r.fail(f"bodies.{name}", "origin", f"origins placed in a circle: "
                                                   f"{' -> '.join(seen + [at[0]])}")
            seen.append(at[0])
            at = bodies[at[0]].origin
    return bodies


def _joints(r: _Reader, table: dict, bodies: dict) -> dict:
    joints = {}
    for name, entry in table.items():
        where = f"joints.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        r.keys(entry, ("type", "parent", "child", "description"), where)
        kind = entry.get("type", "pin")
        if kind != "pin":
            r.fail(where, "type", f"joint type {kind!r} is not supported; use \"pin\"")
        parent = r.point(entry.get("parent"), where, "parent", bodies)
        if parent[1] is None:
            r.fail(where, "parent", "must be a point \"body.point\"")
        child = entry.get("child")
        if child not in bodies:
            r.fail(where, "child", f"unknown body {child!r}")
        if child == parent[0]:
            r.fail(where, "child", "a body cannot be pinned to itself")
        body = bodies[child]
        if body.pinned_to is not None:
            r.fail(where, "child", f"body {child!r} is already pinned")
        if set(body.coordinates) - {"pitch"}:
            r.fail(where, "child", f"a pinned body's x and z follow the pin: give {child!r} only "
                                   "coordinates = { pitch = ... }")
        if body.origin != parent:
            r.fail(where, "child", f"the pin is the child's origin: set [bodies.{child}] "
                                   f"origin = \"{parent[0]}.{parent[1]}\"")
        bodies[child] = Body(body.name, body.mass, body.pitch_inertia, body.origin, body.cg,
                             body.coordinates, body.points, pinned_to=parent)
        joints[name] = Joint(name, kind, parent, child)
    return joints


def _law(r: _Reader, entry: dict, where: str, known) -> tuple:
    """(k, c, b, network) of an element or tyre: a parallel law, or a ``network`` instead."""
    if "network" not in entry:
        return tuple(r.expression(entry, key, where, known, default=0.0)
                     for key in ("k", "c", "b")) + (None,)
    given = [key for key in ("k", "c", "b") if key in entry]
    if given:
        r.fail(where, given[0], "give either k, c, b or a network, not both (write the parallel "
                                "parts into the network)")
    return (parse(0.0),) * 3 + (_network(r, entry["network"], where, known),)


def _network(r: _Reader, text, where: str, known):
    """The parsed network of a ``network`` key, its parameters checked against ``known``."""
    from .. import networks
    if not isinstance(text, str):
        r.fail(where, "network", f"must be text such as \"parallel(spring(k), damper(c))\", "
                                 f"got {text!r}")
    try:
        net = networks.parse_network(text)
    except RideComfortError as exc:
        r.fail(where, "network", str(exc))
    unknown = sorted(networks.parameter_names(net) - set(known))
    if unknown:
        from ..parameters import suggest
        r.fail(where, "network", f"unknown parameter {unknown[0]!r}"
                                 f"{suggest(unknown[0], known)} in {text!r}")
    return net


def _elements(r: _Reader, table: dict, bodies: dict, known) -> dict:
    out = {}
    for name, entry in table.items():
        where = f"elements.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        r.keys(entry, ("between", "direction", "frame", "k", "c", "b", "network", "description"),
               where)
        pair = r.list(entry, "between", where, length=2)
        points = tuple(r.point(p, where, "between", bodies) for p in pair)
        if points[0] == points[1]:
            r.fail(where, "between", "an element needs two different points")
        frame = entry.get("frame")
        if frame is not None and frame not in bodies:
            r.fail(where, "frame", f"unknown body {frame!r}")
        out[name] = Element(name, points, r.direction(entry, where, known), frame,
                            *_law(r, entry, where, known))
    return out


def _tyres(r: _Reader, table: dict, bodies: dict, known, elements: set) -> dict:
    out = {}
    inputs = set()
    for i, (name, entry) in enumerate(table.items(), start=1):
        where = f"tyres.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        if name in elements:
            r.fail(where, "", f"{name!r} is also an element's name")
        r.keys(entry, ("point", "input", "position", "k", "c", "b", "network", "description"),
               where)
        point = r.point(entry.get("point"), where, "point", bodies)
        inp = entry.get("input", f"u_{i}")
        if not isinstance(inp, str) or not inp.isidentifier() or inp in inputs:
            r.fail(where, "input", f"road input name must be a new identifier, got {inp!r}")
        inputs.add(inp)
        position = (r.expression(entry, "position", where, known) if "position" in entry
                    else None)             # omitted: from the geometry (the builder)
        out[name] = Tyre(name, point, inp, position, *_law(r, entry, where, known))
    return out


def _outputs(r: _Reader, table: dict, bodies: dict, elements: dict, known) -> dict:
    out = {}
    for name, entry in table.items():
        where = f"outputs.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        r.keys(entry, (*_OUTPUT_KINDS, "direction", "frame", "description"), where)
        kinds = [k for k in _OUTPUT_KINDS if k in entry]
        if len(kinds) != 1:
            r.fail(where, "", f"give exactly one of {', '.join(_OUTPUT_KINDS)}")
        kind = kinds[0]
        angle = frame = None
        if kind == "position":
            target = r.point(entry["position"], where, kind, bodies)
        elif kind == "pitch":
            target = entry["pitch"]
            if target not in bodies:
                r.fail(where, kind, f"unknown body {target!r}")
        elif kind in ("deflection", "force"):
            target = entry[kind]
            if target not in elements:
                from ..parameters import suggest
                r.fail(where, kind, f"unknown element {target!r}{suggest(str(target), elements)}")
        else:
            pair = r.list(entry, "between", where, length=2)
            target = tuple(r.point(p, where, "between", bodies) for p in pair)
        if kind in ("position", "between"):
            angle = r.direction(entry, where, known)
            frame = entry.get("frame")
            if frame is not None and frame not in bodies:
                r.fail(where, "frame", f"unknown body {frame!r}")
        out[name] = OutputEntry(name, kind, target, angle, frame,
                                r.string(entry, "description", where, default=name))
    return out


def _metrics(r: _Reader, table: dict, outputs: dict, known) -> dict:
    from ..iso2631 import WEIGHTINGS
    out = {}
    for name, entry in table.items():
        where = f"metrics.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        r.keys(entry, ("output", "derivative", "weighting", "band", "description", "terms"), where)
        output = entry.get("output")
        if output not in outputs:
            r.fail(where, "output", f"unknown output {output!r}")
        derivative = r.integer(entry, "derivative", where, (0, 1, 2))
        weighting = entry.get("weighting")
        if weighting is not None and weighting not in WEIGHTINGS:
            r.fail(where, "weighting", f"unknown ISO 2631 weighting {weighting!r}; one of "
                                       f"{', '.join(WEIGHTINGS)}")
        band = entry.get("band", "comfort" if weighting else "road")
        if isinstance(band, list):
            if len(band) != 2 or any(isinstance(v, bool) for v in band):
                r.fail(where, "band", f"explicit band must be [lo, hi] with 0 < lo < hi [Hz], "
                                      f"got {band!r}")
            try:
                band = explicit_band(band)            # the one check of a band (metrics.py)
            except RideComfortError:
                r.fail(where, "band", f"explicit band must be [lo, hi] with 0 < lo < hi [Hz], "
                                      f"got {band!r}")
        elif band not in _BANDS:
            r.fail(where, "band", f"band must be \"comfort\", \"road\" or [lo, hi] [Hz], "
                                  f"got {band!r}")
        terms = []
        for j, term in enumerate(r.list(entry, "terms", where, default=[])):
            tw = f"{where}.terms[{j}]"
            if not isinstance(term, dict):
                r.fail(tw, "", "must be a table { output, derivative, factor }")
            r.keys(term, ("output", "derivative", "factor"), tw)
            if term.get("output") not in outputs:
                r.fail(tw, "output", f"unknown output {term.get('output')!r}")
            terms.append(TermEntry(term["output"], r.integer(term, "derivative", tw, (0, 1, 2)),
                                   r.expression(term, "factor", tw, known, default=1.0)))
        out[name] = MetricEntry(name, output, derivative, weighting, band,
                                r.string(entry, "description", where, default=name), tuple(terms))
    return out


def _vector_sums(r: _Reader, table: dict, metrics: dict) -> dict:
    out = {}
    for name, entry in table.items():
        where = f"vector_sums.{name}"
        if not isinstance(entry, dict):
            r.fail(where, "", "must be a table")
        r.keys(entry, ("factors", "description"), where)
        factors = entry.get("factors")
        if not isinstance(factors, dict) or not factors:
            r.fail(where, "factors", "must be a table { metric = k, ... }")
        for m, k in factors.items():
            if m not in metrics:
                r.fail(where, "factors", f"unknown metric {m!r}")
            if isinstance(k, bool) or not isinstance(k, (int, float)) or not k > 0 \
                    or not math.isfinite(k):
                r.fail(where, "factors", f"the factor of {m} must be a number > 0, got {k!r}")
        out[name] = VectorSumEntry(name, {m: float(k) for m, k in factors.items()},
                                   r.string(entry, "description", where, default=name))
    return out
