"""dyngen generate --functions: only the named functions (and their helpers) are written."""

from __future__ import annotations

import re

import numpy as np
from click.testing import CliRunner
from conftest import ROOT, build, load_module, random_state

from dyngen.cli import main
from dyngen.functions import FUNCTION_NAMES

PANDA = ROOT / "robots" / "panda.yaml"
FIRMWARE_SET = ("gravity", "inverse_dynamics", "mass_matrix")


def declared(header: str) -> set[str]:
    return set(re.findall(r"^(?:void|double|float) panda_(\w+)\(", header, flags=re.MULTILINE))


def test_only_the_named_functions_in_c_and_numpy(tmp_path):
    selected, _ = build(PANDA, tmp_path / "some", "gcc", "--functions", ",".join(FIRMWARE_SET))
    full, _ = build(PANDA, tmp_path / "all", "gcc")
    header = (tmp_path / "some" / "panda_dynamics.h").read_text()
    source = (tmp_path / "some" / "panda_dynamics.c").read_text()
    assert declared(header) == set(FIRMWARE_SET)
    everything = declared((tmp_path / "all" / "panda_dynamics.h").read_text())
    tip = [
        "pose_link7",
        "jacobian_link7",
        "jacobian_local_link7",
        "jacobian_dot_qd_link7",
        "control_terms_link7",
    ]
    assert everything == set(FUNCTION_NAMES) | set(tip)
    assert "regressor" not in re.sub(r"/\*.*?\*/", "", source, flags=re.DOTALL)
    left_out = [n for n in FUNCTION_NAMES if n not in FIRMWARE_SET] + tip
    assert f"Left out by dyngen generate --functions: {', '.join(left_out)}." in header
    assert "structurally singular" not in header  # forward_dynamics was left out, not missing
    module = load_module(tmp_path / "some" / "panda_dynamics.py")
    assert {n for n in FUNCTION_NAMES if hasattr(module, n)} == set(FIRMWARE_SET)
    assert ", ".join(left_out) in module.__doc__
    rng = np.random.default_rng(4)
    q, qd, qdd = random_state(rng, 7)
    np.testing.assert_array_equal(selected.mass_matrix(q), full.mass_matrix(q))
    np.testing.assert_array_equal(selected.gravity(q), full.gravity(q))
    np.testing.assert_array_equal(
        selected.inverse_dynamics(q, qd, qdd), full.inverse_dynamics(q, qd, qdd)
    )
    np.testing.assert_allclose(module.gravity(q), full.gravity(q), rtol=1e-12, atol=1e-12)


def test_helpers_only_when_a_function_needs_them(tmp_path):
    result = CliRunner().invoke(
        main,
        ["generate", str(PANDA), "-o", str(tmp_path), "-q", "-t", "c", "--functions", "friction"],
    )
    assert result.exit_code == 0, result.output
    source = (tmp_path / "panda_dynamics.c").read_text()
    assert "panda_friction(" in source and "panda_sincos" not in source


def test_unknown_function_name_is_an_error_with_a_suggestion(tmp_path):
    out = tmp_path / "out"
    result = CliRunner().invoke(
        main, ["generate", str(PANDA), "-o", str(out), "--functions", "gravity,mass_matrx"]
    )
    assert result.exit_code == 1
    assert "unknown function 'mass_matrx' (did you mean 'mass_matrix'?)" in result.output
    assert "nothing was written" in result.output and not out.exists()
    result = CliRunner().invoke(main, ["generate", str(PANDA), "-o", str(out), "--functions", ","])
    assert result.exit_code == 1 and "no function named" in result.output
