"""Built-in meshes, per-vertex curvature, and glTF/OBJ loading through trimesh."""

from __future__ import annotations

import numpy as np
import pytest

from dermis.errors import DermisError
from dermis.render.curvature import vertex_curvature
from dermis.render.meshes import load_mesh_file, plane_mesh, slab_mesh, sphere_mesh


def _winding_agrees_with_normals(mesh) -> float:
    p = mesh.positions[mesh.indices]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    area = np.linalg.norm(face, axis=1)
    keep = area > 1e-9
    return float(np.mean(np.einsum("ij,ij->i", face[keep], mesh.normals[mesh.indices].sum(1)[keep]) > 0))


def test_vertex_curvature_of_a_sphere_is_one_over_radius():
    for radius in (2.0, 5.0):
        sphere = sphere_mesh(radius, 48, 24)
        estimated = vertex_curvature(sphere.positions, sphere.normals, sphere.indices)
        np.testing.assert_allclose(estimated, 1.0 / radius, rtol=1e-4)


def test_vertex_curvature_of_a_plane_is_zero_and_scales_inversely():
    plane = plane_mesh(10.0, 10.0, 4)
    assert np.all(vertex_curvature(plane.positions, plane.normals, plane.indices) == 0.0)
    slab = slab_mesh(20.0, 10.0, 2.0, bend_radius=10.0, divisions=16)
    small = vertex_curvature(slab.positions, slab.normals, slab.indices)
    large = vertex_curvature(slab.positions * 3.0, slab.normals, slab.indices)
    np.testing.assert_allclose(large, small / 3.0, rtol=1e-5)


def test_meshes_wind_counter_clockwise_outwards():
    for mesh in (sphere_mesh(), plane_mesh(4.0, 4.0), slab_mesh(30.0, 24.0, (1.5, 6.0), 25.0)):
        assert _winding_agrees_with_normals(mesh) == 1.0
    slab = slab_mesh(30.0, 24.0, 2.0, divisions=8)
    p = slab.positions[slab.indices]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.all(np.einsum("ij,ij->i", face, p.mean(1)) > 0), "the closed slab's faces point outwards"


def test_flat_slab_has_its_thickness():
    slab = slab_mesh(10.0, 10.0, 2.5, divisions=4)
    z = slab.positions[:, 2]
    assert z.max() - z.min() == pytest.approx(2.5)


@pytest.mark.parametrize("suffix", [".obj", ".glb"])
def test_mesh_files_load_in_mm(tmp_path, suffix):
    import trimesh

    source = trimesh.creation.icosphere(subdivisions=2, radius=0.01 if suffix == ".glb" else 10.0)
    path = tmp_path / f"ball{suffix}"
    source.export(path)
    meshes = load_mesh_file(path)
    assert len(meshes) == 1
    radius = np.linalg.norm(meshes[0].positions, axis=1)
    np.testing.assert_allclose(radius, 10.0, rtol=1e-5)  # glTF metres become mm
    assert np.all(meshes[0].curvature > 0.05) and np.all(meshes[0].curvature < 0.15)


def test_textured_glb_brings_its_albedo_map(tmp_path):
    import trimesh
    from PIL import Image

    source = trimesh.creation.box(extents=(0.02, 0.02, 0.02))
    uv = np.random.default_rng(0).random((len(source.vertices), 2))
    texture = Image.fromarray(np.full((4, 4, 3), 188, np.uint8))
    source.visual = trimesh.visual.TextureVisuals(
        uv=uv, material=trimesh.visual.material.PBRMaterial(baseColorTexture=texture)
    )
    path = tmp_path / "box.glb"
    source.export(path)
    mesh = load_mesh_file(path)[0]
    assert mesh.albedo_map is not None
    # 188/255 sRGB decodes to 0.5029 linear (IEC 61966-2-1).
    np.testing.assert_allclose(mesh.albedo_map, 0.5029, atol=5e-4)


def test_mesh_file_errors(tmp_path):
    with pytest.raises(DermisError, match="not found"):
        load_mesh_file(tmp_path / "missing.obj")
    with pytest.raises(DermisError, match=".gltf, .glb or .obj"):
        load_mesh_file(tmp_path / "mesh.fbx")
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"not a glb file")
    with pytest.raises(DermisError, match="cannot read"):
        load_mesh_file(broken)


def test_a_mesh_file_renders_as_a_scene(renderer, tmp_path):
    import trimesh

    from dermis.render import render_scene

    path = tmp_path / "ball.obj"
    trimesh.creation.icosphere(subdivisions=3, radius=6.0).export(path)
    result = render_scene(path, mode="preintegrated", size=48, aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    assert 0.2 < skin.mean() < 0.9, "the framing camera sees the whole mesh"
    assert result.linear[skin].max() > 0.1


def test_normal_map_tilts_the_detail_normal_only(renderer, tmp_path):
    """A constant tangent-space normal (sin a, 0, cos a) on a quad whose u runs along +x tilts the
    detail normal by a towards +x; the blurred normal stays the geometric one."""
    import trimesh
    from PIL import Image

    from dermis.render import render_scene

    angle = np.radians(30.0)
    encoded = np.round((np.array([np.sin(angle), 0.0, np.cos(angle)]) * 0.5 + 0.5) * 255).astype(np.uint8)
    texture = Image.fromarray(np.broadcast_to(encoded, (4, 4, 3)).copy())
    vertices = np.array([[-0.01, -0.01, 0.0], [0.01, -0.01, 0.0], [0.01, 0.01, 0.0], [-0.01, 0.01, 0.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    material = trimesh.visual.material.PBRMaterial(normalTexture=texture)
    quad = trimesh.Trimesh(
        vertices, faces, visual=trimesh.visual.TextureVisuals(uv=uv, material=material), process=False
    )
    path = tmp_path / "quad.glb"
    quad.export(path)
    result = render_scene(path, mode="lambert", size=32, aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    assert skin.sum() > 100
    decoded = (encoded / 255.0) * 2.0 - 1.0
    expected = decoded / np.linalg.norm(decoded)
    np.testing.assert_allclose(
        result.aovs["normal"][..., :3][skin], np.broadcast_to(expected, (skin.sum(), 3)), atol=2e-3
    )
    np.testing.assert_allclose(
        result.aovs["blurred"][..., :3][skin], np.broadcast_to([0.0, 0.0, 1.0], (skin.sum(), 3)), atol=1e-5
    )


def test_scene_file_places_a_mesh_relative_to_itself(renderer, tmp_path):
    import trimesh

    from dermis.render import render_scene

    trimesh.creation.icosphere(subdivisions=3, radius=1.0).export(tmp_path / "unit.obj")
    (tmp_path / "scene.toml").write_text(
        "[camera]\nposition = [0.0, 0.0, 60.0]\nfov_y = 20.0\n"
        "[[lights]]\ntype = 'directional'\ndirection = [0.0, 0.0, -1.0]\n"
        "[[objects]]\nmesh = 'unit.obj'\nscale = 5.0\nposition = [2.0, 0.0, 0.0]\n"
    )
    result = render_scene(tmp_path / "scene.toml", mode="lambert", size=64, aovs=True)
    skin = np.abs(result.aovs["albedo"][..., 3] - 1.0) < 0.5
    position = result.aovs["position"][..., :3][skin]
    radius = np.linalg.norm(position - [2.0, 0.0, 0.0], axis=1)
    assert np.all(np.abs(radius - 5.0) < 0.1), "scaled by 5 and moved by 2 mm along x"
