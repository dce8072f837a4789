"""Only Mimic's own page reaches the server (server/access.py, server/api/content_type.py).

Each request the security review sent is replayed: a page that rebinds its DNS name to 127.0.0.1
(Host: evil.example:PORT), simple cross-site requests (text/plain, an empty form, no body), and
requests without the launch's session; each is refused with 403/415 and nothing stored changes.
Then remote mode: nothing without the access token, which signs a browser in once.
"""

from __future__ import annotations

import html
import json

import pytest
from fastapi.testclient import TestClient

from server.access import SIGN_IN_PATH, parse_host
from server.app import create_app
from server.headers import SECURITY_HEADERS
from server.settings import Settings
from tests.server_kit import api_client, make_settings
from tests.test_server_takes import TEMPLATE, record

PORT = 8000  # make_settings' default port


@pytest.fixture
def app(settings):
    return create_app(settings)


@pytest.fixture
def page(app):
    """Mimic's own page: signed in, addressed to 127.0.0.1."""
    with api_client(app) as client:
        yield client


def a_set(client) -> int:
    res = client.post("/api/sets", json={"name": "mine"})
    assert res.status_code == 201, res.text
    return res.json()["id"]


def everything(client) -> dict:
    """What a user would see stored: sets, takes, performers."""
    return {path: client.get(path).json() for path in ("/api/sets", "/api/takes", "/api/face-data/performers")}


# --- DNS rebinding: the Host header names another site ------------------------------------------


@pytest.mark.parametrize("host", ["evil.example:8000", "evil.example", "127.0.0.1:9999", "localhost.evil.example:8000", "", "[::1"])
def test_a_request_addressed_to_another_name_is_refused_even_with_the_session(page, host):
    set_id = a_set(page)
    take_id = record(page, 1)
    before = everything(page)
    for method, path in [
        ("GET", "/api/sets"),
        ("GET", f"/api/takes/{take_id}"),
        ("GET", "/api/face-data/sessions/1/neutral"),
        ("GET", f"/api/sets/{set_id}/export"),
        ("DELETE", f"/api/sets/{set_id}"),
        ("PATCH", f"/api/takes/{take_id}"),
        ("GET", "/"),
    ]:
        res = page.request(method, path, headers={"host": host}, json={"name": "owned"} if method == "PATCH" else None)
        assert res.status_code == 403, (method, path, res.text)
        assert "not this Mimic server" in res.text or "not a host name" in res.text
    assert everything(page) == before


@pytest.mark.parametrize("host", ["127.0.0.1:8000", "localhost:8000", "LOCALHOST:8000", "[::1]:8000"])
def test_loopback_names_with_the_servers_port_are_this_server(page, host):
    assert page.get("/api/sets", headers={"host": host}).status_code == 200


def test_names_given_with_allowed_host_are_accepted(tmp_path):
    app = create_app(make_settings(tmp_path, allowed_hosts="mimic.lan, studio.local"))
    with api_client(app) as client:
        assert client.get("/api/sets", headers={"host": "mimic.lan:8000"}).status_code == 200
        assert client.get("/api/sets", headers={"host": "studio.local"}).status_code == 200  # behind a proxy on :80
        assert client.get("/api/sets", headers={"host": "evil.example:8000"}).status_code == 403


def test_an_allowed_host_must_be_a_plain_name(tmp_path):
    with pytest.raises(ValueError, match="not a plain host name"):
        make_settings(tmp_path, allowed_hosts="http://mimic.lan:8000")


def test_allowed_hosts_come_from_the_environment_comma_separated(tmp_path, monkeypatch):
    monkeypatch.setenv("MIMIC_ALLOWED_HOSTS", "Mimic.LAN,studio.local")
    assert Settings(data_dir=tmp_path / "d", web_dist=tmp_path / "w").allowed_hosts == ("mimic.lan", "studio.local")


@pytest.mark.parametrize(
    ("raw", "parsed"),
    [("127.0.0.1:8000", ("127.0.0.1", 8000)), ("[::1]:80", ("::1", 80)), ("Example.COM", ("example.com", None)),
     ("a:b", None), ("::1", None), ("[::1]x", None), ("host:123456", None), ("host:", None), ("", None)],
)
def test_host_headers_are_parsed_strictly(raw, parsed):
    assert parse_host(raw) == parsed


# --- cross-site requests without rebinding -------------------------------------------------------


