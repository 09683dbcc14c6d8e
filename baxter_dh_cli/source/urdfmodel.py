"""A checked URDF tree -> yourdfpy's ``Robot``, read as yourdfpy's own parser reads it.

yourdfpy's ``URDF._parse_robot`` composes each <origin> with trimesh (``compose_matrix``: two
4x4 products and three identities per origin, ~40% of its time), and reads visuals, collisions
and materials, which the kinematics never looks at. Here the same dataclasses are filled from
the tree ``urdfcheck.checked`` returns (every number in it is known to parse), with yourdfpy's
defaults, and every <origin> of the description is computed at once, in the arithmetic of
trimesh's ``euler_matrix(r, p, y, "sxyz")``: each matrix is bitwise the one yourdfpy makes
(tests/test_urdfmodel.py compares the two on every fixture and on generated descriptions).
Links carry no visuals or collisions and the robot no materials, as yourdfpy was given them
before (the tree stripped to links' inertials and joints).
"""

from __future__ import annotations

import numpy as np
from yourdfpy import (
    Calibration,
    Dynamics,
    Inertial,
    Joint,
    Limit,
    Link,
    Mimic,
    Robot,
    SafetyController,
)

_AXIS = "1 0 0"  # yourdfpy's, where no axis (or no xyz) is written


def _number(raw: str | None) -> float | None:
    """yourdfpy's ``_str2float``: a float, None for an attribute not written."""
    return None if raw is None else float(raw)


def _firsts(elt) -> dict:
    """Tag -> the first child with that tag (what ``elt.find(tag)`` returns), in one pass."""
    return {child.tag: child for child in reversed(elt)}


def robot(root) -> Robot:
    """The ``yourdfpy.Robot`` of a tree ``urdfcheck.checked`` accepted (its links and joints,
    in the file's order), equal field by field to ``yourdfpy.URDF._parse_robot``'s."""
    origins: list = []  # (object, xyz text, rpy text): every <origin>, composed at the end
    inertias: list = []  # (Inertial, the 9 attribute texts of its 3x3, row by row)
    axes: list = []  # (Joint, axis text)
    links, joints = [], []
    for elt in root:  # (``findall`` and ``find`` go through ElementPath: several times slower)
        if elt.tag == "link":
            links.append(_link(elt, origins, inertias))
        elif elt.tag == "joint":
            joints.append(_joint(elt, origins, axes))
    matrices = _compose([x for _, x, _ in origins], [r for _, _, r in origins])
    for (owner, _, _), matrix in zip(origins, matrices, strict=True):
        owner.origin = matrix
    if axes:
        values = _triples([text for _, text in axes])
        for (joint, _), axis in zip(axes, values, strict=True):
            joint.axis = axis
    if inertias:
        # yourdfpy casts the texts with np.array(..., dtype=np.float64), which reads a str as
        # Python's float does ("1_0" is 10.0 there too).
        values = _floats([word for _, words in inertias for word in words]).reshape(-1, 3, 3)
        for (inertial, _), inertia in zip(inertias, values, strict=True):
            inertial.inertia = inertia
    return Robot(name=root.get("name"), links=links, joints=joints)


def _link(elt, origins: list, inertias: list) -> Link:
    link = Link(name=elt.get("name"))
    for part in elt:
        if part.tag == "inertial":
            link.inertial = _inertial(part, origins, inertias)
            break
    return link


def _inertial(elt, origins: list, inertias: list) -> Inertial:
    inertial = Inertial()
    parts = _firsts(elt)
    origin = parts.get("origin")
    if origin is not None:
        origins.append((inertial, origin.get("xyz", "0 0 0"), origin.get("rpy", "0 0 0")))
    inertia = parts.get("inertia")
    if inertia is not None:
        get = inertia.get  # (yourdfpy's defaults: 1.0 on the diagonal, 0.0 off it)
        ixx, ixy, ixz = get("ixx", "1.0"), get("ixy", "0.0"), get("ixz", "0.0")
        iyy, iyz, izz = get("iyy", "1.0"), get("iyz", "0.0"), get("izz", "1.0")
        inertias.append((inertial, (ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz)))
    mass = parts.get("mass")
    if mass is not None:
        inertial.mass = float(mass.get("value", 0.0))
    return inertial


