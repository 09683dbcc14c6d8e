"""-f rtb-python-ets: the generated script, run with roboticstoolbox, against the URDF's own FK.

The reference is yourdfpy's forward kinematics of the whole description (``get_transform``
between the chain's base and tip after ``update_cfg``), or urdfgen's own numpy FK for the
hypothesis chains: never this package's chain or ETS code. One subprocess runs every fixed
case's script (each import of roboticstoolbox costs seconds); the hypothesis chains import
theirs in this process. roboticstoolbox-python is a test dependency.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import urdfgen
import yourdfpy
from _chains_matlab import configurations, random_conversion, states, urdf_torques
from hypothesis import HealthCheck, assume, given, settings
from paths import FIXTURES
from test_export_rtb_python import load_module
from test_properties import degenerate_chains, random_chains

from baxter_dh_cli import api, export
from baxter_dh_cli.errors import ConversionError, DHError
from baxter_dh_cli.export import to_rtb_python_ets as ets
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.source import load

TOL = 1e-9
N_Q = 6
COMMAND = "baxter-dh convert -f rtb-python-ets"


def _fixture_cases():
    """(id, Conversion, base, tip) of the fixed cases: real and calibrated chains, prismatic, random."""
    cases = [
        ("baxter-left", api.convert(chain="left", samples=10)),
        ("baxter-right", api.convert(chain="right", samples=10)),
        ("ur5", api.convert(str(FIXTURES / "datasheets" / "ur5.urdf"), samples=10)),
        # A UR5e-style calibrated description: 16-digit rpy deviations, 1e-11 m offsets.
        (
            "ur5e-calibrated",
            api.convert(str(FIXTURES / "ur_style" / "urdf" / "ur_style.urdf.xacro"), samples=10),
        ),
        (
            "nearly-antiparallel",
            api.convert(str(FIXTURES / "chains" / "wrist_nearly_antiparallel.urdf"), samples=10),
        ),
        ("gantry-prismatic", api.convert(str(FIXTURES / "chains" / "gantry_prismatic.urdf"), samples=10)),
    ]
    # Random chains: axes off the coordinate axes, non-unit; a base below a tilted fixed joint.
    cases += [
        (f"random-{seed}", random_conversion(seed, "standard", n_moving=3 + seed % 5)) for seed in range(4)
    ]
    return cases


def yourdfpy_fk(conv, q) -> np.ndarray:
    """Poses tip-in-base from yourdfpy's own FK of the description, at each row of q."""
    parsed = load.parse(conv.source.urdf, conv.source.label)
    for joint in parsed.robot.joints:  # yourdfpy slides by q * axis: URDF means a unit axis
        if joint.axis is not None:
            joint.axis = np.asarray(joint.axis, dtype=float) / np.linalg.norm(joint.axis)
    urdf = yourdfpy.URDF(robot=parsed.robot, build_scene_graph=True, load_meshes=False)
    names = conv.chain.variables
    out = []
    for row in np.atleast_2d(q):
        urdf.update_cfg(dict(zip(names, row, strict=True)))
        out.append(urdf.get_transform(frame_to=conv.chain.tip_link, frame_from=conv.chain.base_link))
    return np.array(out)


DRIVER = textwrap.dedent(
    """
    import importlib.util, json, sys
    import numpy as np
    out = {}
    for name, path, qfile in json.loads(sys.argv[1]):
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)  # runs the self-check
        robot = module.robot
        q = np.load(qfile)
        out[name] = {
            "class": type(robot).__name__,
            "n": robot.n,
            "poses": [robot.fkine(row).A.tolist() for row in q],
            "links": [link.name for link in robot.links],
            "joints": [link._joint_name for link in robot.links if link.isjoint],  # (RTB: no public property)
            "qlim": [None if j.qlim is None else list(map(float, j.qlim)) for j in robot.links if j.isjoint],
            "joint_names": module.joint_names,
            "self_check": module.self_check(),
        }
    print(json.dumps(out))
    """
)


