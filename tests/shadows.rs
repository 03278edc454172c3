//! Shadows (SPEC §9): discs worked out by hand under a light straight down and a point
//! light, every shading model against the reference, grazing light without acne or
//! leaks, a cube meeting its shadow, a camera stepping without the shadow swimming, and
//! the maps the frame re-renders (GPU, both backends; the casters in
//! `shadow_casters.rs`).

use crate::support::accuracy::{check_against_reference, check_all_shadings};
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_render::Renderer;
use lucent_scene::{Camera, Projection, SceneFile, Transform};

/// A white floor (ρ_a = ρ_d = 1, no specular), a ball of radius 0.5 with its centre
/// 1.5 above it, ambient 0.1, the camera low in front; `light` is a RON light.
pub(crate) fn ball_over_floor(light: &str) -> String {
    format!(
        "Scene(
          ambient: (0.1, 0.1, 0.1),
          camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 1.0, 6.0), target: (0.0, 0.2, 0.0)),
          lights: [{light}],
          entities: [
            (name: \"floor\", mesh: Plane(size: 8.0),
             material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (0.0, 0.0, 0.0))),
            (name: \"ball\", mesh: Sphere(radius: 0.5, sectors: 48, stacks: 24), transform: (translation: (0.0, 1.5, 0.0)),
             material: (ambient: (1.0, 0.5, 0.5), diffuse: (1.0, 0.5, 0.5), specular: (0.0, 0.0, 0.0))),
          ],
        )"
    )
}

pub(crate) const W: u32 = 192;
pub(crate) const H: u32 = 144;

/// The camera of [`ball_over_floor`].
fn ball_camera() -> Camera {
    Camera {
        projection: Projection::Perspective {
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 100.0,
        },
        position: Vec3::new(0.0, 1.0, 6.0),
        target: Vec3::new(0.0, 0.2, 0.0),
        ..Camera::default()
    }
}

/// Checks floor points at `radius · k` for k inside and outside the shadow's edge at
/// eight angles: inside the floor shows ambient only (0.1 → 26/255), outside ambient plus
/// `lit(d)` for a point at distance d from the centre, each within 2/255, in the GPU
/// image and in the reference's.
fn check_disc(case: &str, light: &str, radius: f64, lit: impl Fn(f64) -> f64) {
    let ron = ball_over_floor(light);
    let reference = lucent_reference::render(&world(&ron), W, H).unwrap();
    let mut images = vec![("reference".to_owned(), reference.rgba.clone())];
    for backend in backends() {
        let mut w = world(&ron);
        let image = strict(gpu(backend)).render(&mut w, W, H).unwrap();
        images.push((backend.name().to_owned(), image));
    }
    let camera = ball_camera();
    for (inside, k) in [(true, 0.8), (false, 1.2)] {
        for step in 0..8 {
            let angle = step as f64 * std::f64::consts::FRAC_PI_4;
            let d = radius * k;
            let q = Vec3::new((d * angle.cos()) as f32, 0.0, (d * angle.sin()) as f32);
            let at = camera.world_to_screen(q, (W, H)).unwrap();
            let want = if inside { 0.1 } else { 0.1 + lit(d) };
            let want = (255.0 * want.clamp(0.0, 1.0)).round() as i32;
            for (name, image) in &images {
                let got = image.get_pixel(at.x as u32, at.y as u32).0[0] as i32;
                assert!(
                    (got - want).abs() <= 2,
                    "{case} on {name}: floor at {q} (pixel {at}) is {got}, by hand {want} ({})",
                    if inside { "shadowed" } else { "lit" }
                );
            }
        }
    }
}

#[test]
fn a_ball_under_a_light_straight_down_casts_a_disc_of_its_radius() {
    // Parallel rays straight down: the shadow is the ball's equator, radius r = 0.5;
    // the lit floor gets I·(n̂·ŝ) = 0.8.
    check_disc(
        "directional",
        "Directional(direction: (0.0, -1.0, 0.0), intensity: (0.8, 0.8, 0.8), shadows: Some(()))",
        0.5,
        |_| 0.8,
    );
}

#[test]
fn a_ball_under_a_point_light_casts_the_disc_of_its_tangent_cone() {
    // Light at height H = 4 over the centre, ball centre at h = 1.5, r = 0.5: the
    // tangent cone's half-angle β has sin β = r/(H − h), so the shadow's radius on the
    // floor is H·tan β = H·r/√((H − h)² − r²) = 2/√6 ≈ 0.8165. A lit floor point at
    // distance d gets I·(n̂·ŝ) = 0.8·H/√(H² + d²).
    let (big_h, h, r) = (4.0f64, 1.5f64, 0.5f64);
    let radius = big_h * r / ((big_h - h).powi(2) - r * r).sqrt();
    check_disc(
        "point",
        "Point(position: (0.0, 4.0, 0.0), intensity: (0.8, 0.8, 0.8), shadows: Some(()))",
        radius,
        |d| 0.8 * big_h / (big_h * big_h + d * d).sqrt(),
    );
}

