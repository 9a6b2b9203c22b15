//! [`Cli`]: a binary run as a user runs it, and its [`Run`]: exit status, stdout and stderr,
//! with assertions whose messages say the command line and what it printed.
//!
//! The caller passes the binary's path: `env!("CARGO_BIN_EXE_freedrop")` is set only in the
//! integration tests of the binary's own package.
//!
//! ```no_run
//! let freedrop = freedrop_tests::Cli::new("target/debug/freedrop").in_workspace();
//! let check = freedrop.run(["scale", "--check-table1"]);
//! assert!(check.ok().contains("126 printed values"));
//! freedrop.run(["scale", "--run", "999"]).fails(2).says("no built-in run 999").one_message();
//! ```
use std::ffi::{OsStr, OsString};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, ExitStatus, Output, Stdio};
use std::time::{Duration, Instant};

/// A binary, and the folder it runs in (the test's own by default).
#[derive(Clone, Debug)]
pub struct Cli {
    bin: PathBuf,
    dir: Option<PathBuf>,
}

impl Cli {
    /// The binary at `bin` (or a name found on PATH).
    pub fn new(bin: impl Into<PathBuf>) -> Cli {
        Cli {
            bin: bin.into(),
            dir: None,
        }
    }

    /// Run in `dir`.
    pub fn in_dir(mut self, dir: impl Into<PathBuf>) -> Cli {
        self.dir = Some(dir.into());
        self
    }

    /// Run in the repository's root (paths such as `examples/cases/run101.toml` resolve).
    pub fn in_workspace(self) -> Cli {
        self.in_dir(crate::workspace_root())
    }

