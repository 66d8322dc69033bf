"""The export layer's example models (examples/: Dahlquist, VanDerPol, BouncingBall, continuous
models integrated within each step), packed with `fopid pack --manifest-path` into
target/fmu/examples/ (FMI 2.0) and target/fmu/examples/fmi3/ (FMI 3.0): FMPy's validator and
fmu-manipulation-toolbox's checker, then FMPy's simulate_fmu against independent truth (the
exact solution, SciPy's DOP853 at rtol 1e-12, the bounce times' closed form) for several
communication steps, and `fopid sim` on the one-component systems giving the same numbers."""

from __future__ import annotations

import csv
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import FOPID_BINARY, ROOT, assert_fmutool_check_passes, missing, simulate_cs

EXAMPLES = ROOT / "target" / "fmu" / "examples"
MODELS = ["Dahlquist", "VanDerPol", "BouncingBall"]
VERSIONS = {"2": "", "3": "fmi3"}
SYSTEMS = {
    "Dahlquist": "example_dahlquist",
    "VanDerPol": "example_van_der_pol",
    "BouncingBall": "example_bouncing_ball",
}


def example(model: str, version: str) -> Path:
    path = EXAMPLES / VERSIONS[version] / f"{model}.fmu"
    if not path.is_file():
        missing(
            str(path.relative_to(ROOT)),
            "run `fopid pack --manifest-path examples/<crate>/Cargo.toml --out target/fmu/examples`",
        )
    return path


def simulate(model: str, version: str, step: float, stop: float | None = None,
             start_values: dict | None = None, **kwargs):
    return simulate_cs(example(model, version), start_values or {}, stop, step, **kwargs)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model", MODELS)
def test_fmpy_validator_reports_no_problem(model, version):
    problems = validate_fmu(str(example(model, version)))
    assert problems == [], "\n".join(problems)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model", MODELS)
def test_fmu_manipulation_toolbox_check_reports_no_error(model, version):
    assert_fmutool_check_passes(example(model, version), version)


STEPS = [0.1, 0.01, 1e-3]


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("step", STEPS)
def test_dahlquist_matches_the_exponential_to_1e_8_relative(version, step):
    result = simulate("Dahlquist", version, step, stop=10.0)
    t, x = result["time"], result["x"]
    assert t[-1] == pytest.approx(10.0)
    exact = 1.0 * np.exp(-1.0 * t)  # x0 = 1, k = 1: the Reference FMUs' defaults
    worst = np.max(np.abs(x - exact) / exact)
    assert worst < 1e-8, f"relative error {worst:e}"


def test_dahlquist_uses_its_parameters():
    result = simulate("Dahlquist", "2", 0.1, stop=2.0, start_values={"k": 2.5, "x": 3.0})
    exact = 3.0 * np.exp(-2.5 * result["time"])
    assert np.max(np.abs(result["x"] - exact) / exact) < 1e-8


@pytest.fixture(scope="module")
def van_der_pol_reference():
    """SciPy's DOP853 at rtol = atol = 1e-12, dense, for mu = 1, x0 = 2, x1 = 0."""
    from scipy.integrate import solve_ivp

    mu = 1.0
    solution = solve_ivp(
        lambda t, x: [x[1], mu * (1 - x[0] ** 2) * x[1] - x[0]],
        (0.0, 20.0),
        [2.0, 0.0],
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
    )
    assert solution.success
    return solution.sol


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("step", [0.1, 0.01])
def test_van_der_pol_matches_scipy_dop853_to_1e_6(version, step, van_der_pol_reference):
    result = simulate("VanDerPol", version, step, stop=20.0)
    t = result["time"]
    assert t[-1] == pytest.approx(20.0)
    want = van_der_pol_reference(t)
    worst = max(np.max(np.abs(result["x0"] - want[0])), np.max(np.abs(result["x1"] - want[1])))
    assert worst < 1e-6, f"deviation {worst:e}"
    # A real oscillation: x0 swings between about ±2.
    assert result["x0"].min() < -1.9 and result["x0"].max() > 1.9


def bounce_times_closed_form(h0=1.0, g=9.81, e=0.7, n=5):
    t1 = math.sqrt(2 * h0 / g)
    times = [t1]
    for k in range(1, n):
        times.append(times[-1] + 2 * e**k * t1)
    return times


