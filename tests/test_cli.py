"""The command line: help, version, targets, prefix, output folder."""

import pytest
from click.testing import CliRunner
from conftest import ROOT, require_tool

from dyngen import __version__
from dyngen.cli import main

PLANAR = ROOT / "robots" / "planar2r.yaml"


def invoke(*args):
    return CliRunner().invoke(main, list(map(str, args)))


def test_version_and_help():
    assert __version__ in invoke("--version").output
    for command in ([], ["generate"], ["validate"]):
        result = invoke(*command, "--help")
        assert result.exit_code == 0 and "Usage:" in result.output


def test_generate_defaults_to_both_targets_and_creates_folder(tmp_path):
    out = tmp_path / "new" / "folder"
    result = invoke("generate", PLANAR, "-o", out)
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in out.iterdir()) == [
        "planar2r_dynamics.c",
        "planar2r_dynamics.h",
        "planar2r_dynamics.py",
    ]


def test_target_and_prefix(tmp_path):
    result = invoke("generate", PLANAR, "-o", tmp_path, "--target", "c", "--prefix", "arm2")
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["arm2_dynamics.c", "arm2_dynamics.h"]
    source = (tmp_path / "arm2_dynamics.c").read_text()
    assert "void arm2_mass_matrix(" in source and "planar2r_" not in source


def test_bad_prefix_is_a_usage_error(tmp_path):
    result = invoke("generate", PLANAR, "-o", tmp_path, "--prefix", "9lives")
    assert result.exit_code == 2 and not any(tmp_path.iterdir())


def test_unchanged_files_are_not_rewritten(tmp_path):
    invoke("generate", PLANAR, "-o", tmp_path)
    stamps = {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}
    result = invoke("generate", PLANAR, "-o", tmp_path)
    assert result.exit_code == 0 and "unchanged" in result.output
    assert stamps == {p.name: p.stat().st_mtime_ns for p in tmp_path.iterdir()}


def test_validate_summary():
    result = invoke("validate", PLANAR)
    assert result.exit_code == 0
    assert "planar2r: 2 DOF (RR), standard DH, total mass 8 kg" in result.output


