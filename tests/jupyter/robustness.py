"""Bad input and interrupts against `geardyn kernel`, through jupyter_client (run by
tests/kernel.rs): errors name the cell's line and the session goes on; an interrupt request and
SIGINT stop a long engine run, show its progress line, and keep the session; malformed requests
get error replies; a plot of millions of points is reduced; module-qualified completion and
inspection; a report is shown as HTML. Prints one line per check; exit 1 on the first failure.
"""
import os
import signal
import sys
import threading
import time

from jupyter_client.manager import start_new_kernel

TIMEOUT = 60
# A 1D run-up of the paper's pair long enough to be interrupted (224 M steps, nothing recorded:
# 5 s or more here; the interrupt comes after 1.5 s).
LONG_RUN = """
let data = #{ module: 3.175*mm, pressure_angle: 20*deg, face_width: 26*mm, rack: "A", bore: 20*mm };
let pair = mesh(gear(data + #{ name: "pinion", teeth: 28, helix_angle: 20*deg }),
                gear(data + #{ name: "wheel", teeth: 53, helix_angle: -20*deg }), #{ backlash: 50*um });
let model = oned(pair, #{ stiffness: 2e8*N_per_m, torque: 100*Nm, inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2, damping_ratio: 0.05 });
let before = "kept";
let r = model.simulate(runup(1000*rpm, 15000*rpm, 1000*s), #{ steps_per_mesh: 32, record: "none" });
"""


def check(cond, what):
    if not cond:
        print("FAILED", what, flush=True)
        sys.exit(1)
    print("ok", what, flush=True)


def run(kc, code, interrupt=None):
    """Execute `code`; returns (reply content, [iopub messages of this request])."""
    msg_id = kc.execute(code)
    if interrupt:
        threading.Timer(1.5, interrupt).start()
    outs = []
    while True:
        m = kc.get_iopub_msg(timeout=TIMEOUT)
        if m["parent_header"].get("msg_id") != msg_id:
            continue
        if m["msg_type"] == "status" and m["content"]["execution_state"] == "idle":
            break
        outs.append(m)
    while True:
        reply = kc.get_shell_msg(timeout=TIMEOUT)
        if reply["parent_header"].get("msg_id") == msg_id:
            return reply["content"], outs


def of_type(outs, t):
    return [m["content"] for m in outs if m["msg_type"] == t]


