#!/usr/bin/env bash
# The reproduction grid of the thesis' chapter 3 (issue #9) at the `small` preset with 3 seeds, then
# the leaderboard: the analogues of Tables 3.1-3.4, Fig. 3.2 (error against context size) and
# Table 3.11 (clustering of CNP task representations).
#
#   bash scripts/reproduce_chapter3.sh [RUNS [BOARD]] [-- extra mvbench run flags, e.g. --device cuda]
#
# RUNS (default runs/chapter3) holds the records, checkpoints and one log per run, BOARD (default
# leaderboard) the tables. Resumable: rerun the same command after an interruption; finished runs
# are kept (a record's --steps must match), and so are the published ones in BOARD/results (copied
# into RUNS first: on a fresh clone the grid goes on from what was committed), interrupted ones
# continue from their last checkpoint with the same result, missing datasets are generated first.
# `scripts/published_records.py publish RUNS` copies finished records into BOARD/results. 66
# runs (22 configurations x 3 seeds), seed 0 of every configuration first, so that one seed of
# every table exists early.
# Environment: JOBS (runs at once, default 2, each on THREADS torch threads, default 1: two
# single-threaded runs make better use of 2 cores than one run on both), SEEDS (default 0 1 2),
# DATASETS (the tables to run and their order, default "distractor shapenet1d shapenet2d pascal1d")
# and the step counts below. See benchmarks/PERF.md for what a run costs.
set -euo pipefail
source "$(dirname "$0")/reproduce_lib.sh" runs/chapter3 "$@"
threads=${THREADS:-1}
seeds=${SEEDS:-0 1 2}
datasets=${DATASETS:-distractor shapenet1d shapenet2d pascal1d}

# Training steps per (method, dataset), overridable from the environment (e.g. CNP_SHAPENET2D=2000).
# Sized from `mvbench perf --case grid` scaled to a quiet 2-core VM (benchmarks/PERF.md): about 15
# minutes per run with validation and the final evaluation, so about 20 with the machine +-25 %.
# Variants of one table train the same number of steps.
CNP_DISTRACTOR=${CNP_DISTRACTOR:-900}
MAML_DISTRACTOR=${MAML_DISTRACTOR:-700}
CNP_SHAPENET1D=${CNP_SHAPENET1D:-900}
MAML_SHAPENET1D=${MAML_SHAPENET1D:-700}
CNP_SHAPENET2D=${CNP_SHAPENET2D:-4500}
MAML_SHAPENET2D=${MAML_SHAPENET2D:-2700}
CNP_PASCAL1D=${CNP_PASCAL1D:-650}
MAML_PASCAL1D=${MAML_PASCAL1D:-650}

for dataset in $datasets; do
    case $dataset in
        distractor | shapenet1d | shapenet2d | pascal1d) ;;
        *) echo "DATASETS: unknown dataset '$dataset' (distractor, shapenet1d, shapenet2d, pascal1d)" >&2; exit 2 ;;
    esac
done
mkdir -p "$runs"
# shellcheck disable=SC2086
ensure_datasets $datasets
for dataset in $datasets; do restore_records "$dataset-small"; done

run() {  # run DATASET STEPS mvbench-run-args...: one seed ($seed), in the background, $jobs at once
    local dataset=$1 steps=$2
    shift 2
    local name
    name=$(printf '%s' "$dataset $* seed-$seed" | sed -e 's/--method //; s/--hparam //g; s/--//g' | tr ' ' '_')
    echo "== $dataset: $* ($steps steps, seed $seed)"
    start_job "$runs/$name.log" "$mvbench" run --dataset "$dataset" --preset small --seeds "$seed" \
        --steps "$steps" --out "$runs" --threads "$threads" --resume --quiet "$@" ${extra[@]+"${extra[@]}"}
}

distractor() {  # Table 3.1, Fig. 3.2a, Table 3.11: max + FCL < max < mean with DA in the thesis
    for aggregator in mean max; do
        run distractor $CNP_DISTRACTOR --method cnp --hparam aggregator=$aggregator --da
    done
    run distractor $CNP_DISTRACTOR --method cnp --hparam aggregator=max --hparam fcl_weight=1 --da
    run distractor $MAML_DISTRACTOR --method maml --da
}

shapenet1d() {  # Table 3.3, without and with DA: CNP (CA) and CNP (max) below MAML; DA helps all
    local da aggregator
    for da in "" --da; do
        for aggregator in mean max ca ba; do
            run shapenet1d $CNP_SHAPENET1D --method cnp --hparam aggregator=$aggregator $da
        done
        run shapenet1d $MAML_SHAPENET1D --method maml $da
    done
}

shapenet2d() {  # Table 3.4, Fig. 3.2b, without augmentation and with DR: DR far below none
    local dr  # the thesis' Table 3.4 and Fig. 3.2b are CNP (CA); its MAML has no ShapeNet2D row
    for dr in "" --dr; do
        run shapenet2d $CNP_SHAPENET2D --method cnp --hparam aggregator=ca $dr
        run shapenet2d $MAML_SHAPENET2D --method maml $dr
    done
}

pascal1d() {  # Table 3.2, without and with MR (the thesis' CNP there is the original: mean)
    local mr
    for mr in "" --mr; do
        run pascal1d $CNP_PASCAL1D --method cnp --hparam aggregator=mean $mr
        run pascal1d $MAML_PASCAL1D --method maml $mr
    done
}

for seed in $seeds; do
    for dataset in $datasets; do "$dataset"; done
done
wait_jobs
"$mvbench" report "$runs" --out "$board"
