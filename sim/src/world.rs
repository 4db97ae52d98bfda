//! The 2D arm world of Sec. III.A (Fig. 5-6): two planar 2-joint arms, objects with colour
//! markers, random placement, and smooth reaches.
//!
//! Coordinates are pixels, x to the right and y up (the renderer flips y for the picture).
//! The robot's arm stands on the left, the experimenter's on the right, facing each other
//! across a table on which the objects lie.
//!
//! Every value the paper leaves open is a named constant below, with why it was chosen.

use crate::rng::SimRng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A point or a vector in the plane, in pixels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Point {
    pub x: f64,
    pub y: f64,
}

impl Point {
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    pub fn dist(self, o: Point) -> f64 {
        (self.x - o.x).hypot(self.y - o.y)
    }
}

/// Joint angles in radians: shoulder (from the +x axis) and elbow (relative to the upper link).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Joints {
    pub shoulder: f64,
    pub elbow: f64,
}

/// Chosen: the robot's base. Paper: the robot's arm is on the left (Fig. 6).
pub const ROBOT_BASE: Point = Point::new(100.0, 200.0);
/// Chosen: the experimenter's base, on the right, 360 px from the robot's, so that the table
/// between them is within reach of both (robot: up to 200 px, experimenter: 50 to 350 px).
pub const EXPERIMENTER_BASE: Point = Point::new(460.0, 200.0);
/// Paper, Sec. III.A: the robot's links are 100 and 100 px.
pub const ROBOT_LINKS: (f64, f64) = (100.0, 100.0);
/// Paper, Sec. III.A: the experimenter's links are 200 and 150 px, from the base.
pub const EXPERIMENTER_LINKS: (f64, f64) = (200.0, 150.0);

/// Chosen joint limits of the robot (radians): the shoulder may turn from 150 degrees below
/// the table's axis to 90 above, and the elbow bends one way only, 0 to 160 degrees, like a
/// human elbow. One bending direction makes inverse kinematics unique.
pub const ROBOT_SHOULDER: (f64, f64) = (-150.0 * PI / 180.0, 90.0 * PI / 180.0);
pub const ROBOT_ELBOW: (f64, f64) = (0.0, 160.0 * PI / 180.0);
/// The experimenter's limits mirror the robot's about the vertical axis (it faces left):
/// shoulder in [180 - 90, 180 + 150] degrees, elbow in [-160, 0].
pub const EXPERIMENTER_SHOULDER: (f64, f64) = (90.0 * PI / 180.0, 330.0 * PI / 180.0);
pub const EXPERIMENTER_ELBOW: (f64, f64) = (-160.0 * PI / 180.0, 0.0);

/// Chosen: where each hand rests between reaches, below the table near its own side, so that
/// every reach starts from the body and closes on the object.
pub const ROBOT_REST: Point = Point::new(140.0, 60.0);
pub const EXPERIMENTER_REST: Point = Point::new(420.0, 60.0);

/// Chosen: a placement keeps this far inside each arm's annulus of reach, away from the
/// singular fully-stretched and fully-folded poses.
pub const REACH_MARGIN: f64 = 10.0;
/// Paper, Sec. IV: random objects are at least 70 px apart.
pub const MIN_SPACING: f64 = 70.0;
/// Chosen: the table on which random objects are placed (x and y ranges, px). It lies in
/// front of the robot, between the two rest positions and the far edge.
pub const TABLE_X: (f64, f64) = (150.0, 300.0);
pub const TABLE_Y: (f64, f64) = (100.0, 330.0);
/// Chosen: an object is at least this far from either resting hand, so that every reach is
/// a movement and not a twitch.
pub const MIN_REACH_LENGTH: f64 = 60.0;
/// Chosen: in settings B and D every object moves at least this far between learning and
/// testing ("at a different position", Sec. IV), the same as the minimum spacing.
pub const MIN_MOVE: f64 = 70.0;

/// Paper, Sec. IV: the fixed positions of setting A, two objects 100 px apart (chosen: one
/// above the other, centred on the table).
pub const FIXED_A: [Point; 2] = [Point::new(220.0, 150.0), Point::new(220.0, 250.0)];
/// Setting C: four fixed objects. The paper does not give their layout; chosen: a 100 px
/// square, so that neighbours are 100 px apart as in A.
pub const FIXED_C: [Point; 4] = [
    Point::new(170.0, 150.0),
    Point::new(170.0, 250.0),
    Point::new(270.0, 150.0),
    Point::new(270.0, 250.0),
];

