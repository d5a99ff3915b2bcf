"""Reading a vehicle description file: TOML text to a checked
:class:`~ridecomfort.vehicles.description.Description`.

The format is documented in :mod:`ridecomfort.vehicles.description`; this module checks a file
table by table (parameters and their dependency cycles, bodies, joints, elements and their
networks, tyres, outputs, metrics, vector sums) and refuses a mistake in one line naming the
file, the table and the key (:class:`~ridecomfort.vehicles.description.VehicleFileError`).
"""
from __future__ import annotations

import math
from pathlib import Path

from ..errors import RideComfortError
from ..inputs import parse_toml, read_text_capped
from ..metrics import explicit_band
from ..parameters import KINDS
from .description import (_BANDS, _COORDINATES, _OUTPUT_KINDS, _RIGID_MODES, DIRECTIONS, FORMAT,
                          UNITS, Body, Description, Element, Joint, MetricEntry, OutputEntry,
                          ParameterEntry, TermEntry, Tyre, VectorSumEntry, VehicleFileError)
from .expressions import CONSTANTS, Expression, ExpressionError, parse

__all__ = ["read_description", "parse_description"]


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

    def entries(self, table: dict, section: str):
        """(name, entry, where) of each sub-table of ``[section]``; an entry that is not a table
        is an error naming it."""
        for name, entry in table.items():
            where = f"{section}.{name}"
            if not isinstance(entry, dict):
                self.fail(where, "", "must be a table")
            yield name, entry, where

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
    for name, entry, where in r.entries(table, "bodies"):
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
    for name, entry, where in r.entries(table, "joints"):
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
    for name, entry, where in r.entries(table, "elements"):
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
    for i, (name, entry, where) in enumerate(r.entries(table, "tyres"), start=1):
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
    for name, entry, where in r.entries(table, "outputs"):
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
    for name, entry, where in r.entries(table, "metrics"):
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
    for name, entry, where in r.entries(table, "vector_sums"):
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
