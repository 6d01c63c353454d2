"""The preview renderer's Python API: what it accepts, what it returns, and
how it refuses bad input. Agreement with Workbench is tests/test_preview_mesh.py's."""

import errno
import re

import matcap_native
import mathutils
import numpy as np
import pytest


def _sphere(rings=24, segments=48):
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    positions = np.stack([np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)], axis=-1).reshape(-1, 3)
    row = segments + 1
    a = (np.arange(rings)[:, None] * row + np.arange(segments)[None, :]).ravel()
    b = a + row
    indices = np.concatenate([np.stack([a, b, b + 1], -1), np.stack([a, b + 1, a + 1], -1)])
    return positions.astype(np.float32), positions.astype(np.float32), indices.astype(np.uint32)


@pytest.fixture(scope="module")
def matcap():
    return matcap_native.bake({"size": 64})


@pytest.fixture(scope="module")
def camera():
    return matcap_native.frame(matcap_native.Mesh(*_sphere()), (48, 32))


def test_a_mesh_from_arrays_keeps_them_and_computes_missing_normals():
    positions, normals, indices = _sphere()
    mesh = matcap_native.Mesh(positions, normals, indices)
    assert mesh.positions.shape == positions.shape and mesh.positions.dtype == np.float32
    assert mesh.indices.dtype == np.uint32 and np.array_equal(mesh.indices, indices)
    computed = matcap_native.Mesh(positions.astype(np.float64), None, indices.astype(np.int64))
    # Area-weighted normals of a fine sphere point outwards, within its facets' error.
    away_from_poles = np.abs(positions[:, 2]) < 0.9
    assert np.all((computed.normals * positions).sum(-1)[away_from_poles] > 0.99)
    assert "vertices" in repr(mesh)


@pytest.mark.parametrize(
    "change, field",
    [
        (lambda p, n, i: (p, n, i - 1), "mesh.indices[0]"),  # a negative index
        (lambda p, n, i: (p, n, i + 10_000), "mesh.indices[0]"),
        (lambda p, n, i: (np.where(np.arange(len(p))[:, None] == 3, np.nan, p), n, i), "mesh.positions[3]"),
        (lambda p, n, i: (p[:, :2], n, i), "mesh.positions"),
        (lambda p, n, i: (p, n[:5], i), "mesh.normals"),
        (lambda p, n, i: (p, n, "not indices"), "mesh.indices"),
    ],
)
def test_bad_mesh_arrays_are_refused_by_name(change, field):
    with pytest.raises(ValueError, match="^" + re.escape(field)):
        matcap_native.Mesh(*change(*_sphere()))


def test_render_preview_draws_every_kind_of_mesh_argument_the_same(matcap, camera):
    view, projection = camera
    arrays = _sphere()
    mesh = matcap_native.Mesh(*arrays)
    images = [
        matcap_native.render_preview(m, matcap, view, projection, size=(48, 32))
        for m in (mesh, arrays, {"mesh": mesh}, [mesh], [{"mesh": arrays, "matrix": np.eye(4)}])
    ]
    assert images[0].shape == (32, 48, 4) and images[0].dtype == np.float32
    for image in images[1:]:
        assert np.array_equal(image, images[0])
    # The framed sphere covers the middle and leaves the corners to the background.
    assert images[0][16, 24, 3] == 1.0 and np.allclose(images[0][0, 0], [0.05, 0.05, 0.05, 1.0])


def test_blender_matrices_colours_flat_shading_and_supersampling(matcap, camera):
    view, projection = camera
    mesh = matcap_native.Mesh(*_sphere())
    as_blender = [mathutils.Matrix(view.tolist()), mathutils.Matrix(projection.tolist())]
    plain = matcap_native.render_preview(mesh, matcap, view, projection, size=(48, 32))
    assert np.array_equal(matcap_native.render_preview(mesh, matcap, *as_blender, size=(48, 32)), plain)
    # The diffuse pass takes the base colour; the specular is added untinted.
    tinted = [
        matcap_native.render_preview({"mesh": mesh, "base_color": c}, matcap, view, projection, size=(48, 32))
        for c in ((1, 0, 0), (0, 0, 0))
    ]
    covered = matcap_native.render_preview(mesh, matcap, view, projection, size=(48, 32), background=(0, 0, 0, 0))
    diffuse_in_red = (tinted[0] - tinted[1])[covered[..., 3] == 1.0]
    assert np.all(diffuse_in_red[:, 0] > 0) and np.allclose(diffuse_in_red[:, 1:3], 0.0)
    flat = matcap_native.render_preview({"mesh": mesh, "shading": "flat"}, matcap, view, projection, size=(48, 32))
    assert not np.array_equal(flat, plain)
    # Supersampled over a transparent background, the silhouette's pixels are partly covered.
    clear = dict(size=(48, 32), background=(0, 0, 0, 0))
    hard = matcap_native.render_preview(mesh, matcap, view, projection, **clear)[..., 3]
    soft = matcap_native.render_preview(mesh, matcap, view, projection, samples=4, **clear)[..., 3]
    assert set(np.unique(hard)) == {0.0, 1.0}
    assert np.count_nonzero((soft > 0) & (soft < 1)) > 20


