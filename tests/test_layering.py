"""The house rules of docs/architecture.md: across plugins, only public APIs, only downward.

A plugin may import ``sct_sdk`` and the top-level package (what its ``__init__`` exports) of a
plugin on a lower floor; a submodule of another plugin (``sct_data.mix``) is private to it.
The floors are read from the table in docs/architecture.md, so the page and the code agree.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path
from typing import Iterator

import pytest

ROOT = Path(__file__).resolve().parents[1]
PLUGINS = sorted(p.name for p in (ROOT / "plugins").iterdir() if p.is_dir() and p.name.startswith("sct_"))
FLOOR_ROW = re.compile(r"^\| (\d) \| (sct_\w+(?:, sct_\w+)*) \|$", re.M)


def floors() -> dict[str, int]:
    """Plugin -> floor, from the table in docs/architecture.md."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    return {name: int(floor) for floor, names in FLOOR_ROW.findall(text) for name in names.split(", ")}


def absolute_imports(source: str, filename: str) -> Iterator[tuple[int, str]]:
    """(line, module) of every absolute import in ``source``."""
    for node in ast.walk(ast.parse(source, filename)):
        if isinstance(node, ast.Import):
            yield from ((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module


def plugin_imports(folder: Path) -> Iterator[tuple[str, str, str]]:
    """(``file:line``, imported plugin, rest of the module path) for each import of a plugin under ``folder``."""
    for path in sorted(folder.rglob("*.py")):
        for line, module in absolute_imports(path.read_text(encoding="utf-8"), str(path)):
            top, _, rest = module.partition(".")
            if top in PLUGINS:
                yield f"{path.relative_to(ROOT)}:{line}", top, rest


def imported_plugins(package: str) -> dict[str, str]:
    """Other plugins ``package`` imports -> the first place it does."""
    found: dict[str, str] = {}
    for where, top, _ in plugin_imports(ROOT / "plugins" / package):
        if top != package:
            found.setdefault(top, where)
    return found


def cross_plugin_private_imports(package: str, source: str, filename: str) -> list[str]:
    """``file:line: module`` for each import in ``source`` of a submodule of a plugin other than ``package``."""
    return [f"{filename}:{line}: {module}" for line, module in absolute_imports(source, filename)
            if module.partition(".")[0] in PLUGINS and module.partition(".")[0] != package and "." in module]


def test_the_rule_catches_a_private_import():
    source = "import sct_sdk.files\nfrom sct_data import build_dataset\nfrom sct_data.mix import Mix\nimport sct_pddl.writer\n"
    assert cross_plugin_private_imports("sct_run", source, "x.py") == ["x.py:3: sct_data.mix", "x.py:4: sct_pddl.writer"]
    assert cross_plugin_private_imports("sct_data", "from sct_data.mix import Mix\nfrom .mix import Mix\n", "y.py") == []


@pytest.mark.parametrize("package", PLUGINS)
def test_no_plugin_imports_another_plugins_private_module(package):
    found = []
    for path in sorted((ROOT / "plugins" / package).rglob("*.py")):
        found += cross_plugin_private_imports(package, path.read_text(encoding="utf-8"), str(path.relative_to(ROOT)))
    assert not found, "imports of another plugin's private module (import its top-level package):\n" + "\n".join(found)


def test_the_cli_imports_no_plugin_module():
    """``cli/`` reaches plugins only through the hooks (``sct_register_commands``) and ``sct_sdk``."""
    found = [f"{where}: {top}" for where, top, _ in plugin_imports(ROOT / "cli")]
    assert not found, "\n".join(found)


def test_every_plugin_has_a_floor_in_the_architecture_page():
    assert sorted(floors()) == PLUGINS


@pytest.mark.parametrize("package", PLUGINS)
def test_a_plugin_imports_only_plugins_on_lower_floors(package):
    floor = floors()[package]
    upward = [f"{where}: {other} (floor {floors()[other]})" for other, where in imported_plugins(package).items()
              if floors()[other] >= floor]
    assert not upward, f"{package} (floor {floor}) imports plugins on its floor or above:\n" + "\n".join(upward)
