"""Issue 26 (2): OrthoLoad workbooks read directly, on synthetic workbooks in the documented layout
(RWTHmediTEC/HipJointForceModel's createOrthoLoadForceData.m); a real download was not available."""
import zipfile

import numpy as np
import pytest

from hipwear.errors import ActivityError
from hipwear.io.data import models_dir
from hipwear.io.loads import import_loads
from hipwear.io.opensim import import_opensim

openpyxl = pytest.importorskip("openpyxl", reason="needs the xlsx extra (openpyxl)")
from hipwear.io.orthoload import read_workbook, workbook_to_force_table  # noqa: E402

TRIAL = models_dir() / "opensim" / "gait2392-walk"
KINEMATICS = TRIAL / "subject01_walk1_Kinematics.sto"
CYCLE = (0.6183, 1.8533)


def synthetic(n=101, bw=760.0):
    pct = np.linspace(0, 100, n)
    fx = 20 + 50 * np.sin(np.pi * pct / 100)
    fy = -10 - 15 * np.sin(2 * np.pi * pct / 100)
    fz = -(50 + 180 * np.exp(-((pct - 17) / 8) ** 2) + 160 * np.exp(-((pct - 50) / 8) ** 2))
    return bw, pct, np.column_stack([fx, fy, fz])


def write_workbook(path, bw, pct, f, headers=True, order=None, sheet="BW", extra_rows=()):
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.title = sheet
    names = ["Time [s]", "Fx [%BW]", "Fy [%BW]", "Fz [%BW]", "F [%BW]", "Mx", "My", "Mz", "M", "T", "Cycle [%]"]
    cols = list(range(11)) if order is None else order
    if headers:
        ws.append(["Body weight [N]", bw])
        ws.append([names[c] for c in cols])
    else:
        ws.append([0, bw])
    period = 1.1
    for r in extra_rows:
        ws.append(list(r))
    for k, p in enumerate(pct):
        full = [period * p / 100, f[k, 0], f[k, 1], f[k, 2], float(np.linalg.norm(f[k])), 0, 0, 0, 0, 0, p]
        ws.append([full[c] for c in cols])
    wb.save(path)
    return path


def test_the_documented_layout_reads_by_position_and_by_headers_in_any_order(tmp_path):
    bw, pct, f = synthetic()
    order = [10, 3, 0, 1, 4, 2, 5, 6, 7, 8, 9]                        # columns shuffled, labelled
    for name, kw in (("pos.xlsx", {"headers": False}), ("hdr.xlsx", {}), ("shuffled.xlsx", {"order": order})):
        got_bw, got_pct, got_f = read_workbook(write_workbook(tmp_path / name, bw, pct, f, **kw))
        assert got_bw == bw and np.array_equal(got_pct, pct) and np.allclose(got_f, f, rtol=1e-14, atol=0), name


def test_the_cycle_starts_where_time_and_cycle_are_zero(tmp_path):
    bw, pct, f = synthetic()
    lead = [(-0.2, 1, 2, 3, 4, 0, 0, 0, 0, 0, 90.0), (-0.1, 1, 2, 3, 4, 0, 0, 0, 0, 0, 95.0)]   # end of the last cycle
    _, got_pct, got_f = read_workbook(write_workbook(tmp_path / "w.xlsx", bw, pct, f, extra_rows=lead))
    assert got_pct[0] == 0 and np.allclose(got_f, f, rtol=1e-14, atol=0)


def test_a_workbook_imports_as_the_same_table_in_csv(tmp_path):
    bw, pct, f = synthetic()
    wbk = write_workbook(tmp_path / "Walking_H1.xlsx", bw, pct, f)
    table, stated = workbook_to_force_table(wbk, tmp_path / "walking.csv", "left")
    assert stated == bw
    a = import_loads(wbk, KINEMATICS, "left", "head", cycle=CYCLE)
    b = import_loads(table, KINEMATICS, "left", "head", body_weight=bw, cycle=CYCLE)
    assert np.allclose(a.load, b.load, rtol=1e-12, atol=1e-9) and np.array_equal(a.omega, b.omega)
    # the peak: |F| in %BW times the body weight
    assert np.linalg.norm(a.load, axis=1).max() == pytest.approx(
        np.linalg.norm(f, axis=1).max() * bw / 100, rel=0.02)


