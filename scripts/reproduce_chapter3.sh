#!/usr/bin/env bash
# The chapter-3 grid (66 runs at small, then the leaderboard): benchmarks/sweeps/chapter3.toml, with
# any `mvbench sweep` flags, e.g. --jobs 1 --threads 2, --only '*/shapenet1d-small/*', --dry-run.
exec "${MVBENCH:-.venv/bin/mvbench}" sweep "$(dirname "$0")/../benchmarks/sweeps/chapter3.toml" "$@"
