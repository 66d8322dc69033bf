"""The controller FMU's new approximations (issue 14): approximation = 3 (IRID, `irid_order`) and
4 (refined Oustaloup, `refined_b`, `refined_d` on the Oustaloup band) in closed loop through the
Rust master (`fopid sim systems/pmsm_speed_loop.ssd --set controller.approximation=N`) and the
FMPy driver, for the paper's C1, C3, C5, against the NumPy exact reference (inverse Laplace, no
approximation of s^r); and the FMU's interface and documentation for them."""

from __future__ import annotations

import csv
import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

import fmpy_loop
import reference as ref

# The requirement for both approximations, relative to the unit step.
WITHIN = 0.01


def _gains(name):
    c = ref.CONTROLLERS[name]
    return fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu)


def _read_csv(path: Path) -> dict[str, np.ndarray]:
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    body = np.array(rows[1:], dtype=float)
    return {name: body[:, i] for i, name in enumerate(rows[0])}


@pytest.mark.parametrize("approximation", [3, 4])
@pytest.mark.parametrize("name", ["C1", "C3", "C5"])
def test_fopid_sim_with_new_approximation_follows_the_exact_step(fopid_sim, system_ssd, tmp_path, name, approximation):
    out = tmp_path / f"{name}_{approximation}.csv"
    command = [str(fopid_sim), "sim", str(system_ssd), "--stop", "1", "--step", "1e-4"]
    command += ["--set", "controller.reference=1", "--set", f"controller.approximation={approximation}"]
    for key, value in _gains(name).items():
        command += ["--set", f"controller.{key}={value!r}"]
    command += ["--out", str(out)]
    run = subprocess.run(command, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    columns = _read_csv(out)
    t, y = columns["time"], columns["plant.speed"]
    assert abs(t[-1] - 1.0) < 1e-9
    pick = np.arange(10, len(t), 10)
    exact = ref.step_response(ref.CONTROLLERS[name], t[pick])
    deviation = float(np.max(np.abs(y[pick] - exact)))
    print(f"{name}, approximation {approximation}: max |y - exact| = {100 * deviation:.3f} % of the step")
    assert deviation < WITHIN, f"{name} approximation {approximation}: {100 * deviation:.3f} %"


@pytest.mark.parametrize("approximation, settings", [(3, {"irid_order": 5}), (4, {"refined_b": 10.0, "refined_d": 9.0})])
def test_fmpy_driver_runs_the_new_approximations(loops, approximation, settings):
    # FMPy sets the Integer and Real parameters itself; C5 with each approximation stays within
    # the same bound of the exact step.
    parameters = _gains("C5") | {"approximation": approximation} | settings
    run = loops.run(parameters, stop=0.3, step=1e-4, reference=1.0)
    pick = np.arange(10, len(run.time), 10)
    exact = ref.step_response(ref.CONTROLLERS["C5"], run.time[pick])
    assert np.max(np.abs(run.speed[pick] - exact)) < WITHIN


def test_interface_declares_the_new_parameters_and_documents_them(controller_fmu):
    md = read_model_description(str(controller_fmu))
    variables = {v.name: v for v in md.modelVariables}
    approximation = variables["approximation"]
    assert (approximation.type, approximation.min, approximation.max) == ("Integer", "1", "4")
    for name, kind, start in [("irid_order", "Integer", "5"), ("refined_b", "Real", "10.0"), ("refined_d", "Real", "9.0")]:
        v = variables[name]
        assert (v.type, v.causality, v.variability) == (kind, "parameter", "fixed"), name
        assert float(v.start) == float(start), name
    with zipfile.ZipFile(controller_fmu) as archive:
        page = archive.read("documentation/index.html").decode()
    for needle in ["irid_order", "refined_b", "refined_d", "impulse response invariant", "refined Oustaloup", "4:"]:
        assert needle in page, needle
