"""``sphflex post render`` (issue 21): frames of known snapshots checked pixel by pixel, the colour
bar against the field's range, the structure over the fluid, the snapshot selection, movies read
back with imageio, a 3-D offscreen frame, and the errors.

The snapshots are written by hand in a run directory's layout (``hdf5/Part_NNNN.h5`` with the
attributes and datasets the solver writes), so every particle's place and value is known.
"""
import os

import h5py
import numpy as np
import pytest

from sphflex.cases.model import TYPE_FIXED, TYPE_FLUID, TYPE_STRUCTURE
from sphflex.errors import CaseError
from sphflex.post import render as R

from ...conftest import one_line_error, sphflex

imageio = pytest.importorskip("imageio.v3")
pytest.importorskip("matplotlib")

DP = 0.01
TIMES = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5]


def _snapshot(path, part, time, pos, typ, vel, dim=2, case="synthetic", extra=None):
    n = len(pos)
    with h5py.File(path, "w") as f:
        f.attrs.update({"time": time, "part": part, "dim": dim, "dp": DP, "case": case, "h": 2 * DP})
        g = f.create_group("particles")
        g["pos"] = np.asarray(pos, dtype=np.float64)
        g["type"] = np.asarray(typ, dtype=np.uint8)
        g["vel"] = np.asarray(vel, dtype=np.float64)
        g["rho"] = np.full(n, 1000.0)
        g["press"] = np.linspace(0.0, 100.0, n)
        for k, v in (extra or {}).items():
            g[k] = v


def _lattice(x0, x1, z0, z1):
    xs = np.arange(x0, x1 + 1e-9, DP)
    zs = np.arange(z0, z1 + 1e-9, DP)
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    return np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])


@pytest.fixture(scope="module")
def run2d(tmp_path_factory):
    """A 2-D tank: a floor of boundary particles, a block of fluid whose speed grows with x (and
    with time: the range over the run is 0 .. 2 m/s, reached in the last snapshot only), and a
    thin structure standing in the fluid (its particles on top of fluid particles)."""
    d = tmp_path_factory.mktemp("render2d")
    os.makedirs(d / "hdf5")
    floor = _lattice(0.0, 1.0, -0.02, 0.0)
    fluid = _lattice(0.1, 0.6, 0.02, 0.4)
    beam = _lattice(0.40, 0.42, 0.02, 0.3)          # the same places as fluid particles
    pos = np.vstack([floor, fluid, beam])
    typ = np.concatenate([np.full(len(floor), TYPE_FIXED), np.full(len(fluid), TYPE_FLUID),
                          np.full(len(beam), TYPE_STRUCTURE)])
    for k, t in enumerate(TIMES):
        vel = np.zeros((len(pos), 3))
        f = typ == TYPE_FLUID
        vel[f, 0] = (pos[f, 0] - 0.1) / 0.5 * 2.0 * (t / TIMES[-1])       # speed 0 .. 2 t/0.5 m/s
        vel[typ == TYPE_STRUCTURE, 0] = 50.0                               # not a fluid value
        extra = {"vonmises": np.where(typ == TYPE_STRUCTURE, 1e3 * pos[:, 2], 0.0),
                 "disp": np.zeros((len(pos), 3)), "detF": np.ones(len(pos))}
        _snapshot(str(d / "hdf5" / f"Part_{k:04d}.h5"), k, t, pos, typ, vel, extra=extra)
    return {"dir": str(d), "pos": pos, "type": typ}


def _png(path):
    img = imageio.imread(path)
    return img[..., :3]


def test_frame_is_a_real_image_of_the_size_asked(run2d, tmp_path):
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), size=(800, 450), every=5)
    assert res["frames"] == 2 and len(res["files"]) == 2
    img = _png(res["files"][0])
    assert img.shape == (450, 800, 3)
    assert img.astype(float).std() > 20.0, "frame is blank"
    assert [os.path.basename(f) for f in res["files"]] == ["speed_0000.png", "speed_0005.png"]


