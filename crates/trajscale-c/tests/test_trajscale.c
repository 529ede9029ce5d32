/* Tests of the C ABI against hand-worked numbers (docs/algorithm.md, the paper's eqs. 19-29).
 * Built and run by tests/Makefile; prints "N passed, M failed" and exits non-zero on a failure. */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "trajscale.h"

#include "check.h"

/* The paper's semi-constant constants (Section V-B): e1 = 0.5 %, e2 = 10 %, c1 = 1.05, c2 = 0.77. */
#define E1 0.5
#define E2 10.0
#define SPEEDUP 1.05
#define SLOWDOWN 0.77

static TsScalerConfig paper_config(double duration, double t_check) {
    return ts_scaler_config_default(duration, t_check, ts_policy_semi_constant(E1, E2, SPEEDUP, SLOWDOWN));
}

/* A policy that never changes the rate for errors below 1e6 %: the time map stays s = t. */
static TsScalerConfig identity_config(double t_check) {
    return ts_scaler_config_default(1.0, t_check, ts_policy_semi_constant(0.0, 1e6, SPEEDUP, SLOWDOWN));
}

static TsTimeScaler *new_scaler(const TsScalerConfig *cfg) {
    TsTimeScaler *h = NULL;
    CHECK_CODE(ts_time_scaler_new(cfg, &h), TS_OK);
    CHECK(h != NULL);
    return h;
}

static double rate_of(const TsTimeScaler *h) {
    double v = NAN;
    CHECK_CODE(ts_time_scaler_rate(h, &v), TS_OK);
    return v;
}

static double offset_of(const TsTimeScaler *h) {
    double v = NAN;
    CHECK_CODE(ts_time_scaler_offset(h, &v), TS_OK);
    return v;
}

static double travel_time_of(const TsTimeScaler *h) {
    double v = NAN;
    CHECK_CODE(ts_time_scaler_travel_time(h, &v), TS_OK);
    return v;
}

/* The rate and travel time after one check at t_c = 0.5 (s_c = 0.5) of a 10 s motion. */
static void first_check(TsScalerConfig cfg, double error, double *rate, double *travel_time) {
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    CHECK_CODE(ts_time_scaler_update(h, 0.25, error, &tick), TS_WORKING);
    CHECK(!tick.checked);
    CHECK_CODE(ts_time_scaler_update(h, 0.5, error, &tick), TS_WORKING);
    CHECK(tick.checked);
    *rate = rate_of(h);
    *travel_time = travel_time_of(h);
    ts_time_scaler_free(h);
}

/* Eq. 24 with a constant error >= e2: T = T_orig / c2^k after the k-th check, and the map of
 * eqs. 28-29 through (t_c, s_c): a = (T_orig - s_c)/(T - t_c), b = (T s_c - T_orig t_c)/(T - t_c). */
static void test_total_mode_constant_large_error(void) {
    const double T_orig = 10.0, T_check = 0.5, error = 20.0;
    TsScalerConfig cfg = paper_config(T_orig, T_check);
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    double a = 1.0, b = 0.0, T = T_orig;
    for (int k = 1; k <= 6; ++k) {
        const double t_c = k * T_check, t_mid = t_c - 0.25;
        CHECK_CODE(ts_time_scaler_update(h, t_mid, error, &tick), TS_WORKING);
        CHECK(!tick.checked);
        CHECK_NEAR(tick.s, a * t_mid + b, 1e-12); /* eq. 23 between checks */
        CHECK_NEAR(tick.rate, a, 1e-12);

        CHECK_CODE(ts_time_scaler_update(h, t_c, error, &tick), TS_WORKING);
        CHECK(tick.checked);
        const double s_c = a * t_c + b;
        CHECK_NEAR(tick.s, s_c, 1e-12);
        T = T / SLOWDOWN;
        CHECK_NEAR(T, T_orig / pow(SLOWDOWN, k), 1e-9);
        a = (T_orig - s_c) / (T - t_c);             /* eq. 28 */
        b = (T * s_c - T_orig * t_c) / (T - t_c);   /* eq. 29 */
        CHECK_NEAR(travel_time_of(h), T_orig / pow(SLOWDOWN, k), 1e-9);
        CHECK_NEAR(rate_of(h), a, 1e-12);
        CHECK_NEAR(offset_of(h), b, 1e-12);
        CHECK_NEAR(tick.rate, a, 1e-12);
        CHECK_NEAR(a * T + b, T_orig, 1e-9); /* eq. 27: the new end maps to the old one */
        if (k == 1) {
            /* By hand: T = 10/0.77 = 12.987012987..., a = 9.5/12.487012987..., b = 1.4935064935.../12.487012987... */
            CHECK_NEAR(travel_time_of(h), 12.987012987012987, 1e-12);
            CHECK_NEAR(rate_of(h), 0.7607904316172647, 1e-12);
            CHECK_NEAR(offset_of(h), 0.11960478419136765, 1e-12);
        }
    }
    ts_time_scaler_free(h);
}

