"""scripts/slots_learnability.py: a few steps on the tiny dsprites set give one row per evaluation, with
the kind's metrics on the fixed training images and on val_ic."""

import json

import numpy as np
import pytest
import torch

from scripts import slots_learnability

SMOKE = ["width=4", "hidden=8", "dim=8", "seeds=4", "iterations=2"]


@pytest.fixture(autouse=True)
def one_thread():
    threads = torch.get_num_threads()
    yield
    torch.set_num_threads(threads)


@pytest.mark.parametrize("init", ["random", "meanshift"])
def test_learnability_curve_has_a_row_per_evaluation(tmp_path, capsys, init):
    out = tmp_path / "curve.json"
    args = ["--dataset", "dsprites", "--preset", "tiny", "--init", init, "--images", "4", "--steps", "3",
            "--eval-every", "2", "--json", str(out)]
    assert slots_learnability.main(args + sum((["--hparam", h] for h in SMOKE), [])) == 0
    curve = json.loads(out.read_text())["curve"]
    assert [row["step"] for row in curve] == [0, 2, 3]
    assert curve[0]["loss"] is None and all(row["loss"] > 0 for row in curve[1:])
    for row in curve:
        for split in ("train", "val"):
            assert -1 <= row[f"{split}_fg_ari"] <= 1 and 0 < row[f"{split}_mse"] < 1
            # PSNR is the mean over images of -10 log10(per-image MSE): at most that of the mean MSE
            assert row[f"{split}_psnr"] >= -10 * np.log10(row[f"{split}_mse"]) - 1e-6
            assert row[f"{split}_slots"] == 5 if init == "random" else 1 <= row[f"{split}_slots"] <= 4
    assert "images/s" in capsys.readouterr().out
