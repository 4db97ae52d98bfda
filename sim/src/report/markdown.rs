//! The markdown the simulator writes: REPORT.md for the sweep, COMPARE.md for `compare`, and
//! the table `fixed` prints.

use super::csv::EffectRecord;
use crate::choices::FACTORS;
use crate::experiments::baselines::{self, Score};
use crate::experiments::compare::{estimate, CompareSpec, Row, IMPROVED};
use crate::experiments::fixed::Pair;
use crate::experiments::select;
use crate::experiments::sensitivity::{Combination, Effect, SensitivitySpec};
use crate::experiments::sweep::{lowest, Analysis, EnvRow, SettingSummary, SweepSpec};
use crate::metrics::{Difference, EnvReading, Estimate};
use crate::protocol::Setting;
use crate::table1;
use alsm::{ClSetting, LrSetting};
use std::fmt::Write as _;

/// One honest sentence on how a setting's mean differs from the paper's.
fn success_sentence(s: &SettingSummary) -> String {
    let d = s.success.mean - s.setting.paper_success();
    let covered =
        s.success.low <= s.setting.paper_success() && s.setting.paper_success() <= s.success.high;
    let mut out = if covered {
        format!(
            "{}: {:.1}% against the paper's {:.2}%; the paper's figure lies inside our 95% interval.",
            s.setting.name(),
            s.success.mean,
            s.setting.paper_success()
        )
    } else {
        format!(
            "{}: {:.1}% against the paper's {:.2}%, {:.1} points {}.",
            s.setting.name(),
            s.success.mean,
            s.setting.paper_success(),
            d.abs(),
            if d < 0.0 { "lower" } else { "higher" }
        )
    };
    if s.constant_share >= 10.0 {
        let _ = write!(
            out,
            " {:.0}% of its runs gave one and the same answer on every test reach (median peak charge {:.3e}, mean AllNeg count {:.0}, mean W_o {:.3}), which is the literal rule's failure mode described in docs/paper-notes.md.",
            s.constant_share, s.median_peak_charge, s.mean_all_neg, s.mean_wo
        );
    }
    let _ = write!(
        out,
        " {:.0}% of its runs scored below the {:.0}% of chance, i.e. learned a mapping that points at the wrong object.",
        s.below_chance_share,
        100.0 / s.setting.n_objects() as f64
    );
    if s.setting.test_keeps_only_reached() {
        out.push_str(
            " In testing only the reached object is in view, so only its input is driven, whereas in learning every object was in view and a reach to one object also closes on the others (from the robot's rest, the path to a far object passes near a near one): a network can succeed in learning and still answer wrongly here.",
        );
    } else {
        out.push_str(
            " In testing every object is in view at a new position, reached by the experimenter's arm from the other side, so the learned relation between the inputs must carry over to a new geometry.",
        );
    }
    out
}

fn env_sentence(a: &Analysis, s: Setting) -> String {
    let Some((e1, e2)) = a.env_both(s) else {
        return String::new();
    };
    let p = s.paper_env_gain();
    // A gain is called a gain only when the permutation test finds one; then its interval
    // says whether the paper's figure is within reach.
    let judge = |e: &EnvRow| {
        let d = &e.diff;
        if !d.significant() {
            format!(
                "not distinguishable from no gain (permutation p = {:.3})",
                d.p
            )
        } else if d.mean < 0.0 {
            format!("a loss (p = {:.3}), not the paper's sign", d.p)
        } else if d.low <= p && p <= d.high {
            format!("a gain (p = {:.3}) whose interval holds the paper's", d.p)
        } else if d.high < p {
            format!("a gain (p = {:.3}) smaller than the paper's", d.p)
        } else {
            format!("a gain (p = {:.3}) larger than the paper's", d.p)
        }
    };
    format!(
        "{}: Env - !Env is {:+.1} points (95% interval {:+.1} to {:+.1}) when Env means either parameter adaptive, and {:+.1} ({:+.1} to {:+.1}) when it means both ({} runs), against the paper's {:+.0}: {}, and {}.",
        s.name(),
        e1.gain(),
        e1.diff.low,
        e1.diff.high,
        e2.gain(),
        e2.diff.low,
        e2.diff.high,
        e2.env.n,
        p,
        judge(e1),
        judge(e2)
    )
}

