//! The paper's findings of §3.3: runout errors.

use super::Checker;
use super::ctx::*;
use super::est::*;
use super::signals::*;
use super::words::*;
use crate::drivers::study::{CaseResult, ErrorKind};

pub(crate) fn check(c: &mut Checker, cx: &Ctx) {
    use ErrorKind::*;
    let s = cx.s;
    let (n4, n3) = (s.normal(4), s.normal(3));
    // Runout.
    c.add(
        "sunrunout-higher",
        "Sun runout: forces much higher than normal.",
        n4.zip(s.get(4, SunRunout, E25)).map(|(n, e)| {
            let mut j = Judge::default();
            j.gt(
                "sun mean vs 3 × normal [N]",
                cx.scm(e, e.metrics.sun.mean),
                cx.scm(n, n.metrics.sun.mean) * MUCH,
            );
            j.gt(
                "carrier mean vs 3 × normal [N]",
                cx.scm(e, e.metrics.carrier.mean),
                cx.scm(n, n.metrics.carrier.mean) * MUCH,
            );
            (
                j,
                format!(
                    "sun mean ×{:.2}, carrier mean ×{:.2} of normal (threshold ×3)",
                    e.metrics.sun.mean / n.metrics.sun.mean,
                    e.metrics.carrier.mean / n.metrics.carrier.mean
                ),
            )
        }),
    );
    c.add(
        "sunrunout-planets",
        "Sun runout: planets the same peak and mean, different phases, extra fluctuation at the carrier rotation.",
        n4.zip(s.get(4, SunRunout, E25)).map(|(n, e)| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let r12 = correlation(&averaged(e, 0), &averaged(e, 1));
            let (a, bb) = (averaged_p2p(e, 0), averaged_p2p(n, 0));
            let mut j = Judge::default();
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", cx.spread_of(e, &peaks, Ctx::pp), x(SAME_PEAK));
            j.lt("correlation p1–p2 (different phases)", cx.corr(e, r12), x(IN_PHASE));
            j.gt("planet 1 carrier-rate variation vs 3 × normal [N]", cx.pp(e, a), cx.pp(n, bb) * MUCH);
            (j, format!("means spread {:.2}%, peaks spread {:.2}%; planets 1 and 2 correlation {r12:.2}; carrier-rate variation {a:.0} N vs {bb:.0} N normal", 100.0 * spread(&means), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "sunrunout-like-sunpos",
        "Sun runout: magnitudes like those of sun position error.",
        s.get(4, SunRunout, E25)
            .zip(s.get(4, SunPosition, E25))
            .map(|(r, p)| {
                let ratio = cx.scm(r, r.metrics.sun.mean) / cx.scm(p, p.metrics.sun.mean);
                let mut j = Judge::default();
                j.within(
                    "sun mean, sun runout / sun position",
                    ratio,
                    1.0 / ALIKE,
                    ALIKE,
                );
                (
                    j,
                    format!(
                        "sun force mean ×{:.2} of the sun position case (threshold ½–2)",
                        ratio.v
                    ),
                )
            }),
    );
    c.add(
        "sunrunout-shapes-like-sunpos",
        "Sun runout: except for the fluctuations due to the carrier rotation, the shapes of the bearing forces are similar to those under sun position error (the tooth-mesh ripple, force minus its mesh average, of the sun, carrier and planet 1 forces; 4 planets, 25 µm).",
        s.get(4, SunRunout, E25).zip(s.get(4, SunPosition, E25)).map(|(r, p)| {
            let rip = |c: &CaseResult, v: &[f64]| ripple(v, c.series.dt, c.series.mesh_frequency);
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for (body, f) in [
                ("sun", (|c: &CaseResult| c.series.sun.clone()) as fn(&CaseResult) -> Vec<f64>),
                ("carrier", |c: &CaseResult| c.series.carrier.clone()),
                ("planet 1", |c: &CaseResult| c.series.planets[0].clone()),
            ] {
                let v = correlation(&rip(r, &f(r)), &rip(p, &f(p)));
                let e = cx.e(r).correlation.max(cx.e(p).correlation);
                j.gt(&format!("correlation of the {body} ripples, sun runout vs sun position"), Est { v, e }, x(IN_PHASE));
                ev.push(format!("{body} {v:.2}"));
            }
            (j, format!("correlation of the tooth-mesh ripples: {} (similar shapes: above {IN_PHASE})", ev.join(", ")))
        }),
    );
    c.add(
        "sunrunout3-trends",
        "Sun runout, 3 planets: the same trends as with 4 (sun and carrier forces much higher than normal; planets the same peak and mean).",
        n3.zip(s.get(3, SunRunout, E25)).map(|(n, e)| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("sun mean vs 3 × normal [N]", cx.scm(e, e.metrics.sun.mean), cx.scm(n, n.metrics.sun.mean) * MUCH);
            j.gt("carrier mean vs 3 × normal [N]", cx.scm(e, e.metrics.carrier.mean), cx.scm(n, n.metrics.carrier.mean) * MUCH);
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", cx.spread_of(e, &peaks, Ctx::pp), x(SAME_PEAK));
            (j, format!("sun mean {:.0} vs {:.0} N, carrier mean {:.0} vs {:.0} N normal; planet means spread {:.2}%, peaks spread {:.2}%", e.metrics.sun.mean, n.metrics.sun.mean, e.metrics.carrier.mean, n.metrics.carrier.mean, 100.0 * spread(&means), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "ringrunout-like-sunrunout",
        "Ring runout: the magnitudes of the bearing forces almost the same as under sun runout (4 planets, 25 µm).",
        s.get(4, RingRunout, E25).zip(s.get(4, SunRunout, E25)).map(|(r, sr)| {
            let mut j = Judge::default();
            let ev = cx.same_forces(&mut j, r, sr);
            (j, ev)
        }),
    );
    c.add(
        "ringrunout-carrier-cycle",
        "Ring runout: the fluctuations due to the carrier rotation consist of one cycle per carrier rotation (planet 1's mesh-averaged force, 4 and 3 planets, 25 µm).",
        {
            let rs: Vec<&CaseResult> = [4, 3].iter().filter_map(|&p| s.get(p, RingRunout, E25)).collect();
            (!rs.is_empty()).then(|| {
                let mut j = Judge::default();
                let mut ev = Vec::new();
                for r in rs {
                    let a = averaged(r, 0);
                    let share = harmonic_share(&a, r.series.dt, 1.0 / r.series.carrier_period, 1);
                    // A ratio of the modulation's powers: known to the planet peaks' error.
                    j.gt(&format!("{}p share of the variance at once per carrier revolution", r.case.planets), Est { v: share, e: cx.e(r).planet_peak }, x(MOSTLY));
                    ev.push(format!("{} planets {:.0}%", r.case.planets, 100.0 * share));
                }
                (j, format!("share of planet 1's mesh-averaged force variance at the carrier rotation frequency: {} (consisted of: more than {:.0}%)", ev.join(", "), 100.0 * MOSTLY))
            })
        },
    );
    c.add(
        "planetrunout-zero",
        "Planet runout: the sun and carrier forces decrease to zero at the moments when all planets carry the same load.",
        s.get(4, PlanetRunout, E25).map(|e| {
            let m = &e.metrics;
            let mut j = Judge::default();
            j.lt("sun min vs 15% of its max [N]", cx.scp(e, m.sun.min), cx.scp(e, m.sun.max) * FALLS_TO_ZERO);
            j.lt("carrier min vs 15% of its max [N]", cx.scp(e, m.carrier.min), cx.scp(e, m.carrier.max) * FALLS_TO_ZERO);
            (j, format!("sun force min/max {:.0}/{:.0} N, carrier {:.0}/{:.0} N (to zero: min below 15% of max)", m.sun.min, m.sun.max, m.carrier.min, m.carrier.max))
        }),
    );
    c.add(
        "planetrunout-sun-carrier",
        "Planet runout: the peak-to-peak of the sun and carrier forces becomes much larger than under other conditions (raw peak-to-peak, 4 planets, every other error at 25 µm).",
        s.get(4, PlanetRunout, E25).map(|e| {
            let others: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter(|&&k| k != PlanetRunout).filter_map(|&k| s.get(4, k, E25)).collect();
            let mut j = Judge::default();
            for (body, f) in [("sun", (|r: &CaseResult| r.metrics.sun.peak_to_peak) as fn(&CaseResult) -> f64), ("carrier", |r: &CaseResult| r.metrics.carrier.peak_to_peak)] {
                let top = others.iter().fold(x(0.0), |a, r| a.max(cx.scp(r, f(r))));
                j.gt(&format!("{body} p-p vs 3 × the largest of the other errors [N]"), cx.scp(e, f(e)), top * MUCH);
            }
            let sun: Vec<f64> = others.iter().map(|r| r.metrics.sun.peak_to_peak).collect();
            let car: Vec<f64> = others.iter().map(|r| r.metrics.carrier.peak_to_peak).collect();
            (j, format!("planet runout: sun p-p {:.0} N, carrier p-p {:.0} N; other errors (paper order, without planet runout): sun {} N, carrier {} N (much larger: ×3)", e.metrics.sun.peak_to_peak, e.metrics.carrier.peak_to_peak, list(&sun, 0), list(&car, 0)))
        }),
    );
    c.add(
        "planetrunout-planets",
        "Planet runout: planets the same mean, different peak-to-peak.",
        s.get(4, PlanetRunout, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let p2p: Vec<f64> = e.metrics.planets.iter().map(|p| p.peak_to_peak).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.gt("spread of the planet p-p (different)", cx.spread_of(e, &p2p, Ctx::ppp), x(SAME_PEAK));
            (j, format!("means spread {:.2}% (threshold 1%); peak-to-peak {} N, spread {:.1}% (different: > 5%)", 100.0 * spread(&means), list(&p2p, 0), 100.0 * spread(&p2p)))
        }),
    );
    // Planet runout: the symmetric planets (or those without the error) in phase, p1 the
    // largest peak, with 4 and with 3 planets.
    for (planets, id, claim, pairs) in [
        (
            4,
            "planetrunout4-phases",
            "Planet runout, 4 planets: p1 and p3 in phase, p2 and p4 in phase; p1 the largest peak.",
            &[(0, 2), (1, 3)][..],
        ),
        (
            3,
            "planetrunout3-phases",
            "Planet runout, 3 planets: p2 and p3 in phase; p1 the largest peak.",
            &[(1, 2)][..],
        ),
    ] {
        c.add(
            id,
            claim,
            s.get(planets, PlanetRunout, E25).map(|e| {
                let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
                let mut j = Judge::default();
                let mut cs = Vec::new();
                for &(a, b) in pairs {
                    let r = correlation(&averaged(e, a), &averaged(e, b));
                    j.gt(
                        &format!("correlation p{}–p{}", a + 1, b + 1),
                        cx.corr(e, r),
                        x(IN_PHASE),
                    );
                    cs.push(format!("p{}–p{} {r:.2}", a + 1, b + 1));
                }
                for (i, &p) in peaks.iter().enumerate().skip(1) {
                    j.gt(
                        &format!("peak p1 vs p{} [N]", i + 1),
                        cx.pp(e, peaks[0]),
                        cx.pp(e, p),
                    );
                }
                (
                    j,
                    format!(
                        "correlation {} (in phase: above {IN_PHASE}); peaks {} N",
                        cs.join(", "),
                        list(&peaks, 0)
                    ),
                )
            }),
        );
    }
    c.add(
        "runout-proportional",
        "Runout raises sun and carrier forces in proportion to its size (4 planets).",
        n4.and_then(|n| cx.proportional(n, &RUNOUTS)),
    );
    c.add(
        "runout3-from-zero",
        "Runout, 3 planets: the sun and carrier forces, zero in normal conditions, rise when any gear has a runout error.",
        n3.and_then(|n| {
            let p = planet_mean_force(n);
            let mut j = Judge::default();
            j.lt("normal sun mean vs 1% of a planet's [N]", cx.scm(n, n.metrics.sun.mean), cx.pm(n, p) * ZERO);
            j.lt("normal carrier mean vs 1% of a planet's [N]", cx.scm(n, n.metrics.carrier.mean), cx.pm(n, p) * ZERO);
            let mut ev = Vec::new();
            for kind in RUNOUTS {
                let e = s.get(3, kind, E25)?;
                j.gt(&format!("{} sun mean vs 1% of a planet's [N]", kind.label()), cx.scm(e, e.metrics.sun.mean), cx.pm(n, p) * ZERO);
                j.gt(&format!("{} carrier mean vs 1% of a planet's [N]", kind.label()), cx.scm(e, e.metrics.carrier.mean), cx.pm(n, p) * ZERO);
                ev.push(format!("{} {:.0} / {:.0} N", kind.label(), e.metrics.sun.mean, e.metrics.carrier.mean));
            }
            Some((j, format!("sun / carrier mean: normal {:.2} / {:.2} N; {} (zero: below 1% of {p:.0} N)", n.metrics.sun.mean, n.metrics.carrier.mean, ev.join(", "))))
        }),
    );
    c.add(
        "runout4-own-gear",
        "With 4 planets each bearing force is most affected by the runout of its own gear (maximum forces, Fig. 14).",
        RUNOUTS.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let p1: Vec<f64> = rs.iter().map(|r| r.metrics.planets[0].max).collect();
            let mut j = Judge::default();
            for k in 1..3 {
                j.gt(&format!("sun max, sun runout vs {} [N]", RUNOUTS[k].label()), cx.scp(rs[0], sun[0]), cx.scp(rs[k], sun[k]));
            }
            for k in 0..2 {
                j.gt(&format!("planet 1 max, planet runout vs {} [N]", RUNOUTS[k].label()), cx.pp(rs[2], p1[2]), cx.pp(rs[k], p1[k]));
            }
            let sp: Vec<f64> = rs.iter().map(|r| r.metrics.sun.peak_to_peak).collect();
            (j, format!("sun bearing max {} N (p-p {} N) and planet 1 bearing max {} N under sun / ring / planet runout", list(&sun, 0), list(&sp, 0), list(&p1, 0)))
        }),
    );
    c.add(
        "runout3-planet-greatest",
        "With 3 planets the effects of planet runout are always the greatest (among runouts; on every bearing's maximum force, Fig. 15).",
        RUNOUTS.iter().map(|&k| s.get(3, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let car: Vec<f64> = rs.iter().map(|r| r.metrics.carrier.max).collect();
            let peak: Vec<f64> = rs.iter().map(|r| peak_planet(r)).collect();
            let mut j = Judge::default();
            for k in 0..2 {
                j.gt(&format!("sun max, planet runout vs {} [N]", RUNOUTS[k].label()), cx.scp(rs[2], sun[2]), cx.scp(rs[k], sun[k]));
                j.gt(&format!("carrier max, planet runout vs {} [N]", RUNOUTS[k].label()), cx.scp(rs[2], car[2]), cx.scp(rs[k], car[k]));
                j.gt(&format!("peak planet force, planet runout vs {} [N]", RUNOUTS[k].label()), cx.pp(rs[2], peak[2]), cx.pp(rs[k], peak[k]));
            }
            (j, format!("sun max {} N, carrier max {} N, peak planet force {} N under sun / ring / planet runout", list(&sun, 0), list(&car, 0), list(&peak, 0)))
        }),
    );
}
