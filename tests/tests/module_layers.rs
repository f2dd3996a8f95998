//! The module graph of every workspace crate is layered: in each module's file, the child
//! `mod` declarations are grouped by layer, lowest first (a group is a run of `mod` lines;
//! a blank or comment line ends it), and a module names only sibling modules of lower
//! groups. So no import cycle can form between the files of a crate.
//!
//! A reference is any `crate::…`, `$crate::…` or `super::…` path in code (comments are
//! skipped), use-trees `a::{b, c::d}` expanded. A path to an item the parent re-exports
//! (`pub use child::{Item}`) counts as naming that child; other items of the parent are
//! the parent's own. The unit tests of a module (an inline `#[cfg(test)] mod`) may use
//! the modules above it for their fixtures (a steady state to linearize at); they are not
//! checked. Not seen: what a file-level `use super::*` brings in from the parent's own
//! imports. Reads only the sources; builds nothing.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One module of a crate: its path from the crate root and its file.
struct Module {
    path: Vec<String>,
    file: PathBuf,
}

/// What a module file declares about its children.
#[derive(Default)]
struct Children {
    /// Child module name → its layer (group index among the `mod` declarations).
    layer: HashMap<String, usize>,
    /// Re-exported item name → the child it comes from.
    reexport: HashMap<String, String>,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The members listed in the workspace's Cargo.toml.
fn members(root: &Path) -> Vec<PathBuf> {
    let manifest = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let list = manifest
        .split("members = [")
        .nth(1)
        .unwrap()
        .split(']')
        .next()
        .unwrap();
    list.split('"')
        .skip(1)
        .step_by(2)
        .map(|m| root.join(m))
        .collect()
}

/// The line without its `//` comment.
fn code(line: &str) -> &str {
    line.split("//").next().unwrap()
}

/// The file's lines (number, text), a `use` whose tree spans lines joined into one.
fn lines(text: &str) -> Vec<(usize, String)> {
    let mut out: Vec<(usize, String)> = Vec::new();
    let mut open = 0;
    for (number, line) in text.lines().enumerate() {
        let depth = code(line).matches('{').count() as i32 - code(line).matches('}').count() as i32;
        if open > 0 {
            out.last_mut().unwrap().1.push_str(code(line).trim());
            open += depth;
        } else {
            out.push((number + 1, line.to_string()));
            let starts_use = ["use ", "pub use ", "pub(crate) use "]
                .iter()
                .any(|u| line.trim().starts_with(u));
            open = if starts_use { depth.max(0) } else { 0 };
        }
    }
    out
}

/// `mod name;` (`ending` ";", a module in its own file) or `mod name {` (`ending` " {",
/// inline), with any visibility → name.
fn mod_decl<'a>(line: &'a str, ending: &str) -> Option<&'a str> {
    let (visibility, name) = code(line)
        .trim()
        .strip_suffix(ending)?
        .rsplit_once("mod ")?;
    let visibility = visibility.trim();
    (visibility.is_empty() || visibility.starts_with("pub"))
        .then_some(name)
        .filter(|name| name.chars().all(|c| c.is_alphanumeric() || c == '_'))
}

