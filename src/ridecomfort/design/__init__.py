"""Design, not only analysis: constrained single- and multi-objective optimisation of any
vehicle's parameters (network parameters included) over its operating conditions.

An optimisation spec (:mod:`ridecomfort.design.spec`) names the variables and their bounds, the
objectives (metrics to minimise or maximise) and constraints (bounds on metrics, met in every
condition), the speeds and road classes, and how the conditions combine. Each generation of the
search is one batch of the frequency engine (:mod:`ridecomfort.design.problem`); one objective
is searched by differential evolution with a local polish, several by NSGA-II
(:mod:`ridecomfort.design.search`); :mod:`ridecomfort.design.report` writes the designs, a
Pareto plot and a summary.
"""
from __future__ import annotations

import contextlib
import math
import sys

from ..sweep.run import ChunkRunner
from .problem import DesignProblem
from .search import OptimizeResult, search
from .spec import Constraint, OptimizeSpec, load_optimize_spec, parse_optimize_spec

__all__ = ["OptimizeSpec", "Constraint", "OptimizeResult", "DesignProblem", "load_optimize_spec",
           "parse_optimize_spec", "optimize"]


def optimize(spec: OptimizeSpec, *, workers: int = 1, scheduler=None,
             progress: bool = False, x0=None) -> OptimizeResult:
    """Search the spec's design space; see :mod:`ridecomfort.design.search`.

    Parameters
    ----------
    spec : OptimizeSpec
        From :func:`load_optimize_spec` or :func:`parse_optimize_spec`.
    workers : int
        Local processes for the chunks [-] (1: in this process); not used with ``scheduler``.
    scheduler : str or dask.distributed.Client, optional
        A Dask distributed cluster's address (``"tcp://HOST:PORT"``) or client.
    progress : bool
        A tqdm progress bar of designs evaluated on stderr.
    x0 : ndarray, optional
        A design to start from [variables' units, in the spec's order] (one objective); the
        result is then at least as good as it.
    """
    from tqdm import tqdm

    n = len(spec.variables)
    per_generation = spec.population
    if len(spec.objectives) == 1:          # scipy: popsize x n, rounded up to 2^k for Sobol
        per_generation = math.ceil(spec.population / n) * n
        per_generation = 2 ** math.ceil(math.log2(per_generation)) if n > 1 else per_generation
    total = per_generation * (spec.generations + 1)     # an estimate: a search may stop early
    if len(spec.objectives) == 1 and spec.polish:
        total += 30 * (n + 1)                           # the polish: a few dozen gradients
    # no tqdm at all without a bar: its write lock is a multiprocessing lock, which a worker
    # process of the layout study would leak (a resource_tracker warning) when stopped
    bar = (tqdm(total=total, unit="design", file=sys.stderr, desc="optimize",
                dynamic_ncols=True) if progress else contextlib.nullcontext())
    with ChunkRunner(workers, scheduler) as runner, bar:
        return search(DesignProblem(spec, runner, bar if progress else None), x0)