/// Object kinds of Sec. III.A.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Kind {
    Mug,
    Star,
    Ball,
}

/// Paper: mug, star and ball, any number of each, each with its own colour marker. Object i
/// of a scene has kind KINDS[i % 3] and marker colour MARKERS[i].
pub const KINDS: [Kind; 3] = [Kind::Mug, Kind::Star, Kind::Ball];
/// Marker colours (RGB), one per object slot.
pub const MARKERS: [(u8, u8, u8); 8] = [
    (220, 50, 47),
    (38, 139, 210),
    (133, 153, 0),
    (211, 54, 130),
    (181, 137, 0),
    (42, 161, 152),
    (108, 113, 196),
    (203, 75, 22),
];

/// The marker colours' names, in the order of [`MARKERS`].
pub const MARKER_NAMES: [&str; 8] = [
    "red", "blue", "green", "magenta", "ochre", "teal", "violet", "orange",
];

impl Kind {
    pub fn name(self) -> &'static str {
        match self {
            Kind::Mug => "mug",
            Kind::Star => "star",
            Kind::Ball => "ball",
        }
    }
}

/// What pictures call object `index` of a scene: its marker colour and its kind ("red mug").
/// Kinds repeat from the fourth object on (two mugs in C and D); the colours do not, up to
/// eight objects, so no two objects of a scene share a name.
pub fn object_name(index: usize) -> String {
    format!(
        "{} {}",
        MARKER_NAMES[index % MARKER_NAMES.len()],
        KINDS[index % KINDS.len()].name()
    )
}

/// One object on the table. Its index in the scene is its input and output channel.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Object {
    pub kind: Kind,
    pub marker: (u8, u8, u8),
    pub pos: Point,
}

impl Object {
    pub fn new(index: usize, pos: Point) -> Self {
        Object {
            kind: KINDS[index % KINDS.len()],
            marker: MARKERS[index % MARKERS.len()],
            pos,
        }
    }
}

/// A planar arm with two revolute joints; angles in radians.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Arm {
    pub base: Point,
    pub l1: f64,
    pub l2: f64,
    pub shoulder: (f64, f64),
    pub elbow: (f64, f64),
    pub rest: Point,
}

/// Brings an angle into [lo, lo + 2 pi).
fn wrap_from(a: f64, lo: f64) -> f64 {
    lo + (a - lo).rem_euclid(2.0 * PI)
}

impl Arm {
    pub const fn robot() -> Self {
        Arm {
            base: ROBOT_BASE,
            l1: ROBOT_LINKS.0,
            l2: ROBOT_LINKS.1,
            shoulder: ROBOT_SHOULDER,
            elbow: ROBOT_ELBOW,
            rest: ROBOT_REST,
        }
    }

    pub const fn experimenter() -> Self {
        Arm {
            base: EXPERIMENTER_BASE,
            l1: EXPERIMENTER_LINKS.0,
            l2: EXPERIMENTER_LINKS.1,
            shoulder: EXPERIMENTER_SHOULDER,
            elbow: EXPERIMENTER_ELBOW,
            rest: EXPERIMENTER_REST,
        }
    }

    /// The elbow's position.
    pub fn elbow_pos(&self, q: Joints) -> Point {
        Point::new(
            self.base.x + self.l1 * q.shoulder.cos(),
            self.base.y + self.l1 * q.shoulder.sin(),
        )
    }

    /// Forward kinematics: the end effector's position.
    pub fn fk(&self, q: Joints) -> Point {
        let e = self.elbow_pos(q);
        let a = q.shoulder + q.elbow;
        Point::new(e.x + self.l2 * a.cos(), e.y + self.l2 * a.sin())
    }

    pub fn within_limits(&self, q: Joints) -> bool {
        let in_range = |a: f64, (lo, hi): (f64, f64)| a >= lo - 1e-9 && a <= hi + 1e-9;
        in_range(q.shoulder, self.shoulder) && in_range(q.elbow, self.elbow)
    }