def main():
    km, kc = start_new_kernel(kernel_name="geardyn")
    try:
        rep, outs = run(kc, "let a = 21;\nlet b = a * undefined_b;")
        err = of_type(outs, "error")
        check(rep["status"] == "error" and len(err) == 1, "a runtime error is an error reply")
        tb = "\n".join(err[0]["traceback"])
        check(":2:" in tb and "<cell" in tb and "^" in tb, "the error names the cell's line, with a caret")
        rep, outs = run(kc, "let c = (1 + ;")
        check(rep["status"] == "error" and ":1:" in "\n".join(of_type(outs, "error")[0]["traceback"]), "a syntax error too")
        rep, outs = run(kc, "a * 2")
        check(of_type(outs, "execute_result")[0]["data"]["text/plain"] == "42", "the session goes on after errors")
        rep, outs = run(kc, "spectrogam(1)")
        check("did you mean `spectrogram`" in of_type(outs, "error")[0]["evalue"], "a misspelt function gets a suggestion")

        t0 = time.time()
        rep, outs = run(kc, LONG_RUN, interrupt=km.interrupt_kernel)
        dt = time.time() - t0
        check(rep["status"] == "error" and dt < 8, f"an interrupt request stops a long run ({dt:.1f} s)")
        check("interrupted" in rep["evalue"], "the reply says it was interrupted")
        progress = [d for d in of_type(outs, "display_data") if (d.get("transient") or {}).get("display_id")]
        updates = of_type(outs, "update_display_data")
        check(len(progress) == 1 and len(updates) >= 1, f"progress is one updating line ({len(updates)} updates)")
        check("stopped" in updates[-1]["data"]["text/plain"], "the line ends saying where the run stopped")
        rep, outs = run(kc, "before + \" \" + a")
        check(of_type(outs, "execute_result")[0]["data"]["text/plain"] == "kept 21", "the session survives the interrupt")

        pid = km.provisioner.pid if km.provisioner else None
        if pid:
            rep, outs = run(kc, LONG_RUN, interrupt=lambda: os.kill(pid, signal.SIGINT))
            check(rep["status"] == "error" and "interrupted" in rep["evalue"], "SIGINT stops a long run too")
            rep, outs = run(kc, "a")
            check(rep["status"] == "ok", "and the kernel lives on")

        # Malformed and unknown requests are answered with errors.
        s = kc.session
        s.send(kc.shell_channel.socket, "execute_request", content={"code": 5})
        r = kc.get_shell_msg(timeout=TIMEOUT)
        check(r["msg_type"] == "execute_reply" and r["content"]["status"] == "error", "a malformed execute_request gets an error reply")
        s.send(kc.shell_channel.socket, "frobnicate_request", content={})
        r = kc.get_shell_msg(timeout=TIMEOUT)
        check(r["msg_type"] == "frobnicate_reply" and r["content"]["status"] == "error", "an unknown request gets an error reply")
        kc.shell_channel.socket.send_multipart([b"<IDS|MSG>", b"bad signature", b"{}", b"{}", b"{}", b"{}"])
        rep, outs = run(kc, "a + 1")
        check(rep["status"] == "ok", "a message with a bad signature is dropped and the kernel goes on")

        # A plot of 2.24 M points is reduced to a picture of bounded size.
        rep, outs = run(kc, "let m2 = oned(pair, #{ stiffness: 2e8*N_per_m, torque: 100*Nm, inertia1: 0.0115*kg*m**2, inertia2: 0.0115*kg*m**2 });\nplot(m2.simulate(runup(1000*rpm, 15000*rpm, 10*s), #{ steps_per_mesh: 32 }).mesh_force)")
        svg = of_type(outs, "execute_result")[0]["data"].get("image/svg+xml", "")
        check(0 < len(svg) < 2_000_000, f"a 2.24 M-point plot is shown reduced ({len(svg) / 1e3:.0f} kB)")

        # "Run all": after a failing cell the queued cells are aborted, not run.
        ids = [kc.execute(c) for c in ["let q = 1;", "nonexistent_fn();", "q = 2;", "q = 3;"]]
        replies = {}
        while len(replies) < len(ids):
            r = kc.get_shell_msg(timeout=TIMEOUT)
            replies[r["parent_header"].get("msg_id")] = r["content"]["status"]
        statuses = [replies[i] for i in ids]
        check(statuses == ["ok", "error", "aborted", "aborted"], f"cells queued after an error are aborted ({statuses})")
        rep, outs = run(kc, "q")
        check(of_type(outs, "execute_result")[0]["data"]["text/plain"] == "1", "and were not run")

        rep, outs = run(kc, 'import "std/bearings" as brg;')
        kc.complete("let k = brg::sk", 15)
        r = kc.get_shell_msg(timeout=TIMEOUT)
        check(set(r["content"]["matches"]) == {"brg::skf_6203", "brg::skf_6205"}, "module-qualified completion")
        kc.inspect("brg::skf_6203(1000*N)", 8)
        r = kc.get_shell_msg(timeout=TIMEOUT)
        check(r["content"]["found"] and "17 mm bore" in r["content"]["data"]["text/plain"], "inspection shows the stdlib doc comment")

        rep, outs = run(kc, 'report("kernel_report.html", [plot(series([0.0, 1.0], [1.0, 2.0]))]);')
        html = [d for d in of_type(outs, "display_data") if "text/html" in d["data"]]
        check(len(html) == 1 and "<svg" in html[0]["data"]["text/html"], "a report is shown as HTML")
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=False)
    print("all robustness checks passed")


if __name__ == "__main__":
    main()