/// A floor, a ball, a cube and a two-sided quad under a spot, a point and a directional
/// light, each with shadows.
pub(crate) const THREE_LIGHTS: &str = "Scene(
  ambient: (0.1, 0.1, 0.12),
  camera: (projection: Perspective(fov_y_degrees: 45.0), position: (0.0, 3.0, 6.0), target: (0.0, 0.3, 0.0)),
  lights: [
    Point(position: (1.5, 3.0, 1.0), intensity: (0.6, 0.55, 0.5), attenuation: (1.0, 0.05, 0.02), shadows: Some(())),
    Directional(direction: (-0.4, -1.0, -0.3), intensity: (0.3, 0.3, 0.35), shadows: Some((cascades: 2))),
    Spot(position: (-2.0, 3.0, 1.5), direction: (0.6, -1.0, -0.4), cutoff_degrees: 35.0, exponent: 2.0,
         intensity: (0.6, 0.4, 0.3), shadows: Some((filter: Hard))),
  ],
  entities: [
    (name: \"floor\", mesh: Plane(size: 8.0),
     material: (ambient: (0.6, 0.6, 0.6), diffuse: (0.7, 0.7, 0.7), specular: (0.2, 0.2, 0.2), shininess: 8.0)),
    (name: \"ball\", mesh: Sphere(radius: 0.6, sectors: 32, stacks: 16), transform: (translation: (-0.6, 0.6, 0.0)),
     material: (ambient: (0.8, 0.3, 0.3), diffuse: (0.8, 0.3, 0.3), specular: (0.5, 0.5, 0.5), shininess: 20.0)),
    (name: \"cube\", mesh: Cube(size: 0.8), transform: (translation: (1.0, 0.4, -0.5), rotation_degrees: (0.0, 30.0, 0.0)),
     material: (ambient: (0.3, 0.5, 0.8), diffuse: (0.3, 0.5, 0.8), specular: (0.3, 0.3, 0.3), shininess: 16.0)),
    (name: \"sheet\", mesh: Quad(width: 0.8, height: 0.8), transform: (translation: (0.2, 1.3, 0.8), rotation_degrees: (-60.0, 0.0, 0.0)),
     material: (ambient: (0.4, 0.8, 0.4), diffuse: (0.4, 0.8, 0.4), two_sided: true)),
  ],
)";

#[test]
fn every_shading_model_with_shadows_matches_the_reference_outside_the_band() {
    let scene = SceneFile::parse(THREE_LIGHTS, "three lights").unwrap();
    for report in check_all_shadings("shadows-three-lights", &scene, W, H) {
        assert!(
            report.shadow_band > 0.0,
            "{}: no shadow edge at all",
            report.case
        );
    }
}

/// A floor and a unit cube resting on it under a directional light at `elevation`
/// degrees above the horizon, travelling towards −X, bright enough that the lit floor
/// is ambient + 0.6 at every angle; seen from above.
pub(crate) fn grazing(elevation: f64) -> World {
    grazing_scene(elevation, true)
}

/// [`grazing`], with or without the cube.
fn grazing_scene(elevation: f64, cube: bool) -> World {
    let (s, c) = elevation.to_radians().sin_cos();
    let ron = format!(
        "Scene(
          ambient: (0.1, 0.1, 0.1),
          camera: (projection: Perspective(fov_y_degrees: 50.0), position: (0.5, 5.0, 3.0), target: (-1.0, 0.0, 0.0)),
          lights: [Directional(direction: ({}, {}, 0.0), intensity: ({i}, {i}, {i}), shadows: Some(()))],
          entities: [
            (name: \"floor\", mesh: Plane(size: 12.0),
             material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (0.0, 0.0, 0.0))),
            {}
          ],
        )",
        -c,
        -s,
        if cube {
            "(name: \"cube\", mesh: Cube(size: 1.0), transform: (translation: (0.0, 0.5, 0.0)),
              material: (ambient: (0.5, 0.5, 1.0), diffuse: (0.5, 0.5, 1.0), specular: (0.0, 0.0, 0.0))),"
        } else {
            ""
        },
        i = 0.6 / s
    );
    world(&ron)
}

