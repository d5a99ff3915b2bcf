"""Is the direct solve accurate, and if not, why: the screen for badly scaled configurations,
the error estimate of the direct solve's output FRFs (residual in extended precision), and the
parameter that causes a loss of accuracy, with the value up to which it is accurate.
"""
from __future__ import annotations

import numpy as np

from .errors import RideComfortError
from .causes import _outlier
from .frf_engines import _flatten, _take
from .model import LinearModel, Matrices

__all__ = ["SCREEN_SPREAD", "ACCURACY_SHARE"]

#: Diagonal spread max|Z_ii| / min|Z_ii| of the dynamic stiffness Z = K + j w C - w^2 M at the
#: check frequencies above which a configuration is checked: the direct solve's accuracy is
#: estimated per output (:func:`_output_errors`, refused if short of the tolerance) and the
#: modal or update engine's output FRFs are compared with it there (:func:`_verified`); those
#: that differ are solved directly. The benchmark's 1000 plausible cab/seat configurations stay
#: below 1.8e4 (the base vehicle 8.9e3), so they skip it; the modal engine was measured 1e-4
#: off the direct solve on the seat deflection at 7.9e5 (c_sz = 1e9 N s/m) and 2.3x off at
#: 7.9e8 (c_sz = 1e12).
SCREEN_SPREAD = 1e5
#: Largest estimated relative error of any output FRF at a check frequency, as a fraction of the
#: quadrature tolerance [-]: the band RMS of a response whose FRF is off by e is off by <= e.
ACCURACY_SHARE = 0.1


# ------------------------------------------------------------- accuracy of the solve, causes
def _dynamic_diagonal_spread(mats: Matrices, w: np.ndarray, rows=None) -> np.ndarray:
    """max_i |Z_ii| / min_i |Z_ii| of Z = K + j w C - w^2 M over DOFs ``rows`` (default all),
    the largest over ``w`` [rad/s]; shape (b,). A cheap screen for badly scaled configurations
    (see :data:`SCREEN_SPREAD`). A network's internal nodes are left out by the caller: a node
    without inertance has |Z_ii| ~ k + w c while the bodies' grow as w^2 m, a spread of 1e5 and
    more at 80 Hz that says nothing about the solve (absurd link values still show on the
    bodies' diagonals, through the links at the element's terminal)."""
    k, c, m = (np.diagonal(X, axis1=-2, axis2=-1)[:, None, :] for X in (mats.K, mats.C, mats.M))
    if rows is not None:
        k, c, m = k[..., rows], c[..., rows], m[..., rows]
    w = w[:, None]
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        z2 = (k - w**2 * m) ** 2 + (w * c) ** 2                          # |Z_ii|^2 (b, nw, n)
        spread = np.sqrt(z2.max(axis=-1) / z2.min(axis=-1))
    return np.nan_to_num(spread, nan=np.inf).max(axis=-1)


def _output_errors(mats: Matrices, w: np.ndarray, Cq: np.ndarray, Cu: np.ndarray):
    """Estimated relative errors of the direct solve's output FRFs, per road input's FRF.

    At each w [rad/s], X = Z^-1 G(w) (one column per road input) is solved in double precision;
    its error is estimated by one step of iterative refinement with the residual G - Z X formed
    in extended precision (numpy ``longdouble``, 64-bit mantissa on x86): dX = Z^-1 r is the
    error of X to first order (Higham, Accuracy and Stability of Numerical Algorithms, 2nd ed.,
    ch. 12), measured against a 50-digit reference to ~1 % here. Each output's error is |Cq dX|
    over the largest of its FRFs to the inputs at that frequency, so an output that is a small
    difference of large motions (the deflection of a nearly rigid strut) is checked as itself.

    Returns errors (b, nw, n_out) [-] (inf where the solve failed), the output FRFs Y
    (b, nw, n_out, m) [m/m] and Z (b, nw, n, n).
    """
    jw = 1j * w[None, :, None, None]
    Z = mats.K[:, None] + jw * mats.C[:, None] + jw**2 * mats.M[:, None]
    G = mats.Kf[:, None] + jw * mats.Cf[:, None] + jw**2 * mats.Mf[:, None]
    err = np.full(Z.shape[:2] + (Cq.shape[0],), np.inf)
    Yall = np.zeros(Z.shape[:2] + Cu.shape, dtype=complex)
    with np.errstate(all="ignore"):
        for j in range(Z.shape[0]):
            try:
                X = np.linalg.solve(Z[j], G[j])
                Zl = Z[j].astype(np.clongdouble)
                r = (G[j].astype(np.clongdouble) - Zl @ X.astype(np.clongdouble)).astype(complex)
                dX = np.linalg.solve(Z[j], r)
            except np.linalg.LinAlgError:
                continue
            Yall[j] = Cq @ X + Cu
            Y = np.abs(Yall[j]).max(axis=-1)
            dY = np.abs(Cq @ dX).max(axis=-1)
            e = np.where(Y > 0, dY / np.where(Y > 0, Y, 1.0), np.where(dY > 0, np.inf, 0.0))
            err[j] = np.nan_to_num(e, nan=np.inf)
    return err, Yall, Z


