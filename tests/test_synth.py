"""The synthetic rotating-grain footage: folder contract, truth, rendering fidelity, bad input."""

from __future__ import annotations

import dataclasses
import math

import cv2
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from shearzone.cli import main
from shearzone.data_synthetic import (
    Camera,
    ErfProfile,
    Look,
    Scene,
    TabulatedProfile,
    omega0_norm,
    profile_shape,
    render_frames,
    render_grains,
    synthesize,
    truth_dataset,
)
from shearzone.errors import InputError, OutputExistsError
from shearzone.experiment import read_experiment

ENGINES = ["numba", "numpy"]

# A small cell so the tests render in milliseconds: R = 20 mm on 96 px (0.458 mm/px, beads ~4 px).
SMALL = Scene(cell_radius_mm=20.0, split_radius_mm=15.0, fill_height_mm=5.0)
SMALL_CAM = Camera(size_px=(96, 96))


def _centroid(img: np.ndarray) -> tuple[float, float]:
    yy, xx = np.indices(img.shape)
    m = img.sum()
    return float((img * xx).sum() / m), float((img * yy).sum() / m)


@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("axis", ["x", "y"])
def test_subpixel_shift_moves_centroid_exactly(engine, axis):
    # One bead (radius 4.5 px: 2 mm at 0.22 mm/px) moved by k/10 px, k = 0..10, on a black
    # background. The bead profile is analytic and band-limited (Gaussian edge, sigma 0.8 px),
    # so the sampled centroid must follow the true shift. Tolerance 0.01 px as asked; the
    # measured error is ~1e-5 px (edge truncation at 4 sigma, exp(-8) of the edge weight).
    x0, y0 = 20.13, 19.71
    base = None
    for k in range(11):
        dx, dy = (k / 10, 0.0) if axis == "x" else (0.0, k / 10)
        img = render_grains([x0 + dx], [y0 + dy], [4.5], shape=(41, 41), engine=engine)
        cx, cy = _centroid(img)
        if base is None:
            base = (cx, cy)
        assert cx - base[0] == pytest.approx(dx, abs=0.01)
        assert cy - base[1] == pytest.approx(dy, abs=0.01)
        # and much better than asked: a regression guard on the renderer's smoothness
        assert abs(cx - base[0] - dx) < 1e-3 and abs(cy - base[1] - dy) < 1e-3


def test_sharp_rendering_is_aliased():
    # The sharp mode point-samples a hard disc: its centroid locks toward whole pixels, which
    # is the point of the mode (a peak-locking test case for PIV).
    errs = []
    for k in range(11):
        img = render_grains([20.0 + k / 10], [20.0], [4.5], shape=(41, 41), sharp=True)
        errs.append(
            _centroid(img)[0]
            - _centroid(render_grains([20.0], [20.0], [4.5], shape=(41, 41), sharp=True))[0]
            - k / 10
        )
    assert max(abs(e) for e in errs) > 0.02


def test_engines_give_the_same_image(rng):
    n = 60
    x = rng.uniform(-5, 70, n)
    y = rng.uniform(-5, 50, n)
    a = rng.uniform(2, 6, n)
    alb = rng.uniform(0.8, 1.2, n)
    for sharp in (False, True):
        imgs = [
            render_grains(x, y, a, albedo=alb, shape=(48, 64), sharp=sharp, engine=e)
            for e in ENGINES
        ]
        np.testing.assert_allclose(imgs[0], imgs[1], rtol=0, atol=1e-12)


@pytest.mark.parametrize("engine", ENGINES)
def test_frames_reproducible_and_seeded(engine):
    kw = dict(n_frames=3, scene=SMALL, camera=SMALL_CAM, engine=engine)
    a = list(render_frames(seed=3, **kw))
    b = list(render_frames(seed=3, **kw))
    c = list(render_frames(seed=4, **kw))
    assert len(a) == 3 and a[0].shape == (96, 96) and a[0].dtype == np.uint8
    for fa, fb in zip(a, b, strict=True):
        np.testing.assert_array_equal(fa, fb)
    assert not np.array_equal(a[0], c[0])


