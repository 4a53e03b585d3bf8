"""Base class for every Vulkan object vkhatch owns: released exactly once."""

from __future__ import annotations

import itertools

from vkhatch.gpu.context import GpuContext

_SERIALS = itertools.count(1)


class GpuResource:
    """Owns native handles on one context. `close()` is idempotent; the context closes leftovers.
    `serial` tells resources apart for life (a Python id or a handle may be reused once freed)."""

    kind = "resource"

    def __init__(self, ctx: GpuContext) -> None:
        self.ctx = ctx
        self.serial = next(_SERIALS)
        self._closed = False
        ctx.adopt(self, self.kind)

    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self.ctx.device is not None:
            self._release(self.ctx.device)
        self.ctx.forget(self)

    def _release(self, device) -> None:  # pragma: no cover - overridden
        raise NotImplementedError

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
