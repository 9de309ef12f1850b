"""Plans and states in IPC syntax, the paper's list format and <FINAL> output."""

from __future__ import annotations

import pytest
from hypothesis import given, settings, strategies as st

from sct_pddl import (
    extract_final,
    format_plan_ipc,
    format_plan_list,
    format_state_list,
    parse_domain,
    parse_problem,
    read_plan,
    read_state_list,
)
from sct_sdk import Atom, Plan, Sct, Task
from sct_sdk.errors import PlanFormatError

DOMAIN_TEXT = """(define (domain paper-bw) (:types block table robot)
  (:predicates (on-table ?b - block ?t - table) (top ?b - block) (above ?a - block ?b - block)
               (holding ?b - block ?r - robot) (hand_free ?r - robot))
  (:action unstack :parameters (?b1 - block ?b2 - block ?r - robot)
    :precondition (and (top ?b1) (above ?b1 ?b2) (hand_free ?r))
    :effect (and (holding ?b1 ?r) (top ?b2) (not (above ?b1 ?b2)) (not (hand_free ?r))))
  (:action stack :parameters (?b1 - block ?b2 - block ?r - robot)
    :precondition (and (holding ?b1 ?r) (top ?b2))
    :effect (and (above ?b1 ?b2) (hand_free ?r) (not (top ?b2)) (not (holding ?b1 ?r)))))"""
PROBLEM_TEXT = """(define (problem p) (:domain paper-bw)
  (:objects b3 b4 b7 b10 - block t1 - table r0 - robot)
  (:init (top b3) (above b3 b7) (hand_free r0) (top b4) (on-table b7 t1) (on-table b4 t1))
  (:goal (above b3 b4)))"""
DOMAIN = parse_domain(DOMAIN_TEXT)
PROBLEM = parse_problem(PROBLEM_TEXT, DOMAIN)
TASK = Task(DOMAIN, PROBLEM)
EXPECTED = Plan.of([("unstack", "b3", "b7", "r0"), ("stack", "b3", "b4", "r0")])


def test_ipc_plan_with_comments_blank_lines_and_upper_case():
    text = "; found by lama\n(UNSTACK B3 B7 R0)\n\n  (stack b3 b4 r0)   ; the last step\n; cost = 2 (unit cost)\n"
    assert read_plan(text, TASK) == EXPECTED
    assert read_plan("0: (unstack b3 b7 r0) [1]\n1: (stack b3 b4 r0) [1]\n") == EXPECTED
    assert read_plan("(unstack, b3, b7, r0)\n(stack b3, b4, r0)") == EXPECTED


def test_empty_plan():
    assert read_plan("") == Plan() and read_plan("; nothing to do\n") == Plan() and read_plan("[]") == Plan()


def test_paper_list_format_with_integers():
    assert read_plan("[[unstack, 3, 7, 0], [stack, 3, 4, 0]]", TASK) == EXPECTED
    assert read_plan("[['unstack', '3', '7', '0'], [\"stack\", \"b3\", 4, 0]]", TASK) == EXPECTED


def test_integers_are_kept_without_a_task():
    assert read_plan("[[unstack, 3, 7, 0]]") == Plan.of([("unstack", "3", "7", "0")])


def test_an_exact_object_name_wins_over_the_number_convention():
    domain = parse_domain("(define (domain n) (:predicates (p ?x)) (:action a :parameters (?x) :effect (p ?x)))")
    problem = parse_problem("(define (problem n1) (:domain n) (:objects 3 b3) (:init) (:goal (p 3)))", domain)
    assert read_plan("[[a, 3]]", Task(domain, problem)) == Plan.of([("a", "3")])


def test_an_integer_that_names_no_object_is_an_unknown_object_like_a_wrong_name():
    assert read_plan("[[stack, 3, 5, 0]]", TASK) == Plan.of([("stack", "b3", "5", "r0")])  # kept, as 'b5' would be
    assert read_plan("[[stack, 03, 4, 0]]", TASK) == Plan.of([("stack", "03", "b4", "r0")])
    for plan in ("[[stack, 3, 5, 0]]", "[[stack, 3, b5, 0]]"):
        result = Sct().validate(TASK, read_plan(plan, TASK))
        assert result.first_failure.kind.value == "unknown-object" and "unknown object" in result.first_failure.reason


