"""GliderModel: a vehicle packed once into the flat arrays of the compiled core.

It names the states, inputs and outputs, gives their units and limits, and exposes the
right-hand side ``dynamics(t, x, u)``. The 6-DOF and the longitudinal model share one
compiled right-hand side (:mod:`hugsim.core.rhs`).
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np

from .checks import finite_float, shown
from .core import layout as L
from .core.actuator_dynamics import pump_power_rate_limits
from .core.environment import hull_volume, water_at
from .core.rhs import KIND_6DOF, KIND_LONGITUDINAL, STATUS_SINGULAR, model_rhs, surfacing_depth
from .environment import UNIFORM, Environment, load_environment
from .environment.current import MAX_CURRENT_MS
from .errors import UserError
from .params.schema import file_fields, sections, value_at
from .params.vehicle import ADDED_MASS_NAMES, Vehicle

MODEL_KINDS = ("6dof", "longitudinal")

STATE_NAMES_6DOF = L.STATE_NAMES_6DOF
STATE_UNITS_6DOF = ("m", "m", "m", "rad", "rad", "rad",
                    "m/s", "m/s", "m/s", "rad/s", "rad/s", "rad/s")
STATE_LONG_NAMES = {
    "x": "north position", "y": "east position", "z": "depth (down)",
    "phi": "roll angle", "theta": "pitch angle", "psi": "yaw angle",
    "u": "surge velocity", "v": "sway velocity", "w": "heave velocity",
    "p": "roll rate", "q": "pitch rate", "r": "yaw rate",
}
# the inputs as the kernels' layout declares them
INPUT_NAMES = L.INPUT_NAMES
INPUT_UNITS = tuple(i[1] for i in L.INPUTS)
INPUT_LONG_NAMES = {i[0]: i[2] for i in L.INPUTS}
LATERAL_INPUTS = tuple(i[0] for i in L.INPUTS if i[4])
STATE_LONG_NAMES.update({f"{INPUT_NAMES[i]}_actual":
                         f"actuator position: {INPUT_LONG_NAMES[INPUT_NAMES[i]]}"
                         for i in L.ACTUATED_INPUTS})
# with actuator dynamics, the states after the body's: the actuators' positions
ACTUATED_INPUT_NAMES = tuple(INPUT_NAMES[i] for i in L.ACTUATED_INPUTS)
ACTUATOR_STATE_NAMES = tuple(f"{name}_actual" for name in ACTUATED_INPUT_NAMES)
ACTUATOR_STATE_UNITS = tuple(INPUT_UNITS[i] for i in L.ACTUATED_INPUTS)

_SIGN = {"fossen": 1.0, "eq13-printed": -1.0}




def check_current(current_ms, kind: str) -> tuple[float, float, float]:
    """A current (north, east, down) [m/s] as three floats, or a UserError naming it."""
    if isinstance(current_ms, str):
        current_ms = current_ms.split(",")
    try:
        values = tuple(finite_float(float(c) if isinstance(c, str) else c)
                       for c in current_ms)
    except (TypeError, ValueError):
        values = ()
    if len(values) != 3 or None in values:
        raise UserError(f"current_ms = {shown(current_ms)}: must be three finite numbers "
                        "(north, east, down) in m/s")
    if max(abs(c) for c in values) > MAX_CURRENT_MS:
        raise UserError(f"current_ms = {list(values)}: a component of {max(map(abs, values)):g} "
                        f"m/s is beyond any ocean current (at most {MAX_CURRENT_MS:g} m/s); "
                        "is it in m/s?")
    if kind == "longitudinal" and values[1] != 0.0:
        raise UserError(f"current_ms = {current_ms!r}: the longitudinal model moves in the "
                         "north-down plane and takes no east component (use model = '6dof')")
    return values


# Slots the packing computes instead of copying a declared field (schema.param(kernel=...)):
# from the vehicle (VEHICLE_DERIVED), or from the model's options (MODEL_OPTIONS). Every
# slot of core.layout is one of these three (tests/core/test_layout.py).
VEHICLE_DERIVED = ("P_XG0", "P_CG_SHIFT_GAIN", "P_ADDED_MASS", "P_ZDE", "P_MDE", "P_YDR",
                   "P_NDR", "P_X_STERN", "P_Z_STERN", "P_X_BOW", "P_Z_BOW", "P_CORIOLIS_SIGN",
                   "P_RESTORING_SIGN", "P_AOA")
MODEL_OPTIONS = ("P_SURFACE_HEIGHT", "P_ACTUATORS", "P_ACT_LO", "P_ACT_HI", "P_ACT_TAU",
                 "P_ACT_RATE", "P_PUMP_POWER", "P_P_ATM", "P_STERN_MAX", "P_BOW_MAX",
                 "P_CURRENT_N", "P_CURRENT_E", "P_CURRENT_D", "P_P_INTERNAL",
                 "P_PUMP_ETA_ROWS", "P_PUMP_ETA_PRESSURE", "P_PUMP_ETA")


@cache
def _declared_slots():
    """(attrs, slot) of the scalar fields, (attrs, slots) of the vector fields and
    (attrs, block, terms) of the mapping sections declared with a kernel slot."""
    scalars, vectors = [], []
    for f in file_fields():
        if isinstance(f.kernel, tuple):
            vectors.append((f.attrs, tuple(None if k is None else getattr(L, k)
                                           for k in f.kernel)))
        elif f.kernel is not None:
            scalars.append((f.attrs, getattr(L, f.kernel)))
    mappings = [(sec.attrs + (sec.mapping_attr,), getattr(L, sec.kernel), sec.terms)
                for sec in sections() if sec.kernel is not None]
    return tuple(scalars), tuple(vectors), tuple(mappings)


def pack_parameters(vehicle: Vehicle) -> np.ndarray:
    """The parameter vector of the compiled core (layout in :mod:`hugsim.core.layout`).

    Every field the vehicle file declares with a kernel slot is copied there as it is;
    the slots in :data:`VEHICLE_DERIVED` are computed here from the vehicle.
    """
    v = vehicle
    p = np.zeros(L.N_PARAMS)
    scalars, vectors, mappings = _declared_slots()
    for attrs, slot in scalars:
        p[slot] = value_at(v, attrs)
    for attrs, slots in vectors:
        for slot, x in zip(slots, value_at(v, attrs), strict=True):
            if slot is not None:
                p[slot] = x
    for attrs, block, terms in mappings:  # a mapping section: its terms in declared order
        values = value_at(v, attrs)
        p[block:block + len(terms)] = [values.get(name, 0.0) for name in terms]
    rho, length = v.environment.water_density_kgm3, v.length_m
    p[L.P_XG0], p[L.P_CG_SHIFT_GAIN] = v.moving_mass.cg_x_affine(v.rigid_body)  # eq. 14
    p[L.P_ADDED_MASS:L.P_ADDED_MASS + 36] = v.added_mass.matrix().ravel()  # M_A, eq. 11
    # eq. 12: fin force 0.5 rho L^2 C_F V^2 delta, moment 0.5 rho L^3 C_M V^2 delta
    p[L.P_ZDE] = 0.5 * rho * length**2 * v.elevator.force_coefficient
    p[L.P_MDE] = 0.5 * rho * length**3 * v.elevator.moment_coefficient
    p[L.P_YDR] = 0.5 * rho * length**2 * v.rudder.force_coefficient
    p[L.P_NDR] = 0.5 * rho * length**3 * v.rudder.moment_coefficient
    p[L.P_X_STERN], p[L.P_Z_STERN] = v.stern_thruster.position_m[0], v.stern_thruster.position_m[2]
    p[L.P_X_BOW], p[L.P_Z_BOW] = v.bow_thruster.position_m[0], v.bow_thruster.position_m[2]
    p[L.P_CORIOLIS_SIGN] = _SIGN[v.equations.coriolis]
    p[L.P_RESTORING_SIGN] = _SIGN[v.equations.restoring]
    p[L.P_AOA] = 1.0 if v.hydrodynamic_model == "angle-of-attack" else 0.0
    return p


def pack_actuators(vehicle: Vehicle, limits: dict[str, tuple[float, float]],
                   p: np.ndarray) -> None:
    """Switch the actuator dynamics on in a parameter vector (``core.actuator_dynamics``):
    each actuated input's limits, lag and rate limit (:meth:`Vehicle.actuator_dynamics`),
    and the pump's power limit: its power, the pressures across the hull and its efficiency
    (:meth:`Energy.pump_efficiency_rows`)."""
    dynamics = vehicle.actuator_dynamics()
    p[L.P_ACTUATORS] = 1.0
    for k, name in enumerate(ACTUATED_INPUT_NAMES):
        p[L.P_ACT_LO + k], p[L.P_ACT_HI + k] = limits[name]
        p[L.P_ACT_TAU + k], p[L.P_ACT_RATE + k] = dynamics[name]
    p[L.P_STERN_MAX] = limits["stern_thrust"][1]
    p[L.P_BOW_MAX] = limits["bow_thrust"][1]
    e = vehicle.energy
    p[L.P_PUMP_POWER] = vehicle.actuators.pump_power_W
    p[L.P_P_ATM] = e.atmospheric_pressure_Pa
    p[L.P_P_INTERNAL] = e.internal_pressure_Pa
    rows = e.pump_efficiency_rows()
    if len(rows) > L.PUMP_ETA_MAX_ROWS:  # a vehicle loaded with allow_unphysical
        raise UserError(f"energy.pump_efficiency_table has {len(rows)} rows: the pump's "
                        f"power limit holds at most {L.PUMP_ETA_MAX_ROWS}")
    p[L.P_PUMP_ETA_ROWS] = len(rows)
    for k, (sea_pressure, eta) in enumerate(rows):
        p[L.P_PUMP_ETA_PRESSURE + k], p[L.P_PUMP_ETA + k] = sea_pressure, eta


def ballasted(vehicle: Vehicle, environment: Environment | None, depth_m: float, *,
              gravity_ms2: float | None = None) -> Vehicle:
    """``vehicle`` ballasted for a deployment: its mass set so that it is neutrally
    buoyant at ``depth_m`` in ``environment``'s water with the buoyancy engine at its
    neutral setting (m = rho(z) V(z), the hull's compressibility and thermal expansion
    included), as a pilot ballasts a glider for the water it will fly in. The ballast is
    taken to sit at the CG: the CG and the inertia are left as they are (the change is
    a few percent of the mass)."""
    model = GliderModel(vehicle, environment=environment, gravity_ms2=gravity_ms2)
    rho, temperature, pressure = water_at(float(depth_m), model.water, model.params)
    mass = float(rho * hull_volume(pressure, temperature, model.params))
    return dataclasses.replace(
        vehicle, rigid_body=dataclasses.replace(vehicle.rigid_body, mass_kg=mass),
        description=f"{vehicle.description} (ballasted to {mass:.3f} kg: neutral at "
                    f"{depth_m:g} m, {rho:.2f} kg/m^3)")


def longitudinal_obstacles(vehicle: Vehicle) -> list[str]:
    """Why the vertical plane is not invariant for ``vehicle`` (empty if it is).

    The longitudinal model is the exact restriction of the 6-DOF model only when no
    force or moment couples the vertical plane to sway, roll and yaw.
    """
    v = vehicle
    out = []
    for field, value in [("rigid_body.cg_m[1] (y_G)", v.rigid_body.cg_m[1]),
                         ("hydrostatics.cb_m[1] (y_B)", v.hydrostatics.cb_m[1]),
                         ("rigid_body.inertia_kgm2.Ixy", v.rigid_body.inertia.Ixy),
                         ("rigid_body.inertia_kgm2.Iyz", v.rigid_body.inertia.Iyz),
                         ("thruster.position_m[1] (y_T)", v.thruster.position_m[1])]:
        if value != 0.0:
            out.append(f"{field} = {value} must be 0")
    ma = v.added_mass.matrix()
    for i in (1, 3, 5):
        for j in (0, 2, 4):
            if ma[i, j] != 0.0 or ma[j, i] != 0.0:
                out.append(f"added_mass.{ADDED_MASS_NAMES[6 * i + j]} / "
                           f"{ADDED_MASS_NAMES[6 * j + i]} must be 0")
    return out


class GliderModel:
    """A vehicle ready for simulation, as the 6-DOF or the longitudinal model.

    Parameters
    ----------
    vehicle
        The vehicle description.
    kind
        ``"6dof"`` (12 states: eta = [x, y, z, phi, theta, psi], nu = [u, v, w, p, q, r])
        or ``"longitudinal"`` (6 states: x, z, theta, u, w, q; eqs. 13a, 13c, 13e).
    actuators
        If true, the actuators' positions are states after the body's
        (``ACTUATOR_STATE_NAMES``, e.g. ``elevator_actual``) that follow the commanded
        inputs with the lags and rate limits of the vehicle's ``[actuators]`` table;
        commands beyond the actuator limits saturate instead of being refused. If false
        (default) the inputs act instantaneously, as in the paper.
    free_surface
        If true, the buoyancy falls linearly from full to none while the hull (height
        ``diameter_m``) crosses z = 0, so that a buoyant vehicle floats at the surface
        instead of rising through it. If false (default), deep water everywhere, as in
        the paper.
    current_ms
        A constant ocean current (north, east, down) [m/s], default none. With a current
        the body velocities u, v, w are the velocity through the water (what the
        hydrodynamics, fins and speed autopilots see) and the positions move with the
        water: eta_dot = J(eta) nu + [current; 0] (exact for a constant, irrotational
        current; ``core.rhs``). The longitudinal model takes no east component.
    environment
        The sea (:class:`hugsim.environment.Environment`, a file, a built-in name or a
        table; default: the vehicle's uniform water and the constant ``current_ms``): a
        water column whose in-situ density, pressure and temperature set the buoyancy
        at the vehicle's depth (with the hull's compressibility and thermal expansion),
        and a current table over time and depth, which replaces ``current_ms``.
    gravity_ms2
        The gravitational acceleration [m/s^2] instead of the vehicle's (a run placed at
        a latitude takes gsw's, :meth:`hugsim.environment.Place.gravity_ms2`).
    """

    def __init__(self, vehicle: Vehicle, kind: str = "6dof", *, actuators: bool = False,
                 free_surface: bool = False, current_ms=(0.0, 0.0, 0.0),
                 environment: Environment | None = None, gravity_ms2: float | None = None):
        if kind not in MODEL_KINDS:
            raise UserError(f"model = {kind!r} is not one of {', '.join(MODEL_KINDS)}")
        current = check_current(current_ms, kind)
        environment = UNIFORM if environment is None else load_environment(environment)
        if environment.current is not None:
            if any(current):
                raise UserError(f"current_ms = {list(current)} and a current table: give "
                                "one of them (a table with one depth is a uniform current)")
            if kind == "longitudinal" and not environment.current.east_free:
                raise UserError("the longitudinal model moves in the north-down plane: its "
                                "current table must have no east component")
        if gravity_ms2 is not None and not (finite_float(gravity_ms2) or 0.0) > 0.0:
            raise UserError(f"gravity_ms2 = {shown(gravity_ms2)} must be a number > 0")
        if vehicle.rigid_body.mass_kg == 0.0:  # what even --allow-unphysical cannot run
            raise UserError("rigid_body.mass_kg = 0: a vehicle without mass has no "
                            "equations of motion (the moving mass's share of the CG, eq. 14, "
                            "divides by it); --allow-unphysical admits inconsistent values, "
                            "not this one")
        if kind == "longitudinal":
            obstacles = longitudinal_obstacles(vehicle)
            if obstacles:
                raise UserError("the longitudinal model needs an invariant vertical plane: "
                                 + "; ".join(obstacles))
        self.vehicle = vehicle
        self.kind = kind
        self.actuators = bool(actuators)
        self.free_surface = bool(free_surface)
        self.params = pack_parameters(vehicle)
        self.environment = environment
        self.water = environment.pack()  # the kernels' tables, packed once
        self.gravity_ms2 = vehicle.environment.gravity_ms2 if gravity_ms2 is None \
            else float(gravity_ms2)
        self.params[L.P_G] = self.gravity_ms2
        if free_surface:
            self.params[L.P_SURFACE_HEIGHT] = vehicle.diameter_m
        self.current_ms = current
        self.params[[L.P_CURRENT_N, L.P_CURRENT_E, L.P_CURRENT_D]] = current
        self.work = np.zeros(L.N_WORK)
        # the kernels' model code (core.rhs.KIND_6DOF or KIND_LONGITUDINAL)
        self.kernel_kind = KIND_6DOF if kind == "6dof" else KIND_LONGITUDINAL
        index = L.LONG_TO_6DOF if kind == "longitudinal" else tuple(range(L.N_STATES_6DOF))
        self.state_index = index
        self.state_names = tuple(STATE_NAMES_6DOF[i] for i in index)
        self.state_units = tuple(STATE_UNITS_6DOF[i] for i in index)
        self.n_body_states = len(index)
        if actuators:
            pack_actuators(vehicle, self.input_limits(), self.params)
            self.state_names += ACTUATOR_STATE_NAMES
            self.state_units += ACTUATOR_STATE_UNITS
        self.input_names = INPUT_NAMES
        self.input_units = INPUT_UNITS
        # packed once and read-only: a changed vehicle makes a new model, so nothing the
        # kernels keep (the mass matrix of a moving-mass shift) can go stale
        self.params.flags.writeable = False

    def with_vehicle(self, vehicle: Vehicle) -> GliderModel:
        """The same model (kind, actuator dynamics, free surface, current, environment)
        of another vehicle."""
        gravity = None if self.gravity_ms2 == self.vehicle.environment.gravity_ms2 \
            else self.gravity_ms2
        return GliderModel(vehicle, self.kind, actuators=self.actuators,
                           free_surface=self.free_surface, current_ms=self.current_ms,
                           environment=self.environment, gravity_ms2=gravity)

    @property
    def n_states(self) -> int:
        return len(self.state_names)

    @property
    def n_inputs(self) -> int:
        return len(self.input_names)

    @property
    def surfacing_depth_m(self) -> float:
        """Depth z [m] of the centre at which the vehicle reaches the surface (the
        ``surfaced`` event): 0 in deep water, diameter / 2 with the free surface (the
        hull's top at z = 0)."""
        return float(surfacing_depth(self.params))

    def dynamics(self, t: float, x, u) -> np.ndarray:
        """dx/dt = f(t, x, u) (time-invariant unless a current table varies in time)."""
        x = np.ascontiguousarray(x, dtype=float)
        u = np.ascontiguousarray(u, dtype=float)
        if x.shape != (self.n_states,) or u.shape != (self.n_inputs,):
            raise UserError(f"dynamics needs x of shape ({self.n_states},) and u of shape "
                             f"({self.n_inputs},), got {x.shape} and {u.shape}")
        dx = np.empty(self.n_states)
        if model_rhs(self.kernel_kind, float(t), x, u, self.params, self.water, self.work,
                     dx) == STATUS_SINGULAR:
            raise FloatingPointError("mass matrix M_RB + M_A is singular")
        return dx

    def current_at(self, t_s: float, depth_m: float) -> tuple[float, float, float]:
        """The current (north, east, down) [m/s] at time t and depth z: the environment's
        current table, or the constant ``current_ms``."""
        table = self.environment.current
        return self.current_ms if table is None else tuple(table.at(t_s, depth_m))

    def density_at(self, depth_m: float) -> float:
        """In-situ water density [kg/m^3] at ``depth_m``, as the kernels see it."""
        return float(water_at(float(depth_m), self.water, self.params)[0])

    def net_buoyancy_N(self, depth_m: float, buoyancy_change_N: float = 0.0) -> float:
        """Buoyancy minus weight [N] of the submerged vehicle at ``depth_m`` with the
        buoyancy engine at ``buoyancy_change_N``: rho(z) g V(z) + Delta_B - m g, with the
        hull's compressibility and thermal expansion (positive: it rises)."""
        rho, temperature, pressure = water_at(float(depth_m), self.water, self.params)
        volume = hull_volume(pressure, temperature, self.params)
        g = self.params[L.P_G]
        return float(rho * g * volume + buoyancy_change_N - self.params[L.P_MASS] * g)

    def actuator_dynamics(self) -> dict[str, tuple[float, float]]:
        """(lag time constant [s], rate limit [SI unit / s]) of each actuated input
        (:meth:`Vehicle.actuator_dynamics`; used with ``actuators=True``)."""
        return self.vehicle.actuator_dynamics()

    def pump_rate_limit(self, depth_m):
        """The buoyancy rate [N/s] the pump's power allows when pumping out at
        ``depth_m`` [m] (a scalar or an array; ``core.actuator_dynamics``)."""
        depth = np.maximum(np.asarray(depth_m, dtype=float), 0.0)
        out = np.empty(depth.size)
        pump_power_rate_limits(depth.ravel(), self.params, self.water, out)
        return out.reshape(depth.shape) if depth.ndim else float(out[0])

    def input_limits(self) -> dict[str, tuple[float, float]]:
        """Admissible range of each input in SI units and radians (from the vehicle,
        :meth:`Vehicle.input_limits`); the longitudinal model has no lateral inputs."""
        lim = self.vehicle.input_limits()
        if self.kind == "longitudinal":
            for name in LATERAL_INPUTS:
                lim[name] = (0.0, 0.0)
        return lim

    def to_6dof_state(self, x) -> np.ndarray:
        """Embed a state of this model in the 12-state 6-DOF vector (zeros elsewhere)."""
        x = np.asarray(x, dtype=float)
        full = np.zeros(x.shape[:-1] + (L.N_STATES_6DOF,))
        full[..., list(self.state_index)] = x[..., :self.n_body_states]
        return full

    def initial_state(self, body=None, commands=None) -> np.ndarray:
        """A full state: the body states (zeros if None) and, with actuator dynamics, the
        actuators resting at ``commands`` (input name -> value; others at 0), clipped."""
        x = np.zeros(self.n_states)
        if body is not None:
            x[:self.n_body_states] = body
        if self.actuators:
            limits = self.input_limits()
            for k, name in enumerate(ACTUATED_INPUT_NAMES):
                lo, hi = limits[name]
                x[self.n_body_states + k] = min(max((commands or {}).get(name, 0.0), lo), hi)
        return x

    def __repr__(self) -> str:
        extras = "".join(f", {k}=True" for k in ("actuators", "free_surface")
                         if getattr(self, k))
        if any(self.current_ms):
            extras += f", current_ms={self.current_ms}"
        if self.environment is not UNIFORM:
            extras += f", environment={self.environment.summary()!r}"
        return f"GliderModel({self.vehicle.name!r}, kind={self.kind!r}{extras})"
