"""Custom expressions on the server: sets, recordings, training jobs in worker processes, models,
export / import, and every way a bad request is refused without touching what is stored."""

from __future__ import annotations

import base64
import hashlib
import json
import os
import signal
import sqlite3
import time
from contextlib import closing

import numpy as np
import pytest

from recognition.classify.model import model_from_json
from recognition.classify.train import train_expression_model
from recognition.features.schema import FEATURE_SCHEMA_VERSION, block_size
from server.app import create_app
from tests.server_kit import api_client, make_settings

BLOCKS = ["eq5", "mesh", "blendshapes"]  # 103 values: trains in well under a second
EXPRESSIONS = ["wink", "smile", "tongue out"]
FRAMES = 20


# --- training functions injected through create_app (module-level: the spawned worker imports them) --


def train_after_pause(recordings, **kwargs):
    """The real training, started late enough that two jobs visibly overlap."""
    time.sleep(1.5)
    return train_expression_model(recordings, **kwargs)


def train_forever(recordings, progress, **kwargs):
    """Reports that training is under way, then never finishes: the test kills it."""
    progress(0.5, "training (test: waiting to be killed)")
    time.sleep(600)


def train_and_raise(recordings, **kwargs):
    raise ValueError("synthetic failure from the test's training function")


# --- helpers --------------------------------------------------------------------------------------


def frames(n, centre, rng, *, blocks=BLOCKS, landmarks=False, crops=False, t0=0.0):
    """``n`` frames clustered around ``centre`` (one value per feature), 30 fps timestamps."""
    out = []
    for i in range(n):
        x = centre + rng.normal(0, 0.3, centre.shape)
        features, at = {}, 0
        for name in blocks:
            features[name] = x[at : at + block_size(name)].tolist()
            at += block_size(name)
        frame = {"timestampMs": t0 + i * 33.3, "features": features}
        if landmarks:
            frame["landmarks"] = rng.uniform(0, 1, (478, 3)).tolist()
        if crops:
            frame["crop"] = base64.b64encode(rng.integers(0, 256, 100 * 100, dtype=np.uint8).tobytes()).decode()
        out.append(frame)
    return {"featureSchemaVersion": FEATURE_SCHEMA_VERSION, "frames": out}


def dim(blocks=BLOCKS):
    return sum(block_size(b) for b in blocks)


def create_set(client, name="mine", blocks=BLOCKS, expressions=EXPRESSIONS):
    response = client.post("/api/sets", json={"name": name, "featureBlocks": blocks})
    assert response.status_code == 201, response.text
    s = response.json()
    for expression in expressions:
        r = client.post(f"/api/sets/{s['id']}/expressions", json={"name": expression})
        assert r.status_code == 201, r.text
    return client.get(f"/api/sets/{s['id']}").json()


def fill_set(client, set_json, seed=0, n=FRAMES, **frame_options):
    """One recording of ``n`` clustered frames per expression, neutral included."""
    rng = np.random.default_rng(seed)
    for k, expression in enumerate(set_json["expressions"]):
        centre = np.zeros(dim(set_json["featureBlocks"])) if k == 0 else rng.normal(0, 3, dim(set_json["featureBlocks"]))
        body = frames(n, centre, rng, blocks=set_json["featureBlocks"], **frame_options)
        r = client.post(f"/api/expressions/{expression['id']}/recordings", json=body)
        assert r.status_code == 201, r.text
    return client.get(f"/api/sets/{set_json['id']}").json()


def wait_job(client, job_id, timeout=60.0, until=("succeeded", "failed")):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["status"] in until:
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} still {job['status']} after {timeout}s: {job}")


def train(client, set_id, **body):
    r = client.post(f"/api/sets/{set_id}/jobs", json=body or None)
    assert r.status_code == 202, r.text
    return r.json()


