//! REP 2011 type hashes (`RIHS01_<sha256>`), which rosbag2 (Iron and later) records as
//! `type_description_hash` in metadata.yaml: the SHA-256 of the type description JSON that
//! `rosidl_generator_type_description` hashes (fields without defaults, referenced types sorted
//! by name, Python `json.dumps` separators `, ` and `: `).

use gearbox_msgs::{self as msgs, MessageInfo};
use std::collections::BTreeMap;
use std::fmt::Write;

/// rosidl `FieldType` ids.
fn primitive_id(name: &str) -> Option<u8> {
    Some(match name {
        "int8" => 2,
        "uint8" => 3,
        "int16" => 4,
        "uint16" => 5,
        "int32" => 6,
        "uint32" => 7,
        "int64" => 8,
        "uint64" => 9,
        "float" => 10,
        "double" => 11,
        "long double" => 12,
        "char" => 13,
        "wchar" => 14,
        "boolean" => 15,
        "octet" => 16,
        "string" => 17,
        "wstring" => 18,
        _ => return None,
    })
}

/// (type_id, capacity, string_capacity, nested_type_name) of an IDL field type
/// (`double[]`, `string<=8`, `std_msgs/msg/Header[3]`, …).
fn field_type(idl: &str) -> (u32, u64, u64, String) {
    let (base, array) = match idl.find('[') {
        Some(i) => (&idl[..i], &idl[i + 1..idl.len() - 1]),
        None => (idl, ""),
    };
    let (mut id, string_capacity, nested) = if let Some(n) = base.strip_prefix("string<=") {
        (21, n.parse().unwrap_or(0), String::new())
    } else if let Some(n) = base.strip_prefix("wstring<=") {
        (22, n.parse().unwrap_or(0), String::new())
    } else if let Some(p) = primitive_id(base) {
        (p as u32, 0, String::new())
    } else {
        (1, 0, base.to_string())
    };
    let mut capacity = 0;
    if idl.contains('[') {
        if array.is_empty() {
            id += 144;
        } else if let Some(n) = array.strip_prefix("<=") {
            id += 96;
            capacity = n.parse().unwrap_or(0);
        } else {
            id += 48;
            capacity = array.parse().unwrap_or(0);
        }
    }
    (id, capacity, string_capacity, nested)
}

fn json_string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 || (c as u32) > 0x7e => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

fn describe(out: &mut String, info: &MessageInfo) {
    out.push_str("{\"type_name\": ");
    json_string(out, info.ros_name);
    out.push_str(", \"fields\": [");
    let mut fields: Vec<(&str, &str)> = info.fields.iter().map(|f| (f.name, f.idl_type)).collect();
    if fields.is_empty() {
        fields.push(("structure_needs_at_least_one_member", "uint8"));
    }
    for (i, (name, idl)) in fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        let (id, capacity, string_capacity, nested) = field_type(idl);
        out.push_str("{\"name\": ");
        json_string(out, name);
        let _ = write!(
            out,
            ", \"type\": {{\"type_id\": {id}, \"capacity\": {capacity}, \"string_capacity\": {string_capacity}, \"nested_type_name\": "
        );
        json_string(out, &nested);
        out.push_str("}}");
    }
    out.push_str("]}");
}

/// The text that is hashed, for `info`.
pub fn hashable_json(info: &MessageInfo) -> String {
    let mut referenced = BTreeMap::new();
    let mut todo: Vec<&str> = info.dependencies.to_vec();
    while let Some(dep) = todo.pop() {
        if let Some(d) = msgs::find(dep)
            && referenced.insert(d.ros_name, d).is_none()
        {
            todo.extend(d.dependencies.iter().copied());
        }
    }
    let mut out = String::from("{\"type_description\": ");
    describe(&mut out, info);
    out.push_str(", \"referenced_type_descriptions\": [");
    for (i, d) in referenced.values().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        describe(&mut out, d);
    }
    out.push_str("]}");
    out
}

/// `RIHS01_` and the hex SHA-256 of [`hashable_json`].
pub fn type_hash(info: &MessageInfo) -> String {
    let digest = sha256(hashable_json(info).as_bytes());
    let mut out = String::from("RIHS01_");
    for b in digest {
        let _ = write!(out, "{b:02x}");
    }
    out
}

/// FIPS 180-4 SHA-256.
pub fn sha256(data: &[u8]) -> [u8; 32] {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
        0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&((data.len() as u64) * 8).to_be_bytes());
    for block in msg.chunks_exact(64) {
        let mut w = [0u32; 64];
        for (i, word) in block.chunks_exact(4).enumerate() {
            w[i] = u32::from_be_bytes([word[0], word[1], word[2], word[3]]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16]
                .wrapping_add(s0)
                .wrapping_add(w[i - 7])
                .wrapping_add(s1);
        }
        let [mut a, mut b, mut c, mut d, mut e, mut f, mut g, mut hh] = h;
        for i in 0..64 {
            let s1 = e.rotate_right(6) ^ e.rotate_right(11) ^ e.rotate_right(25);
            let ch = (e & f) ^ (!e & g);
            let t1 = hh
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K[i])
                .wrapping_add(w[i]);
            let s0 = a.rotate_right(2) ^ a.rotate_right(13) ^ a.rotate_right(22);
            let maj = (a & b) ^ (a & c) ^ (b & c);
            let t2 = s0.wrapping_add(maj);
            hh = g;
            g = f;
            f = e;
            e = d.wrapping_add(t1);
            d = c;
            c = b;
            b = a;
            a = t1.wrapping_add(t2);
        }
        for (x, y) in h.iter_mut().zip([a, b, c, d, e, f, g, hh]) {
            *x = x.wrapping_add(y);
        }
    }
    let mut out = [0u8; 32];
    for (i, x) in h.iter().enumerate() {
        out[4 * i..4 * i + 4].copy_from_slice(&x.to_be_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(d: [u8; 32]) -> String {
        d.iter().map(|b| format!("{b:02x}")).collect()
    }

    #[test]
    fn sha256_matches_fips_vectors() {
        // FIPS 180-2 examples (also `sha256sum`).
        assert_eq!(
            hex(sha256(b"abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(
            hex(sha256(b"")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"
        );
        assert_eq!(
            hex(sha256(
                b"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"
            )),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"
        );
    }

    #[test]
    fn std_msgs_header_hash_is_the_one_ros_2_publishes() {
        // From ROS 2 Jazzy's std_msgs/msg/Header type description (rosidl_generator_type_description).
        let header = msgs::find("std_msgs/msg/Header").expect("vendored");
        assert_eq!(
            type_hash(header),
            "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"
        );
    }
}
