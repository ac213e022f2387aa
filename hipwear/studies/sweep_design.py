"""A sweep file (TOML: [base], [design], [vary.NAME]) read and checked, and the cases of its design
(grid, Sobol, Morris or a cases table), each checked before anything runs. Running them:
hipwear.studies.sweep."""
from __future__ import annotations

import csv
import io
import itertools
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..extras import require
from ..io.files import read_text, resolve_in
from ..model.accumulator import MAX_LOAD
from ..model.activity import MAX_STEPS_PER_CYCLE
from ..errors import HipwearError, SweepError
from ..model.laws import BUILTIN_LAWS
from ..model.parameters import BOOLEAN_PARAMETERS, STRING_PARAMETERS, Parameters, names as parameter_names
from ..io.config import angles_in_radians, read_toml


EXTRA_NAMES = ("load_scale", "activity")
METHODS = ("grid", "sobol", "morris", "table")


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


#: keys of each table of a sweep file, and what a [vary.NAME] table may hold per method
BASE_KEYS = ("activity", "cycles", "steps_per_cycle", "parameters")
DESIGN_KEYS = ("method", "samples", "seed", "table", "outputs")
VARY_KEYS = {"grid": ("values", "range"), "table": (), "sobol": ("bounds", "distribution", "parameters"),
             "morris": ("bounds",)}
#: SALib distributions and the number of parameters each takes
DISTRIBUTIONS = {"unif": 2, "norm": 2, "triang": 3, "lognorm": 2}


def _is_int(x: object) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


def _is_number(x: object) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and bool(np.isfinite(x))


def _check_keys(p: Path, table: str, data: dict, valid: tuple[str, ...]) -> None:
    for k in data:
        if k not in valid:
            raise SweepError(f"{p}: {table} key {k!r} is invalid: valid keys are {', '.join(valid) or 'none'}")


def _check_vary(p: Path, name: str, spec: dict, method: str) -> None:
    """Keys, types and ranges of one [vary.NAME] table."""
    where = f"[vary.{name}]"
    _check_keys(p, where, spec, VARY_KEYS[method])
    text = name == "activity" or name in STRING_PARAMETERS
    _check_grid_spec(p, where, spec, text)
    _check_distribution_spec(p, where, spec)
    if method == "grid" and not ("values" in spec or "range" in spec):
        raise SweepError(f"{p}: {where} needs 'values' or 'range = [low, high, n]' for a grid")
    if method in ("sobol", "morris"):
        if text:
            raise SweepError(f"{p}: [vary.{name}] is categorical: use method grid or table")
        if "bounds" not in spec and "parameters" not in spec:
            raise SweepError(f"{p}: [vary.{name}] needs 'bounds = [low, high]' (or distribution parameters) "
                             f"for {method}")


def _check_grid_spec(p: Path, where: str, spec: dict, text: bool) -> None:
    """`values` and `range` of a [vary.NAME] table."""
    if "values" in spec:
        v = spec["values"]
        ok = isinstance(v, list) and v and all(isinstance(x, str) if text else _is_number(x) for x in v)
        if not ok:
            raise SweepError(f"{p}: {where} values = {v!r} is invalid: valid is a non-empty list of "
                             + ("names" if text else "numbers"))
        if len({repr(x) for x in v}) != len(v):
            dup = next(x for x in v if v.count(x) > 1)
            raise SweepError(f"{p}: {where} values = {v!r} lists {dup!r} twice: valid lists each value once")
    if "range" in spec:
        r = spec["range"]
        if text or not (isinstance(r, list) and len(r) == 3 and _is_number(r[0]) and _is_number(r[1])
                        and _is_int(r[2]) and r[2] >= 1 and (r[2] == 1 or r[0] != r[1])):
            raise SweepError(f"{p}: {where} range = {r!r} is invalid: valid is [low, high, n] with numbers "
                             "low != high and an integer n >= 1")


