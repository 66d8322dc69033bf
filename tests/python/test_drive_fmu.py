"""PmsmDrive.fmu (the physical drive of eqs. 24–27 with current and voltage limits) in FMPy and
libcosim, against independent truth:

* limits off: PmsmPlant.fmu for a current-reference step (n/i_r reduces to eq. 29) and SciPy's
  exact ZOH of the physical model for a load step (the load acts at the shaft, eq. 25), any h;
* limits on: an RK4 integration at h/1000 with its own event location (drive_reference.py),
  including steps that cross several switches;
* the closed loop with FopidController.fmu (FMPy, libcosim) against the exact continuous loop.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description

import drive_reference as dr
import fmpy_loop
import reference as ref
from conftest import FMU_DIR, missing

DRIVE_FMU = FMU_DIR / "PmsmDrive.fmu"


@pytest.fixture(scope="session")
def drive_fmu():
    if not DRIVE_FMU.is_file():
        missing(str(DRIVE_FMU), "run `cargo run --release -p tools -- pack`")
    return DRIVE_FMU


@pytest.fixture(scope="session")
def drive(drive_fmu):
    """(unzip directory, model description) of the drive, extracted once."""
    import shutil

    directory = extract(str(drive_fmu))
    yield directory, read_model_description(str(drive_fmu))
    shutil.rmtree(directory, ignore_errors=True)


@pytest.fixture(scope="session")
def plant_pair(plant_fmu):
    import shutil

    directory = extract(str(plant_fmu))
    yield directory, read_model_description(str(plant_fmu))
    shutil.rmtree(directory, ignore_errors=True)


def _instance(pair, name, parameters=None):
    directory, description = pair
    fmu = fmpy_loop.Fmu(directory, description, name)
    fmu.start(parameters or {}, {"iq_ref": 0.0, "load_torque": 0.0})
    return fmu


def _run(fmu, inputs, h, outputs=("speed",)):
    """Steps `fmu` with per-step (iq_ref, load_torque); returns an array per output name."""
    got = {name: [] for name in outputs}
    t = 0.0
    for iq, tl in inputs:
        fmu.set("iq_ref", iq)
        fmu.set("load_torque", tl)
        fmu.slave.doStep(t, h)
        t += h
        for name in outputs:
            got[name].append(fmu.get(name))
    return {k: np.array(v) for k, v in got.items()}


def test_fmpy_validator_reports_no_problem(drive_fmu):
    from fmpy.validation import validate_fmu

    problems = validate_fmu(str(drive_fmu))
    assert problems == [], "\n".join(problems)


def test_fmu_manipulation_toolbox_check_reports_no_error(drive_fmu):
    from test_fmus import test_fmu_manipulation_toolbox_check_reports_no_error as check

    check(drive_fmu)


def test_interface(drive):
    variables = {v.name: v for v in drive[1].modelVariables}
    for name, causality, unit in [
        ("iq_ref", "input", "A"),
        ("load_torque", "input", "N.m"),
        ("speed", "output", "rpm"),
        ("iq", "output", "A"),
        ("uq", "output", "V"),
        ("torque", "output", "N.m"),
        ("iq_max", "parameter", "A"),
        ("uq_max", "parameter", "V"),
    ]:
        assert (variables[name].causality, variables[name].unit) == (causality, unit), name
    for name in ("R", "L", "Ce", "Cm", "GD2", "Ks", "Ts", "inverter_lag", "limit_current", "limit_voltage"):
        assert variables[name].causality == "parameter", name
    # The defaults are the documented motor whose reduction is eq. 29.
    m = dr.DEFAULT_MOTOR
    for name, value in [("R", m.r), ("L", m.l), ("Ce", m.ce), ("Cm", m.cm), ("GD2", m.gd2), ("Ks", m.ks), ("Ts", m.ts)]:
        assert float(variables[name].start) == pytest.approx(value, rel=1e-12), name


@pytest.mark.parametrize("h", [1e-4, 1e-3, 0.0137, 0.25])
def test_without_limits_a_current_step_equals_the_plant_fmu(drive, plant_pair, h):
    n = max(8, int(round(1.0 / h)))
    inputs = [(100.0, 0.0)] * n
    d = _instance(drive, "drive")
    p = _instance(plant_pair, "plant")
    try:
        got = _run(d, inputs, h)["speed"]
        want = _run(p, inputs, h)["speed"]
    finally:
        d.close()
        p.close()
    assert np.max(np.abs(got - want)) <= 1e-9 * np.max(np.abs(want))


@pytest.mark.parametrize("h", [1e-4, 2e-3, 0.05])
def test_without_limits_a_load_step_equals_the_exact_physical_model(drive, h):
    # The stated difference from PmsmPlant: the load acts at the shaft (eq. 25), not as a
    # current subtracted before the current loop; the truth is SciPy's ZOH of eqs. 24–27.
    n = max(20, int(round(0.6 / h)))
    iq = np.full(n, 50.0)
    load = np.where(np.arange(n) >= n // 3, 120.0, 0.0)
    d = _instance(drive, "drive")
    try:
        got = _run(d, list(zip(iq, load)), h, outputs=("speed", "iq", "torque"))
    finally:
        d.close()
    speed, current = dr.exact_linear(dr.DEFAULT_MOTOR, iq, load, h)
    assert np.max(np.abs(got["speed"] - speed)) <= 1e-9 * np.max(np.abs(speed))
    assert np.max(np.abs(got["iq"] - current)) <= 1e-9 * np.max(np.abs(current))
    assert np.allclose(got["torque"], dr.DEFAULT_MOTOR.cm * got["iq"], rtol=1e-15, atol=0.0)


def _alternating(h, n):
    out = []
    for k in range(n):
        t = k * h
        iq = 900.0 if int(t / 0.03) % 2 == 0 else -700.0
        out.append((iq, 150.0 if t > 0.05 else 0.0))
    return out


@pytest.mark.parametrize("lag", [0.0, 5e-3])
@pytest.mark.parametrize("h,n", [(1e-3, 120), (1e-2, 12)])
def test_with_limits_the_drive_agrees_with_rk4_at_h_over_1000(drive, lag, h, n):
    limits = dr.Limits(iq_max=800.0, uq_max=250.0)
    parameters = {"limit_current": True, "iq_max": 800.0, "limit_voltage": True, "uq_max": 250.0,
                  "inverter_lag": lag}
    inputs = _alternating(h, n)
    d = _instance(drive, "drive", parameters)
    try:
        got = _run(d, inputs, h, outputs=("speed", "iq", "uq"))
    finally:
        d.close()
    rk = dr.RkDrive(limits=limits, lag=lag if lag > 0.0 else None)
    want = {"speed": [], "iq": [], "uq": []}
    for iq, tl in inputs:
        rk.advance(iq, tl, h, substeps=1000)
        want["speed"].append(rk.speed)
        want["iq"].append(rk.iq)
        want["uq"].append(rk.uq)
    assert rk.events >= 4, f"only {rk.events} switches: the scenario does not test the limits"
    assert np.max(np.abs(got["uq"])) <= 250.0
    for name, scale in [("speed", np.max(np.abs(want["speed"]))), ("iq", 800.0), ("uq", 250.0)]:
        deviation = np.max(np.abs(got[name] - np.array(want[name]))) / scale
        print(f"lag {lag}, h {h}: {name} deviates {deviation:.2e} (relative)")
        assert deviation < 1e-9, name


def test_one_long_step_crosses_several_switches(drive):
    # 50 ms backwards, then one 60 ms step forwards against a load: the voltage clamps, the
    # current overshoots and the mode changes inside the step.
    parameters = {"limit_voltage": True, "uq_max": 150.0}
    d = _instance(drive, "drive", parameters)
    try:
        d.set("iq_ref", -300.0)
        d.set("load_torque", -300.0)
        d.slave.doStep(0.0, 0.05)
        d.set("iq_ref", 300.0)
        d.set("load_torque", 300.0)
        d.slave.doStep(0.05, 0.06)
        got = (d.get("speed"), d.get("iq"))
    finally:
        d.close()
    rk = dr.RkDrive(limits=dr.Limits(uq_max=150.0))
    rk.advance(-300.0, -300.0, 0.05, substeps=5000)
    before = rk.events
    rk.advance(300.0, 300.0, 0.06, substeps=6000)
    assert rk.events - before >= 2
    assert got[0] == pytest.approx(rk.speed, rel=1e-9, abs=1e-9)
    assert got[1] == pytest.approx(rk.iq, abs=1e-9 * 300.0)


def _shaft_load_exact(controller, time, reference, torque, t_load):
    y = ref.step_response(controller, time, size=reference)
    after = time > t_load
    y[after] += ref.talbot(dr.shaft_load_transform(controller, torque=torque), time[after] - t_load)
    return y


def test_fmpy_closed_loop_with_the_drive_follows_the_exact_loop(controller_fmu, drive_fmu):
    driver = fmpy_loop.LoopDriver(controller_fmu, drive_fmu)
    try:
        c = ref.CONTROLLERS["C1"]
        result = driver.run(fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu), stop=1.0, step=1e-4,
                            reference=1000.0, load_torque=160.0, load_time=0.6)
    finally:
        driver.close()
    exact = _shaft_load_exact(c, result.time, 1000.0, 160.0, 0.6)
    deviation = np.max(np.abs(result.speed - exact))
    print(f"C1 on PmsmDrive (FMPy, Gauss-Seidel): max |n - exact| = {deviation:.3f} rpm")
    assert deviation < 0.005 * 1000.0
    assert abs(result.speed[int(0.59 / 1e-4)] - 1000.0) < 1.0


def test_fmpy_closed_loop_anti_windup_settles_faster(controller_fmu, drive_fmu):
    c = ref.CONTROLLERS["C1"]
    base = fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu)
    drive_limits = {"limit_current": True, "iq_max": 1500.0}
    driver = fmpy_loop.LoopDriver(controller_fmu, drive_fmu)
    try:
        with_aw = driver.run({**base, "limit_output": True, "u_min": -1500.0, "u_max": 1500.0},
                             stop=0.8, step=1e-4, reference=1000.0, plant_parameters=drive_limits)
        without = driver.run(base, stop=0.8, step=1e-4, reference=1000.0, plant_parameters=drive_limits)
    finally:
        driver.close()

    def settling(result):
        outside = np.nonzero(np.abs(result.speed - 1000.0) > 20.0)[0]
        return result.time[outside[-1]]

    def overshoot(result):
        return (np.max(result.speed) - 1000.0) / 10.0

    print(f"anti-windup: {overshoot(with_aw):.1f} %, {settling(with_aw):.4f} s; "
          f"windup: {overshoot(without):.1f} %, {settling(without):.4f} s")
    assert np.max(np.abs(with_aw.u)) <= 1500.0
    assert np.max(np.abs(without.u)) > 1500.0
    assert settling(with_aw) < settling(without)
    assert overshoot(with_aw) < overshoot(without)


def test_libcosim_runs_the_drive_loop_close_to_the_exact_reference(controller_fmu, drive_fmu):
    from test_libcosim import _run as libcosim_run

    gains = ref.CONTROLLERS["C1"]
    times, speed = libcosim_run(controller_fmu, drive_fmu, gains, reference=1.0)
    exact = ref.step_response(gains, times)
    deviation = np.max(np.abs(speed - exact))
    print(f"C1 on PmsmDrive (libcosim, Jacobi): max |speed - exact| = {deviation:.3e} of the step")
    assert len(times) > 1000 and deviation < 0.01


def test_the_rust_master_runs_the_drive_system_like_the_fmpy_loop(controller_fmu, drive_fmu, fopid_sim, tmp_path):
    """systems/pmsm_drive_loop.ssd in `fopid sim` (Gauss-Seidel, drive first) with the current
    limit and anti-windup switched on by --set: the same arithmetic as the FMPy loop."""
    import csv
    import subprocess

    from conftest import ROOT

    limits = {"limit_current": True, "iq_max": 1500.0}
    aw = {"limit_output": True, "u_min": -1500.0, "u_max": 1500.0}
    out = tmp_path / "drive.csv"
    command = [str(fopid_sim), "sim", str(ROOT / "systems" / "pmsm_drive_loop.ssd"), "--stop", "0.5",
               "--step", "1e-4", "--set", "controller.reference=1000", "--out", str(out)]
    for key, value in limits.items():
        command += ["--set", f"drive.{key}={str(value).lower()}"]
    for key, value in aw.items():
        command += ["--set", f"controller.{key}={str(value).lower()}"]
    run = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    with open(out, newline="") as handle:
        rows = list(csv.reader(handle))
    rust = dict(zip(rows[0], np.array(rows[1:], dtype=float).T))
    c = ref.CONTROLLERS["C1"]
    driver = fmpy_loop.LoopDriver(controller_fmu, drive_fmu)
    try:
        result = driver.run({**fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu), **aw}, stop=0.5,
                            step=1e-4, reference=1000.0, plant_parameters=limits)
    finally:
        driver.close()
    assert len(rust["drive.speed"]) == len(result.speed)
    assert np.max(np.abs(rust["drive.speed"] - result.speed)) <= 1e-9 * 1000.0
    assert np.max(np.abs(rust["controller.u"])) <= 1500.0
