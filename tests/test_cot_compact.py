"""The ``compact`` CoT writer: state, action, effect and goal distance per step, in integers."""

from __future__ import annotations

from sct_sdk import Sct
from sct_sdk.model import Task

PROBLEM = """(define (problem two) (:domain blocksworld)
  (:objects r0 t1 b2 b3)
  (:init (robot r0) (table t1) (obj b2) (obj b3) (hand_free r0)
         (on-table b2 t1) (above b3 b2) (top b3))
  (:goal (and (on-table b3 t1) (above b2 b3) (top b2) (hand_free r0))))"""


def test_compact_cot_has_the_four_aspects_per_step_and_the_plan():
    sct = Sct()
    domain = sct.domain_sources.get("blocksworld").load_domain()
    task = Task(domain, sct.parse_problem(PROBLEM, domain, "two.pddl"))
    plan = sct.parse_plan("(unstack b3 b2 r0)\n(put-down b3 t1 r0)\n(pick-up b2 t1 r0)\n(stack b2 b3 r0)", task)
    text = sct.cot_writers.get("compact").write(task, plan)
    assert text.splitlines() == [
        "3 goals left; [unstack, 3, 2, 0] needs [[above, 3, 2], [hand_free, 0], [top, 3]]"
        " adds [[holding, 3, 0], [top, 2]] deletes [[above, 3, 2], [hand_free, 0]]",
        "3 goals left; [put-down, 3, 1, 0] needs [[holding, 3, 0]] "
        "adds [[hand_free, 0], [on-table, 3, 1]] deletes [[holding, 3, 0]]",
        "1 goals left; [pick-up, 2, 1, 0] needs [[hand_free, 0], [on-table, 2, 1], [top, 2]]"
        " adds [[holding, 2, 0]] deletes [[hand_free, 0], [on-table, 2, 1]]",
        "2 goals left; [stack, 2, 3, 0] needs [[holding, 2, 0], [top, 3]] "
        "adds [[above, 2, 3], [hand_free, 0]] deletes [[holding, 2, 0], [top, 3]]",
        "0 goals left",
        "<FINAL>[[unstack, 3, 2, 0], [put-down, 3, 1, 0], [pick-up, 2, 1, 0], [stack, 2, 3, 0]]</FINAL>",
    ]
    assert sct.validate(task, sct.parse_plan(text, task)).success
