//! Paths against independent references: the quintic's closed form, a cubic spline computed here
//! by Gaussian elimination of the full dense system, and exact polynomials for sampled paths.

use trajscale::{Boundary, Error, Path, PiecewisePath};

/// Small deterministic generator (xorshift64*), so the tests need no extra dependency.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Self(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

#[track_caller]
fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got}, want {want} (diff {:e}, tol {tol:e})",
        (got - want).abs()
    );
}

fn eval(path: &impl Path, s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = path.dof();
    let (mut q, mut dq, mut ddq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    path.evaluate(s, &mut q, &mut dq, &mut ddq).expect("buffers of length dof");
    (q, dq, ddq)
}

// ----------------------------------------------------------------------------------------------
// Quintic

/// σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its first two derivatives in τ.
fn min_jerk(tau: f64) -> (f64, f64, f64) {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (
        10.0 * t3 - 15.0 * t3 * tau + 6.0 * t3 * t2,
        30.0 * t2 - 60.0 * t3 + 30.0 * t2 * t2,
        60.0 * tau - 180.0 * t2 + 120.0 * t3,
    )
}

#[test]
fn quintic_matches_closed_form() {
    let mut rng = Rng::new(1);
    for _ in 0..50 {
        let dof = 1 + rng.below(6);
        let duration = rng.uniform(0.05, 20.0);
        let q0: Vec<f64> = (0..dof).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let q1: Vec<f64> = (0..dof).map(|_| rng.uniform(-3.0, 3.0)).collect();
        let path = PiecewisePath::quintic(&q0, &q1, duration).unwrap();
        assert_eq!(path.dof(), dof);
        assert_eq!(path.duration(), duration);
        for k in 0..=100 {
            let tau = if k <= 50 { k as f64 / 50.0 } else { rng.uniform(0.0, 1.0) };
            let (q, dq, ddq) = eval(&path, tau * duration);
            let (sg, dsg, ddsg) = min_jerk(tau);
            for j in 0..dof {
                let d = q1[j] - q0[j];
                assert_close(q[j], q0[j] + d * sg, 1e-12, "q");
                assert_close(dq[j], d * dsg / duration, 1e-11, "dq");
                assert_close(ddq[j], d * ddsg / (duration * duration), 1e-10, "ddq");
            }
        }
        // Rest to rest: zero velocity and acceleration at both ends; the midpoint is halfway.
        for s in [0.0, duration] {
            let (_, dq, ddq) = eval(&path, s);
            assert!(dq.iter().chain(&ddq).all(|v| v.abs() < 1e-10), "ends at rest: {dq:?} {ddq:?}");
        }
        let (q, _, _) = eval(&path, 0.5 * duration);
        for j in 0..dof {
            assert_close(q[j], 0.5 * (q0[j] + q1[j]), 1e-12, "midpoint");
        }
    }
}

/// Hand values: q0 = 0, q1 = 1, T = 2. At s = 0.5 (τ = 0.25): σ = 10/64 − 15/256 + 6/1024 =
/// 0.103515625; σ' = 30/16 − 60/64 + 30/256 = 1.0546875 → dq = 0.52734375; σ'' = 15 − 11.25 +
/// 1.875 = 5.625 → ddq = 1.40625.
#[test]
fn quintic_hand_values() {
    let path = PiecewisePath::quintic(&[0.0], &[1.0], 2.0).unwrap();
    let (q, dq, ddq) = eval(&path, 0.5);
    assert_close(q[0], 0.103515625, 1e-15, "q");
    assert_close(dq[0], 0.52734375, 1e-15, "dq");
    assert_close(ddq[0], 1.40625, 1e-14, "ddq");
}

/// s outside [0, T] (and NaN) is clamped: the path holds its end points at rest.
#[test]
fn evaluation_clamps_s() {
    let path = PiecewisePath::quintic(&[1.0, -2.0], &[3.0, 5.0], 1.5).unwrap();
    for (s, want) in [
        (-1.0, [1.0, -2.0]),
        (f64::NEG_INFINITY, [1.0, -2.0]),
        (f64::NAN, [1.0, -2.0]),
        (7.0, [3.0, 5.0]),
        (f64::INFINITY, [3.0, 5.0]),
    ] {
        let (q, dq, ddq) = eval(&path, s);
        for j in 0..2 {
            assert_close(q[j], want[j], 1e-14, "clamped q");
            assert!(dq[j].abs() < 1e-12 && ddq[j].abs() < 1e-10, "at rest at s = {s}");
        }
    }
}

// ----------------------------------------------------------------------------------------------
// Cubic spline: reference by dense Gaussian elimination

/// Per segment i the cubic c0 + c1·x + c2·x² + c3·x³ with x = t − times[i].
struct DenseSpline {
    times: Vec<f64>,
    coeffs: Vec<[f64; 4]>,
}

impl DenseSpline {
    /// All 4(n−1) coefficients from one dense system: interpolation at both ends of every segment,
    /// equal first and second derivatives at interior knots, and the two boundary conditions.
    fn new(times: &[f64], y: &[f64], boundary: Boundary) -> Self {
        let n = times.len();
        let m = 4 * (n - 1);
        let mut a = vec![vec![0.0; m + 1]; m];
        let mut row = 0;
        let h = |i: usize| times[i + 1] - times[i];
        for i in 0..n - 1 {
            a[row][4 * i] = 1.0;
            a[row][m] = y[i];
            row += 1;
            for p in 0..4 {
                a[row][4 * i + p] = h(i).powi(p as i32);
            }
            a[row][m] = y[i + 1];
            row += 1;
        }
        for i in 1..n - 1 {
            let hp = h(i - 1);
            // S'_{i-1}(t_i) − S'_i(t_i) = 0
            a[row][4 * (i - 1) + 1] = 1.0;
            a[row][4 * (i - 1) + 2] = 2.0 * hp;
            a[row][4 * (i - 1) + 3] = 3.0 * hp * hp;
            a[row][4 * i + 1] = -1.0;
            row += 1;
            // S''_{i-1}(t_i) − S''_i(t_i) = 0
            a[row][4 * (i - 1) + 2] = 2.0;
            a[row][4 * (i - 1) + 3] = 6.0 * hp;
            a[row][4 * i + 2] = -2.0;
            row += 1;
        }
        let last = n - 2;
        let hl = h(last);
        match boundary {
            Boundary::Clamped => {
                a[row][1] = 1.0;
                row += 1;
                a[row][4 * last + 1] = 1.0;
                a[row][4 * last + 2] = 2.0 * hl;
                a[row][4 * last + 3] = 3.0 * hl * hl;
                row += 1;
            }
            Boundary::Natural => {
                a[row][2] = 2.0;
                row += 1;
                a[row][4 * last + 2] = 2.0;
                a[row][4 * last + 3] = 6.0 * hl;
                row += 1;
            }
        }
        assert_eq!(row, m);
        let x = gauss(a);
        let coeffs = x.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        Self { times: times.to_vec(), coeffs }
    }

    /// Value, first and second derivative at absolute time t.
    fn eval(&self, t: f64) -> (f64, f64, f64) {
        let seg = (0..self.coeffs.len()).rev().find(|&i| t >= self.times[i]).unwrap_or(0);
        let x = t - self.times[seg];
        let c = self.coeffs[seg];
        (
            c[0] + x * (c[1] + x * (c[2] + x * c[3])),
            c[1] + x * (2.0 * c[2] + x * 3.0 * c[3]),
            2.0 * c[2] + 6.0 * c[3] * x,
        )
    }
}

/// Gaussian elimination with partial pivoting of an augmented matrix [A | b].
#[allow(clippy::needless_range_loop)]
fn gauss(mut a: Vec<Vec<f64>>) -> Vec<f64> {
    let m = a.len();
    for col in 0..m {
        let pivot = (col..m).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs())).unwrap();
        a.swap(col, pivot);
        assert!(a[col][col].abs() > 1e-300, "singular reference system");
        for r in col + 1..m {
            let f = a[r][col] / a[col][col];
            if f != 0.0 {
                for c in col..=m {
                    a[r][c] -= f * a[col][c];
                }
            }
        }
    }
    let mut x = vec![0.0; m];
    for r in (0..m).rev() {
        let s: f64 = (r + 1..m).map(|c| a[r][c] * x[c]).sum();
        x[r] = (a[r][m] - s) / a[r][r];
    }
    x
}

