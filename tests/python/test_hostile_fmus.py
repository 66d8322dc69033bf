"""Hostile C host over ctypes (tests/python/fmi2_ctypes.py) against the packed FMUs: the FMU-side
defects of the hostile-input audit. Every call that could hang or crash runs in a child process
with a deadline, so a regression fails the test instead of blocking or killing the suite.

- unbounded doStep work (absurd sample_period, huge h, a state with sample_period = 0);
- any communication step size h for the controller (zero-order hold between samples);
- unsupported optional functions leave the instance usable;
- a panic inside the FMU never reaches the host's stderr.
"""

from __future__ import annotations

import json
import math
import random
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from fmi2_ctypes import DISCARD, ERROR, OK

HERE = Path(__file__).resolve().parent

# A call that has to be refused is refused at once; generous for a loaded 2-core machine.
QUICK = 10.0


def isolated(code: str, *args: str, timeout: float = QUICK) -> tuple[dict, str, float]:
    """Runs `code` (which ends by printing one JSON object) in a fresh Python with
    fmi2_ctypes importable; returns (that object, stderr, seconds). A hang or a crash fails."""
    prelude = "import json, sys\nsys.path.insert(0, %r)\nfrom fmi2_ctypes import *\n" % str(HERE)
    start = time.monotonic()
    try:
        done = subprocess.run(
            [sys.executable, "-c", prelude + textwrap.dedent(code), *args],
            capture_output=True, text=True, timeout=timeout,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"the FMU did not return within {timeout} s (hang)", pytrace=False)
    elapsed = time.monotonic() - start
    assert done.returncode == 0, f"child died with {done.returncode}: {done.stderr[-2000:]}"
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    assert lines, f"no result from the child: {done.stdout[-2000:]} {done.stderr[-2000:]}"
    return json.loads(lines[-1]), done.stderr, elapsed


# --- Defect 1: the controller's doStep is bounded ---------------------------------------------

ABSURD_SAMPLE_PERIOD = """
lib = Library(sys.argv[1])
inst = Instance(lib)
result = {"set": inst.set_real("sample_period", float(sys.argv[2]))}
if result["set"] == OK:
    result["init"] = inst.initialize()
    if result["init"] == OK:
        result["step"] = inst.do_step(0.0, 1e-4)
result["errors"] = inst.messages(ERROR)
print(json.dumps(result))
"""


@pytest.mark.parametrize("ts", ["1e-300", "5e-324", "1e-12", "0", "-1e-4"])
def test_absurd_sample_period_is_refused_quickly(controller_fmu, ts):
    result, _, elapsed = isolated(ABSURD_SAMPLE_PERIOD, str(controller_fmu), ts)
    refused = result["set"] != OK or result.get("init", OK) != OK or result.get("step", OK) != OK
    assert refused, f"sample_period = {ts} was accepted: {result}"
    assert elapsed < QUICK
    assert any("sample_period" in m for m in result["errors"]), result


HUGE_STEP = """
lib = Library(sys.argv[1])
inst = Instance(lib, logging_on=True)
assert inst.initialize() == OK
assert inst.do_step(0.0, 1e-4) == OK
result = {"step": inst.do_step(1e-4, float(sys.argv[2]))}
result["last_time"] = inst.last_successful_time()
result["messages"] = inst.messages()
print(json.dumps(result))
"""


@pytest.mark.parametrize("h", ["1e300", "1e6"])
def test_a_step_beyond_the_work_bound_returns_quickly_with_the_bound_named(controller_fmu, h):
    result, _, elapsed = isolated(HUGE_STEP, str(controller_fmu), h)
    assert result["step"] in (DISCARD, ERROR), result
    assert elapsed < QUICK
    assert any("samples" in m and "at most" in m for m in result["messages"]), result
    if result["step"] == DISCARD:
        # Nothing was computed: the last successful time is still the start of the step.
        status, t = result["last_time"]
        assert status == OK and t == pytest.approx(1e-4, abs=1e-15), result


