//! Disk cache of the influence tables, keyed by [`super::key::key`]: a hash of everything they
//! depend on.
//!
//! The file is JSON (`fe-tables-<key>.json`), written to a temporary file and renamed, so a
//! crashed run never leaves a truncated cache entry. A changed input gives a new key and hence
//! a recomputation; a file whose content does not parse or whose key differs is recomputed too.

use super::FeError;
use super::key::key;
use super::tables::Tables;
use crate::config::GearboxConfig;
use crate::geometry::GearSet;
use std::path::{Path, PathBuf};

/// Default cache directory: `$GEARBOX_TWIN_CACHE`, else `$XDG_CACHE_HOME/gearbox-twin`, else
/// `~/.cache/gearbox-twin`, else the system temporary directory.
pub fn default_dir() -> PathBuf {
    if let Some(d) = std::env::var_os("GEARBOX_TWIN_CACHE") {
        return PathBuf::from(d);
    }
    if let Some(d) = std::env::var_os("XDG_CACHE_HOME") {
        return PathBuf::from(d).join("gearbox-twin");
    }
    if let Some(h) = std::env::var_os("HOME") {
        return PathBuf::from(h).join(".cache").join("gearbox-twin");
    }
    std::env::temp_dir().join("gearbox-twin")
}

/// Whether the tables came from the cache.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    Cache,
    Computed,
}

/// Path of the cache file for `key` in `dir`.
pub fn path(dir: &Path, key: &str) -> PathBuf {
    dir.join(format!("fe-tables-{key}.json"))
}

/// Loads the tables for `cfg` from `dir`, or computes and stores them.
pub fn load_or_compute(
    cfg: &GearboxConfig,
    set: &GearSet,
    dir: &Path,
) -> Result<(Tables, Source), FeError> {
    let k = key(cfg, set);
    let file = path(dir, &k);
    if let Ok(text) = std::fs::read_to_string(&file)
        && let Ok(t) = serde_json::from_str::<Tables>(&text)
        && t.key == k
    {
        return Ok((t, Source::Cache));
    }
    let tables = Tables::compute(cfg, set)?;
    store(&tables, dir)?;
    Ok((tables, Source::Computed))
}

/// Writes `tables` into `dir` under their key.
pub fn store(tables: &Tables, dir: &Path) -> Result<(), FeError> {
    let err = |p: &Path, e: &dyn std::fmt::Display| FeError::Cache {
        path: p.display().to_string(),
        message: e.to_string(),
    };
    std::fs::create_dir_all(dir).map_err(|e| err(dir, &e))?;
    let file = path(dir, &tables.key);
    // Unique per process and call: tests compute the same tables on several threads at once,
    // and each writer must rename its own complete file.
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = file.with_extension(format!("json.tmp{}-{n}", std::process::id()));
    let text = serde_json::to_string(tables).map_err(|e| err(&file, &e))?;
    std::fs::write(&tmp, text).map_err(|e| err(&tmp, &e))?;
    std::fs::rename(&tmp, &file).map_err(|e| err(&file, &e))?;
    Ok(())
}
