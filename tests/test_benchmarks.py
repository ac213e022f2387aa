"""The benchmark command's short mode runs in CI so that it cannot rot (no timed assertions)."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_benchmarks_short_mode_runs_and_prints_ratios():
    # a hang guard, not a time limit: far above any honest run on a loaded machine (it takes about 20 s)
    r = subprocess.run([sys.executable, "-m", "benchmarks", "--short"], cwd=ROOT, capture_output=True, text=True,
                       timeout=3600)
    assert r.returncode == 0, r.stderr[-3000:]
    out = r.stdout
    assert "| benchmark | measured | ratio | check | target |" in out
    for key in ("cross-shear: closed form", "one cycle, 100 steps", "scaling with nodes",
                "HipWear.fmu native, raw FMI calls", "HipWear.fmu python runtime, raw FMI calls", "fmpy.simulate_fmu",
                "start-up: HipWear.fmu (native runtime)", "the machine's bound for the kernel",
                "one ISO cycle, 100 steps", "ratio to simulate numba: native", "step loop / bound",
                "default / one BLAS thread", "built again with nothing changed", "sweep of", "--version",
                "a walked trial"):
        assert key in out, key
    # issue 34's table: every way of one ISO cycle as a ratio to simulate with numba, in the same run
    row = next(x for x in out.splitlines() if x.startswith("| one ISO cycle"))
    ratios = dict(r.split(" ") for r in row.split("ratio to simulate numba: ")[1].split(" |")[0].split(", "))
    assert {"native", "numpy", "fmu", "loop"} <= set(ratios) and all(float(v) > 0 for v in ratios.values())
    assert "x faster" in out and "ratio " in out
    # the closed form and the minimisation agree (a contract, not a timing)
    line = next(x for x in out.splitlines() if x.startswith("| cross-shear"))
    diff = float(line.split("max abs diff ")[1].split(" ")[0])
    assert diff < 1e-6
