//! Element quality with the definitions of docs/quality.md (tau, q, angles, size ratio), shared by
//! the `quality` command, the adaptive report, the SVG shading and the packer's diagnostics.
//! Statistics follow numpy (`np.percentile`, `np.median`, `np.std`) so they match the referee.

use std::fmt;

use rayon::prelude::*;
use serde::Serialize;

use super::Mesh;

/// A target edge length h(x), as the size ratio takes it (shareable across threads).
pub type SizeFn<'a, const D: usize> = dyn Fn(&[f64; D]) -> f64 + Sync + 'a;

/// Elements per rayon task: below this, threads cost more than they save.
const PAR_CHUNK: usize = 4096;

/// The quality measures of one element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementQuality {
    /// Shortest edge over longest edge.
    pub tau: f64,
    /// Radius ratio, 1 for the regular simplex: 2 r_in / r_circ (2D), 3 r_in / r_circ (3D).
    pub q: f64,
    /// Smallest interior (2D) or dihedral (3D) angle, degrees.
    pub angle_min: f64,
    /// Largest interior (2D) or dihedral (3D) angle, degrees.
    pub angle_max: f64,
    /// Signed area (2D) or volume (3D).
    pub signed_measure: f64,
}

fn sub3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot3(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm3(a: [f64; 3]) -> f64 {
    dot3(a, a).sqrt()
}

/// The vertices padded to 3D on the stack (no allocation in the per-element hot loop).
fn pad3<const D: usize>(p: &[[f64; D]]) -> ([[f64; 3]; 4], usize) {
    assert!(
        p.len() <= 4,
        "a simplex of at most 4 vertices, got {}",
        p.len()
    );
    let mut out = [[0.0; 3]; 4];
    for (o, v) in out.iter_mut().zip(p) {
        o[..D.min(3)].copy_from_slice(&v[..D.min(3)]);
    }
    (out, p.len())
}

fn dist<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// Shortest edge over longest edge of a simplex given by its `D + 1` vertices (0 if degenerate).
pub fn element_tau<const D: usize>(p: &[[f64; D]]) -> f64 {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let l = dist(&p[i], &p[j]);
            lo = lo.min(l);
            hi = hi.max(l);
        }
    }
    if hi > 0.0 {
        lo / hi
    } else {
        0.0
    }
}

/// Radius ratio of a triangle (2D, 3 vertices) or tetrahedron (3D, 4 vertices), normalised to 1
/// for the regular simplex; 0 for a degenerate one. The orientation does not matter.
pub fn element_q<const D: usize>(p: &[[f64; D]]) -> f64 {
    let (v, n) = pad3(p);
    match n {
        3 => tri_q(&v),
        4 => tet_q(&v),
        n => panic!("element_q: a simplex has 3 or 4 vertices here, got {n}"),
    }
}

/// q = 2 r/R = 16 A^2 / (perimeter * la * lb * lc): no square roots of small differences.
fn tri_q(v: &[[f64; 3]]) -> f64 {
    let la = norm3(sub3(v[2], v[1]));
    let lb = norm3(sub3(v[0], v[2]));
    let lc = norm3(sub3(v[1], v[0]));
    let a = 0.5 * norm3(cross3(sub3(v[1], v[0]), sub3(v[2], v[0])));
    if a > 0.0 {
        16.0 * a * a / ((la + lb + lc) * la * lb * lc)
    } else {
        0.0
    }
}

/// q = 3 r_in / R with r_in = 3V/S and R from the products of opposite edges (as the referee).
fn tet_q(v: &[[f64; 3]]) -> f64 {
    let vol = signed_volume3(v).abs();
    if vol <= 0.0 {
        return 0.0;
    }
    let s: f64 = tet_face_normals(v).iter().map(|n| norm3(*n)).sum::<f64>() * 0.5;
    let l = |i: usize, j: usize| norm3(sub3(v[j], v[i]));
    let pa = l(0, 1) * l(2, 3);
    let pb = l(0, 2) * l(1, 3);
    let pc = l(0, 3) * l(1, 2);
    let prod = (pa + pb + pc) * (pa + pb - pc) * (pa - pb + pc) * (-pa + pb + pc);
    let r_circ = prod.max(0.0).sqrt() / (24.0 * vol);
    let r_in = 3.0 * vol / s;
    let q = 3.0 * r_in / r_circ;
    if q.is_finite() {
        q
    } else {
        0.0
    }
}

