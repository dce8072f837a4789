"""Numbers and names at the API's edge (issue 16, item 3): every id, time and count has a range, so a
huge, non-finite or out-of-range value is a 422 naming the field, never a 500; names refuse control
and bidirectional control characters, saying which character where; an import holding NaN or
Infinity is refused, not stored as null; and a refused or failed append leaves the take's frames file
at its committed length. After every refusal, what is stored is what it was."""

from __future__ import annotations

import json
import os
import re
import sqlite3

import numpy as np
import pytest

from server import takes as store
from server.queries import takes as take_rows
from server.take_format import TakeFormatError, parse_take, serialize_take, vector_take
from server.take_format.limits import MAX_DB_ID, MAX_TAKE_MS
from tests.test_server_expressions import _exported, frames as recording_frames
from tests.test_server_takes import finish_body, frames, record, start_take, stored

HUGE = 99999999999999999999  # > 2**63 - 1: SQLite cannot bind it
JSON_HEADERS = {"content-type": "application/json"}


def post_raw(client, url, text, method="POST"):
    """A JSON body sent as text, so it may hold what JSON cannot (NaN) or Python's encoder will not write."""
    return client.request(method, url, content=text.encode("utf-8"), headers=JSON_HEADERS)


def everything(client, settings) -> dict:
    """What a user can see is stored, plus the files behind it."""
    sets = client.get("/api/sets").json()
    return {
        "takes": client.get("/api/takes").json(),
        "sets": [client.get(f"/api/sets/{s['id']}").json() for s in sets],
        "performers": client.get("/api/face-data/performers").json(),
        "take_files": stored(settings),
        "files": sorted(str(p.relative_to(settings.data_dir)) for p in settings.data_dir.rglob("*") if p.is_file() and "mimic.db" not in p.name),
    }


def post_failing(client, url, error: type[BaseException], **kwargs) -> None:
    """A request the server cannot complete: the error either reaches the test client or is a 5xx reply."""
    try:
        res = client.post(url, **kwargs)
    except error:
        return
    assert res.status_code >= 500, res.text


def frames_length(settings, take_id) -> int:
    path = store.take_folder(settings.data_dir, take_id) / store.FRAMES_FILE
    return path.stat().st_size if path.exists() else 0


# --- ids ----------------------------------------------------------------------------------------------------


def _id_routes(client) -> list[tuple[str, str, list[str], str | None]]:
    """Every (method, path, its integer path parameters, body media type) the OpenAPI lists."""
    schema = client.get("/api/openapi.json").json()
    base = schema.get("servers", [{"url": ""}])[0]["url"].rstrip("/")  # the paths are relative to /api
    out = []
    for path, operations in schema["paths"].items():
        for method, op in operations.items():
            ints = [p["name"] for p in op.get("parameters", []) if p["in"] == "path" and p["schema"].get("type") == "integer"]
            if ints:
                content = list(op.get("requestBody", {}).get("content", {}))
                out.append((method.upper(), base + path, ints, content[0] if content else None))
    return out


def _send(client, method, path, media_type):
    if media_type is None:
        return client.request(method, path)
    body = b"{}" if media_type == "application/json" else b"not really a video"
    return client.request(method, path, content=body, headers={"content-type": media_type.replace("/*", "/webm")})


def test_every_id_route_is_covered(client):
    # The sweep below reads the routes from the OpenAPI: it must find the ones the review named.
    paths = {path for _, path, _, _ in _id_routes(client)}
    for expected in ("/api/takes/{takeId}", "/api/sets/{setId}", "/api/expressions/{expressionId}", "/api/recordings/{recordingId}",
                     "/api/jobs/{jobId}", "/api/models/{modelId}", "/api/face-data/performers/{performerId}",
                     "/api/face-data/sessions/{sessionId}/frames"):  # fmt: skip
        assert expected in paths


