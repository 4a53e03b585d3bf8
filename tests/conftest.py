"""Test harness: validation layers always on, any validation message fails the test,
and snapshot comparison with `pytest --update-snapshots`."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np
import pytest

os.environ["VKHATCH_VALIDATION"] = "1"  # before any context exists: every context in the tests validates
# Generated textures are cached on disk (vkhatch.textures.disk_cache): in a folder of this
# session's, so the suite neither reads nor fills the user's cache (subprocesses inherit it).
os.environ["VKHATCH_CACHE_DIR"] = tempfile.mkdtemp(prefix="vkhatch-test-cache-")

from vkhatch.gpu import validation  # noqa: E402
from vkhatch.gpu.context import GpuContext  # noqa: E402

pytest_plugins = ["pytester"]

TESTS = Path(__file__).resolve().parent
DATA = TESTS / "data"
SNAPSHOTS = TESTS / "snapshots"
OUTPUT = TESTS / ".output"  # failing snapshot tests write actual / expected / diff here


def pytest_addoption(parser):
    parser.addoption("--update-snapshots", action="store_true", help="rewrite snapshot files instead of comparing")


@pytest.fixture(scope="session")
def update_snapshots(request) -> bool:
    return bool(request.config.getoption("--update-snapshots"))


@pytest.fixture(scope="session")
def gpu():
    """One validated context for the whole session (instance creation is slow)."""
    with GpuContext(validation=True) as ctx:
        assert ctx.validation_log is not None, "tests must run with the validation layer"
        yield ctx


@pytest.fixture(autouse=True)
def no_validation_messages():
    """The canary: a test during which the validation layer reported anything fails."""
    validation.take_all()
    yield
    messages = validation.take_all()
    if messages:
        pytest.fail("Vulkan validation reported:\n" + "\n".join(str(m) for m in messages), pytrace=False)


def write_failure_images(name: str, actual: np.ndarray, expected: np.ndarray) -> Path:
    import imageio.v3 as iio

    OUTPUT.mkdir(exist_ok=True)
    diff = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).astype(np.uint8)
    iio.imwrite(OUTPUT / f"{name}.actual.png", actual)
    iio.imwrite(OUTPUT / f"{name}.expected.png", expected)
    iio.imwrite(OUTPUT / f"{name}.diff.png", np.clip(diff.astype(np.int32) * 8, 0, 255).astype(np.uint8))
    return OUTPUT


def assert_matches_snapshot(
    name: str, actual: np.ndarray, update: bool, level_tolerance: int = 2, max_fraction: float = 0.005
) -> None:
    """Compare an 8-bit picture with tests/snapshots/NAME.png: at most `max_fraction` of the
    pixels may differ by more than `level_tolerance` levels in any channel."""
    import imageio.v3 as iio

    path = SNAPSHOTS / f"{name}.png"
    if update or not path.exists():
        if not update:
            pytest.fail(f"snapshot {path} is missing; run pytest --update-snapshots to create it")
        SNAPSHOTS.mkdir(exist_ok=True)
        iio.imwrite(path, actual)
        return
    expected = iio.imread(path)
    assert expected.shape == actual.shape, f"{name}: shape {actual.shape} != snapshot {expected.shape}"
    off = np.abs(actual.astype(np.int16) - expected.astype(np.int16)).max(axis=-1) > level_tolerance
    fraction = float(off.mean())
    if fraction > max_fraction:
        where = write_failure_images(name, actual, expected)
        pytest.fail(
            f"{name}: {fraction:.3%} of pixels differ by more than {level_tolerance} levels "
            f"(allowed {max_fraction:.3%}); actual/expected/diff images in {where}"
        )
