"""The NumPy module on batches of states, on JAX arrays and on CasADi symbols (issue 15).

Every check compares the module with itself called one state at a time (whose values
tests/test_dynamics.py holds to the independent reference), or with central finite
differences of it: a batch must equal the loop of single calls to 1e-15 of the quantity's
scale, whatever the leading shape, broadcasting, chunking or backend.
"""

from __future__ import annotations

import inspect
import math
import warnings

import numpy as np
import pytest
from conftest import ROBOTS, assert_close, build, load_module, optional_module, run_generate

from dyngen.load import load_robot
from dyngen.reference import random_robot_yaml

RANGES = {"q": np.pi, "qd": 2.0, "qdd": 3.0, "tau": 10.0}
RTOL = 1e-15


def generate(path, out):
    run_generate(path, out, "--target", "numpy")
    return load_module(out / f"{load_robot(path).robot.name}_dynamics.py")


def random_module(tmp_path, seed, dof, convention, **kinds):
    path = tmp_path / f"random{seed}.yaml"
    path.write_text(random_robot_yaml(np.random.default_rng(seed), dof, convention, **kinds))
    return generate(path, tmp_path)


def joined(public):
    """``public``, a function of several outputs (a tuple: the control terms) returning them
    side by side in one array of shape (..., elements), so that one check covers every
    function; a function of one output as it is."""

    def call(*args, **kwargs):
        result = public(*args, **kwargs)
        if not isinstance(result, tuple):
            return result
        lead = np.broadcast_shapes(*(np.shape(a)[:-1] for a in args))
        parts = [r.reshape((*lead, math.prod(r.shape[len(lead) :]))) for r in result]
        if type(parts[0]).__module__.partition(".")[0] in ("jax", "jaxlib"):
            import jax.numpy as jnp

            return jnp.concatenate(parts, axis=-1)
        return np.concatenate(parts, axis=-1)

    return call


def functions(module):
    """(name, public function, argument names without params) for every generated function
    (several outputs joined: :func:`joined`)."""
    out = []
    for value in vars(module).values():
        if isinstance(value, module._Function):
            public = getattr(module, value.name)
            names = [p for p in inspect.signature(public).parameters if p not in ("params", "out")]
            out.append((value.name, joined(public), names))
    assert len(out) >= 10, [name for name, _, _ in out]
    return out


def states(rng, module, names, lead):
    return [rng.uniform(-RANGES[n], RANGES[n], (*lead, module.DOF)) for n in names]


def loop(function, args, lead, **kwargs):
    """The single-state calls, stacked in the batch's leading shape."""
    flat = [np.broadcast_to(a, (*lead, a.shape[-1])).reshape(-1, a.shape[-1]) for a in args]
    results = [function(*[a[k] for a in flat], **kwargs) for k in range(flat[0].shape[0])]
    return np.array(results).reshape(*lead, *np.shape(results[0]))


def assert_equal_to_loop(batch, single, what):
    scale = max(1.0, float(np.max(np.abs(single)))) if single.size else 1.0
    assert batch.shape == single.shape, (what, batch.shape, single.shape)
    err = float(np.max(np.abs(batch - single))) if single.size else 0.0
    assert err <= RTOL * scale, (
        f"{what}: batch differs from single calls by {err:.2e} (scale {scale:.3g})"
    )


def check_batches(module, seed):
    rng = np.random.default_rng(seed)
    for name, function, names in functions(module):
        for lead in ((40,), (3, 13), (5,)):  # the kernel, with two axes, the loop path
            args = states(rng, module, names, lead)
            assert_equal_to_loop(function(*args), loop(function, args, lead), f"{name} {lead}")
        single = np.shape(function(*[a[0] for a in args]))
        assert function(*states(rng, module, names, (0, 2))).shape == (0, 2, *single), name


@pytest.fixture(scope="module", params=ROBOTS, ids=[p.stem for p in ROBOTS])
def bundled(request, tmp_path_factory):
    return generate(request.param, tmp_path_factory.mktemp(request.param.stem))


def test_bundled_batches_equal_single_calls(bundled):
    check_batches(bundled, 1)


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("seed, dof", [(21, 1), (22, 3), (23, 5)])
def test_random_batches_equal_single_calls(convention, seed, dof, tmp_path):
    module = random_module(tmp_path, seed, dof, convention, motors=True, friction=True)
    check_batches(module, seed)


def test_chunks_and_partial_chunks(tmp_path):
    """Batches longer than one chunk, ending in a partial one, equal single calls."""
    module = generate(ROBOTS[[p.stem for p in ROBOTS].index("puma560")], tmp_path)
    for value in vars(module).values():
        if isinstance(value, module._Function):
            value.chunk = 16
    check_batches(module, 3)


