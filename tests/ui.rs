//! The screen-space layer (SPEC §10): a glyph's pixels are its bitmap's coverage, text
//! and rectangles over a 3D frame match the reference, anchors hold across a resize, a
//! static layer uploads nothing and a changed character at most its glyph (GPU, both
//! backends).

use crate::support::accuracy::check_against_reference;
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::world::World;
use glam::{IVec2, Vec2, Vec4};
use lucent_render::Renderer;
use lucent_scene::{Anchor, ScreenPosition, Text, TextAlign, UiRect};
use lucent_text::{Fonts, TextEngine};

/// A camera over nothing, cleared to black (linear output).
fn empty_stage() -> World {
    world(
        "Scene(
          camera: (position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0)),
          entities: [],
        )",
    )
}

#[test]
fn a_glyphs_pixels_are_its_bitmaps_coverage() {
    // White text at full alpha over black: Blend leaves coverage/255 in every channel,
    // which the 8-bit target stores as the coverage byte itself.
    let text = Text::new("Ag&").with_size(40.0);
    let position = ScreenPosition::new(Anchor::TopLeft, Vec2::new(7.0, 5.0));
    let mut engine = TextEngine::new(&Fonts::default()).unwrap();
    let layout = engine.layout(&text).unwrap();
    let origin = position.place(
        Vec2::new(layout.width, layout.height),
        Vec2::new(96.0, 64.0),
    );
    assert_eq!(origin, IVec2::new(7, 5));
    for backend in backends() {
        let mut w = empty_stage();
        w.spawn((text.clone(), position));
        let image = strict(gpu(backend)).render(&mut w, 96, 64).unwrap();
        // Each pixel's non-zero coverages, glyph by glyph (boxes may overlap by a
        // bearing: such pixels blend twice and are left out).
        let mut coverage: std::collections::HashMap<(i32, i32), Vec<u8>> = Default::default();
        for glyph in &layout.glyphs {
            let bitmap = engine.bitmap(glyph.key).unwrap();
            for y in 0..bitmap.height as i32 {
                for x in 0..bitmap.width as i32 {
                    let c = bitmap.coverage[(y as u32 * bitmap.width + x as u32) as usize];
                    if c > 0 {
                        let at = origin + IVec2::new(glyph.x + x, glyph.y + y);
                        coverage.entry((at.x, at.y)).or_default().push(c);
                    }
                }
            }
        }
        let mut checked = 0;
        for (x, y, pixel) in image.enumerate_pixels() {
            let got = pixel.0;
            match coverage.get(&(x as i32, y as i32)).map(Vec::as_slice) {
                None => assert_eq!(
                    got[..3],
                    [0, 0, 0],
                    "{}: ({x}, {y}) lies off every glyph",
                    backend.name()
                ),
                Some([want]) => {
                    assert!(
                        got[0] == *want && got[1] == *want && got[2] == *want,
                        "{}: pixel ({x}, {y}) is {got:?}, the bitmap says {want}",
                        backend.name()
                    );
                    checked += 1;
                }
                Some(_) => {}
            }
        }
        assert!(checked > 300, "{checked} glyph pixels checked");
    }
}

/// The showcase with the HUD of [`spawn_hud`] over it.
fn hud() -> World {
    let mut w = world(lucent_scene::showcase::SHOWCASE_RON);
    spawn_hud(&mut w);
    w
}

