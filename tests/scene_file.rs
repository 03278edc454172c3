//! Scene files: defaults, the documented names, and errors that name what is wrong.

use lucent_scene::scene_file::Light;
use lucent_scene::{Projection, SceneError, SceneFile, Shading};

fn parse(text: &str) -> Result<SceneFile, SceneError> {
    SceneFile::parse(text, "test.ron")
}

fn error(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_issue_example_parses_with_every_documented_name() {
    let scene = parse(
        r#"Scene(
  clear_color: (0.0, 0.0, 0.0, 1.0),
  ambient: (0.1, 0.1, 0.1),
  camera: (
    projection: Perspective(fov_y_degrees: 45.0, near: 0.1, far: 100.0),
    position: (0.0, 0.0, 5.0), target: (0.0, 0.0, 0.0), up: (0.0, 1.0, 0.0),
  ),
  lights: [
    Point(position: (2.0, 3.0, 4.0), intensity: (1.0, 1.0, 1.0)),
    Directional(direction: (0.0, -1.0, -1.0), intensity: (0.5, 0.5, 0.5)),
  ],
  entities: [(
    mesh: Sphere(radius: 1.0, sectors: 64, stacks: 32),
    transform: (translation: (0.0, 0.0, 0.0), rotation_degrees: (0.0, 0.0, 0.0), scale: (1.0, 1.0, 1.0)),
    material: (ambient: (1.0, 0.2, 0.2), diffuse: (1.0, 0.2, 0.2), specular: (1.0, 1.0, 1.0), shininess: 32.0, shading: Phong),
  )],
)"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.lights.len(), 2);
    assert!(matches!(scene.lights[1], Light::Directional(_)));
    assert_eq!(
        scene.entities[0].mesh.as_ref().unwrap().positions().len(),
        65 * 33
    );
    assert_eq!(scene.entities[0].material.shininess, 32.0);
}

#[test]
fn empty_scene_takes_the_documented_defaults() {
    let scene = parse("Scene()").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.clear_color.to_array(), [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(scene.ambient.to_array(), [0.0; 3]);
    assert_eq!(scene.camera.position.to_array(), [0.0, 0.0, 5.0]);
    assert_eq!(
        scene.camera.projection,
        Projection::Perspective {
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0
        }
    );
    let scene =
        parse("Scene(entities: [(mesh: Cube(size: 2.0))])").unwrap_or_else(|e| panic!("{e}"));
    let m = scene.entities[0].material;
    assert_eq!(
        (m.ambient.x, m.diffuse.x, m.specular.x, m.shininess),
        (0.2, 0.8, 0.0, 0.0)
    );
    assert_eq!(m.shading, Shading::Phong);
}

#[test]
fn rotation_order_is_x_then_y_then_z() {
    let scene = parse(
        "Scene(entities: [(mesh: Cube(), transform: (rotation_degrees: (90.0, 90.0, 0.0)))])",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let r = scene.entities[0].transform.rotation;
    // X first: +Y → +Z; then Y (90°): +Z → +X.
    let v = r * glam::Vec3::Y;
    assert!(v.abs_diff_eq(glam::Vec3::X, 1e-6), "{v}");
}

#[test]
fn unknown_field_is_named_with_its_line() {
    let e = error("Scene(\n  ambient: (0.1, 0.1, 0.1),\n  colour: (1.0, 0.0, 0.0),\n)");
    assert!(e.contains("colour") && e.starts_with("test.ron:3:"), "{e}");
    let e = error("Scene(entities: [(mesh: Cube(size: 1.0), material: (shine: 3.0))])");
    assert!(e.contains("shine"), "{e}");
    let e = error("Scene(entities: [(mesh: Cube(edge: 1.0))])");
    assert!(e.contains("edge"), "{e}");
}

#[test]
fn wrong_type_is_an_error_with_position() {
    let e = error("Scene(\n  ambient: \"bright\",\n)");
    assert!(e.starts_with("test.ron:2:"), "{e}");
    let e = error("Scene(entities: [(mesh: Sphere(sectors: -3))])");
    assert!(e.starts_with("test.ron:1:"), "{e}");
}

#[test]
fn index_out_of_range_names_the_mesh() {
    let e = error(
        r#"Scene(entities: [(name: Some("wedge"), mesh: Triangles(
            positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)],
            indices: [0, 1, 7]))])"#,
    );
    assert!(
        e.contains("wedge") && e.contains("index 7") && e.contains("3 vertices"),
        "{e}"
    );
}

