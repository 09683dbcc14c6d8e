"""docs/calibration.md's comparison with robotkinecal 0.1.0, on the example log.

    python -m venv /work/venvs/rkc && /work/venvs/rkc/bin/pip install robotkinecal 'numpy<2'
    python docs/robotkinecal_comparison.py --rkc-python /work/venvs/rkc/bin/python

robotkinecal needs numpy < 2 and a roboticstoolbox model, so it runs in its own environment (not
a test dependency). It calibrates the chain from its base link: it cannot identify a tracker's
frame, so it is given the measurements in the base link's frame, through the frame the log was
made with (make_log.TRACKER, which baxter-dh identifies). Both are then scored on the 40
held-out poses: position and orientation error RMS, mm and mrad, against the noise.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))

RKC = r"""
import json, sys, time
import numpy as np
import roboticstoolbox as rtb
from spatialmath import SE3
from robotkinecal import SerialRobotKineCal
args = json.loads(sys.stdin.read())
robot = rtb.Robot.URDF(args["urdf"])
cal = SerialRobotKineCal(robot, args["tip"])
def observations(rows, points):
    return [np.array(p)[:3, 3] if points else SE3(np.array(p), check=False) for p in rows]
out = {}
for points in (False, True):
    cal = SerialRobotKineCal(robot, args["tip"])
    cal.set_observations([np.array(q) for q in args["fit_q"]], observations(args["fit"], points))
    start = time.perf_counter()
    result = cal.solve(max_iterations=100)
    seconds = time.perf_counter() - start
    predicted = [cal.forward_kinematics(cal.N_JOINTS + 1, np.array(q)).A.tolist() for q in args["held_q"]]
    out["points" if points else "poses"] = {
        "predicted": predicted, "seconds": seconds, "iterations": result.nb_iterations_executed,
        "parameters": cal.N_PARAMS,
    }
print(json.dumps(out))
"""


def arm_urdf(text: str, base: str, tip: str) -> str:
    """The chain base -> tip alone (robotkinecal calibrates every joint of a model), no geometry."""
    from lxml import etree

    root = etree.fromstring(text.encode())
    joints = {j.find("child").get("link"): j for j in root.iter("joint")}
    keep_links, keep_joints, link = {tip}, set(), tip
    while link != base:
        joint = joints[link]
        keep_joints.add(joint.get("name"))
        link = joint.find("parent").get("link")
        keep_links.add(link)
    for element in list(root):
        if element.tag == "link" and element.get("name") not in keep_links:
            root.remove(element)
        elif element.tag == "joint" and element.get("name") not in keep_joints:
            root.remove(element)
        elif element.tag not in ("link", "joint"):
            root.remove(element)
    for element in root.iter("visual", "collision"):
        element.getparent().remove(element)
    return etree.tostring(root, encoding="unicode")


def scores(predicted, measured, points: bool) -> tuple[float, float | None]:
    from calibration_cases import errors

    position, orientation = errors(np.asarray(predicted), measured)
    return position, None if points else orientation


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rkc-python", required=True, help="the Python of the environment with robotkinecal")
    args = parser.parse_args(argv)
    from calibration_cases import FIT, make_log
    from typer.testing import CliRunner

    from baxter_dh_cli.cli import app
    from baxter_dh_cli.model import kinematics
    from baxter_dh_cli.source import load
    from baxter_dh_cli.tables import read as tables

    sim = make_log.baxter()
    w = make_log.transform(make_log.TRACKER)
    in_base = np.linalg.inv(w) @ sim.poses
    held = slice(FIT, len(sim.poses))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        urdf = folder / "left_arm.urdf"
        urdf.write_text(arm_urdf(load.load(None).urdf, "left_arm_mount", "left_gripper"))
        payload = {
            "urdf": str(urdf),
            "tip": "left_gripper",
            "fit_q": sim.readings[:FIT].tolist(),
            "fit": in_base[:FIT].tolist(),
            "held_q": sim.readings[held].tolist(),
        }
        done = subprocess.run(
            [args.rkc_python, "-c", RKC],
            input=json.dumps(payload),
            capture_output=True,
            text=True,
            check=True,
        )
        theirs = json.loads(done.stdout.strip().splitlines()[-1])
        for points in (False, True):
            kind = "points" if points else "poses"
            t = theirs[kind]
            pos, rot = scores(t["predicted"], in_base[held], points)
            rows.append((f"robotkinecal 0.1.0, {kind}, frame given", pos, rot, t["parameters"], t["seconds"]))
            log = folder / f"{kind}.csv"
            log.write_text(make_log.csv_text(sim, range(FIT), points=points))
            for given in (False, True):
                out = folder / "cal.json"
                extra = ["--measurement-frame", ",".join(repr(v) for v in make_log.TRACKER)] if given else []
                start = time.perf_counter()
                r = CliRunner().invoke(
                    app,
                    [
                        "calibrate",
                        "--chain",
                        "left",
                        "-m",
                        str(log),
                        "-q",
                        "-n",
                        "10",
                        "-o",
                        str(out),
                        *extra,
                    ],
                )
                seconds = time.perf_counter() - start
                assert r.exit_code == 0, r.stderr
                doc = json.loads(out.read_text())
                predicted = kinematics.dh_fk(tables.read(out), sim.readings[held])
                pos, rot = scores(predicted, sim.poses[held], points)
                label = "frame given" if given else "frame and marker identified"
                rows.append(
                    (
                        f"baxter-dh calibrate, {kind}, {label}",
                        pos,
                        rot,
                        len(doc["calibration"]["parameters"]),
                        seconds,
                    )
                )
    print(f"held-out error on {len(sim.poses) - FIT} poses (noise: 0.0346 mm, 0.0866 mrad RMS)")
    print(f"{'':58} {'mm RMS':>8} {'mrad RMS':>9} {'params':>7} {'seconds':>8}")
    for label, pos, rot, n, seconds in rows:
        shown = "-" if rot is None else f"{rot:.4f}"
        print(f"{label:58} {pos:8.4f} {shown:>9} {n:7d} {seconds:8.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
