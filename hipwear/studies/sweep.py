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
import os
import hashlib
import json
import sys
import math
import time
import warnings
from pathlib import Path

import numpy as np

from ..extras import require
from ..io.files import atomic_write, read_text
from ..io.progress import Progress
from ..errors import HipwearError, SweepError
from ..model.laws import BUILTIN_LAWS
from ..model.parameters import Parameters

from .sweep_design import EXTRA_NAMES, Sweep, check_cases, design_cases, load_sweep, result_columns, salib_problem  # noqa: F401

def case_id(case: dict) -> str:
    """A stable id of a case's values (what a rerun matches on)."""
    return hashlib.sha1(json.dumps(case, sort_keys=True, default=repr).encode()).hexdigest()[:16]


#: the key of a result row that carries the case's warnings back from its worker (not a CSV column)
WARNINGS = "_warnings"


def run_case(task: dict) -> dict:
    """Run one case (a plain function, so Dask can ship it): returns its result row."""
    from ..io.activities import load_activity
    from ..model.simulation import simulate
    case = task["case"]
    base = task["base"]
    act = load_activity(case.get("activity", base.get("activity", "iso14242-1")))
    scale = float(case.get("load_scale", 1.0))
    if scale != 1.0:
        act = act.scaled_load(scale)
    prm_map = dict(task["base_parameters"])
    prm_map.update({k: v for k, v in case.items() if k not in EXTRA_NAMES})
    prm_map.setdefault("cycle_period", act.period)
    with warnings.catch_warnings():   # the run's warnings travel back with its row, said once by the client
        warnings.simplefilter("ignore")
        res = simulate(act, Parameters.from_mapping(prm_map), cycles=float(base.get("cycles", 1e6)),
                       steps_per_cycle=base.get("steps_per_cycle"), threads=task.get("threads"))
    s = res.summary()
    row = {"case_index": task["index"], "case_id": task["id"], WARNINGS: list(res.warnings)}
    row.update({f"vary_{k}": v for k, v in case.items()})
    for law in BUILTIN_LAWS:
        row[f"wear_depth_max_m_{law}"] = s["laws"][law]["wear_depth_max_m"]
        row[f"wear_volume_m3_{law}"] = s["laws"][law]["wear_volume_m3"]
    row["cross_shear_mean"] = s["cross_shear_mean"]
    row["contact_pressure_max_pa"] = s["contact_pressure_max_pa"]
    row["edge_loading_fraction"] = s["edge_loading_fraction"]
    return row


def _local_cluster(distributed, workers: int):
    """A LocalCluster of `workers` processes, one thread each, without Dask's MALLOC_TRIM_THRESHOLD_ =
    64 KiB (it hands every freed array back to the system, so each case faults its pages in again: a 1
    deg case took 1.3-1.4 times as long; a value already in this process's environment, as Dask's own
    clusters leave one, is inherited) and without Dask's statistical profiler (it samples the case's
    thread every 10 ms, taking the GIL, for a dashboard this cluster has not); one BLAS thread kept. Its
    scheduler's HTTP server takes a free port (Dask's own, 8787, may be another cluster's: a warning)."""
    import dask
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ,
                          "distributed.worker.profile.enabled": False}):
        return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        dashboard_address=":0", scheduler_kwargs={"dashboard": False})


def warm_worker() -> str:
    """What every case needs, loaded once in a worker process before its first case (the package's model,
    the activities, the native core: compiled or taken from the cache), by one tiny run (15 deg mesh, 8
    steps): the cases' clock then counts cases. Returns the core that ran."""
    from ..io.activities import load_activity
    from ..model.simulation import simulate
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = simulate(load_activity("iso14242-1"), Parameters(mesh_resolution=math.radians(15.0)), steps_per_cycle=8)
    return res.backend


def sweep_identity(sweep: Sweep, fields: list[str]) -> dict:
    """What defines a sweep's results: hipwear's version, the base case, the design and what varies
    (the cases table's content, not only its name), and the result columns."""
    from ..version import __version__
    design = {"method": sweep.method, "samples": sweep.samples, "seed": sweep.seed, "outputs": sweep.outputs}
    if sweep.table is not None:
        design["table_sha1"] = hashlib.sha1(sweep.table.read_bytes()).hexdigest()
    return {"format": "hipwear sweep 2", "hipwear_version": __version__, "base": sweep.base,
            "base_parameters": sweep.base_parameters, "design": design, "vary": sweep.vary, "columns": fields,
            "files": files_read(sweep)}


