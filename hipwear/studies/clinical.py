"""Published clinical wear rates of conventional UHMWPE, to set beside predicted wear per year.

Each rate is the linear head penetration into the cup per year [m/year] that a study measured in
patients, with its method. Radiographic penetration also holds creep and bedding-in; the rates
below exclude the early months where the study says so. They are not fits of hipwear: they are what
a prediction of `hipwear daily-life` can be held against (docs/validation.md).
"""
from __future__ import annotations

from dataclasses import dataclass

from ..citations import check_keys


@dataclass(frozen=True)
class ClinicalRate:
    """One published clinical wear rate.

    Attributes:
        key: the reference key in hipwear.citations.
        rate: linear penetration rate [m/year].
        method: how it was measured, and over which period.
    """

    key: str
    rate: float
    method: str

    def __post_init__(self) -> None:
        check_keys((self.key,), "clinical rate")

    def as_dict(self) -> dict[str, object]:
        return {"reference": self.key, "penetration_rate_m_per_year": self.rate, "method": self.method}


#: Conventional (not cross-linked) polyethylene; heads as in each study.
CONVENTIONAL_UHMWPE_RATES = (
    ClinicalRate("bergvinsson2021", 0.12e-3, "RSA, proximal head penetration from 3 months to 10 years, 23 hips "
                                             "(0.39 mm in the first 3 months, bedding-in and creep, not included)"),
    ClinicalRate("mutimer2010", 0.26e-3, "two-dimensional radiographic edge detection, mean follow-up 5.5 years"),
)
