openapi: 3.0.3
info:
  title: rfgraspd API
  version: 1.0.0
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
paths:
  /v1/tasks:
    post:
      summary: Queue a task
      parameters:
        - in: header
          name: Idempotency-Key
          schema: {type: string, maxLength: 200}
          description: Repeating a request with the same key returns the first task (200);
            the same key with a different request is refused (409).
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
        '201': {description: Queued, content: {application/json: {schema: {$ref: '#/components/schemas/Task'}}}}
        '200': {description: The task of an earlier request with this Idempotency-Key}
        '400': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
        '415': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
        '429':
          description: The queue holds api.limits.max_queued_tasks tasks; retry later
          content:
            application/problem+json:
              schema: {$ref: '#/components/schemas/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
    get:
      summary: List tasks, newest first
      parameters:
        - {in: query, name: state, schema: {$ref: '#/components/schemas/TaskState'}}
        - {in: query, name: limit, schema: {type: integer, minimum: 1, maximum: 1000, default: 100}}
      responses:
        '200':
          description: Tasks
          content:
            application/json:
              schema: {type: object, properties: {tasks: {type: array, items: {$ref: '#/components/schemas/Task'}}}}
  /v1/tasks/{id}:
    get:
      summary: One task with its report
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '200': {description: The task, content: {application/json: {schema: {$ref: '#/components/schemas/Task'}}}}
        '404': {$ref: '#/components/responses/Problem'}
  /v1/tasks/{id}/cancel:
    post:
      summary: Cancel a queued or running task
      description: A queued task is canceled at once; a running one stops the arm safely and ends
        as canceled. A finished task answers 409 naming its state.
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '200': {description: Canceled or cancel requested}
        '404': {$ref: '#/components/responses/Problem'}
        '409': {$ref: '#/components/responses/Problem'}
  /v1/tasks/{id}/requeue:
    post:
      summary: Queue an interrupted, failed or canceled task again (as a new task)
      description: >
        Idempotent - a second requeue of the same task answers the task the first one made
        (200); the new task names the old one in requeued_from.
      parameters: [{$ref: '#/components/parameters/TaskId'}]
      responses:
        '201': {description: The new task}
        '200': {description: The task an earlier requeue of this task made}
        '409': {$ref: '#/components/responses/Problem'}
        '429': {$ref: '#/components/responses/Problem'}
  /v1/events:
    get:
      summary: Server-sent events
      description: >
        text/event-stream. Every (re)subscription first gets an `event: snapshot` (cell state and
        unfinished tasks, and the newest event id), then the events after Last-Event-ID when that
        header is sent, then live events. Events carry monotonic `id:` lines; types include
        task.created, task.started, task.phase, task.grasp_attempt (attempt, p_W, yaw, tilt:
        the tool's lean off straight down about the closing direction, pitch: its lean about
        the axis across that, both 0 for a grasp straight down; q_value), task.grasp_success,
        task.grasp_failed, task.grasped_other, task.grasp_refused (the grasp policy found no
        safe grasp from this view; counts as an attempt, the task explores again),
        task.grasp_view (the camera looks straight down on the target before a grasp decision:
        camera_p_W, tcp_yaw), task.grasp_site_view (the policy's grasp lies far off that view,
        so the camera looks straight down on its site too and the policy decides again from
        both: camera_p_W, site_p_W, off_m), task.grasp_view_unreachable (no such view in reach;
        the decision uses the current one), task.set_aside_failed (what came up by mistake
        cannot be carried anywhere in reach: it is put back where it was lifted from and the
        task grasps again),
        task.set_aside (where what came up by mistake was let go: p_W), task.lifted_with_other
        (a wanted tag rose with the gripper but not between the fingers, in or under what was
        grasped: that is put back where it was, and the grasp is not tried again; epc,
        attempt), task.tag_located (the target located, again after every attempt, and each
        placed tag after its drop: epc, p_W, sigma_m, windows: read windows the fix took,
        reads), task.place_missed (a placed tag is not found where it was put: it fell out of
        what was carried, or off the bin's rim; the task searches for it again from where it is:
        epc, attempt, p_W, goal),
        task.carry_look (part of the way to where the held item goes was never seen, or only
        guessed where something was put down, and the crossing it would need is out of reach:
        the camera looks along the way first; from, to, unknown_cells), task.planner_path_cut
        (a link of the arm would meet what the map holds on the way to a waypoint of the
        planner's path: the path is followed only up to the waypoint before; step, waypoints,
        kept, link), task.contact (a protective stop the arm backed out of, the way it came,
        and the task goes on from: exploration ends, the view or the grasp is passed over, or
        the carry is planned again with the held item hanging lower; fault, tcp_p_W,
        recoveries_left; see the engine's contact_recoveries), task.finished,
        cell.estop, cell.fault, cell.reset, plugin.swapped, plugin.reload_failed.
      parameters:
        - {in: header, name: Last-Event-ID, schema: {type: integer, minimum: 0}}
      description: >
        The snapshot carries last_event_id and first_event_id (the oldest event still kept;
        older ones were pruned by api.retention). After a Last-Event-ID every later event is
        replayed, however many, before live events. A stream that falls
        api.limits.subscriber_queue_events behind is closed; resume it by Last-Event-ID.
      responses:
        '200': {description: The stream, content: {text/event-stream: {}}}
        '400': {$ref: '#/components/responses/Problem'}
        '503': {$ref: '#/components/responses/Problem'}
  /v1/tags:
    get:
      summary: The tags of the latest inventory task
      responses:
        '200': {description: Tags with position and covariance}
        '404': {$ref: '#/components/responses/Problem'}
  /v1/cell:
    get:
      summary: The cell's state
      responses:
        '200': {description: Cell, content: {application/json: {schema: {$ref: '#/components/schemas/Cell'}}}}
  /v1/cell/estop:
    post:
      summary: Emergency stop (motion stops at once; the cell stays stopped until reset)
      description: >
        Stops the cell whatever the body (a JSON object's reason is recorded when there is one).
        Latched in the journal before the answer - a daemon restarted after a crash comes up
        stopped, its queue held, until POST /v1/cell/reset. Answered on a path of its own,
        never queued behind other requests.
      requestBody:
        content:
          application/json:
            schema: {type: object, properties: {reason: {type: string}}}
      responses:
        '200': {description: Cell}
  /v1/cell/reset:
    post:
      summary: Clear a fault or e-stop (fails while its cause persists)
      responses:
        '200': {description: Cell}
        '409': {$ref: '#/components/responses/Problem'}
  /v1/plugins:
    get:
      summary: Loaded plugins per slot and the record of every swap
      description: >
        Each slot says whether it is healthy; an unhealthy one (a call ran past
        plugins.call_budget_s) gives the problem, fails every call at once and makes /readyz
        answer 503 until a reload replaces it.
      responses:
        '200': {description: Plugins and swaps}
  /v1/plugins/{slot}/reload:
    post:
      summary: Hot-reload a slot (planner | grasp_policy)
      description: ABI check, configure, self-test, atomic swap, drain, unload. A failure keeps the
        old plugin and says at which stage and why.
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
                    touched. Default - the configured file.
      responses:
        '200': {description: The loaded plugin}
        '400': {$ref: '#/components/responses/Problem'}
        '404': {$ref: '#/components/responses/Problem'}
        '422': {$ref: '#/components/responses/Problem'}
  /healthz:
    get:
      summary: Liveness, with the listener's state
      description: >
        200 with listener {accepting, accept_errors, connections, event_streams, last_error};
        503 while the daemon shuts down or while the listener cannot accept connections
        (out of file descriptors - it retries by itself).
      security: []
      responses:
        '200': {description: Live}
        '503': {description: Shutting down or not accepting}
  /readyz:
    get: {summary: Readiness (cell up, both plugin slots loaded), security: [], responses: {'200': {description: Ready}, '503': {description: Not ready, with the reason}}}
  /metrics:
    get: {summary: Prometheus metrics, security: [], responses: {'200': {description: Text exposition format 0.0.4}}}
components:
  securitySchemes:
    bearer: {type: http, scheme: bearer}
  parameters:
    TaskId: {in: path, name: id, required: true, schema: {type: string, example: t-1}}
  responses:
    Problem:
      description: An RFC 7807 problem
      content:
        application/problem+json:
          schema: {$ref: '#/components/schemas/Problem'}
  schemas:
    Problem:
      type: object
      properties: {type: {type: string}, title: {type: string}, status: {type: integer}, detail: {type: string}}
    TaskState: {type: string, enum: [queued, running, succeeded, failed, canceled, interrupted]}
    Phase: {type: string, enum: [queued, localizing, exploring, grasping, verifying, placing, done]}
    TaskRequest:
      type: object
      required: [kind]
      additionalProperties: false
      properties:
        kind: {type: string, enum: [retrieve, sort, inventory]}
        epc: {type: string, pattern: '^[0-9A-Fa-f]{24}$', description: retrieve - the tag's 96-bit EPC}
        class: {type: string, description: sort - the item class from the EPC catalog}
        bin: {type: string, description: retrieve/sort - the place bin; default the cell's}
        place_position: {type: array, items: {type: number}, minItems: 3, maxItems: 3, description: retrieve - place here (m, world) instead of a bin}
        priority: {type: integer, default: 0, minimum: -1000, maximum: 1000, description: higher runs first}
        max_grasp_attempts:
          type: integer
          default: 10
          minimum: 1
          maximum: 100
          description: grasps executed plus the grasp policy's refusals
        max_exploration_m: {type: number, default: 5.0}
    Task:
      type: object
      properties:
        id: {type: string}
        kind: {type: string}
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
        report:
          type: object
          properties:
            traveled_m: {type: number}
            traveled_until_grasp_m: {type: number}
            until_grasp:
              type: object
              description: traveled_until_grasp_m by what the arm was doing; the parts sum to it
              properties:
                exploring_m: {type: number, description: RF-visual servoing}
                grasp_view_m: {type: number, description: to a view above the target before a grasp, and back to it after one}
                grasping_m: {type: number, description: 'approach, descent, lift and retreat'}
                set_aside_m: {type: number, description: what came up that was not the target, aside or back}
                placing_m: {type: number, description: another item of a sort into its bin}
                home_m: {type: number, description: to the home pose}
            exploration_m: {type: number}
            grasp_attempts: {type: integer}
            grasp_successes: {type: integer, description: grasps verified by RF to hold an item the task wants}
            grasps_lifted: {type: integer, description: 'grasps that held something: a wanted item, another one set aside, a box or cover lifted off'}
            phases: {type: array, items: {type: object}}
            items: {type: array, items: {type: object}}
            inventory: {type: array, items: {type: object}}
    Cell:
      type: object
      properties:
        name: {type: string}
        hardware: {type: string, enum: [sim, real]}
        mode: {type: string, enum: [idle, busy, fault, estop]}
        fault: {type: string}
        q_rad: {type: array, items: {type: number}}
        gripper: {type: object}
        running_task: {type: string}
        queued_tasks: {type: integer}
