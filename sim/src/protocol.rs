//! The experiment of Sec. IV: learning with the robot's own hand, then testing on the
//! experimenter's, in the four object settings A-D.
//!
//! One run:
//! 1. **Learning** (about 3 simulated minutes). Each cycle: a pause at rest, a reach by the
//!    robot to an object it picked, the automatic reward at the reach's end, and the return
//!    to rest. The network steps on the STO of the robot's hand with the reached object as
//!    its target. Before the first reach (the first pause) it gets AllNeg whenever all of its
//!    outputs are negative (Sec. II.B, "at the initialization of the aLSM").
//! 2. **Testing** (about 30 simulated seconds). The same cycle with the experimenter's arm;
//!    the target is unknown, so nothing learns and t, Omega and CL stay frozen (the core does
//!    that). OUT is cleared at the start of each test reach and judged at its end.
//!
//! Choices the paper leaves open, each a named constant here:
//! - the target stays set from the start of a learning reach until the next one starts (the
//!   robot knows what it last reached for), so the learning clock t runs with the 3-minute
//!   clock, and tf is the number of learning steps after the first pause: t = tf at the end,
//!   as Table I's schedules assume;
//! - OUT is also cleared at the start of each learning reach, so that each reward judges one
//!   reach, exactly as each test reach is judged (`CLEAR_OUT_AT_LEARNING_REACH`);
//! - objects are picked in shuffled blocks: every object once per block, in random order, in
//!   learning and in testing alike, so that no object is starved by chance in a 30 s test;
//! - success is strict: argmax(OUT) at the end of the reach is the reached object and no
//!   other output ties with it (otherwise a silent network, all outputs 0, would "predict"
//!   object 0 and score 50% in setting A).
//!
//! `RunSpec::choices` switches some of these to another reading (`crate::choices`, the
//! factors of `alsm-sim sensitivity`); its default is the protocol above.

use crate::choices::Choices;
use crate::rng::{stream_seed, SimRng, STREAM_NETWORK, STREAM_WORLD};
use crate::setup::Setup;
use crate::vision::{Sto, DT, MAX_OBJECTS};
use crate::world::{noisy_rest, place_fixed, Arm, Joints, Motion, Movement, Object, Point, World};
use alsm::config::{FAN_OUT, INPUT_FAN_OUT};
use alsm::dense::DenseTables;
use alsm::{ClSetting, Config, HostNetwork, LrSetting, Network, Reward, Rule};
use serde::{Deserialize, Serialize};

/// Paper, Sec. IV: learning lasts about 3 minutes.
pub const LEARN_SECS: f64 = 180.0;
/// Paper, Sec. IV: testing lasts 30 seconds.
pub const TEST_SECS: f64 = 30.0;
/// Chosen: the pause at rest before each reach.
pub const PAUSE_MS: u32 = 300;
/// Chosen: the first pause of learning, during which AllNeg may fire.
pub const INITIAL_REST_MS: u32 = 500;
/// Chosen: clear OUT at the start of every learning reach (see the module docs).
pub const CLEAR_OUT_AT_LEARNING_REACH: bool = true;

/// The network of a run with `N` reservoir neurons: the core's f32 network on dense input
/// rows (`alsm::dense`), up to [`MAX_OBJECTS`] objects. `SimNetwork<150>` is
/// [`HostNetwork`], the same results bit for bit as `alsm::DefaultNetwork` and a faster step
/// on this host.
pub type SimNetwork<const N: usize> = Network<
    N,
    MAX_OBJECTS,
    FAN_OUT,
    INPUT_FAN_OUT,
    DenseTables<N, MAX_OBJECTS, FAN_OUT, INPUT_FAN_OUT>,
>;

/// The object settings of Sec. IV and Fig. 8.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
pub enum Setting {
    A,
    B,
    C,
    D,
}