def sse_jobs(client, job_id):
    """Every job snapshot the event stream sends, until it ends."""
    events = []
    with client.stream("GET", f"/api/jobs/{job_id}/events") as response:
        assert response.status_code == 200
        assert response.headers["content-type"].startswith("text/event-stream")
        for line in response.iter_lines():
            if line.startswith("data:"):
                events.append(json.loads(line.removeprefix("data:").strip()))
    return events


def stored_files(settings, folder):
    base = settings.data_dir / folder
    return sorted(p.name for p in base.iterdir()) if base.exists() else []


def snapshot(client, settings):
    """What is stored, to compare before and after a refused request."""
    sets = client.get("/api/sets").json()
    detail = [client.get(f"/api/sets/{s['id']}").json() for s in sets]
    recordings = {
        e["id"]: client.get(f"/api/expressions/{e['id']}/recordings").json() for s in detail for e in s["expressions"]
    }
    return detail, recordings, stored_files(settings, "recordings"), stored_files(settings, "models")


# --- the full flow --------------------------------------------------------------------------------


def test_full_flow_train_export_import_train_again(client, settings):
    s = fill_set(client, create_set(client))
    assert [e["name"] for e in s["expressions"]] == ["neutral", *EXPRESSIONS]
    assert all(e["frameCount"] == FRAMES for e in s["expressions"])
    assert s["currentModelId"] is None and s["modelUpToDate"] is None

    job = train(client, s["id"])
    assert job["status"] in ("queued", "running") and job["progress"] < 1
    events = sse_jobs(client, job["id"])
    assert events[-1]["status"] == "succeeded", events[-1]
    progress = [e["progress"] for e in events]
    assert progress == sorted(progress) and progress[-1] == 1.0
    assert events[-1]["stage"] == "done" and events[-1]["modelId"] is not None

    s = client.get(f"/api/sets/{s['id']}").json()
    assert s["currentModelId"] == events[-1]["modelId"] and s["modelUpToDate"] is True
    meta = client.get(f"/api/models/{s['currentModelId']}").json()
    raw = client.get(f"/api/models/{s['currentModelId']}/document").content
    model = model_from_json(json.loads(raw))
    assert model.labels == ("neutral", "smile", "tongue out", "wink")
    assert model.n_features == dim()
    assert meta["isCurrent"] and meta["version"] == 1 and meta["jobId"] == job["id"]
    md = meta["metadata"]
    assert md["labels"] == list(model.labels)
    assert md["featureSchemaVersion"] == FEATURE_SCHEMA_VERSION and md["featureBlocks"] == BLOCKS
    assert md["trainingDataHash"] == s["trainingDataHash"]
    assert md["modelSha256"] == hashlib.sha256(raw).hexdigest()
    assert md["codeVersion"].startswith("0.") and "+recognition." in md["codeVersion"]
    sidecars = [n for n in stored_files(settings, "models") if n.endswith(".meta.json")]
    assert len(sidecars) == 1 and json.loads((settings.data_dir / "models" / sidecars[0]).read_text()) == md

    exported = client.get(f"/api/sets/{s['id']}/export")
    assert exported.status_code == 200
    assert "attachment" in exported.headers["content-disposition"]
    imported = client.post(
        "/api/sets/import", params={"name": "copy"}, content=exported.content, headers={"content-type": "application/json"}
    )
    assert imported.status_code == 201, imported.text
    copy = imported.json()
    assert copy["id"] != s["id"] and copy["name"] == "copy"
    assert [e["name"] for e in copy["expressions"]] == [e["name"] for e in s["expressions"]]
    assert {e["id"] for e in copy["expressions"]}.isdisjoint(e["id"] for e in s["expressions"])
    assert copy["trainingDataHash"] == s["trainingDataHash"]  # content hash: ids do not enter it
    assert copy["currentModelId"] not in (None, s["currentModelId"]) and copy["modelUpToDate"] is True
    assert json.loads(client.get(f"/api/models/{copy['currentModelId']}/document").content) == json.loads(raw)

    again = wait_job(client, train(client, copy["id"])["id"])
    assert again["status"] == "succeeded", again
    retrained = json.loads(client.get(f"/api/models/{again['modelId']}/document").content)
    assert retrained == json.loads(raw)  # same frames, same seed: the same model
    models = client.get(f"/api/sets/{copy['id']}/models").json()
    assert [m["version"] for m in models] == [2, 1] and [m["isCurrent"] for m in models] == [True, False]


