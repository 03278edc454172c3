use super::*;
use lucent_scene::primitives;

/// A small deterministic generator (no dependency): uniform in [−1, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
    }

    fn vec(&mut self, scale: f32) -> Vec3 {
        Vec3::new(self.next(), self.next(), self.next()) * scale
    }
}

fn eye(at: Vec3, orthographic: bool, pixels: f32) -> LocalEye {
    LocalEye {
        at,
        orthographic,
        pixels,
        condition: 1.0,
        min_scale: 1.0,
        flat_need: f32::NAN,
        near: if orthographic { 0.0 } else { 0.1 },
    }
}

/// Signed facing of every triangle of `cluster` towards `e` in f64: each corner's
/// `n · (e − p)` (perspective) or `n · e` (orthographic).
fn facings(mesh: &Mesh, cluster: &Cluster, e: &LocalEye) -> Vec<f64> {
    let p = mesh.positions();
    let at = e.at.as_dvec3();
    cluster
        .triangles
        .clone()
        .flat_map(|t| {
            let i = &mesh.indices()[3 * t as usize..3 * t as usize + 3];
            let [a, b, c] = [0, 1, 2].map(|k| p[i[k] as usize].as_dvec3());
            let n = (b - a).cross(c - a);
            [a, b, c].map(|q| {
                if e.orthographic {
                    n.dot(at)
                } else {
                    n.dot(at - q)
                }
            })
        })
        .collect()
}

#[test]
fn a_cube_is_six_flat_faces_with_every_subset() {
    let cube = primitives::cube(1.0).unwrap();
    let c = MeshClusters::build(&cube);
    assert_eq!(c.clusters.len(), 6);
    for (k, cluster) in c.clusters.iter().enumerate() {
        assert_eq!(cluster.triangles, 2 * k as u32..2 * k as u32 + 2);
        assert_eq!(cluster.cone, 0.0, "an axis-aligned face is exactly flat");
    }
    assert!(c.has_subsets());
    // Every subset holds exactly its clusters' triangles, in the mesh's order.
    for mask in 0u32..64 {
        let range = c.subset(mask).unwrap();
        let got: Vec<u32> = c.order[range.start as usize..range.end as usize].to_vec();
        let want: Vec<u32> = (0..12u32).filter(|t| mask & (1 << (t / 2)) != 0).collect();
        assert_eq!(got, want, "mask {mask:06b}");
    }
    assert_eq!(c.subset(63), Some(0..12), "all kept is the mesh itself");
    assert_eq!(c.order[..12], (0..12).collect::<Vec<_>>());
}

#[test]
fn a_decided_side_holds_for_every_corner() {
    let meshes = [
        primitives::cube(1.0).unwrap(),
        primitives::sphere(1.0, 24, 12).unwrap(),
        primitives::plane(2.0).unwrap(),
    ];
    let mut rng = Lcg(7);
    let mut decided = 0;
    for mesh in &meshes {
        let clusters = MeshClusters::build(mesh);
        assert!(
            clusters
                .clusters
                .iter()
                .all(|c| c.len() as usize <= CLUSTER_TRIANGLES)
        );
        let covered: u32 = clusters.clusters.iter().map(Cluster::len).sum();
        assert_eq!(covered as usize, mesh.triangle_count());
        for round in 0..400 {
            let orthographic = round % 4 == 0;
            let at = if orthographic {
                rng.vec(1.0).normalize()
            } else {
                // Near, far, and almost in the planes of the cube's faces.
                let scale = [1.5, 4.0, 40.0][round % 3];
                let mut at = rng.vec(scale);
                if round % 5 == 0 {
                    at.x = 0.5 + rng.next() * 1e-4;
                }
                at
            };
            let e = eye(at, orthographic, [20.0, 400.0, 4000.0][round % 3]);
            let fast = e.for_mesh(&clusters);
            for cluster in &clusters.clusters {
                let side = cluster.side(&e);
                // The mesh-wide bound decides less, never otherwise.
                let quick = cluster.side(&fast);
                assert!(
                    quick == side || quick == Side::Either,
                    "{quick:?} vs {side:?}"
                );
                let f = facings(mesh, cluster, &e);
                match side {
                    Side::Back => assert!(f.iter().all(|&x| x < 0.0), "{side:?} at {at}: {f:?}"),
                    Side::Front => assert!(f.iter().all(|&x| x > 0.0), "{side:?} at {at}: {f:?}"),
                    Side::Either => {}
                }
                decided += usize::from(side != Side::Either);
            }
        }
    }
    assert!(decided > 5_000, "the test decides most clusters: {decided}");
}

