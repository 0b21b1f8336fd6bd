//! TEST GOAL (issue 20, item 1): every command that reads a bag directory accepts only files
//! inside it. A metadata.yaml listing `../victim/victim.mcap`, an absolute path, or a `.mcap`
//! entry that is a symlink out of the directory is refused with an error naming the bag, the
//! listed name and the reason, and nothing outside is opened or renamed: `bag recover` used to
//! rename the outside file to `*.orig`, `bag info` printed a system file's first bytes. The
//! reference is the rule itself: a victim file outside the bag must be byte-for-byte unchanged,
//! with no `.orig` beside it, after every command.

use gearbox_twin::bag::{BagError, BagReader, BagWriter, QosProfile, recover};
use gearbox_twin::msgs::{OperatingPoint, RosMessage};
use std::path::{Path, PathBuf};
use std::process::Command;

const T0: u64 = 1_700_000_000_000_000_000;

/// A finished bag at `dir` with 20 messages; returns its MCAP file.
fn bag(dir: &Path) -> PathBuf {
    let mut bag = BagWriter::create(dir).unwrap();
    let op = bag
        .add_topic::<OperatingPoint>("/gearbox/operating_point", &QosProfile::default())
        .unwrap();
    for i in 0..20 {
        bag.write(&op, T0 + i * 1_000_000, &OperatingPoint::sample(i))
            .unwrap();
    }
    bag.finish().unwrap();
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    dir.join(format!("{name}_0.mcap"))
}

/// Rewrites the bag's metadata.yaml so that its one file is listed as `listed`, and drops the
/// message count so that the bag would look damaged (recover would act on it).
fn list_as(dir: &Path, listed: &str) {
    let meta = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta).unwrap();
    let name = dir.file_name().unwrap().to_string_lossy().into_owned();
    let old = format!("{name}_0.mcap");
    assert!(text.contains(&old), "{text}");
    std::fs::write(&meta, text.replace(&old, listed)).unwrap();
}

fn twin(args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_gearbox-twin"))
        .args(args)
        .output()
        .expect("runs gearbox-twin");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout),
    )
}

/// The victim: a real MCAP file outside the bag. Its bytes, to compare after.
fn victim(root: &Path) -> (PathBuf, Vec<u8>) {
    let file = bag(&root.join("victim"));
    let bytes = std::fs::read(&file).unwrap();
    (file, bytes)
}

fn assert_untouched(file: &Path, bytes: &[u8]) {
    assert_eq!(
        std::fs::read(file).unwrap(),
        bytes,
        "{} changed",
        file.display()
    );
    let orig = PathBuf::from(format!("{}.orig", file.display()));
    assert!(!orig.exists(), "{} was created", orig.display());
}

fn assert_outside_error(e: &BagError, listed: &str, why: &str) {
    assert!(matches!(e, BagError::OutsideBag { .. }), "{e:?}");
    let text = e.to_string();
    assert!(text.contains(listed), "{text}");
    assert!(text.contains(why), "{text}");
    assert!(text.contains("inside the bag directory"), "{text}");
}

#[test]
fn a_dotdot_path_in_metadata_is_refused_by_reader_recover_and_the_cli() {
    let tmp = tempfile::tempdir().unwrap();
    let (vfile, vbytes) = victim(tmp.path());
    let dir = tmp.path().join("evil");
    let own = bag(&dir);
    std::fs::remove_file(&own).unwrap();
    let listed = "../victim/victim_0.mcap";
    list_as(&dir, listed);

    let e = BagReader::open(&dir).unwrap_err();
    assert_outside_error(&e, listed, "contains `..`");
    let e = recover(&dir).unwrap_err();
    assert_outside_error(&e, listed, "contains `..`");
    assert_untouched(&vfile, &vbytes);

    let out = tmp.path().join("replay-out");
    for cmd in [&["bag", "info"][..], &["bag", "recover"], &["replay"]] {
        let mut args: Vec<&std::ffi::OsStr> = cmd.iter().map(|s| s.as_ref()).collect();
        args.push(dir.as_os_str());
        if cmd[0] == "replay" {
            args.extend(["--out".as_ref(), out.as_os_str()]);
        }
        let (code, text) = twin(&args);
        assert_ne!(code, Some(0), "{cmd:?} accepted it: {text}");
        assert!(text.contains("contains `..`"), "{cmd:?}: {text}");
        assert_untouched(&vfile, &vbytes);
    }
}

