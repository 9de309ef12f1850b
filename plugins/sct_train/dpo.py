"""DPO (trl's DPOTrainer) on pairs of a validated and a failed completion of the same prompt.

Pairs are mined first: ``samples_per_prompt`` completions per prompt, sampled from the model
being trained and judged by the domain (``success_reward``).  The chosen answer is the first
sample that succeeds, else the dataset's reference answer (a certified plan with its CoT);
the rejected one is the failed sample with the least goal progress (ties: the first).  A
prompt with no failed sample gives no pair.  ``pairs.jsonl`` is written one prompt at a time
(a ``ResultLog``), so a killed mining run resumes without repeating or losing a prompt.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.resultlog import ResultLog
from sct_sdk.trainers import TrainResult

from .rows import answer_text, prompt_messages, rows_prompt_style, settings_rows
from .runtime import common_args, finished, load_tokenizer, peft_config, progress_callbacks, run_trainer
from .settings import DPOSettings

if TYPE_CHECKING:
    from sct_sdk import Sct
    from sct_sdk.progress import ProgressTask

PAIRS = "pairs.jsonl"


def mine_pairs(settings: DPOSettings, rows: list[dict[str, Any]], sct: "Sct",
               progress: "ProgressTask | None" = None) -> list[dict[str, Any]]:
    """One record per row (``pair`` is ``None`` when every sample succeeded), logged as it is made."""
    from sct_rewards import DomainRewards

    Path(settings.output_dir).mkdir(parents=True, exist_ok=True)
    log = ResultLog(Path(settings.output_dir) / PAIRS)
    model = sct.model(settings.model)
    rewards = DomainRewards(sct)
    sampling = settings.sampling
    for index, row in enumerate(rows):
        key = _row_id(row, index)
        if key not in log:
            reply = model.chat(prompt_messages(row), n=settings.samples_per_prompt, temperature=sampling.temperature,
                               top_p=sampling.top_p, max_tokens=sampling.max_new_tokens, seed=settings.seed + index)
            samples = [choice["message"]["content"] or "" for choice in reply["choices"]]
            log.append({"id": key, **_pair(rewards, row, samples)})
        if progress is not None:
            progress.update(index + 1, len(rows), info="mining pairs")
    return [log.records[_row_id(row, i)] for i, row in enumerate(rows)]


def _row_id(row: dict[str, Any], index: int) -> str:
    return str(row.get("id", index))


def _pair(rewards: Any, row: dict[str, Any], samples: list[str]) -> dict[str, Any]:
    columns = {c: [row[c]] * len(samples) for c in ("domain", "problem_pddl", "plan") if c in row}
    if "domain_pddl" in row:
        columns["domain_pddl"] = [row["domain_pddl"]] * len(samples)
    success = rewards.success_reward(None, samples, **columns)
    progress = rewards.goal_fraction_reward(None, samples, **columns)
    good = [s for s, ok in zip(samples, success) if ok]
    bad = sorted((p, i) for i, (p, ok) in enumerate(zip(progress, success)) if not ok)
    record = {"samples": len(samples), "succeeded": len(good)}
    if not bad:
        return {**record, "pair": None}
    chosen, source = (good[0], "sample") if good else (answer_text(row), "reference")
    return {**record, "pair": {"chosen": chosen, "rejected": samples[bad[0][1]], "chosen_from": source}}


def train_dpo(settings: DPOSettings, sct: "Sct", progress: "ProgressTask | None" = None) -> TrainResult:
    """Mine pairs from ``settings.model`` on ``settings.data`` with the models and validators of
    ``sct``, then train it with DPO, reporting on ``progress``.

    Resumes mining from ``pairs.jsonl`` and training from the newest checkpoint; returns the
    result also in ``output_dir/train.json``.
    """
    done = finished(settings.output_dir)
    if done is not None:
        return done
    import datasets
    from trl import DPOConfig, DPOTrainer

    rows = settings_rows(settings)
    for column in ("domain", "problem_pddl"):
        if column not in rows[0]:
            raise SctError(f"DPO mines pairs with the domain rewards: the data needs the column '{column}'")
    mined = mine_pairs(settings, rows, sct, progress)
    pairs = [(row, m["pair"]) for row, m in zip(rows, mined) if m["pair"] is not None]
    if not pairs:
        raise SctError(f"no DPO pairs: every one of the {len(rows)} prompts had only successful samples")
    dataset = datasets.Dataset.from_list([
        {"prompt": prompt_messages(row), "chosen": [{"role": "assistant", "content": pair["chosen"]}],
         "rejected": [{"role": "assistant", "content": pair["rejected"]}]}
        for row, pair in pairs
    ])
    args = DPOConfig(**common_args(settings), beta=settings.beta, max_length=settings.max_length)
    trainer = DPOTrainer(model=settings.model, args=args, train_dataset=dataset,
                         processing_class=load_tokenizer(settings.model), peft_config=peft_config(settings),
                         callbacks=progress_callbacks(progress))
    chosen_from = [pair["chosen_from"] for _, pair in pairs]
    extra = {"rows": len(rows), "pairs": len(pairs), "chosen_from_reference": chosen_from.count("reference"),
             "prompts_all_succeeded": len(rows) - len(pairs)}
    return run_trainer(trainer, settings, "dpo", rows_prompt_style(rows, settings.model), extra)
