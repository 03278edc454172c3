//! Keyframe animation of node transforms: glTF's samplers (STEP, LINEAR, CUBICSPLINE),
//! clips of channels, and the [`AnimationPlayer`] component whose time
//! [`animate`] turns into local [`Transform`]s before transforms are propagated.
//!
//! Sampling follows the glTF 2.0 specification (§3.11 and Appendix C): before the first
//! key the first value holds, after the last key the last; `Step` keeps a key's value
//! until the next key; `Linear` interpolates componentwise, rotations by spherical
//! linear interpolation (shortest arc); `CubicSpline` is the Hermite spline through the
//! keys with the stored in- and out-tangents scaled by the key interval `t_{k+1} − t_k`.
//! Rotations are normalised after sampling.

use crate::{MorphWeights, Transform};
use bevy_ecs::hierarchy::Children;
use bevy_ecs::prelude::*;
use glam::{Quat, Vec3};
use std::sync::Arc;

/// Smallest scale factor an animation writes (see [`Keyframes::apply`]).
pub const MIN_SCALE: f32 = 1e-6;

/// How a sampler interpolates between its keyframes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// The value of the last key at or before `t`.
    Step,
    /// Linear (rotations: spherical linear) between the keys around `t`.
    Linear,
    /// Cubic Hermite spline with per-key in- and out-tangents (three values per key:
    /// in-tangent, value, out-tangent).
    CubicSpline,
}

/// What a channel animates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Property {
    /// `Transform::translation` (3 floats per value).
    Translation,
    /// `Transform::rotation` (4 floats per value: x, y, z, w).
    Rotation,
    /// `Transform::scale` (3 floats per value).
    Scale,
    /// The [`MorphWeights`] of the target (or of its children that have them): as many
    /// floats per value as the mesh has morph targets.
    Weights(usize),
}

impl Property {
    /// Floats per value.
    pub fn width(self) -> usize {
        match self {
            Property::Translation | Property::Scale => 3,
            Property::Rotation => 4,
            Property::Weights(n) => n,
        }
    }
}

/// Keyframes of one property: strictly increasing times and their values.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframes {
    times: Vec<f32>,
    /// `width` floats per value; for `CubicSpline` three values per key (in-tangent,
    /// value, out-tangent).
    values: Vec<f32>,
    interpolation: Interpolation,
    property: Property,
}

/// Why keyframes are unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KeyframeError {
    /// No keyframe at all.
    #[error("a sampler needs at least one keyframe")]
    Empty,
    /// A time is NaN or infinite; its index.
    #[error("keyframe time {0} is not finite")]
    NonFiniteTime(usize),
    /// Times must increase strictly; the index of the first that does not.
    #[error("keyframe times must increase strictly (time {index}: {time} after {previous})")]
    NotIncreasing {
        /// Index of the offending time.
        index: usize,
        /// Its value.
        time: f32,
        /// The time before it.
        previous: f32,
    },
    /// The number of values does not match the times (and the interpolation).
    #[error("{values} values for {times} keyframes; {expected} expected")]
    ValueCount {
        /// Values given (floats).
        values: usize,
        /// Keyframes given.
        times: usize,
        /// Floats expected.
        expected: usize,
    },
    /// A value is NaN or infinite; the index of the float.
    #[error("keyframe value {0} is not finite")]
    NonFiniteValue(usize),
}

impl Keyframes {
    /// Validated keyframes: at least one, finite, strictly increasing times; finite
    /// values, `property.width()` floats each (three values per key for
    /// `CubicSpline`).
    pub fn new(
        property: Property,
        interpolation: Interpolation,
        times: Vec<f32>,
        values: Vec<f32>,
    ) -> Result<Self, KeyframeError> {
        if times.is_empty() {
            return Err(KeyframeError::Empty);
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(KeyframeError::NonFiniteTime(i));
        }
        if let Some(i) = (1..times.len()).find(|&i| times[i] <= times[i - 1]) {
            return Err(KeyframeError::NotIncreasing {
                index: i,
                time: times[i],
                previous: times[i - 1],
            });
        }
        let per_key = property.width()
            * match interpolation {
                Interpolation::CubicSpline => 3,
                _ => 1,
            };
        let expected = times.len().saturating_mul(per_key);
        if values.len() != expected {
            return Err(KeyframeError::ValueCount {
                values: values.len(),
                times: times.len(),
                expected,
            });
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(KeyframeError::NonFiniteValue(i));
        }
        Ok(Self {
            times,
            values,
            interpolation,
            property,
        })
    }

