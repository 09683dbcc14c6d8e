"""A strict, safe reading of URDF XML: every defect is one line with file, line and element.

yourdfpy reads what it is given and reports defects as Python exceptions or log lines (or
not at all: NaN passes, a missing parent is an AttributeError). This check runs first, on
an lxml tree parsed with entities, DTDs and network access disabled, and returns that tree.
See docs/security.md for what is refused and why.
"""

from __future__ import annotations

import itertools
import math
import re

from baxter_dh_cli.errors import UnsafeXMLError, URDFError

# "spherical" is Bullet's, not URDF's (pybullet_data's humanoid): accepted in the file, and a
# chain through one is refused by chain.extract, as floating and planar ones are.
JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical")
# Joint origins and axes beyond this (metres, or unitless for an axis) describe no robot, and
# their products overflow in the solver: refused as out of range.
MAX_GEOMETRY = 1e6
# Masses (kg) and inertias (kg·m²) beyond this describe no robot (a ship is 1e8 kg), and their
# products with lengths and speeds overflow in the mass-property merges and the dynamics: refused
# as out of range, as the origins of <inertial> are beyond MAX_GEOMETRY.
MAX_INERTIAL = 1e12
# A joint limit is a bound, not a length: one this far out (rad or m) bounds nothing a robot
# reaches. Gazebo writes "unlimited" as ±1e16, rtb-data's mobile bases ±999999 (kept: below
# this). Such a joint, and one whose lower is above its upper (Bullet's "no limit"), is read as
# unlimited, as a continuous joint is, with a notice naming it (``unlimited``). The other numbers
# of a <limit> (effort, velocity) play no part in the kinematics: finite is all they must be.
UNLIMITED = 1e6

# A DOCTYPE without an internal subset or an external identifier declares nothing: harmless.
_BARE_DOCTYPE = re.compile(r"<!DOCTYPE\s+[^\s\[>]+\s*>")
_XML_DECL = re.compile(r"<\?xml(?=[\s?])")
_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")
_SHOW_MAX = 80


def show(value: str) -> str:
    """A value as one short line for a message: whitespace collapsed, long values cut (other
    control characters stay: the terminal shows them escaped, messages.printable)."""
    value = " ".join(str(value).split())
    return value if len(value) <= _SHOW_MAX else value[: _SHOW_MAX - 3] + "..."


def _prolog(text: str):
    """The items before the root element, as (kind, start, end): kind is "pi" (``<?...?>``),
    "comment", "doctype" (a bare ``<!DOCTYPE name>``) or "dtd" (any other DOCTYPE, end -1).
    Stops at the root element, or at anything unterminated (the parser reports that)."""
    pos, n = (1 if text.startswith("\ufeff") else 0), len(text)
    while pos < n:
        while pos < n and text[pos] in " \t\r\n":
            pos += 1
        if text.startswith("<?", pos):
            end = text.find("?>", pos + 2)
            kind, end = "pi", (end + 2 if end >= 0 else -1)
        elif text.startswith("<!--", pos):
            end = text.find("-->", pos + 4)
            kind, end = "comment", (end + 3 if end >= 0 else -1)
        elif text.startswith("<!", pos) and text[pos + 2 : pos + 9].upper() == "DOCTYPE":
            bare = _BARE_DOCTYPE.match(text, pos)
            if bare is None:
                yield "dtd", pos, -1
                return
            kind, end = "doctype", bare.end()
        else:
            return
        if end < 0:
            return
        yield kind, pos, end
        pos = end


def check_prolog(text: str, filename: str) -> None:
    """Refuse DOCTYPE declarations with entities or an external DTD (the XML prolog only).

    A DTD can only appear before the root element, and entities can only be declared in it,
    so scanning the prolog is enough: entity bombs (billion laughs, quadratic blowup) and
    external entities (``SYSTEM "file:///..."``, ``http://``) never reach a parser.
    """
    for kind, pos, _ in _prolog(text):
        if kind == "dtd":
            line = text.count("\n", 0, pos) + 1
            raise UnsafeXMLError(
                f"{filename}:{line}: <!DOCTYPE> with entity declarations or an external DTD is not "
                f"allowed in a robot description (entities can expand without bound or read files)"
            )


