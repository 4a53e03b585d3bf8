"""Turntables: orbits, the writers (MP4, GIF, PNG frames), the writer thread, the CLI's
bad input, interruption and progress bar."""

from __future__ import annotations

import dataclasses
import fcntl
import os
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from cli_harness import run_in_process, subprocess_env

from vkhatch import Renderer, load_mesh
from vkhatch.app.animation import AsyncWriter, FrameWriter, orbit, orbit_frames, turntable
from vkhatch.errors import InputError
from vkhatch.io.scene_file import load_scene
from vkhatch.model.presets import PRESETS
from vkhatch.model.scene import Scene, SceneObject
from vkhatch.plan.scene import scene_framing

SIZE = (64, 48)


@pytest.fixture(scope="module")
def teapot():
    return load_mesh(None)


def test_light_orbit_reruns_only_compute_passes(gpu, teapot):
    frames = orbit(teapot, SIZE, 6, kind="light")
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(teapot)
        pictures = list(orbit_frames(renderer, frames))
        assert renderer.stats["raster_passes"] == 1  # the first frame's G-buffer serves them all
        assert renderer.stats["frames"] == 6
    assert all(not np.array_equal(a, b) for a, b in zip(pictures, pictures[1:], strict=False))  # the light moved


def test_camera_orbit_keeps_the_mesh_in_frame_at_one_distance(gpu, teapot):
    frames = orbit(teapot, SIZE, 8, kind="camera")
    distances = {round(float(np.linalg.norm(np.subtract(f.camera.eye, f.camera.target))), 9) for f in frames}
    assert len(distances) == 1
    assert [f.angle for f in frames] == [i * 45.0 for i in range(8)]  # a full turn loops
    with Renderer(SIZE, context=gpu) as renderer:
        renderer.set_mesh(teapot)
        pictures = list(orbit_frames(renderer, frames))
        assert renderer.stats["raster_passes"] == 8
    for picture in pictures:
        border = np.concatenate([picture[0], picture[-1], picture[:, 0], picture[:, -1]])
        assert (border == 255).all(), "the mesh touches the frame's edge"
        assert (picture < 128).mean() > 0.02  # and is drawn


def test_partial_orbit_ends_on_its_angle(teapot):
    assert [f.angle for f in orbit(teapot, SIZE, 5, degrees=90)] == [0.0, 22.5, 45.0, 67.5, 90.0]
    with pytest.raises(InputError, match="frames"):
        orbit(teapot, SIZE, 0)
    with pytest.raises(InputError, match="orbit"):
        orbit(teapot, SIZE, 3, kind="zoom")


@pytest.fixture(scope="module")
def api_pictures():
    """The pictures the CLI's default turntable at 64x48 should write (6 frames)."""
    return turntable(None, None, frames=6, size=SIZE).pictures


def test_cli_turntable_writes_mp4_gif_and_frames(tmp_path, api_pictures):
    import imageio_ffmpeg

    for name in ("spin.mp4", "spin.gif", "frames"):
        result = run_in_process(["turntable", "-o", name, "--frames", "6", "--size", "64x48"], tmp_path)
        assert result.returncode == 0, result.stderr + result.crash
        assert result.stderr == ""  # not a terminal: no progress bar
        assert result.stdout.startswith(f"wrote {name} (")
    reader = imageio_ffmpeg.read_frames(str(tmp_path / "spin.mp4"))
    meta = next(reader)
    decoded = [np.frombuffer(f, np.uint8).reshape(48, 64, 3) for f in reader]
    assert meta["size"] == SIZE and meta["fps"] == 30 and len(decoded) == 6
    for frame, picture in zip(decoded, api_pictures, strict=True):  # lossy, but the same pictures
        assert np.abs(frame.astype(int) - picture).mean() < 12
    gif = iio.imread(tmp_path / "spin.gif", index=None)
    gif = gif if gif.ndim == 4 else np.repeat(gif[..., None], 3, axis=3)
    assert gif.shape == (6, 48, 64, 3)
    assert all(np.array_equal(g, p) for g, p in zip(gif, api_pictures, strict=True))  # grey levels: lossless
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == [f"frame_{i:04d}.png" for i in range(6)]
    for name, picture in zip(names, api_pictures, strict=True):
        assert np.array_equal(iio.imread(tmp_path / "frames" / name), picture)
    # An earlier run's frames are replaced whole; nothing temporary is left beside them.
    result = run_in_process(["turntable", "-o", "frames", "--frames", "3", "--size", "64x48", "--quiet"], tmp_path)
    assert result.returncode == 0 and result.stdout == ""
    assert len(list((tmp_path / "frames").iterdir())) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "spin.gif", "spin.mp4"]


