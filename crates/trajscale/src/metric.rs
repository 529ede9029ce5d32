//! Error metrics: where the tracking error is measured (joint or task space) and its scale.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use crate::error::{check_positive, Result};

/// A map from joint positions to the point the error is measured at (e.g. a forward
/// kinematics). Must allocate nothing in [`TaskMap::point`].
pub trait TaskMap {
    /// Number of joints the map reads.
    fn dof(&self) -> usize;
    /// Dimension of the point it writes.
    fn dim(&self) -> usize;
    /// Writes the point for joint positions `q` (`len = dof`) into `out` (`len = dim`).
    fn point(&self, q: &[f64], out: &mut [f64]);
    /// The distance between two of its points [unit of the points] that the error measures
    /// (default: Euclidean; a pose map combines a length and an angle). Allocates nothing.
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        distance(a, b)
    }
}

/// A boxed or shared map is the map.
macro_rules! forward_task_map {
    ($($pointer:ident),*) => {$(
        impl<K: TaskMap + ?Sized> TaskMap for $pointer<K> {
            fn dof(&self) -> usize {
                (**self).dof()
            }
            fn dim(&self) -> usize {
                (**self).dim()
            }
            fn point(&self, q: &[f64], out: &mut [f64]) {
                (**self).point(q, out)
            }
            fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
                (**self).distance(a, b)
            }
        }
    )*};
}

forward_task_map!(Box, Arc, Rc);

/// A task map from a closure `point(q, out)` writing the point (`len = dim`) for joint positions
/// `q` (`len = dof`), e.g. a foreign callback in the bindings; it must allocate nothing.
#[derive(Debug, Clone, Copy)]
pub struct FnMap<F> {
    /// Number of joints read.
    pub dof: usize,
    /// Dimension of the point.
    pub dim: usize,
    /// Writes the point.
    pub point: F,
}

impl<F: Fn(&[f64], &mut [f64])> TaskMap for FnMap<F> {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        (self.point)(q, out)
    }
}

/// A task map that remembers the points of the last two joint vectors it mapped: asked again for
/// the same joint positions (bit for bit), it copies the point instead of mapping again, so the
/// result is the map's own. A run's error and its trace ask for the tool point of the same
/// measured and reference positions every tick: one `Remembered` shared by both maps each once.
/// Its memory is a `RefCell` (not `Sync`): one per run, on one thread.
#[derive(Debug)]
pub struct Remembered<K> {
    map: K,
    memory: RefCell<Memory>,
}

/// The last two joint vectors (`2 × dof`) and their points (`2 × dim`), the slot written next.
#[derive(Debug)]
struct Memory {
    q: Vec<f64>,
    points: Vec<f64>,
    filled: [bool; 2],
    next: usize,
}

impl<K: TaskMap> Remembered<K> {
    /// Remembers the points of `map`.
    pub fn new(map: K) -> Self {
        let (dof, dim) = (map.dof(), map.dim());
        let memory = Memory { q: vec![0.0; 2 * dof], points: vec![0.0; 2 * dim], filled: [false; 2], next: 0 };
        Self { map, memory: RefCell::new(memory) }
    }
}

impl<K: TaskMap> TaskMap for Remembered<K> {
    fn dof(&self) -> usize {
        self.map.dof()
    }
    fn dim(&self) -> usize {
        self.map.dim()
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        let Ok(mut memory) = self.memory.try_borrow_mut() else {
            return self.map.point(q, out);
        };
        let Memory { q: known, points, filled, next } = &mut *memory;
        let (dof, dim) = (known.len() / 2, points.len() / 2);
        if q.len() != dof || out.len() != dim {
            return self.map.point(q, out);
        }
        let same = |slot: usize| {
            filled[slot] && known[slot * dof..][..dof].iter().zip(q).all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if let Some(slot) = (0..2).find(|&slot| same(slot)) {
            out.copy_from_slice(&points[slot * dim..][..dim]);
            return;
        }
        self.map.point(q, out);
        let slot = *next;
        known[slot * dof..][..dof].copy_from_slice(q);
        points[slot * dim..][..dim].copy_from_slice(out);
        filled[slot] = true;
        *next = 1 - slot;
    }
    fn distance(&self, a: &[f64], b: &[f64]) -> f64 {
        self.map.distance(a, b)
    }
}

/// The identity map: the error is measured between joint vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct JointSpace {
    /// Number of joints.
    pub dof: usize,
}

impl TaskMap for JointSpace {
    fn dof(&self) -> usize {
        self.dof
    }
    fn dim(&self) -> usize {
        self.dof
    }
    fn point(&self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(q);
    }
}

/// The error `e = 100·‖p − p_ref‖ / scale` [%] between points of a [`TaskMap`].
#[derive(Debug, Clone)]
pub struct ErrorMetric<K> {
    map: K,
    scale: f64,
}

impl<K: TaskMap> ErrorMetric<K> {
    /// `scale` is the task's length scale [unit of the map's points], e.g. the circle's radius.
    pub fn new(map: K, scale: f64) -> Result<Self> {
        check_positive("scale", scale)?;
        Ok(Self { map, scale })
    }

    /// The task map.
    pub fn map(&self) -> &K {
        &self.map
    }

    /// Length scale of the error.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Error [%] between two points (NaN where either is not finite).
    pub fn percent(&self, p: &[f64], p_ref: &[f64]) -> f64 {
        100.0 * self.map.distance(p, p_ref) / self.scale
    }
}

/// Euclidean distance between two points, without overflow or underflow of the squares (the
/// extreme but finite coordinates are rescaled, as `hypot` does).
pub fn distance(a: &[f64], b: &[f64]) -> f64 {
    let squares = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    if squares.is_finite() && squares >= f64::MIN_POSITIVE {
        return squares.sqrt();
    }
    let largest = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    if !(largest > 0.0 && largest.is_finite()) {
        return if squares.is_nan() { f64::NAN } else { largest };
    }
    largest * a.iter().zip(b).map(|(x, y)| ((x - y) / largest).powi(2)).sum::<f64>().sqrt()
}
