"""Identification: which parameters the measurements determine, the fit, and its validation.

1. Start: the measurement frame and the marker from the nominal chain (a rigid fit of the
   measured positions, then of the marker; alternated a few times).
2. Identifiable set: a rank-revealing (Gram–Schmidt, QR) selection on the column-normalised
   Jacobian, in a fixed order (encoder offsets, measurement frame, marker, joint origins), first
   on many random configurations (what no measurement of this kind can separate), then on the
   logged ones (what these poses do not determine). The rest are held at nominal.
3. Fit: scipy.optimize.least_squares on the identifiable parameters, Levenberg–Marquardt with
   the analytic Jacobian (trust region with a robust ``loss``).
4. Report: residuals before (the nominal chain with its best frame and marker) and after,
   standard deviations from the Jacobian and the residual variance, the condition number,
   outlying poses, and the error on poses held out of the fit (k-fold cross-validation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from baxter_dh_cli.calibration import errormodel
from baxter_dh_cli.calibration.log import Log, check_joint_units, check_position_units
from baxter_dh_cli.errors import CalibrationError
from baxter_dh_cli.model import kinematics

STRUCTURE_TOL = 1e-8  # relative residual of a normalised column: exactly dependent on others
DATA_TOL = 1e-4  # on the logged poses: not determined by them
# Condition number above which the poses are said to be badly spread: well spread logs of the
# tested arms give 4 to 30 with poses, 15 to 90 with points; joints moved 3° about one pose, 300.
BADLY_SPREAD = 200.0
OUTLIER = 4.0  # a pose whose error exceeds this many times the median is reported
LOSSES = ("linear", "soft_l1", "huber", "cauchy", "arctan")
STRUCTURE_POSES = 120


@dataclass(frozen=True)
class Options:
    measurement_frame: np.ndarray | None = None  # known: 4x4
    marker: np.ndarray | None = None  # known: 4x4
    loss: str = "linear"
    folds: int = 5
    max_residual: float = 1.0  # mm and mrad RMS after the fit, beyond which the fit is refused
    seed: int = 0
    max_evaluations: int | None = None  # of the residuals in the fit (None: scipy's default, 100 n)


@dataclass(frozen=True)
class Errors:
    """Residual statistics: RMS and max of the per-pose position (mm) and orientation (mrad)."""

    rms_mm: float
    max_mm: float
    rms_mrad: float | None
    max_mrad: float | None

    @staticmethod
    def of(res: np.ndarray, points: bool) -> Errors:
        pos = np.linalg.norm(res[:, :3], axis=1)
        rot = None if points else np.linalg.norm(res[:, 3:], axis=1)
        return Errors(
            float(np.sqrt(np.mean(pos**2))),
            float(pos.max()),
            None if rot is None else float(np.sqrt(np.mean(rot**2))),
            None if rot is None else float(rot.max()),
        )


@dataclass(frozen=True)
class Result:
    """A calibration: the model, the solution, and what is known about it."""

    model: errormodel.Model
    x: np.ndarray  # every parameter (held ones 0)
    identified: tuple[int, ...]  # indices into model.parameters
    std: np.ndarray  # per identified parameter
    unidentifiable: tuple[tuple[int, str], ...]  # (index, reason)
    condition: float
    before: Errors
    after: Errors
    validation: dict | None
    residual_before: np.ndarray  # (N, 3|6), mm and mrad
    residual_after: np.ndarray
    held_out: np.ndarray | None  # (N, 3|6): each pose's residual from the fold that left it out
    outliers: tuple[dict, ...]
    notices: tuple[str, ...] = field(default=())
    poses: int = 0
    iterations: int = 0

    @property
    def chain(self):
        """The calibrated chain (measurement frame -> measured frame)."""
        return self.model.corrected(self.x)


def calibrate(chain, log: Log, options: Options | None = None) -> Result:
    """Identify the chain's corrections, the measurement frame and the marker from ``log``."""
    opts = options or Options()
    if opts.loss not in LOSSES:
        raise CalibrationError(f"--loss {opts.loss}: use one of {', '.join(LOSSES)}")
    check_joint_units(log, chain)
    q = chain.expand(log.q)
    nominal = kinematics.chain_fk(chain, q)
    marker_guess = np.eye(4) if opts.marker is None else opts.marker
    check_position_units(log, nominal @ marker_guess)
    frame0, marker0 = start(nominal, log.poses, log.points, opts.measurement_frame, opts.marker)
    model = errormodel.Model(
        chain,
        log.points,
        frame0,
        marker0,
        known_frame=opts.measurement_frame is not None,
        known_marker=opts.marker is not None,
    )
    zero = np.zeros(model.size)
    # What no measurement of this kind separates: on many random configurations.
    from baxter_dh_cli.model import verify

    sample = chain.expand(verify.configurations(chain, STRUCTURE_POSES, opts.seed + 1)[1:])
    structural = independent(model.jacobian(zero, sample), range(model.size), STRUCTURE_TOL)
    unidentifiable = [(k, _reason(model, k)) for k in range(model.size) if k not in structural]
    needed = len(structural) // model.width + 1
    kind = "points" if log.points else "poses"
    if log.count < needed:
        raise CalibrationError(
            f"{log.path}: {log.count} {kind}; the {len(structural)} parameters {kind} identify on this "
            f"chain need at least {needed} (3 to 5 times as many for a fit above the noise)"
        )
    # What these poses do not determine.
    data = independent(model.jacobian(zero, q, log.poses), structural, DATA_TOL)
    notices = []
    for k in structural:
        if k not in data:
            unidentifiable.append((k, "not determined by these poses"))
    if len(data) < len(structural):
        notices.append(
            f"{len(structural) - len(data)} parameter(s) not determined by these poses (held at nominal): "
            f"move every joint over its range"
        )
    identified = tuple(data)
    cols = np.array(identified)
    before_x = _fit_frames(model, q, log.poses, identified)
    residual_before = model.residuals(before_x, q, log.poses)
    x, solution = _solve(model, q, log.poses, cols, np.zeros(len(cols)), opts, opts.max_evaluations)
    if solution.status <= 0:
        if opts.max_evaluations is not None:  # scipy counts an evaluation or two past the limit
            stopped = f"stopped at --max-evaluations {opts.max_evaluations} (raise it)"
        else:
            stopped = f"stopped after {solution.nfev} evaluations"
        raise CalibrationError(
            f"{log.path}: the fit did not converge ({stopped}): a wrong chain, swapped columns, "
            f"or poses that do not belong together"
        )
    residual_after = model.residuals(x, q, log.poses)
    after = Errors.of(residual_after, log.points)
    worst = max(after.rms_mm, after.rms_mrad or 0.0)
    if worst > opts.max_residual:
        raise CalibrationError(
            f"{log.path}: after the fit the residual is {after.rms_mm:.3g} mm"
            + ("" if after.rms_mrad is None else f", {after.rms_mrad:.3g} mrad")
            + f" RMS, far above a tracker's noise (--max-residual {opts.max_residual:g}): a wrong "
            f"chain, a wrong unit, or swapped columns?"
        )
    jac = model.jacobian(x, q, log.poses)[:, cols]
    dof = jac.shape[0] - len(cols)
    variance = float(np.sum(residual_after**2) / dof) if dof > 0 else float("nan")
    normal = jac.T @ jac
    scale = np.sqrt(np.diag(normal))
    # Singular values of the column-normalised Jacobian from its normal matrix (small: p x p;
    # a tall SVD would wake every BLAS thread for a few hundred rows).
    eigen = np.linalg.eigvalsh(normal / np.outer(scale, scale))
    condition = float(np.sqrt(eigen[-1] / max(eigen[0], eigen[-1] * 1e-32)))
    inverse = np.linalg.pinv(normal)
    std = np.sqrt(np.maximum(np.diag(inverse), 0.0) * variance)
    if condition > BADLY_SPREAD:
        notices.append(
            f"the poses are badly spread (condition number {condition:.3g}): spread the joints over "
            f"their range and the tip over the workspace"
        )
    if log.count < 3 * needed:
        notices.append(
            f"{log.count} {kind}: few for {len(cols)} parameters "
            f"({3 * needed} or more give a fit robust to noise)"
        )
    held_out, validation = _validate(model, q, log, cols, x[cols], opts, needed)
    if validation is None and opts.folds:
        notices.append(f"too few {kind} for {opts.folds}-fold validation (each fold needs {needed} to fit)")
    return Result(
        model=model,
        x=x,
        identified=identified,
        std=std,
        unidentifiable=tuple(sorted(unidentifiable)),
        condition=condition,
        before=Errors.of(residual_before, log.points),
        after=after,
        validation=validation,
        residual_before=residual_before,
        residual_after=residual_after,
        held_out=held_out,
        outliers=tuple(outliers(residual_after, log.lines)),
        notices=tuple(notices),
        poses=log.count,
        iterations=int(solution.nfev),
    )


