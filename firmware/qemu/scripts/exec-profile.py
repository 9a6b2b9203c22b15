#!/usr/bin/env python3
"""Instructions per function and per context (main loop, sample interrupt, HIL port) from a
QEMU execution log of the firmware/qemu build.

Make the log by running the HIL with a `qemu-system-arm` wrapper earlier on PATH that adds
`-d exec,nochain,in_asm,int -D LOG` to QEMU's arguments, e.g.

    mkdir -p /tmp/qwrap && cat > /tmp/qwrap/qemu-system-arm <<'EOF'
    #!/bin/sh
    exec /usr/bin/qemu-system-arm "$@" -d exec,nochain,in_asm,int -D ${QLOG:-/tmp/exec.log}
    EOF
    chmod +x /tmp/qwrap/qemu-system-arm
    PATH=/tmp/qwrap:$PATH QLOG=/tmp/exec.log target/release/freedrop-hil run --run 204 \
        --target qemu --rate 10000 --encoding compressed --baud 4000000 --block 128 --out /tmp/p
    firmware/qemu/scripts/exec-profile.py /tmp/exec.log --sets 2581

Every executed translation block (`Trace` line) counts the guest instructions its
translation (`IN:` block) had, less what did not run: a block QEMU rewound for I/O
(`cpu_io_recompile`) counts the instructions before the one it was rewound to, a block whose
chain was stopped before it (an interrupt, the icount budget) counts none. The context is
the exception being handled (`Taking exception`, tail-chaining and returns, from `int`):
vector 24 is TIMER0 (the sample interrupt), 16 UART0 RX (the HIL port), none the main loop.
With nochain the log is large (about 700 MB for run 204) and the profiled run is slower in
wall time; instruction counts are those of the run (the HIL's batching may differ a little).
"""
import argparse
import collections
import re
import sys

TRACE = re.compile(r"^Trace \d+: (0x[0-9a-f]+) \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\] (.*)$")
INSN = re.compile(r"^0x([0-9a-f]+):")
REWOUND = re.compile(r"^cpu_io_recompile: rewound execution of TB to ([0-9a-f]+)")
STOPPED = re.compile(r"^Stopped execution of TB chain before (0x[0-9a-f]+)")
ELEMENT = re.compile(r"^\.\.\.loading from element (\d+)")
CONTEXT = {None: "main loop", 24: "sample interrupt", 16: "HIL port (UART0 RX)"}


def demangle(s):
    """Rust legacy mangling (_ZN...17h<hash>E) to a readable path."""
    if not s.startswith("_ZN"):
        return s
    i, parts = 3, []
    while i < len(s) and s[i].isdigit():
        j = i
        while s[j].isdigit():
            j += 1
        n = int(s[i:j])
        parts.append(s[j:j + n])
        i = j + n
    if parts and re.fullmatch(r"h[0-9a-f]{16}", parts[-1]):
        parts.pop()
    out = "::".join(parts)
    for a, b in [("$LT$", "<"), ("$GT$", ">"), ("$u20$", " "), ("$RF$", "&"), ("$C$", ","),
                 ("..", "::"), ("$u7b$", "{"), ("$u7d$", "}"), ("$BP$", "*"), ("$u5b$", "["),
                 ("$u5d$", "]"), ("$u27$", "'"), ("$u3b$", ";")]:
        out = out.replace(a, b)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("log")
    ap.add_argument("--sets", type=float, default=1.0, help="divide by this many sets")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--pcs", metavar="SUBSTRING",
                    help="also list the blocks (start address) of functions matching this")
    a = ap.parse_args()
    insns = {}  # tc.ptr -> guest instruction addresses
    pending = None  # addresses of the last IN: block, for the next new Trace
    stack = []  # exceptions being handled (vector numbers)
    counts = collections.Counter()
    pcs = collections.Counter()  # (context, block address) for --pcs
    last = None  # (key, ptr) of the last Trace counted
    after_exit = False
    with open(a.log, errors="replace") as f:
        for line in f:
            if line.startswith("Trace"):
                m = TRACE.match(line)
                if not m:
                    continue
                ptr, sym = m.group(1), m.group(3).strip()
                if pending is not None:
                    insns[ptr] = pending
                    pending = None
                n = len(insns.get(ptr, ()))
                key = (CONTEXT.get(stack[-1] if stack else None, str(stack[-1:])), sym)
                counts[key] += n
                pc = int(m.group(2), 16)
                if a.pcs and a.pcs in sym:
                    pcs[(key[0], pc)] += n
                last = (key, ptr, pc)
                continue
            if line.startswith("IN:"):
                pending = []
                continue
            if pending is not None:
                m = INSN.match(line)
                if m:
                    pending.append(int(m.group(1), 16))
                    continue
            m = REWOUND.match(line)
            if m and last:
                key, ptr, start = last
                addrs = insns.get(ptr, [])
                pc = int(m.group(1), 16)
                done = addrs.index(pc) if pc in addrs else len(addrs)
                counts[key] -= len(addrs) - done
                if (key[0], start) in pcs:
                    pcs[(key[0], start)] -= len(addrs) - done
                last = None
                continue
            m = STOPPED.match(line)
            if m and last and last[1] == m.group(1):
                key, ptr, start = last
                counts[key] -= len(insns.get(ptr, []))
                if (key[0], start) in pcs:
                    pcs[(key[0], start)] -= len(insns.get(ptr, []))
                last = None
                continue
            if line.startswith("Taking exception 5 [IRQ]"):
                stack.append(None)
                after_exit = False
                continue
            if line.startswith("Taking exception 8 [QEMU v7M exception exit]"):
                after_exit = True
                continue
            if after_exit and line.startswith("...successful exception return"):
                if stack:
                    stack.pop()
                after_exit = False
                continue
            m = ELEMENT.match(line)
            if m:
                v = int(m.group(1))
                if stack:
                    stack[-1] = v
                after_exit = False
    by_ctx = collections.Counter()
    for (ctx, _), n in counts.items():
        by_ctx[ctx] += n
    for ctx, total in sorted(by_ctx.items(), key=lambda kv: -kv[1]):
        print(f"== {ctx}: {total / a.sets:,.0f} instructions per set")
        rows = sorted(((n, s) for (c, s), n in counts.items() if c == ctx), reverse=True)
        for n, s in rows[: a.top]:
            if n / a.sets >= 0.5:
                print(f"  {n / a.sets:9,.1f}  {demangle(s)}")
    if a.pcs:
        print(f"== blocks of {a.pcs}: context, address, instructions per set")
        for (ctx, pc), n in sorted(pcs.items(), key=lambda kv: -kv[1]):
            if n / a.sets >= 0.5:
                print(f"  {ctx:20} 0x{pc:08x} {n / a.sets:9,.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