def test_recordings_keep_landmarks_and_crops_and_can_be_retaken(client, settings):
    s = create_set(client, expressions=["wink"])
    rng = np.random.default_rng(1)
    neutral = s["expressions"][0]["id"]
    body = frames(12, np.zeros(dim()), rng, landmarks=True, crops=True)
    rec = client.post(f"/api/expressions/{neutral}/recordings", json=body).json()
    assert rec["frameCount"] == 12 and rec["hasLandmarks"] and rec["hasCrops"]
    assert rec["durationMs"] == pytest.approx(11 * 33.3)
    got = client.get(f"/api/recordings/{rec['id']}/frames").json()
    assert got["frames"][3]["crop"] == body["frames"][3]["crop"]
    assert np.allclose(got["frames"][3]["landmarks"], body["frames"][3]["landmarks"])
    assert got["frames"][3]["features"] == body["frames"][3]["features"]
    old_files = stored_files(settings, "recordings")

    retake = client.put(f"/api/recordings/{rec['id']}", json=frames(15, np.ones(dim()), rng))
    assert retake.status_code == 200, retake.text
    new = retake.json()
    assert new["id"] == rec["id"] and new["frameCount"] == 15 and not new["hasCrops"] and new["sha256"] != rec["sha256"]
    assert len(stored_files(settings, "recordings")) == 1 and stored_files(settings, "recordings") != old_files
    assert [r["id"] for r in client.get(f"/api/expressions/{neutral}/recordings").json()] == [rec["id"]]

    assert client.delete(f"/api/recordings/{rec['id']}").status_code == 204
    assert client.get(f"/api/recordings/{rec['id']}").status_code == 404
    assert stored_files(settings, "recordings") == []


def test_sets_and_expressions_rename_and_delete(client, settings):
    s = fill_set(client, create_set(client, expressions=["wink", "smile"]))
    assert client.patch(f"/api/sets/{s['id']}", json={"name": "renamed"}).json()["name"] == "renamed"
    wink, smile = s["expressions"][1]["id"], s["expressions"][2]["id"]
    assert client.patch(f"/api/expressions/{wink}", json={"name": "big wink"}).json()["name"] == "big wink"
    assert client.delete(f"/api/expressions/{smile}").status_code == 204
    assert [e["name"] for e in client.get(f"/api/sets/{s['id']}/expressions").json()] == ["neutral", "big wink"]
    assert len(stored_files(settings, "recordings")) == 2
    assert [x["name"] for x in client.get("/api/sets").json()] == ["renamed"]
    assert client.delete(f"/api/sets/{s['id']}").status_code == 204
    assert client.get("/api/sets").json() == [] and stored_files(settings, "recordings") == []


def test_new_set_defaults_to_every_schema_block(client):
    s = client.post("/api/sets", json={"name": "all"}).json()
    assert s["featureBlocks"] == ["eq5", "mesh", "blendshapes", "hog", "lbp"]
    assert s["featureCount"] == sum(block_size(b) for b in s["featureBlocks"])
    assert [e["name"] for e in s["expressions"]] == ["neutral"] and s["expressions"][0]["isNeutral"]
    # Blocks are stored in schema order whatever order they were asked for in.
    s = client.post("/api/sets", json={"name": "geo", "featureBlocks": ["blendshapes", "eq5"]}).json()
    assert s["featureBlocks"] == ["eq5", "blendshapes"]


# --- training jobs --------------------------------------------------------------------------------


