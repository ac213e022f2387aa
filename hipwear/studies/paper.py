"""The paper's studies (Mattei et al. 2012; the list is in the README, "A short tour"), each a list
of cases run through `simulate` and
reported as a table in literature units (h_max mm/Mc, V mm^3/Mc, mean CS), CSV, JSON and PNG."""
from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from ..model.activity import Activity
from ..citations import collect, formatted, header_lines
from ..model.contact import make_contact_model
from ..model.laws import BUILTIN_LAWS, LawInputs, get_law
from ..io.output import write_json
from ..model.parameters import Parameters
from .plots import bars_figure, contact_figure, percent_difference_figure, wear_maps_figure
from ..model.simulation import Result, simulate
from ..io.tables import write_table

MC = 1e6  # cycles in one million cycles


@dataclass
class Case:
    label: str
    activity: Activity
    params: Parameters


def run_cases(cases: Sequence[Case], laws: Sequence[str] | None = None, quiet: bool = False) -> list[Result]:
    out = []
    for k, case in enumerate(cases, 1):
        if not quiet:
            print(f"[{k}/{len(cases)}] {case.label}", file=sys.stderr, flush=True)
        prm = case.params.replace(cycle_period=case.activity.period)
        out.append(simulate(case.activity, prm, cycles=MC, laws=laws))
    return out


def rows(cases: Sequence[Case], results: Sequence[Result]) -> list[dict]:
    """One row per case and law, literature units (per million cycles)."""
    out = []
    for case, res in zip(cases, results):
        for law in res.laws:
            out.append({"case": case.label, "law": law,
                        "h_max_mm_per_Mc": 1e3 * res.wear_depth_max(law),
                        "V_mm3_per_Mc": 1e9 * res.wear_volume(law),
                        "cs_mean": res.cross_shear_mean,
                        "p_max_MPa": res.summary()["contact_pressure_max_pa"] / 1e6,
                        "edge_loading_fraction": res.cycle.edge_loading_fraction})
    return out


def format_table(table: list[dict]) -> str:
    w = max([4] + [len(r["case"]) for r in table])
    head = f"{'case':<{w}} {'law':<30} {'h_max [mm/Mc]':>13} {'V [mm^3/Mc]':>12} {'mean CS':>8}"
    lines = [head, "-" * len(head)]
    for r in table:
        lines.append(f"{r['case']:<{w}} {r['law']:<30} {r['h_max_mm_per_Mc']:>13.4f} {r['V_mm3_per_Mc']:>12.3f}"
                     f" {r['cs_mean']:>8.4f}")
    return "\n".join(lines)


def slug(label: str) -> str:
    """A case label as a file name part: 'CS_s, sliding velocity' -> 'CS_s-sliding-velocity'."""
    import re
    return re.sub(r"[^0-9A-Za-z_.@+-]+", "-", label).strip("-") or "case"


def report(name: str, cases: Sequence[Case], results: Sequence[Result], outdir: str | Path,
           maps: bool = True) -> list[dict]:
    """Write <name>.csv, <name>.json and the figures into outdir; return the table rows."""
    outdir = Path(outdir)
    table = rows(cases, results)
    refs = collect(*(r.references for r in results))
    write_table(outdir / f"{name}.csv", {
        "case_index": ("", [next(i for i, c in enumerate(cases) if c.label == r["case"]) for r in table]),
        "law_index": ("", [list(BUILTIN_LAWS).index(r["law"]) if r["law"] in BUILTIN_LAWS else -1 for r in table]),
        "h_max": ("mm/Mc", [r["h_max_mm_per_Mc"] for r in table]),
        "V": ("mm^3/Mc", [r["V_mm3_per_Mc"] for r in table]),
        "cs_mean": ("", [r["cs_mean"] for r in table]),
        "p_max": ("MPa", [r["p_max_MPa"] for r in table]),
        "edge_loading_fraction": ("", [r["edge_loading_fraction"] for r in table])},
        meta={"study": name, **{f"case_{i}": c.label for i, c in enumerate(cases)},
              **{f"law_{i}": law for i, law in enumerate(BUILTIN_LAWS)}, **header_lines(refs)})
    write_json({"study": name, "rows": table, "references": formatted(refs),
                "cases": [{"label": c.label, "summary": r.summary()} for c, r in zip(cases, results)]},
               outdir / f"{name}.json")
    if len(cases) > 1:   # the paper's percentage-difference panels, against the first case
        laws = list(results[0].laws)
        ref = results[0]
        h_pct = [[100 * (r.wear_depth_max(x) / ref.wear_depth_max(x) - 1) for x in laws] for r in results[1:]]
        v_pct = [[100 * (r.wear_volume(x) / ref.wear_volume(x) - 1) for x in laws] for r in results[1:]]
        percent_difference_figure(cases[0].label, [c.label for c in cases[1:]], laws, h_pct, v_pct,
                                  outdir / f"{name}_percent.png", title=name)
    bars_figure([r["law"] for r in table], [r["h_max_mm_per_Mc"] for r in table], [r["V_mm3_per_Mc"] for r in table],
                outdir / f"{name}_bars.png", title=name, cases=[r["case"] for r in table] if len(cases) > 1 else None)
    if maps:
        for case, res in zip(cases, results):
            tag = f"{name}_{slug(case.label)}"
            contact_figure(res.mesh, res.cycle, outdir / f"{tag}_contact.png", make_contact_model(res.params),
                           title=case.label)
            depth = {law: 1e3 * res.wear_depth(law) for law in res.laws}
            wear_maps_figure(res.mesh, depth, outdir / f"{tag}_wear_own.png", False, title=case.label)
            wear_maps_figure(res.mesh, depth, outdir / f"{tag}_wear_common.png", True, title=case.label)
    return table


