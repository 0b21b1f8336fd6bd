//! The paper's findings of §4: the summary and conclusions (and the abstract).

use super::ctx::*;
use super::est::*;
use super::signals::*;
use super::words::*;
use super::{Checker, Verdict};
use crate::drivers::study::{CaseResult, ErrorKind};

pub(crate) fn check(c: &mut Checker, cx: &Ctx) {
    use ErrorKind::*;
    let s = cx.s;
    let (n4, n3) = (s.normal(4), s.normal(3));
    // Overall (§4).
    c.add(
        "thickness-least",
        "Overall: thickness errors affect bearing forces least.",
        n4.and_then(|n| {
            let inc = |k: ErrorKind| s.get(4, k, E25).map(|r| cx.scm(r, r.metrics.sun.mean) - cx.scm(n, n.metrics.sun.mean) + cx.scm(r, r.metrics.carrier.mean) - cx.scm(n, n.metrics.carrier.mean));
            let thick = THICKNESSES.iter().map(|&k| inc(k)).collect::<Option<Vec<_>>>()?;
            let other = STRONG.iter().map(|&k| inc(k)).collect::<Option<Vec<_>>>()?;
            let tmax = thick.iter().copied().fold(x(f64::MIN), Est::max);
            let omin = other.iter().copied().fold(x(f64::MAX), Est::min);
            let mut j = Judge::default();
            j.lt("largest thickness increment vs smallest position / runout increment [N]", tmax, omin);
            Some((j, format!("sun + carrier mean increment over normal: thickness errors {} N; position (but radial) and runout errors {} N", list(&thick.iter().map(|e| e.v).collect::<Vec<_>>(), 0), list(&other.iter().map(|e| e.v).collect::<Vec<_>>(), 0))))
        }),
    );
    c.add(
        "own-gear-overall",
        "Overall: each bearing force is most affected by errors in the gear its bearing supports (4 planets, 25 µm, maximum forces: the sun's by a sun error, planet 1's by a planet 1 error).",
        ErrorKind::ERRORS.iter().map(|&k| s.get(4, k, E25).map(|r| (k, r))).collect::<Option<Vec<_>>>().map(|rs| {
            let sun_own = |k: ErrorKind| matches!(k, SunPosition | SunRunout | SunThickness);
            let top = |own: &dyn Fn(ErrorKind) -> bool, f: &dyn Fn(&CaseResult) -> Est, yes: bool| {
                rs.iter().filter(|(k, _)| own(*k) == yes).fold(x(f64::MIN), |a, (_, r)| a.max(f(r)))
            };
            let sun = |r: &CaseResult| cx.scp(r, r.metrics.sun.max);
            let p1 = |r: &CaseResult| cx.pp(r, r.metrics.planets[0].max);
            let planet_own = |k: ErrorKind| k.on_planet();
            let mut j = Judge::default();
            j.gt("sun max: largest under a sun error vs under any other [N]", top(&sun_own, &sun, true), top(&sun_own, &sun, false));
            j.gt("planet 1 max: largest under a planet 1 error vs under any other [N]", top(&planet_own, &p1, true), top(&planet_own, &p1, false));
            (
                j,
                format!(
                    "sun max {} N; planet 1 max {} N (paper order: sun / ring position, radial, tangential, sun / ring / planet runout, sun / ring / planet thickness)",
                    list(&rs.iter().map(|(_, r)| r.metrics.sun.max).collect::<Vec<_>>(), 0),
                    list(&rs.iter().map(|(_, r)| r.metrics.planets[0].max).collect::<Vec<_>>(), 0)
                ),
            )
        }),
    );
    c.add(
        "planet-errors-hinder-ls",
        "Overall: planet-related errors hinder equal load sharing most.",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS
                .iter()
                .filter_map(|&k| s.get(4, k, E25))
                .collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let top = |planet: bool| {
                    rs.iter()
                        .filter(|r| r.case.kind.on_planet() == planet)
                        .fold(x(f64::MIN), |a, r| {
                            a.max(cx.ls(r, r.metrics.overload_sharing))
                        })
                };
                let mut j = Judge::default();
                j.gt(
                    "largest overload sharing: planet errors vs the others",
                    top(true),
                    top(false),
                );
                let best = rs.iter().fold(rs[0], |bb, r| {
                    if r.metrics.overload_sharing > bb.metrics.overload_sharing {
                        r
                    } else {
                        bb
                    }
                });
                (
                    j,
                    format!(
                        "largest overload sharing {:.4} ({}); of the sun and ring errors {:.4}",
                        best.metrics.overload_sharing,
                        best.case.name(),
                        top(false).v
                    ),
                )
            })
        },
    );
    c.add(
        "errors-stronger-with-four",
        "Overall: the effects of errors are more dominant for the different mesh phasing system (4 planets) than for the same mesh phasing system (3) (mean overload-sharing rise over all errors at 25 µm).",
        n4.zip(n3).and_then(|(a, bb)| {
            let (e4, e3) = (cx.overload_rise(4, a, &ErrorKind::ERRORS)?, cx.overload_rise(3, bb, &ErrorKind::ERRORS)?);
            let mut j = Judge::default();
            j.gt("mean overload-sharing rise, 4 vs 3 planets", e4, e3);
            Some((j, format!("mean overload-sharing increase over normal of the ten errors at 25 µm: {:.4} (4 planets) vs {:.4} (3 planets)", e4.v, e3.v)))
        }),
    );
    c.add(
        "planets-much-greater",
        "Overall: the planet bearing forces are much greater than the sun and carrier bearing forces (every case).",
        (!s.results.is_empty()).then(|| {
            let mut j = Judge::default();
            let mut worst = (f64::MAX, String::new());
            for r in &s.results {
                let p = r.metrics.planets.iter().map(|p| p.mean).fold(f64::MAX, f64::min);
                let other = r.metrics.sun.max.max(r.metrics.carrier.max);
                j.gt(&format!("{}: smallest planet mean vs 3 × larger sun / carrier peak [N]", r.case.name()), cx.pm(r, p), cx.scp(r, other) * MUCH);
                if p / other < worst.0 {
                    worst = (p / other, format!("{}: smallest planet mean {p:.0} N, sun / carrier peak {:.0} / {:.0} N", r.case.name(), r.metrics.sun.max, r.metrics.carrier.max));
                }
            }
            (j, format!("least ratio ×{:.1} in {} (much greater: ×3)", worst.0, worst.1))
        }),
    );
    c.add(
        "planet-forces-planet-errors",
        "Overall: the planet bearing forces are the most sensitive to errors in the planet gear (largest planet force, 4 planets, 25 µm).",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter_map(|&k| s.get(4, k, E25)).collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let top = |planet: bool| rs.iter().filter(|r| r.case.kind.on_planet() == planet).fold(x(f64::MIN), |a, r| a.max(cx.pp(r, peak_planet(r))));
                let mut j = Judge::default();
                j.gt("peak planet force: planet errors vs the others [N]", top(true), top(false));
                (j, format!("peak planet force {} N (paper order)", list(&rs.iter().map(|r| peak_planet(r)).collect::<Vec<_>>(), 0)))
            })
        },
    );
    c.add(
        "tangential-runout-critical",
        "Abstract: the carrier indexing error (planet tangential position) and planet runout are the most critical factors for the planet bearing force, load sharing and critical stress (the two largest of each among the errors, 4 planets, 25 µm).",
        {
            let rs: Vec<&CaseResult> = ErrorKind::ERRORS.iter().filter_map(|&k| s.get(4, k, E25)).collect();
            (rs.len() == ErrorKind::ERRORS.len()).then(|| {
                let key = |k: ErrorKind| matches!(k, PlanetTangential | PlanetRunout);
                let mut j = Judge::default();
                let mut ev = Vec::new();
                for (what, f) in [
                    ("peak planet force [N]", (&|r: &CaseResult| cx.pp(r, peak_planet(r))) as &dyn Fn(&CaseResult) -> Est),
                    ("overload sharing", &|r: &CaseResult| cx.ls(r, r.metrics.overload_sharing)),
                    ("max critical stress [MPa]", &|r: &CaseResult| cx.st(r, r.metrics.max_critical_stress.abs() * 1e-6)),
                ] {
                    let low = rs.iter().filter(|r| key(r.case.kind)).fold(x(f64::MAX), |a, r| a.min(f(r)));
                    let high = rs.iter().filter(|r| !key(r.case.kind)).fold(x(f64::MIN), |a, r| a.max(f(r)));
                    j.gt(&format!("{what}: smaller of tangential and planet runout vs largest other"), low, high);
                    ev.push(format!("{what} {}", list(&rs.iter().map(|r| f(r).v).collect::<Vec<_>>(), 4)));
                }
                (j, format!("{} (paper order)", ev.join("; ")))
            })
        },
    );
    c.add(
        "several-fold",
        "Overall: errors can raise sun and carrier bearing forces several fold.",
        n4.map(|n| {
            let mut v = Verdict::Failed;
            let mut best = (0.0, String::new());
            for r in s.results.iter().filter(|r| r.case.planets == 4 && r.case.kind != Normal) {
                let rs = cx.scm(r, r.metrics.sun.mean) / cx.scm(n, n.metrics.sun.mean);
                let rc = cx.scm(r, r.metrics.carrier.mean) / cx.scm(n, n.metrics.carrier.mean);
                v = v.or(rs.gt(x(MUCH)).and(rc.gt(x(MUCH))));
                let m = rs.min(rc);
                if m.v > best.0 {
                    best = (m.v, format!("{}: sun ×{} carrier ×{}", r.case.name(), rs.show(), rc.show()));
                }
            }
            let mut j = Judge::default();
            j.push(v, format!("some error raises both the sun and the carrier mean above ×3 of normal {}; the largest joint rise is in {}", v.mark(), best.1));
            (j, format!("largest joint rise of the sun and carrier mean forces over normal: ×{:.1} ({}; threshold ×3)", best.0, best.1))
        }),
    );
    c.add(
        "radial-little-effect",
        "Overall: planet radial position error has little effect.",
        n4.zip(s.get(4, PlanetRadial, E25)).zip(s.get(4, PlanetTangential, E25)).map(|((n, r), t)| {
            let shift = |y: &CaseResult| (cx.lsm(y, y.metrics.load_sharing[0].mean) - cx.lsm(n, n.metrics.load_sharing[0].mean)).abs();
            let mut j = Judge::default();
            j.lt("|planet 1 mean LS shift|, radial vs a fifth of tangential", shift(r), shift(t) * LITTLE);
            (j, format!("planet 1 mean LS shift {:+.3}% (radial) vs {:+.3}% (tangential), threshold a fifth", 100.0 * (r.metrics.load_sharing[0].mean - n.metrics.load_sharing[0].mean), 100.0 * (t.metrics.load_sharing[0].mean - n.metrics.load_sharing[0].mean)))
        }),
    );
}
