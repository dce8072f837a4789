"""Perspective-n-point: the pose (R, t) with image_point ~ K (R X + t) for each object point X.

EPnP (Lepetit, Moreno-Noguer, Fua, IJCV 2009) gives a closed-form start. Every object point is an
affine combination (weights "alphas") of 4 control points, 3 when the points are planar; the control
points' camera coordinates then lie in the null space of a 2N x 12 (2N x 9) linear system M, spanned
by the 1..4 eigenvectors of M^T M with the smallest eigenvalues. Their weights ("betas") follow from
control-point distances being the same in both frames: one candidate per kernel size, each polished
by Gauss–Newton on those distances, turned into a pose by absolute orientation (Horn's quaternion
method), and the one with the lowest pixel reprojection error wins.

Levenberg–Marquardt on the pixel reprojection error then refines rotation (a Rodrigues vector,
updated multiplicatively: R <- exp(delta) R) and translation; undamped Gauss–Newton steps finish
the job where cost comparisons run out of digits (the flat valley of a noisy planar pose). That is
the cost OpenCV's SOLVEPNP_ITERATIVE minimises, so on a well-posed problem both land on the same
minimum (OpenCV stops a little short of it).

Conventions: OpenCV's camera frame (x right, y down, z forward; pixel (0, 0) is the top-left
pixel's centre), no lens distortion, camera_matrix = [[fx, s, cx], [0, fy, cy], [0, 0, 1]].
Object points are in any metric unit (the vectors use MediaPipe's canonical mesh in cm); tvec comes
out in that unit. Head angles: see `head_angles_deg`.

Port: web/src/rig/pnp.ts (same steps, same names), pinned by tests/vectors/pnp.v1.json.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MIN_POINTS = 4  # a planar set (EPnP's minimum); with 3 there are up to four poses and no way to choose
# A non-planar set needs more: with 4 or 5 points M^T M has a 4- (2-) dimensional exact null space
# whose basis is arbitrary, and EPnP then lands on a wrong pose for about 1 in 6 random 4-point face
# subsets even without noise (OpenCV's EPnP: 1 in 2). OpenCV's SOLVEPNP_ITERATIVE asks the same.
MIN_POINTS_NON_PLANAR = 6
# Below this ratio of the third to the first principal spread the points are treated as planar:
# a fourth control point off such a thin slab would make the alphas (offset / spread) ill-conditioned.
PLANAR_RATIO = 1e-3
COLLINEAR_RATIO = 1e-6  # second to first principal spread: below it the roll about the line is undetermined
MAX_ITERATIONS = 50  # refinement steps in all; from an EPnP start a handful (up to ~20 for a noisy plane)
BETA_ITERATIONS = 10  # Gauss–Newton steps on the betas (OpenCV uses 5)
# Maps OpenCV's camera frame (y down, z away from the viewer) to a viewer frame (y up, z towards the
# viewer): the frame MediaPipe's canonical face is modelled in, so a frontal face has no rotation there.
FLIP_YZ = np.diag([1.0, -1.0, -1.0])


@dataclass(frozen=True)
class PnpResult:
    """rvec: Rodrigues vector of `rotation`; tvec in object units; rms over points of the pixel error."""

    rvec: np.ndarray  # (3,)
    tvec: np.ndarray  # (3,)
    rotation: np.ndarray  # (3, 3), object frame -> camera frame
    reprojection_rms_px: float
    iterations: int  # refinement steps (LM iterations, then Gauss–Newton polish); 0 for EPnP alone
    planar: bool  # the object points were solved with the planar (3 control point) EPnP


# --- rotations -----------------------------------------------------------------------------------

def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rodrigues_to_rotation(rvec) -> np.ndarray:
    """exp of a Rodrigues vector (axis times angle in radians), as cv2.Rodrigues."""
    r = np.asarray(rvec, dtype=np.float64).reshape(3)
    theta2 = float(r @ r)
    theta = math.sqrt(theta2)
    if theta < 1e-4:  # series: sin(t)/t and (1 - cos(t))/t^2 lose digits near 0
        a, b = 1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0
    else:
        a, b = math.sin(theta) / theta, (1.0 - math.cos(theta)) / theta2
    k = _skew(r)
    return np.eye(3) + a * k + b * (k @ k)


def rotation_to_rodrigues(rotation) -> np.ndarray:
    """log of a rotation matrix; stable at every angle up to pi (a head pose in OpenCV's frame is near pi)."""
    m = np.asarray(rotation, dtype=np.float64)
    w = np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])  # 2 sin(theta) axis
    cos = min(1.0, max(-1.0, (m[0, 0] + m[1, 1] + m[2, 2] - 1.0) / 2.0))
    sin = 0.5 * math.sqrt(float(w @ w))
    theta = math.atan2(sin, cos)
    if cos > 0.0:  # below pi/2 the antisymmetric part is well conditioned
        return w * (0.5 * (1.0 + theta * theta / 6.0) if sin < 1e-8 else 0.5 * theta / sin)
    # Above pi/2 sin(theta) -> 0 but the symmetric part (1 - cos) n n^T does not.
    b = 0.5 * (m + m.T) - cos * np.eye(3)
    i = int(np.argmax(np.diag(b)))
    n = b[:, i] / math.sqrt(b[i, i])
    n /= np.linalg.norm(n)
    if n @ w < 0.0:
        n = -n
    return theta * n


