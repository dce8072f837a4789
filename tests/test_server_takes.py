"""Takes on the server: record (create, append every second, finish), list, get, rename, edit the
track, delete, video, export / import round trip — and every bad input refused with a message,
nothing stored changed, and a crash mid-append losing only the chunk being written."""

from __future__ import annotations

import copy
import time
import json

import pytest

from server import takes as store
from server.app import create_app
from server.take_format import serialize_take, vector_take
from tests.server_kit import api_client, make_settings

LABELS = ["neutral", "wink", "tongue out"]
FRAME_MS = 33.333


TEMPLATE = vector_take()


def until(check, timeout_s: float = 15.0):
    """Poll ``check`` until it returns something truthy (the server's background recovery runs every RECOVERY_POLL_S)."""
    deadline = time.monotonic() + timeout_s
    while True:
        got = check()
        if got:
            return got
        assert time.monotonic() < deadline, "the server did not recover the interrupted recording in time"
        time.sleep(0.05)


def frames(start: int, n: int, label: str = "neutral") -> list[dict]:
    """Frames start … start+n-1 of a 30 fps take, copied from the vectors' take."""
    out = []
    for i in range(start, start + n):
        f = copy.deepcopy(TEMPLATE["frames"][i % 2])  # frames 0 and 1 have a face
        f["tMs"] = round(i * FRAME_MS, 3)
        f["label"] = label
        out.append(f)
    return out


def start_take(client, **overrides) -> dict:
    body = {
        "name": "first take",
        "source": {"kind": "camera", "label": "FaceTime HD", "widthPx": 640, "heightPx": 480},
        "fps": 30,
        "character": {"kind": "cutout", "id": "fox"},
        "recognizer": {"setId": 1, "modelId": 2, "setName": "mine", "labels": LABELS, "blocks": ["eq5", "mesh", "blendshapes"]},
        **overrides,
    }
    res = client.post("/api/takes", json=body)
    assert res.status_code == 201, res.text
    return res.json()


def finish_body(n: int) -> dict:
    duration = round(n * FRAME_MS, 3)
    return {
        "fps": 30,
        "durationMs": duration,
        "track": {
            "labels": LABELS,
            "segments": [{"startMs": 0, "endMs": 500, "label": "neutral"}, {"startMs": 500, "endMs": duration, "label": "wink"}],
            "origin": "live",
            "modelId": 2,
        },
    }


def record(client, seconds: int = 2) -> int:
    take = start_take(client)
    for s in range(seconds):
        res = client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(s * 30, 30)})
        assert res.status_code == 200, res.text
        assert res.json() == {"frameCount": (s + 1) * 30}
    res = client.post(f"/api/takes/{take['id']}/finish", json=finish_body(seconds * 30))
    assert res.status_code == 200, res.text
    return take["id"]


def stored(settings) -> dict:
    """Everything on disk under takes/ (to prove a refused request changed nothing)."""
    base = settings.data_dir / "takes"
    return {str(p.relative_to(base)): p.read_bytes() for p in sorted(base.rglob("*")) if p.is_file()} if base.exists() else {}


# --- the flow ----------------------------------------------------------------------------------------------


