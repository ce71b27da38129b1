#!/usr/bin/env bash
# The demo of `make demo`: the object library, a tiny Distractor dataset (made, inspected,
# verified, previewed), the context-mean baseline on it and the leaderboard table.
# Rerunning it verifies and keeps what is already there.
set -euo pipefail
dir=${1:?usage: demo.sh DIR}
mvgen=.venv/bin/mvgen
mvbench=.venv/bin/mvbench
home=${MVSUITE_HOME:-$HOME/.cache/mvsuite}
data="$home/datasets/distractor-tiny"
mkdir -p "$dir"
echo "== recipes";                 $mvgen list
echo "== object library";          $mvgen assets preview --category chair --n 16 --out "$dir/chairs.png"
echo "== make distractor (tiny)";  $mvgen make distractor --preset tiny
echo "== info";                    $mvgen info "$data"
echo "== verify";                  $mvgen verify "$data"
echo "== preview";                 $mvgen preview "$data" --out "$dir/distractor-tiny.png"
echo "== baseline";                $mvbench run --method context-mean --dataset distractor --preset tiny \
                                     --seeds 0,1,2 --out "$dir/runs" --resume --quiet
echo "== leaderboard";             $mvbench report "$dir/runs" --out "$dir/leaderboard"
sed -n '/^## /,$p' "$dir/leaderboard/README.md"
echo "== done: pictures and tables in $dir"