def test_scripts_run_in_roboticstoolbox_and_equal_yourdfpy(rtb, tmp_path):
    cases = _fixture_cases()
    jobs, expected = [], {}
    for k, (label, conv) in enumerate(cases):
        name = label.replace("-", "_")
        path = tmp_path / f"{name}.py"
        path.write_text(export.render(conv, "rtb-python-ets", command=COMMAND))
        q = configurations(conv.chain, N_Q, seed=300 + k)
        np.save(tmp_path / f"{name}.npy", q)
        jobs.append((name, str(path), str(tmp_path / f"{name}.npy")))
        expected[name] = (conv, yourdfpy_fk(conv, q))
    run = subprocess.run(
        [sys.executable, "-c", DRIVER, json.dumps(jobs)], capture_output=True, text=True, timeout=600
    )
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    for name, (conv, poses) in expected.items():
        result = got[name]
        assert result["class"] == "Robot"
        assert result["n"] == len(conv.chain.joints)
        err = np.max(np.abs(np.array(result["poses"]) - poses))
        assert err <= TOL, f"{name}: robot.fkine is {err:.3g} off yourdfpy's FK"
        assert result["self_check"] <= TOL
        joints = [j.name for j in conv.chain.joints]
        assert result["joints"] == result["joint_names"] == joints
        assert result["links"][0] == conv.chain.base_link and result["links"][-1] == conv.chain.tip_link
        for lim, joint in zip(result["qlim"], conv.chain.joints, strict=True):
            if joint.qlim is not None:
                assert tuple(lim) == joint.qlim


def test_calibrated_chain_is_exact_where_the_table_is_ill_conditioned():
    """The calibrated UR5e-style chain's near-parallel axes make its DH table's d huge; the ETS
    holds the URDF's own numbers (a 16-digit roll as written)."""
    conv = api.convert(str(FIXTURES / "ur_style" / "urdf" / "ur_style.urdf.xacro"), samples=10)
    text = export.render(conv, "rtb-python-ets", command=COMMAND)
    assert "ET.Rx(1.570796326589793)" in text and "ET.tz(-2.044881182297852e-11)" in text
    chain, links = ets.build(conv)
    q = configurations(chain, 200, seed=4)
    assert np.max(np.abs(ets.fk(links, q) - yourdfpy_fk(conv, q))) <= 1e-12


def _check_in_process(joints, seed):
    xml = urdfgen.serial(joints)
    try:
        conv = api.convert("-", stdin_text=xml, samples=5)
    except ConversionError:
        assume(False)  # a chain convert refuses (a table too far out): not this export's case
    text = ets.render(conv, command=COMMAND)
    robot = load_module_text(text, f"hyp_{seed}").robot
    q = np.random.default_rng(seed).uniform(-1.0, 1.0, size=(4, len(urdfgen.moving(joints))))
    for row in q:
        err = np.max(np.abs(robot.fkine(row).A - urdfgen.fk(joints, row)))
        assert err <= TOL, f"q = {row.tolist()}: {err:.3g}"


_counter = iter(range(10**6))


def load_module_text(text: str, name: str):
    import tempfile

    folder = Path(tempfile.mkdtemp(prefix="ets-"))
    path = folder / f"{name}_{next(_counter)}.py"
    path.write_text(text)
    return load_module(path, path.stem)


HYP = settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@HYP
@given(random_chains)
def test_random_chains_run_exact(rtb, joints):
    _check_in_process(joints, 1)


@HYP
@given(degenerate_chains)
def test_degenerate_chains_run_exact(rtb, joints):
    """Exactly parallel, antiparallel and 1.5707963-rounded axes: the ETS is the URDF as written."""
    _check_in_process(joints, 2)


@pytest.mark.parametrize("seed", [0, 3])
def test_rne_equals_urdf_inverse_dynamics(rtb, tmp_path, seed):
    conv = random_conversion(seed, "standard", n_moving=5)
    robot = load_module_text(ets.render(conv, command=COMMAND), f"rne_{seed}").robot
    q, qd, qdd = states(conv.chain, 4, seed=40 + seed)
    expected = urdf_torques(conv, q, qd, qdd, robot.gravity)
    np.testing.assert_allclose(robot.rne(q, qd, qdd), expected, rtol=0, atol=TOL)


def test_mimic_joint_is_refused_with_the_reason():
    conv = random_conversion(2, "standard", n_moving=5, mimic=True)
    with pytest.raises(
        DHError, match=r"rtb-python-ets cannot express mimic joint 'finger's-mimic' \(follows"
    ):
        ets.render(conv, command=COMMAND)


