"""The shared package: one blendshape list for Python and TypeScript, and the import rules that keep
server, training and recognition apart (only the server imports ``server``; ``common`` imports none)."""

from __future__ import annotations

import ast
import json
from pathlib import Path

import pytest

from common.blendshapes import BLENDSHAPE_COUNT, BLENDSHAPE_INDEX, BLENDSHAPE_NAMES, NEUTRAL_INDEX

ROOT = Path(__file__).resolve().parents[1]


def test_python_blendshape_names_are_the_json_file():
    names = json.loads((ROOT / "common" / "blendshapes.json").read_text())
    assert BLENDSHAPE_NAMES == tuple(names)
    assert BLENDSHAPE_COUNT == len(set(names)) == 52
    assert names[NEUTRAL_INDEX] == "_neutral" and NEUTRAL_INDEX == 0
    assert all(BLENDSHAPE_INDEX[n] == i for i, n in enumerate(names))


def test_typescript_imports_the_same_json_file():
    # The list itself is compared in web/src/geometry/blendshapeNames.test.ts; here: it is not a copy.
    source = (ROOT / "web" / "src" / "geometry" / "blendshapes.ts").read_text()
    assert "from '../../../common/blendshapes.json'" in source


def _imported_packages(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(), str(path))
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.add(node.module.split(".")[0])
    return found


@pytest.mark.parametrize(("package", "forbidden"), [
    ("training", {"server"}),
    ("recognition", {"server", "training"}),
    ("common", {"server", "training", "recognition"}),
])
def test_packages_do_not_import_the_server(package, forbidden):
    wrong = [f"{path.relative_to(ROOT)} imports {', '.join(sorted(hit))}"
             for path in sorted((ROOT / package).rglob("*.py"))
             if (hit := _imported_packages(path) & forbidden)]
    assert not wrong, "; ".join(wrong)
