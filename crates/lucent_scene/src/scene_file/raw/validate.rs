//! Checks of one scene file: every value in range, every field named in errors.

use super::*;

/// Collects the checks of one file so each error names its field path.
pub(super) struct Checker<'a> {
    origin: &'a str,
    /// Folder that texture paths are relative to.
    base: &'a Path,
    /// Textures loaded so far, by the path written in the file (each loaded once).
    textures: std::cell::RefCell<Vec<(String, Texture)>>,
    /// Primitives built so far, by kind and parameters (bit patterns): identical
    /// primitives share one mesh.
    primitives: std::cell::RefCell<std::collections::HashMap<PrimitiveKey, Arc<Mesh>>>,
    /// Imports `Gltf(...)` meshes; `None`: they are errors.
    importer: Option<&'a dyn ModelImporter>,
    /// Models imported so far, by the path written in the file (each imported once).
    models: std::cell::RefCell<Vec<(String, Arc<dyn SceneModel>)>>,
}

/// A primitive's kind and parameters, as exact bit patterns.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum PrimitiveKey {
    Cube(u32),
    Sphere(u32, u32, u32),
    Plane(u32),
    Quad(u32, u32),
}

impl Checker<'_> {
    pub(super) fn invalid(&self, field: &str, reason: impl Into<String>) -> SceneError {
        SceneError::Invalid {
            origin: self.origin.to_owned(),
            field: field.to_owned(),
            reason: reason.into(),
        }
    }

    pub(super) fn finite(&self, field: &str, values: &[f32]) -> Result<(), SceneError> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(self.invalid(field, format!("{v} is not a finite number"))),
            None => Ok(()),
        }
    }

    fn vec3(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
        self.finite(field, &[t.0, t.1, t.2])?;
        Ok(v3(t))
    }

    fn unit_rgb(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
        let v = self.vec3(field, t)?;
        if v.min_element() < 0.0 || v.max_element() > 1.0 {
            return Err(self.invalid(field, format!("{t:?} must lie in [0, 1]")));
        }
        Ok(v)
    }

    fn intensity(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
        let v = self.vec3(field, t)?;
        if v.min_element() < 0.0 {
            return Err(self.invalid(field, format!("{t:?} must not be negative")));
        }
        Ok(v)
    }

    fn mesh(&self, field: &str, result: Result<Mesh, MeshError>) -> Result<Mesh, SceneError> {
        result.map_err(|source| SceneError::Mesh {
            origin: self.origin.to_owned(),
            field: field.to_owned(),
            source,
        })
    }
}

impl Scene {
    pub fn validate(
        self,
        origin: &str,
        base: &Path,
        importer: Option<&dyn ModelImporter>,
    ) -> Result<SceneFile, SceneError> {
        let c = Checker {
            origin,
            base,
            textures: Default::default(),
            primitives: Default::default(),
            importer,
            models: Default::default(),
        };
        let cc = self.clear_color;
        c.finite("clear_color", &[cc.0, cc.1, cc.2, cc.3])?;
        let clear_color = Vec4::new(cc.0, cc.1, cc.2, cc.3);
        if clear_color.min_element() < 0.0 || clear_color.max_element() > 1.0 {
            return Err(c.invalid("clear_color", format!("{cc:?} must lie in [0, 1]")));
        }
        let ambient = c.intensity("ambient", self.ambient)?;
        let camera = self.camera.validate(&c, "camera")?;
        let cameras = self
            .cameras
            .into_iter()
            .enumerate()
            .map(|(i, camera)| camera.validate(&c, &format!("cameras[{i}]")))
            .collect::<Result<Vec<_>, _>>()?;
        let ui = self
            .ui
            .into_iter()
            .enumerate()
            .map(|(i, element)| c.ui(&format!("ui[{i}]"), element))
            .collect::<Result<_, _>>()?;
        let lights = self
            .lights
            .into_iter()
            .enumerate()
            .map(|(i, l)| l.validate(&c, &format!("lights[{i}]")))
            .collect::<Result<_, _>>()?;
        let entities = self
            .entities
            .into_iter()
            .enumerate()
            .map(|(i, e)| {
                let field = match &e.name {
                    Some(name) => format!("entities[{i}] `{name}`"),
                    None => format!("entities[{i}]"),
                };
                e.validate(&c, &field)
            })
            .collect::<Result<_, _>>()?;
        Ok(SceneFile {
            clear_color,
            ambient,
            camera: camera.camera,
            camera_viewport: camera.viewport,
            camera_layers: camera.layers,
            cameras,
            ui,
            lights,
            entities,
            textures: c
                .textures
                .into_inner()
                .into_iter()
                .map(|(_, t)| t)
                .collect(),
        })
    }
}

