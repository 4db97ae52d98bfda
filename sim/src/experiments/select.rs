//! `alsm-sim select`: variants of the improved profile, each run on the same reach streams
//! and seeds, ranked by their mean success in one setting. It is how a variant is chosen on
//! validation seeds and then reported, alone, on fresh ones; every candidate's every run is
//! kept (select.csv), so that a choice can be audited.
//!
//! The candidates ask why the online aLSM trails the offline ESN with four objects (setting
//! D), one lever at a time: the learning time, the reservoir's size, the schedules, and
//! the rule options the profile leaves out or keeps.

use super::compare::{estimate, improved_with, Contender, Row, IMPROVED};
use crate::metrics::Estimate;
use crate::protocol::Setting;
use crate::spec::Model;
use alsm::rule::bits;
use alsm::schedule::{ClSetting, LrSetting};
use alsm::Rule;

/// The improved profile's options and schedules at another LR/CL pair.
const fn improved_at(name: &'static str, lr: LrSetting, cl: ClSetting) -> Contender {
    Contender::of(
        name,
        Model {
            lr,
            cl,
            rule: Rule::IMPROVED,
        },
    )
}

/// Every candidate, in report order (ties in the ranking go to the earlier one).
pub const CANDIDATES: [Contender; 14] = [
    IMPROVED,
    Contender {
        name: "improved with 2x learning",
        learning: 2,
        ..IMPROVED
    },
    Contender {
        name: "improved with 4x learning",
        learning: 4,
        ..IMPROVED
    },
    Contender {
        name: "improved with 300 neurons",
        neurons: 300,
        ..IMPROVED
    },
    Contender {
        name: "improved with 1000 neurons",
        neurons: 1000,
        ..IMPROVED
    },
    Contender {
        name: "improved with 300 neurons and 4x learning",
        neurons: 300,
        learning: 4,
        ..IMPROVED
    },
    improved_at("improved at R0/L5", LrSetting::R0, ClSetting::L5),
    improved_at("improved at R0/L2", LrSetting::R0, ClSetting::L2),
    improved_at("improved at R1/L6", LrSetting::R1, ClSetting::L6),
    improved_at("improved at R6/L6", LrSetting::R6, ClSetting::L6),
    improved_with(
        "improved + normalised update",
        Rule::IMPROVED.0 | bits::NORMALISED_UPDATE,
    ),
    improved_with(
        "improved + background current",
        Rule::IMPROVED.0 | bits::BACKGROUND_CURRENT,
    ),
    improved_with(
        "improved - decay leak",
        Rule::IMPROVED.0 & !bits::DECAY_LEAK,
    ),
    improved_with(
        "improved - decay leak + background current",
        (Rule::IMPROVED.0 & !bits::DECAY_LEAK) | bits::BACKGROUND_CURRENT,
    ),
];

/// The candidates named in `list` (comma-separated, each once, in table order), or all of
/// them for "all".
pub fn parse_candidates(list: &str) -> Result<Vec<Contender>, String> {
    if list.trim() == "all" {
        return Ok(CANDIDATES.to_vec());
    }
    let mut chosen = Vec::new();
    for name in list.split(',').map(str::trim) {
        let c = CANDIDATES.iter().find(|c| c.name == name).ok_or_else(|| {
            let names: Vec<&str> = CANDIDATES.iter().map(|c| c.name).collect();
            format!("unknown candidate '{name}' (one of: {})", names.join("; "))
        })?;
        if !chosen.contains(c) {
            chosen.push(*c);
        }
    }
    chosen.sort_by_key(|c| CANDIDATES.iter().position(|k| k == c));
    Ok(chosen)
}

/// Each candidate's success in `setting` over the seeds (the estimate of
/// `compare::estimate`), best mean first.
pub fn ranking(
    candidates: &[Contender],
    rows: &[Row],
    setting: Setting,
) -> Vec<(&'static str, Estimate)> {
    best_first(
        candidates
            .iter()
            .map(|c| (c.name, estimate(rows, c.name, setting, |r| r.success)))
            .collect(),
    )
}

/// `scores` ordered by mean, highest first; a stable sort, so equal means keep their order.
fn best_first(mut scores: Vec<(&'static str, Estimate)>) -> Vec<(&'static str, Estimate)> {
    scores.sort_by(|a, b| b.1.mean.total_cmp(&a.1.mean));
    scores
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiments::compare::CompareSpec;
    use crate::experiments::Experiment;

    #[test]
    fn candidates_have_distinct_names_and_differ_from_the_profile_once_each() {
        for (i, c) in CANDIDATES.iter().enumerate() {
            assert!(
                CANDIDATES[..i].iter().all(|k| k.name != c.name),
                "{}",
                c.name
            );
            assert!(
                !c.name.contains(','),
                "{}: the list splits at commas",
                c.name
            );
            assert!(
                CANDIDATES[..i]
                    .iter()
                    .all(|k| (k.model, k.learning, k.neurons) != (c.model, c.learning, c.neurons)),
                "{} repeats an earlier candidate",
                c.name
            );
        }
        assert_eq!(CANDIDATES[0], IMPROVED);
    }

    #[test]
    fn parse_takes_names_in_table_order_and_refuses_unknown_ones() {
        let got = parse_candidates("improved with 4x learning, improved").unwrap();
        assert_eq!(got, vec![CANDIDATES[0], CANDIDATES[2]]);
        assert_eq!(parse_candidates("all").unwrap().len(), CANDIDATES.len());
        let e = parse_candidates("improved,bigger").unwrap_err();
        assert!(e.contains("unknown candidate 'bigger'"), "{e}");
    }

    #[test]
    fn a_candidate_learns_longer_and_larger_on_the_same_streams() {
        let spec = CompareSpec::short(&[IMPROVED, CANDIDATES[5]], Setting::D, 101);
        let jobs = spec.jobs();
        let base = jobs[0].0.spec(&jobs[0].1, spec.steps);
        let big = jobs[1].0.spec(&jobs[1].1, spec.steps);
        assert_eq!(base.seed, big.seed, "the same world and reaches");
        assert_eq!((base.learn_steps, big.learn_steps), (1000, 4000));
        assert_eq!((base.test_steps, big.test_steps), (1000, 1000));
        assert_eq!(
            (base.setup.network.neurons, big.setup.network.neurons),
            (150, 300)
        );
    }

    #[test]
    fn the_best_mean_comes_first_and_ties_keep_their_order() {
        let e = |mean| Estimate {
            n: 2,
            mean,
            low: mean - 1.0,
            high: mean + 1.0,
        };
        let got = best_first(vec![("a", e(50.0)), ("b", e(75.0)), ("c", e(50.0))]);
        let names: Vec<&str> = got.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, ["b", "a", "c"]);
    }
}