@pytest.mark.parametrize("case,message", [
    ("sheet", "no sheet 'BW'"), ("weight", "body weight is"), ("start", "both 0"), ("end", "never reaches 100"),
    ("label", "no column labelled cycle"), ("zip", "not an .xlsx workbook"), ("mismatch", "states a body weight"),
])
def test_bad_workbooks_get_one_clear_line(tmp_path, case, message):
    bw, pct, f = synthetic()
    p = tmp_path / "w.xlsx"
    if case == "sheet":
        write_workbook(p, bw, pct, f, sheet="N")
    elif case == "weight":
        write_workbook(p, 99999.0, pct, f)
    elif case == "start":
        write_workbook(p, bw, pct[1:], f[1:])
    elif case == "end":
        write_workbook(p, bw, pct[:-3], f[:-3])
    elif case == "label":
        write_workbook(p, bw, pct, f, order=list(range(10)))
    elif case == "zip":
        p.write_bytes(b"not a zip at all")
    else:
        write_workbook(p, bw, pct, f)
    with pytest.raises(ActivityError, match=message) as exc:
        import_loads(p, KINEMATICS, "right", "head", cycle=CYCLE, body_weight=700.0 if case == "mismatch" else None)
    assert "\n" not in str(exc.value)


def test_a_zip_bomb_is_refused_before_it_is_opened(tmp_path, monkeypatch):
    import hipwear.io.orthoload as ol
    bw, pct, f = synthetic()
    p = write_workbook(tmp_path / "w.xlsx", bw, pct, f)
    with zipfile.ZipFile(p) as z:
        unpacked = sum(i.file_size for i in z.infolist())
    monkeypatch.setattr(ol, "MAX_UNPACKED_BYTES", unpacked - 1)
    with pytest.raises(ActivityError, match="unpacks to"):
        read_workbook(p)


def test_an_opensim_walk_through_a_workbook_wears_as_itself(tmp_path):
    """The judged case: femur-frame %BW in a workbook plus OpenSim angles in degrees give the same
    activity (and so the same wear) as the activity written directly."""
    import hipwear as hw
    from hipwear.io.loads import load_to_femur
    from hipwear.io.opensim import hip_angles, read_storage
    ref = import_opensim(TRIAL / "subject01_walk1_JointReaction_pelvis.sto", KINEMATICS, "right", cycle=CYCLE)
    q = hip_angles(read_storage(KINEMATICS), "right", CYCLE, ref.size)
    bw = 820.0
    femur = 100 * load_to_femur(ref.load, q, "right") / bw
    pct = np.append(100 * np.arange(ref.size) / ref.size, 100.0)
    wbk = write_workbook(tmp_path / "Walking_H2.xlsx", bw, pct, np.vstack([femur, femur[:1]]))
    act = import_loads(wbk, KINEMATICS, "right", "head", cycle=CYCLE)
    assert np.abs(act.load - ref.load).max() <= 1e-12 * np.abs(ref.load).max()
    prm = hw.Parameters(mesh_resolution=np.radians(3))
    a, b = hw.simulate(act, prm), hw.simulate(ref, prm)
    for law in a.laws:
        assert a.wear_volume(law) == pytest.approx(b.wear_volume(law), rel=1e-9)


def test_a_text_cell_in_the_cycle_and_xml_entities_are_refused_never_dropped(tmp_path):
    """#32: a workbook row with a text cell is refused, naming the row and the cell (it was dropped
    silently); a sheet whose XML declares entities (a DTD) is one line, not a traceback."""
    bw, pct, f = synthetic()
    good = write_workbook(tmp_path / "good.xlsx", bw, pct, f)
    with zipfile.ZipFile(good) as z:
        parts = {n: z.read(n) for n in z.namelist()}
    sheet = next(n for n in parts if n.startswith("xl/worksheets/") and n.endswith(".xml"))

    def variant(name, xml):
        path = tmp_path / name
        with zipfile.ZipFile(path, "w") as z:
            for n, data in parts.items():
                z.writestr(n, xml if n == sheet else data)
        return path
    dtd = parts[sheet].replace(b"?>", b'?><!DOCTYPE worksheet [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;">]>', 1)
    dtd = dtd.replace(b"<v>", b"<v>&b;", 1)     # an entity used in a cell
    with pytest.raises(ActivityError, match=r"cannot be read .*XML entities, a DTD and broken XML are refused"):
        read_workbook(variant("dtd.xlsx", dtd))
    wb = openpyxl.load_workbook(good)
    ws = wb["BW"]
    ws.cell(row=20, column=3).value = "n/a"
    wb.save(tmp_path / "text.xlsx")
    with pytest.raises(ActivityError, match=r"row 20: the Fy cell is 'n/a': valid is a number"):
        read_workbook(tmp_path / "text.xlsx")
