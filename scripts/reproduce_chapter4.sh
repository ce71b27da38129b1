#!/usr/bin/env bash
# The 6D-pose reproduction of the thesis' chapter 4 (issue #10) at the `small` preset with 3 seeds,
# then the leaderboard: GAML, Vanilla-ML and ffb6d-lite on Occlusion-MCMS (Tables 4.3/4.6, per
# category and averaged), the k = 3 ablation of GAML's keypoint graph (Table 4.8), and the
# cross-dataset setting: trained on PBR-MCMS, tested on Occlusion-MCMS (Table 4.6; PBR=0 skips it).
#
#   bash scripts/reproduce_chapter4.sh [RUNS [BOARD]] [-- extra mvbench run flags, e.g. --device cuda]
#
# RUNS (default runs/chapter4) holds the records and checkpoints, BOARD (default leaderboard) the
# tables. Resumable: rerun the same command after an interruption; finished runs are kept (a
# record's --steps must match), and so are published ones made on the data pinned now; interrupted
# ones continue from their last checkpoint with the same result; a missing dataset is generated
# first (Occlusion-MCMS small: about 5 minutes on 2 cores, PBR-MCMS small: about 4). 21 runs of
# 5-10 minutes, two at a time: about 1 h 20-40 min in all on the Intel Xeon VM (17-18 minutes a
# run, about 3 hours in all, on the 2 GHz AMD EPYC VM of 2026-12-18).
# Environment: POSE_STEPS (default 1000: the registry's small default, which the published
# records ran), JOBS (runs at once, default 2: each pose run uses one torch thread, so two share a
# 2-core machine), PBR (default 1; 0 leaves out the PBR -> Occlusion runs).
set -euo pipefail
source "$(dirname "$0")/reproduce_lib.sh" runs/chapter4 "$@"
steps=${POSE_STEPS:-1000}
mkdir -p "$runs"

datasets=mcms-occlusion
if [[ ${PBR:-1} == 1 ]]; then datasets="mcms-occlusion mcms-pbr"; fi
ensure_datasets $datasets
restore_records "mcms-*-small"  # published runs on the pinned data are not run again

run() {  # run NAME mvbench-run-args...: one seed, in the background, at most $jobs at once
    local name=$1
    shift
    echo "== $name: $* ($steps steps)"
    start_job "$runs/$name.log" "$mvbench" run --preset small --steps "$steps" --out "$runs" --resume --quiet \
        "$@" ${extra[@]+"${extra[@]}"}
}

for seed in 0 1 2; do
    for method in gaml vanilla-ml ffb6d-lite; do
        run "$method-occlusion-$seed" --method $method --dataset mcms-occlusion --seeds $seed
    done
done
for seed in 0 1 2; do  # Table 4.8: k = 3 neighbours against the default k = 8
    run "gaml-k3-occlusion-$seed" --method gaml --hparam neighbours=3 --dataset mcms-occlusion --seeds $seed
done
if [[ ${PBR:-1} == 1 ]]; then
    for seed in 0 1 2; do  # Table 4.6: trained on PBR-MCMS, tested on Occlusion-MCMS
        for method in gaml vanilla-ml ffb6d-lite; do
            run "$method-pbr-occlusion-$seed" --method $method --dataset mcms-pbr \
                --eval-dataset mcms-occlusion --seeds $seed
        done
    done
fi
wait_jobs
"$mvbench" report "$runs" --out "$board"
