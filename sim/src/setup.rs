//! A run's network and world beyond what the command line sets: the defaults, or an
//! experiment file (TOML) that changes any of them.
//!
//! The command line chooses the setting, LR, CL, the rule options, the seeds and the
//! durations. Everything else a run depends on is here: the reservoir size and the core's
//! other [`Config`] values ([`NetParams`]), and the arms, the table, the placement rules, the
//! layouts of settings A and C and the motion ([`World`]). [`Setup::DEFAULT`] is the crate's
//! constants, so a run without a file is the run it always was.
//!
//! A file has up to three tables, `[network]`, `[world]` (with `[world.robot]` and
//! `[world.experimenter]`) and `[motion]`; every key is optional and an absent one keeps its
//! default. `examples/experiment.toml` lists them all. A key the file format does not know is
//! refused by name, and so is a value out of range: the network's by the core's own
//! [`Config::validate`], the world's by the checks of [`check_world`].

use crate::vision::MAX_OBJECTS;
use crate::world::{Arm, Motion, Point, World};
use alsm::config::PARAMETERS;
use alsm::Config;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

/// The reservoir sizes the simulator is built with (the core's networks are generic over the
/// size, and each size is compiled in); `[network] neurons` picks one.
pub const SIZES: [usize; 4] = [50, 150, 300, 1000];

/// The network's values that the command line does not set; the `[network]` table of an
/// experiment file. Absent keys keep [`NetParams::DEFAULT`]: 150 neurons and the core's own
/// values, which the provenance shows in force.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(try_from = "BTreeMap<String, f64>")]
pub struct NetParams {
    /// Reservoir neurons, one of [`SIZES`].
    pub neurons: usize,
    /// The values given for the core's real-valued parameters, in the order of their names in
    /// [`PARAMETERS`]; None keeps the core's.
    pub values: [Option<f32>; PARAMETERS.len()],
}

impl NetParams {
    /// The paper's 150 neurons and the core's defaults (`alsm::config`).
    pub const DEFAULT: NetParams = NetParams {
        neurons: 150,
        values: [None; PARAMETERS.len()],
    };

    /// `base` with the values given in place of its own.
    pub fn apply(&self, mut base: Config) -> Config {
        for (name, value) in PARAMETERS.iter().zip(self.values) {
            if let (Some(slot), Some(v)) = (base.parameter_mut(name), value) {
                *slot = v;
            }
        }
        base
    }
}

impl Default for NetParams {
    fn default() -> Self {
        NetParams::DEFAULT
    }
}

/// A `[network]` table: `neurons` and any of [`PARAMETERS`], nothing else.
impl TryFrom<BTreeMap<String, f64>> for NetParams {
    type Error = String;

    fn try_from(table: BTreeMap<String, f64>) -> Result<Self, String> {
        let mut p = NetParams::DEFAULT;
        for (key, v) in table {
            if key == "neurons" {
                let whole = v.fract() == 0.0 && (0.0..=usize::MAX as f64).contains(&v);
                need(whole, &format!("network.neurons = {v}"), "a whole number")?;
                p.neurons = v as usize;
            } else if let Some(i) = PARAMETERS.iter().position(|n| *n == key) {
                p.values[i] = Some(v as f32);
            } else {
                return Err(format!(
                    "unknown field `{key}`, expected `neurons` or one of {}",
                    PARAMETERS.map(|n| format!("`{n}`")).join(", ")
                ));
            }
        }
        Ok(p)
    }
}

/// Written with every value in force: the ones given and the core's for the rest.
impl Serialize for NetParams {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let in_force = self.apply(Config::default());
        let mut map = s.serialize_map(Some(1 + PARAMETERS.len()))?;
        map.serialize_entry("neurons", &self.neurons)?;
        for name in PARAMETERS {
            map.serialize_entry(name, &in_force.parameter(name))?;
        }
        map.end()
    }
}

/// The network and the world of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Setup {
    pub network: NetParams,
    pub world: World,
}

