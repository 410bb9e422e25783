//! No circles, as a property of the source: in `src/` (the library) and
//! `cli/src/` (the binary) no file imports another that imports it back,
//! directly or through others. An import is a `use` line or a
//! `crate::`/`super::`/`self::`/child-module path in the code, resolved to
//! the file that defines the item: a `pub use` re-export (a module's
//! facade, e.g. `sim/mod.rs` naming `arm::simulate_arm`) is followed, not
//! counted. The binary's layers are checked too: `main.rs` is imported by
//! nothing, and no file outside `cli/src/commands/` imports a command.
//!
//! The reader is a small lexer (comments, strings and character literals
//! blanked) and a parser of `mod` items and `use` trees; it is tried on
//! synthetic crates with and without a circle below, so a cycle it cannot
//! see would fail those tests.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

// ===================================================================== //
// Lexing.
// ===================================================================== //

/// A token: an identifier (or keyword, or number), `::`, or one
/// punctuation character.
fn tokens(src: &str) -> Vec<String> {
    let c: Vec<char> = src.chars().collect();
    let ident = |ch: char| ch.is_alphanumeric() || ch == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            i = skip_string(&c, i + 1, 0);
            out.push("\"\"".into());
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{7f}'), or a lifetime.
            if next == Some('\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push("''".into());
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push("''".into());
            } else {
                i += 1;
                out.push("'".into());
            }
        } else if ident(ch) {
            let start = i;
            while i < c.len() && ident(c[i]) {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            // Raw and byte strings: r"…", r#"…"#, b"…", br#"…"#.
            let hashes = c[i..].iter().take_while(|&&h| h == '#').count();
            if matches!(word.as_str(), "r" | "br" | "b") && c.get(i + hashes) == Some(&'"') {
                let raw = word != "b";
                i = skip_string(&c, i + hashes + 1, if raw { hashes + 1 } else { 0 });
                out.push("\"\"".into());
            } else {
                out.push(word);
            }
        } else if ch == ':' && next == Some(':') {
            out.push("::".into());
            i += 2;
        } else {
            out.push(ch.to_string());
            i += 1;
        }
    }
    out
}

/// The index after a string literal's closing quote; `raw` is 0 for an
/// escaped string, else 1 + the number of `#` after the closing quote.
fn skip_string(c: &[char], mut i: usize, raw: usize) -> usize {
    while i < c.len() {
        if raw == 0 && c[i] == '\\' {
            i += 2;
        } else if c[i] == '"' && (raw == 0 || c[i + 1..].iter().take(raw - 1).all(|&h| h == '#')) {
            return i + 1 + raw.saturating_sub(1);
        } else {
            i += 1;
        }
    }
    i
}

// ===================================================================== //
// Parsing: modules, `use` trees, paths in code.
// ===================================================================== //

/// A path as written and the name it binds (the last segment, or the
/// `as` alias).
type Leaf = (Vec<String>, String);

/// Expands the `use` tree at `t[*i..]` (up to `;`) with `prefix`.
fn use_tree(t: &[String], i: &mut usize, prefix: Vec<String>, out: &mut Vec<Leaf>) {
    let mut path = prefix;
    loop {
        let tok = t[*i].as_str();
        match tok {
            "{" => {
                *i += 1;
                while t[*i] != "}" {
                    use_tree(t, i, path.clone(), out);
                    if t[*i] == "," {
                        *i += 1;
                    }
                }
                *i += 1;
                return;
            }
            "::" => *i += 1,
            "*" => {
                path.push("*".into());
                *i += 1;
                out.push((path, "*".into()));
                return;
            }
            _ => {
                if tok == "self" && !path.is_empty() {
                    *i += 1;
                } else {
                    path.push(tok.to_string());
                    *i += 1;
                }
                if t[*i] == "as" {
                    let alias = t[*i + 1].clone();
                    *i += 2;
                    out.push((path, alias));
                    return;
                }
                if t[*i] != "::" {
                    let name = path.last().cloned().unwrap_or_default();
                    out.push((path, name));
                    return;
                }
            }
        }
    }
}

/// What one file says: the modules it declares, its imports and its
/// re-exports, each under the module (the file's, or an inline one) it
/// appears in.
#[derive(Default, Debug)]
struct FileItems {
    /// `(module, child, inline)`: `mod child;` or `mod child { … }`.
    mods: Vec<(Vec<String>, String, bool)>,
    /// `(module, path)`: a `use` (not `pub`) or a path in the code.
    imports: Vec<(Vec<String>, Vec<String>)>,
    /// `(module, path, name)`: a `pub use`.
    reexports: Vec<(Vec<String>, Vec<String>, String)>,
}

