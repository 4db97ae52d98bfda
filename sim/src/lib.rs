//! # alsm-sim: the arm world and the paper's experiments
//!
//! The host-side companion of the `alsm` core. It rebuilds the simulated world of
//! Baraglia, Nagai and Asada (Sec. III-IV) and runs their experiments through the core's
//! Rust API. The modules follow the data:
//! 1. [`world`]: the two arms, their kinematics and joint limits, the objects and their
//!    placement, and smooth noisy reaches.
//! 2. [`vision`]: STO (eq. 7) from the moving hand: what the network sees.
//! 3. [`protocol`]: one run: learning with the robot's hand, testing on the experimenter's,
//!    in settings A-D, and the per-run metrics and diagnostics; [`choices`]: the open
//!    choices of the protocol as two-level factors, for `alsm-sim sensitivity`.
//! 4. [`spec`]: every run's spec, from a sweep seed, the run's coordinates and the network
//!    it runs; [`rng`]: the seeds and the world's generator; [`table1`]: the LR and CL
//!    settings by name; [`setup`]: the network's size and values and the world, the
//!    defaults or an experiment file's.
//! 5. [`runner`]: the one parallel runner (threads, progress bar, results in job order).
//! 6. [`experiments`]: the sweep (Fig. 9 and 10), `compare` (the improved profile and its
//!    ablation), `baselines` and `fixed` (the fixed-point step), each a list of jobs for the
//!    runner.
//! 7. [`models`]: ridge regression and an echo-state network, and [`recorder`], the run
//!    recorded for them.
//! 8. [`metrics`]: means, confidence intervals and the Env / !Env groups.
//! 9. [`report`]: every CSV, markdown and plot file and the printed tables; [`output`]
//!    writes them all or nothing.
//! 10. [`trace`] and [`render`]: one run exported for the C replay, and drawn.
//!
//! Every value the paper leaves open is a named constant in the module that uses it.

pub mod choices;
pub mod experiments;
pub mod metrics;
pub mod models;
pub mod output;
pub mod protocol;
pub mod recorder;
pub mod render;
pub mod report;
pub mod rng;
pub mod runner;
pub mod setup;
pub mod spec;
pub mod table1;
pub mod trace;
pub mod vision;
pub mod world;
