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

# the term tables are the kernels' (declared once, in hugsim.core.layout)
from ..core.layout import (  # noqa: F401  (re-exported: the file keys of these sections)
    ADDED_MASS_NAMES,
    DAMPING_TERMS,
    DISSIPATIVE_TERMS,
    DOF_LETTERS,
    LIFT_DRAG_TERMS,
    VELOCITY_LETTERS,
)
from .declare import param, section

# the fields each input's limits come from (Vehicle.input_limits), for messages
INPUT_LIMIT_FIELDS = {
    "buoyancy_change": "buoyancy_engine.volume_min_L/volume_max_L and max_change_N",
    "mass_shift": "moving_mass.stroke_min_m/stroke_max_m",
    "elevator": "elevator.min_deg/max_deg",
    "rudder": "rudder.min_deg/max_deg",
    "thrust": "thrust fraction 0..1",
    "stern_thrust": "stern_thruster.max_thrust_N",
    "bow_thrust": "bow_thruster.max_thrust_N",
    "mass_roll": "moving_mass.roll_min_deg/roll_max_deg",
}
DBAR_PA = 1e4  # a sea pressure in dbar (as oceanographers and gsw give it) in Pa
CORIOLIS_CHOICES = ("fossen", "eq13-printed")
RESTORING_CHOICES = ("fossen", "eq13-printed")
CG_FORMULA_CHOICES = ("neutral-point", "eq14-printed")
BUOYANCY_MODEL_CHOICES = ("archimedes", "latifah-eq15")
HYDRODYNAMIC_MODEL_CHOICES = ("derivatives", "angle-of-attack")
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