def files_read(sweep: Sweep) -> dict[str, str]:
    """Every file the sweep's cases read (activities, calibration CSVs), by resolved path, with the
    SHA-256 of its content: a resumed sweep whose inputs were edited since is another sweep."""
    from ..io.data import activity_path
    names: set[str] = set()
    for key in ("activity",):
        if isinstance(sweep.base.get(key), str):
            names.add(sweep.base[key])
    cm = sweep.base_parameters.get("contact_model")
    if isinstance(cm, str) and cm.endswith(".csv"):
        names.add(cm)
    for name, spec in sweep.vary.items():
        if name in ("activity", "contact_model") and isinstance(spec, dict):
            names.update(v for v in spec.get("values", []) if isinstance(v, str))
    out = {}
    for n in sorted(names):
        path = Path(n) if Path(n).suffix else activity_path(n)
        if path.is_file():
            out[str(path.resolve())] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def _first_difference(old: dict, new: dict, prefix: str = "") -> str:
    for k in sorted(set(old) | set(new)):
        a, b = old.get(k, "(absent)"), new.get(k, "(absent)")
        if isinstance(a, dict) and isinstance(b, dict):
            d = _first_difference(a, b, f"{prefix}{k}.")
            if d:
                return d
        elif a != b:
            return f"{prefix}{k} was {a!r}, now {b!r}"
    return ""


def _lock_folder(out: Path):
    """An exclusive lock on the output folder (out/.lock), so that two sweeps never write one
    results.csv at once; the operating system releases it when the process ends, even killed."""
    out.mkdir(parents=True, exist_ok=True)
    fh = open(out / ".lock", "a+")
    try:
        import fcntl
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except ImportError:   # Windows: msvcrt's byte-range lock
        import msvcrt
        try:
            msvcrt.locking(fh.fileno(), msvcrt.LK_NBLCK, 1)  # type: ignore[attr-defined]
        except OSError:
            fh.close()
            raise SweepError(f"{out} is being written by another sweep now: wait for it, or give another "
                             "--output") from None
    except OSError:
        fh.close()
        raise SweepError(f"{out} is being written by another sweep now: wait for it, or give another "
                         "--output") from None
    return fh


def _claim_folder(out: Path, identity: dict, results_path: Path) -> None:
    """Resume only the same sweep: the folder's sweep.json must equal this sweep's identity."""
    id_path = out / "sweep.json"
    if id_path.is_file():
        try:
            old = json.loads(read_text(id_path, "sweep.json"))
        except (HipwearError, json.JSONDecodeError) as exc:
            raise SweepError(f"{id_path}: not a hipwear sweep record ({exc}): use another --output") from None
        if not isinstance(old, dict):
            raise SweepError(f"{id_path}: not a hipwear sweep record: use another --output")
        diff = _first_difference(old, json.loads(json.dumps(identity)))
        if diff:
            raise SweepError(f"{out} holds the results of another sweep ({diff}): its rows cannot be reused; "
                             "give another --output, or remove the folder to start afresh")
    elif results_path.is_file() and results_path.stat().st_size > 0:
        raise SweepError(f"{results_path} exists without the sweep.json that says which sweep wrote it: "
                         "give another --output, or remove the file")
    else:
        with atomic_write(id_path) as tmp:
            tmp.write_text(json.dumps(identity, indent=2) + "\n", encoding="utf-8")


