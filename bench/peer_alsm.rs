//! The alsm side of `bench/peers.sh`, and the dump tool that feeds the C peer.
//!
//! - `peer_alsm dump DIR`: builds the peer workload's network and writes `DIR/network.txt`
//!   (sizes, scales, neuron parameters, the reservoir's targets and signed weights, the
//!   input synapses, initial v, u and W_o; every float as its IEEE-754 bit pattern, so the C
//!   peer reads exactly what alsm holds) and `DIR/inputs.f32` (the STO stream, little-endian
//!   f32, n_objects per step).
//! - `peer_alsm run DIR REPS`: times alsm on that stream, REPS times, and prints
//!   `alsm ns_per_step=<median> spikes100=<spikes in the first 100 steps> spikes=<total>`.
//! - `peer_alsm icount STEPS`: runs STEPS steps after a warm-up, for `valgrind --tool=callgrind`
//!   instruction counts (see `bench/icount.sh`).
//!
//! The peer workload is the step itself, with no reward: the reach stream for 4 objects in
//! testing mode (no target, so no Omega), the constant leak of L1, 180,000 steps.

#[path = "common/reach.rs"]
#[allow(dead_code)]
mod reach;

use alsm::config::{FAN_OUT, INPUT_FAN_OUT};
use alsm::dense::DenseTables;
use alsm::reservoir::{OwnedTables, Tables};
use alsm::{ClSetting, Config, Network};
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

const N: usize = 150;
const M: usize = 4;
const STEPS: usize = 180_000;

fn config() -> Config {
    Config {
        n_objects: M,
        seed: 1,
        cl: ClSetting::L1,
        ..Config::default()
    }
}

fn stream() -> Vec<[f32; M]> {
    let mut r = reach::Reaches::<M>::new(7, M);
    (0..STEPS).map(|_| r.next_sample().sto).collect()
}

fn bits(x: f32) -> String {
    x.to_bits().to_string()
}

fn dump(dir: &str) -> std::io::Result<()> {
    let net = Network::<N, M>::new(&config()).expect("config");
    let r = net.reservoir();
    let mut f = std::io::BufWriter::new(std::fs::File::create(format!("{dir}/network.txt"))?);
    let (f_out, fi) = (r.tables.targets[0].len(), r.tables.input_targets[0].len());
    writeln!(f, "alsm-peer-dump 1")?;
    writeln!(f, "{N} {M} {f_out} {fi} {M} {}", r.n_exc)?;
    let c = net.config();
    writeln!(
        f,
        "{} {} {} {}",
        bits(r.recurrent_scale),
        bits(r.input_scale),
        bits(c.charge_unit),
        bits(net.leak())
    )?;
    for p in [alsm::config::EXCITATORY, alsm::config::INHIBITORY] {
        writeln!(f, "{} {} {} {}", bits(p.a), bits(p.b), bits(p.c), bits(p.d))?;
    }
    // Recurrent synapses: target, then the signed weight scaled to current
    // (+-level * recurrent_scale, the float a spnet-style push adds).
    for j in 0..N {
        let line: Vec<String> = (0..f_out)
            .map(|k| {
                let level = r.tables.weights[j][k] as f32;
                let signed = if (j as u32) < r.n_exc { level } else { -level };
                format!(
                    "{} {}",
                    r.tables.targets[j][k],
                    bits(signed * r.recurrent_scale)
                )
            })
            .collect();
        writeln!(f, "{}", line.join(" "))?;
    }
    // Input synapses: target and weight level (current = level * (sto * input_scale)).
    for ch in 0..M {
        let line: Vec<String> = (0..fi)
            .map(|k| {
                format!(
                    "{} {}",
                    r.tables.input_targets[ch][k], r.tables.input_weights[ch][k]
                )
            })
            .collect();
        writeln!(f, "{}", line.join(" "))?;
    }
    let n = net.neurons();
    for xs in [&n.v[..], &n.u[..]] {
        let line: Vec<String> = xs.iter().map(|&x| bits(x)).collect();
        writeln!(f, "{}", line.join(" "))?;
    }
    // W_o, column by column (neuron j's M weights together).
    let w: Vec<String> = net
        .readout_weights()
        .as_slice()
        .iter()
        .map(|&x| bits(x))
        .collect();
    writeln!(f, "{}", w.join(" "))?;
    f.flush()?;
    let mut g = std::io::BufWriter::new(std::fs::File::create(format!("{dir}/inputs.f32"))?);
    for s in stream() {
        for x in s {
            g.write_all(&x.to_le_bytes())?;
        }
    }
    g.flush()
}

