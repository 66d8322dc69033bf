"""An independent NumPy/SciPy implementation of the impulse response invariant discretisation
(IRID) of s^r, written from the method's description (not from the Rust code):

* Chen's sampled impulse response of the integrator s^-q, q = |r|: h_0 = (7 Ts/8)^q,
  h_k = Ts^q k^(q-1) / Gamma(q) (scipy.special.gamma), over a 0.5 s window (at least 200 samples);
* Prony's method (numpy.linalg.lstsq on the linear-prediction equations) as the start;
* Steiglitz-McBride iterations with scipy.signal.lfilter as the prefilter, keeping the iterate with
  the smallest output error (at most 20 iterations, stop at 1e-6 relative change);
* for r > 0 the reciprocal of the fit.

The result is a (b, a) pair in z^-1; its frequency response comes from scipy.signal.freqz.
"""

from __future__ import annotations

import numpy as np
from scipy import signal
from scipy.special import gamma


def window(ts: float) -> int:
    return int(min(max(round(0.5 / ts), 200), 20_000))


def chen_samples(q: float, ts: float, length: int) -> np.ndarray:
    k = np.arange(1, length, dtype=float)
    return np.concatenate([[(7.0 * ts / 8.0) ** q], ts**q * k ** (q - 1.0) / gamma(q)])


def prony(h: np.ndarray, n: int):
    rows = np.array([h[m - 1 : m - n - 1 : -1] if m - n - 1 >= 0 else h[m - 1 :: -1][:n] for m in range(n + 1, len(h))])
    a = np.concatenate([[1.0], np.linalg.lstsq(rows, -h[n + 1 :], rcond=None)[0]])
    b = np.convolve(a, h)[: n + 1]
    return b, a


def _output_error(b, a, h):
    x = np.zeros(len(h))
    x[0] = 1.0
    return float(np.sum((signal.lfilter(b, a, x) - h) ** 2))


def steiglitz_mcbride(h: np.ndarray, b: np.ndarray, a: np.ndarray, iterations: int = 20, tol: float = 1e-6):
    n = len(a) - 1
    length = len(h)
    delta = np.zeros(length)
    delta[0] = 1.0
    best = (_output_error(b, a, h), b, a)
    for _ in range(iterations):
        u = signal.lfilter([1.0], a, delta)
        v = signal.lfilter([1.0], a, h)
        cols = [np.concatenate([np.zeros(k), u[: length - k]]) for k in range(n + 1)]
        cols += [-np.concatenate([np.zeros(k), v[: length - k]]) for k in range(1, n + 1)]
        theta = np.linalg.lstsq(np.array(cols).T, v, rcond=None)[0]
        new_b = theta[: n + 1]
        new_a = np.concatenate([[1.0], theta[n + 1 :]])
        if np.any(np.abs(np.roots(new_a)) >= 1.0):
            break
        change = np.max(np.abs(np.concatenate([new_a - a, new_b - b])) / (1.0 + np.abs(np.concatenate([a, b]))))
        b, a = new_b, new_a
        err = _output_error(b, a, h)
        if err < best[0]:
            best = (err, b, a)
        if change < tol:
            break
    return best[1], best[2]


def irid(r: float, ts: float, order: int = 5):
    """(b, a) of the IRID of s^r and the fit's rms error relative to h_0."""
    q = abs(r)
    h = chen_samples(q, ts, window(ts))
    b, a = prony(h, order)
    b, a = steiglitz_mcbride(h, b, a)
    delta = np.zeros(len(h))
    delta[0] = 1.0
    rms = float(np.sqrt(np.mean(((signal.lfilter(b, a, delta) - h) / h[0]) ** 2)))
    if r > 0:
        b, a = a, b
    return b, a, rms


def freq_response(b, a, w, ts):
    return signal.freqz(b, a, worN=np.asarray(w) * ts)[1]
