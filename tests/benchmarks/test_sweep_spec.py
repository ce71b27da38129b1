"""mvbench sweep's specs: the chapter grids, the expansion, bad specs (one line, exit 2, nothing made)
and --dry-run. Nothing here trains."""

import dataclasses
import itertools

import pytest

from benchmarks.cli import main
from benchmarks.sweep.command import plan
from benchmarks.sweep.spec import expand, load_spec
from tests.conftest import ROOT

SWEEPS = ROOT / "benchmarks" / "sweeps"
CNP = '[[grid]]\ndataset = "distractor"\nmethod = "cnp"\n'


def _runs(cfgs):
    return [(c.seed, c.method, c.dataset, c.eval_dataset, c.hparams, [f for f, on in c.flags().items() if on],
             c.steps, c.threads, c.preset, c.precision, c.out) for c in cfgs]


def test_chapter3_spec_makes_the_runs_of_the_reproduce_script():
    # scripts/reproduce_chapter3.sh before #31: for seed, for dataset, that dataset's function
    steps = {"distractor": (900, 700), "shapenet1d": (900, 700), "shapenet2d": (4500, 2700),
             "pascal1d": (650, 650)}
    per_dataset = {
        "distractor": [("cnp", {"aggregator": "mean"}, ["da"]), ("cnp", {"aggregator": "max"}, ["da"]),
                       ("cnp", {"aggregator": "max", "fcl_weight": 1}, ["da"]), ("maml", {}, ["da"])],
        "shapenet1d": [(m, h, f) for f in ([], ["da"]) for m, h in
                       [("cnp", {"aggregator": a}) for a in ("mean", "max", "ca", "ba")] + [("maml", {})]],
        "shapenet2d": [(m, h, f) for f in ([], ["dr"]) for m, h in (("cnp", {"aggregator": "ca"}),
                                                                     ("maml", {}))],
        "pascal1d": [(m, h, f) for f in ([], ["mr"]) for m, h in (("cnp", {"aggregator": "mean"}),
                                                                   ("maml", {}))],
    }
    expected = [(seed, m, d, None, h, f, steps[d][m == "maml"], 1, "small", "fp32", "runs/chapter3")
                for seed in (0, 1, 2) for d in per_dataset for m, h, f in per_dataset[d]]
    spec = load_spec(SWEEPS / "chapter3.toml")
    assert len(expected) == 66 and _runs(expand(spec)) == expected
    assert spec.jobs == 2 and spec.publish == "leaderboard"


def test_chapter4_spec_makes_the_grid_seed_0_first_at_8000_steps_in_bf16_where_the_cpu_has_it():
    configs = [(m, "mcms-occlusion", None, {}) for m in ("gaml", "vanilla-ml", "ffb6d-lite")]
    configs += [("gaml", "mcms-occlusion", None, {"neighbours": 3})]
    configs += [(m, "mcms-pbr", "mcms-occlusion", {}) for m in ("gaml", "vanilla-ml", "ffb6d-lite")]
    expected = [(seed, m, d, e, h, [], 8000, None, "small", "auto", "runs/chapter4")
                for seed in (0, 1, 2) for m, d, e, h in configs]
    assert _runs(expand(load_spec(SWEEPS / "chapter4.toml"))) == expected


def _spec(tmp_path, body: str, head: str = "") -> str:
    path = tmp_path / "spec.toml"
    path.write_text(f'out = "{tmp_path / "runs"}"\n{head}\n{body}')
    return str(path)


def test_hyperparameter_lists_are_axes_outermost_first_and_steps_are_per_dataset_and_method(tmp_path):
    spec = load_spec(_spec(tmp_path, '[[grid]]\ndataset = "distractor"\nmethod = "cnp"\n'
                           'hparams = { aggregator = ["mean", "max"], pool = [4, 8], dim = 32 }\n'
                           '[[grid]]\ndataset = "distractor"\nmethod = "maml"\n',
                           'seeds = [3, 1]\nsteps = { distractor = { cnp = 7 } }\nprecision = "auto"'))
    cfgs = expand(spec, threads=2)
    cnp = [("cnp", a, p) for a, p in itertools.product(("mean", "max"), (4, 8))]  # aggregator outermost
    per_seed = cnp + [("maml", None, None)]
    assert [(c.seed, c.method, c.hparams.get("aggregator"), c.hparams.get("pool")) for c in cfgs] == [
        (seed, *run) for seed in (3, 1) for run in per_seed]
    assert all(c.hparams.get("dim", 32) == 32 and c.threads == 2 and c.precision == "auto" for c in cfgs)
    assert [c.steps for c in cfgs[:5]] == [7, 7, 7, 7, None]  # None: the method's default, as mvbench run


