//! Poses of a frame: the 6 × dof Jacobian against finite differences of the frame pose, the 6-D
//! inverse kinematics on random reachable poses (6 and 7 joints) to 1e-9 m / 1e-9 rad, the seed's
//! branch kept along a path, typed errors naming the waypoint, the pose error's two parts, and
//! angular speed caps never exceeded. (Agreement with Pinocchio: tests/python/test_poses.py.)

use crate::alloc_counter::allocations_in;

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajscale::robot::multibody::{
    circle, circle_turning, pose_inverse_kinematics, pose_path, quaternion_from_rotation, rotation_angle,
    rotation_from_quaternion, CartesianSamples, FramePoseMap, FrameRotation, IkOptions, PoseCombine,
};
use trajscale::{
    Dynamics, ErrorMetric, FramePoint, Governed, Multibody, Path, Policy, RateLimits, RateMode, Reference,
    ScalerConfig, SpeedCaps, TaskMap, TimeScaler, TrackingScaler,
};

const UR5: &str = include_str!("../../../python/trajscale/data/robots/ur5.urdf");
const PANDA: &str = include_str!("../../../python/trajscale/data/robots/panda.urdf");
const IIWA: &str = include_str!("../../../python/trajscale/data/robots/iiwa.urdf");
const TREE: &str = include_str!("../../../tests/data/urdf/tree.urdf");
/// Two arms on a torso, each gripper's second finger a mimic joint of its first.
const DUAL_ARM: &str = include_str!("../../../tests/data/urdf/dual_arm.urdf");

/// The robot, its tool frame.
fn robot(urdf: &str, tool: &str) -> (Multibody, trajscale::FrameId) {
    let model = Multibody::from_urdf_str(urdf).unwrap();
    let frame = model.frame(tool).unwrap();
    (model, frame)
}

/// Random joint positions within the limits (continuous ones within ±3).
fn random_q(model: &Multibody, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let (lower, upper) = model.position_limits();
    (0..model.dof()).map(|k| rng.random_range(lower[k].max(-3.0)..upper[k].min(3.0))).collect()
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn pose_jacobian_is_the_derivative_of_the_frame_pose() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let robots = [
        (UR5, "tool0"),
        (PANDA, "panda_hand_tcp"),
        (IIWA, "lbr_iiwa_link_7"),
        (TREE, "tool"),
        (DUAL_ARM, "left_finger_b"),
    ];
    for (urdf, tool) in robots {
        let (model, frame) = robot(urdf, tool);
        let n = model.dof();
        for _ in 0..20 {
            let q = random_q(&model, &mut rng);
            let offset = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
            let mut jac = vec![0.0; 6 * n];
            model.frame_pose_jacobian(&q, frame, offset, &mut jac);
            let mut linear = vec![0.0; 3 * n];
            model.frame_jacobian(&q, frame, offset, &mut linear);
            assert!(jac[..3 * n].iter().zip(&linear).all(|(a, b)| (a - b).abs() < 1e-12));
            let pose = model.frame_pose(&q, frame, offset);
            let mut p = [0.0; 3];
            model.frame_position(&q, frame, offset, &mut p);
            assert!(norm(&[p[0] - pose.position[0], p[1] - pose.position[1], p[2] - pose.position[2]]) < 1e-15);
            for k in 0..n {
                // Central differences: v = dp/dq_k, ω̂ = dR/dq_k · Rᵀ.
                let h = 1e-6;
                let (mut qa, mut qb) = (q.clone(), q.clone());
                qa[k] -= h;
                qb[k] += h;
                let (a, b) = (model.frame_pose(&qa, frame, offset), model.frame_pose(&qb, frame, offset));
                for r in 0..3 {
                    let v = (b.position[r] - a.position[r]) / (2.0 * h);
                    assert!((v - jac[r * n + k]).abs() < 1e-7, "{tool} v[{r}] joint {k}");
                }
                let dr = |i: usize, j: usize| (b.rotation[i][j] - a.rotation[i][j]) / (2.0 * h);
                let skew = |i: usize, j: usize| (0..3).map(|m| dr(i, m) * pose.rotation[j][m]).sum::<f64>();
                let w = [skew(2, 1), skew(0, 2), skew(1, 0)];
                for r in 0..3 {
                    assert!((w[r] - jac[(r + 3) * n + k]).abs() < 1e-7, "{tool} ω[{r}] joint {k}");
                }
            }
        }
    }
}

