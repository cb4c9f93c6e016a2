"""The water column against TEOS-10 (gsw, called here directly), hydrostatics in closed
form and the interpolation error bound; its TOML forms, files and error messages."""

from __future__ import annotations

import math

import gsw
import numpy as np
import pytest
import xarray as xr

from hugsim.environment.column import MAX_LEVELS, WaterColumn
from hugsim.environment.errors import EnvironmentConfigError
from hugsim.errors import MissingFileError

LAT, LON = 54.0, 7.0  # the German Bight
DEPTHS = np.linspace(0.0, 200.0, 50)  # 4.08 m apart


def summer_t(z):
    """In-situ temperature [C]: a 16 C mixed layer over 8 C water, the thermocline 20-40 m."""
    return 12.0 - 4.0 * np.tanh((z - 30.0) / 5.0)


def summer_sp(z):
    """Practical salinity: fresher (31) at the surface, 34.5 below the thermocline."""
    return 32.75 + 1.75 * np.tanh((z - 30.0) / 5.0)


def teos10(z, t, sp):
    """(SA, p [dbar], rho) of a cast by gsw, independently of the module."""
    p = gsw.p_from_z(-z, LAT)
    sa = gsw.SA_from_SP(sp, p, LON, LAT)
    return sa, p, gsw.rho(sa, gsw.CT_from_t(sa, t, p), p)


@pytest.mark.parametrize("kind", ["practical", "absolute"])
def test_levels_are_teos10_in_situ_density_and_pressure(kind):
    """At the sample depths the column holds gsw.rho(SA, CT, p) and gsw.p_from_z."""
    t, sp = summer_t(DEPTHS), summer_sp(DEPTHS)
    sa, p_dbar, rho = teos10(DEPTHS, t, sp)
    col = WaterColumn.from_ts(DEPTHS, t, sp if kind == "practical" else sa, salinity_kind=kind,
                              latitude_deg=LAT, longitude_deg=LON)
    density, temperature, pressure = col.at(DEPTHS)
    np.testing.assert_allclose(density, rho, rtol=1e-9, atol=0)
    np.testing.assert_allclose(pressure, p_dbar * 1e4, rtol=1e-9, atol=0)
    np.testing.assert_array_equal(temperature, t)
    np.testing.assert_allclose(col.density_kgm3, rho, rtol=1e-9, atol=0)
    # a summer North Sea cast: light warm water over dense cold water
    assert 1022.0 < rho[0] < 1024.0 < 1026.0 < rho[-1] < 1028.0
    assert col.gravity_ms2 == pytest.approx(gsw.grav(LAT, 0), rel=1e-15)
    assert col.n_levels == 50 and "TEOS-10" in col.source


def _per_interval_bound(z_fine, f, z_levels):
    """max over each level interval of h^2/8 |f''|, f'' by central differences on the fine
    grid (only at points inside the interval: f may have kinks at the levels)."""
    d2 = np.full(f.shape, np.nan)
    dz = z_fine[1] - z_fine[0]
    d2[1:-1] = (f[2:] - 2 * f[1:-1] + f[:-2]) / dz**2
    interval = np.clip(np.searchsorted(z_levels, z_fine, side="right") - 1, 0,
                       z_levels.size - 2)
    inside = ((z_fine > z_levels[interval] + 1.5 * dz)
              & (z_fine < z_levels[interval + 1] - 1.5 * dz))
    h = np.diff(z_levels)
    bound = np.array([h[i] ** 2 / 8 * np.nanmax(np.abs(d2[inside & (interval == i)]))
                      for i in range(h.size)])
    return interval, bound