def test_simple_cross_site_requests_are_refused_and_store_nothing(page, settings):
    set_id = a_set(page)
    before = everything(page)
    take_text = json.dumps(TEMPLATE).encode()
    evil = {"origin": "http://evil.example"}
    attempts = [
        # What the review sent: a take as text/plain, training with an empty form, a session with no body.
        ("POST", "/api/takes/import", {"content-type": "text/plain", **evil}, take_text),
        ("POST", f"/api/sets/{set_id}/jobs", {"content-type": "application/x-www-form-urlencoded", **evil}, b""),
        ("POST", "/api/face-data/performers/1/sessions", evil, b""),
        ("DELETE", f"/api/sets/{set_id}", evil, b""),
        ("GET", "/api/sets", evil, b""),
        # A same-site page on another port (SameSite ignores ports, Origin does not).
        ("POST", "/api/sets", {"content-type": "application/json", "origin": "http://127.0.0.1:3000"}, b'{"name":"x"}'),
        # A browser that sends Sec-Fetch-Site but no Origin.
        ("POST", "/api/sets", {"content-type": "application/json", "sec-fetch-site": "cross-site"}, b'{"name":"x"}'),
        ("GET", f"/api/sets/{set_id}/export", {"sec-fetch-site": "same-site"}, b""),
        ("POST", "/api/sets", {"content-type": "application/json", "origin": "null"}, b'{"name":"x"}'),
    ]
    for method, path, headers, body in attempts:
        res = page.request(method, path, headers=headers, content=body)
        assert res.status_code == 403, (method, path, res.text)
        assert "only its own page" in res.json()["detail"]
    assert everything(page) == before
    assert not (settings.data_dir / "takes").exists() or not any((settings.data_dir / "takes").iterdir())


def test_the_own_origin_and_a_typed_address_are_accepted(page):
    assert page.post("/api/sets", json={"name": "a"}, headers={"origin": "http://127.0.0.1:8000", "sec-fetch-site": "same-origin"}).status_code == 201
    assert page.get("/api/sets", headers={"sec-fetch-site": "none"}).status_code == 200


# --- the declared Content-Type -------------------------------------------------------------------


def test_a_body_must_come_with_its_endpoints_declared_type(page):
    set_id = a_set(page)
    before = everything(page)
    take_text = json.dumps(TEMPLATE).encode()
    refused = [
        ("POST", "/api/takes/import", "text/plain", take_text),
        ("POST", "/api/sets", "text/plain", b'{"name":"x"}'),
        ("POST", "/api/sets", None, b'{"name":"x"}'),
        ("POST", f"/api/sets/{set_id}/jobs", "application/x-www-form-urlencoded", b""),
        ("POST", f"/api/sets/{set_id}/jobs", "multipart/form-data; boundary=x", b"--x--"),
        ("POST", "/api/face-data/performers/1/sessions", "text/plain", b""),
        ("PATCH", f"/api/sets/{set_id}", "application/x-www-form-urlencoded", b"name=owned"),
    ]
    for method, path, content_type, body in refused:
        headers = {"content-type": content_type} if content_type else {}
        res = page.request(method, path, headers=headers, content=body)
        assert res.status_code == 415, (method, path, res.text)
        assert "Content-Type" in res.json()["detail"] or "no body" in res.json()["detail"]
    assert everything(page) == before
    # The same requests with their declared types work.
    assert page.post("/api/takes/import", content=take_text, headers={"content-type": "application/json"}).status_code == 201
    assert page.patch(f"/api/sets/{set_id}", json={"name": "renamed"}).json()["name"] == "renamed"


# --- the launch's session -------------------------------------------------------------------------


def test_the_api_needs_the_session_that_loading_the_page_sets(app, settings):
    with TestClient(app, base_url="http://127.0.0.1:8000") as browser:
        res = browser.get("/api/sets")
        assert res.status_code == 403 and res.headers["x-mimic-session"] == "expired"
        assert "reload Mimic's page" in res.json()["detail"]
        assert browser.get("/api/health").status_code == 200  # launch scripts poll it without a session
        page = browser.get("/")  # no web build here: the "not built" page still starts the session
        cookie = page.headers["set-cookie"]
        assert cookie.startswith("mimic_session_8000=") and "HttpOnly" in cookie and "SameSite=Strict" in cookie
        assert browser.get("/api/sets").status_code == 200
        assert "set-cookie" not in browser.get("/").headers  # already signed in


def test_another_launchs_session_is_refused(settings):
    first, second = create_app(settings), create_app(settings)
    with api_client(first) as old_page, TestClient(second, base_url="http://127.0.0.1:8000") as after_restart:
        after_restart.cookies.set(first.state.access.cookie_name, first.state.access.secret)
        assert after_restart.get("/api/sets").status_code == 403
        assert old_page.get("/api/sets").status_code == 200


