//! glTF mesh primitives → Lucent [`Mesh`]es: one per (mesh, primitive), triangle lists
//! only, flat normals where NORMAL is absent.

use crate::accessor::Reader;
use crate::error::GltfError;
use crate::material::ImportedMaterial;
use gltf::json::accessor::Type;
use gltf::json::mesh::{Mode, Semantic};
use gltf::json::validation::Checked;
use lucent_scene::Mesh;
use lucent_scene::glam::{Vec2, Vec3, Vec4};
use std::sync::Arc;

/// One drawn glTF primitive: its Lucent mesh (shared by every node using the glTF
/// mesh) and its material.
#[derive(Clone, Debug)]
pub struct Primitive {
    /// The triangles, validated.
    pub mesh: Arc<Mesh>,
    /// Index into [`crate::Model::materials`] (the last one is the glTF default
    /// material).
    pub material: usize,
    /// Index of the glTF mesh.
    pub gltf_mesh: usize,
    /// Index of the primitive within the glTF mesh.
    pub gltf_primitive: usize,
}

/// The drawn primitives and, per glTF mesh, the indices of its drawn primitives.
pub(crate) struct Meshes {
    pub primitives: Vec<Primitive>,
    pub by_mesh: Vec<Vec<usize>>,
}

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

/// Converts every primitive of every mesh.
pub(crate) fn convert(
    reader: &mut Reader<'_>,
    model_name: &str,
    materials: &[ImportedMaterial],
    warnings: &mut Vec<String>,
) -> Result<Meshes, GltfError> {
    let root = reader.root;
    let mut primitives = Vec::new();
    let mut by_mesh = Vec::with_capacity(root.meshes.len());
    for (m, mesh) in root.meshes.iter().enumerate() {
        let mut drawn = Vec::new();
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let name = match (&mesh.name, mesh.primitives.len()) {
                (Some(name), 1) => format!("{model_name}/{name}"),
                (Some(name), _) => format!("{model_name}/{name} primitive {p}"),
                (None, _) => format!("{model_name}/mesh {m} primitive {p}"),
            };
            let built = Builder {
                reader: &mut *reader,
                mesh: m,
                primitive: p,
                warnings: &mut *warnings,
            }
            .build(primitive, name, materials)?;
            if let Some(built) = built {
                drawn.push(primitives.len());
                primitives.push(built);
            }
        }
        by_mesh.push(drawn);
    }
    Ok(Meshes {
        primitives,
        by_mesh,
    })
}

struct Builder<'r, 'a> {
    reader: &'r mut Reader<'a>,
    mesh: usize,
    primitive: usize,
    warnings: &'r mut Vec<String>,
}

impl Builder<'_, '_> {
    fn error(&self, reason: impl Into<String>) -> GltfError {
        GltfError::Mesh {
            file: self.reader.file.to_owned(),
            mesh: self.mesh,
            primitive: self.primitive,
            reason: reason.into(),
        }
    }

    fn warn(&mut self, text: String) {
        self.warnings.push(format!(
            "mesh {} primitive {}: {text}",
            self.mesh, self.primitive
        ));
    }

    /// Reads an optional per-vertex attribute with `n` elements.
    fn attribute(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
        semantic: Semantic,
        types: &[Type],
        what: &str,
        n: usize,
    ) -> Result<Option<(Vec<f32>, usize)>, GltfError> {
        let Some(index) = primitive.attributes.get(&Checked::Valid(semantic)) else {
            return Ok(None);
        };
        let index = index.value();
        let (values, components) = self.reader.floats(index, types, what)?;
        let count = values.len() / components.max(1);
        if count != n {
            return Err(GltfError::Accessor {
                file: self.reader.file.to_owned(),
                accessor: index,
                reason: format!("{what} has {count} elements but POSITION has {n}"),
            });
        }
        Ok(Some((values, components)))
    }

