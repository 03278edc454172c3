//! The camera: where the eye is and how the world is projected.

use bevy_ecs::component::Component;
use glam::{Mat4, Vec3};
use serde::Deserialize;

/// How view space maps to clip space. Depth maps to [0, 1] (wgpu's convention),
/// reversed: 1 at the near plane, 0 at the far plane (see [`Camera::view`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Vertical field of view in degrees; the horizontal one follows from the aspect.
    Perspective {
        /// Full vertical field of view in degrees, in (0°, 180°).
        fov_y_degrees: f32,
        /// Distance from the eye to the near plane in world units, `> 0`.
        near: f32,
        /// Distance from the eye to the far plane in world units, `> near`; may be
        /// `f32::INFINITY` (glTF's infinite projection: depth 0 only at infinity).
        far: f32,
    },
    /// `height` world units fit the image vertically; the width follows from the aspect.
    Orthographic {
        /// Height of the view volume in world units, `> 0`.
        height: f32,
        /// Distance from the eye to the near plane in world units, `> 0`.
        near: f32,
        /// Distance from the eye to the far plane in world units, `> near`.
        far: f32,
    },
}

impl Default for Projection {
    fn default() -> Self {
        Projection::Perspective {
            fov_y_degrees: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

/// How a camera orders the transparent (blended: `AlphaMode::Blend`, `Premultiplied`,
/// `Add`, `Multiply`) entities it draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
pub enum TransparencyMode {
    /// Back to front by the view depth of each entity's world-space bounding-box centre,
    /// ties broken by entity, re-sorted whenever the camera or an entity moved (SPEC §4).
    #[default]
    SortedBackToFront,
    /// The lecture's "fudge": submission (spawn) order, depth writes off. For
    /// comparison only; order-dependent blending is then wrong where entities overlap.
    Unsorted,
    /// Every transparent triangle of the frame, across entities, back to front by the
    /// view depth of its centroid (ties by entity, then triangle index), re-sorted when
    /// the camera or a transparent entity moved. Exact where the centroid order agrees
    /// with the occlusion order (it need not: a long tilted triangle can sort behind a
    /// pane it covers), so it handles concave meshes the per-entity sort cannot, but not
    /// intersecting triangles; costs one draw per run of consecutive triangles.
    SortedTriangles,
    /// Depth peeling (Everitt 2001): `layers` depth-only passes each find the nearest
    /// transparent surface behind the previous one, per pixel; the layers are then
    /// blended back to front, farthest first, each with its fragments' own equations.
    /// Exact for up to `layers` layers per pixel (including intersecting and
    /// interlocking surfaces); farther layers are dropped, and `FrameStats` reports
    /// whether a frame had any. Costs `2 · layers + 1` passes over the transparent
    /// draws. `layers` lies in `1..=MAX_PEEL_LAYERS`.
    DepthPeeling {
        /// Layers peeled per pixel.
        layers: u32,
    },
    /// Weighted blended order-independent transparency (McGuire & Bavoil 2013): one
    /// pass accumulates `Σ w·α·c`, `Σ w·α` and `Π (1 − α)` per pixel, a full-screen
    /// pass composites `(Σ w·α·c / Σ w·α)·(1 − Π(1 − α)) + Π(1 − α)·dst`, with their
    /// depth weight `w(z, α) = α · max(10⁻², 3·10³ · (1 − d)³)` (eq. 10), `d` the
    /// conventional depth in [0, 1] (here `1 − d` is the reversed-Z value itself).
    /// Order independent and approximate (exact for one layer); `Blend` and
    /// `Premultiplied` materials only — `Add` and `Multiply`, order independent
    /// themselves, are blended after it as under `Unsorted`.
    WeightedBlended,
}

impl TransparencyMode {
    /// Whether the mode composites per pixel, independent of draw order (depth
    /// peeling, weighted blending), rather than drawing the transparent phase in a
    /// queued order (the sorting modes and `Unsorted`).
    pub fn is_order_independent(self) -> bool {
        matches!(
            self,
            TransparencyMode::DepthPeeling { .. } | TransparencyMode::WeightedBlended
        )
    }
}

/// Most layers [`TransparencyMode::DepthPeeling`] peels.
pub const MAX_PEEL_LAYERS: u32 = 16;

/// How the clamped colour is stored in the target (SPEC §1, §6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Deserialize)]
pub enum OutputEncoding {
    /// The clamped lighting result itself, `round(255 · I)` (the default).
    #[default]
    Linear,
    /// The sRGB transfer function applied to the clamped result as the last step (an
    /// `Rgba8UnormSrgb` target: blending happens on linear values, each write is
    /// encoded), for showing linear colours such as glTF's on an sRGB display.
    Srgb,
}

/// A camera looking from `position` at `target`, with `up` fixing the roll.
///
/// A scene renders through at least one camera (an error for none); several are drawn
/// as views in their `CameraViewport` order (SPEC §11). `position`, `target` and `up` are in the frame of the camera's entity, whose
/// `Transform` it requires (SPEC §6; [`Camera::placed`], [`Camera::at_entity`]).
#[derive(Component, Clone, Copy, Debug, PartialEq)]
#[require(crate::Transform)]
pub struct Camera {
    /// How view space maps to clip space (default: 45° perspective, near 0.1, far 100).
    pub projection: Projection,
    /// The eye, in the entity's frame (world space under an identity `Transform`).
    pub position: Vec3,
    /// The point looked at, in the entity's frame; must differ from `position`.
    pub target: Vec3,
    /// Up direction fixing the roll, in the entity's frame; need not be unit length, must not be
    /// parallel to `target − position`.
    pub up: Vec3,
    /// How the transparent entities are ordered (default: sorted back to front).
    pub transparency: TransparencyMode,
    /// How the colour is encoded in the target (default: linear).
    pub output: OutputEncoding,
    /// Samples per pixel on the GPU: 1 (the default: SPEC's pixel-centre contract) or
    /// 4 (multisampled: silhouette edges smoothed, interiors unchanged). Only with the
    /// sorting transparency modes (not `DepthPeeling` or `WeightedBlended`). The
    /// reference renderer always samples pixel centres.
    pub msaa: u32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            projection: Projection::default(),
            position: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            transparency: TransparencyMode::default(),
            output: OutputEncoding::Linear,
            msaa: 1,
        }
    }
}

/// Everything derived from a [`Camera`] for an image of a given aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// World to view space: right-handed, the camera at the origin looking down −Z.
    pub view: Mat4,
    /// View to clip space, reversed-Z: depth 1 at the near plane, 0 at the far plane.
    pub projection: Mat4,
    /// `projection · view`: world to clip space.
    pub view_projection: Mat4,
    /// `projection · view` for coordinates relative to the camera (`world − position`):
    /// the view's rotation without its translation. GPU renderers transform
    /// `world − position` with it, so a scene far from the origin keeps its precision.
    pub view_projection_relative: Mat4,
    /// The camera's world-space position (the eye).
    pub position: Vec3,
    /// Unit vector along which the camera looks.
    pub forward: Vec3,
    /// Whether the projection is orthographic (then `v̂ = −forward`, SPEC §2).
    pub orthographic: bool,
}

