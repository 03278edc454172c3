//! Light sources and the scene-wide light and background resources.

use bevy_ecs::{component::Component, resource::Resource};
use glam::{Vec3, Vec4};

/// OpenGL's distance attenuation `att = 1 / (k_c + k_l·d + k_q·d²)` (SPEC §2), times
/// `KHR_lights_punctual`'s window `clamp(1 − (d/range)⁴, 0, 1)²` when a `range` is set
/// (SPEC §6; glTF's inverse-square falloff is `(0, 0, 1)` with its range). The default
/// `(1, 0, 0)` without a range is the lecture's unattenuated light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attenuation {
    /// `k_c ≥ 0`: the constant term.
    pub constant: f32,
    /// `k_l ≥ 0`: the term proportional to the distance `d` (world units).
    pub linear: f32,
    /// `k_q ≥ 0`: the term proportional to `d²`.
    pub quadratic: f32,
    /// Distance `> 0` where the light's influence ends smoothly, or `None` for no end.
    pub range: Option<f32>,
}

impl Default for Attenuation {
    fn default() -> Self {
        Self::NONE
    }
}

impl Attenuation {
    /// `(1, 0, 0)`: no attenuation.
    pub const NONE: Attenuation = Attenuation {
        constant: 1.0,
        linear: 0.0,
        quadratic: 0.0,
        range: None,
    };

    /// glTF's physically based falloff `1/d²`, windowed at `range` when given.
    pub fn inverse_square(range: Option<f32>) -> Attenuation {
        Attenuation {
            constant: 0.0,
            linear: 0.0,
            quadratic: 1.0,
            range,
        }
    }

    /// Finite, non-negative terms, not all zero (so the denominator is positive for
    /// every `d > 0`).
    pub fn validate(&self) -> Result<(), &'static str> {
        let terms = [self.constant, self.linear, self.quadratic];
        if terms.iter().any(|t| !t.is_finite() || *t < 0.0) {
            return Err("attenuation terms must be finite and not negative");
        }
        if terms.iter().all(|t| *t == 0.0) {
            return Err("attenuation (0, 0, 0) would divide by zero");
        }
        if let Some(range) = self.range
            && !(range.is_finite() && range > 0.0)
        {
            return Err("attenuation range must be finite and positive");
        }
        Ok(())
    }
}

/// A point light at `position` with RGB intensity `I_s` and distance attenuation.
///
/// `position` is in the frame of the light's entity, whose `Transform` it requires
/// (SPEC §6: the world position is `GlobalTransform · position`; see [`PointLight::placed`]).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(crate::Transform)]
pub struct PointLight {
    /// Position of the light in its entity's frame (world space under an identity
    /// `Transform`).
    pub position: Vec3,
    /// RGB intensity `I_s`, each component ≥ 0 (not limited to 1).
    pub intensity: Vec3,
    /// Distance attenuation; [`Attenuation::NONE`] for the lecture's unattenuated light.
    pub attenuation: Attenuation,
    /// Its shadow map, or `None` (the default): no shadow, no shadow work (SPEC §9).
    pub shadows: Option<crate::ShadowSettings>,
}

impl PointLight {
    /// An unattenuated point light without shadows.
    pub fn new(position: Vec3, intensity: Vec3) -> Self {
        Self {
            position,
            intensity,
            attenuation: Attenuation::NONE,
            shadows: None,
        }
    }
}

/// OpenGL's spot light: a point light whose light is confined to a cone about
/// `direction` (need not be unit length). `spot = 0` where the angle between `−ŝ` and
/// the axis exceeds `cutoff_degrees`, else `max(0, −ŝ·axis)^exponent` (SPEC §2).
///
/// With `inner_cutoff_degrees` set, the cone is `KHR_lights_punctual`'s instead (SPEC
/// §6): `t = clamp((cos θ − cos θ_outer) / max(1e-3, cos θ_inner − cos θ_outer), 0, 1)`,
/// `spot = t²`, with `θ_outer = cutoff_degrees`; `exponent` is then unused.
///
/// `position` and `direction` are in the frame of the light's entity, whose `Transform`
/// it requires ([`SpotLight::placed`]; [`SpotLight::along_local_z`] shines along the
/// entity's local −Z).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(crate::Transform)]
pub struct SpotLight {
    /// Position of the light (the apex of the cone) in its entity's frame.
    pub position: Vec3,
    /// Axis of the cone, pointing away from the light; need not be unit length, must
    /// not be zero.
    pub direction: Vec3,
    /// Half-angle of the cone in degrees, in (0, 90].
    pub cutoff_degrees: f32,
    /// OpenGL's spot exponent `e ≥ 0`: how fast the light falls off towards the edge.
    pub exponent: f32,
    /// RGB intensity `I_s`, each component ≥ 0 (not limited to 1).
    pub intensity: Vec3,
    /// Distance attenuation; [`Attenuation::NONE`] for the lecture's unattenuated light.
    pub attenuation: Attenuation,
    /// glTF's inner cone angle in degrees, in [0, `cutoff_degrees`], or `None` for
    /// OpenGL's exponent falloff.
    pub inner_cutoff_degrees: Option<f32>,
    /// Its shadow map, or `None` (the default): no shadow, no shadow work (SPEC §9).
    pub shadows: Option<crate::ShadowSettings>,
}

