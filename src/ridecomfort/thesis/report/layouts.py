"""The report's "beyond the thesis" chapter on layouts: the best of Smith's S1-S8 and Ning's device
at every inerter site (:mod:`ridecomfort.thesis.layout_study`), from the JSON that
``ridecomfort study layouts`` writes: a table per gravity setting, the comfort-vs-travel fronts
of the most promising pairs, and the conclusions the numbers support.
"""
from __future__ import annotations

import numpy as np

from ..layout_study import SITES, TIE, results_from_json, table_rows
from .render import Cell, Table

__all__ = ["layout_section", "SECTION"]

#: The chapter's heading.
SECTION = "Beyond the thesis: the best layout at every inerter site"


def _tables(results, meta) -> list:
    tables = []
    for gravity in (False, True):
        if not any(r.gravity == gravity for r in results):
            continue
        layouts, rows = table_rows(results, gravity)
        rows = [[Cell(site, numeric=False), Cell(f"{1000 * limit:.2f}")]
                + [Cell("") if c is None else Cell(c[0], mismatch=not c[1]) for c in cells]
                + [Cell(best or "-", numeric=False)] for site, limit, cells, best in rows]
        a0 = meta.get("baseline", {}).get(str(gravity))
        word = "with" if gravity else "without"
        tables.append(Table(
            f"table-layouts-{word}-gravity",
            f"Best seat a_w per inerter site and layout, {word} gravity [m/s^2]",
            ["site", "travel limit [mm]", *layouts, "best"], rows,
            note=(f"Each cell: the lowest seat a_w (seat_combined_wrms, worst over "
                  f"{' and '.join(f'{v:g}' for v in meta['speeds_kmh'])} km/h on classes "
                  f"{' and '.join(meta['road_classes'])}) that differential evolution "
                  f"(population {meta['population']}, {meta['generations']} generations, seed "
                  f"{meta['seed']}, SLSQP polish) finds for the layout at that site, the other "
                  "elements as in the thesis, with the site's RMS travel at most the thesis "
                  "suspension's at its worst condition (each site's own element's stroke, e.g. "
                  "cab_front_fore_aft_deflection_rms for the cab's front fore-aft bushing); in "
                  "brackets the change from S1, the "
                  "conventional spring and damper optimised the same way. Highlighted: no "
                  "feasible design found. Best: the first layout, in the columns' order, within "
                  f"{100 * TIE:g} % of the site's lowest feasible a_w (a tie goes "
                  "to the simpler layout)."
                  + (f" The thesis's own suspension (no inerter): {a0:.4f} m/s^2." if a0 else "")
                  + " ridecomfort study layouts --out DIR writes these numbers (layouts.csv "
                    "holds each design's values).")))
    return tables


def _front_figure(fronts, limits: dict):
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for front in fronts:
        pts = np.asarray(front["points"], dtype=float)
        if pts.size:
            ax.plot(1000 * pts[:, 1], pts[:, 0], "o-", ms=3,
                    label=f"{front['layout']} at the {front['site']}")
    for site in dict.fromkeys(f["site"] for f in fronts):
        if site in limits:
            ax.axvline(1000 * limits[site], color="0.4", ls="--", lw=1,
                       label=f"travel limit at the {site}")
    ax.set_xlabel("site RMS deflection, worst condition [mm]")
    ax.set_ylabel("seat a_w (seat_combined_wrms), worst condition [m/s$^2$]")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return fig