def test_colour_bar_spans_the_fields_range_over_the_whole_run(run2d, tmp_path):
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path))
    # the fluid's speed over all snapshots: 0 .. 2 m/s (the structure's 50 m/s is not counted)
    assert res["range"] == pytest.approx((0.0, 2.0))
    assert res["units"] == "m/s"
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    img = _png(res["files"][-1])
    left, top, right, bottom = res["colorbar_box"]
    col = img[top:bottom, (left + right) // 2].astype(int)
    hi_rgb = np.array(cmap(cmap.N - 1, bytes=True)[:3])
    lo_rgb = np.array(cmap(0, bytes=True)[:3])
    assert np.abs(col[1] - hi_rgb).max() <= 3, (col[1], hi_rgb)        # top: the maximum's colour
    assert np.abs(col[-2] - lo_rgb).max() <= 3, (col[-2], lo_rgb)      # bottom: the minimum's
    # and the bar runs monotonically through the colormap (no other colours inside)
    assert len(np.unique(col[1:-1], axis=0)) > 50


def test_fluid_pixels_are_where_the_fluid_is_in_the_fields_colour(run2d, tmp_path):
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), window=(0.5, 0.5))
    assert res["parts"] == [5]
    img = _png(res["files"][0])
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    lo, hi = res["range"]
    pos, typ = run2d["pos"], run2d["type"]
    fluid = np.flatnonzero(typ == TYPE_FLUID)
    picks = fluid[[0, len(fluid) // 7, len(fluid) // 3, len(fluid) - 1]]
    for i in picks:
        x, z = pos[i, 0], pos[i, 2]
        if 0.39 <= x <= 0.43:
            continue        # under the structure
        speed = (x - 0.1) / 0.5 * 2.0
        c, r = R.world_to_pixel(res["transform"], x, z)
        want = np.array(cmap(min(int((speed - lo) / (hi - lo) * cmap.N), cmap.N - 1), bytes=True)[:3])
        assert np.array_equal(img[r, c], want), (x, z, img[r, c], want)
    # outside the particles: background white, inside the floor: boundary grey
    c, r = R.world_to_pixel(res["transform"], 0.8, 0.3)
    assert tuple(img[r, c]) == R.BACKGROUND
    c, r = R.world_to_pixel(res["transform"], 0.8, -0.01)
    assert tuple(img[r, c]) == R.BOUNDARY
    # the fluid block fills its area: the pixels between two neighbours are fluid-coloured too
    c0, r0 = R.world_to_pixel(res["transform"], 0.2, 0.2)
    c1, r1 = R.world_to_pixel(res["transform"], 0.2 + DP, 0.2 + DP)
    block = img[r1:r0 + 1, c0:c1 + 1].reshape(-1, 3)
    assert not any(tuple(p) == R.BACKGROUND for p in block)


def test_structure_is_drawn_over_the_fluid_and_coloured_by_a_structure_field(run2d, tmp_path):
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), window=(0.0, 0.0))
    img = _png(res["files"][0])
    c, r = R.world_to_pixel(res["transform"], 0.41, 0.15)       # a structure particle on a fluid one
    assert tuple(img[r, c]) == R.STRUCTURE
    res = R.render_run(run2d["dir"], field="vonmises", out_dir=str(tmp_path), window=(0.0, 0.0))
    assert res["range"] == pytest.approx((20.0, 300.0)) and res["units"] == "Pa"
    img = _png(res["files"][0])
    c, r = R.world_to_pixel(res["transform"], 0.2, 0.2)         # fluid: plain light blue
    assert tuple(img[r, c]) == R.FLUID
    c, r = R.world_to_pixel(res["transform"], 0.41, 0.30)       # the beam's top: the maximum
    from matplotlib import colormaps

    assert tuple(img[r, c]) == tuple(colormaps["viridis"](255, bytes=True)[:3])


def test_every_window_and_a_given_range(run2d, tmp_path):
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), every=2)
    assert res["parts"] == [0, 2, 4]
    # the range is that of the rendered snapshots: at t = 0.4 the fastest fluid moves at 1.6 m/s
    assert res["range"] == pytest.approx((0.0, 1.6))
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), window=(0.1, 0.3))
    assert res["parts"] == [1, 2, 3] and res["times"] == pytest.approx([0.1, 0.2, 0.3])
    res = R.render_run(run2d["dir"], out_dir=str(tmp_path), window=(0.5, 0.5), value_range=(0.0, 1.0))
    assert res["range"] == (0.0, 1.0)
    img = _png(res["files"][0])
    from matplotlib import colormaps

    top = tuple(colormaps["viridis"](255, bytes=True)[:3])
    c, r = R.world_to_pixel(res["transform"], 0.6, 0.2)         # 2 m/s, above the given range: clipped
    assert tuple(img[r, c]) == top