/* A check fires at exactly t = k*T_check (also when k*0.1 is not exact in binary), never between;
 * missed instants collapse into one check. */
static void test_check_instants(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.1);
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    for (int k = 1; k <= 20; ++k) {
        CHECK_CODE(ts_time_scaler_update(h, k * 0.1 - 0.05, 5.0, &tick), TS_WORKING);
        CHECK(!tick.checked);
        CHECK_CODE(ts_time_scaler_update(h, k * 0.1, 5.0, &tick), TS_WORKING);
        CHECK(tick.checked);
    }
    /* From t = 2.0 straight to 2.55: one check; the next is at 2.6, not before. */
    CHECK_CODE(ts_time_scaler_update(h, 2.55, 5.0, &tick), TS_WORKING);
    CHECK(tick.checked);
    CHECK_CODE(ts_time_scaler_update(h, 2.59, 5.0, &tick), TS_WORKING);
    CHECK(!tick.checked);
    CHECK_CODE(ts_time_scaler_update(h, 2.6, 5.0, &tick), TS_WORKING);
    CHECK(tick.checked);
    /* e1 <= e < e2: factor 1, the map never changed. */
    CHECK_NEAR(rate_of(h), 1.0, 1e-12);
    CHECK_NEAR(travel_time_of(h), 10.0, 1e-12);
    CHECK_NEAR(tick.s, 2.6, 1e-12);
    ts_time_scaler_free(h);
}

/* Factors of both policies (eqs. 19, 21) and the three modes, at the first check (t_c = s_c = 0.5). */
static void test_policies_and_modes(void) {
    double a, T;
    TsScalerConfig cfg = paper_config(10.0, 0.5);

    first_check(cfg, 5.0, &a, &T); /* e1 <= e < e2: c = 1 */
    CHECK_NEAR(a, 1.0, 1e-12);
    CHECK_NEAR(T, 10.0, 1e-12);

    first_check(cfg, 0.1, &a, &T); /* e < e1: c = 1.05, T = 10/1.05 */
    CHECK_NEAR(T, 10.0 / 1.05, 1e-12);
    CHECK_NEAR(a, 9.5 / (10.0 / 1.05 - 0.5), 1e-12);

    cfg.policy = ts_policy_hyperbolic(5.0, 0.25, 2.0);
    first_check(cfg, 10.0, &a, &T); /* c = 5/10 = 0.5: T = 20 */
    CHECK_NEAR(T, 20.0, 1e-12);
    CHECK_NEAR(a, 9.5 / 19.5, 1e-12);
    first_check(cfg, 0.0, &a, &T); /* e = 0: max_factor 2, T = 5 */
    CHECK_NEAR(T, 5.0, 1e-12);
    CHECK_NEAR(a, 9.5 / 4.5, 1e-12);
    first_check(cfg, 100.0, &a, &T); /* 5/100 clamped to min_factor 0.25: T = 40 */
    CHECK_NEAR(T, 40.0, 1e-12);

    /* remaining: a_new = c * a_old; absolute: a_new = c. Two checks with e >= e2. */
    const TsMode modes[2] = {TS_MODE_REMAINING, TS_MODE_ABSOLUTE};
    const double second_rate[2] = {SLOWDOWN * SLOWDOWN, SLOWDOWN};
    for (int m = 0; m < 2; ++m) {
        TsScalerConfig mc = paper_config(10.0, 0.5);
        mc.mode = modes[m];
        TsTimeScaler *h = new_scaler(&mc);
        TsTick tick;
        CHECK_CODE(ts_time_scaler_update(h, 0.5, 20.0, &tick), TS_WORKING);
        CHECK_NEAR(rate_of(h), SLOWDOWN, 1e-12);
        CHECK_NEAR(travel_time_of(h), 0.5 + 9.5 / SLOWDOWN, 1e-12);
        CHECK_CODE(ts_time_scaler_update(h, 1.0, 20.0, &tick), TS_WORKING);
        CHECK_NEAR(rate_of(h), second_rate[m], 1e-12);
        ts_time_scaler_free(h);
    }
}

/* A large error forever: the rate is clamped to min_rate, s never decreases and the motion ends by
 * T_orig / min_rate; then the rate is 0 and the status stays finished. */
