"""Imports read in pieces (server/json_stream.py, take_format/stream.py, set_import.py): the same
verdicts and the same stored data as reading the whole file, whatever the key order or where the
read window's edges fall, nothing left behind by a refused file, and the server answering while an
import is read."""

from __future__ import annotations

import io
import json
import threading

import pytest

from server.api import takes as takes_api
from server.app import create_app
from server.api.schemas import ExpressionSetExport
from server.take_format import INVALID_VARIANTS, TakeFormatError, apply_variant, parse_take, serialize_take, to_json, vector_take
from server.take_format.bench import long_take
from server.take_format.stream import NotUtf8, parse_take_file
from tests.server_kit import api_client, make_settings
from tests.test_server_expressions import create_set, fill_set

JSON = {"content-type": "application/json"}
TAKE = vector_take()
TEXT = serialize_take(TAKE)
WINDOWS = [None, 7, 1000]  # characters read at a time: the default, and edges everywhere


def whole(text: str):
    try:
        return "ok", parse_take(text)
    except TakeFormatError as exc:
        return "refused", str(exc)


def streamed(text: str, window: int | None):
    data = text.encode("utf-8")
    out = io.BytesIO()
    try:
        return "ok", parse_take_file(io.BytesIO(data), len(data), out, chunk_chars=window), out.getvalue()
    except TakeFormatError as exc:
        return "refused", str(exc), None


def assert_same(text: str, window: int | None) -> None:
    expected, got = whole(text), streamed(text, window)
    assert got[0] == expected[0], (expected, got)
    if expected[0] == "refused":
        assert got[1] == expected[1]
        return
    take = expected[1]
    assert got[1].take == {k: v for k, v in take.items() if k != "frames"}
    assert got[1].frame_count == len(take["frames"]) and got[1].last_t_ms == take["frames"][-1]["tMs"]
    assert got[2] == "".join(to_json(f) + "\n" for f in take["frames"]).encode()
    assert got[1].frames_bytes == len(got[2])


def stored_files(settings, folder: str) -> list[str]:
    base = settings.data_dir / folder
    return sorted(str(p.relative_to(base)) for p in base.rglob("*") if p.is_file()) if base.exists() else []


# --- takes: the same verdict as parse_take ------------------------------------------------------------------


@pytest.mark.parametrize("window", WINDOWS)
def test_every_invalid_vector_is_refused_in_the_whole_parsers_words(window):
    for variant in INVALID_VARIANTS:
        text = apply_variant(TAKE, TEXT, variant)
        expected, got = whole(text), streamed(text, window)
        assert expected[0] == got[0] == "refused", variant["name"]
        assert got[1] == expected[1], variant["name"]


def _reshaped() -> dict[str, str]:
    doc = json.loads(TEXT)
    late_header = {k: doc[k] for k in ("frames", "track", "recognizer", "format", "schemaVersion", "name")} | doc
    twice = TEXT.replace('"frames":', '"frames":[{"tMs":0,"face":false}],"frames":', 1)
    return {
        "as exported": TEXT,
        "indented": json.dumps(doc, indent=2, ensure_ascii=False),
        "frames before the recognizer": json.dumps(late_header),
        "unknown keys": json.dumps({"futureKey": {"a": [1, {"b": "ü"}]}, **doc, "another": [[[]]]}),
        "frames given twice (the last counts)": twice,
        "trailing whitespace": TEXT + " \n\t",
    }


@pytest.mark.parametrize("window", WINDOWS)
@pytest.mark.parametrize("shape", list(_reshaped()))
def test_a_valid_take_in_any_shape_gives_the_same_take_and_frame_lines(shape, window):
    assert_same(_reshaped()[shape], window)


def _two_faults() -> dict[str, str]:
    def edit(fn) -> str:
        doc = json.loads(TEXT)
        fn(doc)
        return json.dumps(doc)

    def rule_then_schema(d):  # frame 2 breaks a rule, the track the schema: the schema speaks first
        d["frames"][2]["tMs"] = 10
        d["track"] = 5

    def late_frame_schema(d):  # frame 1 breaks a rule, frame 3 the schema
        d["frames"][1]["tMs"] = 0
        d["frames"][3]["landmarks"] = "x"

    def header_after_frames(d):  # a frame and the name are both wrong: name comes first in the schema
        d["frames"][0]["face"] = "yes"
        d["name"] = 5

    return {
        "rule, then schema": edit(rule_then_schema),
        "rule, then a later frame's schema": edit(late_frame_schema),
        "frame and name": edit(header_after_frames),
        "schema fault, then not JSON": edit(header_after_frames)[:-40],
        "no frames key": edit(lambda d: d.pop("frames")),
        "frames not a list": edit(lambda d: d.update(frames="abc")),
        "frames not objects": edit(lambda d: d.update(frames=[1, 2])),
        "a list of takes": "[" + TEXT + "]",
        "text after the take": TEXT + " x",
        "a byte-order mark": "\ufeff" + TEXT,
    }


@pytest.mark.parametrize("window", WINDOWS)
@pytest.mark.parametrize("case", list(_two_faults()))
def test_the_first_fault_is_the_one_the_whole_parser_names(case, window):
    assert_same(_two_faults()[case], window)


def test_text_that_is_not_utf8_names_the_same_byte():
    data = TEXT.encode()
    at = data.index(b'"label":"wink"') + 9
    bad = data[:at] + b"\xc3(" + data[at + 2 :]
    with pytest.raises(UnicodeDecodeError) as whole_error:
        bad.decode("utf-8")
    with pytest.raises(NotUtf8) as streamed_error:
        parse_take_file(io.BytesIO(bad), len(bad), io.BytesIO())
    assert streamed_error.value.byte == whole_error.value.start


