# Bearer tokens for rfgraspd --auth FILE. Roles: viewer (read), operator (tasks, cancel, e-stop,
# reset), admin (plugin reloads). Use long random secrets; keep the file readable by the daemon only.
tokens:
  - {name: dashboard, token: "change-me-viewer-0000", role: viewer}
  - {name: wms, token: "change-me-operator-0000", role: operator}
  - {name: integrator, token: "change-me-admin-0000", role: admin}
