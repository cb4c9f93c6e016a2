"""Vehicle description: frozen dataclasses in SI units (angles in degrees only where named).

A :class:`Vehicle` is pure data. It is read from TOML by :func:`hugsim.params.load_vehicle`
and checked by :func:`hugsim.params.validate_vehicle`; ``hugsim.model`` packs it into the
flat arrays of the compiled core.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

DOF_LETTERS = ("X", "Y", "Z", "K", "M", "N")
VELOCITY_LETTERS = ("u", "v", "w", "p", "q", "r")
ADDED_MASS_NAMES = tuple(f"{f}_{v}dot" for f in DOF_LETTERS for v in VELOCITY_LETTERS)
DAMPING_TERMS = (
    # linear damping (Fossen's D_L)
    "X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r",
    # quadratic (cross-flow) drag, force = coefficient * a|a|
    "X_uu", "Y_vv", "Z_ww", "K_pp", "M_ww", "M_qq", "Z_qq", "Y_rr", "N_vv", "N_rr",
    # lift (|u| v, |u| w) and |u|-scaled rotational terms (|u| p, |u| q, |u| r)
    "Y_uv", "Z_uw", "M_uw", "N_uv", "Z_uq", "M_uq", "Y_ur", "N_ur", "K_up",
)
# Damping terms that must not feed energy into the motion they oppose (coefficient <= 0).
DISSIPATIVE_TERMS = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r", "X_uu", "Y_vv", "Z_ww", "K_pp",
                     "M_qq", "N_rr", "Y_uv", "Z_uw", "K_up", "M_uq", "N_ur")

CORIOLIS_CHOICES = ("fossen", "eq13-printed")
RESTORING_CHOICES = ("fossen", "eq13-printed")
CG_FORMULA_CHOICES = ("neutral-point", "eq14-printed")
BUOYANCY_MODEL_CHOICES = ("archimedes", "latifah-eq15")
HYDRODYNAMIC_MODEL_CHOICES = ("derivatives", "angle-of-attack")
LIFT_DRAG_TERMS = ("K_D0", "K_D", "K_L0", "K_L", "K_M0", "K_M", "K_beta", "K_MR", "K_MY")
# [damping] terms that the angle-of-attack model already contains (drag and lift).
TRANSLATIONAL_DAMPING_TERMS = ("X_u", "Y_v", "Z_w", "X_uu", "Y_vv", "Z_ww", "Y_uv", "Z_uw",
                               "M_uw", "N_uv", "M_ww", "N_vv")


def _plain(obj):
    if dataclasses.is_dataclass(obj):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {k: _plain(v) for k, v in obj.items()}
    if isinstance(obj, tuple):
        return [_plain(v) for v in obj]
    return obj


def _skew(a):
    """S(a) with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


@dataclass(frozen=True)
class Environment:
    """Water and gravity."""

    water_density_kgm3: float = 1025.0
    gravity_ms2: float = 9.81


@dataclass(frozen=True)
class Inertia:
    """Inertia tensor about the body origin CO [kg m^2], products as I_xy = int x y dm."""

    Ixx: float
    Iyy: float
    Izz: float
    Ixy: float = 0.0
    Ixz: float = 0.0
    Iyz: float = 0.0

    def matrix(self) -> np.ndarray:
        """I_o (Fossen 2011, eq. 3.32): off-diagonal entries are minus the products."""
        return np.array([
            [self.Ixx, -self.Ixy, -self.Ixz],
            [-self.Ixy, self.Iyy, -self.Iyz],
            [-self.Ixz, -self.Iyz, self.Izz],
        ])


@dataclass(frozen=True)
class RigidBody:
    """Mass, CG at zero moving-mass shift [m, body frame], inertia about CO."""

    mass_kg: float
    cg_m: tuple[float, float, float]
    inertia: Inertia


@dataclass(frozen=True)
class Hydrostatics:
    """Displaced volume at the neutral buoyancy-engine setting and the CB [m]."""

    displaced_volume_m3: float
    cb_m: tuple[float, float, float]


@dataclass(frozen=True)
class AddedMass:
    """Added-mass derivatives (eq. 11) by name, e.g. ``X_udot`` [kg, kg m, kg m^2].

    Unnamed derivatives are zero. Fossen's M_A is minus the derivative matrix.
    """

    derivatives: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "derivatives", MappingProxyType(dict(self.derivatives)))

    def matrix(self) -> np.ndarray:
        """M_A = -[X_udot X_vdot ...; ...; N_udot ... N_rdot] (6x6)."""
        d = np.zeros(36)
        for k, name in enumerate(ADDED_MASS_NAMES):
            d[k] = self.derivatives.get(name, 0.0)
        return -d.reshape(6, 6)


