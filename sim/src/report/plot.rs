//! Every picture is drawn once, generically over plotters' backends, and written twice:
//! as SVG and as PNG ([`plot_both`]). The sweep's Fig. 9-style heat maps and Fig. 10-style
//! bar chart and `compare`'s bar chart are here; `render` draws a run with the same means.

use crate::experiments::compare::{Row, CONTENDERS, IMPROVED};
use crate::experiments::sensitivity::Combination;
use crate::experiments::sweep::Analysis;
use crate::metrics::{EnvReading, Estimate};
use crate::output::OutDir;
use crate::protocol::Setting;
use crate::table1;
use alsm::{ClSetting, LrSetting};
use plotters::chart::MeshStyle;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::FontTransform;

use super::typeset::{self, Typeset};

/// What a drawing call returns on backend `DB`.
pub type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A picture that draws itself on any backend, so that the SVG and the PNG are one drawing.
pub trait Picture {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Registers the embedded font once under the family every picture names, so that
/// anything plotters measures itself is measured in the same font; [`Typeset`] draws it.
fn ensure_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        let _ = plotters::style::register_font(SANS, FontStyle::Normal, typeset::FONT_BYTES);
    });
}

/// The family name every text style uses.
pub const SANS: &str = "sans-serif";

/// Draws `p` on `root` and presents it; errors name `file`.
fn paint<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    p: &impl Picture,
    file: &str,
) -> Result<(), String> {
    p.draw(&root).map_err(|e| format!("{file}: {e:?}"))?;
    root.present().map_err(|e| format!("{file}: {e:?}"))
}

/// The SVG of `p`, its text as outlines of the embedded font.
pub fn svg_of(size: (u32, u32), p: &impl Picture, file: &str) -> Result<String, String> {
    ensure_font();
    let (mut svg, mut paths) = (String::new(), Vec::new());
    let backend = Typeset::outlined(SVGBackend::with_string(&mut svg, size), &mut paths);
    paint(backend.into_drawing_area(), p, file)?;
    typeset::outline_svg(&svg, &paths).map_err(|e| format!("{file}: {e}"))
}

/// Draws `p` into `name`.svg and `name`.png in `out` (temporary names; the caller commits).
pub fn plot_both(
    out: &mut OutDir,
    name: &str,
    size: (u32, u32),
    p: &impl Picture,
) -> Result<(), String> {
    let svg = format!("{name}.svg");
    let text = svg_of(size, p, &svg)?;
    out.write(&svg, text.as_bytes())?;
    let png = format!("{name}.png");
    let path = out.temp_path(&png);
    let backend = Typeset::raster(BitMapBackend::new(&path, size));
    paint(backend.into_drawing_area(), p, &png)
}

/// Canvas of a heat map and of a bar chart (px).
pub const HEATMAP_SIZE: (u32, u32) = (640, 410);
pub const FIG10_SIZE: (u32, u32) = (800, 500);

/// The chance line's colour and its name in legends.
const CHANCE: RGBColor = RGBColor(200, 30, 30);
const CHANCE_NAME: &str = "chance";

/// Chance success (%) in setting `s`: one of its objects picked at random.
pub fn chance_pct(s: Setting) -> f64 {
    100.0 / s.n_objects() as f64
}

/// Black `text` of `size` px with its anchor (`h`, `v`) at `at`, on the canvas.
fn text_at<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    size: u32,
    anchor: (HPos, VPos),
) -> DrawResult<DB> {
    coloured_text_at(root, text, at, (size, BLACK), anchor)
}

/// [`text_at`] in `colour`.
fn coloured_text_at<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    text: &str,
    at: (i32, i32),
    (size, colour): (u32, RGBColor),
    (h, v): (HPos, VPos),
) -> DrawResult<DB> {
    let style = (SANS, size).into_font().color(&colour).pos(Pos::new(h, v));
    root.draw(&Text::new(text.to_string(), at, style))
}

