"""The ``hugsim`` command line: thin wrappers over the public API.

    hugsim run SCENARIO [options]        run a scenario, write results/<scenario>/
    hugsim scenarios                     list the built-in scenarios
    hugsim vehicle list                  list the built-in vehicle presets
    hugsim vehicle show NAME_OR_FILE     print a vehicle's parameters and checks
    hugsim vehicle validate NAME_OR_FILE report physical-consistency findings
    hugsim trim CASE [options]           find an operating point (glide, level, straight,
                                         spiral)
    hugsim linearize SCENARIO_OR_VEHICLE --at ...   linear model, modes and stability
    hugsim sweep CONFIG [-o OUT.nc]      an ensemble of runs (grid or Monte Carlo)
    hugsim calibrate CONFIG [-o OUT.toml] fit vehicle parameters to targets
    hugsim mission FILE_OR_NAME [-o DIR] fly a mission, write results/<mission>/
    hugsim mission --list                list the built-in missions
    hugsim identify CONFIG [-o OUT.toml] fit a vehicle to real dives (Slocum, OG1)
    hugsim export og1 RUN_DIR [-o OUT]   a run or mission as an OceanGliders OG1.0 file
    hugsim copy KIND NAME [-o PATH]      copy a built-in file (vehicle, scenario, ...) to
                                         edit it

Exit status: 0 success; 1 the result is not valid (the run diverged or ran out of its step
or time budget, or the vehicle is physically inconsistent; its data are still written,
marked so) or a vehicle failed validation; 2 bad input (unknown name, bad file,
out-of-limit command, an output path that holds what hugsim did not write); 3 an internal
error (a bug: please report it with the traceback); 130 interrupted (Ctrl-C). See
docs/reliability.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import math
import os
import sys
import traceback
import warnings
from pathlib import Path

from ._version import __version__
from .errors import UserError
from .files import BUILTIN_FOLDERS, copy_builtin
from .model import MODEL_KINDS
from .outputs import check_output_file, file_name_part, result_directory
from .params import (
    UnphysicalVehicleWarning,
    VehicleFileError,
    load_vehicle,
    preset_names,
    validate_vehicle,
)
from .params.describe import describe_vehicle
from .params.vehicle import CORIOLIS_CHOICES
from .scenario import environment_argument, load_scenario, run_scenario, scenario_names
from .simulate import METHODS

EXIT_OK, EXIT_DIVERGED, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 1, 2, 3
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report it
# bad input is the library's own UserError (every file, option and path error derives from
# it); anything else is a bug in hugsim, reported with its traceback
_USER_ERRORS = (UserError,)


class _HelpWithDefaults(argparse.RawDescriptionHelpFormatter):
    """--help shows each option's default where it has one worth saying (not None or
    false: those mean "the file's own value" or "off")."""

    def _get_help_string(self, action):
        text = action.help or ""
        quiet = action.default is None or action.default is False \
            or action.default is argparse.SUPPRESS  # (0 == False: compare by identity)
        if quiet or "default" in text or not action.option_strings:
            return text  # (a text that says "default" says it in its own words)
            return text
        return f"{text} (default: %(default)s)"


# every parser, subcommands included, formats its help so
_Parser = functools.partial(argparse.ArgumentParser, formatter_class=_HelpWithDefaults)


def _parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="hugsim",
        description="Simulate hybrid underwater gliders (6-DOF and longitudinal models after "
                    "Latifah et al. 2023).",
        formatter_class=_HelpWithDefaults,
        epilog="Example: hugsim run paper-thruster   (writes results/paper-thruster/)\n\n"
               "Exit status: 0 success, 1 diverged (data written, marked invalid), 2 bad "
               "input or output path,\n3 internal error (a bug), 130 interrupted. hugsim "
               "never replaces files it did not write\n(docs/reliability.md).")
    top.add_argument("--version", action="version", version=f"hugsim {__version__}")
    sub = top.add_subparsers(dest="command", required=True, metavar="COMMAND",
                             parser_class=_Parser)

    run = sub.add_parser(
        "run", help="run a scenario and write netCDF, CSV, summary.json and figures",
        description="Run a built-in scenario or a scenario TOML file. Writes "
                    "results/<scenario>/ (or results/<scenario>_<vehicle>/ when --vehicle "
                    "differs from the scenario's): run.nc, run.csv, summary.json and PNG "
                    "figures. Exits 1 if the run diverges (data up to the divergence are "
                    "still written and marked invalid).")
    run.add_argument("scenario", help=f"built-in name ({', '.join(scenario_names())}) or a "
                                      "path to a scenario .toml file")
    run.add_argument("--vehicle", help=f"preset ({', '.join(preset_names())}) or a vehicle "
                                       ".toml file, instead of the scenario's vehicle")
    run.add_argument("--model", choices=MODEL_KINDS, help="model instead of the scenario's")
    run.add_argument("--duration", type=_positive_arg, metavar="SECONDS", help="run length [s]")
    run.add_argument("--dt", type=_positive_arg, metavar="SECONDS",
                     help="output grid spacing [s]")
    run.add_argument("--method", choices=sorted(METHODS) + ["RK4"],
                     help="integration method: a scipy solve_ivp method, or RK4 (fixed step "
                          "--max-step, compiled backend)")
    run.add_argument("--max-step", type=_positive_arg, metavar="SECONDS",
                     help="largest step [s] (the fixed step of RK4)")
    run.add_argument("--backend", choices=("auto", "compiled", "scipy"), default="auto",
                     help="integration path: compiled (the whole run in numba; RK45 only), "
                          "scipy (scipy's solver over the compiled right-hand side), or auto "
                          "(compiled when the method is RK45; default)")
    run.add_argument("--rtol", type=_positive_arg, help="relative tolerance")
    run.add_argument("--atol", type=_positive_arg, help="absolute tolerance")
    run.add_argument("--allow-unphysical", action="store_true",
                     help="accept a physically inconsistent vehicle such as "
                          "latifah2023-printed (its findings are printed as warnings)")
    run.add_argument("--signs", choices=CORIOLIS_CHOICES,
                     help="sign structure of the Coriolis and restoring terms: Newton's "
                          "(fossen) or as printed in the paper's eq. 13 (needs "
                          "--allow-unphysical)")
    run.add_argument("--actuators", action="store_true", default=None,
                     help="actuator dynamics: lags, rate limits and saturation of the "
                          "vehicle's [actuators] table, the actuators starting at zero "
                          "(default: the scenario's actuators, else instantaneous)")
    run.add_argument("--free-surface", action="store_true", default=None,
                     help="buoyancy falls as the hull breaks the surface, so a buoyant "
                          "vehicle floats (default: the scenario's free_surface, else deep "
                          "water everywhere)")
    run.add_argument("--current", type=_current_arg, metavar="N,E,D",
                     help="a constant ocean current (north, east, down) [m/s]: the vehicle "
                          "moves with the water, u, v, w are through the water (default: "
                          "the scenario's current_ms, else still water)")
    run.add_argument("--environment", metavar="FILE_OR_NAME",
                     help="the sea to run in instead of the scenario's: an environment file "
                          "(a water column and/or a current table over depth and time) or a "
                          "built-in one (subtropical-summer, subtropical-summer-sheared, "
                          "north-sea-summer); see docs/environment.md")
    run.add_argument("-o", "--output-dir", type=Path, metavar="DIR",
                     help="directory to write (default results/<scenario>[_<vehicle>]); an "
                          "existing one is replaced only if it is an unchanged hugsim result")
    run.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    _figure_options(run)
    _format_option(run, "scenario")

    sub.add_parser("scenarios", help="list the built-in scenarios",
                   description="List the built-in scenarios with their vehicle and model.")

    veh = sub.add_parser("vehicle", help="list, show or validate vehicles",
                         description="Inspect vehicle presets and files.")
    vsub = veh.add_subparsers(dest="action", required=True, metavar="ACTION",
                              parser_class=_Parser)
    vsub.add_parser("list", help="list the built-in presets",
                    description="List the built-in vehicle presets.")
    show = vsub.add_parser("show", help="print a vehicle's parameters and checks",
                           description="Print a vehicle's parameters, derived quantities "
                                       "(weight, buoyancy, mass-matrix eigenvalues, limits) "
                                       "and physical-consistency findings.")
    show.add_argument("vehicle", help="preset name or vehicle .toml file")
    val = vsub.add_parser("validate", help="check a vehicle for physical consistency",
                          description="Report every physical-consistency finding; exit 1 if "
                                      "there is any.")
    val.add_argument("vehicle", help="preset name or vehicle .toml file")

    trim = sub.add_parser(
        "trim", help="find a steady-flight operating point",
        description="Solve f(x, u) = 0 for a steady flight condition and print it. Cases: "
                    "glide (solves pitch, angle of attack, buoyancy change and moving-mass "
                    "shift for a glide angle and speed), level (thrust and elevator or mass "
                    "shift for a speed), straight (the steady flight that fixed inputs give), "
                    "spiral (6-DOF turn for a rudder angle or turn rate). An infeasible "
                    "request exits 2 naming the limit and by how much.")
    trim.add_argument("case", choices=TRIM_CASES)
    _add_trim_options(trim)
    trim.add_argument("--json", type=Path, metavar="FILE",
                      help="also write the point as JSON (checked before the trim; an "
                           "existing file is replaced only if hugsim wrote it as a trim "
                           "point and it is unchanged)")
    _force_option(trim)

    lin = sub.add_parser(
        "linearize", help="linearize about an operating point: modes and stability",
        description="Linearize the model about an operating point by central differences and "
                    "print the eigenvalues with natural frequency, damping ratio, time "
                    "constant, the states that take part, and a stability verdict.")
    lin.add_argument("target", help="a scenario (its vehicle and model; operating point: the "
                                    "steady straight flight its inputs at t = 0 lead to) or a "
                                    "vehicle preset/file")
    lin.add_argument("--at", metavar="POINT",
                     help="operating point: level:SPEED, glide:ANGLE_DEG:SPEED, straight, or "
                          "spiral:RUDDER_DEG (default for a scenario: straight; required "
                          "for a vehicle)")
    lin.add_argument("--model", choices=MODEL_KINDS, help="model (default: the scenario's, or "
                                                          "longitudinal)")
    lin.add_argument("--allow-unphysical", action="store_true",
                     help="accept a physically inconsistent vehicle")
    lin.add_argument("--actuators", action="store_true", default=None,
                     help="include the actuator dynamics (the lags of the vehicle's "
                          "[actuators] table): one more state per actuator, the inputs "
                          "become commands (default: the scenario's actuators, else off)")
    lin.add_argument("--save", type=Path, metavar="FILE",
                     help="write A, B, C, D with names and units (.npz, .json or .mat; "
                          "checked before the linearization; an existing file is replaced "
                          "only if hugsim wrote it as a linear model and it is unchanged)")
    _force_option(lin)
    lin.add_argument("--validity", action="store_true",
                     help="also print the linear range: for each input, the largest step "
                          "(%% of its travel) for which the linear and nonlinear step "
                          "responses of each state agree (simulates the nonlinear model)")
    lin.add_argument("--validity-tolerance", type=float, default=2.0, metavar="PCT",
                     help="agreement for --validity: max |y_lin - y_nl| / max |y_nl| in %% "
                          "(default 2)")
    lin.add_argument("--validity-horizon", type=float, default=200.0, metavar="S",
                     help="length of the step responses for --validity [s] (default 200)")
    for flag, meta, what in (("--buoyancy", "N", "buoyancy change [N]"),
                             ("--mass-shift", "M", "moving-mass shift [m]"),
                             ("--thrust", "FRACTION", "thrust fraction"),
                             ("--elevator", "DEG", "elevator [deg]")):
        lin.add_argument(flag, type=float, metavar=meta,
                         help=f"fixed {what} for --at straight or spiral (default: the "
                              "scenario's value at t = 0, or 0)")
    sweep = sub.add_parser(
        "sweep", help="run an ensemble (parameter grid or Monte Carlo) from a TOML config",
        description="Run many simulations of one scenario with varied vehicle parameters "
                    "([grid] and/or [random] tables; see docs/ensembles.md) and write one "
                    "netCDF Dataset with a run dimension. Diverged, invalid and failed runs "
                    "are recorded with their reasons, not fatal; a worker process that dies "
                    "has its runs run again. Ctrl-C writes the runs finished so far to "
                    "OUT.incomplete.nc (attribute complete = 0) and exits 130.")
    sweep.add_argument("config", type=Path, help="sweep .toml file")

    cal = sub.add_parser(
        "calibrate", help="fit bounded vehicle parameters to targets and write a preset",
        description="Fit the [free] vehicle parameters of a calibration file, within their "
                    "bounds, to its [[target]] metrics or time series by weighted least "
                    "squares; print the fitted values, standard errors, correlations, "
                    "residuals and active bounds, and write the calibrated vehicle file with "
                    "a provenance header. Exits 1 if the fit did not converge. See "
                    "docs/reproduction.md.")
    cal.add_argument("config", type=Path, help="calibration .toml file, or a built-in "
                     "one by name (hug-paper-calibrated: how that preset was made)")
    cal.add_argument("-o", "--output", type=Path, metavar="OUT.toml",
                     help="vehicle file to write (default results/<name>.toml); an existing "
                          "file is replaced only if hugsim calibrate wrote it and it is "
                          "unchanged")
    _force_option(cal)
    sweep.add_argument("-o", "--output", type=Path, metavar="OUT.nc",
                       help="netCDF file to write (default results/<config name>.nc); an "
                            "existing file (and figure) is replaced only if hugsim sweep "
                            "wrote it and it is unchanged")
    _force_option(sweep)
    sweep.add_argument("--no-figure", action="store_true",
                       help="skip the figure (OUT.png: the metrics against the varied "
                            "parameters, or their histograms)")
    _figure_options(sweep)

    mis = sub.add_parser(
        "mission", help="fly a mission (glide yo-yos, propelled legs, surfacing) and write "
                        "its results",
        formatter_class=_HelpWithDefaults,
        description=MISSION_DESCRIPTION,
        epilog="Examples: hugsim mission --list;  hugsim mission hug-survey   (writes "
               "results/hug-survey/)")
    mis.add_argument("mission", nargs="?", metavar="FILE_OR_NAME",
                     help="built-in mission name (see --list) or a path to a mission .toml "
                          "file")
    mis.add_argument("-o", "--output-dir", type=Path, metavar="OUTDIR",
                     help="directory to write (default results/<mission name>); an existing "
                          "one is replaced only if it is an unchanged hugsim result")
    mis.add_argument("--no-figures", action="store_true",
                     help="skip the PNG figures (mission.png and the run figures)")
    _figure_options(mis)
    _format_option(mis, "mission")
    mis.add_argument("--current", type=_current_arg, metavar="N,E,D",
                     help="a constant ocean current (north, east, down) [m/s] instead of the "
                          "mission file's current_ms")
    mis.add_argument("--environment", metavar="FILE_OR_NAME",
                     help="the sea instead of the mission file's environment: an environment "
                          "file or a built-in one (see hugsim run --help, docs/environment.md)")
    mis.add_argument("--ballast-depth", type=_positive_arg, metavar="M",
                     help="ballast the vehicle neutral at this depth [m] in the environment's "
                          "water instead of the mission file's ballast_depth_m")
    mis.add_argument("--list", action="store_true",
                     help="list the built-in missions and exit")
    mis.add_argument("--allow-unphysical", action="store_true",
                     help="accept a physically inconsistent vehicle (its findings are printed "
                          "as warnings)")
    idf = sub.add_parser(
        "identify", help="fit a vehicle's flight parameters to real dives (Slocum or OG1 "
                         "data) and write it as a preset",
        formatter_class=_HelpWithDefaults,
        description="Read the flight of an identification file (a Slocum .dbd/.ebd pair "
                    "through dbdreader, pip install 'hugsim[slocum]', or an OG1 file), "
                    "fit its stages' free parameters on the training part (depth rate or "
                    "pitch, by a steady or a dynamic model), score them on the held-out "
                    "part and write the fitted vehicle with its provenance; see "
                    "docs/real-data.md.",
        epilog="Example: hugsim identify examples/identify-amadeus.toml")
    idf.add_argument("config", type=Path, help="identification .toml file")
    idf.add_argument("-o", "--output", type=Path, metavar="VEHICLE.toml", default=None,
                     help="vehicle file to write (default NAME.toml beside the config); an "
                          "existing file is replaced only if hugsim identify wrote it and it "
                          "is unchanged")
    _force_option(idf)
    cp = sub.add_parser(
        "copy", help="copy a built-in vehicle, scenario, mission, environment or "
                     "calibration file to edit it",
        formatter_class=_HelpWithDefaults,
        description="Write a built-in file unchanged (its comments and sources with it) "
                    "into the current folder, or to -o, to start your own from it; "
                    "hugsim takes the copy's path wherever it takes the built-in's name. "
                    "An existing file is replaced only if it is an earlier, unedited copy "
                    "(or with --force).",
        epilog="Example: hugsim copy vehicle hug-consistent -o my-glider.toml")
    cp.add_argument("kind", choices=tuple(BUILTIN_FOLDERS), help="the kind of file")
    cp.add_argument("name", help="the built-in's name (see hugsim vehicle list, hugsim "
                                 "scenarios, hugsim mission --list)")
    cp.add_argument("-o", "--output", type=Path, metavar="PATH", default=None,
                    help="file or folder to write (default: ./NAME.toml)")
    _force_option(cp)
    exp = sub.add_parser(
        "export", help="write a run or mission in a glider community format (OG1.0)",
        formatter_class=_HelpWithDefaults,
        description="Export the results of `hugsim run` or `hugsim mission` (the folder, "
                    "or its run.nc) as an OceanGliders OG1.0 netCDF file (the format of "
                    "pyglider, glidertools and the glider data centres), marked as "
                    "simulated; see docs/formats.md.")
    exp.add_argument("format", choices=("og1",), help="the format: og1 (OceanGliders 1.0)")
    exp.add_argument("source", type=Path, metavar="RUN_DIR_OR_NC",
                     help="a folder written by hugsim run or hugsim mission, or its run.nc")
    exp.add_argument("-o", "--output", type=Path, metavar="OUT.nc", default=None,
                     help="file to write (default: the OG1 name <id>.nc in the current "
                          "folder, the id made a safe file name); an existing file is "
                          "replaced only if hugsim exported it and it is unchanged (a "
                          "default name: only if exported from the same run file)")
    _force_option(exp)
    exp.add_argument("--start-time", metavar="ISO8601",
                     help="UTC start time (e.g. 2025-06-15T12:00:00Z) of a run without one")
    exp.add_argument("--start-latitude", type=float, metavar="DEG",
                     help="start latitude [deg north] of a run without a position")
    exp.add_argument("--start-longitude", type=float, metavar="DEG",
                     help="start longitude [deg east] of a run without a position")
    return top


MISSION_DESCRIPTION = """\
Fly a mission and write OUTDIR (default results/<mission name>/): run.nc and run.csv
(the run, with per-sample leg and phase), summary.json (the run's summary plus "legs":
each leg's times, energy per consumer and checks), mission.png (depth coloured by phase
and cumulative energy, against distance) and the run figures. Prints a table of the legs
and the totals. Exits 1 if the run diverges (the data up to the divergence are still
written, marked invalid) and 2 for a bad mission file (nothing is written).

