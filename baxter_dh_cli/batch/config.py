"""``convert --config FILE.toml`` (or a pyproject.toml's ``[tool.baxter-dh]``): a chain per robot.

A config is a list of batch jobs, one per ``[[robot]]``: its input (a file or a folder) and the
``run.Options`` it is converted with, all writing into one ``out_dir``. Every conversion option
that makes sense per robot may be set at the top (for every robot) or in a robot's table (for
that one): a robot's value replaces the top's, and a robot that picks its chain (``chain``,
``base``/``tip`` or ``all_chains``) drops the top's choice of chain altogether. Paths are relative
to the config file. The file is parsed with tomllib (tomli before Python 3.11); a key that is not
known, a value of the wrong type, a missing input and contradicting keys are each one error that
names the file, its line and the key.
"""

from __future__ import annotations

import math
import os
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from baxter_dh_cli import api, defaults
from baxter_dh_cli.batch import outdir, tomlkeys
from baxter_dh_cli.batch.run import Options, stem
from baxter_dh_cli.errors import ConversionError
from baxter_dh_cli.source.sandbox import Sandbox

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - the same parser, before it joined the standard library
    import tomli as tomllib

PYPROJECT_TABLE = ("tool", "baxter-dh")
REPORT_FORMATS = ("json", "junit")
CHOICE_OF_CHAIN = ("chain", "base", "tip", "all_chains")


class ConfigError(ConversionError):
    """A config file that cannot be used as it is: bad usage (exit 2), nothing converted."""

    exit_code = 2


# key -> (what it must be, in words; a check that returns the value as the options need it)
def _text(v: Any) -> str | None:
    return v if isinstance(v, str) and v else None


def _flag(v: Any) -> bool | None:
    return v if isinstance(v, bool) else None


def _count(v: Any) -> int | None:
    return v if isinstance(v, int) and not isinstance(v, bool) and v >= 0 else None


def _positive(v: Any) -> int | None:
    return v if _count(v) is not None and v >= 1 else None


def _tolerance(v: Any) -> float | None:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0
    return float(v) if ok else None


def _texts(v: Any) -> tuple[str, ...] | None:
    return tuple(v) if isinstance(v, list) and all(_text(x) for x in v) else None


def _gravity(v: Any) -> tuple[float, ...] | None:
    numbers = isinstance(v, list) and len(v) == 3
    numbers = numbers and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    return tuple(float(x) for x in v) if numbers and all(math.isfinite(x) for x in v) else None


def _args(v: Any) -> dict[str, str] | None:
    """xacro arguments: NAME = "VALUE" (a boolean or number is written as xacro reads it)."""
    if not isinstance(v, dict):
        return None
    out = {}
    for name, value in v.items():
        if isinstance(value, bool):
            out[name] = "true" if value else "false"
        elif isinstance(value, (str, int, float)):
            out[name] = str(value)
        else:
            return None
    return out


def _choice(*allowed: str):
    def check(v: Any) -> str | None:
        return v if v in allowed else None

    return check


def _formats(v: Any) -> tuple[str, ...] | None:
    from baxter_dh_cli import export

    found = _texts(v)
    if not found:
        return None
    canonical = tuple(export.canonical(f) for f in found)
    return None if None in canonical else tuple(dict.fromkeys(c for c in canonical if c))


def _format_words() -> str:
    from baxter_dh_cli import export

    return "a list of formats (" + ", ".join(export.format_names()) + ")"


