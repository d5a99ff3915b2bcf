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

from dataclasses import dataclass, field
from typing import Mapping

from ..errors import RideComfortError
from ..parameters import ParameterSpec
from .expressions import Expression

__all__ = ["VehicleFileError", "ParameterEntry", "Body", "Joint", "Element", "Tyre",
           "OutputEntry", "MetricEntry", "TermEntry", "VectorSumEntry", "Description",
           "DIRECTIONS", "UNITS", "FORMAT"]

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
