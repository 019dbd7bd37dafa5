// The scene of a script (the JSON of cgalab.clu.scene) as three.js objects, one group per drawable, drawn as
// CLUCalc 4.3's OpenGL filters draw them (CLUDraw's OGLFilterN3/E3/P3 and OGLMVFilterBase, read for sizes):
//
// - a point is a small sphere of radius 0.01 x the point size (CLUCalc's 6 by default, SetPointSize), a
//   sphere, circle (a thin torus) or disk as itself, an imaginary one dashed or as a wire frame;
// - a plane is a translucent square of side SIZE.plane about its point nearest the origin (its `support`),
//   outlined, a line a segment of length SIZE.line about its support: both finite, so that they do not fill
//   the view (the scene carries no magnitude, which CLUCalc scales them by);
// - segment, arrow (CLUCalc's arrow head: 0.15 long at 15 degrees), polygon (filled, a fan), polyline,
//   point_list (screen-sized dots), box (its three edge vectors, a colour per face where DrawBox gave them),
//   cone, cylinder, rotor (its axis and the sector of its angle, OGLMVFilterBase::DrawRotor), circle_surface
//   (the surface through its circles), point_surface (rows x cols points joined row to row by triangles),
//   segments (pairs of points), image (a textured rectangle, one pixel 0.01 x scale units) and text (a label
//   that `main.js` places; LaTeX shown as text with its symbols); polylines and surfaces take a colour per
//   vertex (per circle) where the entry has `colors`;
// - an entry marked `overlay` lies in screen coordinates 0 .. 100, x to the right and y down (CLUCalc's
//   glOrtho(0, 100, 100, 0)): `main.js` renders those with an orthographic camera over the view;
// - `setting` entries draw nothing here (the page reads the ones it applies).
import * as THREE from "three";

export const SIZE = { point: 0.01, pointSize: 6, tube: 0.015, plane: 3, line: 8, arrowHead: 0.15, arrowAngle: Math.PI / 12 };
// the kinds that draw no object of their own
export const UNDRAWN = new Set(["setting"]);
// geometries shared by every object of a kind (scaled per object): a scene of many spheres builds fast
const UNIT_SPHERE = new THREE.SphereGeometry(1, 32, 20);
const SMALL_SPHERE = new THREE.SphereGeometry(1, 8, 6);
const UNIT_BOX = new THREE.BoxGeometry(1, 1, 1);
export const shared = new Set([UNIT_SPHERE, SMALL_SPHERE, UNIT_BOX]);

// Materials are cached by their parameters and never disposed: a disposed material releases its shader program,
// and recompiling programs on every re-run would cost more than the whole frame (SwiftShader: ~100 ms).
const materials = new Map();
function material(entry, options = {}) {
  const key = JSON.stringify([entry.color, entry.real, entry.style, options]);
  if (!materials.has(key)) materials.set(key, makeMaterial(entry, options));
  return materials.get(key);
}

function makeMaterial(entry, { line = false, dashed = false, points = 0, opacity: most = 1, solid = false,
  vertexColors = false } = {}) {
  const [r, g, b, a] = entry.color;
  const color = vertexColors ? new THREE.Color(1, 1, 1) : new THREE.Color(r, g, b);
  const faded = !entry.real;
  const opacity = Math.min(faded ? Math.min(a, 0.3) : a, most);
  const transparent = opacity < 1;
  if (points) return new THREE.PointsMaterial({ color, size: points, sizeAttenuation: false, transparent, opacity, vertexColors });
  if (line) {
    return dashed || faded
      ? new THREE.LineDashedMaterial({ color, dashSize: 0.08, gapSize: 0.06, transparent, opacity, vertexColors })
      : new THREE.LineBasicMaterial({ color, transparent, opacity, vertexColors });
  }
  return new THREE.MeshStandardMaterial({
    color, transparent, opacity, wireframe: !solid && (entry.style === "WIRE" || faded), vertexColors,
    side: THREE.DoubleSide, depthWrite: !transparent, roughness: 0.6, metalness: 0.05,
    polygonOffset: true, polygonOffsetFactor: 1, polygonOffsetUnits: 1,  // lines on a face stay visible
  });
}