# The keys a robot's table and the top may both set.
ROBOT_KEYS: dict[str, tuple[str, Any]] = {
    "formats": ("", _formats),  # its words are the format names, filled in by _words()
    "chain": ("a chain name (a string)", _text),
    "base": ("a link name (a string)", _text),
    "tip": ("a link name (a string)", _text),
    "all_chains": ("true or false", _flag),
    "args": ('a table of xacro arguments, NAME = "VALUE"', _args),
    "package_paths": ('a list of folders ("DIR" or "NAME=DIR")', _texts),
    "allow_paths": ("a list of folders", _texts),
    "allow_env": ("a list of environment variable names", _texts),
    "no_sandbox": ("true or false", _flag),
    "convention": ('"standard" or "modified"', _choice("standard", "modified")),
    "placement": ('"conventional" or "joint"', _choice("conventional", "joint")),
    "exact": ("true or false", _flag),
    "samples": ("a whole number, 0 or more", _count),
    "seed": ("a whole number, 0 or more", _count),
    "tolerance": ("a number, 0 or more (m and rad)", _tolerance),
    "verify_dynamics": ("true or false", _flag),
    "gravity": ("three numbers [gx, gy, gz] (m/s²)", _gravity),
    "self_check": ('"all", "poses" or "none"', _choice(*defaults.SELF_CHECK_MODES)),
    "srdf": ("a MoveIt SRDF file (a string, relative to the config file)", _text),
}
# Only in a robot's table.
OWN_KEYS: dict[str, tuple[str, Any]] = {
    "input": ("a file or folder (a string, relative to the config file)", _text),
    "name": ("a file name stem for the outputs (letters, digits, _ and -)", _text),
}
# Only at the top.
TOP_KEYS: dict[str, tuple[str, Any]] = {
    "out_dir": ("a folder (a string, relative to the config file)", _text),
    "report": ("a file (a string, relative to the config file)", _text),
    "report_format": ('"json" or "junit"', _choice(*REPORT_FORMATS)),
    "jobs": ("a whole number, 1 or more", _positive),
    "robot": ("an array of tables, [[robot]]", None),
}


@dataclass(frozen=True)
class Job:
    """One robot's input and how it is converted; ``line`` is where its table starts."""

    input: str
    options: Options
    line: int | None = None


@dataclass(frozen=True)
class Config:
    path: Path
    out_dir: Path
    jobs: tuple[Job, ...]
    report: Path | None = None
    report_format: str = "json"
    workers: int | None = None  # None: --jobs's default (pool.auto_jobs)
    notes: tuple[str, ...] = field(default=())


class _Reader:
    def __init__(self, path: Path, text: str, prefix: tuple) -> None:
        self.path, self.prefix = path, prefix
        self.lines = tomlkeys.key_lines(text)
        self.folder = path.parent

    def where(self, path: tuple) -> str:
        line = tomlkeys.line_of(self.lines, self.prefix + path)
        return f"{self.path}:{line}" if line is not None else str(self.path)

    @staticmethod
    def shown(path: tuple) -> str:
        """A key path as it reads: robot[2].tip (robots counted from 1)."""
        out = ""
        for part in path:
            out += f"[{part + 1}]" if isinstance(part, int) else (f".{part}" if out else str(part))
        return out

    def fail(self, path: tuple, message: str) -> ConfigError:
        return ConfigError(f"{self.where(path)}: {self.shown(self.prefix + path)}: {message}")

    def value(self, table: dict, key: str, known: dict, at: tuple) -> Any:
        words, check = known[key]
        if key == "formats":
            words = _format_words()
        got = check(table[key])
        if got is None:
            raise self.fail(at + (key,), f"expected {words}, got {table[key]!r}")
        return got

    def resolved(self, text: str) -> str:
        """A path relative to the config file's folder (~ expanded)."""
        p = Path(text).expanduser()
        return str(p if p.is_absolute() else self.folder / p)

    def unknown(self, table: dict, allowed, at: tuple, hint: str) -> None:
        import difflib

        for key in table:
            if key not in allowed:
                close = difflib.get_close_matches(str(key), list(allowed), n=1)
                said = f"did you mean {close[0]!r}?" if close else hint
                raise self.fail(at + (key,), f"unknown key {key!r}; {said}")


