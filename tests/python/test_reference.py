"""The NumPy exact reference against closed forms, and its two inverse transforms against each other.

The closed-loop FMU checks allow 0.5 % of the step; the reference must be far better than that,
so these tests require 1e-5 of the step (the GUIDE measured ~4e-6 for Talbot-48 on C3, the worst
controller, whose lightly damped poles sit near the contour).
"""

import math

import numpy as np
import pytest

import reference as ref

TIMES = np.linspace(0.002, 1.0, 250)


def test_integer_pid_loop_matches_residues_for_both_methods():
    # λ = μ = 1 makes the loop rational, so numpy's roots give the exact response.
    pid = ref.Fopid(kp=8.0, ki=13.0, lam=1.0, kd=0.0076, mu=1.0)
    exact = ref.integer_pid_step_analytic(8.0, 13.0, 0.0076, TIMES)
    transform = ref.step_transform(pid)
    assert np.max(np.abs(ref.talbot(transform, TIMES) - exact)) < 1e-6
    assert np.max(np.abs(ref.euler(transform, TIMES) - exact)) < 1e-6
    # The loop is stable with zero steady-state error (integral action): y → 1.
    assert exact[-1] == pytest.approx(1.0, abs=1e-3)


def test_plant_alone_matches_partial_fractions():
    current = 2.5
    exact = ref.plant_step_analytic(TIMES, current)
    numeric = ref.talbot(lambda s: ref.Plant()(s) * current / s, TIMES)
    assert np.max(np.abs(numeric - exact)) < 1e-6 * np.max(np.abs(exact))
    # Rest at t = 0 and slope K I / τ2 at large t (the mechanical integrator).
    assert ref.plant_step_analytic([0.0], current)[0] == pytest.approx(0.0, abs=1e-9)
    slope = np.gradient(exact, TIMES)[-1]
    assert slope == pytest.approx(ref.PLANT_K * current / ref.PLANT_TAU2, rel=1e-4)


@pytest.mark.parametrize("name", sorted(ref.CONTROLLERS))
def test_talbot_and_euler_agree_on_the_papers_controllers(name):
    controller = ref.CONTROLLERS[name]
    for transform in (ref.step_transform(controller), ref.load_transform(controller)):
        a = ref.talbot(transform, TIMES, nodes=48)
        b = ref.euler(transform, TIMES, terms=18)
        scale = max(1.0, np.max(np.abs(a)))
        assert np.max(np.abs(a - b)) < 1e-5 * scale, name


@pytest.mark.parametrize("name", sorted(ref.CONTROLLERS))
def test_fopid_loops_settle_at_the_reference_and_reject_the_load(name):
    controller = ref.CONTROLLERS[name]
    y = ref.step_response(controller, [3.0])
    assert y[0] == pytest.approx(1.0, abs=1e-3)
    # Integral action (λ > 0) drives a constant load's effect back to zero.
    assert abs(ref.load_response(controller, [3.0])[0]) < 1e-3


def test_controller_open_loop_is_the_transform_of_c_over_s():
    c = ref.CONTROLLERS["C5"]
    t = np.array([0.01, 0.1, 0.5, 1.0])
    numeric = ref.talbot(lambda s: c(s) / s, t)
    assert np.allclose(ref.controller_open_loop(c, t), numeric, rtol=1e-6)
    # The proportional part alone at the Laplace level, as a sanity check of the Γ factors.
    assert ref.controller_open_loop(ref.Fopid(2.0, 0.0, 1.0, 0.0, 0.5), [0.3])[0] == 2.0
    assert math.isclose(
        ref.controller_open_loop(ref.Fopid(1.0, 1.0, 1.0, 0.0, 0.5), [0.3])[0], 1.3, rel_tol=1e-12
    )


def test_load_metrics_definition_on_a_hand_made_response():
    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    y = np.array([100.0, 100.0, 97.0, 99.0, 99.8, 100.1])
    drop, recovery = ref.load_metrics(t, y, t_load=0.1, nominal=100.0, band_pct=0.5)
    assert drop == pytest.approx(3.0)
    # Last sample outside ±0.5 is t = 0.3 (e = −1); linear to t = 0.4 (e = −0.2), it reaches the
    # band edge e = −0.5 at 0.3 + 0.1 · 0.5/0.8 = 0.3625 s; minus t_load = 0.1.
    assert recovery == pytest.approx(0.2625)
    assert ref.load_metrics(t, y, 0.1, 100.0, 5.0) == (3.0, 0.0)  # never leaves a ±5 band
    assert ref.load_metrics(t[:3], y[:3], 0.1, 100.0, 0.5)[1] == math.inf  # not recovered


def test_reference_rejects_non_positive_times():
    with pytest.raises(ValueError, match="time"):
        ref.talbot(ref.step_transform(ref.CONTROLLERS["C1"]), [0.0])
