"""``evaluate``: put every task of the suites to every model with every method; log, resume, summarise.

Everything that can be wrong with the input is checked before the first model call: each
model string resolves (and passes the model's ``check()`` when it has one: API key, server,
model name among those the server lists), ``max_tokens`` fits the context of every model that
tells its ``context_length``, each suite exists, and ``results.jsonl`` in the output folder
holds no record of the same (model, method, suite, task) asked with other settings or another
prompt.  Then the records already in ``results.jsonl`` are kept and only the missing ones are
run, so a run that was killed resumes where it stopped (``retry_errors`` also reruns the
``model-error`` ones).  A record names its model without the server's address
(``records.model_key``): a server restarted on another port resumes the run.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from sct_sdk.errors import SctError
from sct_sdk.prompts import DEFAULT_PROMPT_STYLE
from sct_sdk.resultlog import ResultLog
from sct_tools import AgentLimits

from .calls import Call, batch_size, run_calls
from .critique import CritiqueModel, critique_tools_schema
from .methods import DEFAULT_TEMPERATURE, Method
from .records import make_record, prompt_digest, record_id
from .scoring import MODEL_ERROR
from .sources import EvalTask, check_suite_names, expand_suites, load_tasks
from .summary import summarize

if TYPE_CHECKING:
    from sct_sdk import Sct

#: The paper's generation limit ("a maximum generation length of up to 16,384 tokens").
DEFAULT_MAX_TOKENS = 16384


@dataclass(frozen=True)
class EvalOptions:
    """How the models are called."""

    max_tokens: int = DEFAULT_MAX_TOKENS
    temperature: float | None = None  # None: the method's default (DEFAULT_TEMPERATURE)
    timeout: float | None = 600.0  # seconds per model call (a batch, a tool-critique conversation); then model-error
    concurrency: int = 4
    #: tool-critique: tool calls and model requests per conversation (``max_tokens`` is its token budget)
    max_tool_calls: int = AgentLimits.max_tool_calls
    max_rounds: int = AgentLimits.max_rounds

    def __post_init__(self) -> None:
        self.limits()  # bad bounds are refused here

    def limits(self) -> AgentLimits:
        """The tool-critique loop's bounds."""
        return AgentLimits(self.max_tool_calls, self.max_rounds, self.max_tokens)

    def settings(self, method: Method) -> dict[str, Any]:
        """What a record's answer depends on besides the prompt (a resume must match it)."""
        temperature = DEFAULT_TEMPERATURE[method.name] if self.temperature is None else self.temperature
        if method.name == "tool-critique":
            return {**self.limits().to_json(), "temperature": temperature}
        return {"max_tokens": self.max_tokens, "temperature": temperature}


@dataclass(frozen=True)
class Run:
    """One row of the comparison table: a model answering with one method."""

    model: str
    method: Method
    name: str | None = None  # what tables and records call the model (default: the model string)

    @property
    def label(self) -> str:
        name = self.name or self.model
        return name if self.method.name == "direct" else f"{name} ({self.method.label})"


@dataclass(frozen=True)
class Unit:
    """One record to make: a task put to one run."""

    id: str
    task: EvalTask
    messages: list[dict]
    digest: str  # of the prompt
    settings: dict[str, Any]


@dataclass
class EvalResult:
    """What ``evaluate`` produced."""

    out: Path
    records: list[dict]
    summary: dict
    files: dict[str, Path] = field(default_factory=dict)
    ran: int = 0  # records made by this call (the others were resumed)


def resolve_models(sct: "Sct", specs: list[str]) -> dict[str, Any]:
    """Each model string's model object, after its ``check()``; bad input raises ``SctError``."""
    models = {}
    for spec in specs:
        model = sct.model(spec)
        check = getattr(model, "check", None)
        if callable(check):
            try:
                check()
            except SctError:
                raise
            except Exception as exc:
                raise SctError(f"model '{spec}': {type(exc).__name__}: {exc}".splitlines()[0]) from None
        batch_size(model)  # a bad max_batch is refused here, not at the first call
        models[spec] = model
    return models


