"""The suites plugin: registration, reproducible builds, exports that validate, the CLI."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import pytest
from click.testing import CliRunner

from sct_cli.main import cli
from sct_pddl.plan_formats import read_state_list
from sct_sdk import Sct, Task, default_sct
from sct_sdk.errors import SctError
from sct_suites import build_suite, get_suite
from sct_suites.catalog import SUITES, domain_text
from sct_suites.export import SuiteWriter, list_term
from sct_suites.vocabulary import (
    FACTORY_FURNITURE, FACTORY_OBJECTS, HOUSEHOLD_FURNITURE, HOUSEHOLD_OBJECTS, LAB_FURNITURE, LAB_OBJECTS, pddl_name,
)

SUITE_NAMES = [s.name for s in SUITES]


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def build(tmp_path: Path, name: str, n: int, seed: int = 0, sub: str = "out", **options) -> Path:
    suite = get_suite(name)
    if options:
        suite = suite.with_options(**options)
    out = tmp_path / sub
    SuiteWriter(default_sct(), suite, out, seed).build(n)
    return out


def rows(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "suite.jsonl").read_text().splitlines()]


def test_vocabularies_are_the_papers_lists():
    objects = HOUSEHOLD_OBJECTS + FACTORY_OBJECTS + LAB_OBJECTS
    assert (len(HOUSEHOLD_OBJECTS), len(FACTORY_OBJECTS), len(LAB_OBJECTS)) == (130, 98, 90)
    assert len(objects) == 318 and len(set(objects)) == 299  # "over 300 objects" as listed
    assert len(HOUSEHOLD_FURNITURE + FACTORY_FURNITURE + LAB_FURNITURE) == 50
    assert HOUSEHOLD_OBJECTS[:3] == ("shoebox", "book", "towel") and LAB_OBJECTS[-1] == "enzymes"
    assert pddl_name("experiment bench") == "experiment-bench"


def test_plugin_registers_domains_suites_and_the_command(sct):
    assert {"blocksworld", "blocksworld-align", "reorganize-room", "machine-parts-assembly",
            "prepare-experiment"} <= set(sct.domain_sources.names())
    assert set(SUITE_NAMES) <= set(sct.suites.names()) and set(SUITE_NAMES) <= set(sct.problem_samplers.names())
    assert all(sct.domain_sources.get(name).text() == domain_text(f"{name}.pddl") for name in sct.domain_sources.names()
               if name in {f.removesuffix(".pddl") for s in SUITES for f in s.domain_files})
    align = sct.domain_sources.get("blocksworld-align").load_domain()
    assert set(align.actions) == {"pick-up", "put-down", "stack", "unstack", "rotate"}
    assert [p.name for p in align.actions["rotate"].parameters] == ["?b1", "?b2", "?t1", "?r1"]
    assert "suite" in cli.list_commands(None)


def test_a_suite_samples_problems_of_its_domain_only(sct):
    domain = sct.domain_sources.get("blocksworld").load_domain()
    problems = list(sct.problem_samplers.get("bw-hard").sample(domain, 4, seed=1))
    assert [p.name for p in problems] == [f"bw-hard-{i:04d}" for i in range(4)]
    other = sct.domain_sources.get("prepare-experiment").load_domain()
    with pytest.raises(SctError, match="samples problems of blocksworld, not of 'prepare-experiment'"):
        sct.problem_samplers.get("bw-hard").sample(other, 2)


@pytest.mark.parametrize("name", SUITE_NAMES)
def test_same_seed_same_files_other_seed_other_tasks(tmp_path, name):
    first, again = build(tmp_path, name, 8, sub="a"), build(tmp_path, name, 8, sub="b")
    other = build(tmp_path, name, 8, seed=1, sub="c")
    files = sorted(p.relative_to(first) for p in first.rglob("*") if p.is_file())
    assert len(files) == 1 + 1 + len(get_suite(name).domain_files) + 8 + 8
    for rel in files:
        assert (first / rel).read_bytes() == (again / rel).read_bytes(), rel
    assert [(r["init"], r["goal"]) for r in rows(first)] != [(r["init"], r["goal"]) for r in rows(other)]


@pytest.mark.parametrize("name", SUITE_NAMES)
def test_exported_files_and_list_format_validate(sct, tmp_path, name):
    out = build(tmp_path, name, 8)
    for row in rows(out):
        task = sct.load_task(out / row["domain_file"], out / row["problem_file"])
        plan = sct.parse_plan((out / row["plan_file"]).read_text(), task)
        assert len(plan) == row["optimal_length"]
        assert sct.validate(task, plan).success, row["id"]
        listed = sct.parse_plan(f"<FINAL>{row['plan']}</FINAL>", task)
        assert listed == plan
        assert read_state_list(row["init"], task) == task.problem.init
        assert read_state_list(row["goal"], task) == frozenset(task.problem.goal.positive)
        assert row["bucket"] == get_suite(name).buckets[row["index"] % 4].label or get_suite(name).distribution != "balanced"


def test_blocksworld_rows_use_the_papers_integers(tmp_path):
    row = rows(build(tmp_path, "bw-hard-unstack", 1))[0]
    assert row["plan"].startswith("[[unstack, ") and row["plan"].endswith(", 1, 0]]")  # last: put-down on table 1
    assert "[hand_free, 0]" in row["init"] and "[table, 1]" in row["init"]
    assert list_term("b17", "int") == "17" and list_term("lab-bench", "name") == "lab-bench"


def test_a_goal_the_list_format_cannot_hold_is_refused_not_cut(tmp_path):
    """A row's goal in the list format is the whole goal: a negative goal atom is an error."""
    from dataclasses import replace

    st = build_suite("bw-align", 1)[0]
    goal = st.task.problem.goal
    negative = replace(goal, negative=(goal.positive[0],), positive=goal.positive[1:])
    bad = replace(st, task=replace(st.task, problem=replace(st.task.problem, goal=negative)))
    writer = SuiteWriter(default_sct(), get_suite("bw-align"), tmp_path / "suite", 0)
    assert writer.row(st)["goal"].startswith("[[")
    with pytest.raises(SctError, match=f"task {st.id}: the list format holds a goal of positive atoms only; "
                                       f"this goal is .*\\(not {re.escape(str(goal.positive[0]))}\\)"):
        writer.row(bad)


