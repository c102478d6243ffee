"""Batch PIV: one piv.nc per folder, failures reported one line each, resumable, Dask optional."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from shearzone.batch import run_piv_batch
from shearzone.cli import main
from shearzone.data_synthetic import Camera, ErfProfile, synthesize
from shearzone.errors import InputError
from shearzone.piv import run_piv


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """Two small synthetic runs with known truth, and one broken folder."""
    root = tmp_path_factory.mktemp("batch")
    cam = Camera(size_px=(300, 300), mm_per_px=220.0 / 300)
    good = []
    for i, rs in enumerate((60.0, 66.0)):
        good.append(
            synthesize(
                root / f"run{i}",
                ErfProfile(R_s_mm=rs, delta_mm=8.0, amplitude=1.0),
                n_frames=12,
                camera=cam,
                seed=i,
                progress=False,
            )
        )
    bad = root / "broken"
    bad.mkdir()
    (bad / "experiment.toml").write_text("fps = 30.0\nomega_drive = 0.13\n")  # and no frames
    return root, good, bad


def test_batch_measures_each_folder_reports_failures_and_resumes(folders, tmp_path):
    _, good, bad = folders
    lines = []
    out = tmp_path / "piv"
    res = run_piv_batch([good[0], bad, good[1]], out, workers=1, report=lines.append)
    assert [p.name for p in res.written] == ["run0.nc", "run1.nc"]
    assert len(res.failed) == 1 and res.failed[0][0] == bad.absolute()
    assert len(lines) == 1 and "broken" in lines[0] and "failed" in lines[0]
    # The batch writes what a direct run_piv of the folder gives (deterministic measurement).
    direct = run_piv(good[1], progress=False)
    with xr.open_dataset(out / "run1.nc") as ds:
        np.testing.assert_array_equal(ds.omega_norm.values, direct.omega_norm.values)
        truth = xr.load_dataset(good[1] / "truth.nc")
        # 300 px, 12 frames: the inner rings turn with the disk; 3 % is several errors wide
        inner = ds.omega_norm.sel(r=slice(10, 40)).values
        assert np.nanmean(inner) == pytest.approx(
            float(truth.omega_norm.sel(r=25.0, method="nearest")), abs=0.03
        )
    # Rerun: finished folders are kept, untouched; only the broken one is tried again.
    stamp = (out / "run0.nc").stat().st_mtime_ns
    res2 = run_piv_batch([good[0], bad, good[1]], out, workers=1, report=lines.append)
    assert res2.written == () and len(res2.skipped) == 2 and len(res2.failed) == 1
    assert (out / "run0.nc").stat().st_mtime_ns == stamp
    res3 = run_piv_batch([good[0]], out, workers=1, force=True, report=lines.append)
    assert [p.name for p in res3.written] == ["run0.nc"]


def test_batch_cli_expands_a_parent_folder_and_exits_2_on_failure(folders, tmp_path, capsys):
    root, _, _ = folders
    out = tmp_path / "piv"
    status = main(["batch", str(root), "-o", str(out), "--workers", "2", "--quiet"])
    captured = capsys.readouterr()
    assert status == 2  # the broken folder failed ...
    assert captured.err.count("failed") == 1 and "broken" in captured.err
    assert sorted(p.name for p in out.glob("*.nc")) == ["run0.nc", "run1.nc"]  # ... the rest ran
    assert "2 written" in captured.out


@pytest.mark.parametrize("workers", [1, 2])
def test_each_folders_warnings_reach_the_caller_led_by_its_name(folders, tmp_path, workers):
    # in a worker process a warning reaches no terminal, and unnamed it does not say which run
    _, good, _ = folders
    truth = xr.load_dataset(good[0] / "truth.nc")
    # both runs share the camera: an axis 2 px off is moved back by the flow, with a warning
    off = (float(truth.center_px_x) + 2.0, float(truth.center_px_y))
    with pytest.warns(UserWarning) as said:
        res = run_piv_batch(
            good, tmp_path / "piv", workers=workers, center_px=off, mm_per_px=float(truth.mm_per_px)
        )
    assert len(res.written) == 2
    messages = [str(w.message) for w in said]
    for g in good:
        assert sum(m.startswith(f"{g.name}: the flow's axis is") for m in messages) == 1


def test_colliding_names_are_refused(tmp_path):
    (tmp_path / "a" / "run").mkdir(parents=True)
    (tmp_path / "b" / "run").mkdir(parents=True)
    with pytest.raises(InputError, match="distinct names"):
        run_piv_batch([tmp_path / "a" / "run", tmp_path / "b" / "run"], tmp_path / "out")


def test_batch_on_a_local_dask_cluster(folders, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    _, good, bad = folders
    out = tmp_path / "piv"
    lines = []
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False) as cl:
        res = run_piv_batch(
            [good[0], bad, good[1]], out, scheduler=cl.scheduler_address, report=lines.append
        )
    assert [p.name for p in res.written] == ["run0.nc", "run1.nc"]
    assert len(lines) == 1 and "broken" in lines[0]
    direct = run_piv(good[0], progress=False)
    with xr.open_dataset(out / "run0.nc") as ds:
        np.testing.assert_array_equal(ds.omega_norm.values, direct.omega_norm.values)


def test_runs_in_threads_of_one_process_keep_their_own_warnings(monkeypatch):
    # a Dask worker runs tasks in threads of one process; warnings.catch_warnings is the
    # process's, so two runs at once would record each other's warnings (or lose them)
    import threading
    import time
    import warnings

    import shearzone.piv
    from shearzone.batch import _piv_task

    def fake_run_piv(folder, **_):
        warnings.warn(f"{folder} first", UserWarning, stacklevel=1)
        time.sleep(0.05)  # the other threads' runs would start here, were they let
        warnings.warn(f"{folder} second", UserWarning, stacklevel=1)
        return xr.Dataset()

    monkeypatch.setattr(shearzone.piv, "run_piv", fake_run_piv)
    said = {}

    def task(name):
        said[name] = _piv_task(name, {})[1]

    threads = [threading.Thread(target=task, args=(f"run{i}",)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for name, got in said.items():
        assert got == [(UserWarning, f"{name} first"), (UserWarning, f"{name} second")]
    assert len(said) == 4
