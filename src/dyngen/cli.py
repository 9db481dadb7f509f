"""Stage 6, cli: turns flags into a config, calls the pipeline, and decides exit codes.

Exit status: 0 success; 1 invalid input (diagnostics on stderr, nothing written), a failed
check, or stale outputs under --check;
2 command-line usage error (Click); 3 internal error (a bug: please report it).
"""

from __future__ import annotations

import sys
import traceback
from pathlib import Path

import click

from . import __version__, pipeline
from .emit import CODE_TARGETS, Target
from .errors import Diagnostic, InputError
from .load import load_robot
from .pipeline import AUTO, GenerateConfig, generate_sources

EXIT_INVALID = 1
EXIT_INTERNAL = 3
EXIT_STALE = 1  # generate --check: outputs would change


def _report(diagnostics: list[Diagnostic]) -> None:
    for d in diagnostics:
        click.echo(str(d), err=True)


def _run(action) -> None:
    """Run ``action`` and map its outcome onto the exit status (the one place that does)."""
    try:
        action()
    except InputError as exc:
        _report(exc.diagnostics)
        n = sum(d.severity == "error" for d in exc.diagnostics)
        click.echo(f"dyngen: {n} error{'s' if n != 1 else ''}; nothing was written", err=True)
        sys.exit(EXIT_INVALID)
    except (click.exceptions.Exit, click.ClickException, SystemExit, KeyboardInterrupt):
        raise
    except OSError as exc:  # the file system refused: a folder missing, a file in the way, no space
        where = f"{exc.filename}: " if exc.filename else ""
        click.echo(f"dyngen: {where}{exc.strerror or exc}; nothing was written", err=True)
        sys.exit(EXIT_INVALID)
    except Exception:  # a bug in dyngen, not in the input
        click.echo(traceback.format_exc(), err=True)
        click.echo(
            "dyngen: internal error (this is a bug in dyngen, not in your robot file); "
            "please report it with the robot file and the message above. Nothing was written.",
            err=True,
        )
        sys.exit(EXIT_INTERNAL)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dyngen")
