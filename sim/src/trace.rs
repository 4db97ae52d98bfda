//! One run recorded for replay: every STO vector the network was stepped with, every target
//! change, reward and clear, in order, and checkpoints of what the Rust path produced
//! (outputs, prediction, ambiguity, spike and reward counters).
//!
//! `trace.h` holds the same as C99 const tables, for `c_examples/host/replay_trace.c`, which
//! replays it through `libalsm.a` and compares bit for bit; `trace.csv` holds it as text
//! (`report::csv::trace`).
//! The replay program interprets `trace_ops`: STEPS consumes `a` rows of `trace_sto`;
//! TARGET sets target `a` (-1 unknown); REWARD applies kind `a` (0 PosKnown, 1 NegKnown,
//! 2 AllNeg, 3 automatic) for object `b` (-1 for none); CLEAR clears OUT; CHECK compares
//! against checkpoint `a`.

use crate::protocol::{run, Observer, Phase, RunResult, RunSpec, Stage, TestReach};
use crate::world::Point;
use alsm::{Config, HostNetwork, Reward};
use std::fmt::Write as _;

/// Chosen: a checkpoint every this many steps, besides the ones before each reward and
/// clear and at the end of each test reach (a divergence persists, so this is enough to
/// locate one to within a second).
pub const CHECK_EVERY: u64 = 1000;

pub const OP_STEPS: i32 = 0;
pub const OP_TARGET: i32 = 1;
pub const OP_REWARD: i32 = 2;
pub const OP_CLEAR: i32 = 3;
pub const OP_CHECK: i32 = 4;
/// The C ABI's ALSM_REWARD_AUTO.
pub const REWARD_AUTO: i32 = 3;

/// One operation: (op, a, b).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Op {
    pub op: i32,
    pub a: i32,
    pub b: i32,
}

/// What the Rust path had at a checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Check {
    pub steps: u64,
    pub outputs: Vec<f32>,
    pub predicted: u32,
    pub ambiguity: f32,
    pub spikes: u64,
    pub rewards: [u32; 3],
}

/// A recorded run.
#[derive(Clone, Debug)]
pub struct Trace {
    pub spec: RunSpec,
    pub config: Config,
    pub n_objects: usize,
    /// Row-major, n_objects per step.
    pub sto: Vec<f32>,
    pub ops: Vec<Op>,
    pub checks: Vec<Check>,
    pub result: Option<RunResult>,
}

impl Trace {
    fn check(&mut self, net: &HostNetwork) {
        let p = net.predict();
        let s = net.stats();
        self.ops.push(Op {
            op: OP_CHECK,
            a: self.checks.len() as i32,
            b: 0,
        });
        self.checks.push(Check {
            steps: s.steps,
            outputs: net.outputs().to_vec(),
            predicted: p.object as u32,
            ambiguity: p.ambiguity,
            spikes: s.spikes,
            rewards: s.rewards,
        });
    }

    pub fn rows(&self) -> usize {
        self.sto.len() / self.n_objects.max(1)
    }
}

impl Observer for Trace {
    fn step(&mut self, _phase: Phase, _stage: Stage, _hand: Point, sto: &[f32], net: &HostNetwork) {
        self.sto.extend_from_slice(sto);
        match self.ops.last_mut() {
            Some(op) if op.op == OP_STEPS => op.a += 1,
            _ => self.ops.push(Op {
                op: OP_STEPS,
                a: 1,
                b: 0,
            }),
        }
        if net.stats().steps.is_multiple_of(CHECK_EVERY) {
            self.check(net);
        }
    }

    fn target(&mut self, target: Option<usize>) {
        self.ops.push(Op {
            op: OP_TARGET,
            a: target.map_or(-1, |t| t as i32),
            b: 0,
        });
    }

