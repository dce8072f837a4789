"""Recorded face data on the server: consent first, upload / list / neutral / delete round trips,
deletion that really removes the files, every kind of bad input refused without touching what is
stored, and the dataset export that training reads."""

from __future__ import annotations

import json
import sqlite3
from contextlib import closing

import numpy as np
import pytest

from tests.server_kit import api_client

from common.face_data import FACE_DATA_DIR
from server.app import create_app
from server.face_data import MAX_FRAMES_PER_UPLOAD, sweep_face_data
from server.settings import Settings

CONSENT = "I agree that Mimic stores my face landmarks and blendshapes on this computer to train face models."


def make_client(tmp_path, **overrides):
    settings = Settings(data_dir=tmp_path / "data", web_dist=tmp_path / "no-web", **overrides)
    return api_client(create_app(settings)), settings


@pytest.fixture
def app(tmp_path):
    client, settings = make_client(tmp_path)
    with client:
        yield client, settings


def face_frames(n, rng, offset=0.0, smile=0.0):
    """``n`` frames: a face-sized vertex cloud (cm) plus ``offset``, and scores with mouthSmile = smile."""
    base = np.linspace(-8, 8, 1404)
    out = []
    for _ in range(n):
        shapes = rng.uniform(0, 0.05, 52)
        shapes[44] = shapes[45] = smile
        out.append({"vertices": (base + offset + rng.normal(0, 0.01, 1404)).tolist(), "blendshapes": shapes.tolist()})
    return out


def new_session(client):
    performer = client.post("/api/face-data/performers", json={"name": "Ada", "consent": True, "consentText": CONSENT})
    assert performer.status_code == 201, performer.text
    session = client.post(f"/api/face-data/performers/{performer.json()['id']}/sessions")
    assert session.status_code == 201, session.text
    return performer.json()["id"], session.json()["id"]


def files_under(settings):
    base = settings.data_dir / FACE_DATA_DIR
    return sorted(p.relative_to(base).as_posix() for p in base.rglob("*") if p.is_file()) if base.is_dir() else []


# --- consent --------------------------------------------------------------------------------------


@pytest.mark.parametrize(("consent", "status", "message"), [
    (False, 400, "consent is required"),
    (None, 400, "consent is required"),
    ("yes", 422, "consent: Input should be a valid boolean"),  # only JSON true is an agreement
    (1, 422, "consent: Input should be a valid boolean"),
])
def test_a_performer_without_consent_is_refused_and_nothing_is_stored(app, consent, status, message):
    client, _ = app
    body = {"name": "Ada", "consentText": CONSENT}
    if consent is not None:
        body["consent"] = consent
    res = client.post("/api/face-data/performers", json=body)
    assert res.status_code == status
    assert message in res.json()["detail"]
    assert client.get("/api/face-data/performers").json() == []


def test_consent_is_stored_with_its_wording_and_time(app):
    client, settings = app
    res = client.post("/api/face-data/performers", json={"name": " Ada ", "consent": True, "consentText": CONSENT})
    assert res.status_code == 201
    body = res.json()
    assert body["name"] == "Ada" and body["consentAt"].endswith("Z") and body["sessions"] == []
    with closing(sqlite3.connect(settings.db_path)) as conn:
        assert conn.execute("SELECT consent_text FROM face_performers").fetchone()[0] == CONSENT


def test_consent_text_is_required(app):
    client, _ = app
    res = client.post("/api/face-data/performers", json={"name": "Ada", "consent": True, "consentText": "  "})
    assert res.status_code == 422
    assert "consentText" in res.json()["detail"]


# --- round trip -----------------------------------------------------------------------------------