A mission file is TOML: name, vehicle (a preset or a vehicle .toml path), model
(longitudinal or 6dof), sample_s (period of the mission logic and autopilots [s]),
max_duration_s (safety stop [s]), seafloor_depth_m (sea floor [m], optional), an [initial]
table (depth_m, speed_ms, heading_deg) and [[legs]] flown in order, each with a mode:
  glide      yoyos between top_depth_m and bottom_depth_m at +-glide_angle_deg and
             speed_ms (optional min_altitude_m, duration_s)
  propelled  level flight at depth_m and speed_ms (heading_deg in 6dof) until
             distance_m, duration_s or min_altitude_m
  surface    rise to surface_depth_m (default 0.5 m) and stay there duration_s
  drift      unpowered (bladder and moving mass held) for duration_s or until depth_m
Every key is checked: an error names the file, the leg and the field. See
docs/missions.md, and the built-in missions (hugsim mission --list)."""


TRIM_CASES = ("glide", "level", "straight", "spiral")


def _positive_arg(text: str) -> float:
    """A command-line number > 0 and finite (argparse names the option in its error)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a finite number > 0")
    return value


def _figure_options(parser) -> None:
    from .outputs import FIGURE_DPI, FIGURE_FORMATS
    parser.add_argument("--figure-format", choices=FIGURE_FORMATS, default="png",
                        help="file format of the figures (sized for a journal column)")
    parser.add_argument("--dpi", type=_positive_arg, default=FIGURE_DPI,
                        help="resolution of PNG figures [dots per inch]")