def _accurate_limit(model: LinearModel, name: str, value: float, check) -> float | None:
    """The value of parameter ``name`` nearest ``value`` (a power of ten between it and the
    default) at which ``check(model)`` passes, by bisection over decades; None if unknown."""
    if model.builder is None or model.params is None or model.batch_shape != ():
        return None
    default = model.params.specs[name].default
    if not default > 0:
        default = 1.0
    good, bad = np.log10(default), np.log10(value)
    try:
        if not check(model.with_params(**{name: default})):
            return None
        for _ in range(12):
            if abs(bad - good) <= 1:
                break
            mid = np.round((good + bad) / 2)
            if check(model.with_params(**{name: 10.0**mid})):
                good = mid
            else:
                bad = mid
    except RideComfortError:
        return None
    return float(10.0**good)


def _check_accuracy(model: LinearModel, mats: Matrices, plan, index=None):
    """Which configurations are badly scaled (diagonal spread > :data:`SCREEN_SPREAD`), and their
    direct output FRFs at the plan's check frequencies (len(suspects), nw, n_out, m) [m/m], by
    which a faster engine's result for them is verified (:func:`_verified`).

    The direct solve's accuracy is estimated there (:func:`_output_errors`); if any output's
    estimated error exceeds ``ACCURACY_SHARE * plan.tol``, a :class:`RideComfortError` names the
    output, the condition number of Z and the parameter that causes it (with the value up to
    which it is accurate)."""
    w = 2 * np.pi * plan.check_frequencies
    nodes = set(getattr(model, "internal_dofs", ()))
    rows = [i for i, d in enumerate(model.dofs) if d not in nodes] if nodes else None
    suspect = _dynamic_diagonal_spread(mats, w, rows) > SCREEN_SPREAD
    if not suspect.any():
        return suspect, None
    idx = np.flatnonzero(suspect)
    limit = ACCURACY_SHARE * plan.tol
    err, Y, Z = _output_errors(_take(mats, idx), w, plan.Cq, plan.Cu)
    worst = err.max(axis=(1, 2))
    if not np.any(worst > limit):
        return suspect, Y
    k = int(np.argmax(worst > limit))
    j = int(idx[k])
    fi, oi = np.unravel_index(int(np.argmax(np.nan_to_num(err[k], nan=np.inf))), err[k].shape)
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(Z[k, fi])
    e = err[k, fi, oi]
    what = (f"{plan.outputs[oi]} off by ~{min(e, 1.0):.0e} (limit {limit:.0e})"
            if np.isfinite(e) else f"{plan.outputs[oi]} cannot be solved for")
    state = ("singular" if not np.isfinite(cond) or cond > 1e300
             else f"ill-conditioned (cond ~{cond:.0e})")
    head = (f"K + jwC - w^2 M is {state} in double precision at {w[fi] / (2 * np.pi):.3g} Hz: "
            f"{what}")
    hit = _outlier(model, j, index)
    if hit is None:
        where = "" if mats.M.shape[0] == 1 else \
            f" (configuration {j if index is None else int(index[j])})"
        raise RideComfortError(f"{model.name}{where}: {head}; its masses, stiffnesses and "
                               "dampings span too many orders of magnitude")
    name, v, spec = hit

    def passes(m):
        return bool(_output_errors(_flatten(m.matrices()), w, plan.Cq, plan.Cu)[0].max() <= limit)

    ok = _accurate_limit(model, name, v, passes)
    if ok is None:
        advice = "use a physical value"
    elif v > ok:
        rigid = (", already rigid in the band"
                 if spec.kind in ("stiffness", "damping", "inertance") else "")
        advice = f"{name} is accurate up to ~{ok:.0e} {spec.unit}{rigid}: use at most that"
    else:
        advice = f"{name} is accurate down to ~{ok:.0e} {spec.unit}: use at least that"
    where = "" if mats.M.shape[0] == 1 else \
        f" in configuration {j if index is None else int(index[j])}"
    raise RideComfortError(f"{name} = {v:.3g} {spec.unit}{where} (default {spec.default:.3g}): "
                           f"{head}; {advice}")


def _check_connected(model: LinearModel, mats: Matrices, index=None) -> None:
    """Refuse a configuration that no road input forces (every tyre k = c = b = 0): its
    responses would be exact zeros, not a comfort result."""
    forced = np.zeros(mats.M.shape[0], dtype=bool)
    for G in (mats.Kf, mats.Cf, mats.Mf):
        forced |= np.any(G != 0, axis=(-1, -2))
    if forced.all():
        return
    j = int(np.flatnonzero(~forced)[0])
    tyres = [s.name for s in model.struts if s.road]
    where = "" if mats.M.shape[0] == 1 else \
        f" (configuration {j if index is None else int(index[j])})"
    raise RideComfortError(f"{model.name}{where} is not connected to the road: every strut to "
                           f"the road ({', '.join(tyres)}) has zero stiffness, damping and "
                           "inertance, so every response would be exactly 0; give at least one "
                           "tyre a stiffness")
