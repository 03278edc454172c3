//! One module per subcommand: its arguments and its `run`.

pub(crate) mod bench;
pub(crate) mod bench_io;
pub(crate) mod bench_shadows;
mod bench_text;
pub(crate) mod diff;
pub(crate) mod info;
pub(crate) mod inspect;
pub(crate) mod render;
pub(crate) mod view;
