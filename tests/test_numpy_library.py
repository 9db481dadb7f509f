"""The NumPy module with its compiled library (``dyngen generate --compile``, issue 15).

The library runs the generated C for every NumPy call; these tests hold it to the module
computing with NumPy (``use_library(False)``), whose values tests/test_dynamics.py and
tests/test_numpy_batched.py hold to the independent reference, and check that batches through
it equal the loop of single calls as they must without it. A library that does not belong to
its module is refused, a compiler that fails leaves nothing behind.
"""

from __future__ import annotations

import inspect
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import (
    ROBOTS,
    ROOT,
    STRICT_C_FLAGS,
    load_module,
    optional_module,
    require_tool,
    robot_params,
)
from test_numpy_batched import check_batches, functions, states

from dyngen.emit import library
from dyngen.frontend import load_robot_file as load_robot
from dyngen.testing import random_robot_yaml

# Library against NumPy, relative to the quantity's scale: the same operations in the same
# order, but the C's own sincos (a few ulp of libm's) and the C compiler's rounding of
# constants folded differently; measured at most 3e-15 on the bundled robots.
RTOL = 1e-13


def generate(path, out, *args, env=None):
    """``dyngen generate PATH -t numpy --compile -o OUT`` in a subprocess (the compiler's
    environment is the test's); the completed process."""
    return subprocess.run(
        [sys.executable, "-m", "dyngen", "generate", str(path), "-o", str(out), "-q", *args],
        capture_output=True,
        text=True,
        env=env,
    )


def compiled_module(path, out, *args):
    require_tool("gcc")
    proc = generate(path, out, "--target", "numpy", "--compile", *args)
    assert proc.returncode == 0, proc.stderr
    module = load_module(out / f"{load_robot(path).robot.name}_dynamics.py")
    assert str(out / library.library_name(load_robot(path).robot.name)) == module.LIBRARY
    return module


def assert_library_equals_numpy(module, seed, lead=(30,), **kwargs):
    """Every function, one state and a batch: the library's values equal NumPy's."""
    rng = np.random.default_rng(seed)
    for name, function, names in functions(module):
        for shape in ((), lead):
            args = states(rng, module, names, shape)
            assert module.use_library(True) is True
            with_library = np.asarray(function(*args, **kwargs))
            module.use_library(False)
            with_numpy = np.asarray(function(*args, **kwargs))
            module.use_library(True)
            values = [with_library]
            if not shape and not kwargs:  # one state through <name>_one, whichever path the
                # module takes for it (Python floats below its threshold)
                spec = getattr(module, "_" + name.upper())
                extra = (module.DEFAULT_PARAMS,) if len(spec.inputs) > len(args) else ()
                single = spec.compiled((*args, *extra))
                values.append(np.asarray(single).reshape(with_numpy.shape))
            for value in values:
                assert value.shape == with_numpy.shape, name
                scale = max(1.0, float(np.max(np.abs(with_numpy))))
                err = float(np.max(np.abs(value - with_numpy)))
                assert err <= RTOL * scale, f"{name} {shape}: {err:.2e} (scale {scale:.3g})"


@pytest.fixture(scope="module", params=robot_params())
def bundled(request, tmp_path_factory):
    return compiled_module(request.param, tmp_path_factory.mktemp(request.param.stem))


def test_bundled_library_equals_numpy(bundled):
    assert_library_equals_numpy(bundled, 1)
    chosen = {
        name: getattr(bundled, "_" + name.upper()).single_c for name, _, _ in functions(bundled)
    }
    if bundled.DOF >= 6:  # both paths are taken (small robots' functions all stay in Python)
        assert chosen["regressor"] and not chosen["potential_energy"], chosen


def test_bundled_batches_through_the_library_equal_single_calls(bundled):
    check_batches(bundled, 2)


