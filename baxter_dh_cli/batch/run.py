"""Batch conversion: many files (and chains) into one output folder, one record per chain.

Each input file is one task (load once, then every chain asked for), so ``--jobs N`` can run
tasks in N processes; records come back with the rendered texts and the parent writes them.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from baxter_dh_cli import api, export
from baxter_dh_cli.batch import outdir
from baxter_dh_cli.errors import ConversionError, MimicOffChainError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import verify
from baxter_dh_cli.source import load as load_mod
from baxter_dh_cli.source.sandbox import Sandbox, check_found_input

SUFFIXES = (".urdf.xacro", ".urdf", ".xacro")


@dataclass(frozen=True)
class Options:
    """What every task of a batch does (picklable, for worker processes): the conversion
    ``request`` (which chain, solved and verified how, under which sandbox) and the batch's own."""

    formats: tuple[str, ...] = ("json",)
    request: api.Request = api.Request(sandbox=Sandbox())  # the sandbox default: on
    all_chains: bool = False
    self_check: str = "all"  # what exported scripts check: all, poses or none (export.render)
    command: str | None = None
    name: str | None = None  # the outputs' stem instead of the input's (a config's robot name)
    # --check: the out-dir whose committed outputs each task compares its own with, where it
    # runs (in a worker, beside the others' work, not one by one in the parent afterwards)
    committed: str | None = None

    @property
    def sandbox(self) -> Sandbox:
        return self.request.sandbox or Sandbox()


@dataclass
class Record:
    """The outcome of one file and chain."""

    file: str
    chain: str | None = None  # the chain's name in output file names, if any
    base_link: str | None = None
    tip_link: str | None = None
    status: str = "ok"  # ok | failed | verification-failed | skipped | differs | unchanged
    error: str | None = None
    outputs: dict[str, str] = field(default_factory=dict)  # format -> output file name
    texts: dict[str, str] = field(default_factory=dict)  # format -> text (not in the report)
    timings: dict[str, float] = field(default_factory=dict)  # stage -> seconds
    verification: dict | None = None
    dynamics_verification: dict | None = None  # with --verify-dynamics
    skipped_outputs: dict[str, str] = field(default_factory=dict)  # format -> why it cannot be written
    provenance_changed: dict[str, list[str]] = field(default_factory=dict)  # --check: output -> keys
    differing: list[str] = field(default_factory=list)  # --check: every output that differs
    # --check: format -> (the other placement, its text): a committed output that equals it
    # differs only in its frame placement (not in the report; made by ``other_placement``,
    # only for a record whose output differs)
    other_placement: dict[str, tuple[str, str]] = field(default_factory=dict)
    selection: tuple | None = None  # (name, preset, base, tip) the record was converted for
    searched: str = ""  # the folder searched to find the file ("" for a file named as such)
    warnings: list[str] = field(default_factory=list)  # unknown xacro args, defects off the chain
    details: list[str] = field(
        default_factory=list
    )  # --check: what differs, line by line (not in the report)
    notices: list[str] = field(default_factory=list)  # rounded angles made exact (api.Conversion.notices)
    idealisation: dict | None = None  # as the JSON output's (export.to_json.idealisation)
    # --check: format -> the committed output against this text (drift.Comparison), where the
    # task read it as text; the parent reads it again only where it differs (not in the report)
    compared: dict = field(default_factory=dict)

    def as_report(self) -> dict:
        return {
            "file": self.file,
            "chain": self.chain,
            "base_link": self.base_link,
            "tip_link": self.tip_link,
            "status": self.status,
            "error": self.error,
            "outputs": dict(self.outputs),
            "timings": {k: round(v, 6) for k, v in self.timings.items()},
            "verification": self.verification,
            "skipped_outputs": dict(self.skipped_outputs),
            "provenance_changed": {k: list(v) for k, v in self.provenance_changed.items()},
            "idealisation": self.idealisation,
            "notices": list(self.notices),
            "differing_outputs": list(self.differing),
            **({"dynamics_verification": self.dynamics_verification} if self.dynamics_verification else {}),
        }


