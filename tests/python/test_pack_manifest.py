"""`fopid pack --manifest-path` on an FMU crate outside this workspace, as a user of the layer
writes one: the whole model of fmi-export/README.md, its Cargo.toml (depending on fmi-export by
path) and its src/lib.rs, a first-order lag (`#[derive(fmi_export::Variables)]`,
`impl fmi_export::Model`, `fmi_export::export_fmu!`), so that the README's code is tested too.
The archives it writes by default (FMI 2.0 and 3.0, no .ssp) pass FMPy's validator and run in
FMPy's simulate_fmu to the lag's closed form.

No network: the crate gets this workspace's Cargo.lock and is built with CARGO_NET_OFFLINE=true
(every dependency is in the local cargo cache after the workspace's build), into a target folder
under target/ that is kept between runs, so that fmi-export's dependencies compile once.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FOPID_BINARY, ROOT, missing

# Kept between runs (fmi-export's dependencies compile once); the archives in its fmu/ are
# removed before each run, so that only what this run wrote can pass.
TARGET_DIR = ROOT / "target" / "pack-manifest-test"
MODEL = "FirstOrderLag"

README = ROOT / "fmi-export" / "README.md"


def _block(text: str, language: str) -> str:
    """The one fenced code block of `language` in `text`."""
    blocks = re.findall(rf"^```{language}\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL)
    assert len(blocks) == 1, f"{README} has {len(blocks)} ```{language} blocks, not one"
    return blocks[0]


def _section(text: str, heading: str) -> str:
    start = text.index(f"\n## {heading}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else len(text)]


def _crate_files(heading: str = "A whole model") -> tuple[str, str]:
    """A model of fmi-export's README: the Cargo.toml of its section "A whole model", with the
    path of this checkout's fmi-export and a [workspace] of its own (wherever the folder is),
    and the src/lib.rs of the section `heading` as written."""
    text = README.read_text()
    manifest, count = re.subn(
        r'^fmi-export = \{ path = "[^"]*" \}$',
        lambda _: f'fmi-export = {{ path = "{ROOT / "fmi-export"}" }}',
        _block(_section(text, "A whole model"), "toml"),
        flags=re.MULTILINE,
    )
    assert count == 1, "the README's Cargo.toml depends on fmi-export by path"
    return manifest + "\n[workspace]\n", _block(_section(text, heading), "rust")


START = {"u": 2.0, "k": 3.0, "tau": 0.25, "y0": 1.0}


def _closed_form(t):
    final = START["k"] * START["u"]
    return final + (START["y0"] - final) * np.exp(-t / START["tau"])


def _pack(manifest, *options):
    env = dict(os.environ, CARGO_TARGET_DIR=str(TARGET_DIR), CARGO_NET_OFFLINE="true")
    return subprocess.run(
        [str(FOPID_BINARY), "pack", "--manifest-path", str(manifest), *options],
        capture_output=True, text=True, env=env, timeout=1800,
    )


def _write_crate(crate: Path, heading: str = "A whole model") -> Path:
    if not FOPID_BINARY.is_file():
        missing(str(FOPID_BINARY.relative_to(ROOT)), "run `cargo build --release -p tools`")
    (crate / "src").mkdir(parents=True)
    manifest, lib_rs = _crate_files(heading)
    (crate / "Cargo.toml").write_text(manifest)
    (crate / "src" / "lib.rs").write_text(lib_rs)
    shutil.copy(ROOT / "Cargo.lock", crate / "Cargo.lock")
    return crate


@pytest.fixture(scope="module")
def lag_crate(tmp_path_factory):
    return _write_crate(tmp_path_factory.mktemp("first_order_lag"))


@pytest.fixture(scope="module")
def packed(lag_crate):
    """The default run: (FMI 2.0 archive, FMI 3.0 archive, fopid's stdout)."""
    out = TARGET_DIR / "fmu"
    shutil.rmtree(out, ignore_errors=True)
    started = time.monotonic()
    run = _pack(lag_crate / "Cargo.toml")
    print(f"fopid pack --manifest-path took {time.monotonic() - started:.1f} s")
    assert run.returncode == 0, run.stderr
    return out / f"{MODEL}.fmu", out / "fmi3" / f"{MODEL}.fmu", run.stdout


def test_default_output_is_fmu_in_the_crates_target_dir_without_ssp(packed):
    fmu2, fmu3, stdout = packed
    assert stdout.splitlines() == [f"wrote {fmu2}", f"wrote {fmu3}"]
    out = fmu2.parent
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*")) == [
        f"{MODEL}.fmu", "fmi3", f"fmi3/{MODEL}.fmu"
    ]


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_archive_is_valid_for_fmpy(packed, version):
    fmu = packed[0] if version == "2.0" else packed[1]
    problems = validate_fmu(str(fmu))
    assert problems == [], "\n".join(problems)
    description = read_model_description(str(fmu))
    assert description.fmiVersion == version
    assert description.coSimulation.modelIdentifier == MODEL
    names = {v.name for v in description.modelVariables}
    assert names - {"time"} == {"u", "y", "k", "tau", "y0"}