impl CameraDesc {
    fn validate(self, c: &Checker, field: &str) -> Result<CameraDescription, SceneError> {
        let projection = match self.projection {
            ProjectionDesc::Perspective {
                fov_y_degrees,
                near,
                far,
            } => Projection::Perspective {
                fov_y_degrees,
                near,
                far,
            },
            ProjectionDesc::Orthographic { height, near, far } => {
                Projection::Orthographic { height, near, far }
            }
        };
        let camera = Camera {
            projection,
            position: c.vec3(&format!("{field}.position"), self.position)?,
            target: c.vec3(&format!("{field}.target"), self.target)?,
            up: c.vec3(&format!("{field}.up"), self.up)?,
            transparency: self.transparency,
            output: self.output,
            msaa: self.msaa,
        };
        camera
            .validate()
            .map_err(|reason| c.invalid(field, reason))?;
        let viewport = match self.viewport {
            Some(v) => Some(c.viewport(&format!("{field}.viewport"), v)?),
            None => None,
        };
        if viewport.is_some_and(|v| !v.clear) && camera.msaa > 1 {
            return Err(c.invalid(
                &format!("{field}.viewport.clear"),
                "a camera that does not clear cannot be multisampled (msaa: 4)",
            ));
        }
        let layers = match &self.layers {
            Some(layers) => Some(c.layers(&format!("{field}.layers"), layers)?),
            None => None,
        };
        Ok(CameraDescription {
            camera,
            viewport,
            layers,
        })
    }
}

impl Checker<'_> {
    fn attenuation(&self, field: &str, t: Rgb) -> Result<Attenuation, SceneError> {
        let a = Attenuation {
            constant: t.0,
            linear: t.1,
            quadratic: t.2,
            range: None,
        };
        a.validate().map_err(|reason| self.invalid(field, reason))?;
        Ok(a)
    }

    /// Loads (once per path) the texture at `path`, relative to the scene's folder.
    fn texture(&self, field: &str, path: &str) -> Result<TextureHandle, SceneError> {
        let mut textures = self.textures.borrow_mut();
        if let Some(i) = textures.iter().position(|(p, _)| p == path) {
            return Ok(TextureHandle(i as u32));
        }
        let texture =
            Texture::load(&self.base.join(path)).map_err(|e| self.invalid(field, e.to_string()))?;
        textures.push((path.to_owned(), texture));
        Ok(TextureHandle(textures.len() as u32 - 1))
    }

    /// Imports (once per path) the model at `path`, relative to the scene's folder.
    fn model(&self, field: &str, path: &str) -> Result<Arc<dyn SceneModel>, SceneError> {
        if let Some((_, model)) = self.models.borrow().iter().find(|(p, _)| p == path) {
            return Ok(model.clone());
        }
        let importer = self.importer.ok_or_else(|| {
            self.invalid(
                field,
                "Gltf meshes need an importer: load the scene with `lucent::load_scene` \
                 (or `SceneFile::load_with` and `lucent_gltf`)",
            )
        })?;
        let model = importer
            .import(&self.base.join(path))
            .map_err(|reason| self.invalid(field, reason))?;
        self.models
            .borrow_mut()
            .push((path.to_owned(), model.clone()));
        Ok(model)
    }

    fn direction(&self, field: &str, t: Rgb) -> Result<Vec3, SceneError> {
        let direction = self.vec3(field, t)?;
        if direction.length_squared() <= f32::MIN_POSITIVE {
            return Err(self.invalid(field, "must not be zero"));
        }
        Ok(direction)
    }
}

