"""Index layout of the flat arrays that the compiled kernels work on.

The kernels take plain float64 arrays, never Python objects; this module is the single
place that says which slot holds what. ``hugsim.model`` packs a
:class:`~hugsim.params.Vehicle` into the parameter vector using these indices.
Numba treats these module-level integers as compile-time constants.
"""

# --- 6-DOF state: eta = [x, y, z, phi, theta, psi] (NED), nu = [u, v, w, p, q, r] (body) ---
X_X, X_Y, X_Z, X_PHI, X_THETA, X_PSI = 0, 1, 2, 3, 4, 5
X_U, X_V, X_W, X_P, X_Q, X_R = 6, 7, 8, 9, 10, 11
N_STATES_6DOF = 12

# Longitudinal model: the vertical-plane restriction (x, z, theta, u, w, q).
# LONG_TO_6DOF[i] is the 6-DOF slot of longitudinal state i.
LONG_TO_6DOF = (X_X, X_Z, X_THETA, X_U, X_W, X_Q)
N_STATES_LONG = 6
# Degrees of freedom (0..5 = surge, sway, heave, roll, pitch, yaw) kept by the restriction.
LONG_DOFS = (0, 2, 4)

# --- inputs (SI units, radians) ---
U_BUOYANCY = 0  # buoyancy change Delta_B [N], positive = more buoyant
U_MASS_SHIFT = 1  # moving-mass shift Delta_l_mx [m], positive = forward (eq. 14)
U_ELEVATOR = 2  # elevator deflection delta_e [rad]
U_RUDDER = 3  # rudder deflection delta_r [rad]
U_THRUST = 4  # main-thruster fraction %T [-], 0..1 (eq. 12)
U_STERN = 5  # stern tunnel-thruster force [N], +y
U_BOW = 6  # bow tunnel-thruster force [N], +y
N_INPUTS = 7

# --- parameter vector ---
P_MASS = 0  # rigid-body mass m [kg]
P_RHO = 1  # water density [kg/m^3]
P_G = 2  # gravitational acceleration [m/s^2]
P_VOLUME = 3  # displaced volume at neutral setting [m^3]
P_XG0, P_YG0, P_ZG0 = 4, 5, 6  # CG at zero moving-mass shift [m]
P_CG_SHIFT_GAIN = 7  # d x_G / d Delta_l_mx [-] (eq. 14)
P_XB, P_YB, P_ZB = 8, 9, 10  # centre of buoyancy [m]
P_IXX, P_IYY, P_IZZ, P_IXY, P_IXZ, P_IYZ = 11, 12, 13, 14, 15, 16  # about CO [kg m^2]
P_ADDED_MASS = 17  # 36 entries, M_A row-major (Fossen: M_A = -[X_udot ...])
P_DAMPING = P_ADDED_MASS + 36  # damping coefficients, in the order of
# hugsim.params.vehicle.DAMPING_TERMS (checked by tests/core/test_layout.py)
N_DAMPING = 25
_D = P_DAMPING
(D_X_U, D_Y_V, D_Z_W, D_K_P, D_M_Q, D_N_R,
 D_X_UU, D_Y_VV, D_Z_WW, D_K_PP, D_M_WW, D_M_QQ, D_Z_QQ, D_Y_RR, D_N_VV, D_N_RR,
 D_Y_UV, D_Z_UW, D_M_UW, D_N_UV, D_Z_UQ, D_M_UQ, D_Y_UR, D_N_UR, D_K_UP) = range(_D, _D + N_DAMPING)
