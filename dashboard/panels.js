// The panels' DOM, rebuilt from the page's model. Text from the daemon (EPCs, plugin names,
// reasons) goes in as textContent only, never as markup.

export const PHASES = ["localizing", "exploring", "grasping", "verifying", "placing"];
const FINAL = new Set(["succeeded", "failed", "canceled", "interrupted"]);

export function el(tag, attrs = {}, ...children) {
  const n = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === null || v === false) continue;
    if (k === "class") n.className = v;
    else if (k === "text") n.textContent = v;
    else if (k.startsWith("on")) n.addEventListener(k.slice(2), v);
    else n.setAttribute(k, v === true ? "" : String(v));
  }
  for (const c of children) {
    if (c === null || c === undefined) continue;
    n.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return n;
}

const $ = (id) => document.getElementById(id);
const fixed = (v, digits = 3) => (typeof v === "number" ? v.toFixed(digits) : "–");

export function isFinal(task) {
  return FINAL.has(task.state);
}

export function targetOf(task) {
  const s = task.spec || {};
  if (s.kind === "retrieve") return s.epc || "";
  if (s.kind === "sort") return s.class || "";
  return "";
}

export function renderCell(cell) {
  const mode = cell ? cell.mode : "unknown";
  for (const id of ["cell-mode", "cell-mode-text"]) {
    $(id).textContent = mode;
    $(id).dataset.mode = mode;
  }
  document.body.dataset.mode = mode;
  if (!cell) return;
  $("cell-name").textContent = cell.name;
  $("cell-hardware").textContent = cell.hardware;
  $("cell-fault").textContent = cell.fault || "none";
  $("cell-running").textContent = cell.running_task || "none";
  $("cell-queued").textContent = String(cell.queued_tasks);
  const g = cell.gripper || {};
  $("cell-gripper").textContent = typeof g.width_m === "number"
      ? `${(g.width_m * 1000).toFixed(1)} mm${g.object_detected ? ", holding" : ""}` : "–";
  $("cell-joints").textContent = (cell.q_rad || []).map((q) => q.toFixed(2)).join("  ");
}

/**
 * The shown task's phases as a timeline: its report's phases when finished, else those its
 * task.phase events gave so far (`live`: [{phase, start_s, end_s}]).
 */
export function renderTimeline(task, live, running) {
  const list = $("timeline");
  const bar = $("timeline-bar");
  list.replaceChildren();
  bar.replaceChildren();
  if (!task) {
    $("task-heading").textContent = "Task";
    $("task-summary").textContent = "no task yet";
    return;
  }
  $("task-heading").textContent = running ? "Running task" : "Last task";
  const target = targetOf(task);
  $("task-summary").replaceChildren(
      el("strong", { text: task.id }), ` ${task.kind}${target ? " " + target : ""} · `,
      el("span", { id: "task-state", class: `state ${task.state}`, text: task.state }),
      task.state === "running" ? ` · phase ${task.phase}` : "",
      task.failure_reason ? ` · ${task.failure_reason}` : "");
  const reported = (task.report && task.report.phases) || [];
  const phases = isFinal(task) && reported.length ? reported : live;
  const total = Math.max(...phases.map((p) => p.end_s ?? p.start_s), 0.001);
  phases.forEach((p, i) => {
    const open = p.end_s === undefined || p.end_s === null;
    const d = open ? null : p.end_s - p.start_s;
    list.append(el("li", { class: `phase ${p.phase}${open ? " current" : ""}`,
                           "data-phase": p.phase, "data-index": i },
                   el("span", { class: "name", text: p.phase }),
                   el("span", { class: "dur", text: open ? "…" : `${d.toFixed(2)} s` })));
    const seg = el("span", { class: `seg ${p.phase}`, title: p.phase });
    seg.style.width = `${Math.max(((open ? total - p.start_s : d) / total) * 100, 0.8)}%`;
    bar.append(seg);
  });
  if (isFinal(task)) {
    list.append(el("li", { class: `phase final ${task.state}`, "data-phase": task.state },
                   el("span", { class: "name", text: task.state })));
  }
}