def test_hostile_names_round_trip(rtb):
    hostile = 'j"""+__import__(\'os\').system(\'x\')+"""\' \\\u202e&<>'
    joints = [J_named("revolute", hostile), J_named("prismatic", "class"), J_named("fixed", "tool")]
    xml = urdfgen.serial(joints, robot="bot")
    xml = xml.replace('name="' + hostile + '"', 'name="' + _xml(hostile) + '"')
    conv = api.convert("-", stdin_text=xml, samples=5)
    module = load_module_text(ets.render(conv, command=COMMAND), "hostile")
    assert module.joint_names == [hostile, "class"]
    assert [link._joint_name for link in module.robot.links if link.isjoint] == [hostile, "class"]


def J_named(kind, name):  # noqa: N802 (as urdfgen's J)
    return urdfgen.J(
        kind, name=name, axis=(0.3, 0.4, 1.0), limit=(-1, 1), xyz=(0.1, 0.0, 0.2), rpy=(0.3, 0, 0)
    )


def _xml(text: str) -> str:
    from baxter_dh_cli.export.escape import xml_attribute

    return xml_attribute(text)


def test_batch_names_keep_the_two_python_models_apart():
    from baxter_dh_cli.batch import run

    both = ("rtb-python", "rtb-python-ets")
    assert run.output_name("arm.urdf", "left", "rtb-python", both) == "arm_left.py"
    assert run.output_name("arm.urdf", "left", "rtb-python-ets", both) == "arm_left_ets.py"
    assert run.output_name("arm.urdf", None, "rtb-python-ets", ("rtb-python-ets",)) == "arm_ets.py"
    assert export.from_suffix("model.py") == "rtb-python"
    assert export.canonical("rtb-python-ets") == "rtb-python-ets"


def test_a_base_beside_the_chain_is_backed_up():
    """UR's 'base' hangs off base_link: the chain from it runs up a fixed joint, written inverted."""
    conv = api.convert(str(FIXTURES / "datasheets" / "ur5.urdf"), base="base", tip="tool0", samples=5)
    chain, links = ets.build(conv)
    q = configurations(chain, 20, seed=1)
    assert np.max(np.abs(ets.fk(links, q) - yourdfpy_fk(conv, q))) <= TOL


def test_check_compares_the_ets_script_by_structure(tmp_path):
    """--check: a regenerated ETS script that means the same is no difference; a number moved is."""
    ur5 = str(FIXTURES / "datasheets" / "ur5.urdf")
    out = tmp_path / "models"
    args = [
        sys.executable,
        "-m",
        "baxter_dh_cli",
        "convert",
        ur5,
        "--out-dir",
        str(out),
        "-f",
        "rtb-python-ets",
    ]
    assert subprocess.run([*args, "-n", "20", "-q"], capture_output=True, timeout=300).returncode == 0
    assert [p.name for p in out.iterdir()] == ["ur5_arm_ets.py"]
    # Another sample count changes the provenance only.
    r = subprocess.run([*args, "-n", "30", "--check"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    path = out / "ur5_arm_ets.py"
    path.write_text(path.read_text().replace("ET.tz(0.089159)", "ET.tz(0.08916)", 1))
    r = subprocess.run([*args, "-n", "20", "--check"], capture_output=True, text=True, timeout=300)
    assert r.returncode == 1 and "ur5_arm_ets.py differs" in r.stderr


def test_an_origin_rpy_cannot_rebuild_is_written_as_its_matrix(rtb):
    """Never from a parsed URDF (yourdfpy builds every origin from rpy), but where a rotation is
    not one rpy rebuilds to 1e-15, ET.SE3 with its exact numbers is written instead."""
    t = tf.rpy(0.3, 1.2, -0.7)
    t[0, 1] += 1e-13  # off any rotation
    t[:3, 3] = (0.1, -0.2, 0.3)
    (element,) = ets.origin_ets(t)
    assert element.kind == "SE3"
    built = eval(element.text(), {"ET": rtb.ET, "np": np})  # the script's text, evaluated
    assert np.array_equal(built.A(), t)
    assert np.array_equal(ets.fk([ets.LinkSpec("x", (element,))], np.zeros((1, 1)))[0], t)