impl Setting {
    pub const ALL: [Setting; 4] = [Setting::A, Setting::B, Setting::C, Setting::D];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn name(self) -> &'static str {
        ["A", "B", "C", "D"][self.index()]
    }

    /// Parses "A".."D" (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.trim().to_ascii_uppercase().as_str() {
            "A" => Some(Setting::A),
            "B" => Some(Setting::B),
            "C" => Some(Setting::C),
            "D" => Some(Setting::D),
            _ => None,
        }
    }

    /// A and B have 2 objects, C and D have 4.
    pub fn n_objects(self) -> usize {
        match self {
            Setting::A | Setting::B => 2,
            Setting::C | Setting::D => 4,
        }
    }

    /// B and D place the objects at random (at least 70 px apart).
    pub fn random(self) -> bool {
        matches!(self, Setting::B | Setting::D)
    }

    /// A and C keep only the reached object in the scene during testing; B and D keep all.
    pub fn test_keeps_only_reached(self) -> bool {
        !self.random()
    }

    /// The paper's mean success rate (%) for this setting (Sec. IV.A-D).
    pub fn paper_success(self) -> f64 {
        [75.5, 69.38, 42.85, 34.69][self.index()]
    }

    /// The paper's Env minus !Env difference (points, Fig. 10 and Sec. IV).
    pub fn paper_env_gain(self) -> f64 {
        [30.0, 20.0, 2.0, 19.0][self.index()]
    }

    /// The scene during learning in `world`.
    pub fn learning_scene(self, world: &World, rng: &mut SimRng) -> Vec<Object> {
        match self {
            Setting::A => place_fixed(&world.layout_a),
            Setting::C => place_fixed(&world.layout_c),
            Setting::B | Setting::D => world.place_random(rng, self.n_objects(), None),
        }
    }

    /// The objects during testing: the same fixed positions in A and C; in B and D new
    /// random positions, each object away from where it was during learning.
    pub fn test_scene(self, world: &World, rng: &mut SimRng, learning: &[Object]) -> Vec<Object> {
        if self.random() {
            world.place_random(rng, self.n_objects(), Some(learning))
        } else {
            learning.to_vec()
        }
    }

    /// Which objects are visible while object `reached` is the one being reached in testing.
    pub fn test_visible(self, objects: &[Object], reached: usize) -> Vec<Option<Point>> {
        objects
            .iter()
            .enumerate()
            .map(|(i, o)| (!self.test_keeps_only_reached() || i == reached).then_some(o.pos))
            .collect()
    }
}

/// What one run is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSpec {
    pub setting: Setting,
    pub lr: LrSetting,
    pub cl: ClSetting,
    pub rep: usize,
    /// The run's own seed (see `rng::run_seed`).
    pub seed: u64,
    pub learn_steps: u32,
    pub test_steps: u32,
    /// The network's seed, if not derived from `seed`. The C library's reservoir is a flash
    /// table built for one seed (`alsm_ffi::ALSM_RESERVOIR_SEED`), so a run meant for the C
    /// replay uses that one; the world's draws still derive from `seed`.
    pub network_seed: Option<u64>,
    /// The learning-rule options (`alsm::rule`); `Rule::PAPER` for the paper-faithful model.
    pub rule: Rule,
    /// The network's size and values and the world (`Setup::DEFAULT` unless an experiment
    /// file says otherwise).
    pub setup: Setup,
    /// The protocol's open choices (`Choices::default()`: the protocol described above).
    pub choices: Choices,
}

/// Seconds to steps (1 ms each), at least 1.
pub fn secs_to_steps(secs: f64) -> u32 {
    ((secs / DT).round() as u32).max(1)
}

impl RunSpec {
    /// The paper's durations.
    pub fn paper(setting: Setting, lr: LrSetting, cl: ClSetting, rep: usize, seed: u64) -> Self {
        RunSpec {
            setting,
            lr,
            cl,
            rep,
            seed,
            learn_steps: secs_to_steps(LEARN_SECS),
            test_steps: secs_to_steps(TEST_SECS),
            network_seed: None,
            rule: Rule::PAPER,
            setup: Setup::DEFAULT,
            choices: Choices::default(),
        }
    }

    /// A short run of the paper's aLSM (R6, L6, rep 0) on a given run seed, for tests.
    #[cfg(test)]
    pub(crate) fn short(setting: Setting, seed: u64, learn_steps: u32, test_steps: u32) -> Self {
        RunSpec {
            learn_steps,
            test_steps,
            ..RunSpec::paper(setting, LrSetting::R6, ClSetting::L6, 0, seed)
        }
    }

    /// tf of Table I: the learning steps after the first pause, which is when t advances.
    pub fn tf(&self) -> u32 {
        self.learn_steps.saturating_sub(INITIAL_REST_MS).max(1)
    }

