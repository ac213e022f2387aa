"""Parameter sweeps and global sensitivity on Dask.

    hipwear sweep --config sweep.toml [--scheduler ADDRESS] [--output DIR] [--workers N]

A sweep file (TOML) names the base case and what varies:

    [base]                      # activity, cycles, steps_per_cycle, and [base.parameters]
    activity = "iso14242-1"
    cycles = 1e6
    [base.parameters]
    mesh_resolution = 0.0524
    [design]
    method = "grid"             # grid | sobol | morris | table
    samples = 64                # sobol: N (N (2D + 2) cases); morris: trajectories
    seed = 1
    table = "cases.csv"         # method = "table": one column per varied name
    outputs = ["wear_volume_m3_liu_cross_shear"]   # sensitivity outputs (sobol, morris)
    [vary.cup_inclination]
    values = [0.5, 0.6, 0.7]    # grid: explicit values (numbers or, for activity, names)
    # range = [0.4, 0.9, 6]     # grid: n values from low to high
    # bounds = [0.4, 0.9]       # sobol / morris: uniform on [low, high]
    # distribution = "norm"     # sobol: SALib distribution ("unif", "norm", "triang", "lognorm")
    # parameters = [0.6, 0.05]  #   with SALib's parameters for it (norm: mean, sd)

Varied names: any core parameter, `load_scale` (body weight: a factor on the load) and
`activity` (grid and table only). Without `--scheduler` a dask.distributed LocalCluster runs on
this machine; with one, the same sweep runs on that cluster unchanged (hipwear must be installed
on its workers). `--scheduler serial` runs in this process.

Results: `results.csv`, one row per case (its id, the varied values, h_max and V per law, mean CS,
peak pressure, edge-loading fraction), appended and flushed as each case finishes, by this process
only, so a rerun skips the cases already in the file, a case whose worker died is run again
elsewhere (Dask reschedules it) and no row is written twice. Sobol and Morris designs end with
`sensitivity.csv` and `sensitivity.png` (SALib: first-order and total Sobol indices, or Morris
mu* and sigma).
"""
from __future__ import annotations

import csv
import hashlib
import itertools
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .extras import require
from .errors import HipwearError
from .laws import BUILTIN_LAWS
from .parameters import Parameters, names as parameter_names, read_toml

EXTRA_NAMES = ("load_scale", "activity")
METHODS = ("grid", "sobol", "morris", "table")


class SweepError(HipwearError, ValueError):
    """A malformed sweep file: names the file, the key and what is wrong."""


@dataclass
class Sweep:
    path: Path
    base: dict
    base_parameters: dict
    method: str
    vary: dict
    samples: int
    seed: int
    outputs: list[str]
    table: Path | None


