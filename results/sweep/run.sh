#!/bin/sh
# The sweep of the 9 shipped and 20 generated book scenes (2 seeds, alphas 1 and 10, equal CHOMP
# iterations as the restart budget) through both executors, then the case-by-case comparison.
# Run from the repository's root with the .venv active (make test sets it up).
set -e
S="book_01,book_02,book_03,book_04,book_05,book_06,book_07,book_08,book_09"
for f in results/book_generated/scenes/*.yaml; do S="$S,$f"; done
for ex in local ray; do
  pregrasp bench book --scenes "$S" --seeds 2 --alphas 1,10 --budget iterations --executor $ex \
    --jobs 2 --out results/sweep/$ex --ompl-log results/sweep/$ex/ompl
done
pregrasp bench diff results/sweep/local/results.jsonl results/sweep/ray/results.jsonl > results/sweep/diff.txt
