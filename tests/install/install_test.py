#!/usr/bin/env python3
"""rfgrasp installed as a user installs it, then run from there as an operator runs it.

  --what tree  `cmake --install` (runtime and sdk, stripped) into a staging folder (DESTDIR);
               rfgraspd started from it with no --config and no --data-dir finds the installed
               cell config, robot, plugins and weights and its state folder, serves the
               installed dashboard, and runs an inventory and a retrieve, submitted with the
               installed rfgraspctl.
  --what sdk   the same staged install; plugins/examples/planner_tag_view is configured and
               built out of the tree against the staged SDK (find_package(rfgrasp_sdk)), copied
               into the running daemon's plugin folder, hot-reloaded into the planner slot, and
               a retrieve runs with it.
  --what deb   `cpack -G DEB` makes the packages; their control fields, conffiles, scripts and
               contents are checked. As root, with rfgrasp not installed already, they are
               installed with apt-get, the daemon runs as the rfgrasp user from /usr/bin with
               /etc/rfgrasp/cell.yaml through a retrieve, and the packages are purged again.
"""

import argparse
import glob
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, text=True, **kw)


def http(port, method, path, body=None):
    data = None if body is None else json.dumps(body).encode()
    req = urllib.request.Request(f"http://127.0.0.1:{port}{path}", data=data, method=method)
    if data is not None:
        req.add_header("Content-Type", "application/json")
    try:
        with urllib.request.urlopen(req, timeout=30) as r:
            return r.status, json.loads(r.read() or b"null")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"null")


class Daemon:
    """rfgraspd started from an installed tree, stopped with SIGTERM."""

    def __init__(self, exe, port, log_path, user=None, extra=()):
        cmd = [exe, "--listen", f"127.0.0.1:{port}", *extra]
        if user:
            cmd = ["setpriv", f"--reuid={user}", f"--regid={user}", "--init-groups", *cmd]
        print("+", " ".join(cmd), flush=True)
        self.log = open(log_path, "w")
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT)
        self.port = port
        deadline = time.time() + 90
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise AssertionError(f"rfgraspd exited at start-up:\n{open(log_path).read()}")
            try:
                if http(port, "GET", "/readyz")[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.2)
        raise AssertionError("rfgraspd not ready in 90 s")

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(timeout=40)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError("rfgraspd did not drain within 40 s of SIGTERM")
        self.log.close()
        if self.proc.returncode != 0:
            raise AssertionError(f"rfgraspd exited with {self.proc.returncode}")


def check(cond, what):
    if not cond:
        raise AssertionError(what)
    print("ok:", what, flush=True)


def retrieve_with(ctl, port):
    """An inventory, then a retrieve of the first tag, through the installed rfgraspctl."""
    url = ["--url", f"http://127.0.0.1:{port}"]
    run([ctl, *url, "inventory", "--wait", "--timeout", "300"], stdout=subprocess.DEVNULL)
    status, tags = http(port, "GET", "/v1/tags")
    check(status == 200 and tags["tags"], f"the inventory found tags ({len(tags['tags'])})")
    epc = sorted(t["epc"] for t in tags["tags"])[0]
    out = run([ctl, *url, "retrieve", "--epc", epc, "--wait", "--timeout", "300"],
              stdout=subprocess.PIPE).stdout
    check("succeeded" in out, f"the retrieve of {epc} succeeded")


def check_dashboard(prefix, port):
    """The installed daemon serves the installed dashboard's files (not the source tree's)."""
    folder = os.path.join(prefix, "share", "rfgrasp", "dashboard")
    for name in ("index.html", "app.js", "style.css"):
        check(os.path.isfile(os.path.join(folder, name)), f"the dashboard's {name} is installed")
    check(not os.path.exists(os.path.join(folder, "README.md")), "its README stays in the source")
    with open(os.path.join(folder, "app.js"), "rb") as f:
        installed = f.read()
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/dashboard/app.js", timeout=30) as r:
        check(r.status == 200 and r.read() == installed and
              r.headers["Content-Type"].startswith("text/javascript"),
              "the installed daemon serves the installed dashboard")
    with urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=30) as r:
        check(r.headers["Content-Type"].startswith("text/html"), "/ is the dashboard's page")


def stage_install(build, stage):
    env = dict(os.environ, DESTDIR=stage)
    for component in ("runtime", "sdk"):
        run(["cmake", "--install", build, "--component", component, "--strip"], env=env,
            stdout=subprocess.DEVNULL)
    prefix = stage + cache_value(build, "CMAKE_INSTALL_PREFIX")
    return prefix


def cache_value(build, key):
    with open(os.path.join(build, "CMakeCache.txt")) as f:
        for line in f:
            if line.startswith(key + ":"):
                return line.split("=", 1)[1].strip()
    raise AssertionError(f"{key} is not in the build's cache")