@dataclass(frozen=True)
class Damping:
    """Damping and lift coefficients by term name (see ``hugsim.core.damping``)."""

    coefficients: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "coefficients", MappingProxyType(dict(self.coefficients)))


@dataclass(frozen=True)
class LiftDrag:
    """Angle-of-attack hydrodynamics (Leonard and Graver 2001; Graver 2005).

    D = (K_D0 + K_D alpha^2) V^2, L = (K_L0 + K_L alpha) V^2, M = (K_M0 + K_M alpha) V^2
    [N, N m with V in m/s and angles in rad]; side force K_beta beta V^2, roll K_MR beta V^2,
    yaw K_MY beta V^2. Used when ``Vehicle.hydrodynamic_model == "angle-of-attack"``.
    """

    K_D0: float = 0.0
    K_D: float = 0.0
    K_L0: float = 0.0
    K_L: float = 0.0
    K_M0: float = 0.0
    K_M: float = 0.0
    K_beta: float = 0.0
    K_MR: float = 0.0
    K_MY: float = 0.0


@dataclass(frozen=True)
class Thruster:
    """Main thruster along +x: X = %T * max_thrust_N (eq. 12, paper note 14)."""

    max_thrust_N: float
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Fin:
    """Elevator or rudder, eq. 12: force = 0.5 rho L^2 C_F V_B^2 delta, moment with L^3 C_M.

    For the elevator the force is along z and the moment about y; for the rudder along y
    and about z, with a roll moment from the force acting at ``roll_arm_z_m``.
    """

    force_coefficient: float
    moment_coefficient: float
    min_deg: float
    max_deg: float
    roll_arm_z_m: float = 0.0


@dataclass(frozen=True)
class TunnelThruster:
    """Stern or bow thruster, force along +y at ``position_m``, |F| <= max_thrust_N."""

    max_thrust_N: float = 0.0
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MovingMass:
    """Internal moving mass for pitch (eq. 14, Table 2).

    ``cg_formula = "neutral-point"``: x_G = x_G0 + (m_mm / m) Delta_l, the shift measured
    from the CG of the rigid body (paper note 8). ``"eq14-printed"``: eq. 14 as printed,
    x_G = (m_mm (l_mx + Delta_l) + m_hx l_hx) / m_tot, with Table 2's numbers.
    """

    mass_kg: float
    stroke_min_m: float
    stroke_max_m: float
    cg_formula: str = "neutral-point"
    rest_x_m: float = 0.0
    hull_mass_kg: float = 0.0
    hull_cg_x_m: float = 0.0
    total_mass_kg: float = 0.0

    def cg_x(self, shift_m: float, rigid_body: RigidBody) -> float:
        """x_G [m] for a shift Delta_l_mx [m] (eq. 14)."""
        x0, gain = self.cg_x_affine(rigid_body)
        return x0 + gain * shift_m

    def cg_x_affine(self, rigid_body: RigidBody) -> tuple[float, float]:
        """(x_G at zero shift, d x_G / d shift) of eq. 14 in the chosen reading."""
        if self.cg_formula == "eq14-printed":
            m_tot = self.total_mass_kg
            return ((self.mass_kg * self.rest_x_m + self.hull_mass_kg * self.hull_cg_x_m) / m_tot,
                    self.mass_kg / m_tot)
        return rigid_body.cg_m[0], self.mass_kg / rigid_body.mass_kg


@dataclass(frozen=True)
class BuoyancyEngine:
    """Buoyancy engine (Tables 5, 6): bladder volume change about the neutral setting.

    ``model = "archimedes"``: Delta_B = rho g Delta_V. ``"latifah-eq15"``: the paper's
    eq. 15, Delta_B = sqrt(Delta_V g) / (c_D A), kept for comparison (paper note 13).
    """

    volume_min_L: float
    volume_max_L: float
    model: str = "archimedes"
    max_change_N: float | None = None
    drag_coefficient: float = 0.0
    area_m2: float = 0.0


@dataclass(frozen=True)
class Equations:
    """Sign structure of the equations of motion (paper notes 1 and 2)."""

    coriolis: str = "fossen"
    restoring: str = "fossen"


