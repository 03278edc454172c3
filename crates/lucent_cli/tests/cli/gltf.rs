//! `lucent render MODEL` and `lucent inspect MODEL` on the Khronos samples, and their
//! errors on bad models.

use super::{gpu_backends, lucent, lucent_ok, scratch};
use std::path::{Path, PathBuf};

fn samples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf-samples")
}

fn sample_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(samples())
        .expect("the samples folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".gltf"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "samples missing: {names:?}");
    names
}

#[test]
fn inspect_json_reports_every_sample() {
    let dir = scratch("inspect");
    for name in sample_names() {
        let path = samples().join(&name);
        let (stdout, _) = lucent_ok(&["inspect", path.to_str().unwrap(), "--json"], &dir, &name);
        let json: serde_json::Value =
            serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{name}: {e}: {stdout}"));
        for key in [
            "entities",
            "meshes",
            "triangles",
            "materials",
            "textures",
            "lights",
            "cameras",
        ] {
            assert!(json[key].is_u64(), "{name}: `{key}` missing in {json}");
        }
        let bounds = &json["bounds"];
        for corner in ["min", "max"] {
            let v = bounds[corner]
                .as_array()
                .unwrap_or_else(|| panic!("{name}: {json}"));
            assert_eq!(v.len(), 3, "{name}: bounds.{corner}");
        }
        assert!(json["triangles"].as_u64().unwrap() >= 1, "{name}");
    }
    // Worked by hand from Box.gltf: one mesh of 12 triangles under two nodes (the
    // matrix node turns Z-up into Y-up), a unit cube centred at the origin.
    let (stdout, _) = lucent_ok(
        &[
            "inspect",
            samples().join("Box.gltf").to_str().unwrap(),
            "--json",
        ],
        &dir,
        "Box",
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["triangles"], 12);
    assert_eq!(json["meshes"], 1);
    for (corner, sign) in [("min", -1.0), ("max", 1.0)] {
        for c in json["bounds"][corner].as_array().unwrap() {
            assert!((c.as_f64().unwrap() - 0.5 * sign).abs() < 1e-5, "{json}");
        }
    }
}

#[test]
fn render_writes_an_image_of_every_sample_on_every_backend() {
    let dir = scratch("render-gltf");
    for backend in gpu_backends() {
        for name in sample_names() {
            let path = samples().join(&name);
            let out = dir.join(format!("{name}-{backend}.png"));
            lucent_ok(
                &[
                    "render",
                    path.to_str().unwrap(),
                    "--backend",
                    &backend,
                    "--width",
                    "64",
                    "--height",
                    "48",
                    "--out",
                    out.to_str().unwrap(),
                ],
                &dir,
                &format!("{name} on {backend}"),
            );
            let image = image::open(&out).expect("a PNG").to_rgba8();
            assert_eq!(image.dimensions(), (64, 48), "{name}");
            let first = image.get_pixel(0, 0).0;
            assert!(
                image.pixels().any(|p| p.0 != first),
                "{name} on {backend}: nothing drawn"
            );
        }
    }
}

#[test]
fn output_lighting_and_shading_flags_apply_to_models() {
    let dir = scratch("gltf-flags");
    let path = samples().join("BoxTextured.gltf");
    let render = |extra: &[&str], out: &str| {
        let mut args = vec!["render", path.to_str().unwrap(), "--backend", "reference"];
        args.extend_from_slice(&["--width", "48", "--height", "36", "--out", out]);
        args.extend_from_slice(extra);
        lucent_ok(&args, &dir, &format!("{extra:?}"));
        image::open(dir.join(out)).expect("a PNG").to_rgba8()
    };
    let srgb = render(&[], "srgb.png");
    let linear = render(&["--output", "linear"], "linear.png");
    // sRGB encoding brightens every mid-tone: the centre pixel is brighter in srgb.png.
    let (a, b) = (srgb.get_pixel(24, 18).0, linear.get_pixel(24, 18).0);
    assert!(a[0] as u32 + a[1] as u32 + a[2] as u32 > b[0] as u32 + b[1] as u32 + b[2] as u32);
    let flat = render(&["--shading", "flat", "--lighting", "phong"], "flat.png");
    assert_ne!(
        flat.as_raw(),
        srgb.as_raw(),
        "the overrides changed nothing"
    );
    let bad = lucent(
        &["render", path.to_str().unwrap(), "--lighting", "toon"],
        &dir,
    );
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn bad_models_exit_2_naming_the_file_and_write_nothing() {
    let dir = scratch("bad-gltf");
    let cases: [(&str, &[u8], &str); 4] = [
        ("json.gltf", b"{ \"asset\": ", "json.gltf"),
        ("truncated.glb", b"glTF\x02\x00\x00\x00\xff\x00\x00\x00", "truncated.glb"),
        (
            "buffer.gltf",
            br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"missing.bin"}]}"#,
            "missing.bin",
        ),
        (
            "web.gltf",
            br#"{"asset":{"version":"2.0"},"buffers":[{"byteLength":12,"uri":"https://example.com/x.bin"}]}"#,
            "https",
        ),
    ];
    for (file, bytes, needle) in cases {
        std::fs::write(dir.join(file), bytes).unwrap();
        for command in [
            vec!["render", file, "--backend", "reference", "--out", "out.png"],
            vec!["inspect", file, "--json"],
        ] {
            let out = lucent(&command, &dir);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{command:?}: {stderr}");
            assert!(
                stderr.contains("lucent: error:") && stderr.contains(needle),
                "{command:?}: `{needle}` missing in {stderr}"
            );
            assert!(!dir.join("out.png").exists(), "{command:?} wrote an image");
        }
    }
}

