"""The numbers behind the reproduction report: what each figure and table shows, computed.

Small pure functions (results in, results out), each testable on its own and reusable on other
vehicles; :mod:`ridecomfort.thesis.report` draws and lays them out. Also the report's fixed choices:
the time-domain road, the zoom window, the thesis's stated best pairs and figure numbers.
"""
from __future__ import annotations

import dataclasses
import hashlib
import math
import os
import platform
from typing import TYPE_CHECKING, Sequence

import numpy as np

from ... import iso2631, iso8608, networks
from ...frequency import evaluate, response_spectra
from ...iso8608 import Road
from ...vehicles.isolator import transmissibility as isolator_transmissibility
from ...vehicles.tractor_semitrailer import (THESIS_AXLE_POSITIONS, default_parameters,
                                           tractor_semitrailer)
from ..cases import METRICS, THESIS_ROAD_CLASS, THESIS_SPEED, StudyResult, case_parameters

if TYPE_CHECKING:                    # pandas loads when a report is built
    import pandas as pd

__all__ = [
    "DEFAULT_ROAD_LENGTH", "PROFILE_SPACING", "ZOOM", "MIN_FS", "MAX_FS", "MAX_ROAD_LENGTH",
    "NING_B1", "NING_B2", "NING_DAMPERS", "THESIS_BEST", "THESIS_PRINTED", "CASE_FIGURES",
    "RESPONSES", "CAB_RESPONSES", "SEAT_RESPONSES", "min_road_length", "weighting_data",
    "road_class_data", "road_band_data", "road_speed_data", "resonance_grid", "isolator_data",
    "bode_terms", "equivalent_inertance", "ning_inertance_data", "LAYOUT_ZETA", "LAYOUT_MU",
    "LAYOUT_FN", "LAYOUT_SPRINGS", "layout_values", "layout_networks", "layout_transmissibility_data",
    "transmissibility_peak", "high_frequency_asymptote", "layout_table_rows", "layout_eq8_difference", "profile_psd_data", "pair_rows", "configuration_model",
    "pair_spectra", "axle_position_table", "j_columns", "j_squared", "j_form_table", "best_pairs",
    "case4_best_text", "parameter_table", "parameters_sha256", "machine_description",
]

#: Default length of the synthesized road for the time-domain figures [m]. Long enough for
#: several seconds of steady response after the zoom window (4-6 s) at 90 km/h, short enough
#: that the whole report runs in well under a minute.
DEFAULT_ROAD_LENGTH = 1000.0
#: Spacing of the synthesized road profile [m].
PROFILE_SPACING = 0.05
#: Zoom window of the time-history figures [s] (the thesis's 4-6 s).
ZOOM = (4.0, 6.0)
#: Lowest sampling rate of the time histories [Hz]: the digital ISO 2631-1 weightings need
#: 2.5 x the 80 Hz top of the comfort band.
MIN_FS = 200.0
MAX_FS = 10000.0          # [Hz]
MAX_ROAD_LENGTH = 10000.0  # [m]


#: Ning's device (Fig. 2.18, eq. 9): the thesis prints no parameter values, so these are
#: illustrative, chosen to show the documented shape (b_eqv falls from b1 + b2 to b1, more
#: slowly for a larger damper).
NING_B1 = 10.0          # [kg]
NING_B2 = 40.0          # [kg]
NING_DAMPERS = (200.0, 500.0, 1000.0, 2000.0)   # [N s/m]

#: Best pairs the thesis's text names (sections 4.1-4.4) as (w_n [Hz], zeta [-], b [kg] or
#: None); for case 4 the text does not state the inertance.
THESIS_BEST = {
    ("case1", ""): (1.6, 0.8, 300.0),
    ("case2", ""): (1.6, 0.8, 300.0),
    ("case3", ""): (1.6, 0.8, 300.0),
    ("case4", "x"): (1.2, 0.4, None),
    ("case4", "z"): (1.6, 0.4, None),
}

#: Parameters whose value here differs from the one printed in Tables 3.1-3.3.
THESIS_PRINTED = {"k_trr": "600000 (Table 3.2); 300000 in the thesis code main.m"}

