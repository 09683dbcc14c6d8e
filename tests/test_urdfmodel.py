"""urdfmodel builds the Robot yourdfpy's own parser builds, bitwise, from the checked tree.

The oracle is ``yourdfpy.URDF._parse_robot`` on the same text's checked tree, stripped as
``load.parse`` stripped it before (links' inertials and joints only): every fixture, the
upstream Baxter descriptions (expanded with the tool's loader) and generated descriptions
with every optional element and attribute present or not. Field by field, in order: names,
types, links; numbers as the same Python type and bits; arrays the same dtype, shape and bytes
(so a -0.0 where yourdfpy has +0.0 is a difference).
"""

from __future__ import annotations

import dataclasses
import math
import struct
from xml.sax.saxutils import quoteattr

import numpy as np
import pytest
import yourdfpy
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from paths import FIXTURES, SHARED

from baxter_dh_cli.errors import ConversionError, URDFError
from baxter_dh_cli.source import load, urdfcheck, urdfmodel

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _kinematic_part(root):
    """The tree as ``load.parse`` gave it to yourdfpy before urdfmodel: links (name,
    inertial) and joints only (yourdfpy fails with bare Python errors on geometry it does not
    know, and visuals, collisions and materials play no part in the kinematics)."""
    for child in list(root):
        if child.tag == "link":
            for part in list(child):
                if part.tag != "inertial":
                    child.remove(part)
        elif child.tag != "joint":
            root.remove(child)
    return root


def yourdfpys(text: str):
    return yourdfpy.URDF._parse_robot(xml_element=_kinematic_part(urdfcheck.check(text, "t.urdf")))


def ours(text: str):
    return urdfmodel.robot(urdfcheck.check(text, "t.urdf"))


def differences(a, b, path: str = "robot") -> list[str]:
    """Where ``a`` and ``b`` differ: type, then dataclass fields, list items, array bytes,
    float bits (an empty list: the same)."""
    if type(a) is not type(b):
        return [f"{path}: {type(a).__name__} vs {type(b).__name__}"]
    if isinstance(a, np.ndarray):
        same = a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()
        return [] if same else [f"{path}: {a!r} vs {b!r}"]
    if isinstance(a, float):
        return [] if struct.pack("<d", a) == struct.pack("<d", b) else [f"{path}: {a!r} vs {b!r}"]
    if dataclasses.is_dataclass(a):
        found = []
        for f in dataclasses.fields(a):
            found += differences(getattr(a, f.name), getattr(b, f.name), f"{path}.{f.name}")
        return found
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} items vs {len(b)}"]
        pairs = enumerate(zip(a, b, strict=True))
        return [d for i, (x, y) in pairs for d in differences(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} vs {b!r}"]


def assert_same(text: str) -> None:
    # (Not yourdfpy's own ``==``: tolerant, and a TypeError on an <inertial> without <mass>.)
    assert differences(ours(text), yourdfpys(text)) == []


# -- every fixture the check accepts; the others fail in load.parse with the check's error


def _fixture_texts():
    for path in sorted(FIXTURES.rglob("*.urdf")) + sorted(FIXTURES.rglob("*.urdf.xacro")):
        yield pytest.param(path, id=str(path.relative_to(FIXTURES)))


@pytest.mark.parametrize("path", _fixture_texts())
def test_every_fixture_is_read_as_yourdfpy_reads_it(path):
    try:
        text = load.load(path).urdf
    except ConversionError as e:  # an unsafe or unreadable file: refused before any parse
        assert path.parent.name == "broken", e
        return
    try:
        urdfcheck.check(text, str(path))
    except URDFError as e:
        with pytest.raises(URDFError) as raised:
            load.parse(text, str(path))
        assert str(raised.value) == str(e)
        return
    assert_same(text)
    assert differences(load.parse(text, str(path)).robot, yourdfpys(text)) == []


def test_the_bundled_baxter_is_read_as_yourdfpy_reads_it():
    text = load.load().urdf
    robot = ours(text)
    assert (len(robot.links), len(robot.joints)) == (57, 56)
    assert_same(text)


# -- the upstream descriptions (reference data beside the repo, when present)

UPSTREAM_FILES = [
    ("baxter_common", "baxter_description/urdf/baxter.urdf", {}),
    ("baxter_common", "baxter_description/urdf/baxter.urdf.xacro", {}),
    ("baxter_common_kinetic-devel", "baxter_description/urdf/baxter.urdf.xacro", {}),
    (
        "baxter_common_kinetic-devel",
        "baxter_description/urdf/baxter.urdf.xacro",
        {"left_electric_gripper": "false", "right_electric_gripper": "false"},
    ),
    ("baxter_common_kinetic-devel", "baxter_description/urdf/baxter_base/baxter_base.urdf.xacro", {}),
]


@pytest.mark.parametrize(("tree", "name", "args"), UPSTREAM_FILES, ids=lambda v: str(v) if v else "-")
def test_the_upstream_descriptions_are_read_as_yourdfpy_reads_them(tree, name, args):
    root = SHARED / tree
    path = root / name
    if not path.is_file():
        pytest.skip(f"upstream Baxter description not found at {path}: shared/ is not beside the repo")
    text = load.load(path, args, package_paths=[str(root)]).urdf
    assert_same(text)


def test_a_description_with_visuals_materials_and_transmissions_gets_none_of_them():
    """yourdfpy's parser reads root materials, visuals and collisions (not transmissions or
    gazebo blocks); the kinematics reads none of them, and urdfmodel builds none, as yourdfpy
    was given none before. Geometry yourdfpy does not know is no error."""
    text = """<robot name="r">
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
      <link name="a"><visual><geometry><capsule radius="1" length="2"/></geometry>
        <material name="grey"/></visual><collision><geometry><box size="1 1 1"/></geometry></collision>
        <inertial><mass value="1"/></inertial></link>
      <link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <transmission name="t"><type>x</type><joint name="j"/></transmission>
      <gazebo reference="a"><material>Gazebo/Grey</material></gazebo>
    </robot>"""
    robot = ours(text)
    assert robot.materials == [] and robot.transmission == [] and robot.gazebo == []
    assert robot.links[0].visuals == [] and robot.links[0].collisions == []
    assert_same(text)


# -- generated descriptions


_SPECIAL = (math.pi, -math.pi, math.pi / 2, -math.pi / 2, 1.5708, 3.14159, 1e-300, 5e-324)


def _number(lo: float, hi: float):
    """A number as a URDF may write it: repr, few digits, exponent, integer, signs, zeros."""
    value = st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False)
    return st.one_of(
        value.map(repr),
        value.map(lambda v: f"{v:.4g}"),
        value.map(lambda v: f"{v:e}"),
        st.integers(min_value=int(lo), max_value=int(hi)).map(str),
        st.sampled_from(["0", "-0", "0.0", "-0.0", "+1", "1.", ".5", "1e-3", "1_0", "1E2"]),
        st.sampled_from([v for v in _SPECIAL if lo <= v <= hi]).map(repr),
    )