def test_engines_agree_on_whole_frames():
    kw = dict(n_frames=2, scene=SMALL, camera=SMALL_CAM, seed=1, look=Look.clean())
    for fa, fb in zip(
        render_frames(engine="numba", **kw), render_frames(engine="numpy", **kw), strict=True
    ):
        assert np.abs(fa.astype(int) - fb.astype(int)).max() <= 1  # rounding ties only


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_rotation_sense_and_axis_on_screen(sense):
    # Solid-body rotation about an off-centre axis, 0.3 rad between the two frames. OpenCV's
    # rotation matrix turns counter-clockwise on screen for a positive angle about `center`.
    profile = TabulatedProfile((0.0, 100.0), (1.0, 1.0))
    scene = Scene(cell_radius_mm=20.0, split_radius_mm=15.0, fill_height_mm=5.0, omega_drive=0.3)
    cam = Camera(size_px=(120, 100), center_px=(57.3, 48.6), fps=1.0, rotation_sense=sense)
    f0, f1 = render_frames(profile, n_frames=2, scene=scene, camera=cam, look=Look.clean(), seed=0)
    yy, xx = np.indices(f0.shape)
    grains = np.hypot(xx - 57.3, yy - 48.6) < 20.0 / cam.scale(scene) - 3  # not the still wall
    scores = {}
    for s, deg in (("ccw", 0.3 * 180 / math.pi), ("cw", -0.3 * 180 / math.pi)):
        m = cv2.getRotationMatrix2D((57.3, 48.6), deg, 1.0)
        rot = cv2.warpAffine(f0.astype(np.float32), m, (120, 100), flags=cv2.INTER_LINEAR)
        scores[s] = np.corrcoef(rot[grains], f1[grains].astype(np.float32))[0, 1]
    # the highlights stay towards the lamp, so a rotated frame is not a perfect match
    assert scores[sense] > 0.8 > 0.3 > scores["cw" if sense == "ccw" else "ccw"]


def test_synthesize_writes_the_folder(tmp_path):
    out = synthesize(
        tmp_path / "run", n_frames=4, scene=SMALL, camera=Camera(size_px=(80, 64)), seed=2
    )
    names = sorted(p.name for p in out.iterdir())
    assert names == ["experiment.toml"] + [f"frame_{n:06d}.png" for n in range(4)] + ["truth.nc"]
    exp = read_experiment(out)
    assert exp.fps == 30.0 and exp.omega_drive == 0.13
    assert exp.cell_radius_mm == 20.0 and exp.fill_height_mm == 5.0
    assert exp.center_px == (39.5, 31.5)
    assert exp.mm_per_px == pytest.approx(1.1 * 20 / 32)
    img = cv2.imread(str(out / "frame_000000.png"), cv2.IMREAD_UNCHANGED)
    assert img.shape == (64, 80) and img.dtype == np.uint8
    with xr.open_dataset(out / "truth.nc") as ds:
        for name, var in ds.variables.items():  # the house rule for every result variable
            assert "units" in var.attrs and "long_name" in var.attrs, name
        assert float(ds.center_px_x) == 39.5 and float(ds.center_px_y) == 31.5
        assert float(ds.R_s_mm) == 60.0 and float(ds.delta_mm) == 10.0
        assert ds.attrs["seed"] == 2 and ds.attrs["fps"] == 30.0
        assert ds.attrs["rotation_sense_on_screen"] == "ccw"
        np.testing.assert_allclose(ds.omega, ds.omega_norm * 0.13)