def _format_option(parser, what: str) -> None:
    parser.add_argument("--format", choices=("cf", "og1"), default="cf",
                        help="cf: run.nc (CF-1.10, ACDD-1.3) and the other files; og1: "
                             "also og1.nc, the run as an OceanGliders OG1.0 file (needs the "
                             f"{what}'s start_time, start_latitude_deg and "
                             "start_longitude_deg; see hugsim export)")


def _force_option(parser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="replace an existing output file even if hugsim did not write "
                             "it or it was changed since (never a folder or a link)")


def _og1_place_check(place, where: str) -> None:
    """--format og1 needs a dated, located run: say so before the run, not after."""
    missing = [k for k, ok in (("start_time", place.dated),
                               ("start_latitude_deg and start_longitude_deg", place.located))
               if not ok]
    if missing:
        raise UserError(f"--format og1: {where} has no {' and no '.join(missing)}; an OG1 "
                        "file needs a time and a position (set them in the file, or write "
                        "the run and use hugsim export og1 --start-time ... "
                        "--start-latitude ... --start-longitude ...)")


def _write_og1(result, staged: Path) -> None:
    from .export import og1_of_run
    from .flightdata import og1_to_netcdf
    og1_to_netcdf(og1_of_run(result.to_xarray()), staged / "og1.nc")


