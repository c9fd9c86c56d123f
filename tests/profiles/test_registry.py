"""Registered profiles and the JSON files users keep their own in."""

import json

import numpy as np
import pytest

import dermis
from dermis.profiles import (
    REGISTRY,
    Burley,
    Dipole,
    GaussianSum,
    Tabulated,
    from_dict,
    load_profile,
    save_profile,
)

EXAMPLES = [
    GaussianSum([0.01, 0.5], [[0.2, 0.3, 0.4], [0.6, 0.5, 0.1]], name="mine"),
    Burley([0.9, 0.5, 0.3], [1.0, 0.4, 0.25], name="b"),
    Dipole([0.02, 0.1, 0.3], [1.0, 1.2, 1.5], [1.3, 1.35, 1.4], name="d"),
    Tabulated(
        [0.0, 0.5, 1.0, 2.0, 4.0], np.outer(np.exp(-np.array([0.0, 0.5, 1.0, 2.0, 4.0])), [0.05, 0.04, 0.03]), name="t"
    ),
]


@pytest.mark.parametrize("item", EXAMPLES, ids=lambda p: p.kind)
def test_json_round_trip_every_family(tmp_path, item):
    path = save_profile(item, tmp_path / f"{item.kind}.json")
    data = json.loads(path.read_text())
    assert data["format"] == "dermis-profile" and data["kind"] == item.kind
    again = dermis.profile(str(path))
    assert type(again) is type(item) and again.name == item.name
    r = np.linspace(0.0, 3.0, 31)
    np.testing.assert_array_equal(again.reflectance(r), item.reflectance(r))
    np.testing.assert_array_equal(again.total_reflectance(), item.total_reflectance())


def test_saved_files_are_byte_identical(tmp_path):
    a = save_profile(EXAMPLES[2], tmp_path / "a.json").read_bytes()
    b = save_profile(EXAMPLES[2], tmp_path / "b.json").read_bytes()
    assert a == b


def test_registry_names():
    assert {"dEon2007", "burley-hdrp", "burley-ue4", "jensen-skin1", "jensen-skin2"} <= set(REGISTRY)
    for name in REGISTRY:
        assert dermis.profile(name).name == name


def test_burley_from_mean_free_path_dict():
    item = from_dict(
        {"kind": "burley", "albedo_rgb": [0.8] * 3, "mean_free_path_mm": [2.1] * 3, "fit": "searchlight-diffuse-mfp"}
    )
    np.testing.assert_allclose(item.shape_distance, 2.0)


@pytest.mark.parametrize(
    "text, message",
    [
        ("{not json", "malformed"),
        ("[1, 2]", "JSON object"),
        ('{"kind": "spline"}', "unknown profile kind"),
        ('{"kind": "gaussian_sum", "variances_mm2": [1.0]}', "missing field"),
        ('{"kind": "gaussian_sum", "variances_mm2": [-1.0], "weights_rgb": [[1, 1, 1]]}', "variances"),
        ('{"kind": "burley", "albedo_rgb": [2, 2, 2], "shape_distance_mm": [1, 1, 1]}', "albedo"),
        ('{"kind": "dipole", "sigma_a_per_mm": [0.1, 0.1, 0.1], "sigma_s_prime_per_mm": [1, 1, 1], "eta": 0}', "eta"),
        ('{"kind": "dipole", "sigma_a_per_mm": "x", "sigma_s_prime_per_mm": [1, 1, 1]}', "sigma_a"),
        ('{"kind": "tabulated", "radius_mm": [0, 1], "reflectance_rgb_per_mm2": [[0, 0, 0], [0, 0, 0]]}', "rows"),
        ('{"format": "other", "kind": "burley"}', "not a dermis profile"),
        ('{"format": "dermis-profile", "version": 99, "kind": "burley"}', "newer"),
        ('{"format": "dermis-profile", "version": "1", "kind": "burley"}', "positive integer"),
    ],
)
def test_malformed_files_raise(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(dermis.DermisError, match=message):
        load_profile(path)


def test_unknown_name_and_missing_file(tmp_path):
    with pytest.raises(dermis.DermisError, match="unknown profile"):
        dermis.profile("no-such-profile")
    with pytest.raises(dermis.DermisError, match="not found"):
        dermis.profile(str(tmp_path / "missing.json"))


def test_a_profile_passes_through():
    item = EXAMPLES[0]
    assert dermis.profile(item) is item