def test_upload_list_neutral_and_delete_round_trip(app):
    client, settings = app
    rng = np.random.default_rng(0)
    performer_id, sid = new_session(client)

    assert client.get(f"/api/face-data/sessions/{sid}/neutral").status_code == 404
    assert "record neutral first" in client.get(f"/api/face-data/sessions/{sid}/neutral").json()["detail"]

    neutral_a, neutral_b = face_frames(10, rng, offset=0.5), face_frames(20, rng, offset=-0.25)
    res = client.post(f"/api/face-data/sessions/{sid}/frames", json={"expression": "Neutral", "frames": neutral_a})
    assert res.status_code == 200, res.text
    assert res.json() == {"frameCount": 10, "added": 10, "expressions": {"neutral": 10}}
    client.post(f"/api/face-data/sessions/{sid}/frames", json={"expression": "neutral", "frames": neutral_b})
    res = client.post(f"/api/face-data/sessions/{sid}/frames",
                      json={"expression": "smile", "frames": face_frames(15, rng, smile=0.8)})
    assert res.json() == {"frameCount": 45, "added": 15, "expressions": {"neutral": 30, "smile": 15}}

    listed = client.get("/api/face-data/performers").json()
    assert [p["id"] for p in listed] == [performer_id]
    assert listed[0]["sessions"] == [
        {"id": sid, "createdAt": listed[0]["sessions"][0]["createdAt"], "frameCount": 45,
         "expressions": {"neutral": 30, "smile": 15}}
    ]

    neutral = client.get(f"/api/face-data/sessions/{sid}/neutral").json()
    want = np.mean([f["vertices"] for f in neutral_a + neutral_b], axis=0)
    assert neutral["frameCount"] == 30
    assert np.allclose(neutral["vertices"], want, atol=1e-5)  # float32 storage
    assert len(files_under(settings)) == 3

    assert client.delete(f"/api/face-data/sessions/{sid}").status_code == 204
    assert files_under(settings) == []
    assert client.get("/api/face-data/performers").json()[0]["sessions"] == []
    assert client.get(f"/api/face-data/sessions/{sid}/neutral").status_code == 404


def test_deleting_a_performer_removes_every_session_row_and_file(app):
    client, settings = app
    rng = np.random.default_rng(1)
    performer_id, s1 = new_session(client)
    s2 = client.post(f"/api/face-data/performers/{performer_id}/sessions").json()["id"]
    _, other = new_session(client)  # another performer's data must survive
    for sid in (s1, s2, other):
        client.post(f"/api/face-data/sessions/{sid}/frames", json={"expression": "neutral", "frames": face_frames(3, rng)})
    assert {f.split("/")[0] for f in files_under(settings)} == {str(s1), str(s2), str(other)}

    assert client.delete(f"/api/face-data/performers/{performer_id}").status_code == 204
    assert {f.split("/")[0] for f in files_under(settings)} == {str(other)}
    assert not (settings.data_dir / FACE_DATA_DIR / str(s1)).exists()
    assert [p["id"] for p in client.get("/api/face-data/performers").json()] != [performer_id]
    with closing(sqlite3.connect(settings.db_path)) as conn:
        assert conn.execute("SELECT count(*) FROM face_sessions WHERE performer_id = ?", (performer_id,)).fetchone()[0] == 0
        assert conn.execute("SELECT count(*) FROM face_performers WHERE id = ?", (performer_id,)).fetchone()[0] == 0
        assert conn.execute("SELECT count(*) FROM face_chunks").fetchone()[0] == 1
    assert client.delete(f"/api/face-data/performers/{performer_id}").status_code == 404


# --- bad input ------------------------------------------------------------------------------------


def _bad_frames(rng, kind):
    frames = face_frames(3, rng)
    if kind == "short vertices":
        frames[1]["vertices"] = frames[1]["vertices"][:-3]
    elif kind == "long blendshapes":
        frames[2]["blendshapes"] = frames[2]["blendshapes"] + [0.0]
    elif kind == "huge vertex":
        frames[0]["vertices"][5] = 1e4
    elif kind == "score above 1":
        frames[0]["blendshapes"][3] = 1.5
    return frames


@pytest.mark.parametrize(
    ("kind", "message"),
    [
        ("short vertices", "frame 1: vertices has 1401 numbers; it must be 1404"),
        ("long blendshapes", "frame 2: blendshapes has 53 numbers; it must be 52"),
        ("huge vertex", "frame 0, vertices: |1e+04| cm is far outside a face"),
        ("score above 1", "frame 0, blendshapes: value 3 is 1.5; scores must be in 0..1"),
    ],
)
def test_frames_with_wrong_shapes_or_values_are_refused(app, kind, message):
    client, settings = app
    _, sid = new_session(client)
    res = client.post(f"/api/face-data/sessions/{sid}/frames",
                      json={"expression": "smile", "frames": _bad_frames(np.random.default_rng(2), kind)})
    assert res.status_code == 422
    assert message in res.json()["detail"]
    assert files_under(settings) == []


