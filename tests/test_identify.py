"""dyngen identify: least-squares identification from simulated logs of a perturbed robot.

The "true" robot is a nominal random 4-DOF arm (RRPR, motors and friction) with masses,
centres of mass, inertias (kept physical: principal spreads scaled), rotor inertias and
friction perturbed by up to ±40 %. Its torques along multi-sine trajectories come from the
independent reference (dyngen.reference), plus Gaussian noise of 1 % of each joint's torque
RMS. The identified model must then predict the true robot's torques at fresh random
states about as well as the noise allows, and far better than the nominal model.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import ROOT, load_module, reference_standard_parameters, run_generate

from dyngen.cli import main
from dyngen.derive.regressor import standard_parameters
from dyngen.errors import InputError
from dyngen.identify import Consistency, LowPass, edge_samples, identify, parse_log
from dyngen.load import load_robot, parse_robot
from dyngen.pipeline import identification_problem
from dyngen.reference import ReferenceRobot, random_robot_dict

JOINTS = ("revolute", "revolute", "prismatic", "revolute")
NOISE = 0.01  # torque noise, relative to each joint's torque RMS along the trajectory
F0 = 0.2  # Hz: fundamental of the multi-sine trajectories (period 5 s), 5 harmonics
PLANAR = ROOT / "robots" / "planar2r.yaml"


# --------------------------------------------------------------------------------------------
# simulated robot and logs


def _nominal(rng: np.random.Generator) -> dict:
    data = random_robot_dict(rng, 4, "standard", list(JOINTS), motors=True, friction=True)
    for link in data["links"]:  # realistic Coulomb friction, well above the torque noise
        link["friction"]["coulomb"] = [float(x) for x in rng.uniform(0.5, 1.5, 2)]
    return data


def _perturbed(data: dict, rng: np.random.Generator, spread: float = 0.4) -> dict:
    """The same geometry with every inertial, motor and friction value changed by ≤ spread."""
    data = yaml.safe_load(yaml.safe_dump(data))

    def factor(size=None):
        return rng.uniform(1 - spread, 1 + spread, size)

    for link in data["links"]:
        link["mass"] = float(link["mass"]) * factor()
        link["com"] = [float(c) + rng.uniform(-0.05, 0.05) for c in link["com"]]
        i = link["inertia"]
        tensor = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        moments, axes = np.linalg.eigh(tensor)
        spreads = moments.sum() / 2 - moments  # m<x²>, m<y²>, m<z²> along the principal axes
        spreads = spreads * factor(3)  # still a physical body (triangle inequality holds)
        new = axes @ np.diag(spreads.sum() - spreads) @ axes.T
        link["inertia"] = {
            "ixx": float(new[0, 0]), "iyy": float(new[1, 1]), "izz": float(new[2, 2]),
            "ixy": float(new[0, 1]), "ixz": float(new[0, 2]), "iyz": float(new[1, 2]),
        }  # fmt: skip
        link["motor"]["inertia"] = float(link["motor"]["inertia"]) * factor()
        friction = link["friction"]
        friction["viscous"] = float(friction["viscous"]) * factor()
        friction["coulomb"] = [float(c) * factor() for c in friction["coulomb"]]
    return data


def _with_runtime_parameters(data: dict) -> dict:
    """The nominal file with link 2's mass and joint 4's viscous friction as parameters."""
    data = yaml.safe_load(yaml.safe_dump(data))
    links = data.pop("links")
    data["parameters"] = {"m2": links[1]["mass"], "fv4": links[3]["friction"]["viscous"]}
    links[1]["mass"] = "m2"
    links[3]["friction"]["viscous"] = "fv4"
    data["links"] = links
    return data


def _trajectory(rng: np.random.Generator):
    """q(t) = c + Σ_k a_k sin(2π k F0 t) + b_k cos(2π k F0 t), k = 1..5, and its derivatives."""
    k = np.arange(1, 6)
    scale = np.array([0.5 if j == "revolute" else 0.12 for j in JOINTS])[:, None]
    a = rng.normal(size=(4, 5)) * scale / k
    b = rng.normal(size=(4, 5)) * scale / k
    c = rng.uniform(-1, 1, 4) * scale[:, 0]
    w = 2 * np.pi * F0 * k

    def at(t):
        s, co = np.sin(w * t[:, None, None]), np.cos(w * t[:, None, None])
        return (
            c + np.sum(a * s + b * co, axis=-1),
            np.sum(w * (a * co - b * s), axis=-1),
            np.sum(-(w**2) * (a * s + b * co), axis=-1),
        )

    return at


def _torques(reference: ReferenceRobot, q, qd, qdd) -> np.ndarray:
    return np.array([reference.inverse_dynamics(*state) for state in zip(q, qd, qdd)])


def _fresh_states(rng: np.random.Generator, count: int = 150):
    revolute = np.array([j == "revolute" for j in JOINTS])
    q = np.where(
        revolute, rng.uniform(-np.pi, np.pi, (count, 4)), rng.uniform(-0.4, 0.4, (count, 4))
    )
    qd = np.where(revolute, rng.uniform(-2, 2, (count, 4)), rng.uniform(-0.5, 0.5, (count, 4)))
    qdd = np.where(revolute, rng.uniform(-3, 3, (count, 4)), rng.uniform(-1, 1, (count, 4)))
    return q, qd, qdd


def _write_csv(path, columns: dict[str, np.ndarray]) -> None:
    names = list(columns)
    table = np.column_stack([columns[c] for c in names])
    lines = [",".join(names)] + [",".join(repr(float(x)) for x in row) for row in table]
    path.write_text("\n".join(lines) + "\n")


def _columns(prefix: str, values: np.ndarray) -> dict[str, np.ndarray]:
    return {f"{prefix}{j + 1}": values[:, j] for j in range(values.shape[1])}


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """Nominal file, true (perturbed) robot, two logs and fresh states with true torques."""
    rng = np.random.default_rng(20261)
    nominal = _nominal(rng)
    truth = ReferenceRobot.from_yaml(yaml.safe_dump(_perturbed(nominal, rng)))
    folder = tmp_path_factory.mktemp("arm")
    robot_file = folder / "nominal.yaml"
    robot_file.write_text(yaml.safe_dump(_with_runtime_parameters(nominal), sort_keys=False))
    trajectory = _trajectory(rng)

    # (a) 1500 samples over one period, with the exact qd and qdd
    t = np.linspace(0.0, 1 / F0, 1500, endpoint=False)
    q, qd, qdd = trajectory(t)
    tau = _torques(truth, q, qd, qdd)
    noise = NOISE * np.sqrt(np.mean(tau**2, axis=0))
    measured = tau + rng.normal(size=tau.shape) * noise
    log_a = folder / "log_a.csv"
    _write_csv(
        log_a,
        {
            **_columns("q", q),
            **_columns("qd", qd),
            **_columns("qdd", qdd),
            **_columns("tau", measured),
        },
    )

    # (b) t, q and tau only, sampled at 500 Hz over one period
    rate = 500.0
    t_b = np.arange(int(rate / F0)) / rate
    q_b, qd_b, qdd_b = trajectory(t_b)
    tau_b = _torques(truth, q_b, qd_b, qdd_b)
    noise_b = NOISE * np.sqrt(np.mean(tau_b**2, axis=0))
    log_b = folder / "log_b.csv"
    _write_csv(
        log_b,
        {
            "t": t_b,
            **_columns("q", q_b),
            **_columns("tau", tau_b + rng.normal(size=tau_b.shape) * noise_b),
        },
    )

    fresh = _fresh_states(np.random.default_rng(7))
    return {
        "folder": folder,
        "robot_file": robot_file,
        "nominal": ReferenceRobot.from_yaml(yaml.safe_dump(nominal)),
        "truth": truth,
        "log_a": log_a,
        "noise_a": noise,
        "log_b": log_b,
        "noise_b": noise_b,
        "states_b": (q_b, qd_b, qdd_b),
        "rate_b": rate,
        "fresh": fresh,
        "fresh_tau": _torques(truth, *fresh),
    }


def _identify_cli(*args):
    result = CliRunner().invoke(main, ["identify", *map(str, args)])
    assert "Traceback" not in result.output + result.stderr
    return result


def _rms(x) -> np.ndarray:
    return np.sqrt(np.mean(np.asarray(x) ** 2, axis=0))


@pytest.fixture(scope="module")
def identified_a(arm):
    out = arm["folder"] / "identified_a.yaml"
    result = _identify_cli(arm["robot_file"], arm["log_a"], "-o", out)
    assert result.exit_code == 0, result.stderr
    return out, result


# --------------------------------------------------------------------------------------------
# (a) a log with qd and qdd


@pytest.mark.slow
def test_identified_model_predicts_the_true_robot(arm, identified_a):
    out, _ = identified_a
    module = load_module(
        run_generate(out, arm["folder"] / "gen_a", "--target", "numpy")
        / "random_standard_4dof_dynamics.py"
    )
    q, qd, qdd = arm["fresh"]
    truth = arm["fresh_tau"]
    predicted = np.array([module.inverse_dynamics(*s) for s in zip(q, qd, qdd)])
    nominal = _torques(arm["nominal"], q, qd, qdd)
    error, nominal_error, noise = _rms(predicted - truth), _rms(nominal - truth), arm["noise_a"]
    print(
        "(a) prediction RMS / noise per joint:",
        error / noise,
        "nominal / identified:",
        nominal_error / error,
    )
    # the parameter error of 1500 samples × 4 joints leaves far less than the noise itself
    assert np.all(error < 3 * noise), (error, noise)
    _assert_far_better(nominal_error, error, noise)


def _assert_far_better(nominal_error, error, noise) -> None:
    """The nominal model is ≥ 5× worse over all joints (errors in units of each joint's
    noise) and ≥ 3× worse on every joint (a light joint may feel the perturbation less)."""
    pooled = np.sqrt(np.mean((nominal_error / noise) ** 2) / np.mean((error / noise) ** 2))
    assert pooled > 5, (nominal_error, error)
    assert np.all(nominal_error > 3 * error), (nominal_error, error)


@pytest.mark.slow
def test_weighted_least_squares(arm):
    robot = load_robot(arm["robot_file"]).robot
    ordinary = identify(robot, arm["log_a"])
    weighted = identify(robot, arm["log_a"], weighted=True, show_progress=True)  # bar on stderr
    assert weighted.estimate.weighted and not ordinary.estimate.weighted
    model = weighted.model
    q, qd, qdd = arm["fresh"]
    y_b = model.base_regressor(q, qd, qdd)
    error = _rms(y_b @ weighted.estimate.beta - arm["fresh_tau"])
    print("(a, weighted) prediction RMS / noise per joint:", error / arm["noise_a"])
    assert np.all(error < 3 * arm["noise_a"]), error
    # rows scaled by 1/σ_j: the quiet joint's equations count for more, and its residual
    # drops to its noise level (in the ordinary fit the noisy joints' misfit leaks into it)
    quiet = int(np.argmin(arm["noise_a"]))
    assert weighted.estimate.residual_rms[quiet] < ordinary.estimate.residual_rms[quiet]
    assert np.allclose(weighted.estimate.residual_rms, arm["noise_a"], rtol=0.15)
    assert not np.allclose(weighted.estimate.beta, ordinary.estimate.beta, rtol=1e-9)
    # std from σ² (WᵀW)⁻¹ is the spread of the estimate: the true β lies within a few std
    true_beta = np.asarray(model.base.combination) @ reference_standard_parameters(arm["truth"])
    z = (weighted.estimate.beta - true_beta) / weighted.estimate.std
    assert np.max(np.abs(z)) < 5, z


@pytest.mark.slow
def test_cutoff_is_unused_with_measured_velocities(arm):
    robot = load_robot(arm["robot_file"]).robot
    result = identify(robot, arm["log_a"], cutoff=5.0)
    assert [w.message for w in result.warnings] == [
        "--cutoff is not used: the log gives qd and qdd, which are taken as they are"
    ]
    assert result.estimate.correlation == 1.0


# --------------------------------------------------------------------------------------------
# (b) a log with t, q and tau only


@pytest.mark.slow
def test_derivatives_from_the_time_column(arm):
    robot = load_robot(arm["robot_file"]).robot
    log = parse_log(arm["log_b"].read_text(), robot, "log_b.csv")
    from dyngen.identify import derivatives

    q, qd, qdd, _ = derivatives(log, 10.0)
    trim = edge_samples(arm["rate_b"], 10.0)
    assert trim == 100 and q.shape[0] == log.samples - 2 * trim
    exact = [x[trim:-trim] for x in arm["states_b"]]
    # the 10 Hz filter passes the ≤ 1 Hz motion; what is left is the edge transient of q̈
    for got, want, tolerance in zip((q, qd, qdd), exact, (1e-5, 1e-3, 5e-3)):
        assert np.max(np.abs(got - want)) < tolerance * np.max(np.abs(want))
    # filtered white noise: variance σ²/k (k = correlation length in samples)
    noise = np.random.default_rng(3).normal(size=200_000)
    k = LowPass(500.0, 10.0).correlation_length()
    assert math.isclose(np.var(LowPass(500.0, 10.0)(noise)), 1 / k, rel_tol=0.05)


@pytest.mark.slow
def test_identified_from_time_column_predicts_the_true_robot(arm):
    out = arm["folder"] / "identified_b.yaml"
    result = _identify_cli(arm["robot_file"], arm["log_b"], "-o", out, "--quiet")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    identified = ReferenceRobot.from_file(out)  # the independent reference reads the file too
    q, qd, qdd = arm["fresh"]
    predicted = _torques(identified, q, qd, qdd)
    nominal = _torques(arm["nominal"], q, qd, qdd)
    truth = arm["fresh_tau"]
    error, nominal_error, noise = _rms(predicted - truth), _rms(nominal - truth), arm["noise_b"]
    print(
        "(b) prediction RMS / noise per joint:",
        error / noise,
        "nominal / identified:",
        nominal_error / error,
    )
    # Looser than (a): q̇, q̈ are differentiated from filtered q (errors up to ~0.5 % of q̈
    # near the trimmed ends), 200 edge samples are lost, and the residual noise is coloured
    # by the filter; the regressor is filtered in parallel with τ, so the Coulomb jumps
    # that the filter smears do not bias the friction estimates.
    assert np.all(error < 4 * noise), (error, noise)
    _assert_far_better(nominal_error, error, noise)


# --------------------------------------------------------------------------------------------
# (c) the identified file


@pytest.mark.slow
def test_identified_file_loads_and_reproduces_the_estimate(arm):
    """--consistency none: the least-squares estimate completed to standard parameters."""
    out = arm["folder"] / "identified_plain.yaml"
    result = _identify_cli(arm["robot_file"], arm["log_a"], "-o", out, "--consistency", "none")
    assert result.exit_code == 0, result.stderr
    text = out.read_text()
    assert text.startswith("# identified by dyngen from log_a.csv")
    assert "runtime parameters of the nominal file (m2, fv4) are written as their values" in text
    data = yaml.safe_load(text)
    assert "parameters" not in data and isinstance(data["links"][1]["mass"], float)
    loaded = load_robot(out)  # no errors (warnings such as the triangle inequality are fine)
    robot = load_robot(arm["robot_file"]).robot
    assert [link.alpha for link in loaded.robot.links] == [link.alpha for link in robot.links]
    # E π* = β̂: the file's standard parameters reproduce the estimate
    identification = identify(robot, arm["log_a"], str(out), consistency=Consistency.NONE)
    assert identification.yaml == text  # deterministic
    e = np.asarray(identification.model.base.combination)
    pi_file = np.asarray(standard_parameters(loaded.robot))
    beta = identification.estimate.beta
    assert np.allclose(e @ pi_file, beta, rtol=1e-10, atol=1e-12)
    # and π* is the closest such to the nominal π in the scaled norm: S⁻²(π* − π) ⊥ null(E)
    from dyngen.identify import parameter_scales

    model = identification.model
    delta = (identification.pi_star - np.asarray(model.standard)) / parameter_scales(model) ** 2
    _, singular, vt = np.linalg.svd(e)
    null = vt[len(singular) :]
    assert np.max(np.abs(null @ delta)) < 1e-9 * np.max(np.abs(delta))
    assert np.max(np.abs(delta)) > 1e-3  # the correction is real
    # physical: positive masses, PSD inertias, positive rotor inertias and friction (for this
    # seed: min-norm completion leaves about half of such random arms non-physical, warned)
    assert identification.warnings == []


@pytest.mark.slow
def test_non_physical_values_are_warned_where_the_loader_refuses_them(arm):
    robot = load_robot(arm["robot_file"]).robot
    model = identification_problem(robot)
    pi = np.array(model.standard)
    n = robot.dof
    pi[10] = -pi[10]  # link 2: negative mass (its first moments and inertia follow)
    pi[10 * 2 + 4] = -1.0  # link 3: I_xx about the origin far negative: not PSD
    pi[10 * n + 4 * 3] = -0.5  # joint 4: negative rotor inertia
    pi[10 * n + 4 * 0 + 2] = -0.1  # joint 1: negative F_c+
    from dyngen.identify import identified_robot_yaml, physical_warnings

    text = identified_robot_yaml(robot, model, pi, "log.csv")
    warnings = physical_warnings(robot, model, pi, "out.yaml", text)
    keys = {w.key for w in warnings}
    assert {
        "links[1].mass",
        "links[2].inertia",
        "links[3].motor.inertia",
        "links[0].friction",
    } <= keys
    assert all(w.severity == "warning" and w.file == "out.yaml" for w in warnings)
    with pytest.raises(InputError) as refused:
        parse_robot(text, "out.yaml")
    refused_lines = {d.line for d in refused.value.diagnostics if d.severity == "error"}
    assert {w.line for w in warnings} <= refused_lines, (warnings, refused.value.diagnostics)


@pytest.mark.slow
def test_report_lists_estimates_condition_and_residuals(arm, identified_a):
    _, result = identified_a
    report = result.stdout
    assert "condition number of W: " in report and "columns scaled to unit norm: " in report
    for j in range(1, 5):
        unit = "N" if JOINTS[j - 1] == "prismatic" else "N m"
        assert f"  joint {j}: residual RMS " in report and f" {unit} (least squares " in report
        assert "; nominal model " in report
    assert "physical consistency (full): per link the pseudo-inertia" in report
    assert "consistent fit: Clarabel, Solved in " in report
    rows = [line.split() for line in report.splitlines() if line.startswith("  b")]
    model = identification_problem(load_robot(arm["robot_file"]).robot)
    assert len(rows) == model.base.count
    definitions = model.base.describe(model.standard_names)
    for k, row in enumerate(rows):
        assert row[0] == f"b{k + 1}"
        relative = float(row[3])
        assert row[4] == "%"
        assert (row[5] == "poor") == (relative > 10), row
        assert " ".join(row).endswith(definitions[k])
    assert f"wrote {identified_a[0]}" in result.stderr


def _planar_trajectory(samples: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q, q̇, q̈ of two sinusoids over 5 s (exact derivatives), for the planar 2R arm."""
    t = np.linspace(0, 5, samples, endpoint=False)
    q = np.column_stack([np.sin(2 * np.pi * 0.2 * t), 0.5 + np.cos(2 * np.pi * 0.6 * t)])
    qd = np.column_stack(
        [0.4 * np.pi * np.cos(0.4 * np.pi * t), -1.2 * np.pi * np.sin(1.2 * np.pi * t)]
    )
    qdd = np.column_stack(
        [-((0.4 * np.pi) ** 2) * q[:, 0], -((1.2 * np.pi) ** 2) * (q[:, 1] - 0.5)]
    )
    return q, qd, qdd


