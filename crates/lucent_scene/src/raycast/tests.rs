//! Ray casts worked out by hand: a grid of cubes, a turned cube, culled and two-sided
//! back faces, hidden entities, a skinned and a morphed mesh.

use super::*;
use crate::{Mesh, MorphWeights, SkinnedMesh, Transform, Visibility, pose_world, primitives};
use glam::{Quat, Vec3};
use std::f32::consts::FRAC_1_SQRT_2;

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-5
}

fn close3(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

/// A world with one mesh store holding `mesh`; returns its handle.
fn world_with(mesh: Mesh) -> (World, MeshHandle) {
    let mut world = World::new();
    let mut meshes = Meshes::default();
    let handle = meshes.add(mesh);
    world.insert_resource(meshes);
    (world, handle)
}

fn ray(origin: Vec3, direction: Vec3) -> Ray {
    Ray::new(origin, direction).unwrap()
}

#[test]
fn a_grid_of_unit_cubes_is_hit_on_the_faces_worked_out_by_hand() {
    // 10 × 10 unit cubes centred at (2i, 0, 2j).
    let (mut world, cube) = world_with(primitives::cube(1.0).unwrap());
    let mut grid = vec![];
    for i in 0..10 {
        for j in 0..10 {
            let at = Vec3::new(2.0 * i as f32, 0.0, 2.0 * j as f32);
            grid.push(world.spawn((cube, Transform::from_translation(at))).id());
        }
    }
    pose_world(&mut world);
    let settings = RayCastSettings::default();
    // Straight down onto cube (3, 7), off its centre: the top face y = 0.5, 9.5 below.
    let down = ray(Vec3::new(6.2, 10.0, 13.9), Vec3::NEG_Y);
    let hits = ray_cast(&mut world, &down, &settings);
    assert_eq!(hits.len(), 1, "{hits:?}");
    let hit = hits[0];
    assert_eq!(hit.entity, grid[3 * 10 + 7]);
    assert!(
        close(hit.distance, 9.5) && close3(hit.normal, Vec3::Y),
        "{hit:?}"
    );
    assert!(close3(hit.point, Vec3::new(6.2, 0.5, 13.9)));
    // Along row j = 4 from x = −5: every cube of the row, entered at x = 2i − 0.5,
    // nearest first, through their −X faces.
    let along = ray(Vec3::new(-5.0, 0.1, 8.2), Vec3::X);
    let hits = ray_cast(&mut world, &along, &settings);
    assert_eq!(hits.len(), 10);
    for (i, hit) in hits.iter().enumerate() {
        assert_eq!(hit.entity, grid[i * 10 + 4]);
        assert!(close(hit.distance, 4.5 + 2.0 * i as f32), "{hit:?}");
        assert!(close3(hit.normal, Vec3::NEG_X));
    }
    // A maximum distance of 7 keeps the first two; between the rows, nothing.
    let near = RayCastSettings {
        max_distance: 7.0,
        ..settings
    };
    assert_eq!(ray_cast(&mut world, &along, &near).len(), 2);
    let between = ray(Vec3::new(-5.0, 0.0, 9.0), Vec3::X);
    assert!(ray_cast(&mut world, &between, &settings).is_empty());
}

#[test]
fn a_turned_cube_is_hit_on_its_slanted_face_and_back_faces_count_only_when_two_sided() {
    // A unit cube turned 45° about Y: its former +Z face now faces (1, 0, 1)/√2 and lies
    // at (x + z)/√2 = ½, its former −X face at (−x + z)/√2 = ½. From (0.2, 0, 5) along
    // −Z the ray crosses the second plane first (z = √2/2 + 0.2, outside the first) and
    // enters the cube through the first, at z = √2/2 − 0.2.
    let (mut world, cube) = world_with(primitives::cube(1.0).unwrap());
    let turned = world
        .spawn((
            cube,
            Transform::IDENTITY.with_rotation(Quat::from_rotation_y(45f32.to_radians())),
        ))
        .id();
    pose_world(&mut world);
    let settings = RayCastSettings::default();
    let hit = ray_cast(
        &mut world,
        &ray(Vec3::new(0.2, 0.0, 5.0), Vec3::NEG_Z),
        &settings,
    )[0];
    assert_eq!(hit.entity, turned);
    assert!(close(hit.distance, 5.0 - (FRAC_1_SQRT_2 - 0.2)), "{hit:?}");
    assert!(close3(
        hit.normal,
        Vec3::new(FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2)
    ));
    // From inside only back faces lie ahead: culled for a single-sided material…
    let inside = ray(Vec3::ZERO, Vec3::Y);
    assert!(ray_cast(&mut world, &inside, &settings).is_empty());
    // …hit for a two-sided one, at the top face (its normal still faces out).
    world.entity_mut(turned).insert(Material {
        two_sided: true,
        ..Material::default()
    });
    let hit = ray_cast(&mut world, &inside, &settings)[0];
    assert!(
        close(hit.distance, 0.5) && close3(hit.normal, Vec3::Y),
        "{hit:?}"
    );
}

#[test]
fn hidden_entities_are_skipped_unless_asked_for() {
    let (mut world, cube) = world_with(primitives::cube(1.0).unwrap());
    let parent = world.spawn((cube, Visibility::Hidden)).id();
    let child = world
        .spawn((
            cube,
            Transform::from_translation(Vec3::new(0.0, 0.0, -3.0)),
            ChildOf(parent),
        ))
        .id();
    let shown = world
        .spawn((
            cube,
            Transform::from_translation(Vec3::new(0.0, 0.0, -6.0)),
            ChildOf(parent),
            Visibility::Visible,
        ))
        .id();
    pose_world(&mut world);
    let along = ray(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
    let hits = ray_cast(&mut world, &along, &RayCastSettings::default());
    assert_eq!(hits.iter().map(|h| h.entity).collect::<Vec<_>>(), [shown]);
    let all = RayCastSettings {
        include_hidden: true,
        ..RayCastSettings::default()
    };
    let hits = ray_cast(&mut world, &along, &all);
    assert_eq!(
        hits.iter().map(|h| h.entity).collect::<Vec<_>>(),
        [parent, child, shown]
    );
}

/// A unit quad in the XY plane facing +Z: corners (0,0), (1,0), (0,1), (1,1).
fn quad() -> Mesh {
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)];
    Mesh::new("quad", positions, vec![Vec3::Z; 4], vec![0, 1, 2, 2, 1, 3]).unwrap()
}

