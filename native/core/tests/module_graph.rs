//! The core's top-level modules import each other in one direction only: no circle.
//!
//! Read from the source text, not from the compiler: each `src/*.rs` file and `src/*/`
//! folder is a module (a folder's files, and `src/X.rs` beside `src/X/`, count for their
//! top-level module `X`); `lib.rs` is the crate's root, which declares them all and is no
//! module. An arrow `A -> B` is a `crate::B…` path anywhere in A's code outside comments,
//! strings and `#[cfg(test)]` items: `use` lines, groups (`crate::{B, C::x}`) and inline paths
//! (`crate::B::NAME`) alike. A name the root re-exports (`crate::Recipe`) counts for the
//! module it comes from. `super::` stays inside a module unless it climbs to the root
//! (`super::super::B` from `src/A/x.rs`), which counts as `crate::`. Test-only code
//! (`#[cfg(test)]` items, and `#[cfg(test)] mod x;` files) may reach anything: tests bake to
//! check a writer, and that is no import of the writer's.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// Arrows the code still has that close a circle, each with why it is allowed for now. A
/// later change that breaks one removes it here; the test fails on an arrow listed that the
/// code no longer has, so the list only shrinks.
const ALLOWED: &[(&str, &str, &str)] = &[];

/// Where one arrow stands in the source.
#[derive(Clone, Debug)]
struct Site {
    file: String,
    line: usize,
    path: String,
}

/// A token of source text with its line: an identifier, `::`, or one punctuation character.
#[derive(Clone, Debug, PartialEq)]
struct Token {
    text: String,
    line: usize,
}

/// The source's tokens, without comments, strings and character literals.
fn tokens(source: &str) -> Vec<Token> {
    let chars: Vec<char> = source.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    let skip_to = |i: &mut usize, line: &mut usize, end: usize| {
        *line += chars[*i..end.min(chars.len())].iter().filter(|&&c| c == '\n').count();
        *i = end;
    };
    while i < chars.len() {
        let c = chars[i];
        let next = chars.get(i + 1).copied();
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '/' && next == Some('/') {
            let end = chars[i..].iter().position(|&c| c == '\n').map_or(chars.len(), |p| i + p);
            skip_to(&mut i, &mut line, end);
        } else if c == '/' && next == Some('*') {
            let (mut depth, mut j) = (1, i + 2);
            while j < chars.len() && depth > 0 {
                if chars[j] == '/' && chars.get(j + 1) == Some(&'*') {
                    depth += 1;
                    j += 1;
                } else if chars[j] == '*' && chars.get(j + 1) == Some(&'/') {
                    depth -= 1;
                    j += 1;
                }
                j += 1;
            }
            skip_to(&mut i, &mut line, j);
        } else if c == '"' || (c == 'b' && next == Some('"')) {
            let mut j = if c == 'b' { i + 2 } else { i + 1 };
            while j < chars.len() && chars[j] != '"' {
                j += if chars[j] == '\\' { 2 } else { 1 };
            }
            skip_to(&mut i, &mut line, j + 1);
        } else if (c == 'r' || (c == 'b' && next == Some('r')))
            && matches!(chars.get(i + if c == 'b' { 2 } else { 1 }..), Some([h, ..]) if *h == '"' || *h == '#')
            && is_raw_string_start(&chars, i + if c == 'b' { 2 } else { 1 })
        {
            let start = i + if c == 'b' { 2 } else { 1 };
            let hashes = chars[start..].iter().take_while(|&&c| c == '#').count();
            let close: String = std::iter::once('"').chain(std::iter::repeat_n('#', hashes)).collect();
            let body = start + hashes + 1;
            let rest: String = chars[body..].iter().collect();
            let end = rest.find(&close).map_or(chars.len(), |p| body + rest[..p].chars().count() + close.len());
            skip_to(&mut i, &mut line, end);
        } else if c == '\'' {
            // A character literal ('x', '\n', '\u{..}'), or a lifetime ('a), which is skipped.
            if next == Some('\\') {
                let end = chars[i + 2..].iter().position(|&c| c == '\'').map_or(chars.len(), |p| i + 2 + p + 1);
                skip_to(&mut i, &mut line, end);
            } else if chars.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                i += 1;
            }
        } else if c.is_alphanumeric() || c == '_' {
            let end =
                chars[i..].iter().position(|&c| !(c.is_alphanumeric() || c == '_')).map_or(chars.len(), |p| i + p);
            out.push(Token { text: chars[i..end].iter().collect(), line });
            i = end;
        } else if c == ':' && next == Some(':') {
            out.push(Token { text: "::".into(), line });
            i += 2;
        } else {
            out.push(Token { text: c.to_string(), line });
            i += 1;
        }
    }
    out
}

