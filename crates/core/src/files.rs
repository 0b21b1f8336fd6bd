//! Bounded reading of the text files a user hands us (issue 20, item 10): configs, errors
//! files, operating profiles, params files, compare thresholds and a bag's metadata.yaml.
//!
//! A file is read through [`read_text`], which stops after its kind's maximum, so a huge or
//! endless file (`/dev/zero`, a FIFO fed forever) fails at once instead of filling memory; and
//! YAML is screened by [`check_yaml_nesting`] before it is parsed, because the parser's time
//! grows with the nesting depth (100 000 `[` took 44.6 s to be refused).

use std::io::Read;
use std::path::Path;

/// Largest config, errors, params, thresholds or metadata.yaml file [bytes]. The biggest of
/// ours is a few kB (a 4-planet config with every error listed is ~6 kB); 1 MiB is 100× that
/// and still parses in milliseconds.
pub const MAX_YAML_FILE_BYTES: u64 = 1 << 20;

/// Largest operating-profile CSV [bytes]. A row is ~30 bytes: 64 MiB is ~2 M rows, an hour at
/// 500 Hz, more than any simulate run can use (its duration is bounded too).
pub const MAX_PROFILE_FILE_BYTES: u64 = 64 << 20;

/// Deepest YAML nesting (flow `[` / `{`, block indentation levels) accepted. Our files nest at
/// most 5 deep; 64 is far beyond any legitimate file and keeps the parser's time negligible.
pub const MAX_YAML_DEPTH: usize = 64;

/// The text of `path`, refused when it holds more than `max` bytes (read stops at `max + 1`,
/// so an endless file costs `max` bytes, not all memory) or is not UTF-8. The error is a
/// sentence without the path (callers name the file and its role).
pub fn read_text(path: &Path, max: u64) -> Result<String, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read it: {e}"))?;
    let mut bytes = Vec::new();
    file.take(max + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read it: {e}"))?;
    if bytes.len() as u64 > max {
        return Err(format!(
            "it is larger than the maximum of {max} bytes for this kind of file"
        ));
    }
    String::from_utf8(bytes).map_err(|e| format!("it is not UTF-8 text: {e}"))
}

/// Refuses YAML text nested deeper than [`MAX_YAML_DEPTH`], counted before parsing: flow
/// brackets `[ {` outside quotes and comments add one level each, and so does each distinct
/// deeper block indentation. Linear in the text's length.
pub fn check_yaml_nesting(text: &str) -> Result<(), String> {
    let too_deep = |line: usize| {
        Err(format!(
            "line {line}: nested deeper than {MAX_YAML_DEPTH} levels (the maximum accepted)"
        ))
    };
    // Block nesting: a stack of the indentations of the enclosing lines.
    let mut indents: Vec<usize> = Vec::new();
    let mut flow = 0usize;
    let mut quote: Option<char> = None;
    for (n, line) in text.lines().enumerate() {
        let trimmed = line.trim_start_matches([' ', '-']);
        if quote.is_none() && flow == 0 && !trimmed.is_empty() && !trimmed.starts_with('#') {
            let indent = line.len() - trimmed.len();
            while indents.last().is_some_and(|&i| i >= indent) {
                indents.pop();
            }
            indents.push(indent);
            if indents.len() > MAX_YAML_DEPTH {
                return too_deep(n + 1);
            }
        }
        let mut prev = ' ';
        for c in line.chars() {
            match quote {
                Some(q) => {
                    if c == q {
                        quote = None;
                    }
                }
                None => match c {
                    '#' if prev.is_whitespace() => break,
                    '"' | '\'' if prev.is_whitespace() || "[{,:".contains(prev) => quote = Some(c),
                    '[' | '{' => {
                        flow += 1;
                        if indents.len() + flow > MAX_YAML_DEPTH {
                            return too_deep(n + 1);
                        }
                    }
                    ']' | '}' => flow = flow.saturating_sub(1),
                    _ => {}
                },
            }
            prev = c;
        }
        // A single-quoted scalar may span lines, a double-quoted one too; keep the state.
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Our own files pass; flow and block nesting beyond the maximum are refused with the
    /// line; brackets inside quotes and comments do not count.
    #[test]
    fn nesting_is_counted_before_parsing() {
        for p in [
            "../../config/oh58-3planet.yaml",
            "../../config/oh58-4planet.yaml",
        ] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(p);
            let text = std::fs::read_to_string(&path).unwrap();
            check_yaml_nesting(&text).unwrap();
        }
        let ok = "a:\n  b: [1, [2, 3]]\n  c: \"[[[[[[\"\n  # [[[[[[[[\n";
        check_yaml_nesting(ok).unwrap();
        let deep = "[".repeat(100_000);
        let e = check_yaml_nesting(&deep).unwrap_err();
        assert!(e.contains("line 1") && e.contains("64"), "{e}");
        let quoted = format!("a: '{}'\n", "[".repeat(1000));
        check_yaml_nesting(&quoted).unwrap();
        let mut block = String::new();
        for i in 0..100 {
            block.push_str(&format!("{}k{i}:\n", " ".repeat(i)));
        }
        let e = check_yaml_nesting(&block).unwrap_err();
        assert!(e.contains("line 65"), "{e}");
        let mut just = String::new();
        for i in 0..MAX_YAML_DEPTH {
            just.push_str(&format!("{}k{i}:\n", " ".repeat(i)));
        }
        check_yaml_nesting(&just).unwrap();
    }

    /// A file over the maximum is refused having read only max + 1 bytes: /dev/zero (endless)
    /// fails at once rather than filling memory.
    #[test]
    fn reads_stop_at_the_maximum() {
        let tmp = tempfile::tempdir().unwrap();
        let f = tmp.path().join("x.yaml");
        std::fs::write(&f, "a: 1\n").unwrap();
        assert_eq!(read_text(&f, 5).unwrap(), "a: 1\n");
        let e = read_text(&f, 4).unwrap_err();
        assert!(e.contains("maximum of 4 bytes"), "{e}");
        #[cfg(unix)]
        {
            let e = read_text(Path::new("/dev/zero"), MAX_YAML_FILE_BYTES).unwrap_err();
            assert!(e.contains("1048576 bytes"), "{e}");
        }
    }
}