    /// The command line, to configure further (`spawn` and `run` cover most uses).
    pub fn command<I, S>(&self, args: I) -> Command
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let mut c = Command::new(&self.bin);
        c.args(args);
        if let Some(d) = &self.dir {
            c.current_dir(d);
        }
        c
    }

    /// Run to the end with no input.
    pub fn run<I, S>(&self, args: I) -> Run
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        self.run_with_input(args, None)
    }

    /// Run to the end with `input` on stdin (`None`: stdin is empty).
    pub fn run_with_input<I, S>(&self, args: I, input: Option<&[u8]>) -> Run
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let args = collect(args);
        let mut c = self.command(&args);
        c.stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .stdin(if input.is_some() {
                Stdio::piped()
            } else {
                Stdio::null()
            });
        let line = self.line(&args);
        let mut child = c
            .spawn()
            .unwrap_or_else(|e| panic!("cannot start `{line}`: {e}"));
        if let Some(data) = input {
            let mut stdin = child.stdin.take().expect("stdin is piped");
            // the binary may refuse the input before reading all of it
            let _ = stdin.write_all(data);
        }
        let output = child
            .wait_with_output()
            .unwrap_or_else(|e| panic!("`{line}`: {e}"));
        Run::new(line, output)
    }

    /// Run to the end with no input, killed (and the test failed) if it has not ended within
    /// `limit`, and under a memory cap of [`MEMORY_CAP`] bytes of address space (`prlimit --as`,
    /// util-linux): for inputs that must be refused quickly instead of running without end or
    /// allocating without bound. An allocation beyond the cap fails at once (the binary aborts
    /// with "memory allocation of N bytes failed"), and the assertions on the [`Run`] then say
    /// that it hit the cap.
    pub fn run_within<I, S>(&self, args: I, limit: Duration) -> Run
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        self.run_limited(args, limit, false)
    }

    /// As [`Cli::run_within`], with standard output a pipe whose reader has gone before the
    /// binary writes (`… | head -0`): the binary must end quietly, not panic.
    pub fn run_with_stdout_closed<I, S>(&self, args: I, limit: Duration) -> Run
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        self.run_limited(args, limit, true)
    }

    /// Run each row of `table` (a command line, split at white space; the exit code; a
    /// fragment of stderr) within `limit`: it must exit with the code, say the fragment and
    /// not panic. An argument `OUT` becomes a path of its own (not yet created) in `dir`, and
    /// `{dir}` stands for `dir` in the command line and in the fragment.
    #[track_caller]
    pub fn refuses_all(&self, table: &[(&str, i32, &str)], dir: &Path, limit: Duration) {
        let d = dir.to_string_lossy();
        for (k, (line, code, says)) in table.iter().enumerate() {
            let line = line.replace("{dir}", &d);
            let run = self.run_within(args_of(&line, &dir.join(format!("out{k}"))), limit);
            run.fails(*code).says(&says.replace("{dir}", &d));
            if run.stderr.contains("panicked") {
                run.fail("panicked");
            }
        }
    }

    /// Run each command line of `commands` (as in [`Cli::refuses_all`]) with its standard
    /// output closed early ([`Cli::run_with_stdout_closed`]): each must succeed with nothing
    /// on stderr about the write (no panic, no broken pipe, no error).
    pub fn ends_quietly_on_a_closed_pipe(&self, commands: &[&str], dir: &Path, limit: Duration) {
        for (k, line) in commands.iter().enumerate() {
            let run =
                self.run_with_stdout_closed(args_of(line, &dir.join(format!("out{k}"))), limit);
            run.succeeds();
            for bad in ["panicked", "Broken pipe", "error:"] {
                if run.stderr.contains(bad) {
                    run.fail(&format!("said `{bad}`"));
                }
            }
        }
    }

    fn run_limited<I, S>(&self, args: I, limit: Duration, close_stdout: bool) -> Run
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let args = collect(args);
        let line = self.line(&args);
        let mut capped = Command::new(PRLIMIT);
        capped
            .arg(format!("--as={MEMORY_CAP}"))
            .arg("--")
            .arg(&self.bin)
            .args(&args);
        if let Some(d) = &self.dir {
            capped.current_dir(d);
        }
        let mut spawned = start(capped, line.clone()).unwrap_or_else(|(line, e)| {
            panic!("cannot start `{line}` under {PRLIMIT} (util-linux, for the memory cap): {e}")
        });
        let mut child = spawned.child.take().expect("just started");
        if close_stdout {
            drop(child.stdout.take());
        }
        // read both streams while it runs, so that a full pipe cannot stall it
        let drain = |r: Option<Box<dyn Read + Send>>| {
            std::thread::spawn(move || {
                let mut buf = Vec::new();
                if let Some(mut r) = r {
                    let _ = r.read_to_end(&mut buf);
                }
                buf
            })
        };
        let out = drain(
            child
                .stdout
                .take()
                .map(|r| Box::new(r) as Box<dyn Read + Send>),
        );
        let err = drain(
            child
                .stderr
                .take()
                .map(|r| Box::new(r) as Box<dyn Read + Send>),
        );
        let started = Instant::now();
        let status = loop {
            match child.try_wait() {
                Ok(Some(status)) => break status,
                Ok(None) if started.elapsed() < limit => {
                    std::thread::sleep(Duration::from_millis(20));
                }
                Ok(None) => {
                    let _ = child.kill();
                    let _ = child.wait();
                    panic!("`{line}` did not end within {limit:?}");
                }
                Err(e) => panic!("`{line}`: {e}"),
            }
        };
        let output = Output {
            status,
            stdout: out.join().unwrap_or_default(),
            stderr: err.join().unwrap_or_default(),
        };
        Run::new(line, output)
    }

    /// Start it with stdout and stderr piped (read when it is waited for); it is killed if
    /// the test ends before [`Spawned::wait`].
    pub fn spawn<I, S>(&self, args: I) -> Spawned
    where
        I: IntoIterator<Item = S>,
        S: AsRef<OsStr>,
    {
        let args = collect(args);
        let line = self.line(&args);
        start(self.command(&args), line)
            .unwrap_or_else(|(line, e)| panic!("cannot start `{line}`: {e}"))
    }

    fn line(&self, args: &[OsString]) -> String {
        let name = Path::new(&self.bin)
            .file_name()
            .unwrap_or(self.bin.as_os_str())
            .to_string_lossy()
            .into_owned();
        std::iter::once(name)
            .chain(args.iter().map(|a| a.to_string_lossy().into_owned()))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// The memory cap of [`Cli::run_within`] and the runs it makes: 1 GiB of address space.
pub const MEMORY_CAP: u64 = 1 << 30;

/// util-linux's `prlimit`, which runs a command under a resource limit (the workspace has no
/// `unsafe` for a `setrlimit` between fork and exec).
const PRLIMIT: &str = "/usr/bin/prlimit";

/// Start `c` (for `line`) with stdin empty and stdout and stderr piped.
fn start(mut c: Command, line: String) -> Result<Spawned, (String, std::io::Error)> {
    match c
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
    {
        Ok(child) => Ok(Spawned {
            line,
            child: Some(child),
        }),
        Err(e) => Err((line, e)),
    }
}

/// A command line split at white space, `OUT` replaced by `out`.
fn args_of(line: &str, out: &Path) -> Vec<OsString> {
    line.split_whitespace()
        .map(|a| {
            if a == "OUT" {
                out.as_os_str().to_owned()
            } else {
                OsString::from(a)
            }
        })
        .collect()
}

fn collect<I, S>(args: I) -> Vec<OsString>
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    args.into_iter().map(|a| a.as_ref().to_owned()).collect()
}