#: Thesis figure numbers per case (Chapter 4), keyed by figure kind.
CASE_FIGURES = {
    "case1": dict(rms="4.1", j="4.2", psd_seat_fore_aft="4.3", th_seat_fore_aft="4.4, 4.5",
                  psd_seat_vertical="4.6", th_seat_vertical="4.7, 4.8",
                  psd_cab_deflection="4.9", th_cab_deflection="4.10, 4.11"),
    "case2": dict(rms="4.12", j="4.13", psd_seat_fore_aft="4.14", th_seat_fore_aft="4.15, 4.16",
                  psd_seat_vertical="4.17", th_seat_vertical="4.18, 4.19",
                  psd_cab_deflection="4.20", th_cab_deflection="4.21, 4.22"),
    "case3": dict(rms="4.23", j="4.24", psd_seat_fore_aft="4.25", th_seat_fore_aft="4.26, 4.27",
                  psd_seat_vertical="4.28", th_seat_vertical="4.29, 4.30",
                  psd_cab_deflection="4.31", th_cab_deflection="4.32, 4.33"),
    "case4": dict(rms_x="4.34", rms_z="4.35", j_x="4.36", j_z="4.37",
                  psd_seat_fore_aft="4.38", th_seat_fore_aft="4.39, 4.40",
                  psd_seat_vertical="4.41", th_seat_vertical="4.42, 4.43",
                  psd_seat_fore_aft_deflection="4.44", th_seat_fore_aft_deflection="4.45, 4.46",
                  psd_seat_vertical_deflection="4.47", th_seat_vertical_deflection="4.48, 4.49"),
}

#: What each response figure shows, by model output: (metric, words for labels, SI unit).
RESPONSES = {
    "seat_fore_aft": ("seat_fore_aft_wrms", "seat fore-aft weighted acceleration (Wd)", "m/s^2"),
    "seat_vertical": ("seat_vertical_wrms", "seat vertical weighted acceleration (Wk)", "m/s^2"),
    "cab_deflection": ("cab_deflection_rms", "cab deflection", "m"),
    "seat_fore_aft_deflection": ("seat_fore_aft_deflection_rms",
                                 "seat fore-aft suspension deflection", "m"),
    "seat_vertical_deflection": ("seat_vertical_deflection_rms",
                                 "seat vertical suspension deflection", "m"),
}
CAB_RESPONSES = ("seat_fore_aft", "seat_vertical", "cab_deflection")
SEAT_RESPONSES = ("seat_fore_aft", "seat_vertical", "seat_fore_aft_deflection",
                  "seat_vertical_deflection")


def min_road_length(speed: float = THESIS_SPEED) -> float:
    """Shortest synthesized road [m] whose run covers the zoom window at ``speed`` [m/s]:
    the vehicle's axle span (the code's wl) plus the distance driven until the window ends,
    rounded up to a whole metre (so that help, check and message name one number).

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s].
    """
    return float(math.ceil(max(THESIS_AXLE_POSITIONS) + speed * ZOOM[1]))


# =========================================================================== computing
def weighting_data(names=("Wk", "Wd", "Wf"), f=None, bands=None):
    """ISO 2631-1 weightings in dB on a fine grid and at one-third-octave centres (Fig. 2.7).

    Parameters
    ----------
    names : sequence of str
        ISO 2631-1 weighting names.
    f : array_like, optional
        Fine frequency grid [Hz].
    bands : array_like, optional
        One-third-octave centres [Hz] (default: the nominal ones).

    Returns
    -------
    f : ndarray [Hz]; gains : {name: ndarray [dB]}; bands : ndarray [Hz];
    band_gains : {name: ndarray [dB]}
    """
    f = np.geomspace(0.1, 400.0, 800) if f is None else np.asarray(f, dtype=float)
    bands = iso2631.THIRD_OCTAVE_NOMINAL if bands is None else np.asarray(bands, dtype=float)
    gains = {n: iso2631.weighting(n).magnitude_db(f) for n in names}
    band_gains = {n: iso2631.weighting(n).magnitude_db(bands) for n in names}
    return f, gains, bands, band_gains


def road_class_data(n=None):
    """Geometric-mean and upper-bound Gd(n) [m^3] of ISO 8608 classes A-H (Fig. 2.9).

    Parameters
    ----------
    n : array_like, optional
        Spatial frequencies [cycles/m] (default: 200 over 0.01-10).

    Returns
    -------
    n : ndarray [cycles/m]; means : {class: ndarray}; uppers : {class: ndarray} (A-G)
    """
    n = np.geomspace(*iso8608.SPATIAL_BAND, 200) if n is None else np.asarray(n, dtype=float)
    means = {rc.name: iso8608.spatial_psd(n, rc.gd0) for rc in iso8608.classes()}
    uppers = {rc.name: iso8608.spatial_psd(n, rc.upper) for rc in iso8608.classes()
              if np.isfinite(rc.upper)}
    return n, means, uppers