@pytest.mark.parametrize("bad", [HUGE, MAX_DB_ID + 1, 0, -5])
def test_an_id_out_of_range_is_a_422_naming_it_on_every_route(client, settings, bad):
    take_id = record(client, seconds=1)
    client.post("/api/sets", json={"name": "kept"})
    before = everything(client, settings)
    for method, path, ints, media_type in _id_routes(client):
        url = path
        for name in ints:
            url = url.replace("{" + name + "}", str(bad))
        res = _send(client, method, url, media_type)
        assert res.status_code == 422, (method, url, res.status_code, res.text)
        detail = res.json()["detail"]
        assert any(detail.startswith(f"{name}: ") or f"; {name}: " in detail for name in ints), (method, url, detail)
    res = client.get(f"/api/jobs?setId={bad}")
    assert res.status_code == 422 and res.json()["detail"].startswith("setId: "), res.text
    assert everything(client, settings) == before
    assert client.get(f"/api/takes/{take_id}").status_code == 200


def test_the_largest_id_is_in_range_and_simply_does_not_exist(client):
    for url, what in [(f"/api/takes/{MAX_DB_ID}", "take"), (f"/api/sets/{MAX_DB_ID}", "expression set"),
                      (f"/api/expressions/{MAX_DB_ID}", "expression"), (f"/api/jobs/{MAX_DB_ID}", "training job")]:  # fmt: skip
        res = client.get(url)
        assert res.status_code == 404, (url, res.text)
        assert res.json()["detail"] == f"{what} {MAX_DB_ID} does not exist"
    assert client.delete(f"/api/face-data/performers/{MAX_DB_ID}").status_code == 404


def test_the_id_range_is_in_the_openapi_schema(client):
    # A generated client (and a reader of the schema) sees the range the server enforces.
    schema = client.get("/api/openapi.json").json()
    checked = 0
    for path, operations in schema["paths"].items():
        for method, op in operations.items():
            for p in op.get("parameters", []):
                if p["in"] in ("path", "query") and p["name"].endswith("Id") and "integer" in json.dumps(p["schema"]):
                    s = p["schema"] if "minimum" in p["schema"] else next(x for x in p["schema"]["anyOf"] if x.get("type") == "integer")
                    assert (s["minimum"], s["maximum"]) == (1, 2**63 - 1), (method, path, p)
                    checked += 1
    assert checked >= 30


# --- takes: appends -----------------------------------------------------------------------------------------


def _bad_time_chunk(value_text: str) -> str:
    """Frames 30-59 (valid) with frame 59's tMs replaced by ``value_text`` (any JSON-ish text)."""
    chunk = frames(30, 30)
    chunk[-1]["tMs"] = 123456.789
    return json.dumps({"frames": chunk}).replace("123456.789", value_text)


@pytest.mark.parametrize(
    ("value", "says"),
    [
        ("1e20", "frame 59: tMs is 100000000000000000000 ms; a take lasts at most 24 hours (86400000 ms)"),
        ("100000000000000000000", "frame 59: tMs is 100000000000000000000 ms; a take lasts at most 24 hours"),
        (str(MAX_TAKE_MS + 1), f"frame 59: tMs is {MAX_TAKE_MS + 1} ms; a take lasts at most 24 hours"),
        ("1" + "0" * 400, "frame 59: tMs is infinite; values must be finite"),
        ("1e400", "frame 59: tMs is infinite; values must be finite"),
        ("NaN", "frame 59: tMs is NaN; values must be finite"),
        ("-Infinity", "frame 59: tMs is infinite; values must be finite"),
    ],
    ids=["1e20", "10**20", "24h+1ms", "400-digits", "1e400", "NaN", "-Infinity"],
)
def test_an_append_with_a_time_out_of_range_stores_nothing(client, settings, value, says):
    take = start_take(client)
    assert client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)}).status_code == 200
    committed, before = frames_length(settings, take["id"]), everything(client, settings)
    res = post_raw(client, f"/api/takes/{take['id']}/frames", _bad_time_chunk(value))
    assert res.status_code == 422, res.text
    assert res.json()["detail"].startswith(f"frames not added: {says}"), res.json()["detail"]
    assert frames_length(settings, take["id"]) == committed
    assert everything(client, settings) == before
    # The recording goes on: the same chunk with a good time is stored after the first one.
    res = client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(30, 30)})
    assert res.status_code == 200 and res.json() == {"frameCount": 60}


