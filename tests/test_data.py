"""The dataset builder: the paper's mix, chat rows that validate, no duplicates, the files, the CLI."""

from __future__ import annotations

import json
import re
from collections import Counter
from dataclasses import replace
from pathlib import Path

import pytest
from click.testing import CliRunner
from sct_cli.main import cli
from sct_data import (
    PAPER_MIX,
    BuildConfig,
    Mix,
    MixEntry,
    build_dataset,
    load_dataset,
    problem_key,
    single_domain_mix,
)
from sct_data.builder import DatasetBuilder
from sct_suites import get_suite

from sct_sdk import Sct, create_plugin_manager, hookimpl
from sct_sdk.errors import SctError
from sct_sdk.listformat import extract_final
from sct_sdk.model import Task
from sct_sdk.prompts import EVALUATION_SYSTEM_PROMPT, evaluation_messages


def small_mix(train: int = 36) -> Mix:
    return PAPER_MIX.scaled(train)


@pytest.fixture(scope="module")
def built(tmp_path_factory, sct) -> Path:
    out = tmp_path_factory.mktemp("data") / "paper-small"
    build_dataset(sct, out, BuildConfig(mix=small_mix()), workers=1)
    return out


def read_rows(out: Path) -> list[dict]:
    rows = []
    for split in ("train", "held_out"):
        path = out / f"{split}.jsonl"
        if path.exists():
            rows += [json.loads(line) for line in path.read_text().splitlines()]
    return rows


def test_paper_mix_has_the_papers_counts():
    counts = {e.name: (e.train, e.held_out) for e in PAPER_MIX.entries}
    assert counts == {"hard": (3048, 340), "reorder": (2038, 227), "align": (719, 80)}
    # the paper's per-type counts sum to 5,805 (it states 5,807 in total)
    assert PAPER_MIX.train == 5805 and PAPER_MIX.held_out == 647
    assert PAPER_MIX.scaled(5805) == PAPER_MIX
    hard = PAPER_MIX.entry("hard")
    assert Counter(hard.bucket_label(i) for i in range(100)) == {"0-10": 60, "10-20": 20, "20-30": 10, "30+": 10}
    split = PAPER_MIX.split_of(hard)
    assert Counter(split.values()) == {"train": 3048, "held_out": 340}
    scaled = PAPER_MIX.scaled(100, held_out_ratio=0.2)
    assert [e.train for e in scaled.entries] == [53, 35, 12]
    assert [e.held_out for e in scaled.entries] == [13, 9, 3]


def test_rows_are_chat_examples_that_validate(built, sct):
    rows = read_rows(built)
    mix = small_mix()
    assert len(rows) == mix.train + mix.held_out
    assert Counter(r["split"] for r in rows) == {"train": mix.train, "held_out": mix.held_out}
    domains = {d: sct.domain_sources.get(d).load_domain() for d in ("blocksworld", "blocksworld-align")}
    for row in rows:
        domain = domains[row["domain"]]
        task = Task(domain, sct.parse_problem(row["problem_pddl"], domain))
        system, user, assistant = row["messages"]
        assert (system["role"], user["role"], assistant["role"]) == ("system", "user", "assistant")
        assert system["content"] == EVALUATION_SYSTEM_PROMPT
        assert user["content"] == evaluation_messages(task)[1]["content"]
        assert extract_final(assistant["content"]) == row["plan"]
        plan = sct.parse_plan(f"<FINAL>{row['plan']}</FINAL>", task)
        assert sct.validate(task, plan).success
        assert len(plan) == row["plan_length"] >= row["optimal_length"]
        assert row["plan_optimal"] == (row["plan_length"] == row["optimal_length"])
        assert row["plan_source"] == "planner" or row["plan_length"] == row["optimal_length"]
        if row["optimal_length"] <= 10:  # the certificate against an optimal planner
            assert len(sct.solve(task, planner="astar", optimal=True).plan) == row["optimal_length"], row["id"]
        assert assistant["content"].endswith(f"<FINAL>{row['plan']}</FINAL>")
        assert len(assistant["content"]) > 3 * len(row["plan"])  # the symbolic CoT comes first


