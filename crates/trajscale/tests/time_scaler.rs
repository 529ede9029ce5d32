//! Reference cases of the time scaler, worked out by hand from `docs/algorithm.md` (eqs. 23-29 of
//! the paper). Every expected number here comes from the formulas or from arithmetic written out in
//! the comments, never from the scaler's own output.

use trajscale::{Error, Measurement, Mode, Policy, RateMode, ScalerConfig, Status, Tick, TimeScaler};

fn semi(e1: f64, e2: f64, speedup: f64, slowdown: f64) -> Policy {
    Policy::SemiConstant { e1, e2, speedup, slowdown }
}

fn hyper(e_ok: f64, min_factor: f64, max_factor: f64) -> Policy {
    Policy::Hyperbolic { e_ok, min_factor, max_factor }
}

fn config(duration: f64, t_check: f64, policy: Policy, mode: Mode) -> ScalerConfig {
    ScalerConfig { mode, ..ScalerConfig::new(duration, t_check, policy) }
}

fn scaler(cfg: ScalerConfig) -> TimeScaler {
    TimeScaler::new(cfg).expect("valid config")
}

#[track_caller]
fn assert_close(got: f64, want: f64, tol: f64) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "got {got}, want {want} (diff {:e}, tol {tol:e})",
        (got - want).abs()
    );
}

/// The paper's band: e1 = 0.5 %, e2 = 10 %. Errors used below: 0 (small), 5 (in band), 50 (large).
const SMALL: f64 = 0.0;
const BAND: f64 = 5.0;
const LARGE: f64 = 50.0;

/// Eq. 28-29 by hand. T_orig = 10, T_check = 1, slowdown 0.5, constant large error:
/// check 1 at t = 1: s_c = 1, T_new = 20, a = (10-1)/(20-1) = 9/19, b = (20·1 - 10·1)/19 = 10/19.
/// check 2 at t = 2: s_c = 2·9/19 + 10/19 = 28/19, T_new = 40,
///   a = (10 - 28/19)/(40-2) = (162/19)/38 = 81/361, b = (40·28/19 - 10·2)/38 = 370/361.
/// check 3 at t = 3: s_c = (243 + 370)/361 = 613/361, T_new = 80,
///   a = (10 - 613/361)/77 = 2997/27797, b = (80·613/361 - 30)/77 = 38210/27797.
#[test]
fn total_mode_large_error_matches_eqs_28_29_by_hand() {
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    let expected = [(9.0 / 19.0, 10.0 / 19.0), (81.0 / 361.0, 370.0 / 361.0), (2997.0 / 27797.0, 38210.0 / 27797.0)];
    let mut k = 0;
    for i in 0..=12 {
        let t = i as f64 * 0.25;
        let tick = sc.update(t, LARGE);
        assert_eq!(tick.checked, i > 0 && i % 4 == 0, "t = {t}");
        if tick.checked {
            let (a, b) = expected[k];
            k += 1;
            assert_close(sc.rate(), a, 1e-13);
            assert_close(sc.offset(), b, 1e-13);
            // The k-th check leaves the travel time at T_orig / slowdown^k.
            assert_close(sc.travel_time(), 10.0 / 0.5f64.powi(k as i32), 1e-13);
            // Travel time is (T_orig - b) / a.
            assert_close(sc.travel_time(), (10.0 - b) / a, 1e-13);
        }
    }
    assert_eq!(k, 3);
    // Between checks s follows the map: at t = 1.5, s = 9/19·1.5 + 10/19 = 23.5/19.
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    sc.update(0.0, LARGE);
    sc.update(1.0, LARGE);
    let tick = sc.update(1.5, LARGE);
    assert_close(tick.s, 23.5 / 19.0, 1e-14);
    assert_close(tick.rate, 9.0 / 19.0, 1e-14);
    assert_eq!(tick.rate_dot, 0.0);
    assert_eq!(tick.status, Status::Working);
}