def test_singular_mass_matrix_warns_and_leaves_out_forward_dynamics(tmp_path):
    robot = tmp_path / "arm.yaml"
    robot.write_text(
        "name: arm\nlinks:\n  - {joint: revolute, a: 0.5, mass: 2, com: [-0.25, 0, 0],"
        " inertia: {ixx: 0.01, iyy: 0.05, izz: 0.05}}\n  - {joint: revolute, a: 0.3, mass: 0}\n"
    )
    result = invoke("generate", robot, "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    assert "arm.yaml:4:5: warning: links[1]: the mass matrix B(q) is singular" in result.output
    header = (tmp_path / "out" / "arm_dynamics.h").read_text()
    assert "arm_forward_dynamics" not in header and "No forward_dynamics" in header
    strict = invoke("generate", robot, "-o", tmp_path / "strict", "--strict")
    assert strict.exit_code == 1 and not (tmp_path / "strict").exists()


def test_verbose_prints_stage_timings_and_scripts_get_no_progress(tmp_path):
    result = invoke("generate", PLANAR, "-o", tmp_path, "--verbose")
    assert result.exit_code == 0
    assert "stage timings:" in result.output and "derive (recursive)" in result.output
    quiet = invoke("generate", PLANAR, "-o", tmp_path / "q")
    assert "\r" not in quiet.output and "stage timings" not in quiet.output


def test_info_lists_functions_and_base_parameters():
    import json

    result = invoke("info", ROOT / "robots" / "puma560.yaml", "--base-parameters", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.output[result.output.index("{") :])
    assert data["dof"] == 6 and len(data["links"]) == 6
    assert data["functions"]["mass_matrix"]["operations"] > 0
    base = data["base_parameters"]
    assert base["count"] == len(base["definitions"]) < base["standard_count"] == 84
    text = invoke("info", ROOT / "robots" / "puma560.yaml", "--timings").output
    assert "derivation time per stage" in text and "inverse_dynamics" in text


@pytest.mark.slow
def test_check_command_passes_and_fails(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", require_tool("gcc"))  # not whichever cc is first on PATH
    result = invoke("check", ROOT / "robots" / "stanford.yaml", "--states", "5")
    assert result.exit_code == 0 and "PASS" in result.output, result.output
    import dyngen.check

    monkeypatch.setitem(
        dyngen.check.TOLERANCES, "mass_matrix", 0.0
    )  # no rounding error allowed: must fail
    failed = invoke("check", ROOT / "robots" / "stanford.yaml", "--states", "5")
    assert failed.exit_code == 1 and "FAIL" in failed.output


def test_equation_targets(tmp_path):
    result = invoke("generate", PLANAR, "-t", "latex", "-t", "markdown", "-o", tmp_path)
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "planar2r_dynamics.md",
        "planar2r_dynamics.tex",
    ]
    assert "\\begin{bmatrix}" in (tmp_path / "planar2r_dynamics.tex").read_text()
    refused = invoke(
        "generate", ROOT / "robots" / "panda.yaml", "-t", "latex", "-o", tmp_path / "panda"
    )
    assert (
        refused.exit_code == 1
        and "up to 3 joints" in refused.output
        and not (tmp_path / "panda").exists()
    )


def test_outputs_get_ordinary_permissions(tmp_path):
    import os
    import stat

    old = os.umask(0o022)
    try:
        assert (
            invoke("generate", PLANAR, "-o", tmp_path, "--depfile", tmp_path / "p.d").exit_code == 0
        )
    finally:
        os.umask(old)
    for path in tmp_path.iterdir():
        assert stat.S_IMODE(path.stat().st_mode) == 0o644, path
    (tmp_path / "planar2r_dynamics.h").chmod(0o664)
    (tmp_path / "planar2r_dynamics.h").write_text("stale")
    assert invoke("generate", PLANAR, "-o", tmp_path).exit_code == 0
    assert stat.S_IMODE((tmp_path / "planar2r_dynamics.h").stat().st_mode) == 0o664  # kept


def test_file_system_errors_are_reported_not_crashes(tmp_path):
    (tmp_path / "afile").write_text("x")
    result = invoke("generate", PLANAR, "-o", tmp_path / "afile" / "sub")
    assert (
        result.exit_code == 1
        and "Traceback" not in result.output
        and "nothing was written" in result.output
    )
    # a depfile that cannot be written stops the outputs too: one all-or-nothing step
    result = invoke(
        "generate", PLANAR, "-o", tmp_path / "out", "--depfile", tmp_path / "afile" / "x.d"
    )
    assert result.exit_code == 1 and not (tmp_path / "out").exists()


def test_check_skips_forward_dynamics_of_a_singular_robot(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", require_tool("gcc"))
    robot = tmp_path / "arm.yaml"
    robot.write_text(
        "name: arm\nlinks:\n  - {joint: revolute, a: 0.5, mass: 2, com: [-0.25, 0, 0],"
        " inertia: {ixx: 0.01, iyy: 0.05, izz: 0.05}}\n  - {joint: revolute, a: 0.3, mass: 0}\n"
    )
    result = invoke("check", robot, "--states", "3")
    assert (
        result.exit_code == 0
        and "PASS" in result.output
        and not any(line.startswith("forward_dynamics") for line in result.output.splitlines())
    )


def test_flags_become_a_config_of_enums(tmp_path, monkeypatch):
    """The CLI maps the string flags to GenerateConfig's enums (a str-valued Enum compares
    equal to its string, so the test checks the types); --method auto is None."""
    from dyngen import pipeline
    from dyngen.derive import Method
    from dyngen.emit.c import Precision, Trigonometry

    seen = []

    def generate(robot, config, stages):
        seen.append(config)
        return {}, {}, []  # no files, no library, no warnings

    monkeypatch.setattr(pipeline, "generate_with_library", generate)
    flags = ["--method", "lagrange", "--precision", "float", "--trig", "nolibm"]
    for args in (flags, [], ["--compile"]):
        result = invoke("generate", PLANAR, "-o", tmp_path, *args)
        assert result.exit_code == 0, result.output
    chosen, default, compiled = seen
    assert compiled.library is True and default.library is False
    assert type(chosen.method) is Method and chosen.method is Method.LAGRANGE
    assert type(chosen.precision) is Precision and chosen.precision is Precision.FLOAT
    assert type(chosen.trig) is Trigonometry and chosen.trig is Trigonometry.NOLIBM
    assert default.method is None
    assert default.precision is Precision.DOUBLE and default.trig is Trigonometry.INLINE
