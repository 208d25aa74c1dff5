"""The hostile-input corpus of issue 26 as a data-driven test: one test per case of ``tests/corpus``.

The cases are data (``tests/corpus/*.toml``, format in ``tests/corpus/runner.py``); a case known to
fail carries ``xfail = "finding N: ..."`` and is a strict xfail here, so a fix that makes it pass
is noticed (drop its xfail then).

Which cases run where (the whole corpus takes about 17 minutes on the project's 2-core machine,
more than ``make test`` may take):

* the cases marked ``fast``: the quick suite (``make test-fast``);
* a fixed sample of the rest (:func:`in_sample`: every case whose name's CRC-32 falls in the
  area's share, so the same cases each run): ``slow``, part of ``make test``;
* everything: ``make corpus`` (``BEACHSIM_CORPUS=all``), or ``python tools/hostile_corpus.py``,
  which prints tried/handled per area.
"""
from __future__ import annotations

import os
import sys
import zlib
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "corpus"))
import runner  # noqa: E402

CASES = runner.load_cases()
FULL = os.environ.get("BEACHSIM_CORPUS") == "all"
#: one case in N of each kind runs in ``make test``: the schema matrix (about 2400 cases of 0.15 s),
#: the written bad inputs (about 360 of 0.15 s) and the other areas (about 210 of 3 s, many start a
#: fresh ``python -m beachsim`` or wait for a signal); about 40 s together
SAMPLE_EVERY = {"matrix": 40, "bad_inputs": 4, "other": 48}


#: the first case of every area is in the sample too, so each area runs in make test
FIRST = {next(c.name for c in CASES if c.area == a) for a in runner.AREAS if any(c.area == a for c in CASES)}


def in_sample(case) -> bool:
    """Whether ``case`` belongs to the fixed sample that ``make test`` runs (module docstring)."""
    if case.name in FIRST:
        return True
    kind = ("matrix" if "/matrix-" in case.name else "bad_inputs") if case.area == "bad_inputs" else "other"
    return zlib.crc32(case.name.encode()) % SAMPLE_EVERY[kind] == 0


def _params(cases):
    out = []
    for c in cases:
        marks = [] if c.fast else [pytest.mark.slow]
        if not (c.fast or FULL or in_sample(c)):
            marks.append(pytest.mark.skip(reason="outside make test's sample of the corpus: make corpus runs it"))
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
