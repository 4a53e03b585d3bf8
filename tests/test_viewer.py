"""`vkhatch view` without a browser: the token, the saved scene file that `vkhatch render`
reproduces byte for byte, malformed messages, coalescing, page bounds, disconnects, and a
bounded loopback load test whose memory returns. The page in Chromium:
tests/test_viewer_browser.py."""

from __future__ import annotations

import asyncio
import copy
import json
import os
import signal
import subprocess
import sys
import tomllib
from pathlib import Path

import aiohttp
import numpy as np
import pytest
from viewer_harness import Page, ServerThread, decode

from vkhatch.app.cli import main
from vkhatch.app.viewer.server import MAX_MESSAGE
from vkhatch.app.viewer.state import ViewSource
from vkhatch.io.scene_file import load_scene, scene_data
from vkhatch.io.toml_writer import dumps

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def server():
    """One server for the module: the teapot, with a style file the page may pick."""
    served = ServerThread(ViewSource(None, ["pencil", str(ROOT / "docs" / "example_style.toml")]), max_pages=3)
    yield served
    served.close()


@pytest.fixture(autouse=True)
def pages_closed(request):
    """After each test its pages are gone: their sessions closed and removed."""
    yield
    if "server" in request.fixturenames:
        served = request.getfixturevalue("server")
        served.wait_until(lambda: not served.viewer.sessions)


def rss_bytes() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) * 1024
    raise AssertionError("no VmRSS in /proc/self/status")


def test_every_request_needs_the_token(server):
    async def check():
        async with aiohttp.ClientSession() as http:
            page = await http.get(server.url)
            assert page.status == 200 and server.viewer.token in await page.text()
            script = await http.get(f"{server.base}/static/viewer.js?token={server.viewer.token}")
            assert script.status == 200 and "WebSocket" in await script.text()
            for path in ("/", "/static/viewer.js", "/static/viewer.css", "/ws", "/nowhere"):
                for query in ("", "?token=", f"?token={server.viewer.token[:-1]}", "?token=x" + server.viewer.token):
                    response = await http.get(server.base + path + query)
                    assert response.status == 403, (path, query, response.status)
            with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                await http.ws_connect(f"{server.base}/ws?token=wrong")
            assert refused.value.status == 403
            with pytest.raises(aiohttp.WSServerHandshakeError) as foreign:  # a page of another site
                await http.ws_connect(server.ws_url, origin="http://evil.example")
            assert foreign.value.status == 403
            missing = await http.get(f"{server.base}/static/secrets.txt?token={server.viewer.token}")
            assert missing.status == 404

    server.run(check())
    assert not server.viewer.sessions


def test_saved_scene_renders_the_same_bytes(server, tmp_path):
    """Orbit, light, a preset with changed keys, highlights and a quality: the saved PNG and
    `vkhatch render saved.toml` are the same file."""

    async def session():
        page = await Page.open(server.ws_url)
        try:
            state = page.state
            assert state["size"] == [160, 90] and page.hello["style_files"] == ["example_style.toml"]
            first_meta, first = await page.frame(1)
            assert first_meta["reran"] == "raster and compute" and first_meta["format"] == "png"
            state["camera"]["eye"] = [v * 1.1 + 0.3 for v in state["camera"]["eye"]]
            state["light"] = {"direction": [0.8, 0.4, 0.5], "intensity": 1.1}
            moved_meta, moved = await page.frame(2, moving=True)
            assert moved_meta["format"] == "jpeg" and moved[:2] == b"\xff\xd8"
            relit = copy.deepcopy(state)
            relit["light"]["direction"] = [-0.8, 0.4, 0.5]
            relit_meta, _ = await page.frame(3, state=relit)
            assert relit_meta["reran"] == "compute only"  # the light alone: no rasterization
            state["style"] = {"base": "ink", "keys": {"outline_width": 5.0, "scale": 1.5, "ambient": 0.2}}
            state["specular"] = 0.6
            state["style"]["keys"]["light_strokes"] = True
            state["quality"] = "draft"
            meta, png_frame = await page.frame(4)
            assert meta["style_values"]["outline_width"] == 5.0 and meta["style_values"]["light_strokes"] is True
            assert any(row[0] == "pass" for row in meta["plan"])
            png_meta, png = await page.save("png")
            scene_meta, _ = await page.save("scene")
            worker = server.viewer.worker  # the pages' shared context validates (the autouse canary sees it)
            assert await worker.run(lambda: worker.context().validation_log is not None)
            return first, png_frame, png_meta, png, scene_meta
        finally:
            await page.close()

    first, png_frame, png_meta, png, scene_meta = server.run(session())
    assert png_meta["type"] == "png_file" and png == png_frame
    assert not np.array_equal(decode(first), decode(png))  # the changes changed the picture
    saved = tmp_path / "saved.toml"
    saved.write_text(scene_meta["text"])
    assert 'quality = "draft"' in scene_meta["text"] and "specular = 0.6" in scene_meta["text"]
    out = tmp_path / "again.png"
    assert main(["render", str(saved), "--size", "160x90", "-o", str(out)]) == 0
    assert out.read_bytes() == png
    # The comparison can fail: the same file with the camera's numbers written to 4 digits
    # (as a writer that did not round-trip floats would) draws another picture.
    data = tomllib.loads(scene_meta["text"])
    data["camera"]["eye"] = [round(v, 4) for v in data["camera"]["eye"]]
    rounded = tmp_path / "rounded.toml"
    rounded.write_text(dumps(data))
    assert main(["render", str(rounded), "--size", "160x90", "-o", str(out)]) == 0
    assert out.read_bytes() != png