STATE_WITH = """
lib = Library(sys.argv[1])
inst = Instance(lib)
if sys.argv[3] == "gl":
    assert inst.set_integer("approximation", 2) == OK
    assert inst.set_integer("gl_memory", 100) == OK
assert inst.initialize() == OK
assert inst.do_step(0.0, 1e-4) == OK
state = inst.get_state()
header, payload = split_state(inst.serialize(state))
inst.free_state(state)
patch = json.loads(sys.argv[2])

def edit(node):
    # Sets every key named in the patch, wherever it sits in the payload.
    if isinstance(node, dict):
        for key, value in node.items():
            if key in patch:
                node[key] = patch[key]
            else:
                edit(value)
    elif isinstance(node, list):
        for item in node:
            edit(item)

edit(payload)
if "reals" in payload["model"] and "sample_period" in patch:
    payload["model"]["reals"][lib.value_reference("sample_period")] = patch["sample_period"]
status, bad = inst.deserialize(join_state(header, payload))
result = {"deserialize": status}
if status == OK:
    result["set"] = inst.lib.fmi2SetFMUstate(inst.c, bad)
    if result["set"] == OK:
        result["step"] = inst.do_step(1e-4, 1e-4)
    inst.free_state(bad)
result["errors"] = inst.messages(ERROR)
print(json.dumps(result))
"""


@pytest.mark.parametrize("approximation,patch", [
    ("oustaloup", {"sample_period": 0.0, "ts": 0.0}),
    ("oustaloup", {"sample_period": 0.0}),
    ("oustaloup", {"sample_period": 1e-300, "ts": 1e-300}),
    ("oustaloup", {"sample_period": -1e-4}),
    ("oustaloup", {"order": 10**9}),
    ("gl", {"head": 10**9}),
    ("gl", {"history": []}),
    ("gl", {"memory": 10**7}),
])
def test_a_deserialized_state_is_validated_like_a_set(controller_fmu, approximation, patch):
    result, stderr, elapsed = isolated(STATE_WITH, str(controller_fmu), json.dumps(patch),
                                       approximation)
    assert result["deserialize"] != OK, f"state with {patch} accepted: {result}"
    assert result["errors"], "refused without a reason"
    assert elapsed < QUICK
    # Defect 10: whatever happened inside, no Rust panic text reaches the host's stderr.
    assert "panicked" not in stderr and "RUST_BACKTRACE" not in stderr, stderr


def test_fopid_sim_with_an_absurd_sample_period_fails_fast(fopid_sim, system_ssd):
    start = time.monotonic()
    try:
        done = subprocess.run(
            [str(fopid_sim), "sim", str(system_ssd), "--stop", "0.01",
             "--set", "controller.sample_period=1e-300"],
            capture_output=True, text=True, timeout=60,
        )
    except subprocess.TimeoutExpired:
        pytest.fail("fopid sim hangs on sample_period = 1e-300", pytrace=False)
    assert done.returncode != 0
    assert "sample_period" in done.stderr, done.stderr
    assert time.monotonic() - start < 30


# --- Any communication step size ----------------------------------------------------------------

VARIABLE_STEPS = """
lib = Library(sys.argv[1])
steps = json.loads(sys.argv[2])
ts = 1e-4
measurement = lambda t: 300.0 * math.sin(40.0 * t)
a = Instance(lib, "irregular")
b = Instance(lib, "per_sample")
assert a.initialize(reference=1000.0) == OK and b.initialize(reference=1000.0) == OK
t, k = 0.0, 0
rows = []
for h in steps:
    y = measurement(t)
    a.set_real("measurement", y)
    status = a.do_step(t, h)
    if status != OK:
        rows.append({"t": t, "h": h, "status": status, "log": a.messages()})
        break
    # The reference instance runs one sample per step and sees, at each sample in (t, t+h],
    # the input held since t: the zero-order-hold semantics, written out sample by sample.
    while (k + 1) * ts <= t + h + 1e-9 * ts:
        b.set_real("measurement", y)
        assert b.do_step(k * ts, ts) == OK
        k += 1
    t += h
    rows.append({"t": t, "status": status, "u": a.get_real("u")[1], "u_ref": b.get_real("u")[1], "k": k})
print(json.dumps({"rows": rows}))
"""

_rng = random.Random(11)
IRREGULAR = [2.5e-4, 1.5e-4, 3.7e-5, 1e-4, 3.7e-5, 2.6e-5, 5e-5, 1e-3, 7e-6] + [
    _rng.choice([1e-5, 3.7e-5, 1e-4, 2.5e-4, 6.3e-4]) * _rng.uniform(0.5, 1.5) for _ in range(60)
]


