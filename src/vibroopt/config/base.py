"""What every config model shares: the ``Section`` base, the number types, one-line errors."""
from __future__ import annotations

from pathlib import Path
from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field
from pydantic_core import PydanticCustomError

from ..data import DATA_DIR
from ..errors import ConfigError


# numbers: strict so that a quoted "3000" or a YAML boolean is an error, not a silent cast
Number = Annotated[float, Field(strict=True)]
Positive = Annotated[float, Field(strict=True, gt=0)]
NonNegative = Annotated[float, Field(strict=True, ge=0)]
Fraction = Annotated[float, Field(strict=True, ge=0, le=1)]
PositiveInt = Annotated[int, Field(strict=True, ge=1)]


class Section(BaseModel):
    """Base of every config model: unknown keys and non-finite numbers are errors.

    Models dump under the config's own (dotted) key names, so a dumped config validates again.
    """

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True, serialize_by_alias=True)


def fail(key: str, problem: str, kind: str = "config") -> PydanticCustomError:
    """A one-line error; ``key`` is the path below the model that raises it ("" for itself)."""
    ctx = {"problem": problem, "key": key} if key else {"problem": problem}
    return PydanticCustomError(kind, "{problem}", ctx)


def resolve_file(value, info) -> str:
    """A relative path against the config file's folder, then the shipped data folder."""
    base = Path((info.context or {}).get("base_dir", "."))
    path = Path(value).expanduser()
    candidates = [path] if path.is_absolute() else [base / path, DATA_DIR / path]
    for candidate in candidates:
        if candidate.is_file():
            return str(candidate.resolve())
        if candidate.is_dir():
            raise PydanticCustomError("file_not_found", "{problem}",
                                      {"problem": f"{value!r} is a folder ({candidate.resolve()}), not a file"})
    where = " or ".join(str(c.parent.resolve()) for c in candidates)
    raise PydanticCustomError("file_not_found", "{problem}",
                              {"problem": f"file {value!r} not found in {where}"})


__all__ = ["ConfigError", "Number", "Positive", "NonNegative", "Fraction", "PositiveInt", "Section",
           "fail", "resolve_file"]