def road_band_data(road: Road, n=None):
    """The one-, two- and three-band road PSDs of Fig. 2.2 through ``road``'s Gd(n0).

    Returns n [cycles/m], panels [(label, Gd(n) [m^3], breaks [cycles/m], wavinesses [-])],
    the one-band Gd(n) [m^3] and the sources of the bands' values (package data).

    Parameters
    ----------
    road : Road
        Its Gd(n0) is the bands' common value.
    n : array_like, optional
        Spatial frequencies [cycles/m] (default: with the breaks and n0 on the grid).
    """
    bands = iso8608.band_approximations(road.gd0)
    if n is None:             # the kinks (breaks) and n0 on the grid: drawn exactly
        kinks = [b for r, _ in bands.values() for b in r.breaks] + [iso8608.N0]
        n = np.union1d(np.geomspace(*iso8608.SPATIAL_BAND, 300), kinks)
    n = np.asarray(n, dtype=float)
    panels = [(r.name, r.spatial_psd(n), r.breaks, r.wavinesses) for r, _ in bands.values()]
    return n, panels, bands["one_band"][0].spatial_psd(n), [s for _, s in bands.values()]


def road_speed_data(road: Road, speeds_kmh=(50.0, 70.0, 90.0), points: int = 200):
    """Temporal PSD Gd(f) [m^2/Hz] of ``road`` at each speed over 0.01 V - 10 V (Fig. 2.8).

    Returns a list of (speed [km/h], f [Hz], Gd(f) [m^2/Hz]).

    Parameters
    ----------
    road : Road
        ISO 8608 road.
    speeds_kmh : sequence of float
        Speeds [km/h].
    points : int
        Frequencies per curve.
    """
    out = []
    for v_kmh in speeds_kmh:
        v = iso8608.kmh(v_kmh)
        f = np.geomspace(*iso8608.temporal_band(v), points)
        out.append((float(v_kmh), f, road.temporal_psd(f, v)))
    return out


def resonance_grid(lo: float, hi: float, points: int, special=()) -> np.ndarray:
    """Log-spaced frequency ratios [-] with the given resonances inserted, so light damping
    (zeta = 0.001, peaks 1/(2 zeta) high) is drawn at its true height.

    Parameters
    ----------
    lo : float
        Lowest ratio [-].
    hi : float
        Highest ratio [-].
    points : int
        Log-spaced points.
    special : sequence of float
        Resonance ratios [-] to insert.
    """
    grid = np.geomspace(lo, hi, points)
    extra = [s for s in special if lo < s < hi]
    return np.unique(np.concatenate([grid, extra]))


def isolator_data(zeta: float = 0.001, mus=(0.0, 0.5), omega=None):
    """|Q(Omega)| [dB] of eq. 8 for each inertance-mass ratio mu (Fig. 2.13).

    Parameters
    ----------
    zeta : float
        Damping ratio [-].
    mus : sequence of float
        Inertance-mass ratios mu = b / m [-].
    omega : array_like, optional
        Frequency ratios Omega [-] (default: :func:`resonance_grid` with the resonances).

    Returns
    -------
    omega : ndarray [-]; curves : {label: ndarray [dB]}
    """
    if omega is None:
        special = [1.0 / np.sqrt(1.0 + m) for m in mus] + [1.0 / np.sqrt(m) for m in mus if m > 0]
        omega = resonance_grid(0.1, 10.0, 3000, special)
    curves = {}
    for mu in mus:
        q = isolator_transmissibility(omega, zeta, mu)
        label = ("without inerter (mu = 0)" if mu == 0 else f"with parallel inerter (mu = {mu:g})")
        curves[f"{label}, zeta = {zeta:g}"] = 20 * np.log10(np.abs(q))
    return omega, curves


