"""The FMI 3.0 FMUs (target/fmu/fmi3/) through FMPy 0.3.32, an importer we did not write:
validate_fmu finds no problem, simulate_fmu runs each against the same closed forms as the FMI
2.0 ones, an FMU3Slave closed loop (Gauss–Seidel, plant first) of C1, C3–C6 stays within 0.5 %
of the exact continuous reference, and the FMI 3.0 loop equals the FMI 2.0 loop bit for bit.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave
from fmpy.validation import validate_fmu

import fmpy_loop
import reference as ref
from conftest import ROOT, assert_fmutool_check_passes, missing, simulate_cs as _simulate
from test_closed_loop import _parameters, assert_loop_follows_the_exact_reference

FMI3_DIR = ROOT / "target" / "fmu" / "fmi3"


def _fmi3(name: str):
    path = FMI3_DIR / f"{name}.fmu"
    if not path.is_file():
        missing(str(path.relative_to(ROOT)), "run `cargo run --release -p tools -- pack`")
    return path


@pytest.fixture(scope="session")
def controller3():
    return _fmi3("FopidController")


@pytest.fixture(scope="session")
def plant3():
    return _fmi3("PmsmPlant")


@pytest.fixture(params=["controller3", "plant3"])
def any_fmu3(request):
    return request.getfixturevalue(request.param)


def test_fmpy_validator_reports_no_problem(any_fmu3):
    problems = validate_fmu(str(any_fmu3))
    assert problems == [], "\n".join(problems)


def test_fmu_manipulation_toolbox_check_reports_no_error(any_fmu3):
    assert_fmutool_check_passes(any_fmu3, "3")


def _start(variable):
    if variable.type == "Boolean":
        return str(variable.start).lower() in ("true", "1")
    return float(variable.start)


def test_description_is_fmi3_with_the_fmi2_variables(any_fmu3):
    md3 = read_model_description(str(any_fmu3))
    md2 = read_model_description(str(ROOT / "target" / "fmu" / any_fmu3.name))
    assert md3.fmiVersion == "3.0" and md2.fmiVersion == "2.0"
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier
    names3 = {v.name: v for v in md3.modelVariables}
    # Same names, value references, causalities and start values; plus the independent `time`.
    assert set(names3) == {v.name for v in md2.modelVariables} | {"time"}
    assert names3["time"].causality == "independent"
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for v2 in md2.modelVariables:
        v3 = names3[v2.name]
        assert (v3.valueReference, v3.causality, v3.variability) == (
            v2.valueReference, v2.causality, v2.variability
        ), v2.name
        assert v3.type == types[v2.type], v2.name
        assert (v3.start is None) == (v2.start is None), v2.name
        if v2.start is not None:
            assert _start(v3) == _start(v2), v2.name
    assert md3.coSimulation.canGetAndSetFMUstate and md3.coSimulation.canSerializeFMUstate
    assert md3.instantiationToken != md2.guid


def test_simulate_fmu_runs_the_plant_exactly(plant3):
    current = 2.5
    result = _simulate(plant3, {"iq_ref": current}, stop=0.5, step=1e-3)
    exact = ref.plant_step_analytic(result["time"], current)
    assert len(result) == 501
    assert np.max(np.abs(result["speed"] - exact)) < 1e-9 * np.max(np.abs(exact))


def test_simulate_fmu_runs_the_controller_proportionally(controller3):
    # P only: u = Kp·(reference − measurement) at every sample.
    start = {"Kp": 3.0, "Ki": 0.0, "Kd": 0.0, "reference": 5.0, "measurement": 1.0}
    result = _simulate(controller3, start, stop=0.01, step=1e-4)
    assert np.all(result["u"] == pytest.approx(12.0, rel=1e-12))


class Fmu3(fmpy_loop.Fmu):
    """fmpy_loop's FMU wrapper over FMPy's FMU3Slave: the same calls with FMI 3.0's names."""

    def __init__(self, unzip_dir: str, model_description, instance_name: str):
        self.description = model_description
        self.variables = {v.name: v for v in model_description.modelVariables}
        self.slave = FMU3Slave(
            guid=model_description.guid,
            unzipDirectory=unzip_dir,
            modelIdentifier=model_description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )

    def set(self, name: str, value):
        v = self.variables[name]
        {
            "Float64": lambda: self.slave.setFloat64([v.valueReference], [float(value)]),
            "Int32": lambda: self.slave.setInt32([v.valueReference], [int(value)]),
            "Boolean": lambda: self.slave.setBoolean([v.valueReference], [bool(value)]),
        }[v.type]()

    def get(self, name: str):
        v = self.variables[name]
        return {
            "Float64": lambda: self.slave.getFloat64([v.valueReference])[0],
            "Int32": lambda: self.slave.getInt32([v.valueReference])[0],
            "Boolean": lambda: bool(self.slave.getBoolean([v.valueReference])[0]),
        }[v.type]()

    def start(self, parameters: dict, inputs: dict, start_time: float = 0.0):
        """instantiate → parameters → initialization mode (start time, inputs) → Step Mode."""
        self.slave.instantiate()
        for name, value in parameters.items():
            self.set(name, value)
        self.slave.enterInitializationMode(startTime=start_time)
        for name, value in inputs.items():
            self.set(name, value)
        self.slave.exitInitializationMode()


