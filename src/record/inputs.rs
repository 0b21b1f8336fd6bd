//! Where a bag keeps a twin's inputs: the namespace of its operating_point topic, found by
//! suffix and type (replay, measure and identify all start here).

use super::recorder::topics;
use crate::bag::BagReader;
use crate::msgs::{self, RosMessage};
use std::path::PathBuf;

/// Why a bag's input topics could not be found.
#[derive(Debug, thiserror::Error)]
pub enum InputTopicsError {
    #[error(
        "{bag}: no {type_name} topic named `<namespace>/operating_point`; topics found: {found}"
    )]
    NoInputs {
        bag: PathBuf,
        type_name: &'static str,
        found: String,
    },
    #[error(
        "{bag}: operating_point topics under several namespaces ({found}); choose one with --namespace"
    )]
    AmbiguousNamespace { bag: PathBuf, found: String },
    #[error("{bag}: topic `{topic}` is {found}, not {expected}")]
    WrongType {
        bag: PathBuf,
        topic: String,
        found: String,
        expected: &'static str,
    },
}

/// The input topics of a twin in `bag`: its namespace (`/` or `/plant1`). With `namespace`
/// given, it must have an operating_point topic of our type.
pub fn input_namespace(
    bag: &BagReader,
    namespace: Option<&str>,
) -> Result<String, InputTopicsError> {
    let suffix = format!("/{}", topics::OPERATING_POINT);
    let mut found = Vec::new();
    for t in bag.topics() {
        let Some(ns) = t.info.name.strip_suffix(&suffix) else {
            continue;
        };
        let ns = if ns.is_empty() { "/" } else { ns };
        if let Some(want) = namespace
            && ns != normalised(want)
        {
            continue;
        }
        if !t.info.is::<msgs::OperatingPoint>() {
            return Err(InputTopicsError::WrongType {
                bag: bag.path().to_path_buf(),
                topic: t.info.name.clone(),
                found: format!("{} ({:?})", t.info.type_name, t.info.check),
                expected: msgs::OperatingPoint::INFO.ros_name,
            });
        }
        found.push(ns.to_string());
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => Err(InputTopicsError::NoInputs {
            bag: bag.path().to_path_buf(),
            type_name: msgs::OperatingPoint::INFO.ros_name,
            found: bag
                .topics()
                .iter()
                .map(|t| format!("{} [{}]", t.info.name, t.info.type_name))
                .collect::<Vec<_>>()
                .join(", "),
        }),
        _ => Err(InputTopicsError::AmbiguousNamespace {
            bag: bag.path().to_path_buf(),
            found: found.join(", "),
        }),
    }
}

/// `/plant1/` → `/plant1`, `` → `/`.
fn normalised(namespace: &str) -> &str {
    match namespace.trim_end_matches('/') {
        "" => "/",
        ns => ns,
    }
}
