//! Orb race for two on one screen: each player has half of it (SPEC §11: two cameras
//! with a `CameraViewport` each), a minimap camera looks down from above in the middle
//! of the top edge, and markers only the minimap draws (`RenderLayers`) show where the
//! players are. W/S and A/D drive the red kart, Up/Down and Left/Right the blue one;
//! driving through an orb collects it. The score of each is a text over its half.

use bevy_ecs::prelude::*;
use lucent::app::{FixedUpdate, Input, Key, Time, Update};
use lucent::scene::glam::{Vec2, Vec3};
use lucent::scene::{
    Ambient, Anchor, Camera, CameraViewport, ClearColor, DirectionalLight, Material, Meshes,
    Projection, RenderLayers, ScreenPosition, Shading, Text, Transform, ViewRect, Visibility,
    primitives,
};

/// Forward speed, units per second.
pub const SPEED: f32 = 3.0;
/// Turn rate, radians per second.
pub const TURN: f32 = 2.0;
/// How close a kart's centre must come to an orb's to collect it.
pub const REACH: f32 = 0.7;

/// One player: its kart, camera, marker and score text.
#[derive(Component, Clone, Copy, Debug)]
pub struct Player {
    /// 0 (red, left half) or 1 (blue, right half).
    pub index: usize,
    /// Heading in radians about +y (0 looks along −z).
    pub heading: f32,
    /// Orbs collected.
    pub score: u32,
}

/// An orb still to collect.
#[derive(Component)]
pub struct Orb;

/// A player's camera, following the kart of `Player::index`.
#[derive(Component)]
pub struct Follow(pub usize);

/// A player's score label.
#[derive(Component)]
pub struct Score(pub usize);

/// Keys of each player: forward, back, left, right.
const KEYS: [[Key; 4]; 2] = [
    [Key::W, Key::S, Key::A, Key::D],
    [Key::Up, Key::Down, Key::Left, Key::Right],
];

/// Builds the course, the karts, the three cameras and the systems into `app`.
pub fn build(app: &mut lucent::app::App) {
    let world = app.world_mut();
    let (floor, kart, orb, marker) = {
        let mut meshes = world.resource_mut::<Meshes>();
        (
            meshes.add(primitives::plane(16.0).expect("a plane")),
            meshes.add(primitives::cube(0.6).expect("a cube")),
            meshes.add(primitives::sphere(0.3, 16, 8).expect("a sphere")),
            meshes.add(primitives::cube(1.2).expect("a cube")),
        )
    };
    world.insert_resource(Ambient(Vec3::splat(0.3)));
    world.insert_resource(ClearColor(lucent::scene::glam::Vec4::new(
        0.4, 0.6, 0.9, 1.0,
    )));
    world.spawn(DirectionalLight {
        direction: Vec3::new(-0.4, -1.0, -0.3),
        intensity: Vec3::splat(0.8),
        shadows: None,
    });
    world.spawn((
        floor,
        Material::colored(Vec3::new(0.35, 0.55, 0.3), Shading::Phong),
        Transform::from_translation(Vec3::new(0.0, -0.3, 0.0)),
    ));
    for k in 0..10 {
        let angle = k as f32 * 0.63;
        let radius = 2.5 + (k % 3) as f32 * 1.6;
        world.spawn((
            Orb,
            Visibility::Inherited,
            orb,
            Material::colored(Vec3::new(1.0, 0.85, 0.2), Shading::Phong)
                .with_specular(Vec3::ONE, 40.0),
            Transform::from_translation(Vec3::new(angle.cos(), 0.0, angle.sin()) * radius),
        ));
    }
    let colors = [Vec3::new(0.9, 0.2, 0.15), Vec3::new(0.2, 0.35, 0.95)];
    for (index, color) in colors.into_iter().enumerate() {
        let start = Vec3::new(if index == 0 { -1.0 } else { 1.0 }, 0.0, 6.0);
        let player = Player {
            index,
            heading: 0.0,
            score: 0,
        };
        let kart = world
            .spawn((
                player,
                kart,
                Material::colored(color, Shading::Flat),
                Transform::from_translation(start),
            ))
            .id();
        // The marker: drawn by the minimap alone (layer 1), riding above the kart.
        world.spawn((
            marker,
            Material {
                unlit: true,
                ..Material::colored(color, Shading::Flat)
            },
            Transform::from_translation(Vec3::new(0.0, 3.0, 0.0)),
            RenderLayers::layer(1),
            lucent::scene::ChildOf(kart),
        ));
        world.spawn((
            Follow(index),
            Camera {
                projection: Projection::Perspective {
                    fov_y_degrees: 55.0,
                    near: 0.1,
                    far: 60.0,
                },
                ..Camera::default()
            },
            CameraViewport {
                order: index as i32,
                rect: ViewRect::Fraction {
                    x: 0.5 * index as f32,
                    y: 0.0,
                    width: 0.5,
                    height: 1.0,
                },
                clear: true,
            },
        ));
        let anchor = if index == 0 {
            Anchor::TopLeft
        } else {
            Anchor::TopRight
        };
        let offset = Vec2::new(if index == 0 { 8.0 } else { -8.0 }, 6.0);
        world.spawn((
            Score(index),
            Text::new("0").with_size(16.0).with_color(color.extend(1.0)),
            ScreenPosition::new(anchor, offset),
        ));
    }
    // The minimap: straight down over the whole course, on top of both halves; it
    // draws the markers and everything on layer 0.
    world.spawn((
        Camera {
            projection: Projection::Orthographic {
                height: 17.0,
                near: 0.1,
                far: 40.0,
            },
            position: Vec3::new(0.0, 20.0, 0.0),
            target: Vec3::ZERO,
            up: Vec3::NEG_Z,
            ..Camera::default()
        },
        CameraViewport {
            order: 2,
            rect: ViewRect::Fraction {
                x: 0.4,
                y: 0.0,
                width: 0.2,
                height: 0.3,
            },
            clear: true,
        },
        RenderLayers::layer(0).with(1),
    ));
    app.add_systems(FixedUpdate, (drive, collect).chain());
    app.add_systems(Update, (follow, show_scores));
}

