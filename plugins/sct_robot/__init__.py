"""Robots: skills, scenes and perception for the paper's robot experiment.

A scene (``Scene.for_task``: a TOML file plus the task's initial atoms, laid out in a ``World``)
gives every body its geometry; a skill map turns each action into a skill (``plan_motions``:
Cartesian waypoints and gripper commands, the whole plan checked before anything moves) and
each predicate into a geometric relation (``rule_state``, the ``rule`` perception backend).
The ``vlm`` backend reads the state from an image with a vision-language model;
``PerceptionNoise`` perturbs either.  Executors (PyBullet, the UR5e, a VLA policy) are robot
backends of other plugins, built on these."""

from __future__ import annotations

from typing import TYPE_CHECKING

from sct_sdk.lazy import lazy_exports

_EXPORTS = {
    "PerceptionNoise": "noise",
    "RulePerception": "rule",
    "RuleThresholds": "rule",
    "rule_state": "rule",
    "Body": "scene",
    "Scene": "scene",
    "SkillMap": "skillmap",
    "load_skill_map": "skillmap",
    "SkillError": "skills",
    "StepMotion": "skills",
    "Waypoint": "skills",
    "describe": "skills",
    "plan_motions": "skills",
    "format_xyz": "skills",
    "SCENE": "vlm",
    "PerceptionError": "vlm",
    "VlmPerception": "vlm",
    "image_url": "vlm",
    "perception_prompt": "vlm",
    "read_answer": "vlm",
    "known_facts": "vocabulary",
    "perceivable_predicates": "vocabulary",
    "vocabulary_error": "vocabulary",
    "World": "world",
    "initial_world": "world",
}

if TYPE_CHECKING:
    from .noise import PerceptionNoise
    from .rule import RulePerception, RuleThresholds, rule_state
    from .scene import Body, Scene
    from .skillmap import SkillMap, load_skill_map
    from .skills import SkillError, StepMotion, Waypoint, describe, format_xyz, plan_motions
    from .vlm import SCENE, PerceptionError, VlmPerception, image_url, perception_prompt, read_answer
    from .vocabulary import known_facts, perceivable_predicates, vocabulary_error
    from .world import World, initial_world

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = ["SCENE", "Body", "PerceptionError", "PerceptionNoise", "RulePerception", "RuleThresholds", "Scene",
           "SkillError", "SkillMap", "StepMotion", "VlmPerception", "Waypoint", "World", "describe", "format_xyz", "image_url",
           "initial_world", "known_facts", "load_skill_map", "perceivable_predicates", "perception_prompt",
           "plan_motions", "read_answer", "rule_state", "vocabulary_error"]
