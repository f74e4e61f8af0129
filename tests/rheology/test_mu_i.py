"""The mu(I) earth-pressure closure against worked numbers."""

import numpy as np
import pytest
from landlab import RasterModelGrid

from landlab_granularflow import ShallowGranularFlow
from landlab_granularflow.rheology import LawInputs
from landlab_granularflow.rheology import MuI
from landlab_granularflow.rheology.mu_i import POSITIVITY_BOUND
from landlab_granularflow.rheology.mu_i import mu_i_coefficient_range
from landlab_granularflow.solver.region import every_node

MU_S = 0.381863  # tan 20.9 deg, glass beads
MU_2 = 0.643468  # tan 32.76 deg


def constant(mu, **parameters):
    """The closure with a rate-independent friction coefficient ``mu``."""
    return MuI(mu_s=mu, mu_2=mu, **parameters)


def gradients(dudx=0.0, dvdy=0.0, shear=0.0):
    """Velocity gradients of shape (4, n); the shear is split between du/dy and dv/dx."""
    g = np.zeros((4, np.size(dudx)))
    g[0], g[3] = dudx, dvdy
    g[1] = g[2] = 0.5 * np.asarray(shear)
    return g


def evaluate(closure, g, *pressure):
    kx, ky = np.empty(g.shape[1]), np.empty(g.shape[1])
    thickness, pressure_gravity = pressure if pressure else (None, None)
    inputs = LawInputs(every_node(g.shape[1]), thickness=thickness,
                       pressure_gravity=pressure_gravity, gradients=g)  # fmt: skip
    closure.coefficients(inputs, kx, ky)
    return kx, ky


def sweep(closure, n=20001, shear=0.0):
    """K over every direction of the in-plane strain rate (a, c) on the unit circle."""
    angle = np.linspace(0.0, 2.0 * np.pi, n)
    return evaluate(closure, gradients(np.cos(angle), np.sin(angle), shear))


@pytest.mark.parametrize("mu, active, passive", [(MU_S, 0.4473, 2.2355), (MU_2, 0.2169, 4.6096)])
def test_one_d_limits(mu, active, passive):
    k = mu_i_coefficient_range(mu)
    assert float(k["kx_active"]) == pytest.approx(active, abs=1e-4)
    assert float(k["kx_passive"]) == pytest.approx(passive, abs=1e-4)
    # the kernel, with a regularisation far below the strain rate
    kx, _ = evaluate(constant(mu, strain_rate_eps=1e-9), gradients([1.0, -1.0]))
    np.testing.assert_allclose(kx, [(1 - mu) / (1 + mu), (1 + mu) / (1 - mu)], rtol=1e-12)


def test_rankine_at_half():
    """mu = 0.5 gives Rankine's 1/3 and 3, Savage-Hutter's phi = 30, delta = 0."""
    k = mu_i_coefficient_range(0.5)
    assert (float(k["kx_active"]), float(k["kx_passive"])) == pytest.approx((1 / 3, 3.0))


@pytest.mark.parametrize("mu, low, high", [(MU_S, 0.4373, 2.2867), (MU_2, 0.1813, 5.5162)])
def test_two_d_sweep_range(mu, low, high):
    k = mu_i_coefficient_range(mu)
    assert float(k["kx_min"]) == pytest.approx(low, abs=1e-4)
    assert float(k["kx_max"]) == pytest.approx(high, abs=1e-4)
    kx, ky = sweep(constant(mu, strain_rate_eps=1e-9))
    # the closed form against a sweep of 20001 directions (its resolution: 1e-6)
    for values in (kx, ky):
        assert values.min() == pytest.approx(float(k["kx_min"]), abs=1e-6)
        assert values.max() == pytest.approx(float(k["kx_max"]), abs=1e-6)


def test_two_d_range_brackets_the_one_d_values():
    mu = np.linspace(0.0, 0.86, 50)
    k = mu_i_coefficient_range(mu)
    assert np.all(k["kx_min"] <= k["kx_active"]) and np.all(k["kx_passive"] <= k["kx_max"])
    assert np.all(k["kx_min"] > 0.0)


def test_biaxial_extension():
    """a = c: K = (1 - mu/sqrt(3)) / (1 + 2 mu/sqrt(3)), 0.5410 at mu_s."""
    kx, ky = evaluate(constant(MU_S, strain_rate_eps=1e-9), gradients(1.0, 1.0))
    assert kx[0] == pytest.approx(0.5410, abs=1e-4)
    root3 = np.sqrt(3.0)
    assert kx[0] == ky[0] == pytest.approx((1 - MU_S / root3) / (1 + 2 * MU_S / root3))


