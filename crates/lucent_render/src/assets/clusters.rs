//! Clusters of a mesh's triangles for back-face culling before the rasteriser.
//!
//! A cluster is a run of consecutive triangles (the mesh's own index order, so drawing
//! the clusters that are kept, in order, draws the kept triangles in the order the
//! mesh gives) whose normals lie in a narrow cone. Each keeps its cone (an axis and a
//! bound on `|n − axis|` for every unit normal `n`), the range of `axis · p` over its
//! corners, a bounding sphere, and its smallest triangle altitude.
//!
//! [`Cluster::side`] decides, for an eye in the mesh's own space, whether every
//! triangle of the cluster faces it or every one faces away — and says so only when the
//! rasteriser must agree: the GPU decides a triangle's facing from its snapped screen
//! corners, so a triangle seen almost edge-on may turn either way. A cluster is
//! decided only when each of its triangles' projected altitudes is at least
//! [`MIN_ALTITUDE_PX`] pixels, eight times the largest rounding a Vulkan rasteriser
//! (4 sub-pixel bits at least: corners move by at most 1/32 pixel on each axis) can
//! apply to a corner relative to the opposite edge. Everything else is `Either`, and
//! drawn: the test may keep what faces away, it never drops what the GPU would draw.
//!
//! Meshes with at most [`SUBSET_CLUSTERS`] clusters also get their **subsets**: for
//! every set of kept clusters, the concatenation of their triangles, appended to the
//! mesh's GPU streams after its own triangles. An opaque group then draws each set of
//! kept clusters that occurs as one instanced draw, and a blended run (its instances in
//! back-to-front order) draws the clusters any of its instances keeps, in the mesh's
//! order, so blending sees the same sequence of fragments as drawing everything.

use glam::{DVec3, Vec3};
use lucent_scene::Mesh;
use std::ops::Range;

/// Most triangles in one cluster.
pub(crate) const CLUSTER_TRIANGLES: usize = 64;

/// Widest normal cone a cluster may have, as a bound on `|n − axis|` (≈ 20°): a
/// narrower cone decides more clusters, a wider one makes fewer, larger clusters.
const MAX_CONE: f64 = 0.35;

/// The smallest projected triangle altitude, in pixels, at which a facing is trusted.
pub(crate) const MIN_ALTITUDE_PX: f32 = 0.25;

/// Meshes with at most this many clusters get their subsets (2^n − 2 of them).
pub(crate) const SUBSET_CLUSTERS: usize = 8;

/// At most this many triangles are appended for a mesh's subsets.
const SUBSET_TRIANGLES: usize = 1 << 14;

/// Which way every triangle of a cluster faces an eye.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Side {
    /// Every triangle faces the eye (counter-clockwise on screen), robustly.
    Front,
    /// Every triangle faces away, robustly.
    Back,
    /// Mixed, edge-on, or too small to trust.
    Either,
}

/// One run of triangles with a narrow normal cone (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Cluster {
    /// Its triangles, a range of the mesh's.
    pub triangles: Range<u32>,
    axis: Vec3,
    /// Bound on `|n − axis|` over its unit triangle normals.
    cone: f32,
    /// The same bound as an angle, radians (`2 asin(cone / 2)`).
    angle: f32,
    /// Smallest and largest `axis · p` over its corners.
    reach: (f32, f32),
    center: Vec3,
    radius: f32,
    /// Smallest altitude of its triangles (0 if one is degenerate: never decided).
    altitude: f32,
}

/// The eye a cluster is tested against, in the mesh's own space, with what turns
/// lengths there into pixels.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalEye {
    /// The eye's position (perspective), or the unit direction towards the camera
    /// (orthographic).
    pub at: Vec3,
    /// Whether `at` is a direction.
    pub orthographic: bool,
    /// Pixels per world unit at unit distance (perspective) or everywhere
    /// (orthographic).
    pub pixels: f32,
    /// `σ_max / σ_min` of the instance's linear part, at least (bounds how far the
    /// transform can bend angles and lengths).
    pub condition: f32,
    /// World length of a unit local length, at least.
    pub min_scale: f32,
    /// Perspective only, once [`LocalEye::for_mesh`] set it: what the distance of the
    /// eye from a flat cluster's plane times its smallest altitude must reach, from the
    /// whole mesh's bounding sphere (farther than any cluster's), so a flat cluster's
    /// test needs no square root; NaN otherwise.
    pub flat_need: f32,
    /// The near plane's distance in mesh units, at most (see [`WorldEye::near`]).
    pub near: f32,
}

