//! What the peer benchmarks share (those that `benches/*/run.sh` drives): their command line,
//! `[--export DIR]`, the folder to write the data the peer reads.

use std::path::PathBuf;

/// `--export DIR` from the command line, `None` without it; `Err` carries the usage line of
/// `example` for anything else.
pub fn export_dir(example: &str) -> Result<Option<PathBuf>, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.as_slice() {
        [] => Ok(None),
        [flag, dir] if flag == "--export" => Ok(Some(PathBuf::from(dir))),
        _ => Err(format!("usage: {example} [--export DIR]")),
    }
}
