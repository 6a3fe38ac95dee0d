"""Read a scene from a TOML file, a built-in name or a dict, apply ``--set`` overrides, and validate it.

Keys and types are checked here against the dataclass fields of :mod:`sphve.scene.schema` (the single source
of keys and defaults); value ranges are checked by the dataclasses themselves.
"""

from __future__ import annotations

import copy
import dataclasses
import difflib
import math
import os
import re
from collections.abc import Mapping, Sequence
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .placement import random_centres, relaxed_centres, sphere_count
from .schema import (
    DEFAULT_MODEL,
    DT_FACTOR_KEYS,
    MODELS,
    Balance,
    Domain,
    Fluid,
    Guards,
    Lubrication,
    Output,
    Repulsion,
    Scene,
    SceneError,
    Shear,
    Sphere,
    Suspension,
    Time,
    Walls,
    Writer,
    auto_wall_layers,
    format_value,
    out_of_range,
)

if TYPE_CHECKING:
    from importlib.resources.abc import Traversable

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

# Tables in file order, their dataclass, and whether the table must be present.
_TABLES: dict[str, tuple[type, bool]] = {
    "domain": (Domain, True),
    "fluid": (Fluid, True),
    "lubrication": (Lubrication, False),
    "repulsion": (Repulsion, False),
    "time": (Time, True),
    "output": (Output, False),
    "guards": (Guards, False),
    "balance": (Balance, False),
    "shear": (Shear, False),
    "suspension": (Suspension, False),
}
_TOP_SCALARS = ("name", "description", "model")
# The array of tables [[spheres]]: one Sphere per entry, read as tables spheres[0], spheres[1], ...
_ARRAYS: dict[str, type] = {"spheres": Sphere, "writers": Writer}
# A table or an array of tables: [walls] is one wall pair, [[walls]] one entry per wall axis.
_TABLE_OR_ARRAY: dict[str, type] = {"walls": Walls}
# Dataclass fields that are required in code but optional in the file (the loader derives them).
_DERIVED = {(Fluid, "rho0"), (Output, "every"), (Walls, "layers"), (Sphere, "density"),
            (Suspension, "density")}
# Field annotation (as written in schema.py) -> value kind in the file.
_KINDS = {
    "float": "float",
    "int": "int",
    "bool": "bool",
    "str": "str",
    "Vec3": "vec3",
    "IVec3 | None": "ivec3",
    "tuple[str, ...]": "strlist",
}


def _type_name(value: Any) -> str:
    """Name a parsed TOML value's type the way a scene author thinks of it."""
    if isinstance(value, Mapping):
        return "table"
    if isinstance(value, (list, tuple)):
        return "list"
    return type(value).__name__


def _is_number(value: Any) -> bool:
    """True for ints and floats but not bools (TOML ``true`` is not a number)."""
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _finite(key: str, value: Any) -> float:
    """Convert a number to a finite float, rejecting nan/inf (TOML allows them)."""
    try:
        result = float(value)
    except OverflowError:
        result = math.inf
    if not math.isfinite(result):
        raise SceneError(f"{key} = {format_value(value)} is not a finite number", key)
    return result


def _convert(key: str, value: Any, kind: str, allow_inf: bool = False) -> Any:
    """Type-check one file value for ``key`` and return it in the dataclass's representation
    (``allow_inf``: a float key that takes +inf, marked by its field's metadata)."""

    def wrong(expected: str) -> SceneError:
        return SceneError(
            f"{key} = {format_value(value)} has type {_type_name(value)}; expected {expected}", key
        )

    if kind == "float":
        if allow_inf and (value == "inf" or (_is_number(value) and float(value) == math.inf)):
            return math.inf  # "inf" as a string: how strict JSON (the H5MD scene_json) writes it
        if not _is_number(value):
            raise wrong("a number")
        return _finite(key, value)
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise wrong("an integer")
        if not _fits_int64(value):
            raise SceneError(f"{key} = {value} is out of range: an integer key must fit in 64 bits "
                             "(|value| < 2**63)", key)
        return value
    if kind == "bool":
        if not isinstance(value, bool):
            raise wrong("a boolean (true or false)")
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise wrong("a string")
        return value
    if kind == "strlist":
        if not isinstance(value, (list, tuple)) or not all(isinstance(v, str) for v in value):
            raise SceneError(f"{key} = {format_value(value)} must be a list of strings", key)
        return tuple(value)
    if kind == "vec3":
        if not isinstance(value, (list, tuple)) or len(value) != 3 or not all(map(_is_number, value)):
            raise SceneError(f"{key} = {format_value(value)} must be a list of 3 numbers", key)
        return tuple(_finite(key, v) for v in value)
    if kind == "ivec3":
        if (
            not isinstance(value, (list, tuple))
            or len(value) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
        ):
            raise SceneError(f"{key} = {format_value(value)} must be a list of 3 integers", key)
        if not all(map(_fits_int64, value)):
            raise SceneError(f"{key} = {format_value(value)} is out of range: each integer must fit in "
                             "64 bits", key)
        return tuple(value)
    raise AssertionError(f"no loader for field kind {kind!r} ({key})")