def test_hard_suites_are_balanced_and_at_most_60(tmp_path):
    for name in ("bw-hard", "bw-hard-stack", "bw-hard-unstack", "bw-hard-reorder", "bw-align",
                 "prepare-experiment", "reorganize-room", "machine-parts-assembly"):
        tasks = build_suite(name, n=20, seed=5)
        assert Counter(t.bucket for t in tasks) == {"0-10": 5, "10-20": 5, "20-30": 5, "30+": 5}, name
        assert all(1 <= t.length <= 60 for t in tasks)
        assert all(get_suite(name).buckets[t.index % 4].contains(t.length) for t in tasks)
    families = Counter(t.task.family for t in build_suite("bw-hard", n=12))
    assert families == {"stack": 4, "unstack": 4, "reorder": 4}


def test_classic_lengths_center_on_ten_within_twenty():
    lengths = [t.length for t in build_suite("bw-classic", n=120, seed=2)]
    assert max(lengths) <= 20 and min(lengths) >= 1
    assert 8 <= sum(lengths) / len(lengths) <= 12
    middle = sum(6 <= x <= 14 for x in lengths)
    assert middle > sum(x < 6 or x > 14 for x in lengths)


def test_length_options_restrict_the_suite():
    tasks = build_suite("bw-hard-reorder", n=6, seed=0, bucket="30+")
    assert all(t.length >= 30 and t.bucket == "30+" for t in tasks)
    tasks = build_suite("reorganize-room", n=6, min_length=12, max_length=16)
    assert all(12 <= t.length <= 16 for t in tasks)
    with pytest.raises(SctError, match="cannot make tasks with optimal length in \\[100, 120\\]"):
        get_suite("bw-hard-stack").with_options(min_length=100, max_length=120)
    with pytest.raises(SctError, match="has no bucket '40-50'"):
        get_suite("bw-align").with_options(bucket="40-50")


