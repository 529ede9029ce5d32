//! Issue 8 in the algorithm layer: sizes are bounded, extreme but finite inputs are refused at
//! construction or give finite outputs, and a scaler's state can be saved and resumed exactly.

use trajscale::{
    distance, Boundary, Error, ErrorMetric, JointSpace, NearestConfig, NearestGrid, Path, PiecewisePath, Policy,
    RateMode, Reference, ScalerConfig, ScalerState, TaskMap, TimeScaler, TrackingScaler, MAX_GRID_VALUES,
};

fn field<T: std::fmt::Debug>(result: trajscale::Result<T>) -> &'static str {
    result.expect_err("an error").field()
}

const POLICY: Policy = Policy::SemiConstant { e1: 0.5, e2: 10.0, speedup: 1.05, slowdown: 0.77 };

#[test]
fn nearest_samples_are_bounded_by_the_documented_limit() {
    let config = |samples| NearestConfig { samples, ..NearestConfig::default() };
    assert!(config(NearestConfig::MAX_SAMPLES).validate().is_ok());
    assert_eq!(field(config(NearestConfig::MAX_SAMPLES + 1).validate()), "samples");
    assert_eq!(field(config(usize::MAX).validate()), "samples");
    assert_eq!(field(config(1).validate()), "samples");
}

#[test]
fn a_nearest_grid_too_large_to_hold_is_an_error_not_an_abort() {
    let never = |_: f64, _: &mut [f64]| unreachable!("nothing is sampled");
    assert_eq!(field(NearestGrid::build(1.0, 1000, usize::MAX / 10, never)), "samples"); // overflows
    assert_eq!(field(NearestGrid::build(1.0, 1 << 20, MAX_GRID_VALUES, never)), "samples");
    assert_eq!(field(NearestGrid::build(1.0, 1, 2, never)), "samples");
}

#[test]
fn paths_whose_derivatives_overflow_are_refused_naming_their_times() {
    assert_eq!(field(PiecewisePath::quintic(&[-1e308], &[1e308], 1.0)), "duration");
    assert_eq!(field(PiecewisePath::quintic(&[0.0], &[1.0], 1e-300)), "duration"); // ddq ~ 1e600
    assert_eq!(field(PiecewisePath::spline(&[0.0, 1e-320, 2e-320], &[0.0, 1.0, 0.0], 1, Boundary::Clamped)), "times");
    let span = PiecewisePath::sampled(&[-1e308, 1e308], &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], 1);
    assert_eq!(field(span), "s"); // the span 2e308 is not a float
    let vanishing = PiecewisePath::sampled(&[1e20, 1e20 + 1e4], &[0.0; 2], &[0.0; 2], &[0.0; 2], 1);
    assert!(vanishing.is_ok(), "a representable step is kept");
    // The largest values that pass evaluate finitely everywhere.
    let path = PiecewisePath::quintic(&[0.0], &[1e305], 1.0).unwrap();
    let (mut q, mut dq, mut ddq) = ([0.0], [0.0], [0.0]);
    for k in 0..=1000 {
        path.eval(k as f64 / 1000.0, &mut q, &mut dq, &mut ddq);
        assert!(q[0].is_finite() && dq[0].is_finite() && ddq[0].is_finite());
    }
}

#[test]
fn a_path_rebuilt_from_its_parts_evaluates_bit_for_bit() {
    let times = [0.0, 0.3, 1.1, 2.0];
    let points = [0.0, 1.0, 0.4, -0.2, 0.9, 0.1, 1.0, 0.5];
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Natural).unwrap();
    let copy = PiecewisePath::from_parts(2, path.knots().to_vec(), path.coefficients().to_vec()).unwrap();
    assert_eq!(copy, path);
    assert_eq!(field(PiecewisePath::from_parts(2, vec![0.5, 1.0], vec![[0.0; 6]; 2])), "knots");
    assert_eq!(field(PiecewisePath::from_parts(2, vec![0.0, 1.0], vec![[0.0; 6]; 3])), "coefficients");
    assert_eq!(field(PiecewisePath::from_parts(1, vec![0.0, 1.0], vec![[f64::NAN; 6]])), "coefficients");
}

