//! Nearest path point search (Section V-C): a precomputed grid of path points in a bounding-box
//! tree, searched over an index window, then refined locally on the continuous path.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{Error, Result};

/// Points per leaf of the tree.
const LEAF: usize = 8;
/// Most evaluations of the local refinement (Brent's method converges in far fewer).
const REFINE_ITERATIONS: usize = 40;
/// Most values (`samples · dim`) a grid may hold: 2²⁷ `f64`, 1 GiB (plus its tree, half as much).
pub const MAX_GRID_VALUES: usize = 1 << 27;

/// Settings of the nearest-point modification (in files `back`, `ahead`, `samples`, each
/// defaulted; `ahead` absent or `null` is infinite).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NearestConfig {
    /// How far back of `s_c` the search may go [s] (0: the reference never steps back).
    pub back: f64,
    /// How far ahead of `s_c` the search may go [s] (infinite: the rest of the path).
    #[serde(serialize_with = "infinite_as_none", deserialize_with = "none_as_infinite")]
    pub ahead: f64,
    /// Number of grid samples over the path (in `2..=NearestConfig::MAX_SAMPLES`; a file may
    /// write it as an integer-valued float, as grids give).
    #[serde(deserialize_with = "crate::whole::usize")]
    pub samples: usize,
}

impl Default for NearestConfig {
    fn default() -> Self {
        Self { back: 0.0, ahead: f64::INFINITY, samples: 1000 }
    }
}

/// An infinite value written as none (JSON has no infinity).
fn infinite_as_none<S: Serializer>(v: &f64, out: S) -> std::result::Result<S::Ok, S::Error> {
    v.is_finite().then_some(*v).serialize(out)
}

/// None read as infinite.
fn none_as_infinite<'de, D: Deserializer<'de>>(input: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(input)?.unwrap_or(f64::INFINITY))
}

impl NearestConfig {
    /// Most grid samples: the local refinement makes a finer grid pointless, and a size a user
    /// mistypes must be an error, not an allocation that aborts the process.
    pub const MAX_SAMPLES: usize = 1_000_000;

    /// Checks the ranges; the error names the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.back >= 0.0 && self.back.is_finite()) {
            return Err(Error::invalid("back", format!("must be finite and >= 0, got {}", self.back)));
        }
        if !(self.ahead >= 0.0) {
            return Err(Error::invalid("ahead", format!("must be >= 0, got {}", self.ahead)));
        }
        if self.samples < 2 {
            return Err(Error::TooFewPoints { field: "samples", min: 2, got: self.samples });
        }
        if self.samples > Self::MAX_SAMPLES {
            return Err(Error::invalid(
                "samples",
                format!("must be at most {}, got {}", Self::MAX_SAMPLES, self.samples),
            ));
        }
        Ok(())
    }
}

/// Uniform grid of path points `p(s_i)`, `s_i = i·step`, with a tree of bounding boxes.
#[derive(Debug, Clone)]
pub struct NearestGrid {
    dim: usize,
    step: f64,
    count: usize,
    points: Vec<f64>,
    /// Number of leaves of the complete binary tree (a power of two).
    leaves: usize,
    /// Per node `2·dim` values: the box's lower then upper corner. Node 1 is the root.
    boxes: Vec<f64>,
}

impl NearestGrid {
    /// Samples `point_at(s, out)` at `samples` (≥ 2) uniform `s` over `[0, duration]`; fails,
    /// naming `samples`, if `samples · dim` exceeds [`MAX_GRID_VALUES`] or cannot be allocated.
    pub fn build(duration: f64, samples: usize, dim: usize, mut point_at: impl FnMut(f64, &mut [f64])) -> Result<Self> {
        if samples < 2 {
            return Err(Error::TooFewPoints { field: "samples", min: 2, got: samples });
        }
        let too_large =
            || Error::invalid("samples", format!("a grid of {samples} points of dimension {dim} is too large"));
        let values = samples.checked_mul(dim).filter(|&n| n <= MAX_GRID_VALUES).ok_or_else(too_large)?;
        let leaves = samples.div_ceil(LEAF).next_power_of_two();
        let mut points = Vec::new();
        let mut boxes = Vec::new();
        points.try_reserve_exact(values).map_err(|_| too_large())?;
        boxes.try_reserve_exact(4 * leaves * dim).map_err(|_| too_large())?;
        let step = duration / (samples - 1) as f64;
        points.resize(values, 0.0);
        for (i, p) in points.chunks_exact_mut(dim.max(1)).enumerate() {
            point_at(i as f64 * step, p);
        }
        let mut grid = Self { dim, step, count: samples, points, leaves, boxes };
        grid.build_boxes();
        Ok(grid)
    }

