"""docs/hooks.md documents every hook with its exact signature, and every example in it works.

The page has one ``### sct_<hook>`` section per hook in ``sct_sdk/hookspecs.py``, holding the
hook's signature as inline code, the words **firstresult** / **historic** where they apply, and
a ``python`` block that is a complete plugin. Each block is executed, registered on a fresh
plugin manager (``check_pending`` included) and called as sct would call it.
"""

from __future__ import annotations

import dataclasses
import inspect
import io
import json
import re
import sys
import types
from pathlib import Path

import click
import pluggy
import pytest
from click.testing import CliRunner

from sct_sdk import Atom, Condition, Domain, Plan, Problem, Sct, Task, create_plugin_manager, default_sct, hookimpl, hookspecs
from sct_sdk.recipes import Stage
from sct_sdk.components import DomainSource, LanguageModel, PerceptionBackend, ProblemSampler, RobotBackend
from sct_sdk.errors import PluginError, SctError, UnknownComponentError
from sct_sdk.validators import FailureKind

DOC = Path(__file__).resolve().parents[1] / "docs" / "hooks.md"
HEADING = re.compile(r"^(#{1,3}) (.+?)\s*$", re.M)
FENCE = re.compile(r"^(?P<fence>`{3,})python\n(?P<code>.*?)^(?P=fence)\s*$", re.M | re.S)
SIGNATURE = re.compile(r"`(sct_\w+\(.*?\) -> .+?)`")

HOOKS = sorted(name for name in dir(hookspecs) if name.startswith("sct_"))
PLAN_4_2 = Plan.of(s.split() for s in
                   ["unstack c b", "stack c d", "pick-up b", "stack b c", "pick-up a", "stack a b"])


def hook_sections() -> dict[str, str]:
    """``### sct_...`` heading -> the text up to the next heading of level 1 to 3."""
    text = DOC.read_text()
    heads = list(HEADING.finditer(text))
    sections = {}
    for head, nxt in zip(heads, heads[1:] + [None]):
        if head.group(1) == "###" and head.group(2).startswith("sct_"):
            sections[head.group(2)] = text[head.end(): nxt.start() if nxt else len(text)]
    return sections


SECTIONS = hook_sections()


def spec_signature(hook: str) -> str:
    """The hookspec's signature as the docs spell it: annotations without their string quotes."""
    return hook + str(inspect.signature(getattr(hookspecs, hook))).replace('"', "").replace("'", "")


def spec_opts(hook: str) -> dict:
    return create_plugin_manager(load_entrypoints=False).hook.__dict__[hook].spec.opts


def load_example(hook: str) -> object:
    """Execute the section's example; the plugin is its ``plugin`` variable, else the module."""
    blocks = [m["code"] for m in FENCE.finditer(SECTIONS[hook])]
    assert len(blocks) == 1, f"docs/hooks.md: section {hook} needs exactly one python example"
    module = types.ModuleType(f"hooks_md_{hook}")
    sys.modules[module.__name__] = module  # as an imported module is (dataclasses look it up)
    exec(compile(blocks[0], f"docs/hooks.md ({hook})", "exec", dont_inherit=True), module.__dict__)
    return getattr(module, "plugin", module)


# --- the reference matches the hookspecs --------------------------------------------------


def test_every_hook_is_documented_and_every_documented_hook_exists():
    undocumented = sorted(set(HOOKS) - set(SECTIONS))
    stale = sorted(set(SECTIONS) - set(HOOKS))
    assert not undocumented, f"hooks missing from docs/hooks.md: {undocumented}"
    assert not stale, f"docs/hooks.md documents hooks that no longer exist: {stale}"


@pytest.mark.parametrize("hook", HOOKS)
def test_documented_signature_is_the_hookspec_signature(hook):
    documented = SIGNATURE.findall(SECTIONS.get(hook, ""))
    assert documented, f"docs/hooks.md: section {hook} shows no signature"
    assert documented[0] == spec_signature(hook)


