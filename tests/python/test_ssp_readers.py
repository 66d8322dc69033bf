"""`target/fmu/pmsm_speed_loop.ssp` (written by `fopid pack`) in every SSP reader we know.

* OSP libcosim (`CosimExecution.from_ssp_file`), with the step size from the archive's OSP
  annotation and with an explicit one: a Jacobi master, so it must agree with
  `fopid sim --algorithm jacobi` to rounding.
* FMPy's `simulate_ssp`, handed the system's own parameter set (it applies no binding otherwise):
  a Jacobi master with its own start-up (every connector starts at 0), checked step for step
  against a mirror of that scheme written on the FMPy driver.
* `fopid sim`: the archive runs bit for bit like the shipped `systems/pmsm_speed_loop.ssd` with
  the same reference.
* fmu-manipulation-toolbox's `fmucontainer` on the shipped `.ssd` (zipped with the FMUs): one
  container FMU with the system's inputs, running like `fopid sim --algorithm jacobi`.

And the units: every connector's unit is the FMU variable's unit, defined in `ssd:Units` with the
FMU's base unit.
"""

from __future__ import annotations

import csv
import subprocess
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import reference as ref
from conftest import FMU_DIR, SYSTEM_SSD, _existing

SSP = FMU_DIR / "pmsm_speed_loop.ssp"
NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
STEP = 1e-4  # s, the archive's OSP baseStepSize
STOP = 0.3  # s
NANOSECONDS = 1_000_000_000
REFERENCE = 1000.0  # rpm, bound in the archive
AGREEMENT = 1e-9  # relative to the step: same arithmetic in both masters


@pytest.fixture(scope="session")
def ssp() -> Path:
    return _existing(SSP, "run `cargo run --release -p tools -- pack`")


def _read_csv_text(path: Path) -> dict[str, list[str]]:
    """Columns as the exact text written (for bit-for-bit comparisons)."""
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    return {name: [row[i] for row in rows[1:]] for i, name in enumerate(rows[0])}


def _fopid_sim(binary: Path, system: Path, out: Path, *options: str) -> dict[str, np.ndarray]:
    command = [str(binary), "sim", str(system), "--out", str(out), *options]
    run = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    return {name: np.array(values, dtype=float) for name, values in _read_csv_text(out).items()}


def _ssd_root(ssp: Path) -> ET.Element:
    with zipfile.ZipFile(ssp) as archive:
        return ET.fromstring(archive.read("SystemStructure.ssd"))


def _libcosim_run(ssp: Path, step_size_ns: int | None):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    if step_size_ns is None:
        execution = CosimExecution.from_ssp_file(str(ssp))
    else:
        execution = CosimExecution.from_ssp_file(str(ssp), step_size=step_size_ns)
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    assert sorted(slaves) == ["controller", "plant"]
    steps = int(round(STOP / STEP))
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    references = {}
    for slave, variable in (("plant", "speed"), ("controller", "u")):
        names = {v.name.decode(): v.reference for v in execution.slave_variables(slaves[slave])}
        references[slave] = names[variable]
        observer.start_time_series(slaves[slave], names[variable], CosimVariableType.REAL)
    assert execution.simulate_until(target_time=int(round(STOP * NANOSECONDS)))
    columns = {}
    for slave, variable in (("plant", "speed"), ("controller", "u")):
        samples = observer.time_series_real_samples(
            slaves[slave], references[slave], from_step=0, sample_count=steps + 1
        )
        columns["time"] = np.asarray(samples[0], dtype=float) / NANOSECONDS
        columns[f"{slave}.{variable}"] = np.asarray(samples[2], dtype=float)
    return columns


def test_archive_layout_is_the_one_every_reader_accepts(ssp):
    with zipfile.ZipFile(ssp) as archive:
        names = sorted(archive.namelist())
    assert names == ["SystemStructure.ssd", "resources/FopidController.fmu", "resources/PmsmPlant.fmu"]
    root = _ssd_root(ssp)
    system = root.find("ssd:System", NS)
    # libcosim: every connection joins two components (no system boundary), every connector typed.
    assert system.find("ssd:Connectors", NS) is None
    for connection in system.iter(f"{{{NS['ssd']}}}Connection"):
        for key in ("startElement", "startConnector", "endElement", "endConnector"):
            assert connection.get(key), f"connection without {key}"
    for connector in system.iter(f"{{{NS['ssd']}}}Connector"):
        assert connector.find("ssc:Real", NS) is not None, connector.get("name")
    algorithm = root.find(
        "ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
        "/osp:Algorithm/osp:FixedStepAlgorithm",
        NS,
    )
    assert algorithm is not None and float(algorithm.get("baseStepSize")) == STEP
    # FMPy's reader validates the SSD against the SSP 1.0 schema and reads the units.
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp))
    assert {unit.name for unit in ssd.units} >= {"rpm", "A"}


