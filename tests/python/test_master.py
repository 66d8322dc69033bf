"""The Rust master `fopid sim` and the shipped SSP system, against the FMPy driver.

Both masters step the same FMUs with the same fixed-step Gauss–Seidel (plant first) scheme, so
they must agree to rounding: 1e-9 relative to the step (issue 4). FMPy's own SSP simulator
(`fmpy.ssp.simulation.simulate_ssp`) is a Jacobi master that starts every connector at 0; it is
compared with the FMPy driver run the same way.
"""

from __future__ import annotations

import csv
import subprocess
import types
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

import fmpy_loop
import reference as ref
from conftest import CONTROLLER_FMU, PLANT_FMU

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
AGREEMENT = 1e-9  # relative to the step: the two masters do the same arithmetic


def _parameters(name):
    c = ref.CONTROLLERS[name]
    return fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu)


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return {name: body[:, i] for i, name in enumerate(header)}


@pytest.mark.parametrize("name", ["C1", "C3", "C4", "C5", "C6"])
def test_fopid_sim_agrees_with_the_fmpy_loop(fopid_sim, system_ssd, loops, tmp_path, name):
    out = tmp_path / f"{name}.csv"
    command = [str(fopid_sim), "sim", str(system_ssd), "--stop", "1", "--step", "1e-4"]
    command += ["--set", "controller.reference=1"]
    for key, value in _parameters(name).items():
        command += ["--set", f"controller.{key}={value!r}"]
    command += ["--out", str(out)]
    run = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    columns = _read_csv(out)
    assert list(columns)[0] == "time"
    rust_time, rust_speed = columns["time"], columns["plant.speed"]

    fmpy = loops.run(_parameters(name), stop=1.0, step=1e-4, reference=1.0)
    index = np.rint(rust_time / 1e-4).astype(int)
    assert np.max(np.abs(rust_time - fmpy.time[index])) < 1e-9
    assert index[-1] == len(fmpy.time) - 1, "the Rust master must run to the stop time"
    difference = np.max(np.abs(rust_speed - fmpy.speed[index]))
    print(f"{name}: max |fopid sim − FMPy loop| = {difference:.3e} of the step")
    assert difference <= AGREEMENT


def _ssp_from_shipped_ssd(ssd: Path, destination: Path) -> Path:
    """Zip the shipped .ssd with the packed FMUs into an .ssp that FMPy can open."""
    tree = ET.parse(ssd)
    fmus = {CONTROLLER_FMU.name: CONTROLLER_FMU, PLANT_FMU.name: PLANT_FMU}
    members = {}
    for component in tree.iter(f"{{{SSD_NS}}}Component"):
        source = component.get("source", "")
        fmu = fmus.get(Path(source).name)
        assert fmu is not None, f"component {component.get('name')!r}: unknown source {source!r}"
        inside = f"resources/{fmu.name}"
        component.set("source", inside)
        members[inside] = fmu
    assert len(members) == 2, f"{ssd} must use both FMUs, uses {sorted(members)}"
    ET.register_namespace("ssd", SSD_NS)
    ET.register_namespace("ssc", "http://ssp-standard.org/SSP1/SystemStructureCommon")
    ET.register_namespace("ssv", "http://ssp-standard.org/SSP1/SystemStructureParameterValues")
    ET.register_namespace("ssm", "http://ssp-standard.org/SSP1/SystemStructureParameterMapping")
    ET.register_namespace("ssb", "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary")
    ssp = destination / "pmsm_speed_loop.ssp"
    with zipfile.ZipFile(ssp, "w") as archive:
        archive.writestr("SystemStructure.ssd", ET.tostring(tree.getroot(), xml_declaration=True))
        for inside, fmu in members.items():
            archive.write(fmu, inside)
    return ssp


def test_shipped_ssd_runs_in_fmpy_simulate_ssp(system_ssd, loops, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp

    ssp = _ssp_from_shipped_ssd(system_ssd, tmp_path)
    stop, step = 0.3, 1e-4
    # The shipped system exposes `reference` as a system input connector wired to
    # controller.reference; FMPy copies system inputs to the connected component inputs before
    # every step, so the reference is driven through simulate_ssp's `input` (a function of time).
    result = simulate_ssp(
        str(ssp), stop_time=stop, step_size=step, input={"reference": lambda _time: 1.0}
    )
    speed_column = next(n for n in result.dtype.names if n.endswith("plant.speed"))
    ssp_speed = result[speed_column]

    # FMPy's SSP master is Jacobi with every connector starting at 0, and row k holds the values
    # after the step that starts at t_k: emulate exactly that with the FMPy driver.
    jacobi = loops.run(_parameters("C1"), stop=stop, step=step, reference=1.0, scheme="jacobi-zero")
    count = min(len(ssp_speed), len(jacobi.speed) - 1)
    assert count >= int(round(stop / step)) - 1
    difference = np.max(np.abs(ssp_speed[:count] - jacobi.speed[1 : count + 1]))
    assert difference <= AGREEMENT, f"simulate_ssp vs Jacobi FMPy loop: {difference:.3e}"
    # And the system really is the speed loop: it tracks the exact reference up to the one
    # sample of delay Jacobi adds (within 1 % of the step over 0.3 s for C1).
    exact = ref.step_response(ref.CONTROLLERS["C1"], jacobi.time)
    assert np.max(np.abs(jacobi.speed - exact)) < 0.01