def test_jobs_run_in_worker_processes_several_at_once(tmp_path):
    settings = make_settings(tmp_path, training_workers=2)
    with api_client(create_app(settings, training_function=train_after_pause)) as client:
        sets = [fill_set(client, create_set(client, name=f"s{i}"), seed=i) for i in range(3)]
        jobs = [train(client, s["id"]) for s in sets]
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            states = [client.get(f"/api/jobs/{j['id']}").json() for j in jobs]
            if sum(j["status"] == "running" for j in states) == 2:
                break
            time.sleep(0.05)
        running = [j for j in states if j["status"] == "running"]
        assert len(running) == 2, states
        assert [j["status"] for j in states].count("queued") == 1  # max_workers bounds the parallelism
        pids = {j["workerPid"] for j in running}
        assert None not in pids and os.getpid() not in pids and len(pids) == 2
        finished = [wait_job(client, j["id"]) for j in jobs]
        assert [j["status"] for j in finished] == ["succeeded"] * 3
        assert all(j["workerPid"] is None for j in finished)
        listed = client.get("/api/jobs", params={"setId": sets[0]["id"]}).json()
        assert [j["id"] for j in listed] == [jobs[0]["id"]]
        assert len(client.get("/api/jobs").json()) == 3


def test_killed_worker_fails_the_job_and_keeps_the_previous_model(tmp_path):
    settings = make_settings(tmp_path)
    with api_client(create_app(settings)) as client:
        s = fill_set(client, create_set(client))
        first = wait_job(client, train(client, s["id"])["id"])
        assert first["status"] == "succeeded"
        model_files = stored_files(settings, "models")
        document = client.get(f"/api/models/{first['modelId']}/document").content

    # Same data folder, a training function that never returns: the worker is killed mid-training.
    with api_client(create_app(settings, training_function=train_forever)) as client:
        job = train(client, s["id"])
        running = wait_job(client, job["id"], timeout=30, until=("running",))
        deadline = time.monotonic() + 30
        while "waiting to be killed" not in running["stage"] and time.monotonic() < deadline:
            time.sleep(0.05)
            running = client.get(f"/api/jobs/{job['id']}").json()
        assert running["status"] == "running" and running["progress"] > 0.1, running
        os.kill(running["workerPid"], signal.SIGKILL)

        failed = wait_job(client, job["id"], timeout=30)
        assert failed["status"] == "failed" and failed["modelId"] is None and failed["workerPid"] is None
        assert "SIGKILL" in failed["error"] and "previous model" in failed["error"], failed["error"]
        assert "waiting to be killed" in failed["error"]  # names the stage it died in
        after = client.get(f"/api/sets/{s['id']}").json()
        assert after["currentModelId"] == first["modelId"] and after["modelUpToDate"] is True
        assert client.get(f"/api/models/{first['modelId']}/document").content == document
        model_from_json(json.loads(document))
        assert stored_files(settings, "models") == model_files  # no temp files, nothing half-written
        assert len(client.get(f"/api/sets/{s['id']}/models").json()) == 1


def test_training_error_is_reported_on_the_job(tmp_path):
    settings = make_settings(tmp_path)
    with api_client(create_app(settings, training_function=train_and_raise)) as client:
        s = fill_set(client, create_set(client))
        failed = wait_job(client, train(client, s["id"])["id"])
        assert failed["status"] == "failed"
        assert "ValueError: synthetic failure from the test's training function" in failed["error"]
        assert client.get(f"/api/sets/{s['id']}").json()["currentModelId"] is None
        assert stored_files(settings, "models") == []
        events = sse_jobs(client, failed["id"])  # a finished job's stream sends its final state and ends
        assert len(events) == 1 and events[0]["status"] == "failed"


