//! Texture sampling as `lucent_scene::Texture` defines it: repeat addressing, bilinear
//! filtering between texel centres, no mipmaps, texel bytes taken as linear values.

use glam::{DVec2, DVec3};
use lucent_scene::Texture;

/// The RGB of `texture` at texture coordinate `uv` (`(0, 0)` top-left).
pub fn sample_bilinear(texture: &Texture, uv: DVec2) -> DVec3 {
    let (w, h) = (texture.width() as i64, texture.height() as i64);
    let x = uv.x * w as f64 - 0.5;
    let y = uv.y * h as f64 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let texel = |tx: i64, ty: i64| {
        let (tx, ty) = (tx.rem_euclid(w), ty.rem_euclid(h));
        let i = 4 * (ty * w + tx) as usize;
        let p = &texture.rgba()[i..i + 3];
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64) / 255.0
    };
    let (x0, y0) = (x0 as i64, y0 as i64);
    let top = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
    let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
    top.lerp(bottom, fy)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn texel_centres_return_texels_and_midpoints_mix_them() {
        // 2×1: black, white.
        let t = Texture::new("t", 2, 1, vec![0, 0, 0, 255, 255, 255, 255, 255]).unwrap();
        assert_eq!(sample_bilinear(&t, DVec2::new(0.25, 0.5)), DVec3::ZERO);
        assert_eq!(sample_bilinear(&t, DVec2::new(0.75, 0.5)), DVec3::ONE);
        assert_eq!(sample_bilinear(&t, DVec2::new(0.5, 0.5)), DVec3::splat(0.5));
        // Repeat: u = 0 lies halfway between the last and the first texel.
        assert_eq!(sample_bilinear(&t, DVec2::new(0.0, 0.5)), DVec3::splat(0.5));
        assert_eq!(sample_bilinear(&t, DVec2::new(1.25, -3.5)), DVec3::ZERO);
    }
}