def test_wall_is_where_grains_end():
    # Mean grey in thin rings: the bright stationary rim starts at R (20 mm), not before.
    cam = Camera(size_px=(200, 200), mm_per_px=0.25)
    (f,) = render_frames(n_frames=1, scene=SMALL, camera=cam, look=Look.clean(), seed=0)
    yy, xx = np.indices(f.shape)
    r = np.hypot(xx - 99.5, yy - 99.5) * 0.25
    inside = f[(r > 17) & (r < 19.5)].mean()
    rim = f[(r > 20.5) & (r < 23)].mean()
    outside = f[r > 27].mean()
    assert rim > 1.5 * inside and rim > 5 * outside


def test_no_calibration_and_formats(tmp_path):
    out = synthesize(
        tmp_path / "t",
        n_frames=2,
        scene=SMALL,
        camera=Camera(size_px=(64, 64), bit_depth=16),
        image_format="tiff",
        calibration=False,
    )
    exp = read_experiment(out)
    assert exp.center_px is None and exp.mm_per_px is None
    img = cv2.imread(str(out / "frame_000001.tiff"), cv2.IMREAD_UNCHANGED)
    assert img.dtype == np.uint16 and img.ndim == 2 and img.max() > 255
    out = synthesize(tmp_path / "j", n_frames=1, scene=SMALL, camera=SMALL_CAM, image_format="jpg")
    img = cv2.imread(str(out / "frame_000000.jpg"), cv2.IMREAD_UNCHANGED)
    assert img.ndim == 3 and img.shape[2] == 3


def test_glare_is_stationary():
    kw = dict(n_frames=3, scene=SMALL, camera=SMALL_CAM, seed=5)
    plain = list(render_frames(look=Look.clean(), **kw))
    glare = list(render_frames(look=Look.clean(glare=0.3), **kw))
    diffs = [g.astype(int) - p.astype(int) for g, p in zip(glare, plain, strict=True)]
    assert diffs[0].max() > 20
    assert np.abs(diffs[2] - diffs[0]).max() <= 1


def test_erf_truth_numbers():
    p = ErfProfile(R_s_mm=60.0, delta_mm=10.0, amplitude=0.5)
    assert omega0_norm(p) == pytest.approx(0.5, abs=1e-12)
    # near the axis: an erf centred at 2 mm; check against a direct numerical integral
    q = ErfProfile(R_s_mm=2.0, delta_mm=3.0)
    r = np.linspace(0, 5, 200001)
    ref = np.trapezoid(q.omega_norm(r) * r, r) / 12.5
    assert omega0_norm(q) == pytest.approx(ref, abs=1e-8)
    ds = truth_dataset(q, scene=SMALL, camera=SMALL_CAM)
    assert float(ds.omega0_norm) == pytest.approx(ref, abs=1e-8)
    assert float(ds.omega0) == pytest.approx(ref * 0.13, abs=1e-9)


def test_tabulated_shape_convention_matches_erf():
    erf = ErfProfile(R_s_mm=55.0, delta_mm=8.0)
    r = np.linspace(0, 100, 201)
    tab = TabulatedProfile(tuple(r), tuple(erf.omega_norm(r)))
    fine = np.linspace(0, 100, 20001)
    r_s, delta = profile_shape(tab, fine)
    assert r_s == pytest.approx(55.0, abs=0.05)  # PCHIP on a 0.5 mm table
    assert delta == pytest.approx(8.0, rel=2e-3)
    np.testing.assert_allclose(tab.omega_norm(fine), erf.omega_norm(fine), atol=2e-4)


def test_profile_from_model_nc_and_text(tmp_path):
    r = np.linspace(0, 100, 101)
    w = ErfProfile(R_s_mm=40.0, delta_mm=6.0).omega_norm(r)
    xr.Dataset(
        {"omega_norm": ("r", w, {"units": "1", "long_name": "x"})},
        coords={"r": ("r", r, {"units": "mm", "long_name": "r"})},
    ).to_netcdf(tmp_path / "model.nc")
    tab = TabulatedProfile.from_file(tmp_path / "model.nc")
    assert tab.omega_norm(np.array([40.0]))[0] == pytest.approx(0.5, abs=1e-3)
    text = "# r_mm omega_norm\nr_mm,omega_norm\n" + "\n".join(
        f"{a},{b}" for a, b in zip(r, w, strict=True)
    )
    (tmp_path / "p.csv").write_text(text)
    assert TabulatedProfile.from_file(tmp_path / "p.csv") == tab.__class__(
        tab.r_mm, tab.omega_norm_values, source=str(tmp_path / "p.csv")
    )


