//! Aggregates over runs: means with intervals that fit rates (Wilson for one run's test
//! reaches, a seeded bootstrap over runs for means), permutation tests for differences, and
//! Fig. 10's Env / !Env groups.

use crate::rng::SimRng;
use alsm::{ClSetting, LrSetting};
use serde::Serialize;

/// Resamples of every bootstrap, shuffles of every permutation test, and the generator's
/// seed: fixed, so every interval and p-value is a deterministic function of the data.
pub const RESAMPLES: usize = 2000;
pub const PERMUTATIONS: usize = 10_000;
const STATS_SEED: u64 = 0x0a15_5eed;

/// The normal quantile z(0.975) of every 95% interval here.
const Z975: f64 = 1.959_963_985;

/// Wilson's 95% score interval of `k` successes in `n` trials, as shares in [0, 1]. Unlike
/// the normal approximation it stays inside [0, 1] and keeps a width at 0 or n successes.
/// (0, 1) for no trial: nothing is known.
pub fn wilson(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n, z2) = (k as f64, n as f64, Z975 * Z975);
    let p = k / n;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z975 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn mean_of(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The 2.5% and 97.5% points of `stats` (sorted here).
fn percentiles(stats: &mut [f64]) -> (f64, f64) {
    stats.sort_by(f64::total_cmp);
    let cut = stats.len() / 40;
    (stats[cut], stats[stats.len() - 1 - cut])
}

/// `RESAMPLES` means of `xs` resampled with replacement.
fn boot_means(xs: &[f64], rng: &mut SimRng) -> Vec<f64> {
    (0..RESAMPLES)
        .map(|_| (0..xs.len()).map(|_| xs[rng.below(xs.len())]).sum::<f64>() / xs.len() as f64)
        .collect()
}

/// Mean and 95% interval of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub n: usize,
    pub mean: f64,
    /// The 95% interval: the percentile bootstrap over the sample's members (each a run,
    /// i.e. a seed), NaN for n < 2; for rates, widened to hold the Wilson interval of the
    /// pooled trials ([`Estimate::of_rates`]). Both lie inside the data's range, so an
    /// interval of percentages stays inside [0, 100].
    pub low: f64,
    pub high: f64,
}

impl Estimate {
    pub fn of(xs: &[f64]) -> Self {
        let n = xs.len();
        let (mean, (low, high)) = match n {
            0 => (f64::NAN, (f64::NAN, f64::NAN)),
            1 => (xs[0], (f64::NAN, f64::NAN)),
            _ => (
                mean_of(xs),
                percentiles(&mut boot_means(xs, &mut SimRng::new(STATS_SEED))),
            ),
        };
        Estimate { n, mean, low, high }
    }

    /// The mean success in percent of runs given as (share of their trials that succeeded,
    /// trials). The bootstrap over runs sees only the spread between runs: when every run
    /// scored the same it has no width, yet each run's rate rests on a few trials. So the
    /// interval is widened to hold the Wilson interval of the pooled trials as well.
    pub fn of_rates(runs: impl IntoIterator<Item = (f64, u32)>) -> Self {
        let (mut pct, mut k, mut trials) = (Vec::new(), 0u64, 0u64);
        for (share, n) in runs {
            pct.push(100.0 * share);
            k += (share * f64::from(n)).round() as u64;
            trials += u64::from(n);
        }
        let mut e = Estimate::of(&pct);
        if e.n > 0 && trials > 0 {
            let (lo, hi) = wilson(k, trials);
            e.low = e.low.min(100.0 * lo);
            e.high = e.high.max(100.0 * hi);
            if e.low.is_nan() {
                (e.low, e.high) = (100.0 * lo, 100.0 * hi);
            }
        }
        e
    }
}

/// A difference of two means with its 95% bootstrap interval (each group resampled on its
/// own) and the two-sided permutation p-value of "no difference".
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Difference {
    pub mean: f64,
    pub low: f64,
    pub high: f64,
    pub p: f64,
}

impl Difference {
    /// mean(a) - mean(b); NaN throughout if a group is empty.
    pub fn of(a: &[f64], b: &[f64]) -> Self {
        if a.is_empty() || b.is_empty() {
            return Difference {
                mean: f64::NAN,
                low: f64::NAN,
                high: f64::NAN,
                p: f64::NAN,
            };
        }
        let mut rng = SimRng::new(STATS_SEED);
        let ma = boot_means(a, &mut rng);
        let mb = boot_means(b, &mut rng);
        let mut d: Vec<f64> = ma.iter().zip(&mb).map(|(x, y)| x - y).collect();
        let (low, high) = percentiles(&mut d);
        Difference {
            mean: mean_of(a) - mean_of(b),
            low,
            high,
            p: permutation_p(a, b, &mut rng),
        }
    }

    /// Whether the test finds a difference at the 5% level.
    pub fn significant(&self) -> bool {
        self.p < 0.05
    }
}

/// Two-sided permutation test of mean(a) = mean(b): the share of random relabellings of
/// the pooled sample whose difference of means is at least as large as the observed one
/// (counting the observed labelling, so p > 0).
fn permutation_p(a: &[f64], b: &[f64], rng: &mut SimRng) -> f64 {
    let observed = (mean_of(a) - mean_of(b)).abs();
    let mut pooled: Vec<f64> = a.iter().chain(b).copied().collect();
    let total: f64 = pooled.iter().sum();
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let mut hits = 0usize;
    for _ in 0..PERMUTATIONS {
        rng.shuffle(&mut pooled);
        let sa: f64 = pooled[..a.len()].iter().sum();
        // A relative tolerance, so that a relabelling equal to the observed one up to
        // rounding counts as "as large".
        if (sa / na - (total - sa) / nb).abs() >= observed * (1.0 - 1e-12) {
            hits += 1;
        }
    }
    (hits + 1) as f64 / (PERMUTATIONS + 1) as f64
}

