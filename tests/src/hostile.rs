//! The table of hostile inputs of issue 16's acceptance: command lines across all ten
//! subcommands, each with the exit code and a fragment of the message it must give, run by
//! [`Cli::refuses_all`](crate::Cli::refuses_all) under its 20 s limit and 1 GiB memory cap.
//!
//! [`FREEDROP`] is run by `ground/tests/hostile_cli.rs`, [`FREEDROP_HIL`] by
//! `hil-sim/tests/hostile_cli.rs`, both in a folder that [`write_fixtures`] has filled with the
//! bad files the rows name as `{dir}/…` (`OUT` is a path of the row's own, not yet created).
//! The test below counts the rows (at least 80, every subcommand among them). More hostile
//! rows, built from fixtures a crate's own tests make, are in `ground/tests/bad_values_cli.rs`,
//! `ground/tests/hostile_cli.rs` (truncated captures), `hil-sim/tests/bad_values_cli.rs` and
//! `hil-sim/tests/hostile_cli.rs` (cases beyond the work limits).
use std::path::Path;

/// A row: the command line (split at white space), the exit code, a fragment of stderr.
pub type Row = (&'static str, i32, &'static str);

/// `freedrop`'s subcommands.
pub const FREEDROP_SUBCOMMANDS: [&str; 5] = ["scale", "decode", "listen", "reduce", "report"];

/// `freedrop-hil`'s subcommands.
pub const FREEDROP_HIL_SUBCOMMANDS: [&str; 5] = ["sim", "compare", "run", "film", "size"];

