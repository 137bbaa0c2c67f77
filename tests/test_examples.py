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


def test_health_in_the_loop_short():
    """examples/health_in_the_loop.py in its short form: dist/ema_system.ssp in libcosimpy with the
    friction growing at the full run's rate (1 -> 2.5 over 0.6 s, 2.5 /s), three estimates of the
    health FMU (update period 0.1 s), each holding the truth within its interval (measured: 3 of 3; the
    script itself fails only on more misses than 95 % intervals make at 1 %, so the test asks for all three)."""
    if not (REPO / "fmu-health" / "Cargo.toml").is_file():
        pytest.skip("this checkout has no fmu-health crate, so the SSP has no health FMU")
    script = REPO / "examples" / "health_in_the_loop.py"
    p = subprocess.run([sys.executable, str(script), "--dist", str(DIST), "--t-end", "0.6", "--f-end", "2.5"],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{script.name} failed:\n{p.stdout}\n{p.stderr}"
    assert "3 of 3 estimates hold the truth within its interval" in p.stdout, p.stdout
