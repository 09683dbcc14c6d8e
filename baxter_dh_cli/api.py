"""``convert()``: the whole pipeline in one call, as the CLI runs it.

A description's xacro expressions run under an audit hook (``xacro_sandbox``), in the child
process that expands the xacro (``xacro_limits.Child``); where no child can be forked, the first
expression installs it in the calling process for good (Python cannot remove one), and it
refuses nothing outside an expression's evaluation, in any thread.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from baxter_dh_cli.errors import ChainError, DHError
from baxter_dh_cli.model import chain as chain_mod
from baxter_dh_cli.model import conditioning as conditioning_mod
from baxter_dh_cli.model import dh, idealise, numbers, verify
from baxter_dh_cli.source import load, srdf, urdfcheck
from baxter_dh_cli.tables import presets

if TYPE_CHECKING:
    import yourdfpy

    from baxter_dh_cli.model.dynamics import DynamicsReport
    from baxter_dh_cli.model.inertia import Bodies, Inertial
    from baxter_dh_cli.source.sandbox import Sandbox

Vector3 = tuple[float, float, float]


@dataclass(frozen=True, slots=True)
class Conversion:
    """Everything one conversion produced."""

    source: load.Source
    chain: chain_mod.Chain
    chain_name: str | None  # the preset name, where one was used
    model: dh.DHModel
    report: verify.Report | None
    dynamics: Dynamics | None = None
    placement: str = "conventional"  # dh.PLACEMENTS
    idealisation: Idealisation | None = None  # rounded angles made exact (None: as written)
    # Pairs of rows whose exact d are long because their axes are nearly parallel.
    conditioning: tuple[conditioning_mod.IllConditioned, ...] = ()
    poses: dict[str, tuple[float, ...]] | None = None  # named poses (SRDF), values in variables order
    pose_notices: tuple[str, ...] = ()  # SRDF states skipped: they lack a chain joint
    calibration: dict | None = None  # the JSON calibration block, for a calibrated chain

    @property
    def notices(self) -> tuple[str, ...]:
        """The rounded angles made exact, the ill-conditioned rows (empty when there are none)."""
        ideal = () if self.idealisation is None else self.idealisation.notices
        return tuple(ideal) + tuple(conditioning_mod.notices(self.conditioning)) + self.pose_notices

    @property
    def warnings(self) -> tuple[str, ...]:
        """What a user must see even when quiet: unknown xacro arguments, defects off the chain."""
        return tuple(self.source.notices) + tuple(self.chain.warnings)


@dataclass(frozen=True, slots=True)
class Idealisation:
    """What recognising rounded angles changed: the chain was solved with them exact."""

    rounding: idealise.Rounding  # joint -> angle moved
    written_chain: chain_mod.Chain  # the chain as the URDF writes it
    distance: verify.Report  # the table against the URDF as written, as the verification measures
    bound: tuple[float, float]  # (m, rad) the distance may be at most (idealise.bound)
    notices: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class Dynamics:
    """Mass properties per DH row (in DH frame i) and what the merge says about them."""

    inertials: tuple[Inertial, ...]  # per row, in the row's DH frame
    bodies: Bodies  # URDF-frame bodies, base body, members, massless, notes
    report: DynamicsReport | None = None  # when verified
    gravity: Vector3 | None = None  # m/s², in the chain's base frame


def dynamics_of(
    urdf: yourdfpy.URDF, chain: chain_mod.Chain, model: dh.DHModel, gravity: Sequence[float] | None = None
) -> Dynamics:
    """The DH model's inertial parameters (every link rigidly attached merged in), and gravity
    (given in the URDF root frame, default 0,0,-9.81) carried into the chain's base frame."""
    from baxter_dh_cli.model import dynamics, inertia

    found = inertia.bodies(urdf, chain)
    g = dynamics.gravity_in_base(urdf, chain, dynamics.GRAVITY if gravity is None else gravity)
    gx, gy, gz = (float(v) for v in g)
    return Dynamics(inertia.in_dh_frames(chain, model, found), found, None, (gx, gy, gz))


@contextlib.contextmanager
def naming(label: str) -> Iterator[None]:
    """Chain and DH errors name the file, as every other error does."""
    try:
        yield
    except (ChainError, DHError) as e:
        raise type(e)(f"{label}: {e}") from None


def select_chain(
    urdf: yourdfpy.URDF,
    chain_name: str | None = None,
    base: str | None = None,
    tip: str | None = None,
    srdf_chains: dict[str, tuple[str, str]] | None = None,
) -> tuple[str | None, str | None, str | None]:
    """(name, base, tip) from --chain or --base/--tip, with a known robot's default; an SRDF's
    groups with a <chain> (``srdf_chains``) are named chains too."""
    robot = urdf.robot
    links = [link.name for link in robot.links]
    if chain_name is not None:
        if base is not None or tip is not None:
            raise ChainError("--chain cannot be combined with --base/--tip")
        if srdf_chains and chain_name in srdf_chains:
            return (chain_name, *srdf_chains[chain_name])
        b, t = presets.resolve(robot.name, links, chain_name)
        return chain_name, b, t
    if base is None and tip is None:
        found = presets.default(robot.name, links)
        if found is not None:
            return found
    return None, base, tip


