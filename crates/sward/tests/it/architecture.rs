//! The library's modules form layers: no two use each other, and `base`
//! uses nothing but the error type. Read from the `crate::` paths of the
//! sources (comments aside), so a cycle that comes back fails here.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module -> modules it names, with one place each names it.
fn module_uses() -> BTreeMap<String, BTreeMap<String, String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut uses: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let rel = path.strip_prefix(&src).unwrap();
            let top = rel.components().next().unwrap().as_os_str().to_string_lossy();
            let top = top.trim_end_matches(".rs").to_string();
            if top == "lib" || top == "error" {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            for (n, line) in text.lines().enumerate() {
                if line.trim_start().starts_with("//") {
                    continue;
                }
                for (i, _) in line.match_indices("crate::") {
                    let name: String = line[i + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                        .collect();
                    if !name.is_empty() && name != top && name != "error" {
                        uses.entry(top.clone())
                            .or_default()
                            .entry(name)
                            .or_insert_with(|| format!("{}:{}", rel.display(), n + 1));
                    }
                }
            }
        }
    }
    uses
}

/// A cycle through `from`, as the modules on it, if there is one.
fn cycle_from(
    uses: &BTreeMap<String, BTreeMap<String, String>>,
    from: &str,
    path: &mut Vec<String>,
    done: &mut BTreeSet<String>,
) -> Option<Vec<String>> {
    if let Some(i) = path.iter().position(|m| m == from) {
        return Some(path[i..].to_vec());
    }
    if done.contains(from) {
        return None;
    }
    path.push(from.to_string());
    for next in uses.get(from).into_iter().flat_map(|m| m.keys()) {
        if let Some(c) = cycle_from(uses, next, path, done) {
            return Some(c);
        }
    }
    path.pop();
    done.insert(from.to_string());
    None
}

#[test]
fn modules_form_layers_without_cycles() {
    let uses = module_uses();
    assert!(uses.len() >= 8, "read only {} modules", uses.len());
    let mut done = BTreeSet::new();
    for m in uses.keys() {
        if let Some(c) = cycle_from(&uses, m, &mut Vec::new(), &mut done) {
            let links: Vec<String> = c
                .iter()
                .zip(c.iter().cycle().skip(1))
                .map(|(a, b)| format!("{a} -> {b} ({})", uses[a][b]))
                .collect();
            panic!("module cycle: {}", links.join(", "));
        }
    }
    assert!(
        !uses.contains_key("base"),
        "base must use nothing of sward: {:?}",
        uses.get("base")
    );
}