def test_restart_fails_interrupted_jobs_and_sweeps_unreferenced_files(tmp_path, settings):
    with api_client(create_app(settings)) as client:
        s = fill_set(client, create_set(client))
    with closing(sqlite3.connect(settings.db_path)) as conn, conn:
        conn.execute(
            "INSERT INTO training_jobs (set_id, status, progress, stage, training_data_hash, config, created_at)"
            " VALUES (?, 'running', 0.5, 'training', 'x', '{}', 'now')",
            (s["id"],),
        )
    (settings.data_dir / "models").mkdir(exist_ok=True)
    (settings.data_dir / "models" / ".tmp-crashed").write_bytes(b"half")
    (settings.data_dir / "recordings" / "orphan.npz").write_bytes(b"never committed")
    kept = [n for n in stored_files(settings, "recordings") if n != "orphan.npz"]
    with api_client(create_app(settings)) as client:
        job = client.get("/api/jobs").json()[0]
        assert job["status"] == "failed" and "server stopped" in job["error"]
        assert stored_files(settings, "models") == [] and stored_files(settings, "recordings") == kept
        assert len(kept) == len(s["expressions"])


# --- validation -----------------------------------------------------------------------------------


@pytest.fixture
def wink(client):
    """A set with neutral + wink, no recordings; returns (set, wink expression id)."""
    s = create_set(client, expressions=["wink"])
    return s, s["expressions"][1]["id"]


def _frames(n=12, **kw):
    return frames(n, np.zeros(dim()), np.random.default_rng(3), **kw)


def _refused(client, settings, method, url, status, *needles, **kwargs):
    before = snapshot(client, settings)
    response = client.request(method, url, **kwargs)
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == "application/json"
    detail = response.json()["detail"]
    assert isinstance(detail, str)
    for needle in needles:
        assert needle in detail, detail
    assert snapshot(client, settings) == before  # nothing stored was lost or half-written
    return detail


def _with(body, fn):
    fn(body["frames"])
    return body


@pytest.mark.parametrize(
    ("mutate", "needles"),
    [
        (lambda f: f[2]["features"]["eq5"].pop(), ["frame 2", "'eq5' has 9 values", "10"]),
        (lambda f: f[0]["features"].pop("mesh"), ["frame 0", "missing feature blocks ['mesh']"]),
        (lambda f: f[1]["features"].update(hog=[0.0]), ["frame 1", "unexpected feature blocks ['hog']"]),
        (lambda f: f[4]["features"]["blendshapes"].__setitem__(7, float("nan")), ["frame 4", "'blendshapes'", "NaN"]),
        (lambda f: f[5]["features"]["eq5"].__setitem__(0, float("inf")), ["frame 5", "infinity"]),
        (lambda f: f[3].update(timestampMs=-1.0), ["goes back at frame 3"]),
    ],
    ids=["short-block", "missing-block", "unknown-block", "nan", "inf", "time-backwards"],
)
def test_bad_features_are_refused_naming_the_problem(client, settings, wink, mutate, needles):
    body = _with(_frames(), mutate)
    # allow_nan: Python's json writes NaN/Infinity, which the server's JSON parser accepts and must reject.
    _refused(client, settings, "POST", f"/api/expressions/{wink[1]}/recordings", 422, *needles,
             content=json.dumps(body), headers={"content-type": "application/json"})


@pytest.mark.parametrize(
    ("options", "mutate", "needles"),
    [
        ({"landmarks": True}, lambda f: f[1]["landmarks"].pop(), ["frame 1", "478x3", "477 points"]),
        ({"landmarks": True}, lambda f: f[2]["landmarks"][5].append(0.0), ["frame 2", "478x3", "point 5"]),
        ({"landmarks": True}, lambda f: f[3].pop("landmarks"), ["frame 3 lacks landmarks"]),
        ({"landmarks": True}, lambda f: f[0]["landmarks"][0].__setitem__(1, float("nan")), ["landmarks", "NaN"]),
        ({"crops": True}, lambda f: f[1].update(crop=base64.b64encode(bytes(99)).decode()), ["frame 1", "99 bytes", "100x100"]),
        ({"crops": True}, lambda f: f[1].update(crop="not base64!"), ["frame 1", "not valid base64"]),
    ],
    ids=["landmarks-477", "landmark-4d", "landmarks-missing", "landmarks-nan", "crop-size", "crop-b64"],
)
def test_bad_landmarks_and_crops_are_refused(client, settings, wink, options, mutate, needles):
    body = _with(_frames(**options), mutate)
    _refused(client, settings, "POST", f"/api/expressions/{wink[1]}/recordings", 422, *needles,
             content=json.dumps(body), headers={"content-type": "application/json"})