def test_rearrangement_only_where_sheared():
    from shearzone.data_synthetic._motion import trajectories
    from shearzone.data_synthetic._state import scene_state

    scene = Scene(cell_radius_mm=20.0, split_radius_mm=15.0, fill_height_mm=5.0, rearrangement=20.0)
    sc = scene_state(ErfProfile(R_s_mm=12.0, delta_mm=2.0), scene, SMALL_CAM, Look(), 0, "numpy")
    last = list(trajectories(sc, 30))[-1]
    phi, r, albedo = last.phi, last.r_mm, last.albedo
    exact = sc.packing.phi0 + sc.omega_grain * 29 / 30
    moved = np.abs(phi - exact) > 1e-12
    zone = np.abs(sc.packing.r_mm - 12.0) < 2.0
    calm = sc.packing.r_mm < 4.0
    assert moved[zone].mean() > 0.3
    assert not moved[calm].any() and np.array_equal(albedo[calm], sc.packing.albedo[calm])
    # offsets are bounded (redrawn, not accumulated) and grains stay inside the wall
    d = scene.grain_diameter_mm
    assert np.all(np.abs(r - sc.packing.r_mm) <= 0.3 * d + 1e-12)
    assert np.all(np.abs(phi - exact) * np.maximum(r, d) <= 0.6 * d + 1e-12)
    assert np.all(r <= 20.0 - sc.packing.radius_mm + 1e-12)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "make, match",
    [
        (lambda: Scene(cell_radius_mm=-1.0), "cell_radius_mm"),
        (lambda: Scene(fill_height_mm=100.0), "fill_height_mm .* smaller than"),
        (lambda: Scene(split_radius_mm=120.0), "split_radius_mm .* smaller than"),
        (lambda: ErfProfile(delta_mm=0.0), "delta_mm .* > 0"),
        (lambda: ErfProfile(amplitude=1.5), r"amplitude .* \[0, 1\]"),
        (lambda: ErfProfile(R_s_mm=float("nan")), "R_s_mm"),
        (lambda: Camera(size_px=(0, 10)), "size_px"),
        (lambda: Camera(rotation_sense="up"), "rotation_sense"),  # type: ignore[arg-type]
        (lambda: Look(blur_px=0.1), "blur_px"),
        (lambda: TabulatedProfile((0.0, 0.0), (1.0, 1.0)), "strictly increasing"),
    ],
)
def test_bad_parameters(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_bad_synthesize_leaves_nothing(tmp_path):
    with pytest.raises(InputError, match="image_format"):
        synthesize(tmp_path / "x", n_frames=1, scene=SMALL, camera=SMALL_CAM, image_format="gif")
    with pytest.raises(InputError, match="n_frames"):
        synthesize(tmp_path / "x", n_frames=0, scene=SMALL, camera=SMALL_CAM)
    with pytest.raises(InputError, match="JPEG"):
        synthesize(
            tmp_path / "x",
            n_frames=1,
            scene=SMALL,
            camera=Camera(size_px=(64, 64), bit_depth=16),
            image_format="jpg",
        )
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "keep").write_text("x")
    with pytest.raises(OutputExistsError, match="--force"):
        synthesize(tmp_path / "full", n_frames=1, scene=SMALL, camera=SMALL_CAM)
    assert sorted(p.name for p in tmp_path.rglob("*")) == ["full", "keep"]


