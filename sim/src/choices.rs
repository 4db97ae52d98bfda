//! Open choices of the protocol as named two-level factors, for `alsm-sim sensitivity` and
//! for `run` / `reproduce --choice NAME=LEVEL`.
//!
//! Each factor's first level is what the simulator does by default, so a run with every
//! factor at its first level is exactly the ordinary run (same bytes). A factor's second
//! level is applied to a run's [`RunSpec`] by its `apply` function: the protocol's switches
//! ([`Choices`]), the world (setting A's layout) or the rule bits. A new factor is one more
//! entry of [`FACTORS`].

use crate::protocol::RunSpec;
use crate::world::Point;

/// Switches of the protocol (`protocol.rs`) that the paper leaves open; all false is the
/// default protocol.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Choices {
    /// B and D: the objects are placed anew before every reach (learning and testing), not
    /// once per phase.
    pub place_every_reach: bool,
    /// OUT is cleared only by the rewards, not also at the start of every learning reach.
    pub clear_only_at_reward: bool,
    /// The hand jumps home after a reach (it waits there for the return's duration, with no
    /// STO), instead of moving back and feeding the return's negative STO.
    pub jump_home: bool,
    /// AllNeg only at the initialization (the first pause of learning): an end-of-reach
    /// reward with every output negative is PosKnown or NegKnown by argmax(OUT) instead.
    pub all_neg_only_at_init: bool,
}

/// Setting A's alternative layout: the default's two objects (about 100 px apart, the same
/// midpoint (220, 200)) turned to lie on either side of the line from the robot's resting
/// hand (140, 60) to that midpoint, so that the two reaches leave the rest in different
/// directions at equal length, instead of one object lying behind the other.
pub const FLANKING_A: [Point; 2] = [Point::new(263.0, 175.0), Point::new(177.0, 225.0)];

/// One open choice with two levels.
pub struct Factor {
    /// The factor's name, a column of the outputs and the NAME of `--choice NAME=LEVEL`.
    pub name: &'static str,
    /// The default level's name, then the alternative's.
    pub levels: [&'static str; 2],
    /// What the alternative does, for the reports.
    pub about: &'static str,
    /// Puts a run at the alternative level.
    pub apply: fn(&mut RunSpec),
}

/// Every factor, in the order of the outputs' columns.
pub const FACTORS: &[Factor] = &[
    Factor {
        name: "placement",
        levels: ["per-run", "per-reach"],
        about: "B and D: the objects are placed anew before every reach",
        apply: |s| s.choices.place_every_reach = true,
    },
    Factor {
        name: "out_reset",
        levels: ["reach", "reward"],
        about: "OUT is cleared only by a reward, not at the start of every learning reach",
        apply: |s| s.choices.clear_only_at_reward = true,
    },
    Factor {
        name: "return",
        levels: ["move", "jump"],
        about: "the hand jumps home after a reach (no return STO)",
        apply: |s| s.choices.jump_home = true,
    },
    Factor {
        name: "all_neg",
        levels: ["reach-end", "init-only"],
        about: "AllNeg only at the initialization (the first pause); a reach that ends with every output negative gets PosKnown or NegKnown",
        apply: |s| s.choices.all_neg_only_at_init = true,
    },
    Factor {
        name: "layout_a",
        levels: ["in-line", "flanking"],
        about: "setting A's objects on either side of the line from the resting hand",
        apply: |s| s.setup.world.layout_a = FLANKING_A,
    },
    Factor {
        name: "noise",
        levels: ["none", "thalamic"],
        about: "Izhikevich's (2003) random thalamic current into every neuron each step (rule bit BACKGROUND_CURRENT)",
        apply: |s| s.rule = alsm::Rule(s.rule.0 | alsm::rule::bits::BACKGROUND_CURRENT),
    },
];

/// Which factors are at their alternative level: bit i for `FACTORS[i]`. `Levels(0)` is
/// the default run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Levels(pub u32);

impl Levels {
    /// Whether factor `i` is at its alternative level.
    pub fn alternative(self, i: usize) -> bool {
        self.0 >> i & 1 == 1
    }

    /// The level (0 or 1) of factor `i`.
    pub fn level(self, i: usize) -> usize {
        usize::from(self.alternative(i))
    }

    /// The level names of every factor, in [`FACTORS`] order.
    pub fn names(self) -> Vec<&'static str> {
        FACTORS
            .iter()
            .enumerate()
            .map(|(i, f)| f.levels[self.level(i)])
            .collect()
    }

