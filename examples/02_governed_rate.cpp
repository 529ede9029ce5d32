// 02: the governed rate, in the shape of a ros2_control controller, without ROS. on_configure() builds the
// scaler (the only allocations); update(time, period) reads the measured joints from the state
// interfaces, ticks the scaler and writes q_ref, dq_ref, ddq_ref to the command interfaces. An
// operator's pause request (from a service callback, another thread) is taken in update() too.
//
// The stand-in types below mirror rclcpp::Time / rclcpp::Duration (seconds()), hardware_interface's
// loaned state and command interfaces (get_value() / set_value()) and controller_interface::return_type;
// in a real controller use those instead (see docs/ros2.md). The "hardware" is a simulated 2-joint arm
// whose actuators saturate, so it cannot follow the nominal timing and the scaler slows down.
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <vector>

#include "trajscale.hpp"

namespace ts = trajscale;

namespace stand_in {
struct Time {
    double s;
    double seconds() const { return s; }
};
using Duration = Time;
struct StateInterface {
    const double *value;
    double get_value() const { return *value; }
};
struct CommandInterface {
    double *value;
    bool set_value(double v) {
        *value = v;
        return true;
    }
};
enum class return_type { OK, ERROR };
}  // namespace stand_in

// A controller for `dof` joints with position, velocity and acceleration command interfaces (in that
// order per joint) and position state interfaces.
class ScaledTrajectoryController {
public:
    // Builds the path (here: waypoints, e.g. from MoveIt; see trajscale.ros for a JointTrajectory) and
    // the scaler, and sizes every buffer; `min_factor` = 1 never slows down. Not real-time: called
    // from on_configure().
    bool on_configure(const std::vector<double> &times, const std::vector<double> &points, std::size_t dof,
                      double min_factor) {
        const ts::Policy policy = ts::hyperbolic(2.0, min_factor, 1.0);  // factor e_ok / e, e_ok = 2 %
        ts::ScalerConfig cfg = ts::scaler_config(times.back() - times.front(), 0.01, policy);
        cfg.mode = TS_MODE_ABSOLUTE;  // the rate is the policy's factor: at most nominal speed
        cfg.rate_accel = 2.0;         // the governed rate: |d²s/dt²| <= 2 1/s and |d³s/dt³| <= 20 1/s²,
        cfg.rate_jerk = 20.0;         // so the reference stays smooth when the rate changes
        if (ts::TrackingScaler::spline(scaler_, times, points, dof, cfg, 0.05) != ts::Status::Ok) {
            std::fprintf(stderr, "on_configure: %s\n", ts::last_error_message());
            return false;
        }
        q_.assign(dof, 0.0);
        q_ref_.assign(dof, 0.0);
        dq_ref_.assign(dof, 0.0);
        ddq_ref_.assign(dof, 0.0);
        return true;
    }

    // Called from on_activate(): the motion starts now.
    void on_activate(const stand_in::Time &now, std::vector<stand_in::StateInterface> state,
                     std::vector<stand_in::CommandInterface> command) {
        state_ = std::move(state);
        command_ = std::move(command);
        start_ = now.seconds();
        scaler_.reset();
    }

    // From any thread (e.g. a std_srvs/SetBool service callback): pause or resume the motion.
    void request_pause(bool pause) { pause_requested_.store(pause); }

    // The real-time part: no allocation, no exception, no lock.
    stand_in::return_type update(const stand_in::Time &time, const stand_in::Duration & /*period*/) {
        const bool pause = pause_requested_.load();
        if (pause != paused_) {  // comes to rest on the path along the jerk-limited profile, and back
            if (!ts::succeeded(pause ? scaler_.pause() : scaler_.resume())) return stand_in::return_type::ERROR;
            paused_ = pause;
        }
        for (std::size_t j = 0; j < q_.size(); ++j) q_[j] = state_[j].get_value();
        // trajscale keeps its own map from clock time to path time, so it takes the time since
        // activation, not the period (a clock that goes back is ignored: the last reference again).
        const ts::Status status = scaler_.update(time.seconds() - start_, q_, q_ref_, dq_ref_, ddq_ref_);
        if (!ts::succeeded(status)) return stand_in::return_type::ERROR;  // nothing written
        for (std::size_t j = 0; j < q_.size(); ++j) {
            command_[3 * j].set_value(q_ref_[j]);
            command_[3 * j + 1].set_value(dq_ref_[j]);
            command_[3 * j + 2].set_value(ddq_ref_[j]);
        }
        return stand_in::return_type::OK;
    }

