"""control_terms_<F>: B, h, the pose T and the Jacobian J of a frame in one generated call.

Its four outputs are held to the separately generated functions (mass_matrix, bias_torques,
pose_<F>, jacobian_<F>: the same expressions, so equal to rounding, 1e-12 relative) in C and
in the NumPy module (one state, batches, the short-batch loop, JAX and CasADi), and to the
independent reference: B, T and J exact to rounding there (1e-10, 1e-12, 1e-10), h from its
fourth-order differences (1e-7). Robots: the bundled cylindrical arm (the quick tier's
case), PUMA 560 (friction, motors), Panda and Stanford arm (prismatic joints), random chains
of both DH conventions with prismatic joints, motors and friction, a random tree in the frame
form and the URDF Panda, each with two frames (the cylindrical arm: its tip).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import (
    ROOT,
    assert_close,
    build,
    compile_shared,
    load_module,
    optional_module,
    run_generate,
    slow_unless_fast,
)

from dyngen.check import CDynamics
from dyngen.derive import Method, derive
from dyngen.functions import FUNCTIONS, frame_functions, generate_functions
from dyngen.load import load_robot
from dyngen.pipeline import frame_symbol
from dyngen.reference import ReferenceRobot, random_robot_yaml

RANDOM = {  # name: (seed, dof, convention)
    "random_standard": (41, 4, "standard"),
    "random_modified": (42, 5, "modified"),
    "random_tree": (43, 5, "frames"),
}
CASES = [  # the quick tier keeps cylindrical3 (a prismatic joint between two revolute ones)
    pytest.param(name, marks=slow_unless_fast(name))
    for name in ("cylindrical3", "puma560", "panda", "stanford", *RANDOM, "panda_urdf")
]


def robot_case(name: str, folder):
    """(robot file, dyngen's extra arguments, reference, frames) of a test case."""
    if name in RANDOM:
        seed, dof, convention = RANDOM[name]
        path = folder / f"{name}.yaml"
        kinds = {"motors": True, "friction": True} if convention != "frames" else {}
        path.write_text(random_robot_yaml(np.random.default_rng(seed), dof, convention, **kinds))
        frames = ["link2", f"link{dof}"]
        return path, ["--prefix", name], ReferenceRobot.from_file(path), frames
    if name == "panda_urdf":
        path = ROOT / "tests" / "data" / "urdf" / "panda.urdf"
        args = ["--tip", "panda_hand", "--prefix", name]
        reference = ReferenceRobot.from_file(path, tip="panda_hand")
        return path, args, reference, ["panda_link4", "panda_hand_tcp"]
    path = ROOT / "robots" / f"{name}.yaml"
    reference = ReferenceRobot.from_file(path)
    return path, ["--prefix", name], reference, ["link2", f"link{reference.dof}"]


@pytest.fixture(scope="module", params=CASES)
def generated(request, tmp_path_factory, bundled):
    if request.param == "cylindrical3":  # the session's build (default options: the tip only)
        lib, module = bundled(request.param)
        return (
            lib,
            module,
            ReferenceRobot.from_file(ROOT / "robots" / "cylindrical3.yaml"),
            ["link3"],
        )
    folder = tmp_path_factory.mktemp(request.param)
    path, args, reference, frames = robot_case(request.param, folder)
    run_generate(path, folder, *args, "--frames", ",".join(frames))
    prefix = args[args.index("--prefix") + 1]
    lib = CDynamics(compile_shared(folder / f"{prefix}_dynamics.c"), prefix, reference.dof)
    return lib, load_module(folder / f"{prefix}_dynamics.py"), reference, frames


def states(n: int, count: int, seed: int = 5):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (count, n)), rng.uniform(-2, 2, (count, n))


def shapes(n: int) -> list[tuple[int, ...]]:
    return [(n, n), (n,), (4, 4), (6, n)]


def separate(lib, symbol: str, q, qd):
    """B, h, T, J of the four separately generated C functions."""
    n = lib.dof
    (pose,) = lib.call(f"pose_{symbol}", [q], [(4, 4)])
    (jac,) = lib.call(f"jacobian_{symbol}", [q], [(6, n)])
    return lib.mass_matrix(q), lib.bias_torques(q, qd), pose, jac


def test_c_equals_the_separate_functions_and_the_reference(generated):
    lib, _, reference, frames = generated
    n = lib.dof
    qs, qds = states(n, 4)
    for frame in frames:
        symbol = frame_symbol(frame)
        for q, qd in zip(qs, qds, strict=True):
            b, h, pose, jac = lib.call(f"control_terms_{symbol}", [q, qd], shapes(n))
            for got, want, what in zip(
                (b, h, pose, jac), separate(lib, symbol, q, qd), "BhTJ", strict=True
            ):
                assert_close(got, want, 1e-12, f"{frame} {what} against the separate function")
            assert_close(b, reference.mass_matrix(q), 1e-10, f"{frame} B")
            assert_close(h, reference.inverse_dynamics(q, qd, np.zeros(n)), 1e-7, f"{frame} h")
            assert_close(pose, reference.frame_pose(frame, q), 1e-12, f"{frame} T")
            assert_close(jac, reference.frame_jacobian(frame, q), 1e-10, f"{frame} J")


