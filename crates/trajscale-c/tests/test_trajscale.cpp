// Tests of the C++ wrapper trajscale.hpp against hand-worked numbers (docs/algorithm.md, the paper's
// eqs. 19-29), its ownership rules and its own size checks. Built (C++17 and C++20) and run by
// tests/Makefile; prints "N passed, M failed" and exits non-zero on a failure.

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "trajscale.hpp"

namespace ts = trajscale;

// Counts this program's C++ heap allocations, to show that the wrapper's update allocates nothing
// (the Rust side has its own counting-allocator test). Not inlined, so that the compiler does not
// pair an inlined free() with an operator new it cannot see through.
static std::atomic<long> g_allocations{0};

__attribute__((noinline)) void *operator new(std::size_t size) {
    ++g_allocations;
    if (void *p = std::malloc(size == 0 ? 1 : size)) return p;
    throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void *p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void *p, std::size_t) noexcept { std::free(p); }

static int g_failures;  // failed checks in the current test

#define CHECK(cond)                                                                    \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            std::fprintf(stderr, "  %s:%d: CHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
            ++g_failures;                                                              \
        }                                                                              \
    } while (0)

#define CHECK_NEAR(actual, expected, tol)                                                          \
    do {                                                                                           \
        const double a_ = (actual), e_ = (expected);                                               \
        if (!(std::fabs(a_ - e_) <= (tol))) {                                                      \
            std::fprintf(stderr, "  %s:%d: %s = %.17g, expected %s = %.17g (tol %g)\n", __FILE__, \
                         __LINE__, #actual, a_, #expected, e_, static_cast<double>(tol));          \
            ++g_failures;                                                                          \
        }                                                                                          \
    } while (0)

#define CHECK_STATUS(call, expected)                                                                     \
    do {                                                                                                 \
        const ts::Status got_ = (call);                                                                  \
        if (got_ != (expected)) {                                                                        \
            std::fprintf(stderr, "  %s:%d: %s returned %s, expected %s; last error: %s\n", __FILE__,     \
                         __LINE__, #call, ts::to_string(got_), #expected, ts::last_error_message());    \
            ++g_failures;                                                                                \
        }                                                                                                \
    } while (0)

static bool message_has(const char *text) { return std::strstr(ts::last_error_message(), text) != nullptr; }

// The paper's semi-constant constants (Section V-B): e1 = 0.5 %, e2 = 10 %, c1 = 1.05, c2 = 0.77.
constexpr double kSpeedup = 1.05, kSlowdown = 0.77;

static ts::ScalerConfig paper_config(double duration, double t_check) {
    return ts::scaler_config(duration, t_check, ts::semi_constant(0.5, 10.0, kSpeedup, kSlowdown));
}

// A policy that never changes the rate for errors below 1e6 %: the time map stays s = t.
static ts::ScalerConfig identity_config(double t_check) {
    return ts::scaler_config(1.0, t_check, ts::semi_constant(0.0, 1e6, kSpeedup, kSlowdown));
}

// The handle types: move-only, and nothing on the tick path may throw.
static_assert(!std::is_copy_constructible_v<ts::TimeScaler> && !std::is_copy_assignable_v<ts::TrackingScaler>);
static_assert(std::is_nothrow_move_constructible_v<ts::TrackingScaler> &&
              std::is_nothrow_move_assignable_v<ts::TimeScaler>);
static_assert(noexcept(std::declval<ts::TimeScaler &>().update(0.0, 0.0)));
static_assert(noexcept(std::declval<ts::TrackingScaler &>().update(0.0, ts::Span<const double>(),
                                                                   ts::Span<double>(), ts::Span<double>(),
                                                                   ts::Span<double>())));
static_assert(ts::succeeded(ts::Status::ClockIgnored) && !ts::succeeded(ts::Status::Null));

static void test_status_enum_is_the_c_codes() {
    const std::pair<ts::Status, TsStatus> pairs[] = {
        {ts::Status::Ok, TS_OK},
        {ts::Status::Working, TS_WORKING},
        {ts::Status::Finished, TS_FINISHED},
        {ts::Status::ClockIgnored, TS_CLOCK_IGNORED},
        {ts::Status::Null, TS_ERR_NULL},
        {ts::Status::InvalidConfig, TS_ERR_INVALID_CONFIG},
        {ts::Status::SizeMismatch, TS_ERR_SIZE_MISMATCH},
        {ts::Status::NonFinite, TS_ERR_NON_FINITE},
        {ts::Status::NotIncreasing, TS_ERR_NOT_INCREASING},
        {ts::Status::TooFewPoints, TS_ERR_TOO_FEW_POINTS},
        {ts::Status::Panic, TS_ERR_PANIC},
    };
    for (const auto &[status, code] : pairs) {
        CHECK(static_cast<TsStatus>(status) == code);
        CHECK(ts::succeeded(status) == (code >= 0));
        CHECK(std::strcmp(ts::to_string(status), ts_status_string(code)) == 0);
    }
    CHECK(std::strcmp(ts::to_string(ts::Status::SizeMismatch), "size mismatch") == 0);
    CHECK(static_cast<TsBoundary>(ts::Boundary::Natural) == TS_BOUNDARY_NATURAL);
}

// Eq. 24 with a constant error >= e2: T = T_orig / c2 after the first check at t_c = 0.5, and the map
// of eqs. 28-29 through (t_c, s_c): by hand T = 12.987012987..., a = 9.5 / 12.487..., b = 1.4935... / 12.487...
static void test_time_scaler_first_check_by_hand() {
    ts::TimeScaler scaler;
    CHECK_STATUS(ts::TimeScaler::create(scaler, paper_config(10.0, 0.5)), ts::Status::Ok);
    CHECK(static_cast<bool>(scaler));
    CHECK_STATUS(scaler.update(0.25, 20.0), ts::Status::Working);
    CHECK(!scaler.tick().checked);
    CHECK_NEAR(scaler.tick().s, 0.25, 0.0);
    CHECK_STATUS(scaler.update(0.5, 20.0), ts::Status::Working);
    CHECK(scaler.tick().checked);
    CHECK_NEAR(scaler.travel_time(), 12.987012987012987, 1e-12);
    CHECK_NEAR(scaler.rate(), 0.7607904316172647, 1e-12);
    CHECK_NEAR(scaler.offset(), 0.11960478419136765, 1e-12);
    CHECK_NEAR(scaler.s(), 0.5, 1e-12);
    CHECK_STATUS(scaler.update(0.75, 20.0), ts::Status::Working);
    CHECK_NEAR(scaler.tick().s, 0.7607904316172647 * 0.75 + 0.11960478419136765, 1e-12);  // eq. 23
    CHECK_STATUS(scaler.update(0.6, 20.0), ts::Status::ClockIgnored);
    CHECK_STATUS(scaler.reset(), ts::Status::Ok);
    CHECK_NEAR(scaler.rate(), 1.0, 0.0);
    CHECK(!scaler.finished());
}

// A large error forever still finishes by T_orig / min_rate; then the rate is 0.
static void test_time_scaler_finishes() {
    ts::TimeScaler scaler;
    CHECK_STATUS(ts::TimeScaler::create(scaler, paper_config(1.0, 0.1)), ts::Status::Ok);
    ts::Status status = ts::Status::Working;
    int k = 1;
    for (; status == ts::Status::Working && k <= 100000; ++k) status = scaler.update(k * 1e-3, 50.0);
    CHECK_STATUS(status, ts::Status::Finished);
    CHECK(k * 1e-3 <= 1.0 / 0.05 + 2e-3);
    CHECK(scaler.finished());
    CHECK_NEAR(scaler.rate(), 0.0, 0.0);
    CHECK_NEAR(scaler.tick().s, 1.0, 0.0);
}

static void test_invalid_config_names_the_field() {
    ts::ScalerConfig cfg = paper_config(10.0, 0.5);
    cfg.policy = ts::semi_constant(0.5, 10.0, kSpeedup, 0.0);
    ts::TimeScaler scaler;
    CHECK_STATUS(ts::TimeScaler::create(scaler, cfg), ts::Status::InvalidConfig);
    CHECK(!scaler);
    CHECK(message_has("ts_time_scaler_new") && message_has("slowdown"));
    // The message stays until the next failure, also across successful calls.
    CHECK_STATUS(ts::TimeScaler::create(scaler, paper_config(10.0, 0.5)), ts::Status::Ok);
    CHECK(message_has("slowdown"));
    cfg = paper_config(10.0, 0.5);
    cfg.mode = 7;
    CHECK_STATUS(ts::TimeScaler::create(scaler, cfg), ts::Status::InvalidConfig);
    CHECK(!scaler && message_has("mode"));
}

// Empty and moved-from handles answer Null (and NaN, false, 0) instead of crashing; moving transfers
// the one scaler (a double free would show under AddressSanitizer).
static void test_empty_and_moved_handles() {
    ts::TimeScaler empty;
    CHECK_STATUS(empty.update(0.1, 0.0), ts::Status::Null);
    CHECK(message_has("`h` is a null pointer"));
    CHECK(std::isnan(empty.rate()) && std::isnan(empty.travel_time()) && !empty.finished());

    ts::TimeScaler a;
    CHECK_STATUS(ts::TimeScaler::create(a, paper_config(10.0, 0.5)), ts::Status::Ok);
    CHECK_STATUS(a.update(0.5, 20.0), ts::Status::Working);
    ts::TimeScaler b = std::move(a);
    CHECK(!a && b);                             // NOLINT: use after move is the point
    CHECK_STATUS(a.update(1.0, 0.0), ts::Status::Null);  // NOLINT
    CHECK_NEAR(b.travel_time(), 10.0 / kSlowdown, 1e-12);
    CHECK(b.tick().checked);  // the last tick moves along
    ts::TimeScaler c;
    CHECK_STATUS(ts::TimeScaler::create(c, paper_config(2.0, 0.5)), ts::Status::Ok);
    c = std::move(b);  // c's first scaler is freed here
    CHECK_NEAR(c.travel_time(), 10.0 / kSlowdown, 1e-12);

    ts::TrackingScaler tracking;
    double q[1] = {0.0}, r[1], dr[1], ddr[1];
    CHECK_STATUS(tracking.update(0.0, q, r, dr, ddr), ts::Status::Null);
    CHECK(tracking.dof() == 0 && std::isnan(tracking.duration()) && !tracking.finished());
    const std::array<double, 1> q0{0.0}, q1{1.0};
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 1.0, identity_config(0.5), 1.0), ts::Status::Ok);
    ts::TrackingScaler moved(std::move(tracking));
    CHECK(!tracking && moved.dof() == 1);  // NOLINT
}