def test_ambiguous_integers():
    domain = parse_domain("(define (domain n) (:types a b) (:predicates (p ?x - a)) (:action go :parameters (?x - a ?y) :effect (p ?x)))")
    problem = parse_problem("(define (problem n1) (:domain n) (:objects a1 - a b1 - b c1) (:init) (:goal (p a1)))", domain)
    task = Task(domain, problem)
    assert read_plan("[[go, 1, c1]]", task) == Plan.of([("go", "a1", "c1")])  # only a1 has type a
    with pytest.raises(PlanFormatError, match=r"^line 1: action 'go': ambiguous object '1': it could be any of a1, b1, c1"):
        read_plan("[[go, a1, 1]]", task)
    with pytest.raises(PlanFormatError, match=r"^line 2: atom 'q': ambiguous object '1'"):
        read_state_list("[[p, a1],\n [q, 1]]", task)
    with pytest.raises(PlanFormatError, match=r"^line 3: action 'go': ambiguous object '1'"):
        read_plan("[['go', 'a1', \"[c1\"],\n\n  [go, a1, c1], [go,\n a1, 1]]", task)  # a quoted '[' is no list


def test_sct_validate_exits_1_for_an_unknown_integer_and_reads_a_byte_order_mark(tmp_path):
    from click.testing import CliRunner

    from sct_cli.main import cli

    (tmp_path / "d.pddl").write_text(DOMAIN_TEXT)
    (tmp_path / "p.pddl").write_text(PROBLEM_TEXT)
    (tmp_path / "bad.plan").write_text("[[unstack, 3, 7, 0], [stack, 3, 5, 0]]")
    (tmp_path / "bom.plan").write_bytes("\ufeff(unstack b3 b7 r0)\n(stack b3 b4 r0)\n".encode())
    files = [str(tmp_path / "d.pddl"), str(tmp_path / "p.pddl")]
    bad = CliRunner().invoke(cli, ["validate", *files, str(tmp_path / "bad.plan")])
    assert bad.exit_code == 1 and "unknown object '5'" in bad.stdout
    assert CliRunner().invoke(cli, ["validate", *files, str(tmp_path / "bom.plan")]).exit_code == 0
    (tmp_path / "huge.plan").write_text(f"[[unstack, 3, {'9' * 1_000_000}, 0]]")
    huge = CliRunner().invoke(cli, ["validate", *files, str(tmp_path / "huge.plan")])
    assert huge.exit_code == 1 and max(map(len, huge.stdout.splitlines())) < 300


def test_a_byte_order_mark_at_the_start_is_accepted():
    for text in (format_plan_ipc(EXPECTED), "[[unstack, 3, 7, 0], [stack, 3, 4, 0]]",
                 "<FINAL>[[unstack, 3, 7, 0], [stack, 3, 4, 0]]</FINAL>"):
        assert read_plan("\ufeff" + text, TASK) == EXPECTED
    assert read_state_list("\ufeff[[top, 3]]", TASK) == {Atom("top", ("b3",))}


@pytest.mark.parametrize("newline", ["\n", "\r\n", "\r"])
def test_ipc_plans_read_with_every_line_ending(newline):
    text = format_plan_ipc(EXPECTED).replace("\n", newline)
    assert read_plan(text + f"; cost = 2{newline}", TASK) == EXPECTED
    with pytest.raises(PlanFormatError, match="^line 2: "):
        read_plan(f"(unstack b3 b7 r0){newline}(stack b3{newline}", TASK)


def test_errors_quote_at_most_80_characters_of_the_input():
    huge = "x" * 1_000_000
    for text, reader in [(f"({huge}\n", read_plan), (f"[[a, b]] {huge}", read_plan), (f"[{huge}]", read_plan),
                         (f"[[a, b] {huge}", read_plan), (f"[[a, '{' ' * 200}']]", read_plan),
                         (f"[[go, a1, 1]] {huge}", read_state_list)]:
        with pytest.raises(PlanFormatError) as info:
            reader(text, TASK)
        assert len(str(info.value)) < 200, str(info.value)[:300]
    with pytest.raises(PlanFormatError, match=r"found '\(xxxx[x]*\.\.\. \(1000001 characters\)'$"):
        read_plan(f"({huge}\n")