def _simulate(fmu):
    return simulate_fmu(
        str(fmu), fmi_type="CoSimulation", start_values=START,
        stop_time=1.0, output_interval=1e-2, step_size=1e-2,
    )


def test_both_versions_run_the_closed_form_in_fmpy(packed):
    fmu2, fmu3, _ = packed
    result2, result3 = _simulate(fmu2), _simulate(fmu3)
    for result in (result2, result3):
        assert len(result) == 101
        assert result["y"][0] == START["y0"]
        # Exact steps of a held input: only rounding (about one ulp per step) separates them.
        exact = _closed_form(result["time"])
        assert np.max(np.abs(result["y"] - exact)) < 1e-12 * np.max(np.abs(exact))
    # By t = 1 = 4 tau the lag has gone most of the way from y0 = 1 to k u = 6.
    assert result2["y"][-1] == pytest.approx(6.0 - 5.0 * math.exp(-4.0), rel=1e-12)
    # One model code behind both versions: the same numbers bit for bit.
    np.testing.assert_array_equal(result3["y"], result2["y"])


def test_out_and_fmi_choose_the_folder_and_the_version(packed, lag_crate, tmp_path):
    # After the default run everything is fresh: this only packs again.
    run = _pack(lag_crate / "Cargo.toml", "--fmi", "3", "--out", str(tmp_path / "mine"))
    assert run.returncode == 0, run.stderr
    assert [p.relative_to(tmp_path).as_posix() for p in tmp_path.rglob("*.fmu")] == [
        f"mine/fmi3/{MODEL}.fmu"
    ]
    written = tmp_path / "mine" / "fmi3" / f"{MODEL}.fmu"
    assert read_model_description(str(written)).fmiVersion == "3.0"


def test_the_readmes_continuous_model_packs_and_follows_its_exact_solution(packed, tmp_path):
    # The README's section "A continuous model" (Dahlquist, x' = -k x) in the same crate
    # layout; after the lag's build only the crate itself compiles.
    crate = _write_crate(tmp_path / "dahlquist", "A continuous model")
    run = _pack(crate / "Cargo.toml", "--out", str(tmp_path / "fmu"))
    assert run.returncode == 0, run.stderr
    for fmu in (tmp_path / "fmu" / "Dahlquist.fmu", tmp_path / "fmu" / "fmi3" / "Dahlquist.fmu"):
        assert validate_fmu(str(fmu)) == []
        result = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=10.0,
                              output_interval=0.1, start_values={"k": 0.5})
        exact = np.exp(-0.5 * result["time"])
        assert np.max(np.abs(result["x"] - exact) / exact) < 1e-8