// Minimum-jerk quintic 0 -> (1, 2) over 2 s: q(tau) = d (10 tau^3 - 15 tau^4 + 6 tau^5). At tau = 1/4:
// q = 0.103515625 d; at tau = 1/2: q = d/2, dq = 15/8 d/T, ddq = 0. From std::array and std::vector.
static void test_quintic_by_hand() {
    const std::array<double, 2> q0{0.0, 0.0};
    const std::vector<double> q1{1.0, 2.0};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 2.0, identity_config(0.5), 1.0), ts::Status::Ok);
    CHECK(tracking.dof() == 2);
    CHECK_NEAR(tracking.duration(), 2.0, 0.0);
    std::array<double, 2> q{0.0, 0.0}, r{}, dr{}, ddr{};
    CHECK_STATUS(tracking.update(0.5, q, r, dr, ddr), ts::Status::Working);
    CHECK_NEAR(r[0], 0.103515625, 1e-12);
    CHECK_NEAR(r[1], 0.20703125, 1e-12);
    CHECK_STATUS(tracking.update(1.0, r, r, dr, ddr), ts::Status::Working);  // q aliases q_ref
    CHECK_NEAR(r[0], 0.5, 1e-12);
    CHECK_NEAR(r[1], 1.0, 1e-12);
    CHECK_NEAR(dr[0], 15.0 / 8.0 * 1.0 / 2.0, 1e-12);
    CHECK_NEAR(dr[1], 15.0 / 8.0 * 2.0 / 2.0, 1e-12);
    CHECK_NEAR(ddr[0], 0.0, 1e-12);
    CHECK_NEAR(tracking.tick().s, 1.0, 1e-12);
    CHECK_STATUS(tracking.update(2.0, r, r, dr, ddr), ts::Status::Finished);
    CHECK(tracking.finished() && dr[0] == 0.0 && dr[1] == 0.0);
    CHECK_NEAR(r[1], 2.0, 1e-12);
}