/// What the sweep ran, and that its files are a function of that and of the build.
fn sweep_sentence(spec: &SweepSpec) -> String {
    format!(
        "Sweep: settings {}, 7 LR x 7 CL, {} repetition(s) per cell, seed {}, learning {:.1} s and testing {:.1} s (simulated, 1 ms steps). Every file here is a deterministic function of these options and of the build, whose version and commit every row of the CSVs records.\n",
        spec.settings.iter().map(|s| s.name()).collect::<Vec<_>>().join(","),
        spec.reps,
        spec.seed,
        spec.steps.learn as f64 / 1000.0,
        spec.steps.test as f64 / 1000.0,
    )
}

/// REPORT.md: the sweep's tables, with one sentence per setting on each finding.
pub fn report_md(spec: &SweepSpec, a: &Analysis, effects: Option<&[EffectRecord]>) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "# alsm-sim: reproduction of Fig. 9 and Fig. 10\n");
    let _ = writeln!(m, "{}", sweep_sentence(spec));
    if let Some(f) = &spec.file {
        let _ = writeln!(
            m,
            "Network and world: those of the experiment file `{}` (FNV-1a 64 `{}`; keys it leaves out keep their defaults), copied here as `experiment.toml`; {} reservoir neurons.\n",
            f.path,
            f.hash(),
            f.setup.network.neurons
        );
    }
    if spec.rule != alsm::Rule::PAPER {
        let _ = writeln!(
            m,
            "Learning rule: NOT the paper's. Every cell runs with the rule options 0x{:x} (`alsm::rule::bits`), so this is not a reproduction but the options' effect across Table I.\n",
            spec.rule.0
        );
    }
    let _ = writeln!(
        m,
        "Success is strict: a test reach succeeds when argmax(OUT) at its end is the reached object and no other output ties with it. Intervals are 95%: for a mean over runs, the percentile bootstrap over runs (each run has its own seed; {} resamples, fixed seed), widened to hold the Wilson interval of the pooled test reaches, so it never leaves 0-100 nor collapses to a point; the runs of a setting differ in LR and CL, so a setting's interval describes the spread of the grid, not only noise. A gain is tested by permuting the runs between Env and !Env ({} relabellings); p < 0.05 is read as a difference.\n",
        crate::metrics::RESAMPLES,
        crate::metrics::PERMUTATIONS
    );
    let _ = writeln!(m, "## Mean success per setting\n");
    let _ = writeln!(
        m,
        "| setting | ours % | 95% interval | paper % | success at 50% of the reach % | reach fraction when right for good | mean ambiguity | constant-answer runs % | mean AllNeg | median peak charge | firing at rest / reaching (Hz) |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|---|---|---|");
    for s in &a.settings {
        let _ = writeln!(
            m,
            "| {} | {:.1} | {:.1}-{:.1} | {:.2} | {:.1} | {:.2} | {:.1} | {:.1} | {:.0} | {:.3e} | {:.2} / {:.2} |",
            s.setting.name(),
            s.success.mean,
            s.success.low,
            s.success.high,
            s.setting.paper_success(),
            s.success_at_half,
            s.early_fraction,
            s.mean_ambiguity,
            s.constant_share,
            s.mean_all_neg,
            s.median_peak_charge,
            s.rate_rest_hz,
            s.rate_reach_hz
        );
    }
    m.push('\n');
    for s in &a.settings {
        let _ = writeln!(m, "- {}", success_sentence(s));
    }
    let _ = writeln!(m, "\n## Env minus !Env (Fig. 10)\n");
    let _ = writeln!(
        m,
        "!Env: R0-R4 with L0-L4 (25 cells). Env, reading \"either\": R5/R6 or L5/L6 (24 cells); reading \"both\": R5/R6 with L5/L6 (4 cells).\n"
    );
    let _ = writeln!(m, "| setting | !Env % | Env (either) % | gain (either) | p (either) | Env (both) % | gain (both) | p (both) | paper gain |");
    let _ = writeln!(m, "|---|---|---|---|---|---|---|---|---|");
    for s in &a.settings {
        if let Some((e1, e2)) = a.env_both(s.setting) {
            let _ = writeln!(
                m,
                "| {} | {} | {} | {} | {:.3} | {} | {} | {:.3} | {:+.0} |",
                s.setting.name(),
                cell(&e1.not_env),
                cell(&e1.env),
                gain_cell(&e1.diff),
                e1.diff.p,
                cell(&e2.env),
                gain_cell(&e2.diff),
                e2.diff.p,
                s.setting.paper_env_gain()
            );
        }
    }
    m.push('\n');
    for s in &a.settings {
        let _ = writeln!(m, "- {}", env_sentence(a, s.setting));
    }
    let _ = writeln!(m, "\n## Are R2 and L0 the worst? (Sec. IV: \"always\")\n");
    let _ = writeln!(m, "| setting | mean success per LR R0..R6 % | lowest | mean success per CL L0..L6 % | lowest |");
    let _ = writeln!(m, "|---|---|---|---|---|");
    let fmt = |xs: &[f64; 7]| {
        xs.iter()
            .map(|x| format!("{x:.0}"))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    let names = |ix: Vec<usize>, p: char| {
        ix.iter()
            .map(|i| format!("{p}{i}"))
            .collect::<Vec<_>>()
            .join(",")
    };
    for s in &a.settings {
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} | {} |",
            s.setting.name(),
            fmt(&s.by_lr),
            names(lowest(&s.by_lr), 'R'),
            fmt(&s.by_cl),
            names(lowest(&s.by_cl), 'L')
        );
    }
    m.push('\n');
    for s in &a.settings {
        let _ = writeln!(
            m,
            "- {}: R2 {} the lowest LR row; L0 {} the lowest CL column.{}",
            s.setting.name(),
            if s.r2_worst() { "is" } else { "is not" },
            if s.l0_worst() { "is" } else { "is not" },
            if s.r2_worst() {
                ""
            } else {
                " A constant LR only rescales the updates, and argmax(OUT) is unchanged when W_o is scaled, so R0, R1 and R2 differ only through the initial W_o (docs/paper-notes.md)."
            }
        );
    }
    let _ = writeln!(m, "\n## Fig. 9: success per LR x CL cell\n");
    for s in &a.settings {
        let _ = writeln!(m, "### Setting {}\n", s.setting.name());
        let _ = writeln!(m, "![heat map {0}](heatmap_{0}.svg)\n", s.setting.name());
        let _ = writeln!(m, "| LR \\ CL | L0 | L1 | L2 | L3 | L4 | L5 | L6 |");
        let _ = writeln!(m, "|---|---|---|---|---|---|---|---|");
        for lr in LrSetting::all() {
            let row: Vec<String> = ClSetting::all()
                .into_iter()
                .map(|cl| {
                    a.cell(s.setting, lr, cl)
                        .map_or("-".into(), |c| format!("{:.0}", c.success.mean))
                })
                .collect();
            let _ = writeln!(m, "| {} | {} |", table1::name(lr), row.join(" | "));
        }
        m.push('\n');
    }
    let _ = writeln!(m, "## Fig. 10\n\n![Env vs !Env](fig10.svg)\n");
    let _ = writeln!(
        m,
        "Files: runs.csv (one row per run, with every diagnostic, its Wilson interval and what produced it), summary.csv (per setting and per cell, 95% intervals), env.csv (both readings of Env, the gains' intervals and permutation p-values)."
    );
    open_choices_section(&mut m, a, effects);
    m
}