#[test]
fn time_and_animation_pose_models_and_are_refused_elsewhere() {
    let dir = scratch("gltf-time");
    let model = samples().join("BoxAnimated.gltf");
    let model = model.to_str().unwrap();
    // Worked out by hand in lucent_gltf's animation tests: at 1.875 s the inner box is
    // lifted by 2.52 and turned 90° about X, so the top is at 2.52 + 0.33504.
    let (stdout, _) = lucent_ok(
        &["inspect", model, "--json", "--time", "1.875"],
        &dir,
        "inspect --time",
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let top = json["bounds"]["max"][1].as_f64().unwrap();
    assert!((top - 2.85504).abs() < 1e-4, "{json}");
    // The same time plus one loop (3.70833 s) poses the same.
    let (looped, _) = lucent_ok(
        &[
            "inspect",
            model,
            "--json",
            "--time",
            "5.58333",
            "--animation",
            "0",
        ],
        &dir,
        "inspect --time looped",
    );
    let looped: serde_json::Value = serde_json::from_str(&looped).unwrap();
    let again = looped["bounds"]["max"][1].as_f64().unwrap();
    assert!((again - top).abs() < 1e-3, "{looped}");
    lucent_ok(
        &[
            "render",
            model,
            "--backend",
            "reference",
            "--time",
            "1.875",
            "--width",
            "32",
            "--height",
            "24",
            "--out",
            "posed.png",
        ],
        &dir,
        "render --time",
    );
    // The file is BoxAnimated posed at 1.875 s, as the library poses and the reference
    // draws it.
    let posed = image::open(dir.join("posed.png"))
        .expect("a PNG")
        .to_rgba8();
    let mut world = bevy_ecs::world::World::new();
    let pose = lucent::gltf_world::Pose {
        animation: None,
        time: 1.875,
    };
    lucent::gltf_world::model_world(
        std::path::Path::new(model),
        &Default::default(),
        &pose,
        &mut world,
    )
    .expect("BoxAnimated loads");
    let expected = lucent::reference::render(&world, 32, 24).expect("the reference draws it");
    assert!(
        posed == expected.rgba,
        "render --time 1.875 wrote another image than the model posed at 1.875 s"
    );
    for args in [
        vec!["render", model, "--animation", "walk", "--out", "x.png"],
        vec!["inspect", model, "--time", "NaN"],
        vec![
            "render",
            samples().join("Box.gltf").to_str().unwrap(),
            "--animation",
            "0",
            "--out",
            "x.png",
        ],
    ] {
        let out = lucent(&args, &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("lucent: error:"), "{args:?}: {stderr}");
        assert!(!dir.join("x.png").exists());
    }
}

#[test]
fn inspect_bounds_a_skinned_and_a_morphed_model_as_posed() {
    let dir = scratch("gltf-deform");
    let folder = samples().join("../gltf-deform");
    // Worked out by hand in lucent_gltf's deform tests: at 0.5 s the elbow is turned
    // 45°, so the strip's tip (x = 2, joint 1 only) goes from (2, ±¼) to
    // (1 + cos 45° ∓ ¼ sin 45°, sin 45° ± ¼ cos 45°): the top is at 5/4 · sin 45°.
    let strip = folder.join("SkinnedStrip.gltf");
    let (stdout, _) = lucent_ok(
        &[
            "inspect",
            strip.to_str().unwrap(),
            "--json",
            "--time",
            "0.5",
        ],
        &dir,
        "inspect skinned",
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let top = json["bounds"]["max"][1].as_f64().unwrap();
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((top - 1.25 * h).abs() < 1e-5, "{json}");
    let right = json["bounds"]["max"][0].as_f64().unwrap();
    assert!((right - (1.0 + h + 0.25 * h)).abs() < 1e-5, "{json}");
    // The morph weight at 0.5 s is ½: the moved corner at y = 1 + ½ · ½.
    let quad = folder.join("MorphQuad.gltf");
    let (stdout, _) = lucent_ok(
        &["inspect", quad.to_str().unwrap(), "--json", "--time", "0.5"],
        &dir,
        "inspect morphed",
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let top = json["bounds"]["max"][1].as_f64().unwrap();
    assert!((top - 1.25).abs() < 1e-6, "{json}");
}

#[test]
fn no_time_means_the_first_animation_at_zero_for_inspect_and_render_alike() {
    // MorphQuad's rest weight is 0.25 and its animation starts at weight 0, so its 0 s
    // pose is not its rest pose: vertex (1, 1) sits 0.25 · 0.5 lower at 0 s.
    let dir = scratch("gltf-no-time");
    let model =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/gltf-deform/MorphQuad.gltf");
    let model = model.to_str().unwrap();
    let (plain, _) = lucent_ok(&["inspect", model, "--json"], &dir, "inspect");
    let (zero, _) = lucent_ok(
        &["inspect", model, "--json", "--time", "0"],
        &dir,
        "inspect --time 0",
    );
    let bounds =
        |text: &str| serde_json::from_str::<serde_json::Value>(text).unwrap()["bounds"].clone();
    assert_eq!(bounds(&plain), bounds(&zero));
    let rest = lucent::gltf::Model::load(Path::new(model), &Default::default())
        .unwrap()
        .summary()
        .bounds
        .unwrap();
    let top = bounds(&plain)["max"][1].as_f64().unwrap();
    assert!(
        (top - 1.0).abs() < 1e-6,
        "0 s: weight 0, top at y = 1: {top}"
    );
    assert!(
        (rest.max[1] as f64 - 1.125).abs() < 1e-6,
        "rest: weight 0.25: {:?}",
        rest.max
    );
    for (out, time) in [("plain.png", None), ("zero.png", Some("0"))] {
        let mut args = vec![
            "render",
            model,
            "--backend",
            "reference",
            "--width",
            "32",
            "--height",
            "24",
            "--out",
            out,
        ];
        if let Some(t) = time {
            args.extend(["--time", t]);
        }
        lucent_ok(&args, &dir, "render");
    }
    assert_eq!(
        std::fs::read(dir.join("plain.png")).unwrap(),
        std::fs::read(dir.join("zero.png")).unwrap()
    );
}

#[test]
fn a_scene_file_poses_its_models_and_prints_their_import_warnings() {
    let dir = scratch("gltf-scene-pose");
    let boxed = samples().join("BoxAnimated.gltf");
    let multi = Path::new(env!("CARGO_MANIFEST_DIR")).join(
        "../../tests/data/gltf-materials/TextureTransformMultiTest/TextureTransformMultiTest.gltf",
    );
    let scene = |pose: &str| {
        format!(
            r#"Scene(camera: (position: (0.0, 1.5, 9.0)), lights: [Directional(direction: (0.0, -1.0, -1.0), intensity: (1.0, 1.0, 1.0))],
            entities: [(mesh: Gltf({:?}){pose}), (mesh: Gltf({:?}), transform: (translation: (3.0, 0.0, 0.0)))])"#,
            boxed.display().to_string(),
            multi.display().to_string()
        )
    };
    for (name, pose) in [
        ("rest.ron", ""),
        ("posed.ron", ", pose: (time: 1.875)"),
        (
            "named.ron",
            r#", pose: (animation: Some("0"), time: 1.875)"#,
        ),
    ] {
        std::fs::write(dir.join(name), scene(pose)).unwrap();
        let png = name.replace(".ron", ".png");
        let (_, stderr) = lucent_ok(
            &[
                "render",
                name,
                "--backend",
                "reference",
                "--width",
                "48",
                "--height",
                "32",
                "--out",
                &png,
            ],
            &dir,
            name,
        );
        assert!(
            stderr.contains(
                "TextureTransformMultiTest.gltf: extension KHR_materials_clearcoat is not supported"
            ),
            "{name}: {stderr}"
        );
    }
    let read = |n: &str| std::fs::read(dir.join(n)).unwrap();
    // The posed box moved: its image differs from the t = 0 one; naming animation 0 is
    // the same as naming none.
    assert_ne!(read("rest.png"), read("posed.png"));
    assert_eq!(read("posed.png"), read("named.png"));
    // A pose on a primitive, an unknown animation and a non-finite time are errors
    // naming the field.
    for (pose, needle) in [
        ("", "pose"),
        (
            r#", pose: (animation: Some("walk"))"#,
            "no animation `walk`",
        ),
        (", pose: (time: inf)", "pose.time"),
    ] {
        let text = if pose.is_empty() {
            "Scene(entities: [(mesh: Cube(), pose: (time: 1.0))])".to_owned()
        } else {
            scene(pose)
        };
        std::fs::write(dir.join("bad.ron"), text).unwrap();
        let out = lucent(
            &[
                "render",
                "bad.ron",
                "--backend",
                "reference",
                "--out",
                "bad.png",
            ],
            &dir,
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("entities[0].pose"), "the field: {stderr}");
        assert!(stderr.contains(needle), "{needle}: {stderr}");
        assert!(!dir.join("bad.png").exists());
    }
}

#[test]
fn camera_yaw_and_pitch_turn_the_framing_camera_and_are_checked() {
    let dir = scratch("gltf-yaw");
    let model = samples().join("BoxTextured.gltf");
    let model = model.to_str().unwrap();
    lucent_ok(
        &[
            "render",
            model,
            "--backend",
            "reference",
            "--width",
            "48",
            "--height",
            "32",
            "--camera-yaw",
            "-150",
            "--camera-pitch",
            "60",
            "--out",
            "turned.png",
        ],
        &dir,
        "render --camera-yaw",
    );
    let turned = image::open(dir.join("turned.png")).unwrap().to_rgba8();
    // The library frames the same way from there, for the image's aspect.
    let framing = lucent::gltf::Framing {
        yaw_degrees: -150.0,
        pitch_degrees: 60.0,
        aspect: 48.0 / 32.0,
    };
    let mut world = bevy_ecs::world::World::new();
    lucent::gltf_world::model_world_framed(
        Path::new(model),
        &Default::default(),
        &Default::default(),
        &framing,
        &mut world,
    )
    .unwrap();
    let camera = *world
        .query::<&lucent::scene::Camera>()
        .single(&world)
        .unwrap();
    let from = (camera.position - camera.target).normalize();
    let (y, p) = ((-150.0f32).to_radians(), 60.0f32.to_radians());
    let want = lucent::scene::glam::Vec3::new(p.cos() * y.sin(), p.sin(), p.cos() * y.cos());
    assert!(from.abs_diff_eq(want, 1e-5), "{from} vs {want}");
    let expected = lucent::reference::render(&world, 48, 32).unwrap();
    assert!(
        turned == expected.rgba,
        "render --camera-yaw drew another view"
    );
    for (args, needle) in [
        (
            vec!["render", model, "--camera-pitch", "90", "--out", "x.png"],
            "--camera-pitch",
        ),
        (
            vec!["render", model, "--camera-yaw", "NaN", "--out", "x.png"],
            "--camera-yaw",
        ),
        (
            vec!["render", "--camera-yaw", "10", "--out", "x.png"],
            "apply to glTF models",
        ),
    ] {
        let out = lucent(&args, &dir);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
        assert!(!dir.join("x.png").exists());
    }
}

#[test]
fn inspect_lists_extensions_used_unsupported_and_the_warnings() {
    let dir = scratch("gltf-extensions");
    let model = Path::new(env!("CARGO_MANIFEST_DIR")).join(
        "../../tests/data/gltf-materials/TextureTransformMultiTest/TextureTransformMultiTest.gltf",
    );
    let (stdout, stderr) = lucent_ok(
        &["inspect", model.to_str().unwrap(), "--json"],
        &dir,
        "inspect",
    );
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let list = |key: &str| -> Vec<String> {
        json[key]
            .as_array()
            .unwrap_or_else(|| panic!("{key} missing: {json}"))
            .iter()
            .map(|v| v.as_str().unwrap().to_owned())
            .collect()
    };
    assert_eq!(
        list("extensions_used"),
        [
            "KHR_texture_transform",
            "KHR_materials_unlit",
            "KHR_materials_clearcoat"
        ]
    );
    assert_eq!(list("extensions_unsupported"), ["KHR_materials_clearcoat"]);
    let warnings = list("warnings");
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(stderr.contains(&warnings[0]), "{stderr}");
    // A file requiring an extension Lucent lacks is an error naming it.
    let text = std::fs::read_to_string(&model).unwrap().replace(
        "\"extensionsRequired\" : [",
        "\"extensionsRequired\" : [ \"KHR_draco_mesh_compression\",",
    );
    assert!(
        text.contains("KHR_draco_mesh_compression"),
        "the file's layout changed"
    );
    // (Refused before any buffer is read, so the copy needs none of the model's files.)
    let copy = dir.join("required-draco.gltf");
    std::fs::write(&copy, text).unwrap();
    let out = lucent(&["inspect", copy.to_str().unwrap()], &dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(
            "requires glTF extensions Lucent does not implement: KHR_draco_mesh_compression"
        ),
        "{stderr}"
    );
}
