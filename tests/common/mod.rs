//! Shared helpers of the integration tests.
#![allow(dead_code)]

use gearbox_twin::config::{GearboxConfig, OH58_3PLANET_YAML, OH58_4PLANET_YAML};
use gearbox_twin::geometry::{Gear, GearSet};

pub fn four_planet() -> GearboxConfig {
    GearboxConfig::from_yaml_str(OH58_4PLANET_YAML).expect("4-planet preset")
}

pub fn three_planet() -> GearboxConfig {
    GearboxConfig::from_yaml_str(OH58_3PLANET_YAML).expect("3-planet preset")
}

/// The 4-planet preset on a coarse FE mesh (4 across the tooth, 6 along the flank, 3 along the
/// fillet, 3 in the rim): quick tables for tests whose subject does not depend on density.
pub fn coarse_fe() -> GearboxConfig {
    let mut cfg = four_planet();
    cfg.fe.elements_across_tooth = 4;
    cfg.fe.elements_along_flank = 6;
    cfg.fe.elements_along_fillet = 3;
    cfg.fe.elements_in_rim = 3;
    cfg
}

/// The preset YAML with one textual replacement (which must occur exactly once).
pub fn preset_with(from: &str, to: &str) -> String {
    assert_eq!(
        OH58_4PLANET_YAML.matches(from).count(),
        1,
        "`{from}` must occur once in the preset"
    );
    OH58_4PLANET_YAML.replacen(from, to, 1)
}

/// The 4-planet preset with tight (backlash-free) meshes, DESIGN.md §3's derivation case.
pub fn zero_backlash() -> GearboxConfig {
    let text = OH58_4PLANET_YAML.replace("backlash: 0.1 mm", "backlash: 0 mm");
    GearboxConfig::from_yaml_str(&text).expect("zero-backlash preset")
}

pub fn gear_set(cfg: &GearboxConfig) -> GearSet {
    GearSet::new(cfg).expect("gear set")
}

/// A gear outline placed in the global frame: tooth 0 axis at `rotation`, centre at `centre`.
pub fn placed_outline(
    gear: &Gear,
    centre: [f64; 2],
    rotation: f64,
    points_per_segment: usize,
) -> Vec<[f64; 2]> {
    let (s, c) = rotation.sin_cos();
    gear.outline(points_per_segment)
        .into_iter()
        .map(|p| {
            [
                centre[0] + c * p[0] - s * p[1],
                centre[1] + s * p[0] + c * p[1],
            ]
        })
        .collect()
}

/// The edges of a closed polygon whose both ends satisfy `keep`.
pub fn edges_where(
    polygon: &[[f64; 2]],
    keep: impl Fn(&[f64; 2]) -> bool,
) -> Vec<([f64; 2], [f64; 2])> {
    (0..polygon.len())
        .map(|i| (polygon[i], polygon[(i + 1) % polygon.len()]))
        .filter(|(a, b)| keep(a) && keep(b))
        .collect()
}

/// Signed distance from `p` to the boundary formed by `edges` (oriented: the material lies to
/// the left of each edge when `material_left`). Positive outside the material.
pub fn signed_distance(p: [f64; 2], edges: &[([f64; 2], [f64; 2])], material_left: bool) -> f64 {
    let mut best = f64::INFINITY;
    let mut sign = 1.0;
    for &(a, b) in edges {
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        if len2 == 0.0 {
            continue;
        }
        let t = (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0);
        let q = [a[0] + t * d[0], a[1] + t * d[1]];
        let dist = (p[0] - q[0]).hypot(p[1] - q[1]);
        if dist < best {
            best = dist;
            let left = d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0]) > 0.0;
            sign = if left == material_left { -1.0 } else { 1.0 };
        }
    }
    sign * best
}

/// Fails unless the test runs inside scripts/isolated: it opens DDS participants, which must
/// stay on loopback in a private network namespace.
pub fn require_isolated() {
    assert_eq!(
        std::env::var("GEARBOX_TWIN_ISOLATED").as_deref(),
        Ok("1"),
        "opens DDS participants: run inside scripts/isolated (scripts/test does)"
    );
}

/// The 4-planet preset with a `modes:` section (YAML text, indented under `modes:`).
pub fn with_modes(section: &str) -> GearboxConfig {
    let text = format!("{OH58_4PLANET_YAML}\nmodes:\n{section}");
    GearboxConfig::from_yaml_str(&text).unwrap_or_else(|e| panic!("{e:?}\n{section}"))
}

/// Angles of `n` equally spaced planets as a YAML list.
pub fn equally_spaced_yaml(n: usize) -> String {
    let angles: Vec<String> = (0..n)
        .map(|i| format!("{} deg", 360.0 * i as f64 / n as f64))
        .collect();
    format!("[{}]", angles.join(", "))
}

/// `gearbox-twin run` on DDS domain `domain`, with the tests' FE table cache; add the flags.
pub fn twin_run(domain: &str) -> std::process::Command {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_gearbox-twin"));
    cmd.arg("run")
        .arg("--cache-dir")
        .arg(env!("CARGO_TARGET_TMPDIR"))
        .env("ROS_DOMAIN_ID", domain);
    cmd
}

/// A child process (a node) that is sent SIGTERM and reaped when dropped, unless it has
/// exited already, so that a failing test leaves no node behind.
pub struct Terminated(pub std::process::Child);

impl Drop for Terminated {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            // SAFETY: kill(2) on our own child, which has not been reaped.
            unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
            let _ = self.0.wait();
        }
    }
}

