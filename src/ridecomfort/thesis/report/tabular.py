"""The report's tables: each case against its published table, the summary, axle positions, J
forms, parameters, the thesis figures without a counterpart here, and the run's metadata.
"""
from __future__ import annotations

import re
from typing import TYPE_CHECKING

from ...vehicles.tractor_semitrailer import (THESIS_AXLE_POSITIONS, default_parameters,
                                             geometric_axle_positions)
from ..cases import StudyResult
from ..tables import METRIC_TITLES
from .data import _DIRECTION_WORDS, _pair_text, best_pairs, parameter_table
from .render import Cell, Table

if TYPE_CHECKING:                    # pandas and matplotlib load when a report is built
    import pandas as pd

__all__ = ["axle_table", "comparison_tables", "figure_ranges", "figures_without_counterpart_table",
           "jform_table", "metadata_table", "params_table", "report_tables", "summary_table",
           "thesis_figures"]


def _decimals(text: str) -> int:
    text = str(text).strip().lstrip("-")
    return len(text.split(".")[1]) if "." in text else 0


def comparison_tables(result: StudyResult, cmp: pd.DataFrame) -> list[Table]:
    """One table per metric of a thesis table: rows (w_n, zeta); b = 0, b = max and the change,
    each as thesis | ours | difference, mismatches flagged.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    cmp : pandas.DataFrame
        Its :func:`~ridecomfort.thesis.cases.compare_with_thesis`.
    """
    bmax = max(result.case.inertance)
    cols = ["b=0", f"b={bmax}", "relative_change"]
    heads = {"b=0": "b = 0", f"b={bmax}": f"b = {bmax} kg", "relative_change": "change [%]"}
    tables = []
    for metric, block in cmp.groupby("metric", sort=False):
        unit = block.unit.iloc[0]
        # one digit more than the thesis prints (it drops trailing zeros: 0.025 is 0.0250)
        digits = {c: 1 if c == "relative_change" else
                  max(_decimals(x) for x in block[block.column == c].printed) + 1 for c in cols}
        rows = []
        for (wn, z), sub in block.groupby(["w_n", "zeta"], sort=False):
            cells = [Cell(f"{wn:g}"), Cell(f"{z:g}")]
            for c in cols:
                r = sub[sub.column == c].iloc[0]
                d = digits[c]
                cells += [Cell(str(r.printed)),
                          Cell(_fixed(r.ours, d), mismatch=not r.agrees),
                          Cell(_fixed(r.difference, d, sign=True), mismatch=not r.agrees)]
            rows.append(cells)
        n_ok = int(block.agrees.sum())
        quantity = re.sub(r"\s*\[.*?\]\s*$", "", METRIC_TITLES.get(metric, metric))
        tables.append(Table(
            anchor=f"table-{result.case.name}-{metric}",
            title=f"Table {result.case.table} ({result.case.name}): {quantity} [{_unit(unit)}]",
            columns=["w_n [Hz]", "zeta [-]"] + ["thesis", "ours", "diff"] * len(cols),
            groups=[("", 2)] + [(heads[c], 3) for c in cols], rows=rows,
            note=f"{n_ok} of {len(block)} printed values agree."))
    return tables


def _fixed(x: float, decimals: int, sign: bool = False) -> str:
    """Fixed-point text without a negative zero ("-0.0000" reads as a difference)."""
    v = round(float(x), decimals) + 0.0
    return f"{v:+.{decimals}f}" if sign else f"{v:.{decimals}f}"


def _unit(unit: str) -> str:
    """Units as printed: m/s^2 -> m/s², kg m^2 -> kg m²."""
    return unit.replace("^2", "²").replace("^3", "³").replace(" ", "\u00a0")


def summary_table(comparisons: dict) -> Table:
    """Agreement per thesis table.

    Parameters
    ----------
    comparisons : dict of str to (StudyResult, pandas.DataFrame)
        Case name to its result and :func:`~ridecomfort.thesis.cases.compare_with_thesis`.
    """
    rows = []
    for name, (result, cmp) in comparisons.items():
        n_ok, n = int(cmp.agrees.sum()), len(cmp)
        best = best_pairs(result)
        pairs = "; ".join(f"{_DIRECTION_WORDS[d]}: {_pair_text(row)}" if d else _pair_text(row)
                          for d, (row, _) in best.items())
        js = "; ".join(f"{j:.4f}" for _, j in best.values())
        rows.append([Cell(f"Table {result.case.table}", numeric=False),
                     Cell(result.case.title, numeric=False),
                     Cell(f"{n_ok} / {n}", mismatch=n_ok < n),
                     Cell(pairs, numeric=False), Cell(js)])
    return Table("table-summary", "Agreement with the published tables (values: ours rounds to the "
                 "printed digits; relative changes: within 1 percentage point)",
                 ["thesis table", "case", "values agreeing", "best pair (min J)", "J"], rows,
                 note="Case 4 has a best pair per direction (J_x fore-aft, J_z vertical), as the "
                      "thesis selects them. "
                      "Table 4.4 is not reproducible from the documented method; see the notes. "
                      "Every grid point and every comparison as CSV (SI units):",
                 links=[(f"{n}{kind}.csv", f"data/{n}{kind}.csv") for n in comparisons
                        for kind in ("_grid", "_vs_thesis")])


