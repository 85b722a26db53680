//! What the program benchmarks share: their command line, `[PROGRAM] [--runs N]`.

use std::path::PathBuf;

/// The program (default `programs/radio.asm`) and the number of runs (default `default_runs`)
/// from the command line, or what is wrong with it.
pub fn program_and_runs(default_runs: usize) -> Result<(PathBuf, usize), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut runs = default_runs;
    let mut program = PathBuf::from("programs/radio.asm");
    let mut k = 0;
    while k < args.len() {
        match args[k].as_str() {
            "--runs" => {
                runs = args
                    .get(k + 1)
                    .and_then(|v| v.parse().ok())
                    .filter(|&n| n > 0)
                    .ok_or("`--runs` takes a positive whole number")?;
                k += 1;
            }
            path => program = PathBuf::from(path),
        }
        k += 1;
    }
    Ok((program, runs))
}
