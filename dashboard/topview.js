// A top view of the workspace (SVG, world frame W seen from above: +x away from the robot, up
// the page; +y to the left): the table's bounds, the robot's base, the bins, the inventory's
// tags with the 3-sigma ellipse of their xy covariance, the running task's tag fixes, the
// occluded regions its planner last planned against (2-sigma ellipses; the tag's in red) with
// the camera's planned path, and its grasp attempts. Drawn in pixels computed here, so text and
// strokes keep their size.

const SVG = "http://www.w3.org/2000/svg";
const WIDTH_PX = 460;
const MARGIN_M = 0.06;
const GRIPPER_SPAN_M = 0.085;  // the 2F-85's opening, for the grasp bar

function node(name, attrs = {}, text) {
  const n = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) n.setAttribute(k, String(v));
  if (text !== undefined) n.textContent = text;
  return n;
}

/** Semi-axes (1 sigma) and the angle (rad, from +x toward +y) of a 2x2 covariance. */
export function ellipseOf(cxx, cxy, cyy) {
  const mean = (cxx + cyy) / 2;
  const diff = (cxx - cyy) / 2;
  const root = Math.sqrt(diff * diff + cxy * cxy);
  const major = Math.sqrt(Math.max(mean + root, 0));
  const minor = Math.sqrt(Math.max(mean - root, 0));
  const angle = 0.5 * Math.atan2(2 * cxy, cxx - cyy);
  return { major, minor, angle };
}

export class TopView {
  constructor(svg) {
    this.svg = svg;
    this.workspace = { min: [0.25, -0.6, 0], max: [1.05, 0.6, 0.4] };
    this.bins = [];
  }

  setCapabilities(caps) {
    if (caps && caps.workspace) {
      this.workspace = { min: caps.workspace.min_W, max: caps.workspace.max_W };
    }
    this.bins = (caps && caps.bins) || [];
  }

  // World (x, y) to pixels: the view spans the workspace, the base and the bins.
  frame() {
    const xs = [this.workspace.min[0], this.workspace.max[0], 0];
    const ys = [this.workspace.min[1], this.workspace.max[1], 0];
    for (const b of this.bins) {
      xs.push(b.drop_p_W[0]);
      ys.push(b.drop_p_W[1]);
    }
    const x0 = Math.min(...xs) - MARGIN_M, x1 = Math.max(...xs) + MARGIN_M;
    const y0 = Math.min(...ys) - MARGIN_M, y1 = Math.max(...ys) + MARGIN_M;
    const scale = WIDTH_PX / (y1 - y0);
    const height = Math.round((x1 - x0) * scale);
    return {
      scale, width: WIDTH_PX, height,
      px: (x, y) => [(y1 - y) * scale, (x1 - x) * scale],
    };
  }

