"""Exact continuous closed-loop responses by numerical inverse Laplace transform (NumPy only).

This is the Python suite's independent truth. The loop is the paper's (eq. 1, eq. 18):

    C(s) = Kp (1 + Ki s^-λ + Kd s^μ),      G(s) = K / (s³ + τ1 s² + τ2 s),

with s^α on the principal branch. Its Laplace transforms are exact, so inverting them numerically
gives y(t) without approximating any fractional operator:

    reference step r:        Y(s) = C G / (1 + C G) · r / s
    load torque step T_L:    Y(s) = −G / (1 + C G) · (T_L / C_m) / s   (eq. 25: the load acts as
                                                                        a current T_L/C_m
                                                                        subtracted from i_q)

Two inverse transforms are implemented so that each checks the other:

* ``talbot``: the fixed Talbot contour (Abate & Valkó 2004) with M nodes. In double precision
  M ≈ 48 is the sweet spot for these loops (lightly damped poles near the contour need many
  nodes; more nodes lose digits to the e^{rt} factor).
* ``euler``: the Euler / Abate–Whitt algorithm on a Bromwich line, Euler summation of 2M+1 terms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: The paper's plant, eq. 29.
PLANT_K = 47979.257
PLANT_TAU1 = 127.38
PLANT_TAU2 = 9995.678


@dataclass(frozen=True)
class Fopid:
    """Gains and orders of C(s) = Kp (1 + Ki s^-λ + Kd s^μ)."""

    kp: float
    ki: float
    lam: float
    kd: float
    mu: float

    def __call__(self, s: np.ndarray) -> np.ndarray:
        # NumPy's complex power uses the principal branch (arg in (−π, π]).
        return self.kp * (1.0 + self.ki * s ** (-self.lam) + self.kd * s**self.mu)


@dataclass(frozen=True)
class Plant:
    """G(s) = K / (s³ + τ1 s² + τ2 s)."""

    k: float = PLANT_K
    tau1: float = PLANT_TAU1
    tau2: float = PLANT_TAU2

    def __call__(self, s: np.ndarray) -> np.ndarray:
        return self.k / (s * (s * s + self.tau1 * s + self.tau2))


#: The paper's controllers (GUIDE.md table; Kp, Ki, λ, Kd, μ).
CONTROLLERS = {
    "C1": Fopid(8.032, 13.207, 0.983, 0.0076, 0.983),
    "C3": Fopid(8.896, 29.815, 1.299, 0.0685, 0.403),
    "C4": Fopid(10.451, 21.017, 0.991, 0.0094, 0.991),
    "C5": Fopid(7.532, 49.843, 1.27, 0.0604, 0.556),
    "C6": Fopid(8.362, 13.628, 0.986, 0.008, 0.986),
}


def talbot(transform, times, nodes: int = 48) -> np.ndarray:
    """f(t) from F(s) on the fixed Talbot contour s(θ) = r θ (cot θ + i), r = 2M/(5t).

    ``transform`` maps a complex array to a complex array and must satisfy F(s̄) = F(s)̄ (real f),
    which lets the sum run over the upper half of the contour only.
    """
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if np.any(t <= 0.0):
        raise ValueError("talbot: every time must be > 0 (the contour scales with 1/t)")
    m = int(nodes)
    theta = np.arange(1, m) * math.pi / m
    cot = 1.0 / np.tan(theta)
    sigma = theta + (theta * cot - 1.0) * cot  # dθ-derivative factor: s'(θ) = i r (1 + i σ)
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        r = 2.0 * m / (5.0 * ti)
        s = r * theta * (cot + 1j)
        head = 0.5 * np.exp(r * ti) * transform(np.array([r + 0j]))[0].real
        body = np.sum((np.exp(ti * s) * transform(s) * (1.0 + 1j * sigma)).real)
        out[i] = r / m * (head + body)
    return out


def euler(transform, times, terms: int = 16) -> np.ndarray:
    """f(t) from F(s) by the Euler (Abate–Whitt) algorithm with 2M+1 terms, M = ``terms``."""
    t = np.atleast_1d(np.asarray(times, dtype=float))
    if np.any(t <= 0.0):
        raise ValueError("euler: every time must be > 0")
    m = int(terms)
    xi = np.zeros(2 * m + 1)
    xi[0] = 0.5
    xi[1 : m + 1] = 1.0
    xi[2 * m] = 2.0**-m
    for k in range(1, m):
        xi[2 * m - k] = xi[2 * m - k + 1] + 2.0**-m * math.comb(m, k)
    eta = (-1.0) ** np.arange(2 * m + 1) * xi
    beta = m * math.log(10.0) / 3.0 + 1j * math.pi * np.arange(2 * m + 1)
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        out[i] = 10.0 ** (m / 3.0) / ti * np.sum(eta * transform(beta / ti).real)
    return out


def step_transform(controller: Fopid, plant: Plant = Plant(), size: float = 1.0):
    """Y(s) of the speed for a reference step of ``size`` rpm."""

    def transform(s):
        loop = controller(s) * plant(s)
        return loop / (1.0 + loop) * size / s

    return transform


def delayed_step_transform(
    controller: Fopid, feedback_delay: float, plant: Plant = Plant(), size: float = 1.0
):
    """Y(s) of the speed for a reference step of ``size`` rpm when the measurement reaches the
    controller ``feedback_delay`` seconds late: Y = C G / (1 + C G e^{−sT}) · r / s.

    Written as C G e^{sT} / (e^{sT} + C G) so that the far left of Talbot's contour (Re s → −∞,
    where e^{−sT} overflows) gives e^{sT} → 0 instead of inf/inf."""
    if not feedback_delay >= 0.0:
        raise ValueError(f"feedback_delay must be >= 0 s, got {feedback_delay}")

    def transform(s):
        loop = controller(s) * plant(s)
        advance = np.exp(s * feedback_delay)
        return loop * advance / (advance + loop) * size / s

    return transform


def delayed_step_response(
    controller: Fopid,
    times,
    feedback_delay: float,
    reference_delay: float,
    size: float = 1.0,
    plant: Plant = Plant(),
    method: str = "talbot",
):
    """Speed at ``times`` for a reference step of ``size`` rpm that reaches the controller at
    t = ``reference_delay`` in a loop whose measurement is ``feedback_delay`` late (exact
    continuous loop with pure delays; y = 0 before the step arrives)."""
    if not reference_delay >= 0.0:
        raise ValueError(f"reference_delay must be >= 0 s, got {reference_delay}")
    inverse, nodes = {"talbot": (talbot, 48), "euler": (euler, 16)}[method]
    shifted = np.atleast_1d(np.asarray(times, dtype=float)) - reference_delay
    transform = delayed_step_transform(controller, feedback_delay, plant, size)
    return _with_origin(inverse, transform, shifted, nodes)


def load_transform(
    controller: Fopid, plant: Plant = Plant(), torque: float = 1.0, torque_constant: float = 1.0
):
    """Y(s) of the speed for a load torque step T_L = ``torque`` N·m (zero reference)."""

    def transform(s):
        g = plant(s)
        return -g / (1.0 + controller(s) * g) * (torque / torque_constant) / s

    return transform


def step_response(controller: Fopid, times, size: float = 1.0, plant: Plant = Plant(), nodes=48):
    """Speed (rpm) at ``times`` (s) after a reference step of ``size`` rpm at t = 0; y(0) = 0."""
    return _with_origin(talbot, step_transform(controller, plant, size), times, nodes)


def load_response(
    controller: Fopid,
    times,
    torque: float = 1.0,
    torque_constant: float = 1.0,
    plant: Plant = Plant(),
    nodes=48,
):
    """Speed (rpm) at ``times`` after a load torque step at t = 0 (zero reference); y(0) = 0."""
    transform = load_transform(controller, plant, torque, torque_constant)
    return _with_origin(talbot, transform, times, nodes)


def _with_origin(method, transform, times, nodes):
    # The plant is strictly proper of relative degree ≥ 2 in every case here, so y(0) = 0 exactly.
    t = np.atleast_1d(np.asarray(times, dtype=float))
    y = np.zeros_like(t)
    positive = t > 0.0
    y[positive] = method(transform, t[positive], nodes)
    return y


def plant_step_analytic(times, current: float, plant: Plant = Plant()) -> np.ndarray:
    """Exact speed of the plant alone, at rest at t = 0, for a constant i_q = ``current``.

    Y(s) = K I / (s² q(s)), q(s) = s² + τ1 s + τ2, by partial fractions: the double pole at 0 gives
    A + B t with B = K I / τ2 and A = −K I τ1 / τ2², each root p of q gives K I e^{pt} / (p² q'(p)).
    """
    t = np.asarray(times, dtype=float)
    ki = plant.k * current
    y = -ki * plant.tau1 / plant.tau2**2 + ki / plant.tau2 * t
    for p in np.roots([1.0, plant.tau1, plant.tau2]):
        y = y + (ki / (p * p * (2.0 * p + plant.tau1)) * np.exp(p * t)).real
    return y


def controller_open_loop(controller: Fopid, times, error: float = 1.0) -> np.ndarray:
    """Exact continuous output of C(s) for a constant error step e(t) = ``error`` for t > 0.

    u(t) = Kp e (1 + Ki t^λ / Γ(λ+1) + Kd t^(−μ) / Γ(1−μ)), from L{t^a} = Γ(a+1) / s^(a+1):
    Ki s^(−λ)/s ↔ t^λ/Γ(λ+1) and Kd s^μ/s = Kd s^(−(1−μ)) ↔ t^(−μ)/Γ(1−μ) (0 < μ < 1).
    """
    t = np.asarray(times, dtype=float)
    c = controller
    if not 0.0 < c.mu < 1.0:
        raise ValueError("controller_open_loop: the closed form needs 0 < μ < 1")
    return (
        c.kp
        * error
        * (
            1.0
            + c.ki * t**c.lam / math.gamma(c.lam + 1.0)
            + c.kd * t ** (-c.mu) / math.gamma(1.0 - c.mu)
        )
    )


def integer_pid_step_analytic(kp, ki, kd, times, plant: Plant = Plant()) -> np.ndarray:
    """Exact unit step response of the integer PID loop C = Kp (1 + Ki/s + Kd s), by residues.

    With G = K/(s p(s)), p = s² + τ1 s + τ2:  C G/(1 + C G)/s = N(s) / (s D(s)),
    N = K Kp (Kd s² + s + Ki), D = s² p(s) + N(s). All poles are simple for the gains used here.
    """
    t = np.asarray(times, dtype=float)
    num = plant.k * kp * np.array([kd, 1.0, ki])
    den = np.polyadd(np.array([1.0, plant.tau1, plant.tau2, 0.0, 0.0]), num)
    full_den = np.polymul(den, [1.0, 0.0])
    dden = np.polyder(full_den)
    y = np.zeros_like(t, dtype=complex)
    for p in np.roots(full_den):
        y = y + np.polyval(num, p) / np.polyval(dden, p) * np.exp(p * t)
    return y.real


def load_metrics(t, y, t_load: float, nominal: float, band_pct: float):
    """Speed drop (% of ``nominal``) and recovery time (s) of a load-disturbance response.

    The definition of the core crate's ``fopid::metrics::load_metrics`` (see its rustdoc), written
    again here: only samples with t ≥ t_load count, the signal is linear between samples;
    * drop = (nominal − min y) / |nominal| · 100, 0 if y never falls below nominal;
    * recovery = (last time |y − nominal| > band_pct/100 · |nominal|, interpolated linearly to where
      the signal enters the band for good) − t_load; (first sample ≥ t_load) − t_load if it never
      leaves the band; infinity if it is still outside at the last sample.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    after = t >= t_load
    t, y = t[after], y[after]
    if len(t) < 2 or nominal == 0.0 or not band_pct > 0.0:
        raise ValueError("load_metrics: need ≥ 2 samples from t_load on, nominal ≠ 0, band > 0")
    drop = max(0.0, (nominal - float(np.min(y))) / abs(nominal) * 100.0)
    band = band_pct / 100.0 * abs(nominal)
    e = y - nominal
    outside = np.nonzero(np.abs(e) > band)[0]
    if len(outside) == 0:
        return drop, float(t[0] - t_load)
    i = int(outside[-1])
    if i + 1 == len(t):
        return drop, math.inf
    sign = math.copysign(1.0, e[i])
    g0, g1 = sign * e[i] - band, sign * e[i + 1] - band
    crossing = t[i] if g0 == g1 else t[i] + (t[i + 1] - t[i]) * g0 / (g0 - g1)
    return drop, float(crossing - t_load)


def oustaloup(alpha: float, wb: float, wh: float, order: int):
    """Oustaloup's continuous approximation of s^α (−1 < α < 1) on [ωb, ωh], 2N+1 pairs:

    O(s) = ωh^α Π_k (s + ω'_k)/(s + ω_k), k = −N…N,
    ω'_k = ωb (ωh/ωb)^((k+N+(1−α)/2)/(2N+1)),  ω_k = ωb (ωh/ωb)^((k+N+(1+α)/2)/(2N+1)).
    Returned as a function of complex s (evaluated as a product, never expanded).
    """
    n = int(order)
    k = np.arange(-n, n + 1)
    ratio = wh / wb
    zeros = wb * ratio ** ((k + n + (1.0 - alpha) / 2.0) / (2 * n + 1))
    poles = wb * ratio ** ((k + n + (1.0 + alpha) / 2.0) / (2 * n + 1))
    gain = wh**alpha

    def filt(s):
        s = np.asarray(s, dtype=complex)
        out = np.full(s.shape, gain, dtype=complex)
        for z, p in zip(zeros, poles):
            out *= (s + z) / (s + p)
        return out

    return filt


def oustaloup_controller_step(controller: Fopid, times, wb, wh, order, error: float = 1.0):
    """Exact output, for a constant error, of C with every fractional part replaced by Oustaloup.

    The split follows the GUIDE: s^−λ = s^−⌈λ⌉ · s^(⌈λ⌉−λ) keeps true integral action, s^μ =
    s^⌊μ⌋ · s^(μ−⌊μ⌋); each fractional factor (in [0, 1)) is Oustaloup's filter on [ωb, ωh].
    The rational transform is inverted by Talbot (accurate to ~1e-9 for such functions).
    """
    c = controller
    int_i = math.ceil(c.lam)
    frac_i = oustaloup(int_i - c.lam, wb, wh, order)
    int_d = math.floor(c.mu)
    frac_d = oustaloup(c.mu - int_d, wb, wh, order)

    def transform(s):
        integral = c.ki * s ** (-float(int_i)) * frac_i(s)
        derivative = c.kd * s ** float(int_d) * frac_d(s)
        return c.kp * error * (1.0 + integral + derivative) / s

    return talbot(transform, times)