fn parse(src: &str, module: &[String]) -> FileItems {
    let t = tokens(src);
    let mut items = FileItems::default();
    // Inline modules: (brace depth inside them, name).
    let mut inline: Vec<(usize, String)> = Vec::new();
    let mut depth = 0usize;
    // Tokens inside `use` items.
    let mut in_use = BTreeSet::new();
    let here = |inline: &[(usize, String)]| {
        let mut m = module.to_vec();
        m.extend(inline.iter().map(|(_, n)| n.clone()));
        m
    };
    let mut i = 0;
    while i < t.len() {
        let tok = t[i].as_str();
        match tok {
            "{" => depth += 1,
            "}" => {
                if inline.last().is_some_and(|(d, _)| *d == depth) {
                    inline.pop();
                }
                depth -= 1;
            }
            "mod" if i + 2 < t.len() && t[i + 2] == ";" => {
                items.mods.push((here(&inline), t[i + 1].clone(), false));
                i += 3;
                continue;
            }
            "mod" if i + 2 < t.len() && t[i + 2] == "{" => {
                items.mods.push((here(&inline), t[i + 1].clone(), true));
                depth += 1;
                inline.push((depth, t[i + 1].clone()));
                i += 3;
                continue;
            }
            "use" => {
                // `pub use`, `pub(crate) use`: a re-export.
                let public = t[..i].ends_with(&["pub".to_string()])
                    || (t[..i].ends_with(&[")".to_string()]) && t[i.saturating_sub(4)] == "pub");
                let mut j = i + 1;
                let mut leaves = Vec::new();
                use_tree(&t, &mut j, Vec::new(), &mut leaves);
                in_use.extend(i..j);
                let m = here(&inline);
                for (path, name) in leaves {
                    if public {
                        items.reexports.push((m.clone(), path, name));
                    } else {
                        items.imports.push((m.clone(), path));
                    }
                }
                i = j;
                continue;
            }
            _ => {
                // A path in the code: `a::b::c` not preceded by `::`.
                let starts = t.get(i + 1).is_some_and(|n| n == "::")
                    && (i == 0 || t[i - 1] != "::")
                    && tok
                        .chars()
                        .next()
                        .is_some_and(|c| c.is_alphabetic() || c == '_');
                if starts {
                    let mut path = vec![tok.to_string()];
                    let mut j = i + 1;
                    while j + 1 < t.len()
                        && t[j] == "::"
                        && t[j + 1]
                            .chars()
                            .next()
                            .is_some_and(|c| c.is_alphabetic() || c == '_')
                    {
                        path.push(t[j + 1].clone());
                        j += 2;
                    }
                    items.imports.push((here(&inline), path));
                    i = j;
                    continue;
                }
            }
        }
        i += 1;
    }
    // A re-exported name the file itself uses is an import too (a facade
    // whose own items name what it re-exports).
    let used: BTreeSet<&str> = t
        .iter()
        .enumerate()
        .filter(|(k, _)| !in_use.contains(k))
        .map(|(_, w)| w.as_str())
        .collect();
    for (m, path, name) in &items.reexports {
        if used.contains(name.as_str()) {
            items.imports.push((m.clone(), path.clone()));
        }
    }
    items
}

// ===================================================================== //
// The crate and its file graph.
// ===================================================================== //

/// A crate read from its files: module paths, their files, re-exports.
struct Crate {
    /// Module path → the file holding it (an inline module: its file).
    modules: BTreeMap<Vec<String>, PathBuf>,
    /// `(module, name)` → the re-exported path, as written there.
    reexports: BTreeMap<(Vec<String>, String), Vec<String>>,
    /// `(file, module, path)` of every import.
    imports: Vec<(PathBuf, Vec<String>, Vec<String>)>,
}

