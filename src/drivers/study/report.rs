//! The study's outputs: `results.csv` (one row per case, raw and normalised as the paper does)
//! and `report.md` (the table and every finding checked).

use super::budget::AccuracyBudget;
use super::findings::{Finding, Tally, Verdict, reasons, words};
use super::sensitivity::{Sensitivity, VariantFindings};
use super::{CaseResult, ErrorKind, Stat, StudyResults};
use std::fmt::Write as _;

mod explain;

use explain::{comparisons, explanation, open_checks};

/// The reference a case is normalised by (paper §3): with 4 planets everything by the normal
/// case; with 3 planets the sun and carrier forces by the sun position error case of the same
/// size (they are zero in normal conditions), the planets by the normal case.
fn references<'a>(
    s: &'a StudyResults,
    r: &CaseResult,
) -> (Option<&'a CaseResult>, Option<&'a CaseResult>) {
    let normal = s.normal(r.case.planets);
    if r.case.planets == 4 {
        (normal, normal)
    } else {
        let size = if r.case.size > 0.0 {
            r.case.size
        } else {
            25e-6
        };
        (s.get(r.case.planets, ErrorKind::SunPosition, size), normal)
    }
}

fn ratio(a: f64, b: Option<f64>) -> String {
    match b {
        Some(b) if b.abs() > 0.0 => format!("{:.4}", a / b),
        _ => String::new(),
    }
}

/// `results.csv`: forces [N], stresses [Pa], LS and overload dimensionless; `*_norm` columns
/// normalised as the paper does (see [`references`]).
pub fn csv(s: &StudyResults) -> String {
    let max_planets = s.results.iter().map(|r| r.case.planets).max().unwrap_or(0);
    let mut t = String::from("case,planets,error,size_um");
    for b in ["sun", "carrier"] {
        let _ = write!(t, ",{b}_max_N,{b}_p2p_N,{b}_mean_N");
    }
    for i in 1..=max_planets {
        let _ = write!(
            t,
            ",planet{i}_max_N,planet{i}_p2p_N,planet{i}_mean_N,ls{i}_mean,ls{i}_peak"
        );
    }
    t.push_str(",overload_sharing,max_critical_stress_Pa,min_critical_stress_Pa");
    t.push_str(",sun_max_norm,sun_p2p_norm,carrier_max_norm,carrier_p2p_norm");
    for i in 1..=max_planets {
        let _ = write!(t, ",planet{i}_max_norm,planet{i}_p2p_norm");
    }
    t.push_str(",overload_norm,max_critical_stress_norm,min_critical_stress_norm");
    t.push_str(",sun_abs_stress_Pa,ring_abs_stress_Pa");
    for i in 1..=max_planets {
        let _ = write!(t, ",planet{i}_abs_stress_Pa");
    }
    let pairs = planet_pairs(max_planets);
    for kind in ["corr", "corr_avg"] {
        for (a, b) in &pairs {
            let _ = write!(t, ",{kind}_p{}p{}", a + 1, b + 1);
        }
    }
    t.push('\n');
    for r in &s.results {
        let m = &r.metrics;
        let _ = write!(
            t,
            "{},{},{:?},{:.0}",
            r.case.name(),
            r.case.planets,
            r.case.kind,
            r.case.size * 1e6
        );
        for st in [&m.sun, &m.carrier] {
            let _ = write!(t, ",{:.3},{:.3},{:.3}", st.max, st.peak_to_peak, st.mean);
        }
        for i in 0..max_planets {
            match (m.planets.get(i), m.load_sharing.get(i)) {
                (Some(p), Some(l)) => {
                    let _ = write!(
                        t,
                        ",{:.3},{:.3},{:.3},{:.6},{:.6}",
                        p.max, p.peak_to_peak, p.mean, l.mean, l.max
                    );
                }
                _ => t.push_str(",,,,,"),
            }
        }
        let _ = write!(
            t,
            ",{:.6},{:.1},{:.1}",
            m.overload_sharing, m.max_critical_stress, m.min_critical_stress
        );
        let (body_ref, planet_ref) = references(s, r);
        let br = body_ref.map(|x| &x.metrics);
        let pr = planet_ref.map(|x| &x.metrics);
        let _ = write!(
            t,
            ",{},{},{},{}",
            ratio(m.sun.max, br.map(|b| b.sun.max)),
            ratio(m.sun.peak_to_peak, br.map(|b| b.sun.peak_to_peak)),
            ratio(m.carrier.max, br.map(|b| b.carrier.max)),
            ratio(m.carrier.peak_to_peak, br.map(|b| b.carrier.peak_to_peak)),
        );
        for i in 0..max_planets {
            match m.planets.get(i) {
                Some(p) => {
                    let reference = pr.and_then(|x| x.planets.get(i));
                    let _ = write!(
                        t,
                        ",{},{}",
                        ratio(p.max, reference.map(|q| q.max)),
                        ratio(p.peak_to_peak, reference.map(|q| q.peak_to_peak))
                    );
                }
                None => t.push_str(",,"),
            }
        }
        let _ = write!(
            t,
            ",{},{},{}",
            ratio(m.overload_sharing, pr.map(|x| x.overload_sharing)),
            ratio(m.max_critical_stress, pr.map(|x| x.max_critical_stress)),
            ratio(m.min_critical_stress, pr.map(|x| x.min_critical_stress)),
        );
        let _ = write!(t, ",{:.1},{:.1}", m.sun_abs_stress, m.ring_abs_stress);
        for i in 0..max_planets {
            match m.planet_abs_stress.get(i) {
                Some(v) => {
                    let _ = write!(t, ",{v:.1}");
                }
                None => t.push(','),
            }
        }
        // The correlations the findings form of the planet forces, raw and mesh-averaged
        // (what scripts/study-sweep measures their error from).
        let se = &r.series;
        let avg: Vec<Vec<f64>> = se
            .planets
            .iter()
            .map(|v| super::findings::mesh_average(v, se.dt, se.mesh_frequency))
            .collect();
        for signals in [&se.planets, &avg] {
            for &(a, b) in &pairs {
                match (signals.get(a), signals.get(b)) {
                    (Some(x), Some(y)) => {
                        let _ = write!(t, ",{:.6}", super::findings::correlation(x, y));
                    }
                    _ => t.push(','),
                }
            }
        }
        t.push('\n');
    }
    t
}

