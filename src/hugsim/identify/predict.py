"""What a vehicle predicts for a measured flight: its depth rate and its pitch, four ways.

All four fly the vehicle through the flight's own water (each sample's measured in-situ
density, temperature and pressure) under its logged commands: the buoyancy change
Delta_B = rho g Delta_V of the pumped volume and the moving-mass shift of the battery
position.

* :func:`steady_depth_rate`: steady flight at the measured pitch (gliderflight's steady
  state model with hugsim's forces; :func:`hugsim.core.steady.steady_glide`).
* :func:`slaved_depth_rate`: the dynamic model with the measured pitch imposed
  (gliderflight's dynamic model with hugsim's forces, :mod:`hugsim.core.slaved`),
  integrated through each dive or climb from steady flight at its start.
* :func:`static_pitch`: the pitch of steady flight under the commands alone (the static
  moment balance; :func:`hugsim.core.steady.steady_attitude`).
* :func:`dynamic_pitch` (and :func:`free_flight`, which gives its depth rate too): the full
  longitudinal model under the commands, integrated through each dive or climb from its
  measured start.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..core import layout as L
from ..core.environment import hull_volume, pack_water
from ..core.slaved import slaved_glide
from ..core.steady import steady_attitude, steady_glide
from ..environment import Environment, WaterColumn
from ..flightdata import ASCENT, DESCENT
from ..inputs import Inputs, Schedule
from ..model import GliderModel
from ..simulate import simulate
from .data import IdentificationError

__all__ = ["FlightArrays", "dynamic_pitch", "free_flight", "slaved_depth_rate",
           "static_pitch", "steady_depth_rate"]

# pitch rate and acceleration from the measured pitch: a centred least-squares slope over
# this window [s] (the CTD's 2 s samples of a pitch sensor with ~0.1 deg resolution)
_PITCH_RATE_WINDOW_S = 10.0
_SUBSTEPS = 4  # RK4 steps per sample interval of the pitch-imposed model
_DYNAMIC_DT_S = 1.0
SPEED_GUESS_MS = 0.3  # where Newton starts: a glider's speed [m/s]
UNKNOWN_TEMPERATURE_C = 10.0  # a flight without temperature: the hulls' default T0


def _slope(t: np.ndarray, y: np.ndarray, window_s: float) -> np.ndarray:
    """dy/dt by a centred least-squares line over +-window_s / 2."""
    out = np.zeros_like(y)
    half = window_s / 2
    lo = np.searchsorted(t, t - half)
    hi = np.searchsorted(t, t + half, side="right")
    for i in range(t.size):
        tt, yy = t[lo[i]:hi[i]], y[lo[i]:hi[i]]
        if tt.size >= 2 and np.ptp(tt) > 0:
            out[i] = np.polyfit(tt - t[i], yy, 1)[0]
    return out


@dataclass(frozen=True)
class FlightArrays:
    """A flight as the kernels take it, over its complete samples (every variable the
    predictions need is finite).

    Attributes
    ----------
    index : ndarray of int
        The samples of the flight Dataset these are.
    t : ndarray
        Time [s] from the flight's first sample.
    water : ndarray (n, 4)
        Depth [m], in-situ density [kg/m^3], temperature [deg C], sea pressure [Pa].
    pitch : ndarray (n, 3)
        Measured theta [rad], its rate [rad/s] and acceleration [rad/s^2].
    pumped_volume, battery_position, depth_rate : ndarray
        [m^3], [m], measured depth rate [m/s, positive down].
    stretches : list of (int, int)
        Each dive and climb (OG1 descent or ascent segment) as (first, end) positions in
        these arrays, end exclusive: what the dynamic predictions integrate through.
    """

    index: np.ndarray
    t: np.ndarray
    water: np.ndarray
    pitch: np.ndarray
    pumped_volume: np.ndarray
    battery_position: np.ndarray
    depth_rate: np.ndarray
    stretches: list

    @classmethod
    def of(cls, flight: xr.Dataset) -> FlightArrays:
        names = ("depth", "density", "temperature", "pressure", "pitch", "pumped_volume",
                 "battery_position", "depth_rate")
        values = {n: flight[n].values.astype(float) for n in names if n in flight}
        # a flight without temperature (an OG1 file of density alone): the hull at its
        # reference temperature (its thermal expansion then cannot be fitted: identify says)
        values.setdefault("temperature", np.full(flight.sizes["time"], UNKNOWN_TEMPERATURE_C))
        ok = np.all([np.isfinite(v) for v in values.values()], axis=0)
        index = np.flatnonzero(ok)
        seconds = (flight["time"].values - flight["time"].values[0]) / np.timedelta64(1, "s")
        t = seconds[index].astype(float)
        theta = values["pitch"][index]
        q = _slope(t, theta, _PITCH_RATE_WINDOW_S)
        qdot = _slope(t, q, _PITCH_RATE_WINDOW_S)
        water = np.column_stack([values[n][index] for n in names[:4]])
        segment = flight["segment"].values[index] if "segment" in flight else \
            np.where(values["depth_rate"][index] > 0, DESCENT, ASCENT)
        # each run of one code, descent or ascent: a dive straight into a climb is two
        code = np.where(np.isin(segment, (DESCENT, ASCENT)), segment, -1).astype(int)
        edges = np.flatnonzero(np.diff(code)) + 1
        bounds = np.concatenate(([0], edges, [code.size]))
        stretches = [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:], strict=True)
                     if code[a] >= 0 and b - a >= 2]
        return cls(index, t, np.ascontiguousarray(water),
                   np.ascontiguousarray(np.column_stack([theta, q, qdot])),
                   values["pumped_volume"][index], values["battery_position"][index],
                   values["depth_rate"][index], stretches)

    @property
    def size(self) -> int:
        return self.t.size

    def inputs(self, model: GliderModel) -> np.ndarray:
        """The model's input vector at each sample: Delta_B = rho g Delta_V at the
        measured density, the battery position as the moving-mass shift."""
        u = np.zeros((self.size, L.N_INPUTS))
        u[:, L.U_BUOYANCY] = self.water[:, 1] * model.gravity_ms2 * self.pumped_volume
        u[:, L.U_MASS_SHIFT] = self.battery_position
        return u


def _one_level_water() -> np.ndarray:
    """A writable one-level packed water, refilled by the kernels for each sample."""
    return pack_water(*(np.zeros(1) for _ in range(4)))


def _model(vehicle) -> GliderModel:
    return GliderModel(vehicle, "6dof")


def steady_depth_rate(vehicle, flight: FlightArrays) -> np.ndarray:
    """Depth rate [m/s, positive down] of steady flight at the measured pitch, per sample
    (NaN where the steady flight has no solution)."""
    model = _model(vehicle)
    out = np.zeros((flight.size, 3))
    out[0, 0] = SPEED_GUESS_MS
    steady_glide(flight.water, np.ascontiguousarray(flight.pitch[:, 0]), flight.inputs(model),
                 model.params, _one_level_water(), np.zeros(L.N_WORK), out)
    theta = flight.pitch[:, 0]
    return -out[:, 0] * np.sin(theta) + out[:, 1] * np.cos(theta)


def slaved_depth_rate(vehicle, flight: FlightArrays) -> np.ndarray:
    """Depth rate of the dynamic model with the measured pitch imposed, integrated through
    each dive and climb from steady flight at its first sample (NaN elsewhere)."""
    model = _model(vehicle)
    inputs = flight.inputs(model)
    water, work = _one_level_water(), np.zeros(L.N_WORK)
    zdot = np.full(flight.size, np.nan)
    for a, b in flight.stretches:
        start = np.zeros((1, 3))
        start[0, 0] = SPEED_GUESS_MS
        steady_glide(flight.water[a:a + 1], flight.pitch[a:a + 1, 0].copy(), inputs[a:a + 1],
                     model.params, water, work, start)
        if not start[0, 2]:
            continue
        out = np.zeros((b - a, 4))
        slaved_glide(flight.t[a:b], flight.water[a:b], flight.pitch[a:b], inputs[a:b],
                     model.params, water, work,
                     np.array([flight.water[a, 0], start[0, 0], start[0, 1]]), _SUBSTEPS,
                     out)
        zdot[a:b] = out[:, 3]
    return zdot


def static_pitch(vehicle, flight: FlightArrays) -> np.ndarray:
    """Pitch [rad] of steady flight under the logged commands alone, per sample: the
    branch (diving or climbing) that the net buoyancy's sign gives."""
    model = _model(vehicle)
    inputs = flight.inputs(model)
    # buoyancy minus weight in each sample's own water, as the kernel will see it
    g = model.gravity_ms2
    # the kernel's own formula on arrays (its Python function: numpy broadcasts it)
    net = (flight.water[:, 1] * g * hull_volume.py_func(flight.water[:, 3],
                                                         flight.water[:, 2], model.params)
           + inputs[:, L.U_BUOYANCY] - model.params[L.P_MASS] * g)
    out = np.zeros((flight.size, 3))
    out[:, 0] = SPEED_GUESS_MS
    out[:, 2] = np.where(net > 0, 0.4, -0.4)
    steady_attitude(flight.water, inputs, model.params, _one_level_water(),
                    np.zeros(L.N_WORK), out)
    return out[:, 2]


