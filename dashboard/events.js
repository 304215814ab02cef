// The daemon's event stream (GET /v1/events, text/event-stream) read with fetch() streaming,
// not EventSource: EventSource cannot send the Authorization header the stream needs with
// --auth. Reconnects by itself with Last-Event-ID, so no event is missed across a drop; every
// (re)subscription starts with the daemon's `snapshot`.

import { askForToken, authHeaders, problemOf, token } from "./api.js";

const RETRY_MS = [500, 1000, 2000, 5000];

/** Splits one SSE block ("id: 3\nevent: x\ndata: {...}") into its fields; null for a comment. */
export function parseBlock(block) {
  const message = { id: null, event: "message", data: [] };
  let any = false;
  for (const line of block.split("\n")) {
    if (!line || line.startsWith(":")) continue;
    const colon = line.indexOf(":");
    const field = colon < 0 ? line : line.slice(0, colon);
    let value = colon < 0 ? "" : line.slice(colon + 1);
    if (value.startsWith(" ")) value = value.slice(1);
    any = true;
    if (field === "id") message.id = value;
    else if (field === "event") message.event = value;
    else if (field === "data") message.data.push(value);
  }
  if (!any || message.data.length === 0) return null;
  return { id: message.id, event: message.event, data: message.data.join("\n") };
}

export class EventStream {
  /**
   * @param onMessage (event, data, id) for each message; data is parsed JSON
   * @param onState   ("connecting" | "live" | "reconnecting" | "refused", detail)
   */
  constructor(onMessage, onState) {
    this.onMessage = onMessage;
    this.onState = onState;
    this.lastEventId = null;
    this.stopped = false;
    this.controller = null;
  }

  start() {
    this.loop();
  }

  stop() {
    this.stopped = true;
    if (this.controller) this.controller.abort();
  }

  async loop() {
    let failures = 0;
    while (!this.stopped) {
      this.onState(failures ? "reconnecting" : "connecting", "");
      try {
        const headers = authHeaders({ Accept: "text/event-stream" });
        if (this.lastEventId !== null) headers["Last-Event-ID"] = this.lastEventId;
        this.controller = new AbortController();
        const response = await fetch("/v1/events", {
          headers, cache: "no-store", signal: this.controller.signal,
        });
        if (response.status === 401) {
          const problem = await problemOf(response);
          await askForToken(token() ? `The token was refused: ${problem.detail}`
                                    : problem.detail);
          continue;
        }
        if (!response.ok) {
          const problem = await problemOf(response);
          this.onState("refused", `${problem.title}: ${problem.detail}`);
        } else {
          failures = 0;
          this.onState("live", "");
          await this.read(response.body);
        }
      } catch (e) {
        if (this.stopped) return;
        // the daemon went away or restarted: retry below
      }
      failures += 1;
      const wait = RETRY_MS[Math.min(failures - 1, RETRY_MS.length - 1)];
      this.onState("reconnecting", "");
      await new Promise((resolve) => setTimeout(resolve, wait));
    }
  }

  async read(body) {
    const reader = body.pipeThrough(new TextDecoderStream()).getReader();
    let buffer = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) return;
      buffer += value.replace(/\r\n?/g, "\n");
      let end;
      while ((end = buffer.indexOf("\n\n")) >= 0) {
        const block = buffer.slice(0, end);
        buffer = buffer.slice(end + 2);
        const message = parseBlock(block);
        if (!message) continue;
        if (message.id !== null) this.lastEventId = message.id;
        let data;
        try {
          data = JSON.parse(message.data);
        } catch {
          continue;  // the daemon writes JSON only; a torn frame is skipped
        }
        this.onMessage(message.event, data, message.id);
      }
    }
  }
}