const vec = (v) => new THREE.Vector3(v[0], v[1], v[2]);
const finite = (v) => Array.isArray(v) && v.length === 3 && v.every((x) => x !== null && Number.isFinite(x));
const finiteList = (list) => Array.isArray(list) && list.length > 0 && list.every(finite);
const number = (x, otherwise) => (typeof x === "number" && Number.isFinite(x) ? x : otherwise);

function orient(object, normal, from = new THREE.Vector3(0, 0, 1)) {
  object.quaternion.setFromUnitVectors(from, vec(normal).normalize());
}

// Two unit vectors u, v with u x v = n (n unit): a basis of the plane normal to n.
function planeBasis(n) {
  const helper = Math.abs(n.x) < 0.9 ? new THREE.Vector3(1, 0, 0) : new THREE.Vector3(0, 1, 0);
  const u = new THREE.Vector3().crossVectors(helper, n).normalize();
  return [u, new THREE.Vector3().crossVectors(n, u)];
}

function pointRadius(entry) {
  return SIZE.point * number(entry.point_size, SIZE.pointSize);
}

function dot(entry, at) {
  const mesh = new THREE.Mesh(SMALL_SPHERE, material({ ...entry, style: "SOLID" }, { solid: true }));
  mesh.scale.setScalar(pointRadius(entry));
  mesh.position.copy(at);
  return mesh;
}

// A colour per vertex (an entry's `colors`, RGBA) as a geometry's colour attribute; false where there are none.
function vertexColours(geometry, colors, count) {
  if (!Array.isArray(colors) || colors.length !== count || !colors.every((c) => Array.isArray(c) && c.length >= 3)) {
    return false;
  }
  geometry.setAttribute("color", new THREE.Float32BufferAttribute(colors.flatMap((c) => c.slice(0, 3)), 3));
  return true;
}

function polyline(entry, points, { dashed = false, closed = false, colors = null } = {}) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points);
  const Kind = closed ? THREE.LineLoop : THREE.Line;
  const vertexColors = vertexColours(geometry, colors, points.length);
  const line = new Kind(geometry, material(entry, { line: true, dashed, vertexColors }));
  line.computeLineDistances();
  return line;
}

const segment = (entry, a, b, dashed = false) => polyline(entry, [a, b], { dashed });

function circlePoints(center, n, radius, steps = 96) {
  const [u, v] = planeBasis(n);
  const points = [];
  for (let k = 0; k < steps; k++) {
    const t = (k / steps) * 2 * Math.PI;
    points.push(center.clone().addScaledVector(u, radius * Math.cos(t)).addScaledVector(v, radius * Math.sin(t)));
  }
  return points;
}

// An arrow from a to b: its shaft a line, its head a cone SIZE.arrowHead long (at most 40 % of the arrow).
function arrow(entry, group, a, b) {
  const d = b.clone().sub(a);
  const length = d.length();
  if (length === 0) return;
  const head = Math.min(SIZE.arrowHead, 0.4 * length);
  const foot = b.clone().addScaledVector(d, -head / length);
  group.add(segment(entry, a, foot));
  const cone = new THREE.Mesh(new THREE.ConeGeometry(head * Math.tan(SIZE.arrowAngle), head, 12),
    material({ ...entry, style: "SOLID" }, { solid: true }));
  orient(cone, [d.x, d.y, d.z], new THREE.Vector3(0, 1, 0));
  cone.position.copy(foot).addScaledVector(d, head / (2 * length));
  group.add(cone);
}