def _check_distribution_spec(p: Path, where: str, spec: dict) -> None:
    """`bounds`, `distribution` and `parameters` of a [vary.NAME] table."""
    if "bounds" in spec:
        b = spec["bounds"]
        if not (isinstance(b, list) and len(b) == 2 and all(map(_is_number, b)) and b[0] < b[1]):
            raise SweepError(f"{p}: {where} bounds = {b!r} is invalid: valid is [low, high] with numbers low < high")
    if "distribution" in spec or "parameters" in spec:
        d = spec.get("distribution", "unif")
        if d not in DISTRIBUTIONS:
            raise SweepError(f"{p}: {where} distribution = {d!r} is invalid: valid is one of "
                             + ", ".join(DISTRIBUTIONS))
        prm = spec.get("parameters", spec.get("bounds"))
        n = DISTRIBUTIONS[d]
        if not (isinstance(prm, list) and len(prm) == n and all(map(_is_number, prm))):
            raise SweepError(f"{p}: {where} parameters = {prm!r} is invalid: valid for {d!r} is a list of {n} numbers")
        if d in ("norm", "lognorm") and prm[1] <= 0:
            raise SweepError(f"{p}: {where} parameters = {prm!r} is invalid: valid has a standard deviation > 0")
        if d in ("unif", "triang") and not prm[0] < prm[1]:
            raise SweepError(f"{p}: {where} parameters = {prm!r} is invalid: valid has low < high")


def _check_base(p: Path, base: dict) -> dict:
    """The [base] table checked; returns its parameters table."""
    _check_keys(p, "[base]", base, BASE_KEYS)
    base_params = base.pop("parameters", {})
    if not isinstance(base_params, dict):
        raise SweepError(f"{p}: [base] parameters = {base_params!r} is invalid: valid is a [base.parameters] table")
    if "activity" in base and not isinstance(base["activity"], str):
        raise SweepError(f"{p}: [base] activity = {base['activity']!r} is invalid: valid is a name or a CSV path")
    if "cycles" in base and not (_is_number(base["cycles"]) and base["cycles"] > 0):
        raise SweepError(f"{p}: [base] cycles = {base['cycles']!r} is invalid: valid is a number > 0")
    if "steps_per_cycle" in base:
        spc = base["steps_per_cycle"]
        if not (_is_int(spc) or (isinstance(spc, float) and spc.is_integer())) or not 2 <= spc <= MAX_STEPS_PER_CYCLE:
            raise SweepError(f"{p}: [base] steps_per_cycle = {spc!r} is invalid: valid is an integer in "
                             f"[2, {MAX_STEPS_PER_CYCLE}]")
        base["steps_per_cycle"] = int(spc)
    if isinstance(base.get("activity"), str):
        base["activity"] = resolve_in(base["activity"], p)   # a path in a file resolves against the file
    if isinstance(base_params.get("contact_model"), str) and base_params["contact_model"].endswith(".csv"):
        base_params = {**base_params, "contact_model": resolve_in(base_params["contact_model"], p)}
    try:
        base_params = angles_in_radians(base_params, f"{p} [base.parameters]")
        Parameters.from_mapping(dict(base_params))
    except HipwearError as exc:
        raise SweepError(f"{p}: [base.parameters]: {exc}") from None
    return dict(base_params)


def _check_design(p: Path, design: dict) -> tuple[str, list, Path | None]:
    """The [design] table checked; returns (method, outputs, cases table path)."""
    _check_keys(p, "[design]", design, DESIGN_KEYS)
    method = design.get("method", "grid")
    if method not in METHODS:
        raise SweepError(f"{p}: [design] method = {method!r} is invalid: valid is one of {', '.join(METHODS)}")
    for key, low in (("samples", 1), ("seed", 0)):
        if key in design and not (_is_int(design[key]) and design[key] >= low):
            raise SweepError(f"{p}: [design] {key} = {design[key]!r} is invalid: valid is an integer >= {low}")
    outputs = design.get("outputs", [f"wear_volume_m3_{BUILTIN_LAWS[4]}"])
    if not (isinstance(outputs, list) and outputs):
        raise SweepError(f"{p}: [design] outputs = {outputs!r} is invalid: valid is a non-empty list of result columns")
    for o in outputs:
        if o not in result_columns():
            raise SweepError(f"{p}: [design] output {o!r} is invalid: valid is one of {', '.join(result_columns())}")
    table = design.get("table")
    if table is not None and not isinstance(table, str):
        raise SweepError(f"{p}: [design] table = {table!r} is invalid: valid is a CSV file name")
    if method != "table":
        return method, list(outputs), None
    if not table:
        raise SweepError(f"{p}: [design] method = 'table' needs table = 'cases.csv'")
    path = (p.parent / table).resolve()
    if not path.is_file():
        raise SweepError(f"{p}: [design] table = {str(path)!r}: no such file")
    return method, list(outputs), path


