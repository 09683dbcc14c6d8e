"""``baxter-dh calibrate``: a chain and a measured log -> the calibrated chain, written as
``convert`` writes it (docs/calibration.md).

Only typer and the standard library at start-up; numpy, yourdfpy and scipy load inside.
"""

from __future__ import annotations

import typer

from baxter_dh_cli import defaults
from baxter_dh_cli.cli.common import (
    _fail,
    _read_input,
    _usage,
    check_convention,
    parse_xacro_args,
    sandbox_policy,
    self_check_mode,
)
from baxter_dh_cli.cli.options import (
    AllowEnv,
    AllowPaths,
    BaseLink,
    ChainName,
    NoSandbox,
    NoSelfCheck,
    PackagePaths,
    SelfCheckMode,
    TipLink,
    XacroArgs,
)

FRAME_HELP = (
    "Known {what}: x,y,z or x,y,z,roll,pitch,yaw (m, rad), or a JSON file with a 4x4 matrix "
    "(a calibrated JSON's own). Default: identified with the chain."
)


def calibrate(
    input: str | None = typer.Argument(
        None, metavar="INPUT", help="A .urdf or xacro file, - for stdin; none: the bundled Baxter."
    ),
    measured: str = typer.Option(
        ...,
        "--measured",
        "-m",
        help="The log: joint columns and x y z, optionally roll pitch yaw or qx qy qz qw "
        "(as compare --measured).",
        metavar="LOG.csv",
    ),
    arg: XacroArgs = (),
    package_path: PackagePaths = (),
    allow_path: AllowPaths = (),
    allow_env: AllowEnv = (),
    no_sandbox: NoSandbox = False,
    chain: ChainName = None,
    base: BaseLink = None,
    tip: TipLink = None,
    measurement_frame: str | None = typer.Option(
        None,
        "--measurement-frame",
        help=FRAME_HELP.format(what="pose of the chain's base link in the tracker's frame"),
        metavar="FRAME",
    ),
    marker: str | None = typer.Option(
        None,
        "--marker",
        help=FRAME_HELP.format(what="pose of the measured frame (or point) in the tip link"),
        metavar="FRAME",
    ),
    loss: str = typer.Option(
        "linear", "--loss", help="linear (least squares), or a robust loss: soft_l1, huber, cauchy, arctan."
    ),
    folds: int = typer.Option(5, "--folds", min=0, help="k of the k-fold validation (0: none)."),
    max_residual: float = typer.Option(
        1.0,
        "--max-residual",
        min=0.0,
        help="Refuse a fit whose RMS residual is above this (mm and mrad): a wrong chain, unit or column.",
    ),
    max_evaluations: int | None = typer.Option(  # noqa: UP045
        None,
        "--max-evaluations",
        min=1,
        help="Stop the fit after this many evaluations of the residuals; one that has not converged "
        "by then is an error (default: scipy's, 100 per parameter).",
        metavar="N",
    ),
    convention: str = typer.Option("standard", "--convention", "-c", help="standard or modified (Craig)."),
    placement: str = typer.Option("conventional", "--placement", help="conventional or joint (as convert)."),
    fmt: str | None = typer.Option(
        None, "--format", "-f", help="Output format, as convert's.", metavar="FORMAT"
    ),
    output: str | None = typer.Option(
        None, "--output", "-o", help="Output file (- for stdout). Written atomically."
    ),
    urdf_out: str | None = typer.Option(
        None,
        "--urdf-out",
        help="Also write the description with the chain's joint origins calibrated.",
        metavar="FILE",
    ),
    plot_path: str | None = typer.Option(
        None,
        "--plot",
        help="Also draw the residuals per pose, before, after, held out (.png or .svg).",
        metavar="FILE",
    ),
    samples: int = typer.Option(
        defaults.SAMPLES, "--samples", "-n", min=0, help="Configurations to verify on."
    ),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the verification and of the folds."),
    tolerance: float = typer.Option(
        defaults.TOLERANCE, "--tolerance", min=0.0, help="Largest accepted error, m and rad."
    ),
    self_check: SelfCheckMode = None,
    no_self_check: NoSelfCheck = False,
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No summary on stderr: errors only."),
) -> None:
    """Calibrate a chain from measured poses or points: the output is what convert writes, for
    the calibrated robot, mapping the measurement frame to the measured frame.

    Examples:

    \b
      baxter-dh calibrate --chain left --measured left.csv -o left_calibrated.m
      baxter-dh calibrate ur5.urdf --tip tool0 -m tracker.csv -o ur5.json --urdf-out ur5_cal.urdf
      baxter-dh calibrate -m points.csv --marker 0,0,0.05 --plot residuals.png -o cal.json
    """
    from baxter_dh_cli.cli.convert import _format, _matlab_function

    xargs = parse_xacro_args(arg)
    check_convention(convention)
    if placement not in ("conventional", "joint"):
        raise _usage(f"--placement {placement}: use conventional or joint")
    policy = sandbox_policy(allow_path, allow_env, no_sandbox)
    the_format = _format(fmt, output)
    to_file = output not in (None, "-")
    function = _matlab_function(output) if to_file and the_format == "matlab" else None
    from baxter_dh_cli.errors import ConversionError

    try:
        _run(
            input,
            measured,
            dict(
                args=xargs,
                package_paths=tuple(package_path),
                convention=convention,
                placement=placement,
                samples=samples,
                seed=seed,
                tolerance=tolerance,
                sandbox=policy,
                exact=True,
            ),
            chain=chain,
            base=base,
            tip=tip,
            frames=(measurement_frame, marker),
            fit=dict(
                loss=loss, folds=folds, max_residual=max_residual, seed=seed, max_evaluations=max_evaluations
            ),
            the_format=the_format,
            output=output,
            function=function,
            urdf_out=urdf_out,
            plot_path=plot_path,
            self_check=self_check_mode(self_check, no_self_check),
            quiet=quiet,
        )
    except ConversionError as e:
        raise _fail(str(e), e.exit_code) from None


