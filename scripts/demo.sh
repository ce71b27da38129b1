#!/usr/bin/env bash
# The demo of `make demo`: the toolkit's headline on a small built-in default. It makes the
# Occlusion-MCMS dataset (five objects dropped and settled, the queried one 5-20% occluded),
# inspects and previews it, exports it to BOP, trains and evaluates GAML on it, and prints the
# leaderboard rows. Then the chapter-3 pipeline on a tiny Distractor set. Rerunning it verifies and
# keeps what is already there.
set -euo pipefail
dir=${1:?usage: demo.sh DIR}
mvgen=.venv/bin/mvgen
mvbench=.venv/bin/mvbench
home=${MVSUITE_HOME:-$HOME/.cache/mvsuite}
mcms="$home/datasets/mcms-occlusion-tiny"
distractor="$home/datasets/distractor-tiny"
mkdir -p "$dir"
echo "== recipes";                   $mvgen list
echo "== make mcms --occlusion 0.2"; $mvgen make mcms --occlusion 0.2 --preset tiny
echo "== info";                      $mvgen info "$mcms"
echo "== verify";                    $mvgen verify "$mcms"
echo "== preview";                   $mvgen preview "$mcms" --out "$dir/mcms-occlusion-tiny.png"
echo "== export bop";                rm -rf "$dir/bop" && $mvgen export bop "$mcms" --out "$dir/bop" --quiet
echo "== gaml (a smoke run: the tiny preset has 2 training objects per category and 60 steps, so its"
echo "   numbers show the pipeline working end to end, not a result; see leaderboard/chapter4.md)"
$mvbench run --method gaml --out "$dir/runs" --resume --quiet
echo "== make distractor (tiny)";    $mvgen make distractor --preset tiny
echo "== preview";                   $mvgen preview "$distractor" --out "$dir/distractor-tiny.png"
echo "== baseline";                  $mvbench run --method context-mean --dataset distractor --preset tiny \
                                       --seeds 0,1,2 --out "$dir/runs" --resume --quiet
echo "== leaderboard";               $mvbench report "$dir/runs" --out "$dir/leaderboard"
sed -n '/^## /,$p' "$dir/leaderboard/README.md"
echo "== done: pictures, the BOP export and the tables in $dir"
