"""Issue 7: one test per row of its table (rows 6, 7 (calibration sanity) are the PIV helper's).

Every bad input ends with one line on stderr (checked at the file-descriptor level, so that C
libraries writing to fd 2 are caught too), exit status 2, and nothing left behind.
"""

from __future__ import annotations

import os
import shutil
import stat
from pathlib import Path

import cv2
import pytest
import xarray as xr
from contract_files import write_model, write_piv

from shearzone.cli import main
from shearzone.data_synthetic import Camera, ErfProfile, synthesize

NARROW = ["--narrow", "--grain-diameter-mm", "5"]  # a model solve of a fraction of a second
SWEEP = "[model]\nbands = 20\nburn_in = 0\nchains = 1\ngrain_diameter_mm = 5.0\n"


@pytest.fixture(scope="module")
def footage(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("rows") / "f"
    synthesize(
        out, ErfProfile(R_s_mm=60.0, delta_mm=8.0), n_frames=12, camera=Camera(size_px=(300, 300))
    )
    return out


def _one_line(capfd, status, *needles, absent=()):
    err = capfd.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1, err
    for n in needles:
        assert n in err, err
    for n in absent:
        assert n not in err, err
    return err


def _nothing_hidden(folder: Path) -> None:
    """No temporary (hidden) file or folder was left in `folder`."""
    assert not [p.name for p in folder.iterdir() if p.name.startswith(".")]


def _profiles(tmp_path):
    a = write_piv(tmp_path / "a.nc", H=15.0, R_s=65.0)
    b = write_piv(tmp_path / "b.nc", H=25.0, R_s=55.0)
    return [str(a), str(b)]


# row 1 -------------------------------------------------------------------------------------------
def test_row1_compare_to_missing_folder_refused_before_work(tmp_path, capfd, monkeypatch):
    profiles = _profiles(tmp_path)

    def no_work(*a, **k):
        raise AssertionError("inputs read before the output was checked")

    monkeypatch.setattr("shearzone.compare.run.load_profile", no_work)
    figs = tmp_path / "figs"
    argv = ["compare", *profiles, "-o", str(tmp_path / "nodir" / "t.csv"), "--figures", str(figs)]
    _one_line(capfd, main(argv), "nodir", "does not exist")
    assert not figs.exists()
    _nothing_hidden(tmp_path)


# row 2 -------------------------------------------------------------------------------------------
def test_row2_outputs_that_are_folders_or_files_refused(tmp_path, capfd):
    profiles = _profiles(tmp_path)
    adir = tmp_path / "adir"
    adir.mkdir()
    _one_line(capfd, main(["compare", *profiles, "-o", str(adir)]), "adir", "is a folder")
    _one_line(capfd, main(["model", "-o", str(adir), *NARROW]), "adir", "is a folder")
    afile = tmp_path / "afile"
    afile.write_text("x")
    argv = ["compare", *profiles, "--figures", str(afile)]
    _one_line(capfd, main(argv), "afile", "not a folder")
    assert afile.read_text() == "x" and not any(adir.iterdir())
    _nothing_hidden(tmp_path)


# row 3 -------------------------------------------------------------------------------------------
def test_row3_model_refuses_existing_output_and_has_force(tmp_path, capfd):
    out = tmp_path / "m.nc"
    out.write_text("keep")
    _one_line(capfd, main(["model", "-o", str(out), *NARROW]), "m.nc", "--force")
    assert out.read_text() == "keep"
    assert main(["model", "-o", str(out), "--force", *NARROW]) == 0
    assert xr.load_dataset(out).attrs["shearzone_file"] == "model"


@pytest.mark.slow
def test_row3_compare_refuses_existing_table_and_figures(tmp_path, capfd):
    profiles = _profiles(tmp_path)
    table = tmp_path / "t.csv"
    table.write_text("keep")
    _one_line(capfd, main(["compare", *profiles, "-o", str(table)]), "t.csv", "--force")
    assert table.read_text() == "keep"
    figs = tmp_path / "figs"
    figs.mkdir()
    (figs / "profiles.png").write_text("keep")
    (figs / "notes.txt").write_text("mine")
    _one_line(capfd, main(["compare", *profiles, "--figures", str(figs)]), "profiles.png")
    assert (figs / "profiles.png").read_text() == "keep"
    argv = ["compare", *profiles, "-o", str(table), "--figures", str(figs), "--force"]
    assert main(argv) == 0
    assert table.read_text().startswith("source,")
    assert (figs / "profiles.png").read_bytes()[:4] == b"\x89PNG"
    assert (figs / "notes.txt").read_text() == "mine"  # other files in the folder are left alone


def test_row3_sweep_refuses_existing_output(tmp_path, capfd):
    (tmp_path / "s.toml").write_text(SWEEP)
    out = tmp_path / "sweep.nc"
    out.write_text("keep")
    _one_line(capfd, main(["sweep", str(tmp_path / "s.toml"), "-o", str(out)]), "--force")
    assert out.read_text() == "keep"


# row 4, 5: tests/test_contract.py ----------------------------------------------------------------


# row 8 -------------------------------------------------------------------------------------------
def test_row8_fill_height_not_below_R_refused(footage, tmp_path, capfd):
    out = tmp_path / "p.nc"
    argv = ["piv", str(footage), "-o", str(out), "--fill-height-mm", "120"]
    _one_line(capfd, main(argv), "fill_height_mm", "cell_radius_mm")
    assert not out.exists()


# row 9 -------------------------------------------------------------------------------------------
def test_row9_truncated_png_among_good_frames_is_one_line(footage, tmp_path, capfd):
    bad = tmp_path / "trunc"
    shutil.copytree(footage, bad)
    frame = bad / "frame_000005.png"
    frame.write_bytes(frame.read_bytes()[: frame.stat().st_size // 3])
    out = tmp_path / "p.nc"
    status = main(["piv", str(bad), "-o", str(out)])
    _one_line(capfd, status, "frame_000005.png", absent=("libpng",))
    assert not out.exists()
    _nothing_hidden(tmp_path)


def test_row9_corrupt_video_is_one_line(footage, tmp_path, capfd):
    clip = tmp_path / "clip.mp4"
    writer = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"mp4v"), 25.0, (300, 300))
    if not writer.isOpened():
        pytest.skip("no mp4 encoder in this OpenCV build")
    for f in sorted(footage.glob("frame_*.png")):
        writer.write(cv2.imread(str(f)))
    writer.release()
    broken = tmp_path / "broken.mp4"
    broken.write_bytes(clip.read_bytes()[:20_000])  # the moov atom is at the end: gone
    status = main(["piv", str(broken), "-o", str(tmp_path / "p.nc"), "--omega-drive", "0.13"])
    _one_line(capfd, status, "broken.mp4", absent=("moov", "mov,mp4"))


@pytest.mark.parametrize(
    "content", [os.urandom(5000), b"garbage\n", b"\x89HDF\r\n\x1a\n" + bytes(3000)]
)
def test_row9_garbage_netcdf_is_one_line(tmp_path, capfd, content):
    path = tmp_path / "g.nc"
    path.write_bytes(content)
    _one_line(capfd, main(["compare", str(path)]), "g.nc", absent=("http", "HDF5-DIAG"))


# row 10 ------------------------------------------------------------------------------------------
def test_row10_too_few_frames_one_consistent_message(footage, tmp_path, capfd):
    out = tmp_path / "p.nc"
    msgs = [
        _one_line(capfd, main(["piv", str(footage), "-o", str(out), "--stop", n]), "at least 3")
        for n in ("1", "2")
    ]
    assert "pair of frames" not in "".join(msgs)


# row 11 ------------------------------------------------------------------------------------------
def _clip(footage: Path, folder: Path, fps: float) -> Path:
    clip = folder / "clip.avi"
    writer = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"MJPG"), fps, (300, 300))
    if not writer.isOpened():
        pytest.skip("no video encoder in this OpenCV build")
    for f in sorted(footage.glob("frame_*.png")):
        writer.write(cv2.imread(str(f)))
    writer.release()
    return clip