#[test]
fn edge_on_tiny_and_degenerate_clusters_are_not_decided() {
    let cube = primitives::cube(1.0).unwrap();
    let c = MeshClusters::build(&cube);
    let px = &c.clusters[0]; // the +x face, at x = 0.5
    // Seen from just behind its plane, far away: its projection is thinner than the
    // trusted altitude.
    let grazing = eye(Vec3::new(0.5 - 1e-3, 0.0, 10.0), false, 100.0);
    assert_eq!(px.side(&grazing), Side::Either);
    // Clearly behind it, but so far and small on screen that rounding could flip it.
    assert_eq!(
        px.side(&eye(Vec3::new(-1e5, 0.0, 0.0), false, 100.0)),
        Side::Either
    );
    assert_eq!(
        px.side(&eye(Vec3::new(-3.0, 0.0, 0.0), false, 100.0)),
        Side::Back
    );
    assert_eq!(
        px.side(&eye(Vec3::new(3.0, 0.0, 0.0), false, 100.0)),
        Side::Front
    );
    assert_eq!(px.side(&eye(Vec3::NEG_X, true, 100.0)), Side::Back);
    // A stretched instance trusts less.
    let stretched = LocalEye {
        condition: 1e4,
        ..eye(Vec3::new(-3.0, 0.0, 0.0), false, 100.0)
    };
    assert_eq!(px.side(&stretched), Side::Either);
    // A degenerate triangle makes its cluster undecidable.
    let flat = Mesh::new(
        "sliver",
        vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        vec![Vec3::Z; 3],
        vec![0, 1, 2],
    )
    .unwrap();
    let c = MeshClusters::build(&flat);
    assert_eq!(c.clusters.len(), 1);
    assert_eq!(
        c.clusters[0].side(&eye(Vec3::Z * 3.0, false, 100.0)),
        Side::Either
    );
    assert!(!c.has_subsets(), "one cluster has nothing to choose");
}

#[test]
fn big_meshes_have_clusters_but_no_subsets() {
    let sphere = primitives::sphere(1.0, 64, 32).unwrap();
    let c = MeshClusters::build(&sphere);
    assert!(c.clusters.len() > SUBSET_CLUSTERS);
    assert!(!c.has_subsets());
    assert_eq!(c.order.len(), sphere.triangle_count());
    // Consecutive clusters tile the triangles.
    for pair in c.clusters.windows(2) {
        assert_eq!(pair[0].triangles.end, pair[1].triangles.start);
    }
}

#[test]
fn an_instance_frame_knows_its_stretch() {
    let rotation = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.4, -1.1, 2.0);
    let cases = [
        (glam::Vec3::ONE, 1.0, 1.0, false),
        (glam::Vec3::splat(3.0), 1.0, 3.0, false),
        (glam::Vec3::new(2.0, 0.5, 1.0), 4.0, 0.5, false),
        (glam::Vec3::new(-1.0, 1.0, 1.0), 1.0, 1.0, true),
    ];
    for (scale, condition, min_scale, mirrored) in cases {
        let m = glam::Mat4::from_scale_rotation_translation(scale, rotation, glam::Vec3::X * 1e4);
        let f = InstanceFrame::of(&m).unwrap();
        assert!(
            (f.condition - condition).abs() < 1e-3 * condition,
            "{scale}: {f:?}"
        );
        assert!(f.condition >= condition, "rounded up: {f:?}");
        assert!(
            (f.min_scale - min_scale).abs() < 1e-3 * min_scale,
            "{scale}: {f:?}"
        );
        assert!(f.min_scale <= min_scale, "rounded down: {f:?}");
        assert_eq!(f.mirrored, mirrored);
        // The eye comes into mesh space.
        let eye = WorldEye {
            at: (m.transform_point3(glam::Vec3::new(0.3, 0.2, -0.1))).as_dvec3(),
            orthographic: false,
            pixels: 1.0,
            near: 0.1,
        };
        assert!((f.eye(&eye).at - glam::Vec3::new(0.3, 0.2, -0.1)).length() < 1e-2);
    }
    let sheared = glam::Mat4::from_cols_array(&[
        1.0, 0.0, 0.0, 0.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    // [[1 2] [0 1]] has singular values √2 ± 1.
    let f = InstanceFrame::of(&sheared).unwrap();
    let want = (2f32.sqrt() + 1.0) / (2f32.sqrt() - 1.0);
    assert!((f.condition - want).abs() < 1e-3 * want, "{f:?}");
    assert!(InstanceFrame::of(&glam::Mat4::from_scale(glam::Vec3::new(1.0, 0.0, 1.0))).is_none());
}

#[test]
fn a_cluster_reaching_the_near_plane_is_not_decided() {
    let cube = primitives::cube(1.0).unwrap();
    let c = MeshClusters::build(&cube);
    let px = &c.clusters[0]; // the +x face
    let behind = |near: f32| LocalEye {
        near,
        ..eye(Vec3::new(-3.0, 0.0, 0.0), false, 100.0)
    };
    assert_eq!(px.side(&behind(0.1)), Side::Back);
    // The face's nearest point is 3.5 − 0.71 from the eye.
    assert_eq!(px.side(&behind(3.0)), Side::Either);
    assert_eq!(px.side(&behind(3.0).for_mesh(&c)), Side::Either);
    assert_eq!(px.side(&behind(0.1).for_mesh(&c)), Side::Back);
}