    fn build_boxes(&mut self) {
        let dim = self.dim;
        let empty: Vec<f64> = [vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]].concat();
        for _ in 0..2 * self.leaves {
            self.boxes.extend_from_slice(&empty);
        }
        for leaf in 0..self.leaves {
            let node = self.leaves + leaf;
            for i in (leaf * LEAF)..((leaf + 1) * LEAF).min(self.count) {
                for d in 0..dim {
                    let v = self.points[i * dim + d];
                    let b = &mut self.boxes[node * 2 * dim..(node + 1) * 2 * dim];
                    b[d] = b[d].min(v);
                    b[dim + d] = b[dim + d].max(v);
                }
            }
        }
        for node in (1..self.leaves).rev() {
            for d in 0..2 * dim {
                let (l, r) = (self.boxes[2 * node * 2 * dim + d], self.boxes[(2 * node + 1) * 2 * dim + d]);
                self.boxes[node * 2 * dim + d] = if d < dim { l.min(r) } else { l.max(r) };
            }
        }
    }

    /// Grid spacing in `s` [s].
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Index of the grid point nearest to `x` among indices `lo..=hi`, and its squared distance.
    pub fn nearest_index(&self, x: &[f64], lo: usize, hi: usize) -> (usize, f64) {
        self.nearest_index_from(x, lo, hi, None)
    }

    /// [`NearestGrid::nearest_index`] starting from a guess (e.g. the last answer): its distance
    /// is the first bound, so the search prunes more, and the answer is the same.
    pub fn nearest_index_from(&self, x: &[f64], lo: usize, hi: usize, guess: Option<usize>) -> (usize, f64) {
        let hi = hi.min(self.count - 1);
        let mut best = match guess {
            Some(i) if i >= lo && i <= hi => (i, self.point_distance2(i, x)),
            _ => (lo.min(hi), f64::INFINITY),
        };
        self.search(1, 0, self.leaves * LEAF, self.box_distance2(1, x), x, lo, hi, &mut best);
        best
    }

    /// Branch and bound over the subtree `node` covering indices `first..end`, whose box is at
    /// squared distance `bound` from `x`.
    #[allow(clippy::too_many_arguments)]
    fn search(
        &self,
        node: usize,
        first: usize,
        end: usize,
        bound: f64,
        x: &[f64],
        lo: usize,
        hi: usize,
        best: &mut (usize, f64),
    ) {
        if end <= lo || first > hi || bound >= best.1 {
            return;
        }
        if node >= self.leaves {
            for i in first.max(lo)..end.min(hi + 1).min(self.count) {
                let d2 = self.point_distance2(i, x);
                if d2 < best.1 {
                    *best = (i, d2);
                }
            }
            return;
        }
        let mid = (first + end) / 2;
        let (left, right) = (2 * node, 2 * node + 1);
        let (to_left, to_right) = (self.box_distance2(left, x), self.box_distance2(right, x));
        if to_left <= to_right {
            self.search(left, first, mid, to_left, x, lo, hi, best);
            self.search(right, mid, end, to_right, x, lo, hi, best);
        } else {
            self.search(right, mid, end, to_right, x, lo, hi, best);
            self.search(left, first, mid, to_left, x, lo, hi, best);
        }
    }

    fn box_distance2(&self, node: usize, x: &[f64]) -> f64 {
        let b = &self.boxes[node * 2 * self.dim..(node + 1) * 2 * self.dim];
        let (lower, upper) = b.split_at(self.dim);
        x.iter()
            .zip(lower.iter().zip(upper))
            .map(|(&v, (&l, &u))| {
                let gap = (l - v).max(v - u).max(0.0);
                gap * gap
            })
            .sum()
    }

    fn point_distance2(&self, i: usize, x: &[f64]) -> f64 {
        let p = &self.points[i * self.dim..(i + 1) * self.dim];
        p.iter().zip(x).map(|(a, b)| (a - b) * (a - b)).sum()
    }

    /// Original time of the path point nearest to `x` within `[s_lo, s_hi]` [s]: the grid's
    /// nearest sample, refined by Brent's minimization of `distance2(s)` between its neighbours.
    /// `guess` [s] (e.g. the last answer, NaN for none) only speeds up the search.
    pub fn nearest_s(&self, x: &[f64], s_lo: f64, s_hi: f64, guess: f64, mut distance2: impl FnMut(f64) -> f64) -> f64 {
        let lo = (s_lo / self.step).ceil().max(0.0) as usize;
        let hi = ((s_hi / self.step).floor().max(0.0) as usize).min(self.count - 1);
        if lo > hi {
            // The window lies between two samples: search inside it directly.
            let mid = 0.5 * (s_lo + s_hi);
            let f = [distance2(s_lo), distance2(mid), distance2(s_hi)];
            return brent([s_lo, mid, s_hi], f, &mut distance2, self.step);
        }
        let guess = (guess / self.step).round();
        let guess = (guess >= 0.0 && guess.is_finite()).then_some(guess as usize);
        let (i, d2) = self.nearest_index_from(x, lo, hi, guess);
        // The neighbours bracket the minimum; at grid points their distances are known already.
        let (a, fa) =
            if i > lo { ((i - 1) as f64 * self.step, self.point_distance2(i - 1, x)) } else { (s_lo, distance2(s_lo)) };
        let (b, fb) =
            if i < hi { ((i + 1) as f64 * self.step, self.point_distance2(i + 1, x)) } else { (s_hi, distance2(s_hi)) };
        brent([a, i as f64 * self.step, b], [fa, d2, fb], &mut distance2, self.step)
    }
}

