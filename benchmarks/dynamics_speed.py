"""Per-call cost of rigid-body dynamics, trajscale against Pinocchio, both called from Python,
for the shipped UR5 (6 joints) and Panda (7 joints); then the Rust calls themselves, read from
criterion's results (``cargo bench -p trajscale --bench dynamics``, which ``make bench`` runs
first).

Calls timed at one random state: inverse dynamics (``Multibody.inverse_dynamics`` /
``pinocchio.rnea``), the mass matrix (``Multibody.mass_matrix``, full / ``pinocchio.crba``, upper
triangle) and forward dynamics (``Multibody.forward_dynamics``, CRBA + Cholesky /
``pinocchio.aba``). Each figure is the best of ``--repeat`` batches of ``--batch`` calls (the
least disturbed by other processes on a shared machine), in µs per call. Usage::

    .venv/bin/python benchmarks/dynamics_speed.py [--batch 20000] [--repeat 7]
"""

from __future__ import annotations

import argparse
import json
import timeit
from pathlib import Path

import numpy as np

from trajscale import robots

CRITERION = Path(__file__).parents[1] / "target" / "criterion" / "dynamics"
ROBOTS = ("ur5", "panda")


def best(call, batch: int, repeat: int) -> float:
    """Best per-call time [µs] over `repeat` batches of `batch` calls."""
    return min(timeit.repeat(call, number=batch, repeat=repeat)) / batch * 1e6


def criterion_mean(function: str, robot: str, dof: int) -> float | None:
    """Criterion's mean [µs] of `dynamics/<function>/<robot> (<dof> joints)`, if it was run."""
    estimates = CRITERION / function / f"{robot} ({dof} joints)" / "new" / "estimates.json"
    if not estimates.is_file():
        return None
    return json.loads(estimates.read_text())["mean"]["point_estimate"] / 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batch", type=int, default=20000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    try:
        import pinocchio as pin
    except ImportError:  # pragma: no cover
        pin = None
        print("pinocchio is not installed (pip install pin): trajscale only")

    print(f"{'call':<34}{'trajscale':>12}{'pinocchio':>12}{'Rust (criterion)':>18}   [µs per call]")
    for name in ROBOTS:
        robot = robots.load(name)
        rng = np.random.default_rng(0)
        lower, upper = robot.position_limits
        q = rng.uniform(np.maximum(lower, -np.pi), np.minimum(upper, np.pi))
        dq, ddq = rng.uniform(-1, 1, robot.dof), rng.uniform(-1, 1, robot.dof)
        tau = robot.inverse_dynamics(q, dq, ddq)
        ours = {
            "rnea": lambda: robot.inverse_dynamics(q, dq, ddq),
            "crba": lambda: robot.mass_matrix(q),
            "forward_dynamics": lambda: robot.forward_dynamics(q, dq, tau),
        }
        theirs = {}
        if pin is not None:
            model = pin.buildModelFromUrdf(robot.urdf_path)
            data = model.createData()
            theirs = {
                "rnea": lambda: pin.rnea(model, data, q, dq, ddq),
                "crba": lambda: pin.crba(model, data, q),
                "forward_dynamics": lambda: pin.aba(model, data, q, dq, tau),
            }
        for function, call in ours.items():
            mine = best(call, args.batch, args.repeat)
            other = f"{best(theirs[function], args.batch, args.repeat):12.2f}" if function in theirs else f"{'—':>12}"
            rust = criterion_mean(function, name, robot.dof)
            rust_text = f"{rust:18.3f}" if rust is not None else f"{'(not run)':>18}"
            print(f"{function + f' {name} ({robot.dof} joints)':<34}{mine:12.2f}{other}{rust_text}")


if __name__ == "__main__":
    main()
