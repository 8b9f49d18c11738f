//! Drawing on an [`RgbImage`]: text in the pixel font (straight and turned
//! up), filled rectangles, thick lines, and "nice" axis ticks.

use super::font;
use crate::image::RgbImage;

/// Width in pixels of `text` drawn at `scale` (characters advance 6 font
/// pixels; no trailing gap).
pub fn text_width(text: &str, scale: u32) -> u32 {
    let n = text.chars().count() as u32;
    (6 * n).saturating_sub(1) * scale
}

/// Draw `text` with its top-left corner at `(x, y)`, each font pixel a
/// `scale` x `scale` square (capitals are `7 * scale` pixels tall; g, p, q,
/// y reach `2 * scale` lower); parts outside the image are dropped.
pub fn draw_text(image: &mut RgbImage, x: i64, y: i64, text: &str, scale: u32, color: [u8; 3]) {
    let s = i64::from(scale.max(1));
    for (k, c) in text.chars().enumerate() {
        let gx = x + 6 * s * k as i64;
        let drop = i64::from(font::descent(c));
        for (row, bits) in font::glyph(c).iter().enumerate() {
            for col in 0..font::GLYPH_W {
                if bits >> (font::GLYPH_W - 1 - col) & 1 == 1 {
                    let px = gx + s * i64::from(col);
                    let py = y + s * (row as i64 + drop);
                    fill_rect(image, px, py, px + s, py + s, color);
                }
            }
        }
    }
}

/// Draw `text` turned a quarter turn counter-clockwise (reading bottom to
/// top), its baseline side at the left: the first character's lower-left
/// corner is at `(x, y)`.
pub(super) fn draw_text_up(
    image: &mut RgbImage,
    x: i64,
    y: i64,
    text: &str,
    scale: u32,
    color: [u8; 3],
) {
    let s = i64::from(scale.max(1));
    for (k, c) in text.chars().enumerate() {
        let along = 6 * s * k as i64;
        let drop = i64::from(font::descent(c));
        for (row, bits) in font::glyph(c).iter().enumerate() {
            for col in 0..font::GLYPH_W {
                if bits >> (font::GLYPH_W - 1 - col) & 1 == 1 {
                    // Glyph (col, row) -> image (row, -col): a rotation by +90 degrees.
                    let px = x + s * (row as i64 + drop);
                    let py = y - along - s * (i64::from(col) + 1);
                    fill_rect(image, px, py, px + s, py + s, color);
                }
            }
        }
    }
}

/// Fill the pixels `x0..x1` x `y0..y1`, clipped to the image.
pub(super) fn fill_rect(image: &mut RgbImage, x0: i64, y0: i64, x1: i64, y1: i64, color: [u8; 3]) {
    let (w, h) = (i64::from(image.width()), i64::from(image.height()));
    for y in y0.max(0)..y1.min(h) {
        for x in x0.max(0)..x1.min(w) {
            image.put(x as u32, y as u32, color);
        }
    }
}

/// A straight line `width` pixels thick from `a` to `b` (both ends drawn).
pub(super) fn draw_line(
    image: &mut RgbImage,
    a: (i64, i64),
    b: (i64, i64),
    width: i64,
    color: [u8; 3],
) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let steps = dx.abs().max(dy.abs()).max(1);
    let lo = (width - 1) / 2;
    for i in 0..=steps {
        let x = a.0 + (dx * i + steps / 2 * dx.signum()) / steps;
        let y = a.1 + (dy * i + steps / 2 * dy.signum()) / steps;
        fill_rect(image, x - lo, y - lo, x - lo + width, y - lo + width, color);
    }
}

/// A "nice" tick spacing (1, 2 or 5 times a power of ten) giving about
/// `target` intervals over `[0, range]`.
pub(super) fn tick_step(range: f64, target: usize) -> f64 {
    let raw = range / target.max(1) as f64;
    if !(raw > 0.0 && raw.is_finite()) {
        return 1.0;
    }
    let magnitude = 10f64.powf(raw.log10().floor());
    let normalized = raw / magnitude;
    let factor = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|&f| f >= normalized - 1e-9)
        .unwrap_or(10.0);
    factor * magnitude
}

/// The multiples of [`tick_step`] in `[lo, hi]`.
pub(super) fn ticks(lo: f64, hi: f64, target: usize) -> Vec<f64> {
    let step = tick_step(hi - lo, target);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// A tick value with as many decimals as the step needs.
pub(super) fn format_tick(value: f64, step: f64) -> String {
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{BACKGROUND, INK};

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(ticks(0.0, 25.0, 6), vec![0.0, 5.0, 10.0, 15.0, 20.0, 25.0]);
        let y = ticks(0.0, 1.0, 5);
        assert_eq!(y.len(), 6);
        assert!((y[5] - 1.0).abs() < 1e-12);
        assert_eq!(format_tick(y[1], 0.2), "0.2");
        assert_eq!(format_tick(10.0, 2.0), "10");
        assert_eq!(format_tick(-0.0, 0.5), "0.0");
        assert_eq!(tick_step(0.3, 5), 0.1);
        assert_eq!(tick_step(0.2, 4), 0.05);
        assert_eq!(format_tick(0.05, 0.05), "0.05");
    }

    #[test]
    fn text_is_drawn_where_asked_and_as_wide_as_measured() {
        let mut image = RgbImage::filled(100, 30, BACKGROUND);
        draw_text(&mut image, 10, 5, "AbH", 2, INK);
        let inked: Vec<(u32, u32)> = (0..30)
            .flat_map(|y| (0..100).map(move |x| (x, y)))
            .filter(|&(x, y)| image.get(x, y) == Some(INK))
            .collect();
        assert!(!inked.is_empty());
        let (min_x, max_x) = (
            inked.iter().map(|p| p.0).min().unwrap(),
            inked.iter().map(|p| p.0).max().unwrap(),
        );
        let (min_y, max_y) = (
            inked.iter().map(|p| p.1).min().unwrap(),
            inked.iter().map(|p| p.1).max().unwrap(),
        );
        assert_eq!((min_x, min_y), (10, 5));
        assert_eq!(max_x + 1, 10 + text_width("AbH", 2));
        assert_eq!(max_y + 1, 5 + 14);
        // Turned text: as tall as the straight text is wide, ending above (x, y).
        let mut up = RgbImage::filled(30, 100, BACKGROUND);
        draw_text_up(&mut up, 5, 90, "AbH", 2, INK);
        let rows: Vec<u32> = (0..100)
            .filter(|&y| (0..30).any(|x| up.get(x, y) == Some(INK)))
            .collect();
        assert_eq!(rows.last().unwrap() - rows[0] + 1, text_width("AbH", 2));
        assert_eq!(*rows.last().unwrap(), 89);
    }
}
