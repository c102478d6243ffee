"""``shearzone piv``: a good run writes piv.nc by the contract; bad input is one line, status 2."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import cv2
import numpy as np
import pytest
import xarray as xr

from shearzone.cli import main
from shearzone.data_synthetic import Camera, ErfProfile, synthesize


@pytest.fixture(scope="module")
def video(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "v"
    synthesize(
        out,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        n_frames=20,
        camera=Camera(size_px=(300, 300)),
        seed=3,
    )
    return out


def _fail(capsys, argv: list[str], out: Path, pattern: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert pattern in err, err
    assert not out.exists()
    assert not list(out.parent.glob(f".{out.name}*"))  # no temporary left behind


def test_good_run_writes_contract(video: Path, tmp_path: Path) -> None:
    out = tmp_path / "piv.nc"
    assert main(["piv", str(video), "-o", str(out), "--quiet"]) == 0
    ds = xr.open_dataset(out)
    for name in ("omega", "omega_err", "omega_norm", "valid", "lag_frames", "peak_strength"):
        assert ds[name].dims == ("r",)
        assert "units" in ds[name].attrs and "long_name" in ds[name].attrs
    assert ds.r_bounds.shape == (ds.sizes["r"], 2)
    for name in ("omega0", "omega0_err", "omega0_norm"):
        assert ds[name].shape == ()
    for key in (
        "fps",
        "omega_drive",
        "center_px_x",
        "center_px_y",
        "mm_per_px",
        "fill_height_mm",
        "pressure_ratio",
        "cell_radius_mm",
        "split_radius_mm",
        "shearzone_version",
        "rotation_sense_on_screen",
        "piv_ring_width_mm",
    ):
        assert key in ds.attrs, key
    assert np.all(np.isnan(ds.omega.values[ds.valid.values == 0]))
    assert 0.9 < float(ds.omega0_norm) < 1.1
    # an existing output is kept unless --force
    assert main(["piv", str(video), "-o", str(out), "--quiet"]) == 2
    assert (
        main(["piv", str(video), "-o", str(out), "--quiet", "--force", "--ring-width-mm", "2"]) == 0
    )
    assert xr.open_dataset(out).attrs["piv_ring_width_mm"] == 2.0


def test_overrides(video: Path, tmp_path: Path) -> None:
    out = tmp_path / "p.nc"
    argv = ["piv", str(video), "-o", str(out), "--quiet", "--fps", "60"]
    argv += ["--center-px", "149.5", "149.5", "--mm-per-px", str(1.1 * 100 / 150)]
    assert main(argv) == 0
    ds = xr.open_dataset(out)
    assert ds.attrs["fps"] == 60.0
    assert ds.attrs["center_source"] == "given"
    assert 1.8 < float(ds.omega0_norm) < 2.2  # twice the frame rate: twice the speed


def test_frame_range_reads_its_frames_only(video: Path, tmp_path: Path) -> None:
    """--start 3 --stop 17 --step 2 reads frames 3, 5, ..., 15 and no other."""
    src = tmp_path / "v"
    shutil.copytree(video, src)
    # every frame outside the range, and those the step skips, cannot be read
    for n in (0, 1, 2, 4, 14, 16, 17, 18, 19):
        (src / f"frame_{n:06d}.png").write_bytes(b"\x89PNG broken")
    out = tmp_path / "p.nc"
    argv = ["piv", str(src), "-o", str(out), "--quiet", "--start", "3", "--stop", "17"]
    assert main([*argv, "--step", "2"]) == 0
    ds = xr.open_dataset(out)
    assert ds.attrs["frame_start"] == 3 and ds.attrs["frame_stop"] == 17
    # The frames used are 2/30 s apart: omega0 is Omega only if the step enters the time base
    # (2 Omega if it did not). 10 %: the tolerance of the full 20-frame run above.
    assert 0.9 < float(ds.omega0_norm) < 1.1


def test_empty_folder(tmp_path: Path, capsys) -> None:
    (tmp_path / "empty").mkdir()
    _fail(
        capsys,
        ["piv", str(tmp_path / "empty"), "-o", str(tmp_path / "o.nc")],
        tmp_path / "o.nc",
        "no frames",
    )


def test_mixed_sizes(video: Path, tmp_path: Path, capsys) -> None:
    bad = tmp_path / "mixed"
    shutil.copytree(video, bad)
    cv2.imwrite(str(bad / "frame_000010.png"), np.zeros((100, 120), np.uint8))
    _fail(
        capsys,
        ["piv", str(bad), "-o", str(tmp_path / "o.nc")],
        tmp_path / "o.nc",
        "frame_000010.png",
    )


def test_corrupt_frame(video: Path, tmp_path: Path, capsys) -> None:
    bad = tmp_path / "corrupt"
    shutil.copytree(video, bad)
    (bad / "frame_000007.png").write_bytes(b"\x89PNG broken")
    _fail(
        capsys,
        ["piv", str(bad), "-o", str(tmp_path / "o.nc")],
        tmp_path / "o.nc",
        "frame_000007.png",
    )


def test_too_few_frames(video: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "o.nc"
    _fail(capsys, ["piv", str(video), "-o", str(out), "--stop", "1"], out, "at least 3")
    _fail(capsys, ["piv", str(video), "-o", str(out), "--stop", "2"], out, "at least 3")


def test_missing_fps_and_omega(video: Path, tmp_path: Path, capsys) -> None:
    bare = tmp_path / "bare"
    bare.mkdir()
    for f in sorted(video.glob("frame_*.png"))[:12]:
        shutil.copy(f, bare / f.name)
    out = tmp_path / "o.nc"
    _fail(capsys, ["piv", str(bare), "-o", str(out)], out, "fps")
    _fail(capsys, ["piv", str(bare), "-o", str(out), "--fps", "30"], out, "omega_drive")


def test_no_wall_and_no_centre(tmp_path: Path, rng: np.random.Generator, capsys) -> None:
    folder = tmp_path / "nowall"
    folder.mkdir()
    base = cv2.GaussianBlur(rng.random((200, 200)).astype(np.float32), (0, 0), 2)
    for i in range(12):
        img = np.roll(base, i, axis=1)
        cv2.imwrite(str(folder / f"f{i}.png"), (img / img.max() * 255).astype(np.uint8))
    out = tmp_path / "o.nc"
    argv = ["piv", str(folder), "-o", str(out), "--fps", "30", "--omega-drive", "0.13"]
    _fail(capsys, argv, out, "--center-px")


def test_unknown_key_in_toml(video: Path, tmp_path: Path, capsys) -> None:
    bad = tmp_path / "toml"
    shutil.copytree(video, bad)
    with open(bad / "experiment.toml", "a") as fh:
        fh.write("fsp = 30\n")
    _fail(capsys, ["piv", str(bad), "-o", str(tmp_path / "o.nc")], tmp_path / "o.nc", "fsp")


def test_video_file_input(video: Path, tmp_path: Path) -> None:
    """A video in place of a folder; experiment.toml beside the video is read."""
    clip = tmp_path / "clip.avi"
    writer = cv2.VideoWriter(str(clip), cv2.VideoWriter_fourcc(*"MJPG"), 30.0, (300, 300))
    if not writer.isOpened():
        pytest.skip("no video encoder in this OpenCV build")
    for f in sorted(video.glob("frame_*.png")):
        writer.write(cv2.cvtColor(cv2.imread(str(f)), cv2.COLOR_BGR2RGB))
    writer.release()
    shutil.copy(video / "experiment.toml", tmp_path / "experiment.toml")
    out = tmp_path / "v.nc"
    assert main(["piv", str(clip), "-o", str(out), "--quiet"]) == 0
    ds = xr.open_dataset(out)
    assert ds.attrs["n_frames"] == 20
    # 300 px MJPG: grains 2.7 px, the 5 mm disk 7 px across; omega0_err is ~0.2 Omega here, so
    # the check is that the reported error covers the value (and a gross sanity bound)
    o0, e0 = float(ds.omega0_norm), float(ds.omega0_err) / abs(ds.attrs["omega_drive"])
    assert abs(o0 - 1) < 3 * e0 and 0.8 < o0 < 1.2


@pytest.fixture(scope="module")
def video400(tmp_path_factory) -> Path:
    """A video whose wall the calibration finds (at 300 px the grains are too small for it)."""
    out = tmp_path_factory.mktemp("cli400") / "v"
    synthesize(
        out,
        ErfProfile(R_s_mm=60.0, delta_mm=8.0),
        n_frames=12,
        seed=5,
        camera=Camera(size_px=(400, 400)),
    )
    return out


SCALE400 = 1.1 * 100 / 200  # mm/px of the 400 px video (truth.nc)


def test_given_axis_outside_the_frame(video400: Path, tmp_path: Path, capsys) -> None:
    # before: exit 0, 0 of 99 rings valid, a file written
    out = tmp_path / "o.nc"
    argv = ["piv", str(video400), "-o", str(out), "--center-px", "500", "199.5"]
    _fail(capsys, [*argv, "--mm-per-px", str(SCALE400)], out, "outside the frame")


def test_given_scale_the_wall_denies(video400: Path, tmp_path: Path, capsys) -> None:
    # a scale 2.27x too large (0.5 mm/px where the truth is 0.22 in the issue) puts the visible
    # wall at 227 mm instead of 100: before, exit 0 and a useless file; now refused, naming the
    # scale the wall gives
    out = tmp_path / "o.nc"
    argv = ["piv", str(video400), "-o", str(out), "--center-px", "199.5", "199.5"]
    _fail(capsys, [*argv, "--mm-per-px", str(2.27 * SCALE400)], out, "wall gives 0.54")


def test_given_axis_far_from_the_wall(video400: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "o.nc"
    argv = ["piv", str(video400), "-o", str(out), "--center-px", "209.5", "199.5"]
    _fail(capsys, [*argv, "--mm-per-px", str(SCALE400)], out, "from the centre of the cell wall")


def test_correct_given_calibration_is_accepted(video400: Path, tmp_path: Path) -> None:
    # just inside the refusal tolerances (1 px, 1 % of scale off the truth) the wall accepts
    # them; the flow then finds the axis 1 px off and moves it, and the wall reports the scale
    # (1 % is beyond three of its errors at 400 px), each saying so
    out = tmp_path / "o.nc"
    argv = ["piv", str(video400), "-o", str(out), "--quiet", "--center-px", "200.5", "199.5"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main([*argv, "--mm-per-px", str(1.01 * SCALE400)]) == 0
    said = " | ".join(str(w.message) for w in caught)
    assert "given axis" in said and "given scale" in said
    ds = xr.open_dataset(out)
    assert ds.attrs["scale_source"] == "given"
    assert ds.attrs["center_source"] == "given+flow"
    assert abs(ds.attrs["center_px_x"] - 199.5) < 0.5


def test_no_valid_ring_is_an_error(tmp_path: Path, rng: np.random.Generator, capsys) -> None:
    # a texture-free surface (flat grey with sensor noise): nothing can be measured, so no file
    folder = tmp_path / "flat"
    folder.mkdir()
    for i in range(12):
        img = 120 + rng.normal(0, 1.0, (200, 200))
        cv2.imwrite(str(folder / f"f{i}.png"), img.clip(0, 255).astype(np.uint8))
    out = tmp_path / "o.nc"
    argv = ["piv", str(folder), "-o", str(out), "--fps", "30", "--omega-drive", "0.13"]
    argv += ["--center-px", "99.5", "99.5", "--mm-per-px", "1.0"]
    _fail(capsys, argv, out, "no ring could be measured")


def test_runs_from_threads_wait_for_each_other(video: Path, monkeypatch) -> None:
    # a run sets the process's OpenCV and numba thread counts and catches warnings (both
    # process-wide): two runs in threads of one process must not overlap
    import threading
    import time

    import shearzone.piv.run as run

    inside, overlaps = [0], []
    real_checks = run._checks

    def checks(*args, **kwargs):
        inside[0] += 1
        overlaps.append(inside[0] > 1)
        time.sleep(0.1)  # the other thread's run would reach its checks here, were it let
        try:
            return real_checks(*args, **kwargs)
        finally:
            inside[0] -= 1

    monkeypatch.setattr(run, "_checks", checks)
    done = []
    threads = [
        threading.Thread(target=lambda: done.append(run.run_piv(video, progress=False)))
        for _ in range(2)
    ]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(done) == 2 and overlaps == [False, False]
    np.testing.assert_array_equal(done[0].omega_norm.values, done[1].omega_norm.values)