def bode_terms(omega, zeta: float, mu: float):
    """Numerator, inverse-denominator and total magnitude of eq. 8 [dB] (Figs. 2.15, 2.16).

    Q = N / D with N = 1 - mu Omega^2 + 2 j zeta Omega and D = 1 - (1 + mu) Omega^2 + 2 j zeta
    Omega; the total in dB is 20 log10 |N| - 20 log10 |D|.

    Parameters
    ----------
    omega : array_like
        Frequency ratios Omega [-].
    zeta : float
        Damping ratio [-].
    mu : float
        Inertance-mass ratio b / m [-].
    """
    w = np.asarray(omega, dtype=float)
    num = 20 * np.log10(np.abs(1 - mu * w**2 + 2j * zeta * w))
    den = -20 * np.log10(np.abs(1 - (1 + mu) * w**2 + 2j * zeta * w))
    return num, den, num + den


def equivalent_inertance(f, b1: float, b2: float, c: float) -> np.ndarray:
    """Equivalent inertance of Ning's device [kg] at frequency f [Hz] (thesis eq. 9).

    b_eqv = b1 + b2 c^2 / (c^2 + b2^2 omega^2): inertance b2 in series with a damper c
    [N s/m], in parallel with b1. The thesis prints ``b`` in the denominator; it is b2 (the
    real part of the series admittance b2 s c / (b2 s + c) divided by s).

    Parameters
    ----------
    f : array_like
        Frequency [Hz].
    b1 : float
        Parallel inertance [kg].
    b2 : float
        Series inertance [kg].
    c : float
        Series damping [N s/m].
    """
    w = 2 * np.pi * np.asarray(f, dtype=float)
    return b1 + b2 * c**2 / (c**2 + b2**2 * w**2)


def ning_inertance_data(f, b1: float, b2: float, dampers: Sequence[float]):
    """Fig. 2.18 twice: Ning's device as a network (:func:`ridecomfort.networks.ning_device`,
    :func:`ridecomfort.networks.equivalent_inertance`) and eq. 9 in closed form.

    Parameters
    ----------
    f : array_like
        Frequency [Hz].
    b1 : float
        Parallel inertance [kg].
    b2 : float
        Series inertance [kg].
    dampers : sequence of float
        Damping coefficients c of the series damper [N s/m].

    Returns
    -------
    network : {c: ndarray [kg]}; eq9 : {c: ndarray [kg]}; max_relative_difference : float [-]
    """
    f = np.asarray(f, dtype=float)
    omega = 2 * np.pi * f
    net = {c: networks.equivalent_inertance(networks.ning_device(b1, b2, c), omega)
           for c in dampers}
    eq9 = {c: equivalent_inertance(f, b1, b2, c) for c in dampers}
    diff = max(float(np.max(np.abs(net[c] - eq9[c]) / np.abs(eq9[c]))) for c in dampers)
    return net, eq9, diff


#: The isolator of Fig. 2.13 (eq. 8: zeta = 0.001, mu = b/m = 0.5) made dimensional for Smith's
#: layouts: m = 1 kg and k = m (2 pi f_n)^2 with f_n = LAYOUT_FN, so f [Hz] reads as Omega.
LAYOUT_ZETA = 0.001      # [-]
LAYOUT_MU = 0.5          # [-]
LAYOUT_FN = 1.0          # [Hz]
#: The layouts' extra springs as multiples of k (the thesis gives none): k1 = k, k2 = 2 k (so that
#: S6, S8 differ from S5, S7), k3 = 10 k.
LAYOUT_SPRINGS = {"k1": 1.0, "k2": 2.0, "k3": 10.0}


def layout_values(m: float = 1.0, zeta: float = LAYOUT_ZETA, mu: float = LAYOUT_MU,
                  fn: float = LAYOUT_FN, springs=None) -> dict:
    """The isolator's values for Smith's layouts and Ning's device (eq. 8's zeta and mu).

    k = m (2 pi fn)^2, c = 2 zeta sqrt(m k) (eq. 8's zeta), b = mu m; k1, k2, k3 = the
    multiples ``springs`` of k. Ning's device: b1 = b2 = b/2 (b1 + b2 = b, the locked inertance)
    and its damper c_n = b2 omega_n, the corner of eq. 9 at the natural frequency.

    Parameters
    ----------
    m : float
        Isolated mass [kg].
    zeta : float
        Damping ratio [-].
    mu : float
        Inertance-mass ratio b/m [-].
    fn : float
        Undamped natural frequency sqrt(k/m) / (2 pi) [Hz].
    springs : mapping of str to float, optional
        k1, k2, k3 as multiples of k [-] (default :data:`LAYOUT_SPRINGS`).
    """
    springs = LAYOUT_SPRINGS if springs is None else springs
    wn = 2 * np.pi * fn
    k = m * wn ** 2
    v = {"m": m, "k": k, "c": 2 * zeta * np.sqrt(m * k), "b": mu * m}
    v.update({name: factor * k for name, factor in springs.items()})
    v.update(b1=v["b"] / 2, b2=v["b"] / 2)
    v["c_n"] = v["b2"] * wn
    return v


