"""``--check``: does a committed output still mean what the description gives, within the tolerance?

The regenerated text is the tool's own; the committed one is read as hostile input. What is
compared is everything but provenance (the generator and its version, the source's path,
sha256 and xacro args, the command line, the verification figures); a change of provenance is
reported, never a difference: appending an XML comment to a URDF changes its sha256, not its
model. Provenance is recognised only where the exporter writes it, in the form it writes it
(``LAYOUTS``), found in the regenerated text and looked for at the same place in the committed
one; a line anywhere else that merely starts like provenance is compared as any other.

- JSON: both sides are parsed (a duplicate key anywhere is a difference: readers disagree on
  which one wins); the top-level provenance keys (``PROVENANCE_KEYS``) are set aside when
  their value has the type the tool writes; everything else is compared, numbers within the
  tolerance, the rest exactly.
- CSV: both sides are read as CSV; every row and cell is compared (a row more or less is a
  difference), numbers within the tolerance, text exactly. CSV has no provenance.
- The scripts and LaTeX: the header block (``% key: value`` lines in export.common's
  HEADER_KEYS order, with the format's comment prefix, at the line the exporter writes it)
  is provenance for its HEADER_PROVENANCE keys, if each value is one that cannot change the
  file's meaning (printable, one line; in the Python docstring, no double quote). Every other
  line must match: its text exactly, white space included, its numbers within the tolerance;
  ``pi`` multiples (``-pi/2``, ``np.pi/2``, ``2\\pi/3``) count as the numbers they spell.
- Markdown, LaTeX and the table print rounded numbers for display: they are compared within
  the tolerance too (never within the printed digits), runs of white space (column padding)
  count as one, and an angle in degrees (``90°``) is compared in radians. Markdown and the
  table carry their verification sentence at their place, in its exact form, numbers free.

Tolerances are ``--tolerance``, in metres and radians (kg and kg m^2 for mass properties).
"""

from __future__ import annotations

import csv
import difflib
import io
import json
import math
import re
from collections.abc import Callable
from dataclasses import dataclass, field

from baxter_dh_cli.export.common import HEADER_KEYS, HEADER_PROVENANCE

# JSON keys whose values are provenance (not the model), at the top level of the document.
PROVENANCE_KEYS = ("generator", "source", "command", "verification", "dynamics_verification")

_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:e[-+]?\d+)?"
_NUMBER = re.compile(
    r"(?<![\w.])(?:"
    r"(?P<pi>[-+]?(?:\d+(?:\*|(?=\\|np\.)))?(?:np\.|\\)?pi(?:/\d+)?)"
    r"|(?P<num>[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)"
    r")(?![\w.])"
)


def _printable(value: str) -> bool:
    return value.isprintable()


def _in_docstring(value: str) -> bool:
    """Inside the Python exports' r\"\"\" docstring: no quote can close it (escape.python_docstring)."""
    return value.isprintable() and '"' not in value


@dataclass(frozen=True)
class Layout:
    """Where a format's exporter writes provenance, and how its numbers are laid out."""

    header: str | None = None  # the header block's line prefix ("% ", "%   ", "")
    inert: Callable[[str], bool] = _printable  # a header value that cannot change the file's meaning
    sentences: tuple[tuple[str, re.Pattern], ...] = ()  # (key, whole-line verification sentence)
    display: bool = False  # rounded numbers for display: white space is padding, degrees are angles
    self_check: re.Pattern | None = None  # the first line of the self-check's sample data
    cells: bool = False  # CSV: compared cell by cell


_N = rf"(?:{_NUM}|inf|nan)"
_MARKDOWN_VERIFIED = re.compile(
    rf"Verified against the URDF on the zero pose and \d+ random configurations: max {_N} mm, {_N} mrad "
    rf"\(mean {_N} mm, {_N} mrad\)\."
)
_TABLE_VERIFIED = re.compile(
    rf"(?:verified|FAILED) on the zero pose \+ \d+ random configurations: position max {_N} mm, "
    rf"mean {_N} mm; orientation max {_N} mrad, mean {_N} mrad"
)
_TABLE_DYNAMICS = re.compile(
    rf"dynamics (?:verified|FAILED) on \d+ \+ 1 states \(q, qd, qdd\): torques max {_N} N·m, "
    rf"mean {_N} N·m \(gravity {_N}(?:, {_N})* in the base\)"
)
_MATLAB_SELF_CHECK = re.compile(r"% Self-check data: ")
LAYOUTS: dict[str, Layout] = {
    "csv": Layout(cells=True),
    "markdown": Layout(sentences=(("verification", _MARKDOWN_VERIFIED),), display=True),
    "table": Layout(
        sentences=(("verification", _TABLE_VERIFIED), ("dynamics verification", _TABLE_DYNAMICS)),
        display=True,
    ),
    "latex": Layout(header="% ", display=True),
    "rtb-matlab": Layout(header="% ", self_check=_MATLAB_SELF_CHECK),
    "rst-matlab": Layout(header="% ", self_check=_MATLAB_SELF_CHECK),
    "matlab": Layout(header="%   ", self_check=re.compile(r"function err = self_check\(\)$")),
    "rtb-python": Layout(header="", inert=_in_docstring, self_check=re.compile(r"# The self-check: ")),
}
LAYOUTS["rtb-python-ets"] = LAYOUTS["rtb-python"]  # the same docstring header and self-check
_PLAIN = Layout()  # no format named: every line is the model's


