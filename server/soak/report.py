"""The soak's printed report (docs/soak.md says what each line means)."""

from __future__ import annotations

import json


def _fmt(v: float | None) -> str:
    return "-" if v is None else f"{v:.1f}"


def report(s: dict) -> str:
    lat = s["latency_ms"]
    lines = [
        f"Mimic soak: {s['clients']} clients for {s['elapsed_s']:.1f} s (asked {s['seconds']:g} s), seed {s['seed']}, port {s['port']}",
        f"requests     {s['requests']} answered, {s['requests_per_s']:.1f}/s (the clients' own process used {s['soak_cpu_s']:.1f} s of CPU)",
        f"latency      p50 {_fmt(lat['p50'])} ms  p95 {_fmt(lat['p95'])} ms  p99 {_fmt(lat['p99'])} ms  max {_fmt(lat['max'])} ms",
    ]
    for op, o in s["operations"].items():
        lines.append(f"  {op:<18} {o['count']:>7}  p50 {_fmt(o['p50_ms']):>7} ms  p95 {_fmt(o['p95_ms']):>7} ms")
    def kind(k: str, v: int) -> str:
        ops = s.get("errors_by_operation", {}).get(k, {})
        where = f" ({', '.join(f'{op} {n}' for op, n in ops.items())})" if k.startswith("HTTP") and ops else ""
        return f"{k} {v}{where}"

    errors = ", ".join(kind(k, v) for k, v in s["errors"].items()) or "none"
    lines.append(f"errors       {errors}")
    unexpected = ", ".join(f"{k} {v}" for k, v in s["unexpected"].items()) or "none"
    lines.append(f"unexpected   {unexpected}")
    lines += [f"  {sample}" for sample in s["unexpected_samples"][:10]]
    restarts = [k["restart_s"] for k in s["kills"] if "restart_s" in k]
    restart = f" (restart to health 200: median {sorted(restarts)[len(restarts) // 2]:.1f} s, max {max(restarts):.1f} s)" if restarts else ""
    lines.append(f"kills        {s['kills_survived']} survived of {s['kills_requested']}{restart}")
    j = s["training_jobs"]
    open_jobs = j["started"] - j["succeeded"] - j["interrupted_by_kill"] - j["failed"]
    lines.append(f"training     {j['started']} jobs started, {j['succeeded']} succeeded, {j['interrupted_by_kill']} interrupted by a kill, "
                 f"{j['failed']} failed otherwise, {open_jobs} not finished when the clients stopped")
    per_kind = ", ".join(f"{k} {v['checked']}" + (f" ({v['lost']} lost)" if v["lost"] else "") for k, v in s["items"].items())
    lines.append(f"items        {s['items_checked']} checked: {per_kind}")
    lines.append(f"lost         {s['items_lost'] if s['items_lost'] is not None else 'not verified'}")
    lines += [f"  {loss}" for loss in s["losses"][:20]]
    lines += [f"  while checking: {sample}" for sample in s.get("verify_unexpected", [])[:10]]
    integrity = s["integrity_check"] if s["integrity_check"] == "ok" else "; ".join(s["integrity_check"])
    after = s["integrity_after_kills"] if s["integrity_after_kills"] == "ok" else json.dumps(s["integrity_after_kills"])
    lines.append(f"integrity    {integrity} at the end, {after} after every kill; files named by rows: {s['storage_check'] if s['storage_check'] == 'ok' else '; '.join(s['storage_check'])}")
    for key in ("final_start_error",):
        if key in s:
            lines.append(f"{key}: {s[key]}")
    lines.append("PASS" if s["ok"] else "FAIL: " + "; ".join(s["failures"]))
    if "kept" in s:
        lines.append(f"data folder and server log kept in {s['kept']}")
    return "\n".join(lines)
