//! URDF multibodies checked against themselves by independent routes: the mass matrix from
//! inverse-dynamics columns, Coriolis terms from the mass matrix's derivatives (Ṁ − 2C skew),
//! energy conservation, gravity as the gradient of the potential from forward kinematics,
//! Jacobians from finite differences, payloads as extra URDF links; a table of malformed URDFs;
//! plant effects; inverse kinematics and Cartesian paths; no allocation on the hot path.
//! (Agreement with Pinocchio is tested from Python, tests/python/test_multibody.py.)

use crate::alloc_counter::allocations_in;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajscale::robot::multibody::{cartesian_path, circle, inverse_kinematics, polyline, IkOptions, GRAVITY};
use trajscale::{Dynamics, Error, FramePoint, Multibody, Path, PlantEffects, PlantEffectsConfig, TaskMap};

const UR5: &str = include_str!("../../../python/trajscale/data/robots/ur5.urdf");
const PANDA: &str = include_str!("../../../python/trajscale/data/robots/panda.urdf");
const IIWA: &str = include_str!("../../../python/trajscale/data/robots/iiwa.urdf");
/// A tree with prismatic, revolute and continuous joints and merged fixed links.
const TREE: &str = include_str!("../../../tests/data/urdf/tree.urdf");
/// Two arms on a torso with mimic grippers: 15 coordinates, 17 moving joints.
const DUAL_ARM: &str = include_str!("../../../tests/data/urdf/dual_arm.urdf");
const ROBOTS: [(&str, &str); 5] =
    [("ur5", UR5), ("panda", PANDA), ("iiwa", IIWA), ("tree", TREE), ("dual_arm", DUAL_ARM)];

fn models() -> Vec<(&'static str, Multibody)> {
    ROBOTS.iter().map(|(name, urdf)| (*name, Multibody::from_urdf_str(urdf).unwrap())).collect()
}

/// Random joint positions within the limits (continuous ones within ±π), velocities and
/// accelerations.
fn state(model: &Multibody, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (lower, upper) = model.position_limits();
    let n = model.dof();
    let q = (0..n).map(|k| rng.random_range(lower[k].max(-3.0)..upper[k].min(3.0))).collect();
    let dq = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
    let ddq = (0..n).map(|_| rng.random_range(-5.0..5.0)).collect();
    (q, dq, ddq)
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// `|a − b|∞ ≤ tol·max(1, |b|∞)`.
fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    let err = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(err <= tol * max_abs(b).max(1.0), "{what}: error {err:e}\n{a:?}\n{b:?}");
}

fn rnea(model: &Multibody, q: &[f64], dq: &[f64], ddq: &[f64]) -> Vec<f64> {
    let mut tau = vec![0.0; model.dof()];
    model.inverse_dynamics(q, dq, ddq, &mut tau).unwrap();
    tau
}

fn mass(model: &Multibody, q: &[f64]) -> Vec<f64> {
    let mut m = vec![0.0; model.dof() * model.dof()];
    model.mass_matrix(q, &mut m);
    m
}

#[test]
fn mass_matrix_equals_inverse_dynamics_columns() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, model) in models() {
        let n = model.dof();
        for _ in 0..50 {
            let (q, _, _) = state(&model, &mut rng);
            let zero = vec![0.0; n];
            let g = rnea(&model, &q, &zero, &zero);
            let m = mass(&model, &q);
            for j in 0..n {
                let mut e = zero.clone();
                e[j] = 1.0;
                let column: Vec<f64> = rnea(&model, &q, &zero, &e).iter().zip(&g).map(|(t, g)| t - g).collect();
                let expected: Vec<f64> = (0..n).map(|i| m[i * n + j]).collect();
                assert_close(&column, &expected, 1e-12, name);
            }
            // Symmetric positive definite.
            for i in 0..n {
                assert!(m[i * n + i] > 0.0);
                for j in 0..n {
                    assert_eq!(m[i * n + j], m[j * n + i]);
                }
            }
        }
    }
}

/// `∂M/∂q_k` by central differences, each `n × n` row-major.
fn mass_derivatives(model: &Multibody, q: &[f64]) -> Vec<Vec<f64>> {
    let h = 1e-6;
    (0..model.dof())
        .map(|k| {
            let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
            plus[k] += h;
            minus[k] -= h;
            mass(model, &plus).iter().zip(mass(model, &minus)).map(|(a, b)| (a - b) / (2.0 * h)).collect()
        })
        .collect()
}