def test_empty_and_malformed_uploads_are_refused(client, settings, wink):
    url = f"/api/expressions/{wink[1]}/recordings"
    _refused(client, settings, "POST", url, 422, "no frames", json={"featureSchemaVersion": 1, "frames": []})
    _refused(client, settings, "POST", url, 422, "request body is missing or empty")
    _refused(client, settings, "POST", url, 422, "not valid JSON", content=b"{", headers={"content-type": "application/json"})
    _refused(client, settings, "POST", url, 422, "featureSchemaVersion is 99", json={**_frames(), "featureSchemaVersion": 99})
    _refused(client, settings, "POST", url, 422, "frames[0].timestampMs", json={"featureSchemaVersion": 1, "frames": [{"features": {}}]})


def test_a_retake_that_fails_validation_keeps_the_old_take(client, settings, wink):
    rec = client.post(f"/api/expressions/{wink[1]}/recordings", json=_frames()).json()
    bad = _with(_frames(), lambda f: f[0]["features"]["eq5"].pop())
    _refused(client, settings, "PUT", f"/api/recordings/{rec['id']}", 422, "'eq5' has 9 values", json=bad)
    assert client.get(f"/api/recordings/{rec['id']}").json() == rec


def test_oversized_uploads_are_refused_before_being_read(tmp_path):
    settings = make_settings(tmp_path, max_upload_bytes=4096)
    with api_client(create_app(settings)) as client:
        s = create_set(client, expressions=["wink"])
        url = f"/api/expressions/{s['expressions'][1]['id']}/recordings"
        body = json.dumps(_frames()).encode()
        assert len(body) > 4096
        detail = _refused(client, settings, "POST", url, 413, "limit of 4096 bytes", "max_upload_bytes",
                          content=body, headers={"content-type": "application/json"})
        assert f"is {len(body)} bytes" in detail

        def chunks():  # no Content-Length: counted as it arrives and cut off at the limit
            for i in range(0, len(body), 1000):
                yield body[i : i + 1000]

        _refused(client, settings, "POST", url, 413, "limit of 4096 bytes", content=chunks(),
                 headers={"content-type": "application/json"})
        small = client.post(url, json=frames(1, np.zeros(dim(["eq5"])), np.random.default_rng(0), blocks=["eq5"]))
        assert small.status_code == 422  # under the limit: reaches validation (wrong blocks for this set)


@pytest.mark.parametrize(
    ("method", "url"),
    [
        ("GET", "/api/sets/999"),
        ("PATCH", "/api/sets/999"),
        ("DELETE", "/api/sets/999"),
        ("GET", "/api/sets/999/expressions"),
        ("POST", "/api/sets/999/expressions"),
        ("GET", "/api/sets/999/export"),
        ("GET", "/api/sets/999/models"),
        ("POST", "/api/sets/999/jobs"),
        ("GET", "/api/expressions/999"),
        ("PATCH", "/api/expressions/999"),
        ("DELETE", "/api/expressions/999"),
        ("GET", "/api/expressions/999/recordings"),
        ("POST", "/api/expressions/999/recordings"),
        ("GET", "/api/recordings/999"),
        ("GET", "/api/recordings/999/frames"),
        ("PUT", "/api/recordings/999"),
        ("DELETE", "/api/recordings/999"),
        ("GET", "/api/models/999"),
        ("GET", "/api/models/999/document"),
        ("GET", "/api/jobs/999"),
        ("GET", "/api/jobs/999/events"),
    ],
)
def test_unknown_ids_are_404_naming_the_id(client, settings, method, url):
    body = {"PATCH": {"name": "x"}, "PUT": _frames(), "POST": _frames() if "recordings" in url else {"name": "x"}}.get(method)
    if url.endswith("/jobs"):
        body = None  # its body is optional
    detail = _refused(client, settings, method, url, 404, "999", "does not exist", json=body)
    assert detail.split()[0] in ("expression", "recording", "model", "training")


