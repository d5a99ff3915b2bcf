"""Benchmark: evaluations per second inside ``ridecomfort optimize`` against the engine's raw
batch rate, and the wall time of a 100 x 100 NSGA-II run on the truck.

    python benchmarks/bench_optimize.py [--rounds 3] [--json]

The problem is the truck's seat (k_sz, c_sz, b_sz) at 90 km/h on class A (examples/
optimize_seat.toml). In one run, interleaved rounds time

(a) the engine's raw rate: ``frequency.evaluate`` of a batch of random designs of the same
    variables (the update engine, one core, its base receptances cached as they are across a
    search's generations), at the optimiser's batch sizes (32, differential evolution's
    population; 100, NSGA-II's) and at 1000, computing the two metrics the search needs (as the
    search does: ``LinearModel.with_metrics``);
(b) the optimiser's rate: designs evaluated / wall time of ``design.optimize`` (everything: the
    search's own work, the chunks, the polish's single designs), differential evolution on the
    seat spec and NSGA-II with population 100 for 100 generations (objectives: seat vertical
    a_w and travel; the travel limit as a constraint).

Rates are medians over rounds; the ratio (b) / (a) at the same batch size is the figure of
merit (issue 15: >= 70 %). This is a plain script, not a unit test.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from ridecomfort import design, modification
from ridecomfort.frequency import evaluate
from ridecomfort.iso8608 import Road
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

ROOT = Path(__file__).resolve().parents[1]
SEAT = (ROOT / "examples" / "optimize_seat.toml").read_text()
NSGA = SEAT.replace('[objectives]\nseat_vertical_wrms = "min"',
                    '[objectives]\nseat_vertical_wrms = "min"\n'
                    'seat_vertical_deflection_rms = "min"').replace(
    "seed = 11", "seed = 11\npopulation = 100\ngenerations = 100").replace(
    "seat_vertical_deflection_rms = { max = 0.005 }", "seat_vertical_deflection_rms = { max = 0.01 }")

#: The metrics both searches need (objectives and constraints), all the search computes.
NEEDED = ("seat_vertical_wrms", "seat_vertical_deflection_rms")


def raw_rate(n: int, seed: int) -> float:
    """Configurations/s of one ``evaluate`` of ``n`` random seat designs [1/s]."""
    rng = np.random.default_rng(seed)
    values = {"k_sz": np.exp(rng.uniform(np.log(2000), np.log(20000), n)),
              "c_sz": rng.uniform(100, 3000, n), "b_sz": rng.uniform(0, 100, n)}
    model = tractor_semitrailer(default_parameters(**values)).with_metrics(NEEDED)
    evaluate(model, 90 / 3.6, Road.iso("A"), engine="update", threads=1)      # warm: as in a
    t0 = time.perf_counter()                         # search, the base receptances are cached
    evaluate(model, 90 / 3.6, Road.iso("A"), engine="update", threads=1)
    return n / (time.perf_counter() - t0)


def optimiser_rate(text: str) -> tuple[float, float, int]:
    """(designs/s, seconds, designs) of one ``design.optimize`` of the spec ``text``."""
    spec = design.parse_optimize_spec(text)
    modification.clear_cache()
    t0 = time.perf_counter()
    res = design.optimize(spec)
    seconds = time.perf_counter() - t0
    return res.evaluations / seconds, seconds, res.evaluations


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)
    raw = {n: [] for n in (32, 100, 1000)}
    de, nsga = [], []
    for r in range(args.rounds):
        for n in raw:
            raw[n].append(raw_rate(n, r))
        de.append(optimiser_rate(SEAT))
        nsga.append(optimiser_rate(NSGA))
    med = {n: float(np.median(v)) for n, v in raw.items()}
    de_rate = float(np.median([d[0] for d in de]))
    ns_rate = float(np.median([d[0] for d in nsga]))
    result = {"machine": f"{platform.processor() or 'cpu'}, {os.cpu_count()} cores, "
                         f"{platform.python_version()}",
              "raw_configs_per_s": med,
              "differential_evolution": {"designs_per_s": de_rate, "designs": de[0][2],
                                         "seconds": float(np.median([d[1] for d in de])),
                                         "ratio_to_raw_32": de_rate / med[32]},
              "nsga2_100x100": {"designs_per_s": ns_rate, "designs": nsga[0][2],
                                "seconds": float(np.median([d[1] for d in nsga])),
                                "ratio_to_raw_100": ns_rate / med[100]}}
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    print(f"optimize benchmark: truck seat (k_sz, c_sz, b_sz), 90 km/h class A; {args.rounds} "
          f"interleaved rounds, one core; {result['machine']}")
    print("  raw engine rate (evaluate, update engine): "
          + ", ".join(f"batch {n}: {v:.0f} configs/s" for n, v in med.items()))
    d, s = result["differential_evolution"], result["nsga2_100x100"]
    print(f"  differential evolution (population 32, polished): {d['designs']} designs in "
          f"{d['seconds']:.1f} s, {d['designs_per_s']:.0f} designs/s = "
          f"{100 * d['ratio_to_raw_32']:.0f} % of the raw rate at batch 32")
    print(f"  NSGA-II 100 x 100: {s['designs']} designs in {s['seconds']:.1f} s, "
          f"{s['designs_per_s']:.0f} designs/s = {100 * s['ratio_to_raw_100']:.0f} % of the raw "
          f"rate at batch 100")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
