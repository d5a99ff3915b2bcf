"""The reproduction report: its computing functions, and a reduced build (case 1, short road)."""
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from ridecomfort.thesis.report import build as report, data as report_data, render as report_render
from ridecomfort.thesis.report import figures as report_figures
from ridecomfort.cli import main
from ridecomfort.frequency import evaluate
from ridecomfort.thesis.cases import METRICS, compare_with_thesis, run_case
from ridecomfort.vehicles.isolator import transmissibility
from ridecomfort.vehicles.tractor_semitrailer import default_parameters

# Thesis figures the reduced build (case 1) must show; 3.1/3.2 and the time histories need the
# time-domain engine, 3.7-3.12 the multibody twin (Exudyn, in the test extra).
CASE1_FIGURES = {"2.2", "2.7", "2.8", "2.9", "2.13", "2.15, 2.16", "2.18", "3.1", "3.2", "3.4",
                 "3.7", "3.8-3.12", "3.13-3.16", "4.1", "4.2", "4.3", "4.4, 4.5", "4.6",
                 "4.7, 4.8", "4.9", "4.10, 4.11"}


# ----------------------------------------------------------------------------- computing
def test_bode_terms_add_up_to_eq8():
    w = np.geomspace(0.1, 1e4, 500)
    for mu in (0.0, 0.5):
        num, den, total = report_data.bode_terms(w, 0.001, mu)
        assert np.allclose(total, 20 * np.log10(np.abs(transmissibility(w, 0.001, mu))))
        # the denominator alone at the resonance Omega = 1/sqrt(1 + mu): |D| = 2 zeta Omega
        w_r = (1 + mu) ** -0.5
        assert report_data.bode_terms(np.array([w_r]), 0.001, mu)[1][0] == pytest.approx(
            -20 * np.log10(2 * 0.001 * w_r), abs=1e-9)
    num, _, _ = report_data.bode_terms(np.array([5000.0]), 0.001, 0.0)
    assert num[0] == pytest.approx(20 * np.log10(np.hypot(1, 10)), abs=1e-9)  # corner at 500


def test_isolator_curves_reach_the_resonance_peak():
    omega, curves = report_data.isolator_data(zeta=0.001, mus=(0.0, 0.5))
    peak0, peak5 = (float(np.max(v)) for v in curves.values())
    assert peak0 == pytest.approx(20 * np.log10(1 / (2 * 0.001)), abs=0.05)   # |Q(1)| = 1/(2 zeta)
    # with mu = 0.5 the peak sits at 1/sqrt(1.5) with |Q| = (1 - mu/(1+mu)) / (2 zeta Omega_r)
    wr = 1 / np.sqrt(1.5)
    assert peak5 == pytest.approx(20 * np.log10((1 - 0.5 / 1.5) / (2 * 0.001 * wr)), abs=0.05)
    assert np.any(np.isclose(omega, np.sqrt(2.0)))          # anti-resonance drawn exactly


def test_equivalent_inertance_limits_and_corner():
    b1, b2, c = 10.0, 40.0, 500.0
    assert report_data.equivalent_inertance(1e-6, b1, b2, c) == pytest.approx(b1 + b2)
    assert report_data.equivalent_inertance(1e6, b1, b2, c) == pytest.approx(b1, abs=1e-6)
    f_corner = c / b2 / (2 * np.pi)
    assert report_data.equivalent_inertance(f_corner, b1, b2, c) == pytest.approx(b1 + b2 / 2)
    # a larger damper keeps the inertance longer (thesis text on Fig. 2.18)
    assert report_data.equivalent_inertance(2.0, b1, b2, 2000.0) > report_data.equivalent_inertance(2.0, b1, b2, 200.0)


def test_weighting_and_road_data_are_the_standards_values():
    f, gains, bands, band_gains = report_data.weighting_data()
    # against the independently computed table (tests/data), not the code's own formula
    table = pd.read_csv(Path(__file__).parent / "data" / "iso2631_weighting_factors.csv",
                        comment="#")
    assert np.allclose(band_gains["Wk"], 20 * np.log10(table.Wk_x1000 / 1000), atol=0.03)
    n, means, uppers = report_data.road_class_data()
    assert list(means) == list("ABCDEFGH") and "H" not in uppers
    assert means["A"][np.argmin(abs(n - 0.1))] == pytest.approx(16e-6, rel=0.05)
    curves = report_data.road_speed_data(report.Road.iso("A"))
    assert [c[0] for c in curves] == [50.0, 70.0, 90.0]
    assert curves[2][1][0] == pytest.approx(0.01 * 25.0)     # band starts at 0.01 V


