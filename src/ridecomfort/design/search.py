"""The searches: one objective by differential evolution (scipy) with a local polish, several by
NSGA-II (pymoo); each generation's population is one batch of the frequency engine.

One objective: :func:`scipy.optimize.differential_evolution` with ``vectorized=True`` (the
whole population per call) and the constraints as a :class:`~scipy.optimize.NonlinearConstraint`
(Lampinen's feasibility rules: a feasible design beats an infeasible one, two infeasible ones
compare by violation; no penalty, so an infeasible design is never returned as feasible), then
scipy's local polish (``trust-constr`` with constraints, L-BFGS-B without), kept only if it
improves and stays feasible. Several objectives: pymoo's NSGA-II (Deb et al. 2002) with the
constraints as inequality constraints (constraint domination); the result is the non-dominated
set of the last population, every member feasible, or, when none is, the least violating design.

Both work on the unit cube of the variables (:class:`DesignProblem`) and are seeded: the same
spec and seed give the same result, wherever the chunks run.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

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
    """The last populations' objectives and violations by their unit-cube points, so that
    scipy's separate calls of the objective and the constraints evaluate a population once."""

    def __init__(self, problem: DesignProblem, size: int = 4):
        self.problem, self.size, self.store = problem, size, {}

    def __call__(self, U: np.ndarray):
        U = np.atleast_2d(U)
        if U.shape[0] == 0:              # scipy asks for no design when none is feasible
            return (np.zeros((0, len(self.problem.spec.objectives))),
                    np.zeros((0, self.problem.n_constraints)))
        key = U.tobytes()
        if key not in self.store:
            m = self.problem.metrics(self.problem.values(U))
            F = self.problem.objectives(m)
            G = self.problem.violations(m)
            F = np.where(np.isfinite(F), F, np.inf)
            G = np.where(np.isfinite(G), G, np.inf)
            if len(self.store) >= self.size:
                self.store.pop(next(iter(self.store)))
            self.store[key] = (F, G)
        return self.store[key]


def search(problem: DesignProblem) -> OptimizeResult:
    """Run the spec's search: differential evolution for one objective, NSGA-II for several.

    Parameters
    ----------
    problem : DesignProblem
        The problem (spec, where chunks run, progress).
    """
    if len(problem.spec.objectives) == 1:
        return _single(problem)
    return _multi(problem)


def _single(problem: DesignProblem) -> OptimizeResult:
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
        # the polish's quasi-Newton notes (delta_grad == 0 where a bound is active) and "no
        # feasible solution" (the result says so itself) are not the user's business
        warnings.filterwarnings("ignore", category=UserWarning, module=r"scipy\.optimize")
        res = differential_evolution(
            objective, [(0.0, 1.0)] * n, popsize=max(1, math.ceil(spec.population / n)),
            maxiter=spec.generations, seed=spec.seed, vectorized=True, updating="deferred",
            constraints=constraints, polish=spec.polish,
            init="sobol" if n > 1 else "latinhypercube", tol=1e-6, atol=0.0)
    x = problem.values(res.x)
    metrics = problem.metrics(x)
    best = problem.design(x, metrics, 0)
    feasible = best["violation"] <= 0.0
    method = ("differential evolution (scipy), population "
              f"{max(1, math.ceil(spec.population / n)) * n}"
              + (", polished" if spec.polish else ""))
    return OptimizeResult(best, [best], problem.evaluations, feasible, method,
                          str(res.message))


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
    metrics = problem.metrics(x)
    front = [problem.design(x, metrics, i) for i in range(x.shape[0])]
    if feasible and any(d["violation"] > 0 for d in front):
        raise RideComfortError("internal: NSGA-II returned an infeasible member of the front")
    return OptimizeResult(front[0], front, problem.evaluations, feasible,
                          f"NSGA-II (pymoo), population {spec.population}, "
                          f"{spec.generations} generations",
                          f"{len(front)} non-dominated designs" if feasible
                          else "no design met every constraint")
