//! Where a light's shadow maps look (SPEC §9), in `f64`, shared by both renderers so
//! the reference knows each map's texel size: a spot light's perspective map, a point
//! light's six faces, a directional light's cascades fitted to the camera.
//!
//! Every map is reversed-Z (depth 1 nearest the light, 0 farthest), square, and
//! `settings.resolution` texels on a side. Each map is grown by the filter's reach plus
//! one texel on every side, so a point inside the map's nominal region (a spot's cone,
//! a cube face's 90° square, a cascade's sphere) never filters past the map's edge.

use crate::{Aabb, Camera, Projection, ShadowSettings};
use glam::{DMat4, DVec3, DVec4};

/// One shadow map: what it sees and how large its texels are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowMapView {
    /// World to the map's clip space (`x, y ∈ [−1, 1]` across the map, `z/w` the
    /// reversed-Z depth).
    pub view_projection: DMat4,
    /// Orthographic maps: the world size of a texel. Perspective maps: its size one
    /// unit along `axis` from `origin` (multiply by the distance along the axis).
    pub texel: f64,
    /// Whether the map is a perspective one (spot, cube face).
    pub perspective: bool,
    /// The light's position (perspective maps).
    pub origin: DVec3,
    /// The unit direction the map looks along.
    pub axis: DVec3,
}

impl ShadowMapView {
    /// The world size of a texel of this map at `p`.
    pub fn texel_at(&self, p: DVec3) -> f64 {
        if self.perspective {
            self.texel * (p - self.origin).dot(self.axis).max(0.0)
        } else {
            self.texel
        }
    }
}

/// How a light's maps are laid out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShadowLayoutKind {
    /// A directional light: cascades, nearest first, chosen by view depth.
    Cascades,
    /// A spot light of cutoff ≤ [`SPOT_CUBE_CUTOFF_DEGREES`]: one perspective map.
    Perspective,
    /// A point light (or a wider spot): six faces, +X, −X, +Y, −Y, +Z, −Z, chosen by the
    /// largest component of `p − origin`.
    Cube,
}

/// Spot lights wider than this use a cube of six faces instead of one map (a single
/// perspective map cannot see 180°).
pub const SPOT_CUBE_CUTOFF_DEGREES: f32 = 60.0;

/// A light's shadow maps.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowLayout {
    /// How `views` are chosen.
    pub kind: ShadowLayoutKind,
    /// The maps (1, 6, or one per cascade).
    pub views: Vec<ShadowMapView>,
    /// Cascades: the far view depth (along the camera's forward axis) of each.
    pub splits: Vec<f64>,
}

/// What a light is, for its shadow maps (world space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadowCaster {
    /// Travels along `direction` (unit).
    Directional {
        /// Unit direction of travel.
        direction: DVec3,
    },
    /// A cone from `position` about unit `direction`.
    Spot {
        /// The apex.
        position: DVec3,
        /// The unit axis.
        direction: DVec3,
        /// Half-angle in degrees.
        cutoff_degrees: f32,
    },
    /// Every direction from `position`.
    Point {
        /// The light's position.
        position: DVec3,
    },
}

/// The weight of the logarithmic split against the uniform one (the "practical split
/// scheme"): `d_i = λ·n·(f/n)^(i/N) + (1 − λ)·(n + (f − n)·i/N)`.
pub const CASCADE_LAMBDA: f64 = 0.75;