def test_record_list_get_rename_edit_delete(client, settings):
    take = start_take(client)
    assert take["status"] == "recording" and take["frameCount"] == 0 and take["trackOrigin"] is None
    take_id = take["id"]
    for s in range(2):
        client.post(f"/api/takes/{take_id}/frames", json={"frames": frames(s * 30, 30)})
    # While recording, the take can already be read (a provisional track from the live labels).
    partial = client.get(f"/api/takes/{take_id}").json()
    assert len(partial["frames"]) == 60 and partial["track"]["segments"][-1]["endMs"] == partial["durationMs"]

    done = client.post(f"/api/takes/{take_id}/finish", json=finish_body(60)).json()
    assert done["status"] == "ready" and done["frameCount"] == 60 and done["fps"] == 30 and done["trackOrigin"] == "live"
    assert done["durationMs"] == pytest.approx(60 * FRAME_MS)

    listed = client.get("/api/takes").json()
    assert [t["id"] for t in listed] == [take_id]
    assert listed[0]["character"] == {"kind": "cutout", "id": "fox"} and listed[0]["hasVideo"] is False

    whole = client.get(f"/api/takes/{take_id}").json()
    assert whole["id"] == take_id and whole["format"] == "mimic-take" and whole["schemaVersion"] == 1
    assert [f["tMs"] for f in whole["frames"]] == [round(i * FRAME_MS, 3) for i in range(60)]
    assert whole["frames"][1]["landmarks"] == TEMPLATE["frames"][1]["landmarks"]
    assert whole["recognizer"]["labels"] == LABELS

    renamed = client.patch(f"/api/takes/{take_id}", json={"name": "best take"}).json()
    assert renamed["name"] == "best take"
    edited = {**whole["track"], "origin": "edited", "segments": [{"startMs": 0, "endMs": whole["durationMs"], "label": "tongue out"}]}
    assert client.patch(f"/api/takes/{take_id}", json={"track": edited}).json()["trackOrigin"] == "edited"
    assert client.get(f"/api/takes/{take_id}").json()["track"] == edited

    assert client.delete(f"/api/takes/{take_id}").status_code == 204
    assert client.get("/api/takes").json() == []
    assert client.get(f"/api/takes/{take_id}").status_code == 404
    assert not (settings.data_dir / "takes" / str(take_id)).exists()


def test_takes_survive_a_restart(tmp_path):
    settings = make_settings(tmp_path)
    with api_client(create_app(settings)) as c:
        take_id = record(c, 1)
        before = c.get(f"/api/takes/{take_id}").content
    with api_client(create_app(settings)) as c:
        assert c.get(f"/api/takes/{take_id}").content == before


def test_export_import_round_trip_is_byte_identical(client):
    take_id = record(client, 2)
    exported = client.get(f"/api/takes/{take_id}/export.json")
    assert exported.status_code == 200
    assert exported.headers["content-disposition"] == 'attachment; filename="first-take.mimic-take.json"'
    doc = json.loads(exported.content)
    assert doc["id"] is None  # a file belongs to no server

    imported = client.post("/api/takes/import", content=exported.content, headers={"content-type": "application/json"})
    assert imported.status_code == 201, imported.text
    new = imported.json()
    assert new["id"] != take_id and new["status"] == "ready" and new["frameCount"] == 60 and new["name"] == "first take"
    assert client.get(f"/api/takes/{new['id']}/export.json").content == exported.content


def test_a_take_written_by_the_browser_imports_and_exports_unchanged(client):
    # The vectors' text is what web/src/takes/validate.ts serializeTake writes for this take.
    text = serialize_take(TEMPLATE)
    new = client.post("/api/takes/import", content=text.encode(), headers={"content-type": "application/json"}).json()
    assert client.get(f"/api/takes/{new['id']}/export.json").text == text
    assert client.get(f"/api/takes/{new['id']}").json()["id"] == new["id"]


def test_video_is_kept_alongside(client):
    take_id = record(client, 1)
    res = client.put(f"/api/takes/{take_id}/video", content=b"\x1aE\xdf\xa3fake-webm", headers={"content-type": "video/webm"})
    assert res.status_code == 200 and res.json()["hasVideo"] is True
    video = client.get(f"/api/takes/{take_id}/video")
    assert video.content == b"\x1aE\xdf\xa3fake-webm" and video.headers["content-type"] == "video/webm"
    assert client.get(f"/api/takes/{take_id}").json()["video"] == {"mime": "video/webm", "sizeBytes": 13}

    not_video = client.put(f"/api/takes/{take_id}/video", content=b"x", headers={"content-type": "image/png"})
    assert not_video.status_code == 415 and "Content-Type video/" in not_video.json()["detail"]
    empty = client.put(f"/api/takes/{take_id}/video", content=b"", headers={"content-type": "video/webm"})
    assert empty.status_code == 422 and "empty" in empty.json()["detail"]
    assert client.get(f"/api/takes/{take_id}/video").content == b"\x1aE\xdf\xa3fake-webm"
    other = record(client, 1)
    assert client.get(f"/api/takes/{other}/video").status_code == 404


