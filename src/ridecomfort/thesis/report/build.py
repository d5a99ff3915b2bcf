"""The reproduction report: the thesis's figures and tables recomputed, compared and explained.

:func:`build_report` runs everything (ISO curves, the four studies, spectra, time histories and
the optional multibody verification when those engines are installed), draws the figures with
:mod:`ridecomfort.thesis.plots`, and writes ``index.html`` and ``report.md`` with the figures beside them
in ``figures/``. Figures come first, tables second, prose last. The report is built in a fresh
directory beside the output directory and moved in by :mod:`ridecomfort.thesis.report.out_dir`, which
touches only the files of an earlier report.

What one figure or table shows is computed by the small pure functions of
:mod:`ridecomfort.thesis.report.data`; this module draws and lays them out (the content), and runs the
build. Rendering to HTML and Markdown is :mod:`ridecomfort.thesis.report.render`; the check in headless
Chromium :mod:`ridecomfort.thesis.report.browser`.

Facts taken from the thesis (B. Aydin, MSc thesis, April 2024) and from the project's
reproduction findings are written into this module as text: nothing here reads outside the
package at run time.
"""
from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import TYPE_CHECKING, Callable

import numpy as np

from ... import __version__, iso2631, iso8608
from ...errors import RideComfortError
from ...frequency import COMFORT_BAND, check_speed_range
from ...iso8608 import Road
from ...outputs import write_atomic
from ...timedomain import DEFAULT_FS, simulate
from ...vehicles.tractor_semitrailer import (THESIS_AXLE_POSITIONS, default_parameters,
                                             geometric_axle_positions)
from ..cases import (CASES, THESIS_ROAD_CLASS, THESIS_SPEED, StudyResult, compare_with_thesis,
                     grid_csv, run_case)
from ..tables import CASE4_NOTE, METRIC_TITLES, case4_note
from .browser import CHROMIUM_NAMES, find_chromium, screenshot
from .data import (CAB_RESPONSES, CASE_FIGURES, DEFAULT_ROAD_LENGTH, MAX_FS, MAX_ROAD_LENGTH,
                   MIN_FS, NING_B1, NING_B2, NING_DAMPERS, PROFILE_SPACING, RESPONSES,
                   SEAT_RESPONSES, ZOOM, _DIRECTION_WORDS, _pair_text, axle_position_table,
                   best_pairs, bode_terms, case4_best_text, configuration_model,
                   equivalent_inertance, isolator_data, j_columns, j_form_table,
                   layout_eq8_difference,
                   layout_table_rows, layout_transmissibility_data, ning_inertance_data,
                   machine_description, min_road_length, pair_rows, pair_spectra,
                   parameter_table, parameters_sha256, profile_psd_data, resonance_grid,
                   road_band_data, road_class_data, road_speed_data, weighting_data)
from .render import Cell, FigureEntry, Table, render_html, render_markdown

if TYPE_CHECKING:                    # pandas and matplotlib load when a report is built
    import pandas as pd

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


class _Figures:
    """Draws, saves and records figures."""

    def __init__(self, directory: Path):
        self.directory = directory
        self.entries: list[FigureEntry] = []

    def add(self, stem, thesis, title, caption, section, fig):
        # figures drawn wider than 9.5 in (time histories, four-panel figures) get a full row
        from .. import plots
        entry = FigureEntry(stem, thesis, title, caption, section, wide=fig.get_figwidth() > 9.5)
        entry.files = plots.save(fig, self.directory, stem)
        fig.clear()
        self.entries.append(entry)
        return entry