/// The same run continued: check 4 gives T = 160 (a = (10 - s_c)/156 ≈ 0.0525, above min_rate
/// 0.05); check 5 would give a = (10 - s_c)/315 ≈ 0.026 < 0.05, so the rate is clamped to 0.05 and
/// T recomputed as 5 + (10 - s_c)/0.05. With the error still large every later check wants an even
/// slower rate and stays clamped, so the motion ends exactly at that T.
#[test]
fn total_mode_slowdown_until_min_rate_clamp_then_finishes() {
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    // Independent reference: s_c and the map by eqs. 24, 28, 29 with the clamp of the spec.
    let (mut a, mut b, mut t_old) = (1.0f64, 0.0f64, 10.0f64);
    let dt = 0.001;
    let mut end = f64::NAN;
    for i in 0..=200_000 {
        let t = i as f64 * dt;
        let tick = sc.update(t, LARGE);
        if tick.checked {
            let k = (t + 1e-9).floor();
            assert!((t - k).abs() < 1e-6, "check off the grid at t = {t}");
            let s_c = a * t + b;
            assert_close(tick.s, s_c, 1e-11);
            let mut t_new = t_old / 0.5;
            let raw = (10.0 - s_c) / (t_new - t);
            if k <= 4.0 {
                assert!(raw >= 0.05, "clamp active too early at check {k}: {raw}");
                assert_close(t_new, 10.0 * 2f64.powi(k as i32), 1e-14);
            }
            if k == 5.0 {
                assert!(raw < 0.05, "hand estimate: check 5 is clamped ({raw})");
            }
            a = raw.clamp(0.05, 4.0);
            if a != raw {
                t_new = t + (10.0 - s_c) / a;
            }
            b = (t_new * s_c - 10.0 * t) / (t_new - t);
            t_old = t_new;
            assert_close(sc.rate(), a, 1e-10);
            assert_close(sc.offset(), b, 1e-9);
            assert_close(sc.travel_time(), t_new, 1e-10);
            if k >= 5.0 {
                assert_eq!(sc.rate(), 0.05);
            }
        }
        if tick.status == Status::Finished {
            end = t;
            break;
        }
    }
    // Finished on the first tick at or after T (one tick of slack).
    assert!(end >= t_old - 1e-9 && end < t_old + dt + 1e-9, "finished at {end}, T = {t_old}");
    assert!(end < 10.0 / 0.05, "must end by T_orig/min_rate");
}

/// Error 0 < e1 in total mode: T_k = 10/1.05^k while the rate stays below max_rate. Worked out
/// check by check (a_k = (10 - s_c)/(T_k - k)): a ≈ 1.056, 1.124, 1.210, 1.327, 1.511, 1.896; at
/// check 7 s_c ≈ 9.1236 and T_7 = 10/1.05^7 ≈ 7.1068, so a = 0.8764/0.1068 ≈ 8.2 > 4 → a = 4 and
/// T = 7 + (10 - s_c)/4 ≈ 7.2191, where the motion ends.
/// First check by hand: a = (10-1)/(10/1.05 - 1) = 9.45/8.95 = 189/179, b = 1 - a = -10/179.
#[test]
fn total_mode_small_error_speeds_up_by_speedup_until_max_rate() {
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    let (mut a, mut b, mut t_old) = (1.0f64, 0.0f64, 10.0f64);
    let mut end = f64::NAN;
    for i in 0..=20_000 {
        let t = i as f64 * 0.001;
        let tick = sc.update(t, SMALL);
        if tick.checked {
            let k = t.round() as i32;
            if k == 1 {
                assert_close(sc.rate(), 189.0 / 179.0, 1e-14);
                assert_close(sc.offset(), -10.0 / 179.0, 1e-13);
            }
            let s_c = a * t + b;
            let mut t_new = t_old / 1.05;
            let raw = if t_new > t { (10.0 - s_c) / (t_new - t) } else { f64::INFINITY };
            if k <= 6 {
                assert!(raw <= 4.0, "check {k} clamped early");
                assert_close(sc.travel_time(), 10.0 / 1.05f64.powi(k), 1e-12);
            } else {
                assert_eq!(k, 7, "the motion ends before check 8");
                assert!(raw > 4.0);
                assert_eq!(sc.rate(), 4.0, "rate clamped to max_rate");
            }
            a = raw.min(4.0);
            if a != raw {
                t_new = t + (10.0 - s_c) / a;
            }
            b = s_c - a * t;
            t_old = t_new;
            assert_close(sc.travel_time(), t_new, 1e-11);
            assert_close(sc.offset(), b, 1e-11);
        }
        if tick.status == Status::Finished {
            end = t;
            break;
        }
    }
    assert_close(t_old, 7.219097126585696, 1e-9);
    assert!(end >= t_old - 1e-9 && end < t_old + 0.001 + 1e-9, "finished at {end}, T = {t_old}");
}

