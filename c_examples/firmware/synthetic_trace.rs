//! A seeded synthetic reaching trace, until `alsm-sim trace` exports the arm-world's.
//!
//! Objects lie at random points at least 70 px apart (Sec. IV's rule for random settings);
//! each reach moves the hand from a fixed start to one object along a minimum-jerk path, and
//! the STO of each object is the hand's closing speed toward it (minus the derivative of
//! the distance, eq. 7, in px/s at 1 ms steps). The C header it writes is the firmware's
//! trace format (see README.md beside this file).

use std::fmt::Write as _;

pub struct Reach {
    pub target: usize,
    pub learning: bool,
    pub sto: Vec<Vec<f32>>,
}

pub struct Trace {
    pub objects: usize,
    pub lr_setting: u32,
    pub cl_setting: u32,
    pub reaches: Vec<Reach>,
}

struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `learn` learning reaches then `test` test reaches of `steps` 1 ms steps each.
pub fn generate(seed: u64, objects: usize, learn: usize, test: usize, steps: usize) -> Trace {
    let mut rng = XorShift(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let start = (0.0f64, 0.0f64);
    let mut pos: Vec<(f64, f64)> = Vec::new();
    let mut tries = 0;
    while pos.len() < objects {
        tries += 1;
        if tries % 1000 == 0 {
            pos.clear(); // a dead end: start the layout again
        }
        let angle = -1.2 + 2.4 * rng.unit();
        let dist = 90.0 + 80.0 * rng.unit();
        let p = (dist * angle.cos(), dist * angle.sin());
        if pos
            .iter()
            .all(|q| ((p.0 - q.0).powi(2) + (p.1 - q.1).powi(2)).sqrt() >= 70.0)
        {
            pos.push(p);
        }
    }
    let mut reaches = Vec::new();
    for r in 0..learn + test {
        let target = (rng.next() % objects as u64) as usize;
        let goal = pos[target];
        let hand = |k: usize| {
            let tau = k as f64 / steps as f64;
            let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
            (
                start.0 + s * (goal.0 - start.0),
                start.1 + s * (goal.1 - start.1),
            )
        };
        let dist =
            |h: (f64, f64), o: (f64, f64)| ((h.0 - o.0).powi(2) + (h.1 - o.1).powi(2)).sqrt();
        let sto = (1..=steps)
            .map(|k| {
                pos.iter()
                    .map(|&o| ((dist(hand(k - 1), o) - dist(hand(k), o)) * 1000.0) as f32)
                    .collect()
            })
            .collect();
        reaches.push(Reach {
            target,
            learning: r < learn,
            sto,
        });
    }
    Trace {
        objects,
        lr_setting: 6,
        cl_setting: 6,
        reaches,
    }
}

/// The trace as the firmware's C header.
pub fn to_c_header(t: &Trace) -> String {
    let total: usize = t.reaches.iter().map(|r| r.sto.len()).sum();
    let mut s = String::new();
    s.push_str("/* An STO trace for the alsm firmware examples. Generated; do not edit. */\n");
    s.push_str("#ifndef TRACE_H\n#define TRACE_H\n#include <stdint.h>\n\n");
    writeln!(s, "#define TRACE_OBJECTS {}", t.objects).unwrap();
    writeln!(s, "#define TRACE_LR_SETTING {}", t.lr_setting).unwrap();
    writeln!(s, "#define TRACE_CL_SETTING {}", t.cl_setting).unwrap();
    writeln!(s, "#define TRACE_REACHES {}", t.reaches.len()).unwrap();
    writeln!(s, "#define TRACE_TOTAL_STEPS {total}\n").unwrap();
    s.push_str("typedef struct {\n  uint32_t first_step; /* row of trace_sto */\n  uint32_t steps;\n  int32_t target;      /* the reached object */\n  uint32_t learning;   /* 1: learning (target known, reward at the end); 0: testing */\n} trace_reach_t;\n\n");
    s.push_str("static const trace_reach_t trace_reaches[TRACE_REACHES] = {\n");
    let mut first = 0;
    for r in &t.reaches {
        writeln!(
            s,
            "  {{{first}u, {}u, {}, {}u}},",
            r.sto.len(),
            r.target,
            r.learning as u32
        )
        .unwrap();
        first += r.sto.len();
    }
    s.push_str(
        "};\n\n/* Closing speed of the hand toward each object, px/s, one row per 1 ms step. */\n",
    );
    s.push_str("static const float trace_sto[TRACE_TOTAL_STEPS][TRACE_OBJECTS] = {\n");
    for r in &t.reaches {
        for row in &r.sto {
            s.push_str("  {");
            for (i, x) in row.iter().enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                // Debug prints the shortest text that reads back as the same f32.
                let mut v = format!("{x:?}");
                if !v.contains('.') && !v.contains('e') {
                    v.push_str(".0");
                }
                write!(s, "{v}f").unwrap();
            }
            s.push_str("},\n");
        }
    }
    s.push_str("};\n\n#endif\n");
    s
}
