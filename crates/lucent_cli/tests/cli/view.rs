//! `lucent view`: a window under Xvfb on every backend, the errors without a display or
//! with a bad file, and the viewer's reload and keys driven through the library.

use super::{gpu_backends, lucent, scratch, showcase_path};
use lucent::app::{Input, Key, Time};
use lucent::scene::{Camera, Material, Shading, TransparencyMode};
use lucent_cli::viewer::{POLL_SECONDS, Viewer, viewer};
use std::process::Command;

// The examples' scenes, as the example binaries build them.
#[path = "../../../lucent/examples/shared/flat_shaded_cube.rs"]
mod flat_shaded_cube;
#[path = "../../../lucent/examples/shared/game.rs"]
mod game;
#[path = "../../../lucent/examples/shared/gouraud_vs_phong.rs"]
mod gouraud_vs_phong;
#[path = "../../../lucent/examples/shared/lights.rs"]
mod lights;
#[path = "../../../lucent/examples/shared/transparency.rs"]
mod transparency;

#[test]
fn view_opens_a_window_under_xvfb_and_fails_clearly_without_one() {
    let showcase = showcase_path();
    let showcase = showcase.to_str().unwrap();
    let dir = scratch("view-errors");
    for backend in gpu_backends() {
        // wgpu's GL surfaces cannot be copied from, so only Vulkan's window is read back;
        // on GL the run must still open, draw 12 frames and close cleanly.
        let readable = backend == "vulkan";
        let shot = dir.join(format!("shot-{backend}.png"));
        let out = Command::new("xvfb-run")
            .args([
                "-a",
                "-s",
                "-screen 0 1024x768x24",
                env!("CARGO_BIN_EXE_lucent"),
            ])
            .args([
                "view",
                showcase,
                "--frames",
                "12",
                "--no-vsync",
                "--width",
                "160",
                "--height",
                "120",
                "--backend",
                &backend,
            ])
            .args(
                readable
                    .then_some(["--screenshot", shot.to_str().unwrap()])
                    .into_iter()
                    .flatten(),
            )
            .output()
            .unwrap_or_else(|e| panic!("xvfb-run: {e} (install xvfb and xauth; .ci/run does)"));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{backend}: {stderr}");
        if !readable {
            continue;
        }
        // What the window showed is the viewer's world (the showcase and its status
        // label) as the library draws it offscreen at the window's size (nobody
        // touched the orbit camera).
        let image = image::open(&shot).expect("a screenshot").to_rgba8();
        let mut world =
            lucent::world_from(&lucent::load_scene(Some(&showcase_path())).expect("scene"));
        let mut app = viewer(&showcase_path()).expect("the viewer");
        let label: Vec<_> = app
            .world_mut()
            .query_filtered::<
                (&lucent::scene::Text, &lucent::scene::ScreenPosition),
                lucent::ecs::query::With<lucent_cli::viewer::StatusLabel>,
            >()
            .iter(app.world())
            .map(|(t, p)| (t.clone(), *p))
            .collect();
        assert_eq!(label.len(), 1);
        world.spawn(label[0].clone());
        let world = &mut world;
        let choice = match backend.as_str() {
            "vulkan" => lucent::render::BackendChoice::Vulkan,
            _ => lucent::render::BackendChoice::Gl,
        };
        let gpu = lucent::render::GpuContext::new(choice).expect("the backend");
        let expected = lucent::render::Renderer::new(gpu)
            .render(world, image.width(), image.height())
            .expect("renders");
        let diff = lucent_cli::diff::compare(&expected, &image).expect("same size");
        assert!(
            diff.max_channel_diff <= 1,
            "{backend}: the window showed something else than the showcase: {diff}"
        );
    }
    // No display: exit 2 with a message that says so and suggests headless rendering.
    let out = Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(["view", showcase])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("lucent runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("cannot open a window") && stderr.contains("headless"),
        "{stderr}"
    );
    // A file that does not load: exit 2 before any window.
    std::fs::write(
        dir.join("bad.ron"),
        "Scene(entities: [(mesh: Cube(size: -1.0))])",
    )
    .unwrap();
    let out = lucent(&["view", "bad.ron"], &dir);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn scene(color: &str) -> String {
    format!(
        r#"Scene(camera: (position: (0.0, 0.0, 4.0)),
        entities: [(mesh: Cube(size: 1.0), material: (diffuse: {color}, shading: Gouraud))])"#
    )
}

