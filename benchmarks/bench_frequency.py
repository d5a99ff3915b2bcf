"""Benchmark: ridecomfort's frequency engine vs python-control and the thesis's ss2tf method.

    python benchmarks/bench_frequency.py [--n 1000] [--rounds 7] [--json]

On the same N random configurations of the thesis vehicle (cab and seat spring, damper and
inerter drawn in plausible ranges), in one run, it times

(a) ridecomfort: ``frequency.evaluate`` on the whole batch, assembly, validation and checked
    integration included: the ``"update"`` engine (the batch varies four struts, so each
    configuration is a rank-4 update of one base vehicle's receptances; what ``sweep`` and
    ``study`` use) on one core, and the ``"modal"`` engine (one eigendecomposition per
    configuration, the general case) on all cores and on one;
(b) python-control ``frequency_response`` of the 28-state model, one configuration at a time;
(c) the thesis's method (Appendix 1): ``scipy.signal.ss2tf`` per road input, ``polyval`` at j w;

(b) and (c) combine the inputs with the axle delays (eq. 57) and are integrated by the *same*
:class:`ridecomfort.frequency.IntegrationPlan` as (a): the same Gauss-Kronrod panels, refined per
configuration until every RMS value's error estimate is <= 1e-4. Their state-space matrices are
assembled beforehand (vectorised, untimed).

Timing: R interleaved rounds. Each round times (a) on all N configurations and (b), (c) on the
next ``--n-slow`` of them (a different slice each round), so that machine load hits all methods
alike and the slow methods see R x n-slow distinct configurations. Rates are 1 / the median over
rounds of the time per configuration (the best round is printed too). Because a configuration
that needs a finer grid costs the slow methods more, the mean number of frequency nodes per
configuration is printed for the whole set and for the slices: equal work is a condition of a
fair ratio. Every method's six metrics on the first slice are checked against a dense reference
(direct solves, tolerance 1e-10). This is a plain script, not a unit test.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
import warnings

import numpy as np

from ridecomfort import modification
from ridecomfort.frequency import evaluate, integration_plan
from ridecomfort.iso8608 import Road
from ridecomfort.thesis.cases import METRICS, random_suspensions
from ridecomfort.sweep import DEFAULT_CHUNK
from ridecomfort.vehicles.tractor_semitrailer import default_parameters, tractor_semitrailer

SPEED = 90 / 3.6        # [m/s]
ROAD = Road.iso("A")
ACCURACY = 1e-4         # every method's metrics must match the dense reference to this [-]


def model_of(values: dict, sel=slice(None)):
    """The truck computing the thesis's six metrics (as the thesis studies do), for all methods."""
    return tractor_semitrailer(default_parameters(**{k: v[sel] for k, v in values.items()})
                               ).with_metrics(METRICS)


def metrics_of(model, plan, ms: np.ndarray) -> dict:
    """Mean squares (b, n_metrics) -> the six metrics (RMS values and the combined acceleration)."""
    out = {m.name: np.sqrt(ms[:, i]) for i, m in enumerate(plan.metrics)}
    for vs in model.vector_sums:
        out[vs.name] = np.sqrt(sum((k * out[n]) ** 2 for n, k in vs.factors.items()))
    return {k: out[k] for k in METRICS}


def time_ridecomfort(model, engine="update", threads=None):
    """``evaluate`` on the whole batch. The update engine's base receptances (shared by every
    configuration, ~2 % of its time) are cleared first, so no round reuses another's work."""
    modification.clear_cache()
    t0 = time.perf_counter()
    ev = evaluate(model, SPEED, ROAD, engine=engine, threads=threads)
    return time.perf_counter() - t0, {k: np.asarray(ev.metrics[k]) for k in METRICS}


def _delayed(H, plan, level, part, rows):
    """sum_n H_n(jw) e_n(w) for the plan's outputs: H (n_out, n_in, nf) -> (1, n_needed, nf)."""
    E = plan.tables(level, part)[1]
    return np.einsum("onf,nf->of", H[rows], E)[None]


def time_python_control(model, plan):
    """python-control frequency_response per configuration + the same integration."""
    import control

    A, B, C, D = model.state_space()
    rows = [model.output_names.index(o) for o in plan.outputs]
    ms = np.empty((A.shape[0], len(plan.metrics)))
    t0 = time.perf_counter()
    for i in range(A.shape[0]):                 # the per-configuration loop is the method
        sys_ = control.ss(A[i], B[i], C, D)

        def response(sel, level, part):
            w = plan.tables(level, part)[0]
            H = np.asarray(control.frequency_response(sys_, w).complex)   # (n_out, n_in, nf)
            return _delayed(H, plan, level, part, rows)

        ms[i] = plan.integrate(response, 1)[0][0]
    return time.perf_counter() - t0, metrics_of(model, plan, ms)


