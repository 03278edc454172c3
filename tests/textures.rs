//! Diffuse textures and vertex colours (see `lucent_scene::Material` for where each
//! modulates ρ_a and ρ_d), against the reference on every backend, plus the loading
//! errors.

use crate::support::accuracy::{check_against_reference, check_all_shadings};
use crate::support::{output_dir, render_each, rgb, to_u8};
use bevy_ecs::world::World;
use lucent_scene::SceneFile;

/// A 16×16 RGB pattern with smooth gradients and hard texel edges.
fn write_texture(dir: &std::path::Path) {
    let image = image::RgbaImage::from_fn(16, 16, |x, y| {
        let checker = if (x / 4 + y / 4) % 2 == 0 { 255 } else { 60 };
        image::Rgba([(x * 16) as u8, checker, (y * 16) as u8, 255])
    });
    image
        .save(dir.join("pattern.png"))
        .expect("write the test texture");
}

fn load(dir: &std::path::Path, text: &str) -> SceneFile {
    let path = dir.join("scene.ron");
    std::fs::write(&path, text).expect("write the scene");
    SceneFile::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn textured_cube_and_sphere_match_the_reference() {
    let dir = output_dir("textures-input");
    write_texture(&dir);
    let scene = load(
        &dir,
        r#"Scene(ambient: (0.3, 0.3, 0.3),
        camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 1.5, 5.0)),
        lights: [Point(position: (2.0, 3.0, 4.0), intensity: (0.9, 0.9, 0.9))],
        entities: [
          (mesh: Cube(size: 1.5), transform: (translation: (-1.1, 0.0, 0.0), rotation_degrees: (15.0, 35.0, 0.0)),
           material: (ambient: (1.0, 1.0, 1.0), diffuse: (0.9, 0.9, 0.9), specular: (0.5, 0.5, 0.5), shininess: 16.0,
                      diffuse_texture: "pattern.png")),
          (mesh: Sphere(radius: 0.9, sectors: 32, stacks: 16), transform: (translation: (1.1, 0.0, 0.0)),
           material: (ambient: (1.0, 1.0, 1.0), diffuse: (0.9, 0.9, 0.9), diffuse_texture: "pattern.png")),
        ])"#,
    );
    assert_eq!(scene.textures.len(), 1, "one file, loaded once");
    check_all_shadings("textured", &scene, 160, 120);
}

#[test]
fn unlit_textured_quad_shows_texel_centres_exactly() {
    // A 16×16 texture on a quad covering 80×80 pixels: each texel spans 5×5 pixels, so
    // the centre of pixel 5k + 2 is u = (5k + 2.5)/80 = (k + ½)/16, a texel centre, where
    // the bilinear mix returns the texel itself.
    let dir = output_dir("textures-unlit");
    write_texture(&dir);
    let text = r#"Scene(camera: (projection: Orthographic(height: 2.0, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
        entities: [(mesh: Quad(width: 2.0, height: 2.0),
            material: (diffuse: (1.0, 1.0, 1.0), unlit: true, diffuse_texture: "pattern.png"))])"#;
    std::fs::write(dir.join("scene.ron"), text).expect("write the scene");
    let scene = SceneFile::load(&dir.join("scene.ron")).unwrap_or_else(|e| panic!("{e}"));
    let texels = image::open(dir.join("pattern.png"))
        .expect("readable")
        .to_rgba8();
    for backend in crate::support::backends() {
        let mut world = World::new();
        scene.spawn(&mut world);
        let image = crate::support::render(backend, &mut world, 80, 80);
        for j in 0..16 {
            for k in 0..16 {
                let want = texels.get_pixel(k, j).0;
                let got = rgb(&image, 5 * k + 2, 5 * j + 2);
                let d = (0..3).map(|c| got[c].abs_diff(want[c])).max().unwrap_or(0);
                assert!(
                    d <= 1,
                    "{}: texel ({k}, {j}) {got:?} vs {want:?}",
                    backend.name()
                );
            }
        }
    }
}

#[test]
fn vertex_colours_modulate_ambient_and_diffuse() {
    // A triangle with red, green and blue corners, ambient only: every pixel is the
    // interpolated colour times ρ_a (flat: the first vertex's, red).
    let text = |shading: &str| {
        format!(
            r#"Scene(ambient: (1.0, 1.0, 1.0),
            camera: (projection: Orthographic(height: 2.0, near: 0.1, far: 10.0), position: (0.0, 0.0, 5.0)),
            lights: [Directional(direction: (0.3, -0.2, -1.0), intensity: (0.4, 0.4, 0.4))],
            entities: [(mesh: Triangles(positions: [(-0.9, -0.9, 0.0), (0.9, -0.9, 0.0), (0.0, 0.9, 0.0)],
                                        normals: [(0.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)],
                                        colors: [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]),
                material: (ambient: (0.5, 0.5, 0.5), diffuse: (0.5, 0.5, 0.5), specular: (0.3, 0.3, 0.3), shininess: 4.0,
                           shading: {shading}))])"#
        )
    };
    for shading in ["Flat", "Gouraud", "Phong"] {
        let scene = SceneFile::parse(&text(shading), "colours").unwrap_or_else(|e| panic!("{e}"));
        let make = || {
            let mut world = World::new();
            scene.spawn(&mut world);
            world
        };
        check_against_reference(
            &format!("vertex-colours-{}", shading.to_lowercase()),
            make,
            64,
            64,
        );
    }
    // Flat, by hand: the first vertex is red, so green and blue are 0 everywhere except
    // the specular term (0.3 · 0.4 · (r̂·v̂)⁴, the same for every channel).
    let s = glam::DVec3::new(-0.3, 0.2, 1.0).normalize();
    let rv = (-s + 2.0 * s.z * glam::DVec3::Z).normalize().z;
    let spec = 0.3 * 0.4 * rv.powi(4);
    let red = 0.5 + 0.4 * 0.5 * s.z + spec;
    let want = to_u8([red, spec, spec]);
    for (backend, image) in render_each(&text("Flat"), 64, 64) {
        let got = rgb(&image, 32, 40);
        assert!(
            crate::support::channel_distance(got, want) <= 1,
            "{backend}: {got:?} vs {want:?}"
        );
    }
}

#[test]
fn unreadable_or_undecodable_textures_are_load_errors_naming_the_file() {
    let dir = output_dir("textures-errors");
    std::fs::write(dir.join("broken.png"), b"not a png at all").expect("write");
    let scene = |texture: &str, mesh: &str| {
        format!("Scene(entities: [(mesh: {mesh}, material: (diffuse_texture: \"{texture}\"))])")
    };
    for (text, needles) in [
        (
            scene("missing.png", "Cube()"),
            vec!["missing.png", "entities[0].material.diffuse_texture"],
        ),
        (scene("broken.png", "Cube()"), vec!["broken.png", "decode"]),
        (
            scene(
                "broken.png",
                "Triangles(positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)])",
            ),
            vec!["no texture coordinates"],
        ),
    ] {
        std::fs::write(dir.join("scene.ron"), &text).expect("write");
        let error = SceneFile::load(&dir.join("scene.ron"))
            .expect_err("must fail")
            .to_string();
        for needle in needles {
            assert!(error.contains(needle), "`{needle}` missing in: {error}");
        }
    }
    let e = SceneFile::parse(
        "Scene(entities: [(mesh: Triangles(positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)], colors: [(1.0, 0.0, 0.0)]))])",
        "t",
    )
    .expect_err("colour count")
    .to_string();
    assert!(e.contains("1 colours for 3 vertices"), "{e}");
}