def test_png_writer_round_trips():
    rng = np.random.default_rng(1)
    frame = rng.integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
    import io

    back = imageio.imread(io.BytesIO(R.png_bytes(frame)), extension=".png")
    assert np.array_equal(back[..., :3], frame)


def test_mp4_movie_has_the_frames_and_duration(run2d, tmp_path):
    movie = str(tmp_path / "m.mp4")
    res = R.render_run(run2d["dir"], fmt=None, movie=movie, fps=5, size=(641, 361))
    assert res["files"] == [] and res["movie"] == movie
    frames = imageio.imread(movie, plugin="pyav") if _has("av") else None
    if frames is None:
        import imageio.v2 as iio2

        reader = iio2.get_reader(movie, format="FFMPEG")
        meta = reader.get_meta_data()
        n = sum(1 for _ in reader)
        shape = reader.get_data(0).shape
        reader.close()
        assert meta["fps"] == pytest.approx(5.0)
        assert meta["duration"] == pytest.approx(len(TIMES) / 5.0, abs=0.05)
    else:       # pragma: no cover - pyav is not a dependency
        n, shape = len(frames), frames.shape[1:]
    assert n == len(TIMES)
    assert shape[:2] == (362, 642)      # yuv420p needs even sizes: padded by one pixel


def test_gif_movie_has_the_frames_and_duration(run2d, tmp_path):
    movie = str(tmp_path / "m.gif")
    R.render_run(run2d["dir"], fmt=None, movie=movie, fps=10, size=(320, 180))
    frames = imageio.imread(movie, index=None)
    assert frames.shape[:3] == (len(TIMES), 180, 320)
    from PIL import Image

    with Image.open(movie) as im:
        durations = []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info["duration"])
    assert durations == [100] * len(TIMES)
    # the last frame differs from the first: the fluid sped up
    assert np.abs(frames[0].astype(int) - frames[-1].astype(int)).max() > 50


def _has(module):
    import importlib.util

    return importlib.util.find_spec(module) is not None


def test_errors_name_what_is_accepted(run2d, tmp_path):
    with pytest.raises(CaseError, match="accepted: speed"):
        R.render_run(run2d["dir"], field="pressure")
    with pytest.raises(CaseError, match=r"accepted: \.mp4, \.gif"):
        R.render_run(run2d["dir"], movie=str(tmp_path / "m.avi"))
    with pytest.raises(CaseError, match="holds no snapshot"):
        R.render_run(run2d["dir"], window=(2.0, 3.0))
    with pytest.raises(CaseError, match="every"):
        R.render_run(run2d["dir"], every=0)
    with pytest.raises(CaseError, match="no snapshots"):
        R.render_run(str(tmp_path))
    with pytest.raises(CaseError, match="3-D"):
        R.render_run(run2d["dir"], slice_axis="y", slice_at=0.1)


def test_structure_field_on_a_run_without_structure(tmp_path):
    os.makedirs(tmp_path / "hdf5")
    pos = _lattice(0.0, 0.1, 0.0, 0.1)
    _snapshot(str(tmp_path / "hdf5" / "Part_0000.h5"), 0, 0.0, pos, np.full(len(pos), TYPE_FLUID),
              np.zeros((len(pos), 3)))
    with pytest.raises(CaseError, match="no structure particles"):
        R.render_run(str(tmp_path), field="vonmises")
    # speed at rest: a constant field still gets a colour bar of width 1 around it
    res = R.render_run(str(tmp_path), out_dir=str(tmp_path / "f"), size=(320, 240))
    assert res["range"] == (-0.5, 0.5) and res["data_range"] == (0.0, 0.0)


