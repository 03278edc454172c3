//! Skinning and morph targets: the per-vertex data a [`Mesh`] carries ([`MeshSkin`],
//! [`MorphTarget`]), the components an entity carries ([`SkinnedMesh`],
//! [`MorphWeights`], [`SkinPose`]), the system [`update_skins`] and the bounds of a
//! deformed mesh.
//!
//! The maths both renderers follow (glTF 2.0 §3.7.3, §3.7.2.2), for vertex `v` with
//! object-space position `p`, normal `n`, morph targets `(Δp_k, Δn_k)` weighted `w_k`,
//! joints `j_0..j_3` with weights `u_0..u_3` (summing to 1):
//!
//! ```text
//! p' = p + Σ_k w_k Δp_k                n' = n + Σ_k w_k Δn_k          (morph)
//! J_i = world(joint_i) · inverse_bind_i                              (per joint)
//! S   = Σ_c u_c J_{j_c}                                              (skin matrix)
//! world position = S · p'              world normal = cof(S₃ₓ₃) · n' · sign(det S₃ₓ₃)
//! ```
//!
//! `cof(S₃ₓ₃) · sign(det)` is the inverse transpose scaled by `|det|`: the direction of
//! the inverse transpose, which is all a normal needs (renderers normalise it). A
//! skinned entity's own transform is ignored (glTF: the joints place the mesh); a
//! morphed one without a skin is placed by its `GlobalTransform` as usual.

pub use crate::mesh::{DeformError, MeshSkin, MorphTarget, WEIGHT_SUM_TOLERANCE};
use crate::{Aabb, GlobalTransform, Mesh, MeshHandle, Meshes};
use bevy_ecs::prelude::*;
use glam::{Mat4, Vec3};
use std::sync::Arc;

/// Binds an entity's mesh to a skeleton: the joint entities (indexed by the mesh's
/// joint indices) and their inverse bind matrices (object space → each joint's space
/// at bind time). The entity's own transform is then ignored (see the module docs).
#[derive(Component, Clone, Debug, PartialEq)]
#[require(SkinPose)]
pub struct SkinnedMesh {
    /// The joints, in the order of the mesh's joint indices.
    pub joints: Vec<Entity>,
    /// One inverse bind matrix per joint.
    pub inverse_bind_matrices: Arc<[Mat4]>,
}

/// The morph target weights of an entity's mesh (one per target; glTF's default
/// weights unless animated). A morphed mesh without this component draws undeformed.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct MorphWeights(pub Vec<f32>);

/// The joint matrices `J_i = world(joint_i) · inverse_bind_i` of a [`SkinnedMesh`],
/// written by [`update_skins`] (inserted with it: a required component). Do not write
/// it yourself.
#[derive(Component, Clone, Debug, Default, PartialEq)]
pub struct SkinPose {
    /// One matrix per joint.
    pub matrices: Vec<Mat4>,
    /// Why the pose could not be computed (a joint without a `GlobalTransform`, a
    /// count mismatch); both renderers refuse to draw the entity while it is set.
    pub problem: Option<String>,
}

/// Recomputes the [`SkinPose`] of every skinned entity whose skin changed or one of
/// whose joints moved; run it after [`crate::propagate_transforms`] (`lucent_render`'s
/// frame does). A still skeleton costs one change check per joint.
pub fn update_skins(
    mut skins: Query<(Ref<SkinnedMesh>, &mut SkinPose)>,
    joints: Query<Ref<GlobalTransform>>,
) {
    for (skin, mut pose) in &mut skins {
        // A joint that vanished counts as moved: its pose then reports the problem.
        let moved = skin
            .joints
            .iter()
            .any(|&j| joints.get(j).map_or(true, |g| g.is_changed()));
        let fresh = pose.matrices.len() != skin.joints.len() && pose.problem.is_none();
        if !(skin.is_changed() || moved || fresh) {
            continue;
        }
        let next = skin_pose(&skin, |j| joints.get(j).ok().map(|g| g.0));
        pose.set_if_neq(next);
    }
}

/// The pose of `skin` with joint world matrices from `world_of`.
pub fn skin_pose(skin: &SkinnedMesh, world_of: impl Fn(Entity) -> Option<Mat4>) -> SkinPose {
    if skin.joints.len() != skin.inverse_bind_matrices.len() {
        return SkinPose {
            matrices: Vec::new(),
            problem: Some(format!(
                "its skin has {} joints but {} inverse bind matrices",
                skin.joints.len(),
                skin.inverse_bind_matrices.len()
            )),
        };
    }
    let mut matrices = Vec::with_capacity(skin.joints.len());
    for (i, (&joint, ibm)) in skin
        .joints
        .iter()
        .zip(skin.inverse_bind_matrices.iter())
        .enumerate()
    {
        let Some(world) = world_of(joint) else {
            return SkinPose {
                matrices: Vec::new(),
                problem: Some(format!(
                    "joint {i} ({joint}) does not exist or has no Transform"
                )),
            };
        };
        // The rule every world matrix follows (the reference applies it to joints too).
        if let Err(reason) = GlobalTransform(world).validate() {
            return SkinPose {
                matrices: Vec::new(),
                problem: Some(format!("joint {i} ({joint}): {reason}")),
            };
        }
        matrices.push(world * *ibm);
    }
    SkinPose {
        matrices,
        problem: None,
    }
}

