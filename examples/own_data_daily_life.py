"""Daily life from your own data: two activities imported from femur-frame forces in %BW plus OpenSim
angles in degrees (hipwear import-loads), mixed by their counts per year, wear per year beside the
published clinical rates. Needs no extra.

The forces here are SYNTHETIC, made by this script (a twin-peak resultant pointing along the mean
direction of the 10 OrthoLoad patients' walking peaks); they stand in for your OrthoLoad, HIP98,
AnyBody or OpenSim data. The angles are the shipped OpenSim gait2392 trial (real, CC BY 3.0).

    python examples/own_data_daily_life.py [OUT_DIR]
"""
import math
import sys
from pathlib import Path

import numpy as np

import hipwear as hw
from hipwear.io.activities import load_activity, save_activity
from hipwear.io.data import models_dir
from hipwear.io.loads import import_loads
from hipwear.io.tables import write_table
from hipwear.studies.clinical import CONVENTIONAL_UHMWPE_RATES
from hipwear.studies.invivo import measured_peaks
from hipwear.studies.mix import load_mix, simulate_mix

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)
kinematics = models_dir() / "opensim" / "gait2392-walk" / "subject01_walk1_Kinematics.sto"   # inDegrees = yes
cycle = tuple(map(float, load_activity("opensim-gait2392-walk").meta["cycle_s"].split()))
direction = measured_peaks().shares.mean(axis=0)
direction /= np.linalg.norm(direction)

# two synthetic force courses on the femoral head, per cent of the cycle, in %BW (femur frame)
pct = np.linspace(0.0, 100.0, 201)
humps = np.exp(-((pct - 15) / 7) ** 2) + 0.9 * np.exp(-((pct - 50) / 7) ** 2)
activities = {}
for name, peak_bw in (("walking", 250.0), ("heavier", 320.0)):       # synthetic levels, not measured ones
    resultant = 30.0 + (peak_bw - 30.0) * humps                       # 30 %BW in swing
    force = resultant[:, None] * direction[None, :]
    path = write_table(out / f"{name}_force.csv", {"cycle": ("%", pct)} | {
        c: ("%BW", force[:, k]) for k, c in enumerate(("F_lateral", "F_anterior", "F_superior"))},
        meta={"side": "right", "source": "synthetic, made by examples/own_data_daily_life.py"})
    act = import_loads(path, kinematics, "right", "head", body_weight=750.0, cycle=cycle, name=f"synthetic-{name}")
    activities[name] = save_activity(act, out / f"{name}.csv")
    print(f"imported {name}: peak {np.linalg.norm(act.load, axis=1).max():.0f} N, period {act.period:.3f} s")

mix = out / "mix.toml"
mix.write_text('source = "synthetic example: 2.0e6 walking and 0.2e6 heavier cycles a year"\n[mix]\n'
               '"walking.csv" = 2.0e6\n"heavier.csv" = 0.2e6\n', encoding="utf-8")
years = 1.0
res = simulate_mix(load_mix(mix), hw.Parameters(cup_inclination=math.radians(35)), years=years)
rates = ", ".join(f"{1e3 * r.rate:.2f} [{r.key}]" for r in CONVENTIONAL_UHMWPE_RATES)
print(f"{'law':30s} {'h_max [mm/year]':>16s} {'V [mm^3/year]':>14s}")
for law in res.laws:
    print(f"{law:30s} {1e3 * res.wear_depth_max(law) / years:16.3f} {1e9 * res.wear_volume(law) / years:14.1f}")
print(f"published clinical penetration of conventional UHMWPE [mm/year], for context: {rates}")