#[test]
fn error_in_band_changes_nothing() {
    for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.77), mode));
        for i in 0..=50 {
            let tick = sc.update(i as f64 * 0.1, BAND);
            assert_eq!(tick.rate, 1.0, "{mode:?}");
            assert_close(tick.s, i as f64 * 0.1, 1e-15);
        }
        assert_eq!(sc.travel_time(), 10.0);
        assert_eq!(sc.offset(), 0.0);
        // The band is [e1, e2): e = e1 is in it, e = e2 is not.
        let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.77), mode));
        sc.update(0.0, 0.5);
        assert!(sc.update(1.0, 0.5).checked);
        assert_eq!(sc.rate(), 1.0);
        assert!(sc.update(2.0, 10.0).checked);
        assert!(sc.rate() < 1.0, "{mode:?}: e = e2 must slow down");
    }
}

/// Remaining mode: a_new = c·a_old (1.05^k for small errors, 0.77^k for large ones), and
/// T_new - t_c = (T_old - t_c)/c.
#[test]
fn remaining_mode_multiplies_the_rate() {
    for (err, c) in [(SMALL, 1.05f64), (LARGE, 0.77)] {
        let mut sc = scaler(config(100.0, 1.0, semi(0.5, 10.0, 1.05, 0.77), Mode::Remaining));
        sc.update(0.0, err);
        let mut t_old = 100.0;
        for k in 1..=5 {
            let tick = sc.update(k as f64, err);
            assert!(tick.checked);
            assert_close(tick.rate, c.powi(k), 1e-13);
            let t_new = sc.travel_time();
            assert_close(t_new - k as f64, (t_old - k as f64) / c, 1e-12);
            t_old = t_new;
        }
    }
}

/// Absolute mode: a_new = c, whatever the rate before.
#[test]
fn absolute_mode_sets_the_rate_to_the_factor() {
    let mut sc = scaler(config(100.0, 1.0, semi(0.5, 10.0, 1.05, 0.77), Mode::Absolute));
    sc.update(0.0, SMALL);
    let seq = [(SMALL, 1.05), (SMALL, 1.05), (LARGE, 0.77), (BAND, 1.0), (LARGE, 0.77), (LARGE, 0.77), (SMALL, 1.05)];
    let mut s = 0.0;
    let mut rate = 1.0;
    for (k, &(err, c)) in seq.iter().enumerate() {
        let t = (k + 1) as f64;
        let tick = sc.update(t, err);
        s += rate; // one second at the previous rate
        assert!(tick.checked);
        assert_close(tick.s, s, 1e-12);
        assert_close(tick.rate, c, 1e-14);
        assert_close(sc.travel_time(), t + (100.0 - s) / c, 1e-12);
        rate = c;
    }
    // With Hyperbolic: e_ok = 2, e = 1 → c = 2; e = 8 → c = 0.25.
    let mut sc = scaler(config(100.0, 1.0, hyper(2.0, 0.1, 3.0), Mode::Absolute));
    sc.update(0.0, 0.0);
    sc.update(1.0, 1.0);
    assert_close(sc.rate(), 2.0, 1e-15);
    sc.update(2.0, 8.0);
    assert_close(sc.rate(), 0.25, 1e-15);
}

