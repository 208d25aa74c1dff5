"""Run the hostile-input corpus of issue 26 (tests/corpus) and print tried/handled per area.

    python tools/hostile_corpus.py                    # every area
    python tools/hostile_corpus.py --area extremes    # one area (repeatable)
    python tools/hostile_corpus.py --match forcing    # only cases whose AREA/ID contains the text
    python tools/hostile_corpus.py --json out.json    # also every result as JSON

A case is handled when it behaves as its data says (tests/corpus/runner.py); the list after the
table gives every case that is not, with its exit code and last stderr line, tagged with the
finding of issue 26 it is known as (its xfail) or NEW. Exit code: 0 when every unhandled case is
a known finding, 1 when a case without an xfail fails or a case with one passes (drop the xfail).
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "corpus"))
import runner  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--area", action="append", choices=runner.AREAS)
    ap.add_argument("--match", default="")
    ap.add_argument("--exclude", action="append", default=[], help="leave out cases whose AREA/ID contains this")
    ap.add_argument("--json")
    ap.add_argument("--keep", action="store_true", help="keep the cases' directories (printed)")
    args = ap.parse_args(argv)
    cases = [c for c in runner.load_cases(tuple(args.area or runner.AREAS)) if args.match in c.name
             and not any(x in c.name for x in args.exclude)]
    skipped = [c for c in cases if c.skip]
    cases = [c for c in cases if not c.skip]
    base = Path(tempfile.mkdtemp(prefix="hostile_corpus_"))
    results, t0 = [], time.monotonic()
    try:
        for i, c in enumerate(cases):
            try:
                r = runner.run_case(c, base / f"{i:05d}")
            except Exception as e:  # noqa: BLE001 - a broken case is reported, not fatal
                r = runner.Result(c, False, f"corpus error: {type(e).__name__}: {e}")
            results.append(r)
            if not args.keep:
                shutil.rmtree(base / f"{i:05d}", ignore_errors=True)
            print(f"\r{i + 1}/{len(cases)} {c.name[:70]:70s}", end="", file=sys.stderr, flush=True)
    finally:
        print(file=sys.stderr)
        if args.keep:
            print(f"case directories in {base}")
        else:
            shutil.rmtree(base, ignore_errors=True)
        runner.zygote().close() if runner._ZYGOTE else None
    print(f"hostile corpus: {len(results)} cases in {time.monotonic() - t0:.0f} s\n")
    print(f"{'area':24s} {'tried':>6s} {'handled':>8s} {'known':>6s} {'new':>4s}")
    bad = 0
    for area in runner.AREAS:
        rs = [r for r in results if r.case.area == area]
        if not rs:
            continue
        known = sum(1 for r in rs if not r.ok and runner.known_finding(r.case))
        new = sum(1 for r in rs if not r.ok and not runner.known_finding(r.case))
        print(f"{area:24s} {len(rs):6d} {sum(r.ok for r in rs):8d} {known:6d} {new:4d}")
    print("\nnot handled (known: the finding of issue 26 it is; NEW: no finding lists it):")
    for r in results:
        if r.ok:
            continue
        tag = r.case.xfail if r.case.xfail else "NEW (no xfail)"
        print(f"  {r.case.name}: {r.reason}; exit {r.code()}: {r.last_line()[:200]!r}\n      [{tag}]")
        if not r.case.xfail:
            bad += 1
    for c in skipped:
        print(f"  skipped {c.name}: {c.skip}")
    stale = [r for r in results if r.ok and r.case.xfail]
    if stale:
        print("\nhandled although marked xfail (drop the xfail):")
        for r in stale:
            print(f"  {r.case.name}  [{r.case.xfail}]")
    if args.json:
        Path(args.json).write_text(json.dumps([{
            "case": r.case.name, "ok": r.ok, "reason": r.reason, "xfail": r.case.xfail, "exit": str(r.code()),
            "stderr": r.last_line()} for r in results], indent=1))
    return 1 if bad or stale else 0


if __name__ == "__main__":
    sys.exit(main())
