"""Compare a DH table with the URDF, or a model with measured poses: the paper's formula (5).

Formula (5) (Ju, Yang, Ma, experiment 2): Δ = model − reference, per axis,

    (Δx, Δy, Δz) = (x_m, y_m, z_m) − (x_r, y_r, z_r)                       in mm
    (Δroll, Δpitch, Δyaw) = (η_Rm, η_Pm, η_Ym) − (η_Rr, η_Pr, η_Yr)        in mrad

with the model m the DH table under test (``--dh``; the URDF itself with ``--measured`` and no
``--dh``) and the reference r what it is tested against (the URDF's forward kinematics, or the
measured poses). Roll, pitch, yaw are the URDF's (and ROS's, and the paper's section 2.2):
R = Rz(yaw)·Ry(pitch)·Rx(roll); each angle difference is wrapped to (−π, π]. Within
``NEAR_SINGULAR`` of pitch ±90° roll and yaw are each ill-defined (only their sum or difference
is): two poses 1e-11 rad apart can differ by 0.46 rad in roll and in yaw. There, and only there,
(Δroll, Δpitch, Δyaw) are the roll, pitch, yaw of the difference rotation R_rᵀ·R_m, which is
near the identity, far from the singularity; to first order both are the same. Both poses are of the
chain's tip link, expressed in one frame: the link the table's base is given in (the chain's base
link for the tool's own tables, ``base`` for ``rtb``), the URDF's root for measured poses, or
``frame``. Reported like the paper: the largest absolute value and the (signed) mean of each.

A measured log of points alone (``x y z``, no orientation columns: a laser tracker's reflector)
gives position errors only: formula (5)'s orientation parts are not computed (NaN in ``delta``,
null in the JSON).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from baxter_dh_cli import __version__, defaults
from baxter_dh_cli.analysis import trajectory
from baxter_dh_cli.errors import ChainError, InputError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import dh, kinematics
from baxter_dh_cli.model import transforms as tf
from baxter_dh_cli.tables import read as tables
from baxter_dh_cli.tables import references

LABELS = ("x", "y", "z", "roll", "pitch", "yaw")
UNITS = ("mm", "mm", "mm", "mrad", "mrad", "mrad")
SCALE = np.array([1e3] * 6)  # m -> mm, rad -> mrad
FORMAT = "baxter-dh-compare/1"


def wrap(angle):
    """Angles wrapped to (−π, π]."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2 * np.pi)


# Pitch this close to ±90° (rad) makes roll and yaw ill-conditioned: 1/cos(pitch) > 57.
NEAR_SINGULAR = np.radians(1.0)


