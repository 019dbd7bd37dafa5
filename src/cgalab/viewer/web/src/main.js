// cgalab view: the editor, the 3D view and the output pane of CLUCalc (thesis sec. 2.13.1, Fig. 2.5).
// The server runs the script (POST /api/run); this page edits it, draws its scene and prints its output, shows
// the script's tools (Slider, CheckBox, Button, Choice, Input, InputText: cgalab.clu.widgets) as controls and
// sends CLUCalc's events (cgalab.clu.events): ExecMode EM_CHANGE on an edit, EM_ANIMATE with Time and dTime per
// animation frame while the script sets _DoAnimate, EM_TOOL with ToolName when a tool changes, EM_KEYDOWN and
// EM_KEYUP with the key as ToolName (keys pressed over the view), EM_USER when a drag moves a free variable. The
// page names a session, so the server keeps the script's variables from one run to the next as CLUCalc does.
import * as THREE from "three";
import { EditorView, basicSetup } from "codemirror";
import { lintGutter, setDiagnostics } from "@codemirror/lint";
import { oneDark } from "@codemirror/theme-one-dark";
import GUI from "lil-gui";
import { client } from "./api.js";
import { cluscript } from "./language.js";
import { build, shared, KINDS } from "./draw.js";
import { createStage } from "./stage.js";
import { EM, createEvents } from "./events.js";
import { MOUSE_USE, mouseDragged, mouseValues } from "./mouse.js";
import { createTools } from "./tools.js";
import { kernelScene, loadKernel } from "./kernel.js";
import { instance } from "./instance.js";
import { labelElements } from "./labels.js";

const TOKEN = document.querySelector('meta[name="cgalab-token"]').content;

const hook = (window.cgalab = {
  ready: false, scene: [], prints: [], error: null, runs: 0, frames: 0, time: 0, animate: false, continuous: false,
  latencies: [], inputs: {}, compiled: false, localRuns: 0, tools: {}, widgets: [], events: [], drawn: 0, kinds: [],
});

hook.EM = EM;
// this page's session: the server keeps the script's variables between its runs (cgalab.viewer.sessions)
const SESSION = Array.from(crypto.getRandomValues(new Uint8Array(12)), (b) => b.toString(16).padStart(2, "0")).join("");

const api = client(TOKEN);

// ------------------------------------------------------------------------------------------------ 3D view
const view = document.getElementById("view");
const labels = document.getElementById("labels");
const stage = createStage(view, { antialias: false });
const { renderer, world, camera, controls } = stage;
let objects = new THREE.Group();
world.add(objects);
let anchors = [];
let texts = [];  // the text entries' labels: {text, at, align, scale, color, overlay}
// what is drawn in screen coordinates (StartOverlay ... EndOverlay): 0 .. 100, y down, over the view
const overlay = new THREE.Scene();
overlay.add(new THREE.AmbientLight(0xffffff, 1.5));
const overlayCamera = new THREE.OrthographicCamera(0, 100, 0, 100, -100, 100);
let overlaid = new THREE.Group();
overlay.add(overlaid);

function fitAll() {
  // lines, planes and directions are drawn as large as the view: frame the finite objects where there are any
  const box = new THREE.Box3();
  const finite = objects.children.filter((g) => !g.userData.unbounded);
  for (const group of finite.length ? finite : objects.children) box.expandByObject(group);
  stage.frame(box, 1.4, { keepDirection: true, least: 1 });
}

function resize() {
  stage.resize(view.clientWidth, view.clientHeight);
  redraw();
}
new ResizeObserver(resize).observe(view);

const project = (x, y, z) => stage.project(new THREE.Vector3(x, y, z));

function drawLabels() {
  labels.replaceChildren(...labelElements(anchors, texts, project, view.clientWidth, view.clientHeight));
}

