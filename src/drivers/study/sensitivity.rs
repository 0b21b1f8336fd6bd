//! How the findings depend on the inputs the paper does not give. The paper states the gears,
//! the bearings of the sun and the planets, the damping and the operating point, but not the
//! carrier's mass, nor a bearing for it: it names only the sun and the planets as sitting on
//! bearings, and makes the carrier's axis the origin of the fixed frame. The presets hold the
//! carrier in translation (issue 15's decision). Each variant here changes how the carrier is
//! held and runs the whole study again: on a bearing like the planets' (87.6 MN/m) with an
//! estimated 3 kg carrier, and with that mass halved and doubled. A finding that holds in every
//! variant does not rest on the carrier; one that flips does. The variants are reported beside
//! the study, never in its place: the presets stay the study's inputs.

use super::findings::{self, Finding};
use super::{Case, StudyOptions};
use crate::config::{Carrier, CarrierSupport, GearboxConfig};
use crate::fe::tables::Tables;
use crate::units::{Inertia, Mass};

/// One change to how the presets hold the carrier.
pub struct Variant {
    /// What the variant assumes, for the report.
    pub label: &'static str,
    pub apply: fn(&mut GearboxConfig),
}

/// A carrier of the OH-58's size when the configuration has none (it is held): an estimate for
/// a steel carrier plate pair, not in the paper.
const ESTIMATED_CARRIER: Carrier = Carrier {
    mass: Mass(3.0),
    polar_moment_of_inertia: Inertia(0.02),
};

/// Puts the carrier on a bearing with its mass scaled by `factor`: the configuration's own
/// bearing and mass if it has them, else the planets' bearing and [`ESTIMATED_CARRIER`].
fn floating(c: &mut GearboxConfig, factor: f64) {
    let bearing = c
        .bearings
        .carrier
        .bearing()
        .copied()
        .unwrap_or(c.bearings.planet);
    let carrier = c.carrier.unwrap_or(ESTIMATED_CARRIER);
    c.bearings.carrier = CarrierSupport::Bearing(bearing);
    c.carrier = Some(Carrier {
        mass: Mass(carrier.mass.si() * factor),
        ..carrier
    });
}

/// The variants: the carrier held in translation, and on a bearing with its mass as given
/// (or estimated), halved and doubled. A variant that leaves the configuration as it is is
/// skipped by [`run`].
pub const VARIANTS: [Variant; 4] = [
    Variant {
        label: "carrier held",
        apply: |c| {
            c.bearings.carrier = CarrierSupport::Fixed;
            c.carrier = None;
        },
    },
    Variant {
        label: "carrier on a bearing",
        apply: |c| floating(c, 1.0),
    },
    Variant {
        label: "carrier on a bearing, mass halved",
        apply: |c| floating(c, 0.5),
    },
    Variant {
        label: "carrier on a bearing, mass doubled",
        apply: |c| floating(c, 2.0),
    },
];

/// A planet count's configuration and FE tables, as the study takes them.
type Configured = (usize, GearboxConfig, Tables);

/// The findings of the whole study under one variant.
pub struct VariantFindings {
    pub label: &'static str,
    pub findings: Vec<Finding>,
}

/// What the study assumed where the paper is silent, and the findings under each variant.
pub struct Sensitivity {
    /// The study's own carrier, e.g. "a 3 kg carrier on a bearing of 87.6 MN/m".
    pub baseline: String,
    pub variants: Vec<VariantFindings>,
}

/// The carrier of `cfg`, in words.
pub fn carrier_in_words(cfg: &GearboxConfig) -> String {
    // Four significant decimals at most, without trailing zeros: 3 kg, 87.6 MN/m.
    let short = |x: f64| {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    match (cfg.bearings.carrier.bearing(), cfg.carrier) {
        (Some(b), Some(c)) => format!(
            "a {} kg carrier on a bearing of {} MN/m",
            short(c.mass.si()),
            short(b.translational_stiffness.si() * 1e-6)
        ),
        _ => "a carrier held in translation".to_string(),
    }
}

/// Runs `cases` under every variant of [`VARIANTS`] (the FE tables do not depend on the
/// carrier, so each planet count's tables serve all). `progress(done, total)` counts cases
/// over all variants.
pub fn run(
    cases: &[Case],
    configs: &[(usize, GearboxConfig, Tables)],
    options: StudyOptions,
    threads: usize,
    progress: impl Fn(usize, usize) + Sync,
) -> Result<Sensitivity, String> {
    let changed_by = |variant: &Variant| -> Vec<Configured> {
        configs
            .iter()
            .map(|(n, cfg, tables)| {
                let mut cfg = cfg.clone();
                (variant.apply)(&mut cfg);
                (*n, cfg, tables.clone())
            })
            .collect()
    };
    let variants: Vec<(&Variant, Vec<Configured>)> = VARIANTS
        .iter()
        .map(|v| (v, changed_by(v)))
        .filter(|(_, changed)| {
            changed
                .iter()
                .zip(configs)
                .any(|((_, a, _), (_, b, _))| a != b)
        })
        .collect();
    let total = cases.len() * variants.len();
    let mut out = Vec::with_capacity(variants.len());
    for (k, (variant, changed)) in variants.into_iter().enumerate() {
        let results = super::run_study(cases, &changed, options, threads, |done, _| {
            progress(k * cases.len() + done, total)
        })
        .map_err(|e| format!("{}: {e}", variant.label))?;
        out.push(VariantFindings {
            label: variant.label,
            findings: findings::check_all(&results),
        });
    }
    Ok(Sensitivity {
        baseline: configs
            .first()
            .map_or_else(String::new, |(_, cfg, _)| carrier_in_words(cfg)),
        variants: out,
    })
}