/// A colour from white (0%) to dark blue (100%).
fn heat(p: f64) -> RGBColor {
    let t = (p / 100.0).clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    RGBColor(lerp(247.0, 8.0), lerp(251.0, 48.0), lerp(255.0, 107.0))
}

/// Fig. 9 for one setting: the mean success of every LR x CL cell, with a colour bar.
pub struct Heatmap<'a> {
    pub analysis: &'a Analysis,
    pub setting: Setting,
}

impl Picture for Heatmap<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (a, s) = (self.analysis, self.setting);
        let mid = (HPos::Center, VPos::Center);
        root.fill(&WHITE)?;
        let summary = a.settings.iter().find(|x| x.setting == s);
        let mean = summary.map_or(f64::NAN, |x| x.success.mean);
        text_at(
            root,
            &format!(
                "Setting {}: success % per LR × CL (mean {:.1} %, paper {:.1} %)",
                s.name(),
                mean,
                s.paper_success()
            ),
            (HEATMAP_SIZE.0 as i32 / 2, 12),
            17,
            (HPos::Center, VPos::Top),
        )?;
        let (x0, y0, cw, ch) = (70i32, 76i32, 60i32, 42i32);
        text_at(root, "CL setting", (x0 + 7 * cw / 2, 44), 14, mid)?;
        for cl in ClSetting::all() {
            let x = x0 + cl.index() as i32 * cw + cw / 2;
            text_at(root, table1::name(cl), (x, y0 - 12), 14, mid)?;
        }
        let lr_label = TextStyle::from((SANS, 14).into_font().transform(FontTransform::Rotate270))
            .pos(Pos::new(HPos::Center, VPos::Center));
        root.draw(&Text::new("LR setting", (18, y0 + 7 * ch / 2), lr_label))?;
        let mut reps = 0;
        for lr in LrSetting::all() {
            let y = y0 + lr.index() as i32 * ch;
            text_at(root, table1::name(lr), (x0 - 18, y + ch / 2), 14, mid)?;
            for cl in ClSetting::all() {
                let x = x0 + cl.index() as i32 * cw;
                let cell = a.cell(s, lr, cl);
                reps = reps.max(cell.map_or(0, |c| c.success.n));
                let p = cell.map_or(f64::NAN, |c| c.success.mean);
                let fill = if p.is_finite() {
                    heat(p)
                } else {
                    RGBColor(200, 200, 200)
                };
                root.draw(&Rectangle::new(
                    [(x, y), (x + cw - 2, y + ch - 2)],
                    fill.filled(),
                ))?;
                if p.is_finite() {
                    let colour = if p > 55.0 { WHITE } else { BLACK };
                    let at = (x + cw / 2 - 1, y + ch / 2 - 1);
                    coloured_text_at(root, &format!("{p:.0}"), at, (14, colour), mid)?;
                }
            }
        }
        // The colour bar: 0 % at the bottom to 100 % at the top of the grid, the
        // setting's chance marked.
        let (bx, top, bottom) = (x0 + 7 * cw + 22, y0, y0 + 7 * ch - 2);
        let to_y = |p: f64| bottom - ((bottom - top) as f64 * p / 100.0).round() as i32;
        let steps = 50;
        for k in 0..steps {
            let (lo, hi) = (
                100.0 * k as f64 / steps as f64,
                100.0 * (k + 1) as f64 / steps as f64,
            );
            root.draw(&Rectangle::new(
                [(bx, to_y(hi)), (bx + 16, to_y(lo))],
                heat((lo + hi) / 2.0).filled(),
            ))?;
        }
        root.draw(&Rectangle::new([(bx, top), (bx + 16, bottom)], BLACK))?;
        for p in [0.0, 25.0, 50.0, 75.0, 100.0] {
            let y = to_y(p);
            root.draw(&PathElement::new(vec![(bx + 16, y), (bx + 20, y)], BLACK))?;
            text_at(
                root,
                &format!("{p:.0}"),
                (bx + 23, y),
                13,
                (HPos::Left, VPos::Center),
            )?;
        }
        let y = to_y(chance_pct(s));
        root.draw(&PathElement::new(
            vec![(bx - 3, y), (bx + 19, y)],
            CHANCE.stroke_width(2),
        ))?;
        let left = (HPos::Left, VPos::Center);
        coloured_text_at(root, CHANCE_NAME, (bx + 50, y), (12, CHANCE), left)?;
        text_at(root, "%", (bx + 8, top - 12), 13, mid)?;
        text_at(
            root,
            &format!(
                "Each cell: mean success over {reps} repetitions. Chance ({} objects): {:.0} %.",
                s.n_objects(),
                chance_pct(s)
            ),
            (20, bottom + 26),
            13,
            (HPos::Left, VPos::Center),
        )?;
        Ok(())
    }
}

