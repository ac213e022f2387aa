"""HipWear.fmu's result_file -> VTK surface for ParaView, CSV maps and PNG figures.

Needs the extra `vtk` (meshio): pip install 'hipwear[vtk]'.

    python examples/paraview_export.py [OUT_DIR]
"""
import sys
from pathlib import Path

try:
    import meshio  # noqa: F401  (the extra this example needs, checked before any work)
except ImportError:
    sys.exit("examples/paraview_export.py needs the optional package meshio: pip install 'hipwear[vtk]'")

import hipwear as hw
from hipwear.fmi.cosim import run_fmu
from hipwear.fmu_src.build import build_fmu
from hipwear.io.output import read_maps, write_vtk
from hipwear.studies.plots import figures_from_maps

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent.parent / "out" / "examples"
out.mkdir(parents=True, exist_ok=True)
fmu = build_fmu(out / "HipWear.fmu")
maps = out / "fmu_maps.csv"
run_fmu(fmu, hw.load_activity("iso14242-1"), cycles=1, cycles_per_period=1e6, result_file=str(maps.resolve()))
print("wrote", write_vtk(read_maps(maps), out / "cup_wear.vtk"))
for p in figures_from_maps(maps, hw.Parameters(), out / "figures", per_mc=1.0, title="HipWear.fmu result_file"):
    print("wrote", p)