def test_unreadable_profile_file(tmp_path):
    (tmp_path / "bad.nc").write_text("not netcdf")
    with pytest.raises(InputError, match=r"bad\.nc: cannot read"):
        TabulatedProfile.from_file(tmp_path / "bad.nc")
    with pytest.raises(InputError, match="does not exist"):
        TabulatedProfile.from_file(tmp_path / "missing.txt")
    (tmp_path / "t.txt").write_text("1 2 3\n")
    with pytest.raises(InputError, match="2 columns"):
        TabulatedProfile.from_file(tmp_path / "t.txt")


# ---------------------------------------------------------------- command line
SMALL_ARGS = [
    "--cell-radius-mm",
    "20",
    "--split-radius-mm",
    "15",
    "--fill-height-mm",
    "5",
    "--size",
    "64",
    "48",
]


def test_cli_writes_a_readable_folder(tmp_path, capsys):
    out = tmp_path / "cli"
    status = main(
        [
            "synth",
            str(out),
            "--frames",
            "3",
            "--seed",
            "7",
            "--rotation-sense",
            "cw",
            "--center-px",
            "30.5",
            "22.25",
            *SMALL_ARGS,
        ]
    )
    assert status == 0
    assert len(list(out.glob("frame_*.png"))) == 3
    assert read_experiment(out).center_px == (30.5, 22.25)
    with xr.open_dataset(out / "truth.nc") as ds:
        assert ds.attrs["rotation_sense_on_screen"] == "cw" and ds.attrs["seed"] == 7
        assert float(ds.center_px_y) == 22.25


@pytest.mark.parametrize(
    "extra, word",
    [
        (["--cell-radius-mm", "-3"], "cell_radius_mm"),
        (["--delta-mm", "0"], "delta_mm"),
        (["--amplitude", "2"], "amplitude"),
        (["--fill-height-mm", "30"], "fill_height_mm"),
        (["--profile-file", "nope.nc"], "nope.nc"),
        (["--frames", "0"], "frames"),
    ],
)
def test_cli_bad_input_exit_2_one_line(tmp_path, capsys, extra, word):
    status = main(["synth", str(tmp_path / "o"), *SMALL_ARGS, *extra])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and word in err
    assert list(tmp_path.iterdir()) == []


def test_cli_existing_folder_needs_force(tmp_path, capsys):
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "f").write_text("x")
    assert main(["synth", str(tmp_path / "o"), *SMALL_ARGS, "--frames", "1"]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["synth", str(tmp_path / "o"), *SMALL_ARGS, "--frames", "1", "--force"]) == 0
    assert not (tmp_path / "o" / "f").exists()


@pytest.mark.parametrize("engine", ENGINES)
def test_calibration_from_the_wall_matches_truth(engine):
    # The bright rim closes a loop around the cell: filling it gives the disc r < R + wall;
    # its centroid must be the recorded axis and its area the recorded scale. Off-centre axis,
    # non-square frame. Tolerances: a binary disc of radius ~60 px has centroid jitter of a few
    # 0.01 px and an area-radius error of ~0.1 px from pixelisation.
    from scipy import ndimage

    cam = Camera(size_px=(150, 130), mm_per_px=0.45, center_px=(71.3, 62.8))
    (f,) = render_frames(n_frames=1, scene=SMALL, camera=cam, look=Look.clean(), engine=engine)
    disc = ndimage.binary_fill_holes(f > 0.3 * 255)
    lab, _ = ndimage.label(disc)
    disc = lab == lab[63, 71]
    cy, cx = ndimage.center_of_mass(disc)
    truth = truth_dataset(scene=SMALL, camera=cam)
    assert cx == pytest.approx(float(truth.center_px_x), abs=0.1)
    assert cy == pytest.approx(float(truth.center_px_y), abs=0.1)
    r_px = math.sqrt(disc.sum() / math.pi)
    assert r_px * float(truth.mm_per_px) == pytest.approx(
        20.0 + SMALL.wall_width_mm, abs=0.2 * 0.45
    )


