//! The kernel's self-checks, used by the tests and `examples/d3_timing`: the topology of the
//! tetrahedralization (neighbours, orientation, a convex hull, Euler's formula), and the empty
//! sphere of every tet by Delaunay's lemma, refereed by `robust`'s predicates (Shewchuk 1997).

use super::insert::Delaunay3;
use super::predicates::{insphere_sos_reference, orient};
use super::tet_store::{face_key, INF};

impl Delaunay3 {
    /// Checks every topological identity: neighbour symmetry and shared vertex sets, positive
    /// orientation of finite tets, one vertex at infinity per ghost, a convex hull, and Euler's
    /// formula V - E + F - T = 1 for the finite complex (a ball).
    pub fn sanity_check(&self) -> Result<(), String> {
        let st = &self.st;
        let mut used = vec![false; self.pts.len()];
        let mut edges = Vec::new();
        let mut faces = Vec::new();
        let mut nt = 0usize;
        for t in st.live() {
            let w = st.tet(t);
            for f in 0..4 {
                let a = st.adj(t, f);
                if (a >> 2) as usize >= st.slots() || st.is_dead(a >> 2) {
                    return Err(format!("tet {t} face {f}: neighbour {a} invalid"));
                }
                if st.mate(a) != 4 * t + f as u32 {
                    return Err(format!("tet {t} face {f}: neighbour not symmetric"));
                }
                if face_key(&w, f) != face_key(&st.tet(a >> 2), (a & 3) as usize) {
                    return Err(format!("tet {t} face {f}: shared face differs"));
                }
            }
            let infs = w.iter().filter(|&&v| v == INF).count();
            match infs {
                0 => {
                    if orient(self.p(w[0]), self.p(w[1]), self.p(w[2]), self.p(w[3])) <= 0 {
                        return Err(format!("tet {t} {w:?} not positive"));
                    }
                    nt += 1;
                    for &v in &w {
                        used[v as usize] = true;
                    }
                    for i in 0..4 {
                        for j in i + 1..4 {
                            edges.push((w[i].min(w[j]), w[i].max(w[j])));
                        }
                        faces.push(face_key(&w, i));
                    }
                }
                1 => {
                    // Hull convexity: across each hull edge, the other ghost's finite vertex
                    // must not see this ghost's hull face.
                    let k = st.inf_pos(t).unwrap();
                    for f in 0..4 {
                        if f == k {
                            continue;
                        }
                        let a = st.adj(t, f);
                        let u = st.tet(a >> 2);
                        let d = u[(a & 3) as usize];
                        let mut c = [self.p(d); 4];
                        for i in 0..4 {
                            if i != k {
                                c[i] = self.p(w[i]);
                            }
                        }
                        if orient(c[0], c[1], c[2], c[3]) > 0 {
                            return Err(format!("hull not convex at ghost {t}"));
                        }
                    }
                }
                _ => return Err(format!("tet {t} has {infs} infinite vertices")),
            }
        }
        edges.sort_unstable();
        edges.dedup();
        faces.sort_unstable();
        faces.dedup();
        let nv = used.iter().filter(|&&u| u).count();
        let euler = nv as i64 - edges.len() as i64 + faces.len() as i64 - nt as i64;
        if euler != 1 {
            return Err(format!(
                "Euler V-E+F-T = {nv}-{}+{}-{nt} = {euler}, not 1",
                edges.len(),
                faces.len()
            ));
        }
        if nv != self.inserted {
            return Err(format!("{nv} vertices used, {} inserted", self.inserted));
        }
        Ok(())
    }

    /// The exact, perturbed empty-sphere check, with `robust`'s predicates alone (not the
    /// kernel's filters, so that it referees them): for every finite tet and every finite
    /// neighbour, the opposite vertex is not inside the perturbed circumsphere. This local
    /// condition is equivalent to the Delaunay property (Delaunay's lemma). Returns the first
    /// failure.
    pub fn check_delaunay(&self) -> Result<(), String> {
        for t in self.st.live() {
            let w = self.st.tet(t);
            if w.contains(&INF) {
                continue;
            }
            for f in 0..4 {
                let a = self.st.adj(t, f);
                let u = self.st.tet(a >> 2);
                let d = u[(a & 3) as usize];
                if d == INF {
                    continue;
                }
                let p = [
                    self.p(w[0]),
                    self.p(w[1]),
                    self.p(w[2]),
                    self.p(w[3]),
                    self.p(d),
                ];
                if insphere_sos_reference(p, [w[0], w[1], w[2], w[3], d]) {
                    return Err(format!("vertex {d} inside the sphere of tet {t} {w:?}"));
                }
            }
        }
        Ok(())
    }
}
