"""The reproduction report: the thesis's figures and tables recomputed, compared and explained.

:func:`build_report` runs everything (ISO curves, the four studies, spectra, time histories and
the optional multibody verification when those engines are installed), draws the figures with
:mod:`ridecomfort.thesis.plots`, and writes ``index.html`` and ``report.md`` with the figures beside them
in ``figures/``. Figures come first, tables second, prose last. The report is built in a fresh
directory beside the output directory and moved in by :mod:`ridecomfort.thesis.report.out_dir`, which
touches only the files of an earlier report.

What one figure or table shows is computed by the small pure functions of
:mod:`ridecomfort.thesis.report.data`; the figures are drawn and laid out by chapter in
:mod:`~ridecomfort.thesis.report.figures`, the tables in :mod:`~ridecomfort.thesis.report.tabular`,
the prose in :mod:`~ridecomfort.thesis.report.prose`, and the time-domain and verification runs
behind them are :mod:`~ridecomfort.thesis.report.runs`; this module holds the options and runs
the build (re-exporting those modules' names). Rendering to HTML and Markdown is
:mod:`ridecomfort.thesis.report.render`; the check in headless Chromium
:mod:`ridecomfort.thesis.report.browser`.

Facts taken from the thesis (B. Aydin, MSc thesis, April 2024) and from the project's
reproduction findings are written into this module as text: nothing here reads outside the
package at run time.
"""
from __future__ import annotations

import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Callable

from ... import __version__, iso8608
from ...errors import RideComfortError
from ...frequency import check_speed_range
from ...inputs import read_text_capped
from ...iso8608 import Road
from ...outputs import write_atomic
from ...timedomain import DEFAULT_FS
from ..cases import (CASES, THESIS_ROAD_CLASS, THESIS_SPEED, compare_with_thesis, grid_csv,
                     run_case)
from .browser import CHROMIUM_NAMES, find_chromium, screenshot
from .data import (CAB_RESPONSES, CASE_FIGURES, DEFAULT_ROAD_LENGTH, MAX_FS, MAX_ROAD_LENGTH,
                   MIN_FS, PROFILE_SPACING, SEAT_RESPONSES, ZOOM, axle_position_table,
                   case4_best_text, j_form_table, machine_description, min_road_length,
                   pair_spectra, parameters_sha256)
from .figures import (GRAVITY_SPEEDS_KMH, _Figures, _case_figures, _chapter2, _methodology,
                      _profile_figures, _vehicle_figure, _verification_figures, gravity_section)
from .layouts import SECTION as LAYOUT_SECTION, layout_section
from .prose import _time_domain_note, notes_text, verification_summary
from .render import render_html, render_markdown
from .runs import (VERIFICATION_LENGTH, VERIFICATION_OUTPUTS, VERIFICATION_SEED,
                   VERIFICATION_SPEED, pair_time_histories, signal_rms, synthesize,
                   verification_data, verification_function, verification_panels)
from .tabular import (axle_table, comparison_tables, figure_ranges,
                      figures_without_counterpart_table, jform_table, metadata_table, params_table,
                      report_tables, summary_table, thesis_figures)

__all__ = [
    "ReportOptions", "Report", "check_options", "synthesize", "pair_time_histories", "signal_rms",
    "verification_function", "comparison_tables", "summary_table", "axle_table", "jform_table",
    "params_table", "thesis_figures", "figure_ranges", "figures_without_counterpart_table",
    "metadata_table", "notes_text", "build_report", "expected_files", "Omission", "left_out",
    "GRAVITY_SPEEDS_KMH", "gravity_section", "report_tables", "run_metadata", "git_commit",
    "VERIFICATION_LENGTH", "VERIFICATION_SPEED", "VERIFICATION_SEED", "VERIFICATION_OUTPUTS",
    "verification_data", "verification_summary", "verification_panels",
]




