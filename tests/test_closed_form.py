"""Closed-form equations (SymPy, LaTeX, Markdown) of small robots against the textbook."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp  # in the test extras: a missing sympy must fail, not skip
import yaml
from conftest import ROOT

from dyngen.closed_form import closed_form
from dyngen.derive import derive
from dyngen.emit.equations import render_latex, render_markdown
from dyngen.expr import evaluate
from dyngen.load import load_robot, parse_robot

ROBOTS = ROOT / "robots"

PARAMETRIC_2R = """\
name: param2r
gravity: [0, -9.81, 0]
parameters: {m1: 5, m2: 3, a1: 1, a2: 0.8}
links:
  - joint: revolute
    a: a1
    mass: m1
    com: [-0.5, 0, 0]
    inertia: {ixx: 0.00625, iyy: 0.41979166666666667, izz: 0.41666666666666667}
  - joint: revolute
    a: a2
    mass: m2
    com: [-0.4, 0, 0]
    inertia: {ixx: 0.00375, iyy: 0.161875, izz: 0.16}
    motor: {inertia: 2e-4, gear_ratio: 50}
    friction: {viscous: 0.5, coulomb: [0.2, 0.1]}
"""


def exact(x) -> sp.Rational:
    """A robot-file number as the exact fraction closed_form reads it (5/12, not 0.41666…)."""
    f = Fraction(float(x)).limit_denominator(10**6)
    return sp.Rational(f.numerator, f.denominator)


def textbook_2r(q, qd, a1, m1, m2, l1, l2, i1, i2, g):
    """Siciliano et al., Robotics (2009), eq. 7.82 (l_i: distance of COM i from joint i)."""
    c1, c2, s2, c12 = sp.cos(q[0]), sp.cos(q[1]), sp.sin(q[1]), sp.cos(q[0] + q[1])
    b11 = i1 + m1 * l1**2 + i2 + m2 * (a1**2 + l2**2 + 2 * a1 * l2 * c2)
    b12 = i2 + m2 * (l2**2 + a1 * l2 * c2)
    b22 = i2 + m2 * l2**2
    h = -m2 * a1 * l2 * s2
    big_c = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0]]
    big_g = [(m1 * l1 + m2 * a1) * g * c1 + m2 * l2 * g * c12, m2 * l2 * g * c12]
    return [[b11, b12], [b12, b22]], big_c, big_g


def assert_equal(ours, theirs, what: str) -> None:
    difference = sp.simplify(sp.sympify(ours) - sp.sympify(theirs))
    assert difference == 0, f"{what}: {ours} differs from {theirs} by {difference}"


def trig_terms(e) -> int:
    return sum(isinstance(node, sp.sin | sp.cos) for node in sp.preorder_traversal(e))


@pytest.fixture(scope="module")
def planar():
    robot = load_robot(ROBOTS / "planar2r.yaml").robot
    return robot, closed_form(robot)


@pytest.fixture(scope="module")
def parametric():
    robot = parse_robot(PARAMETRIC_2R, "param2r.yaml").robot
    return robot, closed_form(robot)


@pytest.fixture(scope="module")
def cylindrical():
    robot = load_robot(ROBOTS / "cylindrical3.yaml").robot
    return robot, closed_form(robot)


def planar_2r_textbook(closed):
    """The textbook's B, C, G for robots/planar2r.yaml's numbers, in the closed form's symbols."""
    data = yaml.safe_load((ROBOTS / "planar2r.yaml").read_text())
    (k1, k2) = data["links"]
    a1 = exact(k1["a"])
    m1, m2 = exact(k1["mass"]), exact(k2["mass"])
    l1, l2 = a1 + exact(k1["com"][0]), exact(k2["a"]) + exact(k2["com"][0])
    i1, i2 = exact(k1["inertia"]["izz"]), exact(k2["inertia"]["izz"])
    g = -exact(data["gravity"][1])
    return textbook_2r(closed.q, closed.qd, a1, m1, m2, l1, l2, i1, i2, g)