/// The two readings of Fig. 10's "Env" group (docs/paper-notes.md). !Env is the same in
/// both: no adaptive parameter at all (R0-R4 with L0-L4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum EnvReading {
    /// Env: LR or CL (or both) adaptive.
    Either,
    /// Env: LR and CL both adaptive.
    Both,
}

impl EnvReading {
    pub const ALL: [EnvReading; 2] = [EnvReading::Either, EnvReading::Both];

    pub fn name(self) -> &'static str {
        match self {
            EnvReading::Either => "either",
            EnvReading::Both => "both",
        }
    }

    /// Some(true) for Env, Some(false) for !Env, None for neither group.
    pub fn group(self, lr: LrSetting, cl: ClSetting) -> Option<bool> {
        // Table I: R5/R6 and L5/L6 are the ambiguity-driven (aLSM) settings.
        let (a, b) = (lr.is_adaptive(), cl.is_adaptive());
        match self {
            EnvReading::Either if a || b => Some(true),
            EnvReading::Both if a && b => Some(true),
            _ if !a && !b => Some(false),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_by_hand() {
        // 8 of 10: centre (0.8 + 0.192) / 1.384 = 0.7167, half 0.2266 (Wilson 1927).
        let (lo, hi) = wilson(8, 10);
        assert!(
            (lo - 0.4902).abs() < 1e-3 && (hi - 0.9433).abs() < 1e-3,
            "{lo} {hi}"
        );
        // All or none right: still a width, and inside [0, 1].
        let (lo, hi) = wilson(10, 10);
        assert!(hi == 1.0 && lo > 0.6 && lo < 0.75, "{lo}");
        let (lo, hi) = wilson(0, 10);
        assert!(lo == 0.0 && hi > 0.25 && hi < 0.4, "{hi}");
        assert_eq!(wilson(0, 0), (0.0, 1.0));
    }

    #[test]
    fn bootstrap_is_seeded_and_inside_the_data() {
        // The sample behind "34.4 (-84.7 - 153.5)": two seeds at 0% and 68.8%.
        let xs = [0.0, 68.8];
        let e = Estimate::of(&xs);
        assert_eq!(e, Estimate::of(&xs));
        assert!((e.mean - 34.4).abs() < 1e-12);
        assert!(e.low >= 0.0 && e.high <= 68.8 && e.low < e.mean && e.mean < e.high);
        assert!(Estimate::of(&[1.0]).low.is_nan());
        // A wide spread of rates: the interval lies inside [0, 100] and around the mean.
        let rates: Vec<f64> = (0..30)
            .map(|i| if i % 3 == 0 { 0.0 } else { 100.0 })
            .collect();
        let e = Estimate::of(&rates);
        assert!(
            e.low > 45.0 && e.high < 85.0 && e.low < e.mean && e.mean < e.high,
            "{e:?}"
        );
    }

    #[test]
    fn rates_keep_a_width_when_every_run_agrees() {
        // Three runs of 20 reaches each, all right: the bootstrap alone gives 100-100.
        let e = Estimate::of_rates([(1.0, 20), (1.0, 20), (1.0, 20)]);
        assert_eq!(e.mean, 100.0);
        let (lo, _) = wilson(60, 60);
        assert_eq!((e.low, e.high), (100.0 * lo, 100.0));
        assert!(e.low < 95.0);
        // One run: its own Wilson interval.
        let e = Estimate::of_rates([(0.5, 10)]);
        let (lo, hi) = wilson(5, 10);
        assert_eq!((e.low, e.high), (100.0 * lo, 100.0 * hi));
    }

    #[test]
    fn the_permutation_test_tells_a_gap_from_noise() {
        let a: Vec<f64> = (0..20).map(|i| 60.0 + (i % 5) as f64).collect();
        let b: Vec<f64> = (0..20).map(|i| 40.0 + (i % 5) as f64).collect();
        let d = Difference::of(&a, &b);
        assert!((d.mean - 20.0).abs() < 1e-9);
        assert!(
            d.significant() && d.p <= 2.0 / (PERMUTATIONS + 1) as f64,
            "{d:?}"
        );
        assert!(d.low > 15.0 && d.high < 25.0);
        // The same values relabelled: no difference to find.
        let c: Vec<f64> = a.iter().rev().copied().collect();
        let same = Difference::of(&a, &c);
        assert!(!same.significant() && same.p > 0.9, "{same:?}");
        assert!(Difference::of(&a, &[]).p.is_nan());
    }

    #[test]
    fn env_groups() {
        use ClSetting as L;
        use LrSetting as R;
        let count = |r: EnvReading, g: bool| {
            let mut n = 0;
            for lr in R::all() {
                for cl in L::all() {
                    if r.group(lr, cl) == Some(g) {
                        n += 1;
                    }
                }
            }
            n
        };
        assert_eq!(count(EnvReading::Either, true), 49 - 25);
        assert_eq!(count(EnvReading::Both, true), 4);
        assert_eq!(count(EnvReading::Either, false), 25);
        assert_eq!(count(EnvReading::Both, false), 25);
        assert_eq!(EnvReading::Both.group(R::R6, L::L0), None);
    }
}