@pytest.mark.parametrize("truth", ["linear T/S", "smooth T/S"])
def test_interpolation_error_is_within_the_linear_interpolation_bound(truth):
    """Between levels ``at`` interpolates rho and p linearly. For a function f that is
    smooth on [z_i, z_i + h], the linear interpolant L through its end values satisfies
    |f - L| <= h^2/8 max|f''| (the remainder f''(xi)/2 (z - z_i)(z - z_i - h), whose
    product is at most h^2/4 in size). The truth is gsw on a 1 cm grid, from T/S
    interpolated linearly between the levels (smooth inside each interval) or from the
    smooth tanh profile itself; the bound takes f'' from finite differences of that truth.

    Measured at 4.08 m spacing through a 20 m thermocline (printed with ``-s``): density
    max 0.0095 kg/m^3 against linear T/S (bound 0.021; rho'' is nearly constant inside an
    interval, so the worst interval reaches 99.8 % of its own bound) and 0.128 kg/m^3
    against the smooth profile (bound 0.135, the thermocline's curvature); pressure
    against gsw.p_from_z max 0.103 Pa, 5e-8 relative at 200 m (p_from_z is nearly
    quadratic in z, so this equals its bound to 0.1 %).
    """
    col = WaterColumn.from_ts(DEPTHS, summer_t(DEPTHS), summer_sp(DEPTHS),
                              latitude_deg=LAT, longitude_deg=LON)
    z = np.linspace(0.0, 200.0, 20001)  # 1 cm
    if truth == "linear T/S":
        t = np.interp(z, DEPTHS, summer_t(DEPTHS))
        sp = np.interp(z, DEPTHS, summer_sp(DEPTHS))
    else:
        t, sp = summer_t(z), summer_sp(z)
    _, p_dbar, rho = teos10(z, t, sp)
    density, _, pressure = col.at(z)

    interval, bound = _per_interval_bound(z, rho, DEPTHS)
    error = np.abs(density - rho)
    worst = np.array([error[interval == i].max() for i in range(bound.size)])
    print(f"\n{truth}: density max error {error.max():.4g} kg/m^3 at "
          f"{z[np.argmax(error)]:.2f} m, bound {bound.max():.4g}")
    assert np.all(worst <= bound * 1.01 + 1e-9)
    assert error.max() > 0.1 * bound.max()  # the bound is not vacuous: errors approach it

    p = p_dbar * 1e4
    interval, bound = _per_interval_bound(z, p, DEPTHS)
    error = np.abs(pressure - p)
    worst = np.array([error[interval == i].max() for i in range(bound.size)])
    print(f"pressure max error {error.max():.4g} Pa, bound {bound.max():.4g} Pa")
    assert np.all(worst <= bound * 1.01 + 1e-6)


