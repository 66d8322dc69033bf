"""The Rust IRID (fopid::irid, via the `irid_dump` example built by `cargo test`) against the
independent NumPy/SciPy implementation in irid_reference.py, computed here at test time, and
against Chen's sampled impulse response written with scipy.special.gamma."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest
from scipy.special import gamma

import irid_reference as ref
from conftest import ROOT, missing

DUMP = ROOT / "target" / "release" / "examples" / "irid_dump"
# The report's orders: the table's and those of C1 (0.017, 0.983), C3 (-0.299, 0.403),
# C5 (-0.27, 0.556).
ORDERS = [-0.3, -0.017, 0.4, 0.56, 0.98, 0.017, 0.983, -0.299, 0.403, -0.27, 0.556]


@pytest.fixture(scope="module")
def rust_designs():
    if not DUMP.is_file():
        missing(str(DUMP.relative_to(ROOT)), "run `cargo test --release -p fopid` (builds the examples)")
    out = subprocess.run([str(DUMP), *map(str, ORDERS)], check=True, capture_output=True, text=True, timeout=120)
    return {d["r"]: d for d in json.loads(out.stdout)}


@pytest.mark.parametrize("r", ORDERS)
def test_frequency_response_matches_numpy_implementation(rust_designs, r):
    d = rust_designs[r]
    ts = d["ts"]
    assert d["window"] == ref.window(ts)
    # Above r = 1/2 the operator runs s·s^(r-1): the fit compared is that of s^(r-1).
    assert d["fitted_r"] == pytest.approx(r - 1.0 if r > 0.5 else r, abs=1e-15)
    b, a, rms = ref.irid(d["fitted_r"], ts)
    w = np.array(d["freqs"])
    mine = np.array([complex(re, im) for re, im in d["response"]])
    theirs = ref.freq_response(b, a, w, ts)
    ratio = mine / theirs
    db = np.max(np.abs(20 * np.log10(np.abs(ratio))))
    deg = np.max(np.abs(np.degrees(np.angle(ratio))))
    # Two fits of the same data by the same method in different arithmetic (SVD vs LAPACK's
    # gelsd, cascade vs expanded polynomial): they agree to 0.01 dB and 0.05 degrees.
    assert db < 0.01 and deg < 0.05, f"r = {r}: {db:.4f} dB, {deg:.4f} deg"
    assert abs(d["fit_rms"] - rms) <= 0.05 * rms, (d["fit_rms"], rms)


@pytest.mark.parametrize("r", [x for x in ORDERS if x < 0])
def test_integrator_impulse_response_matches_chens_samples(rust_designs, r):
    q = -r
    ts = rust_designs[r]["ts"]
    got = np.array(rust_designs[r]["impulse"])
    k = np.arange(1, len(got))
    want = np.concatenate([[(7 * ts / 8) ** q], ts * (k * ts) ** (q - 1) / gamma(q)])
    # The fit's worst sample is within 1.5e-2 of h_0 over the whole window (Rust test
    # numerics_irid); over these first 200 samples it is the same bound.
    assert np.max(np.abs(got - want)) / want[0] < 1.5e-2