    fn reward(&mut self, kind: Reward, object: Option<usize>, auto: bool, net: &HostNetwork) {
        self.check(net);
        let kind = match (auto, kind) {
            (true, _) => REWARD_AUTO,
            (false, Reward::PosKnown) => 0,
            (false, Reward::NegKnown) => 1,
            (false, Reward::AllNeg) => 2,
        };
        self.ops.push(Op {
            op: OP_REWARD,
            a: kind,
            b: object.map_or(-1, |o| o as i32),
        });
    }

    fn clear(&mut self, net: &HostNetwork) {
        self.check(net);
        self.ops.push(Op {
            op: OP_CLEAR,
            a: 0,
            b: 0,
        });
    }

    fn test_reach(&mut self, _reach: &TestReach, net: &HostNetwork) {
        self.check(net);
    }
}

/// Runs `spec` and records it.
pub fn record(spec: &RunSpec) -> Result<Trace, alsm::Error> {
    let config = spec.config();
    let mut t = Trace {
        spec: *spec,
        config,
        n_objects: config.n_objects,
        sto: Vec::new(),
        ops: Vec::new(),
        checks: Vec::new(),
        result: None,
    };
    let r = run(spec, &mut t)?;
    // A last checkpoint: the state at the very end.
    let mut net = HostNetwork::new(&config)?;
    replay_rust(&t, &mut net)?;
    t.check(&net);
    t.result = Some(r);
    Ok(t)
}

/// Replays a trace through the Rust API (what the C program does through the C ABI), and
/// returns how many checkpoints differ bit for bit. `record` uses it to take the final
/// checkpoint; tests use it to pin the trace format itself.
pub fn replay_rust(t: &Trace, net: &mut HostNetwork) -> Result<usize, alsm::Error> {
    let n = t.n_objects;
    let mut row = 0usize;
    let mut bad = 0;
    for op in &t.ops {
        match op.op {
            OP_STEPS => {
                for _ in 0..op.a {
                    net.step(&t.sto[row * n..(row + 1) * n])?;
                    row += 1;
                }
            }
            OP_TARGET => net.set_target(usize::try_from(op.a).ok())?,
            OP_REWARD => {
                let obj = usize::try_from(op.b).ok();
                match op.a {
                    0 => net.reward(Reward::PosKnown, obj)?,
                    1 => net.reward(Reward::NegKnown, obj)?,
                    2 => net.reward(Reward::AllNeg, obj)?,
                    _ => {
                        net.reward_auto(obj.unwrap_or(usize::MAX))?;
                    }
                }
            }
            OP_CLEAR => net.clear_outputs(),
            _ => {
                let c = &t.checks[op.a as usize];
                let same_out = c
                    .outputs
                    .iter()
                    .zip(net.outputs())
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                let p = net.predict();
                if !same_out
                    || c.predicted as usize != p.object
                    || c.ambiguity.to_bits() != p.ambiguity.to_bits()
                    || c.spikes != net.stats().spikes
                {
                    bad += 1;
                }
            }
        }
    }
    Ok(bad)
}

/// A C99 hexadecimal float literal that denotes exactly `x` (finite values only; the trace
/// holds no others).
pub fn c_hex_f32(x: f32) -> String {
    let bits = x.to_bits();
    let sign = if bits >> 31 == 1 { "-" } else { "" };
    let exp = ((bits >> 23) & 0xff) as i32;
    let man = bits & 0x7f_ffff;
    if exp == 0 && man == 0 {
        format!("{sign}0x0p+0f")
    } else if exp == 0 {
        // Subnormal: man * 2^-149 = 0x0.(man << 1)p-126.
        format!("{sign}0x0.{:06x}p-126f", man << 1)
    } else {
        format!("{sign}0x1.{:06x}p{:+}f", man << 1, exp - 127)
    }
}