def test_nan_and_infinity_are_refused(app):
    client, settings = app
    _, sid = new_session(client)
    frames = face_frames(2, np.random.default_rng(3))
    for token, word in (("NaN", "NaN"), ("-Infinity", "-infinity")):
        text = json.dumps({"expression": "smile", "frames": frames}).replace(
            str(frames[1]["vertices"][7]), token, 1)
        res = client.post(f"/api/face-data/sessions/{sid}/frames", content=text,
                          headers={"content-type": "application/json"})
        assert res.status_code == 422
        assert f"frame 1, vertices: value 7 is {word}; values must be finite" in res.json()["detail"]
    assert files_under(settings) == []


@pytest.mark.parametrize("name", ["", "../etc", "smile\tbig", "a/b", "a" * 65, "-dash-first", "ça"])
def test_expression_names_outside_the_charset_are_refused(app, name):
    client, settings = app
    _, sid = new_session(client)
    res = client.post(f"/api/face-data/sessions/{sid}/frames",
                      json={"expression": name, "frames": face_frames(1, np.random.default_rng(4))})
    assert res.status_code == 422
    assert "is not allowed" in res.json()["detail"]
    assert files_under(settings) == []


def test_empty_and_too_many_frames_are_refused(app):
    client, _ = app
    _, sid = new_session(client)
    res = client.post(f"/api/face-data/sessions/{sid}/frames", json={"expression": "smile", "frames": []})
    assert res.status_code == 422 and "frames is empty" in res.json()["detail"]
    frame = face_frames(1, np.random.default_rng(5))[0]
    res = client.post(f"/api/face-data/sessions/{sid}/frames",
                      json={"expression": "smile", "frames": [frame] * (MAX_FRAMES_PER_UPLOAD + 1)})
    assert res.status_code == 413
    assert f"send at most {MAX_FRAMES_PER_UPLOAD} per request" in res.json()["detail"]


def test_an_oversized_body_is_refused_before_it_is_read(tmp_path):
    client, settings = make_client(tmp_path, max_upload_bytes=64 * 1024)
    with client:
        _, sid = new_session(client)
        res = client.post(f"/api/face-data/sessions/{sid}/frames",
                          json={"expression": "smile", "frames": face_frames(10, np.random.default_rng(6))})
        assert res.status_code == 413
        assert "than the limit of 65536 bytes" in res.json()["detail"]
        assert files_under(settings) == []


def test_unknown_ids_are_404_with_the_id(app):
    client, _ = app
    frames = face_frames(1, np.random.default_rng(7))
    cases = [
        ("post", "/api/face-data/performers/99/sessions", None, "performer 99 does not exist"),
        ("delete", "/api/face-data/performers/99", None, "performer 99 does not exist"),
        ("post", "/api/face-data/sessions/98/frames", {"expression": "smile", "frames": frames},
         "capture session 98 does not exist"),
        ("get", "/api/face-data/sessions/98/neutral", None, "capture session 98 does not exist"),
        ("delete", "/api/face-data/sessions/98", None, "capture session 98 does not exist"),
    ]
    for method, url, body, detail in cases:
        res = getattr(client, method)(url, **({"json": body} if body is not None else {}))
        assert res.status_code == 404, url
        assert res.json()["detail"] == detail


def test_sweep_removes_orphans_and_keeps_referenced_chunks(app):
    client, settings = app
    _, sid = new_session(client)
    client.post(f"/api/face-data/sessions/{sid}/frames",
                json={"expression": "neutral", "frames": face_frames(2, np.random.default_rng(8))})
    kept = files_under(settings)
    base = settings.data_dir / FACE_DATA_DIR
    (base / str(sid) / ".tmp-crashed").write_bytes(b"half")
    (base / str(sid) / "orphan.npz").write_bytes(b"x")
    (base / "12345").mkdir()
    (base / "12345" / "a.npz").write_bytes(b"x")
    with closing(sqlite3.connect(settings.db_path)) as conn:
        removed = sweep_face_data(settings.data_dir, conn)
    assert sorted(removed) == sorted([f"{FACE_DATA_DIR}/{sid}/.tmp-crashed", f"{FACE_DATA_DIR}/{sid}/orphan.npz",
                                      f"{FACE_DATA_DIR}/12345/"])
    assert files_under(settings) == kept


