// SPDX-License-Identifier: MIT
// The page of `bodyfit view` (io/viewer_page.h writes it with this script inline, after three.js
// r111 and its GLTFLoader and OrbitControls from Debian's libjs-three). It reads the JSON in
// <script id="bodyfit-data"> (layout in io/viewer_page.h) and shows one photo at a time: the photo
// with every fitted person's .glb drawn through the photo's camera, orbit controls, a "photo view"
// button that puts the camera back, and a list of the people (their fit's numbers; a checkbox shows
// or hides each mesh).
//
// Frames. The .glb is in glTF's frame, x_gl = diag(1, -1, -1) x_cam (io/gltf_writer.h), with the
// photo's camera at the origin looking down -z: that is three.js's camera frame (y up, looking down
// -z), so the photo camera is a PerspectiveCamera at the origin with the identity rotation and a
// projection matrix built from fx, fy, cx, cy (PhotoProjection below).
//
// The URL's hash picks a mode (for tests; "#mask&photo=1"): "mask" draws only the meshes, flat
// white on black, through the photo camera, on a canvas of the photo's pixel size at (0, 0);
// "mask-shifted" does the same with the principal point moved 5% of the width to the right (a
// deliberately wrong camera: the test asserts that it does not line up), "shift=PX" by PX pixels
// instead (with "mask": how far off a camera must be to fail the test); "photo=K" shows photo K.
// When the page has drawn what it shows, document.title ends in " [ready]" (or starts with
// "error:").
(function () {
  'use strict';

  const kNear = 0.05;  // metres: the nearest and farthest surfaces drawn
  const kFar = 100.0;
  const kShiftShare = 0.05;  // "mask-shifted": the principal point moves by this share of the width

  const data = JSON.parse(document.getElementById('bodyfit-data').textContent);
  const hash = {};
  location.hash.replace(/^#/, '').split('&').forEach(function (part) {
    if (!part) return;
    const eq = part.indexOf('=');
    if (eq < 0) hash[part] = true; else hash[part.slice(0, eq)] = decodeURIComponent(part.slice(eq + 1));
  });
  const mask = hash['mask'] === true || hash['mask-shifted'] === true;
  const shifted = hash['mask-shifted'] === true;
  const baseTitle = document.title;

  function Fail(message) {
    document.title = 'error: ' + message;
    const box = document.getElementById('message');
    if (box) box.textContent = message;
  }

  // The projection of the pinhole camera (fx, fy, cx, cy in pixels, pixel (0, 0) = centre of the
  // top-left pixel, so the image spans [-0.5, W - 0.5] x [-0.5, H - 0.5]) for three.js's camera
  // frame: a point p = (x, y, z) there is (x, -y, -z) in the OpenCV frame, so
  //   u = fx x / (-z) + cx,  v = fy (-y) / (-z) + cy,
  //   x_ndc = 2 (u + 0.5) / W - 1,  y_ndc = 1 - 2 (v + 0.5) / H   (NDC y points up),
  // and with w_clip = -z the first two rows below follow; depth rows as three.js's own perspective
  // matrix (near and far planes at -kNear and -kFar).
  function PhotoProjection(camera, photo, shift_px) {
    const W = photo.width, H = photo.height, n = kNear, f = kFar;
    const cx = photo.cx + shift_px;
    camera.projectionMatrix.set(
        2 * photo.fx / W, 0, 1 - 2 * (cx + 0.5) / W, 0,
        0, 2 * photo.fy / H, 2 * (photo.cy + 0.5) / H - 1, 0,
        0, 0, -(f + n) / (f - n), -2 * f * n / (f - n),
        0, 0, -1, 0);
    camera.projectionMatrixInverse.getInverse(camera.projectionMatrix);
  }

  function Base64ToArrayBuffer(text) {
    const bytes = atob(text);
    const out = new Uint8Array(bytes.length);
    for (let i = 0; i < bytes.length; ++i) out[i] = bytes.charCodeAt(i);
    return out.buffer;
  }

  // The glTF scene of one person, parsed from its embedded .glb.
  function LoadPerson(person) {
    return new Promise(function (resolve, reject) {
      new THREE.GLTFLoader().parse(Base64ToArrayBuffer(person.glb), '', function (gltf) {
        resolve(gltf.scene);
      }, function (error) {
        reject(new Error(person.label + ': ' + (error && error.message ? error.message : error)));
      });
    });
  }

  // Mesh materials: flat white for the mask; otherwise the file's own (opaque: the photo shows
  // through the whole canvas, made semi-transparent in the photo view, which has none of the
  // sorting artefacts of transparent triangles). Both faces drawn, as bodyfit's overlay does.
  // Skinned meshes are never culled: three.js culls them by the bounds of the bind pose (the T-pose
  // at the body's origin), not of the posed body.
  function PrepareMeshes(root) {
    let colour = null;
    root.traverse(function (node) {
      if (!node.isMesh) return;
      node.frustumCulled = false;
      if (mask) {
        node.material = new THREE.MeshBasicMaterial({color: 0xffffff, side: THREE.DoubleSide, skinning: node.isSkinnedMesh});
      } else {
        node.material.side = THREE.DoubleSide;
        if (colour === null && node.material.color) colour = '#' + node.material.color.getHexString();
      }
    });
    return colour;
  }

  const photoIndex = Math.max(0, Math.min(data.photos.length - 1, parseInt(hash['photo'] || '0', 10) || 0));
  const renderer = new THREE.WebGLRenderer({antialias: !mask, alpha: !mask, preserveDrawingBuffer: true});
  renderer.outputEncoding = THREE.sRGBEncoding;
  const camera = new THREE.PerspectiveCamera(50, 1, kNear, kFar);
  const scene = new THREE.Scene();
  scene.add(camera);
  if (!mask) {
    scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 0.6));
    const headlight = new THREE.DirectionalLight(0xffffff, 0.7);
    headlight.position.set(-0.35, 0.55, 1.0);  // up-left of the camera, as the overlay's light
    camera.add(headlight);
  }
  let current = null;  // {photo, roots, depth}
  let controls = null;

  function Render() {
    renderer.render(scene, camera);
  }

  function ShowMask(photo) {
    document.body.className = 'mask';
    renderer.setPixelRatio(1);
    renderer.setSize(photo.width, photo.height);
    renderer.setClearColor(0x000000, 1);
    document.body.appendChild(renderer.domElement);
    const shift = hash['shift'] !== undefined ? parseFloat(hash['shift']) : shifted ? kShiftShare * photo.width : 0;
    PhotoProjection(camera, photo, shift);
    Render();
    document.title = baseTitle + ' [ready]';
  }

  // Interactive page: the stage keeps the photo's aspect ratio inside the free space.
  function Layout() {
    if (!current) return;
    const photo = current.photo;
    const area = document.getElementById('area');
    const scale = Math.min(area.clientWidth / photo.width, area.clientHeight / photo.height);
    const w = Math.max(1, Math.floor(photo.width * scale)), h = Math.max(1, Math.floor(photo.height * scale));
    const stage = document.getElementById('stage');
    stage.style.width = w + 'px';
    stage.style.height = h + 'px';
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(w, h);
    Render();
  }

  function InPhotoView() {
    return camera.position.lengthSq() < 1e-12 && Math.abs(camera.quaternion.w) > 1 - 1e-9;
  }

  function PhotoView() {
    camera.position.set(0, 0, 0);
    camera.up.set(0, 1, 0);
    // Orbit about the point on the optical axis at the bodies' depth: looking at it from the
    // origin is the identity rotation, so this is exactly the photo's camera.
    controls.target.set(0, 0, -current.depth);
    controls.update();
    camera.quaternion.set(0, 0, 0, 1);  // three.js stores x, y, z, w: the identity
    OnCameraChange();
  }

  // The photo only in the photo view (elsewhere it would not line up), seen through the meshes.
  function OnCameraChange() {
    const photoView = InPhotoView();
    document.getElementById('photo').style.visibility = photoView ? 'visible' : 'hidden';
    renderer.domElement.style.opacity = photoView ? document.getElementById('opacity').value : 1;
    Render();
  }

  function FormatValue(value) {
    if (typeof value === 'number') return Math.abs(value) >= 1000 || value === Math.round(value) ?
        String(Math.round(value * 100) / 100) : value.toPrecision(4);
    return String(value);
  }

  function PersonList(photo, colours) {
    const list = document.getElementById('people');
    list.innerHTML = '';
    photo.people.forEach(function (person, k) {
      const item = document.createElement('div');
      item.className = 'person';
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = true;
      box.addEventListener('change', function () {
        current.roots[k].visible = box.checked;
        Render();
      });
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = colours[k] || '#ccc';
      label.appendChild(box);
      label.appendChild(swatch);
      label.appendChild(document.createTextNode(' ' + person.label));
      item.appendChild(label);
      const table = document.createElement('table');
      person.fields.forEach(function (field) {
        const row = table.insertRow();
        row.insertCell().textContent = field[0];
        row.insertCell().textContent = FormatValue(field[1]);
      });
      item.appendChild(table);
      list.appendChild(item);
    });
  }

  function ShowInteractive(photo, colours) {
    document.body.className = 'interactive';
    const img = document.getElementById('photo');
    if (photo.image) img.src = photo.image; else img.removeAttribute('src');
    renderer.setClearColor(0x000000, 0);
    document.getElementById('stage').appendChild(renderer.domElement);
    PhotoProjection(camera, photo, 0);
    if (!controls) {
      controls = new THREE.OrbitControls(camera, renderer.domElement);
      controls.addEventListener('change', OnCameraChange);
      document.getElementById('photo-view').addEventListener('click', PhotoView);
      document.getElementById('opacity').addEventListener('input', OnCameraChange);
      window.addEventListener('resize', Layout);
    }
    PersonList(photo, colours);
    PhotoView();
    Layout();
    document.title = baseTitle + ' [ready]';
  }

  function Show(index) {
    const photo = data.photos[index];
    if (current) current.roots.forEach(function (root) { scene.remove(root); });
    current = null;
    document.title = baseTitle;
    Promise.all(photo.people.map(LoadPerson)).then(function (roots) {
      const colours = roots.map(PrepareMeshes);
      roots.forEach(function (root) { scene.add(root); });
      current = {photo: photo, roots: roots, depth: photo.depth};
      if (mask) ShowMask(photo); else ShowInteractive(photo, colours);
    }).catch(function (error) {
      Fail(error.message);
    });
  }

  if (!mask && data.photos.length > 1) {
    const select = document.getElementById('photo-select');
    data.photos.forEach(function (photo, k) {
      const option = document.createElement('option');
      option.value = k;
      option.textContent = photo.name + ' (' + photo.people.length + ')';
      select.appendChild(option);
    });
    select.value = photoIndex;
    select.addEventListener('change', function () { Show(parseInt(select.value, 10)); });
    select.style.display = '';
  }
  Show(photoIndex);
})();
