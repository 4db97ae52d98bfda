//! Pictures of one run: the scene (both arms, the objects with their markers, the hand's
//! path over a test reach) and the network's outputs over that reach, with the moment the
//! prediction became right for good.

use crate::output::OutDir;
use crate::protocol::{run, scenes, Observer, Phase, RunResult, RunSpec, Stage, TestReach};
use crate::report::plot::{plot_both, DrawResult, Picture};
use crate::world::{object_name, Arm, Kind, Object, Point};
use alsm::HostNetwork;
use plotters::coord::Shift;
use plotters::prelude::*;

/// One recorded test reach.
#[derive(Clone, Debug)]
pub struct ReachRecord {
    pub reach: TestReach,
    pub path: Vec<Point>,
    /// OUT after each step of the reach, one Vec per step.
    pub outputs: Vec<Vec<f32>>,
    pub visible: Vec<Option<Point>>,
}

/// Records the test reaches of a run.
#[derive(Default)]
pub struct Recorder {
    pub reaches: Vec<ReachRecord>,
    pub learn_scene: Vec<Option<Point>>,
    visible: Vec<Option<Point>>,
    path: Vec<Point>,
    outputs: Vec<Vec<f32>>,
}

impl Observer for Recorder {
    fn step(&mut self, phase: Phase, stage: Stage, hand: Point, _sto: &[f32], net: &HostNetwork) {
        if phase == Phase::Test && stage == Stage::Reach {
            self.path.push(hand);
            self.outputs.push(net.outputs().to_vec());
        }
    }

    fn scene(&mut self, phase: Phase, visible: &[Option<Point>]) {
        if phase == Phase::Learn {
            self.learn_scene = visible.to_vec();
        }
        self.visible = visible.to_vec();
    }

    fn test_reach(&mut self, reach: &TestReach, _net: &HostNetwork) {
        self.reaches.push(ReachRecord {
            reach: *reach,
            path: std::mem::take(&mut self.path),
            outputs: std::mem::take(&mut self.outputs),
            visible: self.visible.clone(),
        });
    }
}

/// Canvas of the scene picture (px): the world's 560 x 400 px, then a strip for the
/// objects' names. The world's y axis points up, the picture's down.
const SCENE_SIZE: (u32, u32) = (560, 440);
const WORLD_HEIGHT: i32 = 400;

fn to_px(p: Point) -> (i32, i32) {
    (p.x.round() as i32, WORLD_HEIGHT - p.y.round() as i32)
}

fn rgb(m: (u8, u8, u8)) -> RGBColor {
    RGBColor(m.0, m.1, m.2)
}

/// An object's glyph: a mug is a square, a star a triangle, a ball a circle.
fn draw_object<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    o: &Object,
    filled: bool,
) -> DrawResult<DB> {
    let (x, y) = to_px(o.pos);
    let c = rgb(o.marker);
    let style = if filled {
        c.filled()
    } else {
        c.stroke_width(2)
    };
    match o.kind {
        Kind::Mug => root.draw(&Rectangle::new([(x - 9, y - 9), (x + 9, y + 9)], style)),
        Kind::Star => root.draw(&Polygon::new(
            vec![(x, y - 11), (x - 10, y + 8), (x + 10, y + 8)],
            style,
        )),
        Kind::Ball => root.draw(&Circle::new((x, y), 9, style)),
    }
}

fn draw_arm<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    arm: &Arm,
    hand: Point,
    colour: RGBColor,
) -> DrawResult<DB> {
    let q = arm.ik(hand).unwrap_or_else(|| arm.rest_joints());
    let pts = vec![to_px(arm.base), to_px(arm.elbow_pos(q)), to_px(arm.fk(q))];
    root.draw(&PathElement::new(pts.clone(), colour.stroke_width(6)))?;
    for p in pts {
        root.draw(&Circle::new(p, 5, BLACK.filled()))?;
    }
    Ok(())
}

