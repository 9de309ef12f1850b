"""The domain rewards (paper section 4.4): exact values on a small Blocksworld task, chat
completions, column alignment, caching, the trl call convention and real dataset rows."""

from __future__ import annotations

import pytest
from sct_rewards import DomainRewards, lccs_length, lccs_ratio

from sct_sdk.errors import SctError
from sct_sdk.model import Plan

# b3 sits on b1; b1 and b2 on the table.  Goal: the tower b1 / b2 / b3.
P3 = """(define (problem p3) (:domain blocksworld)
 (:objects b1 b2 b3 t1 r1)
 (:init (obj b1) (obj b2) (obj b3) (table t1) (robot r1) (on-table b1 t1) (on-table b2 t1)
        (above b3 b1) (top b3) (top b2) (hand_free r1))
 (:goal (and (above b1 b2) (above b2 b3))))"""
REF3 = (
    "[[unstack, b3, b1, r1], [put-down, b3, t1, r1], [pick-up, b2, t1, r1], "
    "[stack, b2, b3, r1], [pick-up, b1, t1, r1], [stack, b1, b2, r1]]"
)
# Every block on the table.  Goal: b1 on b2.
P2 = """(define (problem p2) (:domain blocksworld)
 (:objects b1 b2 b3 t1 r1)
 (:init (obj b1) (obj b2) (obj b3) (table t1) (robot r1) (on-table b1 t1) (on-table b2 t1)
        (on-table b3 t1) (top b1) (top b2) (top b3) (hand_free r1))
 (:goal (above b1 b2)))"""
REF2 = "[[pick-up, b1, t1, r1], [stack, b1, b2, r1]]"

PREFIX4 = "[[unstack, b3, b1, r1], [put-down, b3, t1, r1], [pick-up, b2, t1, r1], [stack, b2, b3, r1]]"
# step 4 (0-based) stacks b1 without holding it; forced on, the last step is then applicable.
INVALID_AT_4 = PREFIX4[:-1] + ", [stack, b1, b2, r1], [pick-up, b1, t1, r1]]"


def final(plan: str) -> str:
    return f"Reasoning about the blocks...\n<FINAL>{plan}</FINAL>"


@pytest.fixture(scope="module")
def rewards(sct):
    return DomainRewards(sct)


def score(
    rewards: DomainRewards, completions, problem=P3, reference=REF3
) -> dict[str, list[float]]:
    n = len(completions)
    columns = {
        "domain": ["blocksworld"] * n,
        "problem_pddl": [problem] * n,
        "plan": [reference] * n,
    }
    return {
        f.__name__: f([None] * n, completions, **columns) for f in rewards.functions()
    }


@pytest.mark.parametrize(
    "plan, goal_fraction, success, cost, lccs",
    [
        (REF3, 1.0, 1.0, 0.0, 1.0),  # valid, goal reached
        (PREFIX4, 0.5, 0.0, 0.0, 4 / 6),  # valid, (above b2 b3) reached only
        (INVALID_AT_4, 0.5, 0.0, 1.0, 4 / 6),  # R measured before step 4; one violation
        (
            "[[stack, b1, b2, r1], [stack, b1, b2, r1]]",
            0.0,
            0.0,
            2.0,
            1 / 6,
        ),  # violations count per step
        (
            "[[put-down, b1, t1, r1], [fly, b1], [unstack, b3, b1, r1]]",
            0.0,
            0.0,
            1.0 + 1.5,
            1 / 6,
        ),
        ("[[unstack, b3, b1]]", 0.0, 0.0, 1.5, 0.0),  # wrong arity: outside the domain
        ("[[pick-up, b9, t1, r1]]", 0.0, 0.0, 1.5, 0.0),  # unknown object
        ("[]", 0.0, 0.0, 0.0, 0.0),  # empty plan: valid, nothing reached
        (REF3.upper(), 1.0, 1.0, 0.0, 1.0),  # names are case-insensitive
    ],
)
def test_exact_values(rewards, plan, goal_fraction, success, cost, lccs):
    got = score(rewards, [final(plan)])
    assert got == {
        "goal_fraction_reward": [goal_fraction],
        "success_reward": [success],
        "constraint_cost": [cost],
        "lccs_reward": [pytest.approx(lccs)],
    }


