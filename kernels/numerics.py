"""The constants one run hands to every kernel, as a ``@wp.struct``."""
import warp as wp


@wp.struct
class FluidParams:
    """Numerical constants of one run (SI units), filled by ``wsph.params.Numerics``.

    h            smoothing length, (4/3) dx                          [m]
    r_cut        kernel radius R = 3 h                               [m]
    r_cut2       R^2                                                 [m^2]
    r_search     neighbour query radius R + skin (the cells' design radius) [m]
    inv_h2       1 / h^2                                             [1/m^2]
    w_norm       Gaussian normalisation 1/(pi h^2 (1 - 10 e^-9))     [1/m^2]
    w_shift      e^-9, the shift that makes W(R) = 0                 [-]
    w_tail1..3   higher coefficients of the subtracted tail polynomial (0 by default) [-]
    rho0         reference density                                   [kg/m^3]
    c0           numerical sound speed                               [m/s]
    gravity      body force per unit mass (0, -g)                    [m/s^2]
    alpha        artificial-viscosity coefficient                    [-]
    eps_x        XSPH position-correction coefficient                [-]
    delta        density-diffusion coefficient                       [-]
    drho_a       beta = 1 below this dynamic density jump            [kg/m^3]
    drho_m       beta = 0 above this dynamic density jump            [kg/m^3]
    eta2         regularisation of |r_ij|^2 in denominators, 0.01 h^2 [m^2]
    renorm_min_det  L-matrix guard: det(M) below this -> L = I       [-]
    contact_range   d_c of the wall contact (``bodies.wall_contact``), 0: off [m]
    """

    h: float
    r_cut: float
    r_cut2: float
    r_search: float
    inv_h2: float
    w_norm: float
    w_shift: float
    w_tail1: float
    w_tail2: float
    w_tail3: float
    rho0: float
    c0: float
    gravity: wp.vec2
    alpha: float
    eps_x: float
    delta: float
    drho_a: float
    drho_m: float
    eta2: float
    renorm_min_det: float
    contact_range: float


@wp.struct
class StepControl:
    """Time-step coefficients (dimensionless) and the quantities they act on.

    cfl_acoustic  C_a in dt <= C_a h / (c0 + |u|max)
    cfl_viscous   C_v in dt <= C_v h^2 / nu_art, nu_art = alpha h c0 / 8
    cfl_force     C_f in dt <= C_f sqrt(h / |a|max)
    skin          neighbour-grid skin: dt <= skin / ((1 + 2 eps_x) |u|max) [m]
    nu_art        artificial kinematic viscosity alpha h c0 / 8     [m^2/s]
    dt_max        upper bound on dt                                   [s]
    """

    cfl_acoustic: float
    cfl_viscous: float
    cfl_force: float
    skin: float
    nu_art: float
    dt_max: float
