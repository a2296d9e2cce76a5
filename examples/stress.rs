//! The stress campaign: structured random inputs (snapshot text, grasp states, shapes and
//! postures, STL and OBJ bytes) through every public entry point, counted per outcome:
//!
//! `cargo run --release --example stress -- --iterations N --seed S`
//!
//! Prints one line per outcome kind and a total. Fails loudly (exit 1, the generator and
//! iteration that reproduce it) on a panic or on an input slower than the stated bound.

mod common;

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if let Some(h) = common::help(&args, common::usage::STRESS) {
        return h.emit();
    }
    let args = match common::cli::check_flags_of(&args, &["--iterations", "--seed"], &[]) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("stress: {e} (see --help)");
            return ExitCode::from(2);
        }
    };
    let get = |name: &str, default: u64| -> Result<u64, String> {
        common::flag(&args, name).map_or(Ok(default), |v| v.parse().map_err(|e| format!("bad {name}: {e}")))
    };
    let (iterations, seed) = match (get("--iterations", 10_000), get("--seed", 1)) {
        (Ok(i), Ok(s)) => (i, s),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("stress: {e}");
            return ExitCode::from(2);
        }
    };
    let t0 = std::time::Instant::now();
    match common::stress::campaign(iterations, seed) {
        Ok(counts) => {
            for (k, v) in &counts {
                println!("{k}: {v}");
            }
            println!(
                "{iterations} inputs, seed {seed}, {:.1} s, 0 panics, 0 calls over {:?}",
                t0.elapsed().as_secs_f64(),
                common::stress::CALL_BOUND
            );
            ExitCode::SUCCESS
        }
        Err(f) => {
            eprintln!(
                "stress: FAILED at iteration {} (generator {}, seed {seed}): {}",
                f.iteration, f.generator, f.what
            );
            ExitCode::from(1)
        }
    }
}
