"""The parabolic cap (Savage & Hutter 1989) and the spreading paraboloid.

Reference: Savage & Hutter 1989 (doi:10.1017/S0022112089000340; the
dimensional form verified by substitution). The cap is exact for any spatially
constant K while the whole mass moves down-slope; with the Savage-Hutter
closure the cap extends everywhere, so K = K_act throughout.
"""

import numpy as np
import pytest
from landlab import RasterModelGrid
from scipy.optimize import brentq

from landlab_granularflow import EarthPressure
from landlab_granularflow import Hungr
from landlab_granularflow import SavageHutter
from landlab_granularflow import ShallowGranularFlow
from tests.helpers import G
from tests.helpers import centre_line
from tests.helpers import channel
from tests.helpers import run_to
from tests.helpers import second_moment_length
from tests.helpers import set_core


class ConstantK(EarthPressure):
    """A spatially constant earth-pressure coefficient (test closure)."""

    def __init__(self, k):
        self.k = k

    def coefficients(self, inputs, kx, ky):
        kx.fill(self.k)
        ky.fill(self.k)


def cap_time(length, k, slope, h0, l0):
    """t(L) of the cap's half-length."""
    c = np.sqrt(4.0 * k * G * np.cos(np.radians(slope)) * h0)
    return (np.sqrt(length * (length - l0)) + l0 * np.arccosh(np.sqrt(length / l0))) / c


def cap_run(rheology, dx, times, slope=35.0, delta=25.0, h0=1.0, l0=20.0, pressure_form="seed"):
    grid = channel(-25.0, 100.0, dx)
    set_core(grid, lambda x, y: h0 * (1.0 - (x / l0) ** 2))
    flow = ShallowGranularFlow(
        grid, rheology=rheology, basal_friction_angle=delta, reference_slope=slope,
        options={"pressure_form": pressure_form},
    )  # fmt: skip
    for _ in run_to(flow, times):
        x, h = centre_line(grid)
        centre = np.sum(h * x) / np.sum(h)
        yield centre, second_moment_length(x, h, centre), h.max()


CASE_A = {  # t: (x_c, L, H), theta = 35, delta = 25, phi = 35, K_act = 0.70524
    2.0: (3.7592, 21.1129, 0.94729),
    5.0: (23.4949, 26.4118, 0.75724),
    8.0: (60.1469, 34.6793, 0.57671),
}


def test_cap_reference_values_are_the_closed_form():
    for t, (_, length, height) in CASE_A.items():
        assert cap_time(length, 0.70524, 35.0, 1.0, 20.0) == pytest.approx(t, rel=1e-4)
        assert height * length == pytest.approx(20.0, rel=1e-4)


def test_cap_constant_k_converges():
    """Case A with K fixed at K_act: centre, height and length converge."""
    errors = []
    for dx in (0.2, 0.1, 0.05):
        (centre, length, height), = cap_run(ConstantK(0.70524), dx, [5.0])
        assert centre == pytest.approx(23.4949, rel=5e-4)
        assert height == pytest.approx(0.75724, rel=5e-3)
        errors.append(abs(length - 26.4118))
    assert errors[-1] / 26.4118 < 0.003
    assert errors[0] > errors[1] > errors[2]


def test_cap_conservative_pressure_form():
    """Case A with K fixed at K_act, K inside the face flux: for a spatially constant K
    the two pressure forms are the same equations, and differ from K = 1."""
    (seed,) = cap_run(ConstantK(0.70524), 0.1, [5.0])
    (conservative,) = cap_run(ConstantK(0.70524), 0.1, [5.0], pressure_form="conservative")
    (unit,) = cap_run(ConstantK(1.0), 0.1, [5.0])
    np.testing.assert_allclose(conservative, seed, rtol=1e-9)
    centre, length, height = conservative
    assert centre == pytest.approx(23.4949, rel=5e-4)
    assert height == pytest.approx(0.75724, rel=5e-3)
    assert unit[2] < 0.97 * height  # K = 1 spreads the cap further


def test_cap_savage_hutter():
    """Case A with the Savage-Hutter closure: K_act from the divergence switch."""
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0)
    assert sh.active_coefficient == pytest.approx(0.70524, abs=1e-5)
    for (centre, length, height), t in zip(
        cap_run(sh, 0.1, sorted(CASE_A)), sorted(CASE_A), strict=True
    ):
        x_c, ref_length, ref_height = CASE_A[t]
        assert centre == pytest.approx(x_c, rel=5e-4, abs=0.01)
        # At 8 s: height +0.50 %, length -0.59 %, as with K fixed at K_act.
        # The thin front is compressed by numerical diffusion and turns
        # passive over its last metre; that costs the bulk nothing.
        assert height == pytest.approx(ref_height, rel=0.01)
        assert length == pytest.approx(ref_length, rel=0.01)


