"""The pair terms of the paper's model as ``@wp.func`` formulas.

Notation of the paper (Aristodemo, Meringolo, Veltri, eq. 1-9): i is the fluid
particle being updated, j a neighbour within R, r_ji = r_j - r_i,
u_ji = u_j - u_i, V_j = m_j / rho_j, and grad_i W_ij = F_ij r_ji with
F_ij = 2 w_norm / h^2 exp(-|r_ji|^2 / h^2) > 0 for the Gaussian kernel
(``smoothing.grad_w_factor``), so that r_ji . grad_i W_ij / |r_ji|^2 = F_ij exactly.
"""
import warp as wp

from .numerics import FluidParams


@wp.func
def state_equation(rho: float, prm: FluidParams) -> float:
    """Linear state equation p = c0^2 (rho - rho0) (paper eq. 1, third line) [Pa]."""
    return prm.c0 * prm.c0 * (rho - prm.rho0)


@wp.func
def density_of_pressure(p: float, prm: FluidParams) -> float:
    """The state equation solved for the density: rho = rho0 + p / c0^2 [kg/m^3]."""
    return prm.rho0 + p / (prm.c0 * prm.c0)


@wp.func
def pressure_force(p_i: float, p_j: float, grad_w: wp.vec2, v_j: float) -> wp.vec2:
    """-(p_i + p_j) grad_i W_ij V_j: the pressure part of rho_i du_i/dt (eq. 1) [Pa/m]."""
    return -(p_i + p_j) * v_j * grad_w


@wp.func
def viscous_pi(u_ji: wp.vec2, r_ji: wp.vec2, r2: float, prm: FluidParams) -> float:
    """pi_ij = (u_j - u_i) . r_ji / (|r_ji|^2 + eta^2) (eq. 1), eta^2 = 0.01 h^2 [1/s].

    eta^2 only guards coincident particles (Monaghan 1992); grad W ~ r_ji keeps
    pi_ij grad W bounded otherwise.
    """
    return wp.dot(u_ji, r_ji) / (r2 + prm.eta2)


@wp.func
def viscous_force(pi_ij: float, grad_w: wp.vec2, v_j: float, prm: FluidParams) -> wp.vec2:
    """alpha h c0 rho0 pi_ij grad_i W_ij V_j: artificial viscosity in rho_i du_i/dt (eq. 1)."""
    return (prm.alpha * prm.h * prm.c0 * prm.rho0 * pi_ij * v_j) * grad_w


@wp.func
def velocity_divergence_term(u_ji: wp.vec2, grad_w: wp.vec2, v_j: float) -> float:
    """(u_j - u_i) . grad_i W_ij V_j; continuity is drho_i/dt = -rho_i sum(...) + D_i (eq. 1)."""
    return wp.dot(u_ji, grad_w) * v_j


@wp.func
def xsph_term(u_ji: wp.vec2, w: float, v_j: float) -> wp.vec2:
    """(u_j - u_i) W_ij V_j; dr_i/dt = u_i + eps_X sum(...) (eq. 1, last line)."""
    return u_ji * (w * v_j)


@wp.func
def density_jump(rho_i: float, rho_j: float, z_i: float, z_j: float, prm: FluidParams) -> float:
    """Dynamic density jump |rho_i - rho_j + (rho0 |g| / c0^2)(z_i - z_j)| (paper eq. 9) [kg/m^3].

    The hydrostatic density difference between two depths is removed, so two
    particles at rest in a still tank have a zero jump.
    """
    g = wp.length(prm.gravity)
    return wp.abs(rho_i - rho_j + prm.rho0 * g / (prm.c0 * prm.c0) * (z_i - z_j))


@wp.func
def beta_hybrid(drho: float, prm: FluidParams) -> float:
    """beta(Drho_ij) of the automatic hybrid term (paper eq. 6 and Fig. 1) [-].

    1 (delta-SPH) for Drho <= Drho_A, 0 (Molteni-Colagrossi) for Drho >= Drho_M,
    linear in between.
    """
    if drho <= prm.drho_a:
        return 1.0
    if drho >= prm.drho_m:
        return 0.0
    return (prm.drho_m - drho) / (prm.drho_m - prm.drho_a)


@wp.func
def psi_molteni_colagrossi(rho_i: float, rho_j: float) -> float:
    """psi_ji = 2 (rho_j - rho_i) (Molteni & Colagrossi 2009; paper eq. 3)."""
    return 2.0 * (rho_j - rho_i)


@wp.func
def psi_delta_sph(rho_i: float, rho_j: float, g_i: wp.vec2, g_j: wp.vec2, r_ji: wp.vec2) -> float:
    """psi_ji = 2 (rho_j - rho_i) - (G_j + G_i) . r_ji (Antuono et al. 2010; paper eq. 4)."""
    return 2.0 * (rho_j - rho_i) - wp.dot(g_j + g_i, r_ji)


@wp.func
def psi_hybrid(rho_i: float, rho_j: float, g_i: wp.vec2, g_j: wp.vec2, r_ji: wp.vec2, beta: float) -> float:
    """psi_ji = 2 (rho_j - rho_i) - beta_ij (G_j + G_i) . r_ji (paper eq. 6)."""
    return 2.0 * (rho_j - rho_i) - beta * wp.dot(g_j + g_i, r_ji)


@wp.func
def diffusion_term(psi: float, f_ij: float, v_j: float) -> float:
    """psi_ji (r_ji . grad_i W_ij) / |r_ji|^2 V_j = psi_ji F_ij V_j; D_i = delta h c0 sum (eq. 2)."""
    return psi * f_ij * v_j


@wp.func
def renormalised_gradient(m: wp.mat22, raw: wp.vec2, prm: FluidParams) -> wp.vec2:
    """<grad rho>^L_i = L_i sum (rho_j - rho_i) grad_i W_ij V_j (paper eq. 5).

    m = sum grad_i W_ij (x) r_ji V_j (so that m g = sum (g . r_ji) grad_i W V_j and
    the result is exact for a linear field) and L_i = m^-1. Where det m falls
    below ``renorm_min_det`` (free surface splashes, few neighbours) L_i = I.
    """
    if wp.determinant(m) > prm.renorm_min_det:
        return wp.inverse(m) * raw
    return raw