/// trace.h: the trace as C const tables.
pub fn c_header(t: &Trace) -> String {
    let c = &t.config;
    let n = t.n_objects;
    let mut h = String::new();
    let _ = writeln!(
        h,
        "/* Generated by alsm-sim trace: setting {}, R{}, L{}, run seed {}. One run of the alsm-sim\n * protocol, for c_examples/host/replay_trace.c. Do not edit. */",
        t.spec.setting.name(),
        t.spec.lr.index(),
        t.spec.cl.index(),
        t.spec.seed
    );
    h.push_str("#ifndef ALSM_TRACE_H\n#define ALSM_TRACE_H\n#include <stdint.h>\n\n");
    let _ = writeln!(h, "#define TRACE_SETTING \"{}\"", t.spec.setting.name());
    // Every configuration field as the Rust run had it: its name in alsm_config_t, its
    // define, and its value in C.
    let fields = [
        ("n_objects", "N_OBJECTS", format!("{n}u")),
        ("seed", "SEED", format!("UINT64_C({})", c.seed)),
        ("lr_setting", "LR", format!("{}u", c.lr.index())),
        ("cl_setting", "CL", format!("{}u", c.cl.index())),
        ("tf", "TF", format!("{}u", c.tf)),
        ("rule", "RULE", format!("{}u", c.rule.0)),
        ("eta", "ETA", c_hex_f32(c.eta)),
        ("charge_unit", "CHARGE_UNIT", c_hex_f32(c.charge_unit)),
        (
            "inhibitory_ratio",
            "INHIBITORY_RATIO",
            c_hex_f32(c.inhibitory_ratio),
        ),
        (
            "spectral_radius",
            "SPECTRAL_RADIUS",
            c_hex_f32(c.spectral_radius),
        ),
        (
            "recurrent_gain",
            "RECURRENT_GAIN",
            c_hex_f32(c.recurrent_gain),
        ),
        ("input_gain", "INPUT_GAIN", c_hex_f32(c.input_gain)),
        ("readout_init", "READOUT_INIT", c_hex_f32(c.readout_init)),
    ];
    for (_, name, value) in &fields {
        let _ = writeln!(h, "#define TRACE_{name} {value}");
    }
    h.push_str("/* Sets every field of an alsm_config_t as the run had it. */\n");
    h.push_str("#define TRACE_APPLY_CONFIG(cfg) do { \\\n");
    for (field, name, _) in &fields {
        let _ = writeln!(h, "    (cfg).{field} = TRACE_{name}; \\");
    }
    h.push_str("} while (0)\n");
    let _ = writeln!(h, "#define TRACE_N_ROWS {}u", t.rows());
    let _ = writeln!(h, "#define TRACE_N_OPS {}u", t.ops.len());
    let _ = writeln!(h, "#define TRACE_N_CHECKS {}u\n", t.checks.len());
    let _ = writeln!(
        h,
        "enum {{ TRACE_OP_STEPS = {OP_STEPS}, TRACE_OP_TARGET = {OP_TARGET}, TRACE_OP_REWARD = {OP_REWARD}, TRACE_OP_CLEAR = {OP_CLEAR}, TRACE_OP_CHECK = {OP_CHECK} }};"
    );
    h.push_str("typedef struct { int32_t op; int32_t a; int32_t b; } trace_op_t;\n\n");
    let table = |h: &mut String, decl: &str, items: &mut dyn Iterator<Item = String>| {
        let _ = writeln!(h, "{decl} = {{");
        let mut line = 0;
        for it in items {
            h.push_str(&it);
            h.push(',');
            line += 1;
            h.push(if line % 8 == 0 { '\n' } else { ' ' });
        }
        h.push_str("\n};\n\n");
    };
    table(
        &mut h,
        "static const float trace_sto[TRACE_N_ROWS * TRACE_N_OBJECTS]",
        &mut t.sto.iter().map(|&x| c_hex_f32(x)),
    );
    table(
        &mut h,
        "static const trace_op_t trace_ops[TRACE_N_OPS]",
        &mut t
            .ops
            .iter()
            .map(|o| format!("{{{}, {}, {}}}", o.op, o.a, o.b)),
    );
    table(
        &mut h,
        "static const float trace_check_out[TRACE_N_CHECKS * TRACE_N_OBJECTS]",
        &mut t
            .checks
            .iter()
            .flat_map(|c| c.outputs.iter().map(|&x| c_hex_f32(x))),
    );
    table(
        &mut h,
        "static const int32_t trace_check_pred[TRACE_N_CHECKS]",
        &mut t.checks.iter().map(|c| c.predicted.to_string()),
    );
    table(
        &mut h,
        "static const float trace_check_amb[TRACE_N_CHECKS]",
        &mut t.checks.iter().map(|c| c_hex_f32(c.ambiguity)),
    );
    table(
        &mut h,
        "static const uint64_t trace_check_steps[TRACE_N_CHECKS]",
        &mut t.checks.iter().map(|c| format!("UINT64_C({})", c.steps)),
    );
    table(
        &mut h,
        "static const uint64_t trace_check_spikes[TRACE_N_CHECKS]",
        &mut t.checks.iter().map(|c| format!("UINT64_C({})", c.spikes)),
    );
    table(
        &mut h,
        "static const uint32_t trace_check_rewards[TRACE_N_CHECKS * 3]",
        &mut t
            .checks
            .iter()
            .flat_map(|c| c.rewards.iter().map(|r| format!("{r}u"))),
    );
    h.push_str("#endif /* ALSM_TRACE_H */\n");
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::Setting;

    fn value_of_hex(s: &str) -> f64 {
        // Reads back what c_hex_f32 writes: [-]0x{1|0}.{6 hex}p{exp}f
        let (neg, s) = s.strip_prefix('-').map_or((false, s), |r| (true, r));
        let s = s.strip_prefix("0x").unwrap().strip_suffix('f').unwrap();
        let (m, e) = s.split_once('p').unwrap();
        let e: i32 = e.parse().unwrap();
        let (int, frac) = m.split_once('.').unwrap_or((m, ""));
        let mut v = int.parse::<u32>().unwrap() as f64;
        if !frac.is_empty() {
            v += u32::from_str_radix(frac, 16).unwrap() as f64 / 16f64.powi(frac.len() as i32);
        }
        let v = v * 2f64.powi(e);
        if neg {
            -v
        } else {
            v
        }
    }

    #[test]
    fn hex_floats_are_exact() {
        for x in [
            0.0f32,
            -0.0,
            1.0,
            -1.5,
            0.1,
            300.25,
            f32::MIN_POSITIVE,
            1e-45,
            3.4e38,
            -123.456,
        ] {
            let s = c_hex_f32(x);
            assert_eq!(value_of_hex(&s) as f32, x, "{s}");
            assert_eq!((value_of_hex(&s) as f32).to_bits(), x.to_bits(), "{s}");
        }
        assert_eq!(c_hex_f32(1.0), "0x1.000000p+0f");
        assert_eq!(c_hex_f32(-2.5), "-0x1.400000p+1f");
    }

    #[test]
    fn a_trace_replays_through_the_rust_api() {
        let spec = RunSpec::short(Setting::A, 9, 4_000, 3_000);
        let t = record(&spec).unwrap();
        assert_eq!(t.rows(), 7_000);
        assert!(t.ops.iter().any(|o| o.op == OP_REWARD));
        assert!(t.ops.iter().any(|o| o.op == OP_CLEAR));
        let mut net = HostNetwork::new(&t.config).unwrap();
        assert_eq!(replay_rust(&t, &mut net).unwrap(), 0);
        let h = c_header(&t);
        assert!(h.contains("#define TRACE_N_ROWS 7000u"));
        let text = String::from_utf8(crate::report::csv::trace(&t).unwrap()).unwrap();
        assert_eq!(
            text.lines().filter(|l| l.starts_with("step,")).count(),
            7_000
        );
    }
}
