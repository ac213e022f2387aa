"""The paper's studies and daily life: `compare-*`, `sensitivity`, `daily-life`."""
from __future__ import annotations
import math
from pathlib import Path
from ..io.activities import load_activity
from ..errors import ParameterError
from .common import NOTES, STUDY_ACTIVITY, _check_outputs, _setup
from .run import _mix_run, _print_mix


def _study(name, make_cases, args, laws=None, default_activity: str = STUDY_ACTIVITY) -> int:
    from ..studies import paper as studies
    from ..citations import collect
    activity, params, _ = _setup(args, default_activity)
    _check_outputs(args, folders=("output",))
    cases = make_cases(activity, params)
    results = studies.run_cases(cases, laws=laws, quiet=NOTES.level == 0)
    out = Path(args.output)
    table = studies.report(name, cases, results, out, maps=not args.no_maps)
    print(studies.format_table(table))
    for c, r in zip(cases, results):
        for w in r.warnings:
            NOTES.warn(w, c.label)
    print(f"wrote {out}/{name}.csv, .json and PNG figures")
    print("references: " + ", ".join(collect(*(r.references for r in results))) + f" (in full in {name}.json)")
    return 0


def cmd_compare_laws(args) -> int:
    from ..studies import paper as studies
    return _study("compare-laws", studies.compare_laws, args)


def cmd_sensitivity(args) -> int:
    from ..studies import paper as studies
    make = {"kinematics": studies.sensitivity_kinematics, "load-components": studies.sensitivity_load_components,
            "body-weight": studies.sensitivity_body_weight}[args.which]
    return _study(f"sensitivity-{args.which}", make, args)


def cmd_compare_activities(args) -> int:
    from ..studies import paper as studies
    pairs = []
    for spec in args.cases:
        name, _, incl = spec.partition("@")
        try:
            angle = math.radians(float(incl)) if incl else None
        except ValueError:
            raise ParameterError("case", spec, "NAME or NAME@INCLINATION_DEG, the inclination a number "
                                 "of degrees") from None
        pairs.append((load_activity(name), angle))

    def make(_activity, params):
        return studies.compare_activities([(a, b if b is not None else params.cup_inclination) for a, b in pairs],
                                          params)
    return _study("compare-activities", make, args)


def cmd_compare_cs(args) -> int:
    from ..studies import paper as studies
    return _study("compare-cs", studies.compare_cross_shear, args)


def cmd_daily_life(args) -> int:
    """Wear per year of a mix of daily activities, by activity and law, with the mix's wear maps and
    published clinical penetration rates beside them."""
    from ..citations import collect, formatted
    from ..studies.clinical import CONVENTIONAL_UHMWPE_RATES
    from ..io.output import write_json
    from ..model.sums import weighted_sum
    from ..studies.plots import bars_figure, wear_maps_figure
    _check_outputs(args, folders=("output",))
    if args.fmu:
        from ..io.files import input_file
        input_file(args.fmu, "--fmu")
        if args.update_every_years is not None or args.creep:
            raise ParameterError("--fmu", args.fmu, "given without --update-every-years and --creep (the FMU runs "
                                 "the mix on the new cup, as the library does without them)")
    res = _mix_run(args)
    for w in res.warnings:
        NOTES.warn(w)
    _print_mix(res)
    fmu_summary = _fmu_mix(args, res) if args.fmu else None
    out = Path(args.output)
    per_year = {law: 1e3 * res.wear_depth(law) / res.years for law in res.laws}
    wear_maps_figure(res.mesh, per_year, out / "daily-life_wear_maps.png", common_scale=False,
                     unit_label="h [mm/year]", title=f"mix {Path(args.mix).name}")
    labels, h, v, groups = [], [], [], []
    for name in res.mix.events:
        for law in res.laws:
            labels.append(law)
            groups.append(Path(name).stem)
            d = res.depth[name][law] / res.years
            h.append(1e3 * float(d.max()))
            v.append(1e9 * weighted_sum(d, res.mesh.area))
    bars_figure(labels, h, v, out / "daily-life_bars.png", title="wear per year by activity", per="year",
                cases=groups, reference_lines=[(1e3 * r.rate, f"clinical {1e3 * r.rate:.2f} mm/year [{r.key}]")
                                               for r in CONVENTIONAL_UHMWPE_RATES])
    print("published clinical penetration rates of conventional UHMWPE (radiographic: penetration holds creep "
          "as well as wear; see each method):")
    for rate in CONVENTIONAL_UHMWPE_RATES:
        spread = (f" ({1e3 * rate.low:.3f} to {1e3 * rate.high:.3f}, {rate.spread})" if rate.low is not None
                  and rate.high is not None else "")
        print(f"  {1e3 * rate.rate:.3f} mm/year{spread}  [{rate.key}] {rate.method}")
    summary = res.summary()
    refs = collect(res.references, [rate.key for rate in CONVENTIONAL_UHMWPE_RATES])
    summary["clinical_penetration_rates"] = [rate.as_dict() for rate in CONVENTIONAL_UHMWPE_RATES]
    summary["references"] = formatted(refs)
    if fmu_summary is not None:
        summary["fmu"] = fmu_summary
    write_json(summary, out / "daily-life.json")
    print("references: " + ", ".join(refs) + " (in full in daily-life.json)")
    print(f"wrote {out}/daily-life.json, daily-life_wear_maps.png and daily-life_bars.png")
    return 0


