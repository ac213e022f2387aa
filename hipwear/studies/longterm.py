"""A long-term run's history as a table and a figure (the run itself: hipwear.model.simulation.simulate_long_term)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..io.tables import write_table
from ..model.simulation import Result
from .plots import new_figure, save_figure


def history_columns(res: Result) -> dict[str, tuple[str, np.ndarray]]:
    """The history as table columns (SI) with the penetration rate per cycle."""
    h = res.history
    cyc = np.array([r["cycles"] for r in h])
    pen = np.array([r["penetration_total_m"] for r in h])
    cols = {"cycles": ("cycles", cyc)}
    for law in res.laws:
        cols[f"wear_volume_{law}"] = ("m3", np.array([r["wear_volume_m3"][law] for r in h]))
        cols[f"wear_depth_max_{law}"] = ("m", np.array([r["wear_depth_max_m"][law] for r in h]))
    cols["penetration_total"] = ("m", pen)
    cols["penetration_creep"] = ("m", np.array([r["penetration_creep_m"] for r in h]))
    prev_c = np.concatenate([[0.0], cyc[:-1]])
    prev_p = np.concatenate([[0.0], pen[:-1]])
    cols["penetration_rate"] = ("m/cycle", (pen - prev_p) / (cyc - prev_c))
    return cols


def write_history(res: Result, path: str | Path) -> Path:
    return write_table(path, history_columns(res),
                       meta={"kind": "hipwear long-term wear history (geometry updated), SI",
                             "activity": res.activity.name, "contact_model": res.params.contact_model,
                             "update_interval_cycles": repr(res.params.update_interval),
                             "creep": str(res.params.creep)})


def plot_history(res: Result, path: str | Path, law: str) -> Path:
    """V [mm^3] and h_max [mm] against cycles [Mc] for every law, and the penetration of `law`."""
    cols = history_columns(res)
    mc = cols["cycles"][1] / 1e6
    fig, axes = new_figure(1, 3, figsize=(15, 4.4))
    for x in res.laws:
        axes[0].plot(mc, 1e9 * cols[f"wear_volume_{x}"][1], label=x)
        axes[1].plot(mc, 1e3 * cols[f"wear_depth_max_{x}"][1], label=x)
    axes[0].set_ylabel("V [mm^3]")
    axes[1].set_ylabel("h_max [mm]")
    axes[2].plot(mc, 1e3 * cols["penetration_total"][1], label="total (wear + creep)")
    axes[2].plot(mc, 1e3 * cols["penetration_creep"][1], label="creep")
    axes[2].set_ylabel(f"penetration, {law} [mm]")
    rate = axes[2].twinx()   # the rate has its own unit, so its own axis
    rate.plot(mc, 1e9 * cols["penetration_rate"][1], "--", color="tab:red", label="rate")
    rate.set_ylabel("penetration rate [mm/Mc]", color="tab:red")
    for ax in axes:
        ax.set_xlabel("cycles [Mc]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"long-term wear, geometry updated every {res.params.update_interval / 1e6:g} Mc", fontsize=10)
    fig.tight_layout()
    return save_figure(fig, path)