    /// Inverse kinematics: the joint angles, within the limits, that put the end effector
    /// at `p`; None if no such pose exists. Of the two elbow solutions, the limits admit at
    /// most one in practice (the elbow bends one way).
    pub fn ik(&self, p: Point) -> Option<Joints> {
        let (dx, dy) = (p.x - self.base.x, p.y - self.base.y);
        let d2 = dx * dx + dy * dy;
        let c2 = (d2 - self.l1 * self.l1 - self.l2 * self.l2) / (2.0 * self.l1 * self.l2);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let base_angle = dy.atan2(dx);
        for sign in [1.0, -1.0] {
            let elbow = sign * c2.acos();
            let shoulder =
                base_angle - (self.l2 * elbow.sin()).atan2(self.l1 + self.l2 * elbow.cos());
            let q = Joints {
                shoulder: wrap_from(shoulder, self.shoulder.0),
                elbow,
            };
            if self.within_limits(q) {
                return Some(q);
            }
        }
        None
    }

    /// Whether `p` can be reached with `margin` px to spare from the stretched and folded
    /// singular poses, within the joint limits.
    pub fn reachable(&self, p: Point, margin: f64) -> bool {
        let d = p.dist(self.base);
        d >= (self.l1 - self.l2).abs() + margin
            && d <= self.l1 + self.l2 - margin
            && self.ik(p).is_some()
    }

    /// The resting pose.
    pub fn rest_joints(&self) -> Joints {
        // The rest points are chosen reachable; the fallback only guards a misconfiguration.
        self.ik(self.rest).unwrap_or(Joints {
            shoulder: self.shoulder.0,
            elbow: 0.0,
        })
    }
}

/// How the hands move: the durations and the motor noise of every movement. It is the
/// `[motion]` table of an experiment file (`crate::setup`), whose absent keys keep
/// [`Motion::DEFAULT`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Motion {
    /// Nominal duration of a reach (ms).
    pub reach_ms: f64,
    /// Nominal duration of the return to rest (ms).
    pub return_ms: f64,
    /// Relative jitter of a movement's duration.
    pub duration_jitter: f64,
    /// Standard deviation of where a reach ends around the object (px).
    pub goal_noise_px: f64,
    /// Standard deviation of the resting position (px).
    pub rest_noise_px: f64,
    /// Standard deviation of the smooth mid-course deviation of each joint (rad).
    pub via_noise_rad: f64,
}

impl Default for Motion {
    fn default() -> Self {
        Motion::DEFAULT
    }
}

impl Motion {
    /// The constants below.
    pub const DEFAULT: Motion = Motion {
        reach_ms: REACH_MS,
        return_ms: RETURN_MS,
        duration_jitter: DURATION_JITTER,
        goal_noise_px: GOAL_NOISE_PX,
        rest_noise_px: REST_NOISE_PX,
        via_noise_rad: VIA_NOISE_RAD,
    };
}

/// Everything about the world a run happens in: both arms, where objects may lie, the fixed
/// layouts of settings A and C, and how the hands move. [`World::DEFAULT`] is the constants of
/// this module; an experiment file may change any of it (`crate::setup`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct World {
    pub robot: Arm,
    pub experimenter: Arm,
    /// The table random objects are placed on (x and y ranges, px).
    pub table_x: (f64, f64),
    pub table_y: (f64, f64),
    /// How far inside each arm's annulus of reach a placement keeps (px).
    pub reach_margin: f64,
    /// Least distance between two random objects (px).
    pub min_spacing: f64,
    /// Least distance of an object from either resting hand (px).
    pub min_reach_length: f64,
    /// Least distance each random object moves between learning and testing (px).
    pub min_move: f64,
    /// The fixed positions of settings A and C.
    pub layout_a: [Point; 2],
    pub layout_c: [Point; 4],
    pub motion: Motion,
}

impl World {
    /// The constants of this module.
    pub const DEFAULT: World = World {
        robot: Arm::robot(),
        experimenter: Arm::experimenter(),
        table_x: TABLE_X,
        table_y: TABLE_Y,
        reach_margin: REACH_MARGIN,
        min_spacing: MIN_SPACING,
        min_reach_length: MIN_REACH_LENGTH,
        min_move: MIN_MOVE,
        layout_a: FIXED_A,
        layout_c: FIXED_C,
        motion: Motion::DEFAULT,
    };