/// The peer workload's network on tables `T`.
type Net<T> = Network<N, M, FAN_OUT, INPUT_FAN_OUT, T>;

/// One timed pass over the stream from a fresh network: (ns per step, spikes in the first
/// 100 steps, total spikes).
fn pass<T: Tables<N, M, FAN_OUT, INPUT_FAN_OUT>>(inputs: &[[f32; M]]) -> (f64, u64, u64) {
    let mut net = Net::<T>::new(&config()).expect("config");
    for s in &inputs[..100] {
        net.step(black_box(s)).unwrap();
    }
    let spikes100 = net.stats().spikes;
    let start = Instant::now();
    for s in &inputs[100..] {
        net.step(black_box(s)).unwrap();
    }
    let ns = start.elapsed().as_nanos() as f64 / (inputs.len() - 100) as f64;
    black_box(net.outputs());
    (ns, spikes100, net.stats().spikes)
}

/// `steps` steps over the stream (repeated as needed) for callgrind; returns the spike count.
fn icount<T: Tables<N, M, FAN_OUT, INPUT_FAN_OUT>>(inputs: &[[f32; M]], steps: usize) -> u64 {
    let mut net = Net::<T>::new(&config()).expect("config");
    for s in inputs.iter().cycle().take(steps) {
        net.step(black_box(s)).unwrap();
    }
    net.stats().spikes
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    match args.get(1).map(String::as_str) {
        Some("dump") => dump(args.get(2).map_or(".", |s| s)).expect("dump"),
        Some("run") => {
            let dir = args.get(2).map_or(".", |s| s);
            let reps: usize = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(5);
            let dense = args.get(4).map(String::as_str) == Some("dense");
            let raw = std::fs::read(format!("{dir}/inputs.f32")).expect("inputs.f32");
            let inputs: Vec<[f32; M]> = raw
                .chunks_exact(4 * M)
                .map(|c| {
                    core::array::from_fn(|i| {
                        f32::from_le_bytes(c[4 * i..4 * i + 4].try_into().unwrap())
                    })
                })
                .collect();
            let mut times = Vec::new();
            let (mut s100, mut total) = (0, 0);
            for _ in 0..reps {
                let (ns, a, b) = if dense {
                    pass::<DenseTables<N, M, FAN_OUT, INPUT_FAN_OUT>>(&inputs)
                } else {
                    pass::<OwnedTables<N, M, FAN_OUT, INPUT_FAN_OUT>>(&inputs)
                };
                times.push(ns);
                (s100, total) = (a, b);
            }
            times.sort_by(f64::total_cmp);
            println!(
                "alsm ns_per_step={:.1} min={:.1} spikes100={s100} spikes={total}",
                times[times.len() / 2],
                times[0]
            );
        }
        Some("icount") => {
            let steps: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10_000);
            let inputs = stream();
            let spikes = if args.get(3).map(String::as_str) == Some("dense") {
                icount::<DenseTables<N, M, FAN_OUT, INPUT_FAN_OUT>>(&inputs, steps)
            } else {
                icount::<OwnedTables<N, M, FAN_OUT, INPUT_FAN_OUT>>(&inputs, steps)
            };
            println!("steps={steps} spikes={spikes}");
        }
        _ => eprintln!(
            "usage: peer_alsm dump DIR | run DIR REPS [sparse|dense] | icount STEPS [sparse|dense]"
        ),
    }
}
