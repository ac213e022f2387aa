"""How the wear depends on the communication step: the ISO 14242-1 cycle played in more and more equal
steps (each sample of the activity's piecewise-linear inputs held over its step, as every master holds
them), every law's V and h_max against the finest. docs/fmu-guide.md carries the table this writes
(`python -m hipwear.studies.step_size --write`); tests/test_docs.py holds the page to it.

Why it converges: the step's inputs are held (zero-order hold), so the integrals are Riemann sums of
the activity's piecewise-linear load and motion, first order in the step; the contact's patch and the
rim rule follow the held load too."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

from ..io.activities import load_activity
from ..model.laws import BUILTIN_LAWS
from ..model.parameters import Parameters
from ..model.simulation import simulate

#: the steps per cycle of the table (the finest is the reference)
STEPS = (25, 50, 100, 200, 400, 800, 1600)
BEGIN, END = "<!-- step-size table: python -m hipwear.studies.step_size --write -->", "<!-- end step-size table -->"
GUIDE = Path(__file__).resolve().parents[2] / "docs" / "fmu-guide.md"


def step_table(activity: str = "iso14242-1") -> str:
    """The markdown table: per steps per cycle, the largest relative difference over the six laws of V
    and of h_max from the finest."""
    act = load_activity(activity)
    runs = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for n in STEPS:
            runs[n] = simulate(act, Parameters(), steps_per_cycle=n, cycles=1e6)
    ref = runs[STEPS[-1]]
    rows = ["| steps per cycle | step [ms] | V: largest difference from the finest | h_max: largest difference |",
            "|---|---|---|---|"]
    for n in STEPS[:-1]:
        dv = max(abs(runs[n].wear_volume(law) / ref.wear_volume(law) - 1) for law in BUILTIN_LAWS)
        dh = max(abs(runs[n].wear_depth_max(law) / ref.wear_depth_max(law) - 1) for law in BUILTIN_LAWS)
        rows.append(f"| {n} | {1e3 * act.period / n:.3g} | {100 * dv:.2g} % | {100 * dh:.2g} % |")
    rows.append(f"| {STEPS[-1]} | {1e3 * act.period / STEPS[-1]:.3g} | (the reference) | |")
    return "\n".join(rows) + "\n"


def page_with_table(text: str, table: str) -> str:
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{table}{END}{tail}"


if __name__ == "__main__":   # python -m hipwear.studies.step_size [--write]
    table = step_table()
    if "--write" in sys.argv:
        GUIDE.write_text(page_with_table(GUIDE.read_text(encoding="utf-8"), table), encoding="utf-8")
        print(f"wrote the table into {GUIDE}")
    else:
        print(table, end="")
