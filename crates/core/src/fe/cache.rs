//! Disk cache of the influence tables, keyed by a hash of everything they depend on: the gear
//! data, tools, meshes' operating data (which fix the geometry), the material and the `fe`
//! settings, plus a schema version that changes whenever the algorithm does.
//!
//! The file is JSON (`fe-tables-<key>.json`), written to a temporary file and renamed, so a
//! crashed run never leaves a truncated cache entry. A changed input gives a new key and hence
//! a recomputation; a file whose content does not parse or whose key differs is recomputed too.

use super::FeError;
use super::tables::Tables;
use crate::config::GearboxConfig;
use crate::geometry::GearSet;
use std::path::{Path, PathBuf};

/// Bump when the mesher, element or table definition changes (4: two-block tooth sectors).
pub const SCHEMA_VERSION: u32 = 4;

/// 64-bit FNV-1a, applied twice with different offsets for a 128-bit key. Not cryptographic:
/// the key only has to change when the input changes.
fn fnv1a(bytes: &[u8], offset: u64) -> u64 {
    let mut h = offset;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The cache key of a configuration's tables (hex).
pub fn key(cfg: &GearboxConfig, set: &GearSet) -> String {
    // serde_json of plain data structs cannot fail; an empty string would still give a key.
    let text = serde_json::to_string(&(
        SCHEMA_VERSION,
        &cfg.gears,
        &cfg.material,
        &cfg.meshes,
        &cfg.cutters,
        &cfg.fe,
        set.face_width,
    ))
    .unwrap_or_default();
    format!(
        "{:016x}{:016x}",
        fnv1a(text.as_bytes(), 0xcbf2_9ce4_8422_2325),
        fnv1a(text.as_bytes(), 0x6c62_272e_07bb_0142)
    )
}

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