    /// Whether both arms can reach `p`, and it lies where objects may be placed.
    pub fn placeable(&self, p: Point) -> bool {
        let (robot, exp) = (&self.robot, &self.experimenter);
        p.x >= self.table_x.0
            && p.x <= self.table_x.1
            && p.y >= self.table_y.0
            && p.y <= self.table_y.1
            && robot.reachable(p, self.reach_margin)
            && exp.reachable(p, self.reach_margin)
            && p.dist(robot.rest) >= self.min_reach_length
            && p.dist(exp.rest) >= self.min_reach_length
    }

    /// Whether `p` keeps the spacing from every object of `placed`, and, if `avoid` is given,
    /// keeps `min_move` from `avoid[placed.len()]` (the old position of the object it would be).
    fn fits(&self, p: Point, placed: &[Object], avoid: Option<&[Object]>) -> bool {
        let spaced = placed.iter().all(|o| o.pos.dist(p) >= self.min_spacing);
        let moved = avoid
            .and_then(|a| a.get(placed.len()))
            .is_none_or(|old| old.pos.dist(p) >= self.min_move);
        spaced && moved && self.placeable(p)
    }

    /// `n` objects at random, at least `min_spacing` apart, each reachable by both arms. If
    /// `avoid` is given, object i also keeps `min_move` away from `avoid[i]` (its old
    /// position).
    pub fn place_random(
        &self,
        rng: &mut SimRng,
        n: usize,
        avoid: Option<&[Object]>,
    ) -> Vec<Object> {
        loop {
            let mut placed: Vec<Object> = Vec::with_capacity(n);
            for _ in 0..PLACEMENT_TRIES {
                if placed.len() == n {
                    break;
                }
                let p = Point::new(
                    rng.range(self.table_x.0, self.table_x.1),
                    rng.range(self.table_y.0, self.table_y.1),
                );
                if self.fits(p, &placed, avoid) {
                    placed.push(Object::new(placed.len(), p));
                }
            }
            if placed.len() == n {
                return placed;
            }
        }
    }

    /// Whether random placement can succeed for `n` objects, in learning and then in testing:
    /// a greedy pass over a grid on the table finds `n` spaced objects and then `n` more that
    /// each moved away from the first. [`World::place_random`] retries until it succeeds, so
    /// a world that fails here must be refused before a run.
    pub fn room_for(&self, n: usize) -> bool {
        const GRID: usize = 60;
        let at = |i: usize, (lo, hi): (f64, f64)| lo + (hi - lo) * i as f64 / GRID as f64;
        let greedy = |avoid: Option<&[Object]>| {
            let mut placed = Vec::with_capacity(n);
            for i in 0..=GRID {
                for j in 0..=GRID {
                    let p = Point::new(at(i, self.table_x), at(j, self.table_y));
                    if placed.len() < n && self.fits(p, &placed, avoid) {
                        placed.push(Object::new(placed.len(), p));
                    }
                }
            }
            placed
        };
        let learn = greedy(None);
        learn.len() == n && greedy(Some(&learn)).len() == n
    }
}

/// Chosen: attempts before a random placement gives up and starts over. Four objects 70 px
/// apart on a 150 x 230 px table fit easily; this only bounds the loop.
const PLACEMENT_TRIES: usize = 10_000;

/// Fixed objects at `positions`.
pub fn place_fixed(positions: &[Point]) -> Vec<Object> {
    positions
        .iter()
        .enumerate()
        .map(|(i, &p)| Object::new(i, p))
        .collect()
}

/// Chosen: a reach lasts about 1 s (human reaching across a table takes 0.5-1.5 s), drawn
/// from [1 - JITTER, 1 + JITTER] times this.
pub const REACH_MS: f64 = 1000.0;
/// Chosen: the return to rest after a reach.
pub const RETURN_MS: f64 = 600.0;
/// Chosen: relative jitter of a movement's duration (motor noise).
pub const DURATION_JITTER: f64 = 0.15;
/// Chosen: standard deviation of where the hand actually ends, around the object (px).
pub const GOAL_NOISE_PX: f64 = 2.0;
/// Chosen: standard deviation of the resting position around the nominal rest point (px).
pub const REST_NOISE_PX: f64 = 4.0;
/// Chosen: standard deviation of a smooth mid-course deviation of each joint (radians), so
/// that two reaches to the same object do not trace the same path.
pub const VIA_NOISE_RAD: f64 = 0.04;

