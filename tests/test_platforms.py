"""Every platform binary in the archives, looked at and run as an integrator's host would.

- Each archive holds one library per platform the packager built (dist/platforms.json says
  which, and why any was left out: those tests are skipped with that reason, never passed).
- Each library exports exactly the 34 fmi2 functions and imports only system libraries
  (`fmu-pack inspect`, which reads ELF, PE and both Mach-O slices); the Linux ones need no
  glibc symbol newer than the stated baseline (checked independently with `objdump -T`).
- The win64 DLL runs under wine and the ARM library under qemu-aarch64, driven by the same
  small C host (tests/host/fmi2_host.c) as the linux64 library, on the standard commands
  with the same input bits: the outputs must be equal bit for bit. darwin64 cannot run
  here; its slices' exports, install name, signature and minimum macOS are checked.
- The archives reproduce byte for byte from a clean build in another target directory.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import DIST, FMU_FILES, REPO, STANDARD_COMMANDS, load_fmu

PLATFORMS = ("linux64", "win64", "darwin64", "aarch64-linux")
EXTENSION = {"linux64": "so", "win64": "dll", "darwin64": "dylib", "aarch64-linux": "so"}
GLIBC_BASELINE = (2, 17)
MACOS_MINIMUM = (11, 0)
FMI3_FILES = {key: DIST / "fmi3" / f"{key}.fmu" for key in ("ema", "ema_monitor")}
FMI3_FOLDERS = {"linux64": ["x86_64-linux"], "win64": ["x86_64-windows"], "aarch64-linux": ["aarch64-linux"],
                "darwin64": ["x86_64-darwin", "aarch64-darwin"]}
HOST_SOURCE = REPO / "tests/host/fmi2_host.c"
SHIM_SOURCE = REPO / "tests/host/bcryptprimitives_shim.c"
FMU_PACK = REPO / "target/release/fmu-pack"
H = 1e-4  # s, communication step of the cross-platform runs (the suite's COMM_STEP)


def manifest() -> dict:
    path = DIST / "platforms.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: package the FMUs with fmu-pack first", pytrace=False)
    return json.loads(path.read_text())["platforms"]


def require_built(platform: str) -> None:
    status = manifest().get(platform)
    if status is None:
        pytest.fail(f"{platform} is neither built nor skipped in platforms.json", pytrace=False)
    if status["status"] == "skipped":
        pytest.skip(f"{platform} was not packaged on this machine: {status['reason']}")


@pytest.mark.parametrize("platform", PLATFORMS)
@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_archive_holds_the_library_of_each_built_platform(key, platform):
    require_built(platform)
    names = zipfile.ZipFile(FMU_FILES[key]).namelist()
    assert f"binaries/{platform}/{key}.{EXTENSION[platform]}" in names
    libs = [n for n in names if n.startswith("binaries/") and not n.endswith("/")]
    built = [p for p, s in manifest().items() if s["status"] == "built"]
    assert sorted(libs) == sorted(f"binaries/{p}/{key}.{EXTENSION[p]}" for p in built)
    for conventional in ("model.png", "documentation/index.html", "documentation/licenses/README.txt"):
        assert conventional in names


@pytest.fixture(scope="session")
def inspection() -> dict:
    if not FMU_PACK.is_file():
        pytest.fail(f"{FMU_PACK} is missing (`cargo build --release -p fmu-pack`)", pytrace=False)
    archives = [*FMU_FILES.values(), *FMI3_FILES.values()]
    missing = [a for a in archives if not a.is_file()]
    if missing:
        pytest.fail(f"missing archives: {missing}", pytrace=False)
    out = subprocess.run([str(FMU_PACK), "inspect", *map(str, archives)], capture_output=True, text=True)
    report = json.loads(out.stdout)
    assert out.returncode == 0, f"fmu-pack inspect found problems:\n{out.stdout}\n{out.stderr}"
    return {("fmi3/" if "fmi3" in Path(k).parent.name else "") + Path(k).stem: v for k, v in report.items()}


FMI2_FUNCTIONS = sorted("""fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal
fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean fmi2SetString
fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate
fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives
fmi2DoStep fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus
fmi2GetStringStatus""".split())


@pytest.mark.parametrize("platform", PLATFORMS)
@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_each_binary_exports_exactly_the_fmi2_functions_and_imports_only_the_system(inspection, key, platform):
    require_built(platform)
    entry = inspection[key][f"binaries/{platform}/{key}.{EXTENSION[platform]}"]
    assert entry["problems"] == []
    arches = [s["arch"] for s in entry["slices"]]
    assert arches == {"darwin64": ["x86_64", "aarch64"], "aarch64-linux": ["aarch64"]}.get(platform, ["x86_64"])
    for s in entry["slices"]:
        assert s["exports"] == FMI2_FUNCTIONS, f"{platform} {s['arch']}"
        if platform == "win64":
            system = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "userenv.dll", "ws2_32.dll", "bcryptprimitives.dll",
                      "api-ms-win-core-synch-l1-2-0.dll"}
            assert {d.lower() for d in s["imports"]} <= system, s["imports"]
        if platform == "darwin64":
            assert s["imports"] == ["/usr/lib/libSystem.B.dylib"]
            assert s["install_name"] == f"@rpath/{key}.dylib"
            assert s["signed"] is True
            major, minor = map(int, s["minimum_os"].split("."))
            assert (major, minor) <= MACOS_MINIMUM


@pytest.mark.parametrize("platform", PLATFORMS)
@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_each_fmi3_binary_exports_the_fmi3_functions_and_imports_only_the_system(inspection, key, platform):
    """The FMI 3 archives get the same checks, in the FMI 3 platform folders (exports: exactly
    the 75 functions of fmi3Functions.h; `fmu-pack inspect` reports any other problem)."""
    require_built(platform)
    entries = inspection[f"fmi3/{key}"]
    for folder in FMI3_FOLDERS[platform]:
        entry = next(v for k, v in entries.items() if k.startswith(f"binaries/{folder}/"))
        assert entry["problems"] == []
        for s in entry["slices"]:
            assert len(s["exports"]) == 75 and all(e.startswith("fmi3") for e in s["exports"])
            assert "fmi3DoStep" in s["exports"] and "fmi3InstantiateCoSimulation" in s["exports"]


def extract(key: str, platform: str, into: Path) -> Path:
    name = f"binaries/{platform}/{key}.{EXTENSION[platform]}"
    dest = into / f"{key}.{EXTENSION[platform]}"
    with zipfile.ZipFile(FMU_FILES[key]) as z:
        dest.write_bytes(z.read(name))
    return dest


@pytest.mark.parametrize("platform", ["linux64", "aarch64-linux"])
@pytest.mark.parametrize("key", ["ema", "ema_monitor"])
def test_linux_libraries_need_no_glibc_newer_than_the_baseline(tmp_path, key, platform):
    require_built(platform)
    if manifest()[platform].get("glibc_baseline") != "%d.%d" % GLIBC_BASELINE:
        pytest.skip(f"{platform} was built without the zig glibc baseline: {manifest()[platform]}")
    objdump = shutil.which("objdump")
    if objdump is None:
        pytest.skip("objdump (binutils) is not installed")
    lib = extract(key, platform, tmp_path)
    out = subprocess.run([objdump, "-T", str(lib)], capture_output=True, text=True, check=True).stdout
    versions = {tuple(int(x) for x in m.group(1).split(".")[:2]) for m in re.finditer(r"GLIBC_([0-9.]+)", out)}
    assert versions, f"objdump -T shows no glibc symbol version in {lib.name}:\n{out[:2000]}"
    assert max(versions) <= GLIBC_BASELINE, f"{lib.name} needs glibc {max(versions)}"


# ---------------------------------------------------------------------------------------
# Running the binaries: native, wine, qemu
# ---------------------------------------------------------------------------------------

RUNNERS = {
    # platform: (C compiler, extra compiler flags, how to run the host)
    "linux64": ("gcc", ["-ldl"], []),
    "win64": ("x86_64-w64-mingw32-gcc", ["-static"], ["wine"]),
    "aarch64-linux": ("aarch64-linux-gnu-gcc", ["-ldl"], ["qemu-aarch64", "-L", "/usr/aarch64-linux-gnu"]),
}
DEBIAN_PACKAGE = {"x86_64-w64-mingw32-gcc": "mingw-w64", "aarch64-linux-gnu-gcc": "gcc-aarch64-linux-gnu",
                  "wine": "wine", "qemu-aarch64": "qemu-user"}


@pytest.fixture(scope="session")
def hosts(tmp_path_factory) -> dict:
    """Per platform: the command prefix that runs the compiled C host, or why it cannot."""
    built = {}
    root = tmp_path_factory.mktemp("hosts")
    for platform, (cc, flags, runner) in RUNNERS.items():
        missing = [t for t in [cc, *runner[:1]] if shutil.which(t) is None]
        if platform == "aarch64-linux" and not Path("/usr/aarch64-linux-gnu/lib").is_dir():
            missing.append("the aarch64 C library (Debian package libc6-dev-arm64-cross)")
        if missing:
            built[platform] = "missing " + ", ".join(f"{m} (Debian package {DEBIAN_PACKAGE.get(m, m)})" for m in missing)
            continue
        d = root / platform
        d.mkdir()
        exe = d / ("fmi2_host.exe" if platform == "win64" else "fmi2_host")
        subprocess.run([cc, "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(HOST_SOURCE), *flags], check=True)
        env = dict(os.environ)
        if platform == "win64":
            # Wine 8.0 lacks bcryptprimitives.dll (Rust's std imports ProcessPrng from it): the
            # test-only shim goes next to the host, where Windows looks first.
            subprocess.run([cc, "-O2", "-shared", "-o", str(d / "bcryptprimitives.dll"), str(SHIM_SOURCE), "-ladvapi32"],
                           check=True)
            env.update(WINEPREFIX=str(root / "wineprefix"), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
        built[platform] = (runner + [str(exe)], d, env)
    return built


def host_for(hosts, platform):
    h = hosts[platform]
    if isinstance(h, str):
        pytest.skip(f"cannot run {platform} binaries here: {h}")
    return h


def f64_bits(x: float) -> str:
    return struct.pack("<d", x)[::-1].hex()


# (parameter, value) sets beyond the nominal run: every fault at once, so that the faulty
# code paths are compared across platforms too.
FAULTY = {"fault.friction_factor": 4.0, "fault.backlash": 2e-4, "fault.coil_short_a": 0.1, "fault.eccentricity": 0.1}


def run_host(hosts, platform, key, command_name, faulty, tmp_path) -> bytes:
    fmu = load_fmu(key)
    cmd = STANDARD_COMMANDS[command_name]
    n = int(round(cmd.t_end / H))
    t = np.arange(n) * H  # the host starts step i at i * H, and sets the inputs before it
    inputs = np.column_stack([cmd.value(t), np.zeros(n)]).astype("<f8")
    prefix, workdir, env = host_for(hosts, platform)
    lib = extract(key, platform, workdir)
    tag = f"{key}-{command_name}-{int(faulty)}"
    (workdir / f"{tag}.in").write_bytes(inputs.tobytes())
    params = [f"b:{fmu.vr('control.closed_loop')}={int(cmd.closed_loop)}"]
    if faulty and key == "ema":
        params += [f"r:{fmu.vr(name)}={f64_bits(v)}" for name, v in FAULTY.items()]
    in_vrs = ",".join(str(fmu.vr(v)) for v in ("command.position", "load.torque"))
    out_vrs = ",".join(str(fmu.vr(v)) for v in fmu.outputs)
    # dlopen needs a path (a bare name searches the system's library folders); LoadLibrary
    # under wine finds the DLL in the host's folder, which is also where the shim is.
    lib_arg = lib.name if platform == "win64" else str(lib)
    args = prefix + [lib_arg, fmu.md.guid, in_vrs, out_vrs, repr(H), str(n), f"{tag}.in", f"{tag}.out", *params]
    res = subprocess.run(args, cwd=workdir, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, f"{platform} host failed ({res.returncode}):\n{res.stderr[-3000:]}"
    out = (workdir / f"{tag}.out").read_bytes()
    assert len(out) == 8 * n * len(fmu.outputs)
    return out


# the monitor has no faults: its faulty runs do not exist (rather than skipped ones)
@pytest.mark.parametrize(
    "key, faulty",
    [("ema", False), ("ema", True), ("ema_monitor", False)],
    ids=["ema-nominal", "ema-faulty", "ema_monitor-nominal"],
)
@pytest.mark.parametrize("command_name", list(STANDARD_COMMANDS))
@pytest.mark.parametrize("platform", ["win64", "aarch64-linux"])
def test_standard_commands_give_the_same_bits_on_every_platform(hosts, tmp_path, platform, key, command_name, faulty):
    require_built("linux64")
    require_built(platform)
    reference = run_host(hosts, "linux64", key, command_name, faulty, tmp_path)
    other = run_host(hosts, platform, key, command_name, faulty, tmp_path)
    ref = np.frombuffer(reference, "<f8")
    assert np.any(ref != 0.0), "the reference run did not move"
    if other != reference:
        got = np.frombuffer(other, "<f8")
        n_out = len(load_fmu(key).outputs)
        first = int(np.argmax(ref != got))
        pytest.fail(f"{platform} differs from linux64 first at step {first // n_out}, output {first % n_out}: "
                    f"{got[first]!r} vs {ref[first]!r} ({int(np.sum(ref != got))} of {ref.size} values differ)")


def test_the_linux64_host_reproduces_the_fmpy_run(hosts, tmp_path):
    """The C host is a faithful master: the same binary driven by fmpy's FMU2Slave with the
    same inputs gives the same bits (so the cross-platform comparison compares FMUs, not
    hosts)."""
    from conftest import Slave

    require_built("linux64")
    key, name = "ema", "cl_step"
    out = np.frombuffer(run_host(hosts, "linux64", key, name, False, tmp_path), "<f8")
    fmu = load_fmu(key)
    cmd = STANDARD_COMMANDS[name]
    n = int(round(cmd.t_end / H))
    with Slave(fmu, "compare") as s:
        s.init(closed_loop=cmd.closed_loop)
        rows = []
        for i in range(n):
            s.step(float(cmd.value(i * H)))
            rows.append(s.get_outputs())
    assert np.array_equal(np.asarray(rows).ravel(), out)


def test_archives_reproduce_from_a_clean_build(tmp_path):
    """A second build of every platform in a fresh target directory gives byte-identical
    archives, FMI 2 and FMI 3: nothing of the build machine's paths or clock gets into the
    binaries."""
    if not FMU_PACK.is_file():
        pytest.fail(f"{FMU_PACK} is missing", pytrace=False)
    built = [p for p, s in manifest().items() if s["status"] == "built"]
    env = dict(os.environ, CARGO_TARGET_DIR=str(tmp_path / "target"))
    res = subprocess.run([str(FMU_PACK), "--out", str(tmp_path / "dist"), "--platforms", ",".join(built)],
                         cwd=REPO, env=env, capture_output=True, text=True, timeout=1800)
    assert res.returncode == 0, res.stderr[-4000:]
    for key, path in FMU_FILES.items():
        assert (tmp_path / "dist" / path.name).read_bytes() == path.read_bytes(), f"{path.name} differs after a clean build"
    for key, path in FMI3_FILES.items():
        again = tmp_path / "dist" / "fmi3" / path.name
        assert again.read_bytes() == path.read_bytes(), f"fmi3/{path.name} differs after a clean build"
    ssp = DIST / "ema_system.ssp"  # the SSP system, which stores the FMI 2 archives
    assert (tmp_path / "dist" / ssp.name).read_bytes() == ssp.read_bytes(), f"{ssp.name} differs after a clean build"