def test_identified_planar_arm_keeps_exact_angles(tmp_path):
    """A robot without motors or friction in its file: blocks appear only for what is found."""
    robot = load_robot(PLANAR).robot
    reference = ReferenceRobot.from_file(PLANAR)
    q, qd, qdd = _planar_trajectory(300)
    tau = _torques(reference, q, qd, qdd)  # exact: the nominal model is the truth
    _write_csv(
        tmp_path / "log.csv",
        {**_columns("q", q), **_columns("qd", qd), **_columns("qdd", qdd), **_columns("tau", tau)},
    )
    result = identify(robot, tmp_path / "log.csv")
    assert np.allclose(result.estimate.beta, result.model.base.values, atol=1e-9)
    text = result.yaml
    assert "motor:" not in text and "friction:" not in text  # estimated as 0 (round-off)
    assert text.count("alpha: 0\n") == 2
    reloaded = parse_robot(text, "identified.yaml").robot
    # the consistent fit is an interior-point solution: exact to the solver's tolerance
    assert np.allclose(standard_parameters(reloaded), standard_parameters(robot), atol=1e-7)


def test_noisy_log_of_a_robot_without_friction_gives_a_loadable_file(tmp_path):
    """Noise makes some friction and rotor estimates negative; they are written as 0 (with a
    warning), so dyngen accepts the identified file (a review finding)."""
    reference = ReferenceRobot.from_file(PLANAR)
    rng = np.random.default_rng(5)
    q, qd, qdd = _planar_trajectory(400)
    tau = _torques(reference, q, qd, qdd)
    tau = tau + 0.01 * tau.std(axis=0) * rng.standard_normal(tau.shape)
    _write_csv(
        tmp_path / "log.csv",
        {**_columns("q", q), **_columns("qd", qd), **_columns("qdd", qdd), **_columns("tau", tau)},
    )
    result = _identify_cli(PLANAR, tmp_path / "log.csv", "-o", tmp_path / "id.yaml")
    assert result.exit_code == 0, result.output
    loaded = load_robot(tmp_path / "id.yaml").robot  # raises if dyngen refused its own output
    for link in loaded.links:
        if link.friction is not None:
            assert (
                min(
                    link.friction.viscous,
                    link.friction.coulomb_positive,
                    link.friction.coulomb_negative,
                )
                >= 0
            )


