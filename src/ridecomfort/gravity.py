"""Gravity's geometric stiffness: what the thesis's linear model leaves out.

The thesis writes its potential energy (eq. 20-25) without gravity and with first-order
kinematics, so its K is the elastic stiffness at an unloaded design position. A real vehicle
rests under gravity with every suspension element preloaded; when a body pitches, a preloaded
element tilts with it and its static force gains a component along the other coordinates, and a
body whose centre sits above a pivot becomes an inverted pendulum. Expanding the potential with
gravity, ``V = sum_j 1/2 k_j (d_j(q) - d_j0)^2 + g sum_b m_b y_b(q)`` with exact kinematics, to
second order about the static equilibrium gives the tangent stiffness

    K_t = K + K_g,   K_g = sum_j F_j d2 d_j / dq2 + g sum_b m_b d2 y_b / dq2,

``F_j = k_j (d_j - d_j0)`` the static force of element j [N] (the strut's load) and ``y_b`` the
height of body b's centre. The Hessians come from the vehicle description's exact kinematics
(:mod:`ridecomfort.kinematics`, differentiated in sympy and lambdified once per vehicle:
:func:`preload_hessians`) and the static forces from the linear model's own static equilibrium
under gravity, ``K q0 = G`` (:func:`static_strut_forces`); :func:`with_gravity` puts them
together for any vehicle. The terms
enter a :class:`~ridecomfort.model.LinearModel` as :class:`~ridecomfort.model.PreloadTerm`s, so
every engine (frequency, time domain) sees ``K + K_g``. For the thesis truck the leading terms
are K[x_s, theta_c] = -m_s g (the seat spring tilts with the cab and pushes the seat along its
slide) and K[theta_st, theta_st] = -m_st g h_5st (the trailer's centre above the fifth wheel).
"""
from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from .errors import RideComfortError
from .model import LinearModel, PreloadTerm

__all__ = ["STANDARD_GRAVITY", "static_deflections", "static_strut_forces", "preload_terms",
           "check_gravity", "preload_hessians", "geometric_stiffness", "with_gravity"]

#: Standard acceleration of gravity [m/s^2] (3rd CGPM, 1901; ISO 80000-3).
STANDARD_GRAVITY = 9.80665
# Static forces are solved to ~1e-11 of the largest (K's condition number limits it). They are
# then rounded to _FORCE_DIGITS significant digits, and those below _FORCE_FLOOR of the largest
# (fore-aft struts at rest: zero but for round-off) set to zero, so that a batch that varies only
# the stiffness of statically determinate elements (a seat or cab sweep) sees one force per
# element instead of values that differ in the last digits, and keeps the fast update engine.
# This changes each force, and so K_g, by <= 5e-11 relative: far below what g is known to.
_FORCE_DIGITS = 10
_FORCE_FLOOR = 1e-10


def check_gravity(gravity) -> float:
    """``gravity`` [m/s^2] as a float in [0, 100], or a one-line error.

    Parameters
    ----------
    gravity : float
        Acceleration of gravity [m/s^2].
    """
    try:
        g = float(gravity)
    except (TypeError, ValueError):
        raise RideComfortError(f"gravity must be a number [m/s^2], got {gravity!r}") from None
    if not np.isfinite(g) or not 0 <= g <= 100:
        raise RideComfortError(f"gravity must be between 0 and 100 m/s^2, got {gravity!r}")
    return g


def _rounded(x: np.ndarray, floor: float) -> np.ndarray:
    """``x`` to :data:`_FORCE_DIGITS` significant digits; |x| <= ``floor`` to 0."""
    x = np.where(np.abs(x) <= floor, 0.0, x)
    with np.errstate(divide="ignore"):
        exponent = np.floor(np.log10(np.abs(np.where(x == 0, 1.0, x))))
    scale = 10.0 ** (_FORCE_DIGITS - 1 - exponent)
    return np.round(x * scale) / scale


def _collapsed(values: np.ndarray):
    """A batch of equal values as one float; otherwise the array."""
    flat = np.ravel(values)
    if flat.size and np.all(flat == flat[0]):
        return float(flat[0])
    return values


