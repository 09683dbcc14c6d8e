"""``--check``: does a committed output still mean what the description gives, within the tolerance?

What is compared is the model: the DH table, base, tool, joint limits, mimic rows and mass
properties, names and words. Provenance (the generator and its version, the source's path,
sha256 and xacro args, the command line, the verification figures) is compared too, but a
change there is reported, never a difference: appending an XML comment to a URDF changes
its sha256, not its model.

- JSON: both sides are parsed; numbers are equal within the tolerance, everything else
  exactly; the provenance keys (``PROVENANCE_KEYS``) are set aside.
- Text formats (CSV, Markdown, LaTeX, MATLAB, Python, table): lines that carry provenance
  (``key: value`` header lines, after any comment mark, and the verification sentences)
  are set aside; every other line is cut into numbers and text. Text must match (runs of
  white space count as one space), numbers must agree within the tolerance, and ``pi``
  multiples (``-pi/2``, ``2\\pi/3``) count as the numbers they spell. The formats that
  print rounded numbers (``ROUNDED``: Markdown, LaTeX, table) also allow half a unit of the
  last digit each side prints: a rounded display may step by one digit for a tiny change.
"""

from __future__ import annotations

import difflib
import json
import math
import re
from dataclasses import dataclass, field

ROUNDED = ("markdown", "latex", "table")  # formats whose numbers are rounded for display
# JSON keys whose values are provenance (not the model).
PROVENANCE_KEYS = ("generator", "source", "command", "verification", "dynamics_verification")
# Header lines "key: value" (after a comment mark: %, #, //, ;) that are provenance.
_PROVENANCE_LINE = re.compile(
    r"^[\s%#/;*]*(generator|source|sha256|xacro args|command|verification|dynamics verification):"
)
# The verification sentences of the Markdown and table formats.
_VERIFICATION_LINE = re.compile(
    r"^\s*(Verified against the URDF|(verified|FAILED) on the zero pose|dynamics (verified|FAILED) on)"
)
_NUMBER = re.compile(
    r"(?<![\w.])(?:"
    r"(?P<pi>[-+]?(?:\d+\s*\*?\s*)?\\?pi(?:\s*/\s*\d+)?)"
    r"|(?P<num>[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?)"
    r")(?![\w.])"
)


@dataclass
class Comparison:
    """The outcome of one committed output against the regenerated one."""

    differs: bool
    provenance: list[str] = field(default_factory=list)  # what changed that is not the model


def _provenance_key(line: str) -> str | None:
    m = _PROVENANCE_LINE.match(line)
    if m:
        return m.group(1)
    m = _VERIFICATION_LINE.match(line)
    if m:
        return "dynamics verification" if "dynamics" in m.group(1) else "verification"
    return None


def _split(text: str) -> tuple[list[str], dict[str, list[str]]]:
    """(the model's lines, provenance key -> its lines)."""
    model, provenance = [], {}
    for line in text.splitlines():
        key = _provenance_key(line)
        if key is None:
            model.append(line)
        else:
            provenance.setdefault(key, []).append(line)
    return model, provenance


def _pi_value(token: str) -> float:
    sign = -1.0 if token.startswith("-") else 1.0
    body = token.lstrip("+-").replace(" ", "")
    head, _, div = body.partition("/")
    k = head.replace("\\pi", "").replace("pi", "").rstrip("*")
    return sign * (float(k) if k else 1.0) * math.pi / (float(div) if div else 1.0)


def _half_unit(token: str) -> float:
    """Half a unit of the last digit a number token prints (0 for an integer: exact)."""
    mantissa, _, exponent = token.lower().partition("e")
    if "." not in mantissa:
        return 0.0 if not exponent else 0.5 * 10.0 ** int(exponent)
    decimals = len(mantissa.split(".", 1)[1])
    return 0.5 * 10.0 ** ((int(exponent) if exponent else 0) - decimals)


def _tokens(line: str, rounded: bool) -> list:
    """A line as alternating text (white space collapsed) and (value, allowance) numbers."""
    out, pos = [], 0
    for m in _NUMBER.finditer(line):
        out.append(" ".join(line[pos : m.start()].split()))
        token = m.group(0)
        if m.group("pi"):
            out.append((_pi_value(token), 0.0))
        else:
            out.append((float(token), _half_unit(token) if rounded else 0.0))
        pos = m.end()
    out.append(" ".join(line[pos:].split()))
    return out