# --------------------------------------------------------------------------------------------
# bad logs through the command line


def _planar_log(rows: int = 100, time: bool = False, rate: float = 100.0) -> list[str]:
    rng = np.random.default_rng(1)
    if time:
        header = "t,q1,q2,tau1,tau2"
        data = [[k / rate, *rng.uniform(-1, 1, 4)] for k in range(rows)]
    else:
        header = "q1,q2,qd1,qd2,qdd1,qdd2,tau1,tau2"
        data = [rng.uniform(-1, 1, 8) for _ in range(rows)]
    return [header] + [",".join(f"{x:.6f}" for x in row) for row in data]


def _replace_cell(lines: list[str], line: int, column: int, text: str) -> list[str]:
    cells = lines[line - 1].split(",")
    cells[column] = text
    return [*lines[: line - 1], ",".join(cells), *lines[line:]]


def _column_of(lines: list[str], line: int, cell: int) -> int:
    """1-based character column of cell ``cell`` (0-based) of line ``line``."""
    return sum(len(c) + 1 for c in lines[line - 1].split(",")[:cell]) + 1


def _joint_2_still(lines: list[str]) -> list[str]:
    """q2 constant, qd2 = qdd2 = 0: nothing excites joint 2's rotor and friction."""
    out = [lines[0]]
    for row in lines[1:]:
        cells = row.split(",")
        cells[1], cells[3], cells[5] = "0.1", "0", "0"
        out.append(",".join(cells))
    return out