def layout_networks(values: dict) -> dict:
    """Smith's layouts S1-S8 and Ning's device (beside the spring k and damper c) with numbers.

    Parameters
    ----------
    values : dict
        Of :func:`layout_values` (SI: N/m, N s/m, kg).
    """
    v = values
    out = {name: networks.smith_layout(name, **{p: v[p] for p in ("k", "c", "b", "k1", "k2",
                                                                  "k3")})
           for name in networks.SMITH_LAYOUTS}
    out["Ning"] = networks.Parallel(networks.Spring(v["k"]), networks.Damper(v["c"]),
                                    networks.ning_device(v["b1"], v["b2"], v["c_n"]))
    return out


def layout_transmissibility_data(values: dict | None = None, f=None):
    """|X/X0| of the isolator mass on each of Smith's layouts and on Ning's device.

    Parameters
    ----------
    values : dict, optional
        Of :func:`layout_values` (default: its defaults).
    f : array_like, optional
        Frequency [Hz] (default 0.1-10 f_n, 1500 log-spaced points; peaks are refined).

    Returns
    -------
    f : ndarray [Hz]; curves : {name: complex ndarray [-]}; values : dict
    """
    values = layout_values() if values is None else values
    fn = np.sqrt(values["k"] / values["m"]) / (2 * np.pi)
    f = np.geomspace(0.1 * fn, 10 * fn, 1500) if f is None else np.asarray(f, dtype=float)
    curves = {name: networks.transmissibility(net, values["m"], 2 * np.pi * f)
              for name, net in layout_networks(values).items()}
    return f, curves, values


def transmissibility_peak(network, m: float, f, magnitude) -> tuple[float, float]:
    """The highest peak of |X/X0|: each local maximum of ``magnitude`` on the grid ``f``
    refined between its neighbours (bounded scalar search), the highest kept.

    Parameters
    ----------
    network : str or network
        The network (:mod:`ridecomfort.networks`).
    m : float
        Isolated mass [kg].
    f : array_like
        Frequency grid [Hz] the magnitude was computed on.
    magnitude : array_like
        |X/X0| [-] on ``f``.

    Returns
    -------
    peak : float [dB]; frequency : float [Hz]
    """
    from scipy.optimize import minimize_scalar

    f = np.asarray(f, dtype=float)
    a = np.asarray(magnitude, dtype=float)
    inner = np.flatnonzero((a[1:-1] >= a[:-2]) & (a[1:-1] >= a[2:])) + 1
    best = (float(a[np.argmax(a)]), float(f[np.argmax(a)]))
    for i in inner:
        res = minimize_scalar(
            lambda lf: -abs(networks.transmissibility(network, m, 2 * np.pi * np.exp(lf))),
            bounds=(np.log(f[i - 1]), np.log(f[i + 1])), method="bounded",
            options={"xatol": 1e-10})
        if -res.fun > best[0]:
            best = (float(-res.fun), float(np.exp(res.x)))
    return 20 * np.log10(best[0]), best[1]


def high_frequency_asymptote(network, m: float, fn: float) -> tuple[int, float]:
    """The slope [dB/decade] and level of |X/X0| as omega -> infinity.

    Z(j omega) ~ a omega^q at high frequency (q = 0 spring-like, 1 damper-like, 2
    inerter-like), read from Z at 10^6 and 10^7 f_n: then |X/X0| -> a/(a + m), flat, for q = 2,
    and |X/X0| ~ (a/m) omega^(q-2), a slope of 20 (q - 2) dB/decade, otherwise.

    Parameters
    ----------
    network : str or network
        The network (:mod:`ridecomfort.networks`).
    m : float
        Isolated mass [kg].
    fn : float
        Natural frequency [Hz] the decades are counted from.

    Returns
    -------
    slope : int [dB/decade]; level : float, the flat level [dB] for slope 0 (else nan)
    """
    w = 2 * np.pi * fn * np.array([1e6, 1e7])
    z = np.abs(networks.dynamic_stiffness(network, 1j * w))
    q = float(np.log10(z[1] / z[0]))
    if abs(q - round(q)) > 1e-3:
        raise ValueError(f"{network}: no power-law asymptote (Z ~ omega^{q:.4f})")
    q = int(round(q))
    if q >= 2:
        a = z[1] / w[1] ** 2
        return 0, float(20 * np.log10(a / (a + m)))
    return 20 * (q - 2), float("nan")


