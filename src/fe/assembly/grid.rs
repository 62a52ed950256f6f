//! The node grid of each shaft and the cross-section of each element.
//!
//! Each shaft is cut at its ends, at section changes and at every item position (gears,
//! bearings, masses, torques, brakes, loads); each piece is divided into equal elements no
//! longer than the shaft's `element_length`. An element takes the section containing its
//! midpoint, so section changes always fall on element boundaries.

use crate::fe::timoshenko::Section;
use crate::model::GearboxSpec;

/// Positions (m) of the items of one kind on the shaft named `shaft`.
fn positions_on<'a, T>(
    items: &'a [T],
    shaft: &'a str,
    at: impl Fn(&T) -> (&str, f64) + 'a,
) -> impl Iterator<Item = f64> + 'a {
    items
        .iter()
        .map(at)
        .filter(move |p| p.0 == shaft)
        .map(|p| p.1)
}

/// Axial node positions (m) of shaft `s`, from 0 to its length, in increasing order.
pub(super) fn shaft_grid(spec: &GearboxSpec, s: usize) -> Vec<f64> {
    let sh = &spec.shafts[s];
    let name = sh.name.as_str();
    let len = sh.length();
    let mut keys = vec![0.0, len];
    let mut acc = 0.0;
    for sec in &sh.sections {
        acc += sec.length;
        keys.push(acc.min(len));
    }
    keys.extend(positions_on(&spec.gears, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.extend(positions_on(&spec.bearings, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.extend(positions_on(&spec.masses, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.extend(positions_on(&spec.torques, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.extend(positions_on(&spec.brakes, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.extend(positions_on(&spec.loads, name, |i| {
        (i.shaft.as_str(), i.position)
    }));
    keys.iter_mut().for_each(|k| *k = k.clamp(0.0, len));
    keys.sort_by(|a, b| a.total_cmp(b));
    let tol = 1e-9 * len;
    keys.dedup_by(|a, b| (*a - *b).abs() <= tol);
    if let Some(last) = keys.last_mut() {
        *last = len;
    }
    let mut grid = vec![0.0];
    for w in keys.windows(2) {
        let piece = w[1] - w[0];
        let ne = ((piece / sh.element_length) * (1.0 - 1e-12))
            .ceil()
            .max(1.0) as usize;
        for k in 1..=ne {
            grid.push(w[0] + piece * k as f64 / ne as f64);
        }
    }
    grid
}

/// The cross-section of shaft `s` at axial position `z` (m): the first section ending at or
/// after `z`, or the last one.
pub(super) fn section_at(spec: &GearboxSpec, s: usize, z: f64) -> Section {
    let secs = &spec.shafts[s].sections;
    let mut acc = 0.0;
    let sec = secs
        .iter()
        .find(|sec| {
            acc += sec.length;
            z <= acc
        })
        .unwrap_or(&secs[secs.len() - 1]);
    Section {
        outer_diameter: sec.outer_diameter,
        inner_diameter: sec.inner_diameter,
    }
}