impl Setup {
    /// The crate's constants: the run every command made before experiment files existed.
    pub const DEFAULT: Setup = Setup {
        network: NetParams::DEFAULT,
        world: World::DEFAULT,
    };
}

/// FNV-1a (64-bit) of `bytes`, in hex: a short name for exact contents.
pub fn fnv1a64(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    format!("{h:016x}")
}

/// An experiment file as read: its name, its text (for the outputs' provenance) and the
/// setup it gives.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentFile {
    pub path: String,
    pub text: String,
    pub setup: Setup,
}

impl ExperimentFile {
    /// Reads and checks the file at `path`.
    pub fn read(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        Self::parse(&path.display().to_string(), &text)
    }

    /// Checks `text` (named `path` in the outputs).
    pub fn parse(path: &str, text: &str) -> Result<Self, String> {
        let file: File = toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        let setup = file.setup()?;
        Ok(ExperimentFile {
            path: path.to_string(),
            text: text.to_string(),
            setup,
        })
    }

    /// FNV-1a (64-bit) of the file's bytes, in hex: a short name for its exact contents.
    pub fn hash(&self) -> String {
        fnv1a64(self.text.as_bytes())
    }

    /// What the outputs record of the file: its name, hash and text, and the values in force.
    pub fn provenance(&self) -> serde_json::Value {
        serde_json::json!({
            "path": &self.path,
            "fnv1a64": self.hash(),
            "text": &self.text,
            "setup": &self.setup,
        })
    }
}

// ---- The file's format: every key optional, none unknown.

type Pair = [f64; 2];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    #[serde(default)]
    network: NetParams,
    world: Option<WorldFile>,
    #[serde(default)]
    motion: Motion,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorldFile {
    table_x: Option<Pair>,
    table_y: Option<Pair>,
    reach_margin: Option<f64>,
    min_spacing: Option<f64>,
    min_reach_length: Option<f64>,
    min_move: Option<f64>,
    layout_a: Option<[Pair; 2]>,
    layout_c: Option<[Pair; 4]>,
    robot: Option<ArmFile>,
    experimenter: Option<ArmFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ArmFile {
    base: Option<Pair>,
    links: Option<Pair>,
    shoulder_deg: Option<Pair>,
    elbow_deg: Option<Pair>,
    rest: Option<Pair>,
}

/// Sets `*slot` to `value` if there is one.
fn set<T>(slot: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *slot = v;
    }
}

fn point([x, y]: Pair) -> Point {
    Point::new(x, y)
}

fn radians([lo, hi]: Pair) -> (f64, f64) {
    (lo * PI / 180.0, hi * PI / 180.0)
}

/// Refuses `name` unless `ok`, saying what it must be.
fn need(ok: bool, name: &str, must: &str) -> Result<(), String> {
    if ok {
        Ok(())
    } else {
        Err(format!("{name} is out of range: it must be {must}"))
    }
}

impl File {
    fn setup(&self) -> Result<Setup, String> {
        let mut s = Setup {
            network: self.network,
            ..Setup::DEFAULT
        };
        if let Some(w) = &self.world {
            w.apply(&mut s.world);
        }
        s.world.motion = self.motion;
        check_network(&s.network)?;
        check_world(&s.world)?;
        Ok(s)
    }
}

/// Checks `p`: a size compiled in, and each value alone within the core's own validation
/// ([`Config::validate`]), so that a refusal names its key.
pub fn check_network(p: &NetParams) -> Result<(), String> {
    need(
        SIZES.contains(&p.neurons),
        &format!("network.neurons = {}", p.neurons),
        "one of the sizes alsm-sim is built with: 50, 150, 300 or 1000",
    )?;
    for (name, v) in PARAMETERS.iter().zip(p.values) {
        let Some(v) = v else { continue };
        let mut alone = Config::default();
        if let Some(slot) = alone.parameter_mut(name) {
            *slot = v;
        }
        need(
            alone.validate(MAX_OBJECTS).is_ok(),
            &format!("network.{name} = {v}"),
            "within the range alsm::Config::validate accepts (see alsm::config)",
        )?;
    }
    Ok(())
}

