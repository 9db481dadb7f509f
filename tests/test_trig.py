"""The generated inline sincos: within a few ulp of libm, NaN in NaN out, libm for huge angles."""

from __future__ import annotations

import ctypes
import subprocess
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, STRICT_C_FLAGS, compilers, require_tool, run_generate

MAX_ULP = 3  # measured: 2 (gcc and clang, double and float) over the ranges below
MAX_NOLIBM_ULP = 2  # --trig nolibm beyond the fast range


def sincos_library(
    tmp_path,
    precision: str,
    compiler: str,
    arch: tuple[str, ...] = ("-march=native",),
    trig: str = "inline",
):
    """The generated sincos, compiled with ``compiler``. It is the same routine in every robot's
    file (only its prefix differs), so it comes from the smallest: the planar 2R."""
    compiler = require_tool(compiler)
    run_generate(
        ROOT / "robots" / "planar2r.yaml",
        tmp_path,
        "--target",
        "c",
        "--precision",
        precision,
        "--trig",
        trig,
    )
    real = "double" if precision == "double" else "float"
    (tmp_path / "t.c").write_text(
        '#include "planar2r_dynamics.c"\n'
        f"void test_sincos(const {real} *x, {real} *s, {real} *c, int n) {{ planar2r_sincos(x, s, c, n); }}\n"
    )
    lib = tmp_path / f"sincos_{precision}_{Path(compiler).name}.so"
    cmd = [
        compiler,
        *STRICT_C_FLAGS,
        "-Wno-unused-function",
        "-O3",
        *arch,
        "-shared",
        "-fPIC",
        f"-I{tmp_path}",
        str(tmp_path / "t.c"),
        "-o",
        str(lib),
        "-lm",
    ]
    subprocess.run(cmd, check=True)
    c_real = ctypes.c_double if precision == "double" else ctypes.c_float
    dtype = np.float64 if precision == "double" else np.float32
    function = ctypes.CDLL(str(lib)).test_sincos

    def sincos(x):
        x = np.ascontiguousarray(x, dtype=dtype)
        s, c = np.empty_like(x), np.empty_like(x)
        ptr = ctypes.POINTER(c_real)
        function(x.ctypes.data_as(ptr), s.ctypes.data_as(ptr), c.ctypes.data_as(ptr), len(x))
        return x, s, c

    return sincos


def ulps(actual, expected):
    expected64 = expected.astype(np.float64)
    return np.abs(actual.astype(np.float64) - expected64) / np.spacing(np.abs(expected)).astype(
        np.float64
    )


@pytest.mark.parametrize("arch", [("-march=native",), ()], ids=["native", "baseline"])
@pytest.mark.parametrize("compiler", compilers())
@pytest.mark.parametrize("precision", ["double", "float"])
def test_inline_sincos_accuracy(precision, compiler, arch, tmp_path):
    """Both paths of the FMA macro: -march=native (fused where the CPU has FMA) and the
    baseline x86-64 build (a*b + c)."""
    sincos = sincos_library(tmp_path, precision, compiler, arch)
    rng = np.random.default_rng(0)
    top = 1e5 if precision == "double" else 1e4  # beyond: libm
    x = np.concatenate(
        [
            rng.uniform(-2 * np.pi, 2 * np.pi, 100_000),  # a joint's whole range
            rng.uniform(-top, top, 100_000),
            np.arange(-4000, 4000) * (np.pi / 2),  # next to the zeros of sin and cos
            [0.0, -0.0, 1e-300, 5e-324, np.pi / 4, -np.pi / 4],
        ]
    )
    x, s, c = sincos(x)
    exact = x.astype(np.float64)  # libm in double, rounded to the precision under test
    assert ulps(s, np.sin(exact).astype(x.dtype)).max() <= MAX_ULP
    assert ulps(c, np.cos(exact).astype(x.dtype)).max() <= MAX_ULP


@pytest.mark.parametrize("precision", ["double", "float"])
def test_inline_sincos_special_values(precision, tmp_path):
    sincos = sincos_library(tmp_path, precision, "gcc")
    x, s, c = sincos([np.nan, np.inf, -np.inf, 3e7, -1e9])
    assert np.isnan(s[:3]).all() and np.isnan(c[:3]).all()
    np.testing.assert_array_equal(s[3:], np.sin(x[3:].astype(np.float64)).astype(x.dtype))
    np.testing.assert_allclose(c[3:], np.cos(x[3:].astype(np.float64)).astype(x.dtype), rtol=1e-6)