def _check_keys(raw: Mapping[str, Any], valid: Sequence[str], prefix: str) -> None:
    """Reject keys not in ``valid``, suggesting the closest valid one."""
    for key in raw:
        if key in valid:
            continue
        full = f"{prefix}{key}"
        close = difflib.get_close_matches(str(key), valid, n=1)
        if close:
            raise SceneError(f"unknown key {full!r}; did you mean {prefix + close[0]!r}?", full)
        raise SceneError(f"unknown key {full!r}; valid keys: {', '.join(valid)}", full)


def _read_table(table: str, raw: Any, cls: type) -> dict[str, Any]:
    """Check one table's keys and value types; return the present values keyed by field name."""
    if not isinstance(raw, Mapping):
        raise SceneError(f"{table} = {format_value(raw)} has type {_type_name(raw)}; expected a table", table)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    _check_keys(raw, list(fields), f"{table}.")
    values: dict[str, Any] = {}
    for name, field in fields.items():
        key = f"{table}.{name}"
        if name in raw:
            if field.type not in _KINDS:
                raise TypeError(
                    f"schema field {key} has annotation {field.type!r}; the loader knows {list(_KINDS)}"
                )
            allow_inf = field.metadata.get("allow_inf", False)
            values[name] = _convert(key, raw[name], _KINDS[field.type], allow_inf)
        elif field.default is dataclasses.MISSING and (cls, name) not in _DERIVED:
            raise SceneError(f"missing required key {key!r}", key)
    return values


def _default(cls: type, name: str) -> Any:
    """The dataclass default of field ``name`` (used to derive dependent defaults)."""
    return next(f.default for f in dataclasses.fields(cls) if f.name == name)


def _read_array(name: str, raw: Any, cls: type) -> list[dict[str, Any]]:
    """Check an array of tables (``[[name]]`` in TOML) entry by entry, as tables ``name[0]``, ``name[1]``."""
    if not isinstance(raw, (list, tuple)):
        raise SceneError(
            f"{name} = {format_value(raw)} has type {_type_name(raw)}; "
            f"expected an array of tables ([[{name}]] entries)",
            name,
        )
    return [_read_table(f"{name}[{index}]", entry, cls) for index, entry in enumerate(raw)]


def _read_table_or_array(name: str, raw: Any, cls: type) -> list[dict[str, Any]]:
    """A ``[name]`` table (one entry, errors keyed ``name.key``) or a ``[[name]]`` array (``name[i].key``)."""
    if raw is None:
        return []
    if isinstance(raw, Mapping):
        return [_read_table(name, raw, cls)]
    if not isinstance(raw, (list, tuple)):
        raise SceneError(
            f"{name} = {format_value(raw)} has type {_type_name(raw)}; expected a table ([{name}]) or an "
            f"array of tables ([[{name}]] entries)",
            name,
        )
    if len(raw) == 1:
        return [_read_table(name, raw[0], cls)]
    return _read_array(name, raw, cls)