#[test]
fn pose_kinematics_allocates_nothing() {
    let (model, frame) = robot(PANDA, "panda_hand_tcp");
    let map = FramePoseMap::new(Arc::new(model.clone()), "panda_hand_tcp", [0.0; 3], 0.05, PoseCombine::Norm).unwrap();
    let (q, mut jac, mut p, mut p2) = ([0.1; 7], [0.0; 42], [0.0; 12], [0.0; 12]);
    let count = allocations_in(|| {
        for _ in 0..100 {
            std::hint::black_box(model.frame_pose(&q, frame, [0.0; 3]));
            model.frame_pose_jacobian(&q, frame, [0.0; 3], &mut jac);
            map.point(&q, &mut p);
            map.point(&[0.2; 7], &mut p2);
            std::hint::black_box(map.distance(&p, &p2));
        }
    });
    assert_eq!(count, 0);
}

/// Random reachable poses (the pose at a random joint state) solved from a seed nearby: the
/// solved pose matches to 1e-9 m and 1e-9 rad, within the joint limits.
#[test]
fn pose_ik_reaches_random_reachable_poses_for_6_and_7_joints() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (urdf, tool) in [(UR5, "tool0"), (PANDA, "panda_hand_tcp"), (IIWA, "lbr_iiwa_link_7")] {
        let (model, frame) = robot(urdf, tool);
        let (lower, upper) = model.position_limits();
        let mut solved = 0;
        for _ in 0..40 {
            let q_true = random_q(&model, &mut rng);
            let target = model.frame_pose(&q_true, frame, [0.0; 3]);
            let seed: Vec<f64> = q_true.iter().map(|v| v + rng.random_range(-0.3..0.3)).collect();
            let options = IkOptions { tolerance: 1e-11, angle_tolerance: 1e-11, ..IkOptions::default() };
            let Ok(q) =
                pose_inverse_kinematics(&model, frame, [0.0; 3], target.position, target.rotation, &seed, &options)
            else {
                // A random state may be near a singularity; those are reported, not solved.
                continue;
            };
            solved += 1;
            let got = model.frame_pose(&q, frame, [0.0; 3]);
            let d: Vec<f64> = (0..3).map(|k| got.position[k] - target.position[k]).collect();
            assert!(norm(&d) < 1e-9, "{tool}: {:e} m", norm(&d));
            assert!(rotation_angle(&got.rotation, &target.rotation) < 1e-9, "{tool}");
            assert!(q.iter().enumerate().all(|(k, v)| *v >= lower[k] && *v <= upper[k]));
        }
        assert!(solved >= 36, "{tool}: only {solved} of 40 solved");
    }
}

/// The inverse kinematics sizes its buffers once per target: the allocations of a pose path do
/// not grow with the iterations (the redundant Panda on a few samples of a circle, its
/// null-space pull toward the seed cut at 30 iterations or left to settle).
#[test]
fn pose_paths_allocate_per_sample_not_per_iteration() {
    let (model, frame) = robot(PANDA, "panda_hand_tcp");
    let seed = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let start = model.frame_pose(&seed, frame, [0.0; 3]);
    let centre = [start.position[0] - 0.1, start.position[1], start.position[2]];
    let samples = circle(centre, 0.1, [0.0, 0.0, 1.0], 3.0, 9).unwrap().with_orientation(start.quaternion()).unwrap();
    let allocations = |max_iterations| {
        let options = IkOptions { max_iterations, ..IkOptions::default() };
        allocations_in(|| {
            let path = pose_path(&model, frame, [0.0; 3], &samples, &seed, &options);
            assert!(path.is_ok());
            std::hint::black_box(path).ok();
        })
    };
    assert_eq!(allocations(60), allocations(400));
}

