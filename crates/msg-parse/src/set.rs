//! [`MsgSet`]: the definitions of a package set, checked to resolve (every field's type
//! defined, no message containing itself), and the rosbag2 `ros2msg` schema text of each.

use crate::{BaseType, MsgDef, MsgParseError};
use std::collections::{BTreeMap, BTreeSet};

/// A set of definitions whose message types all resolve: what the generator works from.
#[derive(Debug, Clone, Default)]
pub struct MsgSet {
    /// By `pkg/Type`.
    pub defs: BTreeMap<String, MsgDef>,
}

impl MsgSet {
    /// Adds a definition; a second definition of the same type is an error.
    pub fn insert(&mut self, def: MsgDef) -> Result<(), MsgParseError> {
        let key = def.type_ref().to_string();
        if let Some(first) = self.defs.get(&key) {
            return Err(MsgParseError::Duplicate {
                type_name: key,
                first: first.file.clone(),
                second: def.file,
            });
        }
        self.defs.insert(key, def);
        Ok(())
    }

    /// Checks that every field's message type is defined and that no message contains itself.
    pub fn resolve(&self) -> Result<(), MsgParseError> {
        for def in self.defs.values() {
            for f in &def.fields {
                if let BaseType::Message(t) = &f.ty.base
                    && !self.defs.contains_key(&t.to_string())
                {
                    return Err(MsgParseError::UnknownType {
                        file: def.file.clone(),
                        line: f.line,
                        field: f.name.clone(),
                        type_name: f.ty_text.clone(),
                        known: self.defs.keys().cloned().collect::<Vec<_>>().join(", "),
                    });
                }
            }
        }
        for def in self.defs.values() {
            let mut path = vec![def.type_ref().to_string()];
            self.check_acyclic(def, &mut path)?;
        }
        Ok(())
    }

    fn check_acyclic(&self, def: &MsgDef, path: &mut Vec<String>) -> Result<(), MsgParseError> {
        for dep in def.dependencies() {
            let key = dep.to_string();
            if path.first() == Some(&key) {
                path.push(key.clone());
                return Err(MsgParseError::Recursive {
                    file: self.defs[&key].file.clone(),
                    type_name: key,
                    path: path.join(" -> "),
                });
            }
            if path.contains(&key) {
                continue; // a cycle not through the root: reported when its own root is checked
            }
            path.push(key.clone());
            self.check_acyclic(&self.defs[&key], path)?;
            path.pop();
        }
        Ok(())
    }

    /// The complete `ros2msg` schema of a message as rosbag2 writes it into MCAP
    /// (`LocalMessageDefinitionSource::get_full_text`): the message's own text, then each
    /// dependency not yet written, depth first and in `pkg/Type` byte order at every level,
    /// each as `\n`, a line of 80 `=`, `MSG: pkg/Type` and its text.
    /// Call after [`MsgSet::resolve`]; an unresolved dependency is left out.
    pub fn schema_text(&self, root: &str) -> String {
        let mut seen = BTreeSet::new();
        let mut out = String::new();
        if let Some(def) = self.defs.get(root) {
            self.append_schema(def, &mut seen, &mut out);
        }
        out
    }

    fn append_schema(&self, def: &MsgDef, seen: &mut BTreeSet<String>, out: &mut String) {
        out.push_str(&def.text);
        for dep in def.dependencies() {
            let key = dep.to_string();
            if let Some(dep_def) = self.defs.get(&key)
                && seen.insert(key.clone())
            {
                out.push('\n');
                out.push_str(&"=".repeat(80));
                out.push_str("\nMSG: ");
                out.push_str(&key);
                out.push('\n');
                self.append_schema(dep_def, seen, out);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse_msg;

    #[test]
    fn a_set_rejects_unknown_types_duplicates_and_recursion() {
        let mut set = MsgSet::default();
        set.insert(parse_msg("p", "A", "msg/A.msg", "B b\n").expect("valid"))
            .expect("new");
        assert_eq!(
            set.resolve().map_err(|e| e.to_string()),
            Err(
                "msg/A.msg:1: field `b` has type `B`, which is not defined (known types: p/A)"
                    .to_string()
            )
        );
        set.insert(parse_msg("p", "B", "msg/B.msg", "p/A[] back\n").expect("valid"))
            .expect("new");
        assert_eq!(
            set.resolve().map_err(|e| e.to_string()),
            Err("msg/A.msg: p/A contains itself through p/A -> p/B -> p/A; ROS messages cannot be recursive".to_string())
        );
        let again = parse_msg("p", "B", "msg/other/B.msg", "").expect("valid");
        assert_eq!(
            set.insert(again).map_err(|e| e.to_string()),
            Err("p/B is defined twice: in msg/B.msg and in msg/other/B.msg".to_string())
        );
    }

    #[test]
    fn schema_text_follows_rosbag2() {
        // rosbag2 LocalMessageDefinitionSource::get_full_text: own text first, then each
        // dependency once, depth first, sorted at each level, after "\n", 80 '=' and "MSG: ".
        let mut set = MsgSet::default();
        for (name, text) in [("Top", "q/Z z\nMid m\nMid[] ms\n"), ("Mid", "q/Z z\n")] {
            set.insert(parse_msg("p", name, "f", text).expect("valid"))
                .expect("new");
        }
        set.insert(parse_msg("q", "Z", "f", "int8 v\n").expect("valid"))
            .expect("new");
        set.resolve().expect("resolves");
        let sep = "=".repeat(80);
        assert_eq!(
            set.schema_text("p/Top"),
            format!(
                "q/Z z\nMid m\nMid[] ms\n\n{sep}\nMSG: p/Mid\nq/Z z\n\n{sep}\nMSG: q/Z\nint8 v\n"
            )
        );
    }
}
