"""``mvbench sweep``: a grid of `mvbench run`s from one spec file, on this machine or a Ray cluster.

`spec` reads a spec (``benchmarks/sweeps/*.toml``) and expands its grid into `RunConfig`s, seed 0 of
every configuration first; `command` checks them all (`benchmarks.runner.prepare`), restores
published records (`published`), makes the missing datasets once and prints `--dry-run`'s plan with
its cost (`costs`); `schedule` runs the rest on an executor (`executors`: local processes or Ray
tasks), each run being `benchmarks.runner.run` with ``--resume`` in a worker (`worker`), and shows
the live table (`table`). The sweep knows runs, never a task kind.
"""