/// A table cell: the mean and, when known, its 95% interval.
fn cell(e: &Estimate) -> String {
    if e.low.is_finite() {
        format!("{:.1} ({:.1}-{:.1})", e.mean, e.low, e.high)
    } else {
        format!("{:.1}", e.mean)
    }
}

/// A gain's table cell: the difference and its 95% interval.
fn gain_cell(d: &Difference) -> String {
    format!("{:+.1} ({:+.1} to {:+.1})", d.mean, d.low, d.high)
}

/// `compare`'s markdown tables: success, success at 50% of the reach, and the target
/// check (printed, and the body of COMPARE.md).
pub fn compare_tables(spec: &CompareSpec, rows: &[Row]) -> String {
    let seeds: Vec<String> = spec.seeds.iter().map(u64::to_string).collect();
    let mut md = format!(
        "Seeds {} (sweep seeds, as `alsm-sim run --seed`); every contender of a (setting, seed) \
         runs on the same reach streams. Success %, mean and 95% interval over the seeds \
         (bootstrap over seeds, widened to the Wilson interval of the pooled test reaches).\n\n",
        seeds.join(", ")
    );
    let header = |md: &mut String| {
        md.push_str("| contender |");
        for s in &spec.settings {
            md.push_str(&format!(" {} |", s.name()));
        }
        md.push_str("\n|---|");
        for _ in &spec.settings {
            md.push_str("---|");
        }
        md.push('\n');
    };
    md.push_str("### Success at the end of the reach\n\n");
    header(&mut md);
    md.push_str("| paper (reported mean) |");
    for s in &spec.settings {
        md.push_str(&format!(" {:.1} |", s.paper_success()));
    }
    md.push('\n');
    for c in &spec.contenders {
        md.push_str(&format!("| {} |", c.name));
        for &s in &spec.settings {
            md.push_str(&format!(
                " {} |",
                cell(&estimate(rows, c.name, s, |r| r.success))
            ));
        }
        md.push('\n');
    }
    md.push_str("\n### Success at 50% of the reach\n\n");
    header(&mut md);
    for c in &spec.contenders {
        md.push_str(&format!("| {} |", c.name));
        for &s in &spec.settings {
            let e = estimate(rows, c.name, s, |r| r.success_at_half);
            md.push_str(&format!(" {} |", cell(&e)));
        }
        md.push('\n');
    }
    md.push_str("\n### Against the target (paper + 10 points)\n\nMet when the whole interval lies at or above the target, missed when it lies below, open otherwise.\n\n| setting | target % | improved % | met |\n|---|---|---|---|\n");
    for &s in &spec.settings {
        let target = s.paper_success() + 10.0;
        let e = estimate(rows, IMPROVED.name, s, |r| r.success);
        let met = if e.low >= target {
            "yes"
        } else if e.high < target {
            "no"
        } else {
            "open (the interval holds the target)"
        };
        md.push_str(&format!(
            "| {} | {:.1} | {} | {met} |\n",
            s.name(),
            target,
            cell(&e)
        ));
    }
    md
}

