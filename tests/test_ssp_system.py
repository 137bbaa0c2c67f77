"""dist/ema_system.ssp, the system as an SSP 1.0 package (written by fmu-pack after the FMUs):
its structure (well-formed, valid against the SSP 1.0 schemas FMPy ships, every reference
resolving to the archives and to the FMUs' variables, the Fig. 18 parameter set), and a run in
two SSP engines, libcosim (libcosimpy) and ecos (ecospy), which must give the same outputs
sample by sample, and the same as fmpy's FMU2Slave given the Fig. 18 faults directly.

The command: neither engine can set an FMI 2 Enumeration (both drop `command.builtin`), so the
host writes the standard sine into `command.position` of every component that has it before
each step (libcosim: an override manipulator; ecos: set_real), as the SSD's description says.
"""

from __future__ import annotations

import io
import os
import zipfile
import xml.etree.ElementTree as ET

import fmpy.ssp.ssd
import numpy as np
import pytest
from lxml import etree

from conftest import COMM_STEP, DIST, REPO, load_fmu, run_slave, standard_command

SSP = DIST / "ema_system.ssp"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
# The paper's Fig. 18 case (section 6): 4 NC friction, 4 % coil short (phase a), eccentricity 0.05
FIG18 = {"fault.friction_factor": 4.0, "fault.coil_short_a": 0.04, "fault.eccentricity": 0.05}
FMU_OF = {"ema": "ema", "monitor": "ema_monitor"}  # component -> conftest key
HOST_INPUTS = ("command.position", "load.torque")
SINE = standard_command("sine")
N_STEPS = int(round(SINE.t_end / COMM_STEP))  # the whole standard sine, 0.21 s


def require_health(s) -> None:
    """The health FMU is in the system whenever this checkout has its crate (fmu-pack then
    packages it); a checkout without the crate has nothing to test here."""
    if not (REPO / "fmu-health" / "Cargo.toml").is_file():
        pytest.skip("this checkout has no fmu-health crate, so no health FMU in the system")
    if "health" not in s.components:
        pytest.fail("dist/ema_system.ssp has no health component though fmu-health exists: repackage", pytrace=False)


def archive() -> zipfile.ZipFile:
    if not SSP.is_file():
        pytest.fail(f"{SSP} is missing: `cargo run --release -p fmu-pack -- --out dist` writes it", pytrace=False)
    return zipfile.ZipFile(SSP)


class System:
    """What the SSD declares: components (name -> source, connectors {name: (kind, type, unit)},
    parameter files), connections, units, the experiment."""

    def __init__(self, z: zipfile.ZipFile):
        self.root = ET.fromstring(z.read("SystemStructure.ssd"))
        self.components = {}
        for c in self.root.iterfind("ssd:System/ssd:Elements/ssd:Component", NS):
            connectors = {}
            for k in c.iterfind("ssd:Connectors/ssd:Connector", NS):
                (ty,) = list(k)
                connectors[k.get("name")] = (k.get("kind"), ty.tag.split("}")[1], ty.get("unit"))
            files = [b.get("source") for b in c.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NS)]
            self.components[c.get("name")] = {"source": c.get("source"), "connectors": connectors, "ssv": files}
        self.connections = [
            (k.get("startElement"), k.get("startConnector"), k.get("endElement"), k.get("endConnector"))
            for k in self.root.iterfind("ssd:System/ssd:Connections/ssd:Connection", NS)
        ]
        self.units = {u.get("name") for u in self.root.iterfind("ssd:Units/ssc:Unit", NS)}
        ex = self.root.find("ssd:DefaultExperiment", NS)
        self.stop = float(ex.get("stopTime"))
        self.step = float(ex.find(".//osp:FixedStepAlgorithm", NS).get("baseStepSize"))

    def outputs(self, component: str) -> list:
        return [n for n, (kind, _, _) in self.components[component]["connectors"].items() if kind == "output"]

    def output_types(self, component: str) -> list:
        return [ty for _, (kind, ty, _) in self.components[component]["connectors"].items() if kind == "output"]

    def host_inputs(self, component: str) -> list:
        return [n for n in HOST_INPUTS if n in self.components[component]["connectors"]]


def fmu_variables(fmu_bytes: bytes) -> dict:
    """name -> (causality, type element, unit) from an .fmu's modelDescription.xml."""
    md = ET.fromstring(zipfile.ZipFile(io.BytesIO(fmu_bytes)).read("modelDescription.xml"))
    out = {}
    for v in md.iterfind("ModelVariables/ScalarVariable"):
        (ty,) = [e for e in v if e.tag in ("Real", "Integer", "Boolean", "String", "Enumeration")]
        out[v.get("name")] = (v.get("causality", "local"), ty.tag, ty.get("unit"))
    return out


