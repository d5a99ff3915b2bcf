"""The layout study the thesis could not do: the best of Smith's layouts S1-S8 and Ning's device
at every inerter site of the truck (issue 15, part 3).

For each site (the thesis's five: seat vertical and fore-aft, cab front and rear vertical, cab
front fore-aft) and each layout, the site's element becomes the layout's network
(:func:`ridecomfort.networks.smith_layout`, :func:`ridecomfort.networks.ning_device` in parallel
with a spring and a damper) and its values are optimised (:func:`ridecomfort.design.optimize`,
differential evolution with a polish) for the seat's weighted acceleration, the vector sum of
its fore-aft and vertical a_w (``seat_combined_wrms``, ISO 2631-1 clause 8.2; the thesis's a),
at its worst over 60 and 90 km/h on ISO 8608 classes A and B (the thesis's conditions and its
90 km/h one), with and without gravity's geometric stiffness.

A layout's search starts from the optimum of the layouts it contains (:data:`CONTAINS`,
:data:`ORDER`), so a richer layout is not reported worse than one it contains: exactly where the
contained one is a value of 0 (S3 from S1, S5 from S4, S6 from S5, S8 from S7), to ~0.1 % where it
is a series spring made 1000x stiff (S2, S7, S8 from S6) or Ning's 1 g series inerter. The
table's differences between layouts are then the layouts', not the search's luck.

The travel constraint: the site's RMS deflection (its own element's stroke, e.g.
``cab_front_fore_aft_deflection_rms``) may not exceed the thesis's passive suspension's (its
Table 3 values, no inerter) at its own worst condition, 90 km/h on class B. A mechanism is sized
for the travel the passive suspension uses, so a layout may not buy comfort with travel. (The
thesis's cab deflection, the cab's centre of gravity against the chassis under it, would not do
for the cab sites: a fore-aft bushing's stroke barely moves it.)

Bounds (stated in :data:`BOUNDS`): the main spring 1/4-4x the thesis's, the damper 1/10-4x, the
inertances 0 to ~3x the thesis's largest (seat 100 kg, cab 1000 kg), the centring springs of
S5-S8 0-20x and the series springs (S2's k1, S7's and S8's k3) 1/20-1000x the main spring's
thesis value, Ning's series damper 1/10-10x. The layouts' extra
values are parameters added to the truck (:func:`ridecomfort.vehicles.tractor_semitrailer.
with_added`), named after the site, e.g. ``k1_sz``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from .. import design, networks
from ..vehicles.tractor_semitrailer import SPECS

__all__ = ["SITES", "LAYOUTS", "BOUNDS", "SPEEDS_KMH", "ROAD_CLASSES", "OBJECTIVE",
           "LayoutResult", "site_spec_text", "travel_limits", "run_layout_study",
           "study_table", "table_rows", "study_markdown", "study_fronts", "front_spec_text", "optimise_site", "network_text", "results_json", "results_csv", "baseline",
           "promising", "comfort_travel_front", "study_json", "CONTAINS", "ORDER",
           "optimise_site_layouts", "best_layout", "TIE",
           "results_from_json"]

#: The inerter sites: element name -> (parameter suffix, travel metric, largest inertance [kg]).
SITES = {
    "seat vertical": ("sz", "seat_vertical_deflection_rms", 100.0),
    "seat fore-aft": ("sx", "seat_fore_aft_deflection_rms", 100.0),
    "cab front vertical": ("cfz", "cab_front_vertical_deflection_rms", 1000.0),
    "cab rear vertical": ("crz", "cab_rear_vertical_deflection_rms", 1000.0),
    "cab front fore-aft": ("cfx", "cab_front_fore_aft_deflection_rms", 1000.0),
}
#: The layouts: Smith's S1-S8 (thesis Fig. 2.12) and Ning's device in parallel with a spring and
#: a damper ("Ning"); the extra values each needs beyond k, c, b.
LAYOUTS = {"S1": (), "S2": ("k1",), "S3": (), "S4": (), "S5": ("k1",), "S6": ("k1", "k2"),
           "S7": ("k1", "k3"), "S8": ("k1", "k2", "k3"), "Ning": ("b2", "c2")}
#: Bounds as factors of the site's thesis value (k, c) or absolute (b, b2: 0 to the site's
#: largest inertance); k1-k3 relative to the main spring's thesis value.
#: Centring springs (k1, k2 of S5-S8) reach 0, where the layout is the one without them; series
#: springs (k1 of S2, k3 of S7, S8) reach 1000x, practically rigid (:data:`CONTAINS`).
BOUNDS = {"k": (0.25, 4.0), "c": (0.1, 4.0), "centring": (0.0, 20.0), "series": (0.05, 1000.0),
          "c2": (0.1, 10.0)}
#: Operating conditions: speeds [km/h] and ISO 8608 classes; the worst condition counts.
SPEEDS_KMH = (60.0, 90.0)
ROAD_CLASSES = ("A", "B")
#: What is minimised: the seat's vector sum of weighted accelerations [m/s^2].
OBJECTIVE = "seat_combined_wrms"
_KINDS = {"k": "stiffness", "k1": "stiffness", "k2": "stiffness", "k3": "stiffness",
          "c": "damping", "c2": "damping", "b": "inertance", "b2": "inertance"}


@dataclass(frozen=True)
class LayoutResult:
    """One site x layout x gravity optimisation.

    Attributes
    ----------
    site, layout : str
        The element and the layout.
    gravity : bool
        Gravity's geometric stiffness included.
    objective : float
        The best seat a_w, worst over the conditions [m/s^2].
    travel : float
        The site's RMS deflection at that design, worst over the conditions [m].
    limit : float
        The travel limit [m].
    feasible : bool
        Whether the design meets it.
    parameters : dict
        The design's values [SI].
    evaluations : int
        Designs evaluated [-].
    """

    site: str
    layout: str
    gravity: bool
    objective: float
    travel: float
    limit: float
    feasible: bool
    parameters: dict
    evaluations: int


def _names(site: str, layout: str) -> dict:
    """The layout's value names at the site: {"k": "k_sz", ..., "k1": "k1_sz", ...}."""
    s = SITES[site][0]
    names = {"k": f"k_{s}", "c": f"c_{s}"}
    if layout not in ("S1", "S2"):
        names["b"] = f"b_{s}"
    names.update({x: f"{x}_{s}" for x in LAYOUTS[layout]})
    return names


