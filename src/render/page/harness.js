// The harness of a tpps page: draws a solid compiled by tpps with WebGPU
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

  // The camera of an orbit seen on a canvas of this size: `OrbitAxes::
  // direction`, `Frame::looking` and `CameraUniform::with_frame`. A canvas
  // narrower than the one the solid was framed for moves the eye back so
  // the solid still fits across.
  function uniform(solid, view, width, height) {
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
    const toWorld = ([r, u, b]) => normalize(sub(add(scale(right, r), scale(up, u)), scale(forward, b)));
    const look = solid.look;
    const key = look.light ?? toWorld(look.keyLight);
    const fill = toWorld(look.fillLight);
    const section = view.section;
    const bytes = new ArrayBuffer(solid.uniform.bytes);
    const floats = new Float32Array(bytes);
    const words = new Uint32Array(bytes);
    const put = (field, values, array = floats) => array.set(values, solid.uniform.offsets[field] / 4);
    put("eye", [...eye, o.focal]);
    put("right", [...right, width]);
    put("up", [...up, height]);
    put("forward", [...forward, look.ambient]);
    put("color", [...look.color, 1]);
    put("background", [...look.background, 1]);
    put("section", section ? [...section.normal, section.offset] : [0, 0, 0, 0]);
    put("mode", [view.shade, look.samples, section ? 1 : 0, look.heatMax], words);
    put("key_light", [...key, 0]);
    put("fill_light", [...fill, 0]);
    return bytes;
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
    let pipeline;
    try {
      pipeline = await device.createRenderPipelineAsync({
        label: solid.name,
        layout: "auto",
        vertex: { module, entryPoint: "vs_main" },
        fragment: { module, entryPoint: "fs_main", targets: [{ format }] },
        primitive: { topology: "triangle-list" },
      });
    } catch (e) {
      fail("this browser's WebGPU cannot build the pipeline: " + e.message);
      return;
    }
    if (ticket !== latest) {
      return;
    }
    const buffer = device.createBuffer({
      label: "tpps camera",
      size: solid.uniform.bytes,
      usage: GPUBufferUsage.UNIFORM | GPUBufferUsage.COPY_DST,
    });
    const bindGroup = device.createBindGroup({
      layout: pipeline.getBindGroupLayout(0),
      entries: [{ binding: 0, resource: { buffer } }],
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
      shown.buffer.destroy();
    }
    loads += 1;
    shown = { solid, pipeline, bindGroup, buffer, view, load: loads, reported: false };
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
    device.queue.writeBuffer(drawn.buffer, 0, uniform(drawn.solid, drawn.view, width, height));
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
    const pass = encoder.beginRenderPass({
      colorAttachments: [
        { view: texture.createView(), loadOp: "clear", clearValue: [0, 0, 0, 1], storeOp: "store" },
      ],
    });
    pass.setPipeline(drawn.pipeline);
    pass.setBindGroup(0, drawn.bindGroup);
    pass.draw(3);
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
