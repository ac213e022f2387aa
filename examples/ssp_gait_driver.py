"""GaitDriver.fmu -> HipWear.fmu as an SSP system, run with fmpy.ssp and libcosim, compared with
feeding HipWear.fmu the activity directly.

The SSP binds HipWear's cycles_per_period = 1e6 (one played cycle books 1e6 real ones). libcosim
applies SSP parameter bindings; fmpy.ssp drops them silently (its wear would be 1e6 times too small),
so they are handed to it with `parameter_set=fmpy_parameter_set(ssp)`.

Needs the extra `ssp` (libcosimpy): pip install 'hipwear[ssp]'.

    python examples/ssp_gait_driver.py [OUT_DIR]
"""
import sys
from pathlib import Path

try:
    import libcosimpy  # noqa: F401  (the extra this example needs, checked before any work)
except ImportError:
    sys.exit("examples/ssp_gait_driver.py needs the optional package libcosimpy: pip install 'hipwear[ssp]'")

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.fmu_src.build import build_fmu
from hipwear.fmi.ssp import fmpy_parameter_set, write_ssp

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "out" / "examples"
out.mkdir(parents=True, exist_ok=True)
cycles = 2
hip = build_fmu(out / "HipWear.fmu")
gait = build_fmu(out / "GaitDriver.fmu", kind="GaitDriver")
ssp = write_ssp(out / "gait_hipwear.ssp", hip, gait, activity="iso14242-1", stop_time=float(cycles),
                hipwear_parameters={"cycles_per_period": 1e6})
bound = fmpy_parameter_set(ssp)     # fmpy.ssp ignores the SSP's own bindings: pass them
law = "liu_cross_shear"

from fmpy.ssp.simulation import simulate_ssp  # noqa: E402
r = simulate_ssp(str(ssp), stop_time=float(cycles), step_size=0.01, parameter_set=bound)
v_fmpy = r[f"hip.wear_volume_{law}"][-1]
# fmpy.ssp hands values over one step late; a one-step pre-roll (not booked) delivers the first sample
r = simulate_ssp(str(ssp), start_time=-0.01, stop_time=float(cycles), step_size=0.01, parameter_set=bound)
v_fmpy_preroll = r[f"hip.wear_volume_{law}"][-1]

from libcosimpy.CosimExecution import CosimExecution  # noqa: E402
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # noqa: E402
from libcosimpy.CosimObserver import CosimObserver  # noqa: E402
log_output_level(CosimLogLevel.WARNING)
ex = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=10_000_000)
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
ex.simulate_until(target_time=int(cycles * 1e9))
idx = ex.slave_index_from_instance_name("hip")
ref = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
v_cosim = obs.last_real_values(idx, [ref[f"wear_volume_{law}"]])[0]

direct = run_fmu(hip, hw.load_activity("iso14242-1"), cycles=cycles, cycles_per_period=1e6)[f"wear_volume_{law}"][-1]
print(f"V after {cycles} played cycles x 1e6, {law} [m^3]: direct {direct:.6e}, libcosim SSP {v_cosim:.6e}, "
      f"fmpy.ssp {v_fmpy:.6e}, fmpy.ssp with pre-roll {v_fmpy_preroll:.6e}")
print(f"libcosim / direct - 1 = {v_cosim / direct - 1:.2e}; fmpy.ssp / direct - 1 = {v_fmpy / direct - 1:.2e} "
      f"(first step sees no load); with a one-step pre-roll {v_fmpy_preroll / direct - 1:.2e}")
