"""tools/peer_bench.py without a browser or three.js: the peer's page gets exactly vkhatch's
teapot triangles, camera and lights, and the page server hands out nothing but the page, its
data and the three package's files (docs/benchmarks.md, Peer comparison)."""

from __future__ import annotations

import sys
import urllib.error
import urllib.request

import numpy as np
import pytest
from conftest import TESTS

from vkhatch import load_mesh
from vkhatch.model.camera import fit_camera

sys.path.insert(0, str(TESTS.parent / "tools"))
import peer_bench  # noqa: E402

SIZE = (1920, 1080)


def decode(setup: dict, buffer: bytes) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The page's reading of the buffer (positions, normals, indices), in NumPy."""
    v, n = setup["vertices"], setup["indices"]
    assert len(buffer) == 24 * v + 4 * n
    positions = np.frombuffer(buffer, np.float32, 3 * v).reshape(v, 3)
    normals = np.frombuffer(buffer, np.float32, 3 * v, offset=12 * v).reshape(v, 3)
    return positions, normals, np.frombuffer(buffer, np.uint32, n, offset=24 * v)


def test_the_peer_draws_vkhatchs_triangles_from_its_camera_under_its_lights():
    mesh = load_mesh(None)
    camera = fit_camera(mesh, SIZE[0] / SIZE[1])
    setup, buffer = peer_bench.peer_setup(mesh, camera, SIZE)
    positions, normals, indices = decode(setup, buffer)
    # Corner by corner, the triangle soup vkhatch rasterizes: same triangles, same order.
    assert len(indices) == 3 * mesh.face_count and indices.max() < len(positions)
    np.testing.assert_array_equal(positions[indices], mesh.world_positions.astype(np.float32))
    np.testing.assert_array_equal(normals[indices], mesh.vertices[:, 3:6])
    assert setup["size"] == list(SIZE)
    assert setup["camera"] == {"eye": list(camera.eye), "target": list(camera.target), "up": list(camera.up),
                               "fov_y_deg": camera.fov_y_deg, "near": camera.near, "far": camera.far}  # fmt: skip
    # ToonShaderHatching dots the light with view-space normals: each light reaches the page
    # as a unit vector in view space, which the camera's rotation turns back into its direction.
    rotation = camera.view_matrix()[:3, :3]
    assert len(setup["lights"]) == len(peer_bench.LIGHTS) == 2
    for sent, light in zip(setup["lights"], peer_bench.LIGHTS, strict=True):
        np.testing.assert_allclose(rotation.T @ np.asarray(sent), light.direction, atol=1e-12)


def fetch(url: str) -> bytes:
    with urllib.request.urlopen(url, timeout=10) as reply:
        return reply.read()


def test_the_page_server_serves_the_page_its_data_and_only_the_three_package(tmp_path):
    three = tmp_path / "three"
    (three / "build").mkdir(parents=True)
    (three / "build" / "three.module.js").write_text("export const REVISION = 'test';")
    (tmp_path / "secret.txt").write_text("not to be served")
    setup, buffer = {"size": [4, 2]}, bytes(range(7))
    server = peer_bench.serve(three, setup, buffer)
    base = f"http://127.0.0.1:{server.server_address[1]}"
    try:
        assert b"ToonShaderHatching" in fetch(f"{base}/")
        assert fetch(f"{base}/setup.json") == b'{"size": [4, 2]}'
        assert fetch(f"{base}/teapot.bin") == buffer
        assert fetch(f"{base}/three/build/three.module.js") == b"export const REVISION = 'test';"
        for path in ("/three/../secret.txt", f"/three/{tmp_path}/secret.txt", "/three/build/missing.js", "/x"):
            with pytest.raises(urllib.error.HTTPError) as refused:
                fetch(base + path)
            assert refused.value.code == 404, path
    finally:
        server.shutdown()
