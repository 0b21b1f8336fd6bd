//! The command line's argument structures and their runners, one file per subcommand.

pub mod bag;
