//! Order-independent transparency: `DepthPeeling` and `WeightedBlended` against the
//! lecture's worked example, the exact per-fragment answer and the reference's model of
//! each mode — on every required backend.

use crate::support::accuracy::{check_against_reference, check_exact};
use crate::support::{backends, channel_distance, gpu, render_each, world};
use crate::transparency::{quad, quads_scene};
use lucent_reference::{LodRule, render_exact};
use lucent_render::Renderer;

/// An X of two quads through the origin (turned ±30° about Y), red and blue, α = ½,
/// over black: two layers where they overlap, in opposite orders either side of the
/// intersection line.
fn crossed(mode: &str) -> String {
    format!(
        r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 3.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0),
                 transparency: {mode}),
        entities: [
          (mesh: Quad(width: 2.0, height: 2.0), transform: (rotation_degrees: (0.0, 30.0, 0.0)),
           material: (ambient: (1.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
          (mesh: Quad(width: 2.0, height: 2.0), transform: (rotation_degrees: (0.0, -30.0, 0.0)),
           material: (ambient: (0.0, 0.0, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
        ])"#
    )
}

#[test]
fn every_order_independent_mode_gives_the_lectures_answer() {
    // Opaque green under red with α = ¼: 0.25·red + 0.75·green = (64, 191, 0), in every
    // mode that is exact for one layer, whichever order the quads are spawned in.
    let green = quad(0.0, 0.0, (0.0, 1.0, 0.0), None);
    let red = quad(1.0, 0.0, (1.0, 0.0, 0.0), Some(0.25));
    for mode in [
        "DepthPeeling(layers: 1)",
        "DepthPeeling(layers: 4)",
        "WeightedBlended",
    ] {
        for quads in [green.clone() + &red, red.clone() + &green] {
            for (adapter, image) in render_each(&quads_scene(&quads, mode), 32, 32) {
                // Alpha: 0.25·0.25 + 0.75·1 = 0.8125 → 207.
                let p = image.get_pixel(16, 16).0;
                assert!(
                    channel_distance([p[0], p[1], p[2]], [64, 191, 0]) <= 1
                        && p[3].abs_diff(207) <= 1,
                    "{mode} on {adapter}: {p:?}"
                );
            }
        }
    }
}

#[test]
fn depth_peeling_with_enough_layers_equals_the_exact_answer_on_intersecting_quads() {
    let exact_image =
        render_exact(&world(&crossed("SortedBackToFront")), 64, 64, LodRule::Log2).unwrap();
    let exact = &exact_image.rgba;
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        for (layers, exact_expected) in [(2, true), (3, true), (1, false)] {
            let mut w = world(&crossed(&format!("DepthPeeling(layers: {layers})")));
            let image = renderer.render(&mut w, 64, 64).unwrap();
            let diff = lucent_cli::diff::compare(exact, &image).unwrap();
            let stats = Renderer::stats(&w);
            let dropped = stats.peel_overflow.expect("the count pass was read back");
            if exact_expected {
                // SPEC §5 against the exact answer, its edges exempt.
                check_exact(
                    &format!("peel-exact-{layers}-{}", backend.name()),
                    backend.name(),
                    &exact_image,
                    &image,
                );
                // (GL's query is conservative; llvmpipe's is exact.)
                assert!(!dropped, "{layers} layers: nothing behind the last layer");
            } else {
                // One layer drops the farther quad where they overlap: measurably wrong,
                // and reported.
                assert!(
                    diff.within_2 < 0.95,
                    "1 layer on {}: {diff}",
                    backend.name()
                );
                assert!(
                    dropped,
                    "1 layer on {}: overflow not reported",
                    backend.name()
                );
            }
            // K + 1 depth passes (the last one finds what is left), K colour passes.
            let peel_passes = stats
                .passes_run
                .iter()
                .filter(|p| p.starts_with("transparent: peel"))
                .count();
            assert_eq!(
                peel_passes,
                2 * layers as usize + 1,
                "{:?}",
                stats.passes_run
            );
        }
        // The per-entity sort is measurably wrong on the same scene.
        let mut w = world(&crossed("SortedBackToFront"));
        let sorted = renderer.render(&mut w, 64, 64).unwrap();
        let diff = lucent_cli::diff::compare(exact, &sorted).unwrap();
        assert!(
            diff.within_2 < 0.95,
            "sorting on {}: {diff}",
            backend.name()
        );
    }
    // GPU against the reference's model of peeling, including the dropped layer.
    for layers in [1, 2] {
        check_against_reference(
            &format!("peel-crossed-{layers}"),
            || world(&crossed(&format!("DepthPeeling(layers: {layers})"))),
            64,
            64,
        );
    }
}

#[test]
fn weighted_blended_is_exact_for_one_layer_and_its_error_is_bounded_for_several() {
    // One layer of each blend function the mode accumulates, over a lit opaque
    // background: the exact answer within SPEC §5.
    for alpha_mode in ["Blend", "Premultiplied"] {
        let scene = format!(
            r#"Scene(camera: (position: (0.0, 0.0, 4.0), transparency: WeightedBlended),
            lights: [Point(position: (2.0, 2.0, 3.0), intensity: (1.0, 1.0, 1.0))],
            entities: [
              (mesh: Cube(size: 1.5), transform: (rotation_degrees: (20.0, 30.0, 0.0)),
               material: (diffuse: (0.2, 0.6, 0.9))),
              (mesh: Quad(width: 1.2, height: 1.2), transform: (translation: (0.2, 0.1, 1.5)),
               material: (ambient: (0.9, 0.4, 0.1), diffuse: (0.3, 0.3, 0.3), alpha: 0.4, alpha_mode: {alpha_mode})),
            ])"#
        );
        let exact = render_exact(&world(&scene), 64, 64, LodRule::Log2).unwrap();
        for (adapter, image) in render_each(&scene, 64, 64) {
            check_exact(
                &format!("weighted-exact-{alpha_mode}"),
                &adapter,
                &exact,
                &image,
            );
        }
        check_against_reference(
            &format!("weighted-one-layer-{alpha_mode}"),
            || world(&scene),
            64,
            64,
        );
    }
    // Two intersecting layers: an average, not an order — off the exact answer where
    // they overlap, by a bounded amount (equal alphas and similar depths make it the
    // mean of the two orders: at most half the difference between them, 32/255 here,
    // plus one step of 8-bit rounding).
    let exact = render_exact(&world(&crossed("SortedBackToFront")), 64, 64, LodRule::Log2)
        .unwrap()
        .rgba;
    for (adapter, image) in render_each(&crossed("WeightedBlended"), 64, 64) {
        let diff = lucent_cli::diff::compare(&exact, &image).unwrap();
        let per_pixel = lucent_cli::diff::pixel_differences(&exact, &image);
        let mean = per_pixel.iter().map(|&d| d as f64).sum::<f64>() / per_pixel.len() as f64;
        eprintln!("WeightedBlended on crossed quads, {adapter}: {diff}; mean error {mean:.2}/255");
        assert!(diff.max_channel_diff <= 33, "{adapter}: {diff}");
        assert!(
            diff.within_2 < 0.999,
            "{adapter}: two layers cannot all be exact: {diff}"
        );
    }
    // And the GPU follows the reference's model of the mode within SPEC §5.
    check_against_reference(
        "weighted-crossed",
        || world(&crossed("WeightedBlended")),
        64,
        64,
    );
}

#[test]
fn bad_peel_layer_counts_are_scene_errors() {
    for layers in ["0", "17"] {
        let text = quads_scene(
            &quad(0.0, 0.0, (0.0, 1.0, 0.0), Some(0.5)),
            &format!("DepthPeeling(layers: {layers})"),
        );
        let err = lucent_scene::SceneFile::parse(&text, "peel.ron").unwrap_err();
        assert!(
            err.to_string()
                .contains("DepthPeeling layers must lie in 1..=16"),
            "{err}"
        );
    }
}

#[test]
fn every_blend_function_mixed_follows_the_reference_in_each_order_independent_mode() {
    // Blend, Premultiplied, Add and Multiply quads overlapping over an opaque one, in
    // both order-independent modes (weighted blending draws Add and Multiply after its
    // composite), against the reference's model of each; and a resize and a mode
    // switch between frames leave nothing stale.
    let quads = |mode: &str| {
        let pane = |x: f32, y: f32, z: f32, color: &str, alpha_mode: &str| {
            format!(
                "(mesh: Quad(width: 1.6, height: 1.6), transform: (translation: ({x}, {y}, {z})),
                  material: (ambient: {color}, diffuse: (0.0, 0.0, 0.0), alpha: 0.6, alpha_mode: {alpha_mode})),"
            )
        };
        let opaque = "(mesh: Quad(width: 4.0, height: 4.0), material: (ambient: (0.3, 0.5, 0.7), diffuse: (0.0, 0.0, 0.0))),";
        quads_scene(
            &format!(
                "{opaque}{}{}{}{}",
                pane(-0.4, 0.3, 0.5, "(0.9, 0.2, 0.1)", "Blend"),
                pane(0.4, 0.3, 1.0, "(0.3, 0.3, 0.1)", "Premultiplied"),
                pane(-0.4, -0.3, 1.5, "(0.2, 0.6, 0.2)", "Add"),
                pane(0.4, -0.3, 2.0, "(0.9, 0.8, 0.5)", "Multiply"),
            ),
            mode,
        )
    };
    for mode in [
        "DepthPeeling(layers: 4)",
        "DepthPeeling(layers: 2)",
        "WeightedBlended",
    ] {
        check_against_reference(&format!("mixed-{mode}"), || world(&quads(mode)), 48, 48);
    }
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let mut w = world(&quads("DepthPeeling(layers: 1)"));
        // An unread peeling frame, then a resize: the count of the read frame is its own.
        renderer.render_frame(&mut w, 40, 40).unwrap();
        let image = renderer.render(&mut w, 48, 48).unwrap();
        assert_eq!(
            Renderer::stats(&w).peel_overflow,
            Some(true),
            "{}",
            backend.name()
        );
        let expected = lucent_reference::render(&w, 48, 48).unwrap();
        check_exact("mixed-after-switch", backend.name(), &expected, &image);
        // Switched to weighted blending: no peeling count any more.
        for mut c in w.query::<&mut lucent_scene::Camera>().iter_mut(&mut w) {
            c.transparency = lucent_scene::TransparencyMode::WeightedBlended;
        }
        let image = renderer.render(&mut w, 48, 48).unwrap();
        assert_eq!(
            Renderer::stats(&w).peel_overflow,
            None,
            "{}",
            backend.name()
        );
        let expected = lucent_reference::render(&w, 48, 48).unwrap();
        check_exact("mixed-after-switch", backend.name(), &expected, &image);
    }
}