/// Reads the crate rooted at `root` from `files` (path → text): every file
/// reachable by `mod` items. A `mod x;` in `a/b.rs` (or `a/b/mod.rs`) is
/// `a/b/x.rs` or `a/b/x/mod.rs`; in a crate root, a sibling.
fn read_crate(files: &BTreeMap<PathBuf, String>, root: &Path) -> Crate {
    let mut krate = Crate {
        modules: BTreeMap::new(),
        reexports: BTreeMap::new(),
        imports: Vec::new(),
    };
    let mut todo = vec![(Vec::<String>::new(), root.to_path_buf())];
    while let Some((module, file)) = todo.pop() {
        let text = files
            .get(&file)
            .unwrap_or_else(|| panic!("{} is declared but not found", file.display()));
        krate.modules.insert(module.clone(), file.clone());
        let items = parse(text, &module);
        let dir = if module.is_empty() || file.file_name().is_some_and(|n| n == "mod.rs") {
            file.parent().unwrap().to_path_buf()
        } else {
            file.with_extension("")
        };
        for (m, child, is_inline) in items.mods {
            let mut path = m.clone();
            path.push(child.clone());
            if is_inline {
                krate.modules.insert(path, file.clone());
            } else {
                assert_eq!(
                    m,
                    module,
                    "{}: `mod {child};` in an inline module",
                    file.display()
                );
                let flat = dir.join(format!("{child}.rs"));
                let nested = dir.join(&child).join("mod.rs");
                let f = if files.contains_key(&flat) {
                    flat
                } else {
                    nested
                };
                todo.push((path, f));
            }
        }
        for (m, path, name) in items.reexports {
            krate.reexports.insert((m, name), path);
        }
        for (m, path) in items.imports {
            krate.imports.push((file.clone(), m, path));
        }
    }
    krate
}

impl Crate {
    /// The absolute module path `path` starts from, seen from `module`, or
    /// `None` outside the crate (another crate, a local name, `Self::`).
    fn absolute(&self, module: &[String], path: &[String]) -> Option<Vec<String>> {
        let first = path.first()?.as_str();
        match first {
            "crate" => Some(path[1..].to_vec()),
            "self" => Some([module, &path[1..]].concat()),
            "super" => {
                let ups = path.iter().take_while(|s| *s == "super").count();
                let base = module.get(..module.len().checked_sub(ups)?)?;
                Some([base, &path[ups..]].concat())
            }
            _ => {
                let child = [module, &path[..1]].concat();
                let name = (module.to_vec(), first.to_string());
                (self.modules.contains_key(&child) || self.reexports.contains_key(&name))
                    .then(|| [module, path].concat())
            }
        }
    }

    /// The module whose file defines what the absolute `path` names,
    /// following re-exports; `None` if it leaves the crate.
    fn resolve(&self, path: &[String], hops: usize) -> Option<Vec<String>> {
        assert!(hops < 32, "re-exports in a loop at {path:?}");
        let mut cur: Vec<String> = Vec::new();
        for (k, seg) in path.iter().enumerate() {
            if seg == "*" {
                return Some(cur);
            }
            let mut next = cur.clone();
            next.push(seg.clone());
            if self.modules.contains_key(&next) {
                cur = next;
                continue;
            }
            if let Some(target) = self.reexports.get(&(cur.clone(), seg.clone())) {
                let start = self.absolute(&cur, target)?;
                return self.resolve(&[start, path[k + 1..].to_vec()].concat(), hops + 1);
            }
            // An item defined in `cur` (or a method on it).
            return Some(cur);
        }
        Some(cur)
    }

    /// The file graph: file → the files it imports (never itself).
    fn graph(&self) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
        let mut g: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
        for file in self.modules.values() {
            g.entry(file.clone()).or_default();
        }
        for (file, module, path) in &self.imports {
            let Some(abs) = self.absolute(module, path) else {
                continue;
            };
            let Some(target) = self.resolve(&abs, 0) else {
                continue;
            };
            let to = &self.modules[&target];
            if to != file {
                g.entry(file.clone()).or_default().insert(to.clone());
            }
        }
        g
    }
}

