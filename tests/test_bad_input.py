"""Issue 13: bad input never costs a traceback, a hang or a silent wrong number.

Each case is a mistake a careless or unlucky user makes. The contract: on the command line exit
status 2 and one line on stderr that names the parameter or file, its value and what is valid; in
the API a HipwearError (a ValueError) with the same; nothing written half. The number of cases is
counted at the end of the module (README: "bad-input suite").
"""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import hipwear as hw
from hipwear.cli import main
from hipwear.io.data import activity_path
from hipwear.studies.sweep import run_sweep

ISO_CSV = activity_path("iso14242-1").read_text(encoding="utf-8")


def cli_error(capsys, argv, *fragments):
    """Run the CLI in-process; it must exit 2 with one error line holding every fragment."""
    try:
        rc = main(argv)
    except SystemExit as exc:          # argparse's own refusals
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2, (rc, err)
    assert "Traceback" not in err, err
    lines = [ln for ln in err.strip().splitlines() if "error" in ln]
    assert len(lines) == 1, err
    for f in fragments:
        assert f in lines[0], (f, lines[0])
    return lines[0]


@pytest.fixture
def files(tmp_path):
    """Bad files of every kind, made once per test."""
    (tmp_path / "folder").mkdir()
    (tmp_path / "a_file").write_text("x")
    (tmp_path / "binary.toml").write_bytes(bytes(range(256)) * 4)
    (tmp_path / "binary.csv").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(range(256)))
    return tmp_path


# --------------------------------------------------------------------------- input paths
@pytest.mark.parametrize("option", ["--activity", "--config"])
@pytest.mark.parametrize("target,fragment", [
    ("folder", "not a folder"), ("/dev/zero", "not a device"), ("/dev/null", "not a device"),
    ("missing.csv", "no such file"), ("binary.csv", "UTF-8"),
])
def test_run_input_paths(files, capsys, option, target, fragment):
    path = target if target.startswith("/") else str(files / target)
    if option == "--config":
        path = path.replace(".csv", ".toml")
    cli_error(capsys, ["run", option, path], path, fragment if not (option == "--config" and target == "missing.csv")
              else "no such file")


@pytest.mark.parametrize("command", [["compare-laws"], ["sensitivity", "kinematics"], ["compare-cs"], ["cosimulate"]])
def test_study_and_cosimulate_input_paths(files, capsys, command):
    cli_error(capsys, [*command, "--activity", str(files / "folder")], "not a folder")
    cli_error(capsys, [*command, "--config", "/dev/zero"], "not a device")


# --------------------------------------------------------------------------- output paths, checked before the work
RUN_FILE_OUTPUTS = ["--json", "--maps", "--trace", "--vtk", "--history"]


@pytest.mark.parametrize("option", RUN_FILE_OUTPUTS)
@pytest.mark.parametrize("target,fragment", [
    ("folder", "not a folder"), ("a_file/x.out", "is a file"), ("/dev/full", "not a device"),
    ("/proc/version", "/proc"),
])
def test_run_file_outputs_refused_before_the_simulation(files, capsys, option, target, fragment):
    path = target if target.startswith("/") else str(files / target)
    line = cli_error(capsys, ["run", "--activity", "iso14242-1", option, path], option, fragment)
    assert "h_max" not in capsys.readouterr().out   # refused before any work
    assert line.startswith("hipwear: error:")


@pytest.mark.parametrize("argv,fragment", [
    (["run", "--figures", "{a_file}"], "is a file"),
    (["run", "--figures", "{a_file}/sub"], "is a file"),
    (["build-fmu", "--output", "{folder}"], "not a folder"),
    (["build-fmu", "--output", "{a_file}/HipWear.fmu"], "is a file"),
    (["sweep", "--config", "{a_file}", "--output", "{a_file}"], "it is a file"),
    (["cosimulate", "--output", "{a_file}"], "it is a file"),
    (["cosimulate", "--fmu", "{folder}"], "not a folder"),
    (["calibrate-contact", "--output", "{folder}"], "not a folder"),
    (["compare-laws", "--output", "{a_file}"], "it is a file"),
    (["export", "--maps", "{maps}", "--vtk", "{folder}"], "not a folder"),
    (["export", "--maps", "{maps}", "--figures", "{a_file}"], "it is a file"),
])
def test_other_outputs_refused_before_the_work(files, capsys, argv, fragment, maps_csv):
    fill = {"a_file": str(files / "a_file"), "folder": str(files / "folder"), "maps": str(maps_csv)}
    cli_error(capsys, [a.format(**fill) for a in argv], fragment)


@pytest.fixture(scope="module")
def maps_csv(tmp_path_factory):
    p = tmp_path_factory.mktemp("maps") / "maps.csv"
    assert main(["run", "--activity", "iso14242-1", "--maps", str(p)]) == 0
    return p


def test_import_opensim_output_refused_before_reading(files, capsys):
    from conftest import OPENSIM_DATA
    cli_error(capsys, ["import-opensim", "--reaction", str(OPENSIM_DATA / "subject01_walk1_JointReaction_pelvis.sto"),
                       "--coordinates", str(OPENSIM_DATA / "subject01_walk1_Kinematics.sto"), "--side", "right",
                       "--output", str(files / "folder")], "--output", "not a folder")