def test_each_port_has_its_own_session_cookie(tmp_path):
    a = create_app(make_settings(tmp_path / "a", port=8790)).state.access
    b = create_app(make_settings(tmp_path / "b", port=8791)).state.access
    assert a.cookie_name != b.cookie_name and a.secret != b.secret


# --- headers ------------------------------------------------------------------------------------------


def test_no_site_may_frame_the_ui_and_api_answers_are_not_cached(page):
    assert "frame-ancestors 'none'" in SECURITY_HEADERS["Content-Security-Policy"]
    assert "frame-ancestors 'none'" in page.get("/").headers["content-security-policy"]
    for path in ("/api/sets", "/api/health", "/api/no-such-thing"):
        assert page.get(path).headers["cache-control"] == "no-store", path
    refused = page.get("/api/sets", headers={"host": "evil.example"})
    assert refused.headers["cache-control"] == "no-store" and "frame-ancestors" in refused.headers["content-security-policy"]


# --- remote mode --------------------------------------------------------------------------------------


@pytest.fixture
def remote(tmp_path):
    settings = make_settings(tmp_path, host="0.0.0.0", allow_remote=True, access_token="correct-horse-battery-staple")
    app = create_app(settings)
    with TestClient(app, base_url="http://192.168.1.20:8000", follow_redirects=False) as client:
        yield client, app


def test_remote_mode_asks_for_the_token_before_anything(remote):
    client, _ = remote
    page = client.get("/")
    assert page.status_code == 401 and "Sign in to Mimic" in page.text and "set-cookie" not in page.headers
    api = client.get("/api/sets")
    assert api.status_code == 401 and "access token" in api.json()["detail"]
    assert client.get("/api/health").status_code == 200
    wrong = client.post(SIGN_IN_PATH, content=b"token=guess&next=/", headers={"content-type": "application/x-www-form-urlencoded"})
    assert wrong.status_code == 401 and "not this server's access token" in html.unescape(wrong.text)
    assert client.get("/api/sets").status_code == 401


def test_the_sign_in_form_gives_the_session_and_the_api_opens(remote):
    client, _ = remote
    res = client.post(SIGN_IN_PATH, content=b"token=correct-horse-battery-staple&next=/takes",
                      headers={"content-type": "application/x-www-form-urlencoded", "origin": "http://192.168.1.20:8000"})
    assert res.status_code == 303 and res.headers["location"] == "/takes"
    assert "HttpOnly" in res.headers["set-cookie"]
    assert client.get("/api/sets").status_code == 200
    assert client.get("/").status_code == 503  # past the gate: the (unbuilt) app itself


def test_the_printed_link_signs_in_and_sign_in_cannot_redirect_elsewhere(remote):
    client, app = remote
    link = app.state.access.sign_in_url("http://192.168.1.20:8000")
    res = client.get(link)
    assert res.status_code == 303 and res.headers["location"] == "/" and "set-cookie" in res.headers
    client.cookies.clear()
    away = client.post(SIGN_IN_PATH, content=b"token=correct-horse-battery-staple&next=//evil.example/",
                       headers={"content-type": "application/x-www-form-urlencoded"})
    assert away.headers["location"] == "/"


def test_another_sites_page_cannot_sign_in_for_the_user(remote):
    client, _ = remote
    res = client.post(SIGN_IN_PATH, content=b"token=correct-horse-battery-staple",
                      headers={"content-type": "application/x-www-form-urlencoded", "origin": "http://evil.example"})
    assert res.status_code == 403 and "set-cookie" not in res.headers


def test_remote_mode_refuses_names_it_was_not_given(remote):
    client, _ = remote
    assert client.get("/", headers={"host": "evil.example:8000"}).status_code == 403
    assert client.get("/", headers={"host": "10.0.0.7:8000"}).status_code == 401  # an address of this machine


def test_an_access_token_too_short_to_be_secret_is_refused(tmp_path):
    with pytest.raises(ValueError, match="access_token"):
        make_settings(tmp_path, host="0.0.0.0", allow_remote=True, access_token="1234")


def test_the_access_token_never_appears_in_the_log(tmp_path, caplog):
    settings = make_settings(tmp_path, host="0.0.0.0", allow_remote=True, access_token="correct-horse-battery-staple")
    with caplog.at_level("INFO"), TestClient(create_app(settings), base_url="http://192.168.1.20:8000") as client:
        client.get("/?token=correct-horse-battery-staple")
    ours = [r for r in caplog.records if r.name.startswith("mimic")]
    logged = " ".join(f"{r.getMessage()} {getattr(r, 'fields', '')}" for r in ours)
    assert "mimic started" in logged and "access_token" in logged  # the settings are logged, masked
    assert "correct-horse" not in logged
