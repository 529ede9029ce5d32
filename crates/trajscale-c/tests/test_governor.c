/* Tests of the governed, jerk-limited rate through the C ABI (docs/smooth-scaling.md) against
 * hand-worked numbers of the textbook jerk-limited profile: from rest to rate 1 with A = 2 /s,
 * J = 20 /s^2, dv = 1 >= A^2/J, so it takes dv/A + A/J = 0.6 s and covers (0 + 1)/2 * 0.6 = 0.3 s
 * of the path. Built and run by tests/Makefile; prints "N passed, M failed". */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "trajscale.h"

#include "check.h"

#define A TEST_RATE_ACCEL /* 2 /s */
#define J TEST_RATE_JERK  /* 20 /s^2 */

/* A policy that never changes the rate for errors below 1e6 %: every decision stays 1. */
static TsScalerConfig governed_config(double duration) {
    return governed_config_with(duration, ts_policy_semi_constant(0.0, 1e6, 1.05, 0.77));
}

static TsTimeScaler *new_governed(double duration) {
    TsScalerConfig cfg = governed_config(duration);
    TsTimeScaler *h = NULL;
    CHECK_CODE(ts_time_scaler_new(&cfg, &h), TS_OK);
    return h;
}

/* Runs the scaler at 1 kHz from its last time to `until` (exclusive of neither end). */
static TsTick run_until(TsTimeScaler *h, double *t, double until) {
    TsTick tick;
    memset(&tick, 0, sizeof tick);
    while (*t < until - 1e-12) {
        *t += 1e-3;
        if (*t > until) *t = until;
        ts_time_scaler_update(h, *t, 0.0, &tick);
    }
    return tick;
}

static void test_start_follows_the_textbook_profile(void) {
    TsTimeScaler *h = new_governed(10.0);
    TsTick tick;
    double t = 0.0;
    /* Phase 1 (jerk +J): rate = J t^2/2, rate_dot = J t, s = J t^3/6. */
    CHECK_CODE(ts_time_scaler_update(h, 0.05, 0.0, &tick), TS_WORKING);
    CHECK_NEAR(tick.rate, J * 0.05 * 0.05 / 2.0, 1e-12);
    CHECK_NEAR(tick.rate_dot, J * 0.05, 1e-12);
    CHECK_NEAR(tick.s, J * 0.05 * 0.05 * 0.05 / 6.0, 1e-12);
    t = 0.05;
    tick = run_until(h, &t, 0.6);
    CHECK_NEAR(tick.rate, 1.0, 1e-9);
    CHECK_NEAR(tick.rate_dot, 0.0, 1e-9);
    CHECK_NEAR(tick.s, 0.3, 1e-9);
    tick = run_until(h, &t, 1.0);
    CHECK_NEAR(tick.s, 0.7, 1e-9);
    double f = NAN;
    CHECK_CODE(ts_time_scaler_speed_factor(h, TS_SPEED_FACTOR_PERCENT, &f), TS_OK);
    CHECK_NEAR(f, 100.0, 1e-7);
    CHECK_CODE(ts_time_scaler_speed_factor(h, TS_SPEED_FACTOR_FRACTION, &f), TS_OK);
    CHECK_NEAR(f, 1.0, 1e-9);
    CHECK_CODE(ts_time_scaler_speed_factor(h, 7, &f), TS_ERR_INVALID_CONFIG);
    TsProgress p;
    CHECK_CODE(ts_time_scaler_progress(h, &p), TS_OK);
    CHECK_NEAR(p.s, 0.7, 1e-9);
    CHECK_NEAR(p.fraction, 0.07, 1e-10);
    CHECK_NEAR(p.remaining, 9.3, 1e-8);
    CHECK(p.remaining_bound >= p.remaining);
    CHECK(!p.paused && !p.stopped && !p.finished);
    ts_time_scaler_free(h);
}

/* Stop at rate 1 (s = 0.7 at t = 1): the same profile backwards, 0.6 s and 0.3 s of path. */
static void test_stop_reports_when_and_where(void) {
    TsTimeScaler *h = new_governed(10.0);
    double t = 0.0;
    run_until(h, &t, 1.0);
    TsStopReport r;
    CHECK_CODE(ts_time_scaler_stop(h, &r), TS_OK);
    CHECK_NEAR(r.t_rest, 1.6, 1e-9);
    CHECK_NEAR(r.s_rest, 1.0, 1e-9);
    TsTick tick = run_until(h, &t, 1.6);
    CHECK_NEAR(tick.rate, 0.0, 1e-12);
    CHECK_NEAR(tick.s, 1.0, 1e-9);
    tick = run_until(h, &t, 3.0);
    CHECK_NEAR(tick.s, 1.0, 1e-9);
    TsProgress p;
    CHECK_CODE(ts_time_scaler_progress(h, &p), TS_OK);
    CHECK(p.stopped && !p.finished && isinf(p.remaining_bound));
    CHECK_CODE(ts_time_scaler_resume(h), TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "stopped") != NULL);
    /* A reset starts again from rest. */
    CHECK_CODE(ts_time_scaler_reset(h), TS_OK);
    CHECK_CODE(ts_time_scaler_update(h, 0.05, 0.0, &tick), TS_WORKING);
    CHECK_NEAR(tick.rate, J * 0.05 * 0.05 / 2.0, 1e-12);
    ts_time_scaler_free(h);
}