# ------------------------------------------------------------------------ figures by chapter
def _chapter2(figs: _Figures, road: Road) -> Table:
    from .. import plots
    f, gains, bands, band_gains = weighting_data()
    desc = {"Wk": "Wk: vertical z (seat)", "Wd": "Wd: horizontal x, y (seat)",
            "Wf": "Wf: motion sickness (z)"}
    n, panels, one_band, sources = road_band_data(road)
    figs.add("fig2_02_road_psd_bands", "2.2", "Road PSD approximations with one, two and three bands",
             "Gd(n) as a power law per wavelength band, continuous at the breaks (dotted) and "
             f"through Gd(n0) = {road.gd0:g} m^3 at n0 = {iso8608.N0:g} cycles/m, as every verb's "
             "road model computes it (--road-w, --road-breaks). Sources: "
             + " ".join(f"({i}) {s}" for i, s in enumerate(sources, 1)), "Chapter 2",
             plots.road_band_psds(n, panels, one_band, iso8608.N0))
    figs.add("fig2_07_iso2631_weightings", "2.7", "ISO 2631-1 frequency weightings",
             "Magnitude of the ISO 2631-1 Annex A weightings Wk (vertical) and Wd (fore-aft) used "
             "for the seat accelerations, and Wf for reference; markers at the nominal "
             "one-third-octave band centres 0.1-400 Hz.", "Chapter 2",
             plots.weighting_curves(f, gains, bands, band_gains, desc))
    figs.add("fig2_08_class_a_speeds", "2.8", "ISO 8608 class A at 50, 70 and 90 km/h",
             "Temporal displacement PSD Gd(f) = Gd(f/V)/V of the class A road (Gd(n0) = 16e-6 m^3, "
             "w = 2) at three speeds, each over its band f = 0.01 V ... 10 V (eq. 2).", "Chapter 2",
             plots.road_speed_psds(road_speed_data(road)))
    n, means, uppers = road_class_data()
    figs.add("fig2_09_iso8608_classes", "2.9", "ISO 8608 road classes A-H",
             "Spatial displacement PSD Gd(n) = Gd(n0) (n/n0)^-2 of the classes' geometric means "
             "(solid) and their upper bounds (dotted) over 0.01-10 cycles/m (eq. 1).", "Chapter 2",
             plots.road_class_psds(n, means, uppers, iso8608.N0))
    omega, curves = isolator_data()
    figs.add("fig2_13_transmissibility", "2.13", "Transmissibility with and without a parallel inerter",
             "Eq. 8 with zeta = 0.001 and mu = b/m = 0 and 0.5: the inerter lowers the resonance to "
             "1/sqrt(1 + mu) and adds an anti-resonance at 1/sqrt(mu); above it the "
             "transmissibility flattens at mu/(1 + mu) instead of decaying.", "Chapter 2",
             plots.transmissibility(omega, curves))
    w = resonance_grid(0.1, 1e4, 4000, [1.0, 1 / np.sqrt(1.5), np.sqrt(2.0)])
    panels = [("Fig. 2.15: conventional (mu = 0, zeta = 0.001)", *bode_terms(w, 0.001, 0.0)),
              ("Fig. 2.16: parallel inerter (mu = 0.5, zeta = 0.001)", *bode_terms(w, 0.001, 0.5))]
    figs.add("fig2_15_16_bode_construction", "2.15, 2.16", "Bode magnitude construction of eq. 8",
             "Numerator (red dashed) and denominator (blue dashed, drawn as its contribution "
             "-20 log10|D|) of eq. 8 and their sum (black). Without the inerter the numerator's "
             "corner is at Omega = 1/(2 zeta) = 500 and the decay turns from -40 to -20 dB/decade; "
             "with mu = 0.5 the numerator is second order (+40 dB/decade after the anti-resonance) "
             "and the total becomes flat.", "Chapter 2", plots.bode_construction(w, panels))
    fq = np.geomspace(0.1, 100.0, 600)
    curves, eq9, diff = ning_inertance_data(fq, NING_B1, NING_B2, NING_DAMPERS)
    figs.add("fig2_18_equivalent_inertance", "2.18", "Frequency-dependent equivalent inertance (eq. 9)",
             f"Ning et al.'s variable inertance device: a fixed inertance b1 in parallel with a "
             f"switchable inertance b2 in series with a controllable damper c, b_eqv = b1 + "
             f"b2 c^2/(c^2 + b2^2 omega^2) (eq. 9, with b2 where the thesis prints b). Lines: the "
             f"device as a network, b_eqv = Re Z(j omega)/(-omega^2) (ridecomfort.networks); "
             f"circles: eq. 9 in closed form. They coincide: the largest relative difference over "
             f"the {fq.size} frequencies is {diff:.1e}. The thesis "
             f"gives no device values: b1 = {NING_B1:g} kg, b2 = {NING_B2:g} kg and "
             f"c = {', '.join(f'{c:g}' for c in NING_DAMPERS)} N s/m are illustrative. The inertance "
             "falls from b1 + b2 to b1 above the corner c/(2 pi b2), later for a larger damper.",
             "Chapter 2", plots.equivalent_inertance(fq, curves, NING_B1, NING_B2, markers=eq9))
    return _layouts(figs)


#: Legend text of the layouts' figure (the table gives the full descriptions).
_LAYOUT_LABELS = {"S1": "conventional", "S2": "spring in series with c", "S3": "parallel inerter",
                  "S4": "series inerter", "S5": "equal centring springs",
                  "S6": "two centring springs", "S7": "S5 + series spring",
                  "S8": "S6 + series spring", "Ning": "Ning's device"}