def main() -> None:
    """Generate C99 and NumPy dynamics code for serial robot manipulators.

    The robot is described in YAML by its Denavit-Hartenberg table and the mass, centre of
    mass and inertia of each link; dyngen derives B(q) qdd + C(q, qd) qd + G(q) = tau by
    Lagrange's method and writes standalone source that evaluates it.
    """


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--target",
    "-t",
    "targets",
    multiple=True,
    type=click.Choice([t.value for t in Target]),
    help="What to generate (repeatable): c, numpy; for robots of up to 3 joints also latex or markdown "
    "(closed-form equations). Default: c and numpy.",
)
@click.option(
    "--output",
    "-o",
    "output",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("."),
    show_default=True,
    help="Folder for the generated files (created if missing).",
)
@click.option(
    "--prefix",
    default=None,
    help="Prefix of every generated symbol and file name; default: the robot's name.",
)
@click.option(
    "--method",
    type=click.Choice([AUTO, "recursive", "lagrange"]),
    default=AUTO,
    show_default=True,
    help="Derivation route to write the code from; auto picks, per function, the one with fewer operations.",
)
@click.option(
    "--precision",
    type=click.Choice(["double", "float"]),
    default="double",
    show_default=True,
    help="Floating-point type of the C code (float: sinf/cosf, f-suffixed literals, no promotion to double).",
)
@click.option(
    "--trig",
    type=click.Choice(["inline", "libm", "nolibm"]),
    default="inline",
    show_default=True,
    help="C trigonometry: inline (one vectorisable sincos of all angles, a few ulp of libm; libm for "
    "|q| > 1e4 rad in float, 1e5 in double, NaN, inf), libm calls, or nolibm (inline, and an integer "
    "reduction instead of libm for huge angles: no sin/cos linked, NaN/inf propagate).",
)
@click.option(
    "--functions",
    "function_list",
    default=None,
    metavar="NAME,NAME,...",
    help="Write only these functions (and their helpers), e.g. gravity,inverse_dynamics,mass_matrix; "
    "the header names the ones left out. Default: all.",
)
@click.option(
    "--check",
    is_flag=True,
    help="Write nothing; exit 0 if the outputs are up to date, 1 if they would change (naming them).",
)
@click.option(
    "--depfile",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Also write a Make-format dependency file: every output depends on the robot file.",
)
@click.option("--strict", is_flag=True, help="Treat warnings about the robot file as errors.")
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but problems.")
@click.option("--verbose", "-v", is_flag=True, help="Print the time of every stage.")
def generate(
    robot_file: Path,
    targets: tuple[str, ...],
    output: Path,
    prefix: str | None,
    method: str,
    precision: str,
    trig: str,
    function_list: str | None,
    check: bool,
    depfile: Path | None,
    strict: bool,
    quiet: bool,
    verbose: bool,
) -> None:
    """Write <name>_dynamics.h/.c (target c) and <name>_dynamics.py (target numpy).

    Files whose content would not change are left alone (their mtime stays), so a build
    step reruns nothing downstream.
    """
    if prefix is not None:
        from .load import is_c_identifier

        if not is_c_identifier(prefix):
            raise click.BadParameter(f"{prefix!r} is not a C identifier", param_hint="--prefix")

    selected = None
    if function_list is not None:
        from .functions import select_functions

        try:
            selected = select_functions(function_list)
        except ValueError as exc:
            click.echo(f"dyngen: --functions: {exc}; nothing was written", err=True)
            sys.exit(EXIT_INVALID)

    def action() -> None:
        from . import files as output_files

        loaded = _load(robot_file, strict)
        config = GenerateConfig(
            targets=tuple(Target(t) for t in targets) or CODE_TARGETS,
            prefix=prefix,
            method=method,
            precision=precision,
            trig=trig,
            functions=selected,
        )
        stages = _stages(quiet)
        files, warnings = pipeline.generate(loaded.robot, config, stages)
        if stages.report is not None:
            click.echo("\r\033[K", err=True, nl=False)  # clear the progress line
        if verbose:
            click.echo(stages.summary(), err=True)
        _warn(warnings, strict)
        if check:
            stale = output_files.stale_outputs(output, files)
            for path in stale:
                click.echo(f"stale: {path}", err=True)
            if stale:
                sys.exit(EXIT_STALE)
            if not quiet:
                click.echo(f"up to date: {len(files)} files in {output}", err=True)
            return
        extra = {}
        if depfile is not None:  # written in the same all-or-nothing step as the outputs
            extra[depfile] = output_files.depfile(
                [output / name for name in sorted(files)], [robot_file]
            )
        changed = output_files.write_outputs(output, files, extra)
        if not quiet:
            for name in sorted(files):
                path = output / name
                state = "wrote" if path in changed else "unchanged"
                click.echo(f"{state} {path}", err=True)

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
def validate(robot_file: Path, strict: bool) -> None:
    """Check a robot description and print a one-line summary."""

    def action() -> None:
        from .derive import derive

        robot = _load(robot_file, strict).robot
        _warn(pipeline.mass_matrix_warnings(robot, derive(robot)), strict)
        joints = "".join("R" if link.joint.value == "revolute" else "P" for link in robot.links)
        click.echo(
            f"{robot_file}: {robot.name}: {robot.dof} DOF ({joints}), {robot.convention.value} DH, "
            f"total mass {robot.total_mass:.6g} kg"
        )

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--base-parameters", "base", is_flag=True, help="List the base parameters and their count."
)
@click.option("--timings", is_flag=True, help="Show the derivation time per stage.")
@click.option("--json", "as_json", is_flag=True, help="Print the information as JSON, for scripts.")
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
def info(robot_file: Path, base: bool, timings: bool, as_json: bool, strict: bool) -> None:
    """Show the robot as a table and what each generated function costs."""

    def action() -> None:
        import json

        from .pipeline import code_unit
        from .progress import Stages
        from .report import format_info, robot_info

        robot = _load(robot_file, strict).robot
        stages = Stages()
        unit = code_unit(robot, GenerateConfig(targets=()), stages)  # counts only, no source
        data = robot_info(robot, unit, stages.times if timings else None, base)
        click.echo(json.dumps(data, indent=2) if as_json else format_info(data))

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--states",
    default=20,
    show_default=True,
    type=click.IntRange(min=1),
    help="Random states to compare at.",
)
@click.option("--seed", default=0, show_default=True, help="Seed of the random states.")
def check(robot_file: Path, states: int, seed: int) -> None:
    """Compile the generated C here and compare it with the independent numeric Lagrangian.

    Prints the worst error of every function and PASS or FAIL; exit status 0 or 1.
    """

    def action() -> None:
        from .check import CompileError, check_robot

        robot = _load(robot_file, False).robot
        sources = generate_sources(robot, GenerateConfig(targets=(Target.C,)))
        try:
            result = check_robot(robot_file, robot, sources, states, seed)
        except CompileError as exc:
            click.echo(f"dyngen check: the generated code does not compile here:\n{exc}", err=True)
            sys.exit(EXIT_INVALID)
        click.echo(result.format())
        if not result.passed:
            sys.exit(EXIT_INVALID)

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--q",
    "q_text",
    default=None,
    metavar="Q1,Q2,...",
    help="Configuration, one value per joint (rad or m; pi expressions allowed); default all 0. "
    "Write --q=-0.5,... when the first value is negative.",
)
@click.option(
    "--output",
    "-o",
    type=click.Path(dir_okay=False, path_type=Path),
    default=Path("robot.png"),
    show_default=True,
    help="PNG file to write.",
)
def show(robot_file: Path, q_text: str | None, output: Path) -> None:
    """Draw the chain at a configuration: links, frames, joint axes, centres of mass, gravity."""

    def action() -> None:
        from .show import show as draw

        try:
            path = draw(robot_file, q_text, output)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--q") from exc
        except ImportError as exc:
            click.echo(f"dyngen show: {exc}", err=True)
            sys.exit(EXIT_INVALID)
        click.echo(f"wrote {path}", err=True)

    _run(action)


