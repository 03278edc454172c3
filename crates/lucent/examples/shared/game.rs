//! Gates: steer a ship (Left/Right or A/D) through the gaps of transparent gates
//! flying at you. Each gate flown through scores a point; touching a gate's pane costs
//! one of three lives, and the last one loses; reaching the end alive wins. R restarts. The logic runs in `FixedUpdate` (60 steps a
//! second), so a run is the same whatever the frame rate; the `Game` resource is the
//! whole state, which the tests drive with scripted input.

use bevy_ecs::prelude::*;
use lucent::app::{App, FixedUpdate, Input, Key, Time, Update};
use lucent::scene::glam::{Vec2, Vec3, Vec4};
use lucent::scene::{
    Ambient, Anchor, Camera, ClearColor, DirectionalLight, Material, MeshHandle, Meshes,
    ScreenPosition, Shading, Text, Transform, primitives,
};

/// Ship speed along −z, units per second.
pub const SPEED: f32 = 6.0;
/// Sideways speed while steering, units per second.
pub const STEER: f32 = 4.0;
/// How far the ship may go either side.
pub const TRACK: f32 = 3.0;
/// Half the width of a gate's gap.
pub const GAP: f32 = 0.9;
/// Half the ship's width.
pub const SHIP: f32 = 0.3;
/// Distance between gates, and to the first.
pub const SPACING: f32 = 10.0;
/// Gates in a run.
pub const GATES: usize = 8;
/// Lives at the start of a run.
pub const LIVES: u32 = 3;

/// Where the game is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Flying.
    Playing,
    /// Through every gate.
    Won,
    /// Hit a pane.
    Lost,
}

/// The whole game state.
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct Game {
    /// Sideways position of the ship.
    pub x: f32,
    /// Distance flown (the ship is at z = −distance).
    pub distance: f32,
    /// The centre of each gate's gap (gate k at z = −SPACING·(k + 1)).
    pub gaps: Vec<f32>,
    /// Gates flown through.
    pub score: u32,
    /// Gates reached, through or not.
    pub passed: usize,
    /// Lives left: each pane touched costs one.
    pub lives: u32,
    /// Playing, won or lost.
    pub state: State,
}

impl Game {
    /// A new run: the gaps from a fixed sequence, so every run is the same course.
    pub fn new() -> Self {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let gaps = (0..GATES)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                let unit = (seed >> 11) as f64 / (1u64 << 53) as f64;
                ((unit * 2.0 - 1.0) * (TRACK - GAP) as f64) as f32
            })
            .collect();
        Self {
            x: 0.0,
            distance: 0.0,
            gaps,
            score: 0,
            passed: 0,
            lives: LIVES,
            state: State::Playing,
        }
    }

    /// The gate the ship reaches next, if any.
    pub fn next_gate(&self) -> Option<usize> {
        let k = self.passed;
        (k < self.gaps.len()).then_some(k)
    }

    /// One fixed step of `dt` seconds steering by `steer` (−1 left, 0, +1 right).
    pub fn step(&mut self, steer: f32, dt: f32) {
        if self.state != State::Playing {
            return;
        }
        self.x = (self.x + steer.clamp(-1.0, 1.0) * STEER * dt).clamp(-TRACK, TRACK);
        self.distance += SPEED * dt;
        if let Some(k) = self.next_gate()
            && self.distance >= SPACING * (k + 1) as f32
        {
            self.passed += 1;
            if (self.x - self.gaps[k]).abs() + SHIP <= GAP {
                self.score += 1;
            } else {
                self.lives -= 1;
            }
            if self.lives == 0 {
                self.state = State::Lost;
            } else if self.next_gate().is_none() {
                self.state = State::Won;
            }
        }
    }
}

impl Default for Game {
    fn default() -> Self {
        Self::new()
    }
}

/// Marks the ship's entity.
#[derive(Component)]
pub struct Ship;

/// Marks gate k's panes.
#[derive(Component)]
pub struct Pane(pub usize);