/// COMPARE.md: the tables of [`compare_tables`] under a title, and the chart.
pub fn compare_md(tables: &str) -> String {
    format!(
        "# The improved profile against the paper-faithful rule\n\n{tables}\n![success](compare.svg)\n"
    )
}

/// SELECT.md for `select`: every candidate's success per setting (and, with baselines, the
/// offline readouts on the same streams), then the candidates ranked by their mean in
/// `rank_by`. `what` says which seeds these are (validation or fresh).
pub fn select_md(
    spec: &CompareSpec,
    rows: &[Row],
    scores: &[Score],
    rank_by: Setting,
    what: &str,
) -> String {
    let seeds: Vec<String> = spec.seeds.iter().map(u64::to_string).collect();
    let mut m = format!(
        "# Variants of the improved profile: {what}\n\n\
         Seeds {} (sweep seeds, as `alsm-sim run --seed`); every candidate of a (setting, seed) \
         runs on the same reach streams as the others and as the offline baselines. Success %, \
         mean and 95% interval over the seeds (bootstrap over seeds, widened to the Wilson \
         interval of the pooled test reaches). Learning is a multiple of the {:.0} s of \
         learning this command ran with (`--learn-secs`); the baselines learn from the \
         learning reaches of the paper-faithful run of that length on the same stream.\n\n",
        seeds.join(", "),
        f64::from(spec.steps.learn) / 1000.0,
    );
    let mut head: Vec<String> = ["candidate", "LR/CL", "rule", "learning", "neurons"]
        .map(String::from)
        .to_vec();
    head.extend(spec.settings.iter().map(|s| s.name().to_string()));
    table_head(&mut m, &head);
    let _ = write!(m, "| paper (reported mean) | | | | |");
    for s in &spec.settings {
        let _ = write!(m, " {:.1} |", s.paper_success());
    }
    m.push('\n');
    for c in &spec.contenders {
        let _ = write!(
            m,
            "| {} | {}/{} | {:#x} | {}x | {} |",
            c.name,
            table1::name(c.model.lr),
            table1::name(c.model.cl),
            c.model.rule.0,
            c.learning,
            c.neurons
        );
        for &s in &spec.settings {
            let _ = write!(m, " {} |", cell(&estimate(rows, c.name, s, |r| r.success)));
        }
        m.push('\n');
    }
    for (baseline, label) in [
        ("ridge_charge", "ridge on the reservoir's charges (offline)"),
        ("esn", "ESN, 150 tanh units, ridge readout (offline)"),
    ] {
        if !scores.iter().any(|x| x.baseline == baseline) {
            continue;
        }
        let _ = write!(m, "| {label} | | | 1x | |");
        for &s in &spec.settings {
            let e = baselines::estimate(scores, baseline, s, |x| x.success);
            let _ = write!(m, " {} |", cell(&e));
        }
        m.push('\n');
    }
    if spec.settings.contains(&rank_by) {
        let _ = writeln!(
            m,
            "\n### Ranked by the mean success in {}\n",
            rank_by.name()
        );
        table_head(
            &mut m,
            &["rank", "candidate", &format!("{} %", rank_by.name())].map(String::from),
        );
        let ranked = select::ranking(&spec.contenders, rows, rank_by);
        for (i, (name, e)) in ranked.iter().enumerate() {
            let _ = writeln!(m, "| {} | {name} | {} |", i + 1, cell(e));
        }
        if let Some((best, _)) = ranked.first() {
            let _ = writeln!(
                m,
                "\nHighest mean in {} on these seeds: **{best}**.",
                rank_by.name()
            );
        }
    }
    m
}