/// Each kart turns and moves by its player's keys.
pub fn drive(input: Res<Input>, time: Res<Time>, mut karts: Query<(&mut Player, &mut Transform)>) {
    let dt = time.fixed_step();
    for (mut player, mut transform) in &mut karts {
        let [forward, back, left, right] = KEYS[player.index];
        let turn = input.pressed(left) as i32 - input.pressed(right) as i32;
        player.heading += turn as f32 * TURN * dt;
        let along = input.pressed(forward) as i32 - input.pressed(back) as i32;
        let direction = Vec3::new(-player.heading.sin(), 0.0, -player.heading.cos());
        transform.translation += direction * (along as f32 * SPEED * dt);
        transform.translation = transform
            .translation
            .clamp(Vec3::splat(-7.5), Vec3::splat(7.5));
        transform.rotation = lucent::scene::glam::Quat::from_rotation_y(player.heading);
    }
}

/// A kart that reaches an orb collects it: the orb is hidden, the score goes up.
pub fn collect(
    mut karts: Query<(&mut Player, &Transform), Without<Orb>>,
    mut orbs: Query<(&Transform, &mut Visibility), With<Orb>>,
) {
    for (mut player, kart) in &mut karts {
        for (orb, mut visibility) in &mut orbs {
            if *visibility != Visibility::Hidden
                && orb.translation.distance(kart.translation) < REACH
            {
                *visibility = Visibility::Hidden;
                player.score += 1;
            }
        }
    }
}

/// Each player's camera sits behind and above its kart, looking ahead of it.
pub fn follow(karts: Query<(&Player, &Transform)>, mut cameras: Query<(&Follow, &mut Camera)>) {
    for (player, kart) in &karts {
        let behind = Vec3::new(player.heading.sin(), 0.0, player.heading.cos());
        for (follow, mut camera) in &mut cameras {
            if follow.0 == player.index {
                let position = kart.translation + behind * 3.0 + Vec3::Y * 1.6;
                let target = kart.translation - behind * 2.0;
                if camera.position != position || camera.target != target {
                    camera.position = position;
                    camera.target = target;
                }
            }
        }
    }
}

/// The score texts, changed only when a score did.
pub fn show_scores(players: Query<&Player>, mut labels: Query<(&Score, &mut Text)>) {
    for player in &players {
        for (score, mut text) in &mut labels {
            let value = player.score.to_string();
            if score.0 == player.index && text.text != value {
                text.text = value;
            }
        }
    }
}