    fn build(
        mut self,
        primitive: &gltf::json::mesh::Primitive,
        name: String,
        materials: &[ImportedMaterial],
    ) -> Result<Option<Primitive>, GltfError> {
        let mode = match primitive.mode {
            Checked::Valid(mode) => mode,
            Checked::Invalid => return Err(self.error("invalid mode")),
        };
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.warn(format!("mode {} skipped", mode_name(mode)));
            return Ok(None);
        }
        let material = match primitive.material {
            Some(m) if m.value() + 1 < materials.len() => m.value(),
            Some(m) => return Err(self.error(format!("material {} does not exist", m.value()))),
            None => materials.len().saturating_sub(1),
        };
        let positions = self.positions(primitive)?;
        let n = positions.len();
        let indices = self.indices(primitive, n)?;
        let indices = self.triangle_list(mode, indices, primitive.indices.is_some());
        if indices.is_empty() {
            self.warn("no triangles; skipped".to_owned());
            return Ok(None);
        }
        let normals = self.attribute(primitive, Semantic::Normals, &[Type::Vec3], "NORMAL", n)?;
        let uvs = self
            .attribute(
                primitive,
                Semantic::TexCoords(0),
                &[Type::Vec2],
                "TEXCOORD_0",
                n,
            )?
            .map(|(v, _)| {
                v.chunks_exact(2)
                    .map(|c| Vec2::new(c[0], c[1]))
                    .collect::<Vec<_>>()
            });
        let uvs1 = self
            .attribute(
                primitive,
                Semantic::TexCoords(1),
                &[Type::Vec2],
                "TEXCOORD_1",
                n,
            )?
            .map(|(v, _)| {
                v.chunks_exact(2)
                    .map(|c| Vec2::new(c[0], c[1]))
                    .collect::<Vec<_>>()
            });
        let tangents = self
            .attribute(primitive, Semantic::Tangents, &[Type::Vec4], "TANGENT", n)?
            .map(|(v, _)| {
                v.chunks_exact(4)
                    .map(|c| {
                        // glTF's w is ±1; a file's rounding (or 0) is read by its sign.
                        let w = if c[3] < 0.0 { -1.0 } else { 1.0 };
                        Vec4::new(c[0], c[1], c[2], w)
                    })
                    .collect::<Vec<_>>()
            });
        let colors = self.colors(primitive, n)?;
        let skin = self.skin(primitive, n)?;
        let targets = self.targets(primitive, n)?;
        let imported = materials.get(material);
        for (slot, texture) in imported.iter().flat_map(|m| m.textures()) {
            let set = imported.map_or(0, |m| m.material.maps.uv(slot).set);
            let present = if set == 0 {
                uvs.is_some()
            } else {
                uvs1.is_some()
            };
            if !present {
                self.warn(format!(
                    "has no TEXCOORD_{set} but material {material} has a {} (texture {texture}) on it; drawn without it",
                    slot.name()
                ));
            }
        }
        let normals_absent = normals.is_none();
        if normals_absent && tangents.is_some() {
            self.warn(
                "TANGENT ignored: without NORMAL the normals are flat (glTF's rule)".to_owned(),
            );
        }
        let built = match normals {
            Some((normals, _)) => {
                let normals = normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2]))
                    .collect();
                Mesh::new(name, positions, normals, indices.clone())
                    .and_then(|m| match uvs {
                        Some(uvs) => m.with_uvs(uvs),
                        None => Ok(m),
                    })
                    .and_then(|m| match colors {
                        Some((rgb, alphas)) => m.with_colors(rgb).and_then(|m| match alphas {
                            Some(alphas) => m.with_alphas(alphas),
                            None => Ok(m),
                        }),
                        None => Ok(m),
                    })
            }
            None => flat_mesh(name, &positions, &indices, uvs, colors),
        };
        let mesh = built.map_err(|e| self.error(e.to_string()))?;
        // Without NORMAL the mesh was de-indexed: per-vertex data follows the indices.
        let unindexed = normals_absent.then_some(indices.as_slice());
        let mesh = self.deform(mesh, skin, targets, unindexed)?;
        let reorder = |values: Vec<Vec2>| match unindexed {
            Some(order) => order.iter().map(|&i| values[i as usize]).collect(),
            None => values,
        };
        let mut mesh = match uvs1 {
            Some(uvs1) => mesh
                .with_uvs1(reorder(uvs1))
                .map_err(|e| self.error(e.to_string()))?,
            None => mesh,
        };
        if let Some(tangents) = tangents.filter(|_| !normals_absent) {
            // Exporters write zero tangents on faces without a UV area; such a file
            // still loads: its tangents are generated instead.
            let unusable = tangents
                .iter()
                .filter(|t| !t.is_finite() || t.truncate().length_squared() == 0.0)
                .count();
            if unusable == 0 {
                mesh = mesh
                    .with_tangents(tangents)
                    .map_err(|e| self.error(e.to_string()))?;
            } else {
                self.warn(format!(
                    "TANGENT has {unusable} zero or non-finite tangents; generated with MikkTSpace instead"
                ));
            }
        }
        // A normal map needs tangents: MikkTSpace from the normal texture's coordinate
        // set where the file has none (glTF's rule).
        if let Some(m) = imported.filter(|m| m.normal_texture.is_some())
            && mesh.tangents().is_none()
        {
            let set = m.material.maps.uv(lucent_scene::TextureSlot::Normal).set;
            if mesh.uv_set(set).is_some() {
                mesh = mesh
                    .with_generated_tangents(set)
                    .map_err(|e| self.error(e.to_string()))?;
            }
        }
        Ok(Some(Primitive {
            mesh: Arc::new(mesh),
            material,
            gltf_mesh: self.mesh,
            gltf_primitive: self.primitive,
        }))
    }

    /// POSITION: three finite floats per vertex, at most `u32::MAX` vertices.
    fn positions(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
    ) -> Result<Vec<Vec3>, GltfError> {
        let Some(position_accessor) = primitive
            .attributes
            .get(&Checked::Valid(Semantic::Positions))
            .map(|i| i.value())
        else {
            return Err(self.error("has no POSITION attribute"));
        };
        let (flat, _) = self
            .reader
            .floats(position_accessor, &[Type::Vec3], "POSITION")?;
        let positions: Vec<Vec3> = flat
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect();
        if let Some(at) = positions.iter().position(|p| !p.is_finite()) {
            return Err(GltfError::NonFinitePosition {
                file: self.reader.file.to_owned(),
                mesh: self.mesh,
                primitive: self.primitive,
                accessor: position_accessor,
                at,
            });
        }
        let n = positions.len();
        if n > u32::MAX as usize {
            return Err(self.error(format!("{n} vertices exceed u32 indices")));
        }
        Ok(positions)
    }

    /// The index list (every vertex in order without one), each index below `n`.
    fn indices(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
        n: usize,
    ) -> Result<Vec<u32>, GltfError> {
        Ok(match primitive.indices {
            Some(accessor) => {
                let accessor = accessor.value();
                let indices = self.reader.indices(accessor)?;
                if let Some((at, &index)) =
                    indices.iter().enumerate().find(|&(_, &i)| i as usize >= n)
                {
                    return Err(GltfError::IndexOutOfRange {
                        file: self.reader.file.to_owned(),
                        mesh: self.mesh,
                        primitive: self.primitive,
                        accessor,
                        index,
                        at,
                        vertices: n,
                    });
                }
                indices
            }
            None => (0..n as u32).collect(),
        })
    }

    /// COLOR_0: RGB clamped to [0, 1], and the alphas when any is not 1.
    #[allow(clippy::type_complexity)]
    fn colors(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
        n: usize,
    ) -> Result<Option<(Vec<Vec3>, Option<Vec<f32>>)>, GltfError> {
        Ok(
            match self.attribute(
                primitive,
                Semantic::Colors(0),
                &[Type::Vec3, Type::Vec4],
                "COLOR_0",
                n,
            )? {
                Some((values, components)) => {
                    let components = components.max(1);
                    let rgb = values
                        .chunks_exact(components)
                        .map(|c| Vec3::new(c[0], c[1], c[2]).clamp(Vec3::ZERO, Vec3::ONE))
                        .collect::<Vec<_>>();
                    // Vertex alpha multiplies the material's (SPEC §6); all-opaque is left out.
                    let alphas = (components == 4 && values.chunks_exact(4).any(|c| c[3] != 1.0))
                        .then(|| {
                            values
                                .chunks_exact(4)
                                .map(|c| c[3].clamp(0.0, 1.0))
                                .collect::<Vec<f32>>()
                        });
                    Some((rgb, alphas))
                }
                None => None,
            },
        )
    }

    /// `mesh` with its skin and morph targets; `unindexed` holds the indices a mesh
    /// without NORMAL was de-indexed by, which its per-vertex data then follows.
    #[allow(clippy::type_complexity)]
    fn deform(
        &mut self,
        mut mesh: Mesh,
        skin: Option<(Vec<[u16; 4]>, Vec<[f32; 4]>)>,
        targets: Vec<(Vec<Vec3>, Option<Vec<Vec3>>)>,
        unindexed: Option<&[u32]>,
    ) -> Result<Mesh, GltfError> {
        let follow = |values: Vec<Vec3>| -> Vec<Vec3> {
            match unindexed {
                Some(indices) => indices.iter().map(|&i| values[i as usize]).collect(),
                None => values,
            }
        };
        if let Some((joints, weights)) = skin {
            let (joints, weights) = match unindexed {
                Some(indices) => (
                    indices.iter().map(|&i| joints[i as usize]).collect(),
                    indices.iter().map(|&i| weights[i as usize]).collect(),
                ),
                None => (joints, weights),
            };
            mesh = mesh
                .with_skin(joints, weights)
                .map_err(|e| self.error(e.to_string()))?;
        }
        if !targets.is_empty() {
            if unindexed.is_some() {
                self.warn(
                    "has morph targets but no NORMAL: its flat normals are the rest pose's \
                     (plus any NORMAL offsets), not recomputed from the morphed positions"
                        .to_owned(),
                );
            }
            let targets = targets
                .into_iter()
                .map(|(p, n)| (follow(p), n.map(follow)))
                .collect();
            mesh = mesh
                .with_morph_targets(targets)
                .map_err(|e| self.error(e.to_string()))?;
        }
        Ok(mesh)
    }

    /// JOINTS_0 and WEIGHTS_0 (both or neither), four per vertex.
    #[allow(clippy::type_complexity)]
    fn skin(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
        n: usize,
    ) -> Result<Option<(Vec<[u16; 4]>, Vec<[f32; 4]>)>, GltfError> {
        let joints = primitive
            .attributes
            .get(&Checked::Valid(Semantic::Joints(0)));
        let weights = self.attribute(
            primitive,
            Semantic::Weights(0),
            &[Type::Vec4],
            "WEIGHTS_0",
            n,
        )?;
        let (joints, weights) = match (joints, weights) {
            (None, None) => return Ok(None),
            (Some(j), Some((w, _))) => (j.value(), w),
            _ => return Err(self.error("has only one of JOINTS_0 and WEIGHTS_0")),
        };
        let joints = self.reader.joints(joints)?;
        if joints.len() != n {
            return Err(self.error(format!(
                "JOINTS_0 has {} elements but POSITION has {n}",
                joints.len()
            )));
        }
        if primitive
            .attributes
            .contains_key(&Checked::Valid(Semantic::Joints(1)))
        {
            self.warn("JOINTS_1 / WEIGHTS_1 ignored (four influences per vertex)".to_owned());
        }
        let weights = weights
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3]])
            .collect();
        Ok(Some((joints, weights)))
    }

    /// The morph targets: POSITION (zero if absent) and NORMAL offsets per target;
    /// TANGENT offsets are not used.
    #[allow(clippy::type_complexity)]
    fn targets(
        &mut self,
        primitive: &gltf::json::mesh::Primitive,
        n: usize,
    ) -> Result<Vec<(Vec<Vec3>, Option<Vec<Vec3>>)>, GltfError> {
        let mut out = Vec::new();
        for (t, target) in primitive.targets.iter().flatten().enumerate() {
            let mut read = |accessor: Option<usize>, what: &str| -> Result<_, GltfError> {
                let Some(accessor) = accessor else {
                    return Ok(None);
                };
                let what = format!("morph target {t} {what}");
                let (values, _) = self.reader.floats(accessor, &[Type::Vec3], &what)?;
                if values.len() != 3 * n {
                    return Err(self.error(format!(
                        "{what} has {} elements but POSITION has {n}",
                        values.len() / 3
                    )));
                }
                Ok(Some(
                    values
                        .chunks_exact(3)
                        .map(|c| Vec3::new(c[0], c[1], c[2]))
                        .collect::<Vec<Vec3>>(),
                ))
            };
            let positions = read(target.positions.map(|i| i.value()), "POSITION")?;
            let normals = read(target.normals.map(|i| i.value()), "NORMAL")?;
            out.push((positions.unwrap_or_else(|| vec![Vec3::ZERO; n]), normals));
        }
        Ok(out)
    }

    /// Turns TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN indices into a triangle list
    /// (glTF §3.7.2.1: strip triangle `i` is `(i, i+1+i%2, i+2−i%2)`, fan triangle `i`
    /// is `(i+1, i+2, 0)`).
    fn triangle_list(&mut self, mode: Mode, indices: Vec<u32>, indexed: bool) -> Vec<u32> {
        let len = indices.len();
        match mode {
            Mode::TriangleStrip | Mode::TriangleFan => {
                let count = len.saturating_sub(2);
                let mut out = Vec::with_capacity(count * 3);
                for i in 0..count {
                    let corners = if mode == Mode::TriangleFan {
                        [i + 1, i + 2, 0]
                    } else {
                        [i, i + 1 + i % 2, i + 2 - i % 2]
                    };
                    out.extend(corners.map(|c| indices[c]));
                }
                out
            }
            _ => {
                let mut indices = indices;
                let rem = len % 3;
                if rem != 0 {
                    let what = if indexed { "indices" } else { "vertices" };
                    self.warn(format!(
                        "{len} {what} is not a multiple of 3; the last {rem} dropped"
                    ));
                    indices.truncate(len - rem);
                }
                indices
            }
        }
    }
}