impl ArmFile {
    fn apply(&self, arm: &mut Arm) {
        set(&mut arm.base, self.base.map(point));
        if let Some([l1, l2]) = self.links {
            (arm.l1, arm.l2) = (l1, l2);
        }
        set(&mut arm.shoulder, self.shoulder_deg.map(radians));
        set(&mut arm.elbow, self.elbow_deg.map(radians));
        set(&mut arm.rest, self.rest.map(point));
    }
}

impl WorldFile {
    fn apply(&self, w: &mut World) {
        set(&mut w.table_x, self.table_x.map(|[a, b]| (a, b)));
        set(&mut w.table_y, self.table_y.map(|[a, b]| (a, b)));
        set(&mut w.reach_margin, self.reach_margin);
        set(&mut w.min_spacing, self.min_spacing);
        set(&mut w.min_reach_length, self.min_reach_length);
        set(&mut w.min_move, self.min_move);
        set(&mut w.layout_a, self.layout_a.map(|l| l.map(point)));
        set(&mut w.layout_c, self.layout_c.map(|l| l.map(point)));
        if let Some(a) = &self.robot {
            a.apply(&mut w.robot);
        }
        if let Some(a) = &self.experimenter {
            a.apply(&mut w.experimenter);
        }
    }
}

/// Whether `lo < hi`, both finite.
fn ordered((lo, hi): (f64, f64)) -> bool {
    lo.is_finite() && hi.is_finite() && lo < hi
}

fn finite_at_least(x: f64, lo: f64) -> bool {
    x.is_finite() && x >= lo
}

/// An arm the world can use: positive links, ordered joint limits (at most a full turn), and
/// a rest point it reaches.
fn check_arm(name: &str, a: &Arm) -> Result<(), String> {
    let at = |key: &str| format!("world.{name}.{key}");
    need(
        a.base.x.is_finite() && a.base.y.is_finite(),
        &at("base"),
        "finite",
    )?;
    need(
        finite_at_least(a.l1, 1.0) && finite_at_least(a.l2, 1.0) && a.l1.max(a.l2) <= 1e4,
        &at("links"),
        "two lengths in [1, 10000] px",
    )?;
    for (key, limits) in [("shoulder_deg", a.shoulder), ("elbow_deg", a.elbow)] {
        need(
            ordered(limits) && limits.1 - limits.0 <= 2.0 * PI + 1e-9,
            &at(key),
            "[low, high] degrees with low < high, at most 360 apart",
        )?;
    }
    need(
        a.ik(a.rest).is_some(),
        &at("rest"),
        "a point this arm reaches within its joint limits",
    )
}

/// Checks every value of `w`, and that its placements can succeed: the fixed layouts lie
/// where objects may be placed, and random placement has room for 2 and for 4 objects (it
/// would otherwise retry for ever).
pub fn check_world(w: &World) -> Result<(), String> {
    check_arm("robot", &w.robot)?;
    check_arm("experimenter", &w.experimenter)?;
    need(
        ordered(w.table_x),
        "world.table_x",
        "[low, high] with low < high",
    )?;
    need(
        ordered(w.table_y),
        "world.table_y",
        "[low, high] with low < high",
    )?;
    let m = &w.motion;
    non_negative(&[
        ("world.reach_margin", w.reach_margin),
        ("world.min_spacing", w.min_spacing),
        ("world.min_reach_length", w.min_reach_length),
        ("world.min_move", w.min_move),
        ("motion.goal_noise_px", m.goal_noise_px),
        ("motion.rest_noise_px", m.rest_noise_px),
        ("motion.via_noise_rad", m.via_noise_rad),
    ])?;
    let layouts = [("layout_a", &w.layout_a[..]), ("layout_c", &w.layout_c[..])];
    for (key, layout) in layouts {
        for (i, p) in layout.iter().enumerate() {
            need(
                w.placeable(*p),
                &format!("world.{key}[{i}] = [{}, {}]", p.x, p.y),
                "on the table, reachable by both arms and away from their rest points",
            )?;
        }
    }
    need(
        w.room_for(2) && w.room_for(4),
        "world (table_x, table_y, min_spacing, min_move)",
        "a table with room for 4 objects min_spacing apart, reachable by both arms, and for \
         each to move min_move",
    )?;
    for (key, x) in [("reach_ms", m.reach_ms), ("return_ms", m.return_ms)] {
        need(
            finite_at_least(x, 2.0) && x <= 60_000.0,
            &format!("motion.{key}"),
            "in [2, 60000] ms",
        )?;
    }
    need(
        finite_at_least(m.duration_jitter, 0.0) && m.duration_jitter < 1.0,
        "motion.duration_jitter",
        "in [0, 1)",
    )
}

