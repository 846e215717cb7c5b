//! Insertion order: a biased randomized insertion order (BRIO, Amenta, Choi and Rote 2003) whose
//! rounds are each sorted along a 3D Hilbert curve, as CGAL's `spatial_sort` and geogram do.
//! Randomness between rounds bounds the expected cavity sizes; the curve inside a round keeps
//! consecutive points close, so the walk from the last tet is short and the memory stays warm.

use rayon::prelude::*;

/// Bits per coordinate of the Hilbert key: 2^48 cells are far finer than any point spacing
/// that matters for locality.
const BITS: u32 = 16;

/// The first BRIO round is at most this large; each later round doubles the points inserted.
const FIRST_ROUND: usize = 4096;

/// splitmix64: a tiny seeded generator, so the order is a function of the input alone.
pub(crate) struct SplitMix(pub u64);

impl SplitMix {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// Skilling's transform ("Programming the Hilbert curve", 2004) from axes to the curve index:
/// the one-point reference of [`hilbert_keys4`], which the tests hold it to.
#[cfg(test)]
fn hilbert_key(mut x: [u32; 3]) -> u64 {
    let m = 1u32 << (BITS - 1);
    let mut q = m;
    // Branch-free: on random points the branches of the textbook loop mispredict half the
    // time, which made the keys cost more than the sort.
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            let set = 0u32.wrapping_sub(u32::from(x[i] & q != 0));
            let t = (x[0] ^ x[i]) & p & !set;
            x[0] ^= (p & set) | t;
            x[i] ^= t;
        }
        q >>= 1;
    }
    for i in 1..3 {
        x[i] ^= x[i - 1];
    }
    let mut t = 0;
    let mut q = m;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2] & q != 0));
        q >>= 1;
    }
    for v in x.iter_mut() {
        *v ^= t;
    }
    let mut key = 0u64;
    for b in (0..BITS).rev() {
        for v in &x {
            key = (key << 1) | u64::from((v >> b) & 1);
        }
    }
    key
}

/// [`hilbert_key`] of four points at once, `x[axis][lane]`: the same operations lane by lane,
/// which the compiler turns into SIMD (the keys cost as much as a third of the sort).
fn hilbert_keys4(mut x: [[u32; 4]; 3]) -> [u64; 4] {
    let m = 1u32 << (BITS - 1);
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            for l in 0..4 {
                let set = 0u32.wrapping_sub(u32::from(x[i][l] & q != 0));
                let t = (x[0][l] ^ x[i][l]) & p & !set;
                x[0][l] ^= (p & set) | t;
                x[i][l] ^= t;
            }
        }
        q >>= 1;
    }
    for i in 1..3 {
        for l in 0..4 {
            x[i][l] ^= x[i - 1][l];
        }
    }
    let mut t = [0u32; 4];
    let mut q = m;
    while q > 1 {
        for l in 0..4 {
            t[l] ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2][l] & q != 0));
        }
        q >>= 1;
    }
    let mut key = [0u64; 4];
    for l in 0..4 {
        let v = [x[0][l] ^ t[l], x[1][l] ^ t[l], x[2][l] ^ t[l]];
        let mut k = 0u64;
        for b in (0..BITS).rev() {
            for c in &v {
                k = (k << 1) | u64::from((c >> b) & 1);
            }
        }
        key[l] = k;
    }
    key
}

