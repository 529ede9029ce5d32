// 01: a control loop (C++ wrapper). A 2-joint spline through three waypoints, a fake plant that lags
// its reference, and the time scaler slowing the motion down when the tracking error grows.
#include <array>
#include <cstdio>

#include "trajscale.hpp"

namespace ts = trajscale;

int main() {
    const std::array<double, 3> times{0.0, 1.0, 2.0};                   // [s]
    const std::array<double, 6> points{0.0, 0.0, 0.5, 1.0, 1.0, 0.0};   // 3 waypoints x 2 joints [rad]
    const ts::ScalerConfig cfg = ts::scaler_config(2.0, 0.05, ts::semi_constant(0.5, 10.0, 1.05, 0.77));
    ts::TrackingScaler tracking;
    if (ts::TrackingScaler::spline(tracking, times, points, 2, cfg, 0.1) != ts::Status::Ok) {
        std::fprintf(stderr, "%s\n", ts::last_error_message());
        return 1;
    }

    std::array<double, 2> q{0.0, 0.0}, q_ref{}, dq_ref{}, ddq_ref{};
    double t = 0.0;
    ts::Status status;
    while ((status = tracking.update(t, q, q_ref, dq_ref, ddq_ref)) == ts::Status::Working) {
        for (int j = 0; j < 2; ++j) q[j] += 0.05 * (q_ref[j] - q[j]);  // fake plant: a lagging follower
        t += 0.001;                                                       // 1 kHz
    }

    std::printf("%s after %.3f s (travel time %.3f s, nominal 2 s), q = (%.3f, %.3f)\n", ts::to_string(status), t,
                tracking.travel_time(), q[0], q[1]);
    return status == ts::Status::Finished ? 0 : 1;
}