fn random_waypoints(rng: &mut Rng, n: usize, dof: usize) -> (Vec<f64>, Vec<f64>) {
    let mut times = vec![rng.uniform(-2.0, 2.0)];
    for _ in 1..n {
        let last = *times.last().unwrap();
        times.push(last + rng.uniform(0.1, 2.0));
    }
    let points = (0..n * dof).map(|_| rng.uniform(-2.0, 2.0)).collect();
    (times, points)
}

#[test]
fn spline_matches_dense_reference() {
    let mut rng = Rng::new(7);
    for case in 0..40 {
        let n = 2 + rng.below(12);
        let dof = 1 + rng.below(4);
        let boundary = if case % 2 == 0 { Boundary::Clamped } else { Boundary::Natural };
        let (times, points) = random_waypoints(&mut rng, n, dof);
        let path = PiecewisePath::spline(&times, &points, dof, boundary).unwrap();
        // s is measured from times[0].
        assert_eq!(path.knots()[0], 0.0);
        assert_close(path.duration(), times[n - 1] - times[0], 1e-15, "duration");
        for j in 0..dof {
            let y: Vec<f64> = (0..n).map(|i| points[i * dof + j]).collect();
            let reference = DenseSpline::new(&times, &y, boundary);
            for k in 0..=400 {
                let s = path.duration() * k as f64 / 400.0;
                let (q, dq, ddq) = eval(&path, s);
                let (rq, rdq, rddq) = reference.eval(times[0] + s);
                assert_close(q[j], rq, 1e-9, "q vs dense");
                assert_close(dq[j], rdq, 1e-9, "dq vs dense");
                assert_close(ddq[j], rddq, 1e-9, "ddq vs dense");
            }
        }
    }
}

