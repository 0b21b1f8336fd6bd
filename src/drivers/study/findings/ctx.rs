//! What every section of the findings works from: the study's results and, for each number,
//! the error the accuracy budget gives its kind in its own case.

use super::Est;
use super::est::Judge;
use super::words::{SAME_MEAN, SAME_PEAK};
use crate::drivers::study::budget::{AccuracyBudget, CaseErrors};
use crate::drivers::study::{CaseResult, ErrorKind, Stat, StudyResults};

/// The error sizes of the study [m].
pub(crate) const E25: f64 = 25e-6;
pub(crate) const E50: f64 = 50e-6;

/// The error kinds of each family, in the paper's order.
pub(crate) const POSITION: [ErrorKind; 4] = [
    ErrorKind::SunPosition,
    ErrorKind::RingPosition,
    ErrorKind::PlanetRadial,
    ErrorKind::PlanetTangential,
];
pub(crate) const RUNOUTS: [ErrorKind; 3] = [
    ErrorKind::SunRunout,
    ErrorKind::RingRunout,
    ErrorKind::PlanetRunout,
];
pub(crate) const THICKNESSES: [ErrorKind; 3] = [
    ErrorKind::SunThickness,
    ErrorKind::RingThickness,
    ErrorKind::PlanetThickness,
];
/// "Position and runout errors" beside which thickness errors are small: all but the planet
/// radial error, which the paper itself finds close to normal.
pub(crate) const STRONG: [ErrorKind; 6] = [
    ErrorKind::SunPosition,
    ErrorKind::RingPosition,
    ErrorKind::PlanetTangential,
    ErrorKind::SunRunout,
    ErrorKind::RingRunout,
    ErrorKind::PlanetRunout,
];

/// A threshold or a count: no error.
pub(crate) fn x(v: f64) -> Est {
    Est::exact(v)
}

/// The study and its budget; each method gives a number of case `r` with the error of its
/// kind there.
pub(crate) struct Ctx<'a> {
    pub s: &'a StudyResults,
    pub b: &'a AccuracyBudget,
}