#[test]
fn nan_and_out_of_range_values_are_rejected() {
    let e = error("Scene(ambient: (NaN, 0.0, 0.0))");
    assert!(e.contains("ambient") && e.contains("finite"), "{e}");
    let e = error("Scene(entities: [(mesh: Cube(), material: (diffuse: (1.5, 0.0, 0.0)))])");
    assert!(e.contains("entities[0].material.diffuse"), "{e}");
    let e = error("Scene(entities: [(mesh: Cube(), transform: (scale: (1.0, 0.0, 1.0)))])");
    assert!(e.contains("scale"), "{e}");
    let e = error("Scene(lights: [Point(position: (0.0, inf, 0.0), intensity: (1.0, 1.0, 1.0))])");
    assert!(e.contains("lights[0].position"), "{e}");
    let e = error("Scene(camera: (position: (0.0, 0.0, 0.0)))");
    assert!(e.contains("camera"), "{e}");
    let e = error(
        "Scene(entities: [(mesh: Triangles(positions: [(0.0, 0.0, 0.0)], normals: Some([]), indices: Some([0, 0, 0])))])",
    );
    assert!(e.contains("1 positions but 0 normals"), "{e}");
}

#[test]
fn triangles_without_normals_get_area_weighted_ones() {
    let scene = parse(
        "Scene(entities: [(mesh: Triangles(positions: [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)]))])",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mesh = scene.entities[0].mesh.as_ref().unwrap();
    assert_eq!(mesh.indices(), &[0, 1, 2]);
    assert!(mesh.normals().iter().all(|n| *n == glam::Vec3::Z));
}

#[test]
fn showcase_parses() {
    let scene = lucent_scene::showcase::showcase().unwrap_or_else(|e| panic!("{e}"));
    let shadings: Vec<_> = scene.entities.iter().map(|e| e.material.shading).collect();
    // The floor, then the lecture's three models.
    assert_eq!(
        shadings,
        [
            Shading::Phong,
            Shading::Flat,
            Shading::Gouraud,
            Shading::Phong
        ]
    );
    assert_eq!(scene.lights.len(), 2);
}

#[test]
fn alpha_and_alpha_mode_parse_and_are_checked() {
    let scene = parse(
        "Scene(camera: (transparency: Unsorted), entities: [(mesh: Cube(), material: (alpha: 0.25, alpha_mode: Blend, two_sided: true))])",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let m = scene.entities[0].material;
    assert_eq!(
        (m.alpha, m.alpha_mode, m.two_sided),
        (0.25, lucent_scene::AlphaMode::Blend, true)
    );
    assert_eq!(
        scene.camera.transparency,
        lucent_scene::TransparencyMode::Unsorted
    );
    let default = parse("Scene(entities: [(mesh: Cube())])").unwrap_or_else(|e| panic!("{e}"));
    let m = default.entities[0].material;
    assert_eq!(
        (m.alpha, m.alpha_mode, m.two_sided),
        (1.0, lucent_scene::AlphaMode::Opaque, false)
    );
    for bad in ["1.5", "-0.1", "NaN"] {
        let e = error(&format!(
            "Scene(entities: [(mesh: Cube(), material: (alpha: {bad}))])"
        ));
        assert!(e.contains("entities[0].material.alpha"), "{bad}: {e}");
    }
    let masked = parse("Scene(entities: [(mesh: Cube(), material: (alpha_mode: Mask(0.5)))])")
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        masked.entities[0].material.alpha_mode,
        lucent_scene::AlphaMode::Mask(0.5)
    );
    let e = error("Scene(entities: [(mesh: Cube(), material: (alpha_mode: Mask(1.5)))])");
    assert!(e.contains("entities[0].material.alpha_mode"), "{e}");
}

#[test]
fn lights_and_lighting_models_parse_with_defaults() {
    let scene = parse(
        r#"Scene(lights: [
            Point(position: (0.0, 1.0, 0.0), intensity: (1.0, 1.0, 1.0), attenuation: (1.0, 0.5, 0.25)),
            Spot(position: (0.0, 2.0, 0.0), direction: (0.0, -1.0, 0.0), cutoff_degrees: 30.0, intensity: (1.0, 1.0, 1.0)),
        ], entities: [
            (mesh: Cube(), material: (lighting: CookTorrance(roughness: 0.3))),
            (mesh: Cube(), material: (lighting: BlinnPhong, unlit: true)),
        ])"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let Light::Point(point) = scene.lights[0] else {
        panic!("a point light")
    };
    assert_eq!(
        (point.attenuation.linear, point.attenuation.quadratic),
        (0.5, 0.25)
    );
    let Light::Spot(spot) = scene.lights[1] else {
        panic!("a spot light")
    };
    assert_eq!(
        (spot.exponent, spot.attenuation),
        (0.0, lucent_scene::Attenuation::NONE)
    );
    assert_eq!(
        scene.entities[0].material.lighting,
        lucent_scene::Lighting::CookTorrance {
            roughness: 0.3,
            metallic: 0.0
        }
    );
    assert!(scene.entities[1].material.unlit);
}