impl ShadowLayout {
    /// The maps of `light` under `settings` for `camera` (placed in world space, an
    /// image of `aspect`), given the world box of everything drawn (`scene`: casters and
    /// receivers).
    pub fn fit(
        light: ShadowCaster,
        settings: &ShadowSettings,
        camera: &Camera,
        aspect: f64,
        scene: &Aabb,
    ) -> ShadowLayout {
        let res = settings.resolution as f64;
        // Texels of margin: the receiver's offset (at most its bias's), the filter's
        // reach, and one.
        let r = settings.filter.radius() as f64;
        let offset = match settings.bias {
            crate::ShadowBias::Auto => crate::ShadowBias::auto_offset_texels(r, 1.0),
            crate::ShadowBias::Manual { depth, normal } => (depth + normal) as f64,
        };
        let margin = (offset + r + 1.0).ceil();
        let grow = 1.0 + 2.0 * margin / res;
        let corners = box_corners(scene);
        match light {
            ShadowCaster::Directional { direction } => {
                cascades(direction, settings, camera, aspect, &corners, grow)
            }
            ShadowCaster::Spot {
                position,
                direction,
                cutoff_degrees,
            } if cutoff_degrees <= SPOT_CUBE_CUTOFF_DEGREES => {
                let half = (cutoff_degrees as f64).to_radians().tan() * grow;
                ShadowLayout {
                    kind: ShadowLayoutKind::Perspective,
                    views: vec![perspective(position, direction, half, res, &corners)],
                    splits: Vec::new(),
                }
            }
            ShadowCaster::Spot { position, .. } | ShadowCaster::Point { position } => {
                let faces = [
                    DVec3::X,
                    DVec3::NEG_X,
                    DVec3::Y,
                    DVec3::NEG_Y,
                    DVec3::Z,
                    DVec3::NEG_Z,
                ];
                ShadowLayout {
                    kind: ShadowLayoutKind::Cube,
                    views: faces
                        .iter()
                        .map(|&axis| perspective(position, axis, grow, res, &corners))
                        .collect(),
                    splits: Vec::new(),
                }
            }
        }
    }

    /// Which map shades `p`; `None` past the last cascade. `eye` and `forward` are the
    /// camera's position and unit view axis.
    pub fn select(&self, p: DVec3, eye: DVec3, forward: DVec3) -> Option<usize> {
        match self.kind {
            ShadowLayoutKind::Perspective => Some(0),
            ShadowLayoutKind::Cube => Some(cube_face(p - self.views[0].origin)),
            ShadowLayoutKind::Cascades => {
                let depth = (p - eye).dot(forward);
                self.splits.iter().position(|&far| depth <= far)
            }
        }
    }
}

/// The cube face of direction `d`: the largest component's axis, +X, −X, +Y, −Y, +Z,
/// −Z (ties to the earlier axis).
pub fn cube_face(d: DVec3) -> usize {
    let a = d.abs();
    if a.x >= a.y && a.x >= a.z {
        if d.x >= 0.0 { 0 } else { 1 }
    } else if a.y >= a.z {
        if d.y >= 0.0 { 2 } else { 3 }
    } else if d.z >= 0.0 {
        4
    } else {
        5
    }
}

fn box_corners(b: &Aabb) -> [DVec3; 8] {
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    std::array::from_fn(|i| {
        DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    })
}

/// A unit vector perpendicular to unit `axis`, fixed for the axis (so a light's maps do
/// not rotate with the camera).
fn perpendicular(axis: DVec3) -> DVec3 {
    let helper = if axis.y.abs() < 0.99 {
        DVec3::Y
    } else {
        DVec3::X
    };
    axis.cross(helper).normalize()
}

/// A perspective map from `origin` along `axis` whose half-width at unit distance is
/// `half`, its near and far planes around the scene's corners.
fn perspective(
    origin: DVec3,
    axis: DVec3,
    half: f64,
    res: f64,
    corners: &[DVec3; 8],
) -> ShadowMapView {
    let far_distance = corners
        .iter()
        .map(|c| (*c - origin).length())
        .fold(0.0, f64::max);
    // Rounded up to a step of 2^(1/8): an entity moving inside the scene's box does not
    // move the map.
    let far = step((far_distance * 1.01).max(1e-3), true);
    let near = far * 1e-4;
    let right = perpendicular(axis);
    let up = right.cross(axis);
    let view = DMat4::look_to_rh(origin, axis, up);
    // Reversed-Z: near → 1, far → 0 (glam's near/far swapped).
    let fov = 2.0 * half.atan();
    let projection = DMat4::perspective_rh(fov, 1.0, far, near);
    ShadowMapView {
        view_projection: projection * view,
        texel: 2.0 * half / res,
        perspective: true,
        origin,
        axis,
    }
}

