//! The rig's axial boundary condition: what the rig holds fixed at the top of the string.

use super::DimensionlessParams;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// What the rig imposes axially.
///
/// * [`AxialBoundary::ImposedFeed`] — the paper's model (§2.2, eqs. 11, 18): the top of the
///   string moves at the feed velocity V₀, so the axial spring k_A winds up whenever the bit
///   lags: ν²u″ + 2c_Aνu′ + κu = (1 − κ)(1 − δ).
/// * [`AxialBoundary::HookLoad`] — the weight on bit controlled (Richard, Germay & Detournay
///   2007 and most later work): the hook load is constant, the spring transmits a constant
///   force and drops out: ν²u″ + 2c_Aνu′ = (1 − κ)(1 − δ) (damping relative to the frame
///   moving at the steady rate of penetration).
///
/// Relation to the κ = 0 limit: with the spring gone the axial factor of D(λ) is
/// ν²λ² + 2c_Aνλ + (1 − κ)E = (1 − κ)[ν′²λ² + 2c_A′ν′λ + E] with ν′ = ν/√(1 − κ),
/// c_A′ = c_A/√(1 − κ) (the axial frequency of the rock spring alone), so the hook-load
/// linearisation is exactly the imposed-feed one at κ = 0, ν′, c_A′
/// ([`AxialBoundary::linearised`]); the drift root λ = 0 is always present.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AxialBoundary {
    /// The feed velocity is imposed (the paper; default).
    #[default]
    #[serde(alias = "feed")]
    ImposedFeed,
    /// The hook load (weight on bit) is imposed.
    HookLoad,
}

impl AxialBoundary {
    /// Parse the CLI / rig-file name (`feed` or `hook_load`).
    pub fn from_name(name: &str) -> Result<Self> {
        match name {
            "feed" | "imposed_feed" => Ok(Self::ImposedFeed),
            "hook_load" | "hook-load" | "wob" => Ok(Self::HookLoad),
            _ => Err(Error::InvalidSystem(format!(
                "axial boundary must be feed or hook_load, got {name}"
            ))),
        }
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Self::ImposedFeed => "feed",
            Self::HookLoad => "hook_load",
        }
    }

    /// The stiffness of the string's axial spring in the axial equation: κ with the feed
    /// imposed, 0 under a hook load.
    pub fn spring(self, kappa: f64) -> f64 {
        match self {
            Self::ImposedFeed => kappa,
            Self::HookLoad => 0.0,
        }
    }

    /// Check that the boundary fits the point (a hook load needs κ < 1: at κ = 1 the rock
    /// carries no axial stiffness and nothing fixes the depth of cut).
    pub fn validate(self, p: &DimensionlessParams) -> Result<()> {
        if self == Self::HookLoad && (p.kappa >= 1.0 || p.kappa.is_nan()) {
            return Err(Error::invalid(
                "kappa",
                p.kappa,
                "< 1 under a hook load (at kappa = 1 the rock has no axial stiffness)",
            ));
        }
        Ok(())
    }

    /// The imposed-feed point with the same linearisation (see the type's doc).
    pub fn linearised(self, p: &DimensionlessParams) -> Result<DimensionlessParams> {
        self.validate(p)?;
        Ok(match self {
            Self::ImposedFeed => *p,
            Self::HookLoad => {
                let s = (1.0 - p.kappa).sqrt();
                DimensionlessParams {
                    kappa: 0.0,
                    nu: p.nu / s,
                    c_axial: p.c_axial / s,
                    ..*p
                }
            }
        })
    }
}
