//! The ROS 2 params YAML file (`/**: ros__parameters:` or `<node name>: ros__parameters:`):
//! its node sections, selected as rcl selects them ([`node_key_matches`]), and its values.

use super::{ParamError, ParamValue};

/// A params file's sections, in file order: each node-name key with its parameters (nested
/// names joined with `.`), as rcl_yaml_param_parser files them.
pub type Sections = Vec<(String, Vec<(String, serde_yaml_ng::Value)>)>;

/// Reads the params file at `path` into [`Sections`]; an error when no section selects the node
/// `node_name` in `namespace` ([`node_key_matches`]) or the file is not a params file.
pub fn read_params_file(
    path: &std::path::Path,
    node_name: &str,
    namespace: &str,
) -> Result<Sections, ParamError> {
    let shown = path.display().to_string();
    let text = read_file_text(path, &shown)?;
    Ok(parse_sections(&text, &shown, node_name, namespace)?
        .into_iter()
        .map(|section| {
            let mut flat = Vec::new();
            flatten("", &section.params, &mut flat);
            (section.key, flat)
        })
        .collect())
}

/// The text of the params file at `path` (shown as `shown`), within the size cap.
pub(super) fn read_file_text(path: &std::path::Path, shown: &str) -> Result<String, ParamError> {
    gearbox_core::files::read_text(path, gearbox_core::files::MAX_YAML_FILE_BYTES).map_err(
        |message| ParamError::File {
            path: shown.into(),
            message,
        },
    )
}

/// One node section of a params file.
pub(super) struct Section {
    /// The node-name key (nested keys joined with `/`).
    pub key: String,
    /// Its `ros__parameters`.
    pub params: serde_yaml_ng::Value,
    /// Whether the key selects this node ([`node_key_matches`]).
    pub ours: bool,
}

/// The node sections of the params file text `text` (shown as `path`), in file order; an
/// error when the text is not a params file, a key is not a valid node-name key, or no
/// section selects the node `node_name` in `namespace`.
pub(super) fn parse_sections(
    text: &str,
    path: &str,
    node_name: &str,
    namespace: &str,
) -> Result<Vec<Section>, ParamError> {
    let file_err = |message: String| ParamError::File {
        path: path.into(),
        message,
    };
    gearbox_core::files::check_yaml_nesting(text).map_err(file_err)?;
    let doc: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(text).map_err(|e| file_err(e.to_string()))?;
    let mut found = Vec::new();
    node_sections("", &doc, &mut found).map_err(file_err)?;
    let fqn = fully_qualified(namespace, node_name);
    let mut sections = Vec::new();
    for (key, params) in found {
        let ours = node_key_matches(&key, &fqn).map_err(file_err)?;
        sections.push(Section {
            key,
            params: params.clone(),
            ours,
        });
    }
    if !sections.iter().any(|s| s.ours) {
        return Err(file_err(no_section(node_name, namespace)));
    }
    Ok(sections)
}

fn no_section(node_name: &str, namespace: &str) -> String {
    let fqn = fully_qualified(namespace, node_name);
    format!(
        "no section for node `{fqn}`: expected a key that matches it as rcl matches node names \
         (`/**`, `/**/{node_name}`, `{ns}/*` or `{fqn}`; a bare `{node_name}` matches only in \
         the root namespace) with `ros__parameters`",
        ns = namespace.trim_end_matches('/'),
    )
}

/// The fully qualified name of node `name` in `namespace` (`/` or `/a/b`).
pub fn fully_qualified(namespace: &str, name: &str) -> String {
    format!("{}/{name}", namespace.trim_end_matches('/'))
}

/// The node sections of a params file: every `ros__parameters` mapping with the node-name
/// key above it, nested keys joined with `/` as rcl_yaml_param_parser joins a namespace and a
/// node name (`/plant7: {gearbox_twin: {ros__parameters: ...}}` is `/plant7/gearbox_twin`).
fn node_sections<'a>(
    prefix: &str,
    v: &'a serde_yaml_ng::Value,
    out: &mut Vec<(String, &'a serde_yaml_ng::Value)>,
) -> Result<(), String> {
    let map = v.as_mapping().ok_or_else(|| {
        if prefix.is_empty() {
            "expected a mapping of node names".to_string()
        } else {
            format!("section `{prefix}` has no `ros__parameters`")
        }
    })?;
    for (key, child) in map {
        let key = key
            .as_str()
            .ok_or_else(|| format!("a node-name key under `{prefix}` is not a string: {key:?}"))?;
        if key == "ros__parameters" {
            if prefix.is_empty() {
                return Err(
                    "`ros__parameters` at the top level: put it under a node name \
                            (e.g. `/**:`)"
                        .into(),
                );
            }
            out.push((prefix.to_string(), child));
            continue;
        }
        let name = if prefix.is_empty() {
            key.to_string()
        } else {
            format!(
                "{}/{}",
                prefix.trim_end_matches('/'),
                key.trim_start_matches('/')
            )
        };
        node_sections(&name, child, out)?;
    }
    Ok(())
}