# ------------------------------------------------------------------------------- the studies
def compare_laws(activity: Activity, params: Parameters) -> list[Case]:
    """Study 1: the laws under one activity (one pass gives all laws)."""
    return [Case(f"{activity.name}", activity, params)]


def sensitivity_kinematics(activity: Activity, params: Parameters) -> list[Case]:
    """Study 2: flexion-extension only (omega_y), omega_y + omega_z, full 3D omega."""
    return [Case("omega_y only (FE)", activity.with_components(omega=(False, True, False)), params),
            Case("omega_y + omega_z (FE + IE)", activity.with_components(omega=(False, True, True)), params),
            Case("full omega", activity, params)]


def sensitivity_load_components(activity: Activity, params: Parameters) -> list[Case]:
    """Study 3a: vertical load L_z alone versus all components."""
    return [Case("L_z only", activity.with_components(load=(False, False, True)), params),
            Case("all load components", activity, params)]


def sensitivity_body_weight(activity: Activity, params: Parameters,
                            factors: Sequence[float] = (0.8, 1.0, 1.2)) -> list[Case]:
    """Study 3b: body weight (the load) scaled to 80, 100 and 120 %."""
    return [Case(f"body weight {100 * f:.0f} %", activity.scaled_load(f), params) for f in factors]


def compare_activities(activities: Sequence[tuple[Activity, float]], params: Parameters) -> list[Case]:
    """Study 4: boundary conditions, each with its cup inclination [rad] (in vivo 35 deg,
    hip simulator 45 deg in the paper)."""
    return [Case(f"{a.name} (incl. {math.degrees(b):.0f} deg)", a, params.replace(cup_inclination=b))
            for a, b in activities]


def compare_cross_shear(activity: Activity, params: Parameters) -> list[Case]:
    """Study 5: CS definitions (sliding vs relative velocity) and weightings (CS_s, CS_f, CS_r)."""
    return [Case("CS_s, sliding velocity", activity, params.replace(cross_shear_definition="sliding",
                                                                     cross_shear_weighting="simplified")),
            Case("CS_s, relative velocity", activity, params.replace(cross_shear_definition="relative",
                                                                      cross_shear_weighting="simplified")),
            Case("CS_f, sliding velocity", activity, params.replace(cross_shear_definition="sliding",
                                                                     cross_shear_weighting="pressure")),
            Case("CS_r, sliding velocity", activity, params.replace(cross_shear_definition="sliding",
                                                                     cross_shear_weighting="friction"))]


KC_LAWS = ("archard_cross_shear", "archard_cross_shear_linear", "liu_cross_shear", "liu_cross_shear_pressure")


def kc_figure(path) -> Path:
    """The paper's Fig. 15: k_c = k_f(CS, p) p against p beside Liu's k_c(CS); the two fits of the
    same k_f(CS) data (Kang 2008's log fit, Liu's linear fit in Archard form)."""
    from .plots import kc_pressure_figure

    def kc(cs: float, p_mpa: float) -> float:
        x = LawInputs(np.array([cs]), np.array([p_mpa * 1e6]), 0.0)
        return float(get_law("liu_cross_shear_pressure").factor(x)[0])

    def law_at(name: str, scale: float = 1.0):
        return lambda cs: scale * float(get_law(name).factor(LawInputs(np.array([cs]), np.array([0.0]), 0.0))[0])
    return kc_pressure_figure((0.06, 0.1, 0.2, 0.5), np.linspace(0.5, 12.0, 60), kc, law_at("liu_cross_shear"),
                              {"Kang 2008: 3.28e-7 ln CS + 1.62e-6": law_at("archard_cross_shear", 1e9),
                               "Liu 2011: k_c(CS) / 3.18 MPa": law_at("archard_cross_shear_linear", 1e9)}, path)


def factor_table(cs_values: Sequence[float] = (0.06, 0.1, 0.2, 0.3, 0.5),
                 pressures_mpa: Sequence[float] = (1.0, 2.0, 3.18, 5.0, 10.0)) -> list[dict]:
    """Study 6: k_c against pressure. k_c = k_f(CS, p) p (Kang 2009) at each pressure, beside Liu's
    constant k_c(CS) (fitted at 3.18 MPa), and the two fits of Kang 2008's k_f(CS) data."""
    out = []
    for cs in cs_values:
        x = LawInputs(np.array([cs]), np.array([0.0]), 0.0)
        row = {"cs": cs, "liu_kc": float(get_law("liu_cross_shear").factor(x)[0]),
               "kf_log_fit_mm3_per_Nm": float(get_law("archard_cross_shear").factor(x)[0]) / 1e-9,
               "kf_linear_fit_mm3_per_Nm": float(get_law("archard_cross_shear_linear").factor(x)[0]) / 1e-9}
        for p in pressures_mpa:
            xp = LawInputs(np.array([cs]), np.array([p * 1e6]), 0.0)
            row[f"kc_at_{p:g}_MPa"] = float(get_law("liu_cross_shear_pressure").factor(xp)[0])
        out.append(row)
    return out
