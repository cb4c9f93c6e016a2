"""Shared pieces of the identification tests: the real Slocum flights (the fixtures of
tests/flightdata, which skip with the reason when the data are absent), a one-level water
record for the steady and slaved kernels, and a synthetic flight: the longitudinal model of
a known vehicle flown through yo-yos in uniform water and recorded as a flight-data
Dataset, so that an identification has a known answer.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
import xarray as xr

from hugsim.core.environment import pack_water
from hugsim.ensemble import vary_vehicle
from hugsim.environment import Environment, WaterColumn
from hugsim.flightdata import INFLECTION, label_segments
from hugsim.flightdata.variables import flight_dataset
from hugsim.inputs import Inputs, Schedule
from hugsim.model import GliderModel
from hugsim.params import load_vehicle
from hugsim.simulate import simulate
from tests.flightdata.conftest import flights, slocum_data  # noqa: F401  (fixtures)

PRESET = "slocum-g1-shallow"
RHO, TEMP, G = 1024.0, 12.0, 9.81  # the synthetic flights' uniform water, and gravity
PUMPED_M3 = 2e-4  # +-200 cc
EPOCH_S = 1.4e9  # the synthetic record's first time, seconds since 1970
# the synthetic truth: the preset with these changed by known amounts
TRUTH = {"lift_drag.K_D0": 7.69 * 1.3, "hydrostatics.displaced_volume_m3": 0.05078 + 4e-5,
         "rigid_body.cg_m[0]": 0.001}


def one_level_water() -> np.ndarray:
    """A writable packed water with one level (what the kernels refill per sample)."""
    return pack_water(np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1))


def uniform_model(vehicle, kind: str = "longitudinal", rho: float = RHO,
                  temperature: float = TEMP) -> GliderModel:
    """The vehicle in uniform water of this density and temperature (pressure rho g z)."""
    return GliderModel(vehicle, kind, environment=Environment(
        water=WaterColumn.uniform(rho, temperature)))


def synthetic_flight(vehicle, *, legs: int = 6, leg_s: float = 400.0, pump_s: float = 30.0,
                     settle_s: float = 150.0, shift_m: float = 0.0, dt_s: float = 2.0,
                     z0_m: float = 40.0) -> xr.Dataset:
    """A yo-yo flight of ``vehicle`` in uniform water (RHO, TEMP): ``legs`` dives and
    climbs of ``leg_s`` each, the pump moving between -PUMPED_M3 and +PUMPED_M3 in
    ``pump_s`` at the start of each leg, the battery held at ``shift_m``; sampled every
    ``dt_s`` like a Slocum CTD.

    The depth rate is the simulated NED one, the water columns the uniform water's;
    segments and profile numbers are those of :func:`hugsim.flightdata.label_segments`,
    except that the first ``settle_s`` of every leg (the turn and the glider settling
    after it) is labelled inflection, so that every dive and climb an identification
    integrates begins in steady flight (``settle_s = 0``: the labels as computed).
    """
    model = uniform_model(vehicle)
    times, volumes = [0.0], [-PUMPED_M3]
    for k in range(1, legs):
        after = PUMPED_M3 if k % 2 else -PUMPED_M3
        times += [k * leg_s, k * leg_s + pump_s]
        volumes += [-after, after]
    duration = legs * leg_s
    times.append(duration)
    volumes.append(volumes[-1])
    volumes = np.array(volumes)
    commands = Inputs(buoyancy_change=Schedule.piecewise_linear(times, RHO * G * volumes),
                      mass_shift=shift_m)
    names = model.state_names
    x0 = np.zeros(model.n_states)
    x0[names.index("z")], x0[names.index("theta")], x0[names.index("u")] = z0_m, -0.3, 0.3
    run = simulate(model, commands, duration, x0, dt_s=dt_s, rtol=1e-9, atol=1e-11)
    assert run.ok, run.message
    t = run.t
    z, theta, u, w = (run.state(n) for n in ("z", "theta", "u", "w"))
    zdot = -u * np.sin(theta) + w * np.cos(theta)
    segment, profile = label_segments(t, z, zdot)
    for k in range(legs):
        segment[(t >= k * leg_s) & (t < k * leg_s + settle_s)] = INFLECTION
    n = t.size
    columns = {"depth": z, "depth_rate": zdot, "pitch": theta,
               "pumped_volume": np.interp(t, times, volumes),
               "battery_position": np.full(n, shift_m), "density": np.full(n, RHO),
               "temperature": np.full(n, TEMP), "pressure": RHO * G * z,
               "segment": segment, "profile_number": profile}
    return flight_dataset(EPOCH_S + t, columns, attrs={"glider": "synthetic"})


@pytest.fixture(scope="session")
def preset():
    return load_vehicle(PRESET)


@pytest.fixture(scope="session")
def truth(preset):
    """The synthetic flights' vehicle: the preset with TRUTH's values."""
    return vary_vehicle(preset, TRUTH)


@pytest.fixture(scope="session")
def settled_flight(truth):
    """The truth's yo-yos, every dive and climb beginning in steady flight."""
    return synthetic_flight(truth)