def axle_table(df: pd.DataFrame) -> Table:
    """Table of :func:`~ridecomfort.thesis.report.data.axle_position_table`.

    Parameters
    ----------
    df : pandas.DataFrame
        What it returned.
    """
    rows = [[Cell(re.sub(r"\s*\[.*?\]\s*$", "", METRIC_TITLES.get(r.metric, r.metric)),
                  numeric=False),
             Cell(_unit(r.unit), numeric=False), Cell(_fixed(r.thesis_wl, 5)),
             Cell(_fixed(r.geometric, 5)), Cell(_fixed(r.difference, 5, sign=True)),
             Cell(_fixed(r.relative_pct, 2, sign=True))] for r in df.itertuples()]
    pos_t = ", ".join(f"{p:g}" for p in THESIS_AXLE_POSITIONS)
    pos_g = ", ".join(f"{p:.2f}" for p in geometric_axle_positions(default_parameters()))
    return Table("table-axles", "Base vehicle, 90 km/h, class A: axle delays from the thesis "
                 "code's wl against the model's geometric axle positions",
                 ["metric", "unit", f"wl = {pos_t} m", f"geometric = {pos_g} m", "difference",
                  "relative [%]"], rows,
                 note="The published Tables 4.1-4.3 rest on wl (first column); the report's other "
                      "results use it too.")


def jform_table(df: pd.DataFrame) -> Table:
    """Table of :func:`~ridecomfort.thesis.report.data.j_form_table`.

    Parameters
    ----------
    df : pandas.DataFrame
        What it returned.
    """
    rows = [[Cell(r.case, numeric=False), Cell(r.direction, numeric=False),
             Cell(r.thesis, numeric=False),
             Cell(r.ratio, numeric=False, mismatch=r.matches_thesis is False),
             Cell(f"{r.ratio_J:.4f}"), Cell(r.squared, numeric=False), Cell(f"{r.squared_J:.4f}"),
             Cell("yes" if r.same else "no", mismatch=not r.same, numeric=False)]
            for r in df.itertuples()]
    return Table("table-jform", "Best pair (minimum J) with J1, J2 as ratios (thesis code) and "
                 "as squares (thesis text, eq. 66-67), against the pair the thesis's text names",
                 ["case", "direction", "thesis text says", "ours, ratios", "J", "ours, squares",
                  "J", "same pair both ways"], rows,
                 note="Highlighted: a best pair that differs from the one the text names, or "
                      "that changes with the form of J.")


def params_table(df: pd.DataFrame) -> Table:
    """Table of :func:`~ridecomfort.thesis.report.data.parameter_table` (Tables 3.1-3.3 as used).

    Parameters
    ----------
    df : pandas.DataFrame
        What it returned.
    """
    rows = [[Cell(r.symbol, numeric=False), Cell(f"{r.value:.10g}", mismatch=bool(r.thesis_printed)),
             Cell(_unit(r.unit), numeric=False), Cell(r.description, numeric=False),
             Cell(r.thesis_printed, numeric=False, mismatch=bool(r.thesis_printed))]
            for r in df.itertuples()]
    return Table("table-parameters", "Vehicle parameters as used (thesis Tables 3.1-3.3)",
                 ["symbol", "value", "unit", "description", "printed in the thesis, where different"],
                 rows, note="Inertances are 0 in the base vehicle; the studies sweep them. "
                            "Highlighted: the one value taken from the thesis code instead of "
                            "the printed table.")


def thesis_figures() -> list[dict]:
    """The thesis's list of figures with, for each, whether the report has a counterpart and, if
    not, why (``data/thesis_figures.csv``; its header states the source)."""
    import csv
    from importlib import resources

    text = resources.files("ridecomfort.thesis.data").joinpath("thesis_figures.csv").read_text(
        encoding="utf-8")
    lines = [line for line in text.splitlines() if not line.startswith("#")]
    return list(csv.DictReader(lines))


