//! Where every run's [`RunSpec`] comes from: a sweep seed, the run's coordinates, the
//! network it runs and its durations. Every command derives its runs here, so a run of one
//! experiment is the run of another whenever their coordinates agree.
//!
//! Two things are kept apart:
//! - the [`Coords`] (sweep seed, setting, LR x CL cell, repetition) fix the run's seed, so
//!   the world, the scenes, every reach and the network's initial draw;
//! - the [`Model`] (LR, CL and rule options) is the network that learns on that world.
//!
//! In the sweep and in `alsm-sim run` the model is the one its cell names. `compare`,
//! `baselines` and `fixed` run several models on one world: the streams of `alsm-sim run
//! --seed S --setting X` with its defaults ([`Coords::run_default`]: R6, L6, rep 0),
//! whatever the model's own LR and CL.

use crate::choices::Choices;
use crate::protocol::{secs_to_steps, RunSpec, Setting, LEARN_SECS, TEST_SECS};
use crate::rng::run_seed;
use crate::setup::Setup;
use alsm::{ClSetting, LrSetting, Rule};

/// The crate's version, and the git commit it was built from ("unknown" when built outside
/// a git checkout, see build.rs): every output records both.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
pub const COMMIT: &str = match option_env!("ALSM_GIT_COMMIT") {
    Some(c) => c,
    None => "unknown",
};

/// The background current of `--noise`. Not given, a run keeps the rule bits it has (the
/// profile's, or `--rule`'s); given, it sets or clears `alsm::rule::bits::BACKGROUND_CURRENT`
/// in them. The outputs record it in the rule bits (0x80).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Noise {
    /// No background current: the paper's reservoir, silent without input.
    None,
    /// Izhikevich's (2003) random thalamic current every 1 ms step: Gaussian, sd 5 for
    /// excitatory and 2 for inhibitory neurons.
    Thalamic,
}

impl Noise {
    /// `rule` with the background-current bit set (thalamic) or cleared (none).
    pub fn apply(self, rule: Rule) -> Rule {
        let bit = alsm::rule::bits::BACKGROUND_CURRENT;
        match self {
            Noise::None => Rule(rule.0 & !bit),
            Noise::Thalamic => Rule(rule.0 | bit),
        }
    }
}

/// `model` with `noise` applied to its rule bits, if given.
pub fn with_noise(model: Model, noise: Option<Noise>) -> Model {
    Model {
        rule: noise.map_or(model.rule, |n| n.apply(model.rule)),
        ..model
    }
}

/// The name of a rule's profile, as the outputs record it: "paper", "improved", or
/// "custom" for any other set of options (the bits themselves are recorded beside it).
pub fn profile_name(rule: Rule) -> &'static str {
    if rule == Model::PAPER.rule {
        "paper"
    } else if rule == Model::IMPROVED.rule {
        "improved"
    } else {
        "custom"
    }
}

/// Seeds as decimal text: JSON readers keep numbers as doubles, which round seeds above
/// 2^53. CSV cells are text anyway, so the files read the same; both forms read back.
pub mod seed_text {
    use serde::{de, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(seed: &u64, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(seed)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
        struct Seed;
        impl de::Visitor<'_> for Seed {
            type Value = u64;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a seed (an unsigned 64-bit integer, or its decimal text)")
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<u64, E> {
                Ok(v)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<u64, E> {
                v.parse().map_err(E::custom)
            }
        }
        d.deserialize_any(Seed)
    }
}

/// Longest phase a run accepts (s): one hour keeps the step counts far inside u32.
pub const MAX_SECS: f64 = 3600.0;

/// Whether `secs` is a duration a run accepts for its learning or testing phase:
/// finite, positive and at most [`MAX_SECS`].
pub fn valid_secs(secs: f64) -> bool {
    secs.is_finite() && secs > 0.0 && secs <= MAX_SECS
}

/// How long a run learns and tests, in 1 ms steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Steps {
    pub learn: u32,
    pub test: u32,
}

impl Steps {
    pub fn from_secs(learn_secs: f64, test_secs: f64) -> Self {
        Steps {
            learn: secs_to_steps(learn_secs),
            test: secs_to_steps(test_secs),
        }
    }

    /// The paper's: about 3 minutes of learning, 30 s of testing.
    pub fn paper() -> Self {
        Steps::from_secs(LEARN_SECS, TEST_SECS)
    }
}

/// The network of a run: Table I's LR and CL settings and the rule options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    pub lr: LrSetting,
    pub cl: ClSetting,
    pub rule: Rule,
}

impl Model {
    /// The paper's aLSM with both parameters adaptive, the default of `alsm-sim run`.
    pub const PAPER: Model = Model {
        lr: LrSetting::R6,
        cl: ClSetting::L6,
        rule: Rule::PAPER,
    };
    /// One configuration for every setting, chosen on validation seeds 101-106
    /// (`results/DIAGNOSIS.md`).
    pub const IMPROVED: Model = Model {
        lr: LrSetting::R0,
        cl: ClSetting::L6,
        rule: Rule::IMPROVED,
    };
}

/// The profiles of `--profile`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Profile {
    /// The paper's rule, as printed and as docs/paper-notes.md reads it.
    Paper,
    /// R0, L6 and `Rule::IMPROVED`: one configuration for every setting.
    Improved,
}

