//! The accuracy matrix: flat, Gouraud and Phong × seven scenes, every GPU image held to
//! the CPU reference by SPEC §5 on Vulkan and GL (see `support::accuracy`).

use crate::support::accuracy::check_all_shadings;
use lucent_scene::SceneFile;

const W: u32 = 160;
const H: u32 = 120;

fn parse(text: &str) -> SceneFile {
    SceneFile::parse(text, "accuracy scene").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn showcase() {
    let scene = lucent_scene::showcase::showcase().unwrap_or_else(|e| panic!("{e}"));
    check_all_shadings("showcase", &scene, W, H);
}

#[test]
fn point_light_close_to_the_surface() {
    // The light is 0.25 from the sphere's surface: s changes fast across each triangle.
    check_all_shadings(
        "close-light",
        &parse(
            r#"Scene(ambient: (0.05, 0.05, 0.05),
            camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 0.0, 4.0)),
            lights: [Point(position: (0.3, 0.4, 1.2), intensity: (1.0, 0.9, 0.8))],
            entities: [(mesh: Sphere(radius: 1.0, sectors: 48, stacks: 24),
                material: (ambient: (0.5, 0.5, 0.5), diffuse: (0.7, 0.5, 0.3), specular: (0.6, 0.6, 0.6), shininess: 24.0))])"#,
        ),
        W,
        H,
    );
}

#[test]
fn high_shininess_and_zero_shininess() {
    check_all_shadings(
        "shininess",
        &parse(
            r#"Scene(ambient: (0.1, 0.1, 0.1),
            camera: (projection: Perspective(fov_y_degrees: 35.0), position: (0.0, 0.5, 6.0)),
            lights: [Point(position: (2.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0))],
            entities: [
              (mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32), transform: (translation: (-1.2, 0.0, 0.0)),
               material: (diffuse: (0.3, 0.3, 0.8), specular: (1.0, 1.0, 1.0), shininess: 200.0)),
              (mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32), transform: (translation: (1.2, 0.0, 0.0)),
               material: (diffuse: (0.3, 0.8, 0.3), specular: (0.3, 0.3, 0.3), shininess: 0.0)),
            ])"#,
        ),
        W,
        H,
    );
}

#[test]
fn grazing_light() {
    // ŝ = (√(1 − 0.01²), 0.01, 0): ŝ·m̂ = 0.01 on the plane, lit with I_s = 20 so the
    // diffuse term (20 · 0.01 · ρ_d) is visible.
    check_all_shadings(
        "grazing",
        &parse(
            r#"Scene(
            camera: (projection: Perspective(fov_y_degrees: 50.0), position: (0.0, 3.0, 4.0)),
            lights: [Directional(direction: (-0.99995, -0.01, 0.0), intensity: (20.0, 20.0, 20.0))],
            entities: [
              (mesh: Plane(size: 6.0), material: (ambient: (0.0, 0.0, 0.0), diffuse: (0.9, 0.7, 0.5),
                 specular: (0.5, 0.5, 0.5), shininess: 8.0)),
              (mesh: Sphere(radius: 0.7, sectors: 32, stacks: 16), transform: (translation: (0.0, 0.7, 0.0)),
                 material: (diffuse: (0.04, 0.04, 0.04), specular: (0.02, 0.02, 0.02), shininess: 4.0)),
            ])"#,
        ),
        W,
        H,
    );
}

#[test]
fn coloured_lights_whose_sum_clamps() {
    check_all_shadings(
        "clamping",
        &parse(
            r#"Scene(ambient: (0.3, 0.3, 0.3),
            camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 1.0, 6.0)),
            lights: [
              Point(position: (-3.0, 2.0, 3.0), intensity: (1.5, 0.2, 0.2)),
              Point(position: (3.0, 2.0, 3.0), intensity: (0.2, 1.5, 0.2)),
              Point(position: (0.0, -3.0, 3.0), intensity: (0.2, 0.2, 1.5)),
              Directional(direction: (0.0, 0.0, -1.0), intensity: (0.6, 0.6, 0.6)),
            ],
            entities: [
              (mesh: Sphere(radius: 1.0, sectors: 40, stacks: 20), transform: (translation: (-1.2, 0.0, 0.0)),
               material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (1.0, 1.0, 1.0), shininess: 10.0)),
              (mesh: Cube(size: 1.4), transform: (translation: (1.3, 0.0, 0.0), rotation_degrees: (30.0, 40.0, 10.0)),
               material: (ambient: (0.8, 0.8, 0.8), diffuse: (0.9, 0.9, 0.9), specular: (1.0, 1.0, 1.0), shininess: 5.0)),
            ])"#,
        ),
        W,
        H,
    );
}

#[test]
fn orthographic_and_perspective_cameras() {
    for (name, projection) in [
        (
            "orthographic",
            "Orthographic(height: 4.0, near: 0.1, far: 50.0)",
        ),
        (
            "perspective",
            "Perspective(fov_y_degrees: 60.0, near: 0.5, far: 50.0)",
        ),
    ] {
        check_all_shadings(
            name,
            &parse(&format!(
                r#"Scene(ambient: (0.1, 0.1, 0.1),
                camera: (projection: {projection}, position: (3.0, 2.0, 4.0)),
                lights: [Point(position: (2.0, 4.0, 3.0), intensity: (0.9, 0.9, 0.9)),
                         Directional(direction: (1.0, -1.0, -0.5), intensity: (0.3, 0.3, 0.3))],
                entities: [
                  (mesh: Cube(size: 1.2), transform: (translation: (-0.9, 0.0, 0.0), rotation_degrees: (0.0, 20.0, 0.0)),
                   material: (ambient: (0.9, 0.3, 0.3), diffuse: (0.9, 0.3, 0.3), specular: (0.4, 0.4, 0.4), shininess: 12.0)),
                  (mesh: Sphere(radius: 0.8, sectors: 24, stacks: 12), transform: (translation: (0.9, 0.0, 0.0)),
                   material: (ambient: (0.3, 0.3, 0.9), diffuse: (0.3, 0.3, 0.9), specular: (0.8, 0.8, 0.8), shininess: 40.0)),
                  (mesh: Plane(size: 5.0), transform: (translation: (0.0, -0.8, 0.0))),
                ])"#
            )),
            W,
            H,
        );
    }
}

#[test]
fn non_uniformly_scaled_sphere_uses_the_normal_matrix() {
    check_all_shadings(
        "non-uniform-scale",
        &parse(
            r#"Scene(ambient: (0.1, 0.1, 0.1),
            camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 0.0, 6.0)),
            lights: [Point(position: (3.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0))],
            entities: [(mesh: Sphere(radius: 1.0, sectors: 48, stacks: 24),
                transform: (rotation_degrees: (0.0, 0.0, 30.0), scale: (2.0, 0.6, 1.0)),
                material: (ambient: (0.4, 0.6, 0.4), diffuse: (0.4, 0.6, 0.4), specular: (0.9, 0.9, 0.9), shininess: 30.0))])"#,
        ),
        W,
        H,
    );
}
