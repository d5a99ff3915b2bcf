"""The twin's outputs read exactly from its coordinates: placements of bodies and points with
finite rotations, every element's exact coordinate d = e_f . (p_1 - p_0) - d_ref, the vehicle's
outputs (positions, pitch angles, deflections, relative displacements) and element forces
k d + c d' + b d'' with the rates by central differences (a network element's: its links' at
its terminal, from its internal nodes' coordinates); tyre loads.
"""
from __future__ import annotations

import numpy as np

from .twin import Twin

__all__ = ["sampled_derivative", "element_force", "network_force", "output_angle"]


def _coordinates_from(twin: Twin, Q: np.ndarray) -> dict:
    """The description's coordinates from rows of ODE2 coordinates (shape (nt, n) or (n,))."""
    S = twin.selection()
    return dict(zip(twin.dofs, (np.atleast_2d(Q) @ S.T).T))


class _Placement:
    """Exact positions of bodies and points from rows of ODE2 coordinates (vehicle frame)."""

    def __init__(self, twin: Twin, Q: np.ndarray):
        Q = np.atleast_2d(Q)
        self.twin, self.geo, self.pose = twin, twin.geometry, {}
        for body in twin.nodes:
            i = twin.ode2_index(body, 0)
            cg = np.asarray(self.geo.cg[body], dtype=float)
            self.pose[body] = (Q[:, i] + cg[0], Q[:, i + 1] + cg[1], Q[:, i + 2])

    def point(self, body: str, point) -> tuple:
        """(X, Z) [m] of a body's point (None: its centre of gravity)."""
        x, z, phi = self.pose[body]
        pt, cg = self.geo.local(body, point), self.geo.cg_local[body]
        lx, lz = float(pt[0] - cg[0]), float(pt[1] - cg[1])
        return x + np.cos(phi) * lx - np.sin(phi) * lz, z + np.sin(phi) * lx + np.cos(phi) * lz

    def along(self, angle: float, frame, vector) -> np.ndarray:
        """e_f . vector, e at ``angle`` [deg] in the vehicle frame or turning with ``frame``."""
        from ..vehicles.builder import direction_vector

        ex, ez = (float(v) for v in direction_vector(angle))
        if frame is not None:
            phi = self.pose[frame][2]
            ex, ez = np.cos(phi) * ex - np.sin(phi) * ez, np.sin(phi) * ex + np.cos(phi) * ez
        return ex * vector[0] + ez * vector[1]

    def relative(self, p1, p0, angle, frame) -> np.ndarray:
        """e_f . (p_1 - p_0) now minus its design value [m]."""
        a, b = self.point(*p1), self.point(*p0)
        a0, b0 = self.geo.point(*p1), self.geo.point(*p0)
        now = self.along(angle, frame, (a[0] - b[0], a[1] - b[1]))
        from ..vehicles.builder import direction_vector

        ex, ez = (float(v) for v in direction_vector(angle))
        return now - (ex * float(a0[0] - b0[0]) + ez * float(a0[1] - b0[1]))


def _element_coordinates(twin: Twin, Q: np.ndarray, u: np.ndarray) -> dict:
    """Exact coordinate d [m] of every element and tyre (tyres: point height - design - u)."""
    place = _Placement(twin, Q)
    d = twin.vehicle.description
    out = {}
    for el in twin.elements:
        if el.tyre_input is not None:
            (body, point), = el.points
            out[el.name] = (place.point(body, point)[1] - float(twin.geometry.point(body, point)[1])
                            - np.atleast_2d(u)[:, el.tyre_input])
        else:
            frame = el.frame if (el.frame is not None and
                                 "pitch" in d.bodies[el.frame].coordinates) else None
            out[el.name] = place.relative(*el.points, el.angle, frame)
    return out


def sampled_derivative(y, fs: float, order: int) -> np.ndarray:
    """The ``order``-th time derivative (0, 1 or 2) of a signal sampled at ``fs`` [Hz], by central
    differences (exact to (2 pi f / fs)^2 / 6 for the first, / 12 for the second: 0.05 % at
    10 Hz and 1000 Hz sampling; the end samples repeat their neighbours).

    Parameters
    ----------
    y : array_like
        Samples [any unit, e.g. m].
    fs : float
        Sample rate [Hz].
    order : int
        Derivative order, 0, 1 or 2.
    """
    y = np.asarray(y, dtype=float)
    if order == 0 or y.size < 3:
        return y if order == 0 else np.zeros_like(y)
    out = np.empty_like(y)
    if order == 1:
        out[1:-1] = (y[2:] - y[:-2]) * (fs / 2.0)
    else:
        out[1:-1] = (y[2:] - 2.0 * y[1:-1] + y[:-2]) * fs**2
    out[0], out[-1] = out[1], out[-2]
    return out


