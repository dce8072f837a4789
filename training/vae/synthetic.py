"""Synthetic faces on MediaPipe's canonical topology: varied identities and a nonlinear expression rig.

What it generates (all deterministic for a seed):

* **Identities**: the canonical mesh deformed by smooth, anatomically placed fields — anisotropic
  head scale, nose length / width / projection / bridge, jaw width, chin height and projection,
  cheekbones, eye spacing, brow ridge, forehead slope, lip fullness, mouth width, face length,
  soft-tissue fullness, a small asymmetry and a low-amplitude random smooth field (~0.07 mm mean
  per vertex, detail no low-dimensional identity code can hold). Each is a
  Gaussian-windowed displacement with a random coefficient, and they are applied one after the
  other, so identity is a smooth but not exactly linear function of its ~20 coefficients.

* **Expressions**: the 52 ARKit/MediaPipe blendweights drive a small *rig*, not a blendshape sum:
  - ``jawOpen`` rotates the lower face about a hinge axis through the identity's ears, by an angle
    that eases in (0.6 b + 0.4 b²), and past ~0.35 the hinge glides forward and down (the jaw's
    hinge-and-glide); ``jawLeft``/``jawRight`` rotate it about a vertical axis, ``jawForward`` slides it;
  - ``mouthClose`` rotates the lower lip back against the jaw rotation — it only acts while the jaw
    is open (a product of two controls, as in ARKit's definition);
  - ``eyeBlink*`` rotates the upper lid over a per-identity eyeball sphere until it meets the lower
    lid; ``eyeWide``/``eyeSquint``/``eyeLook*`` rotate lids on the same sphere;
  - smiles slide the mouth corners along the face (rotation about a vertical axis through the head),
    raise them, bulge the cheeks quadratically and part the lips only past ~0.6 (as the source
    document describes for a learned smile);
  - ``mouthLeft`` + ``mouthRight`` together stretch the mouth instead of cancelling;
  - brows move along the forehead's arc, ``mouthRoll*`` rolls the lips in, ``cheekPuff`` inflates
    with a square-root profile, and so on.
  Pivots (hinge, eyeball centres, lip centre) are taken from each identity's own neutral mesh, and
  amplitudes follow its proportions (``style``: a longer face opens its jaw further, a wider mouth
  smiles wider, ±~20 %), so the expression displacements differ between identities — but always
  as a function of the neutral mesh, which the identity encoder sees. A linear blendshape model (per-vertex
  deltas times blendweights) cannot represent any of this exactly; ``tests/test_vae_synthetic.py``
  checks that its best fit leaves a clear residual.

* **Blendweights** in [0, 1]: per identity, one neutral plus a mix of single-control key shapes,
  sparse combinations (often left/right symmetric) and a few dense low-intensity mixes.
  ``_neutral`` (index 0) has no geometry.

No rigid head motion is added: the meshes are "stabilised" like the source document's data.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX, BLENDSHAPE_NAMES

from .topology import adjacency, load_topology

B = BLENDSHAPE_INDEX

# MediaPipe landmark indices used by the rig.
MOUTH_CORNER_R, MOUTH_CORNER_L = 61, 291
LIPS_OUTER_UPPER = [61, 185, 40, 39, 37, 0, 267, 269, 270, 409, 291]
LIPS_OUTER_LOWER = [291, 375, 321, 405, 314, 17, 84, 181, 91, 146, 61]
LIPS_INNER_UPPER = [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308]
LIPS_INNER_LOWER = [308, 324, 318, 402, 317, 14, 87, 178, 88, 95, 78]
EYE_R = dict(outer=33, inner=133, upper=[246, 161, 160, 159, 158, 157, 173], lower=[7, 163, 144, 145, 153, 154, 155],
             mid_up=159, mid_low=145)
EYE_L = dict(outer=263, inner=362, upper=[466, 388, 387, 386, 385, 384, 398], lower=[249, 390, 373, 374, 380, 381, 382],
             mid_up=386, mid_low=374)
EAR_R, EAR_L = 234, 454
CHIN, FOREHEAD, NOSE_TIP, NOSE_BRIDGE = 152, 10, 1, 168
BROW_R_INNER, BROW_R_OUTER, BROW_L_INNER, BROW_L_OUTER = 107, 70, 336, 300
CHEEK_R, CHEEK_L = 205, 425
CHEEKBONE_R, CHEEKBONE_L = 50, 280
NOSE_WING_R, NOSE_WING_L = 129, 358


# ---------------------------------------------------------------------------------------------
# geometry helpers
# ---------------------------------------------------------------------------------------------

def _rot(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rodrigues rotation matrices for one unit axis and per-vertex angles: (n, 3, 3)."""
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    ang = np.asarray(angle, dtype=np.float64)[:, None, None]
    return np.eye(3) + np.sin(ang) * k + (1 - np.cos(ang)) * (k @ k)


