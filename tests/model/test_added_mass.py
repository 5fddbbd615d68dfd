"""Default added mass: the equivalent ellipsoid with Lamb's k-factors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hctctrl import models
from hctctrl.model.added_mass import carlson_rd, ellipsoid_added_mass, ellipsoid_coefficients
from hctctrl.model.dynamics import default_added_mass
from hctctrl.model.system import HCTSystem

# Lamb, Hydrodynamics (1932) section 115: prolate spheroid of axes a (long), b.
# a/b, k1 (along the axis), k2 (across), k' (rotation about a transverse axis)
LAMB_PROLATE = [
    (1.0, 0.500, 0.500, 0.000),
    (2.0, 0.209, 0.702, 0.240),
    (4.99, 0.059, 0.895, 0.701),
    (9.97, 0.021, 0.960, 0.883),
]


def test_carlson_rd_matches_scipy(rng):
    special = pytest.importorskip("scipy.special")
    for _ in range(50):
        x, y, z = rng.uniform(0.01, 5.0, 3)
        assert carlson_rd(x, y, z) == pytest.approx(special.elliprd(x, y, z), rel=1e-10)


def test_ellipsoid_coefficients_sum_to_two(rng):
    for _ in range(20):
        assert sum(ellipsoid_coefficients(*rng.uniform(0.1, 3.0, 3))) == pytest.approx(2.0)


@pytest.mark.parametrize("ratio,k1,k2,k_rot", LAMB_PROLATE)
def test_prolate_spheroid_matches_lambs_table(ratio, k1, k2, k_rot):
    """Spheroid a = ratio, b = c = 1: translational k-factors and k' against Lamb's table."""
    a, b = ratio, 1.0
    al = ellipsoid_coefficients(a, b, b)
    if ratio > 1.0:  # Lamb's closed form for a prolate spheroid, eccentricity e
        e = math.sqrt(1 - (b / a) ** 2)
        log = math.log((1 + e) / (1 - e))
        assert al[0] == pytest.approx(2 * (1 - e * e) / e**3 * (0.5 * log - e), rel=1e-9)
        assert al[1] == pytest.approx(1 / e**2 - (1 - e * e) / (2 * e**3) * log, rel=1e-9)
    # the table has three digits
    assert al[0] / (2 - al[0]) == pytest.approx(k1, abs=3e-3)
    assert al[1] / (2 - al[1]) == pytest.approx(k2, abs=3e-3)
    # through the public function: length along x = 2a, width along z = 2b, volume of the
    # spheroid scaled so that the equivalent ellipsoid is the spheroid itself
    s = (6 / math.pi) ** (1 / 3)
    length, width = 2 * a / s, 2 * b / s
    vol = 4 / 3 * math.pi * a * b * b
    # h = V / (L W) must equal the third extent 2 b / s
    assert vol / (length * width) == pytest.approx(2 * b / s)
    ax, az, i_rot = ellipsoid_added_mass(length, width, vol, 1.0, planar=True)
    assert ax == pytest.approx(k1 * vol, abs=3e-3 * vol)
    assert az == pytest.approx(k2 * vol, abs=3e-3 * vol)
    assert i_rot == pytest.approx(k_rot * vol * (a * a + b * b) / 5, abs=3e-3 * vol * a * a)


def test_paper_vehicle_is_bluff_more_added_mass_normal_to_its_broad_face():
    """0.347 m along x, 1.0 m across: the broad face is normal to x, so A_x > A_z."""
    d = models.paper_planar_description(cables=True)
    ax, az, _ = default_added_mass(d.vehicle, d.environment.water_density, planar=True)
    rho_v = d.environment.water_density * d.vehicle.volume
    assert ax > 5 * az
    assert 0.5 * rho_v < ax < rho_v  # a thick plate, below the 2D flat-plate limit


def test_spatial_added_mass_has_six_entries_and_sphere_is_half_the_displaced_mass():
    r = 0.3
    vol = 4 / 3 * math.pi * r**3
    s = (6 / math.pi) ** (1 / 3)
    a = ellipsoid_added_mass(2 * r / s, 2 * r / s, vol, 1000.0, planar=False)
    assert len(a) == 6
    assert np.allclose(a[:3], 0.5 * 1000.0 * vol)
    assert np.allclose(a[3:], 0.0, atol=1e-9)


def test_degenerate_bodies():
    assert ellipsoid_added_mass(0.5, 0.1, 0.0, 1000.0, planar=True) == (0.0, 0.0, 0.0)
    sphere = ellipsoid_added_mass(0.0, 0.0, 0.01, 1000.0, planar=True)
    assert sphere[0] == pytest.approx(0.5 * 10.0) and sphere[2] == 0.0


def test_body_added_mass_overrides_the_estimate(paper):
    d = paper.description
    veh = dataclasses.replace(d.vehicle, added_mass=(1.0, 2.0, 3.0))
    sysm = HCTSystem(dataclasses.replace(d, vehicle=veh))
    assert default_added_mass(veh, 1024.0, planar=True) == (1.0, 2.0, 3.0)
    assert not np.allclose(sysm.mass_matrix(paper.default_configuration()),
                           paper.mass_matrix(paper.default_configuration()))
