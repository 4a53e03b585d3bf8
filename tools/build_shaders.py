#!/usr/bin/env python3
"""The glslang build step: compile every shader in glsl/ to spirv/.

    tools/build_shaders.py          write glsl/generated/*.glsl from the Python declarations
                                    (vkhatch/rendering/shader_interface.py), then compile
                                    glsl/*.{vert,frag,comp} to spirv/NAME.STAGE.spv
    tools/build_shaders.py --check  exit non-zero, naming the file, if a generated header or a
                                    committed .spv is missing, stale or differs from what its
                                    declarations / source give

The glslang version is recorded in spirv/GLSLANG_VERSION, since its output depends
on it; --check fails on a different version rather than reporting false differences.
Rendering never runs glslang: it loads the committed spirv/.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GLSL = ROOT / "glsl"
GENERATED = GLSL / "generated"
SPIRV = ROOT / "spirv"
VERSION_FILE = SPIRV / "GLSLANG_VERSION"
STAGES = (".vert", ".frag", ".comp")
GLSLANG = "glslangValidator"
TARGET_ENV = "vulkan1.2"


def glslang_version() -> str:
    out = subprocess.run([GLSLANG, "--version"], capture_output=True, text=True, check=True).stdout
    return out.splitlines()[0].strip()


def sources() -> list[Path]:
    return sorted(p for p in GLSL.iterdir() if p.suffix in STAGES)


def spirv_name(source: Path) -> str:
    return f"{source.stem}.{source.suffix[1:]}.spv"


# Sources compiled more than once: (spirv name, defines) of each further variant.
VARIANTS = {
    "gbuffer.frag": (("gbuffer_billboard.frag.spv", ("-DBILLBOARD",)),),
}


def targets() -> list[tuple[Path, str, tuple[str, ...]]]:
    """(source, spirv name, defines) of every shader to build: each source once without
    defines, and the VARIANTS with theirs."""
    out = []
    for source in sources():
        out.append((source, spirv_name(source), ()))
        out += [(source, name, defines) for name, defines in VARIANTS.get(source.name, ())]
    return out


def compile_one(source: Path, out: Path, defines: tuple[str, ...] = ()) -> None:
    result = subprocess.run(
        [GLSLANG, "-V", "--target-env", TARGET_ENV, *defines, "-I" + str(GLSL), "-o", str(out), str(source)],
        capture_output=True,
        text=True,
    )
    if result.returncode != 0:
        detail = " ".join(line.strip() for line in result.stdout.splitlines() if "ERROR" in line)
        raise SystemExit(
            f"build_shaders: {source.relative_to(ROOT)} does not compile: {detail or result.stdout.strip()}"
        )


def generated_headers() -> dict[str, str]:
    sys.path.insert(0, str(ROOT))  # the declarations of this checkout, not an installed copy
    from vkhatch.rendering.shader_interface import generated_headers as headers

    return headers()


def write_headers() -> None:
    GENERATED.mkdir(exist_ok=True)
    headers = generated_headers()
    for name, text in headers.items():
        path = GENERATED / name
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
            print(f"wrote glsl/generated/{name}")
    for stale in sorted(p for p in GENERATED.glob("*.glsl") if p.name not in headers):
        stale.unlink()
        print(f"removed stale glsl/generated/{stale.name}")


def check_headers() -> list[str]:
    problems = []
    headers = generated_headers()
    for name, text in headers.items():
        path = GENERATED / name
        if not path.exists():
            problems.append(f"glsl/generated/{name} is missing (run tools/build_shaders.py)")
        elif path.read_text() != text:
            problems.append(f"glsl/generated/{name} differs from what the Python declarations give")
    problems += [
        f"glsl/generated/{p.name} has no declaration" for p in sorted(GENERATED.glob("*.glsl")) if p.name not in headers
    ]
    return problems


def build() -> int:
    write_headers()
    SPIRV.mkdir(exist_ok=True)
    for source, name, defines in targets():
        compile_one(source, SPIRV / name, defines)
        print(f"compiled {source.relative_to(ROOT)} {' '.join(defines)} -> spirv/{name}".replace("  ", " "))
    expected = {name for _, name, _ in targets()}
    for stale in sorted(p for p in SPIRV.glob("*.spv") if p.name not in expected):
        stale.unlink()
        print(f"removed stale spirv/{stale.name}")
    VERSION_FILE.write_text(glslang_version() + "\n")
    return 0


def check() -> int:
    problems = check_headers()
    recorded = VERSION_FILE.read_text().strip() if VERSION_FILE.exists() else None
    current = glslang_version()
    if recorded != current:
        print(
            f"build_shaders --check: spirv/ was built with {recorded!r}, this machine has {current!r}; "
            "its output may differ, so the check cannot compare (rebuild with tools/build_shaders.py)",
            file=sys.stderr,
        )
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        for source, name, defines in targets():
            committed = SPIRV / name
            fresh = Path(tmp) / committed.name
            compile_one(source, fresh, defines)
            if not committed.exists():
                problems.append(f"spirv/{committed.name} is missing (source {source.relative_to(ROOT)})")
            elif committed.read_bytes() != fresh.read_bytes():
                problems.append(f"spirv/{committed.name} differs from what {source.relative_to(ROOT)} compiles to")
    expected = {name for _, name, _ in targets()}
    problems += [
        f"spirv/{p.name} has no source in glsl/" for p in sorted(SPIRV.glob("*.spv")) if p.name not in expected
    ]
    for problem in problems:
        print(f"build_shaders --check: {problem}", file=sys.stderr)
    if not problems:
        print(f"build_shaders --check: {len(expected)} shaders match their sources ({current})")
    return 1 if problems else 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--check", action="store_true", help="verify spirv/ instead of writing it")
    args = parser.parse_args(argv)
    if shutil.which(GLSLANG) is None:
        print(f"build_shaders: {GLSLANG} not found (Debian: apt-get install glslang-tools)", file=sys.stderr)
        return 2
    return check() if args.check else build()


if __name__ == "__main__":
    sys.exit(main())
