"""The shipped type stubs describe the native module: ``mypy.stubtest`` compares ``_core.pyi``
with the built ``trajscale._core`` (names, signatures, defaults, properties) and finds nothing."""

import subprocess
import sys
from pathlib import Path

import trajscale

STUB = Path(trajscale.__file__).with_name("_core.pyi")


def test_stubtest_finds_no_difference_between_stub_and_module():
    run = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "trajscale._core"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    assert "Success: no issues found" in run.stdout


def test_package_is_typed():
    assert STUB.with_name("py.typed").is_file()