@pytest.mark.parametrize("hook", HOOKS)
def test_firstresult_and_historic_are_stated_where_they_apply(hook):
    opts, section = spec_opts(hook), SECTIONS.get(hook, "")
    for option in ("firstresult", "historic"):
        assert (f"**{option}**" in section) == bool(opts[option]), f"{hook}: {option} is {opts[option]}"


@pytest.mark.parametrize("hook", HOOKS)
def test_example_registers_and_implements_its_hook(hook):
    plugin = load_example(hook)
    pm = create_plugin_manager(load_entrypoints=False, plugins=[plugin])  # runs check_pending()
    assert hook in {caller.name for caller in pm.get_hookcallers(plugin)}


def test_python_blocks_outside_hook_sections_run():
    text = DOC.read_text()
    inside = {m["code"] for section in SECTIONS.values() for m in FENCE.finditer(section)}
    others = [m["code"] for m in FENCE.finditer(text) if m["code"] not in inside]
    assert others, "the per-instance plugin manager example is missing"
    for code in others:
        exec(compile(code, "docs/hooks.md", "exec"), {"__name__": "hooks_md"})


# --- each example does what its section says ----------------------------------------------


def with_installed(plugin: object, **env: str) -> Sct:
    """An Sct with the installed plugins (no SCT_* variables from the caller) and ``plugin``."""
    return Sct(create_plugin_manager(plugins=[plugin], env=env))


def before_pddl(plugin: object) -> Sct:
    """An Sct where ``plugin`` is registered before the PDDL reader: it runs first only because that reader is trylast."""
    import sct_pddl.plugin
    import sct_validator.plugin

    return Sct(create_plugin_manager(load_entrypoints=False, plugins=[plugin, sct_pddl.plugin, sct_validator.plugin]))


def alone(plugin: object) -> Sct:
    return Sct(create_plugin_manager(load_entrypoints=False, plugins=[plugin]))


def blocks_task(sct: Sct, ctx: types.SimpleNamespace) -> Task:
    return sct.load_task(ctx.domain, ctx.problem)


def exercise_startup(plugin, ctx):
    with_installed(plugin)  # pddl is there: no error
    with pytest.raises(PluginError, match="needs the 'pddl' plugin"):
        with_installed(plugin, SCT_DISABLE_PLUGINS="pddl")
    pm = create_plugin_manager(load_entrypoints=False)
    Sct(pm)
    with pytest.raises(PluginError):  # historic: registered late, called at once
        pm.register(plugin)


def exercise_domain_sources(plugin, ctx):
    sct = with_installed(plugin)
    source = sct.domain_sources.get("light-switch")
    assert isinstance(source, DomainSource)
    domain = source.load_domain()
    reread = sct.parse_domain(sct.write_domain(domain))
    assert reread.actions["turn-on"].precondition.negative == (Atom("on", ("?s",)),)
    assert reread.actions["turn-on"].add == (Atom("on", ("?s",)),)


def exercise_problem_samplers(plugin, ctx):
    sampler = alone(plugin).problem_samplers.get("switches")
    assert isinstance(sampler, ProblemSampler)
    problems = list(sampler.sample(Domain("light-switch"), 4, seed=7))
    assert len({p.name for p in problems}) == 4
    assert problems == list(sampler.sample(Domain("light-switch"), 4, seed=7))
    assert problems != list(sampler.sample(Domain("light-switch"), 4, seed=8))
    for problem in problems:
        assert problem.goal.positive and {a.args[0] for a in problem.goal.positive} <= set(problem.objects)


def exercise_suites(plugin, ctx):
    sct = with_installed(plugin)
    suite = sct.suites.get("lamps")
    assert sct.problem_samplers.get("lamps") is suite and "bw-classic" in sct.suites
    tasks = list(suite.tasks(40, seed=3))
    assert [t.id for t in tasks] == [f"lamps-{i:04d}" for i in range(40)] and tasks == list(suite.tasks(40, seed=3))
    assert {t.bucket for t in tasks} == {"0-10", "10-20", "20-30", "30+"}
    domain = sct.domain_sources.get("lamps").load_domain()
    for t in suite.with_options(max_length=6).tasks(6, seed=3):  # certified: valid, and as short as A* finds
        assert sct.validate(Task(domain, t.task.problem), t.task.plan).success
        assert len(sct.solve(Task(domain, t.task.problem), "astar", optimal=True).plan) == t.length


