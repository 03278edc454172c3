//! Mesh primitives with exact normals and texture coordinates. Every primitive is
//! counter-clockwise seen from outside (front faces), and every normal is unit length.

use crate::mesh::{Mesh, MeshError};
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

fn positive(mesh: &str, what: &str, value: f32) -> Result<(), MeshError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(MeshError::BadParameter {
            mesh: mesh.to_owned(),
            reason: format!("{what} must be positive and finite, got {value}"),
        })
    }
}

/// Vertex data being assembled.
#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
}

impl Builder {
    /// Appends a rectangle centred at `center` spanning `±u` and `±v`; its normal is
    /// `normalize(u × v)`, so the two triangles are counter-clockwise seen from there.
    /// The image maps upright onto it seen from the front: `(0, 0)` at `center − u + v`.
    fn rect(&mut self, center: Vec3, u: Vec3, v: Vec3) {
        let normal = u.cross(v).normalize();
        let base = self.positions.len() as u32;
        let corners = [
            center - u - v,
            center + u - v,
            center + u + v,
            center - u + v,
        ];
        let uvs = [
            Vec2::new(0.0, 1.0),
            Vec2::ONE,
            Vec2::new(1.0, 0.0),
            Vec2::ZERO,
        ];
        for (corner, uv) in corners.into_iter().zip(uvs) {
            self.positions.push(corner);
            self.normals.push(normal);
            self.uvs.push(uv);
        }
        self.indices
            .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }

    fn build(self, name: &str) -> Result<Mesh, MeshError> {
        Mesh::new(name, self.positions, self.normals, self.indices)?.with_uvs(self.uvs)
    }
}

/// A cube of edge `size` centred at the origin: 24 vertices (4 per face, each with the
/// face normal and the whole image) and 12 triangles.
pub fn cube(size: f32) -> Result<Mesh, MeshError> {
    positive("Cube", "size", size)?;
    let h = size * 0.5;
    let mut b = Builder::default();
    for normal in [
        Vec3::X,
        Vec3::NEG_X,
        Vec3::Y,
        Vec3::NEG_Y,
        Vec3::Z,
        Vec3::NEG_Z,
    ] {
        let v = if normal.y != 0.0 {
            -Vec3::Z * normal.y
        } else {
            Vec3::Y
        };
        // u = v × n makes u × v = n for orthonormal u, v, n.
        let u = v.cross(normal);
        b.rect(normal * h, u * h, v * h);
    }
    b.build("Cube")
}

/// A square of edge `size` in the XZ plane, facing +Y.
pub fn plane(size: f32) -> Result<Mesh, MeshError> {
    positive("Plane", "size", size)?;
    let h = size * 0.5;
    let mut b = Builder::default();
    b.rect(Vec3::ZERO, Vec3::X * h, Vec3::NEG_Z * h);
    b.build("Plane")
}

/// A `size × size` square in the XZ plane facing +Y (like [`plane`]) split into
/// `divisions × divisions` cells of two triangles each, with shared vertices: a plane
/// whose Gouraud and flat shading sample the lighting at `(divisions + 1)²` points.
pub fn grid(size: f32, divisions: u32) -> Result<Mesh, MeshError> {
    positive("Grid", "size", size)?;
    if !(1..=4096).contains(&divisions) {
        return Err(MeshError::BadParameter {
            mesh: "Grid".into(),
            reason: format!("divisions must lie in 1..=4096, got {divisions}"),
        });
    }
    let n = divisions;
    let mut positions = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=n {
        for j in 0..=n {
            let (u, v) = (j as f32 / n as f32, i as f32 / n as f32);
            positions.push(Vec3::new((u - 0.5) * size, 0.0, (v - 0.5) * size));
            uvs.push(Vec2::new(u, v));
        }
    }
    let mut indices = Vec::with_capacity((6 * n * n) as usize);
    for i in 0..n {
        for j in 0..n {
            let a = i * (n + 1) + j;
            let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
            // Counter-clockwise seen from +Y (x right, z towards the viewer).
            indices.extend_from_slice(&[a, c, b, b, c, d]);
        }
    }
    let normals = vec![Vec3::Y; positions.len()];
    Mesh::new("Grid", positions, normals, indices)?.with_uvs(uvs)
}

/// A `width × height` rectangle in the XY plane, facing +Z.
pub fn quad(width: f32, height: f32) -> Result<Mesh, MeshError> {
    positive("Quad", "width", width)?;
    positive("Quad", "height", height)?;
    let mut b = Builder::default();
    b.rect(
        Vec3::ZERO,
        Vec3::X * (width * 0.5),
        Vec3::Y * (height * 0.5),
    );
    b.build("Quad")
}

