"""Tests of the identification figures (sc_drake.identification.figures)."""

import numpy as np
import pytest

from sc_drake.identification import (
    IdentificationParams,
    SubgoalIdentifier,
    SyntheticDemoParams,
    generate_demo,
)
from sc_drake.identification.figures import (
    ClusteredDemo,
    is_excavator_states,
    plot_wireframes,
    write_fit_figures,
)

PNG = b"\x89PNG\r\n\x1a\n"


def test_excavator_state_names_are_detected():
    """Joint names in order (any spelling) are excavator states; others are not."""
    assert is_excavator_states(("q_swing", "q_boom", "q_stick", "q_bucket"))
    assert is_excavator_states(("Swing angle", "BOOM", "stick (rad)", "bucket_q"))
    assert not is_excavator_states(("q_boom", "q_swing", "q_stick", "q_bucket"))
    assert not is_excavator_states(("a", "b"))


def test_excavator_figures_are_written(tmp_path):
    """An excavator demo gives the MCV, scatter and wireframe PNGs."""
    demo = generate_demo(SyntheticDemoParams(n_cycles=1), seed=0)
    ident = SubgoalIdentifier(IdentificationParams())
    ident.fit(demo.log)
    paths = write_fit_figures(tmp_path / "ex", demo.log, ident)
    names = ["ex_mcv.png", "ex_scatter.png", "ex_visits.png", "ex_wireframes.png"]
    assert [p.name for p in paths] == names
    assert all(p.read_bytes()[:8] == PNG and p.stat().st_size > 10_000 for p in paths)


@pytest.mark.parametrize("m", [1, 2])
def test_low_dimensional_figures_have_no_wireframes(tmp_path, m):
    """m = 1 and m = 2 demos give MCV and scatter figures only; wireframes refuse them."""
    wps = ((0.0,), (1.0,), (0.4,)) if m == 1 else ((0.0, 0.0), (1.0, 0.0), (0.5, 1.0))
    demo = generate_demo(SyntheticDemoParams(waypoints=wps, v_max=(1.0,) * m), seed=1)
    ident = SubgoalIdentifier(IdentificationParams())
    model = ident.fit(demo.log)
    mask, labels = ident.distribution_mask_, ident.labels_
    paths = write_fit_figures(tmp_path / "p", demo.log, ident)
    assert [p.name for p in paths] == ["p_mcv.png", "p_scatter.png", "p_visits.png"]
    assert all(p.read_bytes()[:8] == PNG for p in paths)
    with pytest.raises(ValueError, match="4 excavator joints"):
        plot_wireframes(ClusteredDemo(demo.log, model, mask, labels), tmp_path / "w.png")
    assert np.all(np.isfinite(model.subgoals))