export function renderTasks(tasks, onCancel) {
  const rows = tasks.map((t) => el("tr", { "data-task": t.id, class: `state-${t.state}` },
      el("td", { class: "mono", text: t.id }),
      el("td", { text: t.kind }),
      el("td", { class: "mono small", text: targetOf(t) }),
      el("td", {}, el("span", { class: `state ${t.state}`, text: t.state })),
      el("td", { text: t.state === "running" ? t.phase : "" }),
      el("td", {}, isFinal(t) ? null : el("button", {
        type: "button", class: "small cancel", "data-cancel": t.id,
        disabled: t.cancel_requested, text: t.cancel_requested ? "canceling" : "Cancel",
        onclick: () => onCancel(t.id),
      }))));
  $("task-rows").replaceChildren(...rows);
}

export function renderTags(tags, problem, onPick) {
  $("tags-empty").textContent = tags.length ? "" : problem || "no tags";
  $("tags-caption").textContent = tags.length ? `${tags.length} from the latest inventory` : "";
  $("tag-rows").replaceChildren(...tags.map((t) => {
    const c = t.covariance;
    const sigma_mm = Math.sqrt((c[0][0] + c[1][1] + c[2][2]) / 3) * 1000;
    return el("tr", { "data-epc": t.epc },
        el("td", { class: "mono small", text: t.epc }),
        el("td", { text: t.class || "–" }),
        el("td", { class: "mono small nowrap", text: t.position.map((v) => fixed(v)).join(", ") }),
        el("td", { text: sigma_mm.toFixed(1) }),
        el("td", { text: String(t.read_count) }),
        el("td", {}, el("button", { type: "button", class: "small", text: "Retrieve…",
                                     onclick: () => onPick(t.epc) })));
  }));
  $("tag-epcs").replaceChildren(...tags.map((t) => el("option", { value: t.epc })));
}

export function renderPlugins(view, onReload) {
  // What the operator is typing in a slot's file field survives a redraw.
  const typed = new Map();
  for (const input of document.querySelectorAll("[data-reload-path]")) {
    typed.set(input.dataset.reloadPath, [input.value, input === document.activeElement]);
  }
  const slots = (view.plugins || []).map((p) => el("div", { class: "slot", "data-slot": p.slot },
      el("div", { class: "slot-head" },
         el("strong", { text: p.slot }),
         el("span", { class: `health ${p.healthy ? "ok" : "bad"}`,
                      text: p.loaded ? (p.healthy ? "healthy" : "unhealthy") : "not loaded" })),
      el("div", { class: "mono small", text: p.loaded ? `${p.name} ${p.version}` : "–" }),
      p.problem ? el("div", { class: "problem", text: p.problem }) : null,
      el("div", { class: "slot-actions" },
         el("input", { type: "text", class: "small", placeholder: "file (default: configured)",
                       "data-reload-path": p.slot }),
         el("button", { type: "button", class: "small", "data-reload": p.slot, text: "Reload",
                        onclick: (e) => {
                          const input = e.target.parentElement.querySelector("input");
                          onReload(p.slot, input.value.trim());
                        } }))));
  document.getElementById("plugin-slots").replaceChildren(...slots);
  for (const [slot, [value, focused]] of typed) {
    const input = document.querySelector(`[data-reload-path="${CSS.escape(slot)}"]`);
    if (!input) continue;
    input.value = value;
    if (focused) input.focus();
  }
  const swaps = (view.swaps || []).slice(-5).reverse().map((s) => el("li", {
    class: s.ok ? "ok" : "bad",
    text: `${s.at.slice(11, 19)} ${s.slot}: ${s.ok ? `${s.from_version} → ${s.to_version}`
                                                   : `failed at ${s.stage}: ${s.message}`}`,
  }));
  document.getElementById("plugin-swaps").replaceChildren(...swaps);
}

/** One line of the event log for an event envelope. */
export function describeEvent(type, e) {
  const d = e.data || {};
  const parts = [e.task_id || ""];
  if (type === "task.phase") parts.push(d.phase);
  else if (type === "task.finished") parts.push(d.state, d.reason);
  else if (type === "task.tag_located") parts.push(`σ ${(d.sigma_m * 1000).toFixed(1)} mm`);
  else if (type === "task.grasp_attempt") parts.push(`#${d.attempt}`);
  else if (type.startsWith("cell.")) parts.push(d.reason || "");
  else if (type.startsWith("plugin.")) parts.push(d.slot, d.version || d.reason || "");
  return `${(e.at || "").slice(11, 23)} ${type} ${parts.filter(Boolean).join(" ")}`;
}

export function logEvent(text) {
  const log = document.getElementById("event-log");
  log.prepend(el("li", { text }));
  while (log.children.length > 40) log.lastElementChild.remove();
}
