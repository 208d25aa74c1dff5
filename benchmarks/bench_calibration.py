"""Wall time of the calibration twin experiments with 1 and 2 dask workers (issue 15).

The twin experiments of ``tests/calibration/test_twins.py`` (observations
from one seed, recovered with other seeds), each calibrated with both
optimisers on an embedded ``LocalCluster`` of 1 and one of 2 worker processes
(one thread each), both open and the fits alternated between them (issue 27:
2 workers at least 1.6x one). The clusters are started before the clock
starts (their start-up, ~2-5 s, is not part of a fit); the first fit on a
fresh cluster includes the workers' imports and loading the numba cache, so
each cluster fits once to warm its workers before anything is timed. Run:
``python -m benchmarks.bench_calibration [--quick]``.

``--z``: instead, the friction twin over several independent observation
seeds, and the z-scores ``(estimate - truth) / sigma`` (is sigma right?).
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests" / "calibration"))

import twins  # noqa: E402

from beachsim.calibration import calibrate  # noqa: E402
from benchmarks.run_all import cpu_name  # noqa: E402
from beachsim.ensemble import open_client  # noqa: E402
from beachsim.observations import Targets, size_profile_of  # noqa: E402


def _cases():
    obs = twins.observe(twins.transport_scene(), 101, 80)
    yield ("transport from a size profile", twins.transport_scene(), Targets(profile=size_profile_of(obs)),
           ["transport.restoring_rate=0.5:8"], {"transport.restoring_rate": twins.K_TRUE})
    yield ("transport from a pebble sample", twins.transport_scene(), obs, ["transport.restoring_rate=0.5:8"],
           {"transport.restoring_rate": twins.K_TRUE})
    sc = twins.friction_scene()
    fobs = twins.observe(sc, 101, 200, stations=None)
    sc["initial"]["count"] = 1000
    yield ("friction from a pebble sample", sc, fobs, ["friction.nu_s=0.5:6", "friction.nu_r=0.5:5"],
           {"friction.nu_s": twins.NU_TRUE[0], "friction.nu_r": twins.NU_TRUE[1]})
    sc = twins.joint_scene(2000)
    jobs = twins.observe(sc, 101, 40)
    sc["initial"]["count"] = 4000
    yield ("joint transport + friction", sc, jobs, ["transport.restoring_rate=0.5:8", "friction.nu_s=0.5:6"],
           {"transport.restoring_rate": twins.K_TRUE, "friction.nu_s": twins.NU_TRUE[0]})


def _noop(x):
    return x


def _round_trip(client, repeat: int = 30) -> float:
    """Median wall time (s) of one round of two trivial tasks on ``client``: what each batch of candidates
    pays before and after its members run (submission, scheduling, the results' return)."""
    import statistics

    times = []
    for k in range(repeat):
        t0 = time.perf_counter()
        client.gather([client.submit(_noop, (k, j), pure=False) for j in range(2)])
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _runner_round_trip(client, repeat: int = 30) -> float:
    """Median wall time (s) of one round of trivial calls to ``client``'s member runners (one per worker)."""
    import statistics

    from beachsim.ensemble.runners import runner_pool

    times = []
    with runner_pool(client) as pool:
        for _ in range(repeat):
            t0 = time.perf_counter()
            [f.result() for f in pool.call([[] for _ in range(len(pool))], {})]
            times.append(time.perf_counter() - t0)
    return statistics.median(times)


def _cpu(client) -> tuple[float, float, float]:
    """CPU seconds so far of this process's main thread, of its other threads, and of ``client``'s workers."""
    import psutil

    me = psutil.Process()
    t = me.cpu_times()
    main = time.thread_time()
    pids = client.run(os.getpid).values()
    work = sum(sum(psutil.Process(p).cpu_times()[:2]) for p in pids)
    return main, t.user + t.system - main, work


def run(quick: bool = False) -> str:
    """Each case and optimiser fitted on a 1-worker and a 2-worker cluster, both open, the fits alternated
    (1, 2, 1, 2, ...: the host's speed drifts by up to 1.5x within minutes on this machine, so the two
    worker counts are compared on neighbouring fits); the speed-up is the median of the neighbouring
    pairs' ratios."""
    import statistics

    cases = list(_cases())
    optimizers = ("nelder-mead", "cma")
    repeat = 1 if quick else 3
    if quick:
        cases = cases[:1]
    rows = []
    with open_client(workers=1) as c1, open_client(workers=2) as c2:
        clients = {1: c1, 2: c2}
        for c in clients.values():  # warm the workers (imports, numba cache)
            calibrate(cases[0][1], cases[0][2], cases[0][3], members=2, seed=7, client=c)
        latency = _round_trip(c2)
        runner_latency = _runner_round_trip(c2)
        for name, scene, obs, fit, truth in cases:
            for opt in optimizers:
                walls = {1: [], 2: []}
                got = {}
                cpu, cpu1 = [], []
                for _ in range(repeat):
                    for w, c in clients.items():
                        before = _cpu(c)
                        t0 = time.perf_counter()
                        r = calibrate(scene, obs, fit, members=2, seed=7, client=c, optimizer=opt)
                        walls[w].append(time.perf_counter() - t0)
                        (cpu if w == 2 else cpu1).append([b - a for a, b in zip(before, _cpu(c))])
                        got[w] = (r.n_runs, "; ".join(f"{k.split('.')[-1]} = {r.values[k]:.3f} +- {r.std[k]:.3f} "
                                                      f"(true {v:.3f})" for k, v in truth.items()))
                if got[1] != got[2]:
                    raise RuntimeError(f"{name}, {opt}: 1 and 2 workers gave different fits: {got}")
                ratio = statistics.median(a / b for a, b in zip(walls[1], walls[2]))
                main, other, work = (statistics.median(x) for x in zip(*cpu))
                work1 = statistics.median(x[2] for x in cpu1)
                floor = main + (work + other) / 2.0  # the main thread serial, the rest spread over 2 cores
                rows.append((name, opt, got[1][0], statistics.median(walls[1]), statistics.median(walls[2]), ratio,
                             main, other, work, work1, statistics.median(walls[1]) / floor, got[1][1]))
    out = ["## Calibration twin experiments: 1 and 2 workers", "",
           f"CPU: {cpu_name()}. Each fit ran {repeat} time(s) on a 1-worker and on a 2-worker embedded cluster (both "
           "open, the fits alternated); wall time: the median; speed-up: the median of the neighbouring fits' "
           "ratios. The two worker counts give the same fit (checked). Nelder-Mead evaluates one candidate (its "
           "2 members) per batch, CMA-ES a generation of candidates per batch. Each batch goes to a member runner on "
           "each worker (a dask actor, `beachsim.ensemble.runners`), not through the scheduler: a round of two "
           f"trivial calls to them takes {runner_latency * 1e3:.1f} ms on the 2-worker cluster, a round of two "
           f"trivial tasks {latency * 1e3:.0f} ms (medians of 30).", "",
           "",
           "Where a 2-worker fit's time goes (CPU seconds, medians over its fits, from /proc through psutil): the "
           "client process's main thread (the optimiser, validating each candidate's scene, the misfits: serial, the "
           "workers wait for it), its other threads (dask's scheduler and communication, sharing the two cores with "
           "the workers) and the two workers (the beach runs). With 1 worker the scheduler has the second core to "
           "itself; with 2 it takes from them, so the 2-worker fit cannot take less than main + (workers + "
           "scheduler) / 2, and the last column, the 1-worker wall time over that floor, is the largest speed-up "
           "this machine allows the fit. The same members take more CPU on 2 workers than on 1 (the column "
           "\"members' CPU, 2 / 1 workers\"): two at once share the memory bus, the last-level cache and the "
           "host, and the client's threads take turns with them on the two cores.", "",
           "| case | optimiser | beach runs | 1 worker, s | 2 workers, s | speed-up | client main thread, CPU s | "
           "scheduler and comms, CPU s | workers, CPU s | members' CPU, 2 / 1 workers | largest possible speed-up "
           "| recovered |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    out += [f"| {n} | {o} | {k} | {a:.1f} | {b:.1f} | {q:.2f}x | {m:.2f} | {x:.2f} | {w:.2f} | {w / w1:.2f} | "
            f"{f:.2f}x | {g} |" for n, o, k, a, b, q, m, x, w, w1, f, g in rows]
    return "\n".join(out) + "\n"


def z_scores(pairs=((101, 7), (404, 5), (606, 11), (707, 12), (808, 13), (909, 14), (111, 15), (222, 16))) -> str:
    """The friction twin for each (observation seed, fit seed): estimates, sigmas and z-scores."""
    import numpy as np

    keys = ("friction.nu_s", "friction.nu_r")
    rows, z = [], []
    with open_client(workers=2) as c:
        for sa, sb in pairs:
            sc = twins.friction_scene()
            obs = twins.observe(sc, sa, 200, stations=None)
            sc["initial"]["count"] = 1000
            r = calibrate(sc, obs, ["friction.nu_s=0.5:6", "friction.nu_r=0.5:5"], members=2, seed=sb, client=c)
            zs = [(r.values[k] - v) / r.std[k] for k, v in zip(keys, twins.NU_TRUE)]
            z.append(zs)
            rows.append(f"| {sa}/{sb} | " + " | ".join(f"{r.values[k]:.3f} +- {r.std[k]:.3f} ({q:+.2f})"
                                                    for k, q in zip(keys, zs)) + " |")
    z = np.array(z)
    return "\n".join(["| seeds (observed/fit) | nu_s (z) | nu_r (z) |", "|---|---|---|", *rows,
                      f"| mean z | {z[:, 0].mean():+.2f} | {z[:, 1].mean():+.2f} |",
                      f"| rms z | {np.sqrt((z[:, 0] ** 2).mean()):.2f} | {np.sqrt((z[:, 1] ** 2).mean()):.2f} |"]) + "\n"


if __name__ == "__main__":
    print(z_scores() if "--z" in sys.argv else run("--quick" in sys.argv))
