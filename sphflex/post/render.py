"""``sphflex post render``: frames and movies of a finished run, particles coloured by a field.

The fluid is coloured by the field (speed, pressure, density, a velocity component), the
structure is drawn over it in a plain colour; for a structure field (von Mises stress,
displacement, det F) the structure is coloured and the fluid is light blue. Boundaries are grey.
One colour range holds for the whole movie: the field's minimum and maximum over the particles
it colours in every rendered snapshot, unless ``value_range`` is given.

2-D runs (x-z plane) are drawn by :mod:`sphflex.post.raster`: each particle a square of side dp
at a world -> pixel scale fixed for the run, with matplotlib (Agg) only for the axes, colour bar
and titles, drawn once; per frame only the time stamp is redrawn. 3-D runs are drawn offscreen
by VTK as shaded spheres of diameter dp, optionally clipped by a plane or a slab.

Frames are written atomically as ``<field>_NNNN.png`` (NNNN the snapshot's part number) and, with
``movie``, into an mp4 (imageio-ffmpeg, libx264) or a GIF.
"""
from __future__ import annotations

import contextlib
import math
import os
import re
import struct
import subprocess
import sys
import time as _time
import zlib
from dataclasses import dataclass

import h5py
import numpy as np

from ..cases.model import TYPE_FIXED, TYPE_FLOATING, TYPE_FLUID, TYPE_MOVING, TYPE_STRUCTURE
from ..errors import CaseError
from ..io.atomic import atomic_path, output_errors, writable_dir
from .measure import snapshots
from .raster import Raster, fit, pack

PLOT_HINT = 'install the plotting extras: pip install "sphflex[plot]"'


@dataclass(frozen=True)
class Field:
    """A colouring: ``dataset`` of ``/particles`` and what to take of it (``comp``: a column,
    ``"norm"``: the length of a vector, ``None``: the scalar itself)."""

    name: str
    label: str
    units: str
    on: str             # the particles it colours: "fluid" or "structure"
    dataset: str
    comp: object = None

    def values(self, data):
        if self.comp == "norm":
            return np.sqrt(np.einsum("ij,ij->i", data, data))
        if self.comp is not None:
            return np.ascontiguousarray(data[:, self.comp], dtype=np.float64)
        return np.asarray(data, dtype=np.float64)


FIELDS = {f.name: f for f in (
    Field("speed", "speed", "m/s", "fluid", "vel", "norm"),
    Field("velx", "velocity x", "m/s", "fluid", "vel", 0),
    Field("vely", "velocity y", "m/s", "fluid", "vel", 1),
    Field("velz", "velocity z", "m/s", "fluid", "vel", 2),
    Field("press", "pressure", "Pa", "fluid", "press"),
    Field("rho", "density", "kg/m^3", "fluid", "rho"),
    Field("vonmises", "von Mises stress", "Pa", "structure", "vonmises"),
    Field("disp", "displacement", "m", "structure", "disp", "norm"),
    Field("dispx", "displacement x", "m", "structure", "disp", 0),
    Field("dispy", "displacement y", "m", "structure", "disp", 1),
    Field("dispz", "displacement z", "m", "structure", "disp", 2),
    Field("detF", "det F", "-", "structure", "detF"),
)}

MOVIES = (".mp4", ".gif")
FORMATS = {"png": "PNG", "jpg": "JPEG"}
#: colours (RGB, 0-255) of what the field does not colour
BACKGROUND = (255, 255, 255)
BOUNDARY = (150, 150, 150)          # fixed boundaries
BOUNDARY_MOVING = (105, 105, 105)   # moving and floating bodies
STRUCTURE = (200, 40, 40)           # the structure under a fluid field
FLUID = (173, 216, 230)             # the fluid under a structure field (light blue)
BAD = (255, 0, 255)                 # a NaN value
DPI = 100
#: snapshots kept in memory between the range pass and the drawing pass, at most [bytes]
CACHE_BYTES = 768 * 2**20
PART_RE = re.compile(r"Part_(\d+)\.h5$")


def _need(module, what):
    """Import ``module`` or say which extra to install."""
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise CaseError(f"{what} needs the Python package {module.split('.')[0]!r}: {PLOT_HINT}") from None


def _pair(value, name, what, equal=False):
    """Two finite numbers, the first below the second (or equal to it, with ``equal``)."""
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError):
        raise CaseError(f"{name} must be two numbers ({what}), got {value!r}") from None
    if not (math.isfinite(a) and math.isfinite(b)) or not (a <= b if equal else a < b):
        raise CaseError(f"{name} = ({a:g}, {b:g}): needs two finite numbers with the first "
                        f"{'at most' if equal else 'below'} the second ({what})")
    return a, b


@dataclass
class Snap:
    """What a frame needs of one snapshot; ``values`` over all particles."""

    path: str
    part: int
    time: float
    pos: np.ndarray | None = None
    type: np.ndarray | None = None
    values: np.ndarray | None = None

    def nbytes(self):
        return sum(a.nbytes for a in (self.pos, self.type, self.values) if a is not None)