def _layouts(figs: _Figures) -> Table:
    """The Fig. 2.13 isolator on each of Smith's layouts (Fig. 2.12) and on Ning's device (Fig.
    2.17): a figure beyond the thesis and its table of peaks and asymptotes."""
    from .. import plots
    f, curves, v = layout_transmissibility_data()
    rows = layout_table_rows(f, curves, v)
    # the refined peaks join the grid, so the light damping's peaks are drawn at their height
    f, curves, v = layout_transmissibility_data(v, np.union1d(f, [r[3] for r in rows]))
    db = {name: 20 * np.log10(np.abs(t)) for name, t in curves.items()}
    label = {name: f"{name}: {short}" for name, short in _LAYOUT_LABELS.items()}
    left = {label[n]: db[n] for n in ("S1", "S2", "S3", "S4")}
    right = {label[n]: db[n] for n in ("S1", "S5", "S6", "S7", "S8", "Ning")}
    fn = np.sqrt(v["k"] / v["m"]) / (2 * np.pi)
    diff = layout_eq8_difference(f, curves, v)
    figs.add("fig2_13b_layout_transmissibility", "", "The isolator on Smith's layouts S1-S8 and "
             "on Ning's device",
             f"|X/X0| = |Z(j omega)/(Z(j omega) - m omega^2)| (eq. 7 with the network's impedance "
             f"Z/(j omega); eq. 8 for S3) of a mass m = {v['m']:g} kg on each layout, with Fig. "
             f"2.13's zeta = 0.001 and mu = b/m = 0.5 made dimensional: k = {v['k']:.4g} N/m "
             f"(f_n = {fn:g} Hz, so f in Hz reads as Omega), c = {v['c']:.4g} N s/m, "
             f"b = {v['b']:g} kg. The thesis gives no other values; chosen here: centring and "
             f"series springs k1 = k, k2 = {v['k2'] / v['k']:g} k, k3 = {v['k3'] / v['k']:g} k; "
             f"Ning's device beside k and c with b1 = b2 = b/2 and its damper "
             f"c_n = b2 omega_n = {v['c_n']:.4g} N s/m (eq. 9's corner at f_n). S3 is Fig. 2.13's "
             f"parallel inerter: largest relative difference from eq. 8 {diff:.1e}. S2 and S5-S8 "
             "are the topologies inferred from the thesis's words (ridecomfort.networks). Not a "
             "thesis figure; the peaks and asymptotes are in the layouts' table.",
             "Chapter 2", plots.layout_transmissibility(
                 f, [("Smith's S1-S4", left), ("S5-S8 and Ning's device (S1 grey)", right)]))
    cells = []
    for name, desc, peak, fp, slope, level in rows:
        asym = f"flat at {level:.2f} dB" if slope == 0 else f"{slope:+d} dB/decade"
        cells.append([Cell(name, numeric=False), Cell(desc, numeric=False),
                      Cell(f"{peak:.2f}"), Cell(f"{fp:.4f}"), Cell(asym, numeric=False)])
    return Table("table-layouts", "The Fig. 2.13 isolator on Smith's layouts and Ning's device: "
                 "transmissibility peak and high-frequency asymptote",
                 ["layout", "network", "peak |X/X0| [dB]", "at [Hz]",
                  "asymptote as f -> infinity"], cells,
                 note=f"Values as in the figure (f_n = {fn:g} Hz). Peaks: each local maximum of "
                      "the drawn curve refined by a bounded search; asymptotes from the "
                      "network's Z(j omega) ~ a omega^q at 10^6-10^7 f_n: flat at a/(a + m) for "
                      "q = 2 (an inerter path), else 20 (q - 2) dB/decade.")


def _vehicle_figure(figs: _Figures, params=None):
    """Thesis Fig. 3.4 drawn from the model's own geometry, struts labelled by --set names."""
    from .. import plots
    from ..vehicle_layout import layout
    lay = layout(params)
    figs.add("fig3_04_vehicle_model", "3.4", "The 14-DOF tractor-semitrailer model",
             "Bodies and struts of the model at the positions its strut kinematics use (the lever "
             "arms l_* of thesis Table 3.3; axle positions from the geometry: "
             + ", ".join(f"{-x:.2f}" for x in lay.axle_x) + " m behind the front axle, while the "
             "road delays use the code's wl, see the notes). Heights are schematic: the model has "
             "only relative heights (h_cf, h_cs, h_tr5, h_5st), which enter the pitch/fore-aft "
             "coupling. Each strut is a spring, a damper and (at the five inerter sites) an "
             "inerter in parallel, labelled with the parameter names `--set` and "
             "`ridecomfort parameters` use, in the element's colour; bodies carry their mass and "
             "pitch-inertia symbols.", "Chapter 3",
             plots.vehicle_diagram(lay, title="14-DOF pitch-plane tractor-semitrailer "
                                              "(ridecomfort.vehicles.tractor_semitrailer)"))


def _methodology(figs: _Figures, result: StudyResult):
    from .. import plots
    figs.add("fig3_13_16_methodology", "3.13-3.16", "How the RMS maps are drawn",
             f"The four steps of thesis Figs. 3.13-3.16 on the results of {result.case.name}: "
             "(a) every (w_n, zeta) pair at b = 0; (b) red paths as the inertance grows; (c) the "
             "paths' end points at the maximum inertance; (d) the final form used in Chapter 4, "
             "with dashed lines joining constant w_n and constant zeta at b = 0.", "Chapter 3",
             plots.methodology(result.grid, "cab_deflection_rms", "seat_combined_wrms",
                               x_scale=1000.0, xlabel="RMS cab deflection [mm]",
                               ylabel="weighted RMS combined seat acceleration [m/s²]"))


def _profile_figures(figs: _Figures, profile, road: Road, spacing: float, seed: int):
    from .. import plots
    x, z = np.asarray(profile.x), np.asarray(profile.z)
    figs.add("fig3_01_road_profile", "3.1", f"Synthesized {road.name} profile",
             f"A {x[-1] - x[0]:g} m {road.name} profile (mean Gd(n0) = {road.gd0 * 1e6:g}e-6 m^3, "
             f"w = {road.waviness_text}) synthesized by "
             f"ridecomfort.iso8608.synthesize_profile (spacing {spacing:g} m, seed {seed}); the "
             "time-domain figures of Chapter 4 drive the vehicle over it.", "Chapter 3",
             plots.road_profile(x, z, title=f"{road.name}, {x[-1] - x[0]:g} m, seed {seed}"))
    n, est, target = profile_psd_data(profile, road)
    figs.add("fig3_02_profile_psd", "3.2", "PSD of the synthesized profile against the target",
             "Welch estimate of the profile's one-sided displacement PSD (black) and the ISO 8608 "
             "target Gd(n) (red dashed) over 0.01-10 cycles/m.", "Chapter 3",
             plots.profile_psd(n, est, target, title=f"synthesized profile vs {road.name} target"))