// A clamped spline returns its waypoints at the waypoint times under the map s = t (C arrays).
static void test_spline_hits_waypoints() {
    const double times[3] = {0.0, 1.0, 3.0};
    const double points[6] = {0.0, 0.0, 1.0, -1.0, 2.0, 1.0};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::spline(tracking, times, points, 2, identity_config(0.25), 1.0),
                 ts::Status::Ok);
    double r[2] = {0.0, 0.0}, dr[2], ddr[2];
    for (int i = 0; i < 3; ++i) {
        const ts::Status expected = i < 2 ? ts::Status::Working : ts::Status::Finished;
        CHECK_STATUS(tracking.update(times[i], r, r, dr, ddr), expected);
        CHECK_NEAR(r[0], points[2 * i], 1e-12);
        CHECK_NEAR(r[1], points[2 * i + 1], 1e-12);
    }
    ts::TrackingScaler natural;
    CHECK_STATUS(ts::TrackingScaler::spline(natural, times, points, 2, identity_config(0.25), 1.0,
                                            ts::Boundary::Natural),
                 ts::Status::Ok);
    CHECK_STATUS(natural.update(0.0, r, r, dr, ddr), ts::Status::Working);
    CHECK_NEAR(ddr[0], 0.0, 1e-12);  // natural: zero acceleration at the ends
    CHECK(std::fabs(dr[0]) > 0.1);   // ... and not at rest
}