def _read(snap, field):
    with h5py.File(snap.path, "r") as f:
        g = f["particles"]
        if field.dataset not in g:
            raise CaseError(f"{snap.path} has no dataset particles/{field.dataset}, needed for field "
                            f"{field.name!r} (datasets: {', '.join(sorted(g))})")
        snap.pos = g["pos"][...]
        snap.type = g["type"][...]
        snap.values = field.values(g[field.dataset][...])
    return snap


def select(files, every=1, window=None):
    """The snapshots to render: those in the time ``window`` (t0, t1) (a snapshot within 1 % of
    the output interval of an end counts as inside), then every ``every``-th of them from the
    first. Returns a list of :class:`Snap` (no data read yet)."""
    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise CaseError(f"every = {every!r}: must be a whole number of at least 1")
    snaps = []
    for p in files:
        with h5py.File(p, "r") as f:
            t = float(f.attrs["time"])
            part = int(f.attrs["part"]) if "part" in f.attrs else None
        m = PART_RE.search(os.path.basename(p))
        snaps.append(Snap(p, int(m.group(1)) if m else part, t))
    if window is not None:
        t0, t1 = _pair(window, "window", "the time range t0, t1 in s", equal=True)
        times = np.array([s.time for s in snaps])
        steps = np.diff(times)
        tol = 0.01 * steps[steps > 0].min() if (steps > 0).any() else 1e-12
        chosen = [s for s in snaps if t0 - tol <= s.time <= t1 + tol]
        if not chosen:
            raise CaseError(f"window = ({t0:g}, {t1:g}) s holds no snapshot: the run's snapshots span "
                            f"t = {times.min():.6g} .. {times.max():.6g} s")
        snaps = chosen
    return snaps[::every]


class _Coloured:
    """Which particles the field colours, and how the others are drawn."""

    def __init__(self, field, types_first):
        self.on = field.on
        if field.on == "structure" and not (types_first == TYPE_STRUCTURE).any():
            raise CaseError(f"field {field.name!r} is a structure field and this run has no structure "
                            f"particles (fluid fields: {', '.join(k for k, f in FIELDS.items() if f.on == 'fluid')})")
        if field.on == "fluid" and not (types_first == TYPE_FLUID).any():
            if not (types_first == TYPE_STRUCTURE).any():
                raise CaseError(f"field {field.name!r}: this run has neither fluid nor structure particles to colour")
            self.on = "structure"       # a structure-only run: the fluid field colours the structure
        self.code = TYPE_FLUID if self.on == "fluid" else TYPE_STRUCTURE

    def mask(self, types):
        return types == self.code


def _extent2d(snaps, dp, view):
    if view is not None:
        try:
            xmin, xmax, zmin, zmax = (float(v) for v in view)
        except (TypeError, ValueError):
            raise CaseError(f"view must be four numbers xmin, xmax, zmin, zmax in m, got {view!r}") from None
        _pair((xmin, xmax), "view x range", "xmin, xmax in m")
        _pair((zmin, zmax), "view z range", "zmin, zmax in m")
        return xmin, xmax, zmin, zmax
    lo = np.min([s.bbox[0] for s in snaps], axis=0)
    hi = np.max([s.bbox[1] for s in snaps], axis=0)
    pad = dp        # half a particle for its square, half a particle of white around
    return lo[0] - pad, hi[0] + pad, lo[2] - pad, hi[2] + pad


def _colour_lut(cmap):
    """The colour of each of the colormap's ``N`` entries, packed (see :func:`raster.pack`)."""
    return pack(cmap(np.arange(cmap.N), bytes=True)[:, :3])


def _colour_index(values, lo, hi, n):
    """matplotlib's mapping of a value to one of ``n`` colormap entries (ends clipped)."""
    x = (values - lo) * (n / (hi - lo))
    bad = ~np.isfinite(x)
    idx = np.clip(np.nan_to_num(x, nan=0.0, posinf=n, neginf=0.0), 0, n - 1).astype(np.intp)
    return idx, bad


def _time_format(snaps):
    times = np.array([s.time for s in snaps])
    steps = np.diff(times)
    dt = steps[steps > 0].min() if (steps > 0).any() else 1.0
    return f"t = {{:.{max(3, math.ceil(-math.log10(dt) - 1e-9))}f}} s"


# ---------------------------------------------------------------------------------------- 2-D


