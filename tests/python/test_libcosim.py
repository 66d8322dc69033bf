"""The FMUs in a second, stricter importer: OSP libcosim (through libcosimpy).

libcosim loads FMUs with the FMI Library (FMIL, the loader OMSimulator and PyFMI use too), checks
the model description against its own rules and drives the FMUs with its fixed-step algorithm:
every slave steps from the values exchanged at the end of the previous step (a Jacobi scheme),
after an initialization in which connected outputs are propagated to inputs.
"""

from __future__ import annotations

import numpy as np
import pytest

import reference as ref

STEP = 1e-4  # s
STOP = 0.5  # s
NANOSECONDS = 1_000_000_000


def _libcosim():
    try:
        from libcosimpy.CosimEnums import CosimVariableType
        from libcosimpy.CosimExecution import CosimExecution
        from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
        from libcosimpy.CosimObserver import CosimObserver
        from libcosimpy.CosimSlave import CosimLocalSlave
    except ImportError as error:  # pragma: no cover - the venv pins libcosimpy
        pytest.fail(f"libcosimpy is not installed in the test venv: {error}")
    log_output_level(CosimLogLevel.WARNING)
    return CosimExecution, CosimLocalSlave, CosimObserver, CosimVariableType


def _run(controller_fmu, plant_fmu, gains: ref.Fopid, reference: float):
    CosimExecution, CosimLocalSlave, CosimObserver, CosimVariableType = _libcosim()
    execution = CosimExecution.from_step_size(step_size=int(round(STEP * NANOSECONDS)))
    controller = execution.add_local_slave(
        CosimLocalSlave(fmu_path=str(controller_fmu), instance_name="controller")
    )
    plant = execution.add_local_slave(CosimLocalSlave(fmu_path=str(plant_fmu), instance_name="plant"))
    cv = {v.name.decode(): v.reference for v in execution.slave_variables(controller)}
    pv = {v.name.decode(): v.reference for v in execution.slave_variables(plant)}
    execution.connect_real_variables(controller, cv["u"], plant, pv["iq_ref"])
    execution.connect_real_variables(plant, pv["speed"], controller, cv["measurement"])
    for name, value in (
        ("Kp", gains.kp),
        ("Ki", gains.ki),
        ("lambda", gains.lam),
        ("Kd", gains.kd),
        ("mu", gains.mu),
        ("reference", reference),
    ):
        execution.real_initial_value(controller, cv[name], value)
    steps = int(round(STOP / STEP))
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    observer.start_time_series(plant, pv["speed"], CosimVariableType.REAL)
    assert execution.simulate_until(target_time=int(round(STOP * NANOSECONDS)))
    samples = observer.time_series_real_samples(plant, pv["speed"], from_step=0, sample_count=steps + 1)
    # libcosimpy returns (time points in ns, step numbers, values).
    times = np.asarray(samples[0], dtype=float) / NANOSECONDS
    values = np.asarray(samples[2], dtype=float)
    return times, values


@pytest.mark.parametrize("name", ["C1", "C5"])
def test_libcosim_runs_the_speed_loop_close_to_the_exact_reference(controller_fmu, plant_fmu, name):
    gains = ref.CONTROLLERS[name]
    times, speed = _run(controller_fmu, plant_fmu, gains, reference=1.0)
    assert len(times) >= int(round(STOP / STEP)), f"libcosim recorded only {len(times)} samples"
    assert np.all(np.diff(times) > 0)
    exact = ref.step_response(gains, times)
    deviation = np.max(np.abs(speed - exact))
    print(f"{name}: libcosim (Jacobi) max |speed - exact| = {deviation:.3e} of the step")
    # The same bound as the Rust master's Jacobi runs: one sample of extra loop delay at 10 kHz
    # costs well under 1 % of the step for these loops (crossover ~40 rad/s).
    assert deviation < 0.01


def test_libcosim_and_the_rust_master_agree_on_jacobi(controller_fmu, plant_fmu, fopid_sim, system_ssd, tmp_path):
    """Two independent Jacobi masters (libcosim and `fopid sim --algorithm jacobi`) on the same
    FMUs do the same arithmetic, so they must agree to rounding."""
    import csv
    import subprocess

    gains = ref.CONTROLLERS["C1"]
    times, speed = _run(controller_fmu, plant_fmu, gains, reference=1.0)
    out = tmp_path / "jacobi.csv"
    command = [str(fopid_sim), "sim", str(system_ssd), "--stop", str(STOP), "--step", str(STEP)]
    command += ["--algorithm", "jacobi", "--set", "controller.reference=1", "--out", str(out)]
    for key, value in (("Kp", gains.kp), ("Ki", gains.ki), ("lambda", gains.lam), ("Kd", gains.kd), ("mu", gains.mu)):
        command += ["--set", f"controller.{key}={value!r}"]
    run = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    header = rows[0]
    body = np.array(rows[1:], dtype=float)
    rust = dict(zip(header, body.T))
    rust_at = {round(t / STEP): y for t, y in zip(rust["time"], rust["plant.speed"])}
    common = [(y, rust_at[round(t / STEP)]) for t, y in zip(times, speed) if round(t / STEP) in rust_at]
    assert len(common) >= len(times) - 2, "the two masters must report the same communication points"
    difference = max(abs(a - b) for a, b in common)
    print(f"libcosim vs fopid sim (Jacobi): max difference {difference:.3e} of the step")
    assert difference <= 1e-9
