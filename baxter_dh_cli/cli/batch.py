"""The terminal side of batch conversion: progress, writing or checking files, summary, report."""

from __future__ import annotations

import functools
import json
from pathlib import Path

from baxter_dh_cli import output
from baxter_dh_cli.analysis import drift
from baxter_dh_cli.batch import outdir, pool
from baxter_dh_cli.batch import run as batch


def run_batch(inputs, out_dir, options, report_path, jobs, check, quiet, err) -> int:
    """Convert every input into ``out_dir`` (or compare with it); returns the exit code.

    Nothing is written before every input is converted, so Ctrl-C (or any error) on the way
    leaves no output and no report: each output is then written whole (atomically).
    """
    from baxter_dh_cli.errors import ConversionError

    folder = Path(out_dir)
    items = batch.discover(inputs)
    if not items:
        err.print("[bold red]error:[/bold red] no input files (give files or folders)")
        return 2
    try:
        outdir.prepare(folder, create=not check)  # --check writes nothing, not even the folder
        if report_path:
            output.check_target(report_path)
    except ConversionError as e:
        _line(err, f"error: {e}")
        return 1
    if options.command is None:
        options = batch.with_command(options)
    jobs = pool.worker_count(jobs, len(items))
    records = _run(items, options, jobs, err)
    written: dict[str, str] = {}
    for record in records:
        _settle(record, folder, written, check, options, err)
    for line in dict.fromkeys(w for r in records for w in r.warnings):  # even with -q, as convert says them
        _line(err, f"warning: {line}")
    if not quiet:
        _summary(records, err, check)
    if report_path:
        doc = {
            "format": "baxter-dh-report/1",
            "out_dir": str(folder),
            "check": check,
            "jobs": jobs,
            "records": [r.as_report() for r in records],
        }
        try:
            output.write_atomic(report_path, json.dumps(doc, indent=2) + "\n")
        except ConversionError as e:
            _line(err, f"error: --report {e}")
            return 1
    statuses = {r.status for r in records}
    if statuses <= {"ok", "unchanged", "skipped"}:
        return 0
    if statuses - {"ok", "unchanged", "skipped"} == {"verification-failed"}:
        return 3
    return 1


def _run(items, options, jobs, err) -> list[batch.Record]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    results: dict[int, list[batch.Record]] = {}
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    notes: list[str] = []
    # The workers start (fork) before the progress bar's thread does.
    workers = pool.Pool(functools.partial(batch.run_task, options=options), jobs, len(items), notes.append)
    with workers, Progress(*columns, console=err, disable=not err.is_terminal, transient=True) as progress:
        task = progress.add_task("converting", total=len(items))
        outcomes = workers.map(items, done=lambda i: progress.advance(task))
    for line in notes:
        _line(err, line)
    for i, (ok, value) in enumerate(outcomes):
        failed = [batch.Record(items[i][0], status="failed", error=f"internal error: {value}")]
        results[i] = value if ok else failed
    return [r for i in range(len(items)) for r in results[i]]


def _settle(record, folder: Path, written: dict[str, str], check: bool, options, err) -> None:
    """Write (or compare) one record's outputs; the record's status says what happened.

    Every path is checked to lie inside ``folder`` before it is opened; a problem with one
    output (a link out of the folder, a file that is not UTF-8, a failed write) is that
    record's error, and the batch goes on.
    """
    from baxter_dh_cli.errors import ConversionError

    for fmt, why in record.skipped_outputs.items():
        _line(err, f"{record.file}{_chain(record)}: no {fmt} output: {why}")
    if record.status != "ok":
        return
    for name in record.outputs.values():
        if name in written:
            record.status = "failed"
            record.error = f"output {name} is also the output of {written[name]}; rename one input (or link)"
            return
    for fmt, name in record.outputs.items():
        written[name] = record.file + _chain(record)
        shown = folder / name
        text = record.texts[fmt]
        try:
            if check:
                _check_one(record, folder, name, fmt, text, options, err)
                continue
            output.write_atomic(outdir.inside(folder, name), text)
        except (ConversionError, OSError) as e:
            message = str(e) if isinstance(e, ConversionError) else f"{shown}: {e.strerror or e}"
            record.status, record.error = "failed", message
            return
    if check and record.status == "ok":
        record.status = "unchanged"


def _check_one(record, folder: Path, name: str, fmt: str, text: str, options, err) -> None:
    """Compare one committed output with the regenerated text (``--check``)."""
    tolerance = options.request.tolerance
    target = folder / name
    try:
        committed = outdir.read_committed(folder, name)
    except outdir.NotText as e:  # a committed file no run of the tool writes: a difference
        record.status, record.error = "differs", str(e)
        _line(err, str(e))
        return
    if committed is None:
        record.status = "differs"
        record.error = f"{target} is missing"
        _line(err, f"{target}: missing")
        return
    found = drift.compare(committed, text, tolerance, fmt)
    if found.provenance:  # reported, never a difference
        record.provenance_changed[name] = found.provenance
        keys = ", ".join(found.provenance)
        _line(err, f"{target}: provenance changed ({keys}); not a difference")
    if found.differs:
        record.status = "differs"
        record.error = f"{target} differs from what {record.file} gives"
        other, other_text = batch.other_placement(record, options).get(fmt, (None, None))
        if other_text is not None and not drift.compare(committed, other_text, tolerance, fmt).differs:
            # the same model in the other frames: one line, not a wall of number diffs
            now = "conventional" if other == "joint" else "joint"
            _line(
                err,
                f"{target}: placement changed ({other} -> {now}): the same model in other frames; "
                f"regenerate it",
            )
            return
        for line in drift.diff(committed, text, str(target)).splitlines():  # a committed file: hostile
            _line(err, line)


def _line(err, text: str) -> None:
    """One message line, as it is: no markup, no wrapping."""
    err.print(text, markup=False, highlight=False, soft_wrap=True)


def _chain(record) -> str:
    return f" [{record.chain}]" if record.chain else ""


_STYLE = {"ok": "green", "unchanged": "green", "skipped": "dim", "differs": "yellow"}


def _summary(records, err, check: bool) -> None:
    from rich.table import Table
    from rich.text import Text  # file and link names: never read as rich markup

    from baxter_dh_cli.messages import printable

    table = Table(title="baxter-dh batch" + (" --check" if check else ""), title_justify="left")
    for col in ("file", "chain", "status", "max mm", "s", "outputs / error"):
        table.add_column(col)
    for r in records:
        style = _STYLE.get(r.status, "red")
        max_mm = f"{r.verification['max_position_mm']:.2g}" if r.verification else ""
        detail = " ".join(r.outputs.values()) if r.error is None else "(below)"
        table.add_row(
            Text(printable(r.file)),
            Text(printable(r.chain or (r.tip_link or ""))),
            f"[{style}]{r.status}[/{style}]",
            max_mm,
            f"{r.timings.get('total', 0):.2f}",
            detail,
        )
    err.print(table)
    for r in records:
        if r.error is not None:  # a skipped file or chain says why too
            where = r.file + (f" [{r.chain}]" if r.chain else "")
            _line(err, f"{where}: {r.status}: {r.error}")
    counts: dict[str, int] = {}
    for r in records:
        counts[r.status] = counts.get(r.status, 0) + 1
    err.print(", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