def test_row11_video_fps_read_from_the_container(footage, tmp_path):
    clip = _clip(footage, tmp_path, 25.0)
    out = tmp_path / "v.nc"
    argv = ["piv", str(clip), "-o", str(out), "--omega-drive", "0.13", "--quiet"]
    assert main([*argv, "--center-px", "149.5", "149.5", "--mm-per-px", str(220 / 300)]) == 0
    assert xr.load_dataset(out).attrs["fps"] == 25.0


def test_row11_video_fps_disagreement_reported(footage, tmp_path, capfd):
    clip = _clip(footage, tmp_path, 25.0)
    argv = ["piv", str(clip), "-o", str(tmp_path / "v.nc"), "--omega-drive", "0.13"]
    with pytest.warns(UserWarning, match="container says 25"):
        status = main([*argv, "--fps", "30", "--stop", "2"])  # stops before the work
    _one_line(capfd, status, "at least 3")


def test_row11_all_missing_parameters_in_one_message(footage, tmp_path, capfd):
    bare = tmp_path / "bare"
    bare.mkdir()
    for f in sorted(footage.glob("frame_*.png")):
        shutil.copy(f, bare / f.name)
    out = tmp_path / "p.nc"
    _one_line(capfd, main(["piv", str(bare), "-o", str(out)]), "fps (--fps)", "omega_drive")
    clip = _clip(footage, tmp_path, 25.0)
    err = _one_line(capfd, main(["piv", str(clip), "-o", str(out)]), "omega_drive")
    assert "fps" not in err.split("not given")[1]  # the container gave it


