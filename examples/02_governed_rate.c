/* 02: the governed rate. 01's motion, with a rate acceleration and jerk bound, so that the
 * reference stays smooth when the rate changes; an operator override of 0.8, joint-velocity caps
 * that are never exceeded, and a pause from 1.0 s to 1.5 s that comes to rest on the path and
 * resumes (docs/smooth-scaling.md). Mirrored in 02_governed_rate.{py,rs}. */
#include <math.h>
#include <stdio.h>

#include "trajscale.h"

#define CAP 0.8 /* joint velocity limit [rad/s] */

static int fail(TsTrackingScaler *ts) {
    fprintf(stderr, "%s\n", ts_last_error_message());
    ts_tracking_free(ts);
    return 1;
}

int main(void) {
    const double times[3] = {0.0, 1.0, 2.0};                 /* [s] */
    const double points[6] = {0.0, 0.0, 0.5, 1.0, 1.0, 0.0}; /* 3 waypoints x 2 joints [rad] */
    TsScalerConfig cfg = ts_scaler_config_default(2.0, 0.05, ts_policy_semi_constant(0.5, 10.0, 1.05, 0.77));
    cfg.rate_accel = 2.0; /* |s''| <= 2 1/s */
    cfg.rate_jerk = 20.0; /* |s'''| <= 20 1/s^2 */
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *ts = NULL;
    if (ts_tracking_new_spline(times, points, 3, 2, TS_BOUNDARY_CLAMPED, &cfg, 0.1, &nearest, &ts) != TS_OK) return fail(ts);
    const double v_max[2] = {CAP, CAP};
    TsCapsConfig caps = ts_caps_config_default();
    caps.joint_velocity = v_max;
    caps.joint_velocity_len = 2;
    if (ts_tracking_set_caps(ts, &caps) != TS_OK) return fail(ts);       /* before the motion: it allocates */
    if (ts_tracking_set_override(ts, 0.8) != TS_OK) return fail(ts);     /* the operator's speed slider */

    double q[2] = {0.0, 0.0}, q_ref[2], dq_ref[2], ddq_ref[2], dq_last[2] = {0.0, 0.0}, t = 0.0, rate = 1.0;
    double fastest = 0.0, largest_step = 0.0, still = 0.0; /* [rad/s], [rad/s per tick], [s] */
    TsTick tick;
    TsStatus status = TS_WORKING;
    for (int k = 0; k < 20000; ++k) {
        t = k * 1e-3; /* 1 kHz */
        if (k == 1000 && ts_tracking_pause(ts) != TS_OK) return fail(ts); /* comes to rest on the path */
        if (k == 1500 && ts_tracking_resume(ts) != TS_OK) return fail(ts);
        status = ts_tracking_update(ts, t, q, 2, q_ref, dq_ref, ddq_ref, 2, &tick);
        if (status < 0) return fail(ts);
        for (int j = 0; j < 2; ++j) {
            fastest = fmax(fastest, fabs(dq_ref[j]));
            largest_step = fmax(largest_step, fabs(dq_ref[j] - dq_last[j]));
            dq_last[j] = dq_ref[j];
        }
        ts_tracking_rate(ts, &rate);
        still += rate == 0.0 ? 1e-3 : 0.0;
        if (status == TS_FINISHED) break;
        for (int j = 0; j < 2; ++j) q[j] += 0.05 * (q_ref[j] - q[j]); /* fake plant: a lagging follower */
    }

    double travel_time = 0.0;
    ts_tracking_travel_time(ts, &travel_time);
    printf("%s after %.3f s (travel time %.3f s), largest |dq_ref| %.3f rad/s (cap %.1f), largest dq_ref step %.4f "
           "rad/s, at rest %.3f s\n",
           ts_status_string(status), t, travel_time, fastest, CAP, largest_step, still);
    ts_tracking_free(ts);
    return status == TS_FINISHED && fastest <= CAP + 1e-9 ? 0 : 1;
}
