//! The export layer through the C functions its macros emit, as a C host calls them: an FMI
//! 2.0 toy model (`fmi2`, around `fmi2_support`), an FMI 3.0 one (`fmi3`, around
//! `fmi3_support`), what both versions share (`one_core`), the continuous-model layer (`ode`), and the checks both versions' tests use (`common`). The memory tests are the
//! `memory` binary (a counting allocator needs no other test running beside it).

mod common;
mod fmi2;
mod fmi2_support;
mod fmi3;
mod fmi3_support;
mod ode;
mod one_core;
