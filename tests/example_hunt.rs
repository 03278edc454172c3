//! The second example game, lantern hunt (`crates/lucent/examples/hunt.rs`), played by
//! its scripted player: its last headless frame against the reference on every
//! backend, and its logic headless of any GPU — crates opened by clicking through the
//! ray cast, the lantern and the camera following the player as its children, the
//! beacon blinking, the glTF box animating by itself.

use crate::support::accuracy::check_image;
use crate::support::backends;
use lucent::app::App;
use lucent::scene::{Camera, GlobalTransform, PointLight, Visibility};

#[path = "../crates/lucent/examples/shared/hunt.rs"]
mod hunt;

const SIZE: (u32, u32) = (160, 120);

fn model() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/gltf-samples/BoxAnimated.gltf")
}

fn scripted() -> App {
    let mut app = App::new();
    app.set_size(SIZE.0, SIZE.1).unwrap();
    hunt::build(&mut app, &model()).unwrap();
    hunt::enable_autopilot(&mut app);
    app
}

#[test]
fn the_hunt_renders_its_last_scripted_frame_as_the_reference_does() {
    for backend in backends() {
        let mut app = scripted();
        app.set_backend(backend);
        let image = app
            .run_headless(100)
            .unwrap_or_else(|e| panic!("hunt on {}: {e}", backend.name()));
        // Some crates were opened by then, some are left.
        let opened = app.world().resource::<hunt::Hunt>().opened;
        assert!((1..hunt::CRATES as u32).contains(&opened), "{opened}");
        let expected = lucent_reference::render(app.world(), SIZE.0, SIZE.1).unwrap();
        check_image(
            &format!("example-hunt-{}", backend.name()),
            backend.name(),
            &expected,
            &expected.edge_mask(),
            &image,
        );
    }
}

#[test]
fn the_scripted_hunter_opens_crates_by_clicking_and_its_light_and_camera_follow_it() {
    let mut app = scripted();
    let placed = |app: &mut App| {
        let world = app.world_mut();
        let player = world
            .query_filtered::<&GlobalTransform, bevy_ecs::query::With<hunt::Player>>()
            .single(world)
            .unwrap()
            .translation();
        let (light, frame) = world
            .query::<(&PointLight, &GlobalTransform)>()
            .single(world)
            .unwrap();
        let lantern = light.placed(frame).position;
        let (camera, frame) = world
            .query::<(&Camera, &GlobalTransform)>()
            .single(world)
            .unwrap();
        (player, lantern, camera.placed(frame).position)
    };
    let beacon = |app: &mut App| {
        let world = app.world_mut();
        *world
            .query_filtered::<&Visibility, bevy_ecs::query::With<hunt::Beacon>>()
            .single(world)
            .unwrap()
    };
    let animated = |app: &mut App| {
        let world = app.world_mut();
        world
            .query::<&lucent::scene::AnimationPlayer>()
            .single(world)
            .unwrap()
            .time
    };
    let mut beacons = Vec::new();
    for frame in 1..=100 {
        app.update(1.0 / 60.0);
        app.end_frame();
        if frame == 30 || frame == 90 {
            beacons.push(beacon(&mut app));
        }
    }
    // Walked right for 30 frames (0.5 s at SPEED), then stood: the lantern and the
    // camera stand where their offsets in the player's frame put them.
    let (player, lantern, eye) = placed(&mut app);
    assert!(
        (player.x - 0.5 * hunt::SPEED).abs() < 1e-4 && player.z == 0.0,
        "{player}"
    );
    assert!(
        (lantern - (player + hunt::LANTERN)).length() < 1e-5,
        "{lantern}"
    );
    assert!((eye - (player + hunt::EYE)).length() < 1e-5, "{eye}");
    // Clicks at frames 40, 60, 80 and 100, each on a crate: four opened and hidden.
    let score = app.world().resource::<hunt::Hunt>().clone();
    assert_eq!(
        score,
        hunt::Hunt {
            opened: 4,
            missed: 0
        }
    );
    let world = app.world_mut();
    let hidden = world
        .query_filtered::<&Visibility, bevy_ecs::query::With<hunt::Crate>>()
        .iter(world)
        .filter(|v| **v == Visibility::Hidden)
        .count();
    assert_eq!(hidden, 4);
    // The beacon was shown at 0.5 s and hidden at 1.5 s; the glTF box played 100
    // frames' worth of its clip by itself.
    assert_eq!(beacons, [Visibility::Visible, Visibility::Hidden]);
    assert!((animated(&mut app) - 100.0 / 60.0).abs() < 1e-3);
}