BAD_LOGS = {
    "missing column": (
        lambda: [
            _planar_log()[0].replace(",tau2", ""),
            *[r.rsplit(",", 1)[0] for r in _planar_log()[1:]],
        ],
        (1, 1, "header"),
        "missing column tau2",
        (),
    ),
    "missing velocities": (
        lambda: ["q1,q2,tau1,tau2", "0,0,0,0"],
        (1, 1, "header"),
        "missing columns qd1..qd2 and qdd1..qdd2, or t",
        (),
    ),
    "unknown column": (
        lambda: [_planar_log()[0].replace("tau2", "tau3"), *_planar_log()[1:]],
        (1, lambda lines: _column_of(lines, 1, 7), "tau3"),
        "unknown column",
        (),
    ),
    "duplicate column": (
        lambda: [_planar_log()[0].replace("qdd2", "qdd1"), *_planar_log()[1:]],
        (1, lambda lines: _column_of(lines, 1, 5), "qdd1"),
        "duplicate column",
        (),
    ),
    "ragged row": (
        lambda: [*_planar_log()[:2], _planar_log()[2].rsplit(",", 1)[0], *_planar_log()[3:]],
        (3, 1, None),
        "ragged row: 7 values, expected 8",
        (),
    ),
    "nan": (
        lambda: _replace_cell(_planar_log(), 4, 7, "nan"),
        (4, lambda lines: _column_of(lines, 4, 7), "tau2"),
        "nan is not a finite number",
        (),
    ),
    "infinity": (
        lambda: _replace_cell(_planar_log(), 6, 0, "-inf"),
        (6, 1, "q1"),
        "-inf is not a finite number",
        (),
    ),
    "non-numeric cell": (
        lambda: _replace_cell(_planar_log(), 5, 2, "fast"),
        (5, lambda lines: _column_of(lines, 5, 2), "qd1"),
        "'fast' is not a number",
        (),
    ),
    "too few samples": (
        lambda: _planar_log(rows=20),
        (21, 1, None),
        "too few samples: the log has 20; identification needs at least 65",
        (),
    ),
    "too short for the filter": (
        lambda: _planar_log(rows=90, time=True, rate=100.0),
        (91, 1, None),
        "too few samples: the log has 90 (0.9 s at 100 Hz; the filter at 10 Hz distorts 20",
        (),
    ),
    "cutoff above nyquist": (
        lambda: _planar_log(rows=400, time=True, rate=100.0),
        (1, 1, "t"),
        "--cutoff 60 Hz is at or above the Nyquist frequency 50 Hz",
        ("--cutoff", "60"),
    ),
    "time not increasing": (
        lambda: _replace_cell(_planar_log(rows=400, time=True), 10, 0, "0.05"),
        (10, 1, "t"),
        "is not after the previous sample's",
        (),
    ),
    "time not uniform": (
        lambda: _replace_cell(_planar_log(rows=400, time=True), 10, 0, "0.0815"),
        (10, 1, "t"),
        "differs from the typical 0.01 s",
        (),
    ),
    "not excited": (
        lambda: _joint_2_still(_planar_log()),
        (1, 1, None),
        "the motion does not excite the base parameter",
        (),
    ),
}


