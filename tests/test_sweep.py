"""Issue 8: sweeps and sensitivity on Dask."""
import os
import signal
import threading
import time
import warnings
from pathlib import Path

import pytest

from hipwear.cli import main
from hipwear.studies.sweep import SweepError, load_sweep, read_results, run_sweep

GRID = """
[base]
activity = "iso14242-1"
cycles = 1e6
steps_per_cycle = {steps}
[base.parameters]
mesh_resolution = 0.0698
contact_model = "elastic_foundation"
[design]
method = "grid"
[vary.cup_inclination]
range = [0.4, 0.9, {n}]
[vary.load_scale]
values = [0.8, 1.0, 1.2, 1.4]
[vary.radial_clearance]
values = [0.00006, 0.0001]
"""


def write(tmp_path, text, name="sweep.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def rows_by_id(rows):
    return {r["case_id"]: r for r in rows}


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import Client, LocalCluster
    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(c)
    yield c, client
    client.close()
    c.close()


def test_local_cluster_gives_exactly_the_serial_results(tmp_path, cluster):
    cfg = write(tmp_path, GRID.format(steps=50, n=3))
    serial = run_sweep(cfg, tmp_path / "serial", scheduler="serial", quiet=True)
    dask = run_sweep(cfg, tmp_path / "dask", client=cluster[1], quiet=True)
    assert len(serial["results"]) == len(dask["results"]) == 24
    a, b = rows_by_id(serial["results"]), rows_by_id(dask["results"])
    assert a.keys() == b.keys()
    for k in a:
        assert a[k] == b[k]  # the same strings: bit-identical numbers


@pytest.mark.slow
def test_a_killed_worker_still_yields_every_row_once(tmp_path, cluster):
    c, client = cluster
    cfg = write(tmp_path, GRID.format(steps=400, n=5))
    out = tmp_path / "killed"
    box = {}
    t = threading.Thread(target=lambda: box.update(run_sweep(cfg, out, client=client, quiet=True)))
    before = set(client.scheduler_info()["workers"])
    t.start()
    deadline = time.time() + 120
    while time.time() < deadline and len(read_results(out / "results.csv")) < 4:
        time.sleep(0.02)
    victim = sorted(before)[0]
    pid = client.run(os.getpid, workers=[victim])[victim]
    os.kill(pid, signal.SIGKILL)  # the worker process dies mid-run; its nanny starts a new one
    t.join(timeout=600)
    assert not t.is_alive()
    rows = read_results(out / "results.csv")
    ids = [r["case_id"] for r in rows]
    assert len(ids) == 40 and len(set(ids)) == 40
    assert sorted(int(r["case_index"]) for r in rows) == list(range(40))
    # the worker did die (the nanny replaced it)
    assert victim not in set(client.scheduler_info()["workers"])
    # and the rows equal a serial run
    ref = rows_by_id(run_sweep(cfg, tmp_path / "ref", scheduler="serial", quiet=True)["results"])
    assert rows_by_id(rows) == ref


def test_resume_computes_only_missing_cases(tmp_path):
    cfg = write(tmp_path, GRID.format(steps=50, n=2))
    full = run_sweep(cfg, tmp_path / "a", scheduler="serial", quiet=True)
    path = tmp_path / "a" / "results.csv"
    lines = path.read_text().splitlines()
    path.write_text("\n".join(lines[:6]) + "\n")  # header + 5 rows survive, as after a crash
    again = run_sweep(cfg, tmp_path / "a", scheduler="serial", quiet=True)
    assert again["skipped"] == 5 and again["computed"] == 16 - 5
    assert rows_by_id(again["results"]) == rows_by_id(full["results"])
    third = run_sweep(cfg, tmp_path / "a", scheduler="serial", quiet=True)
    assert third["computed"] == 0 and len(third["results"]) == 16


def test_sobol_indices_find_the_parameter_that_matters(tmp_path):
    cfg = write(tmp_path, """
[base]
activity = "iso14242-1"
steps_per_cycle = 40
[base.parameters]
mesh_resolution = 0.0873
contact_model = "elastic_foundation"
[design]
method = "sobol"
samples = 32
outputs = ["wear_volume_m3_archard_constant", "wear_volume_m3_liu_cross_shear"]
[vary.load_scale]
bounds = [0.8, 1.2]
[vary.cross_shear_min]
bounds = [0.02, 0.2]
""")
    res = run_sweep(cfg, tmp_path / "s", scheduler="serial", quiet=True)
    tab = {(r["output"], r["parameter"]): r for r in res["sensitivity"]}
    # Archard constant ignores cross-shear: all of its variance comes from the load
    assert tab[("wear_volume_m3_archard_constant", "cross_shear_min")]["ST"] < 1e-6
    assert tab[("wear_volume_m3_archard_constant", "load_scale")]["ST"] > 0.9
    # the Liu law's factor depends on the clamped CS: cross_shear_min matters there
    assert tab[("wear_volume_m3_liu_cross_shear", "cross_shear_min")]["ST"] > 0.05
    assert (tmp_path / "s" / "sensitivity.png").stat().st_size > 5000
    assert (tmp_path / "s" / "sensitivity.csv").exists()


def test_morris_and_table_designs(tmp_path):
    cfg = write(tmp_path, """
[base]
steps_per_cycle = 30
[base.parameters]
mesh_resolution = 0.0873
[design]
method = "morris"
samples = 4
[vary.load_scale]
bounds = [0.8, 1.2]
[vary.cup_inclination]
bounds = [0.5, 0.8]
""")
    res = run_sweep(cfg, tmp_path / "m", scheduler="serial", quiet=True)
    # 4 trajectories of 3 points; Morris trajectories share points: each distinct case is one row
    assert len(res["results"]) + res["repeated"] == 4 * 3 and res["repeated"] > 0
    assert len({r["case_id"] for r in res["results"]}) == len(res["results"])
    assert {r["parameter"] for r in res["sensitivity"]} == {"load_scale", "cup_inclination"}
    (tmp_path / "cases.csv").write_text("activity,load_scale\niso14242-1,1.0\nprosim,1.1\n")
    cfg2 = write(tmp_path, """
[base]
steps_per_cycle = 30
[base.parameters]
mesh_resolution = 0.0873
[design]
method = "table"
table = "cases.csv"
""", "t.toml")
    res = run_sweep(cfg2, tmp_path / "t", scheduler="serial", quiet=True)
    assert [r["vary_activity"] for r in res["results"]] == ["iso14242-1", "prosim"]


@pytest.mark.parametrize("text,match", [
    ("[vary.nope]\nvalues=[1]\n", "'nope' is not a parameter name"),
    ("[design]\nmethod='random'\n[vary.load_scale]\nvalues=[1]\n", "method = 'random' is invalid"),
    ("[vary.load_scale]\nbounds=[1, 2]\n", "key 'bounds' is invalid: valid keys are values, range"),
    ("[vary.load_scale]\n", "needs 'values' or 'range"),
    ("[design]\nmethod='sobol'\n[vary.activity]\nbounds=[0, 1]\n", "categorical"),
    ("[design]\nmethod='table'\n", "needs table"),
    ("[base.parameters]\nhead_radius=-1\n[vary.load_scale]\nvalues=[1]\n", "head_radius = -1"),
    ("[vary.cup_inclination]\nrange=[0.1, 0.2]\n", "range = \\[0.1, 0.2\\] is invalid"),
    ("[vary.radial_clearance]\nvalues=[0.0001]\n", "case 0 .*contact_model = 'fitted'"),
    ("[vary.load_scale\n", "valid TOML"),
    ("[design]\noutputs=['volume']\n[vary.load_scale]\nvalues=[1]\n", "output 'volume' is invalid"),
])
def test_malformed_sweep_files_get_clear_messages(tmp_path, text, match, capsys):
    cfg = write(tmp_path, text)
    with pytest.raises(SweepError, match=match):
        run_sweep(cfg, tmp_path / "x", scheduler="serial", quiet=True)
    assert main(["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "y")]) == 2
    assert "hipwear: error:" in capsys.readouterr().err


def test_shipped_example_sweep_is_valid():
    from pathlib import Path
    s = load_sweep(Path(__file__).resolve().parent.parent / "examples" / "sweep_sobol.toml")
    assert s.method == "sobol" and set(s.vary) == {"cup_inclination", "load_scale", "radial_clearance"}


def test_a_design_too_small_to_rank_says_so_and_warnings_are_one_line_a_kind(tmp_path, capsys):
    """The shipped example (16 Sobol samples): the note names the indices whose interval holds zero; the
    cases' rim warnings, one per case with its own numbers, are one line with their count (#35)."""
    from hipwear.studies.sweep import format_sensitivity
    rows = [{"output": "v", "parameter": "a", "S1": 0.1, "S1_conf": 0.3, "ST": 0.5, "ST_conf": 0.1}]
    assert "note: 1 of the 2 indices have a 95 % confidence half-width larger" in format_sensitivity(rows)
    assert "note" not in format_sensitivity([dict(rows[0], S1_conf=0.05)])
    example = Path(__file__).resolve().parents[1] / "examples" / "sweep_sobol.toml"
    small = tmp_path / "sweep.toml"                      # the shipped example at 8 base samples: 40 cases
    small.write_text(example.read_text().replace("samples = 16", "samples = 8"))
    assert "samples = 8" in small.read_text()
    assert main(["sweep", "--config", str(small), "--scheduler", "serial", "--output", str(tmp_path / "s")]) == 0
    err = capsys.readouterr().err
    rim = [line for line in err.splitlines() if "contact patch cut at the rim" in line]
    assert len(rim) == 1 and " of the 40 cases (the first one's numbers; -v says each)" in rim[0]


def test_a_small_sweep_runs_in_this_process_unless_workers_are_asked_for(tmp_path, capsys, monkeypatch):
    """With neither --scheduler nor --workers, a LocalCluster starts only where the cases' estimated
    cost exceeds what its start-up costs; the choice is said in one line; the rows are the serial ones."""
    import hipwear.studies.sweep as sw
    cfg = write(tmp_path, GRID.format(steps=20, n=2))
    tasks = [{"case": c, "base": load_sweep(cfg).base, "base_parameters": load_sweep(cfg).base_parameters}
             for c in sw.design_cases(load_sweep(cfg))]
    one = sw.estimated_seconds(tasks[:1])
    # the estimate is the node-steps at NODE_STEP_S: 16 cases cost 16 times one, 4 deg mesh x 20 steps
    from hipwear.model.mesh import mesh_size
    assert one == pytest.approx(mesh_size(0.0698, hw_coverage()) * 20 * sw.NODE_STEP_S, rel=1e-12)
    assert sw.estimated_seconds(tasks) == pytest.approx(len(tasks) * one, rel=1e-12)
    started = []
    monkeypatch.setattr(sw, "require", lambda *a, **k: started.append(a) or pytest.fail("a cluster was started"))
    res = run_sweep(cfg, tmp_path / "auto")
    assert "running the cases in this process" in capsys.readouterr().err and not started
    ref = run_sweep(cfg, tmp_path / "serial", scheduler="serial", quiet=True)
    strip = [{k: v for k, v in r.items()} for r in res["results"]]
    assert strip == ref["results"]
    monkeypatch.setattr(sw, "CLUSTER_WORTH_S", 0.0)   # the same sweep judged worth a cluster asks for one
    with pytest.raises(pytest.fail.Exception, match="a cluster was started"):
        run_sweep(cfg, tmp_path / "worth", quiet=True)


def hw_coverage():
    import hipwear as hw
    return hw.Parameters().cup_coverage


def test_hipwears_own_cluster_workers_run_without_the_profiler_and_malloc_trim(tmp_path, monkeypatch):
    """hipwear's LocalCluster (no dashboard to show a profile) starts its workers without Dask's statistical
    profiler (a stack sample every 10 ms, taking the GIL from the case) and without MALLOC_TRIM_THRESHOLD_,
    leaving none in this process; a sweep on it gives the serial rows, and its cases' clock counts no more
    than the whole run."""
    import dask.distributed as distributed

    import hipwear.studies.sweep as sw
    monkeypatch.delenv("MALLOC_TRIM_THRESHOLD_", raising=False)   # left by the module's plain Dask cluster
    with warnings.catch_warnings(record=True) as said:   # the module's cluster may hold Dask's port 8787
        warnings.simplefilter("always")
        cluster = sw._local_cluster(distributed, 1)
    assert not [w for w in said if "already in use" in str(w.message)]
    assert "MALLOC_TRIM_THRESHOLD_" not in os.environ
    try:
        with distributed.Client(cluster) as client:
            seen = client.run(lambda: (os.environ.get("MALLOC_TRIM_THRESHOLD_"),
                                       __import__("dask").config.get("distributed.worker.profile.enabled")))
            assert list(seen.values()) == [(None, False)]
            cfg = write(tmp_path, GRID.format(steps=20, n=2))
            res = run_sweep(cfg, tmp_path / "own", client=client, quiet=True)
    finally:
        cluster.close()
    ref = run_sweep(cfg, tmp_path / "serial", scheduler="serial", quiet=True)
    assert res["results"] == ref["results"]
    for r in (res, ref):
        assert 0.0 < r["cases_seconds"] <= r["seconds"]
