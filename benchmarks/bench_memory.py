"""The memory and disk estimate against measured peaks (issue 26, finding 10): scene, N, estimate, peak, ratio.

Each case runs in a child process (``python -m benchmarks.bench_memory --child SPEC``): it first runs
the same scene with 2000 pebbles (so every kernel is compiled or loaded from numba's cache, and the
writer's libraries are loaded), then returns freed memory to the system (``malloc_trim``), resets the
peak (``/proc/self/clear_refs``) and takes its resident memory as the baseline; the measured peak is
``VmHWM`` after the run minus that baseline: what the run itself needs above the interpreter. The run
is ``Beach(config).run(out)`` as ``beachsim run`` does it (the file read back at the end), with a
checkpoint at every output time, for 10 steps: the shipped scene's snapshot times are moved into those
10 steps (the same number of snapshots, so the run writes and reads back as many as the full run).
Disk: the largest sum of the partial file, journal and checkpoint seen after a step, plus the
checkpoint once more (the old one stays until the new one replaces it), against the estimate's disk
part, which :func:`beachsim.beach.memory.check_disk` compares with the free space before a run.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: 10 steps of the shipped time step; snapshots at 8 of them (``combined`` ships 8 snapshot times)
SHORT = ["time.t_end=0.1", "time.output_every=5"]
EIGHT_SNAPSHOTS = "output.snapshot_times=[0.0,0.01,0.02,0.03,0.04,0.05,0.06,0.07]"
#: (label, scene, overrides)
CASES = [("combined (8 snapshots)", "combined", SHORT + [EIGHT_SNAPSHOTS]),
         ("combined, no snapshots", "combined", SHORT + ["output.snapshot_times=[]"]),
         ("supply_and_export", "supply_and_export", SHORT)]


def _status(key: str) -> int:
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1]) * 1024
    raise KeyError(key)


def _child(spec: dict) -> dict:
    """Run one case in this (fresh) process; see the module docstring."""
    import ctypes
    import gc
    import tempfile

    from beachsim.beach import Beach, estimate_memory
    from beachsim.scenes import load_scene

    with tempfile.TemporaryDirectory(dir=spec.get("dir")) as d:
        d = Path(d)
        warm = load_scene(spec["scene"], spec["overrides"] + ["initial.count=2000"])
        Beach(warm.config).run(d / "warm.nc", checkpoint_outputs=1, checkpoint_seconds=None)
        sc = load_scene(spec["scene"], spec["overrides"] + [f"initial.count={spec['n']}"])
        gc.collect()
        ctypes.CDLL("libc.so.6").malloc_trim(0)
        with open("/proc/self/clear_refs", "w") as f:
            f.write("5")  # resets VmHWM to the current resident memory
        base = _status("VmRSS")
        out = d / "big.nc"
        files = [out.with_name("big.partial.nc"), out.with_name("big.journal"), out.with_name("big.checkpoint.npz")]
        disk = [0]

        class Probe:
            def after_step(self, driver, k, t):
                sizes = [p.stat().st_size if p.exists() else 0 for p in files]
                disk[0] = max(disk[0], sum(sizes) + sizes[2])

        beach = Beach(sc.config)
        beach.run(out, checkpoint_outputs=1, checkpoint_seconds=None, hooks=[Probe()])
        peak = _status("VmHWM") - base
        est = estimate_memory(sc.config)
    return {"peak": peak, "estimate": est.total, "disk": disk[0], "disk_estimate": est.disk_total,
            "parts": {k: b for k, (b, _) in est.parts.items()}}


def measure(scene: str, n: int, overrides: list[str], *, tmp: str | None = None, timeout: float = 3600) -> dict:
    """Peak resident memory above the interpreter of one run, and the estimate (a child process).

    Returns the child's dict: ``peak``, ``estimate``, ``disk``, ``disk_estimate`` (bytes), ``parts``.
    """
    spec = {"scene": scene, "n": n, "overrides": list(overrides), "dir": tmp}
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    r = subprocess.run([sys.executable, "-m", "benchmarks.bench_memory", "--child", json.dumps(spec)],
                       capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT)
    if r.returncode != 0:
        raise RuntimeError(f"{scene} at N = {n}: the child failed: {r.stderr.strip().splitlines()[-1:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def run(quick: bool = False, sizes=None, cases=CASES) -> str:
    from beachsim.beach.memory import fmt_bytes

    sizes = sizes or ((10 ** 5, 10 ** 6) if quick else (10 ** 5, 10 ** 6, 10 ** 7))
    rows = ["## Memory and disk estimate against measured peaks (issue 26)", "",
            "`beachsim.beach.memory.estimate_memory` (checked before every run) against the peak resident "
            "memory of the run above the interpreter (`VmHWM` of a child process after a warm-up run; "
            "module docstring of `benchmarks/bench_memory.py`): `Beach(config).run(out)` as `beachsim run` "
            "does it, 10 steps with a checkpoint at each output and the output read back at the end. Disk: "
            "partial file, journal and checkpoint (twice while it is replaced) against the estimate's disk part "
            "(`check_disk`, compared with the free space of `--out`'s folder before a run).", "",
            "| scene | N | estimate | measured peak | ratio | disk estimate | disk measured | ratio |",
            "|---|---|---|---|---|---|---|---|"]
    for label, scene, overrides in cases:
        for n in sizes:
            if scene != "combined" and n > 10 ** 6:
                continue  # 10^7 once per shape of output, not for every scene (memory of a shared machine)
            m = measure(scene, n, overrides)
            rows.append(f"| {label} | {n:.0e} | {fmt_bytes(m['estimate'])} | {fmt_bytes(m['peak'])} | "
                        f"{m['estimate'] / m['peak']:.2f} | {fmt_bytes(m['disk_estimate'])} | "
                        f"{fmt_bytes(m['disk'])} | {m['disk_estimate'] / max(m['disk'], 1):.2f} |")
    rows += ["", "Ratio = estimate / measured; the goal is 0.8-1.2. The disk estimate counts every record and "
             "snapshot uncompressed (the partial file is compressed, so its ratio is above 1 by the compression).",
             ""]
    return "\n".join(rows)


if __name__ == "__main__":
    if len(sys.argv) > 2 and sys.argv[1] == "--child":
        print(json.dumps(_child(json.loads(sys.argv[2]))))
    else:
        print(run(quick="--quick" in sys.argv))