def check_context(spec: str, model: Any, max_tokens: int) -> None:
    """Refuse a ``max_tokens`` that leaves no room for a prompt in the model's context (its
    ``context_length`` in tokens, when it has one: a local model, or one its server lists with
    ``max_model_len`` as vLLM does); every call would fail."""
    try:
        context = getattr(model, "context_length", None)  # a local model is loaded to tell it
    except SctError:
        raise
    except Exception as exc:
        raise SctError(f"model '{spec}': {type(exc).__name__}: {exc}".splitlines()[0]) from None
    if isinstance(context, int) and 0 < context <= max_tokens:
        raise SctError(f"model '{spec}': --max-tokens {max_tokens} leaves no room for the prompt in its context of "
                       f"{context} tokens; pass --max-tokens well below {context}")


def evaluate(sct: "Sct", models: list[str], suites: list[str], methods: list[Method], out: str | Path, *,
             n: int | None = None, seed: int = 0, options: EvalOptions = EvalOptions(),
             plots: bool = True, retry_errors: bool = False,
             names: dict[str, str] | None = None) -> EvalResult:
    """Evaluate, write ``results.jsonl``, ``summary.json``, ``summary.csv`` and the plots into ``out``.

    Progress is reported on ``sct``'s events: one task per run, named by its label, counting
    its records (resumed ones included).

    ``retry_errors``: run again the tasks whose logged record is a ``model-error`` (a timeout,
    a provider outage); otherwise every logged record is kept as it is.  ``names``: what the
    tables and the records' ``model_name`` call a model string (e.g. a training stage's label).
    Each model is asked in the prompt style it records (``prompt_style``), else the paper's.
    """
    if not models:
        raise SctError("name at least one model (--model)")
    if not methods:
        raise SctError("name at least one method (--method)")
    suites = expand_suites(suites)
    if not suites:
        raise SctError("name at least one suite (--suite)")
    if options.concurrency < 1:
        raise SctError(f"--concurrency must be at least 1, not {options.concurrency}")
    if options.max_tokens < 1:
        raise SctError(f"--max-tokens must be at least 1, not {options.max_tokens}")
    check_suite_names(sct, suites)
    resolved = resolve_models(sct, list(dict.fromkeys(models)))
    for spec, model in resolved.items():
        check_context(spec, model, options.max_tokens)
    tasks = {source: load_tasks(sct, source, n, seed) for source in suites}
    names = names or {}
    runs = [Run(spec, method, names.get(spec)) for spec in resolved for method in dict.fromkeys(methods)]
    out = Path(out)
    log = _open_log(out)
    plan = {run: _units(run, tasks, options, prompt_style_of(resolved[run.model])) for run in runs}
    _check_resumable(log, plan)
    if retry_errors:
        log = _forget(log, {u.id for units in plan.values() for u in units
                            if log.records.get(u.id, {}).get("category") == MODEL_ERROR})
    ran = 0
    for run, units in plan.items():
        ran += _run(sct, resolved[run.model], run, units, log, options)
    # resumed records keep the model string they were made with (another port): summarised under this one
    records = [{**log.records[unit.id], "model": run.model} for run, units in plan.items() for unit in units]
    suite_order = list(dict.fromkeys(t.suite for source in suites for t in tasks[source]))
    summary = summarize(records, [(r.label, r.model, r.method.label) for r in runs], suite_order)
    summary["prompt_styles"] = {spec: prompt_style_record(model) for spec, model in resolved.items()}
    result = EvalResult(out, records, summary, ran=ran)
    from .outputs import write_outputs

    result.files = write_outputs(result, plots=plots)
    return result


def _open_log(out: Path) -> ResultLog:
    try:
        out.mkdir(parents=True, exist_ok=True)
        return ResultLog(out / "results.jsonl")
    except OSError as exc:
        raise SctError(f"{out}: cannot write results there: {exc.strerror}") from None
    except (KeyError, TypeError):
        raise SctError(f"{out / 'results.jsonl'}: not a results file of 'sct eval' (choose another --out)") from None