// A sampled path of q = s^2 (1 joint): the quintics between samples reproduce it exactly.
static void test_sampled_path() {
    const std::vector<double> s{0.0, 1.0, 2.0}, q{0.0, 1.0, 4.0}, dq{0.0, 2.0, 4.0}, ddq{2.0, 2.0, 2.0};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::sampled(tracking, s, q, dq, ddq, 1, identity_config(0.5), 1.0),
                 ts::Status::Ok);
    double m = 0.0, r, dr, ddr;
    for (const double t : {0.5, 1.0, 1.5}) {
        CHECK_STATUS(tracking.update(t, ts::Span<const double>(&m, 1), ts::Span<double>(&r, 1),
                                     ts::Span<double>(&dr, 1), ts::Span<double>(&ddr, 1)),
                     ts::Status::Working);
        m = r;
        CHECK_NEAR(r, t * t, 1e-12);
        CHECK_NEAR(dr, 2.0 * t, 1e-12);
        CHECK_NEAR(ddr, 2.0, 1e-9);
    }
}

// A robot that does not move: the error grows, the scaler slows down (travel time > T_orig).
static void test_tracking_slows_down() {
    const double q0[1] = {0.0}, q1[1] = {1.0};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 1.0, paper_config(1.0, 0.1), 1.0), ts::Status::Ok);
    const double stuck[1] = {0.0};
    double r[1], dr[1], ddr[1];
    for (int k = 1; k <= 500; ++k) CHECK_STATUS(tracking.update(k * 1e-3, stuck, r, dr, ddr), ts::Status::Working);
    CHECK(tracking.travel_time() > 1.0);
    CHECK(tracking.error() >= 10.0);
    CHECK(tracking.rate() < 1.0);
    CHECK_STATUS(tracking.reset(), ts::Status::Ok);
    CHECK_NEAR(tracking.travel_time(), 1.0, 0.0);
}