let pendingFrame = null;  // the edit time of a result that has not been drawn yet
let needsRender = true;  // frames are drawn on demand (a change, the camera moving, an animation)
const redraw = () => { needsRender = true; };
controls.addEventListener("change", redraw);
function frame() {
  requestAnimationFrame(frame);
  if (hook.animate) animate();
  if (needsRender || hook.animate || hook.continuous) draw();
}

// Draw now: a result is drawn as it arrives rather than at the next animation frame.
function draw() {
  needsRender = false;
  const frameStart = performance.now();
  stage.draw();
  if (overlaid.children.length) {
    renderer.autoClear = false;
    renderer.clearDepth();
    renderer.render(overlay, overlayCamera);
    renderer.autoClear = true;
  }
  drawLabels();
  hook.frames = stage.frames;
  if (pendingFrame !== null) {
    hook.latencies.push(performance.now() - pendingFrame);
    hook.frameTime = performance.now() - frameStart;
    pendingFrame = null;
  }
}

// Small scenes keep their meshes (dragging needs them); larger ones are instanced (instance.js).
const INSTANCE_FROM = 100;

// The scene's entries as objects: those marked `overlay` on the screen's layer, the rest in the world;
// hook.drawn counts the entries that drew something (settings draw nothing: the page applies none of them yet),
// hook.kinds lists their kinds.
function showScene(scene) {
  world.remove(objects);
  for (const root of [objects, overlaid]) {
    root.traverse((o) => { if (!shared.has(o.geometry)) o.geometry?.dispose(); });  // materials are cached
  }
  overlay.remove(overlaid);
  objects = new THREE.Group();
  overlaid = new THREE.Group();
  anchors = [];
  texts = [];
  const context = { images: new Map(), redraw };
  const labelled = new Set();
  let drawn = 0;
  const kinds = [];
  for (const entry of scene) {
    const { object, anchor, drawn: made } = build(entry, context);
    (entry.overlay ? overlaid : objects).add(object);
    if (anchor && !labelled.has(entry.name)) anchors.push({ name: entry.name, anchor });  // a name once
    if (anchor) labelled.add(entry.name);
    if (object.userData.text) texts.push({ ...object.userData.text, overlay: !!entry.overlay });
    if (made) { drawn += 1; kinds.push(entry.kind); }
  }
  if (scene.length > INSTANCE_FROM) instance(objects);
  if (anchors.length > INSTANCE_FROM) anchors = [];  // a thousand labels hide the scene
  world.add(objects);
  overlay.add(overlaid);
  hook.scene = scene;
  hook.drawn = drawn;
  hook.kinds = kinds;
  redraw();
}


// The script's _BGColor, or the page's own dark grey (CLUCalc's default is black); labels stay readable on it.
const DEFAULT_BACKGROUND = renderer.getClearColor(new THREE.Color()).getHex();
function showBackground(rgb) {
  const colour = Array.isArray(rgb) ? new THREE.Color().setRGB(...rgb, THREE.SRGBColorSpace) : new THREE.Color(DEFAULT_BACKGROUND);
  if (colour.getHex() === renderer.getClearColor(new THREE.Color()).getHex()) return;
  renderer.setClearColor(colour);
  const light = 0.2126 * colour.r + 0.7152 * colour.g + 0.0722 * colour.b > 0.35;  // (linear luminance)
  labels.style.setProperty("--label", light ? "#111" : "#eee");
  labels.style.setProperty("--label-shadow", light ? "#fff" : "#000");
  redraw();
}

// ------------------------------------------------------------------------------------------------ output
const output = document.getElementById("output");
const status = document.getElementById("status");

// The output pane holds the printed values and the error; with neither it folds away (no empty box).
function showOutput(result) {
  const lines = result.prints.map(([name, text]) => `${name} = ${text}`);
  output.replaceChildren(document.createTextNode(lines.join("\n")));
  document.getElementById("app").classList.toggle("quiet", !lines.length && !result.error);
  if (result.error) {
    const span = document.createElement("span");
    span.className = "error";
    span.textContent = (lines.length ? "\n" : "") + result.error.text;
    output.append(span);
  }
}

