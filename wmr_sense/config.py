"""YAML files -> validated objects.  Every problem names the file and the dotted field path.

Conventions: SI units; a key ending in ``_deg`` is in degrees (models convert to radians);
relative paths inside a file are resolved against that file's folder, then the project root.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import ConfigError

PROJECT_ROOT = Path(__file__).resolve().parent.parent

PositiveFloat = Annotated[float, Field(gt=0.0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, Field(ge=0.0, allow_inf_nan=False)]
Finite = Annotated[float, Field(allow_inf_nan=False)]
Probability = Annotated[float, Field(ge=0.0, le=1.0, allow_inf_nan=False)]
Vec2 = tuple[Finite, Finite]
Vec3 = tuple[Finite, Finite, Finite]


class StrictModel(BaseModel):
    """Base of every config model: unknown keys and non-finite numbers are errors."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=False)


M = TypeVar("M", bound=BaseModel)


def load_yaml(path: str | Path) -> dict[str, Any]:
    """Read a YAML mapping; a missing file, bad syntax or a non-mapping is a ConfigError."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(str(path), "", "file not found")
    try:
        with p.open("r", encoding="utf-8") as fh:
            data = yaml.safe_load(fh)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1})" if mark is not None else ""
        raise ConfigError(str(path), "", f"not valid YAML{where}") from None
    except (UnicodeDecodeError, OSError) as exc:
        raise ConfigError(str(path), "", f"cannot read file: {exc.__class__.__name__}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "the file must hold a mapping (key: value) at the top level")
    return data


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


def _describe(err: dict) -> str:
    kind = err.get("type", "")
    msg = err.get("msg", "invalid value")
    if kind == "extra_forbidden":
        return "unknown key (check the spelling; see docs for the allowed keys)"
    if kind == "missing":
        return "required field is missing"
    if kind == "finite_number":
        return "must be a finite number (no inf or nan)"
    return msg


def validation_problems(exc: ValidationError, file: str, prefix: str = "", data: Any = None) -> list[ConfigError]:
    """Every error of a pydantic ValidationError as ConfigErrors naming file and field."""
    problems = []
    for err in exc.errors():
        loc = _real_loc(tuple(err.get("loc", ())), data)
        problems.append(ConfigError(file, _loc_to_field(loc, prefix), _describe(err)))
    return problems


def parse(model: type[M], data: Any, file: str | Path, prefix: str = "") -> M:
    """Validate ``data`` as ``model``; raise the first problem as a ConfigError (all in ``.problems``)."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        problems = validation_problems(exc, str(file), prefix, data)
        first = problems[0]
        first.problems = problems  # type: ignore[attr-defined]
        raise first from None


def resolve_path(ref: str | Path, base_file: str | Path | None = None) -> Path:
    """Resolve a file reference relative to the referring file's folder, then the project root."""
    p = Path(ref)
    if p.is_absolute():
        return p
    if base_file is not None:
        cand = Path(base_file).resolve().parent / p
        if cand.exists():
            return cand
    return PROJECT_ROOT / p


def deg(value: float) -> float:
    """Degrees to radians, for ``_deg`` keys."""
    return math.radians(value)
