"""Plugin loading: entry points, allow/block lists, tracing, hook-name checks, per-instance isolation,
and the registries that hold what plugins register."""

from __future__ import annotations

from pathlib import Path

import pluggy
import pytest

import sct_sdk
from sct_sdk import Plan, SearchResult, Sct, SolveStatus, Task, create_plugin_manager, hookimpl
from sct_sdk.errors import PluginError, UnknownComponentError
from sct_sdk.plugins import plugin_records
from sct_sdk.registry import Registry

BUILT_IN = {"pddl", "search", "validator", "fast-downward", "robot", "pybullet", "ur"}


def names(pm: pluggy.PluginManager) -> set[str]:
    return {r.name for r in plugin_records(pm)}


class FixedPlanner:
    """A planner that always answers with the same plan."""

    supports_optimal = False

    def __init__(self, name: str, plan: Plan = Plan()):
        self.name, self.plan = name, plan

    def solve(self, task: Task, options) -> SearchResult:
        return SearchResult(SolveStatus.SOLVED, self.name, plan=self.plan, plans=(self.plan,))


class PlannerPlugin:
    """A throwaway plugin object registering one planner."""

    def __init__(self, planner_name: str):
        self.planner_name = planner_name

    @hookimpl
    def sct_register_planners(self, register):
        register(FixedPlanner(self.planner_name))


# --- entry points and the environment -------------------------------------------------------


def test_built_in_plugins_load_through_entry_points_of_distribution_sct():
    records = {r.name: r for r in plugin_records(create_plugin_manager(env={}))}
    assert BUILT_IN <= set(records)
    for name in BUILT_IN:
        assert (records[name].distribution, records[name].version) == ("sct", sct_sdk.__version__), name
    assert {"sct_parse_domain", "sct_parse_problem", "sct_parse_plan", "sct_write_domain"} <= set(
        records["pddl"].hooks)
    assert "sct_register_planners" in records["search"].hooks
    assert "sct_register_planners" in records["fast-downward"].hooks
    assert "sct_register_validators" in records["validator"].hooks


def test_allow_list_loads_only_the_named_plugins():
    assert names(create_plugin_manager(env={"SCT_LOAD_PLUGINS": "pddl, search"})) == {"pddl", "search"}


def test_block_list_removes_plugins_and_wins_over_the_allow_list():
    everything = names(create_plugin_manager(env={}))
    assert names(create_plugin_manager(env={"SCT_DISABLE_PLUGINS": "fast-downward,search"})) == (
        everything - {"fast-downward", "search"})
    env = {"SCT_LOAD_PLUGINS": "pddl,search", "SCT_DISABLE_PLUGINS": "search"}
    assert names(create_plugin_manager(env=env)) == {"pddl"}


def test_empty_allow_list_means_no_filter():
    assert names(create_plugin_manager(env={"SCT_LOAD_PLUGINS": " "})) == names(create_plugin_manager(env={}))


def test_disabled_reader_gives_a_clear_error(ipc_corpus):
    sct = Sct(create_plugin_manager(env={"SCT_DISABLE_PLUGINS": "pddl"}))
    with pytest.raises(sct_sdk.SctError, match="no installed plugin parses PDDL domains"):
        sct.load_task(ipc_corpus / "blocks/domain.pddl", ipc_corpus / "blocks/probBLOCKS-4-2.pddl")


def write_distribution(site: Path, name: str, version: str, entry_points: str) -> None:
    """A minimal installed distribution (``dist-info`` only) that importlib.metadata finds."""
    info = site / f"{name.replace('-', '_')}-{version}.dist-info"
    info.mkdir(parents=True)
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}\nVersion: {version}\n")
    (info / "entry_points.txt").write_text(f"[sct]\n{entry_points}\n")


def test_third_party_distribution_is_found_with_its_version(tmp_path, monkeypatch):
    (tmp_path / "sct_tiny.py").write_text(
        "from sct_sdk import hookimpl\n\n@hookimpl\ndef sct_on_event(event):\n    pass\n")
    write_distribution(tmp_path, "sct-tiny", "2.5.1", "tiny = sct_tiny")
    monkeypatch.syspath_prepend(str(tmp_path))
    records = {r.name: r for r in plugin_records(create_plugin_manager(env={"SCT_LOAD_PLUGINS": "tiny,pddl"}))}
    assert set(records) == {"tiny", "pddl"}
    assert records["tiny"].to_dict() == {
        "name": "tiny", "version": "2.5.1", "distribution": "sct-tiny", "hooks": ["sct_on_event"]}


def test_plugin_that_fails_to_import_is_named_in_the_error(tmp_path, monkeypatch):
    write_distribution(tmp_path, "sct-broken", "0.1", "broken = sct_broken_missing.plugin")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(PluginError, match=r"plugin 'broken' \(sct_broken_missing.plugin\) failed to load: "
                                          r"No module named 'sct_broken_missing'"):
        create_plugin_manager(env={})
    assert "broken" not in names(create_plugin_manager(env={"SCT_DISABLE_PLUGINS": "broken"}))


