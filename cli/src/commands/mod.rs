//! The subcommands, one module each: what `gic <command>` runs and writes.
//! They use the plumbing beside this folder (`crate::args`, `crate::runs`,
//! `crate::format`, …), which never imports them.

pub mod contact;
pub mod reproduce;
pub mod safety;
pub mod sensitivity;
pub mod simulate;
pub mod sweep;
