"""Online RL on trl's GRPOTrainer with rewards (and the CPO cost) from the domain."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from sct_sdk import Sct

from .dual import DualAscent
from .rows import rl_dataset, rows_prompt_style, settings_rows
from .runtime import (
    Progress, common_args, finished, last_checkpoint, load_tokenizer, peft_config, progress_callbacks,
    run_trainer,
)
from .settings import RLSettings

#: the multiplier's log, per optimizer step (objective "cpo")
DUAL_LOG = "dual.jsonl"


def train_rl(settings: RLSettings, sct: Sct | None = None, progress: Progress | None = None) -> dict[str, Any]:
    """Train ``settings.model`` with GRPO on the prompts of ``settings.data``.

    ``objective="cpo"``: reward R minus the dual-ascent multiplier times the cost C (see
    ``sct_train.dual``); ``lccs`` / ``success``: that reward alone.  Resumes from the newest
    checkpoint; returns the summary in ``output_dir/train.json``.
    """
    done = finished(settings.output_dir)
    if done is not None:
        return done
    from sct_rewards import DomainRewards
    from trl import GRPOConfig, GRPOTrainer

    sct = sct or Sct()
    rows = settings_rows(settings)
    rewards = DomainRewards(sct, lam=settings.cost_weight)
    Path(settings.output_dir).mkdir(parents=True, exist_ok=True)
    checkpoint = last_checkpoint(settings.output_dir)
    dual = None
    callbacks = progress_callbacks(progress)
    if settings.objective == "cpo":
        dual = DualAscent(Path(settings.output_dir) / DUAL_LOG, settings.cost_limit, settings.multiplier_init,
                          settings.multiplier_lr)
        dual.resume(int(checkpoint.name.split("-")[1]) if checkpoint else 0)
        reward_funcs, weights = dual.wrap(rewards.goal_fraction_reward, rewards.constraint_cost), dual.reward_weights()
        callbacks.insert(0, dual.callback())
    else:
        reward_funcs = [rewards.lccs_reward if settings.objective == "lccs" else rewards.success_reward]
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
    extra: dict[str, Any] = {"rows": len(rows), "objective": settings.objective,
                             "prompt_style": rows_prompt_style(rows, settings.model)}
    if dual is not None:
        extra["dual_log"] = str(dual.log_path)
    return run_trainer(trainer, settings, "rl", extra)
