//! The exact step solve of a piecewise-linear force–deflection mesh law with its energy-
//! consistent segment changes (THEORY.md §A.9 and §E.4), for the FDF law
//! ([`crate::stiffness::ForceDeflection`]).
//!
//! The mesh force over the relative deflection r is a monotone piecewise-linear function at each
//! phase: segment 0 the dead zone |r| ≤ b, segments 1, 2, … the drive flank's FDF segments,
//! −1, −2, … the back flank's; its potential V(r) is convex and piecewise quadratic. A segment
//! is handed to the solver in r as [`RSeg`]: force f_a + k(r − r_a), potential
//! v_a + (f_a + ½k(r − r_a))(r − r_a) on [lo, hi].
//!
//! A step from (rₙ, fₙ, Vₙ) solves, as the linear law of `crate::solve::contact` does,
//! r + w·f̃(r) = S with w > 0 the step's compliance and S the deflection at zero elastic force:
//!
//! * **Same segment.** The trapezoidal rule f̃ = f₊(r) on the start's segment (its breakpoints
//!   at the new phase): one linear equation. When its root lies in that segment the step stays
//!   there; its average force ½(fₙ + f₊) is the discrete gradient of the segment's quadratic,
//!   and the change of the law with the phase does the parametric work
//!   P = V₊(r₊) − Vₙ(rₙ) − ½(fₙ + f₊)(r₊ − rₙ) (for a linear spring ½(f₊hₙ − fₙh₊), as in
//!   §E.4).
//! * **Segment change** (an impact, a separation, or a load that passes a table row). The
//!   discrete gradient of the potential at the new phase, f̄(r) = (V₊(r) − V₊(rₙ))/(r − rₙ),
//!   with f̃ = 2f̄ − fₙ, and the parametric work P = V₊(rₙ) − Vₙ(rₙ) booked as the change of the
//!   law at fixed deflection. f̄ is the slope of a chord of a convex function, so the left side
//!   r + w(2f̄(r) − fₙ) increases strictly: its sign at the segment ends (walked from rₙ in the
//!   root's direction) finds the root's segment, where (r − rₙ) × the equation is one quadratic.
//!
//! Either way the mesh does exactly f̄·Δr + P = V₊(r₊) − Vₙ(rₙ): the energy audit closes to
//! roundoff. No iteration.

/// One segment of the mesh law at one phase in the relative deflection r (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RSeg {
    /// Lower end (m; −∞ for the last back-flank segment).
    pub lo: f64,
    /// Upper end (m; +∞ for the last drive-flank segment).
    pub hi: f64,
    /// Reference deflection r_a (m).
    pub ra: f64,
    /// Force at r_a (N).
    pub fa: f64,
    /// Potential at r_a (J).
    pub va: f64,
    /// Slope df/dr (N/m).
    pub k: f64,
}

impl RSeg {
    /// The dead zone |r| ≤ `b` (m).
    #[inline(always)]
    pub(crate) fn dead_zone(b: f64) -> RSeg {
        RSeg {
            lo: -b,
            hi: b,
            ra: 0.0,
            fa: 0.0,
            va: 0.0,
            k: 0.0,
        }
    }

    /// The segment with its force, potential and slope scaled by `factor` (1), its ends kept:
    /// the drive flank of the DTE equation (1 + Λ)·f under tooth friction (THEORY.md §A.11).
    #[inline(always)]
    pub(crate) fn scaled(self, factor: f64) -> RSeg {
        RSeg {
            fa: self.fa * factor,
            va: self.va * factor,
            k: self.k * factor,
            ..self
        }
    }

    /// Force of the segment's line at `r` (N).
    #[inline(always)]
    pub(crate) fn force(&self, r: f64) -> f64 {
        self.fa + self.k * (r - self.ra)
    }

    /// Potential of the segment's quadratic at `r` (J).
    #[inline(always)]
    pub(crate) fn potential(&self, r: f64) -> f64 {
        let z = r - self.ra;
        self.va + (self.fa + 0.5 * self.k * z) * z
    }
}

/// The mesh at the start of a step: deflection (m), force (N), potential (J), segment.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct PwlPrev {
    /// Relative deflection rₙ (m).
    pub r: f64,
    /// Physical elastic force fₙ (N).
    pub f: f64,
    /// Potential Vₙ(rₙ) (J).
    pub v: f64,
    /// Segment: 0 dead zone, > 0 drive flank, < 0 back flank.
    pub s: i32,
}