def near_singularity(model: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """(...,) whether either pose's pitch is within NEAR_SINGULAR of ±90°."""
    pitches = (tf.rpy_from_matrix(model)[..., 1], tf.rpy_from_matrix(reference)[..., 1])
    return np.logical_or(*(np.pi / 2 - np.abs(p) < NEAR_SINGULAR for p in pitches))


def deviations(model: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Formula (5) at each pose pair (..., 4, 4): [Δx, Δy, Δz, Δroll, Δpitch, Δyaw] in m and rad
    (near pitch ±90°: the rpy of the difference rotation, see the module's docstring)."""
    dp = model[..., :3, 3] - reference[..., :3, 3]
    drpy = wrap(tf.rpy_from_matrix(model) - tf.rpy_from_matrix(reference))
    near = near_singularity(model, reference)
    if np.any(near):
        difference = np.swapaxes(reference[..., :3, :3], -1, -2) @ model[..., :3, :3]
        drpy = np.where(near[..., None], tf.rpy_from_matrix(difference), drpy)
    return np.concatenate([dp, drpy], axis=-1)


@dataclass(frozen=True)
class Result:
    """Poses of model and reference in ``frame`` at configurations ``q``, and their deviations
    (computed once each: the arrays are not changed after)."""

    q: np.ndarray  # (N, n_vars) chain variables, rad
    model_poses: np.ndarray  # (N, 4, 4)
    reference_poses: np.ndarray  # (N, 4, 4)
    frame: str
    model: dict  # label, description, ...
    reference: dict
    chain: dict  # name, base_link, tip_link, robot
    configurations: dict  # kind, seed, steps, path
    source: dict = field(default_factory=dict)
    variables: tuple[str, ...] = ()
    notices: tuple[str, ...] = ()  # rounded angles idealised in the URDF compared with
    orientation: bool = True  # False: the reference is points alone (no orientation measured)

    @functools.cached_property
    def delta(self) -> np.ndarray:
        """(N, 6) formula (5), m and rad (the orientation parts NaN for points alone)."""
        if not self.orientation:
            dp = self.model_poses[:, :3, 3] - self.reference_poses[:, :3, 3]
            return np.concatenate([dp, np.full_like(dp, np.nan)], axis=-1)
        return deviations(self.model_poses, self.reference_poses)

    @property
    def samples(self) -> int:
        return len(self.q)

    @functools.cached_property
    def near_singular(self) -> int:
        """How many poses are near pitch ±90° (their angle differences: the difference rotation's)."""
        if not self.orientation:
            return 0
        return int(np.count_nonzero(near_singularity(self.model_poses, self.reference_poses)))

    @property
    def max(self) -> np.ndarray:
        """Largest |Δ| per axis, mm and mrad."""
        return np.abs(self.delta).max(axis=0) * SCALE

    @property
    def mean(self) -> np.ndarray:
        """Signed mean of Δ per axis, mm and mrad (the paper's averages are signed)."""
        return self.delta.mean(axis=0) * SCALE

    @property
    def mean_abs(self) -> np.ndarray:
        return np.abs(self.delta).mean(axis=0) * SCALE

    @functools.cached_property
    def distance(self) -> np.ndarray:
        """(N,) position distance, m."""
        return np.linalg.norm(self.model_poses[:, :3, 3] - self.reference_poses[:, :3, 3], axis=-1)

    @functools.cached_property
    def rotation(self) -> np.ndarray:
        """(N,) angle of R_referenceᵀ·R_model, rad (independent of the rpy convention); NaN for points."""
        if not self.orientation:
            return np.full(len(self.q), np.nan)
        return tf.rotation_angle(self.model_poses, self.reference_poses)

    def document(self) -> dict:
        """The ``-f json`` document."""
        dist, rot = self.distance, self.rotation
        worst = int(np.argmax(dist))
        orientation = (
            "URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll); differences wrapped to (-pi, pi]; "
            "within 1 deg of pitch +-90 deg: the rpy of the difference rotation R_ref^T R_model"
            if self.orientation
            else "not measured: the reference is points alone; position errors only"
        )
        return {
            "format": FORMAT,
            "generator": f"baxter-dh {__version__}",
            "formula": "(5): delta = model - reference",
            "orientation": orientation,
            "points": not self.orientation,
            "near_singular": self.near_singular if self.orientation else None,
            "model": self.model,
            "reference": self.reference,
            "chain": self.chain,
            "source": self.source,
            "frame": self.frame,
            "configurations": self.configurations,
            "samples": self.samples,
            "labels": list(LABELS),
            "units": list(UNITS),
            "max": [_number(v) for v in self.max],
            "mean": [_number(v) for v in self.mean],
            "mean_abs": [_number(v) for v in self.mean_abs],
            "max_position_mm": float(dist.max() * 1e3),
            "mean_position_mm": float(dist.mean() * 1e3),
            "max_orientation_mrad": _number(rot.max() * 1e3),
            "mean_orientation_mrad": _number(rot.mean() * 1e3),
            "worst": {
                "index": worst,
                "q": [float(v) for v in self.q[worst]],
                "variables": list(self.variables),
            },
        }


def _number(v) -> float | None:
    """A JSON number, or null for what was not computed (orientation of points alone)."""
    return None if np.isnan(v) else float(v)


# --- the frames ------------------------------------------------------------------------


def fixed_transform(urdf, from_link: str, to_link: str) -> np.ndarray:
    """Pose of ``to_link`` in ``from_link``, through fixed joints only (ChainError otherwise)."""
    tree = chain_mod.Tree(urdf)
    tree.require(from_link)
    tree.require(to_link)
    up_from, up_to = tree.path(tree.root, from_link), tree.path(tree.root, to_link)
    common = 0
    while common < min(len(up_from), len(up_to)) and up_from[common] is up_to[common]:
        common += 1

    def pose(joints):
        t = np.eye(4)
        for j in joints:
            if j.type != "fixed":
                raise ChainError(
                    f"links '{from_link}' and '{to_link}' are joined by the moving joint '{j.name}': "
                    f"the frames of a comparison must be fixed to each other"
                )
            t = t @ chain_mod.urdf_origin(j)
        return t

    return tf.inverse(pose(up_from[common:])) @ pose(up_to[common:])


def table_q(table: dh.DHModel, chain, q: np.ndarray) -> np.ndarray:
    """Values for every row of ``table`` from the chain's variables: by joint name, else one to one."""
    names = [r.joint for r in table.rows]
    if names == [j.name for j in chain.joints]:
        return chain.expand(q)
    if len(names) == len(chain.variables) and all(r.mimic is None for r in table.rows):
        return q
    raise InputError(
        f"the table has {len(names)} rows ({', '.join(names)}); the chain {chain.base_link} -> "
        f"{chain.tip_link} has the joints {', '.join(j.name for j in chain.joints)}"
    )


def resolve_table(spec, side: str | None, convention: str, like: dh.DHModel) -> tuple[dh.DHModel, dict]:
    """(model, description) of ``--dh``: a built-in name, a JSON or CSV file, or a DHModel."""
    if isinstance(spec, dh.DHModel):
        return spec, {"label": "table", "convention": spec.convention}
    text = str(spec)
    if references.is_reference(text):
        model = references.get(text, side)
        return model, {"label": text, "description": references.DESCRIPTIONS[text], "convention": "standard"}
    if not text.lower().endswith((".json", ".csv")):
        if not Path(text).is_file():
            raise InputError(
                f"--dh {text}: neither a built-in table ({', '.join(references.NAMES)}) nor a .json/.csv file"
            )
    model = tables.read(text, convention, like)
    return model, {"label": text, "convention": model.convention, **_calibrated(text)}


def _calibrated(path: str) -> dict:
    """{"calibrated": True} for a JSON table ``calibrate`` wrote: its base is the measurement
    frame's, so measured poses compare with it in its own frame."""
    if not path.lower().endswith(".json"):
        return {}
    import json

    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError):  # tables.read read it: this cannot fail after it
        return {}
    return {"calibrated": True} if isinstance(doc, dict) and isinstance(doc.get("calibration"), dict) else {}


def _csv(table) -> bool:
    return not isinstance(table, dh.DHModel) and str(table).lower().endswith(".csv")


def _row_gap(table: dh.DHModel, like: dh.DHModel) -> float:
    """How far a table's rows are from a derived model's (inf where they do not pair up)."""
    if [r.joint for r in table.rows] != [r.joint for r in like.rows]:
        return float("inf")
    keys = ("theta", "d", "a", "alpha", "offset")
    pairs = zip(table.rows, like.rows, strict=True)
    return max(abs(getattr(r, k) - getattr(m, k)) for r, m in pairs for k in keys)


@dataclass(frozen=True)
class Setup:
    """A loaded chain with everything a comparison or a drawing needs."""

    source: object
    urdf: object
    chain: object
    chain_name: str | None
    side: str | None
    derived: dh.DHModel  # the exact DH table the tool derives for this chain
    alternative: dh.DHModel | None = None  # the same in the other frame placement
    notices: tuple[str, ...] = ()  # one line per kind of rounded angle made exact (never silently)
    poses: dict[str, tuple[float, ...]] = field(default_factory=dict)  # the SRDF's named poses


def setup(input=None, request=None, *, stdin_text=None, **fields):
    """Load the description and extract the chain (the same selection rules as ``convert``).

    The chain is the one ``convert`` solves: rounded angles made exact unless ``exact``.
    ``request`` (an ``api.Request``, or its fields as keywords): the chain, convention, placement;
    its ``srdf`` (or the bundled Baxter's own) gives the named poses and chains.
    """
    from baxter_dh_cli import api
    from baxter_dh_cli.model import numbers
    from baxter_dh_cli.source import load
    from baxter_dh_cli.source import srdf as srdf_mod

    r = api.request_of(request, **fields)
    source, urdf = load.load_and_parse(
        input, r.args, r.package_paths, stdin_text=stdin_text, sandbox=r.sandbox
    )
    described = api.srdf_of(r.srdf, bundled=input is None and stdin_text is None)
    with api.naming(source.label):
        chains = None if described is None else described.chains
        name, b, t = api.select_chain(urdf, r.chain, r.base, r.tip, chains)
        written, the_chain, rounding = api.solve_chain(urdf, b, t, r.exact)
        derived = numbers.written(dh.solve(the_chain, r.convention, r.placement))
        notices: tuple[str, ...] = ()
        if rounding is not None:  # compared with the URDF as meant, not as written: say so
            from baxter_dh_cli.model import idealise, verify

            distance = verify.check(written, derived, samples=r.samples, seed=r.seed, tolerance=r.tolerance)
            notices = tuple(idealise.notices(rounding, distance))
        # A CSV table has no base or tool: they come from whichever placement its rows are.
        other = "joint" if r.placement == "conventional" else "conventional"
        alternative = numbers.written(dh.solve(the_chain, r.convention, other))
    side = references.side_of(name, the_chain.base_link, the_chain.tip_link)
    named: dict[str, tuple[float, ...]] = {}
    if described is not None:
        named, skipped = srdf_mod.poses(described, the_chain.variables)
        notices += tuple(skipped)
    return Setup(source, urdf, the_chain, name, side, derived, alternative, notices, named)


TRAJECTORIES = ("random", "tuck-untuck")


def configurations(
    s: Setup, kind: str = "random", samples: int = defaults.SAMPLES, seed: int = 0, steps: int = 50
):
    """(q, description): ``random``, ``tuck-untuck``, named poses joined by commas (``home,up,home``:
    linear in joint space, ``steps`` per segment) or a joint-angle CSV file."""
    variables = s.chain.variables
    if kind == "random":
        return trajectory.random(s.chain, samples, seed), {"kind": "random", "seed": seed}
    if kind == "tuck-untuck":
        return trajectory.tuck_untuck(variables, s.side, steps), {"kind": "tuck-untuck", "steps": steps}
    known = trajectory.known_poses(s.poses, s.side)
    names = [n.strip() for n in kind.split(",")]
    if not Path(kind).exists() and len(names) > 1:
        for n in names:
            if n not in known:
                raise InputError(f"--trajectory {kind}: unknown pose '{n}'; known: {', '.join(known)}")
        q = trajectory.through(names, variables, s.side, steps, s.poses)
        return q, {"kind": "poses", "poses": names, "steps": steps}
    if not Path(kind).exists():  # most likely a misspelt built-in name (``-t tuck``)
        raise InputError(
            f"--trajectory {kind}: no such file; the built-in trajectories are {', '.join(TRAJECTORIES)}, "
            f"or named poses joined by commas ({', '.join(known)})"
        )
    return trajectory.read_joints(kind, variables), {"kind": "file", "path": str(kind)}


def run(
    s: Setup,
    table=None,
    *,
    convention: str = "standard",
    q: np.ndarray | None = None,
    configurations_info: dict | None = None,
    measured: str | None = None,
    frame: str | None = None,
) -> Result:
    """Formula (5) for a loaded chain: the table (or, with ``measured``, the table or the URDF)."""
    ch = s.chain
    model_table, model_info = (None, None)
    if table is not None:
        model_table, model_info = resolve_table(table, s.side, convention, s.derived)
        if s.alternative is not None and _csv(table):  # rows of the other placement: its base, tool
            other, _ = resolve_table(table, s.side, convention, s.alternative)
            if _row_gap(other, s.alternative) < _row_gap(model_table, s.derived):
                model_table = other
        if model_table.tip_link and model_table.tip_link != ch.tip_link:
            raise ChainError(
                f"--dh {model_info['label']} ends at '{model_table.tip_link}', the chain at '{ch.tip_link}': "
                f"choose the chain with --tip {model_table.tip_link}"
            )
    if measured is None and model_table is None:
        raise InputError("nothing to compare: give --dh TABLE, --measured FILE.csv, or both")

    if measured is not None:
        data = trajectory.read_measured(measured, ch.variables, points=True)
        q, configurations_info = data.q, {"kind": "measured", "path": str(measured)}
        if not (model_info is not None and model_info.get("calibrated")):
            frame = frame or chain_mod.Tree(s.urdf).root
    elif q is None:
        raise InputError("no configurations")
    table_link = (model_table.base_link or ch.base_link) if model_table is not None else ch.base_link
    if measured is not None and model_info is not None and model_info.get("calibrated") and frame is None:
        frame = table_link  # a calibrated table maps the measurement frame: the log's own
    frame = frame or table_link
    urdf_poses = fixed_transform(s.urdf, frame, ch.base_link) @ kinematics.chain_fk(ch, ch.expand(q))
    urdf_info = {
        "label": "URDF",
        "description": f"{s.source.label}: {ch.base_link} -> {ch.tip_link}",
    }
    if model_table is not None:
        model_poses = fixed_transform(s.urdf, frame, table_link) @ kinematics.dh_fk(
            model_table, table_q(model_table, ch, q)
        )
        model_info = {**model_info, "base_link": table_link, "tip_link": model_table.tip_link or ch.tip_link}
    else:
        model_poses, model_info = urdf_poses, urdf_info
    if measured is not None:
        what = "poses" if data.orientation else "points"
        reference_poses = data.poses
        reference_info = {
            "label": "measured",
            "description": f"{measured}: {what} of {ch.tip_link} in {frame}",
        }
    else:
        reference_poses, reference_info = urdf_poses, urdf_info
    return Result(
        q=np.asarray(q, dtype=float),
        model_poses=np.asarray(model_poses),
        reference_poses=np.asarray(reference_poses),
        frame=frame,
        model=model_info,
        reference=reference_info,
        chain={"robot": ch.robot, "name": s.chain_name, "base_link": ch.base_link, "tip_link": ch.tip_link},
        configurations=configurations_info or {"kind": "given"},
        source={
            "path": s.source.label,
            "sha256": s.source.sha256,
            "xacro_args": dict(sorted(s.source.args.items())),
        },
        variables=tuple(ch.variables),
        notices=tuple(getattr(s, "notices", ())),
        orientation=measured is None or data.orientation,
    )


def compare(
    input=None,
    request=None,
    *,
    dh_table=None,
    measured=None,
    trajectory_kind="random",
    steps=50,
    frame=None,
    stdin_text=None,
    poses=None,
    **fields,
) -> Result:
    """The whole comparison in one call, as ``baxter-dh compare`` runs it.

    ``request`` (an ``api.Request``, or its fields as keywords): the chain, convention,
    placement, samples and seed. ``measured`` brings its own configurations:
    ``trajectory_kind`` stays "random" with it. ``poses``: the configurations are these (``--pose``:
    zero, a named pose of the SRDF or Baxter's, or values q1,...,qn).
    """
    from baxter_dh_cli import api

    r = api.request_of(request, **fields)
    if measured is not None and trajectory_kind != "random":
        raise InputError("--measured brings its own configurations; leave out --trajectory")
    if poses and (measured is not None or trajectory_kind != "random"):
        raise InputError("--pose gives the configurations: leave out --measured and --trajectory")
    s = setup(input, r, stdin_text=stdin_text)
    if poses:
        q = np.array([trajectory.parse_q(p, s.chain.variables, s.side, named=s.poses) for p in poses])
        info = {"kind": "poses", "poses": list(poses)}
    elif measured is not None:
        q, info = None, None
    else:
        q, info = configurations(s, trajectory_kind, r.samples, r.seed, steps)
    return run(
        s, dh_table, convention=r.convention, q=q, configurations_info=info, measured=measured, frame=frame
    )
