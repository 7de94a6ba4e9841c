"""The scene: the explicit list of operators a case needs, built from its effects.

Nothing outside this list is built, compiled, allocated or called. The plan is printed by
``sphflex run`` at the start (and logged) and by ``sphflex check --json`` (``operators``);
effects sphflex cannot simulate yet are refused here (by the rules of
:mod:`sphflex.cases.runnable`, which ``sphflex check`` applies too) with a clear message instead
of being skipped silently.

The plan executes: ``Scene.interaction`` is the list of (operator name, backend operation) that
:meth:`sphflex.solver.driver.Driver.interact` calls, in order; each :class:`Operator` names the
backend operations it stands for (``calls``). The "time step" operator is the integrator, the
"structure" operators run inside it, "gauges" at the outputs.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..cases.runnable import check_runnable
from .structure import describe_layout

VISC_CODES = {"artificial": 1, "laminar+sps": 2, "laminar": 3}
DDT_CODES = {"molteni": 1, "fourtakas": 2, "fourtakas_full": 3}
KERNEL_CODES = {"cubic": 1, "wendland": 2}


@dataclass(frozen=True)
class Operator:
    name: str
    detail: str = ""
    #: the backend operations (:mod:`sphflex.solver.protocol`) this operator runs
    calls: tuple = ()


@dataclass
class Scene:
    dim: int
    has_fluid: bool
    has_bound: bool
    kernel: int = 2
    visc: int = 0                 # 0 none, 1 artificial, 2 laminar+SPS, 3 laminar
    ddt: int = 0                  # 0 none, 1 Molteni, 2 Fourtakas, 3 Fourtakas full
    gravity: bool = False
    step_algorithm: int = 1
    has_structure: bool = False
    coupled: bool = False
    #: the case's inlet/outlet zones (:class:`sphflex.cases.inout.InOut`), or None
    inout: object = None
    #: particle shifting: 0 none, else DualSPHysics' Shifting mode 1-4
    shifting: int = 0
    operators: list = field(default_factory=list)
    #: (operator name, backend operation) pairs of one interaction, in the order they run
    interaction: list = field(default_factory=list)

    @classmethod
    def from_case(cls, case):
        """The operators ``case`` needs; a case sphflex cannot run is refused here with the same
        message ``sphflex check`` gives (:func:`sphflex.cases.runnable.check_runnable`)."""
        check_runnable(case)
        eff = {e["name"]: e for e in case.effects}
        p = case.parameters
        has_fluid = "fluid" in eff
        sc = cls(dim=case.dim, has_fluid=has_fluid,
                 has_bound=any(b.kind != "fluid" for b in case.blocks),
                 kernel=p["Kernel"], step_algorithm=p["StepAlgorithm"],
                 gravity="gravity" in eff)
        if "viscosity" in eff:
            sc.visc = VISC_CODES[eff["viscosity"]["model"]]
        if "density_diffusion" in eff:
            sc.ddt = DDT_CODES[eff["density_diffusion"]["model"]]
        if "inout" in eff:
            from ..cases.inout import read_inout

            sc.inout = read_inout(case)
        if "shifting" in eff:
            sc.shifting = int(p["Shifting"])
        ops = []
        if has_fluid:
            ops.append(Operator("cell sort", "fluid particles into 2h cells every interaction", ("sort_fluid",)))
            detail = [f"{'Wendland' if sc.kernel == 2 else 'cubic spline'} kernel", "Tait EOS", "continuity"]
            if sc.visc:
                detail.append({1: "artificial viscosity", 2: "laminar+SPS viscosity", 3: "laminar viscosity"}[sc.visc])
            if sc.ddt:
                detail.append({1: "Molteni DDT", 2: "Fourtakas DDT", 3: "Fourtakas DDT (all fluid)"}[sc.ddt])
            if sc.gravity:
                detail.append("gravity")
            ops.append(Operator("fluid forces", ", ".join(detail), ("fluid_forces",)))
            if sc.has_bound:
                ops.append(Operator("boundary density", "DBC: continuity with the fluid, floored at rho0",
                                    ("boundary_density",)))
            if sc.visc == 2:
                ops.append(Operator("SPS stress", "Smagorinsky sub-particle stress from the velocity gradient",
                                    ("sps_stress",)))
            if sc.inout is not None:
                ops.append(Operator("inout zones", f"{len(sc.inout.zones)} inlet/outlet zone(s): "
                                    + "; ".join(z.describe() for z in sc.inout.zones)
                                    + "; zone particles' velocity and density imposed at the start of every step"
                                    + (" (ghost-node extrapolation, " + (
                                        "first order where det >= " + f"{sc.inout.determlimit:g})"
                                        if sc.inout.determlimit < 1e2 else "zeroth order)")
                                       if sc.inout.extrapolates else "")
                                    + ", particles released, removed and made once per step",
                                    ("inout_impose", "inout_zero", "inout_step")))
            if sc.shifting:
                from ..cases.effects import SHIFT

                sh = eff["shifting"]
                ops.append(Operator("shifting", f"Lind et al. (2012) particle shifting, {SHIFT[sc.shifting].replace('_', ' ')}"
                                    f", coefficient {sh['coef']:g}" + (
                                        f", free surface where div r < {sh['tfs']:g}" if sh["tfs"] > 0 else "")
                                    + "; concentration gradient in the last interaction of a step, applied "
                                      "after the update", ("shifting_gradient", "shift")))
        for e in case.effects:
            if e["name"] == "flexible_structure":
                fx = next(f for f in case.flexstrucs if f.mkbound + case.mkconfig["mkboundfirst"] == e["mk"])
                ops.append(Operator("structure", f"mk {e['mk']}: Total-Lagrangian SPH, {e['model'].replace('_', ' ')}, "
                                                 f"E = {fx.youngmod:g} Pa, nu = {fx.poissratio:g}, clamped to mk "
                                                 f"{e['clamp_mk']}" + (f", hourglass control {fx.hgfactor:g}"
                                                                        if fx.hgfactor > 0 else "")
                                                 + "; " + describe_layout(case, fx),
                                    ("bodies_predict", "bodies_advance", "advance_structure")))
        if "motion" in eff:
            ops.append(Operator("motion", f"prescribed motion of mkbound {eff['motion']['mkbound']}; "
                                          "boundary rows re-sorted every interaction",
                                ("move_boundaries", "clamp_motion")))
        if "fsi_coupling" in eff:
            sub = p["FlexStrucSubsteps"]
            ops.append(Operator("fsi coupling", "structure particles are DBC particles for the fluid; fluid "
                                                "pressure and viscous forces on the structure; " + (
                                                    "one time step for both" if sub == 1 else
                                                    "structure sub-steps inside the fluid step (fluid forces held"
                                                    + (", automatic count)" if sub == 0 else f", at most {sub})")),
                                ("move_boundaries", "fsi_forces", "structure_density")))
        sc.has_structure = any(e["name"] == "flexible_structure" for e in case.effects)
        sc.coupled = "fsi_coupling" in eff
        # the interaction as it runs: boundary rows moved first (prescribed motion, or the
        # structures they mirror), then the fluid's sort and pair loops
        inter = []
        if "motion" in eff or sc.coupled:
            inter.append(("motion" if "motion" in eff else "fsi coupling", "move_boundaries"))
        if has_fluid:
            inter += [("cell sort", "sort_fluid"), ("fluid forces", "fluid_forces")]
            if sc.has_bound:
                inter.append(("boundary density", "boundary_density"))
            if sc.coupled:
                inter.append(("fsi coupling", "fsi_forces"))
            if sc.visc == 2:
                inter.append(("SPS stress", "sps_stress"))
            if sc.inout is not None:
                inter.insert(inter.index(("cell sort", "sort_fluid")) + 1, ("inout zones", "inout_impose"))
                inter.insert(inter.index(("fluid forces", "fluid_forces")) + 1, ("inout zones", "inout_zero"))
            if sc.shifting:
                inter.append(("shifting", "shifting_gradient"))
        sc.interaction = inter
        crit = "force, CFL and viscous criteria" if has_fluid else "force and the structure's sound speed"
        if sc.has_structure and has_fluid:
            crit += ", structure sound speed"
        ops.append(Operator("time step", {1: "Verlet", 2: "Symplectic"}[sc.step_algorithm]
                            + f", variable dt ({crit})" + ("; whole step loop compiled" if not has_fluid else ""),
                            ("maxima", "body_dt", "check") + ({1: ("verlet_update",), 2: (
                                "symplectic_predict", "symplectic_correct")}[sc.step_algorithm] if has_fluid else ())))
        if "gauges" in eff:
            ops.append(Operator("gauges", f"{eff['gauges']['count']} run-time gauge(s)", ("fluid_view",)))
        sc.operators = ops
        return sc

    def plan(self) -> str:
        return "\n".join(f"  {o.name:<18} {o.detail}" for o in self.operators)

    def to_list(self) -> list:
        """The plan as JSON-able rows (``sphflex check --json``'s ``operators``)."""
        return [{"name": o.name, "detail": o.detail, "calls": list(o.calls)} for o in self.operators]