@pytest.mark.parametrize(
    "completion", [final("junk junk"), REF3, "<FINAL>" + REF3, "no plan at all"]
)
def test_unreadable_completion_scores_zero_and_costs_the_maximum(rewards, completion):
    got = score(rewards, [completion])
    # cost: every step of a reference-length (6) plan outside the domain, (1 + 0.5) * 6
    assert got == {
        "goal_fraction_reward": [0.0],
        "success_reward": [0.0],
        "constraint_cost": [9.0],
        "lccs_reward": [0.0],
    }


def test_unreadable_cost_without_reference_column(rewards):
    columns = {"domain": ["blocksworld"], "problem_pddl": [P3]}
    assert rewards.constraint_cost([None], ["junk"], **columns) == [1.5]


def test_lambda_weights_only_out_of_domain_steps(sct):
    plan = "[[put-down, b1, t1, r1], [fly, b1], [unstack, b3, b1, r1]]"
    assert score(DomainRewards(sct, lam=0.0), [final(plan)])["constraint_cost"] == [
        1.0 + 1.0
    ]
    assert score(DomainRewards(sct, lam=2.0), [final(plan)])["constraint_cost"] == [
        1.0 + 3.0
    ]


def test_last_final_counts(rewards):
    got = score(rewards, [final(PREFIX4) + "\nActually:\n" + final(REF3)])
    assert got["success_reward"] == [1.0]


def test_chat_format_completions(rewards):
    completions = [
        [{"role": "assistant", "content": final(REF3)}],
        [{"role": "assistant", "content": [{"type": "text", "text": final(PREFIX4)}]}],
        [
            {"role": "user", "content": final(REF3)},
            {"role": "assistant", "content": "no plan"},
        ],
        [{"role": "assistant", "content": None}],
    ]
    got = score(rewards, completions)
    assert got["goal_fraction_reward"] == [1.0, 0.5, 0.0, 0.0]
    assert got["success_reward"] == [1.0, 0.0, 0.0, 0.0]
    assert got["constraint_cost"] == [0.0, 0.0, 9.0, 9.0]


def test_each_completion_is_scored_against_its_own_row(rewards):
    completions = [final(REF3), final(REF2), final(REF3), final(REF2)]
    columns = {
        "domain": ["blocksworld"] * 4,
        "problem_pddl": [P3, P2, P2, P3],
        "plan": [REF3, REF2, REF2, REF3],
    }
    assert rewards.goal_fraction_reward(None, completions, **columns) == [
        1.0,
        1.0,
        0.0,
        0.0,
    ]
    assert rewards.success_reward(None, completions, **columns) == [1.0, 1.0, 0.0, 0.0]
    # REF3 on P2: (unstack b3 b1) fails, forced on the rest applies; REF2 on P3: pick-up b1 fails
    # (b3 is on it), then stack b1 b2 holds b1 (forced) and applies.
    assert rewards.constraint_cost(None, completions, **columns) == [0.0, 0.0, 1.0, 1.0]
    # REF3 ends with REF2's two steps; REF2 is two consecutive steps of REF3.
    assert rewards.lccs_reward(None, completions, **columns) == [
        1.0,
        1.0,
        1.0,
        pytest.approx(2 / 6),
    ]


def test_tasks_are_parsed_once_per_problem(sct, monkeypatch):
    calls = []
    parse = sct.parse_problem
    monkeypatch.setattr(
        sct, "parse_problem", lambda *a, **k: calls.append(a[0]) or parse(*a, **k)
    )
    rewards = DomainRewards(sct)
    completions = [final(REF3), final(REF2)] * 8
    columns = {
        "domain": ["blocksworld"] * 16,
        "problem_pddl": [P3, P2] * 8,
        "plan": [REF3, REF2] * 8,
    }
    for function in rewards.functions():
        function(None, completions, **columns)
    assert sorted(calls) == sorted([P3, P2])


def test_missing_and_misaligned_columns_are_errors(rewards):
    with pytest.raises(SctError, match="column 'problem_pddl'"):
        rewards.goal_fraction_reward(None, [final(REF3)], domain=["blocksworld"])
    with pytest.raises(
        SctError, match="column 'domain' has 2 values for 1 completions"
    ):
        rewards.goal_fraction_reward(
            None, [final(REF3)], domain=["blocksworld"] * 2, problem_pddl=[P3]
        )
    with pytest.raises(SctError, match="column 'plan'"):
        rewards.lccs_reward(
            None, [final(REF3)], domain=["blocksworld"], problem_pddl=[P3]
        )
    with pytest.raises(SctError, match="domain 'nowhere'"):
        rewards.goal_fraction_reward(
            None, [final(REF3)], domain=["nowhere"], problem_pddl=[P3]
        )


