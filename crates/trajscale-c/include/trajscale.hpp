/*
 * trajscale.hpp: a header-only C++17 wrapper over the C ABI in trajscale.h.
 *
 * RAII handles (move-only, freed by their destructor), status codes as `trajscale::Status`, and
 * pointer + length views (`trajscale::Span`, which also takes a std::span under C++20). Nothing here
 * throws or allocates: every call returns a Status (>= 0 success), and the message of the last
 * failed call on this thread is `trajscale::last_error_message()`. Link as for trajscale.h (CMake:
 * `find_package(trajscale CONFIG REQUIRED)`, target `trajscale::trajscale`).
 */

#ifndef TRAJSCALE_HPP
#define TRAJSCALE_HPP

#if __cplusplus < 201703L
#error "trajscale.hpp needs C++17 or later"
#endif

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <type_traits>
#include <utility>

#if __cplusplus >= 202002L
#include <span>
#endif

#include "trajscale.h"

namespace trajscale {

/// The outcome of a call, the C codes `TS_*` as an enum (one vocabulary with Rust and Python).
enum class Status : std::int32_t {
    Ok = TS_OK,                       ///< Success of a call that is not an update (= Working).
    Working = TS_WORKING,             ///< Update: the motion is in progress.
    Finished = TS_FINISHED,           ///< Update: the end is reached; the reference holds it.
    ClockIgnored = TS_CLOCK_IGNORED,  ///< Update: the clock went back or was not finite.
    Null = TS_ERR_NULL,               ///< A pointer (or an empty handle) was NULL.
    InvalidConfig = TS_ERR_INVALID_CONFIG,  ///< A setting is out of range (the message names it).
    SizeMismatch = TS_ERR_SIZE_MISMATCH,    ///< A length does not match.
    NonFinite = TS_ERR_NON_FINITE,          ///< A value that must be finite is not.
    NotIncreasing = TS_ERR_NOT_INCREASING,  ///< Times are not strictly increasing.
    TooFewPoints = TS_ERR_TOO_FEW_POINTS,   ///< Too few points for a path.
    Panic = TS_ERR_PANIC,                   ///< A bug in trajscale (a caught Rust panic).
};

/// Whether `s` reports success (working, finished, clock ignored or ok).
constexpr bool succeeded(Status s) noexcept { return static_cast<std::int32_t>(s) >= 0; }

/// A static English name of `s` ("working", "size mismatch", ...); never NULL.
inline const char *to_string(Status s) noexcept { return ts_status_string(static_cast<TsStatus>(s)); }

/// End conditions of a spline through waypoints.
enum class Boundary : TsBoundary {
    Clamped = TS_BOUNDARY_CLAMPED,  ///< Zero velocity at both ends (rest to rest).
    Natural = TS_BOUNDARY_NATURAL,  ///< Zero acceleration at both ends.
};

/// The unit of the speed-scaling factor (`control_msgs/msg/SpeedScalingFactor`).
enum class SpeedFactorUnit : TsSpeedFactorUnit {
    Fraction = TS_SPEED_FACTOR_FRACTION,  ///< `ṡ` itself: 1 nominal, 0 a full pause (joint_trajectory_controller).
    Percent = TS_SPEED_FACTOR_PERCENT,    ///< `100·ṡ` (Universal Robots' speed-scaling broadcaster).
};

/// The C configuration and outcome types, used as they are (plain data, fields documented in trajscale.h).
using Policy = TsPolicy;
using ScalerConfig = TsScalerConfig;
using NearestConfig = TsNearestConfig;
using CapsConfig = TsCapsConfig;
using Tick = TsTick;
using Progress = TsProgress;
using StopReport = TsStopReport;

/// Semi-constant policy (eq. 19): margins `e1 < e2` [%], factors `speedup >= 1`, `slowdown` in (0, 1].
inline Policy semi_constant(double e1, double e2, double speedup, double slowdown) noexcept {
    return ts_policy_semi_constant(e1, e2, speedup, slowdown);
}

/// Hyperbolic policy (eq. 21): normal error `e_ok > 0` [%], factor bounds `0 < min_factor <= 1 <= max_factor`.
inline Policy hyperbolic(double e_ok, double min_factor, double max_factor) noexcept {
    return ts_policy_hyperbolic(e_ok, min_factor, max_factor);
}

/// The defaults around `duration` [s], `t_check` [s] and `policy` (see ts_scaler_config_default).
inline ScalerConfig scaler_config(double duration, double t_check, const Policy &policy) noexcept {
    return ts_scaler_config_default(duration, t_check, policy);
}

/// The nearest-point modification turned off (set `enabled = true` to use the other defaults).
inline NearestConfig nearest_off() noexcept { return ts_nearest_config_default(); }

/// Speed caps with none set yet (1000 cells): set joint velocities with `set_joint_velocity` and/or a
/// tool speed with `set_tool_map`.
inline CapsConfig caps_config() noexcept { return ts_caps_config_default(); }

/// A view of `size()` contiguous values of type T (`const double` for inputs, `double` for outputs),
/// built from a pointer and a length, a C array, or any container with `data()` and `size()`
/// (std::vector, std::array, std::span). It never owns the memory.
template <class T>
class Span {
public:
    constexpr Span() noexcept = default;
    constexpr Span(T *data, std::size_t size) noexcept : data_(data), size_(size) {}
    template <std::size_t N>
    constexpr Span(T (&array)[N]) noexcept : data_(array), size_(N) {}  // NOLINT: implicit by design
    template <class C, class = std::enable_if_t<!std::is_array_v<std::remove_reference_t<C>> &&
                                                std::is_convertible_v<decltype(std::declval<C &>().data()), T *>>>
    constexpr Span(C &&c) noexcept : data_(c.data()), size_(c.size()) {}  // NOLINT: implicit by design

