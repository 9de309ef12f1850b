"""The induction loop: generate, check, repair up to a bound, then prune.

Iteration 0 sends the generation prompt; every later iteration sends the paper's feedback
prompt built from the first error of the previous iteration (current domain, the problem it
happened on, the error trace).  The loop stops at the first domain that passes every check,
or gives up after ``max_repairs`` repairs.  A passing domain is pruned by hill-climbing.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from sct_sdk.components import LanguageModel
from sct_sdk.errors import ConfigError, SctError
from sct_sdk.model import Domain
from sct_sdk.replies import reply_texts

from .checks import CheckError, CheckOptions, DomainChecker, domain_text_of
from .demos import InductionInput
from .prompts import feedback_prompt, generation_prompt
from .prune import PruneLog, Pruner

if TYPE_CHECKING:
    from sct_sdk.host import Sct


class InductionFailed(SctError):
    """The loop gave up at its repair bound (exit code 1); ``result`` holds the report."""

    exit_code = 1

    def __init__(self, result: "InductionResult"):
        self.result = result
        super().__init__(result.message)


@dataclass(frozen=True)
class InductionOptions:
    """The repair bound, how candidates are checked, and how pruning explores."""

    max_repairs: int = 5
    check: CheckOptions = CheckOptions()
    prune: bool = True
    #: reachable states compared per problem when pruning.
    max_states: int = 2000
    #: passed to ``LanguageModel.chat`` (``temperature``, ``max_tokens``, ...).
    chat: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Iteration:
    """One model call and what the checks made of its domain."""

    index: int
    prompt_kind: str  # "generate" or "repair"
    prompt: str
    reply: str
    domain_text: str
    errors: tuple[CheckError, ...]
    #: for a repair: the error of the previous iteration it was asked to fix.
    repairs: CheckError | None = None
    seconds: float = 0.0

    def to_dict(self) -> dict:
        return {
            "iteration": self.index,
            "prompt_kind": self.prompt_kind,
            "repairs": self.repairs.to_dict() if self.repairs else None,
            "prompt": self.prompt,
            "reply": self.reply,
            "domain": self.domain_text,
            "errors": [e.to_dict() for e in self.errors],
            "passed": not self.errors,
            "seconds": round(self.seconds, 3),
        }


@dataclass(frozen=True)
class InductionResult:
    """The final domain (pruned) when ``status`` is ``success``, and every iteration."""

    status: str  # "success" or "gave-up"
    message: str
    iterations: tuple[Iteration, ...]
    domain: Domain | None = None
    domain_text: str = ""
    unpruned_text: str = ""
    pruning: PruneLog | None = None
    model: str = ""

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_dict(self) -> dict:
        return {
            "status": self.status,
            "message": self.message,
            "model": self.model,
            "repairs": max(len(self.iterations) - 1, 0),
            "iterations": [it.to_dict() for it in self.iterations],
            "unpruned_domain": self.unpruned_text,
            "pruning": self.pruning.to_dict() if self.pruning else None,
            "domain": self.domain_text,
        }


def induce(sct: "Sct", model: LanguageModel, source: InductionInput,
           options: InductionOptions = InductionOptions()) -> InductionResult:
    """Run the loop; the result says whether it succeeded (it does not raise on giving up)."""
    if options.max_repairs < 0:
        raise ConfigError("max_repairs", f"must be at least 0, got {options.max_repairs}")
    checker = DomainChecker(sct, source, options.check)
    iterations: list[Iteration] = []
    prompt, kind, repairs = generation_prompt(source), "generate", None
    while True:
        index = len(iterations)
        sct.emit("advance", "induce", f"iteration {index}: {kind}", current=index, total=options.max_repairs + 1)
        started = time.perf_counter()
        reply = _ask(model, prompt, options.chat)
        text = domain_text_of(reply)
        parsed = checker.parse(text, f"iteration-{index}.pddl")
        errors = [parsed] if isinstance(parsed, CheckError) else checker.check(parsed)
        iterations.append(Iteration(index, kind, prompt, reply, text, tuple(errors), repairs,
                                    time.perf_counter() - started))
        if not errors:
            break
        if index >= options.max_repairs:
            first = errors[0]
            message = (f"gave up after {options.max_repairs} repair(s): the domain of iteration {index} still fails "
                       f"{len(errors)} check(s); the first: [{first.kind}] {first.message}")
            return InductionResult("gave-up", message, tuple(iterations), model=_name(model))
        repairs = errors[0]
        prompt, kind = feedback_prompt(text, repairs.problem_text, repairs.message), "repair"
    domain, log = _prune(sct, checker, parsed, options) if options.prune else (parsed, None)
    final_text = sct.write_domain(domain)
    removed = f", pruning removed {len(log.removals)} component(s)" if log else ""
    last = len(iterations) - 1
    message = f"the domain of iteration {last} passes every check ({last} repair(s){removed})"
    return InductionResult("success", message, tuple(iterations), domain, final_text,
                           sct.write_domain(parsed), log, _name(model))


def _prune(sct: "Sct", checker: DomainChecker, domain: Domain, options: InductionOptions) -> tuple[Domain, PruneLog]:
    """Hill-climb on the test problems and, when a sampler is set, the problems it draws."""
    problems = checker.source.test_problems()
    if options.check.sampler and options.check.samples > 0:
        sampled = checker.sample(domain)  # the checks just drew these from this domain: no error now
        problems += tuple(sampled) if isinstance(sampled, list) else ()
    sct.emit("advance", "induce", f"pruning on {len(problems)} problem(s)")
    return Pruner(sct, checker, problems, options.max_states).prune(domain)


def _ask(model: LanguageModel, prompt: str, chat_options: dict[str, Any]) -> str:
    try:
        response = model.chat([{"role": "user", "content": prompt}], **chat_options)
    except SctError:
        raise
    except Exception as exc:  # a provider's own error: report it as the model's failure
        raise SctError(f"the model '{_name(model)}' failed: {type(exc).__name__}: {exc}") from exc
    return reply_texts(response)[0]


def _name(model: LanguageModel) -> str:
    return str(getattr(model, "name", type(model).__name__))