    /// The core's configuration for this run.
    pub fn config(&self) -> Config {
        self.setup.network.apply(Config {
            n_objects: self.setting.n_objects(),
            seed: self
                .network_seed
                .unwrap_or_else(|| stream_seed(self.seed, STREAM_NETWORK)),
            lr: self.lr,
            cl: self.cl,
            tf: self.tf(),
            rule: self.rule,
            ..Config::default()
        })
    }
}

/// The phase of the experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Phase {
    Learn,
    Test,
}

/// What the hand is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Stage {
    Rest,
    Reach,
    Return,
}

/// One test reach, as judged.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TestReach {
    pub object: usize,
    pub predicted: usize,
    pub success: bool,
    pub success_at_half: bool,
    /// Fraction of the reach completed when the prediction became right and stayed right
    /// to the end; None if it was wrong at the end.
    pub early_fraction: Option<f64>,
    pub ambiguity: f32,
    pub steps: u32,
}

/// Hooks for the trace and the renderer, on the network `Net` the run steps; every method
/// defaults to nothing, so the sweep's observer costs nothing.
pub trait Observer<Net = HostNetwork> {
    /// After each step: the hand, the STO fed to the network, and the network after the step.
    fn step(&mut self, _phase: Phase, _stage: Stage, _hand: Point, _sto: &[f32], _net: &Net) {}
    /// Before the target changes.
    fn target(&mut self, _target: Option<usize>) {}
    /// Before a reward is applied; `auto` is true for the automatic end-of-reach reward
    /// (whose kind the core resolves to `kind`).
    fn reward(&mut self, _kind: Reward, _object: Option<usize>, _auto: bool, _net: &Net) {}
    /// Before OUT is cleared.
    fn clear(&mut self, _net: &Net) {}
    /// When the scene changes: the arm in use and the visible objects.
    fn scene(&mut self, _phase: Phase, _visible: &[Option<Point>]) {}
    /// At the end of each test reach.
    fn test_reach(&mut self, _reach: &TestReach, _net: &Net) {}
}

/// The observer that records nothing, on a network of any size.
pub struct NoObserver;
impl<Net> Observer<Net> for NoObserver {}

/// Everything one run measured (a row of runs.csv, which reads back into it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    pub setting: Setting,
    #[serde(
        serialize_with = "crate::table1::serialize",
        deserialize_with = "crate::table1::deserialize"
    )]
    pub lr: LrSetting,
    #[serde(
        serialize_with = "crate::table1::serialize",
        deserialize_with = "crate::table1::deserialize"
    )]
    pub cl: ClSetting,
    pub rep: usize,
    #[serde(with = "crate::spec::seed_text")]
    pub seed: u64,
    /// Share of test reaches whose final argmax is the reached object (0..1).
    pub success: f64,
    /// Share of test reaches whose argmax at 50% of the reach is the reached object.
    pub success_at_half: f64,
    /// Mean, over successful test reaches, of the fraction of the reach after which the
    /// prediction was right and stayed right; None if no reach succeeded.
    pub early_fraction: Option<f64>,
    /// Mean Omega(OUT) of the prediction at the end of the test reaches.
    pub mean_ambiguity: f64,
    pub learn_reaches: u32,
    pub test_reaches: u32,
    pub pos_known: u32,
    pub neg_known: u32,
    pub all_neg: u32,
    /// AllNeg rewards applied in the first pause, before the first reach.
    pub all_neg_initial: u32,
    pub peak_charge: f32,
    /// Every test reach got the same answer.
    pub constant_answer: bool,
    pub wo_mean: f64,
    pub wo_min: f32,
    pub wo_max: f32,
    /// Spikes per neuron per second with the hand at rest, and while it reaches (both phases).
    pub rate_rest_hz: f64,
    pub rate_reach_hz: f64,
    /// LR and CL frozen at the end of learning.
    pub final_lr: f32,
    pub final_cl: f32,
    /// Wilson's 95% interval of `success` over the run's test reaches (0..1).
    pub success_low: f64,
    pub success_high: f64,
    // What produced the run, so that a row describes itself: the rule's profile and its
    // option bits (`alsm::rule::bits`), the durations in 1 ms steps, the reservoir's size
    // and seed, and the simulator's version and git commit.
    pub profile: String,
    pub rule: u32,
    pub learn_steps: u32,
    pub test_steps: u32,
    pub neurons: usize,
    #[serde(with = "crate::spec::seed_text")]
    pub network_seed: u64,
    pub version: String,
    pub commit: String,
    #[serde(skip)]
    pub reaches: Vec<TestReach>,
}

