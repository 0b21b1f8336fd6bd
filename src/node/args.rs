//! ROS 2 command-line arguments of `gearbox-twin run`, as rcl parses them (rcl `arguments.c`,
//! design article "ROS Command Line Arguments"):
//!
//! - `--ros-args` opens a set of ROS arguments, which `--` closes (or the end of the command
//!   line); several sets may appear; what lies outside them is the program's own arguments;
//! - `-r` / `--remap [NODE:]FROM:=TO`: `__ns:=/ABSOLUTE/NAMESPACE`, `__node:=NAME` (rcl's older
//!   spelling `__name:=` too), or a topic remapping; an optional `NODE:` prefix applies the rule
//!   to that node only; `rostopic://` / `rosservice://` prefixes restrict it to topics or
//!   services (this node remaps topics only: a service rule changes nothing here);
//! - `-p` / `--param [NODE:]NAME:=VALUE`: the value is YAML, typed as rcl types it
//!   (`rcl_parse_yaml_value`: `50` an integer, `50.0` a double, `true` a boolean, `[1.0, 2.0]`
//!   an array, anything else a string);
//! - `--params-file FILE`: a params YAML file.
//!
//! Parameter files and `-p` values merge as rcl merges them (`crate::node::apply_params`).
//! Remap rules: the first that
//! matches wins (rcl `rcl_remap_*`). A `NODE:` prefix of a `__node` rule is matched against the
//! node's name as given (`--name`), of `__ns` and topic rules against its name after `__node`
//! (rcl_node_init remaps the name first, then the namespace with the new name). Every other ROS flag (`--log-level`, `-e`/`--enclave`,
//! the `--*-logs` switches, `--log-config-file`) is refused with the list of what is accepted,
//! as is a rule with wildcards or substitutions, which rcl does not implement for remapping
//! either.

use std::path::PathBuf;

/// Which names a remap rule applies to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RuleKind {
    /// Topics and services (no prefix).
    Any,
    /// `rostopic://`
    Topic,
    /// `rosservice://`
    Service,
    /// `__node:=` / `__name:=`
    NodeName,
    /// `__ns:=`
    Namespace,
}

/// One `-r` rule.
#[derive(Debug, Clone, PartialEq)]
pub struct Remap {
    /// The `NODE:` prefix, if any.
    pub node: Option<String>,
    pub kind: RuleKind,
    /// The name matched (empty for `__node` / `__ns`).
    pub from: String,
    pub to: String,
}

/// A parameter source, in command-line order.
#[derive(Debug, Clone, PartialEq)]
pub enum ParamSource {
    /// `--params-file FILE`
    File(PathBuf),
    /// `-p [NODE:]NAME:=VALUE`
    Value {
        node: Option<String>,
        name: String,
        value: serde_yaml_ng::Value,
    },
}

/// The parsed ROS arguments.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RosArgs {
    pub remaps: Vec<Remap>,
    pub params: Vec<ParamSource>,
}

const ACCEPTED: &str = "accepted after --ros-args: -r/--remap [NODE:]FROM:=TO (FROM may be \
                        __ns or __node), -p/--param [NODE:]NAME:=VALUE, --params-file FILE, and \
                        -- to end the ROS arguments";

/// Splits `argv` into the program's own arguments and the ROS arguments (the contents of every
/// `--ros-args ... [--]` set, without the delimiters).
pub fn split(argv: &[String]) -> (Vec<String>, Vec<String>) {
    let (mut own, mut ros) = (Vec::new(), Vec::new());
    let mut in_ros = false;
    for a in argv {
        match (in_ros, a.as_str()) {
            (false, "--ros-args") => in_ros = true,
            (true, "--ros-args") => {}
            (true, "--") => in_ros = false,
            (true, _) => ros.push(a.clone()),
            (false, _) => own.push(a.clone()),
        }
    }
    (own, ros)
}