// The wrapper checks the lengths the C ABI cannot see (the row-major arrays and the three outputs);
// a failed call writes nothing and leaves the output empty.
static void test_size_checks() {
    ts::TrackingScaler tracking;
    const std::vector<double> q0{0.0, 0.0}, short_q1{1.0};
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, short_q1, 1.0, identity_config(0.5), 1.0),
                 ts::Status::SizeMismatch);
    CHECK(!tracking);
    CHECK(message_has("trajscale::TrackingScaler::quintic: `q1` has length 1, expected 2"));

    const std::vector<double> times{0.0, 1.0, 2.0}, five_points{0.0, 0.0, 1.0, 1.0, 2.0};
    CHECK_STATUS(ts::TrackingScaler::spline(tracking, times, five_points, 2, identity_config(0.5), 1.0),
                 ts::Status::SizeMismatch);
    CHECK(message_has("`points` has length 5, expected 6"));

    const std::vector<double> s{0.0, 1.0}, q{0.0, 1.0}, dq{0.0}, ddq{0.0, 0.0};
    CHECK_STATUS(ts::TrackingScaler::sampled(tracking, s, q, dq, ddq, 1, identity_config(0.5), 1.0),
                 ts::Status::SizeMismatch);
    CHECK(message_has("`dq` has length 1, expected 2"));

    // Errors the C ABI finds come through with its message.
    const std::vector<double> repeated{0.0, 1.0, 1.0}, six_points{0.0, 0.0, 1.0, 1.0, 2.0, 2.0};
    CHECK_STATUS(ts::TrackingScaler::spline(tracking, repeated, six_points, 2, identity_config(0.5), 1.0),
                 ts::Status::NotIncreasing);
    CHECK(message_has("ts_tracking_new_spline"));
    const std::vector<double> with_nan{0.0, NAN};
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, with_nan, 1.0, identity_config(0.5), 1.0),
                 ts::Status::NonFinite);
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q0, 1.0, identity_config(0.5), 0.0),
                 ts::Status::InvalidConfig);
    CHECK(!tracking);

    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q0, 1.0, identity_config(0.5), 1.0), ts::Status::Ok);
    std::array<double, 2> m{0.0, 0.0}, r{-7.0, -7.0}, dr{-7.0, -7.0};
    std::array<double, 3> ddr_long{-7.0, -7.0, -7.0};
    CHECK_STATUS(tracking.update(0.1, m, r, dr, ddr_long), ts::Status::SizeMismatch);
    CHECK(message_has("`ddq_ref` has length 3, expected 2"));
    std::array<double, 1> dr_short{-7.0};
    CHECK_STATUS(tracking.update(0.1, m, r, dr_short, ddr_long), ts::Status::SizeMismatch);
    CHECK(message_has("`dq_ref` has length 1, expected 2"));
    std::array<double, 3> m_long{0.0, 0.0, 0.0};
    std::array<double, 2> ddr{-7.0, -7.0};
    CHECK_STATUS(tracking.update(0.1, m_long, r, dr, ddr), ts::Status::SizeMismatch);
    CHECK(message_has("ts_tracking_update: `q` has length 3, expected 2"));
    CHECK(r[0] == -7.0 && dr[1] == -7.0 && dr_short[0] == -7.0 && ddr_long[2] == -7.0 && ddr[0] == -7.0);
}

// The nearest-point modification through the default argument: the robot already at the midpoint at
// the first check moves the reference there (e ~ 0), so the motion speeds up: T = 2 / 1.05.
static void test_nearest_point() {
    const double q0[1] = {0.0}, q1[1] = {1.0}, at_mid[1] = {0.5};
    ts::NearestConfig nearest = ts::nearest_off();
    nearest.enabled = true;
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 2.0, paper_config(2.0, 0.5), 1.0, nearest),
                 ts::Status::Ok);
    double r[1], dr[1], ddr[1];
    CHECK_STATUS(tracking.update(0.5, at_mid, r, dr, ddr), ts::Status::Working);
    CHECK_NEAR(tracking.tick().s, 1.0, 1e-6);
    CHECK_NEAR(tracking.travel_time(), 2.0 / kSpeedup, 1e-12);
}

