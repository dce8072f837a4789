"""Appearance blocks on the grey face crop, seed 000 [0046]-[0047] (HoG) and [0052] (LBP).

Exact definition (the TypeScript port in web/src/features/appearance.ts follows it to the letter):

Input: the crop, uint8, shape (100, 100), row-major, row = y. Only the central 96 x 96 pixels
(rows and columns GRID_ORIGIN_PX = 2 ... 97) are described; 100 is not a multiple of 8 and the
2 px margin gives every described pixel real neighbours for the gradient and the LBP code.

Grid: 8 x 8 patches ("cells") of CELL_PX = 12 px; cell (i, j) covers rows 2 + 12 i ... 2 + 12 i + 11
and columns 2 + 12 j ... 2 + 12 j + 11.

Regions (REGIONS, 225 of them, in this order; each is (row0, col0, rows, cols) in cells):
  every 1x1 cell (64, row-major), then every 2x1 = 2 cells tall, 1 wide (7 x 8 = 56), then every
  1x2 = 1 tall, 2 wide (8 x 7 = 56), then every 2x2 (7 x 7 = 49); overlapping ones included. Each
  group's regions are listed row-major by their top-left cell.

HoG:
  gradient: central differences on the float pixel values, no smoothing,
    gx = I[y, x + 1] - I[y, x - 1],  gy = I[y + 1, x] - I[y - 1, x]   (y down)
  magnitude = sqrt(gx^2 + gy^2); unsigned orientation theta = atan2(gy, gx), plus pi when negative.
  HOG_BINS = 9 bins of 20 degrees, bin b CENTRED on b * 20 degrees (bin 0 = horizontal gradient,
  i.e. a vertical edge). Each pixel votes its magnitude, split linearly between the two nearest
  bin centres (circularly: 170 deg and 0 deg are neighbours): pos = theta / (pi / 9),
  b0 = floor(pos), f = pos - b0, bin b0 mod 9 += (1 - f) m, bin (b0 + 1) mod 9 += f m.
  cell histogram: the sum of its 144 pixels' votes.
  region descriptor: its cells' histograms concatenated, cells row-major, then L2-normalised with
  a damping constant: v / sqrt(|v|^2 + HOG_EPS^2), HOG_EPS = 1 (gradient units). No clipping
  (L2-Hys would re-amplify near-flat regions), so the map is continuous and ports exactly.
  block `hog`: the region descriptors in REGIONS order (64*9 + 112*18 + 49*36 = 4356 values).

LBP:
  code at each described pixel: 8 neighbours at distance 1, no interpolation, in the order
  p = 0..7: (y, x+1), (y-1, x+1), (y-1, x), (y-1, x-1), (y, x-1), (y+1, x-1), (y+1, x), (y+1, x+1);
  bit p = 1 when neighbour >= centre; code = sum bit_p 2^p.
  "uniform" (u2) mapping: codes with at most 2 circular 0/1 transitions get labels 0..57 in
  ascending code order, every other code label 58 (LBP_BINS = 59).
  region histogram: label counts over all of the region's pixels, divided by its pixel count
  (sums to 1). Unlike HoG, cells are pooled, not concatenated: a region of 4 cells still has 59 values.
  block `lbp`: the region histograms in REGIONS order (225 * 59 = 13275 values).
"""

from __future__ import annotations

import numpy as np

from .normalize import CROP_SIZE_PX, FeatureError

GRID_CELLS = 8
CELL_PX = 12
GRID_ORIGIN_PX = 2
HOG_BINS = 9
HOG_EPS = 1.0
LBP_BINS = 59


def _regions() -> tuple[tuple[int, int, int, int], ...]:
    out = []
    for rows, cols in ((1, 1), (2, 1), (1, 2), (2, 2)):
        for r in range(GRID_CELLS - rows + 1):
            for c in range(GRID_CELLS - cols + 1):
                out.append((r, c, rows, cols))
    return tuple(out)


#: (row0, col0, rows, cols) in cells, in block order; see the module docstring.
REGIONS = _regions()
#: Number of values each region contributes to the `hog` block.
HOG_REGION_SIZES = tuple(rows * cols * HOG_BINS for _, _, rows, cols in REGIONS)
#: Offset of each region's values in the `hog` block.
HOG_REGION_OFFSETS = tuple(int(x) for x in np.concatenate([[0], np.cumsum(HOG_REGION_SIZES)[:-1]]))
HOG_SIZE = int(sum(HOG_REGION_SIZES))
LBP_SIZE = len(REGIONS) * LBP_BINS


