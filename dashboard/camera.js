// The camera's newest frame (GET /v1/camera/latest.jpg), polled with If-None-Match so an
// unchanged frame costs a 304. An <img> cannot send the token, so the frame is fetched with it
// and shown from a blob: URL.

import { call, problemOf } from "./api.js";

const PERIOD_MS = 1500;

export class CameraPoller {
  constructor() {
    this.img = document.getElementById("camera-img");
    this.empty = document.getElementById("camera-empty");
    this.caption = document.getElementById("camera-caption");
    this.etag = null;
    this.url = null;
    this.busy = false;
  }

  start() {
    this.poll();
    setInterval(() => {
      if (!document.hidden) this.poll();
    }, PERIOD_MS);
  }

  async poll() {
    if (this.busy) return;
    this.busy = true;
    try {
      const headers = this.etag ? { "If-None-Match": this.etag } : {};
      const r = await call("GET", "/v1/camera/latest.jpg", { headers, raw: true });
      if (r.status === 304) return;
      if (r.status === 404) {
        this.empty.textContent = (await problemOf(r)).detail;
        return;
      }
      if (!r.ok) {
        const p = await problemOf(r);
        this.empty.textContent = `${p.title}: ${p.detail}`;
        return;
      }
      const blob = await r.blob();
      this.etag = r.headers.get("ETag");
      const previous = this.url;
      this.url = URL.createObjectURL(blob);
      this.img.onload = () => {
        const frame = (this.etag || "").replaceAll('"', "");
        this.caption.textContent =
            `${frame} · ${this.img.naturalWidth}×${this.img.naturalHeight}`;
        if (previous) URL.revokeObjectURL(previous);
      };
      this.img.src = this.url;
      this.img.hidden = false;
      this.empty.hidden = true;
    } catch (e) {
      this.empty.textContent = `the camera's frame could not be fetched: ${e.message || e}`;
    } finally {
      this.busy = false;
    }
  }
}
