//! Ctrl-C: one process-wide flag, polled by the interpreter (and by every long Rust loop).
//! A run stops with a clear message and the REPL session survives. This file is its own test
//! binary because the flag is process-wide and would interrupt tests running beside it.

mod common;

use geardyn::repl::{Outcome, Session};
use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn interrupt_stops_a_running_input_and_keeps_the_session() {
    let out = common::scratch("interrupt");
    let mut s = Session::new(common::quiet_context(&out, &out));
    s.handle("let kept = 42;");
    let t = std::thread::spawn(|| {
        std::thread::sleep(Duration::from_millis(200));
        geardyn::script::run_control::request_interrupt();
    });
    match s.handle("let i = 0; loop { i += 1; }") {
        Outcome::Error(e) => assert!(e.starts_with("error: interrupted by Ctrl-C"), "{e}"),
        other => panic!("the endless loop should have been interrupted, got {other:?}"),
    }
    t.join().unwrap();
    assert_eq!(
        s.handle("kept"),
        Outcome::Text("42".into()),
        "session intact"
    );
}

#[test]
fn sigint_to_a_piped_repl_interrupts_the_running_line_only() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .arg("repl")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    writeln!(stdin, "\"started\"").unwrap();
    let mut line = String::new();
    stdout.read_line(&mut line).unwrap();
    assert_eq!(
        line, "started\n",
        "the REPL is up and its Ctrl-C handler installed"
    );
    writeln!(stdin, "loop {{ }}").unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    writeln!(stdin, "\"after\"").unwrap();
    writeln!(stdin, ":quit").unwrap();
    drop(stdin);
    line.clear();
    stdout.read_line(&mut line).unwrap();
    assert_eq!(line, "after\n", "the session went on after Ctrl-C");
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8(o.stderr).unwrap();
    assert!(stderr.contains("interrupted by Ctrl-C"), "{stderr}");
}
