//! The benchmark cases of this stage, and numbers-only test fixtures (the two-stage train also
//! serves the 3D benchmarks of several meshes; the rest are built in test builds only).
//!
//! The benchmark builds the crate's one paper gearbox, `crate::examples::paper_gearbox`.
//!
//! The fixtures are `GearboxSpec`s written as plain numbers, so the FE and dynamics unit tests
//! do not depend on the geometry and contact stages they are not about: two 120-mm shafts of
//! 20 mm on end bearings (radial 1e9 N/m, the start bearing also axial 1e8 N/m), gears at
//! 40 mm with the paper pair's base radii and angles, a round transverse mean mesh stiffness
//! 5e8 N/m, gear blanks as steel disks of pitch diameter on a 20-mm bore, 100 N·m at the
//! input's start, a rigid brake at the output's end; and a two-stage train of the same pair.
//! They are not the paper's gearbox (that one has 5e8 N/m bearings and the LTCA stiffness).

use crate::bench::Case;
use crate::material::Material;
use crate::model::*;

/// Gear blank as a steel disk: (mass kg, polar kg·m², diametral kg·m²) of outer radius `r`,
/// bore radius `rb`, width `b` (m).
pub fn disk_blank(r: f64, rb: f64, b: f64, rho: f64) -> (f64, f64, f64) {
    let m = rho * std::f64::consts::PI * (r * r - rb * rb) * b;
    let ip = 0.5 * m * (r * r + rb * rb);
    let id = m * (3.0 * (r * r + rb * rb) + b * b) / 12.0;
    (m, ip, id)
}

/// The paper's helical pair as fixture mesh numbers: z 28/53, m_n 3.175 mm, α_n 20°, β 20°, x = 0.
/// Returns (mesh spec, pitch radius 1, pitch radius 2) for a given ψ (rad) and gear names.
pub fn fixture_mesh(
    name: &str,
    gear1: &str,
    gear2: &str,
    psi: f64,
) -> (MeshCouplingSpec, f64, f64) {
    let (z1, z2, mn) = (28.0, 53.0, 3.175e-3);
    let (an, beta) = (20f64.to_radians(), 20f64.to_radians());
    let at = (an.tan() / beta.cos()).atan();
    let mt = mn / beta.cos();
    let (r1, r2) = (z1 * mt / 2.0, z2 * mt / 2.0);
    let (rb1, rb2) = (r1 * at.cos(), r2 * at.cos());
    let bb = (beta.sin() * an.cos()).asin();
    let kt = 5e8;
    let spec = MeshCouplingSpec {
        name: name.into(),
        gear1: gear1.into(),
        gear2: gear2.into(),
        pinion_teeth: 28,
        base_radius1: rb1,
        base_radius2: rb2,
        pressure_angle: at,
        base_helix_angle: -bb,
        center_distance: r1 + r2,
        line_of_centers_angle: psi,
        mesh_stiffness: kt / (bb.cos() * bb.cos()),
        mesh_damping: 0.0,
        backlash: 0.0,
        driving: 1.0,
        contact_offset: 0.0,
        hub_compliance: 0.0,
    };
    (spec, r1, r2)
}

fn gear(name: &str, shaft: &str, pos: f64, r: f64) -> GearMount {
    let (m, ip, id) = disk_blank(r, 0.010, 0.026, 7850.0);
    GearMount {
        gear: name.into(),
        shaft: shaft.into(),
        position: pos,
        mass: m,
        polar_inertia: ip,
        diametral_inertia: id,
        face_width: 0.026,
    }
}

fn bearings_for(shaft: &str, len: f64) -> Vec<BearingSpec> {
    let mut a = BearingSpec::radial(&format!("{shaft}-A"), shaft, 0.0, 1e9);
    a.axial = 1e8;
    vec![
        a,
        BearingSpec::radial(&format!("{shaft}-B"), shaft, len, 1e9),
    ]
}

#[cfg(test)]
/// The two-shaft helical fixture (module doc) meshed to `element_length` (m).
pub fn fixture_gearbox(element_length: f64) -> GearboxSpec {
    let steel = Material::steel();
    let (mesh, r1, r2) = fixture_mesh("pair", "pinion", "wheel", 0.0);
    let mut bearings = bearings_for("input", 0.12);
    bearings.extend(bearings_for("output", 0.12));
    GearboxSpec {
        shafts: vec![
            ShaftSpec::uniform("input", 0.12, 0.02, steel.clone(), element_length),
            ShaftSpec::uniform("output", 0.12, 0.02, steel, element_length),
        ],
        gears: vec![
            gear("pinion", "input", 0.04, r1),
            gear("wheel", "output", 0.04, r2),
        ],
        bearings,
        meshes: vec![mesh],
        torques: vec![TorqueInput::new("input", 0.0, 100.0)],
        brakes: vec![BrakeSpec::rigid("output", 0.12)],
        ..Default::default()
    }
}

