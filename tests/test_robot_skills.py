"""Skills, scenes and the rule perception of sct_robot: every step of a plan turns into waypoints
that leave the bodies where the plan's next state says (read back by the rule classifier), and a
plan a robot cannot do is refused before anything moves, naming the step and the reason."""

from __future__ import annotations

from dataclasses import replace
from importlib import resources
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_robot import (Scene, SkillError, initial_world, load_skill_map, plan_motions, rule_state,
                       RuleThresholds, PerceptionNoise)
from sct_robot.experiment import scene_task
from sct_sdk import Plan, default_sct
from sct_sdk.errors import SctError
from sct_sdk.model import Atom, Task

SCENES = Path(str(resources.files("sct_robot").joinpath("scenes")))
TABLETOP = Path(str(resources.files("sct_robot").joinpath("domains", "tabletop.pddl")))


@pytest.fixture(scope="module")
def sct():
    return default_sct()


def _plan(sct, task: Task, name: str) -> Plan:
    return sct.parse_plan((SCENES / name).read_text(), task)


def _follows(task: Task, scene: Scene, motions) -> list[tuple[int, list[str]]]:
    """(step, symmetric difference) for each step whose world the rule reads otherwise than predicted."""
    return [(m.index, sorted(map(str, rule_state(task, scene, m.world_after) ^ m.predicted)))
            for m in motions if rule_state(task, scene, m.world_after) != m.predicted]


@pytest.mark.parametrize("name, plan_file, steps", [("room", "room.plan", 13), ("lab", "lab.plan", 8)])
def test_the_experiment_scenes_plans_are_optimal_and_every_step_is_perceived_as_predicted(sct, name, plan_file, steps):
    task = scene_task(sct, name)
    scene = Scene.for_task(task)
    assert rule_state(task, scene, initial_world(task, scene)) == task.problem.init
    plan = _plan(sct, task, plan_file)
    assert len(plan) == steps
    assert sct.solve(task, "astar").plan is not None and len(sct.solve(task, "astar").plan) == steps
    motions = plan_motions(task, plan, scene)
    assert [m.index for m in motions] == list(range(1, steps + 1))
    assert _follows(task, scene, motions) == []
    final = motions[-1].world_after
    assert final.held is None and set(task.problem.goal.positive) <= rule_state(task, scene, final)


def test_room_waypoints_pick_from_above_and_carry_the_object(sct):
    task = scene_task(sct, "room")
    scene = Scene.for_task(task)
    world = initial_world(task, scene)
    motions = plan_motions(task, _plan(sct, task, "room.plan"), scene)
    opening, pick, put = motions[0], motions[1], motions[2]
    assert [p.kind for p in opening.waypoints].count("grip") == 1 and opening.waypoints[-2].kind == "release"
    drawer_shift = opening.world_after.poses["drawer"][0] - world.poses["drawer"][0]
    assert drawer_shift == pytest.approx(-0.12)
    kinds = [p.kind for p in pick.waypoints]
    assert kinds[-2:] == ["grip", "move"] and set(kinds[:-2]) == {"move"}
    x, y, z = world.poses["mouse"]
    grasp = pick.waypoints[-3].xyz
    assert grasp == pytest.approx((x, y, z))  # a 3.5 cm mouse is grasped at its middle
    approach = pick.waypoints[-4].xyz
    assert approach[:2] == pytest.approx((x, y)) and approach[2] == pytest.approx(grasp[2] + scene.motion.approach)
    assert pick.world_after.held == "mouse"
    assert put.waypoints[-2].kind == "release" and put.world_after.held is None
    assert rule_state(task, scene, put.world_after) >= {Atom("above", ("mouse", "drawer"))}


@pytest.mark.parametrize("suite", ["bw-small", "bw-align", "machine-parts-assembly", "prepare-experiment",
                                   "reorganize-room"])