#[test]
fn grazing_light_from_2_to_88_degrees_leaves_no_acne_or_leak_outside_the_band() {
    // With the automatic bias: lit and shadowed floor differ by 0.6 (153/255), so any
    // acne or leak outside the band is an outlier far past 8/255. The floor alone
    // shadows itself nowhere: no band, and every pixel lit as the equation says (the
    // classic acne case: the receiver is its own caster).
    for elevation in [2.0, 10.0, 30.0, 60.0, 88.0] {
        let alone = check_against_reference(
            &format!("shadows-grazing-alone-{elevation}"),
            || grazing_scene(elevation, false),
            W,
            H,
        );
        for report in alone {
            assert_eq!(report.shadow_band, 0.0, "{}", report.case);
            assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
        }
        let reports = check_against_reference(
            &format!("shadows-grazing-{elevation}"),
            || grazing(elevation),
            W,
            H,
        );
        for report in reports {
            assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
        }
    }
}

#[test]
fn a_cube_resting_on_the_floor_meets_its_shadow_within_a_pixel() {
    // Light 30° above the horizon: the shadow starts at the cube's foot. Floor pixels
    // the exact answer shadows but the GPU lights (a gap, "peter panning") may only lie
    // within one pixel of the cube.
    let reference = lucent_reference::render(&grazing(30.0), W, H).unwrap();
    let cube = 2; // draw index + 1 of the cube (opaque draws in entity order)
    let near_cube = |x: i64, y: i64, reach: i64| {
        (-reach..=reach).any(|dy| {
            (-reach..=reach).any(|dx| {
                let (nx, ny) = (x + dx, y + dy);
                nx >= 0
                    && ny >= 0
                    && nx < W as i64
                    && ny < H as i64
                    && reference.entity[(ny * W as i64 + nx) as usize] == cube
            })
        })
    };
    for backend in backends() {
        let mut w = grazing(30.0);
        let image = strict(gpu(backend)).render(&mut w, W, H).unwrap();
        let mut gap = 0;
        for y in 0..H as i64 {
            for x in 0..W as i64 {
                let i = (y * W as i64 + x) as usize;
                let exact_dark = reference.entity[i] == 1 && reference.linear[i][0] < 0.3;
                let gpu_bright = image.get_pixel(x as u32, y as u32).0[0] > 128;
                if exact_dark && gpu_bright && near_cube(x, y, 4) && !near_cube(x, y, 1) {
                    gap += 1;
                }
            }
        }
        assert_eq!(
            gap,
            0,
            "{}: lit floor pixels between the cube and its shadow",
            backend.name()
        );
    }
}

/// A floor with a ball and a cube seen straight down through an orthographic camera
/// at `x`, under a slanted directional light with two cascades.
fn stepping(x: f32) -> World {
    let mut world = world(
        "Scene(
          ambient: (0.1, 0.1, 0.1),
          lights: [Directional(direction: (-0.5, -1.0, -0.3), intensity: (0.8, 0.8, 0.8), shadows: Some((cascades: 2)))],
          entities: [
            (name: \"floor\", mesh: Plane(size: 12.0),
             material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (0.0, 0.0, 0.0))),
            (name: \"ball\", mesh: Sphere(radius: 0.5, sectors: 32, stacks: 16), transform: (translation: (0.0, 1.0, 0.0)),
             material: (ambient: (1.0, 0.5, 0.5), diffuse: (1.0, 0.5, 0.5), specular: (0.0, 0.0, 0.0))),
            (name: \"cube\", mesh: Cube(size: 0.6), transform: (translation: (1.2, 0.3, 0.8), rotation_degrees: (0.0, 20.0, 0.0)),
             material: (ambient: (0.5, 0.5, 1.0), diffuse: (0.5, 0.5, 1.0), specular: (0.0, 0.0, 0.0))),
          ],
        )",
    );
    let mut q = world.query::<&mut Camera>();
    for mut camera in q.iter_mut(&mut world) {
        *camera = Camera {
            projection: Projection::Orthographic {
                height: 6.0,
                near: 0.1,
                far: 50.0,
            },
            position: Vec3::new(x, 8.0, 0.0),
            target: Vec3::new(x, 0.0, 0.0),
            up: Vec3::NEG_Z,
            ..*camera
        };
    }
    world
}

