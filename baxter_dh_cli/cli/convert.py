"""``baxter-dh convert``: one description, one chain, one output (or a batch with --out-dir)."""

from __future__ import annotations

import sys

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

FORMAT_HELP = (
    "Output format: json, csv, markdown (md), rtb-matlab, rst-matlab, matlab, rtb-python, "
    "rtb-python-ets, latex (tex), table. Default: from the -o suffix (.json .csv .md .m .py .tex .txt); "
    "table on a terminal; json into a pipe."
)


def convert(
    ctx: typer.Context,
    inputs: list[str] | None = typer.Argument(
        None,
        metavar="INPUT",
        help="A .urdf or xacro file, - for stdin; none: the bundled Baxter. With --out-dir: files, folders.",
    ),
    arg: XacroArgs = (),
    package_path: PackagePaths = (),
    allow_path: AllowPaths = (),
    allow_env: AllowEnv = (),
    no_sandbox: NoSandbox = False,
    chain: ChainName = None,
    base: BaseLink = None,
    tip: TipLink = None,
    convention: str = typer.Option(
        "standard",
        "--convention",
        "-c",
        help="standard (Denavit-Hartenberg, the paper's) or modified (Craig).",
    ),
    placement: str = typer.Option(
        "conventional",
        "--placement",
        help="conventional (a manufacturer's frames: base frame, offsets 0) or joint (frame 0 at joint 1).",
    ),
    srdf: str | None = typer.Option(  # noqa: UP045
        None,
        "--srdf",
        help="A MoveIt SRDF: its group_states become named poses in every format, its chain groups "
        "named chains for --chain (the bundled Baxter has tuck and untuck).",
    ),
    exact: bool = typer.Option(
        False, "--exact", help="Keep rounded angles (1.5708 for pi/2) as written; no idealisation."
    ),
    fmt: list[str] = typer.Option(
        [], "--format", "-f", help=FORMAT_HELP + " Repeatable with --out-dir.", metavar="FORMAT"
    ),
    output: str | None = typer.Option(
        None, "--output", "-o", help="Output file (- for stdout). Written atomically."
    ),
    out_dir: str | None = typer.Option(
        None,
        "--out-dir",
        "-d",
        help="Batch: write <stem>[_<chain>].<ext> per file and chain into this folder (created if missing).",
    ),
    all_chains: bool = typer.Option(
        False, "--all-chains", help="Batch: every chain 'chains' lists (leaf chains, arms, named chains)."
    ),
    report: str | None = typer.Option(
        None, "--report", help="Batch: write one record per file and chain (JSON, or --report-format junit)."
    ),
    report_format: str = typer.Option(
        "json",
        "--report-format",
        metavar="json|junit",
        help="Batch: the --report's format: json, or junit (JUnit XML, a test case per chain, for CI).",
    ),
    config: str | None = typer.Option(
        None,
        "--config",
        metavar="FILE.toml",
        help="Batch: the robots, chains and options from a TOML file, or a pyproject.toml's "
        "[tool.baxter-dh] (docs/usage.md); with --check, --report, --jobs, -q, -v only.",
    ),
    jobs: int | None = typer.Option(
        None,
        "--jobs",
        "-j",
        min=1,
        help="Batch: convert in up to this many processes (at most one per CPU). Default: one per "
        "CPU for 8 files a CPU or more (Linux), else 1.",
        show_default=False,
    ),
    check: bool = typer.Option(
        False,
        "--check",
        help="Batch: compare with the files already in --out-dir instead of writing; exit 1 on a difference.",
    ),
    samples: int = typer.Option(
        defaults.SAMPLES,
        "--samples",
        "-n",
        min=0,
        help="Random configurations to verify on, besides the zero pose.",
    ),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the random configurations."),
    tolerance: float = typer.Option(
        defaults.TOLERANCE, "--tolerance", min=0.0, help="Largest accepted error, in m and rad."
    ),
    force: bool = typer.Option(
        False, "--force", help="Write the output even when verification fails (exit code still 3)."
    ),
    self_check: SelfCheckMode = None,
    no_self_check: NoSelfCheck = False,
    verify_dynamics: bool = typer.Option(
        False,
        "--verify-dynamics",
        help="Also compare joint torques (Newton-Euler) of the DH model with the URDF chain's (N·m).",
    ),
    gravity: str = typer.Option(
        defaults.gravity_text(),
        "--gravity",
        help="Gravity gx,gy,gz (m/s²) in the URDF root frame, for dynamics.",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No summary or notices on stderr: errors only."),
    verbose: bool = typer.Option(
        False, "--verbose", "-v", help="Also show xacro's warnings and every joint merged for dynamics."
    ),
) -> None:
    """Convert a chain of a URDF/xacro description to a DH table, verified against the URDF.

    Examples:

    \b
      baxter-dh convert                              # bundled Baxter, left arm, table
      baxter-dh convert --chain right -f json -o right.json
      baxter-dh convert arm.urdf.xacro -a gripper:=false -p ~/ws/src --tip tool0 -o arm.m
      baxter-dh convert robots/ --out-dir models -f json -f rtb-matlab --report report.json
      baxter-dh convert --config models.toml --check    # a chain per robot (docs/usage.md)

    Sandbox (on by default): a description reads files only inside the input's folder tree and
    its package folders, and no environment variables; --allow-path, --allow-env and
    --no-sandbox widen it (docs/security.md).
    """
    if report_format not in ("json", "junit"):
        raise _usage(f"--report-format {report_format}: use json or junit")
    if config is not None:
        _run_config(ctx, config, report, report_format, jobs, check, quiet)
    if report_format != "json" and report is None and out_dir is not None:
        raise _usage(f"--report-format {report_format} needs --report FILE")
    xargs = parse_xacro_args(arg)
    check_convention(convention)
    if placement not in ("conventional", "joint"):
        raise _usage(f"--placement {placement}: use conventional or joint")
    g = _parse_gravity(gravity)
    self_check = self_check_mode(self_check, no_self_check)
    policy = sandbox_policy(allow_path, allow_env, no_sandbox)
    if out_dir is not None:
        if output is not None:
            raise _usage("-o and --out-dir do not go together")
        from baxter_dh_cli import api
        from baxter_dh_cli.batch import run as batch
        from baxter_dh_cli.errors import ConversionError

        if srdf is not None:  # read once here: a bad SRDF is one error, not one per input
            try:
                api.srdf_of(srdf)
            except ConversionError as e:
                raise _fail(str(e), e.exit_code) from None

        formats = tuple(_canonical_format(f) for f in fmt) or ("json",)
        request = api.Request(
            args=xargs,
            package_paths=tuple(package_path),
            chain=chain,
            base=base,
            tip=tip,
            convention=convention,
            placement=placement,
            exact=exact,
            samples=samples,
            seed=seed,
            tolerance=tolerance,
            verify_dynamics=verify_dynamics,
            gravity=g,
            sandbox=policy,
            srdf=srdf,
        )
        options = batch.Options(
            formats=formats,
            request=request,
            all_chains=all_chains,
            self_check=self_check,
            committed=out_dir if check else None,
        )
        from baxter_dh_cli.cli.batch import run_batch
        from baxter_dh_cli.messages import console

        try:
            code = run_batch(
                inputs or [],
                out_dir,
                options,
                report,
                jobs,
                check,
                quiet,
                console(),
                report_format=report_format,
            )
        except ConversionError as e:  # the report cannot be written (a full disk)
            raise _fail(str(e), e.exit_code) from None
        raise typer.Exit(code)
    for flag, used in (
        ("--all-chains", all_chains),
        ("--report", report),
        ("--report-format", report_format != "json"),
        ("--check", check),
        ("--jobs", (jobs or 1) > 1),
    ):
        if used:
            raise _usage(f"{flag} needs --out-dir")
    if len(fmt) > 1:
        raise _usage("several -f formats need --out-dir")
    _convert_one(
        inputs,
        fmt[0] if fmt else None,
        output,
        dict(
            args=xargs,
            package_paths=package_path,
            chain=chain,
            base=base,
            tip=tip,
            convention=convention,
            samples=samples,
            seed=seed,
            tolerance=tolerance,
            verify_dynamics=verify_dynamics,
            gravity=g,
            sandbox=policy,
            placement=placement,
            exact=exact,
            srdf=srdf,
        ),
        force=force,
        self_check=self_check,
        quiet=quiet,
        verbose=verbose,
    )


# What may go with --config: how the batch runs, never what it converts (that is the file's).
_WITH_CONFIG = {"config", "check", "report", "report_format", "jobs", "quiet", "verbose"}


def _given(ctx: typer.Context, name: str) -> bool:
    """Whether option ``name`` was given on the command line (not its default)."""
    source = ctx.get_parameter_source(name)
    return source is not None and source.name == "COMMANDLINE"


def _run_config(ctx: typer.Context, config: str, report, report_format: str, jobs: int | None, check, quiet):
    """--config FILE: the file's robots as one batch; exits with the batch's code."""
    from baxter_dh_cli.errors import ConversionError

    for param in ctx.command.params:
        if param.name in _WITH_CONFIG or param.name is None:
            continue
        if _given(ctx, param.name):
            flag = "INPUT" if param.name == "inputs" else param.opts[0]
            raise _usage(f"{flag} does not go with --config: set it in {config} (per robot or at the top)")
    from baxter_dh_cli.batch import config as config_mod
    from baxter_dh_cli.cli.batch import run_config
    from baxter_dh_cli.messages import console

    try:
        found = config_mod.load(config)
        if _given(ctx, "report_format") and report is None and found.report is None:
            raise _usage(f"--report-format {report_format} needs --report FILE (or report = ... in {config})")
        code = run_config(
            found,
            report if report is not None else found.report,
            report_format if _given(ctx, "report_format") else found.report_format,
            jobs if _given(ctx, "jobs") else found.workers,
            check,
            quiet,
            console(),
        )
    except ConversionError as e:
        raise _fail(str(e), e.exit_code) from None
    raise typer.Exit(code)


def _format(fmt: str | None, output: str | None) -> str:
    from baxter_dh_cli import export

    if fmt is not None:
        return _canonical_format(fmt)
    if output and output != "-":
        found = export.from_suffix(output)
        if found is None:
            raise _usage(f"-o {output}: cannot tell the format from the file name; add -f FORMAT")
        return found
    from baxter_dh_cli.output import stdout_is_terminal

    return "table" if stdout_is_terminal() else "json"


def _parse_gravity(text: str) -> tuple[float, float, float]:
    import math

    try:
        values = tuple(float(v) for v in text.replace(" ", "").split(","))
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise _usage(f"--gravity {text}: expected three numbers gx,gy,gz")
    return values


def _canonical_format(name: str) -> str:
    from baxter_dh_cli import export

    canonical = export.canonical(name)
    if canonical is None:
        raise _usage(f"-f {name}: unknown format; choose one of {', '.join(export.format_names())}")
    return canonical


def _matlab_function(output: str) -> str:
    """-f matlab names the function after the file it is written to (its stem), or refuses."""
    from pathlib import Path

    from baxter_dh_cli.export import to_matlab as matlab

    name = Path(output).name
    stem = name[: -len(".m")] if name.endswith(".m") else Path(name).stem
    problem = matlab.name_problem(stem)
    if problem:
        raise _usage(f"-o {output}: {problem}")
    return stem


def _is_folder(path: str) -> bool:
    import os

    try:
        return os.path.isdir(path)
    except (OSError, ValueError):  # a name with a NUL: the reader says what is wrong
        return False


def _convert_one(inputs, fmt, output, options: dict, *, force, self_check, quiet, verbose) -> None:
    """One input, one chain, one output: ``options`` are api.convert's keywords."""
    from baxter_dh_cli import api, export
    from baxter_dh_cli import output as out
    from baxter_dh_cli.errors import ConversionError
    from baxter_dh_cli.messages import Stderr
    from baxter_dh_cli.model import verify

    the_format = _format(fmt, output)
    to_file = output not in (None, "-")
    function = _matlab_function(output) if to_file and the_format == "matlab" else None
    try:
        if to_file:
            out.check_target(output)
        path, stdin_text = _read_input(inputs)
        if path not in (None, "-") and _is_folder(path):
            raise _fail(
                f"{path}: is a directory, not a URDF or xacro file; to convert every description in "
                f"it, add --out-dir FOLDER",
                1,
            )
        conv = api.convert(path, stdin_text=stdin_text, **options)
        err = Stderr()
        for line in conv.warnings:
            err.line(f"warning: {line}")
        if verbose:
            for line in conv.source.warnings:
                err.line(f"xacro: {line}")
        table_on_terminal = the_format == "table" and not to_file and out.stdout_is_terminal()
        # -f table on stdout is the summary itself: said once, not on stderr as well
        table_on_stdout = the_format == "table" and not to_file
        if not quiet and not table_on_stdout:
            from baxter_dh_cli.export import to_table as table

            err.lines(table.lines(conv, verbose, err.width))
        if not quiet and table_on_stdout:  # rounded angles made exact: said (the summary says it
            for line in conv.notices:  # too, and the JSON records it as idealisation)
                err.line(line)
        failed = conv.report is not None and not conv.report.passed
        dyn_report = conv.dynamics.report if conv.dynamics is not None else None
        dyn_failed = dyn_report is not None and not dyn_report.passed
        if failed or dyn_failed:
            if not force:
                if failed:
                    verify.require(conv.report, conv.source.label, conv.chain)
                verify.require(dyn_report, conv.source.label)
            err.line("verification failed; writing anyway (--force)", "bold red")
        if table_on_terminal:
            from baxter_dh_cli.export import to_table as table
            from baxter_dh_cli.messages import console as make_console

            console = make_console(sys.stdout)
            for item in table.renderables(conv, console.width):
                console.print(item)
        else:
            text = export.render(conv, the_format, self_check=self_check, name=function)
            if to_file:
                out.write_atomic(output, text)
                if not quiet:
                    err.line(f"wrote {output} ({the_format})")
            else:
                out.write_stdout(text)
        if failed or dyn_failed:
            raise typer.Exit(3)
    except ConversionError as e:
        raise _fail(str(e), e.exit_code) from None
