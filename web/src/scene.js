/**
 * @file The three.js scene of one book: the double-page spread on its page
 * stacks and the turning leaf, drawn from a pose (a decoded server frame or the
 * browser's own peel2d). Book coordinates in metres (docs/architecture.md, "Coordinates"): the spine is
 * the Y axis, the right page covers [0, W] × [0, H] at z = 0, z points out of
 * the book.
 *
 * The scene is drawn in the book's own frame; a right-to-left book is drawn
 * mirrored in x (and its images un-mirrored through their texture coordinates).
 * A backward turn is the forward model mirrored in x as well.
 */
import * as THREE from 'three';

// Lift of the turning leaf and its overlays above the static pages (metres),
// so that coplanar surfaces never fight in the depth buffer.
const Z_SHADOW = 0.00015;
const Z_LEAF = 0.0003;
const Z_FLAP = 0.0006;

/** Texture coordinates of a surface on screen: crop and mirror of the image. */
function mapU(u, mirrored, slot) {
  const w = mirrored ? 1 - u : u;
  return slot ? slot.u0 + (slot.u1 - slot.u0) * w : w;
}

/** Polygon shader for peel2d: the page texture darkened by the bend (survey §2). */
const peelVertex = /* glsl */ `
  varying vec2 vUv;
  varying vec2 vPlane;
  void main() {
    vUv = uv;
    vPlane = position.xy;
    gl_Position = projectionMatrix * modelViewMatrix * vec4(position, 1.0);
  }`;
const peelFragment = /* glsl */ `
  uniform sampler2D map;
  uniform vec2 creaseFrom;
  uniform vec2 creaseNormal; // towards the revealed region
  uniform float width;       // shading width, metres
  uniform int mode;          // 0 front, 1 flap, 2 shadow on the page beneath
  uniform float hasCrease;
  varying vec2 vUv;
  varying vec2 vPlane;
  void main() {
    float d = dot(vPlane - creaseFrom, creaseNormal);
    float t = hasCrease > 0.5 ? abs(d) / max(width, 1e-6) : 1e9;
    if (mode == 2) {
      // The shadow the flap casts just beyond the crease, fading with distance.
      gl_FragColor = vec4(0.0, 0.0, 0.0, 0.42 * exp(-2.2 * t));
      return;
    }
    vec4 c = texture2D(map, vUv);
    float shade;
    if (mode == 1) {
      // The flap: dark in the fold, a soft highlight where the bend faces the light.
      shade = 0.72 + 0.28 * smoothstep(0.0, 1.0, t) + 0.08 * exp(-8.0 * (t - 0.9) * (t - 0.9));
    } else {
      // The page next to the crease: a little shading on this side too.
      shade = 1.0 - 0.18 * exp(-3.0 * t);
    }
    gl_FragColor = vec4(c.rgb * shade, 1.0);
    #include <colorspace_fragment>
  }`;

/** Stripes of page edges for the sides of the stacks. */
function edgeTexture() {
  const c = document.createElement('canvas');
  c.width = 4;
  c.height = 64;
  const g = c.getContext('2d');
  for (let y = 0; y < 64; ++y) {
    const l = 222 + ((y * 37) % 5) * 6;
    g.fillStyle = `rgb(${l},${l - 6},${l - 20})`;
    g.fillRect(0, y, 4, 1);
  }
  const t = new THREE.CanvasTexture(c);
  t.wrapS = t.wrapT = THREE.RepeatWrapping;
  t.colorSpace = THREE.SRGBColorSpace;
  return t;
}