@pytest.mark.parametrize("existing", [False, True], ids=["no-output", "existing-output"])
@pytest.mark.parametrize("case", list(BAD_LOGS))
def test_bad_log_is_reported_and_nothing_written(tmp_path, case, existing):
    make, (line, column, key), fragment, options = BAD_LOGS[case]
    lines = make()
    log = tmp_path / "log.csv"
    log.write_text("\n".join(lines) + "\n")
    out = tmp_path / "identified.yaml"
    if existing:
        out.write_bytes(b"# an earlier identification\n")
    result = _identify_cli(PLANAR, log, "-o", out, *options)
    assert result.exit_code == 1, (result.stdout, result.stderr)
    column = column(lines) if callable(column) else column
    prefix = f"{log}:{line}:{column}: " + (f"{key}: " if key else "")
    diagnostics = [d for d in result.stderr.splitlines() if d.startswith(f"{log}:")]
    assert any(d.startswith(prefix) and fragment in d for d in diagnostics), result.stderr
    assert "nothing was written" in result.stderr
    if existing:
        assert out.read_bytes() == b"# an earlier identification\n"
    else:
        assert not out.exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []  # no temp files


def test_kinematic_runtime_parameters_are_refused(tmp_path):
    data = yaml.safe_load(PLANAR.read_text())
    data["parameters"] = {"a1": 1.0}
    data["links"][0]["a"] = "a1"
    robot_file = tmp_path / "robot.yaml"
    robot_file.write_text(yaml.safe_dump(data, sort_keys=False))
    log = tmp_path / "log.csv"
    log.write_text("\n".join(_planar_log()) + "\n")
    result = _identify_cli(robot_file, log, "-o", tmp_path / "out.yaml")
    assert result.exit_code == 1
    assert f"{robot_file}:1:1: parameters: " in result.stderr and "as numbers" in result.stderr
    assert not (tmp_path / "out.yaml").exists()


