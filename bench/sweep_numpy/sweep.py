"""A straightforward NumPy/SciPy implementation of `fopid sweep` (same method), for timing.

Per design point: the simplified FOPID is tuned from (wc, pm, a) by the phase equation solved
as a quadratic in Ki and the flat-phase equation solved in lambda with scipy.optimize.brentq
(root with lambda closest to 1); closed-loop stability by the argument principle; ITAE over
[0, 2] s of e(t) from the fixed-Talbot inverse Laplace transform of E(s) = 1/(s(1 + C G)),
vectorised over (time, node) with NumPy; optimum a by the paper's refinement (41 log-spaced a,
then 5-point grids until the spacing is <= 0.001).

Usage: sweep.py --tau1 LIST --tau2 LIST --wc LIST --pm LIST --out FILE  (LIST: comma values)
"""

import argparse
import math
import sys
import time

import numpy as np
from scipy.optimize import brentq

K = 47979.257
NODES, TIMES, HORIZON = 48, 400, 2.0


def plant_phase(t1, t2, w):
    return -math.pi / 2 - math.atan2(t1 * w, t2 - w * w)


def plant_slope(t1, t2, w):
    x = t2 - w * w
    return -t1 * (t2 + w * w) / (x * x + t1 * t1 * w * w)


def tune(t1, t2, wc, pm, a):
    theta = -math.pi + math.radians(pm) - plant_phase(t1, t2, wc)
    m_slope = plant_slope(t1, t2, wc)

    def ki(lam, sign):
        phi = math.pi / 2 * lam
        x = wc ** lam
        qa, qb, qc = a * math.sin(phi + theta), a * x * math.sin(theta), -x * x * math.sin(phi - theta)
        disc = qb * qb - 4 * qa * qc
        if disc < 0 or qa == 0:
            return None
        u = (-qb + sign * math.sqrt(disc)) / (2 * qa)
        if not (u > 0 and math.isfinite(u)):
            return None
        p = 1 + math.cos(phi) * (u / x + x / (a * u))
        q = math.sin(phi) * (x / (a * u) - u / x)
        return u if p * math.cos(theta) + q * math.sin(theta) > 0 else None

    def flat(lam, sign):
        u = ki(lam, sign)
        if u is None:
            return math.nan
        phi = math.pi / 2 * lam
        sp, cp = math.sin(phi), math.cos(phi)
        x = wc ** lam
        kd = 1 / (a * u)
        p = 1 + cp * (u / x + kd * x)
        q = sp * (kd * x - u / x)
        dx = lam * x / wc
        dp = cp * (-u / (x * x) + kd) * dx
        dq = sp * (kd + u / (x * x)) * dx
        return (p * dq - q * dp) / (p * p + q * q) + m_slope

    roots = []
    grid = np.linspace(1e-3, 2 - 1e-3, 80)
    for sign in (1.0, -1.0):
        vals = [flat(l, sign) for l in grid]
        for i in range(len(grid) - 1):
            r0, r1 = vals[i], vals[i + 1]
            if math.isfinite(r0) and math.isfinite(r1) and (r0 == 0 or r0 * r1 < 0):
                try:
                    lam = brentq(lambda l: flat(l, sign), grid[i], grid[i + 1], xtol=1e-13)
                except ValueError:
                    continue
                if abs(flat(lam, sign)) < 1e-6 * (1 + abs(r0)):
                    roots.append((lam, ki(lam, sign)))
    if not roots:
        return None
    lam, u = min(roots, key=lambda r: abs(r[0] - 1))
    phi = math.pi / 2 * lam
    x = wc ** lam
    kd = 1 / (a * u)
    p = 1 + math.cos(phi) * (u / x + kd * x)
    q = math.sin(phi) * (kd * x - u / x)
    mag_g = K / (wc * math.sqrt((t2 - wc * wc) ** 2 + (t1 * wc) ** 2))
    return 1 / (mag_g * math.hypot(p, q)), u, kd, lam


def open_loop(params, t1, t2, s):
    kp, ki, kd, lam = params
    return kp * (1 + ki * s ** (-lam) + kd * s ** lam) * K / (s * (s * s + t1 * s + t2))


