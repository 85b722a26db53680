//! The house rules a test can check, after rust-analyzer's tidy test: they are read from the
//! files they govern, so the rules and the code cannot drift apart.
//!
//! 1. Imports follow the dependency table of ARCHITECTURE.md (its "Which way dependencies run"
//!    section), parsed here at test time. A module is a folder or a file directly under `src/`
//!    (`src/planning/**` is `planning`, `src/yaml.rs` is `yaml`); `src/lib.rs` only declares
//!    them and is not checked. The binary (`src/main.rs` and `src/cli/**`) is checked against
//!    the `main` row or the `cli` row, with its `skillasm::` paths. Every path a module writes
//!    to another one counts: the leaves of `use crate::...` trees, `crate::x::...` written
//!    inline, and `super::super::...` climbing out of the module. Comments, strings and
//!    `#[cfg(test)]` items do not count: they are not part of the dependency graph.
//!    An entry `x` allows all of `x`; an entry `x::y` allows only paths that start with
//!    `x::y`; a parenthesized note never restricts. A row entry that no file of the module
//!    uses is stale, and so is a row for something that is not a module.
//! 2. Third-party crates stay in the files the "Third-party crates" list of the same section
//!    gives them (a path ending in `/` is a folder). Only code under `src/` is checked, and
//!    `#[cfg(test)]` items and comments no more count here than in 1.
//! 3. Every file under `src/` opens with a `//!` line.
//! 4. Every repository path that README.md, ARCHITECTURE.md or `docs/*.md` names in backticks,
//!    or links to, exists; see `named_paths` for what looks like a path.
//!
//! Each check is a function over texts; the `made_up` tests run it on small invented trees
//! to show that it fails when it should.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const DEPENDENCY_HEADING: &str = "## Which way dependencies run";
const CONFINEMENT_HEADING: &str = "### Third-party crates";
const ARROW: &str = "──>";
/// The binary's row goes by either name while the CLI moves from `src/main.rs` to `src/cli/`.
const BINARY_ROWS: [&str; 2] = ["main", "cli"];
/// The note that lets the confinement list name a crate Cargo.toml does not have yet.
const NOT_YET: &str = "not a dependency yet";
/// Paths the docs name that a script creates and git ignores: a fresh checkout lacks them.
const GENERATED: [&str; 1] = ["benches/fusion/.venv"];

#[derive(Clone, Debug)]
struct Source {
    /// Relative to the repository, with `/` separators.
    path: String,
    text: String,
}

fn source(path: &str, text: &str) -> Source {
    Source { path: path.to_string(), text: text.to_string() }
}

// The real tree.

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(relative: &str) -> Source {
    let text = std::fs::read_to_string(root().join(relative)).unwrap_or_else(|e| panic!("read {relative}: {e}"));
    source(relative, &text)
}

