//! The invariants every triangle mesh the mesher makes must keep, checked exactly: what the 3D
//! kernel's `sanity_check` is for tetrahedra. Tests run it on every mesh they make.

use super::Mesh;
use crate::geometry::predicates::orient2d;
use std::collections::HashMap;

impl Mesh<2> {
    /// Checks the mesh's invariants and says which one fails first:
    /// - the arrays agree in length and every index names a node;
    /// - every triangle is counter-clockwise by the exact orientation predicate;
    /// - every node is used by a triangle;
    /// - the mesh is conforming and manifold: an edge lies in one or two triangles, and in two
    ///   only with opposite directions;
    /// - the edges in one triangle are exactly the boundary elements, each directed as in its
    ///   triangle (the domain on its left).
    ///
    /// # Runtime
    /// O(elements), with one hash map of the edges.
    pub fn sanity_check(&self) -> Result<(), String> {
        self.check_arrays()?;
        let n_el = self.n_elements();
        for (e, t) in self.elements().enumerate() {
            let [a, b, c] = [t[0], t[1], t[2]].map(|v| self.nodes[v as usize]);
            if orient2d(a, b, c) <= 0.0 {
                return Err(format!("triangle {e} {t:?} is not counter-clockwise"));
            }
        }
        let mut used = vec![false; self.nodes.len()];
        for &v in &self.elements {
            used[v as usize] = true;
        }
        if let Some(v) = used.iter().position(|u| !u) {
            return Err(format!("node {v} is in no triangle"));
        }
        // directed edge -> its triangle
        let mut directed: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * n_el);
        for (e, t) in self.elements().enumerate() {
            for k in 0..3 {
                let d = (t[k], t[(k + 1) % 3]);
                if let Some(f) = directed.insert(d, e) {
                    return Err(format!(
                        "edge {}-{} runs the same way in triangles {f} and {e}: the mesh folds over",
                        d.0, d.1
                    ));
                }
            }
        }
        let mut boundary: HashMap<(u32, u32), usize> = HashMap::new();
        for (b, s) in self.boundary_elements().enumerate() {
            let d = (s[0], s[1]);
            if !directed.contains_key(&d) {
                return Err(if directed.contains_key(&(d.1, d.0)) {
                    format!("boundary edge {b} {d:?} runs against its triangle")
                } else {
                    format!("boundary edge {b} {d:?} is in no triangle")
                });
            }
            if directed.contains_key(&(d.1, d.0)) {
                return Err(format!(
                    "boundary edge {b} {d:?} is inside: two triangles share it"
                ));
            }
            if let Some(c) = boundary.insert(d, b) {
                return Err(format!(
                    "boundary edges {c} and {b} are the same edge {d:?}"
                ));
            }
        }
        for (&(p, q), &e) in &directed {
            if !directed.contains_key(&(q, p)) && !boundary.contains_key(&(p, q)) {
                return Err(format!(
                    "edge {p}-{q} of triangle {e} is on the boundary but no boundary element covers it"
                ));
            }
        }
        Ok(())
    }

    fn check_arrays(&self) -> Result<(), String> {
        let n = self.nodes.len();
        if !self.elements.len().is_multiple_of(3) || !self.boundary.len().is_multiple_of(2) {
            return Err("element or boundary arrays are not whole simplices".into());
        }
        if self.element_tags.len() != self.n_elements() {
            return Err(format!(
                "{} element tags for {} elements",
                self.element_tags.len(),
                self.n_elements()
            ));
        }
        if self.boundary_markers.len() != self.n_boundary() {
            return Err(format!(
                "{} boundary markers for {} boundary edges",
                self.boundary_markers.len(),
                self.n_boundary()
            ));
        }
        if let Some(v) = self
            .elements
            .iter()
            .chain(&self.boundary)
            .find(|&&v| v as usize >= n)
        {
            return Err(format!("node index {v} out of range ({n} nodes)"));
        }
        if let Some(p) = self
            .nodes
            .iter()
            .position(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(format!("node {p} is not finite"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::mesh::Mesh2;

    /// The unit square as two triangles, its four sides marked 1-4.
    fn square() -> Mesh2 {
        Mesh2 {
            nodes: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
            elements: vec![0, 1, 2, 0, 2, 3],
            element_tags: vec![1, 1],
            boundary: vec![0, 1, 1, 2, 2, 3, 3, 0],
            boundary_markers: vec![1, 2, 3, 4],
        }
    }

    #[test]
    fn a_good_mesh_passes() {
        assert_eq!(square().sanity_check(), Ok(()));
    }

    #[test]
    fn each_broken_invariant_is_named() {
        let mut m = square();
        m.elements.swap(1, 2);
        assert!(m
            .sanity_check()
            .unwrap_err()
            .contains("not counter-clockwise"));

        let mut m = square();
        m.boundary.truncate(6);
        m.boundary_markers.truncate(3);
        let e = m.sanity_check().unwrap_err();
        assert!(e.contains("no boundary element covers it"), "{e}");

        let mut m = square();
        m.boundary.swap(0, 1);
        assert!(m
            .sanity_check()
            .unwrap_err()
            .contains("runs against its triangle"));

        let mut m = square();
        m.boundary.extend([0, 2]);
        m.boundary_markers.push(5);
        assert!(m.sanity_check().unwrap_err().contains("is inside"));

        let mut m = square();
        m.nodes.push([2.0, 2.0]);
        assert!(m
            .sanity_check()
            .unwrap_err()
            .contains("node 4 is in no triangle"));

        let mut m = square();
        m.elements.extend([0, 1, 2]);
        m.element_tags.push(1);
        assert!(m.sanity_check().unwrap_err().contains("folds over"));

        let mut m = square();
        m.elements[5] = 9;
        assert!(m.sanity_check().unwrap_err().contains("out of range"));
    }
}
