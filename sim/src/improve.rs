//! Beyond the paper: the `improved` profile against the paper-faithful rule, one option
//! removed at a time (the ablation), on the same reach streams and seeds.
//!
//! Every contender of one (setting, seed) runs on the same `RunSpec` seed, so the world,
//! the scenes, the robot's reaches and the experimenter's test reaches are identical; only
//! the network's LR, CL and rule options differ. The seed is the one `alsm-sim run --seed
//! S` uses for its default cell (R6/L6, rep 0), as `alsm-sim baselines` does, so the
//! baselines see the same streams too.
//!
//! The profile was chosen on validation seeds 101-106 (`results/DIAGNOSIS.md`); the
//! report is meant for fresh seeds that took no part in the choice.

use crate::metrics::Estimate;
use crate::output::OutDir;
use crate::protocol::{run, NoObserver, RunResult, RunSpec, Setting};
use crate::report::plot_both;
use alsm::rule::bits;
use alsm::{ClSetting, LrSetting, Rule};
use indicatif::{ProgressBar, ProgressStyle};
use plotters::coord::Shift;
use plotters::prelude::*;
use rayon::prelude::*;

/// A named configuration of the network.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contender {
    pub name: &'static str,
    pub lr: LrSetting,
    pub cl: ClSetting,
    pub rule: Rule,
}

/// The profiles of `--profile`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Profile {
    /// The paper's rule, as printed and as PAPER-NOTES reads it.
    Paper,
    /// R0, L6 and `Rule::IMPROVED`: one configuration for every setting.
    Improved,
}

impl Profile {
    /// The rule options of the profile.
    pub fn rule(self) -> Rule {
        match self {
            Profile::Paper => Rule::PAPER,
            Profile::Improved => Rule::IMPROVED,
        }
    }

    /// The LR and CL settings a single run of the profile uses unless told otherwise.
    pub fn settings(self) -> (LrSetting, ClSetting) {
        match self {
            Profile::Paper => (LrSetting::R6, ClSetting::L6),
            Profile::Improved => (LrSetting::R0, ClSetting::L6),
        }
    }
}

const IMPROVED: Contender = Contender {
    name: "improved",
    lr: LrSetting::R0,
    cl: ClSetting::L6,
    rule: Rule::IMPROVED,
};

const fn without(name: &'static str, bit: u32) -> Contender {
    Contender {
        name,
        rule: Rule(Rule::IMPROVED.0 & !bit),
        ..IMPROVED
    }
}

/// Everything `compare` runs, in report order.
pub const CONTENDERS: [Contender; 7] = [
    Contender {
        name: "faithful R6/L6",
        lr: LrSetting::R6,
        cl: ClSetting::L6,
        rule: Rule::PAPER,
    },
    Contender {
        name: "faithful R0/L6",
        rule: Rule::PAPER,
        ..IMPROVED
    },
    IMPROVED,
    without("improved - decay leak", bits::DECAY_LEAK),
    without("improved - charge reset", bits::RESET_CHARGE),
    without("improved - centred readout", bits::CENTRED_READOUT),
    without("improved - leaky output", bits::LEAKY_OUTPUT),
];

/// One contender's run.
#[derive(Clone, Debug)]
pub struct Row {
    pub contender: &'static str,
    pub setting: Setting,
    pub seed: u64,
    pub result: RunResult,
}

/// What to compare on.
pub struct CompareSpec {
    pub settings: Vec<Setting>,
    pub seeds: Vec<u64>,
    pub learn_steps: u32,
    pub test_steps: u32,
}

/// The run of `c` on (setting, seed).
pub fn spec_for(c: &Contender, setting: Setting, seed: u64, learn: u32, test: u32) -> RunSpec {
    RunSpec {
        lr: c.lr,
        cl: c.cl,
        rule: c.rule,
        ..crate::baselines::spec_for(setting, seed, learn, test)
    }
}

/// Runs every contender on every (setting, seed), in parallel; rows come back in a fixed
/// order whatever the thread count.
pub fn compare(spec: &CompareSpec, progress: bool) -> Result<Vec<Row>, String> {
    let mut jobs = Vec::new();
    for c in &CONTENDERS {
        for &s in &spec.settings {
            for &seed in &spec.seeds {
                jobs.push((c, s, seed));
            }
        }
    }
    let bar = if progress {
        ProgressBar::new(jobs.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} elapsed, ~{eta} left")
            .map_err(|e| e.to_string())?,
    );
    let rows = jobs
        .par_iter()
        .map(|&(c, s, seed)| {
            let r = run(
                &spec_for(c, s, seed, spec.learn_steps, spec.test_steps),
                &mut NoObserver,
            )
            .map_err(|e| format!("{}: the core refused a step: {e:?}", c.name));
            bar.inc(1);
            r.map(|result| Row {
                contender: c.name,
                setting: s,
                seed,
                result,
            })
        })
        .collect::<Result<Vec<_>, _>>();
    bar.finish_and_clear();
    rows
}

fn estimate(rows: &[Row], name: &str, s: Setting, f: impl Fn(&RunResult) -> f64) -> Estimate {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.contender == name && r.setting == s)
        .map(|r| 100.0 * f(&r.result))
        .collect();
    Estimate::of(&xs)
}

fn cell(e: &Estimate) -> String {
    if e.half_width.is_finite() {
        format!("{:.1} ({:.1}-{:.1})", e.mean, e.low(), e.high())
    } else {
        format!("{:.1}", e.mean)
    }
}