def test_batches_are_c_ordered_and_broadcast(bundled):
    rng = np.random.default_rng(3)
    n = bundled.DOF
    B = bundled.mass_matrix(rng.uniform(-3, 3, (5, n)))
    assert B.flags.c_contiguous and B.shape == (5, n, n)
    q = rng.uniform(-3, 3, (4, 1, n))
    qd = rng.uniform(-2, 2, (1, 6, n))
    qdd = rng.uniform(-2, 2, n)
    tau = bundled.inverse_dynamics(q, qd, qdd)
    bundled.use_library(False)
    expected = bundled.inverse_dynamics(q, qd, qdd)
    bundled.use_library(True)
    assert tau.shape == (4, 6, n)
    assert np.max(np.abs(tau - expected)) <= RTOL * max(1.0, np.max(np.abs(expected)))
    # a strided view (not contiguous) is read correctly, a non-float dtype converted
    wide = rng.uniform(-3, 3, (7, 2 * n))
    assert np.array_equal(bundled.gravity(wide[:, ::2]), bundled.gravity(wide[:, ::2].copy()))
    assert np.array_equal(
        bundled.gravity(np.ones((3, n), dtype=np.int32)), bundled.gravity(np.ones((3, n)))
    )


def test_nan_propagates_through_the_library(bundled):
    rng = np.random.default_rng(4)
    for name, function, names in functions(bundled):
        args = states(rng, bundled, names, (20,))
        for a in args:
            a[3] = np.nan
        batch = function(*args)
        bundled.use_library(False)
        expected = function(*args)
        bundled.use_library(True)
        assert np.array_equal(np.isnan(batch), np.isnan(expected)), name


@pytest.mark.slow
@pytest.mark.parametrize("convention", ["standard", "modified"])
def test_random_robot_with_everything(convention, tmp_path):
    """Parameters (broadcast over payloads), motors, friction, the derivatives and frames."""
    path = tmp_path / "random.yaml"
    rng = np.random.default_rng(41)
    path.write_text(
        random_robot_yaml(rng, 4, convention, motors=True, friction=True, parameters=True)
    )
    module = compiled_module(path, tmp_path, "--derivatives")
    assert "inverse_dynamics_derivatives" in [name for name, _, _ in functions(module)]
    assert_library_equals_numpy(module, 5)
    params = module.DEFAULT_PARAMS * rng.uniform(0.5, 1.5, (12, len(module.PARAM_NAMES)))
    assert_library_equals_numpy(module, 6, lead=(12,), params=params)
    check_batches(module, 7)  # the pairs too (joined by test_numpy_batched.functions)


def test_a_library_of_another_module_is_refused(tmp_path):
    """Regenerating the module without --compile leaves the old library: the module warns
    and computes with NumPy, giving the right values."""
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    compiled_module(robot, tmp_path)
    proc = generate(robot, tmp_path, "--target", "numpy", "--functions", "gravity,mass_matrix")
    assert proc.returncode == 0, proc.stderr
    with pytest.warns(RuntimeWarning, match="was built for another version of this module"):
        module = load_module(tmp_path / "planar2r_dynamics.py")
    assert module.LIBRARY is None and module.use_library(True) is False
    fresh = compiled_module(robot, tmp_path / "fresh", "--functions", "gravity,mass_matrix")
    q = np.array([0.3, -1.1])
    assert np.max(np.abs(module.mass_matrix(q) - fresh.mass_matrix(q))) <= 1e-13


def test_a_library_that_is_not_dyngen_s_is_refused(tmp_path):
    gcc = require_tool("gcc")
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    assert generate(robot, tmp_path, "-t", "numpy").returncode == 0
    (tmp_path / "other.c").write_text("int other(void) { return 1; }\n")
    name = library.library_name("planar2r")
    subprocess.run([gcc, "-shared", "-fPIC", "other.c", "-o", name], cwd=tmp_path, check=True)
    with pytest.warns(RuntimeWarning, match="is not usable"):
        module = load_module(tmp_path / "planar2r_dynamics.py")
    assert module.LIBRARY is None
    (tmp_path / name).unlink()  # not overwritten: this process maps it (SIGBUS on a change)
    (tmp_path / name).write_text("not a library\n")
    with pytest.warns(RuntimeWarning, match="is not usable"):
        assert load_module(tmp_path / "planar2r_dynamics.py").LIBRARY is None


def test_numpy_only_environment_and_no_library(tmp_path, monkeypatch):
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    compiled_module(robot, tmp_path)
    monkeypatch.setenv("DYNGEN_NUMPY_ONLY", "1")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_module(tmp_path / "planar2r_dynamics.py").LIBRARY is None
    monkeypatch.setenv("DYNGEN_NUMPY_ONLY", "0")  # off, as "" and "false"
    assert load_module(tmp_path / "planar2r_dynamics.py").LIBRARY is not None
    monkeypatch.delenv("DYNGEN_NUMPY_ONLY")
    (tmp_path / library.library_name("planar2r")).unlink()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no library: silent
        assert load_module(tmp_path / "planar2r_dynamics.py").LIBRARY is None