def rotate(p: np.ndarray, pivot: np.ndarray, axis, angle: np.ndarray) -> np.ndarray:
    """Rotate each vertex about the line (pivot, axis) by its own angle (radians)."""
    r = _rot(axis, angle)
    return np.einsum("nij,nj->ni", r, p - pivot) + pivot


def _sig(t):
    return 1.0 / (1.0 + np.exp(-t))


def _gauss(v: np.ndarray, centre: np.ndarray, sigma) -> np.ndarray:
    d = (v - centre) / np.asarray(sigma, dtype=np.float64)
    return np.exp(-0.5 * np.sum(d * d, axis=-1))


def _smoothstep(e0: float, e1: float, x):
    t = np.clip((np.asarray(x) - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3 - 2 * t)


def _interp_curve(v: np.ndarray, idx: list[int], x: np.ndarray) -> np.ndarray:
    pts = v[idx]
    order = np.argsort(pts[:, 0])
    return np.interp(x, pts[order, 0], pts[order, 1])


def _smooth(mask: np.ndarray, nbrs: list[np.ndarray], iters: int) -> np.ndarray:
    m = mask.astype(np.float64)
    for _ in range(iters):
        m = 0.5 * m + 0.5 * np.array([m[n].mean() if len(n) else m[i] for i, n in enumerate(nbrs)])
    return m


def _normals(v: np.ndarray, tris: np.ndarray) -> np.ndarray:
    a, b, c = v[tris[:, 0]], v[tris[:, 1]], v[tris[:, 2]]
    fn = np.cross(b - a, c - a)
    n = np.zeros_like(v)
    for k in range(3):
        np.add.at(n, tris[:, k], fn)
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-12
    # the canonical mesh's winding may face either way: make normals point out of the face (+z on the nose)
    if n[NOSE_TIP, 2] < 0:
        n = -n
    return n


def _point_in_polygon(xy: np.ndarray, poly: np.ndarray) -> np.ndarray:
    inside = np.zeros(len(xy), dtype=bool)
    x, y = xy[:, 0], xy[:, 1]
    j = len(poly) - 1
    for i in range(len(poly)):
        xi, yi = poly[i]
        xj, yj = poly[j]
        cond = ((yi > y) != (yj > y)) & (x < (xj - xi) * (y - yi) / (yj - yi + 1e-12) + xi)
        inside ^= cond
        j = i
    return inside


# ---------------------------------------------------------------------------------------------
# masks on the canonical mesh (topology-level, identical for every identity)
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Masks:
    jaw: np.ndarray
    lower_lip: np.ndarray
    upper_lip: np.ndarray
    lips: np.ndarray
    mouth: np.ndarray
    corner_r: np.ndarray
    corner_l: np.ndarray
    cheek_r: np.ndarray
    cheek_l: np.ndarray
    puff_r: np.ndarray
    puff_l: np.ndarray
    nose_wing_r: np.ndarray
    nose_wing_l: np.ndarray
    upper_lid_r: np.ndarray
    upper_lid_l: np.ndarray
    lower_lid_r: np.ndarray
    lower_lid_l: np.ndarray
    eye_r: np.ndarray
    eye_l: np.ndarray
    brow_inner_r: np.ndarray
    brow_inner_l: np.ndarray
    brow_outer_r: np.ndarray
    brow_outer_l: np.ndarray
    brow_r: np.ndarray
    brow_l: np.ndarray
    # identity-field windows
    nose: np.ndarray
    chin: np.ndarray
    lower_face: np.ndarray
    upper_face: np.ndarray
    normals: np.ndarray


def _lid_mask(v, eye, which: str, nbrs):
    margin = v[eye[which]]
    d = np.min(np.linalg.norm(v[:, None, :] - margin[None], axis=-1), axis=1)
    seam_up = _interp_curve(v, eye["upper"], v[:, 0])
    seam_low = _interp_curve(v, eye["lower"], v[:, 0])
    seam = 0.5 * (seam_up + seam_low)
    xs = v[[eye["outer"], eye["inner"]], 0]
    xin = _sig((v[:, 0] - xs.min() + 0.25) / 0.12) * _sig((xs.max() + 0.25 - v[:, 0]) / 0.12)
    if which == "upper":
        side = _sig((v[:, 1] - seam) / 0.04)
        fall = np.exp(-0.5 * (d / 0.55) ** 2)
    else:
        side = _sig((seam - v[:, 1]) / 0.04)
        fall = np.exp(-0.5 * (d / 0.4) ** 2)
    return side * xin * fall


@lru_cache(maxsize=2)
def masks() -> Masks:
    topo = load_topology()
    v, tris = topo.vertices, topo.triangles
    nbrs = adjacency(tris, len(v))
    x, y = v[:, 0], v[:, 1]

    # lip seam between the inner lip lines; lateral to the mouth the jaw boundary softens
    corner_x = v[MOUTH_CORNER_L, 0]
    seam = 0.5 * (_interp_curve(v, LIPS_INNER_UPPER, x) + _interp_curve(v, LIPS_INNER_LOWER, x))
    lateral = np.clip(np.abs(x) - corner_x, 0.0, None)
    scale = 0.06 + 0.5 * lateral
    below = _sig((seam - 0.15 * lateral - y) / scale)
    jaw = _smooth(below * _sig((v[:, 2] + 1.5) / 0.6), nbrs, 2)

    outer = np.concatenate([v[LIPS_OUTER_UPPER, :2], v[LIPS_OUTER_LOWER[1:-1], :2]])
    in_lips = _point_in_polygon(v[:, :2], outer).astype(np.float64)
    in_lips[LIPS_OUTER_UPPER + LIPS_OUTER_LOWER] = 1.0
    lips = _smooth(in_lips, nbrs, 2)
    lower_lip = lips * _sig((seam - y) / 0.05)
    upper_lip = lips * _sig((y - seam) / 0.05)

    mouth_c = 0.5 * (v[13] + v[14])
    mouth = _gauss(v, mouth_c, (2.6, 1.6, 3.0))
    corner_r = _gauss(v, v[MOUTH_CORNER_R], 1.1)
    corner_l = _gauss(v, v[MOUTH_CORNER_L], 1.1)
    cheek_r = _gauss(v, v[CHEEK_R] + [0, 0.6, 0], 1.3)
    cheek_l = _gauss(v, v[CHEEK_L] + [0, 0.6, 0], 1.3)
    puff_r = _gauss(v, v[CHEEK_R] + [-0.6, -1.2, 0], (1.4, 1.5, 2.5))
    puff_l = _gauss(v, v[CHEEK_L] + [0.6, -1.2, 0], (1.4, 1.5, 2.5))
    nose_wing_r = _gauss(v, v[NOSE_WING_R], 0.7)
    nose_wing_l = _gauss(v, v[NOSE_WING_L], 0.7)

    upper_lid_r, lower_lid_r = _lid_mask(v, EYE_R, "upper", nbrs), _lid_mask(v, EYE_R, "lower", nbrs)
    upper_lid_l, lower_lid_l = _lid_mask(v, EYE_L, "upper", nbrs), _lid_mask(v, EYE_L, "lower", nbrs)
    eye_r = _gauss(v, 0.5 * (v[EYE_R["outer"]] + v[EYE_R["inner"]]), 1.4)
    eye_l = _gauss(v, 0.5 * (v[EYE_L["outer"]] + v[EYE_L["inner"]]), 1.4)

    brow_inner_r = _gauss(v, v[BROW_R_INNER], (1.0, 0.9, 2.0))
    brow_inner_l = _gauss(v, v[BROW_L_INNER], (1.0, 0.9, 2.0))
    brow_outer_r = _gauss(v, v[BROW_R_OUTER] + [0.8, 0.3, 0], (1.2, 0.9, 2.0))
    brow_outer_l = _gauss(v, v[BROW_L_OUTER] + [-0.8, 0.3, 0], (1.2, 0.9, 2.0))
    brow_r = _gauss(v, 0.5 * (v[BROW_R_INNER] + v[BROW_R_OUTER]), (2.0, 1.0, 2.5))
    brow_l = _gauss(v, 0.5 * (v[BROW_L_INNER] + v[BROW_L_OUTER]), (2.0, 1.0, 2.5))

    nose = _gauss(v, 0.5 * (v[NOSE_TIP] + v[NOSE_BRIDGE]) + [0, -0.8, 0], (1.4, 2.4, 2.5))
    chin = _gauss(v, v[CHIN] + [0, 1.0, 0], (2.5, 1.8, 3.0))
    lower_face = _sig((v[NOSE_TIP, 1] - 1.0 - y) / 1.2)
    upper_face = _sig((y - v[NOSE_BRIDGE, 1]) / 1.0)
    return Masks(jaw, lower_lip, upper_lip, lips, mouth, corner_r, corner_l, cheek_r, cheek_l, puff_r, puff_l,
                 nose_wing_r, nose_wing_l, upper_lid_r, upper_lid_l, lower_lid_r, lower_lid_l, eye_r, eye_l,
                 brow_inner_r, brow_inner_l, brow_outer_r, brow_outer_l, brow_r, brow_l,
                 nose, chin, lower_face, upper_face, _normals(v, tris))


# ---------------------------------------------------------------------------------------------
# identities
# ---------------------------------------------------------------------------------------------

IDENTITY_PARAMS = 22  # coefficients drawn per identity (all N(0, 1))
FIELD_AMPLITUDE = 0.01  # cm per unit direction of each random bump: ~0.07 mm mean per vertex


def identity_from_params(c: np.ndarray, field_seed: int = 0) -> np.ndarray:
    """Neutral mesh (468, 3) for identity coefficients ``c`` (IDENTITY_PARAMS standard normals).

    ``field_seed`` picks the small random smooth field (centres and directions of six bumps).
    """
    topo = load_topology()
    m = masks()
    v0 = topo.vertices
    p = v0.copy()
    c = np.asarray(c, dtype=np.float64)
    centre = v0.mean(axis=0)
    # 0-2 anisotropic head scale (width, height, depth)
    s = 1.0 + np.array([0.05, 0.05, 0.06]) * c[0:3]
    p = centre + (p - centre) * s
    ref = p.copy()  # positions the regional windows are anchored to
    # 3 nose length (tip down and forward), 4 nose width, 5 nose projection, 6 bridge height
    p += m.nose[:, None] * np.array([0.0, -0.25, 0.12]) * c[3] * _sig((ref[NOSE_BRIDGE, 1] - ref[:, 1]))[:, None]
    nose_c = ref[NOSE_TIP]
    p[:, 0] += m.nose * 0.10 * c[4] * (ref[:, 0] - nose_c[0])
    p[:, 2] += (m.nose ** 2) * 0.35 * c[5]
    p[:, 2] += _gauss(ref, ref[6], (0.8, 1.2, 2.0)) * 0.2 * c[6]
    # 7 jaw width (lower face x scale), 8 chin height, 9 chin projection
    p[:, 0] += m.lower_face * 0.06 * c[7] * ref[:, 0]
    p[:, 1] += m.chin * 0.3 * c[8] * -1.0
    p[:, 2] += m.chin * 0.3 * c[9]
    # 10 cheekbones (outwards along the normal), 11 eye spacing, 12 brow ridge, 13 forehead slope
    cb = _gauss(ref, ref[CHEEKBONE_R], 1.5) + _gauss(ref, ref[CHEEKBONE_L], 1.5)
    p += cb[:, None] * m.normals * 0.25 * c[10]
    p[:, 0] += (m.eye_l - m.eye_r) * 0.15 * c[11]
    p[:, 2] += (m.brow_r + m.brow_l) * 0.2 * c[12]
    slope = 0.06 * c[13] * m.upper_face
    p = rotate(p, np.array([0.0, ref[NOSE_BRIDGE, 1], 0.0]), [1.0, 0.0, 0.0], -slope)
    # 14 lip fullness (lips forward, thicker), 15 mouth width, 16 face length (lower face y)
    lips_c = 0.5 * (ref[13] + ref[14])
    p[:, 2] += m.lips * 0.2 * c[14]
    p[:, 1] += m.lips * 0.12 * c[14] * np.sign(ref[:, 1] - lips_c[1])
    p[:, 0] += m.mouth * 0.08 * c[15] * (ref[:, 0] - lips_c[0])
    p[:, 1] += m.lower_face * 0.05 * c[16] * (ref[:, 1] - ref[NOSE_TIP, 1])
    # 17 soft-tissue fullness (cheeks and jaw outwards, quadratic in the coefficient's size)
    full = (m.puff_r + m.puff_l + 0.5 * m.chin) * (0.25 * c[17] + 0.08 * c[17] * abs(c[17]))
    p += full[:, None] * m.normals
    # 18-19 asymmetry (one side's mid face shifted / raised), 20 eye height, 21 mouth height
    side = np.tanh(ref[:, 0] / 3.0)
    p[:, 1] += 0.06 * c[18] * side * (m.eye_r + m.eye_l + m.cheek_r + m.cheek_l)
    p[:, 2] += 0.06 * c[19] * side * (m.puff_r + m.puff_l)
    p[:, 1] += 0.12 * c[20] * (m.eye_r + m.eye_l)
    p[:, 1] += 0.15 * c[21] * m.mouth
    # small random smooth field
    frng = np.random.default_rng([field_seed, 7919])
    for _ in range(6):
        ctr = v0[frng.integers(len(v0))]
        direction = frng.normal(size=3)
        p += _gauss(v0, ctr, frng.uniform(1.5, 3.0))[:, None] * FIELD_AMPLITUDE * direction
    return p


def sample_identities(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """``n`` neutral meshes (n, 468, 3) and their coefficients (n, IDENTITY_PARAMS)."""
    coeffs = rng.normal(size=(n, IDENTITY_PARAMS)).clip(-2.5, 2.5)
    seeds = rng.integers(0, 2**31 - 1, size=n)
    return np.stack([identity_from_params(c, int(s)) for c, s in zip(coeffs, seeds)]), coeffs


# ---------------------------------------------------------------------------------------------
# the expression rig
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Pivots:
    hinge: np.ndarray
    head: np.ndarray
    mouth: np.ndarray
    eye_r: np.ndarray
    eye_l: np.ndarray


def pivots(neutral: np.ndarray) -> Pivots:
    """Per-identity rotation centres, measured on that identity's neutral mesh."""
    ears = 0.5 * (neutral[EAR_R] + neutral[EAR_L])
    hinge = ears + np.array([0.0, -1.0, 0.5])
    head = np.array([0.0, neutral[NOSE_TIP, 1], ears[2] - 1.0])
    mouth = 0.5 * (neutral[13] + neutral[14])

    def eye_centre(eye):
        corners = 0.5 * (neutral[eye["outer"]] + neutral[eye["inner"]])
        return corners + np.array([0.0, 0.05, -1.15])

    return Pivots(hinge, head, mouth, eye_centre(EYE_R), eye_centre(EYE_L))


def style(neutral: np.ndarray) -> dict[str, float]:
    """Per-identity expression amplitudes, measured on the neutral mesh (so they follow from identity).

    A longer face opens its jaw further, a wider mouth smiles wider, a taller forehead raises its
    brows more: ratios to the canonical mesh, amplified (cubed) so identities differ by ~±20 %.
    """
    v0 = load_topology().vertices

    def ratio(a: int, b: int) -> float:
        return float(np.linalg.norm(neutral[a] - neutral[b]) / np.linalg.norm(v0[a] - v0[b]))

    return {
        "jaw": ratio(NOSE_TIP, CHIN) ** 3,
        "smile": ratio(MOUTH_CORNER_R, MOUTH_CORNER_L) ** 3,
        "brow": ratio(FOREHEAD, NOSE_BRIDGE) ** 2,
        "lid": ratio(EYE_R["outer"], EYE_L["outer"]) ** 2,
    }


def _angle_yz(p, c):
    return np.arctan2(p[2] - c[2], p[1] - c[1])


X_AXIS, Y_AXIS, Z_AXIS = np.array([1.0, 0, 0]), np.array([0, 1.0, 0]), np.array([0, 0, 1.0])


def apply_rig(neutral: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Expression mesh (468, 3) of one identity's neutral mesh for blendweights ``b`` (52,)."""
    m = masks()
    pv = pivots(neutral)
    st = style(neutral)
    b = np.clip(np.asarray(b, dtype=np.float64), 0.0, 1.0)
    w = {name: float(b[i]) for i, name in enumerate(BLENDSHAPE_NAMES)}
    p = neutral.copy()

    # --- brows: along the forehead's arc (rotation about x through the head centre)
    bs = 0.08 * st["brow"]
    brow_up_r = bs * (w["browInnerUp"] * m.brow_inner_r + w["browOuterUpRight"] * m.brow_outer_r)
    brow_up_l = bs * (w["browInnerUp"] * m.brow_inner_l + w["browOuterUpLeft"] * m.brow_outer_l)
    brow_down = 0.8 * bs * (w["browDownRight"] * m.brow_r + w["browDownLeft"] * m.brow_l)
    p = rotate(p, pv.head, X_AXIS, -(brow_up_r + brow_up_l) + brow_down)
    p[:, 0] -= 0.25 * (w["browDownLeft"] * m.brow_l + w["browDownRight"] * m.brow_r) * np.tanh(p[:, 0] / 2)
    p[:, 2] += 0.12 * (w["browDownLeft"] * m.brow_l + w["browDownRight"] * m.brow_r)

    # --- eyes: lids rotate over the eyeball sphere
    for side, eye, c, ul, ll in (("Right", EYE_R, pv.eye_r, m.upper_lid_r, m.lower_lid_r),
                                 ("Left", EYE_L, pv.eye_l, m.upper_lid_l, m.lower_lid_l)):
        close = (_angle_yz(neutral[eye["mid_low"]], c) - _angle_yz(neutral[eye["mid_up"]], c)) * min(st["lid"], 1.1)
        blink = w[f"eyeBlink{side}"]
        squint = w[f"eyeSquint{side}"]
        wide = w[f"eyeWide{side}"]
        up, down = w[f"eyeLookUp{side}"], w[f"eyeLookDown{side}"]
        # lids meet at ~80 % of the opening (upper lid) and 20 % (lower lid); squint raises the lower lid
        upper_angle = close * (0.8 * blink + 0.15 * squint - 0.35 * wide * (1 - blink) - 0.2 * up + 0.25 * down)
        lower_angle = close * (0.2 * blink + 0.3 * squint + 0.1 * up - 0.1 * down)
        p = rotate(p, c, X_AXIS, upper_angle * ul)
        p = rotate(p, c, X_AXIS, -lower_angle * ll)
        inout = w[f"eyeLookIn{side}"] - w[f"eyeLookOut{side}"]
        sgn = 1.0 if side == "Right" else -1.0
        p = rotate(p, c, Y_AXIS, sgn * 0.12 * inout * (ul + ll))

    # --- cheeks
    sq_r, sq_l = w["cheekSquintRight"], w["cheekSquintLeft"]
    p[:, 1] += 0.3 * (sq_r * m.cheek_r + sq_l * m.cheek_l)
    puff = np.sqrt(w["cheekPuff"])
    p += (0.7 * puff * (m.puff_r + m.puff_l))[:, None] * m.normals

    # --- nose sneer: wings up, slight squeeze
    p[:, 1] += 0.25 * (w["noseSneerRight"] * m.nose_wing_r + w["noseSneerLeft"] * m.nose_wing_l)
    p[:, 2] -= 0.08 * (w["noseSneerRight"] * m.nose_wing_r + w["noseSneerLeft"] * m.nose_wing_l)

    # --- mouth (before the jaw, in the closed-mouth frame)
    smile_r, smile_l = w["mouthSmileRight"], w["mouthSmileLeft"]
    ml, mr = w["mouthLeft"], w["mouthRight"]
    both = min(ml, mr)  # pulling both ways stretches instead of cancelling
    stretch_r = w["mouthStretchRight"] + 0.8 * both
    stretch_l = w["mouthStretchLeft"] + 0.8 * both
    # corners slide along the face: rotation about a vertical axis through the head centre
    ss = st["smile"]
    slide = ss * (0.13 * smile_l + 0.08 * stretch_l + 0.05 * w["mouthDimpleLeft"]) * m.corner_l \
        - ss * (0.13 * smile_r + 0.08 * stretch_r + 0.05 * w["mouthDimpleRight"]) * m.corner_r
    p = rotate(p, pv.head, Y_AXIS, slide)
    # corners up (smile, saturating) and down (frown, rotation about the mouth centre's z axis)
    p[:, 1] += 0.55 * ss * (np.sin(0.5 * np.pi * smile_r) * m.corner_r + np.sin(0.5 * np.pi * smile_l) * m.corner_l)
    p[:, 1] -= 0.12 * (stretch_r * m.corner_r + stretch_l * m.corner_l)
    p = rotate(p, pv.mouth, Z_AXIS, 0.18 * (w["mouthFrownRight"] * m.corner_r - w["mouthFrownLeft"] * m.corner_l))
    # cheeks bulge with the smile (quadratic)
    p += (0.45 * ss * (smile_r ** 2 * m.cheek_r + smile_l ** 2 * m.cheek_l))[:, None] * m.normals
    p[:, 1] += 0.25 * ss * (smile_r ** 2 * m.cheek_r + smile_l ** 2 * m.cheek_l)
    # whole mouth left/right along the face
    p = rotate(p, pv.head, Y_AXIS, 0.12 * (ml - mr) * m.mouth)
    # pucker narrows and pushes forward; funnel pushes forward and opens the lips radially
    pucker, funnel = w["mouthPucker"], w["mouthFunnel"]
    p[:, 0] -= (0.35 * pucker + 0.15 * funnel) * m.lips * (p[:, 0] - pv.mouth[0]) * np.exp(-0.5 * pucker * funnel)
    p[:, 2] += (0.45 * pucker + 0.35 * funnel) * m.lips ** 1.5
    p[:, 1] += 0.25 * funnel * (m.upper_lip - m.lower_lip)
    # lips roll in: rotation about an axis behind each lip
    p = rotate(p, pv.mouth + [0, 0.35, -0.4], X_AXIS, 0.9 * w["mouthRollUpper"] * m.upper_lip)
    p = rotate(p, pv.mouth + [0, -0.35, -0.4], X_AXIS, -0.9 * w["mouthRollLower"] * m.lower_lip)
    # shrug, press, lower-down, upper-up (sided by the sign of x)
    right, left = _sig(-p[:, 0] / 0.5), _sig(p[:, 0] / 0.5)
    p[:, 1] += 0.3 * w["mouthShrugLower"] * (m.lower_lip + 0.6 * m.chin * m.jaw)
    p[:, 1] += 0.2 * w["mouthShrugUpper"] * m.upper_lip
    press = w["mouthPressRight"] * right + w["mouthPressLeft"] * left
    p[:, 1] -= 0.45 * press * (p[:, 1] - pv.mouth[1]) * m.lips
    p[:, 1] -= 0.35 * (w["mouthLowerDownRight"] * right + w["mouthLowerDownLeft"] * left) * m.lower_lip
    p[:, 1] += 0.3 * (w["mouthUpperUpRight"] * right + w["mouthUpperUpLeft"] * left) * m.upper_lip
    # a smile opens the lips only past ~0.6
    part = 0.5 * (_smoothstep(0.55, 1.0, smile_r) + _smoothstep(0.55, 1.0, smile_l))
    p[:, 1] += 0.3 * part * (m.upper_lip - 1.4 * m.lower_lip)

    # --- jaw: rotation about the hinge; mouthClose rotates the lower lip back (only while open)
    # the opening angle eases in (0.6 b + 0.4 b²); past ~0.35 the condyle glides forward and down
    # (the jaw's hinge-and-glide), and a wide-open mouth lifts the upper lip a little
    jo = w["jawOpen"]
    theta = np.deg2rad(28.0) * st["jaw"] * (0.6 * jo + 0.4 * jo * jo)
    p = rotate(p, pv.hinge, X_AXIS, theta * m.jaw - 0.9 * theta * w["mouthClose"] * m.lower_lip)
    glide = _smoothstep(0.35, 1.0, jo) * st["jaw"]
    p += (glide * m.jaw)[:, None] * np.array([0.0, -0.35, 0.6])
    p[:, 1] += 0.15 * jo * jo * m.upper_lip
    yaw = np.deg2rad(7.0) * (w["jawLeft"] - w["jawRight"])
    p = rotate(p, pv.hinge, Y_AXIS, yaw * m.jaw)
    p[:, 2] += 0.45 * w["jawForward"] * m.jaw * np.cos(theta)
    return p


# ---------------------------------------------------------------------------------------------
# blendweight sampling and datasets
# ---------------------------------------------------------------------------------------------

ACTIVE = [i for i in range(1, BLENDSHAPE_COUNT)]  # every channel but _neutral


def _mirror(i: int) -> int | None:
    n = BLENDSHAPE_NAMES[i]
    for a, b_ in (("Left", "Right"), ("Right", "Left")):
        if n.endswith(a):
            return BLENDSHAPE_INDEX.get(n[: -len(a)] + b_)
    return None


def sample_blendweights(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` blendweight vectors (n, 52) in [0, 1]: key shapes, sparse mixes and dense low mixes."""
    out = np.zeros((n, BLENDSHAPE_COUNT))
    for k in range(n):
        kind = rng.random()
        if kind < 0.3:  # one control (its mirror too, half the time)
            chans = [int(rng.choice(ACTIVE))]
            vals = rng.uniform(0.4, 1.0, size=1)
        elif kind < 0.9:  # sparse mix; the jaw takes part in half of them (as in speech)
            m = int(rng.integers(2, 6))
            chans = [int(c) for c in rng.choice(ACTIVE, size=m, replace=False)]
            if rng.random() < 0.5 and B["jawOpen"] not in chans:
                chans[0] = B["jawOpen"]
            vals = rng.uniform(0.1, 1.0, size=m)
        else:  # dense, low intensity
            chans = ACTIVE
            vals = rng.uniform(0.0, 1.0, size=len(ACTIVE)) ** 3 * 0.6
        for c, v in zip(chans, vals):
            out[k, c] = v
            mc = _mirror(c)
            if mc is not None and rng.random() < 0.5:
                out[k, mc] = v
    return out


@dataclass
class FaceData:
    """Meshes of several identities, each with its neutral and expressions (all on one topology).

    ``neutrals[i]`` is identity i's neutral mesh; row r of ``meshes`` is identity ``identity[r]``
    with blendweights ``weights[r]`` (NaN rows: blendweights unknown). ``names`` are labels.
    """

    neutrals: np.ndarray  # (n_identities, V, 3)
    identity: np.ndarray  # (n_rows,) int
    weights: np.ndarray  # (n_rows, 52)
    meshes: np.ndarray  # (n_rows, V, 3)
    identity_names: list[str]
    expression_names: list[str]

    @property
    def n_identities(self) -> int:
        return int(self.neutrals.shape[0])

    def subset(self, identities) -> "FaceData":
        ids = list(identities)
        remap = {old: new for new, old in enumerate(ids)}
        rows = np.flatnonzero(np.isin(self.identity, ids))
        return FaceData(self.neutrals[ids], np.array([remap[i] for i in self.identity[rows]], dtype=np.int64),
                        self.weights[rows], self.meshes[rows], [self.identity_names[i] for i in ids],
                        [self.expression_names[r] for r in rows])


def generate(n_identities: int, expressions_per_identity: int, seed: int, name_prefix: str = "syn") -> FaceData:
    """Synthetic dataset: per identity, its neutral (blendweights 0) and ``expressions_per_identity`` others."""
    rng = np.random.default_rng([seed, 1])
    neutrals, _ = sample_identities(n_identities, rng)
    rows_id, rows_w, rows_m, names = [], [], [], []
    for i in range(n_identities):
        ws = np.vstack([np.zeros((1, BLENDSHAPE_COUNT)), sample_blendweights(expressions_per_identity, rng)])
        for j, wv in enumerate(ws):
            rows_id.append(i)
            rows_w.append(wv)
            rows_m.append(neutrals[i] if j == 0 else apply_rig(neutrals[i], wv))
            names.append("neutral" if j == 0 else f"expr{j:03d}")
    return FaceData(neutrals, np.asarray(rows_id, dtype=np.int64), np.asarray(rows_w), np.asarray(rows_m),
                    [f"{name_prefix}{i:04d}" for i in range(n_identities)], names)


def train_test(cfg) -> tuple[FaceData, FaceData]:
    """The synthetic training and held-out identities of a config (different identities, same rig)."""
    train = generate(cfg.train_identities, cfg.expressions_per_identity, cfg.seed, "train")
    test = generate(cfg.test_identities, test_expressions(cfg), cfg.seed + 100003, "test")
    return train, test


def test_expressions(cfg) -> int:
    """Expressions per held-out identity: at least 12, so the test set has enough meshes."""
    return max(cfg.expressions_per_identity, 12)