def read_results(path: Path, fields: list[str] | None = None, repair: bool = False) -> list[dict]:
    """The rows of results.csv. With `fields`, the header must be exactly those columns. A last line
    cut mid-row (no line end, or too few cells: a crash or a full disk while writing) is dropped from
    the file when `repair`, so its case runs again; otherwise refused. Any other bad row is refused."""
    if not path.is_file():
        return []
    text = read_text(path, "results.csv")
    if not text:
        return []
    lines = text.split("\n")
    header = next(csv.reader([lines[0]]))
    if fields is not None and header != fields:
        raise SweepError(f"{path}: its columns ({', '.join(header[:4])}, ...) are not those of this sweep "
                         f"({', '.join(fields[:4])}, ...): give another --output")
    complete = text.endswith("\n")
    body = [ln for ln in lines[1:] if ln != ""]
    rows = []
    for k, line in enumerate(body):
        cells = next(csv.reader([line]))
        last = k == len(body) - 1
        if len(cells) != len(header) or (last and not complete):
            if last and repair:
                good = text[: text.rfind(line)]
                from ..io.files import open_own
                with open_own(path, "--output (results.csv)", append=False) as fh:
                    fh.truncate(len(good.encode("utf-8")))
                print(f"hipwear: {path}: its last row was cut mid-line (a crash or a full disk while writing); "
                      "dropped it, that case runs again", file=sys.stderr)
                break
            raise SweepError(f"{path}: line {k + 2} has {len(cells)} values, expected {len(header)}")
        rows.append(dict(zip(header, cells)))
    seen: set[str] = set()
    unique_rows = []
    for r in rows:   # a case written twice (two writers before the lock, an old file): its first row counts
        if r.get("case_id") in seen:
            continue
        seen.add(r.get("case_id", ""))
        unique_rows.append(r)
    return unique_rows


class _Writer:
    """Appends rows to results.csv, flushing each (only the client process writes)."""

    def __init__(self, path: Path, fields: list[str]) -> None:
        from ..io.files import open_own
        self.fh = open_own(path, "--output (results.csv)")
        new = os.fstat(self.fh.fileno()).st_size == 0
        self.w = csv.DictWriter(self.fh, fieldnames=fields)
        if new:
            self.w.writeheader()
            self.fh.flush()

    def write(self, row: dict) -> None:
        self.w.writerow({k: _cell(v) for k, v in row.items() if k != WARNINGS})
        self.fh.flush()

    def close(self) -> None:
        self.fh.close()


def _cell(v: object) -> object:
    """A value as it goes into results.csv: floats (numpy's too) as their shortest repr."""
    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, np.integer):
        return int(v)
    return v


def _connect(scheduler: str, timeout_s: float = 10.0):
    distributed = require("dask.distributed", "sweep", "sweeps on Dask (use --scheduler serial without it)")
    try:
        return distributed.Client(scheduler, timeout=f"{timeout_s:g}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"--scheduler {scheduler!r}: no Dask scheduler answered there within {timeout_s:g} s "
                         f"({type(exc).__name__}: {exc}); valid is the address of a running scheduler "
                         "(tcp://HOST:PORT), or 'serial'") from None


#: a LocalCluster is started only for a sweep whose cases would take longer than this in this process
#: [s]: starting one (worker processes, hipwear imported in each) took 3-4 s on 2 cores here
CLUSTER_WORTH_S = 30.0
#: the cost of a node-step assumed in that estimate [s]: simulate on the native core measured 19-24 ns
#: (one thread, 2 to 0.5 deg meshes) in docs/benchmarks.md's run, taken at twice that for slower machines
NODE_STEP_S = 40e-9


def estimated_seconds(tasks: list[dict]) -> float:
    """The cases' cost in this process, estimated from their node-steps (nodes x steps, times the
    worn-surface solve's passes) at NODE_STEP_S."""
    from ..io.activities import load_activity
    from ..model.contact.registry import contact_model_names, get_contact_model_class
    from ..model.limits import FIELD_SOLVE_ITERATIONS
    from ..model.mesh import mesh_size
    steps: dict[str, int] = {}
    total = 0.0
    for t in tasks:
        prm = {**t["base_parameters"], **{k: v for k, v in t["case"].items() if k not in EXTRA_NAMES}}
        p = Parameters.from_mapping({k: v for k, v in prm.items() if k != "cycle_period"})
        name = t["case"].get("activity", t["base"].get("activity", "iso14242-1"))
        if name not in steps:
            steps[name] = int(t["base"].get("steps_per_cycle") or len(load_activity(name).samples(None)[0]))
        field = p.contact_model in contact_model_names() and get_contact_model_class(p.contact_model).field
        total += mesh_size(p.mesh_resolution, p.cup_coverage) * steps[name] * (
            1 + (FIELD_SOLVE_ITERATIONS + 1 if field else 0))
    return total * NODE_STEP_S


