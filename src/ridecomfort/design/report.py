"""What an optimisation writes: its designs (NetCDF and CSV), a Pareto plot and a summary.

Written into a directory by :func:`write_outputs`: ``designs.nc`` and ``designs.csv`` (one row
per design of the front, or the best alone: its parameters and each metric combined over the
conditions, SI units in the attributes and the CSV header), ``pareto.png`` (the first two
objectives of the front, with the best marked; for one objective the best design's metric per
condition), ``summary.md`` (the problem, the search, the best design) and ``result.json``.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ..errors import RideComfortError
from ..outputs import figure_png, write_files_atomic
from .search import OptimizeResult
from .spec import OptimizeSpec

__all__ = ["result_json", "designs_dataset", "write_outputs", "summary_text", "pareto_figure"]


def result_json(spec: OptimizeSpec, result: OptimizeResult, units: dict) -> dict:
    """The result as plain data (what ``--json`` prints) [SI].

    Parameters
    ----------
    spec : OptimizeSpec
        The problem.
    result : OptimizeResult
        What the search found.
    units : dict of str to str
        Each metric's unit.
    """
    return {"best": result.best, "front": result.front, "evaluations": result.evaluations,
            "feasible": result.feasible, "method": result.method, "message": result.message,
            "objectives": {m: (s if e is None else {s: e.text}) for m, s, e in spec.objectives},
            "constraints": {c.metric: {k: v for k, v in (("min", c.lo), ("max", c.hi))
                                       if np.isfinite(v)} for c in spec.constraints},
            "conditions": [{"speed_kmh": v, "road_class": r} for v, r in spec.conditions],
            "combine": "worst" if spec.weights is None else {"weights": spec.weights.tolist()},
            "variables": {d.name: {"min": d.bounds[0], "max": d.bounds[1], "log": d.log,
                                   "unit": d.unit} for d in spec.sweep.dimensions},
            "fixed": dict(spec.sweep.fixed), "seed": spec.seed,
            "vehicle": spec.sweep.vehicle.name, "units": units}


def designs_dataset(spec: OptimizeSpec, result: OptimizeResult, units: dict):
    """The front's designs as an :class:`xarray.Dataset` over ``design`` [SI].

    Parameters
    ----------
    spec : OptimizeSpec
        The problem.
    result : OptimizeResult
        What the search found.
    units : dict of str to str
        Each metric's unit.
    """
    import xarray as xr

    front = result.front
    data = {}
    for d in spec.sweep.dimensions:
        data[d.name] = ("design", [f["parameters"][d.name] for f in front], {"units": d.unit})
    for k in front[0]["metrics"]:
        data[k] = ("design", [f["metrics"][k] for f in front],
                   {"units": units.get(k, ""), "description": "combined over the conditions"})
    data["violation"] = ("design", [f["violation"] for f in front], {"units": "1"})
    return xr.Dataset(data, coords={"design": np.arange(len(front))},
                      attrs={"vehicle": spec.sweep.vehicle.name, "method": result.method,
                             "feasible": int(result.feasible), "seed": spec.seed,
                             "evaluations": result.evaluations, "spec": spec.source,
                             "software": "ridecomfort"})


def summary_text(spec: OptimizeSpec, result: OptimizeResult, units: dict) -> str:
    """A short Markdown account of the problem, the search and the best design.

    Parameters
    ----------
    spec : OptimizeSpec
        The problem.
    result : OptimizeResult
        What the search found.
    units : dict of str to str
        Each metric's unit.
    """
    lines = [f"# ridecomfort optimize: {spec.sweep.title or spec.sweep.vehicle.name}", "",
             f"Vehicle {spec.sweep.vehicle.name}; conditions "
             + ", ".join(f"{v:g} km/h class {r}" for v, r in spec.conditions)
             + f" ({'worst condition' if spec.weights is None else 'weighted'}).", "",
             "Objectives: " + ", ".join(f"{s} {m}" + (f" = {e.text}" if e is not None else "")
                                        for m, s, e in spec.objectives) + ".",
             "Constraints: " + (", ".join(
                 f"{c.metric} " + " and ".join(f"{op} {v:g} {units.get(c.metric, '')}"
                                               for op, v in ((">=", c.lo), ("<=", c.hi))
                                               if np.isfinite(v))
                 for c in spec.constraints) or "none") + ".", "",
             f"Search: {result.method}; {result.evaluations} designs evaluated; "
             f"{result.message}.", "",
             f"## {'Best' if result.feasible else 'Least violating (infeasible)'} design", "",
             "| parameter | value |", "|---|---:|"]
    dims = {d.name: d.unit for d in spec.sweep.dimensions}
    lines += [f"| {k} [{dims[k]}] | {v:.6g} |" for k, v in result.best["parameters"].items()]
    lines += ["", "| metric | value |", "|---|---:|"]
    lines += [f"| {k} [{units.get(k, '')}] | {v:.6g} |" for k, v in result.best["metrics"].items()]
    if len(result.front) > 1:
        lines += ["", f"The front has {len(result.front)} non-dominated designs "
                      "(designs.csv, pareto.png)."]
    return "\n".join(lines) + "\n"


def pareto_figure(spec: OptimizeSpec, result: OptimizeResult, units: dict):
    """The front in its first two objectives (best marked), or for one objective the best
    design's objective per condition.

    Parameters
    ----------
    spec : OptimizeSpec
        The problem.
    result : OptimizeResult
        What the search found.
    units : dict of str to str
        Each metric's unit.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.4), layout="constrained")
    ax = fig.add_subplot()
    names = [m for m, _, _ in spec.objectives]
    if len(names) >= 2:
        a, b = names[:2]
        xs = [f["metrics"][a] for f in result.front]
        ys = [f["metrics"][b] for f in result.front]
        ax.plot(xs, ys, "o-", markersize=4, label=f"front ({len(xs)} designs)")
        ax.plot([result.best["metrics"][a]], [result.best["metrics"][b]], "s", color="C3",
                label="best in the first objective")
        ax.set_xlabel(f"{a} [{units.get(a, '')}]")
        ax.set_ylabel(f"{b} [{units.get(b, '')}]")
        ax.set_title("Pareto front (combined over the conditions)")
        ax.legend()
    else:
        a = names[0]
        labels = [f"{v:g} km/h {r}" for v, r in spec.conditions]
        ax.bar(labels, result.best["by_condition"][a], color="C0")
        ax.set_ylabel(f"{a} [{units.get(a, '')}]")
        ax.set_title("Best design per condition")
    ax.grid(True, alpha=0.3)
    return fig


def write_outputs(directory, spec: OptimizeSpec, result: OptimizeResult, units: dict) -> list:
    """Write designs.nc, designs.csv, pareto.png, summary.md and result.json into
    ``directory`` (created if missing; all or none, :func:`~ridecomfort.outputs.
    write_files_atomic`); returns the paths.

    Parameters
    ----------
    directory : str or Path
        Where to write.
    spec : OptimizeSpec
        The problem.
    result : OptimizeResult
        What the search found.
    units : dict of str to str
        Each metric's unit.
    """
    out = Path(directory)
    ds = designs_dataset(spec, result, units)
    frame = ds.to_dataframe()
    frame.columns = [f"{c} [{ds[c].attrs.get('units', '')}]" for c in frame.columns]
    files = {out / "designs.nc": ds.to_netcdf(),
             out / "designs.csv": frame.to_csv(),
             out / "pareto.png": figure_png(pareto_figure(spec, result, units)),
             out / "summary.md": summary_text(spec, result, units),
             out / "result.json": json.dumps(result_json(spec, result, units), indent=2) + "\n"}
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RideComfortError(f"cannot create {out}: {exc.strerror or exc}") from None
    write_files_atomic(files)
    return list(files)