def without_declaration(text: str) -> str:
    """The text without a BOM and without its XML declaration, wherever in the prolog it stands.

    The text is decoded already, so ``encoding="..."`` says nothing any more (re-decoding as
    Latin-1 would garble names); ``version`` is 1.0 for every parser here, yet Bullet's exporter
    writes ``version="0.0"``, which libxml2 refuses; and some files put blank lines or a comment
    before the declaration, where XML allows none. Only a complete ``<?xml ...?>`` before the root
    element is dropped (its newlines kept, so line numbers stay right); the rest is parsed as is.
    """
    start = 1 if text.startswith("\ufeff") else 0
    last, kept = start, []
    for kind, pos, end in _prolog(text):
        if kind == "dtd":
            break
        if kind == "pi" and _XML_DECL.match(text, pos):
            kept += [text[last:pos], "\n" * text.count("\n", pos, end - 2)]
            last = end
    if not kept:
        return text[start:]
    return "".join(kept) + text[last:]


def _parser(recover: bool = False):
    from lxml import etree

    return etree.XMLParser(
        resolve_entities=False,
        no_network=True,
        load_dtd=False,
        dtd_validation=False,
        huge_tree=False,  # libxml2's limits on depth and text size stay on
        remove_comments=True,
        remove_pis=True,
        remove_blank_text=True,
        recover=recover,
    )


def parse_xml(text: str, filename: str):
    """Parse XML text safely: no DTD, no entity expansion, no external resources.

    The XML declaration is dropped first (``without_declaration``): real files carry ones that
    libxml2 refuses, and the text is decoded already.

    Undeclared namespace prefixes (``<sensor:camera>`` in a gazebo block of an old URDF) are
    accepted: libxml2 reports them as errors but builds the same tree. Any other error is
    refused, so truncated XML never passes.
    """
    from lxml import etree

    check_prolog(text, filename)
    data = without_declaration(text).encode("utf-8")
    try:
        return etree.fromstring(data, parser=_parser())
    except etree.XMLSyntaxError:
        pass
    parser = _parser(recover=True)
    try:
        root = etree.fromstring(data, parser=parser)
    except etree.XMLSyntaxError as e:  # recover mode still gives up on some input
        raise URDFError(f"{filename}:{e.lineno or '?'}: malformed XML: {show(_message(e))}") from None
    for entry in parser.error_log:
        if entry.level_name in ("ERROR", "FATAL") and entry.type_name != "NS_ERR_UNDEFINED_NAMESPACE":
            raise URDFError(f"{filename}:{entry.line}: malformed XML: {show(entry.message)}")
    if root is None:
        raise URDFError(f"{filename}: malformed XML: no root element")
    return root


def _message(e) -> str:
    return str(getattr(e, "msg", None) or e).split(", line")[0]


class _Expanded(str):
    """The name of a xacro input, with the source line of each element of its expansion."""

    def __new__(cls, name: str, locations: list):
        self = super().__new__(cls, name)
        self.locations = locations
        return self


def _at(filename: str, elt) -> str:
    """``file:line`` of an element: in the text, or in the xacro source it was expanded from."""
    locations = getattr(filename, "locations", None)
    if locations is None:
        return f"{filename}:{elt.sourceline}"
    for i, other in enumerate(elt.getroottree().getroot().iter()):  # (only when a message is made)
        if other is elt:
            return (locations[i] if i < len(locations) else None) or str(filename)
    return str(filename)


def _line(filename: str, elt) -> str:
    """``line N`` (or ``file:N`` of a xacro source) for "first at ..." in a message."""
    return f"line {elt.sourceline}" if getattr(filename, "locations", None) is None else _at(filename, elt)


def _where(filename: str, elt) -> str:
    tag = elt.tag if isinstance(elt.tag, str) else "?"
    name = elt.get("name")
    label = f'<{tag} name="{show(name)}">' if name is not None else f"<{tag}>"
    return f"{_at(filename, elt)}: {label}"


class _Where:
    """``file:line: <tag name="...">``, formatted only when a message needs it."""

    __slots__ = ("filename", "elt")

    def __init__(self, filename: str, elt):
        self.filename, self.elt = filename, elt

    def __format__(self, spec: str) -> str:
        return format(_where(self.filename, self.elt), spec)