impl Camera {
    /// Matrices for an image `width / height = aspect`. Right-handed, depth in [0, 1],
    /// **reversed-Z**: depth 1 at the near plane and 0 at the far plane (SPEC §4's
    /// alternative), so a floating-point depth buffer keeps its precision far from the
    /// camera. Renderers test depth with `Greater` and clear it to 0.
    pub fn view(&self, aspect: f32) -> View {
        let view = Mat4::look_at_rh(self.position, self.target, self.up);
        let (projection, orthographic) = match self.projection {
            Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } => (
                if far == f32::INFINITY {
                    Mat4::perspective_infinite_reverse_rh(fov_y_degrees.to_radians(), aspect, near)
                } else {
                    Mat4::perspective_rh(fov_y_degrees.to_radians(), aspect, far, near)
                },
                false,
            ),
            Projection::Orthographic { height, near, far } => {
                let half_h = height * 0.5;
                let half_w = half_h * aspect;
                (
                    Mat4::orthographic_rh(-half_w, half_w, -half_h, half_h, far, near),
                    true,
                )
            }
        };
        View {
            view,
            projection,
            view_projection: projection * view,
            view_projection_relative: projection
                * Mat4::look_at_rh(Vec3::ZERO, self.target - self.position, self.up),
            position: self.position,
            forward: (self.target - self.position).normalize(),
            orthographic,
        }
    }
}