def exercise_planners(plugin, ctx):
    sct = alone(plugin)
    result = sct.solve(Task(Domain("blocks"), Problem("blocks-4-2", "blocks")), planner="reference")
    assert result.solved and [str(s) for s in result.plan] == ["(unstack c b)", "(stack c d)"]
    result = sct.solve(Task(Domain("blocks"), Problem("other", "blocks")), planner="reference")
    assert not result.solved and result.message == "no plan known for other"


def exercise_validators(plugin, ctx):
    sct = with_installed(plugin)
    task = blocks_task(sct, ctx)
    fields = ("valid", "goal_reached", "steps", "executed", "missing_goals", "progress_score", "goal_fraction", "cost")
    for plan in (PLAN_4_2, Plan(PLAN_4_2.steps[:3]), Plan.of([("pick-up", "b")]), Plan.of([("fly", "a")])):
        ours, builtin = sct.validate(task, plan, validator="replay"), sct.validate(task, plan)
        assert [getattr(ours, f) for f in fields] == [getattr(builtin, f) for f in fields], plan
    failure = sct.validate(task, Plan.of([("pick-up", "b")]), validator="replay").first_failure
    assert (failure.index, failure.kind) == (0, FailureKind.PRECONDITION)
    assert sct.validate(task, Plan.of([("fly", "a")]), validator="replay").first_failure.kind is FailureKind.UNKNOWN_ACTION


def exercise_cot_writers(plugin, ctx):
    sct = with_installed(plugin)
    text = sct.cot_writers.get("step-list").write(blocks_task(sct, ctx), Plan(PLAN_4_2.steps[:2]))
    assert text.splitlines() == [
        "Goal: (on a b) (on b c) (on c d)",
        "Step 1: (unstack c b) achieves (holding c) (clear b)",
        "Step 2: (stack c d) achieves (clear c) (handempty) (on c d)",
    ]


def exercise_reward_functions(plugin, ctx):
    reward = alone(plugin).reward_functions.get("final_tag_reward")
    completions = ["<FINAL>[[pick-up, a]]</FINAL>", "no answer", [{"role": "assistant", "content": "<FINAL>[]</FINAL>"}]]
    assert reward(prompts=["p"] * 3, completions=completions) == [1.0, 0.0, 1.0]


def exercise_models(plugin, ctx):
    model = alone(plugin).models.get("ollama/qwen3:4b")
    assert isinstance(model, LanguageModel)


def exercise_resolve_model(plugin, ctx):
    sct = alone(plugin)
    model = sct.model("echo/test")
    assert isinstance(model, LanguageModel) and model.name == "echo/test"
    reply = model.chat([{"role": "user", "content": "pick up a"}])
    assert reply["choices"][0]["message"]["content"] == "pick up a"
    with pytest.raises(UnknownComponentError, match="no plugin resolves the model 'other/x'"):
        sct.model("other/x")


def exercise_perception_backends(plugin, ctx):
    sct = with_installed(plugin)
    backend, task = sct.perception_backends.get("facts-file"), blocks_task(sct, ctx)
    assert isinstance(backend, PerceptionBackend)
    (ctx.tmp_path / "scene.json").write_text('[["on", "c", "b"], ["clear", "c"], ["handempty"]]')
    assert backend.perceive(task, path=ctx.tmp_path / "scene.json") == {
        Atom("on", ("c", "b")), Atom("clear", ("c",)), Atom("handempty")}
    (ctx.tmp_path / "bad.json").write_text('[["on", "c", "z"]]')
    with pytest.raises(ValueError, match="objects not in the problem: z"):
        backend.perceive(task, path=ctx.tmp_path / "bad.json")