impl LocalEye {
    /// This eye with [`LocalEye::flat_need`] set for `clusters`' mesh.
    pub fn for_mesh(mut self, clusters: &MeshClusters) -> Self {
        if !self.orthographic {
            let (center, radius) = clusters.sphere;
            let distance = (center - self.at).length();
            if distance - radius <= self.near {
                return self; // Near the near plane: each cluster tests it.
            }
            let far = distance + radius;
            // Rounded up: the product of a few f32 roundings.
            self.flat_need = MIN_ALTITUDE_PX * self.condition * self.condition * far * far
                / self.pixels
                * (1.0 + 1e-5);
        }
        self
    }
}

/// What an instance's world matrix does to facing: the inverse of its linear part and
/// its translation (to bring the eye into mesh space), and its bounds on stretching.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct InstanceFrame {
    inverse: glam::Mat3,
    translation: DVec3,
    /// The determinant is negative: the transform mirrors, so the GPU sees each
    /// triangle's winding reversed.
    pub mirrored: bool,
    condition: f32,
    min_scale: f32,
}

impl InstanceFrame {
    /// The frame of world matrix `m`, or `None` when it is singular or not affine.
    pub fn of(m: &glam::Mat4) -> Option<Self> {
        if m.row(3) != glam::Vec4::W {
            return None;
        }
        let linear = glam::Mat3::from_mat4(*m);
        let det = linear.determinant();
        let inverse = linear.inverse();
        if det == 0.0 || !det.is_finite() || !inverse.is_finite() {
            return None;
        }
        let (low, high) = singular_values(&linear.as_dmat3());
        if low <= 0.0 || !high.is_finite() {
            return None;
        }
        // Padded for the eigenvalues' rounding.
        Some(Self {
            inverse,
            translation: m.w_axis.truncate().as_dvec3(),
            mirrored: det < 0.0,
            condition: ((high / low) * (1.0 + 1e-4)).max(1.0) as f32,
            min_scale: (low * (1.0 - 1e-4)) as f32,
        })
    }

    /// The camera `eye` in this instance's mesh space.
    pub fn eye(&self, eye: &WorldEye) -> LocalEye {
        let at = if eye.orthographic {
            (self.inverse * eye.at.as_vec3()).normalize_or_zero()
        } else {
            // The difference in f64: far from the origin, eye and instance are both large.
            self.inverse * (eye.at - self.translation).as_vec3()
        };
        LocalEye {
            at,
            orthographic: eye.orthographic,
            pixels: eye.pixels,
            condition: self.condition,
            min_scale: self.min_scale,
            flat_need: f32::NAN,
            // A local distance beyond this is beyond `near` in the world.
            near: eye.near / self.min_scale * (1.0 + 1e-3),
        }
    }
}

/// The smallest and largest singular values of `a`: the square roots of the extreme
/// eigenvalues of the symmetric `aᵀa`, by the closed form for 3×3 symmetric matrices
/// (Smith 1961).
fn singular_values(a: &glam::DMat3) -> (f64, f64) {
    let m = a.transpose() * *a;
    let [[a00, a01, a02], [_, a11, a12], [_, _, a22]] = m.to_cols_array_2d();
    let off = a01 * a01 + a02 * a02 + a12 * a12;
    let (low, high) = if off <= 1e-30 * (a00 * a00 + a11 * a11 + a22 * a22) {
        let d = [a00, a11, a22];
        (
            d.iter().copied().fold(f64::INFINITY, f64::min),
            d.iter().copied().fold(0.0, f64::max),
        )
    } else {
        let q = (a00 + a11 + a22) / 3.0;
        let p =
            (((a00 - q).powi(2) + (a11 - q).powi(2) + (a22 - q).powi(2) + 2.0 * off) / 6.0).sqrt();
        let b = (m - glam::DMat3::from_diagonal(glam::DVec3::splat(q))) * (1.0 / p);
        let phi = (b.determinant() / 2.0).clamp(-1.0, 1.0).acos() / 3.0;
        let high = q + 2.0 * p * phi.cos();
        let low = q + 2.0 * p * (phi + 2.0 * std::f64::consts::FRAC_PI_3).cos();
        (low, high)
    };
    (low.max(0.0).sqrt(), high.max(0.0).sqrt())
}

/// A camera as the cluster test sees it, in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WorldEye {
    /// The eye (perspective), or the unit direction towards the camera (orthographic).
    pub at: DVec3,
    pub orthographic: bool,
    /// Pixels per world unit at unit distance (perspective) or everywhere
    /// (orthographic), the smaller of the two axes'.
    pub pixels: f32,
    /// The near plane's distance (perspective; 0 for orthographic): a triangle it cuts
    /// is clipped into pieces the altitude bound does not cover, so a cluster reaching
    /// it is never decided.
    pub near: f32,
}

