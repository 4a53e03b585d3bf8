"""Batch rendering: every mesh file of some inputs rendered once, to OUTDIR/NAME.png.
A TOML scene file named as an input (or matched by a glob) is rendered as its scene: every
object in its own style, with its own camera, lights and paper; the batch's look settings
are for mesh files.

    from vkhatch.app.batch import BatchSettings, collect_jobs, run_batch
    jobs = collect_jobs(["meshes/", "more/*.ply"], "out")
    summary = run_batch(jobs, BatchSettings(size=(512, 512)), workers=2)   # or ray=True

Each worker process (a local pool started with the spawn method, or Ray worker processes)
holds one Renderer for all the files it is given; a file that fails is reported in its
record and skipped, the others go on. Outputs that are already there and complete are
skipped unless `force`. `write_manifest` writes one JSON line per input: input, output,
status ("ok", "skipped", "failed"), error, time.
"""

from __future__ import annotations

import glob
import json
import os
import signal
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from vkhatch.app.animation import settle
from vkhatch.errors import DeviceError, InputError, VkhatchError
from vkhatch.gpu import validation
from vkhatch.io.mesh_file import load_mesh, mesh_formats
from vkhatch.io.output import write_image_atomically
from vkhatch.io.scene_file import load_scene
from vkhatch.io.style_file import as_style
from vkhatch.model.light import Light, Material
from vkhatch.model.style import HatchingStyle
from vkhatch.plan.scene import scene_quality
from vkhatch.rendering.renderer import Renderer

MANIFEST = "manifest.jsonl"
GLOB_CHARS = set("*?[")


@dataclass(frozen=True)
class BatchSettings:
    """What every picture of a batch shares; sent to the workers (it pickles)."""

    size: tuple[int, int] = (1920, 1080)
    style: HatchingStyle = field(default_factory=lambda: as_style(None))  # the default style, as the CLI's
    material: Material = field(default_factory=Material)
    lights: tuple[Light, ...] | None = None
    device: str | int | None = None


@dataclass(frozen=True)
class Job:
    input: str
    output: str


# -- inputs -------------------------------------------------------------------------------------


def _mesh_suffixes() -> set[str]:
    return {f".{name}" for name in mesh_formats()}


def is_scene_job(job: Job) -> bool:
    """A TOML scene file (glTF files are meshes here: their nodes merged into one)."""
    return Path(job.input).suffix.lower() == ".toml"


def _scan_folder(folder: Path, suffixes: set[str]) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.is_file() and p.suffix.lower() in suffixes)


def collect_jobs(inputs: Sequence[str | os.PathLike], outdir: str | os.PathLike) -> list[Job]:
    """Files (rendered whatever their suffix: a file that is no mesh is reported as failed;
    a .toml file as a scene), folders (every file with a mesh format's suffix, recursively;
    outputs keep the relative folders) and globs. An input that names nothing is refused; so is a batch of no files.
    Two inputs that would share an output name get the input's suffix in theirs (a.ply.png)."""
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise InputError(f"output {str(outdir)!r} is a file, not a folder")
    if not outdir.exists() and not outdir.parent.is_dir():
        raise InputError(f"output folder {str(outdir.parent)!r} does not exist")
    suffixes = _mesh_suffixes()
    found: list[tuple[Path, Path]] = []  # (input, output relative to outdir)
    for entry in inputs:
        text = os.fspath(entry)
        if not text:  # Path("") is the current folder: an empty name is a mistake, not "render everything here"
            raise InputError("an input is an empty name")
        path = Path(text)
        if path.is_dir():
            found += [(p, p.relative_to(path).with_suffix(".png")) for p in _scan_folder(path, suffixes)]
        elif path.is_file():
            found.append((path, Path(path.name).with_suffix(".png")))
        elif GLOB_CHARS & set(text) and (matches := sorted(glob.glob(text, recursive=True))):
            for match in map(Path, matches):
                if match.is_dir():
                    found += [(p, p.relative_to(match).with_suffix(".png")) for p in _scan_folder(match, suffixes)]
                elif match.is_file():
                    found.append((match, Path(match.name).with_suffix(".png")))
        else:
            what = "matches no file" if GLOB_CHARS & set(text) else "does not exist"
            raise InputError(f"input {text!r} {what}")
    jobs: list[Job] = []
    seen_inputs: set[Path] = set()
    taken: set[Path] = set()
    for source, relative in found:
        resolved = source.resolve()
        if resolved in seen_inputs:
            continue
        seen_inputs.add(resolved)
        output = relative
        if output in taken:
            output = relative.with_name(f"{source.name}.png")
        counter = 2
        while output in taken:
            output = relative.with_name(f"{relative.stem}-{counter}.png")
            counter += 1
        taken.add(output)
        jobs.append(Job(str(source), str(outdir / output)))
    if not jobs:
        raise InputError(f"no mesh files in {', '.join(repr(os.fspath(i)) for i in inputs)}")
    return jobs