def _rotation_x(angle):
    """R_x(angle): a rotation by ``angle`` about +x."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


@dataclass(frozen=True)
class Environment:
    """Water and gravity."""

    water_density_kgm3: float = param("kg/m^3", "density of the water", default=1025.0,
                                      check="> 0", kernel="P_RHO", required=True)
    gravity_ms2: float = param("m/s^2", "gravitational acceleration", default=9.81,
                               check="> 0", kernel="P_G", required=True)


@dataclass(frozen=True)
class Inertia:
    """Inertia tensor about the body origin CO [kg m^2], products as I_xy = int x y dm."""

    Ixx: float = param("kg m^2", "moment of inertia about x", kernel="P_IXX")
    Iyy: float = param("kg m^2", "moment of inertia about y", kernel="P_IYY")
    Izz: float = param("kg m^2", "moment of inertia about z", kernel="P_IZZ")
    Ixy: float = param("kg m^2", "product of inertia int x y dm", default=0.0, kernel="P_IXY")
    Ixz: float = param("kg m^2", "product of inertia int x z dm", default=0.0, kernel="P_IXZ")
    Iyz: float = param("kg m^2", "product of inertia int y z dm", default=0.0, kernel="P_IYZ")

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

    mass_kg: float = param("kg", "rigid-body mass m (dry mass with ballast)", check="> 0",
                           kernel="P_MASS")
    # x_G moves with the moving mass (eq. 14): the packing derives it
    cg_m: tuple[float, float, float] = param("m", "CG at zero moving-mass shift (body frame)",
                                             kernel=(None, "P_YG0", "P_ZG0"))
    inertia: Inertia = section("rigid_body.inertia_kgm2")


@dataclass(frozen=True)
class Hydrostatics:
    """Displaced volume at the neutral buoyancy-engine setting and the CB [m]."""

    displaced_volume_m3: float = param("m^3", "displaced volume at the neutral bladder "
                                       "setting", check="> 0", kernel="P_VOLUME")
    cb_m: tuple[float, float, float] = param("m", "centre of buoyancy (body frame)",
                                             kernel=("P_XB", "P_YB", "P_ZB"))
    # the hull's volume V0 (1 - epsilon p + alpha_T (T - T0)) (Merckelbach et al. 2019):
    # in a water column, at sea pressure p and in-situ temperature T; 0, 0: a rigid hull
    compressibility_per_Pa: float = param("1/Pa", "hull compressibility epsilon", default=0.0,
                                          check=">= 0", kernel="P_HULL_COMPRESSIBILITY")
    thermal_expansion_per_K: float = param("1/K", "hull thermal expansion alpha_T",
                                           default=0.0, kernel="P_HULL_EXPANSION")
    reference_temperature_C: float = param("degC", "temperature T0 at which the hull "
                                           "displaces displaced_volume_m3", default=10.0,
                                           kernel="P_HULL_T0")


@dataclass(frozen=True)
class AddedMass:
    """Added-mass derivatives (eq. 11) by name, e.g. ``X_udot`` [kg, kg m, kg m^2].

    Unnamed derivatives are zero. Fossen's M_A is minus the derivative matrix.
    """

    derivatives: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "derivatives", MappingProxyType(dict(self.derivatives)))

    def __reduce__(self):  # a mappingproxy does not pickle
        return type(self), (dict(self.derivatives),)

    def matrix(self) -> np.ndarray:
        """M_A = -[X_udot X_vdot ...; ...; N_udot ... N_rdot] (6x6)."""
        d = self.derivatives
        return -np.array([d.get(name, 0.0) for name in ADDED_MASS_NAMES]).reshape(6, 6)


@dataclass(frozen=True)
class Damping:
    """Damping and lift coefficients by term name (see ``hugsim.core.damping``)."""

    coefficients: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self):
        object.__setattr__(self, "coefficients", MappingProxyType(dict(self.coefficients)))

    def __reduce__(self):  # a mappingproxy does not pickle
        return type(self), (dict(self.coefficients),)


@dataclass(frozen=True)
class LiftDrag:
    """Angle-of-attack hydrodynamics in the flow frame (Leonard and Graver 2001; Graver
    2005; Zhang et al. 2013; ``hugsim.core.lift_drag``).

    Drag D = (K_D0 + K_D alpha^2) V^2, side force SF = K_beta beta V^2, lift
    L = (K_L0 + K_L alpha) V^2 [N, with V in m/s and angles in rad], and the moments
    (K_MR beta + K_p p) V^2, (K_M0 + K_M alpha + K_q q) V^2, (K_MY beta + K_r r) V^2
    [N m], all in the flow frame and turned to the body by alpha and beta. K_p, K_q, K_r
    are the rotational damping of that literature, proportional to V^2 times the body
    rate ([damping]'s K_p, M_q, N_r are the rate-only Fossen terms). Used when
    ``Vehicle.hydrodynamic_model == "angle-of-attack"``.
    """

    K_D0: float = param("N s^2/m^2", "drag at zero angle of attack", default=0.0,
                        kernel="P_KD0")
    K_D: float = param("N s^2/(m^2 rad^2)", "induced drag per alpha^2", default=0.0,
                       kernel="P_KD")
    K_L0: float = param("N s^2/m^2", "lift at zero angle of attack", default=0.0,
                        kernel="P_KL0")
    K_L: float = param("N s^2/(m^2 rad)", "lift slope", default=0.0, kernel="P_KL")
    K_M0: float = param("N s^2/m", "pitch moment at zero angle of attack", default=0.0,
                        kernel="P_KM0")
    K_M: float = param("N s^2/(m rad)", "pitch moment slope", default=0.0, kernel="P_KM")
    K_beta: float = param("N s^2/(m^2 rad)", "side force per sideslip", default=0.0,
                          kernel="P_KBETA")
    K_MR: float = param("N s^2/(m rad)", "roll moment per sideslip", default=0.0,
                        kernel="P_KMR")
    K_MY: float = param("N s^2/(m rad)", "yaw moment per sideslip", default=0.0,
                        kernel="P_KMY")
    K_p: float = param("N s^3/(m rad)", "roll damping per V^2 per roll rate", default=0.0,
                       kernel="P_KP_V2")
    K_q: float = param("N s^3/(m rad)", "pitch damping per V^2 per pitch rate", default=0.0,
                       kernel="P_KQ_V2")
    K_r: float = param("N s^3/(m rad)", "yaw damping per V^2 per yaw rate", default=0.0,
                       kernel="P_KR_V2")


@dataclass(frozen=True)
class Thruster:
    """Main thruster along +x: X = %T * max_thrust_N (eq. 12, paper note 14)."""

    max_thrust_N: float = param("N", "thrust at 100 %", check=">= 0", kernel="P_MAX_THRUST")
    position_m: tuple[float, float, float] = param("m", "thruster position (body frame)",
                                                   default=(0.0, 0.0, 0.0),
                                                   kernel=("P_XT", "P_YT", "P_ZT"))


@dataclass(frozen=True)
class Fin:
    """Elevator or rudder, eq. 12: force = 0.5 rho L^2 C_F V_B^2 delta, moment with L^3 C_M.

    For the elevator the force is along z and the moment about y; for the rudder along y
    and about z, with a roll moment from the force acting at ``roll_arm_z_m``.
    """

    force_coefficient: float = param("1/rad", "C_F of eq. 12")
    moment_coefficient: float = param("1/rad", "C_M of eq. 12")
    min_deg: float = param("deg", "smallest deflection")
    max_deg: float = param("deg", "largest deflection")
    roll_arm_z_m: float = param("m", "z of the rudder's centre of pressure (roll arm)",
                                default=0.0, kernel="P_ZR")


@dataclass(frozen=True)
class TunnelThruster:
    """Stern or bow thruster, force along +y at ``position_m``, |F| <= max_thrust_N."""

    max_thrust_N: float = param("N", "largest side force", default=0.0, check=">= 0",
                                required=True)
    position_m: tuple[float, float, float] = param("m", "thruster position (body frame)",
                                                   default=(0.0, 0.0, 0.0), required=True)


@dataclass(frozen=True)
class MovingMass:
    """Internal moving mass: shifted along x for pitch (eq. 14, Table 2) and, where the
    vehicle has it, rotated about the body x-axis for roll (Zhang et al. 2013).

    ``cg_formula = "neutral-point"``: x_G = x_G0 + (m_mm / m) Delta_l, the shift measured
    from the CG of the rigid body (paper note 8). ``"eq14-printed"``: eq. 14 as printed,
    x_G = (m_mm (l_mx + Delta_l) + m_hx l_hx) / m_tot, with Table 2's numbers.

    Roll: the mass's CG sits ``roll_radius_m`` from the x-axis, straight below it at
    gamma = 0 (where the vehicle file's CG and inertia hold it), and turns with gamma to
    (x, -R sin gamma, R cos gamma): the CG and the inertia follow
    (``core.actuators.moving_mass_cg``, ``moving_mass_inertia``). ``roll_radius_m = 0``
    (the default) is a vehicle without a roll mass.
    """

    mass_kg: float = param("kg", "moving mass m_mm", kernel="P_MM_MASS")
    stroke_min_m: float = param("m", "shortest shift Delta_l_mx (aft)")
    stroke_max_m: float = param("m", "longest shift Delta_l_mx (forward)")
    cg_formula: str = param("", "the reading of eq. 14", default="neutral-point",
                            choices=CG_FORMULA_CHOICES)
    rest_x_m: float = param("m", "x of the moving mass's CG at zero shift (l_mx of eq. 14)",
                            default=0.0, kernel="P_MM_X0")
    roll_radius_m: float = param("m", "distance of the moving mass's CG from the body "
                                 "x-axis (its roll eccentricity)", default=0.0, check=">= 0",
                                 kernel="P_MM_RADIUS")
    roll_min_deg: float = param("deg", "smallest roll angle gamma (to starboard)",
                                default=0.0)
    roll_max_deg: float = param("deg", "largest roll angle gamma (to port)", default=0.0)
    inertia_kgm2: tuple[float, float, float] = param(
        "kg m^2", "the moving mass's own moments of inertia about its CG (x, y, z); x is "
        "the roll axis, so only y and z enter", default=(0.0, 0.0, 0.0),
        kernel=(None, "P_MM_JYY", "P_MM_JZZ"))
    hull_mass_kg: float = param("kg", "m_hx of the printed eq. 14", default=0.0)
    hull_cg_x_m: float = param("m", "l_hx of the printed eq. 14", default=0.0)
    total_mass_kg: float = param("kg", "m_tot of the printed eq. 14", default=0.0)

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

    volume_min_L: float = param("L", "smallest bladder volume change (pumped in)")
    volume_max_L: float = param("L", "largest bladder volume change (pumped out)")
    model: str = param("", "the map from volume to buoyancy", default="archimedes",
                       choices=BUOYANCY_MODEL_CHOICES)
    max_change_N: float | None = param("N", "cap on |Delta_B|", default=None, check=">= 0")
    # Delta_B acts at the bladder (a Slocum's pump is in the nose): its pitch moment
    # x_e Delta_B cos(theta) cos(phi) (core.hydrostatics.engine_moment); 0 puts it at the CB
    lever_arm_m: float = param("m", "x of the bladder forward of the centre of buoyancy",
                               default=0.0, kernel="P_ENGINE_ARM")
    drag_coefficient: float = param("", "c_D of the printed eq. 15", default=0.0)
    area_m2: float = param("m^2", "A of the printed eq. 15", default=0.0)


@dataclass(frozen=True)
class Equations:
    """Sign structure of the equations of motion (paper notes 1 and 2)."""

    coriolis: str = param("", "sign structure of the Coriolis terms", default="fossen",
                          choices=CORIOLIS_CHOICES)
    restoring: str = param("", "sign structure of the restoring terms", default="fossen",
                           choices=RESTORING_CHOICES)


@dataclass(frozen=True)
class Energy:
    """Consumers and battery for energy accounting (``hugsim.energy``).

    The defaults are round figures for a 70 kg hybrid glider, not the paper's (it gives
    none): a 50 % efficient buoyancy pump, a 40 % efficient thruster (electrical power to
    thrust power T u), a 2 W hotel load, a 1 kWh battery, no fixed energy per pump stroke
    and no efficiency table. The pump pushes its oil out against the pressure difference
    across the hull, rho g z + p_atm - p_int (none when that is negative): the atmosphere
    defaults to the standard 101325 Pa, and so does the inside of the hull (1 atm, a hull
    sealed at the surface, so pumping at the surface costs only the stroke energy). Slocum
    gliders log a partial vacuum in the hull (``m_vacuum``) of about 7-9 inHg below
    atmospheric, i.e. about 0.70-0.77 atm absolute (70.8-77.6 kPa): users of such vehicles
    should set ``internal_pressure_Pa`` to it. ``pump_efficiency_table`` (rows of sea
    pressure [dbar] and efficiency, at least 2, pressures strictly increasing, at most 8:
    the rows the kernel's pump power limit holds) replaces ``pump_efficiency`` where given.
    """

    pump_efficiency: float = param("", "hydraulic over electrical power of the pump",
                                   default=0.5, check="(0, 1]")
    propulsive_efficiency: float = param("", "thrust power over electrical power",
                                         default=0.4, check="(0, 1]")
    thruster_standby_W: float = param("W", "thruster electronics when on", default=0.5,
                                      check=">= 0")
    hotel_W: float = param("W", "hotel load (computer, sensors)", default=2.0, check=">= 0")
    moving_mass_J_per_m: float = param("J/m", "energy per metre of moving-mass travel",
                                       default=50.0, check=">= 0")
    fin_J_per_rad: float = param("J/rad", "energy per radian of fin travel", default=1.0,
                                 check=">= 0")
    mass_roll_J_per_rad: float = param("J/rad", "energy per radian of roll-mass rotation",
                                       default=5.0, check=">= 0")
    battery_Wh: float = param("Wh", "battery capacity", default=1000.0, check=">= 0")
    atmospheric_pressure_Pa: float = param("Pa", "pressure at the surface",
                                           default=101325.0, check=">= 0")
    internal_pressure_Pa: float = param("Pa", "absolute pressure inside the hull: the pump "
                                        "works against the ambient pressure less this",
                                        default=101325.0, check=">= 0")
    pump_efficiency_table: tuple[tuple[float, float], ...] | None = param(
        "dbar, 1", "rows [sea pressure, efficiency] of the pump, interpolated linearly (end "
        "values held), replacing pump_efficiency", default=None)
    pump_energy_per_stroke_J: float = param("J", "fixed energy of each pump-out stroke",
                                            default=0.0, check=">= 0")

    def pump_efficiency_rows(self) -> tuple[tuple[float, float], ...]:
        """The pump's efficiency as rows (sea pressure [Pa], efficiency): the table, or
        the constant ``pump_efficiency`` as one row."""
        if not self.pump_efficiency_table:
            return ((0.0, self.pump_efficiency),)
        return tuple((DBAR_PA * p, eta) for p, eta in self.pump_efficiency_table)


@dataclass(frozen=True)
class Actuators:
    """Actuator dynamics, used when a model is built with ``actuators=True``
    (:mod:`hugsim.core.actuator_dynamics`): a first-order lag with a rate limit each.

    The defaults are round figures for a 70 kg hybrid glider (the paper gives none): a
    pump that moves 10 mL/s at the surface from 10 W of electrical power (so it slows
    below ~51 m: eta P / (p_abs - p_int), with ``[energy]``'s defaults), a moving mass
    travelling 5 mm/s, fins at 30 deg/s with a 0.2 s lag, a thruster that spins up in 1 s.
    """

    pump_rate_L_per_s: float = param("L/s", "pump volume rate at the surface", default=0.01,
                                     check="> 0")
    pump_power_W: float = param("W", "pump electrical power", default=10.0, check="> 0")
    pump_time_constant_s: float = param("s", "bladder lag", default=1.0, check="> 0")
    mass_shift_speed_m_per_s: float = param("m/s", "moving-mass speed", default=0.005,
                                            check="> 0")
    mass_shift_time_constant_s: float = param("s", "moving-mass lag", default=0.5,
                                              check="> 0")
    fin_rate_deg_per_s: float = param("deg/s", "fin rate limit", default=30.0, check="> 0")
    fin_time_constant_s: float = param("s", "fin lag", default=0.2, check="> 0")
    thruster_time_constant_s: float = param("s", "thruster spin-up lag", default=1.0,
                                            check="> 0")
    mass_roll_rate_deg_per_s: float = param("deg/s", "roll-mass rotation rate", default=10.0,
                                            check="> 0")
    mass_roll_time_constant_s: float = param("s", "roll-mass lag", default=0.5, check="> 0")


@dataclass(frozen=True, kw_only=True)
class Vehicle:
    """A complete hybrid-underwater-glider description in SI units.

    The fields are declared in the order of the vehicle file (:mod:`hugsim.params.schema`
    reads them): the ``[vehicle]`` keys, then one section per field.
    """

    name: str = param("", "the vehicle's name", file_section="vehicle")
    description: str = param("", "one line about it", default="", file_section="vehicle")
    length_m: float = param("m", "hull length L (the fin coefficients' reference length)",
                            check="> 0", file_section="vehicle")
    diameter_m: float = param("m", "hull diameter (the free surface's hull height)",
                              check="> 0", file_section="vehicle")
    environment: Environment = section("environment")
    rigid_body: RigidBody = section("rigid_body")
    hydrostatics: Hydrostatics = section("hydrostatics")
    added_mass: AddedMass = section("added_mass", default=AddedMass(), terms=ADDED_MASS_NAMES)
    hydrodynamic_model: str = param("", "the hydrodynamic model", default="derivatives",
                                    choices=HYDRODYNAMIC_MODEL_CHOICES,
                                    file_section="hydrodynamics", file_key="model")
    lift_drag: LiftDrag = section("lift_drag", default=LiftDrag())
    damping: Damping = section("damping", default=Damping(), terms=DAMPING_TERMS,
                               kernel="P_DAMPING")
    thruster: Thruster = section("thruster")
    elevator: Fin = section("elevator", exclude=("roll_arm_z_m",),
                            ordered=(("min_deg", "max_deg"),))
    rudder: Fin = section("rudder", ordered=(("min_deg", "max_deg"),))
    stern_thruster: TunnelThruster = section("stern_thruster", default=TunnelThruster())
    bow_thruster: TunnelThruster = section("bow_thruster", default=TunnelThruster())
    moving_mass: MovingMass = section("moving_mass", ordered=(("stroke_min_m", "stroke_max_m"),
                                                              ("roll_min_deg", "roll_max_deg")))
    buoyancy_engine: BuoyancyEngine = section("buoyancy_engine",
                                              ordered=(("volume_min_L", "volume_max_L"),))
    equations: Equations = section("equations", default=Equations())
    energy: Energy = section("energy", default=Energy())
    actuators: Actuators = section("actuators", default=Actuators())
    source: str = ""  # the file it was read from (not part of the file)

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

    def moving_mass_position_m(self, shift_m: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
        """Where the roll mass's CG is [m, body frame]: R_x(gamma) (x, 0, R) with
        x = ``rest_x_m`` + shift."""
        mm = self.moving_mass
        return _rotation_x(roll_rad) @ np.array([mm.rest_x_m + shift_m, 0.0, mm.roll_radius_m])

    def cg_m(self, shift_m: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
        """CG [m] for a moving-mass shift (eq. 14) and roll angle gamma: the roll mass
        moved from its place at gamma = 0."""
        cg = np.array(self.rigid_body.cg_m, dtype=float)
        cg[0] = self.moving_mass.cg_x(shift_m, self.rigid_body)
        if roll_rad == 0.0:  # where the vehicle file holds the roll mass
            return cg
        moved = (self.moving_mass_position_m(shift_m, roll_rad)
                 - self.moving_mass_position_m(shift_m))
        return cg + self.moving_mass.mass_kg / self.rigid_body.mass_kg * moved

    def inertia_matrix(self, shift_m: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
        """I_o about CO [kg m^2] with the roll mass at gamma: the vehicle file's plus the
        change of the mass's parallel-axis term -m_p S(r_p)^2 and of its own inertia
        R_x J R_x^T (Fossen 2011, eq. 3.37)."""
        if roll_rad == 0.0:  # where the vehicle file holds the roll mass
            return self.rigid_body.inertia.matrix()
        mm = self.moving_mass
        own = np.diag(mm.inertia_kgm2)

        def held(roll):
            s, rot = _skew(self.moving_mass_position_m(shift_m, roll)), _rotation_x(roll)
            return -mm.mass_kg * s @ s + rot @ own @ rot.T
        return self.rigid_body.inertia.matrix() + held(roll_rad) - held(0.0)

    def rigid_body_mass_matrix(self, shift_m: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
        """M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]] (Fossen 2011, eq. 3.44)."""
        m = self.rigid_body.mass_kg
        ms = m * _skew(self.cg_m(shift_m, roll_rad))
        out = np.zeros((6, 6))  # filled by blocks: np.block costs 30 us, a run's checks 3
        out[0, 0] = out[1, 1] = out[2, 2] = m
        out[:3, 3:], out[3:, :3] = -ms, ms
        out[3:, 3:] = self.inertia_matrix(shift_m, roll_rad)
        return out

    def mass_matrix(self, shift_m: float = 0.0, roll_rad: float = 0.0) -> np.ndarray:
        """M = M_RB + M_A (eqs. 6, 11)."""
        return self.rigid_body_mass_matrix(shift_m, roll_rad) + self.added_mass.matrix()

    def buoyancy_change_N(self, volume_L: float) -> float:
        """Delta_B [N] for a bladder volume change [L] under the engine's model."""
        eng, env = self.buoyancy_engine, self.environment
        dv = volume_L * 1e-3
        if eng.model == "latifah-eq15":
            return float(np.sign(dv) * np.sqrt(abs(dv) * env.gravity_ms2)
                         / (eng.drag_coefficient * eng.area_m2))
        return env.water_density_kgm3 * env.gravity_ms2 * dv

    def input_limits(self) -> dict[str, tuple[float, float]]:
        """Admissible range of each input (``core.layout.INPUTS``) in SI units and
        radians; :data:`INPUT_LIMIT_FIELDS` names the fields each comes from."""
        return {
            "buoyancy_change": self.buoyancy_change_limits_N(),
            "mass_shift": (self.moving_mass.stroke_min_m, self.moving_mass.stroke_max_m),
            "elevator": (np.radians(self.elevator.min_deg), np.radians(self.elevator.max_deg)),
            "rudder": (np.radians(self.rudder.min_deg), np.radians(self.rudder.max_deg)),
            "thrust": (0.0, 1.0),
            "stern_thrust": (-self.stern_thruster.max_thrust_N,
                             self.stern_thruster.max_thrust_N),
            "bow_thrust": (-self.bow_thruster.max_thrust_N, self.bow_thruster.max_thrust_N),
            "mass_roll": (np.radians(self.moving_mass.roll_min_deg),
                          np.radians(self.moving_mass.roll_max_deg)),
        }

    def actuator_dynamics(self) -> dict[str, tuple[float, float]]:
        """(lag time constant [s], rate limit [SI unit / s]) of each input with actuator
        dynamics (``core.layout.ACTUATED_INPUTS``), from ``[actuators]``."""
        a, env = self.actuators, self.environment
        fin_rate = np.radians(a.fin_rate_deg_per_s)
        # Delta_B = rho g Delta_V: the pump's volume rate as a buoyancy rate (for the eq. 15
        # engine model this linear conversion is an approximation)
        pump_rate = env.water_density_kgm3 * env.gravity_ms2 * a.pump_rate_L_per_s * 1e-3
        return {"buoyancy_change": (a.pump_time_constant_s, pump_rate),
                "mass_shift": (a.mass_shift_time_constant_s, a.mass_shift_speed_m_per_s),
                "elevator": (a.fin_time_constant_s, fin_rate),
                "rudder": (a.fin_time_constant_s, fin_rate),
                "thrust": (a.thruster_time_constant_s, np.inf),
                "mass_roll": (a.mass_roll_time_constant_s, np.radians(a.mass_roll_rate_deg_per_s))}

    def buoyancy_change_limits_N(self) -> tuple[float, float]:
        """Admissible Delta_B range [N]: the volume limits, capped by ``max_change_N``."""
        eng = self.buoyancy_engine
        lo = self.buoyancy_change_N(eng.volume_min_L)
        hi = self.buoyancy_change_N(eng.volume_max_L)
        if eng.max_change_N is not None:
            lo, hi = max(lo, -eng.max_change_N), min(hi, eng.max_change_N)
        return lo, hi
