//! TEST GOAL: `gearbox-twin identify` refuses bad input with a clear message naming what and
//! where, with the documented exit code (1 input error, 2 usage error), and writes nothing:
//! a bag without measured loads, measured loads with a NaN or a gap, a wrong namespace, a
//! tolerance file with a bad value, bad flags, an existing --out. Reference: the command's
//! contract (src/monitor/identify/cli.rs, README); exact field names and ranges are asserted. No
//! model run happens in any of these cases (each fails before the sensitivities).

use gearbox_twin::bag::{BagReader, BagWriter, QosProfile};
use gearbox_twin::msgs::{BearingLoads, OperatingPoint};
use std::path::Path;
use std::process::Command;

const MEASURED_BAG: &str = "bags/oh58_4p_nominal_measured";

fn identify(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .arg("identify")
        .args(args)
        .output()
        .expect("runs");
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A copy of the committed measured bag with `edit` applied to its measured windows.
fn edited_bag(out: &Path, edit: impl Fn(usize, &mut BearingLoads) -> bool) {
    let src = BagReader::open(MEASURED_BAG).unwrap();
    let ops = src
        .decode_topic::<OperatingPoint>("/operating_point")
        .unwrap();
    let ms = src
        .decode_topic::<BearingLoads>("/measured/bearing_loads")
        .unwrap();
    let mut bag = BagWriter::create(out).unwrap();
    let qos = QosProfile::reliable(10);
    let t_op = bag
        .add_topic::<OperatingPoint>("/operating_point", &qos)
        .unwrap();
    let t_m = bag
        .add_topic::<BearingLoads>("/measured/bearing_loads", &qos)
        .unwrap();
    for (t, op) in &ops {
        bag.write(&t_op, *t, op).unwrap();
    }
    for (k, (t, m)) in ms.into_iter().enumerate() {
        let mut m = m;
        if edit(k, &mut m) {
            bag.write(&t_m, t, &m).unwrap();
        }
    }
    bag.finish().unwrap();
}

#[test]
fn bad_input_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out_s = out.to_str().unwrap();

    // A bag without measured loads.
    let (code, err) = identify(&["bags/rosbags_inputs_only", "--out", out_s]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("no measured bearing loads")
            && err.contains("/gearbox/measured/bearing_loads"),
        "{err}"
    );
    assert!(!out.exists());

    // A NaN in one window of a measured channel.
    let nan = dir.path().join("nan");
    edited_bag(&nan, |k, m| {
        if k == 7 {
            m.planets[2].mean_tangential_force = f64::NAN;
        }
        true
    });
    let (code, err) = identify(&[nan.to_str().unwrap(), "--out", out_s]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("measured window 7")
            && err.contains("`planets[2].mean_tangential_force` = NaN")
            && err.contains("valid range"),
        "{err}"
    );
    assert!(!out.exists());

    // A gap: window 12 missing.
    let gap = dir.path().join("gap");
    edited_bag(&gap, |k, _| k != 12);
    let (code, err) = identify(&[gap.to_str().unwrap(), "--out", out_s]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("measured windows 11 and 12") && err.contains("a gap"),
        "{err}"
    );

    // A wrong namespace.
    let (code, err) = identify(&[MEASURED_BAG, "--namespace", "/plant9", "--out", out_s]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("operating_point") && err.contains("topics found"),
        "{err}"
    );

    // A tolerance file with a bad value.
    let tol = dir.path().join("tol.yaml");
    std::fs::write(&tol, "planet_tangential: -20 um\n").unwrap();
    let (code, err) = identify(&[
        MEASURED_BAG,
        "--tolerances",
        tol.to_str().unwrap(),
        "--out",
        out_s,
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("field `planet_tangential`") && err.contains("valid range is 0 < value"),
        "{err}"
    );
    std::fs::write(&tol, "planet_tangental: 20 um\n").unwrap();
    let (code, err) = identify(&[
        MEASURED_BAG,
        "--tolerances",
        tol.to_str().unwrap(),
        "--out",
        out_s,
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("planet_tangental"), "{err}");
    assert!(!out.exists());

    // Bad flags: usage errors, exit 2, naming the flag and its range.
    let (code, err) = identify(&[MEASURED_BAG, "--resolution=-1e-6", "--out", out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--resolution = -0.000001") && err.contains("valid range"),
        "{err}"
    );
    let (code, err) = identify(&[MEASURED_BAG, "--skip", "nan", "--out", out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--skip"), "{err}");
    let (code, err) = identify(&[MEASURED_BAG, "--threads", "0", "--out", out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--threads = 0"), "{err}");
    let (code, err) = identify(&[MEASURED_BAG]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--out"), "{err}");
    std::fs::create_dir(&out).unwrap();
    let (code, err) = identify(&[MEASURED_BAG, "--out", out_s]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("exists"), "{err}");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}
