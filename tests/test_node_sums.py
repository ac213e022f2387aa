"""hipwear.model.sums: the sums over the cup's nodes, and that a run and what is read off it wake no BLAS
threads (numpy's @ on node vectors hands them to BLAS, whose threads then spin on the other cores
through the next run: a run's CPU time doubled, and two sweep workers each ran 2.5 times as long)."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np

from hipwear.model.sums import in_frame, in_node_order, resultant, weighted_sum, weighted_sums


def test_the_sums_are_the_exact_sums_to_rounding_and_in_node_order_is_sequential():
    rng = np.random.default_rng(7)
    v, w, m, f = rng.random(20001), rng.random(20001), rng.random((6, 20001)), rng.random((3, 3))
    vecs = rng.standard_normal((20001, 3))
    assert abs(weighted_sum(v, w) / math.fsum(v * w) - 1) < 1e-13   # fsum: the correctly rounded sum
    np.testing.assert_allclose(weighted_sums(m, w), [math.fsum(row * w) for row in m], rtol=1e-13)
    turned = in_frame(vecs, f)
    for k in range(3):
        np.testing.assert_allclose(turned[:, k], vecs[:, 0] * f[0, k] + vecs[:, 1] * f[1, k] + vecs[:, 2] * f[2, k],
                                   rtol=1e-13, atol=1e-15)
    total = 0.0
    for x in (v * w)[:2000]:   # one term after another, as the C core's loops
        total += float(x)
    assert in_node_order((v * w)[:2000]) == total and in_node_order(np.empty(0)) == 0.0
    r = resultant(w, vecs)
    assert r.shape == (3,) and all(r[k] == in_node_order(w * vecs[:, k]) for k in range(3))


def test_a_run_and_its_summary_wake_no_blas_threads():
    """Other threads' CPU time over runs on both cores and their summaries, with BLAS allowed two threads:
    near nothing (a spinning BLAS thread would add about the main thread's own)."""
    code = """
import math, time, warnings
import hipwear as hw
warnings.simplefilter("ignore")
act, prm = hw.load_activity("iso14242-1"), hw.Parameters(mesh_resolution=math.radians(1))
runs = [lambda b=b: hw.simulate(act, prm, backend=b, steps_per_cycle=25) for b in ("auto", "numpy")]
for run in runs:
    r = run(); r.summary(); r.table()
t0, c0 = time.process_time(), time.thread_time()
for _ in range(3):
    for run in runs:
        r = run(); r.summary(); r.table()
print(time.process_time() - t0, time.thread_time() - c0)
"""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=600)
    assert out.returncode == 0, out.stderr
    process, main = map(float, out.stdout.split())
    assert process - main < 0.25 * main, f"other threads took {process - main:.3f} s beside {main:.3f} s"