def network_text(site: str, layout: str) -> str:
    """The site's element as the layout's network, in text form (values are parameter names).

    Parameters
    ----------
    site, layout : str
        One of :data:`SITES` and of :data:`LAYOUTS`.
    """
    n = _names(site, layout)
    if layout == "Ning":
        dev = networks.ning_device(b1=n["b"], b2=n["b2"], c=n["c2"])
        return f"parallel(spring({n['k']}), damper({n['c']}), {dev})"
    return str(networks.smith_layout(layout, **{x: n[x] for x in ("k", "c", "b", "k1", "k2", "k3")
                                                 if x in n}))


def _bounds(site: str, name: str, layout: str) -> tuple:
    """(lo, hi, log) of a value of the layout at the site [SI]."""
    s, _, bmax = SITES[site]
    if name in ("b", "b2"):
        return 0.0, bmax, False
    ref = SPECS[f"k_{s}" if name.startswith("k") else f"c_{s}"].default
    role = ("series" if name == "k3" or (name == "k1" and layout == "S2") else
            "centring" if name in ("k1", "k2") else name)
    lo, hi = BOUNDS[role]
    return lo * ref, hi * ref, lo > 0


def travel_limits(gravity: bool = False) -> dict:
    """Per site, the thesis's passive suspension's RMS deflection at its worst condition [m]
    (:data:`SPEEDS_KMH`, :data:`ROAD_CLASSES`): the travel a layout may use.

    Parameters
    ----------
    gravity : bool
        Include gravity's geometric stiffness.
    """
    return baseline(gravity)[1]


def baseline(gravity: bool = False) -> tuple:
    """(the seat a_w [m/s^2], per site the RMS deflection [m]) of the thesis's passive
    suspension (its parameters, no inerter), each at its worst condition.

    Parameters
    ----------
    gravity : bool
        Include gravity's geometric stiffness.
    """
    from ..frequency import evaluate
    from ..iso8608 import Road, kmh
    from ..vehicles.tractor_semitrailer import tractor_semitrailer
    from ..gravity import STANDARD_GRAVITY
    model = tractor_semitrailer(gravity=STANDARD_GRAVITY if gravity else 0.0)
    worst, a_w = {}, 0.0
    for v in SPEEDS_KMH:
        for c in ROAD_CLASSES:
            ev = evaluate(model, kmh(v), Road.iso(c))
            a_w = max(a_w, float(ev.metrics[OBJECTIVE]))
            for site, (_, metric, _) in SITES.items():
                worst[site] = max(worst.get(site, 0.0), float(ev.metrics[metric]))
    return a_w, worst


