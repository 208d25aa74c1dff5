"""The hostile-input corpus of issue 26 as a data-driven test: one test per case of ``tests/corpus``.

The cases are data (``tests/corpus/*.toml``, format in ``tests/corpus/runner.py``); a case known to
fail carries ``xfail = "finding N: ..."`` and is a strict xfail here, so a fix that makes it pass
is noticed (drop its xfail then). The cases marked ``fast`` run in the quick suite; the whole
corpus is ``slow``. ``python tools/hostile_corpus.py`` runs the same cases and prints
tried/handled per area.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "corpus"))
import runner  # noqa: E402

CASES = runner.load_cases()


def _params(cases):
    out = []
    for c in cases:
        marks = [] if c.fast else [pytest.mark.slow]
        if c.skip:
            marks.append(pytest.mark.skip(reason=c.skip))
        if c.xfail:
            marks.append(pytest.mark.xfail(strict=not c.data.get("flaky", False), reason=c.xfail))
        out.append(pytest.param(c, id=c.name, marks=marks))
    return out


@pytest.fixture(scope="module", autouse=True)
def _zygote():
    yield
    if runner._ZYGOTE is not None:
        runner._ZYGOTE.close()
        runner._ZYGOTE = None


@pytest.mark.parametrize("case", _params(CASES))
def test_corpus_case(case, tmp_path):
    r = runner.run_case(case, tmp_path / "case")
    assert r.ok, f"{case.name}: {r.reason}; exit {r.code()}: {r.last_line()!r}"


def test_corpus_is_well_formed():
    """Every case names its area's file, has a known expectation shape and a unique id; xfails say why."""
    assert len(CASES) > 1000
    assert sum(c.fast for c in CASES) >= 20
    for c in CASES:
        assert c.area in runner.AREAS
        if c.xfail:
            assert c.xfail.startswith(("finding ", "new: ")), c.name
        for s in runner.steps_of(c):
            assert ("argv" in s) != ("python" in s) or "sleep" in s, c.name