# =========================================================================== report content
@dataclass
class ReportOptions:
    """What :func:`build_report` computes.

    ``cases``: thesis cases to run; ``road_length`` [m] and ``seed`` of the synthesized road for
    the time-domain figures; ``fs`` [Hz] their sampling rate; ``time_domain`` and
    ``verification`` switch those parts off; ``formats``: "html" writes index.html and
    report.md, "md" only report.md; ``progress``: tqdm bar on stderr (None: only on a terminal);
    ``screenshot``: save DIR/screenshot.png with headless Chromium if one is found; ``gravity``
    [m/s^2] > 0: the cases (tables, maps, spectra, time histories) with gravity's geometric
    stiffness, compared with the published tables as they stand (the "with gravity" section
    compares both models in any case).

    Attributes
    ----------
    cases : tuple of str
        Thesis cases to run.
    road_length : float
        Length of the synthesized road of the time-domain figures [m].
    seed : int
        Seed of its random phases.
    fs : float
        Sample rate of the time-domain runs [Hz].
    time_domain : bool
        Compute the time-domain figures.
    verification : bool
        Run the multibody verification (needs Exudyn).
    fmt : {"html", "md"}
        "html" writes index.html and report.md, "md" only report.md.
    progress : bool or None
        tqdm bar on stderr (None: only on a terminal).
    screenshot : bool
        Save DIR/screenshot.png with headless Chromium if one is found.
    gravity : float
        [m/s^2] > 0: the cases with gravity's geometric stiffness.
    speed : float
        Speed of the cases and their time histories [m/s] (default the thesis's 90 km/h).
    road_class : str
        ISO 8608 class of the cases' road, ``"A"`` ... ``"H"`` (default the thesis's A). The
        published tables are for 90 km/h on class A; elsewhere the report says so.
    layouts : str or None
        ``layouts.json`` of ``ridecomfort study layouts`` (its path): the chapter beyond the
        thesis on Smith's layouts at every inerter site; None leaves it out, saying how to make
        it.
    """

    cases: tuple = tuple(CASES)
    road_length: float = DEFAULT_ROAD_LENGTH
    seed: int = 2024
    fs: float = DEFAULT_FS
    time_domain: bool = True
    verification: bool = True
    fmt: str = "html"
    progress: bool | None = None
    screenshot: bool = True
    gravity: float = 0.0
    speed: float = THESIS_SPEED
    road_class: str = THESIS_ROAD_CLASS
    layouts: str | None = None

    @property
    def at_thesis_condition(self) -> bool:
        """Are the cases at the thesis's 90 km/h on class A (where its tables are printed)?"""
        return self.speed == THESIS_SPEED and self.road_class.upper() == THESIS_ROAD_CLASS


@dataclass
class Report:
    """What was written: paths, figures, tables, notes and the elapsed time [s].

    Attributes
    ----------
    out : Path
        The report directory.
    index : Path or None
        index.html, None for ``fmt="md"``.
    markdown : Path
        report.md.
    figures : list of FigureEntry
        The figures written.
    tables : list of Table
        The tables.
    notes : list of (str, str)
        (heading, text) of each note.
    elapsed : float
        Build time [s].
    results : dict of str to StudyResult
        Case name to its result.
    screenshot : Path or None
        The screenshot, if taken.
    omitted : list of Omission
        What the build left out, and why.
    """

    out: Path
    index: Path | None
    markdown: Path
    figures: list
    tables: list
    notes: list
    elapsed: float
    results: dict
    screenshot: Path | None = None
    omitted: list = field(default_factory=list)      # Omission: what this run left out, why