def site_spec_text(site: str, layout: str, limit: float, *, gravity: bool = False,
                   population: int = 32, generations: int = 40, seed: int = 15) -> str:
    """The :mod:`ridecomfort.design` spec (TOML) of one site x layout optimisation.

    Parameters
    ----------
    site, layout : str
        One of :data:`SITES` and of :data:`LAYOUTS`.
    limit : float
        The site's travel limit [m] (:func:`travel_limits`).
    gravity : bool
        Include gravity's geometric stiffness.
    population, generations : int
        The search's budget [-].
    seed : int
        Its seed.
    """
    names = _names(site, layout)
    metric = SITES[site][1]
    lines = ['vehicle = "tractor_semitrailer"', f"seed = {seed}",
             f"speeds_kmh = {list(SPEEDS_KMH)}", f"road_classes = {json.dumps(ROAD_CLASSES)}",
             f"gravity = {'true' if gravity else 'false'}", f"population = {population}",
             f"generations = {generations}", "[added_parameters]"]
    for x in LAYOUTS[layout]:
        lo, hi, _ = _bounds(site, x, layout)
        lines.append(f'{names[x]} = {{ value = {float(np.sqrt(lo * hi))!r}, kind = '
                     f'"{_KINDS[x]}", description = "{layout} {x} at the {site}" }}')
    lines += ["[networks]", f'"{site}" = "{network_text(site, layout)}"', "[variables]"]
    for x, name in names.items():
        lo, hi, log = _bounds(site, x, layout)
        scale = ", log = true" if log else ""
        lines.append(f"{name} = {{ min = {float(lo)!r}, max = {float(hi)!r}{scale} }}")
    lines += ["[objectives]", f'{OBJECTIVE} = "min"', "[constraints]",
              f"{metric} = {{ max = {limit!r} }}"]
    return "\n".join(lines) + "\n"


def front_spec_text(site: str, layout: str, *, gravity: bool = False, population: int = 40,
                    generations: int = 30, seed: int = 15) -> str:
    """The spec (TOML) of the comfort-vs-travel front of one site x layout: the seat a_w and the
    site's RMS deflection, both minimised (NSGA-II), with the study's bounds.

    Parameters
    ----------
    site, layout, gravity, population, generations, seed : str, str, bool, int, int, int
        As for :func:`site_spec_text` (the budget [-]).
    """
    text = site_spec_text(site, layout, 1.0, gravity=gravity, population=population,
                          generations=generations, seed=seed)
    head, _, _ = text.partition("[objectives]")
    return head + f'[objectives]\n{OBJECTIVE} = "min"\n{SITES[site][1]} = "min"\n'


#: The layouts each contains (its values set so, it is that layout, to within its bounds), and
#: how: a value at its lower ("lo") or upper ("hi") bound, equal to another value, or a number
#: (Ning's b2 cannot be 0: a zero inerter in series leaves its node held by nothing).
#: A layout's search starts from the best of these optima, so it is at least as good as them.
CONTAINS = {"S2": (("S1", {"k1": "hi"}),), "S3": (("S1", {"b": 0.0}),),
            "S5": (("S4", {"k1": "lo"}),), "S6": (("S5", {"k2": "k1"}),),
            "S7": (("S5", {"k3": "hi"}),), "S8": (("S6", {"k3": "hi"}), ("S7", {"k2": "k1"})),
            "Ning": (("S3", {"b2": 1e-3, "c2": "mid"}),)}   # 1 g: no force below ~1e5 rad/s
#: The order the layouts of a site are optimised in: each after the ones it contains.
ORDER = ("S1", "S3", "S4", "S2", "S5", "S6", "S7", "S8", "Ning")