def layout_table_rows(f, curves: dict, values: dict) -> list[tuple]:
    """Per layout: (name, description, peak [dB], its frequency [Hz], slope [dB/decade], flat
    level [dB] or nan) for the table beside the layouts' transmissibility figure.

    Parameters
    ----------
    f : array_like
        Frequency grid [Hz] of ``curves``.
    curves : dict
        Of :func:`layout_transmissibility_data`: name to complex X/X0 [-].
    values : dict
        Of :func:`layout_values` (SI).
    """
    nets = layout_networks(values)
    fn = np.sqrt(values["k"] / values["m"]) / (2 * np.pi)
    rows = []
    for name, t in curves.items():
        desc = (networks.SMITH_LAYOUTS[name][1] if name in networks.SMITH_LAYOUTS
                else "Ning's device beside k and c")
        peak, fp = transmissibility_peak(nets[name], values["m"], f, np.abs(t))
        slope, level = high_frequency_asymptote(nets[name], values["m"], fn)
        rows.append((name, desc, peak, fp, slope, level))
    return rows


def layout_eq8_difference(f, curves: dict, values: dict) -> float:
    """Largest relative difference [-] between the S3 curve (network model) and eq. 8 with the
    same zeta and mu (the parallel inerter of Fig. 2.13).

    Parameters
    ----------
    f : array_like
        Frequency grid [Hz] of ``curves``.
    curves : dict
        Of :func:`layout_transmissibility_data`.
    values : dict
        Of :func:`layout_values` (SI).
    """
    m, k = values["m"], values["k"]
    omega_ratio = 2 * np.pi * np.asarray(f, dtype=float) / np.sqrt(k / m)
    eq8 = isolator_transmissibility(omega_ratio, values["c"] / (2 * np.sqrt(m * k)),
                                    values["b"] / m)
    return float(np.max(np.abs(curves["S3"] - eq8) / np.abs(eq8)))


def profile_psd_data(profile, road: Road):
    """Welch PSD estimate of a synthesized profile and its ISO 8608 target (Fig. 3.2).

    Parameters
    ----------
    profile : RoadProfile
        A synthesized profile.
    road : Road
        Its ISO 8608 target.

    Returns
    -------
    n : ndarray [cycles/m] within 0.01-10 cycles/m; estimate : ndarray [m^3];
    target : ndarray [m^3]
    """
    est = iso8608.estimate_spatial_psd(profile)
    n, p = np.asarray(est.n), np.asarray(est.psd)
    keep = (n >= iso8608.SPATIAL_BAND[0]) & (n <= iso8608.SPATIAL_BAND[1])
    return n[keep], p[keep], road.spatial_psd(n[keep])


def pair_rows(result: StudyResult) -> dict:
    """The four configurations of the PSD and time-history figures.

    Lowest pair = (min w_n, min zeta), highest = (max w_n, max zeta), each at b = 0 and at the
    case's maximum inertance. Returns {(pair, with_inerter): grid row}.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    """
    g = result.grid
    bmax = g["b"].max()
    out = {}
    for pair, w, z in (("lowest", g.w_n.min(), g.zeta.min()), ("highest", g.w_n.max(), g.zeta.max())):
        for inerter, b in ((False, 0.0), (True, bmax)):
            sel = g[np.isclose(g.w_n, w) & np.isclose(g.zeta, z) & np.isclose(g.b, b)]
            out[(pair, inerter)] = sel.iloc[0]
    return out