# --------------------------------------------------------------------------- numeric options
@pytest.mark.parametrize("argv,fragment", [
    (["run", "--steps-per-cycle", "0"], "--steps-per-cycle"), (["run", "--steps-per-cycle", "-3"], "--steps-per-cycle"),
    (["run", "--steps-per-cycle", "2.5"], "'2.5' is invalid"), (["run", "--steps-per-cycle", "x"], "'x' is invalid"),
    (["run", "--cycles", "0"], "--cycles"), (["run", "--cycles", "-1"], "--cycles"),
    (["run", "--cycles", "nan"], "finite"), (["run", "--cycles", "inf"], "finite"), (["run", "--cycles", "many"],
                                                                                     "'many'"),
    (["run", "--update-every", "0"], "--update-every"), (["run", "--update-every", "-5"], "--update-every"),
    (["cosimulate", "--cycles", "0"], "--cycles"), (["cosimulate", "--cycles", "-2"], "--cycles"),
    (["cosimulate", "--cycles", "1.5"], "'1.5'"),
    (["sweep", "--config", "x.toml", "--workers", "0"], "--workers"),
    (["sweep", "--config", "x.toml", "--workers", "-1"], "--workers"),
    (["calibrate-contact", "--load-step", "0"], "--load-step"), (["calibrate-contact", "--load-max", "-1"],
                                                                 "--load-max"),
    (["calibrate-contact", "--n-theta", "0"], "--n-theta"), (["export", "--maps", "m.csv", "--cycles", "0"],
                                                             "--cycles"),
    (["import-opensim", "--reaction", "r", "--coordinates", "c", "--side", "right", "--output", "o", "--samples", "0"],
     "--samples"),
])
def test_numeric_options(capsys, argv, fragment):
    cli_error(capsys, argv, fragment, "valid is")


@pytest.mark.parametrize("argv,fragment", [
    (["run", "--activity", "prosim", "--steps-per-cycle", "100000000"], "steps_per_cycle = 100000000"),  # was a hang
    (["run", "--activity", "prosim", "--steps-per-cycle", "1"], "steps_per_cycle = 1"),
    (["compare-activities", "prosim@abc", "--no-maps"], "case = 'prosim@abc'"),  # was a traceback
])
def test_found_by_fuzzing(capsys, tmp_path, argv, fragment):
    cli_error(capsys, argv + (["--output", str(tmp_path)] if argv[0] != "run" else []), fragment, "valid is")


@pytest.mark.parametrize("argv,fragment", [
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "5000"], "body_weight = 5000.0"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "50"], "body_weight = 50.0"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "-3"], "'-3' is invalid"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "abc"], "'abc' is invalid"),
    (["make-activity", "nope", "--body-weight", "700"], "invalid choice: 'nope'"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "700", "--peak-ratio", "3"], "peak_ratio = 3.0"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "700", "--peak-ratio", "nan"], "peak_ratio = nan"),
    (["make-activity", "invivo-walk-surrogate", "--body-weight", "700", "--peak-ratio", "x"], "'x'"),
])
def test_make_activity_refuses_bad_values(capsys, tmp_path, argv, fragment):
    out = tmp_path / "w.csv"
    cli_error(capsys, argv + ["--output", str(out)], fragment, "valid" if "choice" not in fragment else "choose from")
    assert not out.exists()


# --------------------------------------------------------------------------- run TOML
@pytest.mark.parametrize("text,fragment", [
    ("cycels = 5\n", "cycels"), ("cycles = 'many'\n", "cycles = 'many'"), ("cycles = true\n", "cycles = True"),
    ("cycles = -1\n", "cycles = -1"), ("cycles = 0\n", "cycles = 0"), ("cycles = inf\n", "cycles = inf"),
    ("cycles = nan\n", "cycles = nan"), ("steps_per_cycle = 2.5\n", "steps_per_cycle = 2.5"),
    ("steps_per_cycle = true\n", "steps_per_cycle = True"), ("steps_per_cycle = 'x'\n", "steps_per_cycle"),
    ("update_every = 'x'\n", "update_every = 'x'"), ("activity = 5\n", "activity = 5"),
    ("parameters = 5\n", "parameters = 5"), ("calibration = 3\n", "calibration = 3"),
    ("[calibration]\nload_maxx = 3\n", "calibration.load_maxx"), ("[parameters]\nhead_radus = 0.014\n", "head_radus"),
    ("[parameters]\nhead_radius = 'big'\n", "head_radius"), ("[parameters]\nhead_radius = 1.0\n", "head_radius = 1.0"),
    ("[parameters]\nside = 'middle'\n", "side = 'middle'"), ("[parameters]\ncup_inclination = 2.0\n",
                                                             "cup_inclination"),
    ("[parameters\n", "valid TOML"), ("[parameters]\ncontact_model = 'nope'\n", "contact_model = 'nope'"),
    ("[parameters]\ncreep = 'yes'\n", "creep"),
])
def test_run_toml(tmp_path, capsys, text, fragment):
    cfg = tmp_path / "run.toml"
    cfg.write_text(text)
    cli_error(capsys, ["run", "--activity", "iso14242-1", "--config", str(cfg)], fragment)


def test_binary_toml_is_refused(files, capsys):
    cli_error(capsys, ["run", "--config", str(files / "binary.toml")], "binary.toml", "UTF-8")


# --------------------------------------------------------------------------- activity CSV contents
def _act(tmp_path, text, name="act.csv"):
    p = tmp_path / name
    p.write_text(text, encoding="utf-8")
    return str(p)


HEADER = "time [s],load_x [N],load_y [N],load_z [N],omega_x [rad/s],omega_y [rad/s],omega_z [rad/s]\n"


