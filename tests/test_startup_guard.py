"""A guard, not a timer (issue 13): what ``import sct_sdk``, ``sct --help`` and ``sct solve`` load.

Each check runs in a fresh child process and reads its ``sys.modules``: none of the heavy
libraries (torch, transformers, trl, litellm, datasets, tarski's parser and ANTLR) may load,
and of the plugins only their light entry-point modules (``sct_x``, ``sct_x.plugin``) may,
plus what the command itself uses.  Timings live in ``benchmarks/startup.py``.
"""

from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

HEAVY = ("torch", "transformers", "trl", "litellm", "datasets", "tarski.io", "antlr4", "numpy", "rich", "openai",
         "pybullet", "httpx", "aiohttp")

PROBE = """
import json, sys
{body}
print("\\nSYS.MODULES=" + json.dumps(sorted(sys.modules)))
"""

RUN_CLI = """
sys.argv = ["sct", *{argv!r}]
from sct_cli.main import main
try:
    main()
except SystemExit as exc:
    assert exc.code in (0, None), exc.code
"""


def loaded_after(body: str, env: dict[str, str] | None = None) -> set[str]:
    """The modules a child Python process has loaded after running ``body``."""
    done = subprocess.run([sys.executable, "-c", PROBE.format(body=textwrap.dedent(body))], capture_output=True,
                          text=True, timeout=120, env={**os.environ, **(env or {})})
    assert done.returncode == 0, done.stderr[-2000:]
    return set(json.loads(done.stdout.rsplit("SYS.MODULES=", 1)[1]))


def heavy(modules: set[str]) -> list[str]:
    return sorted(m for m in modules if any(m == h or m.startswith(h + ".") for h in HEAVY))


def plugin_internals(modules: set[str], allowed: tuple[str, ...] = ()) -> list[str]:
    """Plugin modules other than a package and its entry-point module ``.plugin``."""
    out = []
    for m in modules:
        package, _, sub = m.partition(".")
        if package.startswith("sct_") and package not in ("sct_sdk", "sct_cli") and sub and sub != "plugin":
            if package not in allowed:
                out.append(m)
    return sorted(out)


@pytest.fixture(scope="module")
def blocks20(tmp_path_factory) -> tuple[Path, Path]:
    from sct_suites import random_blocks

    return random_blocks.write_problem(tmp_path_factory.mktemp("bw"), 20, 0)


def test_import_sct_sdk_loads_no_heavy_library_and_no_plugin():
    modules = loaded_after("import sct_sdk")
    assert heavy(modules) == []
    assert sorted(m for m in modules if m.startswith("sct_") and not m.startswith("sct_sdk")) == []
    assert "importlib.metadata" not in modules  # entry points are read without it (sct_sdk.plugins)


def test_sct_help_loads_only_the_entry_point_modules():
    modules = loaded_after(RUN_CLI.format(argv=["--help"]))
    assert heavy(modules) == []
    assert plugin_internals(modules) == []  # plugin commands are lazy (sct_sdk.lazycli), their modules not loaded
    assert "importlib.metadata" not in modules


def test_sct_solve_loads_the_parser_and_the_planner_only(blocks20, tmp_path):
    domain, problem = blocks20
    env = {"SCT_CACHE_DIR": str(tmp_path / "cache")}
    first = loaded_after(RUN_CLI.format(argv=["solve", str(domain), str(problem)]), env)
    assert "tarski.io" in first  # a new domain: tarski checks it once ...
    modules = loaded_after(RUN_CLI.format(argv=["solve", str(domain), str(problem)]), env)
    assert heavy(modules) == []  # ... and not again: its verdict is on disk
    assert not any(m == "tarski" or m.startswith("tarski.") for m in modules)
    assert plugin_internals(modules, allowed=("sct_pddl", "sct_search")) == []


def test_sct_validate_loads_no_heavy_library(blocks20, tmp_path):
    domain, problem = blocks20
    plan = tmp_path / "plan.txt"
    done = subprocess.run([sys.executable, "-m", "sct_cli", "solve", str(domain), str(problem)], capture_output=True,
                          text=True, env={**os.environ, "SCT_CACHE_DIR": str(tmp_path / "cache")})
    plan.write_text(done.stdout)
    modules = loaded_after(RUN_CLI.format(argv=["validate", str(domain), str(problem), str(plan)]),
                           {"SCT_CACHE_DIR": str(tmp_path / "cache")})
    assert heavy(modules) == []
    assert plugin_internals(modules, allowed=("sct_pddl", "sct_validator")) == []


def test_registering_every_component_loads_no_heavy_library():
    """Components are registered as light objects: heavy code loads when one is used."""
    modules = loaded_after("""
        from sct_sdk import Sct
        sct = Sct()
        for kind in ("planners", "validators", "domain_sources", "suites", "problem_samplers", "cot_writers",
                     "reward_functions", "perception_backends", "robot_backends", "tools", "recipes", "trainers"):
            assert len(getattr(sct, kind)), kind
    """)
    assert heavy(modules) == []
    assert not any(m == "tarski" or m.startswith("tarski.") for m in modules)


def test_lazy_commands_show_the_first_paragraph_of_the_real_commands_help():
    import click

    from sct_cli.main import cli
    from sct_sdk.lazycli import load_target

    lazy = [c for c in (cli.get_command(None, n) for n in cli.list_commands(None)) if hasattr(c, "target")]
    assert {c.name for c in lazy} >= {"data", "eval", "serve", "domain", "models", "robot", "run", "suite", "mcp",
                                      "train", "recipe"}
    for command in lazy:
        real = load_target(command.target)
        assert isinstance(real, click.Command) and real.name == command.name
        assert command.help == inspect.cleandoc(real.help or "").split("\n\n")[0], command.name


def test_a_lazy_group_runs_its_subcommands():
    from click.testing import CliRunner

    from sct_cli.main import cli

    result = CliRunner().invoke(cli, ["suite", "--help"])
    assert result.exit_code == 0 and "Evaluation suites" in result.output
    assert CliRunner().invoke(cli, ["recipe", "list", "--help"]).exit_code == 0