/// A mesh with flat normals: the triangles are un-indexed and every vertex carries its
/// face's normal, as glTF requires when NORMAL is absent.
fn flat_mesh(
    name: String,
    positions: &[Vec3],
    indices: &[u32],
    uvs: Option<Vec<Vec2>>,
    colors: Option<(Vec<Vec3>, Option<Vec<f32>>)>,
) -> Result<Mesh, lucent_scene::MeshError> {
    let mut flat_positions = Vec::with_capacity(indices.len());
    let mut normals = Vec::with_capacity(indices.len());
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| positions[i as usize]);
        let normal = (b - a).cross(c - a).normalize_or_zero();
        flat_positions.extend([a, b, c]);
        normals.extend([normal; 3]);
    }
    // Every index is below the vertex count, which every attribute matches.
    let uvs: Option<Vec<Vec2>> =
        uvs.map(|values| indices.iter().map(|&i| values[i as usize]).collect());
    let reorder = |values: Vec<Vec3>| indices.iter().map(|&i| values[i as usize]).collect();
    let (colors, alphas): (Option<Vec<Vec3>>, Option<Vec<f32>>) = match colors {
        Some((rgb, alphas)) => (
            Some(reorder(rgb)),
            alphas.map(|a| indices.iter().map(|&i| a[i as usize]).collect()),
        ),
        None => (None, None),
    };
    let count = flat_positions.len() as u32;
    let mut mesh = Mesh::new(name, flat_positions, normals, (0..count).collect())?;
    if let Some(uvs) = uvs {
        mesh = mesh.with_uvs(uvs)?;
    }
    if let Some(colors) = colors {
        mesh = mesh.with_colors(colors)?;
    }
    if let Some(alphas) = alphas {
        mesh = mesh.with_alphas(alphas)?;
    }
    Ok(mesh)
}
