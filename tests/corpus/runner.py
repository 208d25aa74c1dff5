"""The hostile-input corpus of issue 26: cases are data (``tests/corpus/*.toml``), this module runs them.

Each area file (``bad_inputs.toml``, ``extremes.toml``, ``output_paths.toml``,
``interruptions.toml``, ``ensemble_interruptions.toml``, ``tampered_files.toml``,
``determinism.toml``) holds ``[[case]]`` tables; ``matrix.toml`` holds value
lists that :func:`matrix_cases` crosses with every key of the beach schema
and with every key of the experiment-scene schema, in a shipped scene of a kind that uses it
(so a new key is tried without editing anything). A case is

``id``
    unique within its area; the test id is ``AREA/ID``.
``scene``
    the scene file ``scene.toml`` written into the case's directory:
    ``base`` ("tiny": :data:`testkit.TINY_BEACH`; "shipped:NAME": a shipped
    scene's text, its data files copied beside it; "none": no scene),
    ``set`` (dotted key -> raw TOML text of the value, so NaN, 5001-digit
    integers and malformed values can be written), ``drop`` (dotted keys),
    ``append`` (raw text added at the end), or ``text`` / ``hex`` (the whole
    file, raw).
``files``
    more files to make, each ``{path, text | hex | zeros | repeat+times |
    kind = "dir" | "fifo" | "symlink" (target) | "tiny_scene", mode}``.
    Every case also has ``secret.txt``, whose first line is :data:`SECRET`:
    no output of any case may contain it.
``step`` (or the case's own ``argv`` and ``expect`` for a single step)
    ``argv`` (``beachsim`` arguments; ``{tmp}``, ``{scene}``, ``{secret}``,
    ``{repo}`` are replaced) or ``python`` (code run in the case's process,
    with ``stop_after(n)`` and ``tiny(**set)`` available), optional
    ``tamper`` (edits of files before the step, see :func:`tamper`),
    ``signal`` ({name, after}: sent after ``after`` s), ``timeout`` (s),
    ``background`` (start it and go on to the next step) and ``expect``.
``expect``
    ``code`` (an int or a list, default 2), ``names`` (strings the error line
    must contain), ``absent`` / ``exists`` / ``unchanged`` (paths),
    ``finite`` (a netCDF file whose domain totals must be finite),
    ``time_size``, ``same_data`` ([a, b]: equal data variables),
    ``stdout_has``. For exit 2 the case's directory must be left as it was
    (nothing written), and stderr must be one line ``beachsim: ...`` (lines
    ``beachsim: warning: ...`` aside) without a traceback.
``mode``
    "fork" (default: a fork of this process runs ``beachsim.cli.app.main``,
    so a crash, a hang or a ``sys.exit`` from a user file is contained and
    no import is paid) or "exec" (a fresh ``python -m beachsim``, for signals
    and concurrency where a fork's inherited state could matter).
``xfail``
    "finding N: why" (a known defect of issue 26; strict: a case that starts
    passing must lose its xfail) or "new: why" (a defect the corpus found).
``skip_if_root``
    why the case means nothing as root (e.g. a read-only folder): skipped then.
``fast``
    true: part of the unmarked quick subset of ``tests/cli/test_corpus.py``.
"""
from __future__ import annotations

import copy
import hashlib
import json
import math
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

CORPUS = Path(__file__).resolve().parent
REPO = CORPUS.parent.parent
TESTS = REPO / "tests"
if str(TESTS) not in sys.path:
    sys.path.insert(0, str(TESTS))

import testkit  # noqa: E402

AREAS = ("bad_inputs", "extremes", "output_paths", "interruptions", "ensemble_interruptions", "tampered_files",
         "determinism")
#: the marker of the secret file: no output may contain it
SECRET = "CORPUS-SECRET-MARKER-5e1f0c"
DEFAULT_TIMEOUT = 120.0


@dataclass
class Case:
    area: str
    id: str
    data: dict

    @property
    def name(self) -> str:
        return f"{self.area}/{self.id}"

    @property
    def xfail(self) -> str | None:
        return self.data.get("xfail")

    @property
    def skip(self) -> str | None:
        """Why the case cannot be tried here (``skip_if_root`` when running as root), else None."""
        if self.data.get("skip_if_root") and os.geteuid() == 0:
            return f"skipped as root: {self.data['skip_if_root']}"
        return None

    @property
    def fast(self) -> bool:
        return bool(self.data.get("fast", False))


@dataclass
class Outcome:
    code: int | None  # None: killed by the timeout
    out: str
    err: str
    wall: float
    signaled: int | None = None