@pytest.mark.parametrize("steps", [[2.5e-4] * 8, [1.5e-4] * 8, [3.7e-5] * 30, IRREGULAR],
                         ids=["2.5e-4", "1.5e-4", "3.7e-5", "irregular"])
def test_controller_accepts_any_step_size_with_a_zero_order_hold(controller_fmu, steps):
    result, _, _ = isolated("import math\n" + VARIABLE_STEPS, str(controller_fmu), json.dumps(steps),
                            timeout=60)
    rows = result["rows"]
    assert all(r["status"] == OK for r in rows), rows[-1]
    assert len(rows) == len(steps)
    # u after each step is the last sample in (t, t+h] (bit for bit the per-sample instance),
    # and it is held when no sample falls into the step.
    for row in rows:
        assert row["u"] == row["u_ref"], row
    assert rows[-1]["k"] == math.floor(sum(steps) / 1e-4 + 1e-6)


def test_fmpy_simulate_with_an_output_interval_of_two_and_a_half_samples(controller_fmu):
    venv_fmpy = Path(sys.executable).with_name("fmpy")
    command = [str(venv_fmpy)] if venv_fmpy.exists() else [sys.executable, "-m", "fmpy.command_line"]
    done = subprocess.run(
        command + ["simulate", str(controller_fmu), "--output-interval", "0.00025",
                   "--stop-time", "0.01"],
        capture_output=True, text=True, timeout=120,
    )
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]


# --- Unsupported optional functions keep the instance usable --------------------------------

OPTIONAL = """
lib = Library(sys.argv[1])
which, input_name, output_name = sys.argv[2:5]
probe = Instance(lib, "probe", logging_on=True)
twin = Instance(lib, "twin")
for inst in (probe, twin):
    assert inst.initialize(**{input_name: 1000.0}) == OK
    assert inst.do_step(0.0, 1e-4) == OK
vr = C.c_uint(probe.vr(output_name))
order = C.c_int(1)
value = C.c_double(1.0)
out = C.c_double(0.0)
if which == "SetRealInputDerivatives":
    vr = C.c_uint(probe.vr(input_name))
    status = lib.lib.fmi2SetRealInputDerivatives(probe.c, C.byref(vr), 1, C.byref(order), C.byref(value))
elif which == "GetRealOutputDerivatives":
    status = lib.lib.fmi2GetRealOutputDerivatives(probe.c, C.byref(vr), 1, C.byref(order), C.byref(out))
elif which == "GetDirectionalDerivative":
    status = lib.lib.fmi2GetDirectionalDerivative(probe.c, C.byref(vr), 1, C.byref(vr), 1, C.byref(value), C.byref(out))
elif which == "CancelStep":
    status = lib.lib.fmi2CancelStep(probe.c)
else:
    kind = C.c_int(0)
    status = lib.lib.fmi2GetStatus(probe.c, 0, C.byref(kind))
log = probe.messages()
after = [probe.do_step(1e-4 * (i + 1), 1e-4) for i in range(3)]
[twin.do_step(1e-4 * (i + 1), 1e-4) for i in range(3)]
print(json.dumps({"status": status, "log": log, "after": after,
                  "u": probe.get_real(output_name)[1], "u_twin": twin.get_real(output_name)[1]}))
"""


@pytest.mark.parametrize("which", ["SetRealInputDerivatives", "GetRealOutputDerivatives",
                                   "GetDirectionalDerivative", "CancelStep", "GetStatus"])
def test_unsupported_optional_function_is_refused_and_the_instance_lives_on(controller_fmu, plant_fmu,
                                                                             which):
    for fmu, input_name, output_name in ((controller_fmu, "reference", "u"),
                                         (plant_fmu, "iq_ref", "speed")):
        result, stderr, _ = isolated(OPTIONAL, str(fmu), which, input_name, output_name)
        assert result["status"] in (DISCARD, ERROR), result
        assert result["log"], f"{which} refused without a log line"
        assert result["after"] == [OK, OK, OK], f"{fmu.name}: {which} killed the instance: {result}"
        assert result["u"] == result["u_twin"], "the refused call changed the instance's state"
