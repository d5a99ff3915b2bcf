"""The report's verification figures (thesis Figs. 3.7-3.12) are drawn, not replaced by a note.

A bug in drawing them must fail, not vanish (the report once turned any exception there into a
"not shown" note; now only a missing Exudyn, detected up front, leaves them out). Here the figures
are drawn from a Verification whose twin run is made up (the linear run scaled), so no Exudyn is
needed and the numbers in the captions are known.
"""
import numpy as np
import pytest

from ridecomfort import multibody as mb
from ridecomfort import verification as vf
from ridecomfort.thesis.report import build as report
from ridecomfort.thesis.report import figures as report_figures
from ridecomfort.iso8608 import synthesize_profile
from ridecomfort.timedomain import simulate

#: The truck's Table 3.5 outputs, those of Figs. 3.8-3.12.
OUTPUTS = tuple(name for name, _, _ in report.VERIFICATION_OUTPUTS)


@pytest.fixture(scope="module")
def verification():
    model = vf.verification_model()
    lin = simulate(model, synthesize_profile("A", 40.0, seed=1), 60 / 3.6, fs=500.0)
    scale = {name: 1.0 + 0.01 * (k + 1) for k, name in enumerate(OUTPUTS)}   # 1 ... 5 % off
    twin_out = {k: lin.outputs[k] * scale[k] for k in OUTPUTS}
    twin = mb.TwinSimulation(lin.t, twin_out, {}, {}, {}, 0.0)
    metrics = {k: vf.difference_metrics(lin.outputs[k], twin_out[k]) for k in OUTPUTS}
    bare = {k: vf.difference_metrics(lin.outputs[k], 1.001 * lin.outputs[k]) for k in OUTPUTS}
    diagnosis = {"twin_without_gravity": bare, "linear_with_gravity_stiffness": bare}
    return vf.Verification(lin, twin, metrics, diagnosis, {}), scale


def test_verification_figures_are_drawn(monkeypatch, tmp_path, verification):
    result, scale = verification
    monkeypatch.setattr(report_figures, "verification_data", lambda fs=None: result)
    figs = report._Figures(tmp_path)
    note = report._verification_figures(figs, report.ReportOptions())
    assert "not shown" not in note, note
    assert [(e.stem, e.thesis) for e in figs.entries] == [
        ("fig3_07_verification_inputs", "3.7"), ("fig3_08_12_verification_outputs", "3.8-3.12")]
    for entry in figs.entries:
        png = entry.files["png"]
        assert png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the notes carry the measured differences: vertical outputs at most 5 % (cab deflection),
    # fore-aft 1 % and 3 %; the diagnostic runs 0.1 %
    assert "at most 5.0 %" in note
    assert "differ by 1 % (seat_fore_aft) and 3 % (seat_fore_aft_deflection)" in note
    assert note.count("0.1 %") == 4


def test_verification_panels_show_every_output_in_mm(verification):
    result, scale = verification
    inputs, outputs = report.verification_panels(result)
    u = np.asarray(result.linear.inputs) * 1000.0
    _, traces = inputs
    np.testing.assert_allclose(traces[0].y, u[:, 0])
    np.testing.assert_allclose(traces[1].y, u[:, -1])
    assert len(outputs) == len(OUTPUTS) == 5
    for (ylabel, (lin, twin), title), (name, number, _) in zip(outputs, report.VERIFICATION_OUTPUTS):
        assert ylabel.endswith("[mm]") and title.startswith(f"Fig. {number}:")
        np.testing.assert_allclose(lin.y, result.linear.outputs[name] * 1000.0)
        np.testing.assert_allclose(twin.y, lin.y * scale[name])
        assert f"NRMS difference {scale[name] - 1:.3f}" in title