/// A two-stage fixture: input → intermediate (ψ = 0) → output (ψ = 60°), the paper's pair twice,
/// shafts 120/200/120 mm meshed to `element_length` (m).
pub fn fixture_two_stage(element_length: f64) -> GearboxSpec {
    let steel = Material::steel();
    let (m1, r1, r2) = fixture_mesh("stage1", "p1", "w1", 0.0);
    let (mut m2, _, _) = fixture_mesh("stage2", "p2", "w2", 60f64.to_radians());
    // the middle shaft turns about −z, so its pinion drives about −z
    m2.driving = -1.0;
    let mut bearings = bearings_for("input", 0.12);
    bearings.extend(bearings_for("middle", 0.2));
    bearings.extend(bearings_for("output", 0.12));
    GearboxSpec {
        shafts: vec![
            ShaftSpec::uniform("input", 0.12, 0.02, steel.clone(), element_length),
            ShaftSpec {
                name: "middle".into(),
                sections: vec![
                    SectionSpec {
                        length: 0.08,
                        outer_diameter: 0.025,
                        inner_diameter: 0.0,
                    },
                    SectionSpec {
                        length: 0.12,
                        outer_diameter: 0.03,
                        inner_diameter: 0.01,
                    },
                ],
                material: steel.clone(),
                element_length,
            },
            ShaftSpec::uniform("output", 0.12, 0.02, steel, element_length),
        ],
        gears: vec![
            gear("p1", "input", 0.04, r1),
            gear("w1", "middle", 0.05, r2),
            gear("p2", "middle", 0.15, r1),
            gear("w2", "output", 0.06, r2),
        ],
        bearings,
        meshes: vec![m1, m2],
        torques: vec![TorqueInput::new("input", 0.0, 100.0)],
        brakes: vec![BrakeSpec::rigid("output", 0.12)],
        ..Default::default()
    }
}

/// The paper gearbox (`crate::examples::paper_gearbox`) meshed to `element_length` (m),
/// assembled.
pub fn paper_system(element_length: f64) -> Result<super::System, String> {
    let pair = crate::examples::paper_pair(0.0).map_err(|e| e.to_string())?;
    let o = crate::examples::PaperOptions {
        element_length,
        ..Default::default()
    };
    let built = crate::examples::paper_gearbox(&pair, &o).map_err(|e| e.to_string())?;
    let spec = built.resolved_spec().map_err(|e| e.to_string())?;
    super::assemble(&spec).map_err(|e| e.to_string())
}

/// Mode counts of the modal sweep benchmarks (issue 19: n = 6…80, including the old cliff at 39).
pub const SWEEP_COUNTS: [usize; 12] = [6, 10, 16, 20, 30, 38, 39, 40, 50, 60, 70, 80];

/// Element lengths (m) of the modal sweep: about 1000, 3000 and 10 000 DOFs of the paper gearbox.
pub const SWEEP_SIZES: [(&str, f64); 3] = [("1k", 1.5e-3), ("3k", 0.5e-3), ("10k", 0.145e-3)];

/// Median wall time (s) of `modes(count)` on `sys` over `repeats` runs.
fn median_modes_time(sys: &super::System, count: usize, repeats: usize) -> Result<f64, String> {
    let mut t = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let t0 = std::time::Instant::now();
        crate::solve::modal::modes(sys, &crate::solve::modal::ModalParams::lowest(count))
            .map_err(|e| e.to_string())?;
        t.push(t0.elapsed().as_secs_f64());
    }
    t.sort_by(|a, b| a.total_cmp(b));
    Ok(t[t.len() / 2])
}

/// The 1-minute load average of the machine (from /proc/loadavg), or "?" where it cannot be read.
pub fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "?".into())
}