    /// `run` at these levels.
    pub fn apply(self, run: &mut RunSpec) {
        for (i, f) in FACTORS.iter().enumerate() {
            if self.alternative(i) {
                (f.apply)(run);
            }
        }
    }

    /// "name=level" for each factor at its alternative, comma-separated; "default" if none.
    pub fn label(self) -> String {
        let alt: Vec<String> = FACTORS
            .iter()
            .enumerate()
            .filter(|&(i, _)| self.alternative(i))
            .map(|(i, f)| format!("{}={}", f.name, f.levels[self.level(i)]))
            .collect();
        if alt.is_empty() {
            "default".to_string()
        } else {
            alt.join(",")
        }
    }

    /// Reads `label`'s form ("default" or "name=level,..."; a factor may be named at its
    /// default level too).
    pub fn parse(s: &str) -> Result<Levels, String> {
        let mut levels = Levels(0);
        for part in s.split(',').map(str::trim) {
            if part.is_empty() || part == "default" {
                continue;
            }
            let (name, level) = part
                .split_once('=')
                .ok_or_else(|| format!("'{part}': expected NAME=LEVEL ({})", known()))?;
            let (i, f) = factor(name)?;
            match f.levels.iter().position(|&l| l == level) {
                Some(0) => levels.0 &= !(1 << i),
                Some(_) => levels.0 |= 1 << i,
                None => {
                    return Err(format!(
                        "factor {name} has levels {} and {}, not '{level}'",
                        f.levels[0], f.levels[1]
                    ))
                }
            }
        }
        Ok(levels)
    }
}

/// The factor called `name`, with its index.
pub fn factor(name: &str) -> Result<(usize, &'static Factor), String> {
    FACTORS
        .iter()
        .enumerate()
        .find(|(_, f)| f.name == name)
        .ok_or_else(|| format!("unknown factor '{name}' ({})", known()))
}

/// The factors and their levels, for messages.
fn known() -> String {
    let all: Vec<String> = FACTORS
        .iter()
        .map(|f| format!("{}={}|{}", f.name, f.levels[0], f.levels[1]))
        .collect();
    all.join(", ")
}

/// A list of factor names (`--factors a,b`): their indices in table order, each once;
/// "none" for no factor (the default run alone).
pub fn parse_factors(s: &str) -> Result<Vec<usize>, String> {
    let mut v = Vec::new();
    if s.trim() == "none" {
        return Ok(v);
    }
    for name in s.split(',').map(str::trim) {
        let (i, _) = factor(name)?;
        if !v.contains(&i) {
            v.push(i);
        }
    }
    v.sort_unstable();
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    #[test]
    fn levels_read_back_and_default_is_nothing() {
        assert_eq!(Levels(0).label(), "default");
        for bits in 0..1u32 << FACTORS.len() {
            assert_eq!(Levels::parse(&Levels(bits).label()), Ok(Levels(bits)));
        }
        assert_eq!(Levels::parse("return=jump,return=move"), Ok(Levels(0)));
        assert!(Levels::parse("return=fly").is_err());
        assert!(Levels::parse("colour=red").is_err());
        assert!(Levels::parse("return").is_err());
        assert_eq!(parse_factors("return,placement"), Ok(vec![0, 2]));
        assert!(parse_factors("return,nope").is_err());
        assert_eq!(parse_factors("none"), Ok(vec![]));
    }

    #[test]
    fn the_flanking_layout_is_reachable_and_flanks_the_rest() {
        let w = World::DEFAULT;
        for p in FLANKING_A {
            assert!(w.placeable(p), "{p:?}");
        }
        let (a, b) = (FLANKING_A[0], FLANKING_A[1]);
        let rest = w.robot.rest;
        // Equal reach lengths from the rest (within 2 px), about 100 px apart.
        assert!((a.dist(rest) - b.dist(rest)).abs() < 2.0);
        assert!((a.dist(b) - 100.0).abs() < 1.0);
        // On opposite sides of the line from the rest to the midpoint.
        let mid = Point::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0);
        let side = |p: Point| (mid.x - rest.x) * (p.y - rest.y) - (mid.y - rest.y) * (p.x - rest.x);
        assert!(side(a) * side(b) < 0.0);
        // The default layout has both on one side's line: one object behind the other.
        let d = w.layout_a;
        assert!((d[0].dist(rest) - d[1].dist(rest)).abs() > 50.0);
    }
}