static void test_large_error_still_finishes(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    double s_last = 0.0, min_seen = 1.0;
    int k = 1, code = TS_WORKING;
    for (; code == TS_WORKING && k <= 30000; ++k) {
        code = ts_time_scaler_update(h, k * 0.01, 50.0, &tick);
        CHECK(tick.s >= s_last && tick.s <= 10.0);
        s_last = tick.s;
        if (code == TS_WORKING && tick.rate < min_seen) min_seen = tick.rate;
    }
    CHECK_CODE(code, TS_FINISHED);
    CHECK(k * 0.01 <= 10.0 / 0.05 + 0.02);
    CHECK_NEAR(min_seen, 0.05, 1e-12);
    CHECK_NEAR(tick.s, 10.0, 0.0);
    CHECK_NEAR(tick.rate, 0.0, 0.0);
    bool finished = false;
    CHECK_CODE(ts_time_scaler_finished(h, &finished), TS_OK);
    CHECK(finished);
    CHECK_CODE(ts_time_scaler_update(h, 1000.0, 0.0, &tick), TS_FINISHED);
    CHECK_NEAR(tick.s, 10.0, 0.0);
    ts_time_scaler_free(h);
}

/* The clock going backwards or not finite: status 2, no check, s unchanged. */
static void test_clock_backwards(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    CHECK_CODE(ts_time_scaler_update(h, 1.25, 5.0, &tick), TS_WORKING);
    const double s = tick.s;
    CHECK_CODE(ts_time_scaler_update(h, 0.75, 50.0, &tick), TS_CLOCK_IGNORED);
    CHECK(tick.status == TS_CLOCK_IGNORED && !tick.checked);
    CHECK_NEAR(tick.s, s, 0.0);
    CHECK_CODE(ts_time_scaler_update(h, NAN, 50.0, &tick), TS_CLOCK_IGNORED);
    CHECK_CODE(ts_time_scaler_update(h, INFINITY, 50.0, &tick), TS_CLOCK_IGNORED);
    CHECK_NEAR(tick.s, s, 0.0);
    CHECK_NEAR(rate_of(h), 1.0, 0.0);
    CHECK_CODE(ts_time_scaler_update(h, 1.5, 5.0, &tick), TS_WORKING);
    CHECK(tick.checked);
    CHECK_NEAR(tick.s, 1.5, 1e-12);
    ts_time_scaler_free(h);
}

/* A NaN or infinite error is a failed sensor: the slowest factor, finite outputs. */
static void test_non_finite_error_slows_down(void) {
    const double errors[2] = {NAN, INFINITY};
    for (int i = 0; i < 2; ++i) {
        double a, T;
        first_check(paper_config(10.0, 0.5), errors[i], &a, &T);
        CHECK_NEAR(T, 10.0 / SLOWDOWN, 1e-12);
        CHECK(isfinite(a) && a < 1.0);
    }
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    cfg.policy = ts_policy_hyperbolic(5.0, 0.25, 2.0);
    double a, T;
    first_check(cfg, NAN, &a, &T);
    CHECK_NEAR(T, 40.0, 1e-12);
}

/* The optional initial check at t = 0 only slows down. */
static void test_initial_check(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    cfg.initial_check = true;
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    CHECK_CODE(ts_time_scaler_update(h, 0.0, 20.0, &tick), TS_WORKING);
    CHECK(tick.checked);
    CHECK_NEAR(travel_time_of(h), 10.0 / SLOWDOWN, 1e-12);
    CHECK_NEAR(rate_of(h), SLOWDOWN, 1e-12);

    CHECK_CODE(ts_time_scaler_reset(h), TS_OK);
    CHECK_CODE(ts_time_scaler_update(h, 0.0, 0.0, &tick), TS_WORKING); /* small error: no speed-up */
    CHECK(tick.checked);
    CHECK_NEAR(travel_time_of(h), 10.0, 1e-12);
    CHECK_NEAR(rate_of(h), 1.0, 1e-12);
    ts_time_scaler_free(h);
}

/* With rate_slew the rate ramps: |da/dt| = 0.5 1/s from 1 towards 0.7608. */
static void test_rate_slew(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    cfg.rate_slew = 0.5;
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    CHECK_CODE(ts_time_scaler_update(h, 0.5, 20.0, &tick), TS_WORKING);
    CHECK(tick.checked);
    CHECK_NEAR(tick.rate, 1.0, 1e-12);
    CHECK_NEAR(tick.rate_dot, -0.5, 0.0);
    CHECK_CODE(ts_time_scaler_update(h, 0.75, 20.0, &tick), TS_WORKING);
    CHECK_NEAR(tick.rate, 1.0 - 0.5 * 0.25, 1e-12);
    CHECK_NEAR(tick.s, 0.5 + 0.25 * (1.0 + 0.875) / 2.0, 1e-12);
    ts_time_scaler_free(h);
}