/// The table `alsm-sim fixed` prints: per setting, the mean success of the f32 and the
/// fixed-point network and their difference with its 95% interval over the seeds.
pub fn fixed_table(settings: &[Setting], pairs: &[Pair]) -> String {
    let mut t = String::new();
    t.push_str("| setting | f32 success % | fixed-point success % | difference (points) |\n");
    t.push_str("|---|---|---|---|\n");
    for &s in settings {
        let of = |f: &dyn Fn(&Pair) -> f64| {
            let xs: Vec<f64> = pairs.iter().filter(|p| p.setting == s).map(f).collect();
            Estimate::of(&xs)
        };
        let f = of(&|p| 100.0 * p.f32_success);
        let x = of(&|p| 100.0 * p.fixed_success);
        let d = of(&|p| 100.0 * (p.fixed_success - p.f32_success));
        // One seed has no spread to give an interval.
        let interval = if d.low.is_finite() {
            format!("95% CI {:+.1} to {:+.1}", d.low, d.high)
        } else {
            format!("no interval from {} seed", d.n)
        };
        let _ = writeln!(
            t,
            "| {} | {:.1} | {:.1} | {:+.1} ({interval}) |",
            s.name(),
            f.mean,
            x.mean,
            d.mean,
        );
    }
    t
}

/// A markdown table's head row, `head`'s cells, and the separator row under it.
fn table_head(m: &mut String, head: &[String]) {
    let _ = writeln!(m, "| {} |", head.join(" | "));
    let _ = writeln!(m, "|{}", "---|".repeat(head.len()));
}

/// A gain as SENSITIVITY.md writes it: [`gain_cell`], with "*" when the permutation test
/// finds it (p < 0.05); "-" when there is none.
fn marked_gain(d: &Difference) -> String {
    if !d.mean.is_finite() {
        return "-".into();
    }
    let star = if d.significant() { "*" } else { "" };
    format!("{}{star}", gain_cell(d))
}