def _case_figures(figs: _Figures, result: StudyResult, spectra: dict | None, sims: dict | None):
    from .. import plots
    name, case = result.case.name, result.case
    nums = CASE_FIGURES[name]
    section = f"Chapter 4: {name}"
    bmax = result.grid["b"].max()
    title = f"{name}: {case.title.lower()}, {result.speed * 3.6:g} km/h, {result.road.name}"
    if case.site == "cab":
        figs.add(f"fig{_n(nums['rms'])}_{name}_rms", nums["rms"], "RMS values as inertance grows",
                 f"RMS cab deflection against weighted RMS combined seat acceleration for every "
                 f"(w_n, zeta) pair; red paths as b grows 0-{bmax:g} kg in 20 kg steps.", section,
                 plots.rms_paths(result.grid, "cab_deflection_rms", "seat_combined_wrms",
                                 x_scale=1000.0, xlabel="RMS cab deflection [mm]",
                                 ylabel="weighted RMS combined seat acceleration [m/s²]",
                                 title=title))
        figs.add(f"fig{_n(nums['j'])}_{name}_j", nums["j"], "J1 against J2 as inertance grows",
                 "J1 = a/a0 (combined seat acceleration) against J2 = d/d0 (cab deflection), "
                 "normalised by the base vehicle; the blue dashed line from the origin ends at the "
                 "best (minimum) J.", section,
                 plots.j_paths(result.grid, *j_columns(result)[2:], title=title))
        responses = CAB_RESPONSES
    else:
        for axis, word in (("x", "fore-aft"), ("z", "vertical")):
            direction = word.replace("-", "_")
            a, d = f"seat_{direction}_wrms", f"seat_{direction}_deflection_rms"
            key = f"rms_{axis}"
            figs.add(f"fig{_n(nums[key])}_{name}_rms_{axis}", nums[key],
                     f"Seat {word} RMS values as inertance grows",
                     f"RMS seat {word} suspension deflection against seat {word} weighted RMS "
                     f"acceleration; red paths as b_sx = b_sz = b grows 0-{bmax:g} kg.", section,
                     plots.rms_paths(result.grid, d, a, x_scale=1000.0,
                                     xlabel=f"RMS seat {word} suspension deflection [mm]",
                                     ylabel=f"weighted RMS seat {word} acceleration [m/s²]",
                                     title=title))
            key = f"j_{axis}"
            j1, j2, best = j_columns(result, axis)
            figs.add(f"fig{_n(nums[key])}_{name}_j_{axis}", nums[key],
                     f"Seat {word} J1 against J2", f"J1 = a/a0 and J2 = d/d0 of the seat {word} "
                     "direction; the blue dashed line ends at the direction's best J.", section,
                     plots.j_paths(result.grid, best, j1=j1, j2=j2, title=f"{title} ({word})"))
        responses = SEAT_RESPONSES
    for resp in responses:
        metric, words, unit = RESPONSES[resp]
        if spectra is not None:
            key = f"psd_{resp}"
            traces = []
            for (pair, inerter), (row, sp) in spectra.items():
                psd = np.ravel(sp.psd[metric])
                traces.append(plots.pair_trace(sp.f, psd, pair, inerter,
                                               plots.pair_label(row.w_n, row.zeta, row.b)))
            is_acc = unit == "m/s^2"
            band = COMFORT_BAND if is_acc else iso8608.temporal_band(result.speed)
            ylabel = (f"{words} PSD [(m/s²)²/Hz]" if is_acc else f"{words} PSD [m²/Hz]")
            figs.add(f"fig{_n(nums[key])}_{name}_psd_{resp}", nums[key], f"PSD of the {words}",
                     f"Analytical PSD of the {words} for the lowest (black) and highest (red) "
                     f"(w_n, zeta) pairs, without (solid) and with (dashed, b = {bmax:g} kg) "
                     f"inerter; shaded: the band of the RMS value "
                     f"({band[0]:g}-{band[1]:g} Hz).", section,
                     plots.pair_psds(traces, ylabel=ylabel, band=band,
                                     xlim=(0.1, 100.0) if is_acc else (0.1, band[1] * 1.05),
                                     title=title))
        if sims is not None and resp in sims.get("signals", {}):
            key = f"th_{resp}"
            is_acc = unit == "m/s^2"
            scale, shown = (1.0, "m/s²") if is_acc else (1000.0, "mm")
            panels = []
            for pair in ("lowest", "highest"):
                traces = []
                for inerter in (False, True):
                    row, t, y = sims["signals"][resp][(pair, inerter)]
                    label = (plots.pair_label(row.w_n, row.zeta, row.b)
                             + f"; RMS {signal_rms(y) * scale:.3g} {shown}")
                    traces.append(plots.pair_trace(t, y * scale, pair, inerter, label))
                panels.append((f"{pair} pair", traces))
            figs.add(f"fig{_n(nums[key])}_{name}_time_{resp}", nums[key],
                     f"Time history of the {words}",
                     f"Time-domain simulation on the synthesized {result.road.name} road "
                     f"({sims['length']:g} m at {result.speed * 3.6:g} km/h, fs = {sims['fs']:g} Hz): "
                     f"lowest pair left (black), highest right (red), without (solid) and with "
                     f"(dashed) inerter; bottom row: the {ZOOM[0]:g}-{ZOOM[1]:g} s window, as in "
                     "the thesis. The "
                     f"legend gives each run's RMS value."
                     + (" Accelerations weighted with the digital ISO 2631-1 filter "
                        "(ridecomfort.iso2631.weighted_signal)." if is_acc else ""), section,
                     plots.time_histories(
                         panels, ylabel=(f"weighted acceleration [{shown}]" if is_acc
                                         else f"deflection [{shown}]"),
                         zoom=ZOOM, title=f"{title}: {words}"))