def _build(data: Mapping[str, Any], default_name: str) -> Scene:
    """Validate a parsed scene mapping and turn it into a :class:`Scene`."""
    _check_keys(data, [*_TOP_SCALARS, *_TABLES, *_TABLE_OR_ARRAY, *_ARRAYS], "")
    tables: dict[str, dict[str, Any]] = {}
    for table, (cls, required) in _TABLES.items():
        if table in data:
            tables[table] = _read_table(table, data[table], cls)
        elif required:
            raise SceneError(f"missing required table [{table}]", table)
    domain = Domain(**tables["domain"])
    model = _convert("model", data.get("model", DEFAULT_MODEL), "str")
    if model not in MODELS:
        raise out_of_range("model", model, "one of " + ", ".join(map(repr, MODELS)))
    preset = MODELS[model]
    fluid_values = tables["fluid"]
    fluid_values.setdefault("rho0", 0.9 * fluid_values.get("rho", _default(Fluid, "rho")))
    fluid_values.setdefault("viscous_form", preset["viscous_form"])
    fluid_values.setdefault("boundary_viscous_form", preset["boundary_viscous_form"])
    fluid_values.setdefault("boundary_pressure", preset["boundary_pressure"])
    fluid_values.setdefault("exclusion", preset["exclusion"])
    fluid = Fluid(**fluid_values)
    walls = []
    for wall_values in _read_table_or_array("walls", data.get("walls"), Walls):
        if wall_values.get("layers", 0) == 0:
            wall_values["layers"] = auto_wall_layers(domain.r_cut)
        wall_values.setdefault("ratio_cap", preset["ratio_cap"])
        wall_values.setdefault("d_floor", preset["d_floor"])
        walls.append(Walls(**wall_values))
    spheres = []
    for sphere_values in _read_array("spheres", data.get("spheres", []), Sphere):
        sphere_values.setdefault("density", fluid.rho)
        sphere_values.setdefault("ratio_cap", preset["ratio_cap"])
        sphere_values.setdefault("d_floor", preset["d_floor"])
        sphere_values.setdefault("shells", preset["shells"])
        sphere_values.setdefault("torque_arm", preset["torque_arm"])
        spheres.append(Sphere(**sphere_values))
    suspension = None
    if "suspension" in tables:
        suspension = _suspension(tables["suspension"], fluid, domain, walls, spheres, preset)
        spheres.extend(suspension[1])
        suspension = suspension[0]
    time_values = tables["time"]
    for key in DT_FACTOR_KEYS:  # the automatic dt's factors (issue 31)
        time_values.setdefault(key, preset["dt_factors"][key])
    time = Time(**time_values)
    output_values = tables.get("output", {})
    output_values.setdefault("every", time.t_end / 10)
    output = Output(**output_values)
    writers = [Writer(**values) for values in _read_array("writers", data.get("writers", []), Writer)]
    name = _convert("name", data.get("name", default_name), "str")
    description = _convert("description", data.get("description", ""), "str")
    return Scene(
        name=name,
        description=description,
        model=model,
        domain=domain,
        fluid=fluid,
        walls=tuple(walls),
        spheres=tuple(spheres),
        lubrication=Lubrication(**{"form": preset["lubrication_form"],
                                   "torques": preset["lubrication_torques"],
                                   **tables.get("lubrication", {})}),
        repulsion=Repulsion(**tables.get("repulsion", {})),
        time=time,
        output=output,
        guards=Guards(**tables.get("guards", {})),
        balance=Balance(**tables.get("balance", {})),
        shear=Shear(**tables["shear"]) if "shear" in tables else None,
        suspension=suspension,
        writers=tuple(writers),
    )


def _suspension(values, fluid, domain, walls, spheres, preset):
    """The [suspension] table and its spheres, placed at random (`placement.random_centres` or
    `placement.relaxed_centres`) around the scene's own spheres."""
    values.setdefault("density", fluid.rho)
    sus = Suspension(**values)
    periodic = [True, True, True]
    for w in walls:
        periodic["xyz".index(w.normal)] = False
    n = sphere_count(sus.phi, sus.radius, domain.size)
    try:
        place = relaxed_centres if sus.placement == "relaxed" else random_centres
        centres = place(n, sus.radius, domain.size, periodic, sus.seed, sus.min_gap,
                                 [(s.centre, s.radius) for s in spheres])
    except RuntimeError as err:
        raise SceneError(f"suspension.phi = {sus.phi!r}: {err} (lower phi or min_gap, or placement = "
                         "'relaxed')",
                         "suspension.phi") from None
    made = [Sphere(centre=tuple(float(v) for v in c), radius=sus.radius, density=sus.density,
                   ratio_cap=preset["ratio_cap"], d_floor=preset["d_floor"], shells=preset["shells"],
                   torque_arm=preset["torque_arm"])
            for c in centres]
    return sus, made


def _scenes_dir() -> Traversable:
    """The built-in scene directory shipped as package data (``sphve/scenes``)."""
    return resources.files("sphve") / "scenes"


def _builtin_files() -> dict[str, Traversable]:
    """Built-in scene name (file stem) -> resource, sorted by name."""
    root = _scenes_dir()
    if not root.is_dir():
        return {}
    entries = [e for e in root.iterdir() if e.name.endswith(".toml") and e.is_file()]
    return {e.name.removesuffix(".toml"): e for e in sorted(entries, key=lambda e: e.name)}