def element_force(k: float, c: float, b: float, d, fs: float) -> np.ndarray:
    """Force k d + c d' + b d'' [N] of an element (k [N/m], c [N s/m], b [kg]) from its sampled
    coordinate ``d`` [m] at ``fs`` [Hz], the rates by :func:`sampled_derivative`.

    Parameters
    ----------
    k : float
        Stiffness [N/m].
    c : float
        Damping [N s/m].
    b : float
        Inertance [kg].
    d : array_like
        The element's sampled coordinate [m].
    fs : float
        Sample rate [Hz].
    """
    return (k * np.asarray(d, dtype=float) + c * sampled_derivative(d, fs, 1)
            + b * sampled_derivative(d, fs, 2))


def network_force(network, d, nodes: dict, fs: float) -> np.ndarray:
    """Force [N] of a network element: the sum of its links' forces k x + c x' + b x'' at its
    terminal node 0 (x = x_i - x_j of link (i, j); a link written (i, 0) counts with its sign
    turned), the rates by :func:`sampled_derivative`, as
    :func:`ridecomfort.gravity.static_strut_forces` sums the static ones.

    Parameters
    ----------
    network : NetworkTerm
        The element's network (:class:`ridecomfort.model.NetworkTerm`).
    d : array_like
        Its sampled coordinate d = x_0 [m].
    nodes : dict of str to array_like
        Each internal node's sampled displacement x_n [m], by its DOF name (``network.nodes``).
    fs : float
        Sample rate [Hz].
    """
    d = np.asarray(d, dtype=float)
    x = {0: d, 1: np.zeros_like(d)}
    x.update({n: np.asarray(nodes[dof], dtype=float)
              for n, dof in enumerate(network.nodes, start=2)})
    total = np.zeros_like(d)
    for (i, j), k, c, b in network.links:
        if 0 in (i, j):
            total = total + (1.0 if i == 0 else -1.0) * element_force(
                float(k), float(c), float(b), x[i] - x[j], fs)
    return total


def _network_nodes(twin: Twin, el, Q: np.ndarray) -> dict:
    """Internal-node displacements x_n [m] of network element ``el`` from rows of ODE2
    coordinates (the twin's node coordinate is sign * x_n, as its marker's is sign * d)."""
    Q = np.atleast_2d(Q)
    return {dof: el.sign * Q[:, twin.ode2_index(dof, 0)] for dof in el.network.nodes}


def output_angle(output, values) -> float:
    """Direction [deg from fore-aft towards up] of a position or relative-displacement output
    (a :class:`~ridecomfort.vehicles.description.OutputEntry`) at parameter ``values`` [SI].

    Parameters
    ----------
    output : OutputEntry
        A position or relative-displacement output of the description.
    values : Mapping of str to float
        Parameter values [SI unit of each].
    """
    return float(output.angle.evaluate(values))


def _outputs_from(twin: Twin, Q: np.ndarray, u: np.ndarray) -> tuple[dict, dict]:
    """(outputs other than forces, element coordinates) from rows of ODE2 coordinates and the
    road heights ``u`` (nt, n_inputs) [m]: the vehicle's outputs, exactly."""
    place = _Placement(twin, Q)
    coords = _element_coordinates(twin, Q, u)
    values = twin.vehicle.values(twin.params)
    out = {}
    for name, o in twin.vehicle.description.outputs.items():
        if o.kind == "position":
            angle = output_angle(o, values)
            x, z = place.point(*o.target)
            x0, z0 = twin.geometry.point(*o.target)
            frame = o.frame if o.frame in twin.nodes else None
            out[name] = place.along(angle, frame, (x - float(x0), z - float(z0)))
        elif o.kind == "pitch":
            out[name] = -place.pose[o.target][2]
        elif o.kind == "between":
            angle = output_angle(o, values)
            out[name] = place.relative(*o.target, angle, o.frame)
        elif o.kind == "deflection":
            out[name] = coords[o.target]
    return out, coords


def _record(twin: Twin, Q: np.ndarray, u: np.ndarray, q_flat: np.ndarray, fs: float) -> dict:
    """Outputs with their flat-road static values removed; forces from the coordinates' changes."""
    static, static_coords = _outputs_from(twin, q_flat, np.zeros((1, len(twin.tyres))))
    out, coords = _outputs_from(twin, Q, u)
    out = {k: v - float(static[k][0]) for k, v in out.items()}
    by_name = {el.name: el for el in twin.elements}
    for name, o in twin.vehicle.description.outputs.items():
        if o.kind == "force":
            el = by_name[o.target]
            d = coords[o.target] - float(static_coords[o.target][0])
            if el.network is not None:
                now, flat = _network_nodes(twin, el, Q), _network_nodes(twin, el, q_flat)
                out[name] = network_force(el.network, d,
                                          {k: v - float(flat[k][0]) for k, v in now.items()}, fs)
            else:
                out[name] = element_force(el.k, el.c, el.b, d, fs)
    return {name: out[name] for name in twin.vehicle.description.outputs}, \
        {k: float(v[0]) for k, v in static.items()}


def _tyre_loads(twin: Twin, coords: dict) -> dict:
    """Vertical load k (free - d) of each tyre spring [N], compression positive."""
    return {el.name: el.k * (el.free - np.asarray(coords[el.name])) for el in twin.elements
            if el.tyre_input is not None}

