"""Stage 6, cli: turns flags into a config, calls the pipeline, and decides exit codes.

Exit status: 0 success; 1 invalid input (diagnostics on stderr, nothing written), a failed
check, or stale outputs under --check;
2 command-line usage error (Click); 3 internal error (a bug: please report it);
130 interrupted by Ctrl-C (SIGINT), 143 by SIGTERM (128 + the signal's number, as shells
report it; no temporary file is left behind).
"""

from __future__ import annotations

import sys
import traceback
from pathlib import Path

import click

from . import __version__, pipeline
from .derive import Method
from .emit import CODE_TARGETS, Target
from .emit.c import Precision, Trigonometry
from .errors import Diagnostic, InputError
from .pipeline import GenerateConfig

AUTO = "auto"  # --method auto: GenerateConfig.method None
EXIT_INVALID = 1
EXIT_INTERNAL = 3
EXIT_STALE = 1  # generate --check: outputs would change
EXIT_INTERRUPTED = 128 + 2  # SIGINT, as shells report it
EXIT_TERMINATED = 128 + 15  # SIGTERM


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt so ``finally`` blocks run."""


def _on_sigterm(signum, frame) -> None:
    raise Terminated()


def _report(diagnostics: list[Diagnostic]) -> None:
    for d in diagnostics:
        click.echo(str(d), err=True)


def _run(action, writes: bool = True) -> None:
    """Run ``action`` and map its outcome onto the exit status (the one place that does).

    ``writes``: whether the command writes files, so that its error summary says that
    nothing was written (``validate``, ``info`` and ``check`` never write, and say only how
    many errors there were).
    """
    import signal
    import threading

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        _outcome(action, "; nothing was written" if writes else "")
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _outcome(action, nothing_written: str) -> None:
    try:
        action()
    except KeyboardInterrupt:
        click.echo("\ndyngen: interrupted (Ctrl-C); no temporary file was left behind", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except Terminated:
        click.echo("dyngen: terminated (SIGTERM); no temporary file was left behind", err=True)
        sys.exit(EXIT_TERMINATED)
    except InputError as exc:
        _report(exc.diagnostics)
        n = sum(d.severity == "error" for d in exc.diagnostics)
        click.echo(f"dyngen: {n} error{'s' if n != 1 else ''}{nothing_written}", err=True)
        sys.exit(EXIT_INVALID)
    except (click.exceptions.Exit, click.ClickException, SystemExit):
        raise
    except OSError as exc:  # the file system refused: a folder missing, a file in the way, no space
        where = f"{exc.filename}: " if exc.filename else ""
        click.echo(f"dyngen: {where}{exc.strerror or exc}{nothing_written}", err=True)
        sys.exit(EXIT_INVALID)
    except Exception:  # a bug in dyngen, not in the input
        click.echo(traceback.format_exc(), err=True)
        click.echo(
            "dyngen: internal error (this is a bug in dyngen, not in your robot file); "
            "please report it with the robot file and the message above."
            + (" Nothing was written." if nothing_written else ""),
            err=True,
        )
        sys.exit(EXIT_INTERNAL)


def _prefix_option(command):
    return click.option(
        "--prefix",
        default=None,
        help="Name for a URDF robot whose <robot name> is not a C identifier.",
    )(command)


def _tree_options(command):
    """--tip LINK and --lock JOINT=VALUE: which joints of a tree are the degrees of freedom."""
    command = click.option(
        "--lock",
        "lock",
        multiple=True,
        metavar="JOINT=VALUE",
        help="Hold a joint at VALUE (rad or m) instead of making it a degree of freedom (repeatable).",
    )(command)
    return click.option(
        "--tip",
        default=None,
        metavar="LINK",
        help="Degrees of freedom: only the movable joints from the base to LINK; the others are held "
        "(their links stay as rigid mass).",
    )(command)


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="dyngen")
def main() -> None:
    """Generate C99 and NumPy dynamics code for serial robot manipulators.

    The robot is described in YAML by its Denavit-Hartenberg table and the mass, centre of
    mass and inertia of each link; dyngen derives B(q) qdd + C(q, qd) qd + G(q) = tau by
    Lagrange's method and writes standalone source that evaluates it.
    """


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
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
    type=click.Choice([AUTO, *(m.value for m in Method)]),
    default=AUTO,
    show_default=True,
    help="Derivation route to write the code from; auto picks, per function, the one with fewer operations.",
)
@click.option(
    "--precision",
    type=click.Choice([p.value for p in Precision]),
    default=Precision.DOUBLE.value,
    show_default=True,
    help="Floating-point type of the C code (float: sinf/cosf, f-suffixed literals, no promotion to double).",
)
@click.option(
    "--trig",
    type=click.Choice([t.value for t in Trigonometry]),
    default=Trigonometry.INLINE.value,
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
    "--frames",
    "frames",
    default=None,
    metavar="F1,F2,…",
    help="Frames that get pose, Jacobian, Jdot-qd and control-terms (B, h, T, J in one call) "
    "functions: link names (link1… in a DH table) or the robot file's 'frames'; default: the "
    "tip (the last link).",
)
@click.option(
    "--derivatives",
    is_flag=True,
    help="Also write inverse_dynamics_derivatives, forward_dynamics_derivatives and "
    "mass_matrix_inverse (large: about 12 000 operations for a 7-joint arm).",
)
@click.option(
    "--compile",
    "compile_library",
    is_flag=True,
    help="Also build lib<name>_dynamics.so beside the NumPy module with this machine's C compiler "
    "($CC, $CFLAGS): the module then runs NumPy calls in it, batches 3-5 times faster per state.",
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
@click.option(
    "--verbose",
    "-v",
    is_flag=True,
    help="Print every stage as it starts (also in a log) and the time of each at the end.",
)
@_tree_options
def generate(
    robot_file: Path,
    targets: tuple[str, ...],
    output: Path,
    prefix: str | None,
    method: str,
    precision: str,
    trig: str,
    frames: str | None,
    derivatives: bool,
    function_list: str | None,
    compile_library: bool,
    check: bool,
    depfile: Path | None,
    strict: bool,
    quiet: bool,
    verbose: bool,
    tip: str | None,
    lock: tuple[str, ...],
) -> None:
    """Write <name>_dynamics.h/.c (target c) and <name>_dynamics.py (target numpy).

    Files whose content would not change are left alone (their mtime stays), so a build
    step reruns nothing downstream.
    """
    if prefix is not None:
        from .load import is_c_identifier

        if not is_c_identifier(prefix):
            raise click.BadParameter(f"{prefix!r} is not a C identifier", param_hint="--prefix")

    chosen_targets = tuple(Target(t) for t in targets) or CODE_TARGETS
    if compile_library and Target.NUMPY not in chosen_targets:
        raise click.UsageError(
            "--compile builds the NumPy module's library: add --target numpy (or name no target)"
        )
    if compile_library and check:
        raise click.UsageError(
            "--check compares text outputs only: run it without --compile (a library built "
            "for another module is refused by the module itself, which warns)"
        )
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
        from .emit.library import BuildError

        loaded = _load(robot_file, strict, tip, lock, prefix)
        config = GenerateConfig(
            targets=chosen_targets,
            prefix=prefix,
            method=None if method == AUTO else Method(method),
            precision=Precision(precision),
            trig=Trigonometry(trig),
            frames=None
            if frames is None
            else tuple(f.strip() for f in frames.split(",") if f.strip()),
            derivatives=derivatives,
            functions=selected,
            library=compile_library,
        )
        stages = _stages(quiet, verbose)
        try:
            files, binaries, warnings = pipeline.generate_with_library(loaded.robot, config, stages)
        except BuildError as exc:
            _end_progress(stages)
            click.echo(f"dyngen: --compile: the library does not build here:\n{exc}", err=True)
            click.echo("dyngen: nothing was written", err=True)
            sys.exit(EXIT_INVALID)
        _end_progress(stages)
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
        extra: dict[Path, str | bytes] = {}
        written: dict[str, str | bytes] = {**files, **binaries}
        if depfile is not None:  # written in the same all-or-nothing step as the outputs
            extra[depfile] = output_files.depfile(
                [output / name for name in sorted(written)], [robot_file]
            )
        changed = output_files.write_outputs(output, written, extra)
        if not quiet:
            for name in sorted(written):
                path = output / name
                state = "wrote" if path in changed else "unchanged"
                click.echo(f"{state} {path}", err=True)

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@_prefix_option
@_tree_options
def validate(
    robot_file: Path, strict: bool, prefix: str | None, tip: str | None, lock: tuple[str, ...]
) -> None:
    """Check a robot description and print a one-line summary."""

    def action() -> None:
        from .derive import derive

        robot = _load(robot_file, strict, tip, lock, prefix).robot
        _warn(pipeline.mass_matrix_warnings(robot, derive(robot)), strict)
        joints = "".join("R" if joint.value == "revolute" else "P" for joint in robot.joints)
        form = f"{robot.convention.value} DH" if robot.convention.is_dh else "joint frames"
        click.echo(
            f"{robot_file}: {robot.name}: {robot.dof} DOF ({joints}), {form}, "
            f"total mass {robot.total_mass:.6g} kg"
        )

    _run(action, writes=False)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
@click.option(
    "--base-parameters", "base", is_flag=True, help="List the base parameters and their count."
)
@click.option("--timings", is_flag=True, help="Show the derivation time per stage.")
@click.option("--json", "as_json", is_flag=True, help="Print the information as JSON, for scripts.")
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@_prefix_option
@_tree_options
def info(
    robot_file: Path,
    base: bool,
    timings: bool,
    as_json: bool,
    strict: bool,
    prefix: str | None,
    tip: str | None,
    lock: tuple[str, ...],
) -> None:
    """Show the robot as a table and what each generated function costs."""

    def action() -> None:
        import json

        from .pipeline import code_unit
        from .report import format_info, robot_info

        robot = _load(robot_file, strict, tip, lock, prefix).robot
        stages = _stages(quiet=False)
        unit = code_unit(robot, GenerateConfig(targets=()), stages)  # counts only, no source
        _end_progress(stages)
        data = robot_info(robot, unit, stages.times if timings else None, base)
        click.echo(json.dumps(data, indent=2) if as_json else format_info(data))

    _run(action, writes=False)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
@click.option(
    "--states",
    default=20,
    show_default=True,
    type=click.IntRange(min=1),
    help="How many random states (q, qd, qdd) to compare at.",
)
@click.option(
    "--seed",
    default=0,
    show_default=True,
    help="Seed of the random states (the same seed gives the same states).",
)
@click.option("--json", "as_json", is_flag=True, help="Print the verdicts as JSON, for scripts.")
@_prefix_option
@_tree_options
def check(
    robot_file: Path,
    states: int,
    seed: int,
    as_json: bool,
    prefix: str | None,
    tip: str | None,
    lock: tuple[str, ...],
) -> None:
    """Compile the generated C here and compare it with the independent numeric Lagrangian.

    Prints the worst error of every function (the regressors through Y pi = tau and
    Yb beta = tau) and PASS or FAIL; exit status 0 or 1.
    """

    def action() -> None:
        import json

        from .check import CompileError, check_robot
        from .emit import render
        from .frontend import is_urdf
        from .robot_file import write_robot_yaml

        robot = _load(robot_file, False, tip, lock, prefix).robot
        stages = _stages(quiet=False)
        unit = pipeline.code_unit(robot, GenerateConfig(targets=(Target.C,)), stages)
        with stages.stage("emit (c)"):
            sources = render(Target.C, unit)
        text = None  # the reference reads YAML: give it the model as robot_file writes it
        if tip is not None or lock or is_urdf(robot_file, robot_file.read_bytes()):
            text = write_robot_yaml(robot)
        base = unit.base.values if unit.base is not None else None
        try:
            with stages.stage("compile and compare"):
                result = check_robot(
                    robot_file,
                    robot,
                    sources,
                    states,
                    seed,
                    text,
                    base_values=base,
                    standard_values=unit.standard,
                )
        except CompileError as exc:
            _end_progress(stages)
            click.echo(f"dyngen check: the generated code does not compile here:\n{exc}", err=True)
            sys.exit(EXIT_INVALID)
        _end_progress(stages)
        _report(list(unit.warnings))
        click.echo(json.dumps(result.as_json(), indent=2) if as_json else result.format())
        if not result.passed:
            sys.exit(EXIT_INVALID)

    _run(action, writes=False)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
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
    help="Picture to write; its suffix picks the format: .png, .svg, .pdf, .jpg or .jpeg.",
)
@_prefix_option
@_tree_options
def show(
    robot_file: Path,
    q_text: str | None,
    output: Path,
    prefix: str | None,
    tip: str | None,
    lock: tuple[str, ...],
) -> None:
    """Draw the chain at a configuration: links, frames, joint axes, centres of mass, gravity."""
    from .show import output_format

    try:
        output_format(output)
    except ValueError as exc:
        raise click.BadParameter(str(exc), param_hint="--output") from exc

    def action() -> None:
        from .show import show as draw

        try:
            robot = _load(robot_file, False, tip, lock, prefix).robot
            path = draw(robot_file, q_text, output, robot)
        except ValueError as exc:
            raise click.BadParameter(str(exc), param_hint="--q") from exc
        except ImportError as exc:
            click.echo(f"dyngen: {exc}", err=True)
            sys.exit(EXIT_INVALID)
        click.echo(f"wrote {path}", err=True)

    _run(action)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
@click.option(
    "--output",
    "-o",
    "output",
    required=True,
    type=click.Path(dir_okay=False, path_type=Path),
    help="Robot YAML file to write (joint-frame form for a URDF).",
)
@click.option("--strict", is_flag=True, help="Treat warnings as errors.")
@_prefix_option
@_tree_options
def convert(
    robot_file: Path,
    output: Path,
    strict: bool,
    prefix: str | None,
    tip: str | None,
    lock: tuple[str, ...],
) -> None:
    """Write ROBOT_FILE (a URDF, or a robot YAML file) as an equivalent robot YAML file.

    Fixed joints are merged and held joints folded in as dyngen models them, so the YAML
    generates the same code; add motors, friction and runtime parameters to it by hand.
    """

    def action() -> None:
        from . import files as output_files
        from .robot_file import write_robot_yaml

        robot = _load(robot_file, strict, tip, lock, prefix).robot
        options = " ".join([f"--tip {tip}"] * (tip is not None) + [f"--lock {x}" for x in lock])
        header = f"written by dyngen convert from {robot_file.name}" + (
            f" ({options})" if options else ""
        )
        header += "".join(f"\n{note}" for note in robot.notes)
        text = write_robot_yaml(robot, header)
        changed = output_files.write_outputs(output.parent, {output.name: text})
        click.echo(f"{'wrote' if changed else 'unchanged'} {output}", err=True)

    _run(action)


def _stages(quiet: bool, verbose: bool = False):
    """Stage timing with live progress on stderr: one self-overwriting line when stderr is a
    terminal, one line per stage with ``-v`` elsewhere (a log), nothing in scripts otherwise."""
    from .progress import Stages

    if quiet:
        return Stages()
    if sys.stderr.isatty():
        return Stages(lambda name: click.echo(f"\r\033[Kdyngen: {name}...", err=True, nl=False))
    if verbose:
        return Stages(lambda name: click.echo(f"dyngen: {name}...", err=True))
    return Stages()


def _end_progress(stages) -> None:
    """Clear the terminal's progress line (a log's lines stay)."""
    if stages.report is not None and sys.stderr.isatty():
        click.echo("\r\033[K", err=True, nl=False)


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


def _load(
    robot_file: Path,
    strict: bool,
    tip: str | None = None,
    lock: tuple[str, ...] = (),
    prefix: str | None = None,
):
    """The robot of a URDF or robot YAML file (see :mod:`dyngen.frontend`); warnings reported."""
    from .frontend import load_robot_file, parse_lock

    loaded = load_robot_file(
        robot_file, str(robot_file), tip, parse_lock(lock, str(robot_file)), prefix
    )
    if strict and loaded.warnings:
        raise InputError(
            [
                Diagnostic(d.file, d.line, d.column, d.key, d.message + " [--strict]")
                for d in loaded.warnings
            ]
        )
    _report(loaded.warnings)
    return loaded


# the options identify and excite share: a file to write, a positive number, --plot, --quiet
_FILE = click.Path(dir_okay=False, path_type=Path)
_POSITIVE = click.FloatRange(min=0, min_open=True)
_QUIET_REPORT = click.option(
    "--quiet", "-q", is_flag=True, help="Print nothing but problems (no report)."
)


def _output_option(what: str):
    """-o/--output FILE, required: ``what`` the command writes there."""
    return click.option("--output", "-o", "output", required=True, type=_FILE, help=what)


def _plot_option(what: str):
    """--plot FILE (parameter ``plot_file``), optional: ``what`` the PNG shows."""
    return click.option("--plot", "plot_file", type=_FILE, default=None, help=what)


@main.command()
@click.argument("robot_file", type=click.Path(path_type=Path))
@click.argument("log_file", type=click.Path(path_type=Path))
@_output_option(
    "Identified robot file to write: the input's with masses, COMs, inertias, motors and friction replaced."
)
@click.option(
    "--cutoff",
    type=_POSITIVE,
    default=None,
    help="Low-pass cutoff in Hz for a log with a time column t, below half its sample rate "
    "(q and tau are filtered, qd and qdd differentiated)  [default: 10]",
)
@click.option(
    "--weighted",
    is_flag=True,
    help="Weighted least squares: joint j's rows scaled by 1/sigma_j, its noise estimated by an ordinary fit.",
)
@click.option(
    "--consistency",
    type=click.Choice(["full", "semidefinite", "none"]),
    default="full",
    show_default=True,
    help="Constrain the estimate to physical bodies: full = per link pseudo-inertia >= 0 (mass, "
    "inertia, triangle inequality), semidefinite = spatial inertia >= 0, none = plain least "
    "squares; rotor inertia and friction >= 0 for full and semidefinite.",
)
@click.option(
    "--validate",
    "validate_log",
    type=_FILE,
    default=None,
    help="A second log (same columns): report the identified and the nominal model's torque RMS error on it per joint.",
)
@_plot_option(
    "PNG to write: measured and predicted torque per joint over time (identified and nominal) and the residuals."
)
@_QUIET_REPORT
def identify(
    robot_file: Path,
    log_file: Path,
    output: Path,
    cutoff: float | None,
    weighted: bool,
    consistency: str,
    validate_log: Path | None,
    plot_file: Path | None,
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
            robot,
            log_file,
            str(output),
            cutoff,
            weighted,
            show_progress,
            consistency=identification.Consistency(consistency),
            validate_path=validate_log,
            plot=plot_file is not None,
        )
        figure: dict[Path, str | bytes] | None = (
            {plot_file: result.plot} if plot_file is not None and result.plot else None
        )
        changed = identification.write_identified(output, result.yaml, figure)
        _report(result.warnings)
        if not quiet:
            click.echo(result.report, nl=False)
            click.echo(f"{'wrote' if changed else 'unchanged'} {output}", err=True)

    _run(action)


@main.command()
@click.argument("robot_file", type=_FILE)
@_output_option(
    "Trajectory CSV to write: t, q1..qN, qd1..qN, qdd1..qN (the reference for the controller)."
)
@click.option("--harmonics", type=click.IntRange(min=1, max=20), default=5, show_default=True)
@click.option(
    "--base-frequency",
    type=_POSITIVE,
    default=0.1,
    show_default=True,
    help="Fundamental f0 in Hz: the trajectory's period is 1/f0.",
)
@click.option(
    "--rate",
    type=_POSITIVE,
    default=100.0,
    show_default=True,
    help="Samples per second in the CSV.",
)
@click.option("--periods", type=click.IntRange(min=1), default=1, show_default=True)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random starts.")
@click.option(
    "--q-range",
    type=(float, float),
    default=None,
    help="Position limits LOWER UPPER (rad or m) for joints whose robot file gives none.",
)
@click.option(
    "--qd-max",
    type=_POSITIVE,
    default=None,
    help="Speed limit for joints whose robot file gives none.",
)
@click.option(
    "--qdd-max",
    type=_POSITIVE,
    default=None,
    help="Acceleration limit for joints whose robot file gives none.",
)
@_plot_option(
    "PNG to write: q, qd and qdd of each joint over one period with its limits (needs matplotlib)."
)
@_QUIET_REPORT
def excite(
    robot_file: Path,
    output: Path,
    harmonics: int,
    base_frequency: float,
    rate: float,
    periods: int,
    seed: int,
    q_range: tuple[float, float] | None,
    qd_max: float | None,
    qdd_max: float | None,
    plot_file: Path | None,
    quiet: bool,
) -> None:
    """Design an excitation trajectory: Fourier series per joint, optimised so that the base
    parameters are well identifiable (log-det of the column-scaled observation matrix),
    within the joint limits less a 5 % margin."""

    def action() -> None:
        from . import excite as excitation
        from .files import write_outputs
        from .pipeline import identification_problem

        robot = _load(robot_file, False).robot
        if plot_file is not None:
            try:
                import matplotlib  # noqa: F401
            except ImportError as exc:
                raise InputError(
                    [
                        Diagnostic(
                            "--plot", 1, 1, "", "--plot needs matplotlib: pip install matplotlib"
                        )
                    ]
                ) from exc
        try:
            limits = excitation.joint_limits(robot, q_range, qd_max, qdd_max)
        except excitation.LimitError as exc:
            raise InputError([Diagnostic(str(robot_file), 1, 1, "limits", str(exc))]) from exc
        try:
            model = identification_problem(robot)
        except ValueError as exc:
            raise InputError([Diagnostic(str(robot_file), 1, 1, "parameters", str(exc))]) from exc
        result = excitation.optimise(model, limits, harmonics, base_frequency, seed)
        text = excitation.trajectory_csv(result, rate, periods)
        parent = output.parent if str(output.parent) else Path(".")
        extra: dict[Path, str | bytes] = {}
        if plot_file is not None:
            extra[plot_file] = excitation.plot_trajectory(result, limits, robot.joint_names)
        write_outputs(parent, {output.name: text}, extra)
        if not quiet:
            click.echo(
                f"excitation for {robot.name}: {harmonics} harmonics of {base_frequency:g} Hz "
                f"(period {1 / base_frequency:g} s), {periods} period(s) at {rate:g} Hz\n"
                f"  column-scaled observation matrix: condition number {result.condition:.4g}, "
                f"log det {result.log_det:.4g} ({result.iterations} SLSQP iterations)\n"
                f"  random feasible trajectories (median of {excitation.RANDOM_DRAWS}): "
                f"condition number {result.random_condition:.4g}, log det {result.random_log_det:.4g}\n"
                f"  limits kept with a {100 * excitation.MARGIN:g} % margin; largest excess over a "
                f"limit on a 10x finer grid: {result.overshoot:.3g}"
            )
            click.echo(f"wrote {output}", err=True)

    _run(action)
