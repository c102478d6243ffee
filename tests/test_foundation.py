"""The shared plumbing: experiment.toml, atomic outputs, the CLI's error contract, progress."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import threading

import numpy as np
import pytest
import xarray as xr

from shearzone._files import (
    atomic_folder,
    atomic_path,
    check_labelled,
    write_netcdf_atomic,
)
from shearzone._progress import Progress
from shearzone._stderr import quiet_stderr
from shearzone.cli import main
from shearzone.errors import InputError, OutputExistsError
from shearzone.experiment import Experiment, merge_overrides, read_experiment, write_experiment


def test_experiment_round_trip(tmp_path):
    exp = Experiment(
        fps=30.0, omega_drive=0.13, fill_height_mm=20.25, center_px=(499.5, 499.5), mm_per_px=0.2
    )
    write_experiment(exp, tmp_path)
    assert read_experiment(tmp_path) == exp


def test_experiment_defaults_without_file(tmp_path):
    assert read_experiment(tmp_path) == Experiment()


def test_experiment_unknown_key_is_an_error(tmp_path):
    (tmp_path / "experiment.toml").write_text("fps = 30\nomega_driv = 0.13\n")
    with pytest.raises(InputError, match=r"unknown key.*omega_driv"):
        read_experiment(tmp_path)


@pytest.mark.parametrize(
    "text, match",
    [
        ("fps = -3\n", "fps must be a positive"),
        ("cell_radius_mm = 50\n", "split_radius_mm .* must be smaller"),
        ("center_px = [1.0]\n", "center_px must be two numbers"),
        ("fps = [\n", "not valid TOML"),
        ("fps = 'thirty'\n", "fps must be a positive"),
        ("fps = true\n", "fps must be a positive"),  # a TOML boolean is no frame rate
        ("fill_height_mm = 120\n", "fill_height_mm .* must be smaller than cell_radius_mm"),
        ("pressure_ratio = 'x'\n", "pressure_ratio must be >= 0"),
        ("center_px = 5\n", "center_px must be two numbers"),
    ],
)
def test_experiment_bad_values(tmp_path, text, match):
    (tmp_path / "experiment.toml").write_text(text)
    with pytest.raises(InputError, match=match):
        read_experiment(tmp_path)


def test_numpy_numbers_are_numbers_and_stored_as_floats():
    # a calibration read from an array is a NumPy scalar (float32 is no Python float); a NumPy
    # boolean is no more a frame rate than a TOML one
    exp = Experiment(fps=np.float32(30), mm_per_px=np.float32(0.25), center_px=(np.int64(3), 4))
    assert exp.fps == 30.0 and type(exp.fps) is float
    assert exp.mm_per_px == pytest.approx(0.25) and type(exp.mm_per_px) is float
    assert exp.center_px == (3.0, 4.0) and all(type(v) is float for v in exp.center_px)
    with pytest.raises(InputError, match="fps must be a positive"):
        Experiment(fps=np.True_)


def test_arrays_of_numbers_are_numbers():
    # truth.nc holds the scale as a 0-d variable, and an axis computed with NumPy is an array:
    # both are what they hold; an array of the wrong shape, or of booleans, is still refused
    truth = xr.Dataset({"mm_per_px": 0.22, "center": ("xy", [499.5, 500.25])})
    exp = Experiment(mm_per_px=truth.mm_per_px, center_px=truth.center.values, fps=np.array(30))
    assert exp.mm_per_px == 0.22 and type(exp.mm_per_px) is float
    assert exp.center_px == (499.5, 500.25) and all(type(v) is float for v in exp.center_px)
    assert exp.fps == 30.0 and type(exp.fps) is float
    assert Experiment(center_px=truth.center).center_px == (499.5, 500.25)
    assert Experiment(center_px=[truth.center[0], truth.center[1]]).center_px == (499.5, 500.25)
    with pytest.raises(InputError, match="mm_per_px must be a positive number"):
        Experiment(mm_per_px=np.array([0.2, 0.3]))
    with pytest.raises(InputError, match="fps must be a positive number"):
        Experiment(fps=np.array(True))
    with pytest.raises(InputError, match="center_px must be two numbers"):
        Experiment(center_px=np.array([1.0, 2.0, 3.0]))


def test_overrides_beat_file():
    exp = merge_overrides(Experiment(fps=30.0), fps=60.0, omega_drive=None)
    assert exp.fps == 60.0 and exp.omega_drive is None


def _labelled() -> xr.Dataset:
    return xr.Dataset(
        {"a": ("r", np.arange(3.0), {"units": "1", "long_name": "a"})},
        coords={"r": ("r", np.arange(3.0), {"units": "mm", "long_name": "radius"})},
    )


def test_netcdf_written_atomically_and_labelled(tmp_path):
    path = write_netcdf_atomic(_labelled(), tmp_path / "x.nc")
    with xr.open_dataset(path) as ds:
        assert "shearzone_version" in ds.attrs
        assert float(ds.a[2]) == 2.0
    assert [p.name for p in tmp_path.iterdir()] == ["x.nc"]


def test_unlabelled_variable_refused_and_nothing_written(tmp_path):
    ds = _labelled()
    ds["b"] = ("r", np.zeros(3))
    with pytest.raises(InputError, match="'b' has no 'units'"):
        write_netcdf_atomic(ds, tmp_path / "x.nc")
    assert not list(tmp_path.iterdir())
    with pytest.raises(InputError):
        check_labelled(ds)


def test_atomic_folder_leaves_nothing_on_failure(tmp_path):
    out = tmp_path / "out"
    with pytest.raises(RuntimeError), atomic_folder(out) as tmp:
        (tmp / "f").write_text("x")
        raise RuntimeError("crash")
    assert not out.exists()
    assert not list(tmp_path.iterdir())


def test_atomic_folder_refuses_non_empty_without_force(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "old").write_text("x")
    with pytest.raises(OutputExistsError, match="--force"), atomic_folder(out):
        pass
    with atomic_folder(out, force=True) as tmp:
        (tmp / "new").write_text("y")
    assert sorted(p.name for p in out.iterdir()) == ["new"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_progress_silent_when_not_a_terminal():
    buf = io.StringIO()
    with Progress(10, "x", stream=buf) as bar:
        for _ in range(10):
            bar.update()
    assert buf.getvalue() == ""
    buf = io.StringIO()
    with Progress(2, "x", stream=buf, enabled=True) as bar:
        bar.update(2)
    assert "2/2" in buf.getvalue()


def test_cli_usage_error_is_one_line_and_status_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["model", "-o", "unused.nc", "--no-such-option"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no-such-option" in err


def test_console_script_runs():
    out = subprocess.run(
        [sys.executable, "-m", "shearzone", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    for cmd in ("synth", "piv", "model", "compare", "sweep", "demo"):
        assert cmd in out.stdout


def test_atomic_path_removes_its_temporary_on_interrupt(tmp_path):
    (tmp_path / "x.txt").write_text("old")
    with pytest.raises(KeyboardInterrupt), atomic_path(tmp_path / "x.txt") as tmp:
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert [p.name for p in tmp_path.iterdir()] == ["x.txt"]
    assert (tmp_path / "x.txt").read_text() == "old"


def test_quiet_stderr_passes_text_on_success_and_drops_it_on_failure(capfd):
    with quiet_stderr():
        os.write(2, b"kept\n")
    with quiet_stderr() as q:
        os.write(2, b"libfoo error: dropped\n")
        q.drop()
    with pytest.raises(ValueError), quiet_stderr():
        os.write(2, b"also dropped\n")
        raise ValueError
    os.write(2, b"after\n")
    assert capfd.readouterr().err == "kept\nafter\n"


def test_quiet_stderr_nested_across_threads_restores_stderr(capfd):
    """Concurrent windows share one redirection; stderr works after all of them."""
    barrier = threading.Barrier(4)

    def work():
        with quiet_stderr() as q:
            barrier.wait()
            os.write(2, b"x")
            q.drop()

    threads = [threading.Thread(target=work) for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    os.write(2, b"visible\n")
    assert capfd.readouterr().err == "visible\n"