@pytest.mark.parametrize("text,fragment", [
    ("# name: x\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,1000,0,1,0\n", "no '# source"),
    ("# source: t\n" + HEADER.replace("load_z [N]", "load_z [kN]") + "0,0,0,1,0,1,0\n0.5,0,0,1,0,1,0\n", "'kN'"),
    ("# source: t\n" + HEADER.replace(",omega_z [rad/s]", "") + "0,0,0,1,0,1\n0.5,0,0,1,0,1\n",
     "missing column 'omega_z"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,nan,0,1,0\n", "load_z is nan"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,1000,0,1\n", "6 values, expected 7"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,heavy,0,1,0\n", "not a number"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0,0,0,1000,0,1,0\n0.5,0,0,1,0,1,0\n", "time is not increasing"),
    ("# source: t\n" + HEADER, "header but no data"),
    ("", "no header row"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0.3,0,0,1000,0,1,0\n0.5,0,0,900,0,1,0\n", "period is unknown"),
    ("# source: t\n# period_s: soon\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,1000,0,1,0\n", "period_s = 'soon'"),
    ("# source: t\n# references: nobody2099\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,1000,0,1,0\n", "nobody2099"),
    ("# source: t\n" + HEADER + "0,0,0,25000,0,1,0\n0.5,0,0,1000,0,1,0\n", "|load| = 25000"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,60,0\n0.5,0,0,1000,0,1,0\n", "|omega| = 60"),
    ("# source: t\n" + HEADER + "0,0,0,1000,0,1,0\n0.5,0,0,1000,0,1,0\n", "cycle_period"),  # period 1 s vs 1 s: valid
])
def test_activity_csv_contents(tmp_path, capsys, text, fragment):
    path = _act(tmp_path, text)
    if fragment == "cycle_period":     # the control case: a valid two-sample file runs
        assert main(["run", "--activity", path, "--cycles", "1"]) == 0
        return
    cli_error(capsys, ["run", "--activity", path], fragment)


def test_activity_with_a_byte_order_mark_reads_like_without(tmp_path):
    plain = hw.load_activity(_act(tmp_path, ISO_CSV, "plain.csv"))
    p = tmp_path / "bom.csv"
    p.write_bytes(b"\xef\xbb\xbf" + ISO_CSV.encode("utf-8"))
    bom = hw.load_activity(str(p))
    np.testing.assert_array_equal(bom.load, plain.load)
    assert bom.source == plain.source and bom.period == plain.period


# --------------------------------------------------------------------------- sweep files
SWEEP_OK = "[base]\nsteps_per_cycle = 20\n[base.parameters]\nmesh_resolution = 0.1\n"


@pytest.mark.parametrize("text,fragment", [
    ("[base]\ncycles = 'x'\n[vary.load_scale]\nvalues = [1.0]\n", "cycles = 'x'"),
    ("[base]\ncycles = true\n[vary.load_scale]\nvalues = [1.0]\n", "cycles = True"),
    ("[base]\ncycels = 5\n[vary.load_scale]\nvalues = [1.0]\n", "[base] key 'cycels'"),
    ("[base]\nsteps_per_cycle = 2.5\n[vary.load_scale]\nvalues = [1.0]\n", "steps_per_cycle = 2.5"),
    ("[base]\nsteps_per_cycle = 1e9\n[vary.load_scale]\nvalues = [1.0]\n", "steps_per_cycle = 1000000000"),
    ("[base]\nactivity = 3\n[vary.load_scale]\nvalues = [1.0]\n", "activity = 3"),
    ("[base]\nparameters = 5\n[vary.load_scale]\nvalues = [1.0]\n", "parameters = 5"),
    ("base = 5\n[vary.load_scale]\nvalues = [1.0]\n", "base = 5"),
    ("[design]\nsampels = 5\n[vary.load_scale]\nvalues = [1.0]\n", "[design] key 'sampels'"),
    ("[design]\nmethod = 'sobol'\nsamples = 'x'\n[vary.load_scale]\nbounds = [0.8, 1.2]\n", "samples = 'x'"),
    ("[design]\nmethod = 'sobol'\nsamples = 0\n[vary.load_scale]\nbounds = [0.8, 1.2]\n", "samples = 0"),
    ("[design]\nmethod = 'sobol'\nsamples = 2.5\n[vary.load_scale]\nbounds = [0.8, 1.2]\n", "samples = 2.5"),
    ("[design]\nmethod = 'sobol'\nseed = 'x'\n[vary.load_scale]\nbounds = [0.8, 1.2]\n", "seed = 'x'"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\nbounds = [0.9, 0.4]\n", "bounds = [0.9, 0.4]"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\nbounds = [0.4]\n", "bounds = [0.4]"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\nbounds = ['a', 'b']\n", "bounds = ['a', 'b']"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\ndistribution = 'cauchy'\nparameters = [1, 0.1]\n", "'cauchy'"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\ndistribution = 'norm'\nparameters = [1.0]\n",
     "parameters = [1.0]"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\ndistribution = 'norm'\nparameters = [1.0, -0.1]\n", "deviation"),
    ("[design]\nmethod = 'sobol'\n[vary.load_scale]\nbounds = [0.8, 1.2]\nsamples = 3\n", "key 'samples'"),
    ("[design]\nmethod = 'morris'\n[vary.load_scale]\nvalues = [1.0]\n", "key 'values'"),
    ("[design]\nmethod = 'sobol'\n[vary.contact_model]\nbounds = [0, 1]\n", "categorical"),
    ("[vary.load_scale]\nvalues = 0.5\n", "values = 0.5"),
    ("[vary.load_scale]\nvalues = []\n", "values = []"),
    ("[vary.load_scale]\nvalues = [0.5, 0.5]\n", "lists 0.5 twice"),
    ("[vary.load_scale]\nvalues = ['a']\n", "values = ['a']"),
    ("[vary.side]\nvalues = [1]\n", "values = [1]"),
    ("[vary.load_scale]\nrange = [0.5, 1.5, 'three']\n", "range = [0.5, 1.5, 'three']"),
    ("[vary.load_scale]\nrange = [0.5, 1.5, 2.5]\n", "range = [0.5, 1.5, 2.5]"),
    ("[vary.load_scale]\nrange = [0.5, 1.5, 0]\n", "range = [0.5, 1.5, 0]"),
    ("[vary.load_scale]\nrange = [1.0, 1.0, 3]\n", "range = [1.0, 1.0, 3]"),
    ("[vary.load_scale]\nrnage = [0.5, 1.5, 3]\n", "key 'rnage'"),
    ("[vary.load_scale]\nvalues = [0.0]\n", "load_scale = 0.0"),
    ("[vary.load_scale]\nvalues = [9.0]\n", "above 20000 N"),
    ("[vary.contact_model]\nvalues = ['hertz']\n", "case 0"),
    ("[vary.cup_inclination]\nvalues = [3.0]\n", "cup_inclination = 3.0"),
    ("[vary.activity]\nvalues = ['nowhere']\n", "activity = 'nowhere'"),
    ("[design]\noutputs = 'wear'\n[vary.load_scale]\nvalues = [1.0]\n", "outputs = 'wear'"),
    ("[design]\ntable = 5\n[vary.load_scale]\nvalues = [1.0]\n", "table = 5"),
    ("[design]\nmethod = 'table'\ntable = 'none.csv'\n", "no such file"),
    ("name = 'x'\ncolour = 'red'\n[base]\nsteps_per_cycle = 20\n[vary.load_scale]\nvalues = [1.0]\n",
     "top-level key 'colour'"),
])
def test_sweep_files(tmp_path, capsys, text, fragment):
    cfg = tmp_path / "s.toml"
    cfg.write_text(text if "steps_per_cycle" in text or "[base]" in text else SWEEP_OK + text)
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              fragment)
    assert not (tmp_path / "o" / "results.csv").exists()


@pytest.mark.parametrize("table,fragment", [
    ("load_scale\nheavy\n", "'heavy' is invalid: valid is a number"),
    ("load_scale,cup_inclination\n1.0\n", "missing value"),
    ("load_scale\n1.0,2.0\n", "more values than the header"),
    ("load_scael\n1.0\n", "column 'load_scael'"),
    ("creep\nmaybe\n", "valid is true or false"),
    ("load_scale\nnan\n", "finite"),
    ("load_scale\n", "no cases"),
])
def test_sweep_case_tables(tmp_path, capsys, table, fragment):
    (tmp_path / "cases.csv").write_text(table)
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP_OK + "[design]\nmethod = 'table'\ntable = 'cases.csv'\n")
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              fragment)


