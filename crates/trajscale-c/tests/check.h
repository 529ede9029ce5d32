/* Check macros shared by the C tests: each failed check prints where and why, and counts in g_failures. */
#ifndef TS_TEST_CHECK_H
#define TS_TEST_CHECK_H

#include <math.h>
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

#endif
