//! `camera.msaa: 4`: multisampled edges on the GPU, interiors as with one sample
//! (within 1/255 under blending) (and as the reference, which samples pixel centres) — on every backend.

use crate::support::accuracy::check_image;
use crate::support::{backends, gpu, world};

fn scene(msaa: u32) -> String {
    scene_with(msaa, true)
}

fn scene_with(msaa: u32, pane: bool) -> String {
    let pane = if pane {
        "(mesh: Quad(width: 1.2, height: 1.2), transform: (translation: (0.4, -0.2, 1.2)),
           material: (ambient: (0.2, 0.5, 0.9), diffuse: (0.2, 0.5, 0.9), alpha: 0.5, alpha_mode: Blend)),"
    } else {
        ""
    };
    format!(
        r#"Scene(camera: (position: (0.0, 0.8, 4.0), msaa: {msaa}),
        lights: [Point(position: (2.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0))],
        entities: [
          (mesh: Cube(size: 1.4), transform: (rotation_degrees: (20.0, 35.0, 0.0)),
           material: (diffuse: (0.8, 0.4, 0.2), shading: Phong)),
          {pane}
        ])"#
    )
}

#[test]
fn msaa_smooths_edges_and_leaves_every_interior_pixel_unchanged() {
    // (SPEC §5's harness exempts only pixels whose centre is within 1/64 px of an
    // edge; multisampling changes every pixel a silhouette crosses, so the comparison
    // here exempts the pixels next to an edge pixel instead.)
    let reference = lucent_reference::render(&world(&scene(1)), 96, 96).unwrap();
    // Edge pixels: a 4-neighbour covered by another draw or triangle (or by none: a
    // silhouette; another face: a crease), or an ambiguous coverage centre.
    // (The opaque scene alone too: a crease under the pane shows there.)
    let opaque = lucent_reference::render(&world(&scene_with(1, false)), 96, 96).unwrap();
    let edge_of = |image: &lucent_reference::ReferenceImage| -> Vec<bool> {
        let ambiguous = image.edge_mask();
        let (coverage, triangle) = (&image.coverage, &image.triangle);
        (0..96 * 96)
            .map(|i| {
                let (x, y) = (i % 96, i / 96);
                let differs = |nx: usize, ny: usize| {
                    let j = ny * 96 + nx;
                    coverage[j] != coverage[i] || triangle[j] != triangle[i]
                };
                ambiguous[i]
                    || (x > 0 && differs(x - 1, y))
                    || (x < 95 && differs(x + 1, y))
                    || (y > 0 && differs(x, y - 1))
                    || (y < 95 && differs(x, y + 1))
            })
            .collect()
    };
    let edges: Vec<bool> = edge_of(&reference)
        .into_iter()
        .zip(edge_of(&opaque))
        .map(|(a, b)| a || b)
        .collect();
    for backend in backends() {
        let mut renderer = crate::support::strict(gpu(backend));
        let one = renderer.render(&mut world(&scene(1)), 96, 96).unwrap();
        let four = renderer.render(&mut world(&scene(4)), 96, 96).unwrap();
        let per_pixel = lucent_cli::diff::pixel_differences(&one, &four);
        let changed = per_pixel.iter().filter(|&&d| d > 0).count();
        // Silhouette pixels blend their samples…
        assert!(
            changed > 20,
            "{}: only {changed} pixels changed",
            backend.name()
        );
        // …and within one pixel of a silhouette only (a pixel next to an edge pixel).
        let near_edge = |i: usize| {
            let (x, y) = ((i % 96) as i64, (i / 96) as i64);
            (-1..=1).any(|dy| {
                (-1..=1).any(|dx| {
                    let (nx, ny) = (x + dx, y + dy);
                    (0..96).contains(&nx) && (0..96).contains(&ny) && edges[(ny * 96 + nx) as usize]
                })
            })
        };
        // Interiors within 1/255: a blended pixel is blended per sample in the 8-bit
        // target and the four samples averaged, which can round one step apart from a
        // single blend (measured: 77 pixels of the pane differ by exactly 1/255).
        let interior: Vec<usize> = per_pixel
            .iter()
            .enumerate()
            .filter(|&(i, &d)| d > 1 && !near_edge(i))
            .map(|(i, _)| i)
            .collect();
        assert!(
            interior.is_empty(),
            "{}: {} interior pixels changed, e.g. {:?}",
            backend.name(),
            interior.len(),
            &interior[..interior.len().min(5)]
        );
        // Away from silhouettes the multisampled image is the reference's.
        let against = lucent_cli::diff::pixel_differences(&reference.rgba, &four);
        let off: Vec<usize> = against
            .iter()
            .enumerate()
            .filter(|&(i, &d)| d > 2 && !near_edge(i))
            .map(|(i, _)| i)
            .collect();
        assert!(
            off.is_empty(),
            "{}: {} interior pixels off the reference",
            backend.name(),
            off.len()
        );
    }
}

#[test]
fn bad_sample_counts_and_msaa_with_the_per_fragment_modes_are_scene_errors() {
    for (camera, needle) in [
        ("msaa: 2", "msaa must be 1 or 4"),
        (
            "msaa: 4, transparency: WeightedBlended",
            "sorting transparency modes only",
        ),
        (
            "msaa: 4, transparency: DepthPeeling(layers: 2)",
            "sorting transparency modes only",
        ),
    ] {
        let text = format!("Scene(camera: ({camera}), entities: [])");
        let err = lucent_scene::SceneFile::parse(&text, "msaa.ron").unwrap_err();
        assert!(err.to_string().contains(needle), "{camera}: {err}");
    }
}

/// The multisampled image, edges included, against the reference sampled at wgpu's
/// four standard positions and resolved as the GPU resolves (each sample blended in
/// 8 bits, the four averaged): SPEC §5 with only the pixels where a sample lies within
/// 1/64 px of an edge exempt — the silhouette pixels that blend their samples are held
/// too, where the test above could only count them.
#[test]
fn msaa_edges_match_the_reference_sampled_at_the_four_standard_positions() {
    let expected =
        lucent_reference::render_msaa4(&world(&scene(4)), 96, 96, lucent_reference::LodRule::Log2)
            .unwrap();
    let single = lucent_reference::render(&world(&scene(1)), 96, 96).unwrap();
    // The resolve really mixes: silhouette pixels differ from the one-sample image.
    let mixed = lucent_cli::diff::pixel_differences(&single.rgba, &expected.rgba)
        .iter()
        .filter(|&&d| d > 8)
        .count();
    assert!(mixed > 50, "only {mixed} pixels changed by 4 samples");
    for backend in backends() {
        let gpu = gpu(backend);
        let four = crate::support::strict(gpu.clone())
            .render(&mut world(&scene(4)), 96, 96)
            .unwrap();
        let label = format!("msaa-edges-{}", backend.name());
        check_image(
            &label,
            &gpu.adapter.name,
            &expected,
            &expected.ambiguous,
            &four,
        );
    }
}