def check_options(options: ReportOptions) -> None:
    """Refuse options the report cannot honour, with a message that says what to change.

    Parameters
    ----------
    options : ReportOptions
        What the build computes.
    """
    unknown = [c for c in options.cases if c not in CASES]
    if unknown or not options.cases:
        raise RideComfortError(f"unknown or no case(s) {', '.join(unknown)}; use {', '.join(CASES)}")
    if options.fmt not in ("html", "md"):
        raise RideComfortError(f"format must be 'html' or 'md', got {options.fmt!r}")
    if options.layouts is not None:
        from ..layout_study import results_from_json
        try:
            results_from_json(read_text_capped(options.layouts, "layout study"))
        except (KeyError, TypeError, ValueError) as exc:
            raise RideComfortError(f"{options.layouts} is not the layouts.json of 'ridecomfort "
                                   f"study layouts' ({type(exc).__name__}: {exc})") from None
    check_speed_range(options.speed)           # 0.18-500 km/h, before anything is computed
    iso8608.road_class(options.road_class)
    if options.time_domain:
        shortest = min_road_length(options.speed)
        # upper bounds keep the 16 simulations' memory (states x samples) within a laptop's
        if not shortest <= options.road_length <= MAX_ROAD_LENGTH:
            raise RideComfortError(
                f"the time-history road must be >= {shortest:g} m (axle span 12.21 m plus "
                f"{ZOOM[1]:g} s at {options.speed * 3.6:g} km/h for the zoom window) and <= "
                f"{MAX_ROAD_LENGTH:g} m, got {options.road_length:g} m")
        if not MIN_FS <= options.fs <= MAX_FS:
            raise RideComfortError(f"the time-domain sampling rate must be {MIN_FS:g}-{MAX_FS:g} Hz "
                                   f"(the ISO 2631-1 weightings reach 80 Hz), got {options.fs:g} Hz")


class _Progress:
    """A tqdm bar on stderr that names the step in progress."""

    def __init__(self, total: int, enabled: bool | None):
        from tqdm import tqdm
        # disable=None: a bar only when stderr is a terminal (not in logs or CI)
        self.bar = tqdm(total=total, file=sys.stderr,
                        disable=(None if enabled is None else not enabled),
                        desc="reproduce", unit="step", leave=True, dynamic_ncols=True)

    def step(self, label: str, func: Callable, *args, **kwargs):
        self.bar.set_postfix_str(label, refresh=True)
        try:
            return func(*args, **kwargs)
        finally:
            self.bar.update(1)

    def close(self):
        self.bar.set_postfix_str("done")
        self.bar.close()


# =========================================================================== orchestration
@dataclass
class _Content:
    """What a build computed, before it is moved into place."""

    entries: list
    tables: list
    notes: list
    results: dict
    omitted: list
    index: bool
    screenshot: bool


def build_report(out, options: ReportOptions | None = None) -> Report:
    """Compute everything, draw the figures and write the report into directory ``out``.

    The report is built in a fresh directory beside ``out`` and moved in at the end
    (:mod:`ridecomfort.thesis.report.out_dir`): files an earlier run wrote (its manifest lists them) are
    replaced or removed, nothing else in ``out`` is touched, and an interrupted build leaves the
    earlier report intact. Returns a :class:`Report` with the paths written, the elapsed time [s]
    and what was left out (and why).

    Parameters
    ----------
    out : str or Path
        The report directory.
    options : ReportOptions, optional
        What to compute (default: everything).
    """
    from . import out_dir as report_dir

    options = options or ReportOptions()
    check_options(options)
    t0 = time.perf_counter()
    out = report_dir.check_out_dir(out, expected_files(options))
    with report_dir.staging(out) as stage:
        content = _build_into(stage, options, t0)
        report_dir.install(stage, out)
    for e in content.entries:
        e.files = {fmt: out / "figures" / path.name for fmt, path in e.files.items()}
    return Report(out, out / "index.html" if content.index else None, out / "report.md",
                  content.entries, content.tables, content.notes, time.perf_counter() - t0,
                  content.results, out / "screenshot.png" if content.screenshot else None,
                  content.omitted)


def expected_files(options: ReportOptions) -> list[str]:
    """Relative paths a build with ``options`` will write, known before it runs (the figures'
    names are known only as they are drawn).

    Parameters
    ----------
    options : ReportOptions
        What the build computes.
    """
    files = ["report.md"] + (["index.html"] if options.fmt == "html" else [])
    files += [f"data/{c}{kind}.csv" for c in options.cases for kind in ("_grid", "_vs_thesis")]
    return files + (["data/layouts.json"] if options.layouts is not None else [])


