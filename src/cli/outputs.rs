//! What protects the user's files: an output never goes over a file the command read (the
//! program, parts, world, robot, URDF, meshes), over another output, or into a folder that
//! does not exist; all checked before any work is done.

use super::CliError;
use skillasm::diag::{self, SourceMap};
use std::path::{Path, PathBuf};

/// Whether two paths name one file: the same file on disk (through symlinks and hard links
/// too) or, where one does not exist yet, the same absolute path.
pub fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        use std::os::unix::fs::MetadataExt;
        return (ma.dev(), ma.ino()) == (mb.dev(), mb.ino());
    }
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

/// The folder a file is in (`.` for a bare file name).
pub fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Refuses an output that is a folder, or whose folder does not exist or is a file (before
/// any work is done for it).
pub fn refuse_missing_folders(outputs: &[(&str, &Path)]) -> Result<(), CliError> {
    for &(flag, out) in outputs {
        let folder = folder_of(out);
        if out.is_dir() {
            return Err(CliError::input(format!("`{flag} {}` is a folder; name a file in it", out.display())));
        }
        if folder.exists() && !folder.is_dir() {
            let message = format!("`{flag} {}`: `{}` is a file, not a folder", out.display(), folder.display());
            return Err(CliError::input(message));
        }
        if !folder.is_dir() {
            let message = format!("`{flag} {}`: the folder `{}` does not exist", out.display(), folder.display());
            return Err(CliError::input(message));
        }
    }
    Ok(())
}

/// Refuses to replace an existing file that `ours` does not recognize as an output of this
/// kind (a table or a plot written before): a user's own file of that name is never lost.
pub fn refuse_foreign(outputs: &[(&str, &Path)], ours: &dyn Fn(&str, &str) -> bool) -> Result<(), CliError> {
    for &(flag, out) in outputs {
        if !out.exists() {
            continue;
        }
        let text = std::fs::read(out).map(|b| String::from_utf8_lossy(&b).into_owned()).unwrap_or_default();
        if !ours(flag, &text) {
            return Err(CliError::input(format!(
                "`{flag} {}`: the file exists and is not one this command wrote; it is never overwritten",
                out.display()
            ))
            .help("name a new file, or move the old one away first"));
        }
    }
    Ok(())
}

/// Every file this process read: the text sources (program, parts, world, robot, URDF) and
/// the meshes.
pub fn files_read(sources: &SourceMap) -> Vec<PathBuf> {
    sources.names().map(PathBuf::from).chain(skillasm::mesh::files_read()).collect()
}

/// Refuses outputs in a folder that does not exist, or that would write over one of `inputs`
/// (the files this run read: see [`files_read`]) or over each other.
pub fn refuse_overwrite(outputs: &[(&str, &Path)], inputs: &[PathBuf]) -> Result<(), CliError> {
    refuse_missing_folders(outputs)?;
    for &(flag, out) in outputs {
        if let Some(input) = inputs.iter().find(|input| input.exists() && same_file(out, input)) {
            return Err(CliError::input(format!(
                "`{flag} {}` would write over `{}`, an input of this run",
                out.display(),
                diag::display_name(input)
            )));
        }
    }
    for (i, &(fa, a)) in outputs.iter().enumerate() {
        for &(fb, b) in &outputs[i + 1..] {
            if same_file(a, b) {
                return Err(CliError::input(format!("`{fa}` and `{fb}` both name `{}`", a.display())));
            }
        }
    }
    Ok(())
}

/// The `(flag, path)` pairs of the outputs a user named, in order.
pub fn named<'a>(outputs: &[(&'a str, Option<&'a Path>)]) -> Vec<(&'a str, &'a Path)> {
    outputs.iter().filter_map(|&(flag, path)| Some((flag, path?))).collect()
}