@pytest.fixture(scope="module")
def case1():
    return run_case("case1")


def test_pair_rows_are_the_lowest_and_highest_pairs(case1):
    rows = report_data.pair_rows(case1)
    assert set(rows) == {(p, i) for p in ("lowest", "highest") for i in (False, True)}
    lo, hi = rows[("lowest", True)], rows[("highest", False)]
    assert (lo.w_n, lo.zeta, lo.b) == (0.8, 0.2, 300.0)
    assert (hi.w_n, hi.zeta, hi.b) == (1.6, 0.8, 0.0)


def test_configuration_model_is_the_study_configuration(case1):
    row = report_data.pair_rows(case1)[("highest", True)]
    ev = evaluate(report_data.configuration_model(case1, row.w_n, row.zeta, row.b), case1.speed, case1.road)
    for m in METRICS:
        assert ev.metrics[m] == pytest.approx(row[m], rel=1e-6)


def test_j_squared_are_squares_of_the_ratios(case1):
    sq = report_data.j_squared(case1.grid)
    assert np.allclose(sq.J1, case1.grid.J1 ** 2) and np.allclose(sq.J, np.hypot(sq.J1, sq.J2))
    table = report.j_form_table([case1])
    assert table.ratio.iloc[0] == "w_n = 1.6 Hz, zeta = 0.8, b = 300 kg"
    assert bool(table.matches_thesis.iloc[0]) is True


@pytest.fixture(scope="module")
def case4():
    return run_case("case4")


def test_j_columns_per_direction_of_case4(case4, case1):
    result = case4
    g = result.grid
    for axis in ("x", "z"):
        j1, j2, best = report_data.j_columns(result, axis)
        assert (j1, j2) == (f"J1_{axis}", f"J2_{axis}")
        # the best point lies on the direction's own map and is its minimum J
        assert np.hypot(best[j1], best[j2]) == pytest.approx(g[f"J_{axis}"].min())
    assert report_data.j_columns(result, "x")[2].name != report_data.j_columns(result, "z")[2].name
    assert report_data.j_columns(case1)[:2] == ("J1", "J2")


def test_axle_positions_both_ways():
    t = report.axle_position_table()
    assert list(t.metric) == list(METRICS)
    assert t.loc[t.metric == "seat_combined_wrms", "thesis_wl"].item() == pytest.approx(0.21131, abs=5e-6)
    assert np.all(np.abs(t.difference) > 0)                  # the trailer axles move 0.43 m


def test_parameter_hash_identifies_the_values():
    base = report.parameters_sha256()
    assert base == report.parameters_sha256(default_parameters())
    assert re.fullmatch(r"[0-9a-f]{64}", base)
    assert report.parameters_sha256(default_parameters(k_trr=600000.0)) != base


def test_parameter_table_flags_k_trr():
    t = report_data.parameter_table()
    assert t.loc[t.symbol == "k_trr", "value"].item() == 300000.0
    assert t.thesis_printed.astype(bool).sum() == 1


def test_case4_mismatches_are_highlighted(case4):
    result = case4
    cmp = compare_with_thesis(result)
    tables = report.comparison_tables(result, cmp)
    flagged = sum(c.mismatch for t in tables for row in t.rows for c in row)
    assert flagged == 2 * int((~cmp.agrees).sum())           # ours and diff of each mismatch
    html = "".join(report_render._html_table(t) for t in tables)
    assert html.count('class="num mismatch"') == flagged
    assert "not reproducible" in report.notes_text(report.ReportOptions(), "", "", None)[3][1]


# ----------------------------------------------------------------------------- a reduced build
class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.links, self.tables = [], [], 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a["src"])
        elif tag == "a" and not a.get("href", "#").startswith("#"):
            self.links.append(a["href"])
        elif tag == "table":
            self.tables += 1


@pytest.fixture(scope="module")
def built(report_build):
    return report_build[0]           # the one shared build (tests/conftest.py)


