"""The resolved case: frozen dataclasses, SI units, every default filled in.

Nothing downstream of :mod:`sphflex.cases` sees XML: the solver, the writers and the post
tools take a :class:`Case` (and its :class:`ParticleSet`). A case round-trips through JSON
(:meth:`Case.to_dict` / :meth:`Case.from_dict`), which is how it travels inside HDF5 files.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields

import numpy as np

# particle type codes (the ``type`` dataset of the particle files; 0-3 as GenCase writes them)
TYPE_FIXED = 0
TYPE_MOVING = 1
TYPE_FLOATING = 2
TYPE_FLUID = 3
TYPE_STRUCTURE = 4
TYPE_NAMES = {TYPE_FIXED: "fixed", TYPE_MOVING: "moving", TYPE_FLOATING: "floating",
              TYPE_FLUID: "fluid", TYPE_STRUCTURE: "structure"}
TYPE_CODES = {v: k for k, v in TYPE_NAMES.items()}


@dataclass(frozen=True)
class Constants:
    """``<constantsdef>`` with the values GenCase derives from it."""

    dim: int
    dp: float
    lattice_bound: int
    lattice_fluid: int
    gravity: tuple
    rhop0: float
    rhopgradient: int
    hswl: float
    hswl_auto: bool
    gamma: float
    speedsystem: float
    speedsystem_auto: bool
    coefsound: float
    speedsound_auto: bool
    coefh: float | None
    hdp: float | None
    cflnumber: float
    h: float
    cs0: float
    b: float
    massbound: float
    massfluid: float


@dataclass(frozen=True)
class Definition:
    """``<geometry><definition>``: the lattice."""

    dp: float
    pointref: tuple
    pointmin: tuple
    pointmax: tuple


@dataclass(frozen=True)
class Block:
    """A contiguous range of particles with one mk."""

    mk: int
    kind: str                  # fixed | moving | floating | fluid
    begin: int
    count: int
    mkbound: int | None = None
    mkfluid: int | None = None
    structure: bool = False    # a moving block that is a flexible structure

    @property
    def end(self) -> int:
        return self.begin + self.count

    @property
    def type_code(self) -> int:
        if self.structure:
            return TYPE_STRUCTURE
        return TYPE_CODES[self.kind]


@dataclass(frozen=True)
class MotionSegment:
    """One motion of an ``<objreal>`` (mvrect, mvrot, mvfile, wait, ...)."""

    kind: str
    id: int
    duration: float            # -1: forever
    next: int | None
    params: dict = field(default_factory=dict)
    line: int | None = None


@dataclass(frozen=True)
class MotionObject:
    """``<objreal ref=...>``: the prescribed motion of boundary block ``mkbound = ref``."""

    ref: int
    begin_mov: int
    start: float
    finish: float | None
    segments: tuple
    parent: int | None = None    # index of the enclosing <obj> group, for hierarchical motion
    line: int | None = None


@dataclass(frozen=True)
class FlexStrucBody:
    """``<flexstrucbody>``: a moving boundary block made elastic, clamped to other blocks."""

    mkbound: int
    mkclamp: tuple
    density: float
    youngmod: float
    poissratio: float
    constitmodel: int          # 1 plane strain, 2 plane stress, 3 St Venant-Kirchhoff 3-D
    hgfactor: float
    line: int | None = None
    damping: float = 0.0       # sphflex extension: velocity damping [1/s] (static solutions)
    gradient: int = 2          # sphflex extension: 2 second-order gradient weights, 1 first-order (DualSPHysics)
    bodyshape: str = "drawn"   # sphflex extension: "drawn" the body is the shape drawn, "particles" dp^dim each


@dataclass(frozen=True)
class Domain:
    """The simulation domain: particles leaving it are excluded."""

    posmin: tuple
    posmax: tuple


@dataclass
class ParticleSet:
    """Particle arrays, ordered by block (fixed, moving, floating, fluid)."""

    pos: np.ndarray            # (N, 3) float64
    vel: np.ndarray            # (N, 3) float64
    rho: np.ndarray            # (N,) float64
    mass: np.ndarray           # (N,) float64
    mk: np.ndarray             # (N,) int32
    type: np.ndarray           # (N,) int8, TYPE_* codes
    #: what the drawing says of the structure particles (None: no structure, or not known):
    #: ``idx`` their indices, ``under`` the mk each replaced when drawn (-1: none), ``gaps`` (n, 6)
    #: the gaps to the faces of the solid box that drew it, in dp (NaN unknown); see Canvas.drawn_info
    drawn: dict | None = None

    @property
    def n(self) -> int:
        return len(self.mk)


@dataclass(frozen=True)
class Case:
    """A fully resolved case."""

    name: str
    source: str
    dim: int
    constants: Constants
    definition: Definition
    mkconfig: dict
    parameters: dict
    parameters_given: tuple
    domain: Domain
    blocks: tuple
    motion: tuple
    flexstrucs: tuple
    initials: tuple
    floatings: tuple
    special: dict
    normals: dict | None
    variables: dict
    effects: tuple
    xml: str = ""
    particles: ParticleSet | None = field(default=None, compare=False, repr=False)
    #: line of each ``<parameter key=...>`` given in the file, for messages (empty for old files)
    parameter_lines: dict = field(default_factory=dict)
    #: what GenCase would do silently and a user most likely did not mean (``file:line: message``),
    #: printed by ``sphflex gencase`` and ``sphflex check``
    warnings: tuple = ()

    # -- queries ---------------------------------------------------------------------------
    def block(self, mk: int) -> Block:
        for b in self.blocks:
            if b.mk == mk:
                return b
        raise KeyError(mk)

    @property
    def np(self) -> int:
        return sum(b.count for b in self.blocks)

    # -- JSON ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = {}
        for f in fields(self):
            # parameter_lines and warnings are only messages; left out so that a checkpoint's
            # fingerprint (a hash of this dict) does not change with them
            if f.name in ("particles", "xml", "parameter_lines", "warnings"):
                continue
            d[f.name] = _jsonable(getattr(self, f.name))
        return d

    @classmethod
    def from_dict(cls, d: dict, xml: str = "", particles=None) -> "Case":
        c = dict(d)
        c["constants"] = Constants(**{**d["constants"], "gravity": tuple(d["constants"]["gravity"])})
        c["definition"] = Definition(**{k: tuple(v) if isinstance(v, list) else v
                                        for k, v in d["definition"].items()})
        c["domain"] = Domain(tuple(d["domain"]["posmin"]), tuple(d["domain"]["posmax"]))
        c["blocks"] = tuple(Block(**b) for b in d["blocks"])
        c["motion"] = tuple(MotionObject(**{**m, "segments": tuple(MotionSegment(**s) for s in m["segments"])})
                            for m in d["motion"])
        c["flexstrucs"] = tuple(FlexStrucBody(**{**f, "mkclamp": tuple(f["mkclamp"])}) for f in d["flexstrucs"])
        c["parameters_given"] = tuple(d["parameters_given"])
        c["initials"] = tuple(d["initials"])
        c["floatings"] = tuple(d["floatings"])
        c["effects"] = tuple(d["effects"])
        return cls(**c, xml=xml, particles=particles)


def _jsonable(v):
    if hasattr(v, "__dataclass_fields__"):
        return {k: _jsonable(x) for k, x in asdict(v).items()}
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v
