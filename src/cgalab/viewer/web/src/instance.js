// Many objects of one shared geometry and material become one InstancedMesh: one draw call instead of
// thousands (software WebGL spends most of a frame per draw call). Dragging needs the meshes, so the page keeps
// them in small scenes.
import * as THREE from "three";
import { shared } from "./draw.js";

export function instance(root) {
  root.updateMatrixWorld(true);
  const buckets = new Map();
  root.traverse((o) => {
    if (o.isMesh && shared.has(o.geometry) && !Array.isArray(o.material)) {
      const key = o.geometry.uuid + o.material.uuid;
      if (!buckets.has(key)) buckets.set(key, []);
      buckets.get(key).push(o);
    }
  });
  for (const meshes of buckets.values()) {
    const instanced = new THREE.InstancedMesh(meshes[0].geometry, meshes[0].material, meshes.length);
    meshes.forEach((mesh, k) => { instanced.setMatrixAt(k, mesh.matrixWorld); mesh.parent.remove(mesh); });
    instanced.instanceMatrix.needsUpdate = true;
    root.add(instanced);
  }
}
