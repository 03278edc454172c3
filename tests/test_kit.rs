//! The public test kit's own behaviour (`lucent_test`): a wrong image fails the
//! reference check with its three images written and named; blessing writes a golden
//! image the next run passes; a missing golden says how to make it; frame expectations
//! fail on frames that break them (CPU, and GPU on both backends for the statistics).

use crate::support::{backends, gpu, strict, world};
use lucent_render::Renderer;
use lucent_test::{FrameExpect, Golden, GoldenThresholds};

/// A small lit scene with one blended pane.
fn scene() -> bevy_ecs::world::World {
    world(
        r#"Scene(ambient: (0.2, 0.2, 0.2),
          camera: (position: (0.0, 0.5, 4.0)),
          lights: [Point(position: (2.0, 3.0, 4.0), intensity: (0.9, 0.9, 0.9))],
          entities: [
            (mesh: Sphere(radius: 0.8, sectors: 16, stacks: 8),
             material: (diffuse: (0.8, 0.4, 0.2), shading: Phong)),
            (mesh: Quad(width: 1.2, height: 1.2), transform: (translation: (0.3, 0.0, 1.0)),
             material: (diffuse: (0.2, 0.4, 0.9), alpha: 0.5, alpha_mode: Blend)),
          ])"#,
    )
}

