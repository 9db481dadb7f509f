"""The generated C run on the target: QEMU's mps2-an386 (Cortex-M4F), compared with the host.

Float and double builds of robots with revolute and prismatic joints, every function, at
random states, against the host's double build of the same robot at the same (target-rounded)
inputs: float within 1e-5 and double within 1e-12, relative to max(1, max |host|).
"""

from __future__ import annotations

import subprocess

import numpy as np
import pytest
from conftest import ROOT, assert_close, compile_shared, require_tools, run_generate
from firmware import harness

from dyngen.check import CORTEX_M4F_FLAGS, CDynamics
from dyngen.load import load_robot

TOLERANCE = {"float": 1e-5, "double": 1e-12}
STATES = 3


def target_states(dof: int, real: str, seed: int = 0) -> list[dict[str, list[float]]]:
    rng = np.random.default_rng(seed)
    return [
        {
            name: harness.round_inputs(rng.uniform(-lim, lim, dof), real)
            for name, lim in (("q", np.pi), ("qd", 2.0), ("qdd", 3.0), ("tau", 20.0))
        }
        for _ in range(STATES)
    ]


def host_outputs(robot, folder, prototypes, states):
    """Every function at every state from the host's double build (gcc -O1, strict flags)."""
    run_generate(robot, folder, "--target", "c")
    name = load_robot(robot).robot.name
    code = CDynamics(
        compile_shared(folder / f"{name}_dynamics.c"), name, load_robot(robot).robot.dof
    )

    def call(f, state):
        inputs = [state[a] for a, _ in f.inputs]
        if not f.outputs:  # a scalar
            return code._call(f.name, inputs, None)
        return np.concatenate(code.call(f.name, inputs, [(n,) for _, n in f.outputs]))

    return {(f.name, s): call(f, state) for f in prototypes for s, state in enumerate(states)}


@pytest.mark.parametrize("precision", ["float", "double"])
@pytest.mark.parametrize("robot", ["panda", "puma560", "stanford", "cylindrical3"])
def test_target_matches_host(robot, precision, tmp_path):
    require_tools(harness.missing_tools())
    path = ROOT / "robots" / f"{robot}.yaml"
    target = tmp_path / "target"
    run_generate(path, target, "--target", "c", "--precision", precision)
    name = load_robot(path).robot.name
    prototypes = harness.prototypes((target / f"{name}_dynamics.h").read_text(), name)
    assert {"mass_matrix", "gravity", "inverse_dynamics", "regressor"} <= {
        f.name for f in prototypes
    }
    states = target_states(load_robot(path).robot.dof, precision)
    driver = harness.driver_source(name, precision, prototypes, states)
    elf = harness.build(target, name, driver, CORTEX_M4F_FLAGS, ("DYN_RESULTS",))
    got = harness.results(harness.run(elf, timeout=120), precision)
    expected = host_outputs(path, tmp_path / "host", prototypes, states)
    assert set(got) == set(expected)
    for key, value in expected.items():
        assert np.all(np.isfinite(got[key])), key
        assert_close(got[key], value, TOLERANCE[precision], f"{robot} {precision} {key}")


def test_timing_run_counts_instructions(tmp_path):
    """The -icount timing of the Panda's float build: positive, ordered as the work is (the
    mass matrix is a part of tau, the libm fallback of huge angles costs more), stack painted."""
    require_tools(harness.missing_tools())
    path = ROOT / "robots" / "panda.yaml"
    run_generate(path, tmp_path, "--target", "c", "--precision", "float")
    prototypes = harness.prototypes((tmp_path / "panda_dynamics.h").read_text(), "panda")
    states = target_states(7, "float")
    states.append({**states[0], "q": [2.0e4 + i for i in range(7)]})
    driver = harness.driver_source("panda", "float", prototypes, states, (0, len(states) - 1))
    elf = harness.build(tmp_path, "panda", driver, CORTEX_M4F_FLAGS, ("DYN_TIME",))
    t = harness.timings(harness.run(elf, timeout=120))
    huge = len(states) - 1
    assert 0 < t[("friction", 0)].instructions < t[("mass_matrix", 0)].instructions
    assert t[("mass_matrix", 0)].instructions < t[("inverse_dynamics", 0)].instructions
    assert t[("inverse_dynamics", huge)].instructions > 2 * t[("inverse_dynamics", 0)].instructions
    assert t[("friction", 0)].stack == 0  # a leaf without a frame: the painting adds nothing
    assert 0 < t[("mass_matrix", 0)].stack < t[("mass_matrix", huge)].stack
    # the call graph's bound (frame + the sincos helper's frame) is what a call really touches
    graph = harness.call_graph_stack(tmp_path / "app_dyn.ci")
    frames = static_frames(tmp_path / "app_dyn.su")
    for name in ("mass_matrix", "gravity", "inverse_dynamics", "coriolis_matrix"):
        depth, external = graph[f"panda_{name}"]
        assert depth > frames[f"panda_{name}"] and set(external) == {"sinf", "cosf"}
        assert depth == t[(name, 0)].stack, name


