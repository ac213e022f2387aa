"""OpenSim walking trial -> hipwear activity -> HipWear.fmu co-simulated with fmpy.

    python examples/opensim_walk_fmu.py [OUT_DIR] [DATA_DIR]

DATA_DIR holds subject01_walk1_JointReaction_pelvis.sto and subject01_walk1_Kinematics.sto
(default: the trial shipped in models/opensim/gait2392-walk, CC BY 3.0). Prints h_max (mm/Mc) and V (mm^3/Mc) per law.
Needs no extra (the core install).
"""
import sys
from pathlib import Path

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.fmu_src.build import build_fmu
from hipwear.io.opensim import import_opensim

root = Path(__file__).resolve().parent.parent
out = Path(sys.argv[1]) if len(sys.argv) > 1 else root / "out" / "examples"
data = Path(sys.argv[2]) if len(sys.argv) > 2 else root / "models" / "opensim" / "gait2392-walk"
out.mkdir(parents=True, exist_ok=True)

walk = import_opensim(data / "subject01_walk1_JointReaction_pelvis.sto", data / "subject01_walk1_Kinematics.sto",
                      side="right", cycle=(0.6183, 1.8533))  # heel strikes from the trial's README
hw.save_activity(walk, out / "opensim-walk.csv")
fmu = build_fmu(out / "HipWear.fmu")
params = hw.Parameters(side="right", cup_inclination=0.6109)  # 35 deg, in vivo
res = run_fmu(fmu, walk, params, cycles=1, cycles_per_period=1e6)
print(f"OpenSim walk (right hip, period {walk.period:.3f} s) through HipWear.fmu, per million cycles:")
print(f"{'law':<30} {'h_max [mm/Mc]':>14} {'V [mm^3/Mc]':>12}")
for law in hw.BUILTIN_LAWS:
    print(f"{law:<30} {1e3 * res[f'wear_depth_max_{law}'][-1]:>14.4f} {1e9 * res[f'wear_volume_{law}'][-1]:>12.3f}")
