//! The closed-form jerk-limited rate profile against independent references: the textbook
//! formulas for a start at zero acceleration, a brute-force search over every bang-zero-bang
//! profile (Pontryagin's candidates for the time-optimal velocity-interface problem), the bounds
//! sampled along the profile, its distance integrated numerically from the rate, and the
//! time-consistency that per-tick replanning relies on. Case count: `PROPTEST_CASES`.

use proptest::prelude::*;
use trajscale::RateProfile;

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

/// Textbook time and distance from `(v0, 0)` to `(v1, 0)`: `|Δv|/A + A/J` when the acceleration
/// saturates (`|Δv| ≥ A²/J`), else `2·sqrt(|Δv|/J)`; the rate curve is point-symmetric, so the
/// distance is the mean rate times the time.
fn textbook(v0: f64, v1: f64, a: f64, j: f64) -> (f64, f64) {
    let dv = (v1 - v0).abs();
    let t = if dv >= a * a / j { dv / a + a / j } else { 2.0 * (dv / j).sqrt() };
    (t, 0.5 * (v0 + v1) * t)
}

#[test]
fn from_zero_acceleration_matches_the_textbook() {
    for &(v0, v1, a, j) in &[
        (0.0, 1.0, 2.0, 20.0),  // saturates: 0.5 + 0.1 s
        (1.0, 0.0, 2.0, 20.0),  // the same, braking
        (0.3, 0.35, 2.0, 20.0), // below A²/J = 0.2: 2·sqrt(0.05/20) = 0.1 s
        (1.2, 1.19, 5.0, 10.0), // tiny change, braking
        (0.0, 4.0, 1.0, 100.0), // long plateau
        (0.5, 0.5, 1.0, 1.0),   // nothing to do
    ] {
        let p = RateProfile::new(v0, 0.0, v1, a, j);
        let (t, d) = textbook(v0, v1, a, j);
        assert!((p.duration() - t).abs() <= 1e-12 * t.max(1.0), "{v0} → {v1}: {} vs {t}", p.duration());
        assert!((p.distance() - d).abs() <= 1e-12 * d.max(1.0), "{v0} → {v1}: {} vs {d}", p.distance());
        let end = p.at(p.duration());
        assert_eq!((end.rate, end.rate_dot), (v1, 0.0));
    }
    // Hand-worked: 0 → 1 at A = 2, J = 20 takes 0.6 s over 0.3 s of path.
    let p = RateProfile::new(0.0, 0.0, 1.0, 2.0, 20.0);
    assert!((p.duration() - 0.6).abs() < 1e-15 && (p.distance() - 0.3).abs() < 1e-15);
}

#[test]
fn from_full_acceleration_matches_the_hand_worked_profile() {
    // At a = A heading up by Δv ≥ A²/(2J): hold A, then ramp down over A/J, which adds A²/(2J).
    let (a, j) = (2.0, 20.0);
    let p = RateProfile::new(0.5, a, 2.0, a, j);
    let expected = (1.5 - a * a / (2.0 * j)) / a + a / j;
    assert!((p.duration() - expected).abs() < 1e-12, "{} vs {expected}", p.duration());
    // At a = A with the target just what ramping down now gives: one phase of −J.
    let p = RateProfile::new(0.5, a, 0.5 + a * a / (2.0 * j), a, j);
    assert!((p.duration() - a / j).abs() < 1e-12);
    assert_eq!(p.jerk_at(0.0), -j);
}

