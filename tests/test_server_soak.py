"""The soak and fault suite, short (docs/soak.md; `npm run soak -- --seconds 60` is the long one):
6 studio sessions for 8 s against a real `python -m server`, killed twice with SIGKILL and
restarted; afterwards every acknowledged item must be there and the database must pass
integrity_check. No timing is asserted (a slow 2-core machine passes); the whole run is bounded."""

from __future__ import annotations

from server.soak.report import report
from server.soak.run import Options, run_soak

KILLS = 2


def test_short_soak_loses_nothing_acknowledged(tmp_path):
    options = Options(seconds=8, clients=6, kills=KILLS, seed=7, jobs=1, work_dir=tmp_path, deadline_s=45, start_timeout_s=20)
    summary = run_soak(options)
    text = report(summary)
    print(text)
    assert summary["kills_survived"] == KILLS, text
    assert summary["items_lost"] == 0, text
    assert summary["integrity_check"] == "ok" and summary["integrity_after_kills"] == "ok", text
    # It did verify something: the sessions ran, recorded takes and got frames acknowledged.
    assert summary["items"]["frames"]["checked"] > 0 and summary["items"]["sets"]["checked"] == 6, text
    # Every answer was one the server should give (2xx, or a refusal the clients expect: the session
    # expired by a restart, a job already queued, …): no 500 and no crashed client.
    assert summary["unexpected"] == {}, text
    assert summary["ok"], text