/// Why an entity's deformation cannot be drawn, or `None`: the checks both renderers
/// make (a skin on a mesh without skinning data, too few joints, a pose problem, a
/// weight count that differs from the target count, a non-finite weight or joint
/// matrix).
pub fn deform_problem(
    mesh: &Mesh,
    skin: Option<(&SkinnedMesh, &SkinPose)>,
    weights: Option<&MorphWeights>,
) -> Option<String> {
    if let Some((skinned, pose)) = skin {
        let Some(data) = mesh.skin() else {
            return Some(format!(
                "it has a SkinnedMesh but mesh `{}` has no joints and weights",
                mesh.name()
            ));
        };
        if let Some(problem) = &pose.problem {
            return Some(problem.clone());
        }
        if skinned.joints.len() < data.joint_count() {
            return Some(format!(
                "mesh `{}` uses joint index {} but its skin has {} joints",
                mesh.name(),
                data.joint_count() - 1,
                skinned.joints.len()
            ));
        }
        if pose.matrices.len() != skinned.joints.len() {
            return Some("its skin pose has not been computed (run update_skins)".into());
        }
        if let Some(i) = pose.matrices.iter().position(|m| !m.is_finite()) {
            return Some(format!("joint matrix {i} is not finite"));
        }
    }
    if let Some(MorphWeights(w)) = weights {
        let targets = mesh.morph_targets().len();
        if w.len() != targets {
            return Some(format!(
                "{} morph weights for the {targets} morph targets of mesh `{}`",
                w.len(),
                mesh.name()
            ));
        }
        if let Some(i) = w.iter().position(|x| !x.is_finite()) {
            return Some(format!("morph weight {i} is not finite"));
        }
    }
    None
}

/// The range of `Σ_k w_k Δp_k` over all vertices: per target, the weight times the box
/// of its offsets (interval arithmetic, so a negative weight flips the box).
fn morph_extent(mesh: &Mesh, weights: Option<&MorphWeights>) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::ZERO, Vec3::ZERO);
    if let Some(MorphWeights(w)) = weights {
        for (target, &wk) in mesh.morph_targets().iter().zip(w) {
            let b = target.delta_bounds();
            let (a, c) = (b.min * wk, b.max * wk);
            lo += a.min(c);
            hi += a.max(c);
        }
    }
    (lo, hi)
}

/// A world-space box holding every vertex of `mesh` as deformed: under the joint
/// matrices of `pose` when skinned (the union of each joint's box of vertices under its
/// matrix: a skinned vertex is a convex combination of its joints' images), else under
/// `global`; grown by the morph offsets. Conservative, never smaller than the mesh.
pub fn deformed_bounds(
    mesh: &Mesh,
    global: &Mat4,
    pose: Option<&SkinPose>,
    weights: Option<&MorphWeights>,
) -> Aabb {
    let (lo, hi) = morph_extent(mesh, weights);
    let grow = |b: Aabb| Aabb {
        min: b.min + lo,
        max: b.max + hi,
    };
    if let (Some(skin), Some(pose)) = (mesh.skin(), pose)
        && pose.problem.is_none()
        && pose.matrices.len() >= skin.joint_count()
    {
        let mut out: Option<Aabb> = None;
        for (b, m) in skin.joint_bounds().iter().zip(&pose.matrices) {
            let Some(b) = b else { continue };
            let world = grow(*b).transformed(m);
            out = Some(match out {
                None => world,
                Some(o) => Aabb {
                    min: o.min.min(world.min),
                    max: o.max.max(world.max),
                },
            });
        }
        if let Some(out) = out {
            return out;
        }
    }
    grow(mesh.bounds()).transformed(global)
}

/// The world-space positions of `mesh`'s vertices under the module's maths in f32:
/// morphed by `weights` (one per target; the renderers refuse other counts, this
/// function pairs them up), then skinned by
/// `joint_matrices` (the `J_i`) when given and the mesh has skinning data, else placed
/// by `global`. What `lucent_gltf`'s summary bounds a posed model with.
pub fn deform_points(
    mesh: &Mesh,
    joint_matrices: Option<&[Mat4]>,
    weights: &[f32],
    global: &Mat4,
) -> Vec<Vec3> {
    let skin = mesh.skin().zip(joint_matrices);
    (0..mesh.positions().len())
        .map(|v| {
            let mut p = mesh.positions()[v];
            for (target, &w) in mesh.morph_targets().iter().zip(weights) {
                p += w * target.positions()[v];
            }
            match skin {
                Some((skin, matrices)) => {
                    let mut s = Mat4::ZERO;
                    for c in 0..4 {
                        let u = skin.weights()[v][c];
                        if let (true, Some(m)) =
                            (u != 0.0, matrices.get(skin.joints()[v][c] as usize))
                        {
                            s += *m * u;
                        }
                    }
                    s.transform_point3(p)
                }
                None => global.transform_point3(p),
            }
        })
        .collect()
}