/// Hostile rows for `freedrop`.
pub const FREEDROP: &[Row] = &[
    // scale: case files that are missing, not files, empty or not text
    (
        "scale --run 999 --law heavy --lambda 1/15",
        2,
        "no built-in run 999: built-in runs are 101-104, 201-206 and 301-306",
    ),
    (
        "scale --case {dir}/missing.toml --law heavy --lambda 1/15",
        2,
        "cannot read case file {dir}/missing.toml: No such file or directory",
    ),
    (
        "scale --case {dir}/adir --law heavy --lambda 1/15",
        2,
        "cannot read case file {dir}/adir: Is a directory",
    ),
    (
        "scale --case {dir}/empty.toml --law heavy --lambda 1/15",
        2,
        "case file {dir}/empty.toml, line 1, column 1: missing field `run`",
    ),
    (
        "scale --case {dir}/garbage.toml --law heavy --lambda 1/15",
        2,
        "cannot read case file {dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "scale --case {dir}/syntax.toml --law heavy --lambda 1/15",
        2,
        "case file {dir}/syntax.toml, line 1, column 6: key with no value",
    ),
    // scale: every numeric flag negative, NaN, infinite, zero, huge or not a number
    (
        "scale --run 101 --law heavy --lambda NaN",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "scale --run 101 --law heavy --lambda inf",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    (
        "scale --run 101 --law heavy --lambda=-1",
        2,
        "`-1` must be a finite number greater than 0",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/0",
        2,
        "`1/0` must be a finite number greater than 0",
    ),
    (
        "scale --run 101 --law heavy --lambda 0/0",
        2,
        "`0/0` must be a finite number greater than 0",
    ),
    (
        "scale --run 101 --law heavy --lambda abc",
        2,
        "`abc` is not a number or a fraction like 1/15",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/15 --q-ratio NaN",
        2,
        "`NaN` must be a finite number from 0.01 to 100",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/15 --q-ratio=-1",
        2,
        "`-1` must be a finite number from 0.01 to 100",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/15 --t-ratio inf",
        2,
        "`inf` must be a finite number from 0.1 to 10",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/15 --t-ratio 1e300",
        2,
        "`1e300` must be a finite number from 0.1 to 10",
    ),
    // scale: conflicting, incomplete or unknown choices
    (
        "scale --run 101 --case {dir}/empty.toml --law heavy --lambda 1/15",
        2,
        "the argument '--run <RUN>' cannot be used with '--case <FILE.toml>'",
    ),
    (
        "scale --run 101 --lambda 1/15",
        2,
        "--lambda needs --law (froude, heavy or light)",
    ),
    (
        "scale --run 101 --law heavy",
        2,
        "--law needs --lambda (e.g. --lambda 1/15)",
    ),
    (
        "scale --run 101 --inverse",
        2,
        "run 101 is a full-scale case: --inverse needs a model-scale case",
    ),
    (
        "scale --run 101 --law bogus --lambda 1/15",
        2,
        "invalid value 'bogus' for '--law <LAW>'",
    ),
    (
        "scale --run 101 --law heavy --lambda 1/15 --format xml",
        2,
        "invalid value 'xml' for '--format <FORMAT>'",
    ),
    // decode: captures that are missing, folders, empty, garbage or another file's bytes
    (
        "decode {dir}/missing.bin --out OUT",
        2,
        "cannot read {dir}/missing.bin: No such file or directory",
    ),
    (
        "decode {dir}/adir --out OUT",
        2,
        "cannot read {dir}/adir: Is a directory",
    ),
    (
        "decode {dir}/empty.bin --out OUT",
        2,
        "{dir}/empty.bin: not a freedrop capture — no valid frame in 0 bytes (it is empty)",
    ),
    (
        "decode {dir}/garbage.bin --out OUT",
        2,
        "{dir}/garbage.bin: not a freedrop capture — no valid frame in 4096 bytes",
    ),
    (
        "decode {dir}/text.bin --out OUT",
        2,
        "{dir}/text.bin: not a freedrop capture — no valid frame in",
    ),
    (
        "decode tcp://127.0.0.1:1 --out OUT",
        2,
        "cannot read tcp://127.0.0.1:1: Connection refused",
    ),
    (
        "decode tcp://nonsense --out OUT",
        2,
        "cannot read tcp://nonsense: invalid socket address",
    ),
    (
        "decode {dir}/garbage.bin",
        2,
        "the following required arguments were not provided",
    ),
    // listen: spans of time too large for a Duration (item 2: used to panic)
    (
        "listen --port /dev/ptmx --capture OUT --duration 1e300",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration 1e20",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration NaN",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration 0",
        2,
        "at most 604800 (one week)",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration inf",
        2,
        "`inf` must be a finite number greater than 0 and at most 604800",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --duration=-1",
        2,
        "`-1` must be a finite number greater than 0 and at most 604800",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --status 1e300",
        2,
        "must be a finite number from 0 to 3600",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --status inf",
        2,
        "`inf` must be a finite number from 0 to 3600",
    ),
    // listen: the other numbers, and ports and captures that are not what they should be
    (
        "listen --port /dev/ptmx --capture OUT --baud 100000000",
        2,
        "100000000 is not in 300..=12000000",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --baud 1e9",
        2,
        "invalid value '1e9' for '--baud <BAUD>'",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --rate 1000000",
        2,
        "1000000 is not in 1..=100000",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --rate NaN",
        2,
        "invalid value 'NaN' for '--rate <HZ>'",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --replay garbage",
        2,
        "`garbage` is not FROM:COUNT",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --replay 1:0",
        2,
        "COUNT must be at least 1",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --replay 1:99999999999999",
        2,
        "`99999999999999` is not a count",
    ),
    (
        "listen --port /dev/ptmx --capture OUT --replay=-1:5",
        2,
        "`-1` is not a sample index",
    ),
    (
        "listen --port {dir}/missing --capture OUT --duration 0.1",
        2,
        "cannot open serial port {dir}/missing: No such file or directory",
    ),
    (
        "listen --port {dir}/adir --capture OUT --duration 0.1",
        2,
        "cannot open serial port {dir}/adir: Is a directory",
    ),
    (
        "listen --port /dev/ptmx --capture {dir}/adir --duration 0.1",
        1,
        "cannot write capture file {dir}/adir: Is a directory",
    ),
    // reduce: film and telemetry files missing, folders, empty, garbage or short of columns
    (
        "reduce --run 204 --out OUT",
        2,
        "the following required arguments were not provided",
    ),
    (
        "reduce --run 204 --film {dir}/missing.csv --out OUT",
        2,
        "{dir}/missing.csv: No such file or directory",
    ),
    (
        "reduce --run 204 --film {dir}/adir --out OUT",
        2,
        "{dir}/adir: Is a directory",
    ),
    (
        "reduce --run 204 --film {dir}/empty.csv --out OUT",
        2,
        "{dir}/empty.csv: line 1: no column TIME (film needs TIME, XFBF",
    ),
    (
        "reduce --run 204 --film {dir}/garbage.csv --out OUT",
        2,
        "{dir}/garbage.csv: CSV parse error",
    ),
    (
        "reduce --run 204 --film {dir}/nan-film.csv --out OUT",
        2,
        "{dir}/nan-film.csv: line 2: XFBF = `nan` is not a finite number",
    ),
    (
        "reduce --run 204 --film {dir}/short-film.csv --out OUT",
        2,
        "{dir}/short-film.csv: line 1: no column YFBF",
    ),
    (
        "reduce --run 204 --film {dir}/header-film.csv --out OUT",
        2,
        "{dir}/header-film.csv: 0 frames: the reduction needs at least 5",
    ),
    (
        "reduce --run 204 --telemetry {dir}/empty.csv --out OUT",
        2,
        "{dir}/empty.csv: line 1: no column TIME (the reduction needs the gyros",
    ),
    (
        "reduce --run 204 --telemetry {dir}/garbage.csv --out OUT",
        2,
        "{dir}/garbage.csv: CSV parse error",
    ),
    (
        "reduce --run 204 --telemetry {dir}/no-gyros.csv --out OUT",
        2,
        "{dir}/no-gyros.csv: line 1: no column PBBI",
    ),
    (
        "reduce --run 999 --film {dir}/nan-film.csv --out OUT",
        2,
        "no built-in run 999",
    ),
    (
        "reduce --case {dir}/garbage.toml --film {dir}/nan-film.csv --out OUT",
        2,
        "cannot read case file {dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "reduce --run 204 --film {dir}/nan-film.csv --telemetry {dir}/no-gyros.csv --out OUT",
        2,
        "the argument '--film <FILE.csv>' cannot be used with '--telemetry <telemetry.csv>'",
    ),
    (
        "reduce --run 204 --film {dir}/nan-film.csv --smooth 4 --out OUT",
        2,
        "--smooth 4: the window must be odd and at least 5",
    ),
    (
        "reduce --run 204 --film {dir}/nan-film.csv --release-threshold NaN --out OUT",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "reduce --run 204 --film {dir}/nan-film.csv --release-threshold=-1 --out OUT",
        2,
        "`-1` must be a finite number greater than 0",
    ),
    (
        "reduce --run 204 --telemetry {dir}/no-gyros.csv --rate-window NaN --out OUT",
        2,
        "`NaN` must be a finite number from 0.00001 to 1",
    ),
    (
        "reduce --run 204 --telemetry {dir}/no-gyros.csv --accel-window inf --out OUT",
        2,
        "`inf` must be a finite number from 0.00001 to 1",
    ),
    // report: run folders that are empty, missing, files, or hold garbage
    (
        "report {dir}/run-empty",
        2,
        "{dir}/run-empty: no reduced.csv, truth.csv or telemetry.csv to plot",
    ),
    (
        "report {dir}/missing",
        2,
        "{dir}/missing: no such directory",
    ),
    (
        "report {dir}/empty.csv",
        2,
        "{dir}/empty.csv: no such directory",
    ),
    (
        "report {dir}/run-garbage",
        2,
        "{dir}/run-garbage/truth.csv: CSV parse error",
    ),
    (
        "report {dir}/run-blank",
        2,
        "{dir}/run-blank/truth.csv: line 1: no TIME column in the header",
    ),
    (
        "report {dir}/run-telemetry",
        2,
        "{dir}/run-telemetry/telemetry.csv: CSV parse error",
    ),
    (
        "report {dir}/run-blank --compare {dir}/run-garbage",
        2,
        "{dir}/run-blank/truth.csv: line 1: no TIME column in the header",
    ),
    (
        "report",
        2,
        "the following required arguments were not provided",
    ),
];

/// Hostile rows for `freedrop-hil`.
pub const FREEDROP_HIL: &[Row] = &[
    // sim: case files that are missing, folders, empty, not text, not TOML or not a case
    (
        "sim --case {dir}/missing.toml",
        2,
        "cannot read case file {dir}/missing.toml: No such file or directory",
    ),
    (
        "sim --case {dir}/adir",
        2,
        "cannot read case file {dir}/adir: Is a directory",
    ),
    (
        "sim --case {dir}/empty.toml",
        2,
        "case file {dir}/empty.toml, line 1, column 1: missing field `run`",
    ),
    (
        "sim --case {dir}/garbage.toml",
        2,
        "cannot read case file {dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "sim --case {dir}/syntax.toml",
        2,
        "case file {dir}/syntax.toml, line 1, column 6: key with no value",
    ),
    (
        "sim --case {dir}/partial.toml",
        2,
        "case file {dir}/partial.toml, line 1, column 1: missing field `S`",
    ),
    (
        "sim --case {dir}/unknown-table.toml",
        2,
        "case file {dir}/unknown-table.toml, line 1, column 1: unknown field `x`",
    ),
    (
        "sim --case {dir}/unknown-field.toml",
        2,
        "unknown field `BOGUS`, expected one of `ACCEL`, `POINT`, `MODEL`",
    ),
    (
        "sim --case {dir}/run-number.toml",
        2,
        "case file {dir}/run-number.toml, line 5, column 7: invalid type: integer `101`, expected a string",
    ),
    // sim: case values negative, NaN, infinite, zero, huge or in an unknown unit
    (
        "sim --case {dir}/dt-negative.toml",
        2,
        "case file {dir}/dt-negative.toml, line 52, column 6: must be greater than 0 (got -1)",
    ),
    (
        "sim --case {dir}/dt-nan.toml",
        2,
        "case file {dir}/dt-nan.toml, line 52, column 6: NaN is not a finite number",
    ),
    (
        "sim --case {dir}/duration-inf.toml",
        2,
        "case file {dir}/duration-inf.toml, line 54, column 12: inf is not a finite number",
    ),
    (
        "sim --case {dir}/dtout-negative.toml",
        2,
        "line 53, column 9: must be greater than 0 (got -0.01)",
    ),
    (
        "sim --case {dir}/altitude-huge.toml",
        2,
        "flight: altitude 1000000000 ft is outside the 1976 standard atmosphere",
    ),
    (
        "sim --case {dir}/mach-negative.toml",
        2,
        "line 45, column 8: must be greater than 0 (got -1)",
    ),
    (
        "sim --case {dir}/area-zero.toml",
        2,
        "line 9, column 5: must be greater than 0 (got 0)",
    ),
    (
        "sim --case {dir}/weight-negative.toml",
        2,
        "line 13, column 6: must be greater than 0 (got -1611)",
    ),
    (
        "sim --case {dir}/inertia-zero.toml",
        2,
        "line 16, column 7: must be greater than 0 (got 0)",
    ),
    (
        "sim --case {dir}/stroke-nan.toml",
        2,
        "line 26, column 10: NaN is not a finite number",
    ),
    (
        "sim --case {dir}/incidence-huge.toml",
        2,
        "line 49, column 1: flight: IP: 1e300 is outside -90 to 90 deg",
    ),
    (
        "sim --case {dir}/unit.toml",
        2,
        "line 14, column 7: unknown unit `parsecs` in `14 parsecs`: use one of ft, in",
    ),
    (
        "sim --case {dir}/shape.toml",
        2,
        "geometry: unknown SHAPE `BANANA` (known: TANK600)",
    ),
    // sim: unknown runs, conflicting or missing flags, bad numbers
    (
        "sim --run 999",
        2,
        "no built-in run 999: built-in runs are 101-104, 201-206 and 301-306",
    ),
    (
        "sim",
        2,
        "the following required arguments were not provided",
    ),
    (
        "sim --run 204 --case {dir}/empty.toml",
        2,
        "the argument '--run <RUN>' cannot be used with '--case <FILE.toml>'",
    ),
    ("sim --run 204 --every 0", 2, "0 is not in 1.."),
    (
        "sim --run 204 --every 1e30",
        2,
        "invalid value '1e30' for '--every <EVERY>'",
    ),
    (
        "sim --run 204 --duration inf",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    (
        "sim --run 204 --duration 0",
        2,
        "`0` must be a finite number greater than 0",
    ),
    // item 4: a simulated time beyond the integration steps' limit, and beyond the values'
    (
        "sim --run 204 --duration 1e9 --out OUT",
        2,
        "3.098e12 integration steps, above the limit of 10000000",
    ),
    (
        "sim --run 204 --duration 3000 --out OUT",
        2,
        "values, above the limit of 50000000 values held at once",
    ),
    (
        "sim --run 204 --duration NaN",
        2,
        "must be a finite number greater than 0",
    ),
    // compare: unknown runs, missing runs, spans that are not positive finite numbers
    (
        "compare --run 999 --against 101",
        2,
        "no built-in run 999: built-in runs are 101-104, 201-206 and 301-306",
    ),
    ("compare --run 302 --against 999", 2, "no built-in run 999"),
    (
        "compare --run 302",
        2,
        "the following required arguments were not provided",
    ),
    (
        "compare --run 302 --against 101 --span 0",
        2,
        "`0` must be a finite number greater than 0",
    ),
    (
        "compare --run 302 --against 101 --span=-1",
        2,
        "`-1` must be a finite number greater than 0",
    ),
    (
        "compare --run 302 --against 101 --span NaN",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "compare --run 302 --against 101 --span inf",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    // run: unknown runs, bad cases, every numeric flag out of range
    ("run --run 999 --out OUT", 2, "no built-in run 999"),
    (
        "run --case {dir}/garbage.toml --out OUT",
        2,
        "cannot read case file {dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "run --case {dir}/dt-nan.toml --out OUT",
        2,
        "NaN is not a finite number",
    ),
    (
        "run --run 204 --rate NaN --out OUT",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "run --run 204 --rate inf --out OUT",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    (
        "run --run 204 --rate=-5 --out OUT",
        2,
        "`-5` must be a finite number greater than 0",
    ),
    (
        "run --run 204 --block 0 --out OUT",
        2,
        "0 is not in 1..=128",
    ),
    (
        "run --run 204 --block 1000000000 --out OUT",
        2,
        "1000000000 is not in 1..=128",
    ),
    (
        "run --run 204 --ber 2 --out OUT",
        2,
        "--ber 2 must be between 0 and 0.5",
    ),
    (
        "run --run 204 --ber NaN --out OUT",
        2,
        "--ber NaN must be between 0 and 0.5",
    ),
    (
        "run --run 204 --burst inf --out OUT",
        2,
        "`inf` must be a finite number from 0 to 10",
    ),
    (
        "run --run 204 --dropout garbage --out OUT",
        2,
        "`garbage` is not START:DURATION",
    ),
    (
        "run --run 204 --dropout 0:-1 --out OUT",
        2,
        "`-1` must be a finite number greater than 0",
    ),
    (
        "run --run 204 --dropout NaN:1 --out OUT",
        2,
        "`NaN` must be a finite number from 0 to 10",
    ),
    (
        "run --run 204 --target bogus --out OUT",
        2,
        "`bogus`: expected inproc, qemu or serial:HIL_PORT,TELEMETRY_PORT",
    ),
    (
        "run --run 204 --target qemu --elf {dir}/missing.elf --out OUT",
        2,
        "no QEMU firmware at {dir}/missing.elf",
    ),
    (
        "run --run 204 --target serial:{dir}/missing,{dir}/missing --out OUT",
        1,
        "cannot open {dir}/missing: No such file or directory",
    ),
    (
        "run --run 204 --encoding zip --out OUT",
        2,
        "invalid value 'zip' for '--encoding <ENCODING>'",
    ),
    // item 5: rates beyond what hardware does
    (
        "run --run 204 --rate 1000000000 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    // item 7: a link too slow to carry anything, or faster than a UART
    (
        "run --run 204 --baud 0 --out OUT",
        2,
        "0 is not in 9600..=12000000",
    ),
    (
        "run --run 204 --baud 1 --out OUT",
        2,
        "1 is not in 9600..=12000000",
    ),
    (
        "run --run 204 --baud 20000000 --out OUT",
        2,
        "20000000 is not in 9600..=12000000",
    ),
    // film: unknown runs, bad cases, rates and reading errors out of range
    ("film --run 999", 2, "no built-in run 999"),
    (
        "film --case {dir}/empty.toml",
        2,
        "case file {dir}/empty.toml, line 1, column 1: missing field `run`",
    ),
    (
        "film --case {dir}/adir",
        2,
        "cannot read case file {dir}/adir: Is a directory",
    ),
    (
        "film --run 204 --fps 1e9 --out OUT",
        2,
        "1000000000 frames/s is above the limit of 100000 frames/s",
    ),
    (
        "film --run 204 --fps NaN",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "film --run 204 --fps inf",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    (
        "film --run 204 --position-noise NaN",
        2,
        "`NaN` must be a finite number from 0 to 20",
    ),
    (
        "film --run 204 --position-noise=-1",
        2,
        "`-1` must be a finite number from 0 to 20",
    ),
    (
        "film --run 204 --angle-noise inf",
        2,
        "`inf` must be a finite number from 0 to 90",
    ),
    (
        "film --run 204 --seed x",
        2,
        "invalid value 'x' for '--seed <SEED>'",
    ),
    // item 1: too few samples for the reduction's filter windows (an index out of bounds)
    (
        "size --run 204 --rates 2 --trials 1 --out OUT",
        2,
        "2 sets/s gives 0 samples over the 0.258 s drop: the reduction needs at least 20 (a rate of at least 78 sets/s)",
    ),
    (
        "size --run 204 --rates 1 --trials 1 --out OUT",
        2,
        "0 samples over the 0.258 s drop: the reduction needs at least 20",
    ),
    (
        "size --run 204 --rates 400,50 --trials 1 --out OUT",
        2,
        "12 samples over the 0.258 s drop: the reduction needs at least 20",
    ),
    // item 5
    (
        "size --run 204 --rates 1000000000 --trials 1 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    (
        "size --run 204 --rates 400,1e9 --trials 1 --out OUT",
        2,
        "1000000000 sets/s is above the limit of 100000 sets/s",
    ),
    // item 6: trials
    (
        "size --run 204 --trials 1000000000 --out OUT",
        2,
        "1000000000 is not in 1..=10000",
    ),
    (
        "size --run 204 --trials 0 --out OUT",
        2,
        "0 is not in 1..=10000",
    ),
    // size: the other numbers, unknown runs, and sensor grades that are not files or text
    (
        "size --run 204 --rates NaN --trials 1 --out OUT",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "size --run 204 --rates inf --trials 1 --out OUT",
        2,
        "`inf` must be a finite number greater than 0",
    ),
    (
        "size --run 204 --rates , --trials 1 --out OUT",
        2,
        "`` is not a number",
    ),
    ("size --run 999 --out OUT", 2, "no built-in run 999"),
    (
        "size --case {dir}/garbage.toml --out OUT",
        2,
        "cannot read case file {dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "size --run 204 --sensors {dir}/missing.toml --trials 1 --rates 400 --out OUT",
        2,
        "{dir}/missing.toml: No such file or directory",
    ),
    (
        "size --run 204 --sensors {dir}/garbage.toml --trials 1 --rates 400 --out OUT",
        2,
        "{dir}/garbage.toml: stream did not contain valid UTF-8",
    ),
    (
        "size --run 204 --sensors {dir}/adir --trials 1 --rates 400 --out OUT",
        2,
        "{dir}/adir: Is a directory",
    ),
    // found by the rows' author and the case fuzz target, refused since
    (
        "size --run 204 --sensors {dir}/empty.toml --trials 1 --rates 400 --out OUT",
        2,
        "{dir}/empty.toml: no [[MODEL]] table: a sensor grade names at least one part",
    ),
    (
        "run --run 204 --dropout 0:1e300 --out OUT",
        2,
        "`1e300` must be a finite number greater than 0 and at most 10",
    ),
    (
        "run --run 204 --dropout 0:0 --out OUT",
        2,
        "`0` must be a finite number greater than 0",
    ),
    (
        "run --run 204 --target qemu --elf {dir}/garbage.bin --out OUT",
        2,
        "{dir}/garbage.bin is not a 32-bit ARM ELF",
    ),
    (
        "film --run 204 --position-noise 1e300",
        2,
        "`1e300` must be a finite number from 0 to 20",
    ),
    (
        "film --run 204 --angle-noise 91",
        2,
        "`91` must be a finite number from 0 to 90",
    ),
    (
        "compare --run 302 --against 101 --span 1e9",
        2,
        "`1e9` must be a finite number greater than 0 and at most 10",
    ),
    (
        "sim --case {dir}/wide-body.toml",
        2,
        "geometry: PROFILE: 200 is outside 0 to",
    ),
];

/// Bytes that are neither UTF-8 text nor a freedrop capture (4,096 of them).
fn garbage() -> Vec<u8> {
    (0u32..4096)
        .map(|k| (k.wrapping_mul(2_654_435_761) >> 24) as u8 | 0x80)
        .collect()
}

/// Fill `dir` with the files and folders the rows name as `{dir}/…` (a name that is not there,
/// such as `missing.toml`, is meant to be missing).
pub fn write_fixtures(dir: &Path) {
    let write = |name: &str, data: &[u8]| {
        let path = dir.join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&path, data).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    };
    for name in ["adir", "run-empty"] {
        std::fs::create_dir_all(dir.join(name)).unwrap();
    }
    for name in [
        "empty.toml",
        "empty.csv",
        "empty.bin",
        "run-blank/truth.csv",
    ] {
        write(name, b"");
    }
    for name in [
        "garbage.bin",
        "garbage.toml",
        "garbage.csv",
        "run-garbage/truth.csv",
        "run-telemetry/telemetry.csv",
    ] {
        write(name, &garbage());
    }
    write("text.bin", "TIME,XFBF\n0,1\n".repeat(20).as_bytes());
    write("syntax.toml", b"this is = = not toml [\n");
    write("partial.toml", b"[store]\nWT = 1\n");
    write("unknown-table.toml", b"x = 1\n");
    write(
        "nan-film.csv",
        b"TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n0,nan,0,0,0,0,0\n",
    );
    write("short-film.csv", b"TIME,XFBF\n0,1\n");
    write(
        "header-film.csv",
        b"TIME,XFBF,YFBF,ZFBF,PSIBF,THABF,PHIBF\n",
    );
    write("no-gyros.csv", b"TIME,SAMPLE,GAXMBBI\n0,0,1\n");
    // run 101's case file with one line changed: (file, the line, what it becomes)
    let run101 =
        std::fs::read_to_string(crate::workspace_root().join("examples/cases/run101.toml"))
            .unwrap();
    for (name, from, to) in [
        ("dt-negative.toml", "DT = 0.00125 ", "DT = -1 "),
        ("dt-nan.toml", "DT = 0.00125 ", "DT = nan "),
        ("duration-inf.toml", "DURATION = 1.0 ", "DURATION = inf "),
        ("dtout-negative.toml", "DTOUT = 0.01 ", "DTOUT = -0.01 "),
        ("altitude-huge.toml", "H = 5000.0 ", "H = 1e9 "),
        ("mach-negative.toml", "MACH = 0.9", "MACH = -1"),
        ("area-zero.toml", "S = 5.796 ", "S = 0 "),
        ("weight-negative.toml", "WT = 1611.0 ", "WT = -1611.0 "),
        ("inertia-zero.toml", "IYY = 680.0 ", "IYY = 0 "),
        ("stroke-nan.toml", "STROKE = 0.5 ", "STROKE = nan "),
        ("incidence-huge.toml", "IP = -3.4 ", "IP = 1e300 "),
        ("unit.toml", "XCG = 14.458 ", "XCG = \"14 parsecs\" "),
        ("shape.toml", "SHAPE = \"TANK600\"", "SHAPE = \"BANANA\""),
        ("run-number.toml", "run = \"101\"", "run = 101"),
        (
            "unknown-field.toml",
            "ACCEL = \"CG\"",
            "ACCEL = \"CG\"\nBOGUS = 1",
        ),
    ] {
        assert!(run101.contains(from), "run101.toml has no `{from}`");
        write(name, run101.replacen(from, to, 1).as_bytes());
    }
    // the case fuzz target's find: a body far wider than long simulated into NaN rows
    let (shape, length) = ("SHAPE = \"TANK600\"", "LENGTH = 21.66625");
    assert!(run101.contains(shape) && run101.contains(length));
    let wide = run101
        .lines()
        .filter(|l| !l.starts_with(shape) && !l.starts_with(length))
        .collect::<Vec<_>>()
        .join("\n")
        .replacen(
            "[geometry]",
            "[geometry]\nPROFILE = [[0.0, 0.0], [10.0, 200.0], [21.66625, 0.0]]",
            1,
        );
    write("wide-body.toml", wide.as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(table: &[Row], subcommand: &str) -> usize {
        table
            .iter()
            .filter(|(line, ..)| line.split_whitespace().next() == Some(subcommand))
            .count()
    }

    /// Issue 16's acceptance: at least 80 hostile rows, across all ten subcommands (at least
    /// five each), every one with its exit code and a message fragment.
    #[test]
    fn at_least_80_rows_across_all_ten_subcommands() {
        assert!(FREEDROP.len() + FREEDROP_HIL.len() >= 80);
        for (table, names) in [
            (FREEDROP, FREEDROP_SUBCOMMANDS),
            (FREEDROP_HIL, FREEDROP_HIL_SUBCOMMANDS),
        ] {
            for name in names {
                assert!(count(table, name) >= 5, "{name}: {}", count(table, name));
            }
            for (line, code, says) in table {
                assert!(names.iter().any(|n| line.starts_with(n)), "{line}");
                assert!([1, 2].contains(code), "{line}");
                assert!(!says.is_empty(), "{line}");
            }
        }
    }
}