def _fmu_mix(args, res) -> dict:
    """The same mix through HipWear.fmu, cycles from the master (hipwear.fmi.cosim.run_fmu_mix), printed
    beside the library's; the JSON's "fmu" part (SI, per year)."""
    from ..fmi.cosim import run_fmu_mix
    got = run_fmu_mix(args.fmu, res.mix, res.params, years=res.years, cycle_mode="master")
    print(f"\nthe same mix through {Path(args.fmu).name}, each cycle marked by the master's cycle_index:")
    print(f"{'law':<30} {'V FMU [mm^3/year]':>18} {'V library':>12} {'relative difference':>20}")
    laws: dict[str, dict] = {}
    out = {"cycle_mode": "master", "laws": laws}
    for law in res.laws:
        if law not in got["laws"]:
            continue
        v_fmu = got["laws"][law]["wear_volume_m3"] / res.years
        v_lib = res.wear_volume(law) / res.years
        diff = abs(v_fmu - v_lib) / v_lib if v_lib > 0 else abs(v_fmu)
        print(f"{law:<30} {1e9 * v_fmu:>18.4f} {1e9 * v_lib:>12.4f} {diff:>20.2e}")
        laws[law] = {"wear_volume_m3_per_year": v_fmu,
                            "wear_depth_max_m_per_year": got["laws"][law]["wear_depth_max_m"] / res.years,
                            "relative_difference_to_library": diff}
    return out


def cmd_compare_kc(args) -> int:
    from ..studies import paper as studies
    from ..io.tables import write_table
    rc = _study("compare-kc", studies.compare_laws, args, laws=list(studies.KC_LAWS))
    print(f"wrote {studies.kc_figure(Path(args.output) / 'compare-kc_fig15.png')}")
    table = studies.factor_table()
    keys = list(table[0])
    write_table(Path(args.output) / "compare-kc-factors.csv", {k: ("", [r[k] for r in table]) for k in keys},
                meta={"study": "k_c = k_f(CS, p) p against pressure (Kang 2009) and fits of Kang 2008 data",
                      "units": "kc dimensionless; kf in mm^3/(N m)"}, units_in_header=False)
    print(f"{'CS':>6} {'Liu k_c':>10} " + " ".join(f"{k.replace('kc_at_', 'k_c@'):>12}" for k in keys[4:])
          + f" {'k_f log fit':>12} {'k_f lin fit':>12}  (k_f in mm^3/(N m))")
    for r in table:
        print(f"{r['cs']:>6.2f} {r['liu_kc']:>10.3e} " + " ".join(f"{r[k]:>12.3e}" for k in keys[4:])
              + f" {r['kf_log_fit_mm3_per_Nm']:>12.3e} {r['kf_linear_fit_mm3_per_Nm']:>12.3e}")
    return rc