export class BookScene {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{width:number, height:number}} sheet page size in metres
   */
  constructor(canvas, sheet) {
    this.canvas = canvas;
    this.sheet = { ...sheet };
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
    this.renderer.setClearColor(0xe9e6df, 1);
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(24, 1, 0.01, 20);
    this.book = new THREE.Group(); // mirrored in x for right-to-left books
    this.scene.add(this.book);

    this.scene.add(new THREE.AmbientLight(0xffffff, 1.15));
    // The light casts the lifted page's shadow on the pages beneath (grid models).
    const sun = new THREE.DirectionalLight(0xffffff, 1.9);
    sun.position.set(-0.25, -0.35, 1.0);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    sun.shadow.bias = -0.0005;
    sun.shadow.radius = 4;
    this.scene.add(sun, sun.target);
    this.sun = sun;
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;

    this.blank = this.#solidTexture('#fbf8f0');
    this.endpaper = this.#solidTexture('#c9b8a0');
    this.edge = edgeTexture();
    this.#buildStatic();

    // The turning leaf: a group mirrored for backward turns.
    this.leaf = new THREE.Group();
    this.leaf.position.z = Z_LEAF;
    this.book.add(this.leaf);
    this.gridMeshes = null;
    this.polyMeshes = null;
    this.size = { width: 1, height: 1 };
    // What the camera frames: the centre's x in the book's own frame, m, and
    // how many page widths wide (2: the open book; 1: one page, on a phone).
    this.view = { x: 0, pages: 2 };
    // Zoom: the camera k times nearer, looking at (x, y) of the book's plane
    // (book frame); k = 1 is the whole view.
    this.zoom = { k: 1, x: 0, y: 0 };
  }

  #solidTexture(color) {
    const c = document.createElement('canvas');
    c.width = c.height = 4;
    const g = c.getContext('2d');
    g.fillStyle = color;
    g.fillRect(0, 0, 4, 4);
    const t = new THREE.CanvasTexture(c);
    t.colorSpace = THREE.SRGBColorSpace;
    return t;
  }

  #pageMaterial() {
    return new THREE.MeshLambertMaterial({ map: this.blank, side: THREE.FrontSide });
  }

  #buildStatic() {
    const { width: W, height: H } = this.sheet;
    const pageGeom = () => new THREE.PlaneGeometry(W, H);
    this.left = new THREE.Mesh(pageGeom(), this.#pageMaterial());
    this.right = new THREE.Mesh(pageGeom(), this.#pageMaterial());
    this.left.position.set(-W / 2, H / 2, 0);
    this.right.position.set(W / 2, H / 2, 0);
    this.left.receiveShadow = this.right.receiveShadow = true;
    // The shadow camera covers the open book and the height a page can reach.
    const cam = this.sun.shadow.camera;
    const r = Math.hypot(2 * W, H);
    Object.assign(cam, { left: -r, right: r, top: r, bottom: -r, near: 0.01, far: 4 * r });
    this.sun.position.set(-0.25 * r * 2, H / 2 - 0.35 * r * 2, 2 * r);
    this.sun.target.position.set(0, H / 2, 0);
    cam.updateProjectionMatrix();
    this.book.add(this.left, this.right);
    const edgeMat = new THREE.MeshLambertMaterial({ map: this.edge });
    const coverMat = new THREE.MeshLambertMaterial({ color: 0x5b2a1e });
    this.stacks = [0, 1].map((side) => {
      const box = new THREE.Mesh(new THREE.BoxGeometry(W, H, 1), edgeMat);
      const cover = new THREE.Mesh(new THREE.BoxGeometry(W + 0.006, H + 0.008, 0.003), coverMat);
      box.position.set(side ? W / 2 : -W / 2, H / 2, -0.5);
      cover.position.set(side ? W / 2 + 0.003 : -W / 2 - 0.003, H / 2, -1);
      this.book.add(box, cover);
      return { box, cover };
    });
    this.setStacks(0, 0);
  }

  /** Rebuilds for a new page size. */
  setSheet(sheet) {
    if (sheet.width === this.sheet.width && sheet.height === this.sheet.height) return;
    this.sheet = { ...sheet };
    for (const m of [this.left, this.right, ...this.stacks.flatMap((s) => [s.box, s.cover])]) {
      this.book.remove(m);
      m.geometry.dispose();
    }
    this.#buildStatic();
    this.clearTurn();
    this.fit();
  }

  /**
   * Thickness of the page stacks, as leaf counts on the left and the right:
   * the reader sees how far through the book they are.
   */
  setStacks(leftLeaves, rightLeaves) {
    const total = Math.max(1, leftLeaves + rightLeaves);
    const perLeaf = Math.min(0.0012, 0.025 / total);
    [leftLeaves, rightLeaves].forEach((n, side) => {
      const t = Math.max(0.0004, n * perLeaf);
      const { box, cover } = this.stacks[side];
      box.scale.z = t;
      box.position.z = -t / 2 - 0.00002;
      cover.position.z = -t - 0.0015;
      box.material.map.repeat.set(1, Math.max(1, n / 4));
    });
    this.stackDepth = [leftLeaves, rightLeaves];
  }

  /** Sets whether the book is drawn mirrored (right to left). */
  /** The colour around the book (a CSS colour; the viewer's --ptb-background). */
  setBackground(css) {
    try {
      this.renderer.setClearColor(new THREE.Color(css), 1);
    } catch {
      /* not a colour three.js reads: keep the last one */
    }
  }

  /** Zooms @p k times (≥ 1) towards the book point (@p x, @p y) (book frame). */
  setZoom(k, x, y) {
    this.zoom = { k: Math.max(1, k), x, y };
    this.fit();
  }

  setMirrored(mirrored) {
    this.mirrored = mirrored;
    this.book.scale.x = mirrored ? -1 : 1;
    this.fit();
  }

  /**
   * Frames the open book (@p pages 2, @p x 0) or one page (@p pages 1, @p x
   * ±W/2 for the right or left page, in the book's own frame); values in
   * between pan and zoom the camera smoothly.
   */
  setView(x, pages) {
    this.view = { x, pages };
    this.fit();
  }

  /**
   * The static pages: textures and slots ({u0, u1} crops) of the left and right
   * page in the book's own frame; null for no page (the inside of a cover).
   */
  setStatic(left, right) {
    this.#setPlane(this.left, left);
    this.#setPlane(this.right, right);
  }

  #setPlane(mesh, page) {
    // No page (the inside of a cover): the endpaper.
    const map = page ? page.texture ?? this.blank : this.endpaper;
    if (mesh.material.map === map && mesh.userData.slotKey === `${page?.slot?.u0},${page?.slot?.u1},${this.mirrored}`) return;
    mesh.userData.slotKey = `${page?.slot?.u0},${page?.slot?.u1},${this.mirrored}`;
    mesh.material.map = map;
    mesh.material.needsUpdate = true;
    const uv = mesh.geometry.attributes.uv;
    // PlaneGeometry's corners: (0,1) (1,1) (0,0) (1,0) in uv order.
    for (let k = 0; k < uv.count; ++k) {
      const u = k % 2;
      uv.setX(k, mapU(u, this.mirrored, page?.slot));
    }
    uv.needsUpdate = true;
  }

  /** Sizes the drawing buffer and the camera to the canvas's CSS size. */
  setSize(cssWidth, cssHeight, pixelRatio = 1) {
    this.size = { width: Math.max(1, cssWidth), height: Math.max(1, cssHeight) };
    this.renderer.setPixelRatio(pixelRatio);
    this.renderer.setSize(this.size.width, this.size.height, false);
    this.fit();
  }

  /** Places the camera so the open book fills the view, seen slightly from the front. */
  fit() {
    const { width: W, height: H } = this.sheet;
    const aspect = this.size.width / this.size.height;
    this.camera.aspect = aspect;
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const needH = H * 1.12;
    const needW = this.view.pages * W * 1.08;
    const z = this.zoom;
    let dist = Math.max(needH, needW / aspect) / (2 * Math.tan(fov / 2)) / z.k;
    const tilt = THREE.MathUtils.degToRad(16);
    const sx = this.mirrored ? -1 : 1;
    const cx = z.k > 1 ? sx * z.x : sx * this.view.x;
    let cy = z.k > 1 ? z.y : H / 2;
    const place = () => {
      this.center = { x: sx * cx, y: cy }; // what the camera looks at, book frame
      this.camera.position.set(cx, cy - dist * Math.sin(tilt), dist * Math.cos(tilt));
      this.camera.up.set(0, 1, 0);
      this.camera.lookAt(cx, cy, 0);
      this.camera.updateProjectionMatrix();
      this.camera.updateMatrixWorld();
    };
    place();
    if (z.k > 1) return;
    // The whole view also frames a page lifted mid-turn: standing near the
    // spine (its top edge up to about 0.7 W above the book) and curling over
    // the page framed. The camera looks a little higher and draws back until
    // those points are in view too, so the framing does not change when a
    // turn starts.
    const x0 = this.view.x - (this.view.pages * W) / 2;
    const x1 = this.view.x + (this.view.pages * W) / 2;
    const clampX = (x) => Math.max(x0, Math.min(x1, x));
    // One page at a time, the turning page leaves the view across the spine:
    // only the page itself is framed, as large as it fits.
    const lifted = this.view.pages > 1.5
      ? [[clampX(0), H, 0.7 * W], [clampX(0.5 * W), H, 0.5 * W], [clampX(-0.5 * W), H, 0.5 * W]] : [];
    const points = [[x0, 0, 0], [x1, 0, 0], [x0, H, 0], [x1, H, 0], ...lifted];
    const v = new THREE.Vector3();
    for (let round = 0; round < 3; ++round) {
      let lo = Infinity;
      let hi = -Infinity;
      let m = 0;
      for (const [x, y, h] of points) {
        v.set(sx * x, y, h).project(this.camera);
        lo = Math.min(lo, v.y);
        hi = Math.max(hi, v.y);
        m = Math.max(m, Math.abs(v.x));
      }
      // Centre the points vertically, then draw back (or nearer) until the
      // wider of their two half-spans is 0.94 of the view's.
      cy += ((hi + lo) / 2) * dist * Math.tan(fov / 2);
      dist *= Math.max((hi - lo) / 2, m) / (lifted.length ? 0.94 : 0.97);
      place();
    }
  }

  /** Pixels (CSS) that one page's width covers on screen. */
  pagePixels() {
    const { width: W, height: H } = this.sheet;
    const a = new THREE.Vector3(0, H / 2, 0).project(this.camera);
    const b = new THREE.Vector3(W, H / 2, 0).project(this.camera);
    const c = new THREE.Vector3(0, H, 0).project(this.camera);
    const d = new THREE.Vector3(0, 0, 0).project(this.camera);
    return {
      width: (Math.abs(b.x - a.x) / 2) * this.size.width,
      height: (Math.abs(c.y - d.y) / 2) * this.size.height,
    };
  }

  /**
   * The point of the book's plane z = 0 under a pointer, in the book's own
   * frame (un-mirrored for right-to-left books).
   * @returns {{x:number, y:number}|null}
   */
  pick(clientX, clientY) {
    return this.#rayHit(clientX, clientY, 0);
  }

  /**
   * The point at height @p z (the leaf's model frame: above the pages) under
   * a pointer, in the book's own frame; null when the ray misses that plane.
   */
  pickAt(clientX, clientY, z) {
    return this.#rayHit(clientX, clientY, z + Z_LEAF);
  }

  /** The pointer's ray cut by the plane z = @p z of the scene (no allocation but the answer). */
  #rayHit(clientX, clientY, z) {
    const r = this.canvas.getBoundingClientRect();
    const h = (this.hit ??= { ray: new THREE.Raycaster(), ndc: new THREE.Vector2(), plane: new THREE.Plane(new THREE.Vector3(0, 0, 1), 0), at: new THREE.Vector3() });
    h.ndc.set(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    h.ray.setFromCamera(h.ndc, this.camera);
    h.plane.constant = -z;
    if (!h.ray.ray.intersectPlane(h.plane, h.at)) return null;
    return { x: this.mirrored ? -h.at.x : h.at.x, y: h.at.y };
  }

  /**
   * Screen position (CSS pixels, relative to the canvas) of the turning leaf's
   * grid vertex (i, j) as last shown; null when no grid pose is shown.
   */
  leafVertex(i, j) {
    const g = this.gridMeshes;
    if (!g || !g.meshes[0].visible || i < 0 || j < 0 || i >= g.nx || j >= g.ny) return null;
    const k = 3 * (j * g.nx + i);
    const a = g.positions.array;
    this.scene.updateMatrixWorld();
    const v = new THREE.Vector3(a[k], a[k + 1], a[k + 2]).applyMatrix4(this.leaf.matrixWorld).project(this.camera);
    return { x: ((v.x + 1) / 2) * this.size.width, y: ((1 - v.y) / 2) * this.size.height };
  }

  /** Screen position (CSS pixels, relative to the canvas) of a book point. */
  project(x, y) {
    const v = new THREE.Vector3(this.mirrored ? -x : x, y, 0).project(this.camera);
    return { x: ((v.x + 1) / 2) * this.size.width, y: ((1 - v.y) / 2) * this.size.height };
  }

  /**
   * Shows the turning leaf in a pose.
   * @param {object} pose a decoded frame (frame.js) or a peel2dFrame; for kind
   *   'grid' with `positions` (profile frames already expanded)
   * @param {{front:object, back:object, backward:boolean}} faces textures and
   *   slots of the leaf's two sides; backward mirrors the model frame
   */
  showTurn(pose, faces) {
    this.leaf.scale.x = faces.backward ? -1 : 1;
    // On screen, the leaf's model frame is mirrored iff exactly one of the book
    // and the turn is.
    const m = !!this.mirrored !== !!faces.backward;
    if (pose.kind === 'polygons') this.#showPolygons(pose, faces, m);
    else this.#showGrid(pose, faces, m);
  }

  clearTurn() {
    if (this.gridMeshes) for (const mesh of this.gridMeshes.meshes) mesh.visible = false;
    if (this.polyMeshes) for (const mesh of this.polyMeshes) mesh.visible = false;
    if (this.flapShadow) this.flapShadow.visible = false;
  }

  #showGrid(pose, faces, m) {
    if (this.polyMeshes) for (const mesh of this.polyMeshes) mesh.visible = false;
    if (this.flapShadow) this.flapShadow.visible = false;
    const { nx, ny } = pose;
    let g = this.gridMeshes;
    if (!g || g.nx !== nx || g.ny !== ny) {
      if (g) for (const mesh of g.meshes) { this.leaf.remove(mesh); mesh.material.dispose(); }
      if (g) g.geometries.forEach((x) => x.dispose());
      const positions = new THREE.BufferAttribute(new Float32Array(3 * nx * ny), 3);
      positions.setUsage(THREE.DynamicDrawUsage);
      const index = [];
      // grid_triangles (models/core/mesh.hpp): (v00, v10, v11), (v00, v11, v01), CCW from +z.
      for (let j = 0; j + 1 < ny; ++j) {
        for (let i = 0; i + 1 < nx; ++i) {
          const v00 = j * nx + i;
          index.push(v00, v00 + 1, v00 + nx + 1, v00, v00 + nx + 1, v00 + nx);
        }
      }
      const geometries = [0, 1].map(() => {
        const geo = new THREE.BufferGeometry();
        geo.setAttribute('position', positions);
        geo.setAttribute('uv', new THREE.BufferAttribute(new Float32Array(2 * nx * ny), 2));
        geo.setIndex(index);
        return geo;
      });
      const meshes = geometries.map((geo, side) => new THREE.Mesh(geo, new THREE.MeshLambertMaterial({
        map: this.blank, side: side ? THREE.BackSide : THREE.FrontSide })));
      meshes[0].castShadow = true;
      meshes[0].material.shadowSide = THREE.DoubleSide;
      for (const mesh of meshes) this.leaf.add(mesh);
      g = this.gridMeshes = { nx, ny, positions, geometries, meshes, uvKey: '' };
    }
    g.positions.array.set(pose.positions.subarray(0, 3 * nx * ny));
    g.positions.needsUpdate = true;
    g.geometries[0].computeVertexNormals();
    g.geometries[1].setAttribute('normal', g.geometries[0].attributes.normal);
    g.geometries.forEach((geo) => geo.computeBoundingSphere());
    const key = `${m}|${faces.front?.slot?.u0},${faces.front?.slot?.u1}|${faces.back?.slot?.u0},${faces.back?.slot?.u1}`;
    if (g.uvKey !== key) {
      g.uvKey = key;
      [faces.front, faces.back].forEach((face, side) => {
        const uv = g.geometries[side].attributes.uv;
        for (let j = 0; j < ny; ++j) {
          for (let i = 0; i < nx; ++i) {
            const u = i / (nx - 1);
            // The verso shows (1 − u, v) (protocol/PROTOCOL.md §2); mirroring flips both sides.
            uv.setXY(j * nx + i, mapU(side ? 1 - u : u, m, face?.slot), j / (ny - 1));
          }
        }
        uv.needsUpdate = true;
      });
    }
    [faces.front, faces.back].forEach((face, side) => {
      const mesh = g.meshes[side];
      mesh.visible = true;
      const tex = face?.texture ?? this.blank;
      if (mesh.material.map !== tex) {
        mesh.material.map = tex;
        mesh.material.needsUpdate = true;
      }
    });
  }

  #peelMaterial(mode) {
    return new THREE.ShaderMaterial({
      uniforms: {
        map: { value: this.blank }, creaseFrom: { value: new THREE.Vector2() },
        creaseNormal: { value: new THREE.Vector2(1, 0) }, width: { value: 0.01 },
        mode: { value: mode }, hasCrease: { value: 0 },
      },
      vertexShader: peelVertex,
      fragmentShader: peelFragment,
      transparent: mode === 2,
      depthWrite: mode !== 2,
      side: THREE.DoubleSide,
    });
  }

  #showPolygons(pose, faces, m) {
    if (this.gridMeshes) for (const mesh of this.gridMeshes.meshes) mesh.visible = false;
    if (!this.polyMeshes) {
      this.polyMeshes = [0, 1, 2].map((mode) => {
        const mesh = new THREE.Mesh(new THREE.BufferGeometry(), this.#peelMaterial(mode));
        mesh.position.z = [0, Z_FLAP - Z_LEAF, Z_SHADOW - Z_LEAF][mode];
        mesh.renderOrder = mode === 2 ? 1 : mode === 1 ? 3 : 2;
        this.leaf.add(mesh);
        return mesh;
      });
    }
    const { width: W, height: H } = this.sheet;
    // The crease in the model frame; its normal points towards the held corner C,
    // i.e. into the region the flap revealed.
    let from = [0, 0];
    let normal = [1, 0];
    let width = 0.01;
    const has = !!pose.crease;
    if (has) {
      from = pose.crease.from;
      const dx = pose.crease.to[0] - from[0];
      const dy = pose.crease.to[1] - from[1];
      const len = Math.hypot(dx, dy) || 1;
      normal = [dy / len, -dx / len];
      const C = [W, pose.topCorner ? H : 0];
      if ((C[0] - from[0]) * normal[0] + (C[1] - from[1]) * normal[1] < 0) normal = [-normal[0], -normal[1]];
      // Shading width grows with the fold, up to a fifth of the page.
      const fold = Math.abs((C[0] - from[0]) * normal[0] + (C[1] - from[1]) * normal[1]);
      width = Math.max(0.002, Math.min(0.2 * W, 0.6 * fold));
    }
    // The small shadow the flap drops on the page next to it (survey §2: "a small
    // shadow can be applied to the top of the visible edge of the page being
    // turned"): the flap's outline, shifted away from the light, under the flap.
    if (!this.flapShadow) {
      this.flapShadow = new THREE.Mesh(new THREE.BufferGeometry(),
        new THREE.MeshBasicMaterial({ color: 0x000000, transparent: true, opacity: 0.16, depthWrite: false }));
      this.flapShadow.position.z = (Z_FLAP - Z_LEAF) / 2;
      this.flapShadow.renderOrder = 2.5;
      this.leaf.add(this.flapShadow);
    }
    const modeOf = { front: 0, back: 1, beneath: 2 };
    const parts = [[], [], []];
    for (const poly of pose.polygons) parts[modeOf[poly.side]].push(poly);
    parts.forEach((polys, mode) => {
      const mesh = this.polyMeshes[mode];
      const pos = [];
      const uv = [];
      for (const poly of polys) {
        // Convex polygons: a triangle fan from the first point.
        for (let k = 1; k + 1 < poly.count; ++k) {
          for (const q of [0, k, k + 1]) {
            const p = poly.start + q;
            pos.push(pose.positions[3 * p], pose.positions[3 * p + 1], pose.positions[3 * p + 2]);
            const u = pose.uvs[2 * p];
            const face = mode === 1 ? faces.back : faces.front;
            uv.push(mapU(mode === 1 ? 1 - u : u, m, face?.slot), pose.uvs[2 * p + 1]);
          }
        }
      }
      mesh.visible = pos.length > 0;
      if (mode === 1) {
        const sh = this.flapShadow;
        sh.visible = pos.length > 0 && has;
        sh.geometry.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
        sh.geometry.computeBoundingSphere();
        // Away from the light (which stands to the screen's left and front).
        const d = Math.min(0.003, 0.08 * width);
        sh.position.x = m ? -d : d;
        sh.position.y = d * 0.6;
      }
      mesh.geometry.setAttribute('position', new THREE.Float32BufferAttribute(pos, 3));
      mesh.geometry.setAttribute('uv', new THREE.Float32BufferAttribute(uv, 2));
      mesh.geometry.computeBoundingSphere();
      const u = mesh.material.uniforms;
      u.map.value = (mode === 1 ? faces.back?.texture : faces.front?.texture) ?? this.blank;
      u.creaseFrom.value.set(from[0], from[1]);
      u.creaseNormal.value.set(normal[0], normal[1]);
      u.width.value = width;
      u.hasCrease.value = has ? 1 : 0;
    });
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  dispose() {
    this.scene.traverse((o) => {
      if (o.geometry) o.geometry.dispose();
      if (o.material) o.material.dispose();
    });
    this.blank.dispose();
    this.endpaper.dispose();
    this.edge.dispose();
    this.renderer.dispose();
  }
}
