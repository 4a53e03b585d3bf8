"""The edge tiles (glsl/edge_tiles.comp, vkhatch/graph/edges.py): where the outline pass may
find an edge, and the near-edge tiles (glsl/near_edge_tiles.comp) the outline pass is
dispatched over. The GPU's tiles match their twins, skipping the others changes no pixel,
most tiles are skipped, a wider outline or a smaller crease angle lists more tiles, and
twins that leave out the diagonal pairs or a ring of tiles are caught."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh
from conftest import DATA
from snapshot_scenes import BY_NAME, use_stored

from vkhatch.io.gbuffer_file import load_gbuffer
from vkhatch.io.mesh_file import load_mesh
from vkhatch.model.presets import PRESETS
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.reference import tiles as tile_twins
from vkhatch.rendering.renderer import Renderer

HATCH = PRESETS["hatch"]  # with outlines
TRANSLATED = np.array([[1.0, 0, 0, 1.2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def assert_matches_twin(renderer: Renderer, twin=tile_twins.edge_tiles) -> None:
    flags, least = renderer.tiles.edge_tiles()
    expected_flags, expected_least = twin(renderer.gbuffer_arrays())
    assert np.array_equal(flags, expected_flags), f"{int((flags != expected_flags).sum())} tiles' boundary flags differ"
    assert np.array_equal(np.isnan(least), np.isnan(expected_least))
    both = ~np.isnan(least)
    assert np.abs(least[both] - expected_least[both]).max(initial=0.0) <= 1e-6  # float32 dot products


@pytest.mark.parametrize("name", ["teapot", "teapot_side", "knot"])
def test_the_edge_tiles_match_their_twin_on_stored_g_buffers(gpu, name):
    scene = BY_NAME[name]
    with Renderer(scene.size, context=gpu, style=HATCH) as renderer:
        use_stored(renderer, load_gbuffer(DATA / f"gbuffer_{scene.name}.npz"))
        renderer.render()
        assert_matches_twin(renderer)


def test_the_edge_tiles_match_their_twin_in_a_scene_of_objects(gpu):
    """Object ids: the border between two objects is a boundary; a box's faces are creases."""
    box = load_mesh(trimesh.creation.box(extents=(1.2, 1.2, 1.2)))
    scene = Scene(objects=(
        SceneObject(load_mesh(None), style="hatch", name="teapot"),
        SceneObject(box, style="ink", name="box", transform=TRANSLATED),
    ))  # fmt: skip
    with Renderer((160, 120), context=gpu) as renderer:
        renderer.set_scene(scene)
        renderer.render()
        assert "object_id" in renderer.gbuffer.images
        assert_matches_twin(renderer)
        flags, _ = renderer.tiles.edge_tiles()
        assert flags.sum() > 0


def test_skipping_the_tiles_without_edges_changes_no_pixel(gpu):
    """The same frame with every tile marked as near an edge (every pixel walks) is the same
    picture, and most of the teapot's tiles are skipped."""
    with Renderer((320, 240), context=gpu, style=dataclasses.replace(HATCH, outline_wobble=0.5)) as renderer:
        renderer.set_mesh(None)
        skipped = renderer.render()
        flags, least = renderer.tiles.edge_tiles()
        covered, _ = tile_twins.classify_tiles(renderer.gbuffer_arrays()["normal"])
        looked_at = flags & tile_twins.COVERED_TILE != 0
        quiet = looked_at & (flags == tile_twins.COVERED_TILE) & ~(least < np.cos(np.radians(60.0)))
        assert quiet.sum() > 0.5 * looked_at.sum()  # most cells hold no edge
        assert renderer.dispatched["outline"] < 0.75 * len(covered)  # the near-edge tiles only
        renderer.tiles.edges.write(np.ones(2 * renderer.tiles.cells, np.uint32))  # boundaries everywhere
        every = renderer.tiles.covered.read(np.uint32, count=4 + len(covered))
        renderer.tiles.near_edge.write(every)  # and every covered tile near one
        renderer.set_lights(renderer.lights)  # a frame of compute passes only: the tiles are kept
        walked = renderer.render()
        assert "classify" not in renderer.timings_ms and renderer.dispatched["outline"] == len(covered)
    assert np.array_equal(skipped, walked)


def test_a_twin_without_the_diagonal_pairs_is_caught(gpu):
    scene = BY_NAME["teapot"]
    with Renderer(scene.size, context=gpu, style=HATCH) as renderer:
        use_stored(renderer, load_gbuffer(DATA / f"gbuffer_{scene.name}.npz"))
        renderer.render()
        with pytest.raises(AssertionError, match="boundary flags differ"):
            assert_matches_twin(renderer, broken_edge_twin)


