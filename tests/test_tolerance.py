"""The tolerance helpers (tests/_tolerance.py) accept rounding and reject real errors; the suite follows them."""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from _tolerance import (
    EPS32,
    EPS64,
    assert_float32_close,
    assert_float64_close,
    assert_sum_close,
    sum_atol,
)
from dermis.sh import equirect_directions
from dermis.sh.basis import sh_basis
from dermis.sh.projection import equirect_band_limited_weights

TESTS = Path(__file__).resolve().parent


def _constant_band1_terms():
    """Terms of L_1m for a constant environment, 64 x 128 band-limited texels: exact sum 0."""
    weights = equirect_band_limited_weights(64, 128).reshape(-1)
    return sh_basis(equirect_directions(64, 128).reshape(-1, 3))[:, 1:4] * weights[:, None]


def test_every_summation_order_is_within_the_sum_tolerance():
    rng = np.random.default_rng(0)
    terms = rng.normal(size=8192) * np.exp(rng.uniform(-5, 5, 8192))  # heavy cancellation over 4 decades
    exact = math.fsum(terms)
    for total in (
        terms.sum(),  # NumPy's pairwise sum
        terms @ np.ones_like(terms),  # a BLAS dot product
        sum(terms.tolist()),  # left to right
        sum(terms[::-1].tolist()),  # right to left
        sum(terms[np.argsort(np.abs(terms))].tolist()),  # smallest first
        float(np.sum(terms.astype(np.longdouble))),
    ):
        assert_sum_close(total, exact, terms)
    # equal terms are the hard case for recursive sums; NumPy's pairwise and BLAS's blocked sums pass
    equal = np.full(100_000, 0.1)
    assert_sum_close(equal.sum(), math.fsum(equal), equal)
    assert_sum_close(equal @ np.ones_like(equal), math.fsum(equal), equal)


def test_sum_tolerance_accepts_the_projection_on_every_kernel_and_rejects_a_wrong_weight():
    terms = _constant_band1_terms()
    tolerance = sum_atol(terms, axis=0)
    # the scale quoted in the policy: sum|terms| ~ 3.07 per coefficient, atol ~ 5e-13
    np.testing.assert_allclose(tolerance, 8 * np.sqrt(8192) * EPS64 * 3.07, rtol=0.01)
    exact = [math.fsum(column) for column in terms.T]
    np.testing.assert_allclose(exact, 0.0, atol=1e-15)  # the rule integrates band 1 exactly
    assert_sum_close(terms.sum(axis=0), 0.0, terms, axis=0)
    assert_sum_close(np.ones(terms.shape[0]) @ terms, 0.0, terms, axis=0)
    # -1.43e-14 is what OpenBLAS's SkylakeX/SapphireRapids kernels return: within the tolerance
    assert_sum_close(-1.432153309265818e-14, 0.0, terms[:, 0])
    # one texel's weight off by one part in a million is a bug, and is caught
    wrong = terms.copy()
    wrong[100] *= 1 + 1e-6
    with pytest.raises(AssertionError, match="float64 sum"):
        assert_sum_close(wrong.sum(axis=0), 0.0, terms, axis=0)


def test_sum_tolerance_counts_only_the_summed_axes():
    terms = np.ones((4, 25))
    np.testing.assert_allclose(sum_atol(terms, axis=1), 8 * 5 * EPS64 * 25)
    np.testing.assert_allclose(sum_atol(terms, axis=(0, 1)), 8 * 10 * EPS64 * 100)
    assert sum_atol(terms) == sum_atol(terms, axis=(0, 1))


def test_float64_closeness_is_a_few_roundings_at_the_data_scale():
    x = np.linspace(0.1, 10.0, 50)
    assert_float64_close(np.sqrt(x) ** 2, x, ulps=4)  # two roundings
    with pytest.raises(AssertionError, match="float64"):
        assert_float64_close(x * (1 + 1e-13), x, ulps=16)  # 450 ulps
    # near zero the error is judged at the magnitude of the data, not relative to ~0
    values = np.array([1.0, 1e-17])
    assert_float64_close(values, [1.0, 0.0], ulps=1)
    with pytest.raises(AssertionError):
        assert_float64_close(values, [1.0, 0.0], ulps=1, scale=1e-20)
    with pytest.raises(AssertionError):
        assert_float64_close([np.nan], [1.0], ulps=1e6)


def test_float32_closeness_accepts_float32_rounding_and_rejects_1e_5():
    values = np.geomspace(1e-3, 1e3, 200)
    assert_float32_close(values.astype(np.float32), values, ulps=0.5)  # round to nearest: half an ulp
    assert 1e-5 > 64 * EPS32  # a 1e-5 relative error is a bug at any ulps a test would name
    with pytest.raises(AssertionError, match="float32"):
        assert_float32_close(values * (1 + 1e-5), values, ulps=64)
    # a dark pixel of a frame whose brightest value is 2: judged at 2, so float32 noise passes
    frame = np.array([2.0, 1e-6])
    assert_float32_close(frame + [0.0, 1e-7], frame, ulps=1)
    with pytest.raises(AssertionError):
        assert_float32_close(frame + [0.0, 1e-5], frame, ulps=4)


def _approx_calls_without_abs(source):
    """(line, rel) of pytest.approx(..., rel=r) calls with a literal r < 1e-9 and no abs=."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Call):
            continue
        name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", None)
        keywords = {keyword.arg: keyword.value for keyword in node.keywords}
        if name != "approx" or "rel" not in keywords or "abs" in keywords:
            continue
        try:
            rel = float(ast.literal_eval(keywords["rel"]))
        except ValueError:
            continue
        if rel < 1e-9:
            found.append((node.lineno, rel))
    return found


def test_the_guard_finds_a_tight_approx_without_abs():
    source = "import pytest\nassert x == pytest.approx(1.0, rel=1e-14)\nassert y == pytest.approx(1.0, rel=1e-3)\n"
    assert _approx_calls_without_abs(source) == [(2, 1e-14)]
    assert _approx_calls_without_abs("assert x == pytest.approx(1.0, rel=1e-14, abs=0)\n") == []


def test_no_test_uses_a_tight_approx_rel_without_abs():
    # pytest.approx adds abs=1e-12: rel < 1e-9 without abs= claims more than it checks (policy rule 5)
    offenders = {}
    for path in sorted(TESTS.rglob("*.py")):
        if "node_modules" not in path.parts:
            found = _approx_calls_without_abs(path.read_text(encoding="utf-8"))
            if found:
                offenders[str(path.relative_to(TESTS))] = found
    assert not offenders, f"give abs= (or use tests/_tolerance.py): {offenders}"