    /// The property animated.
    pub fn property(&self) -> Property {
        self.property
    }

    /// The interpolation between keys.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The keyframe times, strictly increasing.
    pub fn times(&self) -> &[f32] {
        &self.times
    }

    /// The last keyframe time.
    pub fn end(&self) -> f32 {
        self.times[self.times.len() - 1]
    }

    /// The value of key `k` (for `CubicSpline`: `part` 0 in-tangent, 1 value, 2
    /// out-tangent; else `part` is ignored).
    fn key(&self, k: usize, part: usize) -> &[f32] {
        let w = self.property.width();
        let start = match self.interpolation {
            Interpolation::CubicSpline => (3 * k + part) * w,
            _ => k * w,
        };
        &self.values[start..start + w]
    }

    /// The sampled value at time `t` (`width` floats; rotations normalised).
    pub fn sample(&self, t: f32) -> Vec<f32> {
        let mut out = vec![0.0; self.property.width()];
        self.sample_into(t, &mut out);
        out
    }

    /// [`Keyframes::sample`] into `out` (`width` floats), without allocating.
    pub fn sample_into(&self, t: f32, out: &mut [f32]) {
        let n = self.times.len();
        // NaN goes to the first key too.
        if n == 1 || t.is_nan() || t <= self.times[0] {
            out.copy_from_slice(self.key(0, 1));
        } else if t >= self.times[n - 1] {
            out.copy_from_slice(self.key(n - 1, 1));
        } else {
            // times[k] ≤ t < times[k + 1].
            let k = self.times.partition_point(|&time| time <= t) - 1;
            let (t0, t1) = (self.times[k], self.times[k + 1]);
            let dt = t1 - t0;
            let s = (t - t0) / dt;
            match self.interpolation {
                Interpolation::Step => out.copy_from_slice(self.key(k, 1)),
                Interpolation::Linear => {
                    let (a, b) = (self.key(k, 1), self.key(k + 1, 1));
                    if self.property == Property::Rotation {
                        let q = Quat::from_slice(a).slerp(Quat::from_slice(b), s);
                        q.write_to_slice(out);
                    } else {
                        // In f64: the difference of two huge finite keys stays finite.
                        for (o, (&a, &b)) in out.iter_mut().zip(a.iter().zip(b)) {
                            *o = ((a as f64) * (1.0 - s as f64) + (b as f64) * s as f64) as f32;
                        }
                    }
                }
                Interpolation::CubicSpline => {
                    let (v0, b0) = (self.key(k, 1), self.key(k, 2));
                    let (a1, v1) = (self.key(k + 1, 0), self.key(k + 1, 1));
                    let (s2, s3) = (s * s, s * s * s);
                    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                    let h10 = s3 - 2.0 * s2 + s;
                    let h01 = -2.0 * s3 + 3.0 * s2;
                    let h11 = s3 - s2;
                    let (h00, h10, h01, h11, dt) =
                        (h00 as f64, h10 as f64, h01 as f64, h11 as f64, dt as f64);
                    for (i, o) in out.iter_mut().enumerate() {
                        *o = (h00 * v0[i] as f64
                            + h10 * dt * b0[i] as f64
                            + h01 * v1[i] as f64
                            + h11 * dt * a1[i] as f64) as f32;
                    }
                }
            }
        }
        if self.property == Property::Rotation {
            Quat::from_slice(out).normalize().write_to_slice(out);
        }
    }

