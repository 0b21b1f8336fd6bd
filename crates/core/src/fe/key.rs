//! The identity of a set of influence tables: a hash of everything they depend on — the gear
//! data, tools, meshes' operating data (which fix the geometry), the material and the `fe`
//! settings — plus a schema version that changes whenever the algorithm does. The tables
//! carry it, the model checks it against its configuration, and the disk cache files by it;
//! it depends on none of them.

use crate::config::GearboxConfig;
use crate::geometry::GearSet;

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