# --- bad input ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("body", "message"),
    [
        (b'{"format":"mimic-take","schemaVersion":1,"name":"x', "not JSON (the file is cut off at byte 50?)"),
        (b'{"format":"something-else"}', 'this is not a Mimic take (format field is "something-else")'),
        (b'{"format":"mimic-take","schemaVersion":7}', "take schema version 7 is newer than this app (1): update Mimic"),
        (b"\xff\xfe not text", "not UTF-8 text"),
        (b"", "the file is empty"),
    ],
)
def test_import_refuses_bad_files_and_stores_nothing(client, settings, body, message):
    before = stored(settings)
    res = client.post("/api/takes/import", content=body, headers={"content-type": "application/json"})
    assert res.status_code == 422
    assert res.json()["detail"].startswith("take not imported: ") and message in res.json()["detail"]
    assert client.get("/api/takes").json() == [] and stored(settings) == before


def test_import_refuses_wrong_lengths_and_nan(client, settings):
    doc = json.loads(serialize_take(TEMPLATE))
    doc["frames"][1]["landmarks"] = doc["frames"][1]["landmarks"][:-3]
    res = client.post("/api/takes/import", content=json.dumps(doc), headers={"content-type": "application/json"})
    assert res.status_code == 422 and "frame 1: landmarks has 1431 values; expected 1434" in res.json()["detail"]
    nan = serialize_take(TEMPLATE).replace('"tMs":33.333', '"tMs":NaN', 1)
    res = client.post("/api/takes/import", content=nan, headers={"content-type": "application/json"})
    assert res.status_code == 422 and "NaN" in res.json()["detail"]
    assert stored(settings) == {}


def test_append_refuses_bad_frames_and_keeps_what_is_stored(client, settings):
    take = start_take(client)
    url = f"/api/takes/{take['id']}/frames"
    client.post(url, json={"frames": frames(0, 30)})
    before = stored(settings)

    short = frames(30, 2)
    short[1]["blendshapes"] = [0.5] * 51
    res = client.post(url, json={"frames": short})
    assert res.status_code == 422 and res.json()["detail"] == "frames not added: frame 31: blendshapes has 51 values; expected 52"

    back = frames(30, 2)
    back[0]["tMs"] = 10
    res = client.post(url, json={"frames": back})
    assert res.status_code == 422 and "frame 30: tMs 10 is not after the previous frame's 966.657" in res.json()["detail"]

    nan = frames(30, 1)
    nan[0]["matrix"][3] = float("nan")
    res = client.post(url, content=json.dumps({"frames": nan}), headers={"content-type": "application/json"})
    assert res.status_code == 422 and "frame 30: matrix[3] is NaN" in res.json()["detail"]

    wrong_label = frames(30, 1, label="smile")
    res = client.post(url, json={"frames": wrong_label})
    assert res.status_code == 422 and "not one of the recognizer's labels" in res.json()["detail"]
    assert stored(settings) == before
    assert client.get("/api/takes").json()[0]["frameCount"] == 30


def test_finished_takes_and_unknown_ids_are_refused(client):
    take_id = record(client, 1)
    res = client.post(f"/api/takes/{take_id}/frames", json={"frames": frames(30, 1)})
    assert res.status_code == 409 and "is finished" in res.json()["detail"]
    assert client.post(f"/api/takes/{take_id}/finish", json=finish_body(30)).status_code == 409
    for method, path in [("get", "/api/takes/999"), ("post", "/api/takes/999/frames"), ("patch", "/api/takes/999"), ("delete", "/api/takes/999")]:
        body = {"frames": []} if path.endswith("frames") else {"name": "x"} if method == "patch" else None
        res = client.request(method, path, json=body)
        assert res.status_code == 404 and res.json()["detail"] == "take 999 does not exist"