def test_tree(args, tmp):
    prefix = stage_install(args.build, os.path.join(tmp, "stage"))
    exe = os.path.join(prefix, "bin", "rfgraspd")
    version = run([exe, "--version"], stdout=subprocess.PIPE).stdout.strip()
    check(version.startswith("rfgraspd "), f"the installed daemon reports {version!r}")
    for tool in ("rfgraspctl", "rfgrasp-calibrate", "rfgrasp-robot", "rfgrasp-sim"):
        out = run([os.path.join(prefix, "bin", tool), "--version"], stdout=subprocess.PIPE)
        check(out.stdout.split()[1] == version.split()[1], f"{tool} --version matches")
    port = free_port()
    d = Daemon(exe, port, os.path.join(tmp, "rfgraspd.log"))
    try:
        status, caps = http(port, "GET", "/v1/capabilities")
        check(status == 200 and caps["cell"]["hardware"] == "sim", "the installed cell is the simulated one")
        plugin_dir = os.path.join(prefix, "lib", "rfgrasp", "plugins")
        status, plugins = http(port, "GET", "/v1/plugins")
        for slot in plugins["plugins"]:
            check(slot["path"].startswith(plugin_dir),
                  f"the {slot['slot']} slot loaded the installed {slot['path']}")
        check_dashboard(prefix, port)
        retrieve_with(os.path.join(prefix, "bin", "rfgraspctl"), port)
    finally:
        d.stop()
    state = glob.glob(os.path.join(tmp, "stage", "**", "lib", "rfgrasp", "journal.db"),
                      recursive=True)
    check(state and "/var/lib/rfgrasp/" in state[0], f"the journal is in the state folder {state}")


def test_sdk(args, tmp):
    prefix = stage_install(args.build, os.path.join(tmp, "stage"))
    b = os.path.join(tmp, "build-tag-view")
    run(["cmake", "-S", os.path.join(args.source, "plugins", "examples", "planner_tag_view"),
         "-B", b, f"-DCMAKE_PREFIX_PATH={prefix}", "-DCMAKE_BUILD_TYPE=Release"],
        stdout=subprocess.DEVNULL)
    run(["cmake", "--build", b, "-j2"], stdout=subprocess.DEVNULL)
    so = os.path.join(b, "libplanner_tag_view.so")
    check(os.path.exists(so), "the sample plugin built out of the tree against the staged SDK")
    port = free_port()
    d = Daemon(os.path.join(prefix, "bin", "rfgraspd"), port, os.path.join(tmp, "rfgraspd.log"))
    try:
        shutil.copy(so, os.path.join(prefix, "lib", "rfgrasp", "plugins"))
        status, slot = http(port, "POST", "/v1/plugins/planner/reload",
                            {"path": "libplanner_tag_view.so"})
        check(status == 200 and slot["name"] == "planner_tag_view" and
              slot["version"] == "1.0.0", f"the planner slot hot-reloaded it: {status} {slot}")
        status, plugins = http(port, "GET", "/v1/plugins")
        swaps = [w for w in plugins["swaps"] if w["path"].endswith("libplanner_tag_view.so")]
        check(len(swaps) == 1 and swaps[0]["ok"] and
              swaps[0]["from_version"].startswith("planner_rf_gbsp") and
              swaps[0]["to_version"] == "planner_tag_view 1.0.0",
              f"the swap is on record: {swaps}")
        retrieve_with(os.path.join(prefix, "bin", "rfgraspctl"), port)
        status, plugins = http(port, "GET", "/v1/plugins")
        planner = [p for p in plugins["plugins"] if p["slot"] == "planner"][0]
        check(planner["name"] == "planner_tag_view" and planner["healthy"],
              "the retrieve ran with the out-of-tree planner, which stayed healthy")
    finally:
        d.stop()


def dpkg_field(deb, field):
    return run(["dpkg-deb", "-f", deb, field], stdout=subprocess.PIPE).stdout.strip()