def _n(numbers: str) -> str:
    """'4.4, 4.5' -> '4_04' (file names sort in thesis order)."""
    first = numbers.split(",")[0].strip()
    chapter, num = first.split(".")
    return f"{chapter}_{int(num):02d}"


# ------------------------------------------------------------------------ time domain
def synthesize(road: Road, length: float, seed: int, spacing: float = PROFILE_SPACING):
    """A synthesized profile of ``road`` (ridecomfort.iso8608.synthesize_profile).

    Parameters
    ----------
    road : Road
        ISO 8608 road.
    length : float
        Profile length [m].
    seed : int
        Seed of the random phases.
    spacing : float
        Sample spacing [m].
    """
    return iso8608.synthesize_profile(road, length, spacing=spacing, seed=seed)


def pair_time_histories(result: StudyResult, profile, responses, fs: float = DEFAULT_FS) -> dict:
    """Simulate the four configurations of :func:`pair_rows` over ``profile``.

    Returns {response: {(pair, with_inerter): (row, t [s], signal [SI])}}; accelerations are
    weighted with the digital ISO 2631-1 filter (Wd fore-aft, Wk vertical).

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    profile : RoadProfile
        The road [m].
    responses : sequence of str
        Keys of :data:`~ridecomfort.thesis.report.data.RESPONSES` to simulate.
    fs : float
        Sample rate [Hz].
    """
    out = {r: {} for r in responses}
    for key, row in pair_rows(result).items():
        model = configuration_model(result, row.w_n, row.zeta, row.b)
        sim = simulate(model, profile, result.speed, fs=fs)
        t = np.asarray(sim.t)
        for resp in responses:
            metric, _, unit = RESPONSES[resp]
            if unit == "m/s^2":
                weighting = "Wd" if "fore_aft" in resp else "Wk"
                y = iso2631.weighted_signal(_signal(sim.accelerations, model, resp), fs,
                                            weighting)
            else:
                y = _signal(sim.outputs, model, resp)
            out[resp][key] = (row, t, np.asarray(y, dtype=float))
    return out


def signal_rms(y) -> float:
    """RMS of a sampled signal [its unit] (ISO 2631-1 eq. 1 for a weighted acceleration).

    Parameters
    ----------
    y : array_like
        Samples [any unit].
    """
    y = np.asarray(y, dtype=float)
    return float(np.sqrt(np.mean(y * y)))


def _signal(container, model, name):
    """One named signal from a mapping or an (n_outputs, nt) / (nt, n_outputs) array."""
    if isinstance(container, dict) or hasattr(container, "keys"):
        return np.asarray(container[name])
    arr = np.asarray(container)
    i = model.output_names.index(name)
    return arr[i] if arr.shape[0] == len(model.output_names) else arr[:, i]


def verification_function():
    """ridecomfort.verification's ``verify``, or None if Exudyn (the ``[multibody]`` extra) is not
    installed: the report then says so instead of failing at its last step."""
    if importlib.util.find_spec("exudyn") is None:
        return None
    from ... import verification

    return verification.verify


# ------------------------------------------------------------------------ tables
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


