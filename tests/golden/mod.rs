//! Golden files: expected output kept next to the tests' inputs under `tests/data`, compared
//! with what the code prints now, or rewritten from it when `UPDATE_EXPECT` is set (then review
//! the change with `git diff`). Every test file that has golden files goes through here, so
//! they all refresh the same way and fail with the same message.

// Each test binary compiles this module and uses a part of it.
#![allow(dead_code)]

use std::path::Path;

/// Set (to anything) to rewrite the golden files instead of comparing with them.
pub const UPDATE: &str = "UPDATE_EXPECT";

/// Compares `actual` with the golden file at `path` (relative to the crate's root), or
/// rewrites the file when `UPDATE_EXPECT` is set. Returns the mismatch, naming the file, so
/// that a test over a corpus can report every file that differs at once.
pub fn mismatch(path: impl AsRef<Path>, actual: &str) -> Option<String> {
    let shown = path.as_ref();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(shown);
    if std::env::var_os(UPDATE).is_some() {
        if let Err(e) = std::fs::write(&path, actual) {
            return Some(format!("cannot rewrite {}: {e}", shown.display()));
        }
        return None;
    }
    let want = std::fs::read_to_string(&path).unwrap_or_default();
    (want != actual)
        .then(|| format!("--- {} (expected; {UPDATE}=1 rewrites it)\n{want}\n+++ actual\n{actual}", shown.display()))
}

/// Fails the test when `actual` differs from the golden file at `path` (see [`mismatch`]).
pub fn check(path: impl AsRef<Path>, actual: &str) {
    if let Some(message) = mismatch(path, actual) {
        panic!("{message}");
    }
}
