"""The README's Python control loop runs as written, and finishes the motion."""

import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_loop_runs_and_finishes():
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)
    assert blocks, "the README has a Python example"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    tracking, scaler = namespace["tracking"], namespace["scaler"]
    assert tracking.finished
    # The tracker owns its time scaler: the README's `scaler` is where the tracker started from.
    assert tracking.time_scaler.finished and tracking.time_scaler.s == tracking.s and scaler.s == 0.0
    assert 2.0 <= namespace["t"] < 4.0  # a 2.8 % error sits between e1 and e2: nominal speed


def test_readme_smooth_example_runs_slower_than_the_override_allows_and_pauses():
    blocks = [b for b in re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S) if "rate_jerk" in b]
    assert blocks, "the README has the smooth-scaling example"
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    tracking, progress = namespace["tracking"], namespace["progress"]
    assert tracking.finished and progress.fraction == 1.0
    # The override caps the rate at 0.8 (2 s of path take >= 2.5 s) and the pause holds >= 0.5 s more.
    assert namespace["t"] >= 2.0 / 0.8 + 0.5