/// compare.csv: one row per run.
pub fn csv(rows: &[Row]) -> Result<Vec<u8>, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "contender",
        "setting",
        "seed",
        "success",
        "success_at_half",
        "early_fraction",
        "constant_answer",
    ])
    .map_err(|e| e.to_string())?;
    for r in rows {
        w.write_record([
            r.contender.to_string(),
            r.setting.name().to_string(),
            r.seed.to_string(),
            r.result.success.to_string(),
            r.result.success_at_half.to_string(),
            r.result
                .early_fraction
                .map_or(String::new(), |f| f.to_string()),
            r.result.constant_answer.to_string(),
        ])
        .map_err(|e| e.to_string())?;
    }
    w.into_inner().map_err(|e| e.to_string())
}

/// The markdown tables: success, success at 50% of the reach, and the target check.
pub fn markdown(spec: &CompareSpec, rows: &[Row]) -> String {
    let seeds: Vec<String> = spec.seeds.iter().map(u64::to_string).collect();
    let mut md = format!(
        "Seeds {} (sweep seeds, as `alsm-sim run --seed`); every contender of a (setting, seed) \
         runs on the same reach streams. Success %, mean and 95% CI over the seeds.\n\n",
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
    for c in &CONTENDERS {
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
    for c in &CONTENDERS {
        md.push_str(&format!("| {} |", c.name));
        for &s in &spec.settings {
            let e = estimate(rows, c.name, s, |r| r.success_at_half);
            md.push_str(&format!(" {} |", cell(&e)));
        }
        md.push('\n');
    }
    md.push_str("\n### Against the target (paper + 10 points)\n\n| setting | target % | improved % | met |\n|---|---|---|---|\n");
    for &s in &spec.settings {
        let target = s.paper_success() + 10.0;
        let e = estimate(rows, IMPROVED.name, s, |r| r.success);
        md.push_str(&format!(
            "| {} | {:.1} | {:.1} | {} |\n",
            s.name(),
            target,
            e.mean,
            if e.mean >= target { "yes" } else { "no" }
        ));
    }
    md
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &CompareSpec,
    rows: &[Row],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let shown = [CONTENDERS[0], CONTENDERS[1], IMPROVED];
    let n = spec.settings.len().max(1) as f64;
    let mut chart = ChartBuilder::on(root)
        .caption("Success %: paper, faithful, improved", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(30)
        .y_label_area_size(45)
        .build_cartesian_2d(0.0..n, 0.0..118.0)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_x_axis()
        .y_desc("success %")
        .label_style(("sans-serif", 13))
        .draw()?;
    let colours = [
        RGBColor(160, 160, 160),
        RGBColor(38, 139, 210),
        RGBColor(42, 161, 152),
        RGBColor(220, 50, 47),
    ];
    for (i, &s) in spec.settings.iter().enumerate() {
        let base = i as f64;
        let mut bars = vec![(s.paper_success(), f64::NAN)];
        for c in &shown {
            let e = estimate(rows, c.name, s, |r| r.success);
            bars.push((e.mean, e.half_width));
        }
        for (k, &(mean, hw)) in bars.iter().enumerate() {
            let x = base + 0.1 + 0.2 * k as f64;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x, 0.0), (x + 0.17, mean)],
                colours[k].filled(),
            )))?;
            if hw.is_finite() {
                let xm = x + 0.085;
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(xm, (mean - hw).max(0.0)), (xm, (mean + hw).min(100.0))],
                    BLACK.stroke_width(1),
                )))?;
            }
        }
        chart.draw_series(std::iter::once(Text::new(
            s.name().to_string(),
            (base + 0.45, 104.0),
            ("sans-serif", 15).into_font(),
        )))?;
    }
    let names = ["paper", shown[0].name, shown[1].name, shown[2].name];
    for (k, name) in names.iter().enumerate() {
        let x = 0.05 + k as f64 * n / 4.0;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(x, 110.0), (x + 0.04 * n, 114.0)],
            colours[k].filled(),
        )))?;
        chart.draw_series(std::iter::once(Text::new(
            name.to_string(),
            (x + 0.05 * n, 115.0),
            ("sans-serif", 13).into_font(),
        )))?;
    }
    Ok(())
}

/// Writes compare.csv, COMPARE.md and compare.svg/png into `out` (temporary names; the
/// caller commits).
pub fn write_all(out: &mut OutDir, spec: &CompareSpec, rows: &[Row]) -> Result<String, String> {
    let md = markdown(spec, rows);
    out.write("compare.csv", &csv(rows)?)?;
    out.write(
        "COMPARE.md",
        format!("# The improved profile against the paper-faithful rule\n\n{md}\n![success](compare.svg)\n").as_bytes(),
    )?;
    plot_both(
        out,
        "compare",
        (760, 420),
        &|r| draw(r, spec, rows).map_err(|e| format!("{e:?}")),
        &|r| draw(r, spec, rows).map_err(|e| format!("{e:?}")),
    )?;
    Ok(md)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ablations_remove_exactly_one_option() {
        let improved = Rule::IMPROVED.0;
        for c in &CONTENDERS[3..] {
            assert_eq!((improved & !c.rule.0).count_ones(), 1, "{}", c.name);
            assert_eq!(c.rule.0 & !improved, 0);
            assert_eq!((c.lr, c.cl), (LrSetting::R0, ClSetting::L6));
        }
    }

    #[test]
    fn contenders_share_the_reach_streams() {
        let a = spec_for(&CONTENDERS[0], Setting::B, 201, 1000, 1000);
        let b = spec_for(&IMPROVED, Setting::B, 201, 1000, 1000);
        assert_eq!(a.seed, b.seed);
        assert_ne!((a.lr, a.rule), (b.lr, b.rule));
    }
}
