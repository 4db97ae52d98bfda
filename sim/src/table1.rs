//! The LR and CL settings of Table I by name: `R0`..`R6` and `L0`..`L6`, as runs.csv and
//! the JSON of `alsm-sim run` write them and as `--lr` / `--cl` accept them.
//!
//! The settings stay the core's types (`alsm::LrSetting`, `alsm::ClSetting`) everywhere in
//! the simulator; text is made only when a file is written and read only from the command
//! line. The core has no `Display` or `FromStr` for them, and the simulator may not add
//! those foreign traits to foreign types, so the names are made and read here, by one
//! generic pair of functions for both tables. An unknown name is an error, never a
//! default setting.

use alsm::{ClSetting, LrSetting};
use serde::{Deserialize, Deserializer, Serializer};

/// A column of Table I: seven settings, named by a letter and their index.
pub trait Table1: Copy + PartialEq + 'static {
    /// What the column is called in error messages.
    const WHAT: &'static str;
    /// The names, in Table I order.
    const NAMES: [&'static str; 7];
    /// The settings, in Table I order.
    fn all() -> [Self; 7];
    fn index(self) -> u32;
}

/// Both columns forward to the core's own `all` and `index`.
macro_rules! column {
    ($t:ty, $what:literal, $names:expr) => {
        impl Table1 for $t {
            const WHAT: &'static str = $what;
            const NAMES: [&'static str; 7] = $names;
            fn all() -> [Self; 7] {
                <$t>::all()
            }
            fn index(self) -> u32 {
                <$t>::index(self)
            }
        }
    };
}

column!(
    LrSetting,
    "LR setting",
    ["R0", "R1", "R2", "R3", "R4", "R5", "R6"]
);
column!(
    ClSetting,
    "CL setting",
    ["L0", "L1", "L2", "L3", "L4", "L5", "L6"]
);

/// "R3", "L6", ...
pub fn name<T: Table1>(x: T) -> &'static str {
    T::NAMES[x.index() as usize]
}

/// Reads a setting from its name ("R3", case-insensitive) or from its index alone ("3"),
/// the form `--lr` and `--cl` have always taken.
pub fn parse<T: Table1>(s: &str) -> Result<T, String> {
    let t = s.trim();
    let by_name = T::NAMES.iter().position(|n| n.eq_ignore_ascii_case(t));
    let by_index = t.parse::<usize>().ok().filter(|&i| i < T::NAMES.len());
    by_name.or(by_index).map(|i| T::all()[i]).ok_or_else(|| {
        format!(
            "unknown {} '{s}' (expected 0..6 or {}..{})",
            T::WHAT,
            T::NAMES[0],
            T::NAMES[6]
        )
    })
}

/// Writes a setting as its name (`#[serde(serialize_with = "...")]`).
pub fn serialize<T: Table1, S: Serializer>(x: &T, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(name(*x))
}

/// Reads a setting from its name (`#[serde(deserialize_with = "...")]`).
pub fn deserialize<'de, T: Table1, D: Deserializer<'de>>(d: D) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    parse(&s).map_err(serde::de::Error::custom)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_read_back_and_match_the_index() {
        for lr in LrSetting::all() {
            assert_eq!(name(lr), format!("R{}", lr.index()));
            assert_eq!(parse::<LrSetting>(name(lr)), Ok(lr));
            assert_eq!(parse::<LrSetting>(&lr.index().to_string()), Ok(lr));
        }
        for cl in ClSetting::all() {
            assert_eq!(name(cl), format!("L{}", cl.index()));
            assert_eq!(parse::<ClSetting>(name(cl)), Ok(cl));
            assert_eq!(parse::<ClSetting>(&name(cl).to_lowercase()), Ok(cl));
        }
    }

    #[test]
    fn an_unknown_name_is_an_error() {
        for bad in ["R7", "7", "-1", "L3", "", "R", "R06x"] {
            let e = parse::<LrSetting>(bad).unwrap_err();
            assert!(e.contains("unknown LR setting"), "{bad}: {e}");
        }
        assert!(
            parse::<ClSetting>("R3").is_err(),
            "an LR name is no CL setting"
        );
    }
}