def test_finish_and_edit_refuse_tracks_that_do_not_cover_the_take(client):
    take = start_take(client)
    client.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)})
    body = finish_body(30)
    body["track"]["segments"][1]["endMs"] = 700
    res = client.post(f"/api/takes/{take['id']}/finish", json=body)
    assert res.status_code == 422 and "track ends at 700 ms but the take lasts 999.99 ms" in res.json()["detail"]
    assert client.get("/api/takes").json()[0]["status"] == "recording"
    client.post(f"/api/takes/{take['id']}/finish", json=finish_body(30))
    res = client.patch(f"/api/takes/{take['id']}", json={"track": body["track"], "name": "renamed"})
    assert res.status_code == 422 and res.json()["detail"].startswith("take not changed: ")
    assert client.get("/api/takes").json()[0]["name"] == "first take"  # the rename in the same request did not happen
    empty = start_take(client)
    res = client.post(f"/api/takes/{empty['id']}/finish", json=finish_body(30))
    assert res.status_code == 409 and "has no frames" in res.json()["detail"]


def test_create_refuses_bad_refs(client):
    res = client.post("/api/takes", json={"name": "", "source": {}, "character": {}})
    assert res.status_code == 422 and res.json()["detail"] == "name is empty"
    res = client.post("/api/takes", json={"name": "x", "source": {"kind": "tv"}, "character": {}})
    assert res.status_code == 422 and "source.kind must be one of camera, file" in res.json()["detail"]
    assert client.get("/api/takes").json() == []


def test_oversized_bodies_get_413(tmp_path):
    settings = make_settings(tmp_path, max_upload_bytes=100_000, max_import_bytes=200_000)
    with api_client(create_app(settings)) as c:
        take = start_take(c)
        res = c.post(f"/api/takes/{take['id']}/frames", json={"frames": frames(0, 30)})
        assert res.status_code == 413 and "max_upload_bytes" in res.json()["detail"]
        big = serialize_take(TEMPLATE) + " " * 200_000
        res = c.post("/api/takes/import", content=big, headers={"content-type": "application/json"})
        assert res.status_code == 413 and "max_import_bytes" in res.json()["detail"]
        # A take file under the import limit but over the upload limit still imports.
        assert c.post("/api/takes/import", content=serialize_take(TEMPLATE), headers={"content-type": "application/json"}).status_code == 201


# --- crash safety ------------------------------------------------------------------------------------------


def test_a_half_written_chunk_is_dropped_and_earlier_frames_survive(client, settings, monkeypatch):
    take = start_take(client)
    url = f"/api/takes/{take['id']}/frames"
    client.post(url, json={"frames": frames(0, 30)})
    client.post(url, json={"frames": frames(30, 30)})
    path = settings.data_dir / "takes" / str(take["id"]) / store.FRAMES_FILE
    good = path.read_bytes()
    # The crash: the third chunk's write stopped half-way through a line, before it was acknowledged.
    with open(path, "ab") as f:
        f.write(good.splitlines(keepends=True)[0] + b'{"tMs":2000.0,"face":tr')
    assert len(client.get(f"/api/takes/{take['id']}").json()["frames"]) == 60

    # The browser is gone: after a while the server closes the take with the frames that were saved.
    monkeypatch.setattr(store, "RECORDING_STALE_S", 0.0)
    listed = until(lambda: next((t for t in client.get("/api/takes").json() if t["status"] == "recovered"), None))
    assert listed["frameCount"] == 60 and listed["trackOrigin"] == "live"
    whole = client.get(f"/api/takes/{take['id']}").json()
    assert [f["tMs"] for f in whole["frames"]] == [round(i * FRAME_MS, 3) for i in range(60)]
    assert whole["durationMs"] == pytest.approx(60 * FRAME_MS, abs=0.01)
    assert whole["track"]["segments"] == [{"startMs": 0, "endMs": whole["durationMs"], "label": "neutral"}]
    # It exports as a valid take that imports back.
    exported = client.get(f"/api/takes/{take['id']}/export.json").content
    again = client.post("/api/takes/import", content=exported, headers={"content-type": "application/json"})
    assert again.status_code == 201, again.text