def test_the_id_covers_the_module_and_the_library_s_c(tmp_path, monkeypatch):
    """The id is the hash of the module's text and of the library's C sources: a change to
    the C alone (the printer, the batch loops) changes it too, so an old library is refused."""
    from dyngen import pipeline

    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    module = compiled_module(robot, tmp_path)
    text = (tmp_path / "planar2r_dynamics.py").read_text()
    assert library.read_id(text) == module._LIBRARY_ID
    placeholder = text.replace(module._LIBRARY_ID, library.ID_PLACEHOLDER)
    loaded = load_robot(robot).robot
    unit = pipeline.code_unit(loaded, pipeline.GenerateConfig())
    assert library.library_id(placeholder, library.sources(unit)) == module._LIBRARY_ID
    original = library.sources
    monkeypatch.setattr(
        library,
        "sources",
        lambda u, i=library.ID_PLACEHOLDER: {
            **original(u, i),
            "extra.c": "/* a change to the C only */\n",
        },
    )
    changed = pipeline.generate(loaded, pipeline.GenerateConfig(targets=(pipeline.Target.NUMPY,)))[
        0
    ]
    other = library.read_id(changed["planar2r_dynamics.py"])
    assert other != module._LIBRARY_ID
    assert changed["planar2r_dynamics.py"].replace(other, "") == text.replace(
        module._LIBRARY_ID, ""
    )


def test_frame_names_cannot_clash_with_the_library_s_entries(tmp_path):
    """A frame named tool_one gives pose_tool_one in the header; the library's entries are
    one_<name> and batch_<name>, so both frames build."""
    path = tmp_path / "arm.yaml"
    robot = (ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]).read_text()
    path.write_text(
        robot + "frames:\n  tool: {parent: link2, xyz: [0.1, 0, 0]}\n"
        "  tool_one: {parent: link2, xyz: [0.2, 0, 0]}\n"
    )
    module = compiled_module(path, tmp_path, "--frames", "tool,tool_one")
    q = np.array([0.3, -0.4])
    T = module.pose_tool_one(q)
    module.use_library(False)
    assert np.allclose(T, module.pose_tool_one(q), rtol=0, atol=1e-14)
    assert abs(T[0, 3] - module.pose_tool(q)[0, 3]) > 1e-3


def test_library_source_is_warning_free_under_the_strict_flags(tmp_path):
    """Under -Wall -Wextra -Wpedantic -Werror: the prismatic cylindrical3, and planar2r with
    gravity normal to its plane, every frame and the derivatives, so that whole outputs are
    structural zeros the library leaves unwritten (G, the potential energy, parts of the
    derivatives and of the frames' functions) and their parameters go unused."""
    require_tool("gcc")
    env = {**os.environ, "CFLAGS": " ".join((*STRICT_C_FLAGS, "-O1"))}
    robot = ROBOTS[[p.stem for p in ROBOTS].index("cylindrical3")]
    proc = generate(robot, tmp_path, "--compile", env=env)
    assert proc.returncode == 0 and not proc.stderr, proc.stderr
    assert (tmp_path / library.library_name("cylindrical3")).is_file()
    flat = tmp_path / "flat" / "planar2r.yaml"
    flat.parent.mkdir()
    text = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")].read_text()
    flat.write_text(text.replace("gravity: [0, -9.81, 0]", "gravity: [0, 0, -9.81]", 1))
    args = ("--compile", "--derivatives", "--frames", "link1,link2")
    proc = generate(flat, flat.parent, *args, env=env)
    assert proc.returncode == 0 and not proc.stderr, proc.stderr
    module = load_module(flat.parent / "planar2r_dynamics.py")
    assert module.LIBRARY and module.potential_energy(np.array([0.3, 0.2])) == 0.0
    assert not module.gravity(np.array([[0.3, 0.2]] * 3)).any()


