"""The governed, jerk-limited rate from Python (docs/smooth-scaling.md): the textbook profile by
hand, pause / stop / override, typed errors naming the field, and hypothesis properties over
random paths, errors, override changes and pause / resume times: |s̈| and |s⃛| (finite
differences of the rate) within the bounds, joint and tool caps never exceeded on the reference,
s non-decreasing, a pause ends at rest, the remaining-time bound holds."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import trajscale as ts

A, J = 2.0, 20.0
STEADY = ts.SemiConstant(0.0, 1e6, 1.05, 0.77)  # every decision stays 1


def governed(duration=10.0, policy=STEADY, **kw):
    return ts.TimeScaler(duration, 0.05, policy, rate_accel=A, rate_jerk=J, **kw)


def run(scaler, t0, t1, error=0.0, dt=1e-3):
    """Updates at 1 kHz from t0 (exclusive) to t1; returns the clock times and rates."""
    n = int(round((t1 - t0) / dt))
    t = t0 + dt * np.arange(1, n + 1)
    out = scaler.run(t, np.full(n, error))
    return t, out


def test_the_start_follows_the_textbook_profile():
    # 0 -> 1 with A = 2, J = 20: dv >= A^2/J, so dv/A + A/J = 0.6 s over (0 + 1)/2 * 0.6 = 0.3 s.
    sc = governed()
    assert sc.rate_limits == (A, J)
    sc.update(0.05, 0.0)
    assert sc.rate == pytest.approx(J * 0.05**2 / 2, abs=1e-12)
    assert sc.s == pytest.approx(J * 0.05**3 / 6, abs=1e-12)
    run(sc, 0.05, 0.6)
    assert sc.rate == pytest.approx(1.0, abs=1e-9)
    assert sc.s == pytest.approx(0.3, abs=1e-9)
    assert sc.speed_factor() == pytest.approx(1.0, abs=1e-9)
    assert sc.speed_factor(percent=True) == pytest.approx(100.0, abs=1e-7)
    p = sc.progress()
    assert p.fraction == pytest.approx(0.03, abs=1e-10)
    assert p.remaining == pytest.approx(9.7, abs=1e-8)
    assert p.remaining_bound >= p.remaining
    assert "Progress(" in repr(p)


def test_pause_resume_stop_and_override():
    sc = governed()
    run(sc, 0.0, 1.0)  # rate 1 from 0.6 s: s = 0.7
    sc.pause()
    run(sc, 1.0, 2.0)
    assert sc.rate == 0.0 and sc.s == pytest.approx(1.0, abs=1e-9)
    assert sc.progress().paused and math.isinf(sc.progress().remaining_bound)
    sc.resume()
    run(sc, 2.0, 2.6)
    assert sc.rate == pytest.approx(1.0, abs=1e-9) and sc.s == pytest.approx(1.3, abs=1e-9)
    # Override 0.5: dv = 0.5, so 0.5/A + A/J = 0.35 s over 0.75 * 0.35 s of path.
    sc.set_override(0.5)
    assert sc.speed_override == 0.5
    run(sc, 2.6, 2.95)
    assert sc.rate == pytest.approx(0.5, abs=1e-9)
    assert sc.s == pytest.approx(1.3 + 0.75 * 0.35, abs=1e-9)
    # Stop from 0.5: 0.5/A + A/J = 0.35 s over 0.25 * 0.35 s.
    report = sc.stop()
    assert report.t_rest == pytest.approx(3.3, abs=1e-9)
    assert report.s_rest == pytest.approx(sc.s + 0.25 * 0.35, abs=1e-9)
    run(sc, 2.95, 4.0)
    assert sc.rate == 0.0 and sc.s == pytest.approx(report.s_rest, abs=1e-9)
    with pytest.raises(ts.ConfigError) as err:
        sc.resume()
    assert err.value.field == "resume"
    sc.reset()
    assert not sc.progress().stopped and sc.speed_override == 1.0


def test_typed_errors_name_the_field():
    with pytest.raises(ts.ConfigError) as err:
        ts.TimeScaler(10.0, 0.05, STEADY, rate_accel=2.0)
    assert err.value.field == "rate_jerk"
    with pytest.raises(ts.ConfigError) as err:
        ts.TimeScaler(10.0, 0.05, STEADY, rate_accel=-2.0, rate_jerk=1.0)
    assert err.value.field == "rate_accel"
    with pytest.raises(ts.ConfigError) as err:
        ts.TimeScaler(10.0, 0.05, STEADY, rate_slew=1.0, rate_accel=2.0, rate_jerk=1.0)
    assert err.value.field == "rate_slew"
    plain = ts.TimeScaler(10.0, 0.05, STEADY)
    for call in (plain.pause, plain.resume, lambda: plain.set_override(0.5), plain.stop):
        with pytest.raises(ts.ConfigError) as err:
            call()
        assert err.value.field == "rate_limits"
    assert plain.rate_limits is None
    sc = governed()
    for bad in (-0.1, 1.5, math.nan):
        with pytest.raises(ts.ConfigError) as err:
            sc.set_override(bad)
        assert err.value.field == "override"
    with pytest.raises(ts.ConfigError) as err:
        sc.set_caps(np.array([1.0, 0.0]))
    assert err.value.field == "caps"
    path = ts.Quintic(np.zeros(2), np.ones(2), 10.0)
    tr = ts.TrackingScaler(path, governed(), ts.JointError(0.1))
    with pytest.raises(ts.ConfigError) as err:
        tr.set_caps()
    assert err.value.field == "caps"
    with pytest.raises(ts.ShapeError):
        tr.set_caps(joint_velocity=np.ones(3))
    with pytest.raises(ts.ConfigError) as err:
        tr.set_caps(tool_speed=1.0)
    assert err.value.field == "tool_map"
    with pytest.raises(ts.ConfigError) as err:
        tr.set_caps(tool_speed=1.0, tool_map=lambda q: q)
    assert err.value.field == "tool_dim"
    with pytest.raises(ts.ConfigError) as err:
        ts.TrackingScaler(path, governed(), ts.JointError(0.1), nearest=ts.Nearest())
    assert err.value.field == "nearest"


def test_a_per_cell_cap_holds_and_the_motion_rests_at_the_end():
    sc = governed(3.0, policy=ts.SemiConstant(0.5, 10.0, 1.5, 0.77))
    sc.set_caps(np.full(30, 0.7))
    t, out = run(sc, 0.0, 20.0)
    assert out["rate"].max() <= 0.7 * (1 + 1e-12)
    assert out["rate"].max() == pytest.approx(0.7, abs=1e-9)
    assert out["s"][-1] == 3.0 and out["rate"][-1] == 0.0
    done = out["status"] == ts.Status.FINISHED
    assert done.any()


def arm(q):
    """Planar two-link arm with unit links."""
    return np.array([math.cos(q[0]) + math.cos(q[0] + q[1]), math.sin(q[0]) + math.sin(q[0] + q[1])])


def arm_speed(q, dq):
    a, b = q[0], q[0] + q[1]
    vx = -math.sin(a) * dq[0] - math.sin(b) * (dq[0] + dq[1])
    vy = math.cos(a) * dq[0] + math.cos(b) * (dq[0] + dq[1])
    return math.hypot(vx, vy)


@st.composite
def setups(draw):
    n = draw(st.integers(3, 5))
    steps = draw(st.lists(st.floats(0.3, 1.0), min_size=n - 1, max_size=n - 1))
    times = np.concatenate([[0.0], np.cumsum(steps)])
    points = np.array(draw(st.lists(st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=2), min_size=n, max_size=n)))
    path = ts.Spline(times, points)
    policy = ts.SemiConstant(0.5, 10.0, draw(st.floats(1.0, 2.0)), draw(st.floats(0.3, 1.0)))
    limits = (draw(st.floats(0.3, 5.0)), draw(st.floats(2.0, 100.0)))
    scaler = ts.TimeScaler(
        path.duration,
        draw(st.floats(0.02, 0.3)),
        policy,
        mode=draw(st.sampled_from(["total", "remaining", "absolute"])),
        min_rate=draw(st.floats(0.2, 0.6)),
        max_rate=draw(st.floats(1.0, 3.0)),
        rate_accel=limits[0],
        rate_jerk=limits[1],
    )
    joint = draw(st.one_of(st.none(), st.lists(st.floats(0.15, 1.5), min_size=2, max_size=2)))
    tool = draw(st.one_of(st.none(), st.floats(0.15, 1.5)))
    errors = draw(st.lists(st.floats(0.0, 30.0), min_size=1, max_size=20))
    events = sorted(
        draw(
            st.lists(
                st.tuples(st.floats(0.0, 6.0), st.one_of(st.floats(0.25, 1.0), st.sampled_from(["pause", "resume"]))),
                max_size=5,
            )
        ),
        key=lambda e: e[0],
    )
    return path, scaler, limits, joint, tool, errors, events, draw(st.sampled_from([1e-3, 2e-3, 4e-3]))


@given(setups())
def test_governed_runs_keep_every_bound(setup):
    path, scaler, (a_max, j_max), joint, tool, errors, events, dt = setup
    tr = ts.TrackingScaler(path, scaler, ts.JointError(1.0))
    grid = np.linspace(0.0, path.duration, 4001)
    _, dq_grid, _ = path.sample(grid)
    v_joint = None if joint is None else np.array(joint) * np.abs(dq_grid).max(axis=0).clip(1e-9)
    v_tool = None
    if tool is not None:
        q_grid, _, _ = path.sample(grid)
        v_tool = tool * max(arm_speed(q, dq) for q, dq in zip(q_grid, dq_grid)) + 1e-9
    if v_joint is not None or v_tool is not None:
        tr.set_caps(
            joint_velocity=v_joint,
            tool_speed=v_tool,
            tool_map=None if v_tool is None else arm,
            tool_dim=None if v_tool is None else 2,
            cells=300,
        )
    q_ref = np.zeros(2)
    rates, s_prev, t, k = [0.0, 0.0], 0.0, 0.0, 0
    paused_at, bounds = None, []
    pending = list(events)
    while True:
        k += 1
        t = k * dt
        while pending and pending[0][0] <= t:
            _, e = pending.pop(0)
            bounds.clear()
            if e == "pause":
                tr.pause()
                paused_at = paused_at if paused_at is not None else t
            elif e == "resume":
                tr.resume()
                paused_at = None
            else:
                tr.set_override(e)
        if not pending and paused_at is not None:
            tr.resume()
            paused_at = None
            bounds.clear()
        e = errors[int(t / 0.1) % len(errors)]
        q_ref, dq_ref, _ = tr.update(t, q_ref + np.array([e / 100.0, 0.0]))
        rate = tr.rate
        # |s̈| and |s⃛| from first and second differences of the rate.
        assert abs(rate - rates[-1]) <= a_max * dt * (1 + 1e-9) + 1e-12
        assert abs(rate - 2 * rates[-1] + rates[-2]) <= j_max * dt * dt * (1 + 1e-9) + 1e-12
        rates.append(rate)
        assert tr.s >= s_prev
        s_prev = tr.s
        assert tr.speed_factor(percent=True) == pytest.approx(100.0 * rate)
        if v_joint is not None:
            assert np.all(np.abs(dq_ref) <= v_joint * (1 + 1e-9))
        if v_tool is not None:
            assert arm_speed(q_ref, dq_ref) <= v_tool * (1 + 1e-7)
        if paused_at is not None and t > paused_at + 2 * a_max / j_max + (3.0 + a_max**2 / (2 * j_max)) / a_max:
            assert rate == 0.0 and np.all(dq_ref == 0.0)
        if paused_at is None:
            bounds.append((t, tr.progress().remaining_bound))
        if tr.finished:
            break
        assert t < 200.0, "never finished"
    for t_k, bound in bounds:
        assert t - t_k <= bound + dt


def test_tool_caps_through_a_native_map_and_callable_failures():
    com = ts.robots.arm_com_map()
    path = ts.Quintic(np.array([0.0, 0.2]), np.array([1.2, -0.6]), 2.0)
    tr = ts.TrackingScaler(path, governed(2.0, policy=ts.SemiConstant(0.5, 10.0, 2.0, 0.77), mode="remaining"), ts.JointError(0.1))
    # The centre of mass's speed from central differences of the native map itself.
    grid = np.linspace(0.0, 2.0, 2001)
    q_grid, dq_grid, _ = path.sample(grid)
    h = 1e-6

    def com_speed(q, dq):
        return np.linalg.norm((com(q + h * dq) - com(q - h * dq)) / (2 * h))

    v = 0.5 * max(com_speed(q, dq) for q, dq in zip(q_grid, dq_grid))
    tr.set_caps(tool_speed=v, tool_map=com, cells=400)
    q_ref, peak = np.array([0.0, 0.2]), 0.0
    for k in range(1, 20000):
        q_ref, dq_ref, _ = tr.update(k * 1e-3, q_ref)
        peak = max(peak, com_speed(q_ref, dq_ref))
        if tr.finished:
            break
    assert tr.finished
    assert v * 0.95 < peak <= v * (1 + 1e-6)

    def broken(q):
        raise RuntimeError("sensor map down")

    with pytest.raises(ts.CallbackError, match="sensor map down") as info:  # the one callback of task maps
        tr.set_caps(tool_speed=1.0, tool_map=broken, tool_dim=2)
    assert isinstance(info.value.__cause__, RuntimeError)
    with pytest.raises(ts.ShapeError) as err:
        tr.set_caps(tool_speed=1.0, tool_map=lambda q: [0.0], tool_dim=2)
    assert err.value.field == "tool_map"


def ruckig_leg(ruckig, position, rate, accel, target, a_max, j_max):
    """Ruckig's time-optimal velocity-interface trajectory of the rate from (s, ṡ, s̈) to target."""
    inp = ruckig.InputParameter(1)
    inp.control_interface = ruckig.ControlInterface.Velocity
    inp.current_position, inp.current_velocity, inp.current_acceleration = [position], [rate], [accel]
    inp.target_velocity, inp.target_acceleration = [target], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [100.0], [a_max], [j_max]
    traj = ruckig.Trajectory(1)
    assert ruckig.Ruckig(1).calculate(inp, traj) in (ruckig.Result.Working, ruckig.Result.Finished)
    return traj


