"""Mesh datasets with a shared topology: OBJ files listed in a CSV, and tensors for training.

CSV layout (header row required; paths relative to the CSV's folder)::

    identity,expression,obj[,<blendshape name>...]
    anna,neutral,anna/neutral.obj
    anna,smile,anna/smile.obj,0,...,0.8,...
    anna,jawOpen,anna/jaw.obj

* ``identity``: any label; every identity needs exactly one row whose ``expression`` is ``neutral``.
* ``obj``: a Wavefront OBJ; only ``v x y z`` lines are read (faces are optional, and when present
  must match the first file's). All files must have the same vertex count (shared topology);
  positions are centimetres unless ``scale`` says otherwise.
* blendweight columns (optional): any of the 52 names of ``common.blendshapes.BLENDSHAPE_NAMES``; absent
  names are 0. A row with all its blendweight cells empty (or a CSV without such columns) has
  unknown blendweights: ``blendweights.fill_missing_blendweights`` solves them by least squares
  (the neutral row is always all zeros).

Errors name the file and line (``DatasetError``).

    python -m training.vae.dataset export-synthetic OUT_DIR --preset tiny   # write OBJ + CSV
    python -m training.vae.dataset check DATA.csv                            # import and summarise
    python -m training.vae.dataset from-server --data-dir data OUT/faces.csv # the app's recorded face data

``from-server`` reads the server's database and frame files (``common.face_data``) without changing
them: every capture session with neutral frames becomes one identity (``p<performer>-s<session>``;
no names leave the server), its neutral row the mean of its neutral frames, and every other recorded
expression ``--frames-per-expression`` rows (default 1): the frames split into that many runs in
capture order, each run's mean vertices and mean blendshape scores (the blendweights).
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX, BLENDSHAPE_NAMES

from .synthetic import FaceData

REQUIRED_COLUMNS = ("identity", "expression", "obj")


class DatasetError(ValueError):
    """A dataset file is missing or malformed; the message names the file (and line)."""


def read_obj(path: Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Vertices (V, 3) and triangles (F, 3) or None; polygons are fanned into triangles."""
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: OBJ file not found")
    verts: list[list[float]] = []
    faces: list[list[int]] = []
    with path.open("r", encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts or parts[0].startswith("#"):
                continue
            if parts[0] == "v":
                if len(parts) < 4:
                    raise DatasetError(f"{path}:{lineno}: vertex line needs x y z, got {line.strip()!r}")
                try:
                    xyz = [float(t) for t in parts[1:4]]
                except ValueError:
                    raise DatasetError(f"{path}:{lineno}: vertex coordinates are not numbers: {line.strip()!r}") from None
                if not np.all(np.isfinite(xyz)):
                    raise DatasetError(f"{path}:{lineno}: vertex coordinates must be finite: {line.strip()!r}")
                verts.append(xyz)
            elif parts[0] == "f":
                try:
                    idx = [int(t.split("/")[0]) for t in parts[1:]]
                except ValueError:
                    raise DatasetError(f"{path}:{lineno}: face indices are not integers: {line.strip()!r}") from None
                if len(idx) < 3:
                    raise DatasetError(f"{path}:{lineno}: a face needs at least 3 vertices")
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                faces += [[idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1)]
    if not verts:
        raise DatasetError(f"{path}: no vertices ('v x y z' lines)")
    v = np.asarray(verts, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64) if faces else None
    if f is not None and (f.min() < 0 or f.max() >= len(v)):
        raise DatasetError(f"{path}: a face refers to a vertex that does not exist ({len(v)} vertices)")
    return v, f


def write_obj(path: Path, vertices: np.ndarray, triangles: np.ndarray | None = None) -> None:
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    if triangles is not None:
        lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in triangles]
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text("\n".join(lines) + "\n")