impl RunResult {
    /// The run's record, as `alsm-sim run --json` prints it (its `run` object) and the
    /// Python package's `alsm.sim.run` returns it: serde's form as a `serde_json::Value`,
    /// in which each f32 is widened to the f64 of the same value (`wo_max` reads
    /// 2.514822483062744, not 2.5148225), so that a reader gets the f32 exactly.
    pub fn record(&self) -> serde_json::Value {
        // A derived Serialize of plain numbers, strings and bools cannot fail.
        serde_json::to_value(self).unwrap_or_default()
    }
}

/// Whether `object` holds the strict maximum of `out`: the protocol's judgement of a
/// prediction (a tie is none), for the f32 network's outputs, the fixed-point network's and
/// a baseline's scores alike.
pub fn strictly_predicts<T: PartialOrd + Copy>(out: &[T], object: usize) -> bool {
    match out.get(object) {
        Some(&o) => out.iter().enumerate().all(|(k, &x)| k == object || x < o),
        None => false,
    }
}

/// Shuffled blocks of object indices.
struct Picker {
    order: [usize; MAX_OBJECTS],
    n: usize,
    next: usize,
}

impl Picker {
    fn new(n: usize) -> Self {
        Picker {
            order: [0; MAX_OBJECTS],
            n: n.min(MAX_OBJECTS),
            next: usize::MAX,
        }
    }

    fn pick(&mut self, rng: &mut SimRng) -> usize {
        if self.next >= self.n {
            for (i, o) in self.order.iter_mut().enumerate() {
                *o = i;
            }
            rng.shuffle(&mut self.order[..self.n]);
            self.next = 0;
        }
        let o = self.order[self.next];
        self.next += 1;
        o
    }
}

/// The stepping machinery of one run.
struct Sim<'o, const N: usize, O: Observer<SimNetwork<N>>> {
    net: SimNetwork<N>,
    motion: Motion,
    /// `Choices::jump_home`: the hand jumps home after a reach instead of moving back.
    jump_home: bool,
    sto: Sto,
    buf: [f32; MAX_OBJECTS],
    visible: [Option<Point>; MAX_OBJECTS],
    n: usize,
    obs: &'o mut O,
    rest_steps: u64,
    rest_spikes: u64,
    reach_steps: u64,
    reach_spikes: u64,
}

