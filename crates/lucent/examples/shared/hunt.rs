//! Lantern hunt: walk the lantern-bearer around a yard at night (WASD or the arrow
//! keys) and click the crates to open them; each opened crate vanishes and scores.
//! Written only against `lucent::prelude`:
//!
//! - the lantern is a point light **parented** to the player, and the camera is a child
//!   of the player too, so both follow it with no copying;
//! - clicking casts a **ray from the cursor** (`Camera::ray_from_screen` on the camera
//!   placed by its entity, then `RayCast`) and opens the crate it hits first;
//! - opened crates are **hidden** (`Visibility::Hidden`), and a beacon on the gate
//!   blinks by hiding and showing itself every second;
//! - an **animated glTF model** (Khronos' BoxAnimated) plays by itself in a corner.
//!
//! The walking runs in `FixedUpdate`, so runs are the same whatever the frame rate. With
//! [`Autopilot`] (headless runs, the tests) a scripted player walks a little and clicks
//! on the crates in view, through the same input the mouse gives.

use lucent::prelude::*;
use std::path::Path;

/// Walking speed, units per second.
pub const SPEED: f32 = 3.0;
/// How far the player may walk from the centre of the yard along x and z.
pub const YARD: f32 = 6.0;
/// Crates in the yard.
pub const CRATES: usize = 9;
/// The lantern's place in the player's frame.
pub const LANTERN: Vec3 = Vec3::new(0.0, 1.4, 0.0);
/// The camera's eye in the player's frame (it looks at the player's feet).
pub const EYE: Vec3 = Vec3::new(0.0, 6.0, 7.0);

/// The player (the entity the lantern and the camera are children of).
#[derive(Component)]
pub struct Player;

/// A crate (named `crate k`).
#[derive(Component)]
pub struct Crate;

/// The blinking beacon.
#[derive(Component)]
pub struct Beacon;

/// The score.
#[derive(Resource, Clone, Debug, Default, PartialEq)]
pub struct Hunt {
    /// Crates opened.
    pub opened: u32,
    /// Clicks that hit no crate.
    pub missed: u32,
}

/// Present when a scripted player drives the input (headless runs).
#[derive(Resource, Clone, Copy, Debug, Default)]
pub struct Autopilot {
    /// Frames the script has run.
    pub frame: u32,
}

/// Builds the game into `app`; `model` is the BoxAnimated glTF file.
pub fn build(app: &mut App, model: &Path) -> Result<(), String> {
    let model = Model::load(model, &ImportOptions::default()).map_err(|e| e.to_string())?;
    let world = app.world_mut();
    let (cube, sphere, ground) = {
        let mut meshes = world.resource_mut::<Meshes>();
        (
            meshes.add(primitives::cube(1.0).map_err(|e| e.to_string())?),
            meshes.add(primitives::sphere(0.35, 24, 12).map_err(|e| e.to_string())?),
            meshes.add(primitives::plane(2.0 * YARD + 4.0).map_err(|e| e.to_string())?),
        )
    };
    world.insert_resource(Ambient(Vec3::splat(0.08)));
    world.insert_resource(ClearColor(Vec4::new(0.01, 0.01, 0.03, 1.0)));
    world.spawn((
        ground,
        Material::colored(Vec3::new(0.35, 0.45, 0.3), Shading::Phong),
    ));
    // The moon: dim, from the side, aimed with its transform.
    world.spawn((
        DirectionalLight::along_local_z(Vec3::splat(0.25)),
        Transform::IDENTITY.looking_to(Vec3::new(-0.5, -1.0, -0.4), Vec3::Y),
    ));
    // The player with its body, its lantern and its camera.
    let player = world.spawn((Player, Transform::IDENTITY)).id();
    world.spawn((
        sphere,
        Material {
            emissive: Vec3::new(0.2, 0.15, 0.05),
            ..Material::colored(Vec3::new(0.9, 0.7, 0.3), Shading::Phong)
                .with_specular(Vec3::splat(0.5), 32.0)
        },
        Transform::from_translation(Vec3::new(0.0, 0.35, 0.0)),
        ChildOf(player),
    ));
    world.spawn((
        PointLight {
            attenuation: Attenuation {
                constant: 1.0,
                linear: 0.1,
                quadratic: 0.05,
                range: None,
            },
            ..PointLight::new(LANTERN, Vec3::new(1.6, 1.2, 0.7))
        },
        ChildOf(player),
    ));
    world.spawn((
        Camera {
            position: EYE,
            target: Vec3::ZERO,
            ..Camera::at_entity()
        },
        ChildOf(player),
    ));
    // Crates in a ring around the player's start.
    for k in 0..CRATES {
        let angle = k as f32 / CRATES as f32 * std::f32::consts::TAU;
        let at = Vec3::new(3.5 * angle.cos(), 0.35, 3.5 * angle.sin() - 1.0);
        world.spawn((
            cube,
            Material::colored(Vec3::new(0.6, 0.4, 0.2), Shading::Phong),
            Transform::from_translation(at)
                .with_rotation(Quat::from_rotation_y(angle))
                .with_scale(Vec3::splat(0.7)),
            Crate,
            Visibility::Inherited,
            Name::new(format!("crate {k}")),
        ));
    }
    world.spawn((
        cube,
        Material {
            emissive: Vec3::new(0.9, 0.1, 0.1),
            ..Material::colored(Vec3::splat(0.1), Shading::Flat)
        },
        Transform::from_translation(Vec3::new(0.0, 1.5, -YARD)).with_scale(Vec3::splat(0.4)),
        Beacon,
        Visibility::Visible,
    ));
    // The animated box plays by itself (its player came with the model).
    let corner = world
        .spawn(
            Transform::from_translation(Vec3::new(-YARD + 1.0, 0.0, -YARD + 1.0))
                .with_scale(Vec3::splat(0.8)),
        )
        .id();
    model.spawn(world, Some(corner));
    world.insert_resource(Hunt::default());
    // The score in the top-right corner, on a dark panel drawn under it (lower `z`).
    world.spawn((
        UiRect {
            size: Vec2::new(232.0, 28.0),
            color: Vec4::new(0.0, 0.0, 0.0, 0.5),
        },
        ScreenPosition {
            z: -1,
            ..ScreenPosition::new(Anchor::TopRight, Vec2::new(-4.0, 4.0))
        },
    ));
    world.spawn((
        Text::new(scoreboard(&Hunt::default())).with_size(16.0),
        ScreenPosition::new(Anchor::TopRight, Vec2::new(-12.0, 8.0)),
        Scoreboard,
    ));
    app.add_systems(PreUpdate, autopilot);
    app.add_systems(FixedUpdate, walk);
    app.add_systems(Update, (open_clicked_crate, blink, show_score).chain());
    Ok(())
}

