"""Each FMU on its own: FMPy's validator, fmu-manipulation-toolbox's checker, FMPy's simulate_fmu
against closed forms, and a wrong GUID failing cleanly."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

import reference as ref
from conftest import assert_fmutool_check_passes, simulate_cs as _simulate



@pytest.fixture(params=["controller", "plant"])
def any_fmu(request):
    return request.getfixturevalue(f"{request.param}_fmu")


def test_fmpy_validator_reports_no_problem(any_fmu):
    problems = validate_fmu(str(any_fmu))
    assert problems == [], "\n".join(problems)


def test_fmu_manipulation_toolbox_check_reports_no_error(any_fmu):
    assert_fmutool_check_passes(any_fmu, "2")


def test_interface_matches_the_contract(controller_fmu, plant_fmu):
    # The names, causalities and units the masters and this suite are written against.
    controller = {v.name: v for v in read_model_description(str(controller_fmu)).modelVariables}
    plant = {v.name: v for v in read_model_description(str(plant_fmu)).modelVariables}
    for name, causality, unit in [
        ("reference", "input", "rpm"),
        ("measurement", "input", "rpm"),
        ("u", "output", "A"),
        ("sample_period", "parameter", "s"),
    ]:
        assert (controller[name].causality, controller[name].unit) == (causality, unit), name
    assert [controller[n].valueReference for n in ("reference", "measurement", "u")] == [0, 1, 2]
    for name, causality, unit in [
        ("iq_ref", "input", "A"),
        ("load_torque", "input", "N.m"),
        ("speed", "output", "rpm"),
    ]:
        assert (plant[name].causality, plant[name].unit) == (causality, unit), name
    assert float(controller["Kp"].start) == 8.032
    assert float(plant["K"].start) == ref.PLANT_K


def test_plant_constant_current_matches_partial_fractions(plant_fmu):
    current = 2.5
    result = _simulate(plant_fmu, {"iq_ref": current}, stop=0.5, step=1e-3)
    exact = ref.plant_step_analytic(result["time"], current)
    # ZOH + matrix exponential is exact for a constant input: only rounding separates them.
    assert np.max(np.abs(result["speed"] - exact)) < 1e-9 * np.max(np.abs(exact))


def test_plant_load_torque_acts_as_current_over_torque_constant(plant_fmu):
    torque, torque_constant, initial = 3.0, 1.5, 250.0
    result = _simulate(
        plant_fmu,
        {"load_torque": torque, "torque_constant": torque_constant, "initial_speed": initial},
        stop=0.3,
        step=1e-3,
    )
    exact = initial + ref.plant_step_analytic(result["time"], -torque / torque_constant)
    assert result["speed"][0] == pytest.approx(initial, rel=1e-12)
    assert np.max(np.abs(result["speed"] - exact)) < 1e-9 * np.max(np.abs(exact))


def test_plant_uses_its_parameters(plant_fmu):
    other = ref.Plant(k=30000.0, tau1=90.0, tau2=6000.0)
    result = _simulate(
        plant_fmu, {"iq_ref": 1.0, "K": other.k, "tau1": other.tau1, "tau2": other.tau2}, 0.2, 1e-3
    )
    exact = ref.plant_step_analytic(result["time"], 1.0, other)
    assert np.max(np.abs(result["speed"] - exact)) < 1e-9 * np.max(np.abs(exact))


def _controller_run(controller_fmu, start_values, stop=1.0, step=1e-4):
    result = _simulate(controller_fmu, start_values, stop, step)
    return result["time"], result["u"]


def test_controller_output_depends_only_on_the_error(controller_fmu):
    _, u1 = _controller_run(controller_fmu, {"reference": 1.0, "measurement": 0.0}, 0.2)
    _, u_shift = _controller_run(controller_fmu, {"reference": 3.0, "measurement": 2.0}, 0.2)
    _, u2 = _controller_run(controller_fmu, {"reference": 2.0, "measurement": 0.0}, 0.2)
    np.testing.assert_array_equal(u_shift, u1)  # 3 − 2 == 1 exactly in binary
    # A linear filter: doubling the error doubles u (to rounding).
    assert np.max(np.abs(u2 - 2.0 * u1)) <= 1e-12 * np.max(np.abs(u2))


def test_controller_proportional_only_is_exact(controller_fmu):
    _, u = _controller_run(
        controller_fmu, {"reference": 1.5, "measurement": 0.25, "Ki": 0.0, "Kd": 0.0}, 0.05
    )
    np.testing.assert_allclose(u, 8.032 * 1.25, rtol=1e-15, atol=0)


def test_controller_output_limits_clamp(controller_fmu):
    _, u = _controller_run(
        controller_fmu,
        {"reference": 1.0, "measurement": 0.0, "limit_output": True, "u_min": -5.0, "u_max": 9.0},
        0.5,
    )
    assert np.max(u) == 9.0 and np.min(u) >= -5.0


def test_controller_constant_error_follows_the_continuous_law(controller_fmu):
    """u(t) for e ≡ 1 against Kp (1 + Ki t^λ/Γ(λ+1) + Kd t^(−μ)/Γ(1−μ)), for C1 (the defaults).

    The discrete controller is not the continuous law: it approximates s^r by Oustaloup's filter
    on [ωb, ωh] (the FMU's own band and order) and samples every Ts. The allowed deviation is that
    approximation's own error, computed independently here:
      * the filter's error: |u_ou(t) − u(t)|, u_ou the exact step response of the continuous
        Oustaloup filters (GUIDE formula, residues of real simple poles);
      * sampling: one sample of timing ambiguity in the integral, Ts·|du/dt|.
    """
    description = read_model_description(str(controller_fmu))
    start = {v.name: v.start for v in description.modelVariables}
    ts = float(start["sample_period"])
    t, u = _controller_run(controller_fmu, {"reference": 1.0, "measurement": 0.0})
    window = (t >= 0.01 - 1e-12) & (t <= 1.0 + 1e-12)
    c1 = ref.CONTROLLERS["C1"]
    exact = ref.controller_open_loop(c1, t[window])
    oustaloup = ref.oustaloup_controller_step(
        c1,
        t[window],
        float(start["oustaloup_wb"]),
        float(start["oustaloup_wh"]),
        int(start["oustaloup_order"]),
    )
    slope = c1.kp * c1.ki * t[window] ** (c1.lam - 1.0) / math.gamma(c1.lam)
    allowed = np.abs(oustaloup - exact) + ts * slope
    deviation = np.abs(u[window] - exact)
    worst = np.argmax(deviation / allowed)
    assert np.all(deviation <= allowed), (
        f"at t = {t[window][worst]:.4f}: |u − exact| = {deviation[worst]:.3e} > {allowed[worst]:.3e}"
    )


def test_wrong_guid_makes_instantiate_fail_cleanly(controller_fmu):
    import fmpy_loop
    from fmpy import extract

    description = read_model_description(str(controller_fmu))
    unzip = extract(str(controller_fmu))
    fmu = fmpy_loop.Fmu(unzip, description, "wrong-guid", guid="{00000000-0000-0000-0000-000000000000}")
    with pytest.raises(Exception, match="instantiate|Failed"):
        fmu.slave.instantiate()
    # The process survived and a correct instance still works.
    good = fmpy_loop.Fmu(unzip, description, "right-guid")
    good.start({}, {"reference": 1.0, "measurement": 0.0})
    assert math.isfinite(good.get("u"))
    good.close()
