"""The typed edges of ``Sct``: solve options by name, registries of one component type."""

from __future__ import annotations

import pytest

from sct_sdk import Sct
from sct_sdk.errors import SctError
from sct_sdk.planners import SolveOptions


@pytest.fixture(scope="module")
def sct() -> Sct:
    return Sct()


@pytest.fixture(scope="module")
def task(sct, ipc_corpus):
    return sct.load_task(ipc_corpus / "blocks/domain.pddl", ipc_corpus / "blocks/probBLOCKS-4-2.pddl")


def test_a_misspelt_solve_option_is_one_line_naming_the_valid_ones(sct, task):
    with pytest.raises(SctError) as error:
        sct.solve(task, optimall=True, timeout=3)
    assert str(error.value) == ("unknown solve options optimall, timeout (valid: optimal, timeout_s, "
                                "memory_limit_mb, trace, n_plans, seed)")


def test_solve_takes_options_as_a_dataclass_or_as_keywords_and_keywords_win(sct, task):
    optimal = sct.solve(task, "astar", SolveOptions(optimal=True))
    assert optimal.solved and len(optimal.plan) == 6
    traced = sct.solve(task, "gbfs", SolveOptions(trace=False), trace=True)
    assert traced.solved and traced.trace is not None


def test_registered_suites_are_problem_samplers_too(sct):
    assert sct.suites.names() and set(sct.suites.names()) <= set(sct.problem_samplers.names())


def test_a_domain_source_without_text_is_a_clear_error_where_its_pddl_is_needed(tmp_path):
    from sct_data import domain_text_of

    from sct_sdk import create_plugin_manager, hookimpl
    from sct_sdk.suites import domain_text

    class Generated:
        name = "generated"

        def load_domain(self, **options):
            raise AssertionError("not asked for")

    class Plugin:
        @hookimpl
        def sct_register_domain_sources(self, register):
            register(Generated())

    sct = Sct(create_plugin_manager(plugins=[Plugin()]))
    message = "domain source 'generated' has no PDDL text (no text() method); give the domain as a PDDL file"
    for text_of in (lambda: domain_text_of(sct, "generated"), lambda: domain_text(sct, "generated.pddl")):
        with pytest.raises(SctError) as error:
            text_of()
        assert str(error.value) == message
    assert domain_text(sct, "blocksworld.pddl") == domain_text_of(sct, "blocksworld") and "(define" in domain_text_of(sct, "blocksworld")