type Bars<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The top of the canvas holds the title and a row of legend entries; the bottom, the
/// group names and the notes. Both are outside the plotting area, so they cover no bar.
const HEADER: u32 = 62;
const FOOTER: u32 = 78;

/// A number's label on an axis: to the nearest whole number.
fn whole(v: &f64) -> String {
    format!("{v:.0}")
}

/// Draws `mesh` with the style the charts share: no light lines, `y_labels` whole-number
/// labels on the y axis, described by `y_desc`, and label text of `size` with the axis
/// descriptions a size larger.
fn draw_mesh<DB: DrawingBackend>(
    mesh: &mut MeshStyle<'_, '_, RangedCoordf64, RangedCoordf64, DB>,
    y_labels: usize,
    y_desc: &str,
    size: u32,
) -> DrawResult<DB> {
    mesh.light_line_style(TRANSPARENT)
        .y_labels(y_labels)
        .y_label_formatter(&whole)
        .y_desc(y_desc)
        .label_style((SANS, size))
        .axis_desc_style((SANS, size + 1))
        .draw()
}

/// A bar chart's frame: the title and `legend` above, `notes` (one line each) below,
/// and between them success % from 0 to 100 over `groups` groups side by side, each
/// group named under the axis.
fn bar_chart<'a, DB: DrawingBackend>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    legend: &[(&str, RGBColor)],
    groups: &[String],
    notes: &[String],
) -> Result<Bars<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (w, h) = (FIG10_SIZE.0 as i32, FIG10_SIZE.1 as i32);
    text_at(root, title, (w / 2, 10), 18, (HPos::Center, VPos::Top))?;
    let mut chart = ChartBuilder::on(root)
        .margin_left(12)
        .margin_right(20)
        .margin_top(HEADER)
        .margin_bottom(FOOTER)
        .y_label_area_size(52)
        .build_cartesian_2d(0.0..groups.len().max(1) as f64, 0.0..100.0)?;
    let mut mesh = chart.configure_mesh();
    mesh.disable_x_mesh().disable_x_axis();
    draw_mesh(&mut mesh, 6, "success %", 14)?;
    // The x axis itself, without ticks.
    let (left, bottom) = chart.backend_coord(&(0.0, 0.0));
    let (right, _) = chart.backend_coord(&(groups.len() as f64, 0.0));
    root.draw(&PathElement::new(
        vec![(left, bottom), (right, bottom)],
        BLACK,
    ))?;
    for (i, g) in groups.iter().enumerate() {
        let (x, _) = chart.backend_coord(&(i as f64 + 0.5, 0.0));
        text_at(root, g, (x, bottom + 6), 15, (HPos::Center, VPos::Top))?;
    }
    // The legend: one row, centred.
    let widths: Vec<i32> = legend
        .iter()
        .map(|(name, _)| *name)
        .chain([CHANCE_NAME])
        .map(|name| {
            let (tw, _) = root
                .estimate_text_size(name, &TextStyle::from((SANS, 14).into_font()))
                .unwrap_or((0, 0));
            24 + tw as i32
        })
        .collect();
    let gap = 26;
    let total: i32 = widths.iter().sum::<i32>() + gap * (widths.len() as i32 - 1).max(0);
    let mut x = (w - total) / 2;
    let y = 44;
    for (k, width) in widths.iter().enumerate() {
        let Some((name, colour)) = legend.get(k) else {
            // The last entry: the chance line.
            root.draw(&PathElement::new(
                vec![(x, y), (x + 7, y)],
                CHANCE.stroke_width(2),
            ))?;
            root.draw(&PathElement::new(
                vec![(x + 10, y), (x + 17, y)],
                CHANCE.stroke_width(2),
            ))?;
            text_at(
                root,
                CHANCE_NAME,
                (x + 22, y),
                14,
                (HPos::Left, VPos::Center),
            )?;
            break;
        };
        root.draw(&Rectangle::new(
            [(x, y - 6), (x + 16, y + 6)],
            colour.filled(),
        ))?;
        text_at(root, name, (x + 22, y), 14, (HPos::Left, VPos::Center))?;
        x += width + gap;
    }
    for (k, note) in notes.iter().enumerate() {
        let y = h - FOOTER as i32 + 34 + 18 * k as i32;
        text_at(root, note, (16, y), 13, (HPos::Left, VPos::Center))?;
    }
    Ok(chart)
}