GRID = SWEEP_OK + "[vary.load_scale]\nvalues = [0.9, 1.1]\n"


def test_sweep_resume_refuses_another_base_and_other_varied_names(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(GRID)
    run_sweep(cfg, tmp_path / "o", scheduler="serial", quiet=True)
    cfg.write_text(GRID.replace("[base]\n", "[base]\ncycles = 2e6\n"))
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              "another sweep", "base.cycles was '(absent)', now 2000000.0")
    cfg.write_text(GRID.replace("values = [0.9, 1.1]", "values = [0.9, 1.1]\n[vary.cup_inclination]\n"
                                                       "values = [0.6]"))
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              "another sweep")
    cfg.write_text(GRID.replace("iso14242-1", "prosim").replace("[base]\n", "[base]\nactivity = 'prosim'\n"))
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              "base.activity")


def test_sweep_results_without_a_record_or_with_another_header_are_refused(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(GRID)
    (tmp_path / "o").mkdir()
    (tmp_path / "o" / "results.csv").write_text("case_index,case_id\n0,abc\n")
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "o")],
              "without the sweep.json")
    run_sweep(cfg, tmp_path / "p", scheduler="serial", quiet=True)
    res = tmp_path / "p" / "results.csv"
    lines = res.read_text().splitlines()
    res.write_text("\n".join([lines[0].replace("vary_load_scale", "vary_other")] + lines[1:]) + "\n")
    cli_error(capsys, ["sweep", "--config", str(cfg), "--scheduler", "serial", "--output", str(tmp_path / "p")],
              "are not those of this sweep")


def test_a_torn_last_row_is_dropped_and_its_case_rerun(tmp_path, capsys):
    cfg = tmp_path / "s.toml"
    cfg.write_text(GRID)
    full = run_sweep(cfg, tmp_path / "o", scheduler="serial", quiet=True)
    res = tmp_path / "o" / "results.csv"
    text = res.read_text()
    res.write_text(text[: len(text) - 25])          # the last row cut mid-line, no line end
    again = run_sweep(cfg, tmp_path / "o", scheduler="serial", quiet=True)
    assert again["computed"] == 1 and again["skipped"] == 1
    assert "cut mid-line" in capsys.readouterr().err
    assert again["results"] == full["results"]
    assert res.read_text() == text or sorted(res.read_text().splitlines()) == sorted(text.splitlines())