static void test_reset(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    TsTimeScaler *h = new_scaler(&cfg);
    TsTick tick;
    CHECK_CODE(ts_time_scaler_update(h, 0.5, 20.0, &tick), TS_WORKING);
    CHECK_CODE(ts_time_scaler_update(h, 1.0, 20.0, &tick), TS_WORKING);
    CHECK(rate_of(h) < 1.0);
    CHECK_CODE(ts_time_scaler_reset(h), TS_OK);
    CHECK_NEAR(rate_of(h), 1.0, 0.0);
    CHECK_NEAR(offset_of(h), 0.0, 0.0);
    CHECK_NEAR(travel_time_of(h), 10.0, 0.0);
    CHECK_CODE(ts_time_scaler_update(h, 0.25, 20.0, &tick), TS_WORKING);
    CHECK_NEAR(tick.s, 0.25, 0.0);
    double s = -1.0;
    CHECK_CODE(ts_time_scaler_s(h, &s), TS_OK);
    CHECK_NEAR(s, 0.25, 0.0);
    ts_time_scaler_free(h);
}

/* Invalid configurations are rejected when built, with a message naming the field. */
static void expect_invalid(TsScalerConfig cfg, const char *field) {
    TsTimeScaler *h = (TsTimeScaler *)&cfg; /* must be reset to NULL */
    CHECK_CODE(ts_time_scaler_new(&cfg, &h), TS_ERR_INVALID_CONFIG);
    CHECK(h == NULL);
    if (strstr(ts_last_error_message(), field) == NULL) {
        fprintf(stderr, "  message \"%s\" does not name `%s`\n", ts_last_error_message(), field);
        ++g_failures;
    }
}

static void test_invalid_config(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    cfg.policy = ts_policy_semi_constant(E1, E2, SPEEDUP, 0.0);
    expect_invalid(cfg, "slowdown");
    cfg.policy = ts_policy_semi_constant(E1, E2, 0.9, SLOWDOWN);
    expect_invalid(cfg, "speedup");
    cfg.policy = ts_policy_semi_constant(10.0, 10.0, SPEEDUP, SLOWDOWN);
    expect_invalid(cfg, "e2");
    cfg.policy = ts_policy_hyperbolic(0.0, 0.5, 2.0);
    expect_invalid(cfg, "e_ok");
    cfg.policy.kind = 7;
    expect_invalid(cfg, "policy.kind");

    cfg = paper_config(10.0, 0.0);
    expect_invalid(cfg, "t_check");
    cfg = paper_config(-1.0, 0.5);
    expect_invalid(cfg, "duration");
    cfg = paper_config(10.0, 0.5);
    cfg.mode = 3;
    expect_invalid(cfg, "mode");
    cfg = paper_config(10.0, 0.5);
    cfg.min_rate = 0.0;
    expect_invalid(cfg, "min_rate");
    cfg = paper_config(10.0, 0.5);
    cfg.max_rate = 0.5;
    expect_invalid(cfg, "max_rate");
    cfg = paper_config(10.0, 0.5);
    cfg.rate_slew = NAN;
    expect_invalid(cfg, "rate_slew");
    cfg.rate_slew = -1.0;
    expect_invalid(cfg, "rate_slew");
}

static const double k_times[4] = {0.0, 1.0, 2.0, 3.0};
static const double k_points[8] = {0.0, 0.0, 1.0, -1.0, 0.5, 2.0, 2.0, 1.0}; /* 4 waypoints x 2 joints */

static TsTrackingScaler *new_spline(const TsScalerConfig *cfg, double error_scale) {
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, cfg, error_scale,
                                      &nearest, &h),
               TS_OK);
    CHECK(h != NULL);
    return h;
}