def test_build_writes_html_markdown_and_figures(built):
    assert (built / "index.html").is_file() and (built / "report.md").is_file()
    assert (built / "data" / "case1_grid.csv").is_file()
    refs = _Refs()
    refs.feed((built / "index.html").read_text(encoding="utf-8"))
    assert refs.images and all(src.startswith("figures/") for src in refs.images)
    for ref in refs.images + refs.links:
        assert (built / ref).is_file(), f"index.html refers to missing {ref}"
    md = (built / "report.md").read_text(encoding="utf-8")
    md_refs = re.findall(r"\]\((figures/[^)]+)\)", md)
    assert md_refs
    for ref in md_refs:
        assert (built / ref).is_file(), f"report.md refers to missing {ref}"
    assert {Path(r).name for r in refs.images} == {Path(r).name for r in md_refs if r.endswith(".png")}


def test_build_shows_every_thesis_figure_of_case1(built):
    text = (built / "index.html").read_text(encoding="utf-8")
    shown = set(re.findall(r"Thesis Figs?\. ([0-9.,\- ]+?):", text))
    missing = CASE1_FIGURES - shown
    assert not missing, f"figures missing from the report: {sorted(missing)}"


def test_build_compares_every_printed_value_of_table_4_1(built, case1):
    text = (built / "index.html").read_text(encoding="utf-8")
    refs = _Refs()
    refs.feed(text)
    # summary + 4 metric tables of Table 4.1 + axle positions + J forms + parameters + with
    # gravity + figures without counterpart + metadata + Smith's layouts (Chapter 2) + the
    # layout study without and with gravity
    assert refs.tables == 1 + 4 + 1 + 1 + 1 + 1 + 1 + 1 + 1 + 2
    layouts = text[text.index('id="table-layouts"'):]
    layouts = layouts[:layouts.index("</table>")]
    for name in ("S1", "S2", "S3", "S4", "S5", "S6", "S7", "S8", "Ning"):
        assert f">{name}<" in layouts, name
    body = text[text.index('id="tables"'):text.index('id="notes"')]
    cells = re.findall(r"<td[^>]*>([^<]*)</td>", body)
    cmp = compare_with_thesis(case1)
    for printed in cmp.printed:
        assert printed in cells, f"printed value {printed} not in the report's tables"
    table41 = body[body.index('id="table-case1-'):body.index('id="table-axles"')]
    assert "mismatch" not in table41                          # case 1 agrees everywhere
    assert table41.count("<tr>") == 4 * (2 + 9)               # 2 header rows + 9 pairs each
    assert "108/108 agree" in text


