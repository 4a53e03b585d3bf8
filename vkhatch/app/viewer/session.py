"""One viewer page (`Session`): its renderer, and the worker thread all render work runs in.

Render work is blocking device work, so it runs off the event loop, in the server's one
worker thread (`RenderWorker`), on one device context all pages share: a renderer is not
thread-safe and a queue takes one submission at a time, so one frame runs at a time. (A
thread and a device per page were tried first: every page's lavapipe device starts threads
of its own, and glibc's per-thread heaps kept the process growing by tens of MiB for every
few pages opened and closed.) Requests coalesce: a page that asks faster than frames come
gets the newest state rendered next, never a queue of stale ones (`Session.request`).
"""

from __future__ import annotations

import asyncio
import dataclasses
import io
import logging
import time
from collections.abc import Awaitable, Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from vkhatch.app.viewer.state import ViewSource, ViewState, style_values
from vkhatch.errors import InputError, VkhatchError
from vkhatch.gpu.context import GpuContext
from vkhatch.plan.scene import explain_scene, scene_quality
from vkhatch.plan.settings import quality_supersample
from vkhatch.rendering.renderer import Renderer

JPEG_QUALITY = 85
MAX_RENDER_SIDE = 4096  # pixels per side a page's frame may render (its size times the supersampling)
LOG = logging.getLogger("vkhatch.view")


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes as `vkhatch render` writes them (imageio), so a saved picture is the same file."""
    import imageio.v3 as iio

    return iio.imwrite("<bytes>", image, extension=".png")


def encode_jpeg(image: np.ndarray) -> bytes:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(image).save(out, format="JPEG", quality=JPEG_QUALITY)
    return out.getvalue()


@dataclass
class Frame:
    """A rendered frame and what the page shows about it."""

    image: np.ndarray
    wall_ms: float
    timings_ms: dict[str, float]
    reran: str  # what the frame ran: "raster and compute", "compute only", or nothing
    plan: list[list]
    style: dict

    def meta(self) -> dict:
        return {
            "ms": round(self.wall_ms, 2),
            "gpu_ms": round(sum(self.timings_ms.values()), 2),
            "timings": {k: round(v, 3) for k, v in self.timings_ms.items()},
            "reran": self.reran,
            "plan": self.plan,
            "style_values": self.style,
            "size": [int(self.image.shape[1]), int(self.image.shape[0])],
        }


class RenderWorker:
    """The thread every page's render work runs in, and the device context they share
    (made there, on first use)."""

    def __init__(self, device: str | int | None = None) -> None:
        self.device = device
        self.executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="vkhatch-view")
        self._context: GpuContext | None = None

    def context(self) -> GpuContext:
        """The shared context (call in the worker thread)."""
        if self._context is None:
            self._context = GpuContext(device=self.device)
        return self._context

    async def run(self, work: Callable, *args):
        """`work(*args)` in the worker thread."""
        return await asyncio.get_running_loop().run_in_executor(self.executor, work, *args)

    def _close_context(self) -> None:
        if self._context is not None:
            self._context.close()
            self._context = None

    async def close(self) -> None:
        await self.run(self._close_context)
        self.executor.shutdown(wait=True)


class Session:
    """A page's renderer and its newest request. `send` delivers (meta, payload) to the page."""

    def __init__(self, source: ViewSource, worker: RenderWorker) -> None:
        self.source = source
        self.worker = worker
        self.renderer: Renderer | None = None
        self._key: tuple | None = None  # (size, quality) the renderer was made for
        self._table: dict | None = None  # the scene table last drawn
        self._last: Frame | None = None  # its frame
        self._pending: tuple | None = None  # the newest (id, state, moving) not yet rendered
        self._pump: asyncio.Task | None = None
        self.frames = 0
        self.coalesced = 0  # requests replaced by a newer one before they were rendered
        self.closed = False

    # -- in the worker thread -------------------------------------------------------------

    def render(self, state: ViewState) -> Frame:
        """Draw `state`: a new renderer only when the size or the supersampling changes;
        relighting and restyling re-run only the compute passes."""
        table = self.source.table(state)
        scene = self.source.scene(table)  # bad values are refused here, before anything changes
        key = (state.size, scene_quality(scene))
        factor = quality_supersample(key[1])
        if max(state.size) * factor > MAX_RENDER_SIDE:  # a page's memory is bounded too
            width, height = state.size
            raise InputError(
                f"{width}x{height} at quality {key[1]} renders {width * factor}x{height * factor} pixels: the viewer "
                f"renders at most {MAX_RENDER_SIDE} per side; pick a smaller size or another quality"
            )
        if self.renderer is None or key != self._key:
            self._close_renderer()
            self.renderer = Renderer(state.size, context=self.worker.context(), quality=key[1])
            self._key, self._table, self._last = key, None, None
        if table == self._table and self._last is not None:  # e.g. the PNG of a drag's last JPEG frame
            return dataclasses.replace(self._last, reran="nothing (the last frame again)")
        start = time.perf_counter()
        renderer = self.renderer
        renderer.set_scene(scene)
        image = renderer.render()
        self._table = table
        wall_ms = (time.perf_counter() - start) * 1e3
        plan = [[row.kind, row.name, row.bytes, row.detail] for row in explain_scene(renderer.scene_plan)]
        self.frames += 1
        reran = "raster and compute" if "raster" in renderer.timings_ms else "compute only"
        self._last = Frame(image, wall_ms, dict(renderer.timings_ms), reran, plan, style_values(scene.objects[0].style))
        return self._last

    def _close_renderer(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    # -- on the event loop ------------------------------------------------------------

    async def run(self, work: Callable, *args):
        """`work(*args)` in the worker thread."""
        return await self.worker.run(work, *args)

    def request(self, request_id: int, state: ViewState, moving: bool, send: Callable[..., Awaitable]) -> None:
        """Ask for a frame; a request still waiting is replaced (the newest state wins)."""
        if self._pending is not None:
            self.coalesced += 1
        self._pending = (request_id, state, moving)
        if self._pump is None or self._pump.done():
            self._pump = asyncio.get_running_loop().create_task(self._frames(send))

    async def _frames(self, send: Callable[..., Awaitable]) -> None:
        while self._pending is not None and not self.closed:
            request_id, state, moving = self._pending
            self._pending = None
            try:
                frame = await self.run(self.render, state)
                payload = await self.run(encode_jpeg if moving else encode_png, frame.image)
            except VkhatchError as exc:  # bad input the checks let through to the model, a device error
                await send({"type": "error", "id": request_id, "message": str(exc)})
                continue
            except Exception as exc:  # a fault of the viewer's own: reported, and the page goes on
                LOG.exception("vkhatch view: a frame failed")
                await send(
                    {"type": "error", "id": request_id, "message": f"internal error: {type(exc).__name__}: {exc}"}
                )
                continue
            meta = {"type": "frame", "id": request_id, "format": "jpeg" if moving else "png",
                    "coalesced": self.coalesced, **frame.meta()}  # fmt: skip
            await send(meta, payload)

    async def close(self) -> None:
        """Free the renderer (after a frame in flight) and the worker thread."""
        self.closed = True
        self._pending = None
        if self._pump is not None:
            try:
                await self._pump
            except Exception:  # the page is gone: whatever its last frame met is moot
                pass
        await self.run(self._close_renderer)