static void test_null_pointers(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTimeScaler *s = NULL;
    TsTick tick;
    double v = 0.0;
    bool flag = false;
    CHECK_CODE(ts_time_scaler_new(NULL, &s), TS_ERR_NULL);
    CHECK(s == NULL);
    CHECK_CODE(ts_time_scaler_new(&cfg, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_update(NULL, 0.0, 0.0, &tick), TS_ERR_NULL);
    CHECK(strstr(ts_last_error_message(), "ts_time_scaler_update") != NULL);
    s = new_scaler(&cfg);
    CHECK_CODE(ts_time_scaler_update(s, 0.0, 0.0, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_rate(NULL, &v), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_rate(s, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_offset(s, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_travel_time(s, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_finished(s, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_finished(NULL, &flag), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_s(NULL, &v), TS_ERR_NULL);
    CHECK_CODE(ts_time_scaler_reset(NULL), TS_ERR_NULL);
    ts_time_scaler_free(s);
    ts_time_scaler_free(NULL);

    TsTrackingScaler *h = (TsTrackingScaler *)&cfg; /* must be reset to NULL */
    CHECK_CODE(ts_tracking_new_spline(NULL, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &h),
               TS_ERR_NULL);
    CHECK(h == NULL);
    CHECK_CODE(ts_tracking_new_spline(k_times, NULL, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &h),
               TS_ERR_NULL);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, NULL, 1.0, &nearest, &h),
               TS_ERR_NULL);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, NULL, &h),
               TS_ERR_NULL);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, NULL),
               TS_ERR_NULL);
    CHECK_CODE(ts_tracking_new_quintic(NULL, k_points, 2, 1.0, &cfg, 1.0, &nearest, &h), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_new_sampled(k_times, k_points, NULL, k_points, 4, 2, &cfg, 1.0, &nearest, &h),
               TS_ERR_NULL);

    h = new_spline(&cfg, 1.0);
    double q[2] = {0.0, 0.0}, r[2], dr[2], ddr[2];
    size_t dof = 0;
    CHECK_CODE(ts_tracking_update(NULL, 0.0, q, 2, r, dr, ddr, 2, &tick), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, NULL, 2, r, dr, ddr, 2, &tick), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 2, NULL, dr, ddr, 2, &tick), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 2, r, NULL, ddr, 2, &tick), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 2, r, dr, NULL, 2, &tick), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 2, r, dr, ddr, 2, NULL), TS_ERR_NULL);
    CHECK(strstr(ts_last_error_message(), "`tick`") != NULL);
    CHECK_CODE(ts_tracking_dof(NULL, &dof), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_dof(h, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_duration(h, NULL), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_travel_time(NULL, &v), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_rate(NULL, &v), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_finished(NULL, &flag), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_error(NULL, &v), TS_ERR_NULL);
    CHECK_CODE(ts_tracking_reset(NULL), TS_ERR_NULL);
    ts_tracking_free(h);
    ts_tracking_free(NULL);
}

/* Wrong lengths, bad samples and bad tracking settings; a failed update writes nothing. */
static void test_sizes_and_path_errors(void) {
    TsScalerConfig cfg = paper_config(10.0, 0.5);
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = new_spline(&cfg, 1.0);
    double q[3] = {0.0, 0.0, 0.0}, r[3] = {-7.0, -7.0, -7.0}, dr[3], ddr[3];
    TsTick tick = {.s = -7.0};
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 3, r, dr, ddr, 2, &tick), TS_ERR_SIZE_MISMATCH);
    CHECK(strstr(ts_last_error_message(), "`q` has length 3, expected 2") != NULL);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 2, r, dr, ddr, 1, &tick), TS_ERR_SIZE_MISMATCH);
    CHECK_CODE(ts_tracking_update(h, 0.0, q, 1, r, dr, ddr, 1, &tick), TS_ERR_SIZE_MISMATCH);
    CHECK(r[0] == -7.0 && r[1] == -7.0 && tick.s == -7.0);
    size_t dof = 0;
    double duration = 0.0;
    CHECK_CODE(ts_tracking_dof(h, &dof), TS_OK);
    CHECK(dof == 2);
    CHECK_CODE(ts_tracking_duration(h, &duration), TS_OK);
    CHECK_NEAR(duration, 3.0, 0.0);
    ts_tracking_free(h);

    TsTrackingScaler *bad = NULL;
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 1, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_TOO_FEW_POINTS);
    const double repeated[3] = {0.0, 1.0, 1.0};
    CHECK_CODE(ts_tracking_new_spline(repeated, k_points, 3, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_NOT_INCREASING);
    const double with_nan[4] = {0.0, NAN, 1.0, 2.0};
    CHECK_CODE(ts_tracking_new_spline(k_times, with_nan, 2, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_NON_FINITE);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, 5, &cfg, 1.0, &nearest, &bad),
               TS_ERR_INVALID_CONFIG);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 0.0, &nearest, &bad),
               TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "scale") != NULL);
    cfg.policy = ts_policy_semi_constant(E1, E2, SPEEDUP, 0.0);
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_INVALID_CONFIG);
    cfg = paper_config(10.0, 0.5);
    nearest.enabled = true;
    nearest.samples = 1;
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_TOO_FEW_POINTS);
    nearest.samples = 100;
    nearest.back = -1.0;
    CHECK_CODE(ts_tracking_new_spline(k_times, k_points, 4, 2, TS_BOUNDARY_CLAMPED, &cfg, 1.0, &nearest, &bad),
               TS_ERR_INVALID_CONFIG);
    CHECK(bad == NULL);
    const double q0[2] = {0.0, NAN}, q1[2] = {1.0, 1.0};
    nearest = ts_nearest_config_default();
    CHECK_CODE(ts_tracking_new_quintic(q0, q1, 2, 1.0, &cfg, 1.0, &nearest, &bad), TS_ERR_NON_FINITE);
    CHECK_CODE(ts_tracking_new_quintic(q1, q1, 2, 0.0, &cfg, 1.0, &nearest, &bad), TS_ERR_INVALID_CONFIG);
    CHECK(bad == NULL);
}