def test_numpy_one_state_and_batches_equal_c(generated):
    lib, module, _, frames = generated
    n = lib.dof
    qs, qds = states(n, 40, seed=6)
    for frame in frames:
        symbol = frame_symbol(frame)
        function = getattr(module, f"control_terms_{symbol}")
        c = [lib.call(f"control_terms_{symbol}", [q, qd], shapes(n)) for q, qd in zip(qs, qds)]
        one = function(qs[0], qds[0])
        assert isinstance(one, tuple) and [x.shape for x in one] == shapes(n)
        for got, want in zip(one, c[0], strict=True):
            assert_close(got, want, 1e-12, f"{frame} one state")
        # the kernel (40 states, and as (4, 10)), the loop below 16 states, and qd broadcast
        for args, lead, index in (
            ((qs, qds), (40,), range(40)),
            ((qs.reshape(4, 10, n), qds.reshape(4, 10, n)), (4, 10), range(40)),
            ((qs[:5], qds[:5]), (5,), range(5)),
        ):
            batch = function(*args)
            assert [x.shape for x in batch] == [(*lead, *s) for s in shapes(n)], frame
            for part, name in zip(batch, "BhTJ", strict=True):
                flat = part.reshape(-1, *part.shape[len(lead) :])
                for k in index:
                    want = c[k]["BhTJ".index(name)]
                    assert_close(flat[k], want, 1e-12, f"{frame} {name} batch {lead}")
        empty = function(qs[:0], qds[:0])
        assert [x.shape for x in empty] == [(0, *s) for s in shapes(n)]
        broadcast = function(qs, qds[0])
        for part, want in zip(broadcast, function(qs[7], qds[0]), strict=True):
            assert_close(part[7], want, 1e-15, f"{frame} qd broadcast")


@pytest.mark.slow
def test_one_program_shares_the_work():
    """Each sine and cosine once, and fewer operations than the four programs together, by
    more than their repeated sines and cosines."""
    for name in ("panda", "puma560"):
        robot = load_robot(ROOT / "robots" / f"{name}.yaml").robot
        tip = robot.link_name(len(robot.links) - 1)
        specs = [*FUNCTIONS, *frame_functions(tip, frame_symbol(tip))]
        generated = generate_functions([derive(robot, Method.RECURSIVE)], specs=specs)
        programs = {g.spec.name: g.program for g in generated}
        combined = programs[f"control_terms_{tip}"]
        parts = [
            programs[f] for f in ("mass_matrix", "bias_torques", f"pose_{tip}", f"jacobian_{tip}")
        ]
        assert combined.op_counts["sincos"] == max(p.op_counts["sincos"] for p in parts), name
        total = sum(p.operations for p in parts)
        repeated_trig = sum(p.op_counts["sincos"] for p in parts) - combined.op_counts["sincos"]
        assert combined.operations < total - repeated_trig, name


@pytest.fixture(scope="module")
def panda(tmp_path_factory):
    folder = tmp_path_factory.mktemp("panda_ct")
    return build(ROOT / "robots" / "panda.yaml", folder, "gcc")


@pytest.mark.slow
def test_jax_and_casadi(panda):
    lib, module = panda
    q, qd = (x[0] for x in states(7, 1, seed=8))
    want = lib.call("control_terms_link7", [q, qd], shapes(7))
    jax = optional_module("jax", "jax")
    jax.config.update("jax_enable_x64", True)
    got = jax.jit(module.control_terms_link7)(jax.numpy.asarray(q), jax.numpy.asarray(qd))
    for part, expected in zip(got, want, strict=True):
        assert_close(np.asarray(part), expected, 1e-12, "jax")
    batch = module.control_terms_link7(jax.numpy.asarray(np.stack([q, q])), qd)
    assert [np.shape(x) for x in batch] == [(2, *s) for s in shapes(7)]
    casadi = optional_module("casadi", "casadi")
    x, v = casadi.SX.sym("q", 7), casadi.SX.sym("qd", 7)
    parts = module.control_terms_link7(x, v)
    assert all(isinstance(p, casadi.SX) for p in parts)
    assert [p.shape for p in parts] == [(7, 7), (7, 1), (4, 4), (6, 7)]
    evaluate = casadi.Function("ct", [x, v], list(parts))
    for part, expected in zip(evaluate(q, qd), want, strict=True):
        assert_close(np.array(part).reshape(expected.shape), expected, 1e-12, "casadi")
