//! One module per subcommand.

pub mod tune;