# --- takes through the API ----------------------------------------------------------------------------------


def test_a_take_larger_than_the_memory_spool_imports_and_exports_byte_for_byte(client, settings):
    text = serialize_take(long_take(150))  # ~1.6 MB: past the 1 MB kept in memory, so spooled to disk
    assert len(text) > 1024**2
    res = client.post("/api/takes/import", content=text.encode(), headers=JSON)
    assert res.status_code == 201, res.text
    assert res.json()["frameCount"] == 150
    assert client.get(f"/api/takes/{res.json()['id']}/export.json").text == text
    assert stored_files(settings, "tmp") == []  # the spool and the staged frames are gone


def test_a_long_take_with_a_fault_in_its_last_frame_stores_nothing(client, settings):
    take = long_take(150)
    take["frames"][-1]["blendshapes"] = take["frames"][-1]["blendshapes"][:-1]
    res = client.post("/api/takes/import", content=serialize_take(take).encode(), headers=JSON)
    assert res.status_code == 422
    assert res.json()["detail"] == "take not imported: frame 149: blendshapes has 51 values; expected 52"
    assert client.get("/api/takes").json() == []
    assert stored_files(settings, "takes") == [] and stored_files(settings, "tmp") == []


def test_the_server_answers_while_an_import_is_read(client, monkeypatch):
    reading, answered = threading.Event(), threading.Event()
    real = takes_api.parse_take_file

    def parse_after_health_answered(*args, **kwargs):
        reading.set()
        # If the import were read on the event loop, /api/health could not answer now.
        assert answered.wait(30), "/api/health did not answer while the import was being read"
        return real(*args, **kwargs)

    monkeypatch.setattr(takes_api, "parse_take_file", parse_after_health_answered)
    results = []
    importer = threading.Thread(target=lambda: results.append(client.post("/api/takes/import", content=TEXT.encode(), headers=JSON)))
    importer.start()
    assert reading.wait(30)
    health = client.get("/api/health")
    answered.set()
    importer.join(60)
    assert health.status_code == 200
    assert results and results[0].status_code == 201, results and results[0].text


# --- expression sets ----------------------------------------------------------------------------------------


def _exported(client) -> dict:
    s = fill_set(client, create_set(client, expressions=["wink"]), n=12, landmarks=True)
    return json.loads(client.get(f"/api/sets/{s['id']}/export").content)


def _recording_hashes(client, set_id: int) -> list[list[str]]:
    s = client.get(f"/api/sets/{set_id}").json()
    return [[r["sha256"] for r in client.get(f"/api/expressions/{e['id']}/recordings").json()] for e in s["expressions"]]


def test_a_set_file_with_its_recordings_before_its_set_imports_the_same(client):
    doc = _exported(client)
    original = _recording_hashes(client, 1)
    backwards = dict(reversed(list(doc.items())))  # model, expressions, set, ...: recordings before their blocks
    assert list(backwards).index("expressions") < list(backwards).index("set")
    res = client.post("/api/sets/import", content=json.dumps(backwards), headers=JSON)
    assert res.status_code == 201, res.text
    assert _recording_hashes(client, res.json()["id"]) == original


def test_set_schema_faults_are_listed_as_a_check_of_the_whole_file_lists_them(client, settings):
    doc = _exported(client)
    doc["expressions"][1]["recordings"][0]["frames"][3]["timestampMs"] = "soon"
    doc["expressions"][0]["recordings"][0]["featureSchemaVersion"] = "one"
    doc["expressions"][1]["name"] = ""
    doc["set"]["featureBlocks"] = ["eq5", "nope"]
    doc["model"] = 7
    before = stored_files(settings, "recordings")
    res = client.post("/api/sets/import", content=json.dumps(doc), headers=JSON)
    assert res.status_code == 422
    with pytest.raises(Exception) as whole_check:
        ExpressionSetExport.model_validate(doc)
    expected = [(["body", *e["loc"]], e["type"]) for e in whole_check.value.errors()]
    assert [(e["loc"], e["type"]) for e in res.json()["errors"]] == expected
    assert res.json()["detail"].startswith("import file is not a valid Mimic expression-set export: set.featureBlocks[1]")
    assert stored_files(settings, "recordings") == before and stored_files(settings, "tmp") == []


def test_a_bad_recording_late_in_a_set_file_removes_the_recordings_already_written(client, settings):
    doc = _exported(client)
    doc["expressions"][1]["recordings"].append(json.loads(json.dumps(doc["expressions"][1]["recordings"][0])))
    doc["expressions"][1]["recordings"][1]["frames"][5]["landmarks"] = [[0.5, 0.5]] * 477
    before = stored_files(settings, "recordings")
    res = client.post("/api/sets/import", content=json.dumps(doc), headers=JSON)
    assert res.status_code == 422
    assert "expressions[1] ('wink') recordings[1]: frame 5, landmarks must be 478x3" in res.json()["detail"]
    assert stored_files(settings, "recordings") == before  # expressions[0] and [1][0] were written, then removed
    assert len(client.get("/api/sets").json()) == 1 and stored_files(settings, "tmp") == []


def test_files_an_interrupted_import_left_in_tmp_are_removed_at_the_next_start(tmp_path):
    settings = make_settings(tmp_path)
    with api_client(create_app(settings)) as c:
        assert c.post("/api/takes/import", content=TEXT.encode(), headers=JSON).status_code == 201
    left = settings.data_dir / "tmp" / ".tmp-crashed-import.ndjson"  # as a crash mid-import leaves it
    left.write_bytes(b'{"tMs":0')
    with api_client(create_app(settings)) as c:
        assert not left.exists()
        assert c.get("/api/takes/1/export.json").text == TEXT
