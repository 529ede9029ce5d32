//! Nearest path point search (Section V-C): a precomputed grid of path points in a bounding-box
//! tree, searched over an index window, then refined locally on the continuous path.

use crate::error::{Error, Result};

/// Points per leaf of the tree.
const LEAF: usize = 8;
/// Golden-section iterations of the local refinement (interval shrinks by 0.618 each).
const REFINE_ITERATIONS: usize = 24;

/// Settings of the nearest-point modification.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearestConfig {
    /// How far back of `s_c` the search may go [s] (0: the reference never steps back).
    pub back: f64,
    /// How far ahead of `s_c` the search may go [s] (infinite: the rest of the path).
    pub ahead: f64,
    /// Number of grid samples over the path (≥ 2).
    pub samples: usize,
}

impl Default for NearestConfig {
    fn default() -> Self {
        Self { back: 0.0, ahead: f64::INFINITY, samples: 1000 }
    }
}

impl NearestConfig {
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
    /// Samples `point_at(s, out)` at `samples` uniform `s` over `[0, duration]`.
    pub fn build(duration: f64, samples: usize, dim: usize, mut point_at: impl FnMut(f64, &mut [f64])) -> Self {
        let step = duration / (samples - 1) as f64;
        let mut points = vec![0.0; samples * dim];
        for (i, p) in points.chunks_exact_mut(dim).enumerate() {
            point_at(i as f64 * step, p);
        }
        let leaves = samples.div_ceil(LEAF).next_power_of_two();
        let mut grid = Self { dim, step, count: samples, points, leaves, boxes: Vec::new() };
        grid.build_boxes();
        grid
    }

    fn build_boxes(&mut self) {
        let dim = self.dim;
        let empty: Vec<f64> = [vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]].concat();
        self.boxes = empty.repeat(2 * self.leaves);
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
        let hi = hi.min(self.count - 1);
        let mut best = (lo.min(hi), f64::INFINITY);
        self.search(1, 0, self.leaves * LEAF, x, lo, hi, &mut best);
        best
    }

    #[allow(clippy::too_many_arguments)]
    fn search(&self, node: usize, first: usize, end: usize, x: &[f64], lo: usize, hi: usize, best: &mut (usize, f64)) {
        if end <= lo || first > hi || self.box_distance2(node, x) >= best.1 {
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
        if self.box_distance2(left, x) <= self.box_distance2(right, x) {
            self.search(left, first, mid, x, lo, hi, best);
            self.search(right, mid, end, x, lo, hi, best);
        } else {
            self.search(right, mid, end, x, lo, hi, best);
            self.search(left, first, mid, x, lo, hi, best);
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
    /// nearest sample, refined by golden-section search of `distance2(s)` between its neighbours.
    pub fn nearest_s(&self, x: &[f64], s_lo: f64, s_hi: f64, mut distance2: impl FnMut(f64) -> f64) -> f64 {
        let lo = (s_lo / self.step).ceil().max(0.0) as usize;
        let hi = ((s_hi / self.step).floor().max(0.0) as usize).min(self.count - 1);
        if lo > hi {
            // The window lies between two samples: refine inside it directly.
            return golden_section(s_lo, s_hi, &mut distance2);
        }
        let (i, _) = self.nearest_index(x, lo, hi);
        let a = ((i as f64 - 1.0) * self.step).max(s_lo);
        let b = ((i as f64 + 1.0) * self.step).min(s_hi);
        golden_section(a, b, &mut distance2)
    }
}

/// Minimizer of `f` over `[a, b]` by golden-section search (compared with both ends).
fn golden_section(mut a: f64, mut b: f64, f: &mut impl FnMut(f64) -> f64) -> f64 {
    let (a0, b0) = (a, b);
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - ratio * (b - a);
    let mut x2 = a + ratio * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..REFINE_ITERATIONS {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - ratio * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + ratio * (b - a);
            f2 = f(x2);
        }
    }
    let mid = 0.5 * (a + b);
    [a0, b0, mid].into_iter().map(|s| (f(s), s)).fold((f64::INFINITY, mid), |best, c| if c.0 < best.0 { c } else { best }).1
}
