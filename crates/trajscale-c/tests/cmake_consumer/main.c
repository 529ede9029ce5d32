/* The installed C header and static library from a C program: the status names and the quintic's
 * midpoint (see main.cpp). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "trajscale.h"

int main(void) {
    const double q0 = 0.0, q1 = 2.0, q = 0.0;
    TsScalerConfig cfg = ts_scaler_config_default(1.0, 0.5, ts_policy_semi_constant(0.0, 1e6, 1.05, 0.77));
    TsNearestConfig nearest = ts_nearest_config_default();
    TsTrackingScaler *h = NULL;
    double r = 0.0, dr = 0.0, ddr = 0.0;
    TsTick tick;
    if (ts_tracking_new_quintic(&q0, &q1, 1, 4.0, &cfg, 1.0, &nearest, &h) != TS_OK ||
        ts_tracking_update(h, 2.0, &q, 1, &r, &dr, &ddr, 1, &tick) != TS_WORKING || fabs(r - 1.0) > 1e-12 ||
        fabs(dr - 0.9375) > 1e-12 || strcmp(ts_status_string(TS_FINISHED), "finished") != 0) {
        fprintf(stderr, "consumer_c: %s\n", ts_last_error_message());
        ts_tracking_free(h);
        return 1;
    }
    ts_tracking_free(h);
    printf("consumer_c ok\n");
    return 0;
}