/// A score line, a translucent panel under a centred title, a health bar and wrapped
/// right-aligned text.
fn spawn_hud(w: &mut World) {
    w.spawn((
        UiRect {
            size: Vec2::new(150.0, 36.0),
            color: Vec4::new(0.05, 0.05, 0.2, 0.6),
        },
        ScreenPosition {
            z: -1,
            ..ScreenPosition::new(Anchor::Top, Vec2::new(0.0, 6.0))
        },
    ));
    w.spawn((
        Text {
            align: TextAlign::Center,
            ..Text::new("LUCENT\nlevel 1")
                .with_size(14.0)
                .with_color(Vec4::new(1.0, 0.9, 0.3, 1.0))
        },
        ScreenPosition::new(Anchor::Top, Vec2::new(0.0, 8.0)),
    ));
    w.spawn((
        Text::new("Score 1280").with_size(16.0),
        ScreenPosition::new(Anchor::TopLeft, Vec2::new(6.0, 6.0)),
    ));
    w.spawn((
        UiRect {
            size: Vec2::new(60.5, 7.0),
            color: Vec4::new(0.9, 0.1, 0.1, 0.85),
        },
        ScreenPosition::new(Anchor::BottomLeft, Vec2::new(8.0, -8.0)),
    ));
    w.spawn((
        Text {
            align: TextAlign::Right,
            wrap_width: Some(90.0),
            ..Text::new("lives 3 of 5, keep going")
                .with_size(12.0)
                .with_color(Vec4::new(0.6, 1.0, 0.7, 0.8))
        },
        ScreenPosition::new(Anchor::BottomRight, Vec2::new(-6.0, -6.0)),
    ));
}

#[test]
fn text_and_rectangles_over_a_3d_frame_match_the_reference() {
    let reports = check_against_reference("ui-hud", hud, 256, 192);
    for report in reports {
        assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
    }
}

#[test]
fn a_bottom_right_rectangle_keeps_its_distance_from_the_corner_when_the_window_grows() {
    let lit_box = |image: &image::RgbaImage| {
        let (mut max_x, mut max_y) = (0, 0);
        for (x, y, p) in image.enumerate_pixels() {
            if p.0[0] > 0 {
                (max_x, max_y) = (max_x.max(x), max_y.max(y));
            }
        }
        (image.width() - max_x, image.height() - max_y)
    };
    for backend in backends() {
        let mut gaps = Vec::new();
        let mut renderer = strict(gpu(backend));
        let mut w = empty_stage();
        w.spawn((
            UiRect {
                size: Vec2::new(20.0, 10.0),
                color: Vec4::ONE,
            },
            ScreenPosition::new(Anchor::BottomRight, Vec2::new(-9.0, -4.0)),
        ));
        for (width, height) in [(96, 64), (160, 120)] {
            let image = renderer.render(&mut w, width, height).unwrap();
            gaps.push(lit_box(&image));
        }
        // The rectangle's last column is 9 + 1 from the right, its last row 4 + 1 up.
        assert_eq!(gaps, vec![(10, 5), (10, 5)], "{}", backend.name());
    }
}

#[test]
fn a_static_layer_uploads_nothing_and_a_changed_character_at_most_its_glyph() {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut w = empty_stage();
        let score = w
            .spawn((
                Text::new("Score 19"),
                ScreenPosition::new(Anchor::TopLeft, Vec2::new(4.0, 4.0)),
            ))
            .id();
        renderer.render(&mut w, 128, 48).unwrap();
        let first = Renderer::stats(&w).clone();
        // S, c, o, r, e, 1, 9 (the space draws nothing).
        assert_eq!(first.ui_glyphs_uploaded, 7, "{}", backend.name());
        assert_eq!(first.ui_quads, 7);
        assert!(first.passes_run.contains(&"ui"));
        renderer.render(&mut w, 128, 48).unwrap();
        let still = Renderer::stats(&w).clone();
        assert_eq!(still.ui_glyphs_uploaded, 0);
        assert_eq!(
            still.bytes_uploaded,
            0,
            "{}: a static frame uploads nothing",
            backend.name()
        );
        // One character changes: its glyph (new) and its one quad's vertices (6 × 40
        // bytes), not the rest of the string's.
        w.get_mut::<Text>(score).unwrap().text = "Score 18".to_owned();
        renderer.render(&mut w, 128, 48).unwrap();
        let changed = Renderer::stats(&w).clone();
        assert_eq!(changed.ui_glyphs_uploaded, 1, "{}", backend.name());
        assert_eq!(
            changed.ui_vertex_bytes_uploaded,
            6 * 40,
            "{}",
            backend.name()
        );
        // Exactly: the quad and the new glyph's bitmap.
        let mut engine = TextEngine::new(&Fonts::default()).unwrap();
        let layout = engine.layout(&Text::new("Score 18")).unwrap();
        let eight = engine.bitmap(layout.glyphs[6].key).unwrap();
        assert_eq!(
            changed.bytes_uploaded,
            6 * 40 + eight.coverage.len() as u64,
            "{}",
            backend.name()
        );
        // A longer string: the quads from the change on.
        w.get_mut::<Text>(score).unwrap().text = "Score 188".to_owned();
        renderer.render(&mut w, 128, 48).unwrap();
        assert_eq!(Renderer::stats(&w).ui_vertex_bytes_uploaded, 6 * 40);
        // Back to a digit the atlas holds: nothing new.
        w.get_mut::<Text>(score).unwrap().text = "Score 91".to_owned();
        renderer.render(&mut w, 128, 48).unwrap();
        assert_eq!(Renderer::stats(&w).ui_glyphs_uploaded, 0);
    }
}