def _uniform_table() -> np.ndarray:
    table = np.full(256, LBP_BINS - 1, dtype=np.int64)
    label = 0
    for code in range(256):
        bits = [(code >> k) & 1 for k in range(8)]
        if sum(bits[k] != bits[(k + 1) % 8] for k in range(8)) <= 2:
            table[code] = label
            label += 1
    assert label == LBP_BINS - 1
    return table


#: LBP code (0..255) -> u2 label (0..58).
LBP_UNIFORM_LABEL = _uniform_table()


def _check_crop(crop) -> np.ndarray:
    a = np.asarray(crop)
    if a.shape != (CROP_SIZE_PX, CROP_SIZE_PX) or a.dtype != np.uint8:
        raise FeatureError("bad_crop", f"need uint8 ({CROP_SIZE_PX}, {CROP_SIZE_PX}), got {a.dtype} {a.shape}")
    return a


def hog_cell_histograms(crop) -> np.ndarray:
    """(8, 8, 9) HoG cell histograms of a (100, 100) uint8 crop (magnitude votes, unnormalised)."""
    img = _check_crop(crop).astype(np.float64)
    o, n = GRID_ORIGIN_PX, GRID_CELLS * CELL_PX
    gx = img[o:o + n, o + 1:o + n + 1] - img[o:o + n, o - 1:o + n - 1]
    gy = img[o + 1:o + n + 1, o:o + n] - img[o - 1:o + n - 1, o:o + n]
    mag = np.sqrt(gx * gx + gy * gy)
    theta = np.arctan2(gy, gx)
    theta = np.where(theta < 0, theta + np.pi, theta)
    pos = theta / (np.pi / HOG_BINS)
    b0 = np.floor(pos)
    f = pos - b0
    b0 = b0.astype(np.int64) % HOG_BINS
    b1 = (b0 + 1) % HOG_BINS
    cell = (np.arange(n) // CELL_PX)
    cell_id = (cell[:, None] * GRID_CELLS + cell[None, :]).ravel()
    hist = np.zeros(GRID_CELLS * GRID_CELLS * HOG_BINS, dtype=np.float64)
    np.add.at(hist, cell_id * HOG_BINS + b0.ravel(), ((1.0 - f) * mag).ravel())
    np.add.at(hist, cell_id * HOG_BINS + b1.ravel(), (f * mag).ravel())
    return hist.reshape(GRID_CELLS, GRID_CELLS, HOG_BINS)


def hog_features(crop) -> np.ndarray:
    """The `hog` block (HOG_SIZE = 4356 values) of a (100, 100) uint8 crop."""
    cells = hog_cell_histograms(crop)
    out = np.empty(HOG_SIZE, dtype=np.float64)
    for k, (r, c, rows, cols) in enumerate(REGIONS):
        v = cells[r:r + rows, c:c + cols, :].reshape(-1)
        off = HOG_REGION_OFFSETS[k]
        out[off:off + v.size] = v / np.sqrt(np.dot(v, v) + HOG_EPS * HOG_EPS)
    return out


def lbp_labels(crop) -> np.ndarray:
    """(96, 96) u2 LBP labels (0..58) of the described area of a (100, 100) uint8 crop."""
    img = _check_crop(crop).astype(np.int64)
    o, n = GRID_ORIGIN_PX, GRID_CELLS * CELL_PX
    centre = img[o:o + n, o:o + n]
    code = np.zeros_like(centre)
    for p, (dy, dx) in enumerate(((0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0), (1, 1))):
        nb = img[o + dy:o + dy + n, o + dx:o + dx + n]
        code |= (nb >= centre).astype(np.int64) << p
    return LBP_UNIFORM_LABEL[code]


def lbp_features(crop) -> np.ndarray:
    """The `lbp` block (LBP_SIZE = 13275 values) of a (100, 100) uint8 crop."""
    labels = lbp_labels(crop)
    cell_counts = np.zeros((GRID_CELLS, GRID_CELLS, LBP_BINS), dtype=np.float64)
    cell = np.arange(GRID_CELLS * CELL_PX) // CELL_PX
    np.add.at(cell_counts, (cell[:, None], cell[None, :], labels), 1.0)
    out = np.empty(LBP_SIZE, dtype=np.float64)
    for k, (r, c, rows, cols) in enumerate(REGIONS):
        counts = cell_counts[r:r + rows, c:c + cols, :].sum(axis=(0, 1))
        out[k * LBP_BINS:(k + 1) * LBP_BINS] = counts / (rows * cols * CELL_PX * CELL_PX)
    return out
