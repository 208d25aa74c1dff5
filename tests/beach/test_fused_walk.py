"""The walk across and along the shore in one pass (issue 24): the same numbers as the two passes it replaces,
and fused only where nothing steps between them. The scenes run the general path (``step_path``): a 2D beach
of the shipped processes would take the fast path, whose first half-step is this walk and whose second is
drawn elsewhere (tests/beach/test_longshore.py checks it)."""
from __future__ import annotations

import pytest

import beachsim.beach.model as model
from beachsim.beach import Beach
from beachsim.beach.processes.fused_walk import WalkAcrossAndAlong, fuse_walks
from beachsim.beach.processes.longshore import LongshoreTransport
from testkit import assert_same_data, scene
from test_longshore import BEACH_2D

ADJACENT = ["transport", "abrasion", "friction", "longshore_transport"]


def _two_passes(monkeypatch):
    monkeypatch.setattr(model, "fuse_walks", lambda ops, clock=None: list(ops))


def _steps(cfg):
    b = Beach(cfg)
    ds = b.run()
    return [p.name for p in b._driver.transport_ops], ds


@pytest.mark.parametrize("splitting, noises", [("strang", ("gaussian", "gaussian")), ("lie", ("gaussian", "gaussian")),
                                               ("strang", ("two_point", "gaussian")),
                                               ("lie", ("gaussian", "two_point"))])
@pytest.mark.parametrize("processes, ends", [
    (ADJACENT, ("closed", "closed")),
    (ADJACENT, ("open", "open")),  # exports at both ends, Brownian-bridge draws
    (["transport", "abrasion", "friction", "supply", "longshore_transport"], ("open", "fed")),  # new pebbles placed
])
def test_one_pass_gives_the_two_passes_numbers_bit_for_bit(monkeypatch, splitting, noises, processes, ends):
    cfg = scene(BEACH_2D, processes=processes, time={"splitting": splitting, "t_end": 0.2}, step_path="general",
                transport={"noise": noises[0]},
                longshore_transport={"start_boundary": ends[0], "end_boundary": ends[1], "noise": noises[1]})
    names, fused = _steps(cfg)
    assert "transport+longshore_transport" in names
    if "open" in ends:
        assert int(fused.exported_count_start.isel(time=-1)) > 0
    _two_passes(monkeypatch)
    names, ref = _steps(cfg)
    assert "transport+longshore_transport" not in names
    assert_same_data(ref, fused)


def test_one_pass_is_independent_of_the_threads():
    cfg = scene(BEACH_2D, processes=ADJACENT, time={"t_end": 0.1}, step_path="general",
                longshore_transport={"start_boundary": "open", "end_boundary": "closed"})
    assert_same_data(Beach(cfg).run(), Beach(scene(cfg, threads=2)).run())


def test_walks_are_fused_only_when_adjacent_shipped_and_unforced():
    b = Beach(scene(BEACH_2D, time={"t_end": 0.02}))  # export steps between transport and longshore_transport
    b.run()
    assert [p.name for p in b._driver.transport_ops] == ["supply", "transport", "export", "longshore_transport"]
    b = Beach(scene(BEACH_2D, processes=ADJACENT, time={"t_end": 0.02}))
    b.run()
    ops = b._driver.transport_ops
    assert len(ops) == 1 and isinstance(ops[0], WalkAcrossAndAlong)
    plain = [ops[0].tr, ops[0].ls]
    assert fuse_walks(plain, clock=object()) == plain  # a time forcing may scale or skip either step

    class MyLongshore(LongshoreTransport):
        pass

    mine = object.__new__(MyLongshore)
    mine.ctx = ops[0].ls.ctx
    assert fuse_walks([plain[0], mine]) == [plain[0], mine]  # a user's subclass keeps its own step


def test_a_run_with_one_pass_resumes_bit_for_bit(tmp_path):
    from beachsim.beach import resume
    from testkit import stop_after

    cfg = scene(BEACH_2D, processes=["transport", "abrasion", "friction", "supply", "longshore_transport"],
                time={"t_end": 0.23}, output={"snapshot_times": [0.0, 0.1]})
    ref = Beach(cfg).run(tmp_path / "ref.nc")
    out = tmp_path / "run.nc"
    Beach(cfg).run(out, stop=stop_after(9), checkpoint_seconds=None)
    assert_same_data(ref, resume(out))