/// Every pair of `n` planets, (0, 1), (0, 2), …
fn planet_pairs(n: usize) -> Vec<(usize, usize)> {
    (0..n)
        .flat_map(|a| (a + 1..n).map(move |b| (a, b)))
        .collect()
}

/// `report.md`: what was run, the table, and every finding with ✓ / ✗ and its numbers.
pub fn markdown(
    s: &StudyResults,
    findings: &[Finding],
    sensitivity: Option<&Sensitivity>,
    figures: &[(String, String)],
) -> String {
    let mut t = String::new();
    let _ = writeln!(t, "# The paper's parametric study, reproduced\n");
    let budget = AccuracyBudget::committed();
    let _ = writeln!(
        t,
        "{} tier, HHT-α, dt = {:e} s, {}; nominal 1620 rpm and 1412 N·m; each case settles, \
         then records one carrier revolution. {} cases in {:.1} s on {} worker threads. \
         Generated by `gearbox-twin study`; numbers are this model's, the claims are the \
         paper's (§2–4). {}\n",
        match s.tier {
            crate::config::Tier::Realtime => "Real-time",
            crate::config::Tier::Reference => "Reference",
        },
        s.time_step,
        match s.band {
            Some(b) => format!(
                "forces and stresses resolved to {:.0} kHz (`study::STUDY_BAND`: the paper's \
                 1e-4 s step resolves nothing above 5 kHz, and above 4 kHz this model's \
                 lightly damped ~11 kHz sun modes converge at no step, docs/model.md)",
                b / 1e3
            ),
            None => "the full band of the step".to_string(),
        },
        s.results.len(),
        s.wall,
        s.threads,
        if s.time_step > budget.time_step * 1.01 {
            "This time step is coarser than the one the accuracy budget was measured at, so \
             the budget's margins understate this study's error (docs/model.md, \"What the time \
             step gets right\")."
                .to_string()
        } else {
            what_the_step_gets_right(s, &budget)
        }
    );
    let tally = Tally::of(findings);
    let _ = writeln!(
        t,
        "**Findings: {}.** Of the {} decided, {} hold ({:.0}%; the floor is 90% of the decided: {}).\n",
        tally.headline(),
        tally.decided(),
        tally.held,
        100.0 * tally.held as f64 / tally.decided().max(1) as f64,
        if tally.meets_floor() {
            "met"
        } else {
            "not met"
        }
    );
    let _ = writeln!(
        t,
        "Each number a finding compares carries the error the accuracy budget \
         (`docs/study/accuracy_budget.json`, src/drivers/study/budget.rs) gives its kind in its own \
         case (table below), propagated linearly (worst case) through the ratios, differences \
         and spreads the finding forms; a comparison is decided only when its two sides differ \
         by more than their errors together, otherwise it and its finding are undecided (?). \
         Stresses carry the FE mesh's {} besides the time step's. A case the study-step sweep \
         does not hold takes stresses {} and correlations ±{}. The budget is for dt = {:e} s{}. \
         Provenance: {}\n",
        pct(budget.stress_mesh),
        pct(budget.stress),
        budget.correlation,
        budget.time_step,
        if (s.time_step - budget.time_step).abs() > 0.01 * budget.time_step {
            ", not this study's step: the margins here are not this step's errors, and the \
             verdicts are only as good as the budget is for it"
        } else {
            ", the step of this study"
        },
        budget.provenance
    );
    t.push_str(&budget_table(s, &budget));
    t.push_str(&words_section());
    let _ = writeln!(t, "## Results\n");
    let _ = writeln!(
        t,
        "Forces in N (max / peak-to-peak), LS in %, stresses in MPa. Normalised values \
         (`results.csv`, `*_norm`): 4 planets by the normal case; 3 planets sun and carrier \
         by the sun position case, planets by the normal case.\n"
    );
    let _ = writeln!(
        t,
        "| case | sun max / p-p | carrier max / p-p | planet 1 max / p-p | mean LS 1…N | peak LS 1 | overload | max / min critical stress |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    let mp = |st: &Stat| format!("{:.0} / {:.0}", st.max, st.peak_to_peak);
    for r in &s.results {
        let m = &r.metrics;
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {:.2} | {:.4} | {:.1} / {:.1} |",
            r.case.name(),
            mp(&m.sun),
            mp(&m.carrier),
            mp(&m.planets[0]),
            m.load_sharing
                .iter()
                .map(|l| format!("{:.2}", 100.0 * l.mean))
                .collect::<Vec<_>>()
                .join(", "),
            100.0 * m.load_sharing[0].max,
            m.overload_sharing,
            m.max_critical_stress * 1e-6,
            m.min_critical_stress * 1e-6
        );
    }
    let _ = writeln!(t, "\n## Findings\n");
    for f in findings {
        let _ = writeln!(
            t,
            "- {} **{}** {}  \n  {}  \n  {}{}",
            f.verdict.mark(),
            f.id,
            f.claim,
            f.evidence,
            comparisons(f),
            reasons::of_finding(f, 3).map_or(String::new(), |why| format!("  \n  Why: {why}."))
        );
    }
    let failed: Vec<&Finding> = findings
        .iter()
        .filter(|f| f.verdict == Verdict::Failed)
        .collect();
    if !failed.is_empty() {
        let _ = writeln!(t, "\n## Where the model disagrees with the paper\n");
        // A cause shared by several findings is written out once, at its first.
        let mut causes: Vec<(String, &str)> = Vec::new();
        for f in failed {
            let (own, cause) = explanation(f.id, s);
            let cause = match cause {
                Some(c) => match causes.iter().find(|(text, _)| *text == c) {
                    Some((_, first)) => format!("; the cause is the one given under **{first}**."),
                    None => {
                        causes.push((c.clone(), f.id));
                        format!(": {c}")
                    }
                },
                None => String::new(),
            };
            let _ = writeln!(
                t,
                "- **{}**: {} ({}){own}{cause} Why: {}.",
                f.id,
                open_checks(f, Verdict::Failed),
                if f.checks.iter().any(|c| c.verdict == Verdict::Undecided) {
                    "and undecided besides: ".to_string() + &open_checks(f, Verdict::Undecided)
                } else {
                    "every other comparison holds".to_string()
                },
                reasons::of_finding(f, 3).unwrap_or_default(),
                own = if own.is_empty() {
                    String::new()
                } else {
                    format!(". {own}")
                }
            );
        }
    }
    let undecided: Vec<&Finding> = findings
        .iter()
        .filter(|f| f.verdict == Verdict::Undecided)
        .collect();
    if !undecided.is_empty() {
        let _ = writeln!(t, "\n## Undecided: inside the model's own error\n");
        let _ = writeln!(
            t,
            "These findings turn on differences smaller than the errors the accuracy budget \
             gives the numbers compared in their cases (value ± error); none fails outright. \
             Smaller errors (a finer study step) would decide them.\n"
        );
        for f in undecided {
            let _ = writeln!(
                t,
                "- **{}**: {}. Why: {}.",
                f.id,
                open_checks(f, Verdict::Undecided),
                reasons::of_finding(f, 3).unwrap_or_default()
            );
        }
    }
    if let Some(sensitivity) = sensitivity {
        t.push_str(&sensitivity_section(findings, sensitivity));
    }
    if !figures.is_empty() {
        let _ = writeln!(t, "\n## Figures\n");
        for (file, caption) in figures {
            let _ = writeln!(t, "![{caption}]({file})\n");
        }
    }
    t
}

