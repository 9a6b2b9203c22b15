//! `freedrop listen` on a real serial device: a pseudo-terminal pair carries a capture into
//! the listener; the capture file must equal the bytes sent, and its decode the decode of the
//! original.
//!
//! `the_port_vanishes_and_returns` needs `socat` (scripts/setup installs it); without it the
//! test fails, it does not pass unrun.
mod common;
use freedrop_tests::Cli;
use nix::pty::openpty;
use std::io::Write;
use std::os::fd::AsFd;
use std::process::{Command, Stdio};
use std::time::Duration;

fn freedrop() -> Cli {
    Cli::new(env!("CARGO_BIN_EXE_freedrop"))
}

#[test]
fn a_pty_carries_a_capture_into_listen() {
    let pty = openpty(None, None).unwrap();
    let slave = nix::unistd::ttyname(pty.slave.as_fd()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cap = dir.path().join("cap.bin");
    let out = dir.path().join("live");
    let mut child = freedrop().spawn([
        "listen",
        "--port",
        slave.to_str().unwrap(),
        "--baud",
        "115200",
        "--capture",
        cap.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--status",
        "0.2",
    ]);
    std::thread::sleep(Duration::from_millis(800));
    let bytes = common::capture();
    let mut master = std::fs::File::from(pty.master);
    for chunk in bytes.chunks(97) {
        master.write_all(chunk).unwrap();
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(800));
    child.interrupt();
    child.wait().succeeds().says("captured");
    assert_eq!(
        std::fs::read(&cap).unwrap(),
        bytes,
        "the capture file is exactly the bytes sent"
    );
    // the live decode equals the decode of the original
    let orig = dir.path().join("orig.bin");
    std::fs::write(&orig, &bytes).unwrap();
    let ref_out = dir.path().join("ref");
    freedrop()
        .run([
            "decode",
            orig.to_str().unwrap(),
            "--out",
            ref_out.to_str().unwrap(),
        ])
        .ok();
    for f in ["telemetry.csv", "events.csv"] {
        assert_eq!(
            std::fs::read_to_string(out.join(f)).unwrap(),
            std::fs::read_to_string(ref_out.join(f)).unwrap(),
            "{f}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cap.listen.json")).unwrap())
            .unwrap();
    assert_eq!(summary["frames_good"], 14);
    assert_eq!(summary["sets"], 100);
    drop(pty.slave);
}

#[test]
fn an_unreadable_port_is_one_message_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    freedrop()
        .run([
            "listen",
            "--port",
            "/dev/no-such-port",
            "--capture",
            dir.path().join("c.bin").to_str().unwrap(),
        ])
        .fails(2)
        .says("cannot open serial port /dev/no-such-port");
    assert!(
        !dir.path().join("c.bin").exists(),
        "no capture file for a port that never opened"
    );
}

/// socat makes a pty pair reachable by fixed names; killing it makes the port vanish, starting
/// it again brings it back under the same name.
fn socat(dev: &std::path::Path, host: &std::path::Path) -> std::process::Child {
    let c = Command::new("socat")
        .args([
            format!("pty,raw,echo=0,link={}", dev.display()),
            format!("pty,raw,echo=0,link={}", host.display()),
        ])
        .stderr(Stdio::null())
        .spawn()
        .expect("socat (scripts/setup installs it)");
    for _ in 0..100 {
        if dev.exists() && host.exists() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    c
}

#[test]
fn the_port_vanishes_and_returns() {
    let dir = tempfile::tempdir().unwrap();
    let (dev, host) = (dir.path().join("ttyDROP"), dir.path().join("ttyHOST"));
    let mut s = socat(&dev, &host);
    let cap = dir.path().join("cap.bin");
    let mut child = freedrop().spawn([
        "listen",
        "--port",
        dev.to_str().unwrap(),
        "--capture",
        cap.to_str().unwrap(),
        "--status",
        "0",
    ]);
    std::thread::sleep(Duration::from_millis(600));
    let bytes = common::capture();
    let (a, b) = bytes.split_at(bytes.len() / 2);
    // (the writer stays open: socat ends when its pty's last user closes it)
    let mut w1 = std::fs::OpenOptions::new().write(true).open(&host).unwrap();
    w1.write_all(a).unwrap();
    std::thread::sleep(Duration::from_millis(500));
    s.kill().unwrap();
    drop(w1);
    s.wait().unwrap();
    let _ = std::fs::remove_file(&dev);
    let _ = std::fs::remove_file(&host);
    std::thread::sleep(Duration::from_millis(1200));
    let mut s = socat(&dev, &host);
    std::thread::sleep(Duration::from_millis(1500)); // the listener retries every 500 ms
    let mut w2 = std::fs::OpenOptions::new().write(true).open(&host).unwrap();
    w2.write_all(b).unwrap();
    std::thread::sleep(Duration::from_millis(600));
    child.interrupt();
    let o = child.wait();
    s.kill().unwrap();
    s.wait().unwrap();
    drop(w2);
    o.succeeds().says("re-opening").says("is back");
    let err = o.stderr();
    assert_eq!(
        std::fs::read(&cap).unwrap(),
        bytes,
        "nothing lost or doubled across the outage"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("cap.listen.json")).unwrap())
            .unwrap();
    assert_eq!(
        summary["outages"].as_array().unwrap().len(),
        1,
        "{}\n{err}",
        summary["outages"]
    );
    assert!(summary["outages"][0]["back_at_s"].as_f64().is_some());
    assert_eq!(
        summary["outages"][0]["offset"].as_u64(),
        Some(a.len() as u64)
    );
}