/// Whether `r` (or `br`) followed by what stands at `at` opens a raw string: `#`s, then `"`.
fn is_raw_string_start(chars: &[char], at: usize) -> bool {
    let hashes = chars[at..].iter().take_while(|&&c| c == '#').count();
    chars.get(at + hashes) == Some(&'"')
}

/// Whether an attribute's tokens (inside `#[…]`) make its item test-only: `cfg(test)` or
/// `cfg(all(test, …))`; `cfg(any(test, …))` is not.
fn is_test_only(attribute: &[Token]) -> bool {
    let words: Vec<&str> = attribute.iter().map(|t| t.text.as_str()).collect();
    matches!(words.as_slice(), ["cfg", "(", "test", ")"]) || words.starts_with(&["cfg", "(", "all", "(", "test"])
}

/// The index after the item that starts at `at`: its closing `}` or its `;`.
fn item_end(tokens: &[Token], at: usize) -> usize {
    let mut depth = 0usize;
    for (i, t) in tokens.iter().enumerate().skip(at) {
        match t.text.as_str() {
            "{" | "(" | "[" => depth += 1,
            "}" | ")" | "]" => {
                depth -= 1;
                if depth == 0 && t.text == "}" {
                    return i + 1;
                }
            }
            ";" if depth == 0 => return i + 1,
            _ => {}
        }
    }
    tokens.len()
}