/// One bar from x to x + width at height `mean`, with its 95% interval (low, high) as a
/// whisker with caps when the interval is known.
fn bar<DB: DrawingBackend>(
    chart: &mut Bars<'_, DB>,
    x: f64,
    width: f64,
    (mean, lo, hi): (f64, f64, f64),
    colour: RGBColor,
) -> DrawResult<DB> {
    if !mean.is_finite() {
        return Ok(());
    }
    chart.draw_series(std::iter::once(Rectangle::new(
        [(x, 0.0), (x + width, mean)],
        colour.filled(),
    )))?;
    if lo.is_finite() && hi.is_finite() {
        let (xm, cap) = (x + width / 2.0, width / 4.0);
        let lines = [
            vec![(xm, lo), (xm, hi)],
            vec![(xm - cap, lo), (xm + cap, lo)],
            vec![(xm - cap, hi), (xm + cap, hi)],
        ];
        chart.draw_series(
            lines
                .into_iter()
                .map(|l| PathElement::new(l, BLACK.stroke_width(1))),
        )?;
    }
    Ok(())
}

/// The chance line of setting `s` across group `i`.
fn chance_line<DB: DrawingBackend>(
    chart: &mut Bars<'_, DB>,
    i: usize,
    s: Setting,
) -> DrawResult<DB> {
    let y = chance_pct(s);
    let (from, to) = (i as f64 + 0.06, i as f64 + 0.94);
    chart.draw_series(DashedLineSeries::new(
        [(from, y), (to, y)],
        6,
        4,
        CHANCE.stroke_width(2),
    ))?;
    Ok(())
}

/// The notes under a bar chart: what the whiskers and the chance line are.
fn notes(what: &str) -> [String; 2] {
    [
        format!("Bars: mean success {what}; whiskers: 95 % interval of that mean, bootstrap over runs"),
        "(seeded), widened to the Wilson interval of the pooled test reaches. Chance: 100 % / the number of objects."
            .to_string(),
    ]
}

/// Fig. 10: Env (either / both adaptive) against !Env, per setting.
pub struct Fig10<'a>(pub &'a Analysis);