def _current_arg(text: str) -> tuple[float, float, float]:
    from .model import check_current
    try:
        return check_current(text.split(","), "6dof")  # the model checks the plane
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: give three numbers north,east,down in "
                                         "m/s, e.g. 0.2,0,0") from None


def _add_trim_options(p) -> None:
    p.add_argument("--vehicle", default="hug-consistent",
                   help="preset or vehicle .toml file (default hug-consistent)")
    p.add_argument("--model", choices=MODEL_KINDS, default=None,
                   help="model (default longitudinal; spiral: 6dof)")
    p.add_argument("--allow-unphysical", action="store_true",
                   help="accept a physically inconsistent vehicle")
    p.add_argument("--actuators", action="store_true",
                   help="with actuator dynamics: each actuator is a state, resting at its "
                        "command")
    p.add_argument("--glide-angle", type=float, metavar="DEG",
                   help="glide: flight-path angle [deg], negative diving")
    p.add_argument("--speed", type=float, metavar="MS", help="glide, level: speed [m/s]")
    p.add_argument("--pitch-control", choices=("elevator", "mass_shift"), default="elevator",
                   help="level: the input that trims pitch (default elevator)")
    p.add_argument("--rudder", type=float, metavar="DEG", help="spiral: rudder angle [deg]")
    p.add_argument("--mass-roll", type=float, metavar="DEG",
                   help="spiral: roll angle gamma of the moving mass [deg] (positive: the "
                        "mass to port)")
    p.add_argument("--turn-rate", type=float, metavar="DEGS",
                   help="spiral: turn rate [deg/s] (solves the --steer-with input)")
    p.add_argument("--steer-with", choices=("rudder", "mass_roll"), default="rudder",
                   help="spiral with --turn-rate: the input that steers (default rudder)")
    p.add_argument("--buoyancy", type=float, default=0.0, metavar="N",
                   help="fixed buoyancy change [N] (level, straight, spiral)")
    p.add_argument("--mass-shift", type=float, default=0.0, metavar="M",
                   help="fixed moving-mass shift [m] (level, straight, spiral)")
    p.add_argument("--thrust", type=float, default=0.0, metavar="FRACTION",
                   help="fixed thrust fraction (glide: thrust-assisted; straight, spiral)")
    p.add_argument("--elevator", type=float, default=0.0, metavar="DEG",
                   help="fixed elevator [deg] (glide, straight, spiral)")


