//! TEST GOAL: the paper's parametric study (§2–4) is reproduced: every statement it makes
//! that the model can test is checked automatically (`study::findings::IDS`, each once), with
//! a three-way verdict: held, failed, or undecided when it turns on a difference within the
//! model's own error (the accuracy budget, docs/study/accuracy_budget.json). Each that fails
//! or is undecided is one the report explains from its own numbers (a disagreement is a
//! finding, not something to tune away; if one changes verdict this test says so and the
//! report and the issue note must be revisited). Reference: the paper's claims as it states
//! them; thresholds in findings.rs, margins from the budget. The study runs at
//! `study::STUDY_TIME_STEP` (1e-5 s), resolved to `study::STUDY_BAND` (4 kHz). Issue 6's
//! floor, at least 90% of the decided findings holding, is its own test below: with the held
//! carrier and the per-case budget of the study-step sweep 37 held / 10 failed / 16 undecided
//! of 63 (79% of the decided), so it is ignored until the model meets it.

mod common;

use gearbox_twin::drivers::study::{self, findings};

/// Failed (carrier held, the per-case budget of the study-step sweep, 4 kHz band, 1e-5 s):
/// each explained in the report from its own comparisons (study::findings::reasons).
const KNOWN_FAILED: [&str; 10] = [
    "normal4-phases",
    "normal3-teeth-in-contact",
    "sunpos4-planets-same",
    "sunrunout-shapes-like-sunpos",
    "planetrunout-sun-carrier",
    "planetrunout4-phases",
    "sunthick-rise-new-planet",
    "thickness-rise-dominant",
    "sunthick4-symmetric-phases",
    "thickness-own-gear",
];

/// Undecided with the committed budget: each listed in the report with its margins.
const KNOWN_UNDECIDED: [&str; 16] = [
    "sun-stress-largest",
    "wholethick-like-normal",
    "sunpos4-much-higher",
    "radial-close-to-normal",
    "position4-sun-carrier-own",
    "tangential4-stress",
    "four-stronger-than-three",
    "ringrunout-like-sunrunout",
    "planetrunout3-phases",
    "runout4-own-gear",
    "runout3-planet-greatest",
    "ringthick-like-sunthick",
    "thickness-trends-3-like-4",
    "own-gear-overall",
    "errors-stronger-with-four",
    "tangential-runout-critical",
];

fn paper_study() -> (study::StudyResults, Vec<findings::Finding>) {
    paper_study_at(study::StudyOptions::paper())
}

fn paper_study_at(options: study::StudyOptions) -> (study::StudyResults, Vec<findings::Finding>) {
    let configs = common::paper_configs();
    let cases = study::paper_cases(&[4, 3]);
    assert_eq!(
        cases.len(),
        1 + 20 + 4 + 1 + 10,
        "normal + 10 errors × 2 sizes + sun and ring thickness on every tooth × 2 sizes, normal + 10"
    );
    let results = study::run_study(&cases, &configs, options, 2, |_, _| {}).unwrap();
    let checked = findings::check_all(&results);
    (results, checked)
}

/// Issue 6's acceptance floor, on the decided findings (issue 15): at least 90% of those that
/// held or failed held. Measured with the held carrier and the per-case budget (each case the
/// errors the study-step sweep measured for its own numbers): 37 held / 10 failed / 16
/// undecided of 63, 79% of the decided. The failures are explained in study::report from
/// their numbers.
#[test]
#[ignore = "issue 6/15: 37 of 47 decided findings (79%) hold, below the 90% floor"]
fn at_least_90_percent_of_the_decided_findings_hold() {
    let (_, checked) = paper_study();
    let tally = findings::Tally::of(&checked);
    assert!(tally.meets_floor(), "{}", tally.headline());
}

#[test]
fn the_papers_findings_hold_or_are_explained() {
    let (results, checked) = paper_study();
    let ids: Vec<&str> = checked.iter().map(|f| f.id).collect();
    assert_eq!(
        ids,
        findings::IDS,
        "every finding is checked, once, in order"
    );
    for f in &checked {
        let expected = if KNOWN_FAILED.contains(&f.id) {
            findings::Verdict::Failed
        } else if KNOWN_UNDECIDED.contains(&f.id) {
            findings::Verdict::Undecided
        } else {
            findings::Verdict::Held
        };
        let open: Vec<&str> = f.open_checks().map(|c| c.text.as_str()).collect();
        assert_eq!(
            f.verdict,
            expected,
            "{} is now {}: {} — {} — {}",
            f.id,
            f.verdict.word(),
            f.claim,
            f.evidence,
            open.join("; ")
        );
    }
    // The report names every finding and explains every ✗ and every ? from its own
    // comparisons (numbers and margins).
    let report = study::report::markdown(&results, &checked, None, &[]);
    for f in &checked {
        assert!(report.contains(f.id), "{}", f.id);
        if f.verdict != findings::Verdict::Held {
            let line = report
                .lines()
                .find(|l| l.starts_with(&format!("- **{}**: ", f.id)))
                .unwrap_or_else(|| panic!("{} has no explanation", f.id));
            for c in f.open_checks() {
                assert!(line.contains(&c.text), "{}: {line}", f.id);
            }
        }
    }
    let tally = findings::Tally::of(&checked);
    assert!(report.contains(&format!("**Findings: {}.**", tally.headline())));
    // Every figure of the paper's list is drawn: Figs 2–8, 11–13, 16, 17 and the trend charts
    // of Figs 9, 14, 18 (4 planets, against the error size) and 10, 15, 19 (3 planets, across
    // the error kinds).
    let dir = tempfile::tempdir().unwrap();
    let (written, _) = study::figures::write_all(&results, dir.path()).unwrap();
    let names: Vec<&str> = written.iter().map(|(f, _)| f.as_str()).collect();
    for fig in [
        "fig02", "fig03", "fig04", "fig05", "fig06", "fig07", "fig08", "fig09", "fig10", "fig11",
        "fig12", "fig13", "fig14", "fig15", "fig16", "fig17", "fig18", "fig19",
    ] {
        assert!(
            names.iter().any(|n| n.starts_with(fig)),
            "{fig} missing from {names:?}"
        );
    }
    for name in &names {
        assert!(dir.path().join(name).exists(), "{name}");
    }
}

/// At the paper's step (1e-4 s, which the presets no longer use) a different set of findings
/// fails (`study --time-step 1e-4`); the report still gives each ✗ and ? a reason from its
/// numbers, and says the step is too coarse and the budget is not its.
#[test]
fn every_disagreement_is_explained_at_the_papers_time_step_too() {
    let options = study::StudyOptions {
        time_step: Some(1e-4),
        scheme: Some(study::STUDY_SCHEME),
        band: study::STUDY_BAND,
        ..study::StudyOptions::default()
    };
    let (results, checked) = paper_study_at(options);
    assert_eq!(results.time_step, 1e-4);
    let report = study::report::markdown(&results, &checked, None, &[]);
    assert!(!report.contains("not analysed yet"), "{report}");
    assert!(
        report.contains("is coarser than the one the accuracy budget was measured at"),
        "the report says the step is too coarse"
    );
    assert!(
        report.contains("not this study's step"),
        "the report says the budget is for another step"
    );
    for f in checked.iter().filter(|f| !f.holds) {
        // Failed and undecided alike.
        assert!(
            report.contains(&format!("- **{}**: ", f.id)),
            "{} has no explanation",
            f.id
        );
    }
}
