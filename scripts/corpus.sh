#!/usr/bin/env bash
# The planning and data pipeline on the IPC corpus (`make corpus`; the main job is `sct run`).
# 1. conformance: parse, ground, solve and validate every problem of the IPC corpus, of its ADL
#    part (../shared/corpus/ipc-adl) and of our derived-predicate set (corpus/adl-derived);
# 2. the paper's six evaluation suites, with certified optimal plan lengths;
# 3. the paper's training mix with symbolic chain-of-thought (JSONL + Parquet).
# Every stage writes under runs/ as it goes and resumes from what is there.
set -euo pipefail
BIN=${BIN:-.venv/bin}
CORPUS=${CORPUS:-../shared/corpus/ipc}
ADL_CORPUS=${ADL_CORPUS:-$(dirname "$CORPUS")/ipc-adl}
OUT=${OUT:-runs}

if [ -f "$CORPUS/manifest.json" ]; then
  "$BIN/sct" conformance "$CORPUS" --timeout 10 --out "$OUT/conformance.jsonl"
else
  echo "no corpus at $CORPUS (set CORPUS=...): conformance skipped" >&2
fi
for adl in "$ADL_CORPUS" corpus/adl-derived; do
  if [ -f "$adl/manifest.json" ]; then
    "$BIN/sct" conformance "$adl" --timeout 30 --out "$OUT/conformance-$(basename "$adl").jsonl"
  else
    echo "no corpus at $adl: its conformance skipped" >&2
  fi
done
for suite in bw-classic bw-hard bw-align prepare-experiment reorganize-room machine-parts-assembly; do
  "$BIN/sct" suite build "$suite" --out "$OUT/suites/$suite"
done
"$BIN/sct" data build --cot symbolic --out "$OUT/data/paper-mix"