impl Profile {
    /// The model a run of the profile uses unless told otherwise.
    pub fn model(self) -> Model {
        match self {
            Profile::Paper => Model::PAPER,
            Profile::Improved => Model::IMPROVED,
        }
    }

    /// The profile's model, with the LR, CL or rule options given instead of its own.
    pub fn model_with(
        self,
        lr: Option<LrSetting>,
        cl: Option<ClSetting>,
        rule: Option<Rule>,
    ) -> Model {
        let m = self.model();
        Model {
            lr: lr.unwrap_or(m.lr),
            cl: cl.unwrap_or(m.cl),
            rule: rule.unwrap_or(m.rule),
        }
    }
}

/// The run that `alsm-sim run` (and `trace`, `render`, and the Python package's
/// `alsm.sim.run`) makes of its arguments: `model` at its own cell of sweep `seed`,
/// repetition `rep`, with the network's seed given or derived from the run's.
pub fn single_run(
    seed: u64,
    setting: Setting,
    model: &Model,
    rep: usize,
    network_seed: Option<u64>,
    steps: Steps,
) -> RunSpec {
    RunSpec {
        network_seed,
        ..Coords::of_model(seed, setting, model, rep).spec(model, steps)
    }
}

/// A run's coordinates: the sweep seed and the run's place in the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Coords {
    pub seed: u64,
    pub setting: Setting,
    pub lr: LrSetting,
    pub cl: ClSetting,
    pub rep: usize,
}

impl Coords {
    /// The cell of `model` itself: how the sweep and `alsm-sim run` place a run.
    pub fn of_model(seed: u64, setting: Setting, model: &Model, rep: usize) -> Self {
        Coords {
            seed,
            setting,
            lr: model.lr,
            cl: model.cl,
            rep,
        }
    }

    /// The coordinates of `alsm-sim run --seed seed --setting setting` with its defaults
    /// (the paper profile: R6, L6, rep 0), whose streams the multi-model experiments share.
    pub fn run_default(seed: u64, setting: Setting) -> Self {
        Coords::of_model(seed, setting, &Model::PAPER, 0)
    }

    /// The run's own seed (`rng::run_seed`): it depends on the coordinates alone, so any
    /// thread count, and any command, gives the same run.
    pub fn run_seed(&self) -> u64 {
        run_seed(
            self.seed,
            self.setting.index(),
            self.lr.index() as usize,
            self.cl.index() as usize,
            self.rep,
        )
    }

    /// `model` learning on these coordinates' world for `steps`; the network's seed derives
    /// from the run seed too. The network's other values and the world are the defaults.
    pub fn spec(&self, model: &Model, steps: Steps) -> RunSpec {
        RunSpec {
            setting: self.setting,
            lr: model.lr,
            cl: model.cl,
            rep: self.rep,
            seed: self.run_seed(),
            learn_steps: steps.learn,
            test_steps: steps.test,
            network_seed: None,
            rule: model.rule,
            setup: Setup::DEFAULT,
            choices: Choices::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_cell_is_the_run_of_its_coordinates() {
        let m = Model {
            lr: LrSetting::R3,
            cl: ClSetting::L1,
            rule: Rule::PAPER,
        };
        let s = Coords::of_model(7, Setting::C, &m, 2).spec(&m, Steps::paper());
        assert_eq!(
            s,
            RunSpec::paper(Setting::C, m.lr, m.cl, 2, run_seed(7, 2, 3, 1, 2))
        );
    }

    #[test]
    fn other_models_share_the_default_run_streams() {
        let c = Coords::run_default(201, Setting::B);
        let paper = c.spec(&Model::PAPER, Steps::paper());
        let improved = c.spec(&Model::IMPROVED, Steps::paper());
        assert_eq!(paper.seed, improved.seed);
        assert_eq!(
            paper,
            Coords::of_model(201, Setting::B, &Model::PAPER, 0).spec(&Model::PAPER, Steps::paper())
        );
        assert_ne!((paper.lr, paper.rule), (improved.lr, improved.rule));
    }

    #[test]
    fn noise_sets_and_clears_only_the_background_bit() {
        let bit = alsm::rule::bits::BACKGROUND_CURRENT;
        let thalamic = with_noise(Model::IMPROVED, Some(Noise::Thalamic));
        assert_eq!(thalamic.rule, Rule(Rule::IMPROVED.0 | bit));
        assert_eq!(
            (thalamic.lr, thalamic.cl),
            (Model::IMPROVED.lr, Model::IMPROVED.cl)
        );
        assert_eq!(with_noise(thalamic, Some(Noise::None)), Model::IMPROVED);
        assert_eq!(with_noise(thalamic, None), thalamic, "not given: unchanged");
        assert_eq!(profile_name(thalamic.rule), "custom");
    }

    #[test]
    fn a_profile_gives_way_to_what_is_asked() {
        let m = Profile::Improved.model_with(Some(LrSetting::R2), None, None);
        assert_eq!(
            (m.lr, m.cl, m.rule),
            (LrSetting::R2, ClSetting::L6, Rule::IMPROVED)
        );
        assert_eq!(Profile::Paper.model_with(None, None, None), Model::PAPER);
    }
}
