"""One-port mechanical networks of springs, dampers and inerters (issue 14, foundation).

A *network* is a series-parallel composition, to any depth, of the three ideal two-terminal
elements of Smith's force-current analogy (M. C. Smith, "Synthesis of mechanical networks: the
inerter", IEEE Trans. Automatic Control 47(10), 1648-1662, 2002):

* :class:`Spring` ``k`` [N/m]: F = k x, dynamic stiffness Z(s) = k;
* :class:`Damper` ``c`` [N s/m]: F = c x', Z(s) = c s;
* :class:`Inerter` ``b`` [kg]: F = b x'', Z(s) = b s^2 (thesis section 2.3; eq. 6 uses it);

with x the relative displacement of the two terminals. :class:`Parallel` branches add their
dynamic stiffnesses, :class:`Series` branches add their reciprocals. Z(s) is force per relative
displacement [N/m]; Smith's admittance is Y(s) = Z(s)/s.

Each value is a number [SI] or a parameter name / arithmetic expression (``"k_s"``,
``"2 * c_s"``) in the grammar of :mod:`ridecomfort.vehicles.expressions`, evaluated with a
values mapping; arrays broadcast (a batch of configurations, a frequency grid).

The text form, used on command lines and in vehicle files, is the constructor calls in lower
case, e.g. the series inerter S4 ``parallel(spring(k_s), series(damper(c_s), inerter(b_s)))``.
It is parsed by :func:`parse_network` with :func:`ast.parse` and a whitelist (never ``eval``);
``str(network)`` gives it back and parses to an equal network.

Presets (:func:`smith_layout`, :func:`ning_device`, :func:`maxwell`) and their sources:

* Smith's eight layouts S1-S8 (M. C. Smith and F.-C. Wang, "Performance benefits in passive
  vehicle suspensions employing inerters", Vehicle System Dynamics 42(4), 235-257, 2004; thesis
  Fig. 2.12). The thesis (section 2.3) states: six of the eight contain an inerter; S3 is the
  parallel and S4 the series inerter; S4's damper-inerter midpoint is not located by any force,
  so S5-S8 add *centring springs* for the damper and the inerter, equal in S5 (and S7) and of
  different stiffness in S6 (and S8); S7-S8 differ from S5-S6 by a spring connected in series.
  A centring spring of a series damper-inerter can only span the damper or the inerter (the
  midpoint's only neighbours in a one-port), which fixes the topologies below. S1 is the
  conventional strut; S2 the conventional strut with a spring in series with its damper
  (a Maxwell branch). NOTE: the layouts of S2 and S5-S8 are built from that description; the
  paper's figure itself could not be consulted here (see the project's notes).
* Kuhnert et al.'s isolator (thesis Fig. 2.14, eq. 6-8) is S3: m x'' = -b (x''-x0'') -
  c (x'-x0') - k (x-x0).
* Ning et al.'s variable-inertance device (thesis Fig. 2.17): an inerter b1 in parallel with an
  inerter b2 in series with a damper c. Its equivalent inertance is thesis eq. 9,
  b_eqv = b1 + b2 c^2 / (c^2 + b2^2 omega^2) (the thesis prints ``b^2``; b2 is meant, as the
  network gives), falling from b1 + b2 (locked damper) to b1 (free damper).

:func:`realise` turns a network into nodes and parallel k-c-b struts for the engines: node 0 is
terminal 1, node 1 terminal 2, nodes 2... are internal; an internal node touched by no inerter is
*massless* (a damper on it makes it a first-order state; springs only make it a static node).
The engines do not use this module yet (issue 14).
"""
from __future__ import annotations

import ast
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Mapping

import numpy as np

from .errors import RideComfortError
from .vehicles import expressions
from .vehicles.expressions import ExpressionError

__all__ = [
    "Spring", "Damper", "Inerter", "Parallel", "Series", "Strut", "InternalNode", "Realisation",
    "parse_network", "dynamic_stiffness", "symbolic_dynamic_stiffness", "equivalent_inertance",
    "transmissibility",
    "realise", "smith_layout", "ning_device", "maxwell", "SMITH_LAYOUTS", "parameter_names",
]

#: Longest network text accepted [characters].
MAX_TEXT = 4000
#: Deepest nesting of parallel/series accepted [levels].
MAX_DEPTH = 40