/// Rate clamp by hand. T_orig = 10, check at t = 1 (s_c = 1):
/// - speedup 100 in absolute mode wants a = 100 → a = max_rate = 4, T = 1 + 9/4 = 3.25, b = 1 - 4 = -3.
/// - total mode with speedup 100: T_new = 0.1 ≤ t_c counts as above max_rate → same numbers.
/// - slowdown 0.01 (total): a = 9/999 < 0.05 → a = 0.05, T = 1 + 9/0.05 = 181, b = 1 - 0.05 = 0.95.
#[test]
fn rate_clamp_recomputes_the_travel_time() {
    for mode in [Mode::Absolute, Mode::Total, Mode::Remaining] {
        let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 100.0, 0.01), mode));
        sc.update(0.0, SMALL);
        sc.update(1.0, SMALL);
        assert_eq!(sc.rate(), 4.0, "{mode:?}");
        assert_close(sc.travel_time(), 3.25, 1e-15);
        assert_close(sc.offset(), -3.0, 1e-15);
        let tick = sc.update(2.0, BAND);
        assert_close(tick.s, 5.0, 1e-15);

        let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 100.0, 0.01), mode));
        sc.update(0.0, LARGE);
        sc.update(1.0, LARGE);
        assert_eq!(sc.rate(), 0.05, "{mode:?}");
        assert_close(sc.travel_time(), 181.0, 1e-14);
        assert_close(sc.offset(), 0.95, 1e-14);
    }
    // Custom rate bounds: max_rate 1.5, min_rate 0.6.
    let cfg =
        ScalerConfig { min_rate: 0.6, max_rate: 1.5, ..config(10.0, 1.0, semi(0.5, 10.0, 3.0, 0.1), Mode::Absolute) };
    let mut sc = scaler(cfg);
    sc.update(0.0, SMALL);
    sc.update(1.0, SMALL);
    assert_eq!(sc.rate(), 1.5);
    assert_close(sc.travel_time(), 1.0 + 9.0 / 1.5, 1e-15);
    sc.update(2.0, LARGE);
    assert_eq!(sc.rate(), 0.6);
    assert_close(sc.travel_time(), 2.0 + 7.5 / 0.6, 1e-14);
}

/// Total mode near the end: T_check = 5, T_orig = 10, speedup 3 → T_new = 10/3 < t_c = 5 →
/// a = max_rate = 4, T = 5 + 5/4 = 6.25.
#[test]
fn total_mode_t_new_before_now_counts_as_max_rate() {
    let mut sc = scaler(config(10.0, 5.0, semi(0.5, 10.0, 3.0, 0.5), Mode::Total));
    sc.update(0.0, SMALL);
    assert!(sc.update(5.0, SMALL).checked);
    assert_eq!(sc.rate(), 4.0);
    assert_close(sc.travel_time(), 6.25, 1e-15);
    assert_eq!(sc.update(6.2, SMALL).status, Status::Working);
    let tick = sc.update(6.25, SMALL);
    assert_eq!(tick.status, Status::Finished);
    assert_eq!(tick.s, 10.0);
}

/// The initial check (t = 0) never shortens the motion: error 0 leaves T = T_orig and a = 1 in
/// every mode and policy; a large error lengthens it (total mode: T = 10/0.5 = 20, a = 10/20).
#[test]
fn initial_check_never_shortens() {
    for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        for policy in [semi(0.5, 10.0, 2.0, 0.5), hyper(1.0, 0.5, 3.0)] {
            let cfg = ScalerConfig { initial_check: true, ..config(10.0, 1.0, policy, mode) };
            let mut sc = scaler(cfg);
            let mut seen = 0.0;
            let tick = sc.update_with(0.0, |s_c| {
                seen = s_c;
                Measurement::error(0.0)
            });
            assert!(tick.checked, "{mode:?} {policy:?}: the initial check fires at the first update");
            assert_eq!(seen, 0.0);
            assert_eq!(tick.rate, 1.0);
            assert_eq!(sc.travel_time(), 10.0);
            // The next check is at T_check, not before.
            assert!(!sc.update(0.999, 0.0).checked);
            assert!(sc.update(1.0, 0.0).checked);
            assert!(sc.rate() > 1.0, "later checks may speed up");

            let mut sc = scaler(ScalerConfig { initial_check: true, ..config(10.0, 1.0, policy, mode) });
            let tick = sc.update(0.0, f64::NAN);
            assert!(tick.checked);
            assert_close(tick.rate, 0.5, 1e-15);
            assert_close(sc.travel_time(), 20.0, 1e-15);
        }
    }
    // Without the initial check the first update at t = 0 checks nothing.
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 2.0, 0.5), Mode::Total));
    assert!(!sc.update(0.0, LARGE).checked);
    assert_eq!(sc.rate(), 1.0);
}