def test_other_huge_numbers_in_a_frame_are_refused_not_a_500(client, settings):
    take = start_take(client)
    chunk = frames(0, 2)
    chunk[1]["rig"]["retarget"] = {"characterId": "pip", "mode": "blend", "entry": 1234, "label": "joy", "labelSource": "network",
                                   "controls": [0.5], "expressionUsed": False}  # fmt: skip
    text = json.dumps({"frames": chunk}).replace('"entry": 1234', '"entry": 1' + "0" * 400)
    res = post_raw(client, f"/api/takes/{take['id']}/frames", text)
    assert res.status_code == 422 and res.json()["detail"] == "frames not added: frame 1: rig.retarget.entry is infinite; values must be finite"
    text = json.dumps({"frames": chunk}).replace('"entry": 1234', f'"entry": {2**53}')
    res = post_raw(client, f"/api/takes/{take['id']}/frames", text)
    assert res.status_code == 422 and "rig.retarget.entry is 9007199254740992; it must be at most 9007199254740991" in res.json()["detail"]
    assert frames_length(settings, take["id"]) == 0
    assert client.get("/api/takes").json()[0]["frameCount"] == 0


def test_a_failed_commit_cuts_the_frames_file_back(client, settings, monkeypatch):
    take = start_take(client)
    assert client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)}).status_code == 200
    committed = frames_length(settings, take["id"])

    def disk_error(*args, **kwargs):
        raise sqlite3.OperationalError("disk I/O error")

    monkeypatch.setattr(take_rows, "appended", disk_error)
    post_failing(client, f"/api/takes/{take['id']}/frames", sqlite3.OperationalError, json={"frames": frames(30, 30)})
    assert frames_length(settings, take["id"]) == committed  # the chunk's ~400 kB are gone again
    monkeypatch.undo()
    res = client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(30, 30)})
    assert res.status_code == 200 and res.json() == {"frameCount": 60}
    assert client.post(f"/api/takes/{take['id']}/finish", json=finish_body(60)).status_code == 200
    assert len(client.get(f"/api/takes/{take['id']}").json()["frames"]) == 60


