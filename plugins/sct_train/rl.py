"""Online RL on trl's GRPOTrainer with rewards (and the CPO cost) from the domain."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from sct_sdk.trainers import TrainResult

from .dual import DualAscent
from .rows import rl_dataset, rows_prompt_style, settings_rows
from .runtime import (
    common_args, finished, last_checkpoint, load_tokenizer, peft_config, progress_callbacks, run_trainer,
)
from .settings import RLSettings

if TYPE_CHECKING:
    from sct_sdk import Sct
    from sct_sdk.progress import ProgressTask

#: the multiplier's log, per optimizer step (objective "cpo")
DUAL_LOG = "dual.jsonl"
#: the reward functions of the constrained objective: R and the cost C
CPO_FUNCTIONS = ("goal_fraction_reward", "constraint_cost")
#: a registered reward function ``X_reward`` is the objective ``X``
REWARD_SUFFIX = "_reward"


def objectives(sct: "Sct") -> tuple[str, ...]:
    """What an RL stage may optimise on ``sct``: ``cpo`` when R and C are registered, and ``X``
    for every registered reward function ``X_reward`` (``lccs``, ``success``, a plugin's)."""
    names = sct.reward_functions.names()
    alone = tuple(name[:-len(REWARD_SUFFIX)] for name in names if name.endswith(REWARD_SUFFIX))
    return (("cpo",) if all(name in names for name in CPO_FUNCTIONS) else ()) + alone


def train_rl(settings: RLSettings, sct: "Sct", progress: "ProgressTask | None" = None) -> TrainResult:
    """Train ``settings.model`` with GRPO on the prompts of ``settings.data`` with the reward
    functions of ``sct``, reporting the steps on ``progress``.

    ``objective="cpo"``: reward R minus the dual-ascent multiplier times the cost C (see
    ``sct_train.dual``); another objective ``X``: the registered ``X_reward`` alone.  Resumes
    from the newest checkpoint; returns the result also in ``output_dir/train.json``.
    """
    done = finished(settings.output_dir)
    if done is not None:
        return done
    from sct_rewards import DomainRewards
    from trl import GRPOConfig, GRPOTrainer

    rows = settings_rows(settings)
    Path(settings.output_dir).mkdir(parents=True, exist_ok=True)
    checkpoint = last_checkpoint(settings.output_dir)
    dual = None
    callbacks = progress_callbacks(progress)
    if settings.objective == "cpo":
        rewards = DomainRewards(sct, lam=settings.cost_weight)
        dual = DualAscent(Path(settings.output_dir) / DUAL_LOG, settings.cost_limit, settings.multiplier_init,
                          settings.multiplier_lr)
        dual.resume(int(checkpoint.name.split("-")[1]) if checkpoint else 0)
        reward_funcs, weights = dual.wrap(rewards.goal_fraction_reward, rewards.constraint_cost), dual.reward_weights()
        callbacks.insert(0, dual.callback())
    else:
        reward_funcs = [sct.reward_functions.get(settings.objective + REWARD_SUFFIX)]
        weights = [1.0]
    sampling = settings.sampling
    args = GRPOConfig(
        **common_args(settings),
        num_generations=settings.num_generations,
        max_completion_length=sampling.max_new_tokens,
        temperature=sampling.temperature,
        top_p=sampling.top_p,
        beta=settings.beta,
        reward_weights=weights,
    )
    trainer = GRPOTrainer(model=settings.model, reward_funcs=reward_funcs, args=args,
                          train_dataset=rl_dataset(rows), processing_class=load_tokenizer(settings.model),
                          peft_config=peft_config(settings), callbacks=callbacks)
    if dual is not None:
        dual.trainer = trainer
    return run_trainer(trainer, settings, "rl", rows_prompt_style(rows, settings.model),
                       {"rows": len(rows), "objective": settings.objective},
                       dual_log=str(dual.log_path) if dual is not None else None)
