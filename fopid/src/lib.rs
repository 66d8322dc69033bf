//! `fopid`: the numerical core of fopid-fmu (pure Rust, no FFI).
//!
//! Implements Zheng, Luo, Chen & Wang, "A Simplified Fractional Order PID Controller's Optimal
//! Tuning: A Case Study on a PMSM Speed Servo", Entropy 2021, 23, 130.
//!
//! * [`plant`]: the third-order servo plant G(s) = K/(s³ + τ1 s² + τ2 s) (eq. 18), its frequency
//!   response, continuous phase and phase slope, and an exact zero-order-hold simulator.
//! * [`fractional`]: discrete-time approximations of s^α (Oustaloup, Grünwald–Letnikov, Chen's
//!   impulse response invariant discretisation [`irid`], the refined Oustaloup filter
//!   [`refined_oustaloup`]).
//! * [`controller`]: the continuous FOPID law and its discrete, one-call-per-sample realisation.
//! * [`tuning`]: the paper's tuning (eqs. 2–16) plus FOPI and integer PID, and [`tuning::margins`].
//! * [`reference`]: exact continuous closed-loop responses by numerical inverse Laplace transform.
//! * [`metrics`]: overshoot, settling, rise time, ITAE, speed drop and recovery time.
//! * [`drive`]: the physical PMSM drive of eqs. 24–27 (current loop, optional inverter lag,
//!   current and voltage limits with anti-windup), its reduction to eq. 28/29, and an exact
//!   piecewise-linear simulator.
//! * [`sim`]: the in-process sampled-data closed loop (discrete controller + exact plant).
//! * [`sampling`]: which controller samples fall into a communication step of any size.
//!
//! Every fallible entry point returns [`Error`]; nothing in this crate panics on bad input.

#![forbid(unsafe_code)]

pub mod controller;
pub mod drive;
pub mod error;
pub mod fractional;
pub mod irid;
pub mod metrics;
pub mod plant;
pub mod reference;
pub mod refined_oustaloup;
pub mod sampling;
pub mod sim;
pub mod tuning;

pub use controller::{ControllerConfig, DiscreteFopid, FopidParams, OutputLimits};
pub use error::{Error, Result};
pub use fractional::Approximation;
pub use plant::Plant;