def test_every_built_in_domain_has_skills_that_follow_its_certified_plans(sct, suite):
    chosen = sct.suites.get(suite).with_options(max_length=14)
    domain = sct.domain_sources.get(chosen.domain_files[0].removesuffix(".pddl")).load_domain()
    for drawn in chosen.tasks(6):
        task = Task(domain, drawn.task.problem)
        scene = Scene.for_task(task)
        assert rule_state(task, scene, initial_world(task, scene)) == task.problem.init, drawn.id
        assert _follows(task, scene, plan_motions(task, drawn.task.plan, scene)) == [], drawn.id


def test_tracked_predicates_are_set_by_their_skill_never_perceived(sct):
    task = scene_task(sct, "lab")
    scene = Scene.for_task(task)
    assert scene.skills.tracked == ("ready",)
    motions = plan_motions(task, _plan(sct, task, "lab.plan"), scene)
    set_up = motions[4]
    assert set_up.action == "(set-up thermometer bench robot)"
    assert {p.kind for p in set_up.waypoints} == {"move"}
    touch = set_up.waypoints[-2].xyz
    assert touch[2] == pytest.approx(set_up.world_after.poses["thermometer"][2] + 0.01)
    assert Atom("ready", ("thermometer",)) in set_up.world_after.tracked
    untracked = replace(set_up.world_after, tracked=frozenset())
    assert Atom("ready", ("thermometer",)) not in rule_state(task, scene, untracked)


def _blocks(sct):
    text = """(define (problem two) (:domain blocksworld) (:objects b1 b2 t1 r0)
      (:init (obj b1) (obj b2) (table t1) (robot r0) (hand_free r0) (on-table b2 t1) (above b1 b2) (top b1))
      (:goal (and (above b2 b1))))"""
    from sct_pddl import parse_problem

    domain = sct.domain_sources.get("blocksworld").load_domain()
    return Task(domain, parse_problem(text, domain, "two.pddl"))


def test_a_step_outside_the_workspace_is_refused_naming_the_step(sct, tmp_path):
    task = _blocks(sct)
    scene_file = tmp_path / "low.toml"
    scene_file.write_text("[workspace]\nlow = [-0.85, -0.85, 0.0]\nhigh = [0.85, 0.85, 0.15]\n")
    plan = sct.parse_plan("(unstack b1 b2 r0)\n(put-down b1 t1 r0)\n", task)
    with pytest.raises(SkillError) as caught:
        plan_motions(task, plan, Scene.for_task(task, scene_file))
    assert caught.value.step == 1 and caught.value.action == "(unstack b1 b2 r0)"
    assert "is outside the workspace [-0.85, -0.85, 0.0]..[0.85, 0.85, 0.15]" in str(caught.value)


def test_an_unreachable_target_and_an_invalid_step_are_refused_naming_the_step(sct):
    task = _blocks(sct)
    scene = Scene.for_task(task)
    plan = sct.parse_plan("(unstack b1 b2 r0)\n(put-down b1 t1 r0)\n(pick-up b2 t1 r0)\n", task)
    seen = []

    def reachable(xyz):
        seen.append(xyz)
        return len(seen) < 8

    with pytest.raises(SkillError, match=r"^step 2 \(put-down b1 t1 r0\): the target \(.*\) has no inverse-kinematics"):
        plan_motions(task, plan, scene, reachable=reachable)
    with pytest.raises(SkillError, match=r"^step 2 \(pick-up b2 t1 r0\): precondition of .* not satisfied: \(hand_free r0\)"):
        plan_motions(task, sct.parse_plan("(unstack b1 b2 r0)\n(pick-up b2 t1 r0)\n", task), scene)


def test_a_plan_from_a_wrong_belief_is_refused_where_the_world_disagrees(sct):
    truth = _blocks(sct)
    believed = Task(truth.domain, replace(truth.problem, init=frozenset(
        {a for a in truth.problem.init if a.predicate != "above"} | {Atom("on-table", ("b1", "t1")), Atom("top", ("b2",))})))
    scene = Scene.for_task(truth)
    plan = sct.parse_plan("(pick-up b2 t1 r0)\n(stack b2 b1 r0)\n", believed)
    with pytest.raises(SkillError, match=r"^step 1 \(pick-up b2 t1 r0\): 'b2' cannot be picked: 'b1' stands on it$"):
        plan_motions(believed, plan, scene, world=initial_world(truth, scene))


