//! Criterion benchmarks of the core: `step` at several sizes, `reward`, and one whole
//! learning run (180,000 steps and its rewards). Run with `cargo bench --bench core`.

#[path = "common/reach.rs"]
#[allow(dead_code)]
mod reach;
#[path = "common/workload.rs"]
#[allow(dead_code)]
mod workload;

use alsm::config::FINAL_LEARNING_STEP;
use alsm::dense::DenseTables;
use alsm::reservoir::{OwnedTables, Tables};
use alsm::{Network, Reward};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;
use std::time::Duration;

/// Steps of the recorded stream a step benchmark cycles through (about 20 reaches).
const CYCLE: usize = 20_000;

fn bench_step<const N: usize, const M: usize, const F: usize, const FI: usize, T>(
    c: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    label: &str,
    n_objects: usize,
) where
    T: Tables<N, M, F, FI>,
{
    let (mut net, samples) = workload::warmed::<N, M, F, FI, T>(n_objects, 5_000, CYCLE);
    let n = n_objects;
    let spikes_before = net.stats().spikes;
    let steps_before = net.stats().steps;
    let mut k = 0;
    c.bench_function(BenchmarkId::new(label, format!("N{N}_F{F}_M{n}")), |b| {
        b.iter(|| {
            let s = &samples[k];
            k = if k + 1 == samples.len() { 0 } else { k + 1 };
            net.set_target(Some(s.target)).unwrap();
            net.step(black_box(&s.sto[..n])).unwrap();
            if s.end_of_reach {
                net.reward_auto(s.target).unwrap();
            }
        })
    });
    let steps = net.stats().steps - steps_before;
    let spikes = net.stats().spikes - spikes_before;
    println!(
        "  activity over the measured steps: {:.3} spikes/step ({:.1} Hz per neuron)",
        spikes as f64 / steps.max(1) as f64,
        1000.0 * spikes as f64 / steps.max(1) as f64 / N as f64
    );
}

fn step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.throughput(Throughput::Elements(1));
    g.measurement_time(Duration::from_secs(4));
    bench_step::<150, 4, 16, 32, OwnedTables<150, 4, 16, 32>>(&mut g, "paper", 4);
    bench_step::<150, 8, 16, 32, OwnedTables<150, 8, 16, 32>>(&mut g, "default_capacity", 4);
    // HostNetwork: the default capacity on the host's dense input rows (src/dense.rs).
    bench_step::<150, 8, 16, 32, DenseTables<150, 8, 16, 32>>(&mut g, "host_dense", 4);
    bench_step::<50, 4, 16, 32, OwnedTables<50, 4, 16, 32>>(&mut g, "size", 4);
    bench_step::<300, 4, 16, 32, OwnedTables<300, 4, 16, 32>>(&mut g, "size", 4);
    bench_step::<1000, 4, 16, 32, OwnedTables<1000, 4, 16, 32>>(&mut g, "size", 4);
    g.finish();
}

fn reward(c: &mut Criterion) {
    let mut g = c.benchmark_group("reward");
    let (mut net, _) = workload::warmed::<150, 4, 16, 32, OwnedTables<150, 4, 16, 32>>(4, 5_000, 0);
    // Alternate the two known kinds so that W_o does not drift one way.
    let mut flip = false;
    g.bench_function("N150_M4", |b| {
        b.iter(|| {
            flip = !flip;
            let kind = if flip {
                Reward::PosKnown
            } else {
                Reward::NegKnown
            };
            net.reward(black_box(kind), Some(1)).unwrap();
        })
    });
    g.finish();
}

fn learning_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("learning_run");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(20));
    let samples = workload::stream::<4>(7, 4, FINAL_LEARNING_STEP as usize);
    let config = workload::config(4);
    g.throughput(Throughput::Elements(samples.len() as u64));
    g.bench_function("N150_M4_180000_steps", |b| {
        b.iter(|| {
            let mut net = Network::<150, 4>::new(&config).unwrap();
            black_box(workload::learn(&mut net, black_box(&samples)))
        })
    });
    g.finish();
}

criterion_group!(benches, step, reward, learning_run);
criterion_main!(benches);