def test_broadcasting(bundled):
    rng = np.random.default_rng(4)
    n = bundled.DOF
    q = rng.uniform(-3, 3, (30, n))
    qd = rng.uniform(-2, 2, n)  # one velocity for every position
    assert_equal_to_loop(
        bundled.coriolis_vector(q, qd),
        loop(bundled.coriolis_vector, [q, qd], (30,)),
        "q (K, N), qd (N,)",
    )
    q = rng.uniform(-3, 3, (4, 1, n))
    qd = rng.uniform(-2, 2, (1, 6, n))
    qdd = rng.uniform(-2, 2, (6, n))
    tau = bundled.inverse_dynamics(q, qd, qdd)
    assert tau.shape == (4, 6, n)
    assert_equal_to_loop(
        tau, loop(bundled.inverse_dynamics, [q, qd, qdd], (4, 6)), "(4,1,N) (1,6,N) (6,N)"
    )


def test_parameters_broadcast(tmp_path):
    """One call evaluates many payloads: params of shape (K, P) with one state."""
    module = random_module(tmp_path, 31, 3, "modified", parameters=True)
    assert module.PARAM_NAMES
    rng = np.random.default_rng(5)
    params = module.DEFAULT_PARAMS * rng.uniform(0.5, 1.5, (25, len(module.PARAM_NAMES)))
    q, qd, qdd = (rng.uniform(-2, 2, module.DOF) for _ in range(3))
    batch = module.inverse_dynamics(q, qd, qdd, params=params)
    single = np.array([module.inverse_dynamics(q, qd, qdd, params=p) for p in params])
    assert_equal_to_loop(batch, single, "params (K, P)")
    assert np.ptp(single[:, 0]) > 0  # the payloads really differ
    for name, function, names in functions(module):
        args = states(rng, module, names, (20,))
        assert_equal_to_loop(
            function(*args, params=params[:20]),
            np.array([function(*[a[k] for a in args], params=params[k]) for k in range(20)]),
            f"{name} with params",
        )


def test_single_calls_keep_their_types(bundled):
    n = bundled.DOF
    rng = np.random.default_rng(6)
    q, qd, qdd = (rng.uniform(-2, 2, n) for _ in range(3))
    B = bundled.mass_matrix(list(q))  # array-likes are accepted
    assert isinstance(B, np.ndarray) and B.shape == (n, n) and B.dtype == np.float64
    assert bundled.inverse_dynamics(q, qd, qdd).shape == (n,)
    assert type(bundled.kinetic_energy(q, qd)) is float
    assert type(bundled.potential_energy(q)) is float
    assert bundled.regressor(q, qd, qdd).shape == (n, len(bundled.PARAMETERS))
    assert bundled.kinetic_energy(q[None], qd).shape == (1,)
    assert np.isclose(bundled.kinetic_energy(q, qd), 0.5 * qd @ B @ qd, rtol=1e-12)


def test_errors_name_the_argument_and_shape(bundled):
    n = bundled.DOF
    with pytest.raises(
        ValueError,
        match=rf"q must have shape \({n},\) or \(\.\.\., {n}\); got shape \(4, {n + 1}\)",
    ):
        bundled.mass_matrix(np.zeros((4, n + 1)))
    with pytest.raises(ValueError, match=r"qd must have shape .*got shape \(\)"):
        bundled.coriolis_vector(np.zeros(n), 1.0)
    leading = rf"inverse_dynamics: the leading \(batch\) shapes of q \(3, {n}\), qd \(4, {n}\)"
    with pytest.raises(ValueError, match=leading):
        bundled.inverse_dynamics(np.zeros((3, n)), np.zeros((4, n)), np.zeros(n))
    with pytest.raises(ValueError, match=r"q must be a real array .*dtype <U1"):
        bundled.gravity(["a"] * n)
    with pytest.raises(ValueError, match=r"qd must be a real array .*dtype complex128"):
        bundled.coriolis_vector(np.zeros(n), np.zeros(n, dtype=complex))
    with pytest.raises(ValueError, match=r"q must be a real array"):
        bundled.gravity([[0.0] * n, [0.0]])  # ragged


def test_nan_propagates(bundled):
    """A NaN state gives NaN where its single call does (as the C code), and leaves the
    other states of the batch alone."""
    rng = np.random.default_rng(7)
    nan_seen = False
    for name, function, names in functions(bundled):
        args = states(rng, bundled, names, (20,))
        for a in args:
            a[3] = np.nan
        batch = function(*args)
        single = np.asarray(function(*[a[3] for a in args]))
        assert np.array_equal(np.isnan(batch[3]), np.isnan(single)), name
        nan_seen |= bool(np.any(np.isnan(single)))
        others = np.delete(np.arange(20), 3)
        assert np.all(np.isfinite(batch[others])), name
        assert_equal_to_loop(batch[others], loop(function, [a[others] for a in args], (19,)), name)
    assert nan_seen