/// `x` rounded up (or down) to a power of `2^(1/8)`.
fn step(x: f64, up: bool) -> f64 {
    let k = 8.0 * x.max(1e-6).log2();
    2f64.powf(if up { k.ceil() } else { k.floor() } / 8.0)
}

/// The camera's view depth range covering the scene, rounded outwards to steps of
/// `2^(1/8)`, so a camera that moves a little keeps its cascades' sizes (and texels).
fn depth_range(camera: &Camera, corners: &[DVec3; 8]) -> (f64, f64) {
    let eye = camera.position.as_dvec3();
    let forward = (camera.target - camera.position).as_dvec3().normalize();
    let (near, far) = match camera.projection {
        Projection::Perspective { near, far, .. } | Projection::Orthographic { near, far, .. } => {
            (near as f64, far as f64)
        }
    };
    let depths = corners.iter().map(|c| (*c - eye).dot(forward));
    let (lo, hi) = depths.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
        (lo.min(d), hi.max(d))
    });
    let n = step(lo.max(near), false).max(near);
    let f = step(hi.min(far), true).min(far).max(n * 1.0001 + 1e-6);
    (n, f)
}

/// The corners of the camera's frustum slice between view depths `d0` and `d1`.
fn slice_corners(camera: &Camera, aspect: f64, d0: f64, d1: f64) -> [DVec3; 8] {
    let eye = camera.position.as_dvec3();
    let forward = (camera.target - camera.position).as_dvec3().normalize();
    let right = forward.cross(camera.up.as_dvec3()).normalize();
    let up = right.cross(forward);
    std::array::from_fn(|i| {
        let d = if i & 4 == 0 { d0 } else { d1 };
        let (hx, hy) = match camera.projection {
            Projection::Perspective { fov_y_degrees, .. } => {
                let hy = d * (fov_y_degrees as f64 * 0.5).to_radians().tan();
                (hy * aspect, hy)
            }
            Projection::Orthographic { height, .. } => {
                let hy = height as f64 * 0.5;
                (hy * aspect, hy)
            }
        };
        let sx = if i & 1 == 0 { -1.0 } else { 1.0 };
        let sy = if i & 2 == 0 { -1.0 } else { 1.0 };
        eye + forward * d + right * (sx * hx) + up * (sy * hy)
    })
}