#[test]
fn pose_ik_errors_name_what_is_wrong() {
    let (model, frame) = robot(UR5, "tool0");
    let options = IkOptions::default();
    let q0 = [0.3, -1.2, 1.5, -1.9, -1.6, 0.4];
    let pose = model.frame_pose(&q0, frame, [0.0; 3]);
    let err =
        pose_inverse_kinematics(&model, frame, [0.0; 3], [3.0, 0.0, 0.5], pose.rotation, &q0, &options).unwrap_err();
    assert_eq!(err.field(), "target");
    assert!(err.to_string().contains("out of reach"), "{err}");
    // The wrist singularity of a UR5 (wrist 2 at 0: wrist 1 and wrist 3 aligned).
    let singular = [0.3, -1.2, 1.5, -1.9, 0.0, 0.4];
    let pose = model.frame_pose(&singular, frame, [0.0; 3]);
    let seed = [0.32, -1.18, 1.52, -1.88, 0.0, 0.42];
    let err =
        pose_inverse_kinematics(&model, frame, [0.0; 3], pose.position, pose.rotation, &seed, &options).unwrap_err();
    assert!(err.to_string().contains("singular"), "{err}");
    let bad = IkOptions { orientation_weight: 0.0, ..options };
    let err = pose_inverse_kinematics(&model, frame, [0.0; 3], pose.position, pose.rotation, &q0, &bad).unwrap_err();
    assert_eq!(err.field(), "ik.orientation_weight");
}

/// A circle with the tool held at the seed's orientation: every knot reaches its pose, the
/// joints move continuously (the seed's branch: no joint leaves the seed's side), and the closed
/// circle brings the redundant arm back to its start posture (the null-space pull).
#[test]
fn pose_paths_keep_the_seed_branch_and_posture() {
    for (urdf, tool, seed) in [
        (UR5, "tool0", vec![0.0, -1.2, 1.5, -1.9, -1.6, 0.0]),
        (PANDA, "panda_hand_tcp", vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]),
    ] {
        let (model, frame) = robot(urdf, tool);
        let start = model.frame_pose(&seed, frame, [0.0; 3]);
        // The circle starts on its centre's x axis: at the seed's tool point.
        let centre = [start.position[0] - 0.1, start.position[1], start.position[2]];
        let samples =
            circle(centre, 0.1, [0.0, 0.0, 1.0], 3.0, 301).unwrap().with_orientation(start.quaternion()).unwrap();
        let path = pose_path(&model, frame, [0.0; 3], &samples, &seed, &IkOptions::default()).unwrap();
        let n = model.dof();
        let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut previous = seed.clone();
        for (t, p) in samples.times.iter().zip(&samples.points) {
            path.eval(*t, &mut q, &mut dq, &mut ddq);
            let got = model.frame_pose(&q, frame, [0.0; 3]);
            let d: Vec<f64> = (0..3).map(|k| got.position[k] - p[k]).collect();
            assert!(norm(&d) < 1e-9, "{tool}");
            assert!(rotation_angle(&got.rotation, &start.rotation) < 1e-9, "{tool}");
            let step = q.iter().zip(&previous).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(step < 0.05, "{tool}: a joint jumps {step} rad between knots");
            // The elbow stays on the seed's side.
            let elbow = if n == 6 { 2 } else { 3 };
            assert!(q[elbow] * seed[elbow] > 0.0);
            previous.copy_from_slice(&q);
        }
        path.eval(3.0, &mut q, &mut dq, &mut ddq);
        let back = q.iter().zip(&seed).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(back < 1e-6, "{tool}: ends {back} rad from its start posture");
    }
}

#[test]
fn pose_path_errors_name_the_waypoint() {
    let (model, frame) = robot(UR5, "tool0");
    let seed = [0.0, -1.2, 1.5, -1.9, -1.6, 0.0];
    let start = model.frame_pose(&seed, frame, [0.0; 3]);
    let centre = [start.position[0], start.position[1] - 0.1, start.position[2]];
    let good = circle(centre, 0.1, [0.0, 0.0, 1.0], 3.0, 101).unwrap().with_orientation(start.quaternion()).unwrap();
    let mut far = good.clone();
    far.points[9] = [3.0, 0.0, 0.5];
    let err = pose_path(&model, frame, [0.0; 3], &far, &seed, &IkOptions::default()).unwrap_err();
    assert_eq!(err.field(), "path.points");
    assert!(err.to_string().contains("point 9 ") && err.to_string().contains("out of reach"), "{err}");
    // The tool flipped over at one sample: reachable, but only on another branch of the wrist.
    let mut flipped = good.clone();
    let r = rotation_from_quaternion("q", start.quaternion()).unwrap();
    let flip = [[r[0][0], -r[0][1], -r[0][2]], [r[1][0], -r[1][1], -r[1][2]], [r[2][0], -r[2][1], -r[2][2]]];
    flipped.orientations.as_mut().unwrap()[30] = quaternion_from_rotation(&flip);
    let err = pose_path(&model, frame, [0.0; 3], &flipped, &seed, &IkOptions::default()).unwrap_err();
    assert!(err.to_string().contains("point 30 "), "{err}");
    // A path through the wrist singularity.
    let singular = [0.0, -1.2, 1.5, -1.9, 0.0, 0.0];
    let pose = model.frame_pose(&singular, frame, [0.0; 3]);
    let through = CartesianSamples {
        times: vec![0.0, 1.0],
        points: vec![pose.position; 2],
        orientations: Some(vec![pose.quaternion(); 2]),
    };
    let near = [0.02, -1.18, 1.52, -1.88, 0.0, 0.02];
    let err = pose_path(&model, frame, [0.0; 3], &through, &near, &IkOptions::default()).unwrap_err();
    assert!(err.to_string().contains("point 0 ") && err.to_string().contains("singular"), "{err}");
}

