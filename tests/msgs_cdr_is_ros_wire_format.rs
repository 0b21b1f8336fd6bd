//! TEST GOAL: every generated message type encodes to the ROS 2 wire format and back.
//!
//! Reference: OMG CDR (XCDR1, "classic" CDR, which ROS 2 uses for topics): primitives aligned to
//! their size relative to the start of the body after the 4-byte encapsulation header; strings
//! as u32 length including a NUL, the bytes, the NUL; sequences as u32 count then elements;
//! fixed arrays as the elements; nested structs inline. Exact (byte for byte) tolerance.
//!
//! Three independent routes must agree for every type: (1) rustdds' CDR serializer (the one
//! ros2-client publishes with) on the generated struct; (2) an encoder in this file that walks
//! the field table of the definition (names, IDL types, order: the table that
//! `msgs_accepted_by_rosidl` shows equals what ROS's own rosidl parser reads) over the JSON
//! form of the same value; (3) for one message, bytes written out by hand from the rules above.

use gearbox_twin::msgs::{
    CdrError, MESSAGES, MessageInfo, MessageVisitor, OperatingPoint, RosMessage,
    builtin_interfaces, find, from_cdr, std_msgs, to_cdr, visit_all,
};
use serde_json::Value;

/// XCDR1 little-endian writer driven by a definition's field table.
struct DynEncoder {
    body: Vec<u8>,
}

impl DynEncoder {
    fn align(&mut self, n: usize) {
        while !self.body.len().is_multiple_of(n) {
            self.body.push(0);
        }
    }

    fn u32(&mut self, v: u32) {
        self.align(4);
        self.body.extend_from_slice(&v.to_le_bytes());
    }

    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.body.extend_from_slice(s.as_bytes());
        self.body.push(0);
    }

    fn primitive(&mut self, idl: &str, v: &Value, at: &str) {
        let int = || {
            v.as_i64()
                .map(|i| i as i128)
                .or(v.as_u64().map(|u| u as i128))
        };
        let int = || int().unwrap_or_else(|| panic!("{at}: {v} is not an integer"));
        let float = || {
            v.as_f64()
                .unwrap_or_else(|| panic!("{at}: {v} is not a number"))
        };
        match idl {
            "boolean" => self.body.push(u8::from(v.as_bool().expect("bool"))),
            "octet" | "uint8" | "int8" => self.body.push(int() as u8),
            "int16" | "uint16" => {
                self.align(2);
                self.body.extend_from_slice(&(int() as u16).to_le_bytes());
            }
            "int32" | "uint32" => {
                self.align(4);
                self.body.extend_from_slice(&(int() as u32).to_le_bytes());
            }
            "int64" | "uint64" => {
                self.align(8);
                self.body.extend_from_slice(&(int() as u64).to_le_bytes());
            }
            "float" => {
                self.align(4);
                self.body.extend_from_slice(&(float() as f32).to_le_bytes());
            }
            "double" => {
                self.align(8);
                self.body.extend_from_slice(&float().to_le_bytes());
            }
            s if s == "string" || s.starts_with("string<=") => {
                self.string(v.as_str().expect("string"))
            }
            other => panic!("{at}: unexpected IDL type {other}"),
        }
    }

    fn element(&mut self, idl: &str, v: &Value, at: &str) {
        if idl.contains("/msg/") {
            let info = find(idl).unwrap_or_else(|| panic!("{at}: no generated type {idl}"));
            self.message(info, v, at);
        } else {
            self.primitive(idl, v, at);
        }
    }

    fn message(&mut self, info: &MessageInfo, v: &Value, at: &str) {
        for f in info.fields {
            let at = format!("{at}.{}", f.name);
            let fv = v
                .get(f.name)
                .unwrap_or_else(|| panic!("{at}: field missing from the JSON form"));
            let idl = f.idl_type;
            match idl.rfind('[') {
                None => self.element(idl, fv, &at),
                Some(open) => {
                    let elem = &idl[..open];
                    let items = fv
                        .as_array()
                        .unwrap_or_else(|| panic!("{at}: not an array"));
                    let spec = &idl[open + 1..idl.len() - 1];
                    // Sequences (`[]`, `[<=N]`) carry their length; fixed arrays (`[N]`) do not.
                    if spec.is_empty() || spec.starts_with("<=") {
                        self.u32(items.len() as u32);
                    } else {
                        assert_eq!(items.len(), spec.parse::<usize>().expect("size"), "{at}");
                    }
                    for (i, item) in items.iter().enumerate() {
                        self.element(elem, item, &format!("{at}[{i}]"));
                    }
                }
            }
        }
    }
}

fn dyn_encode(info: &MessageInfo, v: &Value) -> Vec<u8> {
    let mut e = DynEncoder { body: Vec::new() };
    e.message(info, v, info.name);
    let mut out = vec![0x00, 0x01, 0x00, 0x00];
    out.extend(e.body);
    out
}

struct RoundTrip {
    checked: Vec<&'static str>,
}