@dataclass
class Comparison:
    """The outcome of one committed output against the regenerated one."""

    differs: bool
    provenance: list[str] = field(default_factory=list)  # what changed that is not the model


# --- text formats: which lines are provenance ---------------------------------------------------


def _checkout(old: str, new: str) -> str:
    """The committed text with CRLF line ends read as LF (a CRLF checkout is the same file),
    unless the tool's own text holds a CR (a CSV cell of a name with a line break)."""
    return old if "\r" in new else old.replace("\r\n", "\n")


def _lines(text: str) -> list[str]:
    """Only \\n ends a line here, so a lone CR or U+2028 stays inside its line, where it differs."""
    return text.split("\n")


def _header_at(lines: list[str], prefix: str) -> int | None:
    """Where the tool's header block starts in its own text: every HEADER_KEYS line in order."""
    starts = [prefix + key + ": " for key in HEADER_KEYS]
    for i in range(len(lines) - len(starts) + 1):
        if all(lines[i + k].startswith(s) for k, s in enumerate(starts)):
            return i
    return None


def _provenance_places(new: list[str], layout: Layout) -> dict[int, tuple[str, Callable[[str], bool]]]:
    """{line index: (provenance key, whether a committed line there is that provenance)},
    found in the regenerated (trusted) lines."""
    places: dict[int, tuple[str, Callable[[str], bool]]] = {}
    if layout.header is not None:
        at = _header_at(new, layout.header)
        if at is not None:
            for k, key in enumerate(HEADER_KEYS):
                if key in HEADER_PROVENANCE:
                    start = layout.header + key + ": "
                    places[at + k] = (key, _header_line(start, layout.inert))
    for i, line in enumerate(new):
        for key, sentence in layout.sentences:
            if sentence.fullmatch(line):
                places[i] = (key, _sentence_line(sentence))
    return places


def _header_line(start: str, inert: Callable[[str], bool]) -> Callable[[str], bool]:
    return lambda line: line.startswith(start) and inert(line[len(start) :])


def _sentence_line(sentence: re.Pattern) -> Callable[[str], bool]:
    return lambda line: sentence.fullmatch(line) is not None


def _split(old: list[str], new: list[str], layout: Layout):
    """(the committed model lines, the regenerated model lines, the provenance keys changed):
    model lines as (index, text); a line is provenance only where the regenerated text has
    provenance and the committed line there has its form."""
    places = _provenance_places(new, layout)
    changed: list[str] = []
    a, b = [], []
    for i, line in enumerate(new):
        place = places.get(i)
        if place is not None and i < len(old) and place[1](old[i]):
            if old[i] != line and place[0] not in changed:
                changed.append(place[0])
            continue
        b.append((i, line))
        if i < len(old):
            a.append((i, old[i]))
    a += [(i, old[i]) for i in range(len(new), len(old))]
    return a, b, changed


# --- numbers and lines --------------------------------------------------------------------------


def _pi_value(token: str) -> float:
    sign = -1.0 if token.startswith("-") else 1.0
    body = token.lstrip("+-")
    head, _, div = body.partition("/")
    k = head.replace("np.pi", "").replace("\\pi", "").replace("pi", "").rstrip("*")
    return sign * (float(k) if k else 1.0) * math.pi / (float(div) if div else 1.0)


def _tokens(line: str, display: bool) -> list:
    """A line as alternating text and numbers (as floats; degrees as radians in a display)."""
    out: list = []
    pos = 0
    for m in _NUMBER.finditer(line):
        text = line[pos : m.start()]
        out.append(re.sub(r"\s+", " ", text) if display else text)
        token = m.group(0)
        value = _pi_value(token) if m.group("pi") else float(token)
        if display and line.startswith("°", m.end()):
            value = math.radians(value)
        out.append(value)
        pos = m.end()
    rest = line[pos:]
    out.append(re.sub(r"\s+", " ", rest) if display else rest)
    return out


def _same_number(x: float, y: float, tolerance: float) -> bool:
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    if math.isinf(x) or math.isinf(y):
        return x == y
    return abs(x - y) <= tolerance + 4 * math.ulp(max(abs(x), abs(y)))