def _stages(quiet: bool):
    """Stage timing, with a progress line on stderr only when it is a terminal (never in scripts)."""
    from .progress import Stages

    if quiet or not sys.stderr.isatty():
        return Stages()
    return Stages(lambda name: click.echo(f"\r\033[Kdyngen: {name}...", err=True, nl=False))


def _warn(warnings: list[Diagnostic], strict: bool) -> None:
    """Report warnings about the model; under --strict they are errors (nothing is written)."""
    if strict and warnings:
        raise InputError(
            [
                Diagnostic(d.file, d.line, d.column, d.key, d.message + " [--strict]")
                for d in warnings
            ]
        )
    _report(warnings)


def _load(robot_file: Path, strict: bool):
    loaded = load_robot(robot_file)
    if strict and loaded.warnings:
        raise InputError(
            [
                Diagnostic(d.file, d.line, d.column, d.key, d.message + " [--strict]")
                for d in loaded.warnings
            ]
        )
    _report(loaded.warnings)
    return loaded


@main.command()
@click.argument("robot_file", type=click.Path(dir_okay=False, path_type=Path))
@click.argument("log_file", type=click.Path(dir_okay=False, path_type=Path))
@click.option(
    "--output",
    "-o",
    "output",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Identified robot file to write: the input's with masses, COMs, inertias, motors and friction replaced.",
)
@click.option(
    "--cutoff",
    type=click.FloatRange(min=0, min_open=True),
    default=None,
    help="Low-pass cutoff in Hz for a log with a time column t, below half its sample rate "
    "(q and tau are filtered, qd and qdd differentiated)  [default: 10]",
)
@click.option(
    "--weighted",
    is_flag=True,
    help="Weighted least squares: joint j's rows scaled by 1/sigma_j, its noise estimated by an ordinary fit.",
)
@click.option("--quiet", "-q", is_flag=True, help="Print nothing but problems (no report).")
def identify(
    robot_file: Path,
    log_file: Path,
    output: Path,
    cutoff: float | None,
    weighted: bool,
    quiet: bool,
) -> None:
    """Estimate the dynamic parameters from a log; write the identified robot file.

    LOG_FILE is CSV with a header row: q1..qN, tau1..tauN and either qd1..qdN, qdd1..qddN or
    a time column t in seconds (uniform sampling). The report (base parameters with their
    standard deviations, condition numbers, residual RMS per joint) goes to stdout.
    """

    def action() -> None:
        from . import identify as identification

        robot = _load(robot_file, False).robot
        show_progress = not quiet and sys.stderr.isatty()
        result = identification.identify(
            robot, log_file, str(output), cutoff, weighted, show_progress
        )
        changed = identification.write_identified(output, result.yaml)
        _report(result.warnings)
        if not quiet:
            click.echo(result.report, nl=False)
            click.echo(f"{'wrote' if changed else 'unchanged'} {output}", err=True)

    _run(action)
