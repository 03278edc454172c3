//! The second texture-coordinate set and tangents of a [`Mesh`], and MikkTSpace tangent
//! generation (the glTF rule for a normal-mapped mesh without `TANGENT`).

use crate::mesh::{Mesh, MeshError};
use glam::{Vec2, Vec4};
use std::collections::HashMap;
use std::sync::Arc;

impl Mesh {
    /// Adds the second texture-coordinate set (glTF's `TEXCOORD_1`), one per vertex.
    pub fn with_uvs1(mut self, uvs: Vec<Vec2>) -> Result<Self, MeshError> {
        self.check_count("texture coordinates (set 1)", uvs.len())?;
        if let Some(at) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(MeshError::NotFinite {
                mesh: self.name().to_owned(),
                what: "texture coordinate (set 1)",
                at,
            });
        }
        self.uvs1 = Some(uvs);
        Ok(self)
    }

    /// The second texture-coordinate set, if the mesh has one.
    pub fn uvs1(&self) -> Option<&[Vec2]> {
        self.uvs1.as_deref()
    }

    /// The texture-coordinate set `set` (0 or 1), if the mesh has it.
    pub fn uv_set(&self, set: u8) -> Option<&[Vec2]> {
        match set {
            0 => self.uvs(),
            1 => self.uvs1(),
            _ => None,
        }
    }

    /// Adds one tangent per vertex (glTF's `TANGENT`): xyz the direction of increasing
    /// `u` in object space (finite, non-zero; renderers normalise it), w = ±1 the sign
    /// of the bitangent `b = w · (n × t)`, which points along decreasing `v` (up the
    /// image: the green axis of a glTF normal map).
    pub fn with_tangents(mut self, tangents: Vec<Vec4>) -> Result<Self, MeshError> {
        self.check_count("tangents", tangents.len())?;
        let bad =
            |t: &Vec4| !t.is_finite() || t.truncate().length_squared() == 0.0 || t.w.abs() != 1.0;
        if let Some(at) = tangents.iter().position(bad) {
            return Err(MeshError::Tangent {
                mesh: self.name().to_owned(),
                at,
                value: tangents[at].to_array(),
            });
        }
        self.tangents = Some(tangents);
        Ok(self)
    }

    /// The tangents, if the mesh has them.
    pub fn tangents(&self) -> Option<&[Vec4]> {
        self.tangents.as_deref()
    }

    /// The mesh with MikkTSpace tangents (`bevy_mikktspace`, which matches the reference
    /// implementation glTF names) computed from its positions, normals and texture
    /// coordinate set `set`, seen as `(u, 1 − v)`: glTF's `v` runs down the image while
    /// its normal maps have their green axis up it, so the bitangent `b = w · (n × t)`
    /// points along decreasing `v`, as glTF's `TANGENT` does. MikkTSpace gives each corner of each triangle its own
    /// tangent; where the corners sharing a vertex disagree (a UV seam, a mirrored
    /// half), the vertex is split, every attribute (skin and morph targets too) copied,
    /// so the tangents are exactly MikkTSpace's. A corner MikkTSpace leaves without a
    /// tangent (a degenerate triangle with no neighbour) gets `(1, 0, 0, 1)`.
    pub fn with_generated_tangents(self, set: u8) -> Result<Self, MeshError> {
        let Some(uvs) = self.uv_set(set) else {
            return Err(MeshError::NoUvsForTangents {
                mesh: self.name().to_owned(),
                set,
            });
        };
        let mut geometry = Corners {
            mesh: &self,
            uvs,
            tangents: vec![Vec4::new(1.0, 0.0, 0.0, 1.0); self.indices().len()],
        };
        // The error type has no variants: generation cannot fail.
        let _ = bevy_mikktspace::generate_tangents(&mut geometry);
        let corner_tangents = geometry.tangents;
        // Weld corners of one vertex with bit-identical tangents; split the rest.
        let mut source: Vec<u32> = Vec::with_capacity(self.positions().len());
        let mut tangents: Vec<Vec4> = Vec::with_capacity(self.positions().len());
        let mut welded: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
        let indices: Vec<u32> = self
            .indices()
            .iter()
            .zip(&corner_tangents)
            .map(|(&v, t)| {
                let t = if t.is_finite() && t.truncate().length_squared() > 0.0 {
                    Vec4::new(t.x, t.y, t.z, if t.w < 0.0 { -1.0 } else { 1.0 })
                } else {
                    Vec4::new(1.0, 0.0, 0.0, 1.0)
                };
                *welded
                    .entry((v, t.to_array().map(f32::to_bits)))
                    .or_insert_with(|| {
                        source.push(v);
                        tangents.push(t);
                        source.len() as u32 - 1
                    })
            })
            .collect();
        let mut mesh = self.remapped(&source, indices);
        mesh.tangents = Some(tangents);
        Ok(mesh)
    }

    /// A copy whose vertex `i` is this mesh's vertex `source[i]` (every attribute), with
    /// `indices` into the new vertices. Unused vertices of this mesh are dropped.
    fn remapped(&self, source: &[u32], indices: Vec<u32>) -> Mesh {
        fn pick<T: Copy>(values: &[T], source: &[u32]) -> Vec<T> {
            source.iter().map(|&i| values[i as usize]).collect()
        }
        let mut mesh = self.clone();
        mesh.positions = pick(self.positions(), source);
        mesh.normals = pick(self.normals(), source);
        mesh.indices = indices;
        mesh.uvs = self.uvs.as_deref().map(|v| pick(v, source));
        mesh.uvs1 = self.uvs1.as_deref().map(|v| pick(v, source));
        mesh.tangents = self.tangents.as_deref().map(|v| pick(v, source));
        mesh.colors = self.colors.as_deref().map(|v| pick(v, source));
        mesh.alphas = self.alphas.as_deref().map(|v| pick(v, source));
        if let Some(skin) = &self.skin {
            let mut skin = (**skin).clone();
            skin.joints = pick(&skin.joints, source);
            skin.weights = pick(&skin.weights, source);
            mesh.skin = Some(Arc::new(skin));
        }
        if !self.morph_targets.is_empty() {
            let targets = self
                .morph_targets
                .iter()
                .map(|t| {
                    let mut t = t.clone();
                    t.positions = pick(&t.positions, source);
                    t.normals = pick(&t.normals, source);
                    t
                })
                .collect();
            mesh.morph_targets = Arc::new(targets);
        }
        mesh
    }
}

