"""Result records for the leaderboard tests, built in code (no runner, no torch)."""

from __future__ import annotations

from typing import Any

from leaderboard.records import ResultRecord

FINGERPRINT = "0123456789abcdef" * 4
OTHER_FINGERPRINT = "f" * 64
METRIC_INFO = {"psnr": {"higher_is_better": True, "label": "PSNR (dB)"},
               "rot_err_deg": {"higher_is_better": False, "label": "rot. err (°)"}}
PINNED = {("distractor", "tiny"): FINGERPRINT}
KNOWN = {"context-mean", "cnp", "maml"}


def make_record(method: str = "context-mean", seed: int = 0, ic: float = 50.0, cc: float = 40.0,
                err: float = 10.0, **overrides: Any) -> ResultRecord:
    fields: dict[str, Any] = dict(
        method=method, method_version="1", dataset="distractor", recipe="distractor", recipe_version="2",
        variant=None, preset="tiny", fingerprint=FINGERPRINT, seed=seed,
        config={"lr": 0.001, "hidden": [64, 64]}, steps=100,
        metrics={"val_ic": {"psnr": ic, "rot_err_deg": err}, "test_ic": {"psnr": ic, "rot_err_deg": err},
                 "test_cc": {"psnr": cc, "rot_err_deg": 2 * err}},
        headline="psnr", metric_info=METRIC_INFO, train_seconds=12.5, eval_seconds=1.25, device="cpu",
        hardware="16 cores, test CPU", software={"python": "3.11.7", "mvsuite": "0.1.0"},
        git_commit="f9bb232", date="2025-01-02T03:04:05+00:00", created_by="mvsuite 0.1.0",
        label=method)
    fields.update(overrides)
    return ResultRecord(**fields)