@dataclass
class Result:
    case: Case
    ok: bool
    reason: str = ""
    outcomes: list = field(default_factory=list)

    def last_line(self) -> str:
        if not self.outcomes:
            return ""
        o = self.outcomes[-1]
        lines = [ln for ln in o.err.splitlines() if ln.strip()]
        return lines[-1][:300] if lines else ""

    def code(self):
        if not self.outcomes:
            return None
        o = self.outcomes[-1]
        return f"signal {o.signaled}" if o.signaled else ("timeout" if o.code is None else o.code)


# ------------------------------------------------------------------ loading
def load_cases(areas=AREAS) -> list[Case]:
    """Every case of ``areas``, explicit ones first, then (bad_inputs) the schema matrix."""
    cases = []
    for area in areas:
        p = CORPUS / f"{area}.toml"
        if p.exists():
            for d in tomllib.loads(p.read_text())["case"]:
                cases.append(Case(area, d["id"], d))
        if area == "bad_inputs":
            cases += matrix_cases()
    seen = set()
    for c in cases:
        if c.name in seen:
            raise ValueError(f"corpus: duplicate case {c.name}")
        seen.add(c.name)
    return cases


def _schema_keys():
    from beachsim.beach.schema import SCHEMA
    from beachsim.config.keys import Key

    out = []
    for k, v in SCHEMA.items():
        if isinstance(v, Key):
            out.append((k, v))
        else:
            out += [(f"{k}.{kk}", vv) for kk, vv in v.items() if isinstance(vv, Key)]
    return out


def _processes_for(dotted: str) -> str | None:
    """A processes line that turns on the process of ``dotted``'s section (so its keys are checked)."""
    sec = dotted.split(".")[0]
    extra = {"friction": ["abrasion", "friction"], "supply": ["supply"], "export": ["export"],
             "lithology": ["lithology"], "sand": ["sand"], "forcing": ["forcing"]}.get(sec)
    if extra is None:
        return None
    procs = ["transport", "abrasion"] + [p for p in extra if p not in ("transport", "abrasion")]
    return json.dumps(procs)


def matrix_cases() -> list[Case]:
    """The schema matrix: every key x every bad value of its type (``matrix.toml``), in a scene file and by --set."""
    m = tomllib.loads((CORPUS / "matrix.toml").read_text())
    xfails = m.get("xfail", {})
    cases = []
    for dotted, key in _schema_keys():
        kinds = m["values"].get(key.type, {})
        for form in ("file", "set"):
            for label, spec in kinds.items():
                if form == "set" and not spec.get("set", True):
                    continue
                raw = spec["raw"] + spec.get("pad", "") * int(spec.get("times", 0)) + spec.get("close", "")
                sets = {}
                procs = _processes_for(dotted)
                if procs and dotted.split(".")[0] != "forcing":
                    sets["processes"] = procs
                if dotted.startswith("forcing."):
                    sets["processes"] = procs
                    if dotted != "forcing.file":
                        sets["forcing.file"] = '"waves.csv"'
                for ck, cv in m.get("context", {}).get(dotted, {}).items():
                    sets.setdefault(ck, cv)
                cid = f"matrix-{form}-{dotted}-{label}"
                # a value wrong whatever the range must be refused naming its key; one whose fate depends
                # on the key's range may also be refused by a relation with another key of its section
                name = dotted if spec.get("code", 2) == 2 else (dotted.split(".")[0] + "." if "." in dotted else dotted)
                d = {"id": cid, "expect": {"code": spec.get("code", 2), "names": [name]}}
                if form == "file":
                    sets[dotted] = raw
                    d["argv"] = ["validate", "{scene}"]
                else:
                    d["argv"] = ["validate", "{scene}", "--set", f"{dotted}={raw}"]
                d["scene"] = {"base": "tiny", "set": sets}
                if dotted.startswith("forcing."):
                    d["files"] = [{"path": "waves.csv", "text": "time,hs\n0,1.0\n100,2.0\n1000,1.5\n"}]
                for pat in (f"{form}:{dotted}:{label}", f"*:{dotted}:{label}", f"{form}:*:{label}", f"*:*:{label}",
                            f"{form}:{dotted}:*", f"*:{dotted}:*"):
                    if pat in xfails:  # the most specific pattern decides; "none": no xfail
                        if xfails[pat] != "none":
                            d["xfail"] = xfails[pat]
                        break
                if spec.get("fast") and dotted in m.get("fast_keys", []) and form == "file":
                    d["fast"] = True
                cases.append(Case("bad_inputs", cid, d))
    cases += _experiment_matrix(m)
    # unknown and misspelt keys of every section, misspelt sections
    sections = sorted({k.split(".")[0] for k, _ in _schema_keys() if "." in k})
    for sec in sections:
        d = {"id": f"unknown-key-{sec}", "scene": {"base": "tiny", "set": {f"{sec}.no_such_key": "1.0"}},
             "argv": ["validate", "{scene}"], "expect": {"names": [f"{sec}.no_such_key"]}}
        cases.append(Case("bad_inputs", d["id"], d))
        d = {"id": f"unknown-key-set-{sec}", "scene": {"base": "tiny"},
             "argv": ["validate", "{scene}", "--set", f"{sec}.no_such_key=1"],
             "expect": {"names": [f"{sec}.no_such_key"]}}
        cases.append(Case("bad_inputs", d["id"], d))
        bad = sec[:-1] + sec[-1] * 2  # doubled last letter
        d = {"id": f"misspelt-section-{sec}", "scene": {"base": "tiny", "append": f"\n[{bad}]\nx = 1\n"},
             "argv": ["validate", "{scene}"], "expect": {"names": [bad]}}
        cases.append(Case("bad_inputs", d["id"], d))
    for dotted, key in _schema_keys():
        if "." not in dotted:
            continue
        sec, name = dotted.split(".", 1)
        if len(name) < 4:
            continue
        typo = f"{sec}.{name[:-2]}{name[-1]}"  # one letter dropped
        procs = _processes_for(dotted)
        sets = {typo: "1"}
        if procs:
            sets["processes"] = procs
        d = {"id": f"misspelt-key-{dotted}", "scene": {"base": "tiny", "set": sets},
             "argv": ["validate", "{scene}"], "expect": {"names": [typo]}}
        if dotted.startswith("forcing."):
            sets["forcing.file"] = '"waves.csv"'
            d["files"] = [{"path": "waves.csv", "text": "time,hs\n0,1.0\n100,2.0\n1000,1.5\n"}]
        cases.append(Case("bad_inputs", d["id"], d))
    return cases


