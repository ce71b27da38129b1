#!/usr/bin/env bash
# The reproduction grid of the thesis' chapter 3 (issue #9) at the `small` preset with 3 seeds, then
# the leaderboard: the analogues of Tables 3.1-3.4, Fig. 3.2 (error against context size) and
# Table 3.11 (clustering of CNP task representations).
#
#   bash scripts/reproduce_chapter3.sh [RUNS [BOARD]] [-- extra mvbench run flags, e.g. --device cuda]
#
# RUNS (default runs/chapter3) holds the records and checkpoints, BOARD (default leaderboard) the
# tables. Resumable: rerun the same command after an interruption; finished runs are kept (a
# record's --steps must match), interrupted ones continue from their last checkpoint with the same
# result, missing datasets are generated first. 66 runs of about 15 minutes: some 17 hours on a
# quiet 2-core machine, plus about 10 minutes to generate the four small datasets.
set -euo pipefail
source "$(dirname "$0")/reproduce_args.sh" runs/chapter3 "$@"
seeds=0,1,2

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

run() {  # run DATASET STEPS mvbench-run-args...
    local dataset=$1 steps=$2
    shift 2
    echo "== $dataset: $* ($steps steps, seeds $seeds)"
    "$mvbench" run --dataset "$dataset" --preset small --seeds "$seeds" --steps "$steps" --out "$runs" \
        --resume --quiet "$@" ${extra[@]+"${extra[@]}"}
}

# Distractor with DA (Table 3.1, Fig. 3.2a, Table 3.11): max + FCL < max < mean in the thesis
for aggregator in mean max; do
    run distractor $CNP_DISTRACTOR --method cnp --hparam aggregator=$aggregator --da
done
run distractor $CNP_DISTRACTOR --method cnp --hparam aggregator=max --hparam fcl_weight=1 --da
run distractor $MAML_DISTRACTOR --method maml --da

# ShapeNet1D without and with DA (Table 3.3): CNP (CA) and CNP (max) below MAML; DA helps all
for da in "" --da; do
    for aggregator in mean max ca ba; do
        run shapenet1d $CNP_SHAPENET1D --method cnp --hparam aggregator=$aggregator $da
    done
    run shapenet1d $MAML_SHAPENET1D --method maml $da
done

# ShapeNet2D without augmentation and with DR (Table 3.4, Fig. 3.2b): DR far below none
for dr in "" --dr; do
    run shapenet2d $CNP_SHAPENET2D --method cnp --hparam aggregator=max $dr
    run shapenet2d $MAML_SHAPENET2D --method maml $dr
done

# Pascal1D without and with MR (Table 3.2; the thesis' CNP there is the original, mean aggregation)
for mr in "" --mr; do
    run pascal1d $CNP_PASCAL1D --method cnp --hparam aggregator=mean $mr
    run pascal1d $MAML_PASCAL1D --method maml $mr
done

"$mvbench" report "$runs" --out "$board"