def load_csv(csv_path: Path, scale: float = 1.0, solve_missing: bool = True, stabilise: bool = True) -> FaceData:
    """Import a CSV + OBJ dataset (see the module docstring)."""
    csv_path = Path(csv_path)
    if not csv_path.is_file():
        raise DatasetError(f"{csv_path}: CSV file not found")
    with csv_path.open(newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise DatasetError(f"{csv_path}: empty CSV (expected a header: identity,expression,obj,...)") from None
        rows = [(n, r) for n, r in enumerate(reader, 2) if any(c.strip() for c in r)]
    missing = [c for c in REQUIRED_COLUMNS if c not in header]
    if missing:
        raise DatasetError(f"{csv_path}:1: missing column(s) {', '.join(missing)} (header: {', '.join(header)})")
    col = {h: i for i, h in enumerate(header)}
    extra = [h for h in header if h not in REQUIRED_COLUMNS and h not in BLENDSHAPE_INDEX]
    if extra:
        raise DatasetError(f"{csv_path}:1: unknown column(s) {', '.join(extra)}; blendweight columns must be "
                           f"blendshape names such as {BLENDSHAPE_NAMES[25]}")
    bw_cols = [(h, BLENDSHAPE_INDEX[h]) for h in header if h in BLENDSHAPE_INDEX]
    if not rows:
        raise DatasetError(f"{csv_path}: no data rows")

    ident_names: list[str] = []
    ident_of: dict[str, int] = {}
    identity, weights, meshes, expr_names = [], [], [], []
    neutral_row: dict[int, int] = {}
    n_vertices, faces0 = None, None
    for lineno, r in rows:
        if len(r) != len(header):
            raise DatasetError(f"{csv_path}:{lineno}: {len(r)} cells, the header has {len(header)}")
        ident, expr, obj = r[col["identity"]].strip(), r[col["expression"]].strip(), r[col["obj"]].strip()
        if not ident or not expr or not obj:
            raise DatasetError(f"{csv_path}:{lineno}: identity, expression and obj must not be empty")
        v, f = read_obj(csv_path.parent / obj)
        if n_vertices is None:
            n_vertices, faces0 = len(v), f
        elif len(v) != n_vertices:
            raise DatasetError(f"{csv_path}:{lineno}: {obj} has {len(v)} vertices, the first mesh has {n_vertices} "
                               "(all meshes must share one topology)")
        elif f is not None and faces0 is not None and (f.shape != faces0.shape or not np.array_equal(f, faces0)):
            raise DatasetError(f"{csv_path}:{lineno}: {obj} has different faces from the first mesh (shared topology)")
        i = ident_of.setdefault(ident, len(ident_names))
        if i == len(ident_names):
            ident_names.append(ident)
        w = np.full(BLENDSHAPE_COUNT, np.nan)
        cells = [(name, k, r[col[name]].strip()) for name, k in bw_cols]
        if any(c for _, _, c in cells):
            w[:] = 0.0
            for name, k, c in cells:
                if not c:
                    continue
                try:
                    val = float(c)
                except ValueError:
                    raise DatasetError(f"{csv_path}:{lineno}: blendweight {name}={c!r} is not a number") from None
                if not np.isfinite(val) or not -10.0 <= val <= 10.0:
                    raise DatasetError(f"{csv_path}:{lineno}: blendweight {name}={c!r} is out of range")
                w[k] = val
        if expr == "neutral":
            if i in neutral_row:
                raise DatasetError(f"{csv_path}:{lineno}: identity {ident!r} has a second neutral row "
                                   f"(first on line {neutral_row[i]})")
            neutral_row[i] = lineno
            w[:] = 0.0
        identity.append(i)
        weights.append(w)
        meshes.append(v * scale)
        expr_names.append(expr)
    no_neutral = [ident_names[i] for i in range(len(ident_names)) if i not in neutral_row]
    if no_neutral:
        raise DatasetError(f"{csv_path}: identity(ies) without a 'neutral' row: {', '.join(no_neutral)}")
    identity_a = np.asarray(identity, dtype=np.int64)
    meshes_a = np.asarray(meshes)
    neutrals = np.stack([meshes_a[[r for r, e in enumerate(expr_names) if identity_a[r] == i and e == "neutral"][0]]
                         for i in range(len(ident_names))])
    data = FaceData(neutrals, identity_a, np.asarray(weights), meshes_a, ident_names, expr_names)
    if solve_missing and np.isnan(data.weights).any():
        from .blendweights import fill_missing_blendweights

        fill_missing_blendweights(data, stabilise=stabilise)
    return data


def export_csv(data: FaceData, out_dir: Path, triangles: np.ndarray | None = None, with_weights: bool = True) -> Path:
    """Write ``data`` as OBJ files + data.csv under ``out_dir`` (the import format)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    csv_path = out_dir / "data.csv"
    with csv_path.open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(list(REQUIRED_COLUMNS) + (list(BLENDSHAPE_NAMES) if with_weights else []))
        for r in range(len(data.identity)):
            ident = data.identity_names[data.identity[r]]
            rel = f"{ident}/{data.expression_names[r]}.obj"
            write_obj(out_dir / rel, data.meshes[r], triangles)
            cells = [f"{x:.6g}" for x in data.weights[r]] if with_weights else []
            wr.writerow([ident, data.expression_names[r], rel] + cells)
    return csv_path


def export_from_server(data_dir: Path, out_csv: Path, frames_per_expression: int = 1, log=print) -> dict:
    """Write the server's recorded face data as OBJ + CSV (see the module docstring); returns a summary."""
    import sqlite3
    from contextlib import closing

    from common.data_folder import DATABASE_FILENAME
    from common.face_data import NEUTRAL, capture_sessions, session_frames

    if frames_per_expression < 1:
        raise DatasetError(f"--frames-per-expression must be at least 1, got {frames_per_expression}")
    data_dir = Path(data_dir)
    db_path = data_dir / DATABASE_FILENAME
    if not db_path.is_file():
        raise DatasetError(f"{db_path}: no Mimic database here; pass the server's --data-dir (default ./data)")
    out_csv = Path(out_csv)
    out_dir = out_csv.parent
    try:
        from .topology import load_topology

        triangles = load_topology().triangles
    except FileNotFoundError:  # the OBJs are still valid without faces
        triangles = None
    summary = {"identities": 0, "rows": 0, "skipped_sessions": []}
    # Read-only: exporting must never change (or lock for writing) what the server stores.
    with closing(sqlite3.connect(f"file:{db_path}?mode=ro", uri=True)) as conn:
        conn.row_factory = sqlite3.Row
        try:
            sessions = capture_sessions(conn)
        except sqlite3.OperationalError as exc:
            raise DatasetError(f"{db_path}: no face data tables ({exc}); start the server once to migrate it") from None
        rows: list[list[str]] = []
        for sess in sessions:
            by_expr = session_frames(conn, data_dir, sess["id"])
            ident = f"p{sess['performer_id']}-s{sess['id']}"
            if NEUTRAL not in by_expr:
                summary["skipped_sessions"].append(sess["id"])
                log(f"skipping capture session {sess['id']}: it has no neutral frames")
                continue
            summary["identities"] += 1
            for name, frames in by_expr.items():
                runs = [np.arange(frames.frame_count)] if name == NEUTRAL else \
                    np.array_split(np.arange(frames.frame_count), min(frames_per_expression, frames.frame_count))
                for j, idx in enumerate(runs):
                    verts = frames.vertices[idx].astype(np.float64).mean(axis=0).reshape(-1, 3)
                    shapes = np.zeros(BLENDSHAPE_COUNT) if name == NEUTRAL else \
                        frames.blendshapes[idx].astype(np.float64).mean(axis=0)
                    stem = name.replace(" ", "_") if len(runs) == 1 else f"{name.replace(' ', '_')}_{j + 1}"
                    rel = f"{ident}/{stem}.obj"
                    write_obj(out_dir / rel, verts, triangles)
                    rows.append([ident, name, rel] + [f"{x:.6g}" for x in shapes])
    if not rows:
        raise DatasetError(f"{db_path}: no capture session has neutral frames; record neutral first")
    out_dir.mkdir(parents=True, exist_ok=True)
    tmp = out_csv.with_suffix(".tmp")
    with tmp.open("w", newline="") as fh:
        wr = csv.writer(fh)
        wr.writerow(list(REQUIRED_COLUMNS) + list(BLENDSHAPE_NAMES))
        wr.writerows(rows)
    tmp.replace(out_csv)
    summary["rows"] = len(rows)
    return summary


def split_identities(data: FaceData, test: int | list[str]) -> tuple[FaceData, FaceData]:
    """Hold out identities: the last ``test`` of them (CSV order) or those named."""
    if isinstance(test, int):
        if not 0 < test < data.n_identities:
            raise ValueError(f"cannot hold out {test} of {data.n_identities} identities")
        test_ids = list(range(data.n_identities - test, data.n_identities))
    else:
        unknown = [t for t in test if t not in data.identity_names]
        if unknown:
            raise ValueError(f"unknown identities: {', '.join(unknown)}")
        test_ids = [data.identity_names.index(t) for t in test]
    train_ids = [i for i in range(data.n_identities) if i not in test_ids]
    return data.subset(train_ids), data.subset(test_ids)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m training.vae.dataset", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    ex = sub.add_parser("export-synthetic", help="write a synthetic dataset as OBJ + CSV")
    ex.add_argument("out_dir", type=Path)
    ex.add_argument("--preset", default="tiny")
    ex.add_argument("--identities", type=int)
    ex.add_argument("--expressions", type=int)
    ex.add_argument("--seed", type=int, default=0)
    ex.add_argument("--no-weights", action="store_true", help="leave the blendweight columns out")
    fs = sub.add_parser("from-server", help="the app's recorded face data (server data folder) as OBJ + CSV")
    fs.add_argument("--data-dir", type=Path, required=True, help="the server's data folder (holds mimic.sqlite3)")
    fs.add_argument("out_csv", type=Path, help="CSV to write; OBJs go into folders beside it")
    fs.add_argument("--frames-per-expression", type=int, default=1,
                    help="rows per recorded expression: its frames split into this many runs, one mean each")
    ck = sub.add_parser("check", help="import a CSV dataset and print a summary")
    ck.add_argument("csv", type=Path)
    ck.add_argument("--scale", type=float, default=1.0)
    args = ap.parse_args(argv)
    if args.cmd == "export-synthetic":
        from .config import preset
        from .synthetic import generate
        from .topology import load_topology

        cfg = preset(args.preset)
        data = generate(args.identities or cfg.train_identities, args.expressions or cfg.expressions_per_identity,
                        args.seed)
        path = export_csv(data, args.out_dir, load_topology().triangles, with_weights=not args.no_weights)
        print(f"wrote {len(data.identity)} meshes of {data.n_identities} identities: {path}")
        return 0
    if args.cmd == "from-server":
        try:
            res = export_from_server(args.data_dir, args.out_csv, args.frames_per_expression)
        except DatasetError as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 1
        print(f"wrote {res['rows']} meshes of {res['identities']} identities: {args.out_csv}")
        return 0
    try:
        data = load_csv(args.csv, scale=args.scale)
    except DatasetError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"{args.csv}: {data.n_identities} identities, {len(data.identity)} meshes, "
          f"{data.meshes.shape[1]} vertices")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
