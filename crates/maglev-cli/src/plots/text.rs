//! Text of the figures. Plotters' own bitmap text (its `ab_glyph` path) places every glyph
//! at the pen position truncated to a whole pixel and drops the glyph's left side bearing,
//! so letters drift by one or two pixels each ("tim e ( s)"). [`FontBackend`] wraps a
//! drawing backend and, for bitmaps, draws text itself with `ab_glyph`: each glyph at its
//! exact (sub-pixel) pen position with kerning, as the font lays it out. For every backend
//! it measures text with the same metrics, so the layout (legend boxes, label areas) is the
//! one drawn.
//!
//! Sizes follow plotters' convention: a font "size" `s` is drawn with an em of `s / 1.24`
//! pixels, which is what its SVG backend writes as `font-size`.

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Font family written into the SVG figures: the font the PNGs are drawn with, then the
/// viewer's sans-serif.
pub const FAMILY: &str = "DejaVu Sans, sans-serif";

/// The compiled-in font.
pub(crate) fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).expect("the bundled font parses"))
}

/// Pixels per em of a plotters font size.
pub(crate) fn em(size: f64) -> f32 {
    (size / 1.24) as f32
}

/// The `ab_glyph` scale that gives an em of `em` pixels.
fn px_scale(em: f32) -> PxScale {
    let f = font();
    let upem = f.units_per_em().unwrap_or(2048.0);
    PxScale::from(em * f.height_unscaled() / upem)
}

/// One line of text laid out: glyphs with their pen positions (px from the start) and the
/// advance width.
pub(crate) struct Line {
    /// Glyph and pen x.
    pub glyphs: Vec<(GlyphId, f32)>,
    /// Total advance (px).
    pub width: f32,
    /// Scale used.
    pub scale: PxScale,
}

/// Lays `text` out at plotters font size `size`: advances and kerning of the font.
pub(crate) fn layout(text: &str, size: f64) -> Line {
    let f = font();
    let scale = px_scale(em(size));
    let sf = f.as_scaled(scale);
    let mut pen = 0f32;
    let mut prev: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            pen += sf.kern(p, id);
        }
        glyphs.push((id, pen));
        pen += sf.h_advance(id);
        prev = Some(id);
    }
    Line {
        glyphs,
        width: pen,
        scale,
    }
}

/// Width of `text` at plotters font size `size` (px).
pub fn text_width(text: &str, size: f64) -> f64 {
    f64::from(layout(text, size).width)
}

/// Characters of `text` the font has no glyph for (drawn as an empty box), whitespace
/// aside.
pub fn missing_glyphs(text: &str) -> Vec<char> {
    let f = font();
    text.chars()
        .filter(|c| !c.is_whitespace() && f.glyph_id(*c).0 == 0)
        .collect()
}

/// Baseline below the anchor (px) for a vertical anchor, as the SVG backend places text
/// (`dy` 0.76em at the top, 0.5ex centred, -0.5ex at the bottom).
fn baseline(v: VPos, em: f32) -> f32 {
    let f = font();
    let upem = f.units_per_em().unwrap_or(2048.0);
    let ex = f
        .outline(f.glyph_id('x'))
        .map_or(0.55 * em, |o| (o.bounds.max.y - o.bounds.min.y).abs() / upem * em);
    match v {
        VPos::Top => 0.76 * em,
        VPos::Center => 0.5 * ex,
        VPos::Bottom => -0.5 * ex,
    }
}

/// A backend whose text is measured with the bundled font's metrics and, when `raster` is
/// set (bitmaps), drawn glyph by glyph at the font's positions. Every string drawn is
/// recorded in `texts` when given (tests check them for missing glyphs).
pub struct FontBackend<B> {
    inner: B,
    raster: bool,
    texts: Option<Rc<RefCell<Vec<String>>>>,
}

impl<B> FontBackend<B> {
    /// Wraps `inner`; `raster` draws the text here (for bitmap backends).
    pub fn new(inner: B, raster: bool, texts: Option<Rc<RefCell<Vec<String>>>>) -> Self {
        Self { inner, raster, texts }
    }
}