# the commands that integrate, and so compile the kernels when numba's cache is empty
_COMPILING_COMMANDS = ("run", "trim", "linearize", "mission", "calibrate", "sweep",
                       "identify")


def kernels_compiled() -> bool:
    """Whether numba's cache holds compiled kernels for these sources (index files in
    :data:`hugsim.core.KERNEL_CACHE_DIR`)."""
    from . import core
    return any(Path(core.KERNEL_CACHE_DIR).rglob("*.nbi"))


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hugsim`` console script."""
    args = _parser().parse_args(argv)
    if args.command in _COMPILING_COMMANDS and not kernels_compiled():
        # measured on 2 cores: 35-40 s quiet, 77 s beside a test suite, 2 min reported
        print("hugsim: compiling the kernels (first run after installing: about half a "
              "minute on 2 quiet cores, up to a few minutes on a loaded machine; later "
              "runs load them in about a second)", file=sys.stderr)
    try:
        if args.command == "run":
            return _run(args)
        if args.command == "scenarios":
            return _scenarios()
        if args.command == "trim":
            return _trim_command(args)
        if args.command == "linearize":
            return _linearize_command(args)
        if args.command == "mission":
            return _mission_command(args)
        if args.command == "calibrate":
            from .calibrate import calibrate_to_file
            result, out = calibrate_to_file(args.config, args.output, force=args.force)
            print(result.report())
            print(f"wrote {out}")
            return EXIT_OK if result.success else EXIT_DIVERGED
        if args.command == "identify":
            from .identify import identify_to_file
            run, out = identify_to_file(args.config, args.output, force=args.force)
            print(run.report())
            print(f"wrote {out}")
            return EXIT_OK
        if args.command == "copy":
            path = copy_builtin(args.kind, args.name, args.output, force=args.force)
            print(f"{path}: the built-in {args.kind} {args.name}, to edit")
            return EXIT_OK
        if args.command == "export":
            from .export import export_og1
            out = export_og1(args.source, args.output, start_time=args.start_time,
                             latitude_deg=args.start_latitude,
                             longitude_deg=args.start_longitude, force=args.force)
            print(f"wrote {out}")
            return EXIT_OK
        if args.command == "sweep":
            from .ensemble import run_sweep_cli
            out = args.output or Path("results") / f"{args.config.stem}.nc"
            print(run_sweep_cli(args.config, out, dpi=args.dpi, force=args.force,
                                figure_format=None if args.no_figure else args.figure_format))
            return EXIT_OK
        return _vehicle(args)
    except _USER_ERRORS as exc:
        print(f"hugsim: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError as exc:  # a request within the limits that the machine cannot hold
        print(f"hugsim: error: not enough memory: {exc or 'an allocation failed'}"
              f"{_available_memory()}; ask for less (a coarser --dt, a shorter run, fewer "
              "runs) or keep the limits' defaults (docs/reliability.md)", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt as exc:
        from .ensemble import EnsembleInterrupted
        print(f"hugsim: {exc}" if isinstance(exc, EnsembleInterrupted) else
              "hugsim: interrupted (Ctrl-C); nothing was written for the unfinished job",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:  # `hugsim ... | head`: the reader left; not an error of ours
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except Exception:
        traceback.print_exc()
        print("hugsim: internal error (a bug in hugsim; please report it with the traceback "
              "above)", file=sys.stderr)
        return EXIT_INTERNAL


def _available_memory() -> str:
    """" (this machine has N GiB of memory free)" where the system says (POSIX), else
    nothing."""
    try:
        free = os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return ""
    return f" (this machine has {free / 2**30:.3g} GiB of memory free)"


def _run(args) -> int:
    scenario = load_scenario(args.scenario)
    changes = {k: v for k, v in (("method", args.method), ("rtol", args.rtol),
                                 ("atol", args.atol), ("max_step_s", args.max_step))
               if v is not None}
    if changes:
        scenario = dataclasses.replace(scenario,
                                       solver=dataclasses.replace(scenario.solver, **changes))
    if args.dt is not None:
        scenario = dataclasses.replace(scenario,
                                       output=dataclasses.replace(scenario.output, dt_s=args.dt))
    _check_command_line(scenario, args)
    if args.format == "og1":
        _og1_place_check(scenario.place, f"scenario {scenario.name}")
    own_vehicle = args.vehicle is None or args.vehicle == scenario.vehicle
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnphysicalVehicleWarning)
        vehicle = load_vehicle(scenario.vehicle if own_vehicle else args.vehicle,
                               allow_unphysical=args.allow_unphysical)
    if args.output_dir is not None:
        out = args.output_dir
    else:
        tag = file_name_part(vehicle.name)
        out = Path("results") / (scenario.name if own_vehicle else f"{scenario.name}_{tag}")
    with result_directory(out, kind="run") as staged:
        with warnings.catch_warnings(record=True) as more:
            warnings.simplefilter("always", UnphysicalVehicleWarning)
            result = run_scenario(scenario, vehicle=vehicle, kind=args.model,
                                  duration_s=args.duration,
                                  allow_unphysical=args.allow_unphysical, signs=args.signs,
                                  backend=args.backend, actuators=args.actuators,
                                  free_surface=args.free_surface, current_ms=args.current,
                                  environment=args.environment)
        opts = result.scenario.output
        result.write_files(staged, netcdf=opts.netcdf, csv=opts.csv,
                           figures=opts.figures and not args.no_figures,
                           figure_format=args.figure_format, dpi=args.dpi)
        if args.format == "og1":
            _write_og1(result, staged)
    for w in [*caught, *more]:
        print(f"hugsim: warning: {w.message}", file=sys.stderr)
    above = result.height_above_surface_m
    if above > 0.0:
        print(f"hugsim: note: the vehicle rose {above:.2f} m above the sea surface: this run "
              "has no free surface (deep water everywhere, as in the paper); "
              "`--free-surface` (free_surface = true) makes a buoyant vehicle float",
              file=sys.stderr)
    print(result.report([("files", f"{out}/ ({', '.join(_listing(out))})")]))
    return _invalid_exit(result, out)


# the scenario fields `hugsim run` options set
_RUN_FLAGS = {"solver.method": "method", "solver.rtol": "rtol", "solver.atol": "atol",
              "solver.max_step_s": "max_step", "output.dt_s": "dt",
              "scenario.duration_s": "duration"}


def _check_command_line(scenario, args) -> None:
    """Check the scenario as the command line changed it; a value the command line set
    is blamed on the command line (--dt, not the scenario file's output.dt_s)."""
    from .scenario import ScenarioError, check_scenario
    try:
        check_scenario(scenario.with_options(duration_s=args.duration))
    except ScenarioError as exc:
        text = str(exc)
        given = [f for f, attr in _RUN_FLAGS.items()
                 if getattr(args, attr) is not None and f in text]
        if not given:
            raise
        text = text.split(": ", 1)[1] if ": " in text else text
        for field, attr in _RUN_FLAGS.items():
            text = text.replace(field, f"--{attr.replace('_', '-')} ({field})")
        raise UserError(f"command line: {text}") from None


def _invalid_exit(result, out: Path) -> int:
    """EXIT_OK for a valid result; else say why it is not and return EXIT_DIVERGED."""
    if result.valid:
        return EXIT_OK
    why = (f"{result.message}. The data up to that point are" if not result.ok else
           f"the vehicle is physically inconsistent ({len(result.vehicle_findings)} "
           "finding(s), allowed by --allow-unphysical). The data are")
    print(f"hugsim: {why} in {out} and are marked invalid (summary.json: \"valid\": false).",
          file=sys.stderr)
    return EXIT_DIVERGED


def _listing(directory: Path) -> list[str]:
    """The files a result directory shows its user (not the hidden marker)."""
    return sorted(p.name for p in directory.iterdir() if not p.name.startswith("."))


def _mission_command(args) -> int:
    from .mission import load_mission, mission_names, plan_mission, run_mission
    from .mission.spec import check_mission

    if args.list:
        width = max(map(len, mission_names()))
        for name in mission_names():
            m = load_mission(name)
            print(f"{name:<{width}}  {m.kind:<12} vehicle {m.vehicle:<20} {m.description}")
        return EXIT_OK
    if args.mission is None:
        raise UserError("mission: give FILE_OR_NAME (a built-in mission, see hugsim mission "
                         "--list, or a mission .toml file)")
    mission = load_mission(args.mission)
    changes = {k: v for k, v in (("current_ms", args.current),
                                 ("environment", environment_argument(args.environment)),
                                 ("ballast_depth_m", args.ballast_depth)) if v is not None}
    if changes:
        mission = dataclasses.replace(mission, **changes)
        check_mission(mission)
    if args.format == "og1":
        _og1_place_check(mission.place, f"mission {mission.name}")
    out = args.output_dir if args.output_dir is not None else Path("results") / mission.name
    with result_directory(out, kind="mission") as staged:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", UnphysicalVehicleWarning)
            plan = plan_mission(mission, allow_unphysical=args.allow_unphysical)
        for w in caught:
            print(f"hugsim: warning: {w.message}", file=sys.stderr)
        flown = run_mission(mission, plan=plan)
        flown.write_files(staged, figures=not args.no_figures,
                          figure_format=args.figure_format, dpi=args.dpi)
        if args.format == "og1":
            _write_og1(flown.result, staged)
    print(flown.report([("files", f"{out}/ ({', '.join(_listing(out))})")]))
    result = flown.result
    if not result.valid:
        return _invalid_exit(result, out)
    if result.status != "completed":
        print(f"hugsim: warning: the mission did not finish: {result.message}", file=sys.stderr)
    return EXIT_OK


def _scenarios() -> int:
    for name in scenario_names():
        s = load_scenario(name)
        print(f"{name:<16} {s.kind:<12} vehicle {s.vehicle:<20} {s.description}")
    return EXIT_OK


def _vehicle(args) -> int:
    if args.action == "list":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UnphysicalVehicleWarning)
            presets = [load_vehicle(name, allow_unphysical=True) for name in preset_names()]
        width = max(len(v.name) for v in presets)
        for v in presets:
            print(f"{v.name:<{width}}  {v.description}")
        return EXIT_OK
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnphysicalVehicleWarning)
        vehicle = load_vehicle(args.vehicle, allow_unphysical=True)
    findings = validate_vehicle(vehicle)
    if args.action == "validate":
        if not findings:
            print(f"{vehicle.name}: physically consistent (no findings)")
            return EXIT_OK
        print(f"{vehicle.name}: {len(findings)} finding(s):")
        for f in findings:
            print(f"  - {f}")
        return EXIT_DIVERGED
    print(describe_vehicle(vehicle, findings))
    return EXIT_OK


