"""Robots: perception of a scene's symbolic state (the ``vlm`` backend, noise) for the paper's
robot experiment.  The skills, the PyBullet / UR5e executors and the ``rule`` backend build on
the same vocabulary (``perceivable_predicates``, ``known_facts``)."""

from .noise import PerceptionNoise
from .vlm import SCENE, PerceptionError, VlmPerception, image_url, perception_prompt, read_answer
from .vocabulary import known_facts, perceivable_predicates, vocabulary_error

__all__ = ["SCENE", "PerceptionError", "PerceptionNoise", "VlmPerception", "image_url", "known_facts",
           "perceivable_predicates", "perception_prompt", "read_answer", "vocabulary_error"]