def rotation_from_head_angles(yaw_deg: float, pitch_deg: float, roll_deg: float) -> np.ndarray:
    """The rotation (canonical face frame -> OpenCV camera) of a head at these angles; see head_angles_deg."""
    y, p, r = (math.radians(a) for a in (yaw_deg, pitch_deg, roll_deg))
    ry = np.array([[math.cos(y), 0.0, math.sin(y)], [0.0, 1.0, 0.0], [-math.sin(y), 0.0, math.cos(y)]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(p), -math.sin(p)], [0.0, math.sin(p), math.cos(p)]])
    rz = np.array([[math.cos(r), -math.sin(r), 0.0], [math.sin(r), math.cos(r), 0.0], [0.0, 0.0, 1.0]])
    return FLIP_YZ @ ry @ rx @ rz


def head_angles_deg(rotation) -> tuple[float, float, float]:
    """Yaw, pitch, roll in degrees of a rotation from MediaPipe's canonical face frame (x to the face's
    own left, y up, z out of the face) to OpenCV's camera frame. All zero is a face looking straight
    into the camera, upright.

    The head rotation H = FLIP_YZ @ rotation (in a viewer frame: x to image right, y up, z towards the
    viewer) is decomposed as H = Ry(yaw) Rx(pitch) Rz(roll), right-handed, so:
      yaw > 0: the nose turns towards image +x (the person's own left in an unmirrored image);
      pitch > 0: the nose turns down (chin towards the chest);
      roll > 0: the head tilts counter-clockwise as seen in the image (top of the head to image left).
    """
    h = FLIP_YZ @ np.asarray(rotation, dtype=np.float64)
    yaw = math.atan2(h[0, 2], h[2, 2])
    pitch = math.asin(min(1.0, max(-1.0, -h[1, 2])))
    roll = math.atan2(h[1, 0], h[1, 1])
    return math.degrees(yaw), math.degrees(pitch), math.degrees(roll)


# --- input ---------------------------------------------------------------------------------------

def _points(value, columns: int, what: str) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be an (N, {columns}) array of numbers") from exc
    if a.ndim != 2 or a.shape[1] != columns:
        raise ValueError(f"{what} must have shape (N, {columns}), got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{what} contain NaN or infinite values")
    return a


