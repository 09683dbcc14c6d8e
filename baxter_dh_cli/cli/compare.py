"""``baxter-dh compare`` and ``baxter-dh plot`` (registered in cli.py).

Only typer and the standard library are imported here; numpy, yourdfpy and matplotlib load
inside the commands.
"""

from __future__ import annotations

import typer

from baxter_dh_cli import defaults
from baxter_dh_cli.cli.options import (
    AllowEnv,
    AllowPaths,
    BaseLink,
    ChainName,
    NoSandbox,
    PackagePaths,
    TipLink,
    XacroArgs,
)

INPUT_HELP = "A .urdf or xacro file, - for stdin; none: the bundled Baxter."
DH_HELP = (
    "The DH table to test: a .json or .csv file in this tool's format, or a built-in table: "
    "paper (Ju et al. Table 1, frame 0 in the arm mount), paper-literal (formula (4) as base -> frame 0), "
    "rtb (Robotics Toolbox models.DH.Baxter)."
)


def _cli():
    """The helpers every command shares (clicommon: not cli.py, which imports this module)."""
    from baxter_dh_cli.cli import common as clicommon

    return clicommon


def _setup(cli, cmp, input, xargs, package_path, chain, base, tip, convention, policy, srdf=None):
    """Read INPUT (or stdin, or the bundled Baxter) and extract the chain, under the sandbox."""
    path, stdin_text = cli._read_input([input] if input else [])
    return cmp.setup(
        path,
        args=xargs,
        package_paths=package_path,
        chain=chain,
        base=base,
        tip=tip,
        convention=convention,
        stdin_text=stdin_text,
        sandbox=policy,
        srdf=srdf,
    )


SRDF_HELP = (
    "A MoveIt SRDF: its group_states are named poses for --pose (the bundled Baxter has its own: "
    "tuck, untuck), its chain groups named chains for --chain."
)


def _fail(cli, error):
    """A ConversionError as one line on stderr, with its exit code."""
    return cli._fail(str(error), error.exit_code)


POSES = ("zero", "tuck", "untuck")


def _not_a_pose(cli, input) -> None:
    """``plot -q untuck``: -q is --quiet, so "untuck" came as INPUT; say what was meant."""
    import os

    if input in POSES and not os.path.exists(input):
        raise cli._usage(f"INPUT {input}: no such file; for the pose use --pose {input} (-q is --quiet)")


def _label_pose(value: str, named=()) -> str:
    return value if value in ("zero", "tuck", "untuck") or value in named else f"[{value}]"