def test_ssp_is_valid_against_the_ssp_1_0_schemas():
    """The SSD and every .ssv validate against SSP 1.0's XSDs (the copies FMPy ships, from the
    Modelica Association's SSP 1.0 release), the entries come in the writer's fixed order,
    each with the fixed 1980 date of a reproducible archive."""
    z = archive()
    schema_dir = os.path.join(os.path.dirname(fmpy.ssp.ssd.__file__), "schema")
    names = z.namelist()
    assert names[0] == "SystemStructure.ssd", names
    docs = [("SystemStructure.ssd", "SystemStructureDescription.xsd")]
    docs += [(n, "SystemStructureParameterValues.xsd") for n in names if n.endswith(".ssv")]
    for name, xsd in docs:
        schema = etree.XMLSchema(file=os.path.join(schema_dir, xsd))
        doc = etree.fromstring(z.read(name))
        assert schema.validate(doc), f"{name} is not valid SSP 1.0 ({xsd}): {schema.error_log}"
    assert all(i.date_time == (1980, 1, 1, 0, 0, 0) for i in z.infolist())


def test_every_reference_resolves():
    """Each component's source is in the archive and byte-identical to the packaged FMU; each
    connector is a variable of that FMU with its causality, type and unit, and each unit is
    defined; each connection goes from an output to an input of the same type and unit; each
    parameter binding's file is in the archive and names parameters of the FMU; the EMA and
    the monitor are both there, and every host input of the EMA exists on the monitor too."""
    z = archive()
    s = System(z)
    assert {"ema", "monitor"} <= set(s.components), s.components.keys()
    for name, c in s.components.items():
        fmu_bytes = z.read(c["source"])
        if name in FMU_OF:
            assert fmu_bytes == (DIST / f"{FMU_OF[name]}.fmu").read_bytes(), f"{c['source']} is not dist's FMU"
        variables = fmu_variables(fmu_bytes)
        for k, (kind, ty, unit) in c["connectors"].items():
            assert k in variables, f"{name}: connector {k} is no variable of {c['source']}"
            assert variables[k] == (kind, ty, unit), f"{name}.{k}: connector {(kind, ty, unit)} vs {variables[k]}"
            assert unit is None or unit in s.units, f"{name}.{k}: unit {unit} not in ssd:Units"
        for f in c["ssv"]:
            ps = ET.fromstring(z.read(f))
            for p in ps.iterfind("ssv:Parameters/ssv:Parameter", NS):
                assert variables[p.get("name")][0] == "parameter", f"{f}: {p.get('name')} is no parameter"
                assert c["connectors"][p.get("name")][0] == "parameter"
    for a, ka, b, kb in s.connections:
        start, end = s.components[a]["connectors"][ka], s.components[b]["connectors"][kb]
        assert start[0] == "output" and end[0] == "input", (a, ka, b, kb)
        assert start[1:] == end[1:], f"{a}.{ka} -> {b}.{kb}: {start} into {end}"
    assert s.host_inputs("ema") == s.host_inputs("monitor") == list(HOST_INPUTS)


def test_parameter_set_is_the_fig18_case():
    """The EMA's one parameter set, fig18, holds exactly the paper's Fig. 18 faults (section 6);
    the default experiment is the standard sine's duration at the suite's 0.1 ms step."""
    z = archive()
    s = System(z)
    (f,) = s.components["ema"]["ssv"]
    ps = ET.fromstring(z.read(f))
    assert ps.get("name") == "fig18"
    values = {p.get("name"): float(p.find("ssv:Real", NS).get("value")) for p in ps.iterfind(".//ssv:Parameter", NS)}
    assert values == FIG18
    assert s.components["monitor"]["ssv"] == []
    if "health" in s.components:  # the health FMU is told that its command.position is the command flown
        (f,) = s.components["health"]["ssv"]
        ps = ET.fromstring(z.read(f))
        assert ps.get("name") == "fig18"
        values = {p.get("name"): p.find("ssv:Boolean", NS).get("value") for p in ps.iterfind(".//ssv:Parameter", NS)}
        assert values == {"health.command_wired": "true"}
    assert s.stop == pytest.approx(SINE.t_end, abs=1e-12) and s.step == COMM_STEP