static void test_pause_holds_and_resume_restarts(void) {
    TsTimeScaler *h = new_governed(10.0);
    double t = 0.0;
    run_until(h, &t, 1.0);
    CHECK_CODE(ts_time_scaler_pause(h), TS_OK);
    TsTick tick = run_until(h, &t, 2.0);
    CHECK_NEAR(tick.s, 1.0, 1e-9);
    CHECK(tick.rate == 0.0);
    TsProgress p;
    CHECK_CODE(ts_time_scaler_progress(h, &p), TS_OK);
    CHECK(p.paused && isinf(p.remaining));
    CHECK_CODE(ts_time_scaler_resume(h), TS_OK);
    /* From rest again: 0.6 s and 0.3 s of path to reach rate 1. */
    tick = run_until(h, &t, 2.6);
    CHECK_NEAR(tick.rate, 1.0, 1e-9);
    CHECK_NEAR(tick.s, 1.3, 1e-9);
    ts_time_scaler_free(h);
}

/* Override 0.5 at rate 1: dv = 0.5 >= A^2/J, so 0.5/A + A/J = 0.35 s and 0.75 * 0.35 s of path. */
static void test_override(void) {
    TsTimeScaler *h = new_governed(10.0);
    double t = 0.0;
    run_until(h, &t, 1.0);
    CHECK_CODE(ts_time_scaler_set_override(h, 0.5), TS_OK);
    TsTick tick = run_until(h, &t, 1.35);
    CHECK_NEAR(tick.rate, 0.5, 1e-9);
    CHECK_NEAR(tick.s, 0.7 + 0.75 * 0.35, 1e-9);
    CHECK_CODE(ts_time_scaler_set_override(h, 1.5), TS_ERR_INVALID_CONFIG);
    CHECK_CODE(ts_time_scaler_set_override(h, NAN), TS_ERR_INVALID_CONFIG);
    CHECK_CODE(ts_time_scaler_set_override(NULL, 0.5), TS_ERR_NULL);
    ts_time_scaler_free(h);
}

/* A uniform cap of 0.5 over the whole path: the rate settles at 0.5 and never exceeds it, and the
 * motion comes to rest exactly at T_orig. */
static void test_cells_cap_and_end(void) {
    TsTimeScaler *h = new_governed(2.0);
    const double caps[4] = {0.5, 0.5, 0.5, 0.5};
    CHECK_CODE(ts_time_scaler_set_caps(h, caps, 4), TS_OK);
    CHECK_CODE(ts_time_scaler_set_caps(h, caps, 0), TS_ERR_TOO_FEW_POINTS);
    const double bad[2] = {0.5, -1.0};
    CHECK_CODE(ts_time_scaler_set_caps(h, bad, 2), TS_ERR_INVALID_CONFIG);
    TsTick tick;
    double t = 0.0, peak = 0.0;
    TsStatus code = TS_WORKING;
    while (code == TS_WORKING && t < 20.0) {
        t += 1e-3;
        code = ts_time_scaler_update(h, t, 0.0, &tick);
        if (tick.rate > peak) peak = tick.rate;
    }
    CHECK_CODE(code, TS_FINISHED);
    CHECK(peak <= 0.5 * (1.0 + 1e-12));
    CHECK_NEAR(peak, 0.5, 1e-9);
    CHECK_NEAR(tick.s, 2.0, 0.0);
    ts_time_scaler_free(h);
}

static void test_ungoverned_calls_fail_and_config_names_the_field(void) {
    TsScalerConfig cfg = ts_scaler_config_default(10.0, 0.05, ts_policy_semi_constant(0.5, 10.0, 1.05, 0.77));
    TsTimeScaler *h = NULL;
    CHECK_CODE(ts_time_scaler_new(&cfg, &h), TS_OK);
    CHECK_CODE(ts_time_scaler_pause(h), TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "rate_limits") != NULL);
    TsProgress p;
    CHECK_CODE(ts_time_scaler_progress(h, &p), TS_OK);
    /* Ungoverned, total mode: the rate is never below min_rate = 0.05. */
    CHECK_NEAR(p.remaining_bound, 10.0 / 0.05, 1e-9);
    ts_time_scaler_free(h);

    cfg.rate_accel = A;
    CHECK_CODE(ts_time_scaler_new(&cfg, &h), TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "rate_jerk") != NULL);
    cfg.rate_jerk = J;
    cfg.rate_slew = 1.0;
    CHECK_CODE(ts_time_scaler_new(&cfg, &h), TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "rate_slew") != NULL);
}

/* The planar two-link arm (unit links) as the tool map. */
static void planar_arm(const double *q, size_t dof, double *p, size_t dim, void *user) {
    (void)dof;
    (void)dim;
    *(int *)user += 1;
    p[0] = cos(q[0]) + cos(q[0] + q[1]);
    p[1] = sin(q[0]) + sin(q[0] + q[1]);
}