#[test]
fn a_skinned_mesh_is_hit_where_its_turned_joint_put_it() {
    // Every vertex on joint 1 (joint 0 unused), identity inverse binds. Joint 1 stands at
    // (5, 0, 0) turned 90° about Y: the quad's +Z normal turns to +X and its corner
    // (x, y, 0) goes to (5, y, −x). From (10, 0.5, −0.25) along −X: the plane x = 5 at
    // distance 5; (y, x) = (0.5, 0.25) lies inside the quad.
    let mesh = quad()
        .with_skin(vec![[1, 0, 0, 0]; 4], vec![[1.0, 0.0, 0.0, 0.0]; 4])
        .unwrap();
    let (mut world, handle) = world_with(mesh);
    let root = world.spawn(Transform::IDENTITY).id();
    let joint = world
        .spawn(
            Transform::from_translation(Vec3::new(5.0, 0.0, 0.0))
                .with_rotation(Quat::from_rotation_y(std::f32::consts::FRAC_PI_2)),
        )
        .id();
    // The entity's own transform is ignored when skinned: put it far away.
    let skinned = world
        .spawn((
            handle,
            Transform::from_translation(Vec3::splat(100.0)),
            SkinnedMesh {
                joints: vec![root, joint],
                inverse_bind_matrices: vec![glam::Mat4::IDENTITY; 2].into(),
            },
        ))
        .id();
    pose_world(&mut world);
    let from = ray(Vec3::new(10.0, 0.5, -0.25), Vec3::NEG_X);
    let hits = ray_cast(&mut world, &from, &RayCastSettings::default());
    assert_eq!(hits.len(), 1, "{hits:?}");
    let hit = hits[0];
    assert_eq!(hit.entity, skinned);
    assert!(
        close(hit.distance, 5.0) && close3(hit.normal, Vec3::X),
        "{hit:?}"
    );
    // Where the unposed quad would be (at the entity's transform), nothing.
    let stale = ray(Vec3::new(100.5, 100.5, 105.0), Vec3::NEG_Z);
    assert!(ray_cast(&mut world, &stale, &RayCastSettings::default()).is_empty());
    // Its skin removed, it is drawn undeformed at its own transform (its pose stays
    // behind but no longer counts): hit there, not where the joint put it.
    world.entity_mut(skinned).remove::<SkinnedMesh>();
    pose_world(&mut world);
    let hits = ray_cast(&mut world, &stale, &RayCastSettings::default());
    assert_eq!(hits.len(), 1, "{hits:?}");
    assert!(close(hits[0].distance, 5.0), "{:?}", hits[0]);
    assert!(ray_cast(&mut world, &from, &RayCastSettings::default()).is_empty());
}

