//! Every Khronos sample (`tests/data/gltf-samples`, a copy of `../shared/gltf-samples`) imports, with counts, bounds and values
//! worked out by hand from each file's JSON (accessor `min`/`max`, node transforms) and,
//! where noted, from its decoded buffer bytes at the offsets the buffer views give. Small
//! synthetic files for what the samples do not cover are in `synthetic`.

use bevy_ecs::entity::Entity;
use bevy_ecs::name::Name;
use bevy_ecs::query::With;
use bevy_ecs::world::World;
use lucent_gltf::{ImportOptions, Model};
use lucent_scene::glam::{Quat, Vec2, Vec3};
use lucent_scene::{
    AddressMode, AlphaMode, ChildOf, ColorSpace, Filter, Lighting, LightingModel, Material,
    MeshHandle, Meshes, Projection, Shading, Textures, Transform,
};

use crate::support::{close, samples};

fn load(name: &str) -> Model {
    Model::load(&samples().join(name), &ImportOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn bounds(model: &Model) -> (Vec3, Vec3) {
    let b = model.summary().bounds.expect("something is drawn");
    (Vec3::from(b.min), Vec3::from(b.max))
}

#[test]
fn every_sample_loads_and_spawns() {
    let mut names: Vec<String> = std::fs::read_dir(samples())
        .expect("samples folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".gltf"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 9, "{names:?}");
    for name in names {
        let model = load(&name);
        let summary = model.summary();
        let mut world = World::new();
        let spawned = model.spawn(&mut world, None);
        assert_eq!(spawned.entities.len(), summary.entities, "{name}");
        assert_eq!(world.resource::<Meshes>().len(), summary.meshes, "{name}");
        assert_eq!(
            world.resource::<Textures>().len(),
            summary.textures,
            "{name}"
        );
        assert_eq!(spawned.lights, summary.lights, "{name}");
        assert_eq!(spawned.cameras, summary.cameras.min(1), "{name}");
        for &e in &spawned.entities {
            let transform = world
                .get::<Transform>(e)
                .expect("every entity has a Transform");
            transform.validate().unwrap();
            if let Some(material) = world.get::<Material>(e) {
                material.validate().unwrap();
            }
        }
    }
}

#[test]
fn box_matrix_turns_z_up_into_y_up() {
    let model = load("Box.gltf");
    let s = model.summary();
    // Node 0 (matrix, child 1) and node 1 (mesh 0): two entities, one mesh.
    assert_eq!(
        (s.entities, s.meshes, s.materials, s.textures),
        (2, 1, 1, 0)
    );
    // Accessor 0: 36 u16 indices → 12 triangles; accessor 2: 24 positions.
    assert_eq!(s.triangles, 12);
    assert_eq!(model.primitives()[0].mesh.positions().len(), 24);
    assert_eq!(model.primitives()[0].mesh.name(), "Box/Mesh");
    // Column-major matrix: columns (1,0,0), (0,0,−1), (0,1,0), so (x,y,z) ↦ (x, z, −y):
    // a rotation of −90° about X, quaternion (−sin 45°, 0, 0, cos 45°).
    let t = model.nodes()[0].transform;
    let expected = Quat::from_xyzw(
        -std::f32::consts::FRAC_1_SQRT_2,
        0.0,
        0.0,
        std::f32::consts::FRAC_1_SQRT_2,
    );
    assert!(t.rotation.angle_between(expected) < 1e-5, "{t:?}");
    assert!(close(t.scale, Vec3::ONE) && t.translation == Vec3::ZERO);
    // The model's +Z (normal of the first vertex, (0,0,1)) is world +Y.
    assert!(close(t.matrix().transform_vector3(Vec3::Z), Vec3::Y));
    assert!(close(
        t.matrix().transform_point3(Vec3::new(0.5, -0.5, 0.5)),
        Vec3::new(0.5, 0.5, 0.5)
    ));
    // POSITION min/max ±0.5 on every axis; the rotation permutes axes: the same box.
    let (min, max) = bounds(&model);
    assert!(
        close(min, Vec3::splat(-0.5)) && close(max, Vec3::splat(0.5)),
        "{min} {max}"
    );
    // Material 0: baseColorFactor (0.8, 0, 0, 1), metallic and roughness default to 1.
    let m = model.materials()[0].material;
    assert_eq!(m.diffuse, Vec3::new(0.8, 0.0, 0.0));
    assert_eq!(m.ambient, m.diffuse);
    assert_eq!(m.alpha, 1.0);
    assert_eq!(m.specular, Vec3::splat(0.04));
    assert_eq!(
        m.lighting,
        Lighting::CookTorrance {
            roughness: 1.0,
            metallic: 1.0
        }
    );
    assert_eq!(m.shininess, 1.0);
    assert_eq!(m.shading, Shading::Phong);
    assert_eq!(m.alpha_mode, AlphaMode::Opaque);
    assert!(!m.two_sided && !m.unlit);
    assert!(model.warnings().is_empty(), "{:?}", model.warnings());

    // Spawned: root → node 0 → node 1 (with the mesh).
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let [n0, n1] = [spawned.entities[0], spawned.entities[1]];
    assert_eq!(world.get::<Name>(spawned.root).unwrap().as_str(), "Box");
    assert_eq!(world.get::<ChildOf>(n0).unwrap().parent(), spawned.root);
    assert_eq!(world.get::<ChildOf>(n1).unwrap().parent(), n0);
    assert_eq!(world.get::<Name>(n1).unwrap().as_str(), "node 1");
    assert_eq!(world.get::<MeshHandle>(n1), Some(&MeshHandle(0)));
    assert!(world.get::<MeshHandle>(n0).is_none());
}

#[test]
fn options_override_the_reflection_model_and_shading() {
    let options = ImportOptions {
        lighting: Some(LightingModel::BlinnPhong),
        shading: Some(Shading::Gouraud),
        ..ImportOptions::default()
    };
    let model = Model::load(&samples().join("BoxVertexColors.gltf"), &options).unwrap();
    let m = model.materials()[0].material;
    assert_eq!(m.lighting, Lighting::BlinnPhong);
    assert_eq!(m.shading, Shading::Gouraud);
    assert_eq!(m.specular, Vec3::splat(0.04));
    // roughnessFactor 0.99: α = 0.9801, f = 2/α² − 2 = 0.0820 → clamped to 1.
    assert_eq!(m.shininess, 1.0);
    let keep = ImportOptions {
        lighting: Some(LightingModel::CookTorrance),
        ..ImportOptions::default()
    };
    let model = Model::load(&samples().join("BoxVertexColors.gltf"), &keep).unwrap();
    assert!(matches!(
        model.materials()[0].material.lighting,
        Lighting::CookTorrance { .. }
    ));
}

#[test]
fn box_textured_has_its_texture_sampler_and_mip_chain() {
    let model = load("BoxTextured.gltf");
    let s = model.summary();
    assert_eq!(
        (s.entities, s.meshes, s.triangles, s.textures),
        (2, 1, 12, 1)
    );
    assert_eq!(model.textures().len(), 1);
    let texture = &model.textures()[0];
    assert_eq!((texture.width(), texture.height()), (256, 256));
    assert_eq!(texture.color_space(), ColorSpace::Srgb);
    // 256, 128, 64, 32, 16, 8, 4, 2, 1.
    assert_eq!(texture.levels().len(), 9);
    assert_eq!(texture.levels()[8].width, 1);
    // Sampler 0: magFilter 9729 LINEAR, minFilter 9986 NEAREST_MIPMAP_LINEAR,
    // wrapS = wrapT = 10497 REPEAT.
    let sampler = texture.sampler();
    assert_eq!(sampler.mag_filter, Filter::Linear);
    assert_eq!(sampler.min_filter, Filter::Nearest);
    assert_eq!(sampler.mipmap_filter, Some(Filter::Linear));
    assert_eq!(
        (sampler.address_u, sampler.address_v),
        (AddressMode::Repeat, AddressMode::Repeat)
    );
    // Material "Texture": no baseColorFactor (white), metallicFactor 0.
    let imported = &model.materials()[0];
    assert_eq!(imported.name.as_deref(), Some("Texture"));
    assert_eq!(imported.texture, Some(0));
    assert_eq!(imported.material.diffuse, Vec3::ONE);
    assert_eq!(
        imported.material.lighting,
        Lighting::CookTorrance {
            roughness: 1.0,
            metallic: 0.0
        }
    );
    // TEXCOORD_0 (accessor 3, view 2 at byte 576, stride 8): first value (6, 0).
    let mesh = &model.primitives()[0].mesh;
    let uvs = mesh.uvs().expect("TEXCOORD_0");
    assert_eq!(uvs.len(), 24);
    assert_eq!(uvs[0], Vec2::new(6.0, 0.0));
    assert_eq!(uvs[1], Vec2::new(5.0, 0.0));

    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let node = spawned.entities[1];
    let material = world.get::<Material>(node).unwrap();
    assert_eq!(
        material.diffuse_texture,
        Some(lucent_scene::TextureHandle(0))
    );
    assert_eq!(world.resource::<Textures>().len(), 1);
    // A second spawn of the model (or of a clone) reuses the world's mesh and texture.
    let meshes = world.resource::<lucent_scene::Meshes>().len();
    let again = model.clone().spawn(&mut world, None);
    assert_eq!(world.resource::<Textures>().len(), 1);
    assert_eq!(world.resource::<lucent_scene::Meshes>().len(), meshes);
    assert_eq!(
        world
            .get::<Material>(again.entities[1])
            .unwrap()
            .diffuse_texture,
        Some(lucent_scene::TextureHandle(0))
    );
    // Another import of the same file is another model: its own copies.
    let other = load("BoxTextured.gltf");
    other.spawn(&mut world, None);
    assert_eq!(world.resource::<Textures>().len(), 2);
    // Stores replaced since: the remembered handles are not trusted, the assets are
    // added to the new stores.
    world.insert_resource(lucent_scene::Meshes::default());
    world.insert_resource(Textures::default());
    let fresh = model.spawn(&mut world, None);
    assert_eq!(world.resource::<lucent_scene::Meshes>().len(), 1);
    assert_eq!(world.resource::<Textures>().len(), 1);
    let m = world.get::<Material>(fresh.entities[1]).unwrap();
    assert_eq!(m.diffuse_texture, Some(lucent_scene::TextureHandle(0)));
}

#[test]
fn box_vertex_colors_are_decoded() {
    let model = load("BoxVertexColors.gltf");
    let s = model.summary();
    // RootNode (children 1, 2, 3), "Mesh", "Cube" (mesh 0), "Texture Group": 4 entities.
    assert_eq!((s.entities, s.meshes, s.triangles), (4, 1, 12));
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.positions().len(), 24);
    // COLOR_0 = accessor 3: view 3 at byte 648, 24 VEC4 floats. Decoded from the base64:
    // colour 0 = (4.908e-10, 0.0101, 0.99999988, α 6.1e-10),
    // colour 1 = (0.99971110, 0.00118415, 0.02468189, α 0.00147),
    // colour 2 = (0.80389303, 0.80386901, 0.80388266, α 1).
    let colors = mesh.colors().expect("COLOR_0");
    assert_eq!(colors.len(), 24);
    assert!(close(colors[0], Vec3::new(4.908019e-10, 0.0101, 0.9999999)));
    assert!(close(
        colors[1],
        Vec3::new(0.9997111, 0.0011841452, 0.02468189)
    ));
    assert!(close(colors[2], Vec3::new(0.803893, 0.803869, 0.8038827)));
    // POSITION = accessor 1 (view 1 at byte 72): vertex 0 is (−0.5, 0.5, −0.5).
    assert_eq!(mesh.positions()[0], Vec3::new(-0.5, 0.5, -0.5));
    // Indices (view 0): 0, 1, 2, 1, 0, 3, …
    assert_eq!(&mesh.indices()[..6], &[0, 1, 2, 1, 0, 3]);
    // Some alphas are not 1: kept as vertex alphas (they only matter for MASK and BLEND
    // materials; this one is OPAQUE).
    let alphas = mesh.alphas().expect("COLOR_0 alpha");
    assert!((alphas[0] - 6.1e-10).abs() < 1e-10, "{}", alphas[0]);
    assert!((alphas[1] - 0.00147).abs() < 1e-5, "{}", alphas[1]);
    assert_eq!(alphas[2], 1.0);
    assert!(
        !model.warnings().iter().any(|w| w.contains("COLOR_0")),
        "{:?}",
        model.warnings()
    );
    // All TRS are identity: bounds = POSITION min/max.
    let (min, max) = bounds(&model);
    assert!(close(min, Vec3::splat(-0.5)) && close(max, Vec3::splat(0.5)));
    // Material "Default": base 0.8 grey, metallic 0.1, roughness 0.99.
    let m = model.materials()[0].material;
    assert_eq!(m.diffuse, Vec3::splat(0.8));
    assert_eq!(
        m.lighting,
        Lighting::CookTorrance {
            roughness: 0.99,
            metallic: 0.1
        }
    );
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let names: Vec<&str> = spawned
        .entities
        .iter()
        .map(|&e| world.get::<Name>(e).unwrap().as_str())
        .collect();
    assert_eq!(names, ["RootNode", "Mesh", "Cube", "Texture Group"]);
}

#[test]
fn cameras_are_placed_by_their_nodes() {
    let model = load("Cameras.gltf");
    let s = model.summary();
    assert_eq!((s.entities, s.meshes, s.triangles, s.cameras), (3, 1, 2, 2));
    // Both camera nodes: translation (0.5, 0.5, 3), no rotation: looking down −Z.
    let [perspective, orthographic] = [model.cameras()[0], model.cameras()[1]];
    for camera in [perspective, orthographic] {
        assert_eq!(camera.position, Vec3::new(0.5, 0.5, 3.0));
        assert_eq!(camera.target, Vec3::new(0.5, 0.5, 2.0));
        assert_eq!(camera.up, Vec3::Y);
        camera.validate().unwrap();
    }
    // yfov 0.7 rad = 40.107°, znear 0.01, zfar 100.
    let Projection::Perspective {
        fov_y_degrees,
        near,
        far,
    } = perspective.projection
    else {
        panic!("{perspective:?}")
    };
    assert!((fov_y_degrees - 40.107_045).abs() < 1e-4);
    assert_eq!((near, far), (0.01, 100.0));
    // ymag 1 → height 2.
    assert_eq!(
        orthographic.projection,
        Projection::Orthographic {
            height: 2.0,
            near: 0.01,
            far: 100.0
        }
    );
    assert!(
        model
            .warnings()
            .iter()
            .any(|w| w.contains("camera 0: aspectRatio ignored"))
    );
    // Node 0 rotation (−0.383, 0, 0, 0.92375), normalised (length 1.0000015): a turn of
    // θ about X with cos θ = w² − x² = 0.706623, sin θ = 2wx = −0.707590, applied to the
    // quad (0,0,0), (1,0,0), (0,1,0), (1,1,0): (x, 1, 0) ↦ (x, cos θ, sin θ).
    let (min, max) = bounds(&model);
    assert!(close(min, Vec3::new(0.0, 0.0, -0.707_590_3)), "{min}");
    assert!(close(max, Vec3::new(1.0, 0.706_622_9, 0.0)), "{max}");
    // No NORMAL: flat normals, un-indexed (2 triangles → 6 vertices), all the quad's
    // +Z face normal.
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.positions().len(), 6);
    assert!(mesh.normals().iter().all(|&n| n == Vec3::Z));

    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(spawned.cameras, 1);
    // On its node's entity, in the node's frame: placed by the node, it is the
    // model's world-space camera.
    let mut query = world.query_filtered::<Entity, With<lucent_scene::Camera>>();
    let entities: Vec<Entity> = query.iter(&world).collect();
    let [entity] = entities[..] else {
        panic!("{entities:?}")
    };
    let local = *world.get::<lucent_scene::Camera>(entity).unwrap();
    assert_eq!(
        (local.position, local.target, local.up),
        (Vec3::ZERO, Vec3::NEG_Z, Vec3::Y)
    );
    let placed = lucent_scene::world_camera(&world, entity).unwrap();
    assert!(close(placed.position, perspective.position), "{placed:?}");
    assert!(close(placed.target, perspective.target) && close(placed.up, perspective.up));
    assert_eq!(placed.projection, perspective.projection);
}

#[test]
fn simple_meshes_share_one_mesh_between_two_nodes() {
    let model = load("SimpleMeshes.gltf");
    let s = model.summary();
    // Nodes 0 and 1 both use mesh 0 (one triangle): one Mesh, two drawn instances.
    assert_eq!((s.entities, s.meshes, s.triangles), (2, 1, 2));
    // Triangle (0,0,0), (1,0,0), (0,1,0) at the origin and translated by (1, 0, 0).
    let (min, max) = bounds(&model);
    assert_eq!((min, max), (Vec3::ZERO, Vec3::new(2.0, 1.0, 0.0)));
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    assert_eq!(world.resource::<Meshes>().len(), 1);
    let handles: Vec<_> = spawned
        .entities
        .iter()
        .map(|&e| *world.get::<MeshHandle>(e).unwrap())
        .collect();
    assert_eq!(handles, vec![MeshHandle(0), MeshHandle(0)]);
    assert_eq!(
        world
            .get::<Transform>(spawned.entities[1])
            .unwrap()
            .translation,
        Vec3::X
    );
    // NORMAL (accessor 2): all (0, 0, 1).
    assert!(
        model.primitives()[0]
            .mesh
            .normals()
            .iter()
            .all(|&n| n == Vec3::Z)
    );
    // A parent entity given to spawn becomes the root's parent.
    let parent = world.spawn(Transform::IDENTITY).id();
    let under = model.spawn(&mut world, Some(parent));
    assert_eq!(world.get::<ChildOf>(under.root).unwrap().parent(), parent);
    // … and reuses the mesh the first spawn stored: still one.
    assert_eq!(world.resource::<Meshes>().len(), 1);
}

#[test]
fn simple_sparse_accessor_displaces_three_vertices() {
    let model = load("SimpleSparseAccessor.gltf");
    let s = model.summary();
    // 36 indices → 12 triangles; no NORMAL → flat, un-indexed: 36 vertices.
    assert_eq!((s.entities, s.meshes, s.triangles), (1, 1, 12));
    // Base (view 1): (i, 0, 0) for i in 0..7, (i − 7, 1, 0) for i in 7..14. Sparse indices
    // (view 2, u16): 8, 10, 12; values (view 3): (1, 2, 0), (3, 3, 0), (5, 4, 0).
    // Indices (view 0) start 0, 8, 7: triangle 0 is (0,0,0), (1,2,0), (0,1,0).
    let mesh = &model.primitives()[0].mesh;
    assert_eq!(mesh.positions().len(), 36);
    assert_eq!(
        &mesh.positions()[..3],
        &[
            Vec3::ZERO,
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0)
        ]
    );
    // Triangle 4 = indices 2, 10, 9: (2,0,0), (3,3,0), (2,1,0).
    assert_eq!(
        &mesh.positions()[12..15],
        &[
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 3.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0)
        ]
    );
    assert!(mesh.positions().contains(&Vec3::new(5.0, 4.0, 0.0)));
    // POSITION max is (6, 4, 0): the displaced vertex 12 is the highest.
    let (min, max) = bounds(&model);
    assert_eq!((min, max), (Vec3::ZERO, Vec3::new(6.0, 4.0, 0.0)));
}