# --- tracing and hook-name checks --------------------------------------------------------------


def test_trace_writes_every_hook_call_to_stderr(capsys):
    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[PlannerPlugin("p")],
                                    env={"SCT_TRACE_PLUGINS": "1"}))
    assert sct.planners.names() == ["p"]
    err = capsys.readouterr().err
    assert "sct_startup [hook]" in err
    assert "sct_register_planners [hook]" in err
    assert "finish sct_register_planners --> [] [hook]" in err


@pytest.mark.parametrize("value", ["", "0"])
def test_trace_is_off_by_default_and_for_zero(capsys, value):
    Sct(create_plugin_manager(load_entrypoints=False, plugins=[PlannerPlugin("p")],
                              env={"SCT_TRACE_PLUGINS": value})).planners.names()
    assert capsys.readouterr().err == ""


def test_misspelt_hook_name_is_an_error():
    class Typo:
        @hookimpl
        def sct_register_planer(self, register):
            register(FixedPlanner("never"))

    with pytest.raises(pluggy.PluginValidationError, match="unknown hook 'sct_register_planer'"):
        create_plugin_manager(load_entrypoints=False, plugins=[Typo()])


def test_unmarked_function_with_a_hook_like_name_is_ignored():
    class Helper:
        def sct_register_planer(self, register):  # no @hookimpl: not a hook implementation
            raise AssertionError("never called")

    pm = create_plugin_manager(load_entrypoints=False, plugins=[Helper()])
    assert plugin_records(pm)[0].hooks == []


def test_wrong_argument_name_is_an_error():
    class WrongArgs:
        @hookimpl
        def sct_register_planners(self, registry):
            pass

    with pytest.raises(pluggy.PluginValidationError, match="registry"):
        create_plugin_manager(load_entrypoints=False, plugins=[WrongArgs()])


# --- per-instance plugin managers ------------------------------------------------------------


def test_plugin_registered_on_one_instance_is_invisible_to_another():
    plugin = PlannerPlugin("mine")
    first = Sct(create_plugin_manager(plugins=[plugin], env={}))
    second = Sct(create_plugin_manager(env={}))
    assert "mine" in first.planners
    assert "mine" not in second.planners
    assert first.planners.names() == sorted([*second.planners.names(), "mine"])


def test_unregistered_plugin_is_gone_from_new_registries_and_records():
    plugin = PlannerPlugin("temporary")
    pm = create_plugin_manager(load_entrypoints=False)
    pm.register(plugin, name="temporary-plugin")
    assert Sct(pm).planners.names() == ["temporary"]
    assert [r.name for r in plugin_records(pm)] == ["temporary-plugin"]
    pm.unregister(plugin)
    assert Sct(pm).planners.names() == []
    assert plugin_records(pm) == []


def test_startup_is_historic_for_plugins_registered_late():
    seen = []

    class Watcher:
        @hookimpl
        def sct_startup(self, sct):
            seen.append(sct)

    pm = create_plugin_manager(load_entrypoints=False)
    sct = Sct(pm)
    pm.register(Watcher())
    assert seen == [sct]


# --- registries --------------------------------------------------------------------------------


def test_two_plugins_registering_one_name_is_an_error_naming_the_kind():
    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[PlannerPlugin("twin"), PlannerPlugin("twin")]))
    with pytest.raises(PluginError, match="two plugins register a planner named 'twin'"):
        sct.planners


def test_component_without_a_name_is_an_error():
    registry: Registry = Registry("CoT writer")
    with pytest.raises(PluginError, match="a CoT writer was registered without a name"):
        registry.add(object())


def test_unknown_component_error_lists_the_available_names():
    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[PlannerPlugin("b"), PlannerPlugin("a")]))
    with pytest.raises(UnknownComponentError) as info:
        sct.solve(Task(sct_sdk.Domain("d"), sct_sdk.Problem("p", "d")), planner="nope")
    assert str(info.value) == "unknown planner 'nope' (available: a, b)"
    with pytest.raises(UnknownComponentError, match=r"unknown validator 'sct' \(available: none installed\)"):
        sct.validators.get("sct")


def test_registry_lookup_iteration_and_membership():
    registry: Registry = Registry("planner")
    one, two = FixedPlanner("one"), FixedPlanner("two")
    registry.add(two)
    registry.add(one)
    registry.add(one, name="alias")
    assert registry.names() == ["alias", "one", "two"]
    assert registry.get("alias") is one
    assert "two" in registry and "three" not in registry
    assert len(registry) == 3 and list(registry) == [two, one, one]


def test_reward_functions_register_under_their_function_name():
    def plan_found(prompts, completions, **kwargs):
        return [1.0 for _ in completions]

    class Rewards:
        @hookimpl
        def sct_register_reward_functions(self, register):
            register(plan_found)
            register(plan_found, "renamed")

    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[Rewards()]))
    assert sct.reward_functions.names() == ["plan_found", "renamed"]
    assert sct.reward_functions.get("renamed")(prompts=["p"], completions=["c"]) == [1.0]
