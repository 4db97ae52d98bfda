//! The text of every picture, set in one embedded font so that the PNG and the SVG look
//! the same on any machine, with or without system fonts.
//!
//! [`Typeset`] wraps a plotters backend and takes over its text: each string is laid out
//! here (advances and kerning of the font, fractional positions) and then either
//! rasterised with coverage into the wrapped backend's pixels (PNG) or written as the
//! glyphs' outlines, an SVG `<path>` per string (SVG). An SVG with outlined text needs no
//! font on the reader's machine and shows exactly the PNG's letters; the string itself
//! stays in the path's `aria-label`.
//!
//! The font is Ubuntu Light from the `epaint_default_fonts` crate (Ubuntu Font Licence
//! 1.0, which allows embedding in documents).

use ab_glyph::{point, Font, FontRef, Glyph, OutlineCurve, Point, PxScale, ScaleFont};
use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};
use std::fmt::Write;
use std::sync::LazyLock;

/// The bytes of the one font.
pub const FONT_BYTES: &[u8] = epaint_default_fonts::UBUNTU_LIGHT;

/// The font, parsed once. The bytes are compiled in, so a failure here is a build defect.
static FONT: LazyLock<FontRef<'static>> = LazyLock::new(|| {
    FontRef::try_from_slice(FONT_BYTES).expect("the embedded font is a valid TrueType file")
});

/// One string, laid out from its top-left corner: the glyphs on a baseline at `ascent`,
/// `width` wide and `height` (ascent to descent) tall, in px.
struct Line {
    glyphs: Vec<Glyph>,
    width: f32,
    height: f32,
}

fn layout(text: &str, size: f64) -> Line {
    let scale = PxScale::from(size as f32);
    let font = FONT.as_scaled(scale);
    let (mut caret, mut prev) = (0.0f32, None);
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            caret += font.kern(p, id);
        }
        glyphs.push(id.with_scale_and_position(scale, point(caret, font.ascent())));
        caret += font.h_advance(id);
        prev = Some(id);
    }
    Line {
        glyphs,
        width: caret,
        height: font.ascent() - font.descent(),
    }
}

/// Maps a point of a laid-out line to the canvas: the style's anchor at `pos`, then its
/// rotation about `pos`.
fn placer<S: BackendTextStyle>(
    line: &Line,
    style: &S,
    pos: BackendCoord,
) -> impl Fn(Point) -> Point {
    let anchor = style.anchor();
    let dx = match anchor.h_pos {
        HPos::Left => 0.0,
        HPos::Center => -line.width / 2.0,
        HPos::Right => -line.width,
    };
    let dy = match anchor.v_pos {
        VPos::Top => 0.0,
        VPos::Center => -line.height / 2.0,
        VPos::Bottom => -line.height,
    };
    let transform = style.transform();
    let (px, py) = (pos.0 as f32, pos.1 as f32);
    move |p: Point| {
        let (x, y) = (p.x + dx, p.y + dy);
        let (x, y) = match transform {
            FontTransform::None => (x, y),
            FontTransform::Rotate90 => (-y, x),
            FontTransform::Rotate180 => (-x, -y),
            FontTransform::Rotate270 => (y, -x),
        };
        point(px + x, py + y)
    }
}

/// The glyphs' outlines as SVG path data (absolute coordinates to a tenth of a pixel).
fn outline_path(line: &Line, place: impl Fn(Point) -> Point) -> String {
    let mut d = String::new();
    let mut push = |cmd: &str, pts: &[Point]| {
        d.push_str(cmd);
        for p in pts {
            let q = place(*p);
            let _ = write!(d, "{:.1} {:.1} ", q.x, q.y);
        }
    };
    for g in &line.glyphs {
        let Some(outline) = FONT.outline(g.id) else {
            continue;
        };
        let font = FONT.as_scaled(g.scale);
        let (h, v) = (font.h_scale_factor(), font.v_scale_factor());
        // Font units (y up) to the line's px (y down).
        let at = |p: Point| point(g.position.x + p.x * h, g.position.y - p.y * v);
        let mut end: Option<Point> = None;
        for c in &outline.curves {
            let (start, rest): (Point, Vec<Point>) = match *c {
                OutlineCurve::Line(a, b) => (a, vec![b]),
                OutlineCurve::Quad(a, b, c) => (a, vec![b, c]),
                OutlineCurve::Cubic(a, b, c, e) => (a, vec![b, c, e]),
            };
            if end != Some(start) {
                if end.is_some() {
                    push("Z", &[]);
                }
                push("M", &[at(start)]);
            }
            let cmd = ["L", "Q", "C"][rest.len() - 1];
            let pts: Vec<Point> = rest.iter().map(|&p| at(p)).collect();
            push(cmd, &pts);
            end = rest.last().copied();
        }
        if end.is_some() {
            push("Z", &[]);
        }
    }
    d.trim_end().to_string()
}