def is_complete(output: str | os.PathLike, size: tuple[int, int]) -> bool:
    """The output is a whole PNG (every chunk's checksum holds) of the batch's size. Outputs
    are renamed into place only when written, so a partial one means something else wrote it."""
    from PIL import Image

    try:
        with Image.open(output) as image:
            if image.format != "PNG" or image.size != tuple(size):
                return False
            image.verify()
        return True
    except Exception:  # noqa: BLE001 - anything unreadable is incomplete
        return False


# -- the worker side: one renderer per process, reused for every file -----------------------------

_worker: dict = {}


def _ignore_interrupts() -> None:
    """Pool workers: Ctrl-C is the parent's to handle (it stops the pool)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _renderer_for(settings: BatchSettings, scene=None):
    """This process's renderer for mesh files, made on its first file (or when the batch
    settings change). Scene files get renderers of their own, one per quality their objects
    ask for (supersampling is a renderer's for its life), so that a scene
    never leaves its styles on the mesh files' renderer."""
    if _worker.get("settings") != settings:
        close_worker_renderer()
    renderers = _worker.setdefault("renderers", {})
    key = ("mesh",) if scene is None else ("scene", scene_quality(scene))
    if key not in renderers:
        if scene is None:
            renderer = Renderer(settings.size, style=settings.style, device=settings.device)
            renderer.set_material(settings.material)
        else:
            renderer = Renderer(settings.size, device=settings.device, quality=key[1])
        renderers[key] = renderer
        _worker["settings"] = settings
        _worker["made"] = _worker.get("made", 0) + 1
    return renderers[key]


def close_worker_renderer() -> None:
    renderers = _worker.pop("renderers", {})
    _worker.pop("settings", None)
    for renderer in renderers.values():
        settle(renderer)  # an interrupted frame may still be executing
        renderer.close()


def render_job(job: Job, settings: BatchSettings) -> dict:
    """Render one file; never raises: the record says what happened. `fatal` is set when no
    renderer could be made: "device" (no device), or "input" (settings no renderer takes, such
    as a size beyond the device's limit); the batch stops then."""
    import vulkan as vk

    start = time.perf_counter()
    record = {"input": job.input, "output": job.output, "status": "ok", "error": None}
    scene = None
    try:
        if is_scene_job(job):  # read before any device work: a bad file fails alone
            scene = load_scene(job.input)
    except Exception as exc:  # noqa: BLE001 - one failing file is reported and skipped
        record.update(status="failed", error=_describe(exc))
        return _finish(record, start)
    try:
        renderer = _renderer_for(settings, scene)
    except InputError as exc:  # the mesh files' renderer: every one would fail alike; a scene's: this scene
        record.update(status="failed", error=str(exc), **({"fatal": "input"} if scene is None else {}))
    except Exception as exc:  # noqa: BLE001
        record.update(status="failed", error=f"device error: {_describe(exc)}", fatal="device")
    else:
        try:
            if scene is not None:
                renderer.set_scene(scene)
            else:
                renderer.set_mesh(load_mesh(job.input))
                renderer.set_lights(settings.lights if settings.lights is not None else (Light(),))
            picture = renderer.render()
            Path(job.output).parent.mkdir(parents=True, exist_ok=True)
            write_image_atomically(Path(job.output), picture)
        except Exception as exc:  # noqa: BLE001 - one failing file is reported and skipped
            device = isinstance(exc, (DeviceError, vk.VkError))
            record.update(status="failed", error=("device error: " if device else "") + _describe(exc))
            if device:
                close_worker_renderer()  # the next file gets a fresh renderer
    return _finish(record, start)


def _finish(record: dict, start: float) -> dict:
    """The record's time, validation messages and process facts."""
    record["time"] = round(time.perf_counter() - start, 4)
    record["validation"] = [str(m) for m in validation.take_all()]
    record["pid"] = os.getpid()
    record["renderers_made"] = _worker.get("made", 0)  # in this process for this batch so far: 1 for a whole batch
    return record


def _describe(exc: BaseException) -> str:
    if isinstance(exc, VkhatchError):
        return str(exc)
    if isinstance(exc, OSError):
        return f"{exc.strerror or exc}: {exc.filename or ''}".rstrip(": ")
    text = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    return f"{type(exc).__name__}: {text}".rstrip(": ")


# -- the parent side ------------------------------------------------------------------------------


@dataclass
class BatchSummary:
    records: list[dict]  # in input order, one per job
    wall_s: float
    stopped: str | None = None  # why the batch stopped early, if it did (no renderer could be made)
    stopped_by: str | None = None  # what stopped it: "device", or "input" (the batch's settings)

    def count(self, status: str) -> int:
        return sum(r["status"] == status for r in self.records)

    @property
    def rendered(self) -> int:
        return self.count("ok")

    @property
    def failed(self) -> int:
        return self.count("failed")

    @property
    def skipped(self) -> int:
        return self.count("skipped")


def _run_here(jobs: list[Job], settings: BatchSettings) -> Iterator[dict]:
    _worker["made"] = 0  # renderers_made counts this batch's, not an earlier batch's of this process
    try:
        for job in jobs:
            yield render_job(job, settings)
    finally:
        close_worker_renderer()


def _run_pool(jobs: list[Job], settings: BatchSettings, workers: int) -> Iterator[dict]:
    """A local pool of spawned processes (fork would copy a Vulkan instance's state). A worker
    that dies (a crash in the driver) fails the files it held; a fresh pool takes the rest."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    pending = list(reversed(jobs))
    context = multiprocessing.get_context("spawn")
    while pending:
        pool = ProcessPoolExecutor(workers, mp_context=context, initializer=_ignore_interrupts)
        running: dict = {}
        try:
            while pending or running:
                while pending and len(running) < 2 * workers:  # a small window: a crash loses few files
                    job = pending.pop()
                    running[pool.submit(render_job, job, settings)] = job
                done, _ = wait(running, return_when=FIRST_COMPLETED)
                for future in done:
                    job = running.pop(future)
                    try:
                        yield future.result()
                    except BrokenProcessPool:
                        raise
                    except Exception as exc:  # noqa: BLE001
                        yield _failed(job, _describe(exc))
        except BrokenProcessPool:
            for job in running.values():
                yield _failed(job, "the worker process rendering it died")
            continue
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
        return


def _failed(job: Job, error: str) -> dict:
    return {"input": job.input, "output": job.output, "status": "failed", "error": error, "time": 0.0}


def _run_ray(jobs: list[Job], settings: BatchSettings, workers: int | None, address: str | None) -> Iterator[dict]:
    """Ray tasks, at most `workers` in flight (default: the cluster's CPUs). Ray reuses its
    worker processes across tasks, and each keeps its renderer in a module global."""
    local = address is None and "RAY_ADDRESS" not in os.environ
    if local:
        # A runtime of our own, on this machine only: Ray would otherwise take the address of
        # a network interface for its node; on loopback its processes talk over 127.0.0.1.
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    try:
        import ray
    except ImportError:
        raise InputError("--ray needs the package ray: pip install 'vkhatch[ray]'") from None
    import logging

    started = False
    if not ray.is_initialized():
        options = dict(logging_level=logging.WARNING, log_to_driver=False)
        if local:
            from ray._private import ray_constants

            ray_constants.ENABLE_RAY_CLUSTER = os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] not in ("0", "false")
            # Its workers import the vkhatch this process does.
            checkout = str(Path(__file__).resolve().parents[1])
            path = os.pathsep.join(p for p in (checkout, os.environ.get("PYTHONPATH", "")) if p)
            options.update(
                num_cpus=workers or os.cpu_count(),
                include_dashboard=False,
                runtime_env={"env_vars": {"PYTHONPATH": path}},
            )
        elif address is not None:
            options["address"] = address
        try:
            ray.init(**options)
        except Exception as exc:  # noqa: BLE001 - unreachable cluster, bad address
            raise DeviceError(f"cannot start or reach Ray ({address or 'local'}): {_describe(exc)}") from None
        started = True
    try:
        limit = workers or max(1, int(ray.cluster_resources().get("CPU", 1)))
        task = ray.remote(num_cpus=1, max_retries=0)(render_job)
        shared = ray.put(settings)
        pending = list(reversed(jobs))
        running: dict = {}
        while pending or running:
            while pending and len(running) < limit:
                job = pending.pop()
                running[task.remote(job, shared)] = job
            done, _ = ray.wait(list(running), num_returns=1)
            for ref in done:
                job = running.pop(ref)
                try:
                    yield ray.get(ref)
                except Exception as exc:  # noqa: BLE001 - a worker that died
                    yield _failed(job, f"the Ray task failed ({type(exc).__name__})")
    finally:
        if started:
            ray.shutdown()


def run_batch(
    jobs: Sequence[Job],
    settings: BatchSettings,
    workers: int = 1,
    force: bool = False,
    ray: bool = False,
    ray_address: str | None = None,
    on_record: Callable[[dict], None] | None = None,
) -> BatchSummary:
    """Render `jobs`: in this process (`workers=1`), in a local pool of `workers` processes,
    or as Ray tasks (`ray=True`; `ray_address` for a cluster, else a local runtime or the
    one already initialized). `on_record` sees each record as it arrives (skips first)."""
    start = time.perf_counter()
    jobs = list(jobs)
    records: dict[int, dict] = {}
    todo: list[Job] = []
    for index, job in enumerate(jobs):
        if not force and is_complete(job.output, settings.size):
            records[index] = {"input": job.input, "output": job.output, "status": "skipped", "error": None, "time": 0.0}
            if on_record is not None:
                on_record(records[index])
        else:
            todo.append(job)
    # Ray workers get absolute paths (a worker's folder need not be this one); records name the jobs as given.
    index_of = {id(job): i for i, job in enumerate(jobs)}
    sent = [Job(os.path.abspath(job.input), os.path.abspath(job.output)) for job in todo] if ray else todo
    by_key = {(s.input, s.output): index_of[id(job)] for s, job in zip(sent, todo, strict=True)}
    stopped = stopped_by = None
    if todo:
        if ray:
            results = _run_ray(sent, settings, workers, ray_address)
        elif workers > 1:
            results = _run_pool(sent, settings, min(workers, len(sent)))
        else:
            results = _run_here(sent, settings)
        try:
            for record in results:
                index = by_key[(record["input"], record["output"])]
                record.update(input=jobs[index].input, output=jobs[index].output)
                records[index] = record
                if on_record is not None:
                    on_record(record)
                if record.get("fatal"):
                    stopped, stopped_by = record["error"], record["fatal"]
                    break
        finally:
            if hasattr(results, "close"):
                results.close()
    ordered = [records[i] for i in sorted(records)]
    return BatchSummary(ordered, time.perf_counter() - start, stopped, stopped_by)


def manifest_lines(records: Iterable[dict]) -> list[str]:
    keys = ("input", "output", "status", "error", "time")
    return [json.dumps({key: record.get(key) for key in keys}) for record in records]


def write_manifest(path: str | os.PathLike, records: Iterable[dict]) -> None:
    """JSON lines, written to a temporary file and renamed into place."""
    path = Path(path)
    text = "".join(line + "\n" for line in manifest_lines(records))
    fd, tmp = tempfile.mkstemp(prefix=".vkhatch-", suffix=".jsonl", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as handle:
            handle.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def validation_lines(record: dict) -> list[str]:
    return list(record.get("validation") or [])
