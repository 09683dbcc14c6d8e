"""The rtb-matlab export, read back: every Link call and matrix parsed out of the script.

There is no MATLAB here, so the proof is a parse-back: the test reads the generated text with
regular expressions, rebuilds ``base * A1(q1) ... An(qn) * tool`` from the parsed numbers with
the link transform exactly as RTB's ``Link.A`` writes it (RTB 9.10 and 10.x share that code),
and compares it with the URDF chain's own forward kinematics on random configurations.

The dynamics are read back the same way: m, r, I, the motor parameters and robot.gravity from
the text, then inverse dynamics twice, both compared with pinocchio's RNEA on the URDF to
1e-9 N m: the project's Newton-Euler on the DH model rebuilt from the parsed numbers, and RTB's
own ``rne_dh``/``rne_mdh`` recursions transliterated (with its gravity sign, its base rotation
and its motor terms). Where ``RTB_DIR`` names a checkout of the toolbox, the script also runs
in GNU Octave.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import re
import shutil
import subprocess

import numpy as np
import octave
import pytest
from _chains_matlab import pinocchio_torques, random_conversion, states
from paths import FIXTURES
from urdfgen import J, serial

from baxter_dh_cli import api, export
from baxter_dh_cli.errors import DHError
from baxter_dh_cli.export import common, samples
from baxter_dh_cli.export.names import MATLAB_KEYWORDS, comment, identifier
from baxter_dh_cli.model import dh, dynamics, inertia, kinematics, verify
from baxter_dh_cli.source import load

RTB_DIR = os.environ.get("RTB_DIR")
MATLAB_IDENT = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,62}$")
N_RANDOM = 200
TOL = verify.DEFAULT_TOLERANCE  # vs the URDF: the model's own accuracy, as its verification checks


def lossless(model) -> float:
    """Parsed script vs the DH model it was written from: only rounding, at the model's scale.

    Nearly parallel axes give long common normals (three_link.urdf's d is 1.4e4 m), and
    products taken in another order differ by rounding at that scale.
    """
    scale = max([1.0] + [abs(v) for r in model.rows for v in (r.d, r.a, r.offset)])
    return 1e-13 * scale


# --- reading MATLAB text back ---------------------------------------------------------------

_NUMBER = r"-?(?:\d+\*)?pi(?:/\d+)?|-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?"


def value(text: str) -> float:
    """A number as the exporters write it: '0.27035', '-1e-05', 'pi', '-3*pi/4'."""
    text = text.strip()
    m = re.fullmatch(r"(-)?(?:(\d+)\*)?pi(?:/(\d+))?", text)
    if m:
        k = int(m.group(2) or 1) * (-1 if m.group(1) else 1)
        v = k * math.pi
        return v / int(m.group(3)) if m.group(3) else v
    if not re.fullmatch(_NUMBER, text):
        raise AssertionError(f"not a number literal: {text!r}")
    return float(text)


def matrix(text: str) -> np.ndarray:
    """'[1, 0; 0, 1]' -> array; every element separated by a comma, rows by ';'."""
    text = text.strip()
    assert text.startswith("[") and text.endswith("]"), text
    rows = [r for r in text[1:-1].split(";")]
    return np.array([[value(c) for c in r.split(",")] for r in rows], dtype=float)


def string(text: str) -> str:
    """A MATLAB char literal: 'it''s' -> it's."""
    m = re.fullmatch(r"'((?:[^']|'')*)'", text.strip())
    assert m, f"not a MATLAB string literal: {text!r}"
    return m.group(1).replace("''", "'")


def split_args(text: str) -> list[str]:
    """Top-level comma-separated arguments (brackets, parentheses and strings kept whole)."""
    out, depth, cur, quoted = [], 0, "", False
    for c in text:
        if c == "'":
            quoted = not quoted
        elif not quoted and c in "[(":
            depth += 1
        elif not quoted and c in "])":
            depth -= 1
        if c == "," and depth == 0 and not quoted:
            out.append(cur.strip())
            cur = ""
        else:
            cur += c
    out.append(cur.strip())
    return out


def statements(script: str) -> list[str]:
    """Code lines with comments dropped and '...' continuations joined."""
    code = []
    for line in script.splitlines():
        if line.lstrip().startswith("%") or not line.strip():
            continue
        code.append(line.rstrip())
    joined, buf = [], ""
    for line in code:
        if line.endswith("..."):
            buf += line[:-3]
        else:
            joined.append(buf + line)
            buf = ""
    assert not buf, "a continuation runs off the end"
    return joined


def self_check(script: str) -> tuple[np.ndarray, np.ndarray]:
    """(selfcheck_q, selfcheck_T) as written in the script."""
    st = statements(script)
    (q_line,) = [s for s in st if s.startswith("selfcheck_q = ")]
    (t_line,) = [s for s in st if s.startswith("selfcheck_T = ")]
    q = matrix(q_line[len("selfcheck_q = ") : -1])
    m = re.fullmatch(r"selfcheck_T = cat\(3,(.*)\);", t_line)
    poses = np.stack([matrix(a) for a in split_args(m.group(1))])
    return q, poses


# --- the RTB script ----------------------------------------------------------------------------


_VECTORS = {"qlim", "r", "Tc"}  # Link options whose value is a row vector; 'I' is a 3x3 matrix


def parse_rtb(script: str) -> dict:
    """Links, base, tool, name, comment, gravity and fast flag of the SerialLink the script builds."""
    links = []
    robot = None
    props = {}
    for s in statements(script):
        m = re.fullmatch(r"L(?:\((\d+)\))? = Link\((.*)\);", s)
        if m:
            index = int(m.group(1) or 1)
            assert index == len(links) + 1, f"links out of order at {index}"
            args = split_args(m.group(2))
            link = {"type": string(args[0]), "convention": string(args[-1])}
            pairs = args[1:-1]
            assert len(pairs) % 2 == 0, pairs
            for key, val in zip(pairs[::2], pairs[1::2], strict=True):
                key = string(key)
                assert key not in link, f"option {key!r} given twice"
                if key in _VECTORS:
                    link[key] = matrix(val)[0]
                elif key == "I":
                    link[key] = matrix(val)
                else:
                    link[key] = value(val)
            links.append(link)
            continue
        m = re.fullmatch(r"robot = SerialLink\(L, (.*)\);", s)
        if m:
            args = split_args(m.group(1))
            robot = {string(k): v for k, v in zip(args[::2], args[1::2], strict=True)}
            continue
        m = re.fullmatch(r"robot\.(gravity|fast) = (.*);", s)
        if m:
            assert robot is not None, f"robot.{m.group(1)} set before the SerialLink exists"
            props[m.group(1)] = m.group(2)
            continue
        m = re.fullmatch(r"rne_shift = (.*);", s)
        if m:
            props["rne_shift"] = matrix(m.group(1))[0]
    assert robot is not None, "no SerialLink"
    gravity = props.get("gravity")
    if gravity is not None:
        column = matrix(gravity)
        assert column.shape == (3, 1), f"gravity must be a 3x1 column, not {gravity}"
        gravity = column[:, 0]
    assert props.get("fast", "false") == "false", props
    return {
        "links": links,
        "name": string(robot["name"]),
        "comment": string(robot["comment"]),
        "base": matrix(robot["base"]),
        "tool": matrix(robot["tool"]),
        "gravity": gravity,  # None: not set (the toolbox default [0; 0; 9.81] applies)
        "fast_off": "fast" in props,
        "rne_shift": props.get("rne_shift", np.zeros(len(links))),
    }


def rtb_link_A(link: dict, q: np.ndarray) -> np.ndarray:
    """Link.A(q) as RTB 9.10/10.x compute it, for arrays of q (..., 4, 4)."""
    sa, ca = math.sin(link["alpha"]), math.cos(link["alpha"])
    q = np.asarray(q, dtype=float) + link["offset"]
    if link["type"] == "revolute":
        st, ct, d = np.sin(q), np.cos(q), np.full_like(q, link["d"])
    else:
        st, ct, d = np.full_like(q, math.sin(link["theta"])), np.full_like(q, math.cos(link["theta"])), q
    a = link["a"]
    z, o = np.zeros_like(q), np.ones_like(q)
    if link["convention"] == "standard":
        rows = [
            [ct, -st * ca, st * sa, a * ct],
            [st, ct * ca, -ct * sa, a * st],
            [z, sa * o, ca * o, d],
            [z, z, z, o],
        ]
    else:
        rows = [
            [ct, -st, z, a * o],
            [st * ca, ct * ca, -sa * o, -sa * d],
            [st * sa, ct * sa, ca * o, ca * d],
            [z, z, z, o],
        ]
    return np.moveaxis(np.array(rows), (0, 1), (-2, -1))


def rtb_fkine(parsed: dict, q: np.ndarray) -> np.ndarray:
    """SerialLink.fkine: base * L(1).A(q1) * ... * tool."""
    t = np.broadcast_to(parsed["base"], q.shape[:-1] + (4, 4))
    for i, link in enumerate(parsed["links"]):
        t = t @ rtb_link_A(link, q[..., i])
    return t @ parsed["tool"]


def _cross(a, b):
    return np.cross(a, b)


def _mv(m, v):
    """Matrix (..., 3, 3) times vector (..., 3)."""
    return np.einsum("...ij,...j->...i", m, v)


def _t(m):
    return np.swapaxes(m, -1, -2)


def rtb_friction(link: dict, qd: np.ndarray) -> np.ndarray:
    """Link.friction(qd): viscous B|G|qd plus Coulomb Tc by sign of qd, times -|G| (RTB 9.10/10.x)."""
    tau = link["B"] * abs(link["G"]) * qd
    tau = tau + np.where(qd > 0, link["Tc"][0], np.where(qd < 0, link["Tc"][1], 0.0))
    return -abs(link["G"]) * tau


def rtb_rne(parsed: dict, q, qd, qdd) -> np.ndarray:
    """SerialLink.rne(q, qd, qdd) with robot.gravity, as RTB's M-files compute it, (..., n).

    Transliterated from @SerialLink/rne_dh.m and rne_mdh.m of RTB 9.10 (commit 26ae66cf; the
    RTB 10 files compute the same): the base starts with acceleration ``gravity``; standard DH
    rotates it into DH frame 0 by the base rotation, modified DH folds the base rotation into
    the first link; each joint's torque gets ``G^2*Jm*qdd - friction(qd)``.
    """
    links, grav = parsed["links"], parsed["gravity"]
    n = len(links)
    shape = q.shape[:-1]
    z0 = np.array([0.0, 0.0, 1.0])
    rb = parsed["base"][:3, :3]
    rots, pstars = [], []
    for j, link in enumerate(links):
        tj = rtb_link_A(link, q[..., j])
        d = np.full(shape, link["d"]) if link["type"] == "revolute" else q[..., j] + 0.0
        sa, ca = math.sin(link["alpha"]), math.cos(link["alpha"])
        if link["convention"] == "standard":
            pstar = np.stack([np.full(shape, link["a"]), d * sa, d * ca], axis=-1)
        else:
            pstar = np.stack([np.full(shape, link["a"]), -d * sa, d * ca], axis=-1)
            if j == 0:
                pstar = _mv(rb, pstar)
                tj = parsed["base"] @ tj
        rots.append(tj[..., :3, :3])
        pstars.append(pstar)
    w = np.zeros(shape + (3,))
    wd = np.zeros(shape + (3,))
    if links[0]["convention"] == "standard":
        vd = np.broadcast_to(rb.T @ grav, shape + (3,))
    else:
        vd = np.broadcast_to(grav, shape + (3,))
    forces, moments = [], []
    for j, link in enumerate(links):
        qdj, qddj = qd[..., j, None], qdd[..., j, None]
        rt = _t(rots[j])
        p = pstars[j]
        if link["convention"] == "standard":
            if link["type"] == "revolute":
                wd = _mv(rt, wd + z0 * qddj + _cross(w, z0 * qdj))
                w = _mv(rt, w + z0 * qdj)
                vd = _cross(wd, p) + _cross(w, _cross(w, p)) + _mv(rt, vd)
            else:
                w = _mv(rt, w)
                wd = _mv(rt, wd)
                vd = (
                    _mv(rt, z0 * qddj + vd)
                    + _cross(wd, p)
                    + 2 * _cross(w, _mv(rt, np.broadcast_to(z0, shape + (3,))) * qdj)
                    + _cross(w, _cross(w, p))
                )
        else:
            if link["type"] == "revolute":
                w_ = _mv(rt, w) + z0 * qdj
                wd_ = _mv(rt, wd) + _cross(_mv(rt, w), z0 * qdj) + z0 * qddj
                vd_ = _mv(rt, _cross(wd, p) + _cross(w, _cross(w, p)) + vd)
            else:
                w_ = _mv(rt, w)
                wd_ = _mv(rt, wd)
                vd_ = _mv(rt, _cross(wd, p) + _cross(w, _cross(w, p)) + vd) + 2 * _cross(_mv(rt, w), z0 * qdj)
                vd_ = vd_ + z0 * qddj
            w, wd, vd = w_, wd_, vd_
        r = link["r"]
        vhat = _cross(wd, r) + _cross(w, _cross(w, r)) + vd
        forces.append(link["m"] * vhat)
        moments.append(_mv(link["I"], wd) + _cross(w, _mv(link["I"], w)))
    tau = np.zeros(shape + (n,))
    f = np.zeros(shape + (3,))
    nn = np.zeros(shape + (3,))
    for j in reversed(range(n)):
        link = links[j]
        r = link["r"]
        last = j == n - 1
        rn = np.broadcast_to(np.eye(3), shape + (3, 3)) if last else rots[j + 1]
        if link["convention"] == "standard":
            p = pstars[j]
            nn = _mv(rn, nn + _cross(_mv(_t(rn), p), f)) + _cross(p + r, forces[j]) + moments[j]
            f = _mv(rn, f) + forces[j]
            axis = _mv(_t(rots[j]), np.broadcast_to(z0, shape + (3,)))
        else:
            pn = np.zeros(shape + (3,)) if last else pstars[j + 1]
            f_ = _mv(rn, f) + forces[j]
            nn = moments[j] + _mv(rn, nn) + _cross(r, forces[j]) + _cross(pn, _mv(rn, f))
            f = f_
            axis = np.broadcast_to(z0, shape + (3,))
        along = nn if link["type"] == "revolute" else f
        motor = link["G"] ** 2 * link["Jm"] * qdd[..., j] - rtb_friction(link, qd[..., j])
        tau[..., j] = np.sum(along * axis, axis=-1) + motor
    return tau


def dh_model_of(parsed: dict, like) -> dh.DHModel:
    """The DH model the parsed Link parameters define (RTB ignores theta/d of the joint variable)."""
    rows = []
    for link, row in zip(parsed["links"], like.rows, strict=True):
        revolute = link["type"] == "revolute"
        rows.append(
            dh.DHRow(
                row.joint,
                link["type"],
                0.0 if revolute else link["theta"],
                link["d"] if revolute else 0.0,
                link["a"],
                link["alpha"],
                link["offset"],
                None,
            )
        )
    convention = parsed["links"][0]["convention"]
    return dh.DHModel(
        like.robot, convention, like.base_link, like.tip_link, tuple(rows), parsed["base"], parsed["tool"], ()
    )


def inertials_of(parsed: dict) -> list[inertia.Inertial]:
    return [inertia.Inertial(link["m"], link["r"], link["I"]) for link in parsed["links"]]


# --- conversions -----------------------------------------------------------------------------

COMMAND = "baxter-dh convert -f rtb-matlab"


# A chain with every joint kind and awkward names: a leading '/', '-', spaces, a MATLAB keyword,
# two names equal after sanitising, limits that exclude zero, a continuous joint, a fixed tail.
AWKWARD = serial(
    [
        J(
            "revolute",
            xyz=(0.1, -0.05, 0.2),
            rpy=(0.1, -0.2, 0.3),
            axis=(0, 0, 1),
            limit=(-2, 2),
            name="/shoulder-1",
        ),
        J("prismatic", xyz=(0, 0.05, 0.1), rpy=(0.4, 0, 0), axis=(0, 1, 0), limit=(-0.2, 0.5), name="end"),
        J("continuous", xyz=(0.3, 0, 0), rpy=(0, 0.5, 0), axis=(1, 0, 1), limit=None, name="wrist roll"),
        J(
            "prismatic",
            xyz=(0.02, 0.03, 0.04),
            rpy=(0.2, 0.3, 0.4),
            axis=(0, 0, -2),
            limit=(0.1, 0.3),
            name="-wrist roll",
        ),
        J("fixed", xyz=(0.01, 0.02, 0.05), rpy=(0.3, 0.2, 0.1), name="tool joint"),
    ],
    robot="2nd slider-arm",
    prefix="/arm link-",
)
MIMIC = serial(
    [
        J("revolute", xyz=(0, 0, 0.1), axis=(0, 0, 1), limit=(-1, 1)),
        J("prismatic", xyz=(0.1, 0, 0), axis=(1, 0, 0), limit=(0, 0.04)),
        J(
            "prismatic",
            xyz=(0, 0.02, 0),
            axis=(0, 1, 0),
            limit=(0, 0.04),
            mimic=("j2", -1.0, 0.01),
            name="finger",
        ),
    ],
    robot="gripper",
)

CASES = {
    **{
        f"baxter-{chain}-{convention}": ("chain", chain, convention)
        for chain in ("left", "right")
        for convention in ("standard", "modified")
    },
    "baxter-head-standard": ("chain", "head", "standard"),
    "awkward-standard": ("xml", AWKWARD, "standard"),
    "awkward-modified": ("xml", AWKWARD, "modified"),
    "three_link-standard": ("file", str(FIXTURES / "three_link.urdf"), "standard"),
    "three_link-modified": ("file", str(FIXTURES / "three_link.urdf"), "modified"),
    # Random chains with inertials, prismatic joints, massless links and a tilted base
    # (tests/_chains_matlab.py): seed 0 starts with a prismatic joint, seed 1 has two inside.
    **{
        f"random{seed}-{convention}": ("random", seed, convention)
        for seed in (0, 1, 2)
        for convention in ("standard", "modified")
    },
}
# The cases with mass to move: inverse dynamics against pinocchio.
DYNAMIC = [c for c in CASES if c.startswith(("baxter-left", "baxter-right", "random"))]


@functools.cache
def conversion(case: str):
    """The conversion a case names (Baxter from the bundled description)."""
    kind, arg, convention = CASES[case]
    if kind == "random":
        return random_conversion(arg, convention)
    if kind == "chain":
        return api.convert(chain=arg, convention=convention, samples=20)
    if kind == "xml":
        return api.convert("-", stdin_text=arg, convention=convention, samples=20)
    return api.convert(arg, convention=convention, samples=20)


def baxter(chain: str, convention: str):
    return conversion(f"baxter-{chain}-{convention}")


@pytest.fixture(params=list(CASES))
def conv(request):
    return conversion(request.param)


_RENDERED: dict = {}


def render(conv, self_check=True):
    """The script for a conversion; rendered once per conversion object (it is pure)."""
    key = (id(conv), self_check)
    if key not in _RENDERED or _RENDERED[key][0] is not conv:
        _RENDERED[key] = (conv, export.render(conv, "rtb-matlab", command=COMMAND, self_check=self_check))
    return _RENDERED[key][1]


# --- the tests ---------------------------------------------------------------------------------


def test_every_number_is_the_model_s(conv):
    parsed = parse_rtb(render(conv))
    model = conv.model
    assert len(parsed["links"]) == len(model.rows)
    for link, row in zip(parsed["links"], model.rows, strict=True):
        assert link["type"] == row.type
        assert link["convention"] == model.convention
        # The joint variable's own field is absent: RTB takes the type from 'd' or 'theta'.
        fixed = "d" if row.type == "revolute" else "theta"
        assert ("theta" if row.type == "revolute" else "d") not in link
        assert link[fixed] == getattr(row, fixed)
        assert (link["a"], link["alpha"], link["offset"]) == (row.a, row.alpha, row.offset)
        if row.qlim is None:
            assert "qlim" not in link
        else:
            assert tuple(link["qlim"]) == row.qlim
    np.testing.assert_array_equal(parsed["base"], model.base)
    np.testing.assert_array_equal(parsed["tool"], model.tool)


def test_fkine_equals_the_urdf(conv):
    parsed = parse_rtb(render(conv))
    q = verify.configurations(conv.chain, N_RANDOM, seed=7)
    full = conv.chain.expand(q)
    got = rtb_fkine(parsed, full)
    np.testing.assert_allclose(got, kinematics.dh_fk(conv.model, full), rtol=0, atol=lossless(conv.model))
    np.testing.assert_allclose(got, kinematics.chain_fk(conv.chain, full), rtol=0, atol=TOL)


def test_self_check_samples_are_the_urdf_poses(conv):
    q, poses = self_check(render(conv))
    assert q.shape == (samples.SELF_CHECK_SAMPLES + 1, len(conv.model.variables))
    np.testing.assert_array_equal(q[0], 0.0)
    np.testing.assert_allclose(
        poses, kinematics.chain_fk(conv.chain, conv.chain.expand(q)), rtol=0, atol=1e-15
    )
    # ... and the model the script builds reproduces them, as the script's own check demands.
    np.testing.assert_allclose(
        rtb_fkine(parse_rtb(render(conv)), q), poses, rtol=0, atol=samples.SELF_CHECK_TOLERANCE
    )


def test_self_check_code_compares_fkine_and_fails_loudly(conv):
    text = render(conv)
    assert "double(robot.fkine(selfcheck_q(selfcheck_k, :)))" in text
    assert "if ~(selfcheck_err <= 1e-09)" in text and "if any(isnan(selfcheck_d(:)))" in text
    assert "error('baxter_dh:selfcheck'" in text
    assert "warning(" not in text


def test_no_self_check_means_no_samples_and_no_check():
    text = render(baxter("left", "standard"), self_check=False)
    assert "selfcheck" not in text and "error(" not in text
    parse_rtb(text)


def test_runs_in_both_rtb_versions_by_construction(conv):
    """The constructs docs/rtb-matlab.md shows both versions accept, and nothing else."""
    text = render(conv)
    for s in statements(text):
        assert s.endswith(";") or re.match(r"\s*(for |if |end$)", s), f"no semicolon: {s!r}"
    code = "\n".join(statements(text))
    assert "Revolute(" not in code and "Prismatic(" not in code and "MDH(" not in code
    assert "SE3" not in code and "plot" not in code and "teach" not in code
    assert re.search(r"^L = Link\(", code, re.M), "the first link must replace any L in the workspace"
    assert "clear L" in code


def test_names_are_identifiers_and_originals_stay_in_comments():
    conv = conversion("awkward-standard")
    text = render(conv)
    parsed = parse_rtb(text)
    assert MATLAB_IDENT.match(parsed["name"]) and parsed["name"] not in MATLAB_KEYWORDS
    assert parsed["name"] == identifier("2nd slider-arm", "matlab")
    assert "2nd slider-arm" in parsed["comment"]
    for row in conv.model.rows:
        assert f"joint {row.joint!r}" in text


def test_mimic_joint_is_refused_in_one_line_naming_it():
    conv = api.convert("-", stdin_text=MIMIC, samples=20)
    with pytest.raises(DHError) as info:
        render(conv)
    message = str(info.value)
    assert "finger" in message and "j2" in message and "\n" not in message


def test_header_carries_the_provenance():
    conv = baxter("left", "standard")
    text = render(conv)
    for key, val in common.provenance(conv, COMMAND):
        assert f"% {key}: {comment(val)}" in text
    assert f"% command: {COMMAND}" in text


@pytest.mark.skipif(
    not RTB_DIR, reason="RTB_DIR is not set: no Robotics Toolbox checkout to run the script in"
)
def test_script_runs_in_octave_with_rtb(tmp_path):
    """Optional: the script, unchanged, in GNU Octave with the toolbox at RTB_DIR (release 9.10,
    whose M-file rne cannot run in Octave: the pose-only self-check, ``--self-check poses``)."""
    exe = shutil.which("octave-cli") or shutil.which("octave")
    assert exe, "RTB_DIR is set but GNU Octave is not installed"
    conv = baxter("left", "standard")
    (tmp_path / "baxter_left.m").write_text(render(conv, self_check="poses"))
    q = verify.configurations(conv.chain, 5, seed=3)
    qtext = "; ".join(", ".join(repr(float(v)) for v in row) for row in q)
    code = (
        f"addpath(genpath('{RTB_DIR}')); cd('{tmp_path}'); run('baxter_left.m'); "
        f"Q = [{qtext}]; for k = 1:size(Q, 1), T = double(robot.fkine(Q(k, :))); "
        "printf('%.17g ', T'); printf('\\n'); end"
    )
    run = subprocess.run(
        [exe, "--no-gui", "--norc", "--quiet", "--eval", code], capture_output=True, text=True
    )
    assert run.returncode == 0, run.stderr
    got = np.array([[float(v) for v in line.split()] for line in run.stdout.strip().splitlines()[-len(q) :]])
    want = kinematics.chain_fk(conv.chain, q).reshape(len(q), 16)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


# --- dynamics ----------------------------------------------------------------------------------

N_STATES = 20
# Options the Link constructors of RTB 9.10 and 10.x both parse (Link.m, key/value form).
LINK_OPTIONS = {"theta", "d", "a", "alpha", "offset", "qlim", "m", "r", "I", "Jm", "G", "B", "Tc"}


def base_gravity(conv) -> np.ndarray:
    """The URDF root's (0, 0, -9.81) in the chain's base link frame (joints above at zero)."""
    urdf = load.parse(conv.source.urdf, conv.source.label)
    return dynamics.gravity_in_base(urdf, conv.chain, dynamics.GRAVITY)


def upper(i) -> np.ndarray:
    i = np.asarray(i)
    return i[np.triu_indices(3)]


def lower(i) -> np.ndarray:
    i = np.asarray(i)
    return i[np.tril_indices(3)]


def torque_data(script: str) -> dict:
    """selfcheck_qd, selfcheck_qdd and selfcheck_tau as written in the script."""
    out = {}
    for st in statements(script):
        m = re.fullmatch(r"(selfcheck_qd|selfcheck_qdd|selfcheck_tau) = (.*);", st)
        if m:
            out[m.group(1)] = matrix(m.group(2))
    return out


def test_inertial_numbers_are_the_conversion_s(conv):
    parsed = parse_rtb(render(conv))
    model = conv.model
    links = zip(parsed["links"], conv.dynamics.inertials, model.rows, parsed["rne_shift"], strict=True)
    for link, body, row, shift in links:
        assert set(link) - {"type", "convention"} <= LINK_OPTIONS
        assert link["m"] == body.m
        np.testing.assert_array_equal(link["r"], body.r)
        # I: the upper triangle bit for bit, mirrored into an exactly symmetric matrix (set.I
        # rejects norm(I - I') > eps); the lower triangle is the conversion's to rounding.
        np.testing.assert_array_equal(upper(link["I"]), upper(body.I))
        np.testing.assert_array_equal(link["I"], link["I"].T)
        scale = max(1.0, abs(body.I).max())
        np.testing.assert_allclose(lower(link["I"]), lower(body.I), rtol=0, atol=1e-15 * scale)
        # No motor inertia, no friction: rne's G^2*Jm*qdd - friction(qd) is zero.
        assert (link["Jm"], link["G"], link["B"]) == (0, 1, 0)
        np.testing.assert_array_equal(link["Tc"], [0, 0])
        # rne_shift: the offset of each prismatic row (rne's d = q lacks it), 0 elsewhere.
        assert shift == (row.offset if row.type == "prismatic" else 0.0)
    # RTB's gravity is minus the gravitational acceleration, in the base link frame.
    np.testing.assert_array_equal(parsed["gravity"], -base_gravity(conv))
    rotated = not np.array_equal(model.base[:3, :3], np.eye(3))
    assert parsed["fast_off"] == (rotated or bool(np.any(parsed["rne_shift"])))


def test_baxter_gravity_is_rtb_s_default_and_base_upright():
    """Baxter's arm mounts are level: robot.gravity is RTB's own default, [0; 0; 9.81]."""
    for chain in ("left", "right"):
        parsed = parse_rtb(render(baxter(chain, "standard")))
        np.testing.assert_array_equal(parsed["gravity"], [0.0, 0.0, 9.81])
        assert not parsed["fast_off"] and not np.any(parsed["rne_shift"])


@pytest.mark.parametrize("case", DYNAMIC)
def test_dh_torques_from_the_parsed_numbers_match_pinocchio(case):
    """The project's Newton-Euler on the DH model and m, r, I read back from the text."""
    conv = conversion(case)
    parsed = parse_rtb(render(conv))
    q, qd, qdd = states(conv.chain, N_STATES, seed=13)
    model = dh_model_of(parsed, conv.model)
    tau = dynamics.dh_torques(model, inertials_of(parsed), q, qd, qdd, -parsed["gravity"])
    np.testing.assert_allclose(tau, pinocchio_torques(conv, q, qd, qdd), rtol=0, atol=TOL)


@pytest.mark.parametrize("case", DYNAMIC)
def test_rtb_rne_matches_pinocchio(case):
    """RTB's own recursion (gravity sign, base rotation, motor terms) on the parsed robot."""
    conv = conversion(case)
    parsed = parse_rtb(render(conv))
    q, qd, qdd = states(conv.chain, N_STATES, seed=17)
    tau = rtb_rne(parsed, q + parsed["rne_shift"], qd, qdd)
    np.testing.assert_allclose(tau, pinocchio_torques(conv, q, qd, qdd), rtol=0, atol=TOL)


def test_rtb_rne_needs_the_shift_where_a_prismatic_row_has_an_offset():
    """Without rne_shift RTB's M-file rne is off: it takes d = q for the prismatic origin vector."""
    conv = conversion("random1-standard")
    parsed = parse_rtb(render(conv))
    shift = parsed["rne_shift"]
    prismatic = [r.type == "prismatic" and r.offset != 0 for r in conv.model.rows]
    assert any(prismatic) and list(shift != 0) == prismatic
    q, qd, qdd = states(conv.chain, N_STATES, seed=19)
    off = np.abs(rtb_rne(parsed, q, qd, qdd) - pinocchio_torques(conv, q, qd, qdd)).max()
    assert off > 1e-3


@pytest.mark.parametrize("case", DYNAMIC)
def test_torque_self_check_data_is_the_urdf_s(case):
    conv = conversion(case)
    text = render(conv)
    q, _ = self_check(text)
    data = torque_data(text)
    qd, qdd, tau = data["selfcheck_qd"], data["selfcheck_qdd"], data["selfcheck_tau"]
    assert qd.shape == qdd.shape == tau.shape == q.shape
    np.testing.assert_allclose(tau, pinocchio_torques(conv, q, qd, qdd), rtol=0, atol=TOL)
    # ... and RTB's rne on the model the script builds reproduces them, as its check demands.
    parsed = parse_rtb(text)
    got = rtb_rne(parsed, q + parsed["rne_shift"], qd, qdd)
    np.testing.assert_allclose(got, tau, rtol=0, atol=samples.SELF_CHECK_TOLERANCE)
    shift = " + rne_shift" if np.any(parsed["rne_shift"]) else ""
    rates = "selfcheck_qd(selfcheck_k, :), selfcheck_qdd(selfcheck_k, :)"
    call = f"robot.rne(selfcheck_q(selfcheck_k, :){shift}, {rates})"
    assert f"selfcheck_d = abs({call} - selfcheck_tau(selfcheck_k, :));" in text
    assert "clear L" in text and "selfcheck_tau" in text.split("\nclear ")[-1]


def test_massless_chains_have_no_torque_check(conv):
    text = render(conv)
    if any(b.m != 0 for b in conv.dynamics.inertials):
        assert "selfcheck_tau" in text
    else:
        assert "selfcheck_tau" not in text and "robot.rne(selfcheck" not in text
        parse_rtb(text)  # the mass properties (all zero) are still written


def test_without_dynamics_the_script_is_kinematic_only():
    """A Conversion built by hand without mass properties: no m, r, I, gravity or torque check."""
    conv = dataclasses.replace(conversion("random0-standard"), dynamics=None)
    text = render(conv)
    parsed = parse_rtb(text)
    for link in parsed["links"]:
        assert not {"m", "r", "I", "Jm", "G", "B", "Tc"} & set(link)
    assert parsed["gravity"] is None and not parsed["fast_off"] and "rne_shift" not in text
    assert "selfcheck_tau" not in text and "rne(" not in "\n".join(statements(text))
    q = verify.configurations(conv.chain, 20, seed=3)
    np.testing.assert_allclose(rtb_fkine(parsed, q), kinematics.chain_fk(conv.chain, q), rtol=0, atol=TOL)


def test_gravity_is_a_property_not_a_constructor_option(conv):
    """RTB 9.10's SerialLink constructor has no 'gravity' option (unknown options are errors)."""
    text = render(conv)
    code = "\n".join(statements(text))
    m = re.search(r"^robot = SerialLink\(L, (.*)\);$", code, re.M)
    keys = [string(k) for k in split_args(m.group(1))[::2]]
    assert keys == ["name", "comment", "base", "tool"]
    assert re.search(r"^robot\.gravity = \[[^;\]]+; [^;\]]+; [^;\]]+\];$", code, re.M)


def octave_run(code: str, folder) -> subprocess.CompletedProcess:
    """Run code in Octave as a script file (tests/octave.py)."""
    return octave.run_script(code, folder)


def torque_check_block(text: str, call_pattern: str, replacement: str) -> str:
    """The script's self-check data and torque check, the toolbox call replaced."""
    start = text.index("selfcheck_q = ")
    end = text.index("\nclear ")
    block = text[start:end]
    pose_loop = block.index("for selfcheck_k")
    torque_data_at = block.index("% Torque self-check data")
    block = block[:pose_loop] + block[torque_data_at:]  # drop the pose check
    call = re.search(call_pattern, block).group(0)
    return block.replace(call, replacement)


def test_octave_runs_the_torque_check_and_it_fails_loudly(tmp_path):
    """The torque check passes on the URDF torques and raises error() on a 1e-6 or NaN discrepancy."""
    conv = conversion("random1-modified")
    text = render(conv)
    q, _ = self_check(text)
    parsed = parse_rtb(text)
    data = torque_data(text)
    tau = rtb_rne(parsed, q + parsed["rne_shift"], data["selfcheck_qd"], data["selfcheck_qdd"])
    expected = "[" + "; ".join(", ".join(repr(float(v)) for v in row) for row in tau) + "]"
    block = torque_check_block(
        text, r"robot\.rne\([^\n]*?selfcheck_qdd\(selfcheck_k, :\)\)", "P(selfcheck_k, :)"
    )
    ok = octave_run(
        f"rne_shift = {parsed['rne_shift'].tolist()!r};\nP = {expected};\n{block}\ndisp('passed')", tmp_path
    )
    assert ok.returncode == 0 and "passed" in ok.stdout, ok.stderr
    for bad in ("1e-6", "NaN"):
        run = octave_run(f"P = {expected}; P(3, 2) += {bad};\n{block}", tmp_path)
        assert run.returncode != 0
        assert "baxter-dh self-check failed: robot.rne differs from the URDF inverse dynamics" in run.stderr
        assert "at sample 3" in run.stderr
