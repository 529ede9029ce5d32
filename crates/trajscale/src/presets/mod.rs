//! Presets: ready-made pieces of experiments, the only layer that may use every other one. Today
//! the paper's (Szádeczky-Kardoss & Kiss, INES 2006): its circle task on the positioning tool and
//! its controller settings. Its runs are data: the scenario files `paper_sim1` and `paper_sim2`.

mod paper_task;

pub use paper_task::{paper_controller_config, ComState, JointSamples, PaperTask, MAX_PATH_SAMPLES};
