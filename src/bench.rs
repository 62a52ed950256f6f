//! Benchmarks run by `geardyn bench`: every speed claim as a ratio against a reference timed in
//! the same invocation.
//!
//! Each engine module with a performance target contributes [`Case`]s through a
//! `bench_cases()` function; [`all_cases`] gathers them. [`comparisons`] pairs a case with its
//! reference (another case: the hand-written floor loop, the RK4 loop, the secant law, …) and
//! the target the issues set on their ratio. `geardyn bench` runs a case and its reference
//! interleaved (reference, case, case, reference, …, after one untimed warm-up of each) and
//! reports the median of the per-pair time ratios, with the machine (CPU model, cores) and the
//! load average before and after; `--baseline <binary>` adds the same case in another
//! `geardyn` binary (the previous release) as a reference, run interleaved as a child process
//! that times its own run. Absolute times are given as "on this machine" only.
//!
//! Adding a case: a `Case` in the module's `bench_cases()`; adding a claim on it: one
//! [`Compare`] line in [`comparisons`].

use std::time::Instant;

/// One benchmark: a workload and its absolute target on this machine, if any.
pub struct Case {
    /// Short name, e.g. "ste-table-paper".
    pub name: &'static str,
    /// What is measured, one line.
    pub what: &'static str,
    /// Target wall time on this machine (s), if DESIGN.md or an issue sets one.
    pub target: Option<f64>,
    /// The workload; returns a one-line note (e.g. throughput), printed beside the time.
    pub run: Box<dyn Fn() -> String>,
}

/// A target on the time ratio of a case to its reference measured in the same run.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum Target {
    /// The case's time at most this multiple of the reference's (1).
    TimeAtMost(f64),
    /// The case's speed (reference time over case time) at least this share of the
    /// reference's (1).
    SpeedAtLeast(f64),
}

impl Target {
    /// Whether the time ratio `ratio` (case / reference, 1) meets the target.
    pub fn met(&self, ratio: f64) -> bool {
        match *self {
            Target::TimeAtMost(t) => ratio <= t,
            Target::SpeedAtLeast(s) => 1.0 / ratio >= s,
        }
    }

    /// The target as printed, e.g. "time ≤ 1.50×" or "speed ≥ 85 %".
    pub fn describe(&self) -> String {
        match *self {
            Target::TimeAtMost(t) => format!("time ≤ {t:.2}×"),
            Target::SpeedAtLeast(s) => format!("speed ≥ {:.0} %", 100.0 * s),
        }
    }
}

