"""Draws docs/figures/ros2_jtc.png: the joint_trajectory_controller replayed with a stepped factor and
with trajscale's factor, the scenario of tests/python/test_ros2_jtc.py (imported from there, so the
figure shows exactly what the test asserts). Run: .venv/bin/python docs/ros2_jtc_figure.py
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "python"))
from test_ros2_jtc import (  # noqa: E402
    A,
    PERIOD,
    SLEW,
    V,
    acceleration,
    clock,
    minimum_jerk_trajectory,
    replay,
    tracking_error,
    trajscale_factor,
)

import trajscale as ts  # noqa: E402


def main(out: Path = ROOT / "docs" / "figures" / "ros2_jtc.png") -> None:
    t = clock(4.5)
    error = tracking_error(t)
    factors = {"stepped factor": trajscale_factor(t, error, None), "trajscale's factor": trajscale_factor(t, error, SLEW)}
    colors = {"stepped factor": "tab:red", "trajscale's factor": "tab:blue"}
    fig, (ax_f, ax_a, ax_v) = plt.subplots(3, 1, figsize=(7.5, 7.2), sharex=True)
    for name, factor in factors.items():
        out_ = replay(factor)
        ax_f.plot(t, factor, color=colors[name], label=name)
        ax_a.plot(t[1:-1], acceleration(out_["q"])[:, 0], color=colors[name], lw=1, label=name)
    bound = V[0] * SLEW + A[0]
    ax_a.axhline(bound, color="k", ls="--", lw=0.8)
    ax_a.axhline(-bound, color="k", ls="--", lw=0.8, label=f"bound V·r + A = {bound:.2f} rad/s²")
    ax_a.set_yscale("symlog", linthresh=2.0)
    ax_a.set_ylim(-400, 400)

    # Velocities with trajscale's factor: what the controller commands (the trajectory's own, not
    # scaled), how fast its position command moves, and trajscale's scaled dq_ref = θ'(s)·ds/dt.
    out_ = replay(factors["trajscale's factor"])
    moving = np.gradient(out_["q"][:, 0], PERIOD)
    path = minimum_jerk_trajectory().path()
    scaler = ts.TimeScaler(path.duration, 0.05, ts.Hyperbolic(4.0, 0.2, 1.0), mode="absolute", rate_slew=SLEW)
    run = scaler.run(t, error)
    dq_ref = path.sample(np.asarray(run["s"]))[1][:, 0] * run["rate"]
    ax_v.plot(t, out_["dq"][:, 0], color="tab:orange", label="controller's velocity command (unscaled)")
    ax_v.plot(t, moving, color="tab:blue", label="speed of its position command")
    ax_v.plot(t, dq_ref, color="k", ls=":", label="trajscale's dq_ref = θ'(s)·ds/dt")

    ax_f.set_ylabel("factor [1]")
    ax_a.set_ylabel("d²q₁/dt² commanded\n[rad/s², symlog]")
    ax_v.set_ylabel("joint 1 [rad/s]")
    ax_v.set_xlabel("t [s]")
    for ax, where in ((ax_f, "lower right"), (ax_a, "lower right"), (ax_v, "upper right")):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc=where)
    ax_f.set_title(f"joint_trajectory_controller at {1 / PERIOD:.0f} Hz, tracking error 8 % from 0.6 s to 2.0 s")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