# --- Infinite and NaN inputs, against the C code -----------------------------------------

C_FUNCTIONS = {  # name -> inputs, for the functions CDynamics wraps
    "mass_matrix": ("q",),
    "coriolis_matrix": ("q", "qd"),
    "coriolis_vector": ("q", "qd"),
    "gravity": ("q",),
    "bias_torques": ("q", "qd"),
    "friction": ("qd",),
    "inverse_dynamics": ("q", "qd", "qdd"),
    "forward_dynamics": ("q", "qd", "tau"),
    "kinetic_energy": ("q", "qd"),
    "potential_energy": ("q",),
    "regressor": ("q", "qd", "qdd"),
}


def assert_same_as_c(got, c, what):
    """NaN exactly where C has NaN; the other elements equal to C's (inf included) to 1e-12."""
    got, c = np.asarray(got, dtype=float), np.asarray(c, dtype=float)
    assert np.array_equal(np.isnan(got), np.isnan(c)), (
        f"{what}: NaN at {np.isnan(got)}, C {np.isnan(c)}"
    )
    ok = ~np.isnan(c)
    assert np.array_equal(got[ok & np.isinf(c)], c[ok & np.isinf(c)]), what
    finite = ok & np.isfinite(c)
    if finite.any():
        assert_close(got[finite], c[finite], 1e-12, what)


@pytest.fixture(scope="module")
def puma_c(tmp_path_factory):
    """The PUMA 560 (friction, motors) as compiled C and as the NumPy module."""
    return build(ROBOTS[[p.stem for p in ROBOTS].index("puma560")], tmp_path_factory.mktemp("puma"))


@pytest.mark.parametrize("bad", [np.inf, -np.inf, np.nan])
@pytest.mark.parametrize("where", ["q", "qd"])
def test_non_finite_states_as_c(puma_c, bad, where):
    """sin(±inf) is NaN, NaN propagates: a single call (math raised ValueError on inf) and the
    state in a batch give what the C code gives, without exception or warning, and the
    batch's other states stay as their single calls."""
    c, module = puma_c
    rng = np.random.default_rng(11)
    for name, inputs in C_FUNCTIONS.items():
        if where not in inputs:
            continue
        single_fn, c_fn = getattr(module, name), getattr(c, name)
        if name == "regressor":
            c_fn = lambda *x: c.regressor(*x, len(module.PARAMETERS))  # noqa: E731
        args = states(rng, module, inputs, (20,))
        args[inputs.index(where)][3, 1] = bad
        state = [a[3] for a in args]
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            single = single_fn(*state)
            batch = single_fn(*args)
            short = single_fn(*[a[:5] for a in args])  # under _LOOP_BELOW: the loop path
        expected = c_fn(*state)
        what = f"{name}, {where}[1] = {bad}"
        assert_same_as_c(single, expected, f"{what}, single call")
        assert_same_as_c(batch[3], expected, f"{what}, in a batch")
        assert_same_as_c(short[3], expected, f"{what}, in a short batch")
        others = np.delete(np.arange(20), 3)
        assert np.all(np.isfinite(batch[others])), what


COULOMB_ONLY = """\
name: coulomb2r
convention: standard
gravity: [0, -9.81, 0]
links:
  - joint: revolute
    a: 1.0
    mass: 5.0
    com: [-0.5, 0, 0]
    inertia: {ixx: 0.01, iyy: 0.42, izz: 0.42, ixy: 0, ixz: 0, iyz: 0}
    friction: {viscous: 0, coulomb: [0.5, 0.3]}
  - joint: revolute
    a: 0.8
    mass: 3.0
    com: [-0.4, 0, 0]
    inertia: {ixx: 0.01, iyy: 0.16, izz: 0.16, ixy: 0, ixz: 0, iyz: 0}
    friction: {viscous: 0.2, coulomb: [0.4, 0.4]}
"""


