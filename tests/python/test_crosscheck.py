"""The FMI Cross-Check trees written by `fopid crosscheck`, read by FMPy's own cross-check tools.

FMI 2.0 (`fmus/2.0/cs/linux64/...`):
* `fmpy.cross_check.validate_vendor_repo.validate_repo`: the tree's layout, the FMUs'
  modelDescription (schema-validated), the `_ref.opt` and CSV files: no problem for both FMUs;
  then again with FMPy's results beside them (the `results/` half of a vendor repository).
* `python -m fmpy.cross_check --simulate`: FMPy simulates each FMU on its `_in.csv` and scores it
  against `_ref.csv`: every cell valid, both at 100 %.

FMI 3.0 (`fmus/3.0/cs/x86_64-linux/...`): FMPy 0.3's walkers (`validate_repo`, `cross_check`)
visit only the FMI 1.0 and 2.0 folders, so the same checks are called per folder: FMPy's
`validate_test_fmu` (schema-validated FMI 3.0 description, version and type matching the folder,
options and CSV files), its cross-check run (`simulate_fmu` with the `_ref.opt` step and the
`_in.csv` inputs) scored by its `validate_result`, and `validate_cross_check_result` on the
results half.

Both versions, beyond the cross-check's 10 % bands: FMPy's run equals the reference to rounding,
the plant's reference equals an exact zero-order-hold discretisation of G(s) built with SciPy, and
the FMI 3.0 references equal the FMI 2.0 ones byte for byte (one model behind two front ends,
each run through its own importer).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import warnings
import zipfile
from pathlib import Path

import numpy as np
import pytest

from conftest import FOPID_BINARY, _existing

# FMI version -> the folders below the tree's root up to the tool (platform as each version names it).
VERSION_DIRS = {
    "2.0": ("fmus", "2.0", "cs", "linux64", "fopid-fmu"),
    "3.0": ("fmus", "3.0", "cs", "x86_64-linux", "fopid-fmu"),
}
FMI_VERSIONS = tuple(VERSION_DIRS)
MODELS = ("FopidController", "PmsmPlant", "PmsmDrive")


@pytest.fixture(scope="module")
def tree(controller_fmu, plant_fmu, tmp_path_factory) -> Path:
    binary = _existing(FOPID_BINARY, "run `cargo build --release -p tools`")
    for model in MODELS:
        for folder in (controller_fmu.parent, controller_fmu.parent / "fmi3"):
            _existing(folder / f"{model}.fmu", "run `cargo run --release -p tools -- pack`")
    out = tmp_path_factory.mktemp("crosscheck")
    run = subprocess.run(
        [str(binary), "crosscheck", "--out", str(out), "--fmus", str(controller_fmu.parent)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 0, run.stderr
    return out


def _model_dirs(tree: Path, fmi_version: str = "2.0") -> dict[str, Path]:
    versions = list(tree.joinpath(*VERSION_DIRS[fmi_version]).iterdir())
    assert len(versions) == 1, f"one version folder expected, found {versions}"
    return {model: versions[0] / model for model in MODELS}


@pytest.mark.parametrize("fmi_version", FMI_VERSIONS)
def test_tree_has_the_cross_check_layout(tree, fmi_version):
    for model, directory in _model_dirs(tree, fmi_version).items():
        names = sorted(p.name for p in directory.iterdir())
        assert names == sorted(
            [f"{model}.fmu", f"{model}_in.csv", f"{model}_ref.csv", f"{model}_ref.opt", "ReadMe.txt"]
        ), names
        assert f"FMI {fmi_version} co-simulation" in (directory / "ReadMe.txt").read_text()
    # Nothing left over from the run (staging or scratch folders).
    (version,) = tree.joinpath(*VERSION_DIRS[fmi_version]).iterdir()
    assert sorted(p.name for p in version.iterdir()) == sorted(MODELS)
    # The archive in the folder is the version the folder names, its binary in that platform folder.
    for model, directory in _model_dirs(tree, fmi_version).items():
        from fmpy import read_model_description

        with zipfile.ZipFile(directory / f"{model}.fmu") as archive:
            platform = VERSION_DIRS[fmi_version][3]
            assert f"binaries/{platform}/{model}.so" in archive.namelist()
        assert read_model_description(str(directory / f"{model}.fmu")).fmiVersion == fmi_version


def test_validate_repo_finds_no_problem(tree):
    from fmpy.cross_check.validate_vendor_repo import validate_repo

    fmu_count, result_count, problems = validate_repo(str(tree))
    assert problems == []
    # It counts every model folder of both trees but checks only those of FMI 1.0/2.0.
    assert (fmu_count, result_count) == (len(MODELS) * len(FMI_VERSIONS), 0)


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_finds_no_problem_in_the_fmi3_folders(tree, model):
    """`validate_test_fmu` is what validate_repo runs per FMI 2.0 folder; nothing in it depends on
    the version except the check that the description's fmiVersion is the folder's."""
    from fmpy.cross_check.validate_vendor_repo import validate_test_fmu

    directory = _model_dirs(tree, "3.0")[model]
    assert validate_test_fmu(str(directory)) == []
    # And it does check: the FMI 2.0 archive in an FMI 3.0 folder is refused.
    archive = directory / f"{model}.fmu"
    fmi3_bytes = archive.read_bytes()
    archive.write_bytes((_model_dirs(tree, "2.0")[model] / f"{model}.fmu").read_bytes())
    try:
        problems = validate_test_fmu(str(directory))
    finally:
        archive.write_bytes(fmi3_bytes)
    assert any("is not an FMI 3.0 FMU" in p for p in problems), problems
    assert validate_test_fmu(str(directory)) == []


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_references_equal_the_fmi2_references_byte_for_byte(tree, model):
    for suffix in ("_in.csv", "_ref.csv", "_ref.opt"):
        fmi2 = (_model_dirs(tree, "2.0")[model] / f"{model}{suffix}").read_bytes()
        fmi3 = (_model_dirs(tree, "3.0")[model] / f"{model}{suffix}").read_bytes()
        assert fmi2 == fmi3, f"{model}{suffix} differs between the FMI 2.0 and 3.0 trees"


def _report_rows(report: str) -> dict[str, list[str]]:
    rows = {}
    for row in report.split("<tr>")[1:]:
        cells = re.findall(r'<span class="label (label-[a-z]+)"[^>]*>([^<]*)<', row)
        for model in MODELS:
            if f"/{model}</td>" in row:
                rows[model] = cells
    return rows


def test_fmpy_cross_check_simulates_both_fmus_at_100_percent(tree, tmp_path):
    # Without --result_dir: with it FMPy also plots, which needs plotly (not a test dependency).
    report = tmp_path / "report.html"
    run = subprocess.run(
        [sys.executable, "-m", "fmpy.cross_check", "--fmus_dir", str(tree / "fmus"), "--simulate",
         "--report", str(report)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    rows = _report_rows(report.read_text())
    assert sorted(rows) == sorted(MODELS), report.read_text()
    for model, cells in rows.items():
        print(model, cells)
        # model description, options, input, reference, documentation, simulation, result
        assert len(cells) == 7, (model, cells)
        assert all(kind == "label-success" for kind, _ in cells), (model, cells)
        assert cells[-1][1] == "100 %", (model, cells)


def _simulate_like_the_cross_check(directory: Path, model: str):
    """What `python -m fmpy.cross_check --simulate` runs for one FMU."""
    import fmpy
    from fmpy.util import read_csv, read_ref_opt_file

    options = read_ref_opt_file(str(directory / f"{model}_ref.opt"))
    reference = read_csv(str(directory / f"{model}_ref.csv"))
    result = fmpy.simulate_fmu(
        str(directory / f"{model}.fmu"),
        validate=False,
        step_size=options["StepSize"],
        stop_time=options["StopTime"],
        input=read_csv(str(directory / f"{model}_in.csv")),
        output=list(reference.dtype.names[1:]),
    )
    return options, reference, result


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_cross_check_scores_the_fmi3_fmus_at_100_percent(tree, model):
    """What `python -m fmpy.cross_check --simulate` does per FMI 2.0 folder, on the FMI 3.0 one:
    its run scored by the `validate_result` it calls (`fmpy.util`'s: the largest share of samples
    outside the bands, 0 = "100 %")."""
    from fmpy.util import validate_result

    directory = _model_dirs(tree, "3.0")[model]
    options, reference, result = _simulate_like_the_cross_check(directory, model)
    assert validate_result(result=result, reference=reference, stop_time=options["StopTime"]) == 0
    # The score can fail: a reference off by 20 % at the end is out of the bands.
    shifted = reference.copy()
    name = reference.dtype.names[1]
    shifted[name][len(shifted) // 2:] *= 1.2
    assert validate_result(result=result, reference=shifted) > 0


@pytest.mark.parametrize("fmi_version", FMI_VERSIONS)
@pytest.mark.parametrize("model", MODELS)
def test_fmpy_cross_check_run_reproduces_the_reference_to_rounding(tree, model, fmi_version):
    """The reference's step is the one FMPy picks for these FMUs, and its inputs switch between
    communication points, so FMPy's cross-check run does our master's arithmetic."""
    directory = _model_dirs(tree, fmi_version)[model]
    options, reference, result = _simulate_like_the_cross_check(directory, model)
    assert len(result) == len(reference) == round(options["StopTime"] / options["StepSize"]) + 1
    assert np.max(np.abs(result["time"] - reference["time"])) < 1e-12
    for name in reference.dtype.names[1:]:
        scale = np.max(np.abs(reference[name]))
        assert scale > 0, f"{model}.{name} never moves: the inputs do not exercise it"
        difference = np.max(np.abs(result[name] - reference[name])) / scale
        print(f"{model}.{name}: FMPy vs reference {difference:.3e} of its range")
        assert difference <= 1e-12


def test_validate_repo_accepts_fmpy_results_beside_the_tree(tree):
    """The results half of a vendor repository, as `fmpy.cross_check --result_dir` writes it
    (`<Model>_out.csv` and a `passed` file), minus its plot: validate_repo re-scores each FMI 2.0
    result against our reference, and its per-folder check `validate_cross_check_result` each FMI
    3.0 one."""
    import fmpy
    from fmpy.cross_check.validate_vendor_repo import validate_cross_check_result, validate_repo

    results = {}
    for fmi_version in FMI_VERSIONS:
        for model, directory in _model_dirs(tree, fmi_version).items():
            _, _, result = _simulate_like_the_cross_check(directory, model)
            version = directory.parent.name
            platform = VERSION_DIRS[fmi_version][3]
            out = tree.joinpath("results", fmi_version, "cs", platform, "FMPy", fmpy.__version__,
                                "fopid-fmu", version, model)
            out.mkdir(parents=True)
            header = ",".join(result.dtype.names)
            np.savetxt(out / f"{model}_out.csv", result, delimiter=",", header=header, comments="", fmt="%.17g")
            (out / "passed").touch()
            results[(fmi_version, model)] = out
    fmu_count, result_count, problems = validate_repo(str(tree))
    assert problems == []
    assert (fmu_count, result_count) == (len(MODELS) * len(FMI_VERSIONS),) * 2
    for model in MODELS:
        out = results[("3.0", model)]
        assert validate_cross_check_result(str(out)) == []
        # A result that does not match the reference is a problem there.
        csv = out / f"{model}_out.csv"
        good = csv.read_text()
        rows = good.splitlines()
        bad = [rows[0]] + [",".join([r.split(",")[0]] + ["1e6"] * (len(r.split(",")) - 1)) for r in rows[1:]]
        csv.write_text("\n".join(bad) + "\n")
        try:
            assert validate_cross_check_result(str(out)) != []
        finally:
            csv.write_text(good)


@pytest.mark.parametrize("fmi_version", FMI_VERSIONS)
def test_plant_reference_is_the_exact_zero_order_hold_response(tree, fmi_version):
    """Independent truth: G(s) = K/(s^3 + tau1 s^2 + tau2 s) (eq. 29, the FMU's defaults)
    discretised exactly for inputs held over each step (SciPy's matrix exponential), driven by
    iq_ref - load_torque / C_m with C_m = 1 N.m/A, the input table read at each step's start."""
    from fmpy import read_model_description
    from fmpy.util import read_csv
    from scipy import signal

    directory = _model_dirs(tree, fmi_version)["PmsmPlant"]
    md = read_model_description(str(directory / "PmsmPlant.fmu"))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter"}
    reference = read_csv(str(directory / "PmsmPlant_ref.csv"))
    inputs = read_csv(str(directory / "PmsmPlant_in.csv"))
    times = reference["time"]
    step = times[1] - times[0]

    def held(name):
        # The table value at each communication point (the switches lie between them).
        t_in, values = inputs["time"], inputs[name]
        return np.array([values[np.searchsorted(t_in, t, side="right") - 1] for t in times])

    drive = held("iq_ref") - held("load_torque") / start["torque_constant"]
    with warnings.catch_warnings():
        # SciPy flags the discretised numerator's tiny leading coefficient; the response is
        # checked against the FMU below, so a meaningless one would fail there.
        warnings.simplefilter("ignore", signal.BadCoefficients)
        system = signal.cont2discrete(
            ([start["K"]], [1.0, start["tau1"], start["tau2"], 0.0]), step, method="zoh"
        )
        _, exact = signal.dlsim(system, drive, t=np.arange(len(times)) * step)
    exact = exact[:, 0]
    scale = np.max(np.abs(exact))
    assert scale > 100.0, "the speed must move by hundreds of rpm"
    error = np.max(np.abs(reference["speed"] - exact)) / scale
    print(f"PmsmPlant reference vs exact ZOH: {error:.3e} of its range")
    assert error <= 1e-11  # two exact discretisations: rounding only (2.9e-13 measured)
    # The load step really acted: the ramp's slope halves after it.
    slope_before = np.polyfit(times[(times > 0.3) & (times < 0.5)], reference["speed"][(times > 0.3) & (times < 0.5)], 1)[0]
    slope_after = np.polyfit(times[times > 0.7], reference["speed"][times > 0.7], 1)[0]
    assert abs(slope_after / slope_before - 0.5) < 0.02


def test_missing_fmus_fail_with_a_clear_message_and_leave_nothing(tmp_path):
    binary = _existing(FOPID_BINARY, "run `cargo build --release -p tools`")
    out = tmp_path / "tree"
    run = subprocess.run(
        [str(binary), "crosscheck", "--out", str(out), "--fmus", str(tmp_path / "nowhere")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert run.returncode == 1
    assert "FopidController.fmu is missing" in run.stderr, run.stderr
    leftovers = [p for p in out.rglob("*") if p.is_file() or p.name.startswith(".staging")]
    assert leftovers == [], leftovers


def test_missing_fmi3_fmus_are_named_and_fmi_2_alone_needs_none(controller_fmu, tmp_path):
    binary = _existing(FOPID_BINARY, "run `cargo build --release -p tools`")
    fmus = tmp_path / "fmu"
    fmus.mkdir()
    for fmu in (controller_fmu.parent / f"{model}.fmu" for model in MODELS):
        (fmus / fmu.name).write_bytes(fmu.read_bytes())
    out = tmp_path / "tree"
    run = subprocess.run(
        [str(binary), "crosscheck", "--out", str(out), "--fmus", str(fmus)],
        capture_output=True, text=True, timeout=60,
    )
    assert run.returncode == 1
    assert "fmi3/FopidController.fmu is missing (FMI 3.0)" in run.stderr, run.stderr
    assert "--fmi" in run.stderr, run.stderr
    # Nothing written, not even the FMI 2.0 tree whose FMUs are there.
    assert not out.exists() or [p for p in out.rglob("*") if p.is_file()] == []
    run = subprocess.run(
        [str(binary), "crosscheck", "--out", str(out), "--fmus", str(fmus), "--fmi", "2"],
        capture_output=True, text=True, timeout=60,
    )
    assert run.returncode == 0, run.stderr
    assert [p.name for p in (out / "fmus").iterdir()] == ["2.0"]


@pytest.mark.parametrize("fmi_version", FMI_VERSIONS)
def test_drive_reference_is_the_exact_zero_order_hold_response(tree, fmi_version):
    """Independent truth for the drive: eqs. 24-27 without limits (no inverter lag, the PI zero
    cancelling it) discretised exactly for inputs held over each step (SciPy's matrix
    exponential, `drive_reference.exact_linear`), the motor built from the FMU's start values."""
    import drive_reference as dr
    from fmpy import read_model_description
    from fmpy.util import read_csv

    directory = _model_dirs(tree, fmi_version)["PmsmDrive"]
    md = read_model_description(str(directory / "PmsmDrive.fmu"))
    start = {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}
    assert float(start["inverter_lag"]) == 0.0
    assert start["limit_current"] in (False, "false") and start["limit_voltage"] in (False, "false")
    motor = dr.Motor(r=float(start["R"]), l=float(start["L"]), ce=float(start["Ce"]),
                     cm=float(start["Cm"]), gd2=float(start["GD2"]), ks=float(start["Ks"]),
                     ts=float(start["Ts"]))
    reference = read_csv(str(directory / "PmsmDrive_ref.csv"))
    inputs = read_csv(str(directory / "PmsmDrive_in.csv"))
    times = reference["time"]
    step = times[1] - times[0]

    def held(name):
        # The table value at the start of each step (the switches lie between the points).
        t_in, values = inputs["time"], inputs[name]
        return np.array([values[np.searchsorted(t_in, t, side="right") - 1] for t in times[:-1]])

    speed, current = dr.exact_linear(motor, held("iq_ref"), held("load_torque"), step)
    for name, exact in (("speed", speed), ("iq", current)):
        scale = np.max(np.abs(exact))
        assert scale > 100.0, f"{name} must move by hundreds"
        assert reference[name][0] == 0.0
        error = np.max(np.abs(reference[name][1:] - exact)) / scale
        print(f"PmsmDrive.{name} reference vs exact ZOH: {error:.3e} of its range")
        assert error <= 1e-12  # two matrix exponentials: rounding only (1.5e-14 measured)
    # The torque output is C_m i_q.
    assert np.max(np.abs(reference["torque"] - motor.cm * reference["iq"])) <= 1e-14 * np.max(
        np.abs(reference["torque"]))
