"""The paper's constrained objective on GRPO: a Lagrange multiplier updated by dual ascent.

CPO (paper eq. 1) maximises E[sum R] subject to E[sum C] <= d and a KL bound.  sct solves the
Lagrangian relaxation: each completion's reward is ``R - mu * C`` (trl's reward weights
``[1, -mu]`` over ``goal_fraction_reward`` and ``constraint_cost``; GRPO normalises it within
each prompt's group), the KL term is GRPO's ``beta`` penalty to the reference model, and after
every optimizer step

    mu <- max(0, mu + eta * (mean C of the step's completions - d))

so the cost weight grows while the constraint is violated and shrinks once it holds.
``dual.jsonl`` in the output folder records ``(step, cost, reward, multiplier)`` per step; a
resumed run takes the multiplier of its checkpoint's step from it.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from sct_sdk.files import write_text_atomic


class DualAscent:
    """The multiplier, the cost and reward measured since the last step, and its log."""

    def __init__(self, log_path: str | Path, cost_limit: float, multiplier_init: float, multiplier_lr: float):
        self.log_path = Path(log_path)
        self.cost_limit, self.lr = cost_limit, multiplier_lr
        self.multiplier = multiplier_init
        self._costs: list[float] = []
        self._rewards: list[float] = []
        self.trainer: Any = None  # set once the trainer exists; its reward weights follow the multiplier

    def resume(self, step: int) -> None:
        """Take the multiplier logged at ``step`` and drop the log lines after it."""
        kept = []
        if self.log_path.is_file():
            for line in self.log_path.read_text(encoding="utf-8").splitlines():
                try:
                    entry = json.loads(line)
                except ValueError:  # a line cut by a kill
                    continue
                if entry["step"] <= step:
                    kept.append(entry)
        if kept:
            self.multiplier = kept[-1]["multiplier"]
        write_text_atomic(self.log_path, "".join(json.dumps(e) + "\n" for e in kept))

    def wrap(self, reward_fn: Any, cost_fn: Any) -> list[Any]:
        """trl reward functions (same names, so trl logs them as usual) that also record values."""
        def goal_fraction_reward(prompts, completions, **columns):
            values = reward_fn(prompts, completions, **columns)
            self._rewards.extend(values)
            return values

        def constraint_cost(prompts, completions, **columns):
            values = cost_fn(prompts, completions, **columns)
            self._costs.extend(values)
            return values

        return [goal_fraction_reward, constraint_cost]

    def reward_weights(self) -> list[float]:
        return [1.0, -self.multiplier]

    def step(self, global_step: int) -> dict[str, float] | None:
        """Dual ascent on the costs seen since the last step; returns what was logged."""
        if not self._costs:
            return None
        cost = sum(self._costs) / len(self._costs)
        reward = sum(self._rewards) / len(self._rewards) if self._rewards else float("nan")
        self._costs.clear()
        self._rewards.clear()
        self.multiplier = max(0.0, self.multiplier + self.lr * (cost - self.cost_limit))
        if self.trainer is not None:
            self.trainer.reward_weights[1] = -self.multiplier
        entry = {"step": global_step, "cost": cost, "reward": reward, "multiplier": self.multiplier}
        with open(self.log_path, "a", encoding="utf-8") as f:
            f.write(json.dumps(entry) + "\n")
        return entry

    def callback(self):
        """A ``TrainerCallback`` that steps the multiplier and adds it to the trainer's logs."""
        from transformers import TrainerCallback

        dual = self

        class _DualAscentCallback(TrainerCallback):
            def __init__(self):
                self.last: dict[str, float] | None = None

            def on_step_end(self, args, state, control, **kwargs):
                self.last = dual.step(state.global_step) or self.last

            def on_log(self, args, state, control, logs=None, **kwargs):
                if logs is None or "loss" not in logs:
                    return
                extra = {"cpo/multiplier": dual.multiplier, "cpo/cost_limit": dual.cost_limit}
                if self.last is not None:
                    extra.update({"cpo/cost": self.last["cost"], "cpo/reward": self.last["reward"]})
                logs.update(extra)  # what later callbacks (progress) see
                if state.log_history:  # the trainer keeps a copy of logs there
                    state.log_history[-1].update(extra)

        return _DualAscentCallback()
