//! The Akima spline (Akima 1970; `freedrop_ground::akima`) through the points of a CSV file,
//! evaluated at every knot — so that anyone can hold it against SciPy's
//! `Akima1DInterpolator` on their own data (`scripts/akima-bench.py` does, at 10⁶ points).
//!
//!     cargo run --release -p freedrop-ground --example akima -- IN.csv OUT.csv
//!
//! IN.csv has the columns `x` and `y` (header line first, `#` comment lines allowed, x strictly
//! increasing); OUT.csv gets `x,value,d1,d2` at every knot, each number in its shortest form
//! that reads back to the same double. Prints the seconds spent building the spline and
//! evaluating it (file reading and writing not counted). Exit status 2 on bad arguments or
//! input, naming the file and line; 1 if OUT.csv cannot be written.
use freedrop_ground::akima::Akima;
use freedrop_ground::columns::{Cells, position, read_columns};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

/// The shortest decimal that reads back as `v`: plain between 1e-5 and 1e16, else with an
/// exponent (Rust's `{}` would write 1e-300 with 300 zeros).
fn shortest(out: &mut String, v: f64) {
    let a = v.abs();
    let _ = if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
        write!(out, "{v}")
    } else {
        write!(out, "{v:e}")
    };
}

fn run(input: &Path, output: &Path) -> Result<(), (u8, String)> {
    let not_increasing = |t: f64, prev: f64| format!("x = {t} does not increase (after {prev})");
    let table = read_columns(
        input,
        |head| {
            let find = |name: &str| {
                position(head, name).ok_or_else(|| format!("no column `{name}` in the header"))
            };
            Ok(vec![find("x")?, find("y")?])
        },
        Cells::Finite(Some(&not_increasing)),
    )
    .map_err(|e| (2, e.to_string()))?;
    let (x, y) = match &table.cols[..] {
        [x, y] => (x, y),
        _ => return Err((2, format!("{}: not two columns", input.display()))),
    };

    let t0 = Instant::now();
    let s = Akima::new(x, y).map_err(|e| (2, format!("{}: {e}", input.display())))?;
    let t1 = Instant::now();
    let k = s.at_knots();
    let t2 = Instant::now();

    let mut text = String::with_capacity(x.len() * 80 + 16);
    text.push_str("x,value,d1,d2\n");
    for (((&xi, &v), &d1), &d2) in x.iter().zip(&k.value).zip(&k.d1).zip(&k.d2) {
        for (j, q) in [xi, v, d1, d2].into_iter().enumerate() {
            if j > 0 {
                text.push(',');
            }
            shortest(&mut text, q);
        }
        text.push('\n');
    }
    std::fs::File::create(output)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .map_err(|e| (1, format!("{}: {e}", output.display())))?;
    println!(
        "{} points: build {:.6} s, evaluate at the knots (value, d1, d2) {:.6} s, total {:.6} s",
        x.len(),
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        (t2 - t0).as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [input, output] = &args[..] else {
        eprintln!("usage: akima IN.csv OUT.csv  (IN.csv: columns x,y; OUT.csv: x,value,d1,d2)");
        return ExitCode::from(2);
    };
    match run(Path::new(input), Path::new(output)) {
        Ok(()) => ExitCode::SUCCESS,
        Err((code, message)) => {
            eprintln!("akima: {message}");
            ExitCode::from(code)
        }
    }
}
