//! `verify`'s outputs: `report.md` (acceptance of the real-time tier against the reference
//! tier, the error budget of each case), `report.json` and the overlay figures.

use super::{Comparison, Source, Verification};
use crate::plot::{Chart, Figure, PlotError, Series, paper};
use std::fmt::Write as _;
use std::path::Path;

/// Real-time tier against reference tier: bearing forces (rms over a revolution) and the sun's
/// extreme critical stresses (issue 5's acceptance).
pub const FORCE_LIMIT: f64 = 0.03;
pub const STRESS_LIMIT: f64 = 0.05;

/// Mesh cycles drawn in the figures.
const SHOWN_MESH_CYCLES: f64 = 6.0;

/// One acceptance check of the real-time tier.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Check {
    pub case: String,
    pub quantity: String,
    pub relative: f64,
    pub limit: f64,
    pub holds: bool,
}

/// Every quantity of every case, real-time against reference tier.
pub fn checks(v: &Verification) -> Vec<Check> {
    v.comparisons
        .iter()
        .filter(|c| c.source == Source::Tier)
        .flat_map(|c| {
            c.differences.iter().map(move |d| {
                let limit = if d.quantity.contains("stress") {
                    STRESS_LIMIT
                } else {
                    FORCE_LIMIT
                };
                Check {
                    case: c.case.clone(),
                    quantity: d.quantity.clone(),
                    relative: d.relative,
                    limit,
                    holds: d.relative <= limit,
                }
            })
        })
        .collect()
}

fn pct(x: f64) -> String {
    format!("{:.2}%", 100.0 * x)
}

/// The comparisons of one case, one per variant (baseline excluded), in variant order.
fn of_case<'a>(v: &'a Verification, case: &str) -> Vec<&'a Comparison> {
    v.variants
        .iter()
        .skip(1)
        .filter_map(|var| {
            v.comparisons
                .iter()
                .find(|c| c.case == case && c.variant == var.label)
        })
        .collect()
}

/// Why a check fails, from the numbers: how large the quantity is against the planet forces,
/// and how far the time step moves it.
fn explanation(v: &Verification, check: &Check) -> String {
    let comparisons = of_case(v, &check.case);
    let find = |source: Source, quantity: &str| {
        comparisons
            .iter()
            .filter(|c| c.source == source)
            .rev()
            .find_map(|c| c.differences.iter().find(|d| d.quantity == quantity))
    };
    let (Some(tier), Some(planet)) = (
        find(Source::Tier, &check.quantity),
        find(Source::Tier, "planet 1 bearing"),
    ) else {
        return String::new();
    };
    let mut t = if check.quantity.contains("stress") {
        format!(
            "the tiers' extremes differ by {:.1} MPa.",
            tier.absolute.abs() / 1e6
        )
    } else if tier.variant < 0.05 * planet.variant {
        format!(
            "{}'s rms is {} of planet 1's, so the tiers' difference, {:.1} N rms, is {} of the \
             planet force: it is a small residual of the mesh forces, which the two tiers share \
             to {} (planet 1).",
            check.quantity,
            pct(tier.variant / planet.variant),
            tier.absolute,
            pct(tier.absolute / planet.variant),
            pct(planet.relative),
        )
    } else {
        format!(
            "the tiers differ by {:.1} N rms, {} of planet 1's force.",
            tier.absolute,
            pct(tier.absolute / planet.variant)
        )
    };
    let Some(dt) = find(Source::TimeStep, &check.quantity) else {
        return t;
    };
    if dt.relative <= tier.relative {
        let _ = write!(
            t,
            " The time step moves it less ({}), so the contact model limits it.",
            pct(dt.relative)
        );
        return t;
    }
    let _ = write!(
        t,
        " The time step moves it {} ({:.1}× the tier's difference), so it is the time step, \
         not the contact model, that limits this quantity",
        pct(dt.relative),
        dt.relative / tier.relative.max(1e-12),
    );
    // Where the converged run's fluctuation is, and how many baseline steps resolve it.
    let finest = (0..v.variants.len()).rfind(|&k| v.variants[k].source == Some(Source::TimeStep));
    let case = v.cases.iter().position(|c| c.name() == check.case);
    if let (Some(k), Some(c)) = (finest, case) {
        let s = &v.results[c][k].series;
        // The force's x component: its magnitude would rectify a vector that swings through
        // zero and show twice the frequency.
        let x_of = |v: &[[f64; 2]]| v.iter().map(|f| f[0]).collect::<Vec<f64>>();
        let signal = match check.quantity.as_str() {
            "sun bearing" => Some(x_of(&s.sun_vector)),
            "carrier bearing" => Some(x_of(&s.carrier_vector)),
            _ => None,
        };
        if let Some(f) = signal.and_then(|x| dominant_frequency(&s.time, &x, s.mesh_frequency)) {
            let _ = write!(
                t,
                ": at {} its x component peaks at {f:.0} Hz ({:.2} × the sun–planet mesh \
                 frequency), which dt = {:.0e} s samples {:.1} times per period (see \
                 `gearbox-twin modes` for the modes near it)",
                v.variants[k].label,
                f / s.mesh_frequency,
                v.variants[0].time_step,
                1.0 / (f * v.variants[0].time_step),
            );
        }
    }
    t.push('.');
    t
}

