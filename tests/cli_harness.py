"""Running the command line from the tests: as a real process, or in this process.

Subprocesses get PYTHONPATH set to the checkout that the tests import, so that a worktree
tests its own code even when the virtual environment has another checkout installed.
In-process runs call `vkhatch.app.cli.main(argv)` with stdout and stderr captured; they
match a subprocess (tests/test_fuzz.py proves it on a sample) at a fraction of the cost.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
import traceback
import warnings
from dataclasses import dataclass
from pathlib import Path

import vkhatch

CHECKOUT = Path(vkhatch.__file__).resolve().parents[1]


def subprocess_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(CHECKOUT), env.get("PYTHONPATH", "")) if p)
    return env


@dataclass
class CliResult:
    returncode: int
    stdout: str
    stderr: str
    crash: str = ""  # the traceback of an exception that escaped main(), in-process only


def run_subprocess(
    args: list[str | bytes], cwd: Path, timeout: float = 120, env: dict[str, str] | None = None
) -> CliResult:
    result = subprocess.run(
        [sys.executable, "-m", "vkhatch", *args],
        capture_output=True,
        cwd=cwd,
        timeout=timeout,
        env={**subprocess_env(), **(env or {})},
    )
    decode = lambda b: b.decode("utf-8", "backslashreplace")  # noqa: E731
    return CliResult(result.returncode, decode(result.stdout), decode(result.stderr))


def run_in_process(args: list[str], cwd: Path) -> CliResult:
    """`python -m vkhatch ARGS` without a new process: main()'s return value or SystemExit is
    the exit status; a warning that escapes main() counts as a line on stderr, as it would be."""
    from vkhatch.app.cli import main

    out, err = io.StringIO(), io.StringIO()
    crash = ""
    with (
        contextlib.chdir(cwd),
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(record=True) as caught,
    ):
        warnings.resetwarnings()  # Python's own defaults, as a process starts with (not pytest's)
        for category in (DeprecationWarning, PendingDeprecationWarning, ImportWarning, ResourceWarning):
            warnings.simplefilter("ignore", category)
        try:
            code = main(list(args))
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
        except BaseException:  # noqa: BLE001 - a crash is what the caller asserts against
            crash = traceback.format_exc()
            code = 1
    stderr = err.getvalue() + "".join(f"{w.category.__name__}: {w.message}\n" for w in caught)
    return CliResult(code, out.getvalue(), stderr, crash)
