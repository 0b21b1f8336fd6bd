//! The MCAP files of a bag being written: opening one with its header, closing it with the
//! `rosbag2` metadata record and summary, splitting by size or duration, finishing the bag, and
//! `metadata.yaml`.

use super::{BagOptions, BagWriter, LIBRARY, PROFILE};
use crate::error::BagError;
use crate::metadata::{BagMetadata, FileInformation, Nanoseconds, SinceEpoch};
use gearbox_msgs::MESSAGE_ENCODING;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Log-time bounds and message count (of one file, or of the whole bag).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Tally {
    pub(super) bounds: Option<(u64, u64)>,
    pub(super) count: u64,
}

impl Tally {
    pub(super) fn add(&mut self, log_time_ns: u64) {
        self.count += 1;
        self.bounds = Some(match self.bounds {
            None => (log_time_ns, log_time_ns),
            Some((a, b)) => (a.min(log_time_ns), b.max(log_time_ns)),
        });
    }

    pub(super) fn information(&self, path: &str) -> FileInformation {
        let (start, end) = self.bounds.unwrap_or((0, 0));
        FileInformation {
            path: path.to_string(),
            starting_time: SinceEpoch {
                nanoseconds_since_epoch: start,
            },
            duration: Nanoseconds {
                nanoseconds: end - start,
            },
            message_count: self.count,
        }
    }
}

impl BagWriter {
    /// The open file has reached `max_file_bytes` or `max_file_duration_ns` (and holds a
    /// message: a file is never left empty by a split).
    pub(super) fn split_due(&self) -> Result<bool, BagError> {
        let Some((start, end)) = self.file_tally.bounds else {
            return Ok(false);
        };
        let o = &self.options;
        if o.max_file_duration_ns > 0 && end - start >= o.max_file_duration_ns {
            return Ok(true);
        }
        if o.max_file_bytes > 0 {
            let size = std::fs::metadata(&self.file)
                .map_err(|source| BagError::Io {
                    path: self.file.clone(),
                    action: "read the MCAP file's size",
                    source,
                })?
                .len();
            return Ok(size >= o.max_file_bytes);
        }
        Ok(false)
    }

    /// Finishes the open file and opens `<stem>_<n+1>.mcap` with every schema and channel
    /// declared again under the same ids.
    pub(super) fn split(&mut self) -> Result<(), BagError> {
        // No fsync here: a split happens inside the node's real-time loop, and syncing a file
        // of several hundred MB can stall it for seconds. The closed file is in the OS's
        // hands (a killed process loses none of it); finishing the bag syncs.
        self.close_file(false)?;
        self.finished_files
            .push(self.file_tally.information(&self.file_name));
        self.file_name = format!("{}_{}.mcap", self.stem, self.finished_files.len());
        self.file = self.dir.join(&self.file_name);
        self.file_tally = Tally::default();
        let mut mcap = open_mcap(&self.file, &self.options)?;
        for t in &self.topics {
            let err = |action, source| BagError::Mcap {
                path: self.file.clone(),
                action,
                topic: Some(t.name.clone()),
                source,
            };
            mcap.add_schema_with_id(t.schema_id, &t.type_name, &t.schema_encoding, &t.schema)
                .map_err(|e| err("schema", e))?;
            self.chunk_bytes += (t.schema.len() + t.qos.len() + 64) as u64;
        }
        for t in &self.topics {
            mcap.add_channel_with_id(
                t.channel_id,
                t.schema_id,
                &t.name,
                MESSAGE_ENCODING,
                &t.channel_metadata,
            )
            .map_err(|source| BagError::Mcap {
                path: self.file.clone(),
                action: "channel",
                topic: Some(t.name.clone()),
                source,
            })?;
        }
        // Header, schemas and channels on disk now: a file killed before its first chunk is
        // then a readable file without messages, not an empty one.
        flush_chunk(&mut mcap, &self.file)?;
        self.mcap = Some(mcap);
        Ok(())
    }

