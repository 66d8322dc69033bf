"""The two FMUs in closed loop, stepped by the FMPy driver, against the exact continuous reference.

Scenario (issues 3 and 4): plant and controller at rest, unit reference step at t = 0,
h = Ts = 1e-4 s, Gauss–Seidel with the plant first, 1 s. Requirement: |y_FMU − y_exact| within
0.5 % of the step at every communication point.
"""

from __future__ import annotations

import numpy as np
import pytest

import fmpy_loop
import reference as ref

STEP_TOLERANCE = 0.005  # 0.5 % of the step, from the issue

#: Load-disturbance scenario: 1000 rpm reference, a load torque of 160 N·m (C_m = 1 N·m/A, so an
#: equivalent 160 A subtracted from i_q) applied at t = 0.6 s, once C1's and C4's speed is within
#: 0.02 % of the reference; recovery band ±0.5 % of the pre-load speed. That load gives speed drops
#: of 1.3–1.7 %, the size of the paper's Table 2 drops (the paper does not state its load).
LOAD_REFERENCE = 1000.0
LOAD_TORQUE = 160.0
LOAD_TIME = 0.6
LOAD_STOP = 1.0
RECOVERY_BAND_PCT = 0.5


def _parameters(name):
    c = ref.CONTROLLERS[name]
    return fmpy_loop.gains(c.kp, c.ki, c.lam, c.kd, c.mu)


def assert_loop_follows_the_exact_reference(loops, name, label="FMI 2.0"):
    """A unit step through the driver `loops` (either version's FMUs) against the exact
    closed-loop response of controller `name`."""
    result = loops.run(_parameters(name), stop=1.0, step=1e-4, reference=1.0)
    exact = ref.step_response(ref.CONTROLLERS[name], result.time)
    error = np.abs(result.speed - exact)
    worst = int(np.argmax(error))
    print(f"{name} ({label}): max |y − y_exact| = {error[worst]:.3e} of the step at t = {result.time[worst]:.4f}")
    assert error[worst] <= STEP_TOLERANCE, (
        f"{name}: |y − exact| = {error[worst]:.4e} at t = {result.time[worst]:.4f} s"
    )
    # The loop really ran: it rose to and settled at the reference.
    assert abs(result.speed[-1] - 1.0) < 0.01


@pytest.mark.parametrize("name", ["C1", "C3", "C4", "C5", "C6"])
def test_fmpy_closed_loop_follows_the_exact_reference(loops, name):
    assert_loop_follows_the_exact_reference(loops, name)


def _load_scenario_exact(name, time):
    controller = ref.CONTROLLERS[name]
    y = ref.step_response(controller, time, size=LOAD_REFERENCE)
    after = time > LOAD_TIME
    y[after] += ref.load_response(controller, time[after] - LOAD_TIME, torque=LOAD_TORQUE)
    return y


@pytest.mark.parametrize("name", ["C1", "C4"])
def test_load_disturbance_drop_and_recovery_match_the_exact_reference(loops, name):
    result = loops.run(
        _parameters(name),
        stop=LOAD_STOP,
        step=1e-4,
        reference=LOAD_REFERENCE,
        load_torque=LOAD_TORQUE,
        load_time=LOAD_TIME,
    )
    exact = _load_scenario_exact(name, result.time)
    # Nominal = the speed held just before the load (the same instant for both).
    index = int(round(LOAD_TIME / 1e-4))
    drop, recovery = ref.load_metrics(
        result.time, result.speed, LOAD_TIME, result.speed[index], RECOVERY_BAND_PCT
    )
    drop_exact, recovery_exact = ref.load_metrics(
        result.time, exact, LOAD_TIME, exact[index], RECOVERY_BAND_PCT
    )
    print(f"{name}: drop {drop:.4f} % (exact {drop_exact:.4f} %), "
          f"recovery {recovery:.4f} s (exact {recovery_exact:.4f} s)")
    assert 0.5 < drop_exact < 5.0 and recovery_exact > 0.005  # the scenario is meaningful
    assert drop == pytest.approx(drop_exact, rel=0.02)
    assert recovery == pytest.approx(recovery_exact, rel=0.02)
