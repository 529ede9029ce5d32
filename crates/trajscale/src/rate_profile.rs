//! The jerk-limited rate profile: the time-optimal way (closed form) for the rate `ṡ` to reach a
//! target rate from its state `(ṡ, s̈)` with `|s̈| ≤ rate_accel` [1/s] and `|s⃛| ≤ rate_jerk` [1/s²].
//!
//! This is the one-dimensional velocity-interface problem of online trajectory generation: at
//! most three phases of constant jerk `±jerk, 0, ∓jerk` (raise the acceleration, hold it, bring it
//! back to 0 as the rate arrives). Starting the profile anew every tick from the current state
//! follows the same curve (the rest of a time-optimal profile is the time-optimal profile from
//! where it stands), so the target may change every tick.

/// A point of a rate profile, relative to where it started.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateState {
    /// Original time covered since the start of the profile [s].
    pub ds: f64,
    /// Rate `ṡ` [1].
    pub rate: f64,
    /// Rate acceleration `s̈` [1/s].
    pub rate_dot: f64,
}

impl RateState {
    /// This state after `dt` [s] of constant `jerk` [1/s²].
    fn after(&self, dt: f64, jerk: f64) -> Self {
        Self {
            ds: self.ds + dt * (self.rate + dt * (0.5 * self.rate_dot + dt * jerk / 6.0)),
            rate: self.rate + dt * (self.rate_dot + 0.5 * dt * jerk),
            rate_dot: self.rate_dot + dt * jerk,
        }
    }
}

/// One phase of constant jerk.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase {
    /// How long it lasts [s].
    duration: f64,
    /// Its jerk `s⃛` [1/s²].
    jerk: f64,
    /// The state it starts from.
    start: RateState,
}

/// The time-optimal jerk-limited profile from `(ṡ, s̈)` to a target rate with `s̈ = 0` there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateProfile {
    phases: [Phase; 3],
    /// The state at the end (rate = target, rate_dot = 0); the rate holds afterwards.
    end: RateState,
    /// Time to reach the target [s].
    duration: f64,
    /// Whether the profile heads up (first jerk ≥ 0): towards a target above the rate that
    /// bringing the acceleration to 0 at once would leave.
    rising: bool,
}

impl RateProfile {
    /// The profile from rate `rate` [1] and rate acceleration `rate_dot` [1/s] to `target` [1], with
    /// the bounds `rate_accel` [1/s] and `rate_jerk` [1/s²] (finite, > 0; `rate_dot` is clamped into
    /// `[-rate_accel, rate_accel]`).
    pub fn new(rate: f64, rate_dot: f64, target: f64, rate_accel: f64, rate_jerk: f64) -> Self {
        let a = rate_dot.clamp(-rate_accel, rate_accel);
        // The rate reached if the acceleration went to 0 as fast as allowed decides the direction.
        let settled = rate + a * a.abs() / (2.0 * rate_jerk);
        let dir = if target >= settled { 1.0 } else { -1.0 };
        // In the mirrored frame the profile raises the acceleration from a0 to `peak`, holds it,
        // and brings it back to 0; the rate gains dv over the whole profile.
        let (a0, dv) = (dir * a, dir * (target - rate));
        let free_peak = (rate_jerk * dv + 0.5 * a0 * a0).max(0.0).sqrt();
        let (peak, hold) = if free_peak <= rate_accel {
            (free_peak, 0.0)
        } else {
            (rate_accel, ((dv - (rate_accel * rate_accel - 0.5 * a0 * a0) / rate_jerk) / rate_accel).max(0.0))
        };
        let durations = [((peak - a0) / rate_jerk).max(0.0), hold, peak / rate_jerk];
        let jerks = [dir * rate_jerk, 0.0, -dir * rate_jerk];
        let mut state = RateState { ds: 0.0, rate, rate_dot: a };
        let mut phases = [Phase { duration: 0.0, jerk: 0.0, start: state }; 3];
        for (phase, (&duration, &jerk)) in phases.iter_mut().zip(durations.iter().zip(&jerks)) {
            *phase = Phase { duration, jerk, start: state };
            state = state.after(duration, jerk);
        }
        // The end is the target exactly (the phases only reach it up to rounding).
        let end = RateState { ds: state.ds, rate: target, rate_dot: 0.0 };
        let duration = durations.iter().sum();
        Self { phases, end, duration, rising: dir > 0.0 }
    }

    /// Time to reach the target [s].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Original time covered until the target is reached [s].
    pub fn distance(&self) -> f64 {
        self.end.ds
    }

    /// The target rate [1].
    pub fn target(&self) -> f64 {
        self.end.rate
    }

    /// Whether the profile heads up (its first jerk is `+rate_jerk`, or it only brings a negative
    /// acceleration back to 0).
    pub fn rising(&self) -> bool {
        self.rising
    }

    /// The largest rate along the profile [1].
    pub fn peak_rate(&self) -> f64 {
        let start = self.phases[0].start;
        if self.rising {
            start.rate.max(self.end.rate)
        } else {
            // Heading down, the rate still grows while the acceleration falls to 0.
            let a = start.rate_dot.max(0.0);
            start.rate + a * a / (2.0 * self.phases[0].jerk.abs())
        }
    }

    /// The state `t` [s] after the start (`t ≥ 0`; past the end the target rate holds).
    pub fn at(&self, t: f64) -> RateState {
        if t >= self.duration {
            return RateState { ds: self.end.ds + self.end.rate * (t - self.duration), ..self.end };
        }
        let mut left = t.max(0.0);
        for phase in &self.phases {
            if left < phase.duration {
                return phase.start.after(left, phase.jerk);
            }
            left -= phase.duration;
        }
        self.end
    }

    /// The jerk `s⃛` [1/s²] at `t` [s] after the start (0 past the end).
    pub fn jerk_at(&self, t: f64) -> f64 {
        let mut left = t.max(0.0);
        for phase in &self.phases {
            if left < phase.duration {
                return phase.jerk;
            }
            left -= phase.duration;
        }
        0.0
    }
}