class Frames2D:
    """The fixed layout and decorations of a 2-D movie, and the drawing of its frames.

    ``transform`` = (x0, z0, ppm, col0, row0): the world point (x, z) [m] falls in the frame's
    pixel ``(floor(col0 + (x - x0) * ppm), floor(row0 - (z - z0) * ppm))`` (column, row; rows
    counted from the top of the frame). ``colorbar_box`` = (left, top, right, bottom): pixel
    columns left..right-1 and rows top..bottom-1 of the colour bar, ``hi`` at the top row."""

    def __init__(self, size, extent, dp, field, coloured, lo, hi, cmap, title, time_format):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure

        W, H = size
        self.size, self.dp, self.field, self.coloured = (W, H), dp, field, coloured
        self.lo, self.hi, self.time_format = lo, hi, time_format
        fs = min(16.0, max(6.0, 11.0 * min(W / 1280, H / 720)))        # font size [pt]
        u = fs * DPI / 72.0                                              # ... [px]
        ticks = 10.0 * DPI / 72.0       # tick length and label pad: fixed in points, not scaled with fs
        top, bottom, left = round(3.4 * u), round(2.4 * u + ticks), round(3.6 * u + ticks)
        gap, bar_w, right = round(1.2 * u), max(4, round(1.3 * u)), round(9.5 * u)
        avail_w, avail_h = W - left - right, H - top - bottom
        if avail_w < 16 or avail_h < 16:
            raise CaseError(f"size {W}x{H} is too small for the frame's axes and colour bar (at least 320x180)")
        ppm, wb, hb = fit(extent, avail_w, avail_h)
        c_left = left + (avail_w - wb) // 2
        r_top = top + (avail_h - hb) // 2
        self.box = (c_left, r_top, wb, hb)
        x0, z0 = extent[0], extent[2]
        self.transform = (float(x0), float(z0), float(ppm), float(c_left), float(r_top + hb))
        self.view = (x0, x0 + wb / ppm, z0, z0 + hb / ppm)
        cb_h = min(avail_h, max(hb, round(0.6 * avail_h)))
        cb_top = min(max(top, r_top + hb // 2 - cb_h // 2), top + avail_h - cb_h)
        cb_left = c_left + wb + gap
        self.colorbar_box = (cb_left, cb_top, cb_left + bar_w, cb_top + cb_h)

        self.raster = Raster(wb, hb, x0, z0, ppm, BACKGROUND)
        self.lut = _colour_lut(cmap)
        self.c_boundary, self.c_moving = pack(BOUNDARY), pack(BOUNDARY_MOVING)
        self.c_plain = pack(FLUID if coloured.on == "structure" else STRUCTURE)
        self.c_bad = pack(BAD)

        fig = Figure(figsize=(W / DPI, H / DPI), dpi=DPI, facecolor="white")
        self.canvas = FigureCanvasAgg(fig)

        def frac(l, t, w, h):       # pixel box (left, top, width, height) -> figure fraction
            return [l / W, 1.0 - (t + h) / H, w / W, h / H]

        ax = fig.add_axes(frac(c_left, r_top, wb, hb))
        ax.set_xlim(self.view[0], self.view[1])
        ax.set_ylim(self.view[2], self.view[3])
        ax.set_xlabel("x [m]", fontsize=fs)
        ax.set_ylabel("z [m]", fontsize=fs)
        ax.tick_params(direction="out", labelsize=fs)
        ax.patch.set_visible(False)
        for s in ax.spines.values():
            s.set_visible(False)        # the frame is drawn around the pasted particles instead
        cax = fig.add_axes(frac(cb_left, cb_top, bar_w, cb_h))
        cb = fig.colorbar(ScalarMappable(Normalize(lo, hi), cmap), cax=cax)
        cb.set_label(f"{field.label} [{field.units}]", fontsize=fs)
        cax.tick_params(labelsize=fs)
        cb.outline.set_visible(False)
        fig.text(0.5, 1.0 - 1.2 * u / H, title, ha="center", va="center", fontsize=1.2 * fs)
        self.time_text = fig.text(c_left / W, 1.0 - (r_top - 0.4 * u) / H, "", ha="left", va="bottom",
                                  fontsize=fs, animated=True)
        self.canvas.draw()
        if self.canvas.get_width_height() != (W, H):
            raise CaseError(f"size {W}x{H}: matplotlib made a {self.canvas.get_width_height()} canvas")
        from matplotlib.transforms import Bbox

        # the static picture (axes, colour bar, title, the box's grey border), drawn once
        bg = np.array(np.asarray(self.canvas.buffer_rgba())[..., :3])
        grey = (90, 90, 90)
        c, rt = c_left, r_top
        if rt > 0:
            bg[rt - 1, max(c - 1, 0):c + wb + 1] = grey
        if rt + hb < H:
            bg[rt + hb, max(c - 1, 0):c + wb + 1] = grey
        if c > 0:
            bg[max(rt - 1, 0):rt + hb + 1, c - 1] = grey
        if c + wb < W:
            bg[max(rt - 1, 0):rt + hb + 1, c + wb] = grey
        self.static = bg
        # the band of the time stamp (rows r0..r1-1, columns c0..c1-1): redrawn per frame
        r0, r1 = max(0, r_top - 1 - round(2.0 * u)), max(0, r_top - 1)
        c0, c1 = c_left, min(W, c_left + max(wb, round(12.0 * u)))
        self.band = (r0, r1, c0, c1)
        self.band_bg = self.canvas.copy_from_bbox(Bbox([[c0, H - r1], [c1, H - r0]]))
        self.fig = fig
        self.timings = {"raster": 0.0, "decorate": 0.0}

    def draw(self, snap):
        """The RGB frame ``(H, W, 3)`` uint8 of one snapshot."""
        t0 = _time.perf_counter()
        r = self.raster
        r.clear()
        x, z, typ = snap.pos[:, 0], snap.pos[:, 2], snap.type
        for codes, colour in (((TYPE_FIXED,), self.c_boundary), ((TYPE_MOVING, TYPE_FLOATING), self.c_moving)):
            m = np.isin(typ, codes)
            r.paint(x[m], z[m], self.dp, colour)
        m = self.coloured.mask(typ)
        other = TYPE_STRUCTURE if self.coloured.on == "fluid" else TYPE_FLUID
        o = typ == other
        idx, bad = _colour_index(snap.values[m], self.lo, self.hi, len(self.lut))
        colours = self.lut[idx]
        colours[bad] = self.c_bad
        if self.coloured.on == "fluid":          # the structure on top of the fluid
            r.paint(x[m], z[m], self.dp, colours)
            r.paint(x[o], z[o], self.dp, self.c_plain)
        else:
            r.paint(x[o], z[o], self.dp, self.c_plain)
            r.paint(x[m], z[m], self.dp, colours)
        t1 = _time.perf_counter()
        frame = self.static.copy()
        r0, r1, c0, c1 = self.band
        if r1 > r0:
            self.canvas.restore_region(self.band_bg)
            self.time_text.set_text(self.time_format.format(snap.time))
            self.fig.draw_artist(self.time_text)
            frame[r0:r1, c0:c1] = np.asarray(self.canvas.buffer_rgba())[r0:r1, c0:c1, :3]
        c, rt, wb, hb = self.box
        frame[rt:rt + hb, c:c + wb] = r.rgb()
        t2 = _time.perf_counter()
        self.timings["raster"] += t1 - t0
        self.timings["decorate"] += t2 - t1
        return frame

    def close(self):
        pass


def world_to_pixel(transform, x, z):
    """The frame pixel (column, row) of the world point (x, z) [m] of a 2-D frame; ``transform``
    as :func:`render_run` returns it. Works on arrays too."""
    x0, z0, ppm, col0, row0 = transform
    return (np.floor(col0 + (np.asarray(x) - x0) * ppm).astype(int),
            np.floor(row0 - (np.asarray(z) - z0) * ppm).astype(int))


# ---------------------------------------------------------------------------------------- 3-D

_VTK_PROBE = """
import vtkmodules.vtkRenderingOpenGL2
from vtkmodules.vtkCommonCore import vtkObject
from vtkmodules.vtkRenderingCore import vtkRenderWindow, vtkRenderer
vtkObject.GlobalWarningDisplayOff()
w = vtkRenderWindow(); w.SetOffScreenRendering(1); w.SetSize(8, 8)
r = vtkRenderer(); w.AddRenderer(r); w.Render()
print("ok", w.GetClassName())
"""
_vtk_ok = None


def _vtk_offscreen():
    """Check, in a child process (a failed OpenGL start can crash the process), that VTK can open
    an offscreen window; raise CaseError if not. Without a display VTK is pointed at EGL, which
    needs no X server (and would otherwise print a "bad X server connection" warning first)."""
    global _vtk_ok
    if not os.environ.get("DISPLAY") and "VTK_DEFAULT_OPENGL_WINDOW" not in os.environ:
        os.environ["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    if _vtk_ok is None:
        try:
            p = subprocess.run([sys.executable, "-c", _VTK_PROBE], capture_output=True, text=True, timeout=120)
            _vtk_ok = (p.returncode == 0 and "ok" in p.stdout, (p.stderr or p.stdout).strip()[-400:])
        except (OSError, subprocess.TimeoutExpired) as exc:
            _vtk_ok = (False, str(exc))
    if not _vtk_ok[0]:
        raise CaseError("3-D frames are drawn offscreen by VTK, and VTK could not open an offscreen OpenGL "
                        "window here (no display, and neither EGL nor OSMesa worked; install the EGL or "
                        f"OSMesa libraries of your system, or run with a DISPLAY). VTK said: {_vtk_ok[1]!r}")


SPHERE_SHADER = """//VTK::Color::Impl
float r2 = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);
if (r2 > 1.0) { discard; }
float shade = 0.45 + 0.55 * sqrt(1.0 - r2);
ambientColor *= shade;
diffuseColor *= shade;
"""

AXES = {"x": 0, "y": 1, "z": 2}


class Clip3D:
    """Which particles a 3-D frame shows: with a slice, those with the ``axis`` coordinate at or
    beyond ``at`` (x, y: at or above, seen from the lower side; z: at or below, seen from above),
    or inside a slab ``at`` = (lo, hi) (seen along the axis). Without one, all fluid and
    structure particles, and the boundary particles behind the domain's middle plane y = mid (so
    the inside of a tank shows), seen obliquely from the front."""

    def __init__(self, axis, at, lo, hi):
        self.axis = axis
        if axis is None:
            if at is not None:
                raise CaseError("slice_at needs slice_axis (x, y or z)")
            self.k, self.range = 1, None
            self.mid = 0.5 * (lo[1] + hi[1])
            return
        if axis not in AXES:
            raise CaseError(f"slice_axis = {axis!r}", accepted=list(AXES))
        self.k = AXES[axis]
        if at is None:
            at = 0.5 * (lo[self.k] + hi[self.k])
        if np.ndim(at) == 0:
            try:
                at = float(at)
            except (TypeError, ValueError):
                raise CaseError(f"slice_at must be a number or two (a slab), got {at!r}") from None
            self.range = (at, math.inf) if axis != "z" else (-math.inf, at)
        else:
            self.range = _pair(at, "slice_at", "a slab lo, hi in m")

    def keep(self, pos, types):
        if self.range is None:
            return (types >= TYPE_FLUID) | (pos[:, 1] >= self.mid)
        c = pos[:, self.k]
        return (c >= self.range[0]) & (c <= self.range[1])

    def camera(self):
        """(direction of view, up) unit vectors."""
        if self.range is None:
            a, e = math.radians(-30.0), math.radians(25.0)
            d = np.array([math.sin(-a) * math.cos(e), math.cos(a) * math.cos(e), -math.sin(e)])
            return d, (0.0, 0.0, 1.0)
        if self.axis == "z":
            return np.array([0.0, 0.0, -1.0]), (0.0, 1.0, 0.0)
        d = np.zeros(3)
        d[self.k] = 1.0
        return d, (0.0, 0.0, 1.0)


class Frames3D:
    """An offscreen VTK scene of a 3-D run: spheres of diameter dp coloured through a lookup
    table over (lo, hi), a scalar bar, the title and the time; camera fixed for the run."""

    def __init__(self, size, bounds, dp, field, coloured, lo, hi, cmap, title, time_format, clip):
        import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text)
        import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (the OpenGL implementations)
        from vtkmodules.vtkCommonCore import vtkLookupTable, vtkObject
        from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
        from vtkmodules.vtkRenderingCore import (vtkActor, vtkPointGaussianMapper, vtkRenderer, vtkRenderWindow,
                                                 vtkTextActor, vtkWindowToImageFilter)

        vtkObject.GlobalWarningDisplayOff()
        W, H = size
        self.size, self.field, self.coloured, self.clip = (W, H), field, coloured, clip
        self.lo, self.hi, self.time_format = lo, hi, time_format
        lut = vtkLookupTable()
        rgba = cmap(np.arange(cmap.N))
        lut.SetNumberOfTableValues(cmap.N)
        for i, c in enumerate(rgba):
            lut.SetTableValue(i, *c[:3], 1.0)
        lut.SetTableRange(lo, hi)
        lut.SetNanColor(*(np.array(BAD) / 255.0), 1.0)
        lut.Build()

        ren = vtkRenderer()
        ren.SetBackground(*(np.array(BACKGROUND) / 255.0))
        self.groups = {}
        plain = FLUID if coloured.on == "structure" else STRUCTURE
        for name, colour in (("boundary", BOUNDARY), ("moving", BOUNDARY_MOVING), ("other", plain),
                             ("coloured", None)):
            mapper = vtkPointGaussianMapper()
            mapper.SetScaleFactor(0.5 * dp)
            mapper.SetSplatShaderCode(SPHERE_SHADER)
            mapper.EmissiveOff()
            actor = vtkActor()
            actor.SetMapper(mapper)
            if colour is None:
                mapper.SetLookupTable(lut)
                mapper.SetScalarRange(lo, hi)
                mapper.SetScalarModeToUsePointData()
                mapper.ScalarVisibilityOn()
            else:
                mapper.ScalarVisibilityOff()
                actor.GetProperty().SetColor(*(np.array(colour) / 255.0))
            actor.GetProperty().SetAmbient(0.25)
            actor.GetProperty().SetDiffuse(0.85)
            ren.AddActor(actor)
            self.groups[name] = mapper

        fs = max(8, round(16 * min(W / 1280, H / 720)))
        bar = vtkScalarBarActor()
        bar.SetLookupTable(lut)
        bar.SetTitle(f"{field.label} [{field.units}]")
        bar.SetLabelFormat("%.3g")
        bar.SetNumberOfLabels(5)
        bar.UnconstrainedFontSizeOn()
        for tp in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
            tp.SetColor(0, 0, 0)
            tp.SetFontSize(fs)
            tp.ItalicOff()
            tp.BoldOff()
            tp.ShadowOff()
        bar.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
        bar.GetPositionCoordinate().SetValue(0.86, 0.10)
        bar.SetWidth(0.12)
        bar.SetHeight(0.72)
        bar.SetVerticalTitleSeparation(max(4, fs // 2))
        ren.AddViewProp(bar)
        texts = []
        for text, y, just in ((title, H - 1.8 * fs, 1), ("", H - 3.6 * fs, 0)):
            a = vtkTextActor()
            a.SetInput(text)
            tp = a.GetTextProperty()
            tp.SetFontSize(round(fs * (1.2 if just else 1.0)))
            tp.SetColor(0, 0, 0)
            tp.SetJustification(just)
            a.SetDisplayPosition(int(W / 2 if just else fs), int(y))
            ren.AddViewProp(a)
            texts.append(a)
        self.time_actor = texts[1]

        lo_b, hi_b = bounds
        centre = 0.5 * (lo_b + hi_b)
        d, up = clip.camera()
        cam = ren.GetActiveCamera()
        cam.SetFocalPoint(*centre)
        cam.SetPosition(*(centre - d * float(np.linalg.norm(hi_b - lo_b) + dp)))
        cam.SetViewUp(*up)
        if clip.range is not None:      # a cut seen square on: no perspective, true proportions
            cam.ParallelProjectionOn()
        box = [lo_b[0], hi_b[0], lo_b[1], hi_b[1], lo_b[2], hi_b[2]]
        ren.ResetCamera(box)
        cam.Zoom(1.15)
        ren.ResetCameraClippingRange(box)

        win = vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetSize(W, H)
        win.AddRenderer(ren)
        grab = vtkWindowToImageFilter()
        grab.SetInput(win)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        self.ren, self.win, self.grab = ren, win, grab
        self.timings = {"raster": 0.0, "decorate": 0.0}

    def _set(self, name, pos, values=None):
        from vtkmodules.util.numpy_support import numpy_to_vtk
        from vtkmodules.vtkCommonCore import vtkPoints
        from vtkmodules.vtkCommonDataModel import vtkPolyData

        poly = vtkPolyData()
        pts = vtkPoints()
        pts.SetData(numpy_to_vtk(np.ascontiguousarray(pos, dtype=np.float64), deep=True))
        poly.SetPoints(pts)
        if values is not None:
            arr = numpy_to_vtk(np.ascontiguousarray(values, dtype=np.float64), deep=True)
            arr.SetName(self.field.name)
            poly.GetPointData().SetScalars(arr)
        self.groups[name].SetInputData(poly)

    def draw(self, snap):
        from vtkmodules.util.numpy_support import vtk_to_numpy

        t0 = _time.perf_counter()
        pos, typ = snap.pos, snap.type
        keep = self.clip.keep(pos, typ)
        m = self.coloured.mask(typ) & keep
        other = TYPE_STRUCTURE if self.coloured.on == "fluid" else TYPE_FLUID
        self._set("boundary", pos[(typ == TYPE_FIXED) & keep])
        self._set("moving", pos[np.isin(typ, (TYPE_MOVING, TYPE_FLOATING)) & keep])
        self._set("other", pos[(typ == other) & keep])
        self._set("coloured", pos[m], snap.values[m])
        self.time_actor.SetInput(self.time_format.format(snap.time))
        self.win.Render()
        self.grab.Modified()
        self.grab.Update()
        img = self.grab.GetOutput()
        w, h, _ = img.GetDimensions()
        frame = vtk_to_numpy(img.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3]
        self.timings["raster"] += _time.perf_counter() - t0
        return np.ascontiguousarray(frame)

    def close(self):
        self.win.Finalize()


# ----------------------------------------------------------------------------------- writers


class _Mp4:
    """H.264 (libx264, yuv420p) through imageio-ffmpeg's pipe; an odd width or height is padded
    by one pixel (the edge repeated), as yuv420p needs even sizes."""

    def __init__(self, path, size, fps):
        ff = _need("imageio_ffmpeg", "an mp4 movie")
        try:
            ff.get_ffmpeg_exe()
        except RuntimeError as exc:
            raise CaseError(f"an mp4 movie needs ffmpeg, and imageio-ffmpeg found none ({exc}): {PLOT_HINT}") from None
        w, h = size
        self.pad = ((0, h % 2), (0, w % 2), (0, 0))
        self.gen = ff.write_frames(path, (w + w % 2, h + h % 2), fps=fps, codec="libx264", quality=7,
                                   macro_block_size=2, ffmpeg_log_level="error", output_params=["-f", "mp4"])
        self.gen.send(None)

    def add(self, frame):
        if self.pad[0][1] or self.pad[1][1]:
            frame = np.pad(frame, self.pad, mode="edge")
        self.gen.send(np.ascontiguousarray(frame))

    def close(self):
        self.gen.close()

    def abort(self):
        try:
            self.gen.close()
        except Exception:       # already failing: the first error is the one to report
            pass


class _Gif:
    """An animated GIF (Pillow; each frame its own 256-colour palette). The frames stay in memory
    until the end, about width x height bytes each: use mp4 for long movies. GIF stores frame
    times in 1/100 s, so the frame time is 1/fps rounded to 10 ms."""

    def __init__(self, path, size, fps):
        from PIL import Image

        self.Image, self.path, self.frames = Image, path, []
        self.duration = max(10, 10 * round(100.0 / fps))

    def add(self, frame):
        self.frames.append(self.Image.fromarray(frame).quantize(256, method=self.Image.Quantize.FASTOCTREE))

    def close(self):
        first, *rest = self.frames
        first.save(self.path, format="GIF", save_all=True, append_images=rest, duration=self.duration, loop=0)

    def abort(self):
        self.frames = []


def png_bytes(frame, level=1):
    """An RGB ``(H, W, 3)`` uint8 image as PNG file bytes: 8-bit RGB, no filter, zlib ``level``.

    Written here rather than by Pillow because Pillow always picks an adaptive filter per row,
    which costs about 30 ms for a 1280x720 frame, three times the whole zlib pass (a frame is
    mostly flat colour, which the no-filter stream already compresses to ~100 kB)."""
    h, w, _ = frame.shape
    raw = np.zeros((h, 3 * w + 1), dtype=np.uint8)      # each row: filter type 0, then the pixels
    raw[:, 1:] = frame.reshape(h, 3 * w)

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw.tobytes(), level)) + chunk(b"IEND", b""))


def _write_image(path, frame, fmt):
    with atomic_path(path) as tmp:
        if fmt == "PNG":
            data = png_bytes(frame)
            with open(tmp, "wb") as fh:
                fh.write(data)
        else:
            from PIL import Image

            Image.fromarray(frame).save(tmp, format="JPEG", quality=92)


# -------------------------------------------------------------------------------------- main


def render_run(run_dir, field="speed", every=1, window=None, view=None, value_range=None, size=(1280, 720),
               out_dir=None, movie=None, fps=10, fmt="png", slice_axis=None, slice_at=None, cmap="viridis",
               echo=None):
    """Render the snapshots of ``run_dir`` as frames and, optionally, a movie.

    Parameters
    ----------
    field : a key of :data:`FIELDS`: speed, velx, vely, velz, press, rho (the fluid), vonmises,
        disp, dispx, dispy, dispz, detF (the structure).
    every : render every ``every``-th selected snapshot, from the first.
    window : (t0, t1) [s]: only the snapshots in that time range (see :func:`select`).
    view : 2-D only: the world box (xmin, xmax, zmin, zmax) [m] to show; default: all the
        particles of the rendered snapshots, with one dp around. The colour range then counts
        the particles inside it only.
    value_range : (lo, hi) of the colour bar; default: the field's min and max over the
        coloured particles of the rendered snapshots (those in view / kept by the slice).
    size : (width, height) of a frame in pixels.
    out_dir : folder of the frames, default ``run_dir/frames``; frames ``<field>_NNNN.<fmt>``.
    movie : path of an ``.mp4`` or ``.gif`` to write the frames into (at ``fps`` frames/s).
    fmt : "png", "jpg", or None to write no frame files (a movie only).
    slice_axis, slice_at : 3-D only, see :class:`Clip3D`; ``slice_at`` a number (a half space,
        default the middle of the domain) or (lo, hi) (a slab).
    cmap : a matplotlib colormap name.
    echo : a function of one line of text, for progress.

    Returns
    -------
    dict with ``files`` (frame paths), ``movie`` (path or None), ``range`` (lo, hi),
    ``field``, ``label``, ``units``, ``frames`` (count), ``parts``, ``times``, ``seconds``
    (wall time), ``fps`` (frames per wall second), ``timings`` (seconds in read, setup (the
    figure's fixed layout, once), raster, decorate, encode, movie), ``size``, ``dim``; for 2-D also ``transform`` = (x0, z0, ppm,
    col0, row0), ``view`` (the world box of the axes) and ``colorbar_box`` (see
    :class:`Frames2D`; use :func:`world_to_pixel`); for 3-D those three are None.
    """
    t_start = _time.perf_counter()
    say = echo or (lambda text: None)
    if field not in FIELDS:
        raise CaseError(f"unknown field {field!r}", accepted=list(FIELDS))
    fld = FIELDS[field]
    try:
        W, H = (int(v) for v in size)
    except (TypeError, ValueError):
        raise CaseError(f"size must be two whole numbers, width and height in pixels, got {size!r}") from None
    if W < 64 or H < 64 or W > 16384 or H > 16384:
        raise CaseError(f"size {W}x{H}: width and height must be 64 .. 16384 pixels")
    if fmt is not None and fmt not in FORMATS:
        raise CaseError(f"frame format {fmt!r}", accepted=list(FORMATS) + [None])
    if movie is None and fmt is None:
        raise CaseError("nothing to write: fmt=None writes no frames, so give a movie")
    mext = None
    if movie is not None:
        mext = os.path.splitext(str(movie))[1].lower()
        if mext not in MOVIES:
            raise CaseError(f"movie {movie}: unknown extension {mext or '(none)'!r}", accepted=list(MOVIES))
    try:
        fps = float(fps)
    except (TypeError, ValueError):
        fps = float("nan")
    if not (fps > 0 and math.isfinite(fps)):
        raise CaseError("fps must be a positive number")
    if value_range is not None:
        value_range = _pair(value_range, "value_range", "the colour bar's lo, hi")
    _need("matplotlib", "post render")
    _need("PIL", "post render")
    from matplotlib import colormaps

    if cmap not in colormaps:
        raise CaseError(f"unknown colormap {cmap!r} (any matplotlib colormap name, e.g. viridis, plasma, "
                        "turbo, coolwarm, jet)")
    colormap = colormaps[cmap]

    files = snapshots(run_dir)
    snaps = select(files, every, window)
    with h5py.File(snaps[0].path, "r") as f:
        dim = int(f.attrs["dim"])
        dp = float(f.attrs["dp"])
        case = str(f.attrs.get("case", os.path.basename(os.path.abspath(run_dir))))
        types_first = f["particles"]["type"][...]
    if dim == 2 and (slice_axis is not None or slice_at is not None):
        raise CaseError("slice_axis/slice_at are for 3-D runs; for a 2-D run give view=(xmin, xmax, zmin, zmax)")
    if dim == 3 and view is not None:
        raise CaseError("view is for 2-D runs; for a 3-D run clip with slice_axis and slice_at")
    coloured = _Coloured(fld, types_first)
    out_dir = os.path.join(run_dir, "frames") if out_dir is None else out_dir
    if fmt is not None:
        writable_dir(out_dir)
    if movie is not None:
        writable_dir(os.path.dirname(os.path.abspath(movie)))
    if dim == 3:
        _vtk_offscreen()

    # pass 1: the colour range and the extents, over the snapshots to render
    timings = {"read": 0.0, "setup": 0.0, "raster": 0.0, "decorate": 0.0, "encode": 0.0, "movie": 0.0}
    t0 = _time.perf_counter()
    lo = hi = None
    cached = 0
    clip = None
    vbox = _extent2d(snaps, dp, view) if (dim == 2 and view is not None) else None
    for s in snaps:
        _read(s, fld)
        if dim == 3 and clip is None:
            clip = Clip3D(slice_axis, slice_at, s.pos.min(axis=0), s.pos.max(axis=0))
        if len(s.pos):
            s.bbox = (s.pos.min(axis=0), s.pos.max(axis=0))
        else:
            s.bbox = (np.full(3, np.inf), np.full(3, -np.inf))
        m = coloured.mask(s.type)
        if dim == 3:
            m &= clip.keep(s.pos, s.type)
        elif vbox is not None:
            x, z = s.pos[:, 0], s.pos[:, 2]
            m &= (x >= vbox[0]) & (x <= vbox[1]) & (z >= vbox[2]) & (z <= vbox[3])
        v = s.values[m]
        v = v[np.isfinite(v)]
        if len(v):
            lo = v.min() if lo is None else min(lo, v.min())
            hi = v.max() if hi is None else max(hi, v.max())
        cached += s.nbytes()
        if cached > CACHE_BYTES:        # a big run: read again when drawing
            s.pos = s.type = s.values = None
    timings["read"] += _time.perf_counter() - t0
    if value_range is None:
        if lo is None:
            raise CaseError(f"field {field!r}: no {coloured.on} particle with a finite value in the "
                            f"{len(snaps)} snapshot(s) to render{' and the view' if view is not None else ''}")
        lo, hi = float(lo), float(hi)
        data_range = (lo, hi)
        if not hi > lo:       # a constant field (e.g. speed at rest): a band of width 1 (or 1e-3 |lo|)
            half = 0.5 if lo == 0 else 5e-4 * abs(lo)
            lo, hi = lo - half, hi + half
    else:
        lo, hi = value_range
        data_range = None
    title = f"{case}: {fld.label}"
    tfmt = _time_format(snaps)
    t0 = _time.perf_counter()
    if dim == 2:
        extent = _extent2d(snaps, dp, view)
        frames = Frames2D((W, H), extent, dp, fld, coloured, lo, hi, colormap, title, tfmt)
    else:
        blo = np.min([s.bbox[0] for s in snaps], axis=0)
        bhi = np.max([s.bbox[1] for s in snaps], axis=0)
        frames = Frames3D((W, H), (blo, bhi), dp, fld, coloured, lo, hi, colormap, title, tfmt, clip)
    timings["setup"] = _time.perf_counter() - t0
    units = f" {fld.units}" if fld.units != "-" else ""
    say(f"render {field} of {case} ({dim}-D): {len(snaps)} snapshot(s), t = {snaps[0].time:.6g} .. "
        f"{snaps[-1].time:.6g} s, colour range {lo:.6g} .. {hi:.6g}{units}"
        + (" (given)" if value_range is not None else "") + f", {W}x{H} px")

    written = []
    with contextlib.ExitStack() as stack:
        stack.callback(frames.close)
        writer = None
        if movie is not None:
            tmp_movie = stack.enter_context(atomic_path(movie))
            writer = (_Mp4 if mext == ".mp4" else _Gif)(tmp_movie, (W, H), fps)
            # on an error: stop the writer before atomic_path removes its file
            stack.push(lambda et, ev, tb: writer.abort() if et is not None else None)
        for s in snaps:
            if s.pos is None:
                t0 = _time.perf_counter()
                _read(s, fld)
                timings["read"] += _time.perf_counter() - t0
            frame = frames.draw(s)
            if fmt is not None:
                t0 = _time.perf_counter()
                path = os.path.join(out_dir, f"{field}_{s.part:04d}.{fmt}")
                _write_image(path, frame, FORMATS[fmt])
                written.append(path)
                timings["encode"] += _time.perf_counter() - t0
            if writer is not None:
                t0 = _time.perf_counter()
                with output_errors(movie):
                    writer.add(frame)
                timings["movie"] += _time.perf_counter() - t0
            say(f"  Part_{s.part:04d}  t = {s.time:.6g} s" + (f"  {written[-1]}" if fmt is not None else ""))
            s.pos = s.type = s.values = None        # done with it
        if writer is not None:
            t0 = _time.perf_counter()
            with output_errors(movie):
                writer.close()
            timings["movie"] += _time.perf_counter() - t0
    movie_path = str(movie) if movie is not None else None
    timings.update(frames.timings)
    seconds = _time.perf_counter() - t_start
    say(f"wrote {len(snaps)} frame(s) in {seconds:.2f} s ({len(snaps) / seconds:.1f} frames/s)"
        + (f", movie {movie_path}" if movie_path else ""))
    out = {"files": written, "movie": movie_path, "range": (float(lo), float(hi)), "data_range": data_range,
           "field": field, "label": fld.label, "units": fld.units, "frames": len(snaps),
           "parts": [s.part for s in snaps], "times": [s.time for s in snaps], "seconds": seconds,
           "fps": len(snaps) / seconds, "timings": timings, "size": (W, H), "dim": dim,
           "transform": None, "view": None, "colorbar_box": None}
    if dim == 2:
        out.update(transform=frames.transform, view=frames.view, colorbar_box=frames.colorbar_box)
    return out
