//! The node tree: hierarchy checks (shared children, cycles, depth), local transforms,
//! the scene's roots, and the cameras and lights placed by the rest pose.

use crate::error::GltfError;
use crate::{KHR_LIGHT_SCALE, MAX_NODE_DEPTH};
use gltf::json;
use gltf::json::extensions::scene::khr_lights_punctual;
use gltf::json::validation::Checked;
use lucent_scene::glam::{Mat4, Quat, Vec3};
use lucent_scene::{
    Attenuation, Camera, DirectionalLight, PointLight, Projection, SpotLight, Transform,
};

/// A glTF node as imported.
#[derive(Clone, Debug, PartialEq)]
pub struct Node {
    /// The glTF name, or `node {i}`.
    pub name: String,
    /// The local transform (relative to the parent).
    pub transform: Transform,
    /// Child nodes, in glTF order.
    pub children: Vec<usize>,
    /// Indices into [`crate::Model::primitives`] of the primitives it draws (its mesh's
    /// drawn primitives).
    pub primitives: Vec<usize>,
    /// Index into [`crate::Model::cameras`], if the node carries a camera and is in
    /// the imported scene.
    pub camera: Option<usize>,
    /// Index into [`crate::Model::lights`], if the node carries a `KHR_lights_punctual`
    /// light and is in the imported scene.
    pub light: Option<usize>,
    /// Index into [`crate::Model::skins`] when the node's mesh is skinned.
    pub skin: Option<usize>,
    /// The morph weights its mesh starts with (the node's, else the mesh's, else
    /// zeros); empty when the mesh has no morph targets.
    pub weights: Vec<f32>,
}

/// A `KHR_lights_punctual` light converted to Lucent, placed in world space by its
/// node's rest-pose world matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Light {
    /// A `point` light.
    Point(PointLight),
    /// A `spot` light.
    Spot(SpotLight),
    /// A `directional` light.
    Directional(DirectionalLight),
}

/// The imported node tree.
pub(crate) struct Tree {
    pub nodes: Vec<Node>,
    pub roots: Vec<usize>,
    pub cameras: Vec<Camera>,
    pub lights: Vec<Light>,
}

fn validation(file: &str, message: String) -> GltfError {
    GltfError::Validation {
        file: file.to_owned(),
        message,
    }
}

/// Every node's parent, after checking no node has two; then every node's depth,
/// after checking there is no cycle and no chain deeper than [`MAX_NODE_DEPTH`].
fn hierarchy(file: &str, nodes: &[json::Node]) -> Result<Vec<Option<usize>>, GltfError> {
    let n = nodes.len();
    let mut parent: Vec<Option<usize>> = vec![None; n];
    for (p, node) in nodes.iter().enumerate() {
        for child in node.children.iter().flatten() {
            let c = child.value();
            if c >= n {
                return Err(validation(
                    file,
                    format!("node {p}: child {c} does not exist"),
                ));
            }
            if let Some(first) = parent[c] {
                return Err(GltfError::SharedChild {
                    file: file.to_owned(),
                    node: c,
                    first,
                    second: p,
                });
            }
            parent[c] = Some(p);
        }
    }
    let mut depth: Vec<Option<usize>> = vec![None; n];
    let mut mark = vec![usize::MAX; n];
    let mut path = Vec::new();
    for start in 0..n {
        if depth[start].is_some() {
            continue;
        }
        path.clear();
        let mut current = start;
        // Walk up until a root, or a node whose depth is known.
        let top_depth = loop {
            if mark[current] == start {
                let at = path.iter().position(|&x| x == current).unwrap_or(0);
                let mut cycle = vec![current];
                cycle.extend(path[at + 1..].iter().rev());
                cycle.push(current);
                return Err(GltfError::NodeCycle {
                    file: file.to_owned(),
                    node: current,
                    cycle,
                });
            }
            mark[current] = start;
            path.push(current);
            match parent[current] {
                None => break 0,
                Some(p) => match depth[p] {
                    Some(d) => break d + 1,
                    None => current = p,
                },
            }
        };
        for (k, &node) in path.iter().rev().enumerate() {
            let d = top_depth + k;
            if d > MAX_NODE_DEPTH {
                return Err(GltfError::TooDeep {
                    file: file.to_owned(),
                    node,
                    limit: MAX_NODE_DEPTH,
                });
            }
            depth[node] = Some(d);
        }
    }
    Ok(parent)
}

