//! The learning-rate (LR) and charge-leak (CL) settings of Table I.
//!
//! `t` is the number of learning steps taken so far and `tf` the final learning step, both
//! counted in simulation steps. Table I is implemented as printed:
//! R3/L3 = exp(-0.0001 (tf - t)) rises to 1 at t = tf, and R4/L4 = 1 - exp(-0.0001 (tf - t))
//! falls to 0 (Sec. IV.C's prose says R3 "started high"; PAPER-NOTES takes the table).
//! Past tf, `tf - t` is held at 0 so that LR stays in [0, 1] as Sec. III.C requires.
//!
//! The ambiguity-driven settings follow PAPER-NOTES' reading of Sec. III.C (the prose, not
//! the swapped printed labels):
//! R5: LR = 1 - 0.01 Omega(IN), R6: LR = 0.01 Omega(OUT),
//! L5: CL = 0.03 Omega(IN),     L6: CL = 3 - 0.03 Omega(OUT).

/// Rate of the exponential schedules of R3, R4, L3 and L4 (Table I).
const SCHEDULE_RATE: f32 = 0.0001;

/// LR settings R0-R6 of Table I.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LrSetting {
    R0,
    R1,
    R2,
    R3,
    R4,
    R5,
    R6,
}

/// CL settings L0-L6 of Table I.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClSetting {
    L0,
    L1,
    L2,
    L3,
    L4,
    L5,
    L6,
}

const LR_ALL: [LrSetting; 7] = [
    LrSetting::R0,
    LrSetting::R1,
    LrSetting::R2,
    LrSetting::R3,
    LrSetting::R4,
    LrSetting::R5,
    LrSetting::R6,
];
const CL_ALL: [ClSetting; 7] = [
    ClSetting::L0,
    ClSetting::L1,
    ClSetting::L2,
    ClSetting::L3,
    ClSetting::L4,
    ClSetting::L5,
    ClSetting::L6,
];

impl LrSetting {
    /// All seven, in Table I order.
    pub fn all() -> [LrSetting; 7] {
        LR_ALL
    }

    /// R0..R6 from its index 0..6.
    pub fn from_index(i: u32) -> Option<Self> {
        LR_ALL.get(i as usize).copied()
    }

    pub fn index(self) -> u32 {
        self as u32
    }

    /// True for the settings that read the ambiguity (R5, R6).
    pub fn is_adaptive(self) -> bool {
        matches!(self, LrSetting::R5 | LrSetting::R6)
    }

    /// The variable learning rate LR at learning step `t`.
    pub fn value(self, t: u32, tf: u32, omega_in: f32, omega_out: f32) -> f32 {
        match self {
            LrSetting::R0 => 1.0,
            LrSetting::R1 => 0.02,
            LrSetting::R2 => 0.001,
            LrSetting::R3 => rising(t, tf),
            LrSetting::R4 => 1.0 - rising(t, tf),
            LrSetting::R5 => 1.0 - 0.01 * omega_in,
            LrSetting::R6 => 0.01 * omega_out,
        }
    }
}

impl ClSetting {
    /// All seven, in Table I order.
    pub fn all() -> [ClSetting; 7] {
        CL_ALL
    }

    /// L0..L6 from its index 0..6.
    pub fn from_index(i: u32) -> Option<Self> {
        CL_ALL.get(i as usize).copied()
    }

    pub fn index(self) -> u32 {
        self as u32
    }

    /// True for the settings that read the ambiguity (L5, L6).
    pub fn is_adaptive(self) -> bool {
        matches!(self, ClSetting::L5 | ClSetting::L6)
    }

    /// The charge leak CL at learning step `t`.
    pub fn value(self, t: u32, tf: u32, omega_in: f32, omega_out: f32) -> f32 {
        match self {
            ClSetting::L0 => 0.0,
            ClSetting::L1 => 1.0,
            ClSetting::L2 => 3.0,
            ClSetting::L3 => rising(t, tf),
            ClSetting::L4 => 1.0 - rising(t, tf),
            ClSetting::L5 => 0.03 * omega_in,
            ClSetting::L6 => 3.0 - 0.03 * omega_out,
        }
    }
}