def test_final_tag_last_match_counts_with_either_syntax():
    reply = ("Let me think. <FINAL>[[stack, 3, 4, 0]]</FINAL> no wait, first unstack:\n"
             "<FINAL>\n(unstack b3 b7 r0)\n(stack b3 b4 r0)\n</FINAL>")
    assert extract_final(reply) == "\n(unstack b3 b7 r0)\n(stack b3 b4 r0)\n"
    assert read_plan(reply, TASK) == EXPECTED
    assert read_plan("<FINAL>[[unstack, 3, 7, 0], [stack, 3, 4, 0]]</FINAL>", TASK) == EXPECTED


def test_final_regex_is_the_papers_no_nested_tag():
    assert extract_final("<FINAL> a <FINAL> b </FINAL>") == " b "
    assert extract_final("no tags") is None


def test_unreadable_plans_say_what_and_where():
    with pytest.raises(PlanFormatError, match=r"^line 2: expected one '\(action arg \.\.\.\)', found 'stack b3 b4 r0'"):
        read_plan("(unstack b3 b7 r0)\nstack b3 b4 r0\n")
    with pytest.raises(PlanFormatError, match=r"^line 1: expected one '\(action arg \.\.\.\)', found 'I could not find a plan.'"):
        read_plan("I could not find a plan.")
    with pytest.raises(PlanFormatError, match=r"^line 3: <FINAL> is never closed by </FINAL>"):
        read_plan("thinking\n\n<FINAL>[[stack, 3, 4, 0]]")
    with pytest.raises(PlanFormatError, match=r"^line 2: the list is not closed \(missing '\]'\)"):
        read_plan("[[unstack, 3, 7, 0],\n [stack, 3, 4, 0]")
    with pytest.raises(PlanFormatError, match=r"^line 2: the list is not closed \(missing '\]'\)"):
        read_plan("[[unstack, 3, 7, 0],\n [stack, 3, 4, 0],\n\n")
    with pytest.raises(PlanFormatError, match=r"^line 1: empty action list '\[\]'"):
        read_plan("[[], [stack, 3, 4, 0]]")
    with pytest.raises(PlanFormatError, match=r"^line 1: empty item '' in an action list"):
        read_plan("[[stack, '', 4, 0]]")
    with pytest.raises(PlanFormatError, match=r"^line 1: unexpected '\]' after the end of the list"):
        read_plan("[[stack, 3, 4, 0]]]")
    with pytest.raises(PlanFormatError, match=r"^line 1: empty action '\(\)'"):
        read_plan("()")


def test_writing_plans_in_both_formats_reads_back():
    assert format_plan_ipc(EXPECTED) == "(unstack b3 b7 r0)\n(stack b3 b4 r0)\n"
    assert format_plan_list(EXPECTED) == "[[unstack, b3, b7, r0], [stack, b3, b4, r0]]"
    assert read_plan(format_plan_ipc(EXPECTED), TASK) == EXPECTED
    assert read_plan(format_plan_list(EXPECTED), TASK) == EXPECTED


def test_states_in_the_list_format():
    state = read_state_list("[[on-table, 7, 1], [top, 3], ['hand_free', r0]]", TASK)
    assert state == {Atom("on-table", ("b7", "t1")), Atom("top", ("b3",)), Atom("hand_free", ("r0",))}
    assert format_state_list(state) == "[[hand_free, r0], [on-table, b7, t1], [top, b3]]"
    assert read_state_list(format_state_list(PROBLEM.init), TASK) == PROBLEM.init
    assert read_state_list("<FINAL>[[top, 3]]</FINAL>", TASK) == {Atom("top", ("b3",))}
    with pytest.raises(PlanFormatError, match=r"^line 1: expected a list"):
        read_state_list("top 3", TASK)


def test_the_plugin_hook_reads_plans():
    assert Sct().parse_plan("<FINAL>[[unstack, 3, 7, 0], [stack, 3, 4, 0]]</FINAL>", TASK) == EXPECTED
    assert Sct().parse_plan("(unstack b3 b7 r0)\n(stack b3 b4 r0)") == EXPECTED


@settings(max_examples=300, deadline=None)
@given(text=st.text(alphabet="[](),;:'\" \n<>/FINALabc0137-", max_size=120))
def test_any_text_gives_a_plan_or_plan_format_error(text):
    for task in (None, TASK):
        try:
            plan = read_plan(text, task)
        except PlanFormatError as exc:
            assert str(exc).startswith("line ")
        else:
            assert all(step.name and step.name == step.name.strip().lower() for step in plan)
        try:
            read_state_list(text, task)
        except PlanFormatError as exc:
            assert str(exc).startswith("line ")