    constexpr T *data() const noexcept { return data_; }
    constexpr std::size_t size() const noexcept { return size_; }
    constexpr bool empty() const noexcept { return size_ == 0; }
    constexpr T &operator[](std::size_t i) const noexcept { return data_[i]; }
    constexpr T *begin() const noexcept { return data_; }
    constexpr T *end() const noexcept { return data_ + size_; }
#if __cplusplus >= 202002L
    /// The same view as a std::span.
    constexpr operator std::span<T>() const noexcept { return {data_, size_}; }
#endif

private:
    T *data_ = nullptr;
    std::size_t size_ = 0;
};

/// Sets the joint velocity caps of `caps`: `ṡ ≤ min_i v_max_i / |θ_i'(s)|` [joint unit/s] (len = dof).
/// `v_max` must live until `set_caps` has computed the caps.
inline void set_joint_velocity(CapsConfig &caps, Span<const double> v_max) noexcept {
    caps.joint_velocity = v_max.data();
    caps.joint_velocity_len = v_max.size();
}

/// Sets the tool speed cap of `caps`: `ṡ ≤ v_max / ‖dp/ds‖` [task unit/s] through `map`, any callable
/// `void(Span<const double> q, Span<double> p)` writing the tool point `p` (len = dim) for joints `q`
/// (len = dof). `map` is called only while `set_caps` computes the caps and must live until then.
template <class Map>
void set_tool_map(CapsConfig &caps, double v_max, std::size_t dim, Map &map) noexcept {
    caps.tool_speed = v_max;
    caps.tool_dim = dim;
    caps.tool_map_user = &map;
    caps.tool_map = [](const double *q, std::size_t dof, double *p, std::size_t dim_, void *user) {
        (*static_cast<Map *>(user))(Span<const double>(q, dof), Span<double>(p, dim_));
    };
}

namespace detail {

/// This thread's copy of the last failure's message (the C side's is overwritten by the next C failure).
inline char *message_buffer() noexcept {
    thread_local char buffer[512] = {};
    return buffer;
}

/// Passes `code` through; a failure also copies the C side's message (the cold path only).
inline Status record(TsStatus code) noexcept {
    if (code < 0) {
        std::snprintf(message_buffer(), 512, "%s", ts_last_error_message());
    }
    return static_cast<Status>(code);
}

/// A size mismatch found by the wrapper itself, with a message in the C side's words.
inline Status size_mismatch(const char *function, const char *field, std::size_t expected, std::size_t got) noexcept {
    std::snprintf(message_buffer(), 512, "%s: `%s` has length %zu, expected %zu", function, field, got, expected);
    return Status::SizeMismatch;
}

/// Whether `values` holds `rows * cols` values (false on overflow).
inline bool holds(std::size_t values, std::size_t rows, std::size_t cols) noexcept {
    return cols == 0 ? values == 0 : values % cols == 0 && values / cols == rows;
}

template <class H, void (*Free)(H *)>
struct Deleter {
    void operator()(H *h) const noexcept { Free(h); }
};


/// The C entry points of the governor's operations on handle type `H`, one specialization a handle.
template <class H>
struct GovernorAbi;

template <>
struct GovernorAbi<TsTimeScaler> {
    static constexpr auto set_override = ts_time_scaler_set_override;
    static constexpr auto pause = ts_time_scaler_pause;
    static constexpr auto resume = ts_time_scaler_resume;
    static constexpr auto stop = ts_time_scaler_stop;
    static constexpr auto progress = ts_time_scaler_progress;
    static constexpr auto speed_factor = ts_time_scaler_speed_factor;
};

template <>
struct GovernorAbi<TsTrackingScaler> {
    static constexpr auto set_override = ts_tracking_set_override;
    static constexpr auto pause = ts_tracking_pause;
    static constexpr auto resume = ts_tracking_resume;
    static constexpr auto stop = ts_tracking_stop;
    static constexpr auto progress = ts_tracking_progress;
    static constexpr auto speed_factor = ts_tracking_speed_factor;
};

/// The governed rate's operations, written once for `TimeScaler` and `TrackingScaler` (`Derived::get()`
/// is the C handle). They need `rate_accel` and `rate_jerk` in the config; otherwise they return
/// `Status::InvalidConfig`.
template <class Derived, class H>
class Governed {
public:
    /// Operator override `fraction` [1] in [0, 1], at any time.
    Status set_override(double fraction) noexcept { return record(Abi::set_override(handle(), fraction)); }
    /// Brings the rate to 0 along the jerk-limited profile and holds (the reference stays on the path).
    Status pause() noexcept { return record(Abi::pause(handle())); }
    /// Returns from a pause to the governed rate.
    Status resume() noexcept { return record(Abi::resume(handle())); }
    /// Brakes for good (until `reset`); `out` says when (after the last update) and where it rests.
    Status stop(StopReport &out) noexcept { return record(Abi::stop(handle(), &out)); }
    /// Progress after the last update (NaN and false if empty).
    Progress progress() const noexcept {
        Progress out{NAN, NAN, NAN, NAN, NAN, false, false, false, false};
        record(Abi::progress(handle(), &out));
        return out;
    }
    /// The rate as the speed-scaling factor in `unit` (NaN if empty), e.g. for the
    /// joint_trajectory_controller's `~/speed_scaling_input`; with rate limits its change is bounded
    /// (|df/dt| <= rate_accel, |d²f/dt²| <= rate_jerk, times 100 in percent).
    double speed_factor(SpeedFactorUnit unit = SpeedFactorUnit::Fraction) const noexcept {
        double out = NAN;
        record(Abi::speed_factor(handle(), static_cast<TsSpeedFactorUnit>(unit), &out));
        return out;
    }

private:
    using Abi = GovernorAbi<H>;
    H *handle() const noexcept { return static_cast<const Derived *>(this)->get(); }
};
}  // namespace detail

/// The message of the last failed call of this wrapper on this thread, naming the function and the
/// offending field (e.g. "ts_time_scaler_new: invalid `slowdown`: must be in (0, 1], got 0"); "" before
/// any failure. Valid until the next failing call on this thread.
inline const char *last_error_message() noexcept { return detail::message_buffer(); }

/// An on-line time scaler: clock time and a scalar tracking error [%] in, original time `s` [s] out.
/// Move-only; an empty (default-constructed or moved-from) scaler answers `Status::Null` and NaN.
class TimeScaler : public detail::Governed<TimeScaler, TsTimeScaler> {
public:
    TimeScaler() noexcept = default;