def load(path: str | os.PathLike) -> Config:
    """Read a config (a pyproject.toml: its [tool.baxter-dh] table); ConfigError for any fault."""
    shown = Path(path)
    try:
        data = Path(path).read_bytes()
    except OSError as e:
        raise ConfigError(f"--config {path}: cannot read it: {e.strerror or e}") from None
    try:
        text = data.decode("utf-8")
        doc = tomllib.loads(text)
    except UnicodeDecodeError as e:
        raise ConfigError(f"--config {path}: not UTF-8 text (byte {e.start})") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None
    prefix: tuple = ()
    if shown.name == "pyproject.toml":
        table = doc.get("tool", {}).get("baxter-dh") if isinstance(doc.get("tool"), dict) else None
        if not isinstance(table, dict):
            raise ConfigError(f"{path}: no [tool.baxter-dh] table: nothing to convert (usage.md, --config)")
        doc, prefix = table, PYPROJECT_TABLE
    reader = _Reader(shown, text, prefix)
    return _config(reader, doc)


def _config(reader: _Reader, doc: dict) -> Config:
    everything = {**ROBOT_KEYS, **TOP_KEYS}
    reader.unknown(doc, everything, (), "a config's top level takes " + ", ".join(everything))
    for key in ("out_dir", "robot"):
        if key not in doc:
            raise ConfigError(f"{reader.where(())}: {key} is missing: a config names {_needs(key)}")
    top = {k: reader.value(doc, k, everything, ()) for k in doc if k != "robot"}
    _refuse_two_choices(reader, top, ())
    robots = doc["robot"]
    if not isinstance(robots, list) or not robots or not all(isinstance(r, dict) for r in robots):
        raise reader.fail(("robot",), "expected one [[robot]] table or more")
    jobs = []
    per_robot = {**ROBOT_KEYS, **OWN_KEYS}
    for i, table in enumerate(robots):
        at = ("robot", i)
        reader.unknown(table, per_robot, at, "a [[robot]] takes " + ", ".join(per_robot))
        if "input" not in table:
            raise reader.fail(at, "input is missing: each [[robot]] names its description file")
        own = {k: reader.value(table, k, per_robot, at) for k in table}
        _refuse_two_choices(reader, own, at)
        jobs.append(_job(reader, top, own, at))
    jobs = _unique_names(reader, jobs)
    report = Path(reader.resolved(top["report"])) if "report" in top else None
    out_dir = Path(reader.resolved(top["out_dir"]))
    return Config(
        reader.path, out_dir, tuple(jobs), report, top.get("report_format", "json"), top.get("jobs")
    )


def _needs(key: str) -> str:
    return "the folder its outputs go to (out_dir = ...)" if key == "out_dir" else "its [[robot]] tables"


def _refuse_two_choices(reader: _Reader, table: dict, at: tuple) -> None:
    """A chain is picked one way: chain, base/tip, or all_chains."""
    if "chain" in table and ("tip" in table or "base" in table):
        other = "tip" if "tip" in table else "base"
        raise reader.fail(at + (other,), f"{other} and chain do not go together: pick the chain one way")
    if table.get("all_chains") and any(k in table for k in ("chain", "base", "tip")):
        other = next(k for k in ("chain", "base", "tip") if k in table)
        raise reader.fail(at + (other,), f"{other} and all_chains = true do not go together")