def test_planar_2r_equals_textbook_and_is_short(planar):
    robot, closed = planar
    q, qd = closed.q, closed.qd
    big_b, big_c, big_g = planar_2r_textbook(closed)
    for i in range(2):
        assert_equal(closed.gravity[i], big_g[i], f"G{i + 1}")
        for j in range(2):
            assert_equal(closed.mass_matrix[i][j], big_b[i][j], f"B{i + 1}{j + 1}")
            assert_equal(closed.coriolis_matrix[i][j], big_c[i][j], f"C{i + 1}{j + 1}")
    # simplified, not merely equal: the textbook's terms, no products of sines and cosines
    b11 = closed.mass_matrix[0][0]
    assert trig_terms(b11) <= 3, b11
    assert b11.atoms(sp.sin, sp.cos) == {sp.cos(q[1])}
    assert closed.gravity[0].atoms(sp.sin, sp.cos) == {sp.cos(q[0]), sp.cos(q[0] + q[1])}
    assert closed.mass_matrix[1][1].is_Number
    assert closed.coriolis_matrix[1][1] == 0
    assert closed.mass_matrix[0][1] is closed.mass_matrix[1][0]
    assert closed.friction is None
    # energies: T = ½ q̇ᵀ B q̇ term by term, U with ∂U/∂q = G
    t = sp.Rational(1, 2) * sum(
        qd[i] * closed.mass_matrix[i][j] * qd[j] for i in range(2) for j in range(2)
    )
    assert_equal(closed.kinetic_energy, t, "T")
    for i in range(2):
        assert_equal(sp.diff(closed.potential_energy, q[i]), closed.gravity[i], f"dU/dq{i + 1}")
    # and the document says so, in the textbook's abbreviations
    tex = render_latex(robot, closed)
    assert r"b_{11} &= 2.4 c_{2} + \frac{398}{75}" in tex
    assert r"G_{1} &= 53.955 c_{1} + 11.772 c_{12}" in tex
    assert r"C_{12} &= - 1.2 s_{2} \left(\dot{q}_{1} + \dot{q}_{2}\right)" in tex
    assert r"c_{12} = \cos{\left(q_{1} + q_{2} \right)}" in tex


def test_parametric_2r_keeps_the_parameters_as_symbols(parametric):
    robot, closed = parametric
    m1, m2, a1, a2 = (closed.symbol(name) for name in ("m1", "m2", "a1", "a2"))
    q, qd = closed.q, closed.qd
    data = yaml.safe_load(PARAMETRIC_2R)
    (k1, k2) = data["links"]
    l1, l2 = a1 + exact(k1["com"][0]), a2 + exact(k2["com"][0])
    i1, i2 = exact(k1["inertia"]["izz"]), exact(k2["inertia"]["izz"])
    big_b, big_c, big_g = textbook_2r(q, qd, a1, m1, m2, l1, l2, i1, i2, sp.Rational(981, 100))
    rotor = exact(k2["motor"]["inertia"]) * exact(k2["motor"]["gear_ratio"]) ** 2  # k_r² I_m
    big_b[1][1] += rotor
    for i in range(2):
        assert_equal(closed.gravity[i], big_g[i], f"G{i + 1}")
        for j in range(2):
            assert_equal(closed.mass_matrix[i][j], big_b[i][j], f"B{i + 1}{j + 1}")
            assert_equal(closed.coriolis_matrix[i][j], big_c[i][j], f"C{i + 1}{j + 1}")
    assert {m1, m2, a1} <= closed.mass_matrix[0][0].free_symbols
    assert {m2, a2} <= closed.gravity[1].free_symbols
    assert a2 in closed.mass_matrix[0][0].free_symbols
    assert m1 not in closed.mass_matrix[1][1].free_symbols
    # friction τ_f = F_v q̇ + F_c⁺ (q̇ > 0), F_v q̇ − F_c⁻ (q̇ < 0), 0 at rest
    assert closed.friction[0] == 0
    for v, expected in ((2.0, 0.5 * 2.0 + 0.2), (-2.0, -0.5 * 2.0 - 0.1), (0.0, 0.0)):
        assert float(closed.friction[1].subs(qd[1], v)) == pytest.approx(expected, abs=1e-15)
    # factored per joint-dependent term, with the centre-of-mass distance l2 = a2 − 0.4 showing
    tex = render_latex(robot, closed)
    assert r"G_{2} &= 9.81 c_{12} m_{2} \left(a_{2} - 0.4\right)" in tex
    assert r"m_{1}$ (\texttt{m1}, $5$)" in tex
    assert r"\section{Friction}" in tex and r"\operatorname{sign}" in tex
    md = render_markdown(robot, closed)
    assert "## Friction" in md and "| drive |" in md


