// The live dashboard: loads the cell, the tasks, the tags and the plugins from the REST API,
// follows the event stream, and sends the operator's requests. See README.md beside this file.

import { ApiError, get, post } from "./api.js";
import { CameraPoller } from "./camera.js";
import { installControls, showError, showInfo } from "./controls.js";
import { EventStream } from "./events.js";
import {
  describeEvent, isFinal, logEvent, renderCell, renderPlugins, renderTags, renderTasks,
  renderTimeline,
} from "./panels.js";
import { TopView } from "./topview.js";

const model = {
  caps: null,
  cell: null,
  tasks: new Map(),    // id -> task, as the API gives it
  shownTask: null,     // the running task's id, else the last one that ran
  livePhases: new Map(),  // task id -> [{phase, start_s, end_s}] from task.phase events
  startedAt: new Map(),   // task id -> ms of its task.started event
  fixes: new Map(),    // epc -> the newest task.tag_located of the shown task
  grasps: [],          // the shown task's attempts: {attempt, p_W, yaw_rad, outcome}
  plan: null,          // the shown task's newest task.planner_step: {regions, camera_path_W}
  tags: [],
  tagsProblem: "",
  plugins: { plugins: [], swaps: [] },
};

const topview = new TopView(document.getElementById("topview"));
const camera = new CameraPoller();
const pending = new Map();  // what to fetch again soon, by name (coalesces bursts of events)

const RANK = { queued: 0, running: 1 };  // anything else is final: 2

/**
 * Keeps the newest view of a task: an answer that was on its way while the task's events came
 * (a POST's queued task after its task.started) does not take it back.
 */
function mergeTask(t) {
  const known = model.tasks.get(t.id);
  const rank = (x) => RANK[x.state] ?? 2;
  if (known && rank(known) > rank(t)) return known;
  model.tasks.set(t.id, t);
  return t;
}

function later(name, fn, ms = 150) {
  if (pending.has(name)) return;
  pending.set(name, setTimeout(() => {
    pending.delete(name);
    fn().catch((e) => reportError(e));
  }, ms));
}

function reportError(e) {
  if (e instanceof ApiError) showError(e.title, e.detail);
  else showError("Dashboard error", String((e && e.message) || e));
}

function drawTopView() {
  const shown = model.tasks.get(model.shownTask);
  topview.draw({
    tags: model.tags, fixes: [...model.fixes.values()], grasps: model.grasps, plan: model.plan,
    targetEpc: shown && shown.kind === "retrieve" ? shown.spec.epc : null,
  });
}

function drawTask() {
  const task = model.tasks.get(model.shownTask) || null;
  const live = task ? model.livePhases.get(task.id) || [] : [];
  renderTimeline(task, live, task && task.state === "running");
}

const KEEP_TASKS = 200;  // a page left open for days keeps only the newest tasks

function drawTasks() {
  const tasks = [...model.tasks.values()].sort((a, b) =>
      Number(b.id.replace(/\D/g, "")) - Number(a.id.replace(/\D/g, "")));
  for (const old of tasks.slice(KEEP_TASKS)) {
    if (old.id === model.shownTask) continue;
    model.tasks.delete(old.id);
    model.livePhases.delete(old.id);
    model.startedAt.delete(old.id);
  }
  renderTasks(tasks.slice(0, 25), cancelTask);
}

function showTask(id) {
  if (model.shownTask !== id) {
    model.shownTask = id;
    model.fixes.clear();
    model.grasps = [];
    model.plan = null;
    drawTopView();
  }
  drawTask();
}

async function loadCell() {
  model.cell = await get("/v1/cell");
  renderCell(model.cell);
}

async function loadTasks() {
  const { tasks } = await get("/v1/tasks?limit=25");
  for (const t of tasks) mergeTask(t);
  if (!model.shownTask) {
    const running = tasks.find((t) => t.state === "running");
    const last = running || tasks.find((t) => t.started_at);
    if (last) showTask(last.id);
  }
  drawTasks();
  drawTask();
}

async function loadTask(id) {
  mergeTask(await get(`/v1/tasks/${encodeURIComponent(id)}`));
  drawTasks();
  if (id === model.shownTask) drawTask();
}

async function loadTags() {
  try {
    model.tags = (await get("/v1/tags")).tags;
    model.tagsProblem = "";
  } catch (e) {
    if (!(e instanceof ApiError) || e.status !== 404) throw e;
    model.tags = [];
    model.tagsProblem = e.detail;  // no inventory yet
  }
  renderTags(model.tags, model.tagsProblem, (epc) => {
    document.getElementById("retrieve-epc").value = epc;
    document.getElementById("retrieve-epc").focus();
  });
  drawTopView();
}

async function loadPlugins() {
  model.plugins = await get("/v1/plugins");
  renderPlugins(model.plugins, reloadPlugin);
}

async function cancelTask(id) {
  try {
    const t = mergeTask(await post(`/v1/tasks/${encodeURIComponent(id)}/cancel`, undefined));
    drawTasks();
    showInfo(`${id}: ${t.state === "canceled" ? "canceled" : "cancel requested"}`);
  } catch (e) {
    reportError(e);
  }
}

async function reloadPlugin(slot, path) {
  try {
    const p = await post(`/v1/plugins/${encodeURIComponent(slot)}/reload`, path ? { path } : {});
    showInfo(`${slot}: ${p.name} ${p.version} loaded`);
  } catch (e) {
    reportError(e);
  }
  await loadPlugins().catch(reportError);
}