fn signed_volume3(v: &[[f64; 3]]) -> f64 {
    dot3(cross3(sub3(v[1], v[0]), sub3(v[2], v[0])), sub3(v[3], v[0])) / 6.0
}

/// Area vectors of the faces opposite vertices 0..4, pointing outward whatever the orientation.
fn tet_face_normals(v: &[[f64; 3]]) -> [[f64; 3]; 4] {
    let faces = [[1, 2, 3], [0, 2, 3], [0, 1, 3], [0, 1, 2]];
    let mut out = [[0.0; 3]; 4];
    for (k, f) in faces.iter().enumerate() {
        let n = cross3(sub3(v[f[1]], v[f[0]]), sub3(v[f[2]], v[f[0]]));
        let s = dot3(n, sub3(v[f[0]], v[k]));
        out[k] = if s < 0.0 { n.map(|x| -x) } else { n };
    }
    out
}

/// Smallest and largest interior angle of a triangle (2D) or dihedral angle of a tetrahedron
/// (3D), in degrees.
pub fn element_angles<const D: usize>(p: &[[f64; D]]) -> (f64, f64) {
    let (v, n) = pad3(p);
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut push = |c: f64| {
        let c = if c.is_nan() { 1.0 } else { c.clamp(-1.0, 1.0) };
        let a = c.acos().to_degrees();
        lo = lo.min(a);
        hi = hi.max(a);
    };
    match n {
        3 => {
            let la = norm3(sub3(v[2], v[1]));
            let lb = norm3(sub3(v[0], v[2]));
            let lc = norm3(sub3(v[1], v[0]));
            push((lb * lb + lc * lc - la * la) / (2.0 * lb * lc));
            push((la * la + lc * lc - lb * lb) / (2.0 * la * lc));
            push((la * la + lb * lb - lc * lc) / (2.0 * la * lb));
        }
        4 => {
            let n = tet_face_normals(&v).map(|n| {
                let l = norm3(n);
                n.map(|x| x / l)
            });
            for i in 0..4 {
                for j in i + 1..4 {
                    push(-dot3(n[i], n[j]));
                }
            }
        }
        k => panic!("element_angles: a simplex has 3 or 4 vertices here, got {k}"),
    }
    (lo, hi)
}

/// Signed area (3 vertices in 2D) or volume (4 vertices in 3D) of a simplex.
pub fn element_signed_measure<const D: usize>(p: &[[f64; D]]) -> f64 {
    let (v, n) = pad3(p);
    match n {
        3 => {
            0.5 * ((v[1][0] - v[0][0]) * (v[2][1] - v[0][1])
                - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]))
        }
        4 => signed_volume3(&v),
        k => panic!("element_signed_measure: a simplex has 3 or 4 vertices here, got {k}"),
    }
}

/// All measures of one element.
pub fn element_quality<const D: usize>(p: &[[f64; D]]) -> ElementQuality {
    let (angle_min, angle_max) = element_angles(p);
    ElementQuality {
        tau: element_tau(p),
        q: element_q(p),
        angle_min,
        angle_max,
        signed_measure: element_signed_measure(p),
    }
}

fn coords<const D: usize>(mesh: &Mesh<D>, e: usize) -> [[f64; D]; 4] {
    let mut out = [[0.0; D]; 4];
    for (k, &v) in mesh.element(e).iter().enumerate() {
        out[k] = mesh.nodes[v as usize];
    }
    out
}

/// The measures of every element, in element order (parallel, deterministic).
pub fn element_qualities<const D: usize>(mesh: &Mesh<D>) -> Vec<ElementQuality> {
    (0..mesh.n_elements())
        .into_par_iter()
        .with_min_len(PAR_CHUNK)
        .map(|e| element_quality(&coords(mesh, e)[..D + 1]))
        .collect()
}