# Options that change how a batch runs, not what it writes: left out of the command line the
# outputs record, so `--check` (and `--report`, `--jobs`) runs regenerate the same provenance.
_RUN_ONLY = {"--check": 0, "--quiet": 0, "-q": 0, "--verbose": 0, "-v": 0}
_RUN_ONLY.update({"--report": 1, "--report-format": 1, "--jobs": 1, "-j": 1})  # these take a value


def with_command(options: Options, argv=None) -> Options:
    """``options`` with the command line that made the outputs, run-only options left out."""
    import shlex
    from dataclasses import replace

    args = list(sys.argv[1:] if argv is None else argv)
    kept, skip = [], 0
    for arg in args:
        if skip:
            skip -= 1
            continue
        key = arg.split("=", 1)[0]
        if key in _RUN_ONLY:
            skip = 0 if "=" in arg else _RUN_ONLY[key]
            continue
        if arg.startswith("-j") and arg[2:].isdigit():
            continue
        kept.append(arg)
    return replace(options, command=" ".join(shlex.quote(a) for a in ["baxter-dh", *kept]))


def discover(inputs) -> list[tuple[str, str]]:
    """(path, the folder searched to find it, or "" for a file named as such) for each input
    file; folders give *.urdf and *.xacro."""
    found: list[tuple[str, str]] = []
    seen = set()
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            hits = sorted(q for q in p.rglob("*") if q.is_file() and q.name.endswith((".urdf", ".xacro")))
            entries = [(str(q), str(p)) for q in hits]
        else:
            entries = [(str(p), "")]
        for path, searched in entries:
            key = os.path.abspath(path)
            if key not in seen:
                seen.add(key)
                found.append((path, searched))
    return found


def stem(path: str) -> str:
    """The file name without its description suffix: arm.urdf.xacro -> arm."""
    name = Path(path).name
    for suffix in SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    return Path(path).stem


def output_name(
    path: str, chain_name: str | None, fmt: str, formats: tuple[str, ...] = (), name: str | None = None
) -> str:
    """``<stem>[_<chain>].<ext>``; ``<stem>[_<chain>]_<format>.<ext>`` where another of the
    ``formats`` asked for writes the same suffix (rtb-matlab, rst-matlab and matlab all write .m);
    rtb-python-ets always ends in ``_ets.py`` (``export.BATCH_SUFFIXES``), apart from rtb-python's .py.
    ``name``, if given, is the stem (a config's robot ``name``, or its tip where robots share a stem).

    ``<stem>[_<chain>]`` is made safe (outdir.safe_part): a tip link's name is hostile input;
    and portable (outdir.portable): no name Windows reserves for a device (CON, nul, COM1).
    """
    ext = export.batch_suffix(fmt)
    extra = ""
    if any(other != fmt and export.batch_suffix(other) == ext for other in formats):
        extra = "_" + fmt.replace("-", "_")  # still a MATLAB identifier
    base = (name or stem(path)) + (f"_{chain_name}" if chain_name else "")
    # portable adds a character to a reserved stem only: CON and COM1 are far below the limit
    return outdir.portable(outdir.safe_part(base, outdir.NAME_MAX - len(extra) - len(ext)) + extra + ext)


