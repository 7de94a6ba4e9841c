"""Sub-particle-scale (SPS) stress: the Smagorinsky eddy-viscosity closure of the filtered
momentum equation (Dalrymple & Rogers, Coastal Eng. 53, 2006, eqs. 10-12; Smagorinsky 1963).

With the strain rate ``S = (grad u + grad u^T) / 2`` and its norm ``|S| = sqrt(2 S:S)``, the
closure models the sub-particle stress per unit density as

    tau / rho = 2 nu_t S  -  (2/3) nu_t tr(S) I  -  (2/3) C_I Delta^2 |S|^2 I,
    nu_t = (C_s Delta)^2 |S|,

with ``Delta`` the particle spacing, ``C_s = 0.12`` and ``C_I = 0.0066``. The momentum equation
uses ``tau / rho^2`` (the symmetric SPH form sums ``tau_a / rho_a^2 + tau_b / rho_b^2``).
"""
import math

from .consts import F2


def sps_tau(dudx, shear_xy, shear_xz, dvdy, shear_yz, dwdz, cs_delta2, ci_term, inv_rho, two_thirds):
    """SPS stress over rho^2 of one particle from its velocity gradient.

    Parameters
    ----------
    dudx, dvdy, dwdz : the normal strain rates (diagonal of grad u) [1/s]
    shear_xy, shear_xz, shear_yz : the engineering shear rates, e.g. ``du/dy + dv/dx`` (twice
        the off-diagonal strain rate) [1/s]
    cs_delta2 : ``(C_s dp)^2`` [m^2]
    ci_term : ``(2/3) C_I dp^2`` [m^2], the isotropic term's coefficient
    inv_rho : ``1 / rho`` of the particle
    two_thirds : 2/3 in the working precision

    Returns
    -------
    (xx, xy, xz, yy, yz, zz) of ``tau / rho^2`` [m^2/s^2 per kg/m^3].
    """
    # |S|^2 = 2 S:S; the off-diagonal S_ij = shear / 2 appears twice in S:S
    normal2 = dudx * dudx + dvdy * dvdy + dwdz * dwdz
    rate2 = F2 * normal2 + (shear_xy * shear_xy + shear_xz * shear_xz + shear_yz * shear_yz)
    nu_t = cs_delta2 * math.sqrt(rate2)
    # the isotropic part: the trace term of the deviator and the modelled SPS kinetic energy
    iso = -(two_thirds * nu_t * (dudx + dvdy + dwdz) + ci_term * rate2)
    s = nu_t * inv_rho          # 2 nu_t S_ij / rho for i != j is nu_t * shear / rho
    return (inv_rho * iso + F2 * s * dudx, s * shear_xy, s * shear_xz,
            inv_rho * iso + F2 * s * dvdy, s * shear_yz, inv_rho * iso + F2 * s * dwdz)
