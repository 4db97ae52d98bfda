//! A seeded, synthetic reach stream for benchmarks and the golden test.
//!
//! Objects sit at fixed positions; the hand moves from where it is to a target object along
//! a minimum-jerk path (a smooth, bell-shaped speed profile) in about one second, pauses
//! briefly, then reaches for the next, randomly chosen object. The input of object i is its
//! closing speed, -d/dt |hand - object_i|, in px/s: large and positive for the object being
//! reached, as the simulator feeds the network. Everything is plain f32/f64 arithmetic with
//! a SplitMix64 generator, so the stream is the same on every run.

/// One step of the stream: the closing speeds (one per object in use), the object being
/// reached, and whether this is the last step of a reach (when a reward fires).
#[derive(Clone, Copy, Debug)]
pub struct Sample<const M: usize> {
    pub sto: [f32; M],
    pub target: usize,
    pub end_of_reach: bool,
}

/// SplitMix64: a tiny seeded generator, enough for choosing reaches.
pub struct SplitMix(u64);

impl SplitMix {
    pub fn new(seed: u64) -> Self {
        SplitMix(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }
}

/// The reach stream over `n_objects` objects (at most M).
pub struct Reaches<const M: usize> {
    rng: SplitMix,
    n_objects: usize,
    objects: [(f64, f64); M],
    hand: (f64, f64),
    start: (f64, f64),
    target: usize,
    /// Step within the current reach, and its duration and trailing pause in steps.
    k: usize,
    duration: usize,
    pause: usize,
}

impl<const M: usize> Reaches<M> {
    pub fn new(seed: u64, n_objects: usize) -> Self {
        let n_objects = n_objects.clamp(1, M);
        let mut objects = [(0.0, 0.0); M];
        // Objects on an arc 250 px from the hand's start, about 220 px apart.
        for (i, o) in objects.iter_mut().enumerate().take(n_objects) {
            let a = 0.4 + 0.9 * i as f64;
            *o = (250.0 * libm::cos(a), 250.0 * libm::sin(a));
        }
        let mut r = Reaches {
            rng: SplitMix::new(seed),
            n_objects,
            objects,
            hand: (0.0, 0.0),
            start: (0.0, 0.0),
            target: 0,
            k: 0,
            duration: 1,
            pause: 0,
        };
        r.next_reach();
        r
    }

    fn next_reach(&mut self) {
        self.start = self.hand;
        let mut t = self.rng.below(self.n_objects);
        if self.n_objects > 1 && t == self.target && self.hand != (0.0, 0.0) {
            t = (t + 1) % self.n_objects;
        }
        self.target = t;
        self.k = 0;
        self.duration = 800 + self.rng.below(401); // 0.8 s to 1.2 s
        self.pause = 50 + self.rng.below(101);
    }

    fn distance(&self, p: (f64, f64), i: usize) -> f64 {
        let (ox, oy) = self.objects[i];
        libm::sqrt((p.0 - ox) * (p.0 - ox) + (p.1 - oy) * (p.1 - oy))
    }

    /// Minimum-jerk position along the reach at fraction s in [0, 1].
    fn position(&self, s: f64) -> (f64, f64) {
        let s = s.clamp(0.0, 1.0);
        let g = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        // Stop 15 px short of the object centre, as a hand grasping it would.
        let (ox, oy) = self.objects[self.target];
        let (dx, dy) = (ox - self.start.0, oy - self.start.1);
        let len = libm::sqrt(dx * dx + dy * dy).max(1e-9);
        let reach = (len - 15.0).max(0.0) / len;
        (self.start.0 + g * reach * dx, self.start.1 + g * reach * dy)
    }

    pub fn n_objects(&self) -> usize {
        self.n_objects
    }

    /// The next 1 ms step.
    pub fn next_sample(&mut self) -> Sample<M> {
        let total = self.duration + self.pause;
        let before = self.hand;
        let after = self.position((self.k + 1) as f64 / self.duration as f64);
        let mut sto = [0.0f32; M];
        for (i, s) in sto.iter_mut().enumerate().take(self.n_objects) {
            let closing = (self.distance(before, i) - self.distance(after, i)) * 1000.0;
            *s = closing as f32;
        }
        self.hand = after;
        let sample = Sample {
            sto,
            target: self.target,
            end_of_reach: self.k + 1 == self.duration,
        };
        self.k += 1;
        if self.k == total {
            self.next_reach();
        }
        sample
    }
}