def exercise_robot_backends(plugin, ctx):
    robot, out = alone(plugin).robot_backends.get("dry-run"), io.StringIO()
    assert isinstance(robot, RobotBackend)
    report = robot.execute(None, Plan(PLAN_4_2.steps[:2]), out=out)
    assert (report.ok, report.completed, report.total) == (True, 2, 2)
    assert out.getvalue() == "[1/2] (unstack c b)\n[2/2] (stack c d)\n"


def exercise_tools(plugin, ctx):
    sct = with_installed(plugin)
    tool = sct.tools.get("list_planners")
    assert tool() == sct.planners.names() and "gbfs" in tool()
    assert json.loads(tool.call_json("{}")) == sct.planners.names()
    assert tool.openai_schema()["function"]["name"] == "list_planners"


def exercise_recipes(plugin, ctx):
    sct = with_installed(plugin)
    recipe = sct.recipes.get("SFT-LCCS")
    assert [s.label for s in recipe.stages] == ["sft", "rl-lccs"] and recipe.method == "direct"
    assert "SCT" in sct.recipes.names()  # beside the built-in ones
    from sct_run.config import load_run_config
    from sct_run.pipeline import Pipeline

    pipeline = Pipeline(sct, load_run_config(None, {"recipe": "SFT-LCCS"}), ctx.tmp_path / "run")
    assert pipeline.recipe is recipe


def exercise_trainers(plugin, ctx):
    sct = with_installed(plugin)
    trainer = sct.trainers.get("copy")
    assert sct.trainers.names() == ["copy", "dpo", "rl", "sft"] and trainer.objectives(sct) == ()
    model = ctx.tmp_path / "model"
    model.mkdir()
    (model / "config.json").write_text("{}")
    settings = trainer.settings_type(model=str(model), data="rows", output_dir=str(ctx.tmp_path / "out"), steps=3)
    events = []

    class Listen:
        @hookimpl
        def sct_on_event(self, event):
            events.append((event.kind, event.current, event.total))

    sct.pm.register(Listen())
    result = trainer.train(settings, sct, sct.progress("train:copy"))
    assert result.global_step == 3 and (Path(result.model) / "config.json").read_text() == "{}"
    assert events == [("start", None, None), ("advance", 1, 3), ("advance", 2, 3), ("advance", 3, 3)]
    assert [s.kind for s in sct.recipes.get("COPY").stages] == ["copy"]
    with pytest.raises(SctError, match=r"unknown stage kind 'ppo' \(allowed: copy, sft, rl, dpo\)"):
        Stage("ppo").trainer(sct)


def exercise_commands(plugin, ctx):
    cli = click.Group("sct")
    create_plugin_manager(load_entrypoints=False, plugins=[plugin]).hook.sct_register_commands(cli=cli)
    result = CliRunner().invoke(cli, ["planner-names"])
    assert result.exit_code == 0, result.output
    assert result.output.splitlines() == default_sct().planners.names()


def exercise_parse_domain(plugin, ctx):
    sct = before_pddl(plugin)
    pddl = ctx.domain.read_text()
    assert sct.parse_domain(f"Here is the domain:\n```pddl\n{pddl}\n```\nIt has four actions.") == sct.parse_domain(pddl)


def exercise_parse_problem(plugin, ctx):
    sct = before_pddl(plugin)
    domain = sct.parse_domain(ctx.domain.read_text())
    text = json.dumps({
        "objects": {o: "object" for o in "abcd"},
        "init": [["clear", "a"], ["clear", "c"], ["clear", "d"], ["ontable", "a"], ["ontable", "b"],
                 ["ontable", "d"], ["on", "c", "b"], ["handempty"]],
        "goal": [["on", "a", "b"], ["on", "b", "c"], ["on", "c", "d"]],
    })
    problem = sct.parse_problem(text, domain, "tower.json")
    assert problem.name == "tower" and problem.init == blocks_task(sct, ctx).problem.init
    assert sct.validate(Task(domain, problem), PLAN_4_2).success
    assert sct.parse_problem(ctx.problem.read_text(), domain, str(ctx.problem)).name == "blocks-4-2"


