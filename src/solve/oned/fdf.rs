//! The force–deflection (FDF) mesh law in the 1D step (THEORY.md §A.9).
//!
//! The drive flank's force is F(h, φ), h = δ − b, from [`ForceDeflection`]; the back flank
//! mirrors it (−F(−δ − b, φ)) or, when the model gives `back_stiffness`, is the linear spring
//! k_b(φ)·(δ + b). The step is the Newmark predictor–corrector of [`super::newmark`] with the
//! exact piecewise-linear solve of `crate::solve::contact_pwl` in place of the three-branch one:
//! trapezoidal on a segment, the discrete gradient across segments, the parametric work of the
//! moving breakpoints booked in the audit. The FDF takes no STE displacement excitation (e ≡ 0).

use super::newmark::{Coef, Out, State, Sums};
use super::prepare::{Law, Mesh};
use crate::solve::contact::Prev;
use crate::solve::contact_pwl::{self, PwlPrev, RSeg};
use crate::stiffness::ForceDeflection;

/// The FDF law prepared for the step loop.
#[derive(Clone, Debug)]
pub(crate) struct FdfMesh {
    /// The drive flank's law.
    pub law: ForceDeflection,
    /// The back flank's linear stiffness when given (else the mirrored FDF).
    pub back: Option<Law>,
    /// Index of the extrapolated segment above the last row (N + 1).
    pub top: i32,
    /// The drive segments packed for the same-segment step: for segment j = 1..=N+1 at phase
    /// sample k, `drive[(j − 1)·n + k]` = [h_a, h_b, V_a] (m, m, J): its lower knot's approach,
    /// its upper knot's (for the extrapolated segment N+1 the point 2h_N − h_{N−1}, one
    /// segment-N width above h_N) and the potential at h_a. Knot values are linear in the
    /// STE, so their phase interpolation is the law's (THEORY.md §A.9).
    drive: Vec<[f64; 3]>,
    /// Per drive segment j: [F_a, F_b − F_a] (N), its lower knot's force and its force rise.
    rise: Vec<[f64; 2]>,
}

/// A drive segment at one phase, as the same-segment step reads it: approach h_a (m) and width
/// Δh (m) of the segment, potential V_a (J) and force F_a (N) at h_a, force rise ΔF (N); the
/// slope is ΔF/Δh, never formed on that path.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Drive {
    /// Approach at the lower knot h_a (m).
    pub h0: f64,
    /// Segment width Δh (m).
    pub dh: f64,
    /// Potential at h_a (J).
    pub v0: f64,
    /// Force at h_a (N).
    pub f0: f64,
    /// Force rise over the segment ΔF (N).
    pub df: f64,
}

impl FdfMesh {
    /// The law of `law` with the linear back flank `back` when given.
    pub(crate) fn new(law: &ForceDeflection, back: Option<Law>) -> FdfMesh {
        let (rows, n) = (law.rows(), law.n);
        let knot = |i: usize, k: usize| {
            if i == 0 {
                (0.0, 0.0, 0.0)
            } else {
                let o = (i - 1) * n + k;
                (law.approach[o], law.potential[o], law.forces[i - 1])
            }
        };
        let mut drive = Vec::with_capacity((rows + 1) * n);
        let mut rise = Vec::with_capacity(rows + 1);
        for j in 1..=rows + 1 {
            let (a, b) = if j > rows {
                (rows, rows + 1)
            } else {
                (j - 1, j)
            };
            for k in 0..n {
                let (ha, va, _) = knot(a, k);
                let hb = if j > rows {
                    2.0 * ha - knot(rows - 1, k).0
                } else {
                    knot(b, k).0
                };
                drive.push([ha, hb, va]);
            }
            let fa = knot(a, 0).2;
            let df = if j > rows {
                fa - knot(rows - 1, 0).2
            } else {
                knot(b, 0).2 - fa
            };
            rise.push([fa, df]);
        }
        FdfMesh {
            top: rows as i32 + 1,
            law: law.clone(),
            back,
            drive,
            rise,
        }
    }

