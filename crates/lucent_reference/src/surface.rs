//! A material's surface maps in `f64` (`lucent_scene::SurfaceMaps`, SPEC §6): the UV
//! transform of every texture slot, the normal, metallic-roughness and occlusion
//! textures, and what they make of one fragment.

use crate::sampling::{LodRule, sample};
use glam::{DVec2, DVec3, DVec4};
use lucent_scene::{Material, Texture, TextureSlot, UvTransform};
use std::sync::Arc;

/// A slot's coordinate set and its transform's 2×3 matrix in `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvF64 {
    /// 0 or 1.
    pub set: u8,
    /// `u' = rows[0] · (u, v, 1)`, `v' = rows[1] · (u, v, 1)`.
    pub rows: [DVec3; 2],
}

impl UvF64 {
    fn new(t: &UvTransform) -> Self {
        // The matrix from the f32 parameters, evaluated in f64.
        let (s, c) = (t.rotation as f64).sin_cos();
        let (sx, sy) = (t.scale.x as f64, t.scale.y as f64);
        UvF64 {
            set: t.set,
            rows: [
                DVec3::new(c * sx, s * sy, t.offset.x as f64),
                DVec3::new(-s * sx, c * sy, t.offset.y as f64),
            ],
        }
    }

    /// A point transformed.
    pub fn point(&self, uv: DVec2) -> DVec2 {
        DVec2::new(
            self.rows[0].dot(uv.extend(1.0)),
            self.rows[1].dot(uv.extend(1.0)),
        )
    }

    /// A difference of points transformed (no offset).
    pub fn vector(&self, d: DVec2) -> DVec2 {
        DVec2::new(
            self.rows[0].truncate().dot(d),
            self.rows[1].truncate().dot(d),
        )
    }
}

/// The maps of one material, looked up in the texture store.
#[derive(Clone, Debug)]
pub struct MapsF64 {
    /// The coordinate set and transform of each slot, by `TextureSlot` index.
    pub uv: [UvF64; 5],
    /// The normal map.
    pub normal: Option<Arc<Texture>>,
    /// Scales the normal map's X and Y.
    pub normal_scale: f64,
    /// G = roughness, B = metallic.
    pub metallic_roughness: Option<Arc<Texture>>,
    /// R = occlusion of the ambient term.
    pub occlusion: Option<Arc<Texture>>,
    /// In [0, 1].
    pub occlusion_strength: f64,
}

impl MapsF64 {
    /// `material`'s maps without their textures.
    pub fn plain(material: &Material) -> Self {
        let maps = &material.maps;
        MapsF64 {
            uv: std::array::from_fn(|i| UvF64::new(&maps.uv[i])),
            normal: None,
            normal_scale: maps.normal_scale as f64,
            metallic_roughness: None,
            occlusion: None,
            occlusion_strength: maps.occlusion_strength as f64,
        }
    }

    /// The slot's coordinates.
    pub fn uv(&self, slot: TextureSlot) -> &UvF64 {
        &self.uv[slot as usize]
    }
}

/// What a fragment's textures give: the diffuse texel (RGBA, 1 without a texture), the
/// emissive texel (RGB), and — Phong only — the tangent-space normal, the (roughness,
/// metallic) texel channels (G, B) and the occlusion (R).
#[derive(Clone, Copy, Debug)]
pub struct Texels {
    /// Diffuse texture, RGBA.
    pub diffuse: DVec4,
    /// Emissive texture, RGB.
    pub emissive: DVec3,
    /// `(2t − 1) · (scale, scale, 1)` of the normal map.
    pub normal: Option<DVec3>,
    /// G and B of the metallic-roughness map.
    pub metallic_roughness: Option<DVec2>,
    /// R of the occlusion map.
    pub occlusion: Option<f64>,
}

impl Texels {
    /// No texture at all.
    pub const NONE: Texels = Texels {
        diffuse: DVec4::ONE,
        emissive: DVec3::ONE,
        normal: None,
        metallic_roughness: None,
        occlusion: None,
    };

    /// The ambient factor `1 + strength · (R − 1)` (1 without an occlusion map).
    pub fn ambient_occlusion(&self, strength: f64) -> f64 {
        self.occlusion.map_or(1.0, |r| 1.0 + strength * (r - 1.0))
    }
}

/// A texture footprint: UV at the fragment and its differences one pixel right and down.
pub type Footprint = (DVec2, DVec2, DVec2);

/// Samples every texture of a material at the fragment whose untransformed footprint in
/// set 0 and set 1 are `sets` (`None` where the mesh has no such set). `maps_too`: also
/// the normal, metallic-roughness and occlusion maps (Phong).
pub fn texels(
    diffuse: Option<&Texture>,
    emissive: Option<&Texture>,
    maps: &MapsF64,
    sets: [Option<Footprint>; 2],
    lod: LodRule,
    maps_too: bool,
) -> Texels {
    let at = |texture: &Texture, slot: TextureSlot| -> DVec4 {
        let t = maps.uv(slot);
        match sets.get(t.set as usize).copied().flatten() {
            Some((uv, dx, dy)) => sample(texture, t.point(uv), t.vector(dx), t.vector(dy), lod),
            None => DVec4::ONE,
        }
    };
    let mut out = Texels {
        diffuse: diffuse.map_or(DVec4::ONE, |t| at(t, TextureSlot::Diffuse)),
        emissive: emissive.map_or(DVec3::ONE, |t| at(t, TextureSlot::Emissive).truncate()),
        ..Texels::NONE
    };
    if maps_too {
        out.normal = maps.normal.as_deref().map(|t| {
            let n = at(t, TextureSlot::Normal).truncate() * 2.0 - DVec3::ONE;
            n * DVec3::new(maps.normal_scale, maps.normal_scale, 1.0)
        });
        out.metallic_roughness = maps.metallic_roughness.as_deref().map(|t| {
            let texel = at(t, TextureSlot::MetallicRoughness);
            DVec2::new(texel.y, texel.z)
        });
        out.occlusion = maps
            .occlusion
            .as_deref()
            .map(|t| at(t, TextureSlot::Occlusion).x);
    }
    out
}

/// The shading normal of SPEC §6's normal map: `normalize(n.x t̂ + n.y b + n.z n̂)` with
/// `n̂`, `t̂` the interpolated normal and tangent made unit and `b = w (n̂ × t̂)`; the
/// interpolated normal where any of them is a zero vector.
pub fn perturbed_normal(normal: DVec3, tangent: DVec3, w: f64, n: DVec3) -> DVec3 {
    let (Some(nn), Some(tt)) = (normal.try_normalize(), tangent.try_normalize()) else {
        return normal;
    };
    let b = w * nn.cross(tt);
    (n.x * tt + n.y * b + n.z * nn)
        .try_normalize()
        .unwrap_or(nn)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_texel_keeps_the_normal_and_a_tilted_one_tilts_towards_the_tangent() {
        let (n, t) = (DVec3::Z, DVec3::X);
        let flat = perturbed_normal(n, t, 1.0, DVec3::Z);
        assert!(flat.abs_diff_eq(DVec3::Z, 1e-15));
        // Tangent-space (1, 0, 1): 45° towards +t.
        let tilted = perturbed_normal(2.0 * n, 3.0 * t, 1.0, DVec3::new(1.0, 0.0, 1.0));
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!(tilted.abs_diff_eq(DVec3::new(s, 0.0, s), 1e-15));
        // Tangent-space +Y is b = w (n × t) = w · Y.
        let up = perturbed_normal(n, t, -1.0, DVec3::Y);
        assert!(up.abs_diff_eq(-DVec3::Y, 1e-15));
    }
}
