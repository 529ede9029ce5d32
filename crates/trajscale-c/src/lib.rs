//! C ABI of trajscale: opaque handles, plain-data configurations and integer status codes.
//!
//! The header `include/trajscale.h` is generated from this crate by cbindgen and committed; the
//! test `tests/header.rs` fails when it is stale (`TRAJSCALE_BLESS=1 cargo test -p trajscale-c
//! --test header` rewrites it). Every exported function runs inside `catch_unwind`, checks every
//! pointer (NULL: `TS_ERR_NULL`) and size before it computes, and the per-tick updates allocate
//! nothing.

mod config;
mod governor;
mod pose;
mod scaler;
mod speed_aware;
mod status;
mod tracking;

pub use config::*;
pub use governor::*;
pub use pose::*;
pub use scaler::*;
pub use speed_aware::*;
pub use status::{ts_last_error_message, ts_status_string, TsStatus};
pub use status::{
    TS_CLOCK_IGNORED, TS_ERR_INTERRUPTED, TS_ERR_INVALID_CONFIG, TS_ERR_NON_FINITE, TS_ERR_NOT_INCREASING, TS_ERR_NULL,
    TS_ERR_PANIC, TS_ERR_SIZE_MISMATCH, TS_ERR_TOO_FEW_POINTS, TS_FINISHED, TS_OK, TS_WORKING,
};
pub use tracking::*;

#[cfg(test)]
mod tests {
    //! Through the exported functions, as C calls them: NULL handling and no allocation per tick.

    use super::*;
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;
    use std::ptr::{null, null_mut};

    /// Counts the allocations of the current thread (tests run on several threads).
    struct Counting;

