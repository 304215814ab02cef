#!/usr/bin/env python3
"""The API contract against a live rfgraspd.

Starts the daemon on the simulated cell (with an auth file, a small queue and few event
streams, so that the limits can be reached), drives every operation of api/openapi.yaml to its
success and to each documented error it can be brought to, and checks every answer against the
contract: the status must be documented for the operation, the content type must be one the
contract gives, and the body must validate against its schema (python3-jsonschema). Statuses
the contract documents that no request here can reach are listed in UNREACHABLE with why; any
other documented status left unexercised fails the test, as does any undocumented answer.
"""

import argparse
import http.client
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import warnings

import jsonschema
import yaml

VIEWER, OPERATOR, ADMIN = "viewer-token-0001", "operator-token-0001", "admin-token-0001"
TARGET_EPC = "3034257BF400B7800000002A"  # open-block.yaml's target

# (method, path template, status): why no request of this test reaches it.
UNREACHABLE = {
    ("POST", "/v1/tasks", "503"): "the journal failing or the daemon shutting down",
    ("GET", "/healthz", "503"): "a daemon shutting down or out of file descriptors",
    ("POST", "/v1/cell/reset", "409"): "a cause that persists (the simulated cell's clear)",
    ("GET", "/", "404"): "a daemon whose dashboard folder is missing (api/test covers it)",
}


# What each kind of request below must be answered (the label it is checked with); 200 when
# unlabelled or not listed.
EXPECTED = {
    "no token": 401, "viewer": 403, "operator": 403, "cross-site": 403, "DELETE": 405,
    "unknown": 404, "no slot": 404, "no inventory yet": 404,
    "finished": 409, "a succeeded task": 409, "same key, other body": 409,
    "key too long": 400, "bad state": 400, "bad Last-Event-ID": 400, "outside the folder": 400,
    "form body": 415, "text body": 415, "bad EPC": 422, "wrong ABI": 422,
    "body too large": 413, "queue full": 429, "stream cap": 503, "e-stop": 503,
    "queued": 201, "held": 201, "filling": 201, "refilling": 201, "retrieve": 201,
    "canceled": 201, "no frame yet": 404, "no such file": 404, "unchanged": 304,
}


class Contract:
    def __init__(self, spec):
        self.spec = spec
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            self.resolver = jsonschema.RefResolver.from_schema(spec)
        self.seen = set()
        self.failures = []
        self.client = None  # the Client whose last answer's headers check() looks at

    def response(self, method, template, status):
        op = self.spec["paths"][template][method.lower()]
        r = op["responses"].get(str(status))
        if r is None:
            return None
        while "$ref" in r:
            r = self.resolver.resolve(r["$ref"])[1]
        return r

    def check(self, method, template, status, content_type, body, what=""):
        """Checks one answer; returns its JSON (or text)."""
        where = f"{method} {template} -> {status}{' (' + what + ')' if what else ''}"
        self.seen.add((method, template, str(status)))
        if status != EXPECTED.get(what, 200):
            self.failures.append(f"{where}: expected {EXPECTED.get(what, 200)}: {body[:200]!r}")
        r = self.response(method, template, status)
        if r is None:
            self.failures.append(f"{where}: status not in the contract; body {body[:200]!r}")
            return None
        # The headers the contract documents for the answer (Location, Retry-After, Allow, ...).
        sent = self.client.last_headers if self.client else None
        for name in r.get("headers", {}):
            if sent is not None and name.lower() not in sent:
                self.failures.append(f"{where}: no {name} header, which the contract gives")
        content = r.get("content", {})
        media = (content_type or "").split(";")[0].strip()
        if not content:
            if body:
                self.failures.append(f"{where}: the contract gives no body, got {body[:100]!r}")
            return None
        if media not in content:
            self.failures.append(f"{where}: content type {media!r}, contract: {list(content)}")
            return None
        schema = content[media].get("schema")
        if media.endswith("json"):
            try:
                value = json.loads(body)
            except ValueError as e:
                self.failures.append(f"{where}: not JSON ({e}): {body[:200]!r}")
                return None
        elif media.startswith("image/"):
            value = body  # binary: its type and status are what the contract gives
        else:
            value = body.decode() if isinstance(body, bytes) else body
        if schema is not None and media.endswith("json"):
            self.validate(where, value, schema)
        return value

    def validate_message(self, event, data):
        """One message of the stream: the snapshot is a Snapshot; every other message is an
        Event whose data has the schema of the event's type (a type without one fails)."""
        where = f"GET /v1/events: {event}"
        value = json.loads(data)
        schemas = self.spec["components"]["schemas"]
        if event == "snapshot":
            return self.validate(where, value, {"$ref": "#/components/schemas/Snapshot"})
        self.validate(where, value, {"$ref": "#/components/schemas/Event"})
        if value.get("type") != event:
            self.failures.append(f"{where}: the message carries type {value.get('type')}")
        if event not in schemas:
            self.failures.append(f"{where}: the contract has no schema for this event type")
        else:
            self.validate(where + " data", value.get("data"), {"$ref": f"#/components/schemas/{event}"})

    def validate(self, where, value, schema):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            validator = jsonschema.Draft7Validator(schema, resolver=self.resolver)
            errors = sorted(validator.iter_errors(value), key=lambda e: list(e.path))
        for e in errors[:3]:
            path = "/".join(str(p) for p in e.path)
            self.failures.append(f"{where}: /{path}: {e.message[:300]}")

    def unexercised(self):
        missing = []
        for template, ops in self.spec["paths"].items():
            for method, op in ops.items():
                for status in op["responses"]:
                    key = (method.upper(), template, status)
                    if key not in self.seen and key not in UNREACHABLE:
                        missing.append(" ".join(key))
        return missing


