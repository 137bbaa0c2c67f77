"""fmutool -check (FMU Manipulation Toolbox) finds no conformity or semantic error in either FMU.

A second, independent checker beside fmpy's validate_fmu: it reads the XML against the FMI 2.0
schema and checks the ModelStructure, units and start values."""

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import load_fmu

FMUTOOL = Path(sys.executable).with_name("fmutool")


@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_fmutool_check_reports_no_error(key):
    fmu = load_fmu(key)
    assert FMUTOOL.exists(), f"{FMUTOOL} missing: install tests/requirements.txt (scripts/setup.sh)"
    run = subprocess.run([str(FMUTOOL), "-input", str(fmu.path), "-check"], capture_output=True, text=True, timeout=120)
    log = run.stdout + run.stderr
    assert run.returncode == 0, f"fmutool -check {fmu.path.name} exited {run.returncode}:\n{log}"
    assert "ERROR" not in log, log
    assert "No semantic error against the FMI-2 standard" in log, log
