"""The command line under malformed input: generated meshes (random bytes, empty, truncated,
wrong indices, NaN and infinite coordinates, degenerate), style files, stroke images and
option strings; and (tests/fuzz_inputs.py) scene files, glTF files, batch folders and
turntable options, each key or field of a valid one missing, of the wrong type, NaN,
infinite, huge, tiny or beyond float32, the files truncated or of the wrong magic. Every
case must end in one of three ways:

- error: exit status 2, exactly one line on stderr naming the problem, no new file in the
  folder (not the picture, not a temporary file);
- warning (an empty picture): exit status 0, exactly one warning line, the picture written;
- (only where a malformed file may still hold a valid mesh) a clean render: status 0, no stderr.

and never a traceback or a validation message. Cases run in-process through
`vkhatch.app.cli.main` (tests/cli_harness.py); a sample also runs as real processes, to show
that the in-process harness reports what a process would. The scene files the reader accepts
are drawn by one in-process `vkhatch batch` (a whole picture each, or one line naming the
file); those it refuses run as `vkhatch render`, whose one line must be the reader's. A batch
refused as a whole is one line, exit 2, nothing written; a file refused within it one line
naming it, exit 1, no picture for it.
"""

from __future__ import annotations

import contextlib
import io
import json
import zipfile
from dataclasses import dataclass
from pathlib import Path

import fuzz_inputs
import imageio.v3 as iio
import numpy as np
import pytest
import trimesh
from cli_harness import CliResult, run_in_process, run_subprocess
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from vkhatch.app.batch import is_complete
from vkhatch.errors import InputError
from vkhatch.io.scene_file import load_scene

ERROR, WARNING, ANY = "error", "warning", "any"
SIZE = ["--size", "16x16"]
MISSING_MESH = "missing-mesh.obj"  # valid options still end in an error, before any rendering


@dataclass(frozen=True)
class Case:
    id: str
    files: dict[str, bytes]  # written into the case's folder first ("name/" makes a folder)
    args: tuple[str, ...]  # after "render"; -o out.png and --size 16x16 are added unless given
    expect: str = ERROR
    mention: str | None = None  # text the error line must contain (usually the bad file's name)


def _bytes(text: str | bytes) -> bytes:
    return text.encode() if isinstance(text, str) else text


def _box_exports() -> dict[str, bytes]:
    box = trimesh.creation.box()
    exports = {ext: _bytes(box.export(file_type=ext)) for ext in ("obj", "stl", "off", "ply", "glb", "3mf")}
    exports["ascii.stl"] = _bytes(box.export(file_type="stl_ascii"))
    exports["ascii.ply"] = trimesh.exchange.ply.export_ply(box, encoding="ascii")
    exports["gltf"] = trimesh.exchange.gltf.export_gltf(trimesh.Scene(box), embed_buffers=True)["model.gltf"]
    return exports


def _zip_of(name: str, data: bytes) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr(name, data)
    return buffer.getvalue()


def _png(array: np.ndarray) -> bytes:
    return iio.imwrite("<bytes>", array, extension=".png")