impl Cluster {
    /// Which way the cluster faces `eye` (see the module docs for the bounds).
    pub fn side(&self, eye: &LocalEye) -> Side {
        let (back, front, need) = if eye.orthographic {
            // Lower bounds on sin φ, the angle between the view direction and each plane.
            let along = self.axis.dot(eye.at);
            let need = MIN_ALTITUDE_PX * eye.condition;
            (-along - self.cone, along - self.cone, need)
        } else {
            let to = self.center - eye.at;
            if self.cone == 0.0 {
                // Flat: the distances of the eye behind (or before) the plane bound
                // |n · (p − eye)| over the cluster, in local units.
                let along = self.axis.dot(eye.at);
                let back = self.reach.0 - along;
                let front = along - self.reach.1;
                if back <= 0.0 && front <= 0.0 {
                    return Side::Either; // The eye is in the cluster's slab.
                }
                if !eye.flat_need.is_nan() {
                    // back / far · altitude · pixels ≥ need (∝ far) without the root.
                    let reach = back.max(front) * self.altitude;
                    return match reach >= eye.flat_need {
                        false => Side::Either,
                        true if back > 0.0 => Side::Back,
                        true => Side::Front,
                    };
                }
                let distance = to.length();
                if distance - self.radius <= eye.near {
                    return Side::Either;
                }
                let far = distance + self.radius;
                let need = MIN_ALTITUDE_PX * eye.condition * eye.condition * far;
                (back / far, front / far, need)
            } else if let distance = to.length()
                && distance - self.radius > eye.near
            {
                let far = distance + self.radius;
                let need = MIN_ALTITUDE_PX * eye.condition * eye.condition * far;
                // A cone: every view ray from the eye to the cluster lies within
                // asin(r / L) of the centre's, every normal within the cone's angle of
                // the axis, so sin φ ≥ cos of their sum (above 0 only under 90°).
                // f32 `acos` and `asin` may each be ~6·10⁻⁴ rad off near ±1: padded.
                let spread = (self.radius / distance).asin() + self.angle + 2e-3;
                let towards = (self.axis.dot(to) / distance).clamp(-1.0, 1.0).acos();
                let bound = |angle: f32| {
                    let total = angle + spread;
                    if total < std::f32::consts::FRAC_PI_2 {
                        // Rounded down a little for the f32 trigonometry.
                        total.cos() - 1e-5
                    } else {
                        0.0
                    }
                };
                (bound(towards), bound(std::f32::consts::PI - towards), need)
            } else {
                return Side::Either;
            }
        };
        // Projected altitude ≥ altitude · sin φ · pixels (/ distance), in pixels.
        let scale = if eye.orthographic {
            self.altitude * eye.min_scale * eye.pixels
        } else {
            self.altitude * eye.pixels
        };
        let trusted = |sin: f32| sin > 0.0 && sin * scale >= need;
        if trusted(back) {
            Side::Back
        } else if trusted(front) {
            Side::Front
        } else {
            Side::Either
        }
    }

    /// Its number of triangles.
    pub fn len(&self) -> u32 {
        self.triangles.len() as u32
    }
}

/// A mesh's clusters and, for small meshes, its subsets (see the module docs).
#[derive(Debug, Default)]
pub(crate) struct MeshClusters {
    pub clusters: Vec<Cluster>,
    /// By mask of kept clusters: the range of the GPU streams' triangles that holds
    /// exactly those clusters' triangles in order. Empty without subsets.
    subsets: Vec<Range<u32>>,
    /// The mesh's triangles, then every subset's: the order of the GPU streams (moved
    /// into their layout when they are built).
    pub order: Vec<u32>,
    /// A sphere around every cluster's (centre, radius), for [`LocalEye::for_mesh`].
    sphere: (Vec3, f32),
}