/* With the map s = t, a clamped spline returns its waypoints at the waypoint times, starts and ends
 * at rest, then holds the end point with zero velocity. The measured q is the last reference
 * itself (q may alias q_ref). */
static void test_spline_hits_waypoints_and_holds_the_end(void) {
    TsScalerConfig cfg = identity_config(0.25);
    TsTrackingScaler *h = new_spline(&cfg, 1.0);
    double q_ref[2] = {0.0, 0.0}, dq_ref[2], ddq_ref[2];
    TsTick tick;
    for (int k = 0; k <= 24; ++k) { /* t = k/8, exact in binary */
        const double t = k * 0.125;
        const TsStatus expected = t < 3.0 ? TS_WORKING : TS_FINISHED;
        CHECK_CODE(ts_tracking_update(h, t, q_ref, 2, q_ref, dq_ref, ddq_ref, 2, &tick), expected);
        CHECK(isfinite(dq_ref[0]) && isfinite(ddq_ref[1]));
        CHECK_NEAR(tick.s, t, 1e-12);
        if (k % 8 == 0) {
            const int i = k / 8;
            CHECK_NEAR(q_ref[0], k_points[2 * i], 1e-12);
            CHECK_NEAR(q_ref[1], k_points[2 * i + 1], 1e-12);
        }
        if (k == 0) {
            CHECK_NEAR(dq_ref[0], 0.0, 1e-12); /* clamped: starts at rest */
            CHECK_NEAR(dq_ref[1], 0.0, 1e-12);
        }
    }
    for (int k = 1; k <= 3; ++k) { /* after the end: the last waypoint, zero velocity and acceleration */
        CHECK_CODE(ts_tracking_update(h, 3.0 + k, q_ref, 2, q_ref, dq_ref, ddq_ref, 2, &tick), TS_FINISHED);
        CHECK_NEAR(q_ref[0], 2.0, 1e-12);
        CHECK_NEAR(q_ref[1], 1.0, 1e-12);
        CHECK(dq_ref[0] == 0.0 && dq_ref[1] == 0.0 && ddq_ref[0] == 0.0 && ddq_ref[1] == 0.0);
        CHECK(tick.rate == 0.0);
    }
    bool finished = false;
    CHECK_CODE(ts_tracking_finished(h, &finished), TS_OK);
    CHECK(finished);
    ts_tracking_free(h);
}

/* Minimum-jerk quintic 0 -> (1, 2) over 2 s: q(tau) = d (10 tau^3 - 15 tau^4 + 6 tau^5). At tau = 1/2:
 * q = d/2, dq = 15/8 d/T, ddq = 0; at tau = 1/4: q = d (10/64 - 15/256 + 6/1024) = 0.103515625 d. */
static void test_quintic_by_hand(void) {
    const double q0[2] = {0.0, 0.0}, q1[2] = {1.0, 2.0};
    TsScalerConfig cfg = identity_config(0.5);
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    CHECK_CODE(ts_tracking_new_quintic(q0, q1, 2, 2.0, &cfg, 1.0, &nearest, &h), TS_OK);
    double q[2] = {0.0, 0.0}, r[2], dr[2], ddr[2];
    TsTick tick;
    CHECK_CODE(ts_tracking_update(h, 0.5, q, 2, r, dr, ddr, 2, &tick), TS_WORKING);
    CHECK_NEAR(r[0], 0.103515625, 1e-12);
    CHECK_NEAR(r[1], 0.20703125, 1e-12);
    CHECK_CODE(ts_tracking_update(h, 1.0, r, 2, r, dr, ddr, 2, &tick), TS_WORKING);
    CHECK_NEAR(r[0], 0.5, 1e-12);
    CHECK_NEAR(r[1], 1.0, 1e-12);
    CHECK_NEAR(dr[0], 15.0 / 8.0 * 1.0 / 2.0, 1e-12);
    CHECK_NEAR(dr[1], 15.0 / 8.0 * 2.0 / 2.0, 1e-12);
    CHECK_NEAR(ddr[0], 0.0, 1e-12);
    CHECK_NEAR(ddr[1], 0.0, 1e-12);
    CHECK_CODE(ts_tracking_update(h, 2.0, r, 2, r, dr, ddr, 2, &tick), TS_FINISHED);
    CHECK_NEAR(r[0], 1.0, 1e-12);
    CHECK_NEAR(r[1], 2.0, 1e-12);
    CHECK(dr[0] == 0.0 && dr[1] == 0.0);
    ts_tracking_free(h);
}