def _same_tokens(ta: list, tb: list, tolerance: float) -> bool:
    if len(ta) != len(tb):
        return False
    for x, y in zip(ta, tb, strict=True):
        if isinstance(x, str) or isinstance(y, str):
            if not (isinstance(x, str) and isinstance(y, str) and x == y):
                return False
        elif not _same_number(x, y, tolerance):
            return False
    return True


def _same_line(a: str, b: str, tolerance: float, display: bool = False) -> bool:
    return a == b or _same_tokens(_tokens(a, display), _tokens(b, display), tolerance)


_CELL_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _csv_rows(text: str) -> list[list[str]] | None:
    try:
        return list(csv.reader(io.StringIO(text, newline=""), strict=True))
    except csv.Error:
        return None


def _same_cell(a: str, b: str, tolerance: float) -> bool:
    if a == b:
        return True
    if _CELL_NUMBER.fullmatch(a) and _CELL_NUMBER.fullmatch(b):
        return _same_number(float(a), float(b), tolerance)
    return False


def _same_csv(old: str, new: str, tolerance: float) -> bool:
    a, b = _csv_rows(old), _csv_rows(new)
    if a is None or b is None or len(a) != len(b):
        return False
    return all(
        len(x) == len(y) and all(_same_cell(p, q, tolerance) for p, q in zip(x, y, strict=True))
        for x, y in zip(a, b, strict=True)
    )


# --- JSON ---------------------------------------------------------------------------------------


class _Duplicate(ValueError):
    pass


def _no_duplicates(pairs):
    keys = [k for k, _ in pairs]
    if len(set(keys)) != len(keys):
        raise _Duplicate(next(k for k in keys if keys.count(k) > 1))
    return dict(pairs)


def _json(text: str):
    """The JSON object ``text`` holds, or None (not JSON, not an object, or a duplicate key)."""
    try:
        doc = json.loads(text, object_pairs_hook=_no_duplicates)
    except (ValueError, RecursionError):
        return None
    return doc if isinstance(doc, dict) else None


def _same_data(a, b, tolerance: float) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return _same_number(float(a), float(b), tolerance)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_data(a[k], b[k], tolerance) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_data(x, y, tolerance) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


def _json_type(value) -> str:
    return "object" if isinstance(value, dict) else type(value).__name__


def _json_split(old: dict, new: dict):
    """(committed model, regenerated model, provenance keys changed): a committed provenance key
    is set aside only with the type the tool writes there (an object where it writes one)."""
    changed = []
    a, b = dict(old), dict(new)
    for key in PROVENANCE_KEYS:
        x, y = old.get(key), new.get(key)
        if key in old and key in new and _json_type(x) != _json_type(y):
            continue  # not the tool's provenance: compared as the model
        a.pop(key, None)
        b.pop(key, None)
        if isinstance(x, dict) and isinstance(y, dict):
            changed += [f"{key}.{k}" for k in sorted(set(x) | set(y)) if x.get(k) != y.get(k)]
        elif x != y:
            changed.append(key)
    return a, b, changed


# --- the comparison -----------------------------------------------------------------------------


def _format(new: str, fmt: str | None) -> str | None:
    if fmt is None and _json(new) is not None:
        return "json"
    return fmt


def compare(old: str, new: str, tolerance: float, fmt: str | None = None) -> Comparison:
    """Whether ``old`` (committed) means something else than ``new`` (regenerated by the tool,
    in format ``fmt``), and which provenance changed."""
    if old == new:  # the usual case in CI: the same text, nothing to parse or compare
        return Comparison(False, [])
    old = _checkout(old, new)
    fmt = _format(new, fmt)
    if fmt == "json":
        old_doc, new_doc = _json(old), _json(new)
        if old_doc is None or new_doc is None:
            return Comparison(True)
        a, b, changed = _json_split(old_doc, new_doc)
        return Comparison(not _same_data(a, b, tolerance), changed)
    layout = LAYOUTS.get(fmt or "", _PLAIN)
    lines_a, lines_b, changed = _split(_lines(old), _lines(new), layout)
    if layout.cells:
        same = _same_csv(old, new, tolerance)
        return Comparison(not same, changed)
    same = len(lines_a) == len(lines_b) and all(
        _same_line(x, y, tolerance, layout.display) for (_, x), (_, y) in zip(lines_a, lines_b, strict=True)
    )
    return Comparison(not same, changed)


def differs(old: str, new: str, tolerance: float, fmt: str | None = None) -> bool:
    """True when ``old`` differs from ``new`` beyond the tolerance (provenance aside)."""
    return compare(old, new, tolerance, fmt).differs