def _shown_numbers(entries) -> set[str]:
    """Thesis figure numbers drawn by the report ('3.8-3.12' -> 3.8 ... 3.12, '4.4, 4.5')."""
    shown = set()
    for e in entries:
        for part in e.thesis.split(","):
            part = part.strip()
            if "-" in part:
                lo, hi = part.split("-")
                chapter = lo.split(".")[0]
                shown.update(f"{chapter}.{i}" for i in range(int(lo.split(".")[1]),
                                                             int(hi.split(".")[1]) + 1))
            elif part:
                shown.add(part)
    return shown


def _figure_key(number: str) -> tuple:
    chapter, num = number.split(".")
    return (chapter, int(num)) if num.isdigit() else (chapter, 0)


def figure_ranges(numbers) -> str:
    """'4.12, 4.13, 4.14, 4.20' -> '4.12-4.14, 4.20' (consecutive numbers of one chapter).

    Parameters
    ----------
    numbers : str or iterable of str
        Figure numbers, e.g. ``"4.12, 4.13"``.
    """
    keys = sorted((_figure_key(n) for n in numbers), key=lambda k: (float(k[0]), k[1]))
    parts, run = [], []
    for key in keys:
        if run and key[0] == run[-1][0] and key[1] == run[-1][1] + 1:
            run.append(key)
            continue
        if run:
            parts.append(run)
        run = [key]
    if run:
        parts.append(run)
    return ", ".join(f"{r[0][0]}.{r[0][1]}" + (f"-{r[-1][0]}.{r[-1][1]}" if len(r) > 1 else "")
                     for r in parts)


def figures_without_counterpart_table(entries, omitted=()) -> Table:
    """The thesis's figures this report does not show: those with nothing to compute (photos,
    schematics, literature data; kind and reason from the data file), then the computable ones
    this run left out, grouped by why.

    Parameters
    ----------
    entries : list of FigureEntry
        The figures the report shows.
    omitted : sequence of Omission
        What the run left out.
    """
    shown = _shown_numbers(entries)
    rows, missing = [], []
    for f in thesis_figures():
        if f["figure"] in shown:
            continue
        if f["counterpart"] == "none":
            rows.append([Cell(f["figure"]), Cell(f["caption"], numeric=False),
                         Cell(f["kind"], numeric=False), Cell(f["reason"], numeric=False)])
        else:
            missing.append(f["figure"])
    groups = [(o.why, sorted(set(missing) & o.figures)) for o in omitted]
    covered = set().union(*(set(g) for _, g in groups))
    groups.append(("not drawn by this version of the report",
                   [n for n in missing if n not in covered]))
    for why, numbers in groups:
        if numbers:
            rows.append([Cell(figure_ranges(numbers)), Cell("(computable)", numeric=False),
                         Cell("left out of this run", numeric=False, mismatch=True),
                         Cell(why, numeric=False)])
    return Table("table-no-counterpart", "Thesis figures without a counterpart here, and why",
                 ["thesis figure", "caption (thesis)", "kind", "why"], rows,
                 note="From the thesis's list of figures (src/ridecomfort/data/thesis_figures.csv, "
                      "which gives the source); every other thesis figure is drawn above from "
                      "computed results.")


def metadata_table(meta: dict) -> Table:
    """The run metadata as a two-column table.

    Parameters
    ----------
    meta : dict
        What :func:`run_metadata` returned.
    """
    return Table("table-metadata", "Run metadata", ["item", "value"],
                 [[Cell(k, numeric=False), Cell(str(v), numeric=False)] for k, v in meta.items()])


def report_tables(comparisons: dict, axles: pd.DataFrame, jform: pd.DataFrame) -> list[Table]:
    """All tables in report order: agreement summary, each thesis table, axle positions both
    ways, J forms, parameters.

    Parameters
    ----------
    comparisons : dict of str to (StudyResult, pandas.DataFrame)
        Case name to its result and :func:`~ridecomfort.thesis.cases.compare_with_thesis`.
    axles : pandas.DataFrame
        Of :func:`~ridecomfort.thesis.report.data.axle_position_table`.
    jform : pandas.DataFrame
        Of :func:`~ridecomfort.thesis.report.data.j_form_table`.
    """
    tables = [summary_table(comparisons)]
    for result, cmp in comparisons.values():
        tables += comparison_tables(result, cmp)
    return tables + [axle_table(axles), jform_table(jform), params_table(parameter_table())]