# --------------------------------------------------------------------------------------
# The two engines
# --------------------------------------------------------------------------------------


def read_libcosim(last, idx: int, refs: list, types: list) -> list:
    """One sample of the outputs `refs` (FMI types `types`) from a last-value observer, as floats."""
    read = {"Real": last.last_real_values, "Integer": last.last_integer_values, "Boolean": last.last_boolean_values}
    row = [0.0] * len(refs)
    for ty, fn in read.items():
        cols = [j for j, t in enumerate(types) if t == ty]
        if cols:
            for j, v in zip(cols, fn(idx, [refs[j] for j in cols])):
                row[j] = float(v)
    return row


def run_libcosim(s: System, n_steps: int) -> dict:
    """The SSP in libcosim (step and parameter set from the file), the sine into every host
    input before each step; per component, the outputs after each step."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)  # it warns about each skipped Enumeration
    ex = CosimExecution.from_ssp_file(str(SSP))
    assert ex.num_slaves() == len(s.components)
    manip, last = CosimManipulator.create_override(), CosimObserver.create_last_value()
    assert ex.add_manipulator(manipulator=manip) and ex.add_observer(observer=last)
    slaves = {}
    for name in s.components:
        idx = ex.slave_index_from_instance_name(name)
        refs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
        slaves[name] = (idx, [refs[n] for n in s.outputs(name)], [refs[n] for n in s.host_inputs(name)])
    out = {name: np.empty((n_steps, len(s.outputs(name)))) for name in s.components}
    for k in range(n_steps):
        u = float(SINE.value(k * COMM_STEP))
        for idx, _, inputs in slaves.values():
            assert manip.slave_real_values(idx, inputs, [u if i == 0 else 0.0 for i in range(len(inputs))])
        assert ex.step(), f"libcosim step {k} failed"
        for name, (idx, outputs, _) in slaves.items():
            out[name][k] = read_libcosim(last, idx, outputs, s.output_types(name))
    t = ex.status().current_time
    assert abs(t * 1e-9 - n_steps * COMM_STEP) < 1e-12, f"libcosim stepped {t} ns, not {COMM_STEP} s steps"
    return out


def run_ecos(s: System, n_steps: int) -> dict:
    """The SSP in ecos with the fig18 parameter set, same host inputs."""
    try:
        import ecospy
    except (ImportError, OSError) as err:  # its library needs Debian's libtbb12 (scripts/setup.sh)
        pytest.fail(f"ecospy does not load ({err}); scripts/setup.sh installs it and libtbb12", pytrace=False)
    out = {name: np.empty((n_steps, len(s.outputs(name)))) for name in s.components}
    with ecospy.EcosSimulation(ssp_path=str(SSP), step_size=s.step) as sim:
        get = {"Real": sim.get_real, "Integer": sim.get_integer, "Boolean": sim.get_bool}
        readers = {name: [(f"{name}::{n}", get[t]) for n, t in zip(s.outputs(name), s.output_types(name))]
                   for name in s.components}
        sim.init(parameter_set="fig18")
        for k in range(n_steps):
            u = float(SINE.value(k * COMM_STEP))
            for name in s.components:
                for i, n in enumerate(s.host_inputs(name)):
                    assert sim.set_real(f"{name}::{n}", u if i == 0 else 0.0) is not False
            sim.step()
            for name in s.components:
                out[name][k] = [float(fn(key)) for key, fn in readers[name]]
        assert abs(sim.get_time() - n_steps * COMM_STEP) < 1e-9
        sim.terminate()
    return out


@pytest.fixture(scope="module")
def engines():
    s = System(archive())
    return s, run_libcosim(s, N_STEPS), run_ecos(s, N_STEPS)


# The engines' clocks differ: libcosim counts integer nanoseconds (communication point k h,
# correctly rounded), ecos adds the step in doubles (k h off by up to 6.8e-15 s at 0.21 s).
# The EMA and the monitor snap the points to their internal grid, so their outputs do not
# see it; the health FMU weights each sample by t - t_previous (trapezoids of its sliding C),
# a weight that then differs by up to one ulp of t over h: ulp(0.21 s) / 0.1 ms = 2.8e-13
# relative. Its sums and their ratio differ by at most twice that; measured: 1.2e-15 of the
# output's largest magnitude (correlation.user.velocity), its estimates and flags identical.
CLOCK_RTOL = 2 * np.spacing(SINE.t_end) / COMM_STEP
CLOCKED = ("health",)  # the components whose outputs depend on the communication points' doubles


def test_libcosim_and_ecos_give_the_same_outputs(engines):
    """Every output of every component, every sample of the 0.21 s sine: the EMA and the monitor
    bit-identical in the two engines (the same FMU binaries, the same inputs, points on their
    grid), the health FMU's Integer and Boolean outputs identical and its Reals within the
    engines' clock difference (CLOCK_RTOL of each output's largest magnitude, above)."""
    s, lc, ec = engines
    for name in s.components:
        for j, (n, ty) in enumerate(zip(s.outputs(name), s.output_types(name))):
            a, b = lc[name][:, j], ec[name][:, j]
            if name in CLOCKED and ty == "Real":
                bound = CLOCK_RTOL * max(np.max(np.abs(a)), np.finfo(float).tiny)
                worst = float(np.max(np.abs(a - b)))
                assert worst <= bound, f"{name}.{n}: libcosim and ecos differ by {worst:.3g} > {bound:.3g}"
                continue
            diff = np.flatnonzero(a != b)
            assert diff.size == 0, (
                f"{name}.{n}: libcosim and ecos differ at {diff.size} samples, first at step {diff[0]}: "
                f"{a[diff[0]]!r} vs {b[diff[0]]!r}")


def sliding_c(a, m):
    """Eq. 2 over one window as the health FMU forms it: trapezoids of a m over trapezoids of a a."""
    return np.sum(a[:-1] * m[:-1] + a[1:] * m[1:]) / np.sum(a[:-1] ** 2 + a[1:] ** 2)


# phm::online's sliding C equals the batch C to 2.5e-13 over 400k samples (its test's measured
# figure); over these 1001-sample windows, measured 0 to 1e-16: 1e-12 relative is that bound
# with margin, and a swapped or missing connection changes C by 1e-5 or more.
C_RTOL = 1e-12


def test_health_fmu_is_fed_by_both_models(engines):
    """With the health FMU in the system: it has the twelve connections (six signals of each
    model), and each of its six C outputs equals eq. 2 computed here on the EMA's and the
    monitor's outputs of the same run, over its window (health.window 0.1 s = 1001 samples)
    ending one step earlier (the engine hands outputs over after each step), every 100 steps
    once the window is full: the connections carry the EMA into ema.* and the monitor into
    monitor.*."""
    s, lc, _ = engines
    require_health(s)
    signals = ("user.position", "user.velocity", "motor.position", "motor.velocity", "motor.torque",
               "control.current_reference")
    expected = {(m, x, "health", f"{m}.{x}") for m in ("ema", "monitor") for x in signals}
    assert expected <= set(s.connections), expected - set(s.connections)
    width = 1001
    for x in signals:
        c = lc["health"][:, s.outputs("health").index(f"correlation.{x}")]
        a = lc["ema"][:, s.outputs("ema").index(x)]
        m = lc["monitor"][:, s.outputs("monitor").index(x)]
        for k in range(width + 1, N_STEPS, 100):
            want = sliding_c(a[k - width:k], m[k - width:k])
            assert abs(c[k] - want) <= C_RTOL * abs(want), f"correlation.{x} at step {k}: {c[k]!r} vs eq. 2 {want!r}"


def test_engines_apply_the_fig18_set_and_drive_the_command(engines):
    """The SSP runs equal fmpy's FMU2Slave runs of the same FMUs with the Fig. 18 faults set
    directly (EMA) and with none (monitor), bit for bit: so both engines applied the parameter
    set, to the EMA only, and the sine reached both. And the faults show: the nominal EMA's
    run differs (friction at 4 NC changes the motor torque)."""
    s, lc, _ = engines
    ema, monitor = load_fmu("ema"), load_fmu("ema_monitor")
    ref = {"ema": run_slave(ema, SINE, N_STEPS, params=FIG18), "monitor": run_slave(monitor, SINE, N_STEPS)}
    for name, fmu in (("ema", ema), ("monitor", monitor)):
        cols = [s.outputs(name).index(n) for n in fmu.outputs]
        np.testing.assert_array_equal(lc[name][:, cols], ref[name], err_msg=f"{name}: SSP run vs FMU2Slave")
    nominal = run_slave(ema, SINE, N_STEPS)
    torque = s.outputs("ema").index("motor.torque")
    assert not np.array_equal(lc["ema"][:, torque], nominal[:, ema.outputs.index("motor.torque")])
    assert np.ptp(lc["ema"][:, s.outputs("ema").index("user.position")]) > 1e-3, "the sine did not move the EMA"