/// A UV sphere: `stacks` bands from the +Y pole to the −Y pole, `sectors` slices around
/// Y. Vertex normals are the exact unit normals `(sin φ cos θ, cos φ, −sin φ sin θ)`;
/// positions are `radius` times them. Texture coordinates are `(θ / 2π, φ / π)`. The
/// seam and the poles have duplicated vertices; degenerate pole triangles are left out.
pub fn sphere(radius: f32, sectors: u32, stacks: u32) -> Result<Mesh, MeshError> {
    positive("Sphere", "radius", radius)?;
    if !(3..=4096).contains(&sectors) || !(2..=4096).contains(&stacks) {
        return Err(MeshError::BadParameter {
            mesh: "Sphere".into(),
            reason: format!(
                "sectors must lie in 3..=4096 and stacks in 2..=4096, got {sectors} and {stacks}"
            ),
        });
    }
    let count = ((stacks + 1) * (sectors + 1)) as usize;
    let mut positions = Vec::with_capacity(count);
    let mut normals = Vec::with_capacity(count);
    let mut uvs = Vec::with_capacity(count);
    for i in 0..=stacks {
        let phi = PI * i as f32 / stacks as f32;
        let (sin_phi, cos_phi) = if i == 0 {
            (0.0, 1.0)
        } else if i == stacks {
            (0.0, -1.0)
        } else {
            phi.sin_cos()
        };
        for j in 0..=sectors {
            let theta = 2.0 * PI * (j % sectors) as f32 / sectors as f32;
            let (sin_theta, cos_theta) = theta.sin_cos();
            let n = Vec3::new(sin_phi * cos_theta, cos_phi, -sin_phi * sin_theta).normalize();
            normals.push(n);
            positions.push(n * radius);
            uvs.push(Vec2::new(
                j as f32 / sectors as f32,
                i as f32 / stacks as f32,
            ));
        }
    }
    let row = sectors + 1;
    let mut indices = Vec::new();
    for i in 0..stacks {
        for j in 0..sectors {
            let a = i * row + j;
            let b = a + row;
            let c = b + 1;
            let d = a + 1;
            if i != stacks - 1 {
                indices.extend_from_slice(&[a, b, c]);
            }
            if i != 0 {
                indices.extend_from_slice(&[a, c, d]);
            }
        }
    }
    Mesh::new("Sphere", positions, normals, indices)?.with_uvs(uvs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubes_and_spheres_are_closed_planes_and_quads_are_not() {
        assert!(cube(1.0).unwrap().is_closed());
        assert!(sphere(1.0, 16, 8).unwrap().is_closed());
        assert!(!plane(1.0).unwrap().is_closed());
        assert!(!quad(1.0, 2.0).unwrap().is_closed());
        // A cube with one face's winding flipped is not consistently closed.
        let c = cube(1.0).unwrap();
        let mut indices = c.indices().to_vec();
        indices.swap(0, 1);
        let flipped = Mesh::new(
            "flipped",
            c.positions().to_vec(),
            c.normals().to_vec(),
            indices,
        );
        assert!(!flipped.unwrap().is_closed());
    }

    fn assert_outward(mesh: &Mesh) {
        for tri in mesh.indices().chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| mesh.positions()[i as usize]);
            let face = (b - a).cross(c - a);
            assert!(
                face.length() > 0.0,
                "{}: degenerate triangle {tri:?}",
                mesh.name()
            );
            let centroid = (a + b + c) / 3.0;
            assert!(
                face.dot(centroid) > 0.0,
                "{}: triangle {tri:?} is not counter-clockwise from outside",
                mesh.name()
            );
        }
        for n in mesh.normals() {
            assert!(
                (n.length() - 1.0).abs() < 1e-6,
                "{}: normal {n} not unit",
                mesh.name()
            );
        }
    }

    #[test]
    fn cube_has_24_vertices_with_face_normals() {
        let cube = cube(2.0).unwrap();
        assert_eq!(cube.positions().len(), 24);
        assert_eq!(cube.triangle_count(), 12);
        assert_outward(&cube);
        for (p, n) in cube.positions().iter().zip(cube.normals()) {
            // Each vertex lies on the face its normal names: p · n = half the edge.
            assert!((p.dot(*n) - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn sphere_normals_are_exact_and_triangles_outward() {
        let s = sphere(2.0, 12, 7).unwrap();
        assert_outward(&s);
        for (p, n) in s.positions().iter().zip(s.normals()) {
            assert!((*p / 2.0 - *n).length() < 1e-6);
        }
        // Two triangles per cell except one per cell in the two pole bands.
        assert_eq!(s.triangle_count(), (12 * 2 * 7 - 2 * 12) as usize);
    }

    #[test]
    fn grid_faces_up_with_two_triangles_per_cell() {
        let g = grid(2.0, 4).unwrap();
        assert_eq!(g.triangle_count(), 32);
        assert_eq!(g.positions().len(), 25);
        assert_outward_up(&g);
        assert_eq!(g.bounds().min, Vec3::new(-1.0, 0.0, -1.0));
        assert!(grid(1.0, 0).is_err());
    }

    fn assert_outward_up(mesh: &Mesh) {
        for tri in mesh.indices().chunks_exact(3) {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions()[tri[k] as usize]);
            assert!((b - a).cross(c - a).normalize().abs_diff_eq(Vec3::Y, 1e-6));
        }
    }

    #[test]
    fn plane_and_quad_face_their_axes() {
        let plane = plane(3.0).unwrap();
        assert!(plane.normals().iter().all(|n| *n == Vec3::Y));
        let a = plane.positions()[0];
        let b = plane.positions()[1];
        let c = plane.positions()[2];
        assert!((b - a).cross(c - a).normalize().abs_diff_eq(Vec3::Y, 1e-6));
        let quad = quad(2.0, 1.0).unwrap();
        assert!(quad.normals().iter().all(|n| *n == Vec3::Z));
        assert_eq!(quad.bounds().max, Vec3::new(1.0, 0.5, 0.0));
    }

    #[test]
    fn bad_parameters_are_errors() {
        assert!(cube(0.0).is_err());
        assert!(sphere(1.0, 2, 8).is_err());
        assert!(quad(f32::NAN, 1.0).is_err());
    }
}
