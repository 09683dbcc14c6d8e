"""The terminal side of batch conversion: progress, writing or checking files, summary, report."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from . import batch, drift, output


def run_batch(inputs, out_dir, options, report_path, jobs, check, quiet, err) -> int:
    """Convert every input into ``out_dir`` (or compare with it); returns the exit code."""
    from .errors import ConversionError

    folder = Path(out_dir)
    try:
        if not folder.is_dir():
            raise ConversionError(f"--out-dir {out_dir}: the folder does not exist")
        if report_path:
            output.check_target(report_path)
    except ConversionError as e:
        err.print(f"[bold red]error:[/bold red] {e}", soft_wrap=True)
        return 1
    items = batch.discover(inputs)
    if not items:
        err.print("[bold red]error:[/bold red] no input files (give files or folders)")
        return 2
    records = _run(items, options, jobs, err)
    written: dict[str, str] = {}
    for record in records:
        _settle(record, folder, written, check, options.tolerance, err)
    if not quiet:
        _summary(records, err, check)
    if report_path:
        doc = {
            "format": "baxter-dh-report/1",
            "out_dir": str(folder),
            "check": check,
            "records": [r.as_report() for r in records],
        }
        output.write_atomic(report_path, json.dumps(doc, indent=2) + "\n")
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
    with Progress(*columns, console=err, disable=not err.is_terminal, transient=True) as progress:
        task = progress.add_task("converting", total=len(items))
        if jobs > 1 and len(items) > 1:
            with ProcessPoolExecutor(max_workers=jobs) as pool:
                futures = {pool.submit(batch.run_task, item, options): i for i, item in enumerate(items)}
                for future in as_completed(futures):
                    i = futures[future]
                    results[i] = _result(future, items[i])
                    progress.advance(task)
        else:
            for i, item in enumerate(items):
                progress.update(task, description=Path(item[0]).name)
                results[i] = batch.run_task(item, options)
                progress.advance(task)
    return [r for i in range(len(items)) for r in results[i]]


def _result(future, item) -> list[batch.Record]:
    try:
        return future.result()
    except Exception as e:  # a worker died: that file fails, the others go on
        return [batch.Record(item[0], status="failed", error=f"internal error: {type(e).__name__}: {e}")]


def _settle(record, folder: Path, written: dict[str, str], check: bool, tolerance: float, err) -> None:
    """Write (or compare) one record's outputs; the record's status says what happened."""
    from .errors import ConversionError

    if record.status != "ok":
        return
    for name in record.outputs.values():
        if name in written:
            record.status = "failed"
            record.error = f"output {name} is also the output of {written[name]}; rename one input"
            return
    for fmt, name in record.outputs.items():
        written[name] = record.file
        target = folder / name
        text = record.texts[fmt]
        if check:
            if not target.is_file():
                record.status = "differs"
                record.error = f"{target} is missing"
                err.print(f"[yellow]{target}: missing[/yellow]")
            elif drift.differs(target.read_text(encoding="utf-8"), text, tolerance):
                record.status = "differs"
                record.error = f"{target} differs from what {record.file} gives"
                err.print(drift.diff(target.read_text(encoding="utf-8"), text, str(target)), markup=False)
            elif record.status == "ok":
                record.status = "unchanged"
            continue
        try:
            output.write_atomic(target, text)
        except ConversionError as e:
            record.status, record.error = "failed", str(e)
            return


_STYLE = {"ok": "green", "unchanged": "green", "skipped": "dim", "differs": "yellow"}


def _summary(records, err, check: bool) -> None:
    from rich.table import Table

    table = Table(title="baxter-dh batch" + (" --check" if check else ""), title_justify="left")
    for col in ("file", "chain", "status", "max mm", "s", "outputs / error"):
        table.add_column(col)
    for r in records:
        style = _STYLE.get(r.status, "red")
        max_mm = f"{r.verification['max_position_mm']:.2g}" if r.verification else ""
        detail = " ".join(r.outputs.values()) if r.error is None else "(below)"
        table.add_row(
            r.file,
            r.chain or (r.tip_link or ""),
            f"[{style}]{r.status}[/{style}]",
            max_mm,
            f"{r.timings.get('total', 0):.2f}",
            detail,
        )
    err.print(table)
    for r in records:
        if r.error is not None and r.status != "skipped":
            where = r.file + (f" [{r.chain}]" if r.chain else "")
            err.print(f"{where}: {r.status}: {r.error}", markup=False, soft_wrap=True)
    counts: dict[str, int] = {}
    for r in records:
        counts[r.status] = counts.get(r.status, 0) + 1
    err.print(", ".join(f"{n} {status}" for status, n in sorted(counts.items())))