/// A map that remembers its last two joint vectors gives the map's own points, bit for bit, and
/// maps a vector asked for again (the error's and the trace's tool point of one tick) only once.
#[test]
fn a_remembered_tool_map_maps_each_tick_once_and_changes_nothing() {
    let model = Arc::new(Multibody::from_urdf_str(PANDA).unwrap());
    let tool = FramePoint::new(model, "panda_hand_tcp", [0.0, 0.0, 0.01]).unwrap();
    let calls = std::cell::Cell::new(0);
    let counted = trajscale::FnMap {
        dof: 7,
        dim: 3,
        point: |q: &[f64], out: &mut [f64]| {
            calls.set(calls.get() + 1);
            tool.point(q, out)
        },
    };
    let remembered = trajscale::Remembered::new(counted);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut got, mut want) = ([0.0; 3], [0.0; 3]);
    for tick in 0..50 {
        // A tick asks for the measured and the reference positions, then both again.
        let (q, q_ref): (Vec<f64>, Vec<f64>) = (
            (0..7).map(|_| rng.random_range(-1.0..1.0)).collect(),
            (0..7).map(|_| rng.random_range(-1.0..1.0)).collect(),
        );
        for v in [&q, &q_ref, &q, &q_ref] {
            remembered.point(v, &mut got);
            tool.point(v, &mut want);
            assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits));
        }
        assert_eq!(calls.get(), 2 * (tick + 1));
    }
    // A vector asked for after two others is mapped again.
    let q = [0.1; 7];
    remembered.point(&q, &mut got);
    remembered.point(&[0.2; 7], &mut got);
    remembered.point(&[0.3; 7], &mut got);
    remembered.point(&q, &mut got);
    assert_eq!(calls.get(), 104);
}

/// A tilt of the tool about its own tool point: the point error sees nothing, the pose error
/// sees the angle times `L` (and under `Larger`, the larger of the two parts).
#[test]
fn a_tilt_about_the_tool_point_is_seen_by_the_pose_error_only() {
    // The UR5's last joint turns the tool frame about its own z axis through the tool point.
    let model = Arc::new(Multibody::from_urdf_str(UR5).unwrap());
    let q = [0.3, -1.2, 1.5, -1.9, -1.6, 0.4];
    let mut tilted = q;
    tilted[5] += 0.01;
    let point = ErrorMetric::new(FramePoint::new(model.clone(), "tool0", [0.0; 3]).unwrap(), 0.001).unwrap();
    let l = 0.1; // 1 rad counts as 0.1 m
    let pose =
        ErrorMetric::new(FramePoseMap::new(model.clone(), "tool0", [0.0; 3], l, PoseCombine::Norm).unwrap(), 0.001)
            .unwrap();
    let (mut a, mut b) = ([0.0; 3], [0.0; 3]);
    point.map().point(&q, &mut a);
    point.map().point(&tilted, &mut b);
    assert!(point.percent(&a, &b) < 1e-9);
    let (mut a, mut b) = ([0.0; 12], [0.0; 12]);
    pose.map().point(&q, &mut a);
    pose.map().point(&tilted, &mut b);
    // 0.01 rad × 0.1 m/rad = 1 mm = 100 % of 1 mm.
    assert!((pose.percent(&a, &b) - 100.0).abs() < 1e-6, "{}", pose.percent(&a, &b));
    let larger = FramePoseMap::new(model, "tool0", [0.0; 3], l, PoseCombine::Larger).unwrap();
    let (position, angle) = larger.errors(&a, &b);
    assert!(position < 1e-12 && (angle - 0.01).abs() < 1e-12);
    assert!((larger.distance(&a, &b) - 0.001).abs() < 1e-12);
    let nan = [f64::NAN; 12];
    assert!(larger.distance(&a, &nan).is_nan());
}