@dataclass(frozen=True)
class Omission:
    """Something a build leaves out: what, why, and the thesis figures concerned.

    Attributes
    ----------
    what : str
        What is left out.
    why : str
        Why.
    figures : frozenset of str
        The thesis figures concerned.
    """

    what: str
    why: str
    figures: frozenset = frozenset()


def _case_figure_numbers(name: str, kinds=None) -> set[str]:
    nums = set()
    for kind, numbers in CASE_FIGURES[name].items():
        if kinds is None or kind.startswith(kinds):
            nums.update(n.strip() for n in numbers.split(","))
    return nums


def left_out(options: ReportOptions, exudyn: bool, chromium: bool) -> list[Omission]:
    """What a build with ``options`` leaves out and why (for the terminal and the report).

    Parameters
    ----------
    options : ReportOptions
        What the build computes.
    exudyn : bool
        Exudyn is installed.
    chromium : bool
        A Chromium was found.
    """
    items = []
    others = [c for c in CASES if c not in options.cases]
    if others:
        items.append(Omission(
            f"Table(s) {', '.join(CASES[c].table for c in others)} and their figures "
            f"({', '.join(others)})", "not in --cases",
            frozenset().union(*(_case_figure_numbers(c) for c in others))))
    if not options.time_domain:
        items.append(Omission(
            "Figs. 3.1, 3.2 (synthesized road) and the time histories of Chapter 4",
            "--no-time-domain", frozenset({"3.1", "3.2"}).union(
                *(_case_figure_numbers(c, "th_") for c in options.cases))))
    verification_figures = frozenset(f"3.{i}" for i in range(7, 13))
    if not options.verification:
        items.append(Omission("Figs. 3.7-3.12 (linear model against the multibody twin)",
                              "--no-verification", verification_figures))
    elif not exudyn:
        items.append(Omission("Figs. 3.7-3.12 (linear model against the multibody twin)",
                              "Exudyn is not installed (pip install 'ridecomfort[multibody]')",
                              verification_figures))
    if options.fmt != "html":
        items.append(Omission("index.html and screenshot.png", "--format md"))
    elif not options.screenshot:
        items.append(Omission("screenshot.png (the report rendered in Chromium)",
                              "--no-screenshot"))
    elif not chromium:
        items.append(Omission("screenshot.png (the report rendered in Chromium)",
                              "no Chromium found ($RIDECOMFORT_CHROMIUM, or "
                              f"{', '.join(CHROMIUM_NAMES[:2])} on PATH)"))
    return items


