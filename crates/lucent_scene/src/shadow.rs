//! Shadows in the scene model (SPEC §9): a light's [`ShadowSettings`] and an entity's
//! [`Shadowing`]. What a shadow *means* — the visibility `V_i(p)` of each light at a
//! shaded point — is fixed by SPEC §9; both renderers read these values.

use bevy_ecs::component::Component;

/// How a shadow map is filtered when a receiver reads it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowFilter {
    /// One depth comparison with the texel containing the point: lit or shadowed.
    Hard,
    /// Percentage-closer filtering over the `kernel × kernel` texels nearest the point,
    /// tent-weighted (bilinear lookups; `kernel` odd, 1..=7; `Pcf(1)` is `Hard`; SPEC
    /// §9).
    Pcf(u32),
}

impl ShadowFilter {
    /// Texels on each side of the centre texel that the filter reads.
    pub fn radius(self) -> u32 {
        match self {
            ShadowFilter::Hard => 0,
            ShadowFilter::Pcf(kernel) => kernel / 2,
        }
    }
}

/// The offsets that keep a surface from shadowing itself in a shadow map (acne)
/// without detaching shadows from their casters (peter panning). SPEC §9 gives the
/// rule [`ShadowBias::Auto`] follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowBias {
    /// From the receiver's slope to the light and the map's texel size: no scene
    /// should need anything else.
    Auto,
    /// An override of the receiver's offset before the lookup: `normal` texels along
    /// its normal plus `depth` texels towards the light (the shadow pass's slope-scaled
    /// depth bias of one texel's slope stays).
    Manual {
        /// Offset towards the light, in texels (≥ 0).
        depth: f32,
        /// Offset along the normal, in texels (≥ 0).
        normal: f32,
    },
}

impl ShadowBias {
    /// `ShadowBias::Auto`'s normal offset in texels for a filter of radius `r` texels
    /// on a receiver whose normal makes an angle of sine `sine` with the map's axis
    /// (SPEC §9): `√2·(r + ½)·sin φ + ½`, with √2 rounded up to 1.4143 as the shader
    /// writes it.
    pub fn auto_offset_texels(r: f64, sine: f64) -> f64 {
        1.4143 * (r + 0.5) * sine + 0.5
    }
}

/// A light's shadow map (SPEC §9). Without it (`shadows: None`, the default) a light
/// casts no shadow and costs nothing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Texels along each side of the map (each cascade's, each cube face's): a power of
    /// two in 64..=4096.
    pub resolution: u32,
    /// How receivers read the map.
    pub filter: ShadowFilter,
    /// Directional lights: cascades, 1..=4, splitting the camera's depth range (SPEC
    /// §9). Spot and point lights ignore it; it must still lie in 1..=4.
    pub cascades: u32,
    /// Depth and normal offsets.
    pub bias: ShadowBias,
}

impl Default for ShadowSettings {
    /// 1024 texels, 3 × 3 PCF, 2 cascades, automatic bias.
    fn default() -> Self {
        Self {
            resolution: 1024,
            filter: ShadowFilter::Pcf(3),
            cascades: 2,
            bias: ShadowBias::Auto,
        }
    }
}

impl ShadowSettings {
    /// The largest `resolution`.
    pub const MAX_RESOLUTION: u32 = 4096;

    /// Settings with `resolution` texels and the defaults otherwise.
    pub fn with_resolution(resolution: u32) -> Self {
        Self {
            resolution,
            ..Self::default()
        }
    }

    /// The rules of the fields' docs; the message names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(64..=Self::MAX_RESOLUTION).contains(&self.resolution)
            || !self.resolution.is_power_of_two()
        {
            return Err(format!(
                "shadow resolution {} must be a power of two in 64..={}",
                self.resolution,
                Self::MAX_RESOLUTION
            ));
        }
        if let ShadowFilter::Pcf(kernel) = self.filter
            && !(kernel % 2 == 1 && (1..=7).contains(&kernel))
        {
            return Err(format!(
                "shadow filter Pcf({kernel}) needs an odd kernel in 1..=7"
            ));
        }
        if !(1..=4).contains(&self.cascades) {
            return Err(format!(
                "shadow cascades {} must lie in 1..=4",
                self.cascades
            ));
        }
        if let ShadowBias::Manual { depth, normal } = self.bias
            && !(depth.is_finite() && normal.is_finite() && depth >= 0.0 && normal >= 0.0)
        {
            return Err(format!(
                "manual shadow bias (depth {depth}, normal {normal}) must be finite and ≥ 0"
            ));
        }
        Ok(())
    }
}

/// Whether an entity casts shadows and whether shadows fall on it (SPEC §9). An
/// entity without this component does both.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shadowing {
    /// Its surfaces stop (or tint) the light of lights with shadows.
    pub casts_shadows: bool,
    /// Its fragments are shadowed (`V_i` applied); when false `V = 1`.
    pub receives_shadows: bool,
}

impl Default for Shadowing {
    fn default() -> Self {
        Self::BOTH
    }
}

impl Shadowing {
    /// Casts and receives: the default.
    pub const BOTH: Shadowing = Shadowing {
        casts_shadows: true,
        receives_shadows: true,
    };
    /// Receives but casts nothing (a floor that never occludes, a particle).
    pub const RECEIVE_ONLY: Shadowing = Shadowing {
        casts_shadows: false,
        receives_shadows: true,
    };
    /// Casts but is never shadowed.
    pub const CAST_ONLY: Shadowing = Shadowing {
        casts_shadows: true,
        receives_shadows: false,
    };
}

/// At most this many lights with shadows shade one frame; SPEC §9 says what happens to
/// more.
pub const MAX_SHADOWED_LIGHTS: usize = 4;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_follow_their_rules() {
        assert!(ShadowSettings::default().validate().is_ok());
        for bad in [
            ShadowSettings::with_resolution(1000),
            ShadowSettings::with_resolution(32),
            ShadowSettings::with_resolution(8192),
            ShadowSettings {
                filter: ShadowFilter::Pcf(4),
                ..Default::default()
            },
            ShadowSettings {
                cascades: 0,
                ..Default::default()
            },
            ShadowSettings {
                bias: ShadowBias::Manual {
                    depth: f32::NAN,
                    normal: 0.0,
                },
                ..Default::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
        assert_eq!(ShadowFilter::Pcf(5).radius(), 2);
        assert_eq!(ShadowFilter::Hard.radius(), 0);
    }
}