    /// Writes the value at `t` into `transform`'s property, so that the result is a
    /// valid transform: a value that is not finite (keys too large for f32 arithmetic)
    /// keeps the previous one, and a scale factor of 0 (glTF's way of hiding a node,
    /// also met when a scale crosses 0) becomes [`MIN_SCALE`] with its sign, which draws
    /// nothing visible yet keeps the normal matrix finite.
    pub fn apply(&self, t: f32, transform: &mut Transform) {
        if matches!(self.property, Property::Weights(_)) {
            return;
        }
        let mut buffer = [0.0; 4];
        let v = &mut buffer[..self.property.width()];
        self.sample_into(t, v);
        if v.iter().any(|x| !x.is_finite()) {
            return;
        }
        match self.property {
            Property::Translation => transform.translation = Vec3::from_slice(v),
            Property::Rotation => {
                let q = Quat::from_slice(v);
                // A rotation keyed as zero (invalid data) keeps the last good one.
                if q.is_finite() && q.length_squared() > 0.5 {
                    transform.rotation = q;
                }
            }
            Property::Weights(_) => {}
            Property::Scale => {
                transform.scale = Vec3::from_slice(v).map(|s| {
                    if s.abs() < MIN_SCALE {
                        MIN_SCALE.copysign(s)
                    } else {
                        s
                    }
                })
            }
        }
    }
}

impl Keyframes {
    /// Writes the morph weights at `t` into `weights` (as many as both have); a sampled
    /// value that is not finite keeps the previous one. Does nothing for other
    /// properties.
    pub fn apply_weights(&self, t: f32, weights: &mut [f32]) {
        if !matches!(self.property, Property::Weights(_)) {
            return;
        }
        for (w, v) in weights.iter_mut().zip(self.sample(t)) {
            if v.is_finite() {
                *w = v;
            }
        }
    }
}

/// One animated property of one target (an index into the player's targets).
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// Index into [`AnimationPlayer::targets`].
    pub target: usize,
    /// The keyframes.
    pub keyframes: Keyframes,
}

/// A named set of channels played together.
#[derive(Clone, Debug, PartialEq)]
pub struct AnimationClip {
    /// The name (glTF's, or `animation {i}`).
    pub name: String,
    /// The channels.
    pub channels: Vec<Channel>,
}

impl AnimationClip {
    /// The clip's length: the last keyframe time of any channel (0 without channels).
    pub fn duration(&self) -> f32 {
        self.channels
            .iter()
            .map(|c| c.keyframes.end())
            .fold(0.0, f32::max)
    }
}

/// `time` wrapped into `[0, duration)` (unchanged for a clip of no duration; 0 for a
/// time that is not finite).
pub fn looped(time: f32, duration: f32) -> f32 {
    if !time.is_finite() {
        0.0
    } else if duration > 0.0 {
        time.rem_euclid(duration)
    } else {
        time
    }
}

/// Plays an [`AnimationClip`] on a set of target entities: `animate` writes the clip's
/// values at [`AnimationPlayer::time`] into the targets' `Transform`s whenever the
/// player changed (a paused player, or none, costs nothing per frame).
#[derive(Component, Clone, Debug)]
pub struct AnimationPlayer {
    /// The clip played.
    pub clip: Arc<AnimationClip>,
    /// The entity each channel's `target` index names.
    pub targets: Vec<Entity>,
    /// Playback time in seconds (see [`AnimationPlayer::sample_time`] for looping).
    pub time: f32,
    /// Seconds of clip per second of [`AnimationPlayer::advance`]; may be negative.
    pub speed: f32,
    /// Whether [`AnimationPlayer::advance`] moves the time.
    pub playing: bool,
    /// Whether time wraps around the clip's duration (else it holds the ends).
    pub looping: bool,
}

impl AnimationPlayer {
    /// A player at time 0, playing, looping, at speed 1.
    pub fn new(clip: Arc<AnimationClip>, targets: Vec<Entity>) -> Self {
        Self {
            clip,
            targets,
            time: 0.0,
            speed: 1.0,
            playing: true,
            looping: true,
        }
    }

    /// Starts (or resumes) playback.
    pub fn play(&mut self) {
        self.playing = true;
    }

    /// Pauses playback; the pose stays.
    pub fn pause(&mut self) {
        self.playing = false;
    }

    /// Jumps to time `t` (seconds; non-finite values are ignored).
    pub fn seek(&mut self, t: f32) {
        if t.is_finite() {
            self.time = t;
        }
    }

    /// Moves time by `dt · speed` while playing (a step that would make the time not
    /// finite is ignored); a looping player keeps its time within the clip, so f32
    /// precision does not run out over long play. Calling it through `Mut` marks the
    /// player changed even when paused (so `animate` samples it again): check
    /// [`AnimationPlayer::playing`] first, as the `animated` example does.
    pub fn advance(&mut self, dt: f32) {
        let next = self.time + dt * self.speed;
        if self.playing && next.is_finite() {
            self.time = if self.looping {
                looped(next, self.clip.duration())
            } else {
                next
            };
        }
    }