/// q of every element, in element order.
pub fn element_qs<const D: usize>(mesh: &Mesh<D>) -> Vec<f64> {
    (0..mesh.n_elements())
        .into_par_iter()
        .with_min_len(PAR_CHUNK)
        .map(|e| element_q(&coords(mesh, e)[..D + 1]))
        .collect()
}

/// The unique edges of the mesh's elements as sorted node pairs, in increasing order.
pub fn unique_edges<const D: usize>(mesh: &Mesh<D>) -> Vec<[u32; 2]> {
    let mut keys: Vec<u64> = Vec::with_capacity(mesh.n_elements() * (D * (D + 1) / 2));
    for el in mesh.elements() {
        for i in 0..el.len() {
            for j in i + 1..el.len() {
                let (a, b) = (el[i].min(el[j]), el[i].max(el[j]));
                keys.push(((a as u64) << 32) | b as u64);
            }
        }
    }
    keys.par_sort_unstable();
    keys.dedup();
    keys.into_iter()
        .map(|k| [(k >> 32) as u32, k as u32])
        .collect()
}

/// `length / h(midpoint)` of every unique edge, in the order of [`unique_edges`].
pub fn edge_size_ratios<const D: usize>(mesh: &Mesh<D>, h: &SizeFn<'_, D>) -> Vec<f64> {
    unique_edges(mesh)
        .par_iter()
        .with_min_len(PAR_CHUNK)
        .map(|&[a, b]| {
            let (pa, pb) = (&mesh.nodes[a as usize], &mesh.nodes[b as usize]);
            let mut mid = [0.0; D];
            for k in 0..D {
                mid[k] = 0.5 * (pa[k] + pb[k]);
            }
            dist(pa, pb) / h(&mid)
        })
        .collect()
}

/// The numpy percentile (`method="linear"`) of sorted values, `p` in 0..=100; NaN when empty.
pub fn percentile_sorted(sorted: &[f64], p: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    let pos = p / 100.0 * (n - 1) as f64;
    let lo = (pos.floor() as usize).min(n - 1);
    let hi = (lo + 1).min(n - 1);
    let t = pos - lo as f64;
    let (a, b) = (sorted[lo], sorted[hi]);
    // numpy's _lerp switches end at t = 0.5 for accuracy; copying it gives the same bits.
    let d = b - a;
    let v = if t >= 0.5 {
        b - d * (1.0 - t)
    } else {
        a + d * t
    };
    if a == b {
        a
    } else {
        v
    }
}

/// The numpy median of sorted values; NaN when empty.
pub fn median_sorted(sorted: &[f64]) -> f64 {
    let n = sorted.len();
    match n {
        0 => f64::NAN,
        _ if n % 2 == 1 => sorted[n / 2],
        _ => (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0,
    }
}

/// min, 1st percentile, mean, median and max of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Distribution {
    /// Smallest value.
    pub min: f64,
    /// 1st percentile (numpy's linear interpolation).
    pub p01: f64,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Largest value.
    pub max: f64,
}

impl Distribution {
    /// The distribution of `values` (all NaN when empty).
    pub fn of(values: &[f64]) -> Self {
        let mut s = values.to_vec();
        s.par_sort_unstable_by(f64::total_cmp);
        Self::of_sorted(&s)
    }

    fn of_sorted(s: &[f64]) -> Self {
        let nan = f64::NAN;
        Distribution {
            min: s.first().copied().unwrap_or(nan),
            p01: percentile_sorted(s, 1.0),
            mean: mean(s),
            median: median_sorted(s),
            max: s.last().copied().unwrap_or(nan),
        }
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn fraction(v: &[f64], pred: impl Fn(f64) -> bool) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.iter().filter(|&&x| pred(x)).count() as f64 / v.len() as f64
}

/// Edge length over target size, over all unique edges.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct SizeRatio {
    /// Mean ratio.
    pub mean: f64,
    /// Population standard deviation (numpy's default `ddof=0`).
    pub std: f64,
    /// Smallest ratio.
    pub min: f64,
    /// Largest ratio.
    pub max: f64,
    /// Fraction of edges with ratio in [0.7, 1.4].
    #[serde(rename = "frac_in_0.7_1.4")]
    pub frac_in_07_14: f64,
}

