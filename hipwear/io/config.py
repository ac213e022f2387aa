"""TOML files: read them with one error that names the file, and the parameters of a run file."""
from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..model.parameters import Parameters
from .files import read_text


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file, turning syntax errors into a ParameterError that names the file."""
    p = Path(path)
    text = read_text(p, "config")           # a folder, a device or a binary file is refused here
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("config", str(p), f"valid TOML ({exc})") from None


def parameters_from_toml(path: str | Path) -> Parameters:
    """The `[parameters]` table of a run configuration (or its top level if it has none)."""
    data = read_toml(path)
    table = data.get("parameters", {k: v for k, v in data.items() if not isinstance(v, dict)})
    return Parameters.from_mapping(table)
