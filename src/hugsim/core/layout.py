"""The declared layout of the flat arrays that the compiled kernels work on.

The kernels take plain float64 arrays, never Python objects; this module is the single
place that says which slot holds what. Slots are declared by name and size, in order, and
counted by :class:`_Slots`, never by hand. The term tables (states, inputs, damping terms,
added-mass derivatives, angle-of-attack coefficients) are data here, and the rest of
hugsim derives from them: ``hugsim.model`` the names, units and packing,
``hugsim.params`` the vehicle-file keys, the writer, the validation and the ensemble
parameter paths. Numba treats these module-level integers as compile-time constants.
"""


class _Slots:
    """Hands out consecutive slot indices: ``take(n)`` is the first of the next n slots."""

    def __init__(self):
        self.size = 0

    def take(self, n: int = 1) -> int:
        start = self.size
        self.size += n
        return start


# --- 6-DOF state: eta = [x, y, z, phi, theta, psi] (NED), nu = [u, v, w, p, q, r] (body) ---
STATE_NAMES_6DOF = ("x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
X_X, X_Y, X_Z, X_PHI, X_THETA, X_PSI = (STATE_NAMES_6DOF.index(n)
                                        for n in ("x", "y", "z", "phi", "theta", "psi"))
X_U, X_V, X_W, X_P, X_Q, X_R = (STATE_NAMES_6DOF.index(n) for n in ("u", "v", "w", "p", "q", "r"))
N_STATES_6DOF = len(STATE_NAMES_6DOF)

# Longitudinal model: the vertical-plane restriction (x, z, theta, u, w, q).
# LONG_TO_6DOF[i] is the 6-DOF slot of longitudinal state i.
LONG_TO_6DOF = (X_X, X_Z, X_THETA, X_U, X_W, X_Q)
XL_X, XL_Z, XL_THETA, XL_U, XL_W, XL_Q = range(len(LONG_TO_6DOF))
N_STATES_LONG = len(LONG_TO_6DOF)
# Degrees of freedom (0..5 = surge, sway, heave, roll, pitch, yaw) kept by the restriction.
LONG_DOFS = tuple(i - X_U for i in LONG_TO_6DOF[3:])

# --- inputs (SI units, radians): (name, SI unit, long name, has actuator dynamics,
# out of the vertical plane) ---
INPUTS = (
    ("buoyancy_change", "N", "buoyancy change Delta_B (positive = more buoyant)", True, False),
    ("mass_shift", "m", "moving-mass shift Delta_l_mx (positive = forward)", True, False),
    ("elevator", "rad", "elevator deflection delta_e", True, False),
    ("rudder", "rad", "rudder deflection delta_r", True, True),
    ("thrust", "1", "main-thruster fraction %T", True, False),
    ("stern_thrust", "N", "stern thruster force (+y)", False, True),
    ("bow_thrust", "N", "bow thruster force (+y)", False, True),
    ("mass_roll", "rad", "moving-mass roll angle gamma about body x (positive = to port)",
     True, True),
)
INPUT_NAMES = tuple(i[0] for i in INPUTS)
U_BUOYANCY = INPUT_NAMES.index("buoyancy_change")  # Delta_B [N], positive = more buoyant
U_MASS_SHIFT = INPUT_NAMES.index("mass_shift")  # Delta_l_mx [m], positive = forward (eq. 14)
U_ELEVATOR = INPUT_NAMES.index("elevator")  # delta_e [rad]
U_RUDDER = INPUT_NAMES.index("rudder")  # delta_r [rad]
U_THRUST = INPUT_NAMES.index("thrust")  # main-thruster fraction %T [-], 0..1 (eq. 12)
U_STERN = INPUT_NAMES.index("stern_thrust")  # stern tunnel-thruster force [N], +y
U_BOW = INPUT_NAMES.index("bow_thrust")  # bow tunnel-thruster force [N], +y
U_MASS_ROLL = INPUT_NAMES.index("mass_roll")  # moving-mass rotation gamma about x [rad]
N_INPUTS = len(INPUTS)
# the inputs with actuator dynamics, in the order of their states after the body's
ACTUATED_INPUTS = tuple(k for k, i in enumerate(INPUTS) if i[3])
N_ACTUATORS = len(ACTUATED_INPUTS)

# --- damping and lift terms (paper eq. 10, Table 4; core.damping): (name, dissipative: a
# physical vehicle has a coefficient <= 0) ---
DAMPING = (
    # linear damping (Fossen's D_L)
    ("X_u", True), ("Y_v", True), ("Z_w", True), ("K_p", True), ("M_q", True), ("N_r", True),
    # quadratic (cross-flow) drag, force = coefficient * a|a|
    ("X_uu", True), ("Y_vv", True), ("Z_ww", True), ("K_pp", True), ("M_ww", False),
    ("M_qq", True), ("Z_qq", False), ("Y_rr", False), ("N_vv", False), ("N_rr", True),
    # lift (|u| v, |u| w) and |u|-scaled rotational terms (|u| p, |u| q, |u| r)
    ("Y_uv", True), ("Z_uw", True), ("M_uw", False), ("N_uv", False), ("Z_uq", False),
    ("M_uq", True), ("Y_ur", False), ("N_ur", True), ("K_up", True),
)
DAMPING_TERMS = tuple(name for name, _ in DAMPING)
DISSIPATIVE_TERMS = tuple(name for name, dissipative in DAMPING if dissipative)
N_DAMPING = len(DAMPING)
# Added-mass derivatives X_udot .. N_rdot, row-major as M_A's entries.
DOF_LETTERS = ("X", "Y", "Z", "K", "M", "N")
VELOCITY_LETTERS = ("u", "v", "w", "p", "q", "r")
ADDED_MASS_NAMES = tuple(f"{f}_{v}dot" for f in DOF_LETTERS for v in VELOCITY_LETTERS)
# Angle-of-attack hydrodynamics in the flow frame (Leonard and Graver 2001; Graver 2005;
# Zhang et al. 2013; core.lift_drag): D = (K_D0 + K_D a^2) V^2, SF = K_beta b V^2,
# L = (K_L0 + K_L a) V^2, roll (K_MR b + K_p p) V^2, pitch (K_M0 + K_M a + K_q q) V^2,
# yaw (K_MY b + K_r r) V^2.
LIFT_DRAG_TERMS = ("K_D0", "K_D", "K_L0", "K_L", "K_M0", "K_M", "K_beta", "K_MR", "K_MY",
                   "K_p", "K_q", "K_r")

# --- parameter vector ---
_p = _Slots()
P_MASS = _p.take()  # rigid-body mass m [kg]
P_RHO = _p.take()  # water density [kg/m^3]
P_G = _p.take()  # gravitational acceleration [m/s^2]
P_VOLUME = _p.take()  # displaced volume at neutral setting [m^3]
P_XG0, P_YG0, P_ZG0 = _p.take(), _p.take(), _p.take()  # CG at zero moving-mass shift [m]
P_CG_SHIFT_GAIN = _p.take()  # d x_G / d Delta_l_mx [-] (eq. 14)
P_XB, P_YB, P_ZB = _p.take(), _p.take(), _p.take()  # centre of buoyancy [m]
# inertia about CO [kg m^2]
P_IXX, P_IYY, P_IZZ, P_IXY, P_IXZ, P_IYZ = (_p.take() for _ in range(6))
P_ADDED_MASS = _p.take(len(ADDED_MASS_NAMES))  # M_A row-major (Fossen: M_A = -[X_udot ...])
P_DAMPING = _p.take(N_DAMPING)  # damping coefficients, in the order of DAMPING_TERMS
(D_X_U, D_Y_V, D_Z_W, D_K_P, D_M_Q, D_N_R,
 D_X_UU, D_Y_VV, D_Z_WW, D_K_PP, D_M_WW, D_M_QQ, D_Z_QQ, D_Y_RR, D_N_VV, D_N_RR,
 D_Y_UV, D_Z_UW, D_M_UW, D_N_UV, D_Z_UQ, D_M_UQ, D_Y_UR, D_N_UR, D_K_UP) = (
    P_DAMPING + DAMPING_TERMS.index(name) for name in (
        "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r", "X_uu", "Y_vv", "Z_ww", "K_pp", "M_ww", "M_qq",
        "Z_qq", "Y_rr", "N_vv", "N_rr", "Y_uv", "Z_uw", "M_uw", "N_uv", "Z_uq", "M_uq", "Y_ur",
        "N_ur", "K_up"))
P_MAX_THRUST = _p.take()  # main thruster [N] (eq. 12: X = %T * max_thrust)
P_XT, P_YT, P_ZT = _p.take(), _p.take(), _p.take()  # main-thruster position [m]
P_ZDE = _p.take()  # elevator heave force per V^2 per rad [N s^2/(m^2 rad)] (eq. 12)
P_MDE = _p.take()  # elevator pitch moment per V^2 per rad [N s^2/(m rad)] (eq. 12)
P_YDR = _p.take()  # rudder sway force per V^2 per rad (eq. 12)
P_NDR = _p.take()  # rudder yaw moment per V^2 per rad (eq. 12)
P_ZR = _p.take()  # rudder centre of pressure z [m] (roll arm, eq. 12)
P_X_STERN, P_Z_STERN = _p.take(), _p.take()  # stern thruster position [m]
P_X_BOW, P_Z_BOW = _p.take(), _p.take()  # bow thruster position [m]
P_CORIOLIS_SIGN = _p.take()  # +1 Fossen, -1 the sign structure printed in eq. 13
P_RESTORING_SIGN = _p.take()  # +1 Fossen (-g(eta) on the right), -1 as printed in eq. 13
P_AOA = _p.take()  # 1: the angle-of-attack hydrodynamics are on, 0: off
P_LIFT_DRAG = _p.take(len(LIFT_DRAG_TERMS))  # K_D0 .. K_MY, in the order of LIFT_DRAG_TERMS
P_KD0, P_KD, P_KL0, P_KL, P_KM0, P_KM, P_KBETA, P_KMR, P_KMY, P_KP_V2, P_KQ_V2, P_KR_V2 = (
    P_LIFT_DRAG + LIFT_DRAG_TERMS.index(name) for name in LIFT_DRAG_TERMS)
# Free surface: the hull height over which the displaced volume goes from full (z >= h/2)
# to none (z <= -h/2) as the vehicle breaks the surface; 0 = deep water everywhere.
P_SURFACE_HEIGHT = _p.take()
# Actuator dynamics (``core.actuator_dynamics``): 1 when the state vector carries the
# actuators' positions after the body states, 0 when the inputs act instantaneously.
P_ACTUATORS = _p.take()
# Per actuator (order ACTUATED_INPUTS): position limits, lag time constant [s], rate limit.
P_ACT_LO = _p.take(N_ACTUATORS)
P_ACT_HI = _p.take(N_ACTUATORS)
P_ACT_TAU = _p.take(N_ACTUATORS)
P_ACT_RATE = _p.take(N_ACTUATORS)
# Pumping out at depth is power-limited: d(Delta_B)/dt <= rho g eta P_PUMP_POWER / dp with
# P_PUMP_POWER the pump's electrical power [W], rho the in-situ density, the efficiency eta
# (P_PUMP_ETA_*) and dp = p_s + p_atm - p_int, the pressure across the hull (P_P_INTERNAL).
P_PUMP_POWER = _p.take()
P_P_ATM = _p.take()
# with actuator dynamics the tunnel thrusters stay instantaneous but saturate too: |F| <= max
P_STERN_MAX, P_BOW_MAX = _p.take(), _p.take()
# Constant, irrotational ocean current in NED [m/s]; with it nu is the velocity through
# the water and only the position rates see the current (core.rhs).
P_CURRENT_N, P_CURRENT_E, P_CURRENT_D = _p.take(), _p.take(), _p.take()
# Hull compressibility and thermal expansion (Merckelbach et al. 2019, gliderflight): the
# displaced volume is V0 (1 - epsilon p + alpha_T (T - T0)) at sea pressure p and in-situ
# temperature T (core.environment); epsilon = alpha_T = 0 is a rigid hull.
P_HULL_COMPRESSIBILITY = _p.take()  # epsilon [1/Pa]
P_HULL_EXPANSION = _p.take()  # alpha_T [1/K]
P_HULL_T0 = _p.take()  # T0 [deg C], where the volume is V0 at the surface
# The buoyancy engine's bladder sits this far forward of the CB along body x [m]: its
# Delta_B is applied there (a Slocum's pump is in the nose, so pumping pitches it).
P_ENGINE_ARM = _p.take()
# The roll moving mass (core.actuators.moving_mass_offsets): mass m_p at radius R from
# the body x-axis, x_p0 at zero shift, its own inertia about its CG in y and z (the
# rotation axis is x); R = 0 and zero inertia: no roll mass.
P_MM_MASS, P_MM_RADIUS, P_MM_X0 = _p.take(), _p.take(), _p.take()
P_MM_JYY, P_MM_JZZ = _p.take(), _p.take()
# The absolute pressure inside the hull [Pa], which the pump pushes its oil from.
P_P_INTERNAL = _p.take()
# The pump's efficiency against the sea pressure: P_PUMP_ETA_ROWS rows (1 for a constant)
# of sea pressure [Pa] and efficiency, interpolated linearly, the end values held outside.
PUMP_ETA_MAX_ROWS = 8
P_PUMP_ETA_ROWS = _p.take()
P_PUMP_ETA_PRESSURE = _p.take(PUMP_ETA_MAX_ROWS)
P_PUMP_ETA = _p.take(PUMP_ETA_MAX_ROWS)
N_PARAMS = _p.size

# --- scratch buffer of the right-hand side (allocated once per run, reused) ---
# M depends only on the moving mass (its shift and roll angle), so M and its inverses are
# kept with the moving-mass setting they belong to and rebuilt only when it changes (a
# piecewise-constant setting: once per segment).
_w = _Slots()
WORK_MASS = _w.take(36)  # 6x6 mass matrix M_RB + M_A, row-major
WORK_TAU = _w.take(6)  # 6 generalized forces
WORK_STATE = _w.take(N_STATES_6DOF)  # the 6-DOF state, for embedding the longitudinal one
WORK_SUB = _w.take(9)  # 3x3 longitudinal block of the mass matrix (scratch of the inversion)
WORK_SUB_RHS = _w.take(3)  # 3 scratch values
WORK_INV = _w.take(36)  # M^-1, 6x6 row-major
WORK_SUB_INV = _w.take(9)  # inverse of the 3x3 longitudinal block
WORK_SCRATCH = _w.take(72)  # the augmented matrix of a Gauss-Jordan inversion (6 x 12)
# cache keys: the (shift, roll angle) that WORK_MASS / WORK_INV / WORK_SUB_INV were built
# for, each valid only while its flag is 1 (a zeroed buffer has every cache invalid)
WORK_KEY_MASS, WORK_KEY_INV, WORK_KEY_SUB_INV = _w.take(2), _w.take(2), _w.take(2)
WORK_OK_MASS, WORK_OK_INV, WORK_OK_SUB_INV = _w.take(), _w.take(), _w.take()
WORK_ACT_INPUTS = _w.take(N_INPUTS)  # the inputs the body feels (actuator positions)
WORK_CURRENT = _w.take(3)  # the current (north, east, down) at the vehicle [m/s]
WORK_INERTIA = _w.take(6)  # Ixx .. Iyz about CO with the roll mass where it is
# the table cells of the last look-up of the sea (level, current time, current depth): a hint
WORK_CELLS = _w.take(3)
N_WORK = _w.size
