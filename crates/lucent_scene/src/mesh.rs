//! Triangle meshes and the store that shares them between entities.

use crate::aabb::Aabb;
use glam::{Vec2, Vec3, Vec4};
use std::sync::Arc;
use thiserror::Error;

/// A mesh could not be built from the data given.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum MeshError {
    /// The number of normals differs from the number of positions.
    #[error("mesh `{mesh}`: {positions} positions but {normals} normals")]
    LengthMismatch {
        /// Name of the mesh.
        mesh: String,
        /// Number of positions given.
        positions: usize,
        /// Number of normals given.
        normals: usize,
    },
    /// The index count is not a multiple of 3.
    #[error("mesh `{mesh}`: the index count {count} is not a multiple of 3")]
    NotTriangles {
        /// Name of the mesh.
        mesh: String,
        /// Number of indices given.
        count: usize,
    },
    /// An index refers to a vertex that does not exist.
    #[error(
        "mesh `{mesh}`: index {index} at position {at} is out of range for {vertices} vertices"
    )]
    IndexOutOfRange {
        /// Name of the mesh.
        mesh: String,
        /// The offending index.
        index: u32,
        /// Its position in the index list.
        at: usize,
        /// Number of vertices in the mesh.
        vertices: usize,
    },
    /// A position, normal or texture coordinate is NaN or infinite.
    #[error("mesh `{mesh}`: {what} {at} is not finite")]
    NotFinite {
        /// Name of the mesh.
        mesh: String,
        /// Which attribute: `position`, `normal` or `texture coordinate`.
        what: &'static str,
        /// Index of the vertex it belongs to.
        at: usize,
    },
    /// The index list is empty.
    #[error("mesh `{mesh}`: has no triangles")]
    Empty {
        /// Name of the mesh.
        mesh: String,
    },
    /// A primitive was asked for with a parameter out of its range (a size that is not
    /// positive and finite, too few or too many divisions).
    #[error("mesh `{mesh}`: {reason}")]
    BadParameter {
        /// Name of the mesh.
        mesh: String,
        /// Which parameter is wrong, and why.
        reason: String,
    },
    /// An optional per-vertex attribute does not have exactly one value per vertex.
    #[error("mesh `{mesh}`: {count} {what} for {vertices} vertices")]
    AttributeCount {
        /// Name of the mesh.
        mesh: String,
        /// Which attribute: `texture coordinates` or `colours`.
        what: &'static str,
        /// Number of values given.
        count: usize,
        /// Number of vertices in the mesh.
        vertices: usize,
    },
    /// A tangent is not finite, has a zero direction, or its `w` is not ±1.
    #[error("mesh `{mesh}`: tangent {at} is {value:?}; xyz must be finite and non-zero, w ±1")]
    Tangent {
        /// Name of the mesh.
        mesh: String,
        /// Index of the vertex.
        at: usize,
        /// The tangent.
        value: [f32; 4],
    },
    /// Tangents were asked to be generated from a texture-coordinate set the mesh lacks.
    #[error("mesh `{mesh}`: cannot generate tangents without texture coordinate set {set}")]
    NoUvsForTangents {
        /// Name of the mesh.
        mesh: String,
        /// The set asked for.
        set: u8,
    },
    /// A vertex colour is not finite or has a component outside [0, 1].
    #[error("mesh `{mesh}`: colour {at} is {value:?}; components must lie in [0, 1]")]
    ColorRange {
        /// Name of the mesh.
        mesh: String,
        /// Index of the vertex.
        at: usize,
        /// The offending RGB colour.
        value: [f32; 3],
    },
}