/// A smooth movement in joint space: minimum-jerk timing of a joint interpolation, plus a
/// bump 16 s^2 (1 - s)^2 that is zero, with zero velocity, at both ends.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Movement {
    pub start: Joints,
    pub goal: Joints,
    pub via: Joints,
    /// Duration in steps (1 ms each), at least 2.
    pub steps: u32,
}

/// Minimum-jerk time scaling: 10 s^3 - 15 s^4 + 6 s^5.
pub fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (-15.0 + 6.0 * s))
}

impl Movement {
    /// A movement of `arm` from `start` to the point `to`, with the motor noise of
    /// `motion`: the hand ends `goal_noise_px` around `to`, after about `reach_ms`. Returns
    /// None if `to` (with noise) is out of reach, which a placement that passed
    /// [`World::placeable`] avoids.
    pub fn to_point(
        arm: &Arm,
        rng: &mut SimRng,
        start: Joints,
        to: Point,
        motion: &Motion,
    ) -> Option<Self> {
        let noise = motion.goal_noise_px;
        let goal_p = Point::new(to.x + noise * rng.normal(), to.y + noise * rng.normal());
        let goal = arm.ik(goal_p).or_else(|| arm.ik(to))?;
        Some(Movement::between(rng, start, goal, motion.reach_ms, motion))
    }

    /// A joint-space movement from `start` to `goal` of about `nominal_ms`, with the
    /// duration jitter and the mid-course deviation of `motion`.
    pub fn between(
        rng: &mut SimRng,
        start: Joints,
        goal: Joints,
        nominal_ms: f64,
        motion: &Motion,
    ) -> Self {
        let jitter = motion.duration_jitter;
        let jitter = rng.range(1.0 - jitter, 1.0 + jitter);
        let via = Joints {
            shoulder: motion.via_noise_rad * rng.normal(),
            elbow: motion.via_noise_rad * rng.normal(),
        };
        Movement {
            start,
            goal,
            via,
            steps: ((nominal_ms * jitter).round() as u32).max(2),
        }
    }

    /// The pose after `k` of `steps` steps (k = steps is the end).
    pub fn at(&self, k: u32) -> Joints {
        let s = (k as f64 / self.steps as f64).clamp(0.0, 1.0);
        let m = min_jerk(s);
        let bump = 16.0 * s * s * (1.0 - s) * (1.0 - s);
        Joints {
            shoulder: self.start.shoulder
                + (self.goal.shoulder - self.start.shoulder) * m
                + self.via.shoulder * bump,
            elbow: self.start.elbow
                + (self.goal.elbow - self.start.elbow) * m
                + self.via.elbow * bump,
        }
    }
}