SEP = st.sampled_from([" ", "  ", "\t", "\n ", " \t "])


def _triple(lo: float, hi: float):
    return st.tuples(_number(lo, hi), _number(lo, hi), _number(lo, hi), SEP, SEP, st.booleans()).map(
        lambda t: f" {t[0]}{t[3]}{t[1]}{t[4]}{t[2]} " if t[5] else f"{t[0]}{t[3]}{t[1]}{t[4]}{t[2]}"
    )


def _attrs(**options) -> st.SearchStrategy[str]:
    """Some of the named attributes, each with a value from its strategy."""
    names = sorted(options)
    return st.lists(st.sampled_from(names), unique=True).flatmap(
        lambda chosen: st.tuples(*(options[n] for n in chosen)).map(
            lambda values: "".join(f" {n}={quoteattr(v)}" for n, v in zip(chosen, values, strict=True))
        )
    )


GEOMETRY = 1e3
ORIGIN = _attrs(xyz=_triple(-GEOMETRY, GEOMETRY), rpy=_triple(-10.0, 10.0)).map(lambda a: f"<origin{a}/>")
INERTIAL = st.lists(
    st.one_of(
        ORIGIN,
        _attrs(value=_number(0.0, 1e3)).map(lambda a: f"<mass{a}/>"),
        _attrs(**{name: _number(-1e3, 1e3) for name in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}).map(
            lambda a: f"<inertia{a}/>"
        ),
    ),
    max_size=4,
).map(lambda parts: "<inertial>" + "".join(parts) + "</inertial>")
VISUAL = st.sampled_from(
    [
        "",
        '<visual><origin xyz="1 2 3"/><geometry><box size="1 1 1"/></geometry></visual>',
        '<collision><geometry><mesh filename="package://p/m.stl"/></geometry></collision>',
    ]
)
NAME = st.text(alphabet=st.characters(blacklist_categories=("Cc", "Cs", "Cn")), min_size=1, max_size=8)
SCALAR = _number(-1e3, 1e3)
LIMIT = _attrs(lower=_number(-10, 10), upper=_number(-10, 10), effort=SCALAR, velocity=SCALAR).map(
    lambda a: f"<limit{a}/>"
)
DYNAMICS = _attrs(damping=SCALAR | NAME, friction=SCALAR).map(lambda a: f"<dynamics{a}/>")
CALIBRATION = _attrs(rising=SCALAR, falling=SCALAR).map(lambda a: f"<calibration{a}/>")
SAFETY = _attrs(soft_lower_limit=SCALAR, soft_upper_limit=SCALAR, k_position=SCALAR, k_velocity=SCALAR).map(
    lambda a: f"<safety_controller{a}/>"
)
AXIS = st.one_of(
    st.just("<axis/>"),
    st.sampled_from(["0 0 1", "1 0 0", "0 -1 0", "0.7071 0.7071 0", "-0 0 1", "1e-3 0 1"]).map(
        lambda xyz: f'<axis xyz="{xyz}"/>'
    ),
)


