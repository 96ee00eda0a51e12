//! Model parameters: physical (SI units) and dimensionless (the paper's groups).
//!
//! Physical units live only in [`physical`]; everything downstream of
//! [`DimensionlessParams`] is dimensionless, and [`PhysicalParams::to_dimensionless`]
//! is the one conversion (ERRATA §7).

pub mod axial;
pub mod dimensionless;
pub mod physical;
pub mod presets;
pub mod rig;

pub use axial::AxialBoundary;
pub use dimensionless::{DimensionlessParams, Parameter};
pub use physical::{PhysicalParams, SteadyState};
