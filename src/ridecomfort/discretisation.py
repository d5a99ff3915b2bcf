"""Exact discretisation of the time engine's state equation, and the state it starts from.

x' = A x + B u is discretised exactly for an input that is linear between samples (first-order
hold, as ``scipy.signal.lsim`` does): one matrix exponential of the augmented matrix

    expm([[A h, B h, 0], [0, 0, I], [0, 0, 0]])

gives Phi = e^{A h} and the two input matrices, and the recurrence

    x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}

is then evaluated in blocks (:func:`propagate`: all blocks' zero-state responses at once, then
the block-start states in sequence), so a 200 000-step run costs a few hundred small matrix
products instead of 200 000 Python iterations. The matrix exponential is exact for the
rigid-body fore-aft mode of the 14-DOF model (a double zero eigenvalue, a Jordan block no modal
decomposition could represent).

A run starts from static equilibrium on the first road heights, K q0 = Kf u(0), q0' = 0
(:func:`equilibrium`), so there is no start-up transient from the vehicle settling. K is
singular (x_tr is a free rigid-body coordinate); ``LinearModel.validate`` guarantees the road
does not force that free mode, so the least-squares (minimum-norm) solution is an exact
equilibrium, which is checked.
"""
from __future__ import annotations

import numpy as np

from .errors import RideComfortError
from .model import LinearModel

__all__ = ["discretize_foh", "propagate", "static_equilibrium", "initial_state", "equilibrium"]


def discretize_foh(A: np.ndarray, B: np.ndarray, h: float):
    """Exact discretisation of x' = A x + B u for u linear between samples (first-order hold).

    Parameters
    ----------
    A : ndarray, shape (n, n)
        State matrix [1/s].
    B : ndarray, shape (n, m)
        Input matrix [state unit / (input unit s)].
    h : float
        Sample interval [s].

    Returns
    -------
    Phi, G0, G1 : ndarray
        x_{k+1} = Phi x_k + G0 u_k + G1 u_{k+1}; Phi = e^{A h}, G0 + G1 = int_0^h e^{A s} ds B.
    """
    n, m = B.shape
    # One expm of the augmented generator in step-normalised time s = t / h of (x, v, w):
    # x' = A h x + B h v, v' = w, w' = 0, so v(s) = u_k + s (u_{k+1} - u_k) with w = u_{k+1} - u_k.
    M = np.zeros((n + 2 * m, n + 2 * m))
    M[:n, :n] = A * h
    M[:n, n:n + m] = B * h
    M[n:n + m, n + m:] = np.eye(m)
    from scipy.linalg import expm      # on first use: scipy.linalg costs ~0.1 s to import

    E = expm(M)
    Phi = E[:n, :n]
    Gamma1 = E[:n, n:n + m]            # response to a constant input u_k over the step (ZOH)
    Gamma2 = E[:n, n + m:]             # response to the ramp 0 ... (u_{k+1} - u_k)
    return Phi, Gamma1 - Gamma2, Gamma2