impl SizeRatio {
    /// The statistics of a sample of ratios.
    pub fn of(r: &[f64]) -> Self {
        let m = mean(r);
        let var = if r.is_empty() {
            f64::NAN
        } else {
            r.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / r.len() as f64
        };
        SizeRatio {
            mean: m,
            std: var.sqrt(),
            min: r.iter().copied().fold(f64::INFINITY, f64::min),
            max: r.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            frac_in_07_14: fraction(r, |x| (0.7..=1.4).contains(&x)),
        }
    }
}

/// The `quality --json` object of docs/quality.md; `Display` gives the text table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QualityReport {
    /// Number of nodes.
    pub n_nodes: usize,
    /// Number of elements.
    pub n_elements: usize,
    /// Elements of non-positive signed area / volume.
    pub inverted: usize,
    /// Total area (2D) or volume (3D), the sum of absolute element measures.
    pub measure: f64,
    /// Shortest over longest edge.
    pub tau: Distribution,
    /// Normalised radius ratio.
    pub q: Distribution,
    /// Per-element smallest angle (interior in 2D, dihedral in 3D), degrees.
    pub angle_min: Distribution,
    /// Per-element largest angle, degrees.
    pub angle_max: Distribution,
    /// Fraction of elements with tau > 0.8.
    #[serde(rename = "frac_tau_gt_0.8")]
    pub frac_tau_gt_08: f64,
    /// Fraction of elements with tau > 0.9.
    #[serde(rename = "frac_tau_gt_0.9")]
    pub frac_tau_gt_09: f64,
    /// 2D: fraction of elements whose smallest angle is below 30 degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frac_angle_lt_30: Option<f64>,
    /// 3D: fraction of elements whose smallest dihedral angle is below 10 degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frac_dihedral_lt_10: Option<f64>,
    /// 3D: fraction of elements whose smallest dihedral angle is below 20 degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frac_dihedral_lt_20: Option<f64>,
    /// Edge length over h(midpoint), when a size field was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub size_ratio: Option<SizeRatio>,
    /// Histogram counts of tau over [0, 1] (text table only).
    #[serde(skip)]
    pub tau_histogram: Vec<usize>,
    /// Histogram counts of q over [0, 1] (text table only).
    #[serde(skip)]
    pub q_histogram: Vec<usize>,
}

/// Bins of the text histograms.
const HIST_BINS: usize = 10;

fn histogram01(sorted: &[f64]) -> Vec<usize> {
    let mut h = vec![0; HIST_BINS];
    for &x in sorted {
        let b = ((x * HIST_BINS as f64).floor().max(0.0) as usize).min(HIST_BINS - 1);
        h[b] += 1;
    }
    h
}

impl QualityReport {
    /// The report of `mesh`, with the size ratio when `h` is given.
    pub fn new<const D: usize>(mesh: &Mesh<D>, h: Option<&SizeFn<'_, D>>) -> Self {
        let eq = element_qualities(mesh);
        let pick = |f: fn(&ElementQuality) -> f64| -> Vec<f64> {
            let mut v: Vec<f64> = eq.iter().map(f).collect();
            v.par_sort_unstable_by(f64::total_cmp);
            v
        };
        let tau = pick(|e| e.tau);
        let q = pick(|e| e.q);
        let amin = pick(|e| e.angle_min);
        let amax = pick(|e| e.angle_max);
        let (is2, is3) = (D == 2, D == 3);
        QualityReport {
            n_nodes: mesh.nodes.len(),
            n_elements: eq.len(),
            inverted: eq.iter().filter(|e| e.signed_measure <= 0.0).count(),
            measure: eq.iter().map(|e| e.signed_measure.abs()).sum(),
            tau: Distribution::of_sorted(&tau),
            q: Distribution::of_sorted(&q),
            angle_min: Distribution::of_sorted(&amin),
            angle_max: Distribution::of_sorted(&amax),
            frac_tau_gt_08: fraction(&tau, |x| x > 0.8),
            frac_tau_gt_09: fraction(&tau, |x| x > 0.9),
            frac_angle_lt_30: is2.then(|| fraction(&amin, |x| x < 30.0)),
            frac_dihedral_lt_10: is3.then(|| fraction(&amin, |x| x < 10.0)),
            frac_dihedral_lt_20: is3.then(|| fraction(&amin, |x| x < 20.0)),
            size_ratio: h.map(|h| SizeRatio::of(&edge_size_ratios(mesh, h))),
            tau_histogram: histogram01(&tau),
            q_histogram: histogram01(&q),
        }
    }

