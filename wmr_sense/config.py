"""YAML files -> validated objects.  Every problem names the file and the dotted field path.

Conventions: SI units; a key ending in ``_deg`` is in degrees (models convert to radians);
relative paths inside a file are resolved against that file's folder, then the project root.
"""
from __future__ import annotations

import difflib
import functools
import importlib.resources
import math
import os
import typing
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError

from .errors import ConfigError

SHIPPED_FOLDERS = ("worlds", "robots", "sensors", "estimators", "scenarios", "studies")


def _shipped_root() -> Path:
    """The folder holding the shipped ``worlds/``, ``robots/``, ``sensors/``, ``estimators/``,
    ``scenarios/`` and ``studies/``: the package data ``wmr_sense/data`` of an installed wheel
    (found through :mod:`importlib.resources`), or the checkout the package runs from (where those
    top-level folders are the source the wheel's copy is built from)."""
    shipped = Path(str(importlib.resources.files("wmr_sense") / "data"))
    if shipped.is_dir():
        return shipped
    return Path(__file__).resolve().parent.parent


PROJECT_ROOT = _shipped_root()

MAX_MAGNITUDE = 1.0e12     # config numbers beyond this are typos (and overflow squares and products)
MIN_MAGNITUDE = 1.0e-12    # a size, sigma, rate or time constant below this (but not 0) overflows its inverse


def _not_huge(x: float) -> float:
    if abs(x) > MAX_MAGNITUDE:
        raise ValueError(f"magnitude must be at most {MAX_MAGNITUDE:g}")
    return x


def _sane_size(x: float) -> float:
    if x != 0.0 and not MIN_MAGNITUDE <= x <= MAX_MAGNITUDE:
        raise ValueError(f"must lie between {MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g} (or be 0)")
    return x


PositiveFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False), AfterValidator(_sane_size)]
NonNegFloat = Annotated[float, Field(ge=0.0, allow_inf_nan=False), AfterValidator(_sane_size)]
Finite = Annotated[float, Field(allow_inf_nan=False), AfterValidator(_not_huge)]
Probability = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]
Vec2 = tuple[Finite, Finite]
Vec3 = tuple[Finite, Finite, Finite]
MAX_COORD_M = 1.0e6        # a place beyond +-1000 km is a mistake (and loses float32 precision)
MAX_TIME_S = 1.0e6         # durations, ramps, periods, time constants (about 11.6 days)
Coord = Annotated[float, Field(ge=-MAX_COORD_M, le=MAX_COORD_M, allow_inf_nan=False)]
Point2 = tuple[Coord, Coord]
Duration = Annotated[float, Field(gt=0.0, le=MAX_TIME_S, allow_inf_nan=False)]


