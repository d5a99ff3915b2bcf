"""The report's figures by chapter: the ISO curves and the isolator (Chapter 2), the vehicle, the
methodology and road profiles (Chapter 3), the cases' maps, spectra and time histories (Chapter 4),
gravity's effect and the multibody verification; drawn by :mod:`ridecomfort.thesis.plots` from
what :mod:`ridecomfort.thesis.report.data` computes.
"""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ... import iso8608
from ...frequency import COMFORT_BAND
from ...iso8608 import Road
from ..cases import StudyResult
from .data import (CAB_RESPONSES, CASE_FIGURES, NING_B1, NING_B2, NING_DAMPERS, RESPONSES,
                   SEAT_RESPONSES, ZOOM, _pair_text, bode_terms, isolator_data, j_columns,
                   layout_eq8_difference, layout_table_rows, layout_transmissibility_data,
                   ning_inertance_data, profile_psd_data, resonance_grid, road_band_data,
                   road_class_data, road_speed_data, weighting_data)
from .prose import verification_summary
from .render import Cell, FigureEntry, Table
from .runs import (VERIFICATION_LENGTH, VERIFICATION_SEED, VERIFICATION_SPEED, signal_rms,
                   verification_data, verification_panels)

if TYPE_CHECKING:
    from .build import ReportOptions

__all__ = ["GRAVITY_SPEEDS_KMH", "gravity_section"]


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
