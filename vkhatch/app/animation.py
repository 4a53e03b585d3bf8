"""Turntables: a camera or light orbit rendered with one Renderer and written to MP4, GIF or
a folder of numbered PNGs.

    import vkhatch
    vkhatch.turntable(None, "spin.mp4", frames=120, size=(640, 480))            # the teapot
    vkhatch.turntable("bunny.obj", "light.gif", frames=48, orbit="light")

Frames are encoded on a writer thread fed through a bounded queue, so encoding overlaps
rendering (ffmpeg itself runs as a process of its own). Every output is written under a
temporary name beside the final one and renamed into place when the last frame is in: an
interrupted or failed run leaves nothing under the final name.
"""

from __future__ import annotations

import dataclasses
import math
import os
import queue
import shutil
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal, get_args

import numpy as np

from vkhatch.errors import InputError
from vkhatch.io.mesh_file import load_mesh
from vkhatch.io.style_file import as_style
from vkhatch.model.camera import Camera, fit_camera
from vkhatch.model.light import Light, Material, as_material
from vkhatch.model.mesh import MeshData
from vkhatch.model.scene import Scene
from vkhatch.plan.scene import Framing, scene_framing, scene_quality
from vkhatch.plan.settings import as_lights, parse_size
from vkhatch.rendering.renderer import Renderer

Orbit = Literal["camera", "light"]  # what a turntable turns: the camera around the scene, or the lights
ORBITS: tuple[str, ...] = get_args(Orbit)
VIDEO_SUFFIXES = (".mp4", ".gif")
FRAME_PREFIX = "frame_"
TEMP_PREFIX = ".vkhatch-"


# -- orbits ---------------------------------------------------------------------------------


def orbit_angles(frames: int, degrees: float = 360.0) -> np.ndarray:
    """The angle of each frame in degrees from the start. A full turn loops (the frame after
    the last would be the first again); a partial one ends on `degrees`."""
    if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or frames < 1:
        raise InputError(f"frames must be a whole number >= 1, got {frames!r}")
    if not (isinstance(degrees, (int, float, np.number)) and math.isfinite(degrees)):
        raise InputError(f"degrees must be a finite number, got {degrees!r}")
    steps = frames if math.isclose(abs(degrees) % 360.0, 0.0) and degrees != 0 else max(frames - 1, 1)
    return np.arange(frames, dtype=np.float64) * (float(degrees) / steps)


def _rotate_y(vector: Sequence[float], degrees: float, center: Sequence[float] = (0.0, 0.0, 0.0)) -> tuple:
    """`vector` turned about the vertical axis (+y) through `center`, counter-clockwise seen from above."""
    a = math.radians(degrees)
    x, y, z = (float(v) - float(c) for v, c in zip(vector, center, strict=True))
    turned = (x * math.cos(a) + z * math.sin(a), y, -x * math.sin(a) + z * math.cos(a))
    return tuple(t + float(c) for t, c in zip(turned, center, strict=True))


def orbit_lights(lights: Sequence[Light], degrees: float, center: Sequence[float] = (0.0, 0.0, 0.0)) -> list[Light]:
    """The lights turned about the vertical axis through `center`: directions turn, point
    lights move around the axis."""
    turned = []
    for light in lights:
        if light.is_point:
            turned.append(
                Light(
                    position=_rotate_y(light.position, degrees, center),
                    intensity=light.intensity,
                    range=light.range,
                    shadows=light.shadows,
                )
            )
        else:
            turned.append(
                Light(direction=_rotate_y(light.direction, degrees), intensity=light.intensity, shadows=light.shadows)
            )
    return turned


def orbit_cameras(
    mesh: MeshData | Framing,
    size: Sequence[int],
    frames: int,
    degrees: float = 360.0,
    azimuth_deg: float = 30.0,
    elevation_deg: float = 22.0,
    fov_y_deg: float = 35.0,
) -> list[Camera]:
    """Cameras circling the mesh's bounding-box centre about the vertical axis at one
    distance: the nearest at which every vertex stays in frame from every angle of the orbit."""
    aspect = size[0] / size[1]
    angles = orbit_angles(frames, degrees)
    samples = np.linspace(0.0, float(degrees), 73)  # every 5 degrees of a full turn: between frames too
    if len(angles) <= 360:
        samples = np.concatenate([samples, angles])  # (beyond that the frames are closer than the samples)
    fitted = [fit_camera(mesh, aspect, azimuth_deg + a, elevation_deg, fov_y_deg) for a in samples]
    center = np.asarray(fitted[0].target)
    distance = max(float(np.linalg.norm(np.asarray(c.eye) - center)) for c in fitted)
    radius = max(mesh.radius, 1e-30)  # a floor for a single point only: tiny meshes keep planes of their size
    near, far = max(distance - 1.5 * radius, distance * 1e-3), distance + 1.5 * radius
    cameras = []
    el = math.radians(elevation_deg)
    for a in angles:
        az = math.radians(azimuth_deg + a)
        toward = np.array([math.sin(az) * math.cos(el), math.sin(el), math.cos(az) * math.cos(el)])
        eye = center + distance * toward
        cameras.append(Camera(eye=tuple(eye), target=tuple(center), fov_y_deg=fov_y_deg, near=near, far=far))
    return cameras