def test_connector_units_are_the_fmus_units(ssp, controller_fmu, plant_fmu, system_ssd):
    from fmpy import read_model_description

    descriptions = {
        "controller": read_model_description(str(controller_fmu)),
        "plant": read_model_description(str(plant_fmu)),
    }
    for where, root in (("the .ssp", _ssd_root(ssp)), ("the shipped .ssd", ET.parse(system_ssd).getroot())):
        defined = {}
        for unit in root.findall("ssd:Units/ssc:Unit", NS):
            base = unit.find("ssc:BaseUnit", NS)
            defined[unit.get("name")] = {k: float(v) for k, v in base.attrib.items()}
        checked = 0
        for component in root.iter(f"{{{NS['ssd']}}}Component"):
            md = descriptions[component.get("name")]
            variables = {v.name: v for v in md.modelVariables}
            fmu_units = {u.name: u.baseUnit for u in md.unitDefinitions}
            for connector in component.findall("ssd:Connectors/ssd:Connector", NS):
                variable = variables[connector.get("name")]
                unit = connector.find("ssc:Real", NS).get("unit")
                assert unit == variable.unit, f"{where}: {component.get('name')}.{variable.name}"
                assert unit in defined, f"{where}: unit {unit} not in ssd:Units"
                base = fmu_units[unit]
                for key in ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset"):
                    default = 1.0 if key == "factor" else 0.0
                    assert defined[unit].get(key, default) == float(getattr(base, key)), (where, unit, key)
                checked += 1
        assert checked >= 4, f"{where}: only {checked} connectors checked"


@pytest.mark.parametrize("explicit_step", [False, True], ids=["step-from-annotation", "explicit-step"])
def test_libcosim_runs_the_archive_like_fopid_sim_jacobi(ssp, fopid_sim, tmp_path, explicit_step):
    columns = _libcosim_run(ssp, int(round(STEP * NANOSECONDS)) if explicit_step else None)
    times = columns["time"]
    assert len(times) >= int(round(STOP / STEP))
    # The step size really is the annotation's 1e-4 s when none is given.
    assert np.allclose(np.diff(times), STEP, rtol=0, atol=1e-12)
    rust = _fopid_sim(
        fopid_sim, ssp, tmp_path / "jacobi.csv", "--stop", str(STOP), "--algorithm", "jacobi"
    )
    rust_row = {round(t / STEP): i for i, t in enumerate(rust["time"])}
    rows = [(i, rust_row[round(t / STEP)]) for i, t in enumerate(times) if round(t / STEP) in rust_row]
    assert len(rows) >= len(times) - 2, "the two masters must report the same communication points"
    for name in ("plant.speed", "controller.u"):
        ours = np.array([columns[name][i] for i, _ in rows])
        theirs = np.array([rust[name][j] for _, j in rows])
        difference = np.max(np.abs(ours - theirs)) / REFERENCE
        print(f"libcosim vs fopid sim (Jacobi), {name}: {difference:.3e} of the step")
        assert difference <= AGREEMENT, name
    # The bound reference reached the controller: the loop tracks 1000 rpm.
    assert abs(columns["plant.speed"][-1] - REFERENCE) < 0.02 * REFERENCE


def _mirror_of_simulate_ssp(loops, bound: dict, stop: float, step: float):
    """The archive stepped as `fmpy.ssp.simulation.simulate_ssp` (FMPy 0.3.32) steps it with
    `parameter_set=` the system's set, written independently on the FMPy driver: each FMU gets
    its bound values between setupExperiment and enterInitializationMode; every connector starts
    at 0.0; per step, in `<Elements>` order, a component's listed inputs are set from its
    connectors, it steps, its outputs are read; the connections are applied after all stepped
    (Jacobi); time advances by repeated addition while time < stop. Row k holds the values after
    the step from t_k. So the plant never sees the controller's initial sample u(t0) (its input
    over the first step is the connector's 0.0)."""
    controller, plant = loops.instance("controller"), loops.instance("plant")
    try:
        for name, fmu in (("controller", controller), ("plant", plant)):
            fmu.slave.instantiate()
            fmu.slave.setupExperiment(startTime=0.0)
            for variable, value in bound[name].items():
                fmu.set(variable, value)
            fmu.slave.enterInitializationMode()
            fmu.slave.exitInitializationMode()
        measurement = u = iq_ref = speed = 0.0
        times, speeds, outputs = [], [], []
        time = 0.0
        while time < stop:
            controller.set("measurement", measurement)
            controller.slave.doStep(time, step)
            u = controller.get("u")
            plant.set("iq_ref", iq_ref)
            plant.slave.doStep(time, step)
            speed = plant.get("speed")
            measurement, iq_ref = speed, u
            times.append(time)
            speeds.append(speed)
            outputs.append(u)
            time += step
    finally:
        plant.close()
        controller.close()
    return np.array(times), np.array(speeds), np.array(outputs)