    /// The report as one line of JSON (the `quality --json` output).
    pub fn to_json(&self) -> String {
        // Non-finite numbers (an empty mesh) become null, which serde_json does by itself.
        serde_json::to_string(self).expect("a QualityReport always serialises")
    }
}

impl fmt::Display for QualityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let dihedral = self.frac_dihedral_lt_10.is_some();
        writeln!(
            f,
            "nodes {}   elements {}   inverted {}   {} {:.6}",
            self.n_nodes,
            self.n_elements,
            self.inverted,
            if dihedral { "volume" } else { "area" },
            self.measure
        )?;
        writeln!(
            f,
            "{:<14}{:>10}{:>10}{:>10}{:>10}{:>10}",
            "", "min", "p01", "mean", "median", "max"
        )?;
        let (amin, amax) = if dihedral {
            ("dihedral min", "dihedral max")
        } else {
            ("angle min", "angle max")
        };
        for (name, d, prec) in [
            ("tau", &self.tau, 4),
            ("q", &self.q, 4),
            (amin, &self.angle_min, 2),
            (amax, &self.angle_max, 2),
        ] {
            writeln!(
                f,
                "{name:<14}{:>10.p$}{:>10.p$}{:>10.p$}{:>10.p$}{:>10.p$}",
                d.min,
                d.p01,
                d.mean,
                d.median,
                d.max,
                p = prec
            )?;
        }
        write!(
            f,
            "tau > 0.8: {:.2} %   tau > 0.9: {:.2} %",
            100.0 * self.frac_tau_gt_08,
            100.0 * self.frac_tau_gt_09
        )?;
        if let Some(x) = self.frac_angle_lt_30 {
            write!(f, "   angle < 30: {:.2} %", 100.0 * x)?;
        }
        if let (Some(a), Some(b)) = (self.frac_dihedral_lt_10, self.frac_dihedral_lt_20) {
            write!(
                f,
                "   dihedral < 10: {:.2} %   < 20: {:.2} %",
                100.0 * a,
                100.0 * b
            )?;
        }
        writeln!(f)?;
        if let Some(s) = &self.size_ratio {
            writeln!(
                f,
                "size ratio L/h: mean {:.4}  std {:.4}  min {:.4}  max {:.4}  in [0.7, 1.4]: {:.2} %",
                s.mean,
                s.std,
                s.min,
                s.max,
                100.0 * s.frac_in_07_14
            )?;
        }
        writeln!(f)?;
        // Columns: range (8), count (8), bar (30) for tau, then the same for q.
        writeln!(f, "{:17}{:<40}q", "", "tau")?;
        let width = 30usize;
        let peak = self
            .tau_histogram
            .iter()
            .chain(&self.q_histogram)
            .copied()
            .max()
            .unwrap_or(0)
            .max(1);
        let bar = |n: usize| {
            let w = (n * width).div_ceil(peak);
            format!("{:<w$}", "#".repeat(w), w = width)
        };
        for b in 0..self.tau_histogram.len().min(self.q_histogram.len()) {
            let lo = b as f64 / HIST_BINS as f64;
            let hi = (b + 1) as f64 / HIST_BINS as f64;
            let line = format!(
                "{lo:.1}-{hi:.1} {:>8} {} {:>8} {}",
                self.tau_histogram[b],
                bar(self.tau_histogram[b]),
                self.q_histogram[b],
                bar(self.q_histogram[b])
            );
            writeln!(f, "{}", line.trim_end())?;
        }
        Ok(())
    }
}
