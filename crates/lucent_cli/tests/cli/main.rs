//! The `lucent` binary as a user runs it: exit statuses, messages, output files.
//! Mostly GPU-free; images are checked by the `lucent_tests` crate. The multi-frame
//! `render --stats` and `bench scale` cases run on every backend of
//! `LUCENT_TEST_BACKENDS` (default: vulkan and gl) and fail when one is missing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod bench;
mod gltf;
mod view;

fn lucent(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lucent"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("the lucent binary runs")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lucent-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// Runs `lucent render bad.ron --out out.png` on `text`: exit 2, a one-line message
/// containing every `needle`, and no output file.
fn assert_bad_scene(name: &str, text: &str, needles: &[&str]) {
    let dir = scratch(name);
    std::fs::write(dir.join("bad.ron"), text).expect("write scene");
    let out = lucent(&["render", "bad.ron", "--out", "out.png"], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{name}: {stderr}");
    let message: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("lucent: error:"))
        .collect();
    assert_eq!(
        message.len(),
        1,
        "{name}: one error line expected:\n{stderr}"
    );
    for needle in needles {
        assert!(
            message[0].contains(needle),
            "{name}: `{needle}` missing in: {}",
            message[0]
        );
    }
    assert!(
        !dir.join("out.png").exists(),
        "{name}: an output file was written"
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name())
        .collect();
    assert_eq!(
        leftovers,
        vec![std::ffi::OsString::from("bad.ron")],
        "{name}: stray files"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_field_exits_2_naming_it() {
    assert_bad_scene(
        "unknown",
        "Scene(\n  ambiance: (0.1, 0.1, 0.1),\n)",
        &["bad.ron:2:", "ambiance"],
    );
}

#[test]
fn wrong_type_exits_2() {
    assert_bad_scene("type", "Scene(ambient: 3)", &["bad.ron:1:"]);
}

#[test]
fn index_out_of_range_exits_2() {
    assert_bad_scene(
        "index",
        "Scene(entities: [(mesh: Triangles(positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], indices: Some([0, 1, 3])))])",
        &["index 3", "out of range"],
    );
}

#[test]
fn nan_exits_2() {
    assert_bad_scene(
        "nan",
        "Scene(ambient: (0.1, NaN, 0.1))",
        &["ambient", "finite"],
    );
}

#[test]
fn missing_scene_file_exits_2() {
    let dir = scratch("missing");
    let out = lucent(&["render", "nope.ron", "--out", "out.png"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.ron"));
    assert!(!dir.join("out.png").exists());
}

#[test]
fn bad_flags_exit_2() {
    let dir = scratch("flags");
    for args in [
        &["render", "--width", "0"][..],
        &["render", "--height", "-4"],
        &["render", "--backend", "metal"],
        &["render", "--shading", "toon"],
        &["render", "--shadows", "maybe"],
        &["render", "--out", "picture.jpg"],
        &["frobnicate"],
    ] {
        let out = lucent(args, &dir);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let files: Vec<_> = std::fs::read_dir(&dir).expect("dir").collect();
    assert!(files.is_empty(), "no output for bad flags");
}

#[test]
fn reference_backend_renders_the_showcase_without_a_gpu() {
    let dir = scratch("reference");
    let out = lucent(
        &[
            "render",
            "--backend",
            "reference",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
            "s.png",
        ],
        &dir,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The file holds exactly what the reference renderer draws for the showcase.
    let image = image::open(dir.join("s.png")).expect("a PNG").to_rgba8();
    let showcase = lucent::load_scene(None).expect("the showcase");
    let expected = lucent::reference::render(&lucent::world_from(&showcase), 160, 120)
        .expect("the reference renders the showcase");
    assert!(
        image == expected.rgba,
        "lucent render --backend reference wrote something else than the reference draws"
    );
}

#[test]
fn shadows_off_renders_the_scene_as_if_no_light_had_shadows() {
    // The reference backend needs no GPU: `--shadows off` draws exactly what the
    // reference draws for the showcase with every light's shadows removed, and that
    // differs from the showcase as it is (its lights cast shadows).
    let dir = scratch("shadows-off");
    let render = |extra: &[&str], out: &str| {
        let mut args = vec![
            "render",
            "--backend",
            "reference",
            "--width",
            "160",
            "--height",
            "120",
            "--out",
            out,
        ];
        args.extend_from_slice(extra);
        let status = lucent(&args, &dir).status.code();
        assert_eq!(status, Some(0), "{args:?}");
        image::open(dir.join(out)).expect("a PNG").to_rgba8()
    };
    let off = render(&["--shadows", "off"], "off.png");
    let on = render(&[], "on.png");
    let mut world = lucent::world_from(&lucent::load_scene(None).expect("the showcase"));
    let mut q = world.query::<&mut lucent::scene::PointLight>();
    for mut l in q.iter_mut(&mut world) {
        l.shadows = None;
    }
    let mut q = world.query::<&mut lucent::scene::DirectionalLight>();
    for mut l in q.iter_mut(&mut world) {
        l.shadows = None;
    }
    let expected = lucent::reference::render(&world, 160, 120).expect("reference");
    assert!(
        off == expected.rgba,
        "--shadows off is not the unshadowed showcase"
    );
    assert!(on != off, "the showcase's shadows changed nothing");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn diff_exits_0_when_alike_1_when_different_2_on_bad_input() {
    let dir = scratch("diff");
    let a = image::RgbaImage::from_pixel(20, 10, image::Rgba([10, 20, 30, 255]));
    let mut b = a.clone();
    for x in 0..20 {
        b.get_pixel_mut(x, 0).0 = [200, 20, 30, 255];
    }
    a.save(dir.join("a.png")).expect("save");
    b.save(dir.join("b.png")).expect("save");
    image::RgbaImage::new(5, 5)
        .save(dir.join("small.png"))
        .expect("save");

    let same = lucent(&["diff", "a.png", "a.png"], &dir);
    assert_eq!(same.status.code(), Some(0));
    let report = String::from_utf8_lossy(&same.stdout);
    assert!(
        report.contains("within 2/255 100.000%") && report.contains("FLIP mean"),
        "{report}"
    );

    // 10 % of the pixels differ by 190: fails the default 99.9 % share.
    let differ = lucent(&["diff", "a.png", "b.png", "--difference", "d.png"], &dir);
    assert_eq!(
        differ.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&differ.stderr)
    );
    assert!(dir.join("d.png").exists());
    // ...but passes a 90 % share, and fails again on a channel limit.
    assert_eq!(
        lucent(&["diff", "a.png", "b.png", "--min-within", "90"], &dir)
            .status
            .code(),
        Some(0)
    );
    let limited = lucent(
        &[
            "diff",
            "a.png",
            "b.png",
            "--min-within",
            "90",
            "--max-channel-diff",
            "8",
        ],
        &dir,
    );
    assert_eq!(limited.status.code(), Some(1));

    assert_eq!(
        lucent(&["diff", "a.png", "small.png"], &dir).status.code(),
        Some(2)
    );
    assert_eq!(
        lucent(&["diff", "a.png", "missing.png"], &dir)
            .status
            .code(),
        Some(2)
    );
    assert_eq!(
        lucent(&["diff", "a.png", "a.png", "--min-within", "120"], &dir)
            .status
            .code(),
        Some(2)
    );
}

/// The GPU backends the GPU cases run on (as `lucent_tests` reads them).
fn gpu_backends() -> Vec<String> {
    let spec = std::env::var("LUCENT_TEST_BACKENDS").unwrap_or_else(|_| "vulkan,gl".into());
    let backends: Vec<String> = spec
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect();
    assert!(
        !backends.is_empty(),
        "LUCENT_TEST_BACKENDS names no backend: GPU cases would test nothing"
    );
    backends
}

/// Runs `lucent args` in `dir`, requires exit 0 (showing stderr otherwise) and returns
/// stdout and stderr.
fn lucent_ok(args: &[&str], dir: &Path, what: &str) -> (String, String) {
    let out = lucent(args, dir);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{what}: {stderr}");
    (String::from_utf8_lossy(&out.stdout).into_owned(), stderr)
}

fn showcase_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/showcase.ron")
}

#[test]
fn render_frames_prints_one_json_object_per_frame() {
    let dir = scratch("frames");
    let scene = showcase_path();
    for backend in gpu_backends() {
        let (stdout, stderr) = lucent_ok(
            &[
                "render",
                scene.to_str().unwrap(),
                "--frames",
                "30",
                "--orbit",
                "1",
                "--stats",
                "-",
                "--width",
                "64",
                "--height",
                "48",
                "--out",
                "out.png",
                "--backend",
                &backend,
            ],
            &dir,
            &backend,
        );
        let lines: Vec<serde_json::Value> = stdout
            .lines()
            .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{backend}: {e}: {l}")))
            .collect();
        assert_eq!(lines.len(), 30, "{backend}: {stdout}");
        for (i, line) in lines.iter().enumerate() {
            assert_eq!(line["frame"], i as u64, "{backend}");
            assert_eq!(line["draws"], 4, "{backend}: {line}");
            for key in [
                "instances",
                "triangles",
                "pipelines_created",
                "pipelines_cached",
                "bytes_uploaded",
                "entities_visible",
                "entities_culled",
                "transparent_sorted",
                "passes_run",
                "passes_skipped",
                "cpu_us",
            ] {
                assert!(
                    line.get(key).is_some(),
                    "{backend}: {key} missing in {line}"
                );
            }
        }
        // The camera orbits: every frame after the first uploads its new frame uniform
        // (128 B), the light buffer (2 lights × 96 B) and the shadow maps' views (6 cube
        // faces + 2 cascades, × 96 B: all camera-relative), and redraws the near cascade
        // (refitted to the camera: 128 B of pass uniform) but no cube face and not the
        // far cascade (wider than the scene: it takes the scene's sphere, which stays);
        // at most the 2 shadowed lights' data (2 × 64 B: the cascade splits) and the
        // cascade's caster list (4 casters × 4 B) come on top. The entities keep still.
        // The three models' pipelines and the shadow pass's two: both faces (the open
        // floor), back faces only (the closed cube and spheres).
        assert_eq!(lines[0]["pipelines_created"], 5);
        for line in &lines[1..] {
            assert_eq!(line["pipelines_created"], 0, "{backend}");
            let least = 128 + 2 * 96 + 8 * 96 + 128;
            let bytes = line["bytes_uploaded"].as_u64().unwrap();
            assert!(
                (least..=least + 2 * 64 + 4 * 4).contains(&bytes),
                "{backend}: {line}"
            );
            assert_eq!(line["shadow_maps_rendered"], 1, "{backend}: {line}");
            assert_eq!(line["shadow_maps_reused"], 7, "{backend}: {line}");
        }
        // lavapipe and llvmpipe have timestamp queries: GPU pass times must appear
        // (for an earlier frame, named by gpu_frame).
        let timed = lines
            .iter()
            .filter(|l| l["gpu_us"]["opaque"].as_f64().is_some_and(|us| us > 0.0))
            .count();
        assert!(
            timed >= 25,
            "{backend}: only {timed} of 30 frames have GPU times"
        );
        assert!(stderr.contains("30 frames"), "{backend}: {stderr}");
        // The image is the last frame: the showcase with its camera orbited by 29°,
        // as the library draws it on the same backend.
        let image = image::open(dir.join("out.png")).expect("a PNG").to_rgba8();
        let mut world = lucent::world_from(&lucent::load_scene(Some(&scene)).expect("scene"));
        for mut camera in world
            .query::<&mut lucent::scene::Camera>()
            .iter_mut(&mut world)
        {
            *camera = camera.orbited(29.0);
        }
        let choice = match backend.as_str() {
            "vulkan" => lucent::render::BackendChoice::Vulkan,
            _ => lucent::render::BackendChoice::Gl,
        };
        let gpu = lucent::render::GpuContext::new(choice).expect("the backend");
        let expected = lucent::render::Renderer::new(gpu)
            .render(&mut world, 64, 48)
            .expect("renders");
        let diff = lucent_cli::diff::compare(&expected, &image).expect("same size");
        assert!(
            diff.max_channel_diff <= 1,
            "{backend}: the last frame differs from the showcase orbited by 29°: {diff}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn render_stats_to_a_file_and_bad_frame_flags() {
    let dir = scratch("stats-file");
    let scene = showcase_path();
    let scene = scene.to_str().unwrap();
    let backend = &gpu_backends()[0];
    let out = lucent(
        &[
            "render",
            scene,
            "--frames",
            "3",
            "--stats",
            "stats.jsonl",
            "--width",
            "32",
            "--height",
            "24",
            "--out",
            "out.png",
            "--backend",
            backend,
        ],
        &dir,
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("stats.jsonl")).expect("stats file");
    assert_eq!(text.lines().count(), 3);
    for bad in [
        vec!["render", scene, "--frames", "0"],
        vec!["render", scene, "--orbit", "nan"],
        vec!["render", scene, "--backend", "reference", "--frames", "2"],
    ] {
        let out = lucent(&bad, &dir);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn transparency_flag_reorders_the_transparent_entities() {
    // Two overlapping blended quads, the nearer one spawned first: sorted, the far one
    // is drawn first; unsorted (spawn order), the near one is, and the overlap differs.
    let dir = scratch("transparency-flag");
    std::fs::write(
        dir.join("panes.ron"),
        r#"Scene(ambient: (1.0, 1.0, 1.0),
        camera: (projection: Orthographic(height: 4.0, near: 0.1, far: 20.0), position: (0.0, 0.0, 5.0)),
        entities: [
          (mesh: Quad(width: 2.0, height: 2.0), transform: (translation: (0.3, 0.0, 1.0)),
           material: (ambient: (1.0, 0.0, 0.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
          (mesh: Quad(width: 2.0, height: 2.0), transform: (translation: (-0.3, 0.0, 0.0)),
           material: (ambient: (0.0, 0.0, 1.0), diffuse: (0.0, 0.0, 0.0), alpha: 0.5, alpha_mode: Blend)),
        ])"#,
    )
    .expect("write the scene");
    let render = |extra: &[&str], out: &str| {
        let mut args = vec![
            "render",
            "panes.ron",
            "--backend",
            "reference",
            "--width",
            "32",
        ];
        args.extend_from_slice(&["--height", "32", "--out", out]);
        args.extend_from_slice(extra);
        lucent_ok(&args, &dir, &format!("{extra:?}"));
        image::open(dir.join(out)).expect("a PNG").to_rgba8()
    };
    let sorted = render(&[], "sorted.png");
    let unsorted = render(&["--transparency", "unsorted"], "unsorted.png");
    let explicit = render(&["--transparency", "sorted-back-to-front"], "explicit.png");
    assert!(
        sorted.as_raw() == explicit.as_raw(),
        "the default is sorted"
    );
    // In the overlap (the centre): sorted = ½·red + ¼·blue, unsorted = ½·blue + ¼·red.
    let (s, u) = (sorted.get_pixel(16, 16).0, unsorted.get_pixel(16, 16).0);
    assert!(s[0] > s[2] && u[2] > u[0], "sorted {s:?}, unsorted {u:?}");
    // The order-independent modes get the order right too (two layers, both peeled).
    for mode in ["depth-peeling", "depth-peeling:2", "weighted-blended"] {
        let image = render(&["--transparency", mode], "oit.png");
        let p = image.get_pixel(16, 16).0;
        assert!(p[0] > p[2], "{mode}: {p:?}");
    }
    for bad in [
        "peeled",
        "depth-peeling:0",
        "depth-peeling:17",
        "depth-peeling:x",
        "unsorted:2",
    ] {
        let out = lucent(
            &[
                "render",
                "panes.ron",
                "--transparency",
                bad,
                "--out",
                "bad.png",
            ],
            &dir,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert!(!dir.join("bad.png").exists(), "{bad} wrote an image");
    }
}