def static_frames(su_file) -> dict[str, int]:
    from dyngen.check import stack_usage

    return {name: size for name, (size, _) in stack_usage(su_file).items()}


def linked_symbols(elf) -> set[str]:
    out = subprocess.run(
        ["arm-none-eabi-nm", str(elf)], capture_output=True, text=True, check=True
    ).stdout
    return {line.split()[-1] for line in out.splitlines() if line.strip()}


@pytest.mark.parametrize("precision", ["float", "double"])
def test_nolibm_links_no_trigonometry_and_is_right_for_huge_angles(precision, tmp_path):
    """--trig nolibm on the target: arm-none-eabi-nm finds no sin/cos (the inline build, the
    control, links them for its fallback), and huge angles (|q| up to 1e30 rad) agree with the
    host double build, whose fallback is glibc's sin and cos."""
    require_tools(harness.missing_tools())
    path = ROOT / "robots" / "panda.yaml"
    big = [2.0e4, -3.0e5, 7.0e8, 1.0e12, -4.0e17, 3.0e25, 1.0e30]
    states = target_states(7, precision)
    states = [{**state, "q": harness.round_inputs(big, precision)} for state in states[:2]]
    found = {}
    for trig in ("nolibm", "inline"):
        folder = tmp_path / trig
        run_generate(path, folder, "--target", "c", "--precision", precision, "--trig", trig)
        prototypes = harness.prototypes((folder / "panda_dynamics.h").read_text(), "panda")
        driver = harness.driver_source("panda", precision, prototypes, states)
        elf = harness.build(folder, "panda", driver, CORTEX_M4F_FLAGS, ("DYN_RESULTS",))
        found[trig] = linked_symbols(elf)
        if trig == "nolibm":
            got = harness.results(harness.run(elf, timeout=120), precision)
    trig_functions = {"sin", "cos", "sinf", "cosf", "__kernel_sin", "__ieee754_rem_pio2"}
    assert (
        {"sinf", "cosf"} & found["inline"]
        if precision == "float"
        else {"sin", "cos"} & found["inline"]
    )
    assert not trig_functions & found["nolibm"], trig_functions & found["nolibm"]
    expected = host_outputs(path, tmp_path / "host", prototypes, states)
    for key, value in expected.items():
        assert_close(got[key], value, TOLERANCE[precision], f"panda nolibm {precision} {key}")


@pytest.mark.parametrize("robot", ["panda", "puma560"])
def test_nolibm_instructions_do_not_depend_on_the_angle(robot, tmp_path):
    """--trig nolibm in float on the target: every function executes the same number of
    instructions at q = 0.3 + 0.1 i rad, at q = 2e5 + i (beyond the fast range, where the
    inline sincos calls libm) and at q = 1e30 (1 + 0.1 i), at the largest floats, and at a
    mix of tiny, negative, huge, infinite and NaN angles. -icount counts 1000 calls in SysTick
    ticks of about 40 instructions: each timing is within 2 ticks (the timer's phase at both
    ends of the calls and of the empty calls subtracted), so two timings of equal counts differ
    by at most 4 ticks, 0.16 instructions per call, and one instruction per call more shows as
    at least 0.84; the tolerance of 0.5 tells them apart. (With 100 calls, as the other timings
    take, the same phase error is 1.6 instructions per call: this test failed now and then.)"""
    require_tools(harness.missing_tools())
    path = ROOT / "robots" / f"{robot}.yaml"
    run_generate(path, tmp_path, "--target", "c", "--precision", "float", "--trig", "nolibm")
    prototypes = harness.prototypes((tmp_path / f"{robot}_dynamics.h").read_text(), robot)
    dof = load_robot(path).robot.dof
    base = target_states(dof, "float")[0]
    mix = [1e-30, -2.0e5, 3.0e38, float("inf"), float("nan"), -1.0e30, -0.0]
    angles = [
        [0.3 + 0.1 * i for i in range(dof)],
        [2.0e5 + i for i in range(dof)],
        [1.0e30 * (1 + 0.1 * i) for i in range(dof)],
        [(-1) ** i * 3.4e38 for i in range(dof)],
        mix[:dof],
    ]
    states = [{**base, "q": harness.round_inputs(q, "float")} for q in angles]
    driver = harness.driver_source(
        robot, "float", prototypes, states, tuple(range(len(states))), calls=1000
    )
    elf = harness.build(tmp_path, robot, driver, CORTEX_M4F_FLAGS, ("DYN_TIME",))
    t = harness.timings(harness.run(elf, timeout=120))
    for f in prototypes:
        counts = [t[(f.name, s)].instructions for s in range(len(states))]
        assert max(counts) - min(counts) < 0.5, (f.name, counts)
    # counted, not zero: tau computes B's work and more
    assert 0 < t[("mass_matrix", 0)].instructions < t[("inverse_dynamics", 0)].instructions