@pytest.mark.parametrize(
    "size, frames, style",
    [
        ((160, 120), 3, None),
        ((160, 120), 6, None),
        ((64, 48), 4, None),
        ((64, 48), 3, "pointillism"),
        ((80, 60), 5, "pointillism"),
    ],
)
def test_gif_frames_share_one_mode_and_read_back(tmp_path, size, frames, style):
    """Pillow's optimizer gave some grey frames a palette of their own (mode P among L frames),
    which imageio refused ("No packer found from P to L"). Every frame is now written in one mode."""
    args = ["turntable", "-o", "t.gif", "--frames", str(frames), "--size", f"{size[0]}x{size[1]}", "--quiet"]
    result = run_in_process(args + (["--style", style] if style else []), tmp_path)
    assert result.returncode == 0, result.stderr + result.crash
    gif = iio.imread(tmp_path / "t.gif", index=None)
    gif = gif if gif.ndim == 4 else np.repeat(gif[..., None], 3, axis=3)
    assert gif.shape == (frames, size[1], size[0], 3)
    pictures = turntable(None, None, frames=frames, size=size, style=style).pictures
    for g, p in zip(gif, pictures, strict=True):
        if style is None:
            assert np.array_equal(g, p)  # grey levels: lossless
        else:
            assert np.abs(g.astype(int) - p).mean() < 8  # one shared 256-colour palette


def test_odd_sizes_make_an_mp4(tmp_path):
    import imageio_ffmpeg

    result = run_in_process(
        ["turntable", "-o", "odd.mp4", "--frames", "2", "--size", "33x21", "--orbit", "light"], tmp_path
    )
    assert result.returncode == 0, result.stderr
    meta = next(imageio_ffmpeg.read_frames(str(tmp_path / "odd.mp4")))
    assert meta["size"] == (34, 22)  # H.264 4:2:0 needs even sides: the last row and column repeat