/* A sampled path of q = s^2 (1 joint): the quintics between samples reproduce it exactly. */
static void test_sampled_path(void) {
    const double s[3] = {0.0, 1.0, 2.0}, q[3] = {0.0, 1.0, 4.0}, dq[3] = {0.0, 2.0, 4.0}, ddq[3] = {2.0, 2.0, 2.0};
    TsScalerConfig cfg = identity_config(0.5);
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    CHECK_CODE(ts_tracking_new_sampled(s, q, dq, ddq, 3, 1, &cfg, 1.0, &nearest, &h), TS_OK);
    double m = 0.0, r, dr, ddr;
    TsTick tick;
    const double times[3] = {0.5, 1.0, 1.5};
    for (int i = 0; i < 3; ++i) {
        const double t = times[i];
        CHECK_CODE(ts_tracking_update(h, t, &m, 1, &r, &dr, &ddr, 1, &tick), TS_WORKING);
        m = r;
        CHECK_NEAR(r, t * t, 1e-12);
        CHECK_NEAR(dr, 2.0 * t, 1e-12);
        CHECK_NEAR(ddr, 2.0, 1e-9);
    }
    ts_tracking_free(h);
}

/* A robot that does not move: the error grows, the scaler slows down (travel time > T_orig), and the
 * motion still ends by T_orig / min_rate and then holds the end point. A NaN measurement slows down
 * too, with finite outputs. */
static void test_tracking_slows_down_and_finishes(void) {
    const double q0 = 0.0, q1 = 1.0;
    TsScalerConfig cfg = paper_config(1.0, 0.1);
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    CHECK_CODE(ts_tracking_new_quintic(&q0, &q1, 1, 1.0, &cfg, 1.0, &nearest, &h), TS_OK);
    const double stuck = 0.0;
    double r = 0.0, dr = 0.0, ddr = 0.0, T = 0.0, e = 0.0;
    TsTick tick;
    int k = 1, code = TS_WORKING;
    for (; code == TS_WORKING && k <= 100000; ++k) {
        code = ts_tracking_update(h, k * 1e-3, &stuck, 1, &r, &dr, &ddr, 1, &tick);
        CHECK(isfinite(r) && isfinite(dr) && isfinite(ddr));
        if (k == 500) {
            CHECK_CODE(ts_tracking_travel_time(h, &T), TS_OK);
            CHECK(T > 1.0);
            CHECK_CODE(ts_tracking_error(h, &e), TS_OK);
            CHECK(e >= E2);
        }
    }
    CHECK_CODE(code, TS_FINISHED);
    CHECK(k * 1e-3 <= 1.0 / 0.05 + 2e-3);
    CHECK_NEAR(r, 1.0, 1e-12);
    CHECK(dr == 0.0 && ddr == 0.0);
    CHECK_CODE(ts_tracking_update(h, 50.0, &stuck, 1, &r, &dr, &ddr, 1, &tick), TS_FINISHED);
    CHECK_NEAR(r, 1.0, 1e-12);
    CHECK(dr == 0.0 && ddr == 0.0);

    /* NaN measurement at the first check: the slowest factor, T = 1/0.77. */
    CHECK_CODE(ts_tracking_reset(h), TS_OK);
    const double nan_q = NAN;
    CHECK_CODE(ts_tracking_update(h, 0.1, &nan_q, 1, &r, &dr, &ddr, 1, &tick), TS_WORKING);
    CHECK(tick.checked);
    CHECK(isfinite(r) && isfinite(dr) && isfinite(ddr));
    CHECK_CODE(ts_tracking_travel_time(h, &T), TS_OK);
    CHECK_NEAR(T, 1.0 / SLOWDOWN, 1e-12);
    double rate = 1.0;
    CHECK_CODE(ts_tracking_rate(h, &rate), TS_OK);
    CHECK(rate < 1.0);
    ts_tracking_free(h);
}