def run_sweep(path: str | Path, output: str | Path = "out/sweep", scheduler: str | None = None,
              workers: int | None = None, client=None, quiet: bool = False) -> dict:
    """Run (or resume) a sweep; returns {"results": rows, "computed": n, "skipped": n, "seconds": the
    whole run's wall time [s], "cases_seconds": the cases' own (from the first case's start, after a
    cluster is up, to the last case's row; a cluster's shut-down not counted) [s], ...}.

    Every case is checked before any runs. A case that appears twice in the design (a Sobol or
    table design may repeat a point) is computed once and has one row. The output folder keeps a
    record of the sweep (sweep.json); a rerun into it resumes only the same sweep.

    Where: `scheduler` 'serial' (this process), a Dask scheduler's address, or None: a LocalCluster
    of `workers` processes; with neither scheduler nor workers given, a LocalCluster of 2 only where
    the cases' estimated cost here (estimated_seconds) exceeds CLUSTER_WORTH_S, else this process
    (said in one line: a cluster's start-up would cost more than it saves)."""
    if workers is not None and not (isinstance(workers, int) and not isinstance(workers, bool) and workers >= 1):
        raise SweepError(f"workers = {workers!r} is invalid: valid is an integer >= 1")
    sweep = load_sweep(path)
    out = Path(output)
    cases = design_cases(sweep)
    check_cases(sweep, cases)
    tasks = [{"index": i, "id": case_id(c), "case": c, "base": sweep.base, "base_parameters": sweep.base_parameters}
             for i, c in enumerate(cases)]
    unique = list({t["id"]: t for t in reversed(tasks)}.values())[::-1]   # first occurrence of each case
    fields = ["case_index", "case_id", *(f"vary_{n}" for n in (sweep.vary or cases[0])), *result_columns()]
    results_path = out / "results.csv"
    out.mkdir(parents=True, exist_ok=True)
    lock = _lock_folder(out)   # held until this process ends or the sweep is done
    _claim_folder(out, sweep_identity(sweep, fields), results_path)
    done = {r["case_id"] for r in read_results(results_path, fields, repair=True)}
    todo = [t for t in unique if t["id"] not in done]
    writer = _Writer(results_path, fields)
    t0 = time.perf_counter()
    say = (lambda *a: None) if quiet else (lambda msg: print(msg, file=sys.stderr, flush=True))
    dup = len(tasks) - len(unique)
    say(f"sweep {sweep.path.name}: {len(tasks)} cases" + (f" ({dup} repeated, computed once)" if dup else "")
        + f", {len(done)} already in {results_path}, {len(todo)} to run")
    if scheduler is None and workers is None and client is None and todo:
        cost = estimated_seconds(todo)
        if cost <= CLUSTER_WORTH_S:
            scheduler = "serial"
            say(f"running the cases in this process: about {cost:.2g} s of work, less than starting a Dask "
                f"LocalCluster repays (above {CLUSTER_WORTH_S:g} s; --workers N starts one anyway)")
    workers = workers or 2
    computed = 0
    t_cases = time.perf_counter()   # reset where a cluster is started: the cases' clock
    t_last = t_cases                # where the last case's row was written
    bar = (lambda done, total: None) if quiet else Progress(unit="cases")   # a bar on a terminal only
    notes: list[str] = []   # the cases' warnings, gathered from the workers
    try:
        if scheduler == "serial":
            for t in todo:
                row = run_case(t)
                notes.extend(row.get(WARNINGS, []))
                writer.write(row)
                t_last = time.perf_counter()
                computed += 1
                bar(computed, len(todo))
        elif todo:
            own = None
            if client is None:
                if scheduler:
                    client = own = _connect(scheduler)
                else:
                    distributed = require("dask.distributed", "sweep",
                                          "sweeps on Dask (use --scheduler serial without it)")
                    cluster = _local_cluster(distributed, workers)
                    client = own = distributed.Client(cluster)
            try:
                from dask.distributed import as_completed
                client.run(warm_worker)   # every worker's set-up at once, before the cases
                t_cases = time.perf_counter()
                on_workers = [{**t, "threads": 1} for t in todo]   # the workers share the cores: one thread a case
                futures = client.map(run_case, on_workers, pure=False, retries=5)
                seen = set()
                for fut in as_completed(futures):
                    row = fut.result()
                    if row["case_id"] in seen:  # defensive: a result is taken once
                        continue
                    seen.add(row["case_id"])
                    notes.extend(row.get(WARNINGS, []))
                    writer.write(row)
                    t_last = time.perf_counter()
                    computed += 1
                    bar(computed, len(todo))
            finally:
                if own is not None:
                    cluster = getattr(own, "cluster", None)
                    own.close()
                    if cluster is not None:
                        cluster.close()
    finally:
        writer.close()
        lock.close()
    rows = sorted(read_results(results_path, fields), key=lambda r: int(r["case_index"]))
    now = time.perf_counter()
    summary = {"results": rows, "computed": computed, "skipped": len(done), "seconds": now - t0,
               "cases_seconds": max(t_last - t_cases, 0.0),
               "path": results_path, "repeated": dup,
               "warnings": {text: notes.count(text) for text in dict.fromkeys(notes)}}
    if sweep.method in ("sobol", "morris") and len(rows) == len(unique):
        by_id = {r["case_id"]: r for r in rows}
        summary["sensitivity"] = sensitivity(sweep, cases, [by_id[t["id"]] for t in tasks], out)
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
    with atomic_write(out / "sensitivity.csv") as tmp, open(tmp, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=list(table[0]))
        w.writeheader()
        w.writerows({k: _cell(v) for k, v in r.items()} for r in table)
    _plot_sensitivity(sweep, table, out / "sensitivity.png")
    return table


