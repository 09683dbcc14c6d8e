"""Robot, link and joint names as valid MATLAB and Python identifiers."""

from __future__ import annotations

import hashlib
import keyword
import re

from baxter_dh_cli.export.escape import one_line

MATLAB_KEYWORDS = frozenset(
    "break case catch classdef continue else elseif end for function global if otherwise "
    "parfor persistent return spmd switch try while".split()
)
MATLAB_MAX = 63  # namelengthmax
_HASH = 8  # hex digits of sha256 that keep two shortened names apart


def shortened(ident: str, limit: int, original: str) -> str:
    """``ident`` if it has at most ``limit`` characters, else cut and ended by ``_`` and a hash
    of ``original`` (the name it was made from): two long names that share their first
    ``limit`` characters stay two names, where a plain cut would make them one."""
    if len(ident) <= limit:
        return ident
    digest = hashlib.sha256(original.encode("utf-8", "surrogatepass")).hexdigest()[:_HASH]
    return ident[: limit - _HASH - 1].rstrip("_") + "_" + digest


def identifier(name: str, language: str = "python", taken: set[str] | None = None) -> str:
    """A valid identifier for ``name``; ``taken`` (updated) keeps the results unique.

    '/base-link 1' -> 'base_link_1'; a leading digit or an empty name get a prefix; keywords
    get a trailing underscore (Python) or an 'x_' prefix (MATLAB, which forbids a leading _).
    A MATLAB name longer than namelengthmax (63) is cut and ends in a hash (``shortened``).
    """
    ident = re.sub(r"[^0-9A-Za-z_]", "_", name)
    ident = re.sub(r"_+", "_", ident).strip("_") or "unnamed"
    if language == "matlab":
        if not ident[0].isalpha():
            ident = "x_" + ident
        if ident in MATLAB_KEYWORDS:
            ident = "x_" + ident
        ident = shortened(ident, MATLAB_MAX, name)
    else:
        if ident[0].isdigit():
            ident = "_" + ident
        if keyword.iskeyword(ident) or keyword.issoftkeyword(ident):
            ident += "_"
    if taken is not None:
        base, k = ident, 2
        while ident in taken:
            suffix = f"_{k}"
            ident = (base[: MATLAB_MAX - len(suffix)] if language == "matlab" else base) + suffix
            k += 1
        taken.add(ident)
    return ident


# Comments take the one-line form of escape.py (kept here for the callers that import it).
comment = one_line