def conclusions(results, meta) -> str:
    """What the study's numbers say about the thesis's conclusion that a seat inerter gives large
    gains, as sentences built from them.

    Parameters
    ----------
    results : list of LayoutResult
        The study's results.
    meta : dict
        Its metadata (budget, baseline seat a_w).
    """
    plain = [r for r in results if not r.gravity]
    out = []
    s1 = {r.site: r for r in plain if r.layout == "S1"}
    feasible = [r for r in plain if r.feasible and r.site in s1]
    if not feasible:
        return "No feasible design was found without gravity."
    best = min(feasible, key=lambda r: r.objective)
    a0 = meta.get("baseline", {}).get("False")
    out.append(f"Without gravity the lowest seat a_w is {best.objective:.4f} m/s^2, with "
               f"{best.layout} at the {best.site}: {100 * (1 - best.objective / s1[best.site].objective):.1f} % "
               f"below the best conventional spring and damper (S1) at that site"
               + (f" and {100 * (1 - best.objective / a0):.1f} % below the thesis's suspension "
                  f"({a0:.4f} m/s^2)." if a0 else "."))
    seat = {r.layout: r for r in feasible if r.site == "seat vertical"}
    if "S1" in seat and "S3" in seat:
        gain = 100 * (1 - seat["S3"].objective / seat["S1"].objective)
        out.append(f"At the seat's vertical element the parallel inerter (S3, the thesis's) "
                   f"gives {gain:.1f} % over an S1 seat optimised under the same travel limit, "
                   + ("so the thesis's conclusion that a seat inerter gives large gains holds "
                      "even against an optimised conventional seat." if gain >= 10 else
                      "much less than against the thesis's own seat: most of the thesis's gain "
                      "is what any better-tuned seat would give."))
        better = sorted((r for r in seat.values() if r.objective < seat["S3"].objective * 0.995
                         and r.layout != "S3"), key=lambda r: r.objective)
        if better:
            out.append("Layouts better than S3 there: " + ", ".join(
                f"{r.layout} ({100 * (1 - r.objective / seat['S3'].objective):.1f} % lower)"
                for r in better) + ".")
        else:
            out.append("No other layout beats S3 there by more than 0.5 %: under a travel "
                       "limit the extra springs of S5-S8 and Ning's frequency-dependent "
                       "inertance buy nothing over the parallel inerter at this site.")
    worse = [r for r in feasible if r.layout != "S1" and r.objective > s1[r.site].objective * 1.01]
    if worse:
        ratios = [_main_spring(r) / _main_spring(s1[r.site]) for r in worse]
        out.append("More than 1 % worse than the conventional S1 at the same site: " + ", ".join(
            f"{r.layout} at {r.site} ({100 * (r.objective / s1[r.site].objective - 1):+.0f} %)"
            for r in worse) + f"; their best designs use a main spring {np.median(ratios):.1f}x "
                              "as stiff as S1's (median) to hold the travel limit.")
    infeasible = [r for r in plain if not r.feasible]
    if infeasible:
        out.append("No design found meets the travel limit for " + ", ".join(
            f"{r.layout} at the {r.site}" for r in infeasible) + " (the table gives the least "
            "violating design's a_w).")
    heavy = {(r.site, r.layout): r for r in results if r.gravity}
    if heavy:
        shifts = [abs(heavy[r.site, r.layout].objective / r.objective - 1) for r in plain
                  if (r.site, r.layout) in heavy]
        out.append(f"With gravity's geometric stiffness the best values move by at most "
                   f"{100 * max(shifts):.1f} % and the ranking of the layouts at each site is "
                   + ("unchanged." if _same_ranking(results) else "different in places (see "
                      "the second table)."))
    return " ".join(out)


def _main_spring(r) -> float:
    """The main spring k of a result's design [N/m]."""
    return r.parameters[f"k_{SITES[r.site][0]}"]


def _same_ranking(results) -> bool:
    def order(gravity, site):
        return [r.layout for r in sorted((r for r in results if r.gravity == gravity
                                          and r.site == site and r.feasible),
                                         key=lambda r: r.objective)]
    return all(order(False, s) == order(True, s) for s in {r.site for r in results})


def layout_section(figs, text: str) -> tuple[list, str]:
    """The chapter from the study's JSON ``text``: its tables, a figure of the fronts (added to
    ``figs``) and the conclusions.

    Parameters
    ----------
    figs : _Figures
        The build's figure collector.
    text : str
        ``layouts.json`` as ``ridecomfort study layouts`` writes it.
    """
    results, meta = results_from_json(text)
    fronts = meta.get("fronts", [])
    if fronts:
        figs.add("layouts_fronts", "", "Comfort against travel for the most promising layouts",
                 "The non-dominated designs (NSGA-II) of seat a_w against the site's RMS "
                 "deflection, both at their worst over the study's conditions, without gravity, "
                 "for the two site x layout pairs furthest below S1 and S1 at the same site. Not "
                 "a thesis figure.", SECTION,
                 _front_figure(fronts, {r.site: r.limit for r in results if not r.gravity}))
    return _tables(results, meta), conclusions(results, meta)
