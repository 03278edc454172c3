//! Triangle meshes and the store that shares them between entities.

use bevy_ecs::{component::Component, resource::Resource};
use glam::{Mat4, Vec2, Vec3};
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
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    indices: Vec<u32>,
    uvs: Option<Vec<Vec2>>,
    colors: Option<Vec<Vec3>>,
    alphas: Option<Vec<f32>>,
    bounds: Aabb,
    /// Joints and weights (see `crate::deform`).
    pub(crate) skin: Option<std::sync::Arc<crate::deform::MeshSkin>>,
    /// Morph targets (see `crate::deform`); empty for most meshes.
    pub(crate) morph_targets: std::sync::Arc<Vec<crate::deform::MorphTarget>>,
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
        Ok(Self {
            name: mesh,
            positions,
            normals,
            indices,
            uvs: None,
            colors: None,
            alphas: None,
            bounds,
            skin: None,
            morph_targets: Default::default(),
        })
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

    fn check_count(&self, what: &'static str, count: usize) -> Result<(), MeshError> {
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

/// An axis-aligned bounding box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The smallest box enclosing `points`; a zero-size box at the origin when there
    /// are none.
    pub fn from_points(points: &[Vec3]) -> Self {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for &p in points {
            min = min.min(p);
            max = max.max(p);
        }
        if points.is_empty() {
            min = Vec3::ZERO;
            max = Vec3::ZERO;
        }
        Self { min, max }
    }

    /// The centre of the box, halfway between `min` and `max`.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// The world-space box enclosing this box after `matrix` (Arvo's method).
    pub fn transformed(&self, matrix: &Mat4) -> Aabb {
        let center = matrix.transform_point3(self.center());
        let half = (self.max - self.min) * 0.5;
        let abs = glam::Mat3::from_cols(
            matrix.x_axis.truncate().abs(),
            matrix.y_axis.truncate().abs(),
            matrix.z_axis.truncate().abs(),
        );
        let extent = abs * half;
        Aabb {
            min: center - extent,
            max: center + extent,
        }
    }
}

/// Which mesh of the [`Meshes`] store an entity draws. Many entities may share one.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshHandle(pub u32);

/// The mesh store: meshes are immutable once added and shared by handle, so renderers
/// upload each one once.
#[derive(Resource, Default, Debug)]
pub struct Meshes {
    meshes: Vec<Mesh>,
}

impl Meshes {
    /// Stores `mesh` and returns its handle; handles count up from 0.
    pub fn add(&mut self, mesh: Mesh) -> MeshHandle {
        let handle = MeshHandle(self.meshes.len() as u32);
        self.meshes.push(mesh);
        handle
    }

    /// The mesh behind `handle`, or `None` if this store never issued it.
    pub fn get(&self, handle: MeshHandle) -> Option<&Mesh> {
        self.meshes.get(handle.0 as usize)
    }

    /// Number of meshes stored.
    pub fn len(&self) -> usize {
        self.meshes.len()
    }

    /// Whether no mesh has been added.
    pub fn is_empty(&self) -> bool {
        self.meshes.is_empty()
    }
}