/// With an angular speed cap, the reference's angular speed from successive frame rotations
/// never exceeds it, for random caps on a circle whose tool turns with it.
#[test]
fn angular_speed_caps_are_never_exceeded() {
    let (model, frame) = robot(UR5, "tool0");
    // Wrist 3 turns the tool once with the circle: start it where a turn stays in its limits.
    let seed = vec![0.0, -1.2, 1.5, -1.9, -1.6, 3.0];
    let start = model.frame_pose(&seed, frame, [0.0; 3]);
    let centre = [start.position[0] - 0.1, start.position[1], start.position[2]];
    let samples = circle_turning(centre, 0.1, [0.0, 0.0, 1.0], 2.0, 201, start.quaternion()).unwrap();
    let path = pose_path(&model, frame, [0.0; 3], &samples, &seed, &IkOptions::default()).unwrap();
    let model = Arc::new(model);
    let rotation = FrameRotation::new(model.clone(), "tool0").unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..8 {
        // The circle turns by 2π in 2 s: the nominal peak is about 5.9 rad/s.
        let w_max = rng.random_range(0.5..4.0);
        let caps = SpeedCaps::tool_angular_speed(&path, &rotation, w_max, 400).unwrap();
        // Tracked exactly: the scaler speeds up to its largest rate, and the cap must hold it back.
        let policy = Policy::SemiConstant { e1: 1.0, e2: 2.0, speedup: 1.2, slowdown: 0.8 };
        let config = ScalerConfig {
            rate: RateMode::Governed(RateLimits { rate_accel: 5.0, rate_jerk: 50.0 }),
            ..ScalerConfig::new(path.duration(), 0.05, policy)
        };
        let scaler = TimeScaler::new(config).unwrap();
        let map = FramePoint::new(model.clone(), "tool0", [0.0; 3]).unwrap();
        let mut tracker =
            TrackingScaler::new(path.clone(), scaler, ErrorMetric::new(map, 0.01).unwrap(), None).unwrap();
        tracker.set_caps(&caps).unwrap();
        let dt = 1e-3;
        let mut out = Reference::new(6);
        let mut last = model.frame_pose(&seed, frame, [0.0; 3]).rotation;
        let mut fastest: f64 = 0.0;
        for tick in 1..40_000 {
            let q = out.q.clone();
            let measured = if tick == 1 { seed.clone() } else { q };
            tracker.update(tick as f64 * dt, &measured, &mut out).unwrap();
            let now = model.frame_pose(&out.q, frame, [0.0; 3]).rotation;
            if tick > 1 {
                fastest = fastest.max(rotation_angle(&last, &now) / dt);
            }
            last = now;
            if tracker.scaler().finished() {
                break;
            }
        }
        assert!(tracker.scaler().finished());
        assert!(fastest <= w_max * (1.0 + 1e-6), "{fastest} rad/s over the cap {w_max}");
        assert!(fastest > 0.8 * w_max, "the cap {w_max} is not reached ({fastest}): the test would not see a breach");
    }
    let bad = SpeedCaps::tool_angular_speed(&path, &FramePoint::new(model, "tool0", [0.0; 3]).unwrap(), 1.0, 10);
    assert_eq!(bad.unwrap_err().field(), "rotation map dim");
}

/// The pose map's Euclidean distance (what the nearest-point search uses) is the chordal one.
#[test]
fn the_pose_maps_points_embed_the_chordal_distance() {
    let model = Arc::new(Multibody::from_urdf_str(PANDA).unwrap());
    let map = FramePoseMap::new(model, "panda_hand_tcp", [0.0; 3], 0.2, PoseCombine::Norm).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let (mut a, mut b) = ([0.0; 12], [0.0; 12]);
    for _ in 0..50 {
        let qa: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
        let qb: Vec<f64> = (0..7).map(|_| rng.random_range(-1.0..1.0)).collect();
        map.point(&qa, &mut a);
        map.point(&qb, &mut b);
        let (position, angle) = map.errors(&a, &b);
        let chordal = position.hypot(2.0 * 0.2 * (angle / 2.0).sin());
        assert!((trajscale::distance(&a, &b) - chordal).abs() < 1e-12);
        assert!((map.distance(&a, &b) - position.hypot(0.2 * angle)).abs() < 1e-12);
    }
}