def _experiment_matrix(m: dict) -> list[Case]:
    """The same matrix over the experiment-scene schema, each key in a shipped scene of a kind that uses it."""
    from beachsim.scenes.experiment_schema import EXPERIMENT_SCHEMA

    base_of = {"steady_state": "paper_steady_state_loops", "self_dual": "paper_friction_saddle",
               "sigma_sweep": "paper_sigma_sweep"}
    xfails = m.get("xfail", {})
    cases = []
    for sec, keys in EXPERIMENT_SCHEMA.items():
        for name, key in keys.items():
            dotted = f"{sec}.{name}"
            kinds = key.kinds or ("self_dual",)
            base = base_of["self_dual" if "self_dual" in kinds else kinds[0]]
            for label, spec in m["values"].get(key.type, {}).items():
                raw = spec["raw"] + spec.get("pad", "") * int(spec.get("times", 0)) + spec.get("close", "")
                cid = f"xmatrix-{dotted}-{label}"
                name_ = dotted if spec.get("code", 2) == 2 else f"{sec}."
                d = {"id": cid, "scene": {"base": f"shipped:{base}", "set": {dotted: raw}},
                     "argv": ["validate", "{scene}"], "expect": {"code": spec.get("code", 2), "names": [name_]}}
                for pat in (f"x:{dotted}:{label}", f"x:*:{label}", f"*:*:{label}", f"x:{dotted}:*"):
                    if pat in xfails:
                        if xfails[pat] != "none":
                            d["xfail"] = xfails[pat]
                        break
                cases.append(Case("bad_inputs", cid, d))
    return cases


# ------------------------------------------------------------------ making the case's files
def _toml_raw(v) -> str:
    return testkit._toml_value(v)