def test_align_plans_rotate_once_per_aligned_goal():
    for t in build_suite("bw-align", n=12, seed=3):
        aligned = [a for a in t.task.problem.goal.positive if a.predicate == "aligned"]
        rotates = [s for s in t.task.plan if s.name == "rotate"]
        assert aligned and len(rotates) == len(aligned)
        assert (t.length - len(aligned)) % 2 == 0


@pytest.mark.parametrize("name,objects,furniture", [
    ("reorganize-room", HOUSEHOLD_OBJECTS, HOUSEHOLD_FURNITURE),
    ("machine-parts-assembly", FACTORY_OBJECTS, FACTORY_FURNITURE),
    ("prepare-experiment", LAB_OBJECTS, LAB_FURNITURE),
])
def test_unseen_suites_draw_objects_and_furniture_from_the_vocabulary(name, objects, furniture):
    words, tables = set(objects), {pddl_name(f) for f in furniture}
    seen = set()
    for t in build_suite(name, n=16, seed=4):
        init = t.task.problem.init
        kinds = {a.args[0] for a in init if a.predicate == "furniture"}
        things = set(t.task.problem.objects) - kinds - {"robot"}
        assert kinds <= tables and things <= words, t.id
        seen |= things
    assert len(seen) > 40  # the suites spread over the vocabulary


def test_resume_after_a_crash_gives_the_same_files(tmp_path):
    fresh = build(tmp_path, "bw-align", 6, sub="fresh")
    out = build(tmp_path, "bw-align", 4, sub="resumed")
    with open(out / "suite.jsonl", "ab") as f:
        f.write(b'{"id": "bw-align-0004", "ind')  # a record cut short by a crash
    report = SuiteWriter(default_sct(), get_suite("bw-align"), out, 0).build(6)
    assert report.reused == 4 and len(report.rows) == 6
    assert (out / "suite.jsonl").read_bytes() == (fresh / "suite.jsonl").read_bytes()
    with pytest.raises(SctError, match="already holds 6 tasks of this build; ask for --n 6 or more"):
        SuiteWriter(default_sct(), get_suite("bw-align"), out, 0).build(5)
    with pytest.raises(SctError, match="holds another build \\(bw-align, seed 0"):
        SuiteWriter(default_sct(), get_suite("bw-align"), out, seed=9).build(6)


# --- CLI -----------------------------------------------------------------------------------------
def test_cli_suite_list():
    result = run("suite", "list", "--json")
    assert result.exit_code == 0
    listed = {r["name"]: r for r in json.loads(result.output)}
    assert set(SUITE_NAMES) <= set(listed)
    assert listed["bw-align"]["domains"] == ["blocksworld-align"] and listed["bw-hard"]["default_n"] == 200