#[test]
fn a_scaler_resumed_from_its_state_continues_exactly() {
    let cfg = ScalerConfig { rate: RateMode::Slew { rate: 1.5 }, ..ScalerConfig::new(4.0, 0.05, POLICY) };
    let error = |k: usize| 12.0 * ((k as f64) * 0.013).sin().abs();
    let mut original = TimeScaler::new(cfg).unwrap();
    for k in 0..700 {
        original.update(k as f64 * 1e-3, error(k));
    }
    let mut resumed = TimeScaler::from_state(cfg, original.state()).unwrap();
    for k in 700..5000 {
        let t = k as f64 * 1e-3;
        assert_eq!(resumed.update(t, error(k)), original.update(t, error(k)));
    }
    assert_eq!(resumed.state(), original.state());
}

#[test]
fn a_resumed_state_out_of_range_is_refused() {
    let cfg = ScalerConfig::new(2.0, 0.05, POLICY);
    let good = TimeScaler::new(cfg).unwrap().state();
    let bad = [
        ("rate", ScalerState { rate: 0.0, ..good.clone() }),
        ("target", ScalerState { target: 100.0, ..good.clone() }),
        ("s", ScalerState { s: 3.0, ..good.clone() }),
        ("state", ScalerState { offset: f64::NAN, ..good.clone() }),
    ];
    for (name, state) in bad {
        assert_eq!(field(TimeScaler::from_state(cfg, state)), name);
    }
}

#[test]
fn a_slowest_travel_time_beyond_floats_is_refused_naming_min_rate() {
    let cfg = ScalerConfig { min_rate: 1e-10, ..ScalerConfig::new(1e300, 1.0, POLICY) };
    assert_eq!(field(TimeScaler::new(cfg)), "min_rate");
}

#[derive(Debug)]
struct Nothing;

impl TaskMap for Nothing {
    fn dof(&self) -> usize {
        1
    }
    fn dim(&self) -> usize {
        0
    }
    fn point(&self, _: &[f64], _: &mut [f64]) {}
}

#[test]
fn a_task_map_of_dimension_zero_is_refused() {
    let path = PiecewisePath::quintic(&[0.0], &[1.0], 1.0).unwrap();
    let scaler = TimeScaler::new(ScalerConfig::new(1.0, 0.05, POLICY)).unwrap();
    let metric = ErrorMetric::new(Nothing, 1.0).unwrap();
    assert_eq!(field(TrackingScaler::new(path, scaler, metric, None)), "dim");
}

#[test]
fn a_reference_that_overflows_is_an_error_never_handed_out() {
    // |θ''| reaches ~5.8e305 on this quintic; at a rate of 1e3 the acceleration reference is ~1e312.
    let path = PiecewisePath::quintic(&[0.0], &[1e305], 1.0).unwrap();
    let policy = Policy::SemiConstant { e1: 1e9, e2: 2e9, speedup: 1e3, slowdown: 0.5 };
    let cfg = ScalerConfig { max_rate: 1e3, ..ScalerConfig::new(1.0, 0.01, policy) };
    let metric = ErrorMetric::new(JointSpace { dof: 1 }, 1e300).unwrap(); // errors stay small: full speed
    let mut tracking = TrackingScaler::new(path, TimeScaler::new(cfg).unwrap(), metric, None).unwrap();
    let mut out = Reference::new(1);
    let mut q = [0.0];
    let mut failure = None;
    for k in 0..100 {
        match tracking.update(k as f64 * 1e-3, &q, &mut out) {
            Ok(_) => {
                assert!(out.q[0].is_finite() && out.dq[0].is_finite() && out.ddq[0].is_finite());
                q = [out.q[0]];
            }
            Err(err) => {
                failure = Some(err);
                break;
            }
        }
    }
    assert!(matches!(failure, Some(Error::NonFinite { field: "ddq_ref", .. })), "{failure:?}");
    assert!(tracking.path().duration() == 1.0);
}

#[test]
fn distances_of_extreme_points_neither_overflow_nor_underflow() {
    // 3-4-5 triangles at the ends of the float range: the squares alone would be inf or 0.
    for scale in [1e300, 1e-300, 1.0, 1e-160] {
        let d = distance(&[3.0 * scale, 0.0], &[0.0, 4.0 * scale]);
        assert!((d / (5.0 * scale) - 1.0).abs() < 1e-15, "{scale}: {d}");
    }
    assert_eq!(distance(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
    assert!(distance(&[f64::NAN], &[0.0]).is_nan());
    assert_eq!(distance(&[f64::INFINITY], &[0.0]), f64::INFINITY);
}
