// cgalab view --robot: a serial robot from a URDF file, one slider per joint and a draggable IK target that the
// robot follows. The server computes every pose (POST /api/robot/pose: chain.frames) and every IK answer
// (POST /api/robot/solve: chain.solve from the current joint values; for a robot of a known family POST
// /api/robot/analytic: chain.solve_all at the swivel and branch of analytic.js's panel); this page draws them
// (robot.js, analytic.js).
import * as THREE from "three";
import { TransformControls } from "three/addons/controls/TransformControls.js";
import GUI from "lil-gui";
import { client } from "./api.js";
import { createStage } from "./stage.js";
import { RobotDrawing, frameAxes, matrixOf } from "./robot.js";
import { loadMeshes } from "./meshes.js";
import { AnalyticPanel, ElbowCircle } from "./analytic.js";

const TOKEN = document.querySelector('meta[name="cgalab-token"]').content;
const api = client(TOKEN);
const hook = (window.cgalab = {
  ready: false, frames: 0, robot: null, q: [], pose: null, ik: null, poses: 0, solves: 0, error: null, meshes: null,
  analytic: null, analytics: 0,
});

const view = document.getElementById("view");
const status = document.getElementById("status");
const stage = createStage(view, { antialias: true });
let needsRender = true;
const redraw = () => { needsRender = true; };
stage.controls.addEventListener("change", redraw);
function frame() {
  requestAnimationFrame(frame);
  if (needsRender) { needsRender = false; stage.draw(); hook.frames = stage.frames; }
}
new ResizeObserver(() => { stage.resize(view.clientWidth, view.clientHeight); redraw(); }).observe(view);

function say(text, error = false) {
  status.textContent = text;
  status.className = error ? "error" : "";
}

// ------------------------------------------------------------------------------------------------ requests
// One request at a time; what was asked meanwhile is sent when it returns, with the values of that moment: a
// drag or a slider sends as fast as the server answers, never a backlog. A solve carries its pose, so a solve
// asked for replaces a pose asked for; with the closed form on, a target's solve is an analytic one.
let drawing = null;
let busy = false;
const wanted = { pose: false, solve: false };
const REQUESTS = {
  pose: () => ["/api/robot/pose", { q: hook.q }, (answer) => { show(answer); hook.poses += 1; }],
  solve: () => (closedForm() ? ["/api/robot/analytic", analyticRequest(), applyAnalytic]
    : ["/api/robot/solve", targetRequest(), applySolve]),
};

function want(kind) {
  wanted[kind] = true;
  if (!busy) pump();
}

async function pump() {
  busy = true;
  while (wanted.pose || wanted.solve) {
    const [path, body, apply] = REQUESTS[wanted.solve ? "solve" : "pose"]();
    wanted.pose = wanted.solve = false;
    try {
      const answer = await api(path, body);
      if (answer.error) {
        hook.error = answer.error.message;
        say(answer.error.message, true);
      } else {
        apply(answer, body);
      }
    } catch (error) {
      say(`server unreachable: ${error}`, true);
    }
  }
  busy = false;
}

function show(pose) {
  drawing.update(pose);
  drawing.dim(false);
  hook.q.splice(0, hook.q.length, ...pose.q);
  hook.pose = pose;
  sliders.forEach((slider) => slider.updateDisplay());
  redraw();
}

// ------------------------------------------------------------------------------------------------ closed form
// The swivel and branch the target is solved at. `adopt`: the next request names neither, and the server takes
// them from the robot's configuration (the swivel of its elbow, the branch nearest to it), so that turning to
// the closed form, or putting the target at the tip, does not move the robot; a joint slider sets it too.
const analyticIK = { swivel: 0, branch: null, adopt: true };
const closedForm = () => Boolean(hook.robot?.family) && settings.closedForm;
let elbowCircle = null;
const panel = new AnalyticPanel(document.getElementById("analytic"), {
  swivel(phi) { analyticIK.swivel = phi; analyticIK.adopt = false; want("solve"); },
  branch(k) { analyticIK.branch = k; analyticIK.adopt = false; want("solve"); },
});

function analyticRequest() {
  const { position, quaternion } = targetRequest();
  const adopt = analyticIK.adopt || analyticIK.branch === null;
  analyticIK.adopt = false;
  return adopt ? { position, quaternion, q: hook.q }
    : { position, quaternion, q: hook.q, swivel: analyticIK.swivel, branch: analyticIK.branch };
}