    /// The clip time sampled: `time` wrapped into `[0, duration)` when looping, else
    /// `time` itself (samplers hold their end values outside their keys).
    pub fn sample_time(&self) -> f32 {
        if self.looping {
            looped(self.time, self.clip.duration())
        } else {
            self.time
        }
    }

    /// Writes the pose at [`AnimationPlayer::sample_time`] into the target transforms
    /// (missing targets are skipped).
    pub fn pose(
        &self,
        mut transform_of: impl FnMut(Entity) -> Option<Transform>,
    ) -> Vec<(Entity, Transform)> {
        let t = self.sample_time();
        let mut posed: Vec<(Entity, Transform)> = Vec::new();
        // Target index → its entry in `posed` (looked up by entity once per target, so
        // two targets naming one entity share an entry; channels then cost O(1)).
        let mut slot_of: Vec<Option<usize>> = vec![None; self.targets.len()];
        for channel in &self.clip.channels {
            if matches!(channel.keyframes.property(), Property::Weights(_)) {
                continue;
            }
            let Some(&entity) = self.targets.get(channel.target) else {
                continue;
            };
            let slot = match slot_of[channel.target] {
                Some(i) => i,
                None => {
                    let i = match posed.iter().position(|(e, _)| *e == entity) {
                        Some(i) => i,
                        None => {
                            let Some(current) = transform_of(entity) else {
                                continue;
                            };
                            posed.push((entity, current));
                            posed.len() - 1
                        }
                    };
                    slot_of[channel.target] = Some(i);
                    i
                }
            };
            channel.keyframes.apply(t, &mut posed[slot].1);
        }
        posed
    }
}

/// Poses the targets of every [`AnimationPlayer`] that changed since the system last
/// ran (a new player, a seek, an advance, a new clip): their `Transform`s and
/// [`MorphWeights`]. Run it before
/// [`crate::propagate_transforms`]; `lucent_render`'s frame does.
pub fn animate(
    players: Query<&AnimationPlayer, Changed<AnimationPlayer>>,
    mut transforms: Query<&mut Transform>,
    mut weights: Query<&mut MorphWeights>,
    children: Query<&Children>,
) {
    for player in &players {
        let posed = player.pose(|e| transforms.get(e).ok().copied());
        for (entity, pose) in posed {
            if let Ok(mut transform) = transforms.get_mut(entity) {
                transform.set_if_neq(pose);
            }
        }
        let t = player.sample_time();
        for channel in &player.clip.channels {
            if !matches!(channel.keyframes.property(), Property::Weights(_)) {
                continue;
            }
            let Some(&target) = player.targets.get(channel.target) else {
                continue;
            };
            // glTF animates a node's weights; a node with several primitives keeps them
            // on its children.
            let owners: Vec<Entity> = if weights.contains(target) {
                vec![target]
            } else {
                children
                    .get(target)
                    .map(|c| c.iter().filter(|&e| weights.contains(e)).collect())
                    .unwrap_or_default()
            };
            for owner in owners {
                if let Ok(mut w) = weights.get_mut(owner) {
                    let mut next = w.0.clone();
                    channel.keyframes.apply_weights(t, &mut next);
                    if next != w.0 {
                        w.0 = next;
                    }
                }
            }
        }
    }
}

/// Runs [`animate`], [`crate::propagate_transforms`], [`crate::propagate_visibility`],
/// [`crate::update_skins`] and [`crate::update_world_bounds`] once on `world`: the
/// bookkeeping a frame of `lucent_render` (or the `lucent` App) does first, for code
/// that renders with the reference renderer alone, inspects poses or casts rays
/// ([`crate::ray_cast`]) in a bare `World` after changing it.
pub fn pose_world(world: &mut World) {
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems(
        (
            animate,
            crate::propagate_transforms,
            crate::propagate_visibility,
            crate::update_skins,
            crate::update_world_bounds,
        )
            .chain(),
    );
    schedule.run(world);
}

#[cfg(test)]
mod tests;