/// The scene of test reach `chosen`: the table, both arms, the visible objects (and in B
/// and D their learning positions), the hand's path, and the other reaches' paths in grey.
struct Scene<'a> {
    spec: &'a RunSpec,
    rec: &'a Recorder,
    objects: &'a [Object],
    learn_objects: &'a [Object],
    chosen: usize,
}

impl Picture for Scene<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let Scene {
            spec,
            rec,
            objects,
            learn_objects,
            chosen,
        } = *self;
        draw_scene(root, spec, rec, objects, learn_objects, chosen)
    }
}

/// OUT over one test reach.
struct Outputs<'a> {
    reach: &'a ReachRecord,
    objects: &'a [Object],
}

impl Picture for Outputs<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        draw_outputs(root, self.reach, self.objects)
    }
}

fn draw_scene<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    spec: &RunSpec,
    rec: &Recorder,
    objects: &[Object],
    learn_objects: &[Object],
    chosen: usize,
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let world = &spec.setup.world;
    let (tx, ty) = (world.table_x, world.table_y);
    let table = [to_px(Point::new(tx.0, ty.1)), to_px(Point::new(tx.1, ty.0))];
    root.draw(&Rectangle::new(table, RGBColor(240, 230, 210).filled()))?;
    for (i, r) in rec.reaches.iter().enumerate() {
        if i != chosen {
            let pts: Vec<(i32, i32)> = r.path.iter().map(|&p| to_px(p)).collect();
            root.draw(&PathElement::new(
                pts,
                RGBColor(200, 200, 200).stroke_width(1),
            ))?;
        }
    }
    if spec.setting.random() {
        // Where the objects were during learning: outlines.
        for o in learn_objects {
            draw_object(root, o, false)?;
        }
    }
    let Some(r) = rec.reaches.get(chosen) else {
        return Ok(());
    };
    for (i, (o, v)) in objects.iter().zip(&r.visible).enumerate() {
        if v.is_some() {
            draw_object(root, o, true)?;
            let (x, y) = to_px(o.pos);
            root.draw(&Text::new(
                i.to_string(),
                (x + 12, y - 6),
                ("sans-serif", 13),
            ))?;
        }
    }
    // The key: each object's glyph, number and name, in a row under the world.
    let key_y = WORLD_HEIGHT + 20;
    for (i, o) in objects.iter().enumerate() {
        let x = 20 + 135 * i as i32;
        let o = Object {
            pos: Point::new(f64::from(x), f64::from(WORLD_HEIGHT - key_y)),
            ..*o
        };
        draw_object(root, &o, true)?;
        let name = format!("{i}: {}", object_name(i));
        root.draw(&Text::new(name, (x + 16, key_y - 8), ("sans-serif", 14)))?;
    }
    let pts: Vec<(i32, i32)> = r.path.iter().map(|&p| to_px(p)).collect();
    root.draw(&PathElement::new(pts, BLACK.stroke_width(2)))?;
    let end = r.path.last().copied().unwrap_or(world.experimenter.rest);
    let robot = &world.robot;
    draw_arm(root, robot, robot.rest, RGBColor(90, 90, 160))?;
    draw_arm(root, &world.experimenter, end, RGBColor(200, 120, 60))?;
    let font = ("sans-serif", 14).into_font();
    root.draw(&Text::new(
        format!(
            "Setting {} (R{} L{}), test reach {} to object {} ({}): predicted {} ({})",
            spec.setting.name(),
            spec.lr.index(),
            spec.cl.index(),
            chosen,
            r.reach.object,
            object_name(r.reach.object),
            r.reach.predicted,
            if r.reach.success { "right" } else { "wrong" }
        ),
        (10, 10),
        font.clone(),
    ))?;
    root.draw(&Text::new(
        "robot",
        to_px(Point::new(60.0, 230.0)),
        font.clone(),
    ))?;
    root.draw(&Text::new(
        "experimenter",
        to_px(Point::new(420.0, 230.0)),
        font.clone(),
    ))?;
    if spec.setting.random() {
        root.draw(&Text::new(
            "outlines: learning positions",
            (10, WORLD_HEIGHT - 22),
            ("sans-serif", 12).into_font(),
        ))?;
    }
    Ok(())
}