@pytest.mark.parametrize("name", ["example_scene.toml", "figure6.toml"])
def test_a_scene_file_saved_from_elsewhere_renders_the_same(name, tmp_path):
    """A scene file's relative meshes and styles are saved as absolute paths; billboards
    (figure6.toml) turn for the page's camera as for the saved one."""
    served = ServerThread(ViewSource(str(ROOT / "docs" / name), []))
    try:

        async def session():
            page = await Page.open(served.ws_url)
            try:
                page.state["camera"]["eye"][1] += 1.0
                page.state["style"]["keys"] = {"ambient": 0.3}  # each object's own style, its ambient changed
                _, frame = await page.frame(1)
                meta, _ = await page.save("scene")
                return frame, meta["text"]
            finally:
                await page.close()

        frame, text = served.run(session())
    finally:
        served.close()
    elsewhere = tmp_path / "deep" / "er"
    elsewhere.mkdir(parents=True)
    (elsewhere / "saved.toml").write_text(text)
    out = tmp_path / "again.png"
    assert main(["render", str(elsewhere / "saved.toml"), "--size", "160x90", "-o", str(out)]) == 0
    assert out.read_bytes() == frame


def test_toml_writer_round_trips():
    data = {
        "paper": [1.0, 0.98, 0.94],
        "odd key": 'quote " backslash \\ newline \n tab \t unicode \u00e9 \u2603',
        "numbers": [0.1, 1e-300, -0.0, 1e300, 3, -7, 2.0 / 3.0],
        "flag": False,
        "camera": {"eye": [1.5, 5.5, 12.5], "fov": 36},
        "object": [
            {"name": "a", "mesh": {"primitive": "box", "extents": [1.0, 2.0, 3.0]},
             "style": {"base": "ink", "applications": [{"start": 0.5, "end": 1.0}], "brush": {}}},
            {"name": "b", "matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
        ],
    }  # fmt: skip
    text = dumps(data)
    assert tomllib.loads(text) == data
    assert "[camera]" in text and text.count("[[object]]") == 2
    with pytest.raises(ValueError, match="finite"):
        dumps({"x": float("nan")})


def test_scene_data_reads_as_the_file_from_anywhere(tmp_path):
    """docs/figure6.toml's table with absolute paths, written elsewhere, is the same scene."""
    for name in ("example_scene.toml", "figure6.toml"):
        original = load_scene(ROOT / "docs" / name)
        moved = tmp_path / name
        moved.write_text(dumps(scene_data(ROOT / "docs" / name)))
        again = load_scene(moved)
        assert [o.style for o in again.objects] == [o.style for o in original.objects]
        assert [o.material for o in again.objects] == [o.material for o in original.objects]
        for a, b in zip(again.objects, original.objects, strict=True):
            np.testing.assert_array_equal(a.transform, b.transform)
            np.testing.assert_array_equal(a.mesh.world_positions, b.mesh.world_positions)
        assert again.lights == original.lights and again.camera == original.camera and again.paper == original.paper


BAD_MESSAGES = [
    "not json",
    "[1, 2]",
    '{"type": "render"}',
    '{"type": "explode", "state": {}}',
    '{"type": "render", "id": 1, "state": {"camera": {}}}',
]


def bad_states(state: dict) -> list[dict]:
    """States a page must not get rendered: each changes one thing to something refused."""
    out = []
    for path, value in [
        (("size",), [100000, 90]),
        (("size",), [160.5, 90]),
        (("size",), [0, 90]),
        (("camera", "eye"), state["camera"]["target"]),
        (("camera", "fov"), float("nan")),
        (("camera", "fov"), 500),
        (("light", "direction"), [0, 0, 0]),
        (("light", "direction"), [1, "x", 0]),
        (("light", "intensity"), -1),
        (("style", "base"), "/etc/passwd"),
        (("style", "base"), "file:9"),
        (("style", "keys"), {"strokes": ["/etc/passwd"]}),
        (("style", "keys"), {"outline": 1}),
        (("style", "keys"), {"ink": [2, 0, 0]}),
        (("style", "keys"), {"stroke_width": 1e9}),
        (("quality",), "ultra"),
        (("quality",), "reference"),
        (("specular",), True),
        (("extra",), 1),
    ]:
        bad = copy.deepcopy(state)
        if path == ("quality",) and value == "reference":  # 1920x1080 at 4x4: over the viewer's bound
            bad["size"] = [1920, 1080]
        target = bad
        for key in path[:-1]:
            target = target[key]
        target[path[-1]] = value
        out.append(bad)
    return out


def test_malformed_messages_get_an_error_and_change_nothing(server):
    async def session():
        page = await Page.open(server.ws_url)
        try:
            _, before = await page.frame(1)
            errors = []
            for text in BAD_MESSAGES:
                await page.ws.send_str(text)
                errors.append((await page.receive())[0])
            await page.ws.send_bytes(b"\x00\x01")
            errors.append((await page.receive())[0])
            for bad in bad_states(page.state):
                await page.ws.send_str(json.dumps({"type": "render", "id": 2, "state": bad}))
                errors.append((await page.receive())[0])
            _, after = await page.frame(3)
            return before, errors, after
        finally:
            await page.close()

    before, errors, after = server.run(session())
    assert all(e["type"] == "error" and e["message"] for e in errors), [e for e in errors if e["type"] != "error"]
    assert len(errors) == len(BAD_MESSAGES) + 1 + len(bad_states(ViewSource(None, []).initial_state((160, 90))))
    assert after == before  # nothing changed
    assert not any("Traceback" in e["message"] for e in errors)


def test_an_oversized_message_closes_that_page_only(server):
    async def session():
        page = await Page.open(server.ws_url)
        await page.ws.send_str("x" * (MAX_MESSAGE + 1))
        message = await asyncio.wait_for(page.ws.receive(), 20)
        await page.close()
        other = await Page.open(server.ws_url)  # the server goes on
        try:
            meta, _ = await other.frame(1)
        finally:
            await other.close()
        return message, meta

    message, meta = server.run(session())
    assert message.type in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.CLOSING)
    assert page_close_code(message) == aiohttp.WSCloseCode.MESSAGE_TOO_BIG
    assert meta["type"] == "frame"


