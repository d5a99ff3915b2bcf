"""Exact (finite-rotation) kinematics of a vehicle description, in sympy.

The one home of a vehicle's nonlinear kinematics, read from its description file
(:mod:`ridecomfort.vehicles.description`) and used by the symbolic derivation
(:func:`ridecomfort.symbolic.derive`) and by gravity's geometric stiffness
(:func:`ridecomfort.gravity.with_gravity`). Everything is a sympy expression of the
generalised coordinates q [m, rad] and the parameters (sympy symbols named as in the file;
derived parameters are substituted as their expressions, evaluated with the sympy backend of
:mod:`ridecomfort.vehicles.expressions`).

Conventions (those of the builder, :mod:`ridecomfort.vehicles.builder`): x forward, z up, a
body's pitch theta nose-down positive, so a body-frame vector (l, h) turns to

    R(theta) (l, h) = (l cos theta + h sin theta, -l sin theta + h cos theta)

(to first order (l + h theta, h - l theta), the thesis code's rule, Appendix 2). A free body's
reference point is its centre of gravity, displaced by its coordinates; a pinned body's origin
is the parent's point (exact position), about which it pitches; coordinates a body does not list
are held at zero. An element's coordinate is ``d(q) = e_f . (p_1(q) - p_0(q)) - d_ref`` with
``e = (cos a, sin a)`` fixed in the vehicle frame, or ``e_f = R(theta_f) e`` turning with the body
of ``frame``; ``d_ref`` its value at the design position, so d(0) = 0. A tyre's is
``z_point(q) - z_point(0) - u``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Mapping

import sympy as sp

from .vehicles.description import Description, VehicleFileError
from .vehicles.expressions import SYMPY

__all__ = ["ExactKinematics", "exact_kinematics", "description_key", "KeyedDescription",
           "rotation", "direction"]


def rotation(theta) -> sp.Matrix:
    """R(theta) for a nose-down pitch theta: turns a body-frame vector (l, h) [m] into the
    vehicle frame, (l cos + h sin, -l sin + h cos).

    Parameters
    ----------
    theta : sympy.Expr
        Pitch angle, nose down positive [rad].
    """
    return sp.Matrix([[sp.cos(theta), sp.sin(theta)], [-sp.sin(theta), sp.cos(theta)]])


def direction(angle) -> sp.Matrix:
    """(cos a, sin a) of a direction, exact: the axes give integers (cos 90 deg = 0, where
    floating point has 6e-17).

    Parameters
    ----------
    angle : float or sympy.Expr
        Direction from fore-aft towards up [deg].
    """
    rad = _exact(angle) * sp.pi / 180
    return sp.Matrix([sp.cos(rad), sp.sin(rad)])


def _exact(value):
    """A float from an expression file as the exact decimal it was written as (0.94 -> 47/50),
    so that printed entries read as the file reads; symbols are left alone."""
    if isinstance(value, float):
        return sp.Rational(repr(value))
    expr = sp.sympify(value)
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.Rational(repr(float(f))) for f in floats}) if floats else expr


@dataclass(frozen=True)
class ExactKinematics:
    """A vehicle's exact kinematics as sympy expressions.

    Attributes
    ----------
    name : str
        The vehicle's name.
    coordinates : tuple of sympy.Symbol
        Generalised coordinates q in the description's DOF order [m or rad].
    inputs : tuple of sympy.Symbol
        Road inputs u, one per tyre [m].
    symbols : dict name -> sympy.Symbol
        The independent parameters, each standing for its value [SI unit of its kind].
    values : dict name -> sympy.Expr
        Every parameter, derived ones as expressions of the independent symbols [SI].
    cg : dict body -> sympy.Matrix (2, 1)
        Centre of gravity in the vehicle frame as a function of q [m].
    pitch : dict body -> sympy.Expr
        The body's pitch angle: its pitch coordinate, or 0 if held [rad].
    mass, pitch_inertia : dict body -> sympy.Expr
        [kg], [kg m^2].
    points : dict body -> {point: sympy.Matrix (2, 1)}
        The named points in the vehicle frame as functions of q [m].
    elements : dict name -> sympy.Expr
        Exact coordinate d(q) of every element, zero at q = 0 [m].
    tyres : dict name -> sympy.Expr
        ``z_point(q) - z_point(0) - u`` of every tyre [m].
    laws : dict element or tyre name -> (k, c, b)
        The element's law [N/m, N s/m, kg] (zero for a network element).
    networks : dict element or tyre name -> network
        The elements and tyres that are networks (:mod:`ridecomfort.networks`), the parsed
        network of each (values [N/m, N s/m, kg]); their law is the network's, not ``laws``.
    """

    name: str
    coordinates: tuple
    inputs: tuple
    symbols: Mapping[str, sp.Symbol]
    values: Mapping[str, sp.Expr]
    cg: Mapping[str, sp.Matrix]
    pitch: Mapping[str, sp.Expr]
    mass: Mapping[str, sp.Expr]
    pitch_inertia: Mapping[str, sp.Expr]
    points: Mapping[str, Mapping[str, sp.Matrix]]
    elements: Mapping[str, sp.Expr]
    tyres: Mapping[str, sp.Expr]
    laws: Mapping[str, tuple]
    networks: Mapping[str, object] = field(default_factory=dict)

    def point(self, body: str, point: str | None) -> sp.Matrix:
        """A point's position in the vehicle frame as a function of q [m].

        Parameters
        ----------
        body : str
            The body's name.
        point : str or None
            The point's name; None: the body's centre of gravity.
        """
        return self.cg[body] if point is None else self.points[body][point]

    @property
    def strokes(self) -> dict:
        """Every element's and tyre's coordinate (elements first, as the builder's struts)."""
        return {**self.elements, **self.tyres}

    def at_design(self, expr):
        """``expr`` at the design position q = 0, u = 0.

        Parameters
        ----------
        expr : sympy.Expr
            An expression of the coordinates and inputs (its unit is kept) [any].
        """
        return expr.xreplace({s: 0 for s in (*self.coordinates, *self.inputs)})


def exact_kinematics(description: Description) -> ExactKinematics:
    """The exact kinematics of a vehicle description (cached per description text).

    Parameters
    ----------
    description : Description
        A parsed vehicle file (``vehicle.description``).

    Returns
    -------
    ExactKinematics
    """
    if not description.text:                       # built in code, not read from a file
        return _build(description)
    return _cached(KeyedDescription(description))


def description_key(description: Description) -> tuple:
    """What a cache of a description's derivations is keyed on: its text and source, and the
    network of every element and tyre that has one (:meth:`Vehicle.with_networks` replaces
    laws by networks without changing the text).

    Parameters
    ----------
    description : Description
        A parsed vehicle file (its ``text`` non-empty).
    """
    nets = tuple((table, name, str(e.network))
                 for table, entries in (("elements", description.elements),
                                        ("tyres", description.tyres))
                 for name, e in entries.items() if e.network is not None)
    return description.text, description.source, nets


class KeyedDescription:
    """A description hashed and compared by :func:`description_key`, for ``lru_cache``.

    Parameters
    ----------
    description : Description
        A parsed vehicle file (its ``text`` non-empty).
    """

    __slots__ = ("key", "description")

    def __init__(self, description: Description):
        self.key = description_key(description)
        self.description = description

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return isinstance(other, KeyedDescription) and other.key == self.key


@lru_cache(maxsize=16)
def _cached(keyed: KeyedDescription) -> ExactKinematics:
    return _build(keyed.description)


def _distinct_names(d: Description) -> None:
    """Coordinates, road inputs and parameters become sympy symbols by name: one name for two
    of them would make them one symbol (the builder keeps them apart, the derivation cannot)."""
    kinds = {}
    for kind, names in (("parameter", d.parameters), ("coordinate", d.dofs),
                        ("road input", [t.input for t in d.tyres.values()])):
        for name in names:
            if name in kinds:
                raise VehicleFileError(
                    f"vehicle file {d.source}: {kind} {name!r} has the name of a "
                    f"{kinds[name]}: rename one (the symbolic derivation needs distinct names)")
            kinds[name] = kind


def _build(d: Description) -> ExactKinematics:
    _distinct_names(d)
    symbols = {n: sp.Symbol(n) for n, p in d.parameters.items() if not p.derived}
    values: dict = dict(symbols)
    pending = [n for n, p in d.parameters.items() if p.derived]
    while pending:                                 # dependency order (cycles refused on reading)
        for name in [n for n in pending if d.parameters[n].expression.names <= values.keys()]:
            values[name] = _exact(d.parameters[name].expression.evaluate(values, SYMPY))
            pending.remove(name)

    def ev(expr):
        return _exact(expr.evaluate(values, SYMPY))

    def pair(p):
        return sp.Matrix([ev(p[0]), ev(p[1])])

    q = {n: sp.Symbol(n) for n in d.dofs}
    local = {b: {p: pair(xy) for p, xy in body.points.items()} for b, body in d.bodies.items()}
    cg_local = {b: pair(body.cg) for b, body in d.bodies.items()}
    pitch = {b: q[body.coordinates["pitch"]] if "pitch" in body.coordinates else sp.Integer(0)
             for b, body in d.bodies.items()}
    design_origin: dict = {}
    origin: dict = {}                 # body frame origin as a function of q

    def design(b):                    # design-position origin (origins may chain)
        if b not in design_origin:
            o = d.bodies[b].origin
            if isinstance(o[0], str):
                design_origin[b] = design(o[0]) + local[o[0]][o[1]]
            else:
                design_origin[b] = pair(o)
        return design_origin[b]

    def place(b):                     # exact origin: a pin hangs on the parent's moving point
        if b not in origin:
            body = d.bodies[b]
            R = rotation(pitch[b])
            if body.pinned_to is not None:
                parent, pt = body.pinned_to
                place(parent)
                origin[b] = origin[parent] + rotation(pitch[parent]) * local[parent][pt]
            else:
                c = body.coordinates
                shift = sp.Matrix([q[c["x"]] if "x" in c else 0, q[c["z"]] if "z" in c else 0])
                cg0 = design(b) + cg_local[b]
                origin[b] = cg0 + shift - R * cg_local[b]
        return origin[b]

    cg, points = {}, {}
    for b in d.bodies:
        R = rotation(pitch[b])
        o = place(b)
        cg[b] = o + R * cg_local[b]
        points[b] = {p: o + R * r for p, r in local[b].items()}

    def at(b, p):
        return cg[b] if p is None else points[b][p]

    zero = {s: 0 for s in q.values()}
    elements, laws = {}, {}
    for name, e in d.elements.items():
        unit = direction(ev(e.angle))
        if e.frame is not None:
            unit = rotation(pitch[e.frame]) * unit
        gap = at(*e.points[0]) - at(*e.points[1])
        stroke = (unit.T * gap)[0]
        elements[name] = stroke - stroke.xreplace(zero)
        laws[name] = (ev(e.k), ev(e.c), ev(e.b))
    inputs = tuple(sp.Symbol(t.input) for t in d.tyres.values())
    tyres = {}
    for (name, t), u in zip(d.tyres.items(), inputs):
        z = at(*t.point)[1]
        tyres[name] = z - z.xreplace(zero) - u
        laws[name] = (ev(t.k), ev(t.c), ev(t.b))
    nets = {name: e.network for entries in (d.elements, d.tyres)
            for name, e in entries.items() if e.network is not None}
    return ExactKinematics(
        d.name, tuple(q[n] for n in d.dofs), inputs, symbols, values, cg, pitch,
        {b: ev(body.mass) for b, body in d.bodies.items()},
        {b: ev(body.pitch_inertia) for b, body in d.bodies.items()}, points, elements, tyres,
        laws, nets)
