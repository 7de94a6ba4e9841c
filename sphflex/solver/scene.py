"""The scene: the explicit list of operators a case needs, built from its effects.

Nothing outside this list is built, compiled, allocated or called. The plan is printed by
``sphflex run`` at the start (and logged); effects sphflex cannot simulate yet are refused here
(by the rules of :mod:`sphflex.cases.runnable`, which ``sphflex check`` applies too) with a clear
message instead of being skipped silently.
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
    operators: list = field(default_factory=list)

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
        ops = []
        if has_fluid:
            ops.append(Operator("cell sort", "fluid particles into 2h cells every interaction"))
            detail = [f"{'Wendland' if sc.kernel == 2 else 'cubic spline'} kernel", "Tait EOS", "continuity"]
            if sc.visc:
                detail.append({1: "artificial viscosity", 2: "laminar+SPS viscosity", 3: "laminar viscosity"}[sc.visc])
            if sc.ddt:
                detail.append({1: "Molteni DDT", 2: "Fourtakas DDT", 3: "Fourtakas DDT (all fluid)"}[sc.ddt])
            if sc.gravity:
                detail.append("gravity")
            ops.append(Operator("fluid forces", ", ".join(detail)))
            if sc.has_bound:
                ops.append(Operator("boundary density", "DBC: continuity with the fluid, floored at rho0"))
            if sc.visc == 2:
                ops.append(Operator("SPS stress", "Smagorinsky sub-particle stress from the velocity gradient"))
        for e in case.effects:
            if e["name"] == "flexible_structure":
                fx = next(f for f in case.flexstrucs if f.mkbound + case.mkconfig["mkboundfirst"] == e["mk"])
                ops.append(Operator("structure", f"mk {e['mk']}: Total-Lagrangian SPH, {e['model'].replace('_', ' ')}, "
                                                 f"E = {fx.youngmod:g} Pa, nu = {fx.poissratio:g}, clamped to mk "
                                                 f"{e['clamp_mk']}" + (f", hourglass control {fx.hgfactor:g}"
                                                                        if fx.hgfactor > 0 else "")
                                                 + "; " + describe_layout(case, fx)))
        if "motion" in eff:
            ops.append(Operator("motion", f"prescribed motion of mkbound {eff['motion']['mkbound']}; "
                                          "boundary rows re-sorted every interaction"))
        if "fsi_coupling" in eff:
            sub = p["FlexStrucSubsteps"]
            ops.append(Operator("fsi coupling", "structure particles are DBC particles for the fluid; fluid "
                                                "pressure and viscous forces on the structure; " + (
                                                    "one time step for both" if sub == 1 else
                                                    "structure sub-steps inside the fluid step (fluid forces held"
                                                    + (", automatic count)" if sub == 0 else f", at most {sub})"))))
        sc.has_structure = any(e["name"] == "flexible_structure" for e in case.effects)
        crit = "force, CFL and viscous criteria" if has_fluid else "force and the structure's sound speed"
        if sc.has_structure and has_fluid:
            crit += ", structure sound speed"
        ops.append(Operator("time step", {1: "Verlet", 2: "Symplectic"}[sc.step_algorithm]
                            + f", variable dt ({crit})" + ("; whole step loop compiled" if not has_fluid else "")))
        if "gauges" in eff:
            ops.append(Operator("gauges", f"{eff['gauges']['count']} run-time gauge(s)"))
        sc.operators = ops
        return sc

    def plan(self) -> str:
        return "\n".join(f"  {o.name:<18} {o.detail}" for o in self.operators)
