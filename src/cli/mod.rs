//! Command-line plumbing: turning arguments into instances. The binary (`src/main.rs`) holds
//! the subcommands; this module is the one place that resolves an instance.

pub mod instance_args;
