// Checks the consumer's build against the minimum-jerk quintic 0 -> 2 over 4 s at its midpoint
// (tau = 1/2): q = 1, dq = 15/8 · 2 / 4 = 0.9375 rad/s.
#include <cmath>
#include <cstdio>

#include "plugin.hpp"

int main() {
    double q = 0.0, dq = 0.0;
    if (quintic_midpoint(&q, &dq) != 0 || std::fabs(q - 1.0) > 1e-12 || std::fabs(dq - 0.9375) > 1e-12) {
        std::fprintf(stderr, "consumer: q = %.17g, dq = %.17g\n", q, dq);
        return 1;
    }
    std::printf("consumer ok: q = %g, dq = %g\n", q, dq);
    return 0;
}
