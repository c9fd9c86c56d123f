"""Every shader of the library compiles as GLSL 330 core and GLSL ES 3.00, and the HLSL port as
HLSL, with glslangValidator; the generated parts of the sources are checked as text."""

from __future__ import annotations

import subprocess

import pytest

from _tools import tool
from dermis.errors import DermisError
from dermis.render.pipeline import MODE_SURFACES
from dermis.shaders.material import (
    MATERIAL_PARAMETERS,
    material_uniform_block,
    material_values,
)
from dermis.shaders.source import (
    assemble,
    assemble_hlsl,
    hlsl_names,
    read_shader,
    resolve_includes,
    shader_names,
)

#: Slot fillings each program is compiled with (every value each slot takes in the pipeline).
_PROGRAM_VARIANTS = {
    "lighting.frag": [
        ({"TRANSLUCENCY": t, "PENUMBRA": p}, {"SKIN_SURFACE": s})
        for s in sorted(set(MODE_SURFACES.values()))
        for t in (0, 1)
        for p in (0, 1)
    ],
    "lighting_indirect.frag": [
        ({"PROBE_MODE": 0}, {"PROBE_SH": ""}),
        ({"PROBE_MODE": 1}, {"PROBE_SH": "common_sh.glsl"}),
        ({"PROBE_MODE": 2}, {"PROBE_SH": "common_sh.glsl"}),
    ],
    "gbuffer.frag": [({"CURVATURE_FROM_DERIVATIVES": c}, {}) for c in (0, 1)],
    "post_sss_separable.frag": [({"SSSS_SURFACE_WEIGHTS": w}, {}) for w in (0, 1)],
}


def _validate(source: str, stage: str, tmp_path, hlsl: bool = False) -> None:
    path = tmp_path / f"shader.{stage}"
    path.write_text(source, encoding="utf-8")
    command = [tool("glslangValidator"), "-S", stage, str(path)]
    if hlsl:
        command[1:1] = ["-D", "-V", "-e", "main", "-o", str(tmp_path / "shader.spv")]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, f"{' '.join(command)}\n{completed.stdout}\n{completed.stderr}\n{source}"


def _units():
    for name in shader_names():
        if name in _PROGRAM_VARIANTS:
            for defines, slots in _PROGRAM_VARIANTS[name]:
                yield name, defines, slots
        else:
            yield name, {}, {}


@pytest.mark.parametrize("target", ["330", "es300"])
def test_every_glsl_file_compiles(target, tmp_path):
    compiled = 0
    for name, defines, slots in _units():
        library = name.endswith(".glsl")
        stage = "vert" if name.endswith(".vert") else "frag"
        _validate(assemble(name, target, defines, slots, stub_main=library), stage, tmp_path)
        compiled += 1
    assert compiled >= 20


def test_every_hlsl_file_compiles(tmp_path):
    names = hlsl_names()
    assert {"surface_lambert.hlsl", "surface_preintegrated.hlsl", "common_translucency.hlsl"} <= set(names)
    for name in names:
        _validate(assemble_hlsl(name, stub_main=True), "frag", tmp_path, hlsl=True)


def test_validator_rejects_a_broken_shader(tmp_path):
    """The compile tests can fail: a type error is reported."""
    with pytest.raises(AssertionError):
        _validate("#version 330 core\nout vec4 c;\nvoid main() { c = vec3(1.0); }\n", "frag", tmp_path)


def test_every_surface_file_has_the_shared_entry_point():
    for name in sorted(set(MODE_SURFACES.values())):
        text = resolve_includes(f'#include "{name}"\n')
        assert "vec3 skin_diffuse(SkinSurface s, SkinLight l)" in text, name


def test_every_file_opens_with_a_header_comment():
    for name in shader_names():
        if name == "common_sh.glsl":
            continue
        assert read_shader(name).startswith(f"// {name}:"), name
    for name in hlsl_names():
        assert read_shader(name, "hlsl").startswith(f"// {name}:"), name


def test_material_block_is_generated_from_the_declaration():
    block = material_uniform_block()
    for parameter in MATERIAL_PARAMETERS:
        assert f"uniform {parameter.glsl_type} u_{parameter.name};" in block
    assert block in assemble("lighting.frag", slots={"SKIN_SURFACE": "surface_lambert.glsl"})


def test_es_header_declares_precision():
    source = assemble("surface_lambert.glsl", "es300")
    assert source.startswith("#version 300 es\nprecision highp float;")
    assert assemble("surface_lambert.glsl", "330").startswith("#version 330 core\n")


def test_unfilled_slot_is_an_error():
    with pytest.raises(DermisError, match="SKIN_SURFACE"):
        assemble("lighting.frag")


def test_material_values_are_checked():
    assert material_values({"roughness": 0.5})["roughness"] == (0.5,)
    assert material_values({"normal_blur": 0.5})["normal_blur"] == (0.5, 0.5, 0.5)
    with pytest.raises(DermisError, match="unknown material parameter"):
        material_values({"shininess": 1.0})
    with pytest.raises(DermisError, match=r"\[0.05, 1\]"):
        material_values({"roughness": 2.0})
    with pytest.raises(DermisError, match="takes 3"):
        material_values({"normal_blur": [1.0, 2.0]})