/// The range over the study's cases of each kind of error the budget gives them (what the
/// study's step gets right, against the 1e-6 s reference).
fn what_the_step_gets_right(s: &StudyResults, b: &AccuracyBudget) -> String {
    let e: Vec<_> = s.results.iter().map(|r| b.of(&r.case).0).collect();
    let range = |f: fn(&super::budget::CaseErrors) -> f64| {
        let (lo, hi) = e
            .iter()
            .map(f)
            .fold((f64::MAX, 0.0_f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
        format!("{}–{}", pct(lo.min(hi)), pct(hi))
    };
    format!(
        "What this step gets right, per case against the 1e-6 s reference (the accuracy budget \
         below, the step's error and the reference's own): planet means {}, planet peaks {}, \
         planet peak-to-peaks {}, sun and carrier means {} and peaks {}, stresses {}; \
         correlations ±{:.3}–{:.3}.",
        range(|c| c.planet_mean),
        range(|c| c.planet_peak),
        range(|c| c.planet_peak_to_peak),
        range(|c| c.sun_carrier_mean),
        range(|c| c.sun_carrier_peak_to_peak),
        range(|c| c.stress),
        e.iter().map(|c| c.correlation).fold(f64::MAX, f64::min),
        e.iter().map(|c| c.correlation).fold(0.0, f64::max),
    )
}

/// The words of the paper and the one threshold each is tested with
/// ([`words::words`]).
fn words_section() -> String {
    let mut t = String::from(
        "## The paper's words and their thresholds\n\nOne threshold per word, defined once \
         (src/drivers/study/findings/words.rs) and used by every finding that uses the word.\n\n\
         | the paper's words | tested as |\n|---|---|\n",
    );
    for (w, rule) in words::words() {
        let _ = writeln!(t, "| {w} | {rule} |");
    }
    t.push('\n');
    t
}

/// A fraction as a percentage, e.g. `11%`, `0.1%`.
fn pct(x: f64) -> String {
    let s = format!("{:.2}", 100.0 * x);
    format!("{}%", s.trim_end_matches('0').trim_end_matches('.'))
}

/// The report's section on the variants of what the paper does not give: how many findings
/// hold under each, and every finding that some variant decides otherwise than the study.
fn sensitivity_section(findings: &[Finding], sensitivity: &Sensitivity) -> String {
    let variants = &sensitivity.variants;
    let mut t = String::new();
    let verdict_in =
        |v: &VariantFindings, id: &str| v.findings.iter().find(|f| f.id == id).map(|f| f.verdict);
    let _ = writeln!(t, "\n## Sensitivity to what the paper does not give\n");
    let _ = writeln!(
        t,
        "The paper gives neither the carrier's mass nor how the carrier is held (it names only \
         the sun and the planets as sitting on bearings). The study above assumes {}; each \
         column below changes one of those estimates and runs every case again \
         (`study::sensitivity`). These are not fits: the study's own numbers are the ones \
         above.\n",
        sensitivity.baseline
    );
    let _ = write!(t, "| finding | this study |");
    for v in variants {
        let _ = write!(t, " {} |", v.label);
    }
    let _ = writeln!(t, "\n|---|---|{}", "---|".repeat(variants.len()));
    let count = |f: &[Finding]| Tally::of(f).headline();
    let _ = write!(
        t,
        "| **findings held / failed / undecided** | **{}** |",
        count(findings)
    );
    for v in variants {
        let _ = write!(t, " **{}** |", count(&v.findings));
    }
    let _ = writeln!(t);
    let mut robust = 0;
    for f in findings {
        let others: Vec<Option<Verdict>> = variants.iter().map(|v| verdict_in(v, f.id)).collect();
        if others.iter().all(|h| *h == Some(f.verdict)) {
            robust += 1;
            continue;
        }
        let _ = write!(t, "| {} | {} |", f.id, f.verdict.mark());
        for h in others {
            let _ = write!(t, " {} |", h.map_or("–", Verdict::mark));
        }
        let _ = writeln!(t);
    }
    let _ = writeln!(
        t,
        "\n{robust} of the {} findings come out the same in every variant (not listed).",
        findings.len()
    );
    t
}

/// The accuracy budget of each planet count and error kind of the study (relative errors),
/// and what it was measured from.
fn budget_table(s: &StudyResults, b: &AccuracyBudget) -> String {
    let mut t = String::from(
        "| case | planet mean | planet peak, LS | planet p-p | sun, carrier mean | sun, carrier peak, p-p | stresses | correlations | measured in |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in &s.results {
        let (e, measured) = b.of(&r.case);
        let mut from: Vec<String> = b
            .cases
            .iter()
            .filter(|c| c.planets == r.case.planets && c.kind == Some(r.case.kind))
            .map(|c| format!("`{}`", c.name))
            .collect();
        if b.study_cases.iter().any(|(n, _)| *n == r.case.name()) {
            from.push("the study-step sweep".into());
        }
        let from = if measured {
            from.join(", ")
        } else {
            "not measured: the worst of every sweep case".to_string()
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | ±{:.3} | {} |",
            r.case.name(),
            pct(e.planet_mean),
            pct(e.planet_peak),
            pct(e.planet_peak_to_peak),
            pct(e.sun_carrier_mean),
            pct(e.sun_carrier_peak_to_peak),
            pct(e.stress),
            e.correlation,
            from
        );
    }
    t.push('\n');
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use Verdict::{Failed, Held, Undecided};

    fn finding(id: &'static str, verdict: Verdict) -> Finding {
        Finding {
            id,
            claim: "",
            verdict,
            holds: verdict == Held,
            evidence: String::new(),
            checks: Vec::new(),
        }
    }

    /// The table on made-up results: a finding is listed if and only if some variant decides
    /// it otherwise (held, failed or undecided) or lacks it (–), with every cell and each
    /// column's count in its place.
    #[test]
    fn the_sensitivity_table_lists_each_finding_a_variant_decides_otherwise() {
        let study = vec![
            finding("a", Held),
            finding("b", Failed),
            finding("c", Held),
            finding("d", Undecided),
        ];
        let sensitivity = Sensitivity {
            baseline: "a 3 kg carrier".into(),
            variants: vec![
                VariantFindings {
                    label: "V1",
                    findings: vec![
                        finding("a", Held),
                        finding("b", Held),
                        finding("c", Held),
                        finding("d", Undecided),
                    ],
                },
                VariantFindings {
                    label: "V2",
                    findings: vec![finding("a", Held), finding("b", Failed), finding("d", Held)],
                },
            ],
        };
        let t = sensitivity_section(&study, &sensitivity);
        assert!(t.contains("The study above assumes a 3 kg carrier;"));
        let rows: Vec<&str> = t.lines().filter(|l| l.starts_with("| ")).collect();
        assert_eq!(
            rows,
            [
                "| finding | this study | V1 | V2 |",
                "| **findings held / failed / undecided** | **2 held / 1 failed / 1 undecided of 4** | **3 held / 0 failed / 1 undecided of 4** | **2 held / 1 failed / 0 undecided of 3** |",
                "| b | ✗ | ✓ | ✗ |",
                "| c | ✓ | ✓ | – |",
                "| d | ? | ? | ✓ |",
            ]
        );
        assert!(t.contains("1 of the 4 findings come out the same in every variant"));
    }

    #[test]
    fn percentages_drop_trailing_zeros() {
        assert_eq!(pct(0.11), "11%");
        assert_eq!(pct(0.001), "0.1%");
        assert_eq!(pct(0.0125), "1.25%");
    }
}