def _job(reader: _Reader, top: dict, own: dict, at: tuple) -> Job:
    settings = {k: v for k, v in top.items() if k in ROBOT_KEYS}
    if any(k in own for k in CHOICE_OF_CHAIN):  # the robot picks its own chain
        settings = {k: v for k, v in settings.items() if k not in CHOICE_OF_CHAIN}
    settings.update(own)
    target = reader.resolved(own["input"])
    if not os.path.exists(target):
        looked = f" (looked for {target})" if target != own["input"] else ""
        raise reader.fail(at + ("input",), f"{own['input']}: no such file or folder{looked}")
    for key in ("allow_paths",):
        for folder in settings.get(key, ()):
            if not os.path.exists(reader.resolved(folder)):
                raise reader.fail(at + (key,) if key in own else (key,), f"{folder}: no such file or folder")
    for name in settings.get("allow_env", ()):
        if "=" in name or "\x00" in name:
            key = at + ("allow_env",) if "allow_env" in own else ("allow_env",)
            raise reader.fail(key, f"{name!r}: not the name of an environment variable")
    srdf = settings.get("srdf")
    if srdf is not None:
        srdf = reader.resolved(srdf)
        key = at + ("srdf",) if "srdf" in own else ("srdf",)
        if not os.path.isfile(srdf):
            raise reader.fail(key, f"{settings['srdf']}: no such file")
        try:  # read here: a bad SRDF is a fault of the config, not one failure per robot
            api.srdf_of(srdf)
        except ConversionError as e:
            raise reader.fail(key, str(e)) from None
    packages = []
    for entry in settings.get("package_paths", ()):
        name, sep, folder = entry.partition("=")
        if sep and name and "/" not in name and os.sep not in name:
            packages.append(f"{name}={reader.resolved(folder)}")
        else:
            packages.append(reader.resolved(entry))
    sandbox = Sandbox(
        files=not settings.get("no_sandbox", False),
        allow_paths=tuple(reader.resolved(p) for p in settings.get("allow_paths", ())),
        allow_env=tuple(settings.get("allow_env", ())),
    )
    request = api.Request(
        args=settings.get("args", {}),
        package_paths=tuple(packages),
        chain=settings.get("chain"),
        base=settings.get("base"),
        tip=settings.get("tip"),
        convention=settings.get("convention", "standard"),
        placement=settings.get("placement", "conventional"),
        exact=settings.get("exact", False),
        samples=settings.get("samples", defaults.SAMPLES),
        seed=settings.get("seed", 0),
        tolerance=settings.get("tolerance", defaults.TOLERANCE),
        verify_dynamics=settings.get("verify_dynamics", False),
        gravity=settings.get("gravity", defaults.GRAVITY),
        sandbox=sandbox,
        srdf=srdf,
    )
    name = own.get("name")
    if name is not None and outdir.safe_part(name) != name:
        raise reader.fail(at + ("name",), f"{name!r}: use ASCII letters, digits, _ and - (not leading -)")
    options = Options(
        formats=settings.get("formats", ("json",)),
        request=request,
        all_chains=settings.get("all_chains", False),
        self_check=settings.get("self_check", "all"),
        name=name,
    )
    return Job(target, options, tomlkeys.line_of(reader.lines, reader.prefix + at))


def _unique_names(reader: _Reader, jobs: list[Job]) -> list[Job]:
    """Robots that would write the same ``<stem>[_<chain>]`` are told apart by their tip (then
    their base) where they pick one; any two still alike are an error naming both."""

    def key(job: Job) -> tuple:
        o = job.options
        if o.all_chains or Path(job.input).is_dir():  # names known only when converted
            return ("each", job.input, o.name)
        return (o.name or stem(job.input), o.request.chain)

    def clash(job: Job) -> bool:
        return sum(key(j) == key(job) for j in jobs) > 1

    renamed = []
    for job in jobs:
        o, r = job.options, job.options.request
        if clash(job) and o.name is None and r.tip is not None:
            parts = [stem(job.input), *([r.base] if r.base else []), r.tip]
            job = replace(job, options=replace(o, name=outdir.safe_part("_".join(parts))))
        renamed.append(job)
    jobs = renamed
    for i, job in enumerate(jobs):
        for other in jobs[:i]:
            if key(job) == key(other) and key(job)[0] != "each":
                where = f"line {other.line}" if other.line else "another robot"
                raise ConfigError(
                    f"{reader.path}:{job.line}: {reader.shown(reader.prefix + ('robot', i))}: this robot "
                    f'writes the same outputs as the one at {where}; give one of them a name = "..."'
                )
    return jobs