def test_domain_pddl_column_and_given_domains(sct):
    domain_pddl = sct.write_domain(sct.domain_sources.get("blocksworld").load_domain())
    problem = P3.replace("(:domain blocksworld)", "(:domain mine)")
    domain_pddl = domain_pddl.replace("(domain blocksworld)", "(domain mine)")
    columns = {
        "domain": ["mine"],
        "problem_pddl": [problem],
        "domain_pddl": [domain_pddl],
    }
    assert DomainRewards(sct).success_reward(None, [final(REF3)], **columns) == [1.0]
    given = DomainRewards(sct, domains={"mine": sct.parse_domain(domain_pddl)})
    assert given.success_reward(
        None, [final(REF3)], domain=["mine"], problem_pddl=[problem]
    ) == [1.0]


def test_called_the_way_trl_calls_them(sct):
    """Mirror of trl 1.20 ``GRPOTrainer._calculate_rewards``: every input column but prompt /
    completion / completion_ids, repeated per generation, plus trainer_state and loggers."""
    rewards = list(sct.reward_functions)
    names = [f.__name__ for f in rewards]
    assert sorted(names) == [
        "constraint_cost",
        "goal_fraction_reward",
        "lccs_reward",
        "success_reward",
    ]
    prompt = [{"role": "user", "content": "stack the blocks"}]
    inputs = [
        {
            "prompt": prompt,
            "completion": c,
            "completion_ids": [1, 2],
            "id": "p3",
            "domain": "blocksworld",
            "problem_pddl": P3,
            "plan": REF3,
            "messages": prompt,
            "optimal_length": 6,
        }
        for c in (
            [{"role": "assistant", "content": final(REF3)}],
            [{"role": "assistant", "content": final(PREFIX4)}],
        )
    ]
    keys = [
        key
        for key in inputs[0]
        if key not in ["prompt", "completion", "completion_ids"]
    ]
    reward_kwargs = {key: [example[key] for example in inputs] for key in keys}
    reward_kwargs.update(
        trainer_state=object(), log_extra=lambda *a: None, log_metric=lambda *a: None
    )
    out = {
        f.__name__: f(
            prompts=[i["prompt"] for i in inputs],
            completions=[i["completion"] for i in inputs],
            completion_ids=[i["completion_ids"] for i in inputs],
            **reward_kwargs,
        )
        for f in rewards
    }
    assert out == {
        "goal_fraction_reward": [1.0, 0.5],
        "success_reward": [1.0, 0.0],
        "constraint_cost": [0.0, 0.0],
        "lccs_reward": [1.0, pytest.approx(4 / 6)],
    }
    assert all(type(v) is float for values in out.values() for v in values)


def steps(text: str):
    """One-letter actions without arguments: ``"a b"`` -> ``(a) (b)``."""
    return Plan.of([(name,) for name in text.split()]).steps


def test_lccs():
    assert lccs_length(steps("a b c d"), steps("x b c y d")) == 2
    assert lccs_length(steps("a b c"), steps("c b a")) == 1
    assert lccs_length(steps(""), steps("a")) == 0
    assert lccs_ratio(steps("b c"), steps("a b c d")) == 0.5
    assert lccs_ratio(steps(""), steps("")) == 1.0
    assert lccs_ratio(steps("a"), steps("")) == 0.0


def test_real_dataset_rows(sct, tmp_path):
    """The assistant turns of a built dataset earn full reward at zero cost."""
    pytest.importorskip("datasets")
    from sct_data import PAPER_MIX, BuildConfig, build_dataset

    rows = build_dataset(
        sct, tmp_path, BuildConfig(mix=PAPER_MIX.scaled(3), cot="symbolic"), workers=1
    ).rows
    completions = [[r["messages"][2]] for r in rows]
    columns = {k: [r[k] for r in rows] for k in rows[0] if k != "messages"}
    rewards = DomainRewards(sct)
    n = len(rows)
    assert rewards.success_reward(None, completions, **columns) == [1.0] * n
    assert rewards.goal_fraction_reward(None, completions, **columns) == [1.0] * n
    assert rewards.constraint_cost(None, completions, **columns) == [0.0] * n
    assert rewards.lccs_reward(None, completions, **columns) == [1.0] * n
