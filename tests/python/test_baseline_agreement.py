"""Cross-check: the Rust closed loop against an independent plain-Python one (benchmarks/).

``benchmarks/plain_python_sim.py`` shares no code with the Rust engine but the time scaler: its
robot model is written from the spec with body Jacobians and complex-step derivatives (Rust:
hand-derived closed forms), its plant is integrated by adaptive RK45 at rtol 1e-10 (Rust: one
classical RK4 step per 1 ms period), its reference is the circle's exact IK (Rust: 401 samples,
quintic Hermite). Both run paper_sim2's loop: 1 kHz computed-torque PID, anti-windup,
saturation, friction b2 = 1.5 in the plant only.

Tolerances, from what the two integrators and the two references leave (measured over 0.5 s):

- joints ``q``: ``1e-10`` m/rad. Rust's RK4 at h = 1 ms is the largest difference: about 3e-12
  off the path (Rust with 1 vs 16 RK4 steps per period differs by the same 3e-12, and the
  baseline agrees with the 16-step Rust run to 1e-14); the path's interpolation adds < 1e-12 on
  the path (401 vs 3201 samples: 6e-13). ``test_tolerance_covers_the_rust_integrator`` keeps
  that margin honest;
- ``s`` and ``rate``: equal to rounding (the same checks fire with the same factors; a flip of a
  threshold decision would show as a jump here, not as a small difference);
- torque: ``1e-5`` N/N·m, set by ``ddq_ref`` of the interpolated path (about 2e-7 N·m).
"""

from __future__ import annotations

import importlib
import importlib.util
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("scipy")

from trajscale import scenario, simulation  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("plain_python_sim", ROOT / "benchmarks" / "plain_python_sim.py")
pp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(pp)

HORIZON = 0.5  # [s]
TICKS = int(round(HORIZON / pp.DT)) + 1
Q_TOL = 1e-10  # [m, rad]
TAU_TOL = 1e-5  # [N, N·m]


def rust(scaled: bool, start_on_path: bool, **extra):
    """paper_sim2's run (``scaled``, or ``none``), with overrides (``sim__substeps=16``)."""
    overrides = {"path.paper_circle.start_on_path": start_on_path, **{k.replace("__", "."): v for k, v in extra.items()}}
    trace = simulation.simulate(scenario.builtin("paper_sim2"), "scaled" if scaled else "none", overrides)
    return {k: np.asarray(getattr(trace, k))[:TICKS] for k in ("t", "s", "rate", "travel_time", "error", "q", "q_ref", "tau", "saturated")}


@pytest.mark.parametrize(
    ("scaled", "start_on_path"), [(True, False), (True, True), (False, False)], ids=["scaled-off-path", "scaled-on-path", "none-off-path"]
)
def test_closed_loop_agrees_with_the_plain_python_baseline(scaled, start_on_path):
    base = pp.simulate(HORIZON, scaled=scaled, start_on_path=start_on_path, friction=1.5)
    ref = rust(scaled, start_on_path)
    assert len(base["t"]) == TICKS == len(ref["t"])
    np.testing.assert_array_equal(base["t"], ref["t"])
    # Same checks, same decisions: the time maps agree to rounding.
    np.testing.assert_allclose(base["s"], ref["s"], rtol=0, atol=1e-14)
    np.testing.assert_allclose(base["rate"], ref["rate"], rtol=0, atol=1e-14)
    np.testing.assert_array_equal(base["saturated"], ref["saturated"])
    np.testing.assert_allclose(base["q"], ref["q"], rtol=0, atol=Q_TOL)
    np.testing.assert_allclose(base["q_ref"], ref["q_ref"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(base["tau"], ref["tau"], rtol=0, atol=TAU_TOL)
    np.testing.assert_allclose(base["error"], ref["error"], rtol=0, atol=1e-6)
    if not start_on_path:
        assert base["saturated"].any(), "the off-path start should exercise saturation and anti-windup"


def test_tolerance_covers_the_rust_integrator():
    """Rust's own RK4 error at 1 ms (against 16 substeps) is at least 10× below Q_TOL."""
    coarse, fine = rust(True, False), rust(True, False, sim__substeps=16)
    assert np.abs(coarse["q"] - fine["q"]).max() < Q_TOL / 10


def test_plain_python_model_conserves_energy_without_damping():
    """The baseline's model alone: ``M``, its complex-step derivative, gravity and spring are
    one Lagrangian (no damping, no friction, τ = 0: energy constant along a motion)."""
    from scipy.integrate import solve_ivp

    model = pp.PositioningTool(spring_damping=0.0)

    def energy(y):
        q, dq = y[:2], y[2:]
        length = model.spring(q[1])[0]
        heights = [q[0] + pp.D1, pp.H + q[0] + pp.L2 * np.sin(q[1])]
        a = np.array([0.0, pp.H + q[0] - pp.A_DEPTH])
        u = model.spring(q[1])[1]
        b = np.array([pp.RB * np.cos(q[1]), pp.H + q[0] + pp.RB * np.sin(q[1])])
        heights += [(a + pp.L3 * u)[1], (b - pp.L4 * u)[1]]
        potential = pp.G * np.dot([pp.M1, pp.M2, pp.M3, pp.M4], heights)
        spring = -pp.F0 * length + 0.5 * pp.K_GS * (pp.L0 - length) ** 2  # ∂V/∂L = −F
        return 0.5 * dq @ model.mass_matrix(q) @ dq + potential + spring

    y0 = np.array([0.1, 0.3, 0.2, 1.5])
    sol = solve_ivp(lambda _t, y: np.concatenate([y[2:], model.forward(y[:2], y[2:], np.zeros(2))]), (0, 0.5), y0, rtol=1e-12, atol=1e-12)
    drift = max(abs(energy(y) - energy(y0)) for y in sol.y.T)
    assert drift < 1e-10 * abs(energy(y0))  # measured: 1e-13 relative


def _rust_tool_class():
    for name in ("trajscale.robots", "trajscale._core"):
        try:
            module = importlib.import_module(name)
        except ImportError:
            continue
        cls = getattr(module, "PositioningTool", None)
        if cls is not None:
            return cls
    pytest.skip("no Python binding of the Rust PositioningTool (trajscale.robots / trajscale._core)")


@pytest.mark.parametrize(("payload", "friction"), [(0.0, (0.0, 0.0)), (0.0, (0.0, 1.5)), (2.5, (0.3, 1.5))])
def test_rust_dynamics_match_the_numpy_model(payload, friction):
    tool = _rust_tool_class()(payload=payload, friction=friction)
    model = pp.PositioningTool(friction=friction, payload=payload)
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = np.array([rng.uniform(-0.05, 0.55), rng.uniform(-np.pi / 2, np.pi / 2)])
        dq = rng.uniform(-3.0, 3.0, size=2)
        np.testing.assert_allclose(np.asarray(tool.mass_matrix(q)), model.mass_matrix(q), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.asarray(tool.bias(q, dq)), model.bias(q, dq), rtol=1e-12, atol=1e-12)