/// SENSITIVITY.md: what was varied, the gain of every combination and setting under both
/// readings beside the paper's, and each factor's mean effect on the gain.
pub fn sensitivity_md(
    spec: &SensitivitySpec,
    combos: &[Combination],
    effects: &[Effect],
) -> String {
    let mut m = String::new();
    let _ = writeln!(
        m,
        "# alsm-sim sensitivity: the Env − !Env gain under the paper's open choices\n"
    );
    let _ = writeln!(
        m,
        "Every combination of the levels of the factors below runs the whole sweep on the same run seeds, so the combinations differ only in these choices; the first level of each factor is the simulator's default, and combination 0 is the ordinary `reproduce` sweep. {}",
        sweep_sentence(&spec.sweep)
    );
    let _ = writeln!(
        m,
        "| factor | default level | alternative | the alternative |"
    );
    let _ = writeln!(m, "|---|---|---|---|");
    for &i in &spec.factors {
        let f = &FACTORS[i];
        let _ = writeln!(
            m,
            "| {} | {} | {} | {} |",
            f.name, f.levels[0], f.levels[1], f.about
        );
    }
    let varied: Vec<&str> = spec.factors.iter().map(|&i| FACTORS[i].name).collect();
    let others: Vec<&str> = FACTORS
        .iter()
        .enumerate()
        .filter(|(i, _)| !spec.factors.contains(i))
        .map(|(_, f)| f.name)
        .collect();
    if !others.is_empty() {
        let _ = writeln!(
            m,
            "\nAt their default level throughout: {}.",
            others.join(", ")
        );
    }
    let settings: Vec<Setting> = combos
        .first()
        .map(|c| c.analysis.settings.iter().map(|s| s.setting).collect())
        .unwrap_or_default();
    let paper: Vec<String> = settings
        .iter()
        .map(|s| format!("{} {:+.0}", s.name(), s.paper_env_gain()))
        .collect();
    let _ = writeln!(
        m,
        "\nThe paper's gains: {}. Cells give the gain in points with its 95% bootstrap interval over runs; * marks a gain the permutation test over runs finds (p < 0.05). sensitivity.csv has the success rates, the intervals and the p-values; sensitivity_runs.csv every run. `sensitivity.svg` draws the gains.\n",
        paper.join(", ")
    );
    for reading in EnvReading::ALL {
        let what = match reading {
            EnvReading::Either => "Env = LR or CL adaptive (\"either\")",
            EnvReading::Both => "Env = LR and CL adaptive (\"both\")",
        };
        let _ = writeln!(m, "## Gain, {what}\n");
        let mut head = vec!["#".to_string()];
        head.extend(varied.iter().map(|v| v.to_string()));
        head.extend(settings.iter().map(|s| s.name().to_string()));
        table_head(&mut m, &head);
        for (k, c) in combos.iter().enumerate() {
            let mut row = vec![k.to_string()];
            row.extend(
                spec.factors
                    .iter()
                    .map(|&i| FACTORS[i].levels[c.levels.level(i)].to_string()),
            );
            row.extend(settings.iter().map(|&s| {
                c.analysis
                    .env_of(s, reading)
                    .map_or("-".into(), |e| marked_gain(&e.diff))
            }));
            let _ = writeln!(m, "| {} |", row.join(" | "));
        }
        let _ = writeln!(m);
    }
    if !spec.factors.is_empty() {
        effects_section(&mut m, &settings, effects);
    }
    nearest_section(&mut m, spec, combos, &settings);
    m
}

/// SENSITIVITY.md's table of each factor's effect on the gain, with its interval, and the
/// sentence on which effects the test finds.
fn effects_section(m: &mut String, settings: &[Setting], effects: &[Effect]) {
    let _ = writeln!(m, "## Effect of each factor on the gain\n");
    let _ = writeln!(
        m,
        "The gain with the factor at its alternative level minus the gain at its default, averaged over the other factors' levels, in points: the combinations share their seeds, so the interval and the permutation test are over the grid's positions (seeds), as for a gain; * marks p < 0.05 (the bootstrap interval and the permutation test are separate procedures, and near the 5 % edge one can exclude 0 while the other does not). A factor that a setting does not use (placement outside B and D, layout_a outside A) has an effect of exactly 0. sensitivity_effects.csv has the p-values.\n"
    );
    let mut head = vec!["factor".to_string(), "reading".to_string()];
    head.extend(settings.iter().map(|s| s.name().to_string()));
    table_head(m, &head);
    let mut factors: Vec<usize> = effects.iter().map(|e| e.factor).collect();
    factors.dedup();
    for &f in &factors {
        for reading in EnvReading::ALL {
            let mut row = vec![
                format!("{} = {}", FACTORS[f].name, FACTORS[f].levels[1]),
                reading.name().to_string(),
            ];
            row.extend(settings.iter().map(|&s| {
                effects
                    .iter()
                    .find(|e| e.factor == f && e.setting == s && e.reading == reading)
                    .map_or("-".into(), |e| marked_gain(&e.diff))
            }));
            let _ = writeln!(m, "| {} |", row.join(" | "));
        }
    }
    let found: Vec<String> = effects
        .iter()
        .filter(|e| e.diff.significant())
        .map(|e| {
            format!(
                "{} = {} in {} (\"{}\", {:+.1} points, p = {:.3})",
                FACTORS[e.factor].name,
                FACTORS[e.factor].levels[1],
                e.setting.name(),
                e.reading.name(),
                e.diff.mean,
                e.diff.p
            )
        })
        .collect();
    let _ = writeln!(
        m,
        "\n{}\n",
        if found.is_empty() {
            "The test finds no factor's effect on any gain.".to_string()
        } else {
            format!(
                "The test finds {} of the {} effects (at 5 % about {:.1} would be found by chance alone): {}.",
                found.len(),
                effects.len(),
                0.05 * effects.len() as f64,
                found.join("; ")
            )
        }
    );
}

