"""mvgen end to end: listing, making, info, verify, preview and user errors (exit 2)."""

import json
import subprocess
import sys

from generators.cli import main
from tests.conftest import ROOT, TOY_REF, run_cli


def test_list_shows_registered_recipes_and_imports_no_torch_or_bpy(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    assert "toy" in out and "tiny, small, paper" in out
    probe = ("import sys; from generators.cli import main; main(['list']); "
             "bad = [m for m in ('torch', 'bpy', 'pyrender', 'ray', 'trimesh') if m in sys.modules]; "
             "assert not bad, bad")
    subprocess.run([sys.executable, "-c", probe], cwd=ROOT, check=True, capture_output=True)


def test_make_info_verify_preview(tmp_path, capsys):
    out = tmp_path / "ds"
    assert main(["make", "toy", "--preset", "tiny", "--out", str(out), "--workers", "1",
                 "--images-per-object", "2"]) == 0
    summary = capsys.readouterr().out.strip().splitlines()
    assert len(summary) == 1 and "40 samples" in summary[0] and "fingerprint" in summary[0]
    assert json.loads((out / "dataset.json").read_text())["config"]["images_per_object"] == 2

    assert main(["info", str(out)]) == 0
    info = capsys.readouterr().out
    assert "val_ic" in info and "bar 8" in info and "images_per_object=2" in info

    assert main(["verify", str(out)]) == 0
    assert capsys.readouterr().out.startswith("OK 5 shards, 40 samples")

    sheet = tmp_path / "grid.png"
    assert main(["preview", str(out), "--out", str(sheet), "--n", "6"]) == 0
    from generators.media import decode_png

    pixels = decode_png(sheet.read_bytes())
    assert pixels.ndim == 3 and pixels.shape[1] == 3 * 128 and pixels.std() > 0


def test_default_output_goes_under_mvsuite_home(tmp_path):
    home = tmp_path / "home"
    done = run_cli("make", TOY_REF, "--preset", "tiny", "--workers", "1", "--quiet",
                   env={"MVSUITE_HOME": str(home)})
    assert done.returncode == 0, done.stderr
    assert (home / "datasets" / "toy-tiny" / "dataset.json").exists()


def test_verify_names_the_bad_shard(tmp_path, capsys):
    out = tmp_path / "ds"
    assert main(["make", "toy", "--preset", "tiny", "--out", str(out), "--workers", "1", "--quiet"]) == 0
    victim = sorted((out / "data").glob("val_ic-*.parquet"))[0]
    data = bytearray(victim.read_bytes())
    data[len(data) // 2] ^= 0x01
    victim.write_bytes(bytes(data))
    capsys.readouterr()
    assert main(["verify", str(out)]) == 1
    out_text = capsys.readouterr().out
    assert f"BAD data/{victim.name}: sha256 differs" in out_text
    victim.unlink()
    assert main(["verify", str(out)]) == 1
    assert f"data/{victim.name}: missing" in capsys.readouterr().out


def _usage_error(tmp_path, *args):
    done = run_cli(*args)
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("mvgen: error: "), done.stderr
    return lines[0]


def test_user_errors_are_one_line_exit_2_and_write_nothing(tmp_path):
    out = tmp_path / "never"
    assert "unknown recipe 'nope'" in _usage_error(tmp_path, "make", "nope", "--out", str(out))
    assert "--image-size" in _usage_error(tmp_path, "make", TOY_REF, "--image-size", "2", "--out", str(out))
    assert "invalid int" in _usage_error(tmp_path, "make", TOY_REF, "--image-size", "big", "--out", str(out))
    message = _usage_error(tmp_path, "make", TOY_REF, "--preset", "huge", "--out", str(out))
    assert "invalid choice: 'huge'" in message
    assert "unrecognized" in _usage_error(tmp_path, "make", TOY_REF, "--colour", "red", "--out", str(out))
    assert not out.exists()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "cannot write" in _usage_error(tmp_path, "make", TOY_REF, "--out", str(blocker / "sub"))
    assert "not a dataset" in _usage_error(tmp_path, "info", str(tmp_path))
    assert "not a dataset" in _usage_error(tmp_path, "verify", str(tmp_path / "missing"))
    assert "--workers" in _usage_error(tmp_path, "make", TOY_REF, "--workers", "0", "--out", str(out))
    assert not out.exists()


def test_preview_errors(toy_dataset, tmp_path):
    assert "not an image column" in _usage_error(
        tmp_path, "preview", str(toy_dataset), "--out", str(tmp_path / "a.png"), "--column", "depth")
    assert "cannot write" in _usage_error(
        tmp_path, "preview", str(toy_dataset), "--out", str(tmp_path / "no" / "a.png"))


def test_readme_starts_with_the_two_commands():
    head = (ROOT / "README.md").read_text().splitlines()[:20]
    assert any("make demo" in line for line in head) and any("make test" in line for line in head)
