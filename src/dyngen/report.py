"""What ``dyngen info`` shows: the robot as a table, and what the generated code costs.

Everything is first collected as plain data (:func:`robot_info`), which ``--json`` prints
as it is and :func:`format_info` lays out for people. In that data every number is a JSON
number (a runtime parameter at its default); how the file wrote a value that is not a
plain number (``pi/2``, a parameter's name) is under the link's ``"exact"`` key.
"""

from __future__ import annotations

import math

from .emit import CodeUnit
from .linalg import principal_moments
from .model import Parameter, Robot, default_value
from .quantity import Quantity


def _angle_text(x) -> str:
    if isinstance(x, Parameter):
        return x.name
    assert isinstance(x, Quantity)
    if x.pi_multiple is not None:
        p = x.pi_multiple
        if p == 0:
            return "0"
        num, den = p.numerator, p.denominator
        head = {1: "pi", -1: "-pi"}.get(num, f"{num}*pi")
        return head if den == 1 else f"{head}/{den}"
    return f"{x.value:.6g}"


def _number_text(x) -> str:
    return x.name if isinstance(x, Parameter) else f"{float(x):.6g}"


def _exact_text(x) -> str | None:
    """How the file wrote ``x`` when a float does not say it: a parameter's name, k*pi/n."""
    if isinstance(x, Parameter):
        return x.name
    if isinstance(x, Quantity) and x.pi_multiple is not None and x.pi_multiple != 0:
        return _angle_text(x)
    return None


def robot_info(
    robot: Robot,
    unit: CodeUnit | None = None,
    timings: dict[str, float] | None = None,
    base_parameters: bool = False,
) -> dict:
    """The robot and (given ``unit``) its generated functions, as JSON-ready data."""
    links = []
    for i, link in enumerate(robot.links):
        inertia = [[default_value(v) for v in row] for row in link.inertia]
        entry = {
            "link": i + 1,
            "name": robot.link_name(i),
            "joint": link.joint.value,
            "joint_name": robot.joint_name(i),
        }
        values: dict = {"mass": link.mass}
        if link.frame is None:
            geometry = {"a": link.a, "alpha": link.alpha, "d": link.d, "theta": link.theta}
            entry.update({key: default_value(v) for key, v in geometry.items()})
            values.update(geometry)
        else:
            entry.update(
                parent=robot.parents[i] + 1,
                xyz=list(link.frame.translation),
                rpy=list(link.frame.rpy),
                axis=list(link.frame.axis),
            )
            if link.mimic is not None:
                entry["mimic"] = {
                    "link": link.mimic.master + 1,
                    "multiplier": link.mimic.multiplier,
                    "offset": link.mimic.offset,
                }
        entry.update(
            {
                "mass": default_value(link.mass),
                "com": [default_value(v) for v in link.com],
                "inertia": inertia,
                "principal_moments": list(principal_moments(tuple(tuple(r) for r in inertia))),
            }
        )
        exact = {key: t for key, v in values.items() if (t := _exact_text(v)) is not None}
        if exact:
            entry["exact"] = exact
        if link.motor is not None:
            entry["motor"] = {
                "inertia": default_value(link.motor.inertia),
                "gear_ratio": default_value(link.motor.gear_ratio),
            }
        if link.friction is not None:
            f = link.friction
            entry["friction"] = {
                "viscous": default_value(f.viscous),
                "coulomb": [default_value(f.coulomb_positive), default_value(f.coulomb_negative)],
            }
        links.append(entry)
    info: dict = {
        "name": robot.name,
        "dof": robot.dof,
        "joint_names": list(robot.joint_names),
        "convention": robot.convention.value,
        "gravity": [default_value(g) for g in robot.gravity],
        "total_mass": robot.total_mass,
        "parameters": {p.name: p.default for p in robot.parameters},
        "links": links,
    }
    if not robot.convention.is_dh:
        info["base"] = robot.base_name
        info["coordinates"] = list(robot.joint_names)
        info["notes"] = list(robot.notes)
    if unit is not None:
        info["functions"] = {
            f.spec.name: {
                "operations": f.program.operations,
                "counts": dict(f.program.op_counts),
                "route": f.method.value,
            }
            for f in unit.functions
        }
        if base_parameters and unit.base is not None:
            from .derive.regressor import parameter_names

            info["base_parameters"] = {
                "count": unit.base.count,
                "standard_count": len(unit.standard),
                "definitions": unit.base.describe(parameter_names(robot)),
                "values": list(unit.base.values),
            }
        elif base_parameters:
            info["base_parameters"] = None
    if timings is not None:
        info["timings"] = timings
    return info


