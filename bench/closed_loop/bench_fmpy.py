"""Closed-loop communication steps per second of the FMPy loop (benchmark (b) of the README).

Runs the Gauss–Seidel FMPy driver of tests/python (plant first, h = 1e-4 s, C1 defaults, unit
reference step) over both packed FMUs and prints the best of a few repetitions as

    fmpy_loop steps_per_second=<float> steps=<int> best_seconds=<float>

which `bench/closed_loop/run.sh` parses. Usage: bench_fmpy.py [--steps N] [--repeat R].
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "python"))

import fmpy_loop  # noqa: E402  (path set above)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=10_000, help="communication steps per run")
    parser.add_argument("--repeat", type=int, default=3, help="runs; the fastest is reported")
    args = parser.parse_args()
    if args.steps <= 0 or args.repeat <= 0:
        parser.error("--steps and --repeat must be positive")

    fmu_dir = ROOT / "target" / "fmu"
    controller, plant = fmu_dir / "FopidController.fmu", fmu_dir / "PmsmPlant.fmu"
    for fmu in (controller, plant):
        if not fmu.is_file():
            print(f"error: {fmu} is missing: run `cargo run --release -p tools -- pack`",
                  file=sys.stderr)
            return 1

    driver = fmpy_loop.LoopDriver(controller, plant)
    step = 1e-4
    try:
        best = float("inf")
        for _ in range(args.repeat):
            started = time.perf_counter()
            # Instantiation is included: it is part of what a user of the loop pays.
            driver.run({}, stop=args.steps * step, step=step, reference=1.0)
            best = min(best, time.perf_counter() - started)
    finally:
        driver.close()
    print(f"fmpy_loop steps_per_second={args.steps / best:.1f} steps={args.steps} "
          f"best_seconds={best:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