def _same_number(a, b, tolerance: float) -> bool:
    (x, hx), (y, hy) = a, b
    if math.isnan(x) or math.isnan(y):
        return math.isnan(x) and math.isnan(y)
    if math.isinf(x) or math.isinf(y):
        return x == y
    return abs(x - y) <= tolerance + hx + hy + 4 * math.ulp(max(abs(x), abs(y)))


def _same_line(a: str, b: str, tolerance: float, rounded: bool) -> bool:
    if a == b:
        return True
    ta, tb = _tokens(a, rounded), _tokens(b, rounded)
    if len(ta) != len(tb):
        return False
    for x, y in zip(ta, tb, strict=True):
        if isinstance(x, str) or isinstance(y, str):
            if x != y:
                return False
        elif not _same_number(x, y, tolerance):
            return False
    return True


def _json(text: str):
    try:
        doc = json.loads(text)
    except (ValueError, RecursionError):
        return None
    return doc if isinstance(doc, dict) else None


def _same_data(a, b, tolerance: float) -> bool:
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return _same_number((float(a), 0.0), (float(b), 0.0), tolerance)
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same_data(a[k], b[k], tolerance) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same_data(x, y, tolerance) for x, y in zip(a, b, strict=True))
    return a == b


def _json_provenance(old: dict, new: dict) -> list[str]:
    changed = []
    for key in PROVENANCE_KEYS:
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            changed += [f"{key}.{k}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
        elif a != b:
            changed.append(key)
    return changed


def _model(doc: dict) -> dict:
    return {k: v for k, v in doc.items() if k not in PROVENANCE_KEYS}


def compare(old: str, new: str, tolerance: float, fmt: str | None = None) -> Comparison:
    """Whether ``new`` means something else than ``old``, and which provenance changed.

    ``fmt``: the format both are written in (a ``ROUNDED`` one allows for display rounding).
    """
    if old == new:  # the usual case in CI: the same text, nothing to parse or compare
        return Comparison(False, [])
    rounded = fmt in ROUNDED
    old_doc, new_doc = _json(old), _json(new)
    if old_doc is not None and new_doc is not None:
        same = _same_data(_model(old_doc), _model(new_doc), tolerance)
        return Comparison(not same, _json_provenance(old_doc, new_doc))
    (a, pa), (b, pb) = _split(old), _split(new)
    provenance = [key for key in dict.fromkeys([*pa, *pb]) if pa.get(key) != pb.get(key)]
    same = len(a) == len(b) and all(_same_line(x, y, tolerance, rounded) for x, y in zip(a, b, strict=True))
    return Comparison(not same, provenance)


def differs(old: str, new: str, tolerance: float, fmt: str | None = None) -> bool:
    """True when ``new`` differs from ``old`` beyond the tolerance (provenance aside)."""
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
    if np.abs(kinematics.dh_fk(a, q) - kinematics.dh_fk(b, q)).max() > 1e-9:
        return None
    return f"{before} -> {after}"


def diff(old: str, new: str, name: str, limit: int = 40) -> str:
    """A unified diff of the model's lines (provenance left out), at most ``limit`` lines (or,
    where only the frame placement changed, that one line)."""
    moved = placement_changed(old, new)
    if moved is not None:
        return f"{name}: placement changed ({moved}): the same model in other frames; regenerate it"
    old_doc, new_doc = _json(old), _json(new)
    if old_doc is not None and new_doc is not None:  # the same layout on both sides
        from baxter_dh_cli.export.to_json import dumps

        old, new = dumps(_model(old_doc)), dumps(_model(new_doc))
    lines = list(
        difflib.unified_diff(
            _split(old)[0], _split(new)[0], f"{name} (committed)", f"{name} (regenerated)", lineterm=""
        )
    )
    if len(lines) > limit:
        lines = lines[:limit] + [f"... ({len(lines) - limit} more diff lines)"]
    return "\n".join(lines)