#[test]
fn spline_interpolates_and_is_c2() {
    let mut rng = Rng::new(11);
    for case in 0..30 {
        let n = 3 + rng.below(15);
        let dof = 1 + rng.below(7);
        let boundary = if case % 2 == 0 { Boundary::Clamped } else { Boundary::Natural };
        let (times, points) = random_waypoints(&mut rng, n, dof);
        let path = PiecewisePath::spline(&times, &points, dof, boundary).unwrap();
        for i in 0..n {
            let s = times[i] - times[0];
            let (q, _, _) = eval(&path, s);
            for j in 0..dof {
                assert_close(q[j], points[i * dof + j], 1e-12, "passes through the waypoint");
            }
        }
        // Left and right limits at interior knots. Evaluating at the knot gives the right-hand
        // segment; the left limit is approached at knot − δ. With |q'''| = O(10) here, the
        // left-hand value differs from the limit by O(δ·10) for q'' (less for q, q').
        for i in 1..n - 1 {
            let knot = path.knots()[i];
            let delta = 1e-7;
            let (ql, dql, ddql) = eval(&path, knot - delta);
            let (qr, dqr, ddqr) = eval(&path, knot);
            let (qr2, dqr2, ddqr2) = eval(&path, knot + delta);
            for j in 0..dof {
                // Right limit from knot + δ must agree with the value at the knot too.
                assert_close(qr2[j], qr[j], 1e-5, "q right");
                assert_close(dqr2[j], dqr[j], 1e-5, "q' right");
                assert_close(ddqr2[j], ddqr[j], 1e-4, "q'' right");
                assert_close(ql[j], qr[j], 1e-5, "q continuous");
                assert_close(dql[j], dqr[j], 1e-5, "q' continuous");
                assert_close(ddql[j], ddqr[j], 1e-4, "q'' continuous");
            }
        }
        let ends = [0.0, path.duration()];
        for s in ends {
            let (_, dq, ddq) = eval(&path, s);
            for j in 0..dof {
                match boundary {
                    Boundary::Clamped => {
                        assert!(dq[j].abs() < 1e-10, "clamped end velocity {}", dq[j])
                    }
                    Boundary::Natural => {
                        assert!(ddq[j].abs() < 1e-10, "natural end acceleration {}", ddq[j])
                    }
                }
            }
        }
    }
}