    const ts::TrackingScaler &scaler() const { return scaler_; }

private:
    ts::TrackingScaler scaler_;
    std::vector<double> q_, q_ref_, dq_ref_, ddq_ref_;
    std::vector<stand_in::StateInterface> state_;
    std::vector<stand_in::CommandInterface> command_;
    double start_ = 0.0;
    std::atomic<bool> pause_requested_{false};
    bool paused_ = false;
};

// The simulated hardware: per joint a PD tracking loop with acceleration feed-forward whose actuator
// saturates at `a_max` [rad/s²]; integrated at the controller's rate.
struct Arm {
    static constexpr std::size_t dof = 2;
    static constexpr double kp = 400.0, kd = 40.0, a_max = 3.0;
    std::array<double, dof> q{}, dq{};
    std::array<double, 3 * dof> command{};  // q_ref, dq_ref, ddq_ref per joint

    void step(double h) {
        for (std::size_t j = 0; j < dof; ++j) {
            const double a = kp * (command[3 * j] - q[j]) + kd * (command[3 * j + 1] - dq[j]) + command[3 * j + 2];
            dq[j] += std::clamp(a, -a_max, a_max) * h;
            q[j] += dq[j] * h;
        }
    }
};

struct Outcome {
    bool finished;
    double time, max_error, end_error;  // [s], [rad], [rad]
    double paused_speed;                // largest |dq_ref| [rad/s] late in the pause
};

// Runs the controller against the arm at 1 kHz until the motion has finished and 0.5 s more; with
// `pause`, an operator pauses it from 1.0 s to 1.8 s.
static bool run(double min_factor, bool pause, Outcome &out) {
    // A 1.5 s motion that needs about 6 rad/s² at nominal timing: twice what the actuators give.
    const std::vector<double> times{0.0, 0.75, 1.5};
    const std::vector<double> points{0.0, 0.0, 0.6, -0.4, 1.2, 0.2};
    ScaledTrajectoryController controller;
    if (!controller.on_configure(times, points, Arm::dof, min_factor)) return false;

    Arm arm;
    std::vector<stand_in::StateInterface> state;
    std::vector<stand_in::CommandInterface> command;
    for (std::size_t j = 0; j < Arm::dof; ++j) state.push_back({&arm.q[j]});
    for (double &c : arm.command) command.push_back({&c});
    const double h = 0.001;  // the controller manager's update rate: 1 kHz
    controller.on_activate({0.0}, state, command);

    out = Outcome{false, 0.0, 0.0, 0.0, 0.0};
    double settle_until = 1e9;
    for (int k = 0; k * h < settle_until && k < 20000; ++k) {
        const double t = k * h;
        if (pause && (k == 1000 || k == 1800)) controller.request_pause(k == 1000);
        if (controller.update({t}, {h}) != stand_in::return_type::OK) {
            std::fprintf(stderr, "update: %s\n", ts::last_error_message());
            return false;
        }
        arm.step(h);  // write() to the hardware, then the next read()
        for (std::size_t j = 0; j < Arm::dof; ++j) {
            out.max_error = std::max(out.max_error, std::fabs(arm.command[3 * j] - arm.q[j]));
            if (k >= 1700 && k < 1800) out.paused_speed = std::max(out.paused_speed, std::fabs(arm.command[3 * j + 1]));
        }
        if (!out.finished && controller.scaler().finished()) {
            out.finished = true;
            out.time = t;
            settle_until = t + 0.5;
        }
    }
    out.end_error = std::max(std::fabs(arm.q[0] - points[4]), std::fabs(arm.q[1] - points[5]));
    return true;
}

int main() {
    Outcome scaled, nominal;
    if (!run(0.2, true, scaled) || !run(1.0, false, nominal)) return 1;
    std::printf("scaled: finished after %.3f s (nominal 1.5 s + 0.8 s paused), largest |q_ref - q| %.4f rad\n",
                scaled.time, scaled.max_error);
    std::printf("never slowed down: finished after %.3f s, largest |q_ref - q| %.4f rad\n", nominal.time,
                nominal.max_error);
    const bool ok = scaled.finished && scaled.end_error < 1e-3 && scaled.max_error < 0.5 * nominal.max_error &&
                    scaled.paused_speed == 0.0;
    return ok ? 0 : 1;
}