def test_parametric_default_values_match_the_numeric_model(parametric):
    robot, closed = parametric
    check_against_dag(robot, closed, np.random.default_rng(3))


def check_against_dag(robot, closed, rng, samples: int = 4) -> None:
    """Every quantity of the closed form equals dyngen's own model at random states."""
    model = derive(robot, "lagrange")
    n = robot.dof
    for _ in range(samples):
        q, qd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        params = {p.name: p.default * rng.uniform(0.5, 1.5) for p in robot.parameters}
        env = {f"q{i}": q[i] for i in range(n)} | {f"qd{i}": qd[i] for i in range(n)}
        env |= {f"param{p.index}": params[p.name] for p in robot.parameters}
        subs = closed.substitutions(q, qd, params)
        pairs = [
            (closed.mass_matrix[i][j], model.mass_matrix[i][j], f"B{i + 1}{j + 1}")
            for i in range(n)
            for j in range(n)
        ]
        pairs += [
            (closed.coriolis_matrix[i][j], model.coriolis_matrix[i][j], f"C{i + 1}{j + 1}")
            for i in range(n)
            for j in range(n)
        ]
        pairs += [(closed.gravity[i], model.gravity[i], f"G{i + 1}") for i in range(n)]
        if closed.friction is not None:
            pairs += [(closed.friction[i], model.friction[i], f"f{i + 1}") for i in range(n)]
        pairs += [(closed.kinetic_energy, model.kinetic_energy, "T")]
        pairs += [(closed.potential_energy, model.potential_energy, "U")]
        reference = evaluate([p[1] for p in pairs], env)
        for (ours, _, what), expected in zip(pairs, reference):
            value = float(sp.sympify(ours).evalf(subs=subs))
            assert value == pytest.approx(expected, rel=1e-10, abs=1e-10), what


def test_cylindrical_3dof_renders_and_equals_the_numeric_model(cylindrical):
    robot, closed = cylindrical
    model = derive(robot, "lagrange")
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(-1, 1, 3)
        env = {f"q{i}": q[i] for i in range(3)}
        expected = np.array(evaluate([e for row in model.mass_matrix for e in row], env))
        subs = closed.substitutions(q)
        ours = np.array([float(e.evalf(subs=subs)) for row in closed.mass_matrix for e in row])
        np.testing.assert_allclose(ours, expected, rtol=1e-10, atol=1e-10)
    check_against_dag(robot, closed, rng)
    q2, q3 = closed.q[1], closed.q[2]
    assert closed.mass_matrix[0][0].free_symbols == {q3}  # the radial joint only
    assert closed.gravity[1].is_Number and closed.gravity[0] == 0 == closed.gravity[2]
    assert q2 in closed.potential_energy.free_symbols

    tex = render_latex(robot, closed)
    assert tex.startswith("% cylindrical3: closed-form dynamics")
    assert "\\documentclass{article}\n\\usepackage{amsmath}" in tex
    for section in (
        "Conventions",
        "Kinetic energy",
        "Potential energy",
        "Inertia matrix",
        "Coriolis and centrifugal matrix",
        "Gravity",
    ):
        assert f"\\section{{{section}}}" in tex
    assert "\\section{Friction}" not in tex
    assert tex.count("\\begin{bmatrix}") >= 4
    assert r"2 & P & $0$ & $- \frac{\pi}{2}$ & $q_{2}$ & $- \frac{\pi}{2}$ \\" in tex
    assert r"3 & P & $0$ & $0$ & $q_{3} + 0.25$ & $0$ \\" in tex
    assert r"b_{11} &= 3 q_{3}^{2} - 0.9 q_{3} + 0.275175" in tex
    assert tex.rstrip().endswith("\\end{document}")
    assert_balanced(tex)

    md = render_markdown(robot, closed)
    for section in ("Conventions", "Kinetic energy", "Inertia matrix", "Gravity"):
        assert f"\n## {section}\n" in md
    assert "\\begin{bmatrix}" in md and "\\documentclass" not in md
    assert "| 3 | P | $0$ | $0$ | $q_{3} + 0.25$ | $0$ |" in md
    assert md.count("$$") % 2 == 0
    for block in md.split("$$")[1::2]:  # display math on lines of its own
        assert block.startswith("\n") and block.endswith("\n")
        assert_balanced(block)


