"""From a vehicle description to numbers: parameter values, geometry and the linear model.

:class:`Vehicle` wraps a checked :class:`~ridecomfort.vehicles.description.Description`:

* :meth:`Vehicle.values` -- every parameter's value, the derived ones evaluated from their
  expressions (arrays broadcast: a sweep's batch flows through derived parameters);
* :meth:`Vehicle.geometry` -- the design position: each body's origin, centre of gravity and
  points in the vehicle frame [m] (x forward, z up), element directions [deg];
* :meth:`Vehicle.model` -- the :class:`~ridecomfort.model.LinearModel` (M, C, K, Kf).

The kinematics are derived from the geometry, not typed (thesis eq. 12-30 generalised): a body's
pitch theta is nose-down positive, so a point at ``r = (l, h)`` from the body's reference point
moves by ``(u_x + h theta, u_z - l theta)`` (the thesis code's convention, Appendix 2). A free
body's reference point is its centre of gravity, whose displacement is its coordinates; a pinned
body's is the pin, which moves with the parent's point. An element's coordinate is
``d = e . (u_1 - u_0)``, with ``e = (cos a, sin a)``; in a body's frame, e turns with the body,
adding ``theta_f (e_z r_x - e_x r_z)`` for the points' design separation r = p_1 - p_0.
"""
from __future__ import annotations

import ast

from dataclasses import dataclass
from functools import partial
from typing import Mapping

import numpy as np

from ..errors import ParameterError, UnstableModelError
from ..model import (InertiaTerm, LinearModel, MetricSpec, NetworkTerm, Output, RoadInput, Strut,
                     VectorSum)
from ..parameters import ParameterSet, ParameterSpec, validate_value
from .description import Description, VehicleFileError
from .expressions import NUMPY, ExpressionError

__all__ = ["Vehicle", "Geometry", "direction_vector", "metric_unit"]

_COORDS = ("x", "z", "pitch")


def direction_vector(angle_deg) -> tuple:
    """(e_x, e_z) of a direction ``angle_deg`` [deg] from fore-aft towards up; exact for the
    axis directions (cos 90 deg is 6e-17 in floating point, which would couple x into a
    vertical strut).

    Parameters
    ----------
    angle_deg : float
        Direction [deg] from fore-aft towards up.
    """
    if np.ndim(angle_deg) == 0:
        a = float(angle_deg) % 360.0
        exact = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0), 180.0: (-1.0, 0.0), 270.0: (0.0, -1.0)}
        if a in exact:
            return exact[a]
    rad = np.radians(angle_deg)
    return (np.cos(rad), np.sin(rad))


def metric_unit(output_unit: str, derivative: int) -> str:
    """Unit of the ``derivative``-th time derivative of an output in ``output_unit``.

    Parameters
    ----------
    output_unit : str
        The output's unit, e.g. ``"m"``.
    derivative : int
        Order of the time derivative.
    """
    return output_unit if derivative == 0 else f"{output_unit}/s" + ("^2" if derivative == 2 else "")


@dataclass(frozen=True)
class Geometry:
    """The design position [m]: per body its origin and centre of gravity in the vehicle frame,
    and its points in the body frame (offsets from the origin); element directions [deg].

    Attributes
    ----------
    origin : Mapping of str to (float, float)
        Body name to its origin in the vehicle frame [m].
    cg : Mapping of str to (float, float)
        Body name to its centre of gravity in the vehicle frame [m].
    cg_local : Mapping of str to (float, float)
        Body name to its centre of gravity in the body frame [m].
    points : Mapping of str to Mapping of str to (float, float)
        Body name to its points in the body frame, from the origin [m].
    mass : Mapping of str to float or array_like
        Body name to its mass [kg].
    pitch_inertia : Mapping of str to float or array_like
        Body name to its pitch inertia [kg m^2].
    angles : Mapping of str to float
        Element and tyre name to its direction [deg from fore-aft towards up].
    """

    origin: Mapping[str, tuple]
    cg: Mapping[str, tuple]            # centre of gravity, vehicle frame
    cg_local: Mapping[str, tuple]      # centre of gravity, body frame
    points: Mapping[str, Mapping[str, tuple]]   # body frame, from the origin
    mass: Mapping[str, object]
    pitch_inertia: Mapping[str, object]
    angles: Mapping[str, object]       # element and tyre name -> direction [deg]

    def point(self, body: str, point: str | None) -> tuple:
        """A point's design position in the vehicle frame [m] (``None``: the centre of gravity).

        Parameters
        ----------
        body : str
            Body name.
        point : str or None
            Point name on the body (None: its centre of gravity).
        """
        if point is None:
            return self.cg[body]
        o, p = self.origin[body], self.points[body][point]
        return (o[0] + p[0], o[1] + p[1])

    def local(self, body: str, point: str | None) -> tuple:
        """A point's position in the body frame, from the origin [m].

        Parameters
        ----------
        body : str
            Body name.
        point : str or None
            Point name on the body (None: its centre of gravity).
        """
        return self.cg_local[body] if point is None else self.points[body][point]


