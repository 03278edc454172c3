//! Transparency beyond the lecture's blend and sort: the premultiplied, additive and
//! multiplicative blend functions by hand, the reference's exact per-fragment answer, and
//! `SortedTriangles` against it — on every required backend.

use crate::support::accuracy::check_against_reference;
use crate::support::{channel_distance, render_each, world};
use crate::transparency::{quad, quads_scene};

#[test]
fn each_blend_function_on_two_overlapping_quads_equals_its_equation_by_hand() {
    // An opaque unlit quad d = (0.2, 0.4, 0.8) behind a blended unlit quad s =
    // (0.6, 0.5, 0.25) with α = 0.5, both filling the view: the pixel is the equation of
    // the front quad's alpha mode, worked here from AlphaMode's documentation, over d as
    // the 8-bit target holds it.
    let (d, s, a) = ([0.2f64, 0.4, 0.8], [0.6f64, 0.5, 0.25], 0.5f64);
    for mode in ["Blend", "Premultiplied", "Add", "Multiply"] {
        let scene = format!(
            r#"Scene(camera: (projection: Orthographic(height: 2.0, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
            entities: [
              (mesh: Quad(width: 4.0, height: 4.0), material: (diffuse: (0.2, 0.4, 0.8), unlit: true)),
              (mesh: Quad(width: 4.0, height: 4.0), transform: (translation: (0.0, 0.0, 1.0)),
               material: (diffuse: (0.6, 0.5, 0.25), unlit: true, alpha: 0.5, alpha_mode: {mode})),
            ])"#
        );
        // The 8-bit target holds d first (rounded), then the blend of the two.
        let d8 = crate::support::to_u8(d).map(|v| v as f64 / 255.0);
        let want8 = match mode {
            "Blend" => std::array::from_fn(|c| a * s[c] + (1.0 - a) * d8[c]),
            "Premultiplied" => std::array::from_fn(|c| s[c] + (1.0 - a) * d8[c]),
            "Add" => std::array::from_fn(|c| (a * s[c] + d8[c]).min(1.0)),
            _ => std::array::from_fn(|c| s[c] * d8[c]),
        };
        let want = crate::support::to_u8(want8);
        // Alpha over the opaque quad's 1: Blend α·α + (1 − α) = 0.75; Premultiplied
        // α + (1 − α) = 1; Add α·α + 1, clamped to 1; Multiply keeps the target's 1.
        let want_alpha = if mode == "Blend" { 191 } else { 255 };
        for (adapter, image) in crate::support::render_each(&scene, 16, 16) {
            let got = crate::support::rgb(&image, 8, 8);
            assert!(
                crate::support::channel_distance(got, want) <= 1,
                "{mode} on {adapter}: {got:?}, expected {want:?}"
            );
            let alpha = image.get_pixel(8, 8).0[3];
            assert!(
                alpha.abs_diff(want_alpha) <= 1,
                "{mode} on {adapter}: alpha {alpha}, expected {want_alpha}"
            );
        }
        crate::support::accuracy::check_against_reference(
            &format!("blend-function-{mode}"),
            || crate::support::world(&scene),
            16,
            16,
        );
    }
}

