"""The format registry the CLI lists and ``--format`` maps onto."""

import pytest

import dermis
from dermis.errors import DermisError
from dermis.io import CLI_FORMATS, find_format, list_formats


def test_every_cli_choice_resolves():
    kinds = {name: find_format(name).kind for name in CLI_FORMATS}
    assert set(CLI_FORMATS) == {"exr", "png16", "png8", "ktx2", "dds", "npy", "json", "glsl", "hlsl"}
    assert kinds["json"] == "table" and kinds["glsl"] == kinds["hlsl"] == "shader"
    assert all(kinds[name] == "texture" for name in ("exr", "png16", "png8", "ktx2", "dds", "npy"))


def test_registry_entries():
    formats = list_formats()
    names = [fmt.name for fmt in formats]
    assert len(names) == len(set(names))
    assert {
        "exr-half",
        "exr-float",
        "png16",
        "png8",
        "ktx2-half",
        "ktx2-float",
        "dds-half",
        "dds-float",
        "npy",
        "json",
        "glsl",
        "hlsl",
    } == set(names)
    for fmt in formats:
        assert fmt.extension.startswith(".") and fmt.description


def test_aliases_pick_the_documented_defaults():
    assert find_format("exr").name == "exr-float"
    assert find_format("KTX2").name == "ktx2-half"
    assert find_format("dds").name == "dds-half"
    assert find_format("png").name == "png16"


def test_unknown_name_lists_the_choices():
    with pytest.raises(DermisError, match="unknown format 'webp'; choose one of exr-float"):
        find_format("webp")


def test_top_level_lazy_attributes():
    assert dermis.write_texture is dermis.io.write_texture
    assert dermis.read_texture is dermis.io.read_texture