impl Picture for Fig10<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let a = self.0;
        let colours = [
            RGBColor(38, 139, 210),
            RGBColor(42, 161, 152),
            RGBColor(160, 160, 160),
        ];
        let legend = [
            ("Env (LR or CL adaptive)", colours[0]),
            ("Env (LR and CL adaptive)", colours[1]),
            ("!Env (neither adaptive)", colours[2]),
        ];
        let groups: Vec<String> = a
            .settings
            .iter()
            .map(|s| {
                format!(
                    "{}  (paper gain +{:.0})",
                    s.setting.name(),
                    s.setting.paper_env_gain()
                )
            })
            .collect();
        let runs = a
            .settings
            .first()
            .and_then(|s| a.env_both(s.setting))
            .map_or(String::new(), |(e1, e2)| {
                format!(
                    " ({}, {} and {} runs per setting)",
                    e1.env.n, e2.env.n, e1.not_env.n
                )
            });
        let notes = notes(&format!("over the group's runs{runs}"));
        let mut chart = bar_chart(
            root,
            "Success %: Env against !Env per setting (Fig. 10)",
            &legend,
            &groups,
            &notes,
        )?;
        for (i, s) in a.settings.iter().enumerate() {
            let base = i as f64;
            let Some((e1, e2)) = a.env_both(s.setting) else {
                continue;
            };
            let bars = [e1.env, e2.env, e1.not_env];
            for (k, est) in bars.iter().enumerate() {
                let x = base + 0.15 + 0.24 * k as f64;
                bar(
                    &mut chart,
                    x,
                    0.2,
                    (est.mean, est.low, est.high),
                    colours[k],
                )?;
            }
            chance_line(&mut chart, i, s.setting)?;
        }
        Ok(())
    }
}

/// One contender's success on one (setting, seed), as `compare` measured it (0..1).
#[derive(Clone, Debug, PartialEq)]
pub struct Success {
    pub contender: String,
    pub setting: Setting,
    pub success: f64,
    pub test_reaches: u32,
}

impl Success {
    pub fn of(rows: &[Row]) -> Vec<Success> {
        rows.iter()
            .map(|r| Success {
                contender: r.contender.to_string(),
                setting: r.setting,
                success: r.result.success,
                test_reaches: r.result.test_reaches,
            })
            .collect()
    }
}

/// `compare`'s chart: per setting, the paper's mean and the success of the faithful rule
/// (R6/L6 and R0/L6) and of the improved profile.
pub struct CompareChart<'a> {
    pub settings: &'a [Setting],
    pub scores: &'a [Success],
}

impl Picture for CompareChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let shown = [CONTENDERS[0].name, CONTENDERS[1].name, IMPROVED.name];
        let colours = [
            RGBColor(160, 160, 160),
            RGBColor(38, 139, 210),
            RGBColor(42, 161, 152),
            RGBColor(108, 113, 196),
        ];
        let legend = [
            ("paper (reported mean)", colours[0]),
            (shown[0], colours[1]),
            (shown[1], colours[2]),
            (shown[2], colours[3]),
        ];
        let groups: Vec<String> = self.settings.iter().map(|s| s.name().to_string()).collect();
        let estimate = |name: &str, s: Setting| {
            Estimate::of_rates(
                self.scores
                    .iter()
                    .filter(|r| r.contender == name && r.setting == s)
                    .map(|r| (r.success, r.test_reaches)),
            )
        };
        let seeds = self
            .settings
            .first()
            .map_or(0, |&s| estimate(shown[0], s).n);
        let notes = notes(&format!(
            "over {seeds} seeds (the paper's bar: its reported mean)"
        ));
        let mut chart = bar_chart(
            root,
            "Success %: the paper, the faithful rule and the improved profile",
            &legend,
            &groups,
            &notes,
        )?;
        for (i, &s) in self.settings.iter().enumerate() {
            let base = i as f64;
            let mut bars = vec![(s.paper_success(), f64::NAN, f64::NAN)];
            for name in shown {
                let e = estimate(name, s);
                bars.push((e.mean, e.low, e.high));
            }
            for (k, &b) in bars.iter().enumerate() {
                bar(&mut chart, base + 0.1 + 0.2 * k as f64, 0.17, b, colours[k])?;
            }
            chance_line(&mut chart, i, s)?;
        }
        Ok(())
    }
}

/// Canvas of the sensitivity chart (px): one panel per setting.
pub const SENSITIVITY_SIZE: (u32, u32) = (900, 820);

