//! The comparison harness's own rules (`support::accuracy::check_image`), on images made
//! to break exactly one of them (CPU only: the "GPU image" is the reference's, altered).

use crate::support::accuracy::check_image;
use crate::support::world;

/// A 24 × 24-pixel unlit square in a 128 × 128 frame (3.5 % of the image), placed off
/// the pixel grid so no pixel centre lies on its edges or its diagonal: its edge mask is
/// the outline, well under the harness's 30 % cap (asserted), so the tests below fail
/// for the rule they break and no other.
fn small_object() -> lucent_reference::ReferenceImage {
    let ron = r#"Scene(camera: (projection: Orthographic(height: 8.0, near: 0.1, far: 10.0),
            position: (0.0, 0.0, 5.0)),
        entities: [(mesh: Quad(width: 1.5, height: 1.5),
            transform: (translation: (0.013, 0.021, 0.0)),
            material: (diffuse: (0.8, 0.5, 0.2), unlit: true))])"#;
    let image = lucent_reference::render(&world(ron), 128, 128).unwrap();
    let edges = image.edge_mask();
    let covered = image.entity.iter().filter(|&&e| e != 0).count();
    let edge = (0..edges.len())
        .filter(|&i| edges[i] && image.entity[i] != 0)
        .count();
    assert!(
        edge * 5 < covered,
        "the fixture's edge share is {edge}/{covered}"
    );
    image
}

#[test]
fn the_reference_against_itself_passes() {
    let expected = small_object();
    let edges = expected.edge_mask();
    check_image(
        "harness-identical",
        "none",
        &expected,
        &edges,
        &expected.rgba,
    );
}

/// 2 % of the square's pixels off by 3/255: 0.03 % of the image, so the whole-image
/// share (SPEC §5's 99.9 %) passes, and under 8/255, so the off-edge bound does too;
/// only the share over the covered pixels off the edge mask catches it.
#[test]
#[should_panic(expected = "broken: [\"covered-off-edge-share\"]")]
fn a_small_object_cannot_pass_on_its_background() {
    let expected = small_object();
    let edges = expected.edge_mask();
    let inner: Vec<usize> = (0..edges.len())
        .filter(|&i| expected.entity[i] != 0 && !edges[i])
        .collect();
    assert!(inner.len() > 150, "{} inner pixels", inner.len());
    let mut actual = expected.rgba.clone();
    let width = actual.width() as usize;
    for &i in inner.iter().step_by(50) {
        let p = actual.get_pixel_mut((i % width) as u32, (i / width) as u32);
        p.0[0] = p.0[0].saturating_sub(3);
    }
    let changed = inner.len().div_ceil(50) as f64 / edges.len() as f64;
    assert!(changed < 0.001, "{changed}");
    check_image("harness-small-object", "none", &expected, &edges, &actual);
}

/// An edge mask that exempts the whole object leaves nothing to check: it fails even
/// when the images agree.
#[test]
#[should_panic(expected = "broken: [\"edge-share\"]")]
fn an_edge_mask_that_exempts_most_of_the_object_fails() {
    let expected = small_object();
    let everything = vec![true; expected.entity.len()];
    check_image(
        "harness-all-edge",
        "none",
        &expected,
        &everything,
        &expected.rgba,
    );
}
