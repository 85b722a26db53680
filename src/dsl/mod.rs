//! The `.asm` language front end: text to syntax tree and back.
//!
//! **Invariant:** `dsl` knows nothing about robots, parts or geometry; it only knows the
//! language. pest types never leave `parse.rs`.

pub mod ast;
mod edit;
mod parse;
mod print;

pub use edit::{PathStatement, rewrite_paths};
pub use parse::{KEYWORDS, grammar_accepts, is_name, parse};
pub use print::print;