// 10^4 updates through the wrapper make no C++ allocation.
static void test_update_allocates_nothing() {
    const std::vector<double> q0{0.0, 0.0, 0.0}, q1{1.0, -1.0, 0.5};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 5.0, paper_config(5.0, 0.05), 0.1), ts::Status::Ok);
    std::array<double, 3> q{}, r{}, dr{}, ddr{};
    const long before = g_allocations.load();
    for (int k = 0; k < 10000; ++k) {
        for (int j = 0; j < 3; ++j) q[j] = 0.95 * r[j];
        if (!ts::succeeded(tracking.update(k * 1e-3, q, r, dr, ddr))) ++g_failures;
    }
    tracking.update(-1.0, q, r, dr, ddr);  // clock ignored
    CHECK(g_allocations.load() == before);
}

// The message is per thread: a failure on another thread leaves this thread's message alone.
static void test_message_is_per_thread() {
    ts::TimeScaler scaler;
    ts::ScalerConfig cfg = paper_config(10.0, 0.0);
    CHECK_STATUS(ts::TimeScaler::create(scaler, cfg), ts::Status::InvalidConfig);
    CHECK(message_has("t_check"));
    std::string other;
    std::thread([&other] {
        ts::TimeScaler s;
        ts::ScalerConfig bad = paper_config(-1.0, 0.5);
        ts::TimeScaler::create(s, bad);
        other = ts::last_error_message();
    }).join();
    CHECK(other.find("duration") != std::string::npos);
    CHECK(message_has("t_check") && !message_has("duration"));
}


// The governed rate (rate_accel A = 2 /s, rate_jerk J = 20 /s², as in test_governor.c) through the
// wrapper, against the textbook jerk-limited profile: a change dv >= A²/J takes dv/A + A/J and, from
// rest or to rest, covers the mean rate times that time of the path.
constexpr double kA = 2.0, kJ = 20.0;

static ts::ScalerConfig governed_config(double duration) {
    ts::ScalerConfig cfg = identity_config(0.05);
    cfg.duration = duration;
    cfg.rate_accel = kA;
    cfg.rate_jerk = kJ;
    return cfg;
}

// Runs at 1 kHz from `t` to `until` with zero error.
static void run_until(ts::TimeScaler &scaler, double &t, double until) {
    while (t < until - 1e-12) {
        t = std::min(t + 1e-3, until);
        if (!ts::succeeded(scaler.update(t, 0.0))) ++g_failures;
    }
}

