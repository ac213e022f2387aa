"""OpenSim in the loop: OpenSim computes the hip reaction at every communication step and drives HipWear.fmu.

    python examples/opensim_in_the_loop.py [OUT_DIR]

Needs the extra opensim (pip install 'hipwear[opensim]', OpenSim 4.6 from PyPI). Uses the gait2392
tutorial shipped in models/opensim/gait2392-walk (CC BY 3.0): its model, IK motion, ground reactions,
reserve actuators and Static Optimization forces. At each 10 ms step OpenSim sets the model's state,
applies the actuator forces, realizes the accelerations and gives the hip_r reaction; the head's angular
velocity comes from the femur's and pelvis's; a heel strike (the right vertical ground reaction rising
through 20 N) raises the FMU's cycle_index. HipWear.fmu books the one complete gait cycle between the
two heel strikes; the offline path (the same trial through hipwear.simulate_trial) is printed beside it.
"""
import sys
import warnings
from pathlib import Path

import hipwear as hw
from hipwear.fmi.opensim_loop import couple_opensim
from hipwear.fmu_src.build import build_fmu
from hipwear.io.data import models_dir
from hipwear.io.opensim_model import OpenSimHip, opensim_trial, read_forces

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "out" / "examples"
out.mkdir(parents=True, exist_ok=True)
pipe = models_dir() / "opensim" / "gait2392-walk"

hip = OpenSimHip.open(pipe / "subject01_simbody_adjusted_StaticOp.osim", pipe / "foot_floor_loads.xml",
                      [pipe / "gait2392_SO_weak_Residual_Actuators.xml"], side="right")
states = hip.states(pipe / "subject01_walk1_Kinematics.sto", 0.5, 2.0)     # OpenSim's AnalyzeTool, 100 Hz
forces = read_forces(pipe / "subject01_walk1_StaticOptimization_force.sto")
params = hw.Parameters(side="right", cycle_mode="master")                   # cycles from the master

fmu = build_fmu(out / "HipWear.fmu")
run = couple_opensim(fmu, hip, states, forces, params, cycles_per_period=1e6)   # each booked cycle: 1e6
with warnings.catch_warnings():
    warnings.simplefilter("ignore", hw.HipwearWarning)
    offline = hw.simulate_trial(opensim_trial(hip, states, forces), params, cycles_per_period=1e6)

starts = [float(run.times[k]) for k in range(1, len(run.cycle_index)) if run.cycle_index[k] != run.cycle_index[k - 1]]
print(f"OpenSim {hip.osim.GetVersion().split('-')[0]} in the loop: {len(run.cycle_index)} steps of 10 ms, heel "
      f"strikes at {', '.join(f'{t:.2f}' for t in starts)} s, {run.outputs['cycles_completed']} cycle booked "
      f"({run.outputs['last_cycle_duration']:.2f} s), per million cycles:")
print(f"{'law':<30} {'V, FMU [mm^3/Mc]':>17} {'V, offline':>11} {'h_max, FMU [mm/Mc]':>19}")
for law in hw.BUILTIN_LAWS:
    print(f"{law:<30} {1e9 * run.outputs[f'wear_volume_{law}']:>17.3f} {1e9 * offline.wear_volume(law):>11.3f} "
          f"{1e3 * run.outputs[f'wear_depth_max_{law}']:>19.4f}")