def placement_changed(old: str, new: str) -> str | None:
    """'joint -> conventional' where two JSON tables differ only in their frame placement.

    Same chain, the same forward kinematics (base · A1 ··· An · tool at random joint values,
    to 1e-9), but another placement: the numbers moved with the frames, not the robot.
    """
    old_doc, new_doc = _json(old), _json(new)
    if not isinstance(old_doc, dict) or not isinstance(new_doc, dict):
        return None
    before, after = old_doc.get("placement", "joint"), new_doc.get("placement", "joint")
    if before == after:
        return None
    import numpy as np

    from baxter_dh_cli.errors import InputError
    from baxter_dh_cli.model import kinematics
    from baxter_dh_cli.tables import read as tables

    try:
        a, b = tables.from_json(old), tables.from_json(new)
    except InputError:
        return None
    if [r.joint for r in a.rows] != [r.joint for r in b.rows] or (a.base_link, a.tip_link) != (
        b.base_link,
        b.tip_link,
    ):
        return None
    q = np.random.default_rng(0).uniform(-3.0, 3.0, size=(64, len(a.rows)))
    with np.errstate(all="ignore"):  # an overflow is no proof of anything: NaN is not "the same"
        gap = np.abs(kinematics.dh_fk(a, q) - kinematics.dh_fk(b, q)).max()
    if not gap <= 1e-9:
        return None
    return f"{before} -> {after}"


def _skeleton(line: str, display: bool) -> str:
    """A line with its numbers blanked: lines that differ only in numbers pair up in a diff."""
    text = _NUMBER.sub("#", line)
    return re.sub(r"\s+", " ", text) if display else text


def _changes(a, b, tolerance: float, display: bool):
    """[(committed lines, regenerated lines, regenerated index)] that differ beyond the tolerance."""
    keys_a = [_skeleton(t, display) for _, t in a]
    keys_b = [_skeleton(t, display) for _, t in b]
    out = []
    matcher = difflib.SequenceMatcher(None, keys_a, keys_b, autojunk=False)
    for op, i1, i2, j1, j2 in matcher.get_opcodes():
        if op == "equal":
            for (ia, x), (ib, y) in zip(a[i1:i2], b[j1:j2], strict=True):
                if not _same_line(x, y, tolerance, display):
                    out.append(([(ia, x)], [(ib, y)], ib))
        else:
            at = b[j1][0] if j1 < len(b) else (b[-1][0] + 1 if b else 0)
            out.append((a[i1:i2], b[j1:j2], at))
    return out


def diff(
    old: str, new: str, name: str, limit: int = 40, tolerance: float = 0.0, fmt: str | None = None
) -> str:
    """The committed lines that differ from the regenerated ones beyond the tolerance, and
    those, at most ``limit`` lines (provenance left out; where only the frame placement changed,
    that one line). The model's own lines come first: a change of the self-check's sample data
    (the URDF's poses and torques, which follow from the model) is one line at the end when
    anything else changed too."""
    moved = placement_changed(old, new)
    if moved is not None:
        return f"{name}: placement changed ({moved}): the same model in other frames; regenerate it"
    old = _checkout(old, new)
    fmt = _format(new, fmt)
    layout = LAYOUTS.get(fmt or "", _PLAIN)
    old_doc, new_doc = (_json(old), _json(new)) if fmt == "json" else (None, None)
    if old_doc is not None and new_doc is not None:  # the same layout on both sides
        from baxter_dh_cli.export.to_json import dumps

        model_a, model_b, _ = _json_split(old_doc, new_doc)
        a = list(enumerate(dumps(model_a).split("\n")))
        b = list(enumerate(dumps(model_b).split("\n")))
        start = None
    else:
        new_lines = _lines(new)
        a, b, _ = _split(_lines(old), new_lines, layout)
        if fmt == "json" and _json(old) is None:
            a = [(i, "(not a JSON object with unique keys) " + t) if i == 0 else (i, t) for i, t in a]
        pattern = layout.self_check
        start = next((i for i, t in enumerate(new_lines) if pattern.match(t)), None) if pattern else None
    changes = _changes(a, b, tolerance, layout.display)
    if not changes and a != b:  # equal within the tolerance line by line, yet a difference (CSV cells)
        changes = [(a, b, 0)]
    samples = [c for c in changes if start is not None and c[2] >= start]
    shown = [c for c in changes if c not in samples] or samples
    out = [f"--- {name} (committed)", f"+++ {name} (regenerated)"]
    for old_part, new_part, _ in shown:
        where = new_part[0][0] + 1 if new_part else (old_part[0][0] + 1 if old_part else 0)
        out.append(f"@@ line {where} @@")
        out += [f"-{t}" for _, t in old_part] + [f"+{t}" for _, t in new_part]
    if len(out) > limit:
        out = out[:limit] + [f"... ({len(out) - limit} more diff lines)"]
    if shown is not samples and samples:
        count = sum(max(len(o), len(n)) for o, n, _ in samples)
        out.append(f"... and {count} changed lines of the self-check's sample data (from the model)")
    return "\n".join(out)
