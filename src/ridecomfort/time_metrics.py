"""What a time run means: the model's ISO 2631-1 metrics of a simulation, from the whole record
(:func:`evaluate_simulation`) or block by block as the run goes (:class:`StreamingEvaluation`),
and the frequency-domain reference a run is checked against (:func:`frequency_reference`).

What a metric means (band, weighting, terms, reduction, vector sums) is
:mod:`ridecomfort.metrics`'s, as for the frequency engine; the digital weighting filters and the
clause 6 and 9 values (a_w, VDV, MTVV, crest factor) are :mod:`ridecomfort.iso2631`'s.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import metrics as metric_defs
from .errors import RideComfortError
from .model import LinearModel

if TYPE_CHECKING:
    from .timedomain import Simulation, SimulationBlock

__all__ = ["TimeEvaluation", "evaluate_simulation", "StreamingEvaluation", "ideal_band_pass",
           "frequency_reference"]


@dataclass(frozen=True)
class TimeEvaluation:
    """The model's comfort metrics computed from a simulation (the time-domain ``evaluate``).

    ``metrics`` maps a name to its value [SI unit in ``units``]: for each acceleration metric of
    the model (e.g. ``seat_vertical_wrms``) the weighted RMS and, with the same stem,
    ``_vdv`` [m/s^1.75], ``_mtvv`` [m/s^2], ``_crest_factor``, ``_mtvv_ratio`` and
    ``_vdv_ratio`` [-]; each deflection metric's RMS [m]; the model's vector sums [m/s^2].
    ``weighted`` holds the weighted acceleration time histories [m/s^2] by output name (for a
    streamed run, :func:`simulate_road`, those of the recorded window only).

    Attributes
    ----------
    metrics : dict of str to float
        Metric name to its value [SI unit in ``units``].
    units : dict of str to str
        Metric name to its unit.
    descriptions : dict of str to str
        Metric name to one line describing it.
    weighted : dict of str to ndarray
        Output name to its weighted acceleration time history [m/s^2].
    weightings : dict of str to str
        Output name to the ISO 2631-1 weighting applied.
    """

    metrics: dict
    units: dict
    descriptions: dict
    weighted: dict
    weightings: dict


def _acceleration_entries(model: LinearModel, m, wr, vd, mt, cf, duration) -> dict:
    """{name: (value, unit, description)} of one weighted acceleration metric ``m``: a_w [m/s^2,
    or rad/s^2 for an angle] (ISO 2631-1 clause 6.1), VDV (6.3.2), MTVV (6.3.1), crest factor (6.2.1) and the clause
    6.3.3 ratios, T = ``duration`` = N / fs [s]."""
    from . import iso2631

    stem = _stem(m)
    label = (stem.replace("_", " ").replace("fore aft", "fore-aft").capitalize() if m.terms
             else model.output(m.output).description.removesuffix(" position"))
    w = m.weighting or "unweighted"
    return {m.name: (wr, m.unit, f"{label} weighted RMS acceleration ({w}, digital filter, "
                                 "time domain)"),
            f"{stem}_vdv": (vd, f"{m.unit.removesuffix('/s^2')}/s^1.75", f"{label} VDV ({w})"),
            f"{stem}_mtvv": (mt, m.unit, f"{label} MTVV (1 s running RMS, {w})"),
            f"{stem}_crest_factor": (cf, "-", f"{label} crest factor ({w})"),
            f"{stem}_mtvv_ratio": (iso2631.mtvv_ratio(mt, wr), "-",
                                   f"{label} MTVV / a_w (report MTVV above 1.5)"),
            f"{stem}_vdv_ratio": (iso2631.vdv_ratio(vd, wr, duration), "-",
                                  f"{label} VDV / (a_w T^1/4) (report VDV above 1.75)")}


def _assemble(model: LinearModel, entries: dict, weighted: dict, used: dict) -> TimeEvaluation:
    """A :class:`TimeEvaluation` from {name: (value, unit, description)}, with the model's
    vector sums of the metrics present."""
    metrics, units, desc = {}, {}, {}
    for k, (v, u, d) in entries.items():
        metrics[k], units[k], desc[k] = float(v), u, d
    sums = metric_defs.vector_sums(model, metrics)
    for vs in model.vector_sums:
        if vs.name in sums:
            metrics[vs.name] = float(sums[vs.name])
            units[vs.name], desc[vs.name] = vs.unit, vs.description
    return TimeEvaluation(metrics, units, desc, weighted, used)


def _stem(m) -> str:
    return m.name[:-5] if m.name.endswith("_wrms") else m.name


def _key(m) -> str:
    """Where a metric's weighted signal is kept: its output, or its own stem if it combines
    outputs (a seat-pad sensor reading shares the seat's output with the inertial value)."""
    return _stem(m) if m.terms else m.output


def _check_metrics(model: LinearModel) -> None:
    """Refuse metrics this engine cannot compute: other derivatives than 0 and 2, also in the
    terms of a signal that combines outputs (``MetricSpec.terms``), and a weighting on a
    derivative-0 signal (ISO 2631-1 weights accelerations; the digital filters are theirs)."""
    for m in model.metrics:
        if m.derivative not in (0, 2):
            raise RideComfortError(f"metric {m.name}: derivative {m.derivative} not supported")
        if m.derivative == 0 and m.weighting:
            raise RideComfortError(f"metric {m.name}: a weighting ({m.weighting}) on an "
                                   "undifferentiated output is not supported in the time "
                                   "domain; weight its acceleration (derivative 2)")
        for output, d, _ in m.terms:
            if d not in (0, 2) or m.derivative != 2:
                raise RideComfortError(f"metric {m.name}: a term on {output!r} of derivative "
                                       f"{d} is not supported (accelerations plus positions "
                                       "or accelerations only)")


def _metric_signal(m, accelerations: dict, outputs: dict) -> np.ndarray:
    """The (unweighted) signal of a metric (:func:`ridecomfort.metrics.signal`): its output or
    its acceleration plus its terms, e.g. a seat-pad sensor's x_s'' - g theta_c [m/s^2]."""
    def part(name, d):
        source = accelerations if d == 2 else outputs
        if name not in source:
            what = "acceleration" if d == 2 else "output"
            raise RideComfortError(f"simulation has no {what} of {name!r}")
        return source[name]

    return metric_defs.signal(m, part)


def evaluate_simulation(model: LinearModel, sim: Simulation, band=None) -> TimeEvaluation:
    """ISO 2631-1 metrics of a simulation, metric by metric as :func:`frequency.evaluate` does.

    Accelerations are weighted with a verified digital filter (:mod:`iso2631`), which includes the
    weighting's band limiting (0.4 and 100 Hz for Wk, Wd) but no further band edge: that is the
    ISO 2631-1 time-domain procedure. The frequency-domain engine integrates over 0.5-80 Hz
    instead; pass ``band=(0.5, 80.0)`` [Hz] to band-pass the weighted signals ideally (FFT)
    before taking their RMS and so compare like with like. Deflections are plain RMS values of
    the simulated output: the synthesized road already carries only the 0.01-10 cycles/m band,
    i.e. 0.01 V - 10 V Hz, the frequency engine's deflection band. A metric with explicit band
    limits (lo, hi) [Hz] (:class:`~ridecomfort.metrics.MetricSpec`) is the RMS of its (weighted)
    signal ideally band-passed to them (``band`` does not apply to it; its VDV, MTVV and crest
    factor are those of the weighted signal, ISO 2631-1 clause 6.3). The whole record is in
    memory; :class:`StreamingEvaluation` computes the same numbers block by block.

    Parameters
    ----------
    model : LinearModel
        The vehicle simulated.
    sim : Simulation
        Its simulation.
    band : (float, float), optional
        Band [Hz] to band-pass the weighted accelerations to (ideal, FFT); None: the weighting's own
        band limiting only.
    """
    from . import iso2631

    _check_metrics(model)
    entries, weighted, used = {}, {}, {}
    fs = sim.fs
    for m in model.metrics:
        x = _metric_signal(m, sim.accelerations, sim.outputs)
        own = _explicit_band(m)
        if m.derivative == 2:
            filt = metric_defs.weighting_filter(m, fs)
            a_w = filt.apply(x) if filt is not None else x
            if band is not None and own is None:
                a_w = ideal_band_pass(a_w, fs, band)
            weighted[_key(m)] = a_w
            used[_key(m)] = m.weighting
            wr = iso2631.rms(a_w if own is None else ideal_band_pass(a_w, fs, own))
            entries.update(_acceleration_entries(
                model, m, wr, iso2631.vdv(a_w, fs), iso2631.mtvv(a_w, fs),
                iso2631.crest_factor(a_w), sim.duration))
        else:                                       # derivative 0 (_check_metrics)
            y = x if own is None else ideal_band_pass(x, fs, own)
            entries[m.name] = (float(metric_defs.from_mean_square(m, np.mean(y**2))), m.unit,
                               m.description)
    return _assemble(model, entries, weighted, used)


def _explicit_band(m):
    """(lo, hi) [Hz] of a metric with explicit band limits, None for "comfort" and "road" (the
    time engine's: the weighting's own band limiting, and the synthesized road's band)."""
    return None if isinstance(m.band, str) else m.band


class StreamingEvaluation:
    """The metrics of :func:`evaluate_simulation`, taken block by block (:class:`SimulationBlock`).

    Each weighted acceleration passes a :class:`~ridecomfort.iso2631_stream.StreamingWeighting`
    into :class:`~ridecomfort.iso2631_stream.SignalStatistics` (RMS, VDV, peak, 1 s running RMS);
    each deflection into its own RMS sums. With ``band`` = (lo, hi) [Hz] the weighted RMS inside
    the band is also computed (ideal band-pass per segment,
    :class:`~ridecomfort.iso2631_stream.BandMeanSquare`) for comparison with the frequency
    engine. Memory does not grow with the run.

    A metric with explicit band limits is always band-limited so, to its own band.

    Parameters
    ----------
    model : LinearModel
        The vehicle simulated.
    fs : float
        Sample rate [Hz].
    band : (float, float), optional
        Band [Hz] to band-pass the weighted accelerations to (ideal, FFT); None: the weighting's own
        band limiting only.
    segment : int
        Segment of the band-limited values [samples]: a run up to it is band-passed as one record,
        as ``evaluate_simulation(..., band=...)`` does; longer runs have resolution fs / segment.
    """

    def __init__(self, model: LinearModel, fs: float, band=None, segment: int = 131072):
        from . import iso2631_stream as st

        _check_metrics(model)
        self.model, self.fs = model, float(fs)
        self.filters, self.stats, self.bands = {}, {}, {}
        for m in model.metrics:
            own = _explicit_band(m)
            if m.derivative == 2:
                w = metric_defs.weighting_filter(m, fs)
                self.filters[m.name] = None if w is None else st.StreamingWeighting(w)
                self.stats[m.name] = st.SignalStatistics(fs)
                if band is not None or own is not None:
                    self.bands[m.name] = st.BandMeanSquare(fs, band if own is None else own,
                                                           segment)
            else:
                self.stats[m.name] = st.SignalStatistics(fs, tau=None)
                if own is not None:
                    self.bands[m.name] = st.BandMeanSquare(fs, own, segment)

    def add(self, block: SimulationBlock) -> dict:
        """Take the next block; returns the weighted accelerations it completed {output: a_w}
        [m/s^2] (an oversampled weighting gives its last few samples at :meth:`finish`).

        Parameters
        ----------
        block : SimulationBlock
            The next block of the run.
        """
        out = {}
        for m in self.model.metrics:
            x = _metric_signal(m, block.accelerations, block.outputs)
            if m.derivative == 2:
                f = self.filters[m.name]
                out[_key(m)] = self._take(m, x if f is None else f.process(x))
            else:
                self._take(m, x)
        return out

    def _take(self, m, a_w):
        self.stats[m.name].add(a_w)
        if m.name in self.bands:
            self.bands[m.name].add(a_w)
        return a_w

    def finish(self) -> dict:
        """The weighted samples still held by the filters {output: a_w} [m/s^2]."""
        return {_key(m): self._take(m, f.finish()) for m in self.model.metrics
                if (f := self.filters.get(m.name)) is not None}

    def evaluation(self, weighted=None) -> TimeEvaluation:
        """The metrics (call after :meth:`finish`); ``weighted`` goes into the result.

        Parameters
        ----------
        weighted : dict of str to ndarray, optional
            Weighted accelerations [m/s^2] to put into the result.
        """
        entries, used = {}, {}
        for m in self.model.metrics:
            s = self.stats[m.name]
            rms = s.rms if _explicit_band(m) is None else \
                float(metric_defs.from_mean_square(m, self.bands[m.name].mean_square))
            if m.derivative == 2:
                used[_key(m)] = m.weighting
                entries.update(_acceleration_entries(self.model, m, rms, s.vdv, s.mtvv,
                                                     s.crest_factor, s.duration))
            else:
                entries[m.name] = (rms, m.unit, m.description)
        return _assemble(self.model, entries, weighted or {}, used)

    def banded(self) -> TimeEvaluation:
        """Weighted RMS values inside the band, deflection RMS values and vector sums."""
        entries = {}
        for m in self.model.metrics:
            if m.name in self.bands:
                entries[m.name] = (float(metric_defs.from_mean_square(
                                       m, self.bands[m.name].mean_square)), m.unit,
                                   f"{m.description} (band-limited)")
            elif m.derivative == 0:
                entries[m.name] = (self.stats[m.name].rms, m.unit, m.description)
        return _assemble(self.model, entries, {}, {})


def ideal_band_pass(x: np.ndarray, fs: float, band) -> np.ndarray:
    """x with every FFT bin outside band = (lo, hi) [Hz] set to zero (for comparisons only).

    Parameters
    ----------
    x : ndarray
        A uniformly sampled signal [its unit].
    fs : float
        Sample rate [Hz].
    band : (float, float)
        Kept band (lo, hi) [Hz].
    """
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    X[(f < band[0]) | (f > band[1])] = 0.0
    return np.fft.irfft(X, x.size)


def frequency_reference(model: LinearModel, speed: float, road):
    """The frequency-domain :func:`ridecomfort.frequency.evaluate` of ``model`` at ``speed``
    [m/s] on ``road``, run before a time-domain run: a vehicle that ``evaluate`` refuses (not a
    passive system, or without a stationary response, e.g. undamped) is refused by the same check
    and message, and the result is the reference for the time-domain metrics.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    speed : float
        Vehicle speed V [m/s].
    road : Road
        ISO 8608 road.
    """
    from .frequency import evaluate

    try:
        return evaluate(model, speed, road)
    except RideComfortError as exc:
        raise type(exc)(f"{exc} (as 'ridecomfort evaluate' finds: no stationary response to "
                        "simulate)") from None