def numbers(
    filename: str, owner, elt, attr: str, count: int, default: str | None = None, limit: float | None = None
):
    """Parse ``count`` finite floats (at most ``limit`` in magnitude) from ``elt.attr``; URDFError if not."""
    raw = elt.get(attr, default)
    if raw is None:
        raise URDFError(f"{_where(filename, owner)}: <{elt.tag}> has no '{attr}' attribute")
    # The happy path builds no message: this runs for every number of every link and joint.
    values = _sound(raw, count, limit)
    if values is not None:
        return values
    try:
        values = list(map(float, raw.split()))
    except ValueError:
        values = None
    where, shown = _where(filename, owner), f'<{elt.tag} {attr}="{show(raw)}">'
    if values is None:
        raise URDFError(f"{where}: {shown}: not {count} numbers")
    if len(values) != count:
        raise URDFError(f"{where}: {shown}: {len(values)} numbers, expected {count}")
    if not all(math.isfinite(v) for v in values):
        raise URDFError(f"{where}: {shown}: not a finite number")
    raise URDFError(f"{where}: {shown}: out of range (more than {limit:g} in magnitude)")


def _name(filename: str, elt, attr: str = "name") -> str:
    """A required name attribute, free of control characters (they would break every export)."""
    value = elt.get(attr)
    if not value:
        raise URDFError(f"{_where(filename, elt)}: <{elt.tag}> has no '{attr}' attribute")
    if _CONTROL.search(value):
        raise URDFError(f"{_where(filename, elt)}: {attr} '{value}' contains a control character")
    return value


def check(text: str, filename: str = "<string>"):
    """Validate URDF text; return the lxml root element of a sound robot description."""
    return checked(text, filename)[0]


def checked(text: str, filename: str = "<string>", locations: list | None = None):
    """``check``'s root, the defects that matter only on a chain (joint name -> the error), and
    the joints whose limits are read as unlimited (joint name -> the notice, ``_check_limits``).

    ``locations``: where each element of ``text`` comes from (``file:line`` in document order,
    None where unknown), for a xacro expansion: messages name those lines, not the expansion's.
    """
    if locations is not None:
        filename = _Expanded(filename, locations)
    root = parse_xml(text, filename)
    tag = root.tag if isinstance(root.tag, str) else ""
    if tag.split("}")[-1] != "robot":
        raise URDFError(f"{_at(filename, root)}: root element is <{show(tag)}>, not <robot>: not a URDF")
    _drop_default_namespace(root)
    _name(filename, root)
    # One sweep over every number; the walk reads them again only to say where a bad one is.
    read = not _numbers_sound(root)
    links = _check_links(filename, root, read)
    joints, parts = _check_joints(filename, root, links, read)
    defects = _check_mimic(filename, joints, parts)
    unlimited = _check_limits(filename, joints, parts, defects)
    _check_tree(filename, root, links, joints, parts)
    return root, defects, unlimited


# Defects that matter only on a chain, kept on the URDF object parsed from a checked description
# (yourdfpy's URDF is unhashable, so not in a weak mapping): joint name -> the one-line error.
# ``chain.extract`` refuses a chain through one and names the others in warnings: a finger's
# broken mimic must not refuse the arm.
_DEFECTS = "_baxter_dh_defects"
_UNLIMITED = "_baxter_dh_unlimited"


def record(urdf, found: dict[str, str], unlimited: dict[str, str] | None = None) -> None:
    """Keep ``checked``'s defects (and notices of limits read as unlimited) with the URDF object
    parsed from the same text."""
    setattr(urdf, _DEFECTS, dict(found))
    setattr(urdf, _UNLIMITED, dict(unlimited or {}))


def defects(urdf) -> dict[str, str]:
    """The chain-only defects recorded for ``urdf`` (none for a URDF built another way)."""
    return getattr(urdf, _DEFECTS, None) or {}


# The <origin rpy> of every joint as written (joint name -> the attribute's text, None where the
# origin has no rpy), kept with the URDF object: whether 1.5708 is pi/2 rounded is judged by the
# digits it is written with (model/idealise.py), which yourdfpy's floats no longer have.
_WRITTEN = "_baxter_dh_written_rpy"


def written_rpy(root) -> dict[str, str | None]:
    """joint name -> its <origin rpy="..."> text (None: no origin, or no rpy) of a checked tree."""
    found: dict[str, str | None] = {}
    for joint in root:
        if joint.tag == "joint":
            origin = _first(joint, "origin")
            found[joint.get("name")] = None if origin is None else origin.get("rpy")
    return found


def record_written(urdf, found: dict[str, str | None]) -> None:
    """Keep ``written_rpy`` with the URDF object parsed from the same tree."""
    setattr(urdf, _WRITTEN, found)


def written(urdf) -> dict[str, str | None] | None:
    """The rpy texts recorded for ``urdf``, or None for a URDF built another way (no text)."""
    return getattr(urdf, _WRITTEN, None)


