"""The numbers of the shipped activities stay bit-identical across refactors (tests/golden_cases.py):
every V and h_max by its exact bits, every map by the SHA-256 of its float64 bytes."""
import json

import pytest

from golden_cases import CASES, GOLDEN, run_case


@pytest.mark.parametrize("name, activity, changes, extra", CASES, ids=[c[0] for c in CASES])
def test_numbers_are_bit_identical_to_the_recorded_ones(name, activity, changes, extra):
    recorded = json.loads(GOLDEN.read_text(encoding="utf-8"))[name]
    assert run_case(activity, changes, extra) == recorded