# ------------------------------------------------------------------------ prose
def notes_text(options: ReportOptions, td_note: str, verification_note: str,
               jform: pd.DataFrame | None, case4_comparison: pd.DataFrame | None = None
               ) -> list[tuple[str, str]]:
    """The discrepancies and method notes, as (heading, markdown-ish paragraph).

    Parameters
    ----------
    options : ReportOptions
        What the build computes.
    td_note : str
        The time-domain note.
    verification_note : str
        The verification note (:func:`verification_summary`).
    jform : pandas.DataFrame or None
        The J-form table, None without the cab cases.
    case4_comparison : pandas.DataFrame, optional
        Case 4's comparison with Table 4.4.
    """
    case4_text = _case4_text(case4_comparison)
    seat_step = np.diff(CASES["case4"].inertance)[0]
    cab_step = np.diff(CASES["case1"].inertance)[0]
    same = bool(jform.same.all()) if jform is not None and len(jform) else True
    notes = [
        ("k_trr: 300000 N/m (thesis code) against 600000 N/m (Table 3.2)",
         "Table 3.2 prints the tractor rear axle suspension stiffness as 600000 N/m; the thesis "
         "code (Appendix 2, `main.m`) uses 300000 N/m. With the code's value every printed value "
         "of Tables 4.1-4.3 is reproduced to its printed digits, so the published results rest on "
         "it and it is used here (highlighted in the parameter table)."),
        ("Axle positions: the code's wl against the geometry",
         "The axle delays tau = l/V (eq. 58) use the code's `wl` = 0, 3.8, 9.59, 10.9, 12.21 m. The "
         "model's own geometry (Table 3.3) puts the trailer axles at 9.16, 10.47 and 11.78 m behind "
         "the front axle: the code shifted l_trfa by -0.43 m but not `wl`. The published numbers use "
         "`wl`, and so does this report; the table above shows the base vehicle computed both ways "
         "(`--axle-positions geometric` on the CLI)."),
        ("J1 and J2: ratios (code) against squares (text, eq. 66-67)",
         "The text defines J1 and J2 as squared normalised values (eq. 66-67); the code computes "
         "J1 = a/a0 and J2 = d/d0 (ratios), J = sqrt(J1^2 + J2^2). The figures and best pairs here "
         "use the ratios, as the published results do. "
         + ("With squares the best pair is the same in every case (table above)." if same else
            "With squares the best pair changes where the table above says so.")),
        ("Table 4.4 (case 4) is not reproducible", case4_text),
        ("Table 3.7: 1.2 Hz, the prose of section 3.4: 1.4 Hz",
         "Table 3.7 lists the cab natural frequencies 0.8, 1.2 and 1.6 Hz; the prose of section 3.4 "
         "says 0.8, 1.4 and 1.6 Hz. The published Tables 4.1-4.3 use 1.2 Hz, and so does this "
         "report."),
        ("Seat inertance step not stated",
         f"The cab inertance grows 0-300 kg in {cab_step:g} kg steps (section 3.4). For the seat "
         f"(case 4, 0-30 kg) the thesis states no step; {seat_step:g} kg is used here. The step "
         "only changes how smooth the red paths look: the end points, which the tables report, "
         "are the same for any step."),
        ("Eq. 9 (Ning's device)",
         "Eq. 9 writes b in the denominator; it is b2, the device's switchable inertance: "
         "b_eqv = b1 + b2 c^2 / (c^2 + b2^2 omega^2). The thesis gives no device values, so Fig. 2.18 "
         f"is drawn with illustrative ones (b1 = {NING_B1:g} kg, b2 = {NING_B2:g} kg)."),
        ("How the numbers are obtained",
         "Weighted RMS accelerations: seat fore-aft with Wd, seat vertical with Wk (ISO 2631-1 "
         "Annex A, Table 3.6), integrated over 0.5-80 Hz; combined = sqrt(a_x^2 + a_z^2) without "
         "k-factors (the thesis's choice). Deflections unweighted over 0.01 V - 10 V Hz "
         "(0.25-250 Hz at 90 km/h). Road: ISO 8608 class A, Gd(n0) = 16e-6 m^3, w = 2, "
         "each axle fed the same profile delayed by l/V (eq. 57). Every RMS value is integrated to "
         "an estimated relative error of 1e-4 or better."),
    ]
    if td_note:
        notes.append(("Time-domain figures", td_note))
    if verification_note:
        notes.append(("Model verification (Figs. 3.7-3.12)", verification_note))
    return notes


def _case4_text(comparison: pd.DataFrame | None) -> str:
    """The Table 4.4 explanation, with the measured differences when case 4 was run."""
    if comparison is not None:
        return case4_note(comparison)
    return CASE4_NOTE.replace("{range}", "about 10-18 % (case 4 is not part of this run)")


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
    return files + [f"data/{c}{kind}.csv" for c in options.cases for kind in ("_grid", "_vs_thesis")]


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
        axles = progress.step("axle positions both ways", axle_position_table, THESIS_SPEED, road)
        jform = j_form_table(list(results.values()))
        entries = sorted(figs.entries, key=lambda e: e.stem)   # thesis figure order
        tables = report_tables(comparisons, axles, jform)
        tables.append(layout_table)
        tables.append(gravity_table)
        tables.append(figures_without_counterpart_table(entries, omitted))
        notes = notes_text(options, _time_domain_note(td_ok, options), verification_note, jform,
                           comparisons["case4"][1] if "case4" in comparisons else None)
        if "case4" in results:
            notes.insert(4, ("Case 4: the best pair of each direction",
                             case4_best_text(results["case4"])))
        notes.append(("With gravity: which conclusions hold", gravity_text))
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


#: Speeds of the "with gravity" figure [km/h].
GRAVITY_SPEEDS_KMH = tuple(range(30, 125, 5))