#[test]
fn coriolis_from_christoffel_symbols_and_mdot_minus_2c_is_skew() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for (name, model) in models() {
        let n = model.dof();
        for _ in 0..20 {
            let (q, dq, _) = state(&model, &mut rng);
            let dm = mass_derivatives(&model, &q);
            // C_ij = Σ_k ½(∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i)·q̇_k and Ṁ = Σ_k ∂M/∂q_k·q̇_k.
            let mut c = vec![0.0; n * n];
            let mut mdot = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    for k in 0..n {
                        c[i * n + j] += 0.5 * (dm[k][i * n + j] + dm[j][i * n + k] - dm[i][j * n + k]) * dq[k];
                        mdot[i * n + j] += dm[k][i * n + j] * dq[k];
                    }
                }
            }
            let scale = max_abs(&mdot).max(1.0);
            for i in 0..n {
                for j in 0..n {
                    let (a, b) = (mdot[i * n + j] - 2.0 * c[i * n + j], mdot[j * n + i] - 2.0 * c[j * n + i]);
                    assert!((a + b).abs() < 1e-6 * scale, "{name}: Ṁ − 2C not skew at ({i}, {j})");
                }
            }
            // The velocity terms of inverse dynamics are C·q̇.
            let zero = vec![0.0; n];
            let coriolis: Vec<f64> =
                rnea(&model, &q, &dq, &zero).iter().zip(rnea(&model, &q, &zero, &zero)).map(|(a, b)| a - b).collect();
            let cdq: Vec<f64> = (0..n).map(|i| (0..n).map(|j| c[i * n + j] * dq[j]).sum()).collect();
            assert_close(&coriolis, &cdq, 1e-6, name);
        }
    }
}

/// Mass and centre of mass (in link coordinates) of every link, read from the URDF directly.
fn link_masses(urdf: &str) -> Vec<(String, f64, [f64; 3])> {
    let robot = urdf_rs::read_from_string(urdf).unwrap();
    robot.links.iter().map(|l| (l.name.clone(), l.inertial.mass.value, *l.inertial.origin.xyz)).collect()
}

/// Potential energy `Σ m·g·z` [J] from the links' centres of mass through forward kinematics.
fn potential(model: &Multibody, links: &[(String, f64, [f64; 3])], q: &[f64]) -> f64 {
    links
        .iter()
        .map(|(name, m, com)| {
            let mut p = [0.0; 3];
            model.frame_position(q, model.frame(name).unwrap(), *com, &mut p);
            m * GRAVITY * p[2]
        })
        .sum()
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for (name, urdf) in ROBOTS {
        let model = Multibody::from_urdf_str(urdf).unwrap();
        let links = link_masses(urdf);
        for _ in 0..20 {
            let (q, _, _) = state(&model, &mut rng);
            let mut g = vec![0.0; model.dof()];
            model.gravity(&q, &mut g);
            let h = 1e-5;
            let grad: Vec<f64> = (0..model.dof())
                .map(|k| {
                    let (mut a, mut b) = (q.clone(), q.clone());
                    a[k] += h;
                    b[k] -= h;
                    (potential(&model, &links, &a) - potential(&model, &links, &b)) / (2.0 * h)
                })
                .collect();
            assert_close(&g, &grad, 1e-7, name);
        }
    }
}

#[test]
fn energy_is_conserved_without_torque() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for (name, urdf) in ROBOTS {
        let model = Multibody::from_urdf_str(urdf).unwrap();
        let links = link_masses(urdf);
        let n = model.dof();
        let (q0, dq0, _) = state(&model, &mut rng);
        let energy = |q: &[f64], dq: &[f64]| {
            let m = mass(&model, q);
            let kinetic: f64 = (0..n).map(|i| (0..n).map(|j| 0.5 * dq[i] * m[i * n + j] * dq[j]).sum::<f64>()).sum();
            kinetic + potential(&model, &links, q)
        };
        let accel = |q: &[f64], dq: &[f64]| {
            let mut ddq = vec![0.0; n];
            model.forward_dynamics(q, dq, &vec![0.0; n], &mut ddq).unwrap();
            ddq
        };
        // Classical RK4 on (q, q̇) for 0.5 s.
        let (mut q, mut dq) = (q0.clone(), dq0.clone());
        let dt = 2e-4;
        let e0 = energy(&q, &dq);
        let mut e_range = 0.0f64;
        for _ in 0..2500 {
            let axpy = |x: &[f64], d: &[f64], s: f64| -> Vec<f64> { x.iter().zip(d).map(|(a, b)| a + s * b).collect() };
            let k1 = (dq.clone(), accel(&q, &dq));
            let k2 = (axpy(&dq, &k1.1, dt / 2.0), accel(&axpy(&q, &k1.0, dt / 2.0), &axpy(&dq, &k1.1, dt / 2.0)));
            let k3 = (axpy(&dq, &k2.1, dt / 2.0), accel(&axpy(&q, &k2.0, dt / 2.0), &axpy(&dq, &k2.1, dt / 2.0)));
            let k4 = (axpy(&dq, &k3.1, dt), accel(&axpy(&q, &k3.0, dt), &axpy(&dq, &k3.1, dt)));
            for k in 0..n {
                q[k] += dt / 6.0 * (k1.0[k] + 2.0 * k2.0[k] + 2.0 * k3.0[k] + k4.0[k]);
                dq[k] += dt / 6.0 * (k1.1[k] + 2.0 * k2.1[k] + 2.0 * k3.1[k] + k4.1[k]);
            }
            e_range = e_range.max((energy(&q, &dq) - e0).abs());
        }
        // The motion is not trivial: the potential changed much more than the drift.
        let swing = (potential(&model, &links, &q) - potential(&model, &links, &q0)).abs();
        assert!(swing > 0.1, "{name}: the arm hardly moved ({swing} J)");
        assert!(e_range < 1e-6 * swing.max(1.0), "{name}: energy drift {e_range:e} J");
    }
}