/// The panic message of `f`, which must panic.
fn panic_message(f: impl FnOnce() + std::panic::UnwindSafe) -> String {
    let payload = std::panic::catch_unwind(f).expect_err("it must fail");
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

/// The image paths a failure message names (one per line after `wrote `), each of which
/// must exist.
fn written_images(message: &str) -> Vec<std::path::PathBuf> {
    let paths: Vec<std::path::PathBuf> = message
        .lines()
        .map(|line| line.trim().trim_start_matches("wrote ").trim())
        .filter(|line| line.ends_with(".png"))
        .map(std::path::PathBuf::from)
        .collect();
    for path in &paths {
        assert!(
            path.is_file(),
            "{} was named but not written",
            path.display()
        );
    }
    paths
}

#[test]
fn a_wrong_image_fails_the_reference_check_with_its_three_images_written() {
    let expected = lucent_reference::render(&scene(), 64, 48).unwrap();
    let mut wrong = expected.rgba.clone();
    for y in 10..20 {
        for x in 20..40 {
            wrong.put_pixel(x, y, image::Rgba([255, 0, 255, 255]));
        }
    }
    let edges = expected.edge_mask();
    let message = panic_message(|| {
        lucent_test::check_image("kit-wrong", "none", &expected, &edges, &wrong);
    });
    assert!(message.contains("off-edge-outliers"), "{message}");
    let paths = written_images(&message);
    assert_eq!(paths.len(), 3, "{message}");
    let written = image::open(&paths[0]).unwrap().to_rgba8();
    assert_eq!(written, wrong, "actual.png is the image checked");
}

#[test]
fn blessing_writes_a_golden_image_the_next_run_passes_and_a_change_fails() {
    // A folder of this process alone, emptied first and removed at the end.
    let dir = lucent_test::output_dir(&format!("kit-golden-folder-{}", std::process::id()));
    let _ = std::fs::remove_file(dir.join("pane.png"));
    let image = lucent_reference::render(&scene(), 64, 48).unwrap().rgba;
    // Missing, not blessing: the message says how to make it.
    let missing = Golden::in_dir(&dir).check(&image, "pane").unwrap_err();
    assert!(missing.contains("LUCENT_BLESS=1"), "{missing}");
    // Blessing writes it; comparing then passes, to the byte.
    Golden::in_dir(&dir)
        .blessing(true)
        .assert_matches(&image, "pane");
    assert_eq!(image::open(dir.join("pane.png")).unwrap().to_rgba8(), image);
    let diff = Golden::in_dir(&dir).check(&image, "pane").unwrap().unwrap();
    assert_eq!(diff.within_2, 1.0);
    // A changed image fails with its three images; a looser threshold lets a small
    // change through.
    let mut changed = image.clone();
    for x in 0..64 {
        changed.put_pixel(x, 24, image::Rgba([255, 255, 255, 255]));
    }
    let message = panic_message(|| Golden::in_dir(&dir).assert_matches(&changed, "pane"));
    assert_eq!(written_images(&message).len(), 3, "{message}");
    let loose = GoldenThresholds {
        min_within_2: 0.95,
        max_flip_mean: 0.5,
    };
    assert!(
        Golden::in_dir(&dir)
            .with_thresholds(loose)
            .check(&changed, "pane")
            .is_ok()
    );
    // A different size fails too, naming both images.
    let small = image::RgbaImage::new(8, 8);
    let message = Golden::in_dir(&dir).check(&small, "pane").unwrap_err();
    assert!(message.contains("sizes differ"), "{message}");
    assert_eq!(written_images(&message).len(), 2, "{message}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn lucent_bless_is_one_to_write_and_anything_unclear_is_refused() {
    assert!(lucent_test::blessing_from(Some("1")));
    assert!(lucent_test::blessing_from(Some("true")));
    for off in [None, Some(""), Some("0"), Some("false")] {
        assert!(!lucent_test::blessing_from(off), "{off:?}");
    }
    let message = panic_message(|| {
        lucent_test::blessing_from(Some("yes"));
    });
    assert!(message.contains("LUCENT_BLESS"), "{message}");
}

#[test]
fn frame_expectations_fail_on_frames_that_break_them() {
    for backend in backends() {
        let mut w = scene();
        let mut renderer = strict(gpu(backend));
        renderer.render(&mut w, 64, 48).unwrap();
        let first = Renderer::stats(&w);
        // The first frame uploads, builds pipelines and draws the pane.
        let broken = FrameExpect::still()
            .without_pass("transparent")
            .max_draws(1)
            .check(&first)
            .unwrap_err();
        // Uploads, pipelines, the sort, culling and a first frame (still), the pass
        // and the draws.
        assert_eq!(broken.len(), 7, "{}: {broken:?}", backend.name());
        FrameExpect::new()
            .with_pass("opaque")
            .with_pass("transparent")
            .max_draws(2)
            .nothing_skipped()
            .assert(&first);
        renderer.render(&mut w, 64, 48).unwrap();
        FrameExpect::still()
            .max_draws(2)
            .assert(&Renderer::stats(&w));
        // A technique's passes count under their name (`transparent: …`).
        let mut peeled = scene();
        let mut q = peeled.query::<&mut lucent_scene::Camera>();
        q.single_mut(&mut peeled).unwrap().transparency =
            lucent_scene::TransparencyMode::DepthPeeling { layers: 2 };
        renderer.render(&mut peeled, 64, 48).unwrap();
        let broken = FrameExpect::new()
            .without_pass("transparent")
            .check(&Renderer::stats(&peeled))
            .unwrap_err();
        assert_eq!(broken.len(), 1, "{broken:?}");
        // A world never rendered is not a still frame.
        assert!(FrameExpect::still().check(&Default::default()).is_err());
        let still = Renderer::stats(&w);
        let message = panic_message(move || FrameExpect::new().max_triangles(1).assert(&still));
        assert!(message.contains("triangles"), "{message}");
    }
}

#[test]
fn the_scene_matches_its_golden_images() {
    // The macro's folder: this crate's tests/golden/ (made with LUCENT_BLESS=1).
    for backend in backends() {
        let mut w = scene();
        let image = strict(gpu(backend)).render(&mut w, 64, 48).unwrap();
        lucent_test::assert_matches_golden!(&image, &format!("kit-scene-{}", backend.name()));
    }
}

#[test]
fn a_scene_file_and_a_gltf_model_match_the_reference_through_the_kit() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let showcase = root.join("examples/showcase.ron");
    lucent_test::assert_matches_reference(
        "kit-scene-file",
        || lucent_test::scene_world(&showcase),
        (96, 64),
    );
    let model = root.join("tests/data/gltf-samples/BoxTextured.gltf");
    lucent_test::assert_matches_reference("kit-gltf", || lucent_test::gltf_world(&model), (96, 64));
}
