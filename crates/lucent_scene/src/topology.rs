//! Whether a mesh's triangles close a surface (`Mesh::is_closed`).

use glam::Vec3;

/// [`Mesh::is_closed`]'s test.
pub(crate) fn closed(positions: &[Vec3], indices: &[u32]) -> bool {
    if indices.is_empty() {
        return false;
    }
    let mut weld: std::collections::HashMap<[u32; 3], u32> = std::collections::HashMap::new();
    let ids: Vec<u32> = positions
        .iter()
        .map(|p| {
            let next = weld.len() as u32;
            // −0 and +0 are one position.
            let key = (*p + Vec3::ZERO).to_array().map(f32::to_bits);
            *weld.entry(key).or_insert(next)
        })
        .collect();
    let mut edges: std::collections::HashMap<(u32, u32), i32> = std::collections::HashMap::new();
    for tri in indices.chunks_exact(3) {
        let t = [
            ids[tri[0] as usize],
            ids[tri[1] as usize],
            ids[tri[2] as usize],
        ];
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            continue; // no area once welded (a sphere's pole)
        }
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            // +1 one way, −1 the other: a closed, consistently wound surface sums to 0
            // on each edge, with exactly two uses.
            let (key, sign) = if a < b { ((a, b), 1) } else { ((b, a), -1) };
            *edges.entry(key).or_insert(0) += sign * 8 + 1;
        }
    }
    // Each edge: two uses (the low bits, 2) in opposite directions (the high part, 0).
    edges.values().all(|&v| v == 2)
}