/// What a step solved: the end state, the average force and the parametric work.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PwlStep {
    /// Deflection r₊ (m).
    pub r: f64,
    /// Physical elastic force f₊ (N).
    pub f: f64,
    /// Potential V₊(r₊) (J).
    pub v: f64,
    /// Segment of r₊.
    pub s: i32,
    /// Average force of the step f̄ (N): ½(fₙ + f₊) on a segment, the discrete gradient else.
    pub fbar: f64,
    /// Parametric work of the step P (J).
    pub par: f64,
    /// True when the step changed segment (f̃ = 2f̄ − fₙ).
    pub cross: bool,
    /// Segment holding rₙ at the new phase (the start's segment on a same-segment step): the
    /// caller's physical law evaluates V₊(rₙ) there when the solve ran on a scaled law (tooth
    /// friction, THEORY.md §A.11).
    pub sn: i32,
}

/// Solve r + w·f̃(r) = `big_s` from `p` with the law's segments at the new phase `seg(s)`
/// (w > 0 the step's compliance, m/N; see the module documentation).
#[inline(always)]
pub(crate) fn step(big_s: f64, w: f64, p: &PwlPrev, seg: impl Fn(i32) -> RSeg) -> PwlStep {
    let g = seg(p.s);
    let r = (big_s - w * (g.fa - g.k * g.ra)) / (1.0 + w * g.k);
    if r >= g.lo && r <= g.hi {
        let f = g.force(r);
        let v = g.potential(r);
        let fbar = 0.5 * (p.f + f);
        return PwlStep {
            r,
            f,
            v,
            s: p.s,
            fbar,
            par: v - p.v - fbar * (r - p.r),
            cross: false,
            sn: p.s,
        };
    }
    cross(big_s, w, p, seg)
}

