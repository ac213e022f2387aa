"""What an importer writes is checked as `run` would check it, before it is written (#32, item 3): the
unit a file states for its angles against what its numbers can be, loads and angular velocities within
the step bounds, periods of a hip's motion; header fields from the command line one line of text."""
from __future__ import annotations

import numpy as np
import pytest

import hipwear as hw
from hipwear.cli import main
from hipwear.errors import ActivityError
from hipwear.io.data import models_dir
from hipwear.io.opensim import import_opensim
from hipwear.io.tables import read_table

TRIAL = models_dir() / "opensim" / "gait2392-walk"
REACTION = TRIAL / "subject01_walk1_JointReaction_pelvis.sto"
KINEMATICS = TRIAL / "subject01_walk1_Kinematics.sto"
CYCLE = (0.6183, 1.8533)


def relabelled(tmp_path, in_degrees: str, scale: float = 1.0):
    """The shipped motion with its inDegrees line set to `in_degrees` and its hip angles times `scale`."""
    lines = KINEMATICS.read_text().splitlines()
    end = next(i for i, ln in enumerate(lines) if ln.strip().lower() == "endheader")
    out = [("inDegrees=" + in_degrees) if ln.startswith("inDegrees") else ln for ln in lines[:end + 1]]
    cols = lines[end + 1].split("\t")
    hip = [k for k, c in enumerate(cols) if c.startswith("hip_")]
    out.append(lines[end + 1])
    for ln in lines[end + 2:]:
        cells = ln.split("\t")
        for k in hip:
            cells[k] = repr(float(cells[k]) * scale)
        out.append("\t".join(cells))
    path = tmp_path / "motion.mot"
    path.write_text("\n".join(out) + "\n")
    return path


def test_radian_angles_labelled_degrees_are_named_with_both_readings(tmp_path):
    path = relabelled(tmp_path, "yes", np.pi / 180.0)   # the numbers are radians, the header says degrees
    with pytest.raises(ActivityError, match=r"inDegrees = yes, but the hip angles stay within .* as radians \d+ deg"):
        import_opensim(REACTION, path, "right", cycle=CYCLE)


def test_degree_angles_labelled_radians_are_named_with_both_readings(tmp_path):
    path = relabelled(tmp_path, "no")                   # the numbers are degrees, the header says radians
    with pytest.raises(ActivityError, match=r"inDegrees = no, but .* as radians that is \d+ deg, past a full turn"):
        import_opensim(REACTION, path, "right", cycle=CYCLE)


def test_the_correct_label_still_imports(tmp_path):
    ref = import_opensim(REACTION, KINEMATICS, "right", cycle=CYCLE)
    radians = import_opensim(REACTION, relabelled(tmp_path, "no", np.pi / 180.0), "right", cycle=CYCLE)
    np.testing.assert_allclose(radians.omega, ref.omega, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("change, fragment", [
    (lambda a: hw.Activity(a.name, a.time, a.load * 1e3, a.omega, a.period, a.side, a.source), r"\|load\| = .* N"),
    (lambda a: hw.Activity(a.name, a.time, a.load, a.omega * 57.3, a.period, a.side, a.source), r"\|omega\| = "),
    (lambda a: hw.Activity(a.name, a.time * 1e-7, a.load, a.omega, a.period * 1e-7, a.side, a.source),
     r"period = .* is invalid: valid is \[0.05, 100\] s"),
])
def test_no_activity_is_written_that_run_would_refuse(change, fragment, tmp_path):
    bad = change(hw.load_activity("iso14242-1"))
    with pytest.raises(ActivityError, match=fragment):
        hw.save_activity(bad, tmp_path / "bad.csv")
    assert not (tmp_path / "bad.csv").exists()


def test_a_header_field_is_one_line_or_refused(tmp_path, capsys):
    out = tmp_path / "walk.csv"
    argv = ["import-opensim", "--reaction", str(REACTION), "--coordinates", str(KINEMATICS), "--side", "right",
            "--output", str(out)]
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--license", "CC0\n# period_s: 99\n# side: left"])
    assert exc.value.code == 2 and "one line of printable text" in capsys.readouterr().err
    assert not out.exists()
    assert main([*argv, "--license", "CC BY 3.0, with attribution"]) == 0
    meta = read_table(out).meta
    assert meta["license"] == "CC BY 3.0, with attribution" and meta["side"] == "right"
    assert "period_s: 99" not in out.read_text()
    from hipwear.errors import ParameterError
    from hipwear.io.tables import write_table
    with pytest.raises(ParameterError, match="header field source"):
        write_table(tmp_path / "t.csv", {"time": ("s", [0.0])}, {"source": "a\rperiod_s: 9"})