/// The frequency [Hz] of the largest spectral line of `x` (mean removed) between half and six
/// times the mesh frequency, on a grid of a quarter of the record's resolution 1/T.
fn dominant_frequency(time: &[f64], x: &[f64], mesh_frequency: f64) -> Option<f64> {
    let n = x.len().min(time.len());
    if n < 16 {
        return None;
    }
    let span = time[n - 1] - time[0];
    let mean = x[..n].iter().sum::<f64>() / n as f64;
    let step = 0.25 / span;
    let (lo, hi) = (0.5 * mesh_frequency, 6.0 * mesh_frequency);
    let mut best = (0.0, None);
    let mut f = lo;
    while f <= hi {
        let w = 2.0 * std::f64::consts::PI * f;
        let (mut re, mut im) = (0.0, 0.0);
        for (t, v) in time[..n].iter().zip(&x[..n]) {
            let (sn, cs) = (w * t).sin_cos();
            re += (v - mean) * cs;
            im += (v - mean) * sn;
        }
        let power = re * re + im * im;
        if power > best.0 {
            best = (power, Some(f));
        }
        f += step;
    }
    best.1
}

/// `report.md`.
pub fn markdown(v: &Verification, figures: &[(String, String)]) -> String {
    let mut t = String::new();
    let checks = checks(v);
    let held = checks.iter().filter(|c| c.holds).count();
    let _ = writeln!(t, "# Accuracy of the real-time tier\n");
    let _ = writeln!(
        t,
        "Generated by `gearbox-twin verify` in {:.1} s on {} worker threads. Each case settles \
         for the study's settling time, then one carrier revolution is compared with the \
         baseline. Forces: rms of the difference over the revolution / the variant's rms. \
         Stresses: the difference of the revolution's extremes / the variant's extreme.\n",
        v.wall, v.threads
    );
    let _ = writeln!(
        t,
        "| variant | tier | dt [s] | FE elements (across, along flank) |"
    );
    let _ = writeln!(t, "|---|---|---|---|");
    for var in &v.variants {
        let _ = writeln!(
            t,
            "| {} | {} | {:.3e} | {} × {} |",
            var.label,
            var.tier.name(),
            var.time_step,
            var.elements.0,
            var.elements.1
        );
    }
    let _ = writeln!(
        t,
        "\n## Real-time tier against reference tier\n\n**{held} of {} checks hold** (bearing \
         forces within {}, the sun's max and min critical stress within {}).\n",
        checks.len(),
        pct(FORCE_LIMIT),
        pct(STRESS_LIMIT)
    );
    let _ = writeln!(t, "| case | quantity | difference | limit | |");
    let _ = writeln!(t, "|---|---|---|---|---|");
    for c in &checks {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} |",
            c.case,
            c.quantity,
            pct(c.relative),
            pct(c.limit),
            if c.holds { "✓" } else { "✗" }
        );
    }
    let failing: Vec<&Check> = checks.iter().filter(|c| !c.holds).collect();
    if !failing.is_empty() {
        let _ = writeln!(t, "\nWhere a check fails:\n");
        for c in failing {
            let _ = writeln!(t, "- **{}, {}**: {}", c.case, c.quantity, explanation(v, c));
        }
    }
    let _ = writeln!(t, "\n## Error budget\n");
    let _ = writeln!(
        t,
        "Each column changes one thing from the baseline; the largest difference names the \
         source that dominates the quantity's error.\n"
    );
    for case in &v.cases {
        let name = case.name();
        let comparisons = of_case(v, &name);
        let _ = writeln!(t, "### {name}\n");
        let mut header = "| quantity | baseline |".to_string();
        let mut rule = "|---|---|".to_string();
        for c in &comparisons {
            let _ = write!(header, " {} |", c.variant);
            rule.push_str("---|");
        }
        let _ = writeln!(t, "{header} dominant |\n{rule}---|");
        let Some(first) = comparisons.first() else {
            continue;
        };
        for (k, d) in first.differences.iter().enumerate() {
            let unit = if d.quantity.contains("stress") {
                format!("{:.1} MPa", d.baseline / 1e6)
            } else {
                format!("{:.1} N rms", d.baseline)
            };
            let _ = write!(t, "| {} | {unit} |", d.quantity);
            let mut dominant = (0.0, "");
            for c in &comparisons {
                let r = c.differences[k].relative;
                let _ = write!(t, " {} |", pct(r));
                if r > dominant.0 {
                    dominant = (r, c.source.label());
                }
            }
            let _ = writeln!(t, " {} |", dominant.1);
        }
        let _ = writeln!(t);
    }
    if !figures.is_empty() {
        let _ = writeln!(t, "## Figures\n");
        for (file, caption) in figures {
            let _ = writeln!(t, "![{caption}]({file})\n\n*{caption}*\n");
        }
    }
    t
}