def test_fmpy_simulate_ssp_runs_the_archive_with_the_system_parameter_set(ssp, loops):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp))
    (binding,) = ssd.system.parameterBindings
    (parameter_set,) = binding.parameterValues
    bound: dict[str, dict[str, float]] = {"controller": {}, "plant": {}}
    for parameter in parameter_set.parameters:
        component, variable = parameter.name.split(".", 1)
        bound[component][variable] = float(parameter.value)
    assert bound["controller"]["reference"] == REFERENCE
    assert {"Kp", "Ki", "Kd", "lambda", "mu"} <= set(bound["controller"])
    assert {"K", "tau1", "tau2"} <= set(bound["plant"])

    result = simulate_ssp(str(ssp), stop_time=STOP, step_size=STEP, parameter_set=parameter_set)
    times, speed, u = _mirror_of_simulate_ssp(loops, bound, STOP, STEP)
    assert len(result) == len(times) >= int(round(STOP / STEP))
    assert np.max(np.abs(result["time"] - times)) == 0.0
    for column, ours in (("plant.speed", speed), ("controller.u", u)):
        difference = np.max(np.abs(result[column] - ours)) / REFERENCE
        print(f"simulate_ssp vs its mirror, {column}: {difference:.3e} of the step")
        assert difference <= AGREEMENT, column
    # The bound values were applied: the loop settles on the bound reference, with the C1
    # overshoot (which a missing gain or reference would change)...
    assert abs(result["plant.speed"][-1] - REFERENCE) < 0.01 * REFERENCE
    assert 1.1 * REFERENCE < np.max(result["plant.speed"]) < 1.4 * REFERENCE
    # ...and without the parameter set FMPy applies no binding: the reference stays at its start 0.
    idle = simulate_ssp(str(ssp), stop_time=0.01, step_size=STEP)
    assert np.all(idle["plant.speed"] == 0.0)


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_fopid_sim_runs_the_archive_bit_identically_to_the_shipped_ssd(ssp, fopid_sim, tmp_path, algorithm):
    common = ["--stop", str(STOP), "--algorithm", algorithm]
    archive = _fopid_sim(fopid_sim, ssp, tmp_path / "ssp.csv", *common)
    shipped = _fopid_sim(
        fopid_sim, SYSTEM_SSD, tmp_path / "ssd.csv", *common, "--set", f"controller.reference={REFERENCE!r}"
    )
    archive_text = _read_csv_text(tmp_path / "ssp.csv")
    shipped_text = _read_csv_text(tmp_path / "ssd.csv")
    assert len(archive_text["time"]) == int(round(STOP / STEP)) + 1
    for name in ("time", "plant.speed", "controller.u"):
        assert archive_text[name] == shipped_text[name], f"{name} differs ({algorithm})"
    assert abs(archive["plant.speed"][-1] - REFERENCE) < 0.02 * REFERENCE
    assert shipped["plant.speed"][-1] == archive["plant.speed"][-1]


def test_fmucontainer_builds_the_shipped_ssd_into_one_fmu_that_runs_like_fopid_sim(
    system_ssd, fopid_sim, tmp_path
):
    """fmu-manipulation-toolbox's `fmucontainer` reads the shipped system (zipped with the FMUs,
    units and all) and exposes its system connectors as the container's interface; the container
    steps its FMUs in parallel from the values of the previous step, i.e. Jacobi, so FMPy running
    it must reproduce `fopid sim --algorithm jacobi` on the .ssd."""
    import sys

    import fmpy
    from test_master import _ssp_from_shipped_ssd

    ssp = _ssp_from_shipped_ssd(system_ssd, tmp_path)
    tool = Path(sys.executable).parent / "fmucontainer"
    run = subprocess.run(
        [str(tool), "-container", ssp.name], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    container = tmp_path / "pmsm_speed_loop.fmu"
    assert run.returncode == 0 and container.is_file(), run.stdout + run.stderr
    md = fmpy.read_model_description(str(container))
    interface = {v.name: v.causality for v in md.modelVariables if v.causality in ("input", "output")}
    assert interface == {"reference": "input", "load_torque": "input", "speed": "output"}

    result = fmpy.simulate_fmu(
        str(container), stop_time=STOP, output_interval=STEP, start_values={"reference": REFERENCE},
        output=["speed"],
    )
    rust = _fopid_sim(
        fopid_sim, system_ssd, tmp_path / "jacobi.csv", "--stop", str(STOP), "--algorithm", "jacobi",
        "--set", f"controller.reference={REFERENCE!r}",
    )
    assert len(result) == len(rust["time"])
    assert np.max(np.abs(result["time"] - rust["time"])) < 1e-12
    difference = np.max(np.abs(result["speed"] - rust["plant.speed"])) / REFERENCE
    print(f"fmucontainer FMU in FMPy vs fopid sim (Jacobi): {difference:.3e} of the step")
    assert difference <= AGREEMENT