#[test]
fn a_morphed_mesh_is_hit_where_its_weights_moved_it() {
    // One target moving every vertex by (0, 0, 2); weight 0.25: the quad at z = 0.5,
    // placed at (0, 0, 1) by its transform: z = 1.5, 3.5 from z = 5.
    let mesh = quad()
        .with_morph_targets(vec![(vec![Vec3::new(0.0, 0.0, 2.0); 4], None)])
        .unwrap();
    let (mut world, handle) = world_with(mesh);
    let morphed = world
        .spawn((
            handle,
            Transform::from_translation(Vec3::Z),
            MorphWeights(vec![0.25]),
        ))
        .id();
    pose_world(&mut world);
    let along = ray(Vec3::new(0.3, 0.6, 5.0), Vec3::NEG_Z);
    let hit = ray_cast(&mut world, &along, &RayCastSettings::default())[0];
    assert_eq!(hit.entity, morphed);
    assert!(
        close(hit.distance, 3.5) && close3(hit.normal, Vec3::Z),
        "{hit:?}"
    );
    // Weight 1: z = 3, 2 away.
    world.get_mut::<MorphWeights>(morphed).unwrap().0 = vec![1.0];
    pose_world(&mut world);
    let hit = ray_cast(&mut world, &along, &RayCastSettings::default())[0];
    assert!(close(hit.distance, 2.0), "{hit:?}");
}

#[test]
fn the_system_parameter_follows_boxes_that_move_appear_and_vanish() {
    // A system casting every run: its answer follows a cube that moves, appears and is
    // despawned.
    #[derive(Resource, Default)]
    struct Seen(Vec<Option<Entity>>);
    fn cast(mut rays: RayCast, mut seen: ResMut<Seen>) {
        let down = Ray::new(Vec3::new(0.0, 5.0, 0.0), Vec3::NEG_Y).unwrap();
        let hit = rays.nearest(&down, &RayCastSettings::default());
        seen.0.push(hit.map(|h| h.entity));
    }
    let (mut world, cube) = world_with(primitives::cube(1.0).unwrap());
    world.init_resource::<Seen>();
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems(
        (
            crate::propagate_transforms,
            crate::update_world_bounds,
            cast,
        )
            .chain(),
    );
    let a = world
        .spawn((cube, Transform::from_translation(Vec3::X * 3.0)))
        .id();
    schedule.run(&mut world);
    world.get_mut::<Transform>(a).unwrap().translation = Vec3::ZERO;
    schedule.run(&mut world);
    let b = world
        .spawn((cube, Transform::from_translation(Vec3::Y)))
        .id();
    schedule.run(&mut world);
    world.despawn(b);
    schedule.run(&mut world);
    schedule.run(&mut world);
    assert_eq!(
        world.resource::<Seen>().0,
        [None, Some(a), Some(b), Some(a), Some(a)]
    );
}
