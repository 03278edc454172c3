//! The app's schedule labels — [`Startup`], [`PreUpdate`], [`FixedUpdate`], [`Update`],
//! [`PostUpdate`] —, the sealed [`AppSchedule`] trait that keeps `App::add_systems` to
//! them, and the system that plays animations.

use super::Time;
use bevy_ecs::prelude::*;
use bevy_ecs::schedule::ScheduleLabel;
use lucent_scene::AnimationPlayer;

/// The schedule run once, at the start of the first frame (before [`PreUpdate`]).
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Startup;

/// The schedule run once per frame, first (after the clock advanced).
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct PreUpdate;

/// The schedule run once per frame, before the frame is drawn.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Update;

/// The schedule run once per fixed step ([`Time::fixed_step`]), before `Update`.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct FixedUpdate;

/// The schedule run once per frame after `Update`, the camera controllers and the
/// animation players, before the frame is drawn.
#[derive(ScheduleLabel, Clone, Debug, PartialEq, Eq, Hash)]
pub struct PostUpdate;

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::Startup {}
    impl Sealed for super::PreUpdate {}
    impl Sealed for super::Update {}
    impl Sealed for super::FixedUpdate {}
    impl Sealed for super::PostUpdate {}
}

/// Which of the app's schedules a label names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AppScheduleKind {
    /// [`Startup`].
    Startup,
    /// [`PreUpdate`].
    PreUpdate,
    /// [`FixedUpdate`].
    FixedUpdate,
    /// [`Update`].
    Update,
    /// [`PostUpdate`].
    PostUpdate,
}

/// A schedule label the [`super::App`] runs: [`Startup`], [`PreUpdate`], [`FixedUpdate`],
/// [`Update`] or [`PostUpdate`] (sealed, so `add_systems` with any other label does not
/// compile).
pub trait AppSchedule: ScheduleLabel + sealed::Sealed {
    /// Which schedule this is.
    const KIND: AppScheduleKind;
}

impl AppSchedule for Startup {
    const KIND: AppScheduleKind = AppScheduleKind::Startup;
}
impl AppSchedule for PreUpdate {
    const KIND: AppScheduleKind = AppScheduleKind::PreUpdate;
}
impl AppSchedule for FixedUpdate {
    const KIND: AppScheduleKind = AppScheduleKind::FixedUpdate;
}
impl AppSchedule for Update {
    const KIND: AppScheduleKind = AppScheduleKind::Update;
}
impl AppSchedule for PostUpdate {
    const KIND: AppScheduleKind = AppScheduleKind::PostUpdate;
}

/// Advances every playing [`AnimationPlayer`] by the frame's time (paused players are
/// not touched, so they are not marked changed).
pub fn advance_animation_players(time: Res<Time>, mut players: Query<&mut AnimationPlayer>) {
    let dt = time.delta();
    for mut player in &mut players {
        if player.playing && dt > 0.0 {
            player.advance(dt);
        }
    }
}
