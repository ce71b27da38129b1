"""The leaderboard: result records, their validation, and the published tables.

``leaderboard.records`` defines the typed, versioned :class:`~leaderboard.records.ResultRecord` that
``mvbench run`` writes (one JSON file per method, dataset, preset and seed), ``leaderboard.metrics``
declares each metric's direction and valid range, ``leaderboard.validate`` accepts or rejects
records with a reason each, and ``leaderboard.tables`` and ``leaderboard.page``
turn accepted records into the README tables, CSV files and a static HTML page.

This package reads result records only: it uses the standard library and imports no torch and
nothing from ``generators``, ``benchmarks`` or ``baselines``.
"""
