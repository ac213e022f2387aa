import math

import numpy as np
import pytest

from hipwear.model.frames import cup_frame, cup_pole, mirror_axial_vectors, mirror_vectors
from hipwear.model.mesh import CupMesh


def test_pole_at_zero_angles_is_superior():
    for side in ("left", "right"):
        np.testing.assert_allclose(cup_pole(0.0, 0.0, side), [0, 0, 1], atol=1e-15)


@pytest.mark.parametrize("side,lateral", [("left", 1.0), ("right", -1.0)])
def test_vertical_load_meets_inclined_cup_45_deg_lateral_of_pole(side, lateral):
    pole = cup_pole(0.0, math.radians(45), side)
    u = np.array([0.0, 0.0, 1.0])  # vertical load pushes the head straight up
    assert math.degrees(math.acos(pole @ u)) == pytest.approx(45.0, abs=1e-12)
    # lateral of the pole: the contact point lies further towards the subject's side than the pole
    assert lateral * (u[1] - pole[1]) > 0.5


def test_pole_formula_with_anteversion():
    a, b = math.radians(15), math.radians(40)
    np.testing.assert_allclose(cup_pole(a, b, "left"),
                               [-math.sin(a), -math.cos(a) * math.sin(b), math.cos(a) * math.cos(b)])
    np.testing.assert_allclose(cup_pole(a, b, "right"),
                               [-math.sin(a), math.cos(a) * math.sin(b), math.cos(a) * math.cos(b)])
    f = cup_frame(a, b, "left")
    np.testing.assert_allclose(f.T @ f, np.eye(3), atol=1e-14)
    assert np.linalg.det(f) == pytest.approx(1.0)


@pytest.mark.parametrize("deg", [5.0, 2.0, 1.0])
def test_mesh_areas_sum_to_hemisphere(deg):
    r = 0.01408
    m = CupMesh.build(r, math.radians(deg), 0.2, 0.6, "left")
    assert abs(m.area.sum() - 2 * math.pi * r**2) / (2 * math.pi * r**2) < 1e-9


def test_mesh_basis_orthonormal_right_handed():
    m = CupMesh.build(0.014, math.radians(3), 0.1, 0.7, "right")
    for a, b in ((m.normal, m.tangent1), (m.normal, m.tangent2), (m.tangent1, m.tangent2)):
        assert np.max(np.abs(np.sum(a * b, axis=1))) < 1e-14
    for a in (m.normal, m.tangent1, m.tangent2):
        np.testing.assert_allclose(np.linalg.norm(a, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.cross(m.tangent1, m.tangent2), m.normal, atol=1e-14)
    # all nodes lie on the cup side of the rim plane
    assert np.all(m.normal @ m.frame[:, 2] > 0)


def test_meshes_of_one_cap_turned_two_ways_share_its_cells_not_their_arrays():
    """build keeps the last caps' cells (in the cup's own frame) and turns them by the cup's orientation:
    the same cells, each mesh's own writable arrays, and the turned basis is the frame times the cap's."""
    a = CupMesh.build(0.014, math.radians(4), 0.1, 0.7, "right")
    b = CupMesh.build(0.014, math.radians(4), 0.3, 0.5, "right")
    for name in ("theta", "phi", "area"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_allclose(a.normal @ a.frame, b.normal @ b.frame, atol=1e-15)   # cup-frame components
    a.area[0] = -1.0   # a caller's write stays in its own mesh
    assert b.area[0] > 0 and CupMesh.build(0.014, math.radians(4), 0.1, 0.7, "right").area[0] > 0


def test_mirroring_is_an_involution_and_reflects_y():
    v = np.array([[1.0, 2.0, 3.0]])
    np.testing.assert_allclose(mirror_vectors(v), [[1, -2, 3]])
    np.testing.assert_allclose(mirror_axial_vectors(v), [[-1, 2, -3]])
    np.testing.assert_allclose(mirror_vectors(mirror_vectors(v)), v)
    # the mirror of a cross product is the cross product of mirrors with the axial rule
    a, b = np.array([0.3, -0.2, 0.9]), np.array([-0.5, 0.4, 0.1])
    np.testing.assert_allclose(mirror_axial_vectors(np.cross(a, b)[None])[0],
                               np.cross(mirror_vectors(a[None])[0], mirror_vectors(b[None])[0]))
