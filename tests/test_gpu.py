"""The Vulkan layer: device choice, validation canary, fences, lifetimes, readback."""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np
import pytest
import vulkan as vk

from vkhatch.errors import DeviceError
from vkhatch.gpu import drivers, validation
from vkhatch.gpu.commands import CommandBuffer, Fence, submit_and_wait
from vkhatch.gpu.context import GpuContext, list_devices
from vkhatch.gpu.memory import Buffer
from vkhatch.model.presets import PRESETS
from vkhatch.rendering.renderer import Renderer


def test_default_device_is_the_newest_lavapipe(gpu):
    devices = list_devices()
    assert gpu.device_info in devices
    lavapipes = [d for d in devices if d.driver_name == "llvmpipe"]
    if lavapipes:
        newest = max(d.mesa_version for d in lavapipes)
        assert gpu.device_info.driver_name == "llvmpipe" and gpu.device_info.mesa_version == newest


def test_the_private_lavapipe_is_mesa_25_and_the_default():
    """tools/install_lavapipe.sh put Mesa >= 25 into the venv; vkhatch offers and picks it."""
    if not drivers.private_driver_file().is_file():
        pytest.skip("tools/install_lavapipe.sh found no Mesa >= 25 (backports unreachable): system lavapipe only")
    if drivers.offered_driver_file() != drivers.private_driver_file():
        pytest.skip(f"{drivers.DRIVER_FILE_ENV} chose another driver for this run")
    devices = list_devices()
    chosen = devices[drivers.default_device(devices)]
    assert chosen.driver_name == "llvmpipe" and chosen.mesa_version >= (25, 0, 0), chosen


def test_the_private_driver_is_added_not_substituted(monkeypatch):
    """Offering the private lavapipe keeps every system device (a desktop's GPU stays visible)."""
    monkeypatch.delenv(drivers.LOADER_ADD_ENV, raising=False)
    monkeypatch.setenv(drivers.DRIVER_FILE_ENV, "system")
    system = list_devices()
    assert drivers.LOADER_ADD_ENV not in os.environ  # system only: nothing was offered
    monkeypatch.delenv(drivers.DRIVER_FILE_ENV)
    offered = list_devices()
    extra = 1 if drivers.private_driver_file().is_file() else 0
    assert len(offered) == len(system) + extra
    assert [d.label for d in offered[: len(system)]] == [d.label for d in system]


def test_a_missing_driver_file_is_a_one_line_error(monkeypatch, tmp_path):
    monkeypatch.setenv(drivers.DRIVER_FILE_ENV, str(tmp_path / "nope.json"))
    with pytest.raises(DeviceError, match="VKHATCH_DRIVER_FILE=.*is not a driver manifest file"):
        list_devices()


def test_device_by_name_driver_index_and_environment(monkeypatch):
    first = list_devices()[0]
    with GpuContext(device=first.name[:5]) as by_name, GpuContext(device=0) as by_index:
        assert by_name.device_name == by_index.device_name == first.name
        assert by_index.device_info == first
    for device in list_devices():  # each driver can be chosen by its info ("Mesa 22.3.6 ...")
        with GpuContext(device=device.driver_info) as by_driver:
            assert by_driver.device_info.driver_info == device.driver_info
    monkeypatch.setenv("VKHATCH_DEVICE", "0")
    with GpuContext() as from_env:
        assert from_env.device_info == first


def test_unknown_device_is_a_one_line_error():
    with pytest.raises(DeviceError, match="no Vulkan device matches 'no-such-gpu'") as info:
        GpuContext(device="no-such-gpu")
    assert "\n" not in str(info.value)


def test_validation_canary_catches_an_invalid_call(gpu):
    """The messenger really reports: an image barrier with an impossible layout is an error."""
    validation.take_all()
    bad = vk.VkBufferCreateInfo(size=0, usage=vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT)  # size 0 is invalid
    try:
        handle = vk.vkCreateBuffer(gpu.device, bad, None)
        vk.vkDestroyBuffer(gpu.device, handle, None)
    except vk.VkError:
        pass
    messages = validation.take_all()
    assert any(m.severity == "error" for m in messages), messages


def test_fence_wait_times_out_instead_of_hanging():
    """A command buffer waiting on an event nobody sets: the wait raises, then we release it."""
    with GpuContext(fence_timeout_s=0.2) as ctx:
        event = vk.vkCreateEvent(ctx.device, vk.VkEventCreateInfo(), None)
        with CommandBuffer(ctx) as command, Fence(ctx) as fence:
            with command.record() as cmd:
                vk.vkCmdWaitEvents(
                    cmd, 1, [event], vk.VK_PIPELINE_STAGE_HOST_BIT, vk.VK_PIPELINE_STAGE_TRANSFER_BIT,
                    0, None, 0, None, 0, None,
                )  # fmt: skip
            with pytest.raises(DeviceError, match="did not finish within 0.2 s"):
                submit_and_wait(ctx, [command], fence)
            vk.vkSetEvent(ctx.device, event)
            fence.wait()
        vk.vkDestroyEvent(ctx.device, event, None)


def test_buffer_read_is_a_copy_that_outlives_the_mapping(gpu):
    buffer = Buffer(gpu, 64, vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT, host=True)
    buffer.write(np.arange(16, dtype=np.float32))
    data = buffer.read(np.float32)
    buffer.close()
    buffer.close()  # idempotent
    assert buffer.closed
    np.testing.assert_array_equal(data, np.arange(16, dtype=np.float32))