@pytest.mark.parametrize("mu", [MU_S, MU_2])
def test_pure_shear(mu):
    """a = -c: no dilation, K_x = 1 - mu, K_y = 1 + mu."""
    kx, ky = evaluate(constant(mu, strain_rate_eps=1e-9), gradients(1.0, -1.0))
    assert (kx[0], ky[0]) == pytest.approx((1 - mu, 1 + mu), rel=1e-12)


def test_in_plane_shear_moves_k_towards_one():
    """Shear only lengthens |gamma|: K keeps its side of 1 and comes nearer to it."""
    closure = constant(MU_2, strain_rate_eps=1e-9)
    plain = np.array(sweep(closure, n=37))
    previous = plain
    for shear in (0.1, 0.5, 1.0, 3.0, 10.0):
        sheared = np.array(sweep(closure, n=37, shear=shear))
        assert np.all((sheared - 1.0) * (plain - 1.0) >= -1e-15)
        assert np.all(np.abs(sheared - 1.0) <= np.abs(previous - 1.0) + 1e-15)
        previous = sheared


@pytest.mark.parametrize(
    "dudx, expected",
    [(0.0, 1.000), (0.01, 0.861), (0.05, 0.575), (0.1, 0.491), (1.0, 0.448),
     (-0.05, 1.740), (-1.0, 2.233)],
)  # fmt: skip
def test_regularised_values(dudx, expected):
    """|gamma|_eps = sqrt(|gamma|^2 + gamma_eps^2) with gamma_eps = 0.1 1/s, mu = mu_s."""
    kx, _ = evaluate(constant(MU_S, strain_rate_eps=0.1), gradients(dudx))
    assert kx[0] == pytest.approx(expected, abs=5e-4)  # the reference's three decimals


def test_regularised_k_is_continuous_through_rest():
    rates = np.linspace(-0.5, 0.5, 1001)
    kx, _ = evaluate(constant(MU_S, strain_rate_eps=0.1), gradients(rates))
    assert np.all(np.diff(kx) < 0.0)
    assert kx[500] == 1.0


def test_positivity_bound():
    assert POSITIVITY_BOUND == pytest.approx(0.8660254, abs=1e-7)
    with pytest.raises(ValueError, match=r"mu_2 must be below sqrt\(3\)/2 = 0.8660"):
        MuI(mu_2=0.87)
    with pytest.raises(ValueError, match=r"mu_s must be below sqrt\(3\)/2"):
        MuI(mu_s=0.9, mu_2=0.9)
    with pytest.raises(ValueError, match=r"friction_coefficient must be below sqrt\(3\)/2"):
        mu_i_coefficient_range([0.5, POSITIVITY_BOUND])
    # just below the bound every direction keeps K positive and finite
    kx, ky = sweep(constant(0.866))
    assert np.all(np.isfinite(kx)) and kx.min() > 0.0 and ky.min() > 0.0


@pytest.mark.parametrize(
    "parameters, match",
    [
        ({"mu_s": -0.1}, "mu_s must be a non-negative number"),
        ({"mu_s": float("nan")}, "mu_s must be a non-negative number"),
        ({"mu_s": [0.3, 0.4]}, "mu_s must be a single number"),
        ({"mu_s": 0.5, "mu_2": 0.4}, r"mu_2 \(0.4\) must not be below mu_s \(0.5\)"),
        ({"inertial_number_ref": 0.0}, "inertial_number_ref must be a positive number"),
        ({"grain_diameter": -1e-3}, "grain_diameter must be a positive number"),
        ({"solid_fraction": 0.0}, "solid_fraction must be a positive number"),
        ({"solid_fraction": 1.2}, r"solid_fraction must be in \(0, 1\] \(got 1.2\)"),
        ({"strain_rate_eps": 0.0}, "strain_rate_eps must be a positive number"),
        ({"pressure_iterations": -1}, "pressure_iterations must be a non-negative integer"),
        ({"pressure_iterations": 1.5}, "pressure_iterations must be a non-negative integer"),
    ],
)
def test_invalid_parameters(parameters, match):
    with pytest.raises(ValueError, match=match):
        MuI(**parameters)