/// The children a module file declares, and their files; recurses into them.
fn walk(
    path: Vec<String>,
    file: PathBuf,
    modules: &mut Vec<Module>,
    children: &mut HashMap<Vec<String>, Children>,
) {
    let text = std::fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let stem = file.file_stem().unwrap().to_str().unwrap();
    let dir = file.parent().unwrap();
    let child_dir = if matches!(stem, "lib" | "main" | "mod") {
        dir.to_path_buf()
    } else {
        dir.join(stem)
    };
    let mut decl = Children::default();
    let (mut group, mut in_group, mut path_attr) = (1, false, None);
    for (_, line) in lines(&text) {
        let line = line.as_str();
        let trimmed = line.trim();
        if let Some(p) = trimmed
            .strip_prefix("#[path = \"")
            .and_then(|p| p.strip_suffix("\"]"))
        {
            path_attr = Some(dir.join(p));
        } else if let Some(name) = mod_decl(line, ";") {
            decl.layer.insert(name.to_string(), group);
            let child_file = path_attr.take().unwrap_or_else(|| {
                let flat = child_dir.join(format!("{name}.rs"));
                if flat.exists() {
                    flat
                } else {
                    child_dir.join(name).join("mod.rs")
                }
            });
            let mut child_path = path.clone();
            child_path.push(name.to_string());
            walk(child_path, child_file, modules, children);
            in_group = true;
        } else if !trimmed.starts_with("#[") && in_group {
            group += 1;
            in_group = false;
        }
        if let Some(tree) = code(line).trim().strip_prefix("pub use ") {
            for item in expand(tree.trim_end_matches(';')) {
                if let [child, .., name] = item.as_slice() {
                    decl.reexport.insert(name.clone(), child.clone());
                }
            }
        }
    }
    children.insert(path.clone(), decl);
    modules.push(Module { path, file });
}

/// The paths of a use-tree: `a::{b, c::{d, e}}` → `a::b`, `a::c::d`, `a::c::e`.
fn expand(tree: &str) -> Vec<Vec<String>> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let head = tree.split(" as ").next().unwrap();
        return vec![head
            .split("::")
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()];
    };
    let prefix: Vec<String> = tree[..open]
        .split("::")
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(String::from)
        .collect();
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut depth, mut start, mut parts) = (0, 0, Vec::new());
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    parts.push(&inner[start..]);
    parts
        .into_iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(expand)
        .map(|rest| prefix.iter().cloned().chain(rest).collect())
        .collect()
}

/// The absolute paths (from the crate root) a line of module `here` names.
fn references(line: &str, here: &[String]) -> Vec<Vec<String>> {
    let line = code(line);
    let mut found = Vec::new();
    for (at, _) in line
        .match_indices("crate::")
        .chain(line.match_indices("super::"))
    {
        let before = line[..at].chars().next_back();
        let is_crate = line[at..].starts_with("crate::");
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || (c == ':' && !is_crate)) {
            continue; // part of a longer name, or a `super::super::` already read from its start
        }
        let mut rest = &line[at..];
        let mut base: Vec<String> = if is_crate {
            rest = &rest["crate::".len()..];
            Vec::new()
        } else {
            let mut base = here.to_vec();
            while let Some(r) = rest.strip_prefix("super::") {
                base.pop();
                rest = r;
            }
            base
        };
        // The path (or use-tree) ends at the first character no path contains.
        let (mut depth, mut end) = (0, rest.len());
        for (i, c) in rest.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    end = i;
                    break;
                }
                '}' => depth -= 1,
                c if depth == 0 && !(c.is_alphanumeric() || c == '_' || c == ':' || c == '*') => {
                    end = i;
                    break;
                }
                _ => {}
            }
        }
        for tail in expand(&rest[..end]) {
            base.extend(tail.iter().cloned());
            found.push(base.clone());
            base.truncate(base.len() - tail.len());
        }
    }
    found
}