def page_close_code(message) -> int | None:
    return message.data if isinstance(message.data, int) else None


def test_fast_requests_coalesce_to_the_newest(server):
    """Thirty light positions sent at once: fewer frames come back, the last is the newest."""

    async def session():
        page = await Page.open(server.ws_url)
        try:
            await page.frame(0)
            for i in range(1, 31):
                state = copy.deepcopy(page.state)
                state["light"]["direction"] = [np.cos(i / 5), 0.6, np.sin(i / 5)]
                await page.ws.send_json({"type": "render", "id": i, "moving": True, "state": state})
            ids = []
            while not ids or ids[-1] != 30:
                meta, _ = await page.receive()
                assert meta["type"] == "frame", meta
                ids.append(meta["id"])
            _, rest = await page.frame(31, state=state)
            _, again = await page.save("png", state)
            return ids, meta, rest, again
        finally:
            await page.close()

    ids, last, rest, again = server.run(session())
    assert ids == sorted(ids) and len(ids) < 30, ids
    assert last["coalesced"] >= 30 - len(ids)
    assert rest == again


def test_page_bound_and_closed_pages_free_their_renderers(server):
    async def session():
        pages = [await Page.open(server.ws_url) for _ in range(server.viewer.max_pages)]
        for i, page in enumerate(pages):
            await page.frame(i)
        sessions = list(server.viewer.sessions)
        async with aiohttp.ClientSession() as http:
            ws = await http.ws_connect(server.ws_url)
            refused = json.loads((await asyncio.wait_for(ws.receive(), 20)).data)
            closing = await asyncio.wait_for(ws.receive(), 20)
        for page in pages:
            await page.close()
        return sessions, refused, closing

    sessions, refused, closing = server.run(session())
    assert len(sessions) == server.viewer.max_pages and all(s.renderer is not None or s.closed for s in sessions)
    assert refused["type"] == "error" and refused["fatal"] and "at most" in refused["message"]
    assert page_close_code(closing) == aiohttp.WSCloseCode.TRY_AGAIN_LATER
    server.wait_until(lambda: not server.viewer.sessions)
    assert all(s.closed and s.renderer is None for s in sessions)


