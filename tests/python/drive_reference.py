"""Independent references for the physical PMSM drive (paper eqs. 24–27), in Python/NumPy/SciPy.

Written from the equations, not from the Rust code:

    L di/dt  = u − R i − C_e n                 (eq. 24)
    J' dn/dt = C_m i − T_L,  J' = GD²/375      (eq. 25)
    u = K_s/(T_s s) (i_r − i)                  (eq. 27: PI zero cancels the inverter lag)

or, with an explicit inverter lag T_p: v = K_s (e + x_I), T_s dx_I/dt = e, T_p du/dt = v − u.
Limits: i_r = clip(iq_ref, ±iq_max); |u| ≤ uq_max by clamping the state that carries u, with the
integrator stopped while the error pushes further into the limit (clamping anti-windup).

* ``RkDrive``: classical RK4 at a fine step (h/1000 by default) with every mode change located by
  bisection of the RK4 step, so it stays fourth order across the switches.
* ``exact_linear``: the limit-free drive under a zero-order hold by SciPy's matrix exponential.
* ``shaft_load_transform``: Laplace transform of the closed loop's response to a load at the
  shaft, for ``reference.talbot``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

import reference as ref


@dataclass(frozen=True)
class Motor:
    r: float
    l: float
    ce: float
    cm: float
    gd2: float
    ks: float
    ts: float

    @property
    def inertia(self) -> float:
        return self.gd2 / 375.0


def motor_for(k: float, tau1: float, tau2: float, r: float, ce: float, cm: float, ts: float) -> Motor:
    """The motor with R, C_e, C_m, T_s whose transfer function n/i_r is K/(s(s² + τ1 s + τ2)).

    From n/i_r = (K_s C_m/(J' L T_s)) / (s (s² + (R/L) s + K_s/(L T_s) + C_e C_m/(J' L))):
    L = R/τ1; with x = K_s/(L T_s): K = x C_m/J' and τ2 = x + C_e K/(x L), a quadratic in x
    (larger root)."""
    l = r / tau1
    x = 0.5 * (tau2 + math.sqrt(tau2 * tau2 - 4.0 * ce * k / l))
    j = x * cm / k
    return Motor(r=r, l=l, ce=ce, cm=cm, gd2=375.0 * j, ks=x * l * ts, ts=ts)


#: The FMU's default motor: R = 0.5 Ω, C_e = 2π/60 V/rpm, C_m = 1 N·m/A, T_s = 0.1 ms, the rest
#: such that the reduction is eq. 29.
DEFAULT_MOTOR = motor_for(ref.PLANT_K, ref.PLANT_TAU1, ref.PLANT_TAU2, 0.5, 2.0 * math.pi / 60.0, 1.0, 1e-4)


def reduce(m: Motor) -> tuple[float, float, float]:
    """(K, τ1, τ2) from the time constants T_l = L/R, T_m = GD² R/(375 C_e C_m)."""
    tl = m.l / m.r
    tm = m.gd2 * m.r / (375.0 * m.ce * m.cm)
    return m.ks / (m.ce * tm * m.ts * tl), 1.0 / tl, (m.ks / (m.r * m.ts) + 1.0 / tm) / tl


@dataclass(frozen=True)
class Limits:
    iq_max: float = math.inf
    uq_max: float = math.inf


class RkDrive:
    """RK4 reference with event location. State (i, n, x_I, u); u is used with the lag only."""

    def __init__(self, motor: Motor = DEFAULT_MOTOR, limits: Limits = Limits(), lag: float | None = None,
                 initial_speed: float = 0.0):
        self.m, self.limits, self.lag = motor, limits, lag
        u0 = motor.ce * initial_speed
        self.x = [0.0, initial_speed, u0, u0]
        self.mode = ("lin", 0.0, False)  # (kind, sign of the clamp, integrator frozen)
        self.events = 0

    # -- model ---------------------------------------------------------------------------------
    def _rhs(self, x, r, tl, mode):
        m = self.m
        kind, sign, frozen = mode
        if kind == "clamp":
            u = sign * self.limits.uq_max
        else:
            u = x[3] if self.lag is not None else x[2]
        e = r - x[0]
        di = (u - m.r * x[0] - m.ce * x[1]) / m.l
        dn = (m.cm * x[0] - tl) / m.inertia
        integrate = kind == "lin" or (self.lag is not None and not frozen)
        dxi = m.ks / m.ts * e if integrate else 0.0
        du = (m.ks * e + x[2] - x[3]) / self.lag if (self.lag is not None and kind == "lin") else 0.0
        return (di, dn, dxi, du)

    def _rk4(self, x, r, tl, mode, dt):
        k1 = self._rhs(x, r, tl, mode)
        k2 = self._rhs([a + 0.5 * dt * b for a, b in zip(x, k1)], r, tl, mode)
        k3 = self._rhs([a + 0.5 * dt * b for a, b in zip(x, k2)], r, tl, mode)
        k4 = self._rhs([a + dt * b for a, b in zip(x, k3)], r, tl, mode)
        return [a + dt / 6.0 * (p + 2.0 * q + 2.0 * s + w) for a, p, q, s, w in zip(x, k1, k2, k3, k4)]

    def _held(self):
        return 3 if self.lag is not None else 2

    def _decide(self, x, r):
        umax = self.limits.uq_max
        if math.isinf(umax):
            return ("lin", 0.0, False)
        e = r - x[0]
        held = x[self._held()]
        for sign in (1.0, -1.0):
            at_limit = sign * held >= umax * (1.0 - 1e-9)
            if self.lag is None:
                if at_limit and sign * e > 0.0:
                    return ("clamp", sign, True)
            else:
                v = self.m.ks * e + x[2]
                if at_limit and sign * v > umax:
                    return ("clamp", sign, sign * e > 0.0)
        return ("lin", 0.0, False)

    def _violated(self, x, r, mode):
        umax = self.limits.uq_max
        kind, sign, frozen = mode
        e = r - x[0]
        if kind == "lin":
            return abs(x[self._held()]) > umax
        if self.lag is None:
            return sign * e < 0.0
        v = self.m.ks * e + x[2]
        return sign * v < umax or (frozen and sign * e < 0.0) or (not frozen and sign * e > 0.0)

    def _clamp(self):
        kind, sign, _ = self.mode
        if kind == "clamp":
            self.x[self._held()] = sign * self.limits.uq_max

    # -- stepping ------------------------------------------------------------------------------
    def advance(self, iq_ref: float, load_torque: float, h: float, substeps: int = 1000):
        r = min(max(iq_ref, -self.limits.iq_max), self.limits.iq_max)
        dt = h / substeps
        self.mode = self._decide(self.x, r)
        for _ in range(substeps):
            left = dt
            while left > 0.0:
                self._clamp()
                trial = self._rk4(self.x, r, load_torque, self.mode, left)
                if not self._violated(trial, r, self.mode):
                    self.x = trial
                    break
                lo, hi = 0.0, left
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    if self._violated(self._rk4(self.x, r, load_torque, self.mode, mid), r, self.mode):
                        hi = mid
                    else:
                        lo = mid
                self.x = self._rk4(self.x, r, load_torque, self.mode, hi)
                left -= hi
                self.events += 1
                self.mode = self._decide(self.x, r)
        self._clamp()

    @property
    def speed(self):
        return self.x[1]

    @property
    def iq(self):
        return self.x[0]

    @property
    def uq(self):
        return self.x[3] if self.lag is not None else self.x[2]


def exact_linear(motor: Motor, iq_ref, load_torque, h: float, initial_speed: float = 0.0):
    """Speeds after each step of the limit-free drive (eq. 27 form) for held inputs.

    ``iq_ref`` and ``load_torque`` are arrays of per-step values; returns (speed, iq) arrays."""
    m = motor
    j = m.inertia
    ki = m.ks / m.ts
    # x = (i, n, u), inputs w = (i_r, T_L)
    a = np.array([[-m.r / m.l, -m.ce / m.l, 1.0 / m.l], [m.cm / j, 0.0, 0.0], [-ki, 0.0, 0.0]])
    b = np.array([[0.0, 0.0], [0.0, -1.0 / j], [ki, 0.0]])
    aug = np.zeros((5, 5))
    aug[:3, :3] = a * h
    aug[:3, 3:] = b * h
    e = expm(aug)
    phi, gamma = e[:3, :3], e[:3, 3:]
    x = np.array([0.0, initial_speed, m.ce * initial_speed])
    speed, current = [], []
    for r, tl in zip(iq_ref, load_torque):
        x = phi @ x + gamma @ np.array([r, tl])
        speed.append(x[1])
        current.append(x[0])
    return np.array(speed), np.array(current)


def shaft_load_transform(controller: ref.Fopid, motor: Motor = DEFAULT_MOTOR, torque: float = 1.0):
    """Y(s) of the speed in the closed loop for a load step T_L at the shaft (zero reference).

    The drive's own load response is n/T_L = −(s² + τ1 s + κ) / (J' s (s² + τ1 s + τ2)),
    κ = K_s/(L T_s); closed by C(s) around n/i_r = G(s): Y = n/T_L / (1 + C G) · T_L / s."""
    k, tau1, tau2 = reduce(motor)
    kappa = motor.ks / (motor.l * motor.ts)
    plant = ref.Plant(k, tau1, tau2)

    def transform(s):
        q = s * (s * s + tau1 * s + tau2)
        g_load = -(s * s + tau1 * s + kappa) / (motor.inertia * q)
        return g_load / (1.0 + controller(s) * plant(s)) * torque / s

    return transform