// A filled polygon as a triangle fan from its first vertex (CLUCalc's DrawPlane, DrawTriangle: convex).
function fan(points) {
  const positions = [];
  for (let k = 1; k + 1 < points.length; k++) {
    for (const p of [points[0], points[k], points[k + 1]]) positions.push(p.x, p.y, p.z);
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
  geometry.computeVertexNormals();
  return geometry;
}

// The mesh of a solid of `geometry` (its axis along y, centred) from `base` to base + `axis`.
function alongAxis(entry, geometry, base, axis) {
  const mesh = new THREE.Mesh(geometry, material(entry));
  orient(mesh, [axis.x, axis.y, axis.z], new THREE.Vector3(0, 1, 0));
  mesh.position.copy(base).addScaledVector(axis, 0.5);
  return mesh;
}

// The surface through a sequence of circles: each sampled at the same angles from a reference direction that
// is carried from circle to circle (projected into each plane), so that the surface does not twist.
function circleSurface(centers, normals, radii, colors, steps = 48) {
  const positions = [];
  const tints = [];
  let reference = null;
  const rings = centers.map((c, k) => {
    const n = vec(normals[k]).normalize();
    reference = reference ? reference.addScaledVector(n, -reference.dot(n)) : planeBasis(n)[0];
    if (reference.lengthSq() < 1e-12) reference = planeBasis(n)[0];
    const u = reference.normalize().clone();
    const v = new THREE.Vector3().crossVectors(n, u);
    const ring = [];
    for (let j = 0; j <= steps; j++) {
      const t = (j / steps) * 2 * Math.PI;
      ring.push(vec(c).addScaledVector(u, radii[k] * Math.cos(t)).addScaledVector(v, radii[k] * Math.sin(t)));
    }
    return ring;
  });
  for (let k = 0; k + 1 < rings.length; k++) {
    for (let j = 0; j < steps; j++) {
      const [a, b, c, d] = [rings[k][j], rings[k][j + 1], rings[k + 1][j + 1], rings[k + 1][j]];
      for (const p of [a, b, c, a, c, d]) positions.push(p.x, p.y, p.z);
      if (colors) for (const ring of [k, k, k + 1, k, k + 1, k + 1]) tints.push(...colors[ring].slice(0, 3));
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute(positions, 3));
  if (colors) geometry.setAttribute("color", new THREE.Float32BufferAttribute(tints, 3));
  geometry.computeVertexNormals();
  return geometry;
}

// A surface of rows x cols points (row after row), each row joined to the next by triangles (CLUCalc's
// DrawPointSurface), with the normals and colours per point where given.
function pointSurface(rows, cols, vertices, normals, colors) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute(vertices.flat(), 3));
  const index = [];
  for (let r = 0; r + 1 < rows; r++) {
    for (let c = 0; c + 1 < cols; c++) {
      const [a, b, d, e] = [r * cols + c, r * cols + c + 1, (r + 1) * cols + c, (r + 1) * cols + c + 1];
      index.push(a, d, b, b, d, e);
    }
  }
  geometry.setIndex(index);
  if (finiteList(normals) && normals.length === vertices.length) {
    geometry.setAttribute("normal", new THREE.Float32BufferAttribute(normals.flat(), 3));
  } else {
    geometry.computeVertexNormals();
  }
  return { geometry, vertexColors: vertexColours(geometry, colors, vertices.length) };
}

// Textures of the scripts' images, by their data URL (a run sends an image's data in its first entry only).
const textures = new Map();
const MAX_TEXTURES = 32;
function texture(data, loaded) {
  if (!textures.has(data)) {
    if (textures.size >= MAX_TEXTURES) {
      const [oldest, old] = textures.entries().next().value;
      old.dispose();
      textures.delete(oldest);
    }
    const made = new THREE.TextureLoader().load(data, loaded);
    made.colorSpace = THREE.SRGBColorSpace;
    textures.set(data, made);
  }
  return textures.get(data);
}

// LaTeX as text: the symbols a label needs (Greek letters, operators), without its markup.
const LATEX_SYMBOLS = {
  alpha: "α", beta: "β", gamma: "γ", delta: "δ", epsilon: "ε", varepsilon: "ε", zeta: "ζ", eta: "η", theta: "θ",
  iota: "ι", kappa: "κ", lambda: "λ", mu: "μ", nu: "ν", xi: "ξ", pi: "π", rho: "ρ", sigma: "σ", tau: "τ",
  phi: "φ", varphi: "φ", chi: "χ", psi: "ψ", omega: "ω", Gamma: "Γ", Delta: "Δ", Theta: "Θ", Lambda: "Λ",
  Xi: "Ξ", Pi: "Π", Sigma: "Σ", Phi: "Φ", Psi: "Ψ", Omega: "Ω", wedge: "∧", vee: "∨", cdot: "·", times: "×",
  infty: "∞", cap: "∩", cup: "∪", rightarrow: "→", leftarrow: "←", to: "→", le: "≤", ge: "≥", neq: "≠",
  approx: "≈", pm: "±", sum: "∑", int: "∫", partial: "∂", nabla: "∇", sqrt: "√", in: "∈", circ: "∘",
};
export function latexText(source) {
  return source
    .replace(/\\[[\]()]/g, "")  // display and inline math delimiters \[ \] \( \)
    .replace(/\\(begin|end)\{[^}]*\}/g, "")
    .replace(/\\\\/g, "\n")
    .replace(/\\([A-Za-z]+)/g, (all, name) => LATEX_SYMBOLS[name] ?? "")  // other commands: their arguments stay
    .replace(/\\[,;:! ]/g, " ")
    .replace(/[${}]/g, "")
    .trim();
}