def _start(site: str, layout: str, done: dict):
    """The design [SI, in the layout's variable order] a layout's search starts from: the best
    feasible optimum of a layout it contains (:data:`CONTAINS`) set into it; None if none."""
    names = _names(site, layout)
    best = None
    for inner, rule in CONTAINS.get(layout, ()):
        r = done.get(inner)
        if r is None or not r.feasible or (best is not None and r.objective >= best[0].objective):
            continue
        values = []
        for x, name in names.items():
            if name in r.parameters:
                values.append(r.parameters[name])
                continue
            how, (lo, hi, _) = rule[x], _bounds(site, x, layout)
            bound = {"lo": lo, "hi": hi, "mid": float(np.sqrt(lo * hi))}
            values.append(bound[how] if how in bound else
                          r.parameters[names[how]] if isinstance(how, str) else float(how))
        best = (r, values)
    return None if best is None else np.array(best[1], dtype=float)


def optimise_site_layouts(site: str, gravities, limits: dict, layouts, population: int,
                          generations: int, seed: int) -> list:
    """The site's layouts optimised in :data:`ORDER` for each gravity setting, each search
    started from the optimum of a layout it contains; then, as gravity moves a design's values
    by ~1 %, a layout whose optimum with the other setting is > 0.5 % better is searched again
    from that design (the first search found a worse local optimum), keeping the better.
    Returns :class:`LayoutResult` s, gravity settings in turn, layouts in the order given.

    Parameters
    ----------
    site : str
        One of :data:`SITES`.
    gravities : sequence of bool
        Without and/or with gravity's geometric stiffness.
    limits : dict
        The site's travel limit per gravity setting [m].
    layouts : sequence of str
        Which of :data:`LAYOUTS`.
    population, generations : int
        Each search's budget [-].
    seed : int
        Its seed.
    """
    order = [lay for lay in ORDER if lay in layouts]
    done = {g: {} for g in gravities}
    for g in gravities:
        for layout in order:
            done[g][layout] = optimise_site(site, layout, g, limits[g], population, generations,
                                            seed, x0=_start(site, layout, done[g]))
    for g in gravities:
        for layout in order:
            others = [done[h][layout] for h in gravities if h != g and done[h][layout].feasible]
            mine = done[g][layout]
            if others and others[0].objective < mine.objective * 0.995:
                x0 = [others[0].parameters[n] for n in _names(site, layout).values()]
                again = optimise_site(site, layout, g, limits[g], population, generations,
                                      seed, x0=np.array(x0))
                if again.feasible and (not mine.feasible or again.objective < mine.objective):
                    done[g][layout] = again
    return [done[g][lay] for g in gravities for lay in layouts]


def optimise_site(site: str, layout: str, gravity: bool, limit: float, population: int,
                  generations: int, seed: int, x0=None) -> LayoutResult:
    """One site x layout x gravity optimisation (:func:`site_spec_text`, then
    :func:`ridecomfort.design.optimize` in this process).

    Parameters
    ----------
    site, layout : str
        One of :data:`SITES` and of :data:`LAYOUTS`.
    gravity : bool
        Include gravity's geometric stiffness.
    limit : float
        The site's travel limit [m].
    population, generations : int
        The search's budget [-].
    seed : int
        Its seed.
    x0 : ndarray, optional
        A design to start from [SI, in the layout's variable order].
    """
    spec = design.parse_optimize_spec(site_spec_text(
        site, layout, limit, gravity=gravity, population=population, generations=generations,
        seed=seed), f"{site} {layout}")
    result = design.optimize(spec, x0=x0)
    best = result.best
    return LayoutResult(site, layout, gravity, float(best["metrics"][OBJECTIVE]),
                        float(best["metrics"][SITES[site][1]]), float(limit), result.feasible,
                        {k: float(v) for k, v in best["parameters"].items()}, result.evaluations)