    thread_local! {
        static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
    }

    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            System.alloc(layout)
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            System.dealloc(ptr, layout)
        }
        unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, size: usize) -> *mut u8 {
            let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
            System.realloc(ptr, layout, size)
        }
    }

    #[global_allocator]
    static ALLOCATOR: Counting = Counting;

    fn allocations() -> usize {
        ALLOCATIONS.with(Cell::get)
    }

    fn config() -> TsScalerConfig {
        ts_scaler_config_default(3.0, 0.05, ts_policy_semi_constant(0.5, 10.0, 1.05, 0.77))
    }

    fn spline(nearest: bool) -> *mut TsTrackingScaler {
        spline_with(&config(), nearest)
    }

    fn spline_with(cfg: &TsScalerConfig, nearest: bool) -> *mut TsTrackingScaler {
        let times = [0.0, 1.0, 3.0];
        let points = [0.0, 0.0, 1.0, -1.0, 2.0, 0.5];
        let mut near = ts_nearest_config_default();
        near.enabled = nearest;
        let mut h = null_mut();
        let code = unsafe {
            ts_tracking_new_spline(times.as_ptr(), points.as_ptr(), 3, 2, TS_BOUNDARY_CLAMPED, cfg, 0.1, &near, &mut h)
        };
        assert_eq!(code, TS_OK);
        h
    }

    /// Ticks `h` at 1 kHz for 5 s, the measurement lagging the reference (NaN now and then), and
    /// calls `each(k)` after tick `k`; the number of allocations meanwhile.
    fn allocations_while_driving(h: *mut TsTrackingScaler, mut each: impl FnMut(usize)) -> usize {
        let (mut q_ref, mut dq_ref, mut ddq_ref) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let mut tick = TsTick::default();
        let mut q = [0.3, -0.2];
        let before = allocations();
        for k in 0..5000 {
            q[0] = if k % 700 == 0 { f64::NAN } else { 0.9 * q_ref[0] };
            q[1] = 0.9 * q_ref[1];
            let (qp, rp, dp, ap) = (q.as_ptr(), q_ref.as_mut_ptr(), dq_ref.as_mut_ptr(), ddq_ref.as_mut_ptr());
            assert!(unsafe { ts_tracking_update(h, k as f64 * 1e-3, qp, 2, rp, dp, ap, 2, &mut tick) } >= 0);
            each(k);
        }
        allocations() - before
    }

    #[test]
    fn updates_allocate_nothing() {
        for nearest in [false, true] {
            let h = spline(nearest);
            assert_eq!(allocations_while_driving(h, |_| {}), 0, "nearest = {nearest}");
            unsafe { ts_tracking_free(h) };
        }

        let mut s = null_mut();
        assert_eq!(unsafe { ts_time_scaler_new(&config(), &mut s) }, TS_OK);
        let mut tick = TsTick::default();
        let before = allocations();
        for k in 0..5000 {
            unsafe { ts_time_scaler_update(s, k as f64 * 1e-3, (k % 30) as f64, &mut tick) };
        }
        assert_eq!(allocations(), before);
        unsafe { ts_time_scaler_free(s) };
    }

    #[test]
    fn governed_updates_allocate_nothing() {
        let cfg = TsScalerConfig { rate_accel: 2.0, rate_jerk: 20.0, ..config() };
        let h = spline_with(&cfg, false);
        let v_max = [0.8, 0.8];
        let caps = TsCapsConfig { joint_velocity: v_max.as_ptr(), joint_velocity_len: 2, ..ts_caps_config_default() };
        assert_eq!(unsafe { ts_tracking_set_caps(h, &caps) }, TS_OK);
        let (mut progress, mut factor) = (TsProgress::default(), 0.0);
        let allocated = allocations_while_driving(h, |k| unsafe {
            assert_eq!(ts_tracking_progress(h, &mut progress), TS_OK);
            assert_eq!(ts_tracking_speed_factor(h, TS_SPEED_FACTOR_PERCENT, &mut factor), TS_OK);
            match k % 1000 {
                100 => assert_eq!(ts_tracking_set_override(h, 0.4), TS_OK),
                300 => assert_eq!(ts_tracking_pause(h), TS_OK),
                600 => assert_eq!(ts_tracking_resume(h), TS_OK),
                900 => assert_eq!(ts_tracking_set_override(h, 1.0), TS_OK),
                _ => {}
            }
        });
        assert_eq!(allocated, 0);
        unsafe { ts_tracking_free(h) };
    }

    #[test]
    fn null_pointers_are_reported_not_dereferenced() {
        let mut out = 0.0;
        let mut flag = false;
        let mut tick = TsTick::default();
        let mut h = std::ptr::dangling_mut::<TsTimeScaler>(); // must be overwritten with NULL
        unsafe {
            assert_eq!(ts_time_scaler_new(null(), &mut h), TS_ERR_NULL);
            assert!(h.is_null());
            assert_eq!(ts_time_scaler_new(&config(), null_mut()), TS_ERR_NULL);
            assert_eq!(ts_time_scaler_update(null_mut(), 0.0, 0.0, &mut tick), TS_ERR_NULL);
            assert_eq!(ts_time_scaler_rate(null(), &mut out), TS_ERR_NULL);
            assert_eq!(ts_time_scaler_finished(null(), &mut flag), TS_ERR_NULL);
            assert_eq!(ts_time_scaler_reset(null_mut()), TS_ERR_NULL);
            ts_time_scaler_free(null_mut());

            let t = spline(false);
            let q = [0.0; 2];
            let mut r = [0.0; 2];
            let rp = r.as_mut_ptr();
            assert_eq!(ts_tracking_update(t, 0.0, null(), 2, rp, rp, rp, 2, &mut tick), TS_ERR_NULL);
            assert_eq!(ts_tracking_update(t, 0.0, q.as_ptr(), 2, rp, null_mut(), rp, 2, &mut tick), TS_ERR_NULL);
            assert_eq!(ts_tracking_update(t, 0.0, q.as_ptr(), 2, rp, rp, rp, 2, null_mut()), TS_ERR_NULL);
            assert_eq!(ts_tracking_update(t, 0.0, q.as_ptr(), 3, rp, rp, rp, 2, &mut tick), TS_ERR_SIZE_MISMATCH);
            assert_eq!(ts_tracking_error(t, null_mut()), TS_ERR_NULL);
            assert_eq!(ts_tracking_error(t, &mut out), TS_OK);
            assert!(out.is_nan(), "no check yet");
            ts_tracking_free(t);
            ts_tracking_free(null_mut());
        }
        let message = unsafe { std::ffi::CStr::from_ptr(ts_last_error_message()) };
        assert_eq!(message.to_str().unwrap(), "ts_tracking_error: `out` is a null pointer");
    }
}
