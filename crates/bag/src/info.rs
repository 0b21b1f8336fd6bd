//! `gearbox-twin bag info`: what `ros2 bag info` shows, from the files themselves.

use super::reader::{BagReader, FileReport, SchemaCheck};

/// One topic of [`BagInfo`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TopicSummary {
    pub name: String,
    #[serde(rename = "type")]
    pub type_name: String,
    pub count: u64,
    pub serialization_format: String,
    pub offered_qos_profiles: String,
    pub schema: SchemaCheck,
}

/// A bag's summary: duration, start and end (log time), counts, per-topic types.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BagInfo {
    pub path: String,
    pub files: Vec<FileReport>,
    /// Bytes of all files.
    pub size: u64,
    pub storage_identifier: String,
    pub ros_distro: String,
    pub has_metadata: bool,
    pub duration_ns: u64,
    pub start_ns: Option<u64>,
    pub end_ns: Option<u64>,
    pub message_count: u64,
    pub topics: Vec<TopicSummary>,
    pub warnings: Vec<String>,
}

impl BagInfo {
    /// The summary of a bag read with every topic kept.
    pub fn of(reader: &BagReader) -> Self {
        let range = reader.time_range();
        BagInfo {
            path: reader.path().display().to_string(),
            files: reader.files().to_vec(),
            size: reader.files().iter().map(|f| f.size).sum(),
            storage_identifier: "mcap".to_string(),
            ros_distro: reader
                .metadata()
                .map(|m| m.ros_distro.clone())
                .unwrap_or_default(),
            has_metadata: reader.metadata().is_some(),
            duration_ns: range.map(|(a, b)| b - a).unwrap_or(0),
            start_ns: range.map(|r| r.0),
            end_ns: range.map(|r| r.1),
            message_count: reader.message_count(),
            topics: reader
                .topics()
                .iter()
                .map(|t| TopicSummary {
                    name: t.info.name.clone(),
                    type_name: t.info.type_name.clone(),
                    count: t.count,
                    serialization_format: t.info.message_encoding.clone(),
                    offered_qos_profiles: t.info.offered_qos_profiles.clone(),
                    schema: t.info.check.clone(),
                })
                .collect(),
            warnings: reader.warnings().iter().map(|w| w.to_string()).collect(),
        }
    }

    /// The `ros2 bag info` layout.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let names: Vec<String> = self
            .files
            .iter()
            .map(|f| {
                f.path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            })
            .collect();
        out.push_str(&format!(
            "Files:             {}\n",
            names.join("\n                   ")
        ));
        out.push_str(&format!("Bag size:          {}\n", human_size(self.size)));
        out.push_str(&format!("Storage id:        {}\n", self.storage_identifier));
        out.push_str(&format!("ROS Distro:        {}\n", self.ros_distro));
        out.push_str(&format!(
            "Duration:          {}.{:09}s\n",
            self.duration_ns / 1_000_000_000,
            self.duration_ns % 1_000_000_000
        ));
        if let (Some(start), Some(end)) = (self.start_ns, self.end_ns) {
            out.push_str(&format!("Start:             {}\n", stamp_text(start)));
            out.push_str(&format!("End:               {}\n", stamp_text(end)));
        }
        out.push_str(&format!("Messages:          {}\n", self.message_count));
        out.push_str(&format!(
            "Topic information: {}",
            if self.topics.is_empty() { "\n" } else { "" }
        ));
        for (i, t) in self.topics.iter().enumerate() {
            let pad = if i == 0 { "" } else { "                   " };
            let note = match &t.schema {
                SchemaCheck::Ours | SchemaCheck::Compatible => String::new(),
                SchemaCheck::Unverified => " | Schema: not stored".to_string(),
                SchemaCheck::Unknown => " | Schema: not a gearbox-twin type".to_string(),
                SchemaCheck::Differs(d) => format!(" | Schema: DIFFERS from ours ({d})"),
            };
            out.push_str(&format!(
                "{pad}Topic: {} | Type: {} | Count: {} | Serialization Format: {}{note}\n",
                t.name, t.type_name, t.count, t.serialization_format
            ));
        }
        let unfinished: Vec<&FileReport> = self.files.iter().filter(|f| !f.finished).collect();
        for f in unfinished {
            out.push_str(&format!(
                "Not finished:      {} ({} bytes unreadable at the end)\n",
                f.path.display(),
                f.lost_bytes
            ));
        }
        for w in &self.warnings {
            out.push_str(&format!("Warning:           {w}\n"));
        }
        out
    }
}

fn human_size(bytes: u64) -> String {
    let b = bytes as f64;
    if b < 1024.0 {
        format!("{bytes} B")
    } else if b < 1024.0 * 1024.0 {
        format!("{:.1} KiB", b / 1024.0)
    } else if b < 1024.0 * 1024.0 * 1024.0 {
        format!("{:.1} MiB", b / 1024.0 / 1024.0)
    } else {
        format!("{:.1} GiB", b / 1024.0 / 1024.0 / 1024.0)
    }
}

/// `Jan  2 2024 03:04:05.123456789 (1704164645.123456789)`, UTC, as `ros2 bag info` prints.
pub fn stamp_text(ns: u64) -> String {
    let secs = ns / 1_000_000_000;
    let nanos = ns % 1_000_000_000;
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    const MONTHS: [&str; 12] = [
        "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
    ];
    format!(
        "{} {:>2} {} {:02}:{:02}:{:02}.{:09} ({}.{:09})",
        MONTHS[(month - 1) as usize],
        day,
        year,
        rem / 3600,
        rem % 3600 / 60,
        rem % 60,
        nanos,
        secs,
        nanos
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn stamps_print_as_utc_dates() {
        assert_eq!(
            super::stamp_text(1_704_164_645_123_456_789),
            "Jan  2 2024 03:04:05.123456789 (1704164645.123456789)"
        );
        assert_eq!(
            super::stamp_text(0),
            "Jan  1 1970 00:00:00.000000000 (0.000000000)"
        );
    }
}
