"""``beachsim.plots.paper_figures``: every registered figure is produced or reported, never silently lost."""
from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest
from matplotlib.figure import Figure

from beachsim.plots import paper_figures as pf


def test_registry_covers_the_paper_s_figures():
    assert set(pf.FIGURES) == {"fig1", "fig2a", "fig2bc", "fig3", "fig5a", "fig5b", "fig6a", "fig6b", "fig7",
                               "fig8"}


def test_failures_and_missing_modules_are_reported_and_do_not_stop_the_rest(tmp_path, monkeypatch):
    def broken(quick):
        raise RuntimeError("no good")

    def missing(quick):
        raise ImportError("No module named 'beachsim.nothing'")

    def not_a_figure(quick):
        return [("x", object())]

    def fine(quick):
        fig = Figure()
        fig.subplots().plot([0, 1], [0, quick])
        return [("fine_quick" if quick else "fine", fig)]

    monkeypatch.setattr(pf, "FIGURES", {"a": ("broken", broken), "b": ("missing", missing),
                                        "c": ("wrong type", not_a_figure), "d": ("fine", fine)})
    seen = []
    res = pf.generate(tmp_path, quick=True, log=seen.append)
    assert [r.status for r in res] == ["failed", "skipped", "failed", "ok"]
    assert "RuntimeError: no good" in res[0].note and "not available" in res[1].note
    assert res[3].path == tmp_path / "fine_quick.png" and res[3].path.is_file()
    assert seen == res  # the log sees every result as it happens
    with pytest.raises(ValueError, match="unknown figure name.*'e'"):
        pf.generate(tmp_path, only=["e"])


def test_file_names_carry_the_parameters(tmp_path):
    res = pf.generate(tmp_path, only=["fig2a", "fig5a"])
    names = [r.path.name for r in res]
    assert names[0] == "fig2a_steady_state_typeI-y0.278-0.329-r0.5mm_typeII-y0.83-0.91-r0.1mm.png"
    assert names[1] == "fig5a_self_dual_friction10_fp0.5-0.8_nus2.489_nur1.91.png"
