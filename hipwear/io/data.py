"""Where the shipped data (`models/`) is found: inside an installed package, a source checkout or
the FMU's resources. No global state: every call looks again."""
from __future__ import annotations

from pathlib import Path

_PKG = Path(__file__).resolve().parent.parent   # hipwear/ (or the FMU's bundled core)


def models_dir() -> Path:
    """The `models/` folder: `hipwear/models` when installed or bundled, else the checkout's."""
    for candidate in (_PKG / "models", _PKG.parent / "models"):
        if (candidate / "activities").is_dir():
            return candidate
    raise FileNotFoundError(f"hipwear's models/ data folder was not found next to {_PKG}")


def activity_path(name: str) -> Path:
    return models_dir() / "activities" / f"{name}.csv"


def shipped_activities() -> list[str]:
    return sorted(p.stem for p in (models_dir() / "activities").glob("*.csv"))


#: The mix `hipwear daily-life` runs when none is named (models/mixes/hip-patient-walking.toml).
DEFAULT_MIX = "hip-patient-walking"


def mix_path(name: str) -> Path:
    return models_dir() / "mixes" / f"{name}.toml"


def shipped_mixes() -> list[str]:
    return sorted(p.stem for p in (models_dir() / "mixes").glob("*.toml"))


def contact_tables() -> list[Path]:
    return sorted((models_dir() / "contact").glob("*.csv"))