/// The index after the attribute `#[…]` that starts at `at`.
fn attribute_end(tokens: &[Token], at: usize) -> usize {
    let mut depth = 0usize;
    for (i, t) in tokens.iter().enumerate().skip(at + 1) {
        match t.text.as_str() {
            "[" | "(" => depth += 1,
            "]" | ")" => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    tokens.len()
}

/// What a file's code (outside test-only items) names: each path to a top-level name, as the
/// first segment after the crate's root, with its line and the path as written; and the files
/// of test-only `mod x;` declarations.
struct Reads {
    roots: Vec<(String, usize, String)>,
    test_files: Vec<String>,
}

/// The paths that reach the crate's root in `tokens`, in a file whose module path (from the
/// root) is `depth` segments deep.
fn read(tokens: &[Token], depth: usize) -> Reads {
    let mut reads = Reads { roots: Vec::new(), test_files: Vec::new() };
    // Open braces, each marked where it opens an inline `mod x { … }` (one `super` more).
    let mut braces: Vec<bool> = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let word = tokens[i].text.as_str();
        let next = |k: usize| tokens.get(i + k).map(|t| t.text.as_str());
        if word == "#" && matches!(next(1), Some("[" | "!")) {
            let end = attribute_end(tokens, if next(1) == Some("!") { i + 1 } else { i });
            let open = if next(1) == Some("!") { i + 3 } else { i + 2 };
            if next(1) == Some("[") && is_test_only(&tokens[open..end - 1]) {
                // Skip further attributes, then the item.
                let mut at = end;
                while tokens.get(at).map(|t| t.text.as_str()) == Some("#") {
                    at = attribute_end(tokens, at);
                }
                let item_at = at;
                let item_stop = item_end(tokens, item_at);
                let words: Vec<&str> = tokens[item_at..item_stop].iter().map(|t| t.text.as_str()).collect();
                if let Some(m) = words.iter().position(|w| *w == "mod") {
                    if words.last() == Some(&";") {
                        reads.test_files.push(words[m + 1].to_owned());
                    }
                }
                i = item_stop;
            } else {
                i = end;
            }
            continue;
        }
        match word {
            "{" => braces.push(i >= 2 && tokens[i - 2].text == "mod"),
            "}" => {
                braces.pop();
            }
            "crate" if next(1) == Some("::") && (i == 0 || tokens[i - 1].text != "$") => {
                for (name, at) in roots_after(tokens, i + 2) {
                    let written = written_path(tokens, i);
                    reads.roots.push((name, tokens[at].line, written));
                }
            }
            "super" if i == 0 || tokens[i - 1].text != "::" => {
                let mut supers = 0;
                let mut at = i;
                while tokens.get(at).map(|t| t.text.as_str()) == Some("super")
                    && tokens.get(at + 1).map(|t| t.text.as_str()) == Some("::")
                {
                    supers += 1;
                    at += 2;
                }
                let inline = braces.iter().filter(|&&m| m).count();
                if supers >= depth + inline && supers > 0 {
                    for (name, at) in roots_after(tokens, at) {
                        reads.roots.push((name, tokens[at].line, written_path(tokens, i)));
                    }
                }
                i = at.max(i + 1);
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    reads
}

/// The first segments named from the root by the path whose rest starts at `at`: one name,
/// or each item of a group `{a, b::c, …}`; `self` (the root itself) names none.
fn roots_after(tokens: &[Token], at: usize) -> Vec<(String, usize)> {
    let Some(first) = tokens.get(at) else { return Vec::new() };
    if first.text != "{" {
        return vec![(first.text.clone(), at)];
    }
    let mut names = Vec::new();
    let mut depth = 0usize;
    let mut item_start = true;
    for (i, t) in tokens.iter().enumerate().skip(at) {
        match t.text.as_str() {
            "{" => {
                depth += 1;
                item_start = depth == 1;
            }
            "}" => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            "," if depth == 1 => item_start = true,
            word if item_start && depth == 1 => {
                if word != "self" {
                    names.push((word.to_owned(), i));
                }
                item_start = false;
            }
            _ => {}
        }
    }
    names
}

/// The path as written from `at` (`crate::files::HALF_MAX`), up to a few segments, for the
/// message.
fn written_path(tokens: &[Token], at: usize) -> String {
    let mut text = String::new();
    for t in tokens.iter().skip(at).take(12) {
        if !(t.text == "::" || t.text.chars().all(|c| c.is_alphanumeric() || c == '_') || t.text == "{") {
            break;
        }
        text.push_str(&t.text);
        if t.text == "{" {
            text.push_str("…}");
            break;
        }
    }
    text
}

/// Every `.rs` file below `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            files.extend(rust_files(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
    files.sort();
    files
}

/// A file's top-level module and its module path's depth below the root (`src/a.rs`: `a`, 1;
/// `src/a/b.rs`: `a`, 2; `src/a/mod.rs`: `a`, 1); None for `lib.rs`.
fn module_of(src: &Path, file: &Path) -> Option<(String, usize)> {
    let relative = file.strip_prefix(src).unwrap();
    let parts: Vec<String> = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts == ["lib.rs"] {
        return None;
    }
    let top = parts[0].trim_end_matches(".rs").to_owned();
    let depth = parts.len() - usize::from(parts.last().is_some_and(|p| p == "mod.rs"));
    Some((top, depth))
}

/// The names `lib.rs` re-exports (`pub use a::{X, Y};`), each with the module it comes from.
fn re_exports(lib: &str) -> BTreeMap<String, String> {
    let tokens = tokens(lib);
    let mut names = BTreeMap::new();
    for (i, t) in tokens.iter().enumerate() {
        if t.text == "pub" && tokens.get(i + 1).is_some_and(|t| t.text == "use") {
            let module = tokens[i + 2].text.clone();
            let end = item_end(&tokens, i);
            let mut last_ident = None;
            for t in &tokens[i + 3..end] {
                if t.text.chars().all(|c| c.is_alphanumeric() || c == '_') {
                    last_ident = Some(t.text.clone());
                } else if t.text == "," || t.text == "}" || t.text == ";" {
                    if let Some(name) = last_ident.take() {
                        names.insert(name, module.clone());
                    }
                }
            }
        }
    }
    names
}

/// The top-level module graph of `src`: for each arrow, where it stands.
fn module_graph(src: &Path) -> BTreeMap<(String, String), Vec<Site>> {
    let files = rust_files(src);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| module_of(src, f)).map(|(m, _)| m).collect();
    let exported = re_exports(&fs::read_to_string(src.join("lib.rs")).unwrap());
    let mut test_only: BTreeSet<PathBuf> = BTreeSet::new();
    let mut graph: BTreeMap<(String, String), Vec<Site>> = BTreeMap::new();
    // Parents before children (sorted paths: `a.rs` and `a/mod.rs` before `a/x.rs`), so a
    // test-only `mod x;` is known before its file is read.
    let mut ordered = files.clone();
    ordered.sort_by_key(|f| f.components().count());
    for file in &ordered {
        let Some((from, depth)) = module_of(src, file) else { continue };
        if test_only.iter().any(|t| file == t || file.starts_with(t.with_extension(""))) {
            continue;
        }
        let source = fs::read_to_string(file).unwrap();
        let reads = read(&tokens(&source), depth);
        let children = if file.file_name().is_some_and(|n| n == "mod.rs") {
            file.parent().unwrap().to_path_buf()
        } else {
            file.with_extension("")
        };
        for name in reads.test_files {
            test_only.insert(children.join(format!("{name}.rs")));
            test_only.insert(children.join(&name).join("mod.rs"));
        }
        let shown = file.strip_prefix(src.parent().unwrap()).unwrap().display().to_string();
        for (name, line, path) in reads.roots {
            let to = if modules.contains(&name) {
                name
            } else if let Some(module) = exported.get(&name) {
                module.clone()
            } else {
                panic!("{shown}:{line}: `{path}` names neither a module nor a name lib.rs re-exports");
            };
            if to != from {
                graph.entry((from.clone(), to)).or_default().push(Site { file: shown.clone(), line, path });
            }
        }
    }
    graph
}

/// The circles of `graph`: for each set of two modules or more that all reach each other, one
/// loop through some of them, in order, and the whole set.
fn circles(graph: &BTreeMap<(String, String), Vec<Site>>) -> Vec<(Vec<String>, Vec<String>)> {
    let nodes: BTreeSet<&String> = graph.keys().flat_map(|(a, b)| [a, b]).collect();
    let reach = |from: &String| -> BTreeSet<String> {
        let mut seen = BTreeSet::new();
        let mut stack = vec![from.clone()];
        while let Some(n) = stack.pop() {
            for (a, b) in graph.keys() {
                if *a == n && seen.insert(b.clone()) {
                    stack.push(b.clone());
                }
            }
        }
        seen
    };
    let reached: BTreeMap<&String, BTreeSet<String>> = nodes.iter().map(|n| (*n, reach(n))).collect();
    let mut done = BTreeSet::new();
    let mut found = Vec::new();
    for &n in &nodes {
        if done.contains(n) || !reached[n].contains(n) {
            continue;
        }
        // The shortest loop from n back to n (breadth first).
        let mut previous: BTreeMap<String, String> = BTreeMap::new();
        let mut queue = std::collections::VecDeque::from([n.clone()]);
        'search: while let Some(at) = queue.pop_front() {
            for (a, b) in graph.keys() {
                if *a == at && !previous.contains_key(b) {
                    previous.insert(b.clone(), at.clone());
                    if b == n {
                        break 'search;
                    }
                    queue.push_back(b.clone());
                }
            }
        }
        let mut circle = vec![n.clone()];
        let mut at = previous[n].clone();
        while at != *n {
            circle.push(at.clone());
            at = previous[&at].clone();
        }
        circle.reverse();
        circle.rotate_right(1);
        // Every module that reaches n and that n reaches is in this one's set.
        let set: Vec<String> = nodes
            .iter()
            .filter(|m| reached[n].contains(**m) && reached[**m].contains(n))
            .map(|m| (*m).clone())
            .collect();
        done.extend(set.iter().cloned());
        found.push((circle, set));
    }
    found
}

#[test]
fn the_core_s_top_level_modules_import_each_other_in_no_circle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut graph = module_graph(&src);
    for (from, to, why) in ALLOWED {
        let removed = graph.remove(&(from.to_string(), to.to_string()));
        assert!(removed.is_some(), "{from} -> {to} is allowed ({why}) but the code has no such arrow: take it off");
    }
    let found = circles(&graph);
    let described: Vec<String> = found
        .iter()
        .map(|(circle, set)| {
            let arrows: Vec<String> = circle
                .iter()
                .zip(circle.iter().cycle().skip(1))
                .map(|(a, b)| {
                    let sites = &graph[&(a.clone(), b.clone())];
                    let at: Vec<String> = sites.iter().map(|s| format!("{}:{} {}", s.file, s.line, s.path)).collect();
                    format!("  {a} -> {b}: {}", at.join(", "))
                })
                .collect();
            let whole =
                format!("(one loop of the {} modules that all reach each other: {})", set.len(), set.join(", "));
            format!("{} -> {} {whole}\n{}", circle.join(" -> "), circle[0], arrows.join("\n"))
        })
        .collect();
    assert!(found.is_empty(), "the core's modules import each other in a circle:\n{}", described.join("\n"));
}