/// Escapes text for an XML attribute.
fn xml_attr(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A backend whose text is drawn from the embedded font (see the module's comment).
pub struct Typeset<'a, B> {
    inner: B,
    /// None: rasterise text into `inner`'s pixels. Some: let `inner` write its own text
    /// element as a placeholder, and keep here, in drawing order, the path that replaces it.
    outlines: Option<&'a mut Vec<String>>,
}

impl<'a, B: DrawingBackend> Typeset<'a, B> {
    /// Text becomes pixels of `inner` (for bitmaps).
    pub fn raster(inner: B) -> Self {
        Typeset {
            inner,
            outlines: None,
        }
    }

    /// Text becomes outline paths collected in `paths`, to go where `inner` (an SVG
    /// backend) wrote its text elements; see [`outline_svg`].
    pub fn outlined(inner: B, paths: &'a mut Vec<String>) -> Self {
        Typeset {
            inner,
            outlines: Some(paths),
        }
    }
}

/// Replaces the k-th `<text>` element of `svg` by `paths[k]`; an error if they are not
/// as many.
pub fn outline_svg(svg: &str, paths: &[String]) -> Result<String, String> {
    let mut out = String::with_capacity(svg.len() + paths.iter().map(String::len).sum::<usize>());
    let mut rest = svg;
    for p in paths {
        let (Some(start), Some(end)) = (rest.find("<text"), rest.find("</text>")) else {
            return Err("the SVG has fewer text elements than strings drawn".into());
        };
        out.push_str(&rest[..start]);
        out.push_str(p);
        rest = &rest[end + "</text>".len()..];
    }
    if rest.contains("<text") {
        return Err("the SVG has more text elements than strings drawn".into());
    }
    out.push_str(rest);
    Ok(out)
}

fn svg_colour(c: BackendColor) -> String {
    let (r, g, b) = c.rgb;
    format!("#{r:02X}{g:02X}{b:02X}")
}

impl<B: DrawingBackend> DrawingBackend for Typeset<'_, B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        let line = layout(text, style.size());
        Ok((line.width.ceil() as u32, line.height.ceil() as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let line = layout(text, style.size());
        let place = placer(&line, style, pos);
        if let Some(paths) = self.outlines.as_deref_mut() {
            paths.push(format!(
                "<path d=\"{}\" fill=\"{}\" opacity=\"{}\" aria-label=\"{}\"/>",
                outline_path(&line, &place),
                svg_colour(colour),
                colour.alpha,
                xml_attr(text)
            ));
            return self.inner.draw_text(text, style, pos);
        }
        let (w, h) = self.inner.get_size();
        let mut result = Ok(());
        for g in line.glyphs {
            let Some(og) = FONT.outline_glyph(g) else {
                continue;
            };
            let b = og.px_bounds();
            og.draw(|x, y, coverage| {
                // The pixel's centre, placed, names the canvas pixel (rotations are by
                // quarter turns, so pixels map to pixels).
                let c = place(point(b.min.x + x as f32 + 0.5, b.min.y + y as f32 + 0.5));
                let (cx, cy) = (c.x.floor() as i32, c.y.floor() as i32);
                if result.is_ok() && cx >= 0 && cy >= 0 && (cx as u32) < w && (cy as u32) < h {
                    let colour = BackendColor {
                        alpha: colour.alpha * f64::from(coverage.min(1.0)),
                        rgb: colour.rgb,
                    };
                    result = self.inner.draw_pixel((cx, cy), colour);
                }
            });
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_has_the_figures_characters() {
        for c in "Setting A: success % per LR × CL (mean 62.2 %) !Env 0123456789".chars() {
            assert!(FONT.glyph_id(c).0 != 0 || c == ' ', "no glyph for '{c}'");
        }
    }

    #[test]
    fn a_line_is_as_wide_as_its_advances_and_its_outline_fits_the_box() {
        let line = layout("Hello", 20.0);
        assert_eq!(line.glyphs.len(), 5);
        assert!(line.width > 30.0 && line.width < 80.0, "{}", line.width);
        let style = TextStyle::from(("sans-serif", 20).into_font());
        let d = outline_path(&line, placer(&line, &style, (100, 50)));
        let nums: Vec<f32> = d
            .split(|c: char| c.is_ascii_alphabetic() || c == ' ')
            .filter_map(|s| s.parse().ok())
            .collect();
        for p in nums.chunks(2) {
            assert!((99.0..=101.0 + line.width).contains(&p[0]), "x {}", p[0]);
            assert!((50.0..=50.0 + line.height).contains(&p[1]), "y {}", p[1]);
        }
        assert_eq!(
            d.matches('M').count(),
            7,
            "H, e and o of two contours each, l, l: {d}"
        );
    }

    #[test]
    fn outlines_replace_text_elements_one_for_one() {
        let svg = "<svg><text x=\"1\">a</text><rect/><text x=\"2\">b</text></svg>";
        let paths = ["<path d=\"A\"/>".to_string(), "<path d=\"B\"/>".to_string()];
        assert_eq!(
            outline_svg(svg, &paths).unwrap(),
            "<svg><path d=\"A\"/><rect/><path d=\"B\"/></svg>"
        );
        assert!(outline_svg(svg, &paths[..1]).is_err());
        assert!(outline_svg(svg, &[paths[0].clone(), paths[1].clone(), paths[1].clone()]).is_err());
    }
}