#[test]
fn a_camera_stepping_over_a_static_scene_does_not_make_the_shadows_swim() {
    // 6 world units over 96 rows: a pixel is 1/16 unit. Moving the camera by k/16 in x
    // moves the image k pixels left. The cascades refit to the camera but snap to whole
    // texels, so they hold the same depths at the same world places: the shifted image
    // is the same image, shadow edges (the band) included. Without the snapping the
    // edges move by fractions of a texel and this fails (checked).
    const SIDE: u32 = 96;
    let pixel = 6.0 / SIDE as f32;
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let first = renderer.render(&mut stepping(0.0), SIDE, SIDE).unwrap();
        let mut world = stepping(0.0);
        renderer.render(&mut world, SIDE, SIDE).unwrap();
        for k in 1..=6u32 {
            let mut q = world.query::<&mut Camera>();
            for mut camera in q.iter_mut(&mut world) {
                camera.position.x = k as f32 * pixel;
                camera.target.x = k as f32 * pixel;
            }
            let image = renderer.render(&mut world, SIDE, SIDE).unwrap();
            let mut swum = Vec::new();
            for y in 0..SIDE {
                for x in k..SIDE {
                    let (was, now) = (first.get_pixel(x, y).0, image.get_pixel(x - k, y).0);
                    if (0..3).any(|c| was[c].abs_diff(now[c]) > 2) {
                        swum.push((x, y, was, now));
                    }
                }
            }
            assert!(
                swum.is_empty(),
                "{} after {k} steps: {} pixels changed, e.g. {:?}",
                backend.name(),
                swum.len(),
                &swum[..swum.len().min(4)]
            );
        }
    }
}

/// A floor, a ball and a box under a spot and a point light with shadows, and a
/// directional light with none.
fn static_stage() -> World {
    world(
        "Scene(
          ambient: (0.1, 0.1, 0.1),
          camera: (position: (0.0, 3.0, 6.0), target: (0.0, 0.0, 0.0)),
          lights: [
            Point(position: (1.0, 3.0, 1.0), intensity: (0.5, 0.5, 0.5), shadows: Some(())),
            Spot(position: (-2.0, 3.0, 1.0), direction: (0.5, -1.0, -0.2), cutoff_degrees: 40.0, intensity: (0.5, 0.5, 0.5), shadows: Some(())),
            Directional(direction: (0.0, -1.0, 0.0), intensity: (0.2, 0.2, 0.2)),
          ],
          entities: [
            (mesh: Plane(size: 8.0)),
            (mesh: Sphere(radius: 0.5), transform: (translation: (0.0, 0.5, 0.0))),
            (mesh: Cube(size: 0.6), transform: (translation: (1.2, 0.3, -0.6))),
          ],
        )",
    )
}

#[test]
fn a_static_scene_under_an_orbiting_camera_renders_no_spot_or_point_map_after_its_first_frame() {
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        let mut world = static_stage();
        renderer.render(&mut world, 96, 72).unwrap();
        let stats = Renderer::stats(&world);
        // The spot's one map and the point light's six faces.
        assert_eq!(stats.shadow_maps_rendered, 7, "{}", backend.name());
        assert!(stats.passes_run.contains(&"shadow"));
        assert!(stats.shadow_casters_drawn > 0);
        for frame in 1..5 {
            let angle = frame as f32 * 0.3;
            let mut q = world.query::<&mut Camera>();
            for mut camera in q.iter_mut(&mut world) {
                camera.position = Vec3::new(6.0 * angle.sin(), 3.0, 6.0 * angle.cos());
            }
            renderer.render(&mut world, 96, 72).unwrap();
            let stats = Renderer::stats(&world);
            assert_eq!(
                stats.shadow_maps_rendered,
                0,
                "{} frame {frame}",
                backend.name()
            );
            assert_eq!(stats.shadow_maps_reused, 7);
            assert!(!stats.passes_run.contains(&"shadow"));
        }
        // A caster that moves inside the point light's view redraws the faces that see
        // it (and the spot's map if it sees it), not all of them.
        let mut q = world.query::<(&mut Transform, &lucent_scene::MeshHandle)>();
        for (mut t, _) in q.iter_mut(&mut world) {
            if t.translation.y == 0.5 {
                t.translation.x += 0.2;
            }
        }
        renderer.render(&mut world, 96, 72).unwrap();
        let stats = Renderer::stats(&world);
        assert!(
            (1..7).contains(&stats.shadow_maps_rendered),
            "{}: {} maps redrawn",
            backend.name(),
            stats.shadow_maps_rendered
        );
    }
}

