"""A `vkhatch view` server in a thread of the test process (its own event loop), and a
small page client speaking the viewer's protocol over aiohttp: tests/test_viewer.py and
tests/test_viewer_browser.py. Everything waits with a timeout, so a fault fails, never hangs."""

from __future__ import annotations

import asyncio
import json
import threading
import time

import aiohttp
import imageio.v3 as iio
import numpy as np

from vkhatch.app.viewer.server import Viewer, start
from vkhatch.app.viewer.state import ViewSource

TIMEOUT = 60.0  # seconds any one step may take (a first frame compiles pipelines)


class ServerThread:
    """`Viewer(source)` served on 127.0.0.1 at a free port, from a thread of its own."""

    def __init__(self, source: ViewSource, size=(160, 90), max_pages: int = 4) -> None:
        self.viewer = Viewer(source, size=size, max_pages=max_pages)
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, name="viewer-test-server", daemon=True)
        self.thread.start()
        self.runner, self.port = self.run(start(self.viewer, "127.0.0.1", 0))
        self.base = f"http://127.0.0.1:{self.port}"
        self.url = f"{self.base}/?token={self.viewer.token}"
        self.ws_url = f"{self.base}/ws?token={self.viewer.token}"

    def run(self, coroutine, timeout: float = TIMEOUT):
        """Run `coroutine` on the server's loop; its result (or its exception)."""
        return asyncio.run_coroutine_threadsafe(coroutine, self.loop).result(timeout)

    def wait_until(self, condition, timeout: float = 20.0) -> None:
        end = time.monotonic() + timeout
        while not condition():
            if time.monotonic() > end:
                raise AssertionError("timed out waiting for the server")
            time.sleep(0.02)

    def close(self) -> None:
        self.run(self.runner.cleanup())
        self.loop.call_soon_threadsafe(self.loop.stop)
        self.thread.join(10)
        self.loop.close()


class Page:
    """One page's socket: `await Page.open(url)`, then requests and replies."""

    def __init__(self, http: aiohttp.ClientSession, ws: aiohttp.ClientWebSocketResponse, hello: dict) -> None:
        self.http, self.ws, self.hello = http, ws, hello
        self.state = hello["state"]

    @classmethod
    async def open(cls, ws_url: str) -> Page:
        http = aiohttp.ClientSession()
        try:
            ws = await http.ws_connect(ws_url)
            hello = await cls._json(ws)
        except BaseException:
            await http.close()
            raise
        return cls(http, ws, hello)

    @staticmethod
    async def _json(ws) -> dict:
        message = await asyncio.wait_for(ws.receive(), TIMEOUT)
        assert message.type == aiohttp.WSMsgType.TEXT, f"expected JSON, got {message.type} {message.data!r}"
        return json.loads(message.data)

    async def receive(self) -> tuple[dict, bytes | None]:
        """The next reply: its JSON and, for a frame or picture, its bytes."""
        meta = await self._json(self.ws)
        if meta["type"] in ("frame", "png_file"):
            message = await asyncio.wait_for(self.ws.receive(), TIMEOUT)
            assert message.type == aiohttp.WSMsgType.BINARY
            return meta, message.data
        return meta, None

    async def frame(self, request_id: int = 1, moving: bool = False, state: dict | None = None):
        await self.ws.send_json({"type": "render", "id": request_id, "moving": moving, "state": state or self.state})
        meta, data = await self.receive()
        assert meta["type"] == "frame", meta
        return meta, data

    async def save(self, what: str, state: dict | None = None):
        await self.ws.send_json({"type": f"save_{what}", "state": state or self.state})
        return await self.receive()

    async def close(self) -> None:
        await self.ws.close()
        await self.http.close()


def decode(data: bytes) -> np.ndarray:
    return iio.imread(data)
