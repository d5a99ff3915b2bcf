"""Exact outputs of the time engine's state: positions, forces and accelerations as linear
readouts of the state x~, the road heights u and the road's rate u'.

The time engine integrates x~' = A x~ + B u (:func:`ridecomfort.state_space.smooth_input_system`:
x = x~ + P u is the physical state, x' = A x + B_0 u + B_1 u'). A readout is a triple (R, S, S1)
with value R x~ + S u + S1 u'. Its time derivative follows from the state equation, exactly:

    d/dt (R x~ + S u + S1 u') = (R A) x~ + (R B) u + S u' + S1 u'',

so a velocity or an acceleration is a readout as long as no u'' is needed (S1 = 0 before the
last derivative). For a road linear between samples u' is constant on each step; a readout with
S1 != 0 (a damper or an inerter whose force follows the road's rate, e.g. a damped tyre's load)
is taken with the slope of the step that ends at the sample (its left limit).

Forces of elements (outputs of ``kind="force"``): a strut's F = k d + c d' + b d'' on its
coordinate d; a network element's the sum over the links at its terminal node 0 of the same law
on x_0 - x_j (thesis eq. 4 per link; x_0 = d, x_1 = 0, x_j the node's coordinate).
"""
from __future__ import annotations

import numpy as np

from . import metrics as metric_defs
from . import state_space
from .errors import RideComfortError

__all__ = ["Readout", "position", "velocity", "derivative", "output_rows", "stacked", "evaluate"]


class Readout(tuple):
    """(R, S, S1): the value R x~ + S u + S1 u' [output unit] of the time engine's state.

    Parameters
    ----------
    R : array_like
        Coefficients on the state x~ [output unit per state unit], (ns,).
    S : array_like
        Coefficients on the road heights u [output unit per m], (m,).
    S1 : array_like
        Coefficients on the road's rate u' [output unit per m/s], (m,).
    """

    __slots__ = ()

    def __new__(cls, R, S, S1):
        return super().__new__(cls, (np.asarray(R, float), np.asarray(S, float),
                                     np.asarray(S1, float)))

    def __add__(self, other):
        return Readout(*(a + b for a, b in zip(self, other)))

    def __rmul__(self, factor):
        return Readout(*(factor * a for a in self))


def derivative(r: Readout, sis, what: str) -> Readout:
    """The time derivative of readout ``r`` (module docstring); refused if it needs u''.

    Parameters
    ----------
    r : Readout
        The readout [output unit].
    sis : SmoothInputSystem
        The time engine's system.
    what : str
        What is being read, for the message.
    """
    R, S, S1 = r
    if np.any(S1):
        raise RideComfortError(f"{what} follows the road's acceleration (an inerter or a "
                               "damper's rate on a road input), impulses for a sampled road; "
                               "the time engine cannot give it: use 'ridecomfort evaluate'")
    return Readout(R @ sis.A, R @ sis.B, S)


def position(row, road_row, sis, what: str) -> Readout:
    """The readout of a coordinate ``row . q + road_row . u`` [m or rad].

    Parameters
    ----------
    row : ndarray
        Coefficients on every DOF of the model [-, m/rad], (n,).
    road_row : ndarray
        Coefficients on the road inputs [-], (m,).
    sis : SmoothInputSystem
        The time engine's system.
    what : str
        What is being read, for the message.
    """
    fos = sis.system
    row = np.asarray(row, float)
    if np.any(row[fos.kinds == state_space.VELOCITY]):
        raise RideComfortError(f"{what} reads the position of a network node without a "
                               "spring, which has no position state")
    R = row @ fos.Q[0]
    return Readout(R, R @ sis.P + row @ fos.Qu[0] + np.asarray(road_row, float),
                   np.zeros_like(road_row, dtype=float))


def velocity(row, road_row, sis, what: str) -> Readout:
    """The readout of the rate of ``row . q + road_row . u`` [m/s or rad/s]: massive DOFs' velocity
    states, the derivative of the position for first-order and static nodes.

    Parameters
    ----------
    row : ndarray
        Coefficients on every DOF [-, m/rad], (n,).
    road_row : ndarray
        Coefficients on the road inputs [-], (m,).
    sis : SmoothInputSystem
        The time engine's system.
    what : str
        What is being read, for the message.
    """
    fos = sis.system
    row = np.asarray(row, float)
    massive = np.isin(fos.kinds, (state_space.SECOND, state_space.VELOCITY))
    R = (row * massive) @ fos.Qv[0]
    m = np.shape(road_row)[-1]
    out = Readout(R, R @ sis.P, np.asarray(road_row, float))
    rest = row * ~massive
    if np.any(rest):
        out = out + derivative(position(rest, np.zeros(m), sis, what), sis, what)
    return out


