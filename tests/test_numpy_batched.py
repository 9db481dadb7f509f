"""The NumPy module on batches of states, on JAX arrays and on CasADi symbols (issue 15).

Every check compares the module with itself called one state at a time (whose values
tests/test_dynamics.py holds to the independent reference), or with central finite
differences of it: a batch must equal the loop of single calls to 1e-15 of the quantity's
scale, whatever the leading shape, broadcasting, chunking or backend.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
from conftest import ROBOTS, load_module, optional_module, run_generate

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


def functions(module):
    """(name, public function, argument names without params) for every generated function."""
    out = []
    for value in vars(module).values():
        if isinstance(value, module._Function):
            public = getattr(module, value.name)
            names = [p for p in inspect.signature(public).parameters if p != "params"]
            out.append((value.name, public, names))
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