/// A node's local transform: TRS (rotation normalised) or its matrix decomposed.
fn local_transform(node: &json::Node) -> Result<Transform, String> {
    let transform = match node.matrix {
        Some(m) => {
            if m.iter().any(|v| !v.is_finite()) {
                return Err("matrix is not finite".to_owned());
            }
            let matrix = Mat4::from_cols_array(&m);
            let (scale, rotation, translation) = matrix.to_scale_rotation_translation();
            if scale.abs().min_element() <= f32::MIN_POSITIVE || !scale.is_finite() {
                return Err(format!("matrix has zero scale ({scale})"));
            }
            if !rotation.is_finite() {
                return Err("matrix has no rotation (degenerate)".to_owned());
            }
            let rotation = rotation.normalize();
            let back = Mat4::from_scale_rotation_translation(scale, rotation, translation);
            let largest = m.iter().fold(1.0f32, |a, v| a.max(v.abs()));
            let diff = (back - matrix)
                .to_cols_array()
                .iter()
                .fold(0.0f32, |a, v| a.max(v.abs()));
            if diff.is_nan() || diff > 1e-4 * largest {
                return Err(format!(
                    "matrix is not translation · rotation · scale (skew, shear or projection: re-composed differs by {diff})"
                ));
            }
            Transform {
                translation,
                rotation,
                scale,
            }
        }
        None => {
            let translation = Vec3::from(node.translation.unwrap_or([0.0; 3]));
            let [x, y, z, w] = node.rotation.map_or([0.0, 0.0, 0.0, 1.0], |r| r.0);
            let rotation = Quat::from_xyzw(x, y, z, w);
            let scale = Vec3::from(node.scale.unwrap_or([1.0; 3]));
            if !(translation.is_finite() && rotation.is_finite() && scale.is_finite()) {
                return Err("translation, rotation or scale is not finite".to_owned());
            }
            if scale.abs().min_element() <= f32::MIN_POSITIVE {
                return Err(format!("zero scale {scale}"));
            }
            let length = rotation.length();
            if !(length > 1e-6 && length.is_finite()) {
                return Err(format!("rotation {rotation} is not a unit quaternion"));
            }
            Transform {
                translation,
                rotation: rotation / length,
                scale,
            }
        }
    };
    transform.validate()?;
    Ok(transform)
}

/// Builds the tree. `by_mesh[m]` lists the drawn primitives of glTF mesh `m`.
pub(crate) fn convert(
    file: &str,
    root: &json::Root,
    by_mesh: &[Vec<usize>],
    warnings: &mut Vec<String>,
) -> Result<Tree, GltfError> {
    let parent = hierarchy(file, &root.nodes)?;
    let mut nodes = Vec::with_capacity(root.nodes.len());
    for (i, node) in root.nodes.iter().enumerate() {
        let transform = local_transform(node).map_err(|reason| GltfError::Transform {
            file: file.to_owned(),
            node: i,
            name: node.name.clone(),
            reason,
        })?;
        let primitives = match node.mesh {
            Some(m) => by_mesh
                .get(m.value())
                .cloned()
                .ok_or_else(|| validation(file, format!("node {i}: mesh {m} does not exist")))?,
            None => Vec::new(),
        };
        if node.matrix.is_some()
            && (node.translation.is_some() || node.rotation.is_some() || node.scale.is_some())
        {
            warnings.push(format!(
                "node {i}: has both matrix and TRS; the matrix is used"
            ));
        }
        nodes.push(Node {
            name: node.name.clone().unwrap_or_else(|| format!("node {i}")),
            transform,
            children: node.children.iter().flatten().map(|c| c.value()).collect(),
            primitives,
            camera: None,
            light: None,
            skin: None,
            weights: Vec::new(),
        });
    }
    let roots = scene_roots(file, root, &parent, warnings)?;
    let mut tree = Tree {
        nodes,
        roots,
        cameras: Vec::new(),
        lights: Vec::new(),
    };
    place(file, root, &mut tree, warnings)?;
    Ok(tree)
}

