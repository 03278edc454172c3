//! Layout against the font's own metrics, read here from its tables by hand.

use super::*;
use lucent_scene::{Text, TextAlign};

/// `(units per em, number of horizontal metrics, the first advance)` of a TrueType
/// font, read from its `head`, `hhea` and `hmtx` tables without a font library. The
/// first advance is every glyph's in a monospaced font (Fira Mono: checked below).
fn metrics(font: &[u8]) -> (u16, u16, u16) {
    let u16_at = |at: usize| u16::from_be_bytes([font[at], font[at + 1]]);
    let u32_at =
        |at: usize| u32::from_be_bytes([font[at], font[at + 1], font[at + 2], font[at + 3]]);
    let tables = u16_at(4) as usize;
    let find = |tag: &[u8; 4]| {
        (0..tables)
            .map(|i| 12 + 16 * i)
            .find(|&at| &font[at..at + 4] == tag)
            .map(|at| u32_at(at + 8) as usize)
            .unwrap()
    };
    let units_per_em = u16_at(find(b"head") + 18);
    let metrics_count = u16_at(find(b"hhea") + 34);
    let hmtx = find(b"hmtx");
    let advance = u16_at(hmtx);
    // Every glyph that advances at all advances by the first width (monospaced).
    let widths: std::collections::BTreeSet<u16> = (0..metrics_count as usize)
        .map(|k| u16_at(hmtx + 4 * k))
        .filter(|&w| w != 0)
        .collect();
    assert_eq!(
        widths.into_iter().collect::<Vec<_>>(),
        vec![advance],
        "not monospaced"
    );
    (units_per_em, metrics_count, advance)
}

fn engine() -> TextEngine {
    TextEngine::new(&Fonts::default()).unwrap()
}

#[test]
fn pens_advance_by_the_fonts_own_advance_and_lines_by_the_line_height() {
    let font = include_bytes!("../fonts/FiraMono-Medium.ttf");
    let (units_per_em, count, advance) = metrics(font);
    // Fira Mono: every glyph advances by the same width (one metric or all equal).
    assert!(count >= 1, "no horizontal metrics");
    let step = 20.0 * advance as f32 / units_per_em as f32;
    let text = Text {
        text: "ab\ncde".to_owned(),
        size: 20.0,
        ..Text::default()
    };
    let layout = engine().layout(&text).unwrap();
    assert_eq!(layout.lines, 2);
    let pens: Vec<(usize, i32, i32)> = layout
        .glyphs
        .iter()
        .map(|g| (g.line, g.pen.0, g.pen.1))
        .collect();
    let baseline = |line: usize| pens.iter().find(|p| p.0 == line).unwrap().2;
    for (i, &(line, x, y)) in pens.iter().enumerate() {
        let column = if line == 0 { i } else { i - 2 };
        assert_eq!(
            x,
            (column as f32 * step).round() as i32,
            "glyph {i}: {pens:?}"
        );
        assert_eq!(y, baseline(line));
    }
    // Baselines one line height (1.2 × 20 px) apart.
    assert_eq!(baseline(1) - baseline(0), 24);
    assert!((layout.width - 3.0 * step).abs() < 1e-3, "{}", layout.width);
    assert!((layout.height - 48.0).abs() < 1e-3);
}

#[test]
fn words_wrap_at_the_width_and_lines_align_in_the_box() {
    let font = include_bytes!("../fonts/FiraMono-Medium.ttf");
    let (units_per_em, _, advance) = metrics(font);
    let step = 20.0 * advance as f32 / units_per_em as f32;
    // Nine and a half glyphs wide: "aaaa bbbb" (nine) fits, "cccc" goes to line 2.
    let width = 9.5 * step;
    for (align, start) in [
        (TextAlign::Left, 0.0),
        (TextAlign::Right, width - 4.0 * step),
        (TextAlign::Center, (width - 4.0 * step) / 2.0),
    ] {
        let text = Text {
            text: "aaaa bbbb cccc".to_owned(),
            size: 20.0,
            align,
            wrap_width: Some(width),
            ..Text::default()
        };
        let layout = engine().layout(&text).unwrap();
        assert_eq!(layout.lines, 2, "{align:?}");
        let second: Vec<i32> = layout
            .glyphs
            .iter()
            .filter(|g| g.line == 1)
            .map(|g| g.pen.0)
            .collect();
        let want: Vec<i32> = (0..4)
            .map(|k| (start + k as f32 * step).round() as i32)
            .collect();
        // Whole pixels by hand (12 px steps): no rounding to allow for.
        assert_eq!(second, want, "{align:?}: by hand");
    }
}

#[test]
fn a_glyph_has_a_bitmap_a_space_has_none_and_a_missing_font_is_an_error() {
    let mut engine = engine();
    let layout = engine.layout(&Text::new("a b")).unwrap();
    assert_eq!(layout.glyphs.len(), 2, "the space draws nothing");
    let bitmap = engine.bitmap(layout.glyphs[0].key).unwrap();
    assert_eq!(
        bitmap.coverage.len(),
        (bitmap.width * bitmap.height) as usize
    );
    assert!(bitmap.coverage.contains(&255) && bitmap.coverage.contains(&0));
    let mut missing = Text::new("x");
    missing.font = lucent_scene::FontHandle(7);
    assert_eq!(engine.layout(&missing), Err(FontError::Missing(7, 1)));
}
