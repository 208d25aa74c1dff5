"""Every fenced Python snippet of README.md and docs/*.md runs as written.

The blocks of one file run in order in one namespace (later blocks may use
names of earlier ones), in a temporary working directory, so that a doc that
drifts from the code fails here. A block right after a line
``<!-- no-run -->`` is skipped: only for what cannot run here (none at
present). The README's "Reading the output" block reads
``outputs/combined.nc``, which ``make run`` writes; here a small run of the
same scene writes it. ``my_processes`` (imported by the README's user-process
example) is the ``Wind`` block of docs/beach_model.md, as that doc says.
"""
from __future__ import annotations

import os
import re
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DOCS = [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]
NO_RUN = "<!-- no-run -->"
FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)


def python_blocks(path: Path) -> list[tuple[int, str, bool]]:
    """(first line number, code, skipped) of each fenced ```` ```python ```` block of a Markdown file."""
    text = path.read_text(encoding="utf-8")
    blocks = []
    for m in FENCE.finditer(text):
        before = text[:m.start()].rstrip().splitlines()
        skipped = bool(before) and before[-1].strip() == NO_RUN
        blocks.append((text.count("\n", 0, m.start()) + 2, m.group(1), skipped))
    return blocks


def _wind_block() -> str:
    code = [c for _, c, _ in python_blocks(REPO / "docs" / "beach_model.md") if "class Wind(Process)" in c]
    assert len(code) == 1, "docs/beach_model.md should hold exactly one Wind process block"
    return code[0]


def test_the_documents_have_snippets():
    found = {p.name for p in DOCS if python_blocks(p)}
    assert {"README.md", "beach_model.md", "accuracy.md", "markov.md", "pde.md", "cli.md"} <= found


#: documents whose snippets take long (a PDE solve, an ensemble on a cluster, a full CLI run): slow
SLOW_DOCS = {"pde.md", "ensembles.md", "cli.md"}


@pytest.mark.parametrize("doc", [pytest.param(p, marks=pytest.mark.slow) if p.name in SLOW_DOCS else p
                                 for p in DOCS if python_blocks(p)], ids=lambda p: p.name)
def test_snippets_run(doc, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.delenv("BEACHSIM_SCENARIOS", raising=False)
    (tmp_path / "my_processes.py").write_text(_wind_block(), encoding="utf-8")
    if doc.name == "README.md":
        from beachsim.cli import main
        assert main(["run", "combined", "--set", "initial.count=400", "--set", "time.t_end=0.2",
                     "--out", "outputs/combined.nc", "--quiet"]) == 0
    namespace: dict = {"__name__": f"snippets_{doc.stem}"}
    from beachsim.box import friction as fr

    laws_before = set(fr.friction_law_names())
    try:
        for n, (line, code, skipped) in enumerate(python_blocks(doc)):
            if skipped:
                continue
            # a real file per block: numba's cache=True needs the source on disk; tracebacks name it
            f = tmp_path / f"{doc.stem}_line{line}.py"
            f.write_text(code, encoding="utf-8")
            try:
                exec(compile(code, str(f), "exec"), namespace)
            except Exception as e:
                raise AssertionError(f"{doc.relative_to(REPO)}:{line}: snippet {n + 1} raised "
                                     f"{type(e).__name__}: {e}") from e
    finally:
        sys.modules.pop("my_processes", None)
        for name in set(fr.friction_law_names()) - laws_before:  # a doc's example law is the doc's only
            fr.unregister_friction_law(name)
        import matplotlib.pyplot as plt
        plt.close("all")
    assert os.getcwd() == str(tmp_path)