@pytest.mark.parametrize("precision", ["double", "float"])
def test_inline_sincos_lane_does_not_depend_on_its_neighbours(precision, tmp_path):
    """A huge angle sends the whole call down the checking path, but only angles beyond the
    libm bound (1e5 rad in double, 1e4 in float) take libm's value: every other angle keeps
    the inline result it has in a call of its own, bit for bit, including those between
    the quick test's bound (2^15 quarter turns, 2^12 in float) and libm's."""
    sincos = sincos_library(tmp_path, precision, "gcc")
    top = 1e5 if precision == "double" else 1e4
    rng = np.random.default_rng(1)
    angles = np.concatenate([rng.uniform(-4, 4, 100), rng.uniform(0.5, 1.0, 100) * top, [top]])
    x, s, c = sincos(angles)
    libm = np.sin(x.astype(np.float64)).astype(x.dtype)
    assert (s != libm).any()  # else a call that used libm throughout would pass unnoticed
    for huge in (3e7, np.inf, np.nan):
        _, s_h, c_h = sincos(np.append(angles, huge))
        np.testing.assert_array_equal(s_h[:-1], s)
        np.testing.assert_array_equal(c_h[:-1], c)


@pytest.mark.slow
def test_nan_propagates_through_generated_functions(bundled):
    code, _ = bundled("panda")
    q = np.full(7, 0.3)
    q[2] = np.nan
    assert np.isnan(code.gravity(q)).any() and np.isnan(code.mass_matrix(q)).any()


@pytest.mark.parametrize("compiler", compilers())
@pytest.mark.parametrize(
    "robot",
    [
        "planar2r",
        *(pytest.param(r, marks=pytest.mark.slow) for r in ("scara", "stanford", "panda")),
    ],
)
def test_libm_trigonometry_builds_and_agrees(robot, compiler, tmp_path, bundled):
    """--trig libm compiles under the strict flags (only the sines and cosines a function reads
    are computed, so no array is set but unused) and gives the inline build's values."""
    from conftest import build, random_state

    libm, _ = build(
        ROOT / "robots" / f"{robot}.yaml", tmp_path / "libm", compiler, "--trig", "libm"
    )
    if compiler == "gcc":
        inline, _ = bundled(robot)
    else:
        inline, _ = build(ROOT / "robots" / f"{robot}.yaml", tmp_path / "inline", compiler)
    rng = np.random.default_rng(3)
    for _ in range(3):
        q, qd, qdd = random_state(rng, libm.dof)
        for name, args in (
            ("mass_matrix", (q,)),
            ("coriolis_matrix", (q, qd)),
            ("gravity", (q,)),
            ("inverse_dynamics", (q, qd, qdd)),
            ("kinetic_energy", (q, qd)),
            ("potential_energy", (q,)),
        ):
            a, b = getattr(libm, name)(*args), getattr(inline, name)(*args)
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12, err_msg=f"{robot} {name}")


