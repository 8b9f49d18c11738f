//! (tables: in progress)
