"""The terminal side of batch conversion: progress, writing or checking files, summary, report."""

from __future__ import annotations

import functools
import json
from pathlib import Path

from baxter_dh_cli import output
from baxter_dh_cli.analysis import drift
from baxter_dh_cli.batch import outdir, pool
from baxter_dh_cli.batch import run as batch


def run_batch(inputs, out_dir, options, report_path, jobs, check, quiet, err, report_format="json") -> int:
    """Convert every input into ``out_dir`` (or compare with it); returns the exit code.

    Nothing is written before every input is converted, so Ctrl-C (or any error) on the way
    leaves no output and no report: each output is then written whole (atomically).
    """
    items = batch.discover(inputs)
    if not items:
        err.print("[bold red]error:[/bold red] no input files (give files or folders)")
        return 2
    if options.command is None:
        options = batch.with_command(options)
    plan = [(path, searched, options) for path, searched in items]
    return _run_plan(plan, Path(out_dir), report_path, report_format, jobs, check, quiet, err)


def run_config(config, report_path, report_format, jobs, check, quiet, err) -> int:
    """A config's robots (batch.config.Config) as one batch, each with its own options."""
    from dataclasses import replace

    from baxter_dh_cli.batch.config import ConfigError
    from baxter_dh_cli.source.sandbox import NO_SANDBOX_NOTICE

    if any(not job.options.sandbox.files for job in config.jobs):  # no_sandbox = true: said, as the option is
        _line(err, NO_SANDBOX_NOTICE)
    plan = []
    for job in config.jobs:
        options = batch.with_command(replace(job.options, committed=str(config.out_dir) if check else None))
        found = batch.discover([job.input])
        if not found:
            raise ConfigError(
                f"{config.path}:{job.line}: robot input {job.input}: no *.urdf or *.xacro in it"
            )
        plan += [(path, searched, options) for path, searched in found]
    return _run_plan(plan, config.out_dir, report_path, report_format, jobs, check, quiet, err)


def _run_plan(plan, folder: Path, report_path, report_format, jobs, check, quiet, err) -> int:
    """(path, searched, Options) per input file: convert, settle, summarise, report; the exit code."""
    from baxter_dh_cli.errors import ConversionError

    try:
        outdir.prepare(folder, create=not check)  # --check writes nothing, not even the folder
        if report_path:
            output.check_target(report_path)
    except ConversionError as e:
        _line(err, f"error: {e}")
        return 1
    jobs = pool.worker_count(jobs, len(plan))
    results = _run(plan, jobs, err)
    records = [record for record, _ in results]
    if report_path:
        clash = _report_clash(report_path, folder, records)
        if clash is not None:
            _line(err, f"error: --report {report_path}: {clash}; write the report outside the outputs' names")
            return 1
    written: dict[str, tuple[str, str]] = {}  # output name's key -> (name, whose output)
    for record, options in results:
        _settle(record, folder, written, check, options, err)
    for line in dict.fromkeys(w for r in records for w in r.warnings):  # even with -q, as convert says them
        _line(err, f"warning: {line}")
    if not quiet:  # rounded angles made exact: once per file, as a single convert says it
        for line in dict.fromkeys(f"{r.file}: {n}" for r in records for n in r.notices):
            err.print(line, markup=False, highlight=False)  # a terminal wraps it at words
        _summary(records, err, check)
    else:  # -q is "errors only": never no word at all of a batch that fails
        _errors(records, err)
    if report_path:
        if report_format == "junit":
            from baxter_dh_cli.batch import junit

            text = junit.render(records, check)
        else:
            doc = {
                "format": "baxter-dh-report/1",
                "out_dir": str(folder),
                "check": check,
                "jobs": jobs,
                "records": [r.as_report() for r in records],
            }
            text = json.dumps(doc, indent=2) + "\n"
        try:
            output.write_atomic(report_path, text)
        except ConversionError as e:
            _line(err, f"error: --report {e}")
            return 1
    statuses = {r.status for r in records}
    if statuses <= {"ok", "unchanged", "skipped"}:
        return 0
    if statuses - {"ok", "unchanged", "skipped"} == {"verification-failed"}:
        return 3
    return 1


def _report_clash(report_path, folder: Path, records) -> str | None:
    """Why ``--report`` must not be written where it points: at an output of this batch (which
    it would replace), on any file system (case-insensitive ones too); None if it may."""
    import os

    report = Path(os.path.realpath(report_path))
    if os.path.realpath(folder) != str(report.parent):
        return None
    for record in records:
        for name in record.outputs.values():
            if outdir.key(name) == outdir.key(report.name):
                return f"is the output {name} of {record.file}{_chain(record)}"
    return None


def _errors(records, err) -> None:
    """The error line of every record that failed or differs (the summary's lines, without it)."""
    for r in records:
        if r.error is not None and r.status not in ("ok", "unchanged", "skipped"):
            _line(err, f"{r.file}{_chain(r)}: {r.status}: {r.error}")


def _run(plan, jobs, err) -> list[tuple[batch.Record, batch.Options]]:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    results: dict[int, list[batch.Record]] = {}
    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    notes: list[str] = []
    # The workers start (fork) before the progress bar's thread does. Each item carries its options.
    task_fn = functools.partial(batch.run_task, options=plan[0][2])
    workers = pool.Pool(task_fn, jobs, len(plan), notes.append, prepare=batch.prepare_workers)
    with workers, Progress(*columns, console=err, disable=not err.is_terminal, transient=True) as progress:
        task = progress.add_task("converting", total=len(plan))
        outcomes = workers.map(plan, done=lambda i: progress.advance(task))
    for line in notes:
        _line(err, line)
    for i, (ok, value) in enumerate(outcomes):
        failed = [batch.Record(plan[i][0], status="failed", error=f"internal error: {value}")]
        results[i] = value if ok else failed
    return [(r, plan[i][2]) for i in range(len(plan)) for r in results[i]]