def unlimited(urdf) -> dict[str, str]:
    """The notices recorded for ``urdf``'s joints whose limits are read as unlimited (joint name
    -> the notice, naming the file, line and element)."""
    return getattr(urdf, _UNLIMITED, None) or {}


def unlimited_reason(lower: float, upper: float) -> str | None:
    """Why a revolute or prismatic joint's (lower, upper) is read as no limit, None if it is a limit."""
    if lower > upper:
        return 'lower is above upper, Bullet\'s "no limit": read as unlimited'
    if max(abs(lower), abs(upper)) >= UNLIMITED:
        return f'a bound of {UNLIMITED:g} or more, as Gazebo writes "unlimited": read as unlimited'
    return None


def _check_limits(filename: str, joints: dict, parts: dict, defects: dict) -> dict:
    """Revolute and prismatic joints whose <limit> is read as no limit (``unlimited_reason``):
    joint name -> the notice (continuous joints have no limits)."""
    found = {}
    for name, joint in joints.items():
        limit = parts[name].get("limit")
        if name in defects or limit is None or joint.get("type") not in ("revolute", "prismatic"):
            continue
        lower, upper = float(limit.get("lower", "0")), float(limit.get("upper", "0"))
        reason = unlimited_reason(lower, upper)
        if reason is not None:
            shown = f'<limit lower="{show(limit.get("lower", ""))}" upper="{show(limit.get("upper", ""))}">'
            found[name] = f"{_where(filename, joint)}: {shown}: {reason}"
    return found


def _drop_default_namespace(root) -> None:
    """``<robot xmlns="...">`` (xacro:targetNamespace writes one): read its elements unqualified."""
    if not root.tag.startswith("{"):
        return
    prefix = root.tag[: root.tag.index("}") + 1]
    for elt in root.iter():
        if isinstance(elt.tag, str) and elt.tag.startswith(prefix):
            elt.tag = elt.tag[len(prefix) :]


# The numbers of a joint's optional elements, and of a link's <inertia>: one number each.
_OPTIONAL_NUMBERS = {
    "limit": ("lower", "upper", "effort", "velocity"),
    "calibration": ("rising", "falling"),
    "safety_controller": ("soft_lower_limit", "soft_upper_limit", "k_position", "k_velocity"),
    "mimic": ("multiplier", "offset"),
}
_INERTIA = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
# A mimic's multiplier and offset beyond MAX_GEOMETRY overflow the joint values they make.
_OPTIONAL_LIMITS = {"mimic": MAX_GEOMETRY}


def _attrs(parent: str, child: str, *names: str) -> list[str]:
    return [f"{parent}/{child}/@{name}" for name in names]


# Every number the walk below checks, as (XPath of the attributes, count, limit): one path
# each, as a union of paths costs libxml2 quadratic time to merge. XPath sees every such
# element where the walk reads the first: the sweep is never the more lenient.
_NUMBERS = (
    *((path, 3, MAX_GEOMETRY) for path in _attrs("link/inertial", "origin", "xyz", "rpy")),
    *((path, 1, MAX_INERTIAL) for path in _attrs("link/inertial", "inertia", *_INERTIA)),
    *(
        (path, 1, _OPTIONAL_LIMITS.get(tag))
        for tag, attrs in _OPTIONAL_NUMBERS.items()
        for path in _attrs("joint", tag, *attrs)
    ),
    *(
        (path, 3, MAX_GEOMETRY)
        for path in _attrs("joint", "origin", "xyz", "rpy") + _attrs("joint", "axis", "xyz")
    ),
)
_MASSES = "link/inertial/mass/@value"


def _sound(raw: str, count: int, limit: float | None = None) -> list[float] | None:
    """``count`` finite floats, at most ``limit`` in magnitude, from ``raw``; None if not."""
    try:
        values = list(map(float, raw.split()))
    except ValueError:
        return None
    if len(values) != count or not all(map(math.isfinite, values)):
        return None
    if limit is not None and max(map(abs, values)) > limit:
        return None
    return values


def _all_sound(raws: list[str], count: int, limit: float | None) -> bool:
    """``_sound`` of every one of ``raws``, as whole-list operations: split each, check that
    each has ``count`` values, then parse and bound them all at once (no Python call per
    attribute: this sweep sees every number of a description)."""
    parts = list(map(str.split, raws))
    if not set(map(len, parts)) <= {count}:
        return False
    try:  # each distinct word once: most are "0"
        values = list(map(float, set(itertools.chain.from_iterable(parts))))
    except ValueError:
        return False
    if not all(map(math.isfinite, values)):
        return False
    return limit is None or not values or max(map(abs, values)) <= limit