fn diffuse(app: &mut lucent::app::App) -> Vec<f32> {
    let world = app.world_mut();
    world
        .query::<&Material>()
        .iter(world)
        .map(|m| m.diffuse.x)
        .collect()
}

/// Runs frames of app time until the viewer next looks at its file.
fn wait_for_poll(app: &mut lucent::app::App) {
    let frames = (POLL_SECONDS * 60.0).ceil() as u32 + 1;
    for _ in 0..frames {
        app.update(1.0 / 60.0);
        app.end_frame();
    }
}

fn touch(path: &std::path::Path, text: &str, seconds: u64) {
    std::fs::write(path, text).unwrap();
    // A distinct modification time, whatever the file system's granularity.
    let when =
        std::time::SystemTime::UNIX_EPOCH + std::time::Duration::from_secs(1_000_000 + seconds);
    std::fs::File::options()
        .write(true)
        .open(path)
        .and_then(|f| f.set_modified(when))
        .unwrap();
}

#[test]
fn the_viewer_reloads_a_changed_file_keeps_the_last_good_scene_and_obeys_its_keys() {
    let dir = scratch("view-reload");
    let path = dir.join("scene.ron");
    touch(&path, &scene("(0.25, 0.5, 0.5)"), 1);
    let mut app = viewer(&path).unwrap();
    app.update(0.0);
    app.end_frame();
    assert_eq!(diffuse(&mut app), vec![0.25]);
    // Changed on disk: loaded again within a poll.
    touch(&path, &scene("(0.75, 0.5, 0.5)"), 2);
    wait_for_poll(&mut app);
    assert_eq!(diffuse(&mut app), vec![0.75], "the new colour, one entity");
    assert_eq!(app.world().resource::<Viewer>().loads, 2);
    // Broken: the error is kept and shown, the last good scene stays.
    touch(&path, "Scene(entities: [(mesh: Sphere(radius: 0.0))])", 3);
    wait_for_poll(&mut app);
    let v = app.world().resource::<Viewer>().clone();
    assert!(
        v.error.as_deref().is_some_and(|e| e.contains("scene.ron")),
        "{v:?}"
    );
    assert!(
        app.world()
            .resource::<lucent::app::WindowStatus>()
            .0
            .contains("ERROR")
    );
    // F12 asks for the next frame as `lucent-view-N.png` (served by the app).
    app.world_mut().resource_mut::<Input>().press(Key::F12);
    lucent_cli::viewer::keys(app.world_mut());
    let request = app
        .world_mut()
        .remove_resource::<lucent::app::ScreenshotRequest>();
    assert!(
        request.is_some_and(|r| r.0.to_string_lossy().starts_with("lucent-view-")),
        "F12 asked for no screenshot"
    );
    app.world_mut().resource_mut::<Input>().end_frame();
    // The label on screen says it too, with the file's name.
    let label: Vec<String> = app
        .world_mut()
        .query_filtered::<&lucent::scene::Text, lucent::ecs::query::With<lucent_cli::viewer::StatusLabel>>()
        .iter(app.world())
        .map(|t| t.text.clone())
        .collect();
    assert!(
        label.len() == 1 && label[0].starts_with("scene.ron — ") && label[0].contains("ERROR"),
        "{label:?}"
    );
    assert_eq!(diffuse(&mut app), vec![0.75]);
    // Fixed: back to normal.
    touch(&path, &scene("(0.5, 0.5, 0.5)"), 4);
    wait_for_poll(&mut app);
    assert_eq!(diffuse(&mut app), vec![0.5]);
    assert!(app.world().resource::<Viewer>().error.is_none());
    // Keys: 1 forces flat shading, T the next transparency mode; both survive a reload.
    {
        let mut input = app.world_mut().resource_mut::<Input>();
        input.press(Key::Digit1);
        input.press(Key::T);
    }
    app.update(1.0 / 60.0);
    app.end_frame();
    let world = app.world_mut();
    let shadings: Vec<Shading> = world
        .query::<&Material>()
        .iter(world)
        .map(|m| m.shading)
        .collect();
    assert_eq!(shadings, vec![Shading::Flat]);
    let mode = world.query::<&Camera>().single(world).unwrap().transparency;
    assert_eq!(mode, TransparencyMode::Unsorted);
    touch(&path, &scene("(0.5, 0.25, 0.5)"), 5);
    wait_for_poll(&mut app);
    let world = app.world_mut();
    let shadings: Vec<Shading> = world
        .query::<&Material>()
        .iter(world)
        .map(|m| m.shading)
        .collect();
    assert_eq!(shadings, vec![Shading::Flat]);
    assert!(app.world().resource::<Time>().elapsed() > 4.0 * POLL_SECONDS);
}