#[test]
fn forward_and_inverse_dynamics_invert_each_other() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for (name, model) in models() {
        for _ in 0..100 {
            let (q, dq, ddq) = state(&model, &mut rng);
            let tau = rnea(&model, &q, &dq, &ddq);
            let mut back = vec![0.0; model.dof()];
            model.forward_dynamics(&q, &dq, &tau, &mut back).unwrap();
            assert_close(&back, &ddq, 1e-9, name);
            // The generic trait route (M·q̈ + h) agrees with RNEA.
            let mut generic = vec![0.0; model.dof()];
            trajscale::inverse_dynamics(&model, &q, &dq, &ddq, &mut generic).unwrap();
            assert_close(&generic, &tau, 1e-12, name);
        }
    }
}

#[test]
fn jacobian_matches_finite_differences_of_the_frame_position() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    for (name, model) in models() {
        let n = model.dof();
        for frame_name in model.frame_names() {
            let frame = model.frame(frame_name).unwrap();
            let (q, _, _) = state(&model, &mut rng);
            let offset = [rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2), rng.random_range(-0.2..0.2)];
            let mut jac = vec![0.0; 3 * n];
            model.frame_jacobian(&q, frame, offset, &mut jac);
            let h = 1e-6;
            for k in 0..n {
                let (mut a, mut b) = (q.clone(), q.clone());
                a[k] += h;
                b[k] -= h;
                let (mut pa, mut pb) = ([0.0; 3], [0.0; 3]);
                model.frame_position(&a, frame, offset, &mut pa);
                model.frame_position(&b, frame, offset, &mut pb);
                let column: Vec<f64> = (0..3).map(|r| jac[r * n + k]).collect();
                let fd: Vec<f64> = (0..3).map(|r| (pa[r] - pb[r]) / (2.0 * h)).collect();
                assert_close(&column, &fd, 1e-8, &format!("{name}/{frame_name}"));
            }
        }
    }
}

