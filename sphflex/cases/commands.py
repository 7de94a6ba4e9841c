"""The GenCase drawing commands: ``<mainlist>``, named ``<list>``s and what they draw.

:class:`Drawer` runs the commands in document order on a :class:`~.lattice.Canvas`. Variables
(``newvarcte``...) are evaluated when their command runs, so a list sees the variables defined
before its ``<runlist>``.
"""
from __future__ import annotations

import math

import numpy as np

from . import shapes
from .lattice import FREE_CONFLICT, Canvas, DrawError, Lattice, cell_of, check_count

DRAW_MODES = ("full", "solid", "face", "wire")
FILL_MODES = ("void", "border", "fluid", "bound")
#: repetitions of one <runlist>: a bound so that a typo cannot keep the generator busy for ever
MAX_RUNLIST_TIMES = 100_000

#: commands that only concern shape output (VTK of the geometry) or debugging: accepted, no points
SHAPE_ONLY = {
    "setshapemode": (), "shapeout": ("file", "reset", "format", "savenormal"),
    "setnormalinvert": ("invert",), "debugout": (), "cellsout": ("file", "mkbound", "mkfluid"),
    "pointsmkout": ("file",),
}


#: variables sphflex defines that GenCase does not (a case may define its own of that name)
SPHFLEX_ONLY_VARIABLES = {"Gamma"}

#: GenCase's draw mode without any <setdrawmode> (probe family ``default``), also inside named
#: <list>s and after <resetdraw>
DEFAULT_DRAW_MODE = "solid"


_FILES = "geometry from files"
_CLIP = "clipping"
_STATE = "saving and loading generator state"
_MK = "background mk and patterns"
_DP = "local dp constants"
#: the commands of DualSPHysics' format reference (GenCase_CaseTemplate.xml, <mainlist>/<list>)
#: that sphflex refuses, with the reason given in the message; every other command of the
#: reference is drawn as GenCase draws it (tests/unit/cases/test_bad_input.py checks the split)
NOT_SUPPORTED = {
    **dict.fromkeys(("drawfilestl", "drawfileply", "drawfilevtk", "drawfilevtm", "drawfilecsv",
                     "drawbathymetry", "drawfigure", "fillfigure"), _FILES),
    **dict.fromkeys(("clipbox", "clipdomain", "clipplane", "clipreset"), _CLIP),
    **dict.fromkeys(("statesave", "stateload", "varssave", "varsload", "mksave", "mkload", "exportvar"), _STATE),
    "delvar": "GenCase v5.0.185 refuses it too",
    "abort": "stops GenCase on purpose",
    **dict.fromkeys(("setmkbackfluid", "setmkbackbound", "setmkbackvoid", "setmkbackclear", "setpattern"), _MK),
    **dict.fromkeys(("setdpctes", "dpctessave", "dpctesload", "dpctesreset"), _DP),
    **dict.fromkeys(("drawwave", "redrawnear", "redrawnearbox", "rotateadv", "rotateline", "setboxlimitmode"),
                    "not implemented yet"),
}

class _State:
    def __init__(self):
        self.reset_draw()

    def reset_draw(self):
        """The state GenCase starts with, which <resetdraw> restores (probes ``state_resetdraw``,
        ``state_resetdraw-matrix``, ``state_resetdraw-mk``: docs/gencase-probes.md): draw mode ``solid``, points drawn, no free
        drawing, no mk, the identity matrix and no saved matrices."""
        self.mode = DEFAULT_DRAW_MODE
        self.draw_points = True
        self.free_draw = False
        self.kind = None          # "fluid" | "bound" | "void"
        self.mk = None
        self.matrix = np.eye(4)
        self.saved = []
        self.line_begin = None    # <setlinebegin> point (None: pointmin), before the matrix