def broken_edge_twin(arrays, tile=8):
    """The twin with the diagonal pairs left out."""
    return tile_twins.edge_tiles(arrays, tile, directions=tile_twins.FORWARD[:2])


def test_outlines_turned_on_without_rasterizing_find_their_edge_tiles(gpu):
    """A renderer that drew without outlines, then restyled to outlines: the classification
    runs again once (the edge tiles were not kept), and the picture is a fresh renderer's."""
    plain = dataclasses.replace(HATCH, outline=False)
    with Renderer((160, 120), context=gpu, style=plain) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        renderer.set_style(HATCH)
        restyled = renderer.render()
        assert "classify" in renderer.timings_ms and "raster" not in renderer.timings_ms
        renderer.render(light=renderer.lights)
        assert "classify" not in renderer.timings_ms
    with Renderer((160, 120), context=gpu, style=HATCH) as fresh:
        fresh.set_mesh(None)
        assert np.array_equal(restyled, fresh.render())


def test_a_renderer_that_gains_object_ids_finds_object_borders(gpu):
    """The first scene of several objects adds the object ids to the G-buffer: the edge tiles
    are found with them from then on (borders between objects are boundaries)."""
    box = load_mesh(trimesh.creation.box(extents=(1.2, 1.2, 1.2)))
    scene = Scene(objects=(
        SceneObject(load_mesh(None), style="hatch", name="teapot"),
        SceneObject(box, style="hatch", name="box", transform=TRANSLATED),
    ))  # fmt: skip
    with Renderer((160, 120), context=gpu, style=HATCH) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        renderer.set_scene(scene)
        picture = renderer.render()
        assert "object_id" in renderer.gbuffer.images
        assert_matches_twin(renderer)
    with Renderer((160, 120), context=gpu) as fresh:
        fresh.set_scene(scene)
        assert np.array_equal(picture, fresh.render())


def assert_near_edge_matches_twin(renderer: Renderer, twin=tile_twins.near_edge_tiles) -> None:
    flags, least = renderer.tiles.edge_tiles()
    radius, cos_crease = renderer.graph.near_edge
    expected = twin(flags, least, radius, cos_crease)
    found = renderer.tiles.tiles("near_edge")
    assert found == expected, f"{len(found ^ expected)} near-edge tiles differ"


@pytest.mark.parametrize("name", ["teapot", "teapot_side", "knot"])
def test_the_near_edge_tiles_match_their_twin(gpu, name):
    scene = BY_NAME[name]
    with Renderer(scene.size, context=gpu, style=HATCH) as renderer:
        use_stored(renderer, load_gbuffer(DATA / f"gbuffer_{scene.name}.npz"))
        renderer.render()
        assert_near_edge_matches_twin(renderer)
        assert renderer.dispatched["outline"] == len(renderer.tiles.tiles("near_edge"))


def test_a_twin_missing_a_ring_of_near_edge_tiles_is_caught(gpu):
    scene = BY_NAME["teapot"]
    with Renderer(scene.size, context=gpu, style=HATCH) as renderer:
        use_stored(renderer, load_gbuffer(DATA / f"gbuffer_{scene.name}.npz"))
        renderer.render()
        narrower = lambda flags, least, radius, cos: tile_twins.near_edge_tiles(flags, least, radius - 1, cos)  # noqa: E731
        with pytest.raises(AssertionError, match="near-edge tiles differ"):
            assert_near_edge_matches_twin(renderer, narrower)


def test_a_wider_outline_or_a_smaller_crease_angle_lists_more_tiles(gpu):
    """Restyled to lines much wider (a walk reaches farther) or creases at a smaller angle,
    the classification runs again (not the raster pass), the near-edge list grows and
    matches its twin, and the picture is a fresh renderer's."""
    size = (640, 360)
    with Renderer(size, context=gpu, style=HATCH) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        before = renderer.dispatched["outline"]
        for change in ({"outline_width": 40.0}, {"crease_angle": 5.0}):  # walks of 3 tiles, not 1
            style = dataclasses.replace(HATCH, **change)
            restyled = renderer.render(style=style)
            assert "classify" in renderer.timings_ms and "raster" not in renderer.timings_ms, change
            assert renderer.dispatched["outline"] > before, change
            assert_near_edge_matches_twin(renderer)
            with Renderer(size, context=gpu, style=style) as fresh:
                fresh.set_mesh(None)
                assert np.array_equal(restyled, fresh.render()), change
            renderer.render(style=HATCH)