def test_cap_savage_hutter_converges():
    """The switch keeps the bulk active at every spacing: the errors of Case A at 5 s
    fall with dx (height +0.37, +0.19, +0.09 %)."""
    sh = SavageHutter(internal_friction_angle=35.0, basal_friction_angle=25.0)
    errors = []
    for dx in (0.2, 0.1, 0.05):
        ((centre, length, height),) = cap_run(sh, dx, [5.0])
        assert centre == pytest.approx(23.4949, rel=5e-4)
        errors.append((abs(height / 0.75724 - 1.0), abs(length / 26.4118 - 1.0)))
    assert errors[-1][0] < 0.002 and errors[-1][1] < 0.003
    assert errors[0][0] > errors[1][0] > errors[2][0]
    assert errors[0][1] > errors[1][1] > errors[2][1]


def test_cap_frictionless_spreading_case_b():
    """Case B: theta = 0, K = 1, H0 = 1, L0 = 10: t(L = 15) = 2.4337 s, t(20) = 3.6646 s."""
    grid = channel(-40.0, 40.0, 0.05)
    set_core(grid, lambda x, y: 1.0 - (x / 10.0) ** 2)
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=0.0, reference_slope=0.0
    )
    for t, ref_length in zip(run_to(flow, [2.4337, 3.6646]), [15.0, 20.0], strict=True):
        x, h = centre_line(grid)
        assert cap_time(ref_length, 1.0, 0.0, 1.0, 10.0) == pytest.approx(t, rel=1e-4)
        assert second_moment_length(x, h, 0.0) == pytest.approx(ref_length, rel=0.01)
        assert h.max() == pytest.approx(10.0 / ref_length, rel=0.01)


def test_paraboloid_2d():
    """The spreading paraboloid: a(t) = sqrt(a0^2 + 2 K g H0 t^2), H = H0 a0^2 / a^2
    (K = 1, theta = 0)."""
    grid = RasterModelGrid((161, 161), xy_spacing=0.25, xy_of_lower_left=(-20.0, -20.0))
    grid.add_zeros("topographic__elevation", at="node")
    grid.add_zeros("granular_flow__depth", at="node")
    set_core(grid, lambda x, y: 1.0 - (x**2 + y**2) / 10.0**2)
    flow = ShallowGranularFlow(
        grid, rheology="hydraulic", basal_friction_angle=0.0, reference_slope=0.0
    )
    volume = flow.total_volume
    for _, radius, height in zip(
        run_to(flow, [1.0, 2.0]), [10.9371, 13.3596], [0.83598, 0.56029], strict=True
    ):
        h = grid.at_node["granular_flow__depth"]
        r2 = grid.x_of_node**2 + grid.y_of_node**2
        # <r^2> = a^2 / 3 for a paraboloid
        measured = np.sqrt(3.0 * np.sum(h * r2) / np.sum(h))
        assert measured == pytest.approx(radius, rel=0.01)
        assert h.max() == pytest.approx(height, rel=0.01)
        assert flow.total_volume == pytest.approx(volume, rel=1e-12)
        # radially symmetric: the velocity at (x, 0) equals that at (0, x) rotated
        u = grid.at_node["granular_flow__x_velocity"].reshape(grid.shape)
        v = grid.at_node["granular_flow__y_velocity"].reshape(grid.shape)
        np.testing.assert_allclose(u[80, 80:120], v[80:120, 80], rtol=1e-9, atol=1e-12)


def test_second_order_on_smooth_parts():
    """K = 1, delta = 0, theta = 0, the spreading cap converges at second
    order in depth and velocity away from its edges (u = x dL/dt / L)."""
    t = cap_time(15.0, 1.0, 0.0, 1.0, 10.0)
    spreading = np.sqrt(4.0 * G * (1.0 - 10.0 / 15.0))
    errors = []
    for dx in (0.2, 0.1, 0.05):
        grid = channel(-30.0, 30.0, dx)
        set_core(grid, lambda x, y: 1.0 - (x / 10.0) ** 2)
        flow = ShallowGranularFlow(
            grid, rheology="hydraulic", basal_friction_angle=0.0, reference_slope=0.0
        )
        flow.run_one_step(t)
        x, h = centre_line(grid)
        u = centre_line(grid, "granular_flow__x_velocity")[1]
        inner = np.abs(x) < 10.0
        exact_h = 10.0 / 15.0 * (1.0 - (x / 15.0) ** 2)
        errors.append(
            [np.mean(np.abs(h - exact_h)[inner]), np.mean(np.abs(u - x * spreading / 15.0)[inner])]
        )
    errors = np.array(errors)
    rates = np.log2(errors[:-1] / errors[1:])
    assert np.all(rates > 1.8), rates


def test_cap_with_hungr_spreads_as_an_active_cap():
    """The cap, case A, with Hungr's K: the spreading cap softens from K = 1 to K_a within
    2.5 % strain, so it spreads a little more than the constant-K_a cap and much
    less than a K = 1 cap; the centre of mass is independent of K (as for the sliding mass)."""
    law = Hungr(internal_friction_angle=35.0, basal_friction_angle=25.0)
    (centre, length, height), = cap_run(law, 0.1, [5.0])
    hydrostatic = brentq(lambda L: cap_time(L, 1.0, 35.0, 1.0, 20.0) - 5.0, 20.01, 60.0)
    active = CASE_A[5.0][1]
    assert centre == pytest.approx(23.4949, rel=5e-4)
    assert active < length < active + 0.15 * (hydrostatic - active)
    assert height == pytest.approx(20.0 / length, rel=0.02)