/// SENSITIVITY.md's ranking of the combinations by how near their gains come to the
/// paper's: first by the number of settings whose gain interval holds the paper's gain,
/// then by the root-mean-square distance of the gains from the paper's.
fn nearest_section(
    m: &mut String,
    spec: &SensitivitySpec,
    combos: &[Combination],
    settings: &[Setting],
) {
    const SHOWN: usize = 3;
    let _ = writeln!(m, "## The combinations nearest the paper's gains\n");
    let _ = writeln!(
        m,
        "Ranked by the number of settings whose gain interval holds the paper's gain, then by the root-mean-square distance of the gains from the paper's (points). Combination 0 is the default.\n"
    );
    let _ = writeln!(
        m,
        "| reading | rank | # | levels | settings held | RMS distance |"
    );
    let _ = writeln!(m, "|---|---|---|---|---|---|");
    for reading in EnvReading::ALL {
        let mut scored: Vec<(usize, usize, f64)> = combos
            .iter()
            .enumerate()
            .map(|(k, c)| {
                let (mut held, mut sq, mut n) = (0, 0.0, 0);
                for &s in settings {
                    if let Some(e) = c.analysis.env_of(s, reading) {
                        let paper = s.paper_env_gain();
                        held += usize::from(e.diff.low <= paper && paper <= e.diff.high);
                        sq += (e.gain() - paper).powi(2);
                        n += 1;
                    }
                }
                (k, held, (sq / n.max(1) as f64).sqrt())
            })
            .collect();
        scored.sort_by(|a, b| b.1.cmp(&a.1).then(a.2.total_cmp(&b.2)));
        let default_rank = scored.iter().position(|&(k, _, _)| k == 0);
        for (rank, &(k, held, rms)) in scored.iter().enumerate() {
            if rank >= SHOWN && Some(rank) != default_rank {
                continue;
            }
            let levels: Vec<String> = spec
                .factors
                .iter()
                .filter(|&&i| combos[k].levels.alternative(i))
                .map(|&i| format!("{}={}", FACTORS[i].name, FACTORS[i].levels[1]))
                .collect();
            let levels = if levels.is_empty() {
                "default".to_string()
            } else {
                levels.join(", ")
            };
            let _ = writeln!(
                m,
                "| {} | {} | {k} | {levels} | {held} of {} | {rms:.1} |",
                reading.name(),
                rank + 1,
                settings.len()
            );
        }
    }
}