def compare(
    input: str | None = typer.Argument(None, metavar="[INPUT]", help=INPUT_HELP),  # noqa: UP045
    arg: XacroArgs = (),
    package_path: PackagePaths = (),
    allow_path: AllowPaths = (),
    allow_env: AllowEnv = (),
    no_sandbox: NoSandbox = False,
    chain: ChainName = None,
    base: BaseLink = None,
    tip: TipLink = None,
    dh_table: str | None = typer.Option(None, "--dh", help=DH_HELP, metavar="TABLE"),
    convention: str = typer.Option(
        "standard", "--convention", "-c", help="Convention of a CSV table (JSON and built-ins carry theirs)."
    ),
    exact: bool = typer.Option(
        False, "--exact", help="Compare with the URDF as written (rounded angles not idealised)."
    ),
    measured: str | None = typer.Option(
        None,
        "--measured",
        help="CSV of joint angles and measured tip poses (x y z roll pitch yaw, units in the header): "
        "the reference, as in the paper's experiment 2. Points alone (x y z): position errors only.",
        metavar="FILE.csv",
    ),
    trajectory: str = typer.Option(
        "random",
        "--trajectory",
        "-t",
        help="Configurations: random (within the limits), tuck-untuck (Baxter), named poses joined by "
        "commas (home,up,home: linear in joint space), or a CSV of joint angles.",
        metavar="random|tuck-untuck|A,B,...|FILE.csv",
    ),
    pose: list[str] = typer.Option(
        [],
        "--pose",
        help="Compare at this configuration: zero, a named pose (the SRDF's, Baxter's tuck, untuck) "
        'or "q1,...,qn" (rad); repeatable.',
        metavar="POSE",
    ),
    srdf: str | None = typer.Option(None, "--srdf", help=SRDF_HELP),  # noqa: UP045
    samples: int = typer.Option(defaults.SAMPLES, "--samples", "-n", min=1, help="Random configurations."),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the random configurations."),
    steps: int = typer.Option(50, "--steps", min=1, help="tuck-untuck: steps per segment."),
    frame: str | None = typer.Option(
        None,
        "--frame",
        help="Link to express both poses in (default: the table's base link; measured: the URDF root).",
    ),
    fmt: str = typer.Option("table", "--format", "-f", help="table (on stderr) or json (on stdout, or -o)."),
    output: str | None = typer.Option(None, "--output", "-o", help="Write the JSON here (implies -f json)."),
    plot_path: str | None = typer.Option(
        None,
        "--plot",
        help="Draw model and reference over the motion and the errors (the paper's Fig. 8).",
        metavar="FILE.png|svg",
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No table on stderr."),
) -> None:
    """Compare a DH table with the URDF (or with measured poses): the paper's formula (5).

    Δ = model − reference per axis: Δx Δy Δz in mm, Δroll Δpitch Δyaw in mrad (URDF rpy),
    reported as the largest |Δ| and the signed mean, with the largest position distance.

    Examples:

    \b
      baxter-dh compare --dh paper                       # the paper's Table 1 vs the bundled Baxter
      baxter-dh compare --chain right --dh rtb -f json
      baxter-dh compare --dh paper --trajectory tuck-untuck --plot fig8.png
      baxter-dh compare --dh left.json --measured robot_log.csv

    Sandbox (on by default): a description reads files only inside the input's folder tree and
    its package folders, and no environment variables; --allow-path, --allow-env and
    --no-sandbox widen it (docs/security.md).
    """
    cli = _cli()
    xargs = cli.parse_xacro_args(arg)
    if fmt not in ("table", "json"):
        raise cli._usage(f"-f {fmt}: compare prints table or json")
    cli.check_convention(convention)
    if measured is not None and trajectory != "random":
        raise cli._usage("--measured brings its own configurations; leave out --trajectory")
    if output is not None:
        fmt = "json"
    policy = cli.sandbox_policy(allow_path, allow_env, no_sandbox)
    from baxter_dh_cli.analysis import compare as cmp
    from baxter_dh_cli.errors import ConversionError

    try:
        if plot_path is not None:
            from baxter_dh_cli import output as out
            from baxter_dh_cli.analysis import plot

            plot.image_format(plot_path)
            out.check_target(plot_path)
            plot.pyplot()
        if output not in (None, "-"):
            from baxter_dh_cli import output as out

            out.check_target(output)
        path, stdin_text = cli._read_input([input] if input else [])
        result = cmp.compare(
            path,
            dh_table=dh_table,
            measured=measured,
            args=xargs,
            package_paths=package_path,
            chain=chain,
            base=base,
            tip=tip,
            convention=convention,
            trajectory_kind=trajectory,
            samples=samples,
            seed=seed,
            steps=steps,
            frame=frame,
            stdin_text=stdin_text,
            sandbox=policy,
            exact=exact,
            poses=list(pose) or None,
            srdf=srdf,
        )
        if not quiet:
            from baxter_dh_cli.messages import console

            for line in result.notices:  # the URDF compared with is the idealised one
                cli._say(line)
            _print_table(console(), result)
        if plot_path is not None:
            from baxter_dh_cli.analysis import plot

            plot.trajectory(result, plot_path)
            if not quiet:
                cli._say(f"wrote {plot_path}")
        if fmt == "json":
            import json

            from baxter_dh_cli import output as out

            text = json.dumps(result.document(), indent=2) + "\n"
            if output not in (None, "-"):
                from baxter_dh_cli import output as out

                out.write_atomic(output, text)
            else:
                out.write_stdout(text)
    except ConversionError as e:
        raise _fail(cli, e) from None


def _print_table(console, result) -> None:
    from rich.table import Table

    from baxter_dh_cli.analysis import compare as cmp

    c = result.chain
    kind = result.configurations.get("kind")
    where = {
        "random": f"{result.samples} random configurations (seed {result.configurations.get('seed')})",
        "tuck-untuck": f"tuck -> untuck -> tuck, {result.samples} configurations",
        "poses": f"{' -> '.join(result.configurations.get('poses') or [])}, {result.samples} configurations",
    }.get(kind, f"{result.samples} configurations from {result.configurations.get('path')}")
    robot = f"{c['robot']} {c['name']}" if c["name"] else c["robot"]
    title = (
        f"{result.model['label']} - {result.reference['label']} (formula (5)): {robot} "
        f"{c['base_link']} -> {c['tip_link']}, in {result.frame}; {where}"
    )
    # the title on its own line: a table's title wraps at the table's width
    console.print(title, markup=False, highlight=False, soft_wrap=True)
    table = Table()
    table.add_column("")
    shown = len(cmp.LABELS) if result.orientation else 3  # points alone: no orientation columns
    for label, unit in zip(cmp.LABELS[:shown], cmp.UNITS[:shown], strict=True):
        table.add_column(f"Δ{label} ({unit})", justify="right")
    table.add_row("max |Δ|", *(f"{v:.4g}" for v in result.max[:shown]))
    table.add_row("mean Δ", *(f"{v:.4g}" for v in result.mean[:shown]))
    console.print(table)
    doc = result.document()
    line = f"largest position distance {doc['max_position_mm']:.4g} mm (mean {doc['mean_position_mm']:.4g}); "
    if result.orientation:
        rot, mean_rot = doc["max_orientation_mrad"], doc["mean_orientation_mrad"]
        line += f"largest rotation {rot:.4g} mrad (mean {mean_rot:.4g})"
    else:
        line += "orientation not measured (a log of points): position errors only"
    console.print(line, markup=False, highlight=False, soft_wrap=True)
    if result.near_singular:
        console.print(
            f"{result.near_singular} of {result.samples} poses are within 1° of pitch ±90°, where roll and "
            f"yaw are ill-defined: their Δroll Δpitch Δyaw are the roll, pitch, yaw of the difference "
            f"rotation R_refᵀ·R_model",
            markup=False,
            highlight=False,
            soft_wrap=True,
        )


def plot(
    input: str | None = typer.Argument(None, metavar="[INPUT]", help=INPUT_HELP),  # noqa: UP045
    output: str = typer.Option(
        ..., "--output", "-o", help="The figure: .png or .svg.", metavar="FILE.png|svg"
    ),
    q: str = typer.Option(
        "zero",
        "--pose",
        "--q",
        help="The configuration: zero, a named pose (--srdf's; Baxter's tuck, untuck) or "
        '"q1,...,qn" (rad). --q is the old name.',
        metavar="POSE",
    ),
    degrees: bool = typer.Option(False, "--degrees", help="--pose values are in degrees."),
    arg: XacroArgs = (),
    package_path: PackagePaths = (),
    allow_path: AllowPaths = (),
    allow_env: AllowEnv = (),
    no_sandbox: NoSandbox = False,
    chain: list[str] = typer.Option(
        [],
        "--chain",
        help="A named chain of a known robot (Baxter: left, right, head); repeat it to draw several "
        "chains in one figure (--chain left --chain right).",
    ),
    base: BaseLink = None,
    tip: TipLink = None,
    convention: str = typer.Option("standard", "--convention", "-c", help="standard or modified DH frames."),
    dh_table: str | None = typer.Option(
        None,
        "--dh",
        help="Draw this table's frames instead of the derived one (see compare --dh).",
        metavar="TABLE",
    ),
    title: str | None = typer.Option(None, "--title", help="Replace the figure's title."),
    view: str | None = typer.Option(
        None,
        "--view",
        help="The camera: elevation and azimuth in degrees, ELEV,AZIM (matplotlib's default: 30,-60).",
        metavar="ELEV,AZIM",
    ),
    srdf: str | None = typer.Option(None, "--srdf", help=SRDF_HELP),  # noqa: UP045
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No message on stderr."),
) -> None:
    """Draw the chain at a configuration: DH frames beside the URDF's joint frames (the paper's Fig. 7, 9).

    Examples:

    \b
      baxter-dh plot --pose untuck -o left_untuck.png
      baxter-dh plot --chain right --pose "0,-30,0,60,0,30,0" --degrees -o right.svg
      baxter-dh plot --dh paper --pose tuck -o paper_tuck.png
      baxter-dh plot --chain left --chain right --pose untuck --view 20,-120 -o arms.png

    -q is --quiet, as in every command: the pose is --pose (or --q).

    Sandbox (on by default): a description reads files only inside the input's folder tree and
    its package folders, and no environment variables; --allow-path, --allow-env and
    --no-sandbox widen it (docs/security.md).
    """
    cli = _cli()
    xargs = cli.parse_xacro_args(arg)
    cli.check_convention(convention)
    _not_a_pose(cli, input)
    policy = cli.sandbox_policy(allow_path, allow_env, no_sandbox)
    from baxter_dh_cli.errors import ConversionError, InputError

    try:
        from baxter_dh_cli import output as out
        from baxter_dh_cli.analysis import plot as plt_mod

        plt_mod.image_format(output)
        out.check_target(output)
        plt_mod.pyplot()
        from baxter_dh_cli.analysis import compare as cmp
        from baxter_dh_cli.analysis import trajectory as traj

        angles = _view(view)
        chains = list(chain) or [None]
        if len(chains) > 1 and (base or tip):
            raise InputError("--base/--tip name one chain: draw several with --chain NAME, once per chain")
        if len(chains) > 1 and dh_table is not None and not cmp.references.is_reference(dh_table):
            raise InputError(
                f"--dh {dh_table}: a table file is one chain's; with several --chain use a built-in "
                f"table (paper, rtb), which has each arm's, or draw one chain"
            )
        drawings, names = [], []
        for one in chains:
            s = _setup(cli, cmp, input, xargs, package_path, one, base, tip, convention, policy, srdf)
            values = traj.parse_q(q, s.chain.variables, s.side, degrees, named=s.poses)
            model, placement, label = s.derived, None, f"{convention} DH"
            if dh_table is not None:
                model, info = cmp.resolve_table(dh_table, s.side, convention, s.derived)
                link = model.base_link or s.chain.base_link
                placement = cmp.fixed_transform(s.urdf, s.chain.base_link, link)
                label = f"{info['label']} ({model.convention} DH)"
            ch = s.chain
            # several chains: each drawn from the description's root (Baxter: base)
            where = None if len(chains) == 1 else cmp.fixed_transform(s.urdf, _root(s.urdf), ch.base_link)
            q_model = cmp.table_q(model, ch, values)
            drawings.append(plt_mod.Drawing(ch, model, ch.expand(values), placement, q_model, label, where))
            names.append((s, label))
        s, label = names[0]
        ch = s.chain
        robot = ch.robot
        if len(chains) == 1:
            name = f"{robot} {s.chain_name}" if s.chain_name else robot
            what = f"{ch.base_link} → {ch.tip_link}"
        else:
            name = f"{robot} {' + '.join(n.chain_name or n.chain.tip_link for n, _ in names)}"
            what = f"{len(names)} chains from {_root(s.urdf)}"  # each base and tool is labelled
        the_title = title or f"{name}: {what}, {label} vs URDF, q = {_label_pose(q, s.poses)}"
        plt_mod.poses(drawings, output, title=the_title, view=angles)
        if not quiet:
            cli._say(f"wrote {output}")
    except ConversionError as e:
        raise _fail(cli, e) from None


def _view(text: str | None) -> tuple[float, float] | None:
    """--view ELEV,AZIM in degrees (finite numbers)."""
    import math

    from baxter_dh_cli.errors import InputError

    if text is None:
        return None
    parts = [p.strip() for p in text.split(",")]
    try:
        elev, azim = (float(p) for p in parts)
    except ValueError:
        raise InputError(f"--view {text}: expected ELEV,AZIM in degrees, e.g. 30,-60") from None
    if not (math.isfinite(elev) and math.isfinite(azim)):
        raise InputError(f"--view {text}: expected finite angles in degrees")
    return elev, azim


def _root(urdf) -> str:
    from baxter_dh_cli.model import chain as chain_mod

    return chain_mod.Tree(urdf).root