static void test_governed_factor_override_and_progress() {
    ts::TimeScaler scaler;
    CHECK_STATUS(ts::TimeScaler::create(scaler, governed_config(10.0)), ts::Status::Ok);
    double t = 0.0;
    run_until(scaler, t, 0.05);  // phase 1 (jerk +J): rate = J t²/2
    CHECK_NEAR(scaler.speed_factor(), kJ * 0.05 * 0.05 / 2.0, 1e-12);
    CHECK_NEAR(scaler.speed_factor(ts::SpeedFactorUnit::Percent), 100.0 * kJ * 0.05 * 0.05 / 2.0, 1e-10);
    run_until(scaler, t, 0.6);  // 1/A + A/J = 0.6 s to rate 1, over 0.3 s of the path
    CHECK_NEAR(scaler.speed_factor(), 1.0, 1e-12);
    CHECK_NEAR(scaler.s(), 0.3, 1e-12);
    ts::Progress progress = scaler.progress();
    CHECK_NEAR(progress.s, 0.3, 1e-12);
    CHECK_NEAR(progress.fraction, 0.03, 1e-12);
    CHECK_NEAR(progress.remaining, 9.7, 1e-9);
    CHECK(!progress.paused && !progress.stopped && !progress.finished);

    CHECK_STATUS(scaler.set_override(0.5), ts::Status::Ok);  // dv = 0.5: 0.25 + 0.1 = 0.35 s from 0.6 s
    run_until(scaler, t, 0.8);
    CHECK(scaler.speed_factor() > 0.5 + 0.01);
    run_until(scaler, t, 0.95);
    CHECK_NEAR(scaler.speed_factor(), 0.5, 1e-9);
    CHECK_STATUS(scaler.set_override(1.5), ts::Status::InvalidConfig);
    CHECK(message_has("override") || message_has("factor"));

    CHECK_STATUS(scaler.pause(), ts::Status::Ok);
    run_until(scaler, t, t + 1.0);
    CHECK_NEAR(scaler.speed_factor(), 0.0, 0.0);
    CHECK(scaler.progress().paused);
    CHECK(std::isinf(scaler.progress().remaining_bound));
    CHECK_STATUS(scaler.resume(), ts::Status::Ok);
    run_until(scaler, t, t + 1.0);
    CHECK_NEAR(scaler.speed_factor(), 0.5, 1e-9);

    // A stop from rate 0.5 at zero rate acceleration: at rest 0.5/A + A/J = 0.35 s after the last
    // update, (0.5 + 0)/2 · 0.35 further along the path.
    const double s_before = scaler.s();
    ts::StopReport report{};
    CHECK_STATUS(scaler.stop(report), ts::Status::Ok);
    CHECK_NEAR(report.t_rest, t + 0.35, 1e-9);
    CHECK_NEAR(report.s_rest, s_before + 0.25 * 0.35, 1e-9);
    run_until(scaler, t, t + 0.5);
    CHECK_NEAR(scaler.s(), report.s_rest, 1e-9);
    CHECK(scaler.progress().stopped);
    CHECK_STATUS(scaler.resume(), ts::Status::InvalidConfig);  // a stop is for good, until reset
}

static void test_rate_limits_are_needed() {
    ts::TimeScaler scaler;
    CHECK_STATUS(ts::TimeScaler::create(scaler, paper_config(10.0, 0.5)), ts::Status::Ok);
    CHECK_STATUS(scaler.set_override(0.5), ts::Status::InvalidConfig);
    CHECK(message_has("rate_accel"));
    CHECK_STATUS(scaler.pause(), ts::Status::InvalidConfig);
    CHECK_NEAR(scaler.speed_factor(), 1.0, 0.0);  // the paper's map: the rate itself
    ts::TimeScaler empty;
    CHECK(std::isnan(empty.speed_factor()) && std::isnan(empty.progress().s) && !empty.progress().finished);
    ts::StopReport report{};
    CHECK_STATUS(empty.stop(report), ts::Status::Null);
    CHECK(static_cast<TsSpeedFactorUnit>(ts::SpeedFactorUnit::Percent) == TS_SPEED_FACTOR_PERCENT);
}

// Caps hold at every tick: with joint velocity caps |dq_ref| = |θ'(s)|·ṡ <= v_max, and with a tool
// speed cap through a capturing lambda (the tool point p = 2 q, so |dp/dt| = 2 |dq_ref| <= v_tool).
static void test_caps_bound_the_reference_velocity() {
    const std::vector<double> q0{0.0, 0.0}, q1{1.0, -2.0};
    const std::array<double, 2> v_max{0.4, 0.5};
    for (int kind = 0; kind < 2; ++kind) {
        ts::TrackingScaler tracking;
        CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 2.0, governed_config(2.0), 1.0), ts::Status::Ok);
        ts::CapsConfig caps = ts::caps_config();
        int calls = 0;
        auto tool = [&calls](ts::Span<const double> q, ts::Span<double> p) {
            ++calls;
            for (std::size_t i = 0; i < q.size(); ++i) p[i] = 2.0 * q[i];
        };
        if (kind == 0) {
            ts::set_joint_velocity(caps, v_max);
        } else {
            ts::set_tool_map(caps, 1.0, 2, tool);
        }
        CHECK_STATUS(tracking.set_caps(caps), ts::Status::Ok);
        CHECK(kind == 0 || calls > 0);
        std::array<double, 2> r{}, dr{}, ddr{};
        double largest[2] = {0.0, 0.0}, tool_speed = 0.0;
        ts::Status status = ts::Status::Working;
        for (int k = 0; status == ts::Status::Working && k < 100000; ++k) {
            status = tracking.update(k * 1e-3, r, r, dr, ddr);
            for (int j = 0; j < 2; ++j) largest[j] = std::max(largest[j], std::fabs(dr[j]));
            tool_speed = std::max(tool_speed, 2.0 * std::hypot(dr[0], dr[1]));
        }
        CHECK_STATUS(status, ts::Status::Finished);
        if (kind == 0) {
            CHECK(largest[0] <= v_max[0] * (1 + 1e-9) && largest[1] <= v_max[1] * (1 + 1e-9));
            CHECK(largest[1] > 0.9 * v_max[1]);  // the tighter cap is reached
        } else {
            CHECK(tool_speed <= 1.0 * (1 + 1e-9) && tool_speed > 0.9);
        }
    }
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, q0, q1, 2.0, governed_config(2.0), 1.0), ts::Status::Ok);
    ts::CapsConfig caps = ts::caps_config();
    const std::array<double, 3> three{1.0, 1.0, 1.0};
    ts::set_joint_velocity(caps, three);
    CHECK_STATUS(tracking.set_caps(caps), ts::Status::SizeMismatch);
    CHECK_STATUS(tracking.set_caps(ts::caps_config()), ts::Status::InvalidConfig);  // no cap set
}