def convert_file(path: str, options: Options, searched: str = "") -> list[Record]:
    """Every chain the options ask for from one file; never raises for bad input.

    ``searched``: the folder searched to find the file ("" for a file named as such). A file
    found by a search must really lie inside that folder (the sandbox: a symlink out of it is
    refused as a read outside the folder), and a macro-only xacro met there is skipped.
    """
    start = time.perf_counter()
    timings: dict[str, float] = {}
    try:
        if searched:
            check_found_input(path, searched, options.sandbox)
        load_mod.prepare_parser()
        r = options.request
        source = load_mod.load(path, dict(r.args or {}), r.package_paths, sandbox=options.sandbox)
        timings["load"] = time.perf_counter() - start
        t = time.perf_counter()
        urdf = load_mod.parse(source.urdf, source.label)
        timings["parse"] = time.perf_counter() - t
        described = api.srdf_of(r.srdf)  # --srdf: the same named poses for every input's chain
    except ConversionError as e:
        if searched and _macro_file(path, e):
            why = f"a xacro file of macros only, no robot of its own ({e})"
            return [Record(path, status="skipped", error=why, timings=timings)]
        return [Record(path, status="failed", error=str(e), timings=timings)]
    selections = _selections(urdf, options, described)
    if isinstance(selections, Record):
        selections.file, selections.timings = path, timings
        return [selections]
    records = [
        _convert_chain(path, source, urdf, chosen, options, dict(timings), described) for chosen in selections
    ]
    for record in records:
        record.searched = searched
    return records


def _macro_file(path: str, error: Exception) -> bool:
    """A xacro file of macros only (no robot of its own), met while searching a folder."""
    text = str(error)
    return path.endswith(".xacro") and ("no <link> elements" in text or "<robot> has no 'name'" in text)


def _selections(urdf, options: Options, described=None):
    """[(name in file names, preset name or None, base, tip)] or a failed Record."""
    try:
        if options.all_chains:  # what `chains` lists: leaf chains, arms, named chains
            from baxter_dh_cli import listing

            tree = chain_mod.Tree(urdf)
            ends = tree.candidates() + listing.arms(tree)
            found = [(c.tip_link, None, c.base_link, c.tip_link) for c in ends]
            found += [(name, name, base, tip) for name, base, tip in listing.named(tree)]
            if not found:  # said in the log and the report, as every skip is
                return Record("", status="skipped", error="no chain with moving joints: nothing to convert")
            return found
        r = options.request
        chains = None if described is None else described.chains
        name, base, tip = api.select_chain(urdf, r.chain, r.base, r.tip, chains)
        return [(name, name, base, tip)]
    except ConversionError as e:
        return Record("", status="failed", error=str(e))


def _convert_chain(path, source, urdf, selection, options: Options, timings, described=None) -> Record:
    """One chain of a parsed file, as a single ``convert`` does it, into a record."""
    from baxter_dh_cli.export import to_matlab as matlab_export
    from baxter_dh_cli.export.to_json import dynamics_verification, idealisation, verification

    name, preset, base, tip = selection
    record = Record(path, chain=name, timings=timings, selection=selection)
    try:
        conv = api.convert_chain(source, urdf, base, tip, options.request, chain_name=preset, timings=timings)
        conv = api.with_poses(conv, described)  # states off this chain are left out, as for one file
        record.base_link, record.tip_link = conv.chain.base_link, conv.chain.tip_link
        record.warnings = list(conv.warnings)
        record.notices = list(conv.notices)
        record.idealisation = idealisation(conv.idealisation)
        record.verification = verification(conv.report)
        verify.require(conv.report, path)
        if conv.dynamics.report is not None:
            record.dynamics_verification = dynamics_verification(conv.dynamics.report)
            verify.require(conv.dynamics.report, path)
        t = time.perf_counter()
        for fmt in options.formats:
            target, function = output_name(path, name, fmt, options.formats, options.name), None
            if fmt == "matlab":  # a function file is called by its name: a valid one, named after it
                target = outdir.portable(matlab_export.file_name(target))
                function = target[: -len(".m")]
            try:
                record.texts[fmt] = export.render(
                    conv, fmt, command=options.command, self_check=options.self_check, name=function
                )
            except ConversionError as e:  # this format cannot express the chain: skip that output
                record.skipped_outputs[fmt] = str(e)
                continue
            record.outputs[fmt] = target
        timings["render"] = time.perf_counter() - t
        if options.committed is not None:
            _compare_committed(record, options.committed, options.request.tolerance)
        if not record.outputs:
            record.status = "skipped"
            record.error = "no format asked for can express this chain: " + "; ".join(
                record.skipped_outputs.values()
            )
    except MimicOffChainError as e:  # --all-chains met a finger whose master is on another chain
        record.status = "skipped" if options.all_chains else "failed"
        record.error = str(e)
        record.texts.clear()
        record.outputs.clear()
    except ConversionError as e:
        record.status = "verification-failed" if e.exit_code == 3 else "failed"
        record.error = str(e)
        record.texts.clear()
        record.outputs.clear()
    return record


