"""Units of measure: numbers typed with a QUDT unit datatype, read in SI.

RoboEarth writes a length as `"0.1755"^^qudt:Meter` (the corpus's
`rdf:datatype="&qudt;Meter"`, `http://qudt.org/schema/qudt#Meter`); a model
written elsewhere may say centimetres, feet or degrees. Every reader of
dimensions and poses (compiler/semantic_map.py, compiler/object_model.py)
converts through `to_si` here, so that a value means what its author meant:
metres for lengths, radians for angles. Plain numbers (`xsd:float`,
`xsd:double`, `xsd:decimal`, ..., or no datatype) are taken as they are,
SI by KnowRob's convention.

Two generations of QUDT names are known: QUDT 1 (`qudt#Meter`,
`unit#Centimeter`, `unit#Foot`, `unit#DegreeAngle`, under the schema and
vocabulary namespaces the corpus and QUDT 1.1 used) and QUDT 2 and later
(`http://qudt.org/vocab/unit/M`, `CentiM`, `FT`, `IN`, `DEG`, `RAD`, ...).
Any other datatype on a number is an unknown unit: `UnitError`, which the
readers report as an error at the literal (guessing metres for a unit
nobody knows would put a handle a factor 100 away from where it is).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

LENGTH = "length"
ANGLE = "angle"
RATIO = "ratio"  # a dimensionless number (a rotation matrix entry): no unit applies

_XSD = "http://www.w3.org/2001/XMLSchema#"
# Datatypes that say "a number" and nothing about its unit.
_PLAIN = ("http://www.w3.org/2002/07/owl#real", "http://www.w3.org/2002/07/owl#rational",
          "http://www.w3.org/2000/01/rdf-schema#Literal")
# QUDT 1 put units under several namespaces in its lifetime; the corpus uses the first.
QUDT1_NAMESPACES = ("http://qudt.org/schema/qudt#", "http://qudt.org/vocab/unit#",
                    "http://qudt.org/1.1/vocab/unit#", "http://data.nasa.gov/qudt/owl/unit#")
QUDT2_NAMESPACE = "http://qudt.org/vocab/unit/"


@dataclass(frozen=True)
class Unit:
    """A unit: the quantity it measures and the factor to its SI unit."""

    name: str
    quantity: str
    factor: float

    def to_si(self, value: float) -> float:
        return value * self.factor


def _units(*rows: tuple[str, str, float]) -> dict[str, Unit]:
    return {name: Unit(name, quantity, factor) for name, quantity, factor in rows}


_DEGREE = math.pi / 180.0
_QUDT1 = _units(("Meter", LENGTH, 1.0), ("Centimeter", LENGTH, 0.01), ("Millimeter", LENGTH, 0.001),
                ("Decimeter", LENGTH, 0.1), ("Kilometer", LENGTH, 1000.0), ("Micrometer", LENGTH, 1e-6),
                ("Foot", LENGTH, 0.3048), ("Inch", LENGTH, 0.0254), ("Yard", LENGTH, 0.9144),
                ("Radian", ANGLE, 1.0), ("DegreeAngle", ANGLE, _DEGREE))
_QUDT2 = _units(("M", LENGTH, 1.0), ("CentiM", LENGTH, 0.01), ("MilliM", LENGTH, 0.001),
                ("DeciM", LENGTH, 0.1), ("KiloM", LENGTH, 1000.0), ("MicroM", LENGTH, 1e-6),
                ("FT", LENGTH, 0.3048), ("IN", LENGTH, 0.0254), ("YD", LENGTH, 0.9144),
                ("RAD", ANGLE, 1.0), ("DEG", ANGLE, _DEGREE))


class UnitError(ValueError):
    """A number's datatype is a unit this quantity cannot be read in."""


def is_plain(datatype: str | None) -> bool:
    """A datatype that is a number without a unit (or none at all)."""
    return datatype is None or datatype.startswith(_XSD) or datatype in _PLAIN


def unit_of(datatype: str) -> Unit | None:
    """The QUDT unit a datatype IRI names, or None."""
    if datatype.startswith(QUDT2_NAMESPACE):
        return _QUDT2.get(datatype[len(QUDT2_NAMESPACE):])
    for namespace in QUDT1_NAMESPACES:
        if datatype.startswith(namespace):
            return _QUDT1.get(datatype[len(namespace):])
    return None


def to_si(value: float, datatype: str | None, quantity: str) -> float:
    """`value`, typed `datatype`, in the SI unit of `quantity` (metres,
    radians; a ratio as it is). Raises UnitError for an unknown unit, or one
    of another quantity (degrees on a length)."""
    if is_plain(datatype):
        return value
    unit = unit_of(datatype)
    if unit is None:
        known = ", ".join(sorted(u.name for u in _QUDT2.values() if u.quantity == quantity)) or "none, a plain number"
        raise UnitError(f"unknown unit <{datatype}> for {_a(quantity)} (known: QUDT's {known}, "
                        "and their QUDT 1 names)")
    if unit.quantity != quantity:
        raise UnitError(f"<{datatype}> is a unit of {unit.quantity}, but this value is {_a(quantity)}")
    return unit.to_si(value)


def _a(quantity: str) -> str:
    return {LENGTH: "a length", ANGLE: "an angle", RATIO: "a plain number (a rotation entry)"}[quantity]
