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
    assert scaler.finished and scaler.s == tracking.s  # the tracker drives the README's scaler, not a copy
    assert 2.0 <= namespace["t"] < 4.0  # a 2.8 % error sits between e1 and e2: nominal speed