@pytest.mark.parametrize(
    "cc, message",
    [
        ("false", r"false -std=c99 .* failed \(exit status 1\)"),
        ("no-such-cc", "CC='no-such-cc' is not an executable"),
    ],
    ids=["fails", "missing"],
)
def test_a_failing_compiler_writes_nothing(cc, message, tmp_path):
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    out = tmp_path / "out"
    proc = generate(
        robot, out, "--compile", "--depfile", str(tmp_path / "deps.d"), env={**os.environ, "CC": cc}
    )
    assert proc.returncode == 1
    assert "--compile: the library does not build here" in proc.stderr
    assert re.search(message, proc.stderr), proc.stderr
    assert "nothing was written" in proc.stderr
    assert not out.exists() and not (tmp_path / "deps.d").exists()
    assert not list(tmp_path.rglob("*dyngen-library*"))


@pytest.mark.parametrize(
    "args, message",
    [
        (("--target", "c", "--compile"), "--compile builds the NumPy module's library"),
        (("--compile", "--check"), "--check compares text outputs only"),
    ],
    ids=["without-numpy", "with-check"],
)
def test_compile_usage_errors(args, message, tmp_path):
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    proc = generate(robot, tmp_path / "out", *args)
    assert proc.returncode == 2 and message in proc.stderr, proc.stderr
    assert not (tmp_path / "out").exists()


def test_depfile_names_the_library(tmp_path):
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    require_tool("gcc")
    proc = generate(robot, tmp_path, "--compile", "--depfile", str(tmp_path / "deps.d"))
    assert proc.returncode == 0, proc.stderr
    rule = (tmp_path / "deps.d").read_text().splitlines()[0]
    assert library.library_name("planar2r") in rule and "planar2r_dynamics.py" in rule


def test_jax_and_casadi_values_bypass_the_library(tmp_path):
    jnp = optional_module("jax.numpy", "jax")
    casadi = optional_module("casadi", "casadi")
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    module = compiled_module(robot, tmp_path)
    q = np.array([0.4, -0.7])
    B = module.mass_matrix(q)
    assert type(module.mass_matrix(jnp.asarray(q))).__module__.startswith("jax")
    with pytest.raises(ValueError, match="mass_matrix: out= takes NumPy arrays, not JAX or CasADi"):
        module.mass_matrix(jnp.asarray(q), out=np.empty((2, 2)))
    x = casadi.SX.sym("x", 2)
    symbolic = module.mass_matrix(x)
    assert isinstance(symbolic, casadi.SX)
    assert np.allclose(np.array(casadi.Function("B", [x], [symbolic])(q)), B, rtol=1e-12)


@pytest.mark.parametrize("with_library", [True, False], ids=["library", "numpy"])
def test_out_receives_the_result_in_place(with_library, tmp_path):
    """out=: the result written into a preallocated array (the library writes straight into
    it; NumPy computes and copies), the same values as without it; a wrong array is refused
    with its shape named; functions returning tuples take no out."""
    robot = ROBOTS[[p.stem for p in ROBOTS].index("cylindrical3")]
    module = compiled_module(robot, tmp_path)
    module.use_library(with_library)
    rng = np.random.default_rng(8)
    n = module.DOF
    for name, _, names in functions(module):
        function = getattr(module, name)
        if "out" not in inspect.signature(function).parameters:
            assert isinstance(function(*states(rng, module, names, ())), tuple), name
            continue
        for lead in ((), (4,), (2, 3)):
            args = states(rng, module, names, lead)
            expected = np.asarray(function(*args))
            out = np.full(expected.shape, np.nan)
            assert function(*args, out=out) is out, name
            assert np.array_equal(out, expected), name
    q = rng.uniform(-1, 1, (5, n))
    for wrong, why in (
        (
            np.empty((5, n, n + 1)),
            rf"shape \(5, {n}, {n}\); got float64 of shape \(5, {n}, {n + 1}\)",
        ),
        (np.empty((5, n, n), dtype=np.float32), ".*got float32"),
        (np.empty((5, n, 2 * n))[:, :, ::2], ".*not C-contiguous"),
        ([[0.0] * n] * n, ".*got a list"),
    ):
        with pytest.raises(
            ValueError,
            match="mass_matrix: out must be a writeable C-contiguous float64 array of " + why,
        ):
            module.mass_matrix(q, out=wrong)
    frozen = np.empty((5, n, n))
    frozen.flags.writeable = False
    with pytest.raises(ValueError, match="read-only"):
        module.mass_matrix(q, out=frozen)
    # an ndarray subclass (a log written straight to disk) is an array too
    disk = np.memmap(tmp_path / "B.bin", dtype=np.float64, mode="w+", shape=(5, n, n))
    assert np.array_equal(module.mass_matrix(q, out=disk), module.mass_matrix(q))
    # out overlapping an input: computed apart, then copied (the C reads while it writes)
    state = rng.uniform(-1, 1, (6, n))
    expected = module.gravity(state[:-1].copy())
    assert np.array_equal(module.gravity(state[:-1], out=state[1:]), expected)


