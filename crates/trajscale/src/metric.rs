//! Error metrics: where the tracking error is measured (joint or task space) and its scale.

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

forward_task_map!(Box, Arc);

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