# _NUMBERS' paths as lxml XPath objects, compiled once and grouped by (count, limit): a
# group's attributes are judged in one ``_all_sound``. Then _MASSES' path.
_COMPILED: list = []


def _compiled() -> list:
    if not _COMPILED:
        from lxml import etree

        groups: dict = {}
        for path, count, limit in _NUMBERS:  # (plain strings: no smart strings to build)
            groups.setdefault((count, limit), []).append(etree.XPath(path, smart_strings=False))
        _COMPILED.extend((finds, count, limit) for (count, limit), finds in groups.items())
        _COMPILED.append(etree.XPath(_MASSES, smart_strings=False))
    return _COMPILED


def _numbers_sound(root) -> bool:
    """Whether every number the walk checks is sound (and every mass >= 0), in one sweep."""
    *groups, find_masses = _compiled()
    for finds, count, limit in groups:
        if not _all_sound([raw for find in finds for raw in find(root)], count, limit):
            return False
    masses = find_masses(root)
    return _all_sound(masses, 1, MAX_INERTIAL) and (not masses or min(map(float, masses)) >= 0)


def _check_links(filename: str, root, read: bool = True) -> dict:
    links: dict[str, object] = {}
    for link in root.findall("link"):
        name = _name(filename, link)
        if name in links:
            raise URDFError(
                f"{_where(filename, link)}: duplicate link name (first at {_line(filename, links[name])})"
            )
        links[name] = link
        inertial = link.find("inertial") if read else None
        if inertial is not None:
            _check_inertial(filename, link, inertial)
    if not links:
        raise URDFError(f"{_at(filename, root)}: <robot> has no <link> elements")
    return links


def _check_inertial(filename: str, link, inertial) -> None:
    origin = inertial.find("origin")
    if origin is not None:
        numbers(filename, link, origin, "xyz", 3, "0 0 0", limit=MAX_GEOMETRY)
        numbers(filename, link, origin, "rpy", 3, "0 0 0", limit=MAX_GEOMETRY)
    mass = inertial.find("mass")
    if mass is not None:
        (m,) = numbers(filename, link, mass, "value", 1, "0", limit=MAX_INERTIAL)
        if m < 0:
            raise URDFError(f'{_where(filename, link)}: <mass value="{show(mass.get("value"))}">: negative')
    inertia = inertial.find("inertia")
    if inertia is not None:
        for attr in _INERTIA:
            numbers(filename, link, inertia, attr, 1, "0", limit=MAX_INERTIAL)


def _first(elt, tag: str):
    """``elt.find(tag)`` for a plain tag: its first child with that tag, or None (lxml's
    ``find`` goes through ElementPath, several times slower, and this runs per joint)."""
    for child in elt:
        if child.tag == tag:
            return child
    return None


def _parts(elt) -> dict:
    """Tag -> ``elt.find(tag)``, for every tag among ``elt``'s children, in one pass."""
    return {child.tag: child for child in reversed(elt)}  # (the first one of a tag wins)


def _check_joints(filename: str, root, links: dict, read: bool = True) -> tuple[dict, dict]:
    """joint name -> its element, and joint name -> its children by tag (``_parts``)."""
    joints: dict[str, object] = {}
    parts_of: dict[str, dict] = {}
    for joint in root.findall("joint"):
        name = _name(filename, joint)
        where = _Where(filename, joint)
        if name in joints:
            raise URDFError(f"{where}: duplicate joint name (first at {_line(filename, joints[name])})")
        joints[name] = joint
        parts = parts_of[name] = _parts(joint)
        jtype = joint.get("type")
        if jtype not in JOINT_TYPES:
            shown = "no type" if jtype is None else f"type '{show(jtype)}'"
            raise URDFError(f"{where}: {shown}; expected one of {', '.join(JOINT_TYPES)}")
        for role in ("parent", "child"):
            elt = parts.get(role)
            if elt is None or not elt.get("link"):
                raise URDFError(f'{where}: no <{role} link="..."/>')
            if elt.get("link") not in links:
                raise URDFError(f'{where}: <{role} link="{show(elt.get("link"))}">: no such link')
        if parts["parent"].get("link") == parts["child"].get("link"):
            raise URDFError(f"{where}: parent and child are the same link")
        _check_joint_numbers(filename, joint, parts, jtype, read)
    return joints, parts_of