@dataclass(frozen=True)
class OrbitFrame:
    """What one frame of an orbit sets: the camera (None: the renderer's own framing) and the lights."""

    angle: float
    camera: Camera | None
    lights: tuple[Light, ...]


def orbit(
    mesh: MeshData | Framing,
    size: Sequence[int],
    frames: int,
    kind: str = "camera",
    lights: Sequence[Light] | None = None,
    degrees: float = 360.0,
    elevation_deg: float = 22.0,
) -> list[OrbitFrame]:
    """A turntable's frames (of a mesh, or of a scene's `scene_plan.scene_framing`).
    "camera": the camera circles the mesh and the lights go round
    with it, as if the mesh turned on a turntable under fixed lights (strokes, attached to
    the surface, turn with it). "light": the camera stays (the renderer's: the default
    framing, or a scene's own camera) and the lights circle the mesh, which re-runs only
    the compute passes."""
    if kind not in ORBITS:
        raise InputError(f"orbit must be one of {', '.join(ORBITS)}, got {kind!r}")
    lights = tuple(lights) if lights is not None else (Light(),)
    angles = orbit_angles(frames, degrees)
    center = tuple(float(c) for c in mesh.center)
    if kind == "light":
        return [OrbitFrame(float(a), None, tuple(orbit_lights(lights, float(a), center))) for a in angles]
    cameras = orbit_cameras(mesh, size, frames, degrees, elevation_deg=elevation_deg)
    return [
        OrbitFrame(float(a), camera, tuple(orbit_lights(lights, float(a), center)))
        for a, camera in zip(angles, cameras, strict=True)
    ]


def orbit_frames(renderer, frames: Sequence[OrbitFrame]) -> Iterator[np.ndarray]:
    """Render each orbit frame with `renderer` (its mesh set): a light orbit leaves the camera
    and G-buffer alone, so only the compute passes run after the first frame."""
    for frame in frames:
        if frame.camera is not None:
            renderer.set_camera(frame.camera)
        renderer.set_lights(frame.lights)
        yield renderer.render()


# -- writers --------------------------------------------------------------------------------


def output_kind(path: Path) -> str:
    """ "mp4", "gif", or "folder" (a path without a suffix, or an existing folder)."""
    suffix = path.suffix.lower()
    if suffix in VIDEO_SUFFIXES:
        return suffix[1:]
    if path.is_dir() or suffix == "":
        return "folder"
    raise InputError(
        f"output {str(path)!r} must end in .mp4 or .gif, or be a folder (no suffix) for numbered PNG frames"
    )


def _is_frame_folder(path: Path) -> bool:
    return all(
        entry.is_file() and entry.name.startswith(FRAME_PREFIX) and entry.suffix == ".png" for entry in path.iterdir()
    )


def check_output(path: str | os.PathLike) -> tuple[Path, str]:
    """Refuse an output that cannot be written before any rendering: a missing parent folder,
    a video path that is a folder, a frame folder holding anything but an earlier run's frames."""
    path = Path(path)
    kind = output_kind(path)
    if not path.parent.is_dir():
        raise InputError(f"output folder {str(path.parent)!r} does not exist")
    if kind != "folder" and path.is_dir():
        raise InputError(f"output {str(path)!r} is a folder")
    if kind == "folder" and path.exists():
        if not path.is_dir():
            raise InputError(f"output {str(path)!r} is a file, not a folder for PNG frames")
        if not _is_frame_folder(path):
            raise InputError(f"output folder {str(path)!r} holds files other than {FRAME_PREFIX}NNNN.png frames")
    if not os.access(path.parent, os.W_OK):
        raise InputError(f"cannot write output {str(path)!r}: permission denied")
    return path, kind


def _even(frame: np.ndarray) -> np.ndarray:
    """H.264 in yuv420p needs even sides: repeat the last row / column where a side is odd."""
    height, width = frame.shape[:2]
    if height % 2 or width % 2:
        frame = np.pad(frame, ((0, height % 2), (0, width % 2), (0, 0)), mode="edge")
    return frame