impl<const N: usize, O: Observer<SimNetwork<N>>> Sim<'_, N, O> {
    fn set_scene(&mut self, phase: Phase, visible: &[Option<Point>]) {
        self.visible = [None; MAX_OBJECTS];
        self.visible[..visible.len()].copy_from_slice(visible);
        self.sto.reset();
        self.obs.scene(phase, &self.visible[..self.n]);
    }

    fn advance(
        &mut self,
        arm: &Arm,
        q: Joints,
        phase: Phase,
        stage: Stage,
    ) -> Result<(), alsm::Error> {
        let hand = arm.fk(q);
        let n = self.n;
        self.sto
            .observe(hand, &self.visible[..n], &mut self.buf[..n]);
        let before = self.net.stats().spikes;
        self.net.step(&self.buf[..n])?;
        let fired = self.net.stats().spikes - before;
        match stage {
            Stage::Rest => {
                self.rest_steps += 1;
                self.rest_spikes += fired;
            }
            Stage::Reach => {
                self.reach_steps += 1;
                self.reach_spikes += fired;
            }
            Stage::Return => {}
        }
        self.obs.step(phase, stage, hand, &self.buf[..n], &self.net);
        Ok(())
    }

    fn set_target(&mut self, t: Option<usize>) -> Result<(), alsm::Error> {
        if self.net.target() != t {
            self.obs.target(t);
            self.net.set_target(t)?;
        }
        Ok(())
    }

    fn clear(&mut self) {
        self.obs.clear(&self.net);
        self.net.clear_outputs();
    }

    /// The next reach, from the hand's pose `q` at rest to `goal`, after `pause` steps at
    /// rest, both only if they fit in the phase: `(phase, elapsed, length)` says which
    /// phase it is, how many of its steps have been taken and how many it has. The pause is
    /// stepped here; the reach is returned for the caller to step. Else (no path, or no
    /// time left) the phase is over: None, once the hand has stayed at `q` for the rest of
    /// it.
    fn pause_then_reach(
        &mut self,
        arm: &Arm,
        rng: &mut SimRng,
        q: Joints,
        goal: Point,
        pause: u32,
        (phase, elapsed, length): (Phase, u32, u32),
    ) -> Result<Option<Movement>, alsm::Error> {
        let reach = Movement::to_point(arm, rng, q, goal, &self.motion)
            .filter(|reach| elapsed + pause + reach.steps <= length);
        let Some(reach) = reach else {
            for _ in elapsed..length {
                self.advance(arm, q, phase, Stage::Rest)?;
            }
            return Ok(None);
        };
        for _ in 0..pause {
            self.advance(arm, q, phase, Stage::Rest)?;
        }
        Ok(Some(reach))
    }

    /// The hand's return from where `reach` ended to a fresh rest pose, cut short after
    /// `budget` steps (what is left of the phase), or with `jump_home` the hand put at rest
    /// at once. Returns the pose reached and the steps taken.
    fn return_to_rest(
        &mut self,
        arm: &Arm,
        rng: &mut SimRng,
        reach: &Movement,
        phase: Phase,
        budget: u32,
    ) -> Result<(Joints, u32), alsm::Error> {
        let m = self.motion;
        let rest = noisy_rest(arm, rng, m.rest_noise_px);
        let back = Movement::between(rng, reach.at(reach.steps), rest, m.return_ms, &m);
        let steps = back.steps.min(budget);
        if self.jump_home {
            // The same draws and the same time as the movement, so that every later reach
            // is the default run's; the hand waits at rest, and STO takes no derivative
            // across the jump.
            self.sto.reset();
            for _ in 1..=steps {
                self.advance(arm, rest, phase, Stage::Rest)?;
            }
            return Ok((rest, steps));
        }
        for k in 1..=steps {
            self.advance(arm, back.at(k), phase, Stage::Return)?;
        }
        Ok((back.at(steps), steps))
    }
}

/// The world's generator of a run and the objects it placed first: the learning scene and
/// the test scene. The protocol goes on drawing from the generator; a picture of the run
/// needs only the scenes.
pub fn scenes(spec: &RunSpec) -> (SimRng, Vec<Object>, Vec<Object>) {
    let world = &spec.setup.world;
    let mut rng = SimRng::new(stream_seed(spec.seed, STREAM_WORLD));
    let learn = spec.setting.learning_scene(world, &mut rng);
    let test = spec.setting.test_scene(world, &mut rng, &learn);
    (rng, learn, test)
}

/// Runs one experiment on the [`HostNetwork`] (150 neurons), watched by `obs`; a spec of
/// another size is refused (`Error::Config`): see [`run_any`].
pub fn run<O: Observer>(spec: &RunSpec, obs: &mut O) -> Result<RunResult, alsm::Error> {
    if spec.setup.network.neurons != 150 {
        return Err(alsm::Error::Config);
    }
    run_sized::<150, O>(spec, obs)
}

/// Runs one experiment, unobserved, on the network of the size its setup asks for: one of
/// the sizes compiled in (`setup::SIZES`), else `Error::Config`.
pub fn run_any(spec: &RunSpec) -> Result<RunResult, alsm::Error> {
    match spec.setup.network.neurons {
        50 => run_sized::<50, _>(spec, &mut NoObserver),
        150 => run_sized::<150, _>(spec, &mut NoObserver),
        300 => run_sized::<300, _>(spec, &mut NoObserver),
        1000 => run_sized::<1000, _>(spec, &mut NoObserver),
        _ => Err(alsm::Error::Config),
    }
}

