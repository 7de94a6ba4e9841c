"""The physics functions compiled for the CPU backend."""
from .._numba import device
from . import density_diffusion, eos, fluid, kernels, sps, tlsph, viscosity

wendland_shape = device(kernels.wendland_shape)
wendland_fac = device(kernels.wendland_fac)
wendland_w = device(kernels.wendland_w)
cubic_shape = device(kernels.cubic_shape)
cubic_fac = device(kernels.cubic_fac)
cubic_w = device(kernels.cubic_w)
tait_pressure = device(eos.tait_pressure)
visc_artificial_unit = device(viscosity.artificial_unit)
visc_artificial = device(viscosity.artificial)
visc_laminar = device(viscosity.laminar)
ddt_molteni = device(density_diffusion.molteni)
ddt_fourtakas_psi = device(density_diffusion.fourtakas_psi)
ddt_fourtakas = device(density_diffusion.fourtakas)
sps_tau = device(sps.sps_tau)
svk_pk2 = device(tlsph.svk_pk2)
pk1 = device(tlsph.pk1)
strain_energy_density = device(tlsph.strain_energy_density)
hourglass_factor = device(tlsph.hourglass_factor)
von_mises = device(tlsph.von_mises)
fluid_vel_dot_r = device(fluid.vel_dot_r)
fluid_tensile = device(fluid.tensile)
fluid_reciprocals = device(fluid.reciprocals)
fluid_visc_dt_quantum = device(fluid.visc_dt_quantum)
fluid_force_unit = device(fluid.force_unit)
fluid_velgrad_unit = device(fluid.velgrad_unit)
fluid_ddt_unit = device(fluid.ddt_unit)
fluid_reaction_unit = device(fluid.reaction_unit)
from . import shifting  # noqa: E402

shift_concentration_terms = device(shifting.concentration_terms)