/* Joint and tool caps on a quintic: |dq_ref_i| <= v_i and the tool speed, |J(q) dq_ref|, <= v_tool
 * at every tick (the tool speed from the arm's Jacobian, written out here). */
static void test_tracking_caps(void) {
    const double q0[2] = {0.0, 0.3}, q1[2] = {1.5, -1.0};
    /* A policy that speeds up: the caps must hold it. */
    TsScalerConfig cfg = governed_config_with(1.0, ts_policy_semi_constant(0.5, 10.0, 2.0, 0.77));
    cfg.mode = TS_MODE_REMAINING;
    TsNearestConfig near = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    CHECK_CODE(ts_tracking_new_quintic(q0, q1, 2, 2.0, &cfg, 0.1, &near, &h), TS_OK);

    TsCapsConfig caps = ts_caps_config_default();
    CHECK_CODE(ts_tracking_set_caps(h, &caps), TS_ERR_INVALID_CONFIG);
    const double vmax[2] = {0.6, 0.9};
    caps.joint_velocity = vmax;
    caps.joint_velocity_len = 3;
    CHECK_CODE(ts_tracking_set_caps(h, &caps), TS_ERR_SIZE_MISMATCH);
    caps.joint_velocity_len = 2;
    caps.tool_speed = 1.0;
    CHECK_CODE(ts_tracking_set_caps(h, &caps), TS_ERR_NULL);
    int calls = 0;
    caps.tool_map = planar_arm;
    caps.tool_map_user = &calls;
    caps.tool_dim = 2;
    caps.cells = 400;
    CHECK_CODE(ts_tracking_set_caps(h, &caps), TS_OK);
    CHECK(calls > 0);
    calls = 0;

    double q_ref[2] = {0.0, 0.3}, dq_ref[2], ddq_ref[2], joint = 0.0, tool = 0.0;
    TsTick tick;
    TsStatus code = TS_WORKING;
    for (int k = 1; k <= 60000 && code == TS_WORKING; ++k) {
        double q[2] = {q_ref[0], q_ref[1]}; /* perfect tracking: the policy speeds up */
        code = ts_tracking_update(h, k * 1e-3, q, 2, q_ref, dq_ref, ddq_ref, 2, &tick);
        for (int i = 0; i < 2; ++i) {
            const double ratio = fabs(dq_ref[i]) / vmax[i];
            if (ratio > joint) joint = ratio;
        }
        const double a = q_ref[0], b = q_ref[0] + q_ref[1];
        const double vx = -sin(a) * dq_ref[0] - sin(b) * (dq_ref[0] + dq_ref[1]);
        const double vy = cos(a) * dq_ref[0] + cos(b) * (dq_ref[0] + dq_ref[1]);
        const double speed = sqrt(vx * vx + vy * vy);
        if (speed > tool) tool = speed;
    }
    CHECK_CODE(code, TS_FINISHED);
    CHECK(calls == 0); /* the map is only used while the caps are computed */
    CHECK(joint <= 1.0 + 1e-9);
    CHECK(tool <= 1.0 + 1e-9);
    CHECK(joint > 0.9 || tool > 0.9); /* and a cap did bind */
    TsProgress p;
    CHECK_CODE(ts_tracking_progress(h, &p), TS_OK);
    CHECK(p.finished && p.remaining == 0.0 && p.fraction == 1.0);
    double f = NAN;
    CHECK_CODE(ts_tracking_speed_factor(h, TS_SPEED_FACTOR_FRACTION, &f), TS_OK);
    CHECK(f == 0.0);
    CHECK_CODE(ts_tracking_set_override(h, 0.5), TS_OK);
    CHECK_CODE(ts_tracking_pause(h), TS_OK);
    CHECK_CODE(ts_tracking_resume(h), TS_OK);
    TsStopReport r;
    CHECK_CODE(ts_tracking_stop(h, &r), TS_OK);
    CHECK_CODE(ts_tracking_stop(h, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_progress(NULL, &p), TS_ERR_NULL);
    ts_tracking_free(h);

    /* Nearest-point modification and rate limits do not combine (the reference would jump). */
    near.enabled = true;
    CHECK_CODE(ts_tracking_new_quintic(q0, q1, 2, 2.0, &cfg, 0.1, &near, &h), TS_ERR_INVALID_CONFIG);
    CHECK(h == NULL);
}

int main(void) {
    const Test tests[] = {
        {"start follows the textbook profile", test_start_follows_the_textbook_profile},
        {"stop reports when and where", test_stop_reports_when_and_where},
        {"pause holds, resume restarts", test_pause_holds_and_resume_restarts},
        {"override", test_override},
        {"per-cell caps and the end", test_cells_cap_and_end},
        {"ungoverned calls fail, config names the field", test_ungoverned_calls_fail_and_config_names_the_field},
        {"tracking joint and tool caps", test_tracking_caps},
    };
    return RUN_TESTS(tests);
}