fn draw_outputs<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    r: &ReachRecord,
    objects: &[Object],
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let steps = r.outputs.len().max(1) as f64;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for o in r.outputs.iter().flatten() {
        lo = lo.min(*o as f64);
        hi = hi.max(*o as f64);
    }
    if hi - lo < 1e-9 {
        hi = lo + 1.0;
    }
    let pad = 0.05 * (hi - lo);
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "OUT during the test reach to object {} ({}), {} at the end",
                r.reach.object,
                object_name(r.reach.object),
                if r.reach.success { "right" } else { "wrong" }
            ),
            ("sans-serif", 16),
        )
        .margin(12)
        // The key goes in the room on the right, off the curves.
        .margin_right(KEY_WIDTH)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..steps, (lo - pad)..(hi + pad))?;
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.0}"))
        .x_desc("ms into the reach")
        .y_desc("OUT")
        .label_style(("sans-serif", 13))
        .draw()?;
    let (key_x, mut key_y) = (OUTPUTS_SIZE.0 as i32 - KEY_WIDTH as i32 + 8, 60);
    let mut key = |name: String, style: ShapeStyle| -> DrawResult<DB> {
        root.draw(&PathElement::new(
            vec![(key_x, key_y), (key_x + 18, key_y)],
            style,
        ))?;
        let at = (key_x + 24, key_y - 7);
        root.draw(&Text::new(name, at, ("sans-serif", 13)))?;
        key_y += 22;
        Ok(())
    };
    for (i, o) in objects.iter().enumerate() {
        let c = rgb(o.marker);
        chart.draw_series(LineSeries::new(
            r.outputs
                .iter()
                .enumerate()
                .map(|(k, v)| (k as f64 + 1.0, v[i] as f64)),
            c.stroke_width(2),
        ))?;
        key(format!("{i}: {}", object_name(i)), c.stroke_width(2))?;
    }
    if let Some(f) = r.reach.early_fraction {
        let x = f * steps;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x, lo - pad), (x, hi + pad)],
            BLACK.stroke_width(1),
        )))?;
        key(
            format!("right for good after {:.0} % of it", 100.0 * f),
            BLACK.stroke_width(1),
        )?;
    }
    Ok(())
}

/// Canvas of the outputs picture, and the width on its right that holds the key (px).
const OUTPUTS_SIZE: (u32, u32) = (760, 380);
const KEY_WIDTH: u32 = 230;

/// Runs `spec`, then draws scene.svg/png and outputs.svg/png for test reach `chosen` (or the
/// first reach whose prediction became right for good, if None). Returns the run's result and
/// the reach drawn.
pub fn render(
    spec: &RunSpec,
    out: &mut OutDir,
    chosen: Option<usize>,
) -> Result<(RunResult, usize), String> {
    let mut rec = Recorder::default();
    let result = run(spec, &mut rec).map_err(|e| format!("the core refused a step: {e:?}"))?;
    // The scene objects, as the protocol placed them (same seed, same draws).
    let (_, learn, test) = scenes(spec);
    if rec.reaches.is_empty() {
        return Err("the test phase is too short for a single reach; raise --test-secs".into());
    }
    let chosen = chosen
        .or_else(|| rec.reaches.iter().position(|r| r.reach.success))
        .unwrap_or(0);
    if chosen >= rec.reaches.len() {
        return Err(format!(
            "--reach {chosen}: the run has {} test reaches",
            rec.reaches.len()
        ));
    }
    let scene = Scene {
        spec,
        rec: &rec,
        objects: &test,
        learn_objects: &learn,
        chosen,
    };
    plot_both(out, "scene", SCENE_SIZE, &scene)?;
    let outputs = Outputs {
        reach: &rec.reaches[chosen],
        objects: &test,
    };
    plot_both(out, "outputs", OUTPUTS_SIZE, &outputs)?;
    Ok((result, chosen))
}
