//! The paper's findings of §3.4: thickness errors.

use super::ctx::*;
use super::est::*;
use super::signals::*;
use super::words::*;
use super::{Checker, Verdict};
use crate::drivers::study::{CaseResult, ErrorKind};

/// One number of a case, with its error.
type Quantity = fn(&Ctx, &CaseResult) -> Est;

pub(crate) fn check(c: &mut Checker, cx: &Ctx) {
    use ErrorKind::*;
    let s = cx.s;
    let n4 = s.normal(4);
    // Thickness.
    let between = |kind: ErrorKind| -> Option<(Judge, String)> {
        let (n, t) = (n4?, s.get(4, kind, E25)?);
        let others = STRONG
            .iter()
            .map(|&k| s.get(4, k, E25))
            .collect::<Option<Vec<_>>>()?;
        let mut j = Judge::default();
        let mut ev = Vec::new();
        for (body, f) in [
            (
                "sun",
                (|r: &CaseResult| r.metrics.sun.mean) as fn(&CaseResult) -> f64,
            ),
            ("carrier", |r: &CaseResult| r.metrics.carrier.mean),
        ] {
            j.gt(
                &format!("{body} mean vs normal [N]"),
                cx.scm(t, f(t)),
                cx.scm(n, f(n)),
            );
            let low = others
                .iter()
                .fold(x(f64::MAX), |a, r| a.min(cx.scm(r, f(r))));
            j.lt(
                &format!("{body} mean vs the smallest of the position and runout errors [N]"),
                cx.scm(t, f(t)),
                low,
            );
            ev.push(format!(
                "{body} mean {:.0} N: normal {:.0}, position and runout errors {} N",
                f(t),
                f(n),
                list(&others.iter().map(|r| f(r)).collect::<Vec<_>>(), 0)
            ));
        }
        Some((
            j,
            format!(
                "{} (sun / ring position, planet tangential, sun / ring / planet runout)",
                ev.join("; ")
            ),
        ))
    };
    c.add(
        "sunthick-between",
        "Sun thickness error: bearing forces above normal but below those of the position and runout errors.",
        between(SunThickness),
    );
    c.add(
        "sunthick-rise-new-planet",
        "Sun thickness error: whenever the sun's erroneous teeth begin to mesh with a new planet, the sun and carrier forces increase rapidly (mesh-averaged force over the 2 mesh cycles after the run's leading tooth enters a planet's mesh against the 2 before, 4 planets).",
        s.get(4, SunThickness, E25).map(|e| {
            let (sun, car) = (
                mesh_average(&e.series.sun, e.series.dt, e.series.mesh_frequency),
                mesh_average(&e.series.carrier, e.series.dt, e.series.mesh_frequency),
            );
            // One tooth pitch of the sun against the carrier is one mesh cycle.
            let w = ((2.0 / e.series.mesh_frequency / e.series.dt).round() as usize).max(1);
            let entry = sun_run_teeth(e) - 0.5;
            let len = e.series.time.len();
            let mut j = Judge::default();
            let mut rises = (Vec::new(), Vec::new());
            for k in w..len.saturating_sub(w) {
                for i in 0..e.series.planet_angles.len() {
                    let (d0, d1) = (run_offset(e, k - 1, i), run_offset(e, k, i));
                    if !(d0 >= entry && d1 < entry) {
                        continue;
                    }
                    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
                    let (sa, sb) = (mean(&sun[k..k + w]), mean(&sun[k - w..k]));
                    let (ca, cb) = (mean(&car[k..k + w]), mean(&car[k - w..k]));
                    j.gt(&format!("sun, entry at planet {} t = {:.4} s [N]", i + 1, e.series.time[k]), cx.scm(e, sa), cx.scm(e, sb));
                    j.gt(&format!("carrier, entry at planet {} t = {:.4} s [N]", i + 1, e.series.time[k]), cx.scm(e, ca), cx.scm(e, cb));
                    rises.0.push(sa - sb);
                    rises.1.push(ca - cb);
                }
            }
            if rises.0.is_empty() {
                j.push(Verdict::Undecided, "no entry of the run into a planet's mesh inside the record".into());
            }
            (j, format!("rise of the mesh-averaged sun force at each entry {} N, of the carrier force {} N", list(&rises.0, 0), list(&rises.1, 0)))
        }),
    );
    c.add(
        "thickness-rise-dominant",
        "Sun thickness error: the rapid increase of the sun and carrier forces (as the erroneous teeth meet a new planet) is more dominant than under the position and runout errors (the largest rise of the mesh-averaged force within 2 mesh cycles, over that force's mean; 4 planets, 25 µm).",
        s.get(4, SunThickness, E25).and_then(|t| {
            let others = STRONG.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>()?;
            let share = |r: &CaseResult, v: &[f64]| {
                let (rise, mean) = largest_rise(v, r.series.dt, r.series.mesh_frequency, RAPID_CYCLES);
                // The rise is a difference of two averages of the force, each known to the
                // mean's error.
                let m = cx.scm(r, mean);
                Est { v: rise, e: 2.0 * m.e } / m
            };
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for (body, f) in [
                ("sun", (|r: &CaseResult| r.series.sun.clone()) as fn(&CaseResult) -> Vec<f64>),
                ("carrier", |r: &CaseResult| r.series.carrier.clone()),
            ] {
                let own = share(t, &f(t));
                let top = others.iter().fold(x(f64::MIN), |a, r| a.max(share(r, &f(r))));
                j.gt(&format!("{body}: largest rapid rise / mean, sun thickness vs the largest of the position and runout errors"), own, top);
                ev.push(format!("{body} {:.3} vs {}", own.v, list(&others.iter().map(|r| share(r, &f(r)).v).collect::<Vec<_>>(), 3)));
            }
            Some((j, format!("largest rise of the mesh-averaged force within {RAPID_CYCLES} mesh cycles over its mean: {} (sun thickness vs sun / ring position, planet tangential, sun / ring / planet runout)", ev.join("; "))))
        }),
    );
    c.add(
        "sunthick4-planets-same",
        "Sun thickness error, 4 planets: the planet bearings have almost the same mean and peak values.",
        s.get(4, SunThickness, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", cx.spread_of(e, &peaks, Ctx::pp), x(SAME_PEAK));
            (j, format!("means {} N spread {:.2}%; peaks {} N spread {:.2}%", list(&means, 0), 100.0 * spread(&means), list(&peaks, 0), 100.0 * spread(&peaks)))
        }),
    );
    c.add(
        "sunthick4-symmetric-phases",
        "Sun thickness error, 4 planets: the planets at symmetric positions have the same phases (p1 and p3, p2 and p4).",
        s.get(4, SunThickness, E25).map(|e| {
            let c13 = correlation(&averaged(e, 0), &averaged(e, 2));
            let c24 = correlation(&averaged(e, 1), &averaged(e, 3));
            let mut j = Judge::default();
            j.gt("correlation p1–p3", cx.corr(e, c13), x(IN_PHASE));
            j.gt("correlation p2–p4", cx.corr(e, c24), x(IN_PHASE));
            (j, format!("correlation of the mesh-averaged forces p1–p3 {c13:.2}, p2–p4 {c24:.2} (threshold 0.8)"))
        }),
    );
    c.add(
        "sunthick-max-ls",
        "Sun thickness error: when a planet meshes with the erroneous teeth it has the maximum load sharing (steps where one planet alone meshes with them, a pitch clear of the run's ends; mesh-averaged LS, 4 planets).",
        s.get(4, SunThickness, E25).map(|e| {
            let n = e.series.planet_angles.len();
            let lsa: Vec<Vec<f64>> = (0..n).map(|i| mesh_average(&e.series.load_sharing[i], e.series.dt, e.series.mesh_frequency)).collect();
            let run = sun_run_teeth(e);
            let z = e.series.sun_teeth as f64;
            let mut j = Judge::default();
            let steps: Vec<Verdict> = (0..e.series.time.len())
                .filter_map(|k| {
                    let d: Vec<f64> = (0..n).map(|i| run_offset(e, k, i)).collect();
                    let inside: Vec<usize> = (0..n).filter(|&i| (1.0..=run - 2.0).contains(&d[i])).collect();
                    let clear = (0..n).filter(|&i| d[i] > run + 0.5 && d[i] < z - 1.5).count();
                    (inside.len() == 1 && clear == n - 1).then(|| {
                        let p = inside[0];
                        (0..n).filter(|&i| i != p).fold(Verdict::Held, |v, i| v.and(cx.lsm(e, lsa[p][k]).gt(cx.lsm(e, lsa[i][k]))))
                    })
                })
                .collect();
            always(&mut j, "the planet meshing with the erroneous teeth has the highest LS", steps.into_iter());
            let peaks: Vec<f64> = e.metrics.load_sharing.iter().map(|l| 100.0 * l.max).collect();
            (j, format!("peak LS {} %", list(&peaks, 2)))
        }),
    );
    c.add(
        "sunthick3-phases",
        "Sun thickness error, 3 planets: the planet bearings have almost the same mean and peak values, and all planets have different phases.",
        s.get(3, SunThickness, E25).map(|e| {
            let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let peaks: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the planet peaks", cx.spread_of(e, &peaks, Ctx::pp), x(SAME_PEAK));
            let mut cs = Vec::new();
            for (a, bb) in [(0, 1), (0, 2), (1, 2)] {
                let r = correlation(&averaged(e, a), &averaged(e, bb));
                cs.push(format!("p{}–p{} {r:.2}", a + 1, bb + 1));
                j.lt(&format!("correlation p{}–p{} (different phases)", a + 1, bb + 1), cx.corr(e, r), x(IN_PHASE));
            }
            (j, format!("means spread {:.2}%, peaks spread {:.2}%; correlation of the mesh-averaged forces {}", 100.0 * spread(&means), 100.0 * spread(&peaks), cs.join(", ")))
        }),
    );
    c.add(
        "ringthick-like-sunthick",
        "Ring thickness error: the bearing forces almost the same as under sun thickness error (4 planets, 25 µm).",
        s.get(4, RingThickness, E25).zip(s.get(4, SunThickness, E25)).map(|(r, t)| {
            let mut j = Judge::default();
            let ev = cx.same_forces(&mut j, r, t);
            (j, ev)
        }),
    );
    c.add(
        "planetthick-between",
        "Planet thickness error: bearing forces above normal but below those of the position and runout errors.",
        between(PlanetThickness),
    );
    c.add(
        "planetthick4-order",
        "Planet thickness error, 4 planets: p1 highest, p3 second, p2 and p4 lowest with the same mean and peak.",
        s.get(4, PlanetThickness, E25).map(|e| {
            let m: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
            let pk: Vec<f64> = e.metrics.planets.iter().map(|p| p.max).collect();
            let mut j = Judge::default();
            j.gt("mean p1 vs p3 [N]", cx.pm(e, m[0]), cx.pm(e, m[2]));
            j.gt("mean p3 vs p2 [N]", cx.pm(e, m[2]), cx.pm(e, m[1]));
            j.gt("mean p3 vs p4 [N]", cx.pm(e, m[2]), cx.pm(e, m[3]));
            j.lt("spread of the means of p2 and p4", cx.spread_of(e, &[m[1], m[3]], Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the peaks of p2 and p4", cx.spread_of(e, &[pk[1], pk[3]], Ctx::pp), x(SAME_PEAK));
            (j, format!("means {} N; peaks {} N", list(&m, 0), list(&pk, 0)))
        }),
    );
    c.add(
        "planetthick4-p1-always",
        "Planet thickness error, 4 planets: the bearing of the planet with the error always had the highest value (25 µm).",
        s.get(4, PlanetThickness, E25).map(|e| cx.p1_always_highest(e)),
    );
    c.add(
        "planetthick3",
        "Planet thickness error, 3 planets: p2 and p3 the same mean, peak and phase.",
        s.get(3, PlanetThickness, E25).map(|e| {
            let (a, bb) = (&e.metrics.planets[1], &e.metrics.planets[2]);
            let r = correlation(&e.series.planets[1], &e.series.planets[2]);
            let mut j = Judge::default();
            j.lt(
                "spread of the means of p2 and p3",
                cx.spread_of(e, &[a.mean, bb.mean], Ctx::pm),
                x(SAME_MEAN),
            );
            j.lt(
                "spread of the peaks of p2 and p3",
                cx.spread_of(e, &[a.max, bb.max], Ctx::pp),
                x(SAME_PEAK),
            );
            j.gt("correlation p2–p3", cx.corr(e, r), x(IN_PHASE));
            (
                j,
                format!(
                    "p2 / p3 mean {:.0} / {:.0} N, peak {:.0} / {:.0} N, correlation {r:.3}",
                    a.mean, bb.mean, a.max, bb.max
                ),
            )
        }),
    );
    c.add(
        "thickness-own-gear",
        "Thickness errors: the bearing forces are most affected by an error in each related bearing's gear (maximum forces, Figs 18–19: the sun's by the sun thickness error, planet 1's by its own; 4 and 3 planets).",
        {
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for planets in [4, 3] {
                if let Some(rs) = THICKNESSES.iter().map(|&k| s.get(planets, k, E25)).collect::<Option<Vec<_>>>() {
                    let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
                    let p1: Vec<f64> = rs.iter().map(|r| r.metrics.planets[0].max).collect();
                    for k in 1..3 {
                        j.gt(&format!("{planets}p sun max, sun thickness vs {} [N]", THICKNESSES[k].label()), cx.scp(rs[0], sun[0]), cx.scp(rs[k], sun[k]));
                    }
                    for k in 0..2 {
                        j.gt(&format!("{planets}p planet 1 max, planet thickness vs {} [N]", THICKNESSES[k].label()), cx.pp(rs[2], p1[2]), cx.pp(rs[k], p1[k]));
                    }
                    ev.push(format!("{planets} planets: sun max {} N, planet 1 max {} N", list(&sun, 0), list(&p1, 0)));
                }
            }
            (!ev.is_empty()).then(|| (j, format!("{} under sun / ring / planet thickness", ev.join("; "))))
        },
    );
    c.add(
        "thickness-trends-3-like-4",
        "Thickness errors: except the magnitudes, no specific differences in the general trends between 3 and 4 planets (the order of the sun / ring / planet thickness errors in each bearing's maximum force and the maximum critical stress, Figs 18–19, 25 µm).",
        THICKNESSES
            .iter()
            .map(|&k| s.get(4, k, E25).zip(s.get(3, k, E25)))
            .collect::<Option<Vec<_>>>()
            .map(|rs| {
                let mut j = Judge::default();
                let quantities: [(&str, Quantity); 4] = [
                    ("sun max [N]", |cx, r| cx.scp(r, r.metrics.sun.max)),
                    ("carrier max [N]", |cx, r| cx.scp(r, r.metrics.carrier.max)),
                    ("planet 1 max [N]", |cx, r| cx.pp(r, r.metrics.planets[0].max)),
                    ("max critical stress [MPa]", |cx, r| cx.st(r, r.metrics.max_critical_stress * 1e-6)),
                ];
                for (what, f) in quantities {
                    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                        j.same_order(
                            &format!("{what}, {} vs {} (4 planets, then 3)", THICKNESSES[a].label(), THICKNESSES[b].label()),
                            (f(cx, rs[a].0), f(cx, rs[b].0)),
                            (f(cx, rs[a].1), f(cx, rs[b].1)),
                        );
                    }
                }
                (j, "the same order in both: held when both orders are decided and agree, failed when both are decided and differ".to_string())
            }),
    );
}
