"""Issue 19: what a new user trips over (singular robots, interrupted writes, unit mistakes,
messages and output). Each test runs the real CLI."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner
from conftest import ROOT

from dyngen.cli import main

TEST_ROBOTS = ROOT / "tests" / "robots"
SINGULAR = [TEST_ROBOTS / "ur3_point_mass.yaml", TEST_ROBOTS / "ur5_point_mass.yaml"]
PLANAR = ROOT / "robots" / "planar2r.yaml"
PUMA = ROOT / "robots" / "puma560.yaml"


def invoke(*args):
    return CliRunner().invoke(main, list(map(str, args)))


# -- bug 1: forward dynamics of a structurally singular B --------------------------------


@pytest.mark.parametrize("method", ["auto", "lagrange", "recursive"])
@pytest.mark.parametrize("robot", SINGULAR, ids=lambda p: p.stem)
def test_singular_robot_has_no_forward_dynamics_on_any_route(tmp_path, robot, method):
    result = invoke("generate", robot, "-o", tmp_path, "--method", method)
    assert result.exit_code == 0, result.output
    assert "forward_dynamics is left out" in result.output
    files = {p.suffix: p.read_text() for p in tmp_path.iterdir()}
    assert set(files) == {".c", ".h", ".py"}
    for text in files.values():
        assert "forward_dynamics(" not in text
    why = "No forward_dynamics: B(q) is structurally singular: joint 6 moves no inertia"
    assert why in files[".h"] and why in files[".py"]


def test_regular_robot_keeps_forward_dynamics(tmp_path):
    assert invoke("generate", PUMA, "-o", tmp_path, "-q").exit_code == 0
    assert "puma560_forward_dynamics(" in (tmp_path / "puma560_dynamics.h").read_text()
    assert "def forward_dynamics(" in (tmp_path / "puma560_dynamics.py").read_text()


@pytest.mark.parametrize("robot", SINGULAR, ids=lambda p: p.stem)
def test_check_passes_on_a_singular_robot(robot):
    result = invoke("check", robot, "--states", "3")
    assert result.exit_code == 0 and "PASS" in result.output, result.output
    assert not any(line.startswith("forward_dynamics") for line in result.output.splitlines())


# -- check: regressors and --json ---------------------------------------------------------


def test_check_compares_the_regressors_and_prints_json():
    result = CliRunner().invoke(
        main, ["check", str(PUMA), "--states", "3", "--seed", "7", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["passed"] is True and data["states"] == 3
    for name in ("regressor", "base_regressor", "forward_dynamics", "mass_matrix"):
        entry = data["functions"][name]
        assert (
            isinstance(entry["worst_error"], float) and entry["worst_error"] <= entry["tolerance"]
        )


def test_check_fails_when_the_regressor_is_wrong(monkeypatch):
    import dyngen.check

    real = dyngen.check.standard_parameters_of

    def off_by_one_percent(reference):
        pi = real(reference)
        pi[20] *= 1.01  # the mass of link 3, which the prismatic joint 3 lifts
        return pi

    monkeypatch.setattr(dyngen.check, "standard_parameters_of", off_by_one_percent)
    result = invoke("check", ROOT / "robots" / "stanford.yaml", "--states", "3")
    assert result.exit_code == 1
    assert [
        line.split()[-1] for line in result.output.splitlines() if line.startswith("regressor")
    ] == ["FAIL"]
