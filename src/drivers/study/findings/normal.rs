//! The paper's findings of §2 (the sun's stresses, whole-teeth thickness errors) and §3.1 (normal conditions).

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
    // §2: the sun's stresses are the largest of any gear.
    c.add(
        "sun-stress-largest",
        "The maximum stresses of the sun gear were always larger than those of the other gears (§2; largest |principal fillet stress| of each gear, every case).",
        (!s.results.is_empty()).then(|| {
            let mut j = Judge::default();
            let mut worst: Option<(f64, String)> = None;
            for r in &s.results {
                let m = &r.metrics;
                let other = m.planet_abs_stress.iter().copied().fold(m.ring_abs_stress, f64::max);
                j.gt(&format!("{} sun vs largest other [MPa]", r.case.name()), cx.st(r, m.sun_abs_stress * 1e-6), cx.st(r, other * 1e-6));
                let q = m.sun_abs_stress / other;
                if worst.as_ref().is_none_or(|w| q < w.0) {
                    worst = Some((q, format!("{}: sun {:.1} MPa, ring {:.1} MPa, planets {} MPa", r.case.name(), m.sun_abs_stress * 1e-6, m.ring_abs_stress * 1e-6, list(&m.planet_abs_stress.iter().map(|v| v * 1e-6).collect::<Vec<_>>(), 1))));
                }
            }
            let (q, text) = worst.unwrap_or_default();
            (j, format!("least sun / other ratio ×{q:.3} in {text}"))
        }),
    );

    // §2: the whole-teeth thickness errors, and the load sharing against the error size.
    c.add(
        "wholethick-like-normal",
        "When every tooth of the sun or ring gear has a thickness error, the magnitudes and patterns of the bearing forces are almost similar to those of normal conditions, irrespective of the error size (§2; 4 planets, 25 and 50 µm).",
        n4.and_then(|n| {
            let rs: Vec<&CaseResult> = [SunThicknessWhole, RingThicknessWhole]
                .iter()
                .flat_map(|&k| [E25, E50].map(|size| s.get(4, k, size)))
                .collect::<Option<Vec<_>>>()?;
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for r in rs {
                let name = r.case.name();
                let means: Vec<f64> = r.metrics.planets.iter().map(|p| p.mean).collect();
                let worst_peak = r.metrics.planets.iter().zip(&n.metrics.planets).map(|(a, b)| (a.max / b.max - 1.0).abs()).fold(0.0, f64::max);
                for (i, (a, b)) in r.metrics.planets.iter().zip(&n.metrics.planets).enumerate() {
                    j.lt(&format!("{name}: spread of planet {} mean and normal's", i + 1), Est::spread(&[cx.pm(r, a.mean), cx.pm(n, b.mean)]), x(SAME_MEAN));
                    j.lt(&format!("{name}: spread of planet {} peak and normal's", i + 1), Est::spread(&[cx.pp(r, a.max), cx.pp(n, b.max)]), x(SAME_PEAK));
                }
                let _ = means;
                let pattern = correlation(&r.series.planets[0], &n.series.planets[0]);
                let e = cx.e(r).correlation.max(cx.e(n).correlation);
                j.gt(&format!("{name}: correlation of planet 1's force with normal's (pattern)"), Est { v: pattern, e }, x(IN_PHASE));
                for (body, a, b) in [("sun", r.metrics.sun.max, n.metrics.sun.max), ("carrier", r.metrics.carrier.max, n.metrics.carrier.max)] {
                    j.lt(&format!("{name}: spread of the {body} max and normal's"), Est::spread(&[cx.scp(r, a), cx.scp(n, b)]), x(SAME_PEAK));
                }
                ev.push(format!("{name}: planet peaks within {:.2}% of normal, planet 1 pattern correlation {pattern:.3}, sun / carrier max {:.0} / {:.0} N (normal {:.0} / {:.0})", 100.0 * worst_peak, r.metrics.sun.max, r.metrics.carrier.max, n.metrics.sun.max, n.metrics.carrier.max));
            }
            Some((j, format!("{} (almost similar: means within {}%, peaks within {}%; pattern: correlation above {IN_PHASE})", ev.join("; "), 100.0 * SAME_MEAN, 100.0 * SAME_PEAK)))
        }),
    );
    c.add(
        "ls-proportional",
        "The load sharing is proportional to the absolute magnitude of the error (§2, after Bodas and Kahraman; planet 1's mean LS shift from 1/N at 50 µm against 25 µm, the planet errors, which shift it; 4 planets).",
        n4.and_then(|n| {
            let mut j = Judge::default();
            let mut ev = Vec::new();
            for kind in [PlanetRadial, PlanetTangential, PlanetRunout, PlanetThickness] {
                let (a, bb) = (s.get(4, kind, E25)?, s.get(4, kind, E50)?);
                let shift = |r: &CaseResult| cx.lsm(r, r.metrics.load_sharing[0].mean) - cx.lsm(n, n.metrics.load_sharing[0].mean);
                let ratio = shift(bb) / shift(a);
                j.within(&format!("{}, LS shift 50 / 25 µm", kind.label()), ratio, PROPORTION.0, PROPORTION.1);
                ev.push(format!("{} ×{:.2} ({:+.3} / {:+.3} points)", kind.label(), ratio.v, 100.0 * shift(bb).v, 100.0 * shift(a).v));
            }
            Some((j, format!("planet 1's mean LS shift from normal, 50 µm / 25 µm: {} (in proportion: {}–{})", ev.join("; "), PROPORTION.0, PROPORTION.1)))
        }),
    );

    // Normal, 4 planets.
    c.add(
        "normal4-steady",
        "Normal, 4 planets: steady state after a short transient.",
        n4.map(|n| {
            let a = averaged(n, 0);
            let h = a.len() / 2;
            let (m1, m2) = (Stat::of(&a[..h]).mean, Stat::of(&a[h..]).mean);
            let d = ((cx.pm(n, m1) - cx.pm(n, m2)) / cx.pm(n, m2)).abs();
            let mut j = Judge::default();
            j.lt("relative change of planet 1's mean between the halves", d, x(SAME_MEAN));
            (j, format!("planet 1 mean force {m1:.1} N (first half of the revolution) vs {m2:.1} N (second half)"))
        }),
    );
    c.add(
        "normal4-sun-carrier-small",
        "Normal, 4 planets: sun and carrier bearing forces much smaller than planet forces.",
        n4.map(|n| {
            let p = planet_mean_force(n);
            let (sm, cm) = (n.metrics.sun.max, n.metrics.carrier.max);
            let mut j = Judge::default();
            j.gt("mean planet vs 3 × peak sun [N]", cx.pm(n, p), cx.scp(n, sm) * MUCH);
            j.gt("mean planet vs 3 × peak carrier [N]", cx.pm(n, p), cx.scp(n, cm) * MUCH);
            (j, format!("peak sun {sm:.0} N, peak carrier {cm:.0} N, mean planet {p:.0} N (much smaller: a third)"))
        }),
    );
    c.add(
        "normal4-phases",
        "Normal, 4 planets: the planets have different phases (unequal spacing).",
        n4.map(|n| {
            let mut j = Judge::default();
            let mut cs = Vec::new();
            let p = &n.series.planets;
            for a in 0..p.len() {
                for b2 in a + 1..p.len() {
                    let r = correlation(&p[a], &p[b2]);
                    cs.push(format!("p{}–p{} {r:.2}", a + 1, b2 + 1));
                    j.lt(
                        &format!("correlation p{}–p{}", a + 1, b2 + 1),
                        cx.corr(n, r),
                        x(IN_PHASE),
                    );
                }
            }
            (
                j,
                format!(
                    "correlation of the planet forces {} (different phases: below {IN_PHASE})",
                    cs.join(", ")
                ),
            )
        }),
    );
    c.add(
        "normal4-ls",
        "Normal, 4 planets: LS about 25% each, small overload.",
        n4.map(|n| {
            let l: Vec<f64> = n.metrics.load_sharing.iter().map(|l| l.mean).collect();
            let mut j = Judge::default();
            for (i, &v) in l.iter().enumerate() {
                j.lt(
                    &format!("|LS{} − 25%|", i + 1),
                    (cx.lsm(n, v) - x(0.25)).abs(),
                    x(ABOUT_SHARE),
                );
            }
            j.lt(
                "overload sharing",
                cx.ls(n, n.metrics.overload_sharing),
                x(SMALL_OVERLOAD),
            );
            (
                j,
                format!(
                    "mean LS {} %; overload sharing {:.4} (thresholds 25 ± 2%, < 1.1)",
                    l.iter()
                        .map(|v| format!("{:.2}", 100.0 * v))
                        .collect::<Vec<_>>()
                        .join(", "),
                    n.metrics.overload_sharing
                ),
            )
        }),
    );
    c.add(
        "normal4-mesh-frequency",
        "Normal, 4 planets: forces fluctuate at the mesh frequency.",
        n4.map(|n| {
            let share = harmonic_share(&n.series.planets[0], n.series.dt, n.series.mesh_frequency, 5);
            let mut j = Judge::default();
            // The share is a ratio of the ripple's powers: known to the planet peaks' error.
            j.gt("share of planet 1's variance at the mesh harmonics", Est { v: share, e: cx.e(n).planet_peak }, x(MOSTLY));
            (j, format!("{:.0}% of planet 1's force variance is at the mesh frequency {:.1} Hz and its harmonics 2–5 (threshold 50%)", 100.0 * share, n.series.mesh_frequency))
        }),
    );

    // Normal, 3 planets.
    c.add(
        "normal3-identical",
        "Normal, 3 planets: all planet forces identical; sun and carrier bearing forces zero.",
        n3.map(|n| {
            let p = planet_mean_force(n);
            let worst = (0..n.series.time.len())
                .map(|k| spread(&n.series.planets.iter().map(|v| v[k]).collect::<Vec<_>>()))
                .fold(0.0, f64::max);
            let (sm, cm) = (n.metrics.sun.max, n.metrics.carrier.max);
            let mut j = Judge::default();
            // A symmetry of the model, which no time-step error breaks: no margin.
            j.lt("largest planet-to-planet difference at any step (relative)", x(worst), x(EXACT));
            j.lt("peak sun vs 1% of a planet's mean [N]", cx.scp(n, sm), cx.pm(n, p) * ZERO);
            j.lt("peak carrier vs 1% of a planet's mean [N]", cx.scp(n, cm), cx.pm(n, p) * ZERO);
            (j, format!("largest planet-to-planet difference {:.4}% at any step (threshold 0.1%); peak sun {sm:.2} N, carrier {cm:.2} N (zero: below 1% of {p:.0} N)", 100.0 * worst))
        }),
    );
    c.add(
        "normal3-teeth-in-contact",
        "Normal, 3 planets: any variation of the planet forces results from the changes in the number of teeth in contact at each mesh (the share of planet 1's force variance a straight line in its sun and ring pairs in contact explains).",
        n3.map(|n| {
            let pairs: Vec<f64> = n.series.planet1_pairs.iter().map(|&k| k as f64).collect();
            let r = correlation(&n.series.planets[0], &pairs);
            let mut j = Judge::default();
            // r² with the correlation's error, 2|r|·e to first order.
            let e = cx.e(n).correlation;
            j.gt("share of planet 1's variance explained by its pairs in contact (r²)", Est { v: r * r, e: 2.0 * r.abs() * e }, x(MOSTLY));
            let counts = Stat::of(&pairs);
            (j, format!("correlation of planet 1's force with its pairs in contact {r:.3} (r² {:.2}; resulted from: more than {:.0}%), pairs in contact {:.0}–{:.0}", r * r, 100.0 * MOSTLY, counts.min, counts.max))
        }),
    );
}
