"""The searches: one objective by differential evolution (scipy) with a local polish, several by
NSGA-II (pymoo); each generation's population is one batch of the frequency engine.

One objective: :func:`scipy.optimize.differential_evolution` with ``vectorized=True`` (the
whole population per call) and the constraints as a :class:`~scipy.optimize.NonlinearConstraint`
(Lampinen's feasibility rules: a feasible design beats an infeasible one, two infeasible ones
compare by violation; no penalty, so an infeasible design is never returned as feasible), then
a local polish: SLSQP from the best design with forward-difference gradients, each gradient
one batch of n + 1 designs, kept only if the polished design is feasible and better. Several objectives: pymoo's NSGA-II (Deb et al. 2002) with the
constraints as inequality constraints (constraint domination); the result is the non-dominated
set of the last population, every member feasible, or, when none is, the least violating design.

Both work on the unit cube of the variables (:class:`DesignProblem`) and are seeded: the same
spec and seed give the same result, wherever the chunks run.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, replace

import numpy as np

from ..errors import RideComfortError
from .problem import DesignProblem

__all__ = ["OptimizeResult", "search"]


@dataclass
class OptimizeResult:
    """What a search found.

    Attributes
    ----------
    best : dict
        The best design (single objective) or the front's design best in the first objective:
        ``{"parameters", "metrics", "by_condition", "violation"}`` [SI].
    front : list of dict
        The non-dominated designs (several objectives; the best alone for one), same layout.
    evaluations : int
        Designs evaluated [-] (each in every condition).
    feasible : bool
        Whether ``best`` meets every constraint.
    method : str
        What searched.
    message : str
        The search's own account of how it ended.
    """

    best: dict
    front: list
    evaluations: int
    feasible: bool
    method: str
    message: str


class _Memo:
    """Objectives and violations of the designs evaluated lately, by their unit-cube point, so
    that a design is evaluated once: scipy asks for the constraints of a whole population and
    then for the objective of its feasible part; only new rows go to the engine."""

    def __init__(self, problem: DesignProblem, size: int = 4096):
        self.problem, self.size, self.rows = problem, size, {}

    def __call__(self, U: np.ndarray):
        U = np.atleast_2d(np.asarray(U, dtype=float))
        n_obj, n_con = len(self.problem.spec.objectives), self.problem.n_constraints
        keys = [u.tobytes() for u in U]
        todo = [k for k in dict.fromkeys(keys) if k not in self.rows]
        if todo:
            fresh = np.array([np.frombuffer(k) for k in todo])
            m = self.problem.metrics(self.problem.values(fresh))
            F = self.problem.objectives(m)
            G = self.problem.violations(m)
            F = np.where(np.isfinite(F), F, np.inf)
            G = np.where(np.isfinite(G), G, np.inf)
            if len(self.rows) + len(todo) > self.size:    # forget all but this call's designs
                wanted = set(keys)
                self.rows = {k: v for k, v in self.rows.items() if k in wanted}
            for k, f, g in zip(todo, F, G):
                self.rows[k] = (f, g)
        if not keys:                     # scipy asks for no design when none is feasible
            return np.zeros((0, n_obj)), np.zeros((0, n_con))
        F = np.array([self.rows[k][0] for k in keys]).reshape(len(keys), n_obj)
        G = np.array([self.rows[k][1] for k in keys]).reshape(len(keys), n_con)
        return F, G


def search(problem: DesignProblem, x0=None) -> OptimizeResult:
    """Run the spec's search: differential evolution for one objective, NSGA-II for several.

    Parameters
    ----------
    problem : DesignProblem
        The problem (spec, where chunks run, progress).
    x0 : ndarray, optional
        A design to start from [variables' units] (one objective: it replaces a member of the
        first population, so the result is at least as good as it); e.g. the optimum of a
        simpler layout that this one contains.
    """
    if x0 is not None and len(problem.spec.objectives) > 1:
        raise ValueError("x0 applies to a single-objective search")
    result = (_single(problem, x0) if len(problem.spec.objectives) == 1
              else _multi(problem))
    if problem.unusable:
        result = replace(result, message=result.message + (
            f"; {problem.unusable} designs could not be evaluated (the frequency integration "
            "did not converge: a lightly damped mode) and counted as infeasible"))
    return result


def _single(problem: DesignProblem, x0=None) -> OptimizeResult:
    from scipy.optimize import NonlinearConstraint, differential_evolution

    spec, n = problem.spec, problem.n_var
    memo = _Memo(problem)

    def objective(Ut):                   # scipy: (N, S) for a population, (N,) for one design
        F, _ = memo(np.asarray(Ut).T)
        return F[:, 0] if np.ndim(Ut) == 2 else float(F[0, 0])

    def violation(Ut):
        _, G = memo(np.asarray(Ut).T)
        return G.T if np.ndim(Ut) == 2 else G[0]

    constraints = ()
    if spec.constraints:
        constraints = (NonlinearConstraint(violation, -np.inf, 0.0),)
    with warnings.catch_warnings():
        # "no feasible solution" (the result says so itself) is not a warning for the user
        warnings.filterwarnings("ignore", category=UserWarning, module=r"scipy\.optimize")
        res = differential_evolution(
            objective, [(0.0, 1.0)] * n, popsize=max(1, math.ceil(spec.population / n)),
            maxiter=spec.generations, seed=spec.seed, vectorized=True, updating="deferred",
            constraints=constraints, polish=False,
            init="sobol" if n > 1 else "latinhypercube", tol=1e-6, atol=0.0,
            x0=None if x0 is None else np.clip(problem.unit(np.asarray(x0, float)[None])[0],
                                               0.0, 1.0))
        u = _polish(memo, np.asarray(res.x, dtype=float)) if spec.polish else res.x
    x = problem.values(u)
    metrics = problem.metrics(x, every=True)
    best = problem.design(x, metrics, 0)
    feasible = best["violation"] <= 0.0
    # Sobol initialisation rounds the population up to a power of 2 (scipy)
    method = (f"differential evolution (scipy), population {len(res.population)}"
              + (", polished" if spec.polish else ""))
    return OptimizeResult(best, [best], problem.evaluations, feasible, method,
                          str(res.message))


#: Forward-difference step of the polish's gradients on the unit cube [-].
_STEP = 1e-6


def _polish(memo: _Memo, u0: np.ndarray) -> np.ndarray:
    """SLSQP from differential evolution's best ``u0`` with forward-difference gradients, each
    gradient one batch of n + 1 designs; kept only if it is feasible and better (its own check,
    on the design itself, not on scipy's word)."""
    from scipy.optimize import minimize

    n = u0.size

    def batch(u):
        steps = np.where(u + _STEP <= 1.0, _STEP, -_STEP)
        U = np.vstack([u, u + np.diag(steps)])
        F, G = memo(U)
        return F[0, 0], (F[1:, 0] - F[0, 0]) / steps, G[0], (G[1:] - G[0]).T / steps

    cons = ()
    if memo.problem.n_constraints:
        cons = ({"type": "ineq", "fun": lambda u: -batch(u)[2], "jac": lambda u: -batch(u)[3]},)
    res = minimize(lambda u: batch(u)[0], u0, jac=lambda u: batch(u)[1], method="SLSQP",
                   bounds=[(0.0, 1.0)] * n, constraints=cons,
                   options={"maxiter": 100, "ftol": 1e-12})
    u1 = np.clip(np.asarray(res.x, dtype=float), 0.0, 1.0)
    (F0, G0), (F1, G1) = memo(u0[None]), memo(u1[None])
    if np.all(G1 <= 0) and (F1[0, 0] < F0[0, 0] or np.any(G0 > 0)):
        return u1
    return u0


def _multi(problem: DesignProblem) -> OptimizeResult:
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.optimize import minimize

    spec, memo = problem.spec, _Memo(problem)
    n_con = problem.n_constraints

    class _Problem(Problem):
        def __init__(self):
            super().__init__(n_var=problem.n_var, n_obj=len(spec.objectives),
                             n_ieq_constr=n_con, xl=0.0, xu=1.0)

        def _evaluate(self, U, out, *args, **kwargs):
            F, G = memo(U)
            out["F"] = F
            if n_con:
                out["G"] = G

    res = minimize(_Problem(), NSGA2(pop_size=spec.population), ("n_gen", spec.generations),
                   seed=spec.seed, verbose=False)
    if res.X is not None:
        U = np.atleast_2d(res.X)
        feasible = True
    else:                                          # nothing feasible: the least violating
        pop = res.pop
        cv = pop.get("CV").reshape(-1)
        U = np.atleast_2d(pop.get("X")[int(np.argmin(cv))])
        feasible = False
    order = np.lexsort(np.atleast_2d(memo(U)[0]).T[::-1])    # by the first objective
    U = U[order]
    x = problem.values(U)
    metrics = problem.metrics(x, every=True)
    front = [problem.design(x, metrics, i) for i in range(x.shape[0])]
    if feasible and any(d["violation"] > 0 for d in front):
        raise RideComfortError("internal: NSGA-II returned an infeasible member of the front")
    return OptimizeResult(front[0], front, problem.evaluations, feasible,
                          f"NSGA-II (pymoo), population {spec.population}, "
                          f"{spec.generations} generations",
                          f"{len(front)} non-dominated designs" if feasible
                          else "no design met every constraint")
