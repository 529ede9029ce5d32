/* 01: a control loop. A 2-joint spline through three waypoints, a fake plant that lags its
 * reference, and the time scaler slowing the motion down when the tracking error grows. */
#include <stdio.h>

#include "trajscale.h"

int main(void) {
    const double times[3] = {0.0, 1.0, 2.0};                     /* [s] */
    const double points[6] = {0.0, 0.0, 0.5, 1.0, 1.0, 0.0};     /* 3 waypoints x 2 joints [rad] */
    TsScalerConfig cfg = ts_scaler_config_default(2.0, 0.05, ts_policy_semi_constant(0.5, 10.0, 1.05, 0.77));
    TsNearestConfig nearest = ts_nearest_config_default();       /* off */
    TsTrackingScaler *ts = NULL;
    if (ts_tracking_new_spline(times, points, 3, 2, TS_BOUNDARY_CLAMPED, &cfg, 0.1, &nearest, &ts) != TS_OK) {
        fprintf(stderr, "%s\n", ts_last_error_message());
        return 1;
    }

    double q[2] = {0.0, 0.0}, q_ref[2], dq_ref[2], ddq_ref[2], t = 0.0;
    TsTick tick;
    TsStatus status;
    while ((status = ts_tracking_update(ts, t, q, 2, q_ref, dq_ref, ddq_ref, 2, &tick)) == TS_WORKING) {
        for (int j = 0; j < 2; ++j) q[j] += 0.05 * (q_ref[j] - q[j]); /* fake plant: a lagging follower */
        t += 0.001;                                                  /* 1 kHz */
    }

    double travel_time = 0.0;
    ts_tracking_travel_time(ts, &travel_time);
    printf("%s after %.3f s (travel time %.3f s, nominal 2 s), q = (%.3f, %.3f)\n", ts_status_string(status), t,
           travel_time, q[0], q[1]);
    ts_tracking_free(ts);
    return status == TS_FINISHED ? 0 : 1;
}
