"""baleka.kinematics against the closed form and itself, on scalars and arrays."""
import numpy as np
import pytest

from baleka import kinematics as k

L1, L2 = k.L1, k.L2


def test_straight_down_is_full_reach():
    r, theta = k.forward(np.pi, np.pi)
    assert isinstance(r, float)
    assert r == pytest.approx(L1 + L2) and theta == pytest.approx(0.0)


def test_forward_matches_the_five_bar_s_law_of_cosines():
    phi1 = np.linspace(2.4, 3.6, 7)[:, None]
    phi2 = np.linspace(2.2, 3.4, 5)[None, :]
    r, theta = k.forward(phi1, phi2)
    assert r.shape == theta.shape == (7, 5)
    # Coaxial: each upper link is at b = pi - (phi1 + phi2)/2 from the leg's axis, so the law
    # of cosines on (l1, l2, r) gives l2^2 = l1^2 + r^2 - 2 l1 r cos(b).
    b = np.pi - (phi1 + phi2) / 2
    want = L1 * np.cos(b) + np.sqrt(L2 ** 2 - (L1 * np.sin(b)) ** 2)
    np.testing.assert_allclose(r, want, rtol=1e-12)
    np.testing.assert_allclose(theta, 0.5 * (phi1 - phi2) + 0 * r, atol=1e-12)


def test_inverse_undoes_forward_on_arrays():
    r = np.linspace(0.2, 0.44, 9)
    theta = np.linspace(-0.3, 0.3, 9)
    phi1, phi2 = k.inverse(r, theta)
    r2, t2 = k.forward(phi1, phi2)
    np.testing.assert_allclose(r2, r, atol=1e-12)
    np.testing.assert_allclose(t2, theta, atol=1e-12)


def test_jacobian_is_the_derivative_of_forward():
    phi1, phi2 = np.array([2.9, 3.2]), np.array([3.0, 2.7])
    J = k.jacobian(phi1, phi2)
    assert J.shape == (2, 2, 2)
    h = 1e-6
    for col, (d1, d2) in enumerate(((h, 0), (0, h))):
        rp, tp = k.forward(phi1 + d1, phi2 + d2)
        rm, tm = k.forward(phi1 - d1, phi2 - d2)
        np.testing.assert_allclose(J[:, 0, col], (rp - rm) / (2 * h), rtol=1e-6)
        np.testing.assert_allclose(J[:, 1, col], (tp - tm) / (2 * h), rtol=1e-6)


def test_no_answer_is_nan():
    phi1, phi2 = k.inverse(np.array([0.3, 0.9]), 0.0)  # 0.9 m is beyond reach
    assert np.isfinite(phi1[0]) and np.isnan(phi1[1]) and np.isnan(phi2[1])
