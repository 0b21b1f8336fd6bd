//! `recover`: rewrites a bag whose recorder died (no summary, a cut last chunk, damaged
//! chunks) into a finished bag: every readable message, a summary and index, metadata.yaml.

use super::error::{BagError, BagWarning};
use super::metadata::{
    BagMetadata, FileInformation, Nanoseconds, SinceEpoch, TopicMetadata, TopicWithMessageCount,
};
use super::qos::parse_qos;
use super::reader::{BagReader, FileReport, ReadOptions};
use super::writer::{BagOptions, BagWriter, type_hash, write_metadata_yaml};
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
    /// The bag recovered (absent when nothing was to do).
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

/// Damage that `recover` repairs.
fn is_damage(w: &BagWarning) -> bool {
    matches!(
        w,
        BagWarning::Truncated { .. }
            | BagWarning::NoSummary { .. }
            | BagWarning::SkippedChunk { .. }
            | BagWarning::NoMetadata { .. }
            | BagWarning::MetadataMismatch { .. }
    )
}

/// Damage of one MCAP file (as opposed to the directory's metadata.yaml).
fn damages_file(w: &BagWarning, file: &Path) -> bool {
    match w {
        BagWarning::Truncated { path, .. }
        | BagWarning::NoSummary { path }
        | BagWarning::SkippedChunk { path, .. } => path == file,
        _ => false,
    }
}

/// Recovers the bag directory or bare `.mcap` file at `path` in place. Each damaged file (a
/// cut last chunk, no summary, damaged chunks) is rewritten with its readable messages, in
/// log-time order, into a finished MCAP file of the same name, the original kept as
/// `*.orig`; a directory's metadata.yaml is then written again from its files (the old one
/// kept as `metadata.yaml.orig`). Files that are whole are left alone, and one file is in
/// memory at a time, so a long split recording recovers in the memory of one of its files. A
/// bag that is already finished is left alone.
pub fn recover(path: impl AsRef<Path>) -> Result<RecoverReport, BagError> {
    let path = path.as_ref();
    // Counts only (no message kept): the survey of a long split bag is small.
    let survey = BagReader::open_with(
        path,
        &ReadOptions {
            topics: Some(Vec::new()),
            skip_corrupt: true,
        },
    )?;
    let damaged = survey.warnings().iter().any(is_damage);
    let mut report = RecoverReport {
        path: path.to_path_buf(),
        files: survey.files().to_vec(),
        already_finished: !damaged,
        messages: survey.message_count(),
        lost_bytes: survey.files().iter().map(|f| f.lost_bytes).sum(),
        skipped_records: survey
            .warnings()
            .iter()
            .filter(|w| matches!(w, BagWarning::SkippedChunk { .. }))
            .count() as u64,
        output: None,
        backups: Vec::new(),
        warnings: survey.warnings().iter().map(|w| w.to_string()).collect(),
    };
    if !damaged {
        return Ok(report);
    }
    for f in survey.files() {
        if !f.finished || survey.warnings().iter().any(|w| damages_file(w, &f.path)) {
            rewrite_file(&f.path, &mut report)?;
        }
    }
    if path.is_dir() {
        let files: Vec<PathBuf> = survey.files().iter().map(|f| f.path.clone()).collect();
        let metadata = metadata_of(&files)?;
        let old = path.join("metadata.yaml");
        if old.exists() {
            let backup = backup_name(&old);
            rename(&old, &backup)?;
            report.backups.push(backup);
        }
        write_metadata_yaml(path, &metadata)?;
    }
    report.output = Some(path.to_path_buf());
    Ok(report)
}

/// Rewrites one MCAP file in place: its readable messages into a finished file (through a
/// staging directory beside it), the original moved to `*.orig`.
fn rewrite_file(file: &Path, report: &mut RecoverReport) -> Result<(), BagError> {
    let reader = BagReader::open_with(
        file,
        &ReadOptions {
            topics: None,
            skip_corrupt: true,
        },
    )?;
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bag".to_string());
    let staging = PathBuf::from(format!("{}.recovering", file.display()));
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
    let backup = backup_name(file);
    rename(file, &backup)?;
    report.backups.push(backup);
    rename(&staging.join(format!("{stem}_0.mcap")), file)?;
    std::fs::remove_dir_all(&staging).map_err(|source| BagError::Io {
        path: staging.clone(),
        action: "remove the staging directory",
        source,
    })
}

/// metadata.yaml of a bag made of `files` (whole MCAP files, in order), read one at a time
/// and counting only.
fn metadata_of(files: &[PathBuf]) -> Result<BagMetadata, BagError> {
    let mut topics: Vec<TopicWithMessageCount> = Vec::new();
    let mut information = Vec::with_capacity(files.len());
    for file in files {
        let reader = BagReader::open_with(
            file,
            &ReadOptions {
                topics: Some(Vec::new()),
                skip_corrupt: false,
            },
        )?;
        for t in reader.topics() {
            let i = &t.info;
            match topics.iter_mut().find(|k| {
                k.topic_metadata.name == i.name && k.topic_metadata.type_name == i.type_name
            }) {
                Some(known) => known.message_count += t.count,
                None => topics.push(TopicWithMessageCount {
                    topic_metadata: TopicMetadata {
                        name: i.name.clone(),
                        type_name: i.type_name.clone(),
                        serialization_format: i.message_encoding.clone(),
                        offered_qos_profiles: parse_qos(&serde_yaml_ng::Value::String(
                            i.offered_qos_profiles.clone(),
                        ))
                        .unwrap_or_default(),
                        type_description_hash: type_hash(&i.type_name, &i.schema),
                    },
                    message_count: t.count,
                }),
            }
        }
        let report = &reader.files()[0];
        let (start, end) = report.log_time_range.unwrap_or((0, 0));
        information.push(FileInformation {
            path: file
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            starting_time: SinceEpoch {
                nanoseconds_since_epoch: start,
            },
            duration: Nanoseconds {
                nanoseconds: end - start,
            },
            message_count: report.messages,
        });
    }
    Ok(BagMetadata::of_files(topics, information, None))
}