def test_flicker_changes_the_mean_grey_frame_to_frame():
    kw = dict(n_frames=6, scene=SMALL, camera=SMALL_CAM, seed=1)
    steady = [f.mean() for f in render_frames(look=Look.clean(), **kw)]
    flicker = [f.mean() for f in render_frames(look=Look.clean(flicker=0.05), **kw)]
    assert np.std(flicker) > 5 * np.std(steady)


def test_axis_outside_the_frame_renders_the_visible_part():
    cam = Camera(size_px=(64, 48), mm_per_px=0.2, center_px=(-20.0, 24.0))
    (f,) = render_frames(n_frames=1, scene=SMALL, camera=cam, look=Look.clean())
    assert f.shape == (48, 64) and f[:, :10].mean() > f[:, -5:].mean()


def test_cli_profile_file(tmp_path, capsys):
    (tmp_path / "p.txt").write_text("0 0.5\n30 0.5\n")
    assert (
        main(
            [
                "synth",
                str(tmp_path / "ok"),
                *SMALL_ARGS,
                "--frames",
                "1",
                "--profile-file",
                str(tmp_path / "p.txt"),
            ]
        )
        == 0
    )
    with xr.open_dataset(tmp_path / "ok" / "truth.nc") as ds:
        assert float(ds.omega0_norm) == pytest.approx(0.5)
        assert np.isnan(float(ds.R_s_mm))  # no shear: no zone
    (tmp_path / "bad.txt").write_text("0 0.5\n0 x\n")
    assert (
        main(
            [
                "synth",
                str(tmp_path / "no"),
                *SMALL_ARGS,
                "--profile-file",
                str(tmp_path / "bad.txt"),
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.txt" in err
    assert not (tmp_path / "no").exists()


def test_cli_clean_with_explicit_nuisance(tmp_path):
    out = tmp_path / "c"
    assert (
        main(["synth", str(out), *SMALL_ARGS, "--frames", "1", "--clean", "--flicker", "0.02"]) == 0
    )
    with xr.open_dataset(out / "truth.nc") as ds:
        assert ds.attrs["flicker"] == 0.02 and ds.attrs["read_noise"] == 0.0
        assert ds.attrs["vignetting"] == 0.0


@settings(max_examples=15, deadline=None)
@given(
    x=st.floats(10.0, 11.0),
    y=st.floats(10.0, 11.0),
    shift=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
    radius=st.floats(2.0, 6.0),
    blur=st.floats(0.7, 1.5),
)
def test_centroid_follows_any_subpixel_shift(x, y, shift, radius, blur):
    # Property form of the sub-pixel test: any bead size and blur >= 0.7 px, any shift;
    # tolerance 0.01 px as asked (the analytic profile gives errors of order 1e-4 px or less).
    shape = (32, 32)
    a = _centroid(render_grains([x + 5], [y + 5], [radius], shape=shape, blur_px=blur))
    b = _centroid(
        render_grains([x + 5 + shift[0]], [y + 5 + shift[1]], [radius], shape=shape, blur_px=blur)
    )
    assert b[0] - a[0] == pytest.approx(shift[0], abs=0.01)
    assert b[1] - a[1] == pytest.approx(shift[1], abs=0.01)


@pytest.mark.parametrize("sense", ["ccw", "cw"])
def test_ring_correlation_recovers_the_truth(sense):
    # End-to-end self-check of motion, axis, scale and sense: a crude ring cross-correlation
    # (cubic-spline sampling on 5 circles spanning 1 mm, FFT correlation, parabolic peak) on
    # two clean frames 1 s apart must give the truth's omega(r)/Omega. Tolerance 0.03: the
    # 1 mm band spans a range of omega in the shear zone (delta = 3 mm) and the peak fit is
    # crude; errors measured here are <= 0.015.
    from scipy import ndimage

    profile = ErfProfile(R_s_mm=10.0, delta_mm=3.0)
    cam = Camera(size_px=(240, 240), fps=1.0, center_px=(121.3, 118.6), rotation_sense=sense)
    f0, f1 = render_frames(profile, n_frames=2, scene=SMALL, camera=cam, look=Look.clean())
    truth = truth_dataset(profile, scene=SMALL, camera=cam)
    s = float(truth.mm_per_px)
    cx, cy = float(truth.center_px_x), float(truth.center_px_y)
    sign = 1.0 if truth.attrs["rotation_sense_on_screen"] == "ccw" else -1.0
    n = 2048
    th = np.arange(n) * 2 * np.pi / n

    def ring(img, r_mm):
        out = np.zeros(n)
        for dr in np.linspace(-0.5, 0.5, 5):
            rp = (r_mm + dr) / s
            v = ndimage.map_coordinates(
                img.astype(float), [cy - sign * rp * np.sin(th), cx + rp * np.cos(th)], order=3
            )
            out += v - v.mean()
        return out

    for r in (3.0, 6.0, 9.0, 10.0, 11.0, 14.0, 17.0):
        c = np.fft.irfft(np.conj(np.fft.rfft(ring(f0, r))) * np.fft.rfft(ring(f1, r)), n)
        k = int(np.argmax(c))
        cm, c0, cp = c[k - 1], c[k], c[(k + 1) % n]
        peak = k + 0.5 * (cm - cp) / (cm - 2 * c0 + cp)
        peak = peak - n if peak > n / 2 else peak
        omega_norm = peak * 2 * np.pi / n / SMALL.omega_drive  # 1 s between the frames
        assert omega_norm == pytest.approx(float(truth.omega_norm.interp(r=r)), abs=0.03)


def test_frame_indices_render_the_same_frames():
    kw = dict(scene=dataclasses.replace(SMALL, rearrangement=5.0), camera=SMALL_CAM, seed=2)
    allf = list(render_frames(n_frames=8, **kw))
    some = list(render_frames(frame_indices=[2, 7], **kw))
    np.testing.assert_array_equal(some[0], allf[2])
    np.testing.assert_array_equal(some[1], allf[7])
    with pytest.raises(InputError, match="strictly increasing"):
        render_frames(frame_indices=[3, 3], **kw)
    with pytest.raises(InputError, match="exactly one"):
        render_frames(n_frames=2, frame_indices=[1], **kw)


def test_failure_while_writing_leaves_nothing(tmp_path, monkeypatch):
    from shearzone.data_synthetic import _folder

    calls = []

    def broken(path, frame, fmt):
        calls.append(path)
        if len(calls) == 2:
            raise OSError("disk full")
        cv2.imwrite(str(path), frame)

    monkeypatch.setattr(_folder, "write_frame", broken)
    with pytest.raises(OSError, match="disk full"):
        synthesize(tmp_path / "o", n_frames=3, scene=SMALL, camera=SMALL_CAM)
    assert list(tmp_path.iterdir()) == []


def _model_nc(path, *, fill_height_mm=20.25):
    """A file laid out as ``shearzone model`` writes model.nc, with a partial-slip profile.

    Bands are closed with probability 0.6 and otherwise end at a Gaussian radius N(60, 6) mm:
    omega_norm = 0.4 P(end > r), on the model's lattice of columns 75/38 mm apart.
    """
    from scipy.special import ndtr

    r = np.arange(52) * (75.0 / 38.0)
    h = np.array([0.0, 10.0, 20.25])
    w = 0.4 * (1.0 - ndtr((r - 60.0) / 6.0))
    xr.Dataset(
        {
            "omega_norm": ("r", w, {"units": "1", "long_name": "surface angular velocity / Omega"}),
            "omega_norm_err": ("r", 0.01 * w, {"units": "1", "long_name": "its error"}),
            "band_density": (("h", "r"), np.zeros((3, r.size)), {"units": "1", "long_name": "x"}),
            "omega0_norm": ((), 0.4, {"units": "1", "long_name": "omega0 / Omega"}),
        },
        coords={
            "r": ("r", r, {"units": "mm", "long_name": "radius (lattice column)"}),
            "h": ("h", h, {"units": "mm", "long_name": "height above the bottom"}),
        },
        attrs={
            "variant": "fluctuating",
            "mu_rel": 0.4,
            "fill_height_mm": fill_height_mm,
            "pressure_ratio": 0.0,
            "cell_radius_mm": 100.0,
            "split_radius_mm": 75.0,
            "distribution": "uniform[0, 1)",
        },
    ).to_netcdf(path)
    return r, w


def test_synth_renders_a_model_profile_and_truth_carries_it(tmp_path, capsys):
    r, w = _model_nc(tmp_path / "model.nc")
    out = tmp_path / "run"
    argv = ["synth", str(out), "--profile-file", str(tmp_path / "model.nc"), "--frames", "3"]
    assert main([*argv, "--size", "300", "300", "--grain-diameter-mm", "4"]) == 0
    assert len(list(out.glob("frame_*.png"))) == 3
    with xr.open_dataset(out / "truth.nc") as ds:
        # the table exactly as the model wrote it, and the model's parameters with it
        np.testing.assert_array_equal(ds.profile_r.values, r)
        np.testing.assert_array_equal(ds.profile_omega_norm.values, w)
        assert ds.attrs["profile_mu_rel"] == 0.4 and ds.attrs["profile_variant"] == "fluctuating"
        # the rendered profile is the table's interpolant: 0.4 on the plateau (to 1e-16) ...
        assert float(ds.omega0_norm) == pytest.approx(0.4, abs=1e-12)
        # ... and through every row of the table (PCHIP interpolates)
        tab = TabulatedProfile(tuple(r), tuple(w))
        np.testing.assert_allclose(tab.omega_norm(r), w, rtol=0, atol=1e-15)
        np.testing.assert_allclose(ds.omega_norm.values, tab.omega_norm(ds.r.values), atol=0)
    # a model solved for another cell is refused, not recorded under the wrong H
    _model_nc(tmp_path / "other.nc", fill_height_mm=30.0)
    argv = ["synth", str(tmp_path / "o2"), "--profile-file", str(tmp_path / "other.nc")]
    capsys.readouterr()
    assert main([*argv, "--frames", "2", "--size", "300", "300", "--grain-diameter-mm", "4"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--fill-height-mm 30" in err
    assert not (tmp_path / "o2").exists()


def test_profile_file_in_other_units_is_refused(tmp_path):
    r = np.linspace(0, 0.1, 11)
    xr.Dataset(
        {"omega_norm": ("r", np.linspace(1, 0, 11), {"units": "1", "long_name": "x"})},
        coords={"r": ("r", r, {"units": "m", "long_name": "r"})},
    ).to_netcdf(tmp_path / "metres.nc")
    with pytest.raises(InputError, match="'r' is in 'm'; 'mm' is expected"):
        TabulatedProfile.from_file(tmp_path / "metres.nc")


def test_bead_edge_over_the_wall_adds_light_without_hiding_the_wall():
    """Blurring is linear: across a bead that touches the wall (both edges at x = 0, blurred by
    the same Gaussian), the image is the blur of the sharp scene, ``bead (1 - Phi) + wall Phi``.
    The beads hide only the gaps' layer they lie on; hiding the blurred background under the
    blurred bead instead gives the wall ``Phi (1 - C)`` (a quarter at the edge, not a half),
    which read the wall's edge 0.2-0.3 px outwards. Exact arithmetic, so 1e-12."""
    from scipy import special

    from shearzone.data_synthetic._render import composite

    x = np.linspace(-4, 4, 81)[None, :]
    phi = 0.5 * special.erfc(-x / (math.sqrt(2) * 0.8))  # the wall's blurred share
    gap, wall, bead = 0.08, 0.62, 0.3
    cover = 1 - phi  # the bead's blurred coverage, its edge on the wall's
    background = gap * (1 - phi) + wall * phi
    val = composite(cover, bead * cover, np.zeros_like(x), background, (1 - phi, gap))
    np.testing.assert_allclose(val, bead * (1 - phi) + wall * phi, atol=1e-12)
