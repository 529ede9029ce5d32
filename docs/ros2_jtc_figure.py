"""Draws docs/figures/ros2_jtc.png: the joint_trajectory_controller replayed with a stepped factor, a
slope-limited one (rate_slew) and trajscale's governed speed factor, the scenario of
tests/python/test_ros2_jtc.py (imported from there, so the figure shows exactly what the test
asserts). Run: .venv/bin/python docs/ros2_jtc_figure.py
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
    RATE_ACCEL,
    RATE_JERK,
    A,
    J,
    PERIOD,
    V,
    acceleration,
    clock,
    factor,
    jerk,
    minimum_jerk_trajectory,
    replay,
    scaler,
    tracking_error,
)

STYLE = {
    "stepped": ("tab:red", "stepped factor"),
    "slewed": ("tab:orange", f"rate_slew = {RATE_ACCEL:g} 1/s"),
    "trajscale": ("tab:blue", f"trajscale's speed factor (rate_accel {RATE_ACCEL:g}, rate_jerk {RATE_JERK:g})"),
}


def main(out: Path = ROOT / "docs" / "figures" / "ros2_jtc.png") -> None:
    t = clock(4.5)
    error = tracking_error(t)
    fig, (ax_f, ax_a, ax_j, ax_v) = plt.subplots(4, 1, figsize=(7.5, 9.0), sharex=True)
    for kind, (color, label) in STYLE.items():
        f = factor(kind, t, error)
        q = replay(f)["q"][:, 0]
        ax_f.plot(t, f, color=color, label=label)
        ax_a.plot(t[1:-1], acceleration(q), color=color, lw=1)
        ax_j.plot(t[1:-2], jerk(q), color=color, lw=1)
    bound_a = V[0] * RATE_ACCEL + A[0]
    bound_j = V[0] * RATE_JERK + A[0] * (3 * RATE_ACCEL + RATE_ACCEL**2 * PERIOD / 2) + 2 * J[0]
    for ax, bound, text in ((ax_a, bound_a, "V·r + A"), (ax_j, bound_j, "V·j + A(3r + r²h/2) + 2J")):
        ax.axhline(bound, color="k", ls="--", lw=0.8, label=f"bound {text} = {bound:.1f}")
        ax.axhline(-bound, color="k", ls="--", lw=0.8)
        ax.set_yscale("symlog", linthresh=2.0 * bound)
    ax_a.set_ylim(-400, 400)
    ax_j.set_ylim(-2e5, 2e5)

    # Velocities with trajscale's factor: what the controller commands (the trajectory's own, not
    # scaled), how fast its position command moves, and trajscale's scaled dq_ref = θ'(s)·ds/dt.
    out_ = replay(factor("trajscale", t, error))
    run = scaler("trajscale").run(t, error)
    dq_ref = minimum_jerk_trajectory().path().sample(np.asarray(run["s"]))[1][:, 0] * run["rate"]
    ax_v.plot(t, out_["dq"][:, 0], color="tab:green", label="controller's velocity command (unscaled)")
    ax_v.plot(t, np.gradient(out_["q"][:, 0], PERIOD), color="tab:blue", label="speed of its position command")
    ax_v.plot(t, dq_ref, color="k", ls=":", label="trajscale's dq_ref = θ'(s)·ds/dt")

    ax_f.set_ylabel("factor [1]")
    ax_a.set_ylabel("d²q₁/dt² commanded\n[rad/s², symlog]")
    ax_j.set_ylabel("d³q₁/dt³ commanded\n[rad/s³, symlog]")
    ax_v.set_ylabel("joint 1 [rad/s]\n(trajscale's factor)")
    ax_v.set_xlabel("t [s]")
    for ax, where in ((ax_f, "lower right"), (ax_a, "lower right"), (ax_j, "lower right"), (ax_v, "upper right")):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc=where)
    ax_f.set_title(f"joint_trajectory_controller at {1 / PERIOD:.0f} Hz, tracking error 8 % from 0.6 s to 2.0 s")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
