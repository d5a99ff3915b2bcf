"""The report's prose: the notes on what is reproduced and what is not, the time-domain note and
the multibody verification's summary.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...iso8608 import Road
from ..cases import CASES
from ..tables import CASE4_NOTE, case4_note
from .data import NING_B1, NING_B2
from .runs import VERIFICATION_OUTPUTS, VERIFICATION_SPEED

if TYPE_CHECKING:                    # pandas loads when a report is built
    import pandas as pd

    from .build import ReportOptions

__all__ = ["notes_text", "verification_summary"]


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
