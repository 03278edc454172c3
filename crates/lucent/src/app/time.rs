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
/// by the app's systems; the frame statistics follow it when the app asks for them
/// (`App::set_title_statistics`).
#[derive(Resource, Clone, Debug, Default, PartialEq, Eq)]
pub struct WindowStatus(pub String);

/// The window's title, which the game's systems may change at any time (`App::set_title`
/// sets it before the run); the window shows a change within a quarter of a second.
#[derive(Resource, Clone, Debug, PartialEq, Eq)]
pub struct WindowTitle(pub String);

/// The text of the window's title: `title`, then ` — status` when there is a status,
/// then the frame statistics when they are asked for.
pub(crate) fn title_text(title: &str, status: Option<&str>, statistics: Option<String>) -> String {
    let mut text = title.to_owned();
    if let Some(status) = status.filter(|s| !s.is_empty()) {
        text.push_str(" — ");
        text.push_str(status);
    }
    if let Some(statistics) = statistics {
        text.push_str(" — ");
        text.push_str(&statistics);
    }
    text
}
