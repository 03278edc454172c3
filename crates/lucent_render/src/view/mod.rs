//! Layer 4, the frame's view and targets: the request and counters, the one camera's
//! [`frame::FrameView`] (computed once by `prepare_view` and read by every later
//! stage), the colour and depth targets (`prepare_target`), and the lights and frame
//! uniform (`prepare_lights`), and which camera draws in a frame of several views
//! (`select.rs`).

pub mod frame;
pub mod lights;
pub mod select;
pub mod shadows;
pub mod target;
