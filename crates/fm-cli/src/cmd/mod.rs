//! One module per subcommand: its arguments and its `run`.

pub mod eval;
pub mod info;
pub mod spectrum;
pub mod render;
pub mod transfer;
pub mod demo;
pub mod match_cmd;
