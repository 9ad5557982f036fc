// gltf_threejs.js FILE.gltf WIDTH HEIGHT LIGHT_THETA LIGHT_PHI SHOT.png [EXPOSURE]
// Renders an asset of `svbrdf export` with three.js (npm `three`: its
// GLTFLoader and MeshPhysicalMaterial, with KHR_materials_anisotropy,
// _specular and _ior) in headless Chromium: an orthographic camera straight
// down +z framing the quad exactly, WIDTH x HEIGHT pixels (one per texel), a
// directional light from (theta, phi) in degrees of irradiance
// EXPOSURE / radiance_scale (EXPOSURE: default 1, as `svbrdf render --scale`),
// no tone mapping, sRGB output; saves the canvas.  Fails
// on any console error.  The files are served over a local HTTP server (the
// loader fetches them; file:// fetches are refused).
'use strict';
const fs = require('fs');
const http = require('http');
const path = require('path');
const { chromium } = require('playwright-core');

const [gltf, W, H, lt, lp, shot, exposure = '1'] = process.argv.slice(2);
// the package folder: "three" resolves to build/three.cjs
const threeDir = path.resolve(path.dirname(require.resolve('three')), '..');
const assetDir = path.dirname(path.resolve(gltf));
const doc = JSON.parse(fs.readFileSync(gltf, 'utf8'));
const scale = doc.asset.extras.radiance_scale;
const pos = doc.accessors[0];

const page = `<!DOCTYPE html><html><head><meta charset="utf-8">
<style>body{margin:0;background:#000}canvas{display:block}</style>
<script type="importmap">{"imports":{"three":"/three/build/three.module.js","three/addons/":"/three/examples/jsm/"}}</script>
</head><body><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
const W = ${W}, H = ${H}, D = Math.PI / 180, th = ${lt} * D, ph = ${lp} * D;
const renderer = new THREE.WebGLRenderer({ antialias: false, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
renderer.setSize(W, H);
renderer.toneMapping = THREE.NoToneMapping;
renderer.outputColorSpace = THREE.SRGBColorSpace;
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
const cam = new THREE.OrthographicCamera(${pos.min[0]}, ${pos.max[0]}, ${pos.max[1]}, ${pos.min[1]}, 0.1, 10);
cam.position.set(0, 0, 2);
cam.lookAt(0, 0, 0);
const light = new THREE.DirectionalLight(0xffffff, ${exposure} / ${scale});
light.position.set(Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th));
scene.add(light);
new GLTFLoader().load('/asset/${path.basename(gltf)}', (g) => {
  scene.add(g.scene);
  renderer.render(scene, cam);
  window.ready = true;
}, undefined, (e) => console.error('GLTFLoader: ' + e));
</script></body></html>`;

const server = http.createServer((req, res) => {
    const url = decodeURIComponent(req.url.split('?')[0]);
    let file = null;
    if (url === '/') { res.writeHead(200, { 'Content-Type': 'text/html' }); res.end(page); return; }
    if (url === '/favicon.ico') { res.writeHead(204); res.end(); return; }
    if (url.startsWith('/three/')) file = path.join(threeDir, url.slice(7));
    else if (url.startsWith('/asset/')) file = path.join(assetDir, url.slice(7));
    if (!file || file.includes('..') || !fs.existsSync(file)) { res.writeHead(404); res.end(); return; }
    const type = file.endsWith('.js') ? 'text/javascript' : file.endsWith('.png') ? 'image/png' :
        file.endsWith('.gltf') ? 'model/gltf+json' : 'application/octet-stream';
    res.writeHead(200, { 'Content-Type': type });
    fs.createReadStream(file).pipe(res);
});

server.listen(0, '127.0.0.1', async () => {
    const errors = [];
    const browser = await chromium.launch({
        executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
        args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
    });
    try {
        const p = await browser.newPage({ deviceScaleFactor: 1, viewport: { width: Number(W), height: Number(H) } });
        p.on('console', (m) => { if (m.type() === 'error') errors.push('console: ' + m.text()); });
        p.on('pageerror', (e) => errors.push('exception: ' + e.message));
        await p.goto(`http://127.0.0.1:${server.address().port}/`);
        await p.waitForFunction(() => window.ready === true, null, { timeout: 60000 });
        await p.locator('canvas').screenshot({ path: shot });
        console.log(`three.js r${await p.evaluate(() => window.__THREE__ || '?')}: rendered ${shot}`);
    } catch (e) {
        errors.push(String(e));
    } finally {
        await browser.close();
        server.close();
    }
    for (const e of errors) console.log('ERROR ' + e);
    process.exit(errors.length ? 1 : 0);
});