function applyAnalytic(answer, asked) {
  const adopted = asked.branch === undefined;
  analyticIK.branch = answer.branch;
  if (answer.swivel !== null) analyticIK.swivel = answer.swivel;
  panel.update(answer, adopted);
  elbowCircle.update(answer.circle, answer.intervals?.[answer.branch], answer.elbow);
  const name = `branch ${answer.branch + 1} (${answer.branches[answer.branch]})`;
  const at = answer.swivel === null ? "" : ` at swivel ${answer.swivel.toFixed(3)} rad`;
  if (answer.pose) {
    show(answer.pose);
    say(`closed form: ${name}${at}`);
  } else {
    drawing.dim(true);  // the last pose reached stays, greyed: never a pose the robot cannot take
    say(answer.q === null ? `${name} cannot reach the target: the last pose reached is shown, greyed`
      : `${name}${at} puts ${answer.outside.join(", ")} outside the limits: the last pose within them is shown, ` +
        "greyed", true);
    redraw();
  }
  hook.analytic = answer;
  hook.analytics += 1;
}

function applySolve(answer) {
  show(answer.pose);
  hook.ik = answer;
  hook.solves += 1;
  say(answer.success ? `IK: reached (${answer.iterations} iterations)`
    : `IK: out of reach by ${(answer.position_error * 1000).toFixed(1)} mm, ` +
      `${(answer.orientation_error * 180 / Math.PI).toFixed(1)} deg: the nearest pose found`, !answer.success);
}

// ------------------------------------------------------------------------------------------------ IK target
const settings = { positionOnly: false, closedForm: true, links: true, meshes: true };
const target = new THREE.Group();
const gizmo = new TransformControls(stage.camera, stage.renderer.domElement);
gizmo.setSize(0.8);
gizmo.addEventListener("change", redraw);
gizmo.addEventListener("dragging-changed", (event) => { stage.controls.enabled = !event.value; });
gizmo.addEventListener("objectChange", () => want("solve"));

function targetRequest() {
  const q = target.quaternion;
  return { position: target.position.toArray(), quaternion: [q.w, q.x, q.y, q.z], q0: hook.q,
           position_only: settings.positionOnly };
}

// A target moved by the page is drawn at once: the handles are picked where they were last drawn. With the
// closed form, the server is asked at once for the branch and swivel of the robot as it stands.
function targetToTip() {
  matrixOf(hook.pose.tip).decompose(target.position, target.quaternion, new THREE.Vector3());
  stage.draw();
  if (closedForm()) {
    analyticIK.adopt = true;
    want("solve");
  }
}

function setMode(mode) {
  gizmo.setMode(mode);
  document.getElementById("mode").textContent = mode === "translate" ? "Turn target" : "Move target";
}

// ------------------------------------------------------------------------------------------------ sliders
const gui = new GUI({ container: document.getElementById("gui"), title: "joints" });
let sliders = [];

function buildSliders(description) {
  // bound to hook.q itself: show() refreshes what they show
  sliders = description.joints.map((joint, k) => gui.add(hook.q, k, joint.lower, joint.upper,
    (joint.upper - joint.lower) / 1000).decimals(4).name(joint.name).onChange(() => {
    analyticIK.adopt = true;  // the next closed-form solve starts from the robot as the sliders put it
    want("pose");
  }));
  const ik = gui.addFolder("IK target");
  if (description.family) {
    ik.add(settings, "closedForm").name(`closed form (${description.family})`).onChange(showClosedForm);
  }
  ik.add(settings, "positionOnly").name("position only (numeric)").onChange(() => want("solve"));
  ik.add({ toTip: targetToTip }, "toTip").name("to the tip");
  const show = gui.addFolder("show");
  show.add(settings, "links").onChange((on) => { drawing.skeleton.visible = on; redraw(); });
  if (drawing.description.urdf) {
    show.add(settings, "meshes").onChange((on) => { if (drawing.meshes) drawing.meshes.visible = on; redraw(); });
  }
}

// The closed form's panel and circle shown or hidden; turned on, the target is solved from the robot as it is.
function showClosedForm() {
  const on = closedForm();
  panel.show(on ? hook.robot.family : null);
  elbowCircle.root.visible = on && Boolean(hook.analytic?.circle);
  document.getElementById("help").textContent = on
    ? "drag the target: the closed form puts the hand there at the panel's swivel and branch; T / R: move / turn it"
    : "drag the target (the frame with the handles): the robot follows; T / R: move / turn it";
  analyticIK.adopt = true;
  if (on) want("solve");
  else drawing.dim(false);  // the pose shown, the last one reached, is the robot's own again
  redraw();
}