def _settle(record, folder: Path, written: dict[str, tuple[str, str]], check: bool, options, err) -> None:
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
        taken = written.get(outdir.key(name))
        if taken is not None:  # never one output over another, on any file system
            other, by = taken
            same = "also" if other == name else f"on macOS and Windows the same file as {other},"
            record.status = "failed"
            record.error = f"output {name} is {same} the output of {by}; rename one input (or link)"
            return
    for fmt, name in record.outputs.items():
        written[outdir.key(name)] = (name, record.file + _chain(record))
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
    found = record.compared.get(fmt)  # compared where the task ran, the usual case
    if found is None or found.differs:  # read here: to say why, or to show what differs
        try:
            committed = outdir.read_committed(folder, name)
        except outdir.NotText as e:  # a committed file no run of the tool writes: a difference
            _differs(record, target, " (not UTF-8)")
            _said(record, err, str(e))
            return
        if committed is None:
            _differs(record, target, " (missing)")
            _said(record, err, f"{target}: missing")
            return
        found = drift.compare(committed, text, tolerance, fmt)
    if found.provenance:  # recorded either way; "not a difference" only where it is not one
        record.provenance_changed[name] = found.provenance
        if not found.differs:
            keys = ", ".join(found.provenance)
            _line(err, f"{target}: provenance changed ({keys}); not a difference")
    if found.differs:
        _differs(record, target)
        other, other_text = batch.other_placement(record, options).get(fmt, (None, None))
        if other_text is not None and not drift.compare(committed, other_text, tolerance, fmt).differs:
            # the same model in the other frames: one line, not a wall of number diffs
            now = "conventional" if other == "joint" else "joint"
            _said(
                record,
                err,
                f"{target}: placement changed ({other} -> {now}): the same model in other frames; "
                f"regenerate it",
            )
            return
        shown = drift.diff(committed, text, str(target), tolerance=tolerance, fmt=fmt)
        for line in shown.splitlines():  # a committed file: hostile
            _said(record, err, line)


def _said(record, err, text: str) -> None:
    """A line about what differs: to the log, and kept for the JUnit report's failure text."""
    record.details.append(text)
    _line(err, text)


def _differs(record, target: Path, why: str = "") -> None:
    """Mark one more output of ``record`` as differing: its error names every one of them."""
    record.status = "differs"
    record.differing.append(str(target) + why)
    names = ", ".join(record.differing)
    several = len(record.differing) > 1
    record.error = f"{names} {'differ' if several else 'differs'} from what {record.file} gives"


def _line(err, text: str) -> None:
    """One message line, as it is: no markup, no wrapping."""
    err.print(text, markup=False, highlight=False, soft_wrap=True)


def _chain(record) -> str:
    return f" [{record.chain}]" if record.chain else ""


_STYLE = {"ok": "green", "unchanged": "green", "skipped": "dim", "differs": "yellow"}


def short_names(files: list[str], width: int | None = None) -> dict[str, str]:
    """file -> its shortest path suffix that no other file ends with (``ur5/robot.urdf``), cut in
    the middle to ``width`` characters where it is longer (the ends tell files apart)."""
    parts = {f: Path(f).parts or (f,) for f in files}
    names = {}
    for f, mine in parts.items():
        others = [p for g, p in parts.items() if g != f]
        k = 1
        while k < len(mine) and any(p[-k:] == mine[-k:] for p in others):
            k += 1
        names[f] = str(Path(*mine[-k:]))
    if width is not None:
        names = {f: middle(n, width) for f, n in names.items()}
    return names


def middle(text: str, width: int) -> str:
    """``text`` cut to ``width`` characters with an ellipsis in the middle, more of the end kept
    (a file's name and suffix tell it apart)."""
    if len(text) <= width:
        return text
    head = (width - 1) // 3
    return text[:head] + "…" + text[len(text) - (width - 1 - head) :]


def _summary(records, err, check: bool) -> None:
    from rich.table import Table
    from rich.text import Text  # file and link names: never read as rich markup

    from baxter_dh_cli.messages import printable

    # the title on its own line: a table title is padded to the table's width
    _line(err, "baxter-dh batch" + (" --check" if check else ""))
    # a log keeps each file's path whole (it is read with grep); a terminal's narrow columns get
    # the shortest unique suffixes, cut in the middle where still too long
    files = [r.file for r in records]
    names = short_names(files, max(16, err.width // 4)) if err.is_terminal else {f: f for f in files}
    table = Table()
    longest = max((len(n) for n in names.values()), default=4)
    table.add_column("file", no_wrap=err.is_terminal, min_width=min(longest, max(16, err.width // 4)))
    for col in ("chain", "status", "max mm", "s", "outputs / error"):
        table.add_column(col, overflow="fold")
    for r in records:
        style = _STYLE.get(r.status, "red")
        max_mm = f"{r.verification['max_position_mm']:.2g}" if r.verification else ""
        detail = " ".join(r.outputs.values()) if r.error is None else "(below)"
        table.add_row(
            Text(printable(names[r.file])),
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