    pub(super) fn finish_in_place(&mut self) -> Result<BagMetadata, BagError> {
        self.close_file(true)?;
        // The files closed at splits were not synced then (see `split`).
        for f in &self.finished_files {
            let path = self.dir.join(&f.path);
            File::open(&path)
                .and_then(|h| h.sync_all())
                .map_err(|source| BagError::Io {
                    path,
                    action: "sync the MCAP file",
                    source,
                })?;
        }
        let metadata = self.metadata();
        write_metadata_yaml(&self.dir, &metadata)?;
        Ok(metadata)
    }

    /// Writes the open file's `rosbag2` metadata record (the bag as it stands, as rosbag2's
    /// MCAP storage does), summary, index and footer, and with `sync` syncs it to the disk.
    fn close_file(&mut self, sync: bool) -> Result<(), BagError> {
        let metadata = self.metadata();
        let file = self.file.clone();
        let mut mcap = self
            .mcap
            .take()
            .ok_or_else(|| BagError::Finished { path: file.clone() })?;
        let mcap_err = |action, source| BagError::Mcap {
            path: file.clone(),
            action,
            topic: None,
            source,
        };
        let inner = metadata
            .to_inner_yaml()
            .map_err(|what| BagError::Metadata {
                path: self.dir.join("metadata.yaml"),
                what,
            })?;
        mcap.write_metadata(&mcap::records::Metadata {
            name: "rosbag2".to_string(),
            metadata: BTreeMap::from([("serialized_metadata".to_string(), inner)]),
        })
        .map_err(|e| mcap_err("metadata record", e))?;
        mcap.finish().map_err(|e| mcap_err("summary", e))?;
        let handle = mcap.into_inner();
        let handle = handle.into_inner().map_err(|e| BagError::Io {
            path: file.clone(),
            action: "flush the MCAP file",
            source: e.into_error(),
        })?;
        if !sync {
            return Ok(());
        }
        handle.sync_all().map_err(|source| BagError::Io {
            path: file.clone(),
            action: "sync the MCAP file",
            source,
        })
    }
}

/// Closes `mcap`'s open chunk, if any, and hands its bytes to the OS.
pub(super) fn flush_chunk(
    mcap: &mut mcap::Writer<BufWriter<File>>,
    file: &Path,
) -> Result<(), BagError> {
    mcap.flush().map_err(|source| BagError::Mcap {
        path: file.to_path_buf(),
        action: "chunk flush",
        topic: None,
        source,
    })
}

/// Creates the MCAP file `file` (it must not exist) and writes its header.
pub(super) fn open_mcap(
    file: &Path,
    options: &BagOptions,
) -> Result<mcap::Writer<BufWriter<File>>, BagError> {
    let handle = File::create_new(file).map_err(|source| BagError::Io {
        path: file.to_path_buf(),
        action: "create the MCAP file",
        source,
    })?;
    mcap::WriteOptions::new()
        .profile(PROFILE)
        .library(LIBRARY)
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(options.compression_level)
        // One thread: the recorder runs next to the model, and output is deterministic.
        .compression_threads(0)
        // Chunks are cut here (size or time), and flushed to the OS when cut.
        .chunk_size(None)
        .create(BufWriter::with_capacity(64 * 1024, handle))
        .map_err(|source| BagError::Mcap {
            path: file.to_path_buf(),
            action: "header",
            topic: None,
            source,
        })
}

/// Writes `dir/metadata.yaml` through a temporary file, so it is whole or absent.
pub(crate) fn write_metadata_yaml(dir: &Path, metadata: &BagMetadata) -> Result<(), BagError> {
    let path = dir.join("metadata.yaml");
    let text = metadata.to_yaml().map_err(|what| BagError::Metadata {
        path: path.clone(),
        what,
    })?;
    let tmp = dir.join(".metadata.yaml.tmp");
    std::fs::write(&tmp, text)
        .and_then(|()| std::fs::rename(&tmp, &path))
        .map_err(|source| BagError::Io {
            path,
            action: "write metadata.yaml",
            source,
        })
}