def static_deflections(model: LinearModel, G: np.ndarray) -> dict:
    """Static deflection a_j . q0 [m] of every strut (tyres included), with K q0 = G.

    ``G`` (batch + (n,)) are the generalised static loads [N, N m]; K is the elastic stiffness
    (preload terms left out). The minimum-norm solution is used: a free motion (the vehicle's
    fore-aft translation) carries no load. Raises :class:`RideComfortError` if the loads have no
    static equilibrium (e.g. a body that only an inerter holds).

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    G : ndarray
        Generalised static loads [N, N m by DOF kind], batch + (n,); a shorter last axis
        (the vehicle's body coordinates only) leaves the network nodes unloaded (weightless).
    """
    K = replace(model, preloads=()).matrices().K
    G = np.asarray(G, dtype=float)
    if G.shape[-1] < model.n_dofs:
        G = np.concatenate([G, np.zeros(G.shape[:-1] + (model.n_dofs - G.shape[-1],))], axis=-1)
    q0 = np.einsum("...ij,...j->...i", np.linalg.pinv(K, hermitian=True), G)
    residual = np.einsum("...ij,...j->...i", K, q0) - G
    size = np.linalg.norm(residual, axis=-1)
    if np.any(size > 1e-8 * (np.linalg.norm(G, axis=-1) + 1e-300)):
        worst = residual.reshape(-1, residual.shape[-1])[int(np.argmax(np.ravel(size)))]
        free = [model.dofs[j] for j in np.argsort(-np.abs(worst))[:3]
                if abs(worst[j]) > 1e-3 * np.abs(worst).max()]
        raise RideComfortError(f"{model.name}: no static equilibrium under gravity: no spring "
                               f"carries the weight along {', '.join(free)} (a free motion, "
                               "or a body only a damper or inerter holds); connect it with a "
                               "spring or leave gravity out")
    index = {n: i for i, n in enumerate(model.dofs)}
    return {s.name: sum(np.asarray(v, dtype=float) * q0[..., index[n]] for n, v in s.dofs.items())
            for s in model.struts}


def static_strut_forces(model: LinearModel, G: np.ndarray) -> dict:
    """Static force F_j = k_j (a_j . q0) [N] of every strut (compression < 0), with the
    deflections of :func:`static_deflections`, rounded as :data:`_FORCE_DIGITS` says. A network
    element's force is the sum of its links' at its first terminal (node 0); its links are
    listed too.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    G : ndarray
        Generalised static loads [N, N m by DOF kind], batch + (n,).
    """
    forces = {s.name: np.asarray(s.k, dtype=float) * d
              for s, d in zip(model.struts, static_deflections(model, G).values())}
    for t in model.networks:
        forces[t.name] = sum(forces[t.link_name(pair)] for pair, *_ in t.links if pair[0] == 0)
    floor = _FORCE_FLOOR * max(float(np.max(np.abs(f))) for f in forces.values())
    return {name: _collapsed(_rounded(f, floor)) for name, f in forces.items()}


def preload_terms(strut_forces: dict, strut_hessians: dict, weights: dict,
                  weight_hessians: dict) -> tuple[PreloadTerm, ...]:
    """The :class:`PreloadTerm`s of K_g: strut forces [N] and body weights m g [N] times the
    Hessians of their coordinates (:func:`preload_hessians`).

    Struts whose coordinate is linear (no Hessian) and zero forces add nothing and are left out.

    Parameters
    ----------
    strut_forces : dict of str to float or ndarray
        Strut name to its static force [N].
    strut_hessians : dict
        Strut name to the Hessian of its coordinate [1/m, 1 or m per rad^2].
    weights : dict of str to float or ndarray
        Mass parameter (e.g. ``m_c``) to its body's weight m g [N].
    weight_hessians : dict
        Mass parameter to the Hessian of its body's centre height [1/m, 1 or m per rad^2].
    """
    terms = []
    for name, H in strut_hessians.items():
        if H and np.any(strut_forces[name] != 0):
            terms.append(PreloadTerm(f"preload of {name}", strut_forces[name], H))
    for name, H in weight_hessians.items():
        if H and np.any(weights[name] != 0):
            terms.append(PreloadTerm(f"weight {name} g", weights[name], H))
    return tuple(terms)


# ------------------------------------------------------------------- any vehicle description
def _hessian_at_design(expr, coordinates) -> dict:
    """Structurally non-zero entries {(q_i, q_j): sympy expression} of d2 expr / dq2 at q = 0
    (both orders of an off-diagonal pair)."""
    import sympy as sp
    zero = {c: 0 for c in coordinates}
    H = sp.hessian(expr, coordinates).xreplace(zero)
    return {(a.name, b.name): H[i, j] for i, a in enumerate(coordinates)
            for j, b in enumerate(coordinates) if H[i, j] != 0}