    /// Builds a scaler at rest at `s = 0` into `out` (left empty on failure): `Status::Ok` or
    /// `Status::InvalidConfig` (the message names the field).
    static Status create(TimeScaler &out, const ScalerConfig &cfg) noexcept {
        TsTimeScaler *h = nullptr;
        const Status status = detail::record(ts_time_scaler_new(&cfg, &h));
        out.handle_.reset(h);
        return status;
    }

    /// Advances to clock time `t` [s] with tracking error `error` [%] (read only when a check fires):
    /// `Working`, `Finished`, `ClockIgnored`, or `Null` if empty. The outcome is `tick()`. No allocation.
    Status update(double t, double error) noexcept {
        return detail::record(ts_time_scaler_update(handle_.get(), t, error, &tick_));
    }

    /// Back to the state right after construction.
    Status reset() noexcept { return detail::record(ts_time_scaler_reset(handle_.get())); }

    /// The outcome of the last successful update (s [s], rate [1], rate_dot [1/s], checked, status).
    const Tick &tick() const noexcept { return tick_; }
    /// Rate `a = ds/dt` [1] (0 once finished).
    double rate() const noexcept { return read(ts_time_scaler_rate); }
    /// Offset `b` [s] of the map `s = a·t + b`.
    double offset() const noexcept { return read(ts_time_scaler_offset); }
    /// Travel time `T` [s] under the current map.
    double travel_time() const noexcept { return read(ts_time_scaler_travel_time); }
    /// Original time `s` [s] of the last update.
    double s() const noexcept { return read(ts_time_scaler_s); }
    /// Whether `s` has reached the end (false if empty).
    bool finished() const noexcept {
        bool out = false;
        detail::record(ts_time_scaler_finished(handle_.get(), &out));
        return out;
    }