/// The firmware core at the far end of a pty: a slow link drops frames during the drop; after
/// it, `listen --auto-replay` asks for every gap and the firmware's record fills them.
#[test]
fn auto_replay_after_the_drop_fills_every_gap() {
    use freedrop_firmware::layout::standard_9;
    use freedrop_firmware::onboard::Onboard;
    use freedrop_firmware::record::Record;
    use freedrop_shared::wire::Encoding;
    use freedrop_tests::Noise;
    use freedrop_tests::firmware::config;
    use freedrop_tests::link::{Forward, Link};
    use nix::fcntl::{FcntlArg, OFlag, fcntl};
    use std::io::Read;

    let pty = openpty(None, None).unwrap();
    let slave = nix::unistd::ttyname(pty.slave.as_fd()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let cap = dir.path().join("cap.bin");
    let out = dir.path().join("out");
    let mut child = freedrop().spawn([
        "listen",
        "--port",
        slave.to_str().unwrap(),
        "--capture",
        cap.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--auto-replay",
        "--arm",
        "--status",
        "0",
    ]);
    std::thread::sleep(Duration::from_millis(800));
    let master = std::fs::File::from(pty.master);
    let flags = fcntl(&master, FcntlArg::F_GETFL).unwrap();
    fcntl(
        &master,
        FcntlArg::F_SETFL(OFlag::from_bits_truncate(flags) | OFlag::O_NONBLOCK),
    )
    .unwrap();
    let mut record: Box<Record<9, 5120>> = Box::default();
    let cfg = config("PTY", 2000, 20, Encoding::Raw);
    // the firmware's serial port: the pty's master, so many bytes a poll
    let mut link = Link::to(Forward(&master));
    let mut t = Onboard::new(Noise(7), standard_9([1.0, 0.0, 0.0]), cfg, &mut record);
    let mut rx = [0u8; 256];
    let mut feed = |t: &mut Onboard<'_, Noise, 9, 5120>| {
        if let Ok(n) = (&master).read(&mut rx) {
            rx[..n].iter().for_each(|&b| t.receive(b));
        }
    };
    // wait for the listener's Arm command
    for _ in 0..200 {
        feed(&mut t);
        if t.is_armed() {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        t.is_armed(),
        "listen --arm armed the firmware over the uplink"
    );
    // 0.5 s of drop at 2,000 sets/s on a link (16 kB/s) too slow for raw frames (38 kB/s)
    for i in 0..1000u64 {
        let now = i * 500;
        if i == 100 {
            t.release(now);
        }
        t.tick(now);
        link.allow(8);
        t.poll(now, &mut link);
        std::thread::sleep(Duration::from_micros(500));
    }
    t.disarm();
    assert!(t.counters().unsent > 0, "the slow link dropped frames");
    // after the drop: a fast link, and the listener's replay requests
    for k in 0..3000u64 {
        feed(&mut t);
        link.allow(4096);
        t.poll(1_000_000 + k * 1000, &mut link);
        std::thread::sleep(Duration::from_millis(1));
    }
    std::thread::sleep(Duration::from_millis(300));
    child.interrupt();
    child.wait().succeeds().says("replay round 1");
    let link: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("link.json")).unwrap()).unwrap();
    let seg = &link["segments"][0];
    assert_eq!(seg["sets"], 1000, "{link}");
    assert_eq!(seg["sets_missing"], 0);
    assert!(seg["replayed_sets"].as_u64().unwrap() > 0);
    assert_eq!(seg["duplicate_conflicts"], 0);
    drop(pty.slave);
}
