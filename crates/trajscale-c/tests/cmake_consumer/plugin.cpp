// The code a controller plugin would hold: the midpoint reference of a quintic through trajscale.hpp.
#include "plugin.hpp"

#include "trajscale.hpp"

int quintic_midpoint(double *q_ref, double *dq_ref) {
    namespace ts = trajscale;
    const double q0[1] = {0.0}, q1[1] = {2.0};
    const ts::ScalerConfig cfg = ts::scaler_config(1.0, 0.5, ts::semi_constant(0.0, 1e6, 1.05, 0.77));
    ts::TrackingScaler tracking;
    if (ts::TrackingScaler::quintic(tracking, q0, q1, 4.0, cfg, 1.0) != ts::Status::Ok) return -1;
    double ddq_ref[1];
    const double q[1] = {0.0};
    const ts::Status status = tracking.update(2.0, q, ts::Span<double>(q_ref, 1), ts::Span<double>(dq_ref, 1), ddq_ref);
    return status == ts::Status::Working ? 0 : -1;
}