// ------------------------------------------------------------------------------------------------ compiled scene
// Where a script compiles (POST /api/kernel: the compiler's JavaScript of its scene, cgalab.clu.compile), the page
// evaluates the scene itself on animation frames and slider moves; the server still runs the script for the
// printed values. The kernel belongs to one source text and is dropped when the text changes.
let kernel = null;

// Compiling costs the server tens of milliseconds: ask once the text has rested, not on every keystroke.
const KERNEL_AFTER_MS = 400;
let kernelTimer = null;
let kernelFor = null;  // the text a kernel is scheduled, asked or held for
function scheduleKernel(source, result) {
  if (source === kernelFor) return;  // an animation re-runs the same text: keep the request that is on its way
  kernelFor = source;
  clearTimeout(kernelTimer);
  kernel = null;
  hook.compiled = false;
  kernelTimer = setTimeout(() => fetchKernel(source, result), KERNEL_AFTER_MS);
}

async function fetchKernel(source, result) {
  kernel = null;
  hook.compiled = false;
  if (!(result.animate || (result.free || []).length)) return;
  let answer;
  try {
    answer = await api("/api/kernel", { source, inputs: hook.inputs, time: hook.time });
  } catch (error) {
    return;  // the server runs the script instead
  }
  hook.kernelWhy = answer.why ?? null;
  if (!answer.kernel || source !== editor.state.doc.toString()) return;
  kernel = loadKernel(answer, source, result.scene);
  hook.compiled = true;
}

function showLocal() {
  const started = performance.now();
  showScene(kernelScene(kernel, hook.time, hook.inputs));
  hook.localRuns += 1;
  pendingFrame = started;
}

// ------------------------------------------------------------------------------------------------ running
let inFlight = false;
let queued = false;
let editedAt = null;
let handles = [];
let scriptEvents = false;  // whether the script reads its event or makes tools (no compiled kernel then)

// The events still to run, in order (events.js: an edit and a tool change join, a key's down and up stay apart).
const events = createEvents();
const happened = events.happened;
const takeEvent = () => ({ ...events.take(hook.time), tools: hook.tools, mouse: mouseValues(hook.mouse) });

async function run() {
  if (!events.waiting) return;  // nothing has happened since the last run
  if (inFlight) { queued = true; return; }
  inFlight = true;
  const source = editor.state.doc.toString();
  const started = editedAt ?? performance.now();
  editedAt = null;
  try {
    const asked = performance.now();
    const event = takeEvent();
    hook.events.push(event.exec_mode);
    if (hook.events.length > 200) hook.events.splice(0, 100);
    const result = await api("/api/run", { source, inputs: hook.inputs, time: hook.time, event, session: SESSION });
    const answered = performance.now();
    hook.runs += 1;
    hook.error = result.error;
    handles = result.handles || [];
    scriptEvents = !!result.events;
    showMouseMenu(source);
    updateSliders(result.free || []);
    if (!result.error) updateTools(result.widgets || []);
    if (result.error) {
      const { line, column, message } = result.error;
      const doc = editor.state.doc;
      const at = line >= 1 && line <= doc.lines ? Math.min(doc.line(line).from + Math.max(column - 1, 0), doc.line(line).to) : 0;
      editor.dispatch(setDiagnostics(editor.state, [{ from: at, to: Math.min(at + 1, doc.length), severity: "error", message }]));
      status.textContent = `line ${line}: ${message}`;
      status.className = "error";
      showOutput({ prints: hook.prints, error: result.error });  // keep the last good scene and prints
    } else {
      editor.dispatch(setDiagnostics(editor.state, []));
      hook.prints = result.prints;
      hook.animate = result.animate;
      showBackground(result.background);
      const local = kernel !== null && kernel.source === source && !scriptEvents;
      if (!local) showScene(result.scene);  // with a kernel the page's own scene is newer
      showOutput(result);
      if (!local) scheduleKernel(source, result);
      hook.timing = { queued: asked - started, request: answered - asked, server: result.seconds * 1000,
                      build: performance.now() - answered };
      status.textContent = `${result.scene.length} objects, ${(result.seconds * 1000).toFixed(1)} ms` +
        (local ? ", compiled in the page" : "");
      status.className = "";
      if (!local) {
        pendingFrame = started;
        draw();
      }
    }
    if (!hook.ready) { hook.ready = !result.error || hook.runs > 0; fitAll(); }
  } catch (error) {
    status.textContent = `server unreachable: ${error}`;
    status.className = "error";
  } finally {
    inFlight = false;
    if (queued || events.waiting) { queued = false; run(); }
  }
}