def test_no_problem_repeats_within_or_across_splits_or_an_evaluation_suite(built, sct):
    rows = read_rows(built)
    keys = [problem_key(sct.parse_problem(r["problem_pddl"], sct.domain_sources.get(r["domain"]).load_domain()))
            for r in rows]
    assert len(set(keys)) == len(keys)
    evaluation = {problem_key(t.task.problem) for name in ("bw-hard", "bw-hard-stack", "bw-hard-unstack",
                                                           "bw-hard-reorder", "bw-align", "bw-classic")
                  for t in get_suite(name).tasks(None, 0)}
    assert not evaluation & set(keys)
    log = [json.loads(line) for line in (built / "log.jsonl").read_text().splitlines()]
    assert any(r["id"].startswith("example/") and r["attempt"] > 0 for r in log)  # some draws were replaced


def test_datasets_reads_jsonl_and_parquet(built):
    rows = [r for r in read_rows(built) if r["split"] == "train"]
    for fmt in ("jsonl", "parquet"):
        ds = load_dataset(built, format=fmt)
        assert set(ds) == {"train", "held_out"}
        assert ds["train"]["id"] == [r["id"] for r in rows]
        assert ds["train"][0]["messages"] == rows[0]["messages"]
        for column in ("suite", "domain", "init", "goal", "optimal_length", "bucket", "problem_pddl"):
            assert column in ds["train"].column_names
    import datasets

    direct = datasets.load_dataset("json", data_files=str(built / "train.jsonl"))["train"]
    assert direct["optimal_length"] == [r["optimal_length"] for r in rows]
    assert (built / "distribution.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_plan_only_targets_and_same_dataset_with_two_workers(tmp_path, built, sct):
    config = BuildConfig(mix=small_mix(), cot="none")
    build_dataset(sct, tmp_path / "a", config, workers=2)
    rows = read_rows(tmp_path / "a")
    # the target writes Blocksworld objects as the paper's integers (b3 -> 3); the plan column keeps PDDL names
    numbered = {r["id"]: re.sub(r"[a-z](\d+)", r"\1", r["plan"]) for r in rows}
    assert all(r["messages"][2]["content"] == f"<FINAL>{numbered[r['id']]}</FINAL>" for r in rows)
    symbolic = {r["id"]: r for r in read_rows(built)}
    assert [r["id"] for r in rows] == list(symbolic)
    assert all(r["problem_pddl"] == symbolic[r["id"]]["problem_pddl"] for r in rows)
    build_dataset(sct, tmp_path / "b", BuildConfig(mix=small_mix()), workers=2)
    assert (tmp_path / "b" / "train.jsonl").read_bytes() == (built / "train.jsonl").read_bytes()


def test_duplicates_are_drawn_again_and_an_exhausted_range_is_reported(tmp_path, sct):
    # 2-action stack tasks: the only problems are "b2 on b3" and "b3 on b2"
    few = Mix("tiny", (MixEntry("stack2", train=2, held_out=0, suite="bw-hard-stack", max_length=2),), exclude=())
    result = build_dataset(sct, tmp_path / "ok", BuildConfig(mix=few, cot="none"))
    assert sorted(r["goal"] for r in result.rows) == ["[[above, b2, b3], [hand_free, r0], [on-table, b3, t1], [top, b2]]",
                                                      "[[above, b3, b2], [hand_free, r0], [on-table, b2, t1], [top, b3]]"]
    three = replace(few, entries=(replace(few.entries[0], train=3),))
    with pytest.raises(SctError, match="draws in a row repeat problems"):
        build_dataset(sct, tmp_path / "full", BuildConfig(mix=three, cot="none"))


def test_a_folder_keeps_its_build(tmp_path, sct):
    build_dataset(sct, tmp_path, BuildConfig(mix=small_mix(8), cot="none"))
    with pytest.raises(SctError, match="holds a build with other options"):
        DatasetBuilder(sct, BuildConfig(mix=small_mix(9), cot="none"), tmp_path).build()


def run(*args: str):
    return CliRunner().invoke(cli, list(args))


def test_cli_builds_with_a_summary(tmp_path):
    result = run("data", "build", "--n", "12", "--workers", "1", "--cot", "symbol-only", "--out", str(tmp_path),
                 "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    assert (summary["train"], summary["held_out"]) == (12, 1)
    assert sum(c["total"] for c in summary["counts"].values()) == 13
    assert set(summary["files"]) == {"train.jsonl", "train.parquet", "held_out.jsonl", "held_out.parquet",
                                     "distribution.png"}
    again = run("data", "build", "--n", "12", "--workers", "1", "--cot", "symbol-only", "--out", str(tmp_path),
                "--json")
    assert json.loads(again.stdout)["resumed_records"] > 0
    assert (tmp_path / "train.jsonl").read_text().count("\n") == 12


@pytest.mark.parametrize("args, message", [
    (["--domain", "no-such-domain"], "unknown domain 'no-such-domain'"),
    (["--domain", "blocksworld", "--min-length", "70"], "impossible length target"),
    (["--domain", "blocksworld", "--sampler", "random-walk", "--min-length", "30", "--max-length", "40",
      "--buckets", "0:0:0:1", "--problem", "SEED3"], "longest optimal plan"),
    (["--cot", "llm"], "needs a language model"),
    (["--executor", "ray", "--workers", "0"], "--workers"),
    (["--buckets", "6:2:1"], "four weights"),
])
def test_cli_bad_input_exits_2(tmp_path, args, message):
    seed = tmp_path / "seed3.pddl"
    seed.write_text("(define (problem three) (:domain blocksworld) (:objects b2 b3 b4 r0 t1)"
                    " (:init (obj b2) (obj b3) (obj b4) (robot r0) (table t1) (hand_free r0) (on-table b2 t1)"
                    " (on-table b3 t1) (on-table b4 t1) (top b2) (top b3) (top b4))"
                    " (:goal (and (above b2 b3))))")
    args = [str(seed) if a == "SEED3" else a for a in args]
    result = run("data", "build", "--n", "4", "--out", str(tmp_path / "out"), *args)
    assert result.exit_code == 2, result.output
    assert message in result.output


def test_cli_refuses_an_unknown_cot_writer_listing_the_registered_ones(tmp_path):
    result = run("data", "build", "--n", "4", "--cot", "haiku", "--out", str(tmp_path / "out"))
    assert result.exit_code == 2
    assert result.stderr == ("error: unknown CoT writer 'haiku' (available: compact, llm, symbol-only, symbolic, "
                             "none, tool-critique)\n")
    assert not (tmp_path / "out").exists()


def test_a_plugins_cot_writer_is_a_cot_value(tmp_path):
    from sct_data import cot_names

    from sct_sdk.listformat import format_plan

    class Terse:
        name = "terse"

        def write(self, task, plan, trace=None):
            return f"{len(plan)} steps.\n<FINAL>{format_plan(plan)}</FINAL>"

    class Plugin:
        @hookimpl
        def sct_register_cot_writers(self, register):
            register(Terse())

    sct = Sct(create_plugin_manager(plugins=[Plugin()]))
    assert cot_names(sct) == ("compact", "llm", "symbol-only", "symbolic", "terse", "none", "tool-critique")
    mix = replace(single_domain_mix(sct, domain="blocksworld", n=3, max_length=4), exclude=())
    rows = build_dataset(sct, tmp_path, BuildConfig(mix=mix, cot="terse"), workers=2).rows  # forked workers
    assert len(rows) == 3 and {row["cot"] for row in rows} == {"terse"}
    for row in rows:
        assert row["messages"][-1] == {"role": "assistant",
                                       "content": f"{row['plan_length']} steps.\n<FINAL>{row['plan']}</FINAL>"}


def test_public_names_resolve():
    import sct_data

    for name in sct_data.__all__:
        assert getattr(sct_data, name) is not None
    assert set(sct_data.__all__) == {*sct_data._EXPORTS, "build_dataset"}


def test_training_problems_may_repeat_each_other_but_never_a_held_out_one(tmp_path, sct):
    # 2-action stacks have two problems: one is held out, so training can only repeat the other
    few = Mix("tiny", (MixEntry("stack2", train=3, held_out=1, suite="bw-hard-stack", max_length=2),), exclude=())
    result = build_dataset(sct, tmp_path / "repeats", BuildConfig(mix=few, cot="none", repeats=True))
    held = [r["goal"] for r in result.rows if r["split"] == "held_out"]
    train = [r["goal"] for r in result.rows if r["split"] == "train"]
    assert len(held) == 1 and len(train) == 3 and set(train) == set(train[:1]) and held[0] not in train
    with pytest.raises(SctError, match="draws in a row repeat problems"):  # without repeats there is no third
        build_dataset(sct, tmp_path / "unique", BuildConfig(mix=few, cot="none"))


def test_held_out_tasks_take_their_draws_first():
    from sct_data.schedule import acceptance_order

    mix = Mix("m", (MixEntry("a", train=6, held_out=2, suite="bw-small"), MixEntry("b", train=2, held_out=1,
                                                                                  suite="bw-small")), exclude=())
    order = [(entry.name, index) for entry, index in acceptance_order(mix)]
    splits = {e.name: mix.split_of(e) for e in mix.entries}
    assert [splits[e][i] for e, i in order] == ["held_out"] * 2 + ["train"] * 6 + ["held_out"] + ["train"] * 2
    assert sorted(order) == sorted((e.name, i) for e in mix.entries for i in range(e.total))


def test_natural_lengths_keep_the_families_share_of_the_held_out_split(tmp_path, sct):
    from sct_data import single_domain_mix

    mix = single_domain_mix(sct, domain="blocksworld", n=60, held_out=0.5, weights=(1, 0, 0, 0), max_length=16,
                            suite="bw-small", distribution="natural")
    rows = build_dataset(sct, tmp_path / "small", BuildConfig(mix=mix, cot="none", suboptimal=0, repeats=True),
                         workers=1).rows
    held = Counter(r["family"] for r in rows if r["split"] == "held_out")
    assert sum(held.values()) == 60 and set(held) == {"stack", "unstack", "reorder"} and min(held.values()) >= 10
    assert {r["plan_source"] for r in rows} == {"optimal"} and all(2 <= r["optimal_length"] <= 16 for r in rows)
    with pytest.raises(SctError, match="no suite 'bw-hard-align' draws problems of domain 'blocksworld'"):
        single_domain_mix(sct, domain="blocksworld", n=6, suite="bw-hard-align")


def test_plugins_for_fresh_workers_must_be_registered_on_the_builders_instance(tmp_path, sct):
    from sct_data import single_domain_mix

    mix = single_domain_mix(sct, domain="blocksworld", n=4, max_length=6)
    config = BuildConfig(mix=mix, cot="none", plugins=("tests.lifted_reference",))
    with pytest.raises(SctError, match=r"BuildConfig.plugins: tests.lifted_reference not registered on the Sct "
                                       r"that builds the data; make it with Sct\(create_plugin_manager\(plugins=\[\.\.\.\]\)\)"):
        build_dataset(sct, tmp_path / "data", config, workers=1)
    assert not (tmp_path / "data").exists()  # refused before the folder is claimed
