"""Shared fixtures: where the packed FMUs, the `fopid` binary and the shipped system live.

During development an artefact that does not exist yet makes the tests that need it skip with a
reason naming it. `scripts/test.sh` builds everything first and sets FOPID_REQUIRE_ALL=1, which turns
every such skip into a failure: in CI nothing may be skipped silently.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(HERE))

FMU_DIR = ROOT / "target" / "fmu"


def _workspace_fmus() -> dict[str, Path]:
    """The workspace's FMUs (`[workspace.metadata.fopid] fmus` in Cargo.toml): crate -> .fmu path."""
    metadata = subprocess.run(
        ["cargo", "metadata", "--format-version", "1", "--no-deps", "--offline"],
        cwd=ROOT, capture_output=True, text=True, check=True, timeout=120,
    )
    entries = json.loads(metadata.stdout)["metadata"]["fopid"]["fmus"]
    return {e["crate"]: FMU_DIR / f"{e['model']}.fmu" for e in entries}


FMUS = _workspace_fmus()
CONTROLLER_FMU = FMUS["fmu-controller"]
PLANT_FMU = FMUS["fmu-plant"]
FOPID_BINARY = ROOT / "target" / "release" / "fopid"
SYSTEM_SSD = ROOT / "systems" / "pmsm_speed_loop.ssd"


def simulate_cs(fmu: Path, start_values: dict, stop: float, step: float, **kwargs):
    """FMPy's simulate_fmu of a co-simulation FMU with communication step `step` (recorded at
    every step)."""
    from fmpy import simulate_fmu

    return simulate_fmu(
        str(fmu),
        fmi_type="CoSimulation",
        start_values=start_values,
        stop_time=stop,
        output_interval=step,
        step_size=step,
        **kwargs,
    )


def assert_fmutool_check_passes(fmu: Path, version: str) -> None:
    """fmu-manipulation-toolbox's `fmutool -check` on `fmu` (FMI `version`, "2" or "3"): it
    exits 0, logs no error, and finds the archive compliant and semantically sound."""
    fmutool = Path(sys.executable).parent / "fmutool"
    result = subprocess.run(
        [str(fmutool), "-input", str(fmu), "-check"], capture_output=True, text=True, timeout=120
    )
    log = result.stdout + result.stderr
    assert result.returncode == 0, log
    assert "ERROR" not in log.upper().replace("NO SEMANTIC ERROR", ""), log
    assert f"compliant with FMI-{version}.0" in log, log
    assert f"No semantic error against the FMI-{version} standard" in log, log


def require_all() -> bool:
    return os.environ.get("FOPID_REQUIRE_ALL", "") not in ("", "0")


def missing(what: str, how: str):
    """Skip (development) or fail (FOPID_REQUIRE_ALL=1) because an artefact is missing."""
    message = f"{what} is missing ({how})"
    if require_all():
        pytest.fail(f"{message}; FOPID_REQUIRE_ALL=1 forbids skipping", pytrace=False)
    pytest.skip(message)


def _existing(path: Path, how: str) -> Path:
    if not path.is_file():
        missing(str(path.relative_to(ROOT)), how)
    return path


@pytest.fixture(scope="session")
def controller_fmu() -> Path:
    return _existing(CONTROLLER_FMU, "run `cargo run --release -p tools -- pack`")


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    return _existing(PLANT_FMU, "run `cargo run --release -p tools -- pack`")


@pytest.fixture(scope="session")
def system_ssd() -> Path:
    return _existing(SYSTEM_SSD, "the shipped SSP system of the speed loop")


@pytest.fixture(scope="session")
def fopid_sim() -> Path:
    """The `fopid` binary, checked to have a working `sim` subcommand."""
    binary = _existing(FOPID_BINARY, "run `cargo build --release -p tools`")
    probe = subprocess.run(
        [str(binary), "sim", "--help"], capture_output=True, text=True, timeout=60
    )
    if probe.returncode != 0 or "--stop" not in probe.stdout:
        missing("`fopid sim` (with --stop/--step/--set/--out)", "the Rust master is not built yet")
    return binary


@pytest.fixture(scope="session")
def loops(controller_fmu, plant_fmu):
    """The FMPy closed-loop driver, with both FMUs extracted once for the whole session."""
    import fmpy_loop

    driver = fmpy_loop.LoopDriver(controller_fmu, plant_fmu)
    yield driver
    driver.close()