# --- the training dataset -------------------------------------------------------------------------


def test_from_server_writes_the_training_format_one_identity_per_session(app, tmp_path):
    from training.vae.dataset import export_from_server, load_csv
    from training.vae.dataset import main as dataset_main

    client, settings = app
    rng = np.random.default_rng(9)
    performer_id, s1 = new_session(client)
    s2 = client.post(f"/api/face-data/performers/{performer_id}/sessions").json()["id"]
    s3 = client.post(f"/api/face-data/performers/{performer_id}/sessions").json()["id"]  # no neutral: skipped
    uploads = {
        s1: [("neutral", face_frames(6, rng, offset=0.1)), ("smile", face_frames(8, rng, smile=0.75)),
             ("jaw open", face_frames(4, rng, offset=0.4))],
        s2: [("neutral", face_frames(5, rng, offset=-0.2)), ("smile", face_frames(3, rng, smile=0.5))],
        s3: [("smile", face_frames(2, rng))],
    }
    for sid, parts in uploads.items():
        for name, frames in parts:
            assert client.post(f"/api/face-data/sessions/{sid}/frames",
                               json={"expression": name, "frames": frames}).status_code == 200

    out = tmp_path / "export" / "faces.csv"
    summary = export_from_server(settings.data_dir, out, frames_per_expression=2, log=lambda s: None)
    assert summary == {"identities": 2, "rows": 1 + 2 + 2 + 1 + 2, "skipped_sessions": [s3]}

    data = load_csv(out)
    assert data.identity_names == [f"p{performer_id}-s{s1}", f"p{performer_id}-s{s2}"]
    assert data.meshes.shape == (8, 468, 3)
    neutral_1 = np.mean([f["vertices"] for f in uploads[s1][0][1]], axis=0).reshape(468, 3)
    assert np.allclose(data.neutrals[0], neutral_1, atol=1e-4)
    smile_rows = [r for r, e in enumerate(data.expression_names) if e == "smile" and data.identity[r] == 0]
    assert len(smile_rows) == 2  # 8 frames in two runs of 4
    first_run = np.mean([f["vertices"] for f in uploads[s1][1][1][:4]], axis=0).reshape(468, 3)
    assert np.allclose(data.meshes[smile_rows[0]], first_run, atol=1e-4)
    k = 44  # mouthSmileLeft: the recorded scores are the blendweights
    assert data.weights[smile_rows[0], k] == pytest.approx(0.75, abs=1e-5)
    assert "jaw open" in data.expression_names
    assert not np.isnan(data.weights).any()

    # the command line, and a clear message for a folder without a database
    assert dataset_main(["from-server", "--data-dir", str(settings.data_dir), str(tmp_path / "cli" / "f.csv")]) == 0
    assert load_csv(tmp_path / "cli" / "f.csv").meshes.shape[0] == 3 + 2  # one row per expression
    assert dataset_main(["from-server", "--data-dir", str(tmp_path / "nowhere"), str(tmp_path / "x.csv")]) == 1


def test_from_server_export_trains(app, tmp_path):
    """The exported CSV is what ``training.vae.train --data`` reads: a tiny run on it succeeds."""
    from training.vae.dataset import export_from_server
    from training.vae.train import main as train_main

    client, settings = app
    rng = np.random.default_rng(10)
    performer_id, _ = new_session(client)
    for i in range(4):
        sid = client.post(f"/api/face-data/performers/{performer_id}/sessions").json()["id"]
        client.post(f"/api/face-data/sessions/{sid}/frames",
                    json={"expression": "neutral", "frames": face_frames(3, rng, offset=0.1 * i)})
        client.post(f"/api/face-data/sessions/{sid}/frames",
                    json={"expression": "smile", "frames": face_frames(3, rng, offset=0.1 * i, smile=0.6)})
    out = tmp_path / "faces.csv"
    export_from_server(settings.data_dir, out, log=lambda s: None)
    run = tmp_path / "run"
    assert train_main(["--preset", "tiny", "--data", str(out), "--test-identities", "1", "--epochs", "2",
                       "--no-landmarks", "--out", str(run)]) == 0
    assert (run / "model.pt").is_file()