class Client:
    def __init__(self, port):
        self.port = port
        self.last_headers = None

    def call(self, method, target, body=None, token=None, headers=None, raw=None):
        h = dict(headers or {})
        if token:
            h["Authorization"] = f"Bearer {token}"
        data = raw
        if body is not None:
            data = json.dumps(body).encode()
            h.setdefault("Content-Type", "application/json")
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=30)
        c.request(method, target, body=data, headers=h)
        r = c.getresponse()
        payload = r.read()
        self.last_headers = {k.lower(): v for k, v in r.getheaders()}
        c.close()
        return r.status, r.getheader("Content-Type", ""), payload


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def write_cell(dirname, args, port):
    src = args.source
    with open(os.path.join(dirname, "auth.yaml"), "w") as f:
        f.write("tokens:\n"
                f"  - {{name: viewer, token: {VIEWER}, role: viewer}}\n"
                f"  - {{name: operator, token: {OPERATOR}, role: operator}}\n"
                f"  - {{name: admin, token: {ADMIN}, role: admin}}\n")
    with open(os.path.join(dirname, "cell.yaml"), "w") as f:
        f.write(f"""cell: {{name: contract, hardware: sim}}
robot:
  urdf: {src}/configs/robots/ur5e_cell.urdf
  home_q_rad: [3.14159, -1.2, 1.0, -1.37, -1.57, 0.0]
rf:
  reference_tags:
    - {{epc: "E28011700000020000000001", p_W: [0.30, -0.55, 0.0]}}
    - {{epc: "E28011700000020000000002", p_W: [0.95, 0.45, 0.12]}}
    - {{epc: "E28011700000020000000003", p_W: [0.55, 0.15, 0.22]}}
plugins:
  dir: {args.plugin_dir}
  data_dir: {src}/plugins/grasp_rf_dqn/weights
api:
  listen: "127.0.0.1:{port}"
  limits: {{max_queued_tasks: 3, max_event_subscribers: 1, max_body_bytes: 4096}}
sim: {{scenario: {src}/configs/scenarios/open-block.yaml, seed: 3}}
dds: {{enabled: false}}
""")


def wait_task(client, task_id, timeout_s=120):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        _, _, body = client.call("GET", f"/v1/tasks/{task_id}", token=VIEWER)
        t = json.loads(body)
        if t["state"] in ("succeeded", "failed", "canceled", "interrupted"):
            return t
        time.sleep(0.2)
    raise RuntimeError(f"task {task_id} did not finish in {timeout_s} s")