#[test]
fn a_payload_equals_an_extra_link_fixed_at_the_frame() {
    let (mass_kg, offset) = (2.5, [0.05, -0.02, 0.1]);
    for (name, urdf, frame) in [("ur5", UR5, "tool0"), ("panda", PANDA, "panda_hand_tcp"), ("tree", TREE, "tool")] {
        let model = Multibody::from_urdf_str(urdf).unwrap();
        let loaded = model.with_payload(mass_kg, model.frame(frame).unwrap(), offset).unwrap();
        let extra = format!(
            r#"<link name="payload"><inertial><origin xyz="{} {} {}"/><mass value="{mass_kg}"/>
               <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
               <joint name="payload_joint" type="fixed"><parent link="{frame}"/><child link="payload"/></joint>
               </robot>"#,
            offset[0], offset[1], offset[2]
        );
        let reference = Multibody::from_urdf_str(&urdf.replace("</robot>", &extra)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for _ in 0..20 {
            let (q, dq, ddq) = state(&model, &mut rng);
            assert_close(&rnea(&loaded, &q, &dq, &ddq), &rnea(&reference, &q, &dq, &ddq), 1e-12, name);
            assert_close(&mass(&loaded, &q), &mass(&reference, &q), 1e-12, name);
        }
        assert_ne!(mass(&loaded, &vec![0.1; model.dof()]), mass(&model, &vec![0.1; model.dof()]));
    }
    let model = Multibody::from_urdf_str(UR5).unwrap();
    let world = model.frame("world").unwrap();
    assert_eq!(model.with_payload(1.0, world, [0.0; 3]).unwrap_err().field(), "payload.frame");
    assert_eq!(model.with_payload(-1.0, model.frame("tool0").unwrap(), [0.0; 3]).unwrap_err().field(), "payload.mass");
}

#[test]
fn joints_are_numbered_depth_first_by_name_and_limits_read() {
    // Pinocchio's order for tests/data/urdf/tree.urdf (children of a link sorted by joint name).
    let model = Multibody::from_urdf_str(TREE).unwrap();
    assert_eq!(model.joint_names(), ["lift", "yaw", "elbow", "roll", "slide"]);
    let (lower, upper) = model.position_limits();
    assert_eq!(lower, [-0.2, -2.5, -1.5, f64::NEG_INFINITY, -0.05]);
    assert_eq!(upper, [0.5, 2.5, 1.5, f64::INFINITY, 0.05]);
    assert_eq!(model.velocity_limits(), [0.5, 2.0, 3.0, f64::INFINITY, 0.3]);
    assert_eq!(model.torque_limits(), [200.0, 50.0, 30.0, f64::INFINITY, 20.0]);
    // Every link is a frame; fixed ones follow their body.
    assert_eq!(
        model.frame_names(),
        ["base", "mount", "carriage", "arm1", "side_link", "arm1_plate", "wrist", "finger", "tool"]
    );
    // The tool sits 0.03 m along x and 0.02 m along z of the finger (tool_joint's origin).
    let (mut tool, mut finger) = ([0.0; 3], [0.0; 3]);
    model.frame_position(&[0.0; 5], model.frame("tool").unwrap(), [0.0; 3], &mut tool);
    model.frame_position(&[0.0; 5], model.frame("finger").unwrap(), [0.03, 0.0, 0.02], &mut finger);
    assert_close(&tool, &finger, 1e-15, "tool");
    let ur5 = Multibody::from_urdf_str(UR5).unwrap();
    assert_eq!(ur5.dof(), 6);
    assert_eq!(ur5.torque_limits(), [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]);
}

const LINK: &str =
    r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;
const LIMIT: &str = r#"<limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn link(name: &str) -> String {
    format!(r#"<link name="{name}">{LINK}</link>"#)
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><axis xyz="0 0 1"/>{extra}</joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!(r#"<robot name="bad">{}</robot>"#, parts.concat())
}

#[test]
fn malformed_urdfs_give_one_clear_error_naming_the_joint_or_link() {
    let chain = |kind: &str, extra: &str| robot(&[link("a"), link("b"), joint("j1", kind, "a", "b", extra)]);
    let cases: Vec<(&str, String, &str, &str)> = vec![
        ("floating joint", chain("floating", ""), "urdf.joint", "`j1` is floating"),
        ("planar joint", chain("planar", ""), "urdf.joint", "`j1` is planar"),
        ("spherical joint", chain("spherical", ""), "urdf.joint", "`j1` is spherical"),
        ("mimic joint", chain("revolute", &format!(r#"{LIMIT}<mimic joint="j0"/>"#)), "urdf.joint", "`j1` mimics"),
        (
            "two parents",
            robot(&[
                link("a"),
                link("b"),
                link("c"),
                joint("j1", "revolute", "a", "b", LIMIT),
                joint("j2", "revolute", "b", "c", LIMIT),
                joint("j3", "revolute", "a", "c", LIMIT),
            ]),
            "urdf.link",
            "`c` has two parent joints, `j2` and `j3`",
        ),
        (
            "loop without a root",
            robot(&[
                link("a"),
                link("b"),
                joint("j1", "revolute", "a", "b", LIMIT),
                joint("j2", "revolute", "b", "a", LIMIT),
            ]),
            "urdf.link",
            "loop",
        ),
        (
            "a loop beside the tree",
            robot(&[
                link("r"),
                link("a"),
                link("b"),
                joint("j1", "revolute", "a", "b", LIMIT),
                joint("j2", "revolute", "b", "a", LIMIT),
            ]),
            "urdf.link",
            "not connected to the root link `r`",
        ),
        (
            "two roots",
            robot(&[link("a"), link("b"), link("c"), joint("j1", "revolute", "a", "b", LIMIT)]),
            "urdf.link",
            "`a`, `c` have no parent",
        ),
        (
            "massless link carrying mass",
            robot(&[
                link("a"),
                r#"<link name="empty"/>"#.to_owned(),
                link("c"),
                joint("j1", "revolute", "a", "empty", LIMIT),
                joint("j2", "revolute", "empty", "c", LIMIT).replace(r#"xyz="0 0 1""#, r#"xyz="1 0 0""#),
            ]),
            "urdf.link",
            "`empty` (moved by joint `j1`) has no <inertial>",
        ),
        (
            "joint moving nothing",
            robot(&[link("a"), r#"<link name="tip"/>"#.to_owned(), joint("j1", "revolute", "a", "tip", LIMIT)]),
            "urdf.joint",
            "`j1` moves no mass",
        ),
        (
            "missing parent link",
            robot(&[link("a"), link("b"), joint("j1", "revolute", "nowhere", "b", LIMIT)]),
            "urdf.joint",
            "`j1`: its parent link `nowhere` is not defined",
        ),
        (
            "missing child link",
            robot(&[link("a"), joint("j1", "revolute", "a", "ghost", LIMIT)]),
            "urdf.joint",
            "`j1`: its child link `ghost` is not defined",
        ),
        ("link defined twice", robot(&[link("a"), link("a")]), "urdf.link", "`a` is defined twice"),
        ("no limit on a revolute joint", chain("revolute", ""), "urdf.joint", "`j1` has no <limit>"),
        (
            "lower above upper",
            chain("prismatic", r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#),
            "urdf.joint",
            "`j1` has limits [1, -1]",
        ),
        (
            "zero axis",
            chain("revolute", LIMIT).replace(r#"xyz="0 0 1""#, r#"xyz="0 0 0""#),
            "urdf.joint",
            "`j1` has axis",
        ),
        (
            "negative mass",
            chain("revolute", LIMIT).replace(r#"<mass value="1"/>"#, r#"<mass value="-1"/>"#),
            "urdf.link",
            "link `a`",
        ),
        (
            "inertia not positive semi-definite",
            chain("revolute", LIMIT).replace(r#"ixx="0.1""#, r#"ixx="-0.1""#),
            "urdf.link",
            "link `a`: its rotational inertia has the eigenvalue -1.000e-1 kg·m² (largest 1.000e-1), physically impossible",
        ),
        (
            "non-finite origin",
            chain("revolute", &format!(r#"<origin xyz="0 NaN 0"/>{LIMIT}"#)),
            "urdf.joint",
            "`j1` has a non-finite <origin>",
        ),
        ("not XML", "<robot name=".to_owned(), "urdf", "not a valid URDF"),
        ("no links", robot(&[]), "urdf.link", "no links"),
    ];
    for (case, xml, field, needle) in cases {
        let err = Multibody::from_urdf_str(&xml).expect_err(case);
        assert_eq!(err.field(), field, "{case}: {err}");
        assert!(err.to_string().contains(needle), "{case}: {err}");
    }
    // A well-formed robot from the same parts loads, and so does a long one: no joint ceiling.
    assert_eq!(Multibody::from_urdf_str(&chain("revolute", LIMIT)).unwrap().dof(), 1);
    let mut parts = vec![link("l0")];
    for k in 1..=20 {
        parts.push(link(&format!("l{k}")));
        parts.push(joint(&format!("j{k}"), "revolute", &format!("l{}", k - 1), &format!("l{k}"), LIMIT));
    }
    assert_eq!(Multibody::from_urdf_str(&robot(&parts)).unwrap().dof(), 20);
}

#[test]
fn an_unknown_frame_is_named() {
    let model = Multibody::from_urdf_str(PANDA).unwrap();
    let err = model.frame("gripper").unwrap_err();
    assert_eq!(err.field(), "frame");
    assert!(err.to_string().contains("no frame `gripper`") && err.to_string().contains("panda_hand_tcp"));
    let shared = std::sync::Arc::new(model);
    assert!(FramePoint::new(shared.clone(), "gripper", [0.0; 3]).is_err());
    let tool = FramePoint::new(shared.clone(), "panda_hand_tcp", [0.0, 0.0, 0.01]).unwrap();
    let q = [0.1, -0.2, 0.3, -1.5, 0.2, 1.4, 0.5];
    let (mut out, mut direct) = ([0.0; 3], [0.0; 3]);
    tool.point(&q, &mut out);
    shared.frame_position(&q, shared.frame("panda_hand_tcp").unwrap(), [0.0, 0.0, 0.01], &mut direct);
    assert_eq!((tool.dim(), tool.dof(), out), (3, 7, direct));
}

#[test]
fn checked_calls_reject_bad_input() {
    let model = Multibody::from_urdf_str(UR5).unwrap();
    let mut out = [0.0; 6];
    let err = model.inverse_dynamics(&[0.0; 5], &[0.0; 6], &[0.0; 6], &mut out).unwrap_err();
    assert!(matches!(err, Error::SizeMismatch { field: "q", expected: 6, got: 5 }));
    let err = model.forward_dynamics(&[0.0; 6], &[0.0; 6], &[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0], &mut out).unwrap_err();
    assert!(matches!(err, Error::NonFinite { field: "tau", index: 1 }));
}

fn plant_config(n: usize) -> PlantEffectsConfig {
    PlantEffectsConfig {
        viscous: (0..n).map(|k| 0.5 + k as f64).collect(),
        coulomb: (0..n).map(|k| 1.0 + 0.3 * k as f64).collect(),
        smoothing: 0.05,
        armature: (0..n).map(|k| 0.1 * (k + 1) as f64).collect(),
    }
}

#[test]
fn articulated_body_forward_dynamics_and_rnea_torque_equal_the_mass_matrix_route() {
    // ABA against CRBA + RNEA + Cholesky (each checked against Pinocchio in
    // tests/python/test_multibody.py), with friction, armature and an implicit step's shift.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for (name, model) in models() {
        let n = model.dof();
        let plant = PlantEffects::new(&model, &plant_config(n)).unwrap();
        for _ in 0..100 {
            let (q, dq, tau) = state(&model, &mut rng);
            let shift: Vec<f64> = (0..n).map(|_| rng.random_range(0.0..2.0)).collect();
            let (mut m, mut h, mut expected) = (vec![0.0; n * n], vec![0.0; n], vec![0.0; n]);
            plant.mass_and_bias(&q, &dq, &mut m, &mut h);
            // The reference: Gaussian elimination on (M + diag(shift))·x = τ − h, by columns.
            let mut a: Vec<Vec<f64>> = (0..n)
                .map(|i| {
                    (0..n).map(|j| m[i * n + j] + if i == j { shift[i] } else { 0.0 }).chain([tau[i] - h[i]]).collect()
                })
                .collect();
            for c in 0..n {
                for r in c + 1..n {
                    let f = a[r][c] / a[c][c];
                    for k in c..=n {
                        a[r][k] -= f * a[c][k];
                    }
                }
            }
            for r in (0..n).rev() {
                expected[r] = (a[r][n] - (r + 1..n).map(|k| a[r][k] * expected[k]).sum::<f64>()) / a[r][r];
            }
            let (mut t, mut s, mut scratch, mut ddq) = (tau.clone(), shift.clone(), vec![0.0; n * n], vec![0.0; n]);
            assert!(plant.shifted_accelerations(&q, &dq, &mut t, &mut s, &mut scratch, &mut ddq), "{name}");
            assert_close(&ddq, &expected, 1e-9, name);
            // The torque by RNEA with friction and armature: M'·q̈ + h' from the matrix.
            let mut torque = vec![0.0; n];
            plant.torque(&q, &dq, &tau, &mut scratch, &mut torque);
            let from_matrix: Vec<f64> =
                (0..n).map(|i| h[i] + (0..n).map(|j| m[i * n + j] * tau[j]).sum::<f64>()).collect();
            assert_close(&torque, &from_matrix, 1e-10, name);
        }
    }
}

#[test]
fn plant_effects_dissipate_and_add_rotor_inertia() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let model = Multibody::from_urdf_str(PANDA).unwrap();
    let n = model.dof();
    let config = plant_config(n);
    let plant = PlantEffects::new(&model, &config).unwrap();
    for _ in 0..100 {
        let (q, dq, ddq) = state(&model, &mut rng);
        let (mut h, mut h0, mut m, mut m0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n * n], vec![0.0; n * n]);
        plant.mass_and_bias(&q, &dq, &mut m, &mut h);
        model.mass_and_bias(&q, &dq, &mut m0, &mut h0);
        // The friction torque opposes the motion: its power −q̇·f ≤ 0, and it is the model's.
        let friction: Vec<f64> = h.iter().zip(&h0).map(|(a, b)| a - b).collect();
        assert!(friction.iter().zip(&dq).map(|(f, v)| f * v).sum::<f64>() >= 0.0);
        for k in 0..n {
            let expected = config.viscous[k] * dq[k] + config.coulomb[k] * (dq[k] / config.smoothing).tanh();
            assert!((friction[k] - expected).abs() < 1e-12);
            for j in 0..n {
                let added = if j == k { config.armature[k] } else { 0.0 };
                assert!((m[k * n + j] - m0[k * n + j] - added).abs() < 1e-14);
            }
        }
        // The decomposition h = quadratic + velocity_linear + gravity keeps friction in the
        // linear (odd) part, gravity unchanged at rest.
        let (mut lin, mut g, mut g0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        plant.velocity_linear(&q, &dq, &mut lin);
        plant.gravity(&q, &mut g);
        model.gravity(&q, &mut g0);
        assert_close(&lin, &friction, 1e-12, "velocity_linear");
        assert_eq!(g, g0);
        // Forward dynamics of the plant solve (M + diag(armature))·q̈ = τ − h'.
        let tau = rnea(&model, &q, &dq, &ddq);
        let mut acc = vec![0.0; n];
        trajscale::forward_dynamics(&plant, &q, &dq, &tau, &mut acc).unwrap();
        let residual: Vec<f64> =
            (0..n).map(|i| (0..n).map(|j| m[i * n + j] * acc[j]).sum::<f64>() + h[i] - tau[i]).collect();
        assert!(max_abs(&residual) < 1e-9 * max_abs(&tau).max(1.0));
    }
}

#[test]
fn plant_effects_validate_each_field() {
    let model = Multibody::from_urdf_str(UR5).unwrap();
    let bad = |change: fn(&mut PlantEffectsConfig)| {
        let mut config = plant_config(6);
        change(&mut config);
        PlantEffects::new(&model, &config).unwrap_err().field()
    };
    assert_eq!(bad(|c| c.viscous[2] = -1.0), "plant.friction.viscous");
    assert_eq!(bad(|c| c.coulomb = vec![1.0; 4]), "plant.friction.coulomb");
    assert_eq!(bad(|c| c.smoothing = 0.0), "plant.friction.smoothing");
    assert_eq!(bad(|c| c.armature[0] = f64::NAN), "plant.armature");
    // Empty lists mean none: the plant is the model.
    let plain = PlantEffects::new(&model, &PlantEffectsConfig::default()).unwrap();
    let q = [0.1, -1.0, 1.2, 0.3, -0.4, 0.5];
    let (mut a, mut b) = ([0.0; 36], [0.0; 36]);
    plain.mass_matrix(&q, &mut a);
    model.mass_matrix(&q, &mut b);
    assert_eq!(a, b);
}

#[test]
fn inverse_kinematics_reaches_targets_within_limits_or_says_why_not() {
    let model = Multibody::from_urdf_str(IIWA).unwrap();
    let tool = model.frame("lbr_iiwa_link_7").unwrap();
    let (lower, upper) = model.position_limits();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let options = IkOptions::default();
    for _ in 0..20 {
        let goal: Vec<f64> = (0..7).map(|k| rng.random_range(0.8 * lower[k]..0.8 * upper[k])).collect();
        let mut target = [0.0; 3];
        model.frame_position(&goal, tool, [0.0; 3], &mut target);
        let seed: Vec<f64> = goal.iter().map(|g| g + rng.random_range(-0.4..0.4)).collect();
        let q = inverse_kinematics(&model, tool, [0.0; 3], target, &seed, &options).unwrap();
        let mut p = [0.0; 3];
        model.frame_position(&q, tool, [0.0; 3], &mut p);
        assert!(trajscale::distance(&p, &target) < 1e-9);
        assert!((0..7).all(|k| lower[k] <= q[k] && q[k] <= upper[k]));
    }
    let err = inverse_kinematics(&model, tool, [0.0; 3], [2.0, 0.0, 1.0], &[0.0; 7], &options).unwrap_err();
    assert_eq!(err.field(), "target");
    assert!(err.to_string().contains("out of reach"), "{err}");

    // A one-joint arm whose reach needs q = 1.2 rad with an upper limit of 1 rad.
    let arm = robot(&[
        link("base"),
        r#"<link name="arm"><inertial><origin xyz="0.5 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#.to_owned(),
        joint("shoulder", "revolute", "base", "arm", LIMIT),
    ]);
    let arm = Multibody::from_urdf_str(&arm).unwrap();
    let target = [1.2f64.cos(), 1.2f64.sin(), 0.0];
    let err =
        inverse_kinematics(&arm, arm.frame("arm").unwrap(), [1.0, 0.0, 0.0], target, &[0.5], &options).unwrap_err();
    assert!(err.to_string().contains("joint `shoulder` at 1.2000, limits [-1, 1]"), "{err}");
    let bad = IkOptions { damping: 0.0, ..options };
    assert_eq!(
        inverse_kinematics(&arm, arm.frame("arm").unwrap(), [0.0; 3], target, &[0.5], &bad).unwrap_err().field(),
        "ik.damping"
    );
}

#[test]
fn circle_and_polyline_samples_are_rest_to_rest_on_their_geometry() {
    let (center, radius, normal) = ([0.4, 0.1, 0.5], 0.08, [0.0, 1.0, 1.0]);
    let c = circle(center, radius, normal, 2.0, 101).unwrap();
    assert_eq!((c.times.len(), c.times[100]), (101, 2.0));
    let unit = [0.0, 0.5f64.sqrt(), 0.5f64.sqrt()];
    for p in &c.points {
        let d: Vec<f64> = (0..3).map(|k| p[k] - center[k]).collect();
        assert!((trajscale::distance(&d, &[0.0; 3]) - radius).abs() < 1e-12);
        assert!(d.iter().zip(unit).map(|(a, b)| a * b).sum::<f64>().abs() < 1e-12);
    }
    // Closed, starting along world x projected into the plane, at rest at both ends.
    assert!(trajscale::distance(&c.points[0], &c.points[100]) < 1e-12);
    assert!(trajscale::distance(&c.points[0], &[center[0] + radius, center[1], center[2]]) < 1e-12);
    let step = |i: usize| trajscale::distance(&c.points[i], &c.points[i + 1]);
    assert!(step(0) < 0.01 * step(50) && step(99) < 0.01 * step(50));
    assert_eq!(circle(center, -1.0, normal, 2.0, 101).unwrap_err().field(), "circle.radius");
    assert_eq!(circle(center, radius, [0.0; 3], 2.0, 101).unwrap_err().field(), "circle.normal");

    let vertices = [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.1, 0.0]];
    let line = polyline(&vertices, 4.0, 10).unwrap();
    assert_eq!(line.points.len(), 21);
    assert_eq!((line.points[10], line.points[20]), (vertices[1], vertices[2]));
    assert!((line.times[10] - 3.0).abs() < 1e-12 && (line.times[20] - 4.0).abs() < 1e-12);
    assert_eq!(polyline(&vertices[..1], 4.0, 10).unwrap_err().field(), "polyline.vertices");
    assert_eq!(polyline(&[vertices[0], vertices[0]], 4.0, 10).unwrap_err().field(), "polyline.vertices");
}

#[test]
fn cartesian_paths_follow_the_tool_path_and_name_the_failing_point() {
    let model = Multibody::from_urdf_str(UR5).unwrap();
    let tool = model.frame("tool0").unwrap();
    let q0 = [0.0, -1.2, 1.5, -1.9, -1.6, 0.0];
    let mut start = [0.0; 3];
    model.frame_position(&q0, tool, [0.0; 3], &mut start);
    let c = circle([start[0], start[1] - 0.1, start[2]], 0.1, [0.0, 0.0, 1.0], 3.0, 301).unwrap();
    let path = cartesian_path(&model, tool, [0.0; 3], &c.points, &c.times, &q0).unwrap();
    assert_eq!(path.duration(), 3.0);
    let (mut q, mut dq, mut ddq) = ([0.0; 6], [0.0; 6], [0.0; 6]);
    let mut p = [0.0; 3];
    for (t, target) in c.times.iter().zip(&c.points) {
        path.eval(*t, &mut q, &mut dq, &mut ddq);
        model.frame_position(&q, tool, [0.0; 3], &mut p);
        assert!(trajscale::distance(&p, target) < 1e-9);
    }
    path.eval(0.0, &mut q, &mut dq, &mut ddq);
    assert!(max_abs(&dq) < 1e-12);

    let mut points = c.points.clone();
    points[7] = [3.0, 0.0, 0.5];
    let err = cartesian_path(&model, tool, [0.0; 3], &points, &c.times, &q0).unwrap_err();
    assert_eq!(err.field(), "path.points");
    assert!(err.to_string().contains("point 7 ") && err.to_string().contains("out of reach"), "{err}");
    // A reachable point on the far side of the base: the joints would swing, not follow.
    let mut points = c.points.clone();
    points[5] = [-points[5][0], -points[5][1], points[5][2]];
    let err = cartesian_path(&model, tool, [0.0; 3], &points, &c.times, &q0).unwrap_err();
    assert!(err.to_string().contains("point 5 ") && err.to_string().contains("jumps"), "{err}");
}

#[test]
fn the_hot_path_allocates_nothing() {
    let model = Multibody::from_urdf_str(PANDA).unwrap();
    let plant = PlantEffects::new(&model, &plant_config(7)).unwrap();
    let tool = model.frame("panda_hand_tcp").unwrap();
    let task = FramePoint::new(std::sync::Arc::new(model.clone()), "panda_hand_tcp", [0.0; 3]).unwrap();
    let (q, dq, ddq) = ([0.1; 7], [0.2; 7], [0.3; 7]);
    let (mut tau, mut m, mut jac, mut p) = ([0.0; 7], [0.0; 49], [0.0; 21], [0.0; 3]);
    let count = allocations_in(|| {
        for _ in 0..100 {
            model.inverse_dynamics(&q, &dq, &ddq, &mut tau).unwrap();
            model.forward_dynamics(&q, &dq, &ddq, &mut tau).unwrap();
            model.mass_matrix(&q, &mut m);
            model.mass_and_bias(&q, &dq, &mut m, &mut tau);
            model.bias(&q, &dq, &mut tau);
            model.gravity(&q, &mut tau);
            model.frame_position(&q, tool, [0.0; 3], &mut p);
            model.frame_jacobian(&q, tool, [0.0; 3], &mut jac);
            task.point(&q, &mut p);
            plant.mass_and_bias(&q, &dq, &mut m, &mut tau);
            plant.velocity_linear(&q, &dq, &mut tau);
            assert!(trajscale::robot::accelerations(&plant, &q, &dq, &ddq, &mut m, &mut tau));
            let (mut t, mut s, mut a) = ([0.3; 7], [0.01; 7], [0.0; 7]);
            assert!(plant.shifted_accelerations(&q, &dq, &mut t, &mut s, &mut m, &mut a));
            plant.torque(&q, &dq, &ddq, &mut m, &mut tau);
        }
    });
    assert_eq!(count, 0);

    // No joint ceiling: 15 coordinates (17 moving joints with two mimic ones) allocate nothing.
    let model = Multibody::from_urdf_str(DUAL_ARM).unwrap();
    let n = model.dof();
    assert_eq!(n, 15);
    let plant = PlantEffects::new(&model, &plant_config(n)).unwrap();
    let tool = model.tool_frame();
    let task = FramePoint::new(std::sync::Arc::new(model.clone()), model.tool_frame_name(), [0.0; 3]).unwrap();
    let (q, dq, ddq) = (vec![0.01; n], vec![0.2; n], vec![0.3; n]);
    let (mut tau, mut m, mut jac, mut p) = (vec![0.0; n], vec![0.0; n * n], vec![0.0; 3 * n], [0.0; 3]);
    let count = allocations_in(|| {
        for _ in 0..100 {
            model.inverse_dynamics(&q, &dq, &ddq, &mut tau).unwrap();
            model.forward_dynamics(&q, &dq, &ddq, &mut tau).unwrap();
            model.mass_and_bias(&q, &dq, &mut m, &mut tau);
            model.gravity(&q, &mut tau);
            model.frame_jacobian(&q, tool, [0.0; 3], &mut jac);
            task.point(&q, &mut p);
            assert!(trajscale::robot::accelerations(&plant, &q, &dq, &ddq, &mut m, &mut tau));
        }
    });
    assert_eq!(count, 0, "{n} joints");
}

proptest::proptest! {
    /// Any damage to a URDF (a cut, a splice, a changed byte) gives a model with finite dynamics
    /// or an error, never a panic.
    #[test]
    fn damaged_urdfs_never_panic(start in 0usize..TREE.len(), len in 0usize..40, byte in 0u8..128, mode in 0u8..3) {
        let mut bytes = TREE.as_bytes().to_vec();
        let end = (start + len).min(bytes.len());
        match mode {
            0 => { bytes.drain(start..end); }
            1 => bytes[start] = byte,
            _ => { let piece = bytes[start..end].to_vec(); bytes.splice(start..start, piece); }
        }
        let xml = String::from_utf8_lossy(&bytes);
        if let Ok(model) = Multibody::from_urdf_str(&xml) {
            let n = model.dof();
            let (zero, mut tau) = (vec![0.0; n], vec![0.0; n]);
            model.inverse_dynamics(&zero, &zero, &zero, &mut tau).unwrap();
            proptest::prop_assert!(tau.iter().all(|t| t.is_finite()));
        }
    }
}