/// The example binaries of `lucent` that `cargo test --workspace` builds beside this
/// test binary (`cargo test -p lucent_cli` alone does not build them).
fn example(name: &str) -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("the test binary");
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>");
    dir.join("examples").join(name)
}

#[test]
fn the_examples_run_headless_from_their_command_line_and_refuse_bad_arguments() {
    let dir = scratch("examples-cli");
    type Build = fn(&mut lucent::app::App);
    let builds: [(&str, Build); 5] = [
        ("flat_shaded_cube", flat_shaded_cube::build),
        ("gouraud_vs_phong", gouraud_vs_phong::build),
        ("transparency", transparency::build),
        ("lights", |app| {
            lights::build(app).expect("the lights scene")
        }),
        ("game", game::build),
    ];
    for (name, build) in builds {
        let out = Command::new(example(name))
            .args(["--headless", "out.png", "--frames", "3"])
            .current_dir(&dir)
            .output()
            .unwrap_or_else(|e| {
                panic!("{name}: {e} (`cargo test --workspace` builds the examples)")
            });
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{name}: {stderr}");
        // The file is the example's third headless frame, as the library draws it.
        let image = image::open(dir.join("out.png")).expect("a PNG").to_rgba8();
        let mut app = lucent::app::App::new();
        app.set_size(image.width(), image.height()).expect("a size");
        build(&mut app);
        let expected = app.run_headless(3).expect("renders headless");
        let diff = lucent_cli::diff::compare(&expected, &image).expect("same size");
        assert!(
            diff.max_channel_diff <= 1,
            "{name}: the binary's frame differs from the library's: {diff}"
        );
        std::fs::remove_file(dir.join("out.png")).unwrap();
    }
    for args in [
        vec!["--frames", "0", "--headless", "x.png"],
        vec!["--headless", "x.txt"],
        vec!["--headless"],
        vec!["--fast"],
        vec!["--backend", "metal", "--headless", "x.png"],
    ] {
        let out = Command::new(example("game"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .expect("the game runs");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.starts_with("game: error:"), "{args:?}: {stderr}");
        assert!(!dir.join("x.png").exists() && !dir.join("x.txt").exists());
    }
}

#[test]
fn t_cycles_every_mode_and_skips_the_order_independent_ones_for_a_multisampled_camera() {
    use lucent_cli::viewer::next_mode;
    let mut mode = TransparencyMode::SortedBackToFront;
    let mut seen = Vec::new();
    for _ in 0..5 {
        mode = next_mode(mode, false);
        seen.push(mode);
    }
    assert_eq!(seen.len(), 5);
    assert!(seen.contains(&TransparencyMode::DepthPeeling { layers: 4 }));
    assert!(seen.contains(&TransparencyMode::WeightedBlended));
    assert_eq!(
        mode,
        TransparencyMode::SortedBackToFront,
        "back where it started"
    );
    // Multisampled: only the modes such a camera accepts.
    let mut mode = TransparencyMode::SortedBackToFront;
    for _ in 0..6 {
        mode = next_mode(mode, true);
        let camera = Camera {
            msaa: 4,
            transparency: mode,
            ..Camera::default()
        };
        assert!(camera.validate().is_ok(), "{mode:?}");
    }
}

#[test]
fn reloading_a_model_a_hundred_times_keeps_the_stores_and_the_gpu_copies_flat() {
    // Every reload adds the file's meshes and textures again (a new model) and removes
    // those of the last load: the stores, the renderer's GPU copies, the entity count
    // and the renderer's per-entity memory after the 100th reload equal those after
    // the tenth (by when the renderer's free lists have their working size).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/gltf-samples/BoxTextured.gltf");
    for backend in gpu_backends() {
        let mut app = viewer(&path).unwrap();
        app.set_backend(match backend.as_str() {
            "gl" => lucent::render::BackendChoice::Gl,
            _ => lucent::render::BackendChoice::Vulkan,
        })
        .set_size(64, 48)
        .unwrap();
        let measure = |app: &mut lucent::app::App| {
            app.run_headless(1).unwrap();
            let world = app.world_mut();
            (
                world.resource::<lucent::scene::Meshes>().len(),
                world.resource::<lucent::scene::Textures>().len(),
                world.iter_entities().count(),
                lucent::render::Renderer::asset_memory(world),
                lucent::render::Renderer::memory(world),
            )
        };
        let mut first = None;
        for reload in 1..=100 {
            lucent_cli::viewer::reload(app.world_mut(), &path).unwrap();
            app.run_headless(1).unwrap();
            if reload == 10 {
                first = Some(measure(&mut app));
            }
        }
        let first = first.unwrap();
        assert!(
            first.0 > 0 && first.1 > 0 && first.3.textures > 0,
            "{first:?}"
        );
        let last = measure(&mut app);
        assert_eq!(first, last, "{backend}");
    }
}

#[test]
fn the_viewer_keeps_each_cameras_viewport_and_view_and_no_ui_piles_up_on_reload() {
    let dir = scratch("view-cameras");
    let path = dir.join("split.ron");
    std::fs::write(
        &path,
        r#"Scene(
          camera: (position: (0.0, 0.0, 5.0),
                   viewport: (rect: Fraction(x: 0.0, y: 0.0, width: 0.5, height: 1.0))),
          cameras: [(position: (5.0, 0.0, 0.0), layers: [0, 1],
                     viewport: (order: 1, rect: Fraction(x: 0.5, y: 0.0, width: 0.5, height: 1.0)))],
          entities: [(mesh: Cube())],
          ui: [Text(text: "split")],
        )"#,
    )
    .unwrap();
    let mut app = viewer(&path).unwrap();
    let count = |app: &mut lucent::app::App| {
        let world = app.world_mut();
        let mut cameras = world.query::<(
            &Camera,
            Option<&lucent::scene::CameraViewport>,
            Option<&lucent::scene::RenderLayers>,
        )>();
        let mut found: Vec<(f32, i32, Option<u32>)> = cameras
            .iter(world)
            .map(|(c, v, l)| (c.position.x, v.map_or(-1, |v| v.order), l.map(|l| l.0)))
            .collect();
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        let texts = world.query::<&lucent::scene::Text>().iter(world).count();
        (found, texts)
    };
    let (cameras, texts) = count(&mut app);
    assert_eq!(cameras, vec![(0.0, 0, None), (5.0, 1, Some(0b11))]);
    // The file's text and the viewer's own label.
    let labels = texts;
    for _ in 0..3 {
        lucent_cli::viewer::reload(app.world_mut(), &path).unwrap();
    }
    let (again, texts) = count(&mut app);
    assert_eq!(
        again, cameras,
        "each camera keeps its viewport, layers and place"
    );
    assert_eq!(
        texts, labels,
        "the file's text is replaced, not added, on reload"
    );
}