fn scene_roots(
    file: &str,
    root: &json::Root,
    parent: &[Option<usize>],
    warnings: &mut Vec<String>,
) -> Result<Vec<usize>, GltfError> {
    let chosen = match root.scene {
        Some(s) => Some(s.value()),
        None if !root.scenes.is_empty() => Some(0),
        None => None,
    };
    let Some(s) = chosen else {
        return Ok((0..parent.len()).filter(|&i| parent[i].is_none()).collect());
    };
    let scene = root
        .scenes
        .get(s)
        .ok_or_else(|| validation(file, format!("scene {s} does not exist")))?;
    if root.scenes.len() > 1 {
        warnings.push(format!(
            "{} scenes; only scene {s} is imported",
            root.scenes.len()
        ));
    }
    let mut roots: Vec<usize> = Vec::with_capacity(scene.nodes.len());
    let mut listed = vec![false; parent.len()];
    for node in &scene.nodes {
        let node = node.value();
        let Some(&node_parent) = parent.get(node) else {
            return Err(validation(
                file,
                format!("scene {s}: node {node} does not exist"),
            ));
        };
        if let Some(p) = node_parent {
            return Err(GltfError::SceneRoot {
                file: file.to_owned(),
                scene: s,
                node,
                parent: p,
            });
        }
        if std::mem::replace(&mut listed[node], true) {
            warnings.push(format!("scene {s}: node {node} listed twice; spawned once"));
        } else {
            roots.push(node);
        }
    }
    Ok(roots)
}

/// Nodes of the scene in spawn order (pre-order: a node before its children, siblings
/// in glTF order), each with its rest-pose world matrix.
pub(crate) fn walk(nodes: &[Node], roots: &[usize]) -> Vec<(usize, Option<usize>, Mat4)> {
    let mut out = Vec::new();
    let mut stack: Vec<(usize, Option<usize>, Mat4)> = roots
        .iter()
        .rev()
        .map(|&r| (r, None, Mat4::IDENTITY))
        .collect();
    while let Some((i, parent, parent_matrix)) = stack.pop() {
        let Some(node) = nodes.get(i) else { continue };
        let world = parent_matrix * node.transform.matrix();
        out.push((i, parent, world));
        stack.extend(node.children.iter().rev().map(|&c| (c, Some(i), world)));
    }
    out
}

/// Converts the cameras and lights of the scene's nodes, in spawn order.
fn place(
    file: &str,
    root: &json::Root,
    tree: &mut Tree,
    warnings: &mut Vec<String>,
) -> Result<(), GltfError> {
    let lights: &[khr_lights_punctual::Light] = root
        .extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .map_or(&[], |k| &k.lights);
    let mut used_cameras = vec![false; root.cameras.len()];
    for (i, _, world) in walk(&tree.nodes, &tree.roots) {
        let Some(json_node) = root.nodes.get(i) else {
            continue;
        };
        if let Some(c) = json_node.camera {
            let c = c.value();
            let camera = root
                .cameras
                .get(c)
                .ok_or_else(|| validation(file, format!("node {i}: camera {c} does not exist")))?;
            if let Some(used) = used_cameras.get_mut(c) {
                *used = true;
            }
            let camera = convert_camera(camera, &world, c, warnings).and_then(|camera| {
                camera.validate().map_err(str::to_owned)?;
                Ok(camera)
            });
            let camera = camera.map_err(|reason| GltfError::Camera {
                file: file.to_owned(),
                camera: c,
                node: i,
                reason,
            })?;
            tree.nodes[i].camera = Some(tree.cameras.len());
            tree.cameras.push(camera);
        }
        let light_index = json_node
            .extensions
            .as_ref()
            .and_then(|e| e.khr_lights_punctual.as_ref())
            .map(|k| k.light.value());
        if let Some(l) = light_index {
            let light = lights
                .get(l)
                .ok_or_else(|| validation(file, format!("node {i}: light {l} does not exist")))?;
            let light = convert_light(light, &world).map_err(|reason| GltfError::Light {
                file: file.to_owned(),
                light: l,
                node: i,
                reason,
            })?;
            tree.nodes[i].light = Some(tree.lights.len());
            tree.lights.push(light);
        }
    }
    let unused = used_cameras.iter().filter(|u| !**u).count();
    if unused > 0 {
        warnings.push(format!(
            "{unused} camera(s) not attached to a node of the scene; ignored"
        ));
    }
    Ok(())
}