/// A finished run. The assertions panic with the command line, the exit status and both
/// streams; they return the run so that they chain.
#[derive(Debug)]
pub struct Run {
    line: String,
    /// The exit status.
    pub status: ExitStatus,
    stdout: String,
    stderr: String,
}

impl Run {
    fn new(line: String, o: Output) -> Run {
        Run {
            line,
            status: o.status,
            stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
            stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
        }
    }

    /// The exit code (`None`: ended by a signal).
    pub fn code(&self) -> Option<i32> {
        self.status.code()
    }

    /// What it printed on stdout.
    pub fn stdout(&self) -> &str {
        &self.stdout
    }

    /// What it printed on stderr.
    pub fn stderr(&self) -> &str {
        &self.stderr
    }

    /// Whether it ended because an allocation failed (as under [`Cli::run_within`]'s memory
    /// cap): Rust's "memory allocation of N bytes failed" and an abort.
    pub fn ran_out_of_memory(&self) -> bool {
        self.status.code().is_none() && self.stderr.contains("memory allocation of")
    }

    fn fail(&self, what: &str) -> ! {
        let cap = if self.ran_out_of_memory() {
            format!(" — it ran out of memory (the cap is {MEMORY_CAP} bytes of address space)")
        } else {
            String::new()
        };
        panic!(
            "`{}` {what}{cap}\nexit status: {}\n--- stderr:\n{}--- stdout:\n{}",
            self.line, self.status, self.stderr, self.stdout
        )
    }

    /// Assert it succeeded.
    #[track_caller]
    pub fn succeeds(&self) -> &Run {
        if !self.status.success() {
            self.fail("failed");
        }
        self
    }

    /// Assert it succeeded; its stdout.
    #[track_caller]
    pub fn ok(&self) -> String {
        self.succeeds().stdout.clone()
    }

    /// Assert it succeeded and printed a clap `--help`: the names in its command list, each by
    /// its own line (`  NAME  description`), in order.
    #[track_caller]
    pub fn help_commands(&self) -> Vec<String> {
        self.ok()
            .lines()
            .skip_while(|l| *l != "Commands:")
            .skip(1)
            .take_while(|l| !l.is_empty())
            .filter_map(|l| l.split_whitespace().next().map(str::to_string))
            .collect()
    }

    /// Assert it exited with `code`.
    #[track_caller]
    pub fn fails(&self, code: i32) -> &Run {
        if self.status.code() != Some(code) {
            self.fail(&format!("did not exit with {code}"));
        }
        self
    }