def result_columns() -> list[str]:
    cols = []
    for law in BUILTIN_LAWS:
        cols += [f"wear_depth_max_m_{law}", f"wear_volume_m3_{law}"]
    return cols + ["cross_shear_mean", "contact_pressure_max_pa", "edge_loading_fraction"]


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file; every problem is a SweepError naming file and key."""
    p = Path(path)
    try:
        data = read_toml(p)
    except HipwearError as exc:
        raise SweepError(f"{p}: {exc}") from None
    unknown = set(data) - {"name", "base", "design", "vary"}
    if unknown:
        raise SweepError(f"{p}: unknown table or key {sorted(unknown)[0]!r} (valid: name, base, design, vary)")
    base = dict(data.get("base", {}))
    base_params = dict(base.pop("parameters", {}))
    for k in base:
        if k not in ("activity", "cycles", "steps_per_cycle"):
            raise SweepError(f"{p}: [base] key {k!r} is invalid: valid are activity, cycles, steps_per_cycle, parameters")
    try:
        Parameters.from_mapping({k: v for k, v in base_params.items()})
    except HipwearError as exc:
        raise SweepError(f"{p}: [base.parameters]: {exc}") from None
    design = dict(data.get("design", {}))
    method = design.get("method", "grid")
    if method not in METHODS:
        raise SweepError(f"{p}: [design] method = {method!r} is invalid: valid is one of {', '.join(METHODS)}")
    vary = data.get("vary", {})
    if not isinstance(vary, dict) or (not vary and method != "table"):
        raise SweepError(f"{p}: no [vary.NAME] tables: name at least one varied quantity")
    valid = set(parameter_names()) | set(EXTRA_NAMES)
    for name, spec in vary.items():
        if name not in valid:
            raise SweepError(f"{p}: [vary.{name}]: {name!r} is not a parameter name (valid: core parameters, "
                             "load_scale, activity)")
        if not isinstance(spec, dict):
            raise SweepError(f"{p}: [vary.{name}] must be a table (values, range, bounds or distribution)")
        if method == "grid" and not ("values" in spec or "range" in spec):
            raise SweepError(f"{p}: [vary.{name}] needs 'values' or 'range = [low, high, n]' for a grid")
        if method in ("sobol", "morris"):
            if name == "activity":
                raise SweepError(f"{p}: [vary.activity] is categorical: use method grid or table")
            if "bounds" not in spec and "parameters" not in spec:
                raise SweepError(f"{p}: [vary.{name}] needs 'bounds = [low, high]' (or distribution parameters) "
                                 f"for {method}")
        if "range" in spec:
            r = spec["range"]
            if not (isinstance(r, list) and len(r) == 3 and r[2] >= 1):
                raise SweepError(f"{p}: [vary.{name}] range = {r!r} is invalid: valid is [low, high, n >= 1]")
    samples = int(design.get("samples", 64))
    if samples < 1:
        raise SweepError(f"{p}: [design] samples = {samples} is invalid: valid is >= 1")
    outputs = list(design.get("outputs", [f"wear_volume_m3_{BUILTIN_LAWS[4]}"]))
    for o in outputs:
        if o not in result_columns():
            raise SweepError(f"{p}: [design] output {o!r} is invalid: valid is one of {', '.join(result_columns())}")
    table = design.get("table")
    if method == "table":
        if not table:
            raise SweepError(f"{p}: [design] method = 'table' needs table = 'cases.csv'")
        table = (p.parent / table).resolve()
        if not table.is_file():
            raise SweepError(f"{p}: [design] table = {str(table)!r}: no such file")
    return Sweep(p, base, base_params, method, vary, samples, int(design.get("seed", 1)), outputs,
                 Path(table) if table else None)


def _values(spec: dict) -> list:
    if "values" in spec:
        return list(spec["values"])
    lo, hi, n = spec["range"]
    return list(np.linspace(float(lo), float(hi), int(n)))


def salib_problem(sweep: Sweep) -> dict:
    names = list(sweep.vary)
    bounds, dists = [], []
    for n in names:
        s = sweep.vary[n]
        bounds.append(list(map(float, s.get("parameters", s.get("bounds")))))
        dists.append(s.get("distribution", "unif"))
    return {"num_vars": len(names), "names": names, "bounds": bounds, "dists": dists}


def design_cases(sweep: Sweep) -> list[dict]:
    """The cases, in design order, as {name: value} of the varied quantities."""
    names = list(sweep.vary)
    if sweep.method == "grid":
        grids = [_values(sweep.vary[n]) for n in names]
        return [dict(zip(names, combo)) for combo in itertools.product(*grids)]
    if sweep.method == "table":
        with open(sweep.table, newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        if not rows:
            raise SweepError(f"{sweep.table}: no cases")
        out = []
        for i, r in enumerate(rows):
            case = {}
            for k, v in r.items():
                if k not in set(parameter_names()) | set(EXTRA_NAMES):
                    raise SweepError(f"{sweep.table}: column {k!r} is not a parameter name")
                case[k] = v if k in ("activity", "side", "contact_model", "cross_shear_definition",
                                     "cross_shear_weighting") else float(v)
            out.append(case)
        return out
    problem = salib_problem(sweep)
    if sweep.method == "sobol":
        sobol_sample = require("SALib.sample.sobol", "sweep", "Sobol designs")
        x = sobol_sample.sample(problem, sweep.samples, calc_second_order=False, seed=sweep.seed)
    else:
        morris_sample = require("SALib.sample.morris", "sweep", "Morris designs")
        x = morris_sample.sample(problem, sweep.samples, seed=sweep.seed)
    return [dict(zip(names, map(float, row))) for row in x]


def check_cases(sweep: Sweep, cases: list[dict]) -> None:
    """Validate every case before any runs: parameters in range, activity found, contact model
    available for the implant. A bad case is a SweepError naming it."""
    from .activity import load_activity
    from .contact import make_contact_model
    activities: dict = {}
    implants: set = set()
    for i, c in enumerate(cases):
        try:
            name = c.get("activity", sweep.base.get("activity", "iso14242-1"))
            if name not in activities:
                activities[name] = load_activity(name)
            if not (float(c.get("load_scale", 1.0)) > 0):
                raise SweepError(f"load_scale = {c.get('load_scale')!r} is invalid: valid is > 0")
            prm_map = dict(sweep.base_parameters)
            prm_map.update({k: v for k, v in c.items() if k not in EXTRA_NAMES})
            prm_map.setdefault("cycle_period", activities[name].period)
            prm = Parameters.from_mapping(prm_map)
            key = tuple(sorted((k, str(v)) for k, v in prm.to_dict().items() if k != "cycle_period"))
            if key not in implants:
                make_contact_model(prm)
                implants.add(key)
        except HipwearError as exc:
            raise SweepError(f"{sweep.path}: case {i} ({json.dumps(c, default=repr)}): {exc}") from None


def case_id(case: dict) -> str:
    """A stable id of a case's values (what a rerun matches on)."""
    return hashlib.sha1(json.dumps(case, sort_keys=True, default=repr).encode()).hexdigest()[:16]


