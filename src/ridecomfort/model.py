"""Linear vehicle models as data, and their assembly into M, C, K and road-forcing matrices.

A linear model is a list of named degrees of freedom q, named road inputs u (each at a
longitudinal position behind the first axle), and three kinds of elements:

* :class:`InertiaTerm` -- kinetic energy ``T = 1/2 m (v . qdot)^2`` of a body's velocity component
  ``v . qdot`` (a body hanging on a joint, such as the trailer on the fifth wheel, has a ``v`` with
  several entries). Adds ``m v v^T`` to M.
* :class:`Strut` -- a parallel spring-damper-inerter acting on one relative coordinate
  ``d = a . q + g . u`` (thesis eq. 13, 15, 20-29). Adds ``k a a^T`` to K, ``c a a^T`` to C and
  ``b a a^T`` to M: an inerter is mass on a relative coordinate, which is why it lowers resonances.
  Its road part forces the system: ``Kf = -k a g^T`` (likewise Cf, Mf for road-rate terms).
* :class:`PreloadTerm` -- the geometric stiffness of a static preload: a force F [N] (a strut's
  static force, or a body's weight m g) times the Hessian of the exact coordinate it acts on,
  ``d2 d / dq2`` at the static equilibrium. Adds ``F H`` to K (gravity's stiffness, which the
  thesis's energy functions lack: :mod:`ridecomfort.gravity`).
* :class:`NetworkTerm` -- an element that is a network of springs, dampers and inerters
  (:mod:`ridecomfort.networks`) on ``d = a . q + g . u``: its internal nodes are extra DOFs of the
  model and its links are ordinary struts between nodes (in :attr:`LinearModel.struts`, named
  ``"element [i-j]"``); the term keeps what the element is as a whole (its dynamic stiffness
  Z(jw), for force outputs). A node without inertance makes M singular: the engines take the
  model's first-order form from :mod:`ridecomfort.state_space`.
* :class:`Output` -- a response ``y = cq . q + cu . u`` (a position or a deflection, Table 3.5),
  or a strut's force ``k d + c d' + b d''`` on its coordinate d (``kind="force"``).

The equations of motion are Lagrange's (thesis eq. 11, 46) in the form

    M q'' + C q' + K q = Kf u + Cf u' + Mf u''

Every element's coefficients may be numpy arrays with a common leading shape (a batch of
configurations); the assembled matrices then have shape ``batch + (n, n)``.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace
from typing import Callable, Mapping

import numpy as np

from .errors import RideComfortError, UnstableModelError
from .metrics import MetricSpec, VectorSum  # noqa: F401  (their home; imported from here too)

__all__ = [
    "Coefficients", "InertiaTerm", "Strut", "NetworkTerm", "PreloadTerm", "Output", "RoadInput", "MetricSpec",
    "VectorSum", "Matrices", "LinearModel", "first_order_form", "with_inputs", "nodal_pattern", "nodal_impedance",
]

Coefficients = Mapping[str, object]


@dataclass(frozen=True)
class InertiaTerm:
    """Kinetic energy ``1/2 mass (velocity . qdot)^2``.

    Parameters
    ----------
    name : str
        What moves, e.g. ``"trailer vertical"``.
    mass : float or array
        Mass [kg] or pitch inertia [kg m^2].
    velocity : mapping DOF name -> coefficient
        The velocity component as a linear form in the generalised velocities [m/s or rad/s per
        unit of each DOF's rate].
    """

    name: str
    mass: object
    velocity: Coefficients


@dataclass(frozen=True)
class Strut:
    """Parallel spring (k [N/m]), damper (c [N s/m]) and inerter (b [kg]) on ``d = a.q + g.u``.

    ``dofs`` holds the coefficients ``a``, ``road`` the coefficients ``g`` on road inputs (tyres).

    Attributes
    ----------
    name : str
        Identifier.
    dofs : Mapping of str to float
        Coefficients a_i of the relative coordinate d = a.q + g.u per DOF name [-] for a
        translation, [m/rad] for a rotation.
    k : float or array_like
        Spring stiffness [N/m]; an array for a batch.
    c : float or array_like
        Damping coefficient [N s/m]; an array for a batch.
    b : float or array_like
        Inertance [kg]; an array for a batch.
    road : Mapping of str to float
        Coefficients g_n per road-input name [-] (a tyre: -1 on its input).
    """

    name: str
    dofs: Coefficients
    k: object = 0.0
    c: object = 0.0
    b: object = 0.0
    road: Coefficients = field(default_factory=dict)


@dataclass(frozen=True)
class NetworkTerm:
    """An element that is a one-port network (:func:`ridecomfort.networks.realise`) on the
    relative coordinate ``d = a.q + g.u``.

    Node 0 is the terminal at ``d``, node 1 the terminal at 0 (the element's other end), nodes
    2, 3, ... the DOFs ``nodes`` (displacements along the element relative to its second end
    [m]). Each link is a parallel k-c-b strut between two nodes, on the coordinate x_i - x_j with
    x_0 = d, x_1 = 0 and x_n the node's DOF; :meth:`struts` gives them as :class:`Strut`s.

    Attributes
    ----------
    name : str
        The element's name.
    dofs : Mapping of str to float
        Coefficients a of its coordinate d per DOF [-, m/rad].
    road : Mapping of str to float
        Coefficients g per road input [-] (a tyre network: -1 on its input).
    nodes : tuple of str
        Names of the internal-node DOFs, nodes 2, 3, ... in order.
    links : tuple of ((int, int), k, c, b)
        Node pair and the link's stiffness [N/m], damping [N s/m] and inertance [kg] (floats or
        arrays of the batch).
    text : str
        The network's text form (:func:`ridecomfort.networks.parse_network`).
    """

    name: str
    dofs: Coefficients
    road: Coefficients
    nodes: tuple[str, ...]
    links: tuple
    text: str

    def link_name(self, pair) -> str:
        """The model strut name of the link between nodes ``pair`` = (i, j).

        Parameters
        ----------
        pair : (int, int)
            Node indices.
        """
        return f"{self.name} [{pair[0]}-{pair[1]}]"

    def _coordinate(self, node: int) -> tuple[dict, dict]:
        if node == 0:
            return dict(self.dofs), dict(self.road)
        if node == 1:
            return {}, {}
        return {self.nodes[node - 2]: 1.0}, {}

    def struts(self) -> tuple[Strut, ...]:
        """The links as struts on x_i - x_j (node 0 at d, node 1 at 0)."""
        out = []
        for (i, j), k, c, b in self.links:
            (ai, gi), (aj, gj) = self._coordinate(i), self._coordinate(j)
            dofs = dict(ai)
            for n, v in aj.items():
                dofs[n] = dofs.get(n, 0.0) - v
            road = dict(gi)
            for n, v in gj.items():
                road[n] = road.get(n, 0.0) - v
            out.append(Strut(self.link_name((i, j)), dofs, k, c, b, road))
        return tuple(out)

    def nodal_matrices(self, batch: tuple = ()):
        """Nodal stiffness K [N/m], damping C [N s/m] and inertance B [kg], batch + (N, N).

        Parameters
        ----------
        batch : tuple of int
            Batch shape to broadcast the link values to.
        """
        N = len(self.nodes) + 2
        mats = [np.zeros(tuple(batch) + (N, N)) for _ in range(3)]
        for (i, j), *values in self.links:
            for X, v in zip(mats, values):
                v = np.broadcast_to(np.asarray(v, dtype=float), batch)
                X[..., i, i] += v
                X[..., j, j] += v
                X[..., i, j] -= v
                X[..., j, i] -= v
        return tuple(mats)

    def impedance(self, w, batch: tuple = ()) -> np.ndarray:
        """Z(j w) [N/m]: force per unit of d, the Schur complement of the internal nodes in the
        nodal dynamic stiffness K + j w C - w^2 B (the internal nodes carry no external load).

        Parameters
        ----------
        w : ndarray
            Angular frequencies [rad/s], shape (nf,), > 0.
        batch : tuple of int
            Batch shape of the model; the result is batch + (nf,).
        """
        return nodal_impedance(*self.nodal_matrices(batch), w)


def nodal_pattern(K, C, B) -> dict:
    """Which of K, C, B are non-zero anywhere in the batch, per entry (i, j) of a network's
    nodal matrices (:meth:`NetworkTerm.nodal_matrices`): ``{(i, j): (k, c, b)}`` of bools, for
    :func:`nodal_impedance` to skip the zeros.

    Parameters
    ----------
    K, C, B : ndarray
        Nodal stiffness [N/m], damping [N s/m] and inertance [kg], batch + (N, N).
    """
    N = K.shape[-1]
    flat = [X.reshape(-1, N, N) for X in (K, C, B)]
    return {(i, j): tuple(bool(X[:, i, j].any()) for X in flat)
            for i in range(N) for j in range(N)}


def nodal_impedance(K, C, B, w, pattern: dict | None = None) -> np.ndarray:
    """Z(j w) [N/m] of a network from its nodal stiffness K [N/m], damping C [N s/m] and
    inertance B [kg], batch + (N, N) (:meth:`NetworkTerm.nodal_matrices`): the Schur complement
    of the internal nodes 2 ... N-1 in K + j w C - w^2 B, at terminal 0 (node 1 the fixed one).

    Parameters
    ----------
    K, C, B : ndarray
        Nodal stiffness [N/m], damping [N s/m] and inertance [kg], batch + (N, N).
    w : ndarray
        Angular frequencies [rad/s], shape (nf,), > 0.
    pattern : dict, optional
        :func:`nodal_pattern` of K, C, B or of a batch they are part of (default: found here).
    """
    w = np.asarray(w, dtype=float)
    w2 = w ** 2
    shape = K.shape[:-2] + w.shape
    pattern = nodal_pattern(K, C, B) if pattern is None else pattern

    def entry(i, j):                # Z_ij = K_ij - w^2 B_ij + j w C_ij, batch + (nf,); None if 0
        has_k, has_c, has_b = pattern[i, j]
        if not (has_k or has_c or has_b):
            return None
        out = np.empty(shape, complex)
        out.real = (K[..., i, j][..., None] - B[..., i, j][..., None] * w2 if has_b
                    else K[..., i, j][..., None])
        out.imag = C[..., i, j][..., None] * w if has_c else 0.0
        return out

    z = entry(0, 0)
    z = np.zeros(shape, complex) if z is None else z
    m = K.shape[-1] - 2
    if m == 1:                      # the common cases written out (solve is slow on 1x1)
        x = entry(0, 2)
        if x is not None:
            z -= x * x / entry(2, 2)
    elif m == 2:                    # a chain 0 - 2 - 3 (y = 0), a fork (b_ = 0), or both links
        a, b_, d = entry(2, 2), entry(2, 3), entry(3, 3)
        x, y = entry(0, 2), entry(0, 3)
        if y is None and x is not None and b_ is not None:
            z -= x * x * d / (a * d - b_ * b_)
        elif b_ is None:
            for t, u in ((x, a), (y, d)):
                if t is not None:
                    z -= t * t / u
        elif x is not None or y is not None:
            x = np.zeros(shape, complex) if x is None else x
            y = np.zeros(shape, complex) if y is None else y
            z -= (x * x * d - 2 * x * y * b_ + y * y * a) / (a * d - b_ * b_)
    elif m > 2:
        jw = (1j * w)[:, None, None]
        Z = K[..., None, :, :] + jw * C[..., None, :, :] + jw ** 2 * B[..., None, :, :]
        zi = Z[..., 0, 2:]
        z = z - np.einsum("...i,...i->...", zi,
                          np.linalg.solve(Z[..., 2:, 2:], zi[..., None])[..., 0])
    return z


@dataclass(frozen=True)
class PreloadTerm:
    """Stiffness ``force x hessian`` of a static preload acting on a nonlinear coordinate.

    For a potential ``V = F d(q)`` with ``d`` the exact (finite-rotation) strut length or a
    centre's height, the tangent stiffness at the equilibrium gains ``F d2d/dq2``. ``hessian``
    holds the non-zero entries of ``d2d/dq_i dq_j`` [1/m, 1, m per rad^2 ...], both orders of an
    off-diagonal pair; ``force`` [N] may be an array (a batch).

    Attributes
    ----------
    name : str
        Identifier.
    force : float or array_like
        Static preload F [N]; an array for a batch.
    hessian : Mapping of (str, str) to float
        Non-zero entries of d2d/dq_i dq_j [1/m, 1 or m per rad^2, by the coordinates' kinds], both
        orders of an off-diagonal pair.
    """

    name: str
    force: object
    hessian: Mapping[tuple, float]


@dataclass(frozen=True)
class Output:
    """A response ``y = cq . q + cu . u`` [m]; ``kind`` is ``"position"``, ``"deflection"``,
    ``"angle"`` [rad] or ``"force"`` [N].

    A ``"force"`` output names a strut in ``element`` (e.g. ``"tyre"``): ``dofs`` and ``road``
    are then that strut's coordinate d = a.q + g.u [m] (its ``dofs`` and ``road``), and the
    output's value is the strut's force F = k d + c d' + b d'' [N] with the strut's k, c, b of
    each configuration (the dynamic tyre load for a tyre; :mod:`ridecomfort.metrics`).

    Attributes
    ----------
    name : str
        Identifier.
    dofs : Mapping of str to float
        Coefficients cq per DOF name [-] for a translation, [m/rad] for a rotation.
    description : str
        One line for tables and the CLI.
    unit : str
        Unit of the output, e.g. ``"m"`` or ``"rad"``.
    kind : {"position", "deflection"}
        What the output is.
    road : Mapping of str to float
        Coefficients cu per road-input name [-] (a deflection against the road).
    element : str or None
        For ``kind="force"``: the strut whose force is the output.
    """

    name: str
    dofs: Coefficients
    description: str
    unit: str = "m"
    kind: str = "position"
    road: Coefficients = field(default_factory=dict)
    element: str | None = None


@dataclass(frozen=True)
class RoadInput:
    """A tyre contact point fed by the road profile ``position`` metres behind the first axle.

    Attributes
    ----------
    name : str
        Identifier.
    position : float
        Distance behind the first axle [m]; the delay is position / V.
    """

    name: str
    position: float


@dataclass(frozen=True)
class Matrices:
    """Assembled matrices of ``M q'' + C q' + K q = Kf u + Cf u' + Mf u''`` (shapes batch+(n, n|m)).

    Attributes
    ----------
    M : ndarray
        Mass matrix [kg, kg m, kg m^2 by DOF kind], shape batch + (n, n).
    C : ndarray
        Damping matrix [N s/m and the rotational equivalents], shape batch + (n, n).
    K : ndarray
        Stiffness matrix [N/m and the rotational equivalents], shape batch + (n, n).
    Kf : ndarray
        Road-displacement forcing [N/m], shape batch + (n, m).
    Cf : ndarray
        Road-velocity forcing [N s/m], shape batch + (n, m).
    Mf : ndarray
        Road-acceleration forcing [kg], shape batch + (n, m).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Kf: np.ndarray
    Cf: np.ndarray
    Mf: np.ndarray


def _coefficients(output: "Output") -> list:
    """An output's coefficients on the DOFs and the road inputs, scalars or batch arrays."""
    return [*output.dofs.values(), *output.road.values()]


@dataclass(frozen=True)
class LinearModel:
    """A linear vehicle model: degrees of freedom, elements, outputs and road inputs, as data.

    ``builder`` and ``params`` (optional) let :meth:`with_params` rebuild the model with changed
    parameter values, e.g. ``model.with_params(b_cfz=300.0)``.

    Attributes
    ----------
    name : str
        Identifier.
    dofs : tuple of str
        Names of the degrees of freedom, in the order of q.
    inertias : tuple of InertiaTerm
        Kinetic-energy terms.
    struts : tuple of Strut
        Spring-damper-inerter elements.
    outputs : tuple of Output
        Responses that metrics and FRFs refer to.
    road_inputs : tuple of RoadInput
        Tyre contact points in axle order.
    metrics : tuple of MetricSpec
        The comfort metrics :func:`ridecomfort.frequency.evaluate` reports.
    vector_sums : tuple of VectorSum
        Vector sums of those metrics.
    params : ParameterSet or None
        The parameter values the model was built from (for :meth:`with_params`).
    preloads : tuple of PreloadTerm
        Gravity's geometric-stiffness terms (empty without gravity).
    networks : tuple of NetworkTerm
        Elements that are networks; their links are in ``struts``, their internal nodes in
        ``dofs``.
    builder : callable or None
        ``builder(params)`` rebuilds the model (for :meth:`with_params`).
    """

    name: str
    dofs: tuple[str, ...]
    inertias: tuple[InertiaTerm, ...]
    struts: tuple[Strut, ...]
    outputs: tuple[Output, ...]
    road_inputs: tuple[RoadInput, ...]
    metrics: tuple[MetricSpec, ...] = ()
    vector_sums: tuple[VectorSum, ...] = ()
    params: Mapping[str, object] | None = None
    preloads: tuple[PreloadTerm, ...] = ()
    networks: tuple[NetworkTerm, ...] = ()
    builder: Callable[..., "LinearModel"] | None = field(default=None, compare=False, repr=False)

    # ----------------------------------------------------------------- structure
    @property
    def n_dofs(self) -> int:
        return len(self.dofs)

    @property
    def internal_dofs(self) -> tuple[str, ...]:
        """The DOFs that are internal nodes of network elements (after the physical ones)."""
        return tuple(n for t in self.networks for n in t.nodes)

    @property
    def output_names(self) -> tuple[str, ...]:
        return tuple(o.name for o in self.outputs)

    @property
    def input_positions(self) -> np.ndarray:
        """Road input positions behind the first axle [m]."""
        return np.array([r.position for r in self.road_inputs], dtype=float)

    def delays(self, speed: float) -> np.ndarray:
        """Axle delays tau_n = l_n / V [s] (thesis eq. 58); ``speed`` in m/s.

        Parameters
        ----------
        speed : float
            Vehicle speed [m/s].
        """
        return self.input_positions / float(speed)

    def with_params(self, **changes) -> "LinearModel":
        """The same vehicle with some parameters changed (validated by the builder).

        Parameters
        ----------
        **changes : float or array_like
            Parameter name to its new value [the parameter's SI unit]; an array for a batch.
        """
        if self.builder is None or self.params is None:
            raise TypeError(f"model {self.name!r} was not built from parameters")
        return self.builder(self.params.with_values(**changes))

    def output(self, name: str) -> Output:
        """The output called ``name``; KeyError naming the outputs if none is.

        Parameters
        ----------
        name : str
            Name of one of :attr:`outputs`.
        """
        for o in self.outputs:
            if o.name == name:
                return o
        raise KeyError(f"model {self.name!r} has no output {name!r}; it has {self.output_names}")

    # ------------------------------------------------------------------ assembly
    @functools.cached_property
    def batch_shape(self) -> tuple[int, ...]:
        """The broadcast shape of every batched value (k, c, b, masses, coefficients) [-]: one
        per model (it is frozen; ``dataclasses.replace`` makes a new one), as an optimiser
        asks for it several times a generation."""
        values = [t.mass for t in self.inertias]
        values += [v for t in self.inertias for v in t.velocity.values()]
        for s in self.struts:
            values += [s.k, s.c, s.b, *s.dofs.values(), *s.road.values()]
        values += [t.force for t in self.preloads]
        values += [v for t in self.preloads for v in t.hessian.values()]
        return np.broadcast_shapes(*(np.shape(v) for v in values))

    def _row(self, coeffs: Coefficients, names: tuple[str, ...], batch) -> np.ndarray:
        index = {n: i for i, n in enumerate(names)}
        row = np.zeros(tuple(batch) + (len(names),))
        for name, value in coeffs.items():
            if name not in index:
                raise KeyError(f"model {self.name!r}: {name!r} is not one of {names}")
            row[..., index[name]] += np.asarray(value, dtype=float)
        return row

    def matrices(self) -> Matrices:
        """Assemble M, C, K [kg, N s/m, N/m] and the road forcing Kf, Cf, Mf (thesis eq. 46-49).

        Every element adds (its value) x (a fixed pattern): ``m v v^T`` for an inertia term,
        ``k a a^T``, ``c a a^T``, ``b a a^T`` and ``-k a g^T``, ... for a strut. When the patterns
        do not vary over the batch (only values such as k, c, b, m do; geometry is fixed), the
        patterns are formed once and each configuration only scales and adds them.
        """
        batch = self.batch_shape
        n, m = self.n_dofs, len(self.road_inputs)
        inputs = tuple(r.name for r in self.road_inputs)
        fixed_geometry = all(np.ndim(v) == 0 for t in self.inertias for v in t.velocity.values()) \
            and all(np.ndim(v) == 0 for s in self.struts for v in (*s.dofs.values(), *s.road.values())) \
            and all(np.ndim(v) == 0 for t in self.preloads for v in t.hessian.values())
        if fixed_geometry:
            return self._assemble_fixed(batch, n, m, inputs)
        M = np.zeros(batch + (n, n))
        C = np.zeros_like(M)
        K = np.zeros_like(M)
        Kf = np.zeros(batch + (n, m))
        Cf = np.zeros_like(Kf)
        Mf = np.zeros_like(Kf)
        for term in self.inertias:
            v = self._row(term.velocity, self.dofs, batch)
            M += _scalar(term.mass) * v[..., :, None] * v[..., None, :]
        for s in self.struts:
            a = self._row(s.dofs, self.dofs, batch)
            g = self._row(s.road, inputs, batch)
            aa = a[..., :, None] * a[..., None, :]
            ag = a[..., :, None] * g[..., None, :]
            k, c, b = _scalar(s.k), _scalar(s.c), _scalar(s.b)
            K += k * aa
            C += c * aa
            M += b * aa
            Kf -= k * ag
            Cf -= c * ag
            Mf -= b * ag
        for t in self.preloads:
            K += _scalar(t.force) * self._hessian(t.hessian, batch)
        return Matrices(M, C, K, Kf, Cf, Mf)

    def _hessian(self, entries, batch) -> np.ndarray:
        index = {n: i for i, n in enumerate(self.dofs)}
        H = np.zeros(tuple(batch) + (self.n_dofs, self.n_dofs))
        for (a, b), value in entries.items():
            if a not in index or b not in index:
                raise KeyError(f"model {self.name!r}: preload on unknown DOF {a!r} or {b!r}")
            H[..., index[a], index[b]] += np.asarray(value, dtype=float)
        return H

    def _assemble_fixed(self, batch, n, m, inputs) -> Matrices:
        """Batch assembly as sum of value x pattern, the patterns shared by every configuration.

        Only a pattern's non-zero entries are touched (a strut spans at most a few DOFs), and
        each entry accumulates its elements in declaration order whatever the batch size, so a
        configuration's matrices are bit-identical alone or in any batch (a BLAS product would
        round differently for different batch sizes).
        """
        nb = int(np.prod(batch, dtype=int))
        flat = {name: np.zeros((nb, n * w)) for name, w in
                (("M", n), ("C", n), ("K", n), ("Kf", m), ("Cf", m), ("Mf", m))}

        def add(target, value, pattern, sign=1.0):
            nz = np.flatnonzero(pattern)
            if nz.size:
                v = np.broadcast_to(np.asarray(value, dtype=float), batch).reshape(nb, 1)
                flat[target][:, nz] += sign * (v * pattern.ravel()[nz])

        for term in self.inertias:
            v = self._row(term.velocity, self.dofs, ())
            add("M", term.mass, np.outer(v, v))
        for s in self.struts:
            a = self._row(s.dofs, self.dofs, ())
            g = self._row(s.road, inputs, ())
            aa, ag = np.outer(a, a), np.outer(a, g)
            for target, road, value in (("K", "Kf", s.k), ("C", "Cf", s.c), ("M", "Mf", s.b)):
                add(target, value, aa)
                add(road, value, ag, -1.0)
        for t in self.preloads:
            add("K", t.force, self._hessian(t.hessian, ()))
        shape = {k: batch + (n, n if k in ("M", "C", "K") else m) for k in flat}
        return Matrices(*(flat[k].reshape(shape[k]) for k in ("M", "C", "K", "Kf", "Cf", "Mf")))

    def output_matrices(self, batched: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """(Cq, Cu): outputs ``y = Cq q + Cu u``, shapes (n_out, n) and (n_out, m) [m/m].

        An output's coefficients may depend on the geometry (a point's lever arm), so they vary
        over a batch that varies it. With ``batched`` the shapes are (*batch_shape, n_out, n)
        and (*batch_shape, n_out, m); without, a batch whose outputs vary is refused (a
        :class:`RideComfortError` naming the output): an engine that takes one output matrix
        for the batch would be wrong for all but one configuration.

        Parameters
        ----------
        batched : bool
            Per configuration (a leading batch shape) instead of one for the batch.
        """
        inputs = tuple(r.name for r in self.road_inputs)
        outputs, batch = self.outputs, self.batch_shape if batched else ()
        if not batched and any(np.ndim(v) for o in outputs for v in _coefficients(o)):
            name = self._varying_output()
            if name is not None:
                raise RideComfortError(
                    f"output {name!r} of model {self.name!r} varies over the batch (the "
                    "geometry it depends on does); evaluate its configurations one at a time")
            outputs = self.with_fixed_outputs(0).outputs
        Cq = np.stack([self._row(o.dofs, self.dofs, batch) for o in outputs], axis=-2)
        Cu = np.stack([self._row(o.road, inputs, batch) for o in outputs], axis=-2)
        return Cq, Cu

    def with_metrics(self, names) -> "LinearModel":
        """The model computing only the metrics and vector sums ``names`` (and the metrics those
        vector sums combine): an engine's work grows with the outputs its metrics need, so a
        search that needs two of the truck's twelve runs faster on this model.

        Parameters
        ----------
        names : iterable of str
            Metric and vector-sum names of the model.
        """
        names = set(names)
        known = {m.name for m in self.metrics} | {v.name for v in self.vector_sums}
        unknown = sorted(names - known)
        if unknown:
            raise RideComfortError(f"model {self.name!r} has no metric {unknown[0]!r}; it has "
                                   f"{', '.join(sorted(known))}")
        sums = tuple(v for v in self.vector_sums if v.name in names)
        keep = names | {n for v in sums for n in v.factors}
        return replace(self, metrics=tuple(m for m in self.metrics if m.name in keep),
                       vector_sums=sums)

    def outputs_vary(self) -> bool:
        """Do the output coefficients differ between the batch's configurations?"""
        return self._varying_output() is not None

    def _varying_output(self) -> str | None:
        """The first output whose coefficients differ over the batch, or None."""
        return next((o.name for o in self.outputs
                     if any(np.ndim(v) and np.ptp(v) for v in _coefficients(o))), None)

    def with_fixed_outputs(self, index: int) -> "LinearModel":
        """The model with every output coefficient taken at configuration ``index`` of the
        flattened batch (scalars): the output matrices of that configuration for the whole
        batch.

        Parameters
        ----------
        index : int
            The configuration's position in the flattened batch [-].
        """
        batch = self.batch_shape

        def at(value):
            a = np.asarray(value, dtype=float)
            return float(np.broadcast_to(a, batch).reshape(-1)[index]) if a.ndim else value

        outputs = tuple(replace(o, dofs={k: at(v) for k, v in o.dofs.items()},
                                road={k: at(v) for k, v in o.road.items()})
                        for o in self.outputs)
        return replace(self, outputs=outputs)

    def state_space(self):
        """(A, B, C, D) with state x = (q, q'), input u, outputs y (thesis eq. 50-55).

        Raises ValueError if the road also enters through rates (Cf or Mf non-zero), which this
        plain form cannot carry.
        """
        A, B = first_order_form(self.matrices())
        Cq, Cu = self.output_matrices()
        Cs = np.concatenate([Cq, np.zeros_like(Cq)], axis=-1)
        return A, B, Cs, Cu

    # ---------------------------------------------------------------- validation
    def mass_for_factorisation(self, M: np.ndarray) -> np.ndarray:
        """M with a unit diagonal entry on each network node that has no inertance (its row and
        column are zero): positive definite exactly when the massive coordinates' M is, so a
        Cholesky factorisation checks that (the massless nodes are first-order or static
        states, :mod:`ridecomfort.state_space`).

        Parameters
        ----------
        M : ndarray
            Mass matrix [kg, kg m, kg m^2], batch + (n, n).
        """
        if not self.networks:
            return M
        index = {d: i for i, d in enumerate(self.dofs)}
        idx = np.array([index[n] for n in self.internal_dofs], dtype=int)
        d = np.diagonal(M, axis1=-2, axis2=-1)[..., idx]
        if not np.any(d == 0):
            return M
        M = M.copy()
        M[..., idx, idx] += (d == 0)
        return M

    def validate(self, mats: Matrices | None = None) -> Matrices:
        """Check that the model is a passive mechanical system and return its matrices.

        M must be symmetric positive definite, C and K symmetric positive semidefinite; raises
        :class:`UnstableModelError` otherwise. (A free motion, K phi = 0, such as the vehicle's
        fore-aft translation, is allowed: for struts with k >= 0, K phi = 0 implies
        k (a . phi) = 0 for every strut, so phi^T Kf = 0 and the road cannot force it.)

        Parameters
        ----------
        mats : Matrices or None
            Matrices already assembled (default: assemble them).
        """
        mats = mats if mats is not None else self.matrices()
        for label, X in (("mass", mats.M), ("damping", mats.C), ("stiffness", mats.K)):
            if not np.allclose(X, np.swapaxes(X, -1, -2), rtol=1e-12, atol=0.0):
                raise UnstableModelError(f"{self.name}: {label} matrix is not symmetric")
        try:
            np.linalg.cholesky(self.mass_for_factorisation(mats.M))
        except np.linalg.LinAlgError:
            raise UnstableModelError(f"{self.name}: mass matrix is not positive definite; "
                                     "check masses, inertias and inertances") from None
        for label, X in (("damping", mats.C), ("stiffness", mats.K)):
            w = np.linalg.eigvalsh(X)
            scale = np.max(np.abs(w), axis=-1, keepdims=True)
            if np.any(w < -1e-9 * scale):
                raise UnstableModelError(f"{self.name}: {label} matrix is not positive "
                                         "semidefinite; check for negative values")
        return mats


def first_order_form(mats: Matrices):
    """(A, B) of x' = A x + B u with x = (q, q') for ``M q'' + C q' + K q = Kf u`` (eq. 50-52).

    A = [[0, I], [-M^-1 K, -M^-1 C]], B = [0; M^-1 Kf], by solves with M (no explicit inverse).
    The thesis's plain form, for models without network nodes or road rates (the tests check
    the time engine against it); the engines use :mod:`ridecomfort.state_space`, which also
    takes those.
    Raises ValueError if the road also enters through rates (Cf or Mf non-zero), which this
    plain form cannot carry.

    Parameters
    ----------
    mats : Matrices
        The second-order matrices, from :meth:`LinearModel.matrices`.
    """
    if np.any(mats.Cf) or np.any(mats.Mf):
        raise ValueError("road-rate forcing (tyre damping or inerters to the road) has no "
                         "plain (A, B) form; use the second-order matrices")
    n = mats.M.shape[-1]
    batch = mats.M.shape[:-2]
    Minv_K = np.linalg.solve(mats.M, mats.K)
    Minv_C = np.linalg.solve(mats.M, mats.C)
    Minv_Kf = np.linalg.solve(mats.M, mats.Kf)
    A = np.zeros(batch + (2 * n, 2 * n))
    A[..., :n, n:] = np.eye(n)
    A[..., n:, :n] = -Minv_K
    A[..., n:, n:] = -Minv_C
    B = np.zeros(batch + (2 * n, mats.Kf.shape[-1]))
    B[..., n:, :] = Minv_Kf
    return A, B


def _scalar(value) -> np.ndarray:
    """Broadcast a per-configuration value against (n, n) or (n, m) blocks."""
    arr = np.asarray(value, dtype=float)
    return arr[..., None, None]


def with_inputs(model: LinearModel, positions) -> LinearModel:
    """The same model with its road inputs moved to ``positions`` [m behind the first axle].

    Parameters
    ----------
    model : LinearModel
        The model.
    positions : sequence of float
        New positions of its road inputs [m behind the first axle], in their order.
    """
    positions = [float(p) for p in positions]
    if len(positions) != len(model.road_inputs):
        raise ValueError(f"{model.name} has {len(model.road_inputs)} road inputs, got {len(positions)}")
    return replace(model, road_inputs=tuple(RoadInput(r.name, p)
                                            for r, p in zip(model.road_inputs, positions)))
