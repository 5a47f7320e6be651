openapi: 3.1.0
info:
  title: bluedart sampling API
  version: "1"
  summary: Blue-noise resampling of triangle meshes, with sharp features kept.
  description: |
    The HTTP contract of `bluedart-server`, the one source of it: the server serves this
    document at `GET /openapi.json` (converted from `proto/openapi.yaml` at build time), and the
    tests check that its paths are exactly the server's routes, that it passes `redocly lint`,
    and that every JSON body the service tests receive matches its schema here. The C++ types of
    the documents are in `proto/include/bluedart/proto/`; the C++ client is
    `client/include/bluedart/client/client.h`.

    Conventions:

    - Bodies the server sends are JSON (`application/json`), except points (binary),
      `spectrum.svg` (SVG), `/metrics` (Prometheus text) and the page (HTML, JavaScript, CSS).
    - Job ids are 32 lower-case hex digits, 128 bits from the operating system's random
      generator (getrandom) each: knowing one does not reveal others.
    - With `--auth-token-file`, a job belongs to the tenant of the token that submitted it (the
      token's name in the file, `NAME TOKEN`; a bare token is its own tenant). Every job route
      answers `404` to any other tenant, on every node, exactly as for an id that never
      existed; `GET /v1/jobs` lists the caller's jobs only. Without it every client is one
      tenant. `--tenant-max-active N` caps a tenant's queued + running jobs (`429`
      `tenant_limit`), and workers take jobs round-robin across tenants, so one tenant's
      backlog delays another's job by at most one job per worker.
    - Sampling runs on a worker pool, never on an HTTP thread. A job goes
      `queued -> running -> succeeded | failed | cancelled` (a queued job can be cancelled
      directly).
    - Finished jobs are kept for the result time to live (`--result-ttl`, default 15 min) and
      within the result memory budget (`--result-memory`, default 1 GiB; the oldest results
      expire first). An expired job answers `410` on every endpoint; an id that never existed
      answers `404`.
    - `POST /v1/jobs` takes its body with a `Content-Length` or chunked. Other transfer codings,
      any `Content-Encoding` (415), a `POST /v1/jobs` with neither (411) and a `Content-Length`
      over `--max-body` (413) are refused before the body is read; every such refusal carries
      `Connection: close` and the server closes the connection after it. A chunked body over
      the limit is read to its end and answered 413.
    - Only `POST /v1/jobs` takes a body; a body on any other request is refused (`400`, or `413`
      over the limit). A known path with another method answers `405` with `Allow`.
    - With `--auth-token-file`, every `/v1/` request needs `Authorization: Bearer <token>`
      (security scheme `bearerAuth`); `/healthz`, `/readyz`, the page and this document stay
      open, `/metrics` too unless `--auth-metrics true`.
    - With `--redis`, jobs live in Redis and every API node answers for every job; a worker
      node (`--role worker`) serves only `/healthz`, `/readyz` and `/metrics` and answers `404`
      on `/v1/` (see `docs/scale-out.md`). Redis out of reach: `503` `unavailable` with
      `Retry-After`.
    - Shutdown: SIGTERM drains. `/readyz` and `POST /v1/jobs` answer 503 at once; queued and
      running jobs finish; results stay readable for `--drain-grace` (default 10 s), then the
      process exits 0. A second signal stops at once (exit 1). A `--role worker` node finishes
      and acknowledges its running job, takes no new one and exits 0 without the grace. SIGHUP
      reloads `--auth-token-file` (a file that cannot be read or holds no token keeps the
      previous tokens, and says so on stderr).
    - Connections: the request line and headers must arrive within `--header-timeout`
      (default 5 s, from the accept or from the first byte of a further keep-alive request),
      the body at `--min-body-rate` (default 16 KiB/s) after `--body-grace` (default 10 s;
      deadline = start + grace + bytes received / rate); otherwise `408` `timeout` and the
      connection is closed. Beyond `--max-connections` (default 1024) open connections, or
      `--max-connections-per-client` (default 128) from one address, a new connection gets
      `503` `too_many_connections` with `Retry-After` at once and is closed. These answers come
      before any routing (no operation lists them). `/healthz` and `/readyz` are answered by
      the connection guard's event thread, so they answer while every HTTP thread is busy.
    - Access log: one JSON object per request on stdout (`--access-log false` turns it off),
      e.g. `{"time":"2026-12-14T02:57:32.747Z","remote":"127.0.0.1","method":"POST",
      "path":"/v1/jobs","status":202,"bytes_in":174540,"bytes_out":365,"duration_ms":2.57}`;
      with `--auth-token-file` also `"tenant"`, the token's name (never the token).
  license:
    name: Proprietary
    identifier: LicenseRef-bluedart
security:
  - {}
servers:
  - url: http://127.0.0.1:8080
    description: a local bluedart-server (default port)
tags:
  - name: jobs
    description: Submit a mesh, follow the job, fetch points and spectrum.
  - name: operations
    description: Health, readiness and metrics for load balancers and Prometheus.
  - name: page
    description: The browser page and this document.