def read_events(port, token, last_event_id=None, count=2):
    """Opens the stream and returns up to `count` messages' (event, data) pairs: fewer when
    the stream is quiet for 2 s (the socket stays open for the caller to close)."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    extra = f"Last-Event-ID: {last_event_id}\r\n" if last_event_id is not None else ""
    s.sendall((f"GET /v1/events HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
               f"Authorization: Bearer {token}\r\n{extra}\r\n").encode())
    buf = b""
    while b"\r\n\r\n" not in buf:
        buf += s.recv(4096)
    head, rest = buf.split(b"\r\n\r\n", 1)
    status = int(head.split(b" ")[1])
    ctype = ""
    for line in head.split(b"\r\n")[1:]:
        k, _, v = line.decode().partition(":")
        if k.lower() == "content-type":
            ctype = v.strip()
    messages = []
    text = rest.decode(errors="replace")
    while status == 200 and len(messages) < count:
        s.settimeout(2.0)
        while "\n\n" not in text:
            try:
                chunk = s.recv(65536)
            except socket.timeout:
                chunk = b""
            if not chunk:
                break
            text += chunk.decode(errors="replace")
        if "\n\n" not in text:
            break
        block, text = text.split("\n\n", 1)
        fields = {}
        for line in block.splitlines():
            k, _, v = line.partition(":")
            if k and not k.startswith(" "):
                fields.setdefault(k, v.strip())
        if "data" in fields:
            messages.append((fields.get("event", "message"), fields["data"]))
    return s, status, ctype, messages


def exercise_dashboard(c, client):
    """The dashboard's files: public, typed, revalidated by ETag, nothing else served."""
    C = c.check
    for template, target in [("/", "/"), ("/dashboard/{file}", "/dashboard/app.js")]:
        st, ct, body = client.call("GET", target)
        C("GET", template, st, ct, body)
        etag = client.last_headers.get("etag", "")
        C("GET", template, *client.call("GET", target, headers={"If-None-Match": etag}),
          "unchanged")
    C("GET", "/dashboard/{file}", *client.call("GET", "/dashboard/missing.js"), "no such file")
    C("GET", "/dashboard/{file}", *client.call("GET", "/dashboard/..%2Fapi%2Fopenapi.yaml"),
      "no such file")


def exercise_camera(c, client, after_retrieve):
    """GET /v1/camera/latest.jpg: 404 until a capture, then the frame and 304 for the same."""
    M, C = "/v1/camera/latest.jpg", c.check
    if not after_retrieve:
        C("GET", M, *client.call("GET", M, token=VIEWER), "no frame yet")
        C("GET", M, *client.call("GET", M), "no token")
        C("GET", M, *client.call("GET", M, token=VIEWER, headers={"Origin": "http://evil.example"}),
          "cross-site")
        return
    st, ct, body = client.call("GET", M, token=VIEWER)
    C("GET", M, st, ct, body)
    if st == 200 and not body.startswith(b"\xff\xd8"):
        c.failures.append(f"GET {M}: the body is not a JPEG: {body[:16]!r}")
    etag = client.last_headers.get("etag", "")
    C("GET", M, *client.call("GET", M, token=VIEWER, headers={"If-None-Match": etag}),
      "unchanged")