    /// Assert stderr holds `needle`.
    #[track_caller]
    pub fn says(&self, needle: &str) -> &Run {
        if !self.stderr.contains(needle) {
            self.fail(&format!("did not say `{needle}` on stderr"));
        }
        self
    }

    /// Assert stderr is one line (one message).
    #[track_caller]
    pub fn one_message(&self) -> &Run {
        if self.stderr.lines().count() != 1 {
            self.fail("did not print exactly one line on stderr");
        }
        self
    }

    /// Assert stdout is empty (no partial output).
    #[track_caller]
    pub fn no_stdout(&self) -> &Run {
        if !self.stdout.is_empty() {
            self.fail("printed on stdout");
        }
        self
    }
}

/// A started binary (see [`Cli::spawn`]), killed and reaped if dropped before
/// [`Spawned::wait`].
pub struct Spawned {
    line: String,
    child: Option<Child>,
}

impl Spawned {
    fn child(&mut self) -> &mut Child {
        self.child.as_mut().expect("not yet waited for")
    }

    /// Its process id.
    pub fn id(&self) -> u32 {
        self.child.as_ref().map_or(0, Child::id)
    }

    /// Its stdout, to read while it runs (it is then not in the [`Run`]).
    pub fn take_stdout(&mut self) -> ChildStdout {
        self.child().stdout.take().expect("stdout is piped once")
    }

    /// Send it SIGINT (Ctrl-C), as a user stops `freedrop listen`.
    pub fn interrupt(&mut self) {
        let pid = nix::unistd::Pid::from_raw(self.id() as i32);
        nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT)
            .unwrap_or_else(|e| panic!("SIGINT to `{}`: {e}", self.line));
    }

    /// Wait for it to end.
    pub fn wait(mut self) -> Run {
        let child = self.child.take().expect("waited for once");
        let output = child
            .wait_with_output()
            .unwrap_or_else(|e| panic!("`{}`: {e}", self.line));
        Run::new(std::mem::take(&mut self.line), output)
    }
}

impl Drop for Spawned {
    fn drop(&mut self) {
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reserves 2 GiB, but only when its process runs under an address-space limit (as
    /// [`an_allocation_beyond_the_cap_fails_fast`] runs it): on its own it does nothing.
    #[test]
    #[ignore = "run under the memory cap by an_allocation_beyond_the_cap_fails_fast"]
    fn allocates_beyond_the_cap() {
        let limits = std::fs::read_to_string("/proc/self/limits").unwrap_or_default();
        let capped = limits
            .lines()
            .any(|l| l.starts_with("Max address space") && !l.contains("unlimited"));
        if capped {
            let v: Vec<u8> = Vec::with_capacity(2 << 30);
            std::hint::black_box(&v);
        }
    }

    /// The memory cap of `run_within` (and so of every row of `refuses_all`): a run that asks
    /// for more than 1 GiB ends at once, and the runner says it ran out of memory under the cap.
    #[test]
    fn an_allocation_beyond_the_cap_fails_fast() {
        let me = std::env::current_exe().unwrap();
        let started = Instant::now();
        let run = Cli::new(me).run_within(
            [
                "--exact",
                "cli::tests::allocates_beyond_the_cap",
                "--ignored",
                "--test-threads=1",
            ],
            Duration::from_secs(20),
        );
        assert!(started.elapsed() < Duration::from_secs(10), "{run:?}");
        assert!(run.ran_out_of_memory(), "{run:?}");
        assert!(
            run.stderr()
                .contains("memory allocation of 2147483648 bytes failed"),
            "{run:?}"
        );
        let said = std::panic::catch_unwind(|| {
            run.fails(2);
        })
        .unwrap_err();
        let said = said.downcast_ref::<String>().unwrap();
        assert!(
            said.contains("it ran out of memory (the cap is 1073741824 bytes of address space)"),
            "{said}"
        );
    }
}
