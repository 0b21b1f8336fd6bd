//! Streaming one MCAP file's records from its start ([`scan_file`]) for [`BagReader`]: the
//! schemas, channels and messages it holds, in file order, up to a cut or a damaged chunk.
//!
//! [`BagReader`]: crate::BagReader

use super::error::{BagError, BagWarning};
use super::reader::FileReport;
use mcap::records::{self, Record, op};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

/// A channel as its record defines it, with its schema.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ChannelDef {
    pub topic: String,
    pub type_name: String,
    pub schema_encoding: String,
    pub schema: Vec<u8>,
    pub message_encoding: String,
    pub metadata: BTreeMap<String, String>,
}

#[derive(Debug, Clone)]
pub(crate) struct ScannedMessage {
    pub channel: u16,
    pub index: u64,
    pub sequence: u32,
    pub log_time: u64,
    pub publish_time: u64,
    pub data: Vec<u8>,
}

/// One file's records, in file order.
pub(crate) struct Scan {
    pub channels: BTreeMap<u16, ChannelDef>,
    pub messages: Vec<ScannedMessage>,
    pub warnings: Vec<BagWarning>,
    pub report: FileReport,
}

fn record_name(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header".into(),
        op::FOOTER => "footer".into(),
        op::SCHEMA => "schema".into(),
        op::CHANNEL => "channel".into(),
        op::MESSAGE => "message".into(),
        op::CHUNK => "chunk".into(),
        op::MESSAGE_INDEX => "message index".into(),
        op::CHUNK_INDEX => "chunk index".into(),
        op::ATTACHMENT => "attachment".into(),
        op::ATTACHMENT_INDEX => "attachment index".into(),
        op::STATISTICS => "statistics".into(),
        op::METADATA => "metadata".into(),
        op::METADATA_INDEX => "metadata index".into(),
        op::SUMMARY_OFFSET => "summary offset".into(),
        op::DATA_END => "data end".into(),
        other => format!("opcode 0x{other:02x}"),
    }
}

/// The schemas, channels and messages of records in one file (or chunk).
#[derive(Default)]
struct Accumulator {
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    channels: BTreeMap<u16, ChannelDef>,
    messages: Vec<ScannedMessage>,
}

impl Accumulator {
    /// Takes one schema, channel or message record; other records are ignored.
    fn take(&mut self, record: Record<'_>, next_index: u64) -> Result<(), String> {
        match record {
            Record::Schema { header, data } => {
                self.schemas
                    .insert(header.id, (header.name, header.encoding, data.into_owned()));
            }
            Record::Channel(c) => {
                let (type_name, schema_encoding, schema) =
                    match c.schema_id {
                        0 => Default::default(),
                        id => self.schemas.get(&id).cloned().ok_or_else(|| {
                            format!("channel {} uses unknown schema {id}", c.topic)
                        })?,
                    };
                self.channels.insert(
                    c.id,
                    ChannelDef {
                        topic: c.topic,
                        type_name,
                        schema_encoding,
                        schema,
                        message_encoding: c.message_encoding,
                        metadata: c.metadata,
                    },
                );
            }
            Record::Message { header, data } => {
                if !self.channels.contains_key(&header.channel_id) {
                    return Err(format!(
                        "message #{next_index} is on unknown channel {}",
                        header.channel_id
                    ));
                }
                self.messages.push(ScannedMessage {
                    channel: header.channel_id,
                    index: next_index,
                    sequence: header.sequence,
                    log_time: header.log_time,
                    publish_time: header.publish_time,
                    data: data.into_owned(),
                });
            }
            _ => {}
        }
        Ok(())
    }
}

