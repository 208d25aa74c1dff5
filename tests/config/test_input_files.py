"""The one reader of input files (beachsim.config.input_files): regular files only, size limits, UTF-8,
no contents in messages, and user process files loaded so that any failure is one error naming the file."""
from __future__ import annotations

import os
import threading

import pytest

from beachsim.config import input_files as inp
from beachsim.config.input_files import InputFileError, load_module_file, read_input_bytes, read_input_text

SECRET = "root:$6$s3cr3t-hash:19000:0:99999:7:::"


def call_with_timeout(fn, fifo: str, seconds: float = 10.0):
    """``fn()`` in a thread; if it is still blocked after ``seconds`` (on a FIFO), the FIFO's write end is
    opened to release it, and the test fails: a blocked read must never hang the test run."""
    out = {}

    def target():
        try:
            out["value"] = fn()
        except BaseException as e:  # noqa: BLE001 - handed to the test
            out["error"] = e

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive():
        fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)  # a reader blocked in open() is waiting for this
        os.close(fd)
        t.join(5)
        pytest.fail(f"reading the FIFO {fifo} blocked for more than {seconds} s")
    return out


def test_a_fifo_is_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    out = call_with_timeout(lambda: read_input_text(fifo, "pebbles", "pebble file"), str(fifo))
    assert isinstance(out.get("error"), InputFileError) and "FIFO" in str(out["error"])


@pytest.mark.parametrize("path, kind", [("/dev/zero", "a device"), ("/dev/null", "a device"),
                                        ("/", "a directory")])
def test_devices_and_directories_are_refused(path, kind):
    with pytest.raises(InputFileError, match=f"{path}: is {kind}"):
        read_input_bytes(path, "pebbles", "pebble file")


def test_a_link_to_a_device_is_refused(tmp_path):
    link = tmp_path / "zero.csv"
    link.symlink_to("/dev/zero")
    with pytest.raises(InputFileError, match="is a device"):
        read_input_text(link, "forcing_csv", "forcing record")


def test_the_size_limit_is_checked_before_and_while_reading(tmp_path, monkeypatch):
    monkeypatch.setitem(inp.SIZE_LIMITS, "targets", 100)
    big = tmp_path / "t.toml"
    big.write_text("x" * 101)
    with pytest.raises(InputFileError, match=r"t.toml: 101 bytes; a targets file may have at most 100 bytes"):
        read_input_text(big, "targets", "targets file")
    big.write_text("x" * 100)
    assert len(read_input_text(big, "targets", "targets file")) == 100


@pytest.mark.parametrize("data, needle", [
    (b"long_mm\n" + SECRET.encode() + b"\n\xff\xfe\n", "line 3: not UTF-8 text"),
    (SECRET.encode() + b"\n\0\0binary", "line 2: a binary file"),
])
def test_text_that_is_not_utf8_names_the_line_not_the_bytes(tmp_path, data, needle):
    f = tmp_path / "f.csv"
    f.write_bytes(data)
    with pytest.raises(InputFileError) as e:
        read_input_text(f, "pebbles", "pebble file")
    assert needle in str(e.value) and str(f) in str(e.value)
    assert "s3cr3t" not in str(e.value) and "\\x" not in str(e.value)


def test_a_byte_order_mark_is_dropped(tmp_path):
    f = tmp_path / "bom.csv"
    f.write_bytes(b"\xef\xbb\xbfa,b\n")
    assert read_input_text(f, "pebbles", "pebble file") == "a,b\n"


def test_input_files_lists_the_set_path_keys_absolute(tmp_path, monkeypatch):
    from beachsim.beach.schema import SCHEMA

    monkeypatch.chdir(tmp_path)
    cfg = {"forcing": {"file": "r.csv"}, "initial": {"from_csv": str(tmp_path / "p.csv")},
           "supply": {"from_csv": None}, "time": {"dt": 0.1}}
    assert sorted(inp.input_files(cfg, SCHEMA)) == [tmp_path / "p.csv", tmp_path / "r.csv"]


@pytest.mark.parametrize("source, needle", [
    ("class Wind(Process)\n    pass\n", "SyntaxError at line 1"),
    ("import no_such_module_beachsim\n", "ModuleNotFoundError at line 1 while loading: No module named"),
    ("x = 1\nraise RuntimeError('boom')\n", "RuntimeError at line 2 while loading: boom"),
    ("import sys\nsys.exit(0)\n", "called sys.exit(0) at line 2 while loading"),
])
def test_a_module_file_that_fails_to_load_is_one_error_naming_it(tmp_path, source, needle):
    import sys

    f = tmp_path / "proc.py"
    f.write_text(source)
    with pytest.raises(InputFileError) as e:
        load_module_file(f, "beachsim_test_proc_failing")
    assert str(f) in str(e.value) and needle in str(e.value) and "\n" not in str(e.value)
    assert "beachsim_test_proc_failing" not in sys.modules  # a failed load leaves nothing behind


def test_keyboard_interrupt_while_loading_stays_an_interrupt(tmp_path):
    f = tmp_path / "proc.py"
    f.write_text("raise KeyboardInterrupt\n")
    with pytest.raises(KeyboardInterrupt):
        load_module_file(f, "beachsim_test_proc_interrupt")
