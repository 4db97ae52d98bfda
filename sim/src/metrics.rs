//! Aggregates over runs: means, 95% confidence intervals, and Fig. 10's Env / !Env groups.

use alsm::{ClSetting, LrSetting};
use serde::Serialize;

/// Student's t quantile t(0.975, df) for df = 1..30; past 30 the normal 1.96 is close enough
/// (t(0.975, 30) = 2.042, so the interval is at most 4% too narrow).
const T975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// Mean and 95% confidence interval of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    pub n: usize,
    pub mean: f64,
    /// Half-width of the 95% CI of the mean (t-distribution); NaN for n < 2.
    pub half_width: f64,
}

impl Estimate {
    pub fn of(xs: &[f64]) -> Self {
        let n = xs.len();
        if n == 0 {
            return Estimate {
                n,
                mean: f64::NAN,
                half_width: f64::NAN,
            };
        }
        let mean = xs.iter().sum::<f64>() / n as f64;
        let half_width = if n < 2 {
            f64::NAN
        } else {
            let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64;
            let t = T975.get(n - 2).copied().unwrap_or(1.96);
            t * (var / n as f64).sqrt()
        };
        Estimate {
            n,
            mean,
            half_width,
        }
    }

    pub fn low(&self) -> f64 {
        self.mean - self.half_width
    }

    pub fn high(&self) -> f64 {
        self.mean + self.half_width
    }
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
    fn ci_by_hand() {
        let e = Estimate::of(&[1.0, 2.0, 3.0]);
        assert_eq!(e.mean, 2.0);
        // s = 1, n = 3: 4.303 / sqrt(3)
        assert!((e.half_width - 4.303 / 3f64.sqrt()).abs() < 1e-12);
        assert!(Estimate::of(&[1.0]).half_width.is_nan());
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