/// The text entity that shows the score.
#[derive(Component)]
pub struct Scoreboard;

/// What the scoreboard says for `hunt`.
pub fn scoreboard(hunt: &Hunt) -> String {
    format!("crates {} / {CRATES}  missed {}", hunt.opened, hunt.missed)
}

/// The scoreboard follows the hunt (set only when it changes).
fn show_score(hunt: Res<Hunt>, mut boards: Query<&mut Text, With<Scoreboard>>) {
    let says = scoreboard(&hunt);
    for mut text in &mut boards {
        if text.text != says {
            text.text = says.clone();
        }
    }
}

/// Lets the scripted player drive the input.
pub fn enable_autopilot(app: &mut App) {
    app.world_mut().insert_resource(Autopilot::default());
}

/// Walks the player from the keys, one fixed step.
pub fn walk(input: Res<Input>, time: Res<Time>, mut players: Query<&mut Transform, With<Player>>) {
    let axis = |minus: [Key; 2], plus: [Key; 2]| {
        let held = |keys: [Key; 2]| keys.iter().any(|k| input.pressed(*k));
        held(plus) as i32 as f32 - held(minus) as i32 as f32
    };
    let step = Vec3::new(
        axis([Key::Left, Key::A], [Key::Right, Key::D]),
        0.0,
        axis([Key::Up, Key::W], [Key::Down, Key::S]),
    );
    if step == Vec3::ZERO {
        return;
    }
    for mut transform in &mut players {
        let next = transform.translation + step.normalize() * SPEED * time.fixed_step();
        transform.translation =
            next.clamp(Vec3::new(-YARD, 0.0, -YARD), Vec3::new(YARD, 0.0, YARD));
    }
}

/// A left click opens the crate under the cursor: the ray from the camera (placed by
/// its entity, the player) through the cursor, cast against what is drawn.
pub fn open_clicked_crate(
    input: Res<Input>,
    window: Res<WindowSize>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    mut rays: RayCast,
    mut crates: Query<&mut Visibility, With<Crate>>,
    mut hunt: ResMut<Hunt>,
) {
    let Some(cursor) = input
        .cursor()
        .filter(|_| input.button_just_pressed(MouseButton::Left))
    else {
        return;
    };
    let Ok((camera, frame)) = cameras.single() else {
        return;
    };
    let Some(ray) = camera
        .placed(frame)
        .ray_from_screen(cursor, (window.width, window.height))
    else {
        return;
    };
    let hit = rays.nearest(&ray, &RayCastSettings::default());
    match hit.and_then(|h| crates.get_mut(h.entity).ok()) {
        Some(mut visibility) => {
            *visibility = Visibility::Hidden;
            hunt.opened += 1;
        }
        None => hunt.missed += 1,
    }
}

/// The beacon shows itself in even seconds and hides in odd ones.
pub fn blink(time: Res<Time>, mut beacons: Query<&mut Visibility, With<Beacon>>) {
    let shown = (time.elapsed() as u64).is_multiple_of(2);
    let want = if shown {
        Visibility::Visible
    } else {
        Visibility::Hidden
    };
    for mut visibility in &mut beacons {
        visibility.set_if_neq(want);
    }
}

/// The scripted player: walks right for half a second, then every 20 frames clicks on
/// the centre of the nearest crate still closed whose centre is in view.
#[allow(clippy::type_complexity)]
pub fn autopilot(
    pilot: Option<ResMut<Autopilot>>,
    mut input: ResMut<Input>,
    window: Res<WindowSize>,
    cameras: Query<(&Camera, &GlobalTransform)>,
    crates: Query<(&GlobalTransform, &Visibility), With<Crate>>,
) {
    let Some(mut pilot) = pilot else {
        return;
    };
    pilot.frame += 1;
    input.release_button(MouseButton::Left);
    if pilot.frame <= 30 {
        input.press(Key::D);
        return;
    }
    input.release(Key::D);
    if !pilot.frame.is_multiple_of(20) {
        return;
    }
    let Ok((camera, frame)) = cameras.single() else {
        return;
    };
    let camera = camera.placed(frame);
    let size = (window.width, window.height);
    let target = crates
        .iter()
        .filter(|(_, v)| **v != Visibility::Hidden)
        .filter_map(|(t, _)| {
            let centre = t.translation();
            let pixel = camera.world_to_screen(centre, size)?;
            let inside = pixel.x > 0.0
                && pixel.y > 0.0
                && pixel.x < size.0 as f32
                && pixel.y < size.1 as f32;
            inside.then_some((centre.distance(camera.position), pixel))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    if let Some((_, pixel)) = target {
        input.move_cursor(Some(pixel));
        input.press_button(MouseButton::Left);
    }
}