/// Whether the node-name key `key` of a params file (or of a `-p node:name:=value` override)
/// selects the node `fqn` (fully qualified, e.g. `/plant7/gearbox_twin`), as rclcpp and rclpy
/// select it (rclcpp `parameter_map_from`, rclpy `_rclpy.cpp`, both on rcl's parsed file):
///
/// > Make sure there is a leading slash on the fully qualified node name
/// > Update the regular expression ["/*" -> "(/\\w+)" and "/**" -> "(/\\w+)*"]
///
/// and the key's expression must match the whole name (`std::regex_match`). So `/**` matches
/// every node, `/**/gearbox_twin` a `gearbox_twin` in any namespace (the root one too),
/// `/plant7/*` any node directly in `/plant7`, and a bare `gearbox_twin` becomes
/// `/gearbox_twin`: only the node in the root namespace. ROS 2's documentation ("Passing ROS
/// arguments to nodes via the command-line", parameters from YAML files): "`*` matches a
/// single token delimited by slashes (`/`)", "`**` matches zero or more tokens delimited by
/// slashes", "Partial matches are not allowed (e.g. `foo*`)": such a key is an error here.
pub fn node_key_matches(key: &str, fqn: &str) -> Result<bool, String> {
    #[derive(Clone, Copy)]
    enum Tok<'a> {
        One,
        Any,
        Name(&'a str),
    }
    let body = key.strip_prefix('/').unwrap_or(key);
    let mut pattern = Vec::new();
    for token in body.split('/') {
        pattern.push(match token {
            "*" => Tok::One,
            "**" => Tok::Any,
            "" => {
                return Err(format!(
                    "node-name key `{key}`: empty token (`//` or a trailing `/`); valid are \
                     `/`-separated tokens, each a name, `*` (one token) or `**` (any number)"
                ));
            }
            t if t.contains('*') => {
                return Err(format!(
                    "node-name key `{key}`: token `{t}` is a partial wildcard; valid are \
                     whole-token wildcards, `*` (one token) or `**` (any number), as in \
                     `/**/gearbox_twin` or `/plant7/*`"
                ));
            }
            t => Tok::Name(t),
        });
    }
    let name: Vec<&str> = fqn.trim_start_matches('/').split('/').collect();
    fn matches(p: &[Tok<'_>], n: &[&str]) -> bool {
        match p.split_first() {
            None => n.is_empty(),
            Some((Tok::Any, rest)) => (0..=n.len()).any(|k| matches(rest, &n[k..])),
            Some((Tok::One, rest)) => !n.is_empty() && matches(rest, &n[1..]),
            Some((Tok::Name(t), rest)) => n.first() == Some(t) && matches(rest, &n[1..]),
        }
    }
    Ok(matches(&pattern, &name))
}

/// `use_sim_time` from a params file, if given (ros2-client owns that parameter).
pub fn yaml_use_sim_time(text: &str) -> Option<bool> {
    let doc: serde_yaml_ng::Value = serde_yaml_ng::from_str(text).ok()?;
    doc.as_mapping()?.iter().find_map(|(_, section)| {
        section
            .get("ros__parameters")?
            .get("use_sim_time")?
            .as_bool()
    })
}

pub(super) fn flatten(
    prefix: &str,
    v: &serde_yaml_ng::Value,
    out: &mut Vec<(String, serde_yaml_ng::Value)>,
) {
    match v.as_mapping() {
        Some(m) => {
            for (k, child) in m {
                let k = k.as_str().unwrap_or_default();
                let name = if prefix.is_empty() {
                    k.to_string()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&name, child, out);
            }
        }
        None => out.push((prefix.to_string(), v.clone())),
    }
}

pub(super) fn yaml_value(v: &serde_yaml_ng::Value) -> Option<ParamValue> {
    use serde_yaml_ng::Value as Y;
    Some(match v {
        Y::Number(n) if n.is_i64() => ParamValue::Integer(n.as_i64()?),
        Y::Number(n) => ParamValue::Double(n.as_f64()?),
        Y::String(s) => ParamValue::String(s.clone()),
        Y::Bool(b) => ParamValue::Bool(*b),
        Y::Sequence(items) => ParamValue::DoubleArray(
            items
                .iter()
                .map(|x| x.as_f64())
                .collect::<Option<Vec<f64>>>()?,
        ),
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::ParamSet;
    use gearbox_core::config::GearboxConfig;

    fn set() -> ParamSet {
        ParamSet::new(&GearboxConfig::default_preset(), 4, 27, 99)
    }

    /// Issue 20, item 5: `use_sim_time` of a wrong type (`1`, `"yes please"`, `"true"` as a
    /// string) in a params file is refused naming it and what is valid, as every other wrongly
    /// typed parameter is, instead of being taken as false; a boolean is returned, and another
    /// node's section is not ours to read. Also: a params file over the size cap is refused.
    #[test]
    fn params_file_use_sim_time_must_be_a_boolean() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("p.yaml");
        let run = |body: &str| {
            std::fs::write(&file, body).unwrap();
            set().apply_file(&file, "gearbox_twin", "/")
        };
        for bad in ["1", "\"yes please\"", "\"true\"", "[true]"] {
            let e = run(&format!(
                "/**:\n  ros__parameters:\n    use_sim_time: {bad}\n"
            ))
            .unwrap_err()
            .to_string();
            assert!(
                e.starts_with("parameter `use_sim_time` has type Bool; got")
                    && e.contains("valid: true or false"),
                "{bad}: {e}"
            );
        }
        for (text, want) in [("true", Some(true)), ("false", Some(false))] {
            let got = run(&format!(
                "/**:\n  ros__parameters:\n    use_sim_time: {text}\n"
            ));
            assert_eq!(got.unwrap(), want, "{text}");
        }
        let other = "/**:\n  ros__parameters:\n    publish_rate: 50\nother:\n  ros__parameters:\n    use_sim_time: true\n";
        assert_eq!(run(other).unwrap(), None);
        let huge = format!(
            "/**:\n  ros__parameters:\n    x: \"{}\"\n",
            "a".repeat(2 << 20)
        );
        let e = run(&huge).unwrap_err().to_string();
        assert!(
            e.contains("larger than the maximum of 1048576 bytes"),
            "{e}"
        );
        let deep = format!("/**:\n  ros__parameters:\n    x: {}\n", "[".repeat(100_000));
        let e = run(&deep).unwrap_err().to_string();
        assert!(e.contains("nested deeper than 64"), "{e}");
    }

    /// rclcpp's `parameter_map_from` (and rclpy's `_rclpy.cpp`): "Make sure there is a leading
    /// slash on the fully qualified node name", then `"/*" -> "(/\\w+)"` and `"/**" ->
    /// "(/\\w+)*"`, matched against the whole name. ROS 2's documentation: "`*` matches a
    /// single token delimited by slashes (`/`)", "`**` matches zero or more tokens delimited by
    /// slashes", "Partial matches are not allowed (e.g. `foo*`)".
    #[test]
    fn node_keys_match_as_rcl_matches_them() {
        let m = |key: &str, fqn: &str| node_key_matches(key, fqn).unwrap();
        // `/**`: zero or more tokens, then nothing: every node.
        for fqn in ["/gearbox_twin", "/plant7/gearbox_twin", "/a/b/c/other"] {
            assert!(m("/**", fqn), "{fqn}");
        }
        // `/**/gearbox_twin`: the node of that name in any namespace, the root one too.
        assert!(m("/**/gearbox_twin", "/gearbox_twin"));
        assert!(m("/**/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(m("/**/gearbox_twin", "/site/plant7/gearbox_twin"));
        assert!(!m("/**/gearbox_twin", "/plant7/twin_b"));
        assert!(!m("/**/gearbox_twin", "/gearbox_twin_2"));
        // `/plant7/*`: one token under /plant7, not deeper, not elsewhere.
        assert!(m("/plant7/*", "/plant7/gearbox_twin"));
        assert!(m("/plant7/*", "/plant7/twin_b"));
        assert!(!m("/plant7/*", "/plant7/sub/gearbox_twin"));
        assert!(!m("/plant7/*", "/plant8/gearbox_twin"));
        assert!(!m("/plant7/*", "/gearbox_twin"));
        // `/plant7/**`: any depth under /plant7 ("(/\w+)*" after /plant7 may be empty, so
        // regex_match also takes a node named plant7 in the root namespace).
        assert!(m("/plant7/**", "/plant7/sub/gearbox_twin"));
        assert!(m("/plant7/**", "/plant7"));
        // `/*/gearbox_twin`: exactly one namespace token.
        assert!(m("/*/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(!m("/*/gearbox_twin", "/gearbox_twin"));
        // Exact names.
        assert!(m("/plant7/gearbox_twin", "/plant7/gearbox_twin"));
        assert!(!m("/plant7/gearbox_twin", "/plant8/gearbox_twin"));
        // A bare name gets the leading slash: only the node in the root namespace.
        assert!(m("gearbox_twin", "/gearbox_twin"));
        assert!(!m("gearbox_twin", "/plant7/gearbox_twin"));
        // A key without the leading slash is the same key.
        assert!(m("plant7/gearbox_twin", "/plant7/gearbox_twin"));
        // Partial wildcards and empty tokens are refused, naming the key and the valid forms.
        let e = node_key_matches("/plant*/gearbox_twin", "/plant7/gearbox_twin").unwrap_err();
        assert!(
            e.contains("`/plant*/gearbox_twin`") && e.contains("`*` (one token)"),
            "{e}"
        );
        let e = node_key_matches("/plant7//gearbox_twin", "/plant7/gearbox_twin").unwrap_err();
        assert!(e.contains("empty token"), "{e}");
    }

    #[test]
    fn params_file_sections_select_nodes_as_rcl_does() {
        let text = "\
/**:
  ros__parameters:
    publish_rate: 20
/**/gearbox_twin:
  ros__parameters:
    input_timeout: 2.0
/plant7/*:
  ros__parameters:
    max_lag: 0.5
/plant7:
  gearbox_twin:
    ros__parameters:
      settle_time: 0.25
gearbox_twin:
  ros__parameters:
    publish_rate: 40
/plant8/gearbox_twin:
  ros__parameters:
    publish_rate: 80
";
        let names = |ns: &str, name: &str| set().apply_yaml(text, "p.yaml", name, ns).unwrap();
        // In /plant7: `/**`, `/**/gearbox_twin`, `/plant7/*` and the nested
        // `/plant7: gearbox_twin:`; not the bare `gearbox_twin:` (root only), not /plant8's.
        let mut p = set();
        let got = p
            .apply_yaml(text, "p.yaml", "gearbox_twin", "/plant7")
            .unwrap();
        assert_eq!(
            got,
            vec!["publish_rate", "input_timeout", "max_lag", "settle_time"]
        );
        assert_eq!(p.settings.publish_rate, 20.0);
        assert_eq!(p.settings.input_timeout, 2.0);
        assert_eq!(p.settings.max_lag, 0.5);
        assert_eq!(p.settings.settle_time, 0.25);
        // In the root namespace: the bare key matches and, later in the file, wins.
        let mut p = set();
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(p.settings.publish_rate, 40.0);
        assert_eq!(p.settings.input_timeout, 2.0);
        assert_eq!(p.settings.max_lag, set().settings.max_lag);
        // Another node in /plant7: `/**` and `/plant7/*` only.
        assert_eq!(names("/plant7", "twin_b"), vec!["publish_rate", "max_lag"]);
        // /plant8/gearbox_twin: `/**`, `/**/gearbox_twin`, its own.
        let mut p = set();
        p.apply_yaml(text, "p.yaml", "gearbox_twin", "/plant8")
            .unwrap();
        assert_eq!(p.settings.publish_rate, 80.0);
        // No section for a node: the error names the node and the forms that would match.
        let e = set()
            .apply_yaml(
                "gearbox_twin:\n  ros__parameters: {}\n",
                "p.yaml",
                "gearbox_twin",
                "/plant7",
            )
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("/plant7/gearbox_twin") && e.contains("only in the root namespace"),
            "{e}"
        );
    }

    #[test]
    fn params_file_in_ros2_format() {
        let text = "\
/**:
  ros__parameters:
    publish_rate: 50
    use_sim_time: true
    residuals:
      threshold: 0.2
gearbox_twin:
  ros__parameters:
    errors:
      planet_tangential: [25.0e-6, 0.0]
other_node:
  ros__parameters:
    publish_rate: 7.0
";
        let mut p = set();
        let names = p.apply_yaml(text, "p.yaml", "gearbox_twin", "/").unwrap();
        assert_eq!(
            names,
            vec![
                "publish_rate",
                "residuals.threshold",
                "errors.planet_tangential"
            ]
        );
        assert_eq!(p.settings.publish_rate, 50.0);
        assert_eq!(p.settings.residuals.threshold, 0.2);
        assert_eq!(p.errors.planet_tangential, vec![25e-6, 0.0]);
        assert_eq!(yaml_use_sim_time(text), Some(true));
        let bad = "/**:\n  ros__parameters:\n    max_lag: -1.0\n";
        assert_eq!(
            p.apply_yaml(bad, "p.yaml", "gearbox_twin", "/")
                .unwrap_err()
                .to_string(),
            "parameter `max_lag` = -1: valid range is 0 <= value <= 10 s"
        );
        assert!(
            p.apply_yaml("x:\n  ros__parameters: {}\n", "p.yaml", "gearbox_twin", "/")
                .is_err()
        );
    }
}
