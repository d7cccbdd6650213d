"""fastest-lap vehicle files (XML) read as kart-file keys, each with where it came from.

fastest-lap (github.com/juanmanzanero/fastest-lap) keeps a kart as
``<vehicle type="kart-6dof">`` with a chassis, two axles and two Magic Formula
tyres. What kartcli takes from it, and the frame it is measured in
(``src/core/chassis/chassis.h``, ``chassis_car_6dof.h``):

- the road frame has its origin on the road under G, x forward and z down; the
  chassis frame is parallel to it with its origin at G, and ``chassis/com`` is G
  in the road frame, ``(0, 0, −h)``;
- ``chassis/front_axle`` and ``chassis/rear_axle`` are the axle centres in the
  chassis frame, so ``a`` is the front axle's x, ``b`` minus the rear axle's x,
  and the wheelbase their difference;
- ``chassis/mass`` is the whole vehicle with driver and ``inertia/Izz`` its yaw
  inertia about G; the tracks are ``front-axle/track`` and ``rear-axle/track``;
- the tyre ``radius`` is the ``R0`` fastest-lap's longitudinal slip is taken
  with, ``κ = ω R0 / vx − 1``: the rolling radius;
- the three axle stiffnesses are twice the tyre's Magic Formula slopes
  (:mod:`kartcli.dynamics.tyres`) at each tyre's static load: the axle load from
  m, a, b and fastest-lap's g = 9.81 m/s², shared by the two tyres;
- for the nonlinear model: each tyre's whole Magic Formula as a tyre block (a
  front tyre's lateral coefficients only), ``rear_roll_share`` from the axles'
  chassis and anti-roll springs in series with the tyres' radial ones
  (docs/model.md, "Roll share from fastest-lap's axle stiffnesses"), and
  ``drag_area`` = ``cd × area``, ``air_density`` = ``rho`` of the aerodynamics.

fastest-lap reads every number as SI and ignores ``units`` attributes; a
``units`` that names another unit is refused, as fastest-lap would silently
misread it. An element fastest-lap's kart does not read is refused by name, as
fastest-lap refuses a file with unused parameters; elements kartcli has no use
for (engine, brakes, steering jacking) may be absent, and so may the aerodynamics
(no drag) and the axles' stiffnesses (no ``rear_roll_share``: the nonlinear model
then asks for it).

The file is parsed by expat with no document type declaration allowed: the
declaration is refused on sight, before any entity could be declared, so
entity expansion ("billion laughs") and external entities cannot happen
whatever the expat version. That is the protection ``defusedxml`` would add, so
it is not a dependency.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

from kartcli.dynamics.tyres import static_axle_loads
from kartcli.errors import InputError, printable, suggest
from kartcli.inputs.shipped import is_vehicle_file, shipped_file
from kartcli.inputs.tyre_keys import (
    COEFFICIENTS,
    TYRE_COEFFICIENTS,
    WHAT,
    TyreBlock,
    TyreStiffness,
)
from kartcli.limits import MAX_FILE_BYTES

if TYPE_CHECKING:
    from xml.parsers.expat import XMLParserType

__all__ = [
    "FASTEST_LAP_GRAVITY",
    "KART_TYPE",
    "Imported",
    "Vehicle",
    "is_vehicle_file",
    "kart_yaml",
    "parse_vehicle",
    "read_vehicle",
]

#: ``g0`` of fastest-lap's maths library (lion, ``foundation/constants.h``), m/s²:
#: the weight its kart carries. The static tyre loads are taken with it.
FASTEST_LAP_GRAVITY = 9.81
#: Characters of the vehicle file's name in the kart file's header: a whole name (at most
#: 255 characters on common file systems), each escaped to at most ten (``\U0001f3ce``).
NAME_LIMIT = 10 * 255

#: Why a negative cornering stiffness may come from a tyre taken from another tool.
SIGN_HINT = " (fastest-lap's pKy1 is positive, unlike an ISO-signed MF-Tyre PKY1)"

#: The one fastest-lap vehicle type that is a kart (a locked rear axle).
KART_TYPE = "kart-6dof"

_TYRE: dict[str, object] = {
    "radius": None,
    "radial-stiffness": None,
    "radial-damping": None,
    "nominal-vertical-load": None,
    "lambdaFz0": None,
    "Fz-max-ref2": None,
    "longitudinal": {
        "pure": dict.fromkeys(("pCx1", "pDx1", "pEx1", "pKx1", "pKx2", "pKx3")),
        "combined": dict.fromkeys(("rBx1", "rCx1")),
    },
    "lateral": {
        "pure": dict.fromkeys(("pCy1", "pDy1", "pEy1", "pKy1", "pKy2", "pKy4")),
        "combined": dict.fromkeys(("rBy1", "rCy1")),
    },
}

_AXLE_STIFFNESS = dict.fromkeys(("chassis", "antiroll"))

#: Every element a fastest-lap kart-6dof vehicle reads (the DECLARE_PARAMS of its
#: chassis, axles, engine, brakes and tyres); None marks a value.
_SCHEMA: dict[str, object] = {
    "front-axle": {
        "track": None,
        "stiffness": _AXLE_STIFFNESS,
        "beta-steering": dict.fromkeys(("left", "right")),
    },
    "rear-axle": {
        "track": None,
        "stiffness": _AXLE_STIFFNESS,
        "inertia": None,
        "smooth_throttle_coeff": None,
        "brakes": {"max_torque": None},
        "engine": dict.fromkeys(("maximum-power", "gear-ratio", "power-data", "rpm-data")),
    },
    "chassis": {
        "com": None,
        "front_axle": None,
        "rear_axle": None,
        "mass": None,
        "inertia": dict.fromkeys(f"I{i}{j}" for i in "xyz" for j in "xyz"),
        "aerodynamics": dict.fromkeys(("rho", "cd", "cl", "area")),
    },
    "rear-tire": _TYRE,
    "front-tire": _TYRE,
}

#: Spellings of a ``units`` attribute that agree with the SI unit fastest-lap reads.
_UNITS = {
    "length": {"m"},
    "mass": {"kg"},
    "inertia": {"kg.m2", "kg m2", "kg*m2", "kg.m^2", "kg m^2", "kg*m^2", "kgm2", "kg·m2", "kg·m²"},
    "force": {"N"},
    "area": {"m2", "m^2", "m²", "m 2"},
    "density": {"kg/m3", "kg/m^3", "kg/m³", "kg.m-3", "kg m-3"},
    "number": {"", "-", "1"},
}

_SI_UNIT = {
    "length": "m",
    "mass": "kg",
    "inertia": "kg m²",
    "force": "N",
    "area": "m²",
    "density": "kg/m³",
    "number": "",
}

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


@dataclass(frozen=True)
class Imported:
    """One kart-file key taken from a vehicle file.

    Attributes
    ----------
    value : float or str
        The value, SI for numbers.
    source : str
        Where it came from, one line: the element path, and for a stiffness the
        coefficients and the load it was evaluated at (a kart file's comment).
    element : str
        The element path alone, short (for ``show`` and messages).
    """

    value: float | str
    source: str
    element: str = ""


@dataclass(frozen=True)
class Vehicle:
    """A fastest-lap kart as kart-file keys.

    Attributes
    ----------
    source : str
        The file as the user named it.
    keys : dict
        Kart-file key to :class:`Imported`, in the order of a kart file.
    stiffnesses : tuple
        The three :class:`TyreStiffness` linearisations, with their loads.
    tyres : dict
        The tyre blocks, each a mapping of Magic Formula coefficient to
        :class:`Imported`: the nonlinear model's tyres.
    """

    source: str
    keys: dict[str, Imported]
    stiffnesses: tuple[TyreStiffness, ...]
    tyres: dict[str, dict[str, Imported]] = field(default_factory=dict)

    def document(self) -> dict[str, object]:
        """The kart file's mapping: every key, the tyre blocks as mappings."""
        document: dict[str, object] = {k: imported.value for k, imported in self.keys.items()}
        for name, block in self.tyres.items():
            document[name] = {p: imported.value for p, imported in block.items()}
        return document

    def values(self) -> dict[str, float]:
        """The numeric keys, SI."""
        return {k: v.value for k, v in self.keys.items() if isinstance(v.value, float)}

    def text(self) -> dict[str, str]:
        """``name`` and ``description``."""
        return {k: v.value for k, v in self.keys.items() if isinstance(v.value, str)}


def read_vehicle(spec: str) -> Vehicle:
    """Read a fastest-lap kart file.

    Parameters
    ----------
    spec : str
        The path, as the user gave it (used in messages).

    Raises
    ------
    InputError
        One line naming the file, the line and the element, for anything that
        is not a readable fastest-lap kart.
    """
    path = Path(spec)
    if not path.exists():
        path = shipped_file(spec) or path  # an example input of the documentation
    if not path.is_file():
        what = "is not a file" if path.exists() else "no such file"
        raise InputError(f"{spec}: {what}; expected a fastest-lap vehicle file (XML)")
    try:
        size = path.stat().st_size
        if size > MAX_FILE_BYTES:
            raise InputError(
                f"{spec}: file is {size:,} bytes; a vehicle file is at most "
                f"{MAX_FILE_BYTES:,} bytes"
            )
        data = path.read_bytes()
    except OSError as error:
        raise InputError(f"{spec}: cannot read file: {error.strerror or error}") from None
    if len(data) > MAX_FILE_BYTES:  # grew since stat
        raise InputError(f"{spec}: a vehicle file is at most {MAX_FILE_BYTES:,} bytes")
    return parse_vehicle(data, spec)


def parse_vehicle(data: bytes, spec: str) -> Vehicle:
    """Parse the bytes of a fastest-lap kart file; ``spec`` names it in messages."""
    root = _parse(data, spec)
    return _Reader(spec).vehicle(root)


class _Node:
    """An element: its path from the root, line, attributes, children and text."""

    __slots__ = ("attrib", "children", "line", "path", "schema", "text")

    def __init__(self, path: str, line: int, attrib: dict[str, str], schema: object) -> None:
        self.path = path
        self.line = line
        self.attrib = attrib
        self.schema = schema
        self.children: dict[str, _Node] = {}
        self.text: list[str] = []


def _parse(data: bytes, spec: str) -> _Node:
    from xml.parsers import expat

    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    stack: list[_Node] = []
    roots: list[_Node] = []

    def where() -> str:
        return f"{spec}:{parser.CurrentLineNumber}"

    def refuse_dtd(*_: object) -> None:
        raise InputError(
            f"{where()}: a document type declaration (<!DOCTYPE>) is refused; "
            "fastest-lap vehicle files have none"
        )

    def refuse_entity(*_: object) -> int:
        raise InputError(f"{where()}: external entities are refused")

    def start(name: str, attrib: dict[str, str]) -> None:
        line = parser.CurrentLineNumber
        if not stack:
            if name != "vehicle":
                raise InputError(
                    f"{spec}:{line}: root element is <{printable(name)}>; expected a fastest-lap "
                    f'vehicle file, <vehicle type="{KART_TYPE}">'
                )
            _check_type(spec, line, attrib)
            node = _Node("vehicle", line, attrib, _SCHEMA)
            roots.append(node)
        else:
            parent = stack[-1]
            path = f"{parent.path}/{printable(name)}"
            if not isinstance(parent.schema, dict):
                raise InputError(
                    f"{spec}:{line}: {parent.path}: holds a value, not elements; "
                    f"got <{printable(name)}>"
                )
            if name not in parent.schema:
                hint = suggest(name, list(parent.schema))
                raise InputError(
                    f"{spec}:{line}: {path}: unknown element; a fastest-lap {KART_TYPE} vehicle "
                    f"has no such parameter{hint}"
                )
            if name in parent.children:
                first = parent.children[name].line
                raise InputError(f"{spec}:{line}: {path}: appears twice (first on line {first})")
            node = _Node(path, line, attrib, parent.schema[name])
            parent.children[name] = node
        stack.append(node)

    def end(_name: str) -> None:
        node = stack.pop()
        text = "".join(node.text).strip()
        if isinstance(node.schema, dict) and text:
            raise InputError(
                f"{where()}: {node.path}: holds elements, not a value; got {printable(text)!r}"
            )

    def characters(text: str) -> None:
        if stack:
            stack[-1].text.append(text)

    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_dtd
    parser.UnparsedEntityDeclHandler = refuse_dtd
    parser.ExternalEntityRefHandler = refuse_entity
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = characters
    _feed(parser, data, spec)
    if not roots:
        raise InputError(f"{spec}: no XML element; expected a fastest-lap vehicle file")
    return roots[0]


def _feed(parser: XMLParserType, data: bytes, spec: str) -> None:
    from xml.parsers import expat

    try:
        parser.Parse(data, True)
    except expat.ExpatError as error:
        problem = expat.ErrorString(error.code) or "unreadable"
        raise InputError(
            f"{spec}:{error.lineno}:{error.offset + 1}: XML error: {problem}; "
            "expected a fastest-lap vehicle file"
        ) from None


def kart_yaml(vehicle: Vehicle) -> str:
    """The kart file of a vehicle: every key with a comment saying where it came from.

    Numbers are written in SI as the shortest text that reads back to the same
    float, so the file gives the very kart the vehicle file does.
    """
    import json

    from kartcli.inputs.keys import KEYS
    from kartcli.inputs.units import DIMENSIONS

    lines = {}
    for key, imported in vehicle.keys.items():
        if isinstance(imported.value, str):
            lines[key] = (json.dumps(imported.value, ensure_ascii=False), imported.source)
        else:
            dimension = KEYS[key].dimension
            assert dimension is not None
            unit = DIMENSIONS[dimension].si_unit
            lines[key] = (f"{imported.value!r} {unit}".rstrip(), imported.source)
    numbers = [
        f"{key}: {text}" for key, (text, _) in lines.items() if key not in ("name", "description")
    ]
    width = max(map(len, numbers)) + 2
    header = (
        f"# Kart file written by kartcli import from the fastest-lap vehicle "
        f"{printable(Path(vehicle.source).name, limit=NAME_LIMIT)}.\n"
        "# Values in SI, as fastest-lap keeps them; each comment says where a value came from.\n"
        "# Tyre stiffnesses: the Magic Formula slope at zero slip at each tyre's static load,\n"
        f"# the axle's share of m g (g = {FASTEST_LAP_GRAVITY:g} m/s², fastest-lap's) halved; "
        "an axle's is twice a tyre's.\n"
        "# The tyre blocks are the whole Magic Formula tyres of the nonlinear model (limit,\n"
        "# handling, turn --model nonlinear); the linear model takes the stiffnesses above.\n"
    )
    body = "".join(
        f"{f'{key}: {text}':<{width - 2}}  # {source}\n" for key, (text, source) in lines.items()
    )
    for name, block in vehicle.tyres.items():
        entries = [
            (f"  {p}: {imported.value!r}{' N' if p == 'nominal_load' else ''}", imported.source)
            for p, imported in block.items()
        ]
        body += f"{f'{name}:':<{width - 2}}  # {_TYRE_SOURCE[name]}\n"
        body += "".join(f"{text:<{width - 2}}  # {source}\n" for text, source in entries)
    return header + body


#: Each tyre block's comment in the kart file.
_TYRE_SOURCE = {
    "front_tyre": "vehicle/front-tire: Magic Formula, the nonlinear model's front tyre",
    "rear_tyre": "vehicle/rear-tire: Magic Formula, the nonlinear model's rear tyres",
}
#: The fastest-lap tyre of each tyre block.
_TYRE_ELEMENT = {"front_tyre": "front-tire", "rear_tyre": "rear-tire"}
#: The elements of a tyre's nominal load and its scale.
_NOMINAL = {"nominal_load": "nominal-vertical-load", "lambda_Fz0": "lambdaFz0"}


def _from(element: str, value: float) -> Imported:
    return Imported(value, element, element)


def _signed(x: float) -> str:
    """``−0.4``: a number with the minus sign of the formulas it appears in."""
    return f"{x:g}".replace("-", "−")


def _check_type(spec: str, line: int, attrib: dict[str, str]) -> None:
    kind = attrib.get("type")
    can_read = (
        f"kartcli reads fastest-lap vehicles of type '{KART_TYPE}' (a kart, locked rear axle)"
    )
    if kind is None:
        raise InputError(f"{spec}:{line}: vehicle: no type attribute; {can_read}")
    if kind != KART_TYPE:
        raise InputError(
            f"{spec}:{line}: vehicle: type '{printable(kind)}' is not a kart; {can_read} only"
        )


class _Reader:
    """Takes the kart-file keys out of a parsed vehicle, checking each value it uses."""

    def __init__(self, spec: str) -> None:
        self.spec = spec

    def vehicle(self, root: _Node) -> Vehicle:
        chassis = self.child(root, "chassis")
        mass = self.positive(chassis, "mass", "mass")
        yaw_inertia = self.positive(self.child(chassis, "inertia"), "Izz", "inertia")
        com = self.vector(chassis, "com")
        front_axle = self.vector(chassis, "front_axle")
        rear_axle = self.vector(chassis, "rear_axle")
        self.on_centre_line(chassis, "com", com, "fastest-lap's road frame is under G")
        for name, position in (("front_axle", front_axle), ("rear_axle", rear_axle)):
            self.on_centre_line(chassis, name, position, "kartcli's axles are on the centre line")
        a, b = front_axle[0], -rear_axle[0]
        if not a > 0:
            self.fail(
                chassis,
                "front_axle",
                f"x = {a:g} m; expected G behind the front axle, x > 0 (x points forward from G)",
            )
        if not b > 0:
            self.fail(
                chassis,
                "rear_axle",
                f"x = {rear_axle[0]:g} m; expected G ahead of the rear "
                "axle, x < 0 (x points forward from G)",
            )
        cg_height = -com[2]
        if not cg_height > 0:
            self.fail(
                chassis,
                "com",
                f"z = {com[2]:g} m; expected G above the road, z < 0 (z points down)",
            )
        front_track = self.positive(self.child(root, "front-axle"), "track", "length")
        rear_track = self.positive(self.child(root, "rear-axle"), "track", "length")
        front_tyre, rear_tyre = self.child(root, "front-tire"), self.child(root, "rear-tire")
        rolling_radius = self.positive(rear_tyre, "radius", "length")

        front_load, rear_load = (
            float(axle) / 2 for axle in static_axle_loads(mass, a, b, FASTEST_LAP_GRAVITY)
        )
        C1 = self.stiffness(front_tyre, front_load, "front_cornering_stiffness")
        C2 = self.stiffness(rear_tyre, rear_load, "rear_cornering_stiffness")
        Cx2 = self.stiffness(rear_tyre, rear_load, "rear_slip_stiffness")
        g = f"g = {FASTEST_LAP_GRAVITY:g} m/s²"
        loads = {
            "front_cornering_stiffness": f"m g b / 2l, {g}",
            "rear_cornering_stiffness": f"m g a / 2l, {g}",
            "rear_slip_stiffness": f"m g a / 2l, {g}",
        }

        stem = Path(self.spec).stem
        keys = {
            "name": Imported(stem, "the file name"),
            "description": Imported(
                f"fastest-lap vehicle {Path(self.spec).name}; tyre stiffnesses linearised "
                "at the static loads",
                "written by kartcli",
            ),
            "mass": _from("vehicle/chassis/mass", mass),
            "yaw_inertia": _from("vehicle/chassis/inertia/Izz", yaw_inertia),
            "wheelbase": Imported(
                a + b,
                f"vehicle/chassis: front_axle x − rear_axle x = {_signed(a)} − ({_signed(-b)}) m",
                "vehicle/chassis/front_axle − rear_axle",
            ),
            "cg_to_rear_axle": Imported(
                b,
                "−(vehicle/chassis/rear_axle x): x points forward from G",
                "vehicle/chassis/rear_axle",
            ),
            "rear_track": _from("vehicle/rear-axle/track", rear_track),
        }
        for stiffness, unit, coefficients in (
            (C1, "N/rad", "lateral pKy1, pKy2, pKy4"),
            (C2, "N/rad", "lateral pKy1, pKy2, pKy4"),
            (Cx2, "N", "longitudinal pKx1, pKx2, pKx3"),
        ):
            at = f"at Fz = {stiffness.load:.1f} N per tyre"
            keys[stiffness.key] = Imported(
                stiffness.axle,
                f"2 × {stiffness.per_tyre:,.0f} {unit}: {stiffness.tyre} {coefficients} {at} "
                f"({loads[stiffness.key]})",
                f"{stiffness.tyre} {at}",
            )
        keys |= {
            "front_track": _from("vehicle/front-axle/track", front_track),
            "cg_height": Imported(
                cg_height, "−(vehicle/chassis/com z): z points down", "vehicle/chassis/com"
            ),
            "rolling_radius": Imported(
                rolling_radius, "vehicle/rear-tire/radius (R0)", "vehicle/rear-tire/radius"
            ),
        }
        front_axle_node, rear_axle_node = (
            self.child(root, "front-axle"),
            self.child(root, "rear-axle"),
        )
        if "stiffness" in front_axle_node.children or "stiffness" in rear_axle_node.children:
            keys["rear_roll_share"] = self.roll_share(
                (front_axle_node, rear_axle_node), (front_tyre, rear_tyre)
            )
        aerodynamics = chassis.children.get("aerodynamics")
        if aerodynamics is not None:
            keys |= self.drag(aerodynamics)
        tyres = {name: self.tyre(root, name) for name in TYRE_COEFFICIENTS}
        return Vehicle(self.spec, keys, (C1, C2, Cx2), tyres)

    # The nonlinear model ----------------------------------------------------------------

    def roll_share(self, axles: tuple[_Node, _Node], tyres: tuple[_Node, _Node]) -> Imported:
        """λ, the rear axle's share of the roll moment (docs/model.md, "Roll share from
        fastest-lap's axle stiffnesses"): a wheel's vertical stiffness in roll is its
        tyre's radial one in series with the chassis and anti-roll springs,
        ``k = kt (kc + 2 ka) / (kc + 2 ka + kt)``; an axle's roll stiffness ``k t² / 2``
        about the chassis' one roll angle."""
        stiffness = []
        for axle, tyre in zip(axles, tyres, strict=True):
            springs = self.child(axle, "stiffness")
            kc = self.positive(springs, "chassis", "number")
            ka = self.number(springs, "antiroll", "number")
            if ka < 0:
                self.fail(springs, "antiroll", f"is {ka:g}; must be zero or greater")
            kt = self.positive(tyre, "radial-stiffness", "number")
            track = self.positive(axle, "track", "length")
            stiffness.append(kt * (kc + 2 * ka) / (kc + 2 * ka + kt) * track**2 / 2)
        front, rear = stiffness
        return Imported(
            rear / (front + rear),
            f"k2 t2² / (k1 t1² + k2 t2²) = {rear / (front + rear):.4f}, k = kt (kc + 2 ka) / "
            "(kc + 2 ka + kt) per wheel: vehicle/*-axle/stiffness/chassis, antiroll, "
            "vehicle/*-tire/radial-stiffness",
            "vehicle/*-axle/stiffness, vehicle/*-tire/radial-stiffness",
        )

    def drag(self, aerodynamics: _Node) -> dict[str, Imported]:
        """CdA and ρ from ``chassis/aerodynamics``; a lift coefficient is refused, as the
        nonlinear model has no downforce."""
        lift = self.number(aerodynamics, "cl", "number")
        if lift != 0:
            self.fail(
                aerodynamics,
                "cl",
                f"is {lift:g}; kartcli's nonlinear model has no aerodynamic lift (expected 0)",
            )
        cd = self.number(aerodynamics, "cd", "number")
        area = self.number(aerodynamics, "area", "area")
        if cd < 0 or area < 0:
            self.fail(aerodynamics, "cd" if cd < 0 else "area", "must be zero or greater")
        return {
            "drag_area": Imported(
                cd * area,
                f"vehicle/chassis/aerodynamics: cd × area = {cd:g} × {area:g} m²",
                "vehicle/chassis/aerodynamics/cd, area",
            ),
            "air_density": _from(
                "vehicle/chassis/aerodynamics/rho", self.positive(aerodynamics, "rho", "density")
            ),
        }

    def tyre(self, root: _Node, name: str) -> dict[str, Imported]:
        """A tyre block: the coefficients the nonlinear model takes of a fastest-lap tyre,
        each from its element (``lateral/pure/pCy1``; a front tyre's lateral ones only)."""
        tyre = self.child(root, _TYRE_ELEMENT[name])
        block: dict[str, Imported] = {}
        for coefficient in (
            *TYRE_COEFFICIENTS[name][:1],
            "lambda_Fz0",
            *TYRE_COEFFICIENTS[name][1:],
        ):
            if coefficient in _NOMINAL:
                parent, leaf = tyre, _NOMINAL[coefficient]
                dimension = "force" if coefficient == "nominal_load" else "number"
            else:
                direction = "longitudinal" if coefficient[2] == "x" else "lateral"
                kind = "pure" if coefficient[0] == "p" else "combined"
                parent = self.child(self.child(tyre, direction), kind)
                leaf, dimension = coefficient, "number"
            value = self.number(parent, leaf, dimension)
            if coefficient[:2] == "pE" and value > 1:
                self.fail(parent, leaf, f"is {value:g}; the Magic Formula's E is at most 1")
            block[coefficient] = _from(f"{parent.path}/{leaf}", value)
        return block

    # Stiffnesses ---------------------------------------------------------------------------

    def magic_formula_factors(self, tyre: _Node, direction: str, C: str, D: str) -> _Node:
        """The ``pure`` element of ``direction``, checked for a shape and peak factor that make
        the stiffness the force's slope (``B = K / (C D)``)."""
        pure = self.child(self.child(tyre, direction), "pure")
        for name in (C, D):
            self.positive(
                pure, name, "number", why=f"with {name} = 0 fastest-lap's tyre gives no force"
            )
        return pure

    def nominal_load(self, tyre: _Node) -> tuple[float, float]:
        return (
            self.positive(tyre, "nominal-vertical-load", "force"),
            self.positive(tyre, "lambdaFz0", "number"),
        )

    def stiffness(self, tyre: _Node, load: float, key: str) -> TyreStiffness:
        """The axle stiffness ``key`` of one tyre at ``load`` (N), from its Magic Formula
        coefficients (the slope at zero slip, as a kart file's tyre block gives it)."""
        longitudinal = key == "rear_slip_stiffness"
        if longitudinal and tyre.attrib.get("type") == "only lateral":
            raise InputError(
                f"{self.spec}:{tyre.line}: {tyre.path}: type 'only lateral' gives no longitudinal "
                "force, so the locked rear axle would have no slip stiffness; kartcli needs "
                "type 'normal'"
            )
        if longitudinal:
            pure = self.magic_formula_factors(tyre, "longitudinal", "pCx1", "pDx1")
        else:
            pure = self.magic_formula_factors(tyre, "lateral", "pCy1", "pDy1")
        nominal_load, lambda_Fz0 = self.nominal_load(tyre)
        coefficients = {p: self.number(pure, p, "number") for p in COEFFICIENTS[key]}
        if coefficients.get("pKy2") == 0:
            self.fail(pure, "pKy2", "is 0; it divides the load in Kyα")
        coefficients |= {"nominal_load": nominal_load, "lambda_Fz0": lambda_Fz0}
        block = TyreBlock(tyre.path, coefficients, (key,))
        K = float(block.per_tyre(key, load))
        if not (math.isfinite(K) and K > 0):
            unit = "N" if longitudinal else "N/rad"
            sign = "" if longitudinal else SIGN_HINT
            self.fail(
                pure,
                "",
                f"{block.describe(key)} give a {WHAT[key]} of {K:g} {unit} at Fz = {load:.1f} N; "
                f"expected a positive one{sign}",
            )
        return TyreStiffness(key, K, load, tyre.path)

    # Elements and values -------------------------------------------------------------------

    def fail(self, node: _Node, name: str, problem: str) -> NoReturn:
        child = node.children.get(name) if name else node
        line, path = (child.line, child.path) if child else (node.line, f"{node.path}/{name}")
        raise InputError(f"{self.spec}:{line}: {path}: {problem}")

    def child(self, node: _Node, name: str) -> _Node:
        found = node.children.get(name)
        if found is None:
            raise InputError(
                f"{self.spec}:{node.line}: {node.path}: missing element <{name}>, which kartcli "
                "needs"
            )
        self.model_attribute(found)
        return found

    def model_attribute(self, node: _Node) -> None:
        """A tyre of another model would have other coefficients under the same names."""
        model = node.attrib.get("model")
        if node.path.endswith("-tire") and model not in (None, "tire-pacejka"):
            raise InputError(
                f"{self.spec}:{node.line}: {node.path}: model '{printable(model)}' is not read; "
                "kartcli reads fastest-lap's Magic Formula tyre, model 'tire-pacejka'"
            )

    def text(self, node: _Node, name: str, dimension: str) -> tuple[_Node, str]:
        leaf = self.child(node, name)
        units = leaf.attrib.get("units")
        if units is not None and units.strip() not in _UNITS[dimension]:
            si = _SI_UNIT[dimension]
            expected = (
                f", which reads the number in {si}; give it in {si}"
                if si
                else "; the value is a dimensionless coefficient"
            )
            raise InputError(
                f"{self.spec}:{leaf.line}: {leaf.path}: units '{printable(units)}' are ignored by "
                f"fastest-lap{expected}"
            )
        return leaf, "".join(leaf.text).strip()

    def number(self, node: _Node, name: str, dimension: str) -> float:
        leaf, text = self.text(node, name, dimension)
        if not _NUMBER.fullmatch(text):
            raise InputError(
                f"{self.spec}:{leaf.line}: {leaf.path}: expected a number, got {printable(text)!r}"
            )
        value = float(text)
        if not math.isfinite(value):
            raise InputError(f"{self.spec}:{leaf.line}: {leaf.path}: {text} is not finite")
        return value

    def positive(self, node: _Node, name: str, dimension: str, why: str = "") -> float:
        value = self.number(node, name, dimension)
        if not value > 0:
            self.fail(
                node, name, f"is {value:g}; must be greater than zero{f' ({why})' if why else ''}"
            )
        return value

    def vector(self, node: _Node, name: str) -> tuple[float, float, float]:
        leaf, text = self.text(node, name, "length")
        parts = [p for p in re.split(r"[\s,]+", text) if p]
        if len(parts) != 3 or not all(_NUMBER.fullmatch(p) for p in parts):
            raise InputError(
                f"{self.spec}:{leaf.line}: {leaf.path}: expected three numbers x y z in m, "
                f"got {printable(text)!r}"
            )
        x, y, z = (float(p) for p in parts)
        if not all(math.isfinite(c) for c in (x, y, z)):
            raise InputError(f"{self.spec}:{leaf.line}: {leaf.path}: {text} is not finite")
        return x, y, z

    def on_centre_line(
        self, node: _Node, name: str, position: tuple[float, float, float], why: str
    ) -> None:
        x, y, _ = position
        if name == "com" and x != 0:
            self.fail(node, name, f"x = {x:g} m; expected 0 ({why})")
        if y != 0:
            self.fail(node, name, f"y = {y:g} m; expected 0 ({why})")
