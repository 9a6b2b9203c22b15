//! The hostile rows for `freedrop-hil` (sim, compare, run, film, size).
use super::Row;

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
        "sim --run 204 --max-values NaN",
        2,
        "`NaN` must be a finite number greater than 0",
    ),
    (
        "sim --run 204 --max-values 1e12",
        2,
        "above the limit of 4000000000 values",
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