def _load_model(vehicle, kind, allow_unphysical, actuators=False):
    from .model import GliderModel
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UnphysicalVehicleWarning)
        veh = load_vehicle(vehicle, allow_unphysical=allow_unphysical)
    for w in caught:
        print(f"hugsim: warning: {w.message}", file=sys.stderr)
    return GliderModel(veh, kind, actuators=bool(actuators))


def _trim_command(args) -> int:
    from .analysis import TrimCase
    from .analysis.trim import TRIM_POINT_FILE
    case = TrimCase(args.case, glide_angle_deg=args.glide_angle, speed_ms=args.speed,
                    pitch_control=args.pitch_control, rudder_deg=args.rudder,
                    mass_roll_deg=args.mass_roll, turn_rate_degs=args.turn_rate,
                    steer_with=args.steer_with, buoyancy_change_N=args.buoyancy,
                    mass_shift_m=args.mass_shift, thrust=args.thrust,
                    elevator_deg=args.elevator)
    if args.json is not None:  # a bad output costs no trim
        check_output_file(args.json, kind=TRIM_POINT_FILE, force=args.force)
    model = _load_model(args.vehicle, args.model or case.model_kind, args.allow_unphysical,
                        args.actuators)
    op = case.solve(model)
    print(op.report())
    if args.json is not None:
        op.save(args.json, force=args.force)
        print(f"  written to {args.json}")
    return EXIT_OK


