"""Parameter sweeps of a vehicle: TOML spec, design, chunked evaluation, Dataset.

A sweep spec (TOML) names the vehicle, the parameters to vary, the speeds [km/h], the ISO 8608
road classes and a design::

    vehicle = "quarter_car"          # optional: a built-in's name or a description file, relative
                                     # to the spec's folder (default: the thesis's truck)
    design = "grid"                  # "grid" (full factorial), "lhs" or "sobol"
    speeds_kmh = [60, 90]
    road_classes = ["A", "B"]
    road_waviness = [2.0, 1.5]       # optional: w [-] (default 2), or one per band ...
    road_breaks = [0.1]              # ... split at these spatial frequencies [cycles/m]
    gravity = true                   # optional: gravity's geometric stiffness (default false)
    metrics = ["seat_combined_wrms"] # optional: compute only these (default: every metric of
                                     # the vehicle; the work grows with the outputs they need)

    [parameters]                     # grid: lists or ranges of values
    cab_natural_frequency = { start = 0.8, stop = 1.6, num = 5 }      # [Hz], eq. 64
    cab_damping_ratio = [0.2, 0.4, 0.8]                               # [-], eq. 65
    b_cfz = { start = 0, stop = 300, step = 50 }                      # [kg]
    k_sz = { start = 4000, stop = 16000, num = 3, log = true }        # [N/m]

    [fixed]                          # optional overrides held constant
    b_cfx = 0.0

    [networks]                       # optional: elements made networks (ridecomfort.networks)
    "seat vertical" = "parallel(spring(k_sz), damper(c_sz), series(damper(500), inerter(b_sz)))"

Random designs (``"lhs"``, ``"sobol"``; :mod:`scipy.stats.qmc`) take ``samples``, ``seed`` and
bounds ``{ min = ..., max = ... }`` (``log = true`` samples uniformly in log). Parameters are the
vehicle's (``ridecomfort parameters --vehicle NAME`` lists them, SI units), also where a
``[networks]`` text names them; for a vehicle with the
truck's cab and seat parameters (the truck: thesis symbols) four derived ones too:
``cab_natural_frequency`` [Hz] and ``cab_damping_ratio`` [-] set k_cfz = k_crz and
c_cfz = c_crz by eq. 64-65 (:func:`ridecomfort.suspension.cab_suspension`), and
``seat_natural_frequency`` / ``seat_damping_ratio`` set k_sx = k_sz and c_sx = c_sz
(:func:`ridecomfort.suspension.seat_suspension`), as the thesis's cases do.

The result is an :class:`xarray.Dataset` of every metric [SI] (or of ``metrics``, with the
metrics their vector sums combine) over the swept parameters (grid:
one dimension each) or over ``sample`` (random designs, parameters as coordinates), times
``speed_kmh`` and ``road_class``. Configurations are evaluated in chunks (bounded memory), locally
in processes or on a Dask distributed cluster; the chunks and the arithmetic are the same either
way, so the results are identical. A chunk that varies only springs, dampers, inerters and masses
(most sweeps) is a rank-r modification of one base vehicle (engine ``"update"``,
:mod:`ridecomfort.modification`); one that varies geometry goes through the modal engine. RMS values scale with sqrt(Gd(n0)) for a linear model, so each
speed is evaluated once and the road classes (Gd(n0) in ratios of 4) are exact rescalings.

The package is split by job: :mod:`.spec` (the spec and its designs), :mod:`.run` (chunks and
where they run) and :mod:`.io` (results files).
"""
from __future__ import annotations

from .io import OUTPUT_SUFFIXES, SIDECAR_SUFFIX, check_output_path, read_results, sidecar_path, \
    write_results
from .run import MAX_EVALUATIONS, MAX_WORKERS_PER_CORE, RATE_PER_PROCESS, WORKER_BYTES, \
    available_memory, check_size, evaluate_chunk, local_processes, run_chunks, run_sweep
from .spec import DEFAULT_CHUNK, DERIVED, DESIGNS, MAX_CHUNK, MAX_DIMENSION_VALUES, Dimension, \
    SweepSpec, SweptVehicle, design_points, load_spec, parameter_values, parse_spec, vehicle_for

#: (WORKER_GRACE stays in .run: patch it there, where run_sweep reads it)
__all__ = ["DESIGNS", "DERIVED", "DEFAULT_CHUNK", "MAX_CHUNK", "MAX_DIMENSION_VALUES", "Dimension",
           "SweepSpec", "SweptVehicle", "vehicle_for", "load_spec", "parse_spec", "design_points",
           "parameter_values", "MAX_EVALUATIONS", "RATE_PER_PROCESS", "MAX_WORKERS_PER_CORE",
           "WORKER_BYTES", "available_memory", "check_size", "local_processes", "evaluate_chunk",
           "run_chunks", "run_sweep", "OUTPUT_SUFFIXES", "SIDECAR_SUFFIX", "check_output_path",
           "sidecar_path", "write_results", "read_results"]