def test_a_page_gone_mid_frame_leaves_the_server_serving(server):
    async def session():
        for i in range(3):
            page = await Page.open(server.ws_url)
            state = copy.deepcopy(page.state)
            state["size"] = [320 + 16 * i, 180]  # a new renderer: the slowest frame to leave in the middle of
            await page.ws.send_json({"type": "render", "id": 1, "state": state})
            await asyncio.sleep(0.05 * i)
            await page.close()
        page = await Page.open(server.ws_url)
        try:
            return await page.frame(1)
        finally:
            await page.close()

    meta, _ = server.run(session())
    assert meta["type"] == "frame"
    server.wait_until(lambda: not server.viewer.sessions)


def test_load_of_several_pages_returns_its_memory(server):
    """Rounds of three pages at once, each orbiting and relighting for ten frames: after each
    round every renderer is closed, and the process's memory stays at the level of the first."""

    async def page_work(n: int):
        page = await Page.open(server.ws_url)
        try:
            for i in range(10):
                state = copy.deepcopy(page.state)
                state["light"]["direction"] = [np.cos(i + n), 0.7, np.sin(i + n)]
                state["camera"]["eye"][0] += 0.1 * i
                await page.frame(i, moving=i < 9, state=state)
        finally:
            await page.close()

    async def load_round():
        await asyncio.wait_for(asyncio.gather(*(page_work(n) for n in range(server.viewer.max_pages))), 120)

    levels = []
    for _ in range(4):
        server.run(load_round(), timeout=150)
        server.wait_until(lambda: not server.viewer.sessions)
        levels.append(rss_bytes())
    growth = levels[-1] - levels[1]  # the first round warms caches (pipelines, stroke textures)
    assert growth < 16 * 2**20, f"memory grew {growth / 2**20:.1f} MiB over rounds 2 to 4: {levels}"


def test_view_command_prints_its_address_and_stops_on_sigterm(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "vkhatch", "view", "--no-browser", "--port", "0", "--size", "160x90"]
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path
    )
    try:
        line = process.stdout.readline()
        assert line.startswith("vkhatch view: serving teapot at http://127.0.0.1:"), line
        url = line.split(" at ", 1)[1].strip()

        async def fetch():
            async with aiohttp.ClientSession() as http:
                good = await http.get(url)
                bad = await http.get(url.split("?")[0])
                return good.status, bad.status

        assert asyncio.run(fetch()) == (200, 403)
        process.send_signal(signal.SIGTERM)
        assert process.wait(20) == 130
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(10)


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["missing.obj"], "missing.obj"),
        (["--size", "0x0"], "size"),
        (["--size", "4000x100"], "--size must be from"),
        (["--style", "nosuch.toml"], "nosuch.toml"),
        (["--port", "70000"], "--port"),
    ],
)
def test_view_refuses_bad_input_in_one_line(arguments, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["view", "--no-browser", *arguments]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
