"""Brian2's C++ standalone mode as a peer of alsm's step (see bench/brian2_peer.sh).

It builds the network that alsm generated, read from the dump of `peer_alsm dump DIR`
(the same file the C peer reads), and runs it on the same input stream with alsm's step
scheme, in single precision. Brian2's schedule gives that order within one 1 ms step:

  groups      I = the recurrent drive pushed last step + the input channels through their
              synapses; v += 0.5 (0.04 v^2 + 5 v + 140 - u + I), twice; u += a (b v - u);
              the drive is then cleared for this step's pushes
  thresholds  v >= 30
  synapses    each spike pushes its weights into the drive (used next step) and adds its
              W_o column to OUT
  resets      v = c, u += d, and the spike's charge unit
  end         the charge leak, floored at 0 (eq. 1)

Brian2 sums each neuron's input channels per neuron (channel weights summed over that
neuron's synapses) where alsm adds synapse by synapse, so the currents may differ in the
last bits; the spike count over the first 100 steps is the check that both simulate the
same network.

usage: python brian2_peer.py DIR STEPS BUILD_DIR [REPS]
prints: brian2 steps=<n> codegen_compile_s=<s> ns_per_step=<median> min=<ns> spikes=<n>
The generated program is built once and run REPS times (default 1); the time per step is
Brian2's own measure of its run loop (`device._last_run_time`), so it excludes the code
generation, the compilation, the process start and the loading of the arrays.
"""

import struct
import sys
import time

import numpy as np
from brian2 import (
    NeuronGroup,
    Network,
    Synapses,
    TimedArray,
    defaultclock,
    device,
    ms,
    prefs,
    set_device,
)


def from_bits(word):
    return struct.unpack("<f", struct.pack("<I", int(word)))[0]


def load(directory):
    with open(f"{directory}/network.txt") as f:
        lines = f.read().split("\n")
    assert lines[0] == "alsm-peer-dump 1", "not an alsm peer dump"
    n, m, fan_out, fan_in, n_obj, n_exc = (int(x) for x in lines[1].split())
    rec_scale, in_scale, charge_unit, leak = (from_bits(x) for x in lines[2].split())
    exc = [from_bits(x) for x in lines[3].split()]
    inh = [from_bits(x) for x in lines[4].split()]
    row = 5
    pre, post, w = [], [], []
    for j in range(n):
        fields = lines[row + j].split()
        for k in range(fan_out):
            pre.append(j)
            post.append(int(fields[2 * k]))
            w.append(from_bits(fields[2 * k + 1]))
    row += n
    # Each neuron's weight level from each input channel, summed over its synapses.
    w_in = np.zeros((n, n_obj), dtype=np.float64)
    for ch in range(m):
        fields = lines[row + ch].split()
        for k in range(fan_in):
            w_in[int(fields[2 * k]), ch] += int(fields[2 * k + 1])
    row += m
    v0 = [from_bits(x) for x in lines[row].split()]
    u0 = [from_bits(x) for x in lines[row + 1].split()]
    wo = np.array([from_bits(x) for x in lines[row + 2].split()]).reshape(n, m)
    sto = np.fromfile(f"{directory}/inputs.f32", dtype="<f4").reshape(-1, n_obj)
    return dict(
        n=n, m=m, n_obj=n_obj, n_exc=n_exc, rec_scale=rec_scale, in_scale=in_scale,
        charge_unit=charge_unit, leak=leak, exc=exc, inh=inh, pre=pre, post=post, w=w,
        w_in=w_in, v0=v0, u0=u0, wo=wo, sto=sto,
    )


def main():
    directory, steps, build_dir = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    reps = int(sys.argv[4]) if len(sys.argv) > 4 else 1
    d = load(directory)
    set_device("cpp_standalone", build_on_run=False, directory=build_dir)
    prefs.core.default_float_dtype = np.float32
    defaultclock.dt = 1 * ms
    n, n_obj = d["n"], d["n_obj"]

    sto = TimedArray(d["sto"][:steps].astype(np.float32), dt=1 * ms)
    channels = " + ".join(f"w_in{c} * sto(t, {c})" for c in range(n_obj))
    model = "\n".join(
        ["v : 1", "u : 1", "a : 1 (constant)", "b : 1 (constant)", "c : 1 (constant)",
         "d : 1 (constant)", "drive : 1", "ach : 1", "n_fired : 1"]
        + [f"w_in{c} : 1 (constant)" for c in range(n_obj)]
    )
    g = NeuronGroup(
        n, model, threshold="v >= 30", reset="v = c\nu += d\nach += charge_unit\nn_fired += 1",
        namespace=dict(sto=sto, charge_unit=d["charge_unit"], in_scale=d["in_scale"], leak=d["leak"]),
    )
    g.run_regularly(
        f"""I = drive + in_scale * ({channels})
v += 0.5 * ((0.04 * v + 5) * v + 140 - u + I)
v += 0.5 * ((0.04 * v + 5) * v + 140 - u + I)
u += a * (b * v - u)
drive = 0""",
        when="groups",
    )
    g.run_regularly("ach = clip(ach - leak, 0, 1e30)", when="end")
    exc = np.arange(n) < d["n_exc"]
    for name, k in zip("abcd", range(4)):
        setattr(g, name, np.where(exc, d["exc"][k], d["inh"][k]))
    for c in range(n_obj):
        setattr(g, f"w_in{c}", d["w_in"][:, c])
    g.v = d["v0"]
    g.u = d["u0"]

    rec = Synapses(g, g, "w : 1", on_pre="drive_post += w")
    rec.connect(i=np.array(d["pre"]), j=np.array(d["post"]))
    rec.w = d["w"]
    out = NeuronGroup(d["m"], "value : 1")
    readout = Synapses(g, out, "wo : 1", on_pre="value_post += wo")
    readout.connect(i=np.repeat(np.arange(n), d["m"]), j=np.tile(np.arange(d["m"]), n))
    readout.wo = d["wo"].reshape(-1)

    net = Network(g, rec, out, readout)
    net.run(steps * ms)
    start = time.perf_counter()
    device.build(directory=build_dir, compile=True, run=False)
    compile_s = time.perf_counter() - start
    times = []
    for _ in range(reps):
        device.run(directory=build_dir, with_output=False, run_args=[])
        times.append(device._last_run_time * 1e9 / steps)
    times.sort()
    total = int(round(float(np.sum(g.n_fired[:]))))
    print(
        f"brian2 steps={steps} codegen_compile_s={compile_s:.1f} "
        f"ns_per_step={times[len(times) // 2]:.1f} min={times[0]:.1f} spikes={total}"
    )


if __name__ == "__main__":
    main()