const BUILDERS = {
  point(entry, group) { group.add(dot(entry, vec(entry.center))); return vec(entry.center); },
  sphere(entry, group) {
    const r = Math.max(Math.abs(entry.radius), 1e-6);
    const mesh = new THREE.Mesh(r < 0.2 ? SMALL_SPHERE : UNIT_SPHERE, material(entry));
    mesh.scale.setScalar(r);
    mesh.position.copy(vec(entry.center));
    group.add(mesh);
    return vec(entry.center);
  },
  plane(entry, group) {
    const n = vec(entry.normal).normalize();
    const at = vec(entry.support);
    const [u, v] = planeBasis(n);
    const h = SIZE.plane / 2;
    const corners = [[h, h], [-h, h], [-h, -h], [h, -h]].map(([a, b]) => at.clone().addScaledVector(u, a).addScaledVector(v, b));
    group.add(new THREE.Mesh(fan(corners), material(entry, { opacity: 0.45 })));
    group.add(polyline(entry, corners, { closed: true }));
    return at;
  },
  circle(entry, group) {
    const r = Math.max(Math.abs(entry.radius), 1e-6);
    const object = entry.real
      ? new THREE.Mesh(new THREE.TorusGeometry(r, SIZE.tube * Math.max(1, r), 12, 96), material(entry))
      : polyline(entry, circlePoints(new THREE.Vector3(), new THREE.Vector3(0, 0, 1), r), { dashed: true, closed: true });
    orient(object, entry.normal);
    object.position.copy(vec(entry.center));
    group.add(object);
    return vec(entry.center);
  },
  line(entry, group) {
    const d = vec(entry.direction).normalize();
    const s = vec(entry.support);
    group.add(segment(entry, s.clone().addScaledVector(d, -SIZE.line / 2), s.clone().addScaledVector(d, SIZE.line / 2)));
    return s;
  },
  point_pair(entry, group) {
    if (entry.real && entry.points && finite(entry.points[0]) && finite(entry.points[1])) {
      const [a, b] = entry.points.map(vec);
      group.add(dot(entry, a), dot(entry, b), segment(entry, a, b));
      return a.clone().add(b).multiplyScalar(0.5);
    }
    const c = vec(entry.center);  // imaginary: a dotted segment of the pair's extent along its direction
    const d = vec(entry.direction || [1, 0, 0]).normalize().multiplyScalar(entry.radius || 0.1);
    group.add(segment(entry, c.clone().sub(d), c.clone().add(d), true));
    return c;
  },
  flat_point(entry, group) {
    const mesh = new THREE.Mesh(new THREE.OctahedronGeometry(pointRadius(entry) * 1.5), material({ ...entry, style: "SOLID" }, { solid: true }));
    mesh.position.copy(vec(entry.center));
    group.add(mesh);
    return vec(entry.center);
  },
  tangent(entry, group) {
    const c = vec(entry.center);
    group.add(dot(entry, c));
    if (finite(entry.direction)) arrow(entry, group, c, c.clone().addScaledVector(vec(entry.direction).normalize(), 0.5));
    return c;
  },
  direction(entry, group) {
    const d = finite(entry.direction) ? entry.direction : entry.normal;
    arrow(entry, group, new THREE.Vector3(), vec(d));
    return new THREE.Vector3();
  },
  segment(entry, group) {
    const [a, b] = [vec(entry.start), vec(entry.end)];
    group.add(segment(entry, a, b));
    return a.clone().add(b).multiplyScalar(0.5);
  },
  arrow(entry, group) {
    arrow(entry, group, vec(entry.start), vec(entry.end));
    return vec(entry.end);
  },
  polygon(entry, group) {
    if (!finiteList(entry.vertices) || entry.vertices.length < 3) return null;
    const points = entry.vertices.map(vec);
    group.add(new THREE.Mesh(fan(points), material(entry)));
    return points[0];
  },
  polyline(entry, group) {
    if (!finiteList(entry.vertices)) return null;
    const points = entry.vertices.map(vec);
    if (points.length === 1) group.add(dot(entry, points[0]));
    else group.add(polyline(entry, points, { closed: !!entry.closed, colors: entry.colors }));
    return points[0];
  },
  segments(entry, group) {
    if (!finiteList(entry.vertices) || entry.vertices.length < 2) return null;
    const points = entry.vertices.slice(0, entry.vertices.length - (entry.vertices.length % 2)).map(vec);
    group.add(new THREE.LineSegments(new THREE.BufferGeometry().setFromPoints(points), material(entry, { line: true })));
    return points[0];
  },
  point_surface(entry, group) {
    const { rows, cols, vertices } = entry;
    if (!finiteList(vertices) || !(rows >= 1 && cols >= 1) || rows * cols !== vertices.length) return null;
    if (rows < 2 || cols < 2) {  // a row of points: a line through them
      group.add(polyline(entry, vertices.map(vec), { colors: entry.colors }));
      return vec(vertices[0]);
    }
    const { geometry, vertexColors } = pointSurface(rows, cols, vertices, entry.normals, entry.colors);
    group.add(new THREE.Mesh(geometry, material(entry, { vertexColors })));
    return vec(vertices[0]);
  },
  point_list(entry, group) {
    if (!finiteList(entry.vertices)) return null;
    const points = entry.vertices.map(vec);
    group.add(new THREE.Points(new THREE.BufferGeometry().setFromPoints(points),
      material(entry, { points: number(entry.point_size, SIZE.pointSize) })));
    return points[0];
  },
  disk(entry, group) {
    const mesh = new THREE.Mesh(new THREE.CircleGeometry(Math.max(entry.radius, 1e-6), 64), material(entry));
    orient(mesh, entry.normal);
    mesh.position.copy(vec(entry.center));
    group.add(mesh);
    return vec(entry.center);
  },
  box(entry, group) {
    const [a, b, c] = entry.axes.map(vec);
    const colors = Array.isArray(entry.colors) && entry.colors.length ? entry.colors : null;
    const faces = colors ? [0, 1, 2, 3, 4, 5].map((k) => material({ ...entry, color: colors[k % colors.length] })) : material(entry);
    const mesh = new THREE.Mesh(UNIT_BOX, faces);
    mesh.matrixAutoUpdate = false;
    mesh.matrix.makeBasis(a, b, c).setPosition(vec(entry.center));
    group.add(mesh);
    return vec(entry.center);
  },
  cone(entry, group) {
    const base = vec(entry.base), axis = vec(entry.axis);
    group.add(alongAxis(entry, new THREE.ConeGeometry(Math.max(entry.radius, 1e-6), Math.max(axis.length(), 1e-6), 32), base, axis));
    return base.clone().add(axis);
  },
  cylinder(entry, group) {
    const base = vec(entry.base), axis = vec(entry.axis);
    const r = Math.max(entry.radius, 1e-6);
    group.add(alongAxis(entry, new THREE.CylinderGeometry(r, r, Math.max(axis.length(), 1e-6), 32), base, axis));
    return base.clone().add(axis);
  },
  rotor(entry, group) {
    const c = vec(entry.center);
    const n = vec(entry.axis).normalize();
    const angle = number(entry.angle, 0);
    group.add(segment({ ...entry, color: [...entry.color.slice(0, 3).map((x) => 0.5 * x), entry.color[3]] }, c, c.clone().add(n)));
    const [u, v] = planeBasis(n);
    const steps = Math.max(1, Math.round(Math.abs(angle) / (Math.PI / 36)));
    const points = [c];
    for (let k = 0; k <= steps; k++) {
      const t = (k / steps) * angle;
      points.push(c.clone().addScaledVector(u, Math.cos(t)).addScaledVector(v, Math.sin(t)));
    }
    if (points.length >= 3) group.add(new THREE.Mesh(fan(points), material(entry, { opacity: 0.7 })));
    return c.clone().add(n);
  },
  circle_surface(entry, group) {
    const { centers, normals, radii } = entry;
    if (!finiteList(centers) || !finiteList(normals) || !Array.isArray(radii) || centers.length < 2) return null;
    if (radii.length !== centers.length || normals.length !== centers.length || !radii.every((r) => number(r, null) !== null)) return null;
    const colors = Array.isArray(entry.colors) && entry.colors.length === centers.length ? entry.colors : null;
    group.add(new THREE.Mesh(circleSurface(centers, normals, radii, colors), material(entry, { vertexColors: !!colors })));
    return vec(centers[0]);
  },
  image(entry, group, context) {
    if (typeof entry.latex === "string") {  // GetLatexImg's: LaTeX for the page to set, no pixels
      return BUILDERS.text({ ...entry, text: entry.latex, latex: true, color: Array.isArray(entry.colour) ? entry.colour : entry.color }, group);
    }
    const data = entry.data ?? context.images.get(entry.source);
    if (!data) return null;
    context.images.set(entry.source, data);
    const unit = 0.01 * number(entry.scale, 1);
    const [w, h] = [entry.width * unit, entry.height * unit];
    const [ax, ay] = (entry.align || [0, 0]).map((x) => number(x, 0));
    const mesh = new THREE.Mesh(new THREE.PlaneGeometry(w, h), imageMaterial(texture(data, context.redraw)));
    const at = vec(entry.position || [0, 0, 0]);
    // y up in the scene, down on the overlay's screen
    const up = entry.overlay ? -1 : 1;
    mesh.position.set(at.x + (0.5 - ax) * w, at.y + up * (0.5 - ay) * h, at.z);
    if (entry.overlay) mesh.scale.y = -1;
    group.add(mesh);
    return at;
  },
  text(entry, group) {
    const at = vec(entry.position || [0, 0, 0]);
    group.userData.text = { text: entry.latex ? latexText(entry.text || "") : entry.text || "", at, latex: !!entry.latex,
      align: (entry.align || [0, 0]).map((x) => number(x, 0)), scale: number(entry.scale, 1), color: entry.color };
    return null;
  },
};