// Debounced by the run in flight: an edit while the server runs the script queues one more run, with the text
// as it is when that run starts, so a burst of keystrokes costs at most two runs and an edit waits for no timer.
function scheduleRun(mode = EM.CHANGE, toolName = "") {
  editedAt ??= performance.now();
  happened(mode, toolName);
  run();
}

const clockStart = performance.now();
function animate() {
  const source = editor.state.doc.toString();
  if (kernel !== null && kernel.source === source) {
    hook.time = (performance.now() - clockStart) / 1000;
    showLocal();
    if (!inFlight) { happened(EM.ANIMATE); run(); }  // the printed values, at the server's pace
    return;
  }
  if (inFlight) return;
  hook.time = (performance.now() - clockStart) / 1000;
  happened(EM.ANIMATE);
  run();
}

// ------------------------------------------------------------------------------------------------ sliders
const gui = new GUI({ container: document.getElementById("gui"), title: "inputs" });
let sliders = new Map();
function updateSliders(free) {
  const scalars = free.filter((name) => typeof (hook.inputs[name] ?? 1) === "number");
  const names = scalars.join(",");
  gui.domElement.style.display = scalars.length ? "" : "none";
  if (names === [...sliders.keys()].join(",")) return;
  sliders.forEach((controller) => controller.destroy());
  sliders = new Map();
  for (const name of scalars) {
    if (!(name in hook.inputs)) hook.inputs[name] = 1.0;
    sliders.set(name, gui.add(hook.inputs, name, -5, 5, 0.01).onChange(inputChanged));
  }
}

// ------------------------------------------------------------------------------------------------ tools
// The script's tools as controls (tools.js): their values in hook.tools, sent with every run; a change runs the
// script with EM_TOOL and the tool's name as ToolName.
const tools = createTools(document.getElementById("gui"), hook.tools, (name) => scheduleRun(EM.TOOL, name));
function updateTools(widgets) {
  hook.widgets = widgets;
  tools.update(widgets);
}

// ------------------------------------------------------------------------------------------------ keys
// Keys pressed while the view has the focus (click it first) run the script with EM_KEYDOWN / EM_KEYUP and the
// key as ToolName, as CLUCalc's key events do ("a", "w" ...).
view.tabIndex = 0;
view.addEventListener("pointerdown", () => view.focus());
for (const [type, mode] of [["keydown", EM.KEYDOWN], ["keyup", EM.KEYUP]]) {
  view.addEventListener(type, (event) => {
    if (event.repeat || event.ctrlKey || event.metaKey || event.altKey) return;
    scheduleRun(mode, event.key);
  });
}