#if __cplusplus >= 202002L
// Under C++20 the views take and give std::span.
static void test_std_span() {
    const std::array<double, 2> q0{0.0, 0.0}, q1{1.0, 2.0};
    ts::TrackingScaler tracking;
    CHECK_STATUS(ts::TrackingScaler::quintic(tracking, std::span(q0), std::span(q1), 2.0, identity_config(0.5), 1.0),
                 ts::Status::Ok);
    std::array<double, 2> r{}, dr{}, ddr{};
    std::span<double, 2> r_span(r);
    CHECK_STATUS(tracking.update(1.0, std::span<const double>(q0), r_span, std::span(dr), std::span(ddr)),
                 ts::Status::Working);
    CHECK_NEAR(r[1], 1.0, 1e-12);
    const std::span<double> back = ts::Span<double>(dr);
    CHECK(back.size() == 2 && back.data() == dr.data());
}
#endif

int main() {
    struct {
        const char *name;
        void (*run)();
    } tests[] = {
        {"status enum is the C codes", test_status_enum_is_the_c_codes},
        {"time scaler: first check by hand (eqs. 24, 28-29)", test_time_scaler_first_check_by_hand},
        {"time scaler: a large error still finishes", test_time_scaler_finishes},
        {"invalid configs name the field", test_invalid_config_names_the_field},
        {"empty and moved-from handles", test_empty_and_moved_handles},
        {"quintic by hand", test_quintic_by_hand},
        {"spline hits its waypoints", test_spline_hits_waypoints},
        {"sampled path", test_sampled_path},
        {"tracking slows down", test_tracking_slows_down},
        {"size checks", test_size_checks},
        {"nearest-point modification", test_nearest_point},
        {"update allocates nothing", test_update_allocates_nothing},
        {"message is per thread", test_message_is_per_thread},
        {"governed rate: factor, override, pause, stop, progress", test_governed_factor_override_and_progress},
        {"governed calls need rate limits", test_rate_limits_are_needed},
        {"speed caps bound the reference velocity", test_caps_bound_the_reference_velocity},
#if __cplusplus >= 202002L
        {"std::span (C++20)", test_std_span},
#endif
    };
    int passed = 0, failed = 0;
    for (const auto &test : tests) {
        g_failures = 0;
        test.run();
        if (g_failures == 0) {
            ++passed;
            std::printf("ok   %s\n", test.name);
        } else {
            ++failed;
            std::printf("FAIL %s (%d failed checks)\n", test.name, g_failures);
        }
    }
    std::printf("%d passed, %d failed (C++%ld)\n", passed, failed, __cplusplus / 100 % 100);
    return failed == 0 ? 0 : 1;
}
