//! The command line as a whole: help pages, hostile values, readers and their messages,
//! numbers as written, one vocabulary of options, outputs written atomically and interrupts,
//! closed pipes, progress bars on a terminal, streams longer than a block, and `track`
//! finding `tarantula-track`.

#[path = "../support/mod.rs"]
mod support;

mod consistency;
mod constraints;
mod help;
mod help_options;
mod hostile;
mod interrupts;
mod launcher;
mod numbers;
mod outputs;
mod pipes;
mod progress;
mod pty;
mod readers;
mod streams;
