// voxroad html export viewer: reads the roadmap data embedded in the page (the JSON in
// <script id="voxroad-data" type="application/json">, written by voxroad::writeHtml) and draws
// the occupied voxels, the region polytopes and the path with three.js. Bundled by build.sh
// into dist/viewer.min.js, which the C++ writer embeds in every page: nothing is loaded from
// the network.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

function readData() {
  const node = document.getElementById('voxroad-data');
  if (!node) throw new Error('voxroad viewer: no #voxroad-data element in the page');
  return JSON.parse(node.textContent);
}

// Boxes for the occupied voxel runs: one instanced unit cube, scaled along x per run.
function buildVoxels(data) {
  const runs = data.voxels.runs; // flat [i, j, k, length, ...]
  const count = runs.length / 4;
  const res = data.map.resolution;
  const [cx, cy, cz] = data.map.corner;
  const nz = Math.max(data.map.dims[2], 1);
  const geometry = new THREE.BoxGeometry(1, 1, 1);
  const material = new THREE.MeshLambertMaterial({ color: 0xffffff });
  const mesh = new THREE.InstancedMesh(geometry, material, Math.max(count, 1));
  mesh.count = count;
  const m = new THREE.Matrix4();
  const colour = new THREE.Color();
  const low = new THREE.Color(data.style.voxel_low);
  const high = new THREE.Color(data.style.voxel_high);
  for (let r = 0; r < count; ++r) {
    const i = runs[4 * r], j = runs[4 * r + 1], k = runs[4 * r + 2], len = runs[4 * r + 3];
    m.makeScale(len * res, res, res);
    m.setPosition(cx + (i + 0.5 * len) * res, cy + (j + 0.5) * res, cz + (k + 0.5) * res);
    mesh.setMatrixAt(r, m);
    colour.copy(low).lerp(high, nz > 1 ? k / (nz - 1) : 0);
    mesh.setColorAt(r, colour);
  }
  mesh.instanceMatrix.needsUpdate = true;
  if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  return mesh;
}

// Regions as one unlit, semi-transparent mesh with per-vertex colours (one draw call even for
// tens of thousands of regions), plus their outlines as one line set in a darker shade.
function buildRegions(data, regionList) {
  const group = new THREE.Group();
  const opacity = data.style.region_opacity;
  let triangleCount = 0;
  for (const region of regionList) triangleCount += region.triangles.length / 3;
  const positions = new Float32Array(9 * triangleCount);
  const colours = new Float32Array(9 * triangleCount);
  const edgePositions = [];
  const edgeColours = [];
  const colour = new THREE.Color();
  let at = 0;
  for (const region of regionList) {
    colour.set(region.colour);
    const v = region.vertices;
    const t = region.triangles;
    for (let k = 0; k < t.length; ++k) {
      positions.set([v[3 * t[k]], v[3 * t[k] + 1], v[3 * t[k] + 2]], 3 * at);
      colours.set([colour.r, colour.g, colour.b], 3 * at);
      ++at;
    }
    if (data.style.region_edges) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
      geometry.setIndex(t);
      const edges = new THREE.EdgesGeometry(geometry, 1).getAttribute('position').array;
      const dark = colour.clone().multiplyScalar(0.55);
      for (let k = 0; k < edges.length; k += 3) {
        edgePositions.push(edges[k], edges[k + 1], edges[k + 2]);
        edgeColours.push(dark.r, dark.g, dark.b);
      }
      geometry.dispose();
    }
  }
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(positions, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  const material = new THREE.MeshBasicMaterial({
    vertexColors: true,
    transparent: opacity < 1,
    opacity,
    depthWrite: opacity >= 1,
    side: THREE.FrontSide,
  });
  group.add(new THREE.Mesh(geometry, material));
  if (edgePositions.length > 0) {
    const lines = new THREE.BufferGeometry();
    lines.setAttribute('position', new THREE.Float32BufferAttribute(edgePositions, 3));
    lines.setAttribute('color', new THREE.Float32BufferAttribute(edgeColours, 3));
    group.add(new THREE.LineSegments(lines, new THREE.LineBasicMaterial({ vertexColors: true })));
  }
  return group;
}

// The path as cylinders, with a sphere on its start (green) and its goal (red). main() draws
// it in a second pass over the rest, so that no region or voxel hides it.
function buildPath(data) {
  const points = [];
  for (let p = 0; p + 2 < data.path.length; p += 3)
    points.push(new THREE.Vector3(data.path[p], data.path[p + 1], data.path[p + 2]));
  const group = new THREE.Group();
  if (points.length === 0) return group;
  const radius = 0.35 * data.map.resolution;
  const material = new THREE.MeshBasicMaterial({ color: data.style.path_colour });
  for (let s = 0; s + 1 < points.length; ++s) {
    const a = points[s], b = points[s + 1];
    const length = a.distanceTo(b);
    if (length === 0) continue;
    const cylinder = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, length, 8, 1), material);
    cylinder.position.copy(a).add(b).multiplyScalar(0.5);
    cylinder.quaternion.setFromUnitVectors(
      new THREE.Vector3(0, 1, 0),
      new THREE.Vector3().subVectors(b, a).normalize(),
    );
    group.add(cylinder);
  }
  // A path of one point gets the start's marker only.
  const ends = [[points[0], data.style.start_colour]];
  if (points.length > 1) ends.push([points[points.length - 1], data.style.goal_colour]);
  for (const [point, colour] of ends) {
    const marker = new THREE.Mesh(
      new THREE.SphereGeometry(3 * radius, 16, 12),
      new THREE.MeshBasicMaterial({ color: colour }),
    );
    marker.position.copy(point);
    group.add(marker);
  }
  return group;
}

