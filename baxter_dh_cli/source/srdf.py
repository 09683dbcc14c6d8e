"""MoveIt SRDF: named poses (``<group_state>``) and named chains (``<group><chain/>``).

Read with the URDF's safe parser (``urdfcheck.parse_xml``: no DTD, no entities, no network,
libxml2's limits) and the same file limits (``reading``); every defect is one line naming the
file, the element and its line.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

from baxter_dh_cli.errors import URDFError
from baxter_dh_cli.source import urdfcheck
from baxter_dh_cli.source.reading import decode, read_bytes

BUNDLED_BAXTER = Path(__file__).resolve().parents[1] / "robots" / "baxter" / "baxter.srdf"


@dataclass(frozen=True, slots=True)
class State:
    """One ``<group_state name group>``: joint name -> value (single-value joints only)."""

    name: str
    group: str
    values: dict[str, float]
    line: int


@dataclass(frozen=True, slots=True)
class SRDF:
    label: str
    states: tuple[State, ...]
    chains: dict[str, tuple[str, str]]  # group name -> (base_link, tip_link)


def read(path: str | os.PathLike) -> SRDF:
    """Parse an SRDF file; URDFError (file:line: element: what) for a malformed one."""
    label = str(path)
    text = decode(read_bytes(Path(path)), label)
    return parse(text, label)


def parse(text: str, label: str = "<srdf>") -> SRDF:
    root = urdfcheck.parse_xml(text, label)
    tag = root.tag if isinstance(root.tag, str) else ""
    if tag.split("}")[-1] != "robot":
        shown = urdfcheck.show(tag)
        raise URDFError(f"{label}:{root.sourceline}: root element is <{shown}>, not <robot>: not an SRDF")
    states = []
    for elt in root.iterfind("group_state"):
        name, group = _attr(label, elt, "name"), _attr(label, elt, "group")
        values: dict[str, float] = {}
        for joint in elt.iterfind("joint"):
            jname = _attr(label, joint, "name")
            raw = _attr(label, joint, "value")
            try:
                numbers = [float(v) for v in raw.split()]
            except ValueError:
                numbers = []
            shown = f'<joint name="{urdfcheck.show(jname)}" value="{urdfcheck.show(raw)}">'
            if not numbers or not all(math.isfinite(v) and abs(v) <= urdfcheck.MAX_GEOMETRY for v in numbers):
                raise URDFError(f"{label}:{joint.sourceline}: {shown}: not a finite number")
            if len(numbers) == 1:  # a multi-DOF joint (a floating base) is no chain joint
                values[jname] = numbers[0]
        states.append(State(name, group, values, elt.sourceline or 0))
    chains = {}
    for group in root.iterfind("group"):
        chain = group.find("chain")
        if chain is not None:
            chains[_attr(label, group, "name")] = (
                _attr(label, chain, "base_link"),
                _attr(label, chain, "tip_link"),
            )
    return SRDF(label, tuple(states), chains)


def _attr(label: str, elt, attr: str) -> str:
    value = elt.get(attr)
    if not value:
        raise URDFError(f"{label}:{elt.sourceline}: <{elt.tag}> has no '{attr}' attribute")
    if urdfcheck._CONTROL.search(value):
        raise URDFError(f"{label}:{elt.sourceline}: {attr} '{value}' contains a control character")
    return value


def poses(srdf: SRDF, variables: tuple[str, ...]) -> tuple[dict[str, tuple[float, ...]], list[str]]:
    """(name -> values in ``variables`` order, notices) of the states that give every variable.

    A state naming none of them is another group's: left out. One naming some but not all is
    skipped with a notice; joints off the chain are ignored. A name given twice keeps the first.
    """
    found: dict[str, tuple[float, ...]] = {}
    notices = []
    for state in srdf.states:
        named = [v for v in variables if v in state.values]
        if not named:
            continue
        if len(named) < len(variables):
            missing = ", ".join(v for v in variables if v not in state.values)
            notices.append(
                f"{srdf.label}:{state.line}: group_state '{state.name}' (group '{state.group}') "
                f"lacks chain joint(s) {missing}: skipped"
            )
            continue
        if state.name in found:
            continue
        found[state.name] = tuple(state.values[v] for v in variables)
    return found, notices