def test_from_density_pressure_is_the_hydrostatic_integral():
    """Uniform rho: p = rho g z (also above a first level at 5 m); rho = a + b z:
    p = g (a z + b z^2 / 2), which the trapezoids integrate exactly."""
    z = np.array([5.0, 7.5, 20.0, 100.0, 1000.0])
    col = WaterColumn.from_density(z, np.full(5, 1027.0), gravity_ms2=9.81)
    np.testing.assert_allclose(col.pressure_Pa, 1027.0 * 9.81 * z, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(col.temperature_C, np.full(5, 10.0))

    z = np.linspace(0.0, 300.0, 31) ** 1.3 / 300.0**0.3  # uneven spacing
    a, b = 1020.0, 0.02
    col = WaterColumn.from_density(z, a + b * z, latitude_deg=LAT)
    g = gsw.grav(LAT, 0)
    np.testing.assert_allclose(col.pressure_Pa, g * (a * z + b * z**2 / 2), rtol=1e-12, atol=0)
    assert col.gravity_ms2 == pytest.approx(g, rel=1e-15)
    # below the last level: the deepest density holds and the pressure goes on
    rho, _, p = col.at(400.0)
    assert rho == pytest.approx(a + b * 300.0, rel=1e-14)
    assert p == pytest.approx(g * (a * 300 + b * 300**2 / 2 + (a + b * 300) * 100), rel=1e-12)


def test_uniform_continues_hydrostatically():
    col = WaterColumn.uniform(1025.0, 12.0, gravity_ms2=9.8)
    rho, t, p = col.at(np.array([0.0, 1.0, 250.0]))
    np.testing.assert_allclose(p, 1025.0 * 9.8 * np.array([0.0, 1.0, 250.0]), rtol=1e-14, atol=0)
    np.testing.assert_array_equal(rho, 1025.0)
    np.testing.assert_array_equal(t, 12.0)
    scalar = col.at(100.0)
    assert all(isinstance(v, float) for v in scalar)
    assert scalar == (1025.0, 12.0, pytest.approx(1025.0 * 9.8 * 100.0, rel=1e-14))
    assert col.at(-0.5)[2] == pytest.approx(-1025.0 * 9.8 * 0.5)  # above the surface
    assert col.n_levels == 1


# ---- TOML tables and files ----

TS = {"depth_m": [0.0, 10.0, 25.0, 50.0], "temperature_C": [15.5, 15.0, 10.25, 8.0],
      "practical_salinity": [31.0, 31.5, 33.75, 34.5], "latitude_deg": LAT, "longitude_deg": LON}


def write_csv(path, columns):
    names = list(columns)
    rows = zip(*(columns[n] for n in names), strict=True)
    path.write_text("# a CTD cast\n" + ",".join(names) + "\n"
                    + "".join(",".join(repr(v) for v in row) + "\n" for row in rows))


def test_table_forms():
    col = WaterColumn.from_table({"density_kgm3": 1024.0, "temperature_C": 12.0})
    assert (col.n_levels, col.at(10.0)[0], col.at(10.0)[1]) == (1, 1024.0, 12.0)

    table = {"depth_m": [0.0, 10.0, 50.0], "density_kgm3": [1024.0, 1025.5, 1026.8],
             "latitude_deg": LAT}
    col = WaterColumn.from_table(table, where="scenario.toml: environment.water")
    np.testing.assert_array_equal(col.density_kgm3, table["density_kgm3"])
    assert col.pressure_Pa[1] == pytest.approx(gsw.grav(LAT, 0) * 10 * (1024 + 1025.5) / 2)
    assert col.source.startswith("scenario.toml: environment.water: density profile")

    col = WaterColumn.from_table(TS)
    _, p, rho = teos10(np.array(TS["depth_m"]), np.array(TS["temperature_C"]),
                       np.array(TS["practical_salinity"]))
    np.testing.assert_allclose(col.density_kgm3, rho, rtol=1e-12)
    sa = {**{k: v for k, v in TS.items() if k != "practical_salinity"},
          "absolute_salinity_gkg": list(gsw.SA_from_SP(TS["practical_salinity"], p, LON, LAT))}
    np.testing.assert_allclose(WaterColumn.from_table(sa).density_kgm3, rho, rtol=1e-12)


def test_csv_file_gives_the_inline_table(tmp_path):
    write_csv(tmp_path / "cast.csv", {k: TS[k] for k in ("depth_m", "temperature_C",
                                                         "practical_salinity")})
    from_file = WaterColumn.from_table({"file": "cast.csv", "latitude_deg": LAT,
                                        "longitude_deg": LON}, base_dir=tmp_path)
    inline = WaterColumn.from_table(TS)
    for name in ("depth_m", "density_kgm3", "temperature_C", "pressure_Pa"):
        np.testing.assert_array_equal(getattr(from_file, name), getattr(inline, name))
    assert "cast.csv" in from_file.source

    # a column hugsim does not read may hold anything; an absolute path needs no base_dir
    (tmp_path / "rho.csv").write_text("time,depth_m,density_kgm3\n"
                                      "2024-06-01T12:00Z,0,1024\n2024-06-01T12:01Z,10,1025\n")
    col = WaterColumn.from_table({"file": str(tmp_path / "rho.csv")})
    assert col.pressure_Pa[1] == pytest.approx(9.81 * 10 * 1024.5, rel=1e-14)
    with pytest.raises(EnvironmentConfigError, match=r"water\.bin_m: binning applies to netCDF"):
        WaterColumn.from_table({"file": str(tmp_path / "rho.csv"), "bin_m": 2.0})


def test_netcdf_ctd_cast_by_og1_names_and_by_standard_names(tmp_path):
    z, t, sp = (np.array(TS[k]) for k in ("depth_m", "temperature_C", "practical_salinity"))
    ds = xr.Dataset({"TEMP": ("DEPTH", t), "PSAL": ("DEPTH", sp),
                     "LATITUDE": LAT, "LONGITUDE": LON}, coords={"DEPTH": z})
    ds.to_netcdf(tmp_path / "cast.nc", engine="h5netcdf")
    col = WaterColumn.from_table({"file": "cast.nc"}, base_dir=tmp_path)
    np.testing.assert_array_equal(col.density_kgm3, WaterColumn.from_table(TS).density_kgm3)

    # other names, CF standard_names, depth from pressure (dbar), a netCDF-3 file
    p = gsw.p_from_z(-z, LAT)
    cf = xr.Dataset({"t": ("n", t, {"standard_name": "sea_water_temperature"}),
                     "s": ("n", sp, {"standard_name": "sea_water_practical_salinity"}),
                     "p": ("n", p, {"standard_name": "sea_water_pressure", "units": "dbar"}),
                     "lat": ((), LAT, {"standard_name": "latitude"}),
                     "lon": ((), LON, {"standard_name": "longitude"})})
    cf.to_netcdf(tmp_path / "cf.nc", engine="scipy")
    col = WaterColumn.from_table({"file": "cf.nc"}, base_dir=tmp_path)
    np.testing.assert_allclose(col.depth_m, z, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(col.density_kgm3, teos10(z, t, sp)[2], rtol=1e-12)
    # CF's strict name for sea (gauge) pressure, which hugsim's own files carry
    cf["p"].attrs["standard_name"] = "sea_water_pressure_due_to_sea_water"
    cf.to_netcdf(tmp_path / "cf2.nc", engine="scipy")
    strict = WaterColumn.from_table({"file": "cf2.nc"}, base_dir=tmp_path)
    np.testing.assert_array_equal(strict.depth_m, col.depth_m)


def test_og1_glider_dive_is_binned(tmp_path):
    """A dive and a climb (unsorted, repeated depths) with NaNs and a sample above the
    surface: sorted and averaged in 1 m bins, checked against a plain loop over bins."""
    down = np.arange(-0.3, 30.0, 0.37)
    depth = np.concatenate([down, down[::-1] + 0.11])
    rng = np.random.default_rng(1)
    temp = summer_t(depth) + rng.normal(0, 0.01, depth.size)
    psal = summer_sp(depth) + rng.normal(0, 0.01, depth.size)
    temp[[7, 40]] = np.nan
    depth[90] = np.nan
    lat = LAT + rng.normal(0, 0.001, depth.size)
    lat[3] = np.nan
    ds = xr.Dataset({v: ("N_MEASUREMENTS", a) for v, a in (
        ("DEPTH", depth), ("TEMP", temp), ("PSAL", psal), ("LATITUDE", lat),
        ("LONGITUDE", np.full(depth.size, LON)), ("TIME", np.arange(depth.size, dtype=float)))})
    ds.to_netcdf(tmp_path / "dive.nc", engine="h5netcdf")
    col = WaterColumn.from_table({"file": "dive.nc", "bin_m": 1.0}, base_dir=tmp_path)

    ok = np.isfinite(depth) & np.isfinite(temp) & (depth >= 0)
    bins = sorted(set(np.floor(depth[ok]).tolist()))
    expected = {k: np.array([a[ok][np.floor(depth[ok]) == b].mean() for b in bins])
                for k, a in (("z", depth), ("t", temp), ("s", psal))}
    assert col.n_levels == len(bins) == 30
    np.testing.assert_allclose(col.depth_m, expected["z"], rtol=1e-13)
    np.testing.assert_allclose(col.temperature_C, expected["t"], rtol=1e-13)
    _, _, rho = teos10(expected["z"], expected["t"], expected["s"])  # LAT: 1e-3 deg off
    np.testing.assert_allclose(col.density_kgm3, rho, rtol=1e-8)
    assert "averaged into 1 m bins" in col.source and f"{np.nanmean(lat):g} N" in col.source


# ---- bad inputs ----

def ts(**change):
    args = {"depth_m": [0.0, 10.0, 20.0], "temperature_C": [12.0, 11.0, 10.0],
            "salinity": [33.0, 34.0, 35.0], "latitude_deg": LAT, "longitude_deg": LON}
    args.update(change)
    depth, t, s = args.pop("depth_m"), args.pop("temperature_C"), args.pop("salinity")
    return lambda: WaterColumn.from_ts(depth, t, s, **args)


def dens(depth, rho, **kw):
    return lambda: WaterColumn.from_density(depth, rho, **kw)


def table(t, **kw):
    return lambda: WaterColumn.from_table(t, **kw)


RHO4 = [1025.0] * 4
BAD = [
    (dens([0, 10, 20, 20], RHO4), r"water\.depth_m: depths must increase strictly; "
                                  r"water\.depth_m\[3\] = 20\.0 follows 20\.0"),
    (dens([0, 10, 5, 20], RHO4), r"depth_m\[2\] = 5\.0 follows 10\.0"),
    (dens([-1, 10, 15, 20], RHO4), r"water\.depth_m\[0\] = -1\.0 is negative"),
    (ts(salinity=[35, 45, 35]),
     r"water\.practical_salinity\[1\] = 45\.0 is outside TEOS-10's range \(0 to 42\)"),
    (ts(salinity=[35, 35, 45], salinity_kind="absolute"),
     r"water\.absolute_salinity_gkg\[2\] = 45\.0 is outside .*0 to 42 g/kg"),
    (ts(salinity_kind="preactical"), r"salinity_kind = 'preactical' must be 'practical' or"),
    (ts(temperature_C=[60, 10, 10]), r"water\.temperature_C\[0\] = 60\.0 is outside .*-2\.5 "
                                     r"to 40 C"),
    (lambda: WaterColumn.uniform(10.0), r"water\.density_kgm3 = 10\.0 .*900 to 1100 kg/m\^3"),
    (dens([0, 10], [1025, 10]), r"water\.density_kgm3\[1\] = 10\.0 is outside the plausible "
                                r"range of sea water \(900 to 1100 kg/m\^3\)"),
    (dens([0, math.nan], [1025, 1025]), r"water\.depth_m\[1\] = nan is not a finite number"),
    (dens([0, 1], np.array([1025, np.inf])), r"water\.density_kgm3\[1\] = inf is not a finite"),
    (dens([0, "10"], [1025, 1025]), r"water\.depth_m\[1\] = '10' is not a finite number"),
    (dens([0, True], [1025, 1025]), r"water\.depth_m\[1\] = True is not a finite number"),
    (dens(np.array([0, 1]), np.array([1025, 1025]), temperature_C=np.array([True, False])),
     r"water\.temperature_C\[0\] = True is not a finite number"),
    (dens([0, 10**400], [1025, 1025]), r"water\.depth_m\[1\] = 1000.* is not a finite number"),
    (dens(5.0, [1025]), r"water\.depth_m = 5\.0 must be a list of numbers"),
    (dens(np.zeros((2, 2)), [1025]), r"water\.depth_m has shape \(2, 2\)"),
    (dens([], []), r"water\.depth_m has 0 values; 1 to 100000 levels"),
    (dens([0, 10, 20], [1025, 1026]),
     r"water\.density_kgm3 has 2 values but depth_m has 3; one value per level"),
    (dens(np.arange(MAX_LEVELS + 1.0), np.full(MAX_LEVELS + 1, 1025.0)),
     r"water\.depth_m has 100001 values; 1 to 100000 levels are allowed"),
    (dens([0, 1], [1025, 1025], gravity_ms2=-9.8), r"water\.gravity_ms2 = -9\.8 must be a "
                                                   r"positive"),
    (table({"density_kgm3": 1025.0, "salinty": 35.0}),
     r"water: unknown key 'salinty'; allowed: density_kgm3, temperature_C, depth_m"),
    (ts(latitude_deg=None), r"water\.latitude_deg is missing: TEOS-10 needs the position of "
                            r"the cast"),
    (table({k: v for k, v in TS.items() if k != "longitude_deg"}, where="s.toml: water"),
     r"s\.toml: water\.longitude_deg is missing: TEOS-10 needs the position"),
    (ts(latitude_deg=95.0), r"water\.latitude_deg = 95\.0 must be a number within \[-90, 90\]"),
    (ts(longitude_deg=400.0), r"water\.longitude_deg = 400\.0 .*\[-180, 360\] degrees"),
    (ts(latitude_deg="54N"), r"water\.latitude_deg = '54N' must be a number"),
    (table({"depth_m": [0.0, 1.0]}), r"water: needs density_kgm3, or depth_m with "
                                     r"density_kgm3 or with temperature_C and "
                                     r"practical_salinity/absolute_salinity_gkg, or file; "
                                     r"got depth_m"),
    (table({"density_kgm3": [1025.0, 1026.0]}), r"needs density_kgm3, or depth_m.*got "
                                                r"density_kgm3"),
    (table({"density_kgm3": 1025.0, "latitude_deg": 50.0}),
     r"water: latitude_deg does not belong to a uniform column"),
    (table({**TS, "absolute_salinity_gkg": [35.0] * 4}), r"practical_salinity or "
                                                         r"absolute_salinity_gkg, not both"),
    (table({"file": "x.csv", "depth_m": [0.0]}), r"water: depth_m cannot be given with file"),
    (table({"depth_m": [0, 10, 10], "density_kgm3": [1025] * 3}, where="scenario.toml: w"),
     r"scenario\.toml: w\.depth_m: depths must increase strictly"),
    (table([1, 2]), r"water = \[1, 2\] must be a table"),
    (lambda: WaterColumn(np.array([0.0, 1.0]), np.full(2, 1025.0), np.full(2, 10.0),
                         np.array([10.0, 5.0]), "x"),
     r"water\.pressure_Pa\[1\] = 5\.0 is below 10\.0 one level up"),
]


@pytest.mark.parametrize(("make", "message"), BAD)
def test_bad_inputs_name_field_value_and_what_is_allowed(make, message):
    with pytest.raises(EnvironmentConfigError, match=message):
        make()


@pytest.fixture
def files(tmp_path):
    write_csv(tmp_path / "nosal.csv", {"depth_m": [0.0, 1.0], "temperature_C": [10.0, 9.0]})
    (tmp_path / "cell.csv").write_text("depth_m,density_kgm3\n0,1025\n1,heavy\n")
    (tmp_path / "both.csv").write_text("depth_m,density_kgm3,practical_salinity\n0,1025,35\n")
    (tmp_path / "short.csv").write_text("station,depth_m,density_kgm3\nA,0,1025\nB,1\n")
    xr.Dataset({"TEMP": ("DEPTH", [10.0, 9.0])}, coords={"DEPTH": [0.0, 1.0]}).to_netcdf(
        tmp_path / "nosal.nc", engine="h5netcdf")
    xr.Dataset({"TEMP": ("n", [10.0, 9.0]), "PSAL": ("n", [35.0, 35.0])}).to_netcdf(
        tmp_path / "nodepth.nc", engine="h5netcdf")
    (tmp_path / "junk.nc").write_bytes(b"\x89HDF not really")
    (tmp_path / "cast.xlsx").write_bytes(b"")
    return tmp_path


@pytest.mark.parametrize(("name", "message"), [
    ("nosal.csv", r"nosal\.csv: needs the columns depth_m and density_kgm3, or depth_m, "
                  r"temperature_C and .*; columns found: depth_m, temperature_C"),
    ("cell.csv", r"cell\.csv: line 3, column density_kgm3: 'heavy' is not a number"),
    ("both.csv", r"both\.csv: give one of the columns density_kgm3, practical_salinity"),
    ("short.csv", r"short\.csv: line 3 has 2 fields, the header 3"),
    ("nosal.nc", r"nosal\.nc: no TEMP and PSAL .* nor DENSITY; variables found: TEMP, DEPTH"),
    ("nodepth.nc", r"nodepth\.nc: no DEPTH or PRES .*; variables found: TEMP, PSAL"),
    ("junk.nc", r"junk\.nc: not a readable netCDF file"),
    ("cast.xlsx", r"water\.file = 'cast\.xlsx': unknown kind of file '\.xlsx'; allowed: \.csv"),
])
def test_bad_files_name_the_file_and_the_problem(files, name, message):
    with pytest.raises(EnvironmentConfigError, match=message):
        WaterColumn.from_table({"file": name, "latitude_deg": LAT, "longitude_deg": LON},
                               base_dir=files)


def test_missing_file_names_the_path(tmp_path):
    with pytest.raises(MissingFileError, match=r"water column file not found: .*absent\.nc"):
        WaterColumn.from_table({"file": "absent.nc"}, base_dir=tmp_path)


def test_arrays_are_read_only_copies():
    depth = np.array([0.0, 10.0, 20.0])
    col = WaterColumn.from_density(depth, [1025.0, 1026.0, 1027.0])
    for name in ("depth_m", "density_kgm3", "temperature_C", "pressure_Pa"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(col, name)[0] = 1.0
    depth[1] = 15.0  # the caller's array stays theirs
    assert col.depth_m[1] == 10.0
    with pytest.raises(AttributeError):
        col.source = "elsewhere"


@pytest.mark.parametrize("variable, units", [("DEPTH", "fathom"), ("TEMP", "K"),
                                             ("PSAL", "g/kg"), ("PRES", "psi")])
def test_a_cast_in_units_hugsim_does_not_know_is_refused_by_name(tmp_path, variable, units):
    """The flight reader's one units table (hugsim.units) checks every cast variable: a
    depth in fathoms was read as metres."""
    z, t, sp = (np.array(TS[k]) for k in ("depth_m", "temperature_C", "practical_salinity"))
    depth = "PRES" if variable == "PRES" else "DEPTH"
    ds = xr.Dataset({"TEMP": ("n", t), "PSAL": ("n", sp), depth: ("n", z),
                     "LATITUDE": LAT, "LONGITUDE": LON})
    ds[variable].attrs["units"] = units
    ds.to_netcdf(tmp_path / "cast.nc", engine="h5netcdf")
    with pytest.raises(EnvironmentConfigError, match=rf"cast\.nc: {variable} has units "
                                                     rf"'{units}'; allowed for"):
        WaterColumn.from_table({"file": "cast.nc"}, base_dir=tmp_path)