def test_frame_looks_from_the_direction_given():
    positions, normals, indices = _sphere()
    mesh = matcap_native.Mesh(positions + np.float32([5.0, 0.0, 0.0]), normals, indices)
    view, projection = matcap_native.frame(mesh, (64, 64), direction=(0.0, 0.0, 1.0))
    assert view.shape == (4, 4) and projection.shape == (4, 4)
    # From above: the sphere's centre on the view axis, the camera above it.
    centre = view @ np.array([5.0, 0.0, 0.0, 1.0])
    assert abs(centre[0]) < 1e-4 and abs(centre[1]) < 1e-4 and centre[2] < -1.0
    with pytest.raises(ValueError, match="^direction"):
        matcap_native.frame(mesh, (64, 64), direction=(0.0, 0.0, 0.0))


def test_bad_arguments_are_refused_by_name(matcap, camera, tmp_path):
    view, projection = camera
    mesh = matcap_native.Mesh(*_sphere())

    def refused(field, **change):
        arguments = dict(meshes=mesh, matcap=matcap, view=view, projection=projection, size=(8, 8)) | change
        with pytest.raises(ValueError, match=f"^{field}"):
            matcap_native.render_preview(**arguments)

    refused("view", view=np.zeros((4, 4)))
    refused("projection", projection=np.full((4, 4), np.inf))
    refused("view", view=np.eye(3))
    refused(r"size\[0\]", size=(0, 8))
    refused(r"size\[1\]", size=(8, 16385))
    refused("samples", samples=9)
    refused("background", background=(0, 0, 0, 2))
    refused("base_color", base_color=(-1, 0, 0))
    refused(r"meshes\[0\]\.colour", meshes={"mesh": mesh, "colour": (1, 0, 0)})
    refused(r"meshes\[0\]\.shading", meshes={"mesh": mesh, "shading": "faceted"})
    refused(r"meshes\[0\]\.matrix", meshes={"mesh": mesh, "matrix": np.zeros((4, 4))})
    refused(r"meshes\[1\]\.base_color", meshes=[mesh, {"mesh": mesh, "base_color": (0, -2, 0)}])
    refused("meshes", meshes="a mesh")
    refused("matcap", matcap=42)
    refused("workbench", workbench="4.3")
    not_an_image = tmp_path / "matcap.png"
    not_an_image.write_text("hello")
    with pytest.raises(OSError, match="matcap.png"):
        matcap_native.render_preview(mesh, str(not_an_image), view, projection, size=(8, 8))
    with pytest.raises(FileNotFoundError) as missing:
        matcap_native.render_preview(mesh, str(tmp_path / "none.exr"), view, projection, size=(8, 8))
    assert missing.value.errno == errno.ENOENT


def test_an_empty_mesh_and_no_meshes_render_the_background(matcap, camera):
    view, projection = camera
    empty = matcap_native.Mesh(np.zeros((0, 3)), None, np.zeros((0, 3)))
    for meshes in (empty, []):
        image = matcap_native.render_preview(meshes, matcap, view, projection, size=(5, 4), background=(1, 0, 0, 0.5))
        assert np.allclose(image, [1.0, 0.0, 0.0, 0.5])


def test_contact_sheet_lays_out_one_cell_per_matcap(matcap, tmp_path):
    mesh = matcap_native.Mesh(*_sphere())
    path = tmp_path / "glossy.exr"
    matcap_native.bake({"size": 64, "material": {"shininess": 200, "ks": 1}}).save(path, "exr2")
    sheet = matcap_native.contact_sheet(mesh, [matcap, str(path), matcap], cell=(40, 32), background=(0, 0, 0, 1))
    # Two columns of two rows: 32-pixel pictures over 12-pixel label strips.
    assert sheet.shape == (88, 80, 4) and sheet.dtype == np.float32
    assert np.array_equal(sheet[:32, :40], matcap_native.render_preview(
        mesh, matcap, *matcap_native.frame(mesh, (40, 32)), size=(40, 32), background=(0, 0, 0, 1)))
    assert sheet[32:44, :40, 0].max() > 0.3, "a label under the first cell"
    assert np.all(sheet[44:, 40:] == [0, 0, 0, 1]), "the fourth cell is empty"
    labelled = matcap_native.contact_sheet(mesh, [matcap], labels=["mine"], cell=(40, 32), columns=1)
    assert labelled.shape == (44, 40, 4)
    with pytest.raises(ValueError, match="^labels"):
        matcap_native.contact_sheet(mesh, [matcap], labels=["a", "b"])
    with pytest.raises(ValueError, match="^view"):
        matcap_native.contact_sheet(mesh, [matcap], view=np.eye(4))
    with pytest.raises(ValueError, match="^matcaps"):
        matcap_native.contact_sheet(mesh, [])
    with pytest.raises(ValueError, match="^workbench"):
        matcap_native.contact_sheet(mesh, [matcap], workbench="5")
    # 4.2's cells are 4.2's pictures.
    lts = matcap_native.contact_sheet(mesh, [matcap], cell=(40, 32), columns=1, workbench="4.2")
    assert np.array_equal(lts[:32], matcap_native.render_preview(
        mesh, matcap, *matcap_native.frame(mesh, (40, 32)), size=(40, 32), workbench="4.2"))
    assert not np.array_equal(lts[:32], labelled[:32])
    with pytest.raises(FileNotFoundError):
        matcap_native.contact_sheet(mesh, [str(tmp_path / "none.exr")])