def test_a_write_that_fails_halfway_cuts_the_frames_file_back(client, settings, monkeypatch):
    take = start_take(client)
    assert client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)}).status_code == 200
    committed = frames_length(settings, take["id"])
    real_write = os.write

    def half_then_full(fd, data):
        if len(data) > 1000:
            real_write(fd, bytes(data[: len(data) // 2]))
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(store.os, "write", half_then_full)
    post_failing(client, f"/api/takes/{take['id']}/frames", OSError, json={"frames": frames(30, 30)})
    monkeypatch.undo()
    assert frames_length(settings, take["id"]) == committed
    assert client.get("/api/takes").json()[0]["frameCount"] == 30


# --- takes: create, finish, rename ----------------------------------------------------------------------------


CREATE = {
    "name": "first take",
    "source": {"kind": "camera", "label": "FaceTime HD", "widthPx": 640, "heightPx": 480},
    "fps": 30,
    "character": {"kind": "cutout", "id": "fox"},
    "recognizer": None,
}


@pytest.mark.parametrize(
    ("edit", "says"),
    [
        (lambda t: t.replace('"fps": 30', '"fps": 1' + "0" * 400), "fps"),
        (lambda t: t.replace('"fps": 30', '"fps": 1e400'), "fps"),
        (lambda t: t.replace('"fps": 30', '"fps": 1001'), "fps is 1001; it must be above 0 and at most 1000"),
        (lambda t: t.replace('"widthPx": 640', '"widthPx": 1' + "0" * 400), "source.widthPx is infinite; values must be finite"),
        (lambda t: t.replace('"widthPx": 640', '"widthPx": 100000'), "source.widthPx is 100000; it must be at most 65535"),
        (lambda t: t.replace('"recognizer": null', '"recognizer": {"setId": 99999999999999999999, "labels": ["neutral"], "blocks": []}'),
         "recognizer.setId is 99999999999999999999; it must be at most 9007199254740991"),
    ],
    ids=["fps-400-digits", "fps-1e400", "fps-1001", "width-400-digits", "width-100000", "huge-set-id"],
)
def test_creating_a_take_with_a_number_out_of_range_is_refused(client, settings, edit, says):
    res = post_raw(client, "/api/takes", edit(json.dumps(CREATE)))
    assert res.status_code == 422, res.text
    assert says in res.json()["detail"]
    assert client.get("/api/takes").json() == [] and stored(settings) == {}


@pytest.mark.parametrize(
    ("field", "value", "says"),
    [
        ("durationMs", "1e20", "durationMs is 100000000000000000000 ms; a take lasts at most 24 hours (86400000 ms)"),
        ("durationMs", "NaN", "durationMs is NaN; values must be finite"),
        ("durationMs", "Infinity", "durationMs is infinite; values must be finite"),
        ("fps", "1" + "0" * 400, "fps is infinite; values must be finite"),
        ("fps", "NaN", "fps is NaN; values must be finite"),
    ],
)
def test_finishing_with_a_number_out_of_range_changes_nothing(client, settings, field, value, says):
    take = start_take(client)
    assert client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)}).status_code == 200
    before = everything(client, settings)
    body = finish_body(30)
    body[field] = 424242.5
    res = post_raw(client, f"/api/takes/{take['id']}/finish", json.dumps(body).replace("424242.5", value))
    assert res.status_code == 422, res.text
    assert res.json()["detail"] == f"take not finished: {says}"
    assert everything(client, settings) == before
    assert client.get("/api/takes").json()[0]["status"] == "recording"


# --- takes: import --------------------------------------------------------------------------------------------


def _take_text(**changes) -> str:
    take = vector_take()
    take.update(changes)
    return serialize_take(take)


@pytest.mark.parametrize(
    ("text", "says"),
    [
        (_take_text().replace('"durationMs":133.334', '"durationMs":100000000000000000000').replace('"endMs":133.334', '"endMs":100000000000000000000'),
         "durationMs is 100000000000000000000 ms; a take lasts at most 24 hours"),
        (_take_text().replace('"fps":30', '"fps":1' + "0" * 400), "fps is infinite; values must be finite"),
        (_take_text().replace('"fps":30', '"fps":1e400'), "fps is infinite; values must be finite"),
        (_take_text().replace('"tMs":100.001', '"tMs":1e20'), "frame 3: tMs is 100000000000000000000 ms; a take lasts at most 24 hours"),
        (_take_text().replace('"tMs":33.333', '"tMs":NaN'), "NaN at byte"),
        (_take_text().replace('"yawRad":0.01', '"yawRad":Infinity'), "Infinity at byte"),
        (_take_text().replace('"video":null', f'"video":{{"mime":"video/webm","sizeBytes":{HUGE}}}'),
         f"video.sizeBytes is {HUGE}; it must be at most 9007199254740991"),
        (_take_text(name="a\u0000b"), "name has a control character (U+0000) at character 2; remove it"),
        (_take_text(name="clip\u202egnp.exe"), "name has a bidirectional control character (U+202E) at character 5; remove it"),
    ],
    ids=["duration-1e20", "fps-400-digits", "fps-1e400", "tMs-1e20", "NaN", "Infinity", "huge-size", "NUL-name", "RLO-name"],
)
def test_an_import_with_a_number_or_name_out_of_range_stores_nothing(client, settings, text, says):
    res = post_raw(client, "/api/takes/import", text)
    assert res.status_code == 422, res.text
    detail = res.json()["detail"]
    assert detail.startswith("take not imported: ") and says in detail, detail
    assert client.get("/api/takes").json() == [] and stored(settings) == {}