/// Whether `t` is a ROS name token: ASCII letters, digits and `_`, not starting with a digit.
fn is_token(t: &str) -> bool {
    t.chars().next().is_some_and(|c| !c.is_ascii_digit())
        && t.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Checks a topic name of a rule: absolute (`/a/b`), relative (`a/b`) or private (`~`,
/// `~/a`), tokens separated by single `/`.
fn check_name(name: &str, arg: &str, side: &str) -> Result<(), String> {
    let bad = |why: String| {
        Err(format!(
            "-r {arg}: {side} `{name}` {why}; valid are ROS names: tokens of ASCII letters, \
             digits and `_` not starting with a digit, separated by `/`, absolute (`/a/b`), \
             relative (`a/b`) or private (`~/a`)"
        ))
    };
    if name.contains('*') || name.contains('{') {
        return bad(
            "has a wildcard or substitution, which rcl does not implement for remapping".into(),
        );
    }
    let body = if name == "~" {
        return Ok(());
    } else if let Some(rest) = name.strip_prefix("~/") {
        rest
    } else {
        name.strip_prefix('/').unwrap_or(name)
    };
    if body.is_empty() {
        return bad("is empty".into());
    }
    match body.split('/').find(|t| !is_token(t)) {
        Some(t) => bad(format!("has the token `{t}`")),
        None => Ok(()),
    }
}

/// `[NODE:]REST` where `NODE` is a node name token; `REST` contains `:=`.
fn node_prefix(rule: &str) -> (Option<&str>, &str) {
    let assign = rule.find(":=").unwrap_or(rule.len());
    // A `:` before `:=` that is not part of a `://` scheme prefix.
    match rule[..assign].find(':') {
        Some(i) if !rule[i..].starts_with("://") => (Some(&rule[..i]), &rule[i + 1..]),
        _ => (None, rule),
    }
}

fn parse_remap(arg: &str) -> Result<Remap, String> {
    let form = "valid forms: [NODE:]FROM:=TO, __ns:=/NAMESPACE, __node:=NAME";
    let (node, rest) = node_prefix(arg);
    if let Some(n) = node
        && !is_token(n)
    {
        return Err(format!(
            "-r {arg}: node name `{n}` before `:` is not a ROS name token (ASCII letters, \
             digits and `_`, not starting with a digit); {form}"
        ));
    }
    let Some((from, to)) = rest.split_once(":=") else {
        return Err(format!("-r {arg}: no `:=`; {form}"));
    };
    if to.is_empty() {
        return Err(format!("-r {arg}: nothing after `:=`; {form}"));
    }
    let node = node.map(String::from);
    let (kind, from) = match from {
        "__ns" => {
            let ok = to.starts_with('/') && (to == "/" || to[1..].split('/').all(is_token));
            if !ok {
                return Err(format!(
                    "-r {arg}: `{to}` is not an absolute namespace; valid is `/` or `/` followed \
                     by tokens of ASCII letters, digits and `_` not starting with a digit, \
                     separated by `/` (e.g. __ns:=/plant1)"
                ));
            }
            (RuleKind::Namespace, "")
        }
        "__node" | "__name" => {
            if !is_token(to) {
                return Err(format!(
                    "-r {arg}: `{to}` is not a node name; valid is one token of ASCII letters, \
                     digits and `_` not starting with a digit (e.g. __node:=twin_b)"
                ));
            }
            (RuleKind::NodeName, "")
        }
        f => {
            let (kind, f) = if let Some(f) = f.strip_prefix("rostopic://") {
                (RuleKind::Topic, f)
            } else if let Some(f) = f.strip_prefix("rosservice://") {
                (RuleKind::Service, f)
            } else {
                (RuleKind::Any, f)
            };
            if f.starts_with("__") {
                return Err(format!(
                    "-r {arg}: `{f}` is not a rule rcl knows; {form} (__ns and __node only)"
                ));
            }
            check_name(f, arg, "FROM")?;
            check_name(to, arg, "TO")?;
            (kind, f)
        }
    };
    Ok(Remap {
        node,
        kind,
        from: from.to_string(),
        to: to.to_string(),
    })
}

fn parse_param(arg: &str) -> Result<ParamSource, String> {
    let form = "valid form: [NODE:]NAME:=VALUE, VALUE in YAML (e.g. -p publish_rate:=50.0)";
    let (node, rest) = node_prefix(arg);
    if let Some(n) = node
        && !is_token(n)
    {
        return Err(format!(
            "-p {arg}: node name `{n}` before `:` is not a ROS name token; {form}"
        ));
    }
    let Some((name, value)) = rest.split_once(":=") else {
        return Err(format!("-p {arg}: no `:=`; {form}"));
    };
    if name.is_empty() || !name.split('.').all(is_token) {
        return Err(format!(
            "-p {arg}: `{name}` is not a parameter name (tokens of ASCII letters, digits and \
             `_` separated by `.`); {form}"
        ));
    }
    let value: serde_yaml_ng::Value = serde_yaml_ng::from_str(value)
        .map_err(|e| format!("-p {arg}: the value is not YAML ({e}); {form}"))?;
    if value.is_null() || value.is_mapping() || matches!(value, serde_yaml_ng::Value::Tagged(_)) {
        return Err(format!(
            "-p {arg}: the value must be a YAML scalar or sequence (as rcl takes it), not \
             {}; {form}",
            if value.is_null() {
                "empty"
            } else {
                "a mapping"
            }
        ));
    }
    Ok(ParamSource::Value {
        node: node.map(String::from),
        name: name.to_string(),
        value,
    })
}

/// Parses the ROS arguments (what [`split`] returned as such).
pub fn parse(ros: &[String]) -> Result<RosArgs, String> {
    let mut out = RosArgs::default();
    let mut it = ros.iter();
    while let Some(flag) = it.next() {
        let mut value = |what: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{flag}: {what} must follow it; {ACCEPTED}"))
        };
        match flag.as_str() {
            "-r" | "--remap" => out.remaps.push(parse_remap(&value("a rule FROM:=TO")?)?),
            "-p" | "--param" => out.params.push(parse_param(&value("NAME:=VALUE")?)?),
            "--params-file" => out.params.push(ParamSource::File(value("a file")?.into())),
            "--log-level"
            | "--log-config-file"
            | "-e"
            | "--enclave"
            | "--enable-rosout-logs"
            | "--disable-rosout-logs"
            | "--enable-stdout-logs"
            | "--disable-stdout-logs"
            | "--enable-external-lib-logs"
            | "--disable-external-lib-logs"
            | "--log-file-name" => {
                return Err(format!(
                    "{flag}: not supported by gearbox-twin (it logs every level to /rosout and \
                     stderr, without security enclaves); {ACCEPTED}"
                ));
            }
            other => {
                return Err(format!(
                    "`{other}`: not a ROS argument this node knows; {ACCEPTED}"
                ));
            }
        }
    }
    Ok(out)
}

/// `name` expanded as rcl expands a topic name (`rcl_expand_topic_name`): absolute stays,
/// `~` is the node's fully qualified name, relative is under the namespace.
pub fn expand(name: &str, node: &str, namespace: &str) -> String {
    let ns = namespace.trim_end_matches('/');
    if name.starts_with('/') {
        name.to_string()
    } else if name == "~" {
        format!("{ns}/{node}")
    } else if let Some(rest) = name.strip_prefix("~/") {
        format!("{ns}/{node}/{rest}")
    } else {
        format!("{ns}/{name}")
    }
}

impl RosArgs {
    /// The node name after the first `__node` rule for `name` (the name as given).
    pub fn node_name(&self, name: &str) -> String {
        self.first(RuleKind::NodeName, name)
            .map(|r| r.to.clone())
            .unwrap_or_else(|| name.to_string())
    }

    /// The namespace after the first `__ns` rule for the node `name` (after `__node`).
    pub fn namespace(&self, name: &str, namespace: &str) -> String {
        self.first(RuleKind::Namespace, name)
            .map(|r| r.to.clone())
            .unwrap_or_else(|| namespace.to_string())
    }

    fn first(&self, kind: RuleKind, node: &str) -> Option<&Remap> {
        self.remaps
            .iter()
            .find(|r| r.kind == kind && r.node.as_deref().is_none_or(|n| n == node))
    }

    /// The absolute name of topic `name` of node `node` (its final name) in `namespace`:
    /// expanded, then replaced by the first topic rule whose expanded FROM equals it.
    pub fn topic(&self, name: &str, node: &str, namespace: &str) -> String {
        let full = expand(name, node, namespace);
        self.remaps
            .iter()
            .filter(|r| matches!(r.kind, RuleKind::Any | RuleKind::Topic))
            .filter(|r| r.node.as_deref().is_none_or(|n| n == node))
            .find(|r| expand(&r.from, node, namespace) == full)
            .map(|r| expand(&r.to, node, namespace))
            .unwrap_or(full)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(s: &[&str]) -> Vec<String> {
        s.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn ros_args_sets_are_split_out_as_rcl_delimits_them() {
        // The design article: `--ros-args ... -- [user args] --ros-args ...`; a trailing
        // `--ros-args` alone, or `--ros-args --`, is valid.
        let (own, ros) = split(&v(&[
            "run",
            "--demo",
            "--ros-args",
            "-r",
            "__ns:=/a",
            "--",
            "--name",
            "x",
            "--ros-args",
            "-p",
            "p:=1",
        ]));
        assert_eq!(own, v(&["run", "--demo", "--name", "x"]));
        assert_eq!(ros, v(&["-r", "__ns:=/a", "-p", "p:=1"]));
        assert_eq!(split(&v(&["run", "--ros-args"])), (v(&["run"]), vec![]));
        assert_eq!(
            split(&v(&["run", "--ros-args", "--"])),
            (v(&["run"]), vec![])
        );
    }

    #[test]
    fn rules_and_values_parse_as_rcl_reads_them() {
        let a = parse(&v(&[
            "-r",
            "__ns:=/plant1",
            "--remap",
            "__node:=twin_b",
            "-r",
            "operating_point:=op",
            "-r",
            "twin_b:/diagnostics:=/plant1/diagnostics",
            "-r",
            "rostopic://a:=b",
            "-p",
            "publish_rate:=50",
            "--param",
            "gearbox_twin:max_lag:=0.2",
            "--params-file",
            "f.yaml",
            "-p",
            "residuals.threshold:=0.5",
            "-p",
            "errors.planet_tangential:=[1.0e-5, 0.0]",
            "-p",
            "use_sim_time:=true",
            "-p",
            "hardware_id:=gearbox 7",
        ]))
        .unwrap();
        assert_eq!(a.remaps.len(), 5);
        assert_eq!(a.remaps[0].kind, RuleKind::Namespace);
        assert_eq!(a.remaps[1].kind, RuleKind::NodeName);
        assert_eq!(a.remaps[3].node.as_deref(), Some("twin_b"));
        assert_eq!(a.remaps[3].from, "/diagnostics");
        assert_eq!(a.remaps[4].kind, RuleKind::Topic);
        use serde_yaml_ng::Value as Y;
        let values: Vec<(Option<String>, String, Y)> = a
            .params
            .iter()
            .filter_map(|p| match p {
                ParamSource::Value { node, name, value } => {
                    Some((node.clone(), name.clone(), value.clone()))
                }
                ParamSource::File(_) => None,
            })
            .collect();
        // YAML typing: 50 an integer, 0.2 a double, true a boolean, a sequence, a string.
        assert_eq!(values[0].2, Y::from(50));
        assert_eq!(
            values[1],
            (Some("gearbox_twin".into()), "max_lag".into(), Y::from(0.2))
        );
        assert_eq!(values[2].1, "residuals.threshold");
        assert!(values[3].2.is_sequence());
        assert_eq!(values[4].2, Y::Bool(true));
        assert_eq!(values[5].2, Y::String("gearbox 7".into()));
        assert_eq!(a.params[2], ParamSource::File("f.yaml".into()));
    }

    #[test]
    fn bad_rules_name_the_argument_and_the_valid_form() {
        let e = |args: &[&str]| parse(&v(args)).unwrap_err();
        let m = e(&["-r", "foo"]);
        assert!(m.contains("-r foo") && m.contains("FROM:=TO"), "{m}");
        let m = e(&["-r", "__ns:=plant1"]);
        assert!(
            m.contains("not an absolute namespace") && m.contains("__ns:=/plant1"),
            "{m}"
        );
        let m = e(&["-r", "__node:=a/b"]);
        assert!(m.contains("not a node name"), "{m}");
        let m = e(&["-r", "/**/x:=y"]);
        assert!(m.contains("wildcard"), "{m}");
        let m = e(&["-r", "1abc:=y"]);
        assert!(m.contains("token `1abc`"), "{m}");
        let m = e(&["-r"]);
        assert!(m.contains("-r: a rule FROM:=TO must follow it"), "{m}");
        let m = e(&["-p", "rate=5"]);
        assert!(m.contains("-p rate=5") && m.contains("NAME:=VALUE"), "{m}");
        let m = e(&["-p", "rate:="]);
        assert!(m.contains("scalar or sequence"), "{m}");
        let m = e(&["-p", "rate:={a: 1}"]);
        assert!(m.contains("not a mapping"), "{m}");
        let m = e(&["--log-level", "debug"]);
        assert!(
            m.contains("--log-level: not supported") && m.contains("-r/--remap"),
            "{m}"
        );
        let m = e(&["--frobnicate"]);
        assert!(
            m.contains("`--frobnicate`") && m.contains("--params-file FILE"),
            "{m}"
        );
    }

    #[test]
    fn remapping_follows_rcl() {
        let a = parse(&v(&[
            "-r",
            "other:__node:=nope",
            "-r",
            "__node:=twin_b",
            "-r",
            "__node:=twin_c",
            "-r",
            "__ns:=/plant1",
            "-r",
            "operating_point:=measured/op",
            "-r",
            "nope:status:=x",
            "-r",
            "twin_b:~/private:=/abs",
            "-r",
            "rosservice://status:=y",
            "-r",
            "/diagnostics:=/plant1/diagnostics",
        ]))
        .unwrap();
        // Name rules: the first that applies to the node as named wins; another node's is
        // skipped.
        assert_eq!(a.node_name("gearbox_twin"), "twin_b");
        assert_eq!(a.node_name("other"), "nope");
        assert_eq!(a.namespace("gearbox_twin", "/"), "/plant1");
        let t = |name: &str| a.topic(name, "twin_b", "/plant1");
        // Relative FROM and TO expand under the namespace.
        assert_eq!(t("operating_point"), "/plant1/measured/op");
        assert_eq!(t("/plant1/operating_point"), "/plant1/measured/op");
        // A rule for another node, or for services only, changes nothing.
        assert_eq!(t("status"), "/plant1/status");
        // `~` is the node's fully qualified name; absolute names are remapped too.
        assert_eq!(t("~/private"), "/abs");
        assert_eq!(t("/diagnostics"), "/plant1/diagnostics");
        assert_eq!(t("bearing_loads"), "/plant1/bearing_loads");
        assert_eq!(expand("x", "n", "/"), "/x");
        assert_eq!(expand("~", "n", "/"), "/n");
    }
}