class StrictModel(BaseModel):
    """Base of every config model: unknown keys and non-finite numbers are errors."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=False)


M = TypeVar("M", bound=BaseModel)


MAX_FILE_BYTES = 2 * 1024 * 1024   # a config file is text a person writes: a few kB
MAX_DEPTH = 64                      # nesting levels of a YAML document
MAX_NODES = 200_000                 # values after expanding every alias (stops "billion laughs")
MAX_INT_DIGITS = 30                 # longer integers are not even converted (slow)
_REFUSED_TAGS = ("binary", "timestamp", "set", "omap", "pairs")


class _YamlRefused(Exception):
    """A document that parses but is not a plain config mapping (too deep, too big, odd types)."""

    def __init__(self, message: str, mark=None):
        where = f" (line {mark.line + 1})" if mark is not None else ""
        super().__init__(message + where)


class ConfigLoader(yaml.SafeLoader):
    """YAML for config files: plain values only (mappings with text keys, lists, text, numbers,
    booleans, null), no duplicate keys, bounded nesting, bounded alias expansion."""

    # a plain date stays text: config files hold no dates
    yaml_implicit_resolvers = {
        first: [(tag, rx) for tag, rx in resolvers if tag != "tag:yaml.org,2002:timestamp"]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }

    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            return super().compose_node(parent, index)
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _YamlRefused(f"nested deeper than {MAX_DEPTH} levels", self.peek_event().start_mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            if not isinstance(key, str):
                raise _YamlRefused(f"a key must be a name (text), not {type(key).__name__}", key_node.start_mark)
            if key in seen:
                raise _YamlRefused(f"key '{key}' is given twice (first on line {seen[key] + 1})",
                                   key_node.start_mark)
            seen[key] = key_node.start_mark.line
        return super().construct_mapping(node, deep)

    def construct_yaml_int(self, node):
        value = super().construct_yaml_int(node) if len(str(node.value)) <= MAX_INT_DIGITS else None
        if value is None or abs(value) > 2**63 - 1:
            raise _YamlRefused("integer beyond 64 bits", node.start_mark)
        return value

    def refuse_tag(self, node):
        raise _YamlRefused(f"values of type {node.tag.rsplit(':', 1)[-1]} are not allowed "
                           "(only text, numbers, booleans, lists and mappings)", node.start_mark)


ConfigLoader.add_constructor("tag:yaml.org,2002:int", ConfigLoader.construct_yaml_int)
for _tag in _REFUSED_TAGS:
    ConfigLoader.add_constructor(f"tag:yaml.org,2002:{_tag}", ConfigLoader.refuse_tag)
ConfigLoader.add_constructor(None, ConfigLoader.refuse_tag)


def _expanded_size(root) -> int:
    """How many values the document holds once every alias is expanded (a cycle is refused)."""
    size: dict[int, int] = {}
    stack: list = [(root, False)]
    open_ids: set[int] = set()
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            open_ids.discard(key)
            kids = node.value if isinstance(node, yaml.SequenceNode) else [n for kv in node.value for n in kv]
            size[key] = min(MAX_NODES + 1, 1 + sum(size[id(k)] for k in kids))
            continue
        if key in size:
            continue
        if isinstance(node, yaml.ScalarNode):
            size[key] = 1
            continue
        if key in open_ids:
            raise _YamlRefused("an alias refers to the value that holds it (a cycle)", node.start_mark)
        open_ids.add(key)
        stack.append((node, True))
        kids = node.value if isinstance(node, yaml.SequenceNode) else [n for kv in node.value for n in kv]
        stack.extend((k, False) for k in kids if id(k) not in size)
    return size[id(root)]


def parse_yaml_text(text: str) -> Any:
    """Parse one YAML document with :class:`ConfigLoader`; raises ``yaml.YAMLError`` or a refusal."""
    loader = ConfigLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if _expanded_size(node) > MAX_NODES:
            raise _YamlRefused(f"more than {MAX_NODES} values once aliases are expanded")
        return loader.construct_document(node)
    finally:
        loader.dispose()


def did_you_mean(p: Path) -> str:
    """`` (did you mean 'x.yaml'?)`` for the closest existing name in ``p``'s folder, or ''."""
    try:
        names = [e.name for _, e in zip(range(2000), os.scandir(p.parent))]
    except (OSError, ValueError):
        return ""
    best = difflib.get_close_matches(p.name, names, n=1, cutoff=0.75)
    return f" (did you mean '{best[0]}'?)" if best else ""