impl Checker<'_> {
    fn shadows(
        &self,
        field: &str,
        desc: Option<super::ShadowDesc>,
    ) -> Result<Option<crate::ShadowSettings>, SceneError> {
        let Some(d) = desc else {
            return Ok(None);
        };
        let bias = match d.bias {
            super::ShadowBiasDesc::Auto => crate::ShadowBias::Auto,
            super::ShadowBiasDesc::Manual { depth, normal } => {
                self.finite(&format!("{field}.bias"), &[depth, normal])?;
                crate::ShadowBias::Manual { depth, normal }
            }
        };
        let settings = crate::ShadowSettings {
            resolution: d.resolution,
            filter: match d.filter {
                super::ShadowFilterDesc::Hard => crate::ShadowFilter::Hard,
                super::ShadowFilterDesc::Pcf(k) => crate::ShadowFilter::Pcf(k),
            },
            cascades: d.cascades,
            bias,
        };
        settings
            .validate()
            .map_err(|reason| self.invalid(field, reason))?;
        Ok(Some(settings))
    }
}

impl LightDesc {
    fn validate(self, c: &Checker, field: &str) -> Result<Light, SceneError> {
        let f = |name: &str| format!("{field}.{name}");
        Ok(match self {
            LightDesc::Point {
                position,
                intensity,
                attenuation,
                shadows,
            } => Light::Point(PointLight {
                shadows: c.shadows(&f("shadows"), shadows)?,
                position: c.vec3(&f("position"), position)?,
                intensity: c.intensity(&f("intensity"), intensity)?,
                attenuation: c.attenuation(&f("attenuation"), attenuation)?,
            }),
            LightDesc::Directional {
                direction,
                intensity,
                shadows,
            } => Light::Directional(DirectionalLight {
                shadows: c.shadows(&f("shadows"), shadows)?,
                direction: c.direction(&f("direction"), direction)?,
                intensity: c.intensity(&f("intensity"), intensity)?,
            }),
            LightDesc::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
                intensity,
                attenuation,
                shadows,
            } => {
                c.finite(&f("cutoff_degrees"), &[cutoff_degrees])?;
                if !(cutoff_degrees > 0.0 && cutoff_degrees <= 90.0) {
                    return Err(c.invalid(
                        &f("cutoff_degrees"),
                        format!("{cutoff_degrees} must lie in (0, 90]"),
                    ));
                }
                c.finite(&f("exponent"), &[exponent])?;
                if exponent < 0.0 {
                    return Err(c.invalid(&f("exponent"), "must not be negative"));
                }
                Light::Spot(SpotLight {
                    shadows: c.shadows(&f("shadows"), shadows)?,
                    position: c.vec3(&f("position"), position)?,
                    direction: c.direction(&f("direction"), direction)?,
                    cutoff_degrees,
                    exponent,
                    intensity: c.intensity(&f("intensity"), intensity)?,
                    attenuation: c.attenuation(&f("attenuation"), attenuation)?,
                    inner_cutoff_degrees: None,
                })
            }
        })
    }
}

