"""The usage examples in examples/ run against the packaged FMUs."""

import subprocess
import sys

import pytest

from conftest import DIST, REPO, load_fmu


@pytest.mark.parametrize("script, args, expect", [
    ("fmpy_sine_and_fault.py", ["--t-end", "0.06"], "friction 4xNC"),
    ("libcosimpy_ema_and_monitor.py", ["--t-end", "0.05", "--friction", "4"], "saturated user speed"),
])
def test_example_runs(script, args, expect):
    load_fmu("ema"), load_fmu("ema_monitor")  # fail clearly if dist/ lacks them
    p = subprocess.run([sys.executable, str(REPO / "examples" / script), "--dist", str(DIST)] + args,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{script} failed:\n{p.stdout}\n{p.stderr}"
    assert expect in p.stdout, p.stdout