def test_a_number_too_long_for_int_is_read_as_the_browser_reads_it():
    # 5000 digits: past what Python's int() takes (4300); JavaScript reads Infinity, and so does the parser.
    with pytest.raises(TakeFormatError, match=r"^fps is infinite; values must be finite$"):
        parse_take(_take_text().replace('"fps":30', '"fps":1' + "0" * 5000))


def test_the_reference_take_still_imports(client):
    # The refusals above are about the values, not the file: the same file unchanged imports.
    assert post_raw(client, "/api/takes/import", _take_text()).status_code == 201


# --- names ----------------------------------------------------------------------------------------------------

BAD_NAMES = [
    ("ab\u0000cd", "a control character (U+0000) at character 3"),
    ("two\nlines", "a control character (U+000A) at character 4"),
    ("tab\there", "a control character (U+0009) at character 4"),
    ("del\u007f", "a control character (U+007F) at character 4"),
    ("c1\u0085x", "a control character (U+0085) at character 3"),
    ("smile\u202egpj.exe", "a bidirectional control character (U+202E) at character 6"),
    ("\u202aembedded", "a bidirectional control character (U+202A) at character 1"),
    ("iso\u2066late\u2069", "a bidirectional control character (U+2066) at character 4"),
    ("😀\u2068x", "a bidirectional control character (U+2068) at character 2"),  # characters, not UTF-16 units
]


def _name_targets(client):
    """Every place the API takes a user's name: (method, url, body for the name)."""
    s = client.post("/api/sets", json={"name": "mine"}).json()
    e = client.post(f"/api/sets/{s['id']}/expressions", json={"name": "wink"}).json()
    t = record(client, seconds=1)
    consent = "I agree that Mimic stores my face data on this computer."
    return [
        ("POST", "/api/sets", lambda n: {"name": n}, "name: has "),
        ("PATCH", f"/api/sets/{s['id']}", lambda n: {"name": n}, "name: has "),
        ("POST", f"/api/sets/{s['id']}/expressions", lambda n: {"name": n}, "name: has "),
        ("PATCH", f"/api/expressions/{e['id']}", lambda n: {"name": n}, "name: has "),
        ("POST", "/api/face-data/performers", lambda n: {"name": n, "consent": True, "consentText": consent}, "name: has "),
        ("POST", "/api/takes", lambda n: {**CREATE, "name": n}, "name has "),
        ("PATCH", f"/api/takes/{t}", lambda n: {"name": n}, "take not changed: name has "),
    ]


@pytest.mark.parametrize(("name", "says"), BAD_NAMES, ids=[re.sub(r"\W", "_", ascii(n)) for n, _ in BAD_NAMES])
def test_a_name_with_a_control_or_bidi_character_is_refused_saying_which_and_where(client, settings, name, says):
    targets = _name_targets(client)
    before = everything(client, settings)
    for method, url, body, prefix in targets:
        res = client.request(method, url, json=body(name))
        assert res.status_code == 422, (method, url, res.text)
        detail = res.json()["detail"]
        assert f"{prefix}{says}; remove it" in detail, (method, url, detail)
    assert everything(client, settings) == before


def test_names_keep_what_is_allowed(client):
    # Right-to-left names with their direction marks (U+200F, U+200E; documented as allowed), letters
    # of any script and emoji are names; surrounding spaces are trimmed as before.
    s = client.post("/api/sets", json={"name": "  \u05e9\u05dc\u05d5\u05dd\u200f 2  "})
    assert s.status_code == 201, s.text
    assert s.json()["name"] == "\u05e9\u05dc\u05d5\u05dd\u200f 2"
    e = client.post(f"/api/sets/{s.json()['id']}/expressions", json={"name": "grin \u200e😀"})
    assert e.status_code == 201, e.text
    t = client.post("/api/takes", json={**CREATE, "name": "Übung \u0645\u0631\u062d\u0628\u0627\u200f"})
    assert t.status_code == 201, t.text