@pytest.mark.parametrize("body, head, says", [
    ('[[grid]]\ndataset = "distractor"\nmethod = "nope"\n', "", "unknown method 'nope'"),
    ('[[grid]]\ndataset = "nope"\nmethod = "cnp"\n', "", "unknown benchmark dataset 'nope'"),
    (CNP + 'hparams = { nope = 1 }\n', "", "nope"),
    (CNP + 'hparams = { aggregator = "sum" }\n', "", "aggregator"),
    (CNP + 'flags = ["dr"]\n', "", "--dr does not apply"),
    (CNP + 'flags = ["xx"]\n', "", "flags must be"),
    (CNP + 'hparams = { aggregator = [] }\n', "", "grid is empty"),
    ("", "", "the grid is empty"),
    (CNP, "seeds = []", "seeds must be"),
    (CNP, "colour = 1", "unknown key 'colour'"),
    (CNP, "steps = 'many'", "must be an integer"),
    (CNP + CNP, "", "twice"),
    ("[[grid]\n", "", "not valid TOML"),
])
def test_a_bad_spec_is_one_line_and_exit_2_before_anything_is_made(tmp_path, capsys, body, head, says):
    assert main(["sweep", _spec(tmp_path, body, head)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("mvbench: error:") and says in err
    assert not (tmp_path / "runs").exists()


def test_bad_flags_and_a_missing_spec_are_usage_errors(tmp_path, capsys):
    spec = _spec(tmp_path, CNP)
    assert main(["sweep", str(tmp_path / "none.toml")]) == 2
    assert main(["sweep", spec, "--jobs", "0"]) == 2
    assert main(["sweep", spec, "--address", "localhost:1"]) == 2  # --address needs --executor ray
    assert main(["sweep", spec, "--only", "maml/*"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 4 and all(line.startswith("mvbench: error:") for line in err)
    assert "no run of" in err[3] and not (tmp_path / "runs").exists()


def test_only_keeps_the_matching_runs_in_order(tmp_path):
    spec = dataclasses.replace(load_spec(SWEEPS / "chapter3.toml"), out=str(tmp_path), publish=None)
    runs = plan(spec, only=["*/shapenet2d-small/*", "maml+mr/*"])
    assert [r.id for r in runs[:5]] == [
        "cnp,aggregator=ca/shapenet2d-small/seed-0", "maml/shapenet2d-small/seed-0",
        "cnp,aggregator=ca+dr/shapenet2d-small/seed-0", "maml+dr/shapenet2d-small/seed-0",
        "maml+mr/pascal1d-small/seed-0"]
    assert len(runs) == 15


def test_dry_run_prints_the_runs_and_their_cost_from_the_perf_figures(tmp_path, capsys):
    spec = _spec(tmp_path, '[[grid]]\ndataset = "distractor"\nmethod = "cnp"\nflags = ["da"]\n'
                 '[[grid]]\ndataset = "distractor"\nmethod = "context-mean"\n',
                 'preset = "small"\nsteps = { distractor = { cnp = 100 } }\nthreads = 1')
    assert main(["sweep", spec, "--dry-run"]) == 0
    out = capsys.readouterr().out
    # benchmarks/sweep/costs.py: CNP on Distractor small 0.97 s a step + 31 s of evaluation: 128 s
    assert "to run" in out and " 2 min  cnp+da/distractor-small/seed-0  (100 steps, threads 1)" in out
    assert "?  context-mean/distractor-small/seed-0" in out and "1 runs have no estimate" in out
    assert "0 done" in out and "2 to run" in out
    assert not (tmp_path / "runs").exists()


def test_dry_run_with_no_measured_cost_says_so_rather_than_about_zero(tmp_path, capsys):
    spec = _spec(tmp_path, '[[grid]]\ndataset = "distractor"\nmethod = "context-mean"\n', 'preset = "small"')
    assert main(["sweep", spec, "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "1 to run: no estimate" in out and "about 0 min" not in out


def test_dry_run_counts_a_shared_cached_training_once_per_dataset_and_seed(tmp_path, capsys):
    spec = _spec(tmp_path, '[[grid]]\ndataset = "fewshot-pbr"\nmethod = "sa6d"\n'
                 'hparams = { ablation = ["none", "no-rfm"] }\n', 'preset = "small"\nseeds = [0, 1]')
    assert main(["sweep", spec, "--dry-run"]) == 0
    lines = [line for line in capsys.readouterr().out.splitlines() if "to run" in line and "sa6d" in line]
    # costs.py: the base segmentor's 6,000 steps (0.27 s each) are paid by the first run of each seed
    assert [line.split()[2] for line in lines] == ["30", "4", "30", "4"]