/// The deformation of an entity as the bounds and renderers see it.
pub type Deformation<'a> = (Option<&'a SkinPose>, Option<&'a MorphWeights>);

/// [`deformed_bounds`] of the entity drawing `handle`, if the store has it.
pub fn entity_bounds(
    meshes: &Meshes,
    handle: MeshHandle,
    global: &GlobalTransform,
    (pose, weights): Deformation<'_>,
) -> Option<Aabb> {
    let mesh = meshes.get(handle)?;
    Some(if mesh.is_deformable() {
        deformed_bounds(mesh, &global.0, pose, weights)
    } else {
        mesh.bounds().transformed(&global.0)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    /// A triangle (0,0,0), (2,0,0), (1,1,0): vertex 0 on joint 0, vertex 1 on joint 1,
    /// vertex 2 half on each; one morph target moving them by (0,0,1), (0,0,−2),
    /// (½,0,0).
    fn triangle() -> Mesh {
        let positions = vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        Mesh::new("t", positions, vec![Vec3::Z; 3], vec![0, 1, 2])
            .unwrap()
            .with_skin(
                vec![[0, 0, 0, 0], [1, 0, 0, 0], [0, 1, 0, 0]],
                vec![
                    [1.0, 0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0, 0.0],
                    [0.5, 0.5, 0.0, 0.0],
                ],
            )
            .unwrap()
            .with_morph_targets(vec![(
                vec![Vec3::Z, Vec3::new(0.0, 0.0, -2.0), Vec3::new(0.5, 0.0, 0.0)],
                None,
            )])
            .unwrap()
    }

    fn assert_box(got: Aabb, min: Vec3, max: Vec3) {
        assert!(
            (got.min - min).abs().max_element() < 1e-6
                && (got.max - max).abs().max_element() < 1e-6,
            "{got:?}, worked by hand: {min} … {max}"
        );
    }

    /// The posed bounds the sort key and culling use, worked by hand for a pose and a
    /// negative morph weight: joint 0's vertex box [(0,0), (1,1)] moved up by 3, joint
    /// 1's box [(1,0), (2,1)] turned 90° about Z to x ∈ [−1, 0], y ∈ [1, 2], each first
    /// grown by the weighted offsets.
    #[test]
    fn posed_bounds_are_each_joints_grown_box_under_its_matrix() {
        let mesh = triangle();
        let pose = SkinPose {
            matrices: vec![
                Mat4::from_translation(Vec3::new(0.0, 3.0, 0.0)),
                Mat4::from_quat(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)),
            ],
            problem: None,
        };
        let global = Mat4::from_scale(Vec3::splat(2.0));
        // No morph weights: the union of the two moved boxes (the entity's own transform
        // is ignored for a skinned mesh).
        let bounds = deformed_bounds(&mesh, &global, Some(&pose), None);
        assert_box(bounds, Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, 4.0, 0.0));
        // Weight −½: the offsets' box [(0,0,−2), (½,0,1)] times −½ is
        // [(−¼,0,−½), (0,0,1)], added to each joint's box before its matrix.
        let weights = MorphWeights(vec![-0.5]);
        let bounds = deformed_bounds(&mesh, &global, Some(&pose), Some(&weights));
        assert_box(
            bounds,
            Vec3::new(-1.0, 0.75, -0.5),
            Vec3::new(1.0, 4.0, 1.0),
        );
        // Every vertex as deformed lies inside: (0, 3, −½), (0, 2, 1), and vertex 2,
        // ½·(¾, 4, 0) + ½·(−1, ¾, 0).
        let points = [
            Vec3::new(0.0, 3.0, -0.5),
            Vec3::new(0.0, 2.0, 1.0),
            Vec3::new(-0.125, 2.375, 0.0),
        ];
        for p in points {
            assert!(
                p.cmpge(bounds.min).all() && p.cmple(bounds.max).all(),
                "{p}"
            );
        }
        // Unskinned, only morphed: the mesh's box [(0,0,0), (2,1,0)] grown the same way,
        // then under the entity's transform (scale 2).
        let bounds = deformed_bounds(&mesh, &global, None, Some(&weights));
        assert_box(bounds, Vec3::new(-0.5, 0.0, -1.0), Vec3::new(4.0, 2.0, 2.0));
    }
}
