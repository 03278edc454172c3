//! Shadow casters (SPEC §9): a `Mask` caster's cut-out, translucent panes (by hand and
//! against the reference), skinned and morphed casters at two poses (GPU, both
//! backends).

use crate::shadows::{H, W};
use crate::support::accuracy::check_against_reference;
use crate::support::{backends, gpu, strict, world};
use bevy_ecs::world::World;
use glam::Vec3;
use lucent_scene::{
    AlphaMode, Camera, DirectionalLight, Material, Meshes, Projection, Shading, ShadowSettings,
    Texture, Textures, Transform, primitives,
};

/// A floor under a directional light with a `Mask(0.5)` quad above it whose texture's
/// alpha is a 4 × 4 checkerboard: the shadow is the board's opaque squares.
pub(crate) fn masked_board() -> World {
    let mut world = World::new();
    let mut meshes = Meshes::default();
    let floor = meshes.add(primitives::plane(6.0).unwrap());
    let quad = meshes.add(primitives::quad(1.6, 1.6).unwrap());
    let rgba: Vec<u8> = (0..16)
        .flat_map(|i| {
            let opaque = (i % 4 + i / 4) % 2 == 0;
            [230, 200, 60, if opaque { 255 } else { 0 }]
        })
        .collect();
    let texture = Texture::new("board", 4, 4, rgba)
        .unwrap()
        .with_sampler(lucent_scene::Sampler {
            mag_filter: lucent_scene::Filter::Nearest,
            min_filter: lucent_scene::Filter::Nearest,
            mipmap_filter: None,
            ..Default::default()
        });
    let mut textures = Textures::default();
    let board = textures.add(texture);
    world.insert_resource(meshes);
    world.insert_resource(textures);
    world.insert_resource(lucent_scene::Ambient(Vec3::splat(0.1)));
    world.spawn(Camera {
        position: Vec3::new(0.0, 4.0, 3.5),
        target: Vec3::new(0.0, 0.0, 0.0),
        ..Camera::default()
    });
    world.spawn(
        DirectionalLight {
            direction: Vec3::new(0.2, -1.0, -0.1),
            intensity: Vec3::splat(0.8),
            shadows: None,
        }
        .with_shadows(ShadowSettings::default()),
    );
    world.spawn((floor, Material::colored(Vec3::splat(0.8), Shading::Phong)));
    world.spawn((
        quad,
        Material {
            diffuse_texture: Some(board),
            alpha_mode: AlphaMode::Mask(0.5),
            two_sided: true,
            ..Material::colored(Vec3::ONE, Shading::Phong)
        },
        Transform::from_translation(Vec3::new(0.0, 1.0, 0.0))
            .with_rotation(glam::Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2)),
    ));
    world
}

#[test]
fn a_mask_caster_cuts_its_cutout_out_of_the_shadow() {
    let reports = check_against_reference("shadows-mask", masked_board, W, H);
    for report in reports {
        assert!(report.shadow_band > 0.0, "{}: no shadow edge", report.case);
    }
}

/// A white floor under a light straight down (0.8) with ambient 0.1, and a 1.2 × 1.2
/// pane 1.5 above it of `material` (RON), seen from low in front so the floor under the
/// pane shows below it.
pub(crate) fn pane_over_floor(material: &str) -> String {
    format!(
        "Scene(
          ambient: (0.1, 0.1, 0.1),
          camera: (projection: Perspective(fov_y_degrees: 40.0), position: (0.0, 0.9, 5.0), target: (0.0, 0.0, 0.0)),
          lights: [Directional(direction: (0.0, -1.0, 0.0), intensity: (0.8, 0.8, 0.8), shadows: Some(()))],
          entities: [
            (name: \"floor\", mesh: Plane(size: 8.0),
             material: (ambient: (1.0, 1.0, 1.0), diffuse: (1.0, 1.0, 1.0), specular: (0.0, 0.0, 0.0))),
            (name: \"pane\", mesh: Plane(size: 1.2), transform: (translation: (0.0, 1.5, 0.0)),
             material: {material}),
          ],
        )"
    )
}

