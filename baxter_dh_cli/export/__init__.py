"""Exporters: each a pure function ``render(conversion, command=None) -> str``."""

from __future__ import annotations

from importlib import import_module

# format name -> (module, file suffix)
FORMATS: dict[str, tuple[str, str]] = {
    "json": ("to_json", ".json"),
    "csv": ("to_csv", ".csv"),
    "markdown": ("to_markdown", ".md"),
    "rtb-matlab": ("to_rtb_matlab", ".m"),
    "rst-matlab": ("to_rst_matlab", ".m"),
    "matlab": ("to_matlab", ".m"),
    "rtb-python": ("to_rtb_python", ".py"),
    "rtb-python-ets": ("to_rtb_python_ets", ".py"),
    "latex": ("to_latex", ".tex"),
    "table": ("to_table", ".txt"),
}
ALIASES = {"md": "markdown", "tex": "latex"}
# suffix -> format: the first format listed with it, so .m (shared by the three MATLAB
# formats) names rtb-matlab, as it always has, and .py names rtb-python (not rtb-python-ets).
SUFFIXES: dict[str, str] = {}
for _name, (_, _suffix) in FORMATS.items():
    SUFFIXES.setdefault(_suffix, _name)


def format_names() -> list[str]:
    """Every format name, in the order the help lists them.

    (Not ``names()``: ``export.names`` is the identifier module.)
    """
    return list(FORMATS)


def canonical(name: str) -> str | None:
    name = name.lower()
    name = ALIASES.get(name, name)
    return name if name in FORMATS else None


def from_suffix(path: str) -> str | None:
    """The format an output path's suffix names, or None."""
    lower = path.lower()
    for suffix, fmt in sorted(SUFFIXES.items(), key=lambda kv: -len(kv[0])):
        if lower.endswith(suffix):
            return fmt
    return None


def suffix(fmt: str) -> str:
    return FORMATS[fmt][1]


# Batch file names: the ETS model ends in _ets.py, so it never takes the name the DH model
# (rtb-python, .py) has in the same folder, whichever of the two a run asks for.
BATCH_SUFFIXES = {"rtb-python-ets": "_ets.py"}


def batch_suffix(fmt: str) -> str:
    """The end of a batch output's file name: the format's suffix, or BATCH_SUFFIXES'."""
    return BATCH_SUFFIXES.get(fmt, suffix(fmt))


SCRIPT_FORMATS = ("rtb-matlab", "rst-matlab", "matlab", "rtb-python", "rtb-python-ets")


def render(
    conv, fmt: str, command: str | None = None, self_check: str | bool = "all", name: str | None = None
) -> str:
    """The text of one format; scripts carry a self-check: ``self_check`` is ``all`` (poses and,
    where the model has mass, torques), ``poses`` or ``none`` (True and False: all and none).

    ``name``: for -f matlab, the function's name, the stem of the file it is written to (a
    function file is called by its file name); the other formats have no such name.
    """
    from baxter_dh_cli.export.samples import SelfCheck

    self_check = SelfCheck(self_check)  # a ValueError for anything else
    module = import_module(f".{FORMATS[fmt][0]}", __name__)
    if fmt == "matlab" and name is not None:
        return module.render(conv, command=command, self_check=self_check, name=name)
    if fmt in SCRIPT_FORMATS:
        return module.render(conv, command=command, self_check=self_check)
    return module.render(conv, command=command)