# row 12 ------------------------------------------------------------------------------------------
@pytest.mark.slow
def test_row12_files_and_folders_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        write_piv(tmp_path / "p.nc")
        out = tmp_path / "synth"
        synthesize(out, ErfProfile(), n_frames=3, camera=Camera(size_px=(300, 300)))
        profiles = [str(tmp_path / "p.nc")]
        figs = tmp_path / "figs"
        assert (
            main(["compare", *profiles, "-o", str(tmp_path / "t.csv"), "--figures", str(figs)]) == 0
        )
        assert main(["model", "-o", str(tmp_path / "m.nc"), *NARROW]) == 0
    finally:
        os.umask(old)
    mode = lambda p: stat.S_IMODE(p.stat().st_mode)  # noqa: E731
    for f in [tmp_path / "p.nc", tmp_path / "t.csv", tmp_path / "m.nc", figs / "profiles.png"]:
        assert mode(f) == 0o644, f
    for f in out.iterdir():
        assert mode(f) == 0o644, f
    assert mode(out) == 0o755 and mode(figs) == 0o755


# Ctrl-C and failure part-way -----------------------------------------------------------------
def test_interrupt_while_writing_leaves_nothing(tmp_path, monkeypatch):
    def interrupted(self, *a, **k):
        Path(a[0]).write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", interrupted)
    assert main(["model", "-o", str(tmp_path / "m.nc"), *NARROW]) == 130
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_failure_at_a_later_figure_leaves_no_figure_and_no_table(tmp_path, capfd, monkeypatch):
    profiles = _profiles(tmp_path)

    def broken(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("shearzone.compare.run.plot_omega0", broken)
    figs, table = tmp_path / "figs", tmp_path / "t.csv"
    argv = ["compare", *profiles, "-o", str(table), "--figures", str(figs)]
    assert main(argv) == 130
    assert not figs.exists() and not table.exists()
    _nothing_hidden(tmp_path)


def test_model_has_unchanged_results_via_generated_options(tmp_path):
    """The options built from the dataclasses give the same file as the library defaults."""
    from shearzone.model import solve_model

    out = tmp_path / "m.nc"
    assert main(["model", "-o", str(out), *NARROW]) == 0
    ref = solve_model(narrow=True, grain_diameter_mm=5.0)
    got = xr.load_dataset(out)
    assert float(got.surface_radius_mm) == float(ref.surface_radius_mm)
    assert (
        got.attrs["mu_rel"] == ref.attrs["mu_rel"] and got.attrs["stencil"] == ref.attrs["stencil"]
    )


def test_other_models_still_load(tmp_path):
    write_model(tmp_path / "m.nc")
    assert main(["compare", str(tmp_path / "m.nc")]) == 0


def test_sweep_failing_piv_folder_leaves_nothing(footage, tmp_path, capfd):
    """sweep.nc and <sweep>_piv/ appear together or not at all."""
    two = tmp_path / "two"
    two.mkdir()
    for f in sorted(footage.glob("frame_*.png"))[:2]:
        shutil.copy(f, two / f.name)
    shutil.copy(footage / "experiment.toml", two)
    (tmp_path / "s.toml").write_text(SWEEP + f"[piv]\nfolders = ['{footage}', '{two}']\n")
    out = tmp_path / "sweep.nc"
    _one_line(capfd, main(["sweep", str(tmp_path / "s.toml"), "-o", str(out)]), "at least 3")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml", "two"]
