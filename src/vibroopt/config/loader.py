"""The config file: ``Config`` (every section), the YAML loader and its one-line errors.

A config is in config units (masses kg, lengths m, angles deg, rotation speeds rpm, times
s). Every way it can be wrong surfaces as one ``ConfigError`` naming the file, the dotted
key path and the problem, e.g. ``configs/x.yaml: gear.eccentricity: must be < 1, got 1.2``.
"""
from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any, Optional, get_args

import yaml
from pydantic import BaseModel, ValidationError, model_validator
from pydantic_core import PydanticCustomError

from .base import ConfigError
from .calibration import CalibrationConfig
from .design import DesignConfig
from .design_flow import IdealDragConfig, MatchSternConfig, check_design_flow
from .search import AlgorithmConfig, SearchConfig, check_against_design


class Config(DesignConfig):
    """A whole config file. Top-level sections beyond the design go here (search:, algorithm:)."""

    calibration: Optional[CalibrationConfig] = None

    @model_validator(mode="after")
    def _calibration_bounds_are_valid_designs(self, info):
        # each bound must itself make a valid design: the schema's ranges apply to it
        if self.calibration is None:
            return self
        for name, bounds in self.calibration.parameters.items():
            section, key = name.split(".")
            for bound in bounds:
                data = {k: v for k, v in self.to_dict().items() if k in DesignConfig.model_fields}
                data.setdefault(section, {})[key] = int(bound) if key == "n_split" else bound
                try:
                    DesignConfig.model_validate(data, context=info.context)
                except ValidationError as exc:
                    _, problem = _describe(exc.errors()[0])
                    raise PydanticCustomError("bound_invalid", "{problem}", {
                        "problem": f"bound {bound:g} makes an invalid design: {problem}",
                        "key": f"calibration.parameters.{name}"}) from None
        return self

    # the optimiser's sections (vibroopt.search.schema); absent for a one-design config
    search: Optional[SearchConfig] = None
    algorithm: Optional[AlgorithmConfig] = None
    # the two-phase design workflow (vibroopt.search.design_flow_schema): ideal-drag, match-stern
    ideal_drag: Optional[IdealDragConfig] = None
    match_stern: Optional[MatchSternConfig] = None

    @model_validator(mode="after")
    def _design_flow_against_design(self):
        check_design_flow(self.ideal_drag, self.match_stern, self)
        return self

    @model_validator(mode="after")
    def _search_against_design(self):
        check_against_design(self.search, self.algorithm, self)
        return self


# ---------------------------------------------------------------------------------------
# YAML loading


class _Loader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that rejects duplicate keys and reads 1e3 as a number.

    PyYAML follows YAML 1.1, where ``540e3`` (no dot) is a string; configs write ratings
    that way, so the YAML 1.2 float form is added.
    """

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"duplicate key {key!r}", key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _read_yaml(path: Path):
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    try:
        return yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader is a SafeLoader
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = exc.problem or exc.context or "invalid YAML"
        kind = "" if isinstance(exc, yaml.constructor.ConstructorError) else "YAML syntax error: "
        raise ConfigError(f"{path}: {where}{kind}{problem}") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: YAML syntax error: {' '.join(str(exc).split())}") from None


#: pydantic's bound errors: (operator, context key)
_BOUNDS = {"less_than": ("<", "lt"), "less_than_equal": ("<=", "le"),
           "greater_than": (">", "gt"), "greater_than_equal": (">=", "ge")}
#: the other pydantic error kinds, in config words
_PROBLEMS = {
    "extra_forbidden": "unknown key",
    "missing": "missing required key",
    **dict.fromkeys(("float_type", "float_parsing"), "must be a number, got {value!r}"),
    **dict.fromkeys(("int_type", "int_parsing", "int_from_float"), "must be an integer, got {value!r}"),
    "finite_number": "must be a finite number, got {value!r}",
    "string_type": "must be a string, got {value!r}",
    "list_type": "must be a list, got {value!r}",
    **dict.fromkeys(("model_type", "dict_type", "model_attributes_type"), "must be a mapping of keys, got {value!r}"),
    "literal_error": "must be one of {expected}, got {value!r}",
}


def _describe(error) -> tuple[str, str]:
    """(dotted key path, problem) of one pydantic error, in config words."""
    kind, ctx, value = error["type"], error.get("ctx") or {}, error.get("input")
    loc = ".".join(str(p) if isinstance(p, str) else f"[{p}]" for p in error["loc"]).replace(".[", "[")
    if "key" in ctx:  # our own errors name the key below the model that raised them
        loc = f"{loc}.{ctx['key']}" if loc else ctx["key"]
    if kind in _BOUNDS:
        op, name = _BOUNDS[kind]
        problem = f"must be {op} {ctx[name]:g}, got {value:g}"
    elif kind in _PROBLEMS:
        problem = _PROBLEMS[kind].format(value=value, expected=ctx.get("expected"))
    else:
        problem = error["msg"]
    return loc, problem


def _suggestion(model, loc) -> str:
    """' (did you mean 'x'?)' for an unknown key close to a known one, else ''."""
    for part in loc[:-1]:
        field = model.model_fields.get(part) if isinstance(part, str) else None
        if field is None:
            return ""
        inner = [t for t in (field.annotation, *get_args(field.annotation))
                 if isinstance(t, type) and issubclass(t, BaseModel)]
        if not inner:
            return ""
        model = inner[0]
    close = difflib.get_close_matches(str(loc[-1]), list(model.model_fields), n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def validate_config(data: Any, base_dir: Path | str = ".", source: str = "config",
                    model: type[Config] = Config) -> Config:
    """Validate a config mapping (as read from YAML) into ``model``.

    ``base_dir`` is the folder relative drag tables are resolved against; ``source`` names
    the config in error messages. Raises ``ConfigError`` with one line.
    """
    if data is None:
        raise ConfigError(f"{source}: the config is empty")
    if not isinstance(data, dict):
        raise ConfigError(f"{source}: must be a mapping of sections (vessel:, rotor:, ...), got {type(data).__name__}")
    try:
        return model.model_validate(data, context={"base_dir": Path(base_dir)})
    except ValidationError as exc:
        errors = exc.errors()
        # a misspelt key also makes its right spelling "missing": report the misspelling
        first = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
        loc, problem = _describe(first)
        if first["type"] == "extra_forbidden":
            problem += _suggestion(model, first["loc"])
        raise ConfigError(f"{source}: {loc}: {problem}" if loc else f"{source}: {problem}") from None


def load_config(path: Path | str) -> Config:
    """Read, check and resolve a YAML config file. Raises ``ConfigError`` (one line)."""
    path = Path(path)
    return validate_config(_read_yaml(path), base_dir=path.parent, source=str(path))


__all__ = ["Config", "load_config", "validate_config"]
