"""05: tune the scaler for your task. Optuna searches the policy's thresholds for the shortest motion
of the paper's second simulation whose error after the first half stays below 3 % of the error scale; the chosen
settings are written as a ``[scaler]`` table to paste into a scenario (docs/tuning.md). The same as
``trajscale tune paper_sim2 --space e1=0.1:2 --space e2=2:20:log --constraint max_error_2nd_half<=3
--trials 24 --out OUT``. Needs the tune extra: ``pip install 'trajscale[tune]'``."""

import sys
import tempfile
from pathlib import Path

from trajscale import tune

space = tune.parse_space(["e1=0.1:2", "e2=2:20:log"])  # uniform, log-uniform
constraint = tune.parse_constraint("max_error_2nd_half<=3")  # [%]
with tempfile.TemporaryDirectory() as out:
    report = tune.run("paper_sim2", space, out, trials=24, constraints=[constraint], seed=1, progress=False, echo=False)
    if report["chosen"] is not None:
        print((Path(out) / "scaler.toml").read_text())
sys.exit(0 if report["chosen"] is not None else 1)
