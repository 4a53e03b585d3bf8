"""Generated textures kept on disk between processes (vkhatch.textures.disk_cache): a texture
read back is the one a build makes, bit for bit; a corrupt or unwritable cache costs only a
build; a changed generator or argument never reads another's texture; warnings survive."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

from vkhatch.textures import disk_cache, stroke_lookup, stroke_texture
from vkhatch.textures.stroke_lookup import make_stroke_lookup_texture
from vkhatch.textures.stroke_texture import make_stroke_texture

ARGS = dict(size=64, n_levels=3, stroke_width=2.0, seed=11, max_coverage=0.4)


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty cache folder of this test's, and no texture in memory."""
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(tmp_path))
    stroke_texture._make_cached.cache_clear()
    stroke_lookup._make_cached.cache_clear()
    stroke_lookup._layout_cached.cache_clear()
    yield tmp_path
    stroke_texture._make_cached.cache_clear()
    stroke_lookup._make_cached.cache_clear()
    stroke_lookup._layout_cached.cache_clear()


def fresh(make, **args):
    """A texture built now, the cache off."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(disk_cache.CACHE_ENV, "off")
        stroke_texture._make_cached.cache_clear()
        stroke_lookup._make_cached.cache_clear()
        stroke_lookup._layout_cached.cache_clear()
        texture = make(**args)
    stroke_texture._make_cached.cache_clear()
    stroke_lookup._make_cached.cache_clear()
    stroke_lookup._layout_cached.cache_clear()
    return texture


def forbid_builds(monkeypatch):
    def refuse(self):
        raise AssertionError("built again, although the disk cache holds the texture")

    monkeypatch.setattr(stroke_texture._Builder, "build", refuse)


def test_a_texture_read_back_is_the_built_one_bit_for_bit(cache, monkeypatch):
    expected = fresh(make_stroke_texture, **ARGS)
    first = make_stroke_texture(**ARGS)  # built, written
    assert len(list(cache.glob("stroke-texture-*.npz"))) == 1
    stroke_texture._make_cached.cache_clear()
    forbid_builds(monkeypatch)
    second = make_stroke_texture(**ARGS)  # read from disk
    for texture in (first, second):
        assert all(
            np.array_equal(a, b) and a.dtype == b.dtype for a, b in zip(texture.levels, expected.levels, strict=True)
        )
        assert not texture.levels[0].flags.writeable
    assert second.seed == expected.seed and second.stroke_width == expected.stroke_width


def test_a_lookup_texture_read_back_is_the_built_one(cache, monkeypatch):
    args = dict(ARGS, max_coverage=0.25, kinds=3)
    expected = fresh(make_stroke_lookup_texture, **args)
    make_stroke_lookup_texture(**args)
    stroke_lookup._make_cached.cache_clear()
    stroke_lookup._layout_cached.cache_clear()
    forbid_builds(monkeypatch)
    again = make_stroke_lookup_texture(**args)
    for ours, theirs in ((again.levels, expected.levels), (again.index_levels, expected.index_levels)):
        assert all(np.array_equal(a, b) and a.dtype == b.dtype for a, b in zip(ours, theirs, strict=True))


@pytest.mark.parametrize("damage", [b"", b"not a zip file", None])
def test_a_corrupt_cache_file_is_built_again(cache, damage):
    expected = fresh(make_stroke_texture, **ARGS)
    make_stroke_texture(**ARGS)
    (path,) = cache.glob("stroke-texture-*.npz")
    path.write_bytes(path.read_bytes()[:100] if damage is None else damage)  # truncated, empty, garbage
    stroke_texture._make_cached.cache_clear()
    again = make_stroke_texture(**ARGS)
    assert all(np.array_equal(a, b) for a, b in zip(again.levels, expected.levels, strict=True))
    stroke_texture._make_cached.cache_clear()
    assert all(np.array_equal(a, b) for a, b in zip(make_stroke_texture(**ARGS).levels, expected.levels, strict=True))


def test_an_unwritable_cache_folder_only_costs_a_build(tmp_path, monkeypatch, cache):
    blocked = tmp_path / "a file, not a folder"
    blocked.write_text("")
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(blocked / "cache"))
    texture = make_stroke_texture(**ARGS)
    assert texture.size == 64 and not (blocked / "cache").exists()


def test_the_cache_can_be_turned_off(cache, monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_ENV, "off")
    assert disk_cache.cache_dir() is None
    make_stroke_texture(**ARGS)
    assert not list(cache.iterdir())


def test_other_arguments_or_another_generator_make_other_names(cache, tmp_path):
    source = tmp_path / "generator.py"
    source.write_text("one")
    key = disk_cache.cache_key("stroke-texture", (64, 3, 2.0, 11, 0.4), [source])
    assert disk_cache.cache_key("stroke-texture", (64, 3, 2.0, 12, 0.4), [source]) != key
    other = tmp_path / "generator2.py"
    other.write_text("two")
    assert disk_cache.cache_key("stroke-texture", (64, 3, 2.0, 11, 0.4), [other]) != key


def test_a_build_s_warning_is_given_again_when_read_from_the_cache(cache):
    dense = dict(size=64, n_levels=1, stroke_width=2.0, seed=0, max_coverage=0.8)  # more than the gaps allow
    for read_back in (False, True):
        if read_back:
            stroke_texture._make_cached.cache_clear()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            make_stroke_texture(**dense)
        assert any("is full at coverage" in str(w.message) for w in caught), read_back


def test_a_second_process_reads_what_the_first_wrote(cache):
    """The point of it: a new process finds the texture a former one built."""
    code = (
        "import sys; from vkhatch.textures import stroke_texture as s\n"
        "if sys.argv[1] == 'read':\n"
        "    s._Builder.build = lambda self: (_ for _ in ()).throw(SystemExit('built again'))\n"
        f"print(s.make_stroke_texture(**{ARGS!r}).levels[0].sum())\n"
    )
    sums = [subprocess.run([sys.executable, "-c", code, step], capture_output=True, text=True, check=True).stdout
            for step in ("write", "read")]  # fmt: skip
    assert sums[0] == sums[1] and sums[0].strip().isdigit()


def test_the_cached_teapot_is_the_built_one(cache):
    """The embedded teapot read back from the disk cache equals the one prepare_mesh builds."""
    from vkhatch.data.teapot import teapot
    from vkhatch.io.mesh_file import embedded_teapot, prepare_mesh

    built = prepare_mesh(teapot(), name="teapot")
    first = embedded_teapot()  # builds and stores
    assert list(cache.glob("teapot-*.npz")), "the teapot was not stored"
    again = embedded_teapot()  # reads
    for mesh in (first, again):
        assert np.array_equal(mesh.vertices, built.vertices) and mesh.vertices.dtype == built.vertices.dtype
        assert np.array_equal(mesh.bounds, built.bounds) and np.array_equal(mesh.origin, built.origin)
        assert (mesh.has_uv, mesh.has_colors, mesh.closed, mesh.name) == (
            built.has_uv,
            built.has_colors,
            built.closed,
            "teapot",
        )


RENDER_TEAPOT = """
import sys
import vkhatch
picture = vkhatch.render(size=(64, 48))
assert picture.shape[:2] == (48, 64)
loaded = [name for name in ("trimesh", "scipy", "networkx") if name in sys.modules
          and type(sys.modules[name]).__name__ != "_LazyModule"]
print(",".join(loaded) or "none")
"""


def test_rendering_the_teapot_imports_no_mesh_library_once_cached(tmp_path):
    """Start-up: with the teapot and its stroke texture in the disk cache, a process that
    imports vkhatch and renders the teapot never imports trimesh, scipy or networkx (trimesh
    alone cost more to import than the rest of vkhatch)."""
    env = {**os.environ, disk_cache.CACHE_ENV: str(tmp_path)}
    run = [sys.executable, "-c", RENDER_TEAPOT]
    first = subprocess.run(run, env=env, capture_output=True, text=True, check=True)
    assert "trimesh" in first.stdout  # building the teapot needs it: the check can fail
    second = subprocess.run(run, env=env, capture_output=True, text=True, check=True)
    assert second.stdout.strip() == "none", second.stdout
