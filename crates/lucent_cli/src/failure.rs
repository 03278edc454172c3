//! What every command shares: the `--backend` flag and [`Failure`], an error with the
//! exit status it maps to (2 for bad input, 1 for anything else).

use clap::ValueEnum;
use lucent::render::{BackendChoice, RenderError};

#[derive(Clone, Copy, Default, PartialEq, ValueEnum)]
pub(crate) enum Backend {
    /// Vulkan if available, else OpenGL (honours WGPU_BACKEND).
    #[default]
    Auto,
    Vulkan,
    Gl,
    /// The CPU reference renderer (f64, docs/SPEC.md literally); needs no GPU.
    Reference,
}

impl Backend {
    /// The GPU backend this flag names, or a bad-input failure for `reference` (which
    /// `command` cannot use).
    pub(crate) fn gpu(self, command: &str) -> Result<BackendChoice, Failure> {
        match self {
            Backend::Vulkan => Ok(BackendChoice::Vulkan),
            Backend::Gl => Ok(BackendChoice::Gl),
            Backend::Auto => Ok(BackendChoice::Auto),
            Backend::Reference => Err(Failure::input(format!(
                "{command} needs a GPU backend (vulkan, gl or auto); the reference renderer draws no frames"
            ))),
        }
    }
}

/// A failure, with the exit status it maps to.
pub(crate) struct Failure {
    pub(crate) code: u8,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn input(message: impl ToString) -> Self {
        Self {
            code: 2,
            message: message.to_string(),
        }
    }
    pub(crate) fn other(message: impl ToString) -> Self {
        Self {
            code: 1,
            message: message.to_string(),
        }
    }
}

impl From<RenderError> for Failure {
    fn from(e: RenderError) -> Self {
        match e {
            RenderError::BadSize { .. }
            | RenderError::BadCamera { .. }
            | RenderError::CameraCount { .. } => Failure::input(e),
            _ => Failure::other(e),
        }
    }
}