impl Camera {
    /// The ray through `pixel` of a `size` image (pixels, `(0, 0)` the top-left corner,
    /// `y` down; pass `(x + 0.5, y + 0.5)` for the centre of pixel `(x, y)`), as the
    /// renderers project: it starts on the near plane and runs away from the camera
    /// (along the view direction under an orthographic camera). `None` for an empty
    /// image or a camera that fails [`Camera::validate`]. The ray is in the frame the
    /// camera's values are in: for a camera whose entity has a non-identity transform
    /// (a parented camera) call it on `camera.placed(global_transform)` to get a world
    /// ray.
    pub fn ray_from_screen(&self, pixel: glam::Vec2, size: (u32, u32)) -> Option<crate::Ray> {
        if size.0 == 0 || size.1 == 0 || self.validate().is_err() || !pixel.is_finite() {
            return None;
        }
        let view = self.view(size.0 as f32 / size.1 as f32);
        let inverse = view.view_projection.inverse();
        let ndc = glam::Vec2::new(
            2.0 * pixel.x / size.0 as f32 - 1.0,
            1.0 - 2.0 * pixel.y / size.1 as f32,
        );
        // Reversed-Z: depth 1 is the near plane; 0.5 lies beyond it, inside the view
        // (also for an infinite far plane).
        let near = inverse.project_point3(ndc.extend(1.0));
        let beyond = inverse.project_point3(ndc.extend(0.5));
        crate::Ray::new(near, beyond - near)
    }

    /// Where `point` lands in a `size` image (pixels, `(0, 0)` the top-left corner, `y`
    /// down): the inverse of [`Camera::ray_from_screen`]. `None` when the point is
    /// behind the camera (or on its plane), for an empty image or an invalid camera.
    /// Points outside the view give coordinates outside the image.
    pub fn world_to_screen(&self, point: Vec3, size: (u32, u32)) -> Option<glam::Vec2> {
        if size.0 == 0 || size.1 == 0 || self.validate().is_err() {
            return None;
        }
        let view = self.view(size.0 as f32 / size.1 as f32);
        let clip = view.view_projection * point.extend(1.0);
        if clip.w <= 0.0 || !clip.is_finite() {
            return None;
        }
        let ndc = clip.truncate() / clip.w;
        Some(glam::Vec2::new(
            (ndc.x + 1.0) * 0.5 * size.0 as f32,
            (1.0 - ndc.y) * 0.5 * size.1 as f32,
        ))
    }
}

impl Camera {
    /// The camera turned about the axis through `target` along `up` by `degrees`
    /// (counter-clockwise seen from above): an orbit step. Distance to the target,
    /// height along `up` and the projection are kept.
    pub fn orbited(&self, degrees: f32) -> Camera {
        let axis = self.up.normalize_or_zero();
        if axis == Vec3::ZERO {
            return *self;
        }
        let rotation = glam::Quat::from_axis_angle(axis, degrees.to_radians());
        Camera {
            position: self.target + rotation * (self.position - self.target),
            ..*self
        }
    }

