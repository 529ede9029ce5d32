"""Robots: the paper's 2-DOF positioning tool (numpy in and out) and its circle task."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trajscale._core import PositioningTool, arm_com_map, paper_com_reference, paper_joint_path, paper_task_info

__all__ = ["PositioningTool", "PaperTask", "arm_com_map", "paper_task"]


@dataclass(frozen=True)
class PaperTask:
    """The paper's task: the arm's CoM once around a circle, its angle a 2 s quintic."""

    centre: tuple[float, float]
    radius: float  # R [m], also the error's scale
    duration: float  # T_orig [s]
    start_q: tuple[float, float]  # the robot's initial joints (off the path) [m, rad]

    def joint_path(self, samples: int = 401):
        """The joint path as a ``trajscale.Sampled`` path."""
        return paper_joint_path(samples)

    def com_reference(self, s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """CoM reference ``(p, dp, ddp)`` [m, m/s, m/s²] at original time ``s`` [s]."""
        return tuple(np.array(v) for v in paper_com_reference(s))


def paper_task() -> PaperTask:
    """The spec's task (docs/positioning-tool.md)."""
    cx, cy, radius, duration, q0 = paper_task_info()
    return PaperTask((cx, cy), radius, duration, q0)
