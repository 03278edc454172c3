//! Skinning and morph targets in `f64`: `lucent_scene::deform`'s maths, evaluated
//! independently of the GPU (joint world matrices composed up the `ChildOf` chain here,
//! not read from `GlobalTransform` or `SkinPose`).

use bevy_ecs::entity::Entity;
use bevy_ecs::world::World;
use glam::{DMat3, DMat4, DVec3};
use lucent_scene::{Mesh, MorphWeights, SkinnedMesh, Transform};

/// World-space positions and (unnormalised) normals of one entity's mesh.
pub(crate) struct Deformed {
    pub positions: Vec<DVec3>,
    pub normals: Vec<DVec3>,
    /// World-space tangents (xyz by the linear part, w times the sign of its
    /// determinant), if the mesh has tangents.
    pub tangents: Option<Vec<glam::DVec4>>,
    /// The pose in f32, for `lucent_scene::deform::deformed_bounds` (the sort key).
    pub pose: Option<lucent_scene::SkinPose>,
}

/// The cofactor matrix of `m` times the sign of its determinant: the direction of the
/// inverse transpose (see `lucent_scene::deform`).
pub fn normal_matrix(m: DMat3) -> DMat3 {
    let cof = DMat3::from_cols(
        m.y_axis.cross(m.z_axis),
        m.z_axis.cross(m.x_axis),
        m.x_axis.cross(m.y_axis),
    );
    if m.determinant() < 0.0 { -cof } else { cof }
}

/// Deforms `mesh` for `entity` (whose rigid world matrix is `model`).
pub(crate) fn deform(
    world: &World,
    entity: Entity,
    mesh: &Mesh,
    model: DMat4,
    world_matrix: impl Fn(Entity, &Transform) -> Result<DMat4, String>,
) -> Result<Deformed, String> {
    let skinned = world.get::<SkinnedMesh>(entity);
    let weights = world.get::<MorphWeights>(entity);
    // Joint matrices J_i = world(joint_i) · inverse_bind_i, composed in f64.
    let mut joints64: Vec<DMat4> = Vec::new();
    let pose = match skinned {
        Some(skin) => {
            let mut problem = (skin.joints.len() != skin.inverse_bind_matrices.len()).then(|| {
                format!(
                    "its skin has {} joints but {} inverse bind matrices",
                    skin.joints.len(),
                    skin.inverse_bind_matrices.len()
                )
            });
            for (i, (&joint, ibm)) in skin
                .joints
                .iter()
                .zip(skin.inverse_bind_matrices.iter())
                .enumerate()
            {
                let Some(local) = world.get::<Transform>(joint) else {
                    problem.get_or_insert(format!(
                        "joint {i} ({joint}) does not exist or has no Transform"
                    ));
                    break;
                };
                let w =
                    world_matrix(joint, local).map_err(|e| format!("joint {i} ({joint}): {e}"))?;
                joints64.push(w * ibm.as_dmat4());
            }
            // The f32 pose, for the checks and the bounds: each J_i rounded once.
            Some(lucent_scene::SkinPose {
                matrices: joints64.iter().map(|m| m.as_mat4()).collect(),
                problem,
            })
        }
        None => None,
    };
    if let Some(problem) =
        lucent_scene::deform::deform_problem(mesh, skinned.zip(pose.as_ref()), weights)
    {
        return Err(problem);
    }
    let morph = |v: usize| {
        let mut p = mesh.positions()[v].as_dvec3();
        let mut n = mesh.normals()[v].as_dvec3();
        if let Some(MorphWeights(w)) = weights {
            for (target, &wk) in mesh.morph_targets().iter().zip(w) {
                p += wk as f64 * target.positions()[v].as_dvec3();
                n += wk as f64 * target.normals()[v].as_dvec3();
            }
        }
        (p, n)
    };
    let count = mesh.positions().len();
    let mut positions = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    let mut tangents = mesh.tangents().map(|_| Vec::with_capacity(count));
    // A tangent moves with the surface (the linear part, not the normal matrix); a
    // mirroring transform flips the bitangent's handedness, so w takes its sign.
    let tangent = |l: DMat3, v: usize| {
        mesh.tangents().map(|t| {
            let t = t[v];
            let sign = if l.determinant() < 0.0 { -1.0 } else { 1.0 };
            (l * t.truncate().as_dvec3()).extend(t.w as f64 * sign)
        })
    };
    match (skinned, mesh.skin()) {
        (Some(_), Some(skin)) => {
            for v in 0..count {
                let (p, n) = morph(v);
                let mut s = DMat4::ZERO;
                for c in 0..4 {
                    let u = skin.weights()[v][c] as f64;
                    if u != 0.0 {
                        s += joints64[skin.joints()[v][c] as usize] * u;
                    }
                }
                positions.push(s.transform_point3(p));
                normals.push(normal_matrix(DMat3::from_mat4(s)) * n);
                if let (Some(out), Some(t)) = (&mut tangents, tangent(DMat3::from_mat4(s), v)) {
                    out.push(t);
                }
            }
        }
        _ => {
            let nm = DMat3::from_mat4(model).inverse().transpose();
            for v in 0..count {
                let (p, n) = morph(v);
                positions.push(model.transform_point3(p));
                normals.push(nm * n);
                if let (Some(out), Some(t)) = (&mut tangents, tangent(DMat3::from_mat4(model), v)) {
                    out.push(t);
                }
            }
        }
    }
    Ok(Deformed {
        positions,
        normals,
        tangents,
        pose,
    })
}