    /// Speed caps `ṡ ≤ caps[k]` [1] over `caps.size()` equal cells of `[0, T_orig]` (allocates; the
    /// other governor operations are `detail::Governed`'s).
    Status set_caps(Span<const double> caps) noexcept {
        return detail::record(ts_time_scaler_set_caps(handle_.get(), caps.data(), caps.size()));
    }
    /// Whether this object holds a scaler.
    explicit operator bool() const noexcept { return handle_ != nullptr; }
    /// The C handle, still owned by this object.
    TsTimeScaler *get() const noexcept { return handle_.get(); }

private:
    double read(TsStatus (*getter)(const TsTimeScaler *, double *)) const noexcept {
        double out = NAN;
        detail::record(getter(handle_.get(), &out));
        return out;
    }

    std::unique_ptr<TsTimeScaler, detail::Deleter<TsTimeScaler, ts_time_scaler_free>> handle_;
    Tick tick_{};
};

/// A tracking scaler: a fixed path, its time scaler and the joint-space error
/// `e = 100·‖q − q_ref‖ / error_scale` [%]; measured joints in, `q_ref, dq_ref, ddq_ref` out.
/// Move-only; an empty (default-constructed or moved-from) scaler answers `Status::Null` and NaN.
class TrackingScaler : public detail::Governed<TrackingScaler, TsTrackingScaler> {
public:
    TrackingScaler() noexcept = default;

    /// On the rest-to-rest minimum-jerk quintic from `q0` to `q1` (len = dof each) over `duration` [s].
    /// `cfg`'s duration is replaced by the path's; `error_scale` [rad or m, > 0] counts as 100 % error.
    /// Into `out` (left empty on failure); the Status names the failure like `ts_tracking_new_quintic`.
    static Status quintic(TrackingScaler &out, Span<const double> q0, Span<const double> q1, double duration,
                          const ScalerConfig &cfg, double error_scale,
                          const NearestConfig &nearest = nearest_off()) noexcept {
        out.handle_.reset();
        if (q1.size() != q0.size()) {
            return detail::size_mismatch("trajscale::TrackingScaler::quintic", "q1", q0.size(), q1.size());
        }
        TsTrackingScaler *h = nullptr;
        const TsStatus code =
            ts_tracking_new_quintic(q0.data(), q1.data(), q0.size(), duration, &cfg, error_scale, &nearest, &h);
        return out.adopt(h, code);
    }

    /// On the C² cubic spline through `times.size()` waypoints: `times` [s] strictly increasing and
    /// `points` row-major (len = times.size() · dof), end conditions `boundary`. See `quintic`.
    static Status spline(TrackingScaler &out, Span<const double> times, Span<const double> points, std::size_t dof,
                         const ScalerConfig &cfg, double error_scale, Boundary boundary = Boundary::Clamped,
                         const NearestConfig &nearest = nearest_off()) noexcept {
        out.handle_.reset();
        if (!detail::holds(points.size(), times.size(), dof)) {
            return detail::size_mismatch("trajscale::TrackingScaler::spline", "points", times.size() * dof,
                                         points.size());
        }
        TsTrackingScaler *h = nullptr;
        const TsStatus code = ts_tracking_new_spline(times.data(), points.data(), times.size(), dof,
                                                     static_cast<TsBoundary>(boundary), &cfg, error_scale, &nearest, &h);
        return out.adopt(h, code);
    }

