"""`vkhatch view`: the viewer's web server (aiohttp: HTTP and a WebSocket per page).

Safe by default: it listens on 127.0.0.1 unless told otherwise; every request and socket
must carry the random token of the address it prints (as notebook servers do); at most
`max_pages` pages are open at once; messages are small and bounded; a page names no file
(the style files it may pick are those given on the command line). A malformed message gets
an error reply and changes nothing; a closed page frees its renderer; a page that goes away
mid-frame leaves the server as it was.

The protocol (JSON text messages; a frame or a picture follows its JSON as one binary message):
    server -> page  {"type": "hello", "state": ..., "presets": [...], "style_files": [...], ...}
    page -> server  {"type": "render", "id": N, "moving": bool, "state": {...}}
    server -> page  {"type": "frame", "id": N, "format": "jpeg"|"png", "ms": ..., "reran": ..., "plan": ...} + bytes
    page -> server  {"type": "save_png", "state": {...}}   -> {"type": "png_file", "name": ...} + PNG bytes
    page -> server  {"type": "save_scene", "state": {...}} -> {"type": "scene_file", "name": ..., "text": ...}
    server -> page  {"type": "error", "message": ...} (for a bad message: nothing changed)
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import json
import secrets
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from vkhatch.app.viewer.session import LOG, RenderWorker, Session, encode_png
from vkhatch.app.viewer.state import MAX_SIDE, MIN_SIDE, STYLE_KEYS, ViewSource, parse_state
from vkhatch.errors import InputError, VkhatchError
from vkhatch.model.presets import PRESETS
from vkhatch.model.quality import QUALITIES

MAX_MESSAGE = 16 * 1024  # bytes of one page message (a state is a few hundred)
MAX_PAGES = 4
STATIC = ("index.html", "viewer.js", "viewer.css")


@dataclass
class Viewer:
    """The server's state: what it shows, its token and the open pages."""

    source: ViewSource
    size: tuple[int, int] = (640, 360)
    token: str = field(default_factory=lambda: secrets.token_urlsafe(24))
    max_pages: int = MAX_PAGES
    device: str | int | None = None
    sessions: set[Session] = field(default_factory=set)
    worker: RenderWorker | None = None  # made when the server starts
    refused_pages: int = 0
    errors_sent: int = 0

    def hello(self) -> dict:
        return {
            "type": "hello",
            "state": self.source.initial_state(self.size),
            "presets": list(PRESETS),
            "style_files": self.source.style_names,
            "qualities": list(QUALITIES),
            "style_keys": {
                key: {"kind": kind, "low": low, "high": high} for key, (kind, low, high) in STYLE_KEYS.items()
            },
            "sides": [MIN_SIDE, MAX_SIDE],
            "name": self.source.name,
        }


def _static(name: str) -> str:
    return resources.files("vkhatch.app.viewer").joinpath("static", name).read_text(encoding="utf-8")


def _same_origin(request) -> bool:
    """A socket opened by a page of this server (browsers send Origin; other clients may not)."""
    origin = request.headers.get("Origin")
    return origin is None or origin.split("://", 1)[-1] == request.host


async def handle(text: str, session: Session, viewer: Viewer, send) -> None:
    """One page message; a malformed one gets an error reply and changes nothing."""
    try:
        message = json.loads(text)
        if not isinstance(message, dict):
            raise InputError("a message must be a JSON object")
        kind = message.get("type")
        if kind not in ("render", "save_png", "save_scene"):
            raise InputError(f"unknown message type {kind!r}")
        state = parse_state(message.get("state"), len(viewer.source.style_tables))
        request_id = message.get("id", 0)
        if type(request_id) is not int:
            raise InputError(f"id must be a whole number, got {request_id!r}")
        if kind == "render":
            moving = message.get("moving", False)
            if not isinstance(moving, bool):
                raise InputError(f"moving must be true or false, got {moving!r}")
            session.request(request_id, state, moving, send)
        elif kind == "save_scene":
            text = await session.run(session.source.scene_text, state)
            await send({"type": "scene_file", "id": request_id, "name": "vkhatch-view.toml", "text": text})
        else:
            frame = await session.run(session.render, state)
            png = await session.run(encode_png, frame.image)
            await send({"type": "png_file", "id": request_id, "name": "vkhatch-view.png"}, png)
    except (ValueError, InputError) as exc:  # json's errors are ValueErrors
        await send({"type": "error", "message": str(exc)})
    except VkhatchError as exc:
        await send({"type": "error", "message": f"device error: {exc}"})
    except Exception as exc:  # a fault of the viewer's own: reported, and the server goes on
        LOG.exception("vkhatch view: a request failed")
        await send({"type": "error", "message": f"internal error: {type(exc).__name__}: {exc}"})