def bounces_seen(t, h, v, g=9.81):
    """Bounce times from the states after each step: after a bounce at t_b with upward speed
    v_b, h = v_b·τ − (g/2)·τ² and v = v_b − g·τ (τ = t − t_b), so a step whose v rose gives
    τ = (−v + √(v² + 2·g·h))/g. Kinematics, not the solver."""
    found = []
    for k in range(1, len(t)):
        if v[k] > v[k - 1]:
            tau = (-v[k] + math.sqrt(v[k] ** 2 + 2 * g * h[k])) / g
            found.append(t[k] - tau)
    return found


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("step", STEPS)
def test_bouncing_ball_bounces_at_the_closed_form_times_and_never_below_0(version, step):
    result = simulate("BouncingBall", version, step, stop=3.0)
    t, h, v = result["time"], result["h"], result["v"]
    assert h.min() >= 0.0, f"h = {h.min()} below the floor"
    found = bounces_seen(t, h, v)
    assert len(found) >= 5, found
    for k, (got, want) in enumerate(zip(found, bounce_times_closed_form())):
        assert abs(got - want) < 1e-6, f"bounce {k + 1}: {got} vs closed form {want}"


def test_bouncing_ball_comes_to_rest():
    result = simulate("BouncingBall", "3", 0.01, stop=4.0)
    assert result["h"][-1] == 0.0 and result["v"][-1] == 0.0


def fopid_sim(system: str, step: float) -> dict[str, np.ndarray]:
    if not FOPID_BINARY.is_file():
        missing(str(FOPID_BINARY.relative_to(ROOT)), "run `cargo build --release -p tools`")
    out = ROOT / "target" / "tmp" / f"{system}_{step}.csv"
    out.parent.mkdir(parents=True, exist_ok=True)
    run = subprocess.run(
        [str(FOPID_BINARY), "sim", str(ROOT / "systems" / f"{system}.ssd"),
         "--step", str(step), "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )
    assert run.returncode == 0, run.stderr
    with out.open() as f:
        rows = list(csv.reader(f))
    out.unlink()
    header, data = rows[0], np.array(rows[1:], dtype=float)
    return {name: data[:, i] for i, name in enumerate(header)}


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("model,outputs", [
    ("Dahlquist", ["x"]), ("VanDerPol", ["x0", "x1"]), ("BouncingBall", ["h", "v"]),
])
def test_fopid_sim_of_the_one_component_system_gives_fmpys_numbers(model, outputs, version):
    """The same FMU in two importers. Not bit for bit: FMPy steps by (n+1)·h − n·h, which
    differs from `fopid sim`'s fixed h in the last bits, and the adaptive solver's steps follow
    the communication step; the difference stays at the level of that rounding (rust-fmi, driven
    like `fopid sim`, agrees bit for bit: fmi-interop)."""
    example(model, version)
    system = SYSTEMS[model] + ("_fmi3" if version == "3" else "")
    sim = fopid_sim(system, 0.01)
    fmpy = simulate(model, version, 0.01)  # the model's DefaultExperiment stop time
    assert len(sim["time"]) == len(fmpy["time"])
    np.testing.assert_allclose(sim["time"], fmpy["time"], rtol=0, atol=1e-12)
    for name in outputs:
        np.testing.assert_allclose(sim[f"model.{name}"], fmpy[name], rtol=0, atol=1e-10,
                                   err_msg=name)


@pytest.mark.parametrize("version", VERSIONS)
def test_the_importers_tolerance_reaches_the_solver_and_only_tightens(version):
    """simulate_fmu's relative_tolerance goes to fmi2SetupExperiment / fmi3EnterInitializationMode.
    With one communication step of 5 s the solver's own steps decide the error."""
    def error(**kwargs):
        result = simulate("Dahlquist", version, 5.0, stop=5.0, **kwargs)
        return abs(result["x"][-1] - math.exp(-5.0)) / math.exp(-5.0)

    loose = {"rtol": 1e-3, "atol": 1e-14}
    tight = {"rtol": 1e-11, "atol": 1e-14}
    base = error(start_values=loose)
    tightened = error(start_values=loose, relative_tolerance=1e-11)
    not_loosened = error(start_values=tight, relative_tolerance=1e-3)
    assert base > 1e-7, base
    assert tightened < 1e-9, tightened
    assert not_loosened < 1e-9, not_loosened
