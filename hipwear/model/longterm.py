"""Long-term wear with geometry update: the worn surface fed back into the contact (docs/model.md, section 10).

`book_cycle` is what happens after every booked cycle: creep from the cycle's mean pressure, the
worn surface of the geometry law (plus creep, if on) handed to the `worn_elastic_foundation` contact
once `update_interval` real cycles have passed, and a history row. The accumulator calls it; it
changes only the run state it is given.

The driver is `hipwear.model.simulation.simulate_long_term` (also `hipwear.simulate_long_term`):

    res = simulate_long_term(load_activity("iso14242-1"), Parameters(), cycles=10e6, update_every=0.25e6)

It runs the streaming accumulator with `cycles_per_period = update_every` and
`update_interval = update_every`: each simulated cycle stands for one update interval, its wear is
booked for the whole interval (explicit Euler in the cycle count). The first interval sees the new
cup. Convergence in the interval is tested. hipwear.studies.longterm
turns a result's history into a table and a figure.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np
from numpy.typing import NDArray

from .creep import creep_depth
from .sums import weighted_sums

if TYPE_CHECKING:
    from .parameters import Parameters

#: the contact model that sees the worn surface
WORN_CONTACT = "worn_elastic_foundation"


def penetration(wear: NDArray[np.float64], creep: NDArray[np.float64]) -> tuple[float, float]:
    """(total, creep) linear penetration [m]: the largest wear (geometry law) + creep depth, and the
    creep part of it at that node (total = wear + creep there)."""
    tot = wear + creep
    i = int(np.argmax(tot))
    return float(tot[i]), float(creep[i])


def book_cycle(run, params: "Parameters", p_mean: NDArray[np.float64], geometry: int, law_names: Sequence[str],
               area: NDArray[np.float64], cycles_per_period: float) -> None:
    """After a booked cycle, on the accumulator's RunState `run` (its cycle count not yet advanced):
    creep, the worn geometry (every update_interval real cycles), and a history row."""
    real = (run.cycles_completed + 1) * cycles_per_period
    wear = run.wear_depth[geometry]
    if params.creep:
        run.creep_depth = creep_depth(p_mean, wear, real, params)
    if params.update_interval > 0:
        run.since_update += cycles_per_period
        if run.since_update >= params.update_interval * (1 - 1e-12):
            run.geometry_depth = wear + (run.creep_depth if params.creep else 0.0)
            run.since_update = 0.0
    run.history.append(history_row(real, run.wear_depth, run.creep_depth, geometry, law_names, area))


def history_row(real: float, wear_depth: NDArray[np.float64], creep: NDArray[np.float64], geometry: int,
                law_names: Sequence[str], area: NDArray[np.float64]) -> dict:
    """A booked cycle's history row: the real cycles so far, V [m^3] and h_max [m] per law of the
    accumulated wear (laws x nodes), and the penetration of the geometry law with creep [m]."""
    total, creep_part = penetration(wear_depth[geometry], creep)
    volumes, tops = weighted_sums(wear_depth, area), wear_depth.max(axis=1)
    return {"cycles": real, "wear_volume_m3": {x: float(volumes[k]) for k, x in enumerate(law_names)},
            "wear_depth_max_m": {x: float(tops[k]) for k, x in enumerate(law_names)},
            "penetration_total_m": total, "penetration_creep_m": creep_part}
