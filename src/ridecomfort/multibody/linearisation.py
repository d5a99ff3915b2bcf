"""The twin's linearisation at its static equilibrium in the description's coordinates: Exudyn's
linearised system reduced through the constraint null space (gravity off, as in the thesis's
eq. 46), and the complete static tangent stiffness by finite differences of probe reactions
(with gravity: springs' preloads, gravity and loaded joints' curvature).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import RideComfortError
from ..gravity import STANDARD_GRAVITY
from .solve import _quiet, _release_holds, _settings, _silenced, static_equilibrium
from .twin import Twin, _exudyn, build

__all__ = ["Linearization", "linearize", "tangent_stiffness"]


@dataclass(frozen=True)
class Linearization:
    """The twin's small-amplitude linearisation in the description's coordinates.

    Attributes
    ----------
    M, C, K : ndarray, shape (n, n)
        Mass, damping and stiffness matrices [SI] of the twin about its static equilibrium,
        reduced from Exudyn's coordinates to the description's (constraints eliminated). K is
        the complete tangent stiffness (see :func:`linearize`).
    Kf : ndarray, shape (n, m)
        Road stiffness [N/m, N m/m]: minus the change of the generalised forces that hold the
        coordinates per unit road height under each tyre (static finite differences).
    K_jacobian : ndarray, shape (n, n)
        Exudyn's ODE2 Jacobian projected the same way [SI, as K] (no constraint-force curvature
        terms).
    n_ode2, n_constraints, n_inerter : int
        Size of the twin: Exudyn ODE2 coordinates, active algebraic constraints, inerter
        coordinates.
    free_dofs : int
        Dimension of the constraint null space (the description's number of coordinates by
        construction).
    coordinates : tuple of str
        The coordinates, in order: the linear model's ``dofs`` (the description's, then the
        internal nodes of network elements, which are free ODE2 coordinates of the twin).
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    Kf: np.ndarray
    K_jacobian: np.ndarray
    n_ode2: int
    n_constraints: int
    n_inerter: int
    free_dofs: int
    coordinates: tuple = ()


def linearize(vehicle, params=None, *, gravity: float = 0.0, preload: str = "design",
              step: float = 1e-6) -> Linearization:
    """Linearise the twin at its static equilibrium and express it in the description's
    coordinates.

    Exudyn's ``ComputeLinearizedSystem`` gives M, K, D of all ODE2 coordinates and the
    constraint Jacobian Cq. With N a basis of Cq's null space, the coordinates are
    q_full = T q with T = N (S N)^-1 (S picks the description's coordinates; inerter
    coordinates, carriages, bases and pinned bodies' centres are dependent), and
    M = T^T M_full T, C = T^T D_full T. Exudyn's K has no constraint-force curvature terms
    (lambda . d2g/dq2); they vanish when gravity is off (the default here, as in the thesis's
    eq. 46), where every reaction is zero at rest. With gravity, K is the complete tangent
    stiffness of :func:`tangent_stiffness` instead, and ``K_jacobian`` keeps the projection.
    Kf comes from the same static finite differences (``step`` [m]) on the road heights.

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle, as in :func:`build`.
    params : ParameterSet or mapping, optional
        Its parameters [SI], as in :func:`build`.
    gravity : float
        Acceleration of gravity [m/s^2] (default 0).
    preload : {"design", "none"}
        See :func:`build`.
    step : float
        Finite-difference step [m or rad] of K (with gravity) and Kf.

    Returns
    -------
    Linearization
    """
    exu = _exudyn()
    from scipy.linalg import null_space

    twin = build(vehicle, params, gravity=gravity, preload=preload, probes=True)
    mbs = twin.mbs
    static_equilibrium(twin)
    _release_holds(twin)
    ss = _settings(exu)
    with _silenced(exu):
        M_full, K_full, D_full, Cq = mbs.ComputeLinearizedSystem(
            ss, projectIntoConstraintNullspace=False, returnConstraintJacobian=True)
    Cq = np.asarray(Cq)                  # (n_ode2, n_ae): columns are constraint gradients
    active = np.linalg.norm(Cq, axis=0) > 0
    N = null_space(Cq[:, active].T, rcond=1e-10)
    S = twin.selection()
    if N.shape[1] != S.shape[0]:
        raise RideComfortError(f"the twin has {N.shape[1]} free coordinates, expected "
                               f"{S.shape[0]}")
    T = N @ np.linalg.inv(S @ N)
    K_jac = T.T @ np.asarray(K_full) @ T
    K_fd, Kf = _static_derivatives(twin, step)
    K = K_fd if gravity > 0 else K_jac
    return Linearization(T.T @ np.asarray(M_full) @ T, T.T @ np.asarray(D_full) @ T, K, Kf, K_jac,
                         twin.stats["ode2"], int(active.sum()), len(twin.inerter_nodes),
                         N.shape[1], twin.coordinates)


