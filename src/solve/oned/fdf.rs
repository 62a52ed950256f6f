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
}

impl FdfMesh {
    /// The law of `law` with the linear back flank `back` when given.
    pub(crate) fn new(law: &ForceDeflection, back: Option<Law>) -> FdfMesh {
        FdfMesh {
            top: law.rows() as i32 + 1,
            law: law.clone(),
            back,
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
        let o = contact_pwl::step(xt + g, self.w, &p, |s| {
            let g = fdf.seg(s, c, b, phase, torque);
            if FRIC && s > 0 {
                g.scaled(fx)
            } else {
                g
            }
        });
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
            let (f1, v1) = if o.s > 0 {
                let gp = fdf.seg(o.s, c, b, phase, torque);
                (gp.force(o.r), gp.potential(o.r))
            } else {
                (o.f, o.v)
            };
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