def unstable(params, t1, t2):
    w = np.logspace(-6, 7, 4000)
    f = 1 + open_loop(params, t1, t2, 1j * w)
    delta = np.sum(np.angle(f[1:] / f[:-1]))
    return round(((1 + params[3]) * math.pi - 2 * delta) / (2 * math.pi)) != 0


THETA = np.arange(1, NODES) * math.pi / NODES
Z = np.concatenate([[1.0 + 0j], THETA / np.tan(THETA) + 1j * THETA])
SIGMA = THETA + (THETA / np.tan(THETA) - 1) / np.tan(THETA)
W = np.concatenate([[0.5 * math.exp(0.4 * NODES)], np.exp(0.4 * NODES * Z[1:]) * (1 + 1j * SIGMA)])
T = HORIZON * np.arange(1, TIMES + 1) / TIMES
R = 0.4 * NODES / T


def itae(params, t1, t2):
    s = R[:, None] * Z[None, :]
    e_s = 1 / (s * (1 + open_loop(params, t1, t2, s)))
    e = (R / NODES) * np.real(e_s @ W)
    tt = np.concatenate([[0.0], T])
    ee = np.concatenate([[1.0], e])
    g = tt * np.abs(ee)
    h = np.diff(tt)
    cross = ee[:-1] * ee[1:] < 0
    tc = tt[:-1] + h * ee[:-1] / np.where(cross, ee[:-1] - ee[1:], 1.0)
    seg = np.where(cross, 0.5 * (g[:-1] * (tc - tt[:-1]) + g[1:] * (tt[1:] - tc)), 0.5 * (g[:-1] + g[1:]) * h)
    kinks = np.sum(np.where(cross, 2 * tc * np.abs(np.diff(ee) / h), 0.0))
    slope_end = (g[-1] - g[-2]) / h[-1]
    hm = T[-1] / len(T)
    return float(np.sum(seg) + hm * hm / 12 * (1 - slope_end + kinks))


def loss(t1, t2, wc, pm, a):
    params = tune(t1, t2, wc, pm, a)
    if params is None or unstable(params, t1, t2):
        return math.inf
    return itae(params, t1, t2)


def optimal_a(t1, t2, wc, pm):
    n = 41
    grid = np.exp(np.linspace(math.log(0.001), math.log(500), n))
    grid[0], grid[-1] = 0.001, 500.0
    vals = [loss(t1, t2, wc, pm, a) for a in grid]
    k = int(np.argmin(vals))
    if not math.isfinite(vals[k]):
        return math.nan
    left, right, best = (grid[max(k - 1, 0)], vals[max(k - 1, 0)]), (grid[min(k + 1, n - 1)], vals[min(k + 1, n - 1)]), (grid[k], vals[k])
    while (right[0] - left[0]) / 4 > 0.001:
        h = (right[0] - left[0]) / 4
        pts = [left]
        for i in (1, 2, 3):
            a = left[0] + h * i
            pts.append(best if abs(a - best[0]) <= 1e-12 * best[0] else (a, loss(t1, t2, wc, pm, a)))
        pts.append(right)
        kb = min(range(5), key=lambda i: pts[i][1])
        best, left, right = pts[kb], pts[max(kb - 1, 0)], pts[min(kb + 1, 4)]
    return best[0]


def main():
    ap = argparse.ArgumentParser()
    for name in ("tau1", "tau2", "wc", "pm"):
        ap.add_argument("--" + name, required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    axes = [[float(v) for v in getattr(args, n).split(",")] for n in ("tau1", "tau2", "wc", "pm")]
    start = time.perf_counter()
    with open(args.out, "w") as f:
        f.write("tau1,tau2,wc,pm,a_opt\n")
        for t1 in axes[0]:
            for t2 in axes[1]:
                for wc in axes[2]:
                    for pm in axes[3]:
                        f.write(f"{t1},{t2},{wc},{pm},{optimal_a(t1, t2, wc, pm)}\n")
    print(f"{time.perf_counter() - start:.3f}", file=sys.stderr)


if __name__ == "__main__":
    main()
