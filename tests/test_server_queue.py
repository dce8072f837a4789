"""The training queue is bounded: one job per set at a time (409), at most ``max_queued_jobs`` waiting
for a worker (429 with Retry-After), and a refused request creates no job."""

from __future__ import annotations

import os
import time
from pathlib import Path

from recognition.classify.train import train_expression_model
from server.app import create_app
from tests.server_kit import api_client, make_settings
from tests.test_server_expressions import create_set, fill_set, wait_job

GATE = "MIMIC_TEST_TRAINING_GATE_FILE"  # not MIMIC_*: conftest clears those for each test


def train_when_gate_opens(recordings, **kwargs):
    """Waits (in the worker process) until the test creates the gate file, then trains for real."""
    gate = Path(os.environ[GATE])
    deadline = time.monotonic() + 120
    while not gate.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    return train_expression_model(recordings, **kwargs)


def _gated_app(tmp_path, monkeypatch, **settings):
    gate = tmp_path / "gate"
    monkeypatch.setenv(GATE, str(gate))
    return create_app(make_settings(tmp_path, **settings), training_function=train_when_gate_opens), gate


def test_a_set_already_training_gets_409_and_no_second_job(tmp_path, monkeypatch):
    app, gate = _gated_app(tmp_path, monkeypatch)
    with api_client(app) as client:
        s = fill_set(client, create_set(client, expressions=["wink"]), n=12)
        first = client.post(f"/api/sets/{s['id']}/jobs")
        assert first.status_code == 202, first.text
        again = client.post(f"/api/sets/{s['id']}/jobs", json={"seed": 3})
        assert again.status_code == 409
        detail = again.json()["detail"]
        assert f"expression set {s['id']} is already training (job {first.json()['id']}" in detail and "wait for it" in detail
        assert [j["id"] for j in client.get("/api/jobs", params={"setId": s["id"]}).json()] == [first.json()["id"]]

        gate.touch()
        assert wait_job(client, first.json()["id"])["status"] == "succeeded"
        # Finished: the set may be trained again (one model version per job).
        second = client.post(f"/api/sets/{s['id']}/jobs", json={"seed": 3})
        assert second.status_code == 202, second.text
        assert wait_job(client, second.json()["id"])["status"] == "succeeded"
        assert [m["version"] for m in client.get(f"/api/sets/{s['id']}/models").json()] == [2, 1]


def test_beyond_max_queued_jobs_a_job_gets_429_with_retry_after(tmp_path, monkeypatch):
    app, gate = _gated_app(tmp_path, monkeypatch, training_workers=1, max_queued_jobs=1)
    with api_client(app) as client:
        sets = [fill_set(client, create_set(client, name=f"s{i}", expressions=["wink"]), n=12, seed=i) for i in range(3)]
        running = client.post(f"/api/sets/{sets[0]['id']}/jobs")
        waiting = client.post(f"/api/sets/{sets[1]['id']}/jobs")
        assert running.status_code == waiting.status_code == 202

        refused = client.post(f"/api/sets/{sets[2]['id']}/jobs")
        assert refused.status_code == 429
        assert int(refused.headers["retry-after"]) > 0
        detail = refused.json()["detail"]
        assert "the training queue is full" in detail and "max_queued_jobs" in detail and "1 training and 1 waiting" in detail
        assert client.get("/api/jobs", params={"setId": sets[2]["id"]}).json() == []  # no job row was created

        gate.touch()
        for job in (running, waiting):
            assert wait_job(client, job.json()["id"])["status"] == "succeeded"
        later = client.post(f"/api/sets/{sets[2]['id']}/jobs")
        assert later.status_code == 202, later.text
        assert wait_job(client, later.json()["id"])["status"] == "succeeded"
