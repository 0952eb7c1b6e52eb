// The harness of a tpps page: draws a solid compiled by tpps with WebGPU
// (or a scene's solids, each a draw of its shape's `fs_embed` into one
// pass with a depth attachment, as `render::scene` draws them natively)
// and lets the reader turn it as `tpps view` does. What it draws comes from
// the JSON block `tpps-solid` (written by src/render/page/mod.rs, which
// says what each field is); a page that `tpps serve` serves takes each new
// solid, or the diagnostics of a broken save, from the event stream named
// in `tpps-live`.
"use strict";
(() => {
  const canvas = document.getElementById("canvas");
  const message = document.getElementById("message");
  const nameText = document.getElementById("name");
  const stateText = document.getElementById("state");
  const controlsText = document.getElementById("controls");
  // With ?readback the page draws into a texture of its own, the canvas's
  // size, instead of the canvas, and reports the pixels of each solid's
  // first frame (for tests: a headless browser may have no way to show a
  // WebGPU canvas).
  const readback = new URLSearchParams(location.search).has("readback");

  // Console lines for whoever drives the page (the tests read them).
  const report = (line) => console.log("tpps: " + line);
  const show = (text) => {
    message.textContent = text;
    message.classList.add("shown");
  };
  const fail = (text) => {
    show(text);
    console.error("tpps: error: " + text);
  };

  // Vectors as arrays of three numbers, computed as glam computes them in
  // `render::camera`, so the first frame is `tpps render`'s camera.
  const add = (a, b) => a.map((x, i) => x + b[i]);
  const sub = (a, b) => a.map((x, i) => x - b[i]);
  const scale = (a, s) => a.map((x) => x * s);
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [
    a[1] * b[2] - a[2] * b[1],
    a[2] * b[0] - a[0] * b[2],
    a[0] * b[1] - a[1] * b[0],
  ];
  const length = (a) => Math.sqrt(dot(a, a));
  const normalize = (a) => scale(a, 1 / length(a));
  const radians = (degrees) => (degrees * Math.PI) / 180;
  const clamp = (x, lo, hi) => Math.min(Math.max(x, lo), hi);

  // 4×4 matrices as 16 numbers, column after column (glam's order).
  const multiply = (a, b) => {
    const out = new Array(16).fill(0);
    for (let c = 0; c < 4; c++) {
      for (let r = 0; r < 4; r++) {
        for (let k = 0; k < 4; k++) {
          out[4 * c + r] += a[4 * k + r] * b[4 * c + k];
        }
      }
    }
    return out;
  };
  const apply = (m, [x, y, z], w = 1) => [0, 1, 2, 3].map((r) => m[r] * x + m[4 + r] * y + m[8 + r] * z + m[12 + r] * w);
  // The inverse by cofactors.
  function inverse(m) {
    const inv = new Array(16);
    const at = (c, r) => m[4 * c + r];
    for (let c = 0; c < 4; c++) {
      for (let r = 0; r < 4; r++) {
        // The minor without column r and row c, signed: the adjugate's entry.
        const cols = [0, 1, 2, 3].filter((k) => k !== r);
        const rows = [0, 1, 2, 3].filter((k) => k !== c);
        const e = (i, j) => at(cols[i], rows[j]);
        const minor =
          e(0, 0) * (e(1, 1) * e(2, 2) - e(2, 1) * e(1, 2)) -
          e(1, 0) * (e(0, 1) * e(2, 2) - e(2, 1) * e(0, 2)) +
          e(2, 0) * (e(0, 1) * e(1, 2) - e(1, 1) * e(0, 2));
        inv[4 * c + r] = ((r + c) % 2 === 0 ? 1 : -1) * minor;
      }
    }
    const det = m[0] * inv[0] + m[4] * inv[1] + m[8] * inv[2] + m[12] * inv[3];
    return inv.map((x) => x / det);
  }

  // The camera of an orbit seen on a canvas of this size: `OrbitAxes::
  // direction` and `Frame::looking`. A canvas narrower than the one the
  // solid was framed for moves the eye back so the solid still fits
  // across.
  function cameraOf(solid, view, width, height) {
    const o = solid.orbit;
    const t = radians(view.theta);
    const p = radians(view.phi);
    const back = add(
      scale(add(scale(o.front, Math.cos(t)), scale(o.side, Math.sin(t))), Math.sin(p)),
      scale(o.up, Math.cos(p)),
    );
    const distance = view.distance * Math.max(1, o.aspect / (width / height));
    const eye = add(view.target, scale(back, distance));
    const forward = normalize(sub(view.target, eye));
    let right = cross(forward, o.up);
    if (length(right) < 1e-12) {
      right = o.side;
    }
    right = normalize(right);
    const up = cross(right, forward);
    return { eye, right, up, forward, focal: o.focal, width, height };
  }

  // The camera uniform (`CameraUniform::with_frame`) of `cam`, drawn as
  // `look` says (the colour, the shading, the section: the view's for one
  // solid, a scene's solid's own).
  function uniform(solid, cam, look) {
    const { eye, right, up, forward, width, height } = cam;
    const toWorld = ([r, u, b]) => normalize(sub(add(scale(right, r), scale(up, u)), scale(forward, b)));
    const key = solid.look.light ?? toWorld(solid.look.keyLight);
    const fill = toWorld(solid.look.fillLight);
    const section = look.section;
    const bytes = new ArrayBuffer(solid.uniform.bytes);
    const floats = new Float32Array(bytes);
    const words = new Uint32Array(bytes);
    const put = (field, values, array = floats) => array.set(values, solid.uniform.offsets[field] / 4);
    put("eye", [...eye, cam.focal]);
    put("right", [...right, width]);
    put("up", [...up, height]);
    put("forward", [...forward, solid.look.ambient]);
    put("color", [...look.color, 1]);
    put("background", [...solid.look.background, 1]);
    put("section", section ? [...section.normal, section.offset] : [0, 0, 0, 0]);
    put("mode", [look.shade, solid.look.samples, section ? 1 : 0, solid.look.heatMax], words);
    put("key_light", [...key, 0]);
    put("fill_light", [...fill, 0]);
    return bytes;
  }

  // One frame of a scene's solids (`render::scene`'s `GpuScene::record`):
  // the depth range around every solid's bounds, and for each solid its
  // uniforms (the section pulled back into its shape's coordinates, its
  // colour, `solid_options`' look in the faces shading) and the pixels its
  // bounds may cover.
  function sceneDraws(solid, view, cam) {
    const scene = solid.scene;
    const corners = (placed) =>
      [0, 1, 2, 3, 4, 5, 6, 7].map((i) => {
        const [lo, hi] = placed.cube;
        const corner = [i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]];
        return apply(placed.placement, corner).slice(0, 3);
      });
    let [nearest, farthest] = [Infinity, 0];
    for (const placed of scene.solids) {
      for (const c of corners(placed)) {
        const along = dot(sub(c, cam.eye), cam.forward);
        nearest = Math.min(nearest, along);
        farthest = Math.max(farthest, along);
      }
    }
    const far = Math.max(farthest * 1.01, 1e-6);
    const near = clamp(nearest, far * scene.nearestNear, far * 0.5) * 0.99;
    // `EmbeddedView::of`: the eye's frame, and wgpu's perspective.
    const toWorld = [...cam.right, 0, ...cam.up, 0, ...scale(cam.forward, -1), 0, ...cam.eye, 1];
    const h = 2 * cam.focal;
    const r = far / (near - far);
    const projection = [h / (cam.width / cam.height), 0, 0, 0, 0, h, 0, 0, 0, 0, r, -1, 0, 0, r * near, 0];
    const worldClip = multiply(projection, inverse(toWorld));
    return scene.solids.map((placed) => {
      const p = placed.placement;
      let section = view.section;
      if (section) {
        // n · (L x + d) <= c is (Lᵀ n) · x <= c − n · d.
        const n = [0, 4, 8].map((c) => dot(p.slice(c, c + 3), section.normal));
        const len = length(n);
        section = { normal: scale(n, 1 / len), offset: (section.offset - dot(section.normal, p.slice(12, 15))) / len };
      }
      const faces = view.shade === scene.faces;
      const look = {
        shade: faces ? scene.lambert : view.shade,
        color: faces ? placed.faceColor : (placed.color ?? solid.look.color),
        section,
      };
      const clip = multiply(worldClip, p);
      const bytes = new ArrayBuffer(scene.embedding.bytes);
      const floats = new Float32Array(bytes);
      const put = (field, values) => floats.set(values, scene.embedding.offsets[field] / 4);
      put("clip", clip);
      put("unclip", inverse(clip));
      put("viewport", [0, 0, cam.width, cam.height]);
      put("placement", p);
      put("normals", placed.normals);
      // The pixels its bounds may cover, a pixel of margin; all where a
      // corner lies behind the eye.
      let box = [0, 0, cam.width, cam.height];
      const projected = corners(placed).map((c) => apply(worldClip, c));
      if (projected.every((c) => c[3] > 0)) {
        const xs = projected.map((c) => ((c[0] / c[3] + 1) / 2) * cam.width);
        const ys = projected.map((c) => ((1 - c[1] / c[3]) / 2) * cam.height);
        const x0 = clamp(Math.floor(Math.min(...xs)) - 1, 0, cam.width);
        const y0 = clamp(Math.floor(Math.min(...ys)) - 1, 0, cam.height);
        const x1 = clamp(Math.ceil(Math.max(...xs)) + 1, 0, cam.width);
        const y1 = clamp(Math.ceil(Math.max(...ys)) + 1, 0, cam.height);
        box = [x0, y0, x1 - x0, y1 - y0];
      }
      return { camera: uniform(solid, cam, look), embedding: bytes, box };
    });
  }

  // The view a solid starts from: its orbit, its shading, its section.
  const firstView = (solid) => ({
    theta: solid.orbit.theta,
    phi: solid.orbit.phi,
    target: solid.orbit.target,
    distance: solid.orbit.distance,
    shade: solid.shade,
    section: solid.section && { normal: solid.section.normal, offset: solid.section.offset },
  });

  let gpu = null; // { device, context (none with readback), format, texture (with readback) }
  let shown = null; // the solid drawn: { solid, pipeline, bindGroup, buffer, view, load, reported }
  let loads = 0;
  // The latest solid or diagnostics asked for: a load that an event newer
  // than its own overtook while it compiled gives up.
  let latest = 0;
  let pending = false;
  let drawing = false;
  let again = false;

  function describe() {
    if (!shown) {
      return;
    }
    const { solid, view } = shown;
    nameText.textContent = solid.name;
    const shade = solid.shades.find(([, mode]) => mode === view.shade);
    const cut = view.section ? ` · section at ${view.section.offset.toFixed(4)}` : "";
    stateText.textContent = `· ${shade ? shade[0] : "shading " + view.shade}${cut}`;
    controlsText.textContent =
      "drag: orbit · wheel or pinch: zoom · S: shading" +
      (view.section ? " · [ ]: move the section" : "") +
      " · R: reset view";
  }

  async function load(solid) {
    const ticket = ++latest;
    const { device, format } = gpu;
    // The compilation info says what is wrong; the scope keeps the same
    // error from arriving a second time, less clearly.
    device.pushErrorScope("validation");
    const module = device.createShaderModule({ label: solid.name, code: solid.wgsl });
    const info = await module.getCompilationInfo();
    await device.popErrorScope();
    if (ticket !== latest) {
      return;
    }
    const errors = info.messages.filter((m) => m.type === "error");
    if (errors.length > 0) {
      const lines = errors.map((m) => `line ${m.lineNum}:${m.linePos}: ${m.message}`);
      fail("this browser's WebGPU rejects the shader:\n" + lines.join("\n"));
      return;
    }
    // One solid: the full-screen pipeline. A scene: a pipeline for each
    // shape's `fs_embed`, tested against a depth attachment.
    const entries = solid.scene ? [...new Set(solid.scene.solids.map((s) => s.entry))] : ["fs_main"];
    const pipelines = new Map();
    try {
      for (const entry of entries) {
        const pipeline = await device.createRenderPipelineAsync({
          label: `${solid.name} ${entry}`,
          layout: "auto",
          vertex: { module, entryPoint: "vs_main" },
          fragment: { module, entryPoint: entry, targets: [{ format }] },
          primitive: { topology: "triangle-list" },
          depthStencil: solid.scene && { format: "depth32float", depthWriteEnabled: true, depthCompare: "less" },
        });
        pipelines.set(entry, pipeline);
      }
    } catch (e) {
      fail("this browser's WebGPU cannot build the pipeline: " + e.message);
      return;
    }
    if (ticket !== latest) {
      return;
    }
    const buffer = (label, size) =>
      device.createBuffer({ label, size, usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST });
    // The enclosure trees the search reads, for the pipelines that read
    // them (a pipeline laid out from its shader has the binding only then).
    let trees = null;
    if (solid.tree.entries.length > 0) {
      const bytes = Uint8Array.from(atob(solid.tree.bytes), (c) => c.charCodeAt(0));
      trees = device.createBuffer({ label: "tpps enclosure trees", size: bytes.length, usage: GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_DST });
      device.queue.writeBuffer(trees, 0, bytes);
    }
    // Each draw: its pipeline, its uniforms and their bind group.
    const draws = (solid.scene ? solid.scene.solids : [{ entry: "fs_main" }]).map((placed) => {
      const pipeline = pipelines.get(placed.entry);
      const camera = buffer("tpps camera", solid.uniform.bytes);
      const resources = [{ binding: 0, resource: { buffer: camera } }];
      let embedding = null;
      if (solid.scene) {
        embedding = buffer("tpps embedding", solid.scene.embedding.bytes);
        resources.push({ binding: 1, resource: { buffer: embedding } });
      }
      if (solid.tree.entries.includes(placed.entry)) {
        resources.push({ binding: 2, resource: { buffer: trees } });
      }
      const bindGroup = device.createBindGroup({ layout: pipeline.getBindGroupLayout(0), entries: resources });
      return { pipeline, camera, embedding, bindGroup };
    });
    let view = firstView(solid);
    if (shown) {
      // A new save of the same solid keeps the reader's view; one that
      // grew, shrank or moved by a tenth of its size is framed again from
      // the same direction (as the native viewer does).
      const [a, b] = [shown.solid.bounds, solid.bounds];
      const moved = length(sub(a.center, b.center)) + Math.abs(a.radius - b.radius);
      const kept = moved > 0.1 * Math.max(a.radius, b.radius) ? { target: view.target, distance: view.distance } : {};
      view = { ...shown.view, ...kept, section: view.section && (shown.view.section ?? view.section) };
      for (const d of shown.draws) {
        d.camera.destroy();
        d.embedding?.destroy();
      }
    }
    loads += 1;
    shown = { solid, draws, view, load: loads, reported: false };
    message.classList.remove("shown");
    describe();
    redraw();
  }

  function redraw() {
    if (!pending) {
      pending = true;
      requestAnimationFrame(draw);
    }
  }

  // Draws one frame; a frame asked for while one is in flight follows it
  // (a slow GPU never gets a queue of frames).
  async function draw() {
    pending = false;
    if (drawing) {
      again = true;
      return;
    }
    if (!shown) {
      return;
    }
    drawing = true;
    try {
      await drawFrame(shown);
    } catch (e) {
      fail(String((e && e.message) || e));
    }
    drawing = false;
    if (again) {
      again = false;
      redraw();
    }
  }

  async function drawFrame(drawn) {
    const { device, context, format } = gpu;
    const ratio = window.devicePixelRatio || 1;
    const largest = device.limits.maxTextureDimension2D;
    const width = clamp(Math.round(canvas.clientWidth * ratio), 1, largest);
    const height = clamp(Math.round(canvas.clientHeight * ratio), 1, largest);
    if (canvas.width !== width || canvas.height !== height) {
      canvas.width = width;
      canvas.height = height;
    }
    const { solid, view } = drawn;
    const cam = cameraOf(solid, view, width, height);
    let boxes = null;
    if (solid.scene) {
      const frame = sceneDraws(solid, view, cam);
      frame.forEach((f, i) => {
        device.queue.writeBuffer(drawn.draws[i].camera, 0, f.camera);
        device.queue.writeBuffer(drawn.draws[i].embedding, 0, f.embedding);
      });
      boxes = frame.map((f) => f.box);
    } else {
      const look = { shade: view.shade, color: solid.look.color, section: view.section };
      device.queue.writeBuffer(drawn.draws[0].camera, 0, uniform(solid, cam, look));
    }
    let texture;
    if (context) {
      texture = context.getCurrentTexture();
    } else {
      if (!gpu.texture || gpu.texture.width !== width || gpu.texture.height !== height) {
        gpu.texture?.destroy();
        gpu.texture = device.createTexture({
          label: "tpps readback",
          size: [width, height],
          format,
          usage: GPUTextureUsage.RENDER_ATTACHMENT | GPUTextureUsage.COPY_SRC,
        });
      }
      texture = gpu.texture;
    }
    const encoder = device.createCommandEncoder();
    let clearValue = [0, 0, 0, 1];
    let depthStencilAttachment;
    if (solid.scene) {
      // What a pixel no solid covers shows: a miss in this shading.
      const miss = solid.scene.misses.find(([mode]) => mode === view.shade);
      clearValue = [...(miss ? miss[1] : solid.look.background), 1];
      if (!gpu.depth || gpu.depth.width !== width || gpu.depth.height !== height) {
        gpu.depth?.destroy();
        gpu.depth = device.createTexture({
          label: "tpps depth",
          size: [width, height],
          format: "depth32float",
          usage: GPUTextureUsage.RENDER_ATTACHMENT,
        });
      }
      depthStencilAttachment = {
        view: gpu.depth.createView(),
        depthClearValue: 1,
        depthLoadOp: "clear",
        depthStoreOp: "store",
      };
    }
    const pass = encoder.beginRenderPass({
      colorAttachments: [{ view: texture.createView(), loadOp: "clear", clearValue, storeOp: "store" }],
      depthStencilAttachment,
    });
    drawn.draws.forEach((d, i) => {
      if (boxes) {
        const [x, y, w, h] = boxes[i];
        if (w <= 0 || h <= 0) {
          return;
        }
        pass.setScissorRect(x, y, w, h);
      }
      pass.setPipeline(d.pipeline);
      pass.setBindGroup(0, d.bindGroup);
      pass.draw(3);
    });
    pass.end();
    const first = !drawn.reported;
    drawn.reported = true;
    const bytesPerRow = Math.ceil((4 * width) / 256) * 256;
    let copy = null;
    if (first && readback) {
      copy = device.createBuffer({
        size: bytesPerRow * height,
        usage: GPUBufferUsage.COPY_DST | GPUBufferUsage.MAP_READ,
      });
      encoder.copyTextureToBuffer({ texture }, { buffer: copy, bytesPerRow }, [width, height]);
    }
    device.queue.submit([encoder.finish()]);
    await device.queue.onSubmittedWorkDone();
    if (!first) {
      return;
    }
    report(`frame ${drawn.load} ${width}x${height} ${drawn.solid.name}`);
    if (copy) {
      await copy.mapAsync(GPUMapMode.READ);
      const rows = new Uint8Array(copy.getMappedRange());
      const pixels = new Uint8Array(4 * width * height);
      const bgra = format.startsWith("bgra");
      for (let y = 0; y < height; y++) {
        for (let x = 0; x < width; x++) {
          const from = y * bytesPerRow + 4 * x;
          const to = 4 * (y * width + x);
          pixels[to] = rows[from + (bgra ? 2 : 0)];
          pixels[to + 1] = rows[from + 1];
          pixels[to + 2] = rows[from + (bgra ? 0 : 2)];
          pixels[to + 3] = rows[from + 3];
        }
      }
      copy.destroy();
      let text = "";
      for (let i = 0; i < pixels.length; i += 0x8000) {
        text += String.fromCharCode.apply(null, pixels.subarray(i, i + 0x8000));
      }
      report(`pixels ${width} ${height} ${btoa(text)}`);
    }
  }

  function listen() {
    const pointers = new Map();
    canvas.addEventListener("pointerdown", (e) => {
      canvas.setPointerCapture(e.pointerId);
      pointers.set(e.pointerId, [e.clientX, e.clientY]);
    });
    const lift = (e) => pointers.delete(e.pointerId);
    canvas.addEventListener("pointerup", lift);
    canvas.addEventListener("pointercancel", lift);
    canvas.addEventListener("lostpointercapture", lift);
    canvas.addEventListener("pointermove", (e) => {
      // A mouse whose release went elsewhere no longer drags.
      if (e.pointerType === "mouse" && e.buttons === 0) {
        lift(e);
      }
      if (!shown || !pointers.has(e.pointerId)) {
        return;
      }
      const before = [...pointers.values()];
      const [x, y] = pointers.get(e.pointerId);
      pointers.set(e.pointerId, [e.clientX, e.clientY]);
      const { view, solid } = shown;
      const controls = solid.controls;
      const ratio = window.devicePixelRatio || 1;
      if (pointers.size === 1) {
        view.theta -= controls.degreesPerPixel * ratio * (e.clientX - x);
        const [lo, hi] = controls.phiRange;
        view.phi = clamp(view.phi - controls.degreesPerPixel * ratio * (e.clientY - y), lo, hi);
      } else if (pointers.size === 2) {
        const spread = ([a, b]) => Math.hypot(a[0] - b[0], a[1] - b[1]);
        const now = spread([...pointers.values()]);
        if (now > 0 && spread(before) > 0) {
          view.distance *= spread(before) / now;
        }
      }
      redraw();
    });
    canvas.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        if (!shown) {
          return;
        }
        const controls = shown.solid.controls;
        // A notch is a step, as in the native viewer: browsers that count
        // lines count three a notch.
        const steps =
          e.deltaMode === WheelEvent.DOM_DELTA_PIXEL ? -e.deltaY / controls.wheelPixelsPerStep : -e.deltaY / 3;
        shown.view.distance *= Math.pow(controls.zoomPerStep, steps);
        redraw();
      },
      { passive: false },
    );
    window.addEventListener("keydown", (e) => {
      if (!shown || e.ctrlKey || e.metaKey || e.altKey) {
        return;
      }
      const { view, solid } = shown;
      switch (e.key.toLowerCase()) {
        case "s": {
          const modes = solid.shades.map(([, mode]) => mode);
          view.shade = modes[(modes.indexOf(view.shade) + 1) % modes.length];
          break;
        }
        case "[":
        case "]":
          if (!view.section) {
            return;
          }
          view.section.offset += (e.key === "]" ? 1 : -1) * solid.controls.sectionStep;
          break;
        case "r":
          shown.view = { ...firstView(solid), shade: view.shade };
          break;
        default:
          return;
      }
      describe();
      redraw();
    });
    window.addEventListener("resize", redraw);
  }

  // `tpps serve`: each save brings a solid, or the diagnostics to show
  // over the last good one.
  function follow(address) {
    const events = new EventSource(address);
    events.addEventListener("solid", (e) => load(JSON.parse(e.data)).catch((x) => fail(String(x))));
    events.addEventListener("diagnostics", (e) => {
      latest += 1;
      // The terminal's text, its colours as spans (escaped by tpps).
      const { text, html } = JSON.parse(e.data);
      message.innerHTML = html;
      message.classList.add("shown");
      report("diagnostics " + text.split("\n")[0]);
    });
  }

  async function start() {
    if (!("gpu" in navigator)) {
      fail(
        "This page draws its solid with WebGPU, which this browser does not have or has turned off.\n" +
          "Open it in a browser with WebGPU (a recent Chrome, Edge, Firefox or Safari), or draw the solid with `tpps render`.",
      );
      return;
    }
    const adapter = await navigator.gpu.requestAdapter();
    if (!adapter) {
      fail("This browser has WebGPU but gives this page no GPU adapter (it may be turned off for this GPU).");
      return;
    }
    const device = await adapter.requestDevice();
    device.addEventListener("uncapturederror", (e) => fail("WebGPU: " + e.error.message));
    device.lost.then((info) => {
      // "destroyed": the page is closing.
      if (info.reason !== "destroyed") {
        fail("the GPU device was lost: " + info.message);
      }
    });
    if (readback) {
      // The native renderer's format: unorm, the shader applies gamma.
      gpu = { device, context: null, format: "rgba8unorm", texture: null };
    } else {
      const context = canvas.getContext("webgpu");
      const format = navigator.gpu.getPreferredCanvasFormat();
      context.configure({ device, format, alphaMode: "opaque" });
      gpu = { device, context, format };
    }
    listen();
    const solid = JSON.parse(document.getElementById("tpps-solid").textContent);
    if (solid) {
      await load(solid);
    }
    const live = JSON.parse(document.getElementById("tpps-live").textContent);
    if (live) {
      follow(live);
    }
  }

  start().catch((e) => fail(String((e && e.message) || e)));
})();
