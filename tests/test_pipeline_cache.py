"""The on-disk pipeline cache (vkhatch/gpu/pipeline_cache.py): every pipeline is made
through it; a file another process saved is handed to the driver; a corrupt or foreign
file costs nothing but a compile; nothing is written that holds no pipeline."""

from __future__ import annotations

import numpy as np
import pytest

from vkhatch.gpu import pipeline_cache
from vkhatch.gpu.context import GpuContext
from vkhatch.rendering.renderer import Renderer
from vkhatch.textures import disk_cache


@pytest.fixture
def folder(tmp_path, monkeypatch):
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(tmp_path))
    return tmp_path


def picture(**kw) -> np.ndarray:
    with Renderer(size=(64, 48), **kw) as renderer:
        renderer.set_mesh(None)
        return renderer.render()


def test_pipelines_are_made_through_the_cache(folder, monkeypatch):
    """Both kinds of pipeline pass the context's cache, not VK_NULL_HANDLE."""
    from vkhatch.gpu import graphics, pipelines

    seen = []
    for module, name in ((pipelines, "vkCreateComputePipelines"), (graphics, "vkCreateGraphicsPipelines")):
        original = getattr(module.vk, name)

        def spy(device, cache, *rest, _original=original, _name=name):
            seen.append((_name, cache))
            return _original(device, cache, *rest)

        monkeypatch.setattr(module.vk, name, spy)
    picture()
    kinds = {name for name, _ in seen}
    assert kinds == {"vkCreateComputePipelines", "vkCreateGraphicsPipelines"}
    assert all(cache is not None for _, cache in seen)


def test_a_saved_cache_is_loaded_and_a_corrupt_one_changes_nothing(folder):
    """The file a context saves is what the next one starts from; random bytes in its place
    give the same picture, with no validation message (the autouse fixture checks)."""
    reference = picture()
    with GpuContext() as ctx:
        path = pipeline_cache.cache_file(ctx.properties)
    assert path is not None and path.parent == folder
    path.write_bytes(np.random.default_rng(1).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    with GpuContext() as ctx:
        assert ctx.pipeline_cache.loaded == path.read_bytes()
    assert np.array_equal(picture(), reference)


def test_only_a_cache_holding_pipelines_is_written(folder, monkeypatch):
    """A cache of the header alone (lavapipe's) is not written; one the driver filled is, once,
    and read back by the next context."""
    with GpuContext() as ctx:
        path = pipeline_cache.cache_file(ctx.properties)
        header = ctx.pipeline_cache.data()
    assert len(header) >= pipeline_cache.HEADER_BYTES
    if len(header) == pipeline_cache.HEADER_BYTES:
        assert not path.exists()
    filled = header + bytes(range(64))
    monkeypatch.setattr(pipeline_cache.PipelineCache, "data", lambda self: filled)
    with GpuContext():
        pass
    assert path.read_bytes() == filled
    monkeypatch.undo()
    monkeypatch.setenv(disk_cache.CACHE_ENV, str(folder))
    with GpuContext() as ctx:
        assert ctx.pipeline_cache.loaded == filled


def test_the_cache_off_reads_and_writes_nothing(monkeypatch, tmp_path):
    monkeypatch.setenv(disk_cache.CACHE_ENV, "off")
    monkeypatch.chdir(tmp_path)
    with GpuContext() as ctx:
        assert ctx.pipeline_cache.path is None and ctx.pipeline_cache.loaded == b""
    assert not list(tmp_path.iterdir())
