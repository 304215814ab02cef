openapi: 3.0.3
info:
  title: rfgraspd API
  version: 1.0.0
  license:
    name: Proprietary
    url: https://rfgrasp.invalid/license
  description: >
    One robot cell (UR5e, 2F-85, wrist D415, fixed RFID reader) that finds and retrieves
    RFID-tagged items, also when they are hidden. Tasks are queued by priority and run one at a
    time; their states and events are journaled and survive a restart. Errors are
    application/problem+json (RFC 7807). With an auth file, send `Authorization: Bearer <token>`;
    roles: viewer (read), operator (tasks, cancel, e-stop, reset), admin (plugin reloads).
    Before any route: header values and the request target must be ASCII text (400); Host
    must name the daemon (its listen address, localhost, a loopback address or
    api.allowed_hosts; else 421); a browser's foreign Origin or Sec-Fetch-Site cross-site is
    403; a body must be application/json (415; the e-stop takes any). These always hold
    without an auth file, and with one while api.browser_guard is true. Limits
    (api.limits in the cell config): connections (503), headers (431), Authorization over
    1 KiB (431), a request's headers or body slower than their timeout (408), queued
    tasks (429). HEAD is served for every GET, without the body.
servers:
  - url: http://127.0.0.1:8080
security:
  - bearer: []
tags:
  - name: tasks
    description: Queue, follow, cancel and requeue tasks
  - name: events
    description: The server-sent event stream
  - name: cell
    description: The cell's state, e-stop and reset, the tags it located
  - name: plugins
    description: The planner and grasp policy slots
  - name: operations
    description: Liveness, readiness, metrics and this contract
  - name: dashboard
    description: The live web dashboard's static files (public; the API calls it makes are not)