/// What a case is compared with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reference {
    /// Another case, by name, timed interleaved with it.
    Case(&'static str),
    /// The case times its reference itself, interleaved, and prints the ratio in its note
    /// (what the reference is).
    InNote(&'static str),
}

impl Reference {
    /// The reference's name as listed.
    pub fn label(&self) -> String {
        match self {
            Reference::Case(c) => (*c).to_string(),
            Reference::InNote(what) => format!("(in the note: {what})"),
        }
    }
}

/// A speed claim: `case` against `reference` in the same run, with the target.
#[derive(Clone, Copy, Debug)]
pub struct Compare {
    /// The case measured.
    pub case: &'static str,
    /// Its reference.
    pub reference: Reference,
    /// The target on the ratio, if an issue sets one.
    pub target: Option<Target>,
    /// Where the claim comes from, one line.
    pub claim: &'static str,
}

/// Every speed claim of the engine: one line per claim (several may share a case).
pub fn comparisons() -> Vec<Compare> {
    use Reference::{Case as C, InNote};
    use Target::{SpeedAtLeast, TimeAtMost};
    let c = |case, reference, target, claim| Compare {
        case,
        reference,
        target,
        claim,
    };
    vec![
        c(
            "oned-runup-paper-summaries",
            C("oned-floor-summaries"),
            Some(SpeedAtLeast(0.85)),
            "issue 19: the 1D loop at ≥ 85 % of the hand-written floor, recording off",
        ),
        c(
            "oned-runup-paper",
            C("oned-floor-recording"),
            Some(SpeedAtLeast(0.75)),
            "issue 19: ≥ 75 % of the floor with force and DTE recording",
        ),
        c(
            "oned-runup-paper",
            C("oned-runup-paper-rk4"),
            None,
            "the exact-branch Newmark step against a plain RK4 loop of the same equation",
        ),
        c(
            "oned-runup-paper-friction",
            C("oned-runup-paper"),
            None,
            "issue 12: what tooth friction costs the 1D run-up",
        ),
        c(
            "oned-runup-paper-misaligned-fdf",
            C("oned-runup-paper-misaligned-secant"),
            Some(TimeAtMost(1.5)),
            "issue 12: the FDF law within 1.5× of the secant",
        ),
        c(
            "dyn3d-runup-paper-reduced",
            C("dyn3d-runup-paper-full"),
            None,
            "the pseudo-modal reduction against the full 3D model",
        ),
        c(
            "dyn3d-runup-paper-slices10",
            InNote("the single spring, 3 interleaved pairs"),
            Some(TimeAtMost(3.0)),
            "issue 12: 10 slices within 3× of the single spring",
        ),
        c(
            "fe-modes-sweep-1k",
            InNote("modes(6), and neighbouring n"),
            Some(TimeAtMost(2.0)),
            "issue 19: no step above 2× between neighbouring n",
        ),
        c(
            "fe-modes-sweep-3k",
            InNote("modes(6), and neighbouring n"),
            Some(TimeAtMost(2.0)),
            "issue 19: no step above 2× between neighbouring n",
        ),
        c(
            "fe-modes-sweep-10k",
            InNote("modes(6), and neighbouring n"),
            Some(TimeAtMost(2.0)),
            "issue 19: no step above 2× between neighbouring n",
        ),
        c(
            "fe-modes-every-n-1k",
            InNote("modes(6), and neighbouring n"),
            Some(TimeAtMost(2.0)),
            "issue 19: no step above 2× between neighbouring n",
        ),
        c(
            "batch-local-overhead",
            InNote("the studies' own time from their records"),
            None,
            "issue 18: per-case overhead of batch run --local",
        ),
    ]
}

/// Statistics of repeated timings (s).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Timing {
    /// Median (s).
    pub median: f64,
    /// Fastest (s).
    pub min: f64,
    /// Slowest (s).
    pub max: f64,
}

impl Timing {
    /// Median, min and max of `values` (at least one).
    pub fn of(values: &[f64]) -> Timing {
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        Timing {
            median: median_sorted(&v),
            min: v[0],
            max: v[v.len() - 1],
        }
    }
}

fn median_sorted(v: &[f64]) -> f64 {
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// A case against its reference in one run.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Ratio {
    /// The reference as listed.
    pub reference: String,
    /// Statistics of the per-pair time ratios case / reference (1).
    pub ratio: Timing,
    /// The reference's own times on this machine (s).
    pub reference_time: Timing,
    /// The target, if any.
    pub target: Option<Target>,
    /// Whether the median ratio meets the target.
    pub met: Option<bool>,
    /// The reference's last note.
    pub reference_note: String,
}

/// Timing of one case over several repeats, with its reference when it has one.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// Case name.
    pub name: String,
    /// Median wall time on this machine (s).
    pub median: f64,
    /// Fastest wall time on this machine (s).
    pub min: f64,
    /// Slowest wall time on this machine (s).
    pub max: f64,
    /// Number of timed repeats.
    pub repeats: usize,
    /// Absolute target on this machine (s), if any.
    pub target: Option<f64>,
    /// Note returned by the last run.
    pub note: String,
    /// The case against its reference, timed interleaved, when it has one.
    pub ratio: Option<Ratio>,
}

/// A workload to time: returns its wall time (s) and note.
pub type Timed<'a> = dyn Fn() -> (f64, String) + 'a;

/// Time `case` in-process: its wall time (s) and note.
pub fn time_case(case: &Case) -> (f64, String) {
    let t0 = Instant::now();
    let note = (case.run)();
    (t0.elapsed().as_secs_f64(), note)
}

/// Run `case` once untimed (warm-up), then `repeats` timed runs; returns their statistics.
pub fn measure(case: &Case, repeats: usize) -> Report {
    let _ = (case.run)();
    let mut times = Vec::with_capacity(repeats.max(1));
    let mut note = String::new();
    for _ in 0..repeats.max(1) {
        let (t, n) = time_case(case);
        times.push(t);
        note = n;
    }
    let t = Timing::of(&times);
    Report {
        name: case.name.to_string(),
        median: t.median,
        min: t.min,
        max: t.max,
        repeats: times.len(),
        target: case.target,
        note,
        ratio: None,
    }
}

