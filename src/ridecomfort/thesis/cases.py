"""The thesis's parametric studies: cases 1-4, the J1/J2/J indices and the best pair.

Cases 1-3 (thesis section 3.4, Table 3.7): cab vertical suspension at natural frequency
w_n in {0.8, 1.2, 1.6} Hz and damping ratio zeta in {0.2, 0.4, 0.8}, with
k_cfz = k_crz = m_c (2 pi w_n)^2 / 2 and c_cfz = c_crz = zeta sqrt((k_cfz + k_crz) m_c)
(eq. 64-65 split equally between front and rear, as the thesis code does); inertance 0-300 kg in
20 kg steps at the cab front (case 1), rear (case 2) or both (case 3); b_cfx = 0; 90 km/h.

Case 4: seat suspensions with the same natural frequency and damping ratio fore-aft and vertical,
k_sx = k_sz = m_s (2 pi w_n)^2, c = 2 zeta sqrt(k m_s), b_sx = b_sz = b in 0-30 kg,
w_n in {1.2, 1.4, 1.6} Hz, zeta in {0.2, 0.3, 0.4}. The thesis states no seat inertance step; any
step gives the same end points, 2 kg is used here.

J1 = a / a0 and J2 = d / d0 as the thesis code computes them (ratios; the text's eq. 66-67 writes
squares, available as ``j_form="squared"``), J = sqrt(J1^2 + J2^2) (eq. 68), with a0, d0 from the
base vehicle. Cases 1-3 use the combined seat acceleration and the cab deflection; case 4 uses the
vertical direction for J1, J2, J (Fig. 4.37) and also reports the fore-aft ones (Fig. 4.36).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from importlib import resources
from typing import TYPE_CHECKING

import numpy as np

from .. import iso8608
from ..frequency import evaluate
from ..iso8608 import Road
from ..suspension import cab_suspension, seat_suspension
from ..vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

if TYPE_CHECKING:                    # pandas loads on first use (~0.2 s on every CLI call)
    import pandas as pd

__all__ = [
    "METRICS", "THESIS_SPEED", "THESIS_SPEED_KMH", "THESIS_ROAD_CLASS", "Case", "CASES", "random_suspensions", "case_parameters",
    "StudyResult", "run_case", "GRID_UNITS", "grid_csv", "published_tables", "compare_with_thesis",
]

METRICS = ("seat_fore_aft_wrms", "seat_vertical_wrms", "seat_combined_wrms", "cab_deflection_rms",
           "seat_fore_aft_deflection_rms", "seat_vertical_deflection_rms")

#: The thesis's operating point (section 3.4), at which Tables 4.1-4.4 are printed: 90 km/h
#: on an ISO 8608 class A road.
THESIS_SPEED_KMH = 90.0
THESIS_SPEED = THESIS_SPEED_KMH / 3.6  # [m/s]
THESIS_ROAD_CLASS = "A"


@dataclass(frozen=True)
class Case:
    """One thesis case: which suspension is tuned and where the inertance goes.

    Attributes
    ----------
    name : str
        ``"case1"`` ... ``"case4"``.
    title : str
        The thesis's title of the case.
    table : str
        Its table number, e.g. ``"4.1"``.
    site : {"cab", "seat"}
        Which suspension is tuned.
    inerters : tuple of str
        Parameter names set to the inertance b.
    w_n : tuple of float
        Natural frequencies [Hz].
    zeta : tuple of float
        Damping ratios [-].
    inertance : tuple of float
        Inertances b [kg].
    """

    name: str
    title: str
    table: str
    site: str                 # "cab" or "seat"
    inerters: tuple           # parameter names set to b
    w_n: tuple                # [Hz]
    zeta: tuple               # [-]
    inertance: tuple          # [kg]


CASES = {
    "case1": Case("case1", "Inerter at front cab suspension", "4.1", "cab", ("b_cfz",),
                  (0.8, 1.2, 1.6), (0.2, 0.4, 0.8), tuple(range(0, 301, 20))),
    "case2": Case("case2", "Inerter at rear cab suspension", "4.2", "cab", ("b_crz",),
                  (0.8, 1.2, 1.6), (0.2, 0.4, 0.8), tuple(range(0, 301, 20))),
    "case3": Case("case3", "Inerters at front and rear cab suspension", "4.3", "cab",
                  ("b_cfz", "b_crz"), (0.8, 1.2, 1.6), (0.2, 0.4, 0.8), tuple(range(0, 301, 20))),
    "case4": Case("case4", "Inerters at seat fore-aft and vertical suspensions", "4.4", "seat",
                  ("b_sx", "b_sz"), (1.2, 1.4, 1.6), (0.2, 0.3, 0.4), tuple(range(0, 31, 2))),
}


def random_suspensions(n: int, seed: int, base=None) -> dict:
    """n random cab and seat suspensions in plausible ranges, as thesis parameter arrays.

    Cab front and rear mounts: w_n 0.8-2 Hz, zeta 0.1-0.8 (eq. 64-65 with m_c), b 0-300 kg;
    seat fore-aft and vertical: w_n 1-2.5 Hz, zeta 0.1-0.5 (with m_s), b 0-30 kg; each drawn
    uniformly and independently (numpy's default generator with ``seed``). For benchmarks,
    tests and Monte Carlo studies; ``default_parameters(**random_suspensions(...))`` is the batch.

    Parameters
    ----------
    n : int
        Number of configurations.
    seed : int
        Seed of numpy's default generator.
    base : ParameterSet, optional
        The base vehicle's parameters (default: the thesis's).
    """
    rng = np.random.default_rng(seed)
    base = base if base is not None else default_parameters()
    kcf, ccf = cab_suspension(rng.uniform(0.8, 2.0, n), rng.uniform(0.1, 0.8, n), base["m_c"])
    kcr, ccr = cab_suspension(rng.uniform(0.8, 2.0, n), rng.uniform(0.1, 0.8, n), base["m_c"])
    ksx, csx = seat_suspension(rng.uniform(1.0, 2.5, n), rng.uniform(0.1, 0.5, n), base["m_s"])
    ksz, csz = seat_suspension(rng.uniform(1.0, 2.5, n), rng.uniform(0.1, 0.5, n), base["m_s"])
    return dict(k_cfz=kcf, c_cfz=ccf, k_crz=kcr, c_crz=ccr, k_sx=ksx, c_sx=csx, k_sz=ksz, c_sz=csz,
                b_cfz=rng.uniform(0, 300, n), b_crz=rng.uniform(0, 300, n),
                b_sx=rng.uniform(0, 30, n), b_sz=rng.uniform(0, 30, n))


def case_parameters(case: Case, base=None) -> tuple[pd.DataFrame, dict]:
    """The grid (w_n, zeta, b) of a case and the parameter arrays that realise it.

    Parameters
    ----------
    case : Case
        The case.
    base : ParameterSet, optional
        The base vehicle's parameters (default: the thesis's).
    """
    base = base if base is not None else default_parameters()
    W, Z, B = np.meshgrid(case.w_n, case.zeta, case.inertance, indexing="ij")
    import pandas as pd

    grid = pd.DataFrame({"w_n": W.ravel(), "zeta": Z.ravel(), "b": B.ravel().astype(float)})
    values = {}
    if case.site == "cab":
        k, c = cab_suspension(grid.w_n.values, grid.zeta.values, base["m_c"])
        values.update(k_cfz=k, k_crz=k, c_cfz=c, c_crz=c, b_cfx=0.0)
    else:
        k, c = seat_suspension(grid.w_n.values, grid.zeta.values, base["m_s"])
        values.update(k_sx=k, k_sz=k, c_sx=c, c_sz=c)
    for name in case.inerters:
        values[name] = grid.b.values
    return grid, values


@dataclass(frozen=True)
class StudyResult:
    """A case's grid with metrics and J indices, the base-vehicle metrics and the best row.

    Attributes
    ----------
    case : Case
        The case.
    grid : pandas.DataFrame
        One row per configuration: w_n [Hz], zeta [-], b [kg], the metrics [SI], J1, J2, J [-].
    base : dict of str to float
        The base vehicle's metrics [SI].
    speed : float
        Vehicle speed [m/s]; the thesis uses 90 km/h.
    road : Road
        The road.
    j_form : {"ratio", "squared"}
        How J1, J2 were formed.
    gravity : float
        [m/s^2]; > 0: with gravity's geometric stiffness.
    """

    case: Case
    grid: pd.DataFrame
    base: dict
    speed: float
    road: Road
    j_form: str
    gravity: float = 0.0          # [m/s^2]; > 0: with gravity's geometric stiffness

    @property
    def best(self) -> pd.Series:
        """The grid point of minimum J (thesis: the best-performing suspension)."""
        return self.grid.loc[self.grid["J"].idxmin()]


def _j(value, ref, form):
    r = np.asarray(value) / ref
    return r**2 if form == "squared" else r


def run_case(name: str, *, speed: float = THESIS_SPEED, road: Road | None = None,
             j_form: str = "ratio", axle_positions="thesis", base=None,
             gravity: float = 0.0) -> StudyResult:
    """Compute one thesis case on its full grid (vectorised over configurations).

    Parameters
    ----------
    name : "case1" ... "case4"
    speed : float
        Vehicle speed [m/s]; the thesis uses 90 km/h.
    road : Road
        Defaults to ISO 8608 class A (Gd(n0) = 16e-6 m^3, w = 2).
    j_form : "ratio" (thesis code) or "squared" (thesis text, eq. 66-67)
    gravity : float
        [m/s^2]; > 0 adds gravity's geometric stiffness (:mod:`ridecomfort.gravity`) to the base
        vehicle and every configuration (J is then relative to the base vehicle with gravity).
    axle_positions : {"thesis", "geometric"} or sequence of float
        Road-input positions, as in :func:`ridecomfort.vehicles.tractor_semitrailer` [m].
    base : ParameterSet, optional
        The base vehicle's parameters (default: the thesis's).
    """
    if name not in CASES:
        raise KeyError(f"unknown case {name!r}; use one of {', '.join(CASES)}")
    if j_form not in ("ratio", "squared"):
        raise ValueError("j_form must be 'ratio' or 'squared'")
    case = CASES[name]
    road = road if road is not None else Road.iso(THESIS_ROAD_CLASS)
    speed = iso8608.check_speed(speed)
    base = base if base is not None else default_parameters()
    vehicle = dict(axle_positions=axle_positions, gravity=gravity)
    # the thesis's metrics only: the engine's work grows with the outputs the metrics need
    base_eval = evaluate(tractor_semitrailer(base, **vehicle).with_metrics(METRICS), speed, road)
    base_metrics = {k: base_eval.metrics[k] for k in METRICS}
    grid, values = case_parameters(case, base)
    model = tractor_semitrailer(base.with_values(**values), **vehicle).with_metrics(METRICS)
    # the case varies a few struts of one vehicle: a rank-r update of its receptances
    ev = evaluate(model, speed, road, engine="update")
    for k in METRICS:
        grid[k] = ev.metrics[k]
    grid["quadrature_error"] = np.max([ev.quadrature_error[k] for k in METRICS])
    if case.site == "cab":
        grid["J1"] = _j(grid.seat_combined_wrms, base_metrics["seat_combined_wrms"], j_form)
        grid["J2"] = _j(grid.cab_deflection_rms, base_metrics["cab_deflection_rms"], j_form)
    else:
        for axis, a, d in (("x", "seat_fore_aft_wrms", "seat_fore_aft_deflection_rms"),
                           ("z", "seat_vertical_wrms", "seat_vertical_deflection_rms")):
            grid[f"J1_{axis}"] = _j(grid[a], base_metrics[a], j_form)
            grid[f"J2_{axis}"] = _j(grid[d], base_metrics[d], j_form)
            grid[f"J_{axis}"] = np.hypot(grid[f"J1_{axis}"], grid[f"J2_{axis}"])
        grid["J1"], grid["J2"] = grid["J1_z"], grid["J2_z"]
    grid["J"] = np.hypot(grid.J1, grid.J2)
    cols = ["w_n", "zeta", "b", *METRICS, "J1", "J2", "J"]
    grid = grid[cols + [c for c in grid.columns if c not in cols]]
    return StudyResult(case, grid, base_metrics, speed, road, j_form, gravity)


#: Units of the grid's columns [SI] for files (the in-memory grid keeps the bare names).
GRID_UNITS = {"w_n": "Hz", "zeta": "1", "b": "kg",
              "seat_fore_aft_wrms": "m/s^2", "seat_vertical_wrms": "m/s^2",
              "seat_combined_wrms": "m/s^2", "cab_deflection_rms": "m",
              "seat_fore_aft_deflection_rms": "m", "seat_vertical_deflection_rms": "m",
              "quadrature_error": "1"}


def grid_csv(result: StudyResult) -> str:
    """A case's grid as CSV text, headers ``name [unit]`` (``w_n [Hz]``, ``b [kg]``,
    ``seat_combined_wrms [m/s^2]``, ``J [-]``: :func:`ridecomfort.outputs.csv_header`).

    J1, J2, J and their per-axis forms are ratios [-]; every column of the grid has a unit.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`run_case`.
    """
    from ..outputs import csv_header

    def unit(name):
        if name in GRID_UNITS:
            return GRID_UNITS[name]
        if name.split("_")[0] in ("J", "J1", "J2"):
            return "1"
        raise KeyError(f"no unit for grid column {name!r}")

    frame = result.grid.rename(columns={c: csv_header(c, unit(c)) for c in result.grid.columns})
    return frame.to_csv(index=False, float_format="%.10g", lineterminator="\n")


# ------------------------------------------------------------------ thesis tables
def published_tables() -> pd.DataFrame:
    """The printed values of Tables 4.1-4.4 (from ``data/thesis_tables.csv``), as text and number."""
    path = resources.files("ridecomfort.thesis.data").joinpath("thesis_tables.csv")
    with path.open(encoding="utf-8") as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    import pandas as pd

    df = pd.DataFrame(rows[1:], columns=rows[0])
    df["w_n"] = df.w_n.astype(float)
    df["zeta"] = df.zeta.astype(float)
    df["value"] = df.printed.astype(float)
    df["decimals"] = df.printed.map(_decimals)
    return df


def _decimals(text: str) -> int:
    text = text.strip().lstrip("-")
    return len(text.split(".")[1]) if "." in text else 0


def compare_with_thesis(result: StudyResult) -> pd.DataFrame:
    """Our value next to each printed one of the case's thesis table.

    Columns: w_n, zeta, metric, column ("b=0", "b=<max>", "relative_change"), unit, printed,
    ours (in the printed unit: mm for deflections, % for changes), difference (ours - printed)
    and ``agrees``: for values, ours rounds to the printed digits (|diff| <= half a unit of the
    last printed digit); for relative changes, within one percentage point.

    Parameters
    ----------
    result : StudyResult
        A case computed by :func:`run_case`.
    """
    pub = published_tables()
    pub = pub[pub["case"] == result.case.name]
    g = result.grid
    bmax = max(result.case.inertance)
    out = []
    for row in pub.itertuples():
        sel = g[np.isclose(g.w_n, row.w_n) & np.isclose(g.zeta, row.zeta)]
        scale = 1000.0 if row.unit == "mm" else 1.0
        v0 = float(sel[sel.b == 0][row.metric].iloc[0]) * scale
        v1 = float(sel[sel.b == bmax][row.metric].iloc[0]) * scale
        if row.column == "relative_change":
            ours = 100.0 * (v1 / v0 - 1.0)
            tol = 1.0
        else:
            ours = v0 if row.column == "b=0" else v1
            tol = 0.5 * 10.0 ** (-row.decimals) * (1 + 1e-9)
        diff = ours - row.value
        out.append(dict(w_n=row.w_n, zeta=row.zeta, metric=row.metric, column=row.column,
                        unit=row.unit, printed=row.printed, ours=ours, difference=diff,
                        agrees=bool(abs(diff) <= tol)))
    import pandas as pd

    return pd.DataFrame(out)
