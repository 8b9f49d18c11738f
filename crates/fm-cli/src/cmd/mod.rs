//! One module per subcommand: its arguments and its `run`.

pub mod demo;
pub mod eval;
pub mod info;
pub mod match_cmd;
pub mod pair;
pub mod render;
pub mod spectrum;
pub mod transfer;
pub mod view;