def _law(k, c, b, a, g, sis, what: str) -> Readout:
    """k s + c s' + b s'' [N] on the coordinate s = a.q + g.u."""
    part = Readout(np.zeros(sis.A.shape[0]), np.zeros(g.size), np.zeros(g.size))
    if k:
        part = part + k * position(a, g, sis, what)
    if c or b:
        rate = velocity(a, g, sis, what)
        if c:
            part = part + c * rate
        if b:
            part = part + b * derivative(rate, sis, what)
    return part


def _force(model, law, row, road_row, sis, what: str) -> Readout:
    """An element's force [N]: a strut's law on its coordinate (``row``, ``road_row``), a
    network's summed over the links at its terminal node 0."""
    if not isinstance(law, metric_defs.NetworkLaw):
        k, c, b = (float(np.ravel(v)[0]) for v in (law.k, law.c, law.b))
        return _law(k, c, b, np.asarray(row, float), np.asarray(road_row, float), sis, what)
    inputs = [r.name for r in model.road_inputs]
    total = Readout(np.zeros(sis.A.shape[0]), np.zeros(len(inputs)), np.zeros(len(inputs)))
    for strut, ((i, j), *_) in zip(law.term.struts(), law.term.links):
        if 0 not in (i, j):
            continue
        a, g = np.zeros(model.n_dofs), np.zeros(len(inputs))
        for name, v in strut.dofs.items():
            a[model.dofs.index(name)] = v
        for name, v in strut.road.items():
            g[inputs.index(name)] = v
        k, c, b = (float(np.ravel(v)[0]) for v in (strut.k, strut.c, strut.b))
        sign = 1.0 if i == 0 else -1.0          # the link's force on node 0 along d
        total = total + sign * _law(k, c, b, a, g, sis, what)
    return total


def output_rows(model, names, sis):
    """The readouts of outputs ``names`` (positions, deflections, angles, forces) [m, rad, N].

    Parameters
    ----------
    model : LinearModel
        One configuration.
    names : sequence of str
        Output names.
    sis : SmoothInputSystem
        The time engine's system (:func:`ridecomfort.state_space.smooth_input_system`).

    Returns
    -------
    list of Readout
    """
    forces = metric_defs.force_elements(model)
    Cq, Cu = model.output_matrices()
    out = []
    for nm in names:
        what = f"output {nm}"
        i = model.output_names.index(nm)
        if nm in forces:
            out.append(_force(model, forces[nm], Cq[i], Cu[i], sis, what))
        else:
            out.append(position(Cq[i], Cu[i], sis, what))
    return out


def stacked(readouts) -> tuple:
    """(R, S, S1) of several readouts as matrices, one row each: y = R x~ + S u + S1 u'.

    Parameters
    ----------
    readouts : sequence of Readout
        The readouts [their output units].
    """
    n = len(readouts)
    return tuple(np.array([r[i] for r in readouts]).reshape(n, -1) for i in range(3))


def evaluate(maps: tuple, X: np.ndarray, u: np.ndarray, u_prev: np.ndarray, fs: float):
    """The readouts' values at samples: R x~_k + S u_k + S1 u'_k, with u'_k the slope of the
    step that ends at sample k, (u_k - u_{k-1}) fs (the road is linear between samples).

    Parameters
    ----------
    maps : (ndarray, ndarray, ndarray)
        (R, S, S1) from :func:`stacked` [output units per state unit, per m, per m/s].
    X : ndarray
        States x~ at the samples [state units], (K, ns).
    u : ndarray
        Road heights at the samples [m], (K, m).
    u_prev : ndarray
        Road heights one sample earlier [m], (K, m) (u itself where the vehicle is at rest).
    fs : float
        Sample rate [Hz].
    """
    R, S, S1 = maps
    return X @ R.T + u @ S.T + ((u - u_prev) * fs) @ S1.T