def test_sweep_rows_hold_plain_numbers(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(SWEEP_OK + "[vary.load_scale]\nrange = [0.9, 1.1, 3]\n")
    run_sweep(cfg, tmp_path / "o", scheduler="serial", quiet=True)
    text = (tmp_path / "o" / "results.csv").read_text()
    assert "np.float64" not in text and "0.9" in text
    assert json.loads((tmp_path / "o" / "sweep.json").read_text())["vary"]["load_scale"]["range"] == [0.9, 1.1, 3]


@pytest.mark.slow
def test_api_workers_and_unreachable_scheduler(tmp_path):
    cfg = tmp_path / "s.toml"
    cfg.write_text(GRID)
    with pytest.raises(hw.SweepError, match="workers = 0 is invalid"):
        run_sweep(cfg, tmp_path / "o", workers=0)
    with pytest.raises(hw.SweepError, match="no Dask scheduler answered there within 10 s"):
        run_sweep(cfg, tmp_path / "o", scheduler="tcp://127.0.0.1:9")


# --------------------------------------------------------------------------- maps and export
def test_export_refuses_what_is_not_a_maps_file(files, capsys, maps_csv, tmp_path):
    cli_error(capsys, ["export", "--maps", str(activity_path("iso14242-1")), "--vtk", str(tmp_path / "c.vtk")],
              "not a hipwear maps CSV", "x_m")
    cli_error(capsys, ["export", "--maps", str(files / "folder"), "--vtk", str(tmp_path / "c.vtk")], "not a folder")
    lines = maps_csv.read_text().splitlines()
    cut = tmp_path / "cut.csv"
    cut.write_text("\n".join(lines[: len(lines) - 100]) + "\n")      # a file cut short at a line end
    cli_error(capsys, ["export", "--maps", str(cut), "--vtk", str(tmp_path / "c.vtk")], "nodes:")
    assert not (tmp_path / "c.vtk").exists()


def test_export_uses_the_maps_own_mesh_and_refuses_another(tmp_path, capsys, maps_csv):
    cfg = tmp_path / "c.toml"
    cfg.write_text("[parameters]\nmesh_resolution = 0.05\n")
    cli_error(capsys, ["export", "--maps", str(maps_csv), "--config", str(cfg), "--figures", str(tmp_path / "f")],
              "not those of the mesh")
    assert main(["export", "--maps", str(maps_csv), "--figures", str(tmp_path / "g")]) == 0
    assert (tmp_path / "g" / "wear_own.png").stat().st_size > 5000


@pytest.mark.parametrize("content,fragment", [
    (b"not a zip", "an FMU (a zip archive"), (None, "modelDescription"), ("gait", "HipWear.fmu"),
])
def test_cosimulate_no_build_checks_the_fmu(tmp_path, capsys, content, fragment):
    import zipfile
    fmu = tmp_path / "x.fmu"
    if content is None:
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("readme.txt", "x")
    elif content == "gait":
        with zipfile.ZipFile(fmu, "w") as z:
            z.writestr("modelDescription.xml", '<fmiModelDescription modelName="GaitDriver"><CoSimulation/>'
                                               '</fmiModelDescription>')
    else:
        fmu.write_bytes(content)
    cli_error(capsys, ["cosimulate", "--no-build", "--fmu", str(fmu), "--output", str(tmp_path / "o")], "--fmu",
              fragment)


# --------------------------------------------------------------------------- the Python API
@pytest.mark.parametrize("dt,load,omega,fragment", [
    (True, [0, 0, 1000], [0, 1, 0], "step_size = True"), (0.0, [0, 0, 1000], [0, 1, 0], "step_size = 0.0"),
    (-0.01, [0, 0, 1000], [0, 1, 0], "step_size"), (math.nan, [0, 0, 1000], [0, 1, 0], "step_size"),
    ("0.01", [0, 0, 1000], [0, 1, 0], "step_size"), (0.01, [0, 0, math.nan], [0, 1, 0], "load_z = nan"),
    (0.01, [0, 0, math.inf], [0, 1, 0], "load_z = inf"), (0.01, [0, 1000], [0, 1, 0], "three components"),
    (0.01, "abc", [0, 1, 0], "three numbers"), (0.01, [0, 0, 3e4], [0, 1, 0], "|load| = 30000"),
    (0.01, [0, 0, 1e300], [0, 1, 0], "|load|"), (0.01, [1e308, 1e308, 0], [0, 1, 0], "|load| = 1.41421e+308"),
    (0.01, [0, 0, 1000], [0, 100, 0], "|omega| = 100"), (0.01, [0, 0, 1000], [None, 1, 0], "three numbers"),
])
def test_accumulator_step_refuses_and_changes_nothing(dt, load, omega, fragment):
    from dataclasses import fields
    acc = hw.WearAccumulator()
    acc.step(0.01, [0, 0, 1000.0], [0, 1.0, 0])
    before = acc.get_state()
    with pytest.raises(hw.ParameterError) as exc:
        acc.step(dt, load, omega)
    assert fragment in str(exc.value)
    after = acc.get_state()
    for part in ("cycle", "run"):          # nothing changed, field by field
        for f in fields(before[part]):
            if f.name != "current":
                np.testing.assert_equal(getattr(after[part], f.name), getattr(before[part], f.name), err_msg=f.name)
    for f in fields(before["run"].current):
        np.testing.assert_equal(getattr(after["run"].current, f.name), getattr(before["run"].current, f.name))


@pytest.mark.parametrize("kwargs,fragment", [
    ({"cycles": 0}, "cycles = 0"), ({"cycles": -1.0}, "cycles"), ({"cycles": 1e30}, "1e+10"),
    ({"cycles": True}, "cycles = True"), ({"cycles": math.nan}, "cycles = nan"), ({"cycles_simulated": 0},
                                                                                  "cycles_simulated"),
    ({"cycles_simulated": 1.5}, "cycles_simulated = 1.5"), ({"cycles_per_period": 1e300}, "cycles_per_period"),
    ({"cycles_per_period": 0.0}, "cycles_per_period"), ({"laws": ["nope"]}, "nope"),
    ({"steps_per_cycle": 0}, "steps_per_cycle"),
])
def test_simulate_refuses(iso, kwargs, fragment):
    with pytest.raises(hw.HipwearError) as exc:
        hw.simulate(iso, **kwargs)
    assert fragment in str(exc.value)


def test_simulate_with_a_geometry_update_returns_the_accumulated_wear_or_refuses(iso):
    prm = hw.Parameters(contact_model="worn_elastic_foundation", update_interval=0.5e6, mesh_resolution=math.radians(4))
    with pytest.raises(hw.ParameterError, match="cycles_simulated x cycles_per_period"):
        hw.simulate(iso, prm, cycles=1e6)            # would have scaled the last cycle: refused
    res = hw.simulate(iso, prm, cycles=1e6, cycles_simulated=2, cycles_per_period=0.5e6)
    for law in res.laws:                              # the totals are the accumulated wear, not 1e6 x the last cycle
        assert res.wear_volume(law) == pytest.approx(float(res.accumulated[law] @ res.mesh.area), rel=1e-12)
        assert res.wear_volume(law) == pytest.approx(res.history[-1]["wear_volume_m3"][law], rel=1e-12)
        assert res.wear_volume(law) == pytest.approx(sum(0.5e6 * float(res.cycle.wear_depth[law] @ res.mesh.area)
                                                         for _ in range(1)) + res.history[0]["wear_volume_m3"][law],
                                                     rel=1e-9)


def test_wear_through_the_cup_is_flagged(iso):
    with pytest.warns(hw.HipwearWarning, match="worn through"):
        res = hw.simulate(iso, cycles=1e10)
    s = res.summary()
    assert "worn through" in " ".join(res.warnings)
    assert set(s["worn_through_laws"]) == set(res.laws)       # 0.1 mm/Mc for 1e4 Mc: through an 8 mm cup
    assert all(s["laws"][x]["worn_through"] for x in res.laws)
    few = hw.simulate(iso, cycles=1e6).summary()
    assert few["worn_through_laws"] == [] and not any(few["laws"][x]["worn_through"] for x in hw.BUILTIN_LAWS)


def test_wear_through_in_the_cli(capsys):
    assert main(["run", "--activity", "iso14242-1", "--cycles", "1e10"]) == 0
    err = capsys.readouterr().err
    assert err.count("worn through") == 1 and "Warning" not in err     # said once, plainly


def test_the_fmu_says_worn_through(fmu_path, iso):
    from fmu_driver import Driver
    d = Driver(fmu_path, instance="wt", start_values={"cycles_per_period": 1e10})
    t, loads, omegas = iso.samples()
    for k in range(len(t)):
        d.inputs(loads[k], omegas[k])
        assert d.step(0.01) == 0
    assert d.get("worn_through") is True or d.get("worn_through") == 1
    assert sum("worn through" in m for st, m in d.messages if st == 1) == 1       # one fmi2Warning
    d.close()
    d = Driver(fmu_path, instance="wt2", start_values={"cycles_per_period": 1e11})
    assert d.init_status == 3 and any("cycles_per_period" in m for _, m in d.messages)
    d.close()


@pytest.mark.parametrize("kwargs", [{"head_radius": "big"}, {"head_radius": -1.0}, {"cup_inclination": math.nan},
                                    {"side": 3}, {"creep": "yes"}, {"mesh_resolution": 0.0}])
def test_parameters_refuse(kwargs):
    with pytest.raises(hw.ParameterError) as exc:
        hw.Parameters(**kwargs)
    assert next(iter(kwargs)) in str(exc.value)


def test_a_load_beyond_the_rim_is_named(iso):
    acc = hw.WearAccumulator()
    acc.step(0.01, [0, 0, -2000.0], [0, 1.0, 0])       # pulling the head down and out of the cup
    assert acc.current.edge_loading and any("beyond the rim" in n and "dislocation" in n for n in acc.notices)
    worn = hw.WearAccumulator(hw.Parameters(contact_model="worn_elastic_foundation"))
    with pytest.raises(hw.ContactRangeError, match="beyond the rim"):
        worn.step(0.01, [0, 0, -2000.0], [0, 1.0, 0])


def test_rim_load_never_exceeds_the_applied_load_up_to_the_bound():
    prm = hw.Parameters(cup_inclination=math.radians(45))
    for f in (3e3, 6e3, 12e3, 19.9e3):
        for ang in np.radians([0, 40, 80, 120, 170]):
            acc = hw.WearAccumulator(prm)
            acc.step(0.01, f * np.array([0.0, -math.sin(ang), math.cos(ang)]), [0, 1.0, 0])
            assert 0.0 <= acc.current.rim_load <= f * (1 + 1e-9)


# --------------------------------------------------------------------------- whole processes
@pytest.mark.parametrize("argv", [
    ["run", "--activity", "/dev/zero"], ["run", "--json", "/dev/full"], ["sweep", "--config", "/nonexistent.toml"],
    ["export", "--maps", "/etc/hostname"], ["cosimulate", "--no-build", "--fmu", "/etc/hostname"],
])
def test_no_traceback_from_a_process(argv):
    r = subprocess.run([sys.executable, "-m", "hipwear", *argv], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stderr.count("\n") == 1, r.stderr


def test_outputs_are_written_whole_or_not_at_all(tmp_path, iso):
    from hipwear.io.files import atomic_write
    target = tmp_path / "maps.csv"
    target.write_text("old, complete\n")
    with pytest.raises(RuntimeError):
        with atomic_write(target) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed mid-write")
    assert target.read_text() == "old, complete\n"
    assert [p.name for p in tmp_path.iterdir()] == ["maps.csv"]       # no temporary left behind


@pytest.mark.parametrize("load,omega,fragment", [((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), "no contact"),
                                                 ((0.0, 0.0, 1000.0), (0.0, 0.0, 0.0), "no sliding")])
def test_a_cycle_that_cannot_wear_says_why(load, omega, fragment):
    from conftest import constant_activity
    with pytest.warns(hw.HipwearWarning, match=fragment):
        res = hw.simulate(constant_activity(load, omega), hw.Parameters(mesh_resolution=math.radians(4)))
    assert all(res.wear_volume(x) == 0.0 for x in res.laws)


# ------------------------------------------------------------------ #23: one work bound, checked before any work
def test_a_step_of_1e17_s_is_refused_at_once_with_the_longest_step_allowed():
    import time
    acc = hw.WearAccumulator(hw.Parameters())
    t0 = time.perf_counter()
    with pytest.raises(hw.ParameterError, match=r"step_size = 1e\+17 s is invalid: valid is \(0, \d+\) s on this mesh"):
        acc.step(1e17, [0, 0, 2000], [0, 1, 0])
    assert time.perf_counter() - t0 < 5 and acc.cycles_completed == 0


def test_ten_million_simulated_cycles_are_refused_before_any_work(iso):
    from hipwear.errors import WorkLimitError
    with pytest.raises(WorkLimitError, match=r"would cost 5\.16e\+12 node-steps .*5156 nodes x 100 steps x 10000000"):
        hw.simulate(iso, cycles_simulated=10**7, cycles=1e7)


def test_the_work_limit_is_raised_explicitly_and_checked_itself(iso):
    from hipwear.errors import WorkLimitError
    with pytest.raises(WorkLimitError, match="work_limit = -1 is invalid"):
        hw.simulate(iso, work_limit=-1)
    with pytest.raises(WorkLimitError):
        hw.simulate(iso, cycles_simulated=2, cycles=2, work_limit=1e5)
    assert hw.simulate(iso, cycles_simulated=2, cycles=2, work_limit=1e7).cycles_simulated == 2


@pytest.mark.parametrize("argv, fragment", [
    (["calibrate-contact", "--load-max", "1e9", "--load-step", "1"], "load_max = 1000000000.0 N is invalid"),
    (["calibrate-contact", "--load-max", "3000", "--load-step", "1"], "3001 finite-element solves, above 1000"),
    (["daily-life", "--update-every-years", "1e-6"], "node-steps"),
    (["run", "--activity", "iso14242-1", "--cycles", "1e6", "--steps-per-cycle", "100000", "--max-work", "1e6"],
     "would cost 5.16e+08 node-steps"),
    (["export", "--maps", "maps.csv"], "nothing to export to"),
    (["run", "--activity", "iso14242-1", "--maps", "-"], "--maps = '-' is invalid: valid is a file name"),
])
def test_work_bounds_and_conventions_on_the_command_line(argv, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert fragment in err and "Traceback" not in err


def test_version_and_json_to_standard_output(capsys, tmp_path, monkeypatch):
    import json
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as e:
        main(["--version"])
    assert e.value.code == 0 and capsys.readouterr().out.startswith("hipwear ")
    assert main(["-q", "run", "--activity", "iso14242-1", "--json", "-"]) == 0
    out = capsys.readouterr()
    summary = json.loads(out.out)             # standard output holds the JSON alone
    assert summary["laws"]["archard_constant"]["wear_volume_m3"] > 0
    assert "warning" not in out.err          # -q: results and errors only
    assert not (tmp_path / "-").exists()


def test_angles_in_degrees_in_a_run_file(tmp_path, capsys):
    cfg = tmp_path / "run.toml"
    cfg.write_text('[parameters]\ncup_inclination = "45 deg"\n')
    assert main(["run", "--activity", "iso14242-1", "--config", str(cfg), "--json", str(tmp_path / "a.json")]) == 0
    import json
    got = json.loads((tmp_path / "a.json").read_text())["parameters"]["cup_inclination"]
    assert got == pytest.approx(math.radians(45), rel=1e-15)
    cfg.write_text('[parameters]\ncup_inclination = "45 degrees"\n')
    assert main(["run", "--activity", "iso14242-1", "--config", str(cfg)]) == 2
    assert "cup_inclination = '45 degrees'" in capsys.readouterr().err


# ------------------------------------------------------------------ #23: files, identity by content, physics
def test_a_mix_resolves_its_activities_against_its_own_folder(tmp_path, monkeypatch, capsys):
    """A same-named file in the working folder is not the one the mix means (V was 18 % off)."""
    from hipwear.studies.mix import load_mix
    mixdir = tmp_path / "mixes"
    mixdir.mkdir()
    act = hw.load_activity("iso14242-1")
    from hipwear.io.activities import save_activity
    save_activity(act, mixdir / "walk.csv")
    save_activity(act.scaled_load(0.5), tmp_path / "walk.csv")   # a decoy beside the working folder
    (mixdir / "m.toml").write_text('[mix]\n"walk.csv" = 1e6\n')
    monkeypatch.chdir(tmp_path)
    mix = load_mix(mixdir / "m.toml")
    assert list(mix.events) == [str((mixdir / "walk.csv").resolve())]


def test_a_resumed_sweep_whose_activity_was_edited_is_another_sweep(tmp_path):
    from hipwear.io.activities import save_activity
    from hipwear.studies.sweep import run_sweep
    act = hw.load_activity("iso14242-1")
    save_activity(act, tmp_path / "a.csv")
    cfg = tmp_path / "s.toml"
    cfg.write_text('[base]\nactivity = "a.csv"\n[base.parameters]\nmesh_resolution = "8 deg"\n'
                   '[design]\nmethod = "grid"\n[vary.load_scale]\nvalues = [0.9, 1.1]\n')
    run_sweep(cfg, tmp_path / "out", scheduler="serial", quiet=True)
    save_activity(act.scaled_load(2.0), tmp_path / "a.csv")    # edited after the first run
    with pytest.raises(hw.SweepError, match="holds the results of another sweep"):
        run_sweep(cfg, tmp_path / "out", scheduler="serial", quiet=True)


def test_two_sweeps_into_one_folder_at_once_are_refused(tmp_path):
    from hipwear.studies.sweep import _lock_folder
    held = _lock_folder(tmp_path / "out")
    try:
        with pytest.raises(hw.SweepError, match="being written by another sweep"):
            _lock_folder(tmp_path / "out")
    finally:
        held.close()
    _lock_folder(tmp_path / "out").close()   # free again once the first is done


def test_repeated_case_rows_count_once(tmp_path):
    from hipwear.studies.sweep import read_results
    f = tmp_path / "results.csv"
    f.write_text("case_index,case_id,x\n0,a,1\n1,b,2\n0,a,1\n")
    assert [r["case_id"] for r in read_results(f)] == ["a", "b"]


def test_a_calibration_with_negative_exponents_is_refused(tmp_path):
    """A cup stiffer than physical calibrates to c < 0 rows: no run accepts such a table."""
    from hipwear.io.tables import read_table, write_table
    src = read_table(hw.io.data.models_dir() / "contact" / "default-implant.csv")
    cols = {k: (src.units[k], v.copy()) for k, v in src.columns.items()}
    cols["p_max"][1][5:] *= 100.0    # p_max two orders too high: c = pi r^2 p sin^2 / L - 1 >> 0 ...
    cols["psi_max"][1][5:] *= 0.05   # ... and the patch 20 times narrower: c < 0
    bad = tmp_path / "stiff.csv"
    write_table(bad, cols, src.meta)
    with pytest.raises(hw.CalibrationError, match="shape exponent c = .* < 0"):
        hw.WearAccumulator(hw.Parameters(contact_model=str(bad)))


def test_a_one_pascal_cup_is_refused_naming_the_modulus(iso):
    with pytest.raises(hw.ContactRangeError, match=r"cup_youngs_modulus = 1 Pa is too soft"):
        hw.simulate(iso, hw.Parameters(contact_model="elastic_foundation", cup_youngs_modulus=1.0))


def test_creep_outside_a_long_term_run_is_said(iso):
    res = hw.simulate(iso, hw.Parameters(creep=True))
    assert any("creep = true without a geometry update" in w for w in res.warnings)


def test_export_figures_take_the_maps_files_own_cycle_count(tmp_path):
    from hipwear.io.output import maps_cycles
    assert main(["run", "--activity", "iso14242-1", "--cycles", "5e6", "--maps", str(tmp_path / "m.csv")]) == 0
    assert maps_cycles(tmp_path / "m.csv") == 5e6


# --------------------------------------------------------------------------- import-loads (issue 26)
@pytest.mark.parametrize("header,extra,fragment", [
    ("time [s],F_lateral [N],load_y [N],F_superior [N]", [], "two frames"),
    ("time [s],F_lateral [kN],F_anterior [kN],F_superior [kN]", [], "valid is one of N, %BW"),
    ("time [s],F_lateral [%BW],F_anterior [%BW],F_superior [%BW]", [], "body weight"),
    ("cycle [%],F_lateral [N],F_anterior [N],F_superior [N]", [], "valid is one cycle, 0 to 100"),
    ("time [s],F_lateral [N],F_anterior [N],F_superior [N]", ["--side", "left"], "side 'right' in its header"),
    ("time [s],F_lateral [N],F_anterior [N],F_superior [N]", ["--cycle", "0.1", "0.9"], "outside the data's time"),
])
def test_import_loads_files(tmp_path, capsys, header, extra, fragment):
    from hipwear.io.data import models_dir
    f = tmp_path / "force.csv"
    f.write_text("# side: right\n" + header + "\n" + "\n".join(f"{0.5 + 0.1 * k},30,-10,-250" for k in range(15)))
    kin = models_dir() / "opensim" / "gait2392-walk" / "subject01_walk1_Kinematics.sto"
    argv = ["import-loads", "--force", str(f), "--kinematics", str(kin), "--acts-on", "head",
            "--output", str(tmp_path / "a.csv")]
    argv += extra + (["--side", "right"] if "--side" not in extra else [])
    argv += ["--cycle", "0.6", "1.8"] if "--cycle" not in extra else []
    cli_error(capsys, argv, str(f) if fragment != "outside the data's time" else "cycle", fragment)
    assert not (tmp_path / "a.csv").exists()