def _fits_int64(value: int) -> bool:
    """Whether an integer key fits in 64 bits (every one ends in numpy or HDF5 as an int64)."""
    return -(2**63) <= value < 2**63


def _parse_toml(text: str, label: str) -> dict[str, Any]:
    """Parse TOML text, reporting syntax errors against ``label`` (the file as the user named it)."""
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SceneError(f"scene file {label!r}: invalid TOML: {exc}") from None
    except RecursionError:  # the parser recurses per level of nested arrays or inline tables
        raise SceneError(f"scene file {label!r}: invalid TOML: arrays or inline tables nested too deeply "
                         "for the parser") from None


def _read_resource(resource: Traversable | Path, label: str) -> dict[str, Any]:
    """Read and parse one scene file, turning I/O and encoding failures into a :class:`SceneError`."""
    try:
        text = resource.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise SceneError(f"scene file {label!r}: invalid TOML: not UTF-8 ({exc.reason})") from None
    except OSError as exc:
        raise SceneError(f"scene file {label!r}: cannot read: {exc.strerror or exc}") from None
    return _parse_toml(text, label)


def _read_source(source: str | os.PathLike[str] | Mapping[str, Any]) -> tuple[dict[str, Any], str]:
    """Return the raw scene mapping (a private copy) and the name to use when the scene gives none."""
    if isinstance(source, Mapping):
        return copy.deepcopy(dict(source)), "scene"
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(
            f"scene source must be a path, a built-in name or a dict, not {type(source).__name__}"
        )
    label = os.fspath(source)
    path = Path(label)
    if path.is_file():
        return _read_resource(path, label), path.stem
    builtins = _builtin_files()
    if isinstance(source, str) and label in builtins:
        return _read_resource(builtins[label], f"{label}.toml"), label
    names = ", ".join(builtins) or "(none)"
    raise SceneError(f"no scene file or built-in scene named {label!r}; built-ins: {names}")


def _parse_override_value(text: str) -> Any:
    """Parse a --set value as TOML (numbers, lists, booleans, quoted strings), else keep the raw string."""
    if "\n" in text:
        return text
    try:
        parsed = tomllib.loads(f"v = {text}")
    except tomllib.TOMLDecodeError:
        return text
    except RecursionError:
        raise SceneError(f"--set value {text[:40]!r}...: nested too deeply for the TOML parser") from None
    return parsed["v"] if len(parsed) == 1 else text


def _is_index(part: str) -> bool:
    """Whether an override path part is a list index (a plain decimal integer, as in ``spheres.0.radius``)."""
    return part.isascii() and part.isdigit()


#: a path part with list indices in brackets, as the errors name them: ``spheres[0]``, ``grid[1][2]``
_INDEXED = re.compile(r"([^\[\]]+)((?:\[\s*[0-9]+\s*\])+)")


def _override_path(dotted: str, item: str) -> list[str]:
    """The path parts of override key ``dotted``: ``spheres[0].radius`` as ``spheres.0.radius`` (brackets at
    any depth); a part with malformed brackets is refused."""
    parts = []
    for part in (p.strip() for p in dotted.split(".")):
        if "[" not in part and "]" not in part:
            parts.append(part)
            continue
        m = _INDEXED.fullmatch(part)
        if not m:
            raise SceneError(f"invalid override {item!r}: {part!r} is not NAME[INDEX] with a whole-number "
                             "index, e.g. spheres[0].radius=1.2", dotted.strip())
        parts += [m.group(1).strip(), *re.findall(r"[0-9]+", m.group(2))]
    return parts


def _override_slot(node: Any, part: str, item: str, where: str) -> str | int:
    """The key or index ``part`` of override ``item`` names in ``node``, the value at ``where``."""
    name = repr(where) if where else "the top level"
    if _is_index(part):
        if not isinstance(node, list):
            raise SceneError(f"invalid override {item!r}: {name} is not a list", where or None)
        if int(part) >= len(node):
            raise SceneError(
                f"invalid override {item!r}: index {part} is out of range: {name} has {len(node)} entries",
                f"{where}.{part}",
            )
        return int(part)
    if not isinstance(node, dict):
        hint = f" (index its entries: {where}.0.{part})" if isinstance(node, list) else ""
        raise SceneError(f"invalid override {item!r}: {name} is not a table{hint}", where)
    return part