@dataclass(frozen=True, slots=True)
class Request:
    """What a conversion is asked for: which chain of which description, solved and verified how.

    ``convert``, ``convert_chain`` and ``analysis.compare`` take one, or its fields as keywords
    (``convert(path, samples=50)``), which replace the request's.
    """

    args: dict[str, str] | None = None  # xacro NAME:=VALUE
    package_paths: Sequence[str] = ()
    chain: str | None = None  # a named chain (--chain), or base and tip
    base: str | None = None
    tip: str | None = None
    convention: str = "standard"  # or "modified"
    placement: str = "conventional"  # dh.PLACEMENTS
    exact: bool = False  # keep rounded angles as written (no idealisation, docs/solver.md)
    samples: int = verify.DEFAULT_SAMPLES
    seed: int = 0
    tolerance: float = verify.DEFAULT_TOLERANCE  # m and rad
    verify_model: bool = True
    verify_dynamics: bool = False
    gravity: Sequence[float] | None = None  # in the URDF root frame; None: 0, 0, -9.81
    dynamics_tolerance: float | None = None  # N·m; None: dynamics.DEFAULT_TOLERANCE
    sandbox: Sandbox | None = None  # what the description may read; None: the default sandbox
    srdf: str | os.PathLike[str] | None = None  # MoveIt SRDF: named poses and chains (--srdf)


def request_of(request: Request | None = None, **fields: Any) -> Request:
    """``request`` (default: every default) with ``fields`` replaced; TypeError for an unknown one."""
    unknown = sorted(set(fields) - {f.name for f in dataclasses.fields(Request)})
    if unknown:
        raise TypeError(f"unknown conversion option(s): {', '.join(unknown)}")
    return dataclasses.replace(request or Request(), **fields)


def convert(
    input: str | os.PathLike[str] | None = None,
    request: Request | None = None,
    *,
    stdin_text: str | None = None,
    **fields: Any,
) -> Conversion:
    """Load, extract, solve and verify one chain; raises ConversionError subclasses.

    ``request`` (or its fields as keywords) says which chain and how (``Request``).
    Expanding xacro installs the expression sandbox's audit hook in the expansion's child
    process (in this one only where no child can be forked; see the module docstring).
    """
    r = request_of(request, **fields)
    source, urdf = load.load_and_parse(
        input, r.args, r.package_paths, stdin_text=stdin_text, sandbox=r.sandbox
    )
    described = srdf_of(r.srdf, bundled=input is None)
    with naming(source.label):
        chains = None if described is None else described.chains
        name, b, t = select_chain(urdf, r.chain, r.base, r.tip, chains)
    return with_poses(convert_chain(source, urdf, b, t, r, chain_name=name), described)


def srdf_of(path: str | os.PathLike[str] | None, bundled: bool = False) -> srdf.SRDF | None:
    """The SRDF given (--srdf), or the bundled Baxter's for the bundled description, or None."""
    if path is not None:
        return srdf.read(path)
    return srdf.read(srdf.BUNDLED_BAXTER) if bundled else None


def with_poses(conv: Conversion, described: srdf.SRDF | None) -> Conversion:
    """The conversion with the SRDF's named poses of its chain (values in variables order)."""
    if described is None:
        return conv
    poses, notices = srdf.poses(described, conv.model.variables)
    return dataclasses.replace(conv, poses=poses, pose_notices=tuple(notices))