def exercise_write_domain(plugin, ctx):
    sct = with_installed(plugin)
    domain = sct.parse_domain(ctx.domain.read_text())
    text = sct.write_domain(domain)
    assert text.startswith("; written by sct 0.1.0\n(define")
    assert sct.parse_domain(text) == domain


def exercise_write_problem(plugin, ctx):
    sct = with_installed(plugin)
    task = blocks_task(sct, ctx)
    assert "(:goal" in sct.write_problem(task.problem, task.domain)
    broken = dataclasses.replace(task.problem, goal=Condition(positive=(Atom("on", ("a", "z")),)))
    with pytest.raises(SctError, match="goal names undeclared objects z"):
        sct.write_problem(broken, task.domain)


def exercise_parse_plan(plugin, ctx):
    sct = before_pddl(plugin)
    assert sct.parse_plan("1. unstack c b\n\nStep 2: (stack c d)\n3) Pick-Up B") == Plan(PLAN_4_2.steps[:3])
    assert sct.parse_plan("(unstack c b)\n") == Plan(PLAN_4_2.steps[:1])  # left to the built-in reader


def exercise_on_event(plugin, ctx):
    log = ctx.tmp_path / "events.jsonl"
    ctx.monkeypatch.setenv("MYPLUGIN_EVENT_LOG", str(log))
    alone(plugin).emit("report", "solve", "done", data={"solved": 3})
    assert json.loads(log.read_text()) == {
        "kind": "report", "stage": "solve", "message": "done", "current": None, "total": None, "data": {"solved": 3}}


EXERCISES = {
    "sct_startup": exercise_startup,
    "sct_register_domain_sources": exercise_domain_sources,
    "sct_register_problem_samplers": exercise_problem_samplers,
    "sct_register_suites": exercise_suites,
    "sct_register_planners": exercise_planners,
    "sct_register_validators": exercise_validators,
    "sct_register_cot_writers": exercise_cot_writers,
    "sct_register_reward_functions": exercise_reward_functions,
    "sct_register_models": exercise_models,
    "sct_resolve_model": exercise_resolve_model,
    "sct_register_perception_backends": exercise_perception_backends,
    "sct_register_robot_backends": exercise_robot_backends,
    "sct_register_tools": exercise_tools,
    "sct_register_recipes": exercise_recipes,
    "sct_register_trainers": exercise_trainers,
    "sct_register_commands": exercise_commands,
    "sct_parse_domain": exercise_parse_domain,
    "sct_parse_problem": exercise_parse_problem,
    "sct_write_domain": exercise_write_domain,
    "sct_write_problem": exercise_write_problem,
    "sct_parse_plan": exercise_parse_plan,
    "sct_on_event": exercise_on_event,
}


def test_every_hook_example_has_an_exercise():
    assert sorted(EXERCISES) == HOOKS


@pytest.mark.parametrize("hook", sorted(EXERCISES))
def test_example_does_what_the_docs_say(hook, tmp_path, monkeypatch, ipc_corpus):
    ctx = types.SimpleNamespace(tmp_path=tmp_path, monkeypatch=monkeypatch, domain=ipc_corpus / "blocks/domain.pddl",
                                problem=ipc_corpus / "blocks/probBLOCKS-4-2.pddl")
    EXERCISES[hook](load_example(hook), ctx)


def test_typo_in_an_example_would_fail():
    """The harness itself: a misspelt hook in an example is caught by check_pending."""
    module = types.ModuleType("typo")
    exec("from sct_sdk import hookimpl\n@hookimpl\ndef sct_register_planer(register): pass\n", module.__dict__)
    with pytest.raises(pluggy.PluginValidationError, match="sct_register_planer"):
        create_plugin_manager(load_entrypoints=False, plugins=[module])