/// A light infinitely far away shining along `direction` (need not be unit length;
/// renderers normalise it). `ŝ = −normalize(direction)`.
///
/// `direction` is in the frame of the light's entity, whose `Transform` it requires
/// ([`DirectionalLight::placed`]; [`DirectionalLight::along_local_z`] shines along the
/// entity's local −Z).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(crate::Transform)]
pub struct DirectionalLight {
    /// Direction the light travels in, in its entity's frame (from the light towards the scene);
    /// need not be unit length, must not be zero.
    pub direction: Vec3,
    /// RGB intensity `I_s`, each component ≥ 0 (not limited to 1); never attenuated.
    pub intensity: Vec3,
    /// Its shadow map, or `None` (the default): no shadow, no shadow work (SPEC §9).
    pub shadows: Option<crate::ShadowSettings>,
}

/// The ambient intensity `I_a` of the scene. Defaults to black (no ambient light).
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct Ambient(pub Vec3);

/// The colour every frame is cleared to (RGBA). Defaults to opaque black.
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct ClearColor(pub Vec4);

impl Default for ClearColor {
    fn default() -> Self {
        Self(Vec4::new(0.0, 0.0, 0.0, 1.0))
    }
}

fn intensity_ok(intensity: Vec3) -> Result<(), String> {
    if !intensity.is_finite() || intensity.min_element() < 0.0 {
        return Err(format!(
            "light intensity {intensity} must be finite and not negative"
        ));
    }
    Ok(())
}

fn shadows_ok(shadows: &Option<crate::ShadowSettings>) -> Result<(), String> {
    shadows
        .as_ref()
        .map_or(Ok(()), crate::ShadowSettings::validate)
}

fn direction_ok(direction: Vec3) -> Result<(), String> {
    if !direction.is_finite() || direction.length_squared() <= f32::MIN_POSITIVE {
        return Err(format!(
            "light direction {direction} must be finite and non-zero"
        ));
    }
    Ok(())
}

impl PointLight {
    /// Finite position, intensity ≥ 0, valid attenuation: the rule scene files follow,
    /// for lights made through the API (both renderers check it every frame).
    pub fn validate(&self) -> Result<(), String> {
        if !self.position.is_finite() {
            return Err(format!("light position {} must be finite", self.position));
        }
        intensity_ok(self.intensity)?;
        shadows_ok(&self.shadows)?;
        self.attenuation.validate().map_err(str::to_owned)
    }

    /// This light with a shadow map of `settings`.
    pub fn with_shadows(self, settings: crate::ShadowSettings) -> Self {
        Self {
            shadows: Some(settings),
            ..self
        }
    }
}

impl DirectionalLight {
    /// Finite, non-zero direction, intensity ≥ 0 and valid shadow settings.
    pub fn validate(&self) -> Result<(), String> {
        direction_ok(self.direction)?;
        shadows_ok(&self.shadows)?;
        intensity_ok(self.intensity)
    }

    /// This light with a shadow map of `settings`.
    pub fn with_shadows(self, settings: crate::ShadowSettings) -> Self {
        Self {
            shadows: Some(settings),
            ..self
        }
    }
}

impl SpotLight {
    /// As [`PointLight::validate`], plus a finite non-zero direction, a cutoff in
    /// (0°, 90°], an exponent ≥ 0 and an inner cutoff in [0°, cutoff].
    pub fn validate(&self) -> Result<(), String> {
        if !self.position.is_finite() {
            return Err(format!("light position {} must be finite", self.position));
        }
        direction_ok(self.direction)?;
        intensity_ok(self.intensity)?;
        if !(self.cutoff_degrees > 0.0 && self.cutoff_degrees <= 90.0) {
            return Err(format!(
                "spot cutoff {}° must lie in (0, 90]",
                self.cutoff_degrees
            ));
        }
        if !(self.exponent.is_finite() && self.exponent >= 0.0) {
            return Err(format!(
                "spot exponent {} must be finite and ≥ 0",
                self.exponent
            ));
        }
        if let Some(inner) = self.inner_cutoff_degrees
            && !(inner >= 0.0 && inner <= self.cutoff_degrees)
        {
            return Err(format!(
                "spot inner cutoff {inner}° must lie in [0, {}]",
                self.cutoff_degrees
            ));
        }
        shadows_ok(&self.shadows)?;
        self.attenuation.validate().map_err(str::to_owned)
    }

    /// This light with a shadow map of `settings`.
    pub fn with_shadows(self, settings: crate::ShadowSettings) -> Self {
        Self {
            shadows: Some(settings),
            ..self
        }
    }
}

impl Ambient {
    /// Finite and not negative.
    pub fn validate(&self) -> Result<(), String> {
        intensity_ok(self.0).map_err(|e| e.replace("light intensity", "ambient intensity"))
    }
}