/// REPORT.md's last section: how far each open choice moves the gains, from the effects of
/// a sensitivity run around this sweep when there is one beside it.
fn open_choices_section(m: &mut String, a: &Analysis, effects: Option<&[EffectRecord]>) {
    let _ = writeln!(
        m,
        "\n## The paper's open choices\n\nThe gains above rest on readings of choices the paper leaves open (docs/paper-notes.md). `alsm-sim sensitivity` runs this sweep under every combination of two levels of six of them and measures each one's effect on the gains.\n"
    );
    let Some(effects) = effects else {
        let _ = writeln!(
            m,
            "Run with `--out` set to this directory's `{}/`, it writes its files there and this section gives the effects.",
            super::SENSITIVITY_BESIDE
        );
        return;
    };
    let commit = effects.first().map_or("", |e| e.commit.as_str());
    let _ = writeln!(
        m,
        "From [{0}/SENSITIVITY.md]({0}/SENSITIVITY.md) (analysed at commit {commit}; each run's own commit is in its sensitivity_runs.csv): the effect of each choice on the gain, in points, is the gain with the choice at its alternative minus the gain at the default, averaged over the other choices, with its 95% bootstrap interval over seeds; * marks a permutation p < 0.05 (two procedures, which can disagree near the 5 % edge). \"gap\" is the paper's gain minus ours here: an effect the size of the gap would account for all of it.\n",
        super::SENSITIVITY_BESIDE
    );
    let settings: Vec<Setting> = a.settings.iter().map(|s| s.setting).collect();
    let mut head = vec!["choice (alternative)".to_string(), "reading".to_string()];
    head.extend(settings.iter().map(|s| s.name().to_string()));
    table_head(m, &head);
    for reading in EnvReading::ALL {
        let mut row = vec!["gap".to_string(), reading.name().to_string()];
        row.extend(settings.iter().map(|&s| {
            a.env_of(s, reading).map_or("-".into(), |e| {
                format!("{:+.1}", s.paper_env_gain() - e.gain())
            })
        }));
        let _ = writeln!(m, "| {} |", row.join(" | "));
    }
    let mut choices: Vec<(&str, &str)> = effects
        .iter()
        .map(|e| (e.factor.as_str(), e.alternative.as_str()))
        .collect();
    choices.dedup();
    for (factor, alternative) in choices {
        for reading in EnvReading::ALL {
            let mut row = vec![
                format!("{factor} ({alternative})"),
                reading.name().to_string(),
            ];
            row.extend(settings.iter().map(|s| {
                effects
                    .iter()
                    .find(|e| {
                        e.factor == factor && e.setting == s.name() && e.reading == reading.name()
                    })
                    .and_then(EffectRecord::diff)
                    .map_or("-".into(), |d| marked_gain(&d))
            }));
            let _ = writeln!(m, "| {} |", row.join(" | "));
        }
    }
    let found: Vec<String> = effects
        .iter()
        .filter(|e| e.diff().is_some_and(|d| d.significant()))
        .filter_map(|e| {
            let s = settings.iter().find(|s| s.name() == e.setting)?;
            let reading = EnvReading::ALL
                .into_iter()
                .find(|r| r.name() == e.reading)?;
            let gap = s.paper_env_gain() - a.env_of(*s, reading)?.gain();
            Some(format!(
                "{} ({}) in {}, \"{}\": {:+.1} points of a {:+.1}-point gap",
                e.factor, e.alternative, e.setting, e.reading, e.effect_pts?, gap
            ))
        })
        .collect();
    let _ = writeln!(
        m,
        "\n{}",
        if found.is_empty() {
            format!(
                "No choice's effect on any gain is told from zero by the permutation test ({} effects).",
                effects.len()
            )
        } else {
            format!(
                "The permutation test tells {} of the {} effects from zero (about {:.1} would be by chance at 5 %): {}.",
                found.len(),
                effects.len(),
                0.05 * effects.len() as f64,
                found.join("; ")
            )
        }
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(setting: Setting, seed: u64, f32_success: f64, fixed_success: f64) -> Pair {
        Pair {
            setting,
            seed,
            f32_success,
            fixed_success,
            fixed_reaches: 10,
            f32_reaches: 10,
        }
    }

    #[test]
    fn fixed_table_gives_an_interval_only_where_seeds_have_a_spread() {
        let one = fixed_table(&[Setting::A], &[pair(Setting::A, 1, 0.5, 0.6)]);
        assert!(
            one.contains("| A | 50.0 | 60.0 | +10.0 (no interval from 1 seed) |"),
            "{one}"
        );
        let pairs = [pair(Setting::A, 1, 0.5, 0.6), pair(Setting::A, 2, 0.5, 0.4)];
        let two = fixed_table(&[Setting::A], &pairs);
        assert!(
            two.contains("| A | 50.0 | 50.0 | +0.0 (95% CI ") && !two.contains("NaN"),
            "{two}"
        );
    }
}