  /** Redraws everything from `model`: {tags, fixes, grasps, plan, targetEpc}. */
  draw(model) {
    const f = this.frame();
    const svg = this.svg;
    svg.replaceChildren();
    svg.setAttribute("viewBox", `0 0 ${f.width} ${f.height}`);
    svg.setAttribute("width", f.width);
    svg.setAttribute("height", f.height);
    const layer = (cls) => svg.appendChild(node("g", { class: cls }));

    const grid = layer("grid");
    for (let x = Math.ceil((this.workspace.min[0] - 0.2) * 10) / 10; x <= 1.6; x += 0.1) {
      const [ax, ay] = f.px(x, 10), [bx, by] = f.px(x, -10);
      grid.appendChild(node("line", { x1: ax, y1: ay, x2: bx, y2: by }));
    }
    for (let y = -1.5; y <= 1.5; y += 0.1) {
      const [ax, ay] = f.px(-10, y), [bx, by] = f.px(10, y);
      grid.appendChild(node("line", { x1: ax, y1: ay, x2: bx, y2: by }));
    }

    const table = layer("table");
    const [tx, ty] = f.px(this.workspace.max[0], this.workspace.max[1]);
    const [ux, uy] = f.px(this.workspace.min[0], this.workspace.min[1]);
    table.appendChild(node("rect", { x: tx, y: ty, width: ux - tx, height: uy - ty }));
    table.appendChild(node("text", { x: tx + 4, y: ty + 14 }, "workspace"));

    const base = layer("base");
    const [bx, by] = f.px(0, 0);
    base.appendChild(node("circle", { cx: bx, cy: by, r: 9 }));
    base.appendChild(node("text", { x: bx + 12, y: by + 4 }, "base"));
    const [ax, ay] = f.px(0.12, 0);
    base.appendChild(node("line", { x1: bx, y1: by, x2: ax, y2: ay, class: "axis" }));
    base.appendChild(node("text", { x: ax + 3, y: ay, class: "axis-label" }, "+x"));

    const bins = layer("bins");
    const half = 0.05 * f.scale;
    for (const b of this.bins) {
      const [cx, cy] = f.px(b.drop_p_W[0], b.drop_p_W[1]);
      bins.appendChild(node("rect", { x: cx - half, y: cy - half, width: 2 * half,
                                      height: 2 * half }));
      bins.appendChild(node("text", { x: cx - half, y: cy + half + 12 }, b.name));
    }

    const tags = layer("tags");
    for (const t of model.tags || []) {
      const c = t.covariance;
      const e = ellipseOf(c[0][0], c[0][1], c[1][1]);
      const [cx, cy] = f.px(t.position[0], t.position[1]);
      const target = t.epc === model.targetEpc;
      const g = tags.appendChild(node("g", { class: target ? "tag target" : "tag",
                                            "data-epc": t.epc }));
      // Screen angle: world x is up and y is left, so a world angle a turns to -(a + 90 deg).
      const deg = -(e.angle * 180) / Math.PI - 90;
      g.appendChild(node("ellipse", {
        cx, cy, rx: Math.max(3 * e.major * f.scale, 1.5), ry: Math.max(3 * e.minor * f.scale, 1.5),
        transform: `rotate(${deg} ${cx} ${cy})`,
      }));
      g.appendChild(node("circle", { cx, cy, r: 2.5, class: "dot" }));
      g.appendChild(node("text", { x: cx + 7, y: cy - 5 }, `…${t.epc.slice(-4)}`));
    }

    const regions = layer("regions");
    const plan = model.plan || { regions: [], camera_path_W: [] };
    for (const r of plan.regions) {
      const s = r.Sigma_m2;  // xx, xy, xz, yy, yz, zz
      const e = ellipseOf(s[0], s[1], s[3]);
      const [cx, cy] = f.px(r.mean_W[0], r.mean_W[1]);
      const deg = -(e.angle * 180) / Math.PI - 90;
      regions.appendChild(node("ellipse", {
        cx, cy, rx: Math.max(2 * e.major * f.scale, 1.5), ry: Math.max(2 * e.minor * f.scale, 1.5),
        transform: `rotate(${deg} ${cx} ${cy})`, class: r.contains_tag ? "region tag" : "region",
      }));
    }
    if (plan.camera_path_W.length > 0) {
      const points = plan.camera_path_W.map((p) => f.px(p[0], p[1]).join(",")).join(" ");
      regions.appendChild(node("polyline", { points, class: "camera-path" }));
      const [ex, ey] = f.px(...plan.camera_path_W[plan.camera_path_W.length - 1]);
      regions.appendChild(node("circle", { cx: ex, cy: ey, r: 3, class: "camera-path-end" }));
    }

    const fixes = layer("fixes");
    for (const fix of model.fixes || []) {
      const [cx, cy] = f.px(fix.p_W[0], fix.p_W[1]);
      const g = fixes.appendChild(node("g", { class: "fix", "data-epc": fix.epc }));
      g.appendChild(node("circle", { cx, cy, r: Math.max(3 * (fix.sigma_m || 0) * f.scale, 2) }));
      g.appendChild(node("circle", { cx, cy, r: 1.8, class: "dot" }));
    }

    const grasps = layer("grasps");
    const labelled = [];  // label positions so far: attempts close together stack their numbers
    for (const a of model.grasps || []) {
      const [cx, cy] = f.px(a.p_W[0], a.p_W[1]);
      const near = labelled.filter(([x, y]) => Math.hypot(x - cx, y - cy) < 16).length;
      labelled.push([cx, cy]);
      const yaw = a.yaw_rad || 0;
      const dx = (Math.cos(yaw) * GRIPPER_SPAN_M) / 2, dy = (Math.sin(yaw) * GRIPPER_SPAN_M) / 2;
      const [x1, y1] = f.px(a.p_W[0] + dx, a.p_W[1] + dy);
      const [x2, y2] = f.px(a.p_W[0] - dx, a.p_W[1] - dy);
      const g = grasps.appendChild(node("g", { class: `grasp ${a.outcome || "pending"}`,
                                              "data-attempt": a.attempt }));
      g.appendChild(node("line", { x1, y1, x2, y2 }));
      g.appendChild(node("circle", { cx, cy, r: 3 }));
      g.appendChild(node("text", { x: cx + 8 + 18 * near, y: cy + 14 }, `#${a.attempt}`));
    }
  }
}