def run_case(task: dict) -> dict:
    """Run one case (a plain function, so Dask can ship it): returns its result row."""
    from .activity import load_activity
    from .simulation import simulate
    case = task["case"]
    base = task["base"]
    act = load_activity(case.get("activity", base.get("activity", "iso14242-1")))
    scale = float(case.get("load_scale", 1.0))
    if scale != 1.0:
        act = act.scaled_load(scale)
    prm_map = dict(task["base_parameters"])
    prm_map.update({k: v for k, v in case.items() if k not in EXTRA_NAMES})
    prm_map.setdefault("cycle_period", act.period)
    res = simulate(act, Parameters.from_mapping(prm_map), cycles=float(base.get("cycles", 1e6)),
                   steps_per_cycle=base.get("steps_per_cycle"))
    s = res.summary()
    row = {"case_index": task["index"], "case_id": task["id"]}
    row.update({f"vary_{k}": v for k, v in case.items()})
    for law in BUILTIN_LAWS:
        row[f"wear_depth_max_m_{law}"] = s["laws"][law]["wear_depth_max_m"]
        row[f"wear_volume_m3_{law}"] = s["laws"][law]["wear_volume_m3"]
    row["cross_shear_mean"] = s["cross_shear_mean"]
    row["contact_pressure_max_pa"] = s["contact_pressure_max_pa"]
    row["edge_loading_fraction"] = s["edge_loading_fraction"]
    return row


def read_results(path: Path) -> list[dict]:
    if not path.is_file():
        return []
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


class _Writer:
    """Appends rows to results.csv, flushing each (only the client process writes)."""

    def __init__(self, path: Path, fields: list[str]) -> None:
        new = not path.is_file() or path.stat().st_size == 0
        self.fh = open(path, "a", newline="", encoding="utf-8")
        self.w = csv.DictWriter(self.fh, fieldnames=fields)
        if new:
            self.w.writeheader()
            self.fh.flush()

    def write(self, row: dict) -> None:
        self.w.writerow({k: (repr(v) if isinstance(v, float) else v) for k, v in row.items()})
        self.fh.flush()

    def close(self) -> None:
        self.fh.close()