/// Indexed triangles with one normal per vertex. Counter-clockwise triangles (seen from
/// outside) are front faces.
///
/// A `Mesh` is validated on construction ([`Mesh::new`]): every index is in range,
/// there is one normal per position, every value is finite. Normals are stored as given
/// (renderers normalise after transforming); a zero normal shades with ambient only.
///
/// Optional per-vertex attributes: texture coordinates ([`Mesh::with_uvs`]; `(0, 0)` is
/// the top-left of the image, `u` right, `v` down, repeating outside [0, 1]) and colours
/// ([`Mesh::with_colors`], RGB in [0, 1], modulating `ρ_a` and `ρ_d`) with an optional
/// alpha ([`Mesh::with_alphas`], in [0, 1], multiplying the material's alpha: SPEC §6;
/// flat shading takes the first vertex's, the others interpolate it), and the skinning
/// data and morph targets of [`Mesh::with_skin`] and [`Mesh::with_morph_targets`]
/// (see [`crate::deform`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    name: String,
    pub(crate) positions: Vec<Vec3>,
    pub(crate) normals: Vec<Vec3>,
    pub(crate) indices: Vec<u32>,
    pub(crate) uvs: Option<Vec<Vec2>>,
    /// The second texture-coordinate set (see `crate::tangents`).
    pub(crate) uvs1: Option<Vec<Vec2>>,
    /// Tangents with their bitangent sign (see `crate::tangents`).
    pub(crate) tangents: Option<Vec<Vec4>>,
    pub(crate) colors: Option<Vec<Vec3>>,
    pub(crate) alphas: Option<Vec<f32>>,
    bounds: Aabb,
    /// Joints and weights (see `crate::deform`).
    pub(crate) skin: Option<std::sync::Arc<MeshSkin>>,
    /// Morph targets (see `crate::deform`); empty for most meshes.
    pub(crate) morph_targets: std::sync::Arc<Vec<MorphTarget>>,
    /// Whether the triangles close a surface ([`Mesh::is_closed`]).
    closed: bool,
}

impl Mesh {
    /// Validates and builds a mesh; `name` appears in every error about it.
    pub fn new(
        name: impl Into<String>,
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        indices: Vec<u32>,
    ) -> Result<Self, MeshError> {
        let mesh = name.into();
        if positions.len() != normals.len() {
            return Err(MeshError::LengthMismatch {
                mesh,
                positions: positions.len(),
                normals: normals.len(),
            });
        }
        if indices.is_empty() {
            return Err(MeshError::Empty { mesh });
        }
        if !indices.len().is_multiple_of(3) {
            return Err(MeshError::NotTriangles {
                mesh,
                count: indices.len(),
            });
        }
        if let Some(at) = positions.iter().position(|p| !p.is_finite()) {
            return Err(MeshError::NotFinite {
                mesh,
                what: "position",
                at,
            });
        }
        if let Some(at) = normals.iter().position(|n| !n.is_finite()) {
            return Err(MeshError::NotFinite {
                mesh,
                what: "normal",
                at,
            });
        }
        if let Some((at, &index)) = indices
            .iter()
            .enumerate()
            .find(|&(_, &i)| i as usize >= positions.len())
        {
            return Err(MeshError::IndexOutOfRange {
                mesh,
                index,
                at,
                vertices: positions.len(),
            });
        }
        let bounds = Aabb::from_points(&positions);
        let closed = crate::topology::closed(&positions, &indices);
        Ok(Self {
            name: mesh,
            positions,
            normals,
            indices,
            uvs: None,
            uvs1: None,
            tangents: None,
            colors: None,
            alphas: None,
            bounds,
            skin: None,
            morph_targets: Default::default(),
            closed,
        })
    }