def _column(flight: FlightArrays, bin_m: float = 1.0) -> WaterColumn:
    """The flight's water column: its measured density and temperature averaged in
    depth bins of bin_m."""
    # a sample above the surface (a pressure sensor's offset) counts at the surface
    z = np.maximum(flight.water[:, 0], 0.0)
    rho, temp = flight.water[:, 1], flight.water[:, 2]
    edges = np.arange(z.min(), z.max() + bin_m, bin_m)
    which = np.digitize(z, edges)
    levels = [k for k in np.unique(which) if np.sum(which == k) > 0]
    depth = np.array([z[which == k].mean() for k in levels])
    order = np.argsort(depth)
    return WaterColumn.from_density(depth[order],
                                    np.array([rho[which == k].mean() for k in levels])[order],
                                    np.array([temp[which == k].mean() for k in levels])[order],
                                    source="the flight's CTD, binned")


# logged commands may pass the vehicle's limits by rounding or through the in-situ
# density (Delta_B = rho g Delta_V): by this fraction of the range they are clipped
_LIMIT_SLACK = 0.01


def _within_limits(model: GliderModel, inputs: np.ndarray) -> np.ndarray:
    """The logged commands clipped to the vehicle's limits, or an error naming the limit
    when they pass it by more than :data:`_LIMIT_SLACK` of its range."""
    out = inputs.copy()
    for name, column in (("buoyancy_change", L.U_BUOYANCY), ("mass_shift", L.U_MASS_SHIFT)):
        lo, hi = model.input_limits()[name]
        values = inputs[:, column]
        excess = max(lo - values.min(), values.max() - hi, 0.0)
        if excess > _LIMIT_SLACK * (hi - lo):
            raise IdentificationError(
                f"the flight's {name} reaches {values.min():.6g} .. {values.max():.6g}, "
                f"beyond the limits [{lo:.6g}, {hi:.6g}] of vehicle {model.vehicle.name!r} "
                "(buoyancy_engine volume_min_L/volume_max_L/max_change_N, moving_mass "
                "stroke_min_m/stroke_max_m): widen them in the vehicle file")
        out[:, column] = np.clip(values, lo, hi)
    return out