/// A cycle in `g` (`a → b → … → a`), if there is one.
fn find_cycle(g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
    // Depth-first search, colouring: 0 new, 1 on the stack, 2 done.
    fn visit(
        n: &PathBuf,
        g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        colour: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        colour.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in g.get(n).into_iter().flatten() {
            match colour.get(m).copied().unwrap_or(0) {
                0 => {
                    if let Some(c) = visit(m, g, colour, stack) {
                        return Some(c);
                    }
                }
                1 => {
                    let from = stack.iter().position(|s| s == m).unwrap();
                    let mut cycle = stack[from..].to_vec();
                    cycle.push(m.clone());
                    return Some(cycle);
                }
                _ => {}
            }
        }
        stack.pop();
        colour.insert(n.clone(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for n in g.keys() {
        if colour.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = visit(n, g, &mut colour, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

/// Every group of two or more files that import each other, directly or
/// through others (the graph's strongly connected components), each as one
/// of its cycles.
fn circles(g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Vec<(BTreeSet<PathBuf>, Vec<PathBuf>)> {
    let reach = |from: &PathBuf| {
        let mut seen = BTreeSet::new();
        let mut todo = vec![from.clone()];
        while let Some(n) = todo.pop() {
            for m in g.get(&n).into_iter().flatten() {
                if seen.insert(m.clone()) {
                    todo.push(m.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&PathBuf, BTreeSet<PathBuf>> = g.keys().map(|n| (n, reach(n))).collect();
    let mut done = BTreeSet::new();
    let mut out = Vec::new();
    for n in g.keys() {
        if done.contains(n) || !reached[n].contains(n) {
            continue;
        }
        let group: BTreeSet<PathBuf> = reached[n]
            .iter()
            .filter(|m| reached[*m].contains(n))
            .cloned()
            .collect();
        let sub: BTreeMap<PathBuf, BTreeSet<PathBuf>> = group
            .iter()
            .map(|m| (m.clone(), g[m].intersection(&group).cloned().collect()))
            .collect();
        out.push((
            group.clone(),
            find_cycle(&sub).expect("a group has a cycle"),
        ));
        done.extend(group);
    }
    out
}

fn report(g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> String {
    circles(g)
        .iter()
        .map(|(group, c)| {
            let files: Vec<PathBuf> = group.iter().cloned().collect();
            format!(
                "{{{}}}, e.g. {}",
                show(&files, &manifest()).replace(" → ", ", "),
                show(c, &manifest())
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn show(cycle: &[PathBuf], base: &Path) -> String {
    cycle
        .iter()
        .map(|p| p.strip_prefix(base).unwrap_or(p).display().to_string())
        .collect::<Vec<_>>()
        .join(" → ")
}

/// Every `.rs` file under `dir`, read.
fn read_tree(dir: &Path) -> BTreeMap<PathBuf, String> {
    fn walk(dir: &Path, out: &mut BTreeMap<PathBuf, String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|x| x == "rs") {
                let text = std::fs::read_to_string(&path).unwrap();
                out.insert(path, text);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, &mut out);
    out
}

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The file graph of the crate at `dir` (root `root_file`), checking every
/// `.rs` file under `dir` is in the crate (an orphan would go unchecked).
fn tree_graph(dir: &str, root_file: &str) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let dir = manifest().join(dir);
    let files = read_tree(&dir);
    let g = read_crate(&files, &dir.join(root_file)).graph();
    let orphans: Vec<_> = files.keys().filter(|f| !g.contains_key(*f)).collect();
    assert!(orphans.is_empty(), "files in no module tree: {orphans:?}");
    g
}

fn edge(g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>, from: &str, to: &str) -> bool {
    let (from, to) = (manifest().join(from), manifest().join(to));
    g.get(&from).is_some_and(|s| s.contains(&to))
}

// ===================================================================== //
// The tests.
// ===================================================================== //

#[test]
fn the_library_has_no_circle() {
    let g = tree_graph("src", "lib.rs");
    let edges: usize = g.values().map(BTreeSet::len).sum();
    // The reader sees the imports that are there (not a vacuous pass).
    assert!(
        g.len() > 40 && edges > 100,
        "{} files, {edges} imports",
        g.len()
    );
    assert!(edge(&g, "src/sim/arm.rs", "src/sim/controller.rs"));
    assert!(edge(&g, "src/sim/arm.rs", "src/sim/plant.rs"));
    // Through the `sim` facade and `lib.rs`'s `pub use lie::se3`.
    assert!(edge(&g, "src/sim/arm.rs", "src/lie/se3.rs"));
    let found = report(&g);
    assert!(found.is_empty(), "import circles in the library:\n{found}");
}

#[test]
fn the_command_line_has_no_circle_and_looks_down() {
    let g = tree_graph("cli/src", "main.rs");
    let edges: usize = g.values().map(BTreeSet::len).sum();
    assert!(
        g.len() > 20 && edges > 50,
        "{} files, {edges} imports",
        g.len()
    );
    let found = report(&g);
    assert!(
        found.is_empty(),
        "import circles in the command line:\n{found}"
    );
    let main = manifest().join("cli/src/main.rs");
    let commands = manifest().join("cli/src/commands");
    let mut wrong = Vec::new();
    for (from, tos) in &g {
        for to in tos {
            if *to == main {
                wrong.push(format!("{} imports main.rs", from.display()));
            }
            if to.starts_with(&commands) && !from.starts_with(&commands) && *from != main {
                wrong.push(format!(
                    "{} (plumbing) imports {} (a command)",
                    from.display(),
                    to.display()
                ));
            }
            // Commands share plumbing, not each other (`commands/mod.rs`
            // only declares them).
            let command_of = |p: &Path| {
                p.strip_prefix(&commands)
                    .ok()
                    .and_then(|r| r.components().next())
                    .map(|c| {
                        c.as_os_str()
                            .to_string_lossy()
                            .trim_end_matches(".rs")
                            .to_string()
                    })
            };
            if let (Some(a), Some(b)) = (command_of(from), command_of(to)) {
                if a != b && a != "mod" && b != "mod" {
                    wrong.push(format!(
                        "{} (gic {a}) imports {} (gic {b})",
                        from.display(),
                        to.display()
                    ));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{wrong:#?}");
    assert!(edge(
        &g,
        "cli/src/main.rs",
        "cli/src/commands/safety/mod.rs"
    ));
}

/// The command line by role (issue 27): every subcommand is a module of
/// `cli/src/commands/`, and no file of `cli/src` is over 800 lines.
#[test]
fn the_command_line_is_laid_out_by_command() {
    let dir = manifest().join("cli/src");
    for command in [
        "reproduce",
        "sweep",
        "sensitivity",
        "safety",
        "contact",
        "simulate",
    ] {
        let flat = dir.join(format!("commands/{command}.rs"));
        let folder = dir.join(format!("commands/{command}/mod.rs"));
        assert!(
            flat.exists() != folder.exists(),
            "gic {command}: no single module in commands/"
        );
    }
    let mut long = Vec::new();
    for (path, text) in read_tree(&dir) {
        let lines = text.lines().count();
        let cap = 800;
        if lines > cap {
            long.push(format!(
                "{} has {lines} lines (at most {cap})",
                path.display()
            ));
        }
    }
    assert!(long.is_empty(), "{long:#?}");
}

fn synthetic(files: &[(&str, &str)]) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let files: BTreeMap<PathBuf, String> = files
        .iter()
        .map(|(p, t)| (PathBuf::from(p), t.to_string()))
        .collect();
    read_crate(&files, Path::new("lib.rs")).graph()
}

#[test]
fn the_reader_finds_a_pair_that_imports_each_other() {
    let g = synthetic(&[
        ("lib.rs", "mod a; mod b;"),
        ("a.rs", "use crate::b::B; pub struct A;"),
        ("b.rs", "use super::a::A; pub struct B;"),
    ]);
    let c = find_cycle(&g).expect("a ↔ b");
    assert_eq!(show(&c, Path::new("")), "a.rs → b.rs → a.rs");
}

#[test]
fn the_reader_finds_a_circle_through_a_facade_and_code_paths() {
    // x → y through `m`'s re-export; y → z by a path in code; z → x in a
    // braced `use` tree inside a function; comments and strings ignored.
    let g = synthetic(&[
        ("lib.rs", "pub mod m; mod z;"),
        (
            "m/mod.rs",
            "mod x; mod y; pub use y::{Y, other as Renamed};",
        ),
        ("m/x.rs", "use super::Y; pub fn f() {}"),
        (
            "m/y.rs",
            "pub struct Y; pub fn other() { let _ = \"crate::m::x\"; crate::z::g(); }",
        ),
        (
            "z.rs",
            "pub fn g() { use crate::m::{self, x::{f}}; /* super::m */ f() }",
        ),
    ]);
    let c = find_cycle(&g).expect("x → y → z → x");
    assert_eq!(show(&c, Path::new("")), "m/x.rs → m/y.rs → z.rs → m/x.rs");
}

#[test]
fn the_reader_passes_a_facade_and_a_tests_module() {
    // `mod.rs` re-exports its children, which use what it defines; the
    // children's tests `use super::*`: no circle.
    let g = synthetic(&[
        ("lib.rs", "pub mod m; pub use m::{A, B};"),
        ("m/mod.rs", "mod a; mod b; pub use a::A; pub use b::B; pub struct Config;"),
        ("m/a.rs", "use super::Config; pub struct A(Config); #[cfg(test)] mod tests { use super::*; }"),
        ("m/b.rs", "use super::{A, Config}; use crate::A as Again; pub struct B(A, Config); fn f(c: char) -> bool { c == '{' }"),
    ]);
    assert_eq!(find_cycle(&g), None);
    let p = |s: &str| PathBuf::from(s);
    assert!(g[&p("m/b.rs")].contains(&p("m/a.rs")));
    assert!(g[&p("m/b.rs")].contains(&p("m/mod.rs")));
    assert!(g[&p("m/a.rs")].contains(&p("m/mod.rs")));
    assert!(g[&p("m/mod.rs")].is_empty());
}
