//! Ray casts against triangles agree with the reference renderer's own rasterisation:
//! the ray from the camera through each pixel's centre meets, first, the entity and
//! triangle the reference drew there (turned cubes, a sphere, a skinned and a morphed
//! mesh), and nothing where it drew none.

use bevy_ecs::world::World;
use glam::{Mat4, Quat, Vec2, Vec3};
use lucent_scene::{
    Camera, Material, Mesh, Meshes, MorphWeights, Projection, RayCastSettings, Shading,
    SkinnedMesh, Transform, primitives,
};

const W: u32 = 120;
const H: u32 = 90;

/// A unit quad in the XY plane facing +Z, corners (0,0) to (1,1), two-sided.
fn quad() -> Mesh {
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    Mesh::new("quad", positions, vec![Vec3::Z; 4], vec![0, 1, 2, 2, 1, 3]).unwrap()
}

/// The world, its camera, and the sphere, skinned and morphed entities.
fn scene() -> (World, Camera, [bevy_ecs::entity::Entity; 3]) {
    let mut world = World::new();
    let mut meshes = Meshes::default();
    let cube = meshes.add(primitives::cube(0.8).unwrap());
    let sphere = meshes.add(primitives::sphere(0.5, 16, 8).unwrap());
    let skinned = meshes.add(
        quad()
            .with_skin(vec![[0, 1, 0, 0]; 4], vec![[0.5, 0.5, 0.0, 0.0]; 4])
            .unwrap(),
    );
    let morphed = meshes.add(
        quad()
            .with_morph_targets(vec![(
                vec![Vec3::ZERO, Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO, Vec3::ZERO],
                None,
            )])
            .unwrap(),
    );
    world.insert_resource(meshes);
    let camera = Camera {
        projection: Projection::Perspective {
            fov_y_degrees: 55.0,
            near: 0.1,
            far: 40.0,
        },
        position: Vec3::new(1.0, 3.0, 6.0),
        target: Vec3::new(0.5, 0.0, 0.0),
        ..Camera::default()
    };
    world.spawn(camera);
    let plain = Material::colored(Vec3::splat(0.8), Shading::Phong);
    for i in 0..3 {
        for j in 0..3 {
            let turn = Quat::from_euler(glam::EulerRot::XYZ, 0.3 * i as f32, 0.5 * j as f32, 0.2);
            world.spawn((
                cube,
                plain,
                Transform::from_translation(Vec3::new(i as f32 - 1.0, 0.0, j as f32 - 1.5))
                    .with_rotation(turn),
            ));
        }
    }
    let sphere = world
        .spawn((
            sphere,
            plain,
            Transform::from_translation(Vec3::new(2.2, 0.3, 0.5)),
        ))
        .id();
    // The skinned quad: half on a joint at (−2.5, 0.5, 1) turned about Y, half on the
    // root at the origin.
    let root = world.spawn(Transform::IDENTITY).id();
    let joint = world
        .spawn(
            Transform::from_translation(Vec3::new(-2.5, 0.5, 1.0))
                .with_rotation(Quat::from_rotation_y(0.8)),
        )
        .id();
    let two_sided = Material {
        two_sided: true,
        ..plain
    };
    let skinned = world
        .spawn((
            skinned,
            two_sided,
            SkinnedMesh {
                joints: vec![root, joint],
                inverse_bind_matrices: vec![Mat4::IDENTITY; 2].into(),
            },
        ))
        .id();
    let morphed = world
        .spawn((
            morphed,
            two_sided,
            Transform::from_translation(Vec3::new(0.8, 0.9, 1.2)).with_scale(Vec3::splat(1.3)),
            MorphWeights(vec![0.7]),
        ))
        .id();
    (world, camera, [sphere, skinned, morphed])
}

#[test]
fn a_ray_through_each_pixel_centre_meets_the_entity_and_triangle_the_reference_drew() {
    let (mut world, camera, special) = scene();
    lucent_scene::pose_world(&mut world);
    let reference = lucent_reference::render(&world, W, H).unwrap();
    let draws = lucent_reference::extract::extract(&world, W as f64 / H as f64)
        .unwrap()
        .draws;
    let mut rays = bevy_ecs::system::SystemState::<lucent_scene::RayCast>::new(&mut world);
    let mut rays = rays.get_mut(&mut world).unwrap();
    let (mut compared, mut hits) = (0, 0);
    let mut entities = std::collections::HashSet::new();
    for y in 0..H {
        for x in 0..W {
            let i = (y * W + x) as usize;
            // Where the reference's own coverage is ambiguous (a centre on an edge), a
            // ray may pick either side.
            if reference.ambiguous[i] {
                continue;
            }
            compared += 1;
            let ray = camera
                .ray_from_screen(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), (W, H))
                .unwrap();
            let hit = rays.nearest(&ray, &RayCastSettings::default());
            let drawn = reference.entity[i];
            let want =
                (drawn > 0).then(|| (draws[drawn as usize - 1].entity, reference.triangle[i]));
            let got = hit.map(|h| (h.entity.index_u32(), h.triangle));
            assert_eq!(got, want, "pixel ({x}, {y}): {hit:?}");
            if let Some(hit) = hit {
                hits += 1;
                entities.insert(hit.entity);
                // The point lies on the ray through this pixel.
                let back = camera.world_to_screen(hit.point, (W, H)).unwrap();
                assert!((back - Vec2::new(x as f32 + 0.5, y as f32 + 0.5)).length() < 1e-2);
            }
        }
    }
    // Most pixels compared; the scene fills a good share.
    assert!(compared > (W * H) as usize * 9 / 10, "{compared}");
    assert!(hits > 1000 && hits < compared - 1000, "{hits} hits");
    // The sphere and the deformed meshes among them, and most of the nine cubes.
    assert!(special.iter().all(|e| entities.contains(e)), "{entities:?}");
    assert!(entities.len() >= 10, "{entities:?}");
}
