//! The prism of a 2D polygon with holes swept in z: the polygon is validated as a `Domain2`
//! (so its errors are the 2D ones), then its loops become the bottom and top facets and each
//! edge a vertical side face, all planar by construction.

use super::domain::Domain2;
use super::domain3::Domain3;
use super::polygon::signed_area;
use crate::{Error, Result};

/// The loops of a polygon with holes, each with its markers (edge numbers 1, 2, ... on the outer
/// loop and 0 on the holes by default) and its name under `prefix` for error messages
/// (`prefix.outer`, `prefix.holes[k]`): the problem file's inline polygon, and the extruded one.
pub type MarkedLoops = (Vec<Vec<[f64; 2]>>, Vec<Vec<i32>>, Vec<String>);

/// See [`MarkedLoops`]; a marker list whose length does not match its loop is an error naming it.
pub fn marked_loops(
    prefix: &str,
    outer: Vec<[f64; 2]>,
    markers: Option<Vec<i32>>,
    holes: Vec<Vec<[f64; 2]>>,
    hole_markers: Option<Vec<Vec<i32>>>,
) -> Result<MarkedLoops> {
    let n = outer.len();
    let markers = markers.unwrap_or_else(|| (1..=n as i32).collect());
    if markers.len() != n {
        return Err(Error::input(format!(
            "{prefix}.markers: {} markers for {n} edges",
            markers.len()
        )));
    }
    let hm = hole_markers.unwrap_or_default();
    if hm.len() > holes.len() {
        return Err(Error::input(format!(
            "{prefix}.hole_markers: {} lists for {} holes",
            hm.len(),
            holes.len()
        )));
    }
    let mut names = vec![format!("{prefix}.outer")];
    let mut loops = vec![outer];
    let mut marks = vec![markers];
    for (k, h) in holes.into_iter().enumerate() {
        let m = hm.get(k).cloned().unwrap_or_else(|| vec![0; h.len()]);
        if m.len() != h.len() {
            return Err(Error::input(format!(
                "{prefix}.hole_markers[{k}]: {} markers for {} edges",
                m.len(),
                h.len()
            )));
        }
        names.push(format!("{prefix}.holes[{k}]"));
        loops.push(h);
        marks.push(m);
    }
    Ok((loops, marks, names))
}

pub(super) fn extrude(
    outer: Vec<[f64; 2]>,
    markers: Option<Vec<i32>>,
    holes: Vec<Vec<[f64; 2]>>,
    hole_markers: Option<Vec<Vec<i32>>>,
    height: f64,
    bottom_marker: Option<i32>,
    top_marker: Option<i32>,
) -> Result<Domain3> {
    if !(height > 0.0 && height.is_finite()) {
        return Err(Error::input(format!(
            "geometry.extrude.height = {height}: must be a positive length"
        )));
    }
    let n = outer.len();
    let (loops, marks, names) =
        marked_loops("geometry.extrude", outer, markers, holes, hole_markers)?;
    Domain2::from_named_loops(loops.clone(), marks.clone(), &names)?;
    let m: usize = loops.iter().map(Vec::len).sum();
    let mut vertices: Vec<[f64; 3]> = loops.iter().flatten().map(|p| [p[0], p[1], 0.0]).collect();
    vertices.extend(loops.iter().flatten().map(|p| [p[0], p[1], height]));
    let mut facets: Vec<(Vec<Vec<u32>>, i32)> = Vec::new();
    // each loop's vertex indices at z = 0, run so that the domain is on their left (outer loop
    // counter-clockwise, holes clockwise): the top facet's loops, outward
    let mut top: Vec<Vec<u32>> = Vec::new();
    let mut start = 0u32;
    for (k, lp) in loops.iter().enumerate() {
        let len = lp.len() as u32;
        let left = (signed_area(lp) > 0.0) == (k == 0);
        for i in 0..len {
            let (a, b) = (start + i, start + (i + 1) % len);
            let (a, b) = if left { (a, b) } else { (b, a) };
            let up = m as u32;
            facets.push((vec![vec![a, b, b + up, a + up]], marks[k][i as usize]));
        }
        let mut ids: Vec<u32> = (start..start + len).collect();
        if !left {
            ids.reverse();
        }
        top.push(ids);
        start += len;
    }
    let bottom: Vec<Vec<u32>> = top
        .iter()
        .map(|l| l.iter().rev().copied().collect())
        .collect();
    let up: Vec<Vec<u32>> = top
        .iter()
        .map(|l| l.iter().map(|&v| v + m as u32).collect())
        .collect();
    facets.push((bottom, bottom_marker.unwrap_or(n as i32 + 1)));
    facets.push((up, top_marker.unwrap_or(n as i32 + 2)));
    Domain3::from_facets(vertices, facets)
}