#[test]
fn the_layer_alone_matches_the_reference_to_a_level_or_two_in_every_output_and_with_msaa() {
    // Over a plain clear colour the reference's compositing is the whole image: every
    // pixel within 2/255 and all but 0.2 % within 1/255 (measured on Mesa: 17–22 of the
    // 24 000 pixels 2/255 off), in a linear and an sRGB target, single-sampled and
    // multisampled (the layer draws after the resolve).
    for (output, msaa) in [
        (lucent_scene::OutputEncoding::Linear, 1),
        (lucent_scene::OutputEncoding::Srgb, 1),
        (lucent_scene::OutputEncoding::Linear, 4),
    ] {
        let make = || {
            let mut w = World::new();
            w.insert_resource(lucent_scene::ClearColor(Vec4::new(0.2, 0.3, 0.4, 1.0)));
            w.spawn(lucent_scene::Camera {
                output,
                msaa,
                ..lucent_scene::Camera::default()
            });
            spawn_hud(&mut w);
            w
        };
        let rule = lucent_reference::LodRule::Log2;
        let expected = if msaa == 4 {
            lucent_reference::render_msaa4(&make(), 200, 120, rule).unwrap()
        } else {
            lucent_reference::render(&make(), 200, 120).unwrap()
        };
        for backend in backends() {
            let actual = strict(gpu(backend)).render(&mut make(), 200, 120).unwrap();
            let diff = lucent_cli::diff::pixel_differences(&expected.rgba, &actual);
            let worst = diff.iter().copied().max().unwrap();
            let off_by_two = diff.iter().filter(|d| **d > 1).count();
            eprintln!(
                "{output:?} msaa {msaa} on {}: worst {worst}/255, {off_by_two} pixels over 1/255",
                backend.name()
            );
            assert!(
                worst <= 2 && off_by_two * 500 <= diff.len(),
                "{output:?} msaa {msaa} on {}: worst {worst}/255, {off_by_two} pixels over 1/255",
                backend.name()
            );
        }
    }
}

