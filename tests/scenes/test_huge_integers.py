"""Integers beyond Python's int-string conversion limit (4300 digits) in a scene or ``--set``: exit 2, one
line naming the file or the override (issue 26, finding 13: they were exit 1 with Python's message)."""
from __future__ import annotations

import sys

import pytest

from beachsim.scenes import ScenarioError, load_scene

HUGE = "1" * (sys.get_int_max_str_digits() + 700)


def test_a_huge_integer_in_a_scene_file_names_the_file_line_and_key(tmp_path):
    s = tmp_path / "s.toml"
    s.write_text(f'processes = ["transport"]\nseed = {HUGE}\n')
    with pytest.raises(ScenarioError, match=f"{s}: line 2: seed: an integer of more than "
                                            f"{sys.get_int_max_str_digits()} digits") as e:
        load_scene(s)
    assert len(str(e.value)) < 300  # the digits are not repeated
    s.write_text(f'processes = ["transport"]\n[domain]\nn_cells = [1, {HUGE}]\n')
    with pytest.raises(ScenarioError, match=f"{s}: line 3: domain.n_cells: an integer of more than"):
        load_scene(s)


@pytest.mark.parametrize("value", [HUGE, f"[{HUGE}]", f"{{count = {HUGE}}}"])
def test_a_huge_integer_in_set_names_the_override(value):
    with pytest.raises(ScenarioError, match="--set initial.count: VALUE is an integer of more than") as e:
        load_scene("pure_transport", [f"initial.count={value}"])
    assert len(str(e.value)) < 300  # the 5000 digits are not repeated


def test_the_cli_exits_2_with_one_line(cli_run, tmp_path):
    code, _, err = cli_run("validate", "pure_transport", "--set", f"initial.count={HUGE}")
    assert code == 2 and len(err.strip().splitlines()) == 1 and "--set initial.count" in err and len(err) < 300