def _plot_sensitivity(sweep: Sweep, table: list[dict], path: Path) -> None:
    from .plots import new_figure, save_figure
    outs = sweep.outputs
    fig, axes = new_figure(1, len(outs), figsize=(6 * len(outs), 4.2), squeeze=False)
    for ax, o in zip(axes[0], outs):
        rows = [r for r in table if r["output"] == o]
        x = np.arange(len(rows))
        if sweep.method == "sobol":
            ax.bar(x - 0.2, [r["S1"] for r in rows], 0.4, yerr=[r["S1_conf"] for r in rows], label="first order S1")
            ax.bar(x + 0.2, [r["ST"] for r in rows], 0.4, yerr=[r["ST_conf"] for r in rows], label="total ST")
            ax.set_ylabel("Sobol index [-]")
        else:
            ax.bar(x, [r["mu_star"] for r in rows], yerr=[r["mu_star_conf"] for r in rows], label="mu*")
            unit = "m^3" if "_m3_" in o else "m" if "_m_" in o else "Pa" if o.endswith("_pa") else "-"
            ax.set_ylabel(f"Morris mu* [{unit}]")
        ax.set_xticks(x, [r["parameter"] for r in rows], rotation=30, ha="right", fontsize=8)
        ax.set_title(o, fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def format_sensitivity(table: list[dict]) -> str:
    if not table:
        return ""
    keys = [k for k in table[0] if k not in ("output", "parameter")]
    lines = [f"{'output':<34} {'parameter':<20} " + " ".join(f"{k:>12}" for k in keys)]
    width = max(34, max(len(r["output"]) for r in table))
    lines[0] = f"{'output':<{width}} {'parameter':<20} " + " ".join(f"{k:>12}" for k in keys)
    wide = 0
    for r in table:
        lines.append(f"{r['output']:<{width}} {r['parameter']:<20} " + " ".join(f"{r[k]:>12.4g}" for k in keys))
        wide += sum(1 for k in keys if k.endswith("_conf") and k[:-5] in r and abs(r[k]) > abs(r[k[:-5]]))
    if wide:
        n = sum(1 for r in table for k in keys if k.endswith("_conf") and k[:-5] in r)
        lines.append(f"note: {wide} of the {n} indices have a 95 % confidence half-width larger than the index itself "
                     "(their interval holds zero): the design is too small to rank these parameters; raise [design] "
                     "samples and run again")
    return "\n".join(lines)