    /// Drive segment `s` ≥ 1 at phase cell `c` from [`ForceDeflection::cell`].
    #[inline(always)]
    pub(crate) fn drive(&self, s: i32, c: (usize, usize, f64)) -> Drive {
        let j = s as usize - 1;
        let row = &self.drive[j * self.law.n..(j + 1) * self.law.n];
        let (a, b) = (row[c.0], row[c.1]);
        let h0 = a[0] + c.2 * (b[0] - a[0]);
        let h1 = a[1] + c.2 * (b[1] - a[1]);
        let [f0, df] = self.rise[j];
        Drive {
            h0,
            dh: h1 - h0,
            v0: a[2] + c.2 * (b[2] - a[2]),
            f0,
            df,
        }
    }

    /// Segment `s` in the relative deflection r at phase cell `c` (phase `phase`, torque
    /// `torque` for a linear back flank), dead-zone half-width `b` (m).
    #[inline(always)]
    pub(crate) fn seg(
        &self,
        s: i32,
        c: (usize, usize, f64),
        b: f64,
        phase: f64,
        torque: f64,
    ) -> RSeg {
        if s == 0 {
            return RSeg::dead_zone(b);
        }
        if s < 0 {
            if let Some(kb) = &self.back {
                return RSeg {
                    lo: f64::NEG_INFINITY,
                    hi: -b,
                    ra: -b,
                    fa: 0.0,
                    va: 0.0,
                    k: kb.eval(phase, torque),
                };
            }
            let g = self.law.segment((-s) as usize, c);
            return RSeg {
                lo: -b - g.h1,
                hi: -b - g.h0,
                ra: -b - g.h0,
                fa: -g.f0,
                va: g.v0,
                k: g.k,
            };
        }
        let g = self.law.segment(s as usize, c);
        RSeg {
            lo: b + g.h0,
            hi: b + g.h1,
            ra: b + g.h0,
            fa: g.f0,
            va: g.v0,
            k: g.k,
        }
    }

    /// Force (N), potential (J) and segment of the deflection `r` (m) at `phase`, `torque`.
    pub(crate) fn state(&self, r: f64, phase: f64, torque: f64, b: f64) -> PwlPrev {
        let c = self.law.cell(phase);
        let mut s = 0;
        while r > self.seg(s, c, b, phase, torque).hi {
            s += 1;
        }
        while r < self.seg(s, c, b, phase, torque).lo {
            s -= 1;
        }
        let g = self.seg(s, c, b, phase, torque);
        PwlPrev {
            r,
            f: g.force(r),
            v: g.potential(r),
            s,
        }
    }

    /// Static deflection δ (m) under the static force `force` (N) at `phase`, `torque` (the
    /// drive flank's force, F/(1 + Λ) with tooth friction: the caller divides).
    pub(crate) fn static_deflection(&self, phase: f64, torque: f64, force: f64, b: f64) -> f64 {
        if force > 0.0 {
            b + self.law.approach_at(phase, force)
        } else if force < 0.0 {
            match &self.back {
                Some(kb) => -b + force / kb.eval(phase, torque),
                None => -b - self.law.approach_at(phase, -force),
            }
        } else {
            0.0
        }
    }

    /// Smallest and largest slope of both flanks (N/m).
    pub(crate) fn slope_range(&self, back: (f64, f64)) -> (f64, f64) {
        let (lo, hi) = self.law.slope_range();
        match self.back {
            Some(_) => (lo.min(back.0), hi.max(back.1)),
            None => (lo, hi),
        }
    }
}