def run_layout_study(*, sites=tuple(SITES), layouts=tuple(LAYOUTS), gravities=(False, True),
                     population: int = 32, generations: int = 40, seed: int = 15,
                     workers: int = 1, progress=None) -> list:
    """Optimise every site x layout x gravity; returns :class:`LayoutResult` s in that order
    (gravity, then site, then layout). Each site runs whole in one process (its searches start
    from one another's optima), so the results do not depend on ``workers``.

    Parameters
    ----------
    sites, layouts : sequence of str
        Which of :data:`SITES` and :data:`LAYOUTS`.
    gravities : sequence of bool
        Without and/or with gravity's geometric stiffness.
    population, generations : int
        Each search's budget [-].
    seed : int
        Each search's seed.
    workers : int
        Local processes [-] (1: in this process).
    progress : callable, optional
        Called with the number of optimisations finished, after each.
    """
    limits = {g: travel_limits(g) for g in gravities}
    jobs = [(site, tuple(gravities), {g: limits[g][site] for g in gravities}, tuple(layouts),
             population, generations, seed) for site in sites]
    if workers <= 1:
        parts = []
        for job in jobs:
            parts.append(optimise_site_layouts(*job))
            if progress is not None:
                progress(sum(map(len, parts)))
        return _by_gravity(parts, gravities, layouts)
    from concurrent.futures import as_completed

    from ..sweep.run import _process_pool, _stop_pool
    pool = _process_pool(min(workers, len(jobs)))
    try:
        futures = [pool.submit(optimise_site_layouts, *job) for job in jobs]
        for i, _ in enumerate(as_completed(futures)):
            if progress is not None:
                progress((i + 1) * len(layouts) * len(gravities))
        parts = [f.result() for f in futures]
    except BaseException:
        _stop_pool(pool)
        raise
    pool.shutdown()
    return _by_gravity(parts, gravities, layouts)


def _by_gravity(parts: list, gravities, layouts) -> list:
    """Per-site result lists (gravity settings in turn) as one list: gravity, site, layout."""
    n = len(layouts)
    return [part[i * n + j] for i in range(len(gravities)) for part in parts for j in range(n)]


def promising(results: list, n: int = 2) -> list:
    """The ``n`` (site, layout) pairs, S1 aside, whose best seat a_w without gravity is furthest
    below S1's at the same site [-], best first.

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    n : int
        How many.
    """
    plain = [r for r in results if not r.gravity and r.feasible]
    s1 = {r.site: r.objective for r in plain if r.layout == "S1"}
    gains = sorted((r.objective / s1[r.site], r.site, r.layout) for r in plain
                   if r.layout != "S1" and r.site in s1)
    return [(site, layout) for _, site, layout in gains[:n]]


def comfort_travel_front(site: str, layout: str, *, population: int = 40,
                         generations: int = 30, seed: int = 15) -> list:
    """The non-dominated (seat a_w [m/s^2], site RMS deflection [m]) pairs of a site x layout
    without gravity (:func:`front_spec_text`, NSGA-II), sorted by travel.

    Parameters
    ----------
    site, layout : str
        One of :data:`SITES` and of :data:`LAYOUTS`.
    population, generations : int
        The search's budget [-].
    seed : int
        Its seed.
    """
    spec = design.parse_optimize_spec(front_spec_text(
        site, layout, population=population, generations=generations, seed=seed),
        f"{site} {layout} front")
    metric = SITES[site][1]
    points = [(float(d["metrics"][OBJECTIVE]), float(d["metrics"][metric]))
              for d in design.optimize(spec).front]
    return sorted(points, key=lambda p: p[1])


def study_json(results: list, fronts: list, *, population: int, generations: int,
               seed: int) -> str:
    """layouts.json: the results, the fronts ({"site", "layout", "points": [(a_w [m/s^2],
    travel [m]), ...]}), the budget, the conditions and the thesis suspension's seat a_w
    (:func:`baseline`) with and without gravity.

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    fronts : list of dict
        From :func:`comfort_travel_front`, with their site and layout.
    population, generations, seed : int
        The budget and seed of the searches.
    """
    meta = {"population": population, "generations": generations, "seed": seed,
            "speeds_kmh": list(SPEEDS_KMH), "road_classes": list(ROAD_CLASSES),
            "objective": OBJECTIVE, "fronts": fronts,
            "baseline": {str(g): baseline(g)[0] for g in (False, True)}}
    return results_json(results, meta)


def results_json(results: list, meta: dict) -> str:
    """The study's results and how they were made, as JSON text (SI units).

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    meta : dict
        The budget, seed, conditions (written as given).
    """
    return json.dumps({"meta": meta, "results": [r.__dict__ for r in results]}, indent=1) + "\n"


def results_csv(results: list) -> str:
    """One row per optimisation: site, layout, gravity, seat a_w [m/s^2], travel and its limit
    [m], feasible, evaluations and the design's values as JSON [SI].

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    """
    import csv
    import io
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["site", "layout", "gravity", f"{OBJECTIVE} [m/s^2]", "travel [m]",
                "travel limit [m]", "feasible", "evaluations", "parameters [SI]"])
    for r in results:
        w.writerow([r.site, r.layout, r.gravity, f"{r.objective:.6g}", f"{r.travel:.6g}",
                    f"{r.limit:.6g}", r.feasible, r.evaluations,
                    json.dumps({k: float(f"{v:.6g}") for k, v in r.parameters.items()})])
    return buf.getvalue()


