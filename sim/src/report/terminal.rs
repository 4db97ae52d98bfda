//! The text the commands print on the terminal: the sweep's per-setting table, one run's
//! metrics, the baselines' table and the best points of the tuning grid.

use crate::experiments::baselines::{self, Score, TuneRow, BASELINES};
use crate::experiments::sensitivity::Combination;
use crate::experiments::sweep::Analysis;
use crate::metrics::{EnvReading, Estimate};
use crate::protocol::{RunResult, Setting};
use crate::table1;
use std::fmt::Write as _;

/// The per-setting table printed on the terminal after a sweep.
pub fn sweep_table(a: &Analysis) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "setting  success % (95% interval)  paper %  | Env-!Env either (p)  both (p)      paper | constant %  R2 worst  L0 worst"
    );
    for s in &a.settings {
        // Each gain beside its permutation p-value: a gain is read as one only when p < 0.05.
        let gain = |r: EnvReading| {
            a.env_of(s.setting, r).map_or("-".to_string(), |e| {
                format!("{:+.1} ({:.3})", e.gain(), e.diff.p)
            })
        };
        let _ = writeln!(
            t,
            "{:<8} {}    {:>7.2}  | {:>19} {:>14} {:>+5.0} | {:>9.1}  {:>8}  {:>8}",
            s.setting.name(),
            with_interval(&s.success),
            s.setting.paper_success(),
            gain(EnvReading::Either),
            gain(EnvReading::Both),
            s.setting.paper_env_gain(),
            s.constant_share,
            if s.r2_worst() { "yes" } else { "no" },
            if s.l0_worst() { "yes" } else { "no" },
        );
    }
    t
}

/// `alsm-sim run` without `--json`: one run's metrics.
pub fn run_text(r: &RunResult) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "setting {} {} {} rep {} seed {}",
        r.setting.name(),
        table1::name(r.lr),
        table1::name(r.cl),
        r.rep,
        r.seed
    );
    let _ = writeln!(
        t,
        "success {:.1}% of {} test reaches (at 50% of the reach: {:.1}%), right for good from {} of the reach, mean ambiguity {:.1}",
        100.0 * r.success,
        r.test_reaches,
        100.0 * r.success_at_half,
        r.early_fraction.map_or("-".into(), |f| format!("{:.0}%", 100.0 * f)),
        r.mean_ambiguity
    );
    let _ = writeln!(
        t,
        "learning: {} reaches, PosKnown {}, NegKnown {}, AllNeg {} ({} before the first reach); final LR {:.4}, CL {:.4}",
        r.learn_reaches, r.pos_known, r.neg_known, r.all_neg, r.all_neg_initial, r.final_lr, r.final_cl
    );
    let _ = writeln!(
        t,
        "diagnostics: peak charge {:.4e}, constant answer {}, W_o mean {:.4} range [{:.4}, {:.4}], firing {:.2} Hz at rest, {:.2} Hz reaching",
        r.peak_charge, r.constant_answer, r.wo_mean, r.wo_min, r.wo_max, r.rate_rest_hz, r.rate_reach_hz
    );
    let answers: Vec<String> = r
        .reaches
        .iter()
        .map(|t| format!("{}->{}", t.object, t.predicted))
        .collect();
    let _ = writeln!(t, "test reaches (object->predicted): {}", answers.join(" "));
    t
}

/// `alsm-sim baselines --tune`: per baseline, the 8 best points of the grid.
pub fn tuning_text(rows: &[TuneRow]) -> String {
    let summary = crate::experiments::baselines::tune_summary(rows);
    let mut t = String::new();
    for b in ["ridge_charge", "esn"] {
        let _ = writeln!(
            t,
            "{b}: best 8 of the grid (mean success over every setting and seed)"
        );
        for (_, p, m, h) in summary.iter().filter(|x| x.0 == b).take(8) {
            let _ = writeln!(t, "  {:5.1}%  at half {:5.1}%  {p}", 100.0 * m, 100.0 * h);
        }
    }
    t
}

/// The per-setting table: mean success and its 95% interval over seeds, at the end and at
/// half.
pub fn baselines_table(scores: &[Score]) -> String {
    let mut s = String::new();
    let pct = |e: &Estimate| {
        if e.low.is_nan() {
            format!("{:5.1}%              ", e.mean)
        } else {
            format!("{:5.1}% ({:5.1}-{:5.1})", e.mean, e.low, e.high)
        }
    };
    s.push_str("setting  baseline      seeds  success (95% interval)  at half (95% interval)\n");
    for setting in Setting::ALL {
        for b in BASELINES {
            let runs = scores
                .iter()
                .filter(|x| x.setting == setting && x.baseline == b)
                .count();
            if runs == 0 {
                continue;
            }
            let e = baselines::estimate(scores, b, setting, |x| x.success);
            let h = baselines::estimate(scores, b, setting, |x| x.success_at_half);
            s.push_str(&format!(
                "{:<8} {:<13} {:>5}  {}    {}\n",
                setting.name(),
                b,
                runs,
                pct(&e),
                pct(&h)
            ));
        }
    }
    s
}

/// A mean success and its 95% interval, as the summary table's column shows them.
fn with_interval(e: &Estimate) -> String {
    format!("{:>6.2} ({:>6.2}-{:>6.2})", e.mean, e.low, e.high)
}

/// The table printed after `sensitivity`: the "either" gain (and its p-value) of every
/// combination and setting.
pub fn sensitivity_table(combos: &[Combination]) -> String {
    let mut t = String::from("Env-!Env gain, either reading (permutation p)\n");
    let settings: Vec<Setting> = combos
        .first()
        .map(|c| c.analysis.settings.iter().map(|s| s.setting).collect())
        .unwrap_or_default();
    let _ = write!(t, "{:>3}", "#");
    for s in &settings {
        let _ = write!(
            t,
            " {:>16}",
            format!("{} (paper {:+.0})", s.name(), s.paper_env_gain())
        );
    }
    let _ = writeln!(t, "  levels");
    for (k, c) in combos.iter().enumerate() {
        let _ = write!(t, "{k:>3}");
        for &s in &settings {
            let cell = c
                .analysis
                .env_of(s, EnvReading::Either)
                .map_or("-".to_string(), |e| {
                    format!("{:+.1} ({:.3})", e.gain(), e.diff.p)
                });
            let _ = write!(t, " {cell:>16}");
        }
        let _ = writeln!(t, "  {}", c.levels.label());
    }
    t
}