#[test]
fn hidden_elements_are_not_drawn_and_a_broken_one_is_left_out_unless_strict() {
    for backend in backends() {
        let mut w = empty_stage();
        w.spawn((
            UiRect {
                size: Vec2::new(30.0, 20.0),
                color: Vec4::ONE,
            },
            ScreenPosition::new(Anchor::TopLeft, Vec2::new(2.0, 2.0)),
            lucent_scene::Visibility::Hidden,
        ));
        let parent = w.spawn(lucent_scene::Visibility::Hidden).id();
        w.spawn((
            Text::new("hidden"),
            ScreenPosition::new(Anchor::Center, Vec2::ZERO),
            lucent_scene::ChildOf(parent),
        ));
        let image = strict(gpu(backend)).render(&mut w, 96, 64).unwrap();
        assert!(
            image.pixels().all(|p| p.0[..3] == [0, 0, 0]),
            "{}: something hidden was drawn",
            backend.name()
        );
        let reference = lucent_reference::render(&w, 96, 64).unwrap();
        assert!(reference.rgba.pixels().all(|p| p.0[..3] == [0, 0, 0]));
        // A text with a NaN colour beside a good one.
        let bad = w
            .spawn((
                Text::new("bad").with_color(Vec4::new(f32::NAN, 0.0, 0.0, 1.0)),
                ScreenPosition::new(Anchor::TopLeft, Vec2::ZERO),
                bevy_ecs::name::Name::new("bad label"),
            ))
            .id();
        w.spawn((
            UiRect {
                size: Vec2::new(10.0, 10.0),
                color: Vec4::ONE,
            },
            ScreenPosition::new(Anchor::BottomRight, Vec2::ZERO),
        ));
        let err = strict(gpu(backend)).render(&mut w, 96, 64).unwrap_err();
        assert!(err.to_string().contains("bad label"), "{err}");
        let mut forgiving = Renderer::new(gpu(backend));
        let image = forgiving.render(&mut w, 96, 64).unwrap();
        let skipped = &Renderer::stats(&w).skipped;
        assert!(
            skipped
                .iter()
                .any(|s| s.entity.contains("bad label") && s.reason.contains("colour")),
            "{skipped:?}"
        );
        assert_eq!(
            image.get_pixel(95, 63).0[..3],
            [255, 255, 255],
            "the good rectangle is drawn"
        );
        assert!(
            lucent_reference::render(&w, 96, 64).is_err(),
            "the reference refuses it"
        );
        w.despawn(bad);
        // A text past the size limit (its glyphs would not fit the atlas): left out
        // too, not the frame's end.
        w.spawn((
            Text::new("W").with_size(600.0),
            ScreenPosition::new(Anchor::TopLeft, Vec2::ZERO),
        ));
        forgiving.render(&mut w, 96, 64).unwrap();
        let skipped = &Renderer::stats(&w).skipped;
        assert!(
            skipped.iter().any(|s| s.reason.contains("text size 600")),
            "{skipped:?}"
        );
    }
}

#[test]
fn a_screenshot_writes_the_next_frame_whole_or_not_at_all() {
    use lucent::app::App;
    let dir = crate::support::output_dir("ui-screenshot");
    for backend in backends() {
        let mut app = App::new();
        app.set_size(64, 48).unwrap();
        app.set_backend(backend);
        app.world_mut().spawn(lucent_scene::Camera::default());
        app.world_mut().spawn((
            Text::new("shot").with_size(14.0),
            ScreenPosition::new(Anchor::Center, Vec2::ZERO),
        ));
        let shot = dir.join(format!("{}.png", backend.name()));
        let _ = std::fs::remove_file(&shot);
        app.step(0.0).unwrap();
        assert!(
            !shot.exists() && app.last_screenshot().is_none(),
            "no request, no file"
        );
        app.screenshot(&shot);
        app.step(1.0 / 60.0).unwrap();
        assert_eq!(app.last_screenshot(), Some(&Ok(shot.clone())));
        let written = image::open(&shot).unwrap().to_rgba8();
        assert_eq!(
            written,
            app.read_image().unwrap(),
            "{}: the frame drawn",
            backend.name()
        );
        assert!(written.pixels().any(|p| p.0[0] > 0), "the text is in it");
        // Once: the next frame writes nothing.
        std::fs::remove_file(&shot).unwrap();
        app.step(1.0 / 60.0).unwrap();
        assert!(!shot.exists());
        // A folder that does not exist: an error, and no file.
        let bad = dir.join("no such folder").join("x.png");
        app.screenshot(&bad);
        app.step(1.0 / 60.0).unwrap();
        assert!(
            matches!(app.last_screenshot(), Some(Err(_))),
            "{:?}",
            app.last_screenshot()
        );
        assert!(!bad.exists());
    }
}