class Vehicle:
    """A vehicle built from a description file: its parameters, geometry and linear model.

    Parameters
    ----------
    description : Description
        A parsed vehicle file (:func:`ridecomfort.vehicles.load` gives one by name or path).
    """

    def __init__(self, description: Description):
        self.description = description
        self.name = description.name
        self.specs: dict[str, ParameterSpec] = description.specs()
        self._check_defaults()

    def __repr__(self) -> str:
        return f"Vehicle({self.name!r}, {len(self.description.dofs)} DOFs)"

    # --------------------------------------------------------------------------- parameters
    @property
    def dofs(self) -> tuple:
        """The body coordinates (a model adds its network elements' internal nodes)."""
        return self.description.dofs

    def with_parameters(self, specs: Mapping[str, ParameterSpec]) -> "Vehicle":
        """The same vehicle with more independent parameters, e.g. the centring springs a
        network element needs that the description does not have (:meth:`with_networks` may
        then name them).

        Parameters
        ----------
        specs : Mapping of str to ParameterSpec
            Name to its spec (default value [SI], unit, kind, description); a name the vehicle
            already has is refused.
        """
        from dataclasses import replace as _replace

        from ..errors import RideComfortError
        from .description import ParameterEntry
        d = self.description
        taken = sorted(set(specs) & set(d.parameters))
        if taken:
            raise RideComfortError(f"vehicle {self.name} already has a parameter {taken[0]!r}; "
                                   "an added parameter needs a new name")
        added = {n: ParameterEntry(n, float(validate_value(sp, sp.default)), None, sp.unit,
                                   sp.kind, sp.description) for n, sp in specs.items()}
        return Vehicle(_replace(d, parameters={**d.parameters, **added}))

    def with_networks(self, networks: Mapping[str, object]) -> "Vehicle":
        """The same vehicle with some elements or tyres replaced by networks.

        Parameters
        ----------
        networks : Mapping of str to str or network
            Element or tyre name to its network (text such as ``"parallel(spring(k_s),
            series(damper(c_s), inerter(b_s)))"`` or a :mod:`ridecomfort.networks` object);
            values are numbers [SI] or expressions of the vehicle's parameters.
        """
        from dataclasses import replace as _replace

        from .. import networks as _networks
        from ..errors import RideComfortError
        from ..parameters import suggest
        d = self.description
        elements, tyres = dict(d.elements), dict(d.tyres)
        for name, net in networks.items():
            table = elements if name in elements else tyres if name in tyres else None
            if table is None:
                known = [*elements, *tyres]
                raise RideComfortError(f"vehicle {self.name} has no element or tyre {name!r}"
                                       f"{suggest(str(name), known)}; it has "
                                       f"{', '.join(known)}")
            try:
                parsed = _networks.parse_network(net)
            except RideComfortError as exc:
                raise RideComfortError(f"network of {name}: {exc}") from None
            unknown = sorted(_networks.parameter_names(parsed) - set(d.parameters))
            if unknown:
                raise RideComfortError(
                    f"network of {name}: unknown parameter {unknown[0]!r}"
                    f"{suggest(unknown[0], d.parameters)}; use numbers [SI] or the vehicle's "
                    "parameters (ridecomfort parameters --vehicle ... lists them)")
            from .expressions import parse as _parse
            zero = _parse(0.0)
            table[name] = _replace(table[name], k=zero, c=zero, b=zero, network=parsed)
        return Vehicle(_replace(d, elements=elements, tyres=tyres))

    def parameters(self, **overrides) -> ParameterSet:
        """The independent parameters with validated overrides [SI]; derived ones are
        computed, so setting one is an error naming its expression.

        Parameters
        ----------
        **overrides : float or array_like
            Independent parameter name to its value [SI unit of the parameter]; arrays make a batch.
        """
        for name in overrides:
            entry = self.description.parameters.get(name)
            if entry is not None and entry.derived:
                raise ParameterError(f"{name} is derived ({name} = {entry.expression.text}); "
                                     "set the parameters it is made of")
        return ParameterSet(self.specs, overrides)

    def values(self, params: Mapping[str, object] | None = None) -> dict:
        """Every parameter's value [SI], derived ones evaluated in dependency order and checked
        against their kind (a derived mass must be > 0).

        Parameters
        ----------
        params : Mapping of str to float or array_like, optional
            Parameter values [SI unit of each] (default: the file's).
        """
        values = dict(params if params is not None else self.parameters())
        entries = self.description.parameters
        pending = [n for n, e in entries.items() if e.derived]
        while pending:
            ready = [n for n in pending if entries[n].expression.names <= values.keys()]
            for name in ready:
                entry = entries[name]
                where = f"[parameters.{name}] expression"
                value = self._evaluate(entry.expression, values, where)
                spec = ParameterSpec(name, float("nan"), entry.unit, entry.kind, entry.description)
                try:
                    values[name] = validate_value(spec, value)
                except ParameterError as exc:
                    made_of = ", ".join(sorted(entry.expression.names))
                    raise self._error(where, f"{name} = {entry.expression.text}: {exc}; check "
                                             f"the parameters it is made of ({made_of})") from None
                pending.remove(name)
            if not ready:      # pragma: no cover - cycles are refused when the file is read
                raise self._error("[parameters]", "derived parameters refer to each other")
        return values

    def _error(self, where: str, message: str) -> VehicleFileError:
        return VehicleFileError(f"vehicle file {self.description.source}: {where}: {message}")

    def _evaluate(self, expr, values, where: str):
        if not expr.names and isinstance(expr.tree, ast.Constant):
            return float(expr.tree.value)        # a number (finite: checked when parsed)
        try:
            value = expr.evaluate(values, NUMPY)
        except ExpressionError as exc:
            raise self._error(where, f"{exc} in {expr.text!r}") from None
        except OverflowError:           # float ** float beyond 1.8e308 raises, numpy warns
            raise self._error(where, f"{expr.text!r} is too large (overflow)") from None
        if not np.all(np.isfinite(value)):
            raise self._error(where, f"{expr.text!r} is not finite")
        return value

    # ----------------------------------------------------------------------------- geometry
    def geometry(self, params: Mapping[str, object] | None = None, values=None) -> Geometry:
        """The design position for ``params`` (:meth:`values` if not given) [m].

        Parameters
        ----------
        params : Mapping of str to float or array_like, optional
            Parameter values [SI unit of each] (default: the file's).
        values : dict, optional
            Every parameter's value [SI], from :meth:`values`.
        """
        v = values if values is not None else self.values(params)
        d = self.description
        origin, cg, cg_local, points, mass, inertia = {}, {}, {}, {}, {}, {}
        for name, body in d.bodies.items():
            where = f"[bodies.{name}]"
            points[name] = {p: self._pair(xy, v, f"{where}.points {p}")
                            for p, xy in body.points.items()}

        def place(name):                 # origins may sit on bodies declared later
            if name not in origin:
                body = d.bodies[name]
                if isinstance(body.origin[0], str):             # ("body", "point")
                    parent, point = body.origin
                    po, pp = place(parent), points[parent][point]
                    origin[name] = (po[0] + pp[0], po[1] + pp[1])
                else:
                    origin[name] = self._pair(body.origin, v, f"[bodies.{name}] origin")
            return origin[name]

        for name, body in d.bodies.items():
            where = f"[bodies.{name}]"
            place(name)
            cg_local[name] = self._pair(body.cg, v, f"{where} cg")
            cg[name] = (origin[name][0] + cg_local[name][0], origin[name][1] + cg_local[name][1])
            mass[name] = self._evaluate(body.mass, v, f"{where} mass")
            inertia[name] = self._evaluate(body.pitch_inertia, v, f"{where} pitch_inertia")
        angles = {n: self._evaluate(e.angle, v, f"[elements.{n}] direction")
                  for n, e in d.elements.items()}
        angles.update({n: 90.0 for n in d.tyres})
        return Geometry(origin, cg, cg_local, points, mass, inertia, angles)

    def _pair(self, pair, values, where: str) -> tuple:
        return tuple(self._evaluate(e, values, where) for e in pair)

    # --------------------------------------------------------------------- linear kinematics
    def _motions(self, geo: Geometry) -> dict:
        """Per body: (reference point in the body frame, (u_x form, u_z form), theta form)."""
        out: dict = {}
        bodies = self.description.bodies

        def motion(name):                # a pinned body follows its parent (any order)
            if name not in out:
                body = bodies[name]
                theta = {body.coordinates["pitch"]: 1.0} if "pitch" in body.coordinates else {}
                if body.pinned_to is not None:
                    parent, point = body.pinned_to
                    motion(parent)
                    out[name] = ((0.0, 0.0), self.point_motion(out, geo, parent, point), theta)
                else:
                    ux = {body.coordinates["x"]: 1.0} if "x" in body.coordinates else {}
                    uz = {body.coordinates["z"]: 1.0} if "z" in body.coordinates else {}
                    out[name] = (geo.cg_local[name], (ux, uz), theta)
            return out[name]

        for name in bodies:
            motion(name)
        return {name: out[name] for name in bodies}

    @staticmethod
    def point_motion(motions: dict, geo: Geometry, body: str, point: str | None) -> tuple:
        """(x form, z form): a point's displacement as linear forms in the DOFs [m per unit].

        Parameters
        ----------
        motions : dict
            Body name to (reference point [m], (x form, z form), pitch form) of its motion.
        geo : Geometry
            The design position.
        body : str
            Body name.
        point : str or None
            Point name on the body (None: its centre of gravity).
        """
        ref, (ux, uz), theta = motions[body]
        local = geo.local(body, point)
        r = (local[0] - ref[0], local[1] - ref[1])
        x = _add(ux, _scale(theta, r[1]))
        z = _add(uz, _scale(theta, -r[0]))
        return x, z

    def _relative(self, motions, geo, p1, p0, angle, frame) -> dict:
        """d = e . (u_1 - u_0) (+ the frame's rotation of e) as a linear form."""
        ex, ez = direction_vector(angle)
        x1, z1 = self.point_motion(motions, geo, *p1)
        x0, z0 = self.point_motion(motions, geo, *p0)
        d = _add(_add(_scale(x1, ex), _scale(x0, -ex)), _add(_scale(z1, ez), _scale(z0, -ez)))
        if frame is not None:
            a, b = geo.point(*p1), geo.point(*p0)
            rx, rz = a[0] - b[0], a[1] - b[1]
            d = _add(d, _scale(motions[frame][2], ez * rx - ex * rz))
        return d

    # --------------------------------------------------------------------------- the model
    def model(self, params: ParameterSet | None = None, *, gravity: float = 0.0,
              **overrides) -> LinearModel:
        """The linear model for ``params`` (defaults) with ``overrides`` [SI].

        Parameters
        ----------
        params : ParameterSet, optional
            Independent parameter values (:meth:`parameters`); arrays give a batch.
        gravity : float
            Acceleration of gravity [m/s^2] whose geometric stiffness is added
            (:func:`ridecomfort.gravity.with_gravity`); 0 (default) leaves it out.
        **overrides
            Parameter values by name [SI units of each parameter].

        Returns
        -------
        LinearModel
        """
        p = params if params is not None else self.parameters()
        if overrides:
            p = p.with_values(**overrides)
        model = self._linear(p)
        if gravity:
            from ..gravity import with_gravity
            return with_gravity(model, gravity, self)
        return model

    def _linear(self, p: ParameterSet) -> LinearModel:
        d = self.description
        values = self.values(p)
        geo = self.geometry(values=values)
        motions = self._motions(geo)
        inertias = []
        for name, body in d.bodies.items():
            ref_cg = self.point_motion(motions, geo, name, None)
            for label, form in (("fore-aft", ref_cg[0]), ("vertical", ref_cg[1])):
                if form:
                    inertias.append(InertiaTerm(f"{name} {label}", geo.mass[name], form))
            if motions[name][2]:
                inertias.append(InertiaTerm(f"{name} pitch", geo.pitch_inertia[name],
                                            motions[name][2]))
        struts, forms, networks = [], {}, []
        for table, entries in (("elements", d.elements), ("tyres", d.tyres)):
            for name, e in entries.items():
                if table == "elements":
                    forms[name] = (self._relative(motions, geo, *e.points, geo.angles[name],
                                                  e.frame), {})
                else:
                    forms[name] = (self.point_motion(motions, geo, *e.point)[1], {e.input: -1.0})
                if e.network is None:
                    struts.append(Strut(name, forms[name][0], *self._law(e, values, table),
                                        road=forms[name][1]))
                else:
                    term = self._network(name, e.network, *forms[name], values, table)
                    networks.append(term)
                    struts.extend(term.struts())
        outputs = tuple(self._output(o, motions, geo, forms, values) for o in d.outputs.values())
        units = {o.name: o.unit for o in outputs}
        metrics = tuple(self._metric(m, units, values) for m in d.metrics.values())
        metric_units = {m.name: m.unit for m in metrics}
        sums = tuple(self._vector_sum(s, metric_units) for s in d.vector_sums.values())
        roads = tuple(RoadInput(t.input, self._position(n, t, values, geo))
                      for n, t in d.tyres.items())
        dofs = self.dofs + tuple(n for t in networks for n in t.nodes)
        return LinearModel(d.name, dofs, tuple(inertias), tuple(struts), outputs, roads,
                           metrics, sums, params=p, networks=tuple(networks),
                           builder=partial(_rebuild, self))

    def _network(self, name, network, dofs, road, values, table: str) -> NetworkTerm:
        """A network element: its internal nodes become DOFs ``"NAME: node i"`` and its links
        struts (:class:`~ridecomfort.model.NetworkTerm`), values evaluated for the batch."""
        from .. import networks
        from ..errors import RideComfortError
        where = f"[{table}.{name}] network"
        try:
            real = networks.realise(network)
            links = tuple((st.nodes, *st.coefficients(values)) for st in real.struts)
        except RideComfortError as exc:
            raise self._error(where, str(exc)) from None
        nodes = tuple(f"{name}: node {n.index}" for n in real.internal)
        clash = set(nodes) & set(self.dofs)
        if clash:
            raise self._error(where, f"coordinate name {sorted(clash)[0]!r} is taken by a "
                                     "body coordinate; rename it")
        return NetworkTerm(name, dict(dofs), dict(road), nodes, links, str(network))

    def _position(self, name: str, tyre, values, geo) -> float:
        """A tyre's road position [m]: one number even in a batch (the engines take one set of
        road delays per model). Omitted in the file: how far the tyre's point lies behind the
        first tyre's in the design position (x forward, so x_first - x_tyre)."""
        where = f"[tyres.{name}] position"
        if tyre.position is None:
            first = next(iter(self.description.tyres.values()))
            position = np.asarray(geo.point(*first.point)[0] - geo.point(*tyre.point)[0],
                                  dtype=float)
            text = f"the design distance behind the first tyre ({first.name})"
        else:
            position = np.asarray(self._evaluate(tyre.position, values, where), dtype=float)
            text = repr(tyre.position.text)
        if position.ndim and np.any(position != position.flat[0]):
            raise self._error(where, f"{text} varies over the batch (a road delay must be one "
                                     "number): evaluate each of its values separately, or give "
                                     "position as a number")
        if np.any(position < 0):
            first = next(iter(self.description.tyres))
            raise self._error(where, f"{float(np.min(position)):.6g} m is ahead of the first tyre "
                                     f"({first}): positions are >= 0 m behind it; declare the "
                                     "front tyre first")
        return float(position.flat[0]) if position.ndim else float(position)

    def _law(self, entry, values, table: str) -> tuple:
        return tuple(self._evaluate(getattr(entry, k), values, f"[{table}.{entry.name}] {k}")
                     for k in ("k", "c", "b"))

    def _output(self, o, motions, geo, forms, values) -> Output:
        where = f"[outputs.{o.name}]"
        if o.kind == "position":
            x, z = self.point_motion(motions, geo, *o.target)
            ex, ez = direction_vector(self._evaluate(o.angle, values, f"{where} direction"))
            return Output(o.name, _add(_scale(x, ex), _scale(z, ez)), o.description)
        if o.kind == "pitch":
            theta = motions[o.target][2]
            if not theta:
                raise self._error(f"{where} pitch", f"body {o.target!r} has no pitch coordinate")
            return Output(o.name, dict(theta), o.description, unit="rad", kind="angle")
        if o.kind == "between":
            angle = self._evaluate(o.angle, values, f"{where} direction")
            form = self._relative(motions, geo, *o.target, angle, o.frame)
            return Output(o.name, form, o.description, kind="deflection")
        dofs, road = forms[o.target]
        if o.kind == "deflection":
            return Output(o.name, dict(dofs), o.description, kind="deflection", road=dict(road))
        return Output(o.name, dict(dofs), o.description, unit="N", kind="force",
                      road=dict(road), element=o.target)

    def _metric(self, m, units, values) -> MetricSpec:
        terms = []
        for t in m.terms:
            factor = self._evaluate(t.factor, values, f"[metrics.{m.name}] terms")
            if np.ndim(factor):
                raise self._error(f"[metrics.{m.name}] terms",
                                  "a term's factor must not vary over a batch")
            terms.append((t.output, t.derivative, float(factor)))
        return MetricSpec(m.name, m.output, m.derivative, m.weighting, m.band,
                          metric_unit(units[m.output], m.derivative), m.description, tuple(terms))

    def _vector_sum(self, s, metric_units) -> VectorSum:
        units = {metric_units[m] for m in s.factors}
        if len(units) != 1:
            raise self._error(f"[vector_sums.{s.name}] factors",
                              f"the metrics have different units ({', '.join(sorted(units))})")
        return VectorSum(s.name, dict(s.factors), units.pop(), s.description)

    # ------------------------------------------------------------------------------ gravity
    def gravity_load(self, params, g: float) -> np.ndarray:
        """Generalised static loads of the weights [N, N m], shape batch + (n_dofs,):
        ``Q_r = -g sum_b m_b dz_b/dq_r`` with z_b a centre of gravity's height (first-order
        kinematics; inerters carry no weight).

        Parameters
        ----------
        params : Mapping of str to float or array_like
            Parameter values [SI unit of each].
        g : float
            Acceleration of gravity [m/s^2].
        """
        values = self.values(params)
        geo = self.geometry(values=values)
        motions = self._motions(geo)
        Q = {c: np.zeros(()) for c in self.dofs}
        for name in self.description.bodies:
            _, z = self.point_motion(motions, geo, name, None)
            m = np.asarray(geo.mass[name], dtype=float)
            for dof, coef in z.items():
                Q[dof] = Q[dof] - m * g * coef
        shape = np.broadcast_shapes(*(np.shape(v) for v in Q.values()))
        return np.stack([np.broadcast_to(Q[c], shape) for c in self.dofs], axis=-1)

    # ------------------------------------------------------------------------------- checks
    def _check_defaults(self) -> None:
        """Build the default model once: a singular mass matrix or an undeclared free motion is
        a mistake in the file, reported with what to fix."""
        model = self._linear(self.parameters())
        mats = model.matrices()
        names = self.dofs
        n = len(names)
        diag = np.diagonal(mats.M)[:n]
        for i, value in enumerate(diag):
            if not value > 0:
                self._refuse_negative(model, "b", f"coordinate {names[i]} has no inertia")
                body = next(b for b, e in self.description.bodies.items()
                            if names[i] in e.coordinates.values())
                coord = next(c for c, n in self.description.bodies[body].coordinates.items()
                             if n == names[i])
                what = "pitch_inertia" if coord == "pitch" else "mass"
                raise self._error(f"[bodies.{body}] {what}",
                                  f"coordinate {names[i]} ({coord}) has inertia {value:g} "
                                  f"[{'kg m^2' if coord == 'pitch' else 'kg'}]: give the body a "
                                  f"{what.replace('_', ' ')} > 0 or remove the coordinate")
        try:
            np.linalg.cholesky(mats.M[:n, :n])
        except np.linalg.LinAlgError:
            self._refuse_negative(model, "b", "the mass matrix is not positive definite")
            raise self._error("[bodies]", "the mass matrix is singular: two coordinates move the "
                                          "same mass; remove one") from None
        w, V = np.linalg.eigh(mats.K)
        scale = max(float(np.max(np.abs(w))), 1e-300)
        null = V[:, np.abs(w) <= 1e-9 * scale]
        # free motions of the bodies: the null space of K seen on the body coordinates (a
        # network's internal node without a spring, e.g. the series inerter's midpoint, is a
        # free motion of that node alone, not of the vehicle)
        U, sv, _ = np.linalg.svd(null[:n], full_matrices=False)
        free = [U[:, i] for i in range(len(sv)) if sv[i] > 1e-6]
        declared = len(self.description.rigid_body_modes)
        if len(free) > declared:
            vec = free[declared] if declared < len(free) else free[0]
            top = [names[j] for j in np.argsort(-np.abs(vec))[:3] if abs(vec[j]) > 1e-6]
            raise self._error("[vehicle] rigid_body_modes",
                              f"the vehicle has {len(free)} free motion(s) without stiffness "
                              f"(mainly {', '.join(top)}) but declares {declared}: connect the "
                              "body with an element or declare the motion, e.g. "
                              "rigid_body_modes = [\"fore-aft\"]")
        if len(free) == 1 and declared == 1:          # one free motion: is it the declared one?
            kind = {n: c for b in self.description.bodies.values()
                    for c, n in b.coordinates.items()}
            share = {c: sum(float(free[0][j]) ** 2 for j, n in enumerate(names) if kind[n] == c)
                     for c in _COORDS}
            pure = next((c for c, v in share.items() if v > 0.999), None)
            motion = {"x": "fore-aft", "z": "vertical", "pitch": "pitch"}.get(pure)
            if motion and motion not in self.description.rigid_body_modes:
                raise self._error("[vehicle] rigid_body_modes",
                                  f"declares {list(self.description.rigid_body_modes)} but the "
                                  f"free motion is {motion} (mainly "
                                  f"{names[int(np.argmax(np.abs(free[0])))]}): write "
                                  f"rigid_body_modes = [\"{motion}\"]")
        if np.any(np.linalg.eigvalsh(mats.K) < -1e-9 * scale):
            self._refuse_negative(model, "k", "the stiffness matrix is not positive semidefinite")
            raise UnstableModelError(f"vehicle {self.name}: the stiffness matrix is not positive "
                                     "semidefinite at the default parameters")


    def _refuse_negative(self, model: LinearModel, law: str, what: str) -> None:
        """Name the first element or tyre whose ``law`` ("k" or "b") is negative at the
        defaults, the likely cause of ``what`` (a negative stiffness alone may be meant: a
        quasi-zero-stiffness isolator's K stays semidefinite, and is not refused)."""
        for strut in model.struts:
            value = getattr(strut, law)
            if value < 0:
                table = "tyres" if strut.name in self.description.tyres else "elements"
                raise self._error(f"[{table}.{strut.name}] {law}",
                                  f"is {value:g} at the default parameters, so {what}; make it "
                                  ">= 0")


def _rebuild(vehicle: Vehicle, params: ParameterSet) -> LinearModel:
    return vehicle._linear(params)


def _scale(form: dict, factor) -> dict:
    if np.ndim(factor) == 0 and float(factor) == 0.0:
        return {}
    return {k: v * factor for k, v in form.items()}


def _add(a: dict, b: dict) -> dict:
    out = dict(a)
    for k, v in b.items():
        out[k] = out[k] + v if k in out else v
    for k in [k for k, v in out.items() if np.ndim(v) == 0 and float(v) == 0.0]:
        del out[k]
    return out
