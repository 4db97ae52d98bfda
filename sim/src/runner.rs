//! The one parallel runner every experiment uses: a rayon pool of `--threads` workers and a
//! progress bar on stderr.
//!
//! Determinism does not depend on scheduling: each job carries everything its run depends
//! on (its seed derives from its coordinates, see `spec`), every run owns its network and
//! world, and the results are collected in the order of the jobs, not the order in which
//! they finish. So 1 thread and N threads give the same results in the same order.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// A pool of worker threads, with or without a progress bar, that another thread can stop
/// ([`Runner::stop`]).
pub struct Runner {
    pool: rayon::ThreadPool,
    progress: bool,
    stopped: AtomicBool,
}

impl Runner {
    /// `threads` workers (None: rayon's default, one per core); a progress bar if
    /// `progress` (indicatif draws nothing when stderr is not a terminal).
    pub fn new(threads: Option<usize>, progress: bool) -> Result<Self, String> {
        let mut builder = rayon::ThreadPoolBuilder::new();
        if let Some(t) = threads {
            builder = builder.num_threads(t);
        }
        let pool = builder
            .build()
            .map_err(|e| format!("cannot start threads: {e}"))?;
        Ok(Runner {
            pool,
            progress,
            stopped: AtomicBool::new(false),
        })
    }

    /// How many workers the pool has.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Stops the runner from any thread (the Python package's, on Ctrl-C): the jobs that
    /// have started finish, no other starts, and [`Runner::map`] returns an error. A stopped
    /// runner runs no more jobs.
    pub fn stop(&self) {
        self.stopped.store(true, Ordering::Relaxed);
    }

    /// `f` on every job, in parallel; the results in the order of `jobs`.
    pub fn map<J, T, F>(&self, jobs: &[J], f: F) -> Result<Vec<T>, String>
    where
        J: Sync,
        T: Send,
        F: Fn(&J) -> Result<T, alsm::Error> + Sync,
    {
        let bar = self.bar(jobs.len());
        // An indexed parallel iterator collects in index order whatever the schedule.
        let results: Result<Vec<T>, Failed> = self.pool.install(|| {
            jobs.par_iter()
                .map(|j| {
                    if self.stopped.load(Ordering::Relaxed) {
                        return Err(Failed::Stopped);
                    }
                    let r = f(j).map_err(Failed::Core);
                    bar.inc(1);
                    r
                })
                .collect()
        });
        bar.finish_and_clear();
        results.map_err(|e| match e {
            Failed::Core(e) => format!("a run failed in the core: {e:?}"),
            Failed::Stopped => "stopped before every run was done".to_string(),
        })
    }

    fn bar(&self, len: usize) -> ProgressBar {
        if !self.progress {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::new(len as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{bar:40} {pos}/{len} runs, {elapsed_precise} elapsed, ETA {eta}",
        ) {
            bar.set_style(style);
        }
        bar
    }
}

/// Why [`Runner::map`] did not finish.
enum Failed {
    Core(alsm::Error),
    Stopped,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_order_is_the_jobs_whatever_the_thread_count() {
        let jobs: Vec<u64> = (0..500).collect();
        // Uneven work, so that with several workers the jobs finish out of order.
        let work = |&j: &u64| -> Result<u64, alsm::Error> {
            let mut x = j;
            for _ in 0..(j % 7) * 2000 {
                x = crate::rng::mix64(x);
            }
            Ok(x)
        };
        let one = Runner::new(Some(1), false).unwrap();
        let four = Runner::new(Some(4), false).unwrap();
        assert_eq!(one.threads(), 1);
        assert_eq!(four.threads(), 4);
        let a = one.map(&jobs, work).unwrap();
        assert_eq!(a, four.map(&jobs, work).unwrap());
        assert_eq!(a[3], work(&3).unwrap());
    }

    #[test]
    fn a_failed_run_is_an_error() {
        let r = Runner::new(Some(2), false).unwrap();
        let e = r
            .map(&[0usize, 1, 2], |&j| {
                if j == 1 {
                    Err(alsm::Error::Config)
                } else {
                    Ok(j)
                }
            })
            .unwrap_err();
        assert!(e.contains("failed in the core"), "{e}");
    }

    #[test]
    fn a_stopped_runner_starts_no_more_jobs() {
        use std::sync::atomic::AtomicUsize;
        let r = Runner::new(Some(1), false).unwrap();
        let started = AtomicUsize::new(0);
        // One worker takes the jobs in order: the job that stops the runner is the last.
        let e = r
            .map(&[0usize, 1, 2, 3, 4, 5], |&j| {
                started.fetch_add(1, Ordering::Relaxed);
                if j == 2 {
                    r.stop();
                }
                Ok(j)
            })
            .unwrap_err();
        assert!(e.contains("stopped"), "{e}");
        assert_eq!(started.load(Ordering::Relaxed), 3);
        // And it stays stopped.
        assert!(r.map(&[0usize], |&j| Ok(j)).is_err());
    }
}
