//! Finite in, finite out, or a typed error: the dynamics and kinematics of the URDF robots and the
//! paper's robot under random finite inputs of every magnitude (1e-300 to 1e300, both signs, and
//! zero), URDF parameters and payloads of every magnitude too. Inputs within the documented bounds
//! (`trajscale::robot::MAX_*`) must give finite results; beyond them, an error naming the input.
//! Case count: `FUZZ_CASES` (default 64).

use proptest::prelude::*;
use trajscale::robot::multibody::{inverse_kinematics, IkOptions};
use trajscale::robot::{MAX_EFFORT, MAX_LENGTH, MAX_MASS, MAX_STATE};
use trajscale::{forward_dynamics, inverse_dynamics, Dynamics, Error, Multibody, PositioningTool};

const UR5: &str = include_str!("../../../python/trajscale/data/robots/ur5.urdf");
const TREE: &str = include_str!("../../../tests/data/urdf/tree.urdf");

fn config() -> ProptestConfig {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(64);
    ProptestConfig::with_cases(cases)
}

/// A finite number of any magnitude: `±10^e`, e in [-300, 300], or 0.
fn magnitude() -> impl Strategy<Value = f64> {
    prop_oneof![
        1 => Just(0.0),
        8 => (-300.0f64..300.0, any::<bool>()).prop_map(|(e, negative)| if negative { -(10f64.powf(e)) } else { 10f64.powf(e) }),
        2 => -10.0f64..10.0,
    ]
}

fn vector(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(magnitude(), n)
}

fn within(values: &[f64], max: f64) -> bool {
    values.iter().all(|v| v.abs() <= max)
}

/// A typed error names one of the inputs (or the result it made overflow).
fn names_an_input(err: &Error, inputs: &[&str]) -> bool {
    inputs.contains(&err.field())
}

fn check_dynamics<D: Dynamics + ?Sized>(model: &D, q: &[f64], dq: &[f64], x: &[f64]) -> Result<(), TestCaseError> {
    let n = model.dof();
    let bounded = within(q, MAX_STATE) && within(dq, MAX_STATE) && within(x, MAX_EFFORT);
    let mut out = vec![0.0; n];
    match inverse_dynamics(model, q, dq, x, &mut out) {
        Ok(()) => prop_assert!(out.iter().all(|v| v.is_finite()), "inverse dynamics gave {out:?}"),
        Err(e) => {
            prop_assert!(!bounded, "inputs within the bounds refused: {e}");
            prop_assert!(names_an_input(&e, &["q", "dq", "ddq", "tau"]), "{e}");
        }
    }
    match forward_dynamics(model, q, dq, x, &mut out) {
        Ok(()) => prop_assert!(out.iter().all(|v| v.is_finite()), "forward dynamics gave {out:?}"),
        Err(e) => prop_assert!(names_an_input(&e, &["q", "dq", "tau", "ddq", "mass_matrix"]), "{e}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn multibody_dynamics_are_finite_or_refused(q in vector(6), dq in vector(6), x in vector(6)) {
        let model = Multibody::from_urdf_str(UR5).unwrap();
        check_dynamics(&model, &q, &dq, &x)?;
        // The model's own checked methods agree.
        let mut tau = vec![0.0; 6];
        if model.inverse_dynamics(&q, &dq, &x, &mut tau).is_ok() {
            prop_assert!(tau.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn paper_robot_dynamics_are_finite_or_refused(q in vector(2), dq in vector(2), x in vector(2)) {
        check_dynamics(&PositioningTool::nominal(), &q, &dq, &x)?;
    }

    #[test]
    fn payloads_of_any_magnitude_are_finite_or_refused(mass in magnitude(), offset in vector(3), q in vector(6)) {
        let model = Multibody::from_urdf_str(UR5).unwrap();
        let frame = model.frame("tool0").unwrap();
        let offset = [offset[0], offset[1], offset[2]];
        match model.with_payload(mass, frame, offset) {
            Ok(loaded) => {
                prop_assert!(mass >= 0.0 && mass <= MAX_MASS && within(&offset, MAX_LENGTH));
                let q: Vec<f64> = q.iter().map(|v| v.clamp(-MAX_STATE, MAX_STATE)).collect();
                check_dynamics(&loaded, &q, &[0.0; 6], &[0.0; 6])?;
                let mut g = vec![0.0; 6];
                loaded.gravity(&q, &mut g);
                prop_assert!(g.iter().all(|v| v.is_finite()), "gravity {g:?}");
            }
            Err(e) => prop_assert!(e.field().starts_with("payload"), "{e}"),
        }
        let _ = PositioningTool::nominal().with_payload(mass).map(|tool| {
            let mut g = [0.0; 2];
            tool.gravity(&[0.1, 0.2], &mut g);
            assert!(g.iter().all(|v| v.is_finite()), "paper robot gravity {g:?} for payload {mass}");
        });
    }

    #[test]
    fn urdf_parameters_of_any_magnitude_are_finite_or_refused(mass in magnitude(), inertia in magnitude(), length in magnitude(), q in -3.0f64..3.0) {
        // The carriage's inertial (a moving body): its mass, an inertia entry, its origin.
        let xml = TREE
            .replace("mass value=\"2.0\"", &format!("mass value=\"{:e}\"", mass.abs()))
            .replace("ixx=\"0.02\"", &format!("ixx=\"{:e}\"", inertia.abs()))
            .replace("xyz=\"0.01 -0.02 0.05\"", &format!("xyz=\"{length:e} -0.02 0.05\""));
        match Multibody::from_urdf_str(&xml) {
            Ok(model) => {
                let n = model.dof();
                check_dynamics(&model, &vec![q; n], &vec![1.0; n], &vec![1.0; n])?;
                let mut p = [0.0; 3];
                let frame = model.frame(model.frame_names().last().unwrap()).unwrap();
                model.frame_position(&vec![q; n], frame, [0.0; 3], &mut p);
                prop_assert!(p.iter().all(|v| v.is_finite()), "frame position {p:?}");
            }
            // A refusal names the URDF (and its message the link or joint).
            Err(e) => prop_assert!(e.field().starts_with("urdf"), "{e}"),
        }
    }

    #[test]
    fn kinematics_are_finite_within_the_bounds(q in vector(6), target in vector(3)) {
        let model = Multibody::from_urdf_str(UR5).unwrap();
        let frame = model.frame("tool0").unwrap();
        let q: Vec<f64> = q.iter().map(|v| v.clamp(-MAX_STATE, MAX_STATE)).collect();
        let (mut p, mut jac) = ([0.0; 3], vec![0.0; 18]);
        model.frame_position(&q, frame, [0.1, 0.0, 0.0], &mut p);
        model.frame_jacobian(&q, frame, [0.1, 0.0, 0.0], &mut jac);
        prop_assert!(p.iter().chain(&jac).all(|v| v.is_finite()), "{p:?} {jac:?}");
        let options = IkOptions { max_iterations: 20, ..IkOptions::default() };
        match inverse_kinematics(&model, frame, [0.0; 3], [target[0], target[1], target[2]], &[0.0; 6], &options) {
            Ok(solution) => prop_assert!(solution.iter().all(|v| v.is_finite())),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