impl Coef {
    /// One Newmark step with the FDF law to a time with mesh phase `phase`, torque `torque`
    /// (N·m) and static force `force` (N); `VAR` as in [`Coef::step`]; `FRIC` true when the
    /// model has tooth friction (THEORY.md §A.11, "With the FDF law").
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn step_fdf<const VAR: bool, const FRIC: bool>(
        &self,
        mesh: &Mesh,
        fdf: &FdfMesh,
        st: &mut State,
        sums: &mut Sums,
        phase: f64,
        torque: f64,
        force: f64,
    ) -> Out {
        let xt = st.x + self.dt * st.v + self.quarter * st.a;
        let vt = st.v + self.half * st.a;
        let mut g = self.w * (force - self.c * vt);
        if st.q != 0.0 {
            g = self.w * (force - self.c * vt + st.q);
        }
        let b = mesh.b;
        let c = fdf.law.cell(phase);
        // Tooth friction (§A.11): the DTE equation carries (1 + Λ(φ))·F(h, φ) on the drive flank,
        // again a monotone piecewise-linear law of the deflection at the new phase (every drive
        // segment scaled by 1 + Λ₊, Λ₊ known from the phase): the same exact solve runs on it.
        // Its start is the equation's force fₙ + Λₙfₙ; `fx` = 1 folds away without friction.
        let (lam, loss) = if FRIC {
            mesh.friction_rows(phase)
        } else {
            (0.0, 0.0)
        };
        let fx = 1.0 + lam;
        let p = PwlPrev {
            r: st.prev.r,
            f: if FRIC { st.prev.f + st.fl } else { st.prev.f },
            v: st.v_mesh,
            s: st.seg,
        };
        let big_s = xt + g;
        // The same-segment step on a drive segment, in its fraction q = (r − r_a)/Δh (§A.9): the
        // trapezoidal root z = (S − r_a − w·F_a)/(1 + wk) with k = ΔF/Δh is q·Δh,
        // q = (S − r_a − w·F_a)/(Δh + w·ΔF), and it stays on the segment when 0 ≤ q ≤ 1 (q ≥ 0
        // above the last row): one division and no slope; the same root, force and potential as
        // `contact_pwl::step` (to roundoff). Otherwise (segment changes, the dead zone, the back
        // flank) the general solve.
        let fast = if st.seg > 0 {
            let d = fdf.drive(st.seg, c);
            let (fa, va, df) = if FRIC {
                (d.f0 * fx, d.v0 * fx, d.df * fx)
            } else {
                (d.f0, d.v0, d.df)
            };
            let ra = b + d.h0;
            let q = (big_s - ra - self.w * fa) / (d.dh + self.w * df);
            if q >= 0.0 && (q <= 1.0 || st.seg == fdf.top) {
                let z = q * d.dh;
                let r = ra + z;
                let f = fa + q * df;
                let v = va + (fa + 0.5 * q * df) * z;
                let fbar = 0.5 * (p.f + f);
                let o = contact_pwl::PwlStep {
                    r,
                    f,
                    v,
                    s: st.seg,
                    fbar,
                    par: v - p.v - fbar * (r - p.r),
                    cross: false,
                    sn: st.seg,
                };
                // The physical law's force and potential (the equation's without friction).
                let phys = if FRIC {
                    let f1 = d.f0 + q * d.df;
                    (f1, d.v0 + (d.f0 + 0.5 * q * d.df) * z)
                } else {
                    (f, v)
                };
                Some((o, phys))
            } else {
                None
            }
        } else {
            None
        };
        let (o, phys) = match fast {
            Some(x) => x,
            None => {
                let o = contact_pwl::step(big_s, self.w, &p, |s| {
                    let g = fdf.seg(s, c, b, phase, torque);
                    if FRIC && s > 0 {
                        g.scaled(fx)
                    } else {
                        g
                    }
                });
                let phys = if FRIC && o.s > 0 {
                    let gp = fdf.seg(o.s, c, b, phase, torque);
                    (gp.force(o.r), gp.potential(o.r))
                } else {
                    (o.f, o.v)
                };
                (o, phys)
            }
        };
        let u = o.r - xt;
        let (x0, v0) = (st.x, st.v);
        st.a = u * self.a0;
        st.x = xt + u;
        st.v = vt + self.half * st.a;
        // The carried force difference q = f* − f (§E.4), of the equation's forces: on a
        // segment f* follows the trapezoidal rule (q₊ = −qₙ); across segments f*₊ = 2f̄ − f*ₙ.
        if o.cross {
            st.q = 2.0 * o.fbar - p.f - st.q - o.f;
        } else if st.q != 0.0 {
            st.q = -st.q;
        }
        // The physical mesh: force f₊, potential V₊(r₊) and parametric work P, and the
        // friction's work on the DTE −(f̄_eq − f̄)·Δx with f̄ the physical law's average force
        // (the trapezoidal ½(fₙ + f₊) on a segment, the discrete gradient of V₊ across
        // segments): f̄·Δr + P = V₊(r₊) − Vₙ(rₙ) as without friction, so the audit closes.
        let (f1, v1, par) = if FRIC {
            let (f1, v1) = phys;
            let dr = o.r - p.r;
            let (fbar, par) = if o.cross {
                let vn = fdf.seg(o.sn, c, b, phase, torque).potential(p.r);
                let fbar = if dr != 0.0 {
                    (v1 - vn) / dr
                } else {
                    fdf.seg(o.sn, c, b, phase, torque).force(p.r)
                };
                (fbar, vn - p.v)
            } else {
                let fbar = 0.5 * (st.prev.f + f1);
                (fbar, v1 - p.v - fbar * dr)
            };
            sums.fric -= (o.fbar - fbar) * (st.x - x0);
            st.fl = o.f - f1;
            (f1, v1, par)
        } else {
            (o.f, o.v, o.par)
        };
        // Twice the parametric work (halved in [`Coef::audit`]), the load's work by parts and
        // the damping loss, as in the three-branch step.
        sums.par2 += 2.0 * par;
        if VAR && force != st.force {
            sums.w_in -= 0.5 * (x0 + st.x) * (force - st.force);
            st.force = force;
        }
        if self.c != 0.0 {
            let rel2 = v0 + st.v;
            sums.rel2 += rel2 * rel2;
        }
        let contact = o.s.signum() as i8;
        st.prev = Prev {
            r: o.r,
            f: f1,
            s: contact,
        };
        st.seg = o.s;
        st.v_mesh = v1;
        Out {
            delta: o.r,
            elastic: f1,
            total: f1 + self.c * st.v,
            contact,
            loss,
        }
    }
}