def _joint(elt, origins: list, axes: list) -> Joint:
    parts = _firsts(elt)
    joint = Joint(
        name=elt.get("name"),
        type=elt.get("type"),
        parent=parts["parent"].get("link"),
        child=parts["child"].get("link"),
    )
    origin = parts.get("origin")
    if origin is not None:
        origins.append((joint, origin.get("xyz", "0 0 0"), origin.get("rpy", "0 0 0")))
    axis = parts.get("axis")
    axes.append((joint, _AXIS if axis is None else axis.get("xyz", _AXIS)))
    limit = parts.get("limit")
    if limit is not None:
        joint.limit = Limit(
            effort=_number(limit.get("effort")),
            velocity=_number(limit.get("velocity")),
            lower=_number(limit.get("lower")),
            upper=_number(limit.get("upper")),
        )
    dynamics = parts.get("dynamics")
    if dynamics is not None:  # yourdfpy keeps these two as the text written (unchecked)
        joint.dynamics = Dynamics(damping=dynamics.get("damping"), friction=dynamics.get("friction"))
    mimic = parts.get("mimic")
    if mimic is not None:
        joint.mimic = Mimic(
            joint=mimic.get("joint"),
            multiplier=float(mimic.get("multiplier", 1.0)),
            offset=float(mimic.get("offset", 0.0)),
        )
    calibration = parts.get("calibration")
    if calibration is not None:
        joint.calibration = Calibration(
            rising=_number(calibration.get("rising")), falling=_number(calibration.get("falling"))
        )
    safety = parts.get("safety_controller")
    if safety is not None:
        joint.safety_controller = SafetyController(
            soft_lower_limit=_number(safety.get("soft_lower_limit")),
            soft_upper_limit=_number(safety.get("soft_upper_limit")),
            k_position=_number(safety.get("k_position")),
            k_velocity=_number(safety.get("k_velocity")),
        )
    return joint


def _floats(words: list[str]) -> np.ndarray:
    """``float`` of each word, as an array (each distinct word parsed once: most are "0")."""
    value = {word: float(word) for word in set(words)}
    return np.array(list(map(value.__getitem__, words)), dtype=np.float64)


def _triples(texts: list[str]) -> np.ndarray:
    """(n, 3) floats of n texts of 3 numbers each (as the check made sure), parsed as yourdfpy
    parses each: ``float`` of every word."""
    return _floats(" ".join(texts).split()).reshape(len(texts), 3)


def _compose(xyz_texts: list[str], rpy_texts: list[str]) -> list[np.ndarray]:
    """The 4x4 of each <origin>'s xyz and rpy texts, as trimesh's ``compose_matrix(translate=xyz,
    angles=rpy)``, bitwise: the rotation is ``euler_matrix(r, p, y, "sxyz")``'s, term by term
    (numpy's sin and cos, then one product or sum per IEEE operation, as there), and the
    translation is copied in. trimesh then multiplies identity x translation x rotation: the
    products add exact zeros to each entry, which leaves every number as it is and turns a
    -0.0 into +0.0; the final division by M[3, 3] = 1 changes nothing."""
    n = len(xyz_texts)
    if n == 0:
        return []
    rpy = _triples(rpy_texts)
    si, sj, sk = np.sin(rpy).T
    ci, cj, ck = np.cos(rpy).T
    cc, cs = ci * ck, ci * sk
    sc, ss = si * ck, si * sk
    m = np.zeros((n, 4, 4))
    m[:, 0, 0] = cj * ck
    m[:, 0, 1] = sj * sc - cs
    m[:, 0, 2] = sj * cc + ss
    m[:, 1, 0] = cj * sk
    m[:, 1, 1] = sj * ss + cc
    m[:, 1, 2] = sj * cs - sc
    m[:, 2, 0] = -sj
    m[:, 2, 1] = cj * si
    m[:, 2, 2] = cj * ci
    m[:, :3, 3] = _triples(xyz_texts)
    m[:, 3, 3] = 1.0
    m += 0.0  # -0.0 + 0.0 is +0.0; every other value is unchanged
    return list(m)
