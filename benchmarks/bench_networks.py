"""Benchmark: a batch with Smith's layouts S4-S8 at the truck's seat against the parallel inerter.

    python benchmarks/bench_networks.py [--n 400] [--rounds 5] [--json]

On the same N random seat suspensions (k_sz, c_sz, b_sz drawn in plausible ranges) of the
thesis's truck at 90 km/h on class A, in one run, it times ``frequency.evaluate`` of the whole
batch (assembly, validation and checked integration included) with the seat's vertical element

* as the thesis has it: a parallel spring, damper and inerter (S3, an ordinary strut), and
* as each of Smith's layouts S4-S8 (:func:`ridecomfort.networks.smith_layout`: internal nodes
  with or without inertance, so second-order, velocity-only and first-order states), with the
  centring and series springs k1 = 15 kN/m, k2 = 8 kN/m, k3 = 40 kN/m,

through the ``"modal"`` engine (the general one) and the ``"update"`` engine (what sweeps use),
on one core. Rounds are interleaved so machine load hits every layout alike; a rate is N / the
median time of a round. The ratio to the parallel inerter's rate of the same engine is the
figure of merit (issue 14: >= 0.5). End to end it includes the work a layout's response
itself asks for: a sharper resonance needs a finer frequency grid to meet the tolerance, which
no engine can avoid; with every configuration on the first grid (tol = 1) the work per
configuration is the same and the ratio is the engine's. Each layout's batch is also checked: its first
configuration's metrics equal a single evaluation of it (1e-9), so the batch path is what is
timed. This is a plain script, not a unit test.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time

import numpy as np

from ridecomfort import modification, networks
from ridecomfort.frequency import evaluate
from ridecomfort.iso8608 import Road
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

SPEED = 90 / 3.6        # [m/s]
ROAD = Road.iso("A")
LAYOUTS = ("S4", "S5", "S6", "S7", "S8")
SPRINGS = {"k1": 15000.0, "k2": 8000.0, "k3": 40000.0}      # [N/m]


def random_seats(n: int, seed: int) -> dict:
    """N seat suspensions [SI]: k_sz 4-16 kN/m, c_sz 300-1500 N s/m, b_sz 20-120 kg."""
    rng = np.random.default_rng(seed)
    return {"k_sz": rng.uniform(4e3, 16e3, n), "c_sz": rng.uniform(300.0, 1500.0, n),
            "b_sz": rng.uniform(20.0, 120.0, n)}


def batch(layout: str | None, values: dict):
    nets = None if layout is None else {"seat vertical": networks.smith_layout(
        layout, k="k_sz", c="c_sz", b="b_sz", **SPRINGS)}
    return tractor_semitrailer(default_parameters(**values), networks=nets)


def timed(model, engine: str, tol: float = 1e-4) -> tuple[float, float]:
    """(seconds, mean frequency nodes a configuration was solved at)."""
    modification.clear_cache()
    t0 = time.perf_counter()
    ev = evaluate(model, SPEED, ROAD, engine=engine, threads=1, tol=tol)
    seconds = time.perf_counter() - t0
    return seconds, float(np.mean(ev.details["nodes"]))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--n", type=int, default=400, help="configurations per batch")
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--seed", type=int, default=2026)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)

    values = random_seats(args.n, args.seed)
    names = ("S3 (parallel inerter)",) + LAYOUTS
    models = {nm: batch(None if nm.startswith("S3") else nm, values) for nm in names}
    engines = ("modal", "update")
    for nm, model in models.items():             # the batch gives each configuration's values
        one = batch(None if nm.startswith("S3") else nm, {k: v[:1] for k, v in values.items()})
        ref = evaluate(one, SPEED, ROAD).metrics
        for engine in engines:
            got = evaluate(models[nm], SPEED, ROAD, engine=engine, threads=1).metrics
            for k, v in ref.items():
                err = abs(float(np.ravel(got[k])[0]) / float(np.ravel(v)[0]) - 1)
                assert err < 1e-9, (nm, engine, k, err)
    times = {(nm, e): [] for nm in names for e in engines}
    level0 = {(nm, e): [] for nm in names for e in engines}
    nodes = {}
    for _ in range(args.rounds):
        for nm in names:
            for e in engines:
                seconds, nodes[nm, e] = timed(models[nm], e)
                times[nm, e].append(seconds)
                level0[nm, e].append(timed(models[nm], e, tol=1.0)[0])
    keys = [(nm, e) for nm in names for e in engines]
    rate = {k: args.n / float(np.median(times[k])) for k in keys}
    same = {k: args.n / float(np.median(level0[k])) for k in keys}   # every one on grid 0
    same_ratios = {f"{nm} {e}": same[nm, e] / same[names[0], e] for nm in LAYOUTS for e in engines}
    node_rate = {k: rate[k] * nodes[k] for k in keys}      # configuration-frequencies per s
    label = {k: f"{k[0]} {k[1]}" for k in keys}
    ratios = {label[nm, e]: rate[nm, e] / rate[names[0], e] for nm in LAYOUTS for e in engines}
    node_ratios = {label[nm, e]: node_rate[nm, e] / node_rate[names[0], e]
                   for nm in LAYOUTS for e in engines}
    result = {"n": args.n, "rounds": args.rounds, "machine": f"{platform.processor() or 'cpu'}, "
              f"{os.cpu_count()} cores, {platform.python_version()}",
              "configs_per_s": {label[k]: rate[k] for k in keys},
              "nodes_per_config": {label[k]: nodes[k] for k in keys},
              "config_nodes_per_s": {label[k]: node_rate[k] for k in keys},
              "ratio_to_parallel_inerter": ratios,
              "node_rate_ratio_to_parallel_inerter": node_ratios,
              "same_grid_configs_per_s": {label[k]: same[k] for k in keys},
              "same_grid_ratio_to_parallel_inerter": same_ratios,
              "worst_ratio": min(ratios.values()),
              "worst_node_rate_ratio": min(node_ratios.values()),
              "worst_same_grid_ratio": min(same_ratios.values())}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"networks benchmark: truck at 90 km/h, class A; {args.n} random seat suspensions per "
          f"batch, {args.rounds} interleaved rounds, one core; {result['machine']}")
    print("  rate: configurations/s end to end (tol 1e-4); nodes: mean frequency nodes per "
          "configuration of the grid that met it; grid 0: configurations/s with every one on "
          "the first grid (tol 1, the same work per configuration); ratios to the parallel "
          "inerter with the same engine")
    head = f"{'rate':>7} {'ratio':>5} {'nodes':>5} {'grid 0':>7} {'ratio':>5}"
    print(f"  {'seat vertical element':22} | modal {head} | update {head}")
    for nm in names:
        cells = []
        for e in engines:
            k = (nm, e)
            cells.append(f"{rate[k]:7.0f} {ratios.get(label[k], 1.0):5.2f} {nodes[k]:5.0f} "
                         f"{same[k]:7.0f} {same_ratios.get(label[k], 1.0):5.2f}")
        print(f"  {nm:22} |       {cells[0]} |        {cells[1]}")
    print(f"worst ratio to the parallel inerter: {result['worst_ratio']:.2f} end to end, "
          f"{result['worst_same_grid_ratio']:.2f} on the same grid (issue 14 asks >= 0.5)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