def exercise(c, client, args, port):
    T, C = "/v1/tasks", c.check
    inv = {"kind": "inventory"}
    exercise_dashboard(c, client)
    exercise_camera(c, client, after_retrieve=False)
    # Before any inventory: no tags.
    C("GET", "/v1/tags", *client.call("GET", "/v1/tags", token=VIEWER), "no inventory yet")
    st, ct, body = client.call("POST", T, inv, token=OPERATOR, headers={"Idempotency-Key": "inv-1"})
    first = C("POST", T, st, ct, body, "queued")
    C("POST", T, *client.call("POST", T, inv, token=OPERATOR, headers={"Idempotency-Key": "inv-1"}),
      "same key")
    C("POST", T, *client.call("POST", T, {"kind": "inventory", "priority": 5}, token=OPERATOR,
                              headers={"Idempotency-Key": "inv-1"}), "same key, other body")
    C("POST", T, *client.call("POST", T, inv, token=OPERATOR,
                              headers={"Idempotency-Key": "k" * 201}), "key too long")
    C("POST", T, *client.call("POST", T, inv), "no token")
    C("POST", T, *client.call("POST", T, inv, token=VIEWER), "viewer")
    C("POST", T, *client.call("POST", T, raw=b"kind=inventory", token=OPERATOR,
                              headers={"Content-Type": "application/x-www-form-urlencoded"}),
      "form body")
    C("POST", T, *client.call("POST", T, {"kind": "retrieve", "epc": "xyz"}, token=OPERATOR),
      "bad EPC")
    C("POST", T, *client.call("POST", T, raw=b"{" + b" " * 5000 + b"}", token=OPERATOR,
                              headers={"Content-Type": "application/json"}), "body too large")
    inventory = wait_task(client, first["id"])
    assert inventory["state"] == "succeeded", inventory

    # Tasks, one task, tags, the cell, the plugins, the operations routes.
    C("GET", T, *client.call("GET", T + "?limit=5", token=VIEWER))
    C("GET", T, *client.call("GET", T + "?state=bogus", token=VIEWER), "bad state")
    C("GET", T, *client.call("GET", T), "no token")
    C("GET", T, *client.call("GET", T, token=VIEWER, headers={"Origin": "http://evil.example"}),
      "cross-site")
    for template, target in [("/v1/tasks/{id}", f"/v1/tasks/{first['id']}"),
                             ("/v1/tags", "/v1/tags"), ("/v1/cell", "/v1/cell"),
                             ("/v1/plugins", "/v1/plugins"),
                             ("/v1/capabilities", "/v1/capabilities")]:
        C("GET", template, *client.call("GET", target, token=VIEWER))
        C("GET", template, *client.call("GET", target), "no token")
        C("GET", template, *client.call("GET", target, token=VIEWER,
                                        headers={"Origin": "http://evil.example"}), "cross-site")
    C("GET", "/v1/tasks/{id}", *client.call("GET", "/v1/tasks/t-999", token=VIEWER), "unknown")
    caps = json.loads(client.call("GET", "/v1/capabilities", token=VIEWER)[2])
    if ([b["name"] for b in caps["bins"]] != [caps["default_bin"]] or
            caps["api_limits"]["max_queued_tasks"] != 3 or caps["cell"]["hardware"] != "sim" or
            len(caps["plugins"]) != 2):
        c.failures.append(f"GET /v1/capabilities: not this cell's: {caps}")
    for template in ["/healthz", "/readyz", "/metrics", "/v1/openapi.yaml"]:
        C("GET", template, *client.call("GET", template))

    # Wrong methods: 405 (with Allow), for every operation that shares the path.
    for template, target in [
            (T, T), ("/v1/tasks/{id}", f"/v1/tasks/{first['id']}"),
            ("/v1/tasks/{id}/cancel", f"/v1/tasks/{first['id']}/cancel"),
            ("/v1/tasks/{id}/requeue", f"/v1/tasks/{first['id']}/requeue"),
            ("/v1/events", "/v1/events"), ("/v1/tags", "/v1/tags"), ("/v1/cell", "/v1/cell"),
            ("/v1/cell/estop", "/v1/cell/estop"), ("/v1/cell/reset", "/v1/cell/reset"),
            ("/v1/plugins", "/v1/plugins"), ("/v1/capabilities", "/v1/capabilities"),
            ("/v1/plugins/{slot}/reload", "/v1/plugins/planner/reload"),
            ("/healthz", "/healthz"), ("/readyz", "/readyz"), ("/metrics", "/metrics"),
            ("/v1/openapi.yaml", "/v1/openapi.yaml"), ("/", "/"),
            ("/dashboard/{file}", "/dashboard/app.js"),
            ("/v1/camera/latest.jpg", "/v1/camera/latest.jpg")]:
        answer = client.call("DELETE", target, token=ADMIN)
        if answer[0] == 405 and not answer[1].startswith("application/problem+json"):
            c.failures.append(f"DELETE {target}: 405 without a problem")
        for method in c.spec["paths"][template]:
            C(method.upper(), template, *answer, "DELETE")

    # Cancel and requeue: a queued task held behind an e-stop.
    E = "/v1/cell/estop"
    C("POST", E, *client.call("POST", E, {"reason": "contract"}, token=OPERATOR))
    C("POST", E, *client.call("POST", E, {}), "no token")
    C("POST", E, *client.call("POST", E, {}, token=VIEWER), "viewer")
    C("GET", "/readyz", *client.call("GET", "/readyz"), "e-stop")
    queued = C("POST", T, *client.call("POST", T, inv, token=OPERATOR), "held")
    cancel = f"/v1/tasks/{queued['id']}/cancel"
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", cancel, token=OPERATOR))
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", cancel, token=OPERATOR), "finished")
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", cancel), "no token")
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", cancel, token=VIEWER), "viewer")
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", "/v1/tasks/t-999/cancel",
                                                    token=OPERATOR), "unknown")
    requeue = f"/v1/tasks/{queued['id']}/requeue"
    R = "/v1/tasks/{id}/requeue"
    C("POST", R, *client.call("POST", requeue, token=OPERATOR), "canceled")
    C("POST", R, *client.call("POST", requeue, token=OPERATOR), "again")
    C("POST", R, *client.call("POST", f"/v1/tasks/{first['id']}/requeue", token=OPERATOR),
      "a succeeded task")
    C("POST", R, *client.call("POST", requeue), "no token")
    C("POST", R, *client.call("POST", requeue, token=VIEWER), "viewer")
    C("POST", R, *client.call("POST", "/v1/tasks/t-999/requeue", token=OPERATOR), "unknown")
    # Fill the queue (3 tasks): the next submit and a requeue answer 429.
    extra = [C("POST", T, *client.call("POST", T, inv, token=OPERATOR), "filling")
             for _ in range(2)]
    C("POST", T, *client.call("POST", T, inv, token=OPERATOR), "queue full")
    C("POST", "/v1/tasks/{id}/cancel", *client.call("POST", f"/v1/tasks/{extra[0]['id']}/cancel",
                                                    token=OPERATOR))
    C("POST", T, *client.call("POST", T, inv, token=OPERATOR), "refilling")
    C("POST", R, *client.call("POST", f"/v1/tasks/{extra[0]['id']}/requeue", token=OPERATOR),
      "queue full")
    S = "/v1/cell/reset"
    C("POST", S, *client.call("POST", S, token=OPERATOR))
    C("POST", S, *client.call("POST", S), "no token")
    C("POST", S, *client.call("POST", S, token=VIEWER), "viewer")

    # The event stream: the snapshot, then events replayed after an id, validated as Events.
    V = "/v1/events"
    s, st, ct, msgs = read_events(port, VIEWER, last_event_id=0, count=3)
    c.seen.add(("GET", V, str(st)))  # the stream's messages are checked one by one below
    if st != 200 or not ct.startswith("text/event-stream") or len(msgs) < 3:
        c.failures.append(f"GET /v1/events: {st} {ct!r}, {len(msgs)} messages")
    else:
        for event, data in msgs:
            c.validate_message(event, data)
    # One stream is open and the cap is 1: the second is refused with a problem.
    st, ct, body = client.call("GET", V, token=VIEWER)
    C("GET", V, st, ct, body, "stream cap")
    s.close()
    # The server notices the closed stream at its next write: until then the cap still counts it.
    for _ in range(200):
        answer = client.call("GET", V, token=VIEWER, headers={"Last-Event-ID": "x"})
        if answer[0] != 503:
            break
        time.sleep(0.1)
    C("GET", V, *answer, "bad Last-Event-ID")
    C("GET", V, *client.call("GET", V), "no token")
    C("GET", V, *client.call("GET", V, token=VIEWER, headers={"Origin": "http://evil.example"}),
      "cross-site")

    # Plugin reloads.
    P = "/v1/plugins/{slot}/reload"
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload", {}, token=ADMIN))
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload",
                              {"path": "/etc/passwd"}, token=ADMIN), "outside the folder")
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload",
                              {"path": "libtest_plugin_wrong_abi.so"}, token=ADMIN), "wrong ABI")
    C("POST", P, *client.call("POST", "/v1/plugins/nope/reload", {}, token=ADMIN), "no slot")
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload", raw=b"x", token=ADMIN,
                              headers={"Content-Type": "text/plain"}), "text body")
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload", {}), "no token")
    C("POST", P, *client.call("POST", "/v1/plugins/planner/reload", {}, token=OPERATOR),
      "operator")

    # A retrieve to the end: its task, report and events fit the contract.
    st, ct, body = client.call("POST", T, {"kind": "retrieve", "epc": TARGET_EPC}, token=OPERATOR)
    retrieve = C("POST", T, st, ct, body, "retrieve")
    done = wait_task(client, retrieve["id"], 240)
    if done["state"] != "succeeded":
        c.failures.append(f"the retrieve {done['state']}: {done.get('failure_reason')}")
    C("GET", "/v1/tasks/{id}", *client.call("GET", f"/v1/tasks/{retrieve['id']}", token=VIEWER),
      "the retrieve " + done["state"])
    exercise_camera(c, client, after_retrieve=True)
    for _ in range(200):  # until the server has let go of the streams above (the cap is 1)
        s, st, ct, msgs = read_events(port, VIEWER, last_event_id=0, count=5000)
        s.close()
        if st != 503:
            break
        time.sleep(0.1)
    if st != 200 or not msgs or msgs[0][0] != "snapshot":
        c.failures.append(f"GET /v1/events (replay from 0): status {st}, "
                          f"{len(msgs)} messages, first {msgs[:1]}")
    types = set()
    for event, data in msgs:
        types.add(event)
        c.validate_message(event, data)
    for wanted in ("task.created", "task.started", "task.phase", "task.finished",
                   "task.tag_located", "cell.estop", "cell.reset", "plugin.reload_failed",
                   "plugin.swapped"):
        if wanted not in types:
            c.failures.append(f"GET /v1/events: no {wanted} among {sorted(types)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--daemon", required=True)
    ap.add_argument("--source", required=True)
    ap.add_argument("--plugin-dir", required=True)
    args = ap.parse_args()
    args.source = os.path.abspath(args.source)
    args.plugin_dir = os.path.abspath(args.plugin_dir)
    with open(os.path.join(args.source, "api", "openapi.yaml")) as f:
        spec = yaml.safe_load(f)
    contract = Contract(spec)
    with tempfile.TemporaryDirectory(prefix="rfgrasp-contract-") as d:
        port = free_port()
        write_cell(d, args, port)
        log = open(os.path.join(d, "daemon.log"), "w")
        daemon = subprocess.Popen([args.daemon, "--config", os.path.join(d, "cell.yaml"),
                                   "--data-dir", os.path.join(d, "data"),
                                   "--dashboard-dir", os.path.join(args.source, "dashboard"),
                                   "--auth", os.path.join(d, "auth.yaml")],
                                  stdout=log, stderr=subprocess.STDOUT)
        client = Client(port)
        contract.client = client
        try:
            for _ in range(300):
                try:
                    if client.call("GET", "/healthz")[0] == 200:
                        break
                except OSError:
                    pass
                if daemon.poll() is not None:
                    raise RuntimeError("rfgraspd exited at start-up")
                time.sleep(0.1)
            exercise(contract, client, args, port)
        except Exception as e:  # the daemon's log says why
            contract.failures.append(f"the run stopped: {e!r}")
        finally:
            daemon.send_signal(signal.SIGTERM)
            try:
                daemon.wait(30)
            except subprocess.TimeoutExpired:
                daemon.kill()
            log.close()
        missing = contract.unexercised()
        for m in missing:
            contract.failures.append(f"{m}: documented, never exercised (add it or to UNREACHABLE)")
        print(f"contract: {len(contract.seen)} (operation, status) pairs exercised;"
              f" {len(UNREACHABLE)} documented statuses unreachable here")
        if contract.failures:
            print("\n".join(contract.failures))
            with open(os.path.join(d, "daemon.log")) as f:
                print("daemon log (tail):\n" + "".join(f.readlines()[-30:]))
            return 1
    print("contract: every answer fits api/openapi.yaml")
    return 0


if __name__ == "__main__":
    sys.exit(main())
