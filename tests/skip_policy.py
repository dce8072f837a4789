"""pytest plugin: under `npm test` a skipped test fails the run.

A test skips when something it needs is missing (a package of requirements/train.txt, a model file
setup writes, the fer wheel). On a developer's app-only venv that is fine, and the summary says
why. Under `npm test` (``MIMIC_NO_SKIPS=1``) or in CI (``CI=true``) the same skip means the setup
did not do its job, and a run that skipped a test must not pass: the session's exit status becomes
"tests failed" and the skipped tests are listed with their reasons. tests/conftest.py loads it;
``pytest -p tests.skip_policy`` loads it anywhere else.
"""

from __future__ import annotations

import os
from typing import Mapping

import pytest

ENV = "MIMIC_NO_SKIPS"


def skips_fail(environ: Mapping[str, str] = os.environ) -> bool:
    """True when a skip must fail the run: MIMIC_NO_SKIPS set (not empty or 0), or CI=true (or 1)."""
    return environ.get(ENV, "").strip() not in ("", "0") or environ.get("CI", "").strip().lower() in ("true", "1")


def _reason(report: pytest.CollectReport | pytest.TestReport) -> str:
    longrepr = report.longrepr
    if isinstance(longrepr, tuple) and len(longrepr) == 3:  # (file, line, "Skipped: why")
        return str(longrepr[2]).removeprefix("Skipped: ")
    return str(longrepr)


class SkipPolicy:
    """Collects every skip (collection and run phases; xfail is not a skip) and acts at the end."""

    def __init__(self, enforce: bool) -> None:
        self.enforce = enforce
        self.skipped: list[tuple[str, str]] = []

    def _note(self, report: pytest.CollectReport | pytest.TestReport) -> None:
        if report.skipped and not hasattr(report, "wasxfail"):
            self.skipped.append((report.nodeid or str(report.fspath), _reason(report)))

    def pytest_collectreport(self, report: pytest.CollectReport) -> None:
        self._note(report)

    def pytest_runtest_logreport(self, report: pytest.TestReport) -> None:
        self._note(report)

    @pytest.hookimpl(trylast=True)
    def pytest_sessionfinish(self, session: pytest.Session, exitstatus: int) -> None:
        ok = (pytest.ExitCode.OK, pytest.ExitCode.NO_TESTS_COLLECTED)
        if self.enforce and self.skipped and exitstatus in ok:
            session.exitstatus = pytest.ExitCode.TESTS_FAILED

    def pytest_terminal_summary(self, terminalreporter) -> None:
        if not self.skipped:
            return
        if self.enforce:
            title = f"{len(self.skipped)} skipped: a skip fails this run ({ENV}=1 or CI=true)"
        else:
            title = f"{len(self.skipped)} skipped (under npm test, {ENV}=1 or CI=true, they would fail the run)"
        terminalreporter.write_sep("=", title, red=self.enforce, yellow=not self.enforce)
        for nodeid, reason in self.skipped:
            terminalreporter.write_line(f"SKIPPED {nodeid}: {reason}")


def pytest_configure(config: pytest.Config) -> None:
    # Read once, before any test: the tests' own fixtures clear MIMIC_* variables while they run.
    if not config.pluginmanager.has_plugin("mimic-skip-policy"):
        config.pluginmanager.register(SkipPolicy(skips_fail()), "mimic-skip-policy")
