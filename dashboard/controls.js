// The operator's controls: the task forms, e-stop, reset and the token button; and the
// message area where the API's problems are shown with their detail.

import { askForToken, idempotencyKey, post } from "./api.js";
import { el } from "./panels.js";

const MAX_MESSAGES = 5;

function message(kind, title, detail) {
  const box = document.getElementById("messages");
  const item = el("div", { class: `msg ${kind}`, role: kind === "error" ? "alert" : "status" },
      el("strong", { class: "title", text: title }),
      detail ? el("span", { class: "detail", text: detail }) : null,
      el("button", { type: "button", class: "close", title: "dismiss", text: "×",
                     onclick: () => item.remove() }));
  box.prepend(item);
  while (box.children.length > MAX_MESSAGES) box.lastElementChild.remove();
  if (kind === "info") setTimeout(() => item.remove(), 6000);
}

export const showError = (title, detail) => message("error", title, detail);
export const showInfo = (title, detail) => message("info", title, detail);

function binOf(select) {
  return select.value ? { bin: select.value } : {};
}

/** Wires the forms and buttons; `onTask(task)` gets each task a submit created. */
export function installControls({ reportError, onTask }) {
  const submit = (form, build) => form.addEventListener("submit", async (e) => {
    e.preventDefault();
    const button = form.querySelector("button[type=submit]");
    button.disabled = true;
    try {
      const task = await post("/v1/tasks", build(), {
        headers: { "Idempotency-Key": idempotencyKey() },
      });
      onTask(task);
      showInfo(`${task.id} queued`, `${task.kind}${task.spec.epc ? " " + task.spec.epc : ""}`);
    } catch (err) {
      reportError(err);
    } finally {
      button.disabled = false;
    }
  });
  submit(document.getElementById("retrieve-form"), () => ({
    kind: "retrieve",
    epc: document.getElementById("retrieve-epc").value.trim().toUpperCase(),
    ...binOf(document.getElementById("retrieve-bin")),
  }));
  submit(document.getElementById("sort-form"), () => ({
    kind: "sort",
    class: document.getElementById("sort-class").value.trim(),
    ...binOf(document.getElementById("sort-bin")),
  }));
  submit(document.getElementById("inventory-form"), () => ({ kind: "inventory" }));

  document.getElementById("estop-button").addEventListener("click", async () => {
    try {
      const cell = await post("/v1/cell/estop", { reason: "e-stop pressed on the dashboard" });
      showInfo("E-stop", `the cell is ${cell.mode}`);
    } catch (err) {
      reportError(err);
    }
  });
  document.getElementById("reset-button").addEventListener("click", async () => {
    try {
      const cell = await post("/v1/cell/reset", undefined);
      showInfo("Reset", `the cell is ${cell.mode}`);
    } catch (err) {
      reportError(err);
    }
  });
  document.getElementById("token-button").addEventListener("click", () => {
    askForToken("Give another token (its role decides what this page may do).")
        .then(() => showInfo("Token changed"));
  });
}
