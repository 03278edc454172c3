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

use crate::{GlobalTransform, Mesh, MeshHandle, Meshes, mesh::Aabb};
use bevy_ecs::prelude::*;
use glam::{Mat4, Vec3};
use std::sync::Arc;

/// How far the four weights of a vertex may sum from 1 before [`Mesh::with_skin`]
/// refuses them (glTF asks for sums "as close as reasonably possible to 1"; 8-bit
/// normalised weights can miss by a few 1/255). Accepted weights are divided by their
/// sum, so both renderers use weights that sum to 1.
pub const WEIGHT_SUM_TOLERANCE: f32 = 0.02;

/// Per-vertex skinning data of a mesh: four joint indices and four weights per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSkin {
    joints: Vec<[u16; 4]>,
    weights: Vec<[f32; 4]>,
    joint_count: usize,
    joint_bounds: Vec<Option<Aabb>>,
}

impl MeshSkin {
    /// Joint indices (into the entity's [`SkinnedMesh::joints`]), four per vertex; an
    /// index whose weight is 0 is stored as 0.
    pub fn joints(&self) -> &[[u16; 4]] {
        &self.joints
    }
    /// Weights, four per vertex, each ≥ 0, summing to 1.
    pub fn weights(&self) -> &[[f32; 4]] {
        &self.weights
    }
    /// One more than the largest joint index with a non-zero weight: the fewest joints
    /// a [`SkinnedMesh`] drawing this mesh must have.
    pub fn joint_count(&self) -> usize {
        self.joint_count
    }
    /// Per joint index: the object-space box of the vertices it moves (`None` for a
    /// joint that moves none).
    pub fn joint_bounds(&self) -> &[Option<Aabb>] {
        &self.joint_bounds
    }
}

/// One morph target: a position and a normal offset per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphTarget {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    delta_bounds: Aabb,
}

impl MorphTarget {
    /// Position offsets, one per vertex.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Normal offsets, one per vertex (zeros when the target has none).
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    /// The box of the position offsets.
    pub fn delta_bounds(&self) -> Aabb {
        self.delta_bounds
    }
}

/// Why skinning or morph data cannot be attached to a mesh.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum DeformError {
    /// The count of an attribute differs from the vertex count.
    #[error("mesh `{mesh}`: {count} {what} for {vertices} vertices")]
    Count {
        /// Name of the mesh.
        mesh: String,
        /// Which attribute.
        what: &'static str,
        /// Values given.
        count: usize,
        /// Vertices of the mesh.
        vertices: usize,
    },
    /// A vertex's weights are negative, not finite, or do not sum to 1.
    #[error(
        "mesh `{mesh}`: the joint weights of vertex {at} are {weights:?} (sum {sum}); \
         each must be ≥ 0 and finite and they must sum to 1 within {WEIGHT_SUM_TOLERANCE}"
    )]
    Weights {
        /// Name of the mesh.
        mesh: String,
        /// Index of the vertex.
        at: usize,
        /// Its weights.
        weights: [f32; 4],
        /// Their sum.
        sum: f32,
    },
    /// A morph target's offset is NaN or infinite.
    #[error("mesh `{mesh}`: morph target {target}: {what} offset {at} is not finite")]
    NotFinite {
        /// Name of the mesh.
        mesh: String,
        /// Index of the target.
        target: usize,
        /// `position` or `normal`.
        what: &'static str,
        /// Index of the vertex.
        at: usize,
    },
}

impl Mesh {
    /// Adds skinning data: four joint indices and four weights per vertex (glTF's
    /// `JOINTS_0` / `WEIGHTS_0`). Weights must be finite, ≥ 0 and sum to 1 within
    /// [`WEIGHT_SUM_TOLERANCE`]; they are stored divided by their sum.
    pub fn with_skin(
        mut self,
        joints: Vec<[u16; 4]>,
        weights: Vec<[f32; 4]>,
    ) -> Result<Self, DeformError> {
        let vertices = self.positions().len();
        for (what, count) in [("joint sets", joints.len()), ("weight sets", weights.len())] {
            if count != vertices {
                return Err(DeformError::Count {
                    mesh: self.name().to_owned(),
                    what,
                    count,
                    vertices,
                });
            }
        }
        let mut joints = joints;
        let mut weights = weights;
        let mut joint_bounds: Vec<Option<Aabb>> = Vec::new();
        for (at, (j, w)) in joints.iter_mut().zip(weights.iter_mut()).enumerate() {
            let sum: f32 = w.iter().sum();
            let bad = w.iter().any(|x| !x.is_finite() || *x < 0.0)
                || (sum - 1.0).abs() > WEIGHT_SUM_TOLERANCE;
            if bad {
                return Err(DeformError::Weights {
                    mesh: self.name().to_owned(),
                    at,
                    weights: *w,
                    sum,
                });
            }
            for c in 0..4 {
                w[c] /= sum;
                if w[c] == 0.0 {
                    j[c] = 0;
                    continue;
                }
                let joint = j[c] as usize;
                if joint >= joint_bounds.len() {
                    joint_bounds.resize(joint + 1, None);
                }
                let p = self.positions()[at];
                let b = joint_bounds[joint].get_or_insert(Aabb { min: p, max: p });
                b.min = b.min.min(p);
                b.max = b.max.max(p);
            }
        }
        self.skin = Some(Arc::new(MeshSkin {
            joints,
            weights,
            joint_count: joint_bounds.len(),
            joint_bounds,
        }));
        Ok(self)
    }

    /// Adds morph targets: per target, one position offset per vertex and optionally
    /// one normal offset per vertex (glTF's `POSITION` / `NORMAL` targets).
    pub fn with_morph_targets(
        mut self,
        targets: Vec<(Vec<Vec3>, Option<Vec<Vec3>>)>,
    ) -> Result<Self, DeformError> {
        let vertices = self.positions().len();
        let mut out = Vec::with_capacity(targets.len());
        for (target, (positions, normals)) in targets.into_iter().enumerate() {
            let normals = normals.unwrap_or_else(|| vec![Vec3::ZERO; vertices]);
            for (what, values) in [("position", &positions), ("normal", &normals)] {
                if values.len() != vertices {
                    return Err(DeformError::Count {
                        mesh: self.name().to_owned(),
                        what: if what == "position" {
                            "morph position offsets"
                        } else {
                            "morph normal offsets"
                        },
                        count: values.len(),
                        vertices,
                    });
                }
                if let Some(at) = values.iter().position(|v| !v.is_finite()) {
                    return Err(DeformError::NotFinite {
                        mesh: self.name().to_owned(),
                        target,
                        what,
                        at,
                    });
                }
            }
            out.push(MorphTarget {
                delta_bounds: Aabb::from_points(&positions),
                positions,
                normals,
            });
        }
        self.morph_targets = Arc::new(out);
        Ok(self)
    }

    /// The skinning data, if the mesh has any.
    pub fn skin(&self) -> Option<&MeshSkin> {
        self.skin.as_deref()
    }

    /// The morph targets (empty for most meshes).
    pub fn morph_targets(&self) -> &[MorphTarget] {
        &self.morph_targets
    }

    /// Whether the mesh has skinning data or morph targets.
    pub fn is_deformable(&self) -> bool {
        self.skin.is_some() || !self.morph_targets.is_empty()
    }
}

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