def scene_text(spec: dict, tmp: Path) -> bytes | None:
    """The bytes of the case's scene file (None: no scene)."""
    if "hex" in spec:
        return bytes.fromhex(spec["hex"].replace(" ", "").replace("\n", ""))
    if "text" in spec:
        return _subst(spec["text"], tmp).encode()
    base = spec.get("base", "tiny")
    if base == "none":
        return None
    if base.startswith("shipped:"):
        name = base.split(":", 1)[1]
        src = REPO / "scenarios" / f"{name}.toml"
        for extra in (REPO / "scenarios").glob("*.csv"):
            shutil.copy(extra, tmp / extra.name)
        text = src.read_text()
        sets = {k: _subst(v, tmp) for k, v in spec.get("set", {}).items()}
        text = _patch_shipped(text, sets)
        return (text + _subst(spec.get("append", ""), tmp)).encode()
    cfg = copy.deepcopy(testkit.TINY_BEACH)
    raw: dict = {}
    for k, v in cfg.items():
        if isinstance(v, dict):
            raw[k] = {kk: _toml_raw(vv) for kk, vv in v.items()}
        else:
            raw[k] = _toml_raw(v)
    for dotted in spec.get("drop", []):
        if "." in dotted:
            s, k = dotted.split(".", 1)
            raw.get(s, {}).pop(k, None)
        else:
            raw.pop(dotted, None)
    for dotted, v in spec.get("set", {}).items():
        v = _subst(v, tmp)
        if "." in dotted:
            s, k = dotted.split(".", 1)
            raw.setdefault(s, {})[k] = v
        else:
            raw[dotted] = v
    lines = ["# a corpus scene"]
    lines += [f"{k} = {v}" for k, v in raw.items() if not isinstance(v, dict)]
    for s, sec in raw.items():
        if isinstance(sec, dict):
            lines += ["", f"[{s}]"] + [f"{k} = {v}" for k, v in sec.items()]
    return ("\n".join(lines) + "\n" + _subst(spec.get("append", ""), tmp)).encode()


def _patch_shipped(text: str, sets: dict) -> str:
    """A shipped scene's text with ``section.key = value`` lines replaced or added."""
    lines = text.splitlines()
    for dotted, v in sets.items():
        sec, _, key = dotted.rpartition(".")
        cur, done = "", False
        for i, ln in enumerate(lines):
            m = re.match(r"\s*\[([^\]]+)\]", ln)
            if m:
                cur = m.group(1).strip()
                continue
            if cur == sec and re.match(rf"\s*{re.escape(key)}\s*=", ln):
                end = i  # a value may go on over several lines: drop them until its brackets close
                depth = ln.split("#")[0].count("[") - ln.split("#")[0].count("]")
                while depth > 0 and end + 1 < len(lines):
                    end += 1
                    depth += lines[end].split("#")[0].count("[") - lines[end].split("#")[0].count("]")
                lines[i:end + 1] = [f"{key} = {v}"]
                done = True
                break
        if not done:
            if sec:
                idx = next((i for i, ln in enumerate(lines) if ln.strip() == f"[{sec}]"), None)
                if idx is None:
                    lines += ["", f"[{sec}]", f"{key} = {v}"]
                else:
                    lines.insert(idx + 1, f"{key} = {v}")
            else:
                idx = next((i for i, ln in enumerate(lines) if ln.startswith("[")), len(lines))
                lines.insert(idx, f"{key} = {v}")
    return "\n".join(lines) + "\n"


def _subst(s, tmp: Path):
    if not isinstance(s, str):
        return s
    return (s.replace("{tmp}", str(tmp)).replace("{scene}", str(tmp / "scene.toml"))
            .replace("{secret}", str(tmp / "secret.txt")).replace("{repo}", str(REPO)).replace("{tmpname}", tmp.name))


def make_files(case: Case, tmp: Path) -> None:
    (tmp / "secret.txt").write_text(f"{SECRET}\nsecond line {SECRET}\n")
    st = scene_text(case.data.get("scene", {}), tmp)
    if st is not None:
        (tmp / "scene.toml").write_bytes(st)
    for f in case.data.get("files", []):
        p = tmp / _subst(f["path"], tmp)
        p.parent.mkdir(parents=True, exist_ok=True)
        kind = f.get("kind", "file")
        if kind == "dir":
            p.mkdir(exist_ok=True)
        elif kind == "fifo":
            os.mkfifo(p)
        elif kind == "symlink":
            p.symlink_to(_subst(f["target"], tmp))
        elif kind == "tiny_scene":
            p.write_bytes(scene_text(f.get("scene", {"base": "tiny"}), tmp))
        elif "hex" in f:
            p.write_bytes(bytes.fromhex(f["hex"].replace(" ", "")))
        elif "zeros" in f:
            with open(p, "wb") as fh:
                fh.truncate(int(f["zeros"]))
        elif "repeat" in f:
            with open(p, "w") as fh:
                fh.write(_subst(f.get("head", ""), tmp))
                chunk = _subst(f["repeat"], tmp)
                n, block = int(f["times"]), 10000
                for i in range(0, n, block):
                    fh.write(chunk * min(block, n - i))
        elif "copy" in f:
            shutil.copy(_subst(f["copy"], tmp), p)
        else:
            p.write_text(_subst(f.get("text", ""), tmp))
        if "mode" in f:
            os.chmod(p, int(f["mode"], 8) if isinstance(f["mode"], str) else f["mode"])