def tangent_stiffness(vehicle, params=None, *, gravity: float = STANDARD_GRAVITY,
                      preload: str = "design", step: float = 1e-6) -> np.ndarray:
    """The twin's static tangent stiffness in the description's coordinates, by finite
    differences [SI].

    All coordinates are held by constraints at the static equilibrium, one of them is moved by
    +-``step`` [m or rad], the Exudyn static solver settles the dependent coordinates (pinned
    bodies, carriages, bases, inerters), and the central difference of the constraints'
    reactions is column j of K: the generalised forces needed per unit q_j. That is the
    stiffness of everything the twin contains -- springs, their preloads along rotated axes,
    gravity, and the curvature of loaded joints (a fifth wheel, seat slides), which Exudyn's
    ``ComputeLinearizedSystem`` leaves out -- without inverting an ill-conditioned compliance.

    Parameters
    ----------
    vehicle : Vehicle, str or Path
        The vehicle, as in :func:`build`.
    params : ParameterSet or mapping, optional
        Its parameters [SI], as in :func:`build`.
    gravity : float
        Acceleration of gravity [m/s^2] (0 switches gravity off).
    preload : {"design", "none"}
        As in :func:`build`.
    step : float
        Finite-difference step [m or rad].

    Returns
    -------
    ndarray, shape (n, n)
        Not symmetrised (:func:`linearize` reports the asymmetry).
    """
    twin = build(vehicle, params, gravity=gravity, preload=preload, probes=True)
    return _static_derivatives(twin, step)[0]


def _static_derivatives(twin: Twin, step: float) -> tuple[np.ndarray, np.ndarray]:
    """(K, Kf) by central differences of the reactions of the probes holding every coordinate
    at the static equilibrium, moving one coordinate (K) or one road height (Kf) by +-step."""
    exu = _exudyn()
    mbs = twin.mbs
    names = twin.coordinates
    signs = np.array([twin.dofs[n][2] for n in names])
    q_eq = twin.selection() @ static_equilibrium(twin)
    ss = _settings(exu)
    m = len(twin.tyres)

    def reactions(target, road):
        twin.set_road(road)
        for i, name in enumerate(names):
            mbs.SetObjectParameter(twin.probes[name], "activeConnector", True)
            mbs.SetObjectParameter(twin.probes[name], "offset", float(signs[i] * target[i]))
        if not _quiet(exu, lambda: mbs.SolveStatic(ss)):
            raise RideComfortError("the multibody twin's tangent stiffness failed to solve")
        return signs * np.array([_reaction(exu, mbs, twin.probes[c]) for c in names])

    K = np.zeros((len(names), len(names)))
    for j in range(len(names)):
        plus, minus = q_eq.copy(), q_eq.copy()
        plus[j] += step
        minus[j] -= step
        K[:, j] = (reactions(plus, np.zeros(m)) - reactions(minus, np.zeros(m))) / (2 * step)
    Kf = np.zeros((len(names), m))
    for j in range(m):
        road = np.zeros(m)
        road[j] = step
        Kf[:, j] = -(reactions(q_eq, road) - reactions(q_eq, -road)) / (2 * step)
    twin.set_road(np.zeros(m))
    for name in names:
        mbs.SetObjectParameter(twin.probes[name], "activeConnector", False)
    return K, Kf


def _reaction(exu, mbs, constraint: int) -> float:
    """Generalised force a coordinate constraint exerts to hold its coordinate [N or N m]."""
    return float(np.atleast_1d(mbs.GetObjectOutput(constraint, exu.OutputVariableType.Force))[0])