fn convert_camera(
    camera: &json::Camera,
    world: &Mat4,
    index: usize,
    warnings: &mut Vec<String>,
) -> Result<Camera, String> {
    let projection = match camera.type_ {
        Checked::Valid(json::camera::Type::Perspective) => {
            let p = camera
                .perspective
                .as_ref()
                .ok_or("perspective camera without `perspective`")?;
            if p.aspect_ratio.is_some() {
                warnings.push(format!(
                    "camera {index}: aspectRatio ignored (Lucent uses the image's aspect)"
                ));
            }
            Projection::Perspective {
                fov_y_degrees: p.yfov.to_degrees(),
                near: p.znear,
                far: p.zfar.unwrap_or(f32::INFINITY),
            }
        }
        Checked::Valid(json::camera::Type::Orthographic) => {
            let o = camera
                .orthographic
                .as_ref()
                .ok_or("orthographic camera without `orthographic`")?;
            warnings.push(format!(
                "camera {index}: xmag ignored (Lucent uses the image's aspect)"
            ));
            let mut near = o.znear;
            if near == 0.0 && o.zfar.is_finite() && o.zfar > 0.0 {
                near = o.zfar * 1e-6;
                warnings.push(format!(
                    "camera {index}: orthographic znear 0 replaced by zfar · 1e-6 = {near}"
                ));
            }
            Projection::Orthographic {
                height: 2.0 * o.ymag,
                near,
                far: o.zfar,
            }
        }
        Checked::Invalid => return Err("invalid camera type".to_owned()),
    };
    let position = world.transform_point3(Vec3::ZERO);
    Ok(Camera {
        projection,
        position,
        target: position + world.transform_vector3(Vec3::NEG_Z),
        up: world.transform_vector3(Vec3::Y),
        ..Camera::default()
    })
}

fn convert_light(light: &khr_lights_punctual::Light, world: &Mat4) -> Result<Light, String> {
    let intensity = Vec3::from(light.color) * light.intensity * KHR_LIGHT_SCALE;
    let position = world.transform_point3(Vec3::ZERO);
    let direction = world.transform_vector3(Vec3::NEG_Z);
    let attenuation = Attenuation::inverse_square(light.range);
    let converted = match light.type_ {
        Checked::Valid(khr_lights_punctual::Type::Point) => Light::Point(PointLight {
            shadows: None,
            position,
            intensity,
            attenuation,
        }),
        Checked::Valid(khr_lights_punctual::Type::Spot) => {
            let spot = light.spot.as_ref().ok_or("spot light without `spot`")?;
            let (inner, outer) = (spot.inner_cone_angle, spot.outer_cone_angle);
            if !(inner.is_finite() && outer.is_finite()) {
                return Err("spot cone angles must be finite".to_owned());
            }
            Light::Spot(SpotLight {
                shadows: None,
                position,
                direction,
                cutoff_degrees: outer.to_degrees().min(90.0),
                exponent: 0.0,
                intensity,
                attenuation,
                inner_cutoff_degrees: Some(inner.to_degrees()),
            })
        }
        Checked::Valid(khr_lights_punctual::Type::Directional) => {
            Light::Directional(DirectionalLight {
                shadows: None,
                direction,
                intensity,
            })
        }
        Checked::Invalid => return Err("invalid light type".to_owned()),
    };
    match &converted {
        Light::Point(l) => l.validate(),
        Light::Spot(l) => l.validate(),
        Light::Directional(l) => l.validate(),
    }?;
    Ok(converted)
}