/// The shortest bang-zero-bang profile found by search: jerk `σ·J` for `t1` (on a grid), then a
/// plateau at the acceleration reached (`|a1| ≤ A`), then `∓J` back to 0, landing at `vt`.
fn brute_force_time(v0: f64, a0: f64, vt: f64, a_max: f64, j: f64) -> f64 {
    let mut best = f64::INFINITY;
    let steps = 40_000;
    for sigma in [1.0, -1.0] {
        let t1_max = (a_max - sigma * a0) / j;
        for k in 0..=steps {
            let t1 = t1_max * k as f64 / steps as f64;
            let a1 = a0 + sigma * j * t1;
            let v1 = v0 + a0 * t1 + 0.5 * sigma * j * t1 * t1;
            let t3 = a1.abs() / j;
            let v3 = a1 * t3 - 0.5 * a1.signum() * j * t3 * t3; // the ramp back to 0
            let gap = vt - v1 - v3;
            let t2 = if a1.abs() > 1e-12 {
                gap / a1
            } else if gap.abs() < 1e-9 {
                0.0
            } else {
                -1.0
            };
            if t2 >= -1e-12 {
                best = best.min(t1 + t2.max(0.0) + t3);
            }
        }
    }
    best
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(cases()))]

    #[test]
    fn closed_form_is_the_fastest_bang_zero_bang_profile(
        v0 in 0.0f64..3.0, a_frac in -1.0f64..=1.0, vt in 0.0f64..3.0, a_max in 0.2f64..5.0, j in 1.0f64..100.0,
    ) {
        let a0 = a_frac * a_max;
        let p = RateProfile::new(v0, a0, vt, a_max, j);
        let search = brute_force_time(v0, a0, vt, a_max, j);
        // The search's grid is 1/40000 of the first phase: it can only be a little slower.
        prop_assert!(p.duration() <= search + 1e-9, "closed form {} slower than search {search}", p.duration());
        prop_assert!(search - p.duration() <= 1e-3 * (1.0 + search), "search {search} vs closed form {}", p.duration());
    }

    #[test]
    fn bounds_hold_and_the_target_is_reached(
        v0 in 0.0f64..3.0, a_frac in -1.0f64..=1.0, vt in 0.0f64..3.0, a_max in 0.2f64..5.0, j in 1.0f64..100.0,
    ) {
        let p = RateProfile::new(v0, a_frac * a_max, vt, a_max, j);
        let n = 2000;
        let dt = p.duration() / n as f64;
        let mut last = p.at(0.0);
        let mut peak = last.rate;
        for k in 1..=n + 10 {
            let x = p.at(k as f64 * dt);
            prop_assert!(x.rate_dot.abs() <= a_max * (1.0 + 1e-12));
            prop_assert!(p.jerk_at(k as f64 * dt).abs() <= j);
            if dt > 0.0 {
                prop_assert!((x.rate_dot - last.rate_dot).abs() <= j * dt * (1.0 + 1e-9) + 1e-12);
                prop_assert!((x.rate - last.rate).abs() <= a_max * dt * (1.0 + 1e-9) + 1e-12);
            }
            peak = peak.max(x.rate);
            last = x;
        }
        let end = p.at(p.duration());
        prop_assert_eq!(end.rate, vt);
        prop_assert_eq!(end.rate_dot, 0.0);
        prop_assert!(p.peak_rate() >= peak - 1e-9 * (1.0 + peak), "peak {} below sampled {peak}", p.peak_rate());
        // Between samples the rate moves by at most a_max·dt.
        prop_assert!(p.peak_rate() <= peak + a_max * dt + 1e-12, "peak {} above sampled {peak}", p.peak_rate());
    }

    #[test]
    fn distance_is_the_integral_of_the_rate(
        v0 in 0.0f64..3.0, a_frac in -1.0f64..=1.0, vt in 0.0f64..3.0, a_max in 0.2f64..5.0, j in 1.0f64..100.0,
    ) {
        let p = RateProfile::new(v0, a_frac * a_max, vt, a_max, j);
        // Composite Simpson on the rate alone (the rate is piecewise quadratic in time; 20000
        // panels make the error at the phase boundaries negligible).
        let n = 20_000;
        let h = p.duration() / n as f64;
        let mut sum = p.at(0.0).rate + p.at(p.duration()).rate;
        for k in 1..n {
            sum += if k % 2 == 1 { 4.0 } else { 2.0 } * p.at(k as f64 * h).rate;
        }
        let integral = sum * h / 3.0;
        prop_assert!((integral - p.distance()).abs() <= 1e-7 * (1.0 + p.distance().abs()), "{integral} vs {}", p.distance());
    }

    #[test]
    fn replanning_from_a_point_of_the_profile_follows_it(
        v0 in 0.0f64..3.0, a_frac in -1.0f64..=1.0, vt in 0.0f64..3.0, a_max in 0.2f64..5.0, j in 1.0f64..100.0,
        frac in 0.0f64..1.0,
    ) {
        let p = RateProfile::new(v0, a_frac * a_max, vt, a_max, j);
        let tau = frac * p.duration();
        let x = p.at(tau);
        let q = RateProfile::new(x.rate, x.rate_dot, vt, a_max, j);
        prop_assert!((q.duration() - (p.duration() - tau)).abs() <= 1e-7 * (1.0 + p.duration()));
        prop_assert!((x.ds + q.distance() - p.distance()).abs() <= 1e-7 * (1.0 + p.distance().abs()));
        let later = p.at(tau + 0.5 * (p.duration() - tau));
        let same = q.at(0.5 * (p.duration() - tau));
        prop_assert!((later.rate - same.rate).abs() <= 1e-7 * (1.0 + later.rate.abs()));
    }

    #[test]
    fn the_rate_never_goes_negative_towards_a_non_negative_target(
        v0 in 0.0f64..3.0, vt in 0.0f64..3.0, a_max in 0.2f64..5.0, j in 1.0f64..100.0, a_frac in 0.0f64..=1.0,
    ) {
        // A state that can still settle at or above 0 (rate ≥ s̈²/(2J) when braking), as the
        // governor keeps it.
        let a0 = -(a_frac * a_max).min((2.0 * j * v0).sqrt());
        let p = RateProfile::new(v0, a0, vt, a_max, j);
        for k in 0..=1000 {
            prop_assert!(p.at(p.duration() * k as f64 / 1000.0).rate >= -1e-12);
        }
    }
}
