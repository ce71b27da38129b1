# Sourced by the reproduce_chapter*.sh scripts: their shared command line,
#   [RUNS [BOARD]] [-- extra mvbench run flags]
# Sets runs (default: $1 of the `source` line), board (default leaderboard), extra (an array) and
# mvbench (default .venv/bin/mvbench, or $MVBENCH).
runs=$1
shift
board=leaderboard
if [[ $# -gt 0 && $1 != -- ]]; then runs=$1; shift; fi
if [[ $# -gt 0 && $1 != -- ]]; then board=$1; shift; fi
if [[ $# -gt 0 && $1 == -- ]]; then shift; fi
extra=("$@")
mvbench=${MVBENCH:-.venv/bin/mvbench}
