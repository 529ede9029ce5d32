"""The README's code blocks run as written: the Python loop finishes the motion, and the C++ program
compiles against the committed header and the static library and finishes it too."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"


def blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_python_loop_runs_and_finishes():
    assert blocks("python"), "the README has a Python example"
    namespace: dict = {}
    exec(compile(blocks("python")[0], "README.md", "exec"), namespace)
    tracking, scaler = namespace["tracking"], namespace["scaler"]
    assert tracking.finished
    # The tracker owns its time scaler: the README's `scaler` is where the tracker started from.
    assert tracking.time_scaler.finished and tracking.time_scaler.s == tracking.s and scaler.s == 0.0
    assert 2.0 <= namespace["t"] < 4.0  # a 2.8 % error sits between e1 and e2: nominal speed


@pytest.mark.skipif(shutil.which("g++") is None, reason="needs a C++ compiler")
def test_readme_cpp_program_compiles_runs_and_finishes(tmp_path):
    assert blocks("cpp"), "the README has a C++ example"
    source = tmp_path / "readme.cpp"
    source.write_text(blocks("cpp")[0])
    cargo = os.environ.get("CARGO", "cargo")
    subprocess.run([cargo, "build", "-q", "--release", "-p", "trajscale-c"], cwd=ROOT, check=True, timeout=1200)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    include = ROOT / "crates/trajscale-c/include"
    binary = tmp_path / "readme"
    compile_cmd = ["g++", "-std=c++17", "-Wall", "-Wextra", "-Werror", "-pedantic", f"-I{include}", str(source)]
    subprocess.run([*compile_cmd, str(target / "release/libtrajscale.a"), "-lm", "-lpthread", "-ldl", "-o", str(binary)], check=True, timeout=300)
    done = subprocess.run([str(binary)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    # The Python loop's motion and stand-in plant: the same travel time from both languages.
    namespace: dict = {}
    exec(compile(blocks("python")[0], "README.md", "exec"), namespace)
    assert done.stdout.strip() == f"finished: travel time {namespace['tracking'].travel_time:.3f} s"