def gravity_section(figs: _Figures, cases) -> tuple[Table, str]:
    """The thesis re-checked with gravity's geometric stiffness (:mod:`ridecomfort.thesis.gravity_study`):
    the cases at 90 km/h with and without K_g (table), gravity's effect against speed for the
    base vehicle and each case's best design (figure), and the generated conclusions (note).

    Parameters
    ----------
    figs : _Figures
        The build's figure collector.
    cases : sequence of str
        The cases to re-check.
    """
    from .. import gravity_study as gs, plots

    comparisons = [gs.compare_case(name) for name in cases]
    designs = {"base vehicle": {}}
    designs.update({f"{c.case} best": gs.best_design(c.plain) for c in comparisons})
    effect = gs.speed_effect(designs, GRAVITY_SPEEDS_KMH)
    figs.add("gravity_speed", "", "Gravity's geometric stiffness against speed",
             "Relative change of the weighted RMS seat accelerations when gravity's geometric "
             "stiffness is added to the thesis's linear model (K + K_g against K), class A, "
             "for the base vehicle and each case's best design at 90 km/h. Not a thesis figure: "
             "the thesis's model has no gravity (ridecomfort.gravity).",
             "Beyond the thesis: with gravity", plots.gravity_speed_effect(
                 np.array(GRAVITY_SPEEDS_KMH, dtype=float), effect))
    rows = []
    for c in comparisons:
        a, b = c.plain.best, c.heavy.best
        cells = [Cell(f"Table {c.plain.case.table}", numeric=False),
                 Cell(c.plain.case.title, numeric=False),
                 Cell(_pair_text(a), numeric=False),
                 Cell(_pair_text(b), mismatch=not c.best_pair_unchanged, numeric=False)]
        for metric in (gs.FORE_AFT, gs.VERTICAL):
            for model in ("plain", "heavy"):
                lo, hi = c.change_range(model, metric)
                cells.append(Cell(f"{lo:+.0f} ... {hi:+.0f}"))
        rows.append(cells)
    table = Table("table-gravity", "The thesis's cases with gravity's geometric stiffness "
                  "(90 km/h, class A)",
                  ["thesis table", "case", "thesis K", "K + K_g",
                   "without", "with", "without", "with"], rows,
                  groups=[("", 2), ("best pair (min J)", 2),
                          ("fore-aft seat a_w change b = 0 -> max [%]", 2),
                          ("vertical seat a_w change b = 0 -> max [%]", 2)],
                  note="Each case's grid recomputed with K + K_g (ridecomfort evaluate/study "
                       "--gravity); J relative to the base vehicle of the same model. Ranges over "
                       "the case's (w_n, zeta) pairs.")
    text = " ".join(gs.conclusions(comparisons, GRAVITY_SPEEDS_KMH, effect))
    return table, text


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


def _time_domain_note(ok: bool, options: ReportOptions) -> str:
    if not ok:
        return ("The time-histories (thesis Figs. 4.4/4.5, 4.7/4.8, ...) and the synthesized road "
                "(Figs. 3.1, 3.2) are not shown: switched off (--no-time-domain).")
    return (f"The time histories drive the vehicle over one synthesized "
            f"{Road.iso(options.road_class).name} road of "
            f"{options.road_length:g} m (seed {options.seed}), shorter than a real drive so that "
            "the whole report builds in under a minute; the thesis used its own random road, so "
            "the traces compare in character (amplitudes, dominant frequencies, what the inerter "
            "changes), not sample by sample. Accelerations are weighted with the digital ISO "
            "2631-1 filters (Wd fore-aft, Wk vertical); the RMS values of the tables come from "
            "the frequency domain, not from these runs.")


#: The thesis's verification run (section 3.2.6): 100 m of class A at 60 km/h, inertances
#: 30 kg at the seat and 300 kg at the cab (not the fore-aft cab mount).
VERIFICATION_LENGTH = 100.0        # [m]
VERIFICATION_SPEED = 60 / 3.6      # [m/s]
VERIFICATION_SEED = 1

#: Table 3.5 outputs of Figs. 3.8-3.12: (output, thesis figure, what it is).
VERIFICATION_OUTPUTS = (("seat_fore_aft", "3.8", "seat longitudinal displacement"),
                        ("seat_vertical", "3.9", "seat vertical displacement"),
                        ("seat_fore_aft_deflection", "3.10", "seat fore-aft suspension deflection"),
                        ("seat_vertical_deflection", "3.11", "seat vertical suspension deflection"),
                        ("cab_deflection", "3.12", "cab deflection"))


def verification_data(fs: float = DEFAULT_FS):
    """The linear model and the multibody twin on the thesis's verification road.

    Uses ``ridecomfort.verification.verify`` on ``verification_model()`` (Figs. 3.7-3.12);
    raises :class:`RideComfortError` if Exudyn is missing.

    Parameters
    ----------
    fs : float
        Sample rate [Hz].
    """
    from ... import verification

    return verification.verify(verification.verification_model(), "A",
                               length=VERIFICATION_LENGTH, speed=VERIFICATION_SPEED,
                               seed=VERIFICATION_SEED, fs=fs, diagnose=True)