class FrameWriter:
    """Writes frames to a temporary path beside `path`; `commit` renames it into place,
    `abort` removes it. `write` runs on the writer thread."""

    def __init__(self, path: Path, fps: float) -> None:
        self.path, self.fps = path, fps
        self.frames = 0

    def write(self, frame: np.ndarray) -> None:
        raise NotImplementedError

    def commit(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        raise NotImplementedError


class VideoFile(FrameWriter):
    """The shared part of MP4 and GIF: one temporary file renamed into place."""

    def __init__(self, path: Path, fps: float) -> None:
        super().__init__(path, fps)
        fd, tmp = tempfile.mkstemp(prefix=TEMP_PREFIX, suffix=path.suffix.lower(), dir=path.parent)
        os.close(fd)
        self.tmp = Path(tmp)

    def _finish(self) -> None:
        raise NotImplementedError

    def commit(self) -> None:
        try:
            self._finish()
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(self.tmp, 0o666 & ~umask)  # mkstemp makes 0600; a video gets the usual mode
            os.replace(self.tmp, self.path)
        finally:
            self.tmp.unlink(missing_ok=True)

    def abort(self) -> None:
        self.tmp.unlink(missing_ok=True)


class Mp4Writer(VideoFile):
    """H.264 (yuv420p, plays everywhere) through imageio-ffmpeg's ffmpeg, fed frame by frame."""

    def __init__(self, path: Path, fps: float, quality: float = 6.0) -> None:
        super().__init__(path, fps)
        self.quality = quality
        self._encoder = None

    def write(self, frame: np.ndarray) -> None:
        frame = _even(frame)
        if self._encoder is None:
            import imageio_ffmpeg

            height, width = frame.shape[:2]
            self._encoder = imageio_ffmpeg.write_frames(
                str(self.tmp),
                (width, height),
                fps=self.fps,
                codec="libx264",
                pix_fmt_in="rgb24",
                pix_fmt_out="yuv420p",
                quality=self.quality,
                macro_block_size=1,
                ffmpeg_log_level="error",
                output_params=["-preset", "veryfast", "-movflags", "+faststart"],  # medium took 2x longer here
            )
            self._encoder.send(None)  # start ffmpeg
        self._encoder.send(np.ascontiguousarray(frame))
        self.frames += 1

    def _finish(self) -> None:
        if self._encoder is None:
            raise InputError("no frames to write")
        encoder, self._encoder = self._encoder, None
        encoder.close()  # waits for ffmpeg to write the file

    def abort(self) -> None:
        if self._encoder is not None:
            encoder, self._encoder = self._encoder, None
            try:
                encoder.close()
            except Exception:  # noqa: BLE001 - the file is removed whatever ffmpeg said
                pass
        super().abort()


class GifWriter(VideoFile):
    """An endlessly looping GIF, every frame in one mode: all-grey turntables as 8-bit grey
    (lossless), colour ones as one adaptive palette shared by every frame; frame times are whole
    hundredths of a second (GIF's unit)."""

    def __init__(self, path: Path, fps: float) -> None:
        super().__init__(path, fps)
        self._frames: list[np.ndarray] = []  # grey frames kept as (h, w), colour ones as (h, w, 3)

    def write(self, frame: np.ndarray) -> None:
        if np.array_equal(frame[..., 0], frame[..., 1]) and np.array_equal(frame[..., 0], frame[..., 2]):
            self._frames.append(np.ascontiguousarray(frame[..., 0]))
        else:
            self._frames.append(np.ascontiguousarray(frame[..., :3]))
        self.frames += 1

    def _images(self) -> list:
        """The frames as Pillow images of one mode. Mixed modes (or per-frame palettes that Pillow's
        optimizer makes grey for some frames only) give GIFs that readers such as imageio refuse."""
        from PIL import Image

        if all(f.ndim == 2 for f in self._frames):
            return [Image.fromarray(f, mode="L") for f in self._frames]
        rgb = [np.repeat(f[..., None], 3, axis=2) if f.ndim == 2 else f for f in self._frames]
        sample = rgb[:: max(1, len(rgb) // 8)]  # a few frames spread over the orbit choose the palette
        palette = Image.fromarray(np.concatenate(sample, axis=0), mode="RGB").quantize(colors=256)
        return [Image.fromarray(f, mode="RGB").quantize(palette=palette, dither=Image.Dither.NONE) for f in rgb]

    def _finish(self) -> None:
        if not self._frames:
            raise InputError("no frames to write")
        duration = max(2, round(100.0 / self.fps)) * 10  # ms, in GIF's hundredths
        first, *rest = self._images()
        # optimize=False: the optimizer would give each frame a palette of its own, grey for some only.
        first.save(self.tmp, format="GIF", save_all=True, append_images=rest, duration=duration, loop=0, optimize=False)
        self._frames = []


class FrameFolder(FrameWriter):
    """frame_0000.png, frame_0001.png, ... in a temporary folder beside `path`, which replaces
    `path` (an earlier run's frames) at the end."""

    def __init__(self, path: Path, fps: float, frame_count: int) -> None:
        super().__init__(path, fps)
        self.digits = max(4, len(str(frame_count - 1)))
        self.tmp = Path(tempfile.mkdtemp(prefix=TEMP_PREFIX, dir=path.parent))

    def write(self, frame: np.ndarray) -> None:
        import imageio.v3 as iio

        iio.imwrite(self.tmp / f"{FRAME_PREFIX}{self.frames:0{self.digits}d}.png", frame)
        self.frames += 1

    def commit(self) -> None:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(self.tmp, 0o777 & ~umask)
        for entry in self.tmp.iterdir():
            os.chmod(entry, 0o666 & ~umask)
        old = None
        if self.path.exists():  # an earlier run's frames (check_output made sure): swap, then remove
            old = Path(tempfile.mkdtemp(prefix=TEMP_PREFIX, dir=self.path.parent))
            os.replace(self.path, old / "frames")
        os.replace(self.tmp, self.path)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self) -> None:
        shutil.rmtree(self.tmp, ignore_errors=True)


# Frames per second: a GIF frame lasts at most 655.35 s (hundredths in 16 bits), and past 240 a
# video player drops frames.
MIN_FPS, MAX_FPS = 0.01, 240.0


def open_writer(path: str | os.PathLike, fps: float = 30.0, frame_count: int = 1) -> FrameWriter:
    """The writer for `path`'s kind (checked as `check_output` does)."""
    path, kind = check_output(path)
    if not (isinstance(fps, (int, float, np.number)) and math.isfinite(fps) and MIN_FPS <= fps <= MAX_FPS):
        raise InputError(f"fps must be a number in [{MIN_FPS:g}, {MAX_FPS:g}], got {fps!r}")
    if kind == "mp4":
        return Mp4Writer(path, float(fps))
    if kind == "gif":
        return GifWriter(path, float(fps))
    return FrameFolder(path, float(fps), frame_count)


_STOP = object()


class AsyncWriter:
    """Frames go to `writer.write` on a thread of their own through a queue of `depth` frames:
    rendering the next frame overlaps encoding this one, and a writer slower than the renderer
    holds the renderer back instead of filling memory. A writer failure is raised by the next
    `put` (or by `close`)."""

    def __init__(self, writer: FrameWriter, depth: int = 4) -> None:
        self.writer = writer
        self.busy_s = 0.0  # time the writer thread spent writing
        self._queue: queue.Queue = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="vkhatch-writer", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            frame = self._queue.get()
            if frame is _STOP:
                return
            if self._error is not None:
                continue  # drain, so a blocked put() returns
            start = time.perf_counter()
            try:
                self.writer.write(frame)
            except BaseException as exc:  # noqa: BLE001 - handed to the rendering thread
                self._error = exc
            self.busy_s += time.perf_counter() - start

    def _raise(self) -> None:
        if self._error is not None:
            error, self._error = self._error, None
            if isinstance(error, OSError):
                raise InputError(f"cannot write output {str(self.writer.path)!r}: {error.strerror or error}") from None
            raise error

    def put(self, frame: np.ndarray) -> None:
        self._raise()
        while True:
            try:
                self._queue.put(frame, timeout=0.1)
                return
            except queue.Full:
                self._raise()

    def close(self) -> None:
        """Wait for the queued frames, then rename the output into place."""
        self._queue.put(_STOP)
        self._thread.join()
        self._raise()
        try:
            self.writer.commit()
        except OSError as exc:
            raise InputError(f"cannot write output {str(self.writer.path)!r}: {exc.strerror or exc}") from None

    def abort(self) -> None:
        """Stop and remove the temporary output (after an error or an interrupt)."""
        self._error = self._error or RuntimeError("aborted")
        try:
            while True:
                self._queue.get_nowait()
        except queue.Empty:
            pass
        self._queue.put(_STOP)
        self._thread.join()
        self.writer.abort()


# -- the whole run ----------------------------------------------------------------------------


@dataclass
class TurntableResult:
    path: Path | None
    frames: int
    size: tuple[int, int]
    render_s: float  # time spent in Renderer calls
    encode_s: float  # time the writer thread spent encoding (overlapped with rendering)
    wall_s: float  # the whole run, set-up excluded
    raster_passes: int
    pictures: list[np.ndarray] = field(default_factory=list)  # when no output was given


def progress_bar(total: int, description: str, enabled: bool | None = None, unit: str = "frame"):
    """A tqdm bar on stderr when it is a terminal (or `enabled`), else a silent stand-in."""
    if enabled is None:
        enabled = sys.stderr.isatty()
    from tqdm import tqdm

    return tqdm(total=total, desc=description, unit=unit, disable=not enabled, file=sys.stderr, leave=False)


def settle(renderer) -> None:
    """After an interrupt inside `render()` a frame may still be executing: wait for the device
    before the renderer is closed, so that it frees no command buffer still in use."""
    try:
        renderer.ctx.wait_idle()
    except Exception:  # noqa: BLE001 - closing goes on whatever the device says
        pass


def run_turntable(
    renderer,
    frames: Sequence[OrbitFrame],
    output: str | os.PathLike | None,
    fps: float = 30.0,
    progress: bool | None = None,
    on_frame: Callable[[int], None] | None = None,
) -> TurntableResult:
    """Render `frames` with `renderer` (mesh set) into `output` (None: keep the pictures)."""
    writer = AsyncWriter(open_writer(output, fps, len(frames))) if output is not None else None
    pictures: list[np.ndarray] = []
    raster_before = renderer.stats["raster_passes"]
    render_s = 0.0
    start = time.perf_counter()
    try:
        with progress_bar(len(frames), Path(output).name if output is not None else "turntable", progress) as bar:
            iterator = orbit_frames(renderer, frames)
            for index in range(len(frames)):
                t0 = time.perf_counter()
                picture = next(iterator)
                render_s += time.perf_counter() - t0
                if writer is not None:
                    writer.put(picture)
                else:
                    pictures.append(picture)
                bar.update(1)
                if on_frame is not None:
                    on_frame(index)
        if writer is not None:
            writer.close()
    except BaseException:
        if writer is not None:
            writer.abort()
        settle(renderer)
        raise
    return TurntableResult(
        path=Path(output) if output is not None else None,
        frames=len(frames),
        size=(renderer.width, renderer.height),
        render_s=render_s,
        encode_s=writer.busy_s if writer is not None else 0.0,
        wall_s=time.perf_counter() - start,
        raster_passes=renderer.stats["raster_passes"] - raster_before,
        pictures=pictures,
    )


def turntable(
    mesh=None,
    output: str | os.PathLike | None = None,
    frames: int = 120,
    fps: float = 30.0,
    orbit_kind: str = "camera",
    size: Sequence[int] = (960, 540),
    light=None,
    style=None,
    material: Material | None = None,
    degrees: float = 360.0,
    elevation_deg: float = 22.0,
    device: str | int | None = None,
    progress: bool | None = False,
) -> TurntableResult:
    """Render a turntable of `mesh` (None: the teapot; or a vkhatch.Scene, every object in its
    own style: `style`, `material` and `light`, where given, replace every object's and the
    scene's) to `output` (.mp4, .gif, or a folder for numbered PNGs); with `output=None` the
    pictures are returned in the result."""
    size = parse_size(size)  # bad input fails before any device work
    if output is not None:
        check_output(output)
        if not (isinstance(fps, (int, float, np.number)) and math.isfinite(fps) and 0 < fps <= 240):
            raise InputError(f"fps must be a number in (0, 240], got {fps!r}")
    if isinstance(mesh, Scene):
        changes = {"style": as_style(style)} if style is not None else {}
        if material is not None:
            changes["material"] = as_material(material)
        scene = mesh.with_every_object(**changes)
        lights = as_lights(light) if light is not None else scene.lights
        plan = orbit(scene_framing(scene), size, frames, orbit_kind, lights, degrees, elevation_deg)
        with Renderer(size, device=device, quality=scene_quality(scene)) as renderer:
            renderer.set_scene(dataclasses.replace(scene, lights=lights))
            return run_turntable(renderer, plan, output, fps, progress)
    mesh_data = load_mesh(mesh)
    style = as_style(style)
    material = as_material(material)
    lights = as_lights(light)
    plan = orbit(mesh_data, size, frames, orbit_kind, lights, degrees, elevation_deg)
    with Renderer(size, style=style, device=device) as renderer:
        renderer.set_material(material)
        renderer.set_mesh(mesh_data)
        return run_turntable(renderer, plan, output, fps, progress)