/* Quintic 0 -> 1 over 2 s, checks every 0.5 s, the robot already at the midpoint q = 0.5 (s = 1) at
 * the first check. Plain: the error is measured at s_c = 0.5, q_ref = 0.103515625, so
 * e = 100 (0.5 - 0.103515625) = 39.6484375 % >= e2. Nearest point: s_c moves to 1, e ~ 0 < e1, so
 * T = 2/1.05 and a = (2 - 1)/(2/1.05 - 0.5). */
static void test_nearest_point(void) {
    const double q0 = 0.0, q1 = 1.0, at_mid = 0.5;
    TsScalerConfig cfg = paper_config(2.0, 0.5);
    for (int enabled = 0; enabled <= 1; ++enabled) {
        TsNearestConfig nearest = ts_nearest_config_default();
        nearest.enabled = enabled;
        TsTrackingScaler *h = NULL;
        CHECK_CODE(ts_tracking_new_quintic(&q0, &q1, 1, 2.0, &cfg, 1.0, &nearest, &h), TS_OK);
        double r, dr, ddr, e = 0.0, T = 0.0, a = 0.0;
        TsTick tick;
        CHECK_CODE(ts_tracking_update(h, 0.5, &at_mid, 1, &r, &dr, &ddr, 1, &tick), TS_WORKING);
        CHECK(tick.checked);
        CHECK_CODE(ts_tracking_error(h, &e), TS_OK);
        CHECK_CODE(ts_tracking_travel_time(h, &T), TS_OK);
        CHECK_CODE(ts_tracking_rate(h, &a), TS_OK);
        if (enabled) {
            CHECK_NEAR(tick.s, 1.0, 1e-6);
            CHECK_NEAR(r, 0.5, 1e-6);
            CHECK(e < 1e-4);
            CHECK_NEAR(T, 2.0 / SPEEDUP, 1e-12);
            CHECK_NEAR(a, 1.0 / (2.0 / SPEEDUP - 0.5), 1e-5);
        } else {
            CHECK_NEAR(tick.s, 0.5, 0.0);
            CHECK_NEAR(r, 0.103515625, 1e-12);
            CHECK_NEAR(e, 39.6484375, 1e-9);
            CHECK_NEAR(T, 2.0 / SLOWDOWN, 1e-12);
        }
        ts_tracking_free(h);
    }
}

static void test_status_codes(void) {
    CHECK(TS_OK == 0 && TS_WORKING == 0 && TS_FINISHED == 1 && TS_CLOCK_IGNORED == 2);
    CHECK(TS_ERR_NULL == -1 && TS_ERR_INVALID_CONFIG == -2 && TS_ERR_SIZE_MISMATCH == -3);
    CHECK(TS_ERR_NON_FINITE == -4 && TS_ERR_NOT_INCREASING == -5 && TS_ERR_TOO_FEW_POINTS == -6);
    CHECK(TS_ERR_PANIC == -7 && TS_ERR_INTERRUPTED == -8);
    CHECK(strcmp(ts_status_string(TS_WORKING), "working") == 0);
    CHECK(strcmp(ts_status_string(TS_CLOCK_IGNORED), "clock ignored") == 0);
    CHECK(strcmp(ts_status_string(TS_ERR_SIZE_MISMATCH), "size mismatch") == 0);
    CHECK(strcmp(ts_status_string(42), "unknown status") == 0);
    for (int a = -8; a <= 2; ++a) {
        CHECK(strcmp(ts_status_string(a), "unknown status") != 0);
        for (int b = a + 1; b <= 2; ++b) CHECK(strcmp(ts_status_string(a), ts_status_string(b)) != 0);
    }
}

int main(void) {
    const Test tests[] = {
        {"total mode: constant large error, eqs. 24 and 28-29", test_total_mode_constant_large_error},
        {"checks fire exactly at k*T_check", test_check_instants},
        {"policies and modes at the first check", test_policies_and_modes},
        {"a large error forever still finishes", test_large_error_still_finishes},
        {"clock going backwards is ignored", test_clock_backwards},
        {"non-finite error slows down", test_non_finite_error_slows_down},
        {"initial check only slows down", test_initial_check},
        {"rate slew ramps the rate", test_rate_slew},
        {"reset", test_reset},
        {"invalid configs name the field", test_invalid_config},
        {"null pointers", test_null_pointers},
        {"sizes and path errors", test_sizes_and_path_errors},
        {"spline hits its waypoints and holds the end", test_spline_hits_waypoints_and_holds_the_end},
        {"quintic by hand", test_quintic_by_hand},
        {"sampled path", test_sampled_path},
        {"tracking slows down and finishes", test_tracking_slows_down_and_finishes},
        {"nearest-point modification", test_nearest_point},
        {"status codes and strings", test_status_codes},
    };
    return RUN_TESTS(tests);
}
