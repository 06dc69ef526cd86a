#!/usr/bin/env python3
# SPDX-License-Identifier: BSD-3-Clause
"""An interrupted `bitemesh mesh` leaves no partial output (issue 9, safe failure).

    signals.py BITEMESH WORK_DIR

For SIGINT and SIGTERM, twice each: once while the mesh is being computed (before any output is
opened) and once while an output is being written (a temporary file exists beside it). After the
process dies of the signal, every output under its final name must be absent or whole (byte for
byte the output of an uninterrupted run: the mesh is deterministic), and no temporary file may be
left. Standard library only.
"""
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import time

ARGS = ["mesh", "square", "--size", "0.003", "--threads", "2", "--quiet"]
OUTPUTS = ["big.vtu", "big.msh"]


def run_args(binary, out_dir):
    args = [binary] + ARGS
    for name in OUTPUTS:
        args += ["-o", os.path.join(out_dir, name)]
    return args


def digest(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)


def cpu_seconds(pid):
    """The CPU time the process has used so far (Linux /proc), or None once it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            fields = f.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime + stime


def interrupt(binary, out_dir, sig, while_writing, reference):
    fresh(out_dir)
    p = subprocess.Popen(run_args(binary, out_dir), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 600
    sent_at = None
    while p.poll() is None and time.monotonic() < deadline:
        names = os.listdir(out_dir)
        writing = any(".tmp-" in n for n in names)
        if while_writing and writing:
            sent_at = "while writing " + ", ".join(sorted(names))
        elif not while_writing and not names:
            # A state, not a time: the process has done 0.2 s of work (of the several seconds that
            # meshing takes) and opened no output yet, so it is inside the meshing.
            used = cpu_seconds(p.pid)
            if used is not None and used >= 0.2 and not os.listdir(out_dir):
                sent_at = "while meshing (after %.2f s of CPU)" % used
        if sent_at:
            p.send_signal(sig)
            break
        time.sleep(0.0005)
    _, err = p.communicate(timeout=600)
    label = "%s %s" % (signal.Signals(sig).name, "while writing" if while_writing else "while meshing")
    if sent_at is None:
        return ["%s: the run ended (exit %s) before the moment came; stderr: %s" % (label, p.returncode, err.decode())]
    problems = []
    if p.returncode != -sig:
        problems.append("%s: exit status %s, expected death by the signal (%d)" % (label, p.returncode, -sig))
    left = sorted(os.listdir(out_dir))
    for name in left:
        if ".tmp-" in name:
            problems.append("%s: temporary file %s left behind" % (label, name))
        elif name not in reference:
            problems.append("%s: unexpected file %s" % (label, name))
        elif digest(os.path.join(out_dir, name)) != reference[name]:
            problems.append("%s: %s exists but is not the whole output" % (label, name))
    if not while_writing and left:
        problems.append("%s: outputs exist although the signal came before any write: %s" % (label, left))
    print("%s (%s): left %s" % (label, sent_at, left or "nothing"))
    return problems


def main():
    binary, work = sys.argv[1], sys.argv[2]
    ref_dir = os.path.join(work, "reference")
    fresh(ref_dir)
    subprocess.run(run_args(binary, ref_dir), check=True, stdout=subprocess.DEVNULL)
    reference = {name: digest(os.path.join(ref_dir, name)) for name in OUTPUTS}
    problems = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        for while_writing in (False, True):
            problems += interrupt(binary, os.path.join(work, "run"), sig, while_writing, reference)
    for p in problems:
        print("FAIL:", p)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