def propagate(Phi: np.ndarray, forcing: np.ndarray, x0: np.ndarray) -> np.ndarray:
    """States of x_{k+1} = Phi x_k + g_k for k = 0 ... K-1, from x0; shape (K + 1, n).

    Evaluated in about sqrt(K) blocks of L steps: the zero-state response inside every block is
    advanced for all blocks at once (L matrix products of shape (blocks, n) x (n, n)), the
    block-start states follow from s_{b+1} = Phi^L s_b + z_b (one small product per block), and
    Phi^i s_b is added back with one matrix product. Same arithmetic as the plain loop, reordered.

    Parameters
    ----------
    Phi : ndarray
        State transition matrix [-, mixed units of the state], (n, n).
    forcing : ndarray
        Forcing terms g_k [state units], (K, n).
    x0 : ndarray
        Initial state [state units: m, rad, m/s, rad/s], (n,).
    """
    forcing = np.asarray(forcing, dtype=float)
    K, n = forcing.shape
    out = np.empty((K + 1, n))
    out[0] = x0
    if K == 0:
        return out
    L = max(1, int(np.ceil(np.sqrt(K))))
    nb = -(-K // L)
    g = np.zeros((nb * L, n))
    g[:K] = forcing
    g = g.reshape(nb, L, n)
    PhiT = Phi.T
    zero_state = np.empty((nb, L, n))
    z = np.zeros((nb, n))
    for i in range(L):
        z = z @ PhiT + g[:, i]
        zero_state[:, i] = z
    powers = np.empty((L, n, n))                         # Phi^(i+1), i = 0 ... L-1
    P = Phi.copy()
    for i in range(L):
        powers[i] = P
        P = P @ Phi
    start = np.empty((nb, n))
    s = np.asarray(x0, dtype=float)
    PhiL = powers[-1]
    for b in range(nb):
        start[b] = s
        s = PhiL @ s + zero_state[b, -1]
    # free response of each block's start state: (nb, n) @ (n, L*n) -> (nb, L, n)
    free = (start @ powers.reshape(L * n, n).T).reshape(nb, L, n)
    out[1:] = (zero_state + free).reshape(nb * L, n)[:K]
    return out


def static_equilibrium(model: LinearModel, u0) -> np.ndarray:
    """Positions q0 [m, rad] with K q0 = Kf u0: the vehicle at rest on road heights u0 [m].

    K is singular when the model has free rigid-body motions (x_tr here); the minimum-norm
    least-squares solution is used, which fixes the free coordinates' mean at zero. Because
    ``LinearModel.validate`` guarantees the road does not force a free mode, this solution has
    zero residual; a :class:`RideComfortError` says so if it does not.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    u0 : array_like
        Road height under each road input [m].
    """
    mats = model.validate()
    return equilibrium(mats.K, mats.Kf, u0, model.name)


def initial_state(sis, mats, u0, name: str = "model") -> np.ndarray:
    """The state x~ of the time engine at rest on road heights ``u0`` [m] (u' = 0 before t = 0):
    positions from :func:`equilibrium`, velocities zero, x~ = x - P u0.

    Parameters
    ----------
    sis : SmoothInputSystem
        The time engine's system (:func:`ridecomfort.state_space.smooth_input_system`).
    mats : Matrices
        The model's matrices [kg, N s/m, N/m; N/m per m of road].
    u0 : array_like
        Road height under each road input [m].
    name : str
        The model's name, for messages.
    """
    u0 = np.asarray(u0, dtype=float)
    fos = sis.system
    n = fos.Q.shape[-2]
    q0 = equilibrium(np.reshape(mats.K, (n, n)), np.reshape(mats.Kf, (n, -1)), u0, name)
    x = np.linalg.lstsq(fos.Q[0], q0 - fos.Qu[0] @ u0, rcond=None)[0]
    return x - sis.P @ u0


def equilibrium(K: np.ndarray, Kf: np.ndarray, u0, name: str = "model") -> np.ndarray:
    """Minimum-norm q0 [m, rad] with K q0 = Kf u0, checked to have zero residual.

    Parameters
    ----------
    K : ndarray
        Stiffness matrix [N/m and rotational equivalents], (n, n).
    Kf : ndarray
        Road-displacement forcing [N/m], (n, m).
    u0 : array_like
        Road height under each road input [m].
    name : str
        Names the model in the error message.
    """
    rhs = Kf @ np.asarray(u0, dtype=float)
    q0, *_ = np.linalg.lstsq(K, rhs, rcond=None)
    residual = np.linalg.norm(K @ q0 - rhs)
    scale = np.linalg.norm(K, 2) * np.linalg.norm(q0) + np.linalg.norm(rhs) + 1e-300
    if residual > 1e-9 * scale:
        raise RideComfortError(f"{name}: no static equilibrium on the road "
                               f"(relative residual {residual / scale:.2g})")
    return q0
