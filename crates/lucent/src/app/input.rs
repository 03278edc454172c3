//! [`Input`]: the keyboard and mouse as the frame saw them.

use bevy_ecs::resource::Resource;
use glam::Vec2;
use std::collections::HashSet;

/// A key, by its position on a US layout (what a game binds to).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum Key {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
    I,
    J,
    K,
    L,
    M,
    N,
    O,
    P,
    Q,
    R,
    S,
    T,
    U,
    V,
    W,
    X,
    Y,
    Z,
    Digit0,
    Digit1,
    Digit2,
    Digit3,
    Digit4,
    Digit5,
    Digit6,
    Digit7,
    Digit8,
    Digit9,
    Left,
    Right,
    Up,
    Down,
    Space,
    Enter,
    Escape,
    Tab,
    Backspace,
    ShiftLeft,
    ShiftRight,
    ControlLeft,
    ControlRight,
    AltLeft,
    AltRight,
    F1,
    F2,
    F3,
    F4,
    F5,
    F6,
    F7,
    F8,
    F9,
    F10,
    F11,
    F12,
}

/// A mouse button.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum MouseButton {
    /// The primary (left) button.
    Left,
    /// The secondary (right) button.
    Right,
    /// The middle button (wheel click).
    Middle,
}

/// Keyboard and mouse state, updated from window events (or scripted in tests and
/// headless runs with [`Input::press`] and friends) before the frame's systems run.
/// "Just" states last one frame: [`crate::app::App::step`] clears them after the frame.
#[derive(Resource, Clone, Debug, Default)]
pub struct Input {
    keys: HashSet<Key>,
    keys_pressed: HashSet<Key>,
    keys_released: HashSet<Key>,
    buttons: HashSet<MouseButton>,
    buttons_pressed: HashSet<MouseButton>,
    buttons_released: HashSet<MouseButton>,
    cursor: Option<Vec2>,
    cursor_delta: Vec2,
    wheel: f32,
}

impl Input {
    /// Whether `key` is held.
    pub fn pressed(&self, key: Key) -> bool {
        self.keys.contains(&key)
    }
    /// Whether `key` went down this frame.
    pub fn just_pressed(&self, key: Key) -> bool {
        self.keys_pressed.contains(&key)
    }
    /// Whether `key` went up this frame.
    pub fn just_released(&self, key: Key) -> bool {
        self.keys_released.contains(&key)
    }
    /// Whether `button` is held.
    pub fn button(&self, button: MouseButton) -> bool {
        self.buttons.contains(&button)
    }
    /// Whether `button` went down this frame.
    pub fn button_just_pressed(&self, button: MouseButton) -> bool {
        self.buttons_pressed.contains(&button)
    }
    /// Whether `button` went up this frame.
    pub fn button_just_released(&self, button: MouseButton) -> bool {
        self.buttons_released.contains(&button)
    }
    /// The cursor in window pixels (origin top left), if it is over the window.
    pub fn cursor(&self) -> Option<Vec2> {
        self.cursor
    }
    /// How far the cursor moved this frame, pixels.
    pub fn cursor_delta(&self) -> Vec2 {
        self.cursor_delta
    }
    /// Wheel movement this frame, in lines (positive away from the user).
    pub fn wheel(&self) -> f32 {
        self.wheel
    }

    /// Records a key going down (a repeat while held is not a new press).
    pub fn press(&mut self, key: Key) {
        if self.keys.insert(key) {
            self.keys_pressed.insert(key);
        }
    }
    /// Records a key going up.
    pub fn release(&mut self, key: Key) {
        if self.keys.remove(&key) {
            self.keys_released.insert(key);
        }
    }
    /// Records a mouse button going down.
    pub fn press_button(&mut self, button: MouseButton) {
        if self.buttons.insert(button) {
            self.buttons_pressed.insert(button);
        }
    }
    /// Records a mouse button going up.
    pub fn release_button(&mut self, button: MouseButton) {
        if self.buttons.remove(&button) {
            self.buttons_released.insert(button);
        }
    }
    /// Records the cursor at `position` (or leaving the window with `None`).
    pub fn move_cursor(&mut self, position: Option<Vec2>) {
        if let (Some(old), Some(new)) = (self.cursor, position) {
            self.cursor_delta += new - old;
        }
        self.cursor = position;
    }
    /// Records wheel movement, in lines.
    pub fn scroll(&mut self, lines: f32) {
        if lines.is_finite() {
            self.wheel += lines;
        }
    }
    /// Releases everything (the window lost focus).
    pub fn release_all(&mut self) {
        for key in std::mem::take(&mut self.keys) {
            self.keys_released.insert(key);
        }
        for button in std::mem::take(&mut self.buttons) {
            self.buttons_released.insert(button);
        }
    }

    /// Ends the frame: the "just" states, the cursor delta and the wheel reset.
    pub fn end_frame(&mut self) {
        self.keys_pressed.clear();
        self.keys_released.clear();
        self.buttons_pressed.clear();
        self.buttons_released.clear();
        self.cursor_delta = Vec2::ZERO;
        self.wheel = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presses_are_just_for_one_frame_and_repeats_are_not_presses() {
        let mut input = Input::default();
        input.press(Key::Left);
        assert!(input.pressed(Key::Left) && input.just_pressed(Key::Left));
        input.end_frame();
        input.press(Key::Left); // a key repeat
        assert!(input.pressed(Key::Left) && !input.just_pressed(Key::Left));
        input.release(Key::Left);
        assert!(!input.pressed(Key::Left) && input.just_released(Key::Left));
        input.end_frame();
        assert!(!input.just_released(Key::Left));
        input.move_cursor(Some(Vec2::new(10.0, 10.0)));
        input.move_cursor(Some(Vec2::new(13.0, 6.0)));
        assert_eq!(input.cursor_delta(), Vec2::new(3.0, -4.0));
        input.scroll(f32::NAN);
        input.scroll(2.0);
        assert_eq!(input.wheel(), 2.0);
        input.end_frame();
        assert_eq!((input.cursor_delta(), input.wheel()), (Vec2::ZERO, 0.0));
    }
}
