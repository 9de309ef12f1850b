"""The PDDL writers' place among other plugins' writers."""

from __future__ import annotations

import sct_pddl.plugin

from sct_sdk import Sct, create_plugin_manager, hookimpl

DOMAIN = """(define (domain lights) (:predicates (on))
  (:action switch :parameters () :precondition (not (on)) :effect (on)))"""
PROBLEM = "(define (problem dark) (:domain lights) (:init) (:goal (on)))"


class OtherFormat:
    """A third-party writer of every domain and problem."""

    @hookimpl
    def sct_write_domain(self, domain):
        return f"domain {domain.name} in another format"

    @hookimpl
    def sct_write_problem(self, problem, domain):
        return f"problem {problem.name} in another format"


def test_a_third_party_writer_registered_first_still_wins():
    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[OtherFormat(), sct_pddl.plugin]))
    domain = sct.parse_domain(DOMAIN)
    assert sct.write_domain(domain) == "domain lights in another format"
    assert sct.write_problem(sct.parse_problem(PROBLEM, domain), domain) == "problem dark in another format"


def test_the_pddl_writers_write_when_no_other_plugin_does():
    sct = Sct(create_plugin_manager(load_entrypoints=False, plugins=[sct_pddl.plugin]))
    domain = sct.parse_domain(DOMAIN)
    assert sct.write_domain(domain).startswith("(define (domain lights)")
    assert sct.write_problem(sct.parse_problem(PROBLEM, domain), domain).startswith("(define (problem dark)")