@pytest.mark.parametrize(
    "args, message",
    [
        (["-o", "spin.avi"], "must end in .mp4 or .gif"),
        (["-o", "missing/spin.mp4"], "does not exist"),
        (["-o", "taken.mp4"], "is a folder"),
        (["-o", "busy"], "holds files other than"),
        (["--frames", "0"], "--frames"),
        (["--fps", "0"], "--fps"),
        (["--fps", "nan"], "--fps"),
        (["--fps", "1e-300", "-o", "spin.gif"], "--fps must be a number in [0.01, 240]"),  # was an OverflowError
        (["--elevation", "95"], "--elevation"),
        (["--orbit", "zoom"], "invalid choice"),
        (["--size", "0x10"], "image size"),
        (["nosuch.obj"], "does not exist"),
    ],
)
def test_turntable_bad_input_is_one_line_and_leaves_nothing(tmp_path, args, message):
    (tmp_path / "taken.mp4").mkdir()
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    before = sorted(tmp_path.rglob("*"))
    argv = ["turntable", "--frames", "2", "--size", "64x48", *args]
    if "-o" not in args:
        argv += ["-o", "spin.mp4"]
    result = run_in_process(argv, tmp_path)
    assert result.returncode == 2, result.stderr + result.crash
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr, result.stderr
    assert sorted(tmp_path.rglob("*")) == before


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_an_interrupted_turntable_leaves_no_video(tmp_path, signum):
    """Stopped while frames are being encoded: exit 130, nothing under the final name, and
    the temporary file is gone too."""
    process = subprocess.Popen(
        [sys.executable, "-m", "vkhatch", "turntable", "-o", "spin.mp4", "--frames", "3000", "--size", "64x48"],
        cwd=tmp_path,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        # A shell's background job inherits SIGINT ignored, and Python then keeps it ignored.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".vkhatch-*.mp4")) and time.monotonic() < deadline:
        time.sleep(0.05)
    time.sleep(0.5)  # a few frames in
    assert process.poll() is None, "the turntable ended before it could be interrupted"
    process.send_signal(signum)
    out, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert err.decode().strip().splitlines()[-1] == "vkhatch: interrupted"
    assert list(tmp_path.iterdir()) == []


def _read_pty(fd: int, process: subprocess.Popen) -> str:
    chunks = []
    while True:
        ready, _, _ = select.select([fd], [], [], 0.2)
        if ready:
            try:
                data = os.read(fd, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
        elif process.poll() is not None:
            break
    return b"".join(chunks).decode("utf-8", "replace")


@pytest.mark.parametrize("quiet", [False, True])
def test_progress_bar_only_on_a_terminal(tmp_path, quiet):
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))  # a terminal 100 columns wide
    args = ["turntable", "-o", "spin.gif", "--frames", "20", "--size", "64x48"] + (["--quiet"] if quiet else [])
    process = subprocess.Popen(
        [sys.executable, "-m", "vkhatch", *args],
        cwd=tmp_path,
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=slave,
    )
    os.close(slave)
    err = _read_pty(master, process)
    out = process.communicate(timeout=60)[0].decode()
    os.close(master)
    assert process.returncode == 0, err
    if quiet:
        assert err == "" and out == ""
    else:
        assert "/20 [" in err and "frame/s" in err, err  # tqdm's bar on the terminal (cleared at the end)
        assert out.startswith("wrote spin.gif")


class SlowWriter(FrameWriter):
    def __init__(self, delay: float, gate: threading.Event | None = None, fail_at: int | None = None) -> None:
        super().__init__(Path("unused"), 30.0)
        self.delay, self.gate, self.fail_at = delay, gate, fail_at
        self.committed = self.aborted = False

    def write(self, frame) -> None:
        if self.gate is not None:
            self.gate.wait(10)
        if self.fail_at is not None and self.frames == self.fail_at:
            raise OSError(28, "No space left on device")
        time.sleep(self.delay)
        self.frames += 1

    def commit(self) -> None:
        self.committed = True

    def abort(self) -> None:
        self.aborted = True


def test_encoding_overlaps_rendering():
    """The writer thread encodes a frame while the next one renders: with the writer held
    inside its first write, the renderer still hands over the next frames (no wall clock:
    a synchronous writer would block the second put until the gate opens, and fail)."""
    gate = threading.Event()
    writer = SlowWriter(0.0, gate=gate)
    sink = AsyncWriter(writer)
    sink.put(np.zeros((2, 2, 3), np.uint8))
    for _ in range(3):  # "rendering" the next frames while the first is still being written
        sink.put(np.zeros((2, 2, 3), np.uint8))
    assert writer.frames == 0  # none written yet: every put returned while the writer waited
    gate.set()
    sink.close()
    assert writer.frames == 4 and writer.committed


def test_the_queue_is_bounded_and_writer_errors_reach_the_renderer():
    gate = threading.Event()
    sink = AsyncWriter(SlowWriter(0.0, gate=gate), depth=3)
    put = []
    producer = threading.Thread(target=lambda: [put.append(sink.put(np.zeros(1))) for _ in range(10)], daemon=True)
    producer.start()
    time.sleep(0.4)
    assert len(put) <= 3 + 1  # the queue's depth, plus the frame the writer holds
    gate.set()
    producer.join(10)
    sink.close()
    assert len(put) == 10

    writer = SlowWriter(0.0, fail_at=2)
    sink = AsyncWriter(writer, depth=2)
    with pytest.raises(InputError, match="No space left on device"):
        for _ in range(50):
            sink.put(np.zeros(1))
            time.sleep(0.01)
    sink.abort()
    assert writer.aborted and not writer.committed


