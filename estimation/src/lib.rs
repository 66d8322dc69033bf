//! `estimation`: the paper's section 3, the search for the optimal coefficient a of the
//! simplified FOPID (Kd = 1/(a Ki), μ = λ) over a grid of plants (τ1, τ2) and specifications
//! (ωc, φm), and the estimation model a = A(τ1, τ2) e^{B(τ1, τ2) ωc} fitted to it (eqs. 21–23).
//!
//! * [`response`]: the fast ITAE engine (fixed-Talbot inverse Laplace of the exact loop, all
//!   time points at once) and a Nyquist stability count.
//! * [`tune`]: a microsecond solver of the tuning equations (2)–(4).
//! * [`search`]: the optimal a of one design point by the paper's grid refinement.
//! * [`sweep`]: the design grid, sharding, the parallel sweep and its CSV (write and merge).
//! * [`model`]: fitting eqs. 21–23 and [`EstimationModel`] (load, shipped, predict).

pub mod error;
pub mod model;
pub mod response;
pub mod search;
pub mod sweep;
pub mod tune;

pub use error::{EstimationError, Result};
pub use model::{EstimationModel, ModelWarning};
