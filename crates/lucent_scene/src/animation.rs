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

use crate::Transform;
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
}

impl Property {
    /// Floats per value.
    pub fn width(self) -> usize {
        match self {
            Property::Translation | Property::Scale => 3,
            Property::Rotation => 4,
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
        let n = self.times.len();
        // NaN goes to the first key too.
        let value = if n == 1 || t.is_nan() || t <= self.times[0] {
            self.key(0, 1).to_vec()
        } else if t >= self.times[n - 1] {
            self.key(n - 1, 1).to_vec()
        } else {
            // times[k] ≤ t < times[k + 1].
            let k = self.times.partition_point(|&time| time <= t) - 1;
            let (t0, t1) = (self.times[k], self.times[k + 1]);
            let dt = t1 - t0;
            let s = (t - t0) / dt;
            match self.interpolation {
                Interpolation::Step => self.key(k, 1).to_vec(),
                Interpolation::Linear => {
                    let (a, b) = (self.key(k, 1), self.key(k + 1, 1));
                    if self.property == Property::Rotation {
                        let qa = Quat::from_slice(a);
                        let qb = Quat::from_slice(b);
                        qa.slerp(qb, s).to_array().to_vec()
                    } else {
                        // In f64: the difference of two huge finite keys stays finite.
                        a.iter()
                            .zip(b)
                            .map(|(&a, &b)| {
                                ((a as f64) * (1.0 - s as f64) + (b as f64) * s as f64) as f32
                            })
                            .collect()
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
                    (0..v0.len())
                        .map(|i| {
                            (h00 * v0[i] as f64
                                + h10 * dt * b0[i] as f64
                                + h01 * v1[i] as f64
                                + h11 * dt * a1[i] as f64) as f32
                        })
                        .collect()
                }
            }
        };
        if self.property == Property::Rotation {
            Quat::from_slice(&value).normalize().to_array().to_vec()
        } else {
            value
        }
    }

    /// Writes the value at `t` into `transform`'s property, so that the result is a
    /// valid transform: a value that is not finite (keys too large for f32 arithmetic)
    /// keeps the previous one, and a scale factor of 0 (glTF's way of hiding a node,
    /// also met when a scale crosses 0) becomes [`MIN_SCALE`] with its sign, which draws
    /// nothing visible yet keeps the normal matrix finite.
    pub fn apply(&self, t: f32, transform: &mut Transform) {
        let v = self.sample(t);
        if v.iter().any(|x| !x.is_finite()) {
            return;
        }
        match self.property {
            Property::Translation => transform.translation = Vec3::from_slice(&v),
            Property::Rotation => {
                let q = Quat::from_slice(&v);
                // A rotation keyed as zero (invalid data) keeps the last good one.
                if q.is_finite() && q.length_squared() > 0.5 {
                    transform.rotation = q;
                }
            }
            Property::Scale => {
                transform.scale = Vec3::from_slice(&v).map(|s| {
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
    /// precision does not run out over long play.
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
        for channel in &self.clip.channels {
            let Some(&entity) = self.targets.get(channel.target) else {
                continue;
            };
            let slot = match posed.iter().position(|(e, _)| *e == entity) {
                Some(i) => i,
                None => {
                    let Some(current) = transform_of(entity) else {
                        continue;
                    };
                    posed.push((entity, current));
                    posed.len() - 1
                }
            };
            channel.keyframes.apply(t, &mut posed[slot].1);
        }
        posed
    }
}

/// Poses the targets of every [`AnimationPlayer`] that changed since the system last
/// ran (a new player, a seek, an advance, a new clip). Run it before
/// [`crate::propagate_transforms`]; `lucent_render`'s frame does.
pub fn animate(
    players: Query<&AnimationPlayer, Changed<AnimationPlayer>>,
    mut transforms: Query<&mut Transform>,
) {
    for player in &players {
        let posed = player.pose(|e| transforms.get(e).ok().copied());
        for (entity, pose) in posed {
            if let Ok(mut transform) = transforms.get_mut(entity) {
                transform.set_if_neq(pose);
            }
        }
    }
}

/// Runs [`animate`] and [`crate::propagate_transforms`] once on `world`: what a frame
/// of `lucent_render` does first, for code that renders with the reference renderer
/// alone (or inspects poses) after changing a player.
pub fn pose_world(world: &mut World) {
    let mut schedule = bevy_ecs::schedule::Schedule::default();
    schedule.add_systems((animate, crate::propagate_transforms).chain());
    schedule.run(world);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn translation(interpolation: Interpolation, times: &[f32], values: &[f32]) -> Keyframes {
        Keyframes::new(
            Property::Translation,
            interpolation,
            times.to_vec(),
            values.to_vec(),
        )
        .unwrap()
    }

    fn x(k: &Keyframes, t: f32) -> f32 {
        k.sample(t)[0]
    }

    #[test]
    fn step_and_linear_at_keys_midway_and_outside() {
        // x: 0 at t = 1, 10 at t = 2, 4 at t = 4.
        let values = [0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 4.0, 0.0, 0.0];
        let step = translation(Interpolation::Step, &[1.0, 2.0, 4.0], &values);
        let linear = translation(Interpolation::Linear, &[1.0, 2.0, 4.0], &values);
        for (t, s, l) in [
            (0.0, 0.0, 0.0), // before the first key: the first value
            (1.0, 0.0, 0.0), // at a key
            (1.5, 0.0, 5.0), // midway
            (2.0, 10.0, 10.0),
            (3.0, 10.0, 7.0), // 10 + (4 − 10) · ½
            (3.5, 10.0, 5.5), // 10 − 6 · ¾
            (4.0, 4.0, 4.0),
            (9.0, 4.0, 4.0), // after the last key: the last value
        ] {
            assert_eq!(x(&step, t), s, "step at {t}");
            assert!(
                (x(&linear, t) - l).abs() < 1e-6,
                "linear at {t}: {}",
                x(&linear, t)
            );
        }
    }

    #[test]
    fn rotations_are_slerped_on_the_short_arc_and_normalised() {
        let a = Quat::IDENTITY;
        let b = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        // The same rotation as −b: the short arc still passes 45°.
        let values: Vec<f32> = [a.to_array(), (-b).to_array()].concat();
        let k = Keyframes::new(
            Property::Rotation,
            Interpolation::Linear,
            vec![0.0, 1.0],
            values,
        )
        .unwrap();
        let q = Quat::from_slice(&k.sample(0.5));
        let want = Quat::from_rotation_y(std::f32::consts::FRAC_PI_4);
        assert!(q.angle_between(want) < 1e-5, "{q} vs {want}");
        assert!((q.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn cubic_spline_follows_the_hermite_basis_with_scaled_tangents() {
        // Keys at t = 0 (value 0, out-tangent 2) and t = 2 (in-tangent −1, value 1);
        // Δ = 2. At s = ½: h00 = ½, h10 = ⅛, h01 = ½, h11 = −⅛:
        // p = ½·0 + ⅛·2·2 + ½·1 − ⅛·2·(−1) = 0.5 + 0.5 + 0.25 = 1.25.
        let v = |x: f32| [x, 0.0, 0.0];
        let values: Vec<f32> = [v(0.0), v(0.0), v(2.0), v(-1.0), v(1.0), v(0.0)].concat();
        let k = translation(Interpolation::CubicSpline, &[0.0, 2.0], &values);
        assert!((x(&k, 1.0) - 1.25).abs() < 1e-6, "{}", x(&k, 1.0));
        assert_eq!(x(&k, 0.0), 0.0);
        assert_eq!(x(&k, 2.0), 1.0);
        assert_eq!(x(&k, 3.0), 1.0);
        // s = ¼: h00 = 0.84375, h10 = 0.140625, h01 = 0.15625, h11 = −0.046875:
        // p = 0.140625·4 + 0.15625 + 0.046875·2 = 0.8125.
        assert!((x(&k, 0.5) - 0.8125).abs() < 1e-6, "{}", x(&k, 0.5));
    }

    #[test]
    fn nan_times_zero_scales_and_huge_keys_leave_a_valid_transform() {
        let k = translation(
            Interpolation::Linear,
            &[0.0, 1.0],
            &[0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        );
        assert_eq!(k.sample(f32::NAN), vec![0.0, 0.0, 0.0]);
        // Scale 1 → 0: at the end it is 0, written as MIN_SCALE.
        let scale = Keyframes::new(
            Property::Scale,
            Interpolation::Linear,
            vec![0.0, 1.0],
            vec![1.0, 1.0, 1.0, 0.0, -0.0, 1.0],
        )
        .unwrap();
        let mut t = Transform::IDENTITY;
        scale.apply(1.0, &mut t);
        assert_eq!(t.scale, Vec3::new(MIN_SCALE, -MIN_SCALE, 1.0));
        assert!(t.validate().is_ok(), "{:?}", t.validate());
        // Keys at ±f32::MAX: midway is 0 in f64 arithmetic (f32 would give NaN).
        let huge = translation(
            Interpolation::Linear,
            &[0.0, 1.0],
            &[f32::MAX, 0.0, 0.0, -f32::MAX, 0.0, 0.0],
        );
        let mut t = Transform::IDENTITY;
        huge.apply(0.5, &mut t);
        assert_eq!(t.translation, Vec3::ZERO);
        // Time stays finite and within a looping clip.
        assert_eq!(looped(f32::INFINITY, 2.0), 0.0);
    }

    #[test]
    fn malformed_keyframes_are_typed_errors() {
        let new = |times: Vec<f32>, values: Vec<f32>| {
            Keyframes::new(Property::Scale, Interpolation::Linear, times, values)
        };
        assert_eq!(new(vec![], vec![]), Err(KeyframeError::Empty));
        assert!(matches!(
            new(vec![0.0, 0.0], vec![1.0; 6]),
            Err(KeyframeError::NotIncreasing { index: 1, .. })
        ));
        assert_eq!(
            new(vec![0.0, f32::NAN], vec![1.0; 6]),
            Err(KeyframeError::NonFiniteTime(1))
        );
        assert!(matches!(
            new(vec![0.0, 1.0], vec![1.0; 5]),
            Err(KeyframeError::ValueCount { expected: 6, .. })
        ));
        assert_eq!(
            new(vec![0.0, 1.0], vec![1.0, 1.0, f32::INFINITY, 1.0, 1.0, 1.0]),
            Err(KeyframeError::NonFiniteValue(2))
        );
    }

    #[test]
    fn players_loop_pause_and_only_changed_players_pose() {
        let mut world = World::new();
        let target = world.spawn(Transform::IDENTITY).id();
        let clip = Arc::new(AnimationClip {
            name: "slide".into(),
            channels: vec![Channel {
                target: 0,
                keyframes: translation(
                    Interpolation::Linear,
                    &[0.0, 2.0],
                    &[0.0, 0.0, 0.0, 2.0, 0.0, 0.0],
                ),
            }],
        });
        let player = world.spawn(AnimationPlayer::new(clip, vec![target])).id();
        let mut schedule = bevy_ecs::schedule::Schedule::default();
        schedule.add_systems(animate);
        let mut step = |world: &mut World, dt: f32| {
            world
                .get_mut::<AnimationPlayer>(player)
                .unwrap()
                .advance(dt);
            schedule.run(world);
            world.get::<Transform>(target).unwrap().translation.x
        };
        assert!((step(&mut world, 0.5) - 0.5).abs() < 1e-6);
        // 0.5 + 2.0 = 2.5 wraps to 0.5 of a 2-second clip.
        assert!((step(&mut world, 2.0) - 0.5).abs() < 1e-6);
        world.get_mut::<AnimationPlayer>(player).unwrap().pause();
        assert!((step(&mut world, 1.0) - 0.5).abs() < 1e-6, "paused");
        // A paused player that nobody touches writes nothing: a target moved by hand
        // stays where it was put.
        world.clear_trackers();
        world.get_mut::<Transform>(target).unwrap().translation = Vec3::new(9.0, 0.0, 0.0);
        schedule.run(&mut world);
        assert_eq!(world.get::<Transform>(target).unwrap().translation.x, 9.0);
    }
}