impl EntityDesc {
    fn validate(self, c: &Checker, field: &str) -> Result<EntityDescription, SceneError> {
        let mesh_field = format!("{field}.mesh");
        let (mesh, model) = match self.mesh {
            None => (None, None),
            Some(MeshDesc::Gltf(path)) => (None, Some(c.model(&mesh_field, &path)?)),
            Some(desc) => (
                Some(desc.build(c, &mesh_field, self.name.as_deref())?),
                None,
            ),
        };
        let pose = match (self.pose, &model) {
            (None, _) => crate::ModelPose::default(),
            (Some(_), None) => {
                return Err(c.invalid(
                    &format!("{field}.pose"),
                    "applies to Gltf meshes only (a placed model's animation)",
                ));
            }
            (Some(p), Some(model)) => {
                let pose_field = format!("{field}.pose");
                c.finite(&format!("{pose_field}.time"), &[p.time])?;
                let pose = crate::ModelPose {
                    animation: p.animation,
                    time: p.time,
                };
                model
                    .check_pose(&pose)
                    .map_err(|reason| c.invalid(&pose_field, reason))?;
                pose
            }
        };
        let children = self
            .children
            .into_iter()
            .enumerate()
            .map(|(i, e)| {
                let child_field = match &e.name {
                    Some(name) => format!("{field}.children[{i}] `{name}`"),
                    None => format!("{field}.children[{i}]"),
                };
                e.validate(c, &child_field)
            })
            .collect::<Result<_, _>>()?;
        let t = self.transform;
        let scale = c.vec3(&format!("{field}.transform.scale"), t.scale)?;
        if scale.abs().min_element() <= f32::MIN_POSITIVE {
            return Err(c.invalid(
                &format!("{field}.transform.scale"),
                format!(
                    "{:?} has a zero component (the normal matrix would not exist)",
                    t.scale
                ),
            ));
        }
        let transform = Transform {
            translation: c.vec3(&format!("{field}.transform.translation"), t.translation)?,
            rotation: Transform::from_euler_degrees(c.vec3(
                &format!("{field}.transform.rotation_degrees"),
                t.rotation_degrees,
            )?),
            scale,
        };
        let m = self.material;
        let shininess_field = format!("{field}.material.shininess");
        c.finite(&shininess_field, &[m.shininess])?;
        if m.shininess < 0.0 {
            return Err(c.invalid(&shininess_field, "must not be negative"));
        }
        let alpha_field = format!("{field}.material.alpha");
        c.finite(&alpha_field, &[m.alpha])?;
        if !(0.0..=1.0).contains(&m.alpha) {
            return Err(c.invalid(&alpha_field, format!("{} must lie in [0, 1]", m.alpha)));
        }
        if let AlphaMode::Mask(cutoff) = m.alpha_mode
            && !(0.0..=1.0).contains(&cutoff)
        {
            return Err(c.invalid(
                &format!("{field}.material.alpha_mode"),
                format!("the Mask cutoff {cutoff} must lie in [0, 1]"),
            ));
        }
        // A texture path, loaded once; the mesh must have texture coordinates.
        let textured = |name: &str, path: Option<String>| -> Result<_, SceneError> {
            let Some(path) = path else {
                return Ok(None);
            };
            let texture_field = format!("{field}.material.{name}");
            if mesh.as_ref().is_some_and(|m| m.uvs().is_none()) {
                return Err(c.invalid(
                    &texture_field,
                    "the mesh has no texture coordinates (give Triangles `uvs`)",
                ));
            }
            Ok(Some(c.texture(&texture_field, &path)?))
        };
        let material = Material {
            // Scene files have no normal, metallic-roughness or occlusion maps.
            maps: Default::default(),
            emissive: c.intensity(&format!("{field}.material.emissive"), m.emissive)?,
            ambient: c.unit_rgb(&format!("{field}.material.ambient"), m.ambient)?,
            diffuse: c.unit_rgb(&format!("{field}.material.diffuse"), m.diffuse)?,
            specular: c.unit_rgb(&format!("{field}.material.specular"), m.specular)?,
            shininess: m.shininess,
            shading: m.shading,
            alpha: m.alpha,
            alpha_mode: m.alpha_mode,
            two_sided: m.two_sided,
            lighting: match m.lighting {
                LightingDesc::Phong => Lighting::Phong,
                LightingDesc::BlinnPhong => Lighting::BlinnPhong,
                LightingDesc::CookTorrance {
                    roughness,
                    metallic,
                } => {
                    let rf = format!("{field}.material.lighting.roughness");
                    let mf = format!("{field}.material.lighting.metallic");
                    c.finite(&rf, &[roughness])?;
                    c.finite(&mf, &[metallic])?;
                    if !(0.01..=1.0).contains(&roughness) {
                        return Err(c.invalid(&rf, format!("{roughness} must lie in [0.01, 1]")));
                    }
                    if !(0.0..=1.0).contains(&metallic) {
                        return Err(c.invalid(&mf, format!("{metallic} must lie in [0, 1]")));
                    }
                    Lighting::CookTorrance {
                        roughness,
                        metallic,
                    }
                }
            },
            unlit: m.unlit,
            diffuse_texture: textured("diffuse_texture", m.diffuse_texture)?,
            emissive_texture: textured("emissive_texture", m.emissive_texture)?,
        };
        let layers = match &self.layers {
            Some(layers) => Some(c.layers(&format!("{field}.layers"), layers)?),
            None => None,
        };
        Ok(EntityDescription {
            layers,
            shadowing: crate::Shadowing {
                casts_shadows: self.casts_shadows,
                receives_shadows: self.receives_shadows,
            },
            name: self.name,
            mesh,
            model,
            pose,
            transform,
            material,
            children,
        })
    }
}