/// The warning of a run whose mesh force passed the table's largest row in `beyond` of its
/// `steps` steps, reaching `f_max` (N): the last segment was extrapolated there.
pub(crate) fn range_warning(fdf: &FdfMesh, beyond: usize, steps: usize, f_max: f64) -> String {
    let (lo, hi) = fdf.law.torque_range();
    let rb = fdf.law.base_radius;
    format!(
        "law \"fdf\": the mesh force passed the STE table's largest row ({} N·m, {:.0} N) in {beyond} of {steps} steps, up to {:.0} N (≙ {:.1} N·m); the table covers {lo}–{hi} N·m and its last segment's slope was extrapolated there: add rows up to at least {:.0} N·m for the law to hold",
        hi,
        fdf.law.max_force(),
        f_max,
        f_max * rb,
        (f_max * rb * 1.2).ceil()
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::table::PhaseTable;

    #[test]
    fn packed_drive_segments_are_the_law_s_segments() {
        // Three rows over 4 phases (a hardening law): at any phase, every packed drive segment
        // (the extrapolated one included) has the law's lower knot, slope ΔF/Δh, force and
        // potential at the lower knot, and for the rows its upper knot: the same linear
        // interpolations of the same numbers, so 1e-14 relative (a few roundings).
        let t = PhaseTable::new(
            vec![50.0, 100.0, 200.0],
            4,
            vec![
                1e-6, 1.2e-6, 0.9e-6, 1.1e-6, 1.6e-6, 1.9e-6, 1.5e-6, 1.7e-6, 2.6e-6, 2.9e-6,
                2.4e-6, 2.8e-6,
            ],
        )
        .unwrap();
        let law = ForceDeflection::new(&t, 0.05).unwrap();
        let m = FdfMesh::new(&law, None);
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-14 * a.abs().max(b.abs()).max(1e-300);
        for phase in [0.0, 0.1, 0.37, 0.5, 0.74, 0.99] {
            let c = law.cell(phase);
            for j in 1..=m.top {
                let (d, g) = (m.drive(j, c), law.segment(j as usize, c));
                assert!(close(d.h0, g.h0), "{phase} {j}: h0 {} {}", d.h0, g.h0);
                assert!(close(d.df / d.dh, g.k), "{phase} {j}: k");
                assert!(
                    close(d.f0, g.f0) && close(d.v0, g.v0),
                    "{phase} {j}: f0, v0"
                );
                if j < m.top {
                    assert!(close(d.h0 + d.dh, g.h1), "{phase} {j}: h1");
                } else {
                    assert!(g.h1.is_infinite());
                }
            }
        }
    }
}