def load_sweep(path: str | Path) -> Sweep:
    """Read and check a sweep file; every problem is a SweepError naming file and key."""
    p = Path(path)
    try:
        data = read_toml(p)
    except HipwearError as exc:
        raise SweepError(f"{p}: {exc}") from None
    _check_keys(p, "top-level", data, ("name", "base", "design", "vary"))
    for key in ("base", "design", "vary"):
        if not isinstance(data.get(key, {}), dict):
            raise SweepError(f"{p}: {key} = {data[key]!r} is invalid: valid is a [{key}] table")
    base = dict(data.get("base", {}))
    base_params = _check_base(p, base)
    design = dict(data.get("design", {}))
    method, outputs, table = _check_design(p, design)
    vary = data.get("vary", {})
    if not vary and method != "table":
        raise SweepError(f"{p}: no [vary.NAME] tables: name at least one varied quantity")
    valid = set(parameter_names()) | set(EXTRA_NAMES)
    for name, spec in vary.items():
        if name not in valid:
            raise SweepError(f"{p}: [vary.{name}]: {name!r} is not a parameter name (valid: core parameters, "
                             "load_scale, activity)")
        if not isinstance(spec, dict):
            raise SweepError(f"{p}: [vary.{name}] must be a table (values, range, bounds or distribution)")
        _check_vary(p, name, spec, method)
    return Sweep(p, base, base_params, method, vary, int(design.get("samples", 64)), int(design.get("seed", 1)),
                 outputs, table)


def _values(spec: dict) -> list:
    if "values" in spec:
        return list(spec["values"])
    lo, hi, n = spec["range"]
    return [float(x) for x in np.linspace(float(lo), float(hi), int(n))]   # numbers, not np.float64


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
        if sweep.table is None:
            raise SweepError(f"{sweep.path}: [design] method = 'table' needs table = 'cases.csv'")
        try:
            text = read_text(sweep.table, "[design] table")
        except HipwearError as exc:
            raise SweepError(f"{sweep.path}: {exc}") from None
        rows = list(csv.DictReader(io.StringIO(text)))
        if not rows:
            raise SweepError(f"{sweep.table}: no cases")
        out = []
        for i, r in enumerate(rows):
            case = {}
            if None in r:
                raise SweepError(f"{sweep.table}: case {i} (data row {i + 2}) has more values than the header")
            for k, v in r.items():
                if k not in set(parameter_names()) | set(EXTRA_NAMES):
                    raise SweepError(f"{sweep.table}: column {k!r} is not a parameter name (valid: core "
                                     "parameters, load_scale, activity)")
                case[k] = _table_value(sweep.table, i, k, v)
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


def _table_value(path, row: int, name: str, text: str | None):
    """One cell of a cases table: a name, a Boolean (true/false) or a number, by the column."""
    where = f"{path}: case {row} (data row {row + 2}), column {name!r}"
    if text is None or text.strip() == "":
        raise SweepError(f"{where}: missing value (the row is shorter than the header)")
    if name == "activity" or name in STRING_PARAMETERS:
        return text.strip()
    if name in BOOLEAN_PARAMETERS:
        if text.strip().lower() not in ("true", "false"):
            raise SweepError(f"{where}: {text!r} is invalid: valid is true or false")
        return text.strip().lower() == "true"
    try:
        value = float(text)
    except ValueError:
        raise SweepError(f"{where}: {text!r} is invalid: valid is a number") from None
    if not np.isfinite(value):
        raise SweepError(f"{where}: {text!r} is invalid: valid is a finite number")
    return value


def check_cases(sweep: Sweep, cases: list[dict]) -> None:
    """Validate every case before any runs: parameters in range, activity found, contact model
    available for the implant. A bad case is a SweepError naming it."""
    from ..io.activities import load_activity
    from ..model.contact import make_contact_model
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
            peak = float(np.linalg.norm(activities[name].load, axis=1).max()) * float(c.get("load_scale", 1.0))
            if peak > MAX_LOAD:
                raise SweepError(f"its peak load, {peak:.0f} N, is above {MAX_LOAD:.0f} N, the largest hipwear "
                                 "accepts (above any hip contact force measured in vivo)")
            key = tuple(sorted((k, str(v)) for k, v in prm.to_dict().items() if k != "cycle_period"))
            if (key, peak) not in implants:      # the contact model must carry the case's peak load
                make_contact_model(prm).patch(peak)
                implants.add((key, peak))
        except HipwearError as exc:
            raise SweepError(f"{sweep.path}: case {i} ({json.dumps(c, default=repr)}): {exc}") from None