def convert_chain(
    source: load.Source,
    urdf: yourdfpy.URDF,
    base: str | None,
    tip: str | None,
    request: Request | None = None,
    *,
    chain_name: str | None = None,
    timings: dict[str, float] | None = None,
    **fields: Any,
) -> Conversion:
    """Extract, solve and verify the chain ``base`` -> ``tip`` of a parsed description.

    A verification above its tolerance is in the reports, not raised (``verify.require``).
    ``request`` (or its fields as keywords) says how; its chain selection is ``base``/``tip``.
    ``timings``, if given, gets the seconds of each stage: solve, verify, dynamics.
    """
    r = request_of(request, **fields)
    clock = [time.perf_counter()]

    def lap(stage: str) -> None:
        now = time.perf_counter()
        if timings is not None:
            timings[stage] = now - clock[0]
        clock[0] = now

    with naming(source.label):
        written, solved, rounding = solve_chain(urdf, base, tip, r.exact)
        model = numbers.written(dh.solve(solved, r.convention, r.placement))
        _refuse_far(model, r.exact)
    lap("solve")
    report, idealisation, the_chain = None, None, written
    if rounding is not None:  # rounded angles made exact: verified against the idealised chain
        the_chain = solved
        # The distance from the URDF as written on the verification's configurations, in the
        # same pass (one draw, one DH product for both).
        chains = [solved, written] if r.verify_model else [written]
        found = verify.check_each(chains, model, samples=r.samples, seed=r.seed, tolerance=r.tolerance)
        distance = found[-1]
        report = found[0] if r.verify_model else None
        idealisation = Idealisation(
            rounding,
            written,
            distance,
            idealise.bound(rounding, written),
            tuple(idealise.notices(rounding, distance)),
        )
    elif r.verify_model:
        report = verify.check(the_chain, model, samples=r.samples, seed=r.seed, tolerance=r.tolerance)
    lap("verify")
    with naming(source.label):  # (a mimic coupling off the chain that overflows, say)
        dyn = dynamics_of(urdf, the_chain, model, r.gravity)
    if r.verify_dynamics:
        from baxter_dh_cli.model import dynamics

        dyn_report = dynamics.check(
            urdf,
            the_chain,
            model,
            samples=r.samples,
            seed=r.seed,
            gravity=dynamics.GRAVITY if r.gravity is None else r.gravity,
            tolerance=dynamics.DEFAULT_TOLERANCE if r.dynamics_tolerance is None else r.dynamics_tolerance,
        )
        dyn = Dynamics(dyn.inertials, dyn.bodies, dyn_report, dyn.gravity)
    lap("dynamics")
    ill = conditioning_mod.ill_conditioned(the_chain, model)
    return Conversion(source, the_chain, chain_name, model, report, dyn, r.placement, idealisation, ill)


def convert_given_chain(
    source: load.Source,
    urdf: yourdfpy.URDF,
    the_chain: chain_mod.Chain,
    request: Request | None = None,
    *,
    chain_name: str | None = None,
    calibration: dict | None = None,
    near: chain_mod.Chain | None = None,
    **fields: Any,
) -> Conversion:
    """Solve and verify a chain made elsewhere (a calibrated one), exactly as given: no
    rounded angle is idealised (its numbers are fitted, not written by a person). ``near``: the
    chain it was made from (the nominal one), whose table's frame directions it keeps."""
    r = request_of(request, **fields)
    with naming(source.label):
        reference = None if near is None else dh.solve(near, r.convention, r.placement)
        model = numbers.written(dh.solve(the_chain, r.convention, r.placement, near=reference))
        _refuse_far(model)
    report = None
    if r.verify_model:
        report = verify.check(the_chain, model, samples=r.samples, seed=r.seed, tolerance=r.tolerance)
    with naming(source.label):
        dyn = dynamics_of(urdf, the_chain, model, r.gravity)
    ill = conditioning_mod.ill_conditioned(the_chain, model)
    return Conversion(
        source, the_chain, chain_name, model, report, dyn, r.placement, None, ill, calibration=calibration
    )


def solve_chain(
    urdf: yourdfpy.URDF, base: str | None, tip: str | None, exact: bool = False
) -> tuple[chain_mod.Chain, chain_mod.Chain, idealise.Rounding | None]:
    """(chain as written, chain to solve, idealise.Rounding or None).

    Rounded angles are made exact unless ``exact``; the Rounding is returned where that changed
    the chain beyond float noise (cos(pi/2) = 6e-17 is cleaned without a notice: the table then
    comes from the cleaned chain and is verified against the one as written).
    """
    if exact:
        written = chain_mod.extract(urdf, base, tip)
        return written, written, None
    rounding = idealise.Rounding(urdfcheck.written(urdf))
    cleaned = chain_mod.extract(urdf, base, tip, ideal=rounding)
    # Where angles were idealised, the chain as written is only verified against: the solver
    # never looks at its attached links (without a rounding it is the conversion's chain).
    written = chain_mod.extract(urdf, base, tip, frames=not rounding.changed)
    return written, cleaned, (rounding if rounding.changed else None)


def _refuse_far(model: dh.DHModel, exact: bool = True) -> None:
    """No table carries a length the input check would refuse (a rounded angle kept --exact, or
    axes written nearly parallel on purpose: a calibration a few 1e-7 rad off)."""
    from baxter_dh_cli.source.urdfcheck import MAX_GEOMETRY

    hint = (
        "leave out --exact"
        if exact
        else "the axes are written so (not rounding); use the URDF itself or -f rtb-python-ets"
    )

    for row in model.rows:
        for key in ("d", "a", "offset"):
            value = getattr(row, key)
            if key == "offset" and row.type == "revolute":
                continue
            if abs(value) > MAX_GEOMETRY:
                raise DHError(
                    f"joint '{row.joint}': the exact table needs {key} = {value:.6g} m, beyond the "
                    f"{MAX_GEOMETRY:g} m a description may hold (nearly parallel axes); {hint}"
                )
    for key in ("base", "tool"):
        far = float(abs(getattr(model, key)[:3, 3]).max())
        if far > MAX_GEOMETRY:
            raise DHError(
                f"the exact table's {key} lies {far:.6g} m away, beyond the {MAX_GEOMETRY:g} m a "
                f"description may hold (nearly parallel axes); {hint}"
            )