#[test]
fn out_of_range_light_values_name_the_light() {
    let spot = |cutoff: &str, extra: &str| {
        format!(
            "Scene(lights: [Point(position: (0.0, 0.0, 0.0), intensity: (1.0, 1.0, 1.0)), Spot(position: (0.0, 0.0, 0.0), direction: (0.0, -1.0, 0.0), cutoff_degrees: {cutoff}, intensity: (1.0, 1.0, 1.0){extra})])"
        )
    };
    for (text, needle) in [
        (spot("0.0", ""), "lights[1].cutoff_degrees"),
        (spot("90.5", ""), "lights[1].cutoff_degrees"),
        (spot("45.0", ", attenuation: (0.0, 0.0, 0.0)"), "lights[1].attenuation"),
        (spot("45.0", ", exponent: -1.0"), "lights[1].exponent"),
        (
            "Scene(lights: [Point(position: (0.0, 0.0, 0.0), intensity: (1.0, -0.5, 1.0))])".to_owned(),
            "lights[0].intensity",
        ),
        (
            "Scene(lights: [Point(position: (0.0, 0.0, 0.0), intensity: (1.0, 1.0, 1.0), attenuation: (1.0, -1.0, 0.0))])".to_owned(),
            "lights[0].attenuation",
        ),
        (
            "Scene(entities: [(mesh: Cube(), material: (lighting: CookTorrance(roughness: 0.0)))])".to_owned(),
            "roughness",
        ),
        (
            "Scene(entities: [(mesh: Cube(), material: (lighting: CookTorrance(metallic: 2.0)))])".to_owned(),
            "metallic",
        ),
    ] {
        let e = error(&text);
        assert!(e.contains(needle), "`{needle}` missing in: {e}");
    }
}

#[test]
fn children_are_placed_relative_to_their_parents_and_errors_name_their_path() {
    // A group node at x = 2 turned 90° about Y, a child cube 1 unit along its +X (world
    // −Z), and a grandchild sphere 1 unit above that.
    let scene = parse(
        "Scene(entities: [(name: \"arm\", transform: (translation: (2.0, 0.0, 0.0), rotation_degrees: (0.0, 90.0, 0.0)),
           children: [(mesh: Cube(), transform: (translation: (1.0, 0.0, 0.0)),
                       children: [(mesh: Sphere(), transform: (translation: (0.0, 1.0, 0.0)))])])])",
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(scene.entities[0].mesh.is_none(), "a group node");
    assert_eq!(scene.entities[0].children.len(), 1);
    let mut world = bevy_ecs::world::World::new();
    scene.spawn(&mut world);
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems(lucent_scene::propagate_transforms);
    schedule.run(&mut world);
    // The placed entities of the scene (its lights and camera, placed at the
    // origin by identity transforms, are left out).
    let mut placed: Vec<(bool, glam::Vec3)> = world
        .query_filtered::<(
            Option<&lucent_scene::MeshHandle>,
            &lucent_scene::GlobalTransform,
        ), (
            bevy_ecs::query::Without<lucent_scene::Camera>,
            bevy_ecs::query::Without<lucent_scene::PointLight>,
            bevy_ecs::query::Without<lucent_scene::DirectionalLight>,
            bevy_ecs::query::Without<lucent_scene::SpotLight>,
        )>()
        .iter(&world)
        .map(|(mesh, global)| (mesh.is_some(), global.translation()))
        .collect();
    placed.sort_by(|a, b| a.1.y.total_cmp(&b.1.y).then(a.0.cmp(&b.0)));
    let expected = [
        (false, glam::Vec3::new(2.0, 0.0, 0.0)),
        (true, glam::Vec3::new(2.0, 0.0, -1.0)),
        (true, glam::Vec3::new(2.0, 1.0, -1.0)),
    ];
    assert_eq!(placed.len(), 3);
    for ((mesh, at), (want_mesh, want)) in placed.iter().zip(expected) {
        assert_eq!(*mesh, want_mesh);
        assert!((*at - want).length() < 1e-5, "{at} vs {want}");
    }
    let e = error(
        "Scene(entities: [(name: \"arm\", children: [(mesh: Cube()), (mesh: Cube(size: -1.0))])])",
    );
    assert!(e.contains("entities[0] `arm`.children[1].mesh"), "{e}");
}

#[test]
fn gltf_meshes_without_an_importer_are_errors_that_say_what_to_use() {
    let e = error("Scene(entities: [(mesh: Gltf(\"model.gltf\"))])");
    assert!(
        e.contains("entities[0].mesh") && e.contains("lucent::load_scene"),
        "{e}"
    );
}

