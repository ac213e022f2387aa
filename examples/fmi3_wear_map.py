"""HipWear for FMI 3.0: co-simulate the ISO cycle with fmpy and draw the wear map from the FMU's
array outputs alone (wear_depth_map on node_xc, node_yc): a master needs no hipwear to see where the
cup wears. Needs no extra (the core install; matplotlib draws the map).

    python examples/fmi3_wear_map.py [OUT_DIR]
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi3 import FMU3Slave  # noqa: E402

import hipwear as hw  # noqa: E402
from hipwear.fmu_src.build import build_fmu  # noqa: E402

out = Path(sys.argv[1] if len(sys.argv) > 1 else "out")
out.mkdir(parents=True, exist_ok=True)
fmu = build_fmu(out / "HipWear-fmi3.fmu", fmi=3)          # hipwear build-fmu --fmi 3
md = read_model_description(str(fmu))
vr = {v.name: v.valueReference for v in md.modelVariables}
slave = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), modelIdentifier="HipWear", instanceName="map")
slave.instantiate()
slave.setFloat64([vr["cycles_per_period"]], [1e6])         # one simulated cycle books a million
slave.enterInitializationMode(startTime=0.0)
slave.exitInitializationMode()
act = hw.load_activity("iso14242-1")                      # the inputs: any source of load and angular velocity
t, loads, omegas = act.samples()
inputs = [vr[n] for n in ("load_x", "load_y", "load_z", "omega_x", "omega_y", "omega_z")]
time = 0.0
for load, omega in zip(loads, omegas):
    slave.setFloat64(inputs, [*load, *omega])
    slave.doStep(time, 0.01)
    time += 0.01
nodes = slave.getUInt64([vr["nodes"]])[0]
depth = np.array(slave.getFloat64([vr["wear_depth_map"]], nValues=nodes))      # [m] after 1e6 cycles
xc = np.array(slave.getFloat64([vr["node_xc"]], nValues=nodes))
yc = np.array(slave.getFloat64([vr["node_yc"]], nValues=nodes))
area = np.array(slave.getFloat64([vr["node_area"]], nValues=nodes))
volume = slave.getFloat64([vr["wear_volume"]])[0]
slave.terminate()
slave.freeInstance()
fig, ax = plt.subplots(figsize=(5.5, 4.6))
tc = ax.tricontourf(mtri.Triangulation(1e3 * xc, 1e3 * yc), 1e3 * depth, levels=12, cmap="inferno")
fig.colorbar(tc, ax=ax, label="h [mm/Mc]")
ax.set_aspect("equal")
ax.set_xlabel("x_c [mm] (anterior)")
ax.set_ylabel("y_c [mm]")
ax.set_title("liu_cross_shear wear map from HipWear.fmu (FMI 3.0)", fontsize=9)
fig.tight_layout()
fig.savefig(out / "fmi3_wear_map.png", dpi=110)
print(f"{nodes} nodes; h_max {1e3 * depth.max():.4f} mm/Mc; V {1e9 * volume:.3f} mm^3/Mc "
      f"(sum of the map times the areas: {1e9 * float(depth @ area):.3f}); wrote {out / 'fmi3_wear_map.png'}")
