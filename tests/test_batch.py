"""Batch rendering: inputs, the local pool (one renderer per worker process), failures
reported and skipped, the manifest, skipping complete outputs, --force, and Ray."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from cli_harness import run_in_process

from vkhatch.app.batch import collect_jobs, is_complete
from vkhatch.errors import InputError

SIZE = ["--size", "64x48"]


def make_meshes(folder: Path) -> None:
    """Five small meshes in three formats (two in a subfolder), a broken OBJ and a text file."""
    (folder / "sub").mkdir(parents=True)
    trimesh.creation.icosphere(subdivisions=2).export(folder / "sphere.ply")
    trimesh.creation.box().export(folder / "box.obj")
    trimesh.creation.torus(1.0, 0.3).export(folder / "torus.stl")
    trimesh.creation.cylinder(0.5, 1.5).export(folder / "sub" / "cylinder.ply")
    trimesh.creation.capsule(1.0, 0.4).export(folder / "sub" / "capsule.obj")
    (folder / "broken.obj").write_text("v 1 2\nf 1 2 3\n")
    (folder / "notes.txt").write_text("not a mesh")


@pytest.fixture(scope="module")
def meshes(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("batch") / "meshes"
    make_meshes(folder)
    return folder


def manifest(outdir: Path) -> list[dict]:
    return [json.loads(line) for line in (outdir / "manifest.jsonl").read_text().splitlines()]


def pictures(outdir: Path) -> dict[str, np.ndarray]:
    return {str(p.relative_to(outdir)): iio.imread(p) for p in sorted(outdir.rglob("*.png"))}


@pytest.fixture(scope="module")
def pool_run(meshes) -> tuple[Path, object]:
    """The folder rendered by a local pool of two worker processes."""
    outdir = meshes.parent / "pool"
    result = run_in_process(["batch", str(meshes), "-o", str(outdir), *SIZE, "--workers", "2"], meshes.parent)
    return outdir, result


def test_the_pool_renders_every_mesh_and_skips_the_broken_one(pool_run, meshes):
    outdir, result = pool_run
    assert result.returncode == 1, result.stderr + result.crash  # some files failed
    errors = result.stderr.splitlines()
    assert len(errors) == 1 and "broken.obj" in errors[0] and errors[0].endswith("(skipped)"), result.stderr
    assert "5 rendered, 0 skipped (complete), 1 failed of 6 files" in result.stdout
    records = manifest(outdir)
    assert [Path(r["input"]).name for r in records] == [
        "box.obj",
        "broken.obj",
        "sphere.ply",
        "capsule.obj",
        "cylinder.ply",
        "torus.stl",
    ]  # input order: the folder sorted by path
    assert {r["status"] for r in records if "broken" not in r["input"]} == {"ok"}
    (broken,) = [r for r in records if "broken" in r["input"]]
    assert broken["status"] == "failed" and "broken.obj" in broken["error"] and broken["time"] >= 0
    assert set(records[0]) == {"input", "output", "status", "error", "time"}
    assert sorted(pictures(outdir)) == ["box.png", "sphere.png", "sub/capsule.png", "sub/cylinder.png", "torus.png"]
    for picture in pictures(outdir).values():
        assert picture.shape == (48, 64, 3) and (picture < 128).mean() > 0.01


def test_one_process_draws_the_same_pictures_with_one_renderer(pool_run, meshes, tmp_path):
    from vkhatch.app.batch import BatchSettings, run_batch

    jobs = collect_jobs([meshes], tmp_path / "one")
    summary = run_batch(jobs, BatchSettings(size=(64, 48)), workers=1)
    assert summary.rendered == 5 and summary.failed == 1
    assert {r["renderers_made"] for r in summary.records} == {1}  # one renderer for every file
    one, pool = pictures(tmp_path / "one"), pictures(pool_run[0])
    assert sorted(one) == sorted(pool)
    assert all(np.array_equal(one[name], pool[name]) for name in one)


def test_pool_workers_keep_one_renderer_each(meshes, tmp_path):
    from vkhatch.app.batch import BatchSettings, run_batch

    summary = run_batch(collect_jobs([meshes], tmp_path / "out"), BatchSettings(size=(32, 24)), workers=2)
    by_process: dict[int, list[int]] = {}
    for record in summary.records:
        by_process.setdefault(record["pid"], []).append(record["renderers_made"])
    assert 1 <= len(by_process) <= 2
    assert all(max(made) == 1 for made in by_process.values())  # each worker made one renderer for all its files
    assert not any(record.get("validation") for record in summary.records)


def test_rerun_skips_complete_outputs_and_force_redoes_them(pool_run, meshes, tmp_path):
    outdir = tmp_path / "again"
    shutil.copytree(pool_run[0], outdir)
    (outdir / "torus.png").write_bytes((outdir / "torus.png").read_bytes()[:200])  # a truncated picture
    assert not is_complete(outdir / "torus.png", (64, 48)) and is_complete(outdir / "box.png", (64, 48))
    assert not is_complete(outdir / "box.png", (65, 48))  # another size is not this batch's picture
    result = run_in_process(["batch", str(meshes), "-o", str(outdir), *SIZE, "--quiet"], tmp_path)
    assert result.returncode == 1 and result.stdout == ""
    status = {Path(r["input"]).name: r["status"] for r in manifest(outdir)}
    assert status == {
        "box.obj": "skipped", "broken.obj": "failed", "sphere.ply": "skipped",
        "capsule.obj": "skipped", "cylinder.ply": "skipped", "torus.stl": "ok",
    }  # fmt: skip
    assert np.array_equal(iio.imread(outdir / "torus.png"), pictures(pool_run[0])["torus.png"])
    result = run_in_process(["batch", str(meshes), "-o", str(outdir), *SIZE, "--force"], tmp_path)
    assert "5 rendered, 0 skipped" in result.stdout
    assert [r["status"] for r in manifest(outdir)].count("ok") == 5


def test_inputs_are_files_folders_and_globs(meshes, tmp_path):
    jobs = collect_jobs([meshes / "box.obj", str(meshes / "sub" / "*.ply"), meshes / "sub"], tmp_path / "o")
    assert [(Path(j.input).name, Path(j.output).relative_to(tmp_path / "o").as_posix()) for j in jobs] == [
        ("box.obj", "box.png"),
        ("cylinder.ply", "cylinder.png"),
        ("capsule.obj", "capsule.png"),
    ]  # each file once
    other = tmp_path / "other"
    other.mkdir()
    shutil.copy(meshes / "box.obj", other / "box.obj")
    trimesh.creation.box().export(other / "box.ply")
    jobs = collect_jobs([meshes / "box.obj", other / "box.obj", other / "box.ply"], tmp_path / "o")
    assert [Path(j.output).name for j in jobs] == ["box.png", "box.obj.png", "box.ply.png"]  # no output shared
    with pytest.raises(InputError, match="matches no file"):
        collect_jobs([str(meshes / "*.fbx")], tmp_path / "o")
    with pytest.raises(InputError, match="does not exist"):
        collect_jobs([meshes / "nosuch.obj"], tmp_path / "o")


@pytest.mark.parametrize(
    "args, message",
    [
        (["nosuch/", "-o", "out"], "'nosuch/' does not exist"),
        (["meshes/*.xyz", "-o", "out"], "matches no file"),
        (["meshes", "-o", "meshes/box.obj"], "is a file, not a folder"),
        (["meshes", "-o", "missing/out"], "does not exist"),
        (["meshes", "-o", "out", "--workers", "0"], "--workers"),
        (["meshes", "-o", "out", "--size", "1x"], "--size"),
        (["meshes", "-o", "out", "--style", "nosuch"], "nosuch"),
        (["", "-o", "out"], "an input is an empty name"),  # was the current folder, rendered
        (["meshes/box.obj", "-o", "out", "--size", "99999x16"], "exceeds the device limit"),  # was exit 3, two lines
    ],
)
def test_batch_bad_input_is_one_line_and_leaves_nothing(meshes, args, message):
    before = sorted(meshes.parent.rglob("*"))
    result = run_in_process(["batch", *args], meshes.parent)
    assert result.returncode == 2, result.stderr + result.crash
    assert len(result.stderr.splitlines()) == 1 and message in result.stderr, result.stderr
    assert sorted(meshes.parent.rglob("*")) == before


def test_ray_renders_the_same_pictures_as_the_local_pool(pool_run, meshes, tmp_path):
    """A local Ray runtime (started by the command, on loopback, two CPUs) runs the batch as
    Ray tasks: the same records and pictures as the local pool, and the same failure."""
    pytest.importorskip("ray")
    import ray

    outdir = tmp_path / "ray"
    result = run_in_process(["batch", str(meshes), "-o", str(outdir), *SIZE, "--ray", "--workers", "2"], tmp_path)
    assert not ray.is_initialized()  # the command shut its runtime down
    assert result.returncode == 1, result.stderr + result.crash
    assert "5 rendered, 0 skipped (complete), 1 failed of 6 files" in result.stdout
    assert len(result.stderr.splitlines()) == 1 and "broken.obj" in result.stderr, result.stderr
    ray_records, pool_records = manifest(outdir), manifest(pool_run[0])
    assert [(Path(r["input"]).name, r["status"]) for r in ray_records] == [
        (Path(r["input"]).name, r["status"]) for r in pool_records
    ]
    ray_pictures, pool_pictures = pictures(outdir), pictures(pool_run[0])
    assert sorted(ray_pictures) == sorted(pool_pictures)
    for name, picture in ray_pictures.items():
        assert np.array_equal(picture, pool_pictures[name]), name


EXAMPLE_SCENE = Path(__file__).resolve().parents[1] / "docs" / "example_scene.toml"


def test_scene_files_render_as_their_scenes_beside_meshes(meshes, tmp_path):
    """A .toml input is rendered as its scene (its objects' styles, camera, lights, paper),
    as `vkhatch render SCENE` draws it; the mesh files after it keep the batch's style (the
    scene ran on a renderer of its own); a scene file that does not load fails alone."""
    scene = tmp_path / "still_life.toml"
    shutil.copy(EXAMPLE_SCENE, scene)
    (tmp_path / "broken.toml").write_text("[[object]]\nmesh = 'teapot'\ncolour = 1\n")
    sphere = meshes / "sphere.ply"
    outdir = tmp_path / "out"
    result = run_in_process(
        [
            "batch",
            str(scene),
            str(tmp_path / "broken.toml"),
            str(sphere),
            "-o",
            str(outdir),
            *SIZE,
            "--style",
            "pencil",
        ],
        tmp_path,
    )
    assert result.returncode == 1, result.stderr + result.crash  # the broken scene file failed
    note, *errors = result.stderr.splitlines()
    assert note.startswith("vkhatch: note: scene files keep their objects' own styles"), result.stderr
    assert len(errors) == 1 and "broken.toml" in errors[0] and "colour" in errors[0], result.stderr
    assert [r["status"] for r in manifest(outdir)] == ["ok", "failed", "ok"]
    for args, name in (([str(scene)], "still_life.png"), ([str(sphere), "--style", "pencil"], "sphere.png")):
        expected = run_in_process(["render", *args, "-o", f"alone_{name}", *SIZE], tmp_path)
        assert expected.returncode == 0, expected.stderr + expected.crash
        np.testing.assert_array_equal(iio.imread(outdir / name), iio.imread(tmp_path / f"alone_{name}"))
    assert tuple(iio.imread(outdir / "still_life.png")[0, 0]) == (255, 250, 240)  # the file's paper
