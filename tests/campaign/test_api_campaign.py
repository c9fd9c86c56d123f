"""API half of the bad-input campaign (see cases.py): every misuse raises DermisError."""

from __future__ import annotations

import warnings

import pytest

from dermis import DermisError

from .cases import api_cases, api_families, call

CASES = api_cases()


@pytest.mark.parametrize(("family", "overrides"), [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_misuse_raises_dermis_error(family, overrides, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # relative paths a case names stay inside its own folder
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a NumPy warning on the way to the error is a defect too
        with pytest.raises(DermisError) as caught:
            call(family, overrides)
    message = str(caught.value)
    assert message and "\n" not in message, "the message must be one line that says what to change"
    assert len(message) < 600


@pytest.mark.parametrize("family", api_families(), ids=[family.name for family in api_families()])
def test_valid_baseline_succeeds(family, tmp_path, monkeypatch):
    # Each case changes one argument of this call, so the call itself must be accepted.
    monkeypatch.chdir(tmp_path)
    call(family, {})


def test_campaign_is_large_and_unique():
    names = [case[0] for case in CASES]
    assert len(names) == len(set(names))
    assert len(names) >= 300