/// A resting pose near the arm's rest point, `noise_px` around it.
pub fn noisy_rest(arm: &Arm, rng: &mut SimRng, noise_px: f64) -> Joints {
    let p = Point::new(
        arm.rest.x + noise_px * rng.normal(),
        arm.rest.y + noise_px * rng.normal(),
    );
    arm.ik(p).unwrap_or_else(|| arm.rest_joints())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objects_of_a_scene_have_distinct_names() {
        let names: Vec<String> = (0..MARKERS.len()).map(object_name).collect();
        assert_eq!(names[0], "red mug");
        assert_eq!(names[3], "magenta mug");
        for (i, a) in names.iter().enumerate() {
            assert!(names[i + 1..].iter().all(|b| b != a), "{a} is used twice");
        }
    }

    fn round_trip(arm: &Arm) {
        let mut rng = SimRng::new(3);
        let mut checked = 0;
        for _ in 0..5000 {
            let q = Joints {
                shoulder: rng.range(arm.shoulder.0, arm.shoulder.1),
                elbow: rng.range(arm.elbow.0, arm.elbow.1),
            };
            // Skip near-folded poses, where IK is ill-conditioned (and placement never goes).
            if q.elbow.abs() < 0.05 || q.elbow.abs() > 2.7 {
                continue;
            }
            let p = arm.fk(q);
            let back = arm
                .ik(p)
                .expect("a pose within the limits has an IK solution");
            assert!(
                (back.shoulder - q.shoulder).abs() < 1e-7,
                "{q:?} -> {back:?}"
            );
            assert!((back.elbow - q.elbow).abs() < 1e-7, "{q:?} -> {back:?}");
            assert!(arm.fk(back).dist(p) < 1e-7);
            checked += 1;
        }
        assert!(checked > 3000);
    }

    #[test]
    fn fk_ik_round_trip_robot() {
        round_trip(&Arm::robot());
    }

    #[test]
    fn fk_ik_round_trip_experimenter() {
        round_trip(&Arm::experimenter());
    }

    #[test]
    fn fk_by_hand() {
        let r = Arm::robot();
        let p = r.fk(Joints {
            shoulder: 0.0,
            elbow: PI / 2.0,
        });
        assert!(p.dist(Point::new(200.0, 300.0)) < 1e-9, "{p:?}");
        let e = Arm::experimenter();
        let p = e.fk(Joints {
            shoulder: PI,
            elbow: 0.0,
        });
        assert!(p.dist(Point::new(460.0 - 350.0, 200.0)) < 1e-9, "{p:?}");
    }

    #[test]
    fn out_of_reach_has_no_ik() {
        assert!(Arm::robot().ik(Point::new(400.0, 200.0)).is_none());
        assert!(Arm::experimenter().ik(Point::new(460.0, 220.0)).is_none());
    }

    #[test]
    fn fixed_positions_are_placeable_and_spaced() {
        for set in [&FIXED_A[..], &FIXED_C[..]] {
            for (i, a) in set.iter().enumerate() {
                assert!(World::DEFAULT.placeable(*a), "{a:?}");
                for b in &set[i + 1..] {
                    assert!(a.dist(*b) >= 100.0 - 1e-9);
                }
            }
        }
        assert!((FIXED_A[0].dist(FIXED_A[1]) - 100.0).abs() < 1e-9);
        assert!(World::DEFAULT.placeable(ROBOT_REST) || Arm::robot().ik(ROBOT_REST).is_some());
        assert!(Arm::experimenter().ik(EXPERIMENTER_REST).is_some());
    }

    #[test]
    fn random_placement_respects_spacing_and_reach() {
        let mut rng = SimRng::new(11);
        for n in [2, 4] {
            for _ in 0..200 {
                let objs = World::DEFAULT.place_random(&mut rng, n, None);
                assert_eq!(objs.len(), n);
                for (i, a) in objs.iter().enumerate() {
                    assert!(World::DEFAULT.placeable(a.pos));
                    assert!(Arm::robot().ik(a.pos).is_some());
                    assert!(Arm::experimenter().ik(a.pos).is_some());
                    for b in &objs[i + 1..] {
                        assert!(a.pos.dist(b.pos) >= MIN_SPACING);
                    }
                }
                let moved = World::DEFAULT.place_random(&mut rng, n, Some(&objs));
                for (old, new) in objs.iter().zip(&moved) {
                    assert!(old.pos.dist(new.pos) >= MIN_MOVE);
                }
            }
        }
    }

    #[test]
    fn movement_is_smooth_and_ends_near_the_goal() {
        let arm = Arm::robot();
        let mut rng = SimRng::new(5);
        let start = arm.rest_joints();
        let m = Movement::to_point(&arm, &mut rng, start, FIXED_A[0], &Motion::DEFAULT).unwrap();
        assert_eq!(m.at(0), start);
        let end = arm.fk(m.at(m.steps));
        assert!(end.dist(FIXED_A[0]) < 5.0 * GOAL_NOISE_PX + 1.0);
        // No jump larger than a fast hand covers in 1 ms (2 px/ms = 2000 px/s).
        let mut prev = arm.fk(m.at(0));
        for k in 1..=m.steps {
            let p = arm.fk(m.at(k));
            assert!(p.dist(prev) < 2.0);
            prev = p;
        }
    }
}
