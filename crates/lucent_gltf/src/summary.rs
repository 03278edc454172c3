//! [`Summary`]: what [`Model::spawn`] would create, counted and bounded.

use crate::Model;
use crate::nodes::walk;
use lucent_scene::Aabb;
use lucent_scene::glam::Vec3;
use serde::Serialize;
use std::collections::{BTreeSet, HashMap};

/// An axis-aligned box in world space.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Bounds {
    /// The corner with the smallest coordinates.
    pub min: [f32; 3],
    /// The corner with the largest coordinates.
    pub max: [f32; 3],
}

/// Counts and bounds of the imported scene, as [`Model::spawn`] creates it; the JSON
/// of the CLI's `inspect`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// Entities spawned, **not counting the root entity**: one per node of the scene,
    /// plus one per primitive of nodes whose mesh has several drawn primitives (equal
    /// to `Spawned::entities.len()`).
    pub entities: usize,
    /// Distinct Lucent meshes drawn (one per glTF (mesh, primitive) used by a node of
    /// the scene).
    pub meshes: usize,
    /// Triangles of every drawn primitive, each node instance counted.
    pub triangles: usize,
    /// Distinct materials on drawn primitives (the glTF default material counts as
    /// one).
    pub materials: usize,
    /// Distinct textures sampled by drawn primitives.
    pub textures: usize,
    /// Lights of the scene (all are spawned).
    pub lights: usize,
    /// Cameras of the scene ([`Model::cameras`]; only the first is spawned).
    pub cameras: usize,
    /// World-space box (rest pose, composed node transforms) of every vertex a drawn
    /// triangle uses; `None` if nothing is drawn. Exact up to
    /// [`MAX_TRANSFORMED_POINTS`] transformed vertices, conservative beyond.
    pub bounds: Option<Bounds>,
    /// The glTF extensions the file uses ([`Model::extensions_used`]).
    pub extensions_used: Vec<String>,
    /// Those of them Lucent does not implement ([`Model::extensions_unsupported`]).
    pub extensions_unsupported: Vec<String>,
    /// What the import skipped or approximated ([`Model::warnings`]).
    pub warnings: Vec<String>,
}

/// Most vertices [`Model::summary`] transforms one by one (2²⁶); past this (a large
/// mesh instanced by very many nodes) each further instance adds its transformed
/// local box instead, a bound that still contains every vertex but may be larger
/// under rotation.
pub const MAX_TRANSFORMED_POINTS: u64 = 1 << 26;

impl Model {
    /// Counts and bounds of the scene [`Model::spawn`] creates, computed from the node
    /// tree (world matrices composed here, not read from `GlobalTransform`).
    pub fn summary(&self) -> Summary {
        let mut entities = 0;
        let mut meshes = BTreeSet::new();
        let mut materials = BTreeSet::new();
        let mut textures = BTreeSet::new();
        let mut triangles = 0usize;
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        let mut used: HashMap<usize, Vec<Vec3>> = HashMap::new();
        let mut transformed = 0u64;
        let placed = walk(&self.nodes, &self.roots);
        let mut world_of = vec![None; self.nodes.len()];
        for &(i, _, world) in &placed {
            if let Some(w) = world_of.get_mut(i) {
                *w = Some(world);
            }
        }
        for (i, _, world) in placed {
            let Some(node) = self.nodes.get(i) else {
                continue;
            };
            entities += 1;
            if node.primitives.len() > 1 {
                entities += node.primitives.len();
            }
            for &p in &node.primitives {
                let Some(primitive) = self.primitives.get(p) else {
                    continue;
                };
                meshes.insert(p);
                materials.insert(primitive.material);
                if let Some(m) = self.materials.get(primitive.material) {
                    textures.extend(
                        m.textures()
                            .filter(|&(slot, _)| m.can_draw(slot, &primitive.mesh))
                            .map(|(_, t)| t),
                    );
                }
                triangles += primitive.mesh.triangle_count();
                // A skinned or morphed primitive: its posed vertices, exactly.
                let joints = node.skin.and_then(|s| self.skins.get(s)).map(|skin| {
                    skin.joints
                        .iter()
                        .zip(skin.inverse_bind_matrices.iter())
                        .map(|(&j, ibm)| {
                            world_of.get(j).copied().flatten().unwrap_or_default() * *ibm
                        })
                        .collect::<Vec<_>>()
                });
                if primitive.mesh.is_deformable() && (joints.is_some() || !node.weights.is_empty())
                {
                    let points = lucent_scene::deform::deform_points(
                        &primitive.mesh,
                        joints.as_deref(),
                        &node.weights,
                        &world,
                    );
                    // Only the vertices a triangle uses, as below.
                    for &index in primitive.mesh.indices() {
                        let w = points[index as usize];
                        min = min.min(w);
                        max = max.max(w);
                    }
                    continue;
                }
                let points = used.entry(p).or_insert_with(|| {
                    let mesh = &primitive.mesh;
                    let mut seen = vec![false; mesh.positions().len()];
                    for &index in mesh.indices() {
                        if let Some(s) = seen.get_mut(index as usize) {
                            *s = true;
                        }
                    }
                    mesh.positions()
                        .iter()
                        .zip(seen)
                        .filter_map(|(&p, s)| s.then_some(p))
                        .collect()
                });
                if transformed + points.len() as u64 <= MAX_TRANSFORMED_POINTS {
                    transformed += points.len() as u64;
                    for &point in points.iter() {
                        let w = world.transform_point3(point);
                        min = min.min(w);
                        max = max.max(w);
                    }
                } else {
                    // Past the budget: the transformed box of the used vertices
                    // (conservative: it contains every transformed vertex).
                    let local = Aabb::from_points(points);
                    let b = local.transformed(&world);
                    min = min.min(b.min);
                    max = max.max(b.max);
                }
            }
        }
        let bounds = (min.x <= max.x).then(|| Bounds {
            min: min.to_array(),
            max: max.to_array(),
        });
        Summary {
            entities,
            meshes: meshes.len(),
            triangles,
            materials: materials.len(),
            textures: textures.len(),
            lights: self.lights.len(),
            cameras: self.cameras.len(),
            bounds,
            extensions_used: self.extensions.used.clone(),
            extensions_unsupported: self.extensions.unsupported.clone(),
            warnings: self.warnings.clone(),
        }
    }
}