def test_training_needs_two_expressions_and_enough_frames(client, settings):
    lonely = client.post("/api/sets", json={"name": "only neutral", "featureBlocks": BLOCKS}).json()
    fill_set(client, lonely)
    _refused(client, settings, "POST", f"/api/sets/{lonely['id']}/jobs", 422, "fewer than two expressions")

    s = create_set(client, expressions=["wink", "smile"])
    rng = np.random.default_rng(0)
    neutral, wink, smile = (e["id"] for e in s["expressions"])
    client.post(f"/api/expressions/{neutral}/recordings", json=frames(12, np.zeros(dim()), rng))
    client.post(f"/api/expressions/{wink}/recordings", json=frames(4, np.ones(dim()), rng))
    _refused(client, settings, "POST", f"/api/sets/{s['id']}/jobs", 422,
             "too few frames", "'wink' has 4", "'smile' has 0", "at least 10", "min_frames_per_expression")
    assert client.get("/api/jobs").json() == []


def test_names_are_checked(client, settings, wink):
    s, wink_id = wink
    neutral = s["expressions"][0]["id"]
    _refused(client, settings, "POST", f"/api/sets/{s['id']}/expressions", 409, "already has an expression named 'WINK'",
             json={"name": "WINK"})
    _refused(client, settings, "POST", f"/api/sets/{s['id']}/expressions", 409, "neutral", json={"name": "Neutral"})
    _refused(client, settings, "POST", f"/api/sets/{s['id']}/expressions", 422, "name", json={"name": "   "})
    _refused(client, settings, "DELETE", f"/api/expressions/{neutral}", 409, "neutral expression cannot be deleted")
    _refused(client, settings, "PATCH", f"/api/expressions/{neutral}", 409, "cannot be renamed", json={"name": "calm"})
    _refused(client, settings, "POST", "/api/sets", 422, "featureBlocks", json={"name": "x", "featureBlocks": ["nose"]})
    _refused(client, settings, "POST", "/api/sets", 422, "featureBlocks is empty", json={"name": "x", "featureBlocks": []})


def _exported(client):
    s = fill_set(client, create_set(client, expressions=["wink"]), n=12)
    assert wait_job(client, train(client, s["id"])["id"])["status"] == "succeeded"
    return json.loads(client.get(f"/api/sets/{s['id']}/export").content)


def _corrupt_model_count(doc):
    doc["model"]["document"]["featureCount"] = 7


def _corrupt_recording(doc):
    doc["expressions"][1]["recordings"][0]["frames"][0]["features"]["mesh"][3] = float("nan")


@pytest.mark.parametrize(
    ("corrupt", "needles"),
    [
        (lambda d: d.update(format="something else"), ["format"]),
        (lambda d: d.pop("expressions"), ["expressions", "Field required"]),
        (lambda d: d["set"].update(featureSchemaVersion=0), ["feature schema 0"]),
        (lambda d: d["expressions"].pop(0), ["exactly one neutral expression"]),
        (lambda d: d["expressions"][1].update(name="NEUTRAL", isNeutral=False), ["same name"]),
        (_corrupt_model_count, ["model:", "standardisation.mean must be an array of 7 numbers"]),
        (lambda d: d["model"]["document"]["ensembles"].pop("wink"), ["model:", "ensembles['wink']"]),
        (_corrupt_recording, ["expressions[1] ('wink') recordings[0]", "frame 0", "NaN"]),
    ],
    ids=["format", "no-expressions", "schema", "no-neutral", "duplicate", "model-count", "model-ensemble", "recording"],
)
def test_corrupt_import_files_are_refused_and_store_nothing(client, settings, corrupt, needles):
    doc = _exported(client)
    corrupt(doc)
    _refused(client, settings, "POST", "/api/sets/import", 422, "import file is not a valid Mimic expression-set export",
             *needles, content=json.dumps(doc), headers={"content-type": "application/json"})