impl Ctx<'_> {
    pub fn e(&self, r: &CaseResult) -> CaseErrors {
        self.b.of(&r.case).0
    }

    /// Mean of a planet bearing force.
    pub fn pm(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).planet_mean)
    }

    /// Peak of a planet bearing force.
    pub fn pp(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).planet_peak)
    }

    /// Peak-to-peak of a planet bearing force or of its load sharing.
    pub fn ppp(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).planet_peak_to_peak)
    }

    /// Mean (or rms) of the sun or carrier bearing force.
    pub fn scm(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).sun_carrier_mean)
    }

    /// Peak, minimum or peak-to-peak of the sun or carrier bearing force.
    pub fn scp(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).sun_carrier_peak_to_peak)
    }

    /// A force added to normal by an error (a difference of two cases): the worse case's.
    pub fn added(&self, r: &CaseResult, n: &CaseResult, v: f64) -> Est {
        Est::rel(
            v,
            self.e(r).sun_carrier_mean.max(self.e(n).sun_carrier_mean),
        )
    }

    /// A critical (fillet) stress.
    pub fn st(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).stress)
    }

    /// Peak and overload sharing follow the planet peaks.
    pub fn ls(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).planet_peak)
    }

    /// Mean load sharing follows the planet means.
    pub fn lsm(&self, r: &CaseResult, v: f64) -> Est {
        Est::rel(v, self.e(r).planet_mean)
    }

    /// A correlation of two signals (absolute error on the −1…1 scale).
    pub fn corr(&self, r: &CaseResult, v: f64) -> Est {
        Est {
            v,
            e: self.e(r).correlation,
        }
    }

    /// The spread of `v`, each value with the error `f` gives it.
    pub fn spread_of(
        &self,
        r: &CaseResult,
        v: &[f64],
        f: fn(&Self, &CaseResult, f64) -> Est,
    ) -> Est {
        Est::spread(&v.iter().map(|&y| f(self, r, y)).collect::<Vec<_>>())
    }

    /// "Almost the same" bearing forces of two cases `a` and `b`: the spread of their sun and
    /// of their carrier means within [`SAME_MEAN`], of their maxima within [`SAME_PEAK`] (raw
    /// forces, as the paper's figures show them). The evidence text.
    pub fn same_forces(&self, j: &mut Judge, a: &CaseResult, b: &CaseResult) -> String {
        let mut ev = Vec::new();
        for (body, st) in [
            (
                "sun",
                (|r: &CaseResult| r.metrics.sun) as fn(&CaseResult) -> Stat,
            ),
            ("carrier", |r: &CaseResult| r.metrics.carrier),
        ] {
            let (sa, sb) = (st(a), st(b));
            j.lt(
                &format!("spread of the {body} means"),
                Est::spread(&[self.scm(a, sa.mean), self.scm(b, sb.mean)]),
                x(SAME_MEAN),
            );
            j.lt(
                &format!("spread of the {body} maxima"),
                Est::spread(&[self.scp(a, sa.max), self.scp(b, sb.max)]),
                x(SAME_PEAK),
            );
            ev.push(format!(
                "{body} mean {:.0} / {:.0} N, max {:.0} / {:.0} N",
                sa.mean, sb.mean, sa.max, sb.max
            ));
        }
        format!(
            "{} ({} / {}; the same: means within {}%, maxima within {}%)",
            ev.join("; "),
            a.case.name(),
            b.case.name(),
            100.0 * SAME_MEAN,
            100.0 * SAME_PEAK
        )
    }

    /// "Planet 1 always has the highest load" in case `e`: its mean above every other
    /// planet's, and its mesh-averaged force the highest in [`super::words::ALWAYS`] of the
    /// steps.
    pub fn p1_always_highest(&self, e: &CaseResult) -> (Judge, String) {
        let means: Vec<f64> = e.metrics.planets.iter().map(|p| p.mean).collect();
        let mut j = Judge::default();
        for (i, &m) in means.iter().enumerate().skip(1) {
            j.gt(
                &format!("planet 1 vs planet {} mean [N]", i + 1),
                self.pm(e, means[0]),
                self.pm(e, m),
            );
        }
        let series = &e.series.planets;
        super::est::always(
            &mut j,
            "planet 1's mesh-averaged force the highest",
            (0..e.series.time.len()).map(|k| {
                let m = super::signals::mesh_average_at(series, e, k);
                m.iter().skip(1).fold(super::Verdict::Held, |v, &y| {
                    v.and(self.pm(e, m[0]).gt(self.pm(e, y)))
                })
            }),
        );
        (
            j,
            format!("mean planet forces {} N", super::est::list(&means, 0)),
        )
    }

    /// "In proportion to the error size" for the `kinds` (4 planets): the force each adds to
    /// normal `n` (rms of the vector difference, sun and carrier), 50 µm over 25 µm, within
    /// [`super::words::PROPORTION`]; `None` unless every case was run.
    pub fn proportional(&self, n: &CaseResult, kinds: &[ErrorKind]) -> Option<(Judge, String)> {
        use super::words::PROPORTION;
        let mut j = Judge::default();
        let mut evidence = Vec::new();
        for &kind in kinds {
            let (a, bb) = (self.s.get(4, kind, E25)?, self.s.get(4, kind, E50)?);
            for (body, carrier) in [("sun", false), ("carrier", true)] {
                let add = |r: &CaseResult| {
                    self.added(r, n, super::signals::added_force_rms(r, n, carrier))
                };
                let ratio = add(bb) / add(a);
                j.within(
                    &format!("{} {body}, 50 / 25 µm", kind.label()),
                    ratio,
                    PROPORTION.0,
                    PROPORTION.1,
                );
                evidence.push(format!("{} {body} ×{:.2}", kind.label(), ratio.v));
            }
        }
        Some((
            j,
            format!(
                "force added by the error (rms of the vector difference from normal), 50 µm / \
                 25 µm: {} (in proportion: {}–{})",
                evidence.join("; "),
                PROPORTION.0,
                PROPORTION.1
            ),
        ))
    }

    /// The mean rise of the overload sharing over normal `n` of the `kinds` at 25 µm; `None`
    /// unless every one was run.
    pub fn overload_rise(
        &self,
        planets: usize,
        n: &CaseResult,
        kinds: &[ErrorKind],
    ) -> Option<Est> {
        let v: Vec<Est> = kinds
            .iter()
            .filter_map(|&k| self.s.get(planets, k, E25))
            .map(|r| {
                self.ls(r, r.metrics.overload_sharing) - self.ls(n, n.metrics.overload_sharing)
            })
            .collect();
        (v.len() == kinds.len())
            .then(|| v.iter().fold(x(0.0), |a, &y| a + y) * (1.0 / v.len() as f64))
    }
}