/// Builds the game into `app`.
pub fn build(app: &mut App) {
    let world = app.world_mut();
    let (cube, pane) = {
        let mut meshes = world.resource_mut::<Meshes>();
        (
            meshes.add(primitives::cube(1.0).expect("a cube")),
            meshes.add(primitives::quad(1.0, 1.0).expect("a quad")),
        )
    };
    world.insert_resource(Ambient(Vec3::splat(0.3)));
    world.insert_resource(ClearColor(Vec4::new(0.02, 0.02, 0.06, 1.0)));
    world.spawn(DirectionalLight {
        // The ball's shadow shows the player its height.
        shadows: Some(lucent::scene::ShadowSettings::default()),
        direction: Vec3::new(-0.4, -1.0, -0.5),
        intensity: Vec3::splat(0.9),
    });
    let game = Game::new();
    world.spawn((
        cube,
        Material::colored(Vec3::new(0.95, 0.35, 0.15), Shading::Flat),
        Transform::from_translation(Vec3::ZERO).with_scale(Vec3::new(2.0 * SHIP, 0.3, 1.0)),
        Ship,
    ));
    for (k, &gap) in game.gaps.iter().enumerate() {
        spawn_gate(world, pane, k, gap);
    }
    world.spawn(Camera {
        position: Vec3::new(0.0, 1.6, 5.0),
        target: Vec3::new(0.0, 0.0, -6.0),
        ..Camera::default()
    });
    world.insert_resource(game);
    // The score, and what happened, in the top-left corner.
    world.spawn((
        Text::new(scoreboard(&Game::new())).with_size(18.0),
        ScreenPosition::new(Anchor::TopLeft, Vec2::new(10.0, 8.0)),
        Scoreboard,
    ));
    app.add_systems(FixedUpdate, fly);
    app.add_systems(Update, (restart, show, show_score).chain());
}

/// The text entity that shows the score.
#[derive(Component)]
pub struct Scoreboard;

/// What the scoreboard says for `game`.
pub fn scoreboard(game: &Game) -> String {
    let state = match game.state {
        State::Playing => "",
        State::Won => " - made it to the end!",
        State::Lost => " - crashed, R to restart",
    };
    format!(
        "gates {} / {GATES}  lives {}{state}",
        game.score, game.lives
    )
}

/// The scoreboard follows the game (its text is set only when it changes, so a frame
/// that scores nothing uploads nothing).
fn show_score(game: Res<Game>, mut boards: Query<&mut Text, With<Scoreboard>>) {
    let says = scoreboard(&game);
    for mut text in &mut boards {
        if text.text != says {
            text.text = says.clone();
        }
    }
}

/// Gate k: two transparent panes leaving a gap around `gap`.
fn spawn_gate(world: &mut World, pane: MeshHandle, k: usize, gap: f32) {
    let z = -SPACING * (k + 1) as f32;
    let hue = k as f32 / GATES as f32;
    let color = Vec3::new(0.3 + 0.6 * hue, 0.8 - 0.5 * hue, 0.9);
    for (left, right) in [(-TRACK - 1.0, gap - GAP), (gap + GAP, TRACK + 1.0)] {
        let width = right - left;
        world.spawn((
            pane,
            Material {
                two_sided: true,
                ..Material::colored(color, Shading::Gouraud).blended(0.45)
            },
            Transform::from_translation(Vec3::new((left + right) / 2.0, 0.0, z))
                .with_scale(Vec3::new(width, 2.0, 1.0)),
            Pane(k),
        ));
    }
}

/// Steering from the keys, one fixed step.
pub fn fly(input: Res<Input>, time: Res<Time>, mut game: ResMut<Game>) {
    let left = input.pressed(Key::Left) || input.pressed(Key::A);
    let right = input.pressed(Key::Right) || input.pressed(Key::D);
    let steer = right as i32 as f32 - left as i32 as f32;
    game.step(steer, time.fixed_step());
}

/// R: a new run.
fn restart(input: Res<Input>, mut game: ResMut<Game>) {
    if input.just_pressed(Key::R) {
        *game = Game::new();
    }
}

/// The ship and camera follow the game; passed gates fade out; the clear colour says
/// won (green) or lost (red).
#[allow(clippy::type_complexity)]
fn show(
    game: Res<Game>,
    mut ship: Query<&mut Transform, (With<Ship>, Without<Pane>)>,
    mut panes: Query<(&Pane, &mut Material)>,
    mut cameras: Query<&mut Camera>,
    mut clear: ResMut<ClearColor>,
) {
    if !game.is_changed() {
        return;
    }
    let z = -game.distance;
    for mut t in &mut ship {
        t.translation = Vec3::new(game.x, 0.0, z);
    }
    for mut camera in &mut cameras {
        camera.position = Vec3::new(game.x * 0.5, 1.6, z + 5.0);
        camera.target = Vec3::new(game.x * 0.5, 0.0, z - 6.0);
    }
    for (pane, mut material) in &mut panes {
        let alpha = if pane.0 < game.passed { 0.1 } else { 0.45 };
        if material.alpha != alpha {
            material.alpha = alpha;
        }
    }
    clear.0 = match game.state {
        State::Playing => Vec4::new(0.02, 0.02, 0.06, 1.0),
        State::Won => Vec4::new(0.05, 0.3, 0.1, 1.0),
        State::Lost => Vec4::new(0.35, 0.05, 0.05, 1.0),
    };
}