/// Brent's minimization of `f` over `[a, b]` from a bracket `a ≤ x ≤ b` with known values
/// (parabolic steps, the first through the bracket itself; golden-section where they fail);
/// `scale` sets the tolerance [s]. Returns the best point found (an end if it is lower).
fn brent([a0, x0, b0]: [f64; 3], [fa0, fx0, fb0]: [f64; 3], f: &mut impl FnMut(f64) -> f64, scale: f64) -> f64 {
    const GOLDEN: f64 = 0.381_966_011_250_105;
    let (edge, f_edge) = if fa0 <= fb0 { (a0, fa0) } else { (b0, fb0) };
    if f_edge < fx0 {
        // An edge of the window is lower (the robot lags behind `s_c`, say): the minimum is at
        // that edge unless the function dips between it and `x0`.
        let mid = 0.5 * (edge + x0);
        let f_mid = f(mid);
        if f_mid >= f_edge {
            return edge;
        }
        let (points, values) =
            if edge < x0 { ([edge, mid, x0], [f_edge, f_mid, fx0]) } else { ([x0, mid, edge], [fx0, f_mid, f_edge]) };
        return brent(points, values, f, scale);
    }
    let (mut a, mut b) = (a0, b0);
    // 1e-6 of a grid step: far below any position error that matters, and reached in a few
    // parabolic steps (a tighter tolerance only fights rounding at the flat minimum).
    let tol = 1e-6 * scale.max(f64::MIN_POSITIVE);
    let (mut x, mut w, mut v) = (x0, a0, b0);
    let (mut fx, mut fw, mut fv) = (fx0, fa0, fb0);
    let (mut d, mut e) = (0.0f64, b0 - a0);
    for _ in 0..REFINE_ITERATIONS {
        let xm = 0.5 * (a + b);
        if (x - xm).abs() <= 2.0 * tol - 0.5 * (b - a) {
            break;
        }
        let mut golden = true;
        if e.abs() > tol {
            let r = (x - w) * (fx - fv);
            let q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            let mut q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            if p.abs() < (0.5 * q * e).abs() && p > q * (a - x) && p < q * (b - x) {
                e = d;
                d = p / q;
                golden = false;
                if (x + d) - a < 2.0 * tol || b - (x + d) < 2.0 * tol {
                    d = tol.copysign(xm - x);
                }
            }
        }
        if golden {
            e = if x >= xm { a - x } else { b - x };
            d = GOLDEN * e;
        }
        let u = if d.abs() >= tol { x + d } else { x + tol.copysign(d) };
        let fu = f(u);
        if fu <= fx {
            if u >= x {
                a = x
            } else {
                b = x
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u
            } else {
                b = u
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    x
}