/// Two waypoints, by hand: clamped is the cubic y0 + Δ(3τ² − 2τ³), natural is the straight line.
#[test]
fn two_point_splines_by_hand() {
    let clamped = PiecewisePath::spline(&[1.0, 3.0], &[2.0, 6.0], 1, Boundary::Clamped).unwrap();
    let natural = PiecewisePath::spline(&[1.0, 3.0], &[2.0, 6.0], 1, Boundary::Natural).unwrap();
    for k in 0..=20 {
        let tau = k as f64 / 20.0;
        let (q, dq, ddq) = eval(&clamped, 2.0 * tau);
        assert_close(q[0], 2.0 + 4.0 * (3.0 * tau * tau - 2.0 * tau.powi(3)), 1e-13, "clamped q");
        assert_close(dq[0], 4.0 * (6.0 * tau - 6.0 * tau * tau) / 2.0, 1e-12, "clamped dq");
        assert_close(ddq[0], 4.0 * (6.0 - 12.0 * tau) / 4.0, 1e-12, "clamped ddq");
        let (q, dq, ddq) = eval(&natural, 2.0 * tau);
        assert_close(q[0], 2.0 + 4.0 * tau, 1e-13, "natural q");
        assert_close(dq[0], 2.0, 1e-13, "natural dq");
        assert!(ddq[0].abs() < 1e-12);
    }
}

// ----------------------------------------------------------------------------------------------
// Sampled paths

/// A quintic polynomial and its derivatives.
fn poly5(c: &[f64; 6], s: f64) -> (f64, f64, f64) {
    let q = c.iter().rev().fold(0.0, |acc, &ci| acc * s + ci);
    let dq = (1..6).rev().fold(0.0, |acc, i| acc * s + i as f64 * c[i]);
    let ddq = (2..6).rev().fold(0.0, |acc, i| acc * s + (i * (i - 1)) as f64 * c[i]);
    (q, dq, ddq)
}

#[test]
fn sampled_path_reproduces_samples_and_quintics() {
    let mut rng = Rng::new(3);
    for _ in 0..30 {
        let dof = 1 + rng.below(4);
        let n = 2 + rng.below(10);
        let mut s = vec![0.0];
        for _ in 1..n {
            let last = *s.last().unwrap();
            s.push(last + rng.uniform(0.05, 0.7));
        }
        let polys: Vec<[f64; 6]> = (0..dof).map(|_| std::array::from_fn(|_| rng.uniform(-1.0, 1.0))).collect();
        let (mut q, mut dq, mut ddq) = (vec![], vec![], vec![]);
        for &si in &s {
            for c in &polys {
                let (a, b, d) = poly5(c, si);
                q.push(a);
                dq.push(b);
                ddq.push(d);
            }
        }
        let path = PiecewisePath::sampled(&s, &q, &dq, &ddq, dof).unwrap();
        // At the samples: exactly the given values.
        for (i, &si) in s.iter().enumerate() {
            let (pq, pdq, pddq) = eval(&path, si);
            for j in 0..dof {
                assert_close(pq[j], q[i * dof + j], 1e-12, "sample q");
                assert_close(pdq[j], dq[i * dof + j], 1e-10, "sample dq");
                assert_close(pddq[j], ddq[i * dof + j], 1e-9, "sample ddq");
            }
        }
        // Between samples: the unique quintic through both ends is the polynomial itself.
        for _ in 0..200 {
            let x = rng.uniform(0.0, path.duration());
            let (pq, pdq, pddq) = eval(&path, x);
            for (j, c) in polys.iter().enumerate() {
                let (a, b, d) = poly5(c, x);
                let scale = 1.0 + s[n - 1].powi(5);
                assert!((pq[j] - a).abs() <= 1e-10 * scale, "quintic reproduced: {} vs {a}", pq[j]);
                assert!((pdq[j] - b).abs() <= 1e-9 * scale, "dq: {} vs {b}", pdq[j]);
                assert!((pddq[j] - d).abs() <= 1e-8 * scale, "ddq: {} vs {d}", pddq[j]);
            }
        }
    }
}