def configuration_model(result: StudyResult, w_n: float, zeta: float, b: float,
                        axle_positions="thesis"):
    """The vehicle of one grid point of a case (same suspension formulas as the study).

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    w_n : float
        Natural frequency [Hz].
    zeta : float
        Damping ratio [-].
    b : float
        Inertance [kg].
    axle_positions : {"thesis", "geometric"}
        Road-input positions, as in :func:`ridecomfort.vehicles.tractor_semitrailer`.
    """
    single = dataclasses.replace(result.case, w_n=(float(w_n),), zeta=(float(zeta),),
                                 inertance=(float(b),))
    _, values = case_parameters(single, default_parameters())
    values = {k: float(np.ravel(v)[0]) for k, v in values.items()}
    return tractor_semitrailer(default_parameters(**values), axle_positions=axle_positions,
                               gravity=result.gravity)


def pair_spectra(result: StudyResult, f=None) -> dict:
    """Response PSDs of the four configurations of :func:`pair_rows`.

    Returns {(pair, with_inerter): (row, Spectra)}; PSDs in (m/s^2)^2/Hz for the weighted
    accelerations and m^2/Hz for the deflections.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    f : array_like, optional
        Frequencies [Hz] (default: 2500 log-spaced over the bands).
    """
    if f is None:
        lo, hi = iso8608.temporal_band(result.speed)
        f = np.geomspace(min(lo, 0.1), max(hi, 100.0), 2500)
    out = {}
    for key, row in pair_rows(result).items():
        model = configuration_model(result, row.w_n, row.zeta, row.b)
        out[key] = (row, response_spectra(model, result.speed, result.road, f))
    return out


def axle_position_table(speed: float = THESIS_SPEED, road: Road | None = None) -> pd.DataFrame:
    """Base-vehicle metrics with the thesis code's ``wl`` and with the geometric positions.

    Returns a DataFrame: metric, unit, thesis (wl), geometric, difference, relative [%].

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s].
    road : Road, optional
        Defaults to ISO 8608 class A.
    """
    import pandas as pd
    road = road if road is not None else Road.iso(THESIS_ROAD_CLASS)
    ev = {k: evaluate(tractor_semitrailer(axle_positions=k), speed, road).metrics
          for k in ("thesis", "geometric")}
    rows = []
    for m in METRICS:
        scale, unit = (1000.0, "mm") if "deflection" in m else (1.0, "m/s^2")
        a, b = ev["thesis"][m] * scale, ev["geometric"][m] * scale
        rows.append(dict(metric=m, unit=unit, thesis_wl=a, geometric=b, difference=b - a,
                         relative_pct=100 * (b / a - 1)))
    return pd.DataFrame(rows)


def j_columns(result: StudyResult, axis: str | None = None) -> tuple:
    """(J1 column, J2 column, best row) of a case's J map (Figs. 4.2, ..., 4.36, 4.37).

    Cab cases: J1, J2 of the combined acceleration and cab deflection, best = minimum J. Seat
    case: ``axis`` "x" (fore-aft) or "z" (vertical), each direction with its own best J.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    axis : {"x", "z"} or None
        Case 4's direction; None for the cab cases.
    """
    if axis is None:
        return "J1", "J2", result.best
    g = result.grid
    return f"J1_{axis}", f"J2_{axis}", g.loc[g[f"J_{axis}"].idxmin()]


def j_squared(grid: pd.DataFrame, suffix: str = "") -> pd.DataFrame:
    """J1, J2, J as the text's eq. 66-67 write them (squares) from a ratio-form grid.

    Parameters
    ----------
    grid : pandas.DataFrame
        A ratio-form grid (columns J1, J2 [-] and their per-axis forms).
    suffix : str
        Column suffix, e.g. ``"_z"`` for case 4's vertical indices.
    """
    import pandas as pd
    j1, j2 = grid[f"J1{suffix}"] ** 2, grid[f"J2{suffix}"] ** 2
    return pd.DataFrame({"J1": j1, "J2": j2, "J": np.hypot(j1, j2)}, index=grid.index)