def tree(tmp: Path) -> dict:
    """Relative path -> (kind, size, content digest) of everything under ``tmp`` (no FIFOs opened)."""
    out = {}
    for root, dirs, files in os.walk(tmp, followlinks=False):
        dirs[:] = [d for d in dirs if d != "__pycache__"]
        for name in dirs + files:
            p = Path(root) / name
            rel = str(p.relative_to(tmp))
            st = os.lstat(p)
            if stat.S_ISREG(st.st_mode):
                out[rel] = ("file", st.st_size, _digest(p) if st.st_size < 50_000_000 else st.st_mtime_ns)
            elif stat.S_ISLNK(st.st_mode):
                out[rel] = ("link", os.readlink(p), None)
            else:
                out[rel] = (stat.S_IFMT(st.st_mode), None, None)
    return out


def _digest(p: Path) -> str:
    try:
        return hashlib.sha1(p.read_bytes()).hexdigest()
    except OSError:
        return "unreadable"


# ------------------------------------------------------------------ tampering with files
def tamper(op: dict, tmp: Path) -> None:
    """Edit a file before a step: ``op`` = {file, do, ...}.

    ``do``: "truncate" (``size`` bytes kept), "flip" (xor 0xff at ``offset``, negative from the end),
    "copy" (``src`` over ``file``), "npz" (``key`` replaced by ``value``, a Python expression of
    ``np`` and ``old``, the array it replaces; ``meta.KEY``: an entry of the checkpoint's metadata),
    "npz_drop" (``key`` removed), "write" (``text``), "delete".
    """
    import numpy as np

    p = tmp / op["file"]
    do = op["do"]
    if do == "truncate":
        data = p.read_bytes()
        keep = int(op["size"]) if "size" in op else int(len(data) * float(op["fraction"]))
        p.write_bytes(data[:keep])
    elif do == "flip":
        data = bytearray(p.read_bytes())
        off = int(op["offset"]) if "offset" in op else int(len(data) * float(op["fraction"]))
        for o in range(off, off + int(op.get("count", 1))):
            data[o] ^= 0xFF
        p.write_bytes(bytes(data))
    elif do == "copy":
        shutil.copy(tmp / op["src"], p)
    elif do in ("npz", "npz_drop"):
        with np.load(p, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        key = op["key"]
        if key.startswith("meta."):
            meta = json.loads(bytes(arrays["meta"]).decode())
            mk = key[5:]
            if do == "npz_drop":
                meta.pop(mk, None)
            else:
                meta[mk] = eval(op["value"], {"np": np, "old": meta.get(mk)})  # noqa: S307 - corpus data
            arrays["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
        elif do == "npz_drop":
            arrays.pop(key)
        else:
            arrays[key] = np.asarray(eval(op["value"], {"np": np, "old": arrays[key]}))  # noqa: S307
        tmpf = p.with_suffix(".tmp.npz")
        with open(tmpf, "wb") as f:
            np.savez(f, **arrays)
        os.replace(tmpf, p)
    elif do == "write":
        p.write_text(_subst(op["text"], tmp))
    elif do == "pickle_npz":
        with open(p, "wb") as f:
            np.savez(f, meta=np.array([{"step": 1}], dtype=object))
    elif do == "mkdir":
        p.unlink()
        p.mkdir()
    elif do == "symlink":
        p.unlink()
        p.symlink_to(_subst(op["target"], tmp))
    elif do == "nc_attr":
        import netCDF4
        with netCDF4.Dataset(p, "a") as ds:
            if op.get("var"):
                v = ds[op["var"]]
                v[:] = eval(op["value"], {"np": np, "old": v[:]})  # noqa: S307 - corpus data
            else:
                ds.setncattr(op["attr"], op["value"])
    elif do == "delete":
        p.unlink()
    else:
        raise ValueError(f"corpus: unknown tamper {do!r}")


# ------------------------------------------------------------------ running one step
def _child_python(code: str, tmp: Path) -> int:
    from beachsim.beach import Beach

    def stop_after(n):
        calls = [0]

        def stop():
            calls[0] += 1
            return calls[0] > n
        return stop

    def tiny(**sets):
        from beachsim.scenes import load_scene
        sc = load_scene(str(tmp / "scene.toml"), [f"{k}={v}" for k, v in sets.items()])
        return sc.config

    exec(code, {"Beach": Beach, "stop_after": stop_after, "tiny": tiny, "tmp": tmp})  # noqa: S102
    return 0


def _fork_run(step: dict, tmp: Path, timeout: float):
    so, se = tmp.parent / f".{tmp.name}.out", tmp.parent / f".{tmp.name}.err"
    pid = os.fork()
    if pid == 0:  # the child: never returns
        code = 70
        try:
            os.chdir(tmp)
            fo, fe = os.open(so, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), os.open(se, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(fo, 1)
            os.dup2(fe, 2)
            nul = os.open(os.devnull, os.O_RDONLY)
            os.dup2(nul, 0)
            sys.stdout = open(1, "w", closefd=False)
            sys.stderr = open(2, "w", closefd=False)
            sys.stdin = open(0, "r", closefd=False)
            sys.dont_write_bytecode = True
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            os.setpgid(0, 0)
            try:
                if "python" in step:
                    code = _child_python(step["python"], tmp)
                else:
                    from beachsim.cli.app import main
                    code = main([_subst(a, tmp) for a in step["argv"]])
            except SystemExit as e:  # what the real program would exit with
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
            except BaseException:  # noqa: BLE001 - a real process prints the traceback and exits 1
                import traceback
                traceback.print_exc()
                code = 1
            sys.stdout.flush()
            sys.stderr.flush()
        finally:
            os._exit(code if isinstance(code, int) else 1)
    return pid, so, se


def _default_signals() -> None:
    """In a new program: SIGINT and SIGTERM as a terminal gives them (a background shell job ignores SIGINT)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def _exec_run(step: dict, tmp: Path):
    so, se = tmp.parent / f".{tmp.name}.out", tmp.parent / f".{tmp.name}.err"
    env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONDONTWRITEBYTECODE="1")
    env.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))
    if "python" in step:
        cmd = [sys.executable, "-c", f"import sys; sys.path.insert(0, {str(CORPUS)!r}); import runner; "
               f"sys.exit(runner._child_python({step['python']!r}, runner.Path({str(tmp)!r})))"]
    else:
        cmd = [sys.executable, "-m", "beachsim", *[_subst(a, tmp) for a in step["argv"]]]
    proc = subprocess.Popen(cmd, cwd=tmp, env=env, stdin=subprocess.DEVNULL, stdout=open(so, "wb"),
                            stderr=open(se, "wb"), start_new_session=True,
                            preexec_fn=_default_signals)
    return proc, so, se


class Running:
    """One step started in the background (fork or exec), waited for by :meth:`wait`."""

    def __init__(self, step: dict, tmp: Path, mode: str):
        self.t0 = time.monotonic()
        self.timeout = float(step.get("timeout", DEFAULT_TIMEOUT))
        self.sig = step.get("signal")
        self.mode = mode
        if mode == "exec":
            self.proc, self.so, self.se = _exec_run(step, tmp)
            self.pid = self.proc.pid
        else:
            self.proc = None
            self.pid, self.so, self.se = _fork_run(step, tmp, self.timeout)
            try:
                os.setpgid(self.pid, self.pid)  # also in the child: whichever runs first
            except (PermissionError, ProcessLookupError):
                pass
        self.status = None

    def _poll(self):
        if self.proc is not None:
            rc = self.proc.poll()
            return None if rc is None else rc
        pid, st = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            return None
        return os.waitstatus_to_exitcode(st)

    def wait(self) -> Outcome:
        sent = False
        rc, timed_out = None, False
        while True:
            rc = self._poll()
            if rc is not None:
                break
            el = time.monotonic() - self.t0
            if self.sig and not sent and el >= float(self.sig.get("after", 0)):
                for _ in range(int(self.sig.get("times", 1))):
                    os.kill(self.pid, getattr(signal, self.sig["name"]))
                    time.sleep(0.05)
                sent = True
            if el > self.timeout:
                timed_out = True
                try:
                    os.killpg(self.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                if self.proc is not None:
                    self.proc.wait()
                else:
                    os.waitpid(self.pid, 0)
                break
            time.sleep(0.02)
        wall = time.monotonic() - self.t0
        out = self.so.read_bytes().decode("utf-8", "replace")
        err = self.se.read_bytes().decode("utf-8", "replace")
        if timed_out:
            return Outcome(None, out, err, wall)
        if rc < 0:
            return Outcome(rc, out, err, wall, signaled=-rc)
        return Outcome(rc, out, err, wall)


# ------------------------------------------------------------------ the zygote: a warm process that forks the cases
class Zygote:
    """A process with beachsim imported and its kernels loaded that forks one child per step.

    Forking the test process itself is unsafe (its numba may have started GNU OpenMP threads, and
    a fork's child then aborts), so the forks come from this process, started with numba's
    fork-safe ``workqueue`` threading layer. Requests and outcomes are JSON lines on its pipes.
    """

    def __init__(self):
        env = dict(os.environ, PYTHONPATH=str(REPO), PYTHONDONTWRITEBYTECODE="1", NUMBA_THREADING_LAYER="workqueue")
        env.setdefault("NUMBA_CACHE_DIR", str(REPO / ".numba_cache"))
        self.proc = subprocess.Popen([sys.executable, str(Path(__file__).resolve()), "--zygote"], env=env,
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                     text=True, cwd=str(REPO))
        line = self.proc.stdout.readline()
        if line.strip() != "ready":
            raise RuntimeError(f"corpus: the zygote did not start ({line!r})")

    def run(self, step: dict, tmp: Path) -> Outcome:
        self.proc.stdin.write(json.dumps({"step": step, "tmp": str(tmp)}) + "\n")
        self.proc.stdin.flush()
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("corpus: the zygote died")
        return Outcome(**json.loads(line))

    def close(self):
        if self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=30)


_ZYGOTE: Zygote | None = None


def zygote() -> Zygote:
    global _ZYGOTE
    if _ZYGOTE is None or _ZYGOTE.proc.poll() is not None:
        _ZYGOTE = Zygote()
    return _ZYGOTE


def _warm() -> None:
    """Load the kernels every case may call (a tiny run with all shipped processes, 2 threads)."""
    import tempfile
    import warnings

    from beachsim.cli.app import main

    warnings.simplefilter("ignore")
    with tempfile.TemporaryDirectory() as d:
        sc = Path(d) / "warm.toml"
        sc.write_bytes(scene_text({"base": "tiny", "set": {
            "threads": "2", "processes": '["transport", "abrasion", "friction", "supply", "export", "lithology", "sand"]',
            "supply.rate": "100.0"}}, Path(d)))
        devnull = open(os.devnull, "w")
        old = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = devnull
        try:
            main(["run", str(sc), "--out", str(Path(d) / "warm.nc"), "--quiet"])
            main(["validate", "combined"])
        finally:
            sys.stdout, sys.stderr = old


def _zygote_main() -> None:
    _warm()
    print("ready", flush=True)
    for line in sys.stdin:
        req = json.loads(line)
        o = Running(req["step"], Path(req["tmp"]), "fork").wait()
        print(json.dumps(o.__dict__), flush=True)


# ------------------------------------------------------------------ checking an outcome
def is_warning(line: str) -> bool:
    """A notice the CLI may print beside its one error line (a warning, or a stop request's acknowledgement)."""
    return line.startswith("beachsim: warning") or bool(re.match(r"beachsim: SIG[A-Z]+ received", line))


def check(expect: dict, o: Outcome, tmp: Path, before: dict, hashes: dict) -> str:
    """'' when the outcome is what ``expect`` asks, else why not."""
    codes = expect.get("code", 2)
    codes = codes if isinstance(codes, list) else [codes]
    if SECRET in o.out or SECRET in o.err:
        return "echoed the secret file's content"
    if o.code is None:
        return f"timed out after {o.wall:.0f} s"
    if o.signaled and expect.get("killed"):  # a SIGKILL the step itself sent: only the files are checked
        for p in expect.get("exists", []):
            if not os.path.lexists(tmp / p):
                return f"{p} missing"
        return ""
    if o.signaled:
        return f"killed by signal {o.signaled}"
    if o.code not in codes:
        return f"exit {o.code}, expected {codes}"
    if "Traceback (most recent call last)" in o.err:
        return "traceback on stderr"
    lines = [ln for ln in o.err.splitlines() if ln.strip()]
    if o.code != 0:
        errs = [ln for ln in lines if not is_warning(ln)]
        if len(errs) != 1:
            return f"{len(errs)} stderr lines (one expected)"
        if not errs[0].startswith("beachsim: "):
            return "stderr line not 'beachsim: ...'"
        names = expect.get("names", [])
        for n in names:
            n = _subst(n, tmp)
            if n not in errs[0]:
                return f"error line does not name {n!r}"
    if o.code == 2 and expect.get("nothing_written", True):
        after = tree(tmp)
        new = sorted(set(after) - set(before))
        changed = sorted(k for k in set(after) & set(before) if after[k] != before[k])
        if new or changed:
            return f"wrote on invalid input: {(new + changed)[:3]}"
    for p in expect.get("absent", []):
        if os.path.lexists(tmp / _subst(p, tmp)):
            return f"{p} exists"
    for p in expect.get("exists", []):
        if not os.path.lexists(tmp / _subst(p, tmp)):
            return f"{p} missing"
    for p in expect.get("unchanged", []):
        if _digest(tmp / p) != hashes.get(p):
            return f"{p} changed"
    if o.code != 0:
        return ""
    if "finite" in expect:
        why = _finite(tmp / expect["finite"])
        if why:
            return why
    if "time_size" in expect:
        import xarray as xr
        with xr.open_dataset(tmp / expect["time_size_file"] if "time_size_file" in expect
                             else tmp / expect.get("finite", "out.nc")) as ds:
            if ds.sizes["time"] != expect["time_size"]:
                return f"time size {ds.sizes['time']}, expected {expect['time_size']}"
    if "same_data" in expect:
        why = _same(*(tmp / p for p in expect["same_data"]))
        if why:
            return why
    if "stdout_has" in expect and expect["stdout_has"] not in o.out:
        return f"stdout lacks {expect['stdout_has']!r}"
    if "max_wall" in expect and o.wall > float(expect["max_wall"]):
        return f"took {o.wall:.1f} s (at most {expect['max_wall']})"
    return ""


def _finite(p: Path) -> str:
    import numpy as np
    import xarray as xr

    try:
        with xr.open_dataset(p, decode_times=False) as ds:
            for v in ds.data_vars:
                if ds[v].dims == ("time",) and ds[v].dtype.kind == "f":
                    if not np.isfinite(ds[v].values).all():
                        return f"{p.name}: {v} is not finite"
    except Exception as e:  # noqa: BLE001
        return f"{p.name}: unreadable ({type(e).__name__})"
    return ""


def _same(a: Path, b: Path) -> str:
    import xarray as xr

    try:
        with xr.open_dataset(a, decode_times=False) as x, xr.open_dataset(b, decode_times=False) as y:
            testkit.assert_same_data(x, y)
    except AssertionError as e:
        return f"{a.name} and {b.name} differ ({e})"
    except Exception as e:  # noqa: BLE001
        return f"cannot compare {a.name} and {b.name} ({type(e).__name__}: {e})"
    return ""


# ------------------------------------------------------------------ running a case
def steps_of(case: Case) -> list[dict]:
    if "step" in case.data:
        return case.data["step"]
    return [{k: case.data[k] for k in ("argv", "python", "expect", "signal", "timeout", "tamper")
             if k in case.data}]


def run_case(case: Case, tmp: Path) -> Result:
    """Make the case's files in the empty directory ``tmp``, run its steps and check each."""
    tmp.mkdir(parents=True, exist_ok=True)
    make_files(case, tmp)
    mode = case.data.get("mode", "fork")
    res = Result(case, True)
    background = []
    try:
        for i, step in enumerate(steps_of(case)):
            for op in step.get("tamper", []):
                tamper(op, tmp)
            if "sleep" in step:
                time.sleep(float(step["sleep"]))
                continue
            before = tree(tmp)
            hashes = {p: _digest(tmp / p) for p in step.get("expect", {}).get("unchanged", [])
                      if (tmp / p).exists()}
            m = step.get("mode", mode)
            if m == "fork" and not step.get("background"):
                o = zygote().run(step, tmp)
                res.outcomes.append(o)
                why = check(step.get("expect", {}), o, tmp, before, hashes)
                if why:
                    res.ok, res.reason = False, f"step {i + 1}: {why}"
                    return res
                continue
            r = Running(step, tmp, m)
            if step.get("background"):
                background.append((r, step, before, hashes))
                continue
            o = r.wait()
            res.outcomes.append(o)
            why = check(step.get("expect", {}), o, tmp, before, hashes)
            if why:
                res.ok, res.reason = False, f"step {i + 1}: {why}"
                return res
            for rb, sb, bb, hb in background:
                ob = rb.wait()
                res.outcomes.insert(0, ob)
                why = check(sb.get("expect", {}), ob, tmp, bb, hb)
                if why:
                    res.ok, res.reason = False, f"background step: {why}"
                    return res
            background = []
    finally:
        for rb, *_ in background:
            try:
                os.killpg(rb.pid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
            rb.wait()
        _restore_modes(tmp)
    return res


def _restore_modes(tmp: Path) -> None:
    """Make read-only folders of a case writable again, so the case's directory can be removed."""
    for root, dirs, _ in os.walk(tmp):
        for d in dirs:
            try:
                os.chmod(Path(root) / d, 0o755)
            except OSError:
                pass


def known_finding(case: Case) -> bool:
    return bool(case.xfail) and case.xfail.startswith("finding")


def _isfinite(x) -> bool:
    return isinstance(x, float) and math.isfinite(x)


if __name__ == "__main__" and sys.argv[1:] == ["--zygote"]:
    _zygote_main()