/// A sampled path with times not starting at zero is shifted like the spline.
#[test]
fn sampled_path_is_measured_from_the_first_sample() {
    let path = PiecewisePath::sampled(&[2.0, 3.0], &[0.0, 1.0], &[1.0, 1.0], &[0.0, 0.0], 1).unwrap();
    assert_eq!(path.knots(), &[0.0, 1.0]);
    let (q, dq, ddq) = eval(&path, 0.25);
    assert_close(q[0], 0.25, 1e-15, "line q");
    assert_close(dq[0], 1.0, 1e-14, "line dq");
    assert!(ddq[0].abs() < 1e-13);
}

// ----------------------------------------------------------------------------------------------
// Bad input

#[track_caller]
fn expect_err<T: std::fmt::Debug>(r: trajscale::Result<T>, want: Error) {
    match r {
        Err(e) => {
            assert_eq!(e, want);
            assert!(e.to_string().contains(want.field()), "message {e} names the field");
        }
        Ok(v) => panic!("expected {want:?}, got Ok({v:?})"),
    }
}

#[test]
fn bad_input_is_a_typed_error_naming_the_field() {
    let nan = f64::NAN;
    // Quintic.
    let e = PiecewisePath::quintic(&[0.0], &[1.0], 0.0).unwrap_err();
    assert!(matches!(e, Error::InvalidConfig { field: "duration", .. }), "{e:?}");
    assert_eq!(PiecewisePath::quintic(&[0.0], &[1.0], -1.0).unwrap_err().field(), "duration");
    assert_eq!(PiecewisePath::quintic(&[0.0], &[1.0], nan).unwrap_err().field(), "duration");
    expect_err(
        PiecewisePath::quintic(&[0.0, 1.0], &[1.0], 1.0),
        Error::SizeMismatch { field: "q1", expected: 2, got: 1 },
    );
    expect_err(PiecewisePath::quintic(&[0.0, nan], &[1.0, 1.0], 1.0), Error::NonFinite { field: "q0", index: 1 });
    expect_err(PiecewisePath::quintic(&[0.0], &[f64::INFINITY], 1.0), Error::NonFinite { field: "q1", index: 0 });
    let e = PiecewisePath::quintic(&[], &[], 1.0).unwrap_err();
    assert!(matches!(e, Error::InvalidConfig { field: "q0", .. }), "{e:?}");

    // Spline.
    let b = Boundary::Clamped;
    expect_err(PiecewisePath::spline(&[0.0], &[1.0], 1, b), Error::TooFewPoints { field: "times", min: 2, got: 1 });
    expect_err(PiecewisePath::spline(&[], &[], 1, b), Error::TooFewPoints { field: "times", min: 2, got: 0 });
    expect_err(
        PiecewisePath::spline(&[0.0, 1.0, 1.0], &[0.0; 3], 1, b),
        Error::NotIncreasing { field: "times", index: 2 },
    );
    expect_err(
        PiecewisePath::spline(&[0.0, 2.0, 1.0], &[0.0; 3], 1, b),
        Error::NotIncreasing { field: "times", index: 2 },
    );
    expect_err(PiecewisePath::spline(&[0.0, nan], &[0.0; 2], 1, b), Error::NonFinite { field: "times", index: 1 });
    expect_err(
        PiecewisePath::spline(&[0.0, 1.0], &[0.0; 3], 2, b),
        Error::SizeMismatch { field: "points", expected: 4, got: 3 },
    );
    expect_err(
        PiecewisePath::spline(&[0.0, 1.0], &[0.0, 1.0, nan, 2.0], 2, b),
        Error::NonFinite { field: "points", index: 2 },
    );
    let e = PiecewisePath::spline(&[0.0, 1.0], &[], 0, b).unwrap_err();
    assert!(matches!(e, Error::InvalidConfig { field: "dof", .. }), "{e:?}");

    // Sampled.
    let s = [0.0, 1.0];
    let ok = [0.0, 1.0];
    assert!(PiecewisePath::sampled(&s, &ok, &ok, &ok, 1).is_ok());
    expect_err(
        PiecewisePath::sampled(&[0.0], &[0.0], &[0.0], &[0.0], 1),
        Error::TooFewPoints { field: "s", min: 2, got: 1 },
    );
    expect_err(PiecewisePath::sampled(&[1.0, 0.0], &ok, &ok, &ok, 1), Error::NotIncreasing { field: "s", index: 1 });
    expect_err(
        PiecewisePath::sampled(&s, &[0.0], &ok, &ok, 1),
        Error::SizeMismatch { field: "q", expected: 2, got: 1 },
    );
    expect_err(
        PiecewisePath::sampled(&s, &ok, &[0.0], &ok, 1),
        Error::SizeMismatch { field: "dq", expected: 2, got: 1 },
    );
    expect_err(
        PiecewisePath::sampled(&s, &ok, &ok, &[0.0, 0.0, 0.0], 1),
        Error::SizeMismatch { field: "ddq", expected: 2, got: 3 },
    );
    expect_err(PiecewisePath::sampled(&s, &[nan, 0.0], &ok, &ok, 1), Error::NonFinite { field: "q", index: 0 });
    expect_err(PiecewisePath::sampled(&s, &ok, &[0.0, nan], &ok, 1), Error::NonFinite { field: "dq", index: 1 });
    expect_err(
        PiecewisePath::sampled(&s, &ok, &ok, &[f64::NEG_INFINITY, 0.0], 1),
        Error::NonFinite { field: "ddq", index: 0 },
    );
    let e = PiecewisePath::sampled(&s, &[], &[], &[], 0).unwrap_err();
    assert!(matches!(e, Error::InvalidConfig { field: "dof", .. }), "{e:?}");

    // Checked evaluation.
    let path = PiecewisePath::quintic(&[0.0, 0.0], &[1.0, 1.0], 1.0).unwrap();
    let (mut a, mut b2, mut c) = (vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]);
    let mut short = vec![0.0; 1];
    expect_err(
        path.evaluate(0.5, &mut short, &mut b2, &mut c),
        Error::SizeMismatch { field: "q", expected: 2, got: 1 },
    );
    expect_err(
        path.evaluate(0.5, &mut a, &mut short, &mut c),
        Error::SizeMismatch { field: "dq", expected: 2, got: 1 },
    );
    expect_err(
        path.evaluate(0.5, &mut a, &mut b2, &mut short),
        Error::SizeMismatch { field: "ddq", expected: 2, got: 1 },
    );
    // The unchecked call never panics on short buffers.
    path.eval(0.5, &mut short, &mut [], &mut c);
}