    /// On a path sampled at original times `s` [s] (strictly increasing) with positions `q`, velocities
    /// `dq` [unit/s] and accelerations `ddq` [unit/s²] (each row-major, len = s.size() · dof); a quintic
    /// between samples. See `quintic`.
    static Status sampled(TrackingScaler &out, Span<const double> s, Span<const double> q, Span<const double> dq,
                          Span<const double> ddq, std::size_t dof, const ScalerConfig &cfg, double error_scale,
                          const NearestConfig &nearest = nearest_off()) noexcept {
        out.handle_.reset();
        const char *fields[3] = {"q", "dq", "ddq"};
        const std::size_t sizes[3] = {q.size(), dq.size(), ddq.size()};
        for (int i = 0; i < 3; ++i) {
            if (!detail::holds(sizes[i], s.size(), dof)) {
                return detail::size_mismatch("trajscale::TrackingScaler::sampled", fields[i], s.size() * dof,
                                             sizes[i]);
            }
        }
        TsTrackingScaler *h = nullptr;
        const TsStatus code = ts_tracking_new_sampled(s.data(), q.data(), dq.data(), ddq.data(), s.size(), dof, &cfg,
                                                      error_scale, &nearest, &h);
        return out.adopt(h, code);
    }

    /// Advances to clock time `t` [s] with the measured joints `q` (len = dof) and writes this tick's
    /// reference into `q_ref`, `dq_ref` [unit/s], `ddq_ref` [unit/s²] (len = dof each; they may be `q`'s
    /// memory but not each other's). `Working`, `Finished`, `ClockIgnored` (the last reference again),
    /// `SizeMismatch`, or `Null` if empty; on an error nothing is written. The outcome is `tick()`.
    /// No allocation.
    Status update(double t, Span<const double> q, Span<double> q_ref, Span<double> dq_ref,
                  Span<double> ddq_ref) noexcept {
        const std::size_t dof = q_ref.size();
        if (dq_ref.size() != dof) {
            return detail::size_mismatch("trajscale::TrackingScaler::update", "dq_ref", dof, dq_ref.size());
        }
        if (ddq_ref.size() != dof) {
            return detail::size_mismatch("trajscale::TrackingScaler::update", "ddq_ref", dof, ddq_ref.size());
        }
        return detail::record(ts_tracking_update(handle_.get(), t, q.data(), q.size(), q_ref.data(), dq_ref.data(),
                                                 ddq_ref.data(), dof, &tick_));
    }

    /// Back to the start of the motion.
    Status reset() noexcept { return detail::record(ts_tracking_reset(handle_.get())); }

    /// The outcome of the last successful update (s [s], rate [1], rate_dot [1/s], checked, status).
    const Tick &tick() const noexcept { return tick_; }
    /// Number of joints (0 if empty).
    std::size_t dof() const noexcept {
        std::size_t out = 0;
        detail::record(ts_tracking_dof(handle_.get(), &out));
        return out;
    }
    /// The path's original travel time `T_orig` [s].
    double duration() const noexcept { return read(ts_tracking_duration); }
    /// Travel time `T` [s] under the current map.
    double travel_time() const noexcept { return read(ts_tracking_travel_time); }
    /// Rate `ds/dt` [1] (0 once finished).
    double rate() const noexcept { return read(ts_tracking_rate); }
    /// Tracking error [%] at the last check (NaN before the first check).
    double error() const noexcept { return read(ts_tracking_error); }
    /// Whether the motion has finished (false if empty).
    bool finished() const noexcept {
        bool out = false;
        detail::record(ts_tracking_finished(handle_.get(), &out));
        return out;
    }

    /// Computes and installs the speed caps of `caps` over the path (allocates: before the motion; the
    /// other governor operations are `detail::Governed`'s).
    Status set_caps(const CapsConfig &caps) noexcept {
        return detail::record(ts_tracking_set_caps(handle_.get(), &caps));
    }
    /// Whether this object holds a scaler.
    explicit operator bool() const noexcept { return handle_ != nullptr; }
    /// The C handle, still owned by this object.
    TsTrackingScaler *get() const noexcept { return handle_.get(); }

private:
    /// Takes ownership of the handle a `ts_tracking_new_*` call returned with `code` (NULL on failure).
    Status adopt(TsTrackingScaler *h, TsStatus code) noexcept {
        handle_.reset(h);
        return detail::record(code);
    }

    double read(TsStatus (*getter)(const TsTrackingScaler *, double *)) const noexcept {
        double out = NAN;
        detail::record(getter(handle_.get(), &out));
        return out;
    }

    std::unique_ptr<TsTrackingScaler, detail::Deleter<TsTrackingScaler, ts_tracking_free>> handle_;
    Tick tick_{};
};

}  // namespace trajscale

#endif /* TRAJSCALE_HPP */