def assert_balanced(tex: str) -> None:
    """Braces balance and every \\begin{env} is closed by its \\end{env}, in order."""
    stack = []
    for match in re.finditer(r"\\(begin|end)\{(\w+\*?)\}", tex):
        if match.group(1) == "begin":
            stack.append(match.group(2))
        else:
            assert stack and stack.pop() == match.group(2), match.group(0)
    assert not stack
    depth = 0
    for ch in re.sub(r"\\[{}]", "", tex):
        depth += (ch == "{") - (ch == "}")
        assert depth >= 0
    assert depth == 0


def test_irrational_constants_stay_floats_without_round_off_residues():
    """A twist of 0.3 rad: sin 0.3 is no short fraction, and sin² + cos² must leave no 1e-17."""
    text = """\
name: twisted
convention: modified
links:
  - {joint: revolute, mass: 2, com: [0.1, 0, 0.05], inertia: {ixx: 0.01, iyy: 0.02, izz: 0.015}}
  - {joint: revolute, a: 0.3, alpha: 0.3, mass: 1, com: [0.2, 0.01, 0], inertia: {ixx: 0.001, iyy: 0.004, izz: 0.004}}
"""
    robot = parse_robot(text, "twisted.yaml").robot
    closed = closed_form(robot)
    check_against_dag(robot, closed, np.random.default_rng(5))
    everything = [e for row in closed.mass_matrix for e in row] + list(closed.gravity)
    floats = set().union(*(sp.sympify(e).atoms(sp.Float) for e in everything))
    assert floats, "sin 0.3 should stay a float"
    assert min(abs(float(f)) for f in floats) > 1e-12
    assert closed.mass_matrix[1][1].is_Rational  # about joint 2's axis: exact, no twist in it


def test_robots_above_the_limit_are_refused_politely():
    robot = load_robot(ROBOTS / "panda.yaml").robot
    message = (
        "closed-form equations are generated for robots of up to 3 joints (this one has 7); "
        "use --target c or numpy"
    )
    with pytest.raises(ValueError) as info:
        closed_form(robot)
    assert str(info.value) == message
    with pytest.raises(ValueError, match=r"up to 6 joints \(this one has 7\)"):
        closed_form(robot, max_dof=6)


def test_missing_sympy_is_reported_with_the_install_hint(monkeypatch):
    monkeypatch.setitem(sys.modules, "sympy", None)  # `import sympy` now raises ImportError
    with pytest.raises(
        ImportError, match=r"needs sympy, one of dyngen's dependencies.*pip install"
    ):
        closed_form(load_robot(ROBOTS / "planar2r.yaml").robot)
    with pytest.raises(ValueError):  # the size check needs no sympy
        closed_form(load_robot(ROBOTS / "panda.yaml").robot)


RENDER = """\
import sys
from dyngen.closed_form import closed_form
from dyngen.emit.equations import render_latex, render_markdown
from dyngen.load import load_robot
robot = load_robot(sys.argv[1]).robot
closed = closed_form(robot)
sys.stdout.write(render_latex(robot, closed) + "\\f" + render_markdown(robot, closed))
"""


