"""An identification from its file to the preset it writes: read the flight, fit the
stages in order, score the result, write the vehicle with its provenance."""

from __future__ import annotations

import dataclasses
import datetime as _dt
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .._version import __version__
from ..ensemble import resolve_path
from ..flightdata import PHASE_MEANINGS, read_og1, read_slocum
from ..outputs import result_file
from ..params import Vehicle, load_vehicle
from ..params.write import vehicle_to_toml
from .config import IdentifyConfig, load_identify_config
from .data import Split, split
from .fit import Identification, identify, linear_pitch_baseline
from .predict import FlightArrays, free_flight

__all__ = ["IDENTIFIED_PRESET", "IdentificationRun", "identify_to_file",
           "read_flight", "run_identification"]

PROVENANCE_WRITER = "hugsim identify"
IDENTIFIED_PRESET = "identified vehicle file"


def read_flight(data: str, cache_dir: str | None = None) -> xr.Dataset:
    """A flight from an OG1 file (``.nc``) or a Slocum pair (a path or pattern)."""
    if data.endswith(".nc"):
        return read_og1(data)
    return read_slocum(data, cache_dir=cache_dir)


@dataclass
class IdentificationRun:
    """The stages' fits, the linear pitch baseline and the free-flight check."""

    config: IdentifyConfig
    flight: xr.Dataset
    stages: list
    baseline_pitch_rms: tuple  # (training, held out) [rad]
    free_flight_rms: dict  # {"depth_rate": (train, test) [m/s], "pitch": (train, test) [rad]}
    split: Split

    @property
    def vehicle(self) -> Vehicle:
        last: Identification = self.stages[-1]
        return dataclasses.replace(last.vehicle, name=self.config.name,
                                   description=self.config.description or
                                   f"{last.base.name} identified on "
                                   f"{self.flight.attrs.get('glider', 'a flight')}")

    def report(self) -> str:
        lines = [s.report() for s in self.stages]
        deg = 180 / math.pi
        lines.append(f"linear regression of pitch on (battery, pumped volume): training "
                     f"{self.baseline_pitch_rms[0] * deg:.4g} deg, held out "
                     f"{self.baseline_pitch_rms[1] * deg:.4g} deg")
        rate, pitch = self.free_flight_rms["depth_rate"], self.free_flight_rms["pitch"]
        lines.append(f"the identified vehicle in free flight under the logged commands: depth "
                     f"rate {rate[0]:.4g} / {rate[1]:.4g} m/s, pitch {pitch[0] * deg:.4g} / "
                     f"{pitch[1] * deg:.4g} deg (training / held out)")
        return "\n".join(lines)

    def preset_text(self, path: Path) -> str:
        deg = 180 / math.pi
        sources = self.flight.attrs.get("source_files", "")
        kept = [m for code, m in enumerate(PHASE_MEANINGS)
                if code not in self.config.masks.exclude_segments]
        header = [f"{self.config.name}: {self.stages[0].base.name} identified by hugsim "
                  f"{__version__} on {_dt.date.today().isoformat()}.",
                  f"Regenerate: hugsim identify {self.config.path.name} -o {path.name}",
                  f"Data: {sources}",
                  f"Masks: depth {self.config.masks.min_depth_m:g}.."
                  f"{self.config.masks.max_depth_m:g} m, |pitch| >= "
                  f"{self.config.masks.min_pitch_deg:g} deg, OG1 segments kept: "
                  f"{', '.join(kept)}; split "
                  f"{self.split.how} ({int(self.split.train.sum())} training, "
                  f"{int(self.split.test.sum())} held-out samples).",
                  "Stages (IDENTIFIED: fitted value +- standard error, bounds):"]
        notes = {}
        for k, s in enumerate(self.stages, start=1):
            scale, unit = (1.0, "m/s") if s.target == "depth_rate" else (deg, "deg")
            header.append(f" {k}. {s.target} by the {s.variant} model: RMS training "
                          f"{s.rms_train * scale:.4g} {unit}, held out "
                          f"{s.rms_test * scale:.4g} {unit}")
            for p, v, e in zip(s.free, s.values, s.standard_errors, strict=True):
                header.append(f"    {p.path} = {v:.7g} +- {e:.3g} in [{p.lower:g}, "
                              f"{p.upper:g}]")
                q = resolve_path(p.path)
                notes[f"{q.section}.{q.field}"] = "IDENTIFIED (see header)"
        header.append(f"Baseline, linear regression of pitch: held out "
                      f"{self.baseline_pitch_rms[1] * deg:.4g} deg.")
        rate, pitch = self.free_flight_rms["depth_rate"], self.free_flight_rms["pitch"]
        header.append(f"Free flight under the held-out commands: depth rate RMS "
                      f"{rate[1]:.4g} m/s, pitch RMS {pitch[1] * deg:.4g} deg.")
        provenance = {"written_by": PROVENANCE_WRITER, "hugsim_version": __version__,
                      "date": _dt.date.today().isoformat(),
                      "base_vehicle": self.stages[0].base.name}
        return vehicle_to_toml(self.vehicle, header="\n".join(header), notes=notes,
                               provenance=provenance)


def _rms(values: np.ndarray) -> float:
    finite = values[np.isfinite(values)]
    return float(np.sqrt(np.mean(finite**2))) if finite.size else math.nan


def run_identification(config: IdentifyConfig | str | Path) -> IdentificationRun:
    """Fit the stages of an identification file in order, each starting from the vehicle
    the one before fitted, then score the result (see :class:`IdentificationRun`)."""
    if not isinstance(config, IdentifyConfig):
        config = load_identify_config(config)
    flight = read_flight(config.data, config.cache_dir)
    vehicle = load_vehicle(config.vehicle)
    sources = [flight.attrs.get("source_files", "")]
    stages = []
    for stage in config.stages:
        fit = identify(flight, vehicle, stage.free, target=stage.target,
                       variant=stage.variant, masks=config.masks, by=config.by,
                       fraction=config.fraction, sources=sources)
        stages.append(fit)
        vehicle = fit.vehicle
    parts = split(flight, config.masks, by=config.by, fraction=config.fraction)
    _, *baseline = linear_pitch_baseline(flight, parts)
    arrays = FlightArrays.of(flight)
    zdot, pitch = free_flight(vehicle, arrays)
    train, test = parts.train[arrays.index], parts.test[arrays.index]
    free_rms = {"depth_rate": (_rms((arrays.depth_rate - zdot)[train]),
                               _rms((arrays.depth_rate - zdot)[test])),
                "pitch": (_rms((arrays.pitch[:, 0] - pitch)[train]),
                          _rms((arrays.pitch[:, 0] - pitch)[test]))}
    return IdentificationRun(config, flight, stages, tuple(baseline), free_rms, parts)


def identify_to_file(config_path: str | Path, output: str | Path | None = None, *,
                     force: bool = False):
    """``hugsim identify``: run the file, write ``output`` (default ``NAME.toml`` beside
    the file; an existing file is replaced only if ``hugsim identify`` wrote it and nobody
    changed it since, or with ``force``). Returns the run and the path written."""
    config = load_identify_config(config_path)
    out = Path(output) if output is not None else config.path.parent / f"{config.name}.toml"
    # the output is checked (and locked) before the fit, and written whole or not at all
    with result_file(out, kind=IDENTIFIED_PRESET, force=force) as staged:
        run = run_identification(config)
        staged.write_text(run.preset_text(out))
    return run, out