def _build_into(out: Path, options: ReportOptions, t0: float) -> _Content:
    """Compute and write the whole report into the (fresh) directory ``out``."""
    fig_dir = out / "figures"
    fig_dir.mkdir()
    data_dir = out / "data"
    data_dir.mkdir()
    road = Road.iso(THESIS_ROAD_CLASS)         # Chapter 2's figures: the thesis's class A
    case_road = Road.iso(options.road_class)   # the cases' and their time histories' road
    td_ok = options.time_domain
    verify = verification_function() if options.verification else None
    chromium = find_chromium() is not None
    shoot = bool(options.screenshot and options.fmt == "html" and chromium)
    omitted = left_out(options, verify is not None, chromium)
    n_steps = (2 + int(td_ok) + (3 + int(td_ok)) * len(options.cases) + int(verify is not None)
               + 3 + int(shoot))
    progress = _Progress(n_steps, options.progress)
    figs = _Figures(fig_dir)
    try:
        layout_table = progress.step("Chapter 2 figures", _chapter2, figs, road)
        progress.step("vehicle drawing", _vehicle_figure, figs)
        profile = None
        if td_ok:
            profile = progress.step("road profile", synthesize, case_road, options.road_length,
                                    options.seed)
            _profile_figures(figs, profile, case_road, PROFILE_SPACING, options.seed)
        results, comparisons = {}, {}
        for name in options.cases:
            result = progress.step(f"{name}: study", run_case, name, speed=options.speed,
                                   road=case_road, gravity=options.gravity)
            results[name] = result
            cmp = compare_with_thesis(result)
            comparisons[name] = (result, cmp)
            write_atomic(data_dir / f"{name}_grid.csv", grid_csv(result))     # units in headers
            cmp.to_csv(data_dir / f"{name}_vs_thesis.csv", index=False, float_format="%.10g")
            spectra = progress.step(f"{name}: spectra", pair_spectra, result)
            sims = None
            if td_ok:
                responses = CAB_RESPONSES if result.case.site == "cab" else SEAT_RESPONSES
                signals = progress.step(f"{name}: time domain", pair_time_histories, result,
                                        profile, responses, options.fs)
                sims = dict(signals=signals, length=options.road_length, fs=options.fs)
            progress.step(f"{name}: figures", _case_figures, figs, result, spectra, sims)
        cab = next((r for r in results.values() if r.case.site == "cab"), None)
        if cab is not None:
            _methodology(figs, cab)
        if verify is not None:
            verification_note = progress.step("verification", _verification_figures, figs,
                                              options)
        else:
            verification_note = ("Figs. 3.7-3.12 compare the linear model with a nonlinear "
                                 "multibody twin on a 100 m class A road at 60 km/h. "
                                 + ("They are switched off for this run."
                                    if not options.verification else
                                    "Exudyn is not installed (pip install '.[multibody]' from a checkout), "
                                    "so they are not shown."))
        gravity_table, gravity_text = progress.step("with gravity", gravity_section, figs,
                                                    options.cases)
        if options.layouts is not None:
            layouts_json = read_text_capped(options.layouts, "layout study")
            write_atomic(data_dir / "layouts.json", layouts_json)
            layout_tables, layout_text = layout_section(figs, layouts_json)
        else:
            layout_tables, layout_text = [], (
                "Not in this run. 'ridecomfort study layouts --workers 2 --out out/layouts' "
                "optimises Smith's S1-S8 and Ning's device at each of the five inerter sites "
                "(90 optimisations, minutes); 'ridecomfort reproduce --layouts "
                "out/layouts/layouts.json' then adds its tables, fronts and conclusions here "
                "('make reproduce' does both).")
        axles = progress.step("axle positions both ways", axle_position_table, THESIS_SPEED, road)
        jform = j_form_table(list(results.values()))
        entries = sorted(figs.entries, key=lambda e: e.stem)   # thesis figure order
        tables = report_tables(comparisons, axles, jform)
        tables.append(layout_table)
        tables.append(gravity_table)
        tables.extend(layout_tables)
        tables.append(figures_without_counterpart_table(entries, omitted))
        notes = notes_text(options, _time_domain_note(td_ok, options), verification_note, jform,
                           comparisons["case4"][1] if "case4" in comparisons else None)
        if "case4" in results:
            notes.insert(4, ("Case 4: the best pair of each direction",
                             case4_best_text(results["case4"])))
        notes.append(("With gravity: which conclusions hold", gravity_text))
        notes.append((LAYOUT_SECTION, layout_text))
        if omitted:
            notes.append(("Left out of this run", "; ".join(f"{o.what}: {o.why}"
                                                            for o in omitted) + "."))
        meta = run_metadata(time.perf_counter() - t0, options, case_road, td_ok,
                            len(figs.entries))
        title = "ridecomfort: reproduction of the thesis's figures and tables"
        lead = ("B. Aydin, Ride comfort effects of inerter implementation at heavy vehicle "
                "suspension seat (MSc thesis, 2024): its figures recomputed first, then each "
                "published table beside ours with the difference (highlighted where they differ "
                "beyond the printed precision), then the discrepancies and their explanations.")
        if options.gravity:
            lead += (" Built with --gravity: the cases use the linear model with gravity's "
                     "geometric stiffness, which the thesis's model lacks, so the published "
                     "values are not expected to agree; the differences show how far they move.")
        if not options.at_thesis_condition:
            lead += (f" Built at {options.speed * 3.6:g} km/h on {case_road.name} (--speed-kmh, "
                     "--road-class): the published tables are for 90 km/h on class A, so their "
                     "differences show the operating point's effect, not the reproduction.")
        badges = [(f"Table {r.case.table}: {int(c.agrees.sum())}/{len(c)} agree",
                   bool(c.agrees.all())) for r, c in comparisons.values()]
        badges.append((f"{len(figs.entries)} figures", True))
        md = render_markdown(title, lead, entries, tables, notes, metadata_table(meta), badges)
        progress.step("write", _write, out / "report.md", md)
        if options.fmt == "html":
            _write(out / "index.html", render_html(title, lead, entries, tables, notes,
                                                   metadata_table(meta), badges))
        shot = False
        if shoot:
            try:
                progress.step("screenshot", screenshot, out / "index.html",
                              out / "screenshot.png")
                shot = True
            except (OSError, subprocess.SubprocessError, RuntimeError) as exc:
                omitted.append(Omission("screenshot.png",
                                        f"Chromium failed ({type(exc).__name__}: {exc})"))
    finally:
        progress.close()
    return _Content(entries, tables, notes, results, omitted, options.fmt == "html", shot)


