"""Units a file may give for each SI unit hugsim reads, and the conversion: one check for
every reader (flight data, environment files), so that a unit hugsim does not know (a
depth in fathoms) is an error naming the file, the variable and the units allowed, never
read as if it were SI."""

from __future__ import annotations

import math

import numpy as np

from .errors import UserError

DBAR_PA = 1e4  # 1 dbar in Pa (gsw works in dbar)
_DEG = math.pi / 180
# units a file may use for each SI unit: the factor to SI
UNIT_FACTORS: dict[str, dict[str, float]] = {
    "Pa": {"Pa": 1.0, "dbar": DBAR_PA, "decibar": DBAR_PA, "decibars": DBAR_PA, "bar": 1e5},
    "m": {"m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
          "cm": 0.01, "in": 0.0254, "inch": 0.0254},
    "m s-1": {"m s-1": 1.0, "m/s": 1.0},
    "rad": {"rad": 1.0, "radian": 1.0, "radians": 1.0, "degree": _DEG, "degrees": _DEG,
            "deg": _DEG},
    "m3": {"m3": 1.0, "m^3": 1.0, "cm3": 1e-6, "cc": 1e-6, "mL": 1e-6, "ml": 1e-6},
    "degC": {"degC": 1.0, "degree_Celsius": 1.0, "degrees_Celsius": 1.0, "Celsius": 1.0,
             "deg_C": 1.0, "celsius": 1.0},
    "S m-1": {"S m-1": 1.0, "S/m": 1.0, "mS cm-1": 0.1, "mS/cm": 0.1},
    # practical salinity is a number; OG1's example files label it "1e-3" (parts per
    # thousand), PSS-78 "psu": the value is the same
    "1": {"1": 1.0, "1e-3": 1.0, "0.001": 1.0, "psu": 1.0, "PSU": 1.0},
    "kg m-3": {"kg m-3": 1.0, "kg/m3": 1.0, "kg/m^3": 1.0},
    "degree_north": {"degree_north": 1.0, "degrees_north": 1.0, "degree_N": 1.0,
                     "degrees_N": 1.0},
    "degree_east": {"degree_east": 1.0, "degrees_east": 1.0, "degree_E": 1.0,
                    "degrees_E": 1.0},
}



def to_si(values, units: str, si_units: str, where: str,
          error: type[UserError] = UserError, *, per: float = 1.0) -> np.ndarray:
    """``values`` in ``units`` converted to ``si_units`` (a float64 array), or to multiples
    ``per`` of it (``per=DBAR_PA``: dbar, in one multiplication, so that values already
    in dbar come back unchanged).

    Raises
    ------
    error
        If ``units`` is not one hugsim knows for ``si_units``; the message names ``where``
        (the file and the variable), the units and the ones allowed.
    """
    factors = UNIT_FACTORS[si_units]
    if units not in factors:
        raise error(f"{where} has units {units!r}; allowed for {si_units}: "
                    + ", ".join(repr(u) for u in factors))
    return np.asarray(values, dtype=float) * (factors[units] / per)


__all__ = ["DBAR_PA", "UNIT_FACTORS", "to_si"]