@pytest.mark.slow
def test_rendering_is_deterministic(parametric):
    """Twice in this process, and once in another with a different hash seed."""
    robot, closed = parametric
    tex, md = render_latex(robot, closed), render_markdown(robot, closed)
    assert render_latex(robot, closed) == tex and render_markdown(robot, closed) == md
    again = closed_form(robot)
    assert render_latex(robot, again) == tex and render_markdown(robot, again) == md
    assert not re.search(r"20\d\d-\d\d-\d\d|\\today", tex + md)
    assert "\\date{}" in tex  # \maketitle prints no date

    path = ROBOTS / "planar2r.yaml"
    here = load_robot(path).robot
    ours = render_latex(here, closed_form(here)) + "\f" + render_markdown(here, closed_form(here))
    seed = "1" if os.environ.get("PYTHONHASHSEED") != "1" else "2"
    result = subprocess.run(
        [sys.executable, "-c", RENDER, str(path)],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "PYTHONHASHSEED": seed},
        timeout=120,
    )
    assert result.stdout == ours


def test_planar_2r_as_joint_frames_equals_the_textbook_too():
    """The same arm written as URDF-style joint frames (link frame i at joint i, so each
    centre of mass moves out by a_i) has the textbook's closed form, and the document shows
    the frames table."""
    from dataclasses import replace

    from dyngen.emit.equations import render_markdown
    from dyngen.model import Convention, JointFrame

    robot = load_robot(ROBOTS / "planar2r.yaml").robot
    identity = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    links, reach = [], 0.0
    for link in robot.links:
        a = float(link.a)
        com = (float(link.com[0]) + a, float(link.com[1]), float(link.com[2]))
        frame = JointFrame((reach, 0.0, 0.0), identity, (0.0, 0.0, 1.0))
        links.append(replace(link, a=0.0, com=com, frame=frame))
        reach = a
    twin = replace(robot, convention=Convention.FRAMES, links=tuple(links))
    closed = closed_form(twin)
    big_b, big_c, big_g = planar_2r_textbook(closed)
    for i in range(2):
        assert_equal(closed.gravity[i], big_g[i], f"G{i + 1}")
        for j in range(2):
            assert_equal(closed.mass_matrix[i][j], big_b[i][j], f"B{i + 1}{j + 1}")
            assert_equal(closed.coriolis_matrix[i][j], big_c[i][j], f"C{i + 1}{j + 1}")
    text = render_markdown(twin, closed)
    assert "URDF joint frames" in text and "| $i$ | parent | joint |" in text
    assert "Denavit" not in text


def test_the_pipeline_simplifies_its_own_lagrangian_derivation(monkeypatch):
    """--method auto derives the Lagrangian model once, for the code and the closed form
    alike (emit derives nothing); --method recursive derives it once, for the closed form."""
    import dyngen.derive
    from dyngen import pipeline
    from dyngen.derive import Method
    from dyngen.emit import Target

    routes = []
    original = dyngen.derive.derive

    def counting(robot, method=Method.RECURSIVE):
        routes.append(Method(method))
        return original(robot, method)

    monkeypatch.setattr(dyngen.derive, "derive", counting)
    monkeypatch.setattr(pipeline, "derive", counting)
    robot = load_robot(ROBOTS / "planar2r.yaml").robot
    targets = (Target.LATEX, Target.MARKDOWN)
    files, _ = pipeline.generate(robot, pipeline.GenerateConfig(targets=targets))
    assert routes.count(Method.LAGRANGE) == 1
    assert files["planar2r_dynamics.tex"] == render_latex(robot, closed_form(robot))
    routes.clear()
    config = pipeline.GenerateConfig(targets=targets, method=Method.RECURSIVE)
    again, _ = pipeline.generate(robot, config)
    assert routes == [Method.RECURSIVE, Method.LAGRANGE] and again == files


def test_the_equation_targets_need_the_closed_form_in_the_unit():
    from dyngen import pipeline
    from dyngen.emit import Target, render

    robot = load_robot(ROBOTS / "planar2r.yaml").robot
    unit = pipeline.code_unit(robot, pipeline.GenerateConfig(targets=(Target.C,)))
    with pytest.raises(ValueError, match="carries no closed form"):
        render(Target.LATEX, unit)
    with pytest.raises(ValueError, match="from the Lagrangian model, not a recursive one"):
        closed_form(robot, derive(robot, "recursive"))