def _run(
    input,
    measured,
    request,
    *,
    chain,
    base,
    tip,
    frames,
    fit,
    the_format,
    output,
    function,
    urdf_out,
    plot_path,
    self_check,
    quiet,
) -> None:
    from baxter_dh_cli import api, export
    from baxter_dh_cli import output as out
    from baxter_dh_cli.analysis import trajectory
    from baxter_dh_cli.calibration import frames as frames_mod
    from baxter_dh_cli.calibration import identify, report
    from baxter_dh_cli.calibration import log as log_mod
    from baxter_dh_cli.calibration import urdf as urdf_mod
    from baxter_dh_cli.messages import Stderr
    from baxter_dh_cli.model import chain as chain_mod
    from baxter_dh_cli.model import verify
    from baxter_dh_cli.source import load

    to_file = output not in (None, "-")
    targets = [t for t in (output if to_file else None, urdf_out, plot_path) if t is not None]
    if len(set(targets)) != len(targets):
        raise _usage("-o, --urdf-out and --plot must name different files")
    if plot_path is not None:
        from baxter_dh_cli.analysis import plot

        plot.image_format(plot_path)
        plot.pyplot()
    for target in targets:
        out.check_target(target)
    known_frame = None if frames[0] is None else frames_mod.parse(frames[0], "--measurement-frame")
    known_marker = None if frames[1] is None else frames_mod.parse(frames[1], "--marker")
    r = api.request_of(**request)
    path, stdin_text = _read_input([input] if input else [])
    source, urdf = load.load_and_parse(
        path, r.args, r.package_paths, stdin_text=stdin_text, sandbox=r.sandbox
    )
    with api.naming(source.label):
        name, b, t = api.select_chain(urdf, chain, base, tip)
        nominal = chain_mod.extract(urdf, b, t)  # as written: a calibration starts from the file's numbers
    log = log_mod.from_measured(measured, trajectory.read_measured(measured, nominal.variables, points=True))
    options = identify.Options(measurement_frame=known_frame, marker=known_marker, **fit)
    result = identify.calibrate(nominal, log, options)
    block = report.block(result)
    conv = api.convert_given_chain(
        source, urdf, result.chain, r, chain_name=name, calibration=block, near=nominal
    )
    err = Stderr()
    for line in conv.warnings:
        err.line(f"warning: {line}")
    if not quiet:
        from baxter_dh_cli.export import to_table as table

        for line in report.lines(result, log):
            err.line(line)
        if not (the_format == "table" and not to_file):
            err.lines(table.lines(conv, False))
    if conv.report is not None and not conv.report.passed:
        verify.require(conv.report, conv.source.label, conv.chain)
    # Everything is computed before anything is written: a failure leaves no file behind.
    on_terminal = the_format == "table" and not to_file and out.stdout_is_terminal()
    text = "" if on_terminal else export.render(conv, the_format, self_check=self_check, name=function)
    urdf_text = None
    if urdf_out is not None:
        urdf_text = urdf_mod.corrected(
            source.urdf,
            urdf_mod.origins(urdf, result.model, result.x),
            source.label,
            urdf_mod.axes(urdf, result.model),
        )
    if plot_path is not None:
        from baxter_dh_cli.analysis import calibration_plot

        calibration_plot.figure(result, plot_path)
        if not quiet:
            err.line(f"wrote {plot_path}")
    if urdf_text is not None:
        out.write_atomic(urdf_out, urdf_text)
        if not quiet:
            err.line(f"wrote {urdf_out} (the description, calibrated)")
    if to_file:
        out.write_atomic(output, text)
        if not quiet:
            err.line(f"wrote {output} ({the_format})")
    elif on_terminal:  # as convert shows it: rich's table, on the terminal's width
        import sys

        from baxter_dh_cli.export import to_table
        from baxter_dh_cli.messages import console as make_console

        terminal = make_console(sys.stdout)
        for item in to_table.renderables(conv):
            terminal.print(item)
    else:
        out.write_stdout(text)