def _camera(camera_matrix) -> np.ndarray:
    try:
        k = np.asarray(camera_matrix, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError("camera_matrix must be a 3x3 array of numbers") from exc
    if k.shape != (3, 3):
        raise ValueError(f"camera_matrix must have shape (3, 3), got {k.shape}")
    if not np.all(np.isfinite(k)):
        raise ValueError("camera_matrix contains NaN or infinite values")
    if k[1, 0] != 0 or k[2, 0] != 0 or k[2, 1] != 0 or k[2, 2] != 1:
        raise ValueError("camera_matrix must be [[fx, s, cx], [0, fy, cy], [0, 0, 1]]")
    if k[0, 0] <= 0 or k[1, 1] <= 0:
        raise ValueError(f"camera_matrix focal lengths must be positive, got fx={k[0, 0]}, fy={k[1, 1]}")
    return k


def _inputs(object_points, image_points, camera_matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    obj = _points(object_points, 3, "object_points")
    img = _points(image_points, 2, "image_points")
    k = _camera(camera_matrix)
    if len(obj) != len(img):
        raise ValueError(f"{len(obj)} object points but {len(img)} image points")
    if len(obj) < MIN_POINTS:
        raise ValueError(f"a pose needs at least {MIN_POINTS} points, got {len(obj)}")
    spread = np.linalg.eigvalsh(np.cov((img - img.mean(0)).T, bias=True))
    if spread[1] <= 0 or math.sqrt(max(spread[0], 0.0)) <= COLLINEAR_RATIO * math.sqrt(spread[1]):
        raise ValueError("image points are collinear or coincide: the pose is undetermined")
    return obj, img, k


# --- EPnP ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _ControlFrame:
    controls: np.ndarray  # (K, 3) control points in the object frame
    alphas: np.ndarray  # (N, K) weights, each row sums to 1

    @property
    def planar(self) -> bool:
        return len(self.controls) == 3


def _control_frame(obj: np.ndarray) -> _ControlFrame:
    """The centroid plus one control point per principal axis, one spread (rms) away from it."""
    centroid = obj.mean(0)
    offsets = obj - centroid
    evals, evecs = np.linalg.eigh(offsets.T @ offsets)
    evals, evecs = evals[::-1], evecs[:, ::-1]  # largest first
    spread = np.sqrt(np.maximum(evals, 0.0) / len(obj))
    if spread[0] == 0:
        raise ValueError("object points all coincide")
    if spread[1] <= COLLINEAR_RATIO * spread[0]:
        raise ValueError("object points are collinear: the rotation about their line is undetermined")
    axes = 2 if spread[2] < PLANAR_RATIO * spread[0] else 3
    if axes == 3 and len(obj) < MIN_POINTS_NON_PLANAR:
        raise ValueError(f"a non-planar point set needs at least {MIN_POINTS_NON_PLANAR} points, got {len(obj)}")
    # A fixed sign per axis (largest component positive) so that every implementation builds the same frame.
    evecs = evecs[:, :axes]
    evecs = evecs * np.sign(evecs[np.argmax(np.abs(evecs), axis=0), np.arange(axes)])
    controls = np.vstack([centroid, centroid + (evecs * spread[:axes]).T])
    weights = (offsets @ evecs) / spread[:axes]
    return _ControlFrame(controls, np.hstack([1.0 - weights.sum(1, keepdims=True), weights]))


def _kernel(frame: _ControlFrame, normalised: np.ndarray) -> np.ndarray:
    """Eigenvectors of M^T M, smallest eigenvalue first, as columns (3K values each)."""
    n, k = frame.alphas.shape
    m = np.zeros((2 * n, 3 * k))
    m[0::2, 0::3] = frame.alphas
    m[1::2, 1::3] = frame.alphas
    m[0::2, 2::3] = -frame.alphas * normalised[:, :1]
    m[1::2, 2::3] = -frame.alphas * normalised[:, 1:]
    _, evecs = np.linalg.eigh(m.T @ m)
    return evecs


def _pairs(k: int) -> list[tuple[int, int]]:
    return [(a, b) for a in range(k) for b in range(a + 1, k)]


def _initial_betas(diffs: np.ndarray, rho: np.ndarray, n: int) -> np.ndarray | None:
    """Linearised betas for n kernel vectors; diffs (n_kernel, pairs, 3) differences of control points
    per kernel vector, rho the squared object-frame distances. None when the start is degenerate."""
    dot = np.einsum("ipx,jpx->ijp", diffs[:n], diffs[:n])  # (n, n, pairs)
    if n == 1:
        den = float(dot[0, 0].sum())
        return None if den <= 0 else np.array([float(np.sqrt(dot[0, 0]) @ np.sqrt(rho)) / den])
    pairs = len(rho)
    if n == 2 or (n == 3 and pairs == 6):
        # Every product beta_i beta_j (i <= j) as an unknown: 3 or 6 of them for 6 (or 3) distances.
        monomials = [(i, j) for i in range(n) for j in range(i, n)]
        lin = np.stack([dot[i, j] * (1.0 if i == j else 2.0) for i, j in monomials], 1)
        b = np.linalg.lstsq(lin, rho, rcond=None)[0]
        square = {m: v for m, v in zip(monomials, b)}
        beta = [math.sqrt(abs(square[0, 0]))] + [math.copysign(math.sqrt(abs(square[i, i])), square[0, i]) for i in range(1, n)]
        return np.array(beta)
    # Too few distances for every product (4 kernel vectors, or 3 on a plane): keep beta_1 beta_i only.
    lin = np.stack([dot[0, i] * (1.0 if i == 0 else 2.0) for i in range(n)], 1)
    b = np.linalg.lstsq(lin, rho, rcond=None)[0]
    if b[0] == 0:
        return None
    b1 = math.sqrt(abs(b[0]))
    return np.concatenate([[b1], b[1:] / b1])


def _polish_betas(diffs: np.ndarray, rho: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """Gauss–Newton on sum_pairs (|sum_i beta_i diff_i|^2 - rho)^2."""
    d = diffs[: len(beta)]
    for _ in range(BETA_ITERATIONS):
        e = np.einsum("i,ipx->px", beta, d)  # camera-frame control-point differences
        residual = (e * e).sum(1) - rho
        jac = 2.0 * np.einsum("ipx,px->pi", d, e)
        normal = jac.T @ jac
        try:
            step = np.linalg.solve(normal, -jac.T @ residual)
        except np.linalg.LinAlgError:
            break
        beta = beta + step
        if np.linalg.norm(step) <= 1e-12 * np.linalg.norm(beta):
            break
    return beta


def _absolute_orientation(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """R, t minimising sum |R src + t - dst|^2 (Horn 1987: the quaternion is the top eigenvector of a 4x4)."""
    sc, dc = src.mean(0), dst.mean(0)
    s = (src - sc).T @ (dst - dc)
    (sxx, sxy, sxz), (syx, syy, syz), (szx, szy, szz) = s
    n = np.array([
        [sxx + syy + szz, syz - szy, szx - sxz, sxy - syx],
        [syz - szy, sxx - syy - szz, sxy + syx, szx + sxz],
        [szx - sxz, sxy + syx, syy - sxx - szz, syz + szy],
        [sxy - syx, szx + sxz, syz + szy, szz - sxx - syy],
    ])
    w, x, y, z = np.linalg.eigh(n)[1][:, -1]
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])
    return r, dc - r @ sc


def _project(obj: np.ndarray, k: np.ndarray, rotation: np.ndarray, tvec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Camera-frame points and their pixels."""
    cam = obj @ rotation.T + tvec
    x, y = cam[:, 0] / cam[:, 2], cam[:, 1] / cam[:, 2]
    return cam, np.stack([k[0, 0] * x + k[0, 1] * y + k[0, 2], k[1, 1] * y + k[1, 2]], 1)


def _squared_error(obj, img, k, rotation, tvec) -> float:
    """Sum of squared pixel errors; infinite when a point is not in front of the camera."""
    cam, px = _project(obj, k, rotation, tvec)
    if np.any(cam[:, 2] <= 0):
        return math.inf
    return float(((px - img) ** 2).sum())


def _epnp(obj: np.ndarray, img: np.ndarray, k: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    frame = _control_frame(obj)
    yn = (img[:, 1] - k[1, 2]) / k[1, 1]
    normalised = np.stack([(img[:, 0] - k[0, 2] - k[0, 1] * yn) / k[0, 0], yn], 1)
    kernel = _kernel(frame, normalised)
    n_controls = len(frame.controls)
    pairs = _pairs(n_controls)
    rho = np.array([float(((frame.controls[a] - frame.controls[b]) ** 2).sum()) for a, b in pairs])
    max_kernel = n_controls  # 4 kernel vectors in 3D, 3 on a plane
    vectors = kernel[:, :max_kernel].T.reshape(max_kernel, n_controls, 3)
    diffs = np.stack([[v[a] - v[b] for a, b in pairs] for v in vectors])  # (kernel, pairs, 3)
    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for n in range(1, max_kernel + 1):
        beta = _initial_betas(diffs, rho, n)
        if beta is None:
            continue
        beta = _polish_betas(diffs, rho, beta)
        controls_cam = np.einsum("i,icx->cx", beta, vectors[:n])
        cam = frame.alphas @ controls_cam
        if cam[:, 2].sum() < 0:  # the null space fixes the points up to sign: put them in front
            cam = -cam
        rotation, tvec = _absolute_orientation(obj, cam)
        error = _squared_error(obj, img, k, rotation, tvec)
        if best is None or error < best[0]:
            best = (error, rotation, tvec)
    if best is None or not math.isfinite(best[0]):
        raise ValueError("no pose puts every object point in front of the camera")
    return best[1], best[2], frame.planar


# --- refinement ----------------------------------------------------------------------------------

def _residuals(obj: np.ndarray, img: np.ndarray, k: np.ndarray, rotation: np.ndarray, tvec: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """Camera-frame points and pixel residuals (N, 2); None when a point is not in front of the camera."""
    cam, px = _project(obj, k, rotation, tvec)
    return cam, None if np.any(cam[:, 2] <= 0) else px - img


def _normal_equations(obj: np.ndarray, k: np.ndarray, tvec: np.ndarray, cam: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J^T J and J^T r of the pixel residuals in (delta, dt), for R <- exp(delta) R, t <- t + dt."""
    fx, skew, fy = k[0, 0], k[0, 1], k[1, 1]
    z = cam[:, 2]
    # d(pixel)/d(camera point), per point: rows u, v.
    dproj = np.zeros((len(obj), 2, 3))
    dproj[:, 0, 0] = fx / z
    dproj[:, 0, 1] = skew / z
    dproj[:, 0, 2] = -(fx * cam[:, 0] + skew * cam[:, 1]) / (z * z)
    dproj[:, 1, 1] = fy / z
    dproj[:, 1, 2] = -fy * cam[:, 1] / (z * z)
    # exp(delta) R X + t moves the camera point by delta x (R X) = -[R X]x delta.
    rotated = cam - tvec
    neg_skew = np.zeros((len(obj), 3, 3))
    neg_skew[:, 0, 1], neg_skew[:, 0, 2] = rotated[:, 2], -rotated[:, 1]
    neg_skew[:, 1, 0], neg_skew[:, 1, 2] = -rotated[:, 2], rotated[:, 0]
    neg_skew[:, 2, 0], neg_skew[:, 2, 1] = rotated[:, 1], -rotated[:, 0]
    jac = np.concatenate([dproj @ neg_skew, dproj], 2).reshape(-1, 6)
    return jac.T @ jac, jac.T @ residual.reshape(-1)


def _step_size(step: np.ndarray, tvec: np.ndarray) -> float:
    """Radians of rotation, or translation relative to the distance: the larger."""
    return max(float(np.linalg.norm(step[:3])), float(np.linalg.norm(step[3:])) / (1.0 + float(np.linalg.norm(tvec))))


def _refine(obj: np.ndarray, img: np.ndarray, k: np.ndarray, rotation: np.ndarray, tvec: np.ndarray, max_iterations: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Levenberg–Marquardt (Marquardt's diagonal scaling) on the pixel reprojection error, then
    Gauss–Newton steps once cost comparisons can no longer tell better from worse."""
    cam, residual = _residuals(obj, img, k, rotation, tvec)
    damping = 1e-3
    iterations = 0
    while iterations < max_iterations:
        iterations += 1
        normal, gradient = _normal_equations(obj, k, tvec, cam, residual)
        change = math.inf
        while damping <= 1e12:
            try:
                step = np.linalg.solve(normal + damping * np.diag(np.diag(normal)), -gradient)
            except np.linalg.LinAlgError:
                step = None
            if step is not None:
                trial_rotation = rodrigues_to_rotation(step[:3]) @ rotation
                trial_tvec = tvec + step[3:]
                trial_cam, trial_residual = _residuals(obj, img, k, trial_rotation, trial_tvec)
                if trial_residual is not None:
                    # The cost change from per-point differences: exact further down than the
                    # difference of two rounded costs.
                    change = float(((trial_residual - residual) * (trial_residual + residual)).sum())
                    if change < 0:
                        break
            damping *= 10.0
        if change >= 0:  # no step lowers the cost measurably
            break
        damping = max(damping / 10.0, 1e-12)
        rotation, tvec, cam, residual = trial_rotation, trial_tvec, trial_cam, trial_residual
        if _step_size(step, tvec) <= 1e-12 or -change <= 1e-15 * float((residual * residual).sum()):
            break
    # Near the minimum the cost's change drops below its rounding (and a damped step can be tiny
    # far from it, in the flat valley of a noisy planar pose) while the undamped Gauss–Newton step,
    # computed from the gradient, is still meaningful: take such steps while they keep shrinking
    # (they stop at the gradient's own rounding).
    previous = 1e-6  # only ever a polish: a larger step here means something else is wrong
    while iterations < max_iterations:
        normal, gradient = _normal_equations(obj, k, tvec, cam, residual)
        try:
            step = np.linalg.solve(normal, -gradient)
        except np.linalg.LinAlgError:
            break
        size = _step_size(step, tvec)
        if not size < previous:
            break
        trial_rotation = rodrigues_to_rotation(step[:3]) @ rotation
        trial_cam, trial_residual = _residuals(obj, img, k, trial_rotation, tvec + step[3:])
        if trial_residual is None:
            break
        iterations += 1
        rotation, tvec, cam, residual = trial_rotation, tvec + step[3:], trial_cam, trial_residual
        if size <= 1e-12:
            break
        previous = size
    return rotation, tvec, iterations


def _result(obj, img, k, rotation, tvec, iterations, planar) -> PnpResult:
    rvec = rotation_to_rodrigues(rotation)
    rotation = rodrigues_to_rotation(rvec)  # one rotation for both fields
    _, px = _project(obj, k, rotation, tvec)
    rms = math.sqrt(float(((px - img) ** 2).sum()) / len(obj))
    return PnpResult(rvec, np.asarray(tvec, dtype=np.float64).copy(), rotation, rms, iterations, planar)


def solve_epnp(object_points, image_points, camera_matrix) -> PnpResult:
    """EPnP alone (no refinement): the start `solve_pnp` refines."""
    obj, img, k = _inputs(object_points, image_points, camera_matrix)
    rotation, tvec, planar = _epnp(obj, img, k)
    return _result(obj, img, k, rotation, tvec, 0, planar)


def solve_pnp(object_points, image_points, camera_matrix, *, max_iterations: int = MAX_ITERATIONS) -> PnpResult:
    """Pose of object_points (N, 3) seen at image_points (N, 2) pixels through camera_matrix (3, 3):
    EPnP, then Levenberg–Marquardt on the pixel reprojection error. Raises ValueError on bad input."""
    obj, img, k = _inputs(object_points, image_points, camera_matrix)
    rotation, tvec, planar = _epnp(obj, img, k)
    rotation, tvec, iterations = _refine(obj, img, k, rotation, tvec, max_iterations)
    return _result(obj, img, k, rotation, tvec, iterations, planar)