/// The segment-changing step of [`step`] (cold: impacts, separations, rows passed).
#[cold]
#[inline(never)]
fn cross(big_s: f64, w: f64, p: &PwlPrev, seg: impl Fn(i32) -> RSeg) -> PwlStep {
    // The segment holding rₙ at the new phase (the breakpoints move with the phase).
    let (mut j, mut g) = (p.s, seg(p.s));
    while p.r > g.hi {
        j += 1;
        g = seg(j);
    }
    while p.r < g.lo {
        j -= 1;
        g = seg(j);
    }
    let sn = j;
    let vn = g.potential(p.r);
    let fn_ = g.force(p.r);
    let ph = big_s + w * p.f;
    // The left side L(r) = r − p̂ + 2w·f̄(r) at r = rₙ (f̄ → f₊(rₙ)); its sign gives the direction.
    let l0 = p.r - ph + 2.0 * w * fn_;
    let up = l0 < 0.0;
    if l0 != 0.0 {
        loop {
            let edge = if up { g.hi } else { g.lo };
            if !edge.is_finite() {
                break;
            }
            let dz = edge - p.r;
            if (up && dz > 0.0) || (!up && dz < 0.0) {
                let l = edge - ph + 2.0 * w * (g.potential(edge) - vn) / dz;
                if (up && l >= 0.0) || (!up && l <= 0.0) {
                    break;
                }
            }
            j += if up { 1 } else { -1 };
            g = seg(j);
        }
    }
    // In segment g about rₙ: V₊(r) − V₊(rₙ) = A + B·z + ½k·z², z = r − rₙ, with A = 0 when rₙ
    // lies in g. Then z·L = (1 + wk)z² + (rₙ − p̂ + 2wB)z + 2wA = 0.
    let a_ = g.potential(p.r) - vn;
    let b_ = g.force(p.r);
    let qa = 1.0 + w * g.k;
    let qb = p.r - ph + 2.0 * w * b_;
    let qc = 2.0 * w * a_;
    let (zlo, zhi) = (g.lo - p.r, g.hi - p.r);
    let z = if l0 == 0.0 {
        0.0
    } else if qc == 0.0 {
        -qb / qa
    } else {
        let disc = (qb * qb - 4.0 * qa * qc).max(0.0);
        let t = -0.5 * (qb + qb.signum() * disc.sqrt());
        let (z1, z2) = if t != 0.0 {
            (t / qa, qc / t)
        } else {
            (0.0, 0.0)
        };
        // The root on the walked side inside the segment (the other is spurious); roundoff
        // may put it a hair outside: take the nearer one.
        let dist = |z: f64| {
            let side = if (up && z > 0.0) || (!up && z < 0.0) {
                0.0
            } else {
                z.abs() + 1.0
            };
            side + (zlo - z).max(0.0) + (z - zhi).max(0.0)
        };
        if dist(z1) <= dist(z2) {
            z1
        } else {
            z2
        }
    };
    let z = z.clamp(zlo, zhi);
    let r = p.r + z;
    let f = g.force(r);
    let fbar = if z != 0.0 {
        b_ + 0.5 * g.k * z + a_ / z
    } else {
        fn_
    };
    PwlStep {
        r,
        f,
        v: vn + fbar * z,
        s: j,
        fbar,
        par: vn - p.v,
        cross: true,
        sn,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hardening three-segment drive flank, a linear back flank and a dead zone: a law
    /// with every kind of segment change.
    fn law(b: f64, scale: f64) -> impl Fn(i32) -> RSeg {
        move |s: i32| {
            let knots = [(0.0, 0.0), (1e-5, 500.0), (2e-5, 1500.0)];
            match s {
                0 => RSeg::dead_zone(b),
                1 | 2 => {
                    let (h0, f0) = knots[s as usize - 1];
                    let (h1, f1) = knots[s as usize];
                    let k = scale * (f1 - f0) / (h1 - h0);
                    let v0 = if s == 1 {
                        0.0
                    } else {
                        0.5 * scale * 500.0 * 1e-5
                    };
                    RSeg {
                        lo: b + h0,
                        hi: b + h1,
                        ra: b + h0,
                        fa: scale * f0,
                        va: v0,
                        k,
                    }
                }
                3 => RSeg {
                    lo: b + 2e-5,
                    hi: f64::INFINITY,
                    ra: b + 2e-5,
                    fa: scale * 1500.0,
                    va: scale * (0.5 * 500.0 * 1e-5 + 0.5 * (500.0 + 1500.0) * 1e-5),
                    k: scale * 1e8,
                },
                _ => RSeg {
                    lo: f64::NEG_INFINITY,
                    hi: -b,
                    ra: -b,
                    fa: 0.0,
                    va: 0.0,
                    k: scale * 7e7,
                },
            }
        }
    }

    /// The segment and the exact force and potential of r for a law.
    fn eval(r: f64, seg: &impl Fn(i32) -> RSeg) -> (i32, f64, f64) {
        let mut s = 0;
        while r > seg(s).hi {
            s += 1;
        }
        while r < seg(s).lo {
            s -= 1;
        }
        (s, seg(s).force(r), seg(s).potential(r))
    }

    #[test]
    fn steps_agree_with_bisection_and_conserve_the_energy() {
        // Random starts and targets over every segment, with the law changing between the
        // start's phase (scale 1) and the step's (scale s₊): the closed-form root must equal a
        // 200-halving bisection of the left side L(r) (defined from f̄ by its formula) to 1e-12
        // of the deflection scale (roundoff of one quadratic), and f̄·Δr + P must equal
        // V₊(r₊) − Vₙ(rₙ) to 1e-12 of the energy scale (the definition of the scheme).
        let mut rnd = crate::solve::contact::uniform_source(0x9e3779b97f4a7c15u64);
        let (mut crossings, mut same) = (0, 0);
        for _ in 0..4000 {
            let b = 1e-5 * rnd();
            let old = law(b, 1.0);
            let scale = 0.8 + 0.4 * rnd();
            let new = law(b, scale);
            let w = 1e-8 * (0.01 + rnd());
            let rn = 8e-5 * (rnd() - 0.4);
            let (s, f, v) = eval(rn, &old);
            let p = PwlPrev { r: rn, f, v, s };
            let big_s = 1.2e-4 * (rnd() - 0.4);
            let o = step(big_s, w, &p, &new);
            let (_, _, vn_new) = eval(rn, &new);
            let lhs = |r: f64| {
                let (_, f1, v1) = eval(r, &new);
                if o.cross {
                    let fbar = if r != rn {
                        (v1 - vn_new) / (r - rn)
                    } else {
                        eval(rn, &new).1
                    };
                    r + w * (2.0 * fbar - f)
                } else {
                    r + w * f1
                }
            };
            let (mut lo, mut hi) = (-1e-2, 1e-2);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if lhs(mid) > big_s {
                    hi = mid
                } else {
                    lo = mid
                }
            }
            let scale_r = rn.abs() + big_s.abs() + b;
            assert!(
                (o.r - lo).abs() < 1e-12 * scale_r,
                "r {} vs bisection {lo}",
                o.r
            );
            let (s1, f1, v1) = eval(o.r, &new);
            assert!(
                s1 == o.s || (o.r - new(o.s).lo).abs() < 1e-18 || (o.r - new(o.s).hi).abs() < 1e-18
            );
            assert!((o.f - f1).abs() < 1e-9 * (f1.abs() + 1.0));
            let e_scale = v1.abs() + v.abs() + 1e-12;
            assert!(
                (o.fbar * (o.r - rn) + o.par - (v1 - v)).abs() < 1e-12 * e_scale,
                "energy {} vs {}",
                o.fbar * (o.r - rn) + o.par,
                v1 - v
            );
            if o.cross {
                crossings += 1
            } else {
                same += 1
            }
        }
        assert!(
            crossings > 1000 && same > 500,
            "{crossings} crossings, {same} same"
        );
    }
}