/// Time `case` against `reference` interleaved: one untimed warm-up of the case (and of the
/// reference when `warm_reference`), then `repeats` pairs in alternating order (reference
/// first, then case first, …) so that a drift of the machine's speed cancels; the ratio of
/// each pair is case / reference.
pub fn measure_against(
    case: &Case,
    reference: &Timed,
    label: String,
    target: Option<Target>,
    repeats: usize,
    warm_reference: bool,
) -> Report {
    let _ = (case.run)();
    if warm_reference {
        let _ = reference();
    }
    let n = repeats.max(1);
    let (mut tc, mut tr, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let (mut note, mut ref_note) = (String::new(), String::new());
    for i in 0..n {
        let ((a, na), (b, nb)) = if i % 2 == 0 {
            let r = reference();
            (time_case(case), r)
        } else {
            let c = time_case(case);
            (c, reference())
        };
        tc.push(a);
        tr.push(b);
        ratios.push(a / b);
        (note, ref_note) = (na, nb);
    }
    let t = Timing::of(&tc);
    let ratio = Timing::of(&ratios);
    let met = target.map(|g| g.met(ratio.median));
    Report {
        name: case.name.to_string(),
        median: t.median,
        min: t.min,
        max: t.max,
        repeats: n,
        target: case.target,
        note,
        ratio: Some(Ratio {
            reference: label,
            ratio,
            reference_time: Timing::of(&tr),
            target,
            met,
            reference_note: ref_note,
        }),
    }
}

/// The same case in another `geardyn` binary (`--baseline`): one child run of
/// `<binary> bench <name> --repeats 1 --json <file>` and the time the child measured for the
/// case of exactly that name (s; its process start and warm-up excluded), with its note.
pub fn baseline_run(binary: &std::path::Path, name: &str) -> Result<(f64, String), String> {
    let file = std::env::temp_dir().join(format!(
        "geardyn-bench-baseline-{}-{name}.json",
        std::process::id()
    ));
    let out = std::process::Command::new(binary)
        .args(["bench", name, "--repeats", "1", "--json"])
        .arg(&file)
        .output()
        .map_err(|e| format!("cannot run the baseline {}: {e}", binary.display()))?;
    if !out.status.success() {
        return Err(format!(
            "the baseline {} failed: {}",
            binary.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    let text = std::fs::read_to_string(&file).map_err(|e| e.to_string())?;
    let _ = std::fs::remove_file(&file);
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    v.as_array()
        .and_then(|a| a.iter().find(|r| r["name"] == name))
        .and_then(|r| Some((r["median"].as_f64()?, r["note"].as_str()?.to_string())))
        .ok_or_else(|| format!("the baseline has no case `{name}`"))
}

/// The machine as printed beside the figures: CPU model and cores.
pub fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, m)| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cpu}, {cores} cores")
}

/// The 1-, 5- and 15-minute load averages (from /proc/loadavg), or "?" where unreadable.
pub fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|| "?".into())
}

/// All benchmark cases of the engine.
pub fn all_cases() -> Vec<Case> {
    let mut cases = Vec::new();
    cases.extend(crate::stiffness::bench_cases());
    cases.extend(crate::signal::bench_cases());
    cases.extend(crate::solve::oned::bench_cases());
    cases.extend(crate::solve::dynamics::bench_cases());
    cases.extend(crate::fe::bench_cases());
    cases.extend(crate::batch::bench::bench_cases());
    cases
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_comparison_names_existing_cases() {
        // A claim on a case that was renamed or removed would silently never be measured.
        let names: Vec<&str> = all_cases().iter().map(|c| c.name).collect();
        for c in comparisons() {
            assert!(names.contains(&c.case), "{}", c.case);
            if let Reference::Case(r) = c.reference {
                assert!(names.contains(&r), "{r}");
                assert_ne!(r, c.case);
            }
        }
    }

    #[test]
    fn targets_read_the_time_ratio_both_ways() {
        // 85 % of the reference's speed is a time ratio of 1/0.85 = 1.176…
        assert!(Target::SpeedAtLeast(0.85).met(1.17));
        assert!(!Target::SpeedAtLeast(0.85).met(1.18));
        assert!(Target::TimeAtMost(1.5).met(1.5));
        assert!(!Target::TimeAtMost(1.5).met(1.51));
        let t = Timing::of(&[3.0, 1.0, 2.0, 10.0]);
        assert_eq!((t.median, t.min, t.max), (2.5, 1.0, 10.0));
    }
}