class LoopDriver3(fmpy_loop.LoopDriver):
    """fmpy_loop's closed loop, unchanged, over FMU3Slave instances."""

    def instance(self, which: str, name: str | None = None, guid=None) -> Fmu3:
        return Fmu3(self.unzip_dirs[which], self.descriptions[which], name or which)


@pytest.fixture(scope="session")
def loops3(controller3, plant3):
    driver = LoopDriver3(controller3, plant3)
    # FMU3Slave.doStep returns (event, terminate, early return, last time); the driver ignores it.
    yield driver
    driver.close()


@pytest.mark.parametrize("name", ["C1", "C3", "C4", "C5", "C6"])
def test_fmu3slave_closed_loop_follows_the_exact_reference(loops3, name):
    assert_loop_follows_the_exact_reference(loops3, name, "FMI 3.0")


def test_fmi3_loop_equals_the_fmi2_loop_bit_for_bit(loops3, loops):
    kwargs = dict(stop=0.8, step=1e-4, reference=1000.0, load_torque=160.0, load_time=0.5)
    three = loops3.run(_parameters("C3"), **kwargs)
    two = loops.run(_parameters("C3"), **kwargs)
    assert np.array_equal(three.speed.view(np.uint64), two.speed.view(np.uint64))
    assert np.array_equal(three.u.view(np.uint64), two.u.view(np.uint64))


def test_do_step_output_arguments_and_state_round_trip(controller3):
    md = read_model_description(str(controller3))
    unzip = extract(str(controller3))
    try:
        fmu = Fmu3(unzip, md, "c")
        fmu.start({}, {"reference": 1.0, "measurement": 0.0})
        assert fmu.slave.doStep(0.0, 1e-4) == (False, False, False, pytest.approx(1e-4, abs=0))
        state = fmu.slave.getFMUState()
        blob = fmu.slave.serializeFMUState(state)
        after = []
        for k in range(1, 20):
            fmu.slave.doStep(k * 1e-4, 1e-4)
            after.append(fmu.get("u"))
        restored = fmu.slave.deserializeFMUState(blob)
        fmu.slave.setFMUState(restored)
        again = []
        for k in range(1, 20):
            fmu.slave.doStep(k * 1e-4, 1e-4)
            again.append(fmu.get("u"))
        assert np.array_equal(np.array(after).view(np.uint64), np.array(again).view(np.uint64))
        fmu.slave.freeFMUState(state)
        fmu.slave.freeFMUState(restored)
        fmu.close()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)


def test_wrong_token_makes_instantiate_fail_cleanly(controller3):
    md = read_model_description(str(controller3))
    unzip = extract(str(controller3))
    try:
        md.guid = "{00000000-0000-0000-0000-000000000000}"
        fmu = Fmu3(unzip, md, "c")
        with pytest.raises(Exception, match="Failed to instantiate"):
            fmu.slave.instantiate()
        fmu.slave.freeLibrary()
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