@dataclass(frozen=True)
class Energy:
    """Consumers and battery for energy accounting (``hugsim.energy``).

    The defaults are round figures for a 70 kg hybrid glider, not the paper's (it gives
    none): a 50 % efficient buoyancy pump, a 40 % efficient thruster (electrical power to
    thrust power T u), a 2 W hotel load, a 1 kWh battery.
    """

    pump_efficiency: float = 0.5
    propulsive_efficiency: float = 0.4
    thruster_standby_W: float = 0.5
    hotel_W: float = 2.0
    moving_mass_J_per_m: float = 50.0
    fin_J_per_rad: float = 1.0
    battery_Wh: float = 1000.0
    atmospheric_pressure_Pa: float = 101325.0


@dataclass(frozen=True)
class Actuators:
    """Actuator dynamics, used when a model is built with ``actuators=True``
    (:mod:`hugsim.core.actuator_dynamics`): a first-order lag with a rate limit each.

    The defaults are round figures for a 70 kg hybrid glider (the paper gives none): a
    pump that moves 10 mL/s at the surface from 10 W of electrical power (so it slows
    below ~40 m: eta P / p_abs), a moving mass travelling 5 mm/s, fins at 30 deg/s with a
    0.2 s lag, a thruster that spins up in 1 s.
    """

    pump_rate_L_per_s: float = 0.01
    pump_power_W: float = 10.0
    pump_time_constant_s: float = 1.0
    mass_shift_speed_m_per_s: float = 0.005
    mass_shift_time_constant_s: float = 0.5
    fin_rate_deg_per_s: float = 30.0
    fin_time_constant_s: float = 0.2
    thruster_time_constant_s: float = 1.0


@dataclass(frozen=True)
class Vehicle:
    """A complete hybrid-underwater-glider description in SI units."""

    name: str
    length_m: float
    diameter_m: float
    environment: Environment
    rigid_body: RigidBody
    hydrostatics: Hydrostatics
    added_mass: AddedMass
    damping: Damping
    thruster: Thruster
    elevator: Fin
    rudder: Fin
    moving_mass: MovingMass
    buoyancy_engine: BuoyancyEngine
    stern_thruster: TunnelThruster = TunnelThruster()
    bow_thruster: TunnelThruster = TunnelThruster()
    equations: Equations = Equations()
    hydrodynamic_model: str = "derivatives"
    lift_drag: LiftDrag = LiftDrag()
    energy: Energy = Energy()
    actuators: Actuators = Actuators()
    description: str = ""
    source: str = ""

    def to_dict(self) -> dict:
        """Nested plain dictionaries of every field (JSON-ready)."""
        return _plain(self)

    @property
    def weight_N(self) -> float:
        return self.rigid_body.mass_kg * self.environment.gravity_ms2

    @property
    def buoyancy_N(self) -> float:
        """Buoyancy at the neutral buoyancy-engine setting, rho g V."""
        env = self.environment
        return env.water_density_kgm3 * env.gravity_ms2 * self.hydrostatics.displaced_volume_m3

    def cg_m(self, shift_m: float = 0.0) -> np.ndarray:
        """CG [m] for a moving-mass shift (eq. 14)."""
        cg = np.array(self.rigid_body.cg_m, dtype=float)
        cg[0] = self.moving_mass.cg_x(shift_m, self.rigid_body)
        return cg

    def rigid_body_mass_matrix(self, shift_m: float = 0.0) -> np.ndarray:
        """M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]] (Fossen 2011, eq. 3.44)."""
        m = self.rigid_body.mass_kg
        s = _skew(self.cg_m(shift_m))
        return np.block([[m * np.eye(3), -m * s], [m * s, self.rigid_body.inertia.matrix()]])

    def mass_matrix(self, shift_m: float = 0.0) -> np.ndarray:
        """M = M_RB + M_A (eqs. 6, 11)."""
        return self.rigid_body_mass_matrix(shift_m) + self.added_mass.matrix()

    def buoyancy_change_N(self, volume_L: float) -> float:
        """Delta_B [N] for a bladder volume change [L] under the engine's model."""
        eng, env = self.buoyancy_engine, self.environment
        dv = volume_L * 1e-3
        if eng.model == "latifah-eq15":
            return float(np.sign(dv) * np.sqrt(abs(dv) * env.gravity_ms2)
                         / (eng.drag_coefficient * eng.area_m2))
        return env.water_density_kgm3 * env.gravity_ms2 * dv

    def buoyancy_change_limits_N(self) -> tuple[float, float]:
        """Admissible Delta_B range [N]: the volume limits, capped by ``max_change_N``."""
        eng = self.buoyancy_engine
        lo = self.buoyancy_change_N(eng.volume_min_L)
        hi = self.buoyancy_change_N(eng.volume_max_L)
        if eng.max_change_N is not None:
            lo, hi = max(lo, -eng.max_change_N), min(hi, eng.max_change_N)
        return lo, hi