#[test]
fn cameras_viewports_layers_and_ui_come_from_the_file() {
    let scene = parse(
        r#"Scene(
          camera: (position: (0.0, 0.0, 5.0),
                   viewport: (rect: Fraction(x: 0.0, y: 0.0, width: 0.5, height: 1.0))),
          cameras: [(position: (0.0, 0.0, -5.0), layers: [0, 3],
                     viewport: (order: 1, rect: Pixels(x: 40, y: 0, width: 40, height: 30),
                                clear: false))],
          entities: [(mesh: Cube(), layers: [3])],
          ui: [
            Text(text: "P1 0", size: 12.0, anchor: TopRight, offset: (-4.0, 2.0), z: 2),
            Rect(size: (30.0, 4.0), color: (1.0, 0.0, 0.0, 0.5), anchor: Bottom),
          ],
        )"#,
    )
    .unwrap();
    let mut world = bevy_ecs::world::World::new();
    scene.spawn(&mut world);
    let mut q = world.query::<(
        &lucent_scene::Camera,
        Option<&lucent_scene::CameraViewport>,
        Option<&lucent_scene::RenderLayers>,
    )>();
    let mut cameras: Vec<_> = q
        .iter(&world)
        .map(|(c, v, l)| (c.position.z, v.copied(), l.copied()))
        .collect();
    cameras.sort_by(|a, b| a.0.total_cmp(&b.0));
    let half = lucent_scene::ViewRect::Fraction {
        x: 0.0,
        y: 0.0,
        width: 0.5,
        height: 1.0,
    };
    assert_eq!(cameras[1].1.unwrap().rect, half);
    assert!(cameras[1].1.unwrap().clear && cameras[1].2.is_none());
    let inset = cameras[0].1.unwrap();
    assert_eq!((inset.order, inset.clear), (1, false));
    assert_eq!(cameras[0].2, Some(lucent_scene::RenderLayers(0b1001)));
    let mut q = world.query_filtered::<&lucent_scene::RenderLayers, bevy_ecs::query::With<lucent_scene::MeshHandle>>();
    assert_eq!(q.single(&world).unwrap().0, 1 << 3);
    let mut q = world.query::<(
        &lucent_scene::ScreenPosition,
        Option<&lucent_scene::Text>,
        Option<&lucent_scene::UiRect>,
    )>();
    let ui: Vec<_> = q.iter(&world).collect();
    assert_eq!(ui.len(), 2);
    let text = ui.iter().find_map(|(p, t, _)| t.map(|t| (p, t))).unwrap();
    assert_eq!(
        (text.1.text.as_str(), text.1.size, text.0.z),
        ("P1 0", 12.0, 2)
    );
    assert_eq!(text.0.anchor, lucent_scene::Anchor::TopRight);
    let rect = ui.iter().find_map(|(p, _, r)| r.map(|r| (p, r))).unwrap();
    assert_eq!(rect.1.size, glam::Vec2::new(30.0, 4.0));
}

#[test]
fn bad_layers_viewports_and_ui_are_errors_naming_the_field() {
    for (text, field) in [
        (
            "Scene(entities: [(mesh: Cube(), layers: [32])])",
            "entities[0].layers",
        ),
        ("Scene(cameras: [(layers: [40])])", "cameras[0].layers"),
        (
            "Scene(camera: (viewport: (rect: Fraction(x: 0.0, y: 0.0, width: 0.0, height: 1.0))))",
            "camera.viewport.rect",
        ),
        ("Scene(ui: [Text(text: \"x\", size: 0.0)])", "ui[0]"),
        ("Scene(ui: [Rect(size: (-1.0, 2.0))])", "ui[0]"),
        (
            "Scene(ui: [Rect(size: (1.0, 2.0), color: (2.0, 0.0, 0.0, 1.0))])",
            "ui[0].color",
        ),
        (
            "Scene(ui: [Text(text: \"x\", offset: (1e9, 0.0))])",
            "ui[0].offset",
        ),
        (
            "Scene(entities: [(mesh: Cube(), layers: [])])",
            "entities[0].layers",
        ),
        (
            "Scene(camera: (viewport: (rect: Pixels(x: 0, y: 0, width: 0, height: 4))))",
            "camera.viewport.rect",
        ),
        (
            "Scene(camera: (viewport: (rect: Fraction(x: 2.0, y: 0.0, width: 0.5, height: 1.0))))",
            "camera.viewport.rect",
        ),
        (
            "Scene(camera: (msaa: 4, viewport: (clear: false)))",
            "camera.viewport.clear",
        ),
    ] {
        let message = error(text);
        assert!(message.contains(field), "{text}: {message}");
    }
    // Unknown fields inside the new variants are errors too.
    for text in [
        "Scene(ui: [Text(text: \"x\", colour: (1.0, 1.0, 1.0, 1.0))])",
        "Scene(camera: (viewport: (rect: Pixels(x: 0, y: 0, width: 8, height: 8, wdith: 3))))",
    ] {
        let message = error(text);
        assert!(
            message.contains("colour") || message.contains("wdith"),
            "{text}: {message}"
        );
    }
}