def results_from_json(text: str) -> tuple:
    """(results, meta) of :func:`results_json`'s text.

    Parameters
    ----------
    text : str
        The JSON text.
    """
    data = json.loads(text)
    return [LayoutResult(**r) for r in data["results"]], data["meta"]


def table_rows(results: list, gravity: bool = False) -> tuple:
    """(layouts, rows) of the study's table for one gravity setting: per site ``(site, travel
    limit [m], cells, best layout (:func:`best_layout`) or None)``, a cell per layout
    ``(text, feasible)`` with the
    seat a_w [m/s^2] and its change from S1 (the conventional spring and damper optimised the
    same way), or None where the layout was not run.

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    gravity : bool
        Which half of the results.
    """
    rows_of = [r for r in results if r.gravity == gravity]
    layouts = [lay for lay in LAYOUTS if any(r.layout == lay for r in rows_of)]
    rows = []
    for site in [s for s in SITES if any(r.site == s for r in rows_of)]:
        by = {r.layout: r for r in rows_of if r.site == site}
        s1 = by.get("S1")
        cells = []
        for lay in layouts:
            r = by.get(lay)
            change = (f" ({100 * (r.objective / s1.objective - 1):+.1f} %)"
                      if r is not None and s1 is not None and lay != "S1" else "")
            cells.append(None if r is None else (f"{r.objective:.4f}{change}", r.feasible))
        rows.append((site, next(iter(by.values())).limit, cells, best_layout(by)))
    return layouts, rows


#: Layouts within this share of the lowest seat a_w tie [-]: the search's own spread is ~0.1 %.
TIE = 1e-3


def best_layout(by: dict) -> str | None:
    """The best layout at a site: the first, in the order S1-S8, Ning (:data:`LAYOUTS`), of the
    feasible ones whose seat a_w is within :data:`TIE` of the lowest, so that a tie goes to the
    conventional or simpler layout; None if none is feasible.

    Parameters
    ----------
    by : dict of str to LayoutResult
        The site's results by layout.
    """
    feasible = [r for r in by.values() if r.feasible]
    if not feasible:
        return None
    lowest = min(r.objective for r in feasible)
    return next(lay for lay in LAYOUTS if lay in by and by[lay].feasible
                and by[lay].objective <= lowest * (1 + TIE))


def study_table(results: list, gravity: bool = False) -> str:
    """The study's table (:func:`table_rows`) in Markdown, seat a_w [m/s^2].

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    gravity : bool
        Which half of the results.
    """
    layouts, rows = table_rows(results, gravity)
    lines = ["| site | travel limit [mm] | " + " | ".join(layouts) + " | best |",
             "|---|---:|" + "---:|" * len(layouts) + "---|"]
    for site, limit, cells, best in rows:
        text = ["" if c is None else c[0] + ("" if c[1] else " (infeasible)") for c in cells]
        lines.append(f"| {site} | {1000 * limit:.2f} | " + " | ".join(text)
                     + f" | {best or '-'} |")
    return "\n".join(lines) + "\n"


def study_markdown(results: list) -> str:
    """layouts.md: the study's table without and with gravity (:func:`study_table`).

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    """
    return "".join(f"### {'with' if g else 'without'} gravity\n\n" + study_table(results, g)
                   + "\n" for g in (False, True) if any(r.gravity == g for r in results))


def study_fronts(results: list, *, seed: int = 15) -> list:
    """The comfort-vs-travel fronts the study reports: the two :func:`promising` pairs and S1
    at each of their sites, as ``{"site", "layout", "points"}`` (:func:`comfort_travel_front`).

    Parameters
    ----------
    results : list of LayoutResult
        From :func:`run_layout_study`.
    seed : int
        The searches' seed.
    """
    pairs = promising(results)
    return [{"site": site, "layout": layout,
             "points": comfort_travel_front(site, layout, seed=seed)}
            for site in dict.fromkeys(site for site, _ in pairs)
            for layout in ["S1"] + [lay for s_, lay in pairs if s_ == site]]