def run_metadata(elapsed: float, options: ReportOptions, road: Road, time_domain: bool,
                 n_figures: int) -> dict:
    """Version, date, parameter hash, elapsed time [s], machine and what was run.

    Parameters
    ----------
    elapsed : float
        Build time [s].
    options : ReportOptions
        What the build computes.
    road : Road
        The road of the cases.
    time_domain : bool
        Whether the time-domain figures were computed.
    n_figures : int
        Number of figures.
    """
    return {
        "ridecomfort version": __version__,
        "date (UTC)": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M:%S"),
        "git commit": git_commit(),
        "SHA-256 of the parameters": parameters_sha256(),
        "elapsed time": f"{elapsed:.1f} s (computing and drawing; writing follows)",
        "machine": machine_description(),
        "cases": ", ".join(options.cases),
        "linear model": ("the thesis's K (no gravity)" if not options.gravity else
                         f"K + gravity's geometric stiffness K_g, g = {options.gravity:g} m/s^2 "
                         "(--gravity)"),
        "speed, road": f"{options.speed * 3.6:g} km/h, {road.name} (Gd(n0) = {road.gd0:g} m^3, "
                       f"w = {road.waviness_text})",
        "time-domain road": (f"{options.road_length:g} m, seed {options.seed}, "
                             f"fs = {options.fs:g} Hz" if time_domain else "not run"),
        "figures": str(n_figures),
    }


def git_commit(path=None) -> str:
    """The commit of the git checkout this package runs from, or "unknown".

    "unknown" when ``path`` (default: this module's directory) is not tracked in a git checkout
    (an installed wheel, a copy, no git on PATH); never raises. A checkout with uncommitted
    changes says so after the hash.

    Parameters
    ----------
    path : str or Path, optional
        A path in the checkout (default: this module's directory).
    """
    where = Path(path) if path is not None else Path(__file__).resolve().parent
    def git(*args):
        return subprocess.run(["git", "-C", str(where), *args], capture_output=True, text=True,
                              timeout=10, stdin=subprocess.DEVNULL)
    try:
        # tracked here, not just inside some enclosing repository (a venv inside a checkout)
        if git("ls-files", "--error-unmatch", "--", ".").returncode != 0:
            return "unknown"
        head = git("rev-parse", "HEAD")
        if head.returncode != 0 or not re.fullmatch(r"[0-9a-f]{40}", head.stdout.strip()):
            return "unknown"
        dirty = git("status", "--porcelain", "--untracked-files=no", "--", ".")
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    commit = head.stdout.strip()
    return commit + (" (with uncommitted changes)" if dirty.returncode == 0 and dirty.stdout.strip()
                     else "")


def _write(path: Path, text: str) -> None:
    write_atomic(path, text)
