//! A [`Plot`] as SVG text or PNG bytes: the canvas sizes, the compiled-in font and the backends
//! that set the text.

use super::draw::{draw, Drawn};
use super::plot::Plot;
use super::text::{self, FontBackend, FAMILY};
use plotters::prelude::*;
use std::cell::RefCell;
use std::rc::Rc;

/// Figure width and height of the SVG (px).
pub const SIZE: (u32, u32) = (960, 540);

/// The PNG is drawn this many times larger than the SVG (1920 x 1080).
pub const PNG_SCALE: u32 = 2;

/// Register the compiled-in font with plotters (once), under "sans-serif" and the family
/// the figures name: plotters measures some text through it.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; a failure would show as missing figures, not a crash.
        for family in ["sans-serif", FAMILY] {
            let _ = plotters::style::register_font(family, FontStyle::Normal, text::FONT_BYTES);
        }
    });
}

/// The plot as SVG text ([`SIZE`]).
pub fn render_svg(plot: &Plot) -> Result<String, String> {
    register_font();
    let mut s = String::new();
    {
        let backend = FontBackend::new(SVGBackend::with_string(&mut s, SIZE), false, None);
        let root = backend.into_drawing_area();
        guarded(|| draw(&root, plot, 1.0).map(|_| ()))?;
        root.present().map_err(|e| format!("drawing failed: {e}"))?;
    }
    Ok(s)
}

/// The plot as PNG bytes (8-bit RGB, [`SIZE`] times [`PNG_SCALE`]).
pub fn render_png(plot: &Plot) -> Result<Vec<u8>, String> {
    render_png_with(plot, None).map(|(png, _)| png)
}

/// The PNG, and with `texts` every string drawn (to check glyphs); also what went where.
pub fn render_png_with(
    plot: &Plot,
    texts: Option<Rc<RefCell<Vec<String>>>>,
) -> Result<(Vec<u8>, Drawn), String> {
    register_font();
    let (w, h) = (SIZE.0 * PNG_SCALE, SIZE.1 * PNG_SCALE);
    let mut pixels = vec![255u8; (w * h * 3) as usize];
    let drawn;
    {
        let backend = FontBackend::new(BitMapBackend::with_buffer(&mut pixels, (w, h)), true, texts);
        let root = backend.into_drawing_area();
        drawn = guarded(|| draw(&root, plot, f64::from(PNG_SCALE)))?;
        root.present().map_err(|e| format!("drawing failed: {e}"))?;
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // fdeflate's PNG-tuned mode: the default (Balanced) spent half of `maglev run` in
        // deflate for 2x figures; flat-coloured plots compress about as well either way.
        enc.set_compression(png::Compression::Fast);
        let mut writer = enc
            .write_header()
            .map_err(|e| format!("PNG encoding failed: {e}"))?;
        writer
            .write_image_data(&pixels)
            .map_err(|e| format!("PNG encoding failed: {e}"))?;
    }
    Ok((out, drawn))
}

/// Runs a drawing step, turning a panic inside the plotting library into an error message.
fn guarded<T>(f: impl FnOnce() -> Result<T, String>) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|_| Err("the plotting library failed on this data".to_string()))
}