# -- scenes: every object in its own style --------------------------------------------------------

EXAMPLE_SCENE = Path(__file__).resolve().parents[1] / "docs" / "example_scene.toml"


def two_object_scene() -> Scene:
    """A teapot in hatch and a ball in ink beside it; no camera (the orbit frames both)."""
    beside = np.eye(4)
    beside[0, 3] = 4.0
    return Scene((SceneObject(load_mesh(None), style="hatch", name="teapot"),
                  SceneObject(load_mesh(trimesh.creation.icosphere(3, 1.0)), beside, "ink", name="ball")))  # fmt: skip


def test_a_scene_turntable_draws_every_object_in_its_own_style_in_frame(gpu):
    scene = two_object_scene()
    size = (96, 64)
    pictures = turntable(scene, None, frames=4, size=size).pictures
    frames = orbit(scene_framing(scene), size, 4)
    assert len({round(float(np.linalg.norm(np.subtract(f.camera.eye, f.camera.target))), 9) for f in frames}) == 1
    with Renderer(size, context=gpu) as renderer:
        for picture, frame in zip(pictures, frames, strict=True):
            renderer.set_scene(dataclasses.replace(scene, camera=frame.camera, lights=frame.lights))
            assert np.array_equal(picture, renderer.render())  # the orbit's camera, the scene's styles
            border = np.concatenate([picture[0], picture[-1], picture[:, 0], picture[:, -1]])
            assert (border == 255).all(), "an object touches the frame's edge"
        # One style for every object gives another picture: the scene's own styles were drawn.
        one_style = scene.with_every_object(style=PRESETS["hatch"])
        renderer.set_scene(dataclasses.replace(one_style, camera=frames[-1].camera, lights=frames[-1].lights))
        assert not np.array_equal(pictures[-1], renderer.render())


def test_cli_turntable_of_a_scene_file(tmp_path):
    result = run_in_process(["turntable", str(EXAMPLE_SCENE), "-o", "frames", "--frames", "3", "--size", "96x54"],
                            tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr + result.crash
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == [f"frame_{i:04d}.png" for i in range(3)]
    pictures = [iio.imread(tmp_path / "frames" / name) for name in names]
    assert all((p[0, 0] == (255, 250, 240)).all() for p in pictures)  # the file's paper
    assert len({p.tobytes() for p in pictures}) == 3  # the camera went round
    # A light orbit keeps the file's camera: its frames are the scene from that camera with
    # the lights turned about the scene's centre.
    result = run_in_process(["turntable", str(EXAMPLE_SCENE), "-o", "light", "--frames", "3", "--size", "96x54",
                             "--orbit", "light"], tmp_path)  # fmt: skip
    assert result.returncode == 0, result.stderr + result.crash
    lit = [iio.imread(tmp_path / "light" / f"frame_{i:04d}.png") for i in range(3)]
    scene = load_scene(EXAMPLE_SCENE)
    frames = orbit(scene_framing(scene), (96, 54), 3, "light", scene.lights)
    with Renderer((96, 54)) as renderer:
        for picture, frame in zip(lit, frames, strict=True):
            renderer.set_scene(dataclasses.replace(scene, lights=frame.lights))
            np.testing.assert_array_equal(picture, renderer.render())
    assert len({p.tobytes() for p in lit}) == 3


def test_a_scene_turntable_at_a_supersampling_quality(tmp_path):
    """high against draft: the same filter (the sampler), so only the 2x2 supersampling differs."""
    frames = {}
    for quality in ("draft", "high"):
        result = run_in_process(["turntable", str(EXAMPLE_SCENE), "-o", quality, "--frames", "2", "--size", "64x36",
                                 "--quality", quality], tmp_path)  # fmt: skip
        assert result.returncode == 0, result.stderr + result.crash
        frames[quality] = iio.imread(tmp_path / quality / "frame_0001.png")
    assert frames["high"].shape == (36, 64, 3)
    assert np.abs(frames["high"].astype(int) - frames["draft"]).mean() > 2  # antialiased
