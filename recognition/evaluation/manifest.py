"""The evaluation manifest (issue 3 item 12): one CSV row per training segment or test label.

Columns ``path,label,role,subject,start_s,end_s`` (any order, extra columns ignored):

- ``path``: an image (png, jpg/jpeg, bmp, tif/tiff) or a video (mp4, webm, mov, avi), told apart by
  extension; a relative path is relative to the manifest's folder.
- ``label``: free text, normalised by ``normalise_label`` (``Happy`` → ``joy``).
- ``role``: ``train`` (material to train the subject's set from) or ``test`` (ground truth).
- ``subject``: whose set this row belongs to; each subject is trained and scored on its own.
- ``start_s``/``end_s``: seconds into a video, both empty (the whole file) or both numbers with
  0 ≤ start < end. Images never carry times.

A test video has one row per labelled interval; time no test row covers is neutral. Rows are
numbered like a spreadsheet (the header is row 1) so an error points at what the user sees.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from .labels import normalise_label

__all__ = [
    "COLUMNS",
    "IMAGE_EXTENSIONS",
    "VIDEO_EXTENSIONS",
    "ROLES",
    "ManifestProblem",
    "ManifestError",
    "ManifestRow",
    "VideoTest",
    "ImageTest",
    "Subject",
    "Manifest",
    "media_kind",
    "parse_manifest",
]

COLUMNS: tuple[str, ...] = ("path", "label", "role", "subject", "start_s", "end_s")
IMAGE_EXTENSIONS: frozenset[str] = frozenset({".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff"})
VIDEO_EXTENSIONS: frozenset[str] = frozenset({".mp4", ".webm", ".mov", ".avi"})
ROLES: tuple[str, ...] = ("train", "test")


@dataclass(frozen=True)
class ManifestProblem:
    """One thing wrong with the manifest. ``row`` is the spreadsheet row (header = 1), ``None`` for
    problems with the file as a whole."""

    row: int | None
    message: str

    def __str__(self) -> str:
        return f"row {self.row}: {self.message}" if self.row is not None else self.message


class ManifestError(ValueError):
    """The manifest cannot be used; ``problems`` lists every problem found, not just the first."""

    def __init__(self, source: Path, problems: list[ManifestProblem]):
        self.source = source
        self.problems = tuple(problems)
        lines = "\n".join(f"  {p}" for p in self.problems)
        super().__init__(f"{source}: {len(self.problems)} problem(s):\n{lines}")


@dataclass(frozen=True)
class ManifestRow:
    """One valid row. ``start_s``/``end_s`` are both ``None`` for a whole file."""

    row: int
    path_text: str  # as written in the manifest; what reports show
    path: Path  # resolved against the manifest's folder
    media: str  # "image" | "video"
    label: str  # normalised
    role: str  # "train" | "test"
    subject: str
    start_s: float | None
    end_s: float | None

    @property
    def whole_file(self) -> bool:
        """True when the row covers the whole image or video."""
        return self.start_s is None


@dataclass(frozen=True)
class VideoTest:
    """One test video of a subject: its ground-truth rows (a row per labelled interval) and the
    spans of the same file that are the subject's training material, which scoring must skip so
    the recogniser is not credited (or blamed) for reacting to what it was trained on."""

    path: Path
    path_text: str
    rows: tuple[ManifestRow, ...]
    excluded_s: tuple[tuple[float, float], ...]  # [start, end) seconds; end may be math.inf


@dataclass(frozen=True)
class ImageTest:
    """One test image of a subject and its true label."""

    path: Path
    path_text: str
    label: str
    row: int


@dataclass(frozen=True)
class Subject:
    """All rows of one subject, in manifest order."""

    name: str
    train: tuple[ManifestRow, ...]
    test: tuple[ManifestRow, ...]

    @property
    def uses_canonical(self) -> bool:
        """No train rows: the subject is scored by the default canonical recogniser."""
        return not self.train

    @property
    def train_labels(self) -> tuple[str, ...]:
        """Sorted distinct labels of the train rows (neutral included when present)."""
        return tuple(sorted({r.label for r in self.train}))

    @property
    def test_videos(self) -> tuple[VideoTest, ...]:
        """Test videos in first-appearance order."""
        by_path: dict[Path, list[ManifestRow]] = {}
        for r in self.test:
            if r.media == "video":
                by_path.setdefault(r.path, []).append(r)
        out = []
        for path, rows in by_path.items():
            excluded = sorted(_span(t) for t in self.train if t.path == path)
            out.append(VideoTest(path, rows[0].path_text, tuple(rows), tuple(excluded)))
        return tuple(out)

    @property
    def test_images(self) -> tuple[ImageTest, ...]:
        """Test images in manifest order."""
        return tuple(ImageTest(r.path, r.path_text, r.label, r.row) for r in self.test if r.media == "image")


@dataclass(frozen=True)
class Manifest:
    """A parsed, validated manifest. ``warnings`` are things that are legal but probably not meant
    (a subject with nothing to test)."""

    source: Path
    rows: tuple[ManifestRow, ...]
    subjects: tuple[Subject, ...]  # first-appearance order
    warnings: tuple[str, ...]


def media_kind(path: str | Path) -> str | None:
    """``"image"``, ``"video"`` or ``None`` (unsupported) from the file extension, case-insensitive."""
    ext = Path(path).suffix.lower()
    if ext in IMAGE_EXTENSIONS:
        return "image"
    if ext in VIDEO_EXTENSIONS:
        return "video"
    return None


def parse_manifest(source: str | Path) -> Manifest:
    """Read and validate a manifest; raises ``ManifestError`` listing every problem (missing or
    duplicated column, blank field, unknown role, unsupported extension, missing file, bad number,
    only one of start_s/end_s, start ≥ end, an image row with times, overlapping test intervals of
    one video, test material that is also the same subject's training material)."""
    source = Path(source)
    try:
        # utf-8-sig: spreadsheets commonly save CSV with a byte-order mark that would otherwise
        # end up glued to the first column name.
        text = source.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ManifestError(source, [ManifestProblem(None, f"cannot read the manifest: {exc.strerror or exc}")])
    base = source.parent

    problems: list[ManifestProblem] = []
    reader = csv.reader(text.splitlines(keepends=True))
    records: list[tuple[int, list[str]]] = []
    next_row = 1
    try:
        for fields in reader:
            records.append((next_row, fields))
            next_row = reader.line_num + 1
    except csv.Error as exc:
        problems.append(ManifestProblem(next_row, f"malformed CSV: {exc}"))

    records = [(n, f) for n, f in records if any(x.strip() for x in f)]
    if not records:
        raise ManifestError(source, problems or [ManifestProblem(None, "the manifest is empty (no header)")])
    header_row, header = records[0]
    names = [h.strip().lower() for h in header]
    dupes = sorted({n for n in names if n and names.count(n) > 1})
    missing = [c for c in COLUMNS if c not in names]
    if dupes:
        problems.append(ManifestProblem(header_row, f"duplicated column(s): {', '.join(dupes)}"))
    if missing:
        problems.append(ManifestProblem(header_row, f"missing column(s): {', '.join(missing)} (need {','.join(COLUMNS)})"))
    if dupes or missing:
        raise ManifestError(source, problems)
    index = {c: names.index(c) for c in COLUMNS}

    rows: list[ManifestRow] = []
    for row_no, fields in records[1:]:
        row, row_problems = _parse_row(row_no, fields, len(names), index, base)
        problems.extend(row_problems)
        if row is not None:
            rows.append(row)
    if len(records) == 1:
        problems.append(ManifestProblem(None, "the manifest has a header but no rows"))

    problems.extend(_cross_row_problems(rows))
    if problems:
        raise ManifestError(source, sorted(problems, key=lambda p: (p.row is not None, p.row or 0)))

    subjects = _group(rows)
    warnings = tuple(f"subject {s.name!r} has no test rows; nothing to score" for s in subjects if not s.test)
    return Manifest(source, tuple(rows), subjects, warnings)


def _parse_row(
    row_no: int, fields: list[str], width: int, index: dict[str, int], base: Path
) -> tuple[ManifestRow | None, list[ManifestProblem]]:
    problems: list[ManifestProblem] = []

    def bad(msg: str) -> None:
        problems.append(ManifestProblem(row_no, msg))

    if len(fields) != width:
        # A short row is read as far as it goes: its other problems are still worth reporting.
        bad(f"expected {width} fields like the header, got {len(fields)}")
    get = {c: (fields[i].strip() if i < len(fields) else "") for c, i in index.items()}

    path_text, subject = get["path"], get["subject"]
    label = normalise_label(get["label"])
    role = get["role"].lower()
    media = None
    path = None
    if not path_text:
        bad("empty path")
    else:
        path = Path(path_text).expanduser()
        path = path if path.is_absolute() else base / path
        media = media_kind(path)
        if media is None:
            bad(
                f"unsupported file type {path.suffix or '(no extension)'!r} for {path_text!r} "
                f"(images: {_exts(IMAGE_EXTENSIONS)}; videos: {_exts(VIDEO_EXTENSIONS)})"
            )
        if not path.is_file():
            bad(f"missing file {path_text!r} (looked for {path})")
    if not label:
        bad("empty label")
    if role not in ROLES:
        bad(f"unknown role {get['role']!r} (expected train or test)")
    if not subject:
        bad("empty subject")

    start, ok_start = _number(get["start_s"], "start_s", bad)
    end, ok_end = _number(get["end_s"], "end_s", bad)
    if ok_start and ok_end:
        if (start is None) != (end is None):
            bad("start_s and end_s must both be empty (whole file) or both be numbers")
        elif start is not None and end is not None:
            if media == "image":
                bad("an image row cannot have start_s/end_s (an image is one frame)")
            elif start >= end:
                bad(f"start_s ({start:g}) must be less than end_s ({end:g})")

    if problems:
        return None, problems
    assert path is not None and media is not None
    return ManifestRow(row_no, path_text, path, media, label, role, subject, start, end), problems


def _number(text: str, name: str, bad) -> tuple[float | None, bool]:
    if not text:
        return None, True
    try:
        value = float(text)
    except ValueError:
        bad(f"{name} is not a number: {text!r}")
        return None, False
    if not math.isfinite(value):
        bad(f"{name} must be a finite number of seconds, got {text!r}")
        return None, False
    if value < 0:
        bad(f"{name} must be ≥ 0, got {text!r}")
        return None, False
    return value, True


def _exts(exts: frozenset[str]) -> str:
    return ", ".join(sorted(e.lstrip(".") for e in exts))


def _span(row: ManifestRow) -> tuple[float, float]:
    return (0.0, math.inf) if row.start_s is None else (row.start_s, row.end_s)  # type: ignore[return-value]


def _overlaps(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] < b[1] and b[0] < a[1]


def _cross_row_problems(rows: list[ManifestRow]) -> list[ManifestProblem]:
    """Problems only visible across rows: two truths at one instant, or test material that is also
    training material of the same subject (which would make the scores meaningless)."""
    problems: list[ManifestProblem] = []
    tests: dict[Path, list[ManifestRow]] = {}
    trains: dict[tuple[str, Path], list[ManifestRow]] = {}
    for r in rows:
        if r.role == "test":
            tests.setdefault(r.path, []).append(r)
        else:
            trains.setdefault((r.subject, r.path), []).append(r)

    for path, group in tests.items():
        for i, r in enumerate(group):
            for earlier in group[:i]:
                if earlier.subject != r.subject:
                    continue
                if r.media == "image":
                    problems.append(ManifestProblem(r.row, f"{r.path_text!r} is already a test image in row {earlier.row}"))
                    break
                if _overlaps(_span(r), _span(earlier)):
                    problems.append(
                        ManifestProblem(
                            r.row,
                            f"test interval {_describe(r)} of {r.path_text!r} overlaps row {earlier.row} "
                            f"({_describe(earlier)}); a video has one true label at a time",
                        )
                    )
                    break
            for t in trains.get((r.subject, path), []):
                if _overlaps(_span(r), _span(t)):
                    problems.append(
                        ManifestProblem(
                            r.row,
                            f"test {_describe(r)} of {r.path_text!r} overlaps training row {t.row} "
                            f"({_describe(t)}) of the same subject",
                        )
                    )
                    break
    return problems


def _describe(r: ManifestRow) -> str:
    return "whole file" if r.start_s is None else f"{r.start_s:g}–{r.end_s:g} s"


def _group(rows: list[ManifestRow]) -> tuple[Subject, ...]:
    order: dict[str, tuple[list[ManifestRow], list[ManifestRow]]] = {}
    for r in rows:
        train, test = order.setdefault(r.subject, ([], []))
        (train if r.role == "train" else test).append(r)
    return tuple(Subject(name, tuple(tr), tuple(te)) for name, (tr, te) in order.items())