def test_cli_suite_build_writes_jsonl_png_and_summary(tmp_path):
    out = tmp_path / "mpa"
    result = CliRunner().invoke(
        cli, ["suite", "build", "machine-parts-assembly", "--n", "8", "--seed", "3", "--out", str(out), "--json"])
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["counts"] == {"0-10": 2, "10-20": 2, "20-30": 2, "30+": 2} and summary["n"] == 8
    assert (out / "distribution.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "machine-parts-assembly: 8 tasks" in result.stderr and "30+" in result.stderr
    assert len(rows(out)) == 8


def test_cli_build_resumes_and_extends(tmp_path):
    out = str(tmp_path / "room")
    assert run("suite", "build", "reorganize-room", "--n", "4", "--out", out).exit_code == 0
    result = CliRunner().invoke(cli, ["suite", "build", "reorganize-room", "--n", "6", "--out", out, "--json"])
    assert result.exit_code == 0
    assert json.loads(result.stdout)["reused"] == 4 and "(4 resumed)" in result.stderr
    assert [r["index"] for r in rows(Path(out))] == list(range(6))
    fresh = build(tmp_path, "reorganize-room", 6, sub="fresh")
    assert (fresh / "suite.jsonl").read_bytes() == (Path(out) / "suite.jsonl").read_bytes()


@pytest.mark.parametrize("args,message", [
    (["suite", "build", "bw-nope"], "error: unknown suite 'bw-nope' (available: bw-align, bw-classic"),
    (["suite", "build", "bw-hard-stack", "--min-length", "70"], "minimum length 70 is above maximum length 60"),
    (["suite", "build", "bw-hard-stack", "--min-length", "70", "--max-length", "90"],
     "cannot make tasks with optimal length in [70, 90]: its tasks have optimal lengths from 2 to 60"),
    (["suite", "build", "bw-hard-stack", "--min-length", "11", "--max-length", "11"],
     "found no stack task with optimal length in [11, 11] after 400 attempts"),
    (["suite", "build", "bw-hard", "--bucket", "99+"], "has no bucket '99+'"),
])
def test_cli_bad_input_exits_2_with_one_line(tmp_path, args, message):
    result = CliRunner().invoke(cli, [*args, "--out", str(tmp_path / "x")])
    assert result.exit_code == 2
    assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_cli_rejects_a_non_positive_n(tmp_path):
    result = run("suite", "build", "bw-hard", "--n", "0", "--out", str(tmp_path))
    assert result.exit_code == 2 and "--n" in result.output


@pytest.mark.slow
@pytest.mark.parametrize("name", SUITE_NAMES)
def test_full_200_task_suite_builds_balanced_and_validates(sct, tmp_path, name):
    out = build(tmp_path, name, 200)
    table = rows(out)
    assert len(table) == 200
    if get_suite(name).distribution == "balanced":
        assert Counter(r["bucket"] for r in table) == {"0-10": 50, "10-20": 50, "20-30": 50, "30+": 50}
    for row in table[::10]:
        task = sct.load_task(out / row["domain_file"], out / row["problem_file"])
        assert sct.validate(task, sct.parse_plan((out / row["plan_file"]).read_text(), task)).success


def test_bw_small_has_3_to_5_blocks_of_every_family_with_natural_lengths():
    from collections import Counter

    from sct_suites import get_suite

    tasks = list(get_suite("bw-small").tasks(60, 0))
    assert [t.task.family for t in tasks[:3]] == ["stack", "unstack", "reorder"]
    assert Counter(t.task.family for t in tasks) == {"stack": 20, "unstack": 20, "reorder": 20}
    for t in tasks:
        blocks = [o for o in t.task.problem.objects if o.startswith("b")]
        assert 3 <= len(blocks) <= 5 and 2 <= t.length <= 16 and t.length % 2 == 0
    assert len({t.length for t in tasks}) >= 5  # lengths are not aimed at a target


def test_bw_small_gather_builds_one_tower_from_random_towers_with_certified_optimal_plans():
    sct = Sct()
    domain = sct.domain_sources.get("blocksworld").load_domain()
    tasks = list(get_suite("bw-small-gather").tasks(40, 0))
    for t in tasks:
        problem = t.task.problem
        blocks = [o for o in problem.objects if o.startswith("b")]
        on_table = {a.args[0] for a in problem.init if a.predicate == "on-table"}
        goal_table = [a for a in problem.goal.literals() if a.startswith("(on-table")]
        assert t.task.family == "gather" and 3 <= len(blocks) <= 5
        assert on_table != set(blocks)  # not a stack task: some block starts on another
        assert len(goal_table) == 1  # one tower
        assert sct.validate(Task(domain, problem), t.task.plan).success and len(t.task.plan) == t.length
    for t in tasks[:12]:  # the plans are optimal: A* with an admissible heuristic finds none shorter
        assert len(sct.solve(Task(domain, t.task.problem), "astar", optimal=True).plan) == t.length
    assert len({t.length for t in tasks}) >= 4