# ------------------------------------------------------------------ values
def _value(value):
    """A checked element value: a float >= 0 or normalised expression text."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str, np.integer,
                                                          np.floating)):
        raise RideComfortError(f"an element value must be a number or a parameter expression, "
                               f"got {value!r}")
    if not isinstance(value, str):
        v = float(value)
        if not math.isfinite(v):
            raise RideComfortError(f"element value {value!r} is not a finite number")
        if v < 0:
            raise RideComfortError(f"element value {v!r} is negative: a network of springs, "
                                   f"dampers and inerters is passive only with values >= 0")
        return v
    expr = _expression(value.strip())
    tree = expr.tree
    if isinstance(tree, ast.Constant):
        return _value(float(tree.value))
    if isinstance(tree, ast.UnaryOp) and isinstance(tree.operand, ast.Constant):
        return _value(float(expr.evaluate({})))
    return ast.unparse(tree)


@lru_cache(maxsize=1024)
def _expression(text: str) -> expressions.Expression:
    try:
        return expressions.parse(text)
    except ExpressionError as exc:
        raise RideComfortError(f"element value: {exc}") from None


def _text(value) -> str:
    return repr(value) if isinstance(value, float) else value


def _evaluate(value, values: Mapping, what: str, backend=expressions.NUMPY):
    if isinstance(value, float):
        return value
    try:
        out = _expression(value).evaluate(values, backend)
    except ExpressionError as exc:
        raise RideComfortError(f"{what}: {exc}") from None
    if backend is expressions.NUMPY:
        arr = np.asarray(out, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise RideComfortError(f"{what} is not finite")
        if np.any(arr < 0):
            raise RideComfortError(f"{what} is negative: a network is passive only with "
                                   f"values >= 0")
    return out


# ------------------------------------------------------------------ elements
class _Network:
    """Shared behaviour of networks (text form)."""

    def __str__(self) -> str:
        if isinstance(self, _Element):
            return f"{self.kind}({_text(self.value)})"
        return f"{self.kind}({', '.join(str(b) for b in self.branches)})"


@dataclass(frozen=True)
class _Element(_Network):
    value: object

    def __post_init__(self):
        object.__setattr__(self, "value", _value(self.value))


@dataclass(frozen=True, eq=True)
class Spring(_Element):
    """A linear spring: force k x, Z(s) = k.

    Attributes
    ----------
    value : float or str
        Stiffness k [N/m], or a parameter expression for it.
    """

    kind = "spring"


@dataclass(frozen=True, eq=True)
class Damper(_Element):
    """A linear viscous damper: force c x', Z(s) = c s.

    Attributes
    ----------
    value : float or str
        Damping coefficient c [N s/m], or a parameter expression for it.
    """

    kind = "damper"


@dataclass(frozen=True, eq=True)
class Inerter(_Element):
    """An ideal inerter (Smith 2002): force b x'', Z(s) = b s^2.

    Attributes
    ----------
    value : float or str
        Inertance b [kg], or a parameter expression for it.
    """

    kind = "inerter"


_ELEMENTS = {"spring": Spring, "damper": Damper, "inerter": Inerter}


def _branches(kind, branches):
    if len(branches) == 1 and isinstance(branches[0], (list, tuple)):
        branches = tuple(branches[0])
    if len(branches) < 2:
        raise RideComfortError(f"{kind}() needs at least two branches, got {len(branches)}")
    for b in branches:
        if not isinstance(b, _Network):
            raise RideComfortError(f"a branch of {kind}() must be a network, got {b!r}")
    return tuple(branches)


class _Composite(_Network):
    """Shared behaviour of :class:`Parallel` and :class:`Series` (immutable, compared by value)."""

    __slots__ = ("branches",)

    def __init__(self, *branches):
        object.__setattr__(self, "branches", _branches(self.kind, branches))

    def __setattr__(self, name, value):
        raise AttributeError(f"{type(self).__name__} is immutable")

    def __eq__(self, other):
        return type(other) is type(self) and other.branches == self.branches

    def __hash__(self):
        return hash((self.kind, self.branches))

    def __repr__(self):
        return f"{type(self).__name__}{self.branches!r}"


class Parallel(_Composite):
    """Branches between the same two terminals: Z(s) = sum of the branches' Z(s).

    Parameters
    ----------
    *branches : Spring, Damper, Inerter, Parallel or Series
        At least two networks.
    """

    kind = "parallel"
    __slots__ = ()


class Series(_Composite):
    """Branches end to end: 1/Z(s) = sum of the branches' 1/Z(s).

    A number 0 in series (the branch transmits no force) and an internal node joined by
    inerters only (a free mode of that node) are refused.

    Parameters
    ----------
    *branches : Spring, Damper, Inerter, Parallel or Series
        At least two networks.
    """

    kind = "series"
    __slots__ = ()

    def __init__(self, *branches):
        super().__init__(*branches)
        for b in self.branches:
            if isinstance(b, _Element) and b.value == 0.0:
                raise RideComfortError(f"{b} in {self} is zero: a zero in series transmits no "
                                       f"force, leave the branch out")
        realise(self)            # refuses an internal node joined by inerters only


# ------------------------------------------------------------------ text form
def parse_network(text) -> _Network:
    """The network written as text, e.g. ``parallel(spring(k_s), series(damper(c_s),
    inerter(b_s)))``; a network object is returned unchanged.

    Parsed with :func:`ast.parse` and a whitelist of the five constructors (never ``eval``);
    element values follow :func:`ridecomfort.vehicles.expressions.parse`. Raises
    :class:`RideComfortError` naming the offending part.

    Parameters
    ----------
    text : str or Spring or Damper or Inerter or Parallel or Series
        The network's text form (element values in SI units: k [N/m], c [N s/m], b [kg]).
    """
    if isinstance(text, _Network):
        return text
    if not isinstance(text, str):
        raise RideComfortError(f"a network must be text such as 'parallel(spring(k), "
                               f"damper(c))', got {text!r}")
    if len(text) > MAX_TEXT:
        raise RideComfortError(f"network text longer than {MAX_TEXT} characters")
    source = text.strip()
    try:
        with expressions._PARSE_LOCK:      # the same CPython gh-106905 guard as expressions
            tree = ast.parse(source, mode="eval").body
    except (SyntaxError, ValueError, RecursionError, MemoryError):
        raise RideComfortError(f"{text!r} is not a network (write e.g. "
                               f"'parallel(spring(k), damper(c))')") from None
    return _build(tree, source, 0)


def _build(node, source: str, depth: int) -> _Network:
    part = ast.get_source_segment(source, node) or type(node).__name__
    if depth > MAX_DEPTH:
        raise RideComfortError(f"network {source!r} is nested deeper than {MAX_DEPTH} levels")
    if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
            and node.func.id in ("spring", "damper", "inerter", "parallel", "series")):
        raise RideComfortError(f"{part!r} in {source!r} is not spring(...), damper(...), "
                               f"inerter(...), parallel(...) or series(...)")
    name = node.func.id
    if node.keywords:
        raise RideComfortError(f"{part!r}: {name}() takes no keyword arguments")
    if any(isinstance(a, ast.Starred) for a in node.args):
        raise RideComfortError(f"{part!r}: {name}() takes no starred arguments")
    if name in _ELEMENTS:
        if len(node.args) != 1:
            raise RideComfortError(f"{part!r}: {name}() takes one value, got {len(node.args)}")
        arg = node.args[0]
        if isinstance(arg, ast.Call) and isinstance(arg.func, ast.Name) \
                and arg.func.id in ("spring", "damper", "inerter", "parallel", "series"):
            raise RideComfortError(f"{part!r}: the value of {name}() is a number or a "
                                   f"parameter expression, not a network")
        try:
            return _ELEMENTS[name](ast.get_source_segment(source, arg))
        except RideComfortError as exc:
            raise RideComfortError(f"{part!r}: {exc}") from None
    branches = [_build(a, source, depth + 1) for a in node.args]
    try:
        return (Parallel if name == "parallel" else Series)(*branches)
    except RideComfortError as exc:
        raise RideComfortError(f"{part!r}: {exc}") from None


def parameter_names(network) -> frozenset:
    """The parameter names a network's values use.

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network (object or text form).
    """
    network = parse_network(network)
    if isinstance(network, _Element):
        return frozenset() if isinstance(network.value, float) \
            else _expression(network.value).names
    return frozenset().union(*(parameter_names(b) for b in network.branches))


# ------------------------------------------------------------------ dynamic stiffness
def dynamic_stiffness(network, s, values: Mapping | None = None):
    """The network's dynamic stiffness Z(s) [N/m]: force per relative displacement.

    Spring k, damper c s, inerter b s^2; parallel branches add, series branches add
    reciprocals (Smith 2002). Parameter values and ``s`` broadcast against each other. A series
    branch with a branch of Z = 0 (e.g. a damper at s = 0) gives 0; a lossless series
    resonance (1/Z summing to 0) gives an infinite value. A value of 0 on an element in series
    (evaluated) is refused, as are negative values.

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network (object or text form).
    s : complex or array_like
        Laplace variable [rad/s], e.g. ``1j * omega``.
    values : Mapping of str to float or array_like, optional
        Parameter name to value [SI unit of the element: N/m, N s/m, kg].
    """
    network = parse_network(network)
    s = np.asarray(s, dtype=complex)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _z(network, s, values or {}, False)


def _z(net, s, values, in_series):
    if isinstance(net, _Element):
        v = _evaluate(net.value, values, str(net))
        if in_series and np.any(np.asarray(v) == 0):
            raise RideComfortError(f"{net} is zero in a series branch: a zero in series "
                                   f"transmits no force, leave the branch out")
        power = {"spring": 0, "damper": 1, "inerter": 2}[net.kind]
        return v * s ** power if power else v + 0 * s
    parts = [_z(b, s, values, isinstance(net, Series)) for b in net.branches]
    if isinstance(net, Parallel):
        return sum(parts[1:], parts[0])
    parts = np.broadcast_arrays(*parts)
    zero = np.zeros(parts[0].shape, dtype=bool)
    inverse = np.zeros(parts[0].shape, dtype=complex)
    for p in parts:
        zero |= p == 0
        inverse += 1 / np.where(p == 0, 1, p)
    return np.where(zero, 0, 1 / inverse)


def equivalent_inertance(network, omega, values: Mapping | None = None):
    """The equivalent inertance Re(Z(j omega)) / (-omega^2) [kg] (Ning et al.; thesis eq. 9).

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network (object or text form).
    omega : float or array_like
        Angular frequency [rad/s], non-zero.
    values : Mapping of str to float or array_like, optional
        Parameter name to value [SI unit of the element].
    """
    omega = np.asarray(omega, dtype=float)
    if np.any(omega == 0):
        raise RideComfortError("equivalent inertance needs omega [rad/s] != 0")
    return dynamic_stiffness(network, 1j * omega, values).real / (-omega ** 2)


def transmissibility(network, m, omega, values: Mapping | None = None):
    """X/X0 of a mass m on the network to a moving base: Z(j omega) / (Z(j omega) - m omega^2).

    Thesis eq. 7, Q = Z_I / (Z_m + Z_I), with the impedances (force per velocity) Z_I = Z/(j omega)
    of the network and Z_m = j omega m of the mass; for a parallel spring, damper and inerter
    (S3, eq. 6) it is eq. 8. Where the network's Z is infinite (a lossless series resonance)
    the mass follows the base, X/X0 = 1.

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network between the base (one terminal) and the mass (the other).
    m : float or array_like
        The isolated mass [kg], > 0.
    omega : float or array_like
        Angular frequency [rad/s].
    values : Mapping of str to float or array_like, optional
        Parameter name to value [SI unit of the element: N/m, N s/m, kg].

    Returns
    -------
    complex ndarray
        X/X0 [-] at each omega, broadcast against the values.
    """
    m = np.asarray(m, dtype=float)
    if not np.all(np.isfinite(m)) or np.any(m <= 0):
        raise RideComfortError(f"transmissibility needs a mass m [kg] > 0, got {m!r}")
    omega = np.asarray(omega, dtype=float)
    z = dynamic_stiffness(network, 1j * omega, values)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(np.isinf(z), 1.0 + 0j, z / (z - m * omega ** 2))


def symbolic_dynamic_stiffness(network, s=None):
    """Z(s) [N/m] as a sympy rational function of ``s`` in the parameter symbols (positive).

    Numbers become exact rationals of their decimal text (7961.6 -> 39808/5).

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network (object or text form).
    s : sympy.Symbol, optional
        The Laplace variable [rad/s]; a new symbol ``s`` if omitted.
    """
    import sympy as sp

    network = parse_network(network)
    s = sp.Symbol("s") if s is None else s
    symbols = {n: sp.Symbol(n, positive=True) for n in parameter_names(network)}
    return sp.cancel(sp.together(_zs(network, s, symbols, sp)))


def _symbolic_value(value, symbols: Mapping, what: str):
    """An element value as an exact sympy expression: a number as the rational of its decimal
    text (7961.6 -> 39808/5), an expression evaluated with ``symbols`` (its decimal constants
    made rational too)."""
    import sympy as sp

    if isinstance(value, float):
        return sp.Rational(repr(value))
    out = sp.sympify(_evaluate(value, symbols, what, expressions.SYMPY))
    floats = out.atoms(sp.Float)
    return out.xreplace({f: sp.Rational(repr(float(f))) for f in floats}) if floats else out


def _zs(net, s, symbols, sp):
    if isinstance(net, _Element):
        v = _symbolic_value(net.value, symbols, str(net))
        return v * s ** {"spring": 0, "damper": 1, "inerter": 2}[net.kind]
    parts = [_zs(b, s, symbols, sp) for b in net.branches]
    if isinstance(net, Series):
        return 1 / sp.Add(*[1 / p for p in parts])
    return sp.Add(*parts)


# ------------------------------------------------------------------ realisation
@dataclass(frozen=True)
class Strut:
    """A parallel spring-damper-inerter strut between two nodes of a realisation.

    Attributes
    ----------
    nodes : tuple of int
        The two node indices (0, 1 the terminals; 2... internal).
    springs, dampers, inerters : tuple
        The values in parallel of each kind (numbers [N/m], [N s/m], [kg] or expressions);
        the strut's k, c, b are their sums.
    """

    nodes: tuple
    springs: tuple = ()
    dampers: tuple = ()
    inerters: tuple = ()

    def coefficients(self, values: Mapping | None = None):
        """The strut's (k [N/m], c [N s/m], b [kg]), each the sum of its values.

        Parameters
        ----------
        values : Mapping of str to float or array_like, optional
            Parameter name to value [SI unit of the element].
        """
        values = values or {}
        return tuple(sum((_evaluate(v, values, f"{kind}({_text(v)})") for v in vs), 0.0)
                     for kind, vs in (("spring", self.springs), ("damper", self.dampers),
                                      ("inerter", self.inerters)))

    def symbolic_coefficients(self, symbols: Mapping):
        """The strut's (k [N/m], c [N s/m], b [kg]) as exact sympy expressions, for the
        symbolic derivation (:func:`ridecomfort.symbolic.derive`): numbers as the rationals of
        their decimal text, parameter expressions evaluated with ``symbols``.

        Parameters
        ----------
        symbols : Mapping of str to sympy.Expr
            Parameter name to its symbol or expression [SI unit of the element].
        """
        import sympy as sp

        return tuple(sp.Add(*(_symbolic_value(v, symbols, f"{kind}({_text(v)})") for v in vs))
                     for kind, vs in (("spring", self.springs), ("damper", self.dampers),
                                      ("inerter", self.inerters)))


@dataclass(frozen=True)
class InternalNode:
    """An internal node of a realisation and the kinds of strut that touch it.

    Attributes
    ----------
    index : int
        The node's index (>= 2).
    inertance, damping, stiffness : bool
        Whether an inerter, a damper, a spring touches it.
    """

    index: int
    inertance: bool
    damping: bool
    stiffness: bool

    @property
    def massless(self) -> bool:
        """No inerter touches the node: it has no second-order state."""
        return not self.inertance

    @property
    def first_order(self) -> bool:
        """Massless with a damper: a first-order state (a damper-spring node)."""
        return self.massless and self.damping


@dataclass(frozen=True)
class Realisation:
    """A network as nodes and parallel k-c-b struts (node 0 = terminal 1, node 1 = terminal 2).

    Attributes
    ----------
    n_nodes : int
        Number of nodes, terminals included.
    struts : tuple of Strut
        One strut per connected pair of nodes.
    internal : tuple of InternalNode
        Nodes 2..n_nodes-1 with their flags.
    """

    n_nodes: int
    struts: tuple
    internal: tuple = field(default=())

    def nodal_matrices(self, values: Mapping | None = None):
        """The nodal stiffness K [N/m], damping C [N s/m] and inertance B [kg] matrices.

        Shape ``batch + (n_nodes, n_nodes)``; Z_nodal(s) = K + s C + s^2 B.

        Parameters
        ----------
        values : Mapping of str to float or array_like, optional
            Parameter name to value [SI unit of the element].
        """
        coeffs = [st.coefficients(values) for st in self.struts]
        shape = np.broadcast_shapes(*(np.shape(x) for c in coeffs for x in c))
        mats = [np.zeros(shape + (self.n_nodes, self.n_nodes)) for _ in range(3)]
        for st, cs in zip(self.struts, coeffs):
            i, j = st.nodes
            for m, x in zip(mats, cs):
                m[..., i, i] += x
                m[..., j, j] += x
                m[..., i, j] -= x
                m[..., j, i] -= x
        return tuple(mats)

    def reduced_dynamic_stiffness(self, s, values: Mapping | None = None):
        """Z(s) [N/m] between the terminals: the Schur complement of the internal nodes in
        the nodal dynamic stiffness matrix K + s C + s^2 B.

        Parameters
        ----------
        s : complex or array_like
            Laplace variable [rad/s].
        values : Mapping of str to float or array_like, optional
            Parameter name to value [SI unit of the element].
        """
        k, c, b = self.nodal_matrices(values)
        s = np.asarray(s, dtype=complex)[..., None, None]
        z = k + s * c + s ** 2 * b
        z_tt = z[..., :2, :2]
        if self.n_nodes > 2:
            z_ti, z_ii = z[..., :2, 2:], z[..., 2:, 2:]
            z_tt = z_tt - z_ti @ np.linalg.solve(z_ii, np.swapaxes(z_ti, -1, -2))
        return z_tt[..., 0, 0]


def realise(network) -> Realisation:
    """The network as internal nodes and parallel k-c-b struts, for the engines.

    Node 0 is terminal 1, node 1 terminal 2; each series connection adds internal nodes.
    Struts between the same pair of nodes are merged. An internal node joined by inerters only
    (no spring, no damper: its motion is a free mode) is refused. The node flags are
    structural: an inertance that evaluates to 0 in a batch leaves a flagged node massless for
    that configuration, which an engine must allow for. A node with an inerter and a damper but
    no spring (S4's midpoint) has no restoring force: its position is a free integrator.

    Parameters
    ----------
    network : str or Spring or Damper or Inerter or Parallel or Series
        The network (object or text form).
    """
    network = parse_network(network)
    pairs: dict = {}
    count = [2]
    _connect(network, 0, 1, pairs, count)
    struts = tuple(Strut(nodes, tuple(vs["spring"]), tuple(vs["damper"]),
                         tuple(vs["inerter"])) for nodes, vs in pairs.items())
    internal = []
    for n in range(2, count[0]):
        touching = [st for st in struts if n in st.nodes]
        node = InternalNode(n, any(st.inerters for st in touching),
                            any(st.dampers for st in touching),
                            any(st.springs for st in touching))
        if not (node.damping or node.stiffness):
            raise RideComfortError(f"{network}: an internal node is joined by inerters only "
                                   f"(a free mode); put a spring or a damper on it")
        internal.append(node)
    return Realisation(count[0], struts, tuple(internal))


def _connect(net, a, b, pairs, count):
    if isinstance(net, _Element):
        key = (min(a, b), max(a, b))
        pairs.setdefault(key, {"spring": [], "damper": [], "inerter": []})[net.kind] \
            .append(net.value)
        return
    if isinstance(net, Series):
        nodes = [a] + list(range(count[0], count[0] + len(net.branches) - 1)) + [b]
        count[0] += len(net.branches) - 1
        for branch, n1, n2 in zip(net.branches, nodes, nodes[1:]):
            _connect(branch, n1, n2, pairs, count)
        return
    for branch in net.branches:
        _connect(branch, a, b, pairs, count)


# ------------------------------------------------------------------ presets
#: Smith's layouts (Smith & Wang 2004; thesis Fig. 2.12): name to (text form, description).
SMITH_LAYOUTS = {
    "S1": ("parallel(spring(k), damper(c))", "conventional strut"),
    "S2": ("parallel(spring(k), series(spring(k1), damper(c)))",
           "conventional strut with a spring in series with the damper"),
    "S3": ("parallel(spring(k), damper(c), inerter(b))", "parallel inerter"),
    "S4": ("parallel(spring(k), series(damper(c), inerter(b)))", "series inerter"),
    "S5": ("parallel(spring(k), series(parallel(damper(c), spring(k1)), "
           "parallel(inerter(b), spring(k1))))", "series inerter, equal centring springs"),
    "S6": ("parallel(spring(k), series(parallel(damper(c), spring(k1)), "
           "parallel(inerter(b), spring(k2))))", "series inerter, two centring springs"),
    "S7": ("parallel(spring(k), series(spring(k3), parallel(damper(c), spring(k1)), "
           "parallel(inerter(b), spring(k1))))",
           "S5 with a spring in series"),
    "S8": ("parallel(spring(k), series(spring(k3), parallel(damper(c), spring(k1)), "
           "parallel(inerter(b), spring(k2))))",
           "S6 with a spring in series"),
}


def _substitute(network, names: Mapping):
    if isinstance(network, _Element):
        return type(network)(names.get(network.value, network.value)
                             if isinstance(network.value, str) else network.value)
    return type(network)(*(_substitute(b, names) for b in network.branches))


def smith_layout(name: str, k="k", c="c", b="b", k1="k1", k2="k2", k3="k3"):
    """Smith's suspension layout S1..S8 (Smith & Wang 2004; thesis Fig. 2.12) as a network.

    Each argument is the layout's value: a number [SI] or a parameter expression; the ones a
    layout does not use are ignored. Drawings (terminal 1 above, terminal 2 below)::

        S1          S2              S3               S4
        |--+--|     |---+---|      |--+---+--|       |---+---|
        k     c     k      k1      k  c   b          k       c
        |--+--|     |      c       |--+---+--|       |       b
                    |---+---|                        |---+---|

        S5 / S6                      S7 / S8
        |------+------|              |------+--------|
        |     (c || k1)              |      k3
        k      |                     k     (c || k1)
        |     (b || k1 / k2)         |     (b || k1 / k2)
        |------+------|              |------+--------|

    S5, S7: equal centring springs k1 across the damper and the inerter; S6, S8: k1 across the
    damper, k2 across the inerter; S7, S8: a spring k3 in series (see the module docstring for
    the sources and what is inferred).

    Parameters
    ----------
    name : {"S1", "S2", "S3", "S4", "S5", "S6", "S7", "S8"}
        The layout.
    k : float or str
        Main spring stiffness [N/m].
    c : float or str
        Damping coefficient [N s/m].
    b : float or str
        Inertance [kg].
    k1 : float or str
        Series spring of S2, first centring spring of S5-S8 [N/m].
    k2 : float or str
        Second centring spring of S6, S8 [N/m].
    k3 : float or str
        Series spring of S7, S8 [N/m].
    """
    if name not in SMITH_LAYOUTS:
        raise RideComfortError(f"unknown layout {name!r}; Smith's layouts are "
                               f"{', '.join(SMITH_LAYOUTS)}")
    template = parse_network(SMITH_LAYOUTS[name][0])
    names = {"k": k, "c": c, "b": b, "k1": k1, "k2": k2, "k3": k3}
    return _substitute(template, names)


def ning_device(b1="b1", b2="b2", c="c"):
    """Ning et al.'s variable-inertance device (thesis Fig. 2.17): an inerter b1 in parallel
    with an inerter b2 in series with a damper c; its equivalent inertance is thesis eq. 9::

        |----+-------|
        b1           b2
        |            c
        |----+-------|

    Parameters
    ----------
    b1 : float or str
        Constant inertance [kg].
    b2 : float or str
        Inertance in series with the damper [kg].
    c : float or str
        Damping coefficient of the controllable damper [N s/m].
    """
    return Parallel(Inerter(b1), Series(Inerter(b2), Damper(c)))


def maxwell(k="k", c="c"):
    """A Maxwell element: a spring in series with a damper (a massless internal node)::

        |
        k
        c
        |

    Parameters
    ----------
    k : float or str
        Spring stiffness [N/m].
    c : float or str
        Damping coefficient [N s/m].
    """
    return Series(Spring(k), Damper(c))