def format_info(info: dict) -> str:
    """A readable table of :func:`robot_info`'s data."""
    g = ", ".join(f"{x:g}" for x in info["gravity"])
    lines = [
        f"{info['name']}: {info['dof']} DOF, {info['convention']} DH, total mass {info['total_mass']:.6g} kg, "
        f"gravity [{g}] m/s^2",
    ]
    if info["parameters"]:
        lines.append(
            "runtime parameters: "
            + ", ".join(f"{k} = {v:g}" for k, v in info["parameters"].items())
        )
    if "coordinates" in info:
        return _format_frames(info, lines)
    header = (
        f"{'link':>4}  {'joint':<9} {'a [m]':>9} {'alpha':>8} {'d [m]':>9} {'theta':>8} {'mass [kg]':>10}  "
        f"{'com [m]':<28} principal moments [kg m^2]"
    )
    lines += ["", header]
    for link in info["links"]:
        com = "[" + ", ".join(f"{c:.4g}" for c in link["com"]) + "]"
        moments = ", ".join(f"{m:.4g}" for m in link["principal_moments"])
        exact = link.get("exact", {})
        a, alpha, d, theta = (
            exact.get(key, "0" if link[key] == 0 else f"{link[key]:.6g}")
            for key in ("a", "alpha", "d", "theta")
        )
        lines.append(
            f"{link['link']:>4}  {link['joint']:<9} {a:>9} {alpha:>8} {d:>9} "
            f"{theta:>8} {link['mass']:>10.5g}  {com:<28} {moments}"
        )
        extras = []
        if "motor" in link:
            extras.append(
                f"motor I_m {link['motor']['inertia']:g} kg m^2, k_r {link['motor']['gear_ratio']:g}"
            )
        if "friction" in link:
            fc = link["friction"]["coulomb"]
            extras.append(f"friction F_v {link['friction']['viscous']:g}, F_c {fc[0]:g}/{fc[1]:g}")
        if extras:
            lines.append(f"{'':>6}{'; '.join(extras)}")
    return _format_tail(info, lines)


def _format_frames(info: dict, lines: list[str]) -> str:
    """The link table of a robot given by joint frames (URDF or the YAML frame form)."""
    lines[0] = lines[0].replace("frames DH", "joint frames")
    lines.append(
        "degrees of freedom: "
        + ", ".join(f"q{k + 1} {name}" for k, name in enumerate(info["coordinates"]))
    )
    lines += [f"note: {n}" for n in info["notes"]]
    lines += [
        "",
        f"{'link':>4}  {'name':<22} {'parent':>6}  {'joint':<22} {'type':<9} {'axis':<20} "
        f"{'mass [kg]':>10}  {'com [m]':<28} principal moments [kg m^2]",
    ]
    for link in info["links"]:
        com = "[" + ", ".join(f"{c:.4g}" for c in link["com"]) + "]"
        axis = "[" + ", ".join(f"{c:.4g}" for c in link["axis"]) + "]"
        moments = ", ".join(f"{m:.4g}" for m in link["principal_moments"])
        parent = "base" if link["parent"] == 0 else str(link["parent"])
        lines.append(
            f"{link['link']:>4}  {link['name']:<22} {parent:>6}  {link['joint_name']:<22} "
            f"{link['joint']:<9} {axis:<20} {link['mass']:>10.5g}  {com:<28} {moments}"
        )
        origin = ", ".join(f"{c:.6g}" for c in link["xyz"])
        rpy = ", ".join(f"{c:.6g}" for c in link["rpy"])
        extras = [f"origin xyz [{origin}] rpy [{rpy}]"]
        if "mimic" in link:
            m = link["mimic"]
            extras.append(f"mimic: q = {m['multiplier']:g} q(link {m['link']}) + {m['offset']:g}")
        if "motor" in link:
            extras.append(
                f"motor I_m {link['motor']['inertia']:g} kg m^2, k_r {link['motor']['gear_ratio']:g}"
            )
        if "friction" in link:
            fc = link["friction"]["coulomb"]
            extras.append(f"friction F_v {link['friction']['viscous']:g}, F_c {fc[0]:g}/{fc[1]:g}")
        lines.append(f"{'':>6}{'; '.join(extras)}")
    return _format_tail(info, lines)


def _format_tail(info: dict, lines: list[str]) -> str:
    if "functions" in info:
        lines += [
            "",
            f"{'function':<20}{'operations':>11}  {'route':<10} breakdown (after sharing)",
        ]
        for name, f in info["functions"].items():
            breakdown = " ".join(f"{op} {n}" for op, n in f["counts"].items())
            lines.append(f"{name:<20}{f['operations']:>11}  {f['route']:<10} {breakdown}")
    if "base_parameters" in info:
        bp = info["base_parameters"]
        lines.append("")
        if bp is None:
            lines.append("no base parameters: the regressor depends on runtime parameters")
        else:
            lines.append(
                f"{bp['count']} base parameters (of {bp['standard_count']} standard ones):"
            )
            lines += [
                f"  {d}    = {v:.6g}" for d, v in zip(bp["definitions"], bp["values"], strict=True)
            ]
    if "timings" in info:
        lines += ["", "derivation time per stage:"]
        lines += [f"  {name:<36}{t:8.3f} s" for name, t in info["timings"].items()]
        lines.append(f"  {'total':<36}{math.fsum(info['timings'].values()):8.3f} s")
    return "\n".join(lines)