    /// Whether the triangles close a surface: with vertices at equal positions welded,
    /// every edge is used by exactly two triangles, once in each direction. A shadow
    /// pass may then draw only the faces turned away from the light (a ray into the
    /// mesh also leaves it).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Builds a mesh whose vertex normals are the area-weighted average of the normals
    /// of the triangles around each vertex.
    pub fn with_computed_normals(
        name: impl Into<String>,
        positions: Vec<Vec3>,
        indices: Vec<u32>,
    ) -> Result<Self, MeshError> {
        let name = name.into();
        // Validate indices first so the normal computation can index freely.
        let placeholder = vec![Vec3::ZERO; positions.len()];
        let checked = Self::new(name, positions, placeholder, indices)?;
        let mut normals = vec![Vec3::ZERO; checked.positions.len()];
        for tri in checked.indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| checked.positions[i as usize]);
            // |cross| is twice the area, so summing it weights by area.
            let n = (b - a).cross(c - a);
            for &i in tri {
                normals[i as usize] += n;
            }
        }
        let normals = normals.into_iter().map(|n| n.normalize_or_zero()).collect();
        Self::new(checked.name, checked.positions, normals, checked.indices)
    }

    /// Adds one texture coordinate per vertex.
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<Self, MeshError> {
        self.check_count("texture coordinates", uvs.len())?;
        if let Some(at) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(MeshError::NotFinite {
                mesh: self.name,
                what: "texture coordinate",
                at,
            });
        }
        self.uvs = Some(uvs);
        Ok(self)
    }

    /// Adds one RGB colour per vertex, each component in [0, 1].
    pub fn with_colors(mut self, colors: Vec<Vec3>) -> Result<Self, MeshError> {
        self.check_count("colours", colors.len())?;
        let bad = |c: &Vec3| !c.is_finite() || c.min_element() < 0.0 || c.max_element() > 1.0;
        if let Some(at) = colors.iter().position(bad) {
            return Err(MeshError::ColorRange {
                mesh: self.name,
                at,
                value: colors[at].to_array(),
            });
        }
        self.colors = Some(colors);
        Ok(self)
    }

    pub(crate) fn check_count(&self, what: &'static str, count: usize) -> Result<(), MeshError> {
        if count == self.positions.len() {
            Ok(())
        } else {
            Err(MeshError::AttributeCount {
                mesh: self.name.clone(),
                what,
                count,
                vertices: self.positions.len(),
            })
        }
    }

    /// Per-vertex texture coordinates, if the mesh has them.
    pub fn uvs(&self) -> Option<&[Vec2]> {
        self.uvs.as_deref()
    }

    /// Per-vertex colours, if the mesh has them.
    pub fn colors(&self) -> Option<&[Vec3]> {
        self.colors.as_deref()
    }

    /// Adds one vertex alpha per vertex, each in [0, 1].
    pub fn with_alphas(mut self, alphas: Vec<f32>) -> Result<Self, MeshError> {
        self.check_count("alphas", alphas.len())?;
        if let Some(at) = alphas.iter().position(|a| !(0.0..=1.0).contains(a)) {
            return Err(MeshError::ColorRange {
                mesh: self.name,
                at,
                value: [alphas[at]; 3],
            });
        }
        self.alphas = Some(alphas);
        Ok(self)
    }

    /// Vertex alphas, if the mesh has them (one per vertex).
    pub fn alphas(&self) -> Option<&[f32]> {
        self.alphas.as_deref()
    }

    /// The name given at construction; every error about the mesh shows it.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Object-space vertex positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }
    /// Object-space vertex normals, one per position, as given (not necessarily unit).
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }
    /// Vertex indices, three per triangle, counter-clockwise for front faces.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }
    /// Number of triangles: a third of the index count.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
    /// Object-space bounding box of the positions.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }
}

// Skinning and morph targets: the mesh's deformation data (what moves it is in
// `crate::deform`).

/// How far the four weights of a vertex may sum from 1 before [`Mesh::with_skin`]
/// refuses them (glTF asks for sums "as close as reasonably possible to 1"; 8-bit
/// normalised weights can miss by a few 1/255). Accepted weights are divided by their
/// sum, so both renderers use weights that sum to 1.
pub const WEIGHT_SUM_TOLERANCE: f32 = 0.02;

/// Per-vertex skinning data of a mesh: four joint indices and four weights per vertex.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshSkin {
    pub(crate) joints: Vec<[u16; 4]>,
    pub(crate) weights: Vec<[f32; 4]>,
    pub(crate) joint_count: usize,
    pub(crate) joint_bounds: Vec<Option<Aabb>>,
}

impl MeshSkin {
    /// Joint indices (into the entity's [`SkinnedMesh::joints`](crate::SkinnedMesh::joints)), four per vertex; an
    /// index whose weight is 0 is stored as 0.
    pub fn joints(&self) -> &[[u16; 4]] {
        &self.joints
    }
    /// Weights, four per vertex, each ≥ 0, summing to 1.
    pub fn weights(&self) -> &[[f32; 4]] {
        &self.weights
    }
    /// One more than the largest joint index with a non-zero weight: the fewest joints
    /// a [`SkinnedMesh`](crate::SkinnedMesh) drawing this mesh must have.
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
    pub(crate) positions: Vec<Vec3>,
    pub(crate) normals: Vec<Vec3>,
    pub(crate) delta_bounds: Aabb,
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