/// A check at k·T_check computed in floating point fires: t accumulated as a sum of 0.001 steps
/// drifts from k·0.1 by ~1e-14, either side; the 1e-9 slack makes every 100th tick a check.
#[test]
fn check_fires_at_floating_point_multiples() {
    let mut sc = scaler(config(1000.0, 0.1, semi(0.5, 10.0, 1.05, 0.77), Mode::Total));
    let mut t = 0.0f64;
    let mut below = 0;
    for i in 0..=20_000u32 {
        if i > 0 {
            t += 0.001;
        }
        if i % 100 == 0 && t < (i / 100) as f64 * 0.1 {
            below += 1;
        }
        let tick = sc.update(t, BAND);
        assert_eq!(tick.checked, i > 0 && i % 100 == 0, "step {i}, t = {t:.17}");
    }
    assert!(below > 0, "the accumulated clock should fall below some k·0.1 (else this test proves little)");

    // t = k·0.05 computed as a product, with T_check = 0.05: every tick is a check.
    let mut sc = scaler(config(1000.0, 0.05, semi(0.5, 10.0, 1.05, 0.77), Mode::Total));
    sc.update(0.0, BAND);
    for k in 1..=5000 {
        assert!(sc.update(k as f64 * 0.05, BAND).checked, "k = {k}");
    }
    // Just short of a check instant (by 1e-7 ≫ 1e-9) does not fire; 1e-10 short does.
    let mut sc = scaler(config(1000.0, 0.1, semi(0.5, 10.0, 1.05, 0.77), Mode::Total));
    sc.update(0.0, BAND);
    assert!(!sc.update(0.1 - 1e-7, BAND).checked);
    assert!(sc.update(0.1 - 1e-10, BAND).checked);
    assert!(!sc.update(0.1, BAND).checked, "the same instant checks once");
    assert!(!sc.update(0.15, BAND).checked);
}

/// Check instants missed between two updates collapse into one check; the next one is the first
/// multiple of T_check after it.
#[test]
fn missed_checks_collapse() {
    let mut sc = scaler(config(10.0, 0.1, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    sc.update(0.0, LARGE);
    let mut calls = 0;
    let tick = sc.update_with(0.35, |_| {
        calls += 1;
        Measurement::error(LARGE)
    });
    assert!(tick.checked);
    assert_eq!(calls, 1);
    assert_close(sc.travel_time(), 20.0, 1e-15);
    assert!(!sc.update(0.39, LARGE).checked);
    assert!(sc.update(0.4, LARGE).checked);
    assert_close(sc.travel_time(), 40.0, 1e-15);
}

#[test]
fn hyperbolic_factor() {
    let p = hyper(2.0, 0.25, 4.0);
    assert_eq!(p.factor(0.0), 4.0, "e = 0 gives max_factor");
    assert_eq!(p.factor(2.0), 1.0, "e = e_ok gives 1");
    assert_eq!(p.factor(1.0), 2.0);
    assert_eq!(p.factor(4.0), 0.5);
    assert_eq!(p.factor(0.1), 4.0, "20 clamped to max_factor");
    assert_eq!(p.factor(1e300), 0.25, "large error gives min_factor");
    assert_eq!(p.factor(f64::MIN_POSITIVE), 4.0);
    for e in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(p.factor(e), 0.25, "non-finite error {e} gives the slowest factor");
    }
    // Through the scaler (absolute mode: the rate is the factor).
    for (e, want) in [(0.0, 4.0), (2.0, 1.0), (1e9, 0.25), (f64::NAN, 0.25), (f64::INFINITY, 0.25)] {
        let mut sc = scaler(config(100.0, 1.0, p, Mode::Absolute));
        sc.update(0.0, e);
        sc.update(1.0, e);
        assert_eq!(sc.rate(), want, "e = {e}");
    }
}

#[test]
fn non_finite_error_is_the_slowest_factor() {
    let p = semi(0.5, 10.0, 1.05, 0.77);
    for e in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(p.factor(e), 0.77);
        for mode in [Mode::Total, Mode::Remaining, Mode::Absolute] {
            let mut sc = scaler(config(10.0, 1.0, p, mode));
            sc.update(0.0, e);
            let tick = sc.update(1.0, e);
            assert!(tick.checked);
            assert!(tick.s.is_finite() && tick.rate.is_finite());
            // Total: T = 10/0.77, a = 9/(10/0.77 - 1). Remaining and absolute: a = 0.77.
            let want = if mode == Mode::Total { 9.0 / (10.0 / 0.77 - 1.0) } else { 0.77 };
            assert_close(tick.rate, want, 1e-14);
            assert!(sc.travel_time().is_finite());
        }
    }
    assert_eq!(p.factor(0.0), 1.05);
    assert_eq!(p.factor(0.5), 1.0);
    assert_eq!(p.factor(10.0), 0.77);
}