/// `alsm-sim sensitivity`: the Env − !Env gain of every combination (x: its number, as
/// SENSITIVITY.md lists them) in one panel per setting, under both readings of Env, with
/// the paper's gain as a dashed line.
pub struct SensitivityChart<'a>(pub &'a [Combination]);

impl Picture for SensitivityChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let w = SENSITIVITY_SIZE.0 as i32;
        text_at(
            root,
            "Env − !Env gain (points) per combination of the open choices",
            (w / 2, 8),
            18,
            (HPos::Center, VPos::Top),
        )?;
        let readings = [
            (
                EnvReading::Either,
                RGBColor(38, 139, 210),
                "Env: LR or CL adaptive",
            ),
            (
                EnvReading::Both,
                RGBColor(42, 161, 152),
                "Env: LR and CL adaptive",
            ),
        ];
        let mut x = 140;
        for (_, colour, name) in readings {
            root.draw(&Circle::new((x, 40), 5, colour.filled()))?;
            text_at(root, name, (x + 10, 40), 14, (HPos::Left, VPos::Center))?;
            x += 240;
        }
        root.draw(&PathElement::new(
            vec![(x, 40), (x + 18, 40)],
            CHANCE.stroke_width(2),
        ))?;
        text_at(root, "paper", (x + 24, 40), 14, (HPos::Left, VPos::Center))?;
        let (_, bottom) = root.split_vertically(56);
        let bottom = bottom.margin(0, 20, 0, 0);
        let (body, foot) = bottom.split_vertically(SENSITIVITY_SIZE.1 - 56 - 30);
        text_at(
            &foot,
            "Whiskers: 95 % bootstrap interval of the gain over runs (seeded). x: the combination's number in SENSITIVITY.md.",
            (16, 12),
            13,
            (HPos::Left, VPos::Center),
        )?;
        let settings: Vec<Setting> = self
            .0
            .first()
            .map(|c| c.analysis.settings.iter().map(|s| s.setting).collect())
            .unwrap_or_default();
        let panels = body.split_evenly((settings.len().max(1), 1));
        let n = self.0.len().max(1) as f64;
        for (panel, &s) in panels.iter().zip(&settings) {
            let mut chart = ChartBuilder::on(panel)
                .margin(6)
                .x_label_area_size(22)
                .y_label_area_size(52)
                .caption(format!("setting {}", s.name()), (SANS, 15))
                .build_cartesian_2d(-0.5..n - 0.5, -100.0..100.0)?;
            let mut mesh = chart.configure_mesh();
            mesh.disable_x_mesh()
                .x_labels(self.0.len().min(33))
                .x_label_formatter(&whole);
            draw_mesh(&mut mesh, 5, "gain, points", 12)?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, 0.0), (n - 0.5, 0.0)],
                BLACK.stroke_width(1),
            )))?;
            let paper = s.paper_env_gain();
            chart.draw_series(DashedLineSeries::new(
                [(-0.5, paper), (n - 0.5, paper)],
                6,
                4,
                CHANCE.stroke_width(2),
            ))?;
            for (k, c) in self.0.iter().enumerate() {
                for (j, (reading, colour, _)) in readings.iter().enumerate() {
                    let Some(e) = c.analysis.env_of(s, *reading) else {
                        continue;
                    };
                    let d = e.diff;
                    if !d.mean.is_finite() {
                        continue;
                    }
                    let x = k as f64 + if j == 0 { -0.15 } else { 0.15 };
                    if d.low.is_finite() && d.high.is_finite() {
                        chart.draw_series(std::iter::once(PathElement::new(
                            vec![(x, d.low), (x, d.high)],
                            colour.stroke_width(1),
                        )))?;
                    }
                    chart.draw_series(std::iter::once(Circle::new(
                        (x, d.mean),
                        3,
                        colour.filled(),
                    )))?;
                }
            }
        }
        Ok(())
    }
}