def test_cli_render_and_its_errors(run2d, tmp_path):
    movie = tmp_path / "out.gif"
    p = sphflex("post", "render", run2d["dir"], "--field", "press", "--every", "2", "--size", "480x270",
                "--out", str(tmp_path / "fr"), "--movie", str(movie), "--fps", "4")
    assert p.exit_code == 0, p.output
    assert sorted(os.listdir(tmp_path / "fr")) == ["press_0000.png", "press_0002.png", "press_0004.png"]
    press = np.linspace(0.0, 100.0, len(run2d["type"]))[run2d["type"] == TYPE_FLUID]    # as written
    assert f"3 frame(s) of press [Pa] in range {press.min():.4g}..{press.max():.4g}" in p.output
    assert imageio.imread(str(movie), index=None).shape[:3] == (3, 270, 480)
    for args, words in ((["--field", "nope"], "accepted: speed"), (["--size", "big"], "WIDTHxHEIGHT"),
                        (["--range", "3"], "--range"), (["--movie", str(tmp_path / "x.avi")], ".mp4, .gif"),
                        (["--slice", "q=1"], "--slice")):
        p = sphflex("post", "render", run2d["dir"], "--out", str(tmp_path / "e"), *args)
        msg = one_line_error(p)
        assert words in msg, (args, msg)


@pytest.fixture(scope="module")
def run3d(tmp_path_factory):
    """A 3-D box: a floor, a fluid block, a structure plate; two snapshots."""
    d = tmp_path_factory.mktemp("render3d")
    os.makedirs(d / "hdf5")
    xs = np.arange(0.0, 0.2 + 1e-9, DP)
    X, Y, Z = np.meshgrid(xs, xs, np.arange(-0.02, 0.1 + 1e-9, DP), indexing="ij")
    pos = np.column_stack([X.ravel(), Y.ravel(), Z.ravel()])
    typ = np.where(pos[:, 2] <= 0.0, TYPE_FIXED, TYPE_FLUID)
    typ[(pos[:, 0] > 0.095) & (pos[:, 0] < 0.115) & (pos[:, 2] > 0)] = TYPE_STRUCTURE
    for k, t in enumerate((0.0, 0.1)):
        vel = np.zeros((len(pos), 3))
        vel[:, 0] = pos[:, 2] * (1 + k)
        _snapshot(str(d / "hdf5" / f"Part_{k:04d}.h5"), k, t, pos, typ, vel, dim=3,
                  extra={"vonmises": pos[:, 2] * 1e3, "disp": np.zeros((len(pos), 3)), "detF": np.ones(len(pos))})
    return str(d)


def test_3d_frame_offscreen(run3d, tmp_path):
    try:
        R._vtk_offscreen()
    except CaseError as exc:        # pragma: no cover - a machine without EGL/OSMesa
        pytest.skip(str(exc))
    res = R.render_run(run3d, out_dir=str(tmp_path), size=(640, 360), slice_axis="y", slice_at=0.1)
    assert res["frames"] == 2 and res["dim"] == 3
    assert res["range"] == pytest.approx((0.01, 0.2))
    img = _png(res["files"][-1])
    assert img.shape == (360, 640, 3)
    assert img.astype(float).std() > 20.0
    # fluid coloured by the colormap: some pixels close to its top colour (the top layer, fastest)
    from matplotlib import colormaps

    top = np.array(colormaps["viridis"](255, bytes=True)[:3], dtype=float)
    d = np.abs(img.astype(float) - top).sum(axis=2)
    assert (d < 60).sum() > 100
    # the structure in its plain colour, shaded
    red = (img[..., 0] > 120) & (img[..., 1] < 60) & (img[..., 2] < 60)
    assert red.sum() > 100


def test_missing_plot_extra_names_it(run2d, tmp_path, monkeypatch):
    import sys

    for name in ("matplotlib", "imageio_ffmpeg"):
        with monkeypatch.context() as m:
            m.setitem(sys.modules, name, None)         # as if not installed: import raises ImportError
            kw = {"movie": str(tmp_path / "m.mp4"), "fmt": None} if name == "imageio_ffmpeg" else {}
            with pytest.raises(CaseError, match=r'pip install "sphflex\[plot\]"'):
                R.render_run(run2d["dir"], out_dir=str(tmp_path), **kw)
    with monkeypatch.context() as m:
        m.setitem(sys.modules, "matplotlib", None)
        p = sphflex("post", "plot", run2d["dir"])
        assert 'pip install "sphflex[plot]"' in one_line_error(p)
        p = sphflex("post", "render", run2d["dir"], "--out", str(tmp_path / "e"))
        assert 'pip install "sphflex[plot]"' in one_line_error(p)