/// Rate ramp by hand. Absolute mode, slowdown 0.5, rate_slew 0.25, T_orig = 10, T_check = 1,
/// large error: at t = 1 the target becomes 0.5; the rate falls 1 → 0.5 over 2 s:
/// a(t) = 1 - 0.25(t-1), s(t) = 1 + (t-1) - 0.125(t-1)² on [1, 3]: a(2) = 0.75, s(2) = 1.875,
/// s(3) = 2.5; then s = 2.5 + 0.5(t-3) reaches 10 at t = 18 (the travel time after the check:
/// 1 + 2 + (9 - 1.5)/0.5 = 18).
#[test]
fn rate_slew_ramps_by_hand() {
    let cfg = ScalerConfig {
        rate: RateMode::Slew { rate: 0.25 },
        ..config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Absolute)
    };
    let mut sc = scaler(cfg);
    let dt = 0.001;
    let mut prev: Option<(f64, Tick)> = None;
    let mut end = f64::NAN;
    for i in 0..=30_000 {
        let t = i as f64 * dt;
        let tick = sc.update(t, LARGE);
        if i == 1000 {
            assert!(tick.checked);
            assert_close(sc.travel_time(), 18.0, 1e-12);
            assert_eq!(tick.rate, 1.0, "the rate does not jump at the check");
            assert_eq!(tick.rate_dot, -0.25);
        }
        if i == 2000 {
            assert_close(tick.rate, 0.75, 1e-9);
            assert_close(tick.s, 1.875, 1e-9);
            assert_close(sc.travel_time(), 18.0, 1e-9);
        }
        if i == 1500 {
            assert_close(tick.rate, 0.875, 1e-9);
            assert_close(tick.s, 1.0 + 0.5 - 0.125 * 0.25, 1e-9);
            assert_eq!(tick.rate_dot, -0.25);
        }
        if i == 3000 {
            assert_close(tick.rate, 0.5, 1e-9);
            assert_close(tick.s, 2.5, 1e-9);
        }
        if i > 3001 && tick.status == Status::Working {
            assert_close(tick.rate, 0.5, 1e-12); // the rate reaches its target and stays
            assert_eq!(tick.rate_dot, 0.0);
        }
        if let Some((t0, p)) = prev {
            if tick.status == Status::Working {
                assert!((tick.rate - p.rate).abs() <= 0.25 * (t - t0) + 1e-12, "|ȧ| ≤ rate_slew at t = {t}");
                assert!(tick.rate_dot.abs() <= 0.25);
            }
        }
        if tick.status == Status::Finished {
            end = t;
            break;
        }
        prev = Some((t, tick));
    }
    assert!((end - 18.0).abs() <= dt + 1e-9, "finished at {end}");

    // Upward ramp: speedup 2, slew 0.5 → the rate climbs 1 → 2 over 2 s and stops there.
    let cfg = ScalerConfig {
        rate: RateMode::Slew { rate: 0.5 },
        ..config(100.0, 1.0, semi(0.5, 10.0, 2.0, 0.5), Mode::Absolute)
    };
    let mut sc = scaler(cfg);
    for i in 0..=10_000 {
        let t = i as f64 * 0.001;
        let tick = sc.update(t, SMALL);
        if (1000..3000).contains(&i) {
            assert_close(tick.rate, 1.0 + 0.5 * (t - 1.0), 1e-9);
            assert_eq!(tick.rate_dot, 0.5);
        }
        if i >= 3001 {
            assert_close(tick.rate, 2.0, 1e-12);
            assert_eq!(tick.rate_dot, 0.0);
        }
        if i == 3000 {
            // s(3) = 1 + ∫₁³ (1 + 0.5(t-1)) dt = 1 + 2 + 1 = 4.
            assert_close(tick.s, 4.0, 1e-9);
        }
    }
}