/// One modal sweep: modes(n) for every n of `counts` on the paper gearbox at
/// `element_length` (m), each the median of `repeats` runs, reported as ratios to modes(6) measured in
/// the same run, with the largest ratio between neighbouring n.
fn modal_sweep(element_length: f64, counts: &[usize], repeats: usize) -> String {
    let sys = match paper_system(element_length) {
        Ok(s) => s,
        Err(e) => return format!("failed: {e}"),
    };
    let load0 = load_average();
    let mut times = Vec::new();
    for &n in counts {
        match median_modes_time(&sys, n, repeats) {
            Ok(t) => times.push(t),
            Err(e) => return format!("failed at modes({n}): {e}"),
        }
    }
    let step = times
        .windows(2)
        .map(|w| (w[1] / w[0]).max(w[0] / w[1]))
        .fold(0.0, f64::max);
    let ratios: Vec<String> = counts
        .iter()
        .zip(&times)
        .map(|(n, t)| format!("{n}:{:.2}", t / times[0]))
        .collect();
    format!(
        "{} DOF; modes(6) {:.4} s on this machine; modes(n)/modes(6) {}; largest neighbour step {:.2}×; load {} → {}",
        sys.n_dof,
        times[0],
        ratios.join(" "),
        step,
        load0,
        load_average()
    )
}

/// Benchmark cases of the FE stage (DESIGN.md §6: 3D modes, 1000 DOF, 20 modes < 0.5 s; issue
/// 19: modes(n) smooth in n and the DOF count, 40 modes of 10 000 DOFs < 2 s).
pub fn bench_cases() -> Vec<Case> {
    let mut cases = vec![Case {
        name: "fe-modes-1000dof",
        what: "assemble the paper gearbox (crate::examples) at 1.5-mm elements (984 DOF) and compute 20 modes",
        target: Some(0.5),
        run: Box::new(|| {
            let built = crate::examples::paper_pair(0.0)
                .map_err(|e| e.to_string())
                .and_then(|pair| {
                    let o = crate::examples::PaperOptions {
                        element_length: 1.5e-3,
                        ..Default::default()
                    };
                    crate::examples::paper_gearbox(&pair, &o).map_err(|e| e.to_string())
                });
            let spec = match built.and_then(|b| b.resolved_spec().map_err(|e| e.to_string())) {
                Ok(s) => s,
                Err(e) => return format!("failed: {e}"),
            };
            match super::assemble(&spec).and_then(|s| {
                let m =
                    crate::solve::modal::modes(&s, &crate::solve::modal::ModalParams::lowest(20))?;
                Ok((s.n_dof, m))
            }) {
                Ok((n, m)) => format!(
                    "{n} DOF, f1 = {:.1} Hz, f20 = {:.1} Hz",
                    m.modes[0].frequency, m.modes[19].frequency
                ),
                Err(e) => format!("failed: {e}"),
            }
        }),
    }];
    cases.push(Case {
        name: "fe-modes-10k-40",
        what: "40 modes of the paper gearbox at 0.145-mm elements (about 10 000 DOF), assembled beforehand",
        target: Some(2.0),
        run: Box::new(|| {
            thread_local! {
                static SYS: Result<super::System, String> = paper_system(SWEEP_SIZES[2].1);
            }
            SYS.with(|sys| match sys {
                Ok(sys) => match crate::solve::modal::modes(
                    sys,
                    &crate::solve::modal::ModalParams::lowest(40),
                ) {
                    Ok(m) => format!(
                        "{} DOF, f1 = {:.1} Hz, f40 = {:.1} Hz, load {}",
                        sys.n_dof,
                        m.modes[0].frequency,
                        m.modes[39].frequency,
                        load_average()
                    ),
                    Err(e) => format!("failed: {e}"),
                },
                Err(e) => format!("failed: {e}"),
            })
        }),
    });
    for (tag, h) in SWEEP_SIZES {
        cases.push(Case {
            name: match tag {
                "1k" => "fe-modes-sweep-1k",
                "3k" => "fe-modes-sweep-3k",
                _ => "fe-modes-sweep-10k",
            },
            what: "modes(n), n = 6…80, on the paper gearbox (1k/3k/10k DOF): middle of 5 solves per n, ratios to modes(6) in the same run",
            target: None,
            run: Box::new(move || modal_sweep(h, &SWEEP_COUNTS, 5)),
        });
    }
    cases.push(Case {
        name: "fe-modes-every-n-1k",
        what: "modes(n) for every n = 6…80 on the paper gearbox at 1.5-mm elements (984 DOF): middle of 7 solves per n, ratios to modes(6) in the same run",
        target: None,
        run: Box::new(|| {
            let counts: Vec<usize> = (6..=80).collect();
            modal_sweep(SWEEP_SIZES[0].1, &counts, 7)
        }),
    });
    cases
}