/// MikkTSpace's view of a mesh: faces are triangles, tangents are written per corner.
struct Corners<'a> {
    mesh: &'a Mesh,
    uvs: &'a [Vec2],
    tangents: Vec<Vec4>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices()[3 * face + vert] as usize
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices().len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions()[self.vertex(face, vert)].to_array()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals()[self.vertex(face, vert)].to_array()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // glTF's v runs down the image; its normal maps (and TANGENT's w) are authored
        // with the bitangent up the image, OpenGL's orientation: hand MikkTSpace that.
        let uv = self.uvs[self.vertex(face, vert)];
        [uv.x, 1.0 - uv.y]
    }
    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let Some(t) = tangent_space {
            self.tangents[3 * face + vert] = Vec4::from_array(t.tangent_encoded());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A unit quad in the XY plane facing +Z, `u` along +X and `v` along −Y (glTF's
    /// top-left origin), optionally with its right half's `u` mirrored.
    fn quad(mirrored: bool) -> Mesh {
        let positions = vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        let u_right = if mirrored { 0.0 } else { 1.0 };
        let uvs = vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 1.0),
            Vec2::new(u_right, 1.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(0.5, 0.0),
            Vec2::new(u_right, 0.0),
        ];
        Mesh::new(
            "quad",
            positions,
            vec![Vec3::Z; 6],
            vec![0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4],
        )
        .unwrap()
        .with_uvs(uvs)
        .unwrap()
    }

    #[test]
    fn a_flat_quad_gets_the_u_direction_and_a_right_handed_sign() {
        let mesh = quad(false).with_generated_tangents(0).unwrap();
        // No seam: no vertex is split.
        assert_eq!(mesh.positions().len(), 6);
        for t in mesh.tangents().unwrap() {
            assert!(t.truncate().abs_diff_eq(Vec3::X, 1e-5), "{t}");
            // b = w (n × t) = w (Z × X) = w Y must point up the image (decreasing v),
            // which is +Y: glTF's convention (TANGENT of NormalTangentMirrorTest).
            assert_eq!(t.w, 1.0, "{t}");
        }
    }

    #[test]
    fn mirrored_uvs_split_the_seam_and_flip_the_tangent() {
        let mesh = quad(true).with_generated_tangents(0).unwrap();
        // The two vertices on the mirror line (x = 0) are split: one copy per half.
        assert_eq!(mesh.positions().len(), 8);
        for (i, &v) in mesh.indices().iter().enumerate() {
            let t = mesh.tangents().unwrap()[v as usize];
            let right_half = i >= 6;
            let expected = if right_half { -Vec3::X } else { Vec3::X };
            assert!(t.truncate().abs_diff_eq(expected, 1e-5), "corner {i}: {t}");
        }
    }

    #[test]
    fn tangents_are_checked_and_need_the_uv_set() {
        let mesh = quad(false);
        assert!(matches!(
            mesh.clone().with_generated_tangents(1),
            Err(MeshError::NoUvsForTangents { set: 1, .. })
        ));
        let bad = vec![Vec4::new(1.0, 0.0, 0.0, 0.5); 6];
        assert!(matches!(
            mesh.clone().with_tangents(bad),
            Err(MeshError::Tangent { at: 0, .. })
        ));
        assert!(mesh.with_uvs1(vec![Vec2::ZERO; 5]).is_err());
    }
}
