/* Check macros shared by the C tests: each failed check prints where and why, and counts in g_failures. */
#ifndef TS_TEST_CHECK_H
#define TS_TEST_CHECK_H

#include <math.h>
#include <stddef.h>
#include <stdio.h>

#include "trajscale.h"

static int g_failures; /* failed checks in the current test */

#define CHECK(cond)                                                                   \
    do {                                                                              \
        if (!(cond)) {                                                                \
            fprintf(stderr, "  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
            ++g_failures;                                                             \
        }                                                                             \
    } while (0)

#define CHECK_NEAR(actual, expected, tol)                                                      \
    do {                                                                                       \
        double a_ = (actual), e_ = (expected);                                                 \
        if (!(fabs(a_ - e_) <= (tol))) {                                                       \
            fprintf(stderr, "  %s:%d: %s = %.17g, expected %s = %.17g (tol %g)\n", __FILE__, \
                    __LINE__, #actual, a_, #expected, e_, (double)(tol));                      \
            ++g_failures;                                                                      \
        }                                                                                      \
    } while (0)

#define CHECK_CODE(call, code)                                                                  \
    do {                                                                                        \
        TsStatus got_ = (call);                                                                 \
        if (got_ != (code)) {                                                                   \
            fprintf(stderr, "  %s:%d: %s returned %d (%s), expected %s; last error: %s\n",     \
                    __FILE__, __LINE__, #call, (int)got_, ts_status_string(got_), #code,        \
                    ts_last_error_message());                                                   \
            ++g_failures;                                                                       \
        }                                                                                       \
    } while (0)

/* One named test of a test program. */
typedef struct {
    const char *name;
    void (*run)(void);
} Test;

/* Runs `count` tests, printing "ok" or "FAIL" per test and "N passed, M failed": the exit code. */
static inline int run_tests(const Test *tests, size_t count) {
    int passed = 0, failed = 0;
    for (size_t i = 0; i < count; ++i) {
        g_failures = 0;
        tests[i].run();
        if (g_failures == 0) {
            ++passed;
            printf("ok   %s\n", tests[i].name);
        } else {
            ++failed;
            printf("FAIL %s (%d failed checks)\n", tests[i].name, g_failures);
        }
    }
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}

#define RUN_TESTS(tests) run_tests((tests), sizeof(tests) / sizeof((tests)[0]))

/* The rate limits of the governed tests: rate_accel [1/s] and rate_jerk [1/s^2]. */
#define TEST_RATE_ACCEL 2.0
#define TEST_RATE_JERK 20.0

/* The default config around `duration` [s], a 0.05 s check period and `policy`, governed by the
 * test's rate limits. */
static inline TsScalerConfig governed_config_with(double duration, TsPolicy policy) {
    TsScalerConfig cfg = ts_scaler_config_default(duration, 0.05, policy);
    cfg.rate_accel = TEST_RATE_ACCEL;
    cfg.rate_jerk = TEST_RATE_JERK;
    return cfg;
}

#endif