# --- expression sets: recordings and import --------------------------------------------------------------------


def test_a_recording_time_beyond_a_year_is_refused(client, settings):
    s = client.post("/api/sets", json={"name": "mine", "featureBlocks": ["eq5"]}).json()
    neutral = s["expressions"][0]["id"]
    before = everything(client, settings)
    body = recording_frames(3, np.zeros(10), np.random.default_rng(0), blocks=["eq5"])
    body["frames"][2]["timestampMs"] = 1e20
    res = client.post(f"/api/expressions/{neutral}/recordings", json=body)
    assert res.status_code == 422, res.text
    assert res.json()["detail"].startswith("frames[2].timestampMs: is 1e+20 ms; capture times are within")
    assert everything(client, settings) == before


@pytest.fixture
def export_doc(client):
    return _exported(client)


def _nan_in_trained_with(doc):
    doc["model"]["metadata"]["trainedWith"]["c"] = "NAN_HERE"


def _inf_in_feature_schema(doc):
    doc["model"]["metadata"]["featureSchema"] = "NAN_HERE"


def _nan_in_document_extra(doc):
    doc["model"]["document"]["trainedWith"]["note"] = ["ok", "NAN_HERE"]


@pytest.mark.parametrize(
    ("corrupt", "token", "says"),
    [
        (_nan_in_trained_with, "NaN", "model: metadata.trainedWith.c is NaN, which is not a JSON number"),
        (_inf_in_feature_schema, "Infinity", "model: metadata.featureSchema is Infinity, which is not a JSON number"),
        (_nan_in_document_extra, "-Infinity", "model: document.trainedWith.note[1] is -Infinity, which is not a JSON number"),
    ],
    ids=["trainedWith-NaN", "featureSchema-Infinity", "document-minus-Infinity"],
)
def test_a_set_import_with_nan_anywhere_is_refused_not_stored_as_null(client, settings, export_doc, corrupt, token, says):
    corrupt(export_doc)
    text = json.dumps(export_doc).replace('"NAN_HERE"', token)
    assert token in text
    before = everything(client, settings)
    res = post_raw(client, "/api/sets/import", text)
    assert res.status_code == 422, res.text
    assert res.json()["detail"].startswith("import file is not a valid Mimic expression-set export: ")
    assert says in res.json()["detail"], res.json()["detail"]
    assert everything(client, settings) == before


def test_a_set_import_with_a_bad_name_is_refused(client, settings, export_doc):
    export_doc["expressions"][1]["name"] = "wi\u202enk"
    before = everything(client, settings)
    res = client.post("/api/sets/import", json=export_doc)
    assert res.status_code == 422, res.text
    assert "expressions[1].name: has a bidirectional control character (U+202E) at character 3; remove it" in res.json()["detail"]
    assert everything(client, settings) == before
    export_doc["expressions"][1]["name"] = "wink"
    assert client.post("/api/sets/import", json=export_doc).status_code == 201  # the same file, fixed, imports


def test_the_name_given_for_an_imported_set_follows_the_name_rules(client, settings, export_doc):
    before = everything(client, settings)
    res = client.post("/api/sets/import", params={"name": "mine\u202e"}, json=export_doc)
    assert res.status_code == 422 and "U+202E" in res.text, res.text
    assert everything(client, settings) == before
    ok = client.post("/api/sets/import", params={"name": "  mine  "}, json=export_doc)
    assert ok.status_code == 201 and ok.json()["name"] == "mine"


def test_a_number_too_long_for_the_json_reader_says_so(client):
    before = client.get("/api/sets").json()
    res = client.post("/api/sets", content=b'{"name": "x", "n": ' + b"9" * 5000 + b"}", headers={"content-type": "application/json"})
    assert res.status_code == 422 and "number too long" in res.json()["detail"], res.text
    assert client.get("/api/sets").json() == before
