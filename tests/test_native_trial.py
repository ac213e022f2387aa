"""hipwear.simulate_trial through the C core (hipwear.fmi.native_core.run_trial, library.c's hw_lib_trial)
against the Python core's WearAccumulator, output by output: every booked cycle's start, length, wear per
law and mean cross-shear, the accumulated maps, the partial time, the warnings and the references, in
each cycle mode; the same bits on any number of threads; which core runs when; an error the C core meets
is the Python core's."""
from __future__ import annotations

import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

import hipwear as hw
from hipwear.fmi import native_core
from hipwear.model.trial import Trial, simulate_trial

pytestmark = pytest.mark.skipif(native_core.library() is None, reason=native_core.why() or "no native core")

#: the two cores' stated tolerance (tests/test_native_core.py's REL)
REL = 1e-12
STRIDES = (0.9, 1.1, 1.3, 1.0, 1.05)


def warped(iso, periods=STRIDES) -> Trial:
    return Trial.from_activities([replace(iso, time=iso.time * T, omega=iso.omega / T, period=T, name=f"iso x{T}")
                                  for T in periods], "warped-iso")


def both(trial, prm, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        nat = simulate_trial(trial, prm, backend="native", **kw)
        py = simulate_trial(trial, prm, backend="numpy", **kw)
    assert (nat.backend, py.backend) == ("native", "numpy")
    return nat, py


def assert_same_trial(nat, py) -> None:
    assert nat.laws == py.laws and nat.warnings == py.warnings and nat.references == py.references
    assert nat.partial_time == pytest.approx(py.partial_time, rel=REL, abs=1e-15)
    assert len(nat.cycles) == len(py.cycles) > 0
    for a, b in zip(nat.cycles, py.cycles):
        assert a.start == b.start and a.duration == pytest.approx(b.duration, rel=REL)
        assert a.cross_shear_mean == pytest.approx(b.cross_shear_mean, rel=REL)
        for law in py.laws:
            assert a.wear_volume[law] == pytest.approx(b.wear_volume[law], rel=REL)
            assert a.wear_depth_max[law] == pytest.approx(b.wear_depth_max[law], rel=REL)
    for law in py.laws:
        a, b = nat.accumulated[law], py.accumulated[law]
        assert np.max(np.abs(a - b)) <= REL * np.max(np.abs(b))
        assert nat.wear_volume(law) == pytest.approx(py.wear_volume(law), rel=REL)


CASES = [
    ("master", {}),
    ("load", {"contact_model": "elastic_foundation", "cross_shear_definition": "relative"}),
    ("period", {"cross_shear_weighting": "pressure", "side": "right"}),
    ("master", {"contact_model": "hertz", "head_radius": 0.016, "radial_clearance": 5e-4}),
]


@pytest.mark.parametrize("mode, changes", CASES, ids=[f"{m}-{k}" for k, (m, _) in enumerate(CASES)])
def test_a_trial_through_the_native_core_equals_the_python_core(iso, mode, changes):
    prm = hw.Parameters(cycle_mode=mode, mesh_resolution=math.radians(3), **changes)
    trial = warped(iso) if "head_radius" not in changes else warped(iso.scaled_load(0.25), (0.9, 1.2, 1.0))
    assert_same_trial(*both(trial, prm))


def test_a_trial_says_the_same_warnings_and_books_the_same_subset_of_laws(iso):
    """cycle_mode 'period' on strides that are not 1 s long says so (once, with the trial's times), and a
    subset of the laws, cycles_per_period scaling every booked number."""
    prm = hw.Parameters(cycle_mode="period", mesh_resolution=math.radians(4))
    nat, py = both(warped(iso, (1.1,) * 3), prm, laws=["archard_constant", "liu_cross_shear"], cycles_per_period=2.5)
    assert nat.laws == ["archard_constant", "liu_cross_shear"] and nat.warnings and nat.warnings == py.warnings
    assert_same_trial(nat, py)


def test_a_native_trial_gives_the_same_bits_on_any_number_of_threads(iso):
    prm = hw.Parameters(cycle_mode="master", mesh_resolution=math.radians(3))
    trial = warped(iso, (0.9, 1.1, 1.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        runs = [simulate_trial(trial, prm, threads=t) for t in (1, 2, 3)]
    for r in runs[1:]:
        for law in r.laws:
            assert np.array_equal(r.accumulated[law], runs[0].accumulated[law])
            assert [c.wear_volume[law] for c in r.cycles] == [c.wear_volume[law] for c in runs[0].cycles]


def test_which_core_runs_a_trial_and_what_is_refused(iso):
    trial = warped(iso, (1.0, 1.0))
    prm = hw.Parameters(cycle_mode="master", mesh_resolution=math.radians(5))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert simulate_trial(trial, prm).backend == "native"
        assert simulate_trial(trial, prm, mesh=hw.CupMesh.for_parameters(prm)).backend in ("numba", "numpy")
    with pytest.raises(hw.ParameterError, match="a mesh is given"):
        simulate_trial(trial, prm, mesh=hw.CupMesh.for_parameters(prm), backend="native")
    for bad in ({"backend": "fortran"}, {"threads": 0}, {"threads": 1.5}):
        with pytest.raises(hw.ParameterError, match=next(iter(bad))):
            simulate_trial(trial, prm, **bad)
    seen = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        simulate_trial(trial, prm, progress=lambda k, n: seen.append((k, n)))
    assert seen and seen[-1] == (trial.steps, trial.steps) and all(a <= b for (a, _), (b, _) in zip(seen, seen[1:]))


def test_an_error_the_native_core_meets_in_a_trial_is_the_python_cores_error(iso):
    """Above Hertz's range the C core stops mid-trial; the Python core reruns it and raises its own error."""
    prm = hw.Parameters(cycle_mode="master", contact_model="hertz", mesh_resolution=math.radians(5))
    trial = warped(iso, (1.0, 1.0))
    with pytest.raises(hw.ContactRangeError) as auto:
        simulate_trial(trial, prm)
    with pytest.raises(hw.ContactRangeError) as py:
        simulate_trial(trial, prm, backend="numpy")
    assert str(auto.value) == str(py.value)