/// Every reference from a module to a sibling module (of it or of an ancestor) of the same
/// or a higher layer, as `file:line: message`.
fn violations(module: &Module, children: &HashMap<Vec<String>, Children>) -> Vec<String> {
    let text = std::fs::read_to_string(&module.file).unwrap();
    let mut out = Vec::new();
    // Inline modules (`mod tests {`) open at an indentation and close at `}` on the same
    // one: (name, closing line, under `#[cfg(test)]`).
    let mut inline: Vec<(String, String, bool)> = Vec::new();
    let mut cfg_test = false;
    for (number, line) in lines(&text) {
        let line = line.as_str();
        if inline.last().is_some_and(|(_, close, _)| line == close) {
            inline.pop();
            continue;
        }
        let here: Vec<String> = module
            .path
            .iter()
            .cloned()
            .chain(inline.iter().map(|(name, _, _)| name.clone()))
            .collect();
        // A module's unit tests may build their fixtures with the modules above it.
        let in_tests = inline.iter().any(|&(_, _, test)| test);
        for target in references(line, &here).into_iter().filter(|_| !in_tests) {
            let common = here.iter().zip(&target).take_while(|(a, b)| a == b).count();
            if common == here.len() || common == target.len() {
                continue; // its own items and descendants, or an ancestor itself
            }
            let Some(siblings) = children.get(&here[..common]) else {
                continue;
            };
            let from = &here[common];
            let named = siblings
                .reexport
                .get(&target[common])
                .unwrap_or(&target[common]);
            if let (Some(&lower), Some(&upper)) =
                (siblings.layer.get(named), siblings.layer.get(from))
            {
                if named != from && lower >= upper {
                    out.push(format!(
                        "{}:{}: `{from}` (layer {upper}) names `{named}` (layer {lower}) of `crate::{}`",
                        module.file.strip_prefix(workspace_root()).unwrap_or(&module.file).display(),
                        number,
                        here[..common].join("::"),
                    ));
                }
            }
        }
        if let Some(name) = mod_decl(line, " {") {
            let indent = &line[..line.len() - line.trim_start().len()];
            inline.push((name.to_string(), format!("{indent}}}"), cfg_test));
        }
        cfg_test = line.trim() == "#[cfg(test)]" || (cfg_test && line.trim().starts_with("#["));
    }
    out.dedup();
    out
}

/// The violations of the crate whose root file is `root`.
fn check(root: PathBuf) -> Vec<String> {
    let (mut modules, mut children) = (Vec::new(), HashMap::new());
    walk(Vec::new(), root, &mut modules, &mut children);
    modules
        .iter()
        .flat_map(|module| violations(module, &children))
        .collect()
}

#[test]
fn every_crate_names_only_lower_layers() {
    let roots: Vec<PathBuf> = members(&workspace_root())
        .iter()
        .flat_map(|member| ["src/lib.rs", "src/main.rs"].map(|root| member.join(root)))
        .filter(|root| root.exists())
        .collect();
    assert!(roots.len() >= 6, "found only {roots:?}");
    let all: Vec<String> = roots.into_iter().flat_map(check).collect();
    assert!(
        all.is_empty(),
        "modules naming a sibling of the same or a higher layer:\n{}",
        all.join("\n")
    );
}

#[test]
fn a_cycle_and_a_same_layer_reference_fail() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.path().join(name), text).unwrap();
    write(
        "lib.rs",
        "mod low;\nmod mid;\n\n// top\npub mod top;\npub use top::Top;\n",
    );
    write(
        "low.rs",
        "use crate::Top;\nuse super::mid::X;\n// crate::top in a comment\n",
    );
    write(
        "mid.rs",
        "pub struct X;\n#[cfg(test)]\nmod tests {\n    use crate::top::Top;\n}\n",
    );
    write("top.rs", "use crate::{low, mid::{X}};\npub struct Top;\n");
    let found = check(dir.path().join("lib.rs"));
    assert_eq!(found.len(), 2, "{found:#?}");
    assert!(
        found[0].ends_with("low.rs:1: `low` (layer 1) names `top` (layer 2) of `crate::`"),
        "{}",
        found[0]
    );
    assert!(
        found[1].ends_with("low.rs:2: `low` (layer 1) names `mid` (layer 1) of `crate::`"),
        "{}",
        found[1]
    );
}

#[test]
fn references_resolve_super_and_use_trees() {
    let here = ["plant".to_string(), "derived".to_string()];
    assert_eq!(
        references(
            "use super::{engine::omega_e, Inputs}; let x = crate::solver::X;",
            &here
        ),
        [
            vec!["solver", "X"],
            vec!["plant", "engine", "omega_e"],
            vec!["plant", "Inputs"]
        ]
    );
    assert_eq!(
        references("    use super::super::a::{b as c, d::*};", &here),
        [vec!["a", "b"], vec!["a", "d", "*"]]
    );
}
