"""The Rust master `fopid sim` and the shipped SSP system, against the FMPy driver.

Both masters step the same FMUs with the same fixed-step Gauss–Seidel (plant first) scheme, so
they must agree to rounding: 1e-9 relative to the step (issue 4). FMPy's own SSP simulator
(`fmpy.ssp.simulation.simulate_ssp`) is a Jacobi master with its own start-up rules; it is
compared with a line-by-line mirror of it built on the FMPy driver, and with the exact loop
delayed as its Jacobi scheme delays it.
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
    """FMPy's SSP master runs the shipped system, step for step as our mirror of it predicts.

    What `fmpy.ssp.simulation.simulate_ssp` (FMPy 0.3.32) does, read from its source (the
    mirror, `LoopDriver.run_like_simulate_ssp`, documents each point): it opens only `.ssp`
    zips; it ignores ParameterBindings (the FMUs' start values are the same C1 / eq. 29); every
    connector starts at 0.0 and no input is set before or during initialization, so the
    controller's initial sample sees a zero error; it steps the components in `<Elements>` order,
    each with its inputs taken from its connectors, and applies the connections only after all
    have stepped (Jacobi); the system input `reference` is driven through `input` but reaches
    controller.reference only through a connection, one step late; time advances by repeated
    addition while time < stop; row k holds the values after the step that starts at t_k.

    (An earlier emulation set reference = 1 during initialization and zeroed only the exchanged
    values: its controller fired its derivative kick one sample early, and the Tustin-discretised
    Oustaloup filter's alternating-sign tail then gave a negative speed at t_2. Mock FMUs without
    memory could not show that.)
    """
    from fmpy.ssp.simulation import simulate_ssp

    ssp = _ssp_from_shipped_ssd(system_ssd, tmp_path)
    stop, step = 0.3, 1e-4
    result = simulate_ssp(
        str(ssp), stop_time=stop, step_size=step, input={"reference": lambda _time: 1.0}
    )
    mirror = loops.run_like_simulate_ssp(stop=stop, step=step, reference=1.0)
    assert len(result) == len(mirror.time) >= int(round(stop / step))
    assert np.max(np.abs(result["time"] - mirror.time)) == 0.0
    for column, ours in (("plant.speed", mirror.speed), ("controller.u", mirror.u)):
        difference = np.max(np.abs(result[column] - ours))
        print(f"simulate_ssp vs mirror, {column}: {difference:.3e}")
        assert difference <= AGREEMENT, f"simulate_ssp vs mirror, {column}: {difference:.3e}"
    # The reference really went in through the system connector, one step late.
    assert np.all(result["reference"] == 1.0)
    assert result["controller.reference"][0] == 1.0  # after the connections of step 0
    assert result["controller.u"][0] == 0.0  # step 0 still saw reference 0

    # Against the exact loop: relative to textbook sampled-data control (Gauss–Seidel, reference
    # in place at t0), this Jacobi loop samples the measurement one step late (the controller's
    # sample at t_{k+1} sees y(t_k)) and first sees the reference at t_2. So its truth is the exact
    # continuous loop with a pure delay Ts on the measurement and 2·Ts on the reference; what is
    # left is the same sampling + Oustaloup error that Gauss–Seidel must keep within 0.5 % of the
    # step against the undelayed exact loop (test_closed_loop.STEP_TOLERANCE).
    c1 = ref.CONTROLLERS["C1"]
    speed_times = mirror.time + step  # row k's speed is y(t_{k+1})
    truth = ref.delayed_step_response(c1, speed_times, feedback_delay=step, reference_delay=2 * step)
    check = ref.delayed_step_response(
        c1, speed_times, feedback_delay=step, reference_delay=2 * step, method="euler"
    )
    assert np.max(np.abs(truth - check)) < 1e-6, "Talbot and Euler disagree on the delayed loop"
    error = np.max(np.abs(result["plant.speed"] - truth))
    undelayed = np.max(np.abs(result["plant.speed"] - ref.step_response(c1, speed_times)))
    print(f"simulate_ssp vs exact delayed loop: {error:.3e}; vs undelayed exact: {undelayed:.3e}")
    assert error <= 0.005


def test_fopid_sim_runs_the_ssp_archive_like_the_ssd(fopid_sim, system_ssd, tmp_path):
    """Users feed `.ssp` archives: the archive FMPy runs above gives `fopid sim` exactly the
    run of the `.ssd` it was zipped from (same FMUs, same bindings, same master)."""
    ssp = _ssp_from_shipped_ssd(system_ssd, tmp_path)
    runs = {}
    for system in (system_ssd, ssp):
        out = tmp_path / f"{system.suffix[1:]}.csv"
        command = [str(fopid_sim), "sim", str(system), "--stop", "0.3", "--step", "1e-4"]
        command += ["--input", "reference=step:0:0:1", "--out", str(out)]
        run = subprocess.run(command, capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stderr
        assert "step metrics of plant.speed" in run.stdout, run.stdout
        runs[system.suffix] = _read_csv(out)
    ssd_run, ssp_run = runs[".ssd"], runs[".ssp"]
    assert list(ssd_run) == list(ssp_run)
    assert len(ssp_run["time"]) == 3001
    for name in ssd_run:
        assert np.max(np.abs(ssd_run[name] - ssp_run[name])) <= AGREEMENT, name
    # And it is the speed loop, not a stalled system: the speed reached the step.
    assert abs(ssp_run["plant.speed"][-1] - 1.0) < 0.01