_A = P_DAMPING + N_DAMPING
P_MAX_THRUST = _A  # main thruster [N] (eq. 12: X = %T * max_thrust)
P_XT, P_YT, P_ZT = _A + 1, _A + 2, _A + 3  # main-thruster position [m]
P_ZDE = _A + 4  # elevator heave force per V^2 per rad [N s^2/(m^2 rad)] (eq. 12)
P_MDE = _A + 5  # elevator pitch moment per V^2 per rad [N s^2/(m rad)] (eq. 12)
P_YDR = _A + 6  # rudder sway force per V^2 per rad (eq. 12)
P_NDR = _A + 7  # rudder yaw moment per V^2 per rad (eq. 12)
P_ZR = _A + 8  # rudder centre of pressure z [m] (roll arm, eq. 12)
P_X_STERN, P_Z_STERN = _A + 9, _A + 10  # stern thruster position [m]
P_X_BOW, P_Z_BOW = _A + 11, _A + 12  # bow thruster position [m]
P_CORIOLIS_SIGN = _A + 13  # +1 Fossen, -1 the sign structure printed in eq. 13
P_RESTORING_SIGN = _A + 14  # +1 Fossen (-g(eta) on the right), -1 as printed in eq. 13
# Angle-of-attack hydrodynamics (Leonard and Graver 2001; Graver 2005): weight 0 or 1, and
# D = (K_D0 + K_D a^2) V^2, L = (K_L0 + K_L a) V^2, M = (K_M0 + K_M a) V^2,
# side force K_beta b V^2, roll K_MR b V^2, yaw K_MY b V^2.
P_AOA = _A + 15
P_KD0, P_KD, P_KL0, P_KL, P_KM0, P_KM = _A + 16, _A + 17, _A + 18, _A + 19, _A + 20, _A + 21
P_KBETA, P_KMR, P_KMY = _A + 22, _A + 23, _A + 24
# Free surface: the hull height over which the displaced volume goes from full (z >= h/2)
# to none (z <= -h/2) as the vehicle breaks the surface; 0 = deep water everywhere.
P_SURFACE_HEIGHT = _A + 25
# Actuator dynamics (``core.actuator_dynamics``): 1 when the state vector carries the
# actuators' positions after the body states, 0 when the inputs act instantaneously.
P_ACTUATORS = _A + 26
# Per actuator (order ACTUATED_INPUTS): position limits, lag time constant [s], rate limit.
_B = _A + 27
N_ACTUATORS = 5
ACTUATED_INPUTS = (U_BUOYANCY, U_MASS_SHIFT, U_ELEVATOR, U_RUDDER, U_THRUST)
P_ACT_LO = _B
P_ACT_HI = _B + N_ACTUATORS
P_ACT_TAU = _B + 2 * N_ACTUATORS
P_ACT_RATE = _B + 3 * N_ACTUATORS
# Pumping out at depth is power-limited: d(Delta_B)/dt <= P_PUMP_POWER_RATE / p_abs with
# P_PUMP_POWER_RATE = rho g eta_pump P_pump [N Pa / s] and p_abs = rho g max(z, 0) + p_atm.
P_PUMP_POWER_RATE = _B + 4 * N_ACTUATORS
P_P_ATM = _B + 4 * N_ACTUATORS + 1
# with actuator dynamics the tunnel thrusters stay instantaneous but saturate too: |F| <= max
P_STERN_MAX, P_BOW_MAX = _B + 4 * N_ACTUATORS + 2, _B + 4 * N_ACTUATORS + 3
# Constant, irrotational ocean current in NED [m/s]; with it nu is the velocity through
# the water and only the position rates see the current (core.rhs).
P_CURRENT_N, P_CURRENT_E, P_CURRENT_D = (_B + 4 * N_ACTUATORS + 4, _B + 4 * N_ACTUATORS + 5,
                                         _B + 4 * N_ACTUATORS + 6)
N_PARAMS = _B + 4 * N_ACTUATORS + 7

# Scratch buffer of the right-hand side (allocated once per run, reused). M depends only on
# the moving-mass shift, so M and its inverses are kept with the shift they belong to and
# rebuilt only when the shift changes (a piecewise-constant shift: once per segment).
WORK_MASS = 0  # 6x6 mass matrix M_RB + M_A, row-major
WORK_TAU = 36  # 6 generalized forces
WORK_STATE = 42  # 12-slot 6-DOF state, for embedding the longitudinal state
WORK_SUB = 54  # 3x3 longitudinal block of the mass matrix (scratch of the inversion)
WORK_SUB_RHS = 63  # 3 scratch values
WORK_INV = 66  # M^-1, 6x6 row-major
WORK_SUB_INV = 102  # inverse of the 3x3 longitudinal block
WORK_SCRATCH = 111  # 72 slots: the augmented matrix of a Gauss-Jordan inversion
# cache keys: the shift that WORK_MASS / WORK_INV / WORK_SUB_INV were built for, each
# valid only while its flag is 1 (a zeroed buffer has every cache invalid)
WORK_KEY_MASS, WORK_KEY_INV, WORK_KEY_SUB_INV = 183, 184, 185
WORK_OK_MASS, WORK_OK_INV, WORK_OK_SUB_INV = 186, 187, 188
WORK_ACT_INPUTS = 189  # 7 slots: the inputs the body feels (actuator positions)
N_WORK = 196