def test_parameters_round_trip():
    closure = MuI(mu_s=0.3, mu_2=0.5, strain_rate_eps=0.01, pressure_iterations=0)
    assert closure.parameters()["mu_s"] == 0.3
    assert MuI(**closure.parameters()).parameters() == closure.parameters()
    assert MuI().parameters() == {
        "mu_s": MU_S, "mu_2": MU_2, "inertial_number_ref": 0.279, "grain_diameter": 5e-4,
        "solid_fraction": 0.6, "strain_rate_eps": 1e-3,
        "pressure_iterations": 2,
    }  # fmt: skip


# 2 cm of glass beads on a 30 degree slope, du/dx = 2 1/s;
# p_zz = 1/2 rho g cos(theta) h = 124.9 Pa.
LAYER = (np.array([0.02]), np.array([9.81 * np.cos(np.radians(30.0))]))


@pytest.mark.parametrize(
    "iterations, inertial_number, mu, k",
    [(0, 0.0089, 0.3899, 0.4389), (2, 0.0104, 0.3913, 0.4375)],
)
def test_inertial_number_example(iterations, inertial_number, mu, k):
    """P = p_zz (no iteration), and the fixed point of P = p_zz / (1 + 2 mu (a + c)/|gamma|)."""
    closure = MuI(pressure_iterations=iterations)
    i, friction = closure.friction(gradients(2.0), *LAYER)
    assert i[0] == pytest.approx(inertial_number, abs=5e-5)
    assert friction[0] == pytest.approx(mu, abs=5e-5)
    kx, _ = evaluate(closure, gradients(2.0), *LAYER)
    assert kx[0] == pytest.approx(k, abs=5e-5)
    # the 1-D limit up to the regularisation, (gamma_eps / |gamma|)^2 / 2 = 3e-8
    assert kx[0] == pytest.approx((1 - friction[0]) / (1 + friction[0]), rel=1e-7)


def test_two_iterations_reach_the_fixed_point():
    two = MuI(pressure_iterations=2).friction(gradients(2.0), *LAYER)[1]
    many = MuI(pressure_iterations=20).friction(gradients(2.0), *LAYER)[1]
    assert two[0] == pytest.approx(many[0], abs=1e-7)


def test_friction_limits():
    """mu_s without a thickness or at rest in a thick layer, mu_2 where it is dry."""
    closure = MuI()
    kx, _ = evaluate(closure, gradients([2.0, -2.0]))
    np.testing.assert_allclose(kx, [0.44732, 2.23553], atol=1e-5)
    i, mu = closure.friction(gradients([0.0, 2.0]), np.array([1e3, 0.0]), np.ones(2))
    assert mu == pytest.approx([MU_S, MU_2], abs=1e-6)
    assert i[1] == np.inf
    # constant mu whatever the pressure
    _, mu = constant(MU_S).friction(gradients([2.0, 2.0]), np.array([0.0, 0.02]), np.ones(2))
    assert np.all(mu == MU_S)


def test_only_the_segments_are_filled():
    g = gradients(np.linspace(-1.0, 1.0, 6))
    kx, ky = np.full(6, -7.0), np.full(6, -7.0)
    MuI().coefficients(LawInputs(np.array([[1, 3], [4, 5]]), gradients=g), kx, ky)
    assert np.all(kx[[0, 3, 5]] == -7.0) and np.all(ky[[0, 3, 5]] == -7.0)
    assert np.all(kx[[1, 2, 4]] > 0.0)


def test_single_precision_storage():
    g = gradients(np.array([0.3, -0.3]), np.array([0.1, 0.0]), np.array([0.2, 0.0]))
    kx, ky = np.empty(2, dtype=np.float32), np.empty(2, dtype=np.float32)
    MuI().coefficients(LawInputs(every_node(2), gradients=g.astype(np.float32)), kx, ky)
    reference = evaluate(MuI(), g)
    np.testing.assert_allclose(kx, reference[0], rtol=1e-6)
    np.testing.assert_allclose(ky, reference[1], rtol=1e-6)


def test_selected_by_name():
    grid = RasterModelGrid((5, 6), xy_spacing=1.0)
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    flow = ShallowGranularFlow(grid, rheology="mu_i", reference_slope=30.0)
    assert isinstance(flow.earth_pressure, MuI)
    assert flow.parameters["rheology"] == "mu_i"
    assert flow.parameters["rheology_mu_s"] == MU_S