def _verification_figures(figs: _Figures, options: ReportOptions) -> str:
    """Figs. 3.7-3.12 from ridecomfort.multibody, or a note saying why they are missing."""
    from .. import plots
    # Exudyn's presence is checked before the build (verification_function); any failure here
    # is a bug and must fail the build, not turn into a sentence
    result = verification_data(options.fs)
    inputs, outputs = verification_panels(result)
    where = (f"{VERIFICATION_LENGTH:g} m synthesized class A road (seed {VERIFICATION_SEED}) at "
             f"{VERIFICATION_SPEED * 3.6:g} km/h, seat inerters 30 kg, cab vertical inerters "
             "300 kg, as in thesis section 3.2.6")
    figs.add("fig3_07_verification_inputs", "3.7", "Road inputs of the verification run",
             f"Road height under the tractor front tyre and the trailer rear tyre, {where}: the "
             "rear tyre meets the same profile 12.21 m (the code's wl) later.", "Chapter 3",
             plots.overlays([inputs], title="verification inputs"))
    figs.add("fig3_08_12_verification_outputs", "3.8-3.12",
             "Linear (state-space) model against the nonlinear multibody twin",
             f"The Table 3.5 outputs of the linear model (black) and the Exudyn twin "
             f"(ridecomfort.multibody: finite rotations, gravity, physical inerters; red dashed) "
             f"on the {where}. Panel titles give the normalised RMS difference and the "
             "correlation. The vertical outputs match closely, the fore-aft ones do not: the "
             "thesis's linear model has no gravity terms (see the notes).", "Chapter 3",
             plots.overlays(outputs, title="linear model vs multibody twin"))
    return verification_summary(result, where)


def verification_summary(result, where: str) -> str:
    """What the verification run shows, with its measured numbers (notes section).

    Record-dependent numbers (the NRMS differences) are given with the record's duration; the
    effect of gravity on the comfort metrics is the stationary one (frequency domain), since a
    few seconds of road change it from record to record by more than its size.

    Parameters
    ----------
    result : Verification
        What :func:`ridecomfort.verification.verify` returned.
    where : str
        The verification run's road and speed in words (the text reads "... on the <where>").
    """
    names = [name for name, _, _ in VERIFICATION_OUTPUTS]
    nrms = {n: result.metrics[n]["nrms_difference"] for n in names}
    vertical = max(v for n, v in nrms.items() if "fore_aft" not in n)
    fore_aft = [n for n in names if "fore_aft" in n]
    duration = float(np.asarray(result.linear.t)[-1])
    text = (f"Figs. 3.7-3.12 compare the linear model with the multibody twin on the {where} "
            f"({duration:.2f} s). On this record the vertical outputs differ by at most "
            f"{100 * vertical:.1f} % (normalised RMS); the fore-aft outputs differ by "
            + " and ".join(f"{100 * nrms[n]:.0f} % ({n})" for n in fore_aft) + ". ")
    diag = result.diagnosis
    bare = diag.get("twin_without_gravity")
    stiff = diag.get("linear_with_gravity_stiffness")
    if bare and stiff:
        text += ("The cause is gravity, which the thesis's energy functions (eq. 20-25) leave out: "
                 "with gravity switched off in the twin the fore-aft differences fall to "
                 + " and ".join(f"{100 * bare[n]['nrms_difference']:.1f} %" for n in fore_aft)
                 + ", and with gravity's geometric stiffness added to the linear model (e.g. "
                 "K[x_s, theta_c] = -m_s g: a pitching cab tilts the seat slide and the seat's "
                 "weight pushes along it) to "
                 + " and ".join(f"{100 * stiff[n]['nrms_difference']:.1f} %" for n in fore_aft)
                 + ".")
    effect = result.stationary
    if effect:
        fa, vz = effect["seat_fore_aft_wrms"], effect["seat_vertical_wrms"]
        text += (f" What this does to the comfort metrics is a stationary property, computed in "
                 f"the frequency domain: gravity's geometric stiffness changes the Wd-weighted "
                 f"fore-aft seat acceleration by {100 * fa['relative_difference']:+.1f} % and "
                 f"the Wk-weighted vertical one by {100 * vz['relative_difference']:+.1f} % at "
                 f"{VERIFICATION_SPEED * 3.6:g} km/h on class A. The fore-aft effect depends on "
                 "speed (ridecomfort verify --speed-kmh computes it); the difference measured on "
                 "one record of a few seconds scatters by more than its size from road to road "
                 "(ridecomfort verify --seeds reports that spread), so it is not quoted here.")
    return text


def verification_panels(result) -> tuple:
    """(inputs panel, output panels) of Figs. 3.7-3.12 from a multibody ``Verification``.

    Each panel is (ylabel, traces[, title]) for :func:`ridecomfort.thesis.plots.overlays`; signals in mm.

    Parameters
    ----------
    result : Verification
        What :func:`ridecomfort.verification.verify` returned.
    """
    from .. import plots
    lin, twin = result.linear, result.twin
    t = np.asarray(lin.t)
    u = np.asarray(lin.inputs) * 1000.0
    inputs = ("road height [mm]",
              [plots.Trace(t, u[:, 0], "tractor front tyre", "black"),
               plots.Trace(t, u[:, -1], "trailer rear tyre", "tab:red", "--")])
    outputs = []
    for name, number, words in VERIFICATION_OUTPUTS:
        m = result.metrics[name]
        outputs.append((f"{words.split()[-1]} [mm]",
                        [plots.Trace(t, np.asarray(lin.outputs[name]) * 1000, "linear", "black"),
                         plots.Trace(np.asarray(twin.t), np.asarray(twin.outputs[name]) * 1000,
                                     "multibody twin", "tab:red", "--")],
                        f"Fig. {number}: {words}; NRMS difference {m['nrms_difference']:.3f}, "
                        f"correlation {m['correlation']:.4f}"))
    return inputs, outputs


def _write(path: Path, text: str) -> None:
    write_atomic(path, text)