/// exp(-0.0001 (tf - t)), with tf - t held at 0 past the final step.
fn rising(t: u32, tf: u32) -> f32 {
    let remaining = tf.saturating_sub(t) as f32;
    libm::expf(-SCHEDULE_RATE * remaining)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() <= 1e-6 * b.abs().max(1.0)
    }

    #[test]
    fn constant_settings_match_table_one() {
        for (t, oi, oo) in [(0, 0.0, 0.0), (5000, 40.0, 70.0)] {
            assert_eq!(LrSetting::R0.value(t, 100, oi, oo), 1.0);
            assert_eq!(LrSetting::R1.value(t, 100, oi, oo), 0.02);
            assert_eq!(LrSetting::R2.value(t, 100, oi, oo), 0.001);
            assert_eq!(ClSetting::L0.value(t, 100, oi, oo), 0.0);
            assert_eq!(ClSetting::L1.value(t, 100, oi, oo), 1.0);
            assert_eq!(ClSetting::L2.value(t, 100, oi, oo), 3.0);
        }
    }

    #[test]
    fn exponential_settings_at_chosen_steps() {
        // tf - t = 10,000 steps: exp(-1) = 0.367879.
        let tf = 180_000;
        let t = 170_000;
        assert!(close(LrSetting::R3.value(t, tf, 0.0, 0.0), 0.367_879_4));
        assert!(close(LrSetting::R4.value(t, tf, 0.0, 0.0), 0.632_120_6));
        assert!(close(ClSetting::L3.value(t, tf, 0.0, 0.0), 0.367_879_4));
        assert!(close(ClSetting::L4.value(t, tf, 0.0, 0.0), 0.632_120_6));
        // At t = tf, R3 = 1 and R4 = 0; past tf they hold there.
        assert_eq!(LrSetting::R3.value(tf, tf, 0.0, 0.0), 1.0);
        assert_eq!(LrSetting::R4.value(tf + 10, tf, 0.0, 0.0), 0.0);
        // At t = 0 with tf = 180,000: exp(-18) = 1.523e-8.
        assert!(close(LrSetting::R3.value(0, tf, 0.0, 0.0), 1.522_997_9e-8));
    }

    #[test]
    fn ambiguity_settings_follow_the_prose_reading() {
        // Omega(IN) = 40, Omega(OUT) = 70.
        assert!(close(LrSetting::R5.value(0, 1, 40.0, 70.0), 0.6));
        assert!(close(LrSetting::R6.value(0, 1, 40.0, 70.0), 0.7));
        assert!(close(ClSetting::L5.value(0, 1, 40.0, 70.0), 1.2));
        assert!(close(ClSetting::L6.value(0, 1, 40.0, 70.0), 0.9));
        // The ranges of Sec. III.C hold at the ends of Omega's range [0, 100].
        assert_eq!(LrSetting::R5.value(0, 1, 100.0, 0.0), 0.0);
        assert_eq!(LrSetting::R6.value(0, 1, 0.0, 100.0), 1.0);
        assert_eq!(ClSetting::L5.value(0, 1, 100.0, 0.0), 3.0);
        assert_eq!(ClSetting::L6.value(0, 1, 0.0, 100.0), 0.0);
    }

    #[test]
    fn indices_round_trip_and_reject_out_of_range() {
        for i in 0..7 {
            assert_eq!(LrSetting::from_index(i).map(LrSetting::index), Some(i));
            assert_eq!(ClSetting::from_index(i).map(ClSetting::index), Some(i));
        }
        assert_eq!(LrSetting::from_index(7), None);
        assert_eq!(ClSetting::from_index(u32::MAX), None);
        assert!(LrSetting::R5.is_adaptive() && !LrSetting::R4.is_adaptive());
        assert!(ClSetting::L6.is_adaptive() && !ClSetting::L0.is_adaptive());
    }
}
