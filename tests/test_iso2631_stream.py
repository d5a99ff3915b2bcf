"""Block-wise ISO 2631-1 evaluation equals the whole-record functions of iso2631."""
import numpy as np
import pytest

from ridecomfort import iso2631
from ridecomfort.errors import RideComfortError
from ridecomfort.iso2631_stream import BandMeanSquare, SignalStatistics, StreamingWeighting


def blocks_of(x, rng):
    """x cut at random places into blocks of 0 ... 900 samples (empty and 1-sample ones too)."""
    cuts = np.sort(rng.integers(0, x.size, size=x.size // 300))
    cuts = np.concatenate([[0, 0, 1], cuts, [x.size]])
    return [x[a:b] for a, b in zip(cuts[:-1], cuts[1:])]


@pytest.mark.parametrize("name, fs", [("Wk", 1000.0), ("Wd", 2000.0), ("Wk", 500.0),
                                      ("Wd", 200.0), ("Wf", 50.0)])
def test_streaming_weighting_equals_apply(name, fs):
    rng = np.random.default_rng(1)
    a = 0.3 + rng.standard_normal(20000)            # an offset: the start must be settled too
    dw = iso2631.digital_weighting(name, fs)
    sw = StreamingWeighting(dw)
    parts = [sw.process(b) for b in blocks_of(a, rng)] + [sw.finish()]
    out = np.concatenate(parts)
    ref = dw.apply(a)
    assert out.size == a.size
    # rounding only: the near-unity poles of the 0.4 Hz high-pass amplify 1e-16 to ~1e-12
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-10 * np.max(np.abs(ref)))


def test_signal_statistics_equal_the_whole_record_functions():
    rng = np.random.default_rng(2)
    fs = 250.0
    a = rng.standard_normal(7000) * (1 + 3 * (np.arange(7000) > 4000))  # a louder stretch
    st = SignalStatistics(fs)
    for b in blocks_of(a, rng):
        st.add(b)
    assert st.n == a.size and st.duration == a.size / fs
    assert st.rms == pytest.approx(iso2631.rms(a), rel=1e-12)
    assert st.vdv == pytest.approx(iso2631.vdv(a, fs), rel=1e-12)
    assert st.peak == np.max(np.abs(a))
    assert st.crest_factor == pytest.approx(iso2631.crest_factor(a), rel=1e-12)
    assert st.mtvv == pytest.approx(iso2631.mtvv(a, fs), rel=1e-12)
    short = SignalStatistics(fs)
    short.add(a[:100])
    with pytest.raises(RideComfortError, match="needs at least tau"):
        short.mtvv
    with pytest.raises(RideComfortError, match="finite"):
        short.add(np.array([np.nan]))


def test_band_mean_square_is_the_ideal_band_pass_segment_by_segment():
    from ridecomfort.time_metrics import ideal_band_pass as _ideal_band_pass

    fs = 1000.0
    t = np.arange(200_000) / fs
    inside, outside = 0.7 * np.sin(2 * np.pi * 5.3 * t), 0.5 * np.sin(2 * np.pi * 0.2 * t)
    x = inside + outside + 0.1
    bm = BandMeanSquare(fs, (0.5, 80.0), segment=65536)
    for b in np.array_split(x, 37):
        bm.add(b)
    assert bm.mean_square == pytest.approx(0.7**2 / 2, rel=0.01)
    # a record within one segment: exactly the whole-record ideal band-pass
    short = x[:50_001]
    one = BandMeanSquare(fs, (0.5, 80.0), segment=65536)
    for b in np.array_split(short, 9):
        one.add(b)
    ref = np.mean(_ideal_band_pass(short, fs, (0.5, 80.0)) ** 2)
    assert one.mean_square == pytest.approx(ref, rel=1e-12)
    with pytest.raises(RideComfortError, match="non-empty"):
        BandMeanSquare(fs, (0.5, 80.0)).mean_square
