"""Shared test helpers: run the real pipeline, compile its C, load its NumPy module."""

from __future__ import annotations

import importlib.util
import itertools
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from dyngen import check
from dyngen.check import STRICT_C_FLAGS, CDynamics  # noqa: F401  (re-exported for the tests)

ROOT = Path(__file__).resolve().parent.parent
ROBOTS = sorted((ROOT / "robots").glob("*.yaml"))
IN_CI = bool(os.environ.get("CI"))

sys.path.insert(0, str(Path(__file__).resolve().parent))


def compilers() -> list[str]:
    """gcc and clang; in CI a missing clang is an error, not a skip (.ci/run installs it)."""
    found = [c for c in ("gcc", "clang") if shutil.which(c)]
    if IN_CI and "clang" not in found:
        raise RuntimeError("clang is required in CI (.ci/run installs it)")
    return found


def require_tools(missing: list[str]) -> None:
    """Skip when optional tools are missing (the reason names their packages); in CI, fail."""
    if missing:
        if IN_CI:
            raise RuntimeError(f"required in CI (.ci/run installs them): {', '.join(missing)}")
        pytest.skip(f"not installed: {', '.join(missing)}")


def run_generate(robot: Path | str, out: Path, *args: str) -> Path:
    """Run ``dyngen generate`` through its Click entry point; returns the output folder."""
    from click.testing import CliRunner

    from dyngen.cli import main

    result = CliRunner().invoke(main, ["generate", str(robot), "-o", str(out), "--quiet", *args])
    assert result.exit_code == 0, result.output
    return out


def compile_shared(source: Path, compiler: str = "gcc", extra: tuple[str, ...] = ()) -> Path:
    """Compile with the strict warning flags (any warning fails) into a uniquely named library."""
    return check.compile_shared(
        source, compiler, extra, source.with_suffix(f".{compiler}{abs(hash(extra))}.so")
    )


def load_module(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem + f"_{abs(hash(str(path)))}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def build(robot: Path | str, out: Path, compiler: str = "gcc", *args: str):
    """Generate both targets for ``robot`` into ``out``; return (CDynamics, numpy module)."""
    from dyngen.load import load_robot

    run_generate(robot, out, *args)
    loaded = load_robot(robot).robot
    prefix = loaded.name
    for a, b in itertools.pairwise(args):
        if a == "--prefix":
            prefix = b
    lib = compile_shared(out / f"{prefix}_dynamics.c", compiler)
    return CDynamics(lib, prefix, loaded.dof), load_module(out / f"{prefix}_dynamics.py")


def assert_close(actual, expected, rtol: float, what: str = "") -> None:
    """max |a − e| ≤ rtol · max(1, max |e|): relative to the quantity's scale."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = max(1.0, float(np.max(np.abs(expected))))
    err = float(np.max(np.abs(actual - expected)))
    assert err <= rtol * scale, (
        f"{what}: error {err:.3e} > {rtol:.1e} x scale {scale:.3g}\n{actual}\n{expected}"
    )


def random_state(rng: np.random.Generator, dof: int):
    return rng.uniform(-np.pi, np.pi, dof), rng.uniform(-2, 2, dof), rng.uniform(-3, 3, dof)


@pytest.fixture(params=ROBOTS, ids=[p.stem for p in ROBOTS])
def robot_path(request) -> Path:
    return request.param


def reference_standard_parameters(reference) -> np.ndarray:
    """π from the definitions: per link [m, m c, I_O (xx, xy, xz, yy, yz, zz)], then per joint
    [k_r² I_m, F_v, F_c⁺, F_c⁻]; I_O = I_C + m(‖c‖² 1 − c cᵀ)."""
    links, joints = [], []
    for link in reference.links:
        m, c, i_c = link.mass, np.asarray(link.com), np.asarray(link.inertia)
        i_o = i_c + m * (c @ c * np.eye(3) - np.outer(c, c))
        links += [m, *(m * c), i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]]
        joints += [
            link.gear_ratio**2 * link.motor_inertia,
            link.viscous,
            link.coulomb_pos,
            link.coulomb_neg,
        ]
    return np.array(links + joints)