def test_a_resent_chunk_after_an_unacknowledged_write_is_stored_once(client, settings):
    take = start_take(client)
    url = f"/api/takes/{take['id']}/frames"
    client.post(url, json={"frames": frames(0, 30)})
    path = settings.data_dir / "takes" / str(take["id"]) / store.FRAMES_FILE
    # The crash: chunk 2 fully written and fsynced, but the row was never updated (no reply reached the browser).
    good = path.read_bytes()
    with open(path, "ab") as f:
        f.write(good)
    # The browser sends chunk 2 again: it replaces the unacknowledged bytes.
    assert client.post(url, json={"frames": frames(30, 30)}).json() == {"frameCount": 60}
    whole = client.get(f"/api/takes/{take['id']}").json()
    assert [f["tMs"] for f in whole["frames"]] == [round(i * FRAME_MS, 3) for i in range(60)]
    # Its reply was lost too: the browser sends it again with the frames recorded since. The stored
    # frames are acknowledged again (not stored twice), the new ones appended.
    assert client.post(url, json={"frames": frames(30, 30)}).json() == {"frameCount": 60}
    assert client.post(url, json={"frames": frames(30, 40)}).json() == {"frameCount": 70}
    whole = client.get(f"/api/takes/{take['id']}").json()
    assert [f["tMs"] for f in whole["frames"]] == [round(i * FRAME_MS, 3) for i in range(70)]
    # Frames at stored times but with other content are not a resend: refused.
    res = client.post(url, json={"frames": frames(60, 10, label="wink")})
    assert res.status_code == 422 and "frame 70: tMs 1999.98 is not after the previous frame's 2299.977" in res.json()["detail"]


def test_an_interrupted_recording_without_frames_is_recovered_but_not_exportable(client, monkeypatch):
    take = start_take(client)
    monkeypatch.setattr(store, "RECORDING_STALE_S", 0.0)
    until(lambda: client.get("/api/takes").json()[0]["status"] == "recovered")
    res = client.get(f"/api/takes/{take['id']}/export.json")
    assert res.status_code == 409 and "has no frames" in res.json()["detail"]


def test_a_take_killed_before_its_header_was_written_is_dropped_and_the_list_still_works(client, settings, monkeypatch):
    kept = record(client, 1)
    lost = start_take(client)
    # The kill: the row was committed, take.json never written, create_take never answered.
    (settings.data_dir / "takes" / str(lost["id"]) / store.HEADER_FILE).unlink()
    # Until the recovery sees it, reading it says what happened instead of failing.
    early = client.get(f"/api/takes/{lost['id']}")
    assert early.status_code == 404 and "never completely created" in early.json()["detail"]
    monkeypatch.setattr(store, "RECORDING_STALE_S", 0.0)
    until(lambda: [t["id"] for t in client.get("/api/takes").json()] == [kept])
    assert client.get(f"/api/takes/{lost['id']}").status_code == 404
    assert client.get(f"/api/takes/{kept}").json()["frames"]


def test_after_a_restart_a_take_without_its_header_is_gone_at_once(settings):
    with api_client(create_app(settings)) as client:
        kept = record(client, 1)
        lost = start_take(client)
    (settings.data_dir / "takes" / str(lost["id"]) / store.HEADER_FILE).unlink()
    # A new launch: no request of the old one is in flight, so the half-created take is not waited for.
    with api_client(create_app(settings)) as client:
        until(lambda: [t["id"] for t in client.get("/api/takes").json()] == [kept])