def _binary_stl(triangles: np.ndarray) -> bytes:
    triangles = np.asarray(triangles, dtype="<f4").reshape(-1, 3, 3)
    records = np.zeros(len(triangles), dtype=[("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("attr", "<u2")])
    records["corners"] = triangles
    return b"\0" * 80 + np.uint32(len(triangles)).tobytes() + records.tobytes()


def mesh_cases() -> list[Case]:
    rng = np.random.default_rng(13)
    cases: list[Case] = []
    extensions = ["obj", "stl", "off", "ply", "glb", "gltf", "3mf", "zip", "tar.gz", "bz2", "xaml", "3dxml"]
    for ext in extensions:
        name = f"empty.{ext}"
        cases.append(Case(f"empty-{ext}", {name: b""}, (name,), mention=name))
        for length in (7, 3000):
            name = f"random{length}.{ext}"
            cases.append(Case(f"random-{ext}-{length}", {name: rng.bytes(length)}, (name,), mention=name))
    for ext in ("obj", "off", "ply", "stl", "gltf"):  # printable noise with the format's keywords
        words = ["v", "f", "vn", "vt", "OFF", "ply", "solid", "facet", "{", "}", "[", '"', "1", "-2.5", "nan", "9"]
        text = " ".join(rng.choice(words, 400)).replace("9 ", "\n")
        name = f"noise.{ext}"
        cases.append(Case(f"noise-{ext}", {name: text.encode()}, (name,), ANY, None))

    for ext, data in _box_exports().items():  # truncated: a short file may still hold whole triangles
        name = f"box.{ext}" if "." not in ext else f"box-{ext}"
        for fraction in (0.05, 0.5, 0.95):
            cut = data[: int(len(data) * fraction)]
            cases.append(Case(f"truncated-{ext}-{fraction}", {name: cut}, (name,), ANY, None))
    cases.append(Case("zip-of-random", {"a.zip": _zip_of("model.obj", rng.bytes(500))}, ("a.zip",), mention="a.zip"))
    cases.append(Case("zip-of-nothing", {"b.zip": _zip_of("readme.txt", b"hi")}, ("b.zip",), mention="b.zip"))

    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
    cases.append(
        Case("obj-index-zero", {"bad.obj": (tri + "f 0 1 2\n").encode()}, ("bad.obj",), ANY)
    )  # trimesh reads it
    for label, text in [
        ("index-past-end", tri + "f 1 2 9\n"),
        ("index-negative-past-start", tri + "f -9 1 2\n"),
        ("index-huge", tri + "f 1 2 99999999999999999999\n"),
    ]:
        cases.append(Case(f"obj-{label}", {"bad.obj": text.encode()}, ("bad.obj",), mention="bad.obj"))
    header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    ply_face = "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
    for label, face in [("past-end", "3 0 1 7\n"), ("negative", "3 0 -1 2\n")]:
        cases.append(Case(f"ply-index-{label}", {"bad.ply": (header + ply_face + face).encode()}, ("bad.ply",)))
    cases.append(Case("off-index-past-end", {"bad.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n"}, ("bad.off",)))
    cases.append(Case("ply-huge-count", {"big.ply": (header.replace(" 3\n", " 99999999999\n") + ply_face).encode()},
                      ("big.ply",), mention="big.ply"))  # fmt: skip

    for label, value in [("nan", "nan"), ("inf", "inf"), ("minus-inf", "-inf"), ("beyond-float32", "1e39")]:
        text = f"v {value} 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
        cases.append(Case(f"obj-{label}", {"bad.obj": text.encode()}, ("bad.obj",), mention="bad.obj"))
    nan_ply = header + ply_face.replace("0 1 0\n", "0 nan 0\n") + "3 0 1 2\n"
    cases.append(Case("ply-nan", {"nan.ply": nan_ply.encode()}, ("nan.ply",), mention="nan.ply"))
    corners = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32)
    cases.append(Case("stl-inf", {"inf.stl": _binary_stl(np.where(corners == 1, np.inf, 0))}, ("inf.stl",)))

    empties = [
        ("only-vertices", tri),
        ("only-comments", "# nothing here\n# at all\n"),
        ("one-point", "v 1 1 1\nf 1 1 1\n"),
    ]
    for label, text in empties:
        cases.append(Case(f"obj-{label}", {"empty.obj": text.encode()}, ("empty.obj",), mention="empty.obj"))
    degenerate = {
        "collinear.obj": "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 3 1 0\nf 1 2 3\nf 1 2 2\n",
        "repeated.obj": "v 0 0 0\nv 1 1 1\nf 1 1 2\nf 2 2 2\nf 1 2 1\n",
        "collinear.ply": header + ply_face.replace("0 1 0\n", "2 0 0\n") + "3 0 1 2\n",
        "slivers.obj": "v 0 0 0\nv 1 0 0\nv 0 0.000001 0\nv 1 1 1\nv 1.00001 1 1\nv 1 1.00001 1\nf 1 2 3\nf 4 5 6\n",
    }
    for name, text in degenerate.items():
        cases.append(Case(f"degenerate-{name}", {name: text.encode()}, (name,), WARNING, name))
    flat = np.array([[[0, 0, 0], [1, 1, 1], [2, 2, 2]]] * 5, np.float32)
    cases.append(Case("degenerate-stl", {"flat.stl": _binary_stl(flat)}, ("flat.stl",), WARNING, "flat.stl"))
    return cases


STYLE_TEXTS = {
    "base-list": 'base = ["ink"]\n',
    "base-number": "base = 3\n",
    "base-unknown": 'base = "crayon"\n',
    "texture-size-huge": "texture_size = 65536\n",
    "texture-size-odd": "texture_size = 300\n",
    "texture-size-negative": "texture_size = -512\n",
    "texture-levels-many": "texture_levels = 100\n",
    "texture-levels-huge": "texture_levels = 9223372036854775807\n",
    "seed-negative": "seed = -1\n",
    "seed-float": "seed = 1e300\n",
    "ambient-nan": "ambient = nan\n",
    "ambient-inf": "ambient = inf\n",
    "ink-range": "ink = [2, 0, 0]\n",
    "paper-text": 'paper = "white"\n',
    "paper-short": "paper = [1, 1]\n",
    "strokes-number": "strokes = [1]\n",
    "strokes-unknown": 'base = "ink"\nstrokes = ["crayon"]\n',
    "strokes-missing-png": 'base = "ink"\nstrokes = ["gone.png"]\n',
    "applications-none": "applications = []\n",
    "applications-seventeen": "[[applications]]\nstart = 0.0\nend = 1.0\n" * 17,
    "applications-reversed": "[[applications]]\nstart = 0.9\nend = 0.1\n",
    "applications-offset": "[[applications]]\nstart = 0.0\nend = 1.0\noffset = [nan, 0]\n",
    "filter-hardware-lookup": 'base = "ink"\nfilter = "hardware"\n',
    "unknown-key": "colour = 1\n",
    "nested-deep": "ink = " + "[" * 3000 + "]" * 3000 + "\n",
    "not-toml": "ink = [1, 2\n",
    "stroke-width-wide": "stroke_width = 100\n",
    "coverage-zero": "coverage = 0\n",
}


def style_cases() -> list[Case]:
    rng = np.random.default_rng(7)
    named = {"strokes-unknown": "crayon", "strokes-missing-png": "gone.png"}  # checked when first drawn with
    cases = [
        Case(f"style-{label}", {"bad.toml": text.encode()}, ("--style", "bad.toml", MISSING_MESH),
             mention=named.get(label, "bad.toml"))
        for label, text in STYLE_TEXTS.items()
    ]  # fmt: skip
    extra = {
        "random-bytes": {"bad.toml": rng.bytes(300)},
        "latin-1": {"bad.toml": "ink = [1, 0, 0] # caf\xe9\n".encode("latin-1")},
        "folder": {"bad.toml/": b""},
        "missing": {},
    }
    for label, files in extra.items():
        cases.append(Case(f"style-{label}", files, ("--style", "bad.toml", MISSING_MESH), mention="bad.toml"))
    return cases


def stroke_cases() -> list[Case]:
    rng = np.random.default_rng(11)
    good = np.full((20, 80), 255, np.uint8)
    good[8:12, 4:76] = 0
    png = _png(good)
    files = {
        "random": rng.bytes(400),
        "empty": b"",
        "truncated": png[: len(png) // 2],
        "header-only": png[:33],
        "text": b"this is a stroke\n",
        "too-wide": _png(np.full((2, 5000), 255, np.uint8)),
    }
    cases = [Case(f"stroke-{k}", {"bad.png": v}, ("--stroke", "bad.png", MISSING_MESH), mention="bad.png")
             for k, v in files.items()]  # fmt: skip
    nan_tif = io.BytesIO()
    Image.fromarray(np.full((8, 32), np.nan, np.float32)).save(nan_tif, format="TIFF")
    nan_tif = nan_tif.getvalue()
    cases += [
        Case("stroke-nan-tiff", {"nan.tif": nan_tif}, ("--stroke", "nan.tif", MISSING_MESH), mention="nan.tif"),
        Case("stroke-folder", {"bad.png/": b""}, ("--stroke", "bad.png", MISSING_MESH), mention="bad.png"),
        Case("stroke-missing", {}, ("--stroke", "gone.png", MISSING_MESH), mention="gone.png"),
        Case("stroke-second-bad", {"bad.png": b""}, ("--stroke", "dotted", "--stroke", "bad.png", MISSING_MESH)),
        Case("stroke-valid", {"ok.png": png}, ("--stroke", "ok.png", MISSING_MESH), mention=MISSING_MESH),
    ]
    return cases


OPTION_VALUES = [
    ("--size", "²x2"), ("--size", "١٢x12"), ("--size", "12x"), ("--size", "0x0"), ("--size", "-3x4"),
    ("--size", "99999999999999999999999x2"), ("--size", "12x12x12"), ("--size", ""), ("--size", "1e3x2"),
    ("--light", "nan,1,1"), ("--light", "inf,1,1"), ("--light", "1,1"), ("--light", "1,1,1,-1"),
    ("--light", "0,0,0"), ("--light", "point:1,2,3,1,-5"), ("--light", "point:"), ("--light", "1,,1"),
    ("--background", "1.5"), ("--background", "nan"), ("--background", "0,0"), ("--color", "-0.1"),
    ("--specular", "nan"), ("--specular", "1,0"), ("--specular", "-1"), ("--ambient", "nan"),
    ("--ambient", "2"), ("--scale", "0"), ("--scale", "inf"), ("--seed", "-1"), ("--seed", "1.5"),
    ("--seed", "²"), ("--filter", "linear"), ("--style", "crayon"), ("--stroke", "crayon"),
    ("-o", "out.gif"), ("-o", "no-folder/out.png"), ("-o", "/sys/vkhatch-fuzz.png"),
]  # fmt: skip


def option_cases() -> list[Case]:
    cases = []
    for i, (option, value) in enumerate(OPTION_VALUES):
        args = (f"{option}={value}", MISSING_MESH) if option != "-o" else ("-o", value, "box.obj")
        files = {} if option != "-o" else {"box.obj": _box_exports()["obj"]}
        cases.append(Case(f"option-{i}-{option.strip('-')}", files, args))
    cases.append(Case("unknown-option", {}, ("--colour", "1", MISSING_MESH)))
    cases.append(Case("two-meshes", {}, ("a.obj", "b.obj")))
    cases.append(Case("no-subcommand-value", {}, ("--size",)))
    return cases


CASES = mesh_cases() + style_cases() + stroke_cases() + option_cases()


def prepare(case: Case, folder: Path) -> list[str]:
    for name, data in case.files.items():
        if name.endswith("/"):
            (folder / name).mkdir()
        else:
            (folder / name).write_bytes(data)
    args = list(case.args)
    if "-o" not in args:
        args += ["-o", "out.png"]
    if not any(a.startswith("--size") for a in args):
        args += SIZE
    return ["render", *args]


def assert_rules(result: CliResult, folder: Path, before: set[str], expect: str, mention: str | None) -> None:
    assert result.crash == "", result.crash
    assert "Traceback" not in result.stderr and "vkhatch: validation" not in result.stderr, result.stderr
    assert result.stderr.endswith("\n") and result.stderr.count("\n") == 1, f"not one line: {result.stderr!r}"
    line = result.stderr.rstrip("\n")
    new = {p.name for p in folder.iterdir()} - before
    if expect == ANY and result.returncode == 0 and not line.startswith("vkhatch: warning"):
        raise AssertionError(f"a clean render must print nothing on stderr, got {line!r}")
    if expect == ERROR or (expect == ANY and result.returncode != 0):
        assert result.returncode == 2, (result.returncode, line)
        assert line.startswith(("vkhatch: error: ", "vkhatch render: error: ")), line
        assert new == set(), f"left behind: {new}"
        if mention is not None:
            assert mention in line, line
    else:
        assert result.returncode == 0, line
        assert line.startswith("vkhatch: warning: the picture is empty: "), line
        assert new == {"out.png"}, new
        if mention is not None:
            assert mention in line, line


def _clean_render_ok(result: CliResult, folder: Path, before: set[str]) -> bool:
    new = {p.name for p in folder.iterdir()} - before
    return result.returncode == 0 and result.stderr == "" and new == {"out.png"} and result.crash == ""


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_malformed_input(case: Case, tmp_path: Path):
    argv = prepare(case, tmp_path)
    before = {p.name for p in tmp_path.iterdir()}
    result = run_in_process(argv, tmp_path)
    if case.expect == ANY and _clean_render_ok(result, tmp_path, before):
        return
    assert_rules(result, tmp_path, before, case.expect, case.mention)


def test_there_are_enough_cases():
    assert len(CASES) >= 100
    assert sum(c.expect == WARNING for c in CASES) >= 5


SAMPLE = ["random-obj-3000", "empty-glb", "obj-nan", "degenerate-collinear.obj", "style-base-list", "stroke-random",
          "option-0-size", "unknown-option"]  # fmt: skip


@pytest.mark.parametrize("case_id", SAMPLE)
def test_a_process_reports_what_the_in_process_harness_reports(case_id: str, tmp_path: Path):
    case = next(c for c in CASES if c.id == case_id)
    results = []
    for run in (run_in_process, run_subprocess):
        folder = tmp_path / run.__name__
        folder.mkdir()
        argv = prepare(case, folder)
        before = {p.name for p in folder.iterdir()}
        result = run(argv, folder)
        assert_rules(result, folder, before, case.expect, case.mention)
        results.append((result.returncode, result.stderr))
    assert results[0] == results[1]


def test_a_process_given_undecodable_bytes_says_one_line(tmp_path: Path):
    result = run_subprocess(["render", b"\xff\xfe.obj", "-o", "out.png", "--size", b"\xb2x2"], tmp_path)
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "Traceback" not in result.stderr and list(tmp_path.iterdir()) == []


# -- option strings, generated -----------------------------------------------------------------------------------

OPTIONS = ["--size", "--light", "--background", "--color", "--specular", "--ambient", "--scale", "--seed",
           "--filter", "--style", "--stroke", "--device", "-o"]  # fmt: skip
ALPHABET = "0123456789,.-+:xX×eEnaifpointNA ²³¹١٣٥\t"
VALUES = st.one_of(
    st.text(alphabet=ALPHABET, max_size=24), st.text(st.characters(blacklist_characters="\0"), max_size=24)
)


@pytest.fixture(scope="module")
def fuzz_folder(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz")


@settings(max_examples=300, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])  # fmt: skip
@given(option=st.sampled_from(OPTIONS), value=VALUES, joined=st.booleans())
def test_generated_option_values(option: str, value: str, joined: bool, fuzz_folder: Path):
    """Any value of any option, with a mesh that does not exist: a value the CLI refuses is
    one line naming it; one it accepts ends at the missing mesh. Nothing renders."""
    given_args = [f"{option}={value}"] if joined else [option, value]
    argv = ["render", MISSING_MESH, *given_args]
    if option != "-o":
        argv += ["-o", "out.png"]
    before = {p.name for p in fuzz_folder.iterdir()}
    result = run_in_process(argv, fuzz_folder)
    assert_rules(result, fuzz_folder, before, ERROR, None)


# -- scene files, glTF files, batch folders and turntable options (tests/fuzz_inputs.py) -------------------------


def write_files(files: dict[str, bytes], folder: Path) -> None:
    """A case's files: "name/" makes a folder, "name@" a symbolic link to the bytes' path."""
    for name, data in sorted(files.items()):  # folders before what they hold
        if name.endswith("/"):
            (folder / name).mkdir(parents=True, exist_ok=True)
        elif name.endswith("@"):
            (folder / name[:-1]).symlink_to(data.decode())
        else:
            (folder / name).write_bytes(data)


def tree(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def assert_refused(result: CliResult, folder: Path, before: set[str], mention: str | None = None) -> str:
    """One line on stderr naming the problem, exit status 2, nothing new in the folder (at any depth)."""
    assert result.crash == "", result.crash
    assert "Traceback" not in result.stderr and "vkhatch: validation" not in result.stderr, result.stderr
    assert result.stderr.endswith("\n") and result.stderr.count("\n") == 1, f"not one line: {result.stderr!r}"
    line = result.stderr.rstrip("\n")
    assert result.returncode == 2, (result.returncode, line)
    assert line.startswith(("vkhatch: error: ", "vkhatch render: error: ", "vkhatch turntable: error: ",
                            "vkhatch batch: error: ")), line  # fmt: skip
    assert tree(folder) == before, f"left behind: {tree(folder) - before}"
    if mention is not None:
        assert mention in line, line
    return line


def assert_drawn(result: CliResult, folder: Path, before: set[str], output: str) -> None:
    """A clean picture (or the empty-picture warning): status 0, the output and nothing else new."""
    assert result.crash == "", result.crash
    lines = result.stderr.splitlines()
    assert lines == [] or (len(lines) == 1 and lines[0].startswith("vkhatch: warning: the picture is empty: ")), lines
    assert result.returncode == 0, result.stderr
    new = tree(folder) - before
    assert output in new and all(n == output or n.startswith(f"{output}/") for n in new), new


SCENE_CASES = fuzz_inputs.scene_cases()


@pytest.fixture(scope="module")
def scene_batch(tmp_path_factory) -> dict:
    """Every scene case in a folder of its own; each read with `load_scene` (in its folder, as
    the command line names it); those it accepts drawn by one in-process `vkhatch batch` (one
    renderer for all: a few seconds for what would take a minute as separate renders)."""
    root = tmp_path_factory.mktemp("scenes")
    problems: dict[str, str | None] = {}
    folders: dict[str, str] = {}
    for index, (case_id, files, _) in enumerate(SCENE_CASES):
        folder = root / f"case{index:04d}"
        folder.mkdir()
        write_files(files, folder)
        folders[case_id] = folder.name
        with contextlib.chdir(folder):
            try:
                load_scene("scene.toml")
                problems[case_id] = None
            except InputError as exc:
                problems[case_id] = str(exc)
    inputs = [f"{folders[c]}/scene.toml" for c, problem in problems.items() if problem is None]
    result = run_in_process(["batch", *inputs, "-o", "out", "--size", "16x16", "--quiet"], root)
    manifest = [json.loads(line) for line in (root / "out" / "manifest.jsonl").read_text().splitlines()]
    records = {Path(r["input"]).parent.name: r for r in manifest}
    return {"root": root, "problems": problems, "folders": folders, "result": result, "records": records}


def test_there_are_enough_scene_cases(scene_batch):
    problems = scene_batch["problems"]
    assert len(SCENE_CASES) >= 500
    assert sum(p is None for p in problems.values()) >= 50  # drawn in the batch
    assert sum(p is not None for p in problems.values()) >= 400  # refused when read


def test_the_scene_batch_names_each_refused_file_in_one_line(scene_batch):
    """Drawn together, the scenes the reader accepts: each a whole picture, or (refused when
    drawn) one line naming its file; no warning, traceback or validation message."""
    result, records, root = scene_batch["result"], scene_batch["records"], scene_batch["root"]
    assert result.crash == "", result.crash
    failed = [r for r in records.values() if r["status"] == "failed"]
    lines = result.stderr.splitlines()
    assert len(lines) == len(failed), "\n".join(lines)
    for record in failed:
        assert sum(record["input"] in line and line.endswith("(skipped)") for line in lines) == 1, record
        assert not (root / record["output"]).exists()
    assert result.returncode == (1 if failed else 0)
    assert {r["status"] for r in records.values()} <= {"ok", "failed"}
    pictures = {p.relative_to(root).as_posix() for p in (root / "out").rglob("*.png")}
    assert pictures == {r["output"] for r in records.values() if r["status"] == "ok"}  # no temporary file left
    for record in records.values():
        if record["status"] == "ok":
            assert is_complete(root / record["output"], (16, 16)), record


@pytest.mark.parametrize("case", SCENE_CASES, ids=[c[0] for c in SCENE_CASES])
def test_malformed_scene_file(case, scene_batch, tmp_path):
    """`vkhatch render scene.toml`: a scene the reader refuses is one line, the reader's own,
    naming the file; one refused when drawn is one line; one the batch drew is a picture."""
    case_id, files, args = case
    problem = scene_batch["problems"][case_id]
    if problem is None:
        record = scene_batch["records"][scene_batch["folders"][case_id]]
        if record["status"] == "ok":
            return  # drawn, whole and silently, by the batch (test above)
    write_files(files, tmp_path)
    before = tree(tmp_path)
    result = run_in_process(["render", *args, "-o", "out.png", "--size", "16x16"], tmp_path)
    line = assert_refused(result, tmp_path, before, "scene.toml" if problem is not None else None)
    if problem is not None:
        assert line == f"vkhatch: error: {problem}"


SCENE_SAMPLE = ["scene-paper-missing", "scene-object.0.scale=1e-30", "scene-light.1.range=1e+300",
                "scene-camera.fov=1e-300", "scene-object.0.mesh=\"\\u0000\"", "scene-drawing-1x1"]  # fmt: skip


@pytest.mark.parametrize("case_id", SCENE_SAMPLE)
def test_a_scene_renders_or_is_refused_alike_by_render_and_turntable(case_id, scene_batch, tmp_path):
    """A sample of the scene cases through `render` and `turntable`: drawn by both (as by the
    batch), or refused by both with the same line."""
    _, files, args = next(c for c in SCENE_CASES if c[0] == case_id)
    outcomes = []
    for command, output, extra in [("render", "out.png", ()), ("turntable", "out.gif", ("--frames", "2"))]:
        folder = tmp_path / command
        folder.mkdir()
        write_files(files, folder)
        before = tree(folder)
        result = run_in_process([command, *args, "-o", output, "--size", "16x16", *extra], folder)
        if result.returncode == 0 and command == "turntable":
            result.stdout = ""
        if result.returncode == 0:
            assert_drawn(result, folder, before, output)
            outcomes.append("drawn")
        else:
            outcomes.append(assert_refused(result, folder, before))
    assert outcomes[0] == outcomes[1]
    record = scene_batch["records"].get(scene_batch["folders"][case_id])
    assert (outcomes[0] == "drawn") == (record is not None and record["status"] == "ok")


GLTF_CASES = fuzz_inputs.gltf_cases()


@pytest.mark.parametrize("case", GLTF_CASES, ids=[c[0] for c in GLTF_CASES])
def test_malformed_gltf_file(case, tmp_path):
    """`vkhatch render scene.glb`: one line naming the file, or a picture."""
    _, files, args = case
    write_files(files, tmp_path)
    before = tree(tmp_path)
    result = run_in_process(["render", *args, "-o", "out.png", "--size", "16x16"], tmp_path)
    if result.returncode == 0:
        assert_drawn(result, tmp_path, before, "out.png")
    else:
        assert_refused(result, tmp_path, before, args[0])


def test_there_are_enough_gltf_cases():
    assert len(GLTF_CASES) >= 120


BATCH_CASES = fuzz_inputs.batch_cases()


@pytest.mark.parametrize("case", BATCH_CASES, ids=[c[0] for c in BATCH_CASES])
def test_malformed_batch(case, tmp_path):
    """`vkhatch batch`: a batch refused as a whole is one line, exit 2, no output folder; a
    refused file is one line naming it (exit 1), in the manifest, with no picture."""
    _, files, args, expect = case
    write_files(files, tmp_path)
    before = tree(tmp_path)
    argv = ["batch", *args, "--size", "16x16", "--quiet"] if "--size" not in args else ["batch", *args, "--quiet"]
    if "-o" not in args:
        argv += ["-o", "out"]
    result = run_in_process(argv, tmp_path)
    if expect == "error":
        assert_refused(result, tmp_path, before)
        return
    assert result.crash == "" and "Traceback" not in result.stderr, result.crash + result.stderr
    records = [json.loads(line) for line in (tmp_path / "out" / "manifest.jsonl").read_text().splitlines()]
    failed = [r for r in records if r["status"] == "failed"]
    lines = result.stderr.splitlines()
    assert len(lines) == len(failed) and result.returncode == (1 if failed else 0), result.stderr
    assert bool(failed) == (expect == "failed"), records
    for record in failed:
        assert sum(record["input"] in line and line.startswith("vkhatch: error: ") for line in lines) == 1
        assert not (tmp_path / record["output"]).exists()
    pictures = {p.relative_to(tmp_path).as_posix() for p in (tmp_path / "out").rglob("*") if p.is_file()}
    assert pictures == {r["output"] for r in records if r["status"] == "ok"} | {"out/manifest.jsonl"}


TURNTABLE_CASES = fuzz_inputs.turntable_cases()


@pytest.mark.parametrize("case", TURNTABLE_CASES, ids=[c[0] for c in TURNTABLE_CASES])
def test_malformed_turntable(case, tmp_path):
    """`vkhatch turntable`: impossible frame counts, rates, angles, sizes and outputs are one
    line, exit 2, and leave nothing (not the video, not a temporary file or frame)."""
    _, files, args, expect = case
    write_files(files, tmp_path)
    before = tree(tmp_path)
    argv = ["turntable", *args, "--quiet"]
    for option, value in (("--frames", "2"), ("--size", "16x16"), ("-o", "out.gif")):
        if not any(a == option or a.startswith(f"{option}=") for a in args):
            argv += [option, value]
    result = run_in_process(argv, tmp_path)
    if expect == "error":
        assert_refused(result, tmp_path, before)
    else:
        output = next((argv[i + 1] for i, a in enumerate(argv) if a == "-o"), "out.gif")
        assert_drawn(result, tmp_path, before, output)
