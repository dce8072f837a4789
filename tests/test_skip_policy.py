"""The skip policy (tests/skip_policy.py): an inner pytest session with skipping tests must fail
under MIMIC_NO_SKIPS=1 or CI=true, naming each skipped test and why, and pass (saying why) without."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.skip_policy import skips_fail

ROOT = Path(__file__).resolve().parents[1]

SKIPPING = '''
import pytest

def test_runs():
    assert True

def test_needs_a_model():
    pytest.skip("model.bin is absent: run setup")

@pytest.mark.skipif(True, reason="widget 9.9 not installed")
def test_marked():
    pass

@pytest.mark.xfail(reason="known bug", strict=False)
def test_expected_failure():
    assert False
'''
MODULE_SKIP = 'import pytest\npytest.importorskip("mimic_no_such_module")\n\ndef test_never():\n    pass\n'
PASSING = "def test_runs():\n    assert True\n"


def _inner(tmp_path: Path, files: dict[str, str], **env: str) -> subprocess.CompletedProcess:
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    clean = {k: v for k, v in os.environ.items() if k != "CI" and not k.startswith("MIMIC_")}
    clean["PYTHONPATH"] = str(ROOT)
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "tests.skip_policy", "-p", "no:cacheprovider", str(tmp_path)],
        cwd=tmp_path, env={**clean, **env}, capture_output=True, text=True, timeout=120,
    )


@pytest.mark.parametrize("env", [{"MIMIC_NO_SKIPS": "1"}, {"CI": "true"}])
def test_a_skip_fails_the_run_and_says_why(tmp_path, env):
    r = _inner(tmp_path, {"test_a.py": SKIPPING, "test_b.py": MODULE_SKIP}, **env)
    out = r.stdout + r.stderr
    assert r.returncode == pytest.ExitCode.TESTS_FAILED, out
    assert "3 skipped: a skip fails this run" in out
    for why in ("model.bin is absent: run setup", "widget 9.9 not installed", "mimic_no_such_module"):
        assert why in out
    assert "test_a.py::test_needs_a_model" in out and "test_a.py::test_marked" in out
    assert "test_expected_failure" not in out.split("a skip fails this run")[1]  # xfail is no skip


def test_without_the_variable_a_skip_passes_and_still_says_why(tmp_path):
    r = _inner(tmp_path, {"test_a.py": SKIPPING})
    out = r.stdout + r.stderr
    assert r.returncode == pytest.ExitCode.OK, out
    assert "2 skipped (under npm test" in out and "model.bin is absent: run setup" in out


def test_a_run_without_skips_still_passes_under_the_variable(tmp_path):
    r = _inner(tmp_path, {"test_a.py": PASSING}, MIMIC_NO_SKIPS="1")
    assert r.returncode == pytest.ExitCode.OK, r.stdout + r.stderr
    assert "skipped" not in r.stdout


def test_a_failing_run_keeps_its_failure(tmp_path):
    r = _inner(tmp_path, {"test_a.py": SKIPPING + "\ndef test_fails():\n    assert False\n"}, MIMIC_NO_SKIPS="1")
    assert r.returncode == pytest.ExitCode.TESTS_FAILED and "1 failed" in r.stdout


@pytest.mark.parametrize(
    ("env", "expected"),
    [({}, False), ({"MIMIC_NO_SKIPS": "1"}, True), ({"MIMIC_NO_SKIPS": "0"}, False), ({"MIMIC_NO_SKIPS": ""}, False),
     ({"CI": "true"}, True), ({"CI": "TRUE"}, True), ({"CI": "1"}, True), ({"CI": "false"}, False)],
)
def test_which_environments_make_skips_fail(env, expected):
    assert skips_fail(env) is expected


def test_this_suite_runs_under_the_policy(pytestconfig):
    # tests/conftest.py must load it, or npm test's pytest would pass with skips.
    assert pytestconfig.pluginmanager.has_plugin("mimic-skip-policy")