# --- the start -----------------------------------------------------------------------------


def rigid_fit(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The rigid transform T (4x4) with b ≈ T · a for point sets (N, 3) (Kabsch)."""
    ca, cb = a.mean(axis=0), b.mean(axis=0)
    u, _, vt = np.linalg.svd((a - ca).T @ (b - cb))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    r = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = r, cb - r @ ca
    return t


def _mean_transform(ts: np.ndarray) -> np.ndarray:
    """The rigid transform nearest the mean of transforms (N, 4, 4)."""
    m = ts.mean(axis=0)
    u, _, vt = np.linalg.svd(m[:3, :3])
    out = np.eye(4)
    out[:3, :3] = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    out[:3, 3] = m[:3, 3]
    return out


def start(nominal, measured, points: bool, frame=None, marker=None) -> tuple[np.ndarray, np.ndarray]:
    """(measurement frame, marker) to start from: given ones as given, unknown ones fitted to the
    nominal chain (rigid fits alternated with the marker's least squares)."""
    from baxter_dh_cli.model import transforms as tf

    w = np.eye(4) if frame is None else np.asarray(frame, dtype=float)
    x = np.eye(4) if marker is None else np.asarray(marker, dtype=float)
    for _ in range(8):
        if frame is None:
            w = rigid_fit((nominal @ x)[:, :3, 3], measured[:, :3, 3])
        if marker is not None:
            continue
        if not points:
            x = _mean_transform(tf.inverse(w @ nominal) @ measured)
        else:  # m_k = R_w (R_k p + t_k) + t_w: linear in p (and t_w where the frame is unknown)
            rw = w[:3, :3]
            rows = np.einsum("ab,nbc->nac", rw, nominal[:, :3, :3])
            rhs = measured[:, :3, 3] - (w[:3, :3] @ nominal[:, :3, 3].T).T
            if frame is None:
                a = np.concatenate([rows, np.broadcast_to(np.eye(3), rows.shape)], axis=2).reshape(-1, 6)
                sol = np.linalg.lstsq(a, rhs.reshape(-1), rcond=None)[0]
                p = sol[:3]
            else:
                p = np.linalg.lstsq(rows.reshape(-1, 3), (rhs - w[:3, 3]).reshape(-1), rcond=None)[0]
            x = np.eye(4)
            x[:3, 3] = p
        if frame is not None:
            break
    return w, x


# --- identifiability ---------------------------------------------------------------------


def independent(jac: np.ndarray, order, tol: float) -> list[int]:
    """Columns of ``jac`` kept in ``order`` where each adds a direction (relative residual >
    ``tol`` after projecting out the kept ones): a QR with a fixed pivot order."""
    basis: list[np.ndarray] = []
    keep = []
    for k in order:
        v = jac[:, k].astype(float)
        norm = np.linalg.norm(v)
        if norm == 0.0:
            continue
        v = v / norm
        for _ in range(2):  # twice: Gram–Schmidt stays orthogonal (Kahan, Parlett)
            for b in basis:
                v = v - (b @ v) * b
        left = np.linalg.norm(v)
        if left > tol:
            basis.append(v / left)
            keep.append(k)
    return keep


def _reason(model: errormodel.Model, k: int) -> str:
    p = model.parameters[k]
    if model.points and p.block == "marker" and p.component.startswith("r"):
        return "points carry no orientation"
    return "inseparable from the parameters kept (same effect on every measurement)"


# --- the fits ----------------------------------------------------------------------------


def _solve(model, q, measured, cols, x0, opts: Options, max_nfev=None):
    from scipy.optimize import least_squares

    def full(xs):
        x = np.zeros(model.size)
        x[cols] = xs
        return x

    def fun(xs):
        return model.residuals(full(xs), q, measured).ravel()

    def jac(xs):
        return model.jacobian(full(xs), q, measured)[:, cols]

    if opts.loss == "linear":
        sol = least_squares(fun, x0, jac=jac, method="lm", max_nfev=max_nfev, xtol=1e-10, ftol=1e-10)
    else:  # a robust loss: its scale from a plain fit's residuals (3 sigma)
        plain = least_squares(fun, x0, jac=jac, method="lm", max_nfev=max_nfev)
        res = plain.fun.reshape(-1, model.width)
        sigma = 1.4826 * float(np.median(np.linalg.norm(res, axis=1))) / math.sqrt(model.width)
        sol = least_squares(
            fun,
            plain.x,
            jac=jac,
            method="trf",
            loss=opts.loss,
            f_scale=max(3 * sigma, 1e-9),
            max_nfev=max_nfev,
        )
    return full(sol.x), sol


def _fit_frames(model, q, measured, identified) -> np.ndarray:
    """The nominal chain with its best measurement frame and marker: the residual 'before'."""
    frames = np.array([k for k in identified if model.parameters[k].kind == "frame"], dtype=int)
    if not frames.size:
        return np.zeros(model.size)
    x, _ = _solve(model, q, measured, frames, np.zeros(frames.size), Options())
    return x


def _validate(model, q, log: Log, cols, xs, opts: Options, needed: int):
    """k-fold cross-validation: each pose's residual from a fit that left it out."""
    k = opts.folds
    if k < 2 or log.count - math.ceil(log.count / k) < needed:
        return None, None
    order = np.random.default_rng(opts.seed).permutation(log.count)
    fold = np.empty(log.count, dtype=int)
    fold[order] = np.arange(log.count) % k
    held = np.zeros((log.count, model.width))
    for f in range(k):
        train, test = fold != f, fold == f
        x, _ = _solve(model, q[train], log.poses[train], cols, xs, opts)
        held[test] = model.residuals(x, q[test], log.poses[test])
    errors = Errors.of(held, log.points)
    return held, {
        "method": f"{k}-fold cross-validation",
        "folds": k,
        "rms_mm": errors.rms_mm,
        "max_mm": errors.max_mm,
        "rms_mrad": errors.rms_mrad,
        "max_mrad": errors.max_mrad,
    }


def outliers(res: np.ndarray, lines) -> list[dict]:
    """Poses whose error is far above the others' (OUTLIER times the median), with their CSV line."""
    error = np.linalg.norm(res, axis=1)
    median = float(np.median(error))
    out = []
    for i in np.flatnonzero(error > max(OUTLIER * median, 1e-9)):
        item = {"line": int(lines[i]), "position_mm": float(np.linalg.norm(res[i, :3]))}
        if res.shape[1] == 6:
            item["orientation_mrad"] = float(np.linalg.norm(res[i, 3:]))
        out.append(item)
    return out