/// Streams one MCAP file's records from its start. Stops cleanly at a cut (a record longer
/// than what is left) with a [`BagWarning::Truncated`]; damaged content is an error naming the
/// record, or with `skip_corrupt` a warning and the chunk is skipped.
pub(crate) fn scan_file(path: &Path, skip_corrupt: bool) -> Result<Scan, BagError> {
    let io = |action, source| BagError::Io {
        path: path.to_path_buf(),
        action,
        source,
    };
    let file = File::open(path).map_err(|e| io("open the MCAP file", e))?;
    let size = file
        .metadata()
        .map_err(|e| io("read the MCAP file's size", e))?
        .len();
    let mut input = BufReader::with_capacity(256 * 1024, file);
    let mut magic = [0u8; 8];
    if size < 8 {
        return Err(BagError::NotMcap {
            path: path.to_path_buf(),
            what: format!("it has {size} bytes, fewer than the 8-byte magic"),
        });
    }
    input
        .read_exact(&mut magic)
        .map_err(|e| io("read the MCAP file", e))?;
    if magic != mcap::MAGIC {
        return Err(BagError::NotMcap {
            path: path.to_path_buf(),
            what: format!("it starts with {magic:02x?}, not the MCAP magic"),
        });
    }
    let mut acc = Accumulator::default();
    let mut warnings = Vec::new();
    let mut report = FileReport {
        path: path.to_path_buf(),
        size,
        messages: 0,
        finished: false,
        lost_bytes: 0,
        library: String::new(),
        profile: String::new(),
        log_time_range: None,
    };
    let mut offset = 8u64;
    let mut record = 0u64;
    let mut data_end = false;
    let mut body = Vec::new();
    loop {
        let left = size - offset;
        if left == 0 {
            if !data_end {
                warnings.push(BagWarning::Truncated {
                    path: path.to_path_buf(),
                    record,
                    offset,
                    lost_bytes: 0,
                    what: "the file ends between records, before its data end record".into(),
                });
            }
            warnings.push(BagWarning::NoSummary {
                path: path.to_path_buf(),
            });
            break;
        }
        let mut head = [0u8; 9];
        let cut = |what: String, warnings: &mut Vec<BagWarning>| {
            if data_end {
                warnings.push(BagWarning::NoSummary {
                    path: path.to_path_buf(),
                });
            } else {
                warnings.push(BagWarning::Truncated {
                    path: path.to_path_buf(),
                    record,
                    offset,
                    lost_bytes: left,
                    what,
                });
                warnings.push(BagWarning::NoSummary {
                    path: path.to_path_buf(),
                });
            }
        };
        if left < 9 {
            cut(
                format!("only {left} bytes left, a record header is 9"),
                &mut warnings,
            );
            report.lost_bytes = if data_end { 0 } else { left };
            break;
        }
        input
            .read_exact(&mut head)
            .map_err(|e| io("read the MCAP file", e))?;
        let opcode = head[0];
        let len = u64::from_le_bytes([
            head[1], head[2], head[3], head[4], head[5], head[6], head[7], head[8],
        ]);
        if len > left - 9 {
            let what = if opcode == op::CHUNK && len == u64::MAX {
                // The writer's placeholder: the chunk was being written when the file ended.
                format!("an unfinished chunk ({} bytes of it were written)", left)
            } else {
                format!(
                    "the {} record claims {len} bytes, {} are left",
                    record_name(opcode),
                    left - 9
                )
            };
            cut(what, &mut warnings);
            report.lost_bytes = if data_end { 0 } else { left };
            break;
        }
        body.resize(len as usize, 0);
        input
            .read_exact(&mut body)
            .map_err(|e| io("read the MCAP file", e))?;
        let corrupt = |what: String| BagError::Corrupt {
            path: path.to_path_buf(),
            record,
            offset,
            what,
        };
        let next_offset = offset + 9 + len;
        if opcode == op::FOOTER {
            // Footer, then the closing magic: a finished file.
            let mut end = [0u8; 8];
            let closed =
                size - next_offset == 8 && input.read_exact(&mut end).is_ok() && end == mcap::MAGIC;
            report.finished = data_end && closed;
            if !report.finished {
                warnings.push(BagWarning::NoSummary {
                    path: path.to_path_buf(),
                });
            }
            break;
        }
        if data_end {
            // Summary section: repeats of what the data section had, and indexes.
            offset = next_offset;
            record += 1;
            continue;
        }
        match opcode {
            op::DATA_END => data_end = true,
            op::HEADER | op::SCHEMA | op::CHANNEL | op::MESSAGE => {
                let parsed = mcap::parse_record(opcode, &body)
                    .map_err(|e| format!("{} record does not parse: {e}", record_name(opcode)));
                let taken = parsed.and_then(|r| match r {
                    Record::Header(records::Header { profile, library }) => {
                        report.profile = profile;
                        report.library = library;
                        Ok(())
                    }
                    r => acc.take(r, acc.messages.len() as u64),
                });
                if let Err(what) = taken {
                    if !skip_corrupt {
                        return Err(corrupt(what));
                    }
                    warnings.push(BagWarning::SkippedChunk {
                        path: path.to_path_buf(),
                        record,
                        offset,
                        bytes: 9 + len,
                        what,
                    });
                }
            }
            op::CHUNK => {
                if let Err(what) = read_chunk(&body, &mut acc) {
                    if !skip_corrupt {
                        return Err(corrupt(what));
                    }
                    warnings.push(BagWarning::SkippedChunk {
                        path: path.to_path_buf(),
                        record,
                        offset,
                        bytes: 9 + len,
                        what,
                    });
                }
            }
            op::MESSAGE_INDEX
            | op::CHUNK_INDEX
            | op::ATTACHMENT
            | op::ATTACHMENT_INDEX
            | op::STATISTICS
            | op::METADATA
            | op::METADATA_INDEX
            | op::SUMMARY_OFFSET => {}
            other if other >= 0x80 => {} // private records
            other => {
                let what = format!("unknown record opcode 0x{other:02x} ({len} bytes)");
                if !skip_corrupt {
                    return Err(corrupt(what));
                }
                warnings.push(BagWarning::SkippedChunk {
                    path: path.to_path_buf(),
                    record,
                    offset,
                    bytes: 9 + len,
                    what,
                });
            }
        }
        offset = next_offset;
        record += 1;
    }
    report.messages = acc.messages.len() as u64;
    report.log_time_range = acc
        .messages
        .iter()
        .map(|m| (m.log_time, m.log_time))
        .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)));
    Ok(Scan {
        channels: acc.channels,
        messages: acc.messages,
        warnings,
        report,
    })
}