def test_read_rgb_is_a_fresh_contiguous_copy(gpu):
    rgba = np.random.default_rng(1).integers(0, 256, (5, 7, 4), dtype=np.uint8)
    buffer = Buffer(gpu, rgba.nbytes, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT, host=True)
    buffer.write(rgba)
    first, second = buffer.read_rgb(7, 5), buffer.read_rgb(7, 5)
    buffer.close()
    assert first.shape == (5, 7, 3) and first.dtype == np.uint8
    assert first.flags.c_contiguous and first.flags.owndata
    np.testing.assert_array_equal(first, rgba[..., :3])
    first[:] = 0
    np.testing.assert_array_equal(second, rgba[..., :3])  # each call its own array
    with pytest.raises(ValueError, match="overruns"):
        Buffer(gpu, 16, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT, host=True).read_rgb(3, 2)


def test_frames_are_fresh_arrays(gpu):
    with Renderer((40, 30), context=gpu) as renderer:
        renderer.set_mesh(None)
        first, second = renderer.render(), renderer.render()
    assert first.shape == (30, 40, 3) and first.flags.c_contiguous
    assert np.array_equal(first, second) and not np.shares_memory(first, second)


def test_resources_released_exactly_once(gpu):
    before = gpu.live_resources
    renderer = Renderer((64, 48), context=gpu)
    renderer.set_mesh(None)
    renderer.render()
    assert gpu.live_resources > before
    renderer.close()
    renderer.close()
    assert gpu.live_resources == before


def test_context_close_releases_forgotten_resources():
    ctx = GpuContext()
    Buffer(ctx, 16, vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT, host=True)  # never closed by hand
    ctx.close()
    ctx.close()
    assert ctx.live_resources == 0


def test_no_vulkan_object_created_per_frame(gpu):
    with Renderer((96, 64), context=gpu) as renderer:
        renderer.set_mesh(None)
        renderer.render()
        created = dict(gpu.created)
        for light in [(1, 1, 1), (-1, 0.5, 1), (0, 1, 0)]:
            renderer.render(light=light)
        renderer.set_camera(renderer.camera)
        renderer.render()
        assert dict(gpu.created) == created
        assert renderer.stats["frames"] == 5


def test_synchronization_validation_is_on(gpu):
    """Two writes to one buffer with no barrier between them: a hazard the layer must report."""
    validation.take_all()
    with Buffer(gpu, 256, vk.VK_BUFFER_USAGE_TRANSFER_DST_BIT) as buffer:
        with CommandBuffer(gpu) as command, Fence(gpu) as fence:
            with command.record() as cmd:
                vk.vkCmdFillBuffer(cmd, buffer.handle, 0, 256, 1)
                vk.vkCmdFillBuffer(cmd, buffer.handle, 0, 256, 2)
            submit_and_wait(gpu, [command], fence)
    messages = validation.take_all()
    assert any("SYNC-HAZARD" in m.message_id for m in messages), messages


def test_the_fixture_fails_a_test_that_triggers_validation(pytester):
    """Run a tiny suite with this conftest: its one test makes an invalid call and must fail."""
    pytester.makeconftest((Path(__file__).parent / "conftest.py").read_text())
    pytester.makepyfile(
        """
        import vulkan as vk

        def test_invalid_call(gpu):
            try:
                vk.vkDestroyBuffer(gpu.device, vk.ffi.cast("VkBuffer", 0xdead), None)
            except vk.VkError:
                pass
        """
    )
    result = pytester.runpytest_subprocess("-q", "-p", "no:cacheprovider")
    result.assert_outcomes(passed=1, errors=1)  # the canary fails it at teardown
    assert result.ret != 0
    result.stdout.fnmatch_lines(["Vulkan validation reported:", "*VUID-vkDestroyBuffer-buffer-parameter*"])


def test_a_failing_vulkan_call_is_a_device_error_naming_it():
    """A buffer far beyond the device's memory: the call that refuses it is named, with its
    result code, in one line (no validation here: the layer would report the size first)."""
    with GpuContext(validation=False) as ctx:
        heap = max(ctx.memory_properties.memoryHeaps[i].size for i in range(ctx.memory_properties.memoryHeapCount))
        with pytest.raises(DeviceError) as info:
            Buffer(ctx, 1024 * heap, vk.VK_BUFFER_USAGE_TRANSFER_SRC_BIT)
        assert re.fullmatch(
            r"(vkCreateBuffer|vkAllocateMemory) failed: VK_ERROR_OUT_OF_(DEVICE|HOST)_MEMORY", str(info.value)
        )
        assert ctx.live_resources == 0  # the half-made buffer was released


def test_preset_changes_make_no_vulkan_object_after_one_round_of_presets(gpu):
    """Restyling uploads stroke and brush textures: through the context's kept staging buffer,
    command buffer and fence (vkhatch/gpu/commands.py Transfers), so once every preset has
    been drawn, a round of them creates no Vulkan object. One round is enough: the G-buffer
    grows in place for the presets that draw on the base colour (Renderer._grow_gbuffer),
    keeping the pass instances and pipelines made before it grew."""
    with Renderer((64, 48), context=gpu) as renderer:
        renderer.set_mesh(None)
        for name in PRESETS:  # grows the G-buffer (base colour) on the way
            renderer.render(style=name)
        created = dict(gpu.created)
        for name in PRESETS:
            renderer.render(style=name)
        assert dict(gpu.created) == created