def time_thesis_method(model, plan):
    """scipy ss2tf per road input (common denominator) + polyval at jw + the same integration."""
    from scipy.signal import ss2tf

    A, B, C, D = model.state_space()
    rows = [model.output_names.index(o) for o in plan.outputs]
    ms = np.empty((A.shape[0], len(plan.metrics)))
    t0 = time.perf_counter()
    for i in range(A.shape[0]):
        tfs = [ss2tf(A[i], B[i], C, D, input=n) for n in range(B.shape[-1])]   # eq. 50-56 -> b/a

        def response(sel, level, part):
            s = 1j * plan.tables(level, part)[0]
            H = np.stack([np.stack([np.polyval(num[o], s) for o in range(C.shape[0])])
                          / np.polyval(den, s) for num, den in tfs], axis=1)
            return _delayed(H, plan, level, part, rows)

        ms[i] = plan.integrate(response, 1)[0][0]
    return time.perf_counter() - t0, metrics_of(model, plan, ms)


def reference(model) -> dict:
    ev = evaluate(model, SPEED, ROAD, tol=1e-10, engine="direct")
    return {k: np.asarray(ev.metrics[k]) for k in METRICS}


def max_rel(got: dict, ref: dict) -> float:
    return float(max(np.max(np.abs(got[k][:len(ref[k])] / ref[k] - 1)) for k in METRICS))


def machine() -> str:
    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",) * 3
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return (f"{platform.processor() or platform.machine()}, {cores} cores available, load average "
            f"{load[0]:.2f} {load[1]:.2f} {load[2]:.2f}; Python {platform.python_version()}, "
            f"numpy {np.__version__}")