paths:
  /v1/tasks:
    post:
      operationId: submitTask
      tags: [tasks]
      summary: Queue a task
      description: >
        A retrieve names the tag's EPC, a sort the item class; an inventory needs neither.
        Answers 201 with the queued task and its Location.
      parameters:
        - in: header
          name: Idempotency-Key
          schema: {type: string, minLength: 1, maxLength: 200}
          description: >
            Repeating a request with the same key returns the first task (200); the same key
            with a different request is refused (409).
      requestBody:
        required: true
        content:
          application/json:
            schema: {$ref: '#/components/schemas/TaskRequest'}
            examples:
              retrieve: {value: {kind: retrieve, epc: "3034257BF7194E4000000001", bin: bin-0}}
              sort: {value: {kind: sort, class: soap, bin: bin-0}}
              inventory: {value: {kind: inventory}}
      responses:
        '201':
          description: Queued
          headers:
            Location: {description: The task's URL, schema: {type: string}}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '200':
          description: The task of an earlier request with this Idempotency-Key
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '409': {$ref: '#/components/responses/Problem'}
        '413': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '429': {$ref: '#/components/responses/QueueFull'}
        '503': {$ref: '#/components/responses/Problem'}
    get:
      operationId: listTasks
      tags: [tasks]
      summary: List tasks, newest first
      parameters:
        - {in: query, name: state, schema: {$ref: '#/components/schemas/TaskState'}}
        - {in: query, name: limit, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
      responses:
        '200':
          description: Tasks
          content:
            application/json:
              schema:
                type: object
                required: [tasks]
                properties:
                  tasks: {type: array, items: {$ref: '#/components/schemas/Task'}}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/tasks/{id}:
    get:
      operationId: getTask
      tags: [tasks]
      summary: One task with its report
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '200':
          description: The task
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '404': {$ref: '#/components/responses/Problem'}
  /v1/tasks/{id}/cancel:
    post:
      operationId: cancelTask
      tags: [tasks]
      summary: Cancel a queued or running task
      description: >
        A queued task is canceled at once; a running one stops the arm safely and ends as
        canceled (the answer is the task, still running, with cancel_requested). A finished
        task answers 409 naming its state.
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '200':
          description: Canceled, or cancel requested
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /v1/tasks/{id}/requeue:
    post:
      operationId: requeueTask
      tags: [tasks]
      summary: Queue an interrupted, failed or canceled task again (as a new task)
      description: >
        Idempotent: a second requeue of the same task answers the task the first one made
        (200); the new task names the old one in requeued_from.
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '201':
          description: The new task
          headers:
            Location: {description: The new task's URL, schema: {type: string}}
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '200':
          description: The task an earlier requeue of this task made
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Task'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '429': {$ref: '#/components/responses/QueueFull'}
  /v1/events:
    get:
      operationId: streamEvents
      tags: [events]
      summary: Server-sent events
      description: >
        text/event-stream. Every (re)subscription first gets an `event: snapshot` (cell state
        and unfinished tasks, and the newest event id), then the events after Last-Event-ID
        when that header is sent, then live events. Each event is `id:`, `event:` and one
        `data:` line whose JSON is an Event (below); ids are monotonic. The snapshot has no
        `id:` line and its data is a Snapshot. Every type's data has the schema of the type's
        name: task.created, task.started, task.phase, task.cancel_requested, task.requeued,
        task.finished (LifecycleEventData); the engine's events while a task runs, each
        `task.<type>` (EngineEventData); cell.estop, cell.fault, cell.reset, plugin.swapped,
        plugin.reload_failed. The snapshot carries last_event_id and first_event_id (the oldest event still kept; older
        ones were pruned by api.retention). After a Last-Event-ID every later event is
        replayed, however many, before live events (Last-Event-ID 0: every event still
        kept). A stream that falls
        api.limits.subscriber_queue_events behind is closed; resume it by Last-Event-ID. A
        closed stream is noticed at the server's next write (an event, or a comment every
        15 s) and counts against api.limits.max_event_subscribers until then. A method
        other than GET answers 405.
      parameters:
        - {in: header, name: Last-Event-ID, schema: {type: integer, minimum: 0}}
      responses:
        '200':
          description: The stream; each message's data is an Event (the snapshot's a Snapshot)
          content:
            text/event-stream:
              schema:
                anyOf:
                  - {$ref: '#/components/schemas/Event'}
                  - {$ref: '#/components/schemas/Snapshot'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '503': {$ref: '#/components/responses/StreamsFull'}
  /v1/tags:
    get:
      operationId: listTags
      tags: [cell]
      summary: The tags of the latest inventory task
      responses:
        '200':
          description: Tags with position and covariance
          content:
            application/json:
              schema:
                type: object
                required: [tags]
                properties:
                  tags: {type: array, items: {$ref: '#/components/schemas/Tag'}}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '404': {$ref: '#/components/responses/Problem'}
  /v1/cell:
    get:
      operationId: getCell
      tags: [cell]
      summary: The cell's state
      responses:
        '200':
          description: Cell
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Cell'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/cell/estop:
    post:
      operationId: emergencyStop
      tags: [cell]
      summary: Emergency stop (motion stops at once; the cell stays stopped until reset)
      description: >
        Stops the cell whatever the body (a JSON object's reason is recorded when there is
        one). Latched in the journal before the answer: a daemon restarted after a crash
        comes up stopped, its queue held, until POST /v1/cell/reset. Answered on a path of
        its own, never queued behind other requests.
      requestBody:
        content:
          application/json:
            schema:
              type: object
              properties:
                reason: {type: string}
      responses:
        '200':
          description: Cell
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Cell'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/cell/reset:
    post:
      operationId: resetCell
      tags: [cell]
      summary: Clear a fault or e-stop (fails while its cause persists)
      responses:
        '200':
          description: Cell
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Cell'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '409': {$ref: '#/components/responses/Problem'}
  /v1/camera/latest.jpg:
    get:
      operationId: getLatestCameraFrame
      tags: [cell]
      summary: The newest colour frame any capture produced, as JPEG
      description: >
        The daemon keeps the last colour frame the engine's camera captured (exploration views,
        grasp views); 404 until the first capture after start-up. Frames are numbered: the
        ETag names the frame, so a poller that sends it back as If-None-Match gets 304 until a
        new frame comes.
      parameters:
        - in: header
          name: If-None-Match
          schema: {type: string}
          description: an ETag of an earlier answer; 304 while it still names the newest frame
      responses:
        '200':
          description: The frame, at the camera's size
          headers:
            ETag: {description: 'the frame, e.g. "frame-12"', schema: {type: string}}
          content:
            image/jpeg:
              schema: {type: string, format: binary}
        '304':
          description: The frame If-None-Match names is still the newest
          headers:
            ETag: {description: the newest frame, schema: {type: string}}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '404': {$ref: '#/components/responses/Problem'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/capabilities:
    get:
      operationId: getCapabilities
      tags: [cell]
      summary: What the cell offers a client
      description: >
        In the spirit of VDA 5050's factsheet: the daemon's and plugins' versions, the task
        kinds, the bins and the catalog's classes a task may name, the workspace, and the
        limits of a task request and of the API.
      responses:
        '200':
          description: Capabilities
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Capabilities'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/plugins:
    get:
      operationId: listPlugins
      tags: [plugins]
      summary: Loaded plugins per slot and the record of every swap
      description: >
        Each slot says whether it is healthy; an unhealthy one (a call ran past
        plugins.call_budget_s) gives the problem, fails every call at once and makes /readyz
        answer 503 until a reload replaces it.
      responses:
        '200':
          description: Plugins and swaps
          content:
            application/json:
              schema:
                type: object
                required: [plugins, swaps]
                properties:
                  plugins: {type: array, items: {$ref: '#/components/schemas/PluginSlot'}}
                  swaps: {type: array, items: {$ref: '#/components/schemas/PluginSwap'}}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/plugins/{slot}/reload:
    post:
      operationId: reloadPlugin
      tags: [plugins]
      summary: Hot-reload a slot (planner or grasp_policy)
      description: >
        ABI check, configure, self-test, atomic swap, drain, unload. A failure keeps the old
        plugin and says at which stage and why.
      parameters:
        - {in: path, name: slot, required: true, schema: {type: string, enum: [planner, grasp_policy]}}
      requestBody:
        content:
          application/json:
            schema:
              type: object
              properties:
                path:
                  type: string
                  description: >
                    a file name in the plugin folder (--plugin-dir), or a path that lies in it
                    once symlinks are followed; anything else is 400 and the file is not
                    touched. Default: the configured file.
      responses:
        '200':
          description: The loaded plugin
          content:
            application/json:
              schema: {$ref: '#/components/schemas/PluginSlot'}
        '400': {$ref: '#/components/responses/Problem'}
        '401': {$ref: '#/components/responses/Unauthorized'}
        '403': {$ref: '#/components/responses/Forbidden'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '404': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /healthz:
    get:
      operationId: getHealth
      tags: [operations]
      summary: Liveness, with the listener's state
      description: >
        503 while the daemon shuts down or while the listener cannot accept connections (out
        of file descriptors; it retries by itself).
      security: []
      responses:
        '200':
          description: Live
          content:
            application/json:
              schema: {$ref: '#/components/schemas/Health'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '503': {$ref: '#/components/responses/Problem'}
  /readyz:
    get:
      operationId: getReadiness
      tags: [operations]
      summary: Readiness (the devices serve, both plugin slots are loaded, no fault)
      description: >
        503 names what is missing, device first (arm, gripper, RF reader, camera), then a
        plugin slot, then a cell fault or e-stop that waits for POST /v1/cell/reset.
      security: []
      responses:
        '200':
          description: Ready
          content:
            application/json:
              schema:
                type: object
                required: [status]
                properties:
                  status: {type: string, enum: [ready]}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
        '503': {$ref: '#/components/responses/Problem'}
  /metrics:
    get:
      operationId: getMetrics
      tags: [operations]
      summary: Prometheus metrics
      security: []
      responses:
        '200':
          description: Text exposition format 0.0.4
          content:
            text/plain:
              schema: {type: string}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /v1/openapi.yaml:
    get:
      operationId: getContract
      tags: [operations]
      summary: This contract
      security: []
      responses:
        '200':
          description: The OpenAPI document
          content:
            application/yaml:
              schema: {type: string}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /:
    get:
      operationId: getDashboard
      tags: [dashboard]
      summary: The live dashboard (its index.html)
      description: >
        The page shows the cell, the queue and the running task's phases, the tags, the plugins,
        the camera's newest frame and a top view of the workspace, with the operator's controls.
        It asks for a token when an API call answers 401 and keeps it for the browser tab. Its
        files are read from the daemon's dashboard folder (share/rfgrasp/dashboard, or
        --dashboard-dir).
      security: []
      parameters: [{$ref: '#/components/parameters/IfNoneMatch'}]
      responses:
        '200': {$ref: '#/components/responses/Asset'}
        '304': {$ref: '#/components/responses/NotModified'}
        '404': {$ref: '#/components/responses/Problem'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
  /dashboard/{file}:
    get:
      operationId: getDashboardFile
      tags: [dashboard]
      summary: One of the dashboard's files (scripts, style, icon)
      description: >
        Only a plain file directly in the dashboard folder, of a type the dashboard uses (html,
        js, mjs, css, svg, png, ico), is served; any other name is 404.
      security: []
      parameters:
        - in: path
          name: file
          required: true
          schema: {type: string, pattern: '^[A-Za-z0-9_-][A-Za-z0-9._-]{0,63}$', example: app.js}
        - {$ref: '#/components/parameters/IfNoneMatch'}
      responses:
        '200': {$ref: '#/components/responses/Asset'}
        '304': {$ref: '#/components/responses/NotModified'}
        '404': {$ref: '#/components/responses/Problem'}
        '405': {$ref: '#/components/responses/MethodNotAllowed'}
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer}
  parameters:
    TaskId: {in: path, name: id, required: true, schema: {type: string, example: t-1}}
    IfNoneMatch:
      in: header
      name: If-None-Match
      schema: {type: string}
      description: the ETag of an earlier answer; 304 while the file is unchanged
  responses:
    Asset:
      description: The file (Cache-Control no-cache; revalidate with its ETag)
      headers:
        ETag: {description: a hash of the file's bytes, schema: {type: string}}
      content:
        text/html: {schema: {type: string}}
        text/javascript: {schema: {type: string}}
        text/css: {schema: {type: string}}
        image/svg+xml: {schema: {type: string}}
        image/png: {schema: {type: string, format: binary}}
        image/x-icon: {schema: {type: string, format: binary}}
    NotModified:
      description: The file If-None-Match names is unchanged
      headers:
        ETag: {description: the file's, schema: {type: string}}
    Problem:
      description: An RFC 7807 problem
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Unauthorized:
      description: No valid bearer token (only with an auth file)
      headers:
        WWW-Authenticate: {description: Bearer realm, schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    Forbidden:
      description: The token's role is below what the route needs, or a browser's cross-site request
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    QueueFull:
      description: The queue holds api.limits.max_queued_tasks tasks; retry later
      headers:
        Retry-After: {description: seconds to wait before trying again, schema: {type: integer}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    StreamsFull:
      description: api.limits.max_event_subscribers streams are open already; retry later
      headers:
        Retry-After: {description: seconds to wait before trying again, schema: {type: integer}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
    MethodNotAllowed:
      description: The route exists; its Allow header lists the methods it takes
      headers:
        Allow: {description: The methods the route takes, schema: {type: string}}
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
  schemas:
    Problem:
      type: object
      required: [type, title, status, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer}
        detail: {type: string}
    TaskState: {type: string, enum: [queued, running, succeeded, failed, canceled, interrupted]}
    Phase: {type: string, enum: [queued, localizing, exploring, grasping, verifying, placing, done]}
    TaskOptions:
      type: object
      properties:
        priority: {type: integer, default: 0, minimum: -1000, maximum: 1000, description: higher runs first}
        max_grasp_attempts:
          type: integer
          default: 10
          minimum: 1
          maximum: 100
          description: grasps executed plus the grasp policy's refusals
        max_exploration_m: {type: number, default: 5.0}
    Epc: {type: string, pattern: '^[0-9A-Fa-f]{24}$', description: a 96-bit EPC in hexadecimal}
    RetrieveRequest:
      allOf:
        - {$ref: '#/components/schemas/TaskOptions'}
        - type: object
          required: [kind, epc]
          properties:
            kind: {type: string, enum: [retrieve]}
            epc: {$ref: '#/components/schemas/Epc'}
            bin: {type: string, description: the place bin; default the cell's}
            place_position:
              description: place here (m, world) instead of into a bin
              allOf: [{$ref: '#/components/schemas/Point_W'}]
    SortRequest:
      allOf:
        - {$ref: '#/components/schemas/TaskOptions'}
        - type: object
          required: [kind, class]
          properties:
            kind: {type: string, enum: [sort]}
            class: {type: string, description: the item class from the EPC catalog}
            bin: {type: string, description: the place bin; default the cell's}
    InventoryRequest:
      allOf:
        - {$ref: '#/components/schemas/TaskOptions'}
        - type: object
          required: [kind]
          properties:
            kind: {type: string, enum: [inventory]}
    TaskRequest:
      description: >
        One of the task kinds, told apart by `kind`: a retrieve needs `epc`, a sort `class`.
        An unknown field is refused (422).
      oneOf:
        - {$ref: '#/components/schemas/RetrieveRequest'}
        - {$ref: '#/components/schemas/SortRequest'}
        - {$ref: '#/components/schemas/InventoryRequest'}
      discriminator:
        propertyName: kind
        mapping:
          retrieve: '#/components/schemas/RetrieveRequest'
          sort: '#/components/schemas/SortRequest'
          inventory: '#/components/schemas/InventoryRequest'
    Task:
      type: object
      required: [id, kind, state, phase, spec, created_at, cancel_requested, report]
      properties:
        id: {type: string}
        kind: {type: string, enum: [retrieve, sort, inventory]}
        state: {$ref: '#/components/schemas/TaskState'}
        phase: {$ref: '#/components/schemas/Phase'}
        spec: {$ref: '#/components/schemas/TaskRequest'}
        created_at: {type: string, format: date-time}
        started_at: {type: string, format: date-time}
        finished_at: {type: string, format: date-time}
        failure_reason: {type: string}
        cancel_requested: {type: boolean}
        requeued_from: {type: string, description: the task this one requeues}
        idempotency_key: {type: string}
        report: {$ref: '#/components/schemas/TaskReport'}
    TaskReport:
      type: object
      properties:
        traveled_m: {type: number}
        traveled_until_grasp_m: {type: number}
        until_grasp:
          type: object
          description: traveled_until_grasp_m by what the arm was doing; the parts sum to it
          properties:
            exploring_m: {type: number, description: RF-visual servoing}
            grasp_view_m:
              type: number
              description: to a view above the target before a grasp, and back to it after one
            grasping_m: {type: number, description: 'approach, descent, lift and retreat'}
            set_aside_m:
              type: number
              description: what came up that was not the target, set aside or put back
            placing_m: {type: number, description: another item of a sort into its bin}
            home_m: {type: number, description: to the home pose}
        exploration_m: {type: number}
        grasp_attempts: {type: integer}
        grasp_successes:
          type: integer
          description: grasps verified by RF to hold an item the task wants
        grasps_lifted:
          type: integer
          description: 'grasps that held something: a wanted item, another one set aside, a box or cover lifted off'
        failure_reason: {type: string}
        phases:
          type: array
          items:
            type: object
            required: [phase, start_s, end_s]
            properties:
              phase: {$ref: '#/components/schemas/Phase'}
              start_s: {type: number}
              end_s: {type: number}
        items:
          type: array
          items:
            type: object
            required: [epc, placed, grasp_attempts]
            properties:
              epc: {type: string}
              placed: {type: boolean}
              grasp_attempts: {type: integer}
        inventory: {type: array, items: {$ref: '#/components/schemas/Tag'}}
    Tag:
      type: object
      required: [epc, position, covariance, read_count, last_seen_s]
      properties:
        epc: {type: string}
        class: {type: string, description: the catalog's class; empty when it has none}
        position: {$ref: '#/components/schemas/Point_W'}
        covariance:
          type: array
          description: the position's 3 x 3 covariance by rows (m^2)
          minItems: 3
          maxItems: 3
          items: {type: array, items: {type: number}, minItems: 3, maxItems: 3}
        read_count: {type: integer}
        last_seen_s: {type: number}
    Cell:
      type: object
      required: [name, hardware, mode, q_rad, gripper, queued_tasks]
      properties:
        name: {type: string}
        hardware: {type: string, enum: [sim, real]}
        mode: {type: string, enum: [idle, busy, fault, estop]}
        fault: {type: string}
        q_rad: {type: array, items: {type: number}}
        gripper:
          type: object
          properties:
            width_m: {type: number}
            object_detected: {type: boolean}
        running_task: {type: string}
        queued_tasks: {type: integer}
    Range:
      type: object
      required: [min, max]
      properties:
        min: {type: number}
        max: {type: number}
        default: {type: number}
    Capabilities:
      type: object
      required: [daemon, cell, task_kinds, bins, default_bin, classes, workspace, task_limits,
                 api_limits, plugins]
      properties:
        daemon:
          type: object
          required: [name, version]
          properties:
            name: {type: string}
            version: {type: string, description: 'the release, then +g and the commit'}
        cell:
          type: object
          required: [name, hardware]
          properties:
            name: {type: string}
            hardware: {type: string, enum: [sim, real]}
        task_kinds: {type: array, items: {type: string, enum: [retrieve, sort, inventory]}}
        bins:
          type: array
          items:
            type: object
            required: [name, drop_p_W]
            properties:
              name: {type: string}
              drop_p_W: {$ref: '#/components/schemas/Point_W'}
        default_bin: {type: string}
        classes:
          type: array
          description: the classes a sort may name (the cell's EPC catalog)
          items: {type: string}
        workspace:
          type: object
          required: [min_W, max_W, table_height_m]
          properties:
            min_W: {$ref: '#/components/schemas/Point_W'}
            max_W: {$ref: '#/components/schemas/Point_W'}
            table_height_m: {type: number}
        task_limits:
          type: object
          required: [priority, max_grasp_attempts, max_exploration_m]
          properties:
            priority: {$ref: '#/components/schemas/Range'}
            max_grasp_attempts: {$ref: '#/components/schemas/Range'}
            max_exploration_m:
              type: object
              required: [default]
              properties:
                default: {type: number}
        api_limits:
          type: object
          required: [max_body_bytes, max_queued_tasks, max_event_subscribers]
          properties:
            max_body_bytes: {type: integer}
            max_queued_tasks: {type: integer}
            max_event_subscribers: {type: integer}
        plugins: {type: array, items: {$ref: '#/components/schemas/PluginSlot'}}
    PluginSlot:
      type: object
      required: [slot, loaded, name, version, build_id, path, healthy]
      properties:
        slot: {type: string, enum: [planner, grasp_policy]}
        loaded: {type: boolean}
        name: {type: string}
        version: {type: string}
        build_id: {type: string}
        path: {type: string}
        healthy: {type: boolean}
        problem: {type: string, description: why the slot is unhealthy}
    PluginSwap:
      type: object
      required: [slot, path, from_version, to_version, ok, stage, message, at]
      properties:
        slot: {type: string}
        path: {type: string}
        from_version: {type: string}
        to_version: {type: string}
        ok: {type: boolean}
        stage: {type: string}
        message: {type: string}
        at: {type: string, format: date-time}
    Health:
      type: object
      required: [status, listener]
      properties:
        status: {type: string}
        listener:
          type: object
          properties:
            accepting: {type: boolean}
            accept_errors: {type: integer}
            connections: {type: integer}
            event_streams: {type: integer}
            last_error: {type: string}
    Event:
      type: object
      description: >
        One message of the event stream (its `data:` line). `type` is also the message's
        `event:` line; `data` is the type's own: for the engine's task.<type> events the
        schema of that name (EngineEventData).
      required: [id, type, at, data]
      properties:
        id: {type: integer, description: monotonic; send it back as Last-Event-ID to resume}
        type: {type: string, example: task.phase}
        at: {type: string, format: date-time}
        task_id: {type: string}
        data:
          anyOf:
            - {$ref: '#/components/schemas/LifecycleEventData'}
            - {$ref: '#/components/schemas/EngineEventData'}
            - {$ref: '#/components/schemas/CellEventData'}
    Snapshot:
      type: object
      description: >
        The first message of every (re)subscription (`event: snapshot`, no `id:`): the cell and
        the unfinished tasks now, and the range of event ids kept.
      required: [cell, tasks, last_event_id, first_event_id]
      properties:
        cell: {$ref: '#/components/schemas/Cell'}
        tasks: {type: array, items: {$ref: '#/components/schemas/Task'}, description: 'running, then queued'}
        last_event_id: {type: integer, description: the newest event's id (0 when none)}
        first_event_id: {type: integer, description: the oldest event kept (0 when none)}
    LifecycleEventData:
      description: The data of a task's lifecycle event; the envelope's type says which schema
      anyOf:
        - {$ref: '#/components/schemas/task.created'}
        - {$ref: '#/components/schemas/task.started'}
        - {$ref: '#/components/schemas/task.phase'}
        - {$ref: '#/components/schemas/task.cancel_requested'}
        - {$ref: '#/components/schemas/task.requeued'}
        - {$ref: '#/components/schemas/task.finished'}
    CellEventData:
      description: The data of a cell or plugin event; the envelope's type says which schema
      anyOf:
        - {$ref: '#/components/schemas/cell.estop'}
        - {$ref: '#/components/schemas/cell.fault'}
        - {$ref: '#/components/schemas/cell.reset'}
        - {$ref: '#/components/schemas/plugin.swapped'}
        - {$ref: '#/components/schemas/plugin.reload_failed'}
    task.created:
      description: A task was accepted (the task as GET /v1/tasks/{id} gives it).
      allOf:
        - {$ref: '#/components/schemas/Task'}
    task.started:
      type: object
      description: The task left the queue and runs.
      required: [kind]
      properties:
        kind: {type: string, enum: [retrieve, sort, inventory]}
    task.phase:
      type: object
      description: The running task entered a phase.
      required: [phase]
      properties:
        phase: {$ref: '#/components/schemas/Phase'}
    task.cancel_requested:
      type: object
      description: A cancel of the running task was asked for; it stops at its next safe point.
      additionalProperties: false
    task.requeued:
      type: object
      description: An interrupted or failed task was queued again as this event's task.
      required: [from]
      properties:
        from: {type: string, description: the id of the task it repeats}
    task.finished:
      type: object
      description: >
        The task ended. traveled_m, grasp_attempts and wall_s are there when the task ran (not
        for one canceled in the queue or interrupted by a restart).
      required: [state, reason]
      properties:
        state: {type: string, enum: [succeeded, failed, canceled, interrupted]}
        reason: {type: string, description: why it did not succeed (empty when it did)}
        traveled_m: {type: number}
        grasp_attempts: {type: integer}
        wall_s: {type: number}
    cell.estop:
      type: object
      description: The cell was stopped (POST /v1/cell/estop, or the hardware's e-stop).
      required: [reason]
      properties:
        reason: {type: string}
    cell.fault:
      type: object
      description: A device failed during the event's task; the cell holds its queue until a reset.
      required: [reason]
      properties:
        reason: {type: string}
    cell.reset:
      type: object
      description: The cell's fault or e-stop was cleared.
      additionalProperties: false
    plugin.swapped:
      type: object
      description: A slot's plugin was replaced (by POST .../reload, or its file changing).
      required: [slot, name, version, path, trigger]
      properties:
        slot: {type: string, enum: [planner, grasp_policy]}
        name: {type: string}
        version: {type: string}
        path: {type: string}
        trigger: {type: string, enum: [api, file]}
    plugin.reload_failed:
      type: object
      description: A reload was refused; the old plugin stays.
      required: [slot, reason, trigger]
      properties:
        slot: {type: string}
        reason: {type: string}
        trigger: {type: string, enum: [api, file]}
    EngineEventData:
      description: The data of an engine event; the envelope's type says which schema
      anyOf:
        - {$ref: '#/components/schemas/task.tag_located'}
        - {$ref: '#/components/schemas/task.planner_step'}
        - {$ref: '#/components/schemas/task.planner_path_cut'}
        - {$ref: '#/components/schemas/task.grasp_view'}
        - {$ref: '#/components/schemas/task.grasp_site_view'}
        - {$ref: '#/components/schemas/task.grasp_view_unreachable'}
        - {$ref: '#/components/schemas/task.grasp_refused'}
        - {$ref: '#/components/schemas/task.grasp_attempt'}
        - {$ref: '#/components/schemas/task.grasp_success'}
        - {$ref: '#/components/schemas/task.grasp_failed'}
        - {$ref: '#/components/schemas/task.grasped_other'}
        - {$ref: '#/components/schemas/task.lifted_with_other'}
        - {$ref: '#/components/schemas/task.set_aside'}
        - {$ref: '#/components/schemas/task.set_aside_failed'}
        - {$ref: '#/components/schemas/task.place_missed'}
        - {$ref: '#/components/schemas/task.carry_look'}
        - {$ref: '#/components/schemas/task.contact'}
        - {$ref: '#/components/schemas/task.sort_targets'}
        - {$ref: '#/components/schemas/task.inventory'}
    Point_W:
      type: array
      description: a point in the world frame (m)
      items: {type: number}
      minItems: 3
      maxItems: 3
    # The data of the engine's task events, one schema per event type (named as the stream's
    # `event:` line); every field is always present. Numbers that are not finite are null.
    task.tag_located:
      type: object
      description: The target located, again after every attempt, and each placed tag after its drop.
      required: [epc, p_W, sigma_m, windows, reads, read_s, solve_s]
      properties:
        epc: {type: string}
        p_W: {$ref: '#/components/schemas/Point_W'}
        sigma_m: {type: number, description: rms of the fix's standard deviations}
        windows: {type: integer, description: read windows the fix took}
        reads: {type: integer}
        read_s: {type: number, description: reader time the fix took}
        solve_s: {type: number, description: wall time the localizer took}
    task.planner_step:
      type: object
      description: One replan of the exploration (RF-visual servoing).
      required: [step, outcome, termination, cost, solve_s, visible_fraction, regions, camera_path_W]
      properties:
        step: {type: integer}
        outcome: {type: string, enum: [step, terminated, infeasible, no_progress, time_budget_exceeded, canceled, failed]}
        termination: {type: string, enum: [none, covariance_converged, tag_visible, target_color_seen]}
        cost: {type: number, nullable: true}
        solve_s: {type: number}
        visible_fraction: {type: number, description: of the tag's region the camera sees}
        regions:
          type: array
          description: The map's occluded regions as Gaussians, as the planner saw them (paper §IV-A).
          items:
            type: object
            required: [mean_W, Sigma_m2, contains_tag]
            properties:
              mean_W: {$ref: '#/components/schemas/Point_W'}
              Sigma_m2:
                type: array
                description: Covariance (m²), upper triangle row by row - xx, xy, xz, yy, yz, zz.
                items: {type: number}
                minItems: 6
                maxItems: 6
              contains_tag: {type: boolean, description: the RFID location lies in it}
        camera_path_W:
          type: array
          description: The camera's position (world frame, m) at each waypoint of the plan.
          items: {$ref: '#/components/schemas/Point_W'}
    task.planner_path_cut:
      type: object
      description: >
        A link of the arm would meet what the map holds on the way to a waypoint of the
        planner's path: the path is followed only up to the waypoint before.
      required: [step, waypoints, kept, link]
      properties:
        step: {type: integer}
        waypoints: {type: integer}
        kept: {type: integer}
        link: {type: string}
    task.grasp_view:
      type: object
      description: The camera looks straight down on the target before a grasp decision.
      required: [camera_p_W, tcp_yaw_rad]
      properties:
        camera_p_W: {$ref: '#/components/schemas/Point_W'}
        tcp_yaw_rad: {type: number}
    task.grasp_site_view:
      type: object
      description: >
        The policy's grasp lies far off the grasp view, so the camera looks straight down on its
        site too and the policy decides again from both.
      required: [camera_p_W, site_p_W, off_m]
      properties:
        camera_p_W: {$ref: '#/components/schemas/Point_W'}
        site_p_W: {$ref: '#/components/schemas/Point_W'}
        off_m: {type: number}
    task.grasp_view_unreachable:
      type: object
      description: No such view is in reach; the decision uses the current one.
      required: [why]
      properties:
        why: {type: string}
    task.grasp_refused:
      type: object
      description: >
        The grasp policy found no safe grasp from this view; counts as an attempt, and the task
        explores again.
      required: [attempt, why, decide_s]
      properties:
        attempt: {type: integer}
        why: {type: string}
        decide_s: {type: number, description: wall time of the policy's decide() calls}
    task.grasp_attempt:
      type: object
      description: A grasp about to be executed.
      required: [attempt, p_W, yaw_rad, tilt_rad, pitch_rad, q_value, decide_s]
      properties:
        attempt: {type: integer}
        p_W: {$ref: '#/components/schemas/Point_W'}
        yaw_rad: {type: number, description: the tool's turn about the vertical}
        tilt_rad: {type: number, description: its lean off straight down about the closing direction}
        pitch_rad: {type: number, description: its lean about the axis across that}
        q_value: {type: number, nullable: true}
        decide_s: {type: number, description: wall time of the policy's decide() calls for it}
    task.grasp_success:
      type: object
      description: RF verified that a wanted tag rose between the fingers.
      required: [epc, attempt]
      properties:
        epc: {type: string}
        attempt: {type: integer}
    task.grasp_failed:
      type: object
      description: The grasp lifted nothing.
      required: [attempt, why]
      properties:
        attempt: {type: integer}
        why: {type: string}
    task.grasped_other:
      type: object
      description: Something without a wanted tag came up; it is set aside, never into the target bin.
      required: [attempt]
      properties:
        attempt: {type: integer}
    task.lifted_with_other:
      type: object
      description: >
        A wanted tag rose with the gripper but not between the fingers (in or under what was
        grasped): that is put back where it was, and the grasp is not tried again.
      required: [epc, attempt]
      properties:
        epc: {type: string}
        attempt: {type: integer}
    task.set_aside:
      type: object
      description: Where what came up by mistake was let go.
      required: [p_W]
      properties:
        p_W: {$ref: '#/components/schemas/Point_W'}
    task.set_aside_failed:
      type: object
      description: >
        What came up by mistake cannot be carried anywhere in reach: it is put back where it was
        lifted from and the task grasps again.
      required: [attempt, why]
      properties:
        attempt: {type: integer}
        why: {type: string}
    task.place_missed:
      type: object
      description: >
        A placed tag is not found where it was put (it fell out of what was carried, or off the
        bin's rim); the task searches for it again from where it is.
      required: [epc, attempt, p_W, goal]
      properties:
        epc: {type: string}
        attempt: {type: integer}
        p_W: {$ref: '#/components/schemas/Point_W'}
        goal: {type: string}
    task.carry_look:
      type: object
      description: >
        Part of the way to where the held item goes was never seen, or only guessed where
        something was put down, and the crossing it would need is out of reach: the camera looks
        along the way first.
      required: [from_p_W, to_p_W, unknown_cells]
      properties:
        from_p_W: {$ref: '#/components/schemas/Point_W'}
        to_p_W: {$ref: '#/components/schemas/Point_W'}
        unknown_cells: {type: integer}
    task.contact:
      type: object
      description: >
        A protective stop the arm backed out of, the way it came, and the task goes on from:
        exploration ends, the view or the grasp is passed over, or the carry is planned again with
        the held item hanging lower (see the engine's contact_recoveries).
      required: [fault, tcp_p_W, recoveries_left]
      properties:
        fault: {type: string}
        tcp_p_W: {$ref: '#/components/schemas/Point_W'}
        recoveries_left: {type: integer}
    task.sort_targets:
      type: object
      description: A sort found this many tags of its class.
      required: [count]
      properties:
        count: {type: integer}
    task.inventory:
      type: object
      description: An inventory located this many tags.
      required: [tags]
      properties:
        tags: {type: integer}
