//! One threshold per word of the paper: every finding that uses a word ("much higher", "the
//! same", "in phase", "always", …) tests it with the one constant named here, defined once.
//! Words of order ("the greatest", "most affected", "the highest", "rises", "less than") need
//! no threshold: they are decided outside the two sides' errors ([`super::Est::gt`]). The
//! report lists them all ([`words`]).

/// "Much higher / much smaller / much larger / much greater", "several fold": a factor of 3.
pub const MUCH: f64 = 3.0;
/// "The same", "almost the same", "almost similar" (a value of one case or planet against
/// another's): means within 1%, peaks and peak-to-peaks within 5% (spread: (max − min) / mean
/// of max and min). "Different" peak-to-peak: spread above the same 5%.
pub const SAME_MEAN: f64 = 0.01;
pub const SAME_PEAK: f64 = 0.05;
/// "Exactly the same" (a symmetry): within 0.1% at every step.
pub const EXACT: f64 = 1e-3;
/// "In phase", "the same phases", "similar shapes": correlation above 0.8; "different
/// phases": below it.
pub const IN_PHASE: f64 = 0.8;
/// "Similar", "qualitatively the same", "like" (magnitudes of one error's forces against
/// another's): within a factor of 2.
pub const ALIKE: f64 = 2.0;
/// "In proportion to the error size": the 50 µm increment over normal is 2 ± 0.4 times the
/// 25 µm one.
pub const PROPORTION: (f64, f64) = (1.6, 2.4);
/// "Always": in at least 95% of the steps.
pub const ALWAYS: f64 = 0.95;
/// "Zero" sun and carrier forces: below 1% of a planet's mean force.
pub const ZERO: f64 = 0.01;
/// "Decreased to zero" (the minimum of a fluctuating force): below 15% of its maximum.
pub const FALLS_TO_ZERO: f64 = 0.15;
/// "About 25% each" (load sharing): within 2 percentage points of 1/N.
pub const ABOUT_SHARE: f64 = 0.02;
/// "Small overload sharing": below 1.1.
pub const SMALL_OVERLOAD: f64 = 1.1;
/// "Fluctuated corresponding to", "consisted of", "resulted from" (what a variation is made
/// of): more than half of its variance.
pub const MOSTLY: f64 = 0.5;
/// "Little effect" (of one error against another's): below a fifth of it.
pub const LITTLE: f64 = 0.2;
/// "Rapidly" (an increase): within 2 mesh cycles.
pub const RAPID_CYCLES: f64 = 2.0;

/// Every word and its threshold, for the report: (the paper's words, the rule).
pub fn words() -> Vec<(&'static str, String)> {
    vec![
        (
            "much higher / smaller / larger / greater, several fold",
            format!("a factor of {MUCH}"),
        ),
        (
            "the same, almost the same, almost similar, close to",
            format!(
                "means within {}%, peaks and peak-to-peaks within {}% (spread of the values)",
                100.0 * SAME_MEAN,
                100.0 * SAME_PEAK
            ),
        ),
        (
            "different (peak-to-peak)",
            format!("spread above {}%", 100.0 * SAME_PEAK),
        ),
        (
            "exactly the same",
            format!("within {}% at every step", 100.0 * EXACT),
        ),
        (
            "in phase, the same phases, similar shapes / different phases",
            format!("correlation above / below {IN_PHASE}"),
        ),
        (
            "similar, qualitatively the same, like",
            format!("within a factor of {ALIKE}"),
        ),
        (
            "in proportion to the error size",
            format!(
                "50 µm increment / 25 µm increment in {}–{}",
                PROPORTION.0, PROPORTION.1
            ),
        ),
        (
            "always",
            format!("in at least {}% of the steps", 100.0 * ALWAYS),
        ),
        (
            "zero (sun and carrier forces)",
            format!("below {}% of a planet's mean force", 100.0 * ZERO),
        ),
        (
            "decreased to zero",
            format!("minimum below {}% of the maximum", 100.0 * FALLS_TO_ZERO),
        ),
        (
            "about 25% each (load sharing)",
            format!("within {} points of 1/N", 100.0 * ABOUT_SHARE),
        ),
        ("small overload sharing", format!("below {SMALL_OVERLOAD}")),
        (
            "fluctuated corresponding to, consisted of, resulted from",
            format!("more than {}% of the variance", 100.0 * MOSTLY),
        ),
        ("little effect", format!("below {LITTLE} of the other's")),
        ("rapidly", format!("within {RAPID_CYCLES} mesh cycles")),
        (
            "greatest, most affected, highest, largest, rises, higher, less, slightly higher",
            "an order, decided outside the two sides' errors (\"slightly higher\": above, but \
             not much higher)"
                .to_string(),
        ),
    ]
}