#[test]
fn cascades_wider_than_the_scene_are_not_redrawn_while_the_camera_orbits() {
    // A sun with two cascades over a ball on an 8 × 8 floor. Seen whole from 14 away,
    // both slices' spheres are wider than the scene's, so both cascades take the
    // scene's sphere: nothing is drawn after the first frame. On a 60 × 60 floor seen
    // from 4 away both slices are the smaller: both cascades follow the camera (the
    // unit test in `lucent_scene::shadow_views` has one of each).
    let stage = |floor: f32| {
        world(&format!(
            "Scene(
              camera: (position: (0.0, 3.0, 14.0), target: (0.0, 0.0, 0.0)),
              lights: [Directional(direction: (0.3, -1.0, -0.2), intensity: (0.8, 0.8, 0.8), shadows: Some((cascades: 2)))],
              entities: [
                (mesh: Plane(size: {floor})),
                (mesh: Sphere(radius: 0.5), transform: (translation: (0.0, 0.5, 0.0))),
              ],
            )"
        ))
    };
    for backend in backends() {
        for (floor, distance, redrawn) in [(8.0, 14.0, 0), (60.0, 4.0, 2)] {
            let mut renderer = strict(gpu(backend));
            let mut world = stage(floor);
            for frame in 0..4 {
                let angle = frame as f32 * 0.3;
                let mut q = world.query::<&mut Camera>();
                for mut camera in q.iter_mut(&mut world) {
                    camera.position =
                        Vec3::new(distance * angle.sin(), 3.0, distance * angle.cos());
                }
                renderer.render(&mut world, 96, 72).unwrap();
                let stats = Renderer::stats(&world);
                let want = if frame == 0 { 2 } else { redrawn };
                assert_eq!(
                    (stats.shadow_maps_rendered, stats.shadow_maps_reused),
                    (want, 2 - want),
                    "{} floor {floor}, frame {frame}",
                    backend.name()
                );
            }
        }
    }
}

#[test]
fn without_a_light_with_shadows_no_shadow_work_runs() {
    let mut unshadowed = world(&ball_over_floor(
        "Directional(direction: (0.0, -1.0, 0.0), intensity: (0.8, 0.8, 0.8))",
    ));
    for backend in backends() {
        let mut renderer = strict(gpu(backend));
        renderer.render(&mut unshadowed, 64, 48).unwrap();
        let stats = Renderer::stats(&unshadowed);
        assert_eq!(stats.shadow_maps_rendered + stats.shadow_maps_reused, 0);
        assert!(!stats.passes_run.contains(&"shadow"));
        assert!(stats.cpu_us.get("prepare_shadow_draws").is_none());
    }
    // Lights with shadows past the fourth are an error in a strict frame.
    let mut five = world(&ball_over_floor(
        &["Point(position: (0.0, 4.0, 0.0), intensity: (0.1, 0.1, 0.1), shadows: Some(()))"; 5]
            .join(", "),
    ));
    let error = strict(gpu(backends()[0]))
        .render(&mut five, 64, 48)
        .unwrap_err();
    assert!(error.to_string().contains("at most 4"), "{error}");
    // Not strict: the first four keep their shadows (six cube faces each), the frame
    // reports the rest.
    let mut forgiving = Renderer::new(gpu(backends()[0]));
    forgiving.render(&mut five, 64, 48).unwrap();
    let stats = Renderer::stats(&five);
    assert_eq!(stats.shadow_maps_rendered, 4 * 6);
    assert!(
        stats
            .skipped
            .iter()
            .any(|s| s.entity == "the scene's lights"),
        "{:?}",
        stats.skipped
    );
}

#[test]
fn entities_that_do_not_cast_or_do_not_receive_leave_the_floor_lit() {
    // The ball over the floor of the directional disc test: without casting, or with a
    // floor that does not receive, the floor under the ball is lit (0.9 → 230).
    let light =
        "Directional(direction: (0.0, -1.0, 0.0), intensity: (0.8, 0.8, 0.8), shadows: Some(()))";
    let camera = ball_camera();
    let under = camera
        .world_to_screen(Vec3::new(0.2, 0.0, 0.1), (W, H))
        .unwrap();
    for (entity, flag) in [("ball", "casts_shadows"), ("floor", "receives_shadows")] {
        let ron = ball_over_floor(light).replace(
            &format!("(name: \"{entity}\","),
            &format!("(name: \"{entity}\", {flag}: false,"),
        );
        assert!(ron.contains(flag));
        let mut images = vec![lucent_reference::render(&world(&ron), W, H).unwrap().rgba];
        for backend in backends() {
            images.push(strict(gpu(backend)).render(&mut world(&ron), W, H).unwrap());
        }
        for image in &images {
            let got = image.get_pixel(under.x as u32, under.y as u32).0[0];
            assert!(
                got.abs_diff(230) <= 2,
                "{entity} {flag}: false: floor is {got}"
            );
        }
    }
}