fn files_under(dir: &str, extension: &str) -> Vec<Source> {
    let mut pending = vec![PathBuf::from(dir)];
    let mut found = Vec::new();
    while let Some(at) = pending.pop() {
        for entry in std::fs::read_dir(root().join(&at)).unwrap_or_else(|e| panic!("list {}: {e}", at.display())) {
            let name = entry.expect("folder entry").file_name();
            let relative = at.join(&name);
            if root().join(&relative).is_dir() {
                pending.push(relative);
            } else if relative.extension().is_some_and(|e| e == extension) {
                found.push(relative.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    found.sort();
    found.iter().map(|p| read(p)).collect()
}

fn docs() -> Vec<Source> {
    let mut docs = vec![read("README.md"), read("ARCHITECTURE.md")];
    docs.extend(files_under("docs", "md"));
    docs
}

fn assert_tidy(what: &str, problems: Vec<String>) {
    assert!(problems.is_empty(), "{what}:\n{}", problems.join("\n"));
}

#[test]
fn imports_follow_the_dependency_table() {
    let (architecture, cargo) = (read("ARCHITECTURE.md").text, read("Cargo.toml").text);
    assert_tidy("imports against the table", check_dependencies(&architecture, &cargo, &files_under("src", "rs")));
}

#[test]
fn third_party_crates_stay_in_their_files() {
    let (architecture, cargo) = (read("ARCHITECTURE.md").text, read("Cargo.toml").text);
    assert_tidy("third-party crates", check_confinements(&architecture, &cargo, &files_under("src", "rs")));
}

#[test]
fn every_source_file_opens_with_a_module_doc() {
    assert_tidy("module docs", check_module_docs(&files_under("src", "rs")));
}

#[test]
fn every_path_a_doc_names_exists() {
    let exists = |relative: &str| root().join(relative).exists();
    assert_tidy("paths in docs", check_doc_paths(&docs(), &exists));
}

// Tokens: just enough of Rust's lexer to tell code from comments, strings and characters.

#[derive(Clone, Debug)]
struct Token {
    text: String,
    line: usize,
}

fn is_ident_start(c: char) -> bool {
    c.is_alphabetic() || c == '_'
}

fn is_ident_char(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn is_ident(text: &str) -> bool {
    let text = text.strip_prefix('$').unwrap_or(text);
    text.chars().next().is_some_and(is_ident_start)
}

/// Identifiers (`$crate` as one), `::`, and every other character on its own; comments,
/// string and character literals, lifetimes and numbers are dropped.
fn tokens(text: &str) -> Vec<Token> {
    let s: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let (mut i, mut line) = (0, 1);
    while i < s.len() {
        let (c, next) = (s[i], s.get(i + 1).copied());
        if c == '\n' {
            line += 1;
            i += 1;
        } else if c.is_whitespace() {
            i += 1;
        } else if c == '/' && next == Some('/') {
            while i < s.len() && s[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i = skip_block_comment(&s, i, &mut line);
        } else if c == '"' {
            i = skip_quoted(&s, i, &mut line);
        } else if c == '\'' {
            i = skip_char_or_lifetime(&s, i, &mut line);
        } else if is_ident_start(c) || (c == '$' && next.is_some_and(is_ident_start)) {
            let start = i;
            i += 1;
            while i < s.len() && is_ident_char(s[i]) {
                i += 1;
            }
            let word: String = s[start..i].iter().collect();
            i = word_or_literal(&s, i, word, &mut line, &mut out);
        } else if c.is_ascii_digit() {
            while i < s.len() && is_ident_char(s[i]) {
                i += 1;
            }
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

/// After a word at `s[..i]`: a literal it prefixes (`b"..."`, `r#"..."#`, `b'x'`), a raw
/// identifier (`r#type`), or the word itself.
fn word_or_literal(s: &[char], i: usize, word: String, lines: &mut usize, out: &mut Vec<Token>) -> usize {
    let (at, line) = (s.get(i).copied(), *lines);
    let after_hashes = s[i..].iter().find(|&&c| c != '#').copied();
    match (word.as_str(), at) {
        ("b" | "c", Some('"')) | ("b", Some('\'')) => skip_quoted(s, i, lines),
        ("r" | "br" | "cr", Some('"')) => skip_raw(s, i, lines),
        ("r" | "br" | "cr", Some('#')) if after_hashes == Some('"') => skip_raw(s, i, lines),
        ("r", Some('#')) => {
            let mut j = i + 1;
            while j < s.len() && is_ident_char(s[j]) {
                j += 1;
            }
            out.push(Token { text: s[i + 1..j].iter().collect(), line });
            j
        }
        _ => {
            out.push(Token { text: word, line });
            i
        }
    }
}

fn skip_block_comment(s: &[char], mut i: usize, line: &mut usize) -> usize {
    let mut depth = 0;
    while i < s.len() {
        match (s[i], s.get(i + 1)) {
            ('/', Some('*')) => {
                depth += 1;
                i += 2;
            }
            ('*', Some('/')) => {
                depth -= 1;
                i += 2;
                if depth == 0 {
                    return i;
                }
            }
            (c, _) => {
                *line += usize::from(c == '\n');
                i += 1;
            }
        }
    }
    i
}

/// From the opening quote (`"` or `'`) to past the closing one, escapes included.
fn skip_quoted(s: &[char], open: usize, line: &mut usize) -> usize {
    let mut i = open + 1;
    while i < s.len() {
        match s[i] {
            '\\' => i += 2,
            c if c == s[open] => return i + 1,
            c => {
                *line += usize::from(c == '\n');
                i += 1;
            }
        }
    }
    i
}

/// From the first `#` or `"` after `r` to past the closing `"` and as many `#`.
fn skip_raw(s: &[char], mut i: usize, line: &mut usize) -> usize {
    let hashes = s[i..].iter().take_while(|&&c| c == '#').count();
    i += hashes + 1;
    while i < s.len() {
        if s[i] == '"' && s[i + 1..].iter().take(hashes).filter(|&&c| c == '#').count() == hashes {
            return i + 1 + hashes;
        }
        *line += usize::from(s[i] == '\n');
        i += 1;
    }
    i
}

/// `'x'` and `'\n'` are characters; `'a` and `'outer` are lifetimes and labels.
fn skip_char_or_lifetime(s: &[char], i: usize, line: &mut usize) -> usize {
    if s.get(i + 1) == Some(&'\\') {
        skip_quoted(s, i, line)
    } else if s.get(i + 2) == Some(&'\'') {
        i + 3
    } else {
        let mut j = i + 1;
        while j < s.len() && is_ident_char(s[j]) {
            j += 1;
        }
        j
    }
}

// Paths: what a file writes to reach other modules and crates.

#[derive(Clone, Debug)]
struct Written {
    /// As written, `use` trees expanded to their leaves (`{self, ...}` gives the prefix).
    segments: Vec<String>,
    line: usize,
    /// The inline modules (`mod name { ... }`) the path sits in.
    scope: Vec<String>,
}

impl Written {
    fn text(&self) -> String {
        self.segments.join("::")
    }
}

fn text_at(tokens: &[Token], i: usize) -> &str {
    tokens.get(i).map_or("", |t| t.text.as_str())
}

/// Every path of `text` outside comments, strings and `#[cfg(test)]` items: `use` leaves,
/// `extern crate` names, and inline paths of at least two segments.
fn written_paths(text: &str) -> Vec<Written> {
    let toks = tokens(text);
    let mut out = Vec::new();
    let mut scopes: Vec<(String, usize)> = Vec::new();
    let (mut depth, mut opening_mod, mut i) = (0usize, None, 0);
    while i < toks.len() {
        let at = |k: usize| text_at(&toks, i + k);
        let scope: Vec<String> = scopes.iter().map(|(name, _)| name.clone()).collect();
        if ["#", "[", "cfg", "(", "test", ")", "]"].iter().enumerate().all(|(k, t)| at(k) == *t) {
            i = skip_item(&toks, i + 7);
        } else if at(0) == "{" {
            depth += 1;
            if let Some(name) = opening_mod.take() {
                scopes.push((name, depth));
            }
            i += 1;
        } else if at(0) == "}" {
            if scopes.last().is_some_and(|(_, d)| *d == depth) {
                scopes.pop();
            }
            depth = depth.saturating_sub(1);
            i += 1;
        } else if at(0) == "mod" && is_ident(at(1)) && at(2) == "{" {
            opening_mod = Some(at(1).to_string());
            i += 2;
        } else if at(0) == "use" {
            i = use_tree(&toks, i + 1, Vec::new(), &scope, &mut out);
            while i < toks.len() && toks[i].text != ";" {
                i += 1;
            }
        } else if at(0) == "extern" && at(1) == "crate" && is_ident(at(2)) {
            out.push(Written { segments: vec![at(2).to_string()], line: toks[i + 2].line, scope });
            i += 3;
        } else if is_ident(at(0)) && at(1) == "::" && (i == 0 || text_at(&toks, i - 1) != "::") {
            let mut segments = vec![at(0).to_string()];
            let mut j = i + 1;
            while text_at(&toks, j) == "::" && is_ident(text_at(&toks, j + 1)) {
                segments.push(toks[j + 1].text.clone());
                j += 2;
            }
            out.push(Written { segments, line: toks[j - 1].line, scope });
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// Past the item after an attribute: to its `;`, or past its braced body.
fn skip_item(toks: &[Token], mut i: usize) -> usize {
    let mut nesting = 0i32;
    while i < toks.len() {
        match toks[i].text.as_str() {
            "(" | "[" => nesting += 1,
            ")" | "]" => nesting -= 1,
            ";" if nesting == 0 => return i + 1,
            "{" if nesting == 0 => {
                let mut braces = 0;
                while i < toks.len() {
                    match toks[i].text.as_str() {
                        "{" => braces += 1,
                        "}" => braces -= 1,
                        _ => {}
                    }
                    i += 1;
                    if braces == 0 {
                        return i;
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    i
}

/// One use tree from `toks[i]`, its leaves pushed onto `out` under `prefix`; returns where
/// the tree ends (at its `,`, `}` or `;`).
fn use_tree(toks: &[Token], mut i: usize, mut prefix: Vec<String>, scope: &[String], out: &mut Vec<Written>) -> usize {
    let leaf = |segments: Vec<String>, line: usize, out: &mut Vec<Written>| {
        if !segments.is_empty() {
            out.push(Written { segments, line, scope: scope.to_vec() });
        }
    };
    while i < toks.len() {
        let (text, line) = (toks[i].text.as_str(), toks[i].line);
        match text {
            "::" => i += 1,
            "*" => {
                leaf(prefix, line, out);
                return i + 1;
            }
            "{" => {
                i += 1;
                while i < toks.len() && toks[i].text != "}" {
                    let next = use_tree(toks, i, prefix.clone(), scope, out);
                    if next == i {
                        // Not a use tree (code that would not compile): leave it to the caller.
                        return i;
                    }
                    i = next;
                    if text_at(toks, i) == "," {
                        i += 1;
                    }
                }
                return i + 1;
            }
            _ if is_ident(text) => {
                // `self` inside a group names the group's prefix.
                if text != "self" || prefix.is_empty() {
                    prefix.push(text.to_string());
                }
                i += 1;
                if text_at(toks, i) == "as" {
                    i += 2;
                }
                if text_at(toks, i) != "::" {
                    leaf(prefix, line, out);
                    return i;
                }
            }
            _ => return i,
        }
    }
    i
}

// Modules.

enum Role {
    /// `src/lib.rs`, which only declares the modules.
    Root,
    Binary,
    /// The module path of the file (`src/planning/rrt.rs` is `planning::rrt`).
    Library(Vec<String>),
}

fn role(path: &str) -> Role {
    let relative = path.strip_prefix("src/").unwrap_or(path);
    if relative == "lib.rs" {
        return Role::Root;
    }
    if relative == "main.rs" || relative.starts_with("cli/") {
        return Role::Binary;
    }
    let mut module: Vec<String> = relative.trim_end_matches(".rs").split('/').map(String::from).collect();
    if module.len() > 1 && module.last().is_some_and(|m| m == "mod") {
        module.pop();
    }
    Role::Library(module)
}

fn library_modules(sources: &[Source]) -> BTreeSet<String> {
    sources
        .iter()
        .filter_map(|s| match role(&s.path) {
            Role::Library(module) => Some(module[0].clone()),
            _ => None,
        })
        .collect()
}

/// The path from the crate root that `segments` names from inside `here`, if it is one of
/// ours (`crate::`, `$crate::`, `super::`, `self::`).
fn from_root(here: &[String], segments: &[String]) -> Option<Vec<String>> {
    match segments[0].as_str() {
        "crate" | "$crate" => Some(segments[1..].to_vec()),
        "super" | "self" => {
            let mut at = here.to_vec();
            let climbs = segments.iter().take_while(|s| *s == "super" || *s == "self").count();
            for s in &segments[..climbs] {
                if s == "super" {
                    at.pop()?;
                }
            }
            at.extend_from_slice(&segments[climbs..]);
            Some(at)
        }
        _ => None,
    }
}

// The tables of ARCHITECTURE.md.

/// A name in a table, without its note: `planning` of `planning (rays)`, `dsl::is_name`.
#[derive(Clone, Debug)]
struct Item {
    segments: Vec<String>,
    note: Option<String>,
}

#[derive(Clone, Debug)]
struct Line {
    number: usize,
    left: Vec<Item>,
    right: Vec<Item>,
}

/// The lines of the first fenced block after `heading`, numbered from 1, or why there is none.
fn fenced_block<'a>(md: &'a str, heading: &str) -> Result<Vec<(usize, &'a str)>, String> {
    let lines: Vec<&str> = md.lines().collect();
    let start =
        lines.iter().position(|l| l.trim() == heading).ok_or(format!("ARCHITECTURE.md has no heading `{heading}`"))?;
    let open = (start + 1..lines.len())
        .take_while(|&k| !lines[k].starts_with('#'))
        .find(|&k| lines[k].trim_start().starts_with("```"))
        .ok_or(format!("ARCHITECTURE.md:{}: no fenced block under `{heading}`", start + 1))?;
    Ok((open + 1..lines.len())
        .take_while(|&k| !lines[k].trim_start().starts_with("```"))
        .map(|k| (k + 1, lines[k]))
        .filter(|(_, l)| !l.trim().is_empty())
        .collect())
}

/// Splits at commas outside parentheses; a parenthesized note belongs to the name before it.
fn items(text: &str) -> Result<Vec<Item>, String> {
    let mut pieces = vec![String::new()];
    let mut depth = 0i32;
    for c in text.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth -= 1,
            _ => {}
        }
        match (c, depth) {
            (',', 0) => pieces.push(String::new()),
            _ => pieces.last_mut().expect("one piece at least").push(c),
        }
    }
    let mut found = Vec::new();
    for piece in pieces {
        let (name, note) = match piece.split_once('(') {
            Some((name, rest)) => (name.trim(), Some(rest.trim_end().trim_end_matches(')').trim().to_string())),
            None => (piece.trim(), None),
        };
        if name.is_empty() && note.is_some() {
            continue;
        }
        let segments: Vec<String> = name.split("::").map(String::from).collect();
        let fine = |s: &String| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "_-/.".contains(c));
        if !segments.iter().all(fine) {
            return Err(format!("`{}` is neither a name, a path nor a note in parentheses", piece.trim()));
        }
        found.push(Item { segments, note });
    }
    Ok(found)
}

fn table(md: &str, heading: &str) -> Result<Vec<Line>, Vec<String>> {
    let block = fenced_block(md, heading).map_err(|e| vec![e])?;
    let mut lines = Vec::new();
    let mut problems = Vec::new();
    for (number, text) in block {
        let parsed = match text.split(ARROW).collect::<Vec<_>>()[..] {
            [left, right] => items(left).and_then(|left| Ok(Line { number, left, right: items(right)? })),
            _ => Err(format!("a row is `NAMES {ARROW} ENTRIES`, with one arrow")),
        };
        match parsed {
            Ok(line) => lines.push(line),
            Err(e) => problems.push(format!("ARCHITECTURE.md:{number}: {e}")),
        }
    }
    if problems.is_empty() { Ok(lines) } else { Err(problems) }
}

/// The crates `[dependencies]` names, as code writes them (`urdf-rs` is `urdf_rs`).
fn dependencies(cargo_toml: &str) -> BTreeSet<String> {
    let mut section = String::new();
    let mut names = BTreeSet::new();
    for line in cargo_toml.lines().map(str::trim) {
        if line.starts_with('[') {
            section = line.to_string();
            if let Some(name) = line.strip_prefix("[dependencies.").and_then(|l| l.strip_suffix(']')) {
                names.insert(code_name(name));
            }
        } else if section == "[dependencies]"
            && !line.starts_with('#')
            && let Some((name, _)) = line.split_once('=')
        {
            names.insert(code_name(name.trim()));
        }
    }
    names
}

fn code_name(crate_name: &str) -> String {
    crate_name.replace('-', "_")
}

// Check 1: imports against the dependency table.

/// A row entry, and whether some file of the module uses it.
struct Allowed {
    segments: Vec<String>,
    line: usize,
    used: bool,
}

/// The rows by module (the binary under `main`), every line of a module adding to its row.
struct Rows {
    allowed: BTreeMap<String, Vec<Allowed>>,
    first_line: BTreeMap<String, usize>,
    binary_name: Option<String>,
}

impl Rows {
    fn mark_crate_used(&mut self, module: &str, first: &str) {
        for a in self.allowed.get_mut(module).into_iter().flatten() {
            if a.segments.len() == 1 && a.segments[0] == first {
                a.used = true;
            }
        }
    }

    fn label(&self, module: &str) -> String {
        let name = if module == "main" { self.binary_name.as_deref().unwrap_or("main") } else { module };
        match self.first_line.get(module) {
            Some(line) => format!("the `{name} {ARROW}` row (ARCHITECTURE.md line {line})"),
            None => format!("a `{name} {ARROW}` row"),
        }
    }
}

fn rows(lines: &[Line], modules: &BTreeSet<String>, crates: &BTreeSet<String>, problems: &mut Vec<String>) -> Rows {
    let mut rows = Rows { allowed: BTreeMap::new(), first_line: BTreeMap::new(), binary_name: None };
    for line in lines {
        for head in &line.left {
            let name = head.segments.join("::");
            let module = if BINARY_ROWS.contains(&name.as_str()) {
                rows.binary_name.get_or_insert(name.clone());
                "main".to_string()
            } else if modules.contains(&name) {
                name.clone()
            } else {
                problems.push(format!(
                    "ARCHITECTURE.md:{}: a row for `{name}`, which is no module under src/ (nor the binary, `main` or `cli`)",
                    line.number
                ));
                continue;
            };
            rows.first_line.entry(module.clone()).or_insert(line.number);
            for entry in &line.right {
                let first = &entry.segments[0];
                let a_crate = entry.segments.len() == 1 && crates.contains(&code_name(first));
                if BINARY_ROWS.contains(&first.as_str()) {
                    problems.push(format!("ARCHITECTURE.md:{}: `{first}` is the binary: nothing uses it", line.number));
                } else if !modules.contains(first) && !a_crate {
                    problems.push(format!(
                        "ARCHITECTURE.md:{}: the `{name}` row names `{}`, which is neither a module under src/ nor a dependency in Cargo.toml",
                        line.number,
                        entry.segments.join("::")
                    ));
                } else {
                    let segments =
                        if modules.contains(first) { entry.segments.clone() } else { vec![code_name(first)] };
                    rows.allowed.entry(module.clone()).or_default().push(Allowed {
                        segments,
                        line: line.number,
                        used: false,
                    });
                }
            }
        }
    }
    rows
}

/// Checks what every file under `src/` imports from other modules against the dependency
/// table in `architecture`; `cargo_toml` tells crates named in the table from mistakes.
fn check_dependencies(architecture: &str, cargo_toml: &str, sources: &[Source]) -> Vec<String> {
    let lines = match table(architecture, DEPENDENCY_HEADING) {
        Ok(lines) => lines,
        Err(problems) => return problems,
    };
    let (modules, crates) = (library_modules(sources), dependencies(cargo_toml));
    let mut problems = Vec::new();
    let rows = rows(&lines, &modules, &crates, &mut problems);
    let mut imports = Imports { modules: &modules, rows, problems, reported: BTreeSet::new() };
    for s in sources {
        let (module, here) = match role(&s.path) {
            Role::Root => continue,
            Role::Binary => ("main".to_string(), Vec::new()),
            Role::Library(here) => (here[0].clone(), here),
        };
        if !imports.rows.first_line.contains_key(&module) {
            let label = imports.rows.label(&module);
            imports
                .problems
                .push(format!("{}: its module `{module}` has no row in the dependency table: add {label}", s.path));
            continue;
        }
        for path in written_paths(&s.text) {
            let target = if module == "main" {
                (path.segments[0] == "skillasm").then(|| path.segments[1..].to_vec())
            } else {
                let inside: Vec<String> = here.iter().chain(&path.scope).cloned().collect();
                from_root(&inside, &path.segments)
            };
            match target {
                Some(target) if !target.is_empty() && target[0] != module => {
                    imports.check(&s.path, &path, &module, &target);
                }
                Some(_) => {}
                None => imports.rows.mark_crate_used(&module, &path.segments[0]),
            }
        }
    }
    let Imports { rows, mut problems, .. } = imports;
    for (module, allowed) in &rows.allowed {
        for a in allowed.iter().filter(|a| !a.used) {
            let name = if module == "main" { rows.binary_name.as_deref().unwrap_or("main") } else { module };
            problems.push(format!(
                "ARCHITECTURE.md:{}: the `{name}` row names `{}`, but no file of {name} uses it: take it off the row",
                a.line,
                a.segments.join("::")
            ));
        }
    }
    problems
}

/// What the import check carries from file to file.
struct Imports<'a> {
    modules: &'a BTreeSet<String>,
    rows: Rows,
    problems: Vec<String>,
    /// File, line and module already reported, so a `use` group names a missing module once.
    reported: BTreeSet<(String, usize, String)>,
}

impl Imports<'_> {
    fn check(&mut self, file: &str, path: &Written, module: &str, target: &[String]) {
        let at = format!("{file}:{}: `{}`", path.line, path.text());
        let label = self.rows.label(module);
        let name = if module == "main" { "the binary" } else { module };
        if BINARY_ROWS.contains(&target[0].as_str()) {
            self.problems.push(format!("{at}: nothing in the library uses the binary"));
            return;
        }
        if !self.modules.contains(&target[0]) {
            self.problems.push(format!("{at}: `{}` is no module under src/: name the module that owns it", target[0]));
            return;
        }
        let allowed = self.rows.allowed.entry(module.to_string()).or_default();
        let mut same_module = allowed.iter_mut().filter(|a| a.segments[0] == target[0]).peekable();
        if same_module.peek().is_none() {
            if self.reported.insert((file.to_string(), path.line, target[0].clone())) {
                self.problems.push(format!(
                    "{at}: {name} may not use `{}`: add it to {label} if the dependency is meant, or reach it through a module the row names",
                    target[0]
                ));
            }
            return;
        }
        let mut matched = false;
        let mut only = Vec::new();
        for a in same_module {
            if target.starts_with(&a.segments) {
                a.used = true;
                matched = true;
            }
            only.push(format!("`{}`", a.segments.join("::")));
        }
        if !matched {
            self.problems.push(format!(
                "{at}: {name} may use `{}` only as {}: add `{}` to {label} if it is meant",
                target[0],
                only.join(", "),
                target.join("::")
            ));
        }
    }
}

// Check 2: third-party crates in their files.

struct Confinement {
    code_name: String,
    places: Vec<String>,
    line: usize,
}

fn confinements(architecture: &str, crates: &BTreeSet<String>) -> Result<Vec<Confinement>, Vec<String>> {
    let mut found = Vec::new();
    let mut problems = Vec::new();
    for line in table(architecture, CONFINEMENT_HEADING)? {
        let places: Vec<String> = line.right.iter().map(|p| p.segments.join("::")).collect();
        for place in places.iter().filter(|p| !p.starts_with("src/")) {
            problems.push(format!("ARCHITECTURE.md:{}: `{place}` is not a path under src/", line.number));
        }
        for krate in &line.left {
            let name = krate.segments.join("::");
            let not_yet = krate.note.as_deref() == Some(NOT_YET);
            match (crates.contains(&code_name(&name)), not_yet) {
                (false, false) => problems.push(format!(
                    "ARCHITECTURE.md:{}: `{name}` is no dependency in Cargo.toml; mark it `({NOT_YET})` if it is to come",
                    line.number
                )),
                (true, true) => problems.push(format!(
                    "ARCHITECTURE.md:{}: `{name}` is a dependency now: drop its `({NOT_YET})`",
                    line.number
                )),
                _ => found.push(Confinement { code_name: code_name(&name), places: places.clone(), line: line.number }),
            }
        }
    }
    if problems.is_empty() { Ok(found) } else { Err(problems) }
}

/// Checks that every confined crate of the list in `architecture` is used only in its files.
fn check_confinements(architecture: &str, cargo_toml: &str, sources: &[Source]) -> Vec<String> {
    let confined = match confinements(architecture, &dependencies(cargo_toml)) {
        Ok(confined) => confined,
        Err(problems) => return problems,
    };
    let mut problems = Vec::new();
    for s in sources {
        for path in written_paths(&s.text) {
            let Some(c) = confined.iter().find(|c| c.code_name == path.segments[0]) else { continue };
            let inside = |place: &String| match place.strip_suffix('/') {
                Some(folder) => s.path.starts_with(&format!("{folder}/")),
                None => s.path == *place,
            };
            if !c.places.iter().any(inside) {
                problems.push(format!(
                    "{}:{}: `{}`: {} stays in {} (ARCHITECTURE.md line {}): wrap it there and use our types",
                    s.path,
                    path.line,
                    path.text(),
                    c.code_name,
                    c.places.join(", "),
                    c.line
                ));
            }
        }
    }
    problems
}

// Check 3: module docs.

fn check_module_docs(sources: &[Source]) -> Vec<String> {
    sources
        .iter()
        .filter(|s| !s.text.lines().next().is_some_and(|l| l.starts_with("//!")))
        .map(|s| format!("{}:1: opens without a `//!` line saying what the file is for", s.path))
        .collect()
}

// Check 4: paths named in docs.

/// The code spans and link targets of `md` outside fenced blocks, with their lines; a code
/// span may break across lines within a paragraph, as Markdown allows.
fn spans_and_links(md: &str) -> Vec<(usize, String, bool)> {
    let mut found = Vec::new();
    let mut paragraph: Vec<(usize, &str)> = Vec::new();
    let mut fenced = false;
    for (k, line) in md.lines().chain([""]).enumerate() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
        }
        if fenced || line.trim().is_empty() || line.trim_start().starts_with("```") {
            paragraph_spans(&paragraph, &mut found);
            paragraph.clear();
        } else {
            paragraph.push((k + 1, line));
        }
    }
    found
}

fn paragraph_spans(paragraph: &[(usize, &str)], found: &mut Vec<(usize, String, bool)>) {
    let Some(&(first_line, _)) = paragraph.first() else { return };
    let text: Vec<&str> = paragraph.iter().map(|(_, l)| *l).collect();
    let text = text.join("\n");
    let line_of = |offset: usize| first_line + text[..offset].matches('\n').count();
    let mut offset = 0;
    for (k, piece) in text.split('`').enumerate() {
        if k % 2 == 1 {
            found.push((line_of(offset), piece.to_string(), false));
        } else {
            let mut rest = piece;
            while let Some(at) = rest.find("](") {
                let target = &rest[at + 2..];
                let end = target.find([')', ' ']).unwrap_or(target.len());
                let start = offset + (piece.len() - rest.len()) + at;
                found.push((line_of(start), target[..end].to_string(), true));
                rest = &target[end..];
            }
        }
        offset += piece.len() + 1;
    }
}

/// `{a,b}` groups expanded: `tests/data/{ok,err}` is two paths.
fn expand_braces(path: &str) -> Vec<String> {
    let (Some(open), Some(close)) = (path.find('{'), path.find('}')) else { return vec![path.to_string()] };
    if close < open {
        return vec![path.to_string()];
    }
    path[open + 1..close]
        .split(',')
        .flat_map(|alternative| expand_braces(&format!("{}{alternative}{}", &path[..open], &path[close + 1..])))
        .collect()
}

/// The repository paths `doc` names, relative to the repository. Links are relative to the
/// doc. A code span is a path when it has a `/`, and starts at a folder of the repository or
/// of `src/` (`dsl/parse.rs`) or ends in a file name with an extension; spans with spaces or a
/// colon (`package://`), placeholders (`<stage>`, `...`), paths outside the repository (`../`)
/// and `GENERATED` paths are skipped, and globs are checked up to their folder.
fn named_paths(doc: &Source, exists: &dyn Fn(&str) -> bool) -> Vec<(usize, String)> {
    let folder = doc.path.rsplit_once('/').map_or("", |(folder, _)| folder);
    let mut paths = Vec::new();
    for (line, text, link) in spans_and_links(&doc.text) {
        let text = if link { text.split('#').next().unwrap_or("") } else { text.as_str() };
        let skipped = text.is_empty()
            || text.contains(char::is_whitespace)
            || text.contains(':')
            || text.contains(['<', '>'])
            || text.contains("...")
            || GENERATED.iter().any(|g| text.starts_with(g));
        if skipped {
            continue;
        }
        if link {
            paths.extend(within_repository(&format!("{folder}/{text}")).map(|path| (line, path)));
            continue;
        }
        if !text.contains('/') || text.starts_with(['/', '~', '.']) {
            continue;
        }
        for path in expand_braces(text) {
            let path = match path.split('/').position(|c| c.contains(['*', '?'])) {
                Some(glob) => path.split('/').take(glob).collect::<Vec<_>>().join("/"),
                None => path.trim_end_matches('/').to_string(),
            };
            let first = path.split('/').next().unwrap_or("");
            let has_extension = path.rsplit('/').next().is_some_and(|name| name.contains('.'));
            if exists(first) || exists(&format!("src/{first}")) || has_extension {
                paths.push((line, path));
            }
        }
    }
    paths
}

/// `path` with `.` and `..` resolved, or `None` when it climbs out of the repository.
fn within_repository(path: &str) -> Option<String> {
    let mut kept: Vec<&str> = Vec::new();
    for component in path.split('/') {
        match component {
            "" | "." => {}
            ".." => {
                kept.pop()?;
            }
            name => kept.push(name),
        }
    }
    Some(kept.join("/"))
}

/// Checks that every path `docs` name exists, by `exists` on paths relative to the
/// repository; a code span may also be relative to `src/`.
fn check_doc_paths(docs: &[Source], exists: &dyn Fn(&str) -> bool) -> Vec<String> {
    let mut problems = Vec::new();
    for doc in docs {
        for (line, path) in named_paths(doc, exists) {
            if !exists(&path) && !exists(&format!("src/{path}")) {
                problems.push(format!("{}:{line}: `{path}` names no file or folder of the repository", doc.path));
            }
        }
    }
    problems
}

mod made_up {
    //! The checkers on invented trees: each rule fails where it should and passes where it
    //! should not fail.

    use super::*;

    const CARGO: &str = "[package]\nname = \"toy\"\n\n[dependencies]\npest = \"2\"\nurdf-rs = \"0.10\"\n\n[dev-dependencies]\nk = \"0.32\"\n";

    fn architecture(rows: &str, confined: &str) -> String {
        format!(
            "# Architecture\n\n## Which way dependencies run\n\nThe rule.\n\n```\n{rows}```\n\n{CONFINEMENT_HEADING}\n\n```\n{confined}```\n\n## Tests\n"
        )
    }

    const ROWS: &str = "main ──> app\napp ──> base\nbase ──> (nothing of ours)\n";

    fn legal() -> Vec<Source> {
        vec![
            source("src/lib.rs", "//! toy\npub mod app;\npub mod base;\n"),
            source("src/main.rs", "//! cli\nuse skillasm::app::run;\nfn main() { run() }\n"),
            source("src/app/mod.rs", "//! app\nmod step;\nuse crate::base::Value;\npub fn run() {}\n"),
            source("src/app/step.rs", "//! a step\nuse super::run;\nuse super::super::base::Value;\n"),
            source("src/base.rs", "//! base\npub struct Value;\n"),
        ]
    }

    fn with(mut sources: Vec<Source>, path: &str, text: &str) -> Vec<Source> {
        sources.retain(|s| s.path != path);
        sources.push(source(path, text));
        sources
    }

    fn dependency_problems(rows: &str, sources: &[Source]) -> Vec<String> {
        check_dependencies(&architecture(rows, ""), CARGO, sources)
    }

    #[test]
    fn a_legal_tree_passes() {
        assert_eq!(dependency_problems(ROWS, &legal()), Vec::<String>::new());
    }

    #[test]
    fn an_import_against_the_table_fails_naming_file_line_import_and_row() {
        let tree = with(legal(), "src/base.rs", "//! base\n\nuse crate::app::run;\n");
        let problems = dependency_problems(ROWS, &tree);
        assert_eq!(
            problems,
            [format!(
                "src/base.rs:3: `crate::app::run`: base may not use `app`: add it to the `base {ARROW}` row (ARCHITECTURE.md line 10) if the dependency is meant, or reach it through a module the row names"
            )]
        );
        // `super` of a top-level module is the crate root; a group names a missing module once.
        let tree = with(legal(), "src/base.rs", "//! base\nuse super::app::{run, Other};\n");
        let problems = dependency_problems(ROWS, &tree);
        assert_eq!(problems.len(), 1, "{problems:#?}");
        assert!(problems[0].starts_with("src/base.rs:2: `super::app::run`: base may not use `app`"), "{problems:#?}");
    }

    #[test]
    fn inline_paths_group_leaves_and_super_super_count() {
        let rows = "main ──> app\napp ──> (nothing)\nbase ──> (nothing)\n";
        let tree =
            with(legal(), "src/app/mod.rs", "//! app\nmod step;\npub fn run() { let _ = crate::base::Value; }\n");
        let tree = with(tree, "src/app/step.rs", "//! a step\nuse super::{run, super::base::Value};\n");
        let problems = dependency_problems(rows, &tree);
        assert_eq!(problems.len(), 2, "{problems:#?}");
        assert!(
            problems[0].starts_with("src/app/mod.rs:3: `crate::base::Value`: app may not use `base`"),
            "{problems:#?}"
        );
        assert!(problems[1].starts_with("src/app/step.rs:2: `super::super::base::Value`"), "{problems:#?}");
    }

    #[test]
    fn comments_strings_and_unit_tests_do_not_count() {
        let base = "//! base, not `crate::app`\n// use crate::app;\n/* crate::app::run /* nested */ */\n\
                    const S: &str = \"crate::app::run\";\nconst R: &str = r#\"use crate::app;\"#;\nconst C: char = '\"';\n\
                    fn f<'a>(x: &'a str) -> &'a str { x }\n#[cfg(test)]\nmod tests {\n    use crate::app::run;\n}\n";
        let tree = with(legal(), "src/base.rs", base);
        assert_eq!(dependency_problems(ROWS, &tree), Vec::<String>::new());
        let after = format!("{base}fn g() {{ crate::app::run() }}\n");
        let problems = dependency_problems(ROWS, &with(legal(), "src/base.rs", &after));
        assert_eq!(problems.len(), 1, "{problems:#?}");
        assert!(problems[0].starts_with("src/base.rs:12: `crate::app::run`"), "{problems:#?}");
    }

    #[test]
    fn an_item_entry_allows_that_item_only() {
        let rows = "main ──> app\napp ──> base::Value\nbase ──> (nothing)\n";
        assert_eq!(dependency_problems(rows, &legal()), Vec::<String>::new());
        let tree = with(legal(), "src/app/step.rs", "//! a step\nuse crate::base::{Value, Other};\n");
        let problems = dependency_problems(rows, &tree);
        assert_eq!(
            problems,
            [format!(
                "src/app/step.rs:2: `crate::base::Other`: app may use `base` only as `base::Value`: add `base::Other` to the `app {ARROW}` row (ARCHITECTURE.md line 9) if it is meant"
            )]
        );
    }

    #[test]
    fn the_binary_is_checked_under_main_or_cli() {
        let tree = with(legal(), "src/main.rs", "//! cli\nuse skillasm::{app::run, base::Value};\nfn main() {}\n");
        let problems = dependency_problems(ROWS, &tree);
        assert_eq!(problems.len(), 1, "{problems:#?}");
        assert!(problems[0].starts_with("src/main.rs:2: `skillasm::base::Value`: the binary may not use `base`"));
        let rows = "cli ──> app, base\napp ──> base\nbase ──> (nothing)\n";
        let tree = with(tree, "src/cli/run.rs", "//! run\nuse crate::cli::args;\nuse skillasm::app;\n");
        assert_eq!(dependency_problems(rows, &tree), Vec::<String>::new());
        let tree = with(tree, "src/base.rs", "//! base\nuse crate::cli::args;\n");
        assert!(dependency_problems(rows, &tree)[0].contains("nothing in the library uses the binary"));
    }

    #[test]
    fn stale_rows_and_entries_fail() {
        let rows =
            "main ──> app, base\napp ──> base\nbase ──> app\nghost ──> base\nbase ──> pest, urdf-rs, k, nowhere\n";
        let tree = with(legal(), "src/base.rs", "//! base\nuse pest::Parser;\n");
        let problems = dependency_problems(rows, &tree);
        let lines: Vec<&str> = problems.iter().map(|p| p.split(": ").next().unwrap_or("")).collect();
        let expected = ["ARCHITECTURE.md:11", "ARCHITECTURE.md:12", "ARCHITECTURE.md:12", "ARCHITECTURE.md:10"];
        assert_eq!(lines, [&expected[..], &["ARCHITECTURE.md:12", "ARCHITECTURE.md:8"]].concat(), "{problems:#?}");
        assert!(problems[0].contains("a row for `ghost`"));
        assert!(problems[1].contains("names `k`, which is neither a module"), "dev-dependencies are not the library's");
        assert!(problems[2].contains("names `nowhere`"));
        assert!(problems[3].contains("the `base` row names `app`, but no file of base uses it"));
        assert!(problems[4].contains("names `urdf_rs`, but no file of base uses it"));
        assert!(problems[5].contains("the `main` row names `base`, but no file of main uses it"));
    }

    #[test]
    fn a_module_without_a_row_fails() {
        let tree = with(legal(), "src/extra.rs", "//! extra\n");
        let problems = dependency_problems(ROWS, &tree);
        assert_eq!(
            problems,
            [format!("src/extra.rs: its module `extra` has no row in the dependency table: add a `extra {ARROW}` row")]
        );
    }

    #[test]
    fn a_malformed_table_fails() {
        let problems = dependency_problems("main ──> app ──> base\napp base\nbase ──> a b\n", &legal());
        assert_eq!(problems.len(), 3, "{problems:#?}");
        assert!(problems.iter().all(|p| p.starts_with("ARCHITECTURE.md:")));
        let problems = check_dependencies("# Architecture\n", CARGO, &legal());
        assert_eq!(problems, [format!("ARCHITECTURE.md has no heading `{DEPENDENCY_HEADING}`")]);
    }

    fn confinement_problems(confined: &str, sources: &[Source]) -> Vec<String> {
        check_confinements(&architecture(ROWS, confined), CARGO, sources)
    }

    #[test]
    fn third_party_crates_stay_in_their_files() {
        let confined =
            "pest ──> src/app/step.rs\nurdf-rs ──> src/base/\nrapier3d-f64 (not a dependency yet) ──> src/app/\n";
        let tree = with(legal(), "src/app/step.rs", "//! step\nuse pest::Parser;\n");
        let tree = with(tree, "src/base/urdf.rs", "//! urdf\nfn f() { urdf_rs::read_file(\"\"); }\n");
        assert_eq!(confinement_problems(confined, &tree), Vec::<String>::new());
        let tree = with(tree, "src/app/mod.rs", "//! app\n\nuse pest::{Parser, iterators::Pair};\n");
        let problems = confinement_problems(confined, &tree);
        assert_eq!(problems.len(), 2, "{problems:#?}");
        assert!(
            problems[0].starts_with(
                "src/app/mod.rs:3: `pest::Parser`: pest stays in src/app/step.rs (ARCHITECTURE.md line 16)"
            )
        );
    }

    #[test]
    fn the_confinement_list_names_real_crates() {
        let problems = confinement_problems(
            "pst ──> src/a.rs\npest (not a dependency yet) ──> src/a.rs\nk ──> tests/\n",
            &legal(),
        );
        assert_eq!(problems.len(), 4, "{problems:#?}");
        assert!(problems[0].contains("`pst` is no dependency"));
        assert!(problems[1].contains("`pest` is a dependency now"));
        assert!(problems[2].contains("`tests/` is not a path under src/"));
        assert!(problems[3].contains("`k` is no dependency"), "dev-dependencies are not the library's");
    }

    #[test]
    fn every_file_opens_with_a_module_doc() {
        let tree = with(legal(), "src/app/step.rs", "/// not a module doc\nuse super::run;\n");
        assert_eq!(check_module_docs(&legal()), Vec::<String>::new());
        assert_eq!(
            check_module_docs(&tree),
            ["src/app/step.rs:1: opens without a `//!` line saying what the file is for".to_string()]
        );
    }

    #[test]
    fn docs_name_only_paths_that_exist() {
        let files = [
            "src",
            "src/app",
            "src/app/step.rs",
            "tests",
            "tests/data",
            "tests/data/ok",
            "tests/data/err",
            "docs/b.md",
            "README.md",
        ];
        let exists = |p: &str| files.contains(&p);
        let doc = "# Doc\n\n`src/app/step.rs`, `app/step.rs`, `tests/data/{ok,err}`, `tests/data/ok/*.asm`,\n\
                   `tests/data/<stage>/x.asm`, `m/s`, `package://PKG/REST`, `../shared/DESIGN.md`, `benches/fusion/.venv`,\n\
                   [b](b.md), [site](https://example.org/x.md), [up](../README.md), [out](../../x.md).\n\n```\nsrc/missing.rs `src/missing.rs`\n```\n\n\
                   `tests/data/{ok,gone}` and `src/app/\ngone.rs`, broken by a space, and `app/gone.rs` and [c](c.md#part) and `nowhere/x.rs`\n";
        let problems = check_doc_paths(&[source("docs/a.md", doc)], &exists);
        assert_eq!(
            problems,
            [
                "docs/a.md:11: `tests/data/gone` names no file or folder of the repository",
                "docs/a.md:12: `app/gone.rs` names no file or folder of the repository",
                "docs/a.md:12: `docs/c.md` names no file or folder of the repository",
                "docs/a.md:12: `nowhere/x.rs` names no file or folder of the repository",
            ]
        );
    }

    #[test]
    fn the_lexer_keeps_code_and_drops_literals() {
        let text = "let a = b'\"'; let s = br##\"x\"# crate::a\"##; r#type::f(); 'outer: loop {}\nlet c = '\\'';\ncrate::z::q();";
        let paths: Vec<(String, usize)> = written_paths(text).iter().map(|w| (w.text(), w.line)).collect();
        assert_eq!(paths, [("type::f".to_string(), 1), ("crate::z::q".to_string(), 3)]);
        // Text that is not Rust ends the scan instead of hanging it or panicking.
        let broken = written_paths("} use a::{b; crate::c::d } }} mod m { \"open r#\" '");
        assert_eq!(broken.iter().map(Written::text).collect::<Vec<_>>(), ["a::b", "crate::c::d"]);
    }
}

// The CLI stays thin: `main.rs` a screen long, every command handler short enough to read at
// once (issue 15); the work is in the library.

const MAIN_MAX_LINES: usize = 150;
const CLI_FN_MAX_LINES: usize = 80;

/// Every `fn` with a body in `text`: its name, first line and number of lines (signature to
/// closing brace), by the braces of the token stream (strings and comments hold none).
fn function_lengths(text: &str) -> Vec<(String, usize, usize)> {
    let toks = tokens(text);
    let mut out = Vec::new();
    for (i, t) in toks.iter().enumerate() {
        if t.text != "fn" || !toks.get(i + 1).is_some_and(|n| is_ident(&n.text)) {
            continue;
        }
        // The body opens at the first `{` before any `;` (a declaration without body).
        let Some(open) = toks[i..].iter().position(|t| t.text == "{" || t.text == ";").map(|k| i + k) else {
            continue;
        };
        if toks[open].text == ";" {
            continue;
        }
        let mut depth = 0usize;
        for close in &toks[open..] {
            match close.text.as_str() {
                "{" => depth += 1,
                "}" => depth -= 1,
                _ => {}
            }
            if depth == 0 {
                out.push((toks[i + 1].text.clone(), t.line, close.line + 1 - t.line));
                break;
            }
        }
    }
    out
}

fn check_cli_size(main: &Source, cli: &[Source]) -> Vec<String> {
    let mut problems = Vec::new();
    let lines = main.text.lines().count();
    if lines >= MAIN_MAX_LINES {
        problems
            .push(format!("{}: {lines} lines; keep it under {MAIN_MAX_LINES} (commands go in src/cli/)", main.path));
    }
    for file in cli {
        for (name, line, length) in function_lengths(&file.text) {
            if length > CLI_FN_MAX_LINES {
                problems.push(format!(
                    "{}:{line}: `fn {name}` is {length} lines; split it under {CLI_FN_MAX_LINES}, or move the work into the library",
                    file.path
                ));
            }
        }
    }
    problems
}

#[test]
fn main_is_a_screen_long_and_cli_functions_are_short() {
    assert_tidy("CLI size", check_cli_size(&read("src/main.rs"), &files_under("src/cli", "rs")));
}

#[test]
fn a_long_cli_function_or_main_is_found() {
    let long_body = "    let x = 1;\n".repeat(CLI_FN_MAX_LINES);
    let file = source("src/cli/x.rs", &format!("//! x\nfn short() {{ }}\n\npub fn long() {{\n{long_body}}}\n"));
    let main = source("src/main.rs", &"//! m\n".repeat(MAIN_MAX_LINES));
    let problems = check_cli_size(&main, &[file]);
    assert_eq!(problems.len(), 2, "{problems:?}");
    assert!(problems[0].starts_with("src/main.rs: 150 lines"), "{problems:?}");
    assert!(problems[1].starts_with("src/cli/x.rs:4: `fn long` is 82 lines"), "{problems:?}");
    // Braces in strings and comments do not count, nor do bodiless declarations.
    let tricky = source("src/cli/y.rs", "//! y\ntrait T { fn f(&self); }\nfn g() { let s = \"}}}{\"; // }\n}\n");
    assert_eq!(function_lengths(&tricky.text), vec![("g".to_string(), 3, 2)]);
    assert!(check_cli_size(&source("src/main.rs", "//! m\n"), &[tricky]).is_empty());
}