def test_output_may_not_overwrite_the_log(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text("\n".join(_planar_log()) + "\n")
    before = log.read_bytes()
    result = _identify_cli(PLANAR, log, "-o", log)
    assert result.exit_code == 1 and "overwrite the log" in result.stderr
    assert log.read_bytes() == before


def test_extra_columns_are_ignored_with_one_note(tmp_path):
    """Currents and a second time stamp beside the required columns: the same estimate as
    without them, and one note naming them (the required columns are still checked)."""
    lines = _planar_log()
    extra = [lines[0] + ",current1,stamp_us"] + [
        f"{row},{k * 0.5},{1000 * k}" for k, row in enumerate(lines[1:])
    ]
    robot = load_robot(PLANAR).robot
    (tmp_path / "plain.csv").write_text("\n".join(lines) + "\n")
    (tmp_path / "extra.csv").write_text("\n".join(extra) + "\n")
    plain = identify(robot, tmp_path / "plain.csv")
    with_extra = identify(robot, tmp_path / "extra.csv")
    assert np.array_equal(plain.estimate.beta, with_extra.estimate.beta)
    notes = [d for d in with_extra.warnings if d.severity == "note"]
    assert len(notes) == 1 and [d for d in plain.warnings if d.severity == "note"] == []
    assert notes[0].message.endswith("ignored: current1, stamp_us")
    column = extra[0].index("current1") + 1
    assert str(notes[0]).startswith(f"{tmp_path / 'extra.csv'}:1:{column}: note: header: ")
    # a required column missing beside a near miss: both reported, as before
    broken = [extra[0].replace("tau2", "torque2"), *extra[1:]]
    (tmp_path / "broken.csv").write_text("\n".join(broken) + "\n")
    with pytest.raises(InputError) as exc:
        identify(robot, tmp_path / "broken.csv")
    text = str(exc.value)
    assert "missing column tau2" in text


def test_validate_on_a_second_log_and_plot_the_fit(arm):
    """--validate: on log (b) of the same true robot the identified model's error is at the
    noise level and below the nominal model's on every joint; --plot writes a PNG."""
    out = arm["folder"] / "identified_validated.yaml"
    figure = arm["folder"] / "fit.png"
    result = _identify_cli(
        arm["robot_file"], arm["log_a"], "-o", out, "--validate", arm["log_b"], "--plot", figure
    )
    assert result.exit_code == 0, result.stderr
    lines = result.stdout.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("  validation on "))
    assert "filtered torques" in lines[start]
    for j, line in enumerate(lines[start + 1 : start + 5]):
        assert line.startswith(f"  joint {j + 1}: ")
        numbers = [float(x) for x in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", line[10:])]
        identified, nominal = numbers[0], numbers[1]
        assert identified < nominal / 3, line
        assert identified < 3 * arm["noise_b"][j], (line, arm["noise_b"][j])
    data = figure.read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n") and len(data) > 10_000
    # the same as the library's validation, computed on the file's parameters
    robot = load_robot(arm["robot_file"]).robot
    identification = identify(robot, arm["log_a"], str(out), validate_path=arm["log_b"])
    assert identification.validation is not None
    assert np.all(identification.validation.identified_rms < identification.validation.nominal_rms)


def test_bad_validation_log_is_reported_and_nothing_written(arm, tmp_path):
    bad = tmp_path / "bad.csv"
    lines = arm["log_b"].read_text().splitlines()
    bad.write_text("\n".join([lines[0].replace("tau2", "tau9"), *lines[1:50]]) + "\n")
    out, figure = tmp_path / "x.yaml", tmp_path / "fit.png"
    result = _identify_cli(
        arm["robot_file"], arm["log_a"], "-o", out, "--validate", bad, "--plot", figure
    )
    assert result.exit_code == 1
    assert f"{bad}:1:" in result.stderr and "tau9" in result.stderr
    assert not out.exists() and not figure.exists()