impl<B: DrawingBackend> DrawingBackend for FontBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let w = layout(text, style.size()).width.ceil().max(0.0) as u32;
        Ok((w, em(style.size()).ceil() as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if let Some(t) = &self.texts {
            t.borrow_mut().push(text.to_string());
        }
        if !self.raster {
            return self.inner.draw_text(text, style, pos);
        }
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let line = layout(text, style.size());
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -line.width / 2.0,
            HPos::Right => -line.width,
        };
        let base = baseline(anchor.v_pos, em(style.size()));
        let trans = style.transform();
        let (w, h) = self.inner.get_size();
        let f = font();
        let mut px: Vec<(i32, i32, f32)> = Vec::new();
        for &(id, x) in &line.glyphs {
            let glyph = id.with_scale_and_position(line.scale, point(dx + x, base));
            let Some(outline) = f.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            let (bx, by) = (b.min.x as i32, b.min.y as i32);
            px.clear();
            outline.draw(|gx, gy, c| {
                if c > 0.0 {
                    px.push((bx + gx as i32, by + gy as i32, c.min(1.0)));
                }
            });
            for &(x, y, c) in &px {
                let (x, y) = trans.transform(x, y);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    self.inner.draw_pixel((x, y), color.mix(f64::from(c)))?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// Renders `text` left-anchored at (x0, 10) on a white canvas, at plotters size `size`;
    /// returns the darkness (0 white .. 1 black) of each pixel, row-major.
    fn render(text: &str, size: f64, x0: i32) -> (Vec<f32>, usize) {
        let (w, h) = (text_width(text, size).ceil() as usize + 40, 60usize);
        let mut buf = vec![255u8; w * h * 3];
        {
            let bm = BitMapBackend::with_buffer(&mut buf, (w as u32, h as u32));
            let root = FontBackend::new(bm, true, None).into_drawing_area();
            root.draw(&Text::new(
                text.to_string(),
                (x0, 10),
                ("sans-serif", size).into_font().color(&BLACK),
            ))
            .unwrap();
            root.present().unwrap();
        }
        let dark = buf
            .chunks_exact(3)
            .map(|p| 1.0 - f32::from(p[0]) / 255.0)
            .collect();
        (dark, w)
    }

    /// Every glyph's ink lies where the font puts it: the left and right ink edges of each
    /// letter of "time (s)" are within 0.75 px of the outline's exact edges (pen position
    /// with kerning plus the glyph's own bounds). Plotters' text drifted 1-2 px per letter.
    #[test]
    fn glyphs_sit_at_the_fonts_positions() {
        for size in [34.0, 48.0] {
            let text = "time (s)";
            let x0 = 5;
            let (dark, w) = render(text, size, x0);
            let h = dark.len() / w;
            // Darkest pixel of each column, then runs of inked columns.
            let col: Vec<f32> = (0..w)
                .map(|x| (0..h).map(|y| dark[y * w + x]).fold(0.0, f32::max))
                .collect();
            let mut runs: Vec<(usize, usize)> = Vec::new();
            let mut start = None;
            for (x, &c) in col.iter().enumerate().chain(std::iter::once((w, &0.0))) {
                match (start, c > 0.02) {
                    (None, true) => start = Some(x),
                    (Some(s), false) => {
                        runs.push((s, x));
                        start = None;
                    }
                    _ => {}
                }
            }
            let line = layout(text, size);
            let f = font();
            let sf = f.as_scaled(line.scale);
            let k = sf.h_scale_factor();
            let expected: Vec<(f32, f32)> = text
                .chars()
                .zip(&line.glyphs)
                .filter(|(c, _)| !c.is_whitespace())
                .map(|(_, &(id, pen))| {
                    let b = f.outline(id).unwrap().bounds;
                    let x = x0 as f32 + pen;
                    (x + b.min.x * k, x + b.max.x * k)
                })
                .collect();
            assert_eq!(runs.len(), expected.len(), "size {size}: ink runs {runs:?}");
            for (&(a, b), &(ea, eb)) in runs.iter().zip(&expected) {
                // Sub-pixel edges: the outline covers the edge columns' darkest pixel by as
                // much as it reaches into them.
                let left = a as f32 + 1.0 - col[a];
                let right = (b - 1) as f32 + col[b - 1];
                assert!(
                    (left - ea).abs() <= 0.75 && (right - eb).abs() <= 0.75,
                    "size {size}: glyph ink {left:.2}..{right:.2}, font {ea:.2}..{eb:.2}"
                );
            }
        }
    }

    #[test]
    fn measured_width_is_the_drawn_width() {
        let text = "deflection, positive downward (mm)";
        let (dark, w) = render(text, 34.0, 0);
        let h = dark.len() / w;
        let last = (0..w)
            .rev()
            .find(|&x| (0..h).any(|y| dark[y * w + x] > 0.1))
            .unwrap();
        let width = text_width(text, 34.0);
        // The last ink is the closing parenthesis, just inside the advance.
        assert!(
            (last as f64) < width && (last as f64) > width - 6.0,
            "{last} vs {width}"
        );
    }

    #[test]
    fn missing_glyphs_are_reported() {
        assert!(missing_glyphs("air gap (mm), +-0.05 g, m/s2, f1L/1").is_empty());
        assert_eq!(missing_glyphs("a\u{4e2d}b"), vec!['\u{4e2d}']);
    }
}
