"""/api/characters/{character}/labels: the user's relabels of a character's expression database —
read (empty before the first save), replaced whole, refused with a reason for a character the page
serves no pack of, for bad labels and for entries past the database's count, and a damaged stored
file reported and never replaced, by a read or a save."""

from __future__ import annotations

import json
from unittest import mock

import pytest

from tests.server_kit import api_client

from common.character_labels import labels_path, relabels_for
from server.app import create_app
from server.settings import Settings

DATABASE = {"seed": 1, "count": 4000, "planVersion": 1}


@pytest.fixture
def settings(tmp_path):
    dist = tmp_path / "dist"
    packs = dist / "models" / "characters"
    packs.mkdir(parents=True)
    (dist / "index.html").write_text("<!doctype html>")
    # The router only asks whether the pack is served; its content is the browser's business.
    (packs / "pip.pack.json").write_text("{}")
    return Settings(data_dir=tmp_path / "data", web_dist=dist)


@pytest.fixture
def client(settings):
    with api_client(create_app(settings)) as client:
        yield client


def put(client, relabels, database=DATABASE, character="pip"):
    return client.put(f"/api/characters/{character}/labels", json={"database": database, "relabels": relabels})


def test_nothing_stored_reads_as_an_empty_document(client, settings):
    r = client.get("/api/characters/pip/labels")
    assert r.status_code == 200, r.text
    assert r.json() == {"format": "mimic.character-labels", "version": 1, "character": "pip", "database": None, "relabels": {}, "updatedAt": None}
    assert not labels_path(settings.data_dir, "pip").exists()


def test_relabels_are_stored_where_training_reads_them_and_read_back(client, settings):
    r = put(client, {"2001": "sadness", "123": "joy"})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["database"] == DATABASE and body["relabels"] == {"123": "joy", "2001": "sadness"}
    assert body["updatedAt"].endswith("Z")
    stored = json.loads(labels_path(settings.data_dir, "pip").read_text())
    assert relabels_for(stored, 1, 4000, 1) == {123: "joy", 2001: "sadness"}
    assert client.get("/api/characters/pip/labels").json() == body
    # A save replaces the file whole: an entry left out is no longer relabelled.
    assert put(client, {"5": "fear"}).json()["relabels"] == {"5": "fear"}
    assert client.get("/api/characters/pip/labels").json()["relabels"] == {"5": "fear"}


def test_a_character_without_a_served_pack_is_404_with_what_to_do(client, settings):
    for r in (client.get("/api/characters/grumbold/labels"), put(client, {}, character="grumbold")):
        assert r.status_code == 404
        assert "no retarget pack for 'grumbold'" in r.json()["detail"] and "training.characters.ship" in r.json()["detail"]
    assert not (settings.data_dir / "characters").exists()


def test_a_malformed_character_id_is_refused(client):
    r = client.get("/api/characters/Pip!/labels")
    assert r.status_code == 422 and "character" in r.json()["detail"]


@pytest.mark.parametrize(
    ("body", "words"),
    [
        ({"database": DATABASE, "relabels": {"3": "happy"}}, "relabels[3]: Input should be 'neutral'"),
        ({"database": DATABASE, "relabels": {"4000": "joy"}}, "below the database's count 4000"),
        ({"database": DATABASE, "relabels": {"-1": "joy"}}, "relabel key '-1' is not an entry index"),
        ({"database": {"seed": 1, "count": 4000}, "relabels": {}}, "database.planVersion"),
        ({"database": DATABASE, "relabels": {}, "extra": 1}, "extra"),
        ({"relabels": {"3": "joy"}}, "database"),
    ],
)
def test_bad_relabels_are_refused_with_the_reason_and_change_nothing(client, settings, body, words):
    assert put(client, {"7": "anger"}).status_code == 200
    before = labels_path(settings.data_dir, "pip").read_bytes()
    r = client.put("/api/characters/pip/labels", json=body)
    assert r.status_code == 422, r.text
    assert words in r.json()["detail"], r.json()["detail"]
    assert labels_path(settings.data_dir, "pip").read_bytes() == before


def test_a_damaged_file_is_reported_and_left_alone(client, settings):
    path = labels_path(settings.data_dir, "pip")
    path.parent.mkdir(parents=True)
    for damaged in (b"{not json", json.dumps({"format": "mimic.character-labels", "version": 1, "character": "grumbold"}).encode()):
        path.write_bytes(damaged)
        for r in (client.get("/api/characters/pip/labels"), put(client, {"1": "joy"})):
            assert r.status_code == 409, r.text
            detail = r.json()["detail"]
            assert str(path) in detail and "fix or delete it" in detail, detail
        assert path.read_bytes() == damaged


def test_a_failed_write_keeps_the_previous_file(client, settings):
    assert put(client, {"7": "anger"}).status_code == 200
    path = labels_path(settings.data_dir, "pip")
    before = path.read_bytes()
    with mock.patch("common.data_folder.os.replace", side_effect=OSError("disk full")):
        with pytest.raises(OSError):
            put(client, {"8": "joy"})
    assert path.read_bytes() == before
    assert [p.name for p in path.parent.iterdir()] == ["labels.json"]  # the temp file is gone too