/// The FE tables of `cfg`, from the tests' shared cache directory.
pub fn tables(cfg: &GearboxConfig) -> gearbox_twin::fe::tables::Tables {
    let set = gear_set(cfg);
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"));
    gearbox_twin::fe::cache::load_or_compute(cfg, &set, dir)
        .expect("FE tables")
        .0
}

/// A model of `cfg` with `errors` set, and the configuration's operating point.
pub fn model_at_operating_point(
    cfg: &GearboxConfig,
    errors: &gearbox_twin::manufacturing::ManufacturingErrors,
) -> (gearbox_twin::model::Model, gearbox_twin::model::StepInput) {
    let mut model = gearbox_twin::model::Model::new(cfg, &tables(cfg)).expect("model");
    model.set_errors(errors).expect("errors");
    let input = gearbox_twin::model::StepInput {
        sun_speed: cfg.operating_point.input_speed.si(),
        sun_torque: cfg.operating_point.input_torque.si(),
    };
    (model, input)
}

/// The two presets (4 and 3 planets) with their FE tables, as `study::run_study` takes them.
pub fn paper_configs() -> Vec<(usize, GearboxConfig, gearbox_twin::fe::tables::Tables)> {
    [(4, four_planet()), (3, three_planet())]
        .into_iter()
        .map(|(n, cfg)| {
            let t = tables(&cfg);
            (n, cfg, t)
        })
        .collect()
}

/// The FE mesh settings with every element count scaled by `f` (at least one element), for
/// mesh-convergence sweeps.
pub fn scaled_fe(s: &gearbox_twin::config::FeSettings, f: f64) -> gearbox_twin::config::FeSettings {
    let sc = |n: i64| ((n as f64 * f).round() as i64).max(1);
    gearbox_twin::config::FeSettings {
        elements_across_tooth: sc(s.elements_across_tooth),
        elements_along_flank: sc(s.elements_along_flank),
        elements_along_fillet: sc(s.elements_along_fillet),
        elements_on_root_land: sc(s.elements_on_root_land),
        elements_in_rim: sc(s.elements_in_rim),
        ..s.clone()
    }
}

/// Asserts that a replay's `bearing_loads` windows equal the ones recorded beside the run
/// (same log times and contents; the flags may differ: a replay does not settle).
pub fn assert_same_windows(
    sim_loads: &[(u64, gearbox_twin::msgs::BearingLoads)],
    rep_loads: &[(u64, gearbox_twin::msgs::BearingLoads)],
) {
    assert_eq!(rep_loads.len(), sim_loads.len());
    for ((ts, s), (tr, r)) in sim_loads.iter().zip(rep_loads) {
        assert_eq!(ts, tr, "log time (window end)");
        let (mut s, mut r) = (s.clone(), r.clone());
        s.window.flags = 0;
        r.window.flags = 0;
        assert_eq!(s, r, "window at {ts}");
    }
}

/// How closely a rerun reproduces a committed sweep row (`tests/data/*sweep*.json`): relative,
/// and an absolute floor [N] for the round-off-sized forces of the symmetric 3-planet set
/// (~1e-8 N). Any change to the model moves the loads by far more; another CPU's rounding (SIMD
/// paths of the FE solve) by far less.
pub const REPRODUCED: f64 = 1e-6;
pub const REPRODUCED_FLOOR: f64 = 1e-3;

/// `simulate` (real-time tier) of `cfg` with the errors of a sweep case (YAML with units) over
/// one carrier revolution after 0.03 s, as scripts/dt-sweep and scripts/scheme-sweep run it.
pub fn simulate_sweep_case(
    cfg: &GearboxConfig,
    errors: &str,
) -> gearbox_twin::drivers::simulate::Summary {
    let set = GearSet::new(cfg).unwrap();
    let errors: gearbox_twin::manufacturing::ErrorsFile = serde_yaml_ng::from_str(errors).unwrap();
    let errors = errors.to_errors(set.sun.teeth, set.ring.teeth);
    let (tables, _) = gearbox_twin::fe::cache::load_or_compute(
        cfg,
        &set,
        &gearbox_twin::fe::cache::default_dir(),
    )
    .unwrap();
    let out = tempfile::tempdir().unwrap();
    let options = gearbox_twin::drivers::simulate::SimulateOptions {
        settle: 0.03,
        duration: set.kinematics.carrier_period,
        profile: None,
        bag: false,
        start_time_ns: 0,
    };
    gearbox_twin::drivers::simulate::run(cfg, &tables, &errors, options, out.path(), |_| {})
        .unwrap()
}

/// Each planet's mean and peak of a run beside its committed row's.
pub fn planet_rows<'a>(
    s: &gearbox_twin::drivers::simulate::Summary,
    row: &'a serde_json::Value,
) -> Vec<(f64, &'a serde_json::Value)> {
    s.planet_bearing
        .iter()
        .zip(row["planets"].as_array().expect("planets"))
        .flat_map(|(p, q)| [(p.mean, &q["mean"]), (p.max, &q["max"])])
        .collect()
}

/// Asserts that every (live, committed) figure agrees to [`REPRODUCED`]; `rerun` names what
/// makes the committed file. Returns how many were compared.
pub fn assert_reproduces(pairs: &[(f64, &serde_json::Value)], context: &str, rerun: &str) -> usize {
    for (live, committed) in pairs {
        let committed = committed.as_f64().expect("a number");
        assert!(
            (live - committed).abs() <= REPRODUCED * committed.abs() + REPRODUCED_FLOOR,
            "{context}: {live} here, {committed} committed: rerun {rerun}"
        );
    }
    pairs.len()
}
