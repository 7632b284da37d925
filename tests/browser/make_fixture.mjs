// Writes a tiny stand-in for snakec's output into OUTDIR: robot.glb and report.html, for testing the browser scripts.
// Usage: node tests/browser/make_fixture.mjs OUTDIR [VARIANT]
// VARIANT ok (default): an animated glb (a box on a node turning about Y, and a glTF LINES "cable"), a valid page.
// Other variants each break one rule that check_report.mjs must catch (or, for "static", must skip):
//   static           no animations (the animation check is skipped, the others pass)
//   external         the page requests https://example.com/x.png
//   outside-file     the page requests a file:// URL outside its own folder
//   console-error    the page calls console.error
//   missing-section  the page lacks the "firmware" section
//   bad-glb          the inline glb is not a glb (the viewer reports an error)
// The page follows the report contract: <div id="viewer">, the glb inline as base64 in
// <script id="robot-glb">, and templates/report/viewer.bundle.js inline at the end of <body>.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';

const SECTIONS = ['airpaths', 'waveforms', 'predictions', 'parts', 'firmware', 'limitations', 'manifest'];
const VARIANTS = ['ok', 'static', 'external', 'outside-file', 'console-error', 'missing-section', 'bad-glb'];

const [outDir, variant = 'ok'] = process.argv.slice(2);
if (!outDir || !VARIANTS.includes(variant)) {
  console.error(`usage: node tests/browser/make_fixture.mjs OUTDIR [${VARIANTS.join('|')}]`);
  process.exit(2);
}

// Collects typed arrays into one binary buffer, each view 4-byte aligned as glTF requires.
class BinBuilder {
  constructor() { this.parts = []; this.length = 0; this.views = []; this.accessors = []; }
  view(typed, target) {
    const pad = (4 - (this.length % 4)) % 4;
    if (pad) { this.parts.push(new Uint8Array(pad)); this.length += pad; }
    const bytes = new Uint8Array(typed.buffer, typed.byteOffset, typed.byteLength);
    const view = { buffer: 0, byteOffset: this.length, byteLength: bytes.byteLength };
    if (target) view.target = target; // vertex and index data say so; animation data must not
    this.parts.push(bytes);
    this.length += bytes.byteLength;
    this.views.push(view);
    return this.views.length - 1;
  }
  // Adds an accessor; min/max are given for POSITION and animation inputs, where glTF requires them.
  accessor(typed, type, componentType, target, withBounds) {
    const size = { SCALAR: 1, VEC3: 3, VEC4: 4 }[type];
    const accessor = { bufferView: this.view(typed, target), componentType, count: typed.length / size, type };
    if (withBounds) {
      const min = Array(size).fill(Infinity);
      const max = Array(size).fill(-Infinity);
      for (let i = 0; i < typed.length; i++) {
        min[i % size] = Math.min(min[i % size], typed[i]);
        max[i % size] = Math.max(max[i % size], typed[i]);
      }
      // Math.fround: the bounds must equal the stored float32 values exactly.
      accessor.min = min.map(Math.fround);
      accessor.max = max.map(Math.fround);
    }
    this.accessors.push(accessor);
    return this.accessors.length - 1;
  }
  bytes() {
    const out = new Uint8Array(this.length);
    let offset = 0;
    for (const part of this.parts) { out.set(part, offset); offset += part.byteLength; }
    return out;
  }
}

const FLOAT = 5126;
const USHORT = 5123;
const ARRAY_BUFFER = 34962;
const ELEMENT_ARRAY_BUFFER = 34963;

// A box of half-extents (hx, hy, hz) with per-face normals: 24 vertices, 12 triangles.
function box(hx, hy, hz) {
  const faces = [ // normal, then two in-face axes u and v with u × v = normal (counter-clockwise outside)
    [[1, 0, 0], [0, 0, -1], [0, 1, 0]], [[-1, 0, 0], [0, 0, 1], [0, 1, 0]],
    [[0, 1, 0], [1, 0, 0], [0, 0, -1]], [[0, -1, 0], [1, 0, 0], [0, 0, 1]],
    [[0, 0, 1], [1, 0, 0], [0, 1, 0]], [[0, 0, -1], [-1, 0, 0], [0, 1, 0]],
  ];
  const half = [hx, hy, hz];
  const positions = [];
  const normals = [];
  const indices = [];
  faces.forEach(([n, u, v], f) => {
    for (const [su, sv] of [[-1, -1], [1, -1], [1, 1], [-1, 1]]) {
      for (let k = 0; k < 3; k++) positions.push((n[k] + su * u[k] + sv * v[k]) * half[k]);
      normals.push(...n);
    }
    const b = f * 4;
    indices.push(b, b + 1, b + 2, b, b + 2, b + 3);
  });
  return { positions: new Float32Array(positions), normals: new Float32Array(normals), indices: new Uint16Array(indices) };
}

// Unit quaternions (x, y, z, w) for turns about +Y.
function yTurns(anglesDeg) {
  const q = [];
  for (const a of anglesDeg) {
    const h = (a * Math.PI) / 360;
    q.push(0, Math.sin(h), 0, Math.cos(h));
  }
  return new Float32Array(q);
}

