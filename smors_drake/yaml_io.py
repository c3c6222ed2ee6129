"""Strict typed YAML: Drake's ``yaml_load_typed`` with errors that name file, key, value and type.

``yaml_load_typed`` rejects unknown keys and wrong types, but its messages do not say
where in the file they are, and a few inputs (a section with no value, a scalar where a
section belongs) surface as tracebacks. ``load_typed`` first walks the raw document
against the schema (dataclasses, Drake's serializable configs such as
``SimulatorConfig``, lists, and ``Union`` variants written as YAML tags, e.g.
``reference: !BouncingBall {...}``) and reports every problem on its own line, then
hands the text to ``yaml_load_typed``.
"""

import dataclasses
import math
import os
import types
import typing
from pathlib import Path
from typing import Any

from pydrake.common.yaml import yaml_load_data

NoneType = type(None)


class ParameterError(ValueError):
    """A parameter, scenario or study file is unusable; the message names file and key."""


def _fields(schema) -> dict:
    """name -> type of a dataclass or of a Drake config bound with DefAttributesUsingSerialize."""
    if dataclasses.is_dataclass(schema):
        hints = typing.get_type_hints(schema)
        return {f.name: hints.get(f.name, f.type) if isinstance(f.type, str) else f.type
                for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    if fields is not None:
        return {f.name: f.type for f in fields}
    return {}


def is_section(schema) -> bool:
    """True for a schema that is a mapping of named keys (dataclass or Drake config)."""
    return isinstance(schema, type) and bool(_fields(schema))


def union_args(schema) -> tuple:
    """The member types of a ``Union`` (or ``X | Y``) schema, else ()."""
    if typing.get_origin(schema) in (typing.Union, types.UnionType):
        return typing.get_args(schema)
    return ()


def tag_of(cls) -> str:
    """The YAML tag that selects ``cls`` in a Union: ``!ClassName``."""
    return "!" + cls.__name__


def _describe(schema) -> str:
    if schema is float:
        return "a number"
    if schema is int:
        return "an integer"
    if schema is bool:
        return "true or false"
    if schema is str:
        return "a string"
    if typing.get_origin(schema) is list:
        (item,) = typing.get_args(schema) or (Any,)
        return f"a list of {_describe(item).removeprefix('a ').removeprefix('an ')}s"
    if union_args(schema):
        members = [m for m in union_args(schema) if m is not NoneType]
        tags = ", ".join(tag_of(m) for m in members)
        return f"a tagged section ({tags})" + (" or null" if NoneType in union_args(schema) else "")
    if is_section(schema):
        return "a section of keys"
    return getattr(schema, "__name__", str(schema))


def check_document(raw: Any, schema, filename: str, prefix: str = "") -> list[str]:
    """Every key and type problem of ``raw`` (the YAML document) against ``schema``, one line each."""
    errors: list[str] = []
    _check(raw, schema, filename, prefix, errors)
    return errors


def _check(raw, schema, filename, key, errors) -> None:  # noqa: C901 (one dispatch over the schema kinds)
    where = f"{filename}: key '{key}'" if key else f"{filename}:"
    members = union_args(schema)
    if members:
        if raw is None:
            if NoneType not in members:
                errors.append(f"{where} has no value; expected {_describe(schema)}")
            return
        if not isinstance(raw, dict):
            errors.append(f"{where} = {raw!r}: expected {_describe(schema)}")
            return
        tag = raw.get("_tag")
        choices = [m for m in members if m is not NoneType]
        if tag is None:
            chosen = choices[0]
        else:
            chosen = next((m for m in choices if tag_of(m) == tag), None)
            if chosen is None:
                errors.append(f"{where}: unknown kind {tag}; allowed: {', '.join(tag_of(m) for m in choices)}")
                return
        _check({k: v for k, v in raw.items() if k != "_tag"}, chosen, filename, key, errors)
        return
    if is_section(schema):
        if raw is None:
            errors.append(f"{where} has no value; expected a section of keys ({', '.join(_fields(schema))})"
                          if key else f"{where} the file is empty; expected a mapping of keys")
            return
        if not isinstance(raw, dict):
            errors.append(f"{where} = {raw!r}: expected a section of keys ({', '.join(_fields(schema))})"
                          if key else f"{where} expected a mapping of keys at the top level, got {raw!r}")
            return
        if "_tag" in raw:
            errors.append(f"{where}: a kind tag {raw['_tag']} is not allowed here")
        fields = _fields(schema)
        for name, value in raw.items():
            if name == "_tag":
                continue
            path = f"{key}.{name}" if key else str(name)
            if name not in fields:
                errors.append(f"{filename}: unknown key '{path}'; allowed keys here: {', '.join(fields)}")
                continue
            _check(value, fields[name], filename, path, errors)
        return
    if typing.get_origin(schema) is list:
        if not isinstance(raw, list):
            errors.append(f"{where} = {raw!r}: expected {_describe(schema)}")
            return
        (item,) = typing.get_args(schema) or (Any,)
        for k, value in enumerate(raw):
            _check(value, item, filename, f"{key}[{k}]", errors)
        return
    if schema is float:
        if isinstance(raw, bool) or not (isinstance(raw, int | float) or _parses(raw, float)):
            errors.append(f"{where} = {raw!r}: expected a number")
        return
    if schema is int:
        if isinstance(raw, bool) or not (isinstance(raw, int) or (isinstance(raw, float) and raw.is_integer())
                                         or _parses(raw, int)):
            errors.append(f"{where} = {raw!r}: expected an integer")
        return
    if schema is bool:
        if not (isinstance(raw, bool) or raw in ("true", "false")):
            errors.append(f"{where} = {raw!r}: expected true or false")
        return
    if schema is str:
        if not isinstance(raw, str):
            errors.append(f"{where} = {raw!r}: expected a string")
        return


def _parses(raw, kind) -> bool:
    """Drake's loader reads a string such as '5.0e5' (PyYAML's YAML 1.1 leaves it a string) with
    Python's number parser; accept what it accepts."""
    if not isinstance(raw, str):
        return False
    try:
        kind(raw)
    except ValueError:
        return False
    return True


# A run records its effective scenario.yaml and its vehicle.yaml whole: each opens with one of these lines and
# closes with RECORD_END (a sweep's or study's copy of its definition closes with it too, jobs.rundir). Such
# a file without its last line was cut short (a disk fault, a hand): read as it stands, its missing keys would
# take their defaults and rerun another run without a word, so it is refused. The headers say "whole to its
# end line"; a run written before the end line existed (OLD_RECORD_HEADERS) is read as it stands.
RECORD_HEADERS = {
    "scenario": "# The effective scenario of this run (overrides applied, every key; whole to its end line); rerun "
                "it with\n#   smors simulate scenario.yaml --out NEW\n",
    "vehicle": "# Every vehicle parameter of this run (whole to its end line).\n",
}
OLD_RECORD_HEADERS = ("# The effective scenario of this run (overrides applied, every key); rerun it with\n"
                      "#   smors simulate scenario.yaml --out NEW\n", "# Every vehicle parameter of this run.\n")
RECORD_END = "# End of this record (a copy without this last line was cut short).\n"


def record_text(kind: str, body: str) -> str:
    """A recorded file's text: its header, ``body``, RECORD_END."""
    return RECORD_HEADERS[kind] + body + ("" if body.endswith("\n") else "\n") + RECORD_END


def record_body(text: str) -> str:
    """``text`` without a record's header and end lines (unchanged if it is not a record)."""
    for header in (*RECORD_HEADERS.values(), *OLD_RECORD_HEADERS):
        if text.startswith(header):
            text = text[len(header):]
            break
    return text[: -len(RECORD_END)] if text.endswith(RECORD_END) else text


def read_document(path: str | os.PathLike) -> tuple[str, Any]:
    """(text, raw document) of a YAML file, with variant tags as ``_tag`` keys; clear errors (a run's
    record cut short among them)."""
    path = Path(path)
    if path.is_dir():
        raise ParameterError(f"{path}: is a directory, expected a YAML file")
    if not path.is_file():
        raise ParameterError(f"{path}: file not found")
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as e:
        raise ParameterError(f"{path}: cannot read: {e}") from None
    first = text.split("\n", 1)[0]
    if any(first == h.split("\n", 1)[0] for h in RECORD_HEADERS.values()) and not text.endswith(RECORD_END):
        raise ParameterError(f"{path}: cut short: a run's recorded file ends with the line "
                             f"'{RECORD_END.strip()}', which this one lacks (its missing keys would take their "
                             "defaults); rerun from the scenario that made the run (its scenario_source.yaml)")
    return text, parse_text(text, str(path))


def parse_text(text: str, filename: str) -> Any:
    """The raw YAML document of ``text`` (tags as ``_tag``); malformed YAML is a ParameterError."""
    try:
        return yaml_load_data(text)
    except Exception as e:  # yaml.YAMLError and the constructor's errors on odd tags
        first = " ".join(str(e).split())
        raise ParameterError(f"{filename}: malformed YAML: {first}") from None


def load_typed(path: str | os.PathLike, schema: type, defaults: Any = None) -> Any:
    """Load ``path`` into a ``schema`` instance, strictly (unknown keys, wrong types and empty
    sections are errors naming file and key); keys the file does not give keep ``defaults``."""
    text, raw = read_document(path)
    return load_text(text, raw, schema, str(path), defaults)


def load_text(text: str, raw: Any, schema: type, filename: str, defaults: Any = None) -> Any:
    """Check ``raw`` against ``schema`` and load ``text`` into a ``schema`` instance (see ``load_typed``)."""
    from pydrake.common.yaml import yaml_load_typed

    errors = check_document(raw, schema, filename)
    if errors:
        raise ParameterError("\n".join(errors))
    try:
        return yaml_load_typed(schema=schema, data=text, defaults=defaults if defaults is not None else schema())
    except (RuntimeError, ValueError, TypeError) as e:
        raise ParameterError(f"{filename}: {e}") from None


def finite(value) -> bool:
    """True for a finite int or float (not a bool)."""
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


_UNITS = (("kgm2", "kg m^2"), ("N_s2", "N s^2"), ("Nm_per_rad", "N m/rad"), ("Nms_per_rad", "N m s/rad"),
          ("Nm_per_m", "N m/m"), ("Nms_per_m", "N m s/m"), ("N_per_m", "N/m"), ("Ns_per_m", "N s/m"),
          ("s_per_m", "s/m"), ("kg_m3", "kg/m^3"), ("rpm_per_V", "rpm/V"), ("mps2", "m/s^2"), ("mps", "m/s"),
          ("radps", "rad/s"), ("Nm", "N m"), ("kg", "kg"), ("rad", "rad"), ("deg", "deg"), ("Pa", "Pa"),
          ("ohm", "ohm"), ("N", "N"), ("A", "A"), ("m", "m"), ("s", "s"))


def unit_of(key: str) -> str:
    """The unit a key's name carries (``hub.mass_kg`` -> kg), or ''."""
    leaf = key.rsplit(".", 1)[-1].split("[", 1)[0]
    for suffix, unit in _UNITS:
        if leaf.endswith("_" + suffix):
            return unit
    return ""


class Checker:
    """Collects range errors, one line each: ``file: key 'k' = v is out of range; allowed: ...``."""

    def __init__(self, filename: str):
        self.filename = filename
        self.errors: list[str] = []

    def require(self, ok: bool, key: str, value: Any, allowed: str) -> bool:
        if not ok:
            self.errors.append(f"{self.filename}: key '{key}' = {value!r} is out of range; allowed: {allowed}")
        return bool(ok)

    def number(self, key: str, value, lo=-math.inf, hi=math.inf, lo_open=False, hi_open=False,
               allowed: str | None = None) -> bool:
        """A finite number in [lo, hi] (open ends where asked)."""
        ok = finite(value) and (value > lo if lo_open else value >= lo) and (value < hi if hi_open else value <= hi)
        if allowed is None:
            unit = unit_of(key)
            unit = f" {unit}" if unit else ""
            if lo == -math.inf and hi == math.inf:
                allowed = "a finite number"
            elif hi == math.inf:
                allowed = f"{'>' if lo_open else '>='} {lo:g}{unit}"
            elif lo == -math.inf:
                allowed = f"{'<' if hi_open else '<='} {hi:g}{unit}"
            else:
                allowed = f"{lo:g} {'<' if lo_open else '<='} x {'<' if hi_open else '<='} {hi:g}{unit}"
        return self.require(ok, key, value, allowed)

    def positive(self, key: str, value) -> bool:
        return self.number(key, value, 0.0, lo_open=True)

    def nonnegative(self, key: str, value) -> bool:
        return self.number(key, value, 0.0)

    def vector(self, key: str, value, n: int, lo=-math.inf, hi=math.inf, allowed: str | None = None) -> bool:
        ok = isinstance(value, list) and len(value) == n and all(finite(v) and lo <= v <= hi for v in value)
        if allowed is None:
            bounds = "" if (lo, hi) == (-math.inf, math.inf) else f" in [{lo:g}, {hi:g}]"
            allowed = f"{n} finite numbers{bounds}"
        return self.require(ok, key, value, allowed)

    def choice(self, key: str, value, choices) -> bool:
        return self.require(value in choices, key, value, " or ".join(str(c) for c in choices))

    def raise_if_any(self) -> None:
        if self.errors:
            raise ParameterError("\n".join(self.errors))


def spec(default=dataclasses.MISSING, *, factory=None, lo=None, hi=None, lo_open=False, hi_open=False,
         choices=None, length=None, allow_empty=False, allowed=None):
    """A dataclass field with its allowed values in its metadata (the one place they are written).

    ``lo``/``hi`` (with open ends) bound a number or every element of a list; ``length`` fixes a
    list's length (``allow_empty``: or empty); ``choices`` lists a string's values; ``allowed``
    overrides the wording of the range in error messages. ``check_schema`` validates by these,
    and the option matrix (tests/test_options.py) tests every field at the ends of its range.
    """
    metadata = {"lo": lo, "hi": hi, "lo_open": lo_open, "hi_open": hi_open, "choices": choices, "length": length,
                "allow_empty": allow_empty, "allowed": allowed}
    if factory is not None:
        return dataclasses.field(default_factory=factory, metadata=metadata)
    return dataclasses.field(default=default, metadata=metadata)


def field_spec(f: dataclasses.Field) -> dict | None:
    """The ``spec`` metadata of a dataclass field (None where it has none)."""
    return dict(f.metadata) if "choices" in f.metadata else None


def check_schema(check: "Checker", obj, prefix: str = "") -> None:
    """Check every ``spec`` field of the dataclass ``obj`` (recursively) against its metadata."""
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(value):
            check_schema(check, value, key + ".")
            continue
        s = field_spec(f)
        if s is None:
            continue
        if s["choices"] is not None:
            check.choice(key, value, s["choices"])
            continue
        lo = -math.inf if s["lo"] is None else s["lo"]
        hi = math.inf if s["hi"] is None else s["hi"]
        if isinstance(value, list):
            if not value and s["allow_empty"]:
                continue
            n = s["length"]
            bounds = f" in {'(' if s['lo_open'] else '['}{lo:g}, {hi:g}{')' if s['hi_open'] else ']'}" \
                if (lo, hi) != (-math.inf, math.inf) else ""
            allowed = s["allowed"] or (("empty or " if s["allow_empty"] else "")
                                       + (f"{n} " if n else "a list of ") + f"finite numbers{bounds}")
            ok = isinstance(value, list) and (n is None or len(value) == n) and all(
                finite(v) and (v > lo if s["lo_open"] else v >= lo) and (v < hi if s["hi_open"] else v <= hi)
                for v in value)
            check.require(ok, key, value, allowed)
        elif isinstance(value, bool):
            continue
        elif isinstance(value, int | float):
            check.number(key, value, lo, hi, s["lo_open"], s["hi_open"], s["allowed"])


def schema_leaves(schema, prefix: str = ""):
    """Yield (key, type, spec or None) for every leaf field of the dataclass ``schema``, recursing
    into its dataclass sections (not into Drake configs or variant parts)."""
    for name, typ in _fields(schema).items():
        key = f"{prefix}{name}"
        if dataclasses.is_dataclass(typ):
            yield from schema_leaves(typ, key + ".")
            continue
        f = next(f for f in dataclasses.fields(schema) if f.name == name)
        yield key, typ, field_spec(f)


class _NoKind:
    """Stands first in every variant Union while a scenario is dumped (nothing is an instance of it)."""


def _variant_fields(schema, seen=None) -> list:
    """The dataclass fields (reachable from ``schema``) whose type is a Union of dataclass kinds."""
    seen = set() if seen is None else seen
    if schema in seen or not dataclasses.is_dataclass(schema):
        return []
    seen.add(schema)
    out = []
    for f in dataclasses.fields(schema):
        members = [m for m in union_args(f.type) if m is not type(None)]
        if members and all(dataclasses.is_dataclass(m) for m in members):
            out.append(f)
            for m in members:
                out += _variant_fields(m, seen)
        elif isinstance(f.type, type):
            out += _variant_fields(f.type, seen)
    return out


def scenario_yaml(scenario) -> str:
    """A scenario (``scenario.Scenario``) as YAML, every key, every variant with its tag: loads back to an equal
    one. Drake's dump writes a Union value as the first member it is an instance of, and the first member
    without a tag; so while dumping, each variant Union starts with a type nothing is an instance of and lists
    subclasses before their bases (a plugin's subclass of a built-in kind keeps its own tag and fields)."""
    from pydrake.common.yaml import yaml_dump_typed

    fields = _variant_fields(type(scenario))
    saved = [f.type for f in fields]
    try:
        for f in fields:
            members = [m for m in union_args(f.type) if m is not type(None)]
            ordered = sorted(members, key=lambda m: -len(m.__mro__))  # stable: deeper subclasses first
            optional = (type(None),) if type(None) in union_args(f.type) else ()
            f.type = typing.Union[(_NoKind, *ordered, *optional)]  # noqa: UP007 (built at runtime)
        return yaml_dump_typed(scenario)
    finally:
        for f, t in zip(fields, saved, strict=True):
            f.type = t


def vehicle_yaml(params) -> str:
    """Every vehicle parameter (``params.VehicleParams``) as YAML (loads back to equal parameters)."""
    from pydrake.common.yaml import yaml_dump_typed

    return yaml_dump_typed(params)


def untagged_variants(raw: Any, schema, prefix: str = "") -> list[str]:
    """The keys of ``raw`` whose schema is a Union of variant kinds but whose section names no kind (tag)."""
    out = []
    if not isinstance(raw, dict):
        return out
    if union_args(schema):
        if "_tag" not in raw:
            return [prefix]
        chosen = next((m for m in union_args(schema) if tag_of(m) == raw["_tag"]), None)
        return untagged_variants({k: v for k, v in raw.items() if k != "_tag"}, chosen, prefix) if chosen else out
    if not is_section(schema):
        return out
    fields = _fields(schema)
    for name, value in raw.items():
        if name in fields:
            out += untagged_variants(value, fields[name], f"{prefix}.{name}" if prefix else str(name))
    return out


def fingerprint_texts(loaded) -> tuple[str, str]:
    """What a loaded scenario's fingerprint hashes: (the effective scenario's YAML without where its
    vehicle and plugin files sit and without the runs it is compared with, the vehicle's YAML). What the
    files hold counts (the vehicle's parameters are in the second text; a plugin's variant is in the first
    as its tag and fields)."""
    import copy

    scenario = copy.deepcopy(loaded.scenario)
    scenario.vehicle_file, scenario.plugins, scenario.compare_with = "", [], []
    return scenario_yaml(scenario), vehicle_yaml(loaded.params)


def fingerprint_digest(scenario_text: str, vehicle_text: str) -> str:
    """sha256 of the two texts of ``fingerprint_texts``, concatenated."""
    import hashlib

    return hashlib.sha256((scenario_text + vehicle_text).encode()).hexdigest()


def scenario_fingerprint(loaded) -> str:
    """The fingerprint of a loaded scenario (a ``scenario.LoadedScenario``, overrides applied): equal for
    two loads that simulate the same run. A run's metrics.json records it as ``parameter_hash``; a
    study's or sweep's finished point is kept on resume only while its inputs have the same one.

    It sits here, beside the YAML dumps it hashes, on the floor every other one can import."""
    return fingerprint_digest(*fingerprint_texts(loaded))
