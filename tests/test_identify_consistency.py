"""dyngen identify --consistency: the identified file is a physical robot that dyngen accepts.

Every bundled robot, as published and with motors and friction toggled (added where it has
none, removed from the PUMA), gets a "true" robot with masses, centres of mass, inertias
(kept physical: principal spreads scaled), rotor inertias and friction perturbed by up to
±40 %. Its torques along multi-sine motions come from the independent reference
(dyngen.reference), plus Gaussian noise of 1 % of each joint's torque RMS. The consistent
estimate must load without a warning about its inertial data, generate, and fit the log
about as well as least squares.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from conftest import ROOT, load_module, run_generate, slow_unless_fast

from dyngen.cli import main
from dyngen.errors import InputError
from dyngen.identify import identify, physical, write_identified
from dyngen.load import load_robot, parse_robot
from dyngen.model import JointType, default_value
from dyngen.reference import ReferenceRobot

ROBOTS = ("planar2r", "cylindrical3", "scara", "stanford", "puma560", "ur5", "panda")
NOISE = 0.01
F0 = 0.2  # Hz: multi-sine fundamental, 5 harmonics
SAMPLES = 1200


def _numeric_links(name: str, drives: bool) -> dict:
    """The bundled file as a dict, inertial data as numbers; motors and friction given to
    every joint (``drives``) or to none."""
    path = ROOT / "robots" / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    robot = load_robot(path).robot
    rng = np.random.default_rng(len(name))
    for raw, link in zip(data["links"], robot.links, strict=True):
        raw["mass"] = float(default_value(link.mass))
        raw["com"] = [float(default_value(c)) for c in link.com]
        i = [[float(default_value(x)) for x in row] for row in link.inertia]
        raw["inertia"] = {
            "ixx": i[0][0], "iyy": i[1][1], "izz": i[2][2],
            "ixy": i[0][1], "ixz": i[0][2], "iyz": i[1][2],
        }  # fmt: skip
        raw.pop("motor", None)
        raw.pop("friction", None)
        if drives:
            raw["motor"] = {"inertia": float(rng.uniform(1e-4, 5e-4)), "gear_ratio": 50.0}
            raw["friction"] = {
                "viscous": float(rng.uniform(0.5, 2.0)),
                "coulomb": [float(x) for x in rng.uniform(0.5, 1.5, 2)],
            }
    return data


def _perturbed(data: dict, rng: np.random.Generator, spread: float = 0.4) -> dict:
    """Every inertial, motor and friction value changed by ≤ spread; bodies stay physical."""
    data = yaml.safe_load(yaml.safe_dump(data))
    for link in data["links"]:
        link["mass"] *= rng.uniform(1 - spread, 1 + spread)
        link["com"] = [c + rng.uniform(-0.02, 0.02) for c in link["com"]]
        i = link["inertia"]
        tensor = np.array(
            [
                [i["ixx"], i["ixy"], i["ixz"]],
                [i["ixy"], i["iyy"], i["iyz"]],
                [i["ixz"], i["iyz"], i["izz"]],
            ]
        )
        moments, axes = np.linalg.eigh(tensor)
        spreads = np.maximum(moments.sum() / 2 - moments, 0.0)  # published sets break this
        spreads = spreads * rng.uniform(1 - spread, 1 + spread, 3)
        new = axes @ np.diag(spreads.sum() - spreads) @ axes.T
        link["inertia"] = {
            "ixx": float(new[0, 0]), "iyy": float(new[1, 1]), "izz": float(new[2, 2]),
            "ixy": float(new[0, 1]), "ixz": float(new[0, 2]), "iyz": float(new[1, 2]),
        }  # fmt: skip
        if "motor" in link:
            link["motor"]["inertia"] *= rng.uniform(1 - spread, 1 + spread)
            f = link["friction"]
            f["viscous"] *= rng.uniform(1 - spread, 1 + spread)
            f["coulomb"] = [c * rng.uniform(1 - spread, 1 + spread) for c in f["coulomb"]]
    return data


def _log(truth: ReferenceRobot, joints, rng: np.random.Generator, noise: float = NOISE):
    """q, qd, qdd on a multi-sine over one period and the true torques plus noise."""
    n = len(joints)
    k = np.arange(1, 6)
    scale = np.array([0.6 if j is JointType.REVOLUTE else 0.05 for j in joints])[:, None]
    a, b = rng.normal(size=(2, n, 5)) * scale / k
    c = rng.uniform(-0.5, 0.5, n) * scale[:, 0]
    w = 2 * np.pi * F0 * k
    t = np.linspace(0, 1 / F0, SAMPLES, endpoint=False)[:, None, None]
    s, co = np.sin(w * t), np.cos(w * t)
    q = c + np.sum(a * s + b * co, axis=-1)
    qd = np.sum(w * (a * co - b * s), axis=-1)
    qdd = np.sum(-(w**2) * (a * s + b * co), axis=-1)
    tau = np.array([truth.inverse_dynamics(*x) for x in zip(q, qd, qdd)])
    tau += rng.normal(size=tau.shape) * noise * np.sqrt(np.mean(tau**2, axis=0))
    return q, qd, qdd, tau


def _write_log(path, q, qd, qdd, tau) -> None:
    n = q.shape[1]
    names = [f"{p}{j + 1}" for p in ("q", "qd", "qdd", "tau") for j in range(n)]
    table = np.hstack([q, qd, qdd, tau])
    lines = [",".join(names)] + [",".join(repr(float(x)) for x in row) for row in table]
    path.write_text("\n".join(lines) + "\n")


def _case(tmp_path, name: str, drives: bool, noise: float = NOISE, seed: int = 0):
    nominal = _numeric_links(name, drives)
    rng = np.random.default_rng(seed)
    truth_data = _perturbed(nominal, rng)
    truth = ReferenceRobot.from_yaml(yaml.safe_dump(truth_data))
    robot_file = tmp_path / f"{name}.yaml"
    robot_file.write_text(yaml.safe_dump(nominal, sort_keys=False))
    robot = load_robot(robot_file).robot
    log = tmp_path / "log.csv"
    q, qd, qdd, tau = _log(truth, robot.joints, rng, noise)
    _write_log(log, q, qd, qdd, tau)
    return robot, log, truth


@pytest.mark.parametrize("drives", [False, True], ids=["as-published", "drives-toggled"])
@pytest.mark.parametrize(
    "name", [pytest.param(name, marks=slow_unless_fast(name)) for name in ROBOTS]
)
def test_consistent_file_loads_generates_and_fits(tmp_path, name, drives):
    has_drives = name == "puma560"
    robot, log, _ = _case(tmp_path, name, drives != has_drives)
    out = tmp_path / "identified.yaml"
    result = identify(robot, log, str(out))
    assert result.fit is not None and result.fit.status in physical.ACCEPTED
    refused = [w for w in result.warnings if "refuse" in w.message]
    assert refused == [], refused
    write_identified(out, result.yaml)
    loaded = load_robot(out)
    assert loaded.warnings == [], loaded.warnings  # no negative moment, no triangle warning
    # the consistent fit costs little against least squares, joint by joint
    fit = result.fit
    assert fit.costly_joints(0.05) == [], (fit.residual_rms, fit.least_squares_rms)
    assert np.sum(fit.residual_rms**2) <= 1.02 * np.sum(fit.least_squares_rms**2)
    module = load_module(
        run_generate(out, tmp_path / "gen", "--target", "numpy") / f"{robot.name}_dynamics.py"
    )
    q = np.zeros(robot.dof)
    assert np.all(np.isfinite(module.inverse_dynamics(q, q, q)))


@pytest.mark.slow
def test_noise_free_log_is_reproduced_exactly(tmp_path):
    """Truth physical, no noise: the consistent fit is the truth's (where LS clamping was not).

    Clamping negative rotor inertias to 0 after least squares made joint 1's residual
    0.082 N m RMS on fresh states; the consistent fit must predict fresh states as
    well as the noise-free least squares does (to 1e-6 of the torques).
    """
    robot, log, truth = _case(tmp_path, "puma560", True, noise=0.0, seed=3)
    out = tmp_path / "identified.yaml"
    result = identify(robot, log, str(out))
    write_identified(out, result.yaml)
    module = load_module(
        run_generate(out, tmp_path / "gen", "--target", "numpy") / "puma560_dynamics.py"
    )
    rng = np.random.default_rng(9)
    states = rng.uniform(-1.5, 1.5, (100, 3, robot.dof))
    expected = np.array([truth.inverse_dynamics(*s) for s in states])
    predicted = np.array([module.inverse_dynamics(*s) for s in states])
    scale = np.sqrt(np.mean(expected**2, axis=0))
    assert np.all(np.sqrt(np.mean((predicted - expected) ** 2, axis=0)) < 1e-5 * scale)


def test_massless_link_stays_massless(tmp_path):
    """The PUMA's link 1 has mass 0 and inertia only about z: no mass is forced onto it, and
    the file has no round-off residues there."""
    robot, log, _ = _case(tmp_path, "puma560", True, seed=5)
    result = identify(robot, log, str(tmp_path / "identified.yaml"))
    first = yaml.safe_load(result.yaml)["links"][0]
    assert first["mass"] == 0.0
    assert first["com"] == [0.0, 0.0, 0.0]
    inertia = first["inertia"]
    # only izz is identifiable for link 1 (it groups with the rotor's inertia)
    assert all(inertia[k] == 0.0 for k in ("ixy", "ixz", "iyz")), inertia


def test_semidefinite_and_none(tmp_path):
    """semidefinite: the file loads (the triangle inequality may warn); none: least squares
    as before, whose file this log leaves non-physical (warned, refused by the loader)."""
    robot, log, _ = _case(tmp_path, "ur5", True, seed=1)
    semi = identify(
        robot, log, str(tmp_path / "x.yaml"), consistency=physical.Consistency("semidefinite")
    )
    loaded = parse_robot(semi.yaml, "x.yaml")
    assert all("triangle" in w.message for w in loaded.warnings)
    assert semi.fit is not None and semi.fit.costly_joints(0.05) == []
    plain = identify(robot, log, str(tmp_path / "x.yaml"), consistency=physical.Consistency("none"))
    assert plain.fit is None
    assert any("refuse" in w.message for w in plain.warnings)
    with pytest.raises(InputError):
        parse_robot(plain.yaml, "x.yaml")


def test_solver_failure_is_a_clear_error_and_nothing_is_written(tmp_path, monkeypatch):
    robot, log, _ = _case(tmp_path, "planar2r", True)
    monkeypatch.setitem(physical.SOLVER_SETTINGS, "max_iter", 1)
    out = tmp_path / "identified.yaml"
    result = CliRunner().invoke(main, ["identify", str(robot.source), str(log), "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert "physically consistent fit failed" in result.stderr
    assert "MaxIterations" in result.stderr
    assert "--consistency none" in result.stderr
    assert "Traceback" not in result.output + result.stderr
    assert not out.exists()


def test_pseudo_inertia_of_point_masses():
    """J = Σ_k m_k [p_k; 1][p_k; 1]ᵀ for point masses m_k at p_k (Wensing et al. 2017),
    computed here from the points, against pseudo_inertia of their (m, h, I_O)."""
    rng = np.random.default_rng(4)
    points = rng.normal(size=(5, 3))
    masses = rng.uniform(0.1, 2.0, 5)
    m = masses.sum()
    h = masses @ points
    i_o = sum(mk * (p @ p * np.eye(3) - np.outer(p, p)) for mk, p in zip(masses, points))
    params = np.array([m, *h, i_o[0, 0], i_o[0, 1], i_o[0, 2], i_o[1, 1], i_o[1, 2], i_o[2, 2]])
    expected = sum(mk * np.outer([*p, 1.0], [*p, 1.0]) for mk, p in zip(masses, points))
    assert np.allclose(physical.pseudo_inertia(params), expected, rtol=0, atol=1e-12)
    assert np.allclose(physical.from_pseudo_inertia(expected), params, rtol=0, atol=1e-12)


def test_urdf_with_a_mimic_joint(tmp_path):
    """More links than degrees of freedom (the Panda URDF's mimic finger: 9 links, 8 DOF):
    10 parameters per link, 4 per coordinate; the consistent file loads without warnings.
    Torques from the model's own base regressor (the layout, not the dynamics, is tested)."""
    from dyngen.frontend import load_robot_file
    from dyngen.pipeline import identification_problem

    robot = load_robot_file(ROOT / "tests" / "data" / "urdf" / "panda.urdf").robot
    assert len(robot.links) > robot.dof
    model = identification_problem(robot)
    n = robot.dof
    rng = np.random.default_rng(0)
    t = np.linspace(0, 5, 1000, endpoint=False)[:, None, None]
    w = 2 * np.pi * 0.2 * np.arange(1, 6)
    a, b = rng.normal(size=(2, n, 5)) * 0.3 / np.arange(1, 6)
    s, c = np.sin(w * t), np.cos(w * t)
    q = np.sum(a * s + b * c, -1)
    qd = np.sum(w * (a * c - b * s), -1)
    qdd = np.sum(-(w**2) * (a * s + b * c), -1)
    tau = model.base_regressor(q, qd, qdd) @ np.asarray(model.base.values)
    tau += rng.normal(size=tau.shape) * 0.01 * np.sqrt(np.mean(tau**2, axis=0))
    log = tmp_path / "log.csv"
    _write_log(log, q, qd, qdd, tau)
    out = tmp_path / "identified.yaml"
    result = identify(robot, log, str(out))
    assert result.fit is not None and result.fit.costly_joints(0.05) == []
    assert [w for w in result.warnings if "refuse" in w.message] == []
    write_identified(out, result.yaml)
    loaded = load_robot(out)
    assert loaded.warnings == []
    assert len(loaded.robot.links) == len(robot.links) and loaded.robot.dof == n
