//! The one rule for every file a bag directory names (issue 20, item 1): it must be inside the
//! directory. metadata.yaml's `relative_file_paths`, metadata.yaml itself and the `.mcap` files
//! found by listing a directory without metadata all pass through [`file_in_bag`] before they
//! are opened, renamed or read, by every command that reads a bag (`bag info`, `bag recover`,
//! `replay`, `compare`, `measure`, …), since all of them read through [`super::BagReader`].

use super::error::BagError;
use std::path::{Component, Path, PathBuf};

/// The file named `listed` in bag directory `dir`, if it is a regular file inside it:
/// `Ok(None)` when nothing of that name exists (the caller decides whether that is an error).
///
/// Refused with [`BagError::OutsideBag`], before anything is opened: an empty name, an
/// absolute path (or a Windows prefix), any `..` component, and a name whose resolved path
/// (every symlink followed) is not under the resolved directory, or is not a regular file
/// (a device or a FIFO would make a reader block or read without end).
pub fn file_in_bag(dir: &Path, listed: &str) -> Result<Option<PathBuf>, BagError> {
    let refuse = |why: &str| BagError::OutsideBag {
        path: dir.to_path_buf(),
        listed: listed.to_string(),
        why: why.to_string(),
    };
    if listed.is_empty() {
        return Err(refuse("an empty name"));
    }
    let rel = Path::new(listed);
    for c in rel.components() {
        match c {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => return Err(refuse("it contains `..`")),
            Component::RootDir | Component::Prefix(_) => {
                return Err(refuse("an absolute path"));
            }
        }
    }
    let joined = dir.join(rel);
    // symlink_metadata: a dangling symlink exists (and is refused below), a missing name not.
    match std::fs::symlink_metadata(&joined) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(source) => {
            return Err(BagError::Io {
                path: joined,
                action: "inspect a file of the bag",
                source,
            });
        }
        Ok(_) => {}
    }
    let root = std::fs::canonicalize(dir).map_err(|source| BagError::Io {
        path: dir.to_path_buf(),
        action: "resolve the bag directory",
        source,
    })?;
    let target =
        std::fs::canonicalize(&joined).map_err(|_| refuse("a symlink that leads nowhere"))?;
    if !target.starts_with(&root) {
        return Err(refuse(&format!(
            "it resolves to {}, out of the bag",
            target.display()
        )));
    }
    let kind = std::fs::metadata(&target).map_err(|source| BagError::Io {
        path: joined.clone(),
        action: "inspect a file of the bag",
        source,
    })?;
    if !kind.is_file() {
        return Err(refuse("not a regular file"));
    }
    Ok(Some(joined))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each way out is refused with its own reason; a plain file, a `./` prefix and a
    /// subdirectory file are accepted; a missing name is `None`, not an error.
    #[test]
    fn only_regular_files_inside_the_directory_are_accepted() {
        let tmp = tempfile::tempdir().unwrap();
        let bag = tmp.path().join("bag");
        std::fs::create_dir_all(bag.join("sub")).unwrap();
        std::fs::write(bag.join("a.mcap"), b"x").unwrap();
        std::fs::write(bag.join("sub/b.mcap"), b"x").unwrap();
        std::fs::write(tmp.path().join("victim.mcap"), b"x").unwrap();
        assert!(file_in_bag(&bag, "a.mcap").unwrap().is_some());
        assert!(file_in_bag(&bag, "./a.mcap").unwrap().is_some());
        assert!(file_in_bag(&bag, "sub/b.mcap").unwrap().is_some());
        assert!(file_in_bag(&bag, "missing.mcap").unwrap().is_none());
        let why = |listed: &str| file_in_bag(&bag, listed).unwrap_err().to_string();
        assert!(why("../victim.mcap").contains("contains `..`"));
        assert!(why("sub/../../victim.mcap").contains("contains `..`"));
        assert!(why("/etc/hostname").contains("an absolute path"));
        assert!(why("").contains("an empty name"));
        assert!(why("sub").contains("not a regular file"));
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink(tmp.path().join("victim.mcap"), bag.join("out.mcap"))
                .unwrap();
            std::os::unix::fs::symlink("a.mcap", bag.join("in.mcap")).unwrap();
            std::os::unix::fs::symlink("nowhere", bag.join("dangling.mcap")).unwrap();
            let out = why("out.mcap");
            assert!(
                out.contains("out of the bag") && out.contains("victim.mcap"),
                "{out}"
            );
            assert!(why("dangling.mcap").contains("leads nowhere"));
            assert!(file_in_bag(&bag, "in.mcap").unwrap().is_some());
        }
    }
}