def _compiled(kin):
    """Per element/tyre and per body: (entries, f) with ``f(*independent parameter values)``
    the values of the Hessian entries of its exact coordinate / centre height at q = 0."""
    import sympy as sp
    args = list(kin.symbols.values())

    def compile_(expr):
        H = _hessian_at_design(expr, kin.coordinates)
        return tuple(H), sp.lambdify(args, list(H.values()), modules="numpy")

    return ({name: compile_(d) for name, d in kin.strokes.items()},
            {body: compile_(cg[1]) for body, cg in kin.cg.items()})


@lru_cache(maxsize=16)
def _compiled_cached(text: str, source: str):
    from .kinematics import exact_kinematics
    from .vehicles.reader import parse_description
    return _compiled(exact_kinematics(parse_description(text, source)))


def preload_hessians(vehicle, params) -> tuple[dict, dict]:
    """Hessians at the design position of every element's and tyre's exact coordinate and of
    every body's centre height, from the description's exact kinematics
    (:mod:`ridecomfort.kinematics`), lambdified once per vehicle.

    Parameters
    ----------
    vehicle : Vehicle
        The vehicle (:func:`ridecomfort.vehicles.load`).
    params : mapping
        Its independent parameters by name [SI] (floats or arrays of one batch shape).

    Returns
    -------
    ({element or tyre: {(q_i, q_j): value}}, {body: {(q_i, q_j): value}})
        Values [1/m, 1 or m per unit of the coordinates]; entries that are zero for every
        parameter value are left out (a coordinate linear in q has an empty dict).
    """
    d = vehicle.description
    if d.text:
        strokes, heights = _compiled_cached(d.text, d.source)
    else:                                          # built in code: not cached
        from .kinematics import exact_kinematics
        strokes, heights = _compiled(exact_kinematics(d))
    values = [params[n] for n in d.specs()]

    def evaluate(table):
        return {name: dict(zip(entries, f(*values))) for name, (entries, f) in table.items()}

    return evaluate(strokes), evaluate(heights)


def _weights(vehicle, params, g: float) -> dict:
    """Each body's weight m g [N] (a float where it does not vary over the batch)."""
    mass = vehicle.geometry(params).mass
    return {b: _collapsed(np.asarray(m, dtype=float) * g) for b, m in mass.items()}


def geometric_stiffness(vehicle, params, strut_forces, gravity: float) -> np.ndarray:
    """K_g = sum_j F_j d2 d_j/dq2 + g sum_b m_b d2 z_b/dq2 at the design position [N/m, N, N m].

    Parameters
    ----------
    vehicle : Vehicle
    params : mapping
        Independent parameters [SI], scalars.
    strut_forces : mapping element or tyre name -> F_j [N]
        Static forces (tension positive); names missing count as 0.
    gravity : float
        [m/s^2].

    Returns
    -------
    ndarray, shape (n_dofs, n_dofs)
    """
    strokes, heights = preload_hessians(vehicle, params)
    weights = _weights(vehicle, params, check_gravity(gravity))
    index = {c: i for i, c in enumerate(vehicle.dofs)}
    Kg = np.zeros((len(index), len(index)))
    terms = [(float(strut_forces.get(n, 0.0)), H) for n, H in strokes.items()]
    terms += [(float(weights[b]), H) for b, H in heights.items()]
    for force, H in terms:
        for (a, b), value in H.items():
            Kg[index[a], index[b]] += force * float(value)
    return Kg


def with_gravity(model: LinearModel, gravity: float, vehicle) -> LinearModel:
    """``model`` (of ``vehicle``) with gravity's geometric stiffness at its static equilibrium,
    K + K_g, for any vehicle description.

    Parameters
    ----------
    model : LinearModel
        The vehicle's linear model (:meth:`Vehicle.model`, or a model built from it with other
        road inputs); its ``params`` are the vehicle's independent parameters (arrays allowed).
    gravity : float
        Acceleration of gravity [m/s^2], in [0, 100].
    vehicle : Vehicle
        The description the model was built from: its exact kinematics give the Hessians.

    Returns
    -------
    LinearModel
        With :class:`PreloadTerm`s: each element's and tyre's static force [N], from the linear
        static equilibrium under gravity (:func:`static_strut_forces`), and each body's weight
        [N], times the Hessian of its exact coordinate or centre height
        (:func:`preload_hessians`). Raises :class:`RideComfortError` if gravity has no static
        equilibrium (a free vertical motion).
    """
    g = check_gravity(gravity)
    p = model.params
    forces = static_strut_forces(model, vehicle.gravity_load(p, g))
    strokes, heights = preload_hessians(vehicle, p)
    terms = preload_terms(forces, strokes, _weights(vehicle, p, g), heights)
    return replace(model, name=f"{model.name} with gravity stiffness (g = {g:g} m/s^2)",
                   preloads=terms)
