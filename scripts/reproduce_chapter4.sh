#!/usr/bin/env bash
# The chapter-4 runs (21 at small, then the leaderboard): benchmarks/sweeps/chapter4.toml, with any
# `mvbench sweep` flags, e.g. --only '*/mcms-occlusion-small/*' (no PBR -> Occlusion runs), --dry-run.
exec "${MVBENCH:-.venv/bin/mvbench}" sweep "$(dirname "$0")/../benchmarks/sweeps/chapter4.toml" "$@"