function makeGlb(animated) {
  const bin = new BinBuilder();
  const b = box(0.1, 0.025, 0.025); // 0.2 m long along X, like a short snake segment chain
  const pos = bin.accessor(b.positions, 'VEC3', FLOAT, ARRAY_BUFFER, true);
  const nrm = bin.accessor(b.normals, 'VEC3', FLOAT, ARRAY_BUFFER, false);
  const idx = bin.accessor(b.indices, 'SCALAR', USHORT, ELEMENT_ARRAY_BUFFER, false);
  // A cable as a LINES primitive: a zig-zag above the box.
  const cable = new Float32Array([-0.1, 0.06, 0, -0.05, 0.08, 0, -0.05, 0.08, 0, 0, 0.06, 0, 0, 0.06, 0, 0.05, 0.08, 0, 0.05, 0.08, 0, 0.1, 0.06, 0]);
  const cablePos = bin.accessor(cable, 'VEC3', FLOAT, ARRAY_BUFFER, true);

  const gltf = {
    asset: { version: '2.0', generator: 'snakec tests/browser/make_fixture.mjs' },
    scene: 0,
    scenes: [{ name: 'fixture', nodes: [0] }],
    nodes: [
      { name: 'body', mesh: 0, translation: [0, 0.025, 0], children: [1] },
      { name: 'cable', mesh: 1 },
    ],
    meshes: [
      { name: 'box', primitives: [{ attributes: { POSITION: pos, NORMAL: nrm }, indices: idx, material: 0, mode: 4 }] },
      { name: 'cable', primitives: [{ attributes: { POSITION: cablePos }, material: 1, mode: 1 }] },
    ],
    materials: [
      { name: 'silicone', pbrMetallicRoughness: { baseColorFactor: [0.9, 0.45, 0.1, 1], metallicFactor: 0, roughnessFactor: 0.7 } },
      { name: 'cable', pbrMetallicRoughness: { baseColorFactor: [0.1, 0.2, 0.8, 1], metallicFactor: 0, roughnessFactor: 0.5 } },
    ],
  };
  if (animated) {
    const times = new Float32Array([0, 1, 2, 3, 4]);
    const tIn = bin.accessor(times, 'SCALAR', FLOAT, undefined, true);
    const rot = bin.accessor(yTurns([0, 90, 180, 270, 360]), 'VEC4', FLOAT, undefined, false);
    const tIn2 = bin.accessor(new Float32Array([0, 0.5, 1]), 'SCALAR', FLOAT, undefined, true);
    const lift = bin.accessor(new Float32Array([0, 0.025, 0, 0, 0.06, 0, 0, 0.025, 0]), 'VEC3', FLOAT, undefined, false);
    gltf.animations = [
      { name: 'turn', samplers: [{ input: tIn, output: rot, interpolation: 'LINEAR' }], channels: [{ sampler: 0, target: { node: 0, path: 'rotation' } }] },
      { name: 'hop', samplers: [{ input: tIn2, output: lift, interpolation: 'LINEAR' }], channels: [{ sampler: 0, target: { node: 0, path: 'translation' } }] },
    ];
  }
  const binBytes = bin.bytes();
  gltf.buffers = [{ byteLength: binBytes.byteLength }]; // no uri: the GLB's BIN chunk
  gltf.bufferViews = bin.views;
  gltf.accessors = bin.accessors;

  // GLB: 12-byte header, JSON chunk padded with spaces, BIN chunk padded with zeros.
  const json = Buffer.from(JSON.stringify(gltf), 'utf8');
  const jsonPad = Buffer.concat([json, Buffer.alloc((4 - (json.length % 4)) % 4, 0x20)]);
  const binPad = Buffer.concat([Buffer.from(binBytes), Buffer.alloc((4 - (binBytes.length % 4)) % 4, 0)]);
  const chunk = (type, data) => {
    const head = Buffer.alloc(8);
    head.writeUInt32LE(data.length, 0);
    head.writeUInt32LE(type, 4);
    return Buffer.concat([head, data]);
  };
  const body = Buffer.concat([chunk(0x4e4f534a, jsonPad), chunk(0x004e4942, binPad)]);
  const header = Buffer.alloc(12);
  header.writeUInt32LE(0x46546c67, 0); // "glTF"
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + body.length, 8);
  return Buffer.concat([header, body]);
}

function makeHtml(glb, variant) {
  const bundlePath = new URL('../../templates/report/viewer.bundle.js', import.meta.url);
  const bundle = readFileSync(bundlePath, 'utf8');
  if (/<\/script/i.test(bundle)) throw new Error('viewer.bundle.js contains "</script" and cannot be inlined');
  const sections = SECTIONS.filter((id) => !(variant === 'missing-section' && id === 'firmware'))
    .map((id) => `<section id="${id}"><h2>${id}</h2><p>Not applicable to this fixture.</p></section>`)
    .join('\n');
  const extra = {
    external: '<img src="https://example.com/x.png" alt="external">',
    'outside-file': '<img src="file:///etc/hostname" alt="outside">',
    'console-error': '<script>console.error("fixture: a deliberate console error");</script>',
  }[variant] ?? '';
  const glbText = variant === 'bad-glb' ? Buffer.from('not a glb at all').toString('base64') : glb.toString('base64');
  return `<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>snakec report fixture (${variant})</title>
<style>body { font-family: sans-serif; margin: 1em; } #viewer { width: 100%; height: 480px; }</style>
</head>
<body>
<h1>Fixture report (${variant})</h1>
<div id="viewer"></div>
${sections}
${extra}
<script id="robot-glb" type="application/octet-stream" data-encoding="base64">${glbText}</script>
<script>${bundle}</script>
</body>
</html>
`;
}

mkdirSync(outDir, { recursive: true });
const glb = makeGlb(variant !== 'static');
writeFileSync(path.join(outDir, 'robot.glb'), glb);
writeFileSync(path.join(outDir, 'report.html'), makeHtml(glb, variant));
console.log(JSON.stringify({ dir: outDir, variant, glb_bytes: glb.length }));
