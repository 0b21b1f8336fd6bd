//! The prose of each finding in report.md: its comparisons, its open checks and the
//! explanation of its verdict from the study's own numbers.

use super::super::findings::{Finding, Verdict};
use super::super::{CaseResult, ErrorKind, StudyResults};

/// What decides `f`: its comparisons with their margins (up to 8; beyond that, those that
/// did not hold and how many did).
pub(super) fn comparisons(f: &Finding) -> String {
    const SHOWN: usize = 8;
    if f.checks.len() <= SHOWN {
        let all: Vec<&str> = f.checks.iter().map(|c| c.text.as_str()).collect();
        return format!("Decided by: {}.", all.join("; "));
    }
    let open: Vec<&str> = f.open_checks().map(|c| c.text.as_str()).collect();
    let held = f.checks.len() - open.len();
    if open.is_empty() {
        format!("Decided by {held} comparisons, every one held.")
    } else {
        format!(
            "Decided by {} comparisons; {held} held, the others: {}.",
            f.checks.len(),
            open.join("; ")
        )
    }
}

/// The comparisons of `f` with the verdict `v`, each with its numbers and margins.
pub(super) fn open_checks(f: &Finding, v: Verdict) -> String {
    f.checks
        .iter()
        .filter(|c| c.verdict == v)
        .map(|c| c.text.as_str())
        .collect::<Vec<_>>()
        .join("; ")
}