#[test]
fn triangles_with_and_without_indices() {
    for name in ["Triangle.gltf", "TriangleWithoutIndices.gltf"] {
        let model = load(name);
        let s = model.summary();
        assert_eq!(
            (s.entities, s.meshes, s.triangles, s.materials),
            (1, 1, 1, 1),
            "{name}"
        );
        // (0,0,0), (1,0,0), (0,1,0): flat normal (1,0,0) × (0,1,0) = +Z.
        let mesh = &model.primitives()[0].mesh;
        assert_eq!(mesh.positions(), &[Vec3::ZERO, Vec3::X, Vec3::Y]);
        assert_eq!(mesh.normals(), &[Vec3::Z; 3]);
        assert_eq!(mesh.indices(), &[0, 1, 2]);
        assert_eq!(bounds(&model), (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
        // No material: the glTF default (white, metallic 1, roughness 1), last in the list.
        let default = model.materials().last().unwrap();
        assert_eq!(model.primitives()[0].material, model.materials().len() - 1);
        assert_eq!(default.material.diffuse, Vec3::ONE);
        assert_eq!(
            default.material.lighting,
            Lighting::CookTorrance {
                roughness: 1.0,
                metallic: 1.0
            }
        );
        assert!(
            model.warnings().is_empty(),
            "{name}: {:?}",
            model.warnings()
        );
    }
}

#[test]
fn box_animated_imports_its_rest_pose() {
    let model = load("BoxAnimated.gltf");
    let s = model.summary();
    // Scene nodes 3 (mesh 1) and 0 → 1 → 2 (mesh 0): four entities, two meshes.
    // Accessor 3: 576 indices (192 triangles); accessor 0: 186 indices (62 triangles).
    assert_eq!(
        (s.entities, s.meshes, s.materials, s.triangles),
        (4, 2, 2, 254)
    );
    // Outer box POSITION ±0.5; the inner box (±0.335, ±0.5) lies inside; rotations
    // (−0, −0, −0, −1) are the identity.
    let (min, max) = bounds(&model);
    assert!(
        close(min, Vec3::splat(-0.5)) && close(max, Vec3::splat(0.5)),
        "{min} {max}"
    );
    // Its animation is imported (see the `animation` tests), not warned about.
    assert_eq!(model.animations().len(), 1);
    let outer = &model.materials()[1];
    assert_eq!(outer.name.as_deref(), Some("outer"));
    assert_eq!(outer.material.diffuse, Vec3::new(0.301_604, 0.533_542, 0.8));
    let mut world = World::new();
    let spawned = model.spawn(&mut world, None);
    let names: Vec<&str> = spawned
        .entities
        .iter()
        .map(|&e| world.get::<Name>(e).unwrap().as_str())
        .collect();
    assert_eq!(names, ["node 3", "node 0", "node 1", "node 2"]);
    assert_eq!(spawned.lights, 0);
}

#[test]
fn generated_tangents_follow_the_convention_of_a_files_own() {
    // NormalTangentMirrorTest supplies TANGENT (exported with its normal map). MikkTSpace
    // on the same positions, normals and TEXCOORD_0 must give each corner a tangent
    // pointing the same way with the same sign w: the (u, 1 − v) convention of
    // `Mesh::with_generated_tangents`. (Measured: every one of the 15 720 corners agrees.)
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(
        "../../tests/data/gltf-materials/NormalTangentMirrorTest/NormalTangentMirrorTest.gltf",
    );
    let model = Model::load(&path, &ImportOptions::default()).unwrap();
    let (mut corners, mut same_sign, mut same_direction) = (0usize, 0usize, 0usize);
    for primitive in model.primitives() {
        let mesh = &primitive.mesh;
        let Some(file) = mesh.tangents() else {
            continue;
        };
        let bare = lucent_scene::Mesh::new(
            "bare",
            mesh.positions().to_vec(),
            mesh.normals().to_vec(),
            mesh.indices().to_vec(),
        )
        .unwrap()
        .with_uvs(mesh.uvs().unwrap().to_vec())
        .unwrap()
        .with_generated_tangents(0)
        .unwrap();
        let generated = bare.tangents().unwrap();
        for (&i, &j) in mesh.indices().iter().zip(bare.indices()) {
            let (a, b) = (file[i as usize], generated[j as usize]);
            corners += 1;
            same_sign += usize::from(a.w == b.w);
            same_direction +=
                usize::from(a.truncate().normalize().dot(b.truncate().normalize()) > 0.9);
        }
    }
    assert!(corners > 10_000, "{corners} corners");
    let share = |n: usize| n as f64 / corners as f64;
    eprintln!(
        "generated vs file tangents: w agrees at {:.4}, direction at {:.4} of {corners} corners",
        share(same_sign),
        share(same_direction)
    );
    assert!(
        share(same_sign) >= 0.999,
        "w agrees at {:.4} of {corners} corners",
        share(same_sign)
    );
    assert!(
        share(same_direction) >= 0.999,
        "direction agrees at {:.4} of {corners} corners",
        share(same_direction)
    );
}