    /// Checks the camera can form a view: finite values, `near > 0`, `far > near` (an infinite perspective far allowed), a field
    /// of view in (0°, 180°), a positive orthographic height, `position ≠ target` and an
    /// `up` not parallel to the viewing direction. Returns the reason when it cannot.
    pub fn validate(&self) -> Result<(), &'static str> {
        let finite = self.position.is_finite() && self.target.is_finite() && self.up.is_finite();
        if !finite {
            return Err("camera position, target and up must be finite");
        }
        let (near, far) = match self.projection {
            Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            } => {
                if !(fov_y_degrees > 0.0 && fov_y_degrees < 180.0) {
                    return Err("fov_y_degrees must lie in (0, 180)");
                }
                // An infinite far plane is a different, valid matrix.
                (near, if far == f32::INFINITY { f32::MAX } else { far })
            }
            Projection::Orthographic { height, near, far } => {
                if !(height > 0.0 && height.is_finite()) {
                    return Err("orthographic height must be positive and finite");
                }
                (near, far)
            }
        };
        if !(near > 0.0 && far > near && far.is_finite()) {
            return Err("the camera needs 0 < near < far, both finite");
        }
        let forward = self.target - self.position;
        if forward.length_squared() <= f32::MIN_POSITIVE {
            return Err("camera position and target coincide");
        }
        if forward.cross(self.up).length_squared()
            <= 1e-12 * forward.length_squared() * self.up.length_squared().max(f32::MIN_POSITIVE)
        {
            return Err("camera up is zero or parallel to the viewing direction");
        }
        if let TransparencyMode::DepthPeeling { layers } = self.transparency
            && !(1..=MAX_PEEL_LAYERS).contains(&layers)
        {
            return Err("DepthPeeling layers must lie in 1..=16");
        }
        match self.msaa {
            1 => {}
            4 if !matches!(
                self.transparency,
                TransparencyMode::DepthPeeling { .. } | TransparencyMode::WeightedBlended
            ) => {}
            4 => return Err("msaa 4 works with the sorting transparency modes only"),
            _ => return Err("msaa must be 1 or 4"),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    fn perspective() -> Camera {
        Camera {
            projection: Projection::Perspective {
                fov_y_degrees: 90.0,
                near: 0.5,
                far: 100.0,
            },
            position: Vec3::new(0.0, 0.0, 10.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            ..Camera::default()
        }
    }

    #[test]
    fn rays_through_pixels_follow_the_field_of_view_by_hand() {
        let camera = perspective();
        // 90° vertically on a square image: the right edge's middle is 45° to the right.
        let centre = camera
            .ray_from_screen(Vec2::new(50.0, 50.0), (100, 100))
            .unwrap();
        assert!(centre.direction.abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(
            centre.origin.abs_diff_eq(Vec3::new(0.0, 0.0, 9.5), 1e-4),
            "on the near plane"
        );
        let right = camera
            .ray_from_screen(Vec2::new(100.0, 50.0), (100, 100))
            .unwrap();
        assert!(
            right
                .direction
                .abs_diff_eq(Vec3::new(1.0, 0.0, -1.0).normalize(), 1e-5)
        );
        let top = camera
            .ray_from_screen(Vec2::new(50.0, 0.0), (100, 100))
            .unwrap();
        assert!(
            top.direction
                .abs_diff_eq(Vec3::new(0.0, 1.0, -1.0).normalize(), 1e-5)
        );
        // Twice as wide: the right edge is atan(2) off the axis.
        let wide = camera
            .ray_from_screen(Vec2::new(200.0, 50.0), (200, 100))
            .unwrap();
        assert!(
            wide.direction
                .abs_diff_eq(Vec3::new(2.0, 0.0, -1.0).normalize(), 1e-5)
        );
        // And back: points along a ray land on its pixel.
        let pixel = Vec2::new(12.5, 81.5);
        let ray = camera.ray_from_screen(pixel, (100, 100)).unwrap();
        for t in [0.0, 3.0, 40.0] {
            let back = camera.world_to_screen(ray.at(t), (100, 100)).unwrap();
            assert!(back.abs_diff_eq(pixel, 1e-3), "{t}: {back}");
        }
        assert_eq!(
            camera.world_to_screen(Vec3::new(0.0, 0.0, 20.0), (100, 100)),
            None
        );
        assert_eq!(camera.ray_from_screen(pixel, (0, 100)), None);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_offset_by_hand() {
        let camera = Camera {
            projection: Projection::Orthographic {
                height: 4.0,
                near: 1.0,
                far: 50.0,
            },
            ..perspective()
        };
        // 4 units over 100 pixels: pixel (75, 25) is 1 unit right of and 1 above the axis.
        let ray = camera
            .ray_from_screen(Vec2::new(75.0, 25.0), (100, 100))
            .unwrap();
        assert!(ray.direction.abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(
            ray.origin.abs_diff_eq(Vec3::new(1.0, 1.0, 9.0), 1e-4),
            "{}",
            ray.origin
        );
        let back = camera
            .world_to_screen(Vec3::new(1.0, 1.0, 0.0), (100, 100))
            .unwrap();
        assert!(back.abs_diff_eq(Vec2::new(75.0, 25.0), 1e-3));
    }
}