function addToggle(panel, label, object, checked) {
  const row = document.createElement('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.checked = checked;
  object.visible = checked;
  row.appendChild(box);
  row.appendChild(document.createTextNode(' ' + label));
  panel.appendChild(row);
  return box;
}

function main() {
  const data = readData();
  const container = document.getElementById('voxroad-view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(container.clientWidth, container.clientHeight);
  renderer.setClearColor(new THREE.Color(data.style.background), 1);
  container.appendChild(renderer.domElement);

  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x666666, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.4);
  sun.position.set(0.4, -0.6, 1.0);
  scene.add(sun);

  const res = data.map.resolution;
  const lo = new THREE.Vector3(...data.map.corner);
  const hi = lo.clone().add(new THREE.Vector3(...data.map.dims).multiplyScalar(res));
  const centre = lo.clone().add(hi).multiplyScalar(0.5);
  const size = hi.clone().sub(lo);
  const radius = 0.5 * size.length();

  const voxels = buildVoxels(data);
  const regions = buildRegions(data, data.regions);
  const onPath = new Set(data.path_regions);
  const pathRegions = buildRegions(
    data,
    data.regions.filter((region) => onPath.has(region.id)),
  );
  const path = buildPath(data);
  scene.add(voxels, regions, pathRegions);
  const pathScene = new THREE.Scene();
  pathScene.add(path);

  // Cut height: keeps z <= clip on the voxels and regions.
  const clipPlane = new THREE.Plane(new THREE.Vector3(0, 0, -1), hi.z);
  renderer.localClippingEnabled = true;
  for (const object of [voxels, regions, pathRegions]) {
    object.traverse((node) => {
      if (node.material) node.material.clippingPlanes = [clipPlane];
    });
  }
  if (data.style.clip_z !== null) clipPlane.constant = data.style.clip_z;

  const camera = new THREE.PerspectiveCamera(40, 1, radius / 1000, radius * 100);
  camera.up.set(0, 0, 1);
  const view = new THREE.Vector3(-0.55, -1.0, 0.75).normalize();
  const fitDistance = radius / Math.sin(THREE.MathUtils.degToRad(0.5 * 40));
  camera.position.copy(centre).addScaledVector(view, 0.95 * fitDistance);
  camera.lookAt(centre);

  const controls = new OrbitControls(camera, renderer.domElement);
  controls.target.copy(centre);
  controls.update();

  renderer.autoClear = false;
  const render = () => {
    renderer.clear();
    renderer.render(scene, camera);
    renderer.clearDepth();
    renderer.render(pathScene, camera);
  };
  const resize = () => {
    const w = container.clientWidth, h = container.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    render();
  };
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);

  const panel = document.getElementById('voxroad-toggles');
  const regionsBox = addToggle(panel, 'regions (' + data.regions.length + ')', regions, true);
  // "only the path's regions": the regions along the path instead of all of them.
  const onlyBox = document.createElement('input');
  const showRegions = () => {
    regions.visible = regionsBox.checked && !onlyBox.checked;
    pathRegions.visible = regionsBox.checked && onlyBox.checked;
  };
  onlyBox.type = 'checkbox';
  onlyBox.checked = data.path_regions.length > 0 && data.style.path_regions_only;
  if (data.path_regions.length > 0) {
    const row = document.createElement('label');
    row.appendChild(onlyBox);
    row.appendChild(
      document.createTextNode(" only the path's regions (" + data.path_regions.length + ')'),
    );
    panel.appendChild(row);
  }
  showRegions();
  for (const box of [regionsBox, onlyBox]) {
    box.addEventListener('change', () => {
      showRegions();
      render();
    });
  }
  const toggles = [[addToggle(panel, 'occupied voxels', voxels, data.voxels.runs.length > 0), voxels]];
  if (data.path.length >= 3) toggles.push([addToggle(panel, 'path', path, true), path]);
  const clipRow = document.createElement('label');
  const clipText = document.createElement('span');
  const slider = document.createElement('input');
  slider.type = 'range';
  slider.min = String(lo.z);
  slider.max = String(hi.z);
  slider.step = String(res);
  slider.value = String(Math.min(clipPlane.constant, hi.z));
  const showClip = () => {
    clipText.textContent = ' cut above z = ' + Number(slider.value).toFixed(2) + ' m';
  };
  showClip();
  slider.addEventListener('input', () => {
    clipPlane.constant = Number(slider.value);
    showClip();
    render();
  });
  clipRow.appendChild(slider);
  clipRow.appendChild(clipText);
  panel.appendChild(clipRow);
  for (const [box, object] of toggles) {
    box.addEventListener('change', () => {
      object.visible = box.checked;
      render();
    });
  }
  resize();
  document.body.dataset.rendered = 'true';
}

main();
