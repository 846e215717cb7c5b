//! Where a trial of the quality stage puts the nodes around its flip or split, before
//! `try_edge` weighs the result (and undoes it unless the worst q of what changed rose).
//!
//! The one-ring placement mends most bad triangles, but not the right isosceles triangle at a
//! right-angle corner (q 0.828): a split of its hypotenuse leaves the new node m with four
//! triangles, whose angles at m sum to 360 degrees, so one of them keeps an angle of 90 or
//! more and q stays at most 0.828 however the nodes move. Each node's move raises only the
//! worst q of its own star, so no single move leaves that balance. The fan placement first puts
//! m where the two triangles at the corner are best (45-67.5-67.5, q 0.945), which makes its
//! other triangles thin; Lawson's flips then give m the neighbours of its new place (five
//! instead of four), and two sweeps over two rings of nodes, inner first, repair the thin ones.
//! On the unit square at h = 0.02 this mended the corner where the one-ring split had failed
//! (0.828 -> 0.944 around it).

use super::improve::{Kind, Triangulation};
use crate::geometry::Domain2;

/// Rings of nodes around m that the fan placement moves: the second ring lets the first move
/// out of m's way (one ring mended the same corners on the square and the L-shape; not
/// compared on other domains).
const DEPTH: usize = 2;

/// Sweeps over the rings (1 to 3 gave the same worst q on the square and the L-shape).
const SWEEPS: usize = 2;

impl Triangulation {
    /// Places the nodes of a trial (each key, then every node of the keys' stars) for the best
    /// worst q of their stars, with flips around the keys.
    pub(super) fn place_around(&mut self, keys: &[u32], kind: &[Kind], domain: &Domain2) {
        for &v in keys {
            let star = self.star(v);
            self.optimise_node(&star, v as usize, kind[v as usize], domain);
        }
        let mut around: Vec<u32> = Vec::new();
        for &m in keys {
            self.quality_flips(self.edges_of(&self.star(m)));
            for e in self.star(m) {
                for v in self.tri[e as usize] {
                    if !around.contains(&v) {
                        around.push(v);
                    }
                }
            }
        }
        for v in around {
            let star = self.star(v);
            self.optimise_node(&star, v as usize, kind[v as usize], domain);
        }
        for &m in keys {
            self.quality_flips(self.edges_of(&self.star(m)));
        }
    }

    /// After the split of a bad triangle's edge at m: m where the two halves of the triangle
    /// (`halves`) are best, Lawson's flips around it, then sweeps of node moves over the rings
    /// around m with quality flips.
    pub(super) fn place_fan(&mut self, m: u32, halves: [u32; 2], kind: &[Kind], domain: &Domain2) {
        let star = self.star(m);
        self.optimise_node_for(&star, &halves, m as usize, Kind::Free, domain);
        let tris = self.stars_of(&self.rings(m, 1));
        self.lawson(self.edges_of(&tris));
        for _ in 0..SWEEPS {
            let nodes = self.rings(m, DEPTH);
            for &v in &nodes[1..] {
                let star = self.star(v);
                self.optimise_node(&star, v as usize, kind[v as usize], domain);
            }
            let star = self.star(m);
            self.optimise_node(&star, m as usize, Kind::Free, domain);
            let tris = self.stars_of(&nodes);
            self.quality_flips(self.edges_of(&tris));
        }
    }

    /// m and the nodes within `depth` edges of it, nearer rings first (the same order on every
    /// run).
    fn rings(&self, m: u32, depth: usize) -> Vec<u32> {
        let mut out = vec![m];
        let mut from = 0;
        for _ in 0..depth {
            let to = out.len();
            for i in from..to {
                for e in self.star(out[i]) {
                    for v in self.tri[e as usize] {
                        if !out.contains(&v) {
                            out.push(v);
                        }
                    }
                }
            }
            from = to;
        }
        out
    }

    /// The triangles around any of `nodes`, sorted, each once.
    fn stars_of(&self, nodes: &[u32]) -> Vec<u32> {
        let mut tris: Vec<u32> = nodes.iter().flat_map(|&v| self.star(v)).collect();
        tris.sort_unstable();
        tris.dedup();
        tris
    }
}