def run_sweep(path: str | Path, output: str | Path = "out/sweep", scheduler: str | None = None,
              workers: int = 2, client=None, quiet: bool = False) -> dict:
    """Run (or resume) a sweep; returns {"results": rows, "computed": n, "skipped": n, ...}."""
    sweep = load_sweep(path)
    out = Path(output)
    out.mkdir(parents=True, exist_ok=True)
    cases = design_cases(sweep)
    check_cases(sweep, cases)
    tasks = [{"index": i, "id": case_id(c), "case": c, "base": sweep.base, "base_parameters": sweep.base_parameters}
             for i, c in enumerate(cases)]
    results_path = out / "results.csv"
    done = {r["case_id"] for r in read_results(results_path)}
    todo = [t for t in tasks if t["id"] not in done]
    fields = ["case_index", "case_id", *(f"vary_{n}" for n in (sweep.vary or cases[0])), *result_columns()]
    writer = _Writer(results_path, fields)
    t0 = time.perf_counter()
    say = (lambda *a: None) if quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    say(f"sweep {sweep.path.name}: {len(tasks)} cases, {len(done)} already in {results_path}, {len(todo)} to run")
    computed = 0
    step = max(1, len(todo) // 20)
    try:
        if scheduler == "serial":
            for t in todo:
                writer.write(run_case(t))
                computed += 1
                if computed % step == 0 or computed == len(todo):
                    say(f"  {computed}/{len(todo)} cases, {time.perf_counter() - t0:.1f} s")
        else:
            own = None
            if client is None:
                distributed = require("dask.distributed", "sweep", "sweeps on Dask (use --scheduler serial without it)")
                Client, LocalCluster = distributed.Client, distributed.LocalCluster
                if scheduler:
                    client = own = Client(scheduler)
                else:
                    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
                    client = own = Client(cluster)
            try:
                from dask.distributed import as_completed
                futures = client.map(run_case, todo, pure=False, retries=5)
                seen = set()
                for fut in as_completed(futures):
                    row = fut.result()
                    if row["case_id"] in seen:  # defensive: a result is taken once
                        continue
                    seen.add(row["case_id"])
                    writer.write(row)
                    computed += 1
                    if computed % step == 0 or computed == len(todo):
                        say(f"  {computed}/{len(todo)} cases, {time.perf_counter() - t0:.1f} s")
            finally:
                if own is not None:
                    cluster = getattr(own, "cluster", None)
                    own.close()
                    if cluster is not None:
                        cluster.close()
    finally:
        writer.close()
    rows = sorted(read_results(results_path), key=lambda r: int(r["case_index"]))
    summary = {"results": rows, "computed": computed, "skipped": len(done), "seconds": time.perf_counter() - t0,
               "path": results_path}
    if sweep.method in ("sobol", "morris") and len(rows) == len(tasks):
        summary["sensitivity"] = sensitivity(sweep, cases, rows, out)
    return summary


def sensitivity(sweep: Sweep, cases: list[dict], rows: list[dict], out: Path) -> list[dict]:
    """Sobol (S1, ST with confidence) or Morris (mu*, sigma) indices of the chosen outputs."""
    problem = salib_problem(sweep)
    table = []
    for o in sweep.outputs:
        y = np.array([float(r[o]) for r in rows])
        if sweep.method == "sobol":
            sobol = require("SALib.analyze.sobol", "sweep", "Sobol indices")
            si = sobol.analyze(problem, y, calc_second_order=False, seed=sweep.seed)
            for k, n in enumerate(problem["names"]):
                table.append({"output": o, "parameter": n, "S1": float(si["S1"][k]), "S1_conf": float(si["S1_conf"][k]),
                              "ST": float(si["ST"][k]), "ST_conf": float(si["ST_conf"][k])})
        else:
            morris = require("SALib.analyze.morris", "sweep", "Morris indices")
            x = np.array([[c[n] for n in problem["names"]] for c in cases])
            si = morris.analyze(problem, x, y, seed=sweep.seed)
            for k, n in enumerate(problem["names"]):
                table.append({"output": o, "parameter": n, "mu_star": float(si["mu_star"][k]),
                              "mu_star_conf": float(si["mu_star_conf"][k]), "sigma": float(si["sigma"][k])})
    with open(out / "sensitivity.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows(table)
    _plot_sensitivity(sweep, table, out / "sensitivity.png")
    return table


def _plot_sensitivity(sweep: Sweep, table: list[dict], path: Path) -> None:
    from .plots import _save, plt
    outs = sweep.outputs
    fig, axes = plt.subplots(1, len(outs), figsize=(6 * len(outs), 4.2), squeeze=False)
    for ax, o in zip(axes[0], outs):
        rows = [r for r in table if r["output"] == o]
        x = np.arange(len(rows))
        if sweep.method == "sobol":
            ax.bar(x - 0.2, [r["S1"] for r in rows], 0.4, yerr=[r["S1_conf"] for r in rows], label="first order S1")
            ax.bar(x + 0.2, [r["ST"] for r in rows], 0.4, yerr=[r["ST_conf"] for r in rows], label="total ST")
            ax.set_ylabel("Sobol index [-]")
        else:
            ax.bar(x, [r["mu_star"] for r in rows], yerr=[r["mu_star_conf"] for r in rows], label="mu*")
            ax.set_ylabel(f"Morris mu* [{o.split('_')[2] if '_m3_' in o or '_m_' in o else '-'}]")
        ax.set_xticks(x, [r["parameter"] for r in rows], rotation=30, ha="right", fontsize=8)
        ax.set_title(o, fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    _save(fig, path)


def format_sensitivity(table: list[dict]) -> str:
    if not table:
        return ""
    keys = [k for k in table[0] if k not in ("output", "parameter")]
    lines = [f"{'output':<34} {'parameter':<20} " + " ".join(f"{k:>12}" for k in keys)]
    for r in table:
        lines.append(f"{r['output']:<34} {r['parameter']:<20} " + " ".join(f"{r[k]:>12.4g}" for k in keys))
    return "\n".join(lines)