def test_a_public_urdf_through_the_library(tmp_path):
    """The UR5 of example-robot-data (tests/data/urdf), a robot nobody here wrote: every
    function through the library equals NumPy's, one state and a batch."""
    module = compiled_module(ROOT / "tests" / "data" / "urdf" / "ur5.urdf", tmp_path)
    assert_library_equals_numpy(module, 11)


@pytest.mark.parametrize(
    "machine, flags, expected",
    [
        ("x86_64", "fpu sse2 avx avx2 fma bmi2", library.X86_VECTOR_FLAGS),
        ("AMD64", "avx2 fma", library.X86_VECTOR_FLAGS),
        ("x86_64", "fpu sse2 avx fma", ()),  # no AVX2 (Sandy Bridge's AVX only)
        ("x86_64", "fpu sse2 avx avx2", ()),  # no FMA
        ("aarch64", "fp asimd", ()),  # FMA is in the base ISA there; nothing to add
    ],
)
def test_vector_flags_follow_the_building_cpu(machine, flags, expected):
    cpuinfo = f"processor\t: 0\nvendor_id\t: x\nflags\t\t: {flags}\n\nprocessor\t: 1\n"
    assert library.vector_flags(machine, cpuinfo) == expected
    assert library.vector_flags(machine, "processor\t: 0\n") == ()  # no flags line: portable


def test_the_library_uses_the_vector_instructions_this_cpu_has(tmp_path, monkeypatch):
    """Built here with AVX2 and FMA if this CPU has them: the generated fma() calls are then
    single instructions (vfmadd) in the library, which reports this CPU as able to run it."""
    objdump = require_tool("objdump")
    monkeypatch.delenv("CFLAGS", raising=False)  # the default build, whatever the caller's
    module = compiled_module(ROBOTS[[p.stem for p in ROBOTS].index("puma560")], tmp_path)
    text = subprocess.run(
        [objdump, "-d", module.LIBRARY], capture_output=True, text=True, check=True
    ).stdout
    assert ("vfmadd" in text) == bool(library.vector_flags()), library.vector_flags()
    assert module._LIB.puma560_library_cpu() == 1


def test_a_library_for_a_cpu_this_one_is_not_is_refused(tmp_path):
    """A library whose CPU check fails (built elsewhere with instructions this CPU lacks):
    the module warns and computes with NumPy, before it calls anything else in it."""
    gcc = require_tool("gcc")
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    assert generate(robot, tmp_path, "-t", "numpy").returncode == 0
    identifier = library.read_id((tmp_path / "planar2r_dynamics.py").read_text())
    (tmp_path / "other.c").write_text(
        "int planar2r_library_cpu(void) { return 0; }\n"
        f'const char *planar2r_library_id(void) {{ return "{identifier}"; }}\n'
    )
    name = library.library_name("planar2r")
    subprocess.run([gcc, "-shared", "-fPIC", "other.c", "-o", name], cwd=tmp_path, check=True)
    with pytest.warns(RuntimeWarning, match="compiled for instructions this CPU lacks .* rebuild"):
        module = load_module(tmp_path / "planar2r_dynamics.py")
    assert module.LIBRARY is None
    assert module.gravity(np.array([0.3, -0.2])).shape == (2,)


def test_the_library_s_own_cpu_check_answers_for_this_cpu(tmp_path):
    """Built with AVX-512 (CFLAGS=-mavx512f), the library's own <prefix>_library_cpu()
    answers for the CPU it runs on: on one without AVX-512 (this machine) the module warns
    and computes with NumPy; on one with it, the library loads."""
    import platform

    if platform.machine().lower() not in ("x86_64", "amd64"):  # nothing to build: no AVX
        assert library.vector_flags() == ()
        return
    require_tool("gcc")
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    env = {**os.environ, "CFLAGS": "-mavx512f"}
    proc = generate(robot, tmp_path, "-t", "numpy", "--compile", env=env)
    assert proc.returncode == 0, proc.stderr
    info = Path("/proc/cpuinfo")
    if info.exists() and "avx512f" in info.read_text().split():
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            module = load_module(tmp_path / "planar2r_dynamics.py")
        assert module.LIBRARY and module._LIB.planar2r_library_cpu() == 1
    else:
        with pytest.warns(RuntimeWarning, match="compiled for instructions this CPU lacks"):
            module = load_module(tmp_path / "planar2r_dynamics.py")
        assert module.LIBRARY is None
    assert module.mass_matrix(np.array([0.3, -0.2])).shape == (2, 2)


