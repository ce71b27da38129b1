# Sourced by the reproduce_chapter*.sh scripts: their shared command line and job control.
#
# Command line: [RUNS [BOARD]] [-- extra mvbench run flags]. Sets runs (default: $1 of the `source`
# line), board (default leaderboard), extra (an array), mvbench (default .venv/bin/mvbench, or
# $MVBENCH), python (default .venv/bin/python, or $PYTHON) and jobs ($JOBS, default 2: runs at once).
runs=$1
shift
board=leaderboard
if [[ $# -gt 0 && $1 != -- ]]; then runs=$1; shift; fi
if [[ $# -gt 0 && $1 != -- ]]; then board=$1; shift; fi
if [[ $# -gt 0 && $1 == -- ]]; then shift; fi
extra=("$@")
mvbench=${MVBENCH:-.venv/bin/mvbench}
python=${PYTHON:-.venv/bin/python}
jobs=${JOBS:-2}
pids=()

# ensure_datasets NAME...: generate the missing small ones first, one at a time (runs side by side
# must not both generate one).
ensure_datasets() {
    local dataset
    for dataset in "$@"; do
        "$python" -c "import sys; from benchmarks.registry import DATASETS; from benchmarks.runner import \
ensure_dataset; ensure_dataset(DATASETS.get(sys.argv[1]), 'small')" "$dataset"
    done
}

start_job() {  # start_job LOG command...: in the background, once fewer than $jobs are running
    local log=$1
    shift
    while [[ $(jobs -rp | wc -l) -ge $jobs ]]; do sleep 2; done
    "$@" >"$log" 2>&1 &
    pids+=($!)
}

wait_jobs() {  # wait for every job start_job started; fails if any of them failed
    local pid failed=0
    for pid in ${pids[@]+"${pids[@]}"}; do wait "$pid" || failed=1; done
    pids=()
    if [[ $failed != 0 ]]; then
        echo "some runs failed: see $runs/*.log" >&2
        return 1
    fi
}

# restore_records GLOB: the published records of datasets matching GLOB ("<dataset>-<preset>") that
# were made on the data pinned now, copied into $runs where missing (scripts/published_records.py).
restore_records() {
    "$python" scripts/published_records.py restore "$runs" --board "$board" --datasets "$1"
}
