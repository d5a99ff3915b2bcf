"""The optimiser on the thesis's cases (issue 15, part 2): over each case's bounds (the grid's
range of natural frequency, damping ratio and inertance at its sites) it finds J no worse than
the best point of the thesis's grid, with J written as an expression objective of the metrics
(J = sqrt(J1^2 + J2^2), the thesis code's ratios to the base vehicle, eq. 66-68). Where a case
ties two inertances to one b (cases 3 and 4) the optimiser varies them separately: the grid is
then a subset of its space, so it must do at least as well."""
from __future__ import annotations

import pytest

from ridecomfort import design
from ridecomfort.thesis.cases import CASES, run_case

SPEC = """
speeds_kmh = [90]
road_classes = ["A"]
seed = 7
population = 40
generations = 40
[variables]
{site}_natural_frequency = {{ min = {w0}, max = {w1} }}
{site}_damping_ratio = {{ min = {z0}, max = {z1} }}
{inerters}
[objectives]
J = {{ min = "sqrt(({a} / {a0!r})**2 + ({d} / {d0!r})**2)" }}
"""


@pytest.mark.parametrize("name", list(CASES))
def test_optimiser_finds_j_no_worse_than_the_grid(name):
    case = CASES[name]
    result = run_case(name)
    best = result.best
    a, d = (("seat_combined_wrms", "cab_deflection_rms") if case.site == "cab"
            else ("seat_vertical_wrms", "seat_vertical_deflection_rms"))
    inerters = "\n".join(f"{p} = {{ min = {min(case.inertance)}, max = {max(case.inertance)} }}"
                         for p in case.inerters)
    spec = design.parse_optimize_spec(SPEC.format(
        site=case.site, w0=min(case.w_n), w1=max(case.w_n), z0=min(case.zeta),
        z1=max(case.zeta), inerters=inerters, a=a, d=d, a0=float(result.base[a]),
        d0=float(result.base[d])))
    found = design.optimize(spec)
    j = found.best["metrics"]["J"]
    assert j <= float(best["J"]) * (1 + 1e-6), (name, j, float(best["J"]), found.best)
    # where: inside the bounds, and J recomputed from the design's own metrics
    for v, (lo, hi) in zip(found.best["parameters"].values(),
                           (d_.bounds for d_ in spec.sweep.dimensions)):
        assert lo <= v <= hi
    m = found.best["metrics"]
    assert j == pytest.approx(((m[a] / result.base[a]) ** 2 + (m[d] / result.base[d]) ** 2) ** 0.5,
                              rel=1e-12)