/// The largest uncompressed chunk accepted [bytes]: ours are 768 KiB (`BagOptions`), rosbag2's
/// and the mcap writers' defaults are below 1 MiB; a larger declared size is damage.
pub const MAX_CHUNK_BYTES: u64 = 256 << 20;

/// Decompresses a chunk (checking its CRC) and takes its records; on any error nothing of the
/// chunk is taken.
fn read_chunk(body: &[u8], acc: &mut Accumulator) -> Result<(), String> {
    let Record::Chunk { header, .. } = mcap::parse_record(op::CHUNK, body)
        .map_err(|e| format!("chunk record does not parse: {e}"))?
    else {
        return Err("chunk record does not parse".into());
    };
    let compression = header.compression.clone();
    // mcap's ChunkReader trusts every length inside a chunk and reserves it before reading: a
    // damaged record length (found by fuzzing: 7.3e18 bytes) aborted the process instead of
    // failing the chunk. The sans-io reader takes a record length limit: the chunk record is
    // fed to it whole, and it decompresses the chunk (checking its CRC) within the limit.
    if header.uncompressed_size > MAX_CHUNK_BYTES {
        return Err(format!(
            "chunk ({compression}) declares {} uncompressed bytes: valid is at most \
             {MAX_CHUNK_BYTES}",
            header.uncompressed_size
        ));
    }
    let mut framed = Vec::with_capacity(9 + body.len());
    framed.push(op::CHUNK);
    framed.extend_from_slice(&(body.len() as u64).to_le_bytes());
    framed.extend_from_slice(body);
    let mut reader = mcap::sans_io::LinearReader::new_with_options(
        mcap::sans_io::LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(MAX_CHUNK_BYTES as usize),
    );
    let damaged = |e: mcap::McapError| format!("chunk ({compression}) content is damaged: {e}");
    let mut input: &[u8] = &framed;
    let mut records = Vec::new();
    while let Some(event) = reader.next_event() {
        match event.map_err(damaged)? {
            mcap::sans_io::LinearReadEvent::ReadRequest(need) => {
                let n = need.min(input.len());
                reader.insert(n).copy_from_slice(&input[..n]);
                reader.notify_read(n);
                input = &input[n..];
            }
            mcap::sans_io::LinearReadEvent::Record { data, opcode } => {
                records.push(
                    mcap::parse_record(opcode, data)
                        .map_err(damaged)?
                        .into_owned(),
                );
            }
        }
    }
    let mut staged = Accumulator {
        schemas: acc.schemas.clone(),
        channels: acc.channels.clone(),
        messages: Vec::new(),
    };
    let first = acc.messages.len() as u64;
    for r in records {
        let next = first + staged.messages.len() as u64;
        staged.take(r, next)?;
    }
    acc.schemas = staged.schemas;
    acc.channels = staged.channels;
    acc.messages.extend(staged.messages);
    Ok(())
}