/// A boxed trait object behaves like the path it holds.
#[test]
fn boxed_path_forwards() {
    let path = PiecewisePath::quintic(&[0.0], &[2.0], 4.0).unwrap();
    let boxed: Box<dyn Path> = Box::new(path.clone());
    assert_eq!(boxed.dof(), 1);
    assert_eq!(boxed.duration(), 4.0);
    assert_eq!(eval(&boxed, 1.3), eval(&path, 1.3));
}

#[test]
fn time_scaled_path_is_the_same_geometry_faster() {
    let times = [0.0, 0.3, 1.0, 2.0];
    let points = [0.0, 1.0, 0.5, -0.5, 2.0, 0.0, 1.0, 1.0];
    let path = PiecewisePath::spline(&times, &points, 2, Boundary::Clamped).unwrap();
    let rate = 1.7;
    let fast = path.time_scaled(rate).unwrap();
    assert!((fast.duration() - 2.0 / rate).abs() < 1e-15);
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let (mut p, mut dp, mut ddp) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for k in 0..=50 {
        let t = fast.duration() * k as f64 / 50.0;
        fast.eval(t, &mut q, &mut dq, &mut ddq);
        path.eval(rate * t, &mut p, &mut dp, &mut ddp);
        for j in 0..2 {
            assert!((q[j] - p[j]).abs() < 1e-12);
            assert!((dq[j] - rate * dp[j]).abs() < 1e-11);
            assert!((ddq[j] - rate * rate * ddp[j]).abs() < 1e-9);
        }
    }
    assert!(matches!(path.time_scaled(0.0), Err(Error::InvalidConfig { field: "rate", .. })));
}
