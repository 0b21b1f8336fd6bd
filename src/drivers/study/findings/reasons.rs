//! Why a finding failed or is undecided, said from its comparisons' own numbers: which two
//! values, how far apart, and their errors together. Generated, never typed per finding.

use super::est::num;
use super::{Check, Finding, Verdict};

/// The label of a comparison (its text up to the first `: `).
fn label(c: &Check) -> &str {
    c.text.split_once(": ").map_or(c.text.as_str(), |(l, _)| l)
}

/// How far a comparison is from the other verdicts: the gap between its sides over their
/// errors together (∞ for exact numbers), `None` without two sides.
pub fn margins(c: &Check) -> Option<f64> {
    let [more, less] = c.sides?;
    let m = more.e + less.e;
    let d = (more.v - less.v).abs();
    Some(if m > 0.0 { d / m } else { f64::INFINITY })
}

/// Why one comparison failed or is undecided; `None` if it held.
pub fn of_check(c: &Check) -> Option<String> {
    if c.verdict == Verdict::Held {
        return None;
    }
    let Some([more, less]) = c.sides else {
        // A count of steps or a combination: its text has the counts.
        return Some(format!("{} (decided from the counts shown)", c.text));
    };
    let d = more.v - less.v;
    let m = more.e + less.e;
    let times = match margins(c) {
        Some(k) if k.is_finite() => format!("{k:.2}× their errors together, {}", num(m)),
        _ => "exact numbers, no error".to_string(),
    };
    Some(match c.verdict {
        Verdict::Failed => format!(
            "{}: needs {} above {}, is {} below it: {times}",
            label(c),
            num(more.v),
            num(less.v),
            num(-d)
        ),
        _ => format!(
            "{}: {} against {}, {} apart: {times}, so either order is inside the errors",
            label(c),
            num(more.v),
            num(less.v),
            num(d.abs())
        ),
    })
}

/// Why a finding failed (its failed comparisons, the clearest first) or is undecided (its
/// undecided comparisons, the nearest to being decided first); at most `shown`, and how many
/// more. `None` if it held.
pub fn of_finding(f: &Finding, shown: usize) -> Option<String> {
    if f.verdict == Verdict::Held {
        return None;
    }
    let mut open: Vec<&Check> = f.checks.iter().filter(|c| c.verdict == f.verdict).collect();
    open.sort_by(|a, b| {
        let (ka, kb) = (margins(a).unwrap_or(0.0), margins(b).unwrap_or(0.0));
        kb.total_cmp(&ka)
    });
    let more = open.len().saturating_sub(shown);
    let parts: Vec<String> = open
        .iter()
        .take(shown)
        .filter_map(|c| of_check(c))
        .collect();
    let what = match f.verdict {
        Verdict::Failed => "fails on",
        _ => "undecided on",
    };
    Some(format!(
        "{} {} of {} comparisons: {}{}",
        what,
        open.len(),
        f.checks.len(),
        parts.join("; "),
        if more > 0 {
            format!("; and {more} more")
        } else {
            String::new()
        }
    ))
}

#[cfg(test)]
mod tests {
    use super::super::est::{Est, Judge};
    use super::*;

    #[test]
    fn a_reason_names_both_sides_their_gap_and_their_errors() {
        let mut j = Judge::default();
        j.gt(
            "correlation p1–p3",
            Est { v: 0.5, e: 0.05 },
            Est::exact(0.8),
        );
        j.lt("spread", Est::rel(0.04, 0.5), Est::exact(0.05));
        j.gt("held", Est::exact(2.0), Est::exact(1.0));
        let r = of_check(&j.checks[0]).unwrap();
        assert_eq!(
            r,
            "correlation p1–p3: needs 0.5000 above 0.8000, is 0.3000 below it: 6.00× their errors together, 0.05000"
        );
        let u = of_check(&j.checks[1]).unwrap();
        assert!(u.starts_with("spread: 0.05000 against 0.04000, 0.01000 apart: 0.50× their errors together, 0.02000"), "{u}");
        assert_eq!(of_check(&j.checks[2]), None);
        let f = Finding {
            id: "x",
            claim: "",
            verdict: j.verdict(),
            holds: false,
            evidence: String::new(),
            checks: j.checks,
        };
        let why = of_finding(&f, 3).unwrap();
        assert!(
            why.starts_with("fails on 1 of 3 comparisons: correlation p1–p3"),
            "{why}"
        );
    }
}
