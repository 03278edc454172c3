//! Camera controllers a user attaches to the camera entity: [`OrbitController`] (turn
//! around a point: drag with the left button or the arrow keys, zoom with the wheel)
//! and [`FlyController`] (WASD to move, Q/E down/up, Shift faster, drag with the right
//! button to look). The [`crate::app::App`] runs both systems every frame; a camera
//! without a controller is left alone, and a still controller writes nothing (so the
//! renderer re-sorts and re-uploads nothing). Controllers write the `Camera`'s own
//! `position`, `target` and `up`, which are in its entity's frame: on a camera whose
//! entity has an identity `Transform` (the usual case) that is world space.

use super::input::{Input, Key, MouseButton};
use super::time::Time;
use bevy_ecs::prelude::*;
use glam::Vec3;
use lucent_scene::Camera;

/// The unit vector of `yaw` (about +Y, 0 looking along −Z) and `pitch` (up), degrees,
/// pointing from the eye into the scene.
fn direction(yaw_degrees: f32, pitch_degrees: f32) -> Vec3 {
    let (yaw, pitch) = (yaw_degrees.to_radians(), pitch_degrees.to_radians());
    Vec3::new(
        -yaw.sin() * pitch.cos(),
        pitch.sin(),
        -yaw.cos() * pitch.cos(),
    )
}

/// The (yaw, pitch) in degrees of a direction.
fn angles(d: Vec3) -> (f32, f32) {
    let d = d.normalize_or_zero();
    let pitch = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let yaw = (-d.x).atan2(-d.z).to_degrees();
    (yaw, pitch)
}

/// Steepest pitch the controllers allow, degrees (looking straight up or down would
/// make the camera's up vector parallel to its view).
pub const MAX_PITCH: f32 = 89.0;

/// Orbits the camera around `target` at `distance`.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct OrbitController {
    /// The point looked at.
    pub target: Vec3,
    /// Distance from the target (kept within [1e-3, 1e6]).
    pub distance: f32,
    /// Degrees about +Y; 0 puts the camera on the +Z side of the target.
    pub yaw_degrees: f32,
    /// Degrees above the target's horizontal plane, within ±[`MAX_PITCH`].
    pub pitch_degrees: f32,
    /// Degrees turned per pixel of drag.
    pub degrees_per_pixel: f32,
    /// Degrees per second while an arrow key is held.
    pub degrees_per_second: f32,
    /// Share of the distance one wheel line zooms by.
    pub zoom_per_line: f32,
}

impl OrbitController {
    /// A controller that keeps `camera` where it is, orbiting its target.
    pub fn for_camera(camera: &Camera) -> Self {
        let offset = camera.position - camera.target;
        let unit = offset.normalize_or_zero();
        let yaw = unit.x.atan2(unit.z).to_degrees();
        let pitch = unit.y.clamp(-1.0, 1.0).asin().to_degrees();
        Self {
            target: camera.target,
            distance: offset.length().max(1e-3),
            yaw_degrees: yaw,
            pitch_degrees: pitch.clamp(-MAX_PITCH, MAX_PITCH),
            degrees_per_pixel: 0.4,
            degrees_per_second: 90.0,
            zoom_per_line: 0.1,
        }
    }

    /// The eye position the controller puts the camera at: `distance` from the target,
    /// `yaw` about +Y from the +Z side, `pitch` above the target's horizontal plane.
    pub fn eye(&self) -> Vec3 {
        let (yaw, pitch) = (
            self.yaw_degrees.to_radians(),
            self.pitch_degrees.to_radians(),
        );
        self.target
            + Vec3::new(
                yaw.sin() * pitch.cos(),
                pitch.sin(),
                yaw.cos() * pitch.cos(),
            ) * self.distance
    }
}

/// Flies the camera: its position and where it looks.
#[derive(Component, Clone, Copy, Debug, PartialEq)]
pub struct FlyController {
    /// Degrees about +Y; 0 looks along −Z.
    pub yaw_degrees: f32,
    /// Degrees up, within ±[`MAX_PITCH`].
    pub pitch_degrees: f32,
    /// Units per second (four times that with Shift).
    pub speed: f32,
    /// Degrees turned per pixel of drag.
    pub degrees_per_pixel: f32,
}