/// Runs one experiment on a network of `N` neurons.
fn run_sized<const N: usize, O: Observer<SimNetwork<N>>>(
    spec: &RunSpec,
    obs: &mut O,
) -> Result<RunResult, alsm::Error> {
    let n = spec.setting.n_objects();
    let world = &spec.setup.world;
    let choices = spec.choices;
    let (mut rng, mut learn_objs, mut test_objs) = scenes(spec);
    // Placing anew before every reach but the first of each phase (whose scene is the one
    // `scenes` placed, so that a picture of the run shows it).
    let replace = choices.place_every_reach && spec.setting.random();
    let mut sim = Sim {
        net: SimNetwork::<N>::new(&spec.config())?,
        motion: world.motion,
        jump_home: choices.jump_home,
        sto: Sto::new(),
        buf: [0.0; MAX_OBJECTS],
        visible: [None; MAX_OBJECTS],
        n,
        obs,
        rest_steps: 0,
        rest_spikes: 0,
        reach_steps: 0,
        reach_spikes: 0,
    };

    // ---- Learning, with the robot's hand.
    let robot = world.robot;
    let all =
        |objs: &[Object]| -> Vec<Option<Point>> { objs.iter().map(|o| Some(o.pos)).collect() };
    sim.set_scene(Phase::Learn, &all(&learn_objs));
    let mut q = noisy_rest(&robot, &mut rng, world.motion.rest_noise_px);
    let mut elapsed: u32 = 0;
    let mut all_neg_initial = 0;
    let initial = INITIAL_REST_MS.min(spec.learn_steps);
    for _ in 0..initial {
        sim.advance(&robot, q, Phase::Learn, Stage::Rest)?;
        if sim.net.outputs().iter().all(|&o| o < 0.0) {
            sim.obs.reward(Reward::AllNeg, None, false, &sim.net);
            sim.net.reward(Reward::AllNeg, None)?;
            all_neg_initial += 1;
        }
    }
    elapsed += initial;
    let mut picker = Picker::new(n);
    let mut learn_reaches = 0;
    let mut first = true;
    loop {
        let obj = picker.pick(&mut rng);
        if replace && !first {
            learn_objs = world.place_random(&mut rng, n, None);
            sim.set_scene(Phase::Learn, &all(&learn_objs));
        }
        let pause = if first { 0 } else { PAUSE_MS };
        first = false;
        let goal = learn_objs[obj].pos;
        let phase = (Phase::Learn, elapsed, spec.learn_steps);
        let Some(reach) = sim.pause_then_reach(&robot, &mut rng, q, goal, pause, phase)? else {
            // No reach fits: the phase has ended at rest.
            break;
        };
        elapsed += pause;
        if CLEAR_OUT_AT_LEARNING_REACH && !choices.clear_only_at_reward {
            sim.clear();
        }
        sim.set_target(Some(obj))?;
        for k in 1..=reach.steps {
            sim.advance(&robot, reach.at(k), Phase::Learn, Stage::Reach)?;
        }
        elapsed += reach.steps;
        let kind = sim.net.auto_reward(obj);
        if choices.all_neg_only_at_init && kind == Reward::AllNeg {
            // The reached object is known, so the reach is judged by argmax like any other.
            let right = sim.net.predict().object == obj;
            let kind = if right {
                Reward::PosKnown
            } else {
                Reward::NegKnown
            };
            sim.obs.reward(kind, Some(obj), true, &sim.net);
            sim.net.reward(kind, Some(obj))?;
        } else {
            sim.obs.reward(kind, Some(obj), true, &sim.net);
            sim.net.reward_auto(obj)?;
        }
        learn_reaches += 1;
        let budget = spec.learn_steps - elapsed;
        let (rest, steps) = sim.return_to_rest(&robot, &mut rng, &reach, Phase::Learn, budget)?;
        elapsed += steps;
        q = rest;
    }
    let final_lr = sim.net.learning_rate();
    let final_cl = sim.net.leak();

    // ---- Testing, with the experimenter's hand; the target is unknown.
    sim.set_target(None)?;
    let exp = world.experimenter;
    let mut q = noisy_rest(&exp, &mut rng, world.motion.rest_noise_px);
    let mut elapsed: u32 = 0;
    let mut picker = Picker::new(n);
    let mut reaches: Vec<TestReach> = Vec::new();
    let mut shown: Option<Vec<Option<Point>>> = None;
    loop {
        let obj = picker.pick(&mut rng);
        if replace && !reaches.is_empty() {
            // Anew for every test reach: the learning spots are everywhere by now, so no
            // object is kept away from one of them.
            test_objs = world.place_random(&mut rng, n, None);
        }
        let visible = spec.setting.test_visible(&test_objs, obj);
        if shown.as_ref() != Some(&visible) {
            sim.set_scene(Phase::Test, &visible);
            shown = Some(visible);
        }
        let goal = test_objs[obj].pos;
        let phase = (Phase::Test, elapsed, spec.test_steps);
        let Some(reach) = sim.pause_then_reach(&exp, &mut rng, q, goal, PAUSE_MS, phase)? else {
            // No reach fits: the phase has ended at rest.
            break;
        };
        elapsed += PAUSE_MS;
        sim.clear();
        let half = reach.steps / 2;
        let mut last_wrong = 0;
        let mut at_half = false;
        for k in 1..=reach.steps {
            sim.advance(&exp, reach.at(k), Phase::Test, Stage::Reach)?;
            let right = strictly_predicts(sim.net.outputs(), obj);
            if !right {
                last_wrong = k;
            }
            if k == half {
                at_half = right;
            }
        }
        elapsed += reach.steps;
        let p = sim.net.predict();
        let success = strictly_predicts(sim.net.outputs(), obj);
        let r = TestReach {
            object: obj,
            predicted: p.object,
            success,
            success_at_half: at_half,
            early_fraction: success.then(|| last_wrong as f64 / reach.steps as f64),
            ambiguity: p.ambiguity,
            steps: reach.steps,
        };
        sim.obs.test_reach(&r, &sim.net);
        reaches.push(r);
        let budget = spec.test_steps - elapsed;
        let (rest, steps) = sim.return_to_rest(&exp, &mut rng, &reach, Phase::Test, budget)?;
        elapsed += steps;
        q = rest;
    }

    // ---- Metrics.
    let stats = *sim.net.stats();
    let right = reaches.iter().filter(|r| r.success).count() as u64;
    let (wilson_lo, wilson_hi) = crate::metrics::wilson(right, reaches.len() as u64);
    let tests = reaches.len().max(1) as f64;
    let share =
        |f: &dyn Fn(&TestReach) -> bool| reaches.iter().filter(|r| f(r)).count() as f64 / tests;
    let early: Vec<f64> = reaches.iter().filter_map(|r| r.early_fraction).collect();
    let w = sim.net.readout_weights();
    let mut wo_sum = 0.0f64;
    let mut wo_min = f32::INFINITY;
    let mut wo_max = f32::NEG_INFINITY;
    for row in 0..n {
        for &x in w.row(row).iter() {
            wo_sum += x as f64;
            wo_min = wo_min.min(x);
            wo_max = wo_max.max(x);
        }
    }
    let rate = |spikes: u64, steps: u64| {
        if steps == 0 {
            0.0
        } else {
            spikes as f64 / (N as f64 * steps as f64 * DT)
        }
    };
    Ok(RunResult {
        setting: spec.setting,
        lr: spec.lr,
        cl: spec.cl,
        rep: spec.rep,
        seed: spec.seed,
        success: share(&|r| r.success),
        success_at_half: share(&|r| r.success_at_half),
        early_fraction: (!early.is_empty()).then(|| early.iter().sum::<f64>() / early.len() as f64),
        // An empty sum of floats is -0.0; a run without test reaches has ambiguity 0.
        mean_ambiguity: reaches.iter().map(|r| r.ambiguity as f64).sum::<f64>() / tests + 0.0,
        learn_reaches,
        test_reaches: reaches.len() as u32,
        pos_known: stats.rewards[0],
        neg_known: stats.rewards[1],
        all_neg: stats.rewards[2],
        all_neg_initial,
        peak_charge: stats.peak_charge,
        constant_answer: reaches.len() > 1
            && reaches.iter().all(|r| r.predicted == reaches[0].predicted),
        wo_mean: wo_sum / (n as f64 * N as f64),
        wo_min,
        wo_max,
        rate_rest_hz: rate(sim.rest_spikes, sim.rest_steps),
        rate_reach_hz: rate(sim.reach_spikes, sim.reach_steps),
        final_lr,
        final_cl,
        success_low: wilson_lo,
        success_high: wilson_hi,
        profile: crate::spec::profile_name(spec.rule).to_string(),
        rule: spec.rule.0,
        learn_steps: spec.learn_steps,
        test_steps: spec.test_steps,
        neurons: spec.setup.network.neurons,
        network_seed: spec.config().seed,
        version: crate::spec::VERSION.to_string(),
        commit: crate::spec::COMMIT.to_string(),
        reaches,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{MIN_MOVE, MIN_SPACING};

    #[test]
    fn settings_match_the_paper() {
        let mut rng = SimRng::new(1);
        for s in Setting::ALL {
            let w = &World::DEFAULT;
            let learn = s.learning_scene(w, &mut rng);
            let test = s.test_scene(w, &mut rng, &learn);
            assert_eq!(learn.len(), s.n_objects());
            assert_eq!(test.len(), s.n_objects());
            for (i, a) in learn.iter().enumerate() {
                for b in &learn[i + 1..] {
                    assert!(a.pos.dist(b.pos) >= MIN_SPACING);
                }
            }
            match s {
                Setting::A | Setting::C => {
                    // Fixed positions, unchanged in testing; only the reached object remains.
                    assert_eq!(learn, test);
                    assert_eq!(learn, s.learning_scene(w, &mut rng), "fixed across runs");
                    for reached in 0..s.n_objects() {
                        let v = s.test_visible(&test, reached);
                        for (i, o) in v.iter().enumerate() {
                            assert_eq!(o.is_some(), i == reached);
                        }
                    }
                    if s == Setting::A {
                        assert!((learn[0].pos.dist(learn[1].pos) - 100.0).abs() < 1e-9);
                    }
                }
                Setting::B | Setting::D => {
                    // Random; in testing all remain, each at another position.
                    for reached in 0..s.n_objects() {
                        assert!(s.test_visible(&test, reached).iter().all(|o| o.is_some()));
                    }
                    for (a, b) in learn.iter().zip(&test) {
                        assert!(a.pos.dist(b.pos) >= MIN_MOVE);
                    }
                    for (i, a) in test.iter().enumerate() {
                        for b in &test[i + 1..] {
                            assert!(a.pos.dist(b.pos) >= MIN_SPACING);
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn strict_prediction() {
        assert!(strictly_predicts(&[1.0, 0.5], 0));
        assert!(!strictly_predicts(&[0.0, 0.0], 0), "a tie is no prediction");
        assert!(!strictly_predicts(&[1.0, 2.0], 0));
        assert!(!strictly_predicts(&[1.0], 3));
    }

    #[test]
    fn picker_blocks_cover_every_object() {
        let mut rng = SimRng::new(2);
        let mut p = Picker::new(4);
        for _ in 0..10 {
            let mut seen = [false; 4];
            for _ in 0..4 {
                seen[p.pick(&mut rng)] = true;
            }
            assert!(seen.iter().all(|&s| s));
        }
    }

    /// A short run of setting `s` with the choices `levels` (see `crate::choices`).
    fn short_with(s: Setting, levels: &str) -> RunResult {
        let mut spec = RunSpec::short(s, 5, 12_000, 6_000);
        crate::choices::Levels::parse(levels)
            .unwrap()
            .apply(&mut spec);
        run(&spec, &mut NoObserver).unwrap()
    }

    #[test]
    fn every_choice_changes_the_run_where_it_applies() {
        let b = short_with(Setting::B, "default");
        assert!(
            b.all_neg > b.all_neg_initial,
            "some reach ends in AllNeg: {b:?}"
        );
        for levels in [
            "placement=per-reach",
            "out_reset=reward",
            "return=jump",
            "all_neg=init-only",
        ] {
            assert_ne!(short_with(Setting::B, levels), b, "{levels}");
        }
        let only_init = short_with(Setting::B, "all_neg=init-only");
        assert_eq!(only_init.all_neg, only_init.all_neg_initial);
        // Setting A's layout only in A, and placement only in B and D.
        let a = short_with(Setting::A, "default");
        assert_ne!(short_with(Setting::A, "layout_a=flanking"), a);
        assert_eq!(short_with(Setting::A, "placement=per-reach"), a);
        assert_eq!(short_with(Setting::B, "layout_a=flanking"), b);
    }

    #[test]
    fn a_short_run_is_deterministic() {
        let spec = RunSpec::short(Setting::B, 42, 8_000, 5_000);
        let a = run(&spec, &mut NoObserver).unwrap();
        let b = run(&spec, &mut NoObserver).unwrap();
        assert_eq!(a, b);
        assert!(a.learn_reaches >= 3, "{a:?}");
        assert!(a.test_reaches >= 2, "{a:?}");
        assert_eq!(
            a.pos_known + a.neg_known + a.all_neg - a.all_neg_initial,
            a.learn_reaches
        );
    }
}