def _forget(log: ResultLog, ids: set[str]) -> ResultLog:
    """``log`` without the records ``ids``; the file is replaced atomically (a kill leaves one or the other)."""
    if not ids:
        return log
    temporary = log.path.with_name(log.path.name + ".tmp")
    with open(temporary, "w", encoding="utf-8") as f:
        for record in log:
            if record["id"] not in ids:
                f.write(json.dumps(record, sort_keys=True) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(temporary, log.path)
    return ResultLog(log.path)


def prompt_style_of(model: Any) -> str:
    """The prompt style a model learned (its ``prompt_style``, e.g. recorded in its directory),
    else the paper's prompt."""
    return getattr(model, "prompt_style", None) or DEFAULT_PROMPT_STYLE


def prompt_style_record(model: Any) -> dict[str, Any]:
    """Which prompt style a model is asked in and whether it records one (its directory, or the
    sct server serving it); ``recorded`` is ``None`` for other models, such as hosted APIs."""
    if getattr(model, "prompt_style", None):
        recorded: bool | None = True
    else:
        recorded = False if isinstance(getattr(model, "path", None), Path) else None
    return {"style": prompt_style_of(model), "recorded": recorded}


def _units(run: Run, tasks: dict[str, list[EvalTask]], options: EvalOptions, style: str) -> list[Unit]:
    """The records ``run`` makes: one per task of every suite, asked in the prompt style ``style``."""
    settings = options.settings(run.method)
    tools = critique_tools_schema() if run.method.name == "tool-critique" else None
    units = []
    for source_tasks in tasks.values():
        for task in source_tasks:
            messages = run.method.messages(task.task, style)
            units.append(Unit(record_id(run.model, run.method, task.suite, task.id), task, messages,
                              prompt_digest(messages, tools), settings))
    return units


def _check_resumable(log: ResultLog, plan: dict[Run, list[Unit]]) -> None:
    for units in plan.values():
        for unit in units:
            old = log.records.get(unit.id)
            if old is None:
                continue
            if old.get("settings") != unit.settings:
                raise SctError(f"{log.path} holds {unit.id} run with settings {old.get('settings')}, "
                               f"not {unit.settings}; use the same settings or another --out")
            if old.get("prompt_sha1") != unit.digest:
                raise SctError(f"{log.path} holds {unit.id} asked with another prompt (another seed or suite build?); "
                               "use the same suite and seed or another --out")


def _run(sct: "Sct", model: Any, run: Run, units: list[Unit], log: ResultLog, options: EvalOptions) -> int:
    """Make the missing records of one run, each logged as soon as its samples are in; returns how many.

    A model with ``chat_batch`` and ``max_batch`` gets the calls (the ``k`` samples of every
    missing task) in batches of similar prompt length (``sct_eval.calls.run_calls``)."""
    todo = {unit.id: unit for unit in units if unit.id not in log}
    total, done = len(units), len(units) - len(todo)
    task = sct.progress(run.label, total=total)
    task.update(done)
    k = run.method.k
    calls = [Call((unit.id, sample), unit.messages) for unit in todo.values() for sample in range(k)]
    call_options = {"max_tokens": options.max_tokens, "temperature": options.settings(run.method)["temperature"]}
    if run.method.name == "tool-critique":  # each call is a whole conversation with the task's check_plan
        model = CritiqueModel(sct, model, options.limits())
        calls = [Call(call.key, call.messages, {"task": todo[call.key[0]].task.task}) for call in calls]
    replies: dict[str, dict[int, Any]] = {}
    model_name = run.name or str(getattr(model, "name", run.model))
    concurrency = min(options.concurrency, getattr(model, "max_concurrency", None) or options.concurrency)
    for call, reply in run_calls(model, calls, call_options, concurrency=concurrency, timeout=options.timeout,
                                 max_batch=batch_size(model)):
        unit_id, sample = call.key
        got = replies.setdefault(unit_id, {})
        got[sample] = reply
        if len(got) < k:
            continue
        unit = todo[unit_id]
        log.append(make_record(sct, model=run.model, model_name=model_name, method=run.method, task=unit.task,
                               settings=unit.settings, digest=unit.digest, replies=[got[i] for i in range(k)]))
        del replies[unit_id]
        done += 1
        task.update(done)
    task.finish()
    return len(todo)