def _linearize_command(args) -> int:
    from .analysis import TrimCase, linearize
    from .analysis.modes import format_modes
    from .params import resolve_vehicle_path
    try:
        resolve_vehicle_path(args.target)
        scenario = None
    except (VehicleFileError, FileNotFoundError):
        scenario = load_scenario(args.target)
    if scenario is None:
        if args.at is None:
            raise UserError("linearize VEHICLE needs --at (level:SPEED, glide:ANGLE_DEG:SPEED, "
                             "straight or spiral:RUDDER_DEG)")
        vehicle, kind = args.target, args.model or "longitudinal"
    else:
        vehicle, kind = scenario.vehicle, args.model or scenario.kind
    if args.save is not None:  # a bad output costs no linearization
        from .analysis.linearize import LINEAR_MODEL_FILE, MATRIX_SUFFIXES
        if args.save.suffix not in MATRIX_SUFFIXES:
            raise UserError(f"--save {args.save}: unknown matrix file type "
                            f"{args.save.suffix!r} (use {', '.join(MATRIX_SUFFIXES)})")
        check_output_file(args.save, kind=LINEAR_MODEL_FILE, force=args.force)
    if not 0 < args.validity_tolerance < 100:
        raise UserError(f"--validity-tolerance {args.validity_tolerance:g}: must be a "
                         "percentage in (0, 100)")
    if not (math.isfinite(args.validity_horizon) and args.validity_horizon >= 1):
        raise UserError(f"--validity-horizon {args.validity_horizon:g}: must be at least 1 s")
    case = TrimCase.parse(args.at or "straight")
    if case.case == "spiral":
        kind = "6dof"
    actuators = args.actuators if args.actuators is not None else (
        scenario is not None and scenario.actuators)
    model = _load_model(vehicle, kind, args.allow_unphysical, actuators)
    if case.case == "straight" and scenario is not None:  # the scenario's commands at t = 0
        from .inputs import inputs_from_table
        u0 = dict(zip(model.input_names, inputs_from_table(
            scenario.inputs, model.vehicle).evaluate([0.0])[0], strict=True))
        case = case.with_inputs(buoyancy_change_N=u0["buoyancy_change"],
                                mass_shift_m=u0["mass_shift"], thrust=u0["thrust"],
                                elevator_deg=math.degrees(u0["elevator"]))
    case = case.with_inputs(buoyancy_change_N=args.buoyancy, mass_shift_m=args.mass_shift,
                            thrust=args.thrust, elevator_deg=args.elevator)
    op = case.solve(model)
    lin = linearize(op)
    print(op.report())
    print(f"linear model: {len(lin.state_names)} states, {len(lin.input_names)} inputs; "
          f"finite-difference error estimate {lin.step_error:.2g}")
    print(format_modes(lin.modes()))
    print(f"verdict: {lin.stability()}")
    if args.validity:
        from .analysis.validity import format_linear_ranges, linear_ranges
        print(format_linear_ranges(linear_ranges(
            op, tolerance=args.validity_tolerance / 100, t_end_s=args.validity_horizon,
            linear_model=lin)))
    if args.save is not None:
        lin.save(args.save, force=args.force)
        print(f"matrices written to {args.save}")
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