// ------------------------------------------------------------------------------------------------ test hooks
hook.tip = () => drawing.tipPosition();
hook.target = () => {
  const q = target.quaternion;
  return { position: target.position.toArray(), quaternion: [q.w, q.x, q.y, q.z] };
};
// Put the target at a position (and quaternion w, x, y, z) of the base frame, as a drag would.
hook.setTarget = (position, quaternion) => {
  target.position.fromArray(position);
  if (quaternion) target.quaternion.set(quaternion[1], quaternion[2], quaternion[3], quaternion[0]);
  stage.draw();
  want("solve");
};
// Screen position of a point of the base frame (pixels from the canvas's top left).
hook.project = (x, y, z) => {
  drawing.root.updateMatrixWorld(true);
  return stage.project(drawing.base.localToWorld(new THREE.Vector3(x, y, z)));
};
hook.linkPosition = (name) => drawing.inBase(drawing.meshes.links[name]);
hook.idle = () => !busy;
hook.setSwivel = (phi) => {
  panel.slider.value = String(phi);
  panel.slider.dispatchEvent(new Event("input"));
};
hook.setBranch = (k) => panel.buttons[k].click();
hook.dimmed = () => drawing.dimmed;
hook.elbowCircle = () => elbowCircle.state;

// ------------------------------------------------------------------------------------------------ toolbar
// the skeleton with a margin of a tenth of the robot's reach: a thin robot (a line) still fills the view
const fit = () => {
  stage.frame(new THREE.Box3().setFromObject(drawing.skeleton).expandByScalar(0.1 * drawing.size), 1.2);
  redraw();
};
document.getElementById("reset").onclick = fit;
document.getElementById("grid").onclick = () => { stage.grid.visible = !stage.grid.visible; redraw(); };
document.getElementById("axes").onclick = () => { stage.axes.visible = !stage.axes.visible; redraw(); };
document.getElementById("to-tip").onclick = targetToTip;
document.getElementById("mode").onclick = () => setMode(gizmo.mode === "translate" ? "rotate" : "translate");
window.addEventListener("keydown", (event) => {
  if (event.key === "t" || event.key === "T") setMode("translate");
  if (event.key === "r" || event.key === "R") setMode("rotate");
});
document.getElementById("png").onclick = () => {
  const link = document.createElement("a");
  link.download = "cgalab-robot.png";
  link.href = stage.renderer.domElement.toDataURL("image/png");
  link.click();
};

// ------------------------------------------------------------------------------------------------ start
async function start() {
  const description = await api("/api/robot");
  if (description.error) return say(description.error.message, true);
  hook.robot = description;
  document.title = `cgalab view: ${description.name}`;
  document.getElementById("title").textContent = `${description.name}: ${description.base} to ${description.tip}`;
  drawing = new RobotDrawing(description);
  stage.world.add(drawing.root);
  stage.axes.rotation.copy(drawing.base.rotation);  // the axes of the robot's base frame (z up)
  drawing.base.add(target);
  target.add(frameAxes(0.1 * drawing.size));
  elbowCircle = new ElbowCircle(drawing.size);
  drawing.base.add(elbowCircle.root);
  hook.q = [...description.home];
  buildSliders(description);
  const pose = await api("/api/robot/pose", { q: hook.q });
  if (pose.error) return say(pose.error.message, true);
  show(pose);
  targetToTip();
  stage.world.add(gizmo.getHelper());  // after the robot: the gizmo reads the target's world matrix as drawn
  drawing.root.updateMatrixWorld(true);
  gizmo.attach(target);
  fit();
  if (description.family) showClosedForm();
  if (description.urdf) {
    say("loading meshes");
    loadMeshes(drawing, TOKEN, (count, failed) => {
      hook.meshes = { count, failed };
      drawing.dim(drawing.dimmed);  // meshes that arrived while the robot was greyed
      say(`${count} meshes${failed ? `, ${failed} failed` : ""}`, failed > 0);
      redraw();
    });
  } else {
    say(`${description.dof} joints`);
  }
  hook.ready = true;
  requestAnimationFrame(frame);
}
start();