// ------------------------------------------------------------------------------------------------ dragging
const raycaster = new THREE.Raycaster();
let dragging = null;
function pointer(event) {
  const rect = renderer.domElement.getBoundingClientRect();
  return new THREE.Vector2(((event.clientX - rect.left) / rect.width) * 2 - 1, -((event.clientY - rect.top) / rect.height) * 2 + 1);
}
renderer.domElement.addEventListener("pointerdown", (event) => {
  raycaster.setFromCamera(pointer(event), camera);
  const names = new Set(handles.map((h) => h.name));
  const hit = raycaster.intersectObjects(objects.children.filter((g) => names.has(g.name)), true)[0];
  if (!hit) return;
  let group = hit.object;
  while (group.parent !== objects) group = group.parent;
  const handle = handles.find((h) => h.name === group.name);
  const plane = new THREE.Plane().setFromNormalAndCoplanarPoint(camera.getWorldDirection(new THREE.Vector3()), hit.point);
  dragging = { handle, plane };
  controls.enabled = false;
  renderer.domElement.setPointerCapture(event.pointerId);
});
renderer.domElement.addEventListener("pointermove", (event) => {
  if (!dragging) return;
  raycaster.setFromCamera(pointer(event), camera);
  const at = raycaster.ray.intersectPlane(dragging.plane, new THREE.Vector3());
  if (at) moveHandle(dragging.handle, [at.x, at.y, at.z]);
});
renderer.domElement.addEventListener("pointerup", () => { dragging = null; controls.enabled = mouseMode === 0; });

// ------------------------------------------------------------------------------------------------ mouse modes
// CLUCalc's mouse modes 1 to 9 (mouse.js): with one chosen (the toolbar's "mouse" menu, shown where the script
// reads Mouse or GetMouseValue), a drag turns or moves that mode's values instead of the camera. Each move runs
// the script with EM_USER.
const mouseMenu = document.getElementById("mouse-mode");
let mouseMode = 0;
let mouseDrag = null;
hook.mouse = {};  // mode -> {rotation: [degrees], translation: [...]}, as CLUCalc holds them
mouseMenu.querySelector("select").addEventListener("change", (event) => {
  mouseMode = Number(event.target.value);
  controls.enabled = mouseMode === 0;
});
function showMouseMenu(source) {
  mouseMenu.hidden = !MOUSE_USE.test(source);
}
hook.mouseDrag = (mode, button, dx, dy, shift = false) => {
  mouseDragged(hook.mouse, mode, button, dx, dy, shift);
  scheduleRun(EM.USER);
};
renderer.domElement.addEventListener("contextmenu", (event) => { if (mouseMode) event.preventDefault(); });
renderer.domElement.addEventListener("pointerdown", (event) => {
  if (!mouseMode || dragging) return;
  mouseDrag = { x: event.clientX, y: event.clientY, button: event.button === 2 ? 2 : 0 };
  renderer.domElement.setPointerCapture(event.pointerId);
});
renderer.domElement.addEventListener("pointermove", (event) => {
  if (!mouseDrag) return;
  const [dx, dy] = [event.clientX - mouseDrag.x, event.clientY - mouseDrag.y];
  if (!dx && !dy) return;
  mouseDrag.x = event.clientX;
  mouseDrag.y = event.clientY;
  hook.mouseDrag(mouseMode, mouseDrag.button, dx, dy, event.shiftKey);
});
renderer.domElement.addEventListener("pointerup", () => { mouseDrag = null; });

// The new coordinates flow back: into the free variables that set them, or into the numbers of the source.
// The handle is kept current as its numbers change length, so a drag can go on before the next run reports it.
function moveHandle(handle, xyz) {
  const changes = [];
  const shift = new Map();  // line -> how much later columns moved
  handle.coordinates.forEach((c, k) => {
    if (c.input) {
      hook.inputs[c.input] = xyz[k];
      sliders.get(c.input)?.updateDisplay();
      return;
    }
    const line = editor.state.doc.line(c.line);
    const text = xyz[k].toFixed(3);
    changes.push({ from: line.from + c.column - 1, to: line.from + c.column - 1 + c.length, insert: text });
    const moved = shift.get(c.line) ?? 0;
    c.column += moved;
    shift.set(c.line, moved + text.length - c.length);
    c.length = text.length;
  });
  if (changes.length) editor.dispatch({ changes });
  else inputChanged();
  if (changes.length) scheduleRun(EM.CHANGE);
}

function inputChanged() {
  if (kernel !== null && kernel.source === editor.state.doc.toString() && !scriptEvents) showLocal();
  scheduleRun(EM.USER);
}
hook.drag = (name, xyz) => { const handle = handles.find((h) => h.name === name); if (handle) moveHandle(handle, xyz); return !!handle; };

