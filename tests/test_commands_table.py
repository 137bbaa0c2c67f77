"""The Python suite's standard commands (conftest.STANDARD_COMMANDS) are a copy of the one
table, ema_physics::command::StandardCommand: check the copy against the table as
`ema-phm commands --format json` prints it (built by `cargo test --workspace --release`,
which scripts/test.sh runs before pytest)."""

import json
import os
import subprocess
from pathlib import Path

import pytest

from conftest import REPO, STANDARD_COMMANDS

# the same target folder as cargo (and scripts/main.sh): CARGO_TARGET_DIR, else target/
BIN = (REPO / os.environ.get("CARGO_TARGET_DIR", "target")) / "release" / "ema-phm"


@pytest.fixture(scope="module")
def table():
    assert BIN.is_file(), f"{BIN} is missing: build it with `cargo build --release -p ema-phm`"
    out = subprocess.run([str(BIN), "commands", "--format", "json"], check=True, capture_output=True, text=True)
    return {row["name"]: row for row in json.loads(out.stdout)["standard"]}


def test_same_commands(table):
    assert list(table) == list(STANDARD_COMMANDS)


@pytest.mark.parametrize("name", list(STANDARD_COMMANDS))
def test_command_matches_the_table(table, name):
    row, cmd = table[name], STANDARD_COMMANDS[name]
    assert cmd.kind == row["kind"]
    assert cmd.amplitude == row["amplitude"]
    assert cmd.t_start == row["start"]
    assert cmd.t_end == row["duration"], f"{name}: duration {cmd.t_end} s here, {row['duration']} s in the table"
    assert cmd.closed_loop == row["closed_loop"]
    assert cmd.freq == row["frequency"]