#[test]
fn an_absolute_path_in_metadata_is_refused_without_opening_it() {
    let tmp = tempfile::tempdir().unwrap();
    let (vfile, vbytes) = victim(tmp.path());
    let dir = tmp.path().join("abs");
    bag(&dir);
    let listed = vfile.display().to_string();
    list_as(&dir, &listed);
    let e = BagReader::open(&dir).unwrap_err();
    assert_outside_error(&e, &listed, "an absolute path");
    let e = recover(&dir).unwrap_err();
    assert_outside_error(&e, &listed, "an absolute path");
    assert_untouched(&vfile, &vbytes);
    // A system file by absolute path: refused before it is opened, so none of its bytes show.
    list_as_again(&dir, &listed, "/etc/passwd");
    let (code, text) = twin(&["bag".as_ref(), "info".as_ref(), dir.as_os_str()]);
    assert_ne!(code, Some(0), "{text}");
    assert!(text.contains("an absolute path"), "{text}");
    assert!(!text.contains("root:"), "{text}");
}

fn list_as_again(dir: &Path, from: &str, to: &str) {
    let meta = dir.join("metadata.yaml");
    let text = std::fs::read_to_string(&meta).unwrap();
    std::fs::write(&meta, text.replace(from, to)).unwrap();
}

#[cfg(unix)]
#[test]
fn a_symlink_out_of_the_bag_is_refused_with_or_without_metadata() {
    let tmp = tempfile::tempdir().unwrap();
    let (vfile, vbytes) = victim(tmp.path());
    // Listed by metadata.yaml under an innocent name that is a symlink to the victim.
    let dir = tmp.path().join("link");
    let own = bag(&dir);
    std::fs::remove_file(&own).unwrap();
    std::os::unix::fs::symlink(&vfile, &own).unwrap();
    let e = BagReader::open(&dir).unwrap_err();
    assert_outside_error(&e, "link_0.mcap", "out of the bag");
    let e = recover(&dir).unwrap_err();
    assert_outside_error(&e, "link_0.mcap", "out of the bag");
    assert_untouched(&vfile, &vbytes);
    // Without metadata.yaml (found by listing the directory): the same.
    std::fs::remove_file(dir.join("metadata.yaml")).unwrap();
    let e = BagReader::open(&dir).unwrap_err();
    assert_outside_error(&e, "link_0.mcap", "out of the bag");
    let e = recover(&dir).unwrap_err();
    assert_outside_error(&e, "link_0.mcap", "out of the bag");
    assert_untouched(&vfile, &vbytes);
    // metadata.yaml itself a symlink out: refused too.
    let dir2 = tmp.path().join("metalink");
    bag(&dir2);
    std::fs::remove_file(dir2.join("metadata.yaml")).unwrap();
    std::os::unix::fs::symlink(
        tmp.path().join("victim/metadata.yaml"),
        dir2.join("metadata.yaml"),
    )
    .unwrap();
    let e = BagReader::open(&dir2).unwrap_err();
    assert_outside_error(&e, "metadata.yaml", "out of the bag");
}

#[cfg(unix)]
#[test]
fn a_symlink_inside_the_bag_and_a_format_3_name_are_still_read() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("fine");
    let own = bag(&dir);
    let moved = dir.join("data.mcap.real");
    std::fs::rename(&own, &moved).unwrap();
    std::os::unix::fs::symlink("data.mcap.real", &own).unwrap();
    assert_eq!(BagReader::open(&dir).unwrap().message_count(), 20);
    std::fs::remove_file(&own).unwrap();
    std::fs::rename(&moved, &own).unwrap();
    // Format ≤ 3 listed `bagname/file`: the file is found by its name in the directory.
    list_as(&dir, "fine/fine_0.mcap");
    assert_eq!(BagReader::open(&dir).unwrap().message_count(), 20);
}