// ------------------------------------------------------------------------------------------------ editor
const editor = new EditorView({
  parent: document.getElementById("editor"),
  extensions: [basicSetup, oneDark, cluscript, lintGutter(), EditorView.updateListener.of((update) => {
    if (update.docChanged) scheduleRun(EM.CHANGE);
  })],
});

hook.setSource = (text) => {
  editor.dispatch({ changes: { from: 0, to: editor.state.doc.length, insert: text } });
};
hook.source = () => editor.state.doc.toString();
hook.project = project;
hook.pixel = (x, y) => {
  const gl = renderer.getContext();
  const data = new Uint8Array(4);
  renderer.render(world, camera);
  gl.readPixels(Math.round(x), Math.round(view.clientHeight - y), 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, data);
  return Array.from(data);
};
hook.fitAll = () => { fitAll(); redraw(); };
// the share of the view's pixels (sampled on a grid) that differ from the background: whether it drew anything
hook.coverage = (step = 4) => {
  renderer.render(world, camera);
  const gl = renderer.getContext();
  const [w, h] = [gl.drawingBufferWidth, gl.drawingBufferHeight];
  const data = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, data);
  const hex = renderer.getClearColor(new THREE.Color()).getHex();  // sRGB, as the pixels are
  const bg = [(hex >> 16) & 255, (hex >> 8) & 255, hex & 255];
  let differ = 0, total = 0;
  for (let y = 0; y < h; y += step) {
    for (let x = 0; x < w; x += step) {
      const k = 4 * (y * w + x);
      total += 1;
      if (Math.abs(data[k] - bg[0]) + Math.abs(data[k + 1] - bg[1]) + Math.abs(data[k + 2] - bg[2]) > 24) differ += 1;
    }
  }
  return differ / total;
};
// the world box of the objects drawn for the entries of that name: [[x, y, z] least, [x, y, z] most], or null
hook.bounds = (name) => {
  const box = new THREE.Box3();
  for (const group of objects.children) if (group.name === name) box.expandByObject(group);
  return box.isEmpty() ? null : [box.min.toArray(), box.max.toArray()];
};
hook.showScene = (scene) => { showScene(scene); draw(); };  // a scene of the page's test, drawn as a run's
hook.supported = KINDS;
hook.press = (name) => scheduleRun(EM.TOOL, name);  // a tool's change, as its control makes it
hook.setTool = (name, value) => { hook.tools[name] = value; scheduleRun(EM.TOOL, name); };

// ------------------------------------------------------------------------------------------------ toolbar
document.getElementById("reset").onclick = stage.reset;
document.getElementById("fit").onclick = fitAll;
document.getElementById("grid").onclick = () => { stage.grid.visible = !stage.grid.visible; redraw(); };
document.getElementById("axes").onclick = () => { stage.axes.visible = !stage.axes.visible; redraw(); };
document.getElementById("png").onclick = () => {
  const link = document.createElement("a");
  link.download = "cgalab-view.png";
  link.href = renderer.domElement.toDataURL("image/png");
  link.click();
};
// A failed save says why in the status line (the server answers every failure with {"error": {"message"}}).
document.getElementById("save").onclick = async () => {
  let result;
  try {
    result = await api("/api/save", { source: editor.state.doc.toString() });
  } catch (error) {
    result = { error: { message: `server unreachable: ${error}` } };
  }
  status.textContent = result.saved ? `saved ${result.saved}` : `not saved: ${result.error?.message ?? "no answer"}`;
  status.className = result.saved ? "" : "error";
};

// ------------------------------------------------------------------------------------------------ start
stage.reset();
resize();
api("/api/script").then(({ source, inputs }) => {
  Object.assign(hook.inputs, inputs || {});
  editor.dispatch({ changes: { from: 0, insert: source } });
  run();
  requestAnimationFrame(frame);
});
