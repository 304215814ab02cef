"""A stdlib-only client for rfgraspd's REST/SSE API (see api/openapi.yaml).

    from rfgrasp_client import Client
    c = Client("http://127.0.0.1:8080")
    task = c.submit({"kind": "retrieve", "epc": "3034257BF7194E4000000001"}, idempotency_key="o-17")
    print(c.wait(task["id"])["state"])
    for event in c.events():          # server-sent events, resumable with last_event_id
        print(event["id"], event["type"])
"""
import json
import time
import urllib.error
import urllib.request


class ApiError(Exception):
    """An RFC 7807 problem returned by the daemon."""

    def __init__(self, status, problem):
        self.status = status
        self.problem = problem
        super().__init__(f"{status}: {problem.get('detail', problem)}")


class Client:
    def __init__(self, url="http://127.0.0.1:8080", token=None, timeout_s=30.0):
        self.url = url.rstrip("/")
        self.token = token
        self.timeout_s = timeout_s

    def _request(self, method, path, body=None, headers=None):
        data = None if body is None else json.dumps(body).encode()
        req = urllib.request.Request(self.url + path, data=data, method=method)
        req.add_header("Accept", "application/json")
        if data is not None:
            req.add_header("Content-Type", "application/json")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        for k, v in (headers or {}).items():
            req.add_header(k, v)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout_s) as resp:
                return json.loads(resp.read() or b"{}")
        except urllib.error.HTTPError as e:
            raw = e.read()
            try:
                problem = json.loads(raw)
            except ValueError:
                problem = {"detail": raw.decode(errors="replace")}
            raise ApiError(e.code, problem) from None

    def submit(self, task, idempotency_key=None):
        headers = {"Idempotency-Key": idempotency_key} if idempotency_key else None
        return self._request("POST", "/v1/tasks", task, headers)

    def task(self, task_id):
        return self._request("GET", f"/v1/tasks/{task_id}")

    def tasks(self, state=None):
        return self._request("GET", "/v1/tasks" + (f"?state={state}" if state else ""))["tasks"]

    def cancel(self, task_id):
        return self._request("POST", f"/v1/tasks/{task_id}/cancel")

    def cell(self):
        return self._request("GET", "/v1/cell")

    def estop(self, reason="e-stop from the Python client"):
        return self._request("POST", "/v1/cell/estop", {"reason": reason})

    def reset(self):
        return self._request("POST", "/v1/cell/reset")

    def wait(self, task_id, timeout_s=600.0, poll_s=0.5):
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            t = self.task(task_id)
            if t["state"] not in ("queued", "running"):
                return t
            time.sleep(poll_s)
        raise TimeoutError(f"task {task_id} still not finished after {timeout_s} s")

    def events(self, last_event_id=None):
        """Yields events as dicts; the first is {'type': 'snapshot', ...}."""
        req = urllib.request.Request(self.url + "/v1/events")
        req.add_header("Accept", "text/event-stream")
        if self.token:
            req.add_header("Authorization", "Bearer " + self.token)
        if last_event_id:
            req.add_header("Last-Event-ID", str(last_event_id))
        with urllib.request.urlopen(req, timeout=None) as resp:
            event = {}
            for raw in resp:
                line = raw.decode().rstrip("\n")
                if not line:
                    if event:
                        yield event
                    event = {}
                elif line.startswith(":"):
                    continue
                elif line.startswith("id: "):
                    event["id"] = int(line[4:])
                elif line.startswith("event: "):
                    event["type"] = line[7:]
                elif line.startswith("data: "):
                    event["data"] = json.loads(line[6:])