def test_a_library_of_an_earlier_dyngen_asks_for_a_rebuild(tmp_path):
    """A library without the CPU check (built by an earlier dyngen): refused as another
    version's, with the rebuild advice."""
    gcc = require_tool("gcc")
    robot = ROBOTS[[p.stem for p in ROBOTS].index("planar2r")]
    assert generate(robot, tmp_path, "-t", "numpy").returncode == 0
    identifier = library.read_id((tmp_path / "planar2r_dynamics.py").read_text())
    (tmp_path / "old.c").write_text(
        f'const char *planar2r_library_id(void) {{ return "{identifier}"; }}\n'
    )
    name = library.library_name("planar2r")
    subprocess.run([gcc, "-shared", "-fPIC", "old.c", "-o", name], cwd=tmp_path, check=True)
    with pytest.warns(RuntimeWarning, match="built for another version of this module"):
        assert load_module(tmp_path / "planar2r_dynamics.py").LIBRARY is None


def test_single_states_in_threads_at_once(tmp_path):
    """One state goes through a buffer taken from the function's free list: threads calling
    at once (ctypes lets go of the GIL during the call) never share one, so every result is
    its own state's."""
    import threading

    module = compiled_module(ROBOTS[[p.stem for p in ROBOTS].index("puma560")], tmp_path)
    assert module._REGRESSOR.single_c
    rng = np.random.default_rng(12)
    qs = rng.uniform(-2, 2, (4, 200, 3, module.DOF))
    expected = [[module.regressor(*state) for state in thread] for thread in qs]
    results: list[list] = [[] for _ in qs]

    def work(k):
        results[k] = [module.regressor(*state) for state in qs[k]]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(len(qs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for got, want in zip(results, expected, strict=True):
        assert len(got) == len(want) and all(np.array_equal(a, b) for a, b in zip(got, want))
    assert 1 <= len(module._REGRESSOR.io_free) <= len(qs)


def test_the_library_leaves_structural_zeros_unwritten(tmp_path):
    """The library's copy of the C writes only the elements that are not always zero (the
    C target writes all); its batch loops zero the rest: into a NaN-filled out=, through a
    fresh result and through one state alike, the zeros are there."""
    from dyngen import pipeline
    from dyngen.emit import c

    robot = ROBOTS[[p.stem for p in ROBOTS].index("puma560")]
    unit = pipeline.code_unit(load_robot(robot).robot, pipeline.GenerateConfig())
    zero = re.compile(r"\[\d+\] = 0\.0;")

    def regressor_body(text):
        start = text.index("void puma560_regressor(")
        return text[start : text.index("\n}\n", start)]

    target = regressor_body(c.render(pipeline.Target.C, unit)["puma560_dynamics.c"])
    built = regressor_body(library.sources(unit)["puma560_dynamics.c"])
    assert len(zero.findall(target)) > 100 and not zero.findall(built)
    module = compiled_module(robot, tmp_path)
    rng = np.random.default_rng(13)
    q, qd, qdd = rng.uniform(-1, 1, (3, 5, module.DOF))
    module.use_library(False)
    expected = module.regressor(q, qd, qdd)
    module.use_library(True)
    always = np.all(expected == 0, axis=0)  # zero in every state: the structural zeros
    assert module._REGRESSOR.zeros and always.sum() > 100
    out = np.full(expected.shape, np.nan)
    results = [module.regressor(q, qd, qdd), module.regressor(q, qd, qdd, out=out)]
    results.append(np.array([module.regressor(*state) for state in zip(q, qd, qdd)]))
    for got in results:
        assert np.all(got[:, always] == 0) and not np.isnan(got).any()
        assert np.max(np.abs(got - expected)) <= RTOL * max(1.0, np.max(np.abs(expected)))