def test_deb(args, tmp):
    out = os.path.join(tmp, "debs")
    run(["cpack", "-G", "DEB", "-B", out], cwd=args.build, stdout=subprocess.DEVNULL)
    debs = sorted(glob.glob(os.path.join(out, "*.deb")))
    runtime = [d for d in debs if os.path.basename(d).startswith("rfgrasp_")]
    dev = [d for d in debs if os.path.basename(d).startswith("rfgrasp-dev_")]
    check(len(runtime) == 1 and len(dev) == 1, f"cpack made rfgrasp and rfgrasp-dev: {debs}")
    runtime, dev = runtime[0], dev[0]
    depends = dpkg_field(runtime, "Depends")
    for lib in ("libc6", "libtorch", "libopencv", "libfastrtps", "libsqlite3", "adduser"):
        check(lib in depends, f"rfgrasp depends on {lib}")
    check("rfgrasp" in dpkg_field(dev, "Package"), "rfgrasp-dev is named")
    ctrl = os.path.join(tmp, "control")
    run(["dpkg-deb", "-e", runtime, ctrl])
    conffiles = open(os.path.join(ctrl, "conffiles")).read().split()
    check(conffiles == ["/etc/rfgrasp/cell.yaml", "/etc/default/rfgraspd"],
          f"the conffiles are the cell config and the daemon's defaults: {conffiles}")
    for script in ("postinst", "prerm", "postrm"):
        check(os.access(os.path.join(ctrl, script), os.X_OK), f"the package has a {script}")
    files = run(["dpkg-deb", "-c", runtime], stdout=subprocess.PIPE).stdout
    for path in ("./usr/bin/rfgraspd", "./usr/bin/rfgraspctl", "./usr/bin/rfgrasp-calibrate",
                 "./usr/lib/rfgrasp/plugins/libplanner_rf_gbsp.so",
                 "./usr/lib/rfgrasp/plugins/libgrasp_rf_dqn.so",
                 "./usr/share/rfgrasp/robots/ur5e_cell.urdf",
                 "./usr/share/rfgrasp/weights/grasp_rf_dqn.pt",
                 "./usr/share/rfgrasp/cells/real-example.yaml", "./etc/rfgrasp/cell.yaml",
                 "./usr/share/rfgrasp/dashboard/index.html",
                 "./usr/share/rfgrasp/dashboard/app.js",
                 "./usr/lib/systemd/system/rfgraspd.service",
                 "./usr/lib/sysusers.d/rfgrasp.conf"):
        check(path in files, f"rfgrasp ships {path}")
    check("libtest_" not in files, "the test plugins stay out of the package")
    dev_files = run(["dpkg-deb", "-c", dev], stdout=subprocess.PIPE).stdout
    check("/cmake/rfgrasp_sdk/rfgrasp_sdk-config.cmake" in dev_files and
          "./usr/include/rfgrasp/plugins/sdk/planner.hpp" in dev_files,
          "rfgrasp-dev ships the SDK's headers and CMake package")

    installed = subprocess.run(["dpkg", "-s", "rfgrasp"], capture_output=True).returncode == 0
    if os.geteuid() != 0 or installed:
        print("not root, or rfgrasp already installed here: the packages were checked, not "
              "installed", flush=True)
        return
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    run(["apt-get", "install", "-y", runtime, dev], env=env,
        stdout=subprocess.DEVNULL)
    try:
        check(subprocess.run(["getent", "passwd", "rfgrasp"]).returncode == 0,
              "the package made the rfgrasp user")
        st = os.stat("/var/lib/rfgrasp")
        check(st.st_uid == int(run(["id", "-u", "rfgrasp"], stdout=subprocess.PIPE).stdout),
              "/var/lib/rfgrasp belongs to rfgrasp")
        if shutil.which("systemd-analyze"):
            v = subprocess.run(["systemd-analyze", "verify",
                                "/usr/lib/systemd/system/rfgraspd.service"],
                               capture_output=True, text=True)
            check(v.returncode == 0 and not v.stderr.strip(),
                  f"systemd-analyze verify finds nothing wrong with the unit {v.stderr.strip()}")
        port = free_port()
        d = Daemon("/usr/bin/rfgraspd", port, os.path.join(tmp, "rfgraspd.log"), user="rfgrasp")
        try:
            retrieve_with("/usr/bin/rfgraspctl", port)
        finally:
            d.stop()
        check(os.path.exists("/var/lib/rfgrasp/journal.db"),
              "the daemon kept its journal in /var/lib/rfgrasp")
    finally:
        run(["apt-get", "purge", "-y", "rfgrasp", "rfgrasp-dev"], env=env,
            stdout=subprocess.DEVNULL)
    check(not os.path.exists("/etc/rfgrasp/cell.yaml") and
          not os.path.exists("/var/lib/rfgrasp"), "purging removed the config and the state")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--what", choices=["tree", "sdk", "deb"], required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--source", required=True)
    args = ap.parse_args()
    args.build = os.path.abspath(args.build)
    tmp = tempfile.mkdtemp(prefix=f"rfgrasp-install-{args.what}-")
    try:
        {"tree": test_tree, "sdk": test_sdk, "deb": test_deb}[args.what](args, tmp)
    except (AssertionError, subprocess.CalledProcessError, KeyError, OSError) as e:
        print(f"FAIL: {e}", file=sys.stderr)
        for log in glob.glob(os.path.join(tmp, "*.log")):
            print(f"--- {log}\n{open(log).read()[-4000:]}", file=sys.stderr)
        return 1
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"install test ({args.what}): passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
