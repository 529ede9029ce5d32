//! Presets: ready-made experiments, the only layer that may use every other one. Today the
//! paper's (Szádeczky-Kardoss & Kiss, INES 2006): its circle task on the positioning tool, its
//! controller settings and its runs.

mod paper;
mod paper_task;

pub use paper::{paper_controller_config, PaperRun, Timing};
pub use paper_task::{ComState, JointSamples, PaperTask, MAX_PATH_SAMPLES};