function phaseEvent(e) {
  const id = e.task_id;
  const at = Date.parse(e.at);
  if (!model.startedAt.has(id)) model.startedAt.set(id, at);
  const t0 = model.startedAt.get(id);
  const phases = model.livePhases.get(id) || [];
  const s = (at - t0) / 1000;
  if (phases.length) phases[phases.length - 1].end_s = s;
  if (e.data.phase !== "done") phases.push({ phase: e.data.phase, start_s: s });
  model.livePhases.set(id, phases);
  const t = model.tasks.get(id);
  if (t) t.phase = e.data.phase;
}

function closePhases(id, at) {
  const phases = model.livePhases.get(id) || [];
  const last = phases[phases.length - 1];
  if (last && last.end_s === undefined) {
    last.end_s = (Date.parse(at) - model.startedAt.get(id)) / 1000;
  }
}

const OUTCOMES = {
  "task.grasp_success": "success", "task.grasp_failed": "failed",
  "task.grasped_other": "other", "task.lifted_with_other": "other",
};

function onEvent(type, e) {
  if (type === "snapshot") {
    model.cell = e.cell;
    renderCell(model.cell);
    for (const t of e.tasks) mergeTask(t);
    const running = e.tasks.find((t) => t.state === "running");
    if (running) showTask(running.id);
    drawTasks();
    later("tasks", loadTasks);
    return;
  }
  logEvent(describeEvent(type, e));
  const id = e.task_id;
  const d = e.data || {};
  if (type.startsWith("cell.")) {
    if (model.cell && type !== "cell.reset") {
      model.cell.mode = type === "cell.estop" ? "estop" : "fault";
      model.cell.fault = d.reason;
      renderCell(model.cell);
    }
    later("cell", loadCell, 50);
  } else if (type.startsWith("plugin.")) {
    later("plugins", loadPlugins);
  } else if (type === "task.created") {
    mergeTask(d);
    drawTasks();
    later("cell", loadCell);
  } else if (type === "task.started") {
    if (model.cell && model.cell.mode === "idle") {
      model.cell.mode = "busy";
      model.cell.running_task = id;
      renderCell(model.cell);
    }
    model.startedAt.set(id, Date.parse(e.at));
    model.livePhases.set(id, []);
    const t = model.tasks.get(id);
    if (t) t.state = "running";
    showTask(id);
    drawTasks();
    later("cell", loadCell);
  } else if (type === "task.phase") {
    phaseEvent(e);
    if (id === model.shownTask) drawTask();
    drawTasks();
  } else if (type === "task.finished") {
    closePhases(id, e.at);
    const t = model.tasks.get(id);
    if (t) t.state = d.state;
    drawTasks();
    later(`task-${id}`, () => loadTask(id), 50);
    later("cell", loadCell);
    if (t && t.kind === "inventory") later("tags", loadTags);
    later("camera", () => camera.poll(), 100);
  } else if (type === "task.cancel_requested" || type === "task.requeued") {
    later(`task-${id}`, () => loadTask(id));
  } else if (id === model.shownTask) {
    if (type === "task.tag_located") {
      model.fixes.set(d.epc, { epc: d.epc, p_W: d.p_W, sigma_m: d.sigma_m });
      drawTopView();
    } else if (type === "task.planner_step") {
      model.plan = { regions: d.regions || [], camera_path_W: d.camera_path_W || [] };
      drawTopView();
    } else if (type === "task.grasp_attempt") {
      model.grasps.push({ attempt: d.attempt, p_W: d.p_W, yaw_rad: d.yaw_rad });
      drawTopView();
    } else if (OUTCOMES[type]) {
      const a = model.grasps.find((g) => g.attempt === d.attempt && !g.outcome);
      if (a) a.outcome = OUTCOMES[type];
      drawTopView();
    }
    if (["task.planner_step", "task.grasp_view", "task.grasp_attempt"].includes(type)) {
      later("camera", () => camera.poll(), 100);
    }
  }
}

function onStreamState(state, detail) {
  const s = document.getElementById("stream-status");
  s.dataset.state = state;
  s.textContent = state === "live" ? "live" : state;
  s.title = detail || "";
  if (state === "refused") showError("Event stream refused", detail);
  if (state === "live") later("resync", () => Promise.all([loadCell(), loadTasks()]), 10);
}

async function boot() {
  installControls({ reportError, onTask: (t) => { mergeTask(t); drawTasks(); } });
  document.getElementById("token-dialog").addEventListener("cancel", (e) => e.preventDefault());
  try {
    model.caps = await get("/v1/capabilities");
    topview.setCapabilities(model.caps);
    const bins = model.caps.bins.map((b) => b.name);
    for (const select of document.querySelectorAll(".bin-select")) {
      select.replaceChildren(...bins.map((name) => {
        const o = document.createElement("option");
        o.value = name;
        o.textContent = name === model.caps.default_bin ? `${name} (default)` : name;
        o.selected = name === model.caps.default_bin;
        return o;
      }));
    }
    document.getElementById("classes").replaceChildren(...model.caps.classes.map((c) => {
      const o = document.createElement("option");
      o.value = c;
      return o;
    }));
  } catch (e) {
    reportError(e);
  }
  drawTopView();
  await Promise.all([loadCell(), loadTasks(), loadTags(), loadPlugins()].map((p) =>
      p.catch(reportError)));
  new EventStream(onEvent, onStreamState).start();
  camera.start();
  window.rfgraspDashboard = { ready: true, model };
}

boot();