#[test]
fn a_half_transparent_pane_halves_the_light_and_a_red_multiply_pane_passes_only_red() {
    // Under the pane the floor gets 0.1 + 0.8·V: V = 1 − α = 0.5 for Blend (0.5 →
    // 128/255 on every channel), V = (1, 0, 0) for a red Multiply pane (230, 26, 26).
    // Beside it, 0.9 (230).
    let cases = [
        (
            "blend",
            "(diffuse: (0.2, 0.4, 0.9), alpha: 0.5, alpha_mode: Blend, two_sided: true)",
            [128, 128, 128],
        ),
        (
            "multiply",
            "(diffuse: (1.0, 0.0, 0.0), alpha_mode: Multiply, two_sided: true)",
            [230, 26, 26],
        ),
    ];
    let camera = Camera {
        projection: Projection::Perspective {
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 100.0,
        },
        position: Vec3::new(0.0, 0.9, 5.0),
        target: Vec3::ZERO,
        ..Camera::default()
    };
    for (case, material, under) in cases {
        let ron = pane_over_floor(material);
        let mut images = vec![(
            "reference".to_owned(),
            lucent_reference::render(&world(&ron), W, H).unwrap().rgba,
        )];
        for backend in backends() {
            let image = strict(gpu(backend)).render(&mut world(&ron), W, H).unwrap();
            images.push((backend.name().to_owned(), image));
        }
        for (point, want) in [
            (Vec3::new(0.0, 0.0, 0.2), under),
            (Vec3::new(-0.3, 0.0, -0.2), under),
            (Vec3::new(1.5, 0.0, 0.5), [230, 230, 230]),
        ] {
            let at = camera.world_to_screen(point, (W, H)).unwrap();
            for (name, image) in &images {
                let got = image.get_pixel(at.x as u32, at.y as u32).0;
                for c in 0..3 {
                    assert!(
                        (got[c] as i32 - want[c]).abs() <= 2,
                        "{case} on {name}: floor at {point} is {got:?}, by hand {want:?}"
                    );
                }
            }
        }
        check_against_reference(&format!("shadows-pane-{case}"), || world(&ron), W, H);
    }
}

/// `world` with a wall facing +Z behind its geometry (at z = −0.7) and a directional
/// light with shadows travelling into the wall.
fn with_wall(mut world: World) -> World {
    let wall = world
        .resource_mut::<Meshes>()
        .add(primitives::plane(6.0).unwrap());
    world.spawn((
        wall,
        Material::colored(Vec3::splat(0.8), Shading::Phong),
        Transform::from_translation(Vec3::new(1.0, 0.0, -0.7))
            .with_rotation(glam::Quat::from_rotation_x(std::f32::consts::FRAC_PI_2)),
    ));
    world.spawn(
        DirectionalLight {
            direction: Vec3::new(0.25, -0.35, -1.0),
            intensity: Vec3::splat(0.7),
            shadows: None,
        }
        .with_shadows(ShadowSettings::default()),
    );
    world
}

#[test]
fn skinned_and_morphed_casters_cast_their_pose() {
    // A strip bent by its skeleton and a quad moved by its morph target, each at two
    // poses, against the reference (which casts rays at the posed triangles).
    for bend in [0.3, 1.2] {
        let reports = check_against_reference(
            &format!("shadows-skinned-{bend}"),
            || with_wall(crate::deform::bent_strip(Shading::Phong, bend, 9).0),
            W,
            H,
        );
        assert!(reports.iter().all(|r| r.shadow_band > 0.0));
    }
    for weight in [0.0, 1.0] {
        check_against_reference(
            &format!("shadows-morphed-{weight}"),
            || with_wall(crate::deform::morphed(Shading::Gouraud, weight).0),
            W,
            H,
        );
    }
}

#[test]
fn a_blend_and_a_multiply_pane_of_one_mesh_each_cast_their_own_shadow() {
    // The glass scene of `lucent bench shadows`: the panes share one mesh, so their
    // transmittances must not share a draw (a Blend pipeline would make the Multiply
    // pane's shadow black).
    let world = || {
        lucent_cli::shadows::ShadowScene::Glass
            .world(ShadowSettings::default())
            .unwrap()
    };
    for report in check_against_reference("shadows-glass-panes", world, W, H) {
        assert_eq!(report.off_edge_outliers, 0, "{}", report.case);
    }
}
