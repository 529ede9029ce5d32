"""Draws docs/figures/speed_aware.png: for the speed-aware run of panda_circle (an error that
speed causes) and of ur5_heavy_payload (a static sag no rate removes), the error, the policy's
estimate of its two parts at each check (the trace's static_error and speed_error columns) and the
rate, beside the paper's policy; with ``--table``, prints the numbers of docs/speed-aware.md
instead (stretched twins as in tests/python/test_speed_aware.py).
Run: .venv/bin/python docs/speed_aware_figure.py [--table]
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from trajscale import scenario, simulate  # noqa: E402

OUT = Path(__file__).resolve().parent / "figures" / "speed_aware.png"
SCENARIOS = ("panda_circle", "ur5_heavy_payload")


def main() -> None:
    fig, axes = plt.subplots(2, len(SCENARIOS), figsize=(12, 6.5), sharex="col", height_ratios=(2, 1))
    for col, name in enumerate(SCENARIOS):
        loaded = scenario.builtin(name)
        sa, paper = simulate(loaded, "speed_aware"), simulate(loaded, "semi_constant")
        end = 1.3 * sa.summary["travel_time"]
        top, bottom = axes[0][col], axes[1][col]
        top.plot(sa.t, sa.error, color="tab:blue", lw=1, label="error, speed-aware")
        top.plot(sa.t, sa.static_error, color="tab:green", lw=1.5, label="estimate: static part")
        top.plot(sa.t, sa.speed_error, color="tab:orange", lw=1.5, label="estimate: speed-dependent part")
        top.plot(paper.t, paper.error, color="0.6", lw=0.8, label="error, paper's policy")
        top.set_ylabel(f"error [{sa.unit}]")
        top.set_title(f"{name}: speed-aware {sa.summary['travel_time']:.2f} s, paper's {paper.summary['travel_time']:.2f} s")
        bottom.plot(sa.t, sa.rate, color="tab:blue", label="rate, speed-aware")
        bottom.plot(paper.t, paper.rate, color="0.6", label="rate, paper's policy")
        bottom.set_ylabel("rate ds/dt [1]")
        bottom.set_xlabel("clock time t [s]")
        bottom.set_xlim(0, end)
        for ax in (top, bottom):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")


def table() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
    from test_speed_aware import stretched

    for name, paper_run in [("paper_sim2", "scaled"), ("panda_circle", "semi_constant"), ("ur5_pick_place", "semi_constant"), ("ur5_heavy_payload", "semi_constant")]:
        loaded = scenario.builtin(name)
        (none,), (paper,), (sa,) = (loaded.evaluate(run, [{}]) for run in ("none", paper_run, "speed_aware"))
        gain = lambda r: (none["max_error_2nd_half"] - r["max_error_2nd_half"]) / (r["travel_time"] - none["travel_time"])
        cells = [f"{r['travel_time']:.3f} s, {r['max_error_2nd_half']:.3g}" for r in (none, paper)]
        cells += [f"{stretched(loaded, paper)['max_error_2nd_half']:.3g}", f"{sa['travel_time']:.3f} s, {sa['max_error_2nd_half']:.3g}"]
        cells += [f"{stretched(loaded, sa)['max_error_2nd_half']:.3g}", f"{gain(sa):.3g} / {gain(paper):.3g}"]
        print(f"| `{name}` ({loaded.unit(paper_run)}) | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    table() if "--table" in sys.argv else main()
