//! [`Time`] and [`WindowSize`]: the clock and the size the frame is drawn at.

use bevy_ecs::resource::Resource;

/// The frame clock. `Update` systems see the frame's `delta`; `FixedUpdate` systems run
/// zero or more times a frame, each step of exactly `fixed_step` seconds (use
/// [`Time::fixed_step`] there), so game logic is deterministic whatever the frame rate.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct Time {
    delta: f32,
    elapsed: f64,
    fixed_step: f32,
    fixed_steps: u64,
    frame: u64,
}

impl Time {
    /// A clock at 0 with the given fixed step (seconds, positive).
    pub fn new(fixed_step: f32) -> Self {
        Self {
            delta: 0.0,
            elapsed: 0.0,
            fixed_step,
            fixed_steps: 0,
            frame: 0,
        }
    }
    /// Seconds since the last frame (0 on the first).
    pub fn delta(&self) -> f32 {
        self.delta
    }
    /// Seconds since the app started, the sum of the deltas.
    pub fn elapsed(&self) -> f64 {
        self.elapsed
    }
    /// The fixed step, seconds.
    pub fn fixed_step(&self) -> f32 {
        self.fixed_step
    }
    /// Fixed steps run so far (the time of fixed logic is this × the step).
    pub fn fixed_steps(&self) -> u64 {
        self.fixed_steps
    }
    /// Frames started so far, counting this one from 1.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    pub(crate) fn begin_frame(&mut self, delta: f32) {
        self.delta = delta;
        self.elapsed += delta as f64;
        self.frame += 1;
    }

    pub(crate) fn set_fixed_step(&mut self, seconds: f32) {
        self.fixed_step = seconds;
    }

    pub(crate) fn count_fixed_step(&mut self) {
        self.fixed_steps += 1;
    }
}

impl Default for Time {
    fn default() -> Self {
        Self::new(1.0 / 60.0)
    }
}

/// The size of the image the frame is drawn into, pixels (the window's inner size, or
/// the headless image's).
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct WindowSize {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
}

/// A line the window shows in its title after the app's name (a mode, an error), set
/// by the app's systems; the frame statistics follow it.
#[derive(Resource, Clone, Debug, Default, PartialEq, Eq)]
pub struct WindowStatus(pub String);