#[test]
fn the_reader_counts_inline_paths_groups_and_climbs_but_not_tests_or_comments() {
    let source = r#"
        use crate::a::X;
        use crate::{b, c::Y, self};
        // crate::commented
        /* crate::blocked */
        const S: &str = "crate::quoted";
        fn f() -> u32 { crate::d::N + super::local::M }
        mod inline { use super::super::e; }
        #[cfg(test)]
        mod tests { use crate::tested; }
        #[cfg(all(test, unix))]
        use crate::tested_on_unix;
        #[cfg(test)]
        mod more_tests;
        #[cfg(any(test, feature = "f"))]
        use crate::g;
    "#;
    let reads = read(&tokens(source), 1);
    let names: Vec<&str> = reads.roots.iter().map(|(n, ..)| n.as_str()).collect();
    // From a top-level file (`src/x.rs`) `super::` is the root already.
    assert_eq!(names, ["a", "b", "c", "d", "local", "e", "g"]);
    assert_eq!(reads.test_files, ["more_tests"]);
    // One level deeper (`src/x/y.rs`), `super::` stays inside the module.
    let deeper = read(&tokens("use super::z; use super::super::w;"), 2);
    let names: Vec<&str> = deeper.roots.iter().map(|(n, ..)| n.as_str()).collect();
    assert_eq!(names, ["w"]);
}