def test_the_layout_study_is_a_chapter_of_the_report(built, tmp_path, capsys):
    """--layouts FILE: the study's tables (its numbers as layouts.json has them), its front
    figure, its conclusions and its JSON in data/; a file that is not one is one line."""
    import json

    from ridecomfort.thesis import layout_study as study
    text = (built / "index.html").read_text(encoding="utf-8")
    data = json.loads((built / "data" / "layouts.json").read_text(encoding="utf-8"))
    table = text[text.index('id="table-layouts-without-gravity"'):]
    table = table[:table.index("</table>")]
    for r in data["results"]:
        if not r["gravity"]:
            assert f"{r['objective']:.4f}" in table, r
    assert "Beyond the thesis: the best layout at every inerter site" in text
    assert "layouts_fronts" in text and (built / "figures" / "layouts_fronts.png").is_file()
    notes = text[text.index('id="notes"'):]
    assert "the parallel inerter (S3, the thesis&#x27;s)" in notes or "S3, the thesis" in notes
    results, _ = study.results_from_json(json.dumps(data))
    s1 = next(r for r in results if r.layout == "S1" and not r.gravity)
    s3 = next(r for r in results if r.layout == "S3" and not r.gravity)
    assert f"{100 * (1 - s3.objective / s1.objective):.1f} %" in notes
    bad = tmp_path / "bad.json"
    bad.write_text('{"results": [{"site": 1}]}')
    code = main(["reproduce", "--out", str(tmp_path / "r"), "--layouts", str(bad)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "is not the layouts.json" in err, err
    assert not (tmp_path / "r").exists()


def test_order_figures_tables_notes(built):
    text = (built / "index.html").read_text(encoding="utf-8")
    i_fig, i_tab, i_notes = (text.index(f'id="{k}"') for k in ("figures", "tables", "notes"))
    assert i_fig < i_tab < i_notes
    for k in ("k_trr", "wl", "eq. 66-67", "Table 3.7", "Seat inertance step", "250 m"):
        assert k in text[i_notes:], k
    meta = text[text.index('id="metadata"'):]
    assert "SHA-256" in meta and report.parameters_sha256() in meta


@pytest.mark.parametrize("option, value", [("--road-length", "5"), ("--road-length", "nan"),
                                           ("--road-length", "inf"), ("--fs", "100")])
def test_bad_time_domain_options_are_one_line_errors(capsys, tmp_path, option, value):
    code = main(["reproduce", "--out", str(tmp_path / "r"), option, value])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert ("road" if option == "--road-length" else "sampling rate") in err
    assert not (tmp_path / "r").exists()                      # nothing written


def test_without_exudyn_the_verification_figures_are_left_out_with_a_note(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    assert report.verification_function() is not None            # the test extra has Exudyn
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "exudyn" else real(name, *a))
    assert report.verification_function() is None


# ----------------------------------------------------------------------------- issue 10 items
def _notes(text):
    import html
    return html.unescape(text[text.index('id="notes"'):text.index('id="metadata"')])


def test_verification_section_and_its_figures_are_present(built):
    text = (built / "index.html").read_text(encoding="utf-8")
    for stem in ("fig3_07_verification_inputs", "fig3_08_12_verification_outputs"):
        assert f'src="figures/{stem}.png"' in text, stem
        assert (built / "figures" / f"{stem}.png").is_file()
        assert (built / "figures" / f"{stem}.svg").is_file()
    notes = _notes(text)
    assert "Model verification (Figs. 3.7-3.12)" in notes
    # the sentences built from the Verification's fields (a misspelt field read through a
    # getattr default once dropped one silently)
    assert re.search(r"differ by at most [0-9.]+ % \(normalised RMS\)", notes)
    m = re.search(r"gravity's geometric stiffness changes the Wd-weighted fore-aft seat "
                  r"acceleration by ([+-][0-9.]+) % and the Wk-weighted vertical one by "
                  r"([+-][0-9.]+) %", notes)
    assert m, "the stationary-effect sentence of the verification note is missing"
    assert abs(float(m.group(1))) > abs(float(m.group(2)))    # fore-aft is the one affected


def test_a_failing_verification_fails_the_build(monkeypatch, tmp_path):
    def broken(fs):
        raise ValueError("deliberately broken twin")
    monkeypatch.setattr(report_figures, "verification_data", broken)   # where it is called
    with pytest.raises(ValueError, match="deliberately broken"):
        report._verification_figures(report._Figures(tmp_path), report.ReportOptions())


def _metadata_rows(text):
    meta = text[text.index('id="metadata"'):]
    return dict(re.findall(r"<tr><td>([^<]*)</td><td>([^<]*)</td></tr>", meta))


def test_metadata_has_the_git_commit(built):
    import subprocess
    rows = _metadata_rows((built / "index.html").read_text(encoding="utf-8"))
    module = Path(report.__file__)
    src = module.parent
    tracked = subprocess.run(["git", "-C", str(src), "ls-files", "--error-unmatch", module.name],
                             capture_output=True).returncode == 0
    if tracked:
        head = subprocess.run(["git", "-C", str(src), "rev-parse", "HEAD"], capture_output=True,
                              text=True).stdout.strip()
        assert rows["git commit"].split()[0] == head
    else:
        assert rows["git commit"] == "unknown"


def test_git_commit_is_unknown_outside_a_checkout_or_without_git(tmp_path, monkeypatch):
    assert report.git_commit(tmp_path) == "unknown"            # not a checkout
    monkeypatch.setenv("PATH", str(tmp_path))                   # no git at all
    assert report.git_commit() == "unknown"


def test_case4_best_pair_per_direction(case4):
    best = report_data.best_pairs(case4)
    g = case4.grid
    assert set(best) == {"x", "z"}
    for axis in ("x", "z"):
        row, j = best[axis]
        assert row.name == g[f"J_{axis}"].idxmin() and j == pytest.approx(g[f"J_{axis}"].min())
    text = report.case4_best_text(case4)
    for axis, word in (("x", "fore-aft"), ("z", "vertical")):
        row = best[axis][0]
        assert f"{word} (minimum J_{axis} = {best[axis][1]:.4f}): {report_data._pair_text(row)}" in text
    summary = report.summary_table({"case4": (case4, compare_with_thesis(case4))})
    cell = summary.rows[0][3].text
    assert cell.startswith("fore-aft: " + report_data._pair_text(best["x"][0]))
    assert "vertical: " + report_data._pair_text(best["z"][0]) in cell


def _expand(numbers: str) -> set:
    out = set()
    for part in numbers.split(","):
        part = part.strip()
        if "-" in part:
            lo, hi = part.split("-")
            ch = lo.split(".")[0]
            out.update(f"{ch}.{i}" for i in range(int(lo.split(".")[1]), int(hi.split(".")[1]) + 1))
        elif part:
            out.add(part)
    return out


def test_thesis_figure_list_is_complete_and_explained():
    rows = report.thesis_figures()
    numbers = [r["figure"] for r in rows if r["figure"][0].isdigit()]
    expected = ([f"2.{i}" for i in range(1, 22)] + [f"3.{i}" for i in range(1, 17)]
                + [f"4.{i}" for i in range(1, 50)])
    assert numbers == expected                          # each once, in the thesis's order
    for r in rows:
        assert r["counterpart"] in ("report", "none"), r
        assert bool(r["reason"]) == bool(r["kind"]) == (r["counterpart"] == "none"), r
    drawable = set().union(*(_expand(n) for c in report.CASE_FIGURES.values() for n in c.values()))
    assert all(r["counterpart"] == "report" for r in rows if r["figure"] in drawable)


def test_every_thesis_figure_is_shown_or_listed_with_a_reason(built):
    text = (built / "index.html").read_text(encoding="utf-8")
    shown = set().union(*(_expand(n) for n in re.findall(r"<b>Thesis Figs?\. ([0-9.,\- ]+?):", text)))
    table = text[text.index('id="table-no-counterpart"'):]
    table = table[:table.index("</table>")]
    listed = set()
    for number, why in re.findall(r"<tr><td class=\"num\">([^<]+)</td>(?:<td[^>]*>[^<]*</td>){2}"
                                  r"<td>([^<]*)</td></tr>", table):
        assert why.strip(), number
        listed |= _expand(number) if number[0].isdigit() else {number}
    thesis = {r["figure"] for r in report.thesis_figures()}
    assert thesis - shown - listed == set()
    assert shown & listed == set()
    assert {f"4.{i}" for i in range(12, 50)} <= listed       # cases 2-4 not in this build


def test_left_out_names_missing_engines_and_the_build_prints_it(report_build):
    opts = report.ReportOptions(cases=("case1",))
    items = report.left_out(opts, exudyn=False, chromium=False)
    text = "; ".join(f"{o.what}: {o.why}" for o in items)
    assert "Figs. 3.7-3.12" in text and "Exudyn is not installed" in text
    assert "screenshot.png" in text and "no Chromium found" in text
    assert "Table(s) 4.2, 4.3, 4.4" in text
    assert not any("Exudyn" in o.why or "Chromium" in o.why
                   for o in report.left_out(opts, exudyn=True, chromium=True))
    stdout = report_build[1]
    assert "left out: Table(s) 4.2, 4.3, 4.4 and their figures (case2, case3, case4): not in --cases" in stdout


def _model_lever(strut, body):
    """The lever arm [m] of ``body``'s attachment as the model's strut kinematics use it."""
    theta = {"cab": "theta_c", "tractor": "theta_tr", "trailer": "theta_st"}.get(body)
    if theta is None:
        return 0.0
    coef = strut.dofs.get(theta, 0.0)
    side = {"cab": ("z_c", "x_c"), "tractor": ("z_tr", "x_tr"), "trailer": ("z_tr", None)}[body]
    horizontal = any(k.startswith("x_") for k in strut.dofs)
    if horizontal:                                      # point moves by x + h theta
        return coef * np.sign(strut.dofs[side[1]])
    return -coef * np.sign(strut.dofs[side[0]])         # point moves by z - l theta


def test_vehicle_drawing_follows_the_model():
    from ridecomfort.thesis.vehicle_layout import layout
    from ridecomfort.vehicles.tractor_semitrailer import tractor_semitrailer
    params = default_parameters()
    model = tractor_semitrailer(params)
    lay = layout(params)
    drawn = {s.name: s for s in lay.struts}
    assert set(drawn) == {s.name for s in model.struts}
    names = [n for s in lay.struts for _, n in s.elements]
    kinds = {"stiffness", "damping", "inertance"}
    assert sorted(names) == sorted(n for n, spec in params.specs.items() if spec.kind in kinds)
    for strut in model.struts:
        d = drawn[strut.name]
        for kind, name in d.elements:
            assert name[0] == {"spring": "k", "damper": "c", "inerter": "b"}[kind]
            value = {"spring": strut.k, "damper": strut.c, "inerter": strut.b}[kind]
            assert params[name] == value, (strut.name, name)
        for body, lever in d.lever.items():
            assert lever == pytest.approx(_model_lever(strut, body), abs=1e-12), (strut.name, body)
    # axle positions are the geometric ones of the model
    from ridecomfort.vehicles.tractor_semitrailer import geometric_axle_positions
    assert np.allclose([-x for x in lay.axle_x], geometric_axle_positions(params))


def test_legend_check_sees_a_covered_trace():
    from ridecomfort.thesis import plots
    fig = plots._new_figure(6, 4)
    ax = fig.add_subplot()
    x = np.linspace(0, 1, 200)
    ax.plot(x, np.ones_like(x), label="flat")       # runs through the middle
    ax.legend(loc="center")
    assert plots.legend_overlaps(fig)


class _Recorder(report._Figures):
    def add(self, stem, thesis, title, caption, section, fig):
        from ridecomfort.thesis import plots
        self.overlaps = getattr(self, "overlaps", {})
        bad = plots.legend_overlaps(fig)
        if bad:
            self.overlaps[stem] = bad
        self.entries.append(stem)


def test_no_legend_covers_a_trace_in_the_report_figures(case1, tmp_path):
    from ridecomfort.thesis import plots
    figs = _Recorder(tmp_path)
    road = report.Road.iso("A")
    report._chapter2(figs, road)
    report._vehicle_figure(figs)
    profile = report.synthesize(road, 200.0, 1)
    report._profile_figures(figs, profile, road, report.PROFILE_SPACING, 1)
    # every kind of figure of Chapter 4 (case 4 draws the same kinds)
    sims = dict(signals=report.pair_time_histories(case1, profile, report.CAB_RESPONSES),
                length=200.0, fs=report.DEFAULT_FS)
    report._case_figures(figs, case1, report.pair_spectra(case1), sims)
    report._methodology(figs, case1)
    t = np.linspace(0, 5, 3000)
    panels = [("y [mm]", [plots.Trace(t, np.sin(7 * t), "linear"),
                          plots.Trace(t, np.sin(7 * t + 0.2), "multibody twin", "tab:red", "--")],
               "panel")] * 3
    figs.add("overlays", "3.8-3.12", "", "", "", plots.overlays(panels))
    assert len(figs.entries) >= 18
    assert not getattr(figs, "overlaps", {}), figs.overlaps


def test_with_gravity_section_table_figure_and_conclusions(built):
    """Issue: gravity. The report re-checks the thesis with gravity's geometric stiffness: a
    table of the cases with and without K_g, a figure against speed, generated conclusions."""
    from ridecomfort.thesis import gravity_study as gs

    text = (built / "index.html").read_text(encoding="utf-8")
    assert 'id="table-gravity"' in text
    assert (built / "figures" / "gravity_speed.png").is_file()
    assert 'src="figures/gravity_speed.png"' in text
    c = gs.compare_case("case1")
    lo, hi = c.change_range("heavy", gs.FORE_AFT)
    table = text[text.index('id="table-gravity"'):]
    table = table[:table.index("</table>")]
    assert f"{lo:+.0f} ... {hi:+.0f}" in table           # the computed fore-aft range with K_g
    notes = text[text.index('id="notes"'):]
    assert "With gravity: which conclusions hold" in notes
    assert "unchanged with gravity in case1" in notes
    assert "Fore-aft conclusions need the gravity model" in notes


def test_reproduce_gravity_builds_every_case_model_with_gravity():
    """reproduce --gravity: the studies, and the models of the spectra and time histories drawn
    from them, carry gravity's stiffness; the run metadata says which linear model was used."""
    from ridecomfort.gravity import STANDARD_GRAVITY
    from ridecomfort.thesis.cases import run_case

    result = run_case("case1", gravity=STANDARD_GRAVITY)
    assert result.gravity == STANDARD_GRAVITY
    model = report_data.configuration_model(result, 1.2, 0.4, 300.0)
    assert model.preloads
    assert not report_data.configuration_model(run_case("case1"), 1.2, 0.4, 300.0).preloads
    meta = report.run_metadata(1.0, report.ReportOptions(cases=("case1",),
                                                         gravity=STANDARD_GRAVITY),
                               report.Road.iso("A"), False, 1)
    assert "K_g" in meta["linear model"]
    plain = report.run_metadata(1.0, report.ReportOptions(cases=("case1",)),
                                report.Road.iso("A"), False, 1)
    assert "no gravity" in plain["linear model"]