const imageMaterials = new Map();
function imageMaterial(map) {
  if (!imageMaterials.has(map)) {
    imageMaterials.set(map, new THREE.MeshBasicMaterial({ map, side: THREE.DoubleSide, transparent: true }));
  }
  return imageMaterials.get(map);
}

// The kinds this page draws (the scene's kinds: cgalab.clu.scene, docs/scene.schema.json).
export const KINDS = [...Object.keys(BUILDERS), ...UNDRAWN];

// The drawing built-ins' names (what a shape's entry is called): those entries get no name label.
const DRAWING_CALL = /^(Draw[A-Z]|Offset$)/;

// Build the three.js group of one drawable; returns {object, anchor, drawn}: the anchor carries the name label
// (null where the entry gets none), `drawn` whether it made anything visible. `context` holds what the entries
// of one scene share: `images` (the data of each image source met so far), `redraw` (called when a texture
// arrives).
export function build(entry, context = { images: new Map(), redraw: () => {} }) {
  const group = new THREE.Group();
  group.name = entry.name;
  const builder = BUILDERS[entry.kind];
  let anchor = null;
  if (builder && !(entry.imaginary === "HIDE" && !entry.real)) {
    try {
      anchor = builder(entry, group, context);
    } catch (error) {
      console.warn("cgalab: cannot draw", entry, error);
      group.clear();
      anchor = null;
      delete group.userData.text;
    }
  }
  const text = group.userData.text;
  const drawn = group.children.length > 0 || (text !== undefined && text.text !== "");
  group.userData = { entry, text, unbounded: ["line", "plane", "direction"].includes(entry.kind), overlay: !!entry.overlay };
  if (anchor && (DRAWING_CALL.test(entry.name) || entry.overlay || ["text", "image"].includes(entry.kind))) anchor = null;
  return { object: group, anchor, drawn };
}