def make_app(viewer: Viewer):
    """The aiohttp application serving `viewer` (aiohttp is imported here, where it is used:
    the other commands start without it)."""
    from aiohttp import WSMsgType, web

    token = viewer.token.encode()

    @web.middleware
    async def require_token(request, handler):
        """Every request carries the token (`?token=`); anything else is refused."""
        if not hmac.compare_digest(request.query.get("token", "").encode(), token):
            return web.Response(
                status=403, text="vkhatch view: a wrong or missing token (use the address it printed)\n"
            )
        return await handler(request)

    async def index(request):
        page = _static("index.html").replace("{{TOKEN}}", viewer.token)
        return web.Response(text=page, content_type="text/html", headers={"Cache-Control": "no-store"})

    async def static_file(request):
        name = request.match_info["name"]
        if name not in STATIC or name == "index.html":
            raise web.HTTPNotFound()
        kind = {"js": "text/javascript", "css": "text/css"}[name.rsplit(".", 1)[1]]
        return web.Response(text=_static(name), content_type=kind, headers={"Cache-Control": "no-store"})

    async def socket(request):
        if not _same_origin(request):
            raise web.HTTPForbidden(text="vkhatch view: a socket from another origin\n")
        ws = web.WebSocketResponse(max_msg_size=MAX_MESSAGE, heartbeat=30.0)
        await ws.prepare(request)
        if len(viewer.sessions) >= viewer.max_pages:
            viewer.refused_pages += 1
            await ws.send_json({"type": "error", "fatal": True,
                                "message": f"at most {viewer.max_pages} pages may be open at once: close one"})  # fmt: skip
            await ws.close(code=1013, message=b"too many pages")
            return ws
        session = Session(viewer.source, viewer.worker)
        viewer.sessions.add(session)
        lock = asyncio.Lock()  # a frame's JSON and its bytes go out together

        async def send(meta: dict, payload: bytes | None = None) -> None:
            if meta.get("type") == "error":
                viewer.errors_sent += 1
            with contextlib.suppress(ConnectionError, RuntimeError):  # the page went away mid-frame
                async with lock:
                    if ws.closed:
                        return
                    await ws.send_str(json.dumps(meta))
                    if payload is not None:
                        await ws.send_bytes(payload)

        try:
            await send(viewer.hello())
            async for message in ws:
                if message.type == WSMsgType.TEXT:
                    await handle(message.data, session, viewer, send)
                elif message.type == WSMsgType.BINARY:
                    await send({"type": "error", "message": "messages must be JSON text"})
        finally:
            try:
                await session.close()  # the renderer is freed before the page stops counting
            finally:
                viewer.sessions.discard(session)
        return ws

    async def worker(app):
        """The render worker lives as long as the server: its context closes after the last page."""
        viewer.worker = RenderWorker(viewer.device)
        yield
        for open_session in list(viewer.sessions):
            await open_session.close()
        await viewer.worker.close()

    app = web.Application(middlewares=[require_token], client_max_size=MAX_MESSAGE)
    app.cleanup_ctx.append(worker)
    app.router.add_get("/", index)
    app.router.add_get("/ws", socket)
    app.router.add_get("/static/{name}", static_file)
    return app


def address(host: str, port: int, token: str) -> str:
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/?token={token}"


async def start(viewer: Viewer, host: str = "127.0.0.1", port: int = 0) -> tuple:
    """Serve `viewer` on host:port (0: a free port); returns the (aiohttp) runner and the port."""
    from aiohttp import web

    runner = web.AppRunner(make_app(viewer), access_log=None, handle_signals=False)
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    return runner, runner.addresses[0][1]  # the port 0 picked


def serve(viewer: Viewer, host: str, port: int, open_browser: bool) -> None:
    """Run until interrupted, printing the address (and opening a browser on it if asked)."""

    async def main() -> None:
        runner, bound = await start(viewer, host, port)
        url = address(host, bound, viewer.token)
        print(f"vkhatch view: serving {viewer.source.name} at {url}", flush=True)
        print("vkhatch view: press Ctrl-C to stop", flush=True)
        if open_browser:
            import webbrowser

            with contextlib.suppress(Exception):
                webbrowser.open(url)
        try:
            await asyncio.Event().wait()
        finally:
            await runner.cleanup()

    asyncio.run(main())


def static_files() -> list[Path]:
    """The page's files as installed (the wheel ships them)."""
    return [Path(str(resources.files("vkhatch.app.viewer").joinpath("static", name))) for name in STATIC]