/// Refuses the first of `values` (each with its key, table and name) that is negative or not
/// finite.
fn non_negative(values: &[(&str, f64)]) -> Result<(), String> {
    for &(key, x) in values {
        need(finite_at_least(x, 0.0), key, "finite and >= 0")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Setup, String> {
        ExperimentFile::parse("t.toml", text).map(|f| f.setup)
    }

    #[test]
    fn an_empty_file_is_the_default() {
        assert_eq!(parse("").unwrap(), Setup::DEFAULT);
        assert_eq!(
            parse("[network]\n[world]\n[motion]\n").unwrap(),
            Setup::DEFAULT
        );
        check_world(&World::DEFAULT).unwrap();
    }

    #[test]
    fn values_given_replace_the_defaults_and_no_other() {
        let s = parse(
            "[network]\nneurons = 300\neta = 0.02\n[world.robot]\nshoulder_deg = [-150, 80]\n\
             [motion]\nreach_ms = 800\n",
        )
        .unwrap();
        assert_eq!(s.network.neurons, 300);
        let given = s.network.apply(Config::default());
        assert_eq!(given.eta, 0.02);
        assert_eq!(given.charge_unit, alsm::config::CHARGE_UNIT);
        assert_eq!(s.world.robot.shoulder.0, Arm::robot().shoulder.0);
        assert_eq!(s.world.robot.shoulder.1, 80.0 * PI / 180.0);
        assert_eq!(s.world.robot.elbow, Arm::robot().elbow);
        assert_eq!(s.world.motion.reach_ms, 800.0);
        assert_eq!(s.world.experimenter, Arm::experimenter());
        let c = s.network.apply(Config::default());
        assert_eq!((c.eta, c.seed), (0.02, Config::default().seed));
    }

    #[test]
    fn refusals_name_the_key() {
        for (text, named) in [
            ("[network]\netaa = 1\n", "unknown field `etaa`"),
            ("[world.robot]\nlink = [1, 2]\n", "unknown field `link`"),
            ("[network]\nneurons = 64\n", "network.neurons = 64"),
            ("[network]\neta = -1\n", "network.eta = -1"),
            ("[network]\ninput_gain = nan\n", "network.input_gain"),
            (
                "[world]\nlayout_a = [[220, 150], [900, 250]]\n",
                "world.layout_a[1]",
            ),
            (
                "[world.experimenter]\nlinks = [0, 150]\n",
                "world.experimenter.links",
            ),
            ("[world]\nmin_spacing = 400\n", "room for 4 objects"),
            (
                "[motion]\nduration_jitter = 1.5\n",
                "motion.duration_jitter",
            ),
            ("[motion]\ngoal_noise_px = -2\n", "motion.goal_noise_px"),
        ] {
            let e = parse(text).unwrap_err();
            assert!(e.contains(named), "{text:?}: {e}");
        }
    }

    #[test]
    fn the_hash_follows_the_bytes() {
        let a = ExperimentFile::parse("a", "[network]\neta = 0.02\n").unwrap();
        let b = ExperimentFile::parse("a", "[network]\neta = 0.020\n").unwrap();
        assert_eq!(a.setup, b.setup);
        assert_ne!(a.hash(), b.hash());
        assert_eq!(a.hash().len(), 16);
        // FNV-1a 64 of the empty input is its offset basis.
        let empty = ExperimentFile::parse("e", "").unwrap();
        assert_eq!(empty.hash(), "cbf29ce484222325");
    }
}