def exact_sin_cos(x: float) -> tuple[float, float]:
    """sin x and cos x correctly rounded, in integers: x mod pi/2 with 2400 bits of pi (Machin),
    then the Taylor series in 256-bit fixed point. An independent reference for the hardest
    cases, where glibc's cos is 8 ulp off (x = 6381956970095103 2^797)."""

    def arctan_inv(k: int, one: int) -> int:
        total = term = one // k
        n, sign = 1, -1
        while term:
            term //= k * k
            n += 2
            total += sign * (term // n)
            sign = -sign
        return total

    bits, frac = 2400, 256
    one = 1 << bits
    half_pi = 2 * (4 * arctan_inv(5, one) - arctan_inv(239, one))  # pi/2 * 2^bits
    m, e = float(x).as_integer_ratio()  # x = m / e, e a power of two
    k = (m * one * 2 + half_pi * e) // (2 * half_pi * e)  # round(x / (pi/2))
    r = ((m * one - k * half_pi * e) << frac) // (e * one)  # (x - k pi/2) * 2^frac
    fixed = 1 << frac
    s, c, term, n = 0, 0, fixed, 0  # term = r^n / n! in fixed point
    while term:
        if n % 4 == 0:
            c += term
        elif n % 4 == 1:
            s += term
        elif n % 4 == 2:
            c -= term
        else:
            s -= term
        n += 1
        term = term * r // fixed // n
    sin_r, cos_r = s / fixed, c / fixed
    return [(sin_r, cos_r), (cos_r, -sin_r), (-sin_r, -cos_r), (-cos_r, sin_r)][k % 4]


HARDEST = {
    # the double closest to a multiple of pi/2 (Kahan and McDonald; Muller, Elementary
    # Functions, ch. 11: |r| = 2^-60.9) and a float close to one (|r| = 2^-29.2)
    "double": [6381956970095103.0 * 2.0**797, -6381956970095103.0 * 2.0**797],
    "float": [16367173.0 * 2.0**72, -16367173.0 * 2.0**72],
}


def huge_angles(precision: str, rng: np.random.Generator) -> np.ndarray:
    """Angles beyond the fast range up to the largest finite value, log-uniform, both signs,
    and the hardest cases known for argument reduction (closest to a multiple of pi/2)."""
    dtype = np.float64 if precision == "double" else np.float32
    top = np.log10(np.finfo(dtype).max)
    x = 10.0 ** rng.uniform(4.0, top, 200_000) * rng.choice([-1.0, 1.0], 200_000)
    x = np.concatenate([x, [1.0e38, 3.0e38, -1.5e35, np.finfo(dtype).max, -np.finfo(dtype).max]])
    return x[np.isfinite(x.astype(dtype))].astype(dtype)


@pytest.mark.parametrize("arch", [("-march=native",), ()], ids=["native", "baseline"])
@pytest.mark.parametrize("precision", ["double", "float"])
def test_nolibm_sincos_over_the_whole_finite_range(precision, arch, tmp_path):
    """--trig nolibm: the integer (Payne-Hanek) reduction for huge angles stays within
    MAX_NOLIBM_ULP of sin and cos computed in double by Python's libm (for float: of the
    double result rounded), up to the largest finite value; infinities and NaN give NaN."""
    sincos = sincos_library(tmp_path, precision, "gcc", arch, trig="nolibm")
    x, s, c = sincos(huge_angles(precision, np.random.default_rng(5)))
    exact = x.astype(np.float64)
    assert ulps(s, np.sin(exact).astype(x.dtype)).max() <= MAX_NOLIBM_ULP
    assert ulps(c, np.cos(exact).astype(x.dtype)).max() <= MAX_NOLIBM_ULP
    x, s, c = sincos(HARDEST[precision] + [float(v) for v in x[:20]])
    reference = np.array([exact_sin_cos(float(v)) for v in x]).astype(x.dtype)
    assert ulps(s, reference[:, 0]).max() <= MAX_NOLIBM_ULP
    assert ulps(c, reference[:, 1]).max() <= MAX_NOLIBM_ULP
    _, s, c = sincos([np.nan, np.inf, -np.inf, 0.5])
    assert np.isnan(s[:3]).all() and np.isnan(c[:3]).all()
    assert ulps(s[3:], np.sin(np.float64(0.5)).astype(s.dtype)).max() <= MAX_ULP


@pytest.mark.parametrize("precision", ["double", "float"])
def test_nolibm_keeps_the_fast_path_bit_for_bit(precision, tmp_path):
    """Angles inside the fast range (up to its bound, which the mask must keep on the fast
    side) get exactly the inline build's values under nolibm."""
    rng = np.random.default_rng(2)
    top = 1e5 if precision == "double" else 1e4
    angles = np.concatenate(
        [rng.uniform(-4, 4, 1000), rng.uniform(-top, top, 1000), [top, -top, 2e5, np.nan]]
    )
    _, s_nolibm, c_nolibm = sincos_library(tmp_path / "n", precision, "gcc", trig="nolibm")(angles)
    _, s_inline, c_inline = sincos_library(tmp_path / "i", precision, "gcc")(angles)
    np.testing.assert_array_equal(s_nolibm[:-2], s_inline[:-2])
    np.testing.assert_array_equal(c_nolibm[:-2], c_inline[:-2])