impl MeshClusters {
    /// Splits `mesh`'s triangles into clusters and, when small enough, its subsets.
    pub fn build(mesh: &Mesh) -> Self {
        let p = mesh.positions();
        let corners: Vec<[DVec3; 3]> = mesh
            .indices()
            .chunks_exact(3)
            .map(|t| [0, 1, 2].map(|k| p[t[k] as usize].as_dvec3()))
            .collect();
        let normals: Vec<DVec3> = corners
            .iter()
            .map(|[a, b, c]| (*b - *a).cross(*c - *a).normalize_or_zero())
            .collect();
        let mut clusters = Vec::new();
        let mut start = 0;
        while start < corners.len() {
            let mut end = start + 1;
            let mut sum = normals[start];
            while end < corners.len() && end - start < CLUSTER_TRIANGLES {
                let next = sum + normals[end];
                if normals[end] == DVec3::ZERO || cone(&normals[start..=end], next) > MAX_CONE {
                    break;
                }
                sum = next;
                end += 1;
            }
            clusters.push(cluster(&corners, &normals, start..end, sum));
            start = end;
        }
        let triangles = corners.len() as u32;
        let mut order: Vec<u32> = (0..triangles).collect();
        let mut subsets = Vec::new();
        let n = clusters.len();
        if n > 1 && n <= SUBSET_CLUSTERS && (triangles as usize) << (n - 1) <= SUBSET_TRIANGLES {
            for mask in 0u32..1 << n {
                if mask == (1 << n) - 1 {
                    subsets.push(0..triangles);
                    continue;
                }
                let first = order.len() as u32;
                for (c, cluster) in clusters.iter().enumerate() {
                    if mask & (1 << c) != 0 {
                        order.extend(cluster.triangles.clone());
                    }
                }
                subsets.push(first..order.len() as u32);
            }
        }
        let (lo, hi) = p.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), q| (lo.min(*q), hi.max(*q)),
        );
        let center = (lo + hi) / 2.0;
        let radius = clusters
            .iter()
            .map(|c| (c.center - center).length() + c.radius)
            .fold(0.0f32, f32::max);
        Self {
            clusters,
            subsets,
            order,
            sphere: (center, radius * (1.0 + 1e-5)),
        }
    }

    /// The triangles of the GPU streams that draw the clusters in `mask` (bit `c`:
    /// cluster `c`), in order; `None` without subsets.
    pub fn subset(&self, mask: u32) -> Option<Range<u32>> {
        self.subsets.get(mask as usize).cloned()
    }

    /// Whether the mesh has subsets.
    pub fn has_subsets(&self) -> bool {
        !self.subsets.is_empty()
    }

    /// Every subset's range of [`MeshClusters::order`], by mask.
    pub fn subsets(&self) -> &[Range<u32>] {
        &self.subsets
    }
}

/// The bound on `|n − axis|` for `normals` around the direction of `sum`.
fn cone(normals: &[DVec3], sum: DVec3) -> f64 {
    let axis = sum.normalize_or_zero();
    if axis == DVec3::ZERO {
        return f64::INFINITY;
    }
    normals
        .iter()
        .map(|n| (*n - axis).length())
        .fold(0.0, f64::max)
}

/// The cluster of `range`, its axis along `sum`; every bound rounded outwards to f32.
fn cluster(corners: &[[DVec3; 3]], normals: &[DVec3], range: Range<usize>, sum: DVec3) -> Cluster {
    let tris = &corners[range.clone()];
    let axis = sum.normalize_or_zero();
    let mut altitude = f64::INFINITY;
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    let (mut near, mut far) = (f64::INFINITY, f64::NEG_INFINITY);
    for [a, b, c] in tris {
        let twice_area = (*b - *a).cross(*c - *a).length();
        let longest = (*b - *a)
            .length()
            .max((*c - *b).length())
            .max((*a - *c).length());
        altitude = altitude.min(if longest > 0.0 {
            twice_area / longest
        } else {
            0.0
        });
        for p in [a, b, c] {
            lo = lo.min(*p);
            hi = hi.max(*p);
            near = near.min(axis.dot(*p));
            far = far.max(axis.dot(*p));
        }
    }
    let center = (lo + hi) / 2.0;
    let radius = tris
        .iter()
        .flatten()
        .map(|p| (*p - center).length())
        .fold(0.0, f64::max);
    let cone = cone(&normals[range.clone()], sum);
    // A degenerate or flipped-by-rounding axis decides nothing.
    let altitude = if axis == DVec3::ZERO || !cone.is_finite() {
        0.0
    } else {
        altitude
    };
    let up = |x: f64| (x as f32).next_up_or(x);
    let down = |x: f64| (x as f32).next_down_or(x);
    Cluster {
        triangles: range.start as u32..range.end as u32,
        axis: axis.as_vec3(),
        // The axis is rounded to f32 too: widen the cone by that rounding.
        cone: up(cone + (axis.as_vec3().as_dvec3() - axis).length()),
        angle: up(2.0
            * ((cone + (axis.as_vec3().as_dvec3() - axis).length()) / 2.0)
                .min(1.0)
                .asin()
            + 1e-6),
        reach: (down(near - 1e-6 * near.abs()), up(far + 1e-6 * far.abs())),
        center: center.as_vec3(),
        radius: up(radius * (1.0 + 1e-6) + 1e-6 * center.length()),
        altitude: down(altitude * (1.0 - 1e-6)),
    }
}

/// f32 rounding outwards.
trait Outward {
    fn next_up_or(self, x: f64) -> f32;
    fn next_down_or(self, x: f64) -> f32;
}

impl Outward for f32 {
    fn next_up_or(self, x: f64) -> f32 {
        if (self as f64) < x {
            self.next_up()
        } else {
            self
        }
    }
    fn next_down_or(self, x: f64) -> f32 {
        if (self as f64) > x {
            self.next_down()
        } else {
            self
        }
    }
}

#[cfg(test)]
#[path = "clusters_tests.rs"]
mod tests;