def python_control_backend() -> str:
    import control

    # with slycot, python-control evaluates state-space FRFs by Laub's Hessenberg method (tb05ad)
    # instead of one numpy solve per frequency
    return (f"python-control {control.__version__}, "
            f"{'slycot (tb05ad)' if control.slycot_check() else 'no slycot: numpy solve per frequency'}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--n", type=int, default=DEFAULT_CHUNK,
                   help=f"configurations for ridecomfort, evaluated as one batch (default "
                        f"{DEFAULT_CHUNK}, the chunk size of 'ridecomfort sweep'; smaller batches "
                        f"amortise the per-call work less: ~30 %% fewer configs/s at 200)")
    p.add_argument("--n-slow", type=int, default=20,
                   help="configurations per round for python-control and ss2tf (a new slice of "
                        "the same set each round)")
    p.add_argument("--n-check", type=int, default=8,
                   help="configurations checked against the reference")
    p.add_argument("--rounds", type=int, default=7,
                   help="interleaved timing rounds of all methods (rates from their medians)")
    p.add_argument("--seed", type=int, default=2024)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    args = p.parse_args(argv)
    n, rounds = args.n, max(1, args.rounds)
    n_slow = max(1, min(args.n_slow, n))
    n_check = max(1, min(args.n_check, n_slow))
    values = random_suspensions(n, args.seed)
    model = model_of(values)
    slices = [np.arange(r * n_slow, (r + 1) * n_slow) % n for r in range(rounds)]
    plan = integration_plan(model_of(values, slices[0]), SPEED, ROAD)
    warnings.filterwarnings("ignore", category=FutureWarning)

    evaluate(model_of(values, slice(0, 4)), SPEED, ROAD)           # imports and caches
    per_config = {"rc": [], "modal": [], "modal1": [], "pc": [], "th": []}   # s per configuration
    for r, idx in enumerate(slices):
        t, rc = time_ridecomfort(model)
        per_config["rc"].append(t / n)
        t, modal = time_ridecomfort(model, engine="modal")
        per_config["modal"].append(t / n)
        per_config["modal1"].append(time_ridecomfort(model, "modal", threads=1)[0] / n)
        slow = model_of(values, idx)
        t, pc = time_python_control(slow, plan)
        per_config["pc"].append(t / n_slow)
        t, th = time_thesis_method(slow, plan)
        per_config["th"].append(t / n_slow)
        if r == 0:
            first = {"python_control": pc, "thesis_method": th,
                     "ridecomfort": {k: v[idx] for k, v in rc.items()},
                     "ridecomfort_modal": {k: v[idx] for k, v in modal.items()}}
    median = {k: float(np.median(v)) for k, v in per_config.items()}
    best = {k: float(np.min(v)) for k, v in per_config.items()}
    ref = reference(model_of(values, slices[0][:n_check]))
    errors = {name: max_rel(got, ref) for name, got in first.items()}

    nodes = evaluate(model, SPEED, ROAD).details["nodes"]    # every level of every panel
    slow_idx = np.concatenate(slices)
    rates = {"ridecomfort_configs_per_s": 1 / median["rc"],
             "python_control_configs_per_s": 1 / median["pc"],
             "thesis_method_configs_per_s": 1 / median["th"]}
    result = {**rates, "max_rel_error": max(errors.values()), "max_rel_error_by_method": errors,
              "modal_engine_configs_per_s": 1 / median["modal"],
              "modal_engine_single_thread_configs_per_s": 1 / median["modal1"],
              "modal_engine_speedup_vs_python_control": median["pc"] / median["modal"],
              "speedup_vs_python_control": median["pc"] / median["rc"],
              "speedup_vs_thesis_method": median["th"] / median["rc"],
              "best_round_configs_per_s": {k: 1 / v for k, v in best.items()},
              "best_round_speedup_vs_python_control": best["pc"] / best["rc"],
              "mean_nodes_per_configuration": {"all": float(nodes.mean()),
                                               "slow_slices": float(nodes[slow_idx].mean())},
              "n": n, "n_slow": n_slow, "rounds": rounds, "n_check": n_check,
              "machine": machine(), "python_control": python_control_backend()}
    agree = result["max_rel_error"] <= ACCURACY
    result["agree_with_reference"] = agree
    if args.json:
        print(json.dumps(result, indent=2))
        return 0 if agree else 1
    print("ridecomfort frequency-engine benchmark: thesis vehicle, 90 km/h, ISO 8608 class A, "
          "six metrics at <= 1e-4 quadrature error")
    print(f"machine: {result['machine']}")
    print(f"{result['python_control']}")
    print(f"timing: {rounds} interleaved rounds, rates from the median time per configuration "
          f"(best round in brackets); ridecomfort's update engine on one core (its default), its "
          f"modal engine on all cores and on one, python-control and ss2tf on one (per-frequency "
          f"loops)")
    print(f"configurations: {n} random cab/seat (k, c, b) for ridecomfort each round; a new slice "
          f"of {n_slow} of them each round for python-control and ss2tf ({slow_idx.size} in all); "
          f"mean frequency nodes per configuration {nodes.mean():.0f} (all) and "
          f"{nodes[slow_idx].mean():.0f} (slices); {n_check} checked against a dense reference "
          f"(direct solves, tol 1e-10)")
    bests = result["best_round_configs_per_s"]
    print(f"  (a) ridecomfort update engine {rates['ridecomfort_configs_per_s']:8.1f} configs/s "
          f"({bests['rc']:.0f})   max rel error {errors['ridecomfort']:.1e}   (what 'sweep' and "
          f"'study' use for such batches)")
    print(f"      ridecomfort modal engine  {result['modal_engine_configs_per_s']:8.1f} configs/s "
          f"({bests['modal']:.0f})   one thread "
          f"{result['modal_engine_single_thread_configs_per_s']:.0f} ({bests['modal1']:.0f})   "
          f"x{result['modal_engine_speedup_vs_python_control']:.0f} python-control   max rel "
          f"error {errors['ridecomfort_modal']:.1e}")
    print(f"  (b) python-control            {rates['python_control_configs_per_s']:8.1f} configs/s "
          f"({bests['pc']:.1f})   ridecomfort x{result['speedup_vs_python_control']:.0f} "
          f"(best rounds x{result['best_round_speedup_vs_python_control']:.0f})   max rel error "
          f"{errors['python_control']:.1e}")
    print(f"  (c) thesis ss2tf + polyval    {rates['thesis_method_configs_per_s']:8.1f} configs/s "
          f"({bests['th']:.1f})   ridecomfort x{result['speedup_vs_thesis_method']:.0f}   "
          f"max rel error {errors['thesis_method']:.1e}")
    verdict = "all agree" if agree else "DISAGREE"
    print(f"max_rel_error (all methods) {result['max_rel_error']:.1e}: {verdict} with the "
          f"reference to {ACCURACY:g}")
    return 0 if agree else 1


if __name__ == "__main__":
    sys.exit(main())