def _compare_committed(record: Record, folder: str, tolerance: float) -> None:
    """--check: each output against its committed file, into ``record.compared``; one that is
    missing or cannot be read as text is left to the parent, which says why."""
    from baxter_dh_cli.analysis import drift

    for fmt, name in record.outputs.items():
        try:
            committed = outdir.read_committed(folder, name)
        except ConversionError:
            continue
        if committed is not None:
            record.compared[fmt] = drift.compare(committed, record.texts[fmt], tolerance, fmt)


def other_placement(record: Record, options: Options) -> dict[str, tuple[str, str]]:
    """--check, where a committed output differs: each output as the other frame placement
    writes it, format -> (placement, text) (unverified: it is only compared with what is
    committed, to say "placement changed" instead of a diff).

    Made on demand, from the file read and parsed again, so that a check whose outputs are
    unchanged costs no more than the batch that wrote them; {} where it cannot be made.
    """
    if record.other_placement or record.selection is None:
        return record.other_placement
    try:
        if record.searched:
            check_found_input(record.file, record.searched, options.sandbox)
        r = options.request
        source = load_mod.load(record.file, dict(r.args or {}), r.package_paths, sandbox=options.sandbox)
        urdf = load_mod.parse(source.urdf, source.label)
        described = api.srdf_of(r.srdf)
    except ConversionError:  # (the file changed since): no hint, the diff is shown
        return {}
    _other_placement(record, source, urdf, record.selection, options, described)
    return record.other_placement


def _other_placement(record: Record, source, urdf, selection, options: Options, described=None) -> None:
    """Each of the record's outputs in the other frame placement, into ``record.other_placement``."""
    from baxter_dh_cli.model import dh

    name, preset, base, tip = selection
    other = next(p for p in dh.PLACEMENTS if p != options.request.placement)
    try:
        conv = api.convert_chain(
            source, urdf, base, tip, options.request, chain_name=preset, placement=other, verify_model=False
        )
        conv = api.with_poses(conv, described)
        for fmt, target in record.outputs.items():
            function = target[: -len(".m")] if fmt == "matlab" else None
            text = export.render(
                conv, fmt, command=options.command, self_check=options.self_check, name=function
            )
            record.other_placement[fmt] = (other, text)
    except ConversionError:  # the other placement cannot be written: no such hint
        record.other_placement.clear()


def prepare_workers() -> None:
    """Import what every task needs (yourdfpy, ~0.4 s; the JSON and mass-property modules)
    before the workers are forked, so that each worker does not import it again."""
    load_mod.prepare_parser()
    from baxter_dh_cli.export import to_json  # noqa: F401
    from baxter_dh_cli.model import dynamics, inertia  # noqa: F401


def run_task(item: tuple, options: Options) -> list[Record]:
    """Worker entry point: one file, timed as a whole. ``item`` is (path, the folder searched to
    find it), or (path, searched, Options) where each file has its own (a config's robots)."""
    path, searched = item[0], item[1]
    if len(item) > 2:
        options = item[2]
    start = time.perf_counter()
    try:
        records = convert_file(path, options, searched)
    except Exception as e:  # a bug met on one file: that file fails, the batch goes on
        records = [Record(path, status="failed", error=f"internal error: {type(e).__name__}: {e}")]
    for r in records:
        r.timings["total"] = time.perf_counter() - start
    return records
