"""The drive's Python references checked against each other and against the paper (no FMU needed)."""

from __future__ import annotations

import numpy as np
import pytest

import drive_reference as dr
import reference as ref


def test_default_motor_reduces_to_eq29():
    k, tau1, tau2 = dr.reduce(dr.DEFAULT_MOTOR)
    assert k == pytest.approx(ref.PLANT_K, rel=1e-9)
    assert tau1 == pytest.approx(ref.PLANT_TAU1, rel=1e-9)
    assert tau2 == pytest.approx(ref.PLANT_TAU2, rel=1e-9)
    # Physically plausible: a slow current loop (eq. 29's τ2) and a heavy rotor, as documented.
    m = dr.DEFAULT_MOTOR
    assert 3.9e-3 < m.l < 4.0e-3 and 77.0 < m.gd2 < 77.2 and 3.8e-3 < m.ks < 3.9e-3


def test_rk_reference_without_limits_equals_the_exact_linear_drive():
    h, n = 1e-3, 40
    iq = np.full(n, 200.0)
    load = np.where(np.arange(n) >= 20, 80.0, 0.0)
    speed, current = dr.exact_linear(dr.DEFAULT_MOTOR, iq, load, h)
    rk = dr.RkDrive()
    got = []
    for r, tl in zip(iq, load):
        rk.advance(r, tl, h, substeps=200)
        got.append(rk.speed)
    assert np.max(np.abs(np.array(got) - speed)) < 1e-9 * np.max(np.abs(speed))
    assert rk.events == 0


def test_exact_linear_drive_reduces_to_the_plant_for_a_current_step():
    # n/i_r = G(s): the plant's closed-form step (reference.plant_step_analytic) is the truth.
    h, n = 2e-3, 100
    speed, _ = dr.exact_linear(dr.DEFAULT_MOTOR, np.full(n, 50.0), np.zeros(n), h)
    t = h * np.arange(1, n + 1)
    analytic = ref.plant_step_analytic(t, 50.0)
    assert np.max(np.abs(speed - analytic)) < 1e-9 * np.max(np.abs(analytic))


@pytest.mark.parametrize("lag", [None, 5e-3])
def test_rk_reference_with_limits_converges_across_switches(lag):
    # Halving the RK step changes the result at round-off level only: the events are located,
    # not stepped over (an unlocated switch would leave an O(dt) error).
    limits = dr.Limits(iq_max=800.0, uq_max=250.0)
    coarse, fine = dr.RkDrive(limits=limits, lag=lag), dr.RkDrive(limits=limits, lag=lag)
    for k in range(12):
        iq = 900.0 if (k // 3) % 2 == 0 else -700.0
        coarse.advance(iq, 0.0, 1e-2, substeps=250)
        fine.advance(iq, 0.0, 1e-2, substeps=500)
    assert coarse.events >= 4 and coarse.events == fine.events
    assert abs(coarse.speed - fine.speed) < 1e-9 * max(1.0, abs(fine.speed))
    assert abs(coarse.iq - fine.iq) < 1e-9 * 800.0
    assert abs(fine.uq) <= 250.0