/// Once s reaches T_orig: status Finished, s = T_orig, rate 0, no more checks.
#[test]
fn finished_holds_the_end() {
    let mut sc = scaler(config(2.0, 0.5, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    let mut calls = 0;
    for i in 0..=400 {
        let t = i as f64 * 0.01;
        let tick = sc.update_with(t, |_| {
            calls += 1;
            Measurement::error(BAND)
        });
        if t < 2.0 - 1e-9 {
            assert_eq!(tick.status, Status::Working, "t = {t}");
        } else {
            assert_eq!(tick.status, Status::Finished, "t = {t}");
            assert_eq!(tick.s, 2.0);
            assert_eq!(tick.rate, 0.0);
            assert_eq!(tick.rate_dot, 0.0);
            assert!(!tick.checked);
            assert!(sc.finished());
            assert_eq!(sc.rate(), 0.0);
        }
    }
    assert_eq!(calls, 3, "checks at 0.5, 1.0, 1.5 only");
    sc.reset();
    assert!(!sc.finished());
    assert_eq!(sc.s(), 0.0);
    assert_eq!(sc.rate(), 1.0);
    assert_eq!(sc.travel_time(), 2.0);
}

/// A measured replacement of s_c (nearest-point modification): T_orig = 10, check at t = 1 with
/// s_c replaced by 4, error in band (T_new = 10): a = (10-4)/(10-1) = 2/3,
/// b = (10·4 - 10·1)/9 = 10/3; s jumps to 4 at the check.
#[test]
fn measured_s_c_replaces_the_reference() {
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    sc.update(0.0, BAND);
    let tick = sc.update_with(1.0, |s_c| {
        assert_close(s_c, 1.0, 1e-15);
        Measurement { error: BAND, s_c: Some(4.0) }
    });
    assert_eq!(tick.s, 4.0);
    assert_close(tick.rate, 2.0 / 3.0, 1e-15);
    assert_close(sc.offset(), 10.0 / 3.0, 1e-15);
    assert_close(sc.update(2.5, BAND).s, 5.0, 1e-14);
    // A non-finite replacement is ignored; one past the end finishes the motion.
    let tick = sc.update_with(3.0, |_| Measurement { error: BAND, s_c: Some(f64::NAN) });
    assert_close(tick.s, 3.0 * 2.0 / 3.0 + 10.0 / 3.0, 1e-14);
    let tick = sc.update_with(4.0, |_| Measurement { error: BAND, s_c: Some(25.0) });
    assert_eq!(tick.s, 10.0);
    assert_eq!(tick.status, Status::Finished);
}

/// Clock backwards, NaN or infinite: ClockIgnored, nothing changes, no check, and the next valid
/// update continues from the last valid clock time.
#[test]
fn bad_clock_is_ignored() {
    let mut sc = scaler(config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.5), Mode::Total));
    sc.update(0.0, LARGE);
    let before = sc.update(0.9, LARGE);
    for t in [0.5, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.9 - 1e-12] {
        let tick = sc.update_with(t, |_| panic!("no check on an ignored clock"));
        assert_eq!(tick.status, Status::ClockIgnored, "t = {t}");
        assert!(!tick.checked);
        assert_eq!(tick.s, before.s);
        assert_eq!(tick.rate, before.rate);
        assert_eq!(sc.s(), before.s);
        assert_eq!(sc.travel_time(), 10.0);
        assert_eq!(sc.offset(), 0.0);
    }
    // The same clock time again is allowed (not earlier).
    assert_eq!(sc.update(0.9, LARGE).status, Status::Working);
    assert!(sc.update(1.0, LARGE).checked);
    assert_close(sc.rate(), 9.0 / 19.0, 1e-15);
}

