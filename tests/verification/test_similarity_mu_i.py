"""The parabolic cap (Savage & Hutter 1989) with the mu(I) closure at constant mu.

Reference: Savage & Hutter 1989 (doi:10.1017/S0022112089000340). The cap
extends everywhere (``du/dx = dL/dt / L > 0``, ``c = s = 0``), so the mu(I)
closure gives the 1-D active value ``K = (1 - mu) / (1 + mu)`` throughout
and the cap is exact for that K while the rear moves down-slope:
``tan(35) - tan(25) = 0.234 > 2 K H0 / L0`` (0.045 and 0.071 for the two K
below).
"""

import numpy as np
import pytest

from landlab_granularflow.rheology import MuI
from tests.helpers import G
from tests.verification.test_similarity import CASE_A
from tests.verification.test_similarity import cap_run
from tests.verification.test_similarity import cap_time

# mu_s of glass beads (K = 0.4473), and the mu whose K is case A's
# Savage-Hutter K_act = 0.70524, so that CASE_A's tabulated values apply.
FRICTION = [0.381863, (1.0 - 0.70524) / (1.0 + 0.70524)]


def cap_length(t, k, slope=35.0, h0=1.0, l0=20.0):
    """L(t) of the cap, by bisection of the increasing t(L)."""
    low, high = l0, l0 + np.sqrt(4.0 * k * G * h0) * t  # dL/dt < sqrt(4 K g H0)
    for _ in range(60):
        middle = 0.5 * (low + high)
        if cap_time(middle, k, slope, h0, l0) < t:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def test_cap_length_inverts_the_closed_form():
    _, length, _ = CASE_A[5.0]
    assert cap_length(5.0, 0.70524) == pytest.approx(length, rel=1e-5)


@pytest.mark.parametrize("mu", FRICTION, ids=["glass_beads", "case_a_k"])
def test_cap_mu_i_constant_mu(mu):
    """Case A geometry (theta 35, delta 25, H0 1, L0 20) at t = 5 s, dx = 0.1.

    The tolerances are those of the Savage-Hutter cap at the same
    resolution (``test_similarity.test_cap_savage_hutter``), for the same
    reason: the thin tips are compressed by numerical diffusion and turn
    passive. Here the errors are smaller (x_c 5e-5, H 0.2 %, L 0.4 %
    short), but with mu = mu_s they grow to those of Savage-Hutter under
    refinement (L 3 % long at dx = 0.05).
    """
    k = (1.0 - mu) / (1.0 + mu)
    closure = MuI(mu_s=mu, mu_2=mu, strain_rate_eps=1e-3)
    ((centre, length, height),) = cap_run(closure, 0.1, [5.0])
    exact_centre = CASE_A[5.0][0]  # x_c = a t^2 / 2 for any K
    exact_length = cap_length(5.0, k)
    assert centre == pytest.approx(exact_centre, rel=5e-4, abs=0.01)
    assert height == pytest.approx(20.0 / exact_length, rel=0.01)  # H L = H0 L0
    assert length == pytest.approx(exact_length, rel=0.02)