/// Our reading of a disagreement, with this study's numbers: what the numbers say, and the
/// most likely reason where several findings share it.
pub(super) fn explanation(id: &str, s: &StudyResults) -> (String, Option<String>) {
    use super::super::findings::{MUCH as much, added_force_rms, planet_mean_force, spread};
    use ErrorKind::*;
    let n4 = s.normal(4);
    let case = |kind, size| s.get(4, kind, size);
    let ratio = |e: Option<&CaseResult>, carrier: bool| match (e, n4) {
        (Some(e), Some(n)) => {
            let st = |r: &CaseResult| {
                if carrier {
                    r.metrics.carrier.mean
                } else {
                    r.metrics.sun.mean
                }
            };
            format!("×{:.1}", st(e) / st(n))
        }
        _ => "(not run)".into(),
    };
    // Why the error-to-normal ratios of the sun and carrier forces stay small.
    let normal_sun = || match n4 {
        Some(n) => {
            let planet = planet_mean_force(n);
            let added: Vec<String> = [SunPosition, SunRunout, RingPosition]
                .iter()
                .filter_map(|&k| case(k, 25e-6))
                .map(|e| format!("{:.0} N ({})", added_force_rms(e, n, false), e.case.name()))
                .collect();
            format!(
                "in this model the normal 4-planet sun force is not small: {:.0} N mean, {:.1}% of \
                 a planet's {planet:.0} N. The unequal spacing leaves a net mesh force at the mesh \
                 harmonics, and the third ({:.0} Hz) lies between the 4-planet planet mode and the \
                 sun's translational modes (1.72–1.77 kHz, docs/modes.md), which amplify it. A \
                 25 µm error adds a sun force of {} rms (vector difference to normal), of the \
                 order of that normal force, so the ratio of the means stays below ×{much}. How large \
                 the resonant normal force is, is what the time step gets least right (the \
                 committed sweep, tests/data/dt_sweep.json: the nominal 4-planet sun mean at 5e-5 s \
                 is about half its 1e-6 s value) and depends on how the carrier is held, which \
                 the paper does not give; its text gives no normal-case magnitudes to compare \
                 with. The sensitivity table (below, unless `--no-sensitivity`) reruns the study \
                 with the carrier on a bearing.",
                n.metrics.sun.mean,
                100.0 * n.metrics.sun.mean / planet,
                3.0 * n.series.mesh_frequency,
                added.join(", ")
            )
        }
        None => "the normal 4-planet case was not run.".into(),
    };
    match id {
        "sunpos4-much-higher" | "sunrunout-higher" => {
            let kind = if id == "sunpos4-much-higher" {
                SunPosition
            } else {
                SunRunout
            };
            (
                format!(
                    "sun mean {} and carrier mean {} of normal at 25 µm ({} and {} at 50 µm)",
                    ratio(case(kind, 25e-6), false),
                    ratio(case(kind, 25e-6), true),
                    ratio(case(kind, 50e-6), false),
                    ratio(case(kind, 50e-6), true),
                ),
                Some(normal_sun()),
            )
        }
        "several-fold" => (
            "the errors do add sun and carrier forces in proportion to their size \
             (position-proportional, runout-proportional), but not several times the normal ones"
                .into(),
            Some(normal_sun()),
        ),
        "sun-stress-largest" => {
            let worst = s
                .results
                .iter()
                .map(|r| {
                    let m = &r.metrics;
                    let other = m
                        .planet_abs_stress
                        .iter()
                        .copied()
                        .fold(m.ring_abs_stress, f64::max);
                    (m.sun_abs_stress / other, r)
                })
                .fold(None, |b: Option<(f64, &CaseResult)>, x| match b {
                    Some(b) if b.0 <= x.0 => Some(b),
                    _ => Some(x),
                });
            let below = s
                .results
                .iter()
                .filter(|r| {
                    let m = &r.metrics;
                    m.planet_abs_stress.iter().any(|&p| p > m.sun_abs_stress)
                        || m.ring_abs_stress > m.sun_abs_stress
                })
                .count();
            (
                match worst {
                    Some((q, r)) => format!(
                        "in {below} of the {} cases another gear's largest fillet stress exceeds \
                         the sun's; the least sun / other ratio is ×{q:.3} ({}: sun {:.1} MPa, \
                         ring {:.1} MPa, planets {} MPa). The paper's reason (the sun's teeth mesh \
                         most often) concerns fatigue cycles, not the size of the stress; the size \
                         depends on each gear's fillet, which follows from cutters the paper does \
                         not give (our hob addendum and tip radius are estimates, DESIGN.md §3), \
                         and on its rim",
                        s.results.len(),
                        r.case.name(),
                        r.metrics.sun_abs_stress * 1e-6,
                        r.metrics.ring_abs_stress * 1e-6,
                        r.metrics
                            .planet_abs_stress
                            .iter()
                            .map(|v| format!("{:.1}", v * 1e-6))
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    None => "no case was run".into(),
                },
                None,
            )
        }
        "normal4-phases" => (
            match n4 {
                Some(n) => {
                    let share = |k: f64| {
                        100.0
                            * super::super::findings::harmonic_share(
                                &n.series.planets[0],
                                n.series.dt,
                                k * n.series.mesh_frequency,
                                1,
                            )
                    };
                    format!(
                        "the planet forces move together: of planet 1's force variance {:.0}% is at \
                         the mesh frequency, {:.0}% at twice and {:.0}% at three times it, and the \
                         correlations say that ripple is nearly in step on all four planets. Why the \
                         unequal spacing shifts it so little (the mesh phases the geometry command \
                         lists put planet 2's sun mesh 0.857 cycle after planet 1's, so their 2 f_m \
                         ripples would be 0.29 of a period apart) we have not traced; the paper \
                         shows its planets out of phase (Fig. 2)",
                        share(1.0),
                        share(2.0),
                        share(3.0)
                    )
                }
                None => "the case was not run".into(),
            },
            None,
        ),
        "planetrunout-sun-carrier" => (
            "the sun and carrier forces under planet runout do fall to zero (planetrunout-zero \
             holds), but their swing is about that of the other errors that move the sun against \
             the ring (sun and ring position and runout), not three times it: those errors reach \
             similar peaks and never fall to zero, so the paper's \"much larger\" needs the other \
             errors' sun and carrier forces to swing little, which in this model they do not \
             (their peak-to-peak is of the order of their mean, see the table)"
                .into(),
            None,
        ),
        "sunthick4-symmetric-phases" => (
            "the sun's erroneous quarter meets p1 and p3 half a sun revolution (relative to the \
             carrier) apart, so their carrier-rate modulations are alike only if the response \
             repeats every half revolution; the correlations below 0.8 say that in this model it \
             only partly does (the run of 7 of 27 teeth is not a quarter exactly, and the \
             4-planet spacing is unequal)"
                .into(),
            None,
        ),
        "sunpos4-planets-same" => (
            match case(SunPosition, 25e-6) {
                Some(e) => {
                    let p = &e.metrics.planets;
                    let p2p = |i: usize| p.get(i).map_or(0.0, |st| st.peak_to_peak);
                    let pair = |a: usize, b: usize| 100.0 * spread(&[p2p(a), p2p(b)]);
                    format!(
                        "the means agree; the peak-to-peak values come in pairs, planets 1 and 3 \
                     ({:.0} and {:.0} N, {:.1}% apart) and planets 2 and 4 ({:.0} and {:.0} N, \
                     {:.1}% apart), and the pairs are {:.1}% apart, against the 5% of every \
                     \"the same\" peak-to-peak (the load sharing's peak-to-peak follows them). \
                     Each diametral pair agrees (planets 1 and 3 mesh half a cycle apart, and so do \
                     2 and 4), and the pairs differ: the peak-to-peak follows the planets' mesh \
                     phase (the geometry command lists them) against the sun's vibration at the \
                     third mesh harmonic, a mesh-phasing effect the paper does not discuss.",
                        p2p(0),
                        p2p(2),
                        pair(0, 2),
                        p2p(1),
                        p2p(3),
                        pair(1, 3),
                        100.0 * spread(&p.iter().map(|st| st.peak_to_peak).collect::<Vec<_>>())
                    )
                }
                None => "the case was not run.".into(),
            },
            None,
        ),
        "four-stronger-than-three" => (
            "with the overload sharing as the measure, a 25 µm position error raises it by about \
             as much with 3 planets as with 4 (the shift comes from the pin compliance, which is \
             the same); the different mesh phasing of the 4-planet set changes the fluctuation, \
             not the mean share. The paper's Figs 9–10 normalise 3 and 4 planets differently, so \
             its comparison may rest on another measure."
                .into(),
            None,
        ),
        "runout4-own-gear" => {
            let sun: Vec<f64> = [SunRunout, RingRunout]
                .iter()
                .filter_map(|&k| case(k, 25e-6).map(|r| r.metrics.sun.peak_to_peak))
                .collect();
            let p1 = |k| case(k, 25e-6).map_or(0.0, |r| r.metrics.planets[0].peak_to_peak);
            let planet_half = if p1(PlanetRunout) > p1(SunRunout).max(p1(RingRunout)) {
                "the planet half holds (planet 1's peak-to-peak is largest under planet runout); "
            } else {
                "the planet half fails too (planet 1's peak-to-peak is not largest under planet \
                 runout: see the numbers above); "
            };
            (
                format!(
                    "{planet_half}the sun half is a near tie: sun and ring runout of the same size put the same \
                 once-per-revolution offset between the sun and the ring, and the sun bearing's \
                 peak-to-peak under the two ({}) differs by {:.1}%, which is within what the \
                 time step moves it (docs/verify/report.md), so the model cannot order the two.",
                    sun.iter()
                        .map(|v| format!("{v:.0} N"))
                        .collect::<Vec<_>>()
                        .join(" and "),
                    100.0 * spread(&sun)
                ),
                None,
            )
        }
        _ => (String::new(), None),
    }
}