def ruckig_state(traj, t):
    p, v, a = traj.at_time(min(t, traj.duration))
    extra = max(t - traj.duration, 0.0)  # the target rate holds after the end
    return p[0] + v[0] * extra, v[0], a[0] if extra == 0.0 else 0.0


@given(
    st.floats(0.5, 5.0),
    st.floats(5.0, 80.0),
    st.lists(st.tuples(st.integers(1, 1500), st.floats(0.1, 1.0)), min_size=1, max_size=4),
)
def test_the_governed_rate_follows_ruckig(a_max, j_max, changes):
    """With no caps and far from the end, the governed rate is Ruckig's velocity-interface
    trajectory, replanned at each override change (both time-optimal)."""
    ruckig = pytest.importorskip("ruckig")
    dt = 1e-3
    sc = ts.TimeScaler(100.0, 0.05, STEADY, rate_accel=a_max, rate_jerk=j_max)
    at = dict(sorted(changes))
    traj, t_leg, target = ruckig_leg(ruckig, 0.0, 0.0, 0.0, 1.0, a_max, j_max), 0.0, 1.0
    steps = max(at) + 800
    for k in range(1, steps + 1):
        sc.update(k * dt, 0.0)
        if k in at:
            # The override acts from this update on, in both.
            p, v, a = ruckig_state(traj, k * dt - t_leg)
            target = at[k]
            traj, t_leg = ruckig_leg(ruckig, p, v, a, target, a_max, j_max), k * dt
            sc.set_override(target)
    p, v, _ = ruckig_state(traj, steps * dt - t_leg)
    assert sc.rate == pytest.approx(v, abs=1e-7)
    assert sc.s == pytest.approx(p, abs=1e-7)


