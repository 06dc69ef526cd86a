# SPDX-License-Identifier: BSD-3-Clause
"""The Python module as a process sees it: Ctrl-C, peak memory against the command line's, and
where `cmake --install` puts the package. Each case runs Python in a child process."""
import os
import re
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from conftest import run_cli

HERE = os.path.dirname(os.path.abspath(__file__))


def child(code, **kw):
    return subprocess.Popen([sys.executable, "-c", textwrap.dedent(code)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def test_ctrl_c_stops_a_long_run_and_the_module_still_works():
    # About 4M triangles in 4 parts on 2 threads: tens of seconds, far longer than the wait below.
    p = child("""
        import sys, time, bitemesh
        print("ready", flush=True)
        try:
            bitemesh.mesh("square", size="0.0007", threads=2, parts=4)
            print("finished", flush=True)
        except KeyboardInterrupt:
            print("interrupted %.3f" % time.monotonic(), flush=True)
        m = bitemesh.mesh("square", size="0.1")
        print("after", len(m.triangles), flush=True)
    """)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(2.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    lines = out.split("\n")
    assert lines[0].startswith("interrupted"), out + err
    latency = float(lines[0].split()[1]) - sent
    print("KeyboardInterrupt %.3f s after SIGINT" % latency)
    assert latency < 1.0, "KeyboardInterrupt %.3f s after SIGINT" % latency
    assert lines[1].startswith("after") and int(lines[1].split()[1]) > 100


def peak_rss_kib_of_cli(cli, args):
    code = ("import resource, subprocess, sys; r = subprocess.run(sys.argv[1:]); "
            "print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code, cli, *args], capture_output=True, text=True, check=True).stdout
    code_, kib = out.split()
    assert code_ == "0"
    return int(kib)


def test_a_million_triangles_from_python_take_no_more_memory_than_the_cli(cli, tmp_path):
    """The run's own memory: the peak RSS of the Python process above what it held once bitemesh
    (so Python and NumPy) was imported, against the command line's peak RSS for the same mesh. (The
    interpreter and NumPy themselves are about 30 MB: docs/python.md has both figures.)"""
    args = ["mesh", "square", "--size", "0.0015", "--quiet"]
    cli_kib = peak_rss_kib_of_cli(cli, args)
    p = child("""
        import re, bitemesh
        def status(key):
            return int(re.search(key + r":\\s+(\\d+) kB", open("/proc/self/status").read()).group(1))
        base = status("VmRSS")
        m = bitemesh.mesh("square", size="0.0015")
        print(len(m.triangles), base, status("VmHWM"))
    """)
    out, err = p.communicate(timeout=600)
    assert p.returncode == 0, err
    triangles, base, peak = map(int, out.split())
    assert triangles > 1_000_000
    print("cli %d KiB, python %d KiB (%d after import): run %.3f x the cli's" % (cli_kib, peak, base, (peak - base) / cli_kib))
    assert peak - base <= 1.2 * cli_kib


def test_cmake_install_puts_the_package_where_python_finds_it(tmp_path):
    build = os.environ.get("BITEMESH_BUILD_DIR")
    if not build:
        pytest.skip("BITEMESH_BUILD_DIR is not set")
    stage = tmp_path / "stage"
    r = subprocess.run(["cmake", "--install", build, "--component", "python", "--prefix", "/usr/local"],
                       env=dict(os.environ, DESTDIR=str(stage)), capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    found = [d for d, _, files in os.walk(stage) if "__init__.py" in files]
    assert len(found) == 1, found
    site = os.path.dirname(found[0])
    installed = "/" + os.path.relpath(site, stage)
    path = subprocess.run([sys.executable, "-c", "import sys; print('\\n'.join(sys.path))"], capture_output=True,
                          text=True, check=True, env={"PATH": os.environ.get("PATH", "")}).stdout.split()
    assert installed in path, (installed, path)
    assert any(re.match(r"_core\..*\.so$", f) for f in os.listdir(found[0]))
    for f in ("__init__.pyi", "py.typed"):
        assert os.path.exists(os.path.join(found[0], f))
    # And what was installed imports and meshes, from that directory alone.
    r = subprocess.run([sys.executable, "-c", "import bitemesh; print(bitemesh.__file__, len(bitemesh.mesh('square').triangles))"],
                       env={"PYTHONPATH": site, "PATH": os.environ.get("PATH", "")}, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(site)
