#!/usr/bin/env bash
# The demo of `make demo`: make a tiny dataset, then show, verify and preview it.
# Rerunning it resumes (verifies and keeps) what is already there.
set -euo pipefail
dir=${1:?usage: demo.sh DIR}
mvgen=.venv/bin/mvgen
mkdir -p "$dir"
echo "== recipes"; $mvgen list
echo "== make (tiny)"
$mvgen make tests.generators.toy_recipe:Toy --preset tiny --out "$dir/toy-tiny"
echo "== info"; $mvgen info "$dir/toy-tiny"
echo "== verify"; $mvgen verify "$dir/toy-tiny"
echo "== preview"; $mvgen preview "$dir/toy-tiny" --out "$dir/toy-tiny.png"
