"""The virtual study: determinism across worker counts, table, figures, recording."""

import csv
import math
import shutil

import numpy as np
import pytest
from matplotlib import image as mpimg

from sc_drake.study.protocol import StudyConfig
from sc_drake.study.runner import run_study
from sc_drake.study.settings import StudySettings
from sc_drake.study.stats import format_table, mean_ci95, summarize

SMALL = StudyConfig(
    StudySettings(
        n_operators=2, manual_cycles=3, assisted_cycles=3, demo_cycles=2, seed=7, population="hand"
    )
)


def test_mean_ci95_by_hand():
    """Student-t CI: values 1, 2, 3 → mean 2, half-width t(0.975, 2)·1/√3 = 2.4841."""
    m, lo, hi = mean_ci95(np.array([1.0, 2.0, 3.0]))
    assert m == 2.0
    assert hi - m == pytest.approx(4.302652729749464 / np.sqrt(3), rel=1e-9)
    assert m - lo == pytest.approx(hi - m)
    with pytest.raises(ValueError, match="empty"):
        mean_ci95(np.array([]))


def test_groups_sum_dirt_and_average_time():
    """Groups of three: dirt summed, cycle time averaged; an incomplete group is left out."""
    ops = [
        {"bsc": ([10.0, 20.0, 30.0, 40.0, 50.0, 60.0], [1.0, 1.0, 1.0, 2.0, 2.0, 2.0])},
        {"bsc": ([12.0, 22.0, 32.0], [0.5, 0.5, 0.5])},
    ]
    rows = {(r.cycles, r.metric): r for r in summarize(ops, {"bsc": 6})}
    assert rows[("1-3", "cycle_time_s")].mean == pytest.approx((20.0 + 22.0) / 2)
    assert rows[("1-3", "dirt_kg")].mean == pytest.approx((3.0 + 1.5) / 2)
    assert rows[("4-6", "dirt_kg")].n == 1 and rows[("4-6", "dirt_kg")].mean == 6.0
    assert rows[("1-3", "dirt_lb")].mean == pytest.approx(2.25 * 2.2046226218, rel=1e-9)


@pytest.fixture(scope="module")
def studies(tmp_path_factory):
    """The same small study with 1 worker and with 2 Dask workers."""
    out1 = tmp_path_factory.mktemp("study1")
    out2 = tmp_path_factory.mktemp("study2")
    r1 = run_study(SMALL, out1, workers=1, progress=False)
    r2 = run_study(SMALL, out2, workers=2, progress=False)
    yield r1, r2
    shutil.rmtree(out1, ignore_errors=True)
    shutil.rmtree(out2, ignore_errors=True)


@pytest.mark.slow
def test_one_and_two_workers_give_identical_numbers(studies):
    """results.csv is byte-identical with --workers 1 and --workers 2."""
    r1, r2 = studies
    assert r1.files["results"].read_text() == r2.files["results"].read_text()
    for a, b in zip(r1.operators, r2.operators, strict=True):
        for stage in a.stages:
            assert a.stages[stage].cycle_times == b.stages[stage].cycle_times
            assert a.stages[stage].dirt_kg == b.stages[stage].dirt_kg
        np.testing.assert_array_equal(a.subgoals_adjusted, b.subgoals_adjusted)


@pytest.mark.slow
def test_results_table_long_form(studies):
    """results.csv has the long-form columns and every stage × group × metric with its CI."""
    r1, _ = studies
    with r1.files["results"].open() as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["stage", "cycles", "metric", "mean", "ci95_low", "ci95_high", "n"]
    keys = {(r["stage"], r["cycles"], r["metric"]) for r in rows}
    for stage in ("manual", "bsc", "bsc_sa"):
        for metric in ("cycle_time_s", "dirt_kg", "dirt_lb"):
            assert (stage, "1-3", metric) in keys
    for r in rows:
        assert int(r["n"]) >= 1
        if int(r["n"]) >= 2:
            assert float(r["ci95_low"]) <= float(r["mean"]) <= float(r["ci95_high"])
        else:  # one scored operator: a mean without an interval
            assert math.isfinite(float(r["mean"]))
            assert math.isnan(float(r["ci95_low"])) and math.isnan(float(r["ci95_high"]))
    assert "paper" in format_table(r1.rows)


def _not_blank(path):
    img = mpimg.imread(path)[..., :3]
    return img.std() > 0.05 and (img.mean(axis=2) < 0.9).mean() > 0.02


@pytest.mark.slow
def test_figures_have_content(studies):
    """Fig. 13 has one bar colour per stage; Fig. 15 draws wireframes; neither is blank."""
    r1, _ = studies
    img = mpimg.imread(r1.files["fig13"])[..., :3]
    assert _not_blank(r1.files["fig13"]) and _not_blank(r1.files["fig15"])
    from matplotlib.colors import to_rgb

    from sc_drake.study.figures import STAGE_COLORS

    for color in STAGE_COLORS.values():
        c = np.array(to_rgb(color))
        assert (np.abs(img - c).max(axis=2) < 0.03).sum() > 200, f"no bars of colour {color}"


@pytest.mark.slow
def test_recording_written(studies):
    """A Meshcat recording of operator 0's BSC/SA stage is saved as standalone HTML."""
    r1, _ = studies
    html = r1.files["recording"].read_text()
    assert "data:application/octet-binary;base64" in html and len(html) > 100_000


@pytest.mark.slow
@pytest.mark.browser
def test_recording_renders_in_headless_chromium(studies, chromium, tmp_path):
    """The study's HTML recording opens in headless Chromium and renders a non-blank scene."""
    from browser_util import JS_MESH_COUNT, HeadlessChromium, gray_std, load_rgb

    r1, _ = studies
    with HeadlessChromium(800, 600, binary=chromium) as browser:
        browser.navigate(r1.files["recording"].resolve().as_uri(), timeout=60)
        browser.wait_for(f"{JS_MESH_COUNT} >= 10", timeout=60)
        browser.evaluate("viewer.animator.pause(); viewer.animator.seek(5.0); 1")
        shot = browser.screenshot(tmp_path / "study_recording.png")
    assert gray_std(load_rgb(shot)) > 0.02, "the screenshot is blank"