def test_rule_thresholds_decide_what_rests_on_what(sct):
    task = _blocks(sct)
    scene = Scene.for_task(task)
    world = initial_world(task, scene)
    x, y, z = world.poses["b2"]
    lifted = world.moved({"b2": (x, y, z + 0.015), "b1": (world.poses["b1"][0], y, world.poses["b1"][2] + 0.015)})
    assert Atom("on-table", ("b2", "t1")) not in rule_state(task, scene, lifted)
    assert Atom("on-table", ("b2", "t1")) in rule_state(task, scene, lifted, RuleThresholds(z=0.02))
    assert Atom("above", ("b1", "b2")) in rule_state(task, scene, lifted)
    with pytest.raises(SctError, match="threshold 'z': -1 is not a positive number"):
        RuleThresholds(z=-1)


def test_the_rule_backend_reads_the_initial_state_and_noise_is_repeatable(sct):
    task = _blocks(sct)
    backend = sct.perception_backends.get("rule")
    assert backend.perceive(task) == task.problem.init
    noise = PerceptionNoise(drop=0.5, add=0.5, swap=0.5, seed=1)
    noisy = backend.perceive(task, noise=noise, trial=3)
    assert noisy != task.problem.init and noisy == backend.perceive(task, noise=noise, trial=3)
    with pytest.raises(SctError, match="takes no option 'camera'"):
        backend.perceive(task, camera=1)


def test_scene_and_skill_map_errors_name_the_file_and_field(sct, tmp_path):
    task = _blocks(sct)
    bad = tmp_path / "bad.toml"
    bad.write_text('[bodies.t1]\nrole = "fixture"\nsize = [0.3, 0.3]\nxyz = [0.4, 0, 0.01]\n')
    with pytest.raises(SctError, match=r"bad.toml: bodies.t1.size: expected \[x, y, z\], got \[0.3, 0.3\]"):
        Scene.for_task(task, bad)
    bad.write_text('[bodies.t1]\nrole = "shelf"\n')
    with pytest.raises(SctError, match=r"bad.toml: bodies.t1.role: 'shelf' is not allowed"):
        Scene.for_task(task, bad)
    skills = tmp_path / "skills.toml"
    skills.write_text('[actions]\npick-up = { skill = "pick", object = "?b" }\n')
    with pytest.raises(SctError, match=r"skills.toml: no skill for the action 'put-down' of the domain 'blocksworld'"):
        load_skill_map(task.domain, skills)
    skills.write_text('[actions]\npick-up = { skill = "grab", object = "?b" }\n')
    with pytest.raises(SctError, match=r"actions.pick-up.skill: 'grab' is not a skill \(skills: pick, place"):
        load_skill_map(task.domain, skills)
    lamps = replace(task.domain, name="lamps")
    with pytest.raises(SctError, match="no skill map for the domain 'lamps'"):
        load_skill_map(lamps)


def test_sct_robot_perceive_prints_the_state_and_says_how_it_differs(tmp_path):
    runner = CliRunner()
    room = [str(TABLETOP), str(SCENES / "room.pddl")]
    result = runner.invoke(cli, ["robot", "perceive", *room])
    assert result.exit_code == 0, result.output
    assert "(beside red_box green_box)" in result.stdout.splitlines()
    assert "0 missing, 0 extra" in result.stderr
    result = runner.invoke(cli, ["robot", "perceive", *room, "--noise", "drop=0.3,seed=2"])
    assert result.exit_code == 0 and " missing (" in result.stderr
    result = runner.invoke(cli, ["robot", "perceive", *room, "--noise", "drop=2"])
    assert result.exit_code == 2 and "perception noise 'drop': 2.0 is not a rate in [0, 1]" in result.output
    result = runner.invoke(cli, ["robot", "experiment", "--perception", "noise:x", "--out", str(tmp_path)])
    assert result.exit_code == 2 and "perception 'noise:x': write rule, noise:P" in result.output
