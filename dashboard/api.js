// The daemon's REST API as the page calls it: every call carries the bearer token kept in
// sessionStorage; a 401 asks for a token (one dialog for all the calls waiting) and retries;
// any other error becomes an ApiError holding the problem+json's title and detail.

const TOKEN_KEY = "rfgrasp.token";

export class ApiError extends Error {
  constructor(status, title, detail) {
    super(detail || title || `HTTP ${status}`);
    this.status = status;
    this.title = title || `HTTP ${status}`;
    this.detail = detail || "";
  }
}

export function token() {
  return sessionStorage.getItem(TOKEN_KEY) || "";
}

export function authHeaders(extra = {}) {
  const h = { ...extra };
  const t = token();
  if (t) h.Authorization = `Bearer ${t}`;
  return h;
}

let pendingPrompt = null;

/** Shows the token dialog (once, however many calls wait on it); resolves when one is given. */
export function askForToken(reason) {
  if (pendingPrompt) return pendingPrompt;
  const dialog = document.getElementById("token-dialog");
  const form = document.getElementById("token-form");
  const input = document.getElementById("token-input");
  document.getElementById("token-reason").textContent =
      reason || "The daemon runs with --auth: give a token from its auth file.";
  input.value = "";
  pendingPrompt = new Promise((resolve) => {
    const onSubmit = (e) => {
      e.preventDefault();
      const value = input.value.trim();
      if (!value) return;
      sessionStorage.setItem(TOKEN_KEY, value);
      form.removeEventListener("submit", onSubmit);
      dialog.close();
      pendingPrompt = null;
      resolve(value);
    };
    form.addEventListener("submit", onSubmit);
  });
  if (!dialog.open) dialog.showModal();
  input.focus();
  return pendingPrompt;
}

/** The problem+json of a failed answer, or its status line when it has none. */
export async function problemOf(response) {
  let title = `HTTP ${response.status}`;
  let detail = response.statusText || "";
  try {
    const body = await response.json();
    if (body && typeof body === "object") {
      title = body.title || title;
      detail = body.detail || detail;
    }
  } catch {
    // not JSON: keep the status line
  }
  return new ApiError(response.status, title, detail);
}

/**
 * One API call. `body` (an object) is sent as JSON. Resolves to the parsed JSON (or the
 * Response itself with `raw`); rejects with an ApiError.
 */
export async function call(method, path, { body, headers = {}, raw = false } = {}) {
  for (;;) {
    const h = authHeaders(headers);
    const init = { method, headers: h, cache: "no-store" };
    if (body !== undefined) {
      h["Content-Type"] = "application/json";
      init.body = JSON.stringify(body);
    }
    let response;
    try {
      response = await fetch(path, init);
    } catch (e) {
      throw new ApiError(0, "The daemon cannot be reached", String(e.message || e));
    }
    if (response.status === 401) {
      const problem = await problemOf(response);
      await askForToken(token() ? `The token was refused: ${problem.detail}` : problem.detail);
      continue;
    }
    if (raw) return response;
    if (!response.ok) throw await problemOf(response);
    const type = response.headers.get("Content-Type") || "";
    return type.includes("json") ? response.json() : response.text();
  }
}

export const get = (path, options) => call("GET", path, options);
export const post = (path, body, options = {}) => call("POST", path, { ...options, body });

/** A key that makes a repeated click of one submit create one task. */
export function idempotencyKey() {
  if (globalThis.crypto && typeof crypto.randomUUID === "function") {
    return `dashboard-${crypto.randomUUID()}`;
  }
  const bytes = new Uint8Array(16);
  crypto.getRandomValues(bytes);
  return `dashboard-${Array.from(bytes, (b) => b.toString(16).padStart(2, "0")).join("")}`;
}