def test_coulomb_sign_of_nan_as_c_on_every_target(tmp_path):
    """sign(NaN) in the Coulomb term is C's 0 for NumPy (single and batch), JAX and CasADi
    alike (jax.numpy.sign and casadi.sign give NaN): with no viscous friction, a NaN velocity
    gives zero friction on that joint, as in C; with one, NaN."""
    path = tmp_path / "coulomb2r.yaml"
    path.write_text(COULOMB_ONLY)
    c, module = build(path, tmp_path)
    for qd in ([np.nan, 0.7], [-0.3, np.nan], [np.nan, np.nan], [0.0, -1.5]):
        qd = np.array(qd)
        expected = c.friction(qd)
        assert_same_as_c(module.friction(qd), expected, f"single {qd}")
        assert_same_as_c(module.friction(np.tile(qd, (20, 1)))[7], expected, f"batch {qd}")
        if np.isnan(qd[0]):
            assert expected[0] == 0.0  # the case this test is about: C's sign(NaN) = 0
    qd = np.array([np.nan, 0.7])
    expected = c.friction(qd)
    jax = optional_module("jax", "jax")
    jax.config.update("jax_enable_x64", True)
    assert_same_as_c(jax.jit(module.friction)(jax.numpy.asarray(qd)), expected, "jax")
    grad = jax.grad(lambda v: module.friction(v)[0])(jax.numpy.asarray([0.4, 0.7]))
    assert np.array_equal(np.asarray(grad), [0.0, 0.0])  # Coulomb only: piecewise constant
    casadi = optional_module("casadi", "casadi")
    x = casadi.SX.sym("qd", 2)
    friction = casadi.Function("f", [x], [module.friction(x)])
    assert_same_as_c(np.array(friction(qd)).ravel(), expected, "casadi")


# --- JAX and CasADi -------------------------------------------------------------------


@pytest.fixture(scope="module")
def panda(tmp_path_factory):
    path = ROBOTS[[p.stem for p in ROBOTS].index("panda")]
    return generate(path, tmp_path_factory.mktemp("panda"))


def central_jacobian(f, x, h=1e-6):
    return np.stack([(f(x + h * e) - f(x - h * e)) / (2 * h) for e in np.eye(len(x))], axis=-1)


def test_jax_jit_vmap_and_jacobian(panda):
    jax = optional_module("jax", "jax")
    jax.config.update("jax_enable_x64", True)
    jnp = jax.numpy
    rng = np.random.default_rng(8)
    q, qd, qdd = (rng.uniform(-2, 2, 7) for _ in range(3))
    for name, function, names in functions(panda):
        args = states(rng, panda, names, ())
        expected = function(*args)
        got = jax.jit(function)(*[jnp.asarray(a) for a in args])
        assert_equal_to_loop(np.asarray(got), np.asarray(expected), f"jax.jit {name}")
    Q = rng.uniform(-2, 2, (6, 7))
    assert_equal_to_loop(np.asarray(jax.vmap(panda.mass_matrix)(Q)), panda.mass_matrix(Q), "vmap")
    assert_equal_to_loop(
        np.asarray(panda.mass_matrix(jnp.asarray(Q))), panda.mass_matrix(Q), "jax batch"
    )
    jacobian = jax.jit(jax.jacfwd(panda.inverse_dynamics))(jnp.asarray(q), qd, qdd)
    fd = central_jacobian(lambda x: panda.inverse_dynamics(x, qd, qdd), q)
    assert np.max(np.abs(np.asarray(jacobian) - fd)) <= 1e-7 * max(1.0, np.max(np.abs(fd)))
    grad = jax.grad(lambda x: panda.kinetic_energy(x, qd))(jnp.asarray(q))
    fd = central_jacobian(lambda x: np.array([panda.kinetic_energy(x, qd)]), q)[0]
    assert np.max(np.abs(np.asarray(grad) - fd)) <= 1e-7 * max(1.0, np.max(np.abs(fd)))


def test_casadi_expressions(panda):
    casadi = optional_module("casadi", "casadi")
    rng = np.random.default_rng(9)
    q, qd, qdd = (rng.uniform(-2, 2, 7) for _ in range(3))
    x = casadi.SX.sym("q", 7)
    B = panda.mass_matrix(x)
    assert isinstance(B, casadi.SX) and B.shape == (7, 7)
    mass = casadi.Function("B", [x], [B])
    assert_equal_to_loop(np.array(mass(q)), panda.mass_matrix(q), "casadi B")
    xm = casadi.MX.sym("q", 7)
    tau = panda.inverse_dynamics(xm, qd, qdd)  # numeric qd, qdd mixed with a symbol
    assert isinstance(tau, casadi.MX) and tau.shape == (7, 1)
    jacobian = casadi.Function("J", [xm], [casadi.jacobian(tau, xm)])
    fd = central_jacobian(lambda v: panda.inverse_dynamics(v, qd, qdd), q)
    assert np.max(np.abs(np.array(jacobian(q)) - fd)) <= 1e-7 * max(1.0, np.max(np.abs(fd)))
    T = panda.kinetic_energy(x, casadi.SX.sym("qd", 7))
    assert isinstance(T, casadi.SX) and T.shape == (1, 1)
    with pytest.raises(ValueError, match="q must be a CasADi vector of 7 elements"):
        panda.gravity(casadi.SX.sym("q", 6))
