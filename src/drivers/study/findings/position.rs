//! The paper's findings of §3.2: position errors.

use super::Checker;
use super::ctx::*;
use super::est::*;
use super::signals::*;
use super::words::*;
use crate::drivers::study::{CaseResult, ErrorKind, Stat};

pub(crate) fn check(c: &mut Checker, cx: &Ctx) {
    use ErrorKind::*;
    let s = cx.s;
    let (n4, n3) = (s.normal(4), s.normal(3));
    // Sun and ring position errors.
    for (planets, id) in [(4, "sunpos4-much-higher"), (3, "sunpos3-much-higher")] {
        let claim = if planets == 4 {
            "Sun position error, 4 planets: mean and peak-to-peak of the sun and carrier forces much higher than normal."
        } else {
            "Sun position error, 3 planets: same trends (sun and carrier forces much higher than normal)."
        };
        c.add(
            id,
            claim,
            s.normal(planets).zip(s.get(planets, SunPosition, E25)).map(|(n, e)| {
                let (a, bb) = (&e.metrics, &n.metrics);
                let mut j = Judge::default();
                j.gt("sun mean vs 3 × normal [N]", cx.scm(e, a.sun.mean), cx.scm(n, bb.sun.mean) * MUCH);
                j.gt("carrier mean vs 3 × normal [N]", cx.scm(e, a.carrier.mean), cx.scm(n, bb.carrier.mean) * MUCH);
                j.gt("sun p-p vs 3 × normal [N]", cx.scp(e, a.sun.peak_to_peak), cx.scp(n, bb.sun.peak_to_peak) * MUCH);
                j.gt("carrier p-p vs 3 × normal [N]", cx.scp(e, a.carrier.peak_to_peak), cx.scp(n, bb.carrier.peak_to_peak) * MUCH);
                (
                    j,
                    format!(
                        "sun mean {:.0} vs {:.0} N, p-p {:.0} vs {:.0} N; carrier mean {:.0} vs {:.0} N, p-p {:.0} vs {:.0} N (much higher: ×3, means and p-p alike)",
                        a.sun.mean, bb.sun.mean, a.sun.peak_to_peak, bb.sun.peak_to_peak,
                        a.carrier.mean, bb.carrier.mean, a.carrier.peak_to_peak, bb.carrier.peak_to_peak
                    ),
                )
            }),
        );
    }
    c.add(
        "sunpos4-modulated",
        "Sun position error: planet forces modulated as the planets go round.",
        n4.zip(s.get(4, SunPosition, E25)).map(|(n, e)| {
            let (a, bb) = (averaged_p2p(e, 0), averaged_p2p(n, 0));
            let mut j = Judge::default();
            j.gt("planet 1 carrier-rate variation vs 3 × normal [N]", cx.ppp(e, a), cx.ppp(n, bb) * MUCH);
            (j, format!("planet 1's mesh-averaged force varies by {a:.0} N over the revolution, {bb:.0} N in normal conditions (threshold ×3)"))
        }),
    );
    c.add(
        "sunpos4-planets-same",
        "Sun position error: all planet bearing forces and the load sharing had the same mean and peak-to-peak.",
        s.get(4, SunPosition, E25).map(|e| {
            let m = &e.metrics;
            let means: Vec<f64> = m.planets.iter().map(|p| p.mean).collect();
            let p2p: Vec<f64> = m.planets.iter().map(|p| p.peak_to_peak).collect();
            let lmean: Vec<f64> = m.load_sharing.iter().map(|l| l.mean).collect();
            let lp2p: Vec<f64> = m.load_sharing.iter().map(|l| l.peak_to_peak).collect();
            let mut j = Judge::default();
            j.lt("spread of the planet means", cx.spread_of(e, &means, Ctx::pm), x(SAME_MEAN));
            j.lt("spread of the planet p-p", cx.spread_of(e, &p2p, Ctx::ppp), x(SAME_PEAK));
            j.lt("spread of the mean LS", cx.spread_of(e, &lmean, Ctx::lsm), x(SAME_MEAN));
            j.lt("spread of the LS p-p", cx.spread_of(e, &lp2p, Ctx::ppp), x(SAME_PEAK));
            (
                j,
                format!(
                    "planet means spread {:.2}%, peak-to-peak {} N spread {:.1}%; LS p-p {} % spread {:.1}% (the same: 1% for means, 5% for p-p)",
                    100.0 * spread(&means),
                    list(&p2p, 0),
                    100.0 * spread(&p2p),
                    list(&lp2p.iter().map(|v| 100.0 * v).collect::<Vec<_>>(), 2),
                    100.0 * spread(&lp2p)
                ),
            )
        }),
    );
    c.add(
        "sunpos3-less-fluctuation",
        "Sun position error, 3 planets: less fluctuation than with 4 (of the sun and carrier forces the paper's Figs 5–6 show).",
        s.get(4, SunPosition, E25).zip(s.get(3, SunPosition, E25)).map(|(e4, e3)| {
            let f = |r: &CaseResult, st: &Stat| cx.scp(r, st.peak_to_peak) / cx.scm(r, st.mean);
            let mut j = Judge::default();
            j.lt("sun p-p / mean, 3 vs 4 planets", f(e3, &e3.metrics.sun), f(e4, &e4.metrics.sun));
            j.lt("carrier p-p / mean, 3 vs 4 planets", f(e3, &e3.metrics.carrier), f(e4, &e4.metrics.carrier));
            (
                j,
                format!(
                    "peak-to-peak / mean of the sun force {:.0}% (3 planets) vs {:.0}% (4), of the carrier force {:.0}% vs {:.0}%",
                    100.0 * f(e3, &e3.metrics.sun).v, 100.0 * f(e4, &e4.metrics.sun).v, 100.0 * f(e3, &e3.metrics.carrier).v, 100.0 * f(e4, &e4.metrics.carrier).v
                ),
            )
        }),
    );
    c.add(
        "ringpos-like-sunpos",
        "Ring position error: qualitatively the same as sun position error.",
        s.get(4, SunPosition, E25).zip(s.get(4, RingPosition, E25)).map(|(sp, rp)| {
            let rs = cx.scm(rp, rp.metrics.sun.mean) / cx.scm(sp, sp.metrics.sun.mean);
            let rc = cx.scm(rp, rp.metrics.carrier.mean) / cx.scm(sp, sp.metrics.carrier.mean);
            let means: Vec<f64> = rp.metrics.planets.iter().map(|p| p.mean).collect();
            let mut j = Judge::default();
            j.within("ring / sun position, sun mean", rs, 1.0 / ALIKE, ALIKE);
            j.within("ring / sun position, carrier mean", rc, 1.0 / ALIKE, ALIKE);
            j.lt("spread of the planet means", cx.spread_of(rp, &means, Ctx::pm), x(SAME_MEAN));
            (j, format!("ring/sun position: sun force mean ×{:.2}, carrier ×{:.2} (threshold ½–2); planet means spread {:.2}%", rs.v, rc.v, 100.0 * spread(&means)))
        }),
    );

    // Planet position errors.
    c.add(
        "radial-close-to-normal",
        "Planet radial position error: close to normal, carrier force slightly higher.",
        n4.zip(s.get(4, PlanetRadial, E25)).map(|(n, e)| {
            let mut j = Judge::default();
            let mut worst: f64 = 0.0;
            for (i, (a, bb)) in e.metrics.planets.iter().zip(&n.metrics.planets).enumerate() {
                let d = ((cx.pm(e, a.mean) - cx.pm(n, bb.mean)) / cx.pm(n, bb.mean)).abs();
                worst = worst.max(d.v);
                j.lt(&format!("planet {} mean, relative change from normal", i + 1), d, x(SAME_MEAN));
            }
            // The rms, not the mean magnitude: a small added force of another phase than the
            // normal case's fluctuating carrier force raises the rms but can leave the mean of
            // |F| unchanged (both are shown).
            let rms = |v: &[f64]| (v.iter().map(|y| y * y).sum::<f64>() / v.len() as f64).sqrt();
            let rc = cx.scm(e, rms(&e.series.carrier)) / cx.scm(n, rms(&n.series.carrier));
            let mc = e.metrics.carrier.mean / n.metrics.carrier.mean;
            j.gt("carrier rms / normal (slightly higher)", rc, x(1.0));
            j.lt("carrier rms / normal (but not much)", rc, x(MUCH));
            (j, format!("planet means within {:.2}% of normal (threshold 1%); carrier force rms ×{:.4} of normal (threshold 1–3; mean ×{mc:.4})", 100.0 * worst, rc.v))
        }),
    );
    for (planets, id) in [(4, "tangential4-p1-highest"), (3, "tangential3-p1-highest")] {
        c.add(
            id,
            if planets == 4 {
                "Planet tangential position error, 4 planets: planet 1 always carries the highest load."
            } else {
                "Planet tangential position error, 3 planets: planet 1 always carries the highest load."
            },
            s.get(planets, PlanetTangential, E25).map(|e| cx.p1_always_highest(e)),
        );
    }
    c.add(
        "position-proportional",
        "Position errors other than planet radial raise sun and carrier forces in proportion to the error size.",
        n4.and_then(|n| cx.proportional(n, &[SunPosition, RingPosition, PlanetTangential])),
    );
    c.add(
        "position4-sun-carrier-own",
        "Position errors, 4 planets: the sun and carrier bearing forces were affected most by sun and carrier errors (the sun's by the sun position error, the carrier's by an error of a pin on the carrier; maximum forces, Fig. 9).",
        POSITION.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let sun: Vec<f64> = rs.iter().map(|r| r.metrics.sun.max).collect();
            let car: Vec<f64> = rs.iter().map(|r| r.metrics.carrier.max).collect();
            let mut j = Judge::default();
            for k in 1..4 {
                j.gt(&format!("sun max, sun position vs {} [N]", POSITION[k].label()), cx.scp(rs[0], sun[0]), cx.scp(rs[k], sun[k]));
            }
            let pin = cx.scp(rs[2], car[2]).max(cx.scp(rs[3], car[3]));
            for k in 0..2 {
                j.gt(&format!("carrier max, larger pin error vs {} [N]", POSITION[k].label()), pin, cx.scp(rs[k], car[k]));
            }
            (j, format!("sun max {} N and carrier max {} N under sun / ring / radial / tangential position", list(&sun, 0), list(&car, 0)))
        }),
    );
    c.add(
        "tangential-most-planet",
        "Planet forces and overload sharing are affected most by the planet tangential error (among position errors).",
        POSITION.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>().map(|rs| {
            let overload: Vec<f64> = rs.iter().map(|r| r.metrics.overload_sharing).collect();
            let peak: Vec<f64> = rs.iter().map(|r| peak_planet(r)).collect();
            let mut j = Judge::default();
            for k in 0..3 {
                j.gt(&format!("overload, tangential vs {}", POSITION[k].label()), cx.ls(rs[3], overload[3]), cx.ls(rs[k], overload[k]));
                j.gt(&format!("peak planet force, tangential vs {} [N]", POSITION[k].label()), cx.pp(rs[3], peak[3]), cx.pp(rs[k], peak[k]));
            }
            (j, format!("overload sharing {} and peak planet force {} N for sun / ring / radial / tangential position", list(&overload, 4), list(&peak, 0)))
        }),
    );
    c.add(
        "tangential4-stress",
        "With 4 planets the planet tangential error raises the maximum critical stress most (among position errors) and lowers the minimum critical stress below normal (critical stresses are absolute values, §2).",
        n4.and_then(|n| {
            let rs = POSITION.iter().map(|&k| s.get(4, k, E25)).collect::<Option<Vec<_>>>()?;
            let max: Vec<f64> = rs.iter().map(|r| r.metrics.max_critical_stress.abs() * 1e-6).collect();
            let tmin = rs[3].metrics.min_critical_stress.abs() * 1e-6;
            let nmin = n.metrics.min_critical_stress.abs() * 1e-6;
            let mut j = Judge::default();
            for k in 0..3 {
                j.gt(&format!("max critical stress, tangential vs {} [MPa]", POSITION[k].label()), cx.st(rs[3], max[3]), cx.st(rs[k], max[k]));
            }
            j.lt("|min critical stress|, tangential vs normal [MPa]", cx.st(rs[3], tmin), cx.st(n, nmin));
            Some((
                j,
                format!(
                    "max critical stress {} MPa (sun / ring / radial / tangential; normal {:.1}); |min critical stress| {tmin:.1} MPa vs normal {nmin:.1} MPa",
                    list(&max, 1),
                    n.metrics.max_critical_stress.abs() * 1e-6
                ),
            ))
        }),
    );
    c.add(
        "four-stronger-than-three",
        "The effects of position errors are stronger with 4 planets (different mesh phasing) than with 3 (same phasing).",
        n4.zip(n3).and_then(|(a, bb)| {
            let (e4, e3) = (cx.overload_rise(4, a, &POSITION)?, cx.overload_rise(3, bb, &POSITION)?);
            let mut j = Judge::default();
            j.gt("mean overload-sharing rise, 4 vs 3 planets", e4, e3);
            Some((j, format!("mean overload-sharing increase over normal of the four position errors at 25 µm: {:.4} (4 planets) vs {:.4} (3 planets)", e4.v, e3.v)))
        }),
    );
}
