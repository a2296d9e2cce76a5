//! Command lines on lexopt: a tool's arguments parsed once against its flags, into the forms
//! its lookups ([`super::flag`], [`super::flags`]) read (`--name=value` and `--name`), with its
//! positional arguments apart. lexopt does the lexing (`--name=value` and `--name value`, a
//! value that starts with `-`, `--` ending the options); this module adds the checks every
//! tool shares: an unknown flag, a flag given twice, a switch with a value, a flag without one.

use std::ffi::OsString;

/// A tool's command line, parsed.
pub struct Parsed {
    /// Every flag as `--name=value` (flags with a value) or `--name` (switches), in order.
    pub args: Vec<String>,
    /// The positional arguments, in order.
    pub positional: Vec<String>,
}

/// What a tool takes: flags with a value, switches, flags that may be given more than once,
/// and at most `positional` positional arguments.
pub struct Spec<'a> {
    /// Flags that take a value (`--name=V` or `--name V`).
    pub valued: &'a [&'a str],
    /// Flags without a value.
    pub switches: &'a [&'a str],
    /// Flags that may be given more than once.
    pub repeatable: &'a [&'a str],
    /// How many positional arguments the tool takes.
    pub positional: usize,
}

fn text(v: OsString, what: &str) -> Result<String, String> {
    v.into_string()
        .map_err(|v| format!("{what}: {v:?} is not valid UTF-8"))
}

/// Parses `args` (without the program name) against `spec`.
///
/// # Errors
/// One line naming the argument: unknown, given twice, a switch with a value, a flag without
/// one, a positional argument too many, or text that is not UTF-8.
pub fn parse(args: &[String], spec: &Spec<'_>) -> Result<Parsed, String> {
    use lexopt::Arg;
    let mut p = lexopt::Parser::from_args(args.iter().cloned());
    let mut out = Parsed {
        args: Vec::new(),
        positional: Vec::new(),
    };
    let mut seen: Vec<String> = Vec::new();
    loop {
        let arg = match p.next() {
            Ok(Some(a)) => a,
            Ok(None) => break,
            Err(e) => return Err(e.to_string()),
        };
        match arg {
            Arg::Long(n) => {
                let name = format!("--{n}");
                if seen.contains(&name) && !spec.repeatable.contains(&name.as_str()) {
                    return Err(format!("{name} is given twice"));
                }
                seen.push(name.clone());
                if spec.switches.contains(&name.as_str()) {
                    if p.optional_value().is_some() {
                        return Err(format!("{name} takes no value"));
                    }
                    out.args.push(name);
                } else if spec.valued.contains(&name.as_str()) {
                    let v = p.value().map_err(|_| format!("{name} needs a value"))?;
                    out.args.push(format!("{name}={}", text(v, &name)?));
                } else {
                    let shown = match p.optional_value() {
                        Some(v) => format!("{name}={}", v.to_string_lossy()),
                        None => name,
                    };
                    return Err(format!("unknown argument {shown:?}"));
                }
            }
            Arg::Short(c) => return Err(format!("unknown argument \"-{c}\"")),
            Arg::Value(v) => {
                let v = text(v, "argument")?;
                if out.positional.len() >= spec.positional {
                    return Err(format!("unknown argument {v:?}"));
                }
                out.positional.push(v);
            }
        }
    }
    Ok(out)
}

/// Parses `args` against flags with a value and switches, no positional argument, only
/// `--package` repeatable; returns the flags in the lookups' forms.
///
/// # Errors
/// As [`parse`].
pub fn check_flags_of(args: &[String], valued: &[&str], switches: &[&str]) -> Result<Vec<String>, String> {
    parse(
        args,
        &Spec {
            valued,
            switches,
            repeatable: &["--package"],
            positional: 0,
        },
    )
    .map(|p| p.args)
}