impl MessageVisitor for RoundTrip {
    fn visit<T: RosMessage>(&mut self) {
        let name = T::INFO.ros_name;
        for (label, msg) in [
            ("default", T::default()),
            ("sample(1)", T::sample(1)),
            ("sample(2)", T::sample(2)),
        ] {
            let bytes = to_cdr(&msg).unwrap_or_else(|e| panic!("{name} {label}: {e}"));
            let back: T = from_cdr(&bytes).unwrap_or_else(|e| panic!("{name} {label}: {e}"));
            assert_eq!(back, msg, "{name} {label}: decoded value differs");
            let json = serde_json::to_value(&msg).expect("JSON form");
            assert_eq!(
                dyn_encode(T::INFO, &json),
                bytes,
                "{name} {label}: rustdds' bytes differ from the definition-driven encoder"
            );
        }
        assert_ne!(
            T::sample(1),
            T::default(),
            "{name}: a sample must differ from the default"
        );
        self.checked.push(name);
    }
}

#[test]
fn every_generated_type_round_trips_and_matches_its_definition_byte_for_byte() {
    let mut v = RoundTrip {
        checked: Vec::new(),
    };
    visit_all(&mut v);
    let all: Vec<_> = MESSAGES.iter().map(|m| m.ros_name).collect();
    assert_eq!(v.checked, all, "visit_all must visit every message once");
    assert!(all.contains(&"gearbox_twin_msgs/msg/OperatingPoint"));
    assert!(all.contains(&"diagnostic_msgs/msg/DiagnosticArray"));
    assert!(all.contains(&"rosgraph_msgs/msg/Clock"));
}

#[test]
fn operating_point_bytes_match_the_cdr_rules_written_out_by_hand() {
    let op = OperatingPoint {
        header: std_msgs::Header {
            stamp: builtin_interfaces::Time { sec: 1, nanosec: 2 },
            frame_id: "ab".to_string(),
        },
        input_speed: 1.5,
        input_torque: -2.0,
    };
    #[rustfmt::skip]
    let expected: Vec<u8> = vec![
        0x00, 0x01, 0x00, 0x00,             // encapsulation: CDR_LE, options 0
        0x01, 0x00, 0x00, 0x00,             // header.stamp.sec = 1 (int32)
        0x02, 0x00, 0x00, 0x00,             // header.stamp.nanosec = 2 (uint32)
        0x03, 0x00, 0x00, 0x00,             // header.frame_id: length 3 including the NUL
        b'a', b'b', 0x00,                   //   "ab" and its NUL: body offset 15
        0x00,                               // padding to 16: float64 aligns to 8
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xf8, 0x3f, // input_speed = 1.5
        0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xc0, // input_torque = -2.0
    ];
    assert_eq!(to_cdr(&op).expect("encodes"), expected);
    assert_eq!(from_cdr::<OperatingPoint>(&expected).expect("decodes"), op);

    // The same message big endian (encapsulation CDR_BE), as another DDS may send it.
    #[rustfmt::skip]
    let big: Vec<u8> = vec![
        0x00, 0x00, 0x00, 0x00,
        0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x03, b'a', b'b', 0x00, 0x00,
        0x3f, 0xf8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0xc0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    ];
    assert_eq!(from_cdr::<OperatingPoint>(&big).expect("decodes"), op);

    // Up to 3 bytes of trailing alignment padding are accepted.
    let mut padded = expected.clone();
    padded.extend([0, 0, 0]);
    assert_eq!(from_cdr::<OperatingPoint>(&padded).expect("decodes"), op);
}

#[test]
fn bytes_of_another_type_or_encoding_are_rejected_with_the_type_named() {
    let clock = gearbox_twin::msgs::rosgraph_msgs::Clock::sample(3);
    let bytes = to_cdr(&clock).expect("encodes");
    let err = from_cdr::<OperatingPoint>(&bytes).expect_err("a Clock is not an OperatingPoint");
    assert!(matches!(err, CdrError::Decode { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("gearbox_twin_msgs/msg/OperatingPoint"),
        "{err}"
    );

    let op = to_cdr(&OperatingPoint::sample(1)).expect("encodes");
    let err = from_cdr::<builtin_interfaces::Time>(&op).expect_err("trailing bytes");
    assert_eq!(
        err.to_string(),
        format!(
            "cannot decode builtin_interfaces/msg/Time: {} bytes left after the message (at most 3 bytes of padding are allowed); is it another type?",
            op.len() - 12
        )
    );

    let mut xcdr2 = op.clone();
    xcdr2[1] = 0x07; // CDR2_LE: not what ROS 2 topics use
    assert_eq!(
        from_cdr::<OperatingPoint>(&xcdr2).map_err(|e| e.to_string()),
        Err("cannot decode gearbox_twin_msgs/msg/OperatingPoint: encapsulation header [00, 07, 00, 00] is not CDR_LE or CDR_BE (XCDR1)".to_string())
    );
    assert!(from_cdr::<OperatingPoint>(&op[..2]).is_err());
}