impl MeshDesc {
    fn build(self, c: &Checker, field: &str, name: Option<&str>) -> Result<Arc<Mesh>, SceneError> {
        let key = match self {
            MeshDesc::Cube { size } => Some(PrimitiveKey::Cube(size.to_bits())),
            MeshDesc::Sphere {
                radius,
                sectors,
                stacks,
            } => Some(PrimitiveKey::Sphere(radius.to_bits(), sectors, stacks)),
            MeshDesc::Plane { size } => Some(PrimitiveKey::Plane(size.to_bits())),
            MeshDesc::Quad { width, height } => {
                Some(PrimitiveKey::Quad(width.to_bits(), height.to_bits()))
            }
            MeshDesc::Triangles { .. } | MeshDesc::Gltf(_) => None,
        };
        if let Some(mesh) = key.and_then(|k| c.primitives.borrow().get(&k).cloned()) {
            return Ok(mesh);
        }
        let mesh = Arc::new(self.build_new(c, field, name)?);
        if let Some(key) = key {
            c.primitives.borrow_mut().insert(key, mesh.clone());
        }
        Ok(mesh)
    }

    fn build_new(self, c: &Checker, field: &str, name: Option<&str>) -> Result<Mesh, SceneError> {
        let built = match self {
            MeshDesc::Cube { size } => primitives::cube(size),
            MeshDesc::Sphere {
                radius,
                sectors,
                stacks,
            } => primitives::sphere(radius, sectors, stacks),
            MeshDesc::Plane { size } => primitives::plane(size),
            MeshDesc::Quad { width, height } => primitives::quad(width, height),
            // `EntityDesc::validate` imports models instead of building them.
            MeshDesc::Gltf(path) => {
                return Err(c.invalid(field, format!("`{path}` is a model, not a mesh")));
            }
            MeshDesc::Triangles {
                positions,
                normals,
                indices,
                uvs,
                colors,
                alphas,
            } => {
                let mesh_name = name.unwrap_or(field).to_owned();
                let positions: Vec<Vec3> = positions.into_iter().map(v3).collect();
                let indices = indices.unwrap_or_else(|| (0..positions.len() as u32).collect());
                let mesh = match normals {
                    Some(n) => Mesh::new(
                        mesh_name,
                        positions,
                        n.into_iter().map(v3).collect(),
                        indices,
                    ),
                    None => Mesh::with_computed_normals(mesh_name, positions, indices),
                };
                let mesh = match (mesh, uvs) {
                    (Ok(m), Some(uvs)) => m.with_uvs(
                        uvs.into_iter()
                            .map(|(u, v)| glam::Vec2::new(u, v))
                            .collect(),
                    ),
                    (mesh, _) => mesh,
                };
                let mesh = match (mesh, colors) {
                    (Ok(m), Some(colors)) => m.with_colors(colors.into_iter().map(v3).collect()),
                    (mesh, _) => mesh,
                };
                match (mesh, alphas) {
                    (Ok(m), Some(alphas)) => m.with_alphas(alphas),
                    (mesh, _) => mesh,
                }
            }
        };
        c.mesh(field, built)
    }
}