class Drawer:
    """Run drawing commands on a canvas.

    Parameters
    ----------
    reader : sphflex.cases.xmlread.Reader
        gives typed values and error locations; its ``variables`` are updated by the
        variable commands.
    lattice : Lattice
    mkconfig : dict with ``fluidcount``, ``boundcount``, ``mkfluidfirst``, ``mkboundfirst``
    overrides : variables from the command line; they replace the value of any variable
        command that defines them.
    """

    def __init__(self, reader, lattice: Lattice, mkconfig: dict, overrides: dict):
        self.r = reader
        self.lat = lattice
        self.mkc = mkconfig
        self.overrides = overrides
        self.canvas = Canvas(lattice, track_from=mkconfig["mkboundfirst"] if mkconfig else None)
        self.st = _State()
        self.lists = {}
        self.depth = 0
        self.drawn = []    # (line, command, number of points drawn) for the log
        self.warnings = []  # draws that GenCase silently skips (Case.warnings)
        self.text_vars = {}      # <newvarstr> / <newvarstrcte> variables (no effect on particles)
        self.text_constants = set()

    # -- entry -----------------------------------------------------------------------------
    def run_commands(self, commands_el):
        r = self.r
        r.check_attrs(commands_el)
        mains = []
        for el in r.children(commands_el, {"list", "mainlist"}):
            if el.tag == "list":
                r.check_attrs(el, ("name", "printcall"))
                name = r.str_(el, "name", required=True)
                if name in self.lists:
                    raise r.error(el, f"list {name!r} is defined twice")
                self.lists[name] = el
            else:
                mains.append(el)
        if not mains:
            raise r.error(commands_el, "missing <mainlist>")
        if len(mains) > 1:
            raise r.error(mains[1], "<mainlist> is given more than once")
        r.check_attrs(mains[0])
        self.run_list(mains[0])
        return self.canvas

    def run_list(self, el):
        self.depth += 1
        if self.depth > 50:
            raise self.r.error(el, "lists call each other too deeply (recursive <runlist>?)")
        for cmd in self.r.children(el):
            handler = getattr(self, "cmd_" + cmd.tag, None)
            if handler is None:
                if cmd.tag in SHAPE_ONLY:
                    self.r.check_attrs(cmd, SHAPE_ONLY[cmd.tag])
                    continue
                if cmd.tag in NOT_SUPPORTED:
                    raise self.r.error(cmd, f"a GenCase command that sphflex does not support ({NOT_SUPPORTED[cmd.tag]}; "
                                            "docs/xml-support.md)", sorted(self.known()))
                raise self.r.error(cmd, "unknown drawing command", sorted(self.known()))
            try:
                handler(cmd)
            except DrawError as exc:       # raised below the reader: give it this command's line
                raise self.r.error(cmd, str(exc)) from None
        self.depth -= 1

    @classmethod
    def known(cls):
        return {n[4:] for n in dir(cls) if n.startswith("cmd_")} | set(SHAPE_ONLY)

    # -- variables -------------------------------------------------------------------------
    def _setvars(self, el, must_exist=False, constant=False):
        """``<newvar>`` / ``<newvarcte>`` (``constant``) define variables, ``<setvar>``
        (``must_exist``) changes them. As GenCase (probe
        ``newvar_redefine`` and the variable cases of docs/gencase-probes.md): a variable is defined once ("The variable 'W' already exists"), and
        ``<setvar>`` cannot change a ``<newvarcte>`` one or GenCase's own ("... is constant")."""
        r = self.r
        for name, raw in el.attrib.items():
            if name.startswith("_") or name in ("comment", "units_comment"):
                continue
            if must_exist and name not in r.variables:
                raise r.error(el, f"variable {name!r} is not defined (use <newvar> first)")
            if must_exist and name in r.constant_names:
                raise r.error(el, f"variable {name!r} is constant (defined by <newvarcte> or by GenCase "
                                  "itself): <setvar> cannot change it")
            if name in self.text_vars:
                raise r.error(el, f"variable {name!r} is a text variable (<newvarstr>): GenCase refuses to "
                                  "define it again or to give it a number")
            if not must_exist and name in r.variables and name not in SPHFLEX_ONLY_VARIABLES:
                raise r.error(el, f"variable {name!r} is already defined (GenCase refuses to define a variable "
                                  "twice; change a <newvar> one with <setvar>)")
            if constant:
                r.constant_names.add(name)
            if name in self.overrides:
                r.variables[name] = self.overrides[name]
                continue
            text = raw.strip()
            if text.startswith("#"):
                text = text[1:]
            r.variables[name] = r.expr(el, text, f"variable {name!r}")

    def cmd_newvarcte(self, el):
        self._setvars(el, constant=True)

    def cmd_newvar(self, el):
        self._setvars(el)

    def cmd_setvar(self, el):
        self._setvars(el, must_exist=True)

    # -- text variables and messages (probe family ``more``) ------------------------------
    def _text_value(self, el, name, raw):
        """A text variable's value: each innermost ``[name]`` is replaced by that variable's
        value (text or number) until none is left; anything else between brackets is an error
        (GenCase v5.0: "The variable 'Dp*100' does not exist", also for the template's
        ``[Value[c+1]]``); a lone ``[`` stays."""
        import re

        text = raw
        for _ in range(1000):
            m = re.search(r"\[([^\[\]]*)\]", text)
            if m is None:
                return text
            key = m.group(1).strip()
            if key in self.text_vars:
                val = self.text_vars[key]
            elif key in self.r.variables:
                v = float(self.r.variables[key])
                val = str(int(v)) if v == int(v) and abs(v) < 1e15 else repr(v)
            else:
                raise self.r.error(el, f"text variable {name!r}: [{key}] names no variable (GenCase substitutes "
                                       "[name] of a defined variable only, no expressions)")
            text = text[:m.start()] + val + text[m.end():]
        raise self.r.error(el, f"text variable {name!r}: too many [ ] substitutions")

    def _setvarstr(self, el, must_exist=False, constant=False):
        """``<newvarstr>`` / ``<newvarstrcte>`` (``constant``) define text variables,
        ``<setvarstr>`` (``must_exist``) changes one. They draw nothing, and a number cannot be
        read from them (GenCase: "... is not a numeric variable"). As GenCase (probe cases
        ``more_strvar*``): a name is defined once, whether text or number ("already exists");
        ``setvarstr`` refuses a constant, a number variable ("is not a text variable") and an
        undefined name."""
        r = self.r
        for name, raw in el.attrib.items():
            if name.startswith("_") or name in ("comment", "units_comment"):
                continue
            if must_exist:
                if name in r.variables:
                    raise r.error(el, f"variable {name!r} is a number variable: <setvarstr> changes text variables only")
                if name not in self.text_vars:
                    raise r.error(el, f"text variable {name!r} is not defined (use <newvarstr> first)")
                if name in self.text_constants:
                    raise r.error(el, f"text variable {name!r} is constant (<newvarstrcte>): <setvarstr> cannot change it")
            elif name in self.text_vars or name in r.variables:
                raise r.error(el, f"variable {name!r} is already defined (GenCase refuses to define a variable twice)")
            self.text_vars[name] = self._text_value(el, name, raw)
            if constant:
                self.text_constants.add(name)

    def cmd_newvarstr(self, el):
        self._setvarstr(el)

    def cmd_newvarstrcte(self, el):
        self._setvarstr(el, constant=True)

    def cmd_setvarstr(self, el):
        self._setvarstr(el, must_exist=True)

    def cmd_printf(self, el):
        """GenCase prints ``text`` (``\\n`` a line break; no [ ] substitution in v5.0) when the
        ``if`` expression, if any, is true: no particles. sphflex only checks both."""
        r = self.r
        r.check_attrs(el, ("text", "if"))
        r.str_(el, "text", required=True)
        if el.get("if") is not None:
            r.expr(el, el.get("if").strip().lstrip("#"), "attribute 'if'")

    # -- settings --------------------------------------------------------------------------
    def cmd_setdrawmode(self, el):
        self.r.check_attrs(el, ("mode",))
        self.st.mode = self.r.str_(el, "mode", required=True, choices=DRAW_MODES).lower()

    def cmd_setactive(self, el):
        self.r.check_attrs(el, ("drawpoints", "drawshapes", "vtkout"))
        self.st.draw_points = self.r.bool_(el, "drawpoints", self.st.draw_points)

    def cmd_setfrdrawmode(self, el):
        self.r.check_attrs(el, ("auto",))
        self.st.free_draw = self.r.bool_(el, "auto", False)

    def cmd_resetdraw(self, el):
        """GenCase's <resetdraw>: erases every point drawn so far and restores the starting state
        (:meth:`_State.reset_draw`)."""
        self.r.check_attrs(el)
        self.st.reset_draw()
        self.canvas = Canvas(self.lat, track_from=self.mkc["mkboundfirst"] if self.mkc else None)

    def _mk(self, el, kind):
        r = self.r
        r.check_attrs(el, ("mk",))
        mk = r.int_(el, "mk", required=True)
        count = self.mkc["fluidcount"] if kind == "fluid" else self.mkc["boundcount"]
        if not 0 <= mk < count:
            raise r.error(el, f"mk{kind}={mk} is outside 0..{count - 1} set by <mkconfig {kind}count=\"{count}\">")
        self.st.kind, self.st.mk = kind, mk

    def cmd_setmkfluid(self, el):
        self._mk(el, "fluid")

    def cmd_setmkbound(self, el):
        self._mk(el, "bound")

    def _mknext(self, el, kind):
        """``<setmknextbound next="true|false">`` (and ``setmknextfluid``): when the current mk is
        of that kind, the next one (``true``) or the previous one (``false``); otherwise (none
        set, ``setmkvoid``, the other kind, after ``resetdraw``) mk 0 of that kind. Outside
        0..count-1 GenCase stops ("Invalid mk value for the rank set"). Measured: probe cases
        ``more_mknext*``."""
        r = self.r
        r.check_attrs(el, ("next",))
        nxt = r.bool_(el, "next", required=True)
        mk = self.st.mk + (1 if nxt else -1) if self.st.kind == kind else 0
        count = self.mkc["fluidcount"] if kind == "fluid" else self.mkc["boundcount"]
        if not 0 <= mk < count:
            raise r.error(el, f"<{el.tag}> gives mk{kind}={mk}, outside 0..{count - 1} set by "
                              f"<mkconfig {kind}count=\"{count}\">")
        self.st.kind, self.st.mk = kind, mk

    def cmd_setmknextfluid(self, el):
        self._mknext(el, "fluid")

    def cmd_setmknextbound(self, el):
        self._mknext(el, "bound")

    def cmd_setmknextauto(self, el):
        """``auto="false"`` changes nothing (measured). ``auto="true"`` makes GenCase give the next
        mk to each part it draws a shape with (a solid box takes 12 mk, a triangle 1): refused."""
        r = self.r
        r.check_attrs(el, ("auto",))
        if r.bool_(el, "auto", required=True):
            raise r.error(el, "<setmknextauto auto=\"true\"> is not supported: GenCase then gives a new mk to every "
                              "part of a shape it draws (12 for a solid box), which sphflex does not reproduce")

    def cmd_setmkvoid(self, el):
        self.r.check_attrs(el)
        self.st.kind, self.st.mk = "void", None

    def _no_free_draw(self, el):
        """Refuse a shape under free drawing (``setfrdrawmode auto="true"``), whose free points
        sphflex draws for cylinders and points only."""
        if self.st.free_draw:
            raise self.r.error(el, "free drawing (setfrdrawmode) is supported for <drawcylinder>, <drawpoint> "
                                   "and <drawpoints> only")

    def label(self, el):
        """The label the current mk paints (None: void); :meth:`_emit` skips draws without one."""
        st = self.st
        if st.kind == "void":
            return None
        if st.kind == "fluid":
            return st.mk + self.mkc["mkfluidfirst"]
        return st.mk + self.mkc["mkboundfirst"]

    # -- transformations -------------------------------------------------------------------
    def cmd_matrixreset(self, el):
        self.r.check_attrs(el)
        self.st.matrix = np.eye(4)

    def cmd_matrixsave(self, el):
        self.r.check_attrs(el)
        self.st.saved.append(self.st.matrix.copy())

    def cmd_matrixload(self, el):
        self.r.check_attrs(el)
        if not self.st.saved:
            raise self.r.error(el, "no matrix was saved with <matrixsave>")
        self.st.matrix = self.st.saved.pop()

    def cmd_move(self, el):
        x, y, z = self.r.xyz(el)
        t = np.eye(4)
        t[:3, 3] = (x, y, z)
        self.st.matrix = self.st.matrix @ t

    def cmd_scale(self, el):
        x, y, z = self.r.xyz(el, default=1.0)
        if min(x, y, z) <= 0:
            raise self.r.error(el, "scale factors must be positive")
        self.st.matrix = self.st.matrix @ np.diag([x, y, z, 1.0])

    def cmd_rotate(self, el):
        r = self.r
        r.check_attrs(el, ("ang", "x", "y", "z"))
        ang = -math.radians(r.num(el, "ang", required=True))      # GenCase turns by -ang (probe family "rotate")
        axis = np.array([r.num(el, k, 0.0) for k in "xyz"])
        norm = np.linalg.norm(axis)
        if norm == 0:
            raise r.error(el, "rotation axis (x, y, z) is zero")
        ux, uy, uz = axis / norm
        c, s = math.cos(ang), math.sin(ang)
        rot = np.array([
            [c + ux * ux * (1 - c), ux * uy * (1 - c) - uz * s, ux * uz * (1 - c) + uy * s],
            [uy * ux * (1 - c) + uz * s, c + uy * uy * (1 - c), uy * uz * (1 - c) - ux * s],
            [uz * ux * (1 - c) - uy * s, uz * uy * (1 - c) + ux * s, c + uz * uz * (1 - c)]])
        m = np.eye(4)
        m[:3, :3] = rot
        self.st.matrix = self.st.matrix @ m

    def tf(self, pts):
        pts = np.asarray(pts, float).reshape(-1, 3)
        with np.errstate(over="ignore", invalid="ignore"):
            out = pts @ self.st.matrix[:3, :3].T + self.st.matrix[:3, 3]
        if not np.isfinite(out).all():
            raise DrawError("the transformed coordinates overflow (check <move>, <scale> and the points)")
        return out

    def aligned(self):
        """True when the matrix only translates and scales (boxes stay lattice-aligned)."""
        m = self.st.matrix[:3, :3]
        return np.allclose(m, np.diag(np.diag(m)), atol=1e-12)

    # -- lists -----------------------------------------------------------------------------
    def cmd_runlist(self, el):
        r = self.r
        r.check_attrs(el, ("name", "times"))
        name = r.str_(el, "name", required=True)
        if name not in self.lists:
            raise r.error(el, f"undefined list {name!r}", sorted(self.lists) or ["(no lists defined)"])
        for _ in range(r.int_(el, "times", 1, low=0, high=MAX_RUNLIST_TIMES)):
            self.run_list(self.lists[name])

    # -- helpers ---------------------------------------------------------------------------
    def _points(self, el, min_count, tag="point"):
        pts = []
        for ch in el:
            if self.r.is_element(ch) and ch.tag == tag:
                pts.append(self.r.xyz(ch, required=True))
        if len(pts) < min_count:
            raise self.r.error(el, f"needs at least {min_count} <{tag}> element(s), found {len(pts)}")
        return np.array(pts, float)

    def _layers(self, el):
        lay = self.r.child(el, "layers")
        if lay is None:
            return (0.0,)
        self.r.check_attrs(lay, ("vdp",))
        raw = self.r.str_(lay, "vdp", required=True)
        vals = []
        for part in raw.split(","):
            p = part.strip()
            if p.endswith("*"):
                # 'v*': GenCase draws the same points as for 'v' (boxes of every fill and draw
                # mode, spheres, cylinders, extrusions: probe cases refused_layers-star and the
                # exploration of docs/gencase-conventions.md); the mark only concerns its shape output
                p = p[:-1].strip()
            vals.append(self.r.value(lay, p, "layer offset"))
        return tuple(vals)

    def _emit(self, el, cells=None, free=None, box=None):
        """Paint the current mk (or void) on cells / free points; count what was drawn.
        ``box``: the cells are a solid axis-aligned box (lo, hi), whose faces the canvas keeps."""
        if not self.st.draw_points:
            return
        if self.st.kind is None:
            # no <setmk...> yet (or since <resetdraw/>): GenCase draws nothing and says nothing
            # (probe cases state_resetdraw-mk_2d); sphflex does the same and warns
            self.warnings.append(f"{self.r.where(el)}: draws nothing: no <setmkfluid>, <setmkbound> "
                                 "or <setmkvoid> before it (GenCase skips it too)")
            self.drawn.append((el.sourceline, el.tag, 0))
            return
        label = self.label(el)
        n = 0
        if cells is not None and cells.size:
            self.canvas.paint(cells, label, box=box)
            n += cells.size
        if free is not None and len(free):
            self.canvas.paint_free(free, label)
            n += len(free)
        self.drawn.append((el.sourceline, el.tag, n))

    def _outside(self, el, lo, hi):
        """True (and a warning) when a shape's bounding box misses the domain entirely: GenCase
        draws nothing for it and says nothing (probe cases heldout_matrix-shapes_2d before its
        box was moved in, exploration cases with boxes wholly below pointmin); the caller skips
        the shape."""
        lat = self.lat
        dom_lo = lat.pmin - 0.5 * lat.dp
        dom_hi = lat.pmin + (lat.n - 0.5) * lat.dp
        lo = np.array(lo, float)
        hi = np.array(hi, float)
        if lat.dim == 2:
            lo[1], hi[1] = min(lo[1], dom_lo[1]), max(hi[1], dom_hi[1])
        if np.any(hi < dom_lo) or np.any(lo >= dom_hi):
            self.warnings.append(
                f"{self.r.where(el)}: draws nothing: it lies outside the domain (its extent "
                f"{tuple(float(v) for v in np.round(lo, 9))}..{tuple(float(v) for v in np.round(hi, 9))} does not "
                f"meet pointmin..pointmax {tuple(float(v) for v in lat.pmin)}..{tuple(float(v) for v in lat.pmax)}; "
                "GenCase skips it too)")
            self.drawn.append((el.sourceline, el.tag, 0))
            return True
        return False

    # -- boxes -----------------------------------------------------------------------------
    def _box_geometry(self, el, allowed_children):
        r = self.r
        for ch in r.children(el, allowed_children):
            pass
        p = r.child(el, "point", required=True)
        p0 = np.array(r.xyz(p, required=True))
        size_el, end_el = r.child(el, "size"), r.child(el, "endpoint")
        if (size_el is None) == (end_el is None):
            raise r.error(el, "give exactly one of <size> or <endpoint>")
        if size_el is not None:
            p1 = p0 + np.array(r.xyz(size_el, required=True))
        else:
            p1 = np.array(r.xyz(end_el, required=True))
        return p0, p1

    def _boxfill(self, el):
        bf = self.r.child(el, "boxfill")
        if bf is None:
            # GenCase refuses the case: "Some element is missing 'boxfill'" (probe cases
            # heldout_tilted-tank-ramp_2d)
            raise self.r.error(el, "<drawbox> needs a <boxfill> (solid, all, or faces such as 'bottom | left')")
        text = self.r.text(bf).lower()
        solid, faces = False, set()
        for tok in text.split("|"):
            parts = [t.strip() for t in tok.split("^")]
            base, minus = parts[0], parts[1:]
            if base == "solid":
                if minus:
                    raise self.r.error(bf, "'solid' cannot be combined with '^'")
                solid = True
                continue
            if base == "all":
                sel = set(shapes.FACES)
            elif base in shapes.FACES:
                sel = {base}
            else:
                raise self.r.error(bf, f"unknown box fill {base!r}", ["solid", "all", *shapes.FACES])
            for m in minus:
                if m not in shapes.FACES:
                    raise self.r.error(bf, f"unknown box face {m!r}", shapes.FACES)
                sel.discard(m)
            faces |= sel
        return solid, faces

    def cmd_drawbox(self, el):
        r = self.r
        r.check_attrs(el, ("objname",))
        p0, p1 = self._box_geometry(el, {"boxfill", "point", "size", "endpoint", "layers"})
        solid, faces = self._boxfill(el)
        layers = self._layers(el)
        corners = self.tf(np.array([[x, y, z] for x in (p0[0], p1[0]) for y in (p0[1], p1[1])
                                    for z in (p0[2], p1[2])]))
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        grow = max(0.0, max(layers)) * self.lat.dp
        if self._outside(el, lo - grow, hi + grow):
            return
        mode = self.st.mode
        if solid and not faces and self.aligned() and mode in ("full", "solid"):
            # a solid box whose size (or endpoint - point) is negative on an odd number of axes is
            # turned inside out in GenCase: full mode draws its faces only (as face mode), solid
            # mode nothing; an even number draws as usual (probe cases heldout_negative-size-solid_*;
            # exploration boxes negative in x, y, z, xz, xy, xyz, 2-D and 3-D)
            sw = self.tf([p1])[0] - self.tf([p0])[0]
            if sum(1 for a in range(3) if sw[a] < 0) % 2:
                if mode == "solid":
                    self._emit(el, shapes._empty())
                    return
                mode = "face"
        if solid and not faces and mode in ("full", "face") and layers == (0.0,) and self.aligned():
            line = shapes.box_line_solid(self.lat, lo, hi)
            if line is not None:
                self._emit(el, line)
                return
        if mode == "face" and solid:
            solid, faces = False, set(shapes.FACES)
            # a layered solid box in face mode: the six faces of its largest layer only, as a
            # solid box with layers is its largest grown box (probe cases heldout_face-solid-layers_*;
            # exploration: vdp 0,1 / 0,1,2 / 1,2 / 0)
            layers = (max(layers),)
        lsign = [1.0, 1.0, 1.0]
        if self.aligned() and mode != "wire":
            # GenCase names the faces from the point: 'bottom' is the face at the point's z even
            # when the size (or endpoint - point) is negative there (probe cases
            # heldout_negative-size_*): swap the names on such axes
            sw = self.tf([p1])[0] - self.tf([p0])[0]
            other = {"left": "right", "right": "left", "front": "back", "back": "front",
                     "bottom": "top", "top": "bottom"}
            for a in range(3):
                if sw[a] < 0:
                    lsign[a] = -1.0
            faces = {other[f] if lsign[shapes.FACE_AXIS[f][0]] < 0 else f for f in faces}
        box = None
        if self.aligned():
            if solid and mode != "wire":
                # a solid box with layers is its box grown by the largest layer only (grown
                # inwards where the size is negative: probe cases heldout_negative-size-solid_*)
                layers = (max(layers),)
                g = max(layers) * self.lat.dp * np.asarray(lsign)
                box = (np.minimum(lo - g, hi + g), np.maximum(lo - g, hi + g))
            if mode == "wire":
                cells = shapes.box_wire(self.lat, lo, hi)
            else:
                size = self._layer_size(el, layers)
                cells = shapes.box_aligned(self.lat, lo, hi, sorted(faces), solid,
                                           interior_only=(mode == "solid" and solid), layers=layers, size=size,
                                           lsign=lsign)
                if solid and faces:
                    cells = np.union1d(cells, shapes.box_aligned(self.lat, lo, hi, sorted(faces), False,
                                                                 layers=layers, size=size, lsign=lsign))
        else:
            cells = self._box_rotated(el, p0, p1, solid, faces, layers)
        self._emit(el, cells, box=box)

    def _layer_size(self, el, layers):
        """The ``<size>`` of a layered box as written, when the matrix only translates (GenCase
        grows a layer from the point and the size: :func:`shapes._layer_limits`); else None."""
        if layers == (0.0,) or not np.array_equal(self.st.matrix[:3, :3], np.eye(3)):
            return None
        el_size = self.r.child(el, "size")
        if el_size is None:
            return None
        size = np.array(self.r.xyz(el_size, required=True))
        return size if np.all(size >= 0) else None

    def _box_rotated(self, el, p0, p1, solid, faces, layers):
        """A box under a rotation: GenCase's triangles of its faces (shapes.box_turned); each
        layer is the box grown by ``v`` dp on the sides whose face is drawn (all for solid)."""
        if self.st.mode in ("wire", "solid"):
            raise self.r.error(el, f"draw mode {self.st.mode!r} is not supported for rotated boxes")
        lo, hi = np.minimum(p0, p1), np.maximum(p0, p1)
        out = []
        for v in layers:
            off = v * self.lat.dp
            a, b = lo.copy(), hi.copy()
            for f in (shapes.FACES if solid else faces):
                axis, side = shapes.FACE_AXIS[f]
                if side:
                    b[axis] += off
                else:
                    a[axis] -= off
            corners = self.tf([[(a, b)[x][0], (a, b)[y][1], (a, b)[z][2]]
                               for z in (0, 1) for y in (0, 1) for x in (0, 1)])
            out.append(shapes.box_turned(self.lat, corners, faces, solid))
        return shapes._union(out)

    # -- rounded shapes --------------------------------------------------------------------
    def cmd_drawsphere(self, el):
        r = self.r
        r.check_attrs(el, ("radius", "objname"))
        r.children(el, {"point", "layers"})
        radius = r.num(el, "radius", required=True)
        if radius <= 0:
            raise r.error(el, "radius must be positive")
        c = self.tf(self._points(el, 1))[0]
        # GenCase moves the centre with the matrix and keeps the radius, under a non-uniform
        # <scale> too (probe cases heldout_matrix-3d_3d, heldout_scaled-sphere_*)
        layers = self._layers(el)
        rmax = radius + max(max(layers), 0) * self.lat.dp + self.lat.dp
        if self._outside(el, c - rmax, c + rmax):
            return
        self._no_free_draw(el)
        out = []
        mode = self.st.mode
        if mode not in ("full", "face", "solid"):
            raise r.error(el, f"draw mode {mode!r} is not supported for spheres")
        # with a <layers> element (even vdp="0") GenCase draws each layer's shell in every draw
        # mode, as face mode (exploration cases, docs/gencase-probes.md)
        if r.child(el, "layers") is not None:
            mode = "face"
        for v in layers:
            rad = radius + v * self.lat.dp
            if rad <= 0:       # GenCase refuses such a layer ("Radius cannot be less or equal to zero")
                raise r.error(el, f"layer {v:g} leaves the sphere a radius {rad:g} <= 0")
            half = shapes.sphere_box_half(self.st.matrix, rad, self.lat.dp)
            out.append(shapes.sphere_lattice(self.lat, c, rad, mode, half))
        self._emit(el, shapes._union(out))

    def _mask(self, el, nfaces):
        raw = el.get("mask")
        if raw is None or raw.strip() in ("", "0"):
            return set()
        text = raw.strip()
        try:
            if "|" in text:
                idx = {int(t) for t in text.split("|") if t.strip()}
            else:
                bits = int(text)
                idx = {i + 1 for i in range(nfaces) if bits >> i & 1}
        except ValueError:
            raise self.r.error(el, f"mask {raw!r} is not a list of face numbers like '1 | 3'") from None
        bad = [i for i in idx if not 1 <= i <= nfaces]
        if bad:
            raise self.r.error(el, f"mask names face(s) {bad} but the shape has faces 1..{nfaces}")
        return idx

    def cmd_drawcylinder(self, el):
        r = self.r
        r.check_attrs(el, ("radius", "mask", "objname"))
        r.children(el, {"point", "layers"})
        radius = r.num(el, "radius", required=True)
        if radius <= 0:
            raise r.error(el, "radius must be positive")
        # GenCase moves the axis ends with <scale> (uniform or not) but keeps the radius
        # (exploration cases with scales 0.5 to 2 in every draw mode, docs/gencase-probes.md)
        pts = self.tf(self._points(el, 2))
        if len(pts) != 2:
            raise r.error(el, "a cylinder takes exactly two <point> elements (the axis ends)")
        p1, p2 = pts
        if np.array_equal(p1, p2):      # GenCase: "Points cannot be equal"
            raise r.error(el, "the two points of the cylinder axis coincide")
        mask = self._mask(el, 3)
        layers = self._layers(el)
        rmax = radius + max(max(layers), 0) * self.lat.dp + self.lat.dp
        if self._outside(el, np.minimum(p1, p2) - rmax, np.maximum(p1, p2) + rmax):
            return
        if self.st.free_draw:
            if layers != (0.0,):
                raise r.error(el, "layers are not supported with free drawing")
            try:
                free = shapes.cylinder_free(self.lat, p1, p2, radius)
            except ValueError as exc:
                raise r.error(el, str(exc)) from None
            self._emit(el, free=free)
            return
        covers = (1 not in mask, 2 not in mask)
        tube = 3 not in mask
        mode = self.st.mode
        if mode not in ("full", "face", "solid"):
            raise r.error(el, f"draw mode {mode!r} is not supported for cylinders")
        # GenCase (probe cases cyl_*, docs/gencase-probes.md, and exploration cases): with a mask
        # or a <layers> element (even vdp="0") every mode draws the surfaces only, as face mode:
        # the tube and the covers not masked. Layer v offsets the drawn surfaces by v dp: a drawn
        # cover moves v dp out along the axis (a masked one stays, and so does the tube's end
        # there), the radius grows by v dp where the tube is drawn (covers alone keep r).
        # Without mask or layers, full mode draws the whole cylinder and solid mode its inside
        surfaces = mode == "face" or bool(mask) or r.child(el, "layers") is not None
        u = (p2 - p1) / np.linalg.norm(p2 - p1)
        out = []
        for v in layers:
            off = v * self.lat.dp
            q1 = p1 - off * u if covers[0] else p1
            q2 = p2 + off * u if covers[1] else p2
            # a radius below dp/2 leaves the tube as the axis line (R = 0), none below -dp/2
            rad = radius + off if tube else radius
            if surfaces:
                out.append(shapes.cylinder_lattice(self.lat, q1, q2, rad, tube=tube, covers=covers, inside=False))
            elif mode == "solid":
                out.append(shapes.cylinder_lattice(self.lat, q1, q2, rad, tube=False, covers=(False, False)))
            else:
                out.append(shapes.cylinder_lattice(self.lat, q1, q2, rad))
        self._emit(el, shapes._union(out))

    # -- polygons and extrusions -----------------------------------------------------------
    def cmd_drawpolygon(self, el):
        r = self.r
        r.check_attrs(el, ("objname",))
        r.children(el, {"point"})
        pts = self.tf(self._points(el, 3))
        if self._outside(el, pts.min(axis=0), pts.max(axis=0)):
            return
        self._no_free_draw(el)
        if self.st.mode == "wire":        # its edges (shapes.polygon_wire; probe more_wire-hexagon_3d)
            self._emit(el, shapes.polygon_wire(self.lat, pts))
            return
        self._emit(el, shapes.polygon(self.lat, pts))

    def cmd_drawextrude(self, el):
        r = self.r
        r.check_attrs(el, ("closed", "objname"))
        r.children(el, {"point", "extrude", "layers"})
        closed = r.bool_(el, "closed", False)
        pts = self._points(el, 2)
        ex = r.child(el, "extrude", required=True)
        e = np.array(r.xyz(ex, required=True))
        if np.linalg.norm(e) == 0:
            raise r.error(ex, "the extrusion vector is zero")
        layers = self._layers(el)
        base = self.tf(pts)
        evec = self.tf([e])[0] - self.tf([[0.0, 0.0, 0.0]])[0]
        allp = np.concatenate([base, base + evec])
        if self._outside(el, allp.min(axis=0) - self.lat.dp, allp.max(axis=0) + self.lat.dp):
            return
        self._no_free_draw(el)
        if self.st.mode == "wire":
            # the profile, its copy and the edges between them, no diagonal (probe case
            # more_wire-extrude-closed_3d, exploration b27_extrude_wire)
            if layers != (0.0,):
                raise r.error(el, "draw mode 'wire' with <layers> is not supported for <drawextrude>")
            prof = shapes.ring(base) if closed else np.stack([base[:-1], base[1:]], axis=1)
            ends = np.concatenate([prof, prof + evec, np.stack([base, base + evec], axis=1)])
            self._emit(el, shapes.lines(self.lat, ends))
            return
        self._emit(el, shapes.extrusion(self.lat, base, evec, closed, layers))

    def _faceted(self, el, count, attrs=("objname",)):
        """The points of a triangle-based command (``count`` points, None: 2 or more)."""
        r = self.r
        r.check_attrs(el, attrs)
        r.children(el, {"point"})
        pts = self._points(el, count or 2)
        if count and len(pts) != count:
            raise r.error(el, f"<{el.tag}> takes exactly {count} <point> elements, found {len(pts)}")
        pts = self.tf(pts)
        if self._outside(el, pts.min(axis=0), pts.max(axis=0)):
            return None
        self._no_free_draw(el)
        return pts

    def cmd_drawtriangle(self, el):
        # as a triangle of drawtriangles: its edges in draw mode wire, nothing when it has no
        # area (probe cases more_triangle-wire_3d, more_degenerate-triangle_3d)
        pts = self._faceted(el, 3)
        if pts is None:
            return
        self._emit(el, shapes.triangle_set(self.lat, pts[None], wire=self.st.mode == "wire"))

    def cmd_drawquadri(self, el):
        pts = self._faceted(el, 4)
        if pts is None:
            return
        if self.st.mode == "wire":        # its 4 edges, no diagonal (probe case more_wire-quadri_3d)
            self._emit(el, shapes.lines(self.lat, shapes.ring(pts)))
            return
        self._emit(el, shapes.triangles(self.lat, shapes.quads(self.lat, [pts])))

    def cmd_drawline(self, el):
        # as one segment of drawlines (shapes.lines): a line of length zero draws nothing
        # (probe case more_degenerate-line_3d)
        pts = self._faceted(el, 2)
        if pts is None:
            return
        self._emit(el, shapes.lines(self.lat, pts[None]))

    def cmd_drawprism(self, el):
        pts = self._faceted(el, 6)
        if pts is None:
            return
        mode = self.st.mode
        if mode == "wire":                # its 9 edges (probe case more_wire-prism_3d)
            ends = np.concatenate([shapes.ring(pts[:3]), shapes.ring(pts[3:]), np.stack([pts[:3], pts[3:]], axis=1)])
            self._emit(el, shapes.lines(self.lat, ends))
            return
        self._emit(el, shapes.prism(self.lat, pts, surface=mode != "solid", inside=mode != "face"))

    def cmd_drawbeach(self, el):
        """GenCase's beach: the profile (its points, taken as a closed polygon) extruded along
        the local y axis to y = 0, as a closed solid (shapes.closed_extrusion with the base at
        y = 0); ``mask`` bits: 1 the cap at y = 0, 2 the cap of the points, 4, 8, ... the walls
        from each point to the next (probe cases ``polygon_beach*``, ``refused_drawbeach_2d``)."""
        r = self.r
        r.check_attrs(el, ("objname", "mask"))
        r.children(el, {"point"})
        pts = self._points(el, 3)
        mode = self.st.mode
        if mode == "wire" and (el.get("mask") or "").strip() not in ("", "0"):
            raise r.error(el, "draw mode 'wire' with a mask is not supported for <drawbeach>")
        self._no_free_draw(el)
        floor_ = pts.copy()
        floor_[:, 1] = 0.0
        top, base = self.tf(pts), self.tf(floor_)
        allp = np.concatenate([top, base])
        if self._outside(el, allp.min(axis=0), allp.max(axis=0)):
            return
        if mode == "wire":
            # the edges of both caps' fan triangles and between the caps, no wall diagonal
            # (probe case more_wire-beach_3d, exploration b27_beach_wire)
            ends = np.concatenate([shapes.fan_edges(self.lat, top), shapes.fan_edges(self.lat, base),
                                   np.stack([base, top], axis=1)])
            self._emit(el, shapes.lines(self.lat, ends))
            return
        skip = {f - 1 for f in self._mask(el, 2 + len(pts))}
        self._emit(el, shapes.closed_extrusion(self.lat, base, top, skip, surface=mode != "solid",
                                               inside=mode != "face"))

    # -- lines and triangle lists (probe family ``more``) ----------------------------------
    def _segments(self, el, pts):
        """Segments between consecutive points (:func:`shapes.lines`, after the matrix)."""
        pts = self.tf(pts)
        if self._outside(el, pts.min(axis=0), pts.max(axis=0)):
            return None
        self._no_free_draw(el)
        return shapes.lines(self.lat, np.stack([pts[:-1], pts[1:]], axis=1))

    def cmd_drawlines(self, el):
        """GenCase's ``drawlines``: the polyline through its points (2 or more; not closed), i.e.
        one ``drawline`` per consecutive pair, the same in every draw mode (probe cases
        ``more_lines*``)."""
        r = self.r
        r.check_attrs(el, ("objname",))
        r.children(el, {"point"})
        cells = self._segments(el, self._points(el, 2))
        if cells is not None:
            self._emit(el, cells)

    def cmd_setlinebegin(self, el):
        """Where the next ``drawlineto`` starts (x, y and z required, as GenCase); the point is
        kept as written and goes through the matrix when the line is drawn."""
        self.st.line_begin = np.array(self.r.xyz(el, required=True), float)

    def cmd_drawlineto(self, el):
        """GenCase's ``drawlineto``: a line from the line begin to this point, which becomes the
        next line begin. Both ends are kept as written and go through the matrix of the
        ``drawlineto`` (a ``<move>`` between setlinebegin and drawlineto moves both ends); with
        no ``setlinebegin`` (or since ``<resetdraw>``) the line starts at pointmin. Measured:
        probe cases ``more_lineto*``."""
        end = np.array(self.r.xyz(el, required=True), float)
        begin = self.lat.pmin.copy() if self.st.line_begin is None else self.st.line_begin
        self.st.line_begin = end
        cells = self._segments(el, np.stack([begin, end]))
        if cells is not None:
            self._emit(el, cells)

    def _triangle_list(self, el, corners):
        corners = self.tf(np.asarray(corners, float).reshape(-1, 3)).reshape(-1, 3, 3)
        allp = corners.reshape(-1, 3)
        if self._outside(el, allp.min(axis=0), allp.max(axis=0)):
            return
        self._no_free_draw(el)
        self._emit(el, shapes.triangle_set(self.lat, corners, wire=self.st.mode == "wire"))

    def cmd_drawtriangles(self, el):
        """GenCase's ``drawtriangles``: ``<points>`` (``<point>`` list) and ``<triangles>``
        (``<triangle x= y= z=>``: three point indices from 0), drawn as independent triangles
        (:func:`shapes.triangle_set`: never filled, even when they close a solid)."""
        r = self.r
        r.check_attrs(el, ("objname",))
        r.children(el, {"points", "triangles"})
        pel = r.child(el, "points", required=True)
        tel = r.child(el, "triangles", required=True)
        r.check_attrs(pel)
        r.check_attrs(tel)
        r.children(pel, {"point"})
        r.children(tel, {"triangle"})
        pts = self._points(pel, 1)
        idx = []
        for t in r.children(tel, {"triangle"}):
            r.check_attrs(t, ("x", "y", "z"))
            ijk = [r.int_(t, a, required=True) for a in "xyz"]
            bad = [i for i in ijk if not 0 <= i < len(pts)]
            if bad:
                raise r.error(t, f"<triangle> refers to point {bad[0]}, but <points> holds points 0..{len(pts) - 1}")
            idx.append(ijk)
        if not idx:
            raise r.error(tel, "<triangles> holds no <triangle>")
        self._triangle_list(el, pts[np.array(idx)])

    def cmd_drawtrianglesfan(self, el):
        """GenCase's ``drawtrianglesfan``: triangles (P0, Pi, Pi+1) (3 points or more)."""
        self.r.check_attrs(el, ("objname",))
        self.r.children(el, {"point"})
        pts = self._points(el, 3)
        self._triangle_list(el, [pts[[0, i, i + 1]] for i in range(1, len(pts) - 1)])

    def cmd_drawtrianglesstrip(self, el):
        """GenCase's ``drawtrianglesstrip``: triangles (Pi, Pi+1, Pi+2) (3 points or more)."""
        self.r.check_attrs(el, ("objname",))
        self.r.children(el, {"point"})
        pts = self._points(el, 3)
        self._triangle_list(el, [pts[i:i + 3] for i in range(len(pts) - 2)])

    def cmd_drawpyramid(self, el):
        """GenCase's ``drawpyramid``: the apex and then the base's points (4 points or more);
        ``mask`` bits 1 the base, 2, 4, ... the walls from each base point to the next
        (:func:`shapes.pyramid`)."""
        r = self.r
        r.check_attrs(el, ("objname", "mask"))
        r.children(el, {"point"})
        pts = self._points(el, 4)
        pts = self.tf(pts)
        if self._outside(el, pts.min(axis=0), pts.max(axis=0)):
            return
        self._no_free_draw(el)
        skip = {f - 1 for f in self._mask(el, len(pts))}
        masked = (el.get("mask") or "").strip() not in ("", "0")
        if not shapes._flat_convex(pts[1:]):
            # measured for flat convex bases; for the others the split of the base was fitted on 2
            # probe and 11 exploration bases and reproduces 7 of the 11 (docs/gencase-conventions.md)
            self.warnings.append(f"{r.where(el)}: the base is not flat and convex: GenCase's split of such a base "
                                 "is only partly known, the particles may differ from GenCase's by a few points "
                                 "(a flat convex base, or several pyramids, are drawn exactly)")
        self._emit(el, shapes.pyramid(self.lat, pts, skip, self.st.mode, masked=masked))

    # -- fills -----------------------------------------------------------------------------
    def _modefill(self, el):
        mf = self.r.child(el, "modefill")
        text = "void" if mf is None else self.r.text(mf).lower()
        modes = {t.strip() for t in text.split("|") if t.strip()}
        bad = modes - set(FILL_MODES)
        if bad or not modes:
            raise self.r.error(mf if mf is not None else el, f"unknown fill mode {sorted(bad) or text!r}", FILL_MODES)
        return modes

    def cmd_fillbox(self, el):
        r = self.r
        r.check_attrs(el, ("x", "y", "z", "mkfluid", "mkbound", "objname"))
        seed = np.array([r.num(el, k, required=True) for k in "xyz"])
        p0, p1 = self._box_geometry(el, {"modefill", "point", "size", "endpoint"})
        if not self.aligned():
            raise r.error(el, "<fillbox> under a rotation is not supported")
        p0, p1 = self.tf([p0, p1])
        if self._outside(el, np.minimum(p0, p1), np.maximum(p0, p1)):
            return
        # the points strictly inside the box's cell range (the cells of drawbox, less its faces),
        # in y too in 2-D (a box of zero width in y fills nothing): measured, fill_fillbox-small_2d
        # and exploration boxes with faces 0.3, 0.5 and 0.7 dp off a point
        lo = [int(cell_of((min(p0[a], p1[a]) - self.lat.pmin[a]) / self.lat.dp)) + 1 for a in range(3)]
        hi = [int(cell_of((max(p0[a], p1[a]) - self.lat.pmin[a]) / self.lat.dp)) - 1 for a in range(3)]
        self._fill(el, self.tf([seed])[0], lo, hi)

    def cmd_fillprism(self, el):
        """GenCase's ``fillprism``: a fill (seed ``x, y, z``, ``<modefill>`` required) kept to the
        points strictly inside the prism of its 6 points (:func:`shapes.prism_interior`: snapped
        vertices; nothing when the first triangle's normal does not point towards the second, as
        drawprism's fill). Measured on probe cases ``more_fillprism*``."""
        r = self.r
        r.check_attrs(el, ("x", "y", "z", "mkfluid", "mkbound", "objname"))
        r.children(el, {"point", "modefill"})
        r.child(el, "modefill", required=True)
        seed = np.array([r.num(el, k, required=True) for k in "xyz"])
        pts = self._points(el, 6)
        if len(pts) != 6:
            raise r.error(el, f"<fillprism> takes exactly 6 <point> elements, found {len(pts)}")
        pts = self.tf(pts)
        if self._outside(el, pts.min(axis=0), pts.max(axis=0)):
            return
        region = shapes.prism_interior(self.lat, pts)
        if not region.size:
            self._emit(el)
            return
        ijk = self.lat.unlinear(region)
        self._fill(el, self.tf([seed])[0], ijk.min(axis=0), ijk.max(axis=0), region=region)

    def cmd_fillpoint(self, el):
        r = self.r
        r.check_attrs(el, ("x", "y", "z", "mkfluid", "mkbound"))
        r.children(el, {"modefill"})
        seed = np.array([r.num(el, k, required=True) for k in "xyz"])
        self._fill(el, self.tf([seed])[0], [0, 0, 0], list(self.lat.n - 1))

    def cmd_fillvoidpoint(self, el):
        r = self.r
        r.check_attrs(el, ("x", "y", "z"))
        seed = np.array([r.num(el, k, required=True) for k in "xyz"])
        self._fill(el, self.tf([seed])[0], [0, 0, 0], list(self.lat.n - 1), modes={"void"})

    def _fill(self, el, seed, lo, hi, modes=None, region=None):
        """Flood-fill from ``seed`` through the points the fill mode allows, inside [lo, hi].

        ``void``: empty points; ``fluid`` / ``bound``: points of that type (restricted to the
        ``mkfluid`` / ``mkbound`` attribute when given); several kinds joined by ``|`` allow each.
        ``border`` turns the list round: the kinds listed are the border the fill stops at and it
        goes through every other kind (``border`` alone: through everything). Connectivity is by
        faces. Lattice points held by free-drawn ones (closer than the conflict distance) count
        as points of the free point's type and mk; filling them drops those free points. The
        region takes the current mk. A seed outside [lo, hi] or on a point the mode does not
        allow fills nothing (as GenCase: no error). Measured on the fill probe cases and the
        exploration cases of docs/gencase-probes.md ("Fills"). ``region`` (linear indices): the
        fill keeps to these points too (``fillprism``).
        """
        from scipy import ndimage

        r, lat = self.r, self.lat
        modes = self._modefill(el) if modes is None else modes
        lo = np.maximum(np.asarray(lo, np.int64), 0)
        hi = np.minimum(np.asarray(hi, np.int64), lat.n - 1)
        sijk = cell_of(lat.coord(seed))
        if np.any(hi < lo) or np.any(sijk < lo) or np.any(sijk > hi):
            self._emit(el)           # nothing to fill: the seed is outside the region
            return
        shape = tuple(int(x) for x in (hi - lo + 1)[::-1])   # (z, y, x)
        if math.prod(shape) > 400_000_000:
            raise r.error(el, f"the fill box holds {math.prod(shape):.4g} lattice points: too many to flood-fill "
                              "(the limit is 4e8); use a coarser dp or a smaller <fillbox>")
        check_count(math.prod(shape), "the fill box")
        sub = lat.block_cells(lo, hi)
        lab = self.canvas.label_of(sub)
        # the points free-drawn ones hold count as points of their type and mk
        fc, fl = self.canvas.free_claims()
        if len(fc):
            i = np.minimum(np.searchsorted(fc, sub), len(fc) - 1)
            held = (fc[i] == sub) & (lab < 0)
            lab[held] = fl[i[held]]
        lab = lab.reshape(shape)
        fluid_first = self.mkc["mkfluidfirst"]
        bound_first = self.mkc["mkboundfirst"]
        listed = np.zeros(shape, dtype=bool)
        if "void" in modes:
            listed |= lab < 0
        if "fluid" in modes:
            m = (lab >= fluid_first) & (lab < bound_first)
            if el.get("mkfluid") is not None:
                m &= lab == r.int_(el, "mkfluid") + fluid_first
            listed |= m
        if "bound" in modes:
            m = lab >= bound_first
            if el.get("mkbound") is not None:
                m &= lab == r.int_(el, "mkbound") + bound_first
            listed |= m
        allowed = ~listed if "border" in modes else listed
        if region is not None:
            allowed &= np.isin(sub, region).reshape(shape)
        s = tuple(int(x) for x in (sijk - lo)[::-1])
        if not allowed[s]:
            self._emit(el)           # the seed's point is not one the mode fills: nothing
            return
        structure = ndimage.generate_binary_structure(3, 1)
        comp, _ = ndimage.label(allowed, structure=structure)
        region = comp == comp[s]
        self._emit(el, sub[region.ravel()])

    # -- points ----------------------------------------------------------------------------
    def cmd_drawpoint(self, el):
        r = self.r
        r.children(el, set())
        self._draw_points(el, np.array([r.xyz(el, required=True)], float))

    def cmd_drawpoints(self, el):
        r = self.r
        r.check_attrs(el)
        r.children(el, {"point"})
        self._draw_points(el, self._points(el, 2))      # GenCase: "Point number less than 2"

    def _draw_points(self, el, pts):
        """Single points: on the lattice point whose cell holds each (free drawing: as given)."""
        pts = self.tf(pts)
        if self.st.free_draw:
            self._emit(el, free=shapes.points_free(self.lat, pts))
        else:
            self._emit(el, shapes.points_lattice(self.lat, pts))

    # -- ellipsoids ------------------------------------------------------------------------
    def cmd_drawellipsoid(self, el):
        r = self.r
        r.check_attrs(el, ("radius", "objname"))
        r.children(el, {"point"})
        radius = r.num(el, "radius", required=True)
        if radius <= 0:
            raise r.error(el, "radius must be positive")
        raw = self._points(el, 2)
        if len(raw) != 2:
            raise r.error(el, "an ellipsoid takes exactly two <point> elements (its foci)")
        if np.array_equal(raw[0], raw[1]):
            raise r.error(el, "the two points (foci) of the ellipsoid coincide")
        if self.st.free_draw:
            raise r.error(el, "free drawing (setfrdrawmode) is not supported for <drawellipsoid> (nor by GenCase)")
        f1, f2 = self.tf(raw)          # the radius is not scaled (GenCase: probe exploration)
        dp = self.lat.dp
        reach = max(radius, (math.floor(radius / dp + 0.5) + shapes.ELLIPSOID_REACH) * dp) + dp
        if self._outside(el, np.minimum(f1, f2) - reach, np.maximum(f1, f2) + reach):
            return
        mode = self.st.mode
        if mode == "wire":             # GenCase draws no point of an ellipsoid in wire mode
            cells = np.empty(0, dtype=np.int64)
        else:
            cells = shapes.ellipsoid_lattice(self.lat, f1, f2, radius, mode)
        self._emit(el, cells)

    # -- redrawing -------------------------------------------------------------------------
    def _redraw_target(self, el):
        """The label whose points a redraw changes (``mkfluid`` / ``mkbound``), or None."""
        r = self.r
        given = [k for k in ("mkfluid", "mkbound") if el.get(k) is not None]
        if len(given) > 1:
            # GenCase v5.0 then redraws the mkbound points only; sphflex asks for one
            raise r.error(el, "give one of 'mkfluid' or 'mkbound', not both")
        if not given:
            return None
        key = given[0]
        kind = key[2:]
        count = self.mkc["fluidcount"] if kind == "fluid" else self.mkc["boundcount"]
        mk = r.int_(el, key, required=True)
        if not 0 <= mk < count:
            raise r.error(el, f"{key}={mk} is outside 0..{count - 1} set by <mkconfig {kind}count=\"{count}\">")
        return mk + (self.mkc["mkfluidfirst"] if kind == "fluid" else self.mkc["mkboundfirst"])

    def _free_owned(self, free_pos):
        """Lattice cells that free points hold (closer than FREE_CONFLICT dp): GenCase keeps a free
        point's mk on them, so a redraw of that mk turns them into lattice points (measured)."""
        lat = self.lat
        if not len(free_pos):
            return np.empty(0, dtype=np.int64)
        base = cell_of(lat.coord(free_pos))
        offs = np.array([(i, j, k) for i in (-1, 0, 1) for j in (-1, 0, 1) for k in (-1, 0, 1)
                         if lat.dim == 3 or j == 0], dtype=np.int64)
        cand = (base[:, None, :] + offs[None, :, :]).reshape(-1, 3)
        src = np.repeat(np.arange(len(free_pos)), len(offs))
        ok = lat.inside(cand)
        cand, src = cand[ok], src[ok]
        d = np.linalg.norm(lat.pmin + cand * lat.dp - free_pos[src], axis=1)
        return np.unique(lat.linear(cand[d < FREE_CONFLICT * lat.dp]))

    def _redraw(self, el, lo, hi, unfiltered):
        """Give the current mk to the points of the cells ``lo..hi`` (inclusive lattice indices)
        that hold the target mk; without a target, ``unfiltered`` says which: "all" or "void"."""
        lat, cv = self.lat, self.canvas
        lo = np.maximum(np.asarray(lo, np.int64), 0)
        hi = np.minimum(np.asarray(hi, np.int64), lat.n - 1)
        if np.any(hi < lo):
            self._emit(el, np.empty(0, dtype=np.int64))
            return
        target = self._redraw_target(el)

        def within(cells):
            ijk = lat.unlinear(cells)
            return cells[np.all((ijk >= lo) & (ijk <= hi), axis=1)]

        if target is None:
            cells = lat.block_cells(lo, hi)
            if unfiltered == "void":
                taken = np.union1d(cv.cells, self._free_owned(cv.free_pos))
                cells = cells[~np.isin(cells, taken)]
        else:
            cells = np.union1d(cv.cells[cv.labels == target],
                               self._free_owned(cv.free_pos[cv.free_lab == target]))
            cells = within(cells)
        self._emit(el, cells)

    def cmd_redraw(self, el):
        """``<redraw mkfluid|mkbound="k" />``: the points of that mk take the current mk; with
        neither, every point of the domain, empty ones included (measured)."""
        self.r.check_attrs(el, ("mkfluid", "mkbound"))
        self.r.children(el, set())
        self._redraw(el, np.zeros(3, np.int64), self.lat.n - 1, "all")

    def cmd_redrawbox(self, el):
        """``<redrawbox>``: as <redraw> within a box, on the points of the box rule less its outer
        layer (cells ``cell_of(point) + 1 .. cell_of(point + size) - 1`` on each axis, no swap for
        negative sizes); with neither mk filter, only its empty points (measured)."""
        r = self.r
        r.check_attrs(el, ("mkfluid", "mkbound"))
        p0, p1 = self._box_geometry(el, {"point", "size", "endpoint"})
        if not self.aligned():
            raise r.error(el, "<redrawbox> under a rotation is not supported")
        a, b = self.tf([p0, p1])
        lo = cell_of(self.lat.coord(a)) + 1
        hi = cell_of(self.lat.coord(b)) - 1
        self._redraw(el, lo, hi, "void")