def test_a_governed_tracker_pickled_mid_motion_resumes_exactly():
    # Mid-motion: caps installed, override lowered, paused and resumed, still accelerating; the
    # copy and the original then see the same measurements and must give bit-identical outputs.
    import pickle

    path = ts.Quintic(np.zeros(2), np.array([1.0, -0.5]), 4.0)
    sc = ts.TimeScaler(4.0, 0.05, ts.Hyperbolic(5.0, 0.5, 1.5), rate_accel=A, rate_jerk=J)
    tr = ts.TrackingScaler(path, sc, ts.JointError(0.1))
    tr.set_caps(joint_velocity=[0.6, 0.6], cells=200)
    q = np.zeros(2)
    t = 0.0
    for k in range(1, 1200):
        t = k * 1e-3
        if k == 300:
            tr.set_override(0.7)
        if k == 600:
            tr.pause()
        if k == 900:
            tr.resume()
        q_ref, _, _ = tr.update(t, q)
        q = q_ref + 0.01 * math.sin(7.0 * t)
    assert tr.rate > 0.0 and sc.rate == 0.0  # the tracker drives its own copy of `sc`
    s_saved = tr.s
    copy = pickle.loads(pickle.dumps(tr))
    assert copy.speed_override == 0.7
    for k in range(1200, 5000):
        t = k * 1e-3
        a, b = tr.update(t, q), copy.update(t, q)
        for x, y in zip(a, b):
            np.testing.assert_array_equal(x, y)
        assert (tr.s, tr.rate, tr.speed_factor()) == (copy.s, copy.rate, copy.speed_factor())
        q = a[0] + 0.01 * math.sin(7.0 * t)
    assert copy.s > s_saved  # the copy went on moving, not only stood still alike


def test_a_governed_time_scaler_pickles_its_caps_and_hold():
    import pickle

    sc = governed(duration=4.0)
    sc.set_caps([0.5] * 10 + [math.inf] * 10)
    run(sc, 0.0, 0.8)
    sc.stop()
    copy = pickle.loads(pickle.dumps(sc))
    assert copy.progress().stopped and copy.rate_limits == (A, J)
    _, a = run(sc, 0.8, 3.0)
    _, b = run(copy, 0.8, 3.0)
    np.testing.assert_array_equal(a["s"], b["s"])
    np.testing.assert_array_equal(a["rate"], b["rate"])
    with pytest.raises(ts.ConfigError, match="resume"):
        copy.resume()