@st.composite
def descriptions(draw) -> str:
    """A tree of links and joints, every optional part of each present or not, in any order."""
    n = draw(st.integers(min_value=1, max_value=7))
    links = [f"l{i}" for i in range(n)]
    parts = [f"<robot name={quoteattr(draw(NAME))}>"]
    if draw(st.booleans()):
        parts.append('<material name="m"><color rgba="1 0 0 1"/></material>')
    for name in links:
        inertials = draw(st.lists(INERTIAL, max_size=2))  # (a second one: yourdfpy reads the first)
        parts.append(f"<link name={quoteattr(name)}>{draw(VISUAL)}{''.join(inertials)}</link>")
    joints = []
    for i in range(1, n):
        jname = draw(NAME.filter(lambda s, taken=tuple(joints): s not in taken))
        jtype = draw(st.sampled_from(urdfcheck.JOINT_TYPES))
        body = [f'<parent link="l{draw(st.integers(0, i - 1))}"/>', f'<child link="l{i}"/>']
        for element in (ORIGIN, AXIS, LIMIT, DYNAMICS, CALIBRATION, SAFETY):
            if draw(st.booleans()):
                body.append(draw(element))
        if joints and draw(st.booleans()):  # an earlier joint (no cycle), or one that does not exist
            target = draw(st.sampled_from([*joints, "nowhere"]))
            body.append(
                f"<mimic joint={quoteattr(target)}"
                + draw(_attrs(multiplier=_number(-10, 10), offset=_number(-10, 10)))
                + "/>"
            )
        if draw(st.booleans()):  # a second one of an element, or one URDF does not define
            body.append(
                draw(st.one_of(ORIGIN, AXIS, LIMIT, DYNAMICS, CALIBRATION, SAFETY, st.just("<foo/>")))
            )
        order = draw(st.permutations(body))
        type_attr = f' type="{jtype}"'
        parts.append(f"<joint name={quoteattr(jname)}{type_attr}>{''.join(order)}</joint>")
        joints.append(jname)
    if draw(st.booleans()):
        parts.append('<transmission name="t"><joint name="x"/></transmission>')
    parts.append("</robot>")
    return "\n".join(parts)


@SETTINGS
@given(descriptions())
@example('<robot name="r"><link name="a"/></robot>')
@example(
    '<robot name="r"><link name="a"><inertial><origin/><mass/><inertia/></inertial></link>'
    '<link name="b"/><joint name="j" type="continuous"><parent link="a"/><child link="b"/>'
    '<origin xyz="-0 -0 -0" rpy="-0 -0 -0"/><axis/><limit/><dynamics/><calibration/>'
    "<safety_controller/></joint></robot>"
)
def test_a_generated_description_is_read_as_yourdfpy_reads_it(text):
    assert_same(text)


def test_origins_are_trimeshs_compose_matrix_bitwise():
    """Origins over the whole range the check lets through, angles far beyond 2 pi, zeros of
    both signs: the matrices are trimesh's own, byte for byte."""
    import trimesh.transformations as tra

    rng = np.random.default_rng(21)
    values = np.concatenate(
        [
            rng.uniform(-4, 4, 3000),
            rng.uniform(-urdfcheck.MAX_GEOMETRY, urdfcheck.MAX_GEOMETRY, 900),
            np.array([0.0, -0.0, np.pi, -np.pi, np.pi / 2, 1e-300, -5e-324] * 30),
        ]
    )
    rng.shuffle(values)
    pairs = values[: len(values) // 6 * 6].reshape(-1, 2, 3).tolist()
    texts = [(" ".join(map(repr, xyz)), " ".join(map(repr, rpy))) for xyz, rpy in pairs]
    matrices = urdfmodel._compose([xyz for xyz, _ in texts], [rpy for _, rpy in texts])
    for (xyz, rpy), matrix in zip(texts, matrices, strict=True):
        expected = tra.compose_matrix(
            translate=np.array(list(map(float, xyz.split()))), angles=np.array(list(map(float, rpy.split())))
        )
        assert matrix.tobytes() == expected.tobytes() and matrix.dtype == expected.dtype, (xyz, rpy)


def test_the_parsed_urdf_keeps_what_the_check_found():
    """load.parse still records the chain-only defects, the limits read as unlimited and the
    rpy texts with the URDF it returns."""
    text = (FIXTURES / "broken" / "mimic_nowhere.urdf").read_text()
    urdf = load.parse(text, "m.urdf")
    assert isinstance(urdf, yourdfpy.URDF)
    assert list(urdfcheck.defects(urdf)) == [j.name for j in urdf.robot.joints if j.mimic is not None]
    written = urdfcheck.written(urdf)
    assert written is not None and set(written) == {j.name for j in urdf.robot.joints}
