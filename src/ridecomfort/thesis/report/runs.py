"""The runs behind the report's time-domain figures: the synthesized road, the pairs' time
histories and their RMS values, and the multibody verification run (when Exudyn is installed).
"""
from __future__ import annotations

import importlib.util

import numpy as np

from ... import iso2631, iso8608
from ...iso8608 import Road
from ...timedomain import DEFAULT_FS, simulate
from ..cases import StudyResult
from .data import PROFILE_SPACING, RESPONSES, configuration_model, pair_rows


__all__ = ["VERIFICATION_LENGTH", "VERIFICATION_OUTPUTS", "VERIFICATION_SEED",
           "VERIFICATION_SPEED", "pair_time_histories", "signal_rms", "synthesize",
           "verification_data", "verification_function", "verification_panels"]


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
