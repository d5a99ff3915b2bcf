"""The twin itself: a vehicle description built as planar rigid bodies in Exudyn (thesis 3.2.6,
generalised) -- bodies, joints, exact elements, physical inerters, tyres and gravity.

Construction (Exudyn's planar x-y is the vehicle's x-z plane: X forward, Y up; Exudyn's rotation
phi is counter-clockwise, so the description's nose-down pitch is theta = -phi):

* **Bodies.** Every body of the description is an ``ObjectRigidBody2D`` (mass, pitch inertia,
  reference point at its centre of gravity in the design position, :meth:`Vehicle.geometry`).
  Coordinates the body does not list are held by a ``CoordinateConstraint`` to the ground, which
  is the vehicle's frame moving at the road speed (an axle with only ``z`` slides vertically; a
  point mass, pitch inertia 0 and no pitch coordinate, has its rotation held). A pin joint is a
  ``RevoluteJoint2D`` between the parent's point and the child's origin (the fifth wheel, eq. 17).
* **Elements** act on the exact coordinate d = e_f . (p_1 - p_0) - d_ref of the description
  (the first point relative to the second, e fixed in the vehicle frame or turning with the body
  ``frame``), a ``MarkerBodiesRelativeTranslationCoordinate`` whose axis is fixed in its body 0.
  That marker's Jacobian leaves out the rotation of the axis (Exudyn's documentation warns of
  this), which is exact only if body 0 does not rotate or the two marker points stay on the axis.
  Each element is built so that one of the two holds for any motion:

  - **vehicle-frame direction**: body 0 is the element's second body itself if that body cannot
    rotate (an axle), otherwise a massless, non-rotating base pinned to its point p_0 (a bushing
    on a non-rotating base, like Simscape's; the truck's cab mounts);
  - **body-frame direction** (``frame`` = the body of p_0, or of p_1 with the sign turned): a
    massless carriage slides along e through p_0 on that body (``PrismaticJoint2D``, rotation
    locked to it), and p_1 slides across e in a slot of the carriage (``PrismaticJoint2D``
    without rotation lock), so the carriage stays at p_1's projection on the axis and
    carriage - p_0 stays along e: d is exact for any rotation (the truck's seat struts along the
    cab's axes). A ``frame`` that is neither body of the element cannot be built so: the twin
    refuses it in one line.

  Springs and dampers are ``CoordinateSpringDamper`` on that coordinate. **Inerters** are
  physical: an extra ODE2 coordinate s (``NodeGenericODE2``) of mass b, tied by a
  ``CoordinateConstraint`` s = d(q). Its kinetic energy is exactly 1/2 b d'^2 for any motion and
  Lagrange's equation gives exactly the ideal inerter force b d'' along the element (the
  d/dt dd/dq terms cancel), so nothing is linearised. The inerter's mass has no weight.
* **Network elements** (:class:`~ridecomfort.model.NetworkTerm`) are built on the same
  coordinate: node 0 is d (the element's marker), node 1 the ground, every internal node a
  one-coordinate ``NodeGenericODE2`` (its displacement along the element, from its static
  position; the linear model's node DOF). Each link's spring and damper is a
  ``CoordinateSpringDamper`` between its two nodes' coordinates, preloaded with the link's
  static deflection (:func:`ridecomfort.gravity.static_deflections`), so the springs carry the
  element's static force and the nodes start at rest; each link's inerter is an
  ``ObjectGenericODE2`` of mass b [[1, -1], [-1, 1]] on its two nodes ([[b]] with the ground;
  node 0's inertia on a node tied to d, as an element's inerter): kinetic energy
  1/2 b (x_i' - x_j')^2, exact. A node no inerter touches (a Maxwell element's) is an ODE2
  coordinate without mass. Exudyn's implicit solver (generalized-alpha, here rho_inf = 1, the
  trapezoidal rule) solves for the accelerations with the Jacobian M + gamma h D + beta h^2 K,
  regular with the node's damper and spring, and the node's force balance c z' = f(z, d) holds
  at each step's end with z, z' from the trapezoidal rule: the exact equation, integrated like
  every other coordinate. Only its initial-acceleration solve (M q'' = f) is singular; a run
  starts at rest, where q'' = 0 exactly, so it is skipped. The static solver and
  ``ComputeLinearizedSystem`` never invert M. (A first-order ``NodeGenericODE1`` would not do:
  Exudyn's implicit solver ignores the ODE1-ODE2 Jacobian coupling and its linearisation has
  ODE2 coordinates only.) Networks on tyres are refused (the road would move a link's end).
* **Tyres** are vertical elements from the ground below the tyre point (the ground does not
  rotate: exact) to the point, their free length moved by the prescribed road height u_i(t).
  A tyre's damping and inerter act on the point's motion; in a time run they would also need the
  road's rate, which the first-order-hold road has only piecewise (and the linear time engine
  refuses too), so :func:`~ridecomfort.multibody.simulate` refuses them in one line;
  :func:`~ridecomfort.multibody.linearize` takes them.
* **Gravity** acts on every body with mass. With ``preload="design"`` (default) each element's
  free length is set so that the static equilibrium under gravity is the design geometry (the
  description's positions are the laden design position): free lengths from the linear static
  deflections (:func:`ridecomfort.gravity.static_deflections` with the vehicle's
  ``gravity_load``), which the Exudyn static solver then confirms. ``preload="none"`` leaves the
  springs unstressed there, so the vehicle sags and pitches statically. A declared rigid-body
  mode (the truck rolls fore-aft) is held while solving for static equilibrium, by an auxiliary
  constraint on the coordinate that carries most of the mode's kinetic energy, released for a
  dynamic run.

Exudyn is optional (``pip install '.[multibody]'`` from a checkout); it is imported inside the
functions (:func:`_exudyn`).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import RideComfortError
from ..gravity import STANDARD_GRAVITY

__all__ = ["STANDARD_GRAVITY", "PRELOADS", "Twin", "build", "static_deflections"]

PRELOADS = ("design", "none")
#: Node coordinate of each body coordinate and its sign (theta = -phi).
_NODE_COORDINATE = {"x": (0, 1.0), "z": (1, 1.0), "pitch": (2, -1.0)}


def _exudyn():
    """Import Exudyn lazily (an optional extra) with a fixable message if it is missing."""
    try:
        import exudyn
        import exudyn.itemInterface  # noqa: F401
    except ImportError:
        raise RideComfortError("the multibody twin needs Exudyn: pip install '.[multibody]' (from a checkout)"
                               ) from None
    return exudyn


def _vehicle(vehicle):
    from ..vehicles import load

    return load(vehicle)


def _one_configuration(vehicle, params):
    """(parameter set, values, geometry, linear model) of one configuration, or a one-line error."""
    p = vehicle.parameters() if params is None else params
    if not hasattr(p, "with_values"):            # a plain mapping of overrides
        p = vehicle.parameters(**dict(p))
    values = vehicle.values(p)
    if any(np.ndim(v) for v in values.values()):
        raise RideComfortError(f"the multibody twin of {vehicle.name} takes one configuration, "
                               "not a batch of parameter values")
    return p, values, vehicle.geometry(values=values), vehicle.model(p)


def static_deflections(vehicle, params=None, g: float = STANDARD_GRAVITY) -> dict[str, float]:
    """Deflections d_j [m] of every element and tyre of the linear model at rest under gravity
    ``g`` [m/s^2] on a flat road (:func:`ridecomfort.gravity.static_deflections`: K q0 = G with
    the vehicle's weights G, minimum norm, so a free fore-aft motion carries no load).

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle, as in :func:`ridecomfort.multibody.build`.
    params : ParameterSet or mapping, optional
        Its parameters [SI], as in :func:`ridecomfort.multibody.build`.
    g : float
        Acceleration of gravity [m/s^2].
    """
    from .. import gravity

    vehicle = _vehicle(vehicle)
    p, _, _, model = _one_configuration(vehicle, params)
    return {k: float(v) for k, v in
            gravity.static_deflections(model, vehicle.gravity_load(p, g)).items()}


@dataclass(frozen=True)
class _Element:
    """How one element (or tyre) of the description is realised in the twin."""

    name: str
    points: tuple          # ((body, point), (body, point)) of the description; tyre: (point,)
    angle: float           # direction [deg from fore-aft towards up]
    frame: str | None      # body whose rotation turns e (None: vehicle frame)
    k: float
    c: float
    b: float
    free: float            # free-length offset of the spring [m] (minus the static deflection)
    tyre_input: int | None = None     # index of the road input (tyres)
    network: object = None  # its NetworkTerm if the element is a network (k, c, b are then 0)
    sign: float = 1.0       # the coordinate of its marker is sign * d (a carriage on p_1's body)


@dataclass
class Twin:
    """An assembled Exudyn twin of a vehicle and the indices needed to drive and read it.

    ``dofs`` maps each coordinate of the description to (body, node coordinate, sign);
    ``holds`` the coordinates held while solving for static equilibrium (declared rigid-body
    modes) to their constraints; ``probes`` every coordinate to an inactive constraint
    (:func:`tangent_stiffness`).

    Attributes
    ----------
    SC : object
        Exudyn's SystemContainer.
    mbs : object
        Exudyn's MainSystem.
    vehicle : Vehicle
        The vehicle description the twin is built from.
    params : ParameterSet
        Its parameters [SI].
    geometry : Geometry
        Its design position [m].
    model : LinearModel
        Its linear model at ``params``.
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    preload : {"design", "none"}
        As in :func:`build`.
    nodes : dict of str to int
        Body name to its node index.
    dofs : dict
        Coordinate to (body, node coordinate, sign).
    elements : tuple
        Every element and tyre, as the twin builds it.
    tyres : list of int
        Object indices of the tyre springs, in road-input order.
    tyre_free : ndarray
        Tyre free-length offsets [m].
    holds : dict of str to int
        Held coordinate to its constraint index (static solves only).
    inerter_nodes : dict of str to int
        Element name to its inerter's node index.
    sensors : dict of str to int
        Body name to its sensor index (node coordinates).
    probes : dict of str to int
        Coordinate to its inactive constraint index (:func:`tangent_stiffness` only).
    stats : dict
        Sizes of the assembled system (``"ode2"`` coordinates, ``"ae"`` algebraic equations).
    springs : dict
        Element name (a network's link: its model strut name) to (spring object index, sign of
        its coordinate d).
    network_nodes : dict of str to int
        Internal-node DOF of a network element (``model.dofs``) to its node index.
    """

    SC: object
    mbs: object
    vehicle: object
    params: object
    geometry: object
    model: object
    gravity: float
    preload: str
    nodes: dict          # description body -> node index
    dofs: dict           # coordinate -> (body, node coordinate, sign)
    elements: tuple      # _Element of every element and tyre
    tyres: list          # object indices of the tyre springs (road input order)
    tyre_free: np.ndarray  # tyre free-length offsets [m]
    holds: dict          # coordinate -> constraint index (static solves only)
    inerter_nodes: dict  # element name -> node index
    sensors: dict        # description body -> sensor index (node coordinates)
    probes: dict         # coordinate -> constraint index (tangent_stiffness only)
    stats: dict = field(default_factory=dict)
    springs: dict = field(default_factory=dict)   # element -> (spring object, sign of its d)
    network_nodes: dict = field(default_factory=dict)  # network node DOF -> node index

    @property
    def coordinates(self) -> tuple:
        """The linear model's coordinates, in its order: the description's, then the internal
        nodes of its network elements."""
        return tuple(self.dofs)

    def node_index(self, name: str) -> int:
        """Exudyn node index of a body or of a network's internal node.

        Parameters
        ----------
        name : str
            Body name, or a network node DOF (``model.dofs``).
        """
        return self.nodes[name] if name in self.nodes else self.network_nodes[name]

    # ---------------------------------------------------------------- state access
    def ode2_index(self, body: str, coordinate: int) -> int:
        """Index of ``body``'s ODE2 coordinate ``coordinate`` in Exudyn's system vector.

        Parameters
        ----------
        body : str
            Body name (or a network node DOF, coordinate 0).
        coordinate : int
            Coordinate of its node, in Exudyn's order (0, 1 the position, 2 the rotation).
        """
        return int(self.mbs.GetNodeODE2Index(self.node_index(body))) + coordinate

    def selection(self) -> np.ndarray:
        """(n_dofs, n_ode2) map from Exudyn's ODE2 coordinates to the description's."""
        n = self.mbs.systemData.ODE2Size()
        S = np.zeros((len(self.dofs), n))
        for r, (body, coord, sign) in enumerate(self.dofs.values()):
            S[r, self.ode2_index(body, coord)] = sign
        return S

    def set_road(self, u) -> None:
        """Road heights u_i [m] under the tyres (the tyre springs' offsets).

        Parameters
        ----------
        u : array_like
            Road heights under the tyres [m], in road-input order.
        """
        for obj, free, ui in zip(self.tyres, self.tyre_free, u):
            self.mbs.SetObjectParameter(obj, "offset", float(free + ui))


def _free_mode_coordinates(model) -> tuple:
    """One coordinate per free motion of the linear model (K phi = 0): the one carrying most of
    the motion's kinetic energy (pivoted QR of the M^1/2-scaled null space), to hold while the
    static equilibrium is solved."""
    from scipy.linalg import qr

    mats = model.matrices()
    w, V = np.linalg.eigh(mats.K)
    free = V[:, np.abs(w) <= 1e-9 * max(float(np.max(np.abs(w))), 1e-300)]
    if free.shape[1] == 0:
        return ()
    m = np.diagonal(mats.M)
    # a massless coordinate (a network node) still counts, far behind any with mass
    scaled = free * np.sqrt(np.maximum(m, 1e-12 * max(float(m.max()), 1e-300)))[:, None]
    _, _, pivots = qr(scaled.T, pivoting=True)
    return tuple(model.dofs[j] for j in sorted(pivots[:free.shape[1]]))


def build(vehicle, params=None, *, gravity: float = STANDARD_GRAVITY, preload: str = "design",
          probes: bool = False) -> Twin:
    """Build the Exudyn twin of a vehicle description (one configuration).

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle (:func:`ridecomfort.vehicles.load`: a built-in name or a description file).
    params : ParameterSet or mapping, optional
        Its independent parameters [SI] (:meth:`Vehicle.parameters`; a mapping is taken as
        overrides of the file's values); default the file's values.
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    preload : {"design", "none"}
        "design": springs preloaded so that the static equilibrium is the design geometry;
        "none": springs unstressed in that geometry (the vehicle sags under gravity).
    probes : bool
        Add an inactive constraint on each coordinate, for :func:`tangent_stiffness`.

    Returns
    -------
    Twin
    """
    exu = _exudyn()
    eii = exu.itemInterface
    if preload not in PRELOADS:
        raise RideComfortError(f"preload must be one of {', '.join(PRELOADS)}, got {preload!r}")
    g = float(gravity)
    if not np.isfinite(g) or g < 0:
        raise RideComfortError(f"gravity must be >= 0 m/s^2, got {gravity!r}")
    vehicle = _vehicle(vehicle)
    d = vehicle.description
    p, values, geo, model = _one_configuration(vehicle, params)
    deflection = static_deflections(vehicle, p, g) if (preload == "design" and g > 0) else {}

    SC = exu.SystemContainer()
    mbs = SC.AddSystem()
    nodes, objects = {}, {}
    ground = mbs.AddObject(eii.ObjectGround())
    n_ground = mbs.AddNode(eii.NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=n_ground, coordinate=0))

    def add_body(name, position, mass, inertia):
        n = mbs.AddNode(eii.NodeRigidBody2D(referenceCoordinates=[position[0], position[1], 0.0],
                                            initialCoordinates=[0.0, 0.0, 0.0],
                                            initialVelocities=[0.0, 0.0, 0.0]))
        nodes[name] = n
        objects[name] = mbs.AddObject(eii.ObjectRigidBody2D(nodeNumber=n, mass=float(mass),
                                                            inertia=float(inertia)))
        return objects[name]

    def coord(node, i):
        return mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=node, coordinate=i))

    def fix(node, i, active=True):
        return mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[m_ground, coord(node, i)],
                                                      activeConnector=active))

    def local(body, point):
        """A point in the body's frame from its centre of gravity (the node) [m]."""
        pt, cg = geo.local(body, point), geo.cg_local[body]
        return (float(pt[0] - cg[0]), float(pt[1] - cg[1]))

    def position(obj, xy):
        return mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=obj,
                                                    localPosition=[xy[0], xy[1], 0.0]))

    def rigid(obj, xy):
        return mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=obj, localPosition=[xy[0], xy[1], 0.0]))

    def rotates(body):
        return "pitch" in d.bodies[body].coordinates

    # bodies at their design centres, rotation 0; held coordinates fixed to the ground
    dofs = {}
    for name, body in d.bodies.items():
        add_body(name, geo.cg[name], geo.mass[name], geo.pitch_inertia[name])
        held = ("pitch",) if body.pinned_to is not None else ("x", "z", "pitch")
        for c in held:
            if c not in body.coordinates:
                fix(nodes[name], _NODE_COORDINATE[c][0])
    for name, body in d.bodies.items():          # the description's coordinate order
        for c in ("x", "z", "pitch"):
            if c in body.coordinates:
                dofs[body.coordinates[c]] = (name, *_NODE_COORDINATE[c])
    dofs = {n: dofs[n] for n in vehicle.dofs}
    for joint in d.joints.values():
        parent, point = joint.parent
        mbs.AddObject(eii.RevoluteJoint2D(markerNumbers=[
            position(objects[parent], local(parent, point)),
            position(objects[joint.child], tuple(-float(v) for v in geo.cg_local[joint.child]))]))

    def auxiliary(xy, kind):
        """A massless helper body (a non-rotating base or a carriage) at ``xy`` [m]."""
        name = f"_{kind}{len(nodes)}"
        add_body(name, xy, 0.0, 0.0)
        return name

    laws = {s.name: tuple(float(v) for v in (s.k, s.c, s.b)) for s in model.struts}
    networks = {t.name: t for t in model.networks}
    for name in d.tyres:
        if name in networks:
            raise RideComfortError(f"tyre {name!r}: the twin realises networks on elements, not "
                                   "on tyres (the road would move a link's end); use a "
                                   "spring-damper-inerter tyre for the twin")
    elements = [_Element(name, e.points, float(geo.angles[name]), e.frame,
                         *laws.get(name, (0.0, 0.0, 0.0)), -float(deflection.get(name, 0.0)),
                         network=networks.get(name)) for name, e in d.elements.items()]
    inputs = [t.input for t in d.tyres.values()]
    elements += [_Element(name, (t.point,), 90.0, None, *laws[name],
                          -float(deflection.get(name, 0.0)), inputs.index(t.input))
                 for name, t in d.tyres.items()]

    from ..vehicles.builder import direction_vector

    inerter_nodes, tyres, tyre_free = {}, [None] * len(inputs), [0.0] * len(inputs)
    bases, springs, network_nodes = {}, {}, {}

    def generic_node():
        """A one-coordinate ODE2 node at 0 (an inerter's or a network node's coordinate) and
        its coordinate marker."""
        n = mbs.AddNode(eii.NodeGenericODE2(numberOfODE2Coordinates=1, referenceCoordinates=[0.0],
                                            initialCoordinates=[0.0], initialCoordinates_t=[0.0]))
        return n, coord(n, 0)

    def network(el, m_rel, sign):
        """The element's NetworkTerm built physically on its coordinate marker ``m_rel``
        (coordinate sign * d): node 0 is ``m_rel``, node 1 the ground, each internal node a
        NodeGenericODE2 (coordinate sign * x_n); a link's spring and damper are a
        CoordinateSpringDamper on y_i - y_j, its inerter an ObjectGenericODE2 of mass
        b [[1, -1], [-1, 1]] on the two coordinates ([[b]] with the ground), so the network's
        kinetic energy is exactly 1/2 b (x_i' - x_j')^2 per link. Node 0's inertia sits on a
        node held to m_rel (as an element's inerter). A node no inerter touches is massless:
        its row of M is zero, which Exudyn's implicit trapezoidal rule solves exactly (its
        Jacobian M + h/2 C + h^2/4 K keeps the damper and spring; see :func:`build`)."""
        term = el.network
        markers, ode2 = {0: m_rel, 1: m_ground}, {}
        for n, dof in enumerate(term.nodes, start=2):
            ode2[n], markers[n] = generic_node()
            network_nodes[dof] = ode2[n]
        if any(float(b) and 0 in pair for pair, _, _, b in term.links):
            ode2[0], m_h = generic_node()
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[m_h, m_rel]))
            inerter_nodes[el.name] = ode2[0]
        for (i, j), k, c, b in term.links:
            k, c, b = float(k), float(c), float(b)
            name = term.link_name((i, j))
            if k or c:
                springs[name] = (mbs.AddObject(eii.CoordinateSpringDamper(
                    markerNumbers=[markers[j], markers[i]], stiffness=k, damping=c,
                    offset=-sign * float(deflection.get(name, 0.0)))), sign)
            if b:
                ends = [ode2[n] for n in (i, j) if n != 1]
                mass = b * (np.array([[1.0]]) if len(ends) == 1 else
                            np.array([[1.0, -1.0], [-1.0, 1.0]]))
                mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=ends, massMatrix=mass))
        return sign

    network_sign = {}
    for el in elements:
        e = np.array(direction_vector(el.angle), dtype=float)
        sign = 1.0
        if el.tyre_input is not None:          # from the ground below the point, vertical
            (b1, pt1), = el.points
            P1 = np.asarray(geo.point(b1, pt1), dtype=float)
            obj0, loc0 = ground, (float(P1[0]), 0.0)
            obj1, loc1, P0 = objects[b1], local(b1, pt1), np.array([P1[0], 0.0])
        else:
            (b1, pt1), (b0, pt0) = el.points
            P1 = np.asarray(geo.point(b1, pt1), dtype=float)
            P0 = np.asarray(geo.point(b0, pt0), dtype=float)
            frame = el.frame if (el.frame is not None and rotates(el.frame)) else None
            if frame is None:
                if rotates(b0):      # a massless base pinned at p_0 that does not rotate
                    if (b0, pt0) not in bases:          # one per point, shared by its elements
                        base = bases[b0, pt0] = auxiliary(P0, "base")
                        mbs.AddObject(eii.RevoluteJoint2D(markerNumbers=[
                            position(objects[b0], local(b0, pt0)),
                            position(objects[base], (0.0, 0.0))]))
                        fix(nodes[base], 2)
                    obj0, loc0 = objects[bases[b0, pt0]], (0.0, 0.0)
                else:
                    obj0, loc0 = objects[b0], local(b0, pt0)
                obj1, loc1 = objects[b1], local(b1, pt1)
            else:
                if frame == b0:
                    (fb, fpt, Pf), (ob, opt, Po) = (b0, pt0, P0), (b1, pt1, P1)
                elif frame == b1:            # the carriage on p_1's body: d = -e.(p_0 - p_1)
                    (fb, fpt, Pf), (ob, opt, Po) = (b1, pt1, P1), (b0, pt0, P0)
                    sign = -1.0
                else:
                    raise RideComfortError(
                        f"element {el.name!r}: the twin realises a direction that turns with a "
                        f"body only if it is one of the element's bodies ({b1}, {b0}), not "
                        f"{el.frame!r}; attach the element to {el.frame!r} or use the vehicle "
                        "frame")
                carriage = auxiliary(Pf + np.dot(e, Po - Pf) * e, "carriage")
                across = (-e[1], e[0])
                mbs.AddObject(eii.PrismaticJoint2D(
                    markerNumbers=[rigid(objects[fb], local(fb, fpt)),
                                   rigid(objects[carriage], (0.0, 0.0))],
                    axisMarker0=[e[0], e[1], 0.0], normalMarker1=[across[0], across[1], 0.0],
                    constrainRotation=True))
                mbs.AddObject(eii.PrismaticJoint2D(      # the slot: (p_C - p_1) . e_C = 0
                    markerNumbers=[rigid(objects[ob], local(ob, opt)),
                                   rigid(objects[carriage], (0.0, 0.0))],
                    axisMarker0=[across[0], across[1], 0.0], normalMarker1=[e[0], e[1], 0.0],
                    constrainRotation=False))
                obj0, loc0 = objects[fb], local(fb, fpt)
                obj1, loc1 = objects[carriage], (0.0, 0.0)
                P1, P0 = Pf + np.dot(e, Po - Pf) * e, Pf
        d_ref = float(np.dot(e, P1 - P0))
        m_rel = mbs.AddMarker(eii.MarkerBodiesRelativeTranslationCoordinate(
            bodyNumbers=[obj0, obj1], localPosition0=[loc0[0], loc0[1], 0.0],
            localPosition1=[loc1[0], loc1[1], 0.0], axis0=[e[0], e[1], 0.0], offset=d_ref))
        if el.network is not None:
            network_sign[el.name] = network(el, m_rel, sign)
            continue
        spring = mbs.AddObject(eii.CoordinateSpringDamper(
            markerNumbers=[m_ground, m_rel], stiffness=el.k, damping=el.c, offset=sign * el.free))
        springs[el.name] = (spring, sign)
        if el.tyre_input is not None:
            tyres[el.tyre_input], tyre_free[el.tyre_input] = spring, el.free
        if el.b:
            n_b, m_b = generic_node()
            mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[n_b], massMatrix=np.array([[el.b]])))
            mbs.AddObject(eii.CoordinateConstraint(markerNumbers=[m_b, m_rel]))
            inerter_nodes[el.name] = n_b
    elements = [replace(el, sign=network_sign[el.name]) if el.name in network_sign else el
                for el in elements]
    # the networks' internal nodes follow the description's coordinates, as in model.dofs
    for t in model.networks:
        for dof in t.nodes:
            dofs[dof] = (dof, 0, network_sign[t.name])

    def node_of(name):
        return nodes[name] if name in nodes else network_nodes[name]
    # gravity on every body with mass
    if g > 0:
        for name in d.bodies:
            if float(geo.mass[name]) > 0:
                mbs.AddLoad(eii.LoadMassProportional(
                    markerNumber=mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=objects[name])),
                    loadVector=[0.0, -g, 0.0]))
    # free rigid-body motions are held only while solving for static equilibrium
    holds = {n: fix(node_of(dofs[n][0]), dofs[n][1], active=False)
             for n in _free_mode_coordinates(model)}
    probe_holds = {}
    if probes:   # inactive constraints on every coordinate, for tangent_stiffness
        probe_holds = {n: holds.get(n) if n in holds else fix(node_of(body), i, active=False)
                       for n, (body, i, _) in dofs.items()}
    # node coordinates of every body and network node, recorded at each output sample of a
    # dynamic run
    sensors = {name: mbs.AddSensor(eii.SensorNode(
        nodeNumber=node_of(name), outputVariableType=exu.OutputVariableType.Coordinates,
        storeInternal=True, writeToFile=False)) for name in (*d.bodies, *network_nodes)}
    mbs.Assemble()
    return Twin(SC, mbs, vehicle, p, geo, model, g, preload, {n: nodes[n] for n in d.bodies},
                dofs, tuple(elements), tyres, np.array(tyre_free), holds, inerter_nodes, sensors,
                probe_holds, {"ode2": mbs.systemData.ODE2Size(), "ae": mbs.systemData.AEsize(),
                              "massless": _massless_nodes(model),
                              "static_force": max(
                                  [abs(float(s.k) * float(deflection.get(s.name, 0.0)))
                                   for s in model.struts], default=0.0)},
                springs, network_nodes)


def _massless_nodes(model) -> tuple:
    """Network node DOFs of ``model`` that no inerter touches (a zero row of M)."""
    nodes = model.internal_dofs
    if not nodes:
        return ()
    M = model.matrices().M
    return tuple(n for n in nodes if not np.any(M[model.dofs.index(n)]))