@pytest.fixture(scope="session")
def turning_flight(truth):
    """The same yo-yos labelled by label_segments alone: the turns' transients are in the
    dives and climbs."""
    return synthetic_flight(truth, settle_s=0.0)


def write_og1(flight: xr.Dataset, path) -> None:
    """``flight`` as a minimal OG1.0 file that hugsim.flightdata.read_og1 reads back:
    the mandatory coordinates, pressure, pitch, temperature, the in-situ density (no
    salinity, so the density is read, not recomputed) and hugsim's pump and battery
    extensions, with the segments as PHASE."""
    dim = "N_MEASUREMENTS"
    n = flight.sizes["time"]
    seconds = (flight["time"].values - np.datetime64(0, "s")) / np.timedelta64(1, "s")
    columns = {"TIME": (seconds, "seconds since 1970-01-01T00:00:00Z"),
               "LATITUDE": (np.full(n, 54.0), "degrees_north"),
               "LONGITUDE": (np.full(n, 7.0), "degrees_east"),
               "DEPTH": (flight["depth"].values, "m"),
               "PRES": (flight["pressure"].values / 1e4, "dbar"),
               "PITCH": (np.degrees(flight["pitch"].values), "degree"),
               "TEMP": (flight["temperature"].values, "degree_Celsius"),
               "DENSITY": (flight["density"].values, "kg m-3"),
               "PUMPED_VOLUME": (flight["pumped_volume"].values, "m3"),
               "BATTERY_POSITION": (flight["battery_position"].values, "m")}
    data = {name: (dim, np.asarray(values, dtype=float), {"units": units})
            for name, (values, units) in columns.items()}
    data["PHASE"] = (dim, flight["segment"].values.astype(np.int8), {})
    data["PLATFORM_NAME"] = ((), "synthetic", {})
    xr.Dataset(data).to_netcdf(path)


@pytest.fixture(scope="session")
def og1_file(settled_flight, tmp_path_factory):
    """The settled synthetic flight as an OG1 file (copy it before use)."""
    path = tmp_path_factory.mktemp("og1") / "synthetic-flight.nc"
    write_og1(settled_flight, path)
    return path


# A quick identification of the OG1 flight: one steady depth-rate stage
QUICK_CONFIG = """\
[identify]
name = "synthetic-identified"
vehicle = "slocum-g1-shallow"
data = "{data}"

[masks]
min_depth_m = 5.0
min_pitch_deg = 10.0

[split]
by = "profile"
fraction = 0.5

[[stage]]
target = "depth_rate"
variant = "steady"
free = {{"lift_drag.K_D0" = [1.0, 40.0], "hydrostatics.displaced_volume_m3" = [0.0495, 0.0525]}}
"""


@pytest.fixture
def quick_config(og1_file, workdir):
    """QUICK_CONFIG and its OG1 data written into workdir (the cli fixture's working
    directory); returns the config's path."""
    shutil.copy(og1_file, workdir / "flight.nc")
    path = workdir / "quick.toml"
    path.write_text(QUICK_CONFIG.format(data="flight.nc"))
    return path
