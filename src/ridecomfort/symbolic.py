"""Symbolic equations of motion of any vehicle description by Lagrange's equation (sympy).

An independent derivation of M, C, K, Kf (and Cf, Mf) that does not use the builder's linear
forms (:mod:`ridecomfort.vehicles.builder`): the exact kinematics of the description
(:mod:`ridecomfort.kinematics`: finite rotations, pins, held coordinates) give the kinetic
energy T (each body's centre-of-gravity velocity and pitch rate, and each inerter's
1/2 b d'^2, thesis eq. 12-19), the potential energy V (1/2 k d^2 of every element and tyre,
eq. 20-25) and the dissipation function R (1/2 c d'^2, eq. 26-30). Lagrange's equation (eq. 11),

    d/dt (dT/dq'_r) - dT/dq_r + dR/dq'_r + dV/dq_r = 0,

linearised about the design position (q = 0, u = 0), gives

    M q'' + C q' + K q = Kf u + Cf u' + Mf u''          (eq. 46; Cf, Mf: tyre damping, inerters
                                                        to the road).

The linearised equations are those of the second-order expansion of T - V and R about the
design position. Because every coordinate d vanishes there (d(0) = 0) and T, R are quadratic in
the rates, that expansion is the energy functions of the first-order kinematics, d ~ grad d(0) . q
+ (dd/du) u and v ~ J(0) q': so the exact kinematics are differentiated once at q = 0 and
Lagrange's equation is applied to the energies they give (exactly what the thesis does by hand,
eq. 12-30; :class:`Motion`, :func:`energies` and :func:`lagrange` also take the exact motion, and
``tests/test_symbolic_vehicles.py`` linearises those nonlinear equations to the same matrices).
Gravity is not in V here; its stiffness is :mod:`ridecomfort.gravity`'s.

An element or tyre that is a network (:mod:`ridecomfort.networks`: a ``network`` key in the file
or :meth:`~ridecomfort.vehicles.Vehicle.with_networks`) is realised
(:func:`ridecomfort.networks.realise`): its internal nodes 2, 3, ... become generalised coordinates
after the body ones, named ``"NAME: node i"`` as the numeric model's ``internal_dofs``; node 0 is
the element's coordinate d (a tyre's includes the road input), node 1 is 0, and each link, a
parallel k-c-b strut between nodes i and j, adds 1/2 k (x_i - x_j)^2 to V, 1/2 c (x_i' - x_j')^2
to R and 1/2 b (x_i' - x_j')^2 to T (Smith 2002's force-current analogy). A massless node gives a
zero row of M. The printed reports add each network's dynamic stiffness Z(s)
(:func:`ridecomfort.networks.symbolic_dynamic_stiffness`) as N(s)/D(s).

:func:`derive` takes a few seconds for the 14-DOF truck (4 s here; the thesis's hand-written
energies take as long) and is cached per description text;
:func:`numeric` evaluates it through :func:`sympy.lambdify`.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Mapping

import numpy as np
import sympy as sp

from . import networks as _networks
from .kinematics import ExactKinematics, KeyedDescription, exact_kinematics
from .vehicles.catalog import DEFAULT_VEHICLE, load

__all__ = ["SymbolicModel", "SymbolicNetwork", "Motion", "energies", "lagrange", "derive", "numeric", "entries",
           "text_report", "latex_document", "geometric_stiffness"]


@dataclass(frozen=True, eq=False)
class SymbolicNetwork:
    """An element or tyre of a vehicle that is a network (:mod:`ridecomfort.networks`), as the
    derivation takes it.

    Attributes
    ----------
    name : str
        The element's or tyre's name.
    text : str
        The network's text form.
    nodes : tuple of str
        Its internal-node coordinates ``"NAME: node i"`` (as the numeric model's
        ``internal_dofs``), nodes 2, 3, ... of :func:`ridecomfort.networks.realise`.
    s : sympy.Symbol
        The Laplace variable [rad/s].
    Z : sympy.Expr
        Its dynamic stiffness Z(s) [N/m] (force per relative displacement) as N(s)/D(s), a
        rational function of s in the parameter symbols
        (:func:`ridecomfort.networks.symbolic_dynamic_stiffness`).
    """

    name: str
    text: str
    nodes: tuple
    s: sp.Symbol
    Z: sp.Expr


@dataclass(frozen=True, eq=False)
class SymbolicModel:
    """The symbolic equations of motion of a vehicle.

    Attributes
    ----------
    name, title : str
        The vehicle's name and description.
    coordinates, inputs : tuple of str
        Names of the generalised coordinates q [m or rad] and road inputs u [m]; the internal
        nodes of network elements follow the body coordinates (``"NAME: node i"`` [m]).
    t : sympy.Dummy
        Time [s] (a Dummy, distinct from any parameter named ``t``).
    q, u : tuple of sympy functions of t
        The coordinates [m or rad] and road inputs [m] as functions of time.
    params : dict name -> sympy.Symbol
        The independent parameters, each standing for its value [SI unit of its kind]
        (derived ones appear as their expressions).
    T, V, R : sympy.Expr
        Kinetic energy [J], potential energy [J] and dissipation function [W] of the
        linearised kinematics (see the module docstring).
    equations : sympy.Matrix
        Left-hand sides of Lagrange's equation (eq. 11), one per coordinate [N or N m].
    M, C, K : sympy.Matrix
        Mass [kg, kg m, kg m^2], damping [N s/m, N s, N m s] and stiffness [N/m, N, N m]
        matrices (eq. 47-49; units by the coordinates' kinds).
    Kf, Cf, Mf : sympy.Matrix
        Road-forcing matrices on u, u', u'' [N/m, N s/m, kg per unit of input].
    kinematics : ExactKinematics
        The exact kinematics the derivation started from.
    networks : dict name -> SymbolicNetwork
        The elements and tyres that are networks, in the order of their nodes in q.
    """

    name: str
    title: str
    coordinates: tuple
    inputs: tuple
    t: sp.Symbol
    q: tuple
    u: tuple
    params: dict
    T: sp.Expr
    V: sp.Expr
    R: sp.Expr
    equations: sp.Matrix
    M: sp.Matrix
    C: sp.Matrix
    K: sp.Matrix
    Kf: sp.Matrix
    Cf: sp.Matrix
    Mf: sp.Matrix
    kinematics: ExactKinematics
    networks: dict = field(default_factory=dict)


def _first_order(expr, variables):
    """``expr``'s first-order Taylor expansion about variables = 0 (its value there dropped:
    every coordinate and position is taken relative to the design position)."""
    zero = {v: 0 for v in variables}
    return sum((sp.diff(expr, v).xreplace(zero) * v for v in variables), sp.Integer(0))


def _coefficients(expressions: sp.Matrix, variables) -> sp.Matrix:
    """Jacobian of expressions that are linear in ``variables`` (their coefficient matrix)."""
    return sp.Matrix([[sp.expand(sp.diff(e, v)) for v in variables] for e in expressions])


def derive(vehicle=DEFAULT_VEHICLE) -> SymbolicModel:
    """Derive the linearised equations of motion of ``vehicle`` by Lagrange's equation.

    Parameters
    ----------
    vehicle : str, Path or Vehicle
        A built-in name, a description file's path or a :class:`~ridecomfort.vehicles.Vehicle`
        (default: the thesis truck).

    Returns
    -------
    SymbolicModel
        Cached per description text: later calls for the same file return the same object.
    """
    d = load(vehicle).description
    if not d.text:                                 # built in code: nothing to key a cache on
        return _derive(exact_kinematics(d), d.title)
    return _derive_cached(KeyedDescription(d))


@lru_cache(maxsize=16)
def _derive_cached(keyed: KeyedDescription) -> SymbolicModel:
    d = keyed.description
    return _derive(exact_kinematics(d), d.title)


def energies(kin: ExactKinematics, motion) -> tuple:
    """Kinetic energy T [J], potential energy V [J] and dissipation function R [W] of a vehicle
    (thesis eq. 12-30 generalised).

    Parameters
    ----------
    kin : ExactKinematics
        The vehicle's exact kinematics.
    motion : Motion
        Maps a kinematic expression of q and u (a position [m], angle [rad] or element
        coordinate [m]) to the function of time it is along the motion: the first-order
        expansion (what :func:`derive` uses) or the exact expression of q(t), u(t).

    Returns
    -------
    (T, V, R) : sympy.Expr
        ``T = sum 1/2 m |v_cg|^2 + 1/2 I theta'^2 + sum 1/2 b d'^2``, ``V = sum 1/2 k d^2``,
        ``R = sum 1/2 c d'^2`` over bodies and over elements and tyres. A network element
        contributes its links instead: on the node positions x_0 = d, x_1 = 0 and x_n its
        internal-node coordinates, each link (i, j) adds 1/2 b (x_i' - x_j')^2 to T,
        1/2 k (x_i - x_j)^2 to V and 1/2 c (x_i' - x_j')^2 to R.
    """
    t = motion.time
    half = sp.Rational(1, 2)
    T = V = R = sp.Integer(0)
    for body, cg in kin.cg.items():
        vx, vz = (sp.diff(motion(x), t) for x in cg)
        T += half * kin.mass[body] * (vx**2 + vz**2) + half * kin.pitch_inertia[body] \
            * sp.diff(motion(kin.pitch[body]), t)**2                    # eq. 12, 14, 16-18
    for name, stroke in kin.strokes.items():
        dq = motion(stroke)
        if name in motion.networks:
            realisation, nodes = motion.networks[name]
            x = [dq, sp.Integer(0), *(motion(n) for n in nodes)]
            for strut in realisation.struts:
                k, c, b = strut.symbolic_coefficients(kin.values)
                i, j = strut.nodes
                dx = x[i] - x[j]
                dv = sp.diff(dx, t)
                T += half * b * dv**2
                V += half * k * dx**2
                R += half * c * dv**2
            continue
        k, c, b = kin.laws[name]
        dv = sp.diff(dq, t)
        T += half * b * dv**2                                           # inerters, eq. 13, 15
        V += half * k * dq**2                                           # eq. 20-24
        R += half * c * dv**2                                           # eq. 26-29
    return T, V, R


class Motion:
    """Kinematic expressions of q and u as functions of time, exactly or to first order about
    the design position q = u = 0: calling it on an expression gives the function of t.

    Parameters
    ----------
    kin : ExactKinematics
        The vehicle's exact kinematics (its coordinates and inputs).
    first_order : bool
        Expand every expression to first order first (the linearised equations need no more,
        see the module docstring); False keeps the exact, nonlinear expressions.

    Attributes
    ----------
    time : sympy.Dummy
        Time [s] (a Dummy: a parameter may be called t).
    q, u : tuple of sympy functions of time
        The coordinates [m or rad] (the body coordinates, then the internal nodes of the
        network elements) and road inputs [m].
    coordinates : tuple of sympy.Symbol
        The symbols q stands for: ``kin.coordinates`` and the network nodes [m or rad].
    networks : dict name -> (Realisation, tuple of sympy.Symbol)
        Each network element's or tyre's realisation (:func:`ridecomfort.networks.realise`)
        and the symbols of its internal nodes 2, 3, ..., named ``"NAME: node i"`` [m].
    """

    def __init__(self, kin: ExactKinematics, first_order: bool):
        self.time = sp.Dummy("t")
        self.networks = {}
        for name in kin.strokes:                  # elements, then tyres: the builder's order
            if name in kin.networks:
                realisation = _networks.realise(kin.networks[name])
                self.networks[name] = (realisation, tuple(
                    sp.Symbol(f"{name}: node {n.index}") for n in realisation.internal))
        self.coordinates = (*kin.coordinates,
                            *(s for _, nodes in self.networks.values() for s in nodes))
        self.q = tuple(sp.Function(s.name)(self.time) for s in self.coordinates)
        self.u = tuple(sp.Function(s.name)(self.time) for s in kin.inputs)
        self.variables = (*self.coordinates, *kin.inputs)
        self.to_time = dict(zip(self.variables, (*self.q, *self.u)))
        self.first_order = first_order

    def __call__(self, expr):
        if self.first_order:
            expr = _first_order(expr, self.variables)
        return sp.sympify(expr).xreplace(self.to_time)


def lagrange(T, V, R, motion) -> sp.Matrix:
    """Left-hand sides of Lagrange's equation (eq. 11) [N or N m], one per coordinate:
    d/dt (dL/dq'_r) - dL/dq_r + dR/dq'_r with L = T - V (the road acts through T, V and R).

    Parameters
    ----------
    T, V, R : sympy.Expr
        Kinetic [J] and potential [J] energy and dissipation function [W] (:func:`energies`).
    motion : Motion
        The motion they were written along (gives q(t) and the time).
    """
    t, q = motion.time, motion.q
    L = T - V
    return sp.Matrix([sp.diff(sp.diff(L, sp.diff(x, t)), t) - sp.diff(L, x)
                      + sp.diff(R, sp.diff(x, t)) for x in q])


def _derive(kin: ExactKinematics, title: str) -> SymbolicModel:
    motion = Motion(kin, first_order=True)
    t, q, u = motion.time, motion.q, motion.u
    names = [s.name for s in motion.coordinates]
    inputs = [s.name for s in kin.inputs]
    T, V, R = energies(kin, motion)
    equations = lagrange(T, V, R, motion)
    qd = [x.diff(t) for x in q]
    qdd = [x.diff(t, 2) for x in q]
    ud = [x.diff(t) for x in u]
    udd = [x.diff(t, 2) for x in u]
    M, C, K = (_coefficients(equations, v) for v in (qdd, qd, q))
    U0, U1, U2 = (_coefficients(equations, v) for v in (u, ud, udd))
    # sanity of the form: nothing but these six terms (no constants, no products)
    rest = sp.expand(equations - M * sp.Matrix(qdd) - C * sp.Matrix(qd) - K * sp.Matrix(q)
                     - U0 * sp.Matrix(u) - U1 * sp.Matrix(ud) - U2 * sp.Matrix(udd))
    if any(e != 0 for e in rest):  # pragma: no cover - would be a derivation error
        raise AssertionError("equations of motion are not of the form "
                             "M q'' + C q' + K q + U u + U' u' + U'' u''")
    s = sp.Symbol("s")
    nets = {name: SymbolicNetwork(name, str(kin.networks[name]), tuple(n.name for n in nodes), s,
                                  _readable(_networks.symbolic_dynamic_stiffness(
                                      kin.networks[name], s), s))
            for name, (_, nodes) in motion.networks.items()}
    return SymbolicModel(kin.name, title, tuple(names), tuple(inputs), t, q, u,
                         dict(kin.symbols), T, V, R, equations, M, C, K, -U0, -U1, -U2, kin,
                         nets)


def _readable(z, s):
    """Z(s) as N(s)/D(s), numerator and denominator each collected in powers of s."""
    num, den = sp.fraction(sp.cancel(sp.together(z)))
    num, den = (sp.collect(sp.expand(p), s) for p in (num, den))
    return num if den == 1 else sp.Mul(num, sp.Pow(den, -1), evaluate=False)


_NUMERIC = ("M", "C", "K", "Kf", "Cf", "Mf")


@lru_cache(maxsize=16)
def _lambdified_cached(keyed: KeyedDescription):
    return _lambdify(_derive_cached(keyed))


def _lambdify(sm: SymbolicModel):
    args = list(sm.params.values())
    return sp.lambdify(args, [getattr(sm, n) for n in _NUMERIC], modules="numpy", cse=True)


def numeric(params: Mapping[str, float], vehicle=DEFAULT_VEHICLE) -> tuple[np.ndarray, ...]:
    """Evaluate the symbolic M, C, K, Kf, Cf, Mf of ``vehicle`` for one parameter set.

    Parameters
    ----------
    params : mapping
        Scalar values of the independent parameters by name in SI units (e.g.
        ``vehicle.parameters()``, a :class:`ridecomfort.parameters.ParameterSet`).
    vehicle : str, Path or Vehicle
        As for :func:`derive`.

    Returns
    -------
    (M, C, K, Kf, Cf, Mf) : ndarray
        Shapes (n, n) x 3 and (n, m) x 3 for n coordinates and m road inputs
        [kg | kg m | kg m^2, N s/m ..., N/m ...; per unit of input for Kf, Cf, Mf].
    """
    sm = derive(vehicle)
    missing = [n for n in sm.params if n not in params]
    if missing:
        raise KeyError(f"parameters missing for the symbolic model: {', '.join(missing)}")
    d = load(vehicle).description
    f = _lambdified_cached(KeyedDescription(d)) if d.text else _lambdify(sm)
    values = [float(params[name]) for name in sm.params]
    return tuple(np.asarray(m, dtype=float) for m in f(*values))


# ------------------------------------------------------------------------------------ printing
_MATRICES = {"M": "mass matrix", "C": "damping matrix", "K": "stiffness matrix",
             "Kf": "road-forcing stiffness matrix on u", "Cf": "road-forcing damping matrix on u'",
             "Mf": "road-forcing inertance matrix on u''"}


def _shown(sm: SymbolicModel) -> dict:
    """The matrices to print: M, C, K, Kf always; Cf and Mf where the vehicle has them."""
    return {n: title for n, title in _MATRICES.items()
            if n in ("M", "C", "K", "Kf") or not getattr(sm, n).is_zero_matrix}


def _plain(expr, sm: SymbolicModel):
    return sp.factor_terms(sp.collect(sp.expand(expr), list(sm.params.values())))


def entries(name: str, vehicle=DEFAULT_VEHICLE) -> list[tuple[str, str, sp.Expr]]:
    """Non-zero entries (row label, column label, expression) of one matrix of ``vehicle``.

    Symmetric matrices (M, C, K) list the upper triangle only.

    Parameters
    ----------
    name : {"M", "C", "K", "Kf", "Cf", "Mf"}
        The matrix.
    vehicle : str, Path or Vehicle
        As for :func:`derive`.
    """
    sm = derive(vehicle)
    mat = getattr(sm, name)
    road = name in ("Kf", "Cf", "Mf")
    cols = sm.inputs if road else sm.coordinates
    out = []
    for i, row in enumerate(sm.coordinates):
        for j, col in enumerate(cols):
            if not road and j < i:
                continue
            e = mat[i, j]
            if e != 0:
                out.append((row, col, _plain(e, sm)))
    return out


def _equation(sm: SymbolicModel) -> str:
    rhs = " + ".join(f"{n} {s}" for n, s in (("Kf", "u"), ("Cf", "u'"), ("Mf", "u''"))
                     if n in _shown(sm))
    return f"M q'' + C q' + K q = {rhs}"


def text_report(vehicle=DEFAULT_VEHICLE) -> str:
    """The matrices of ``vehicle`` as readable text: one line per non-zero entry.

    Parameters
    ----------
    vehicle : str, Path or Vehicle
        As for :func:`derive`.
    """
    sm = derive(vehicle)
    lines = [f"{sm.name} ({len(sm.coordinates)} DOF)" + (f": {sm.title}" if sm.title else ""),
             f"Equations of motion {_equation(sm)}, derived symbolically by Lagrange's",
             "equation (thesis eq. 11) from the kinetic, potential and dissipation functions of "
             "the description's",
             "exact kinematics, linearised about the design position.",
             "q = (" + ", ".join(sm.coordinates) + ")",
             "u = (" + ", ".join(sm.inputs) + ")", ""]
    if sm.networks:
        lines.append("Networks: dynamic stiffness Z(s) [N/m], force per relative displacement, "
                     "s the Laplace")
        lines.append("variable [rad/s]; internal nodes are coordinates of q [m]")
        for net in sm.networks.values():
            nodes = f"  (q: {', '.join(net.nodes)})" if net.nodes else ""
            lines.append(f"  {net.name} = {net.text}{nodes}")
            lines.append(f"  Z[{net.name}](s) = {sp.sstr(net.Z)}")
        lines.append("")
    for name, title in _shown(sm).items():
        sym = "  (symmetric: upper triangle)" if name in ("M", "C", "K") else ""
        lines.append(f"{name}: {title}{sym}")
        rows = entries(name, vehicle)
        width = max((len(r) + len(c) for r, c, _ in rows), default=0) + 4
        for row, col, e in rows:
            label = f"{name}[{row}, {col}]"
            lines.append(f"  {label:<{width + len(name)}} = {sp.sstr(e)}")
        if not rows:
            lines.append("  (all zero)")
        lines.append("")
    return "\n".join(lines)


def _latex_block(mat: sp.Matrix, sm: SymbolicModel, cols: range) -> str:
    rows = []
    for i in range(mat.rows):
        rows.append(" & ".join(sp.latex(_plain(mat[i, j], sm)) for j in cols))
    return "\\begin{pmatrix}\n" + " \\\\\n".join(rows) + "\n\\end{pmatrix}"


_LATEX_SYMBOLS = {"Kf": "K_f", "Cf": "C_f", "Mf": "M_f"}


def _latex_text(text: str) -> str:
    """Plain text safe inside LaTeX (the special characters escaped)."""
    special = {"\\": "\\textbackslash{}", "&": "\\&", "%": "\\%", "$": "\\$", "#": "\\#",
               "_": "\\_", "{": "\\{", "}": "\\}", "~": "\\textasciitilde{}",
               "^": "\\textasciicircum{}"}
    return "".join(special.get(ch, ch) for ch in text)


def latex_document(vehicle=DEFAULT_VEHICLE, columns_per_block: int = 2) -> str:
    """A standalone LaTeX document with q, u and the matrices of ``vehicle`` in column blocks
    (as eq. 47-49).

    Wide matrices are split as the thesis does, ``K = (K_1 K_2 ... )``, each block holding
    ``columns_per_block`` columns.

    Parameters
    ----------
    vehicle : str, Path or Vehicle
        As for :func:`derive`.
    columns_per_block : int
        Columns per printed block.
    """
    sm = derive(vehicle)
    shown = _shown(sm)
    nodes = {n: (net.name, n.rpartition(" ")[2]) for net in sm.networks.values()
             for n in net.nodes}
    qvec = " & ".join(f"x_{{\\text{{{_latex_text(nodes[n][0])}}},{nodes[n][1]}}}" if n in nodes
                      else sp.latex(sp.Symbol(n)) for n in sm.coordinates)
    uvec = " & ".join(sp.latex(sp.Symbol(n)) for n in sm.inputs)
    rhs = " + ".join(f"{_LATEX_SYMBOLS[n]} {s}" for n, s in
                     (("Kf", "u"), ("Cf", "\\dot u"), ("Mf", "\\ddot u")) if n in shown)
    parts = [
        "\\documentclass[10pt]{article}",
        "\\usepackage{amsmath}",
        "\\usepackage[landscape,a3paper,margin=1.5cm]{geometry}",
        "\\setcounter{MaxMatrixCols}{20}",
        "\\begin{document}",
        f"\\section*{{Equations of motion of {_latex_text(sm.name)} "
        f"({len(sm.coordinates)} DOF)}}",
        (_latex_text(sm.title) + "\n\n") if sm.title else "",
        "Derived with sympy by Lagrange's equation (eq.~11 of the thesis) from the kinetic, "
        "potential and dissipation functions of the vehicle description's exact kinematics, "
        "linearised about the design position; generated by \\texttt{ridecomfort derive}.",
        f"\\[ M\\ddot q + C\\dot q + K q = {rhs} \\]",
        f"\\[ q^T = \\begin{{pmatrix}} {qvec} \\end{{pmatrix}}, \\qquad "
        f"u^T = \\begin{{pmatrix}} {uvec} \\end{{pmatrix}} \\]",
    ]
    if sm.networks:
        parts.append("\\subsection*{Networks}")
        parts.append("Dynamic stiffness $Z(s)$ [N/m] (force per relative displacement, $s$ the "
                     "Laplace variable) of each element that is a network; its internal node "
                     "$i$ is the coordinate $x_{\\text{element},i}$.")
        for net in sm.networks.values():
            parts.append(f"\\[ Z_{{\\text{{{_latex_text(net.name)}}}}}(s) = "
                         f"{sp.latex(net.Z)} \\qquad "
                         f"\\text{{\\texttt{{{_latex_text(net.text)}}}}} \\]")
    parts = [p for p in parts if p]
    for name, title in shown.items():
        mat = getattr(sm, name)
        sym = _LATEX_SYMBOLS.get(name, name)
        starts = range(0, mat.cols, columns_per_block)
        base, _, sub = sym.partition("_")             # K_f's blocks K_{f,1}, not K_f_{1}
        blocks = [f"{base}_{{{sub + ',' if sub else ''}{b + 1}}}" for b in range(len(starts))]
        parts.append(f"\\subsection*{{{_latex_text(title[0].upper() + title[1:])}}}")
        parts.append(f"\\[ {sym} = \\begin{{pmatrix}} {' & '.join(blocks)} \\end{{pmatrix}} \\]")
        for b, start in enumerate(starts):
            cols = range(start, min(start + columns_per_block, mat.cols))
            parts.append("\\begin{equation*}\n" + f"{blocks[b]} = "
                         + _latex_block(mat, sm, cols) + "\n\\end{equation*}")
    parts.append("\\end{document}")
    return "\n".join(parts) + "\n"


# ------------------------------------------------------------- gravity's geometric stiffness
def geometric_stiffness(params: Mapping[str, float], strut_forces: Mapping[str, float],
                        gravity: float, vehicle=DEFAULT_VEHICLE) -> np.ndarray:
    """Stiffness K_g [N/m, N, N m] that gravity's preload adds at the design equilibrium of
    ``vehicle``; see :func:`ridecomfort.gravity.geometric_stiffness`.

    Parameters
    ----------
    params : mapping
        The vehicle's independent parameters [SI], scalars.
    strut_forces : mapping
        Static force of each element and tyre by name, tension positive [N].
    gravity : float
        Acceleration of gravity [m/s^2].
    vehicle : str, Path or Vehicle
        As for :func:`derive` (default: the thesis truck).

    Returns
    -------
    ndarray, shape (n_dofs, n_dofs)
    """
    from .gravity import geometric_stiffness as stiffness
    return stiffness(load(vehicle), params, strut_forces, gravity)
