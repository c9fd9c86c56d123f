"""Tabulated (measured) profiles: CSV parsing, interpolation, exact integrals."""

import numpy as np
import pytest
from scipy.integrate import quad

import dermis
from dermis.profiles import Tabulated
from dermis.profiles.tabulated import parse_csv


def _write(tmp_path, text, name="measured.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


GOOD = """# measured by hand
radius_mm,r,g,b
0.0,0.30,0.50,0.70
0.5,0.10,0.08,0.05
1.0,0.03,0.01,0.0
2.0,0.005,0.0,0.0

3.0,0.001,0.0,0.0
"""


def test_csv_reads_rows_and_name(tmp_path):
    item = Tabulated.from_csv(_write(tmp_path, GOOD))
    assert item.name == "measured"
    np.testing.assert_array_equal(item.radius, [0.0, 0.5, 1.0, 2.0, 3.0])
    np.testing.assert_array_equal(item.values[:, 0], [0.30, 0.10, 0.03, 0.005, 0.001])
    # The table's values are reproduced at its radii; zero beyond the last radius.
    np.testing.assert_allclose(item.reflectance(item.radius), item.values, rtol=1e-14)
    np.testing.assert_array_equal(item.reflectance([3.0001, 10.0]), 0.0)


def test_csv_from_a_spreadsheet(tmp_path):
    # Byte-order mark, CRLF line ends and spaces after the commas, as spreadsheets write them.
    path = tmp_path / "excel.csv"
    path.write_bytes(b"\xef\xbb\xbf" + GOOD.replace("\n", "\r\n").replace(",", ", ").encode())
    item = Tabulated.from_csv(path)
    np.testing.assert_array_equal(item.values, Tabulated.from_csv(_write(tmp_path, GOOD)).values)


def test_dermis_profile_accepts_a_csv_path(tmp_path):
    item = dermis.profile(str(_write(tmp_path, GOOD)))
    assert isinstance(item, Tabulated)


def test_log_linear_interpolation_reproduces_exponentials():
    d = np.array([0.8, 0.4, 0.2])
    radius = np.array([0.2, 1.0, 2.5, 4.0, 7.0])
    item = Tabulated(radius, 0.05 * np.exp(-radius[:, None] / d))
    r = np.linspace(0.2, 7.0, 97)
    np.testing.assert_allclose(item.reflectance(r), 0.05 * np.exp(-r[:, None] / d), rtol=1e-12)
    # Held constant between 0 and the first radius.
    np.testing.assert_allclose(item.reflectance(0.05), item.values[0])


def test_linear_where_a_value_is_zero():
    table = 0.01 * np.array([[1, 1, 1], [0.5, 0.5, 0.5], [0.0, 0.2, 0.2], [0, 0.1, 0.1]])
    item = Tabulated([0.0, 1.0, 2.0, 3.0], table)
    assert item.reflectance(1.5)[0] == pytest.approx(0.0025)
    assert item.reflectance(2.5)[0] == 0.0


def test_integrals_are_exact(tmp_path):
    item = Tabulated.from_csv(_write(tmp_path, GOOD))
    for ch in range(3):
        pieces = [
            quad(lambda r, ch=ch: 2 * np.pi * r * item.reflectance(r)[ch], a, b, epsabs=0, epsrel=1e-13)[0]
            for a, b in zip(item.radius[:-1], item.radius[1:], strict=True)
        ]
        # quad converges to epsrel 1e-13 on each linear piece: relative 1e-12 at any magnitude
        assert item.total_reflectance()[ch] == pytest.approx(sum(pieces), rel=1e-12, abs=0)
        inside = quad(
            lambda r, ch=ch: 2 * np.pi * r * item.reflectance(r)[ch], 0.0, 0.7, epsabs=0, epsrel=1e-13, points=[0.5]
        )[0]
        assert item.cdf(0.7)[ch] == pytest.approx(inside / sum(pieces), rel=1e-12, abs=0)
    np.testing.assert_allclose(item.cdf(50.0), 1.0, rtol=1e-15)
    np.testing.assert_allclose(item.transmittance(50.0), 0.0, atol=1e-17)


def test_csv_round_trip(tmp_path):
    item = Tabulated.from_csv(_write(tmp_path, GOOD))
    again = Tabulated.from_csv(_write(tmp_path, item.to_csv(), name="again.csv"))
    np.testing.assert_array_equal(again.radius, item.radius)
    np.testing.assert_array_equal(again.values, item.values)


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "empty"),
        ("radius,r,g,b\n0,1,1,1\n", "header"),
        ("r,g,b\n", "header"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,0.1,0.1,0.1\n", "at least"),
        ("radius_mm,r,g,b\n0,0.1,0.1\n1,0.1,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "line 2"),
        ("radius_mm,r,g,b\n0,0.1,0.1,x\n1,0.1,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "line 2"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,-0.1,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "negative"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,nan,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "finite"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,inf,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "finite"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n2,0.1,0.1,0.1\n1,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "increase"),
        ("radius_mm,r,g,b\n0,0.1,0.1,0.1\n1,0.1,0.1,0.1\n1,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", "increase"),
        ("radius_mm,r,g,b\n-1,0.1,0.1,0.1\n1,0.1,0.1,0.1\n2,0.1,0.1,0.1\n3,0.1,0.1,0.1\n", r"in \[0, 1000\] mm"),
        ("radius_mm,r,g,b\n0,0,0.1,0.1\n1,0,0.1,0.1\n2,0,0.1,0.1\n3,0,0.1,0.1\n", "positive"),
        (
            "radius_mm,r,g,b\n0,9,9,9\n1,9,9,9\n2,9,9,9\n3,9,9,9\n",
            r"total reflectance per channel must lie in \[1e-06, 1.05\]",
        ),
    ],
)
def test_bad_csv_raises_clear_error(tmp_path, text, message):
    with pytest.raises(dermis.DermisError, match=message):
        Tabulated.from_csv(_write(tmp_path, text))


def test_missing_or_binary_csv(tmp_path):
    with pytest.raises(dermis.DermisError, match="not found"):
        Tabulated.from_csv(tmp_path / "none.csv")
    path = tmp_path / "binary.csv"
    path.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(dermis.DermisError, match="binary file"):
        Tabulated.from_csv(path)


def test_parse_csv_returns_arrays():
    radius, values = parse_csv(GOOD)
    assert radius.shape == (5,) and values.shape == (5, 3)


def _mixed_table():
    """An irregular table with exponential and linear segments (zeros in G and B), from r = 0."""
    rng = np.random.default_rng(7)
    radius = np.concatenate([[0.0, 0.004], np.sort(rng.uniform(0.01, 6.0, 40))])
    values = 0.02 * np.exp(-radius[:, None] * np.array([1.0, 3.0, 9.0]) + rng.normal(0.0, 0.3, (radius.size, 3)))
    values[12:15, 1] = 0.0  # linear segments into and out of a zero
    values[25:, 2] = 0.0
    return Tabulated(radius, values)


def _line_by_quad(item, c, channel):
    """2 Int_0^Y R(sqrt(c^2 + y^2)) dy by adaptive quadrature, split where r crosses a table radius."""
    y_edges = np.sqrt(np.clip(item.radius**2 - c**2, 0.0, None))
    y_edges = np.unique(np.concatenate([[0.0], y_edges]))
    total = 0.0
    for lo, hi in zip(y_edges[:-1], y_edges[1:], strict=True):
        value, _ = quad(
            lambda y: item.reflectance(np.hypot(c, y))[channel], lo, hi, epsabs=0.0, epsrel=1e-13, limit=200
        )
        total += value
    return 2.0 * total


@pytest.mark.parametrize(
    "table",
    [
        _mixed_table(),
        Tabulated(np.linspace(0.5, 4.0, 30), 0.01 * np.exp(-np.linspace(0.5, 4.0, 30))[:, None] * [1, 2, 3]),
    ],
)
def test_line_integral_matches_adaptive_quadrature(table):
    # 0 (raised to 1e-12 mm), inside the first radius, on and just past table radii, mid-table,
    # the last radius and beyond it, where the line misses the table and the integral is 0.
    last = table.radius[-1]
    c = np.array(
        [0.0, 1e-7, 0.003, table.radius[5], table.radius[5] * (1 + 1e-9), 0.37, 1.7, 0.999 * last, last, last + 1.0]
    )
    got = table.line_integrated(c)
    for i, distance in enumerate(c):
        expected = [_line_by_quad(table, max(distance, 1e-12), ch) for ch in range(3)]
        np.testing.assert_allclose(got[i], expected, rtol=1e-10, atol=1e-300)
    assert np.all(got[-2:] == 0.0)


def test_line_integral_matches_the_generic_numerics():
    from dermis.profiles import Profile

    table = _mixed_table()
    c = np.concatenate([np.geomspace(1e-9, 7.0, 300), table.radius])
    np.testing.assert_allclose(table.line_integrated(c), Profile.line_integrated(table, c), rtol=1e-10, atol=1e-300)
    assert table.line_integrated(c.reshape(2, -1)).shape == (2, c.size // 2, 3)