paths:
  /v1/jobs:
    get:
      tags: [jobs]
      operationId: listJobs
      security:
        - {}
        - bearerAuth: []
      summary: The caller's jobs, newest first
      description: |
        One page of the jobs the caller's tenant submitted that are still kept (finished jobs
        leave with `--result-ttl`), newest first, as status documents. Follow `next` with
        `?cursor=` until it is `null`: pages neither skip nor repeat a job, also while new jobs
        arrive (they come before the first page's cursor). With `state`, only jobs in that
        state (a page may then hold fewer than `limit` jobs and still have a `next`).
      parameters:
        - name: state
          in: query
          description: Only jobs in this state.
          schema:
            type: string
            enum: [queued, running, succeeded, failed, cancelled]
        - name: limit
          in: query
          description: Jobs per page.
          schema: {type: integer, minimum: 1, maximum: 100, default: 20}
        - name: cursor
          in: query
          description: The `next` of the previous page (opaque); absent for the first page. Anything else is a 400 naming `cursor`.
          schema: {type: string}
      responses:
        "200":
          description: One page.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobList"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404":
          description: "`not_found`: this node is a worker (`--role worker`), which serves no `/v1/` route."
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "503": {$ref: "#/components/responses/Unavailable"}
    post:
      tags: [jobs]
      operationId: submitJob
      security:
        - {}
        - bearerAuth: []
      summary: Submit a mesh for sampling or remeshing
      description: |
        The result is a point set (`output=points`, the default) or, with `output=mesh`, a
        triangle mesh whose vertices are the samples (`samples` is then the vertex count
        asked for): connectivity from the restricted Delaunay triangulation of the samples on
        the surface, every corner a vertex and every crease a chain of edges, improved by
        `flip_sweeps` Delaunay flip sweeps and `smoothing_iterations` tangential smoothing
        iterations (docs/remeshing.md). Download it from `GET /v1/jobs/{id}/mesh`; the
        status's `result.mesh` has the remesh report (vertex and face counts, angle
        histogram, minimum angle, Hausdorff distance to the input, repairs, manifoldness,
        topology). `attributes` then apply to the mesh's vertices.

        The body is the mesh file itself, as raw bytes: binary glTF (`.glb`), glTF JSON with
        embedded buffers (`.gltf`, data URIs only), Draco (`.drc`), OBJ, PLY or OFF. The format
        is sniffed from the bytes; `Content-Type` is not trusted (curl's default
        `application/x-www-form-urlencoded` is fine: the body is never parsed as a form). A
        `multipart/form-data` body (`curl -F mesh=@file.glb`) is accepted too: its first part is
        the mesh, later parts are ignored. The body is decoded at once, so a file that cannot be
        read is answered here (415/422) rather than as a failed job. Draco data is decoded in a
        child process limited to 1 s of CPU time plus 8 s per MB of body; a stream over that is
        answered 422 `limit_exceeded`.

        With an `Idempotency-Key`, a client whose answer was lost can send the same request
        again, to any node: while the first job is kept (queued, running, or finished within
        `--result-ttl`) the answer is that job (`200`, the same id, `Idempotent-Replayed:
        true`, also while the queue is full) and no second job is made; two requests with one
        key at once make one job too.
        The key is the tenant's own (another token's same key is another job).
      parameters:
        - name: samples
          in: query
          description: Number of points wanted; at most `--max-samples` (default 1000000, else 422).
          schema: {type: integer, minimum: 1, maximum: 10000000, default: 1000}
        - name: seed
          in: query
          description: Random seed. Same mesh, options and seed give the same points, as in local mode.
          schema: {type: integer, minimum: 0, maximum: 18446744073709551615, default: 1}
        - name: features
          in: query
          description: Keep corners and sharp edges (feature classification).
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "true"}
        - name: adaptive
          in: query
          description: Curvature-adaptive radius (paper eq. 4); `false` is uniform.
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "true"}
        - name: exact
          in: query
          description: Exactly `samples` points (default within 1 %).
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "false"}
        - name: unfolded
          in: query
          description: Geodesics with unfolded edges across M_sub's faces (near-exact distances); `false` uses M_sub's edges alone (faster, distances up to ~40% long, wider-spread spacing).
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "true"}
        - name: fill
          in: query
          description: Fill the gaps between M_sub's vertices after each dart-throwing pass, with points inside faces whose chord to every kept sample clears both radii; `false` keeps samples on M_sub's vertices only (lower rho, larger holes).
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "true"}
        - name: relax
          in: query
          description: Farthest-point relaxation sweeps after dart throwing (beyond the paper; 0 none). Each moves every sample but corners, within half its radius and along its class, away from its nearest disks, never letting two overlap; lifts rho and the mean nearest-neighbour distance, at about one throwing pass per sweep.
          schema: {type: integer, minimum: 0, maximum: 20, default: 0}
        - name: spectrum
          in: query
          description: Also compute the spectrum (`GET /v1/jobs/{id}/spectrum` and `spectrum.svg`).
          schema: {$ref: "#/components/schemas/QueryBoolean", default: "false"}
        - name: runs
          in: query
          description: Spectrum runs averaged (run k is sampled with seed + k).
          schema: {type: integer, minimum: 1, maximum: 64, default: 8}
        - name: format
          in: query
          description: |
            Default encoding of the result: of `GET /v1/jobs/{id}/points` (`glb`, `ply`,
            `drc`, `xyz`), or with `output=mesh` of `GET /v1/jobs/{id}/mesh` (`glb`, `ply`,
            `obj`, `off`). A name outside the six is 400; a format the `output` cannot take
            (`drc` or `xyz` for a mesh, `obj` or `off` for points) is 422 `unsupported`,
            naming the format.
          schema: {$ref: "#/components/schemas/OutputFormat"}
        - name: output
          in: query
          description: "`points`: the samples; `mesh`: the remesh of the input with the samples as its vertices."
          schema: {$ref: "#/components/schemas/OutputKind"}
        - name: flip_sweeps
          in: query
          description: With `output=mesh`, Delaunay edge-flip sweeps (never across a crease, corner or boundary, never folding the surface) until none flips or this many ran; 0 none.
          schema: {type: integer, minimum: 0, maximum: 100, default: 20}
        - name: smoothing_iterations
          in: query
          description: With `output=mesh`, tangential smoothing iterations (vertices towards their ring's centroid, projected back onto the input; crease vertices along their crease, corners fixed); 0 none.
          schema: {type: integer, minimum: 0, maximum: 50, default: 0}
        - name: attributes
          in: query
          description: |
            What each point carries besides position, normal, class and radius: `auto` (what
            the input has), `none` (exactly the output before the attribute stage), `all`, or a
            comma-separated list of `face` (the source triangle in the input file's numbering
            and barycentric coordinates on it: `_FACE`, `_BARYCENTRIC`), `uv` (TEXCOORD_0 of the
            source triangle), `color` (base colour: material factor x texture x vertex colour,
            linear, as glTF defines COLOR_0; sRGB `red green blue` in PLY) and `material` (the
            material index, `_MATERIAL`), each at most once. An unknown or repeated item is
            400 naming it; an item the input does not have (e.g. `uv` of an OBJ without `vt`)
            is 422 `bad_input`. Texture images are decoded with the upload, under
            `--max-image-pixels`: a larger or undecodable image leaves its material with its
            factor, and the result's `warnings` say so. With glTF input and `face`, the
            points' metadata has `source_triangles`: [first, count, node, mesh, primitive] per
            run of triangles, mapping `_FACE` back to the file's primitives.
          schema: {type: string, default: auto, pattern: "^[a-z,]+$", maxLength: 64}
          example: uv,color
        - name: Idempotency-Key
          in: header
          description: 1 to 255 visible ASCII characters (e.g. a UUID), chosen by the client per job. Malformed or repeated, 400 naming the header; the same key with another body or options, 422 `idempotency_mismatch`.
          schema: {type: string, minLength: 1, maxLength: 255, pattern: "^[!-~]+$"}
      requestBody:
        required: true
        description: The mesh file (or a multipart form whose first part is it).
        content:
          model/gltf-binary:
            schema: {type: string, contentMediaType: model/gltf-binary}
          model/gltf+json:
            schema: {type: string}
          application/octet-stream:
            schema: {type: string, contentMediaType: application/octet-stream}
          multipart/form-data:
            schema:
              type: object
              properties:
                mesh: {type: string, contentMediaType: application/octet-stream}
      responses:
        "202":
          description: Accepted; the job status document.
          headers:
            Location:
              description: The job's status resource, `/v1/jobs/{id}`.
              schema: {type: string}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
              example:
                id: 9f1c0c6b2f7e4d0a8b3e5d1c2a4f6e80
                state: queued
                stage: queued
                progress: 0
                options: {samples: 5000, seed: 7, features: true, adaptive: true, exact: false,
                          unfolded: true, fill: true, relax: 0, spectrum: false, runs: 8,
                          format: glb, attributes: auto, output: points, flip_sweeps: 20,
                          smoothing_iterations: 0}
                timings: {queued_ms: 0.01, running_ms: 0, decode_ms: 3.2, sample_ms: 0,
                          attributes_ms: 0, spectrum_ms: 0, encode_ms: 0}
                result: null
                error: null
        "200":
          description: "An `Idempotency-Key` this tenant already used with the same body and options: the status of the job it made then (nothing new is queued)."
          headers:
            Location:
              description: The job's status resource, `/v1/jobs/{id}`.
              schema: {type: string}
            Idempotent-Replayed:
              description: "`true`: this answer repeats an earlier submission's job."
              schema: {type: string, enum: ["true"]}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "404":
          description: "`not_found`: this node is a worker (`--role worker`), which serves no `/v1/` route."
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "411":
          description: Neither `Content-Length` nor a chunked body, or another transfer coding.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415":
          description: Not a mesh format we read, or a `Content-Encoding`.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "422":
          description: |
            `bad_input`: the mesh cannot be read or sampled (truncated, malformed, no faces
            left), and why. `limit_exceeded`: `samples` over `--max-samples`, the mesh over
            `--max-faces`, the job's estimated peak memory over `--max-job-memory` (the message
            gives the estimate, the limit and its value in bytes), or a Draco stream over its
            decode limits; the message gives the limit.
            `idempotency_mismatch`: the `Idempotency-Key` was used for another job with another
            body or options; the message names the header and that job. `unsupported`: a
            `format` the `output` cannot take (`output=mesh` with `drc` or `xyz`, points with
            `obj` or `off`), naming the format.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
              example: {error: {code: bad_input, message: "OBJ line 3: face index 7 is out of range (2 vertices)"}}
        "429":
          description: "The job queue is full (`queue_full`), or the caller's tenant has `--tenant-max-active` jobs queued or running (`tenant_limit`; the message names the limit; other tenants are still accepted)."
          headers:
            Retry-After: {$ref: "#/components/headers/RetryAfter"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "500": {$ref: "#/components/responses/Internal"}
        "503": {$ref: "#/components/responses/Draining"}
  /v1/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getJob
      security:
        - {}
        - bearerAuth: []
      summary: The job status document
      description: |
        Another tenant's job answers `404` as an unknown id. With `?wait=`, a long poll: the
        answer is held until the job's state or stage differs from what it was when the
        request came (or the job is finished), or the duration passes; then it is the status
        of that moment. A finished job is answered at once. A waiting request holds an HTTP
        thread (the connection guard's pool, `--http-threads`), never a worker: at most half
        the HTTP threads wait at once, and a request beyond that is answered at once with
        `X-Bluedart-Wait: busy` (clients then wait a little before asking again).
      parameters:
        - name: wait
          in: query
          description: "Long poll of at most 30 s: an integer with a unit, `ms` or `s` (`500ms`, `10s`), or a bare integer of seconds (`10`); `0` answers at once. Over 30 s or malformed, 400 naming `wait`."
          schema: {type: string, pattern: "^[0-9]+(ms|s)?$", default: "0"}
        - name: wait_ms
          in: query
          deprecated: true
          description: The older form of `wait`, in milliseconds, [0, 30000]; not together with `wait`.
          schema: {type: integer, minimum: 0, maximum: 30000, default: 0}
      responses:
        "200":
          description: The status document.
          headers:
            X-Bluedart-Wait:
              description: "`busy` when the long poll was not granted."
              schema: {type: string, enum: [busy]}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "410": {$ref: "#/components/responses/Gone"}
        "503": {$ref: "#/components/responses/Unavailable"}
    delete:
      tags: [jobs]
      operationId: cancelJob
      security:
        - {}
        - bearerAuth: []
      summary: Cancel a job
      description: |
        A queued job is cancelled at once; a running one stops at its next progress check
        (between pipeline steps and during dart throwing).
      responses:
        "200":
          description: Cancelled; the status, now `cancelled`.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "202":
          description: Cancellation requested; the status, still `running` (poll until `cancelled`).
          content:
            application/json:
              schema: {$ref: "#/components/schemas/JobStatus"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "409": {$ref: "#/components/responses/Conflict"}
        "410": {$ref: "#/components/responses/Gone"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/points:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getPoints
      security:
        - {}
        - bearerAuth: []
      summary: The point set of a succeeded job
      description: |
        Encoded as the job's `format` or as `?format=`. For an `output=mesh` job, the mesh's
        vertices as a point set (default `glb` unless the job's `format` is one points take).
        `xyz`: text `x y z nx ny nz` per line. `glb`: one POINTS primitive with
        POSITION, NORMAL, `_CLASS` (0 smooth, 1 sharp, 2 corner) and `_RADIUS`, run parameters
        in `extras`. `ply`: binary little-endian `x y z nx ny nz` float, `class` uchar, `radius`
        float. `drc`: Draco point cloud. The job's `attributes` add, when written: `glb`
        COLOR_0 (linear), TEXCOORD_0, `_FACE`, `_BARYCENTRIC`, `_MATERIAL`; `ply` `red green
        blue` (sRGB), the UVs, the face index and barycentrics; `drc` the same as generic,
        colour and texcoord attributes. The metadata (`extras`, PLY comments) has `attributes`
        (the written list) and, for glTF input with `face`, `source_triangles`.
      parameters:
        - name: format
          in: query
          description: Encoding wanted (default the job's `format`); `obj` and `off` are mesh formats (422 `unsupported`).
          schema: {$ref: "#/components/schemas/PointFormat"}
      responses:
        "200":
          description: The points.
          headers:
            Content-Disposition:
              description: "`attachment; filename=\"{id}.{format}\"`"
              schema: {type: string}
          content:
            model/gltf-binary:
              schema: {type: string, contentMediaType: model/gltf-binary}
            application/x-ply:
              schema: {type: string, contentMediaType: application/x-ply}
            application/x-draco:
              schema: {type: string, contentMediaType: application/x-draco}
            text/plain:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "410": {$ref: "#/components/responses/Gone"}
        "422": {$ref: "#/components/responses/FormatMismatch"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/mesh:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getMesh
      security:
        - {}
        - bearerAuth: []
      summary: The triangle mesh of a succeeded output=mesh job
      description: |
        Encoded as the job's `format` or as `?format=`. `glb`: one TRIANGLES primitive with
        POSITION, NORMAL and the vertex fields of the points (`_CLASS`, `_RADIUS`, and the
        job's `attributes`), run parameters and the remesh figures in `extras`. `ply`: the
        points' binary vertex element, then `face` with `vertex_indices`. `obj`: `v`, `vn`,
        `vt` when the vertices have UVs, `f`. `off`: vertices and triangles. Faces are
        counter-clockwise seen from outside, as the input's. A job submitted with
        `output=points` has no mesh (404).
      parameters:
        - name: format
          in: query
          description: Encoding wanted (default the job's `format`); `drc` and `xyz` are point-set formats (422 `unsupported`).
          schema: {$ref: "#/components/schemas/MeshFormat"}
      responses:
        "200":
          description: The mesh.
          headers:
            Content-Disposition:
              description: "`attachment; filename=\"{id}.mesh.{format}\"`"
              schema: {type: string}
          content:
            model/gltf-binary:
              schema: {type: string, contentMediaType: model/gltf-binary}
            application/x-ply:
              schema: {type: string, contentMediaType: application/x-ply}
            model/obj:
              schema: {type: string}
            application/x-off:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404":
          description: "`not_found`: no such job (or another tenant's), or the job was submitted with `output=points`."
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "410": {$ref: "#/components/responses/Gone"}
        "422": {$ref: "#/components/responses/FormatMismatch"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/spectrum:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getSpectrum
      security:
        - {}
        - bearerAuth: []
      summary: The spectrum document of a job submitted with spectrum=true
      description: |
        Differential domain analysis (paper section 4) of `runs` point sets averaged. Run 0 is
        the job's own points (seed `seed`); run k is sampled with seed `seed + k`, exactly as
        `bluedart sample --spectrum K` does locally, and the document is the same JSON that
        `bluedart analyze --json` writes (one mapping, `server/include/bluedart/server/spectrum_wire.h`).
        Frequencies are in units of 1/d_max, d_max = sqrt(2|M| / (sqrt(3) n)). Takes no
        parameter.
      responses:
        "200":
          description: The spectrum document.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Spectrum"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "410": {$ref: "#/components/responses/Gone"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /v1/jobs/{id}/spectrum.svg:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      tags: [jobs]
      operationId: getSpectrumSvg
      security:
        - {}
        - bearerAuth: []
      summary: The spectrum as the CLI's SVG figure
      description: |
        The same three panels `bluedart sample --spectrum K --svg` writes (power spectrum, RAPS,
        anisotropy), rendered by the same function from the same analysis. Takes no parameter.
      responses:
        "200":
          description: The SVG document.
          content:
            image/svg+xml:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "409": {$ref: "#/components/responses/Conflict"}
        "410": {$ref: "#/components/responses/Gone"}
        "503": {$ref: "#/components/responses/Unavailable"}
  /healthz:
    get:
      tags: [operations]
      operationId: getHealth
      summary: Liveness
      description: "`200` while the process serves HTTP, draining included. Answered on the event thread that reads every request's headers, so within milliseconds even while every HTTP thread is busy or stuck."
      responses:
        "200":
          description: Alive.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Health"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
  /readyz:
    get:
      tags: [operations]
      operationId: getReady
      summary: Readiness
      description: Load balancers should stop sending jobs on 503.
      responses:
        "200":
          description: Ready for jobs.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Ready"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
        "503":
          description: "`draining` after SIGTERM, `queue_full` while the job queue is full, or `unavailable` while Redis cannot be reached (`--redis`)."
          headers:
            Retry-After: {$ref: "#/components/headers/RetryAfter"}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/ErrorBody"}
  /metrics:
    get:
      tags: [operations]
      operationId: getMetrics
      security:
        - {}
        - bearerAuth: []
      summary: Prometheus metrics
      description: |
        Prometheus text format 0.0.4. Series:

        | series | type | meaning |
        | --- | --- | --- |
        | `bluedart_jobs{state}` | gauge | jobs held, by state (queued, running, succeeded, failed, cancelled); with `--redis`: queued is the cluster's queue, running this node's |
        | `bluedart_jobs_accepted_total` | counter | jobs accepted (202) |
        | `bluedart_jobs_rejected_total{status}` | counter | submissions refused, by HTTP status |
        | `bluedart_jobs_finished_total{state}` | counter | jobs finished, by final state (with `--redis`: on the node whose worker ran them) |
        | `bluedart_queue_depth` | gauge | jobs waiting for a worker |
        | `bluedart_queue_capacity` | gauge | queue capacity |
        | `bluedart_running_jobs` | gauge | jobs running |
        | `bluedart_workers` | gauge | worker threads |
        | `bluedart_result_memory_bytes` | gauge | bytes held by kept results |
        | `bluedart_draining` | gauge | 1 while draining |
        | `bluedart_job_duration_seconds` | histogram | worker time of finished jobs |
        | `bluedart_redis_up` | gauge | `--redis` only: 1 when the last ping of Redis succeeded |
        | `bluedart_queue_pending` | gauge | `--redis` only: jobs delivered to a worker, not yet acknowledged (cluster-wide) |
        | `bluedart_queue_oldest_pending_age_seconds` | gauge | `--redis` only: age of the oldest job not yet acknowledged (cluster-wide) |
        | `bluedart_claims_total` | counter | `--redis` only: abandoned jobs this node's workers took over |
        | `bluedart_attempts_exhausted_total` | counter | `--redis` only: jobs this node failed at `--max-attempts` |
        | `bluedart_redis_reconnects_total` | counter | `--redis` only: connections to Redis this node made again |
        | `bluedart_tenant_jobs_accepted_total{tenant}` | counter | `--auth-token-file` only: jobs accepted, by tenant (the token's name, never the token) |
        | `bluedart_tenant_jobs_rejected_total{tenant,status}` | counter | `--auth-token-file` only: decoded submissions the job store refused, by tenant and HTTP status (429 `tenant_limit` or `queue_full`, 422 `idempotency_mismatch`, 503); refusals before the body is read count in `bluedart_jobs_rejected_total` only |
        | `bluedart_long_polls_waiting` | gauge | status requests holding an HTTP thread while they wait (`?wait=`) |
        | `bluedart_long_polls_refused_total` | counter | long polls answered at once (`X-Bluedart-Wait: busy`): half the HTTP threads already wait |
        | `bluedart_http_requests_total{status}` | counter | HTTP answers by status |
        | `bluedart_http_request_bytes_total` | counter | request body bytes received |
        | `bluedart_http_response_bytes_total` | counter | response body bytes sent |
        | `bluedart_http_connections_open` | gauge | HTTP connections open |
        | `bluedart_http_connections_serving` | gauge | of which with a request on an HTTP thread |
        | `bluedart_http_connections_accepted_total` | counter | HTTP connections accepted |
        | `bluedart_http_connections_refused_total{limit}` | counter | connections refused with 503, by limit (`max_connections`, `per_client`) |
        | `bluedart_http_deadline_closes_total{phase}` | counter | connections answered 408 and closed, by phase (`header`, `body`) |
      responses:
        "200":
          description: The metrics.
          content:
            text/plain:
              schema: {type: string}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
  /:
    get:
      tags: [page]
      operationId: getPage
      summary: The browser page
      description: |
        Upload a mesh, follow the job, see the samples in 3D, the spectrum and the run figures,
        download the points. Served from files built into the binary; its
        `Content-Security-Policy` allows nothing outside this server.
      responses:
        "200":
          description: The page.
          headers:
            Content-Security-Policy: {$ref: "#/components/headers/ContentSecurityPolicy"}
          content:
            text/html:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
  /assets/{name}:
    get:
      tags: [page]
      operationId: getPageAsset
      summary: A file of the page (its script and style sheet)
      parameters:
        - name: name
          in: path
          required: true
          description: The file, as the page names it.
          schema: {type: string, enum: [app.js, app.css]}
      responses:
        "200":
          description: The file.
          headers:
            Content-Security-Policy: {$ref: "#/components/headers/ContentSecurityPolicy"}
          content:
            text/javascript:
              schema: {type: string}
            text/css:
              schema: {type: string}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "404": {$ref: "#/components/responses/NotFound"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
  /openapi.json:
    get:
      tags: [page]
      operationId: getOpenApi
      summary: This document, as JSON
      responses:
        "200":
          description: The OpenAPI 3.1 document.
          content:
            application/json:
              schema: {type: object}
        "400": {$ref: "#/components/responses/BadRequest"}
        "411": {$ref: "#/components/responses/LengthRequired"}
        "413": {$ref: "#/components/responses/PayloadTooLarge"}
        "415": {$ref: "#/components/responses/Unsupported"}
        "405": {$ref: "#/components/responses/MethodNotAllowed"}
components:
  parameters:
    JobId:
      name: id
      in: path
      required: true
      description: The job id, 32 lower-case hex digits.
      schema: {type: string}
  headers:
    RetryAfter:
      description: Seconds after which to retry (`--retry-after`).
      schema: {type: integer, minimum: 0}
    ContentSecurityPolicy:
      description: "`default-src 'self'` and no inline script: the page loads nothing from elsewhere."
      schema: {type: string}
  securitySchemes:
    bearerAuth:
      type: http
      scheme: bearer
      description: |
        Only when the server runs with `--auth-token-file FILE` (one `TOKEN` or `NAME TOKEN`
        per line, reloaded on SIGHUP): then every `/v1/` request, and `/metrics` with
        `--auth-metrics`, needs `Authorization: Bearer <token>`. The name is the tenant that
        owns the token's jobs. Without it no token is asked for.
  responses:
    Unauthorized:
      description: "`unauthorized`: the server requires a bearer token and none, or an unknown one, was sent."
      headers:
        WWW-Authenticate:
          description: "`Bearer realm=\"bluedart\"` (with `error=\"invalid_token\"` for an unknown token)."
          schema: {type: string}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    BadRequest:
      description: |
        `invalid_argument`: a query parameter is unknown, repeated, of the wrong type or out of
        range; malformed HTTP; a body where none is taken.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
          example: {error: {code: invalid_argument, message: "parameter 'samples': must be in [1, 10000000], got 0"}}
    NotFound:
      description: "`not_found`: no such route, no job with this id (or another tenant's job), no spectrum for this job, or this node is a worker (`--role worker`: no `/v1/` route)."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    MethodNotAllowed:
      description: "`invalid_argument`: the path exists with other methods, listed in `Allow`."
      headers:
        Allow:
          description: The methods of this path.
          schema: {type: string}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Conflict:
      description: |
        `conflict`: the job is not in a state that allows the request (points of a running or
        failed job, cancelling a finished job); the message says which and why.
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Gone:
      description: "`gone`: the job existed but its result expired."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    LengthRequired:
      description: "`length_required`: a `Transfer-Encoding` on a request that takes no body."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Unsupported:
      description: "`unsupported`: a `Content-Encoding` (no request takes one)."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    FormatMismatch:
      description: "`unsupported`: a format the result cannot take (`drc` or `xyz` for a mesh, `obj` or `off` for points); the message names it."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
          example: {error: {code: unsupported, message: "parameter 'format': 'xyz' is a point-set format; output=mesh is written as glb, ply, obj or off"}}
    PayloadTooLarge:
      description: "`payload_too_large`: the body is over `--max-body` (default 64 MiB); on requests that take no body, any body past that size."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Internal:
      description: "`internal`: a bug; nothing about it is echoed."
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Unavailable:
      description: "`unavailable`: Redis (`--redis`) cannot be reached; retry later."
      headers:
        Retry-After: {$ref: "#/components/headers/RetryAfter"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
    Draining:
      description: "`draining`: the server is shutting down (SIGTERM), or `unavailable`: Redis (`--redis`) cannot be reached or refused the job."
      headers:
        Retry-After: {$ref: "#/components/headers/RetryAfter"}
      content:
        application/json:
          schema: {$ref: "#/components/schemas/ErrorBody"}
  schemas:
    QueryBoolean:
      type: string
      enum: ["true", "false", "1", "0"]
    OutputKind:
      type: string
      enum: [points, mesh]
      default: points
    OutputFormat:
      type: string
      description: "Points: glb, ply, drc, xyz. Meshes: glb, ply, obj, off."
      enum: [glb, ply, drc, xyz, obj, off]
      default: glb
    PointFormat:
      type: string
      enum: [glb, ply, drc, xyz]
      default: glb
    MeshFormat:
      type: string
      enum: [glb, ply, obj, off]
      default: glb
    MeshTopology:
      type: object
      additionalProperties: false
      required: [components, euler, boundary_loops]
      properties:
        components: {type: integer, minimum: 0}
        euler: {type: integer, description: "V - E + F"}
        boundary_loops: {type: integer, minimum: 0}
    MeshSummary:
      type: object
      description: The mesh of an `output=mesh` job and its remesh report.
      additionalProperties: false
      required: [vertices, faces, angle_histogram, min_angle_degrees, max_angle_degrees,
                 angles_below_30, angles_below_30_at_sharp_corners,
                 angles_below_30_away_from_sharp_corners, hausdorff,
                 hausdorff_over_diagonal, repairs, flips, smoothing_moves,
                 angle_repair_moves, angle_repair_flips, count_rounds, feature_edges,
                 manifold, topology,
                 connect_ms, improve_ms, measure_ms, format, bytes]
      properties:
        vertices: {type: integer, minimum: 0}
        faces: {type: integer, minimum: 0}
        angle_histogram:
          type: array
          description: "Interior angles of the triangles in 10-degree bins: [0,10), [10,20), ..., [170,180]."
          items: {type: integer, minimum: 0}
          minItems: 18
          maxItems: 18
        min_angle_degrees: {type: number, minimum: 0, maximum: 180}
        max_angle_degrees: {type: number, minimum: 0, maximum: 180}
        angles_below_30: {type: integer, minimum: 0}
        angles_below_30_at_sharp_corners:
          type: integer
          minimum: 0
          description: Of those, the angles at an input corner whose own angle (between its crease or boundary edges) is below 30 degrees.
        angles_below_30_away_from_sharp_corners:
          type: integer
          minimum: 0
          description: Angles below 30 degrees in triangles with no vertex at such a corner (the remesh aims at none).
        hausdorff: {type: number, minimum: 0, description: "symmetric Hausdorff distance to the input, mesh units"}
        hausdorff_over_diagonal: {type: number, minimum: 0, description: "over the input's bounding-box diagonal"}
        repairs:
          type: object
          additionalProperties: false
          required: [added_vertices, dropped_triangles, filled_holes, snapped_vertices,
                     inserted_vertices]
          properties:
            added_vertices: {type: integer, minimum: 0, description: samples added where a cell was not a disk or a crease was left without samples}
            dropped_triangles: {type: integer, minimum: 0, description: "duplicates, overlaps, non-manifold fans"}
            filled_holes: {type: integer, minimum: 0, description: holes of the dual retriangulated}
            snapped_vertices: {type: integer, minimum: 0, description: smooth samples moved onto a crease or boundary they lay next to}
            inserted_vertices: {type: integer, minimum: 0, description: "vertices no dual triangle kept, inserted into the nearest triangle or edge"}
            joined_pieces: {type: integer, minimum: 0, description: "joins where the repairs had split one input component into several pieces (two triangles across their nearest boundary edges, or a tube between their nearest triangles)"}
            closed_bare_parts: {type: integer, minimum: 0, description: "input components whose samples gave no triangle and that got a tetrahedron of four of them (a triangle where open) of their own"}
        flips: {type: integer, minimum: 0, description: Delaunay flips applied}
        smoothing_moves: {type: integer, minimum: 0, description: "vertex moves made by the smoothing, all iterations"}
        angle_repair_moves: {type: integer, minimum: 0, description: vertex moves made by the angle repair}
        angle_repair_flips: {type: integer, minimum: 0, description: edge flips made by the angle repair}
        angle_repair_collapses: {type: integer, minimum: 0, description: "edge collapses made by the angle repair, each paired with a split (the vertex count stays)"}
        angle_repair_splits: {type: integer, minimum: 0, description: "edge splits made by the angle repair, one per collapse"}
        count_rounds:
          type: integer
          minimum: 1
          description: "remesh rounds run: 1, or up to 6 when the repairs' added vertices took the count above its tolerance and the samples were drawn again with a lowered target"
        feature_edges: {type: integer, minimum: 0, description: "edges on creases, corners or boundaries"}
        manifold: {type: boolean, description: "every edge in at most two consistently oriented triangles, each vertex's faces one fan"}
        topology:
          type: object
          additionalProperties: false
          required: [input, output]
          properties:
            input: {$ref: "#/components/schemas/MeshTopology"}
            output: {$ref: "#/components/schemas/MeshTopology"}
        connect_ms: {type: number, minimum: 0, description: "labelling, dual, repairs (inside timings.sample_ms)"}
        improve_ms: {type: number, minimum: 0, description: "flips and smoothing (inside timings.sample_ms)"}
        measure_ms: {type: number, minimum: 0, description: "the Hausdorff measurement (inside timings.sample_ms)"}
        format: {$ref: "#/components/schemas/MeshFormat"}
        bytes: {type: integer, minimum: 0, description: size of the mesh in `format`}
    ErrorCode:
      type: string
      description: |
        | code | HTTP status | meaning |
        | --- | --- | --- |
        | `invalid_argument` | 400, 405 | bad parameter, malformed HTTP, a body where none is taken, wrong method |
        | `not_found` | 404 | no such route, job or spectrum |
        | `conflict` | 409 | the job's state does not allow the request |
        | `gone` | 410 | the result expired |
        | `length_required` | 411 | no length and not chunked |
        | `payload_too_large` | 413 | body over `--max-body` |
        | `unsupported` | 415, 422 | not a mesh format we read, or a `Content-Encoding` (415); a result `format` the `output` cannot take (422) |
        | `bad_input` | 422 | the mesh cannot be read or sampled |
        | `limit_exceeded` | 422 | over `--max-samples`, `--max-faces`, `--max-job-memory` or the Draco decode limits |
        | `queue_full` | 429, 503 | the job queue is full |
        | `tenant_limit` | 429 | the caller's tenant has `--tenant-max-active` jobs queued or running |
        | `idempotency_mismatch` | 422 | an `Idempotency-Key` reused with another body or options |
        | `draining` | 503 | shutting down |
        | `too_many_connections` | 503 | a new connection over `--max-connections` or `--max-connections-per-client`; with `Retry-After`, then closed |
        | `unavailable` | 503 | Redis (`--redis`) cannot be reached or refused the job |
        | `unauthorized` | 401 | a bearer token is required (`--auth-token-file`) and missing or unknown |
        | `internal` | 500 | a bug |
        | `cancelled` | job error | cancelled, or the server stopped before it ran |
        | `timeout` | 408, job error | headers later than `--header-timeout` or a body under `--min-body-rate` (then closed); a job that ran longer than `--job-timeout` (default 5 min) |
        | `attempts_exhausted` | job error | Redis mode: delivered more than `--max-attempts` times (default 3), no worker finished it |
      enum: [invalid_argument, unauthorized, not_found, conflict, gone, length_required, payload_too_large,
             unsupported, bad_input, limit_exceeded, queue_full, draining, too_many_connections,
             unavailable, internal, cancelled, timeout, attempts_exhausted, tenant_limit,
             idempotency_mismatch]
    Error:
      type: object
      additionalProperties: false
      required: [code, message]
      properties:
        code: {$ref: "#/components/schemas/ErrorCode"}
        message:
          type: string
          description: Names the parameter, field or limit involved and the bad value; valid UTF-8.
    ErrorBody:
      type: object
      additionalProperties: false
      required: [error]
      properties:
        error: {$ref: "#/components/schemas/Error"}
    SampleOptions:
      type: object
      description: The accepted options, every field filled in.
      additionalProperties: false
      required: [samples, seed, features, adaptive, exact, unfolded, fill, relax, spectrum, runs,
                 format, attributes, output, flip_sweeps, smoothing_iterations]
      properties:
        samples: {type: integer, minimum: 1, maximum: 10000000}
        seed: {type: integer, minimum: 0, maximum: 18446744073709551615}
        features: {type: boolean}
        adaptive: {type: boolean}
        exact: {type: boolean}
        unfolded: {type: boolean}
        fill: {type: boolean}
        relax: {type: integer, minimum: 0, maximum: 20}
        spectrum: {type: boolean}
        runs: {type: integer, minimum: 1, maximum: 64}
        format: {$ref: "#/components/schemas/OutputFormat"}
        output: {$ref: "#/components/schemas/OutputKind"}
        flip_sweeps: {type: integer, minimum: 0, maximum: 100}
        smoothing_iterations: {type: integer, minimum: 0, maximum: 50}
        attributes:
          type: string
          description: 'The `attributes` list in canonical form: "auto", "none", or items of face, uv, color, material in that order ("all" is all four).'
          example: uv,color
    JobTimings:
      type: object
      description: Wall times, milliseconds; zero while the phase has not happened.
      additionalProperties: false
      required: [queued_ms, running_ms, decode_ms, sample_ms, attributes_ms, spectrum_ms, encode_ms]
      properties:
        queued_ms: {type: number, minimum: 0}
        running_ms: {type: number, minimum: 0}
        decode_ms: {type: number, minimum: 0}
        sample_ms: {type: number, minimum: 0, description: "sample(), or with output=mesh the whole remesh"}
        attributes_ms: {type: number, minimum: 0, description: "the attribute stage (UVs, colours, materials)"}
        spectrum_ms: {type: number, minimum: 0}
        encode_ms: {type: number, minimum: 0}
    ResultSummary:
      type: object
      additionalProperties: false
      required: [count, requested, per_class, input_vertices, input_faces, input_format,
                 surface_area, min_radius, radius_scale, passes, subdivision_levels,
                 subdivision_budget_limited, sub_vertices, truncated, rho, has_spectrum,
                 points_format, points_bytes, attributes, texture_lookups, warnings, output,
                 mesh]
      properties:
        count: {type: integer, minimum: 0, description: "points produced (with output=mesh: the mesh's vertices)"}
        requested: {type: integer, minimum: 0}
        per_class:
          type: object
          additionalProperties: false
          required: [smooth, sharp, corner]
          properties:
            smooth: {type: integer, minimum: 0}
            sharp: {type: integer, minimum: 0}
            corner: {type: integer, minimum: 0}
        input_vertices: {type: integer, minimum: 0}
        input_faces: {type: integer, minimum: 0}
        input_format: {type: string, description: 'sniffed format ("glb", "obj", ...)'}
        surface_area: {type: number, minimum: 0}
        min_radius: {type: number, minimum: 0, description: "R_min of eq. 3, mesh units"}
        radius_scale: {type: number, description: factor the count control applied to the radius}
        passes: {type: integer, minimum: 0}
        subdivision_levels: {type: integer, minimum: 0}
        subdivision_budget_limited: {type: boolean}
        sub_vertices: {type: integer, minimum: 0}
        truncated: {type: boolean, description: first N of a larger maximal set (exact mode)}
        rho: {type: [number, "null"], description: "d_min/d_max; null without a spectrum"}
        has_spectrum: {type: boolean}
        points_format: {$ref: "#/components/schemas/PointFormat"}
        points_bytes: {type: integer, minimum: 0, description: "size of the points in points_format; 0 for an output=mesh job (its vertices are encoded when asked)"}
        attributes:
          type: array
          description: What the points carry besides position, normal, class and radius (what `attributes` asked, or under `auto` what the input has).
          items: {type: string, enum: [face, uv, color, material]}
          example: [face, uv, color, material]
        texture_lookups: {type: integer, minimum: 0, description: points whose colour read a texture}
        warnings:
          type: array
          description: Fallbacks taken while reading the input or transferring its attributes, each naming what it concerns (at most 32; the last says how many more).
          items: {type: string}
          example: ["image 0 'truck.png' did not decode (not a PNG or JPEG); material 2 uses its factor only"]
        output: {$ref: "#/components/schemas/OutputKind"}
        mesh:
          description: The remesh report with `output=mesh`; null for points.
          oneOf:
            - {$ref: "#/components/schemas/MeshSummary"}
            - {type: "null"}
    JobStatus:
      type: object
      additionalProperties: false
      required: [id, state, stage, progress, options, timings, result, error]
      properties:
        id: {type: string, pattern: "^[0-9a-f]{32}$"}
        state:
          type: string
          enum: [queued, running, succeeded, failed, cancelled]
        stage:
          type: string
          enum: [queued, decode, check, refine, classify, throw, fill, relax, remesh, attributes, spectrum, encode, done, running]
        progress: {type: number, minimum: 0, maximum: 1, description: never decreasing; 1 when succeeded}
        options: {$ref: "#/components/schemas/SampleOptions"}
        timings: {$ref: "#/components/schemas/JobTimings"}
        result:
          description: When succeeded, the result summary; else null.
          oneOf:
            - $ref: "#/components/schemas/ResultSummary"
            - type: "null"
        error:
          description: When failed or cancelled, why; else null.
          oneOf:
            - $ref: "#/components/schemas/Error"
            - type: "null"
    JobList:
      type: object
      additionalProperties: false
      required: [jobs, next]
      properties:
        jobs:
          type: array
          description: Status documents, newest first.
          items: {$ref: "#/components/schemas/JobStatus"}
        next:
          description: Cursor of the next page (`?cursor=`), opaque; null on the last page.
          type: [string, "null"]
    NullableNumber:
      type: [number, "null"]
    Curve:
      type: array
      description: One value per radial bin (`frequencies`); null where not finite.
      items: {$ref: "#/components/schemas/NullableNumber"}
    SpectrumRun:
      type: object
      description: Figures and curves of one run, or of the average; lengths in d_max unless said.
      additionalProperties: false
      required: [point_count, d_max, min_distance, rho, mean_nn_distance, low_frequency_energy,
                 peak_frequency, peak_height, anisotropy_mean_db, coverage_ratio, isolated_points,
                 raps, anisotropy]
      properties:
        point_count: {type: integer, minimum: 0}
        d_max: {$ref: "#/components/schemas/NullableNumber", description: mesh units}
        min_distance: {$ref: "#/components/schemas/NullableNumber", description: "geodesic d_min, mesh units"}
        rho: {$ref: "#/components/schemas/NullableNumber", description: d_min / d_max}
        mean_nn_distance: {$ref: "#/components/schemas/NullableNumber"}
        low_frequency_energy: {$ref: "#/components/schemas/NullableNumber", description: "mean RAPS at low frequencies (white noise: 1)"}
        peak_frequency: {$ref: "#/components/schemas/NullableNumber", description: 1/d_max}
        peak_height: {$ref: "#/components/schemas/NullableNumber"}
        anisotropy_mean_db: {$ref: "#/components/schemas/NullableNumber", description: dB}
        coverage_ratio: {$ref: "#/components/schemas/NullableNumber", description: largest distance to the nearest point over d_min}
        isolated_points: {type: integer, minimum: 0}
        raps: {$ref: "#/components/schemas/Curve"}
        anisotropy: {$ref: "#/components/schemas/Curve"}
        power: {$ref: "#/components/schemas/Curve", description: "grid_size^2 values, row-major (only from `bluedart analyze --power`)"}
    Spectrum:
      type: object
      additionalProperties: false
      required: [grid_size, max_frequency, frequency_unit, frequencies, average, runs, report]
      properties:
        grid_size: {type: integer, minimum: 0, maximum: 4097}
        max_frequency: {type: number, minimum: 0}
        frequency_unit: {type: string, const: 1/d_max}
        frequencies: {$ref: "#/components/schemas/Curve"}
        average: {$ref: "#/components/schemas/SpectrumRun"}
        runs:
          type: array
          items: {$ref: "#/components/schemas/SpectrumRun"}
        report:
          type: object
          additionalProperties: false
          required: [surface_area, subdivision_levels, subdivision_budget_limited, sub_vertices,
                     sub_faces, components, max_surface_distance, setup_ms, analysis_ms]
          properties:
            surface_area: {type: number, minimum: 0}
            subdivision_levels: {type: integer, minimum: 0}
            subdivision_budget_limited: {type: boolean}
            sub_vertices: {type: integer, minimum: 0}
            sub_faces: {type: integer, minimum: 0}
            components: {type: integer, minimum: 0}
            max_surface_distance: {type: number, minimum: 0}
            setup_ms: {type: number, minimum: 0}
            analysis_ms: {type: number, minimum: 0}
    Health:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status: {type: string, const: ok}
    Ready:
      type: object
      additionalProperties: false
      required: [status]
      properties:
        status: {type: string, const: ready}
