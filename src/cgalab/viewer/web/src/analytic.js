// The closed-form IK on the robot page (POST /api/robot/analytic, robot.py's analytic(): chain.solve_all), for a
// robot of a known family: a swivel slider (an SRS arm such as the iiwa: the angle of the elbow about the
// shoulder-wrist line, thesis ch. 7), the eight branches as buttons, each marked reachable and within the limits,
// outside the limits or out of reach, and the elbow circle with the current branch's feasible swivel arcs in
// green, the others in red, and the elbow's point on it. The server computes every number; this module draws
// them and reports the user's choices.
import * as THREE from "three";

const SEGMENTS = 180;  // pieces of the drawn circle: 2 degrees each
const FEASIBLE = new THREE.Color(0x4cd964);
const INFEASIBLE = new THREE.Color(0xff4d4d);
const Y = new THREE.Vector3(0, 1, 0);
const TURN = 2 * Math.PI;
const vec = (v) => new THREE.Vector3(v[0], v[1], v[2]);

// Whether the swivel angle `phi` (in [0, 2 pi)) lies in one of `intervals` ([start, end]; start > end runs
// through 0, as chain.swivel_intervals writes them).
export function feasible(phi, intervals) {
  return intervals.some(([start, end]) => (start <= end ? start <= phi && phi <= end : phi >= start || phi <= end));
}

// The elbow circle in the robot's base frame: a ring of short cylinders (one InstancedMesh: its colours say
// which swivel angles the branch can take) and a sphere at the elbow.
export class ElbowCircle {
  constructor(size) {
    this.size = size;
    this.root = new THREE.Group();
    this.ring = new THREE.InstancedMesh(new THREE.CylinderGeometry(1, 1, 1, 6), new THREE.MeshBasicMaterial(),
      SEGMENTS);
    this.elbow = new THREE.Mesh(new THREE.SphereGeometry(1, 16, 12), new THREE.MeshBasicMaterial({ color: 0xffffff }));
    this.elbow.scale.setScalar(0.034 * size);  // over the elbow joint's own sphere (0.025)
    this.root.add(this.ring, this.elbow);
    this.root.visible = false;
    this.state = null;  // what is drawn: {feasible: [bool per segment], elbow} (a test reads it)
  }

  // Draw `circle` ({center, normal, radius, reference}, or null: nothing drawn), coloured by `intervals` (the
  // branch's feasible swivel angles), the elbow at `elbow` (a point, or null).
  update(circle, intervals, elbow) {
    this.root.visible = Boolean(circle);
    if (!circle) { this.state = null; return; }
    const center = vec(circle.center), ref = vec(circle.reference), normal = vec(circle.normal);
    const side = normal.clone().cross(ref);
    const at = (phi) => center.clone().addScaledVector(ref, circle.radius * Math.cos(phi))
      .addScaledVector(side, circle.radius * Math.sin(phi));
    const matrix = new THREE.Matrix4(), rotation = new THREE.Quaternion(), scale = new THREE.Vector3();
    const thickness = 0.006 * this.size;
    const flags = [];
    for (let k = 0; k < SEGMENTS; k += 1) {
      const a = at((k * TURN) / SEGMENTS), b = at(((k + 1) * TURN) / SEGMENTS);
      const d = b.clone().sub(a);
      const length = d.length();
      rotation.setFromUnitVectors(Y, length > 1e-12 ? d.divideScalar(length) : Y);
      scale.set(thickness, length, thickness);
      this.ring.setMatrixAt(k, matrix.compose(a.add(b).multiplyScalar(0.5), rotation, scale));
      const ok = feasible(((k + 0.5) * TURN) / SEGMENTS, intervals ?? []);
      this.ring.setColorAt(k, ok ? FEASIBLE : INFEASIBLE);
      flags.push(ok);
    }
    this.ring.instanceMatrix.needsUpdate = true;
    this.ring.instanceColor.needsUpdate = true;
    this.elbow.visible = Boolean(elbow);
    if (elbow) this.elbow.position.copy(vec(elbow));
    this.state = { feasible: flags, elbow };
  }
}

// The panel: `#analytic` of robot.html, its swivel slider and one button per branch. `choose.swivel(phi)` and
// `choose.branch(k)` are called when the user moves the one or clicks the other.
export class AnalyticPanel {
  constructor(element, choose) {
    this.element = element;
    this.slider = element.querySelector("#swivel");
    this.value = element.querySelector("#swivel-value");
    this.list = element.querySelector("#branches");
    this.buttons = [];
    this.slider.addEventListener("input", () => {
      this.showSwivel(Number(this.slider.value));
      choose.swivel(Number(this.slider.value));
    });
    this.choose = choose;
  }

  // Show the panel for a robot of `family` ("srs" has a swivel; the others only branches), or hide it (null).
  show(family) {
    this.element.hidden = !family;
    if (!family) return;
    this.element.querySelector("#family").textContent = family;
    this.element.querySelector("#swivel-row").hidden = family !== "srs";
  }

  showSwivel(phi) {
    this.value.textContent = `${phi.toFixed(3)} rad (${((phi * 180) / Math.PI).toFixed(1)} deg)`;
  }

  // An answer of /api/robot/analytic: every branch's state on its button, its swivel on the slider where the
  // page asked for none (`adopt`: the swivel of the robot's own elbow); a slider the user moves keeps its place.
  update(answer, adopt) {
    if (this.buttons.length !== answer.branches.length) {
      this.list.replaceChildren();
      this.buttons = answer.branches.map((name, k) => {
        const button = document.createElement("button");
        button.dataset.branch = String(k);
        button.textContent = name;
        button.onclick = () => this.choose.branch(k);
        this.list.append(button);
        return button;
      });
    }
    answer.branches.forEach((name, k) => {
      const state = answer.valid[k] ? "valid" : answer.reachable[k] ? "limits" : "unreachable";
      const button = this.buttons[k];
      button.className = state + (k === answer.branch ? " selected" : "");
      button.title = `${name}: ${{ valid: "reaches the target within the joint limits",
        limits: "reaches the target outside the joint limits", unreachable: "cannot reach the target" }[state]}`;
    });
    if (answer.swivel !== null && adopt) this.slider.value = String(answer.swivel);
    if (answer.swivel !== null) this.showSwivel(answer.swivel);
  }
}
