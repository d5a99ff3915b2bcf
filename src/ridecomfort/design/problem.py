"""An optimisation problem as batches: a population of designs -> objectives and constraint
violations, every design evaluated by the frequency engine in every condition at once.

A population is one sweep of the spec's vehicle (:func:`ridecomfort.sweep.evaluate_chunk`: the
update engine on a batch that varies a few elements, the modal engine otherwise; road classes
as exact rescalings of RMS values), in chunks on this process, a process pool or a Dask cluster
(:class:`ridecomfort.sweep.run.ChunkRunner`). The search works on the unit cube of the variables
(log-uniform ones in log), so that a variable's scale does not steer it.

Objectives are minimised (a ``"max"`` objective as its negative); a constraint's violation is
normalised by its bound, ``(value - hi) / |hi|`` and ``(lo - value) / |lo|`` (1 where the bound
is 0), <= 0 where it holds, the largest over the conditions.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import RideComfortError
from ..sweep.run import ChunkRunner, task_base
from ..sweep.spec import parameter_values
from .spec import OptimizeSpec

__all__ = ["DesignProblem"]


class DesignProblem:
    """Batches of designs of an :class:`OptimizeSpec`, evaluated and counted.

    Parameters
    ----------
    spec : OptimizeSpec
        The validated problem.
    runner : ChunkRunner
        Where the chunks run.
    progress : tqdm, optional
        Advanced by designs evaluated.
    """

    def __init__(self, spec: OptimizeSpec, runner: ChunkRunner, progress=None):
        self.spec, self.runner, self.progress = spec, runner, progress
        self.dims = spec.sweep.dimensions
        needed = {c.metric for c in spec.constraints}
        for name, _, expr in spec.objectives:
            needed |= {name} if expr is None else set(expr.names)
        # the search computes only what it needs (the engine's work grows with the outputs);
        # a result is reported with every metric (``every``)
        self.base = task_base(replace(spec.sweep, metrics=tuple(sorted(needed))))
        self._every = task_base(replace(spec.sweep, metrics=()))
        self.evaluations = 0
        self.unusable = 0          # designs the engine could not evaluate (NaN metrics)
        self.units: dict = {}

    @property
    def n_var(self) -> int:
        """Number of variables [-]."""
        return len(self.dims)

    @property
    def n_constraints(self) -> int:
        """Number of constraint columns [-] (a metric bounded on both sides has two)."""
        return sum(np.isfinite(c.hi) + np.isfinite(c.lo) for c in self.spec.constraints)

    # ---------------------------------------------------------------- unit cube <-> values
    def values(self, u: np.ndarray) -> np.ndarray:
        """Variables' values [their units] of unit-cube points ``u`` (n, n_var) [-].

        Parameters
        ----------
        u : ndarray
            Points in [0, 1]^n_var [-].
        """
        u = np.clip(np.atleast_2d(np.asarray(u, dtype=float)), 0.0, 1.0)
        out = np.empty_like(u)
        for j, d in enumerate(self.dims):
            lo, hi = d.bounds
            out[:, j] = (np.exp(np.log(lo) + u[:, j] * (np.log(hi) - np.log(lo))) if d.log
                         else lo + u[:, j] * (hi - lo))
        return out

    def unit(self, x: np.ndarray) -> np.ndarray:
        """Unit-cube points [-] of variables' values ``x`` (n, n_var) [their units].

        Parameters
        ----------
        x : ndarray
            Values of the variables [their units].
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        out = np.empty_like(x)
        for j, d in enumerate(self.dims):
            lo, hi = d.bounds
            out[:, j] = ((np.log(x[:, j]) - np.log(lo)) / (np.log(hi) - np.log(lo)) if d.log
                         else (x[:, j] - lo) / (hi - lo))
        return out

    # --------------------------------------------------------------------------- evaluation
    def metrics(self, x: np.ndarray, every: bool = False) -> dict:
        """The metrics the objectives and constraints need (with ``every``, all the vehicle's
        too) of designs ``x`` (n, n_var) [variables' units] in every condition:
        {name: (n, n_speeds, n_roads)} [SI]. A design the engine cannot evaluate (its
        frequency integration does not converge) has NaN metrics, counted in ``unusable``: an
        infinitely bad, infeasible design to the search.

        The needed metrics are always those of the search's own evaluation (the integration's
        refinement depends on which metrics it serves, to within its tolerance), so that a
        design found feasible stays feasible when reported with ``every``.

        Parameters
        ----------
        x : ndarray
            Values of the variables [their units].
        every : bool
            Also every other metric of the vehicle (for reporting a result).
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n = x.shape[0]
        points = {d.name: x[:, j] for j, d in enumerate(self.dims)}
        values = parameter_values(self.spec.sweep, points)
        bar = self.progress if self.progress is not None else _NoBar(n)
        out = self._needed(values, n, bar)
        if every:                   # in the vehicle's order; a failing design: the needed only
            try:
                rest = self._run(values, n, self.spec.sweep.chunk_size, _NoBar(n), self._every)
            except RideComfortError:
                rest = {}
            out = {**{k: out.get(k, v) for k, v in rest.items()}, **out}
        for name, _, expr in self.spec.objectives:       # expression objectives, per condition
            if expr is not None:
                out[name] = np.asarray(expr.evaluate({k: out[k] for k in expr.names}), float)
        self.evaluations += n
        return out

    def _needed(self, values: dict, n: int, bar) -> dict:
        """The needed metrics of ``n`` designs; each design alone where the batch fails."""
        try:
            out = self._run(values, n, self.spec.sweep.chunk_size, bar)
        except RideComfortError as exc:
            # a design the engine cannot evaluate (a mode so lightly damped that the frequency
            # integration does not converge, at a corner of the bounds) must not end the
            # search: each design alone, and the ones that fail are unusable (NaN metrics:
            # infinitely bad, infeasible)
            out, failed = None, []
            for i in range(n):
                try:
                    one = self._run({k: v[i:i + 1] for k, v in values.items()}, 1, 1, _NoBar(1))
                except RideComfortError:
                    failed.append(i)
                    continue
                if out is None:
                    out = {k: np.full((n,) + v.shape[1:], np.nan) for k, v in one.items()}
                for k, v in one.items():
                    out[k][i] = v[0]
            if out is None:
                raise exc from None
            self.unusable += len(failed)
        return out

    def _run(self, values: dict, n: int, size: int, bar, base: dict | None = None) -> dict:
        """The metrics of ``n`` designs' parameter ``values`` [SI], in chunks of ``size``: the
        needed ones, or those of ``base`` (a :func:`task_base`)."""
        base = self.base if base is None else base
        tasks = ({**base, "start": s, "stop": min(s + size, n),
                  "values": {k: v[s:s + size] for k, v in values.items()}}
                 for s in range(0, n, size))
        out = None
        for res in self.runner.run(tasks, bar):
            if out is None:
                out = {k: np.empty((n,) + v.shape[1:]) for k, v in res["metrics"].items()}
                self.units = res["units"]
            for k, v in res["metrics"].items():
                out[k][res["start"]:res["stop"]] = v
        return out

    def combined(self, metrics: dict, name: str, sense: str) -> np.ndarray:
        """A metric over the conditions as the spec combines it (worst or weighted) [SI], (n,).

        Parameters
        ----------
        metrics : dict
            From :meth:`metrics`.
        name : str
            The metric.
        sense : {"min", "max"}
            The objective's sense (which condition is the worst).
        """
        v = metrics[name].reshape(metrics[name].shape[0], -1)
        if self.spec.weights is not None:
            return v @ self.spec.weights
        return v.max(axis=1) if sense == "min" else v.min(axis=1)

    def objectives(self, metrics: dict) -> np.ndarray:
        """(n, n_obj) objective values to minimise (a "max" objective negated) [SI].

        Parameters
        ----------
        metrics : dict
            From :meth:`metrics`.
        """
        cols = [self.combined(metrics, m, s) * (1.0 if s == "min" else -1.0)
                for m, s, _ in self.spec.objectives]
        return np.nan_to_num(np.stack(cols, axis=1), nan=np.inf)     # unusable: worst

    def violations(self, metrics: dict) -> np.ndarray:
        """(n, n_constraints) normalised violations, <= 0 where a constraint holds [-].

        Parameters
        ----------
        metrics : dict
            From :meth:`metrics`.
        """
        cols = []
        for c in self.spec.constraints:
            v = metrics[c.metric].reshape(metrics[c.metric].shape[0], -1)
            if np.isfinite(c.hi):
                cols.append(((v - c.hi) / (abs(c.hi) or 1.0)).max(axis=1))
            if np.isfinite(c.lo):
                cols.append(((c.lo - v) / (abs(c.lo) or 1.0)).max(axis=1))
        n = next(iter(metrics.values())).shape[0]
        out = np.stack(cols, axis=1) if cols else np.zeros((n, 0))
        return np.nan_to_num(out, nan=np.inf)                          # unusable: infeasible

    def design(self, x, metrics: dict, i: int) -> dict:
        """Design ``i`` as plain data: its parameters [SI], each metric combined over the
        conditions and per condition [SI], its largest violation [-].

        Parameters
        ----------
        x : ndarray
            Values of the variables [their units], (n, n_var).
        metrics : dict
            From :meth:`metrics`.
        i : int
            The design's row.
        """
        senses = {m: s for m, s, _ in self.spec.objectives}
        out = {"parameters": {d.name: float(x[i, j]) for j, d in enumerate(self.dims)},
               "metrics": {k: float(self.combined({k: v[i:i + 1]}, k, senses.get(k, "min"))[0])
                           for k, v in metrics.items()},
               "by_condition": {k: v[i].reshape(-1).tolist() for k, v in metrics.items()}}
        g = self.violations({k: v[i:i + 1] for k, v in metrics.items()})
        out["violation"] = float(max(g.max(initial=0.0), 0.0))
        return out


class _NoBar:
    """A stand-in for tqdm when there is no progress bar."""

    def __init__(self, total: int):
        self.total = total

    def update(self, n: int) -> None:
        """Nothing to show.

        Parameters
        ----------
        n : int
            Designs done [-].
        """