/// `report.json`: the variants, every comparison and the checks.
pub fn json(v: &Verification) -> String {
    serde_json::to_string_pretty(&serde_json::json!({
        "wall_s": v.wall,
        "threads": v.threads,
        "variants": v.variants,
        "comparisons": v.comparisons,
        "checks": checks(v),
    }))
    .unwrap_or_default()
}

/// Per case: the sun and planet 1 bearing forces against mesh cycles under the baseline, the
/// reference tier and the smallest time step. Returns (PNG file, caption) and a warning if the
/// PNGs have no text.
pub fn write_figures(
    v: &Verification,
    dir: &Path,
) -> Result<crate::drivers::study::figures::Written, PlotError> {
    let mut written = Vec::new();
    let mut warning = None;
    let shown: Vec<usize> = (0..v.variants.len())
        .filter(|&k| {
            k == 0
                || v.variants[k].source == Some(Source::Tier)
                || k == (0..v.variants.len())
                    .rfind(|&j| v.variants[j].source == Some(Source::TimeStep))
                    .unwrap_or(usize::MAX)
        })
        .collect();
    for (c, case) in v.cases.iter().enumerate() {
        let mut panels = Vec::new();
        for (title, pick) in [
            ("sun bearing force", None),
            ("planet 1 bearing force", Some(0usize)),
        ] {
            let mut chart = Chart::new(title, "tooth-mesh cycles (sun–planet)", "force [N]");
            for &k in &shown {
                let s = &v.results[c][k].series;
                let x = paper::mesh_cycles(&s.time, s.mesh_frequency);
                let y = match pick {
                    None => &s.sun,
                    Some(i) => &s.planets[i],
                };
                // The first mesh cycles of the revolution: the waveforms, not a solid band.
                let n = x.partition_point(|&m| m <= SHOWN_MESH_CYCLES);
                let series = Series::line(v.variants[k].label.clone(), &x[..n], &y[..n]);
                // The tiers nearly coincide: the reference dashed over the baseline.
                chart.push(match v.variants[k].source {
                    None => series.width(2.0),
                    Some(Source::Tier) => series.dashed(),
                    Some(_) => series,
                });
            }
            panels.push(chart);
        }
        let stem = format!(
            "verify_{}",
            case.name()
                .replace(' ', "_")
                .replace("µm", "um")
                .to_lowercase()
        );
        let caption = format!(
            "{}: sun and planet 1 bearing forces over the first {SHOWN_MESH_CYCLES} mesh \
             cycles, baseline against the reference tier and the smallest time step",
            case.name()
        );
        let title = format!(
            "{}: real-time tier, reference tier, smallest time step",
            case.name()
        );
        let figure = Figure::stacked(title, panels).with_size(1000, 800);
        let w = figure.write(&dir.join(&stem))?;
        if let Err(why) = w.png_text {
            warning = Some(format!("PNG figures drawn without text: {why}"));
        }
        written.push((format!("{stem}.png"), caption));
    }
    Ok((written, warning))
}
