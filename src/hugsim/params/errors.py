"""Errors and warnings of the vehicle description."""

from dataclasses import dataclass

from ..errors import UserError


class VehicleFileError(UserError):
    """A vehicle file that cannot be read: unknown or missing field, wrong type, bad choice."""


@dataclass(frozen=True)
class Finding:
    """One physical-consistency violation: the field, its value and the rule it breaks."""

    field: str
    value: object
    rule: str

    def __str__(self) -> str:
        value = self.value if isinstance(self.value, str) else repr(self.value)
        return f"{self.field} = {value}: {self.rule}"


class UnphysicalVehicleError(UserError):
    """The vehicle violates physical-consistency rules (see ``findings``)."""

    def __init__(self, name: str, findings: list[Finding]):
        self.findings = list(findings)
        lines = "\n".join(f"  - {f}" for f in self.findings)
        super().__init__(
            f"vehicle {name!r} is physically inconsistent:\n{lines}\n"
            "Pass allow_unphysical=True (CLI: --allow-unphysical) to load it anyway."
        )


class UnphysicalVehicleWarning(UserWarning):
    """Issued when an inconsistent vehicle is loaded with allow_unphysical=True."""