def apply_overrides(data: dict[str, Any], overrides: Sequence[str]) -> None:
    """Apply ``dotted.key=value`` strings to a raw scene mapping in place, creating tables as needed.

    A decimal path part indexes an existing list: ``spheres.0.radius=1.2`` (or ``spheres[0].radius=1.2``) sets
    the radius of the first ``[[spheres]]`` entry. Lists are never created or extended.
    """
    if isinstance(overrides, str):  # a lone string would otherwise be applied character by character
        overrides = (overrides,)
    for item in overrides:
        dotted, sep, text = item.partition("=")
        parts = _override_path(dotted, item)
        if not sep or not all(parts):
            raise SceneError(
                f"invalid override {item!r}: expected 'dotted.key=value'", dotted.strip() or None
            )
        node: Any = data
        for depth, part in enumerate(parts):
            slot = _override_slot(node, part, item, ".".join(parts[:depth]))
            if depth == len(parts) - 1:
                node[slot] = _parse_override_value(text.strip())
            elif isinstance(node, list) or slot in node:
                node = node[slot]
            elif _is_index(parts[depth + 1]):
                node = None  # a missing list: refused on the next part, without leaving an empty table behind
            else:
                node = node.setdefault(slot, {})


def scene_data(source: str | os.PathLike[str] | Mapping[str, Any]) -> dict[str, Any]:
    """The raw, unvalidated mapping of a scene file, built-in or dict (a private copy to edit and load)."""
    return _read_source(source)[0]


def load_scene(source: str | os.PathLike[str] | Mapping[str, Any], overrides: Sequence[str] = ()) -> Scene:
    """Load and validate a scene from a TOML path, a built-in scene name or a parsed dict, plus overrides.

    Raises :class:`SceneError` (one line, naming the dotted key and value) for any problem in the input.
    """
    data, default_name = _read_source(source)
    apply_overrides(data, overrides)
    _smoke_coarsen(data)
    return _build(data, default_name)


def _smoke_coarsen(data: dict[str, Any]) -> None:
    """In a smoke run (`SPHVE_SMOKE`, sphve/run/smoke.py) coarsen a large scene's lattice, saying so once."""
    from ..run import smoke

    before = data.get("domain", {}).get("dx") if isinstance(data.get("domain"), dict) else None
    k = smoke.coarsen(data)
    if k != 1.0:
        import logging

        logging.getLogger("sphve").info(f"smoke run: domain.dx {before!r} -> {data['domain']['dx']!r} "
                                        f"(x{k:g}, at most {smoke.max_particles():,} lattice sites)")


def builtin_scenes() -> dict[str, str]:
    """Built-in scene name -> first line of its description, for listings such as ``sphve scenes``."""
    result = {}
    for name, resource in _builtin_files().items():
        description = _read_resource(resource, f"{name}.toml").get("description", "")
        lines = str(description).strip().splitlines()
        result[name] = lines[0] if lines else ""
    return result


def _plain(value: Any) -> Any:
    """Turn a dataclass field value into a TOML/JSON/HDF5-friendly one (tuples become lists)."""
    return list(value) if isinstance(value, tuple) else value


def _table(obj: Any) -> dict[str, Any]:
    """One dataclass as a flat dict, leaving out unset optional (None) fields."""
    values = ((f.name, getattr(obj, f.name)) for f in dataclasses.fields(obj))
    return {name: _plain(value) for name, value in values if value is not None}


def json_safe(value: Any) -> Any:
    """A scene dict for strict JSON: +inf (an uncapped ratio_cap) as the string "inf", which the loader
    reads back; everything else unchanged."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [json_safe(v) for v in value]
    if isinstance(value, float) and math.isinf(value) and value > 0:
        return "inf"
    return value


def scene_to_dict(scene: Scene) -> dict[str, Any]:
    """The scene as a plain nested dict with every default resolved; ``load_scene`` of it gives it back."""
    out: dict[str, Any] = {"name": scene.name, "description": scene.description, "model": scene.model}
    for table in _TABLES:
        obj = getattr(scene, table)
        if obj is not None:
            out[table] = _table(obj)
    for name in _TABLE_OR_ARRAY:
        entries = getattr(scene, name)
        if len(entries) == 1:
            out[name] = _table(entries[0])
        elif entries:
            out[name] = [_table(entry) for entry in entries]
    for name in _ARRAYS:
        entries = getattr(scene, name)
        if name == "spheres" and scene.suspension is not None:  # [suspension] places the last ones
            sus = scene.suspension
            entries = entries[:len(entries) - sphere_count(sus.phi, sus.radius, scene.domain.size)]
        if entries:
            out[name] = [_table(entry) for entry in entries]
    return out
