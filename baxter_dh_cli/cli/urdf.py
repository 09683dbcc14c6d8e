"""``baxter-dh urdf``: a URDF from a DH table (the tool's JSON or CSV, or a built-in one)."""

from __future__ import annotations

import typer

from baxter_dh_cli import defaults
from baxter_dh_cli.cli.common import _fail, _usage, check_convention


def urdf(
    table: str | None = typer.Argument(
        None, metavar="TABLE", help="A DH table as baxter-dh writes it: TABLE.json or TABLE.csv."
    ),
    dh_table: str | None = typer.Option(
        None, "--dh", metavar="NAME", help="A built-in table instead: paper, paper-literal or rtb (Baxter)."
    ),
    chain: str | None = typer.Option(None, "--chain", help="With --dh: left (the default) or right."),
    convention: str = typer.Option(
        "standard", "--convention", "-c", help="A CSV table's convention: standard or modified."
    ),
    robot: str | None = typer.Option(None, "--robot", help="The URDF's robot name (default: the table's)."),
    output: str | None = typer.Option(
        None, "--output", "-o", help="Output file (- or none: stdout). Written atomically."
    ),
    samples: int = typer.Option(
        defaults.SAMPLES, "--samples", "-n", min=0, help="Random configurations to verify on, besides zero."
    ),
    seed: int = typer.Option(0, "--seed", min=0, help="Seed of the random configurations."),
    tolerance: float = typer.Option(
        defaults.TOLERANCE, "--tolerance", min=0.0, help="Largest accepted error, in m and rad."
    ),
    force: bool = typer.Option(
        False, "--force", help="Write the URDF even when verification fails (exit code still 3)."
    ),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No summary on stderr: errors only."),
) -> None:
    """Write a URDF for a DH table, verified: its forward kinematics equals the table's.

    Examples:

    \b
      baxter-dh urdf left.json -o left_dh.urdf        # a table baxter-dh wrote
      baxter-dh urdf arm.csv -c modified -o arm.urdf   # CSV: base and tool are the identity
      baxter-dh urdf --dh paper -o baxter_paper_left.urdf

    Before anything is written, the URDF is parsed back (yourdfpy) and its FK from base link to
    tip link compared with the table's at the zero pose and --samples configurations; above
    --tolerance it exits 3 and writes nothing.
    """
    check_convention(convention)
    if (table is None) == (dh_table is None):
        raise _usage("give a TABLE file or --dh NAME (one of the two)")
    if chain is not None and dh_table is None:
        raise _usage("--chain goes with --dh (a table file holds one chain)")
    from baxter_dh_cli import output as out
    from baxter_dh_cli.errors import ConversionError, VerificationError
    from baxter_dh_cli.export import common, to_urdf
    from baxter_dh_cli.messages import Stderr
    from baxter_dh_cli.model import verify

    to_file = output not in (None, "-")
    try:
        if to_file:
            out.check_target(output)
        model, inertials, name, prefix, label = _table(table, dh_table, chain, convention)
        name = robot or name
        text = to_urdf.render(
            model, inertials, robot=name, prefix=prefix, source=label, command=common.command_line()
        )
        check = to_urdf.verify(
            text, model, inertials, robot=name, prefix=prefix, samples=samples, seed=seed, tolerance=tolerance
        )
        report = check.report
        err = Stderr()
        if not quiet:
            err.line(
                f"{label}: {len(model.rows)} joints ({model.convention} DH) -> URDF robot "
                f"'{to_urdf.names(model, name, prefix).robot}'"
            )
            err.line(
                f"verified on the zero pose + {report.samples} random configurations: position max "
                f"{report.max_position_mm:.3g} mm, orientation max {report.max_orientation_mrad:.3g} mrad"
                + (", mass properties as the table's" if inertials is not None and check.passed else "")
            )
        if not check.passed:
            if not force:
                verify.require(report, label)
                raise VerificationError(
                    f"{label}: {check.mass_failure}; nothing written (write anyway with --force)"
                )
            err.line("verification failed; writing anyway (--force)", "bold red")
        if to_file:
            out.write_atomic(output, text)
            if not quiet:
                err.line(f"wrote {output} (urdf)")
        else:
            out.write_stdout(text)
        if not check.passed:
            raise typer.Exit(3)
    except ConversionError as e:
        raise _fail(str(e), e.exit_code) from None


def _table(table, dh_table, chain, convention):
    """(model, inertials or None, robot name, link prefix, label) of the table asked for."""
    from baxter_dh_cli.errors import ChainError, InputError
    from baxter_dh_cli.tables import read, references

    if dh_table is not None:
        if not references.is_reference(dh_table):
            raise ChainError(
                f"--dh {dh_table}: no such built-in table; built-in: {', '.join(references.NAMES)}"
            )
        side = chain or "left"
        model = references.get(dh_table, side)
        tag = dh_table.replace("-", "_")
        # Its own link names (paper_left_arm_mount ...), so it sits beside the real robot in one
        # TF tree; the joint names stay the robot's, so one joint_states drives both.
        return model, None, f"baxter_{tag}_{side}", f"{tag}_", f"--dh {dh_table} ({side} arm)"
    model = read.read(table, convention)
    inertials = None
    if str(table).lower().endswith(".json") or read.text_file(table).lstrip().startswith("{"):
        inertials = read.inertials_from_json(read.text_file(table), str(table))
    if not model.rows:
        raise InputError(f"{table}: no rows")
    return model, inertials, None, "", str(table)