/// A directional light's cascades: the camera's depth range over the scene split by
/// [`CASCADE_LAMBDA`]; each slice's bounding sphere (its radius independent of the
/// camera's rotation), or the scene's where that is smaller, in an orthographic map
/// along the light, its centre snapped to
/// whole texels so the shadow does not swim when the camera moves, reaching towards the
/// light over every caster.
fn cascades(
    direction: DVec3,
    settings: &ShadowSettings,
    camera: &Camera,
    aspect: f64,
    corners: &[DVec3; 8],
    grow: f64,
) -> ShadowLayout {
    let (n, f) = depth_range(camera, corners);
    let count = settings.cascades.max(1) as usize;
    let splits: Vec<f64> = (1..=count)
        .map(|i| {
            let t = i as f64 / count as f64;
            let log = if n > 0.0 { n * (f / n).powf(t) } else { f * t };
            CASCADE_LAMBDA * log + (1.0 - CASCADE_LAMBDA) * (n + (f - n) * t)
        })
        .collect();
    let right = perpendicular(direction);
    let up = right.cross(direction);
    let res = settings.resolution as f64;
    // How far towards the light the casters reach.
    let caster_near = corners
        .iter()
        .map(|c| c.dot(direction))
        .fold(f64::INFINITY, f64::min);
    // The sphere around everything drawn, its radius rounded up to a step of 2^(1/8):
    // a slice whose own sphere is larger takes it instead — it holds every point the
    // slice can shade with texels no larger, and it does not move with the camera, so
    // the cascade is not drawn again while the scene's box stays put.
    let scene_centre = (corners[0] + corners[7]) * 0.5;
    let scene_radius = step((corners[7] - corners[0]).length() * 0.5, true);
    let mut d0 = n;
    let views = splits
        .iter()
        .map(|&d1| {
            let slice = slice_corners(camera, aspect, d0, d1);
            d0 = d1;
            let centre = slice.iter().sum::<DVec3>() / 8.0;
            let radius = slice
                .iter()
                .map(|c| (*c - centre).length())
                .fold(0.0, f64::max)
                .max(1e-6);
            let (centre, radius) = if scene_radius <= radius {
                (scene_centre, scene_radius * grow)
            } else {
                (centre, radius * grow)
            };
            let texel = 2.0 * radius / res;
            // To the nearest whole texel: a scene centred on an axis (x = 0) stays clear
            // of a rounding boundary, so an ulp between two boxes moves nothing.
            let snap = |x: f64| (x / texel + 0.5).floor() * texel;
            let (cx, cy) = (snap(centre.dot(right)), snap(centre.dot(up)));
            // Both planes on whole texels (the near one on 16), like the centre.
            let z_far = ((centre.dot(direction) + radius) / texel).ceil() * texel;
            let quantum = 16.0 * texel;
            let z_near = ((caster_near.min(centre.dot(direction) - radius) - texel) / quantum)
                .floor()
                * quantum;
            let depth = (z_far - z_near).max(1e-9);
            // Rows: x = (p·right − cx)/r, y = (p·up − cy)/r, z = (z_far − p·dir)/depth.
            let view_projection = DMat4::from_cols(
                DVec4::new(right.x / radius, up.x / radius, -direction.x / depth, 0.0),
                DVec4::new(right.y / radius, up.y / radius, -direction.y / depth, 0.0),
                DVec4::new(right.z / radius, up.z / radius, -direction.z / depth, 0.0),
                DVec4::new(-cx / radius, -cy / radius, z_far / depth, 1.0),
            );
            ShadowMapView {
                view_projection,
                texel,
                perspective: false,
                origin: DVec3::ZERO,
                axis: direction,
            }
        })
        .collect();
    ShadowLayout {
        kind: ShadowLayoutKind::Cascades,
        views,
        splits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn camera(position: Vec3) -> Camera {
        Camera {
            position,
            target: position + Vec3::new(0.0, -0.5, -1.0),
            ..Camera::default()
        }
    }

    fn scene() -> Aabb {
        Aabb {
            min: Vec3::new(-5.0, 0.0, -5.0),
            max: Vec3::new(5.0, 2.0, 5.0),
        }
    }

    fn depth(view: &ShadowMapView, p: DVec3) -> f64 {
        let c = view.view_projection * p.extend(1.0);
        c.z / c.w
    }

    #[test]
    fn perspective_maps_are_reversed_z_and_see_their_cone() {
        let settings = ShadowSettings::default();
        let layout = ShadowLayout::fit(
            ShadowCaster::Spot {
                position: DVec3::new(0.0, 4.0, 0.0),
                direction: DVec3::NEG_Y,
                cutoff_degrees: 30.0,
            },
            &settings,
            &camera(Vec3::new(0.0, 3.0, 8.0)),
            1.0,
            &scene(),
        );
        assert_eq!(layout.kind, ShadowLayoutKind::Perspective);
        let v = &layout.views[0];
        assert!(depth(v, DVec3::new(0.0, 3.0, 0.0)) > depth(v, DVec3::new(0.0, 0.0, 0.0)));
        // The cone's edge at the floor lies inside the map, short of its border.
        let edge = DVec3::new(4.0 * 30f64.to_radians().tan(), 0.0, 0.0);
        let c = v.view_projection * edge.extend(1.0);
        let x = (c.x / c.w).abs().max((c.y / c.w).abs());
        assert!(x < 1.0 && x > 0.95, "{x}");
        assert!((v.texel_at(DVec3::ZERO) - 4.0 * v.texel).abs() < 1e-12);
    }

    #[test]
    fn cascades_cover_the_view_and_snap_to_texels() {
        let settings = ShadowSettings {
            cascades: 3,
            ..ShadowSettings::default()
        };
        let light = ShadowCaster::Directional {
            direction: DVec3::new(0.3, -1.0, 0.2).normalize(),
        };
        let fit = |x: f32| {
            ShadowLayout::fit(
                light,
                &settings,
                &camera(Vec3::new(x, 3.0, 8.0)),
                1.5,
                &scene(),
            )
        };
        let a = fit(0.0);
        assert_eq!(a.views.len(), 3);
        assert!(a.splits.windows(2).all(|w| w[0] < w[1]));
        // A world point keeps its texel position when the camera moves a little: the
        // maps move by whole texels only.
        let b = fit(0.013);
        let p = DVec3::new(0.4, 0.0, 0.3);
        // A camera that moves less than a texel keeps every matrix bit for bit.
        let c = fit(0.0001);
        assert_eq!(a.views, c.views, "a sub-texel move refitted the cascades");
        for (va, vb) in a.views.iter().zip(&b.views) {
            assert_eq!(va.texel, vb.texel);
            let res = settings.resolution as f64;
            let ta = (va.view_projection * p.extend(1.0)).truncate().truncate() * res / 2.0;
            let tb = (vb.view_projection * p.extend(1.0)).truncate().truncate() * res / 2.0;
            let shift = ta - tb;
            assert!(
                (shift - shift.round()).abs().max_element() < 1e-6,
                "moves by a fraction of a texel: {shift}"
            );
        }
        // Every scene point in front of the camera has a cascade; depth 1 faces the light.
        let eye = DVec3::new(0.0, 3.0, 8.0);
        let forward = DVec3::new(0.0, -0.5, -1.0).normalize();
        assert!(a.select(DVec3::new(4.0, 0.0, -4.0), eye, forward).is_some());
        let v = &a.views[0];
        let top = p + DVec3::Y;
        assert!(depth(v, top) > depth(v, p));
    }

    #[test]
    fn a_cascade_wider_than_the_scene_fits_the_scene_and_stays_put_under_an_orbit() {
        // The scene's box (10 × 2 × 10, radius √51 ≈ 7.14) seen from 9 away: the
        // far slice's sphere is wider, so that cascade is the scene's sphere — the same
        // matrix from anywhere on the orbit — while the near one follows the camera.
        let settings = ShadowSettings::default();
        let light = ShadowCaster::Directional {
            direction: DVec3::new(0.3, -1.0, 0.2).normalize(),
        };
        let orbit = |angle: f32| {
            let eye = Vec3::new(9.0 * angle.sin(), 4.0, 9.0 * angle.cos());
            let camera = Camera {
                position: eye,
                target: Vec3::ZERO,
                ..Camera::default()
            };
            ShadowLayout::fit(light, &settings, &camera, 1.5, &scene())
        };
        let (a, b) = (orbit(0.0), orbit(0.4));
        assert_eq!(
            a.views[1], b.views[1],
            "the far cascade moved with the camera"
        );
        assert_ne!(a.views[0], b.views[0]);
        let radius = step(51f64.sqrt(), true);
        assert!(a.views[1].texel * settings.resolution as f64 / 2.0 >= radius);
        // Every corner of the scene lies inside that map.
        for corner in box_corners(&scene()) {
            let c = a.views[1].view_projection * corner.extend(1.0);
            assert!(c.x.abs() < 1.0 && c.y.abs() < 1.0 && (0.0..=1.0).contains(&c.z));
        }
    }

    #[test]
    fn cube_faces_follow_the_largest_component() {
        assert_eq!(cube_face(DVec3::new(2.0, 1.0, -1.0)), 0);
        assert_eq!(cube_face(DVec3::new(0.0, -3.0, 1.0)), 3);
        assert_eq!(cube_face(DVec3::new(0.1, 0.2, -0.3)), 5);
        let layout = ShadowLayout::fit(
            ShadowCaster::Point {
                position: DVec3::new(0.0, 1.0, 0.0),
            },
            &ShadowSettings::default(),
            &camera(Vec3::new(0.0, 3.0, 8.0)),
            1.0,
            &scene(),
        );
        assert_eq!(layout.views.len(), 6);
        for (face, view) in layout.views.iter().enumerate() {
            let p = view.origin + view.axis * 2.0 + perpendicular(view.axis) * 1.9;
            assert_eq!(cube_face(p - view.origin), face);
            let c = view.view_projection * p.extend(1.0);
            assert!((c.x / c.w).abs() < 1.0 && (c.y / c.w).abs() < 1.0);
        }
    }
}
