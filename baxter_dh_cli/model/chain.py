"""The serial chain between two links: the only module that knows yourdfpy's types.

Joint types are normalised once, here: continuous -> revolute (without limits); fixed
joints fold into the neighbouring transforms; floating and planar joints are refused.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass

import numpy as np

from baxter_dh_cli.errors import ChainError, MimicOffChainError, URDFError
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.source import urdfcheck

MOVING = ("revolute", "continuous", "prismatic")
# The largest multiplier or offset a mimic row may have, composed along mimic joints: real ones
# are about 1; beyond this the row's value overflows the sampled motions and the dynamics.
MAX_COUPLING = 1e6


@dataclass(frozen=True, slots=True)
class Mimic:
    """q = multiplier * q[joint] + offset (URDF <mimic>; multiplier 1 and offset 0 by default)."""

    joint: str
    multiplier: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, slots=True)
class Joint:
    """One moving joint of a chain."""

    name: str
    type: str  # "revolute" | "prismatic"
    urdf_type: str  # "revolute" | "continuous" | "prismatic"
    origin: np.ndarray  # 4x4: previous moving joint's child link (or the base) -> this joint
    axis: np.ndarray  # unit vector in this joint's frame
    qlim: tuple[float, float] | None
    parent: str
    child: str
    mimic: Mimic | None = None


@dataclass(frozen=True, slots=True)
class Chain:
    """base link -> tip link: moving joints with the fixed transforms folded in.

    Mimic joints are dependent: a mimic joint's value is ``multiplier * q[master] + offset``,
    the master a joint of the chain (``extract`` refuses a row whose master is off the chain: it
    would stand still while the robot's own joint moves it). ``warnings``: the chain's joints
    whose limits are read as unlimited (``_qlim``), then defects of the description off the
    chain, which do not touch it (``urdfcheck.defects``): said even with -q.
    """

    robot: str
    base_link: str
    tip_link: str
    joints: tuple[Joint, ...]
    tail: np.ndarray  # 4x4: last moving joint's child link -> tip link
    links: tuple[str, ...]  # every link on the path, base first
    fixed_joints: tuple[str, ...]
    warnings: tuple[str, ...] = ()
    # The links rigidly attached to the base link (itself first) and to the last moving joint's
    # child (itself first): (link, fixed joints away, 4x4 from the base link / that child). The
    # solver looks for frame 0 among the first and for frame n among the second, so the table
    # does not depend on which of them is the tip (only the tool does).
    base_frames: tuple[tuple[str, int, np.ndarray], ...] = ()
    tip_frames: tuple[tuple[str, int, np.ndarray], ...] = ()

    @property
    def variables(self) -> tuple[str, ...]:
        """Names of the independent joints (no <mimic>): the model's variables, in chain order."""
        return tuple(j.name for j in self.joints if j.mimic is None)

    def expand_rates(self, rates) -> np.ndarray:
        """Velocities or accelerations of every chain joint from the independent ones: a mimic
        row moves at its multiplier times its master's rate (the offsets drop out)."""
        rates = np.asarray(rates, dtype=float)
        return self.expand(rates) - self.expand(np.zeros_like(rates))

    def master(self, joint: Joint) -> Joint | None:
        """The chain joint a mimic joint follows, or None (independent, or master outside the chain)."""
        return None if joint.mimic is None else self._by_name().get(joint.mimic.joint)

    def _by_name(self) -> dict[str, Joint]:
        return {j.name: j for j in self.joints}

    def expand(self, q) -> np.ndarray:
        """Values of every chain joint from the independent ones, (..., n_vars) -> (..., n)."""
        q = np.asarray(q, dtype=float)
        names = self.variables
        if q.ndim == 0 or q.shape[-1] != len(names):
            got = "a scalar" if q.ndim == 0 else f"{q.shape[-1]} values"
            raise ChainError(
                f"chain '{self.base_link}' -> '{self.tip_link}' has {len(names)} independent joint(s) "
                f"({', '.join(names) or 'none'}); got {got}"
            )
        by_name = self._by_name()
        values = dict(zip(names, np.moveaxis(q, -1, 0), strict=True))
        zero = np.zeros(q.shape[:-1])

        def value(joint: Joint, path: tuple[str, ...]) -> np.ndarray:
            if joint.name in values:
                return values[joint.name]
            if joint.name in path:
                raise _cycle(list(path), joint.name)
            mimic = joint.mimic
            assert mimic is not None  # independent joints are all in values
            master = by_name.get(mimic.joint)
            base = zero if master is None else value(master, (*path, joint.name))
            v = mimic.multiplier * base + mimic.offset
            values[joint.name] = v
            return v

        if not self.joints:
            return q
        return np.stack([value(j, ()) for j in self.joints], axis=-1)


@dataclass(frozen=True, slots=True)
class Candidate:
    """A root -> leaf path with its moving joints (for listing and default selection)."""

    base_link: str
    tip_link: str
    moving: tuple[str, ...]


class Tree:
    """Parent/child maps of a yourdfpy robot."""

    def __init__(self, urdf):
        self.robot = urdf.robot
        self.name = self.robot.name
        self.links = [link.name for link in self.robot.links]
        self.joint_of = {j.child: j for j in self.robot.joints}  # child link -> joint
        self.children: dict[str, list] = {name: [] for name in self.links}
        for j in self.robot.joints:
            self.children[j.parent].append(j)
        self.joints = {j.name: j for j in self.robot.joints}
        roots = [name for name in self.links if name not in self.joint_of]
        self.root = roots[0]

    def path(self, base: str, tip: str) -> list:
        """Joints from base to tip, in order; ChainError if base is not above tip."""
        self.require(base)
        self.require(tip)
        joints = []
        link = tip
        while link != base:
            joint = self.joint_of.get(link)
            if joint is None:
                raise ChainError(
                    f"link '{base}' is not an ancestor of link '{tip}': no chain from '{base}' to '{tip}'"
                )
            joints.append(joint)
            link = joint.parent
        return joints[::-1]

    def route(self, base: str, tip: str) -> tuple[list, list]:
        """(up, down): the fixed joints from ``base`` up to the link above ``tip`` where the two
        paths meet (innermost first), then the joints from there down to ``tip``.

        A base beside the chain (UR's ``base`` off ``base_link``) is joined to it by ``up``;
        ChainError if a moving joint lies on the way up (the chain would run it backwards).
        """
        self.require(base)
        self.require(tip)
        above = _links_above(self, tip)
        up = []
        link = base
        while link not in above:  # the root is above every link: this ends
            joint = self.joint_of[link]
            if joint.type != "fixed":
                raise ChainError(
                    f"link '{base}' is not above link '{tip}': the way from it runs up through the moving "
                    f"joint '{joint.name}'; choose a base above the chain or fixed to it"
                )
            up.append(joint)
            link = joint.parent
        return up, self.path(link, tip)

    def require(self, link: str) -> None:
        if link not in self.children:
            close = difflib.get_close_matches(link, self.links, n=3)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise ChainError(f"robot '{self.name}' has no link '{link}'{hint}")

    def leaves(self) -> list[str]:
        return [name for name in self.links if not self.children[name]]

    def candidates(self) -> list[Candidate]:
        """Maximal moving chains, root -> leaf: no moving sequence a prefix of another's."""
        paths = []
        for leaf in self.leaves():
            joints = self.path(self.root, leaf)
            moving = tuple(j.name for j in joints if j.type in MOVING)
            if moving:
                paths.append((leaf, moving, len(joints)))
        maximal: dict[tuple[str, ...], tuple[str, int]] = {}
        for leaf, moving, length in paths:
            if any(other[: len(moving)] == moving and other != moving for _, other, _ in paths):
                continue
            # Leaves sharing one moving sequence differ only in the tool: keep the deepest.
            if moving not in maximal or length > maximal[moving][1]:
                maximal[moving] = (leaf, length)
        return [Candidate(self.root, leaf, moving) for moving, (leaf, _) in maximal.items()]


def urdf_origin(element) -> np.ndarray:
    """A yourdfpy joint's (or inertial's) origin as a 4x4 array; identity where it has none."""
    return np.eye(4) if element.origin is None else np.array(element.origin, dtype=float)


def _qlim(joint, notices: dict[str, str] | None = None) -> tuple[tuple[float, float] | None, str | None]:
    """(lower, upper) of a revolute or prismatic joint's <limit>, None for a continuous joint or
    one without <limit>; and the notice if the limit is read as unlimited.

    As the URDF specification says, an absent lower or upper is 0 (a <limit> with neither locks
    the joint at 0). A limit that bounds nothing, lower > upper (Bullet's "no limit") or a bound
    of ``urdfcheck.UNLIMITED`` or more (Gazebo's ±1e16), is no limit: None, as a continuous
    joint's, with a notice naming the joint (``notices``: urdfcheck's, with file and line).
    """
    if joint.type == "continuous" or joint.limit is None:
        return None, None
    lower, upper = joint.limit.lower, joint.limit.upper
    lower = 0.0 if lower is None else float(lower)
    upper = 0.0 if upper is None else float(upper)
    reason = urdfcheck.unlimited_reason(lower, upper)
    if reason is None:
        return (lower, upper), None
    notice = (notices or {}).get(joint.name)
    if notice is None:  # a URDF not read by load.parse: no file and line to name
        notice = f'joint \'{joint.name}\': <limit lower="{lower:g}" upper="{upper:g}">: {reason}'
    return None, notice


def mimic_of(tree: Tree, joint, in_chain: set[str]) -> Mimic | None:
    """A joint's <mimic>, followed through mimic joints outside the chain.

    A master outside the chain stands at 0, but if it is itself a mimic joint it follows its
    own master, which may be in the chain: the coefficients compose (as MoveIt does), so the
    row names a joint the chain has, or an independent joint outside it (value = offset).
    """
    if joint.mimic is None:
        return None
    multiplier = 1.0 if joint.mimic.multiplier is None else float(joint.mimic.multiplier)
    offset = 0.0 if joint.mimic.offset is None else float(joint.mimic.offset)
    path = [joint.name]
    master = joint.mimic.joint
    while master not in in_chain:
        outside = tree.joints.get(master)
        if outside is None or outside.mimic is None or outside.type not in MOVING:
            break
        if master in path:
            raise _cycle(path, master)
        path.append(master)
        m = 1.0 if outside.mimic.multiplier is None else float(outside.mimic.multiplier)
        o = 0.0 if outside.mimic.offset is None else float(outside.mimic.offset)
        # q = multiplier * (m * q_next + o) + offset
        offset = multiplier * o + offset
        multiplier = multiplier * m
        master = outside.mimic.joint
    return Mimic(master, multiplier, offset)


def _cycle(path: list[str], again: str) -> ChainError:
    loop = " -> ".join(path[path.index(again) :] + [again])
    return ChainError(f"mimic joints form a cycle: {loop}; no joint of it is independent")


def extract(urdf, base: str | None = None, tip: str | None = None, ideal=None, frames: bool = True) -> Chain:
    """The chain from ``base`` (default: the root) to ``tip`` of a yourdfpy URDF.

    ``ideal``: an ``idealise.Rounding`` that makes rounded angles exact (and records them).
    ``frames``: False leaves out the links rigidly attached to the base and the tip (the
    solver's candidates for frames 0 and n), for a chain that is only verified against.
    """
    origin_of = urdf_origin if ideal is None else ideal.origin
    aside = urdf_origin if ideal is None else type(ideal)().origin
    tree = Tree(urdf)
    if tip is None:
        tip = default_tip(tree, base, urdf)
    elif tip not in tree.children:
        there = tips(tree)
        shown = ", ".join(there[:12]) + (f" and {len(there) - 12} more" if len(there) > 12 else "")
        close = difflib.get_close_matches(tip, tree.links, n=3)
        hint = f"did you mean {', '.join(repr(c) for c in close)}? " if close else ""
        raise ChainError(
            f"robot '{tree.name}' has no link '{tip}'; {hint}tips: {shown or 'none'} "
            f"(baxter-dh chains lists the chains)"
        )
    base = tree.root if base is None else base
    up, joints = tree.route(base, tip)
    in_chain = {j.name for j in joints if j.type in MOVING}
    defects = urdfcheck.defects(urdf)
    unlimited = urdfcheck.unlimited(urdf)
    notices: list[str] = []  # limits read as unlimited, on the chain
    for j in joints:  # a broken mimic on the chain: the first one met
        if j.name in in_chain and j.name in defects:
            raise URDFError(defects[j.name])
    moving: list[Joint] = []
    pending = np.eye(4)
    for j in up:  # a base beside the chain: the way up to where it meets the chain, inverted
        pending = pending @ tf.inverse(origin_of(j))
    fixed: list[str] = [j.name for j in up]
    for j in joints:
        if j.type == "fixed":
            pending = pending @ origin_of(j)
            fixed.append(j.name)
            continue
        if j.type not in MOVING:
            raise ChainError(
                f"joint '{j.name}' is {j.type}: a DH row describes one revolute or prismatic "
                f"degree of freedom; start the chain below it with --base {j.child} (or choose "
                f"another with --base/--tip)"
            )
        axis = np.asarray(j.axis, dtype=float)  # yourdfpy gives 1 0 0 where <axis> is missing
        axis = axis / tf.norm(axis)
        if ideal is not None:
            axis = ideal.axis(j, axis)
        mimic = mimic_of(tree, j, in_chain)
        qlim, notice = _qlim(j, unlimited)
        if notice is not None:
            notices.append(notice)
        moving.append(
            Joint(
                name=j.name,
                type="prismatic" if j.type == "prismatic" else "revolute",
                urdf_type=j.type,
                origin=tf.frozen(pending @ origin_of(j)),
                axis=tf.frozen(axis),
                qlim=qlim,
                parent=j.parent,
                child=j.child,
                mimic=mimic,
            )
        )
        pending = np.eye(4)
    if not moving:
        raise ChainError(f"the chain '{base}' -> '{tip}' has no moving joints: there is nothing to convert")
    links = (base,) + tuple(j.parent for j in up) + tuple(j.child for j in joints)
    warnings = tuple(notices) + tuple(
        f"{msg} (off the chain: ignored)" for j, msg in defects.items() if j not in in_chain
    )
    the_chain = Chain(
        tree.name,
        base,
        tip,
        tuple(moving),
        tf.frozen(pending),
        links,
        tuple(fixed),
        warnings,
        # off the chain, rounded angles are made exact too but not recorded: not on the chain
        rigid_frames(tree, base, aside, up=True) if frames else (),
        rigid_frames(tree, moving[-1].child, aside, up=False) if frames else (),
    )
    # A loop of mimic joints within the chain: the one check is expand's (ChainError). A parsed
    # description never has one (urdfcheck refuses it); a yourdfpy URDF from elsewhere might.
    the_chain.expand(np.zeros(len(the_chain.variables)))
    _check_mimic_rows(tree, moving, base, tip, defects)
    return the_chain


def rigid_frames(tree: Tree, link: str, origin_of=urdf_origin, up: bool = True):
    """(name, fixed joints away, 4x4 from ``link``) of every link joined to ``link`` by fixed
    joints only, ``link`` first, then by distance and name; ``up``: through its parents too."""
    found = {link: (0, np.eye(4))}
    todo = [link]
    while todo:
        here = todo.pop(0)
        depth, pose = found[here]
        steps = [(j.child, pose @ origin_of(j)) for j in tree.children[here] if j.type == "fixed"]
        joint = tree.joint_of.get(here)
        if up and joint is not None and joint.type == "fixed":
            steps.append((joint.parent, pose @ tf.inverse(origin_of(joint))))
        for name, there in steps:
            if name not in found:
                found[name] = (depth + 1, there)
                todo.append(name)
    ordered = sorted(found.items(), key=lambda item: (item[1][0], item[0] != link, item[0]))
    return tuple((name, depth, tf.frozen(pose)) for name, (depth, pose) in ordered)


def _check_mimic_rows(tree: Tree, moving: list[Joint], base: str, tip: str, defects: dict) -> None:
    """Every mimic row follows a joint of the chain, with a coupling that cannot overflow.

    A master off the chain would stand still while it moves the real robot's joint (a gripper
    finger that follows the other finger): the row would have no free variable. The coupling is
    the product of multipliers (and the offsets carried) along mimic-of-mimic joints.
    """
    by_name = {j.name: j for j in moving}
    for joint in moving:
        if joint.mimic is None:
            continue
        master = joint.mimic.joint
        if master not in by_name:
            for name, message in defects.items():  # followed off the chain to a joint that does not exist
                outside = tree.joints.get(name)
                if outside is not None and outside.mimic is not None and outside.mimic.joint == master:
                    raise URDFError(message)
            kind = tree.joints[master].type if master in tree.joints else "moving"
            still = "does not move" if kind not in MOVING else f"would stand still while '{master}' moves it"
            raise MimicOffChainError(
                f"joint '{joint.name}' mimics '{master}', which is not on the chain '{base}' -> '{tip}': "
                f"the row has no free variable and {still}; choose a chain through "
                f"'{master}' (--base/--tip), or end it before '{joint.name}'"
            )
        multiplier, offset, path, row = 1.0, 0.0, [joint.name], joint
        while row.mimic is not None:
            multiplier, offset = multiplier * row.mimic.multiplier, multiplier * row.mimic.offset + offset
            row = by_name[row.mimic.joint]
            path.append(row.name)
            if not (abs(multiplier) <= MAX_COUPLING and abs(offset) <= MAX_COUPLING):
                raise ChainError(
                    f"joint '{joint.name}' follows '{row.name}' with multiplier {multiplier:g} and offset "
                    f"{offset:g} (<mimic> along {' -> '.join(path)}): more than {MAX_COUPLING:g}, "
                    f"the row's value would overflow"
                )


def moving_below(tree: Tree) -> dict[str, bool]:
    """link -> whether a moving joint lies anywhere below it."""
    below: dict[str, bool] = {}
    order = [tree.root]
    for link in order:  # breadth first from the root; children after their parent
        order.extend(j.child for j in tree.children[link])
    for link in reversed(order):
        below[link] = any(j.type in MOVING or below[j.child] for j in tree.children[link])
    return below


def arms(tree: Tree) -> list[Candidate]:
    """root -> each branch point (two or more child sub-chains with moving joints) that has
    moving joints above it: where an arm ends and its hand's fingers begin."""
    below = moving_below(tree)
    found = []
    for link in tree.links:
        branches = [j for j in tree.children[link] if j.type in MOVING or below.get(j.child, False)]
        if len(branches) < 2 or link == tree.root:
            continue
        moving = tuple(j.name for j in tree.path(tree.root, link) if j.type in MOVING)
        if moving:
            found.append(Candidate(tree.root, link, moving))
    return found


def default_tip(tree: Tree, base: str | None, urdf=None) -> str:
    """The tip when none is given: the one arm, or the one maximal moving chain (below ``base``).

    An arm (where the tree branches into fingers) stands for the chains through its fingers.
    Where there are several, those that would be refused (a finger that mimics the other
    finger, a floating joint) drop out (``urdf`` given); if one is left, it is the default.
    Otherwise the error lists them, arms first.
    """
    found, hands = tree.candidates(), arms(tree)
    if base is not None:
        tree.require(base)
        found = [c for c in found if _joins(tree, base, c.tip_link)]
        hands = [c for c in hands if _joins(tree, base, c.tip_link)]
    if not found:
        raise ChainError(f"robot '{tree.name}' has no chain with moving joints: there is nothing to convert")
    ends = {c.tip_link for c in hands}
    primary = hands + [c for c in found if not (_links_above(tree, c.tip_link) & ends)]
    if len(primary) == 1:
        return primary[0].tip_link
    listed = hands + found
    if urdf is not None:
        ok = [c for c in listed if _accepted(urdf, base, c.tip_link)]
        usable = [c for c in primary if c in ok]
        if len(usable) == 1:
            return usable[0].tip_link
        listed = ok or listed
    shown = [
        f"{c.base_link if base is None else base} -> {c.tip_link} ({'arm, ' if c in hands else ''}"
        f"{len(c.moving)} joints)"
        for c in listed[:8]
    ]
    more = f"; and {len(listed) - 8} more" if len(listed) > 8 else ""
    raise ChainError(
        f"robot '{tree.name}' has {len(listed)} candidate chains, choose one with --tip "
        f"(and --base) or --chain: {'; '.join(shown)}{more} (baxter-dh chains lists them)"
    )


def _accepted(urdf, base: str | None, tip: str) -> bool:
    """Whether the chain base -> tip would be converted (not refused for what is on it)."""
    try:
        extract(urdf, base, tip)
    except (ChainError, URDFError):
        return False
    return True


def _joins(tree: Tree, base: str, tip: str) -> bool:
    """Whether ``base`` is above ``tip`` or joined by fixed joints to a link above it."""
    above = _links_above(tree, tip)
    link = base
    while link not in above:
        joint = tree.joint_of.get(link)
        if joint is None or joint.type != "fixed":
            return False
        link = joint.parent
    return True


def tips(tree: Tree) -> list[str]:
    """The links a chain may end at, as ``chains`` shows them: arms' and leaf chains' ends and the
    links rigidly attached to their last moving links."""
    found: list[str] = []
    for c in arms(tree) + tree.candidates():
        last = tree.joints[c.moving[-1]].child
        for name in [c.tip_link, *(name for name, _, _ in rigid_frames(tree, last, up=False))]:
            if name not in found:
                found.append(name)
    return found


def _links_above(tree: Tree, link: str) -> set[str]:
    above = {link}
    while link in tree.joint_of:
        link = tree.joint_of[link].parent
        above.add(link)
    return above
