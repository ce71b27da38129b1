#!/usr/bin/env bash
# Copy the finished result records of a run folder into the published ones:
#
#   bash scripts/publish_records.sh RUNS [BOARD]
#
# RUNS/<variant>/<dataset>-<preset>/seed-<n>.json becomes BOARD/results/<variant>--<dataset>-<preset>--seed-<n>.json
# (BOARD defaults to leaderboard); then rebuild the tables with
# `mvbench report leaderboard/results/*.json --out leaderboard`, which rejects what is not pinned.
set -euo pipefail
if [[ $# -lt 1 || ! -d $1 ]]; then
    echo "usage: bash scripts/publish_records.sh RUNS [BOARD] (RUNS: a run folder)" >&2
    exit 2
fi
source "$(dirname "$0")/reproduce_lib.sh" "$1" "$@"
publish_records