def test_import_of_a_file_that_is_not_json_is_422(client, settings):
    _refused(client, settings, "POST", "/api/sets/import", 422, "import file", "not valid JSON",
             content=b"\x89PNG\r\n\x1a\n not an export", headers={"content-type": "application/json"})


# --- the OpenAPI contract -------------------------------------------------------------------------


def test_openapi_is_clean_enough_to_generate_a_client(client):
    schema = client.get("/api/openapi.json").json()
    ids = []
    for path, operations in schema["paths"].items():
        for method, op in operations.items():
            ids.append(op["operationId"])
            assert op["operationId"][0].islower() and "_" not in op["operationId"], (method, path)
            ok = next(code for code in op["responses"] if code.startswith("2"))
            assert ok == "204" or op["responses"][ok].get("content"), (method, path)
            if path != "/health":
                assert op["responses"]["404"]["content"]["application/json"]["schema"]["$ref"].endswith("/ErrorResponse")
                assert op["responses"]["422"]["content"]["application/json"]["schema"]["$ref"].endswith("/ErrorResponse")
    assert len(ids) == len(set(ids))
    assert {"createExpressionSet", "createRecording", "replaceRecording", "createTrainingJob", "streamTrainingJobEvents",
            "exportExpressionSet", "importExpressionSet", "getModelDocument"} <= set(ids)
    names = set(schema["components"]["schemas"])
    assert not any(n.endswith(("-Input", "-Output")) for n in names) and "HTTPValidationError" not in names
    sse = schema["paths"]["/jobs/{jobId}/events"]["get"]["responses"]["200"]["content"]["text/event-stream"]
    assert sse["itemSchema"]["properties"]["data"]["contentSchema"]["$ref"].endswith("/TrainingJobPublic")
    blocks = schema["components"]["schemas"]["ExpressionSetCreate"]["properties"]["featureBlocks"]
    assert "hog" in json.dumps(blocks)  # the schema's block names are an enum the client can use


def test_a_set_on_handcrafted_plus_cnn_features_records_and_trains(client, settings):
    """The cnn block (face-api's 256-value embedding) is a block like any other: validated, stored, trained on."""
    blocks = ["eq5", "mesh", "blendshapes", "cnn"]
    s = fill_set(client, create_set(client, "cnn", blocks=["cnn", "eq5", "mesh", "blendshapes"]))
    assert s["featureBlocks"] == blocks and s["featureCount"] == dim(blocks) == 103 + 256
    # A recording without the cnn block (or with the wrong length) is refused, naming the block.
    wink = s["expressions"][1]["id"]
    short = frames(3, np.zeros(dim(blocks)), np.random.default_rng(1), blocks=blocks)
    short["frames"][0]["features"]["cnn"] = short["frames"][0]["features"]["cnn"][:255]
    r = client.post(f"/api/expressions/{wink}/recordings", json=short)
    assert r.status_code == 422 and "cnn" in r.json()["detail"]
    job = wait_job(client, train(client, s["id"])["id"])
    assert job["status"] == "succeeded", job
    doc = client.get(f"/api/models/{job['modelId']}/document").json()
    assert doc["featureSchema"] == "v1:eq5+mesh+blendshapes+cnn" and doc["featureCount"] == dim(blocks)
