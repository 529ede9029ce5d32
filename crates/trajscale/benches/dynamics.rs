//! Benchmarks of the URDF multibody algorithms for the shipped UR5 (6 joints) and Panda
//! (7 joints): inverse dynamics (RNEA), mass matrix (CRBA), forward dynamics, and the tool
//! point's position and Jacobian. Each call is the checked public one, at a fixed random state.
//!
//! Run: `cargo bench -p trajscale --bench dynamics`

use std::hint::black_box;

use criterion::{criterion_group, BenchmarkId, Criterion};
use trajscale::{Dynamics, Multibody};

const ROBOTS: [(&str, &str, &str); 2] = [
    ("ur5", include_str!("../../../python/trajscale/data/robots/ur5.urdf"), "tool0"),
    ("panda", include_str!("../../../python/trajscale/data/robots/panda.urdf"), "panda_hand_tcp"),
];

/// A reproducible state inside the joint limits.
fn state(model: &Multibody) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let (lower, upper) = model.position_limits();
    let q = (0..n).map(|k| lower[k] + (upper[k] - lower[k]) * (0.3 + 0.05 * k as f64)).collect();
    let dq = (0..n).map(|k| (k as f64 * 0.7).sin()).collect();
    let ddq = (0..n).map(|k| (k as f64 * 1.3).cos()).collect();
    (q, dq, ddq)
}

fn dynamics(c: &mut Criterion) {
    let mut group = c.benchmark_group("dynamics");
    for (name, urdf, tool) in ROBOTS {
        let model = Multibody::from_urdf_str(urdf).unwrap();
        let n = model.dof();
        let (q, dq, ddq) = state(&model);
        let label = format!("{name} ({n} joints)");
        let mut tau = vec![0.0; n];
        group.bench_function(BenchmarkId::new("rnea", &label), |b| {
            b.iter(|| model.inverse_dynamics(black_box(&q), black_box(&dq), black_box(&ddq), &mut tau).unwrap())
        });
        let mut m = vec![0.0; n * n];
        group.bench_function(BenchmarkId::new("crba", &label), |b| b.iter(|| model.mass_matrix(black_box(&q), &mut m)));
        let mut acc = vec![0.0; n];
        group.bench_function(BenchmarkId::new("forward_dynamics", &label), |b| {
            b.iter(|| model.forward_dynamics(black_box(&q), black_box(&dq), black_box(&ddq), &mut acc).unwrap())
        });
        let frame = model.frame(tool).unwrap();
        let mut jac = vec![0.0; 3 * n];
        group.bench_function(BenchmarkId::new("frame_jacobian", &label), |b| {
            b.iter(|| model.frame_jacobian(black_box(&q), frame, [0.0; 3], &mut jac))
        });
    }
    group.finish();
}

criterion_group!(benches, dynamics);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