def _check_joint_numbers(filename: str, joint, parts: dict, jtype: str, read: bool = True) -> None:
    """Every number yourdfpy reads from a joint (it would raise a bare ValueError on garbage).

    ``parts``: the joint's children by tag (``_parts``). ``read``: parse and check each number
    (to say which is bad); else they are known sound (``_numbers_sound``) and only what is not
    a number's own soundness is checked here.
    """
    where = _Where(filename, joint)
    origin = parts.get("origin") if read else None
    if origin is not None:
        numbers(filename, joint, origin, "xyz", 3, "0 0 0", limit=MAX_GEOMETRY)
        numbers(filename, joint, origin, "rpy", 3, "0 0 0", limit=MAX_GEOMETRY)
    axis = parts.get("axis")
    if axis is not None:
        if read:
            xyz = numbers(filename, joint, axis, "xyz", 3, "1 0 0", limit=MAX_GEOMETRY)
        else:
            xyz = list(map(float, axis.get("xyz", "1 0 0").split()))
        moving = jtype in ("revolute", "continuous", "prismatic", "planar")
        if moving and math.fsum(v * v for v in xyz) == 0.0:
            raise URDFError(f'{where}: <axis xyz="{show(axis.get("xyz"))}">: zero vector')
    if read:
        for tag, attrs in _OPTIONAL_NUMBERS.items():
            elt = parts.get(tag)
            if elt is None:
                continue
            for attr in attrs:
                if elt.get(attr) is not None:
                    numbers(filename, joint, elt, attr, 1, limit=_OPTIONAL_LIMITS.get(tag))
    mimic = parts.get("mimic")
    if mimic is not None and not mimic.get("joint"):
        raise URDFError(f"{where}: <mimic> has no 'joint' attribute")


def _check_mimic(filename: str, joints: dict, parts: dict) -> dict:
    """A mimic joint follows itself or round a cycle: refused. One that follows a joint that does
    not exist is a chain-only defect: returned, joint name -> the error."""
    follows, missing = {}, {}
    for name, joint in joints.items():
        mimic = parts[name].get("mimic")
        if mimic is None:
            continue
        target = mimic.get("joint")
        if target not in joints:
            missing[name] = f'{_where(filename, joint)}: <mimic joint="{show(target)}">: no such joint'
            continue
        if target == name:
            raise URDFError(f'{_where(filename, joint)}: <mimic joint="{show(target)}">: mimics itself')
        follows[name] = target
    cycle = _first_cycle(follows)
    if cycle is not None:
        shown = " -> ".join(f"'{show(j)}'" for j in [*cycle, cycle[0]])
        raise URDFError(f"{_where(filename, joints[cycle[0]])}: mimic joints form a cycle: {shown}")
    return missing


def _first_cycle(next_of: dict) -> list | None:
    """The first cycle met following ``next_of`` from each key in turn (a list starting where
    it closes), or None. Linear: every key is walked once, then known to end outside a cycle."""
    settled: set = set()
    for start in next_of:
        path: list = []
        on_path: set = set()
        key = start
        while key in next_of and key not in settled:
            if key in on_path:
                return path[path.index(key) :]
            path.append(key)
            on_path.add(key)
            key = next_of[key]
        settled.update(path)
    return None


def _check_tree(filename: str, root, links: dict, joints: dict, parts: dict) -> None:
    parent_of: dict[str, object] = {}
    up_of: dict[str, str] = {}  # child link -> parent link
    for name, joint in joints.items():
        child = parts[name]["child"].get("link")
        if child in parent_of:
            first = parent_of[child]
            raise URDFError(
                f"{_where(filename, joint)}: link '{show(child)}' already has a parent "
                f"(joint '{show(first.get('name'))}', {_line(filename, first)}); a URDF is a tree"
            )
        parent_of[child] = joint
        up_of[child] = parts[name]["parent"].get("link")
    # In the links' order, as the file lists them: the loop is named where a walk from the
    # first link meets it.
    up = {link: up_of[link] for link in links if link in up_of}
    loop = _first_cycle(up)
    if loop is not None:  # (with every link having a parent there is always one: no root case)
        link = loop[0]
        raise URDFError(
            f"{_where(filename, parent_of[link])}: the joints form a loop through link '{show(link)}'"
        )
    roots = [name for name in links if name not in parent_of]
    if len(roots) > 1:
        shown = ", ".join(f"'{show(r)}'" for r in roots[:6]) + (" ..." if len(roots) > 6 else "")
        raise URDFError(
            f"{filename}: {len(roots)} root links ({shown}): the links are not connected into one tree"
        )
