//! The error objectives a run's figures of merit offer (`--metric` of every command): one table,
//! which the bindings export and read their names and values from.

use crate::run::Metrics;

/// The error objectives, all minimised, each with its value in a run's [`Metrics`]: in the run's
/// error unit for the errors, [s] for `saturation_time`, [m] for `path_length`. The first is the
/// default objective (the first half of the motion holds the start transient).
pub const METRICS: [(&str, fn(&Metrics) -> f64); 5] = [
    ("max_error_2nd_half", |m| m.max_error_2nd_half),
    ("max_error", |m| m.max_error),
    ("rms_error", |m| m.rms_error),
    ("saturation_time", |m| m.saturation_time),
    ("path_length", |m| m.path_length),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_metric_reads_the_summary_field_of_its_name() {
        // A struct literal without `..`: a field added to the summary fails to compile here, so
        // whoever adds it decides whether it is an objective.
        let m = Metrics {
            travel_time: 1.0,
            finished: true,
            max_error: 2.0,
            max_error_2nd_half: 3.0,
            rms_error: 4.0,
            non_finite_errors: 0,
            path_length: 5.0,
            max_torque: vec![7.0],
            saturation_time: 6.0,
        };
        let read: Vec<(&str, f64)> = METRICS.iter().map(|(name, value)| (*name, value(&m))).collect();
        let expected = [
            ("max_error_2nd_half", 3.0),
            ("max_error", 2.0),
            ("rms_error", 4.0),
            ("saturation_time", 6.0),
            ("path_length", 5.0),
        ];
        assert_eq!(read, expected);
    }
}
