//! `recover`: rewrites a bag whose recorder died (no summary, a cut last chunk, damaged
//! chunks) into a finished bag: every readable message, a summary and index, metadata.yaml.

use super::error::{BagError, BagWarning};
use super::reader::{BagReader, FileReport, ReadOptions};
use super::writer::{BagOptions, BagWriter};
use std::path::{Path, PathBuf};

/// What `recover` did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RecoverReport {
    /// The bag directory or file recovered.
    pub path: PathBuf,
    /// The files as they were found.
    pub files: Vec<FileReport>,
    /// Nothing to do: every file was finished and whole (and the directory had metadata.yaml).
    pub already_finished: bool,
    /// Messages in the recovered bag.
    pub messages: u64,
    /// Bytes after the last readable record, over all files (the cut chunk).
    pub lost_bytes: u64,
    /// Damaged chunks or records skipped.
    pub skipped_records: u64,
    /// The MCAP file written (absent when nothing was to do).
    pub output: Option<PathBuf>,
    /// Where the original files were moved (`*.orig`).
    pub backups: Vec<PathBuf>,
    /// Everything the reader noticed, as text.
    pub warnings: Vec<String>,
}

fn rename(from: &Path, to: &Path) -> Result<(), BagError> {
    std::fs::rename(from, to).map_err(|source| BagError::Io {
        path: from.to_path_buf(),
        action: "move (recover)",
        source,
    })
}

/// A path `p.orig` (or `p.orig.N`) that does not exist yet.
fn backup_name(p: &Path) -> PathBuf {
    let mut candidate = PathBuf::from(format!("{}.orig", p.display()));
    let mut n = 1;
    while candidate.exists() {
        candidate = PathBuf::from(format!("{}.orig.{n}", p.display()));
        n += 1;
    }
    candidate
}

/// Recovers the bag directory or bare `.mcap` file at `path` in place. The readable messages
/// (all but a cut last chunk and any damaged chunk) are rewritten, in log-time order, into one
/// finished MCAP file (`DIR/<dirname>_0.mcap` with metadata.yaml; for a bare file, the same
/// path); the originals are kept as `*.orig`. A bag that is already finished is left alone.
pub fn recover(path: impl AsRef<Path>) -> Result<RecoverReport, BagError> {
    let path = path.as_ref();
    let reader = BagReader::open_with(
        path,
        &ReadOptions {
            topics: None,
            skip_corrupt: true,
        },
    )?;
    let is_dir = path.is_dir();
    let damaged = reader.warnings().iter().any(|w| {
        matches!(
            w,
            BagWarning::Truncated { .. }
                | BagWarning::NoSummary { .. }
                | BagWarning::SkippedChunk { .. }
                | BagWarning::NoMetadata { .. }
                | BagWarning::MetadataMismatch { .. }
        )
    });
    let mut report = RecoverReport {
        path: path.to_path_buf(),
        files: reader.files().to_vec(),
        already_finished: !damaged,
        messages: reader.message_count(),
        lost_bytes: reader.files().iter().map(|f| f.lost_bytes).sum(),
        skipped_records: reader
            .warnings()
            .iter()
            .filter(|w| matches!(w, BagWarning::SkippedChunk { .. }))
            .count() as u64,
        output: None,
        backups: Vec::new(),
        warnings: reader.warnings().iter().map(|w| w.to_string()).collect(),
    };
    if !damaged {
        return Ok(report);
    }
    let (dir, stem) = if is_dir {
        let name = std::path::absolute(path)
            .ok()
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "bag".to_string());
        (path.to_path_buf(), name)
    } else {
        let parent = path
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "bag".to_string());
        (parent, stem)
    };
    let staging = if is_dir {
        dir.join(".recovering")
    } else {
        PathBuf::from(format!("{}.recovering", path.display()))
    };
    if staging.exists() {
        std::fs::remove_dir_all(&staging).map_err(|source| BagError::Io {
            path: staging.clone(),
            action: "remove an earlier recovery's staging directory",
            source,
        })?;
    }
    let mut writer = BagWriter::create_named(&staging, &stem, BagOptions::default())?;
    let mut handles = Vec::with_capacity(reader.topics().len());
    for t in reader.topics() {
        let i = &t.info;
        handles.push((
            i.clone(),
            writer.add_raw_topic(
                &i.name,
                &i.type_name,
                &i.schema_encoding,
                &i.schema,
                &i.offered_qos_profiles,
            )?,
        ));
    }
    for m in reader.messages() {
        let Some((_, handle)) = handles
            .iter()
            .find(|(info, _)| std::sync::Arc::ptr_eq(info, &m.topic))
        else {
            continue;
        };
        writer.write_raw(handle, m.log_time, m.publish_time, &m.data)?;
    }
    writer.finish()?;
    let written = staging.join(format!("{stem}_0.mcap"));
    // Move the originals aside, then the recovered file (and metadata.yaml) into place.
    for f in reader.files() {
        let backup = backup_name(&f.path);
        rename(&f.path, &backup)?;
        report.backups.push(backup);
    }
    let output = if is_dir {
        let old_meta = dir.join("metadata.yaml");
        if old_meta.exists() {
            let backup = backup_name(&old_meta);
            rename(&old_meta, &backup)?;
            report.backups.push(backup);
        }
        let output = dir.join(format!("{stem}_0.mcap"));
        rename(&written, &output)?;
        rename(&staging.join("metadata.yaml"), &old_meta)?;
        output
    } else {
        rename(&written, path)?;
        path.to_path_buf()
    };
    std::fs::remove_dir_all(&staging).map_err(|source| BagError::Io {
        path: staging.clone(),
        action: "remove the staging directory",
        source,
    })?;
    report.output = Some(output);
    Ok(report)
}