#[test]
fn the_exact_per_fragment_answer_is_order_independent_and_catches_intersecting_quads() {
    use lucent_reference::{LodRule, render_exact};
    // The lecture's example, in either spawn order and with the unsorted fudge: the
    // exact composite (depth-sorted per pixel) is (64, 191, 0) every time.
    let green = quad(0.0, 0.0, (0.0, 1.0, 0.0), None);
    let red = quad(1.0, 0.0, (1.0, 0.0, 0.0), Some(0.25));
    for (quads, mode) in [
        (green.clone() + &red, "SortedBackToFront"),
        (red.clone() + &green, "Unsorted"),
    ] {
        let exact = render_exact(&world(&quads_scene(&quads, mode)), 32, 32, LodRule::Log2)
            .unwrap()
            .rgba;
        let p = exact.get_pixel(16, 16).0;
        assert!(
            channel_distance([p[0], p[1], p[2]], [64, 191, 0]) <= 1,
            "{mode}: {p:?}"
        );
    }
    // Three stacked, non-intersecting quads: sorting per entity is exact, so the GPU
    // equals the exact answer within SPEC §5 (8-bit rounding after each blend is the only
    // difference).
    let stacked = quads_scene(
        &(quad(0.0, 0.0, (0.2, 0.9, 0.3), Some(0.6))
            + &quad(0.5, 0.4, (0.9, 0.2, 0.1), Some(0.5))
            + &quad(1.0, -0.4, (0.1, 0.3, 0.95), Some(0.4))),
        "SortedBackToFront",
    );
    let exact = render_exact(&world(&stacked), 144, 144, LodRule::Log2).unwrap();
    for (adapter, image) in render_each(&stacked, 144, 144) {
        crate::support::accuracy::check_exact("stacked-exact", &adapter, &exact, &image);
    }
    // An X of two quads through the origin (turned ±30° about Y), red and blue, α = ½,
    // over black: the per-entity sort draws one whole quad first, the truth swaps at the
    // intersection. Where the order is wrong the red channel is ¼ instead of ½ (or the
    // reverse): 64/255 apart. Sorting is measurably wrong; the exact answer is not.
    let crossed = r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 3.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        entities: [
          (mesh: Quad(width: 2.0, height: 2.0), transform: (rotation_degrees: (0.0, 30.0, 0.0)),
           material: (ambient: (1.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
          (mesh: Quad(width: 2.0, height: 2.0), transform: (rotation_degrees: (0.0, -30.0, 0.0)),
           material: (ambient: (0.0, 0.0, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend, two_sided: true)),
        ])"#;
    let exact = render_exact(&world(crossed), 64, 64, LodRule::Log2)
        .unwrap()
        .rgba;
    for (adapter, image) in render_each(crossed, 64, 64) {
        let per_pixel = lucent_cli::diff::pixel_differences(&exact, &image);
        let wrong = per_pixel.iter().filter(|&&d| d >= 60).count();
        // The two quads overlap on about 1.73 × 2 units of the 3 × 3 view; half of it is
        // in the wrong order.
        let share = wrong as f64 / per_pixel.len() as f64;
        assert!(
            share > 0.1,
            "{adapter}: only {:.1} % of pixels ≥ 60/255 off the exact answer",
            share * 100.0
        );
        eprintln!(
            "{adapter}: SortedBackToFront on an X of quads: {:.1} % of pixels ≥ 60/255 off the exact answer",
            share * 100.0
        );
    }
}

/// One mesh of two overlapping panes facing the camera, the near one (red) first in the
/// index list and the far one (green) second: concave, no two triangles intersecting.
fn two_pane_mesh(mode: &str) -> String {
    let pane = |z: f32, x: f32| {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .map(|(u, v): (f32, f32)| format!("({:.1}, {:.1}, {z:.1})", u + x, v))
            .join(", ")
    };
    let positions = format!("{}, {}", pane(0.5, 0.4), pane(-0.5, -0.4));
    format!(
        r#"Scene(ambient: (1.0, 1.0, 1.0), clear_color: (0.0, 0.0, 0.4, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0),
                 transparency: {mode}),
        entities: [(mesh: Triangles(positions: [{positions}],
                                    indices: [0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7],
                                    colors: [(1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 0.0, 0.0),
                                             (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0)]),
                    material: (ambient: (1.0, 1.0, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend))])"#
    )
}

#[test]
fn sorted_triangles_order_a_concave_mesh_exactly_where_the_entity_sort_cannot() {
    use lucent_reference::{LodRule, render_exact};
    // The lecture's example holds in the triangle mode too.
    let green = quad(0.0, 0.0, (0.0, 1.0, 0.0), None);
    let red = quad(1.0, 0.0, (1.0, 0.0, 0.0), Some(0.25));
    let lecture = quads_scene(&(green + &red), "SortedTriangles");
    for (adapter, image) in render_each(&lecture, 32, 32) {
        let p = image.get_pixel(16, 16).0;
        assert!(
            channel_distance([p[0], p[1], p[2]], [64, 191, 0]) <= 1,
            "{adapter}: {p:?}"
        );
    }
    // Two panes in one mesh, the near one first: per entity the mesh draws in index
    // order, near before far, so the far green pane blends over the near red one in the
    // overlap. Truth (far first, then near), over the clear colour (0, 0, 0.4):
    // ½·red + ¼·green + ¼·(0, 0, 0.4) = (0.5, 0.25, 0.1).
    let exact_image = render_exact(
        &world(&two_pane_mesh("SortedBackToFront")),
        48,
        48,
        LodRule::Log2,
    )
    .unwrap();
    let exact = &exact_image.rgba;
    let overlap = (24, 24);
    let truth = exact.get_pixel(overlap.0, overlap.1).0;
    assert!(
        channel_distance([truth[0], truth[1], truth[2]], [128, 64, 26]) <= 1,
        "{truth:?}"
    );
    let triangles = two_pane_mesh("SortedTriangles");
    for (adapter, image) in render_each(&triangles, 48, 48) {
        crate::support::accuracy::check_exact("triangles-exact", &adapter, &exact_image, &image);
    }
    for (adapter, image) in render_each(&two_pane_mesh("SortedBackToFront"), 48, 48) {
        let p = image.get_pixel(overlap.0, overlap.1).0;
        // Wrong order: ½·green + ¼·red + ¼·(0, 0, 0.4) = (0.25, 0.5, 0.1).
        assert!(
            channel_distance([p[0], p[1], p[2]], [64, 128, 26]) <= 1,
            "SortedBackToFront on {adapter}: {p:?}"
        );
    }
    // GPU against the reference in the triangle mode (ambient-lit, Phong).
    check_against_reference("sorted-triangles-panes", || world(&triangles), 48, 48);
}

#[test]
fn the_exact_answer_blends_over_the_clamped_opaque_colour() {
    use lucent_reference::{LodRule, render_exact};
    // An opaque quad emitting 1.5 (stored as 1, SPEC §1) under a black quad of α = ½:
    // ½·0 + ½·1 = 0.5 → 128, not ½·1.5.
    let scene = r#"Scene(camera: (projection: Orthographic(height: 2.0, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
        entities: [
          (mesh: Quad(width: 4.0, height: 4.0), material: (ambient: (0.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), emissive: (1.5, 1.5, 1.5))),
          (mesh: Quad(width: 4.0, height: 4.0), transform: (translation: (0.0, 0.0, 1.0)),
           material: (ambient: (0.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
        ])"#;
    let exact = render_exact(&world(scene), 8, 8, LodRule::Log2)
        .unwrap()
        .rgba;
    let p = exact.get_pixel(4, 4).0;
    assert!(channel_distance([p[0], p[1], p[2]], [128; 3]) <= 1, "{p:?}");
    for (adapter, image) in render_each(scene, 8, 8) {
        let p = image.get_pixel(4, 4).0;
        assert!(
            channel_distance([p[0], p[1], p[2]], [128; 3]) <= 1,
            "{adapter}: {p:?}"
        );
    }
}