/// The smallest and largest coordinate of `points` on each axis.
pub(crate) fn bounding_box(points: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// Hilbert keys of all points, quantized in their common bounding box.
fn keys(points: &[[f64; 3]]) -> Vec<u64> {
    keys_in(points, 0.0)
}

/// Hilbert keys on another curve: the cube of the bounding box is doubled and shifted down by
/// `shift` times its side, so the curve's cells, and the borders of runs along it, fall
/// elsewhere (a parallel pass after the first, as HXT moves its partitions).
pub(crate) fn shifted_keys(points: &[[f64; 3]], shift: f64) -> Vec<u64> {
    keys_in(points, shift)
}

fn keys_in(points: &[[f64; 3]], shift: f64) -> Vec<u64> {
    let (mut lo, hi) = bounding_box(points);
    // One scale for all axes keeps the curve's cells cubic.
    let mut ext = (0..3).map(|k| hi[k] - lo[k]).fold(0.0f64, f64::max);
    if shift != 0.0 {
        lo = lo.map(|l| l - shift * ext);
        ext *= 2.0;
    }
    let scale = if ext > 0.0 {
        ((1u64 << BITS) - 1) as f64 / ext
    } else {
        0.0
    };
    let mut out = vec![0u64; points.len()];
    out.par_chunks_mut(1024)
        .zip(points.par_chunks(1024))
        .for_each(|(out, pts)| {
            for (o, p) in out.chunks_mut(4).zip(pts.chunks(4)) {
                let mut x = [[0u32; 4]; 3];
                for (l, p) in p.iter().enumerate() {
                    for k in 0..3 {
                        x[k][l] = ((p[k] - lo[k]) * scale) as u32;
                    }
                }
                let key = hilbert_keys4(x);
                o.copy_from_slice(&key[..o.len()]);
            }
        });
    out
}

/// Indices of `points` in Hilbert order (ties by index, so the order is deterministic).
pub fn hilbert_order(points: &[[f64; 3]]) -> Vec<u32> {
    let mut pairs: Vec<(u64, u32)> = keys(points).into_iter().zip(0..).collect();
    pairs.par_sort_unstable();
    pairs.into_iter().map(|p| p.1).collect()
}

/// Indices of `points` in BRIO order: a seeded shuffle cut into rounds growing eightfold (the
/// last round holds seven eighths of the points), each round sorted along the Hilbert curve.
pub fn brio_order(points: &[[f64; 3]], seed: u64) -> Vec<u32> {
    brio_rounds(points, seed).order
}

/// A BRIO order with its rounds and the Hilbert keys it sorted by.
pub struct Brio {
    /// Indices of the points in insertion order.
    pub order: Vec<u32>,
    /// Round `r` is `order[ends[r]..ends[r + 1]]`; `ends` starts at 0 and ends at n.
    pub ends: Vec<usize>,
    /// `keys[i]`: the Hilbert key of point `order[i]`, ascending within each round.
    pub keys: Vec<u64>,
}

/// [`brio_order`], keeping the rounds and the keys.
pub fn brio_rounds(points: &[[f64; 3]], seed: u64) -> Brio {
    let n = points.len();
    let keys = keys(points);
    let mut idx: Vec<u32> = (0..n as u32).collect();
    let mut rng = SplitMix(seed);
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        idx.swap(i, j);
    }
    let mut ends = vec![n];
    let mut m = n;
    while m > FIRST_ROUND {
        m /= 8;
        ends.push(m);
    }
    ends.push(0);
    ends.reverse();
    let mut sorted = vec![0u64; n];
    for w in ends.windows(2) {
        // Sorting (key, index) pairs in place beats sorting indices by a key looked up at
        // every comparison: no random access during the sort.
        let mut pairs: Vec<(u64, u32)> = idx[w[0]..w[1]]
            .iter()
            .map(|&i| (keys[i as usize], i))
            .collect();
        pairs.par_sort_unstable();
        for ((d, k), p) in idx[w[0]..w[1]]
            .iter_mut()
            .zip(&mut sorted[w[0]..w[1]])
            .zip(&pairs)
        {
            *d = p.1;
            *k = p.0;
        }
    }
    Brio {
        order: idx,
        ends,
        keys: sorted,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hilbert_is_a_curve() {
        // Consecutive cells of a 4x4x4 grid along the curve are face neighbours.
        let mut cells = Vec::new();
        for x in 0..4u32 {
            for y in 0..4u32 {
                for z in 0..4u32 {
                    let s = 1 << (BITS - 2);
                    cells.push((hilbert_key([x * s, y * s, z * s]), [x, y, z]));
                }
            }
        }
        cells.sort();
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|k| w[0].1[k].abs_diff(w[1].1[k])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0].1, w[1].1);
        }
    }

    #[test]
    fn four_lanes_match_one() {
        let mut s = 9u64;
        for _ in 0..2000 {
            let mut x = [[0u32; 4]; 3];
            for a in x.iter_mut() {
                for v in a.iter_mut() {
                    s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
                    *v = (s >> 40) as u32 & 0xFFFF;
                }
            }
            let k = hilbert_keys4(x);
            for l in 0..4 {
                assert_eq!(k[l], hilbert_key([x[0][l], x[1][l], x[2][l]]));
            }
        }
    }

    #[test]
    fn brio_is_a_permutation() {
        let pts: Vec<[f64; 3]> = (0..10000)
            .map(|i| [i as f64, (i * 7 % 13) as f64, 0.5])
            .collect();
        let mut o = brio_order(&pts, 1);
        o.sort();
        assert!(o.iter().enumerate().all(|(i, &v)| i as u32 == v));
    }
}