impl FlyController {
    /// A controller looking where `camera` looks, moving at `speed` units per second.
    pub fn for_camera(camera: &Camera, speed: f32) -> Self {
        let (yaw, pitch) = angles(camera.target - camera.position);
        Self {
            yaw_degrees: yaw,
            pitch_degrees: pitch.clamp(-MAX_PITCH, MAX_PITCH),
            speed,
            degrees_per_pixel: 0.3,
        }
    }
}

/// Applies every [`OrbitController`] to its camera.
pub fn orbit_cameras(
    input: Res<Input>,
    time: Res<Time>,
    mut cameras: Query<(&mut Camera, &mut OrbitController)>,
) {
    for (mut camera, mut orbit) in &mut cameras {
        let mut next = *orbit;
        if input.button(MouseButton::Left) {
            let d = input.cursor_delta();
            // Dragging moves the scene with the cursor: right turns the camera left.
            next.yaw_degrees -= d.x * next.degrees_per_pixel;
            next.pitch_degrees += d.y * next.degrees_per_pixel;
        }
        let step = next.degrees_per_second * time.delta();
        let axis = |neg: Key, pos: Key| {
            input.pressed(pos) as i32 as f32 - input.pressed(neg) as i32 as f32
        };
        next.yaw_degrees += step * axis(Key::Left, Key::Right);
        next.pitch_degrees += step * axis(Key::Down, Key::Up);
        next.pitch_degrees = next.pitch_degrees.clamp(-MAX_PITCH, MAX_PITCH);
        if input.wheel() != 0.0 {
            let factor = (1.0 - next.zoom_per_line)
                .clamp(0.01, 0.99)
                .powf(input.wheel());
            next.distance = (next.distance * factor).clamp(1e-3, 1e6);
        }
        orbit.set_if_neq(next);
        let mut placed = *camera;
        placed.position = next.eye();
        placed.target = next.target;
        placed.up = Vec3::Y;
        camera.set_if_neq(placed);
    }
}

/// Applies every [`FlyController`] to its camera.
pub fn fly_cameras(
    input: Res<Input>,
    time: Res<Time>,
    mut cameras: Query<(&mut Camera, &mut FlyController)>,
) {
    for (mut camera, mut fly) in &mut cameras {
        let mut next = *fly;
        if input.button(MouseButton::Right) {
            let d = input.cursor_delta();
            next.yaw_degrees -= d.x * next.degrees_per_pixel;
            next.pitch_degrees -= d.y * next.degrees_per_pixel;
            next.pitch_degrees = next.pitch_degrees.clamp(-MAX_PITCH, MAX_PITCH);
        }
        let forward = direction(next.yaw_degrees, next.pitch_degrees);
        let right = forward.cross(Vec3::Y).normalize_or_zero();
        let axis = |neg: Key, pos: Key| {
            input.pressed(pos) as i32 as f32 - input.pressed(neg) as i32 as f32
        };
        let motion = forward * axis(Key::S, Key::W)
            + right * axis(Key::A, Key::D)
            + Vec3::Y * axis(Key::Q, Key::E);
        let fast = input.pressed(Key::ShiftLeft) || input.pressed(Key::ShiftRight);
        let speed = next.speed * if fast { 4.0 } else { 1.0 };
        fly.set_if_neq(next);
        let mut placed = *camera;
        placed.position += motion.normalize_or_zero() * speed * time.delta();
        placed.target = placed.position + forward;
        placed.up = Vec3::Y;
        camera.set_if_neq(placed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_orbit_controller_keeps_the_camera_where_it_was() {
        let camera = Camera {
            position: Vec3::new(3.0, 2.0, 4.0),
            target: Vec3::new(0.5, 0.0, -1.0),
            ..Camera::default()
        };
        let orbit = OrbitController::for_camera(&camera);
        assert!(
            (orbit.eye() - camera.position).length() < 1e-5,
            "{}",
            orbit.eye()
        );
        // Yaw 90° from the +Z side puts the camera on the +X side.
        let side = OrbitController {
            target: Vec3::ZERO,
            distance: 2.0,
            yaw_degrees: 90.0,
            pitch_degrees: 0.0,
            ..orbit
        };
        assert!(
            (side.eye() - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-5,
            "{}",
            side.eye()
        );
    }
}
