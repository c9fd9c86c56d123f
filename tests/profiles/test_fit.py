"""Sum-of-Gaussians fits: exact recovery, Burley skin, error measures, determinism."""

import numpy as np
import pytest
from scipy.integrate import quad

import dermis
from _published import DEON2007_VARIANCES, DEON2007_WEIGHTS
from dermis.profiles import Burley, GaussianSum
from dermis.profiles.fit import fit_error, fit_gaussians


def test_recovers_deon_from_deon():
    fitted, report = fit_gaussians(dermis.profile("dEon2007"), 6)
    assert isinstance(fitted, GaussianSum)
    np.testing.assert_allclose(fitted.variances, DEON2007_VARIANCES, rtol=1e-3)
    np.testing.assert_allclose(fitted.weights, DEON2007_WEIGHTS, atol=1e-3)
    assert np.all(report.relative_l1 < 1e-6)


def test_fits_burley_skin_within_one_percent():
    item = dermis.profile("burley-hdrp")
    r_max = 3.0 * float(np.max(item.shape_distance))
    fitted, report = fit_gaussians(item, 10, r_max=r_max)
    assert np.all(report.relative_l1 < 0.01)
    # The L1 figure, recomputed independently: Int |r R_fit - r R| dr / Int r R dr on [0, 3 d_max].
    d = item.shape_distance
    for ch in range(3):
        v, w = fitted.variances, fitted.weights[:, ch]

        def target(r, ch=ch):
            return (np.exp(-r / d[ch]) + np.exp(-r / (3 * d[ch]))) / (8 * np.pi * d[ch])

        def model(r, v=v, w=w):
            return float(np.sum(w * r * np.exp(-r * r / (2 * v)) / (2 * np.pi * v)))

        cuts = np.concatenate([[0.0], np.geomspace(1e-5, r_max, 40)])
        error = sum(
            quad(lambda r: abs(model(r) - target(r)), a, b, limit=200)[0]
            for a, b in zip(cuts[:-1], cuts[1:], strict=True)
        )
        mass = sum(quad(target, a, b)[0] for a, b in zip(cuts[:-1], cuts[1:], strict=True))
        assert error / mass == pytest.approx(report.relative_l1[ch], rel=1e-3)


def test_more_gaussians_fit_better():
    item = Burley([0.9, 0.6, 0.4], [0.5, 0.3, 0.2])
    errors = [fit_gaussians(item, n, r_max=1.5)[1].relative_l1.max() for n in (3, 5, 8)]
    assert errors[0] > errors[1] > errors[2]


def test_fit_of_dipole_skin_is_close():
    fitted, report = fit_gaussians(dermis.profile("jensen-skin1"), 6)
    assert np.all(report.relative_l1 < 0.02)
    assert np.all(np.abs(report.total_error) < 0.01)
    assert np.all(fitted.weights >= 0)


def test_fit_is_deterministic():
    item = dermis.profile("burley-hdrp")
    first = fit_gaussians(item, 5)[0]
    second = fit_gaussians(item, 5)[0]
    assert first.to_dict() == second.to_dict()


def test_fit_error_of_a_profile_with_itself_is_zero():
    item = dermis.profile("dEon2007")
    errors = fit_error(item, item, 5.0)
    for value in errors.values():
        np.testing.assert_array_equal(value, 0.0)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"n": 0},
        {"n": 17},
        {"n": 2.5},
        {"n": 3, "r_max": -1.0},
        {"n": 3, "r_max": np.nan},
        {"n": 2, "initial_variances": [1.0]},
        {"n": 2, "initial_variances": [1.0, -1.0]},
    ],
)
def test_bad_arguments_raise(kwargs):
    with pytest.raises(dermis.DermisError):
        fit_gaussians(dermis.profile("dEon2007"), **kwargs)


def test_needs_a_profile():
    with pytest.raises(dermis.DermisError):
        fit_gaussians("dEon2007", 3)


def test_lazy_top_level_name():
    assert dermis.fit_gaussians is fit_gaussians