def is_file(path: str | Path) -> bool:
    """``Path.is_file`` that answers False for names the OS refuses (too long, NUL bytes)."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


def _read_text(path: str | Path, file: str, field: str, what: str) -> str:
    p = Path(path)
    if not is_file(p):
        raise ConfigError(file, field, f"{what} not found: {path}{did_you_mean(p)}")
    try:
        if p.stat().st_size > MAX_FILE_BYTES:
            raise ConfigError(str(path), "", f"file larger than {MAX_FILE_BYTES // (1024 * 1024)} MB "
                                             "(a config file is text)")
        with p.open("r", encoding="utf-8") as fh:
            return fh.read(MAX_FILE_BYTES + 1)
    except UnicodeDecodeError:
        raise ConfigError(str(path), "", "not UTF-8 text") from None
    except (OSError, ValueError) as exc:
        raise ConfigError(str(path), "", f"cannot read file: {exc.__class__.__name__}") from None


def load_yaml(path: str | Path, referrer: str | None = None, field: str = "", what: str = "file") -> dict[str, Any]:
    """Read a YAML mapping; a missing file, bad syntax or a non-mapping is a ConfigError.
    A missing file is reported against ``referrer`` at ``field`` when a file refers to it."""
    text = _read_text(path, referrer or str(path), field if referrer else "", what)
    try:
        data = parse_yaml_text(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(str(path), "", f"not valid YAML{where}") from None
    except _YamlRefused as exc:
        raise ConfigError(str(path), "", str(exc)) from None
    except (ValueError, OverflowError):   # e.g. a number PyYAML cannot convert
        raise ConfigError(str(path), "", "not valid YAML (a value cannot be converted)") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "the file must hold a mapping (key: value) at the top level")
    return data


def load_ref(ref: str | Path, referrer: str, field: str, what: str = "file") -> tuple[dict[str, Any], Path]:
    """A file a config file refers to at ``field``: resolved (see :func:`resolve_path`) and read."""
    path = resolve_path(ref, referrer)
    return load_yaml(path, referrer, field, what), path


def _real_loc(loc: tuple, data: Any) -> tuple:
    """Keep the parts of a pydantic error location that are keys or indices of the data;
    drop the validator tags pydantic adds for unions and constrained types."""
    if data is None:
        return tuple(x for x in loc if not (isinstance(x, str) and ("[" in x or "-" in x)))
    out, node = [], data
    for item in loc:
        if isinstance(node, dict) and item in node:
            out.append(item)
            node = node[item]
        elif isinstance(node, (list, tuple)) and isinstance(item, int) and 0 <= item < len(node):
            out.append(item)
            node = node[item]
        elif not isinstance(node, (dict, list, tuple)) or (isinstance(item, str) and ("[" in item or "-" in item)):
            continue
        elif isinstance(node, dict) and isinstance(item, str) and item in [v for v in node.values() if isinstance(v, str)]:
            continue   # the tag of a discriminated union (the value of its discriminator field)
        else:
            out.append(item)   # a missing key: name it
            node = None
    return tuple(out)


def _loc_to_field(loc: tuple, prefix: str) -> str:
    parts = [prefix] if prefix else []
    for item in loc:
        if isinstance(item, int):
            if parts:
                parts[-1] = f"{parts[-1]}[{item}]"
            else:
                parts.append(f"[{item}]")
        else:
            parts.append(str(item))
    return ".".join(parts)


@functools.lru_cache(maxsize=None)
def field_names(model: type[BaseModel]) -> frozenset[str]:
    """Every key a model and the models nested in its fields accept (for spelling hints)."""
    names: set[str] = set()
    todo, seen = [model], set()
    while todo:
        t = todo.pop()
        if id(t) in seen:
            continue
        seen.add(id(t))
        if isinstance(t, type) and issubclass(t, BaseModel):
            names.update(t.model_fields)
            todo.extend(f.annotation for f in t.model_fields.values())
        else:
            todo.extend(typing.get_args(t))
    return frozenset(names)


def _describe(err: dict, model: type[BaseModel] | None) -> str:
    kind = err.get("type", "")
    msg = err.get("msg", "invalid value")
    if kind == "extra_forbidden":
        loc = err.get("loc", ())
        key = loc[-1] if loc else None
        best = difflib.get_close_matches(key, sorted(field_names(model)), n=1, cutoff=0.6) \
            if model is not None and isinstance(key, str) else []
        hint = f"did you mean '{best[0]}'?" if best else "check the spelling; see docs for the allowed keys"
        return f"unknown key ({hint})"
    if kind == "missing":
        return "required field is missing"
    if kind == "finite_number":
        return "must be a finite number (no inf or nan)"
    return msg


def validation_problems(exc: ValidationError, file: str, prefix: str = "", data: Any = None,
                        model: type[BaseModel] | None = None) -> list[ConfigError]:
    """Every error of a pydantic ValidationError as ConfigErrors naming file and field."""
    problems = []
    for err in exc.errors(include_url=False, include_input=False):
        loc = _real_loc(tuple(err.get("loc", ())), data)
        problems.append(ConfigError(file, _loc_to_field(loc, prefix), _describe(err, model)))
    return problems


def parse(model: type[M], data: Any, file: str | Path, prefix: str = "") -> M:
    """Validate ``data`` as ``model``; raise the first problem as a ConfigError (all in ``.problems``)."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = validation_problems(exc, str(file), prefix, data, model)
        first = problems[0]
        first.problems = problems  # type: ignore[attr-defined]
        raise first from None


def resolve_path(ref: str | Path, base_file: str | Path | None = None) -> Path:
    """Resolve a file reference relative to the referring file's folder (without one: the working
    folder), then the shipped data (:data:`PROJECT_ROOT`): ``sensors/gyro_mems.yaml`` names a
    shipped spec from any folder."""
    p = Path(ref)
    if p.is_absolute():
        return p
    if base_file is None:
        try:
            if p.exists():
                return p
        except (OSError, ValueError):
            pass
    else:
        try:
            cand = Path(base_file).resolve().parent / p
            if cand.exists():
                return cand
        except (OSError, ValueError, RuntimeError):   # a name the OS refuses, a symlink loop
            pass
    return PROJECT_ROOT / p


def resolve_shipped(ref: str | Path, folder: str) -> Path:
    """A file named on the command line or in the API: an existing path (relative to the working
    directory), else a shipped file: ``default`` or ``default.yaml`` in ``folder`` (e.g.
    ``scenarios``), or a path relative to the shipped data (``scenarios/default.yaml``).
    Returns the path as given when none exists, so the caller reports it as not found."""
    p = Path(ref)
    if is_file(p) or p.is_absolute():
        return p
    for cand in (PROJECT_ROOT / folder / p, PROJECT_ROOT / folder / f"{p}.yaml", PROJECT_ROOT / p):
        if is_file(cand):
            return cand
    return p


def deg(value: float) -> float:
    """Degrees to radians, for ``_deg`` keys."""
    return math.radians(value)
