"""Whole-run wall times of the speed loop in fopid sim, libcosim and FMPy's simulate_ssp."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SSP = ROOT / "target" / "fmu" / "pmsm_speed_loop.ssp"
FOPID = ROOT / "target" / "release" / "fopid"
STEP = 1e-4  # s
STEPS = 100_000
STOP = STEPS * STEP  # 10 s
NANOSECONDS = 1_000_000_000


def fopid_sim() -> float:
    """Jacobi, as the other two; every output recorded (as a user's run would), no CSV written."""
    run = subprocess.run(
        [str(FOPID), "sim", str(SSP), "--stop", repr(STOP), "--step", repr(STEP), "--algorithm",
         "jacobi", "--json"],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    )
    import json

    return json.loads(run.stdout)["final_values"]["plant.speed"]


def libcosim() -> float:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    execution = CosimExecution.from_ssp_file(str(SSP))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    assert execution.simulate_until(target_time=int(round(STOP * NANOSECONDS)))
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    names = {v.name.decode(): v.reference for v in execution.slave_variables(slaves["plant"])}
    return observer.last_real_values(slaves["plant"], [names["speed"]])[0]


def fmpy_simulate_ssp() -> float:
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    (binding,) = read_ssd(str(SSP)).system.parameterBindings
    result = simulate_ssp(str(SSP), stop_time=STOP, step_size=STEP, parameter_set=binding.parameterValues[0])
    return result["plant.speed"][-1]


def best_of(function, repeat: int) -> tuple[float, float]:
    times = []
    value = float("nan")
    for _ in range(repeat):
        start = time.perf_counter()
        value = function()
        times.append(time.perf_counter() - start)
    return min(times), value


def main() -> None:
    repeat = int(os.environ.get("REPEAT", "3"))
    results = {}
    for name, function in (
        ("fopid sim", fopid_sim),
        ("libcosim (libcosimpy)", libcosim),
        ("FMPy simulate_ssp", fmpy_simulate_ssp),
    ):
        seconds, speed = best_of(function, repeat)
        results[name] = seconds
        print(f"{name:24s} {seconds:9.3f} s   ({STEPS} steps, final plant.speed {speed:.6f} rpm)")
    base = results["fopid sim"]
    for name, seconds in results.items():
        if name != "fopid sim":
            print(f"{name} / fopid sim = {seconds / base:.0f}x")


if __name__ == "__main__":
    main()