#[test]
fn invalid_configs_name_the_field() {
    let good = config(10.0, 1.0, semi(0.5, 10.0, 1.05, 0.77), Mode::Total);
    assert!(TimeScaler::new(good).is_ok());
    let hgood = config(10.0, 1.0, hyper(1.0, 0.5, 2.0), Mode::Total);
    assert!(TimeScaler::new(hgood).is_ok());
    let cases: Vec<(ScalerConfig, &str)> = vec![
        (ScalerConfig { duration: 0.0, ..good }, "duration"),
        (ScalerConfig { duration: -1.0, ..good }, "duration"),
        (ScalerConfig { duration: f64::NAN, ..good }, "duration"),
        (ScalerConfig { duration: f64::INFINITY, ..good }, "duration"),
        (ScalerConfig { t_check: 0.0, ..good }, "t_check"),
        (ScalerConfig { t_check: f64::NAN, ..good }, "t_check"),
        (ScalerConfig { t_check: -0.1, ..good }, "t_check"),
        (ScalerConfig { policy: semi(-0.1, 10.0, 1.05, 0.77), ..good }, "e1"),
        (ScalerConfig { policy: semi(f64::NAN, 10.0, 1.05, 0.77), ..good }, "e1"),
        (ScalerConfig { policy: semi(0.5, 0.5, 1.05, 0.77), ..good }, "e2"),
        (ScalerConfig { policy: semi(0.5, 0.1, 1.05, 0.77), ..good }, "e2"),
        (ScalerConfig { policy: semi(0.5, f64::NAN, 1.05, 0.77), ..good }, "e2"),
        (ScalerConfig { policy: semi(0.5, 10.0, 0.99, 0.77), ..good }, "speedup"),
        (ScalerConfig { policy: semi(0.5, 10.0, f64::INFINITY, 0.77), ..good }, "speedup"),
        (ScalerConfig { policy: semi(0.5, 10.0, f64::NAN, 0.77), ..good }, "speedup"),
        (ScalerConfig { policy: semi(0.5, 10.0, 1.05, 1.01), ..good }, "slowdown"),
        (ScalerConfig { policy: semi(0.5, 10.0, 1.05, 0.0), ..good }, "slowdown"),
        (ScalerConfig { policy: semi(0.5, 10.0, 1.05, f64::NAN), ..good }, "slowdown"),
        (ScalerConfig { policy: hyper(0.0, 0.5, 2.0), ..good }, "e_ok"),
        (ScalerConfig { policy: hyper(f64::INFINITY, 0.5, 2.0), ..good }, "e_ok"),
        (ScalerConfig { policy: hyper(1.0, 0.0, 2.0), ..good }, "min_factor"),
        (ScalerConfig { policy: hyper(1.0, 1.5, 2.0), ..good }, "min_factor"),
        (ScalerConfig { policy: hyper(1.0, 0.5, 0.9), ..good }, "max_factor"),
        (ScalerConfig { policy: hyper(1.0, 0.5, f64::NAN), ..good }, "max_factor"),
        (ScalerConfig { min_rate: 0.0, ..good }, "min_rate"),
        (ScalerConfig { min_rate: 1.5, ..good }, "min_rate"),
        (ScalerConfig { min_rate: f64::NAN, ..good }, "min_rate"),
        (ScalerConfig { max_rate: 0.9, ..good }, "max_rate"),
        (ScalerConfig { max_rate: f64::INFINITY, ..good }, "max_rate"),
        (ScalerConfig { rate: RateMode::Slew { rate: 0.0 }, ..good }, "rate_slew"),
        (ScalerConfig { rate: RateMode::Slew { rate: f64::NAN }, ..good }, "rate_slew"),
        (ScalerConfig { rate: RateMode::Slew { rate: -1.0 }, ..good }, "rate_slew"),
    ];
    for (cfg, field) in cases {
        match TimeScaler::new(cfg) {
            Err(err @ Error::InvalidConfig { .. }) => {
                assert_eq!(err.field(), field, "{cfg:?}");
                assert!(err.to_string().contains(field), "message {err} names {field}");
                assert_eq!(err.code(), -2);
            }
            other => panic!("{cfg:?}: expected InvalidConfig {{ field: {field} }}, got {other:?}"),
        }
    }
    assert_eq!(Mode::parse("total"), Ok(Mode::Total));
    assert_eq!(Mode::parse("remaining"), Ok(Mode::Remaining));
    assert_eq!(Mode::parse("absolute"), Ok(Mode::Absolute));
    assert_eq!(Mode::parse("Total").unwrap_err().field(), "mode");
    for m in [Mode::Total, Mode::Remaining, Mode::Absolute] {
        assert_eq!(Mode::parse(m.name()), Ok(m));
    }
    assert_eq!(Mode::default(), Mode::Total);
    let d = ScalerConfig::new(3.0, 0.05, semi(0.5, 10.0, 1.05, 0.77));
    assert_eq!(
        (d.mode, d.initial_check, d.min_rate, d.max_rate, d.rate),
        (Mode::Total, false, 0.05, 4.0, RateMode::Jump)
    );
}