def free_flight(vehicle, flight: FlightArrays) -> tuple[np.ndarray, np.ndarray]:
    """Depth rate [m/s] and pitch [rad] of the full longitudinal model under the logged
    commands, in the flight's water column (its CTD binned by depth), integrated through
    each dive and climb from its measured depth and pitch (NaN elsewhere, and after a run
    that stopped)."""
    model = GliderModel(vehicle, "longitudinal", environment=Environment(
        water=_column(flight)))
    inputs = _within_limits(model, flight.inputs(model))
    names = model.state_names
    columns = [names.index(n) for n in ("theta", "u", "w")]
    zdot, pitch = np.full(flight.size, np.nan), np.full(flight.size, np.nan)
    for a, b in flight.stretches:
        t = flight.t[a:b] - flight.t[a]
        if t[-1] < 2 * _DYNAMIC_DT_S:
            continue
        commands = Inputs(
            buoyancy_change=Schedule.piecewise_linear(t, inputs[a:b, L.U_BUOYANCY]),
            mass_shift=Schedule.piecewise_linear(t, inputs[a:b, L.U_MASS_SHIFT]))
        x0 = np.zeros(model.n_states)
        x0[names.index("z")] = flight.water[a, 0]
        x0[names.index("theta")] = flight.pitch[a, 0]
        x0[names.index("u")] = SPEED_GUESS_MS
        run = simulate(model, commands, float(t[-1]), x0, dt_s=_DYNAMIC_DT_S)
        times, states = run.t, run.states[:, columns]
        if run.ok:  # the grid stops short of a duration that is not a whole step
            times = np.append(times, run.t_final)
            states = np.vstack([states, run.x_final[columns]])
        theta, u, w = (np.interp(t, times, states[:, k], right=np.nan) for k in range(3))
        pitch[a:b] = theta
        zdot[a:b] = -u * np.sin(theta) + w * np.cos(theta)
    return zdot, pitch


def dynamic_pitch(vehicle, flight: FlightArrays) -> np.ndarray:
    """Pitch [rad] of the full longitudinal model under the logged commands
    (:func:`free_flight`)."""
    return free_flight(vehicle, flight)[1]