def j_form_table(results: Sequence[StudyResult]) -> pd.DataFrame:
    """Best pair per case (and direction for case 4) with J as ratios and as squares.

    ``results`` must be ratio-form studies (the default of :func:`run_case`).

    Parameters
    ----------
    results : sequence of StudyResult
        Ratio-form studies.
    """
    import pandas as pd
    rows = []
    for r in results:
        g = r.grid
        directions = [("x", "_x"), ("z", "_z")] if r.case.site == "seat" else [("", "")]
        words = {"x": "seat fore-aft (x)", "z": "seat vertical (z)", "": "combined seat / cab"}
        for direction, suffix in directions:
            ratio = g.loc[g[f"J{suffix}"].idxmin()]
            sq = j_squared(g, suffix)
            best_sq = g.loc[sq["J"].idxmin()]
            stated = THESIS_BEST.get((r.case.name, direction))
            rows.append(dict(case=r.case.name, direction=words[direction],
                             thesis=_stated_text(stated),
                             matches_thesis=_matches(ratio, stated),
                             ratio=_pair_text(ratio), ratio_J=float(ratio[f"J{suffix}"]),
                             squared=_pair_text(best_sq),
                             squared_J=float(sq["J"].loc[best_sq.name]),
                             same=bool(ratio.name == best_sq.name)))
    return pd.DataFrame(rows)


_DIRECTION_WORDS = {"x": "fore-aft", "z": "vertical", "": "combined"}


def best_pairs(result: StudyResult) -> dict:
    """The best (minimum J) grid point of a case, per direction: {"": (row, J)} for the cab cases,
    {"x": (row, J_x), "z": (row, J_z)} for the seat case (fore-aft and vertical, as the thesis's
    section 4.4 selects them).

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    """
    g = result.grid
    directions = ("x", "z") if result.case.site == "seat" else ("",)
    out = {}
    for d in directions:
        col = f"J_{d}" if d else "J"
        row = g.loc[g[col].idxmin()]
        out[d] = (row, float(row[col]))
    return out


def case4_best_text(result: StudyResult) -> str:
    """The case-4 best pairs of our grid against the ones the thesis's text names.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`~ridecomfort.thesis.cases.run_case`.
    """
    parts = []
    for d, (row, j) in best_pairs(result).items():
        stated = THESIS_BEST.get((result.case.name, d))
        verdict = ("the pair the thesis names" if _matches(row, stated)
                   else f"the thesis names {_stated_text(stated)}")
        parts.append(f"{_DIRECTION_WORDS[d]} (minimum J_{d} = {j:.4f}): {_pair_text(row)}, "
                     f"{verdict}")
    return ("Case 4 has no single best pair: the thesis (section 4.4) selects one per direction, "
            "from J_x (seat fore-aft acceleration and deflection) and J_z (seat vertical). From our "
            "grid: " + "; ".join(parts) + ". The thesis's text does not state the inertance of its "
            "pairs.")


def _stated_text(stated) -> str:
    if stated is None:
        return ""
    w, z, b = stated
    return f"w_n = {w:g} Hz, zeta = {z:g}, " + ("b not stated" if b is None else f"b = {b:g} kg")


def _matches(row, stated) -> bool | None:
    """Whether a grid row is the pair the thesis names (None if it names none)."""
    if stated is None:
        return None
    w, z, b = stated
    return bool(np.isclose(row.w_n, w) and np.isclose(row.zeta, z)
                and (b is None or np.isclose(row.b, b)))


def _pair_text(row) -> str:
    return f"w_n = {row.w_n:g} Hz, zeta = {row.zeta:g}, b = {row.b:g} kg"


def parameter_table(params=None) -> pd.DataFrame:
    """Every vehicle parameter as used (Tables 3.1-3.3): symbol, value, unit, kind, description,
    and the printed value where it differs.

    Parameters
    ----------
    params : ParameterSet, optional
        The truck's parameters (default: the thesis's).
    """
    import pandas as pd
    params = params if params is not None else default_parameters()
    rows = []
    for name, spec in params.specs.items():
        rows.append(dict(symbol=name, value=params[name], unit=spec.unit, kind=spec.kind,
                         description=spec.description, thesis_printed=THESIS_PRINTED.get(name, "")))
    return pd.DataFrame(rows)


def parameters_sha256(params=None) -> str:
    """SHA-256 of the parameter values, as sorted ``name=repr(value)`` lines (a run's identity).

    Parameters
    ----------
    params : ParameterSet, optional
        The truck's parameters (default: the thesis's).
    """
    params = params if params is not None else default_parameters()
    text = "\n".join(f"{k}={float(params[k])!r}" for k in sorted(params))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def machine_description() -> str:
    """Python, OS and CPU count of this machine (for the run metadata)."""
    return (f"{platform.python_implementation()} {platform.python_version()} on "
            f"{platform.system()} {platform.release()} ({platform.machine()}), "
            f"{os.cpu_count()} CPUs")
